//! The DDS side of `ftloc ros2` (cargo feature `ros2-live`): the
//! participant, the wrench subscription, the four publishers and the loop
//! that feeds the shared streaming pipeline.

use std::collections::{HashMap, VecDeque};
use std::net::Ipv4Addr;
use std::time::{Duration, Instant};

use anyhow::anyhow;
use ftloc_core::sample::ImuReading;
use ftloc_core::{Sample, Wrench};
use ftloc_io::bag::msgs::{Time, encode_marker_array, encode_point_stamped, encode_point_with_covariance};
use ftloc_io::bag::tf::{TF_STATIC_TOPIC, TF_TOPIC};
use ftloc_io::bag::tf_tree::frame_name;
use ftloc_io::bag::track::MAX_GAP_NS;
use ftloc_io::bag::{BASELINE_SAMPLES, contact_markers, unit_quaternion};
use ftloc_io::contact_json::ContactJson;
use nalgebra::{Isometry3, Translation3, Vector3};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::dds::rustdds::mio1::{Events, Interest, Poll, Token};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, Gid, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription,
};
use serde_json::json;

use super::discovery::{Settings, ros_topic_of_dds};
use super::join::{LOOKAHEAD_NS, LiveTrack, MotionJoin, PoseSource};
use super::tf_live::TfBuffer;
use super::wire::{EncodedCdr, ImuMsg, PoseStampedMsg, QuaternionMsg, TfMessageMsg, Vector3Msg, WrenchStampedMsg};
use super::{DEFAULT_WRENCH_TOPIC, Ros2Args};
use crate::exit::RuntimeFailure;
use crate::stream::{LiveFormat, Output, Pipeline, Sink, ViewState};

/// The topics ftloc publishes.
pub struct Topics;

impl Topics {
    /// Each contact's point.
    pub const CONTACT: &'static str = "/ftloc/contact";
    /// Each contact's point with its covariance.
    pub const CONTACT_POSE: &'static str = "/ftloc/contact_pose";
    /// Each contact's markers.
    pub const MARKERS: &'static str = "/ftloc/markers";
    /// The running estimate of the open contact.
    pub const RUNNING_POSE: &'static str = "/ftloc/running/contact_pose";
}

/// The DDS type name of `geometry_msgs/msg/WrenchStamped`.
const WRENCH_DDS_TYPE: &str = "geometry_msgs::msg::dds_::WrenchStamped_";

/// Samples kept for the markers' sample lines (the tail of a longer
/// contact is drawn): 9.4 s at 7 kHz, 65 s at 1 kHz, 3.7 MB.
const RING_CAPACITY: usize = 1 << 16;

/// How often the loop wakes without data (Ctrl-C, --duration, topic pick).
const POLL_INTERVAL: Duration = Duration::from_millis(20);

/// How often the topic pick looks at the discovered topics.
const DISCOVERY_INTERVAL: Duration = Duration::from_millis(250);

/// Depth of the publishers' history (transient local: late subscribers get
/// the last contacts).
const PUBLISH_DEPTH: usize = 100;

fn runtime(what: &str, e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!(RuntimeFailure(format!("{what}: {e}")))
}

/// Sensor-data QoS: best effort, volatile, keep last `depth`.
fn sensor_qos(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// A subscription to `topic` of the ROS 2 type `package/msg/type_name`.
fn subscribe_to<M: serde::de::DeserializeOwned + 'static>(
    node: &mut Node,
    topic: &str,
    (package, type_name): (&str, &str),
    qos: &QosProfile,
) -> anyhow::Result<Subscription<M>> {
    let name = Name::parse(topic).map_err(|e| anyhow!("topic {topic:?}: {e}"))?;
    let dds_topic = node
        .create_topic(&name, MessageTypeName::new(package, type_name), qos)
        .map_err(|e| runtime(&format!("cannot create the DDS topic {topic}"), e))?;
    node.create_subscription::<M>(&dds_topic, None)
        .map_err(|e| runtime(&format!("cannot subscribe to {topic}"), e))
}

