//! Scenarios: everything a simulation needs, and the named presets of
//! `ftloc simulate`.

use nalgebra::{Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::dmath::{axis_angle, radians, wxyz};
use crate::error::{Result, SimError};
use crate::event::{ContactSpec, EventSpec, ForceProfile};
use crate::imu::ImuModel;
use crate::load::LoadSpec;
use crate::motion::Motion;
use crate::payload::MassProperties;
use crate::sensor::SensorModel;
use crate::tool::{Site, Tool};

/// Unit of the torque columns written to the CSV log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum OutputTorqueUnit {
    /// Newton-metres (the default of the log format).
    #[serde(rename = "Nm")]
    Nm,
    /// Newton-millimetres (`ftloc locate --torque-unit Nmm`).
    #[serde(rename = "Nmm")]
    Nmm,
}

/// Spelling of the CSV header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColumnStyle {
    /// `t,fx,fy,fz,tx,ty,tz[,qw,qx,qy,qz]`.
    Standard,
    /// `time,force_x,force_y,force_z,mx,my,mz[,qw,qx,qy,qz]` (aliases of the log format).
    Renamed,
}

/// How the log is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutputFormat {
    /// Write the `qw,qx,qy,qz` columns of `world_from_sensor`.
    pub orientation_columns: bool,
    /// Unit of the torque columns.
    pub torque_unit: OutputTorqueUnit,
    /// Header spelling.
    pub column_style: ColumnStyle,
    /// Write the `px,py,pz` columns: the sensor origin in the world (m).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub position_columns: bool,
    /// Write the IMU columns `ax,ay,az` (accelerometer, specific force,
    /// m/s²) and `wx,wy,wz` (gyro, rad/s), sensor frame
    /// ([`crate::imu`]).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub imu_columns: bool,
}

impl Default for OutputFormat {
    fn default() -> Self {
        Self {
            orientation_columns: false,
            torque_unit: OutputTorqueUnit::Nm,
            column_style: ColumnStyle::Standard,
            position_columns: false,
            imu_columns: false,
        }
    }
}

impl OutputFormat {
    /// The header's column names.
    pub fn columns(&self) -> Vec<&'static str> {
        let mut c = match self.column_style {
            ColumnStyle::Standard => vec!["t", "fx", "fy", "fz", "tx", "ty", "tz"],
            ColumnStyle::Renamed => vec!["time", "force_x", "force_y", "force_z", "mx", "my", "mz"],
        };
        if self.orientation_columns {
            c.extend(["qw", "qx", "qy", "qz"]);
        }
        if self.position_columns {
            c.extend(["px", "py", "pz"]);
        }
        if self.imu_columns {
            c.extend(["ax", "ay", "az", "wx", "wy", "wz"]);
        }
        c
    }

    /// Whether the log carries motion data (an IMU, or a position with its
    /// orientation) besides the wrench.
    pub fn has_motion(&self) -> bool {
        self.imu_columns || (self.position_columns && self.orientation_columns)
    }
}

/// Sensor faults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Faults {
    /// Mean number of spikes per second (a Poisson process); 0 for none.
    pub spike_rate_hz: f64,
    /// Size of a spike in multiples of the noise standard deviation, per
    /// axis (for [`SpikeShape::EveryAxis`]).
    pub spike_sigmas: f64,
    /// Probability that a sample is lost in transit.
    pub drop_probability: f64,
    /// What one spike of the Poisson process adds to its sample.
    #[serde(default, skip_serializing_if = "SpikeShape::is_every_axis")]
    pub spike_shape: SpikeShape,
    /// Spikes at fixed times, besides the Poisson ones.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub extra_spikes: Vec<SpikeSpec>,
}

impl Default for Faults {
    fn default() -> Self {
        Self {
            spike_rate_hz: 0.0,
            spike_sigmas: 40.0,
            drop_probability: 0.0,
            spike_shape: SpikeShape::EveryAxis,
            extra_spikes: Vec::new(),
        }
    }
}

