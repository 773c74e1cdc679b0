//! What the bag reader warns about: [`BagWarning`], one variant per case,
//! its facts as fields and its text as [`std::fmt::Display`] (naming the
//! bag and the topic, no command-line flag: the CLI adds its own advice).
//! A leaf: it imports no other module of `bag/`.

use std::fmt;

/// The motion stream a warning is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionKind {
    /// The sensor's IMU (`sensor_msgs/msg/Imu`).
    Imu,
    /// The sensor pose (`geometry_msgs/msg/PoseStamped`).
    Pose,
}

impl MotionKind {
    /// What the stream stands for, for people.
    pub fn role(self) -> &'static str {
        match self {
            Self::Imu => "the sensor's IMU",
            Self::Pose => "the sensor pose",
        }
    }
}

/// A warning of a bag's samples: a motion topic found but not used, or
/// samples outside a motion stream's time span.
#[derive(Debug, Clone, PartialEq)]
pub enum BagWarning {
    /// Several topics of a motion type: none is picked.
    SeveralMotionTopics {
        /// The bag's path.
        bag: String,
        /// The stream they could be.
        motion: MotionKind,
        /// Their message type.
        type_name: String,
        /// The topics, for people.
        topics: String,
    },
    /// The one topic of a motion type cannot serve: not used.
    MotionTopicNotUsed {
        /// The bag's path.
        bag: String,
        /// The stream it would be.
        motion: MotionKind,
        /// Its message type.
        type_name: String,
        /// The topic.
        topic: String,
        /// Why not.
        reason: NotUsedReason,
    },
    /// Samples outside a motion stream's time span (before its first
    /// message, after its last, in its gaps): they have no value from it.
    OutsideSpan {
        /// The bag's path.
        bag: String,
        /// The stream, for people (`the IMU topic /imu`).
        stream: String,
        /// Its value, for people (`IMU reading`).
        quantity: String,
        /// Samples without a value.
        missing: u64,
        /// Samples in all.
        total: u64,
        /// The counts by cause, for people.
        details: String,
    },
}

/// Why a bag's motion topic is not used.
#[derive(Debug, Clone, PartialEq)]
pub enum NotUsedReason {
    /// It has no messages.
    NoMessages,
    /// It is serialized in another format than CDR.
    NotCdr(String),
    /// Its first message does not decode as the motion (the fault).
    FirstMessage(String),
}

impl BagWarning {
    /// A stable snake_case name of the case, for machine-readable output.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::SeveralMotionTopics { .. } => "several_motion_topics",
            Self::MotionTopicNotUsed { .. } => "motion_topic_not_used",
            Self::OutsideSpan { .. } => "outside_motion_span",
        }
    }
}

impl fmt::Display for BagWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::SeveralMotionTopics {
                bag,
                motion,
                type_name,
                topics,
            } => write!(
                f,
                "{bag}: several {type_name} topics ({topics}): none is read as {}; choose one by name",
                motion.role()
            ),
            Self::MotionTopicNotUsed {
                bag,
                motion,
                type_name,
                topic,
                reason,
            } => {
                write!(
                    f,
                    "{bag}: the bag's {type_name} topic {topic} is not read as {}: ",
                    motion.role()
                )?;
                match reason {
                    NotUsedReason::NoMessages => write!(f, "it has no messages"),
                    NotUsedReason::NotCdr(format) => write!(f, "it is serialized as {format:?}, not CDR"),
                    NotUsedReason::FirstMessage(fault) => write!(f, "its first message: {fault}"),
                }
            }
            Self::OutsideSpan {
                bag,
                stream,
                quantity,
                missing,
                total,
                details,
            } => write!(
                f,
                "{bag}: {missing} of {total} samples are outside {stream}'s time span ({details}): they have no \
                 {quantity} (never extrapolated)"
            ),
        }
    }
}