fn subscribe(node: &mut Node, topic: &str, depth: usize) -> anyhow::Result<Subscription<WrenchStampedMsg>> {
    subscribe_to(node, topic, ("geometry_msgs", "WrenchStamped"), &sensor_qos(depth))
}

fn publisher(node: &mut Node, topic: &str, package: &str, type_name: &str) -> anyhow::Result<Publisher<EncodedCdr>> {
    let name = Name::parse(topic).map_err(|e| anyhow!("{topic}: {e}"))?;
    let qos = QosProfile::publisher_default()
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: PUBLISH_DEPTH });
    let dds_topic = node
        .create_topic(&name, MessageTypeName::new(package, type_name), &qos)
        .map_err(|e| runtime(&format!("cannot create the DDS topic {topic}"), e))?;
    node.create_publisher::<EncodedCdr>(&dds_topic, None)
        .map_err(|e| runtime(&format!("cannot publish on {topic}"), e))
}

/// The four publishers.
struct Publishers {
    contact: Publisher<EncodedCdr>,
    pose: Publisher<EncodedCdr>,
    markers: Publisher<EncodedCdr>,
    running: Publisher<EncodedCdr>,
}

impl Publishers {
    fn new(node: &mut Node) -> anyhow::Result<Self> {
        Ok(Self {
            contact: publisher(node, Topics::CONTACT, "geometry_msgs", "PointStamped")?,
            pose: publisher(node, Topics::CONTACT_POSE, "geometry_msgs", "PoseWithCovarianceStamped")?,
            markers: publisher(node, Topics::MARKERS, "visualization_msgs", "MarkerArray")?,
            running: publisher(node, Topics::RUNNING_POSE, "geometry_msgs", "PoseWithCovarianceStamped")?,
        })
    }
}

/// The pipeline's results to stdout and to the ftloc topics.
struct RosSink {
    out: Output,
    publishers: Publishers,
    /// `header.frame_id` of the latest wrench message.
    frame_id: String,
    /// `header.stamp` (ns) of the first sample: pipeline time 0.
    first_ns: i64,
    /// The latest samples, for the markers' sample lines.
    ring: VecDeque<Sample>,
    running_period: Option<Duration>,
    last_running: Option<Instant>,
    /// When the sample being processed arrived (taken from the reader).
    arrived: Instant,
    published: u64,
    running_published: u64,
    publish_errors: u64,
    /// From the arrival of the sample that closed a contact to its messages
    /// being handed to DDS (s): count, sum, max.
    close_latency: (u64, f64, f64),
}

impl RosSink {
    fn stamp(&self, t_secs: f64) -> Time {
        let ns = self.first_ns.saturating_add((t_secs * 1e9).round() as i64);
        Time::from_nanos(ns).unwrap_or_default()
    }

    fn send(&mut self, which: Which, message: Vec<u8>) {
        let publisher = match which {
            Which::Contact => &self.publishers.contact,
            Which::Pose => &self.publishers.pose,
            Which::Markers => &self.publishers.markers,
            Which::Running => &self.publishers.running,
        };
        if let Err(e) = publisher.publish(EncodedCdr::new(message)) {
            self.publish_errors += 1;
            if self.publish_errors == 1 {
                crate::output::warn(&format!(
                    "cannot publish a message ({e}); counting such failures in the summary"
                ));
            }
        }
    }

    fn push_ring(&mut self, sample: Sample) {
        if self.ring.len() == RING_CAPACITY {
            self.ring.pop_front();
        }
        self.ring.push_back(sample);
    }

    fn markers(&self, index: u64, json: &ContactJson, stamp: Time) -> Vec<u8> {
        let start = self.ring.partition_point(|s| s.time_secs < json.t_start);
        let before: Vec<Wrench> = self
            .ring
            .range(start.saturating_sub(BASELINE_SAMPLES)..start)
            .map(|s| s.wrench)
            .collect();
        let event = self.ring.range(start..).take_while(|s| s.time_secs <= json.t_end);
        let index = usize::try_from(index).unwrap_or(usize::MAX);
        let markers = contact_markers(index, json, &before, event, stamp, &self.frame_id);
        encode_marker_array(EncodedCdr::writer(), &markers)
    }
}