/// What a random spike adds to its one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SpikeShape {
    /// Every axis offset by `±(0.5…1.5) · spike_sigmas · σ` (random sign per axis).
    #[default]
    EveryAxis,
    /// One axis, drawn uniformly among the six, offset by a random sign
    /// times a size uniform in `force_n` (N, force axes) or `torque_nm`
    /// (N·m, torque axes): a bad cable or ADC bit.
    OneAxis {
        /// Size range `[low, high]` on a force axis (N).
        force_n: [f64; 2],
        /// Size range `[low, high]` on a torque axis (N·m).
        torque_n_m: [f64; 2],
    },
}

impl SpikeShape {
    /// Whether this is the default shape (for serialisation).
    pub fn is_every_axis(&self) -> bool {
        matches!(self, SpikeShape::EveryAxis)
    }
}

/// One spike at a fixed time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpikeSpec {
    /// Its time (s): the sample nearest to it gets the spike.
    pub t_secs: f64,
    /// What it adds `[fx, fy, fz, tx, ty, tz]` (N, N·m).
    pub wrench: [f64; 6],
}

/// A complete simulation setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Name (a preset's name or a custom one).
    pub name: String,
    /// One sentence on what it shows.
    pub description: String,
    /// The sensor.
    pub sensor: SensorModel,
    /// The tool's geometry.
    pub tool: Tool,
    /// The tool's mass properties.
    pub payload: MassProperties,
    /// The wrist's motion.
    pub motion: Motion,
    /// Quiet time before the first event (s, >= 0.3 for bias estimation).
    /// Negative: the log starts inside the first event, this long after
    /// its onset (less than its length).
    pub lead_in_secs: f64,
    /// Quiet time between events (s).
    pub gap_secs: f64,
    /// Quiet time after the last event (s).
    pub tail_secs: f64,
    /// The events, in order; repeated cyclically when `duration_secs` asks
    /// for a longer log.
    pub events: Vec<EventSpec>,
    /// Total length (s); `None` for "just the events".
    pub duration_secs: Option<f64>,
    /// Faults.
    pub faults: Faults,
    /// Persistent external loads (a cable that catches and pulls).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<LoadSpec>,
    /// How the log is written.
    pub output: OutputFormat,
    /// The IMU at the sensor origin, read when `output.imu_columns` asks
    /// for its columns ([`crate::imu`]).
    #[serde(default, skip_serializing_if = "ImuModel::is_default")]
    pub imu: ImuModel,
}

/// The names of the preset scenarios, in `--help` order: the first ten,
/// then the robot logs (what real robots do to the event layer: spikes,
/// motion, taps, a start in contact, a cable, drift, press-and-hold), then
/// the moving robot with motion data (free motion for `ftloc calibrate`,
/// contacts at rest and while moving), then a box tool and a two-finger
/// tool with their meshes (`tool.stl`): straight and turning pushes.
pub const SCENARIO_NAMES: [&str; 27] = [
    "press",
    "impact",
    "moving-payload",
    "spikes",
    "parallel",
    "deformation",
    "second-contact",
    "static-poses",
    "nmm",
    "renamed-columns",
    "dense-spikes",
    "spikes-only",
    "spike-before",
    "moving-wrist",
    "taps",
    "start-in-contact",
    "cable",
    "drift",
    "hold",
    "free-motion",
    "free-translation",
    "moving-contacts",
    "moving-contacts-pose",
    "mesh-straight",
    "mesh-turning",
    "mesh-fingers-straight",
    "mesh-fingers-turning",
];

