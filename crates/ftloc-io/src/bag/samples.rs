//! [`BagSamples`], the wrench samples of a bag with their orientation and
//! motion (each topic's messages decoded and put in time order by
//! [`super::decoded`]).

use ftloc_core::Sample;
use ftloc_core::sample::ImuReading;
use nalgebra::{Isometry3, UnitQuaternion};

use super::decoded::{Decoded, TimedStream};
use super::error::BagError;
use super::msgs::nanos_to_secs;
use super::tf::TfChain;
use super::track::{At, Coverage, Track};

/// Where the sensor's pose comes from.
pub(crate) enum PoseSource {
    /// A `PoseStamped` topic (its name).
    Topic(String, Box<Track<Isometry3<f64>>>),
    /// The `/tf` chain from the world frame to the sensor frame.
    Tf(Box<TfChain>),
}

impl PoseSource {
    fn at(&mut self, t_ns: i64) -> Result<At<Isometry3<f64>>, BagError> {
        match self {
            PoseSource::Topic(_, track) => track.at(t_ns),
            PoseSource::Tf(chain) => chain.at(t_ns),
        }
    }

    fn coverage(&self) -> &Coverage {
        match self {
            PoseSource::Topic(_, track) => &track.coverage,
            PoseSource::Tf(chain) => &chain.coverage,
        }
    }

    /// For people: `the pose topic /tool_pose`, `the /tf chain world → ft_sensor`.
    pub(crate) fn describe(&self) -> String {
        match self {
            PoseSource::Topic(name, _) => format!("the pose topic {name}"),
            PoseSource::Tf(chain) => format!("the /tf chain {}", chain.describe()),
        }
    }
}

/// The wrench samples of a bag topic, in time order, with the sensor's
/// orientation and motion when the bag has them (an orientation topic, an
/// IMU topic, a pose topic or the `/tf` chain). Yields `Err(BagError)` once
/// (and then ends) if the bag turns out corrupt, truncated or undecodable
/// part way.
pub struct BagSamples {
    pub(crate) wrench: TimedStream,
    pub(crate) orientation: Option<(String, Track<UnitQuaternion<f64>>)>,
    pub(crate) imu: Option<(String, Track<ImuReading>)>,
    pub(crate) pose: Option<PoseSource>,
    pub(crate) topic: String,
    pub(crate) path: String,
    pub(crate) emitted: u64,
    pub(crate) done: bool,
    pub(crate) last_time_ns: Option<i64>,
    /// Warnings from opening the bag (motion topics not used, and why).
    pub(crate) notes: Vec<super::BagWarning>,
}

impl BagSamples {
    /// The wrench topic being read.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// The exact time (integer ns: `header.stamp`, or the recording time) of
    /// the sample the iterator returned last; its `time_secs` is this
    /// rounded to an `f64`.
    pub fn last_time_ns(&self) -> Option<i64> {
        self.last_time_ns
    }

    /// The `header.frame_id` shared by every wrench message read so far
    /// (ahead of the samples returned, by the reorder buffer); `None` when
    /// they differ, are empty, or the topic is unstamped. Complete once the
    /// iterator has ended.
    pub fn frame_id(&self) -> Option<&str> {
        self.wrench.frames.common()
    }

    /// Whether the samples carry the sensor orientation: from an orientation
    /// topic, or with the pose.
    pub fn has_orientation(&self) -> bool {
        self.orientation.is_some() || self.pose.is_some()
    }

    /// The motion inputs read: an IMU topic, a pose (topic or `/tf`).
    pub fn motion(&self) -> crate::motion::MotionInputs {
        crate::motion::MotionInputs {
            imu: self.imu.is_some(),
            pose: self.pose.is_some(),
        }
    }

    /// The orientation topic read (`--orientation-topic`), if any.
    pub fn orientation_topic(&self) -> Option<&str> {
        self.orientation.as_ref().map(|(name, _)| name.as_str())
    }

    /// The IMU topic read, if any.
    pub fn imu_topic(&self) -> Option<&str> {
        self.imu.as_ref().map(|(name, _)| name.as_str())
    }

    /// Where the pose comes from, for people (`the pose topic /tool_pose`,
    /// `the /tf chain world → ft_sensor`), if there is one.
    pub fn pose_source(&self) -> Option<String> {
        self.pose.as_ref().map(PoseSource::describe)
    }

    /// How the samples so far fared against the IMU stream.
    pub fn imu_coverage(&self) -> Option<Coverage> {
        self.imu.as_ref().map(|(_, t)| t.coverage)
    }

    /// How the samples so far fared against the pose stream.
    pub fn pose_coverage(&self) -> Option<Coverage> {
        self.pose.as_ref().map(|p| *p.coverage())
    }

    /// Warnings: motion topics found but not used (and why); once the
    /// iterator has ended, the samples outside a motion stream's time span,
    /// with their counts.
    pub fn warnings(&self) -> Vec<super::BagWarning> {
        let mut out = self.notes.clone();
        if let Some((name, track)) = &self.imu {
            out.extend(
                track
                    .coverage
                    .warning(&self.path, &format!("the IMU topic {name}"), "IMU reading"),
            );
        }
        if let Some(pose) = &self.pose {
            out.extend(pose.coverage().warning(&self.path, &pose.describe(), "pose"));
        }
        out
    }
}

impl Iterator for BagSamples {
    type Item = Result<Sample, BagError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let timed = match self.wrench.next() {
            Some(Ok(timed)) => timed,
            Some(Err(e)) => {
                self.done = true;
                return Some(Err(e));
            }
            None => {
                self.done = true;
                if self.emitted == 0 {
                    return Some(Err(BagError::EmptyTopic {
                        path: self.wrench.bag_path(),
                        topic: self.topic.clone(),
                    }));
                }
                return None;
            }
        };
        let Decoded::Wrench(wrench) = timed.payload else {
            self.done = true;
            return None;
        };
        let motion = self.motion_at(timed.time_ns);
        let (orientation, pose, imu) = match motion {
            Ok(m) => m,
            Err(e) => {
                self.done = true;
                return Some(Err(e));
            }
        };
        self.emitted += 1;
        self.last_time_ns = Some(timed.time_ns);
        Some(Ok(Sample {
            time_secs: nanos_to_secs(timed.time_ns),
            wrench,
            world_from_sensor: pose.map(|p| p.rotation).or(orientation),
            sensor_position_in_world: pose.map(|p| p.translation.vector.into()),
            imu,
        }))
    }
}

/// The orientation, pose and IMU reading at one stamp.
type MotionAt = (Option<UnitQuaternion<f64>>, Option<Isometry3<f64>>, Option<ImuReading>);

impl BagSamples {
    fn motion_at(&mut self, t_ns: i64) -> Result<MotionAt, BagError> {
        let orientation = match &mut self.orientation {
            Some((_, track)) => track.at(t_ns)?.value(),
            None => None,
        };
        let pose = match &mut self.pose {
            Some(source) => source.at(t_ns)?.value(),
            None => None,
        };
        let imu = match &mut self.imu {
            Some((_, track)) => track.at(t_ns)?.value(),
            None => None,
        };
        Ok((orientation, pose, imu))
    }
}
