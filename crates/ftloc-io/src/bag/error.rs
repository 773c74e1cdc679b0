//! [`BagError`]: every way reading or writing a ROS 2 bag can fail, each
//! naming the file (and topic and message, when known) and how to fix it.

use std::fmt;
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::cdr::CdrError;

/// A topic of a bag, as listed in errors: `name (type, N messages)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicInfo {
    /// The topic name, e.g. `/ft_sensor/wrench`.
    pub name: String,
    /// The message type, e.g. `geometry_msgs/msg/WrenchStamped`.
    pub type_name: String,
    /// Number of messages on the topic in the bag.
    pub message_count: u64,
}

/// A list of topics, printed `a (T, 3 messages), b (U, 0 messages)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicList(pub Vec<TopicInfo>);

impl fmt::Display for TopicList {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("(the bag has no topics)");
        }
        for (i, t) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{} ({}, {} messages)", t.name, t.type_name, t.message_count)?;
        }
        Ok(())
    }
}

/// Why a ROS 2 bag cannot be read or written.
#[derive(Debug, Error)]
pub enum BagError {
    /// The file or folder cannot be read (the I/O error is in the message,
    /// not repeated as a source).
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The path is not a rosbag2 folder, `.mcap` or `.db3` file.
    #[error("{}: not a ROS 2 bag: {reason}", path.display())]
    NotABag {
        /// The path.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// `metadata.yaml` is malformed or names missing files.
    #[error("{}: {reason}", path.display())]
    Metadata {
        /// The metadata file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The MCAP file is corrupt or truncated.
    #[error(
        "{}: corrupt or truncated MCAP file: {reason}; give a complete .mcap recording (`mcap recover` can salvage one cut short)",
        path.display()
    )]
    Mcap {
        /// The file.
        path: PathBuf,
        /// The reader's diagnosis.
        reason: String,
    },
    /// The SQLite3 file is corrupt, truncated or not a rosbag2 database.
    #[error("{}: cannot read the rosbag2 SQLite3 database: {reason}", path.display())]
    Sqlite {
        /// The file.
        path: PathBuf,
        /// The diagnosis.
        reason: String,
    },
    /// `--topic NAME` names no topic of the bag.
    #[error("{}: no topic {topic}; topics in the bag: {topics}", path.display())]
    TopicNotFound {
        /// The bag.
        path: PathBuf,
        /// The requested topic.
        topic: String,
        /// The topics there are.
        topics: TopicList,
    },
    /// No `geometry_msgs/msg/WrenchStamped` topic (nor, with the recording
    /// time, a `geometry_msgs/msg/Wrench` one).
    #[error(
        "{}: no geometry_msgs/msg/WrenchStamped topic; topics in the bag: {topics}; record the wrench as \
         WrenchStamped (an unstamped geometry_msgs/msg/Wrench topic is read with --use-record-time)",
        path.display()
    )]
    NoWrenchTopic {
        /// The bag.
        path: PathBuf,
        /// The topics there are.
        topics: TopicList,
    },
    /// Several `WrenchStamped` topics and no `--topic`.
    #[error(
        "{}: several geometry_msgs/msg/WrenchStamped topics: {topics}; choose one with --topic NAME",
        path.display()
    )]
    SeveralWrenchTopics {
        /// The bag.
        path: PathBuf,
        /// The WrenchStamped topics.
        topics: TopicList,
    },
    /// An unstamped `geometry_msgs/msg/Wrench` topic without the recording
    /// time to time it.
    #[error(
        "{}: topic {topic} is geometry_msgs/msg/Wrench, which has no header.stamp; pass --use-record-time to time \
         its messages by the recording time",
        path.display()
    )]
    UnstampedNeedsRecordTime {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
    },
    /// A topic has another type than the one needed.
    #[error("{}: topic {topic} is {found}, not {expected}; choose a topic of type {expected}", path.display())]
    WrongType {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Its type.
        found: String,
        /// The type needed (one or several, `A or B`).
        expected: String,
    },
    /// A topic's messages are not CDR.
    #[error(
        "{}: topic {topic} is serialized as {found:?}, ftloc reads only ROS 2 CDR (\"cdr\")",
        path.display()
    )]
    WrongEncoding {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Its serialization format.
        found: String,
    },
    /// The chosen topic holds no message.
    #[error("{}: topic {topic} has no messages", path.display())]
    EmptyTopic {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
    },
    /// A message does not decode as its type.
    #[error(
        "{}: message {index} on {topic} (recorded at {log_time_ns} ns) is not a valid {type_name}: {reason}",
        path.display()
    )]
    Decode {
        /// The file holding it.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// 0-based index of the message on its topic, in file order.
        index: u64,
        /// Recording time of the message (ns).
        log_time_ns: u64,
        /// The type it should have.
        type_name: &'static str,
        /// What is wrong.
        reason: Box<MessageFault>,
    },
    /// Message times go back by more than the reorder window.
    #[error(
        "{}: {topic}: message times go back from {previous_secs} s to {time_secs} s, further than the reorder window of {window} messages; use the recording time instead of header.stamp",
        path.display()
    )]
    OutOfOrder {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The time already passed on (s).
        previous_secs: f64,
        /// The late message's time (s).
        time_secs: f64,
        /// The reorder window (messages).
        window: usize,
    },
    /// The options ask for something the bag cannot give (motion topics
    /// that conflict, a `/tf` chain that is broken, unknown frames).
    #[error("{}: {reason}", path.display())]
    Options {
        /// The bag.
        path: PathBuf,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// A feature of the bag ftloc does not read.
    #[error("{}: {what}", path.display())]
    Unsupported {
        /// The bag.
        path: PathBuf,
        /// What is not supported, and the way around it.
        what: String,
    },
    /// The MCAP output cannot be written.
    #[error("{}: cannot write the MCAP file: {reason}", path.display())]
    Write {
        /// The output file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

impl BagError {
    /// A folder without `metadata.yaml`: not a rosbag2 folder (the one
    /// message for it, whether the bag reader or a caller that checks with
    /// [`super::is_bag_path`] first finds it).
    pub fn folder_without_metadata(path: &std::path::Path) -> Self {
        Self::NotABag {
            path: path.to_path_buf(),
            reason:
                "the folder has no metadata.yaml; give the folder `ros2 bag record` wrote, or its .mcap or .db3 file"
                    .into(),
        }
    }
}

/// What is wrong with one message.
#[derive(Debug, Clone, PartialEq)]
pub enum MessageFault {
    /// The CDR bytes do not decode.
    Cdr(CdrError),
    /// A value that must be finite is not.
    NonFinite(&'static str),
    /// A quaternion that is not of unit norm.
    NotUnitQuaternion(f64),
    /// An `Imu` message with `orientation_covariance[0] = -1`.
    ImuWithoutOrientation,
    /// An `Imu` message whose `linear_acceleration` or `angular_velocity`
    /// (named) has covariance element 0 at -1: not measured.
    ImuWithout(&'static str),
    /// A compressed message that does not decompress.
    Decompress(String),
    /// A recording time beyond `i64` nanoseconds.
    TimeOutOfRange,
}

impl fmt::Display for MessageFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MessageFault::Cdr(e) => e.fmt(f),
            MessageFault::NonFinite(field) => write!(f, "{field} is not finite"),
            MessageFault::NotUnitQuaternion(norm) => {
                write!(f, "the orientation quaternion has norm {norm}, not 1")
            }
            MessageFault::ImuWithoutOrientation => {
                f.write_str("orientation_covariance[0] is -1: the IMU gives no orientation; use a topic that has one")
            }
            MessageFault::ImuWithout(field) => write!(
                f,
                "{field}_covariance[0] is -1: the IMU does not measure {field}; use an IMU topic that has it"
            ),
            MessageFault::Decompress(e) => write!(f, "does not decompress: {e}"),
            MessageFault::TimeOutOfRange => f.write_str("its time is out of range"),
        }
    }
}

impl BagError {
    #[cfg_attr(not(feature = "ros2"), allow(dead_code))]
    pub(crate) fn io(path: &Path, error: std::io::Error) -> Self {
        BagError::Io {
            path: path.to_path_buf(),
            error,
        }
    }
}
