//! The tool's payload (mass, centre of mass, inertia, sensor biases), the
//! wrench it adds to the reading at rest and in motion, and its
//! identification from static poses ([`static_poses`]) or from free motion
//! ([`dynamic`]).
//!
//! # Sign convention
//! The reading is the wrench the environment exerts on the tool (the crate's
//! convention): at rest the tool's weight reads `m g`, gravity pointing down
//! in the world, and a contact force adds to it.
//!
//! # Model
//! The sensor frame S moves: its origin has acceleration `a` and S has
//! angular velocity `ω` and angular acceleration `α` (all in S). Let
//! `γ = g - a` be the gravito-inertial acceleration of the origin in S (an
//! accelerometer at the origin reads the specific force `a - g = -γ`; at rest
//! `γ = g = Rᵀ g_w`, `R = world_from_sensor`). Newton and Euler for a rigid
//! tool of mass `m`, centre of mass `c` and inertia `I_c` about it (S axes)
//! give the reading with no contact
//!
//! ```text
//! f = f_b + m (γ - α × c - ω × (ω × c))          = f_b + m (g - a_c)
//! τ = τ_b + c × (f - f_b) - I_c α - ω × (I_c ω)
//! ```
//!
//! (`a_c` the acceleration of the centre of mass; `f_b`, `τ_b` the sensor's
//! biases). At rest this is the static model `f = f_b + m g`,
//! `τ = τ_b + c × m g`. With the inertia about the sensor origin,
//! `I_o = I_c + m (|c|² I - c cᵀ)`, the same wrench is **linear** in the ten
//! inertial parameters `(m, m c, I_o)` and the six biases:
//!
//! ```text
//! f = m γ - α × (m c) - ω × (ω × (m c)) + f_b
//! τ = (m c) × γ - I_o α - ω × (I_o ω) + τ_b
//! ```
//!
//! which is what [`dynamic`] identifies by least squares (Atkeson, An and
//! Hollerbach 1986; Kubus, Kröger and Wahl 2008).
//!
//! # References
//! * C. G. Atkeson, C. H. An, J. M. Hollerbach, "Estimation of inertial
//!   parameters of manipulator loads and links", IJRR 5(3), 1986.
//! * D. Kubus, T. Kröger, F. M. Wahl, "On-line estimation of inertial
//!   parameters using a recursive total least-squares approach", IROS 2008.
//! * W. Khalil, E. Dombre, *Modeling, Identification and Control of Robots*,
//!   Hermes Penton, 2002, ch. 12 (payload identification).

pub mod block_means;
pub mod dynamic;
pub mod static_poses;

use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3};

pub use static_poses::{
    PayloadFit, ShortStretches, StaticPose, StaticPoseConfig, StaticPoseFinder, calibrate, find_static_poses,
};

use crate::error::{CoreError, Result, ensure_finite};
use crate::motion::Kinematics;
use crate::sample::Sample;
use crate::wrench::Wrench;

/// Standard gravity in a z-up world frame (m/s²), the default of the
/// payload JSON.
pub const STANDARD_GRAVITY_WORLD: Vector3<f64> = Vector3::new(0.0, 0.0, -9.80665);

/// Smallest RMS spread (as a fraction of `|g|`, about 2°) of the gravity
/// directions, in each of their two leading principal directions, that
/// [`calibrate`] accepts.
pub const MIN_GRAVITY_SPREAD: f64 = 0.035;

/// Largest condition number of the column-normalised design matrix that
/// [`calibrate`] accepts.
pub const MAX_CONDITION_NUMBER: f64 = 1e8;

/// The tool on the sensor: mass, centre of mass, inertia and the sensor's
/// bias (the fields of the payload JSON).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    /// Tool mass (kg), `>= 0`.
    pub mass_kg: f64,
    /// Centre of mass in the sensor frame (m).
    pub com_m: Point3<f64>,
    /// Force reading with no load (N, sensor frame).
    pub force_bias_n: Vector3<f64>,
    /// Torque reading with no load (N·m, sensor frame).
    pub torque_bias_n_m: Vector3<f64>,
    /// Gravity in the world frame (m/s²), default [`STANDARD_GRAVITY_WORLD`].
    pub gravity_world: Vector3<f64>,
    /// Inertia tensor about the centre of mass, sensor axes (kg·m²);
    /// `None` when unknown (the rotational terms `I α + ω × I ω` are then
    /// left in the data).
    pub inertia_kgm2: Option<Matrix3<f64>>,
}

