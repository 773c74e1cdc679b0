//! One simulated press and every method's estimate of it.
//!
//! # Preprocessing (the source's, applied to every method alike)
//! * The baseline `F₀` is the mean of the samples in the
//!   [`BASELINE_SECS`] before the onset (the source takes one sample
//!   `F(t₀)`; averaging keeps the baseline's noise, which is common to every
//!   difference and does not average out, `n_b` times smaller).
//! * Differences `dF = F(t) − F₀` over the event cancel the bias and, for a
//!   static pose, the tool's gravity.
//! * Samples with `|dF| ≥` [`FORCE_FRACTION`] of the event's largest `|dF|`
//!   are used (the collision's samples: the ramps' first instants, where the
//!   line of action is mostly noise, are left out).
//!
//! The event window is the truth's `[t_start, t_end]`: the experiments
//! measure localisation, not detection (`ftloc locate` detects events
//! itself; see the round-trip tests).

use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3};
use serde::Serialize;

use ftloc_core::paper::{self, PaperConfig};
use ftloc_core::preprocess::{differences, mean_wrench};
use ftloc_core::robust::{self, RobustConfig};
use ftloc_core::surface::{Probe, estimate_on_surface};
use ftloc_core::{NoiseModel, Wrench, lsq};

use crate::bound::bound_covariance;
use crate::dmath::wxyz;
use crate::error::{Result, SimError};
use crate::event::{ContactSpec, EventSpec, ForceProfile};
use crate::motion::Motion;
use crate::payload::MassProperties;
use crate::scenario::{Faults, OutputFormat, Scenario};
use crate::sensor::SensorModel;
use crate::simulate::simulate;
use crate::tool::Tool;

/// Length of the pre-onset baseline window (s).
pub const BASELINE_SECS: f64 = 0.3;
/// Samples with `|dF|` at least this fraction of the event's peak are used.
pub const FORCE_FRACTION: f64 = 0.2;

/// The localisation methods compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ComparedMethod {
    /// The "traditional" known-geometry method: the line of action meets the
    /// plane of the probe's tip at its *nominal* length
    /// ([`ftloc_core::surface::Probe`]).
    Traditional,
    /// The source method read literally: projection + minimum-error search
    /// over pairs of consecutive samples ([`ftloc_core::paper`], stride 1).
    Paper,
    /// The source method with pairs `(i, i + N/8)`: the same search, pairs
    /// far enough apart for their forces to differ.
    PaperWide,
    /// ftloc's closed-form GLS with errors-in-variables correction ([`ftloc_core::lsq`]).
    Lsq,
    /// ftloc's default: RANSAC + IRLS ([`ftloc_core::robust`]).
    Robust,
}

/// Every method, in table order.
pub const METHODS: [ComparedMethod; N_METHODS] = [
    ComparedMethod::Traditional,
    ComparedMethod::Paper,
    ComparedMethod::PaperWide,
    ComparedMethod::Lsq,
    ComparedMethod::Robust,
];

/// Number of methods.
pub const N_METHODS: usize = 5;

impl ComparedMethod {
    /// Index in [`METHODS`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Short column label.
    pub fn label(self) -> &'static str {
        match self {
            ComparedMethod::Traditional => "traditional",
            ComparedMethod::Paper => "source method",
            ComparedMethod::PaperWide => "source method, pairs N/8 apart",
            ComparedMethod::Lsq => "ftloc lsq",
            ComparedMethod::Robust => "ftloc robust (default)",
        }
    }
}

/// Everything that defines one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSetup {
    /// The sensor.
    pub sensor: SensorModel,
    /// The tool (a probe for the traditional method to make sense).
    pub tool: Tool,
    /// Tool mass properties (gravity is static: differences cancel it).
    pub payload: MassProperties,
    /// The wrist's fixed orientation.
    pub world_from_sensor: UnitQuaternion<f64>,
    /// The contact.
    pub contact: ContactSpec,
    /// The force profile.
    pub profile: ForceProfile,
    /// The probe length the traditional method believes (m); `None` skips it.
    pub nominal_probe_length_m: Option<f64>,
    /// Seed of the simulation.
    pub seed: u64,
}

/// What the methods made of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialOutcome {
    /// The true contact point (m, sensor frame; at peak force when it migrates).
    pub truth_point: Point3<f64>,
    /// `world_from_sensor` (to turn errors into the workpiece frame).
    pub world_from_sensor: UnitQuaternion<f64>,
    /// Samples given to the estimators.
    pub samples_used: usize,
    /// Samples averaged into the baseline.
    pub baseline_samples: usize,
    /// Spread of the force directions (degrees), as `ftloc_core::lsq` measures it.
    pub spread_deg: f64,
    /// Each method's point (indexed by [`ComparedMethod::index`]); `None` when it
    /// gave no point (not observable, no intersection, failure).
    pub estimates: [Option<Point3<f64>>; N_METHODS],
    /// The Cramér–Rao bound with the baseline term ([`crate::bound`]) at the
    /// truth, from the noise-free forces of the samples used; `None` when singular.
    pub bound: Option<Matrix3<f64>>,
}

