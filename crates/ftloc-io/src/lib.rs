//! Wrench log readers and writers, sensor drivers, and the JSON output types
//! of ftloc.
#![warn(missing_docs)]

pub mod bag;
pub mod contact_json;
pub mod csv_log;
pub mod error;
pub mod motion;
pub mod netft;
pub mod payload_json;
pub mod read_ahead;
