//! One timestamped sample of a wrench stream, with the sensor's motion when
//! the log has it.

use nalgebra::{Point3, UnitQuaternion, Vector3};

use crate::wrench::Wrench;

/// What an inertial measurement unit at the sensor origin reads, in the
/// sensor frame (as `sensor_msgs/Imu` reports it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuReading {
    /// The accelerometer: specific force `a - g` (m/s²) of the sensor origin,
    /// sensor frame; reads +9.81 m/s² upward at rest.
    pub specific_force_in_sensor: Vector3<f64>,
    /// The gyro: angular velocity of the sensor frame (rad/s), sensor frame.
    pub angular_velocity_in_sensor: Vector3<f64>,
}

/// A wrench measured at one instant, with the sensor's orientation and
/// motion when the log has them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time in seconds, in the log's own time base.
    pub time_secs: f64,
    /// The measured wrench in the sensor frame (N, N·m about the sensor origin).
    pub wrench: Wrench,
    /// `world_from_sensor`: rotates sensor-frame vectors into the world frame,
    /// when known (needed to remove tool gravity without an IMU).
    pub world_from_sensor: Option<UnitQuaternion<f64>>,
    /// The sensor origin's position in the world (m), when known: with the
    /// orientation, the sensor's pose, from which its velocities and
    /// accelerations are derived.
    pub sensor_position_in_world: Option<Point3<f64>>,
    /// An IMU reading at the sensor origin, when the log has one.
    pub imu: Option<ImuReading>,
}

impl Sample {
    /// A sample without orientation or motion.
    pub const fn new(time_secs: f64, wrench: Wrench) -> Self {
        Self {
            time_secs,
            wrench,
            world_from_sensor: None,
            sensor_position_in_world: None,
            imu: None,
        }
    }

    /// This sample with an orientation (`world_from_sensor`).
    pub const fn with_orientation(mut self, world_from_sensor: UnitQuaternion<f64>) -> Self {
        self.world_from_sensor = Some(world_from_sensor);
        self
    }

    /// Whether the sample says how the sensor moves (an IMU, or a pose).
    pub fn has_motion(&self) -> bool {
        self.imu.is_some() || (self.sensor_position_in_world.is_some() && self.world_from_sensor.is_some())
    }
}

/// A sample's time and wrench: all the event layer keeps of it (a copy a
/// third the size of a [`Sample`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimedWrench {
    /// Time in seconds, in the log's own time base.
    pub time_secs: f64,
    /// The wrench (after any compensation and filtering).
    pub wrench: Wrench,
}

impl TimedWrench {
    /// A timed wrench.
    pub const fn new(time_secs: f64, wrench: Wrench) -> Self {
        Self { time_secs, wrench }
    }
}

impl From<&Sample> for TimedWrench {
    fn from(s: &Sample) -> Self {
        Self::new(s.time_secs, s.wrench)
    }
}

impl From<Sample> for TimedWrench {
    fn from(s: Sample) -> Self {
        Self::new(s.time_secs, s.wrench)
    }
}

/// Why [`SampleCheck::check`] refused a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// Its time or a wrench component is NaN or infinite.
    NonFinite,
    /// Its time is not later than the previous accepted sample's.
    NotLater,
}

/// The one sample check of every stream consumer
/// ([`crate::pipeline::ContactLocator`], [`crate::streaming::StreamingEstimator`]):
/// finite time and wrench, times strictly increasing. Counts what it refuses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleCheck {
    last_time_secs: f64,
    non_finite: u64,
    not_later: u64,
}

impl Default for SampleCheck {
    fn default() -> Self {
        Self::new()
    }
}

impl SampleCheck {
    /// A check that has seen nothing.
    pub const fn new() -> Self {
        Self {
            last_time_secs: f64::NEG_INFINITY,
            non_finite: 0,
            not_later: 0,
        }
    }

    /// Accepts the sample (and remembers its time) or says why not.
    pub fn check(&mut self, sample: &Sample) -> Result<(), Refusal> {
        let finite = sample.time_secs.is_finite() && sample.wrench.to_vector().iter().all(|x| x.is_finite());
        if !finite {
            self.non_finite += 1;
            return Err(Refusal::NonFinite);
        }
        if sample.time_secs <= self.last_time_secs {
            self.not_later += 1;
            return Err(Refusal::NotLater);
        }
        self.last_time_secs = sample.time_secs;
        Ok(())
    }

    /// The time (s) of the last accepted sample.
    pub fn last_time_secs(&self) -> f64 {
        self.last_time_secs
    }

    /// Samples refused as non-finite.
    pub fn non_finite(&self) -> u64 {
        self.non_finite
    }

    /// Samples refused as not later than their predecessor.
    pub fn not_later(&self) -> u64 {
        self.not_later
    }
}