impl TrialOutcome {
    /// The error `estimate − truth` (m, sensor frame) of a method.
    pub fn error(&self, method: ComparedMethod) -> Option<Vector3<f64>> {
        self.estimates[method.index()].map(|p| p - self.truth_point)
    }

    /// The error in the workpiece (world) frame.
    pub fn error_world(&self, method: ComparedMethod) -> Option<Vector3<f64>> {
        self.error(method).map(|e| self.world_from_sensor * e)
    }

    /// The bound in the workpiece (world) frame.
    pub fn bound_world(&self) -> Option<Matrix3<f64>> {
        let r = self.world_from_sensor.to_rotation_matrix();
        self.bound.map(|c| r.matrix() * c * r.matrix().transpose())
    }
}

/// Simulates the press of `setup` and runs every method on it.
///
/// # Errors
/// An invalid setup or a failure of the core on the simulated data.
pub fn run_trial(setup: &TrialSetup) -> Result<TrialOutcome> {
    let scenario = Scenario {
        name: "experiment-trial".into(),
        description: "One press of the paper experiment.".into(),
        sensor: setup.sensor.clone(),
        tool: setup.tool.clone(),
        payload: setup.payload.clone(),
        motion: Motion::Fixed {
            world_from_sensor_wxyz: wxyz(&setup.world_from_sensor),
        },
        lead_in_secs: 0.4,
        gap_secs: 0.5,
        tail_secs: 0.05,
        events: vec![EventSpec::single(setup.profile, setup.contact.clone())],
        duration_secs: None,
        faults: Faults::default(),
        loads: Vec::new(),
        output: OutputFormat::default(),
        imu: crate::imu::ImuModel::default(),
    };
    let out = simulate(&scenario, setup.seed)?;
    let event = out.truth.events.first().ok_or(SimError::InvalidSetting {
        field: "events",
        value: "0".into(),
        reason: "the trial's press did not fit in the log",
    })?;
    let (t0, t1) = (event.t_start, event.t_end);
    let baseline: Vec<Wrench> = out
        .samples
        .iter()
        .filter(|s| s.time_secs >= t0 - BASELINE_SECS && s.time_secs < t0)
        .map(|s| s.wrench)
        .collect();
    let reference = mean_wrench(&baseline).ok_or(SimError::InvalidSetting {
        field: "lead_in_secs",
        value: "0".into(),
        reason: "no quiet samples before the press",
    })?;
    let in_event: Vec<usize> = (0..out.samples.len())
        .filter(|&i| out.samples[i].time_secs >= t0 && out.samples[i].time_secs <= t1)
        .collect();
    let raw: Vec<Wrench> = in_event.iter().map(|&i| out.samples[i].wrench).collect();
    let d = differences(&raw, &reference);
    let peak = d.iter().map(|w| w.force.norm()).fold(0.0, f64::max);
    let keep: Vec<usize> = (0..d.len())
        .filter(|&k| d[k].force.norm() >= FORCE_FRACTION * peak)
        .collect();
    let used: Vec<Wrench> = keep.iter().map(|&k| d[k]).collect();
    let clean_forces: Vec<Vector3<f64>> = keep.iter().map(|&k| out.clean[in_event[k]].contact.force).collect();

    let noise: NoiseModel = setup.sensor.noise_model()?;
    let truth_point = Point3::from(event.point_in_sensor);
    let mut estimates = [None; N_METHODS];
    if let Some(length) = setup.nominal_probe_length_m {
        let probe = Probe::new(Vector3::z(), length)?;
        estimates[ComparedMethod::Traditional.index()] = estimate_on_surface(&used, &probe)?;
    }
    // The source's answer is its search's winner (the source has no
    // observability rule; `paper::estimate` would withhold the point when its
    // pair covariance is large).
    estimates[ComparedMethod::Paper.index()] =
        paper::search(&used, &PaperConfig::new(noise))?.map(|c| c.intersection.point);
    let wide = PaperConfig::new(noise).with_pair_stride((used.len() / 8).max(1))?;
    estimates[ComparedMethod::PaperWide.index()] = paper::search(&used, &wide)?.map(|c| c.intersection.point);
    let lsq_estimate = lsq::estimate(&used, &lsq::LsqConfig::new(noise))?;
    estimates[ComparedMethod::Lsq.index()] = lsq_estimate.point();
    estimates[ComparedMethod::Robust.index()] = robust::estimate(&used, &RobustConfig::new(noise))?.estimate.point();
    let bound = bound_covariance(&clean_forces, &truth_point, &noise, Some(baseline.len() as f64))?;
    Ok(TrialOutcome {
        truth_point,
        world_from_sensor: setup.world_from_sensor,
        samples_used: used.len(),
        baseline_samples: baseline.len(),
        spread_deg: lsq_estimate.diagnostics.spread_deg,
        estimates,
        bound,
    })
}
