//! A stream of a bag interpolated to the wrench stamps: the orientation
//! ([`super::orientation`]), the IMU, the sensor pose.
//!
//! # Interpolation
//! At a wrench stamp `t` between two messages `t₀ ≤ t < t₁` at most
//! [`MAX_GAP_NS`] apart, vectors are interpolated linearly and rotations by
//! slerp ([`super::orientation::slerp`]), with `s = (t - t₀) / (t₁ - t₀)`.
//! Linear interpolation of a quantity with second derivative bounded by
//! `M` errs by at most `M h² / 8` for messages `h` apart (the remainder of
//! linear interpolation); slerp is exact for a rotation about a fixed axis
//! at a constant rate.
//!
//! # Outside the span
//! A stamp before the stream's first message, after its last, or inside a
//! gap longer than [`MAX_GAP_NS`] gets no value, never an extrapolated
//! one; the counts go into a warning ([`Coverage`]). Only the orientation stream keeps its older rule of
//! holding a message's value within [`HOLD_NS`] of it.

use ftloc_core::sample::ImuReading;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::decoded::{Decoded, TimedStream};
use super::error::BagError;
use super::orientation::slerp;
pub use super::orientation::{HOLD_NS, MAX_GAP_NS};

/// A value that can be interpolated between two messages.
pub trait Interpolate: Copy {
    /// The value a fraction `s` (0 to 1) of the way from `self` to `later`.
    fn interpolate(&self, later: &Self, s: f64) -> Self;
}

impl Interpolate for UnitQuaternion<f64> {
    fn interpolate(&self, later: &Self, s: f64) -> Self {
        slerp(self, later, s)
    }
}

impl Interpolate for ImuReading {
    fn interpolate(&self, later: &Self, s: f64) -> Self {
        ImuReading {
            specific_force_in_sensor: self.specific_force_in_sensor.lerp(&later.specific_force_in_sensor, s),
            angular_velocity_in_sensor: self
                .angular_velocity_in_sensor
                .lerp(&later.angular_velocity_in_sensor, s),
        }
    }
}

impl Interpolate for Isometry3<f64> {
    fn interpolate(&self, later: &Self, s: f64) -> Self {
        let translation = self.translation.vector.lerp(&later.translation.vector, s);
        Isometry3::from_parts(
            Translation3::from(translation),
            slerp(&self.rotation, &later.rotation, s),
        )
    }
}

/// A stream's value at one stamp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum At<V> {
    /// Interpolated (or a message's own value).
    Value(V),
    /// Before the stream's first message.
    Before,
    /// After its last message.
    After,
    /// Between two messages more than [`MAX_GAP_NS`] apart.
    Gap,
}

impl<V> At<V> {
    /// The value, if there is one.
    pub fn value(self) -> Option<V> {
        match self {
            At::Value(v) => Some(v),
            _ => None,
        }
    }
}

/// The value at `t_ns` from the messages `prev` (the last at or before it)
/// and `next` (the first after it): interpolated across gaps up to
/// `MAX_GAP_NS`, held within `hold_ns` of a message.
pub fn bracket<V: Interpolate>(prev: Option<(i64, V)>, next: Option<(i64, V)>, t_ns: i64, hold_ns: i64) -> At<V> {
    match (prev, next) {
        (Some((t0, v0)), Some((t1, v1))) => {
            // t0 <= t_ns < t1
            if t1 - t0 <= MAX_GAP_NS {
                At::Value(v0.interpolate(&v1, (t_ns - t0) as f64 / (t1 - t0) as f64))
            } else if t_ns - t0 <= hold_ns {
                At::Value(v0)
            } else if t1 - t_ns <= hold_ns {
                At::Value(v1)
            } else {
                At::Gap
            }
        }
        (Some((t0, v0)), None) if t_ns - t0 <= hold_ns => At::Value(v0),
        (Some(_), None) => At::After,
        (None, Some((t1, v1))) if t1 - t_ns <= hold_ns => At::Value(v1),
        (None, _) => At::Before,
    }
}

/// How the samples fared against one stream.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Coverage {
    /// Samples that got a value.
    pub covered: u64,
    /// Samples before the stream's first message.
    pub before: u64,
    /// Samples after its last message.
    pub after: u64,
    /// Samples in a gap longer than [`MAX_GAP_NS`].
    pub gap: u64,
    /// The stream's first message time (ns), when it had one.
    pub first_ns: Option<i64>,
    /// The last message time (ns) read so far (the stream's last once it
    /// has ended).
    pub last_ns: Option<i64>,
}

impl Coverage {
    /// Counts one sample's lookup.
    pub(crate) fn count<V>(&mut self, at: &At<V>) {
        match at {
            At::Value(_) => self.covered += 1,
            At::Before => self.before += 1,
            At::After => self.after += 1,
            At::Gap => self.gap += 1,
        }
    }

    /// Samples without a value.
    pub fn uncovered(&self) -> u64 {
        self.before + self.after + self.gap
    }

    /// A warning when some samples got no value from the stream `what`
    /// (`the IMU topic /imu`) whose value is `quantity` (`IMU reading`).
    pub fn warning(&self, bag: &str, what: &str, quantity: &str) -> Option<super::BagWarning> {
        let missing = self.uncovered();
        if missing == 0 {
            return None;
        }
        let total = missing + self.covered;
        let secs = |ns: Option<i64>| ns.map_or("?".to_owned(), |ns| super::msgs::nanos_to_secs(ns).to_string());
        let mut parts = Vec::new();
        if self.before > 0 {
            parts.push(format!(
                "{} before its first message (t = {} s)",
                self.before,
                secs(self.first_ns)
            ));
        }
        if self.after > 0 {
            parts.push(format!("{} after its last (t = {} s)", self.after, secs(self.last_ns)));
        }
        if self.gap > 0 {
            parts.push(format!(
                "{} in gaps longer than {} s between its messages",
                self.gap,
                MAX_GAP_NS as f64 / 1e9
            ));
        }
        Some(super::BagWarning::OutsideSpan {
            bag: bag.to_owned(),
            stream: what.to_owned(),
            quantity: quantity.to_owned(),
            missing,
            total,
            details: parts.join(", "),
        })
    }
}

