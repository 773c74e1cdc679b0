//! `ftloc locate FILE`: the command. The work (flags, the one pass over the
//! log, the JSON object, `--out`, `--plot`) is in [`crate::locate`], which
//! `ftloc demo` and the Python module call too; this prints its answer:
//! the warnings on stderr, the output on stdout (table, JSON or CSV).

pub use crate::locate::LocateArgs;
use crate::locate::output::{self, Format};
use crate::locate::{locate_file, warn_about_mcap_clock, write_plots};

/// Runs the command.
pub fn run(args: LocateArgs) -> anyhow::Result<()> {
    let format: Format = args.format.parse()?;
    let report = locate_file(&args)?;
    crate::output::print_warnings(&report.warnings);
    warn_about_mcap_clock(&args, &report, &mut |w| crate::output::warn(&w))?;
    if let Some(files) = write_plots(&args, &report)? {
        eprintln!(
            "ftloc: pictures written: {} ({} contact picture{}, timeline.png)",
            files.index.display(),
            files.contacts.len(),
            if files.contacts.len() == 1 { "" } else { "s" }
        );
    }
    crate::output::write_stdout(|out| output::write(out, format, &report.json, &report.summary))
}
