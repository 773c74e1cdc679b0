//! # ftloc-sim: seeded simulation of contacts seen by a wrist F/T sensor
//!
//! Produces wrench logs with their truth, for tests, benchmarks and the
//! reproduction of the source's experiments. Same seed, same bytes, on any
//! machine: the random numbers come from the crate's own xoshiro256**
//! ([`rng`]) and every transcendental function from the pure-Rust `libm`
//! ([`dmath`]).
//!
//! ## What is simulated
//! * tools ([`tool`]): a ball-tip probe, a box gripper, a cylinder, with
//!   contact sites on tips, faces, edges and sides;
//! * contact events ([`event`]): quasi-static presses, taps, impacts and
//!   press-and-holds, the force direction wandering inside a friction cone,
//!   deformation (the contact point migrates with the load), a second
//!   simultaneous contact, a log that starts in contact;
//! * persistent loads ([`load`]): a cable that catches and keeps pulling;
//! * the wrist ([`motion`]): fixed, moving through orientations, or
//!   translating back and forth between contacts, or turning and
//!   translating through poses, with the tool's gravity and inertial wrench
//!   (mass, centre of mass, inertia tensor: [`payload`]);
//! * motion data ([`imu`]): an IMU at the sensor origin (accelerometer and
//!   gyro with their noise) and the sensor's pose, as log columns;
//! * the sensor ([`sensor`]): datasheet presets (ATI Nano17, Mini45, Gamma,
//!   Robotiq FT 300), noise, quantisation, range and saturation, bias and
//!   drift, cross-talk, optional low-pass; faults: spikes (on every axis or
//!   on one, random or at fixed times) and dropped samples.
//!
//! ## Use
//! ```
//! use ftloc_sim::{Scenario, simulate};
//!
//! let scenario = Scenario::by_name("press")?;
//! let out = simulate(&scenario, 42)?;
//! assert_eq!(out.samples.len(), out.clean.len());
//! let first = &out.truth.events[0];
//! assert!(first.t_start >= 0.3, "quiet lead-in for the bias");
//! // The noise-free contact wrench obeys m = p × f at the truth's point.
//! let c = out.clean.iter().find(|c| c.event == Some(0)).unwrap();
//! let p = nalgebra::Vector3::from(first.point_in_sensor);
//! assert!((c.contact.torque - p.cross(&c.contact.force)).norm() < 1e-12);
//! # Ok::<(), ftloc_sim::SimError>(())
//! ```
//! `ftloc simulate SCENARIO --seed N --out DIR` writes the same thing as
//! `DIR/wrench.csv` ([`csv`]) and `DIR/truth.json` ([`truth`]).
//!
//! ## Conventions
//! As in `ftloc-core`: the wrench the environment exerts on the tool, in the
//! sensor frame, torque about its origin (`m = p × f`); `world_from_sensor`
//! rotates sensor-frame vectors into the world frame; SI units.

#![warn(missing_docs)]

pub mod bound;
pub mod csv;
pub mod dmath;
pub mod error;
pub mod event;
pub mod experiment;
pub mod imu;
pub mod load;
pub mod motion;
pub mod payload;
pub mod rng;
pub mod scenario;
pub mod sensor;
pub mod simulate;
pub mod stl;
pub mod tool;
pub mod truth;

pub use csv::{CsvWriter, write_csv};
pub use error::{Result, SimError};
pub use event::{ContactSpec, EventSpec, ForceProfile};
pub use imu::ImuModel;
pub use load::LoadSpec;
pub use motion::{Motion, PoseWaypoint};
pub use payload::{MassProperties, PayloadJson};
pub use scenario::{ColumnStyle, Faults, OutputFormat, OutputTorqueUnit, Scenario, SpikeShape, SpikeSpec};
pub use sensor::{SENSOR_PRESETS, SensorModel};
pub use simulate::{CleanSample, PointForce, SimOutput, SimStep, Simulator, simulate};
pub use tool::{Site, Tool};
pub use truth::{EventTruth, Truth};
