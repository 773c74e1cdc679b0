//! The payload JSON: input of `ftloc locate --payload`, output of `ftloc
//! calibrate` (docs/locate.md).
//!
//! ```json
//! {"mass_kg": 0.85, "com_m": [0.004, -0.003, 0.065],
//!  "force_bias_n": [0.1, -0.2, 0.3], "torque_bias_nm": [0.01, 0.0, -0.02],
//!  "gravity_world": [0.0, 0.0, -9.80665],
//!  "inertia_kgm2": [[0.004, 0, 0], [0, 0.005, 0], [0, 0, 0.002]]}
//! ```
//!
//! `gravity_world` is optional (that default); `inertia_kgm2` (the 3×3
//! inertia tensor about the centre of mass, sensor axes) is optional, and
//! `null` when unknown. `ftloc calibrate` writes `null` for every parameter
//! the log could not determine; such a file loads with `--payload` only if
//! the mass, centre of mass and biases are there (the inertia may stay
//! `null`). Unknown keys are ignored, so the output of `ftloc calibrate`
//! (which adds a `"fit"` object) loads as it is.
//!
//! ```
//! let payload = ftloc_io::payload_json::parse_payload(
//!     "tool.json",
//!     r#"{"mass_kg": 0.85, "com_m": [0.004, -0.003, 0.065],
//!         "force_bias_n": [0.1, -0.2, 0.3], "torque_bias_nm": [0.01, 0.0, -0.02]}"#,
//! )?;
//! assert_eq!(payload.mass_kg, 0.85);
//! assert_eq!(payload.gravity_world.z, -9.80665);
//! assert!(payload.inertia_kgm2.is_none());
//! # Ok::<(), ftloc_io::error::LogError>(())
//! ```

use std::path::Path;

use ftloc_core::payload::dynamic::{DynamicFit, Excitation};
use ftloc_core::payload::{Payload, PayloadFit, STANDARD_GRAVITY_WORLD};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{LogError, Place};

/// The payload JSON object; `None` fields are written as `null` (not
/// identified).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PayloadJson {
    /// Tool mass (kg).
    pub mass_kg: Option<f64>,
    /// Centre of mass in the sensor frame (m).
    pub com_m: Option<[f64; 3]>,
    /// Force reading with no load (N, sensor frame).
    pub force_bias_n: Option<[f64; 3]>,
    /// Torque reading with no load (N·m, sensor frame).
    #[serde(rename = "torque_bias_nm")]
    pub torque_bias_n_m: Option<[f64; 3]>,
    /// Gravity in the world frame (m/s²); default `[0, 0, -9.80665]`.
    #[serde(default = "standard_gravity")]
    pub gravity_world: [f64; 3],
    /// Inertia tensor about the centre of mass, sensor axes (kg·m²), rows.
    #[serde(default)]
    pub inertia_kgm2: Option<[[f64; 3]; 3]>,
}

fn standard_gravity() -> [f64; 3] {
    STANDARD_GRAVITY_WORLD.into()
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

impl From<&Payload> for PayloadJson {
    fn from(p: &Payload) -> Self {
        Self {
            mass_kg: Some(p.mass_kg),
            com_m: Some(p.com_m.into()),
            force_bias_n: Some(p.force_bias_n.into()),
            torque_bias_n_m: Some(p.torque_bias_n_m.into()),
            gravity_world: p.gravity_world.into(),
            inertia_kgm2: p.inertia_kgm2.as_ref().map(rows),
        }
    }
}

impl PayloadJson {
    /// The payload, when every parameter but the inertia is there; else the
    /// first missing field.
    pub fn to_payload(&self) -> Result<Payload, &'static str> {
        Ok(Payload {
            mass_kg: self.mass_kg.ok_or("mass_kg")?,
            com_m: nalgebra::Point3::from(self.com_m.ok_or("com_m")?),
            force_bias_n: Vector3::from(self.force_bias_n.ok_or("force_bias_n")?),
            torque_bias_n_m: Vector3::from(self.torque_bias_n_m.ok_or("torque_bias_nm")?),
            gravity_world: Vector3::from(self.gravity_world),
            inertia_kgm2: self
                .inertia_kgm2
                .map(|r| Matrix3::from_row_slice(&[r[0], r[1], r[2]].concat())),
        })
    }
}

