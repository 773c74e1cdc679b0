//! The JSON output of `ftloc locate --format json` and `ftloc live`
//! (documented in `docs/locate.md`): one [`ContactJson`] per contact event;
//! `locate` wraps them in a [`LocateJson`] with the run's provenance (ftloc's
//! version, the log, the noise model, the warnings) and, with `--truth`,
//! the comparison with a simulator's truth.

use ftloc_core::events::{BaselineModel, Level};
use ftloc_core::{ContactResult, Estimate};
use serde::{Deserialize, Serialize};

/// Units of every number in the output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Units {
    /// Time unit.
    pub time: String,
    /// Length unit.
    pub length: String,
    /// Force unit.
    pub force: String,
    /// Torque unit.
    pub torque: String,
}

impl Default for Units {
    fn default() -> Self {
        Self {
            time: "s".into(),
            length: "m".into(),
            force: "N".into(),
            torque: "N*m".into(),
        }
    }
}

/// A line in the sensor frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineJson {
    /// Point of the line nearest the sensor origin (m).
    pub point: [f64; 3],
    /// Unit direction (the direction of the force).
    pub direction: [f64; 3],
}

/// One contact event. The fields up to `spread_deg` are the fixed interface;
/// the others are ftloc's own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactJson {
    /// Onset time (s, log time base).
    pub t_start: f64,
    /// End time (s, log time base).
    pub t_end: f64,
    /// Samples in the event.
    pub samples: usize,
    /// Whether the data fix a point; when false, `point`, `std` and
    /// `covariance` are null and only `line` is meaningful.
    pub observable: bool,
    /// Contact point in the sensor frame (m).
    pub point: Option<[f64; 3]>,
    /// One-sigma standard deviation per axis (m).
    pub std: Option<[f64; 3]>,
    /// 3×3 covariance (m²), row major.
    pub covariance: Option<[[f64; 3]; 3]>,
    /// The line of action.
    pub line: LineJson,
    /// RMS torque residual (N·m).
    pub residual_rms: f64,
    /// Largest force magnitude in the event (N).
    pub peak_force: f64,
    /// Spread of the force directions (degrees).
    pub spread_deg: f64,
    /// Chi-square of the fit divided by its degrees of freedom (≈ 1 for a
    /// clean single point contact).
    pub reduced_chi_square: f64,
    /// Mean pitch `Σ f·m / Σ |f|²` (m); large for torsion or two contacts.
    pub mean_pitch_m: f64,
    /// Warnings about this event (second contact, torsion, saturation, ...).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub flags: Vec<String>,
    /// Spikes (isolated outliers) removed inside the event.
    #[serde(default)]
    pub spikes: u64,
    /// The quiet levels the event was measured against.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baseline: Option<BaselineJson>,
    /// With `--tool-mesh`: which estimate `point` is, `wrench` (the
    /// geometry-free one, or none), `mesh` (the line of action's entry into
    /// the mesh) or `fused` (the geometry-free point constrained to the
    /// surface); absent without a mesh.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// With `--tool-mesh`: what the mesh said about this contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshContactJson>,
}

/// What the tool's mesh said about one contact (`--tool-mesh`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshContactJson {
    /// Crossings of the line of action with the mesh where the force
    /// pushes in (more than one on a concave tool).
    pub inward_crossings: usize,
    /// The surface's unit outward normal at the point, when there is one.
    pub normal: Option<[f64; 3]>,
    /// For a contact observable without the mesh: the chi-square (1 degree
    /// of freedom) of its point's offset from the surface along the normal;
    /// above 10.83 it is flagged `off_surface` and not snapped.
    pub surface_chi_square: Option<f64>,
    /// The geometry-free point (m) before it was constrained to the surface
    /// (`source` `fused`).
    pub wrench_point: Option<[f64; 3]>,
}

/// The quiet levels subtracted from an event's samples (linearly
/// interpolated in time when both are there).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineJson {
    /// The level before the event.
    pub before: Option<LevelJson>,
    /// The level after the event.
    pub after: Option<LevelJson>,
}

/// One quiet level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelJson {
    /// First and last sample time (s) of the quiet stretch.
    pub t_start: f64,
    /// Last sample time (s).
    pub t_end: f64,
    /// Samples behind it.
    pub samples: usize,
    /// The level `[fx, fy, fz, tx, ty, tz]` (N, N*m).
    pub wrench: [f64; 6],
}

