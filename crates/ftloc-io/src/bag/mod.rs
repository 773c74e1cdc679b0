//! ROS 2 bags (rosbag2 recordings) in and out.
//!
//! * In: the `geometry_msgs/msg/WrenchStamped` messages of a rosbag2 folder
//!   (`metadata.yaml` + data files), a lone `.mcap` file or a lone `.db3`
//!   file, as [`ftloc_core::Sample`]s in time order ([`open`]); the sensor
//!   orientation from a `geometry_msgs/msg/PoseStamped` or
//!   `sensor_msgs/msg/Imu` topic ([`orientation`]); its motion: the IMU
//!   reading of a `sensor_msgs/msg/Imu` topic, the pose of a
//!   `geometry_msgs/msg/PoseStamped` topic or of the `/tf` chain from a
//!   world frame to the sensor frame ([`tf`]); each interpolated to the
//!   wrench stamps ([`track`]). Storage: MCAP (uncompressed, zstd or lz4 chunks)
//!   and SQLite3; rosbag2's zstd `FILE` and `MESSAGE` compression too.
//!   Messages are CDR, decoded by hand ([`cdr`], [`msgs`]).
//! * Out: [`write_contacts_mcap`] writes an MCAP file with the wrenches,
//!   the contact points and RViz/Foxglove markers.
//!
//! Times are `header.stamp` in seconds, or the recording time with
//! [`BagOptions::use_record_time`].
//!
//! All of it is behind the cargo feature `ros2` (on by default). Without
//! it the functions here still exist and return [`BagError::Unsupported`].

pub mod cdr;
mod error;
pub mod msgs;
mod warning;

pub use error::{BagError, MessageFault, TopicInfo, TopicList};
pub use warning::{BagWarning, MotionKind, NotUsedReason};

#[cfg(feature = "ros2")]
mod decoded;
#[cfg(feature = "ros2")]
mod mcap_reader;
#[cfg(feature = "ros2")]
mod message;
#[cfg(feature = "ros2")]
pub mod metadata;
#[cfg(feature = "ros2")]
mod motion_topic;
#[cfg(feature = "ros2")]
pub mod orientation;
#[cfg(feature = "ros2")]
mod samples;
#[cfg(feature = "ros2")]
mod sqlite_reader;
#[cfg(feature = "ros2")]
mod storage;
#[cfg(feature = "ros2")]
pub mod tf;
#[cfg(feature = "ros2")]
pub mod tf_tree;
#[cfg(feature = "ros2")]
pub mod track;
#[cfg(feature = "ros2")]
mod writer;

#[cfg(feature = "ros2")]
pub use decoded::{QUATERNION_NORM_TOLERANCE, REORDER_WINDOW, unit_quaternion};
#[cfg(feature = "ros2")]
pub use samples::BagSamples;
#[cfg(feature = "ros2")]
pub use writer::{
    BASELINE_SAMPLES, ContactMarkers, ContactsMcapWriter, McapOptions, contact_markers, write_contacts_mcap,
    write_contacts_mcap_with,
};

use std::path::Path;

/// Which topic gives a motion stream (the IMU, the sensor pose).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum MotionTopic {
    /// The bag's only topic of the type, when it has exactly one (several:
    /// none, with a warning naming them).
    #[default]
    Auto,
    /// None.
    Off,
    /// This topic (an error when it is missing or of another type).
    Named(String),
}

impl MotionTopic {
    /// From a flag's value: absent → [`Auto`](Self::Auto), `none` →
    /// [`Off`](Self::Off), else the topic.
    pub fn from_flag(value: Option<&str>) -> Self {
        match value {
            None => Self::Auto,
            Some(v) if v.eq_ignore_ascii_case("none") => Self::Off,
            Some(v) => Self::Named(v.to_owned()),
        }
    }
}

/// What to read from a bag.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BagOptions {
    /// The `WrenchStamped` topic; `None`: the bag's only one.
    pub topic: Option<String>,
    /// A `PoseStamped` or `Imu` topic giving `world_from_sensor` (and
    /// nothing else: with it, no pose topic is picked automatically).
    pub orientation_topic: Option<String>,
    /// The `sensor_msgs/msg/Imu` topic whose `linear_acceleration` and
    /// `angular_velocity` are the sensor's IMU reading.
    pub imu_topic: MotionTopic,
    /// The `geometry_msgs/msg/PoseStamped` topic giving the sensor's pose in
    /// the world (position and `world_from_sensor`). `Auto` applies only
    /// without `orientation_topic` and without the `/tf` frames.
    pub pose_topic: MotionTopic,
    /// With [`sensor_frame`](Self::sensor_frame): the sensor pose from the
    /// `/tf` and `/tf_static` chain from this world-fixed frame.
    pub world_frame: Option<String>,
    /// The sensor frame of the `/tf` chain; `None` with a world frame: the
    /// wrench messages' common `header.frame_id`.
    pub sensor_frame: Option<String>,
    /// Use the recording (log) time instead of `header.stamp`.
    pub use_record_time: bool,
}