impl Default for Payload {
    /// No tool, no bias, standard gravity.
    fn default() -> Self {
        Self {
            mass_kg: 0.0,
            com_m: Point3::origin(),
            force_bias_n: Vector3::zeros(),
            torque_bias_n_m: Vector3::zeros(),
            gravity_world: STANDARD_GRAVITY_WORLD,
            inertia_kgm2: None,
        }
    }
}

impl Payload {
    /// Checks that every field is finite, the mass is not negative and the
    /// inertia (when given) is symmetric with non-negative eigenvalues.
    ///
    /// # Errors
    /// [`CoreError::NonFinite`] or [`CoreError::InvalidConfig`].
    pub fn validate(&self) -> Result<()> {
        if !self.mass_kg.is_finite() {
            return Err(CoreError::NonFinite {
                what: "payload mass_kg",
            });
        }
        if self.mass_kg < 0.0 {
            return Err(CoreError::InvalidConfig {
                name: "mass_kg",
                value: self.mass_kg.to_string(),
                reason: "a mass must be >= 0",
            });
        }
        ensure_finite(&self.com_m.coords, "payload com_m")?;
        ensure_finite(&self.force_bias_n, "payload force_bias_n")?;
        ensure_finite(&self.torque_bias_n_m, "payload torque_bias_nm")?;
        ensure_finite(&self.gravity_world, "payload gravity_world")?;
        if let Some(i) = &self.inertia_kgm2 {
            if !i.iter().all(|x| x.is_finite()) {
                return Err(CoreError::NonFinite {
                    what: "payload inertia_kgm2",
                });
            }
            let scale = i.abs().max().max(f64::MIN_POSITIVE);
            if (i - i.transpose()).abs().max() > 1e-6 * scale {
                return Err(CoreError::InvalidConfig {
                    name: "inertia_kgm2",
                    value: format!("{:?}", i.as_slice()),
                    reason: "an inertia tensor is symmetric",
                });
            }
            if i.symmetric_eigenvalues().min() < -1e-9 * scale {
                return Err(CoreError::InvalidConfig {
                    name: "inertia_kgm2",
                    value: format!("{:?}", i.as_slice()),
                    reason: "an inertia tensor has no negative eigenvalue",
                });
            }
        }
        Ok(())
    }

    /// Gravity in the sensor frame, `Rᵀ g_w` (m/s²).
    pub fn gravity_in_sensor(&self, world_from_sensor: &UnitQuaternion<f64>) -> Vector3<f64> {
        world_from_sensor.inverse_transform_vector(&self.gravity_world)
    }

    /// The reading of the tool at rest at this orientation, with no contact:
    /// `f = f_b + m Rᵀ g`, `τ = τ_b + c × (m Rᵀ g)`.
    pub fn wrench_in_sensor(&self, world_from_sensor: &UnitQuaternion<f64>) -> Wrench {
        self.inertial_wrench(&Kinematics::at_rest(self.gravity_in_sensor(world_from_sensor)))
    }

    /// The reading of the tool in motion with no contact (module docs):
    /// biases plus its gravito-inertial wrench. Without an inertia tensor the
    /// `I α + ω × I ω` terms are left out.
    pub fn inertial_wrench(&self, k: &Kinematics) -> Wrench {
        let c = self.com_m.coords;
        let (w, alpha) = (k.angular_velocity_in_sensor, k.angular_acceleration_in_sensor);
        let load = self.mass_kg * (k.gravito_inertial_in_sensor - alpha.cross(&c) - w.cross(&w.cross(&c)));
        let mut torque = self.torque_bias_n_m + c.cross(&load);
        if let Some(i) = &self.inertia_kgm2 {
            torque -= i * alpha + w.cross(&(i * w));
        }
        Wrench::new(self.force_bias_n + load, torque)
    }

    /// The inertia tensor about the sensor origin,
    /// `I_o = I_c + m (|c|² I - c cᵀ)` (parallel axes), when known.
    pub fn inertia_about_origin(&self) -> Option<Matrix3<f64>> {
        let c = self.com_m.coords;
        self.inertia_kgm2
            .map(|i| i + self.mass_kg * (Matrix3::identity() * c.norm_squared() - c * c.transpose()))
    }

    /// The sample's wrench with bias and tool gravity removed (the contact
    /// wrench), for a sample at rest with an orientation.
    ///
    /// # Errors
    /// [`CoreError::MissingOrientation`] when the sample has no orientation.
    pub fn compensate(&self, sample: &Sample) -> Result<Wrench> {
        let q = sample.world_from_sensor.ok_or(CoreError::MissingOrientation {
            time_secs: sample.time_secs,
        })?;
        Ok(sample.wrench - self.wrench_in_sensor(&q))
    }
}