impl Scenario {
    /// The names of the presets.
    pub fn names() -> &'static [&'static str] {
        &SCENARIO_NAMES
    }

    /// One line per preset: `name: description`.
    pub fn catalogue() -> Vec<(String, String)> {
        SCENARIO_NAMES
            .iter()
            .filter_map(|n| Scenario::by_name(n).ok().map(|s| (s.name, s.description)))
            .collect()
    }

    /// A preset by name.
    ///
    /// # Errors
    /// [`SimError::UnknownScenario`] listing the names.
    pub fn by_name(name: &str) -> Result<Self> {
        match name.to_ascii_lowercase().as_str() {
            "press" => presets::press(),
            "impact" => presets::impact(),
            "moving-payload" => presets::moving_payload(),
            "spikes" => presets::spikes(),
            "parallel" => presets::parallel(),
            "deformation" => presets::deformation(),
            "second-contact" => presets::second_contact(),
            "static-poses" => presets::static_poses(),
            "nmm" => presets::nmm(),
            "renamed-columns" => presets::renamed_columns(),
            "dense-spikes" => robot_logs::dense_spikes(),
            "spikes-only" => robot_logs::spikes_only(),
            "spike-before" => robot_logs::spike_before(),
            "moving-wrist" => robot_logs::moving_wrist(),
            "taps" => robot_logs::taps(),
            "start-in-contact" => robot_logs::start_in_contact(),
            "cable" => robot_logs::cable(),
            "drift" => robot_logs::drift(),
            "hold" => robot_logs::hold(),
            "free-motion" => motion_logs::free_motion(),
            "free-translation" => motion_logs::free_translation(),
            "moving-contacts" => motion_logs::moving_contacts(),
            "moving-contacts-pose" => motion_logs::moving_contacts_pose(),
            "mesh-straight" => mesh_logs::mesh_straight(),
            "mesh-turning" => mesh_logs::mesh_turning(),
            "mesh-fingers-straight" => mesh_logs::mesh_fingers_straight(),
            "mesh-fingers-turning" => mesh_logs::mesh_fingers_turning(),
            _ => Err(SimError::UnknownScenario {
                name: name.to_string(),
                known: SCENARIO_NAMES.join(", "),
            }),
        }
    }

    /// A scenario with no contact at all: the sensor at rest, for noise tests.
    pub fn quiet(sensor: SensorModel, duration_secs: f64) -> Self {
        Self {
            name: "quiet".into(),
            description: "The sensor at rest: no contact, no motion.".into(),
            sensor,
            tool: Tool::default_probe(),
            payload: MassProperties::none(),
            motion: Motion::pointing_down(),
            lead_in_secs: 0.5,
            gap_secs: 0.5,
            tail_secs: 0.5,
            events: Vec::new(),
            duration_secs: Some(duration_secs),
            faults: Faults::default(),
            loads: Vec::new(),
            output: OutputFormat::default(),
            imu: ImuModel::default(),
        }
    }

    /// The same scenario with another sensor (keeps nothing of the old one).
    pub fn with_sensor(mut self, sensor: SensorModel) -> Self {
        self.sensor = sensor;
        self
    }

    /// The same scenario at another sample rate (Hz).
    pub fn with_rate(mut self, rate_hz: f64) -> Self {
        self.sensor.rate_hz = rate_hz;
        self
    }

    /// The same scenario lasting `duration_secs` (events repeat to fill it).
    pub fn with_duration(mut self, duration_secs: f64) -> Self {
        self.duration_secs = Some(duration_secs);
        self
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] naming the first field at fault.
    pub fn validate(&self) -> Result<()> {
        self.sensor.validate()?;
        self.tool.validate()?;
        self.payload.validate()?;
        self.motion.validate()?;
        self.imu.validate()?;
        if self.output.position_columns && !self.output.orientation_columns {
            return Err(SimError::InvalidSetting {
                field: "output",
                value: format!("{:?}", self.output),
                reason: "position columns come with the orientation columns (a pose)",
            });
        }
        for e in &self.events {
            e.validate()?;
        }
        let bad = |field: &'static str, value: f64, reason: &'static str| SimError::InvalidSetting {
            field,
            value: value.to_string(),
            reason,
        };
        for load in &self.loads {
            load.validate()?;
        }
        let first_event_secs = self.events.first().map_or(0.0, |e| e.profile.duration_secs());
        if !(self.lead_in_secs.is_finite() && (self.lead_in_secs >= 0.0 || self.lead_in_secs > -first_event_secs)) {
            return Err(bad(
                "lead_in_secs",
                self.lead_in_secs,
                "must be >= 0, or negative by less than the first event's length (the log starts inside it)",
            ));
        }
        if !(self.gap_secs.is_finite() && self.gap_secs > 0.0) {
            return Err(bad("gap_secs", self.gap_secs, "must be > 0"));
        }
        if !(self.tail_secs.is_finite() && self.tail_secs >= 0.0) {
            return Err(bad("tail_secs", self.tail_secs, "must be >= 0"));
        }
        if let Some(d) = self.duration_secs
            && !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_SECS)
        {
            return Err(bad("duration_secs", d, "must be > 0 and at most 86400 s"));
        }
        let f = &self.faults;
        if !(f.spike_rate_hz.is_finite() && f.spike_rate_hz >= 0.0) {
            return Err(bad("spike_rate_hz", f.spike_rate_hz, "must be >= 0"));
        }
        if !(f.spike_sigmas.is_finite() && f.spike_sigmas >= 0.0) {
            return Err(bad("spike_sigmas", f.spike_sigmas, "must be >= 0"));
        }
        if !(0.0..0.5).contains(&f.drop_probability) {
            return Err(bad("drop_probability", f.drop_probability, "must be in [0, 0.5)"));
        }
        if let SpikeShape::OneAxis { force_n, torque_n_m } = f.spike_shape {
            for [low, high] in [force_n, torque_n_m] {
                if !(low.is_finite() && high.is_finite() && 0.0 <= low && low <= high) {
                    return Err(bad(
                        "spike_shape",
                        low,
                        "size ranges must be finite with 0 <= low <= high",
                    ));
                }
            }
        }
        for spike in &f.extra_spikes {
            if !(spike.t_secs.is_finite() && spike.t_secs >= 0.0 && spike.wrench.iter().all(|x| x.is_finite())) {
                return Err(bad(
                    "extra_spikes",
                    spike.t_secs,
                    "a spike needs a time >= 0 and a finite wrench",
                ));
            }
        }
        Ok(())
    }
}

