//! # ftloc-core: where was the tool touched?
//!
//! The math of locating a contact on a robot's end-effector from the wrench
//! stream of a six-axis force/torque sensor, with no model of the contact
//! surface. No I/O; `nalgebra` and `thiserror` only.
//!
//! ## Conventions
//! * A [`Wrench`] is the force (N) and torque (N·m) that the environment
//!   exerts on the tool, in the sensor frame S, torque about S's origin.
//! * A point contact at `p` (m, in S) gives `m = p × f`.
//! * Frames are named in variables: `point_in_sensor`, `world_from_sensor`
//!   (maps sensor-frame vectors into the world frame). SI units, radians
//!   internally, degrees only in names ending in `_deg`.
//!
//! ## The idea
//! One wrench fixes only its line of action ([`LineOfAction`]); the wrenches
//! of one collision change direction over time and their lines meet at the
//! contact. [`lsq`] solves for that point in closed form (a 3×3 system from
//! running sums), with covariance, errors-in-variables bias correction and
//! an observability test; [`paper`] is the source method (projected-line
//! intersection plus minimum-error search) as a baseline; [`robust`] survives
//! outliers; [`surface`] holds the "traditional" known-geometry baselines.
//!
//! ```
//! use ftloc_core::{Wrench, NoiseModel, lsq};
//! use nalgebra::{Point3, Vector3};
//!
//! let contact = Point3::new(0.01, -0.02, 0.15);
//! let forces = [Vector3::new(0.0, 0.0, -5.0), Vector3::new(2.0, 0.0, -5.0), Vector3::new(0.0, 2.0, -5.0)];
//! let wrenches: Vec<Wrench> = forces.iter().map(|f| Wrench::from_point_force(&contact, f)).collect();
//! let config = lsq::LsqConfig::new(NoiseModel::isotropic(0.01, 0.001)?);
//! let estimate = lsq::estimate(&wrenches, &config)?;
//! let fix = estimate.fix.expect("three non-parallel forces fix the point");
//! assert!((fix.point - contact).norm() < 1e-3);
//! # Ok::<(), ftloc_core::CoreError>(())
//! ```
//!
//! ## References
//! * J. K. Salisbury, "Interpretation of contact geometries from force
//!   measurements", Robotics Research, 1984.
//! * A. Bicchi, J. K. Salisbury, D. L. Brock, "Contact sensing from force
//!   measurements", IJRR 12(3), 1993.
//! * K. Kitagaki, T. Ogasawara, T. Suehiro, "Methods to detect contact state
//!   by force sensing in an edge mating task", ICRA 1993.
//! * Y. Karayiannidis, C. Smith, F. Vina, D. Kragic, "Online contact point
//!   estimation for uncalibrated tool use", ICRA 2014.
//! * The source work: a self-constrained collision position detection method
//!   for robot end-effectors with a six-axis force/torque sensor (projection
//!   of lines of action and minimum-error search).

#![warn(missing_docs)]

pub mod contact;
pub mod error;
pub mod estimate;
pub mod events;
pub mod line;
pub mod lsq;
pub mod moments;
pub mod motion;
pub mod noise;
pub mod noise_estimate;
pub mod paper;
pub mod payload;
pub mod pipeline;
pub mod preprocess;
pub mod robust;
pub mod sample;
pub mod streaming;
pub mod surface;
#[cfg(test)]
mod test_support;
pub mod wrench;

pub use contact::{ContactFlag, ContactFlags, ContactResult, MeanWrench};
pub use error::{CoreError, Result};
pub use estimate::{Diagnostics, Estimate, PointFix};
pub use events::{DetectorStatus, EventConfig, EventDetector, Segmenter};
pub use line::{ClosestPoints, LineOfAction, closest_points};
pub use moments::WrenchMoments;
pub use noise::NoiseModel;
pub use payload::{Payload, PayloadFit, StaticPose, StaticPoseConfig, StaticPoseFinder};
pub use pipeline::{ContactLocator, LocateConfig, Method, Tapped, locate_all};
pub use sample::{ImuReading, Sample, SampleCheck};
pub use wrench::Wrench;

#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