/// Whether `path` looks like a ROS 2 bag: a folder with `metadata.yaml`, a
/// `.mcap` or a `.db3` file (by name; the content is checked by [`open`]).
pub fn is_bag_path(path: &Path) -> bool {
    if path.is_dir() {
        return path.join("metadata.yaml").is_file();
    }
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap") || e.eq_ignore_ascii_case("db3"))
}

#[cfg(feature = "ros2")]
mod imp {
    use std::path::Path;

    use super::decoded::{Decoded, Decoder, TimedStream};
    use super::error::{BagError, TopicInfo, TopicList};
    use super::message::TopicRequest;
    use super::motion_topic::{Motion, motion_track};
    use super::msgs::{IMU, POSE_STAMPED, WRENCH, WRENCH_STAMPED, WrenchStamped, same_type};
    use super::samples::{BagSamples, PoseSource};
    use super::storage::BagStorage;
    use super::tf::TfChain;
    use super::track::{HOLD_NS, Track};
    use super::{BagOptions, MotionTopic};

    const WRENCH_TYPES: &[&str] = &[WRENCH_STAMPED, WRENCH];
    const ORIENTATION_TYPES: &[&str] = &[POSE_STAMPED, IMU];

    /// The topics of the bag at `path` with their types and message counts.
    pub fn list_topics(path: &Path) -> Result<Vec<TopicInfo>, BagError> {
        Ok(BagStorage::open(path)?.topics()?.into_iter().map(|(t, _)| t).collect())
    }

    /// The wrench topic `open` would read: `topic` if given (it must be a
    /// `WrenchStamped` topic with messages, or with `use_record_time` a
    /// `Wrench` one), else the bag's only `WrenchStamped` topic (with
    /// `use_record_time` and no `WrenchStamped` topic: its only `Wrench`
    /// topic).
    pub fn choose_wrench_topic(path: &Path, topic: Option<&str>, use_record_time: bool) -> Result<TopicInfo, BagError> {
        let storage = BagStorage::open(path)?;
        let topics = storage.topics()?;
        choose(&storage, &topics, topic, use_record_time)
    }

    fn choose(
        storage: &BagStorage,
        topics: &[(TopicInfo, String)],
        topic: Option<&str>,
        use_record_time: bool,
    ) -> Result<TopicInfo, BagError> {
        let unstamped = |t: &TopicInfo| same_type(&t.type_name, WRENCH) && !same_type(&t.type_name, WRENCH_STAMPED);
        if let Some(name) = topic {
            let info = storage.find_topic(topics, name, WRENCH_TYPES)?;
            if unstamped(&info) && !use_record_time {
                return Err(BagError::UnstampedNeedsRecordTime {
                    path: storage.path.clone(),
                    topic: info.name,
                });
            }
            return Ok(info);
        }
        let mut wrench_topics: Vec<TopicInfo> = topics
            .iter()
            .filter(|(t, _)| same_type(&t.type_name, WRENCH_STAMPED))
            .map(|(t, _)| t.clone())
            .collect();
        if wrench_topics.is_empty() && use_record_time {
            wrench_topics = topics
                .iter()
                .filter(|(t, _)| unstamped(t))
                .map(|(t, _)| t.clone())
                .collect();
        }
        match wrench_topics.as_slice() {
            [] => Err(BagError::NoWrenchTopic {
                path: storage.path.clone(),
                topics: TopicList(topics.iter().map(|(t, _)| t.clone()).collect()),
            }),
            [only] => storage.find_topic(topics, &only.name, WRENCH_TYPES),
            _ => Err(BagError::SeveralWrenchTopics {
                path: storage.path.clone(),
                topics: TopicList(wrench_topics),
            }),
        }
    }

