//! The integration tests of `ftloc-sim` in one test binary (the layout of nalgebra
//! and ripgrep: one link of the crate instead of one per file). Each former
//! `tests/NAME.rs` is the module `NAME` (`tests/sim_suite/NAME.rs`): run one with
//! `cargo test -p ftloc-sim --test sim_suite NAME::`.

mod determinism;
mod experiment;
mod motion_data;
mod noise_statistics;
mod robot_logs;
mod round_trip;
mod truth_consistency;
