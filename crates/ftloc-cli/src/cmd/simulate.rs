//! `ftloc simulate`: write a simulated wrench log and its truth.
//!
//! `ftloc simulate SCENARIO --seed N --out DIR` writes `DIR/wrench.csv` (the
//! CONTRACT wrench-log format, plain CSV with the header first),
//! `DIR/wrench.meta.json` (its provenance: columns, units, scenario, seed)
//! and `DIR/truth.json` (events with their points in the sensor frame, the
//! payload, the faults and every setting), and for a tool with a mesh (the
//! box gripper) `DIR/tool.stl`.
//! The scenarios are the presets of [`ftloc_sim::Scenario::by_name`].

use std::fs::{self, File};
use std::io::{BufWriter, IsTerminal};
use std::path::{Path, PathBuf};

use anyhow::Context;
use ftloc_sim::{CsvWriter, SENSOR_PRESETS, Scenario, SensorModel, Simulator, Truth};

use crate::exit::RuntimeFailure;

/// Arguments of `ftloc simulate`.
#[derive(Debug, clap::Args)]
#[command(after_help = scenario_help())]
pub struct SimulateArgs {
    /// The scenario to simulate (see the list below).
    #[arg(default_value = "press", value_parser = clap::builder::PossibleValuesParser::new(ftloc_sim::scenario::SCENARIO_NAMES))]
    pub scenario: String,
    /// Seed of the random numbers: the same seed gives the same bytes.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder (created if missing); default `./sim-SCENARIO-seedN`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Sensor preset replacing the scenario's own (its default rate too).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(SENSOR_PRESETS))]
    pub sensor: Option<String>,
    /// Sample rate in Hz (10 to 20000; real sensors: 100 to 7000).
    #[arg(long)]
    pub rate: Option<f64>,
    /// Length of the log in seconds; the scenario's events repeat to fill it.
    #[arg(long = "duration-secs")]
    pub duration_secs: Option<f64>,
}

/// The `--help` text listing the scenarios.
pub fn scenario_help() -> String {
    let mut s = String::from("Scenarios:\n");
    let catalogue = Scenario::catalogue();
    let width = catalogue.iter().map(|(name, _)| name.len()).max().unwrap_or(0);
    for (name, description) in catalogue {
        s.push_str(&format!("  {name:<width$} {description}\n"));
    }
    s.push_str(&format!("\nSensor presets: {}\n", SENSOR_PRESETS.join(", ")));
    s.push_str(
        "Writes OUT/wrench.csv (plain CSV, header first: t,fx,fy,fz,tx,ty,tz[,qw,qx,qy,qz][,px,py,pz]\
         [,ax,ay,az,wx,wy,wz]; SI unless wrench.meta.json says N*mm), OUT/wrench.meta.json (columns, units, \
         scenario, seed), OUT/truth.json, with motion columns OUT/payload.json, and for a box tool OUT/tool.stl (its mesh, metres).",
    );
    s
}

/// Builds the scenario the arguments ask for.
///
/// # Errors
/// Unknown names or settings out of range (exit 2).
pub fn build_scenario(args: &SimulateArgs) -> anyhow::Result<Scenario> {
    let mut scenario = Scenario::by_name(&args.scenario)?;
    if let Some(name) = &args.sensor {
        scenario = scenario.with_sensor(SensorModel::preset(name)?);
    }
    if let Some(rate) = args.rate {
        scenario = scenario.with_rate(rate);
    }
    if let Some(d) = args.duration_secs {
        scenario = scenario.with_duration(d);
    }
    scenario
        .validate()
        .with_context(|| format!("scenario '{}': fix the option", scenario.name))?;
    Ok(scenario)
}

