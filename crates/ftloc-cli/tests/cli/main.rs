//! The integration tests of `ftloc-cli` in one test binary (the layout of nalgebra
//! and ripgrep: one link of the crate instead of one per file). Each former
//! `tests/NAME.rs` is the module `NAME` (`tests/cli/NAME.rs`): run one with
//! `cargo test -p ftloc-cli --test cli NAME::`. The support modules are declared
//! once, here.
//!
//! `tests/ros2_live.rs` stays its own binary: it needs the `ros2-live` feature
//! (`required-features` in Cargo.toml) and runs its DDS peer in a network
//! namespace.

#[path = "../../../ftloc-io/tests/bag_support/mod.rs"]
mod bag_support;
#[path = "../interop_support/mod.rs"]
mod interop_support;
#[path = "../live_support/mod.rs"]
mod live_support;
#[path = "../../../ftloc-io/tests/motion_support/mod.rs"]
mod motion_support;
#[path = "../scenario_support/mod.rs"]
mod scenario_support;
#[path = "../venv_support/mod.rs"]
mod venv_support;

mod bad_input;
mod bag_cli;
mod bag_interop;
mod calibrate_motion;
mod calibrate_short_poses;
mod calibrate_simulated;
mod contract_bag_errors;
mod contract_live_args;
mod contract_paper_std;
mod docs_commands;
mod independent_logs;
mod independent_motion;
mod independent_mujoco;
mod interop_csv;
mod interop_netft;
mod live_interrupt;
mod live_netft;
mod live_sequences;
mod live_sustained;
mod locate_bag;
mod locate_formats;
mod locate_inputs;
mod locate_motion;
mod locate_scenarios;
mod locate_simulated;
mod locate_truth;
mod motion_scenarios;
mod plot;
mod ros2_args;
mod sim_experiment;
mod sim_simulate;
mod tool_mesh;
