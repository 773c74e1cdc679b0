//! The source's three experiments, in simulation, plus the sweeps that show
//! when its claims hold.
//!
//! * **Table 1** (accuracy): 10 random points on a cube, each touched once
//!   by a ball-tip probe; the error of the traditional method (known probe
//!   length, the line meets the tip plane, while the truth has a ball tip
//!   and a probe 1.5 mm shorter than believed), of the source method and of
//!   ftloc.
//! * **Table 2** (repeatability): 6 points on the cube's six faces, 10
//!   presses each with forces of 6–14 N; standard deviation per workpiece
//!   axis.
//! * **Table 3** (deformation): 5 sets of 10 presses into a soft workpiece
//!   whose contact point migrates by 0.5 mm with the load; max, mean and
//!   standard deviation of the error.
//! * **Sweeps**: error against the friction-cone half-angle (the spread of
//!   force directions), the number of samples and the noise level, for each
//!   method, beside the Cramér–Rao bound ([`crate::bound`]); and one row per
//!   sensor preset.
//!
//! Everything is seeded: [`run`] gives the same numbers for the same
//! [`ExperimentConfig`] on any machine (trials run in parallel but are
//! collected in order). `docs/experiments.md` justifies the settings.

pub mod cube;
pub mod parallel;
pub mod published;
pub mod trial;

use nalgebra::{Matrix3, Point3, Vector3};
use serde::Serialize;

pub use cube::Touch;
pub use trial::{ComparedMethod, METHODS, N_METHODS, TrialOutcome, TrialSetup, run_trial};

use crate::dmath::{degrees, radians};
use crate::error::Result;
use crate::event::{ContactSpec, ForceProfile};
use crate::payload::MassProperties;
use crate::rng::Rng;
use crate::sensor::SensorModel;
use crate::tool::Tool;
use parallel::par_map;

/// Settings of the experiment (defaults: [`ExperimentConfig::new`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentConfig {
    /// Master seed: every trial's seed and geometry derive from it.
    pub seed: u64,
    /// Fewer trials per sweep point (a demo; the tables keep their sizes).
    pub quick: bool,
    /// Worker threads (results do not depend on it).
    pub threads: usize,
    /// The sensor of Tables 1–3 (with bias, drift and cross-talk).
    pub sensor: SensorModel,
    /// True probe length, sensor origin to the ball's far end (m).
    pub probe_length_m: f64,
    /// Ball tip radius (m).
    pub tip_radius_m: f64,
    /// How much longer the traditional method believes the probe is (m).
    pub nominal_length_error_m: f64,
    /// Nominal press force (N).
    pub peak_force_n: f64,
    /// Friction-cone half-angle of the force wander (degrees).
    pub cone_half_angle_deg: f64,
    /// Range of the probe's tilt from the face normal (degrees).
    pub tilt_range_deg: (f64, f64),
    /// Trials per sweep point.
    pub sweep_trials: usize,
    /// Migration of the contact point in Table 3: sinking (m) and slide (m).
    pub deformation_m: (f64, f64),
    /// Points of Table 1 (the source: 10).
    pub table1_points: usize,
    /// Points of Table 2 (the source: 6, at most 6) and presses at each (10).
    pub table2_points: usize,
    /// Presses per point of Table 2 (the source: 10).
    pub table2_trials: usize,
    /// Sets of Table 3 (the source: 5, at most 5).
    pub table3_sets: usize,
    /// Presses per set of Table 3 (10).
    pub table3_trials: usize,
    /// Friction-cone half-angles of the spread sweep (degrees).
    pub cones_deg: Vec<f64>,
    /// Sample rates of the samples sweep (Hz).
    pub rates_hz: Vec<f64>,
    /// Noise multipliers of the noise sweep.
    pub noise_scales: Vec<f64>,
    /// Presses per sensor preset in the sensor comparison.
    pub sensor_trials: usize,
}