/// How well a payload was identified from static poses (the `"fit"` object
/// that `ftloc calibrate` adds to the payload JSON).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitJson {
    /// Static poses used.
    pub poses: usize,
    /// Condition number of the column-normalised design matrix.
    pub condition_number: f64,
    /// RMS force residual per axis (N).
    pub residual_rms_force_n: f64,
    /// RMS torque residual per axis (N·m).
    #[serde(rename = "residual_rms_torque_nm")]
    pub residual_rms_torque_n_m: f64,
    /// One-sigma uncertainty of the mass (kg).
    pub std_mass_kg: f64,
    /// One-sigma uncertainty of the centre of mass (m); null when the mass
    /// is not significantly above zero.
    pub std_com_m: Option<[f64; 3]>,
    /// One-sigma uncertainty of the force bias (N).
    pub std_force_bias_n: [f64; 3],
    /// One-sigma uncertainty of the torque bias (N·m).
    #[serde(rename = "std_torque_bias_nm")]
    pub std_torque_bias_n_m: [f64; 3],
    /// RMS spread of the gravity directions (fraction of |g|) along their
    /// second principal direction.
    pub gravity_spread: f64,
}

/// Finite vectors as arrays, `None` otherwise.
fn finite3(v: &Vector3<f64>) -> Option<[f64; 3]> {
    v.iter().all(|x| x.is_finite()).then(|| (*v).into())
}

impl From<&PayloadFit> for FitJson {
    fn from(fit: &PayloadFit) -> Self {
        Self {
            poses: fit.poses,
            condition_number: fit.condition_number,
            residual_rms_force_n: fit.residual_rms_force_n,
            residual_rms_torque_n_m: fit.residual_rms_torque_n_m,
            std_mass_kg: fit.std_mass_kg,
            std_com_m: finite3(&fit.std_com_m),
            std_force_bias_n: fit.std_force_bias_n.into(),
            std_torque_bias_n_m: fit.std_torque_bias_n_m.into(),
            gravity_spread: fit.gravity_spread,
        }
    }
}

/// The output of `ftloc calibrate --format json` on static poses: the
/// payload JSON with a `"fit"` object beside its fields.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CalibrationJson {
    /// The payload fields, at the top level.
    #[serde(flatten)]
    pub payload: PayloadJson,
    /// How well it was identified.
    pub fit: FitJson,
}

impl From<&PayloadFit> for CalibrationJson {
    fn from(fit: &PayloadFit) -> Self {
        Self {
            payload: PayloadJson::from(&fit.payload),
            fit: FitJson::from(fit),
        }
    }
}

/// A parameter the motion did not determine, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NotIdentifiedJson {
    /// The payload field (`mass_kg`, `com_m`, `inertia_kgm2`, ...).
    pub field: String,
    /// Why, and what motion would determine it.
    pub reason: String,
}

/// The excitation report of a free-motion calibration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExcitationJson {
    /// Largest angular velocity (rad/s).
    pub peak_angular_velocity_radps: f64,
    /// RMS angular acceleration (rad/s²).
    pub rms_angular_acceleration_radps2: f64,
    /// RMS change of the gravito-inertial acceleration (m/s²).
    pub rms_gravito_inertial_change_mps2: f64,
    /// Angle spanned by its directions (degrees).
    pub gravity_direction_span_deg: f64,
}

impl From<&Excitation> for ExcitationJson {
    fn from(e: &Excitation) -> Self {
        Self {
            peak_angular_velocity_radps: e.peak_angular_velocity_radps,
            rms_angular_acceleration_radps2: e.rms_angular_acceleration_radps2,
            rms_gravito_inertial_change_mps2: e.rms_gravito_inertial_change_mps2,
            gravity_direction_span_deg: e.gravity_direction_span_deg,
        }
    }
}

