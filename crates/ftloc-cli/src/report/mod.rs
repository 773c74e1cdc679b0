//! The report of `ftloc experiment paper` and `ftloc demo`: a Markdown file
//! with the three tables, the distance of each method from the Cramér–Rao
//! bound, the conditions of the sub-millimetre claims and the PNG plots;
//! the same tables printed to the terminal; the raw results as JSON.
//! Also the pictures of `ftloc locate --plot DIR` ([`write_locate_plots`]):
//! their data ([`plot_data`]), the timeline, one picture per contact and
//! the page.

mod plot_canvas;
pub mod plot_contact;
pub mod plot_data;
mod plot_glyphs;
pub mod plot_mesh;
mod plot_page;
mod plot_png;
mod plot_style;
pub mod plot_timeline;
mod plots;
mod text;

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use ftloc_io::contact_json::LocateJson;
use ftloc_sim::experiment::{ExperimentConfig, PaperResults};
use plotters::chart::SeriesLabelPosition as Corner;

use crate::exit::RuntimeFailure;

/// The files a report consists of.
#[derive(Debug, Clone)]
pub struct ReportFiles {
    /// `report.md`.
    pub markdown: PathBuf,
    /// The PNG plots.
    pub plots: Vec<PathBuf>,
    /// `results.json`: every number of the run.
    pub json: PathBuf,
}

/// The plots: file name, title, x-axis description, legend corner.
const PLOTS: [(&str, &str, &str, Corner); 3] = [
    (
        "error_vs_spread.png",
        "Error against the spread of force directions",
        "half-angle of the friction cone the force wanders in (degrees)",
        Corner::UpperRight,
    ),
    (
        "error_vs_samples.png",
        "Error against the number of samples per press",
        "samples used per press (sample rate 100 Hz to 4 kHz)",
        Corner::LowerLeft,
    ),
    (
        "error_vs_noise.png",
        "Error against the sensor noise",
        "force noise standard deviation (N); torque noise scaled alike",
        Corner::UpperLeft,
    ),
];

/// Runs the source's experiments with `config` (`ftloc experiment paper`,
/// `ftloc demo`): the simulation with a note on stderr (`smoke`: the config
/// is [`ExperimentConfig::smoke`]), the report into
/// `out` ([`write_report`]; `command` is the command line it names), the
/// tables and where the files are on stdout. Returns the report's path.
///
/// # Errors
/// A simulation that fails, a report that cannot be written.
pub fn run_paper_experiment(
    config: &ExperimentConfig,
    smoke: bool,
    out: &Path,
    command: &str,
) -> anyhow::Result<PathBuf> {
    eprintln!(
        "ftloc: simulating the source's experiments ({} mode, seed {}, {} threads)...",
        if smoke {
            "smoke-test"
        } else if config.quick {
            "quick"
        } else {
            "full"
        },
        config.seed,
        config.threads
    );
    let start = Instant::now();
    let results = ftloc_sim::experiment::run(config)?;
    let wall = start.elapsed().as_secs_f64();
    let files = write_report(&results, out, wall, command)?;
    println!("{}", terminal_tables(&results));
    println!(
        "{} presses simulated and localized in {:.1} s.\nreport: {}\nplots:  {}\ndata:   {}",
        results.trials,
        wall,
        files.markdown.display(),
        files
            .plots
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        files.json.display()
    );
    Ok(files.markdown)
}

/// Writes `report.md`, the plots and `results.json` into `out_dir`.
///
/// # Errors
/// A file that cannot be written ([`RuntimeFailure`], exit 1).
pub fn write_report(
    results: &PaperResults,
    out_dir: &Path,
    wall_secs: f64,
    command: &str,
) -> anyhow::Result<ReportFiles> {
    fs::create_dir_all(out_dir)
        .map_err(|e| RuntimeFailure(format!("cannot create the folder {}: {e}", out_dir.display())))?;
    let sweeps = [&results.spread_sweep, &results.samples_sweep, &results.noise_sweep];
    let mut plots = Vec::new();
    for ((file, title, x_desc, corner), sweep) in PLOTS.iter().zip(sweeps) {
        let path = out_dir.join(file);
        plots::plot_sweep(&path, sweep, title, x_desc, corner.clone()).map_err(|e| RuntimeFailure(format!("{e:#}")))?;
        plots.push(path);
    }
    let markdown = out_dir.join("report.md");
    let names: Vec<&str> = PLOTS.iter().map(|(f, _, _, _)| *f).collect();
    let text = text::markdown(results, wall_secs, command, &names);
    fs::write(&markdown, text).map_err(|e| RuntimeFailure(format!("cannot write {}: {e}", markdown.display())))?;
    let json = out_dir.join("results.json");
    let body = serde_json::to_string_pretty(results).context("serialising the results")?;
    fs::write(&json, body + "\n").map_err(|e| RuntimeFailure(format!("cannot write {}: {e}", json.display())))?;
    Ok(ReportFiles { markdown, plots, json })
}