impl ExperimentConfig {
    /// The defaults: ATI Mini45 at 1 kHz, 150 mm probe with a 3 mm ball
    /// believed 1.5 mm longer, 10 N presses (0.3 s ramps, 0.6 s hold),
    /// 15° cone, tilts 5–35°, 0.3 mm sink + 0.4 mm slide; 40 trials per sweep
    /// point (10 with `quick`).
    pub fn new(seed: u64, quick: bool) -> Self {
        let mut sensor = SensorModel::preset("mini45").unwrap_or_else(|_| unreachable!("a fixed preset name"));
        // One physical sensor: its cross-talk is the same in every trial.
        sensor.unit_seed = Some(Rng::stream(seed, "sensor-unit").next_u64());
        Self {
            seed,
            quick,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            sensor,
            probe_length_m: 0.150,
            tip_radius_m: 0.003,
            nominal_length_error_m: 0.0015,
            peak_force_n: 10.0,
            cone_half_angle_deg: 15.0,
            tilt_range_deg: (5.0, 35.0),
            sweep_trials: if quick { 10 } else { 40 },
            deformation_m: (0.0003, 0.0004),
            table1_points: 10,
            table2_points: 6,
            table2_trials: 10,
            table3_sets: 5,
            table3_trials: 10,
            cones_deg: vec![1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0, 30.0, 40.0],
            rates_hz: vec![100.0, 250.0, 500.0, 1000.0, 2000.0, 4000.0],
            noise_scales: vec![0.25, 0.5, 1.0, 2.0, 4.0, 8.0],
            sensor_trials: if quick { 10 } else { 40 },
        }
    }

    /// A tiny run for tests of the plumbing (unoptimised builds are ~200×
    /// slower): 100 Hz, 3 points per table, 3 presses per sweep point, short
    /// sweeps. Its numbers mean little.
    pub fn smoke(seed: u64) -> Self {
        let mut c = Self::new(seed, true);
        c.sensor.rate_hz = 100.0;
        c.sweep_trials = 3;
        c.table1_points = 3;
        c.table2_points = 2;
        c.table2_trials = 3;
        c.table3_sets = 2;
        c.table3_trials = 3;
        c.cones_deg = vec![5.0, 15.0, 30.0];
        c.rates_hz = vec![100.0, 200.0];
        c.noise_scales = vec![0.5, 1.0, 2.0];
        c.sensor_trials = 1;
        c
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`crate::SimError::InvalidSetting`] naming the first size out of range.
    pub fn validate(&self) -> Result<()> {
        self.sensor.validate()?;
        let count = |n: usize| n.to_string();
        let list = |v: &[f64]| format!("{v:?}");
        let checks = [
            (
                "table1_points",
                count(self.table1_points),
                (1..=10).contains(&self.table1_points),
                "1 to 10 points (the source's table 1)",
            ),
            (
                "table2_points",
                count(self.table2_points),
                (1..=6).contains(&self.table2_points),
                "1 to 6 repeat points (the source's table 2)",
            ),
            (
                "table2_trials",
                count(self.table2_trials),
                self.table2_trials >= 2,
                "at least 2 presses per point",
            ),
            (
                "table3_sets",
                count(self.table3_sets),
                (1..=5).contains(&self.table3_sets),
                "1 to 5 sets (the source's table 3)",
            ),
            (
                "table3_trials",
                count(self.table3_trials),
                self.table3_trials >= 2,
                "at least 2 presses per set",
            ),
            (
                "sweep_trials",
                count(self.sweep_trials),
                self.sweep_trials >= 1,
                "at least 1 trial",
            ),
            (
                "sensor_trials",
                count(self.sensor_trials),
                self.sensor_trials >= 1,
                "at least 1 trial",
            ),
            ("threads", count(self.threads), self.threads >= 1, "at least 1 thread"),
            (
                "cones_deg",
                list(&self.cones_deg),
                !self.cones_deg.is_empty(),
                "at least one cone",
            ),
            (
                "rates_hz",
                list(&self.rates_hz),
                !self.rates_hz.is_empty(),
                "at least one rate",
            ),
            (
                "noise_scales",
                list(&self.noise_scales),
                !self.noise_scales.is_empty(),
                "at least one noise scale",
            ),
        ];
        for (field, value, ok, reason) in checks {
            if !ok {
                return Err(crate::SimError::InvalidSetting { field, value, reason });
            }
        }
        Ok(())
    }

    fn probe(&self) -> Tool {
        Tool::Probe {
            length_m: self.probe_length_m,
            tip_radius_m: self.tip_radius_m,
            shaft_radius_m: self.tip_radius_m.min(0.004),
        }
    }

    fn seed_for(&self, label: &str) -> u64 {
        Rng::stream(self.seed, label).next_u64()
    }
}