#[derive(Clone, Copy)]
enum Which {
    Contact,
    Pose,
    Markers,
    Running,
}

impl Sink for RosSink {
    fn contact(&mut self, json: &ContactJson, view: &ViewState) -> anyhow::Result<()> {
        let stamp = self.stamp(json.t_end);
        if let Some(point) = json.point {
            let message = encode_point_stamped(EncodedCdr::writer(), stamp, &self.frame_id, point);
            self.send(Which::Contact, message);
            if let Some(covariance) = json.covariance {
                let message =
                    encode_point_with_covariance(EncodedCdr::writer(), stamp, &self.frame_id, point, covariance);
                self.send(Which::Pose, message);
            }
        }
        let message = self.markers(view.contacts, json, stamp);
        self.send(Which::Markers, message);
        self.published += 1;
        let latency = self.arrived.elapsed().as_secs_f64();
        let (n, sum, max) = self.close_latency;
        self.close_latency = (n + 1, sum + latency, max.max(latency));
        self.out.contact(json, view)
    }

    fn tick(&mut self, view: &ViewState) -> anyhow::Result<()> {
        if let (Some(period), true, Some(point), Some(covariance)) = (
            self.running_period,
            view.in_contact,
            view.running_point,
            view.running_covariance,
        ) && self.last_running.is_none_or(|t| t.elapsed() >= period)
            && point.iter().chain(covariance.iter()).all(|v| v.is_finite())
        {
            self.last_running = Some(Instant::now());
            let covariance: [[f64; 3]; 3] = covariance.transpose().into();
            let message = encode_point_with_covariance(
                EncodedCdr::writer(),
                self.stamp(view.t),
                &self.frame_id,
                point.into(),
                covariance,
            );
            self.send(Which::Running, message);
            self.running_published += 1;
        }
        self.out.tick(view)
    }
}

/// Sequence checks per publisher (`K`: the publisher's id).
struct Counters<K> {
    received: u64,
    lost: u64,
    out_of_order: u64,
    duplicates: u64,
    malformed: u64,
    read_errors: u64,
    publishers: HashMap<K, i64>,
}

impl<K: std::hash::Hash + Eq + Copy> Counters<K> {
    fn new() -> Self {
        Self {
            received: 0,
            lost: 0,
            out_of_order: 0,
            duplicates: 0,
            malformed: 0,
            read_errors: 0,
            publishers: HashMap::new(),
        }
    }

    /// Counts a message by its writer's sequence number; false when it
    /// repeats or precedes one already seen (then it is dropped).
    fn sequence(&mut self, publisher: K, sequence: i64) -> bool {
        match self.publishers.insert(publisher, sequence) {
            None => true,
            Some(last) if sequence > last => {
                self.lost += u64::try_from(sequence - last - 1).unwrap_or(0);
                true
            }
            Some(last) => {
                self.publishers.insert(publisher, last);
                if sequence == last {
                    self.duplicates += 1;
                } else {
                    self.out_of_order += 1;
                }
                false
            }
        }
    }
}

/// Picks the wrench topic while none is given and no sample has arrived:
/// the default while it has a publisher, else the one WrenchStamped topic
/// that has publishers, when there is exactly one.
fn pick_topic(context: &Context, current: &str) -> Option<String> {
    let topics: Vec<String> = context
        .domain_participant()
        .discovered_writers()
        .into_iter()
        .map(|w| w.publication_topic_data)
        .filter(|p| p.type_name == WRENCH_DDS_TYPE)
        .filter_map(|p| ros_topic_of_dds(&p.topic_name))
        .collect();
    if topics.iter().any(|t| t == DEFAULT_WRENCH_TOPIC) {
        return (current != DEFAULT_WRENCH_TOPIC).then(|| DEFAULT_WRENCH_TOPIC.to_string());
    }
    let mut unique = topics;
    unique.sort();
    unique.dedup();
    match unique.as_slice() {
        [only] if only != current => Some(only.clone()),
        _ => None,
    }
}