/// Longest simulated log (s): one day.
pub const MAX_DURATION_SECS: f64 = 86_400.0;

/// A tilted fixed pose: the sensor's `+z` points mostly down, turned 25°
/// about an oblique axis so that gravity loads every axis.
fn tilted_down() -> Motion {
    Motion::Fixed {
        world_from_sensor_wxyz: tilted_down_wxyz(),
    }
}

/// The orientation of [`tilted_down`], `[w, x, y, z]`.
fn tilted_down_wxyz() -> [f64; 4] {
    let down = axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let tilt = axis_angle(&Unit::new_normalize(Vector3::new(1.0, 2.0, 0.5)), radians(25.0));
    wxyz(&(down * tilt))
}

/// Orientations `world_from_sensor` spread over the sphere of gravity
/// directions: the sensor pointing down, tilted by `tilts_deg` about the
/// axes in the horizontal plane at the given azimuths.
fn pose_set(tilts: &[(f64, f64)]) -> Vec<[f64; 4]> {
    let down = axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    tilts
        .iter()
        .map(|&(tilt_deg, azimuth_deg)| {
            let az = radians(azimuth_deg);
            let axis = Unit::new_normalize(Vector3::new(crate::dmath::cos(az), crate::dmath::sin(az), 0.0));
            let spin = axis_angle(&Vector3::z_axis(), radians(0.5 * azimuth_deg));
            wxyz(&(axis_angle(&axis, radians(tilt_deg)) * down * spin))
        })
        .collect()
}

mod mesh_logs;
mod motion_logs;
mod robot_logs;

mod presets {
    use super::*;

    pub(super) fn probe_scenario(name: &str, description: &str, sensor: &str) -> Scenario {
        Scenario {
            name: name.into(),
            description: description.into(),
            sensor: SensorModel::preset(sensor).unwrap_or_else(|_| unreachable!("preset names are fixed")),
            tool: Tool::default_probe(),
            payload: MassProperties::new(0.12, Vector3::new(0.0, 0.0, 0.06)),
            motion: tilted_down(),
            lead_in_secs: 0.5,
            gap_secs: 0.8,
            tail_secs: 0.5,
            events: Vec::new(),
            duration_secs: None,
            faults: Faults::default(),
            loads: Vec::new(),
            output: OutputFormat::default(),
            imu: ImuModel::default(),
        }
    }

    pub(super) fn contact(tool: &Tool, site: Site, label: &str) -> ContactSpec {
        ContactSpec::at_site(tool, &site, label).unwrap_or_else(|e| unreachable!("preset sites are valid: {e}"))
    }

