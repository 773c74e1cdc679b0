//! The files of a simulated log (`ftloc simulate`, `ftloc demo`): the wrench
//! log CSV, its sidecar, the truth, and the payload and tool mesh when the
//! scenario has them.

use std::fs::{self, File};
use std::io::{BufWriter, IsTerminal};
use std::path::Path;

use anyhow::Context;
use ftloc_sim::{CsvWriter, Scenario, Simulator, Truth};

use crate::exit::RuntimeFailure;

/// Simulates `scenario` with `seed` into `out_dir/wrench.csv`, its sidecar
/// `out_dir/wrench.meta.json` and `out_dir/truth.json` (plus `out_dir/payload.json`, the CONTRACT payload
/// JSON with the inertia, when orientation, pose or IMU columns are written), with a progress bar on long
/// runs when stderr is a terminal.
///
/// # Errors
/// A folder or file that cannot be written ([`RuntimeFailure`], exit 1).
pub fn write(scenario: &Scenario, seed: u64, out_dir: &Path) -> anyhow::Result<Truth> {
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
    crate::sidecar::write(&csv_path, &ftloc_sim::csv::sidecar(&truth, "wrench.csv"))?;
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