/// One row of Table 1.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Row {
    /// Point number, from 1.
    pub point: usize,
    /// Face of the cube.
    pub face: String,
    /// The touched point in the workpiece frame (mm).
    pub point_world_mm: [f64; 3],
    /// Probe tilt from the face normal (degrees).
    pub tilt_deg: f64,
    /// Measured spread of the force directions (degrees).
    pub spread_deg: f64,
    /// Samples used.
    pub samples: usize,
    /// Error per method (mm), [`METHODS`] order; `None`: no point.
    pub error_mm: [Option<f64>; N_METHODS],
    /// `√trace` of the bound (mm).
    pub bound_rms_mm: Option<f64>,
    /// The source's numbers for this point: (traditional, proposed), mm.
    pub published_mm: (f64, f64),
}

/// Summary of a set of trials per method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    /// RMS error (mm) per method; `None` when no trial gave a point.
    pub rms_error_mm: [Option<f64>; N_METHODS],
    /// Standard error (mm) of `rms_error_mm` from the trials' spread: the
    /// standard error of the mean squared error, `sd(|e|²) / √n`, carried
    /// to the root (`/ (2 RMS)`); `None` with fewer than two trials.
    pub rms_error_se_mm: [Option<f64>; N_METHODS],
    /// Mean error (mm) per method.
    pub mean_error_mm: [Option<f64>; N_METHODS],
    /// Trials without a point, per method.
    pub failures: [usize; N_METHODS],
    /// `√(mean trace)` of the bound (mm).
    pub bound_rms_mm: Option<f64>,
    /// Efficiency `mean trace(bound) / mean |error|²` per method (1 = at the bound).
    pub efficiency: [Option<f64>; N_METHODS],
}

/// One row of Table 2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table2Row {
    /// Point letter.
    pub point: String,
    /// Face.
    pub face: String,
    /// Standard deviation (mm) per method: `[x, y, z, overall]` in the
    /// workpiece frame, overall = `√(mean of the three variances)`.
    pub std_mm: [Option<[f64; 4]>; N_METHODS],
    /// The bound's standard deviations (mm), same layout.
    pub bound_std_mm: Option<[f64; 4]>,
    /// Efficiency `trace(bound) / trace(sample covariance)` per method.
    pub efficiency: [Option<f64>; N_METHODS],
    /// Trials.
    pub trials: usize,
    /// The source's numbers `(x, y, z, overall)`, mm.
    pub published_mm: (f64, f64, f64, f64),
}

/// One row of Table 3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table3Row {
    /// Trial set, from 1.
    pub set: usize,
    /// `[max, mean, std]` of the error (mm) per method.
    pub stats_mm: [Option<[f64; 3]>; N_METHODS],
    /// `√(mean trace)` of the bound (mm).
    pub bound_rms_mm: Option<f64>,
    /// Presses in the set.
    pub trials: usize,
    /// The source's `(max, mean, std)`, mm.
    pub published_mm: (f64, f64, f64),
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// The swept value.
    pub x: f64,
    /// Mean samples used per trial.
    pub mean_samples: f64,
    /// Mean measured spread of the force directions (degrees).
    pub mean_spread_deg: f64,
    /// Trials.
    pub trials: usize,
    /// Per-method summary.
    pub summary: MethodSummary,
}

/// A sweep of one setting.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    /// What is swept.
    pub name: String,
    /// Axis label with unit.
    pub x_label: String,
    /// The points, by increasing `x`.
    pub points: Vec<SweepPoint>,
}

