//! What really happened in a simulated log: `truth.json`.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::imu::ImuModel;
use crate::payload::PayloadJson;
use crate::scenario::Scenario;
use crate::sensor::SensorInstance;

/// Version tag of the truth file's layout.
pub const TRUTH_FORMAT: &str = "ftloc-sim truth v1";

/// The truth of one simulated log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// [`TRUTH_FORMAT`].
    pub format: String,
    /// Scenario name.
    pub scenario: String,
    /// Scenario description.
    pub description: String,
    /// The seed.
    pub seed: u64,
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Length of the log (s).
    pub duration_secs: f64,
    /// Samples generated (before drops).
    pub samples_generated: usize,
    /// Samples written (after drops).
    pub samples_written: usize,
    /// The CSV header's columns.
    pub columns: Vec<String>,
    /// Unit of the force columns (`N`).
    pub force_unit: String,
    /// Unit of the torque columns (`Nm` or `Nmm`: pass `--torque-unit` accordingly).
    pub torque_unit: String,
    /// Whether `qw,qx,qy,qz` are written.
    pub orientation_columns: bool,
    /// Effective one-sigma noise of a reported sample (after filter and
    /// quantisation), force (N) and torque (N·m), per axis.
    pub noise_std: NoiseTruth,
    /// The bias, drift and cross-talk drawn for this run.
    pub sensor_instance: SensorInstance,
    /// The payload (tool gravity and sensor bias at t = 0) in the CONTRACT
    /// payload JSON form, for `ftloc locate --payload` and `ftloc calibrate`.
    pub payload: PayloadJson,
    /// The IMU's noise and bias, when the log has IMU columns.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imu: Option<ImuModel>,
    /// Time intervals `[t0, t1]` (s) during which the wrist was still.
    pub still_intervals: Vec<[f64; 2]>,
    /// Largest inertial force (N) of the moving wrist over the log.
    pub max_inertial_force_n: f64,
    /// The events, in time order: the contacts (kinds `press`, `impact`,
    /// `hold`) and the wrenches that are not contacts (kinds `cable`: a
    /// persistent load caught, `motion`: a move of the wrist, whose
    /// inertial wrench is in the reading); [`EventTruth::is_contact`].
    pub events: Vec<EventTruth>,
    /// Faults that were injected.
    pub faults: FaultTruth,
    /// Every setting used.
    pub settings: Scenario,
}

/// The effective sensor noise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseTruth {
    /// Force standard deviations (N).
    pub force_n: [f64; 3],
    /// Torque standard deviations (N·m).
    #[serde(rename = "torque_nm")]
    pub torque_n_m: [f64; 3],
}

/// Kinds of [`EventTruth`] that are contacts.
pub const CONTACT_KINDS: [&str; 3] = ["press", "impact", "hold"];

/// One event: a contact, a load caught, or a move of the wrist.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventTruth {
    /// Index in time order, from 0.
    pub index: usize,
    /// A contact: `press`, `impact` or `hold` (press and hold, a still
    /// plateau); not a contact: `cable` (a persistent load catches: the
    /// interval is the catch, the load stays until `load_until_secs`) or
    /// `motion` (a move of the wrist, a translation or a turn and
    /// translation of a trajectory: the interval is the move).
    pub kind: String,
    /// Onset (s): the first instant with a non-zero force (for a contact
    /// that was on when the log started, before the log's first sample).
    pub t_start: f64,
    /// End (s): the force is zero again (a cable: fully caught; a motion:
    /// at rest again).
    pub t_end: f64,
    /// The contact point (m, sensor frame): the (first) contact's point, at
    /// the nominal peak force when the point migrates; for a `cable` where
    /// it pulls, for a `motion` the tool's centre of mass (where the
    /// inertial force of a translation acts).
    pub point_in_sensor: [f64; 3],
    /// Whether the force directions change enough to fix a point (false
    /// for a zero friction cone, a cable and a motion, whose forces keep
    /// their line).
    pub observable: bool,
    /// True for one contact; false when a second simultaneous contact acts.
    pub single_contact: bool,
    /// Nominal peak of the total contact force (N).
    pub peak_force_n: f64,
    /// Largest measured (noise-free) total contact force (N).
    pub max_force_n: f64,
    /// Largest angle (degrees) between the first contact's force and its
    /// cone axis over the event.
    pub max_cone_angle_deg: f64,
    /// Every contact of the event (a cable: its pull; a motion: none).
    pub contacts: Vec<ContactTruth>,
    /// The log starts inside this event (`t_start` < 0): only its end is
    /// in the log.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub open_at_start: bool,
    /// A press and hold: the interval `[t0, t1]` (s) of its still plateau.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_interval: Option<[f64; 2]>,
    /// A cable: the load stays on from `t_end` to this time (s, the end of
    /// the log).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load_until_secs: Option<f64>,
}

impl EventTruth {
    /// Whether this event is a contact (not a load or a motion).
    pub fn is_contact(&self) -> bool {
        CONTACT_KINDS.contains(&self.kind.as_str())
    }
}

/// One contact of an event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactTruth {
    /// Site label.
    pub label: String,
    /// Point (m, sensor frame) at the nominal peak force.
    pub point_in_sensor: [f64; 3],
    /// Point at zero force (differs only when the point migrates).
    pub point_at_zero_force: [f64; 3],
    /// Cone axis (unit, direction in which the environment pushes the tool).
    pub push_direction: [f64; 3],
    /// Share of the event's force.
    pub share: f64,
    /// Cone half-angle (degrees).
    pub cone_half_angle_deg: f64,
    /// The point is `point_at_zero_force + (|f| / (share · peak_force_n)) ·
    /// (point_in_sensor − point_at_zero_force)` (deformation); absent when fixed.
    pub migrates: bool,
}

/// Injected faults.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FaultTruth {
    /// Spikes: sample time (s) and the spike added `[fx, fy, fz, tx, ty, tz]` (SI).
    pub spikes: Vec<SpikeTruth>,
    /// Samples lost in transit (not written).
    pub dropped_samples: usize,
    /// Samples with at least one axis clamped at the sensor's range.
    pub saturated_samples: usize,
}

/// One spike.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpikeTruth {
    /// Sample index (before drops).
    pub index: usize,
    /// Sample time (s).
    pub t: f64,
    /// The spike `[fx, fy, fz, tx, ty, tz]` (N, N·m).
    pub wrench: [f64; 6],
    /// Whether the sample was dropped anyway.
    pub dropped: bool,
}

pub(crate) fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Truth {
    /// The events whose kind and single contact make them a fair test of a
    /// single-point localizer (a contact, observable, one contact).
    pub fn localizable_events(&self) -> impl Iterator<Item = &EventTruth> {
        self.events
            .iter()
            .filter(|e| e.is_contact() && e.observable && e.single_contact)
    }

    /// The contact events (kinds [`CONTACT_KINDS`]).
    pub fn contact_events(&self) -> impl Iterator<Item = &EventTruth> {
        self.events.iter().filter(|e| e.is_contact())
    }
}
