//! The sensor's pose from a bag's `/tf` and `/tf_static`
//! (`tf2_msgs/msg/TFMessage`): the chain of transforms from a world frame to
//! the sensor frame, interpolated to the wrench stamps.
//!
//! # Frames
//! Each `geometry_msgs/msg/TransformStamped` is `parent_from_child`: the
//! pose of `child_frame_id` in `header.frame_id`. The frames form a tree
//! (one parent per frame). The chain from the world frame `W` to the
//! sensor frame `S` goes up from both to their nearest common ancestor
//! `C`: `world_from_sensor = C_from_W⁻¹ · C_from_S`, where `C_from_S` is the
//! product of the edges from `S` up to `C`. Frame names are compared
//! without a leading `/` (ROS 1 style names match ROS 2 ones).
//!
//! # Time
//! Transforms on `/tf_static` hold for all time (the last one of a frame
//! wins). Each `/tf` edge of the chain is interpolated to the wrench stamp
//! on its own (position linearly, rotation by slerp: [`super::track`]),
//! then the chain is composed, as tf2 does; a stamp outside an edge's span,
//! or in a gap of more than [`MAX_GAP_NS`] between its transforms, gets no
//! pose. The stream is read ahead of each stamp until every edge of the
//! chain has a transform after it, or the transforms read are
//! [`MAX_GAP_NS`] + [`LOOKAHEAD_NS`] past it: transforms recorded out of
//! stamp order by less than that are placed exactly; a later one is an
//! error (use the recording time). Memory stays bounded: only the chain's
//! edges within that window are kept.
//!
//! # Topology
//! The frames' parents are learnt from `/tf_static` (read whole) and from
//! the start of `/tf`, read until the chain connects (to the end when it
//! never does: then the error names the frames present and their parents).

use std::collections::VecDeque;
use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3};

use super::decoded::{finite3, unit_quaternion};
use super::error::{BagError, MessageFault, TopicInfo, TopicList};
use super::message::{RawMessage, TopicRequest};
use super::metadata::FileCompression;
use super::msgs::{TF_MESSAGE, TransformStamped, decode_tf_message, nanos_to_secs, same_type};
use super::storage::{BagStorage, MessageStream};
use super::tf_tree::{Tree, frame_name};
use super::track::{At, Coverage, MAX_GAP_NS, bracket};

/// The dynamic transforms topic.
pub const TF_TOPIC: &str = "/tf";
/// The static transforms topic.
pub const TF_STATIC_TOPIC: &str = "/tf_static";
/// How far (ns) past [`MAX_GAP_NS`] beyond a stamp `/tf` is read ahead.
pub const LOOKAHEAD_NS: i64 = 100_000_000;

const TF_TYPES: &[&str] = &[TF_MESSAGE];

/// One transform of a `/tf` message, owned.
struct Transform {
    parent: String,
    child: String,
    time_ns: i64,
    pose: Isometry3<f64>,
}

/// An edge of the chain.
#[derive(Debug, Clone, Copy)]
enum Edge {
    /// From `/tf_static`.
    Static(Isometry3<f64>),
    /// From `/tf`: the index into [`TfChain::dynamic`].
    Dynamic(usize),
}

/// A `/tf` edge of the chain and its transforms around the current stamp.
struct DynamicEdge {
    parent: String,
    child: String,
    /// Sorted by time.
    buffer: VecDeque<(i64, Isometry3<f64>)>,
}

/// Reads the transforms of a `TFMessage` topic stream, message by message.
struct TfReader {
    stream: MessageStream,
    topic: String,
    compression: FileCompression,
    use_record_time: bool,
    scratch: Vec<u8>,
    index: u64,
}

impl TfReader {
    fn new(storage: &BagStorage, topic: &str, use_record_time: bool) -> Self {
        Self {
            stream: storage.messages(vec![TopicRequest {
                topic: topic.to_owned(),
                type_names: TF_TYPES,
            }]),
            topic: topic.to_owned(),
            compression: storage.compression,
            use_record_time,
            scratch: Vec::new(),
            index: 0,
        }
    }