impl Sweep {
    /// RMS errors (mm) of `method` as `(x, rms)` pairs.
    pub fn series(&self, method: ComparedMethod) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .filter_map(|p| p.summary.rms_error_mm[method.index()].map(|e| (p.x, e)))
            .collect()
    }

    /// RMS errors (mm) of `method` with their standard errors, as
    /// `(x, rms, se)` (se 0 when unknown).
    pub fn series_with_errors(&self, method: ComparedMethod) -> Vec<(f64, f64, f64)> {
        self.points
            .iter()
            .filter_map(|p| {
                let i = method.index();
                p.summary.rms_error_mm[i].map(|e| (p.x, e, p.summary.rms_error_se_mm[i].unwrap_or(0.0)))
            })
            .collect()
    }

    /// The bound (mm) as `(x, rms)` pairs.
    pub fn bound_series(&self) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .filter_map(|p| p.summary.bound_rms_mm.map(|e| (p.x, e)))
            .collect()
    }

    /// The smallest `x` from which on every point has an RMS error below
    /// `threshold_mm` (for settings where larger is better).
    pub fn threshold_from_below(&self, method: ComparedMethod, threshold_mm: f64) -> Option<f64> {
        let mut answer = None;
        for p in self.points.iter().rev() {
            match p.summary.rms_error_mm[method.index()] {
                Some(e) if e < threshold_mm && p.summary.failures[method.index()] == 0 => answer = Some(p.x),
                _ => break,
            }
        }
        answer
    }

    /// The largest `x` up to which every point has an RMS error below
    /// `threshold_mm` (for settings where smaller is better).
    pub fn threshold_from_above(&self, method: ComparedMethod, threshold_mm: f64) -> Option<f64> {
        let mut answer = None;
        for p in &self.points {
            match p.summary.rms_error_mm[method.index()] {
                Some(e) if e < threshold_mm && p.summary.failures[method.index()] == 0 => answer = Some(p.x),
                _ => break,
            }
        }
        answer
    }
}

/// One row of the sensor comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensorRow {
    /// Preset name.
    pub sensor: String,
    /// What it is.
    pub description: String,
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Probe length (m) and press force (N) used with it.
    pub probe_length_m: f64,
    /// Press force (N).
    pub peak_force_n: f64,
    /// Force noise (N).
    pub force_noise_n: f64,
    /// Torque noise (N·m).
    #[serde(rename = "torque_noise_nm")]
    pub torque_noise_n_m: f64,
    /// The result.
    pub point: SweepPoint,
}

/// Under which conditions each method's RMS error stays below a threshold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Condition {
    /// The method.
    pub method: ComparedMethod,
    /// The threshold (mm).
    pub threshold_mm: f64,
    /// Smallest cone half-angle (degrees) from which on the error is below it.
    pub min_cone_half_angle_deg: Option<f64>,
    /// Smallest number of samples from which on it is below it.
    pub min_samples: Option<f64>,
    /// Largest force noise (N) up to which it is below it.
    pub max_force_noise_n: Option<f64>,
}

/// Everything the experiment produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperResults {
    /// The settings.
    pub config: ExperimentConfig,
    /// Table 1 rows.
    pub table1: Vec<Table1Row>,
    /// Table 1 summary.
    pub table1_summary: MethodSummary,
    /// Table 1 again with an ideal calibration (no bias, drift, cross-talk).
    pub table1_ideal_summary: MethodSummary,
    /// Table 2 rows.
    pub table2: Vec<Table2Row>,
    /// Table 3 rows.
    pub table3: Vec<Table3Row>,
    /// Error against the cone half-angle.
    pub spread_sweep: Sweep,
    /// Error against the number of samples (sample rate swept).
    pub samples_sweep: Sweep,
    /// Error against the noise level (Mini45 noise scaled).
    pub noise_sweep: Sweep,
    /// One row per sensor preset.
    pub sensors: Vec<SensorRow>,
    /// When the errors stay below 1 mm and 0.5 mm.
    pub conditions: Vec<Condition>,
    /// Trials run in all.
    pub trials: usize,
}

/// Summarises trials per method.
pub fn summarise(outcomes: &[TrialOutcome]) -> MethodSummary {
    let mut rms = [None; N_METHODS];
    let mut rms_se = [None; N_METHODS];
    let mut mean = [None; N_METHODS];
    let mut failures = [0; N_METHODS];
    let mut efficiency = [None; N_METHODS];
    let bounds: Vec<f64> = outcomes.iter().filter_map(|o| o.bound.map(|c| c.trace())).collect();
    let bound_mse = (!bounds.is_empty()).then(|| bounds.iter().sum::<f64>() / bounds.len() as f64);
    for m in METHODS {
        let errors: Vec<f64> = outcomes.iter().filter_map(|o| o.error(m).map(|e| e.norm())).collect();
        failures[m.index()] = outcomes.len() - errors.len();
        if errors.is_empty() {
            continue;
        }
        let n = errors.len() as f64;
        let mse = errors.iter().map(|e| e * e).sum::<f64>() / n;
        rms[m.index()] = Some(mse.sqrt() * 1e3);
        if errors.len() >= 2 && mse > 0.0 {
            let var = errors.iter().map(|e| (e * e - mse).powi(2)).sum::<f64>() / (n - 1.0);
            rms_se[m.index()] = Some((var / n).sqrt() / (2.0 * mse.sqrt()) * 1e3);
        }
        mean[m.index()] = Some(errors.iter().sum::<f64>() / n * 1e3);
        efficiency[m.index()] = bound_mse.filter(|_| mse > 0.0).map(|b| b / mse);
    }
    MethodSummary {
        rms_error_mm: rms,
        rms_error_se_mm: rms_se,
        mean_error_mm: mean,
        failures,
        bound_rms_mm: bound_mse.map(|b| b.sqrt() * 1e3),
        efficiency,
    }
}

