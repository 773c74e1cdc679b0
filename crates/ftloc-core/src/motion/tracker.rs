//! [`KinematicsTracker`]: samples in, `(sample, kinematics)` out, from an
//! IMU, a pose or an orientation (module docs of [`crate::motion`]).

use nalgebra::{Quaternion, SVector, Vector3, Vector4};

use super::Kinematics;
use super::differentiator::Differentiator;
use crate::error::{CoreError, Result};
use crate::payload::STANDARD_GRAVITY_WORLD;
use crate::sample::Sample;

/// Samples that measure the rate before the differentiator is sized.
const RATE_SAMPLES: usize = 9;
/// Capacity of the output queue.
const QUEUE: usize = 16;
/// Longest half window (samples): 0.5 s windows at 1 kHz, 73 ms at 7 kHz.
pub const MAX_HALF_WINDOW: usize = 256;

/// Settings of the [`KinematicsTracker`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionConfig {
    /// Length (s) of the window that differentiates the gyro (the angular
    /// acceleration). Default 0.05 s.
    pub window_secs: f64,
    /// Length (s) of the window that differentiates the pose twice (all of
    /// the kinematics). Default 0.03 s: a pose's second derivative errs
    /// where the acceleration bends (a minimum-jerk move's ends, where the
    /// jerk steps) by about the jerk times a third of the half window, and
    /// 30 ms halves the 50 ms window's false events on
    /// `scripts/indep_motion.py`'s 0.5-1.6 s moves (docs/pipeline.md) while
    /// 2 µm of position noise gives 0.01 m/s².
    pub pose_window_secs: f64,
    /// Evaluate at the newest sample (no delay; for control loops) instead
    /// of the window's centre (half a window late; for logs).
    pub causal: bool,
    /// Gravity in the world frame (m/s²), for pose and orientation inputs.
    pub gravity_world: Vector3<f64>,
}

impl Default for MotionConfig {
    fn default() -> Self {
        Self {
            window_secs: 0.05,
            pose_window_secs: 0.03,
            causal: false,
            gravity_world: STANDARD_GRAVITY_WORLD,
        }
    }
}

impl MotionConfig {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] for a bad window or gravity.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("window_secs", self.window_secs),
            ("pose_window_secs", self.pose_window_secs),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(CoreError::InvalidConfig {
                    name,
                    value: value.to_string(),
                    reason: "must be finite and > 0",
                });
            }
        }
        if !self.gravity_world.iter().all(|x| x.is_finite()) {
            return Err(CoreError::NonFinite { what: "gravity_world" });
        }
        Ok(())
    }
}

/// What a log's samples say about the motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionSource {
    /// An IMU reading on every sample.
    Imu,
    /// The sensor's pose (position and orientation) on every sample.
    Pose,
    /// The orientation only: the wrist is taken to be still.
    Orientation,
}

impl MotionSource {
    /// What a sample carries, preferring the IMU; `None` without any.
    pub fn of(sample: &Sample) -> Option<Self> {
        if sample.imu.is_some() {
            Some(Self::Imu)
        } else if sample.world_from_sensor.is_some() && sample.sensor_position_in_world.is_some() {
            Some(Self::Pose)
        } else if sample.world_from_sensor.is_some() {
            Some(Self::Orientation)
        } else {
            None
        }
    }

    /// The name used in messages and the JSON.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Imu => "imu",
            Self::Pose => "pose",
            Self::Orientation => "orientation",
        }
    }
}

/// Turns samples into `(sample, kinematics)` pairs (module docs of
/// [`crate::motion`]), half a window late unless causal. Fixed memory after
/// the first samples; never allocates afterwards.
#[derive(Debug, Clone)]
pub struct KinematicsTracker {
    config: MotionConfig,
    source: Option<MotionSource>,
    warmup: [Option<Sample>; RATE_SAMPLES],
    warmup_len: usize,
    imu: Differentiator<3, Sample>,
    pose: Differentiator<7, Sample>,
    last_quaternion: Option<Vector4<f64>>,
    queue: [Option<(Sample, Kinematics)>; QUEUE],
    queue_head: usize,
    queue_len: usize,
    rate_hz: Option<f64>,
}

