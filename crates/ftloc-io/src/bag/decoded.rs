//! Decoded, time-ordered messages of one topic ([`TimedStream`]): what a
//! message decodes to ([`Decoded`]), the checks of its numbers, the reorder
//! buffer. A leaf of `bag/`: the tracks, the `/tf` chain and
//! [`super::BagSamples`] build on it.
//!
//! # Time order
//! Messages come in storage order, which is recording order; their
//! `header.stamp` may run slightly out of that order (several publishers,
//! network jitter). Each topic's samples pass through a reorder buffer of
//! [`REORDER_WINDOW`] messages (a deque kept sorted by insertion, O(1) per
//! message for data in order): any disorder within that many messages is
//! sorted out, so memory stays bounded for a bag of any length. A message that is later than the window can mend is
//! an error ([`BagError::OutOfOrder`]), never a silent reordering; the
//! recording time (`use_record_time`) is in order by construction.

use std::cmp::Ordering;
use std::collections::VecDeque;
use std::path::PathBuf;

use ftloc_core::Wrench;
use ftloc_core::sample::ImuReading;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

use super::error::{BagError, MessageFault};
use super::message::RawMessage;
use super::metadata::FileCompression;
use super::msgs::{
    IMU, Imu, OrientationStamped, POSE_STAMPED, PoseStamped, WRENCH, WRENCH_STAMPED, WrenchStamped, decode_wrench,
    nanos_to_secs,
};
use super::storage::MessageStream;

/// Messages held to put header stamps in order.
pub const REORDER_WINDOW: usize = 8192;

/// Largest deviation of an orientation quaternion's norm from 1 that is
/// taken as rounding (and normalized away) rather than as a bad message.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-2;

/// What a message decodes to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Decoded {
    /// A wrench (sensor frame).
    Wrench(Wrench),
    /// `world_from_sensor`.
    Orientation(UnitQuaternion<f64>),
    /// An IMU reading (sensor frame).
    Imu(ImuReading),
    /// The sensor's pose in the world (`world_from_sensor`, m).
    Pose(Isometry3<f64>),
}

impl Decoded {
    /// The orientation of an orientation message.
    pub(crate) fn orientation(self) -> Option<UnitQuaternion<f64>> {
        match self {
            Decoded::Orientation(q) => Some(q),
            _ => None,
        }
    }

    /// The reading of an IMU message.
    pub(crate) fn imu(self) -> Option<ImuReading> {
        match self {
            Decoded::Imu(r) => Some(r),
            _ => None,
        }
    }

    /// The pose of a pose message.
    pub(crate) fn pose(self) -> Option<Isometry3<f64>> {
        match self {
            Decoded::Pose(p) => Some(p),
            _ => None,
        }
    }
}

/// How to decode a topic's messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Decoder {
    /// `geometry_msgs/msg/WrenchStamped`.
    Wrench,
    /// `geometry_msgs/msg/Wrench` (no header; timed by the recording time).
    UnstampedWrench,
    /// `geometry_msgs/msg/PoseStamped`.
    Pose,
    /// `sensor_msgs/msg/Imu`, for its orientation.
    Imu,
    /// `sensor_msgs/msg/Imu`, for its acceleration and angular velocity.
    ImuMotion,
    /// `geometry_msgs/msg/PoseStamped`, for position and orientation.
    PoseMotion,
}

impl Decoder {
    /// The decoder of a message type.
    pub(crate) fn for_type(type_name: &str) -> Option<Self> {
        use super::msgs::same_type;
        if same_type(type_name, WRENCH_STAMPED) {
            Some(Decoder::Wrench)
        } else if same_type(type_name, WRENCH) {
            Some(Decoder::UnstampedWrench)
        } else if same_type(type_name, POSE_STAMPED) {
            Some(Decoder::Pose)
        } else if same_type(type_name, IMU) {
            Some(Decoder::Imu)
        } else {
            None
        }
    }

    fn type_name(self) -> &'static str {
        match self {
            Decoder::Wrench => WRENCH_STAMPED,
            Decoder::UnstampedWrench => WRENCH,
            Decoder::Pose | Decoder::PoseMotion => POSE_STAMPED,
            Decoder::Imu | Decoder::ImuMotion => IMU,
        }
    }
}

/// A decoded message and its time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Timed {
    /// Header stamp or recording time (ns).
    pub time_ns: i64,
    /// Arrival order, to keep equal times stable.
    seq: u64,
    /// The value.
    pub payload: Decoded,
}