/// How well a payload was identified from free motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionFitJson {
    /// `"free_motion"`.
    pub from: String,
    /// The motion input (`imu` or `pose`).
    pub motion: String,
    /// Samples used.
    pub samples: usize,
    /// Condition number of the unit-diagonal normal matrix of the
    /// identified parameters.
    pub condition_number: f64,
    /// RMS force residual per axis (N).
    pub residual_rms_force_n: f64,
    /// RMS torque residual per axis (N·m).
    #[serde(rename = "residual_rms_torque_nm")]
    pub residual_rms_torque_n_m: f64,
    /// One-sigma uncertainty of the mass (kg); null when not identified.
    pub std_mass_kg: Option<f64>,
    /// Of the centre of mass (m).
    pub std_com_m: Option<[f64; 3]>,
    /// Of the inertia about the centre of mass, per element (kg·m²).
    pub std_inertia_kgm2: Option<[[f64; 3]; 3]>,
    /// Of the force bias (N).
    pub std_force_bias_n: Option<[f64; 3]>,
    /// Of the torque bias (N·m).
    #[serde(rename = "std_torque_bias_nm")]
    pub std_torque_bias_n_m: Option<[f64; 3]>,
    /// The parameters the motion did not determine (null in the payload).
    pub not_identified: Vec<NotIdentifiedJson>,
    /// How much the motion excites the model.
    pub excitation: ExcitationJson,
}

/// The output of `ftloc calibrate --format json` on free motion: the
/// payload JSON (with `null` for what was not identified) and a `"fit"`
/// object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionCalibrationJson {
    /// The payload fields, at the top level.
    #[serde(flatten)]
    pub payload: PayloadJson,
    /// How well it was identified.
    pub fit: MotionFitJson,
}

impl MotionCalibrationJson {
    /// The JSON of a free-motion fit from `motion` input (`imu`, `pose`).
    pub fn new(fit: &DynamicFit, motion: &str) -> Self {
        use ftloc_core::payload::dynamic::Group;
        let missing = |g: Group| fit.not_identified.iter().any(|(h, _)| *h == g);
        let mut payload = PayloadJson::from(&fit.payload);
        if missing(Group::Mass) {
            payload.mass_kg = None;
        }
        if missing(Group::CentreOfMass) {
            payload.com_m = None;
        }
        if missing(Group::ForceBias) {
            payload.force_bias_n = None;
        }
        if missing(Group::TorqueBias) {
            payload.torque_bias_n_m = None;
        }
        let std3 = |g: Group, v: &Vector3<f64>| if missing(g) { None } else { finite3(v) };
        Self {
            payload,
            fit: MotionFitJson {
                from: "free_motion".into(),
                motion: motion.into(),
                samples: fit.samples,
                condition_number: fit.condition_number,
                residual_rms_force_n: fit.residual_rms_force_n,
                residual_rms_torque_n_m: fit.residual_rms_torque_n_m,
                std_mass_kg: (!missing(Group::Mass)).then_some(fit.std_mass_kg),
                std_com_m: std3(Group::CentreOfMass, &fit.std_com_m),
                std_inertia_kgm2: fit.std_inertia_kgm2.as_ref().map(rows),
                std_force_bias_n: std3(Group::ForceBias, &fit.std_force_bias_n),
                std_torque_bias_n_m: std3(Group::TorqueBias, &fit.std_torque_bias_n_m),
                not_identified: fit
                    .not_identified
                    .iter()
                    .map(|(g, r)| NotIdentifiedJson {
                        field: g.field().into(),
                        reason: r.clone(),
                    })
                    .collect(),
                excitation: ExcitationJson::from(&fit.excitation),
            },
        }
    }
}

/// Reads and checks the payload JSON file at `path`.
///
/// # Errors
/// [`LogError::Open`] when the file cannot be read, [`LogError::Invalid`]
/// naming the line, column and field otherwise.
pub fn read_payload(path: impl AsRef<Path>) -> Result<Payload, LogError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let text = std::fs::read(path).map_err(|e| LogError::Open {
        place: Place::file(name.clone()),
        reason: e.to_string(),
        kind: e.kind(),
    })?;
    let text = std::str::from_utf8(&text).map_err(|_| LogError::NotUtf8 {
        place: Place::file(name.clone()),
    })?;
    parse_payload(&name, text)
}