impl KinematicsTracker {
    /// A tracker with these settings.
    ///
    /// # Errors
    /// Invalid settings.
    pub fn new(config: MotionConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            source: None,
            warmup: [None; RATE_SAMPLES],
            warmup_len: 0,
            imu: Differentiator::with_capacity(MAX_HALF_WINDOW),
            pose: Differentiator::with_capacity(MAX_HALF_WINDOW),
            last_quaternion: None,
            queue: [None; QUEUE],
            queue_head: 0,
            queue_len: 0,
            rate_hz: None,
        })
    }

    /// The motion input, once the first sample was seen.
    pub fn source(&self) -> Option<MotionSource> {
        self.source
    }

    /// The output's delay in samples (0 before the rate is known, and for an
    /// orientation-only or causal input).
    pub fn lag(&self) -> usize {
        match (self.source, self.rate_hz) {
            (Some(MotionSource::Imu), Some(_)) => self.imu.lag(),
            (Some(MotionSource::Pose), Some(_)) => self.pose.lag(),
            _ => 0,
        }
    }

    /// Feeds one sample (finite, in time order).
    ///
    /// # Errors
    /// [`CoreError::MissingOrientation`] when the first sample carries no
    /// motion at all; [`CoreError::MissingMotion`] when a later sample lacks
    /// what the first had; a non-finite motion value.
    pub fn push(&mut self, sample: &Sample) -> Result<()> {
        let source = match self.source {
            Some(s) => s,
            None => {
                let s = MotionSource::of(sample).ok_or(CoreError::MissingOrientation {
                    time_secs: sample.time_secs,
                })?;
                self.source = Some(s);
                s
            }
        };
        check(sample, source)?;
        if source == MotionSource::Orientation {
            let q = sample.world_from_sensor.expect("checked");
            let k = Kinematics::at_rest(q.inverse_transform_vector(&self.config.gravity_world));
            self.enqueue(*sample, k);
            return Ok(());
        }
        if self.rate_hz.is_none() {
            self.warmup[self.warmup_len] = Some(*sample);
            self.warmup_len += 1;
            if self.warmup_len == RATE_SAMPLES {
                self.start();
            }
            return Ok(());
        }
        self.differentiate(sample);
        Ok(())
    }

    /// The next `(sample, kinematics)` ready, oldest first.
    pub fn pop(&mut self) -> Option<(Sample, Kinematics)> {
        if self.queue_len == 0 {
            return None;
        }
        let out = self.queue[self.queue_head].take();
        self.queue_head = (self.queue_head + 1) % QUEUE;
        self.queue_len -= 1;
        out
    }

    /// At the end of the stream: the next pair still held (the queue, then
    /// the differentiator's last half window); `None` when all are out.
    pub fn flush_next(&mut self) -> Option<(Sample, Kinematics)> {
        if self.rate_hz.is_none() && self.warmup_len > 0 {
            self.start();
        }
        if let Some(x) = self.pop() {
            return Some(x);
        }
        let g = self.config.gravity_world;
        match self.source {
            Some(MotionSource::Imu) => self.imu.flush().map(|(dv, s)| (s, imu_kinematics(&s, &dv.first))),
            Some(MotionSource::Pose) => self.pose.flush().map(|(dv, s)| (s, pose_kinematics(&s, &dv, &g))),
            _ => None,
        }
    }

    fn enqueue(&mut self, sample: Sample, k: Kinematics) {
        if self.queue_len < QUEUE {
            self.queue[(self.queue_head + self.queue_len) % QUEUE] = Some((sample, k));
            self.queue_len += 1;
        }
    }

    /// Sizes the differentiator from the first samples' rate and replays
    /// them.
    fn start(&mut self) {
        let n = self.warmup_len;
        let mut dts = [0.0; RATE_SAMPLES];
        for i in 1..n {
            let (a, b) = (self.warmup[i - 1].expect("held"), self.warmup[i].expect("held"));
            dts[i - 1] = b.time_secs - a.time_secs;
        }
        let dts = &mut dts[..n.saturating_sub(1)];
        dts.sort_by(f64::total_cmp);
        let dt = dts.get(dts.len() / 2).copied().filter(|d| *d > 0.0).unwrap_or(1e-3);
        let rate = 1.0 / dt;
        self.rate_hz = Some(rate);
        let half_of = |secs: f64| ((secs * rate / 2.0).round() as usize).clamp(1, MAX_HALF_WINDOW);
        let lag_of = |half: usize| if self.config.causal { 0 } else { half };
        match self.source {
            Some(MotionSource::Imu) => {
                let half = half_of(self.config.window_secs);
                self.imu.set_window(half, lag_of(half));
            }
            Some(MotionSource::Pose) => {
                let half = half_of(self.config.pose_window_secs);
                self.pose.set_window(half, lag_of(half));
            }
            _ => {}
        }
        for i in 0..n {
            let s = self.warmup[i].take().expect("held");
            self.differentiate(&s);
        }
        self.warmup_len = 0;
    }

    fn differentiate(&mut self, sample: &Sample) {
        if self.source == Some(MotionSource::Imu) {
            let w = sample.imu.expect("checked").angular_velocity_in_sensor;
            if let Some((dv, s)) = self.imu.push(sample.time_secs, w, *sample) {
                let k = imu_kinematics(&s, &dv.first);
                self.enqueue(s, k);
            }
        } else if self.source == Some(MotionSource::Pose) {
            let p = sample.sensor_position_in_world.expect("checked");
            let q = sample.world_from_sensor.expect("checked");
            let x = super::pose_vector(&mut self.last_quaternion, &p, &q);
            let g = self.config.gravity_world;
            if let Some((dv, s)) = self.pose.push(sample.time_secs, x, *sample) {
                let k = pose_kinematics(&s, &dv, &g);
                self.enqueue(s, k);
            }
        }
    }
}