impl LevelJson {
    fn of(level: &Level) -> Self {
        let v = level.wrench.to_vector();
        Self {
            t_start: level.start_secs,
            t_end: level.end_secs,
            samples: level.samples,
            wrench: [v[0], v[1], v[2], v[3], v[4], v[5]],
        }
    }
}

impl BaselineJson {
    /// The levels of a baseline model; `None` when it has none.
    pub fn of(model: &BaselineModel) -> Option<Self> {
        model.is_some().then(|| Self {
            before: model.before.as_ref().map(LevelJson::of),
            after: model.after.as_ref().map(LevelJson::of),
        })
    }
}

impl ContactJson {
    /// The JSON entry of an estimate for an event from `t_start` to `t_end`
    /// whose largest force was `peak_force` (N).
    pub fn from_estimate(estimate: &Estimate, t_start: f64, t_end: f64, peak_force: f64) -> Self {
        let d = &estimate.diagnostics;
        Self {
            t_start,
            t_end,
            samples: d.samples,
            observable: estimate.observable(),
            point: estimate.point().map(|p| p.coords.into()),
            std: estimate.std_m().map(|s| s.into()),
            covariance: estimate.covariance().map(|c| {
                let mut rows = [[0.0; 3]; 3];
                for (i, row) in rows.iter_mut().enumerate() {
                    for (j, v) in row.iter_mut().enumerate() {
                        *v = c[(i, j)];
                    }
                }
                rows
            }),
            line: LineJson {
                point: estimate.line.point.coords.into(),
                direction: estimate.line.direction.into(),
            },
            residual_rms: d.residual_rms_n_m,
            peak_force,
            spread_deg: d.spread_deg,
            reduced_chi_square: finite_or_zero(d.reduced_chi_square()),
            mean_pitch_m: d.mean_pitch_m,
            flags: Vec::new(),
            spikes: 0,
            baseline: None,
            source: None,
            mesh: None,
        }
    }

    /// The JSON entry of a contact event: its estimate, flags, spikes and
    /// baseline levels.
    pub fn from_result(r: &ContactResult) -> Self {
        let mut c = Self::from_estimate(&r.estimate, r.t_start, r.t_end, r.peak_force_n);
        c.flags = r.flags.iter().map(|f| f.as_str().to_owned()).collect();
        c.spikes = r.spikes;
        c.baseline = BaselineJson::of(&r.baseline);
        c
    }
}

/// The whole output object of `ftloc locate --format json`.
///
/// `frame`, `units`, `method` and `contacts` are the fixed interface; the
/// provenance fields after them are absent when not set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocateJson {
    /// Always `"sensor"`.
    pub frame: String,
    /// Units of all numbers.
    pub units: Units,
    /// The method used (`lsq`, `robust`, `paper`).
    pub method: String,
    /// Contact events in time order.
    pub contacts: Vec<ContactJson>,
    /// The version of ftloc that produced the output.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ftloc_version: Option<String>,
    /// The input log.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<LogJson>,
    /// The noise model the events were detected and localised with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseJson>,
    /// The warnings printed on stderr, one line each (without the
    /// `ftloc: warning: ` prefix).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warnings: Option<Vec<String>>,
    /// The same warnings as data, in the same order: each one's kind and
    /// text (docs/locate.md, "Warnings").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warning_details: Option<Vec<WarningJson>>,
    /// With `--truth`: each contact against the simulator's truth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<TruthJson>,
}

impl LocateJson {
    /// The output object for `method` and its contacts (no provenance).
    pub fn new(method: &str, contacts: Vec<ContactJson>) -> Self {
        Self {
            frame: "sensor".into(),
            units: Units::default(),
            method: method.into(),
            contacts,
            ftloc_version: None,
            log: None,
            noise: None,
            warnings: None,
            warning_details: None,
            truth: None,
        }
    }
}

/// One warning as data: what kind of case it is and its text.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct WarningJson {
    /// A stable snake_case name of the case (`skipped_rows`,
    /// `time_unit_ignored`, `mesh_size`, ...; the table in docs/locate.md).
    pub kind: String,
    /// The text printed on stderr (without the `ftloc: warning: ` prefix).
    pub message: String,
}

