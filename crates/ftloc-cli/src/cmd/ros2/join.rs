//! The motion streams of `ftloc ros2` joined to the wrench stream: each
//! wrench sample gets the IMU reading and the sensor pose at its own
//! stamp, interpolated between the messages around it, as the bag reader
//! does ([`ftloc_io::bag::track`]), but pushed message by message.
//!
//! # Waiting, not guessing
//! The topics arrive independently, so a wrench may come before the IMU
//! message that follows it in stamp time. A wrench sample waits in a queue
//! until every motion stream has a message stamped at or after it (then it
//! is interpolated: linearly for vectors, by slerp for rotations), or until
//! wrenches stamped [`LOOKAHEAD_NS`] later have arrived without one (a
//! stream that stopped or lags): then it goes on without that motion and
//! the payload compensation skips it (counted). A stamp before a stream's
//! first message, or inside a gap of more than
//! [`ftloc_io::bag::track::MAX_GAP_NS`], gets no value, never an
//! extrapolated one. The latency this adds is the motion stream's period
//! (plus its transport delay relative to the wrench).

use std::collections::VecDeque;

use ftloc_core::Sample;
use ftloc_core::sample::ImuReading;
use ftloc_io::bag::track::{At, Interpolate, bracket};
use nalgebra::Isometry3;

use super::tf_live::TfBuffer;

/// How far (ns of stamp time) the wrench stream may run ahead of a motion
/// stream before a sample goes on without that motion.
pub const LOOKAHEAD_NS: i64 = 100_000_000;

/// Messages a [`LiveTrack`] keeps at most (a stream whose wrench side
/// stopped does not grow memory): 65 s at 1 kHz.
const TRACK_CAPACITY: usize = 1 << 16;

/// A motion stream's value at one stamp, as far as the messages so far tell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lookup<V> {
    /// Interpolated between the messages around the stamp (or a message's own).
    Value(V),
    /// None will come: the stamp is before the stream's first message or in a gap.
    Missing,
    /// No message at or after the stamp yet.
    Wait,
}

/// One motion stream's recent messages, in stamp order.
#[derive(Debug, Clone)]
pub struct LiveTrack<V> {
    messages: VecDeque<(i64, V)>,
    /// Messages received.
    pub received: u64,
    /// Messages dropped because their stamp did not increase.
    pub out_of_order: u64,
}

impl<V> Default for LiveTrack<V> {
    fn default() -> Self {
        Self {
            messages: VecDeque::new(),
            received: 0,
            out_of_order: 0,
        }
    }
}

impl<V: Interpolate> LiveTrack<V> {
    /// Adds a message stamped `t_ns` (dropped and counted when not later
    /// than the last one).
    pub fn push(&mut self, t_ns: i64, value: V) {
        self.received += 1;
        if self.messages.back().is_some_and(|&(last, _)| t_ns <= last) {
            self.out_of_order += 1;
            return;
        }
        if self.messages.len() == TRACK_CAPACITY {
            self.messages.pop_front();
        }
        self.messages.push_back((t_ns, value));
    }

    /// The value at `t_ns`. Queries come in non-decreasing stamps: the
    /// messages before the last one at or before `t_ns` are dropped.
    pub fn at(&mut self, t_ns: i64) -> Lookup<V> {
        while self.messages.len() >= 2 && self.messages[1].0 <= t_ns {
            self.messages.pop_front();
        }
        match (self.messages.front().copied(), self.messages.get(1).copied()) {
            (None, _) => Lookup::Wait,
            (Some((t0, _)), _) if t0 > t_ns => Lookup::Missing,
            (Some((t0, v0)), _) if t0 == t_ns => Lookup::Value(v0),
            (Some(_), None) => Lookup::Wait,
            (prev @ Some(_), next @ Some(_)) => match bracket(prev, next, t_ns, 0) {
                At::Value(v) => Lookup::Value(v),
                _ => Lookup::Missing,
            },
        }
    }
}

