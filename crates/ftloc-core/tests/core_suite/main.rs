//! The integration tests of `ftloc-core` in one test binary (the layout of nalgebra
//! and ripgrep: one link of the crate instead of one per file). Each former
//! `tests/NAME.rs` is the module `NAME` (`tests/core_suite/NAME.rs`): run one with
//! `cargo test -p ftloc-core --test core_suite NAME::`. The support modules are declared
//! once, here.
//!
//! Two tests stay their own binaries: `tests/pipeline_alloc.rs` and
//! `tests/streaming_alloc.rs` install a counting global allocator (one per
//! process) and count the allocations of the per-sample paths, which the other
//! tests running in parallel threads of this binary would add to.

#[path = "../common/mod.rs"]
mod common;
#[path = "../pipeline_common/mod.rs"]
mod pipeline_common;
#[path = "../streaming_support/mod.rs"]
mod streaming_support;

mod events_properties;
mod lsq_reference;
mod monte_carlo;
mod paper;
mod pipeline_events;
mod pipeline_locate;
mod pipeline_motion;
mod pipeline_payload;
mod properties;
mod recovery;
mod robust;
mod streaming_estimator;
mod streaming_matches_locator;
mod streaming_warm_start;
mod surface;