    pub(super) fn tip(polar_deg: f64, azimuth_deg: f64) -> Site {
        Site::Tip { polar_deg, azimuth_deg }
    }

    fn three_presses(tool: &Tool, cone_deg: f64) -> Vec<EventSpec> {
        vec![
            EventSpec::single(
                ForceProfile::press(8.0),
                contact(tool, tip(0.0, 0.0), "tip end").with_cone(cone_deg),
            ),
            EventSpec::single(
                ForceProfile::press(10.0),
                contact(tool, tip(35.0, 60.0), "tip side").with_cone(cone_deg),
            ),
            EventSpec::single(
                ForceProfile::press(5.0),
                contact(
                    tool,
                    Site::Shaft {
                        z_m: 0.09,
                        azimuth_deg: 200.0,
                    },
                    "shaft",
                )
                .with_cone(cone_deg),
            ),
        ]
    }

    pub(super) fn press() -> Result<Scenario> {
        let mut s = probe_scenario(
            "press",
            "Three quasi-static presses on a 150 mm ball-tip probe (ATI Mini45, 1 kHz, static pose, bias and drift).",
            "mini45",
        );
        s.events = three_presses(&s.tool, 15.0);
        Ok(s)
    }

    pub(super) fn renamed_columns() -> Result<Scenario> {
        let mut s = press()?;
        s.name = "renamed-columns".into();
        s.description = "The press scenario with header time,force_x,force_y,force_z,mx,my,mz.".into();
        s.output.column_style = ColumnStyle::Renamed;
        Ok(s)
    }

    pub(super) fn parallel() -> Result<Scenario> {
        let mut s = probe_scenario(
            "parallel",
            "Two presses whose force direction never changes: the point is unobservable, only the line is.",
            "mini45",
        );
        s.events = three_presses(&s.tool, 0.0).into_iter().take(2).collect();
        Ok(s)
    }

    pub(super) fn deformation() -> Result<Scenario> {
        let mut s = probe_scenario(
            "deformation",
            "Three presses into a soft workpiece: the contact point migrates 0.5 mm with the load.",
            "mini45",
        );
        let tool = s.tool.clone();
        let migrate = |c: ContactSpec, lateral: Vector3<f64>| {
            // Sinking 0.3 mm into the surface plus a 0.4 mm slide.
            let n = c.push_direction;
            let slide = (lateral - n * lateral.dot(&n)).normalize() * 0.0004;
            c.with_migration(-n * 0.0003 + slide)
        };
        s.events = vec![
            EventSpec::single(
                ForceProfile::press(12.0),
                migrate(contact(&tool, tip(0.0, 0.0), "tip end"), Vector3::x()),
            ),
            EventSpec::single(
                ForceProfile::press(12.0),
                migrate(contact(&tool, tip(30.0, 140.0), "tip side"), Vector3::y()),
            ),
            EventSpec::single(
                ForceProfile::press(12.0),
                migrate(contact(&tool, tip(50.0, 250.0), "tip flank"), Vector3::z()),
            ),
        ];
        Ok(s)
    }

    pub(super) fn spikes() -> Result<Scenario> {
        let tool = Tool::Cylinder {
            radius_m: 0.02,
            length_m: 0.10,
            base_z_m: 0.02,
        };
        let mut s = probe_scenario(
            "spikes",
            "Three presses on a cylindrical tool (ATI Gamma) with 2 spikes/s of 40 sigma and 1 % dropped samples.",
            "gamma",
        );
        s.payload = MassProperties::new(0.3, Vector3::new(0.0, 0.0, 0.07));
        s.events = vec![
            EventSpec::single(
                ForceProfile::press(10.0),
                contact(
                    &tool,
                    Site::Side {
                        z_frac: 0.8,
                        azimuth_deg: 0.0,
                    },
                    "side",
                ),
            ),
            EventSpec::single(
                ForceProfile::press(15.0),
                contact(
                    &tool,
                    Site::Cap {
                        r_frac: 0.5,
                        azimuth_deg: 45.0,
                    },
                    "end cap",
                ),
            ),
            EventSpec::single(
                ForceProfile::press(10.0),
                contact(
                    &tool,
                    Site::Side {
                        z_frac: 0.4,
                        azimuth_deg: 230.0,
                    },
                    "side",
                ),
            ),
        ];
        s.tool = tool;
        s.faults = Faults {
            spike_rate_hz: 2.0,
            spike_sigmas: 40.0,
            drop_probability: 0.01,
            ..Faults::default()
        };
        Ok(s)
    }

