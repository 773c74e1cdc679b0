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
}