/// Whether `sample` carries what `source` needs, finite.
fn check(sample: &Sample, source: MotionSource) -> Result<()> {
    let missing = |what| CoreError::MissingMotion {
        time_secs: sample.time_secs,
        what,
    };
    match source {
        MotionSource::Imu => {
            let imu = sample.imu.ok_or(missing("IMU reading (ax, ay, az, wx, wy, wz)"))?;
            crate::error::ensure_finite(&imu.specific_force_in_sensor, "accelerometer")?;
            crate::error::ensure_finite(&imu.angular_velocity_in_sensor, "gyro")?;
        }
        MotionSource::Pose => {
            let p = sample
                .sensor_position_in_world
                .ok_or(missing("position (px, py, pz)"))?;
            let q = sample
                .world_from_sensor
                .ok_or(missing("orientation (qw, qx, qy, qz)"))?;
            crate::error::ensure_finite(&p.coords, "position")?;
            crate::error::ensure_finite(&q.coords, "orientation")?;
        }
        MotionSource::Orientation => {
            let q = sample.world_from_sensor.ok_or(CoreError::MissingOrientation {
                time_secs: sample.time_secs,
            })?;
            crate::error::ensure_finite(&q.coords, "orientation")?;
        }
    }
    Ok(())
}

/// Kinematics from an IMU sample and the derivative of its gyro.
fn imu_kinematics(sample: &Sample, angular_acceleration: &Vector3<f64>) -> Kinematics {
    let imu = sample.imu.expect("an IMU sample");
    Kinematics {
        gravito_inertial_in_sensor: -imu.specific_force_in_sensor,
        angular_velocity_in_sensor: imu.angular_velocity_in_sensor,
        angular_acceleration_in_sensor: *angular_acceleration,
    }
}

/// Kinematics from the derivatives of the pose `[p; q]` (module docs of
/// [`crate::motion`]).
fn pose_kinematics(sample: &Sample, d: &super::Derivatives<7>, gravity_world: &Vector3<f64>) -> Kinematics {
    // Components 3..7 are the quaternion's coordinates (i, j, k, w).
    let quat = |v: &SVector<f64, 7>| Quaternion::from(Vector4::new(v[3], v[4], v[5], v[6]));
    let q = quat(&d.value);
    let norm = q.norm();
    let (q, q_dot, q_ddot) = if norm > 0.0 {
        (q / norm, quat(&d.first) / norm, quat(&d.second) / norm)
    } else {
        (q, quat(&d.first), quat(&d.second))
    };
    let omega = (q.conjugate() * q_dot).imag() * 2.0;
    let alpha = (q.conjugate() * q_ddot).imag() * 2.0;
    let accel_world = Vector3::new(d.second[0], d.second[1], d.second[2]);
    let r = sample.world_from_sensor.expect("a pose sample");
    Kinematics {
        gravito_inertial_in_sensor: r.inverse_transform_vector(&(gravity_world - accel_world)),
        angular_velocity_in_sensor: omega,
        angular_acceleration_in_sensor: alpha,
    }
}
