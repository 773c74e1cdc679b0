//! `ftloc ros2`: a live ROS 2 node over DDS, with no ROS installation.
//!
//! Subscribes to a `geometry_msgs/msg/WrenchStamped` topic (sensor-data
//! QoS: best effort, keep last), runs the streaming pipeline of `ftloc
//! live` ([`crate::stream`]) on `header.stamp`, and publishes each contact
//! as it ends on `/ftloc/contact` (`PointStamped`), `/ftloc/contact_pose`
//! (`PoseWithCovarianceStamped`) and `/ftloc/markers` (`MarkerArray`, the
//! markers of `ftloc locate --out contacts.mcap`), and the running estimate
//! of an open contact, rate-limited, on `/ftloc/running/contact_pose`.
//! With `--format jsonl` stdout has one JSON line per contact and the
//! summary line at the end, as `ftloc live` prints them. See docs/ros2.md.
//!
//! The DDS stack (`ros2-client` + `rustdds`) is behind the cargo feature
//! `ros2-live`; without it the command exits 2 and says how to build it.

pub mod discovery;
#[cfg(feature = "ros2-live")]
mod join;
#[cfg(feature = "ros2-live")]
mod node;
#[cfg(feature = "ros2-live")]
mod tf_live;
#[cfg(feature = "ros2-live")]
mod wire;

use anyhow::bail;

use crate::stream::{EstimatorArgs, LiveFormat};

/// The topic `force_torque_sensor_broadcaster` (ros2_control) publishes on.
#[cfg_attr(not(feature = "ros2-live"), allow(dead_code))]
pub const DEFAULT_WRENCH_TOPIC: &str = "/force_torque_sensor_broadcaster/wrench";

/// Arguments of `ftloc ros2`.
#[derive(Debug, clap::Args)]
pub struct Ros2Args {
    /// The geometry_msgs/msg/WrenchStamped topic. Default:
    /// /force_torque_sensor_broadcaster/wrench, or, while that has no
    /// publisher, the one WrenchStamped topic discovered when there is exactly one.
    #[arg(long, value_name = "NAME")]
    pub topic: Option<String>,
    /// Keep the DDS participant on 127.0.0.1 (discovery and data on the loopback only).
    #[arg(long)]
    pub localhost_only: bool,
    /// Stop after this many seconds (default: until Ctrl-C).
    #[arg(long, value_name = "SECS", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Output format on stdout (default: view on a terminal, jsonl otherwise).
    #[arg(long, value_enum)]
    pub format: Option<LiveFormat>,
    /// Most running estimates per second on /ftloc/running/contact_pose while a contact lasts (0 = none).
    #[arg(long, value_name = "HZ", default_value_t = 10.0, allow_negative_numbers = true)]
    pub running_rate: f64,
    /// Depth of the wrench subscription's queue (QoS keep last N): samples
    /// that arrive while N are waiting are lost (and counted).
    #[arg(long, value_name = "N", default_value_t = 2000)]
    pub queue_depth: usize,
    /// The tool's payload JSON (`ftloc calibrate`): its biases, gravity and,
    /// with --imu-topic, --pose-topic or --world-frame, its inertia are removed
    /// from each wrench before the estimator (a moving robot).
    #[arg(long, value_name = "FILE")]
    pub payload: Option<std::path::PathBuf>,
    /// With --payload: the sensor_msgs/msg/Imu topic of an IMU at the sensor,
    /// in the sensor frame (accelerometer and gyro; its orientation is not used).
    #[arg(long, value_name = "NAME", requires = "payload")]
    pub imu_topic: Option<String>,
    /// With --payload: a geometry_msgs/msg/PoseStamped topic giving the sensor's
    /// pose in a world-fixed frame (world_from_sensor).
    #[arg(long, value_name = "NAME", requires = "payload", conflicts_with = "world_frame")]
    pub pose_topic: Option<String>,
    /// With --payload: the sensor pose from /tf and /tf_static, as the chain
    /// from this world-fixed frame to --sensor-frame.
    #[arg(long, value_name = "NAME", requires = "payload")]
    pub world_frame: Option<String>,
    /// The sensor's frame in /tf (default: the wrench messages' header.frame_id).
    #[arg(long, value_name = "NAME", requires = "world_frame")]
    pub sensor_frame: Option<String>,
    /// The node's name (in the root namespace).
    #[arg(long, value_name = "NAME", default_value = "ftloc")]
    pub node_name: String,
    /// The estimator settings.
    #[command(flatten)]
    pub estimator: EstimatorArgs,
}

/// Runs the command.
pub fn run(args: Ros2Args) -> anyhow::Result<()> {
    validate(&args)?;
    let settings = discovery::Settings::from_env(args.localhost_only, |k| std::env::var(k).ok())?;
    run_node(args, settings)
}

#[cfg(feature = "ros2-live")]
fn run_node(args: Ros2Args, settings: discovery::Settings) -> anyhow::Result<()> {
    node::run(args, settings)
}

#[cfg(not(feature = "ros2-live"))]
fn run_node(_args: Ros2Args, _settings: discovery::Settings) -> anyhow::Result<()> {
    bail!(
        "ftloc ros2: this ftloc was built without the live ROS 2 node (cargo feature `ros2-live`); \
         build it with `cargo install --path crates/ftloc-cli --locked --features ros2-live` \
         (or `cargo build --release --features ros2-live`)"
    )
}

fn validate(args: &Ros2Args) -> anyhow::Result<()> {
    let positive = |name: &str, v: f64| -> anyhow::Result<()> {
        if !(v.is_finite() && v > 0.0) {
            bail!("{name} {v} must be a finite number > 0");
        }
        Ok(())
    };
    if let Some(d) = args.duration {
        positive("--duration", d)?;
    }
    positive("--warmup", args.estimator.warmup)?;
    if !(args.running_rate.is_finite() && args.running_rate >= 0.0) {
        bail!(
            "--running-rate {} must be >= 0 (0 = no running estimate)",
            args.running_rate
        );
    }
    if args.queue_depth == 0 || args.queue_depth > 1_000_000 {
        bail!("--queue-depth {} must be in 1..=1000000", args.queue_depth);
    }
    for topic in [&args.topic, &args.imu_topic, &args.pose_topic].into_iter().flatten() {
        discovery::check_topic_name(topic)?;
    }
    if args.payload.is_some() && args.imu_topic.is_none() && args.pose_topic.is_none() && args.world_frame.is_none() {
        bail!(
            "--payload needs the sensor's motion to remove the tool's gravity and inertia: give --imu-topic NAME \
             (sensor_msgs/msg/Imu), --pose-topic NAME (geometry_msgs/msg/PoseStamped) or --world-frame NAME \
             (the chain in /tf); on a still robot the baseline already removes the payload: drop --payload"
        );
    }
    for (flag, frame) in [
        ("--world-frame", &args.world_frame),
        ("--sensor-frame", &args.sensor_frame),
    ] {
        if frame.as_deref().is_some_and(|f| f.trim_start_matches('/').is_empty()) {
            bail!("{flag} needs a frame name (e.g. --world-frame world --sensor-frame ft_sensor)");
        }
    }
    if let (Some(w), Some(s)) = (&args.world_frame, &args.sensor_frame)
        && w.trim_start_matches('/') == s.trim_start_matches('/')
    {
        bail!(
            "--world-frame and --sensor-frame are both {w}; give the world-fixed frame and the force/torque sensor's frame"
        );
    }
    discovery::check_node_name(&args.node_name)?;
    Ok(())
}