/// The motion subscriptions (with `--payload`) and what they fed the join.
struct MotionInputs {
    imu: Option<(String, Subscription<ImuMsg>)>,
    pose: Option<(String, Subscription<PoseStampedMsg>)>,
    tf: Option<[Subscription<TfMessageMsg>; 2]>,
    /// Motion messages with a non-finite value or a quaternion far from unit norm.
    malformed: u64,
    read_errors: u64,
    /// The IMU's frame_id when it differs from the wrench frame (warned once).
    imu_frame_warned: bool,
    /// Whether a sample went on without its motion (warned once).
    without_warned: bool,
}

/// Depth of the /tf subscriptions (a robot_state_publisher sends one
/// message per joint group per cycle).
const TF_DEPTH: usize = 1000;

impl MotionInputs {
    fn new(node: &mut Node, args: &Ros2Args) -> anyhow::Result<(Self, MotionJoin)> {
        let imu = match &args.imu_topic {
            Some(t) => Some((
                t.clone(),
                subscribe_to(node, t, ("sensor_msgs", "Imu"), &sensor_qos(args.queue_depth))?,
            )),
            None => None,
        };
        let pose = match &args.pose_topic {
            Some(t) => Some((
                t.clone(),
                subscribe_to(node, t, ("geometry_msgs", "PoseStamped"), &sensor_qos(args.queue_depth))?,
            )),
            None => None,
        };
        let tf = match &args.world_frame {
            Some(_) => {
                let dynamic_qos = sensor_qos(TF_DEPTH);
                // /tf_static is latched: reliable, transient local, so that the
                // transforms sent before ftloc joined arrive too.
                let static_qos = QosProfile::subscription_default()
                    .reliability_reliable(WhenFull::DEFAULT)
                    .durability(Durability::TransientLocal)
                    .history(History::KeepLast { depth: TF_DEPTH });
                Some([
                    subscribe_to(node, TF_TOPIC, ("tf2_msgs", "TFMessage"), &dynamic_qos)?,
                    subscribe_to(node, TF_STATIC_TOPIC, ("tf2_msgs", "TFMessage"), &static_qos)?,
                ])
            }
            None => None,
        };
        let pose_source = match (&args.pose_topic, &args.world_frame) {
            (Some(_), _) => Some(PoseSource::Topic(LiveTrack::default())),
            (None, Some(world)) => Some(PoseSource::Tf(Box::new(TfBuffer::new(
                world,
                args.sensor_frame.as_deref(),
            )))),
            (None, None) => None,
        };
        let join = MotionJoin::new(imu.as_ref().map(|_| LiveTrack::default()), pose_source);
        let inputs = Self {
            imu,
            pose,
            tf,
            malformed: 0,
            read_errors: 0,
            imu_frame_warned: false,
            without_warned: false,
        };
        Ok((inputs, join))
    }

    fn register(&mut self, poll: &Poll) -> anyhow::Result<()> {
        let registry = poll.registry();
        let fail = |e| runtime("cannot poll a motion subscription", e);
        if let Some((_, s)) = &mut self.imu {
            registry.register(s, Token(2), Interest::READABLE).map_err(fail)?;
        }
        if let Some((_, s)) = &mut self.pose {
            registry.register(s, Token(3), Interest::READABLE).map_err(fail)?;
        }
        if let Some([a, b]) = &mut self.tf {
            registry.register(a, Token(4), Interest::READABLE).map_err(fail)?;
            registry.register(b, Token(5), Interest::READABLE).map_err(fail)?;
        }
        Ok(())
    }

