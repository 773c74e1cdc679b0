//! `ftloc experiment paper`: the source's three experiments in simulation,
//! with a Markdown report, PNG plots and the tables on the terminal.

use std::path::PathBuf;

use ftloc_sim::experiment::ExperimentConfig;

use crate::report::run_paper_experiment;

/// Arguments of `ftloc experiment`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Writes OUT/report.md (tables, distance from the Cramér–Rao bound, when the \
source's sub-millimetre claims hold), OUT/error_vs_*.png and OUT/results.json; prints the tables."
)]
pub struct ExperimentArgs {
    /// The experiment: `paper` (the source's Tables 1-3 plus sweeps).
    #[arg(value_parser = ["paper"])]
    pub experiment: String,
    /// Output folder (created if missing); default `./ftloc-experiment-paper`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// 10 presses per sweep point instead of 40 (the tables keep their sizes).
    #[arg(long)]
    pub quick: bool,
    /// Master seed: the same seed gives the same report.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores; the results do not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// A tiny run that only exercises the plumbing (for tests of unoptimised builds).
    #[arg(long, hide = true)]
    pub smoke: bool,
}

/// Runs the experiment of `args` into its folder (`command` is the command
/// line the report names) and returns the report's path.
///
/// # Errors
/// A bad `--threads`, a simulation that fails, a report that cannot be
/// written.
fn run_command(args: &ExperimentArgs, command: &str) -> anyhow::Result<PathBuf> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("ftloc-experiment-{}", args.experiment)));
    let mut config = if args.smoke {
        ExperimentConfig::smoke(args.seed)
    } else {
        ExperimentConfig::new(args.seed, args.quick)
    };
    if let Some(t) = args.threads {
        anyhow::ensure!(t >= 1, "--threads must be at least 1");
        config.threads = t;
    }
    run_paper_experiment(&config, args.smoke, &out, command)
}

/// Runs the command.
pub fn run(args: ExperimentArgs) -> anyhow::Result<()> {
    let mut command = format!("ftloc experiment {} --seed {}", args.experiment, args.seed);
    if args.quick {
        command.push_str(" --quick");
    }
    if args.smoke {
        command.push_str(" --smoke");
    }
    run_command(&args, &command).map(|_| ())
}