    /// The transforms of the next message (`None` at the end).
    fn next_message(&mut self) -> Option<Result<Vec<Transform>, BagError>> {
        let raw = match self.stream.next_message()? {
            Ok(raw) => raw,
            Err(e) => return Some(Err(e)),
        };
        let index = self.index;
        self.index += 1;
        let fail = |raw: &RawMessage<'_>, fault: MessageFault| BagError::Decode {
            path: raw.file.to_path_buf(),
            topic: self.topic.clone(),
            index,
            log_time_ns: raw.meta.log_time_ns,
            type_name: TF_MESSAGE,
            reason: Box::new(fault),
        };
        let bytes: &[u8] = if self.compression == FileCompression::ZstdMessage {
            self.scratch.clear();
            if let Err(e) = zstd::stream::copy_decode(raw.data, &mut self.scratch) {
                return Some(Err(fail(&raw, MessageFault::Decompress(e.to_string()))));
            }
            &self.scratch
        } else {
            raw.data
        };
        let mut out = Vec::new();
        let mut fault = None;
        let decoded = decode_tf_message(bytes, |t: TransformStamped<'_>| {
            if fault.is_some() {
                return;
            }
            let position = finite3(t.translation, ["translation.x", "translation.y", "translation.z"]);
            let rotation = unit_quaternion(t.rotation_xyzw);
            match (position, rotation) {
                (Ok(p), Ok(q)) => out.push(Transform {
                    parent: frame_name(t.header.frame_id).to_owned(),
                    child: frame_name(t.child_frame_id).to_owned(),
                    time_ns: t.header.stamp.to_nanos(),
                    pose: Isometry3::from_parts(Translation3::from(p), q),
                }),
                (Err(e), _) | (_, Err(e)) => fault = Some(e),
            }
        });
        if let Err(e) = decoded {
            return Some(Err(fail(&raw, MessageFault::Cdr(e))));
        }
        if let Some(f) = fault {
            return Some(Err(fail(&raw, f)));
        }
        if self.use_record_time {
            let Ok(log_ns) = i64::try_from(raw.meta.log_time_ns) else {
                return Some(Err(fail(&raw, MessageFault::TimeOutOfRange)));
            };
            for t in &mut out {
                t.time_ns = log_ns;
            }
        }
        Some(Ok(out))
    }
}

/// The pose of the sensor frame in the world frame from `/tf` and
/// `/tf_static`, queried at non-decreasing wrench stamps.
pub(crate) struct TfChain {
    path: PathBuf,
    /// The frames from the world to the sensor, for people.
    frames: Vec<String>,
    /// Edges from the sensor up to the common ancestor.
    sensor_side: Vec<Edge>,
    /// Edges from the world up to the common ancestor.
    world_side: Vec<Edge>,
    dynamic: Vec<DynamicEdge>,
    reader: Option<TfReader>,
    stream_done: bool,
    /// The latest stamp read on an edge of the chain.
    latest_ns: Option<i64>,
    /// The last stamp queried.
    last_query_ns: Option<i64>,
    /// How the samples fared.
    pub(crate) coverage: Coverage,
}

