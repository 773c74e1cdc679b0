//! The integration tests of `ftloc-io` in one test binary (the layout of nalgebra
//! and ripgrep: one link of the crate instead of one per file). Each former
//! `tests/NAME.rs` is the module `NAME` (`tests/io_suite/NAME.rs`): run one with
//! `cargo test -p ftloc-io --test io_suite NAME::`. The support modules are declared
//! once, here.

#[path = "../bag_support/mod.rs"]
mod bag_support;
#[path = "../motion_support/mod.rs"]
mod motion_support;

mod bag_corrupt;
mod bag_motion;
mod bag_prop;
mod bag_read;
mod bag_write;
mod csv_arbitrary_bytes;
mod csv_motion;
mod csv_reader;
mod netft_emulator;
