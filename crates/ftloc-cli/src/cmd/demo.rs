//! `ftloc demo`: the main job on built-in defaults. Runs the paper
//! experiment (quick mode) into a fresh folder, writes a simulated press
//! log beside it to try `ftloc locate` on, and the pictures of what
//! `ftloc locate --plot` sees in that log (`press/plot/index.html`).

use std::path::PathBuf;

use ftloc_sim::Scenario;

use clap::Parser as _;

use ftloc_sim::experiment::ExperimentConfig;

// `locate`'s work (the function `ftloc locate` and the Python module call)
// on the simulated log: outside `cmd/`, so no command imports another.
use crate::locate::{self, LocateArgs};
use crate::report::run_paper_experiment;

/// `ftloc locate`'s flags, parsed from words.
#[derive(Debug, clap::Parser)]
#[command(name = "ftloc locate", no_binary_name = true)]
struct LocateCommand {
    #[command(flatten)]
    args: LocateArgs,
}

/// Arguments of `ftloc demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output folder; default a fresh `./ftloc-demo-N`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run the full experiment (40 presses per sweep point) instead of the quick one.
    #[arg(long)]
    pub full: bool,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A tiny run that only exercises the plumbing (for tests of unoptimised builds).
    #[arg(long, hide = true)]
    pub smoke: bool,
}

/// The first `ftloc-demo-N` (N = 1, 2, ...) that does not exist yet.
fn fresh_folder() -> PathBuf {
    (1..)
        .map(|n| PathBuf::from(format!("ftloc-demo-{n}")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| PathBuf::from("ftloc-demo"))
}

/// Runs the command.
pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    let out = args.out.clone().unwrap_or_else(fresh_folder);
    let experiment = if args.smoke {
        ExperimentConfig::smoke(args.seed)
    } else {
        ExperimentConfig::new(args.seed, !args.full)
    };
    let command = format!("ftloc demo{}", if args.full { " --full" } else { "" });
    let report = run_paper_experiment(&experiment, args.smoke, &out, &command)?;
    let press_dir = out.join("press");
    let truth = crate::sim_log::write(&Scenario::by_name("press")?, args.seed, &press_dir)?;
    let plot_dir = press_dir.join("plot");
    let locate_args = LocateCommand::try_parse_from([
        press_dir.join("wrench.csv").into_os_string(),
        "--plot".into(),
        plot_dir.clone().into_os_string(),
    ])?
    .args;
    let located = locate::locate_file(&locate_args)?;
    let page = locate::write_plots(&locate_args, &located)?.map(|files| files.index);
    let ftloc = ftloc_command();
    let log = shell_word(&press_dir.join("wrench.csv").display().to_string());
    let truth_path = shell_word(&press_dir.join("truth.json").display().to_string());
    println!(
        "\nA simulated log to try ftloc locate on: {log} ({} presses of a probe; what really happened is in {truth_path}).\n  \
         {ftloc} locate {log}\n  {ftloc} locate {log} --truth {truth_path}\n  {ftloc} locate {log} --format json\n\n\
         The report: {}",
        truth.events.len(),
        report.display()
    );
    if let Some(page) = page {
        println!(
            "\nWhat ftloc saw in that log, as pictures (the timeline, one picture per contact, the table): {}\n\
             Open it in a browser; `--plot DIR` draws them for any log.",
            page.display()
        );
    }
    if ftloc != "ftloc" {
        println!(
            "(ftloc is not on your PATH: `cargo install --path crates/ftloc-cli --locked` in the repository puts it there.)"
        );
    }
    Ok(())
}

/// How to call this very program in a printed command: `ftloc` when that
/// name on the PATH is this executable, else its path (relative to the
/// current folder when inside it), so that the commands run as shown.
fn ftloc_command() -> String {
    let Ok(exe) = std::env::current_exe().and_then(|p| p.canonicalize()) else {
        return "ftloc".into();
    };
    let on_path = std::env::var_os("PATH").is_some_and(|paths| {
        std::env::split_paths(&paths)
            .any(|dir| dir.join("ftloc").canonicalize().is_ok_and(|candidate| candidate == exe))
    });
    if on_path {
        return "ftloc".into();
    }
    let shown = std::env::current_dir()
        .ok()
        .and_then(|cwd| cwd.canonicalize().ok())
        .and_then(|cwd| exe.strip_prefix(cwd).ok().map(std::path::Path::to_path_buf))
        .unwrap_or_else(|| exe.clone());
    shell_word(&shown.display().to_string())
}

/// `text` quoted for a POSIX shell when it needs it.
fn shell_word(text: &str) -> String {
    if !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+,:=@".contains(c))
    {
        text.to_owned()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}