impl PartialEq for Timed {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Timed {}
impl PartialOrd for Timed {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Timed {
    fn cmp(&self, other: &Self) -> Ordering {
        (self.time_ns, self.seq).cmp(&(other.time_ns, other.seq))
    }
}

pub(crate) fn finite3(v: [f64; 3], names: [&'static str; 3]) -> Result<Vector3<f64>, MessageFault> {
    for (x, name) in v.iter().zip(names) {
        if !x.is_finite() {
            return Err(MessageFault::NonFinite(name));
        }
    }
    Ok(Vector3::from(v))
}

/// The unit quaternion of a ROS `[x, y, z, w]`, normalized when its norm is
/// within [`QUATERNION_NORM_TOLERANCE`] of 1.
///
/// # Errors
/// A non-finite value, or a norm further from 1.
pub fn unit_quaternion(xyzw: [f64; 4]) -> Result<UnitQuaternion<f64>, MessageFault> {
    let [x, y, z, w] = xyzw;
    let q = Quaternion::new(w, x, y, z);
    let norm = q.norm();
    if !norm.is_finite() {
        return Err(MessageFault::NonFinite("orientation"));
    }
    if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(MessageFault::NotUnitQuaternion(norm));
    }
    Ok(UnitQuaternion::new_normalize(q))
}

/// The `header.frame_id` of a topic's messages: the first one, and whether
/// any other differed.
#[derive(Debug, Clone, Default)]
pub(crate) struct FrameIds {
    first: Option<String>,
    mixed: bool,
}

impl FrameIds {
    fn observe(&mut self, frame_id: &str) {
        match &self.first {
            None => self.first = Some(frame_id.to_owned()),
            Some(first) if first != frame_id => self.mixed = true,
            Some(_) => {}
        }
    }

    /// The frame id shared by every message seen, unless empty or mixed.
    pub(crate) fn common(&self) -> Option<&str> {
        self.first.as_deref().filter(|f| !f.is_empty() && !self.mixed)
    }
}

/// Decodes one message: its time (stamp or recording) and value; records
/// a wrench's `header.frame_id` in `frames`.
pub(crate) fn decode(
    raw: &RawMessage<'_>,
    decoder: Decoder,
    use_record_time: bool,
    compression: FileCompression,
    scratch: &mut Vec<u8>,
    frames: &mut FrameIds,
) -> Result<(i64, Decoded), MessageFault> {
    let bytes: &[u8] = if compression == FileCompression::ZstdMessage {
        scratch.clear();
        zstd::stream::copy_decode(raw.data, &mut *scratch).map_err(|e| MessageFault::Decompress(e.to_string()))?;
        scratch
    } else {
        raw.data
    };
    let (stamp, payload) = match decoder {
        Decoder::Wrench => {
            let m = WrenchStamped::decode(bytes).map_err(MessageFault::Cdr)?;
            let force = finite3(m.force, ["wrench.force.x", "wrench.force.y", "wrench.force.z"])?;
            let torque = finite3(m.torque, ["wrench.torque.x", "wrench.torque.y", "wrench.torque.z"])?;
            frames.observe(m.header.frame_id);
            (Some(m.header.stamp), Decoded::Wrench(Wrench::new(force, torque)))
        }
        Decoder::UnstampedWrench => {
            let (force, torque) = decode_wrench(bytes).map_err(MessageFault::Cdr)?;
            let force = finite3(force, ["force.x", "force.y", "force.z"])?;
            let torque = finite3(torque, ["torque.x", "torque.y", "torque.z"])?;
            (None, Decoded::Wrench(Wrench::new(force, torque)))
        }
        Decoder::Pose => {
            let m = OrientationStamped::decode_pose_stamped(bytes).map_err(MessageFault::Cdr)?;
            (Some(m.header.stamp), Decoded::Orientation(unit_quaternion(m.xyzw)?))
        }
        Decoder::Imu => {
            let (m, covariance0) = OrientationStamped::decode_imu(bytes).map_err(MessageFault::Cdr)?;
            if covariance0 == -1.0 {
                return Err(MessageFault::ImuWithoutOrientation);
            }
            (Some(m.header.stamp), Decoded::Orientation(unit_quaternion(m.xyzw)?))
        }
        Decoder::ImuMotion => {
            let m = Imu::decode(bytes).map_err(MessageFault::Cdr)?;
            if m.linear_acceleration_covariance[0] == -1.0 {
                return Err(MessageFault::ImuWithout("linear_acceleration"));
            }
            if m.angular_velocity_covariance[0] == -1.0 {
                return Err(MessageFault::ImuWithout("angular_velocity"));
            }
            let reading = ImuReading {
                specific_force_in_sensor: finite3(
                    m.linear_acceleration,
                    [
                        "linear_acceleration.x",
                        "linear_acceleration.y",
                        "linear_acceleration.z",
                    ],
                )?,
                angular_velocity_in_sensor: finite3(
                    m.angular_velocity,
                    ["angular_velocity.x", "angular_velocity.y", "angular_velocity.z"],
                )?,
            };
            (Some(m.header.stamp), Decoded::Imu(reading))
        }
        Decoder::PoseMotion => {
            let m = PoseStamped::decode(bytes).map_err(MessageFault::Cdr)?;
            let position = finite3(m.position, ["pose.position.x", "pose.position.y", "pose.position.z"])?;
            let rotation = unit_quaternion(m.orientation_xyzw)?;
            (
                Some(m.header.stamp),
                Decoded::Pose(Isometry3::from_parts(Translation3::from(position), rotation)),
            )
        }
    };
    let time_ns = match stamp {
        Some(stamp) if !use_record_time => stamp.to_nanos(),
        // Recording time asked for, or no stamp (the topic was accepted
        // only with --use-record-time).
        _ => i64::try_from(raw.meta.log_time_ns).map_err(|_| MessageFault::TimeOutOfRange)?,
    };
    Ok((time_ns, payload))
}

/// The decoded messages of one topic in time order (see the module docs).
pub(crate) struct TimedStream {
    stream: MessageStream,
    decoder: Decoder,
    use_record_time: bool,
    /// Sorted by `(time, seq)`, oldest first.
    buffer: VecDeque<Timed>,
    window: usize,
    seq: u64,
    last_emitted_ns: Option<i64>,
    source_done: bool,
    failed: bool,
    scratch: Vec<u8>,
    /// The wrench messages' frame ids.
    pub(crate) frames: FrameIds,
}

impl TimedStream {
    /// Decodes the single-topic `stream` with `decoder`.
    pub(crate) fn new(stream: MessageStream, decoder: Decoder, use_record_time: bool) -> Self {
        Self {
            stream,
            decoder,
            use_record_time,
            buffer: VecDeque::with_capacity(REORDER_WINDOW + 1),
            window: REORDER_WINDOW,
            seq: 0,
            last_emitted_ns: None,
            source_done: false,
            failed: false,
            scratch: Vec::new(),
            frames: FrameIds::default(),
        }
    }

