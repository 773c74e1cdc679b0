//! The tool's mass properties: gravity and the inertial wrench it adds to
//! the sensor reading.
//!
//! # Model
//! With `R = world_from_sensor`, tool mass `m`, centre of mass `c` (sensor
//! frame), inertia `I_c` about the centre of mass (sensor axes), angular
//! velocity `ω` and acceleration `α` of the sensor frame (sensor axes) and the
//! acceleration `a` of the sensor origin (sensor axes), the tool obeys
//! Newton–Euler; the wrench the sensor reports (environment on tool,
//! gravity counted as environment, inertia as d'Alembert terms) is
//!
//! ```text
//! f = f_contact + m Rᵀ g − m a_c,            a_c = a + α × c + ω × (ω × c)
//! τ = τ_contact + c × (m Rᵀ g) − c × (m a_c) − (I_c α + ω × I_c ω)
//! ```
//!
//! (Siciliano & Khatib, *Springer Handbook of Robotics*, ch. 2; the payload
//! identification of Atkeson, An & Hollerbach, IJRR 5(3), 1986.)

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use ftloc_core::Wrench;

use crate::error::{Result, SimError};

/// Standard gravity in the world frame (m/s²): `[0, 0, -9.80665]`.
pub const GRAVITY_WORLD: [f64; 3] = [0.0, 0.0, -9.80665];

/// Mass properties of the tool below the sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MassProperties {
    /// Mass (kg); 0 for a weightless tool.
    pub mass_kg: f64,
    /// Centre of mass in the sensor frame (m).
    pub com_m: Vector3<f64>,
    /// Inertia tensor about the centre of mass, sensor axes (kg·m²):
    /// written as its rows `[[Ixx, Ixy, Ixz], [Iyx, Iyy, Iyz], [Izx, Izy,
    /// Izz]]`; a three-vector (principal moments along the sensor axes, the
    /// form of older truth files) reads as a diagonal tensor.
    #[serde(with = "inertia_rows")]
    pub inertia_kgm2: Matrix3<f64>,
    /// Gravity in the world frame (m/s²).
    pub gravity_world: Vector3<f64>,
}

impl MassProperties {
    /// A tool of `mass_kg` with centre of mass `com_m`, inertia of a solid
    /// cylinder of radius 2 cm and length `2 |com_z|` about it.
    pub fn new(mass_kg: f64, com_m: Vector3<f64>) -> Self {
        let r: f64 = 0.02;
        let l = (2.0 * com_m.z.abs()).max(0.02);
        let i_axis = 0.5 * mass_kg * r * r;
        let i_trans = mass_kg * (3.0 * r * r + l * l) / 12.0;
        Self {
            mass_kg,
            com_m,
            inertia_kgm2: Matrix3::from_diagonal(&Vector3::new(i_trans, i_trans, i_axis)),
            gravity_world: Vector3::from(GRAVITY_WORLD),
        }
    }

    /// The same payload with the inertia tensor `inertia_kgm2` (about the
    /// centre of mass, sensor axes, kg·m²).
    pub fn with_inertia(mut self, inertia_kgm2: Matrix3<f64>) -> Self {
        self.inertia_kgm2 = inertia_kgm2;
        self
    }

    /// A solid box of `mass_kg` and edge lengths `edges_m` (its own axes)
    /// centred at `com_m`, its axes turned by `sensor_from_box` against the
    /// sensor's: `I_c = R diag(m (b² + c²) / 12, ...) Rᵀ`, a full tensor
    /// with products of inertia unless the box is aligned.
    pub fn solid_box(
        mass_kg: f64,
        com_m: Vector3<f64>,
        edges_m: Vector3<f64>,
        sensor_from_box: &UnitQuaternion<f64>,
    ) -> Self {
        let (a, b, c) = (edges_m.x * edges_m.x, edges_m.y * edges_m.y, edges_m.z * edges_m.z);
        let principal = Matrix3::from_diagonal(&(Vector3::new(b + c, a + c, a + b) * (mass_kg / 12.0)));
        let r = sensor_from_box.to_rotation_matrix().into_inner();
        let inertia = r * principal * r.transpose();
        // Exactly symmetric (the product rounds each side on its own).
        let inertia = (inertia + inertia.transpose()) * 0.5;
        Self::new(mass_kg, com_m).with_inertia(inertia)
    }