    pub(super) fn impact() -> Result<Scenario> {
        let tool = Tool::Cylinder {
            radius_m: 0.02,
            length_m: 0.10,
            base_z_m: 0.02,
        };
        let mut s = probe_scenario(
            "impact",
            "Four impacts of 20-40 ms on a cylindrical tool (ATI Gamma through a Net F/T at 7 kHz).",
            "gamma",
        );
        s.sensor.rate_hz = 7000.0;
        s.payload = MassProperties::new(0.3, Vector3::new(0.0, 0.0, 0.07));
        s.gap_secs = 0.4;
        let imp = |ms: f64, peak: f64| ForceProfile::Impact {
            duration_secs: ms * 1e-3,
            peak_force_n: peak,
        };
        let c =
            |site: Site, label: &str, ms: f64| contact(&tool, site, label).with_cone(20.0).with_wander_hz(1.5e3 / ms);
        s.events = vec![
            EventSpec::single(
                imp(30.0, 20.0),
                c(
                    Site::Side {
                        z_frac: 0.8,
                        azimuth_deg: 0.0,
                    },
                    "side",
                    30.0,
                ),
            ),
            EventSpec::single(
                imp(20.0, 25.0),
                c(
                    Site::Side {
                        z_frac: 0.5,
                        azimuth_deg: 120.0,
                    },
                    "side",
                    20.0,
                ),
            ),
            EventSpec::single(
                imp(40.0, 15.0),
                c(
                    Site::Cap {
                        r_frac: 0.5,
                        azimuth_deg: 45.0,
                    },
                    "end cap",
                    40.0,
                ),
            ),
            EventSpec::single(
                imp(25.0, 20.0),
                c(
                    Site::Side {
                        z_frac: 0.9,
                        azimuth_deg: 250.0,
                    },
                    "side",
                    25.0,
                ),
            ),
        ];
        s.tool = tool;
        Ok(s)
    }

    pub(super) fn gripper() -> Tool {
        Tool::BoxGripper {
            half_extents_m: Vector3::new(0.04, 0.03, 0.05),
            centre_z_m: 0.08,
        }
    }

    pub(super) fn face(axis: usize, positive: bool, u: f64, v: f64) -> Site {
        Site::Face { axis, positive, u, v }
    }

    pub(super) fn moving_payload() -> Result<Scenario> {
        let tool = gripper();
        let mut s = probe_scenario(
            "moving-payload",
            "A 0.8 kg box gripper on a slowly moving wrist (ATI Mini45, 500 Hz, no drift): tool gravity and a small inertial wrench change, orientation columns; payload.json is the payload.",
            "mini45",
        );
        s.sensor.rate_hz = 500.0;
        s.payload = MassProperties::new(0.8, Vector3::new(0.004, -0.003, 0.065));
        s.motion = Motion::Waypoints {
            poses_wxyz: pose_set(&[(0.0, 0.0), (40.0, 30.0), (55.0, 150.0), (35.0, 260.0), (60.0, 330.0)]),
            hold_secs: 0.4,
            move_secs: 3.0,
            move_translation_m: Vector3::new(0.02, 0.01, -0.01),
        };
        // No drift: the bias in truth.json's payload holds for the whole log.
        s.sensor.drift_force_n_per_s = 0.0;
        s.sensor.drift_torque_nm_per_s = 0.0;
        s.gap_secs = 0.9;
        s.tail_secs = 1.0;
        s.events = vec![
            EventSpec::single(
                ForceProfile::press(10.0),
                contact(&tool, face(0, true, 0.2, 0.3), "face +x"),
            ),
            EventSpec::single(
                ForceProfile::press(12.0),
                contact(&tool, face(2, true, -0.4, 0.5), "face +z"),
            ),
            EventSpec::single(
                ForceProfile::press(8.0),
                contact(&tool, face(1, false, 0.6, -0.2), "face -y"),
            ),
        ];
        s.tool = tool;
        s.output.orientation_columns = true;
        Ok(s)
    }