    /// The `header.frame_id` of the first message on the wrench topic that
    /// [`open`] would read (`None` for an empty frame id or an unstamped
    /// topic). [`BagSamples::frame_id`] tells whether all messages share it.
    pub fn wrench_frame_id(path: &Path, options: &BagOptions) -> Result<Option<String>, BagError> {
        let storage = BagStorage::open(path)?;
        let topics = storage.topics()?;
        let topic = choose(&storage, &topics, options.topic.as_deref(), options.use_record_time)?;
        if Decoder::for_type(&topic.type_name) == Some(Decoder::UnstampedWrench) {
            return Ok(None);
        }
        let mut stream = storage.messages(vec![TopicRequest {
            topic: topic.name.clone(),
            type_names: WRENCH_TYPES,
        }]);
        let compressed = storage.compression == super::metadata::FileCompression::ZstdMessage;
        let Some(raw) = stream.next_message().transpose()? else {
            return Ok(None);
        };
        let decompressed;
        let bytes = if compressed {
            decompressed = zstd::stream::decode_all(raw.data).map_err(|e| BagError::Decode {
                path: raw.file.to_path_buf(),
                topic: topic.name.clone(),
                index: 0,
                log_time_ns: raw.meta.log_time_ns,
                type_name: WRENCH_STAMPED,
                reason: Box::new(super::error::MessageFault::Decompress(e.to_string())),
            })?;
            &decompressed[..]
        } else {
            raw.data
        };
        let message = WrenchStamped::decode(bytes).map_err(|e| BagError::Decode {
            path: raw.file.to_path_buf(),
            topic: topic.name.clone(),
            index: 0,
            log_time_ns: raw.meta.log_time_ns,
            type_name: WRENCH_STAMPED,
            reason: Box::new(super::error::MessageFault::Cdr(e)),
        })?;
        Ok(Some(message.header.frame_id.to_string()).filter(|f| !f.is_empty()))
    }

    /// Opens the bag at `path` and streams its wrench samples in time order
    /// (see the module docs of [`super`]).
    ///
    /// Errors at once for a path that is not a bag, unreadable metadata, a
    /// missing, ambiguous, empty or mistyped topic; errors met while
    /// streaming (corrupt or truncated data, an undecodable message) come
    /// as the iterator's last item.
    pub fn open(path: &Path, options: &BagOptions) -> Result<BagSamples, BagError> {
        let storage = BagStorage::open(path)?;
        let topics = storage.topics()?;
        let wrench_topic = choose(&storage, &topics, options.topic.as_deref(), options.use_record_time)?;
        let decoder = Decoder::for_type(&wrench_topic.type_name).unwrap_or(Decoder::Wrench);
        let wrench_stream = storage.messages(vec![TopicRequest {
            topic: wrench_topic.name.clone(),
            type_names: WRENCH_TYPES,
        }]);
        let orientation = match &options.orientation_topic {
            None => None,
            Some(name) => {
                let info = storage.find_topic(&topics, name, ORIENTATION_TYPES)?;
                let decoder = Decoder::for_type(&info.type_name).unwrap_or(Decoder::Pose);
                let stream = storage.messages(vec![TopicRequest {
                    topic: info.name.clone(),
                    type_names: ORIENTATION_TYPES,
                }]);
                let stream = TimedStream::new(stream, decoder, options.use_record_time);
                Some((info.name, Track::new(stream, Decoded::orientation, HOLD_NS)))
            }
        };
        let mut notes = Vec::new();
        let tf_frames = options.world_frame.is_some() || options.sensor_frame.is_some();
        let conflict = |what: &str| BagError::Options {
            path: storage.path.clone(),
            reason: format!("{what} both give the sensor orientation; give one of them"),
        };
        if tf_frames && matches!(options.pose_topic, MotionTopic::Named(_)) {
            return Err(conflict("--pose-topic and --world-frame/--sensor-frame"));
        }
        if tf_frames && options.orientation_topic.is_some() {
            return Err(conflict("--orientation-topic and --world-frame/--sensor-frame"));
        }
        if options.orientation_topic.is_some() && matches!(options.pose_topic, MotionTopic::Named(_)) {
            return Err(conflict("--orientation-topic and --pose-topic"));
        }
        let imu = motion_track(&storage, &topics, &options.imu_topic, Motion::Imu, options, &mut notes)?
            .map(|(name, stream)| (name, Track::new(stream, Decoded::imu, 0)));
        let pose = if tf_frames {
            let Some(world) = &options.world_frame else {
                return Err(BagError::Options {
                    path: storage.path.clone(),
                    reason: "--sensor-frame needs --world-frame: give the world-fixed frame the sensor pose is in \
                             (e.g. --world-frame world)"
                        .into(),
                });
            };
            let sensor = match &options.sensor_frame {
                Some(s) => s.clone(),
                None => wrench_frame_id(path, options)?.ok_or_else(|| BagError::Options {
                    path: storage.path.clone(),
                    reason: format!(
                        "the wrench messages on {} have no common header.frame_id to take as the sensor frame; \
                         give it with --sensor-frame NAME",
                        wrench_topic.name
                    ),
                })?,
            };
            let chain = TfChain::open(&storage, &topics, world, &sensor, options.use_record_time)?;
            Some(PoseSource::Tf(Box::new(chain)))
        } else {
            let choice = match (&options.pose_topic, &options.orientation_topic) {
                // An orientation topic chosen: no pose unless asked for.
                (MotionTopic::Auto, Some(_)) => MotionTopic::Off,
                (choice, _) => choice.clone(),
            };
            motion_track(&storage, &topics, &choice, Motion::Pose, options, &mut notes)?
                .map(|(name, stream)| PoseSource::Topic(name, Box::new(Track::new(stream, Decoded::pose, 0))))
        };
        Ok(BagSamples {
            wrench: TimedStream::new(wrench_stream, decoder, options.use_record_time),
            orientation,
            imu,
            pose,
            topic: wrench_topic.name,
            path: storage.path.display().to_string(),
            emitted: 0,
            done: false,
            last_time_ns: None,
            notes,
        })
    }
}