    /// Everything waiting on the motion topics, into the join.
    fn take(&mut self, join: &mut MotionJoin, wrench_frame: &str) {
        let Self {
            imu,
            pose,
            tf,
            malformed,
            read_errors,
            imu_frame_warned,
            ..
        } = self;
        if let (Some((topic, s)), Some(track)) = (imu.as_ref(), join.imu.as_mut()) {
            drain(s, read_errors, malformed, |m| {
                let reading = ImuReading {
                    specific_force_in_sensor: Vector3::from(m.linear_acceleration.to_array()),
                    angular_velocity_in_sensor: Vector3::from(m.angular_velocity.to_array()),
                };
                let finite = reading
                    .specific_force_in_sensor
                    .iter()
                    .chain(reading.angular_velocity_in_sensor.iter())
                    .all(|v| v.is_finite());
                if !finite {
                    return 1;
                }
                if !*imu_frame_warned
                    && !wrench_frame.is_empty()
                    && frame_name(&m.header.frame_id) != frame_name(wrench_frame)
                {
                    *imu_frame_warned = true;
                    crate::output::warn(&format!(
                        "{topic} is in frame {:?}, the wrenches in {wrench_frame:?}: ftloc takes \
                         the IMU's readings as the sensor frame's at the sensor origin (mount it there, or \
                         republish them in the sensor frame)",
                        m.header.frame_id
                    ));
                }
                track.push(m.header.stamp.to_nanos(), reading);
                0
            });
        }
        if let (Some((_, s)), Some(PoseSource::Topic(track))) = (pose.as_ref(), join.pose.as_mut()) {
            drain(s, read_errors, malformed, |m| {
                match isometry(m.pose.position, m.pose.orientation) {
                    Some(pose) => {
                        track.push(m.header.stamp.to_nanos(), pose);
                        0
                    }
                    None => 1,
                }
            });
        }
        if let (Some(subs), Some(PoseSource::Tf(buffer))) = (tf.as_ref(), join.pose.as_mut()) {
            if !wrench_frame.is_empty() {
                buffer.set_sensor_frame(wrench_frame);
            }
            for (s, fixed) in subs.iter().zip([false, true]) {
                drain(s, read_errors, malformed, |m| {
                    let mut bad = 0;
                    for t in m.transforms {
                        match isometry(t.transform.translation, t.transform.rotation) {
                            Some(pose) => buffer.push(
                                &t.header.frame_id,
                                &t.child_frame_id,
                                t.header.stamp.to_nanos(),
                                pose,
                                fixed,
                            ),
                            None => bad += 1,
                        }
                    }
                    bad
                });
            }
        }
    }

    /// Warns once when a sample went on without its motion.
    fn warn_without(&mut self, join: &MotionJoin) {
        if self.without_warned || join.without_imu + join.without_pose == 0 {
            return;
        }
        self.without_warned = true;
        let what = match (&join.pose, join.without_pose > 0) {
            (Some(PoseSource::Tf(tf)), true) => format!("no pose from /tf ({})", tf.describe()),
            (Some(_), true) => format!("no pose on {}", self.pose.as_ref().map_or("", |(t, _)| t.as_str())),
            _ => format!(
                "no IMU reading on {}",
                self.imu.as_ref().map_or("", |(t, _)| t.as_str())
            ),
        };
        crate::output::warn(&format!(
            "a wrench sample had {what} at its stamp (before the first message, in a gap of more \
             than {} s, or more than {} s behind): such samples are skipped, not compensated with a guess \
             (counted in the summary's motion.without_*)",
            MAX_GAP_NS as f64 / 1e9,
            LOOKAHEAD_NS as f64 / 1e9
        ));
    }

