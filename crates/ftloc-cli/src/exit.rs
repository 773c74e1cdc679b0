//! Turning a command's outcome into an exit status and one line on stderr.
//!
//! Every error is handled here, once: its chain is printed on one line
//! (`ftloc: error: outer: cause: root cause`). Errors are bad input (exit 2)
//! unless they are a [`RuntimeFailure`] (exit 1).

use std::fmt;
use std::process::ExitCode;

/// A failure that is not the user's input: exit status 1 instead of 2
/// (a device that went silent, an output that cannot be written).
#[derive(Debug)]
pub struct RuntimeFailure(pub String);

impl fmt::Display for RuntimeFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RuntimeFailure {}

/// A file that cannot be opened or read: the message as the CLI prints it,
/// with the operating system's error kind kept for callers that map it to
/// their own error types (the Python module's `FileNotFoundError`).
#[derive(Debug)]
pub struct FileError {
    /// The operating system's error kind.
    pub kind: std::io::ErrorKind,
    /// The whole message (the path, the reason, the fix).
    pub message: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for FileError {}

/// An error chain on one line, as the CLI prints it after `ftloc: error: `.
pub fn one_line(err: &anyhow::Error) -> String {
    err.chain()
        .map(|e| e.to_string().replace('\n', " "))
        .collect::<Vec<_>>()
        .join(": ")
}

/// The one-line message of a clap usage error: clap's text without its usage
/// block, joined on one line, and where to look.
pub fn usage_message(err: &clap::Error) -> String {
    let text = err.to_string();
    let message = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ");
    let message = message.trim_start_matches("error: ");
    format!("{message}; see `ftloc --help` or `ftloc COMMAND --help`")
}

/// Prints the error chain of a failed command on one line and picks the exit
/// status: 0 on success, 1 for a [`RuntimeFailure`], 2 otherwise.
pub fn report(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("ftloc: error: {}", one_line(&err));
            if err.chain().any(|e| e.downcast_ref::<RuntimeFailure>().is_some()) {
                ExitCode::from(1)
            } else {
                ExitCode::from(2)
            }
        }
    }
}