fn sweep_point(x: f64, outcomes: &[TrialOutcome]) -> SweepPoint {
    let n = outcomes.len().max(1) as f64;
    SweepPoint {
        x,
        mean_samples: outcomes.iter().map(|o| o.samples_used as f64).sum::<f64>() / n,
        mean_spread_deg: outcomes.iter().map(|o| o.spread_deg).sum::<f64>() / n,
        trials: outcomes.len(),
        summary: summarise(outcomes),
    }
}

/// The setup of a probe press at `touch`.
fn probe_setup(config: &ExperimentConfig, sensor: &SensorModel, touch: &Touch, seed: u64) -> TrialSetup {
    let tool = config.probe();
    let n_s = touch.push_direction_in_sensor();
    let centre = tool.tip_centre().unwrap_or_default();
    let contact = ContactSpec {
        label: cube::FACE_NAMES[touch.face].into(),
        point_in_sensor: Point3::from(centre - n_s * config.tip_radius_m),
        push_direction: n_s,
        share: 1.0,
        cone_half_angle_deg: config.cone_half_angle_deg,
        wander_hz: 1.5,
        migration_m: None,
    };
    TrialSetup {
        sensor: sensor.clone(),
        tool,
        payload: MassProperties::new(0.12, Vector3::new(0.0, 0.0, 0.06)),
        world_from_sensor: touch.world_from_sensor,
        contact,
        profile: ForceProfile::press(config.peak_force_n),
        nominal_probe_length_m: Some(config.probe_length_m + config.nominal_length_error_m),
        seed,
    }
}

fn run_all(config: &ExperimentConfig, setups: &[TrialSetup]) -> Result<Vec<TrialOutcome>> {
    par_map(setups, config.threads, run_trial).into_iter().collect()
}

fn tilt_range_rad(config: &ExperimentConfig) -> (f64, f64) {
    (radians(config.tilt_range_deg.0), radians(config.tilt_range_deg.1))
}

/// The five faces a probe pointing down can reach (all but the bottom).
const REACHABLE_FACES: [usize; 5] = [0, 1, 2, 3, 4];

fn table1(config: &ExperimentConfig, sensor: &SensorModel) -> Result<(Vec<Touch>, Vec<TrialOutcome>)> {
    let mut rng = Rng::stream(config.seed, "table1/geometry");
    let touches: Vec<Touch> = (0..config.table1_points)
        .map(|_| {
            let face = REACHABLE_FACES[(rng.uniform() * REACHABLE_FACES.len() as f64) as usize % 5];
            Touch::random_on(face, tilt_range_rad(config), &mut rng)
        })
        .collect();
    let setups: Vec<TrialSetup> = touches
        .iter()
        .enumerate()
        .map(|(i, t)| probe_setup(config, sensor, t, config.seed_for(&format!("table1/{i}"))))
        .collect();
    Ok((touches, run_all(config, &setups)?))
}

fn std_world(outcomes: &[TrialOutcome], method: ComparedMethod) -> Option<(Matrix3<f64>, usize)> {
    let errors: Vec<Vector3<f64>> = outcomes.iter().filter_map(|o| o.error_world(method)).collect();
    if errors.len() < 2 {
        return None;
    }
    let n = errors.len() as f64;
    let mean: Vector3<f64> = errors.iter().sum::<Vector3<f64>>() / n;
    let mut cov = Matrix3::zeros();
    for e in &errors {
        let d = e - mean;
        cov += d * d.transpose();
    }
    Some((cov / (n - 1.0), errors.len()))
}

fn axis_stds_mm(cov: &Matrix3<f64>) -> [f64; 4] {
    let s = |i: usize| cov[(i, i)].max(0.0).sqrt() * 1e3;
    [s(0), s(1), s(2), (cov.trace().max(0.0) / 3.0).sqrt() * 1e3]
}