    /// The summary's `motion` object.
    fn summary(&self, join: &MotionJoin, uncompensated: u64) -> serde_json::Value {
        let (tf_received, tf_refused, chain) = match &join.pose {
            Some(PoseSource::Tf(tf)) => (Some(tf.received), Some(tf.refused), Some(tf.describe())),
            _ => (None, None, None),
        };
        let pose_track = match &join.pose {
            Some(PoseSource::Topic(t)) => Some(t),
            _ => None,
        };
        json!({
            "imu_topic": self.imu.as_ref().map(|(t, _)| t),
            "imu_received": join.imu.as_ref().map(|t| t.received),
            "imu_out_of_order": join.imu.as_ref().map(|t| t.out_of_order),
            "pose_topic": self.pose.as_ref().map(|(t, _)| t),
            "pose_received": pose_track.map(|t| t.received),
            "pose_out_of_order": pose_track.map(|t| t.out_of_order),
            "tf_received": tf_received,
            "tf_refused": tf_refused,
            "tf_chain": chain,
            "malformed": self.malformed,
            "without_imu": join.without_imu,
            "without_pose": join.without_pose,
            "uncompensated": uncompensated,
        })
    }
}

/// Takes every message waiting on a motion subscription, handing each to
/// `each`, which returns how many of its values were malformed. A message
/// that cannot be read counts in `errors` (the first is warned about) and in
/// `malformed`.
fn drain<M: serde::de::DeserializeOwned + 'static>(
    subscription: &Subscription<M>,
    errors: &mut u64,
    malformed: &mut u64,
    mut each: impl FnMut(M) -> u64,
) {
    loop {
        match subscription.take() {
            Ok(Some((message, _))) => *malformed += each(message),
            Ok(None) => return,
            Err(e) => {
                *errors += 1;
                *malformed += 1;
                if *errors == 1 {
                    crate::output::warn(&format!(
                        "a motion message could not be read ({e}); counted as malformed"
                    ));
                }
            }
        }
    }
}

/// A pose from a position and a ROS quaternion (`None`: non-finite, or a
/// quaternion far from unit norm).
fn isometry(position: Vector3Msg, q: QuaternionMsg) -> Option<Isometry3<f64>> {
    let p = Vector3::from(position.to_array());
    let rotation = unit_quaternion([q.x, q.y, q.z, q.w]).ok()?;
    p.iter()
        .all(|v| v.is_finite())
        .then(|| Isometry3::from_parts(Translation3::from(p), rotation))
}