/// The tables as plain text for the terminal.
pub fn terminal_tables(results: &PaperResults) -> String {
    text::terminal(results)
}

/// The files of `ftloc locate --plot DIR`.
#[derive(Debug, Clone)]
pub struct PlotFiles {
    /// `DIR/timeline.png`.
    pub timeline: PathBuf,
    /// `DIR/contact-NN.png`, in the contacts' order.
    pub contacts: Vec<PathBuf>,
    /// `DIR/index.html`.
    pub index: PathBuf,
}

/// The picture of contact `number` (1-based): `contact-01.png` ...
/// `contact-99.png`, `contact-100.png` ...
pub fn contact_file_name(number: usize) -> String {
    format!("contact-{number:02}.png")
}

/// Whether `name` is a contact picture's name ([`contact_file_name`]).
fn is_contact_file_name(name: &str) -> bool {
    name.strip_prefix("contact-")
        .and_then(|rest| rest.strip_suffix(".png"))
        .is_some_and(|digits| digits.len() >= 2 && digits.bytes().all(|b| b.is_ascii_digit()))
}

/// Makes sure `--plot DIR` can be written before the log is read: creates
/// it if needed, checks a file can be made in it.
///
/// # Errors
/// A file in the way, a folder that cannot be created or written (a usage
/// error: exit 2), naming the folder and the fix.
pub fn prepare_plot_dir(dir: &Path) -> anyhow::Result<()> {
    let shown = dir.display();
    if dir.exists() && !dir.is_dir() {
        anyhow::bail!(
            "--plot {shown}: this is a file, not a folder; give a folder for the pictures (it is created if needed)"
        );
    }
    fs::create_dir_all(dir).map_err(|e| {
        anyhow::anyhow!("--plot {shown}: cannot create the folder: {e}; give a folder you can write to")
    })?;
    let probe = dir.join(".ftloc-plot-probe");
    fs::write(&probe, b"").map_err(|e| {
        anyhow::anyhow!("--plot {shown}: cannot write in the folder: {e}; give a folder you can write to")
    })?;
    let _ = fs::remove_file(&probe);
    Ok(())
}

/// Draws `timeline.png`, one `contact-NN.png` per contact (in parallel)
/// and `index.html` into `dir`, removing the contact pictures an earlier
/// run left there.
///
/// # Errors
/// A file that cannot be written or a drawing that fails
/// ([`RuntimeFailure`], exit 1).
pub fn write_locate_plots(dir: &Path, data: &plot_data::PlotData, json: &LocateJson) -> anyhow::Result<PlotFiles> {
    let failure = |e: anyhow::Error| anyhow::Error::new(RuntimeFailure(format!("--plot {}: {e:#}", dir.display())));
    prepare_plot_dir(dir)?;
    if let Ok(entries) = fs::read_dir(dir) {
        for entry in entries.flatten() {
            if entry.file_name().to_str().is_some_and(is_contact_file_name) {
                let _ = fs::remove_file(entry.path());
            }
        }
    }
    plots::register_font().map_err(failure)?;
    let timeline = dir.join("timeline.png");
    let names: Vec<String> = (1..=json.contacts.len()).map(contact_file_name).collect();
    let pairs: Vec<_> = data.contacts.iter().zip(&json.contacts).collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).clamp(1, 4);
    let results: Vec<anyhow::Result<()>> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|w| {
                let (pairs, names) = (&pairs, &names);
                scope.spawn(move || -> anyhow::Result<()> {
                    if w == 0 {
                        plot_timeline::draw_timeline(&dir.join("timeline.png"), data, json)?;
                    }
                    for (i, (plot, contact)) in pairs.iter().enumerate().skip(w).step_by(threads) {
                        plot_contact::draw_contact(&dir.join(&names[i]), i + 1, plot, contact, data, json)?;
                    }
                    Ok(())
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("a drawing thread panicked")))
            })
            .collect()
    });
    for r in results {
        r.map_err(failure)?;
    }
    let index = dir.join("index.html");
    let shown: Vec<String> = names.iter().take(pairs.len()).cloned().collect();
    fs::write(&index, plot_page::page(json, "timeline.png", &shown))
        .map_err(|e| failure(anyhow::anyhow!("cannot write {}: {e}", index.display())))?;
    Ok(PlotFiles {
        timeline,
        contacts: shown.iter().map(|n| dir.join(n)).collect(),
        index,
    })
}