/// Where the sensor's pose comes from.
pub enum PoseSource {
    /// A `geometry_msgs/msg/PoseStamped` topic: `world_from_sensor`.
    Topic(LiveTrack<Isometry3<f64>>),
    /// `/tf` and `/tf_static`: the chain from the world frame to the sensor frame.
    Tf(Box<TfBuffer>),
}

impl PoseSource {
    fn at(&mut self, t_ns: i64) -> Lookup<Isometry3<f64>> {
        match self {
            PoseSource::Topic(track) => track.at(t_ns),
            PoseSource::Tf(tf) => tf.at(t_ns),
        }
    }
}

/// The wrench samples waiting for their motion, and the motion streams.
pub struct MotionJoin {
    pending: VecDeque<(i64, Sample)>,
    newest_ns: i64,
    /// The IMU stream, when one is joined.
    pub imu: Option<LiveTrack<ImuReading>>,
    /// The pose stream, when one is joined.
    pub pose: Option<PoseSource>,
    /// Samples that went on without the IMU reading they needed.
    pub without_imu: u64,
    /// Samples that went on without the pose they needed.
    pub without_pose: u64,
}

impl MotionJoin {
    /// A join of the given streams (with none, samples pass straight through).
    pub fn new(imu: Option<LiveTrack<ImuReading>>, pose: Option<PoseSource>) -> Self {
        Self {
            pending: VecDeque::new(),
            newest_ns: i64::MIN,
            imu,
            pose,
            without_imu: 0,
            without_pose: 0,
        }
    }

    /// Queues a wrench sample stamped `t_ns` (stamps increase).
    pub fn push(&mut self, t_ns: i64, sample: Sample) {
        self.newest_ns = self.newest_ns.max(t_ns);
        self.pending.push_back((t_ns, sample));
    }

    /// Samples waiting.
    pub fn waiting(&self) -> usize {
        self.pending.len()
    }

    /// The oldest sample whose motion is settled, with its stamp; `flush`
    /// settles every sample (at the end of the stream).
    pub fn pop(&mut self, flush: bool) -> Option<(i64, Sample)> {
        let &(t_ns, _) = self.pending.front()?;
        let imu = self.imu.as_mut().map(|track| track.at(t_ns));
        let pose = self.pose.as_mut().map(|source| source.at(t_ns));
        let waiting = matches!(imu, Some(Lookup::Wait)) || matches!(pose, Some(Lookup::Wait));
        let overdue = self.newest_ns.saturating_sub(t_ns) >= LOOKAHEAD_NS;
        if waiting && !overdue && !flush {
            return None;
        }
        let (t_ns, mut sample) = self.pending.pop_front()?;
        match imu {
            Some(Lookup::Value(reading)) => sample.imu = Some(reading),
            Some(_) => self.without_imu += 1,
            None => {}
        }
        match pose {
            Some(Lookup::Value(pose)) => {
                sample.world_from_sensor = Some(pose.rotation);
                sample.sensor_position_in_world = Some(pose.translation.vector.into());
            }
            Some(_) => self.without_pose += 1,
            None => {}
        }
        Some((t_ns, sample))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftloc_core::Wrench;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};

    fn imu(x: f64) -> ImuReading {
        ImuReading {
            specific_force_in_sensor: Vector3::new(x, 0.0, 9.81),
            angular_velocity_in_sensor: Vector3::new(0.0, x, 0.0),
        }
    }

    fn sample(t: f64) -> Sample {
        Sample::new(t, Wrench::new(Vector3::new(t, 0.0, 0.0), Vector3::zeros()))
    }

    const MS: i64 = 1_000_000;