impl TfChain {
    /// The chain from `world` to `sensor` in the bag's `/tf` and
    /// `/tf_static`; errors (naming the frames present) when a topic is
    /// missing, a frame is unknown or the chain is broken.
    pub(crate) fn open(
        storage: &BagStorage,
        topics: &[(TopicInfo, String)],
        world: &str,
        sensor: &str,
        use_record_time: bool,
    ) -> Result<Self, BagError> {
        let path = storage.path.clone();
        let (world, sensor) = (frame_name(world), frame_name(sensor));
        let options_error = |reason: String| BagError::Options {
            path: path.clone(),
            reason,
        };
        if world.is_empty() || sensor.is_empty() {
            return Err(options_error(
                "--world-frame and --sensor-frame need frame names (e.g. --world-frame world --sensor-frame ft_sensor)"
                    .into(),
            ));
        }
        if world == sensor {
            return Err(options_error(format!(
                "--world-frame and --sensor-frame are both {world}; give the world-fixed frame and the force/torque sensor's frame"
            )));
        }
        let topic = |name: &str| -> Result<Option<String>, BagError> {
            let Some((info, format)) = topics.iter().find(|(t, _)| t.name == name) else {
                return Ok(None);
            };
            if !same_type(&info.type_name, TF_MESSAGE) {
                return Err(BagError::WrongType {
                    path: path.clone(),
                    topic: name.to_owned(),
                    found: info.type_name.clone(),
                    expected: TF_MESSAGE.to_owned(),
                });
            }
            if format != "cdr" {
                return Err(BagError::WrongEncoding {
                    path: path.clone(),
                    topic: name.to_owned(),
                    found: format.clone(),
                });
            }
            Ok(Some(name.to_owned()))
        };
        let dynamic_topic = topic(TF_TOPIC)?;
        let static_topic = topic(TF_STATIC_TOPIC)?;
        if dynamic_topic.is_none() && static_topic.is_none() {
            return Err(options_error(format!(
                "no {TF_TOPIC} or {TF_STATIC_TOPIC} topic ({TF_MESSAGE}) for --world-frame/--sensor-frame; topics in the bag: {}; \
                 record /tf, or give the sensor pose with --pose-topic NAME",
                TopicList(topics.iter().map(|(t, _)| t.clone()).collect())
            )));
        }

        let mut tree = Tree::default();
        if let Some(name) = &static_topic {
            let mut reader = TfReader::new(storage, name, use_record_time);
            while let Some(transforms) = reader.next_message() {
                for t in transforms? {
                    tree.edge(&t.parent, &t.child)
                        .map_err(|other| two_parents(&path, name, &t.child, &other, &t.parent))?;
                    tree.statics.insert(t.child.clone(), (t.parent.clone(), t.pose));
                }
            }
        }
        if let Some(name) = &dynamic_topic
            && tree.chain(world, sensor).is_none()
        {
            let mut reader = TfReader::new(storage, name, use_record_time);
            while let Some(transforms) = reader.next_message() {
                for t in transforms? {
                    if tree.statics.contains_key(&t.child) {
                        continue;
                    }
                    tree.edge(&t.parent, &t.child)
                        .map_err(|other| two_parents(&path, name, &t.child, &other, &t.parent))?;
                }
                if tree.chain(world, sensor).is_some() {
                    break;
                }
            }
        }
        let topics_read = match (&dynamic_topic, &static_topic) {
            (Some(a), Some(b)) => format!("{a} and {b}"),
            (Some(a), None) | (None, Some(a)) => a.clone(),
            (None, None) => String::new(),
        };
        for frame in [world, sensor] {
            if !tree.parents.contains_key(frame) {
                let flag = if frame == world {
                    "--world-frame"
                } else {
                    "--sensor-frame"
                };
                return Err(options_error(format!(
                    "{flag} {frame}: no such frame in {topics_read}; frames there: {}",
                    tree.listing()
                )));
            }
        }
        let Some((up_sensor, up_world)) = tree.chain(world, sensor) else {
            let root = |f: &str| tree.ancestors(f).last().cloned().unwrap_or_default();
            return Err(options_error(format!(
                "no chain of transforms from {world} to {sensor} in {topics_read}: {sensor} leads up to {} and {world} \
                 to {}, which are not connected; frames there: {}; check --world-frame/--sensor-frame, or record the \
                 missing transform",
                root(sensor),
                root(world),
                tree.listing()
            )));
        };

        let mut dynamic = Vec::new();
        let mut edges = |frames: &[String]| -> Vec<Edge> {
            frames
                .windows(2)
                .map(|w| match tree.statics.get(&w[0]) {
                    Some((_, pose)) => Edge::Static(*pose),
                    None => {
                        dynamic.push(DynamicEdge {
                            parent: w[1].clone(),
                            child: w[0].clone(),
                            buffer: VecDeque::new(),
                        });
                        Edge::Dynamic(dynamic.len() - 1)
                    }
                })
                .collect()
        };
        let sensor_side = edges(&up_sensor);
        let world_side = edges(&up_world);
        let mut frames: Vec<String> = up_world.clone();
        frames.extend(up_sensor.iter().rev().skip(1).cloned());
        let reader = match (&dynamic_topic, dynamic.is_empty()) {
            (Some(name), false) => Some(TfReader::new(storage, name, use_record_time)),
            _ => None,
        };
        Ok(Self {
            path,
            frames,
            sensor_side,
            world_side,
            dynamic,
            stream_done: reader.is_none(),
            reader,
            latest_ns: None,
            last_query_ns: None,
            coverage: Coverage::default(),
        })
    }

    /// The chain for people: `world → base → tool0 → ft_sensor`.
    pub(crate) fn describe(&self) -> String {
        self.frames.join(" → ")
    }