#[cfg(feature = "ros2")]
pub use imp::{choose_wrench_topic, list_topics, open, wrench_frame_id};

#[cfg(not(feature = "ros2"))]
mod imp {
    use std::path::Path;

    use super::BagOptions;
    use super::error::{BagError, TopicInfo};

    fn unsupported(path: &Path) -> BagError {
        BagError::Unsupported {
            path: path.to_path_buf(),
            what: "this ftloc was built without ROS 2 bag support; rebuild with the cargo feature `ros2`".into(),
        }
    }

    /// Never yields: bag support is not built in.
    #[derive(Debug)]
    pub struct BagSamples {
        _private: (),
    }

    impl BagSamples {
        /// The wrench topic being read (none).
        pub fn topic(&self) -> &str {
            ""
        }

        /// The exact time of the last sample (none).
        pub fn last_time_ns(&self) -> Option<i64> {
            None
        }

        /// The common frame id (none).
        pub fn frame_id(&self) -> Option<&str> {
            None
        }

        /// Whether the samples carry the orientation (never).
        pub fn has_orientation(&self) -> bool {
            false
        }

        /// The motion inputs read (none).
        pub fn motion(&self) -> crate::motion::MotionInputs {
            crate::motion::MotionInputs::default()
        }

        /// The orientation topic read (none).
        pub fn orientation_topic(&self) -> Option<&str> {
            None
        }

        /// The IMU topic read (none).
        pub fn imu_topic(&self) -> Option<&str> {
            None
        }

        /// Where the pose comes from (nowhere).
        pub fn pose_source(&self) -> Option<String> {
            None
        }

        /// Warnings (none).
        pub fn warnings(&self) -> Vec<super::BagWarning> {
            Vec::new()
        }
    }

    impl Iterator for BagSamples {
        type Item = Result<ftloc_core::Sample, BagError>;
        fn next(&mut self) -> Option<Self::Item> {
            None
        }
    }

    /// Bag support is not built in: always an error.
    pub fn list_topics(path: &Path) -> Result<Vec<TopicInfo>, BagError> {
        Err(unsupported(path))
    }

    /// Bag support is not built in: always an error.
    pub fn choose_wrench_topic(
        path: &Path,
        _topic: Option<&str>,
        _use_record_time: bool,
    ) -> Result<TopicInfo, BagError> {
        Err(unsupported(path))
    }

    /// Bag support is not built in: always an error.
    pub fn open(path: &Path, _options: &BagOptions) -> Result<BagSamples, BagError> {
        Err(unsupported(path))
    }

    /// Bag support is not built in: always an error.
    pub fn wrench_frame_id(path: &Path, _options: &BagOptions) -> Result<Option<String>, BagError> {
        Err(unsupported(path))
    }

    /// How `write_contacts_mcap_with` writes (bag support not built in).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub struct McapOptions<'a> {
        /// The sensor frame.
        pub frame_id: &'a str,
        /// Wall-clock time (ns) of the first sample.
        pub start_time_ns: Option<i64>,
    }

    /// Bag support is not built in: always an error.
    pub fn write_contacts_mcap_with<S: std::borrow::Borrow<ftloc_core::Sample>>(
        path: &Path,
        _samples: impl IntoIterator<Item = S>,
        _contacts: &[crate::contact_json::ContactJson],
        _options: &McapOptions<'_>,
    ) -> Result<(), BagError> {
        Err(unsupported(path))
    }

    /// Bag support is not built in: always an error.
    pub fn write_contacts_mcap<S: std::borrow::Borrow<ftloc_core::Sample>>(
        path: &Path,
        _samples: impl IntoIterator<Item = S>,
        _contacts: &[crate::contact_json::ContactJson],
        _frame_id: &str,
    ) -> Result<(), BagError> {
        Err(unsupported(path))
    }
}

#[cfg(not(feature = "ros2"))]
pub use imp::{
    BagSamples, McapOptions, choose_wrench_topic, list_topics, open, wrench_frame_id, write_contacts_mcap,
    write_contacts_mcap_with,
};
