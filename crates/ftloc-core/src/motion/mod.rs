//! How the sensor moves: the kinematics that the payload model
//! ([`crate::payload`]) needs to remove the tool's own gravito-inertial
//! wrench, from what a log carries.
//!
//! Per sample, [`Kinematics`] holds, all in the sensor frame S:
//! the gravito-inertial acceleration of the sensor origin `γ = g - a`
//! (m/s²), the angular velocity `ω` (rad/s) and the angular acceleration `α`
//! (rad/s²). [`KinematicsTracker`] derives them from, in order of preference:
//!
//! * **an IMU at the sensor origin** ([`crate::sample::ImuReading`]): the
//!   accelerometer reads the specific force `a - g`, so `γ` is its negative
//!   (no orientation needed); `ω` is the gyro; `α` its derivative;
//! * **the sensor's pose** (position and `world_from_sensor`): the origin's
//!   world acceleration `ä`, and `ω = 2 vec(q* ⊗ q̇)`,
//!   `α = 2 vec(q* ⊗ q̈)` (body rates; `q* ⊗ q̇` has no other part for a
//!   unit quaternion, and the derivative of `2 vec(q* ⊗ q̇)` is
//!   `2 vec(q* ⊗ q̈)` since `q̇* ⊗ q̇` is real), then `γ = Rᵀ (g_w - ä)`;
//! * **the orientation alone** (a still wrist): `γ = Rᵀ g_w`, `ω = α = 0`,
//!   the static model.
//!
//! The derivatives come from a local quadratic fit on the samples' own
//! times ([`differentiator`], Savitzky-Golay): centred (half a window late)
//! for logs, causal (no delay, a little lag and more noise) for control
//! loops. The differentiator's window is `window_secs` (default 0.05 s, so a
//! 100 Hz pose stream interpolated to 1 kHz wrench stamps still spans five of
//! its samples).
//!
//! [`Compensator`] subtracts the payload's wrench for those kinematics from
//! each sample: what remains is the contact wrench.

pub mod compensator;
pub mod differentiator;
pub mod tracker;

use nalgebra::{Point3, SVector, UnitQuaternion, Vector3, Vector4};

pub use compensator::Compensator;
pub use differentiator::{Derivatives, Differentiator};
pub use tracker::{KinematicsTracker, MotionConfig, MotionSource};

/// The motion of the sensor frame at one instant, in the sensor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// `γ = g - a`: gravity minus the origin's acceleration (m/s²); the
    /// negative of what an accelerometer at the origin reads.
    pub gravito_inertial_in_sensor: Vector3<f64>,
    /// Angular velocity `ω` (rad/s).
    pub angular_velocity_in_sensor: Vector3<f64>,
    /// Angular acceleration `α` (rad/s²).
    pub angular_acceleration_in_sensor: Vector3<f64>,
}

impl Kinematics {
    /// A still sensor under gravity `g` (sensor frame).
    pub fn at_rest(gravity_in_sensor: Vector3<f64>) -> Self {
        Self {
            gravito_inertial_in_sensor: gravity_in_sensor,
            angular_velocity_in_sensor: Vector3::zeros(),
            angular_acceleration_in_sensor: Vector3::zeros(),
        }
    }
}

/// A pose as the 7-vector the differentiators take, `[p; q]` (`q`'s
/// coordinates `i, j, k, w`), with `q`'s sign chosen continuous with
/// `last` (`q` and `−q` are one rotation; a jump between them would be a
/// huge false derivative), which it updates.
pub fn pose_vector(
    last: &mut Option<Vector4<f64>>,
    position: &Point3<f64>,
    orientation: &UnitQuaternion<f64>,
) -> SVector<f64, 7> {
    let mut q = orientation.into_inner().coords;
    if last.is_some_and(|l| l.dot(&q) < 0.0) {
        q = -q;
    }
    *last = Some(q);
    SVector::<f64, 7>::from_iterator(position.iter().copied().chain(q.iter().copied()))
}