    #[test]
    fn a_track_interpolates_waits_and_refuses_to_extrapolate() {
        let mut track = LiveTrack::default();
        assert_eq!(track.at(0), Lookup::Wait, "nothing yet");
        track.push(10 * MS, imu(1.0));
        assert_eq!(track.at(5 * MS), Lookup::Missing, "before the first message");
        assert_eq!(track.at(10 * MS), Lookup::Value(imu(1.0)));
        assert_eq!(track.at(12 * MS), Lookup::Wait, "after the last message");
        track.push(14 * MS, imu(3.0));
        match track.at(12 * MS) {
            Lookup::Value(v) => assert!((v.specific_force_in_sensor.x - 2.0).abs() < 1e-12, "{v:?}"),
            other => panic!("{other:?}"),
        }
        track.push(14 * MS, imu(9.0)); // not later: dropped
        track.push(13 * MS, imu(9.0));
        assert_eq!((track.received, track.out_of_order), (4, 2));
        // A gap longer than MAX_GAP_NS has no value inside it.
        track.push(14 * MS + 600 * MS, imu(5.0));
        assert_eq!(track.at(300 * MS), Lookup::Missing);
        assert_eq!(track.at(614 * MS), Lookup::Value(imu(5.0)));
    }

    #[test]
    fn samples_wait_for_the_motion_after_them_then_get_it_interpolated() {
        let mut join = MotionJoin::new(Some(LiveTrack::default()), None);
        join.push(MS, sample(0.001));
        assert!(join.pop(false).is_none(), "no IMU yet: wait");
        join.imu.as_mut().unwrap().push(0, imu(0.0));
        assert!(
            join.pop(false).is_none(),
            "the IMU is before the sample: wait for one after"
        );
        join.imu.as_mut().unwrap().push(2 * MS, imu(2.0));
        let (t, s) = join.pop(false).expect("bracketed");
        assert_eq!(t, MS);
        let reading = s.imu.expect("an IMU reading");
        assert!((reading.angular_velocity_in_sensor.y - 1.0).abs() < 1e-12);
        assert_eq!(join.without_imu, 0);
        assert_eq!(join.waiting(), 0);
    }

    #[test]
    fn a_stalled_stream_lets_samples_go_on_without_it_after_the_lookahead() {
        let mut join = MotionJoin::new(Some(LiveTrack::default()), None);
        join.push(0, sample(0.0));
        join.push(LOOKAHEAD_NS - 1, sample(0.0999));
        assert!(join.pop(false).is_none(), "within the lookahead: wait");
        join.push(LOOKAHEAD_NS, sample(0.1));
        let (t, s) = join.pop(false).expect("overdue");
        assert_eq!((t, s.imu), (0, None));
        assert_eq!(join.without_imu, 1);
        assert!(join.pop(false).is_none());
        // At the end every sample goes.
        assert!(join.pop(true).is_some() && join.pop(true).is_some() && join.pop(true).is_none());
        assert_eq!(join.without_imu, 3);
    }

    #[test]
    fn a_sample_before_the_first_motion_message_is_not_given_one() {
        let mut join = MotionJoin::new(Some(LiveTrack::default()), None);
        join.imu.as_mut().unwrap().push(5 * MS, imu(1.0));
        join.push(4 * MS, sample(0.004));
        let (_, s) = join.pop(false).expect("settled: missing");
        assert_eq!(s.imu, None);
        assert_eq!(join.without_imu, 1);
    }

    #[test]
    fn poses_set_orientation_and_position() {
        let mut track = LiveTrack::default();
        let q0 = UnitQuaternion::identity();
        let q1 = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.2);
        track.push(0, Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.0), q0));
        track.push(2 * MS, Isometry3::from_parts(Translation3::new(0.2, 0.0, 0.0), q1));
        let mut join = MotionJoin::new(None, Some(PoseSource::Topic(track)));
        join.push(MS, sample(0.001));
        let (_, s) = join.pop(false).expect("bracketed");
        let q = s.world_from_sensor.expect("orientation");
        assert!((q.angle() - 0.1).abs() < 1e-12, "slerp halfway: {}", q.angle());
        assert!((s.sensor_position_in_world.expect("position").x - 0.1).abs() < 1e-12);
        assert_eq!(join.without_pose, 0);
    }

    #[test]
    fn without_streams_samples_pass_at_once() {
        let mut join = MotionJoin::new(None, None);
        join.push(0, sample(0.0));
        assert!(join.pop(false).is_some());
        assert_eq!((join.without_imu, join.without_pose), (0, 0));
    }
}
