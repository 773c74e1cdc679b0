//! The messages on the wire: the `WrenchStamped` ftloc reads, as serde
//! types in the field order of its IDL (rustdds decodes CDR with serde),
//! and the messages it writes, encoded by `ftloc_io::bag::msgs` (the same
//! bytes as `--out contacts.mcap`, checked against rosbags) and handed to
//! rustdds as they are.

use ftloc_io::bag::cdr::{CdrWriter, Encapsulation};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Serialize, Serializer};

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct TimeMsg {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds.
    pub nanosec: u32,
}

impl TimeMsg {
    /// Nanoseconds since the epoch.
    pub fn to_nanos(self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, Deserialize)]
pub struct HeaderMsg {
    /// `stamp`.
    pub stamp: TimeMsg,
    /// `frame_id`.
    pub frame_id: String,
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct Vector3Msg {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl Vector3Msg {
    /// As an array.
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

/// `geometry_msgs/msg/Wrench`.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct WrenchMsg {
    /// `force` (N).
    pub force: Vector3Msg,
    /// `torque` (N·m).
    pub torque: Vector3Msg,
}

/// `geometry_msgs/msg/WrenchStamped`.
#[derive(Debug, Clone, Deserialize)]
pub struct WrenchStampedMsg {
    /// `header`.
    pub header: HeaderMsg,
    /// `wrench`.
    pub wrench: WrenchMsg,
}

/// `geometry_msgs/msg/Quaternion` (x, y, z, w: ROS order).
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct QuaternionMsg {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// `sensor_msgs/msg/Imu`, in the field order of its IDL (fixed arrays are
/// CDR arrays: no length).
#[derive(Debug, Clone, Deserialize)]
pub struct ImuMsg {
    /// `header`.
    pub header: HeaderMsg,
    /// `orientation` (not used: ftloc takes the gyro and the accelerometer).
    pub _orientation: QuaternionMsg,
    /// `orientation_covariance` (not used).
    pub _orientation_covariance: [f64; 9],
    /// `angular_velocity` (rad/s).
    pub angular_velocity: Vector3Msg,
    /// `angular_velocity_covariance` (not used).
    pub _angular_velocity_covariance: [f64; 9],
    /// `linear_acceleration` (m/s²; the specific force, +9.81 upward at rest).
    pub linear_acceleration: Vector3Msg,
    /// `linear_acceleration_covariance` (not used).
    pub _linear_acceleration_covariance: [f64; 9],
}

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct PoseMsg {
    /// `position` (m; a `Point`, laid out as a `Vector3`).
    pub position: Vector3Msg,
    /// `orientation`.
    pub orientation: QuaternionMsg,
}

/// `geometry_msgs/msg/PoseStamped`: the pose of the sensor frame in
/// `header.frame_id`.
#[derive(Debug, Clone, Deserialize)]
pub struct PoseStampedMsg {
    /// `header`.
    pub header: HeaderMsg,
    /// `pose`.
    pub pose: PoseMsg,
}

/// `geometry_msgs/msg/Transform`.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct TransformMsg {
    /// `translation` (m): the child's origin in the parent frame.
    pub translation: Vector3Msg,
    /// `rotation`.
    pub rotation: QuaternionMsg,
}

/// `geometry_msgs/msg/TransformStamped`: `parent_from_child`, the pose of
/// `child_frame_id` in `header.frame_id`.
#[derive(Debug, Clone, Deserialize)]
pub struct TransformStampedMsg {
    /// `header` (the parent frame).
    pub header: HeaderMsg,
    /// `child_frame_id`.
    pub child_frame_id: String,
    /// `transform`.
    pub transform: TransformMsg,
}

/// `tf2_msgs/msg/TFMessage` (on `/tf` and `/tf_static`).
#[derive(Debug, Clone, Deserialize)]
pub struct TfMessageMsg {
    /// `transforms`.
    pub transforms: Vec<TransformStampedMsg>,
}

/// A message already encoded as little-endian CDR by `ftloc_io::bag::msgs`,
/// serialized byte for byte. CDR aligns relative to the start of the body
/// (after the 4-byte encapsulation header), as rustdds does, so the body
/// goes out unchanged behind rustdds's own `CDR_LE` header.
#[derive(Debug, Clone)]
pub struct EncodedCdr(Vec<u8>);

impl EncodedCdr {
    /// A writer for a message to wrap with [`EncodedCdr::from_writer`].
    pub fn writer() -> CdrWriter {
        CdrWriter::new(Encapsulation::CDR_LE)
    }

    /// Wraps the bytes of a message written with [`EncodedCdr::writer`]
    /// (the encapsulation header first).
    pub fn new(message: Vec<u8>) -> Self {
        Self(message)
    }

    /// The body, without the encapsulation header.
    fn body(&self) -> &[u8] {
        self.0.get(4..).unwrap_or_default()
    }
}

impl Serialize for EncodedCdr {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // A tuple is written without a length, and a u8 without padding.
        let body = self.body();
        let mut tuple = serializer.serialize_tuple(body.len())?;
        for b in body {
            tuple.serialize_element(b)?;
        }
        tuple.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftloc_io::bag::cdr::CdrWriter;
    use ftloc_io::bag::msgs::{Time, encode_point_stamped};

    #[test]
    fn encoded_messages_go_out_unchanged() {
        let bytes = encode_point_stamped(
            EncodedCdr::writer(),
            Time { sec: 3, nanosec: 5 },
            "ft_sensor",
            [0.1, -0.2, 0.3],
        );
        let out = ros2_client::dds::rustdds::cdr_encoding::to_vec::<_, byteorder::LittleEndian>(&EncodedCdr::new(
            bytes.clone(),
        ))
        .unwrap();
        assert_eq!(out, bytes[4..]);
    }

    #[test]
    fn wrench_stamped_decodes_from_the_bytes_ftloc_writes_to_bags() {
        use ftloc_io::bag::msgs::{Header, WrenchStamped};
        let message = WrenchStamped {
            header: Header {
                stamp: Time {
                    sec: 1_700_000_000,
                    nanosec: 123_456_789,
                },
                frame_id: "tool0",
            },
            force: [1.0, 2.0, 3.0],
            torque: [-0.1, -0.2, -0.3],
        };
        let bytes = message.encode(EncodedCdr::writer());
        let (decoded, _) = ros2_client::dds::rustdds::cdr_encoding::from_bytes::<
            WrenchStampedMsg,
            byteorder::LittleEndian,
        >(&bytes[4..])
        .unwrap();
        assert_eq!(decoded.header.stamp.to_nanos(), 1_700_000_000_123_456_789);
        assert_eq!(decoded.header.frame_id, "tool0");
        assert_eq!(decoded.wrench.force.to_array(), [1.0, 2.0, 3.0]);
        assert_eq!(decoded.wrench.torque.to_array(), [-0.1, -0.2, -0.3]);
    }

    fn header(w: &mut CdrWriter, sec: i32, nanosec: u32, frame: &str) {
        w.write_i32(sec);
        w.write_u32(nanosec);
        w.write_string(frame);
    }

    fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> T {
        ros2_client::dds::rustdds::cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(&bytes[4..])
            .unwrap()
            .0
    }

    #[test]
    fn imu_and_tf_messages_decode_field_by_field_as_the_bag_reader_reads_them() {
        let mut w = EncodedCdr::writer();
        header(&mut w, 7, 9, "ft_sensor");
        let values: Vec<f64> = (0..40).map(|k| k as f64 * 0.5 - 3.0).collect();
        for v in &values {
            w.write_f64(*v); // orientation 4, cov 9, gyro 3, cov 9, accel 3, cov 9 (37) + spare
        }
        let bytes = w.into_bytes();
        let imu: ImuMsg = decode(&bytes);
        let bag = ftloc_io::bag::msgs::Imu::decode(&bytes).unwrap();
        assert_eq!(imu.header.stamp.to_nanos(), 7_000_000_009);
        assert_eq!(imu.header.frame_id, "ft_sensor");
        assert_eq!(imu.angular_velocity.to_array(), bag.angular_velocity);
        assert_eq!(imu.linear_acceleration.to_array(), bag.linear_acceleration);
        assert_eq!(imu.angular_velocity.to_array(), [values[13], values[14], values[15]]);
        assert_eq!(imu.linear_acceleration.to_array(), [values[25], values[26], values[27]]);

        let mut w = EncodedCdr::writer();
        w.write_u32(2);
        for (k, (parent, child)) in [("world", "base"), ("base", "tool0_long_name")].iter().enumerate() {
            header(&mut w, 1, k as u32, parent);
            w.write_string(child);
            for v in 0..7 {
                w.write_f64(k as f64 + f64::from(v) / 10.0);
            }
        }
        let bytes = w.into_bytes();
        let tf: TfMessageMsg = decode(&bytes);
        let mut bag = Vec::new();
        ftloc_io::bag::msgs::decode_tf_message(&bytes, |t| {
            bag.push((
                t.header.frame_id.to_owned(),
                t.child_frame_id.to_owned(),
                t.translation,
                t.rotation_xyzw,
            ))
        })
        .unwrap();
        assert_eq!(tf.transforms.len(), 2);
        for (ours, theirs) in tf.transforms.iter().zip(&bag) {
            assert_eq!((&ours.header.frame_id, &ours.child_frame_id), (&theirs.0, &theirs.1));
            assert_eq!(ours.transform.translation.to_array(), theirs.2);
            let q = ours.transform.rotation;
            assert_eq!([q.x, q.y, q.z, q.w], theirs.3);
        }

        let mut w = EncodedCdr::writer();
        header(&mut w, 2, 0, "world");
        for v in [0.1, 0.2, 0.3, 0.0, 0.0, 0.6, 0.8] {
            w.write_f64(v);
        }
        let bytes = w.into_bytes();
        let pose: PoseStampedMsg = decode(&bytes);
        let bag = ftloc_io::bag::msgs::PoseStamped::decode(&bytes).unwrap();
        assert_eq!(pose.pose.position.to_array(), bag.position);
        let q = pose.pose.orientation;
        assert_eq!([q.x, q.y, q.z, q.w], bag.orientation_xyzw);
    }
}