    /// Reads `/tf` until every dynamic edge has a transform after `t_ns`, or
    /// the transforms are far enough past it (see the module docs).
    fn fill(&mut self, t_ns: i64) -> Result<(), BagError> {
        loop {
            let Some(reader) = self.reader.as_mut().filter(|_| !self.stream_done) else {
                return Ok(());
            };
            let ahead = self
                .dynamic
                .iter()
                .all(|e| e.buffer.back().is_some_and(|(t, _)| *t > t_ns));
            let far = self
                .latest_ns
                .is_some_and(|t| t > t_ns.saturating_add(MAX_GAP_NS + LOOKAHEAD_NS));
            if ahead || far {
                return Ok(());
            }
            let Some(transforms) = reader.next_message() else {
                self.stream_done = true;
                return Ok(());
            };
            for t in transforms? {
                let Some(k) = self.dynamic.iter().position(|e| e.child == t.child) else {
                    continue;
                };
                let edge = &mut self.dynamic[k];
                if edge.parent != t.parent {
                    return Err(BagError::Options {
                        path: self.path.clone(),
                        reason: format!(
                            "{TF_TOPIC}: frame {} changes parent from {} to {} at t = {} s; ftloc follows one chain: \
                             record one parent per frame",
                            t.child,
                            edge.parent,
                            t.parent,
                            nanos_to_secs(t.time_ns)
                        ),
                    });
                }
                if let Some(q) = self.last_query_ns
                    && t.time_ns <= q
                {
                    return Err(BagError::Options {
                        path: self.path.clone(),
                        reason: format!(
                            "{TF_TOPIC}: the transform of {} stamped {} s was recorded after transforms stamped more than \
                             {} s later: too far out of order to interpolate; pass --use-record-time to time /tf by the \
                             recording",
                            t.child,
                            nanos_to_secs(t.time_ns),
                            (MAX_GAP_NS + LOOKAHEAD_NS) as f64 / 1e9
                        ),
                    });
                }
                let at = edge.buffer.partition_point(|(time, _)| *time <= t.time_ns);
                edge.buffer.insert(at, (t.time_ns, t.pose));
                self.coverage.first_ns = Some(self.coverage.first_ns.map_or(t.time_ns, |f| f.min(t.time_ns)));
                self.latest_ns = Some(self.latest_ns.map_or(t.time_ns, |l| l.max(t.time_ns)));
                self.coverage.last_ns = self.latest_ns;
            }
        }
    }

    /// `world_from_sensor` at `t_ns`; calls must come with non-decreasing
    /// times. Counted in [`Self::coverage`].
    pub(crate) fn at(&mut self, t_ns: i64) -> Result<At<Isometry3<f64>>, BagError> {
        self.fill(t_ns)?;
        self.last_query_ns = Some(t_ns);
        let mut values = Vec::with_capacity(self.dynamic.len());
        let mut missing: Option<At<Isometry3<f64>>> = None;
        for edge in &mut self.dynamic {
            while edge.buffer.len() >= 2 && edge.buffer[1].0 <= t_ns {
                edge.buffer.pop_front();
            }
            let (prev, next) = match edge.buffer.front() {
                Some(&front) if front.0 <= t_ns => (Some(front), edge.buffer.get(1).copied()),
                front => (None, front.copied()),
            };
            let mut at = bracket(prev, next, t_ns, 0);
            if at == At::After && !self.stream_done {
                at = At::Gap; // the edge went quiet while /tf goes on
            }
            match at {
                At::Value(v) => values.push(v),
                other => {
                    missing = Some(match (missing, other) {
                        (Some(At::Before), _) | (_, At::Before) => At::Before,
                        (Some(At::Gap), _) | (_, At::Gap) => At::Gap,
                        _ => At::After,
                    })
                }
            }
        }
        let at = match missing {
            Some(m) => m,
            None => {
                let up = |edges: &[Edge]| {
                    edges.iter().fold(Isometry3::identity(), |acc, e| {
                        let parent_from_child = match e {
                            Edge::Static(p) => *p,
                            Edge::Dynamic(k) => values[*k],
                        };
                        parent_from_child * acc
                    })
                };
                let common_from_sensor = up(&self.sensor_side);
                let common_from_world = up(&self.world_side);
                At::Value(common_from_world.inverse() * common_from_sensor)
            }
        };
        self.coverage.count(&at);
        Ok(at)
    }
}

/// The error for a frame with two parents.
fn two_parents(path: &std::path::Path, topic: &str, child: &str, parent: &str, other: &str) -> BagError {
    BagError::Options {
        path: path.to_path_buf(),
        reason: format!(
            "{topic}: frame {child} has two parents, {parent} and {other}; tf frames form a tree, so ftloc \
             cannot tell which chain is meant: record one parent per frame"
        ),
    }
}