/// The input log of a `locate` run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogJson {
    /// The path as given (`<stdin>` for standard input).
    pub file: String,
    /// `csv`, `csv+gzip`, `csv+zstd` or `ros2 bag`.
    pub format: String,
    /// CSV: where the column names came from: `line N` (the header line),
    /// `--columns`, or the recognised headerless layout.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<String>,
    /// CSV: the field delimiter (`,`, `;`, `tab`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delimiter: Option<String>,
    /// The column(s) the times come from (`t`, `sec,nanosec`,
    /// `field.header.stamp`, `header.stamp` in a bag); null with `--rate`.
    pub time_column: Option<String>,
    /// The unit of the time column as read (`s`, `ms`, `us`, `ns`, `s,ns`
    /// for a ROS 2 stamp pair); null with `--rate`.
    pub time_unit: Option<String>,
    /// Samples read.
    pub samples: u64,
    /// Time of the first and the last sample (s, the log's time base);
    /// null without samples.
    pub t_first: Option<f64>,
    /// Time of the last sample (s).
    pub t_last: Option<f64>,
    /// The median sample rate (Hz) of the log's start; null when unknown.
    pub rate_hz: Option<f64>,
    /// Spikes (isolated outliers) removed over the whole log.
    #[serde(default)]
    pub spikes: u64,
    /// The motion inputs found: `imu` (accelerometer and gyro), `pose`
    /// (position and orientation), `imu+pose`, or null.
    #[serde(default)]
    pub motion: Option<String>,
    /// Where each motion input comes from (`IMU: topic /imu`, `pose: the
    /// /tf chain world → ft_sensor`); omitted when there is none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub motion_sources: Vec<String>,
}

/// A noise model: the per-axis one-sigma noise of one sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseJson {
    /// `given` (`--noise-force`/`--noise-torque`) or `estimated` (from the
    /// quietest stretch of the log's start).
    pub source: String,
    /// Force noise per axis (N).
    pub force_std_n: [f64; 3],
    /// Torque noise per axis (N·m).
    #[serde(rename = "torque_std_nm")]
    pub torque_std_n_m: [f64; 3],
}

/// The contacts of a run against a simulator's truth (`--truth`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthJson {
    /// The truth file.
    pub file: String,
    /// Contact events in the truth (kinds `press`, `impact`, `hold`; a
    /// `cable` catch or a `motion` of the wrist is not counted).
    pub events: usize,
    /// Truth contact events (0-based `index`) that no contact overlaps in time.
    pub missed_events: Vec<usize>,
    /// One entry per contact, in the order of `contacts`.
    pub contacts: Vec<TruthContactJson>,
    /// Over the contacts with a point and a truth.
    pub summary: TruthSummaryJson,
}

/// One contact against the truth event it overlaps most.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthContactJson {
    /// The contact's number (1-based, as in the table).
    pub contact: usize,
    /// The truth event's `index` (0-based): the contact event it overlaps
    /// most, else the `cable` or `motion` event it overlaps (then `note`
    /// says so and it is not compared); null when the contact overlaps no
    /// event (a false detection).
    pub event: Option<usize>,
    /// The true point (m, sensor frame).
    pub true_point: Option<[f64; 3]>,
    /// Estimate minus truth (m); null without a point.
    pub error: Option<[f64; 3]>,
    /// Length of `error` (m).
    pub error_m: Option<f64>,
    /// Normalised estimation error squared `eᵀ C⁻¹ e` (χ² with 3 degrees of
    /// freedom when the covariance is honest: mean 3).
    pub nees: Option<f64>,
    /// Why the contact is not compared, or what to keep in mind (`two
    /// contacts in the event`, `not observable`, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// The errors of a run's contacts against the truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthSummaryJson {
    /// Contacts compared (a point, a single-contact truth event).
    pub compared: usize,
    /// Median error (m).
    pub median_error_m: Option<f64>,
    /// Largest error (m).
    pub max_error_m: Option<f64>,
    /// RMS error (m).
    pub rms_error_m: Option<f64>,
    /// Mean NEES (3 for an honest covariance).
    pub mean_nees: Option<f64>,
    /// The central 99 % band of the mean of n χ²(3) values (n = the
    /// contacts with a NEES; their sum is χ²(3n)): an honest covariance gives
    /// a mean NEES inside it 99 times out of 100.
    pub mean_nees_band_99: Option<[f64; 2]>,
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}