fn table2(config: &ExperimentConfig) -> Result<(Vec<Table2Row>, usize)> {
    let mut rng = Rng::stream(config.seed, "table2/geometry");
    let faces = [4usize, 0, 1, 2, 3, 5];
    let mut setups = Vec::new();
    for (k, &face) in faces.iter().enumerate().take(config.table2_points) {
        let touch = Touch::random_on(face, tilt_range_rad(config), &mut rng);
        for trial in 0..config.table2_trials {
            let mut force_rng = Rng::stream(config.seed, &format!("table2/{k}/{trial}/force"));
            let mut s = probe_setup(
                config,
                &config.sensor,
                &touch,
                config.seed_for(&format!("table2/{k}/{trial}")),
            );
            s.profile = ForceProfile::press(force_rng.uniform_range(6.0, 14.0));
            setups.push(s);
        }
    }
    let outcomes = run_all(config, &setups)?;
    let rows = outcomes
        .chunks(config.table2_trials)
        .enumerate()
        .map(|(k, chunk)| {
            let bounds: Vec<Matrix3<f64>> = chunk.iter().filter_map(TrialOutcome::bound_world).collect();
            let bound = (!bounds.is_empty()).then(|| bounds.iter().sum::<Matrix3<f64>>() / bounds.len() as f64);
            let mut std_mm = [None; N_METHODS];
            let mut efficiency = [None; N_METHODS];
            for m in METHODS {
                if let Some((cov, _)) = std_world(chunk, m) {
                    std_mm[m.index()] = Some(axis_stds_mm(&cov));
                    efficiency[m.index()] = bound.filter(|_| cov.trace() > 0.0).map(|b| b.trace() / cov.trace());
                }
            }
            Table2Row {
                point: ["A", "B", "C", "D", "E", "F"][k].into(),
                face: cube::FACE_NAMES[faces[k]].into(),
                std_mm,
                bound_std_mm: bound.as_ref().map(axis_stds_mm),
                efficiency,
                trials: chunk.len(),
                published_mm: published::TABLE2_MM[k],
            }
        })
        .collect();
    Ok((rows, outcomes.len()))
}

fn table3(config: &ExperimentConfig) -> Result<(Vec<Table3Row>, usize)> {
    use crate::dmath::tangent_basis;
    let mut setups = Vec::new();
    for set in 0..config.table3_sets {
        let mut rng = Rng::stream(config.seed, &format!("table3/{set}/geometry"));
        for trial in 0..config.table3_trials {
            let face = REACHABLE_FACES[(rng.uniform() * 5.0) as usize % 5];
            let touch = Touch::random_on(face, tilt_range_rad(config), &mut rng);
            let mut s = probe_setup(
                config,
                &config.sensor,
                &touch,
                config.seed_for(&format!("table3/{set}/{trial}")),
            );
            // The patch spreads over the ball (the point moves into the tool,
            // along the push direction) and the soft surface shears sideways.
            let n = s.contact.push_direction;
            let (e1, e2) = tangent_basis(&n);
            let phi = rng.uniform_range(0.0, std::f64::consts::TAU);
            let slide = (e1 * crate::dmath::cos(phi) + e2 * crate::dmath::sin(phi)) * config.deformation_m.1;
            s.contact.migration_m = Some(n * config.deformation_m.0 + slide);
            s.profile = ForceProfile::press(1.5 * config.peak_force_n);
            setups.push(s);
        }
    }
    let outcomes = run_all(config, &setups)?;
    let rows = outcomes
        .chunks(config.table3_trials)
        .enumerate()
        .map(|(set, chunk)| {
            let mut stats = [None; N_METHODS];
            for m in METHODS {
                let e: Vec<f64> = chunk
                    .iter()
                    .filter_map(|o| o.error(m).map(|e| e.norm() * 1e3))
                    .collect();
                if e.len() >= 2 {
                    let n = e.len() as f64;
                    let mean = e.iter().sum::<f64>() / n;
                    let var = e.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
                    let max = e.iter().copied().fold(0.0, f64::max);
                    stats[m.index()] = Some([max, mean, var.sqrt()]);
                }
            }
            Table3Row {
                set: set + 1,
                stats_mm: stats,
                bound_rms_mm: summarise(chunk).bound_rms_mm,
                trials: chunk.len(),
                published_mm: published::TABLE3_MM[set],
            }
        })
        .collect();
    Ok((rows, outcomes.len()))
}