/// One stream of a bag queried at non-decreasing times.
pub(crate) struct Track<V> {
    stream: TimedStream,
    extract: fn(Decoded) -> Option<V>,
    hold_ns: i64,
    prev: Option<(i64, V)>,
    next: Option<(i64, V)>,
    started: bool,
    /// How the samples fared.
    pub(crate) coverage: Coverage,
}

impl<V: Interpolate> Track<V> {
    /// The values that `extract` takes from `stream`'s messages, held within
    /// `hold_ns` of a message (0: never).
    pub(crate) fn new(stream: TimedStream, extract: fn(Decoded) -> Option<V>, hold_ns: i64) -> Self {
        Self {
            stream,
            extract,
            hold_ns,
            prev: None,
            next: None,
            started: false,
            coverage: Coverage::default(),
        }
    }

    fn pull(&mut self) -> Result<Option<(i64, V)>, BagError> {
        loop {
            match self.stream.next() {
                None => return Ok(None),
                Some(Err(e)) => return Err(e),
                Some(Ok(timed)) => {
                    if let Some(v) = (self.extract)(timed.payload) {
                        self.coverage.first_ns.get_or_insert(timed.time_ns);
                        self.coverage.last_ns = Some(timed.time_ns);
                        return Ok(Some((timed.time_ns, v)));
                    }
                }
            }
        }
    }

    /// The value at `t_ns`; calls must come with non-decreasing times.
    /// Counted in [`Self::coverage`].
    pub(crate) fn at(&mut self, t_ns: i64) -> Result<At<V>, BagError> {
        if !self.started {
            self.started = true;
            self.next = self.pull()?;
        }
        while let Some((t_next, _)) = self.next {
            if t_next > t_ns {
                break;
            }
            self.prev = self.next;
            self.next = self.pull()?;
        }
        let at = bracket(self.prev, self.next, t_ns, self.hold_ns);
        self.coverage.count(&at);
        Ok(at)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn v(x: f64) -> ImuReading {
        ImuReading {
            specific_force_in_sensor: Vector3::new(x, 2.0 * x, 9.8),
            angular_velocity_in_sensor: Vector3::new(-x, 0.0, 1.0),
        }
    }

    #[test]
    fn no_value_outside_the_span_or_in_long_gaps() {
        let ms = 1_000_000;
        let (a, b) = ((100 * ms, v(1.0)), (110 * ms, v(2.0)));
        assert_eq!(bracket(None, Some(a), 99 * ms, 0), At::Before);
        assert_eq!(bracket(Some(b), None, 111 * ms, 0), At::After);
        assert_eq!(bracket(Some(b), None, 110 * ms, 0), At::Value(v(2.0)));
        let At::Value(mid) = bracket(Some(a), Some(b), 104 * ms, 0) else {
            panic!("between two messages")
        };
        assert!((mid.specific_force_in_sensor - v(1.4).specific_force_in_sensor).norm() < 1e-12);
        assert!((mid.angular_velocity_in_sensor - v(1.4).angular_velocity_in_sensor).norm() < 1e-12);
        let far = (100 * ms + MAX_GAP_NS + 1, v(3.0));
        assert_eq!(bracket(Some(a), Some(far), 101 * ms, 0), At::Gap);
        assert_eq!(bracket(Some(a), Some(far), 100 * ms, 0), At::Value(v(1.0)));
        // the orientation's hold
        assert_eq!(bracket(None, Some(a), 50 * ms, HOLD_NS), At::Value(v(1.0)));
        assert_eq!(bracket(Some(a), Some(far), 150 * ms, HOLD_NS), At::Value(v(1.0)));
    }

    #[test]
    fn poses_interpolate_position_linearly_and_rotation_by_slerp() {
        let axis = Vector3::z_axis();
        let p0 = Isometry3::from_parts(
            Translation3::new(0.0, 1.0, 2.0),
            UnitQuaternion::from_axis_angle(&axis, 0.2),
        );
        let p1 = Isometry3::from_parts(
            Translation3::new(1.0, 1.0, 0.0),
            UnitQuaternion::from_axis_angle(&axis, 0.6),
        );
        let p = p0.interpolate(&p1, 0.25);
        assert!((p.translation.vector - Vector3::new(0.25, 1.0, 1.5)).norm() < 1e-15);
        assert!(p.rotation.angle_to(&UnitQuaternion::from_axis_angle(&axis, 0.3)) < 1e-12);
    }

    #[test]
    fn coverage_warning_names_the_counts() {
        let mut c = Coverage {
            first_ns: Some(1_000_000_000),
            last_ns: Some(2_000_000_000),
            ..Coverage::default()
        };
        assert_eq!(c.warning("b", "the IMU topic /imu", "IMU reading"), None);
        c.count(&At::<ImuReading>::Before);
        c.count(&At::<ImuReading>::After);
        c.count(&At::<ImuReading>::After);
        c.count(&At::Value(v(0.0)));
        let w = c.warning("b", "the IMU topic /imu", "IMU reading").unwrap().to_string();
        assert!(
            w.starts_with("b: 3 of 4 samples are outside the IMU topic /imu's time span"),
            "{w}"
        );
        assert!(w.contains("1 before its first message (t = 1 s)"), "{w}");
        assert!(w.contains("2 after its last (t = 2 s)"), "{w}");
    }
}