    fn topic(&self) -> String {
        self.stream
            .requests()
            .first()
            .map(|r| r.topic.clone())
            .unwrap_or_default()
    }

    pub(crate) fn bag_path(&self) -> PathBuf {
        self.stream.storage().path.clone()
    }

    fn fail(&mut self, e: BagError) -> Option<Result<Timed, BagError>> {
        self.failed = true;
        Some(Err(e))
    }

    /// The next message in time order.
    pub(crate) fn next(&mut self) -> Option<Result<Timed, BagError>> {
        if self.failed {
            return None;
        }
        while !self.source_done && self.buffer.len() <= self.window {
            let compression = self.stream.storage().compression;
            let decoded = match self.stream.next_message() {
                None => {
                    self.source_done = true;
                    break;
                }
                Some(Err(e)) => return self.fail(e),
                Some(Ok(raw)) => decode(
                    &raw,
                    self.decoder,
                    self.use_record_time,
                    compression,
                    &mut self.scratch,
                    &mut self.frames,
                )
                .map_err(|fault| (raw.file.to_path_buf(), raw.meta.log_time_ns, fault)),
            };
            match decoded {
                Ok((time_ns, payload)) => {
                    let timed = Timed {
                        time_ns,
                        seq: self.seq,
                        payload,
                    };
                    self.seq += 1;
                    // seq increases, so a new message goes after every one with its time.
                    match self.buffer.back() {
                        Some(last) if last.time_ns > time_ns => {
                            let at = self.buffer.partition_point(|t| t.time_ns <= time_ns);
                            self.buffer.insert(at, timed);
                        }
                        _ => self.buffer.push_back(timed),
                    }
                }
                Err((path, log_time_ns, reason)) => {
                    let e = BagError::Decode {
                        path,
                        topic: self.topic(),
                        index: self.seq,
                        log_time_ns,
                        type_name: self.decoder.type_name(),
                        reason: Box::new(reason),
                    };
                    return self.fail(e);
                }
            }
        }
        let timed = self.buffer.pop_front()?;
        if let Some(previous) = self.last_emitted_ns
            && timed.time_ns < previous
        {
            let e = BagError::OutOfOrder {
                path: self.bag_path(),
                topic: self.topic(),
                previous_secs: nanos_to_secs(previous),
                time_secs: nanos_to_secs(timed.time_ns),
                window: self.window,
            };
            return self.fail(e);
        }
        self.last_emitted_ns = Some(timed.time_ns);
        Some(Ok(timed))
    }
}