/// The sweeps' base press: a top-face touch tilted 20°, random azimuth
/// and roll, with an ideal calibration (so that the bound, which knows only
/// the noise, is the right yardstick).
fn sweep_setups(
    config: &ExperimentConfig,
    label: &str,
    trials: usize,
    sensor: &SensorModel,
    edit: impl Fn(&mut TrialSetup),
) -> Vec<TrialSetup> {
    (0..trials)
        .map(|trial| {
            let mut rng = Rng::stream(config.seed, &format!("{label}/{trial}/geometry"));
            let az = rng.uniform_range(0.0, std::f64::consts::TAU);
            let roll = rng.uniform_range(0.0, std::f64::consts::TAU);
            let touch = Touch::new(4, 0.0, 0.0, radians(20.0), az, roll);
            let mut s = probe_setup(config, sensor, &touch, config.seed_for(&format!("{label}/{trial}")));
            s.nominal_probe_length_m = None;
            edit(&mut s);
            s
        })
        .collect()
}

fn run_sweep(
    config: &ExperimentConfig,
    name: &str,
    x_label: &str,
    xs: &[f64],
    make: impl Fn(f64, usize) -> Vec<TrialSetup>,
    x_of: impl Fn(f64, &[TrialOutcome]) -> f64,
) -> Result<(Sweep, usize)> {
    let mut setups = Vec::new();
    for (i, &x) in xs.iter().enumerate() {
        setups.extend(make(x, i));
    }
    let outcomes = run_all(config, &setups)?;
    let per = config.sweep_trials;
    let points = outcomes
        .chunks(per)
        .zip(xs)
        .map(|(chunk, &x)| sweep_point(x_of(x, chunk), chunk))
        .collect();
    Ok((
        Sweep {
            name: name.into(),
            x_label: x_label.into(),
            points,
        },
        outcomes.len(),
    ))
}

/// Runs every table and sweep: Tables 1 (with a real and an ideal
/// calibration), 2 and 3, the spread, samples and noise sweeps, the sensor
/// presets, and when the thresholds hold.
///
/// # Errors
/// An invalid configuration or a failure of the core on simulated data.
pub fn run(config: &ExperimentConfig) -> Result<PaperResults> {
    config.validate()?;
    let mut trials = 0;
    let (touches, t1) = table1(config, &config.sensor)?;
    let (_, t1_ideal) = table1(config, &config.sensor.clone().ideal_calibration())?;
    trials += t1.len() + t1_ideal.len();
    let table1 = table1_rows(&touches, &t1);
    let (table2, n2) = table2(config)?;
    let (table3, n3) = table3(config)?;
    trials += n2 + n3;
    let ideal = config.sensor.clone().ideal_calibration();
    let (spread_sweep, n) = spread_sweep(config, &ideal)?;
    trials += n;
    let (samples_sweep, n) = samples_sweep(config, &ideal)?;
    trials += n;
    let (noise_sweep, n) = noise_sweep(config, &ideal)?;
    trials += n;
    let (sensors, n) = sensor_rows(config)?;
    trials += n;
    let conditions = conditions(&spread_sweep, &samples_sweep, &noise_sweep);
    Ok(PaperResults {
        config: config.clone(),
        table1,
        table1_summary: summarise(&t1),
        table1_ideal_summary: summarise(&t1_ideal),
        table2,
        table3,
        spread_sweep,
        samples_sweep,
        noise_sweep,
        sensors,
        conditions,
        trials,
    })
}

/// Table 1's rows from its touches and their outcomes.
fn table1_rows(touches: &[Touch], t1: &[TrialOutcome]) -> Vec<Table1Row> {
    touches
        .iter()
        .zip(t1)
        .enumerate()
        .map(|(i, (touch, o))| Table1Row {
            point: i + 1,
            face: cube::FACE_NAMES[touch.face].into(),
            point_world_mm: [
                touch.point_world.x * 1e3,
                touch.point_world.y * 1e3,
                touch.point_world.z * 1e3,
            ],
            tilt_deg: degrees(touch.tilt_rad),
            spread_deg: o.spread_deg,
            samples: o.samples_used,
            error_mm: METHODS.map(|m| o.error(m).map(|e| e.norm() * 1e3)),
            bound_rms_mm: o.bound.map(|c| c.trace().max(0.0).sqrt() * 1e3),
            published_mm: published::TABLE1_MM[i],
        })
        .collect()
}

