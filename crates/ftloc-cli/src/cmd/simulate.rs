//! `ftloc simulate`: write a simulated wrench log and its truth.
//!
//! `ftloc simulate SCENARIO --seed N --out DIR` writes `DIR/wrench.csv` (the
//! CONTRACT wrench-log format, plain CSV with the header first),
//! `DIR/wrench.meta.json` (its provenance: columns, units, scenario, seed)
//! and `DIR/truth.json` (events with their points in the sensor frame, the
//! payload, the faults and every setting), and for a tool with a mesh (the
//! box gripper) `DIR/tool.stl`.
//! The scenarios are the presets of [`ftloc_sim::Scenario::by_name`].

use std::path::PathBuf;

use anyhow::Context as _;
use ftloc_sim::{SENSOR_PRESETS, Scenario, SensorModel};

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
    let truth = crate::sim_log::write(&scenario, args.seed, &out_dir)?;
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