/// Runs the node until `--duration`, Ctrl-C or SIGTERM.
pub fn run(args: Ros2Args, settings: Settings) -> anyhow::Result<()> {
    for w in &settings.warnings {
        crate::output::warn(w);
    }
    let format = args
        .format
        .unwrap_or(if std::io::IsTerminal::is_terminal(&std::io::stdout()) {
            LiveFormat::View
        } else {
            LiveFormat::Jsonl
        });
    let mut pipeline = Pipeline::new(&args.estimator, (1e-9, 1e-12))?;
    if let Some(path) = &args.payload {
        let payload = ftloc_io::payload_json::read_payload(path)?;
        if payload.inertia_kgm2.is_none() {
            crate::output::warn(&format!(
                "{} has no inertia_kgm2, so the tool's rotational terms (I α + ω × I ω) stay in the \
                 data; calibrate them from free motion with `ftloc calibrate`",
                path.display()
            ));
        }
        pipeline = pipeline.with_payload(payload)?;
    }
    let mut builder = DomainParticipantBuilder::new(settings.domain_id);
    if settings.localhost_only {
        builder = builder.with_only_networks([Ipv4Addr::LOCALHOST]);
    }
    let participant = builder.build().map_err(|e| {
        runtime(
            &format!("cannot start the DDS participant in domain {}", settings.domain_id),
            e,
        )
    })?;
    let context = Context::from_domain_participant(participant).map_err(|e| runtime("cannot start ROS 2", e))?;
    let node_name =
        NodeName::new("/", &args.node_name).map_err(|e| anyhow!("--node-name {:?}: {e}", args.node_name))?;
    let mut node = context
        .new_node(node_name, NodeOptions::new().enable_rosout(false))
        .map_err(|e| runtime("cannot create the node", e))?;
    let publishers = Publishers::new(&mut node)?;
    let mut topic = args.topic.clone().unwrap_or_else(|| DEFAULT_WRENCH_TOPIC.to_string());
    let mut subscription = subscribe(&mut node, &topic, args.queue_depth)?;
    let (mut motion, mut join) = MotionInputs::new(&mut node, &args)?;
    let mut poll = Poll::new().map_err(|e| runtime("cannot poll", e))?;
    const WRENCH: Token = Token(1);
    poll.registry()
        .register(&mut subscription, WRENCH, Interest::READABLE)
        .map_err(|e| runtime("cannot poll the subscription", e))?;
    motion.register(&poll)?;
    let mut events = Events::with_capacity(16);

    let mut sink = RosSink {
        out: Output::new(format),
        publishers,
        frame_id: String::new(),
        first_ns: 0,
        ring: VecDeque::with_capacity(RING_CAPACITY),
        running_period: (args.running_rate > 0.0).then(|| Duration::from_secs_f64(1.0 / args.running_rate)),
        last_running: None,
        arrived: Instant::now(),
        published: 0,
        running_published: 0,
        publish_errors: 0,
        close_latency: (0, 0.0, 0.0),
    };
    let mut counters: Counters<Gid> = Counters::new();
    let mut first_ns: Option<i64> = None;
    let mut last_ns = i64::MIN;
    let mut frame_changes = 0u64;
    let started = Instant::now();
    let stop_at = args.duration.map(Duration::from_secs_f64);
    let mut last_discovery = Instant::now();
    let mut first_arrival: Option<Instant> = None;
    let mut stopped = "duration";
    crate::interrupt::install();
    eprintln!(
        "ftloc: ros2: node /{} in domain {} ({}), listening on {topic}",
        args.node_name, settings.domain_id, settings.range
    );
    loop {
        if crate::interrupt::requested() {
            stopped = "interrupted";
            break;
        }
        let remaining = match stop_at {
            Some(d) => match d.checked_sub(started.elapsed()) {
                Some(r) if !r.is_zero() => r.min(POLL_INTERVAL),
                _ => break,
            },
            None => POLL_INTERVAL,
        };
        if let Err(e) = poll.poll(&mut events, Some(remaining))
            && e.kind() != std::io::ErrorKind::Interrupted
        {
            return Err(runtime("polling the DDS subscription failed", e));
        }
        sink.arrived = Instant::now();
        // Edge-triggered: take everything that is there (also on a timeout,
        // which costs one empty take). The motion first: it may settle
        // samples already waiting.
        motion.take(&mut join, &sink.frame_id);
        loop {
            let (message, info) = match subscription.take() {
                Ok(Some(m)) => m,
                Ok(None) => break,
                Err(e) => {
                    counters.read_errors += 1;
                    if counters.read_errors == 1 {
                        crate::output::warn(&format!(
                            "a wrench message could not be read ({e}); counted as malformed"
                        ));
                    }
                    counters.malformed += 1;
                    continue;
                }
            };
            counters.received += 1;
            sink.arrived = Instant::now();
            first_arrival.get_or_insert(sink.arrived);
            if !counters.sequence(info.publisher_gid(), info.sequence_number()) {
                continue;
            }
            let force = Vector3::from(message.wrench.force.to_array());
            let torque = Vector3::from(message.wrench.torque.to_array());
            if !force.iter().chain(torque.iter()).all(|v| v.is_finite()) {
                counters.malformed += 1;
                continue;
            }
            let ns = message.header.stamp.to_nanos();
            if ns <= last_ns {
                // Stamps must increase (several publishers on one topic, a clock step back).
                counters.out_of_order += 1;
                continue;
            }
            last_ns = ns;
            let t0 = *first_ns.get_or_insert(ns);
            sink.first_ns = t0;
            if sink.frame_id != message.header.frame_id {
                if !sink.frame_id.is_empty() {
                    frame_changes += 1;
                }
                sink.frame_id = message.header.frame_id;
            }
            join.push(ns, Sample::new((ns - t0) as f64 / 1e9, Wrench::new(force, torque)));
            if join.waiting() > 1 {
                // A motion message may have come in meanwhile.
                motion.take(&mut join, &sink.frame_id);
            }
            feed(&mut join, false, &mut pipeline, &mut sink)?;
        }
        feed(&mut join, false, &mut pipeline, &mut sink)?;
        motion.warn_without(&join);
        if args.topic.is_none() && counters.received == 0 && last_discovery.elapsed() >= DISCOVERY_INTERVAL {
            last_discovery = Instant::now();
            if let Some(found) = pick_topic(&context, &topic) {
                eprintln!("ftloc: ros2: {topic} has no publisher; listening on {found}, the WrenchStamped topic found");
                let _ = poll.registry().deregister(&mut subscription);
                subscription = subscribe(&mut node, &found, args.queue_depth)?;
                poll.registry()
                    .register(&mut subscription, WRENCH, Interest::READABLE)
                    .map_err(|e| runtime("cannot poll the subscription", e))?;
                topic = found;
            }
        }
    }
    // The motion that came meanwhile, then every waiting sample; contacts
    // still open are closed now, not by a message.
    sink.arrived = Instant::now();
    motion.take(&mut join, &sink.frame_id);
    feed(&mut join, true, &mut pipeline, &mut sink)?;
    motion.warn_without(&join);
    pipeline.finish(&mut sink)?;
    let elapsed = started.elapsed().as_secs_f64();
    let streaming_secs = first_arrival.map_or(0.0, |t| t.elapsed().as_secs_f64());
    let (n, sum, max) = sink.close_latency;
    let motion_summary = (args.payload.is_some()).then(|| motion.summary(&join, pipeline.uncompensated()));
    sink.out.summary(pipeline.with_warnings(json!({
        "received": counters.received,
        "accepted": pipeline.samples,
        "lost": counters.lost,
        "out_of_order": counters.out_of_order,
        "duplicates": counters.duplicates,
        "malformed": counters.malformed,
        "publishers": counters.publishers.len(),
        "samples": pipeline.samples,
        "contacts": pipeline.contacts,
        "unsolved": pipeline.unsolved,
        "open_contact": pipeline.open_contact(),
        "published_contacts": sink.published,
        "published_running": sink.running_published,
        "publish_errors": sink.publish_errors,
        "close_to_publish_secs": {
            "mean": if n > 0 { Some(sum / n as f64) } else { None },
            "max": if n > 0 { Some(max) } else { None },
        },
        "frame_id": sink.frame_id,
        "frame_changes": frame_changes,
        "first_stamp_ns": first_ns,
        "elapsed_secs": elapsed,
        "samples_per_sec": pipeline.samples as f64 / streaming_secs.max(1e-9),
        "noise": pipeline.noise_json(),
        "payload": args.payload.as_ref().map(|p| p.display().to_string()),
        "motion": motion_summary,
        "stopped": stopped,
        "topic": topic,
        "domain_id": settings.domain_id,
        "discovery": settings.range,
        "source": format!("ros2://{topic}"),
    })))
}

/// The samples whose motion is settled, through the pipeline.
fn feed(join: &mut MotionJoin, flush: bool, pipeline: &mut Pipeline, sink: &mut RosSink) -> anyhow::Result<()> {
    while let Some((_, sample)) = join.pop(flush) {
        sink.push_ring(sample);
        pipeline.push(sample, 0, sink)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_numbers_count_loss_duplicates_and_reordering_per_publisher() {
        let mut c: Counters<u8> = Counters::new();
        assert!(c.sequence(1, 1));
        assert!(c.sequence(1, 2));
        assert!(c.sequence(1, 5)); // 3 and 4 lost
        assert!(!c.sequence(1, 5)); // a duplicate
        assert!(!c.sequence(1, 4)); // late: dropped, not un-lost
        assert!(c.sequence(2, 100)); // another publisher starts anywhere
        assert!(c.sequence(2, 101));
        assert!(c.sequence(1, 6));
        assert_eq!((c.lost, c.duplicates, c.out_of_order), (2, 1, 1));
        assert_eq!(c.publishers.len(), 2);
    }
}