/// The RMS error against the friction cone's half-angle (ideal
/// calibration), and its number of trials.
fn spread_sweep(config: &ExperimentConfig, ideal: &SensorModel) -> Result<(Sweep, usize)> {
    let per = config.sweep_trials;
    let cones = &config.cones_deg;
    run_sweep(
        config,
        "spread",
        "friction-cone half-angle (degrees)",
        cones,
        |cone, i| {
            sweep_setups(config, &format!("spread/{i}"), per, ideal, |s| {
                s.contact.cone_half_angle_deg = cone;
            })
        },
        |x, _| x,
    )
}

/// The RMS error against the samples per press (the sample rate), and its
/// number of trials.
fn samples_sweep(config: &ExperimentConfig, ideal: &SensorModel) -> Result<(Sweep, usize)> {
    let per = config.sweep_trials;
    let rates = &config.rates_hz;
    run_sweep(
        config,
        "samples",
        "samples per press",
        rates,
        |rate, i| {
            sweep_setups(config, &format!("samples/{i}"), per, ideal, |s| {
                s.sensor.rate_hz = rate;
            })
        },
        |_, chunk| chunk.iter().map(|o| o.samples_used as f64).sum::<f64>() / chunk.len().max(1) as f64,
    )
}

/// The RMS error against the noise level (force and torque scaled alike),
/// and its number of trials.
fn noise_sweep(config: &ExperimentConfig, ideal: &SensorModel) -> Result<(Sweep, usize)> {
    let per = config.sweep_trials;
    let scales = &config.noise_scales;
    run_sweep(
        config,
        "noise",
        "force noise std (N); torque noise scaled alike",
        scales,
        |scale, i| {
            let mut sensor = ideal.clone();
            sensor.force_noise_std_n *= scale;
            sensor.torque_noise_std_n_m *= scale;
            sweep_setups(config, &format!("noise/{i}"), per, &sensor, |_| {})
        },
        |scale, _| ideal.force_noise_std_n.x * scale,
    )
}

/// The sweeps' base press with each sensor preset (ideal calibration), and
/// the number of trials.
fn sensor_rows(config: &ExperimentConfig) -> Result<(Vec<SensorRow>, usize)> {
    let mut trials = 0;
    let mut sensors = Vec::new();
    for (name, length, force) in [
        ("nano17", 0.05, 3.0),
        ("mini45", 0.15, 10.0),
        ("gamma", 0.15, 10.0),
        ("ft300", 0.15, 10.0),
    ] {
        let sensor = SensorModel::preset(name)?.ideal_calibration();
        let mut cfg = config.clone();
        cfg.probe_length_m = length;
        cfg.peak_force_n = force;
        if name == "nano17" {
            cfg.tip_radius_m = 0.0015;
        }
        let setups = sweep_setups(&cfg, &format!("sensor/{name}"), config.sensor_trials, &sensor, |_| {});
        let outcomes = run_all(config, &setups)?;
        trials += outcomes.len();
        let (f, m) = sensor.effective_noise_std();
        sensors.push(SensorRow {
            sensor: name.into(),
            description: sensor.description.clone(),
            rate_hz: sensor.rate_hz,
            probe_length_m: length,
            peak_force_n: force,
            force_noise_n: f.x,
            torque_noise_n_m: m.x,
            point: sweep_point(sensor.rate_hz, &outcomes),
        });
    }

    Ok((sensors, trials))
}

/// Per localizer and threshold (1 and 0.5 mm), the limits of each sweep
/// within which the error stays below it.
fn conditions(spread_sweep: &Sweep, samples_sweep: &Sweep, noise_sweep: &Sweep) -> Vec<Condition> {
    let mut conditions = Vec::new();
    for threshold_mm in [1.0, 0.5] {
        for method in [
            ComparedMethod::Paper,
            ComparedMethod::PaperWide,
            ComparedMethod::Lsq,
            ComparedMethod::Robust,
        ] {
            conditions.push(Condition {
                method,
                threshold_mm,
                min_cone_half_angle_deg: spread_sweep.threshold_from_below(method, threshold_mm),
                min_samples: samples_sweep.threshold_from_below(method, threshold_mm),
                max_force_noise_n: noise_sweep.threshold_from_above(method, threshold_mm),
            });
        }
    }

    conditions
}