/// Runs the command.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    let scenario = build_scenario(&args)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("sim-{}-seed{}", scenario.name, args.seed)));
    let truth = write_simulation(&scenario, args.seed, &out_dir)?;
    let contacts = truth.contact_events().count();
    let count = |kind: &str| truth.events.iter().filter(|e| e.kind == kind).count();
    let others: String = [
        (count("cable"), "cable catch", "cable catches"),
        (count("motion"), "move of the wrist", "moves of the wrist"),
    ]
    .iter()
    .filter(|(n, ..)| *n > 0)
    .map(|(n, one, many)| format!(", {n} {}", if *n == 1 { one } else { many }))
    .collect();
    println!(
        "wrote {} ({} samples, {} contact events{others}, {} s at {} Hz, torque in {}) and {}",
        out_dir.join("wrench.csv").display(),
        truth.samples_written,
        contacts,
        (truth.duration_secs * 1e6).round() / 1e6,
        truth.rate_hz,
        truth.torque_unit,
        out_dir.join("truth.json").display()
    );
    Ok(())
}

/// Simulates `scenario` with `seed` into `out_dir/wrench.csv`, its sidecar
/// `out_dir/wrench.meta.json` and `out_dir/truth.json` (plus `out_dir/payload.json`, the CONTRACT payload
/// JSON with the inertia, when orientation, pose or IMU columns are written), with a progress bar on long
/// runs when stderr is a terminal.
///
/// # Errors
/// A folder or file that cannot be written ([`RuntimeFailure`], exit 1).
pub fn write_simulation(scenario: &Scenario, seed: u64, out_dir: &Path) -> anyhow::Result<Truth> {
    let fail = |what: String| move |e: std::io::Error| RuntimeFailure(format!("{what}: {e}"));
    fs::create_dir_all(out_dir).map_err(fail(format!("cannot create the folder {}", out_dir.display())))?;
    let csv_path = out_dir.join("wrench.csv");
    let file = File::create(&csv_path).map_err(fail(format!("cannot write {}", csv_path.display())))?;
    let mut sim = Simulator::new(scenario, seed)?;
    let total = sim.samples_to_generate();
    let bar = (std::io::stderr().is_terminal() && total >= 200_000).then(|| {
        let bar = indicatif::ProgressBar::new(total as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} samples ({eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar.set_message(format!("simulating {}", scenario.name));
        bar
    });
    let write_error = |e: ftloc_sim::SimError| RuntimeFailure(format!("cannot write {}: {e}", csv_path.display()));
    let mut writer = CsvWriter::new(BufWriter::with_capacity(1 << 16, file), sim.truth()).map_err(write_error)?;
    let mut since_update = 0usize;
    while let Some(step) = sim.next() {
        writer.write(&step.sample).map_err(write_error)?;
        since_update += 1;
        if since_update >= 16_384
            && let Some(bar) = &bar
        {
            bar.set_position(sim.position() as u64);
            since_update = 0;
        }
    }
    writer.finish().map_err(write_error)?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let truth = sim.into_truth();
    crate::cmd::sidecar::write(&csv_path, &ftloc_sim::csv::sidecar(&truth, "wrench.csv"))?;
    let truth_path = out_dir.join("truth.json");
    let json = serde_json::to_string_pretty(&truth).context("serialising the truth")?;
    fs::write(&truth_path, json + "\n").map_err(fail(format!("cannot write {}", truth_path.display())))?;
    if truth.orientation_columns || truth.settings.output.has_motion() {
        // The payload in the CONTRACT form, ready for `ftloc locate --payload`.
        let payload_path = out_dir.join("payload.json");
        let json = serde_json::to_string_pretty(&truth.payload).context("serialising the payload")?;
        fs::write(&payload_path, json + "\n").map_err(fail(format!("cannot write {}", payload_path.display())))?;
    }
    if let Some((vertices, triangles)) = scenario.tool.surface_mesh() {
        // The tool's surface for `ftloc locate --tool-mesh` (metres, sensor frame).
        let stl_path = out_dir.join("tool.stl");
        let mut bytes = Vec::new();
        ftloc_sim::stl::write_binary_stl(&mut bytes, &vertices, &triangles)
            .and_then(|()| fs::write(&stl_path, bytes))
            .map_err(fail(format!("cannot write {}", stl_path.display())))?;
    }
    Ok(truth)
}