    /// No mass at all.
    pub fn none() -> Self {
        Self::new(0.0, Vector3::zeros())
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] for a negative or non-finite value, or
    /// an inertia tensor that is not symmetric with eigenvalues >= 0.
    pub fn validate(&self) -> Result<()> {
        let i = &self.inertia_kgm2;
        let finite = self
            .com_m
            .iter()
            .chain(i.iter())
            .chain(self.gravity_world.iter())
            .all(|x| x.is_finite());
        let scale = i.abs().max().max(f64::MIN_POSITIVE);
        let physical = finite
            && (i - i.transpose()).abs().max() <= 1e-12 * scale
            && i.symmetric_eigenvalues().min() >= -1e-12 * scale;
        if !(self.mass_kg.is_finite() && self.mass_kg >= 0.0 && physical) {
            return Err(SimError::InvalidSetting {
                field: "payload",
                value: format!("{self:?}"),
                reason: "mass must be finite and >= 0, inertia a finite symmetric tensor with eigenvalues >= 0",
            });
        }
        Ok(())
    }

    /// The gravity wrench in the sensor frame at orientation `world_from_sensor`.
    pub fn gravity_wrench(&self, world_from_sensor: &UnitQuaternion<f64>) -> Wrench {
        let f = world_from_sensor.inverse_transform_vector(&self.gravity_world) * self.mass_kg;
        Wrench::new(f, self.com_m.cross(&f))
    }

    /// The inertial (d'Alembert) wrench in the sensor frame for angular
    /// velocity `omega`, angular acceleration `alpha` and origin acceleration
    /// `accel` (all in sensor axes, SI).
    pub fn inertial_wrench(&self, omega: &Vector3<f64>, alpha: &Vector3<f64>, accel: &Vector3<f64>) -> Wrench {
        let c = &self.com_m;
        let a_c = accel + alpha.cross(c) + omega.cross(&omega.cross(c));
        let f = -a_c * self.mass_kg;
        let inertia = &self.inertia_kgm2;
        let tau = c.cross(&f) - (inertia * alpha + omega.cross(&(inertia * omega)));
        Wrench::new(f, tau)
    }
}

/// The payload in the JSON form of CONTRACT.md (`ftloc locate --payload`,
/// `ftloc calibrate`): what a perfect calibration would find.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PayloadJson {
    /// Tool mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the sensor frame (m).
    pub com_m: [f64; 3],
    /// Force bias of the sensor (N) at `t = 0`.
    pub force_bias_n: [f64; 3],
    /// Torque bias of the sensor (N·m) at `t = 0`.
    #[serde(rename = "torque_bias_nm")]
    pub torque_bias_n_m: [f64; 3],
    /// Gravity in the world frame (m/s²).
    pub gravity_world: [f64; 3],
    /// Inertia tensor about the centre of mass, sensor axes (kg·m²), rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_kgm2: Option<[[f64; 3]; 3]>,
}

/// The rows of a 3×3 matrix.
pub fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

/// Serde of the inertia tensor as rows (a three-vector of principal moments
/// reads as a diagonal tensor).
mod inertia_rows {
    use nalgebra::{Matrix3, Vector3};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Form {
        Rows([[f64; 3]; 3]),
        Diagonal([f64; 3]),
    }

    pub(super) fn serialize<S: Serializer>(m: &Matrix3<f64>, s: S) -> Result<S::Ok, S::Error> {
        super::rows(m).serialize(s)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Matrix3<f64>, D::Error> {
        Ok(match Form::deserialize(d)? {
            Form::Rows(r) => Matrix3::from_row_slice(&[r[0], r[1], r[2]].concat()),
            Form::Diagonal(v) => Matrix3::from_diagonal(&Vector3::from(v)),
        })
    }
}
