//! What the commands print, written once: the answer on stdout (a closed
//! pipe, as in `ftloc locate log.csv | head`, is no error; any other write
//! failure is a [`RuntimeFailure`], exit 1), an output file or stdout
//! ([`write_to`]), and the warnings on stderr (`ftloc: warning: ...`, one
//! line each).

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use crate::exit::RuntimeFailure;

/// Runs `body` on stdout (locked, flushed at the end).
///
/// # Errors
/// A write that fails for another reason than a closed pipe.
pub fn write_stdout(body: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> anyhow::Result<()> {
    let mut out = io::stdout().lock();
    finish(body(&mut out).and_then(|()| out.flush()))
}

/// Runs `body` on a new file at `path` (replaced if it exists), or on
/// stdout without one.
///
/// # Errors
/// A file that cannot be created, a write that fails (not a closed stdout).
pub fn write_to(path: Option<&Path>, body: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> anyhow::Result<()> {
    let Some(path) = path else {
        return write_stdout(body);
    };
    let file =
        File::create(path).map_err(|e| RuntimeFailure(format!("{}: cannot create the output: {e}", path.display())))?;
    let mut w = BufWriter::new(file);
    finish(body(&mut w).and_then(|()| w.flush()))
}

/// Prints `value` as pretty JSON with one trailing newline on stdout.
///
/// # Errors
/// As [`write_stdout`].
pub fn print_json(value: &impl serde::Serialize) -> anyhow::Result<()> {
    write_stdout(|out| {
        serde_json::to_writer_pretty(&mut *out, value).map_err(json_io_error)?;
        writeln!(out)
    })
}

/// The result of a write: a closed pipe is a reader that has seen enough.
fn finish(written: io::Result<()>) -> anyhow::Result<()> {
    match written {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(RuntimeFailure(format!("cannot write the output: {e}")).into()),
    }
}

/// A serde_json write error as an I/O error of the same kind (so that a
/// closed pipe is recognised as one).
pub fn json_io_error(e: serde_json::Error) -> io::Error {
    match e.io_error_kind() {
        Some(kind) => io::Error::new(kind, e),
        None => io::Error::other(e),
    }
}

/// Prints one warning on stderr, on one line.
pub fn warn(warning: &str) {
    eprintln!("ftloc: warning: {}", warning.replace('\n', " "));
}

/// Prints warnings on stderr, one line each.
pub fn print_warnings(warnings: &[crate::warning::Warning]) {
    for w in warnings {
        warn(&w.text);
    }
}