/// Parses and checks payload JSON `text` (named `name` in messages).
///
/// # Errors
/// [`LogError::Invalid`] naming the line, column and field, and the fix.
pub fn parse_payload(name: &str, text: &str) -> Result<Payload, LogError> {
    const EXAMPLE: &str = r#"write a JSON object such as {"mass_kg": 0.85, "com_m": [0.004, -0.003, 0.065], "force_bias_n": [0.1, -0.2, 0.3], "torque_bias_nm": [0.01, 0.0, -0.02]} (gravity_world optional)"#;
    let json: PayloadJson = serde_json::from_str(text).map_err(|e| {
        let message = e.to_string();
        let problem = message.find(" at line ").map_or(message.as_str(), |i| &message[..i]);
        let mut place = Place::file(name);
        if e.line() > 0 {
            place.line = Some(e.line() as u64);
            place = place.with_column(e.column(), "character");
        }
        LogError::Invalid {
            place,
            problem: format!("not a payload JSON: {problem}"),
            fix: EXAMPLE.into(),
        }
    })?;
    let payload = json.to_payload().map_err(|field| LogError::Invalid {
        place: Place::file(name),
        problem: format!(
            "{field} is missing or null (`ftloc calibrate` writes null for what the log did not determine)"
        ),
        fix: format!(
            "give {field}, or calibrate from a log that determines it (static poses at several orientations, or free \
             motion that tilts and moves the tool)"
        ),
    })?;
    payload.validate().map_err(|e| LogError::Invalid {
        place: Place::file(name),
        problem: format!("invalid payload: {e}"),
        fix: "give a finite mass >= 0 kg, finite vectors (m, N, N*m, m/s^2) and a symmetric inertia tensor with no \
              negative eigenvalue (kg*m^2)"
            .into(),
    })?;
    if payload.gravity_world.norm() < 1e-6 {
        return Err(LogError::Invalid {
            place: Place::file(name),
            problem: "gravity_world is zero".into(),
            fix: "give gravity in the world frame in m/s^2, e.g. [0, 0, -9.80665], or leave it out".into(),
        });
    }
    Ok(payload)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULL: &str = r#"{"mass_kg": 0.85, "com_m": [0.004, -0.003, 0.065],
 "force_bias_n": [0.1, -0.2, 0.3], "torque_bias_nm": [0.01, 0.0, -0.02],
 "gravity_world": [0.0, 0.0, -9.81]}"#;

    #[test]
    fn contract_example_parses() {
        let p = parse_payload("p.json", FULL).unwrap();
        assert_eq!(p.mass_kg, 0.85);
        assert_eq!(p.com_m, nalgebra::Point3::new(0.004, -0.003, 0.065));
        assert_eq!(p.torque_bias_n_m, Vector3::new(0.01, 0.0, -0.02));
        assert_eq!(p.gravity_world, Vector3::new(0.0, 0.0, -9.81));
    }

    #[test]
    fn extra_keys_are_ignored_and_round_trip_holds() {
        let p = parse_payload("p.json", FULL).unwrap();
        let mut value = serde_json::to_value(PayloadJson::from(&p)).unwrap();
        value["fit"] = serde_json::json!({"poses": 8});
        let back = parse_payload("p.json", &value.to_string()).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn errors_name_the_field_and_place() {
        let err = parse_payload("p.json", r#"{"mass_kg": 0.85, "com_m": [0.004, -0.003]}"#).unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("p.json:1, column"), "{msg}");
        assert!(msg.contains("com_m") || msg.contains("expected"), "{msg}");
        let err = parse_payload(
            "p.json",
            r#"{"com_m": [0, 0, 0], "force_bias_n": [0,0,0], "torque_bias_nm": [0,0,0]}"#,
        )
        .unwrap_err();
        assert!(err.to_string().contains("mass_kg"), "{err}");
        let err = parse_payload(
            "p.json",
            r#"{"mass_kg": -1, "com_m": [0, 0, 0], "force_bias_n": [0,0,0], "torque_bias_nm": [0,0,0]}"#,
        )
        .unwrap_err();
        assert!(err.to_string().contains("mass"), "{err}");
        let err = parse_payload("p.json", "").unwrap_err();
        assert!(!err.to_string().contains('\n'), "{err}");
    }
}
