//! The `ftloc` command as a library: every subcommand's arguments and `run`
//! ([`cmd`]), and the locate and calibrate orchestration that returns the
//! JSON objects instead of printing them ([`locate::locate`],
//! [`cmd::calibrate::calibrate`]), so that the binary and the Python module
//! (`crates/ftloc-py`) produce their answers from the same functions.
//!
//! Errors are `anyhow` chains whose one-line form ([`exit::one_line`]) is
//! the CLI's message; [`exit::FileError`], [`exit::RuntimeFailure`] and the
//! I/O errors in the chain say which of them are about files.

// The doc comments of the clap argument structs are the `--help` text, written
// for a terminal (`HOST[:PORT]`, `<cfgcpf>`), not rustdoc markup.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]
#![warn(missing_docs)]

pub mod cmd;
pub mod exit;
pub mod input;
pub mod interrupt;
pub mod locate;
pub mod output;
pub mod report;
pub mod sidecar;
pub mod sim_log;
pub mod start_time;
pub mod stream;
pub mod text_table;
pub mod warning;
