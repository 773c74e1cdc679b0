//! Choosing a bag's motion topics: the IMU (`sensor_msgs/msg/Imu`) and the
//! sensor pose (`geometry_msgs/msg/PoseStamped`), named by a flag or picked
//! when the bag has exactly one topic of the type whose first message can
//! serve (otherwise none, with a note that says why).

use super::BagOptions;
use super::MotionTopic;
use super::decoded::{Decoder, FrameIds, TimedStream, decode};
use super::error::{BagError, TopicInfo, TopicList};
use super::message::TopicRequest;
use super::msgs::{IMU, POSE_STAMPED, same_type};
use super::storage::BagStorage;
use super::warning::{BagWarning, MotionKind, NotUsedReason};

const IMU_TYPES: &[&str] = &[IMU];
const POSE_TYPES: &[&str] = &[POSE_STAMPED];

/// A motion stream of a bag.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Motion {
    Imu,
    Pose,
}

impl Motion {
    fn types(self) -> &'static [&'static str] {
        match self {
            Motion::Imu => IMU_TYPES,
            Motion::Pose => POSE_TYPES,
        }
    }

    fn decoder(self) -> Decoder {
        match self {
            Motion::Imu => Decoder::ImuMotion,
            Motion::Pose => Decoder::PoseMotion,
        }
    }

    fn kind(self) -> MotionKind {
        match self {
            Motion::Imu => MotionKind::Imu,
            Motion::Pose => MotionKind::Pose,
        }
    }
}

/// The stream of the motion topic `choice` names, or picks (the bag's
/// only topic of the type whose first message is usable; otherwise none,
/// with a note saying why).
pub(crate) fn motion_track(
    storage: &BagStorage,
    topics: &[(TopicInfo, String)],
    choice: &MotionTopic,
    motion: Motion,
    options: &BagOptions,
    notes: &mut Vec<BagWarning>,
) -> Result<Option<(String, TimedStream)>, BagError> {
    let stream = |name: &str| {
        let requests = vec![TopicRequest {
            topic: name.to_owned(),
            type_names: motion.types(),
        }];
        TimedStream::new(storage.messages(requests), motion.decoder(), options.use_record_time)
    };
    let path = storage.path.display().to_string();
    let type_name = motion.types()[0];
    match choice {
        MotionTopic::Off => Ok(None),
        MotionTopic::Named(name) => {
            let info = storage.find_topic(topics, name, motion.types())?;
            Ok(Some((info.name.clone(), stream(&info.name))))
        }
        MotionTopic::Auto => {
            let candidates: Vec<&(TopicInfo, String)> = topics
                .iter()
                .filter(|(t, _)| same_type(&t.type_name, type_name))
                .collect();
            let (info, format) = match candidates.as_slice() {
                [] => return Ok(None),
                [only] => *only,
                several => {
                    let list = TopicList(several.iter().map(|(t, _)| t.clone()).collect());
                    notes.push(BagWarning::SeveralMotionTopics {
                        bag: path,
                        motion: motion.kind(),
                        type_name: type_name.to_owned(),
                        topics: list.to_string(),
                    });
                    return Ok(None);
                }
            };
            let not_used = |reason: NotUsedReason| BagWarning::MotionTopicNotUsed {
                bag: path.clone(),
                motion: motion.kind(),
                type_name: type_name.to_owned(),
                topic: info.name.clone(),
                reason,
            };
            if format != "cdr" || info.message_count == 0 {
                notes.push(not_used(if info.message_count == 0 {
                    NotUsedReason::NoMessages
                } else {
                    NotUsedReason::NotCdr(format.clone())
                }));
                return Ok(None);
            }
            // Its first message must decode as the motion it stands for.
            let mut raw_stream = storage.messages(vec![TopicRequest {
                topic: info.name.clone(),
                type_names: motion.types(),
            }]);
            let first = match raw_stream.next_message() {
                None => Ok(()),
                Some(Err(e)) => return Err(e),
                Some(Ok(raw)) => decode(
                    &raw,
                    motion.decoder(),
                    options.use_record_time,
                    storage.compression,
                    &mut Vec::new(),
                    &mut FrameIds::default(),
                )
                .map(|_| ()),
            };
            if let Err(fault) = first {
                notes.push(not_used(NotUsedReason::FirstMessage(fault.to_string())));
                return Ok(None);
            }
            Ok(Some((info.name.clone(), stream(&info.name))))
        }
    }
}