    pub(super) fn second_contact() -> Result<Scenario> {
        let tool = gripper();
        let mut s = probe_scenario(
            "second-contact",
            "A box gripper (ATI Gamma): one single contact, then two events with a second simultaneous contact.",
            "gamma",
        );
        s.payload = MassProperties::new(0.5, Vector3::new(0.0, 0.0, 0.07));
        let edge = Site::Edge {
            axis: 2,
            first_positive: false,
            second_positive: true,
            along: 0.3,
        };
        s.events = vec![
            EventSpec::single(
                ForceProfile::press(10.0),
                contact(&tool, face(0, true, 0.2, 0.3), "face +x"),
            ),
            EventSpec {
                profile: ForceProfile::press(14.0),
                contacts: vec![
                    contact(&tool, face(0, true, -0.3, 0.1), "face +x").with_share(0.6),
                    contact(&tool, edge, "edge -x+y").with_share(0.4).with_wander_hz(0.9),
                ],
                gap_after_secs: None,
            },
            EventSpec {
                profile: ForceProfile::press(12.0),
                contacts: vec![
                    contact(&tool, face(2, true, 0.5, 0.5), "face +z").with_share(0.5),
                    contact(&tool, face(1, false, -0.5, -0.6), "face -y")
                        .with_share(0.5)
                        .with_wander_hz(2.1),
                ],
                gap_after_secs: None,
            },
        ];
        s.tool = tool;
        Ok(s)
    }

    pub(super) fn static_poses() -> Result<Scenario> {
        let mut s = probe_scenario(
            "static-poses",
            "Twelve static poses of a 0.8 kg gripper, no contact (ATI Mini45, 250 Hz, bias but no drift or cross-talk): the input of `ftloc calibrate`; payload.json is the answer.",
            "mini45",
        );
        s.tool = gripper();
        s.sensor.rate_hz = 250.0;
        // A calibration target: bias yes (it is what is calibrated), but no
        // drift or cross-talk, so the truth's payload is exactly what a
        // perfect identification finds.
        s.sensor.drift_force_n_per_s = 0.0;
        s.sensor.drift_torque_nm_per_s = 0.0;
        s.sensor.cross_talk = 0.0;
        s.payload = MassProperties::new(0.8, Vector3::new(0.004, -0.003, 0.065));
        let poses = pose_set(&[
            (0.0, 0.0),
            (45.0, 0.0),
            (45.0, 90.0),
            (45.0, 180.0),
            (45.0, 270.0),
            (90.0, 45.0),
            (90.0, 135.0),
            (90.0, 225.0),
            (90.0, 315.0),
            (135.0, 0.0),
            (135.0, 120.0),
            (170.0, 240.0),
        ]);
        let (hold, mv) = (1.0, 0.8);
        s.duration_secs = Some(poses.len() as f64 * (hold + mv) - mv);
        s.motion = Motion::Waypoints {
            poses_wxyz: poses,
            hold_secs: hold,
            move_secs: mv,
            move_translation_m: Vector3::zeros(),
        };
        s.output.orientation_columns = true;
        Ok(s)
    }

    pub(super) fn nmm() -> Result<Scenario> {
        let mut s = probe_scenario(
            "nmm",
            "Two presses on a 50 mm probe (ATI Nano17, 1 kHz) with the torque columns written in N*mm.",
            "nano17",
        );
        s.tool = Tool::Probe {
            length_m: 0.05,
            tip_radius_m: 0.0015,
            shaft_radius_m: 0.002,
        };
        s.payload = MassProperties::new(0.015, Vector3::new(0.0, 0.0, 0.02));
        let tool = s.tool.clone();
        s.events = vec![
            EventSpec::single(ForceProfile::press(3.0), contact(&tool, tip(0.0, 0.0), "tip end")),
            EventSpec::single(ForceProfile::press(2.5), contact(&tool, tip(40.0, 300.0), "tip side")),
        ];
        s.output.torque_unit = OutputTorqueUnit::Nmm;
        Ok(s)
    }
}
