//! Motion from ROS 2 bags written by the independent `rosbags` library: an
//! IMU topic, a pose topic and the `/tf` chain of a known motion, each at
//! its own rate and stamps, interpolated to the wrench stamps within the
//! error bound of linear interpolation (slerp is exact for this motion);
//! samples outside a stream's span have no value, counted in a warning.

use crate::bag_support;
use crate::motion_support;

use std::path::{Path, PathBuf};

use bag_support::{make_bag, press_log, write_csv};
use ftloc_core::Sample;
use ftloc_io::bag::{self, BagError, BagOptions, MotionTopic};
use motion_support::{KnownMotion, imu_values, pose_values, secs, write_stream};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

const N: usize = 600;
const RATE_HZ: f64 = 1000.0;
/// Rounding allowance on top of the interpolation bounds (quaternion
/// renormalisation, the composition of the /tf chain).
const ROUNDING: f64 = 1e-9;

/// IMU: 200 Hz from 50.3 ms to 500.3 ms (so the wrenches before and after
/// have no reading).
const IMU_FIRST_NS: i64 = 50_300_000;
const IMU_STEP_NS: i64 = 5_000_000;
const IMU_COUNT: i64 = 91;
/// Pose: 100 Hz from 2.7 ms.
const POSE_FIRST_NS: i64 = 2_700_000;
const POSE_STEP_NS: i64 = 10_000_000;
const POSE_COUNT: i64 = 60;
/// /tf: 50 Hz over the whole log.
const TF_STEP_NS: i64 = 20_000_000;
const TF_COUNT: i64 = 31;

fn read_all(path: &Path, options: &BagOptions) -> (Vec<Sample>, Vec<String>) {
    let mut samples = bag::open(path, options).unwrap_or_else(|e| panic!("open {}: {e}", path.display()));
    let out = samples
        .by_ref()
        .collect::<Result<Vec<_>, _>>()
        .unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    (out, samples.warnings().iter().map(ToString::to_string).collect())
}

fn iso(p: [f64; 3], roll_pitch_yaw: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_euler_angles(roll_pitch_yaw[0], roll_pitch_yaw[1], roll_pitch_yaw[2]),
    )
}

/// The tf tree: map (root) → world (static), map → base (static), base →
/// tool (on /tf), tool → ft_sensor (static), base → camera (on /tf, not on
/// the chain). The chain world → ft_sensor goes up to map from both.
struct Tree {
    map_from_world: Isometry3<f64>,
    map_from_base: Isometry3<f64>,
    tool_from_sensor: Isometry3<f64>,
}

impl Tree {
    fn new() -> Self {
        Self {
            map_from_world: iso([1.0, -2.0, 0.1], [0.0, 0.0, 0.7]),
            map_from_base: iso([0.3, 0.2, 0.8], [0.1, -0.05, -0.4]),
            tool_from_sensor: iso([0.0, 0.02, 0.1], [0.0, 0.3, 0.2]),
        }
    }

    /// `base_from_tool` making `world_from_sensor` the known pose.
    fn base_from_tool(&self, world_from_sensor: &Isometry3<f64>) -> Isometry3<f64> {
        self.map_from_base.inverse() * self.map_from_world * world_from_sensor * self.tool_from_sensor.inverse()
    }
}

/// Writes the wrench log, the motion streams' CSVs and the bag with
/// `extra` arguments; returns the bag and the wrench samples.
fn motion_bag(dir: &Path, name: &str, extra: &[&str]) -> (PathBuf, Vec<Sample>) {
    let motion = KnownMotion::default();
    let samples = press_log(N, RATE_HZ, 11);
    let csv = dir.join(format!("{name}.csv"));
    write_csv(&csv, &samples, false);
    let imu = dir.join(format!("{name}-imu.csv"));
    write_stream(
        &imu,
        "t,ax,ay,az,wx,wy,wz",
        (0..IMU_COUNT).map(|i| {
            let ns = IMU_FIRST_NS + i * IMU_STEP_NS;
            (ns, imu_values(&motion.imu(secs(ns))))
        }),
    );
    let pose = dir.join(format!("{name}-pose.csv"));
    write_stream(
        &pose,
        "t,px,py,pz,qw,qx,qy,qz",
        (0..POSE_COUNT).map(|i| {
            let ns = POSE_FIRST_NS + i * POSE_STEP_NS;
            (ns, pose_values(&motion.pose(secs(ns))))
        }),
    );
    let tree = Tree::new();
    let tf = dir.join(format!("{name}-tf.csv"));
    let mut text = String::from("t,parent,child,px,py,pz,qw,qx,qy,qz\n");
    for i in 0..TF_COUNT {
        let ns = i * TF_STEP_NS;
        let t = secs(ns);
        let camera = iso([0.1 * t, 0.0, 0.5], [0.0, 0.0, t]);
        for (child, value) in [("tool", tree.base_from_tool(&motion.pose(t))), ("camera", camera)] {
            let v: Vec<String> = pose_values(&value).iter().map(|x| x.to_string()).collect();
            text.push_str(&format!(
                "{},base,{child},{}\n",
                motion_support::secs_text(ns),
                v.join(",")
            ));
        }
    }
    std::fs::write(&tf, text).unwrap();
    let tf_static = dir.join(format!("{name}-tf-static.csv"));
    let mut text = String::from("parent,child,px,py,pz,qw,qx,qy,qz\n");
    for (parent, child, value) in [
        ("map", "world", tree.map_from_world),
        ("/map", "base", tree.map_from_base),
        ("tool", "ft_sensor", tree.tool_from_sensor),
    ] {
        let v: Vec<String> = pose_values(&value).iter().map(|x| x.to_string()).collect();
        text.push_str(&format!("{parent},{child},{}\n", v.join(",")));
    }
    std::fs::write(&tf_static, text).unwrap();
    let out = dir.join(name);
    let mut args: Vec<String> = [
        "--storage",
        "mcap",
        "--imu-csv",
        imu.to_str().unwrap(),
        "--pose-csv",
        pose.to_str().unwrap(),
        "--tf-csv",
        tf.to_str().unwrap(),
        "--tf-static-csv",
        tf_static.to_str().unwrap(),
    ]
    .map(str::to_owned)
    .into();
    args.extend(extra.iter().map(|s| (*s).to_owned()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    make_bag(&csv, &out, &args);
    (out, samples)
}

/// Position and rotation errors of `got` against `truth`.
fn errors(got: &Isometry3<f64>, truth: &Isometry3<f64>) -> (f64, f64) {
    (
        (got.translation.vector - truth.translation.vector).norm(),
        got.rotation.angle_to(&truth.rotation),
    )
}

#[test]
fn imu_and_pose_topics_are_interpolated_within_their_bounds() {
    let dir = bag_support::temp_dir();
    let motion = KnownMotion::default();
    for (name, extra) in [("mcap", &[][..]), ("sqlite_be", &["--big-endian"][..])] {
        let (bag_path, wrenches) = motion_bag(dir.path(), name, extra);
        if name == "sqlite_be" {
            // the same streams through SQLite storage
            std::fs::remove_dir_all(&bag_path).unwrap();
            let csv = dir.path().join(format!("{name}.csv"));
            let mut args = vec!["--storage", "sqlite3", "--big-endian"];
            let imu = dir.path().join(format!("{name}-imu.csv"));
            let pose = dir.path().join(format!("{name}-pose.csv"));
            args.extend(["--imu-csv", imu.to_str().unwrap(), "--pose-csv", pose.to_str().unwrap()]);
            make_bag(&csv, &bag_path, &args);
        }
        // The bag's only Imu and PoseStamped topics are picked without flags.
        let (samples, warnings) = read_all(&bag_path, &BagOptions::default());
        assert_eq!(samples.len(), N);
        let imu_bound = motion.specific_force_bound(secs(IMU_STEP_NS)) + ROUNDING;
        let pose_bound = motion.position_bound_m(secs(POSE_STEP_NS)) + ROUNDING;
        let (mut worst_imu, mut worst_pose) = (0.0f64, 0.0f64);
        let imu_span = secs(IMU_FIRST_NS)..=secs(IMU_FIRST_NS + (IMU_COUNT - 1) * IMU_STEP_NS);
        let pose_span = secs(POSE_FIRST_NS)..=secs(POSE_FIRST_NS + (POSE_COUNT - 1) * POSE_STEP_NS);
        for (k, (s, w)) in samples.iter().zip(&wrenches).enumerate() {
            assert_eq!(s.time_secs, w.time_secs, "{name} sample {k}");
            assert_eq!(s.wrench, w.wrench, "{name} sample {k}");
            let t = s.time_secs;
            match s.imu {
                Some(imu) => {
                    assert!(imu_span.contains(&t), "{name}: an IMU value at {t} s, outside its span");
                    let truth = motion.imu(t);
                    let e = (imu.specific_force_in_sensor - truth.specific_force_in_sensor).norm();
                    assert!(e <= imu_bound, "{name} t {t}: specific force off by {e} > {imu_bound}");
                    let e = (imu.angular_velocity_in_sensor - truth.angular_velocity_in_sensor).norm();
                    assert!(e <= ROUNDING, "{name} t {t}: a constant angular velocity off by {e}");
                    worst_imu = worst_imu.max((imu.specific_force_in_sensor - truth.specific_force_in_sensor).norm());
                }
                None => assert!(!imu_span.contains(&t), "{name}: no IMU value at {t} s, inside its span"),
            }
            match (s.sensor_position_in_world, s.world_from_sensor) {
                (Some(p), Some(q)) => {
                    assert!(pose_span.contains(&t), "{name}: a pose at {t} s, outside its span");
                    let got = Isometry3::from_parts(Translation3::from(p), q);
                    let (ep, er) = errors(&got, &motion.pose(t));
                    assert!(ep <= pose_bound, "{name} t {t}: position off by {ep} > {pose_bound}");
                    assert!(
                        er <= 1e-12,
                        "{name} t {t}: slerp of a constant rotation off by {er} rad"
                    );
                    worst_pose = worst_pose.max(ep);
                }
                (None, None) => assert!(!pose_span.contains(&t), "{name}: no pose at {t} s, inside its span"),
                other => panic!("{name} t {t}: position and orientation come together: {other:?}"),
            }
        }
        // The bounds are not vacuous: the errors reach a good part of them
        // (nearest-neighbour values would be 50 times over).
        eprintln!(
            "{name}: worst specific force error {worst_imu:.3e} m/s2 (bound {imu_bound:.3e}), worst position error {worst_pose:.3e} m (bound {pose_bound:.3e})"
        );
        assert!(worst_imu > 0.2 * imu_bound, "{name}: {worst_imu} vs {imu_bound}");
        assert!(worst_pose > 0.2 * pose_bound, "{name}: {worst_pose} vs {pose_bound}");
        // The counts outside the spans, in the warnings.
        let before = wrenches.iter().filter(|w| w.time_secs < *imu_span.start()).count();
        let after = wrenches.iter().filter(|w| w.time_secs > *imu_span.end()).count();
        assert_eq!((before, after), (51, 99));
        let imu_warning = warnings
            .iter()
            .find(|w| w.contains("the IMU topic /imu"))
            .expect("an IMU warning");
        assert!(
            imu_warning.contains(&format!("{} of {N} samples are outside", before + after))
                && imu_warning.contains(&format!("{before} before its first message (t = 0.0503 s)"))
                && imu_warning.contains(&format!("{after} after its last (t = 0.5003 s)")),
            "{imu_warning}"
        );
        assert!(
            warnings.iter().any(|w| w.contains("the pose topic /tool_pose")),
            "{warnings:?}"
        );
        let b = bag::open(&bag_path, &BagOptions::default()).unwrap();
        assert_eq!(b.motion().name(), Some("imu+pose"));
        assert_eq!(b.imu_topic(), Some("/imu"));
        assert_eq!(b.pose_source().as_deref(), Some("the pose topic /tool_pose"));
    }
}

#[test]
fn the_tf_chain_gives_the_pose_within_its_bound() {
    let dir = bag_support::temp_dir();
    let motion = KnownMotion::default();
    let tree = Tree::new();
    let (bag_path, _) = motion_bag(dir.path(), "tf", &[]);
    let options = BagOptions {
        world_frame: Some("world".into()),
        sensor_frame: Some("ft_sensor".into()),
        ..BagOptions::default()
    };
    let (samples, warnings) = read_all(&bag_path, &options);
    assert!(
        warnings.iter().all(|w| !w.contains("/tf chain")),
        "all covered: {warnings:?}"
    );
    // The base → tool edge is interpolated on its own: its translation
    // bends with the rotation (lever |t_ts|), so |e''| ≤ A ω² + Ω² |t_ts|.
    let h = secs(TF_STEP_NS);
    let lever = tree.tool_from_sensor.translation.vector.norm();
    let bound = h * h / 8.0
        * (motion.amplitude_m * motion.omega_rad_per_s.powi(2) + motion.rate_rad_per_s.powi(2) * lever)
        + ROUNDING;
    let mut worst = 0.0f64;
    for s in &samples {
        let got = Isometry3::from_parts(
            Translation3::from(s.sensor_position_in_world.expect("a position from /tf")),
            s.world_from_sensor.expect("an orientation from /tf"),
        );
        let (ep, er) = errors(&got, &motion.pose(s.time_secs));
        assert!(ep <= bound, "t {}: position off by {ep} > {bound}", s.time_secs);
        assert!(er <= 1e-9, "t {}: rotation off by {er}", s.time_secs);
        worst = worst.max(ep);
    }
    eprintln!("/tf: worst position error {worst:.3e} m (bound {bound:.3e})");
    assert!(worst > 0.2 * bound, "{worst} vs {bound}");
    let b = bag::open(&bag_path, &options).unwrap();
    assert_eq!(
        b.pose_source().as_deref(),
        Some("the /tf chain world → map → base → tool → ft_sensor")
    );
    assert_eq!(b.motion().name(), Some("imu+pose"));

    // The sensor frame defaults to the wrench messages' frame id (ft_sensor).
    let default_sensor = BagOptions {
        world_frame: Some("world".into()),
        imu_topic: MotionTopic::Off,
        ..BagOptions::default()
    };
    let (same, _) = read_all(&bag_path, &default_sensor);
    assert_eq!(
        same.iter().map(|s| s.sensor_position_in_world).collect::<Vec<_>>(),
        samples.iter().map(|s| s.sensor_position_in_world).collect::<Vec<_>>()
    );
    assert!(same.iter().all(|s| s.imu.is_none()));

    // The chain the other way round is the inverse pose.
    let inverse = BagOptions {
        world_frame: Some("ft_sensor".into()),
        sensor_frame: Some("world".into()),
        ..BagOptions::default()
    };
    let (inv, _) = read_all(&bag_path, &inverse);
    for (a, b) in inv.iter().zip(&samples) {
        let pa = Isometry3::from_parts(
            Translation3::from(a.sensor_position_in_world.unwrap()),
            a.world_from_sensor.unwrap(),
        );
        let pb = Isometry3::from_parts(
            Translation3::from(b.sensor_position_in_world.unwrap()),
            b.world_from_sensor.unwrap(),
        );
        let (ep, er) = errors(&pa, &pb.inverse());
        assert!(ep < 1e-12 && er < 1e-12, "{ep} {er}");
    }
}

#[test]
fn broken_chains_unknown_frames_and_conflicts_are_errors_naming_the_frames() {
    let dir = bag_support::temp_dir();
    let (bag_path, _) = motion_bag(dir.path(), "tf", &[]);
    let open_err = |options: BagOptions| -> String {
        match bag::open(&bag_path, &options) {
            Err(e) => e.to_string(),
            Ok(samples) => match samples.collect::<Result<Vec<_>, _>>() {
                Err(e) => e.to_string(),
                Ok(_) => panic!("{options:?} was accepted"),
            },
        }
    };
    let frames = |world: &str, sensor: &str| BagOptions {
        world_frame: Some(world.into()),
        sensor_frame: Some(sensor.into()),
        ..BagOptions::default()
    };
    let msg = open_err(frames("world", "gripper"));
    assert!(
        msg.contains("--sensor-frame gripper: no such frame in /tf and /tf_static"),
        "{msg}"
    );
    assert!(
        msg.contains("tool (child of base)") && msg.contains("map (root)"),
        "{msg}"
    );
    let msg = open_err(frames("odom", "ft_sensor"));
    assert!(msg.contains("--world-frame odom: no such frame"), "{msg}");
    let msg = open_err(frames("world", "world"));
    assert!(msg.contains("are both world"), "{msg}");
    let msg = open_err(BagOptions {
        sensor_frame: Some("ft_sensor".into()),
        ..BagOptions::default()
    });
    assert!(msg.contains("--sensor-frame needs --world-frame"), "{msg}");
    let msg = open_err(BagOptions {
        pose_topic: MotionTopic::Named("/tool_pose".into()),
        ..frames("world", "ft_sensor")
    });
    assert!(
        msg.contains("--pose-topic and --world-frame/--sensor-frame both give the sensor orientation"),
        "{msg}"
    );
    let msg = open_err(BagOptions {
        pose_topic: MotionTopic::Named("/tool_pose".into()),
        orientation_topic: Some("/tool_pose".into()),
        ..BagOptions::default()
    });
    assert!(msg.contains("--orientation-topic and --pose-topic"), "{msg}");
    // A named motion topic must exist and have the type.
    let msg = open_err(BagOptions {
        imu_topic: MotionTopic::Named("/tool_pose".into()),
        ..BagOptions::default()
    });
    assert!(
        msg.contains("topic /tool_pose is geometry_msgs/msg/PoseStamped, not sensor_msgs/msg/Imu"),
        "{msg}"
    );
    let msg = open_err(BagOptions {
        pose_topic: MotionTopic::Named("/nope".into()),
        ..BagOptions::default()
    });
    assert!(msg.contains("no topic /nope"), "{msg}");

    // A chain that does not connect: the tool's transforms are missing.
    let motion = KnownMotion::default();
    let samples = press_log(N, RATE_HZ, 12);
    let csv = dir.path().join("broken.csv");
    write_csv(&csv, &samples, false);
    let tf = dir.path().join("broken-tf.csv");
    let v: Vec<String> = pose_values(&motion.pose(0.0)).iter().map(|x| x.to_string()).collect();
    std::fs::write(
        &tf,
        format!(
            "t,parent,child,px,py,pz,qw,qx,qy,qz\n0,flange,ft_sensor,{}\n0.1,flange,ft_sensor,{}\n",
            v.join(","),
            v.join(",")
        ),
    )
    .unwrap();
    let tf_static = dir.path().join("broken-static.csv");
    std::fs::write(
        &tf_static,
        "parent,child,px,py,pz,qw,qx,qy,qz\nworld,base,0,0,0,1,0,0,0\n",
    )
    .unwrap();
    let broken = dir.path().join("broken");
    make_bag(
        &csv,
        &broken,
        &[
            "--tf-csv",
            tf.to_str().unwrap(),
            "--tf-static-csv",
            tf_static.to_str().unwrap(),
        ],
    );
    let err = bag::open(&broken, &frames("world", "ft_sensor"))
        .err()
        .expect("a broken chain");
    assert!(matches!(err, BagError::Options { .. }), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("no chain of transforms from world to ft_sensor in /tf and /tf_static: ft_sensor leads up to flange and world to world"),
        "{msg}"
    );
    assert!(
        msg.contains("base (child of world)") && msg.contains("ft_sensor (child of flange)"),
        "{msg}"
    );
    // No /tf at all.
    let plain = dir.path().join("plain");
    make_bag(&csv, &plain, &[]);
    let msg = bag::open(&plain, &frames("world", "ft_sensor"))
        .err()
        .expect("no /tf")
        .to_string();
    assert!(msg.contains("no /tf or /tf_static topic"), "{msg}");
}

#[test]
fn unusable_or_ambiguous_motion_topics_are_not_picked_but_said() {
    let dir = bag_support::temp_dir();
    let motion = KnownMotion::default();
    let samples = press_log(N, RATE_HZ, 13);
    let csv = dir.path().join("log.csv");
    write_csv(&csv, &samples, false);
    let imu = dir.path().join("imu.csv");
    write_stream(
        &imu,
        "t,ax,ay,az,wx,wy,wz",
        (0..10).map(|i| (i * 50_000_000, imu_values(&motion.imu(secs(i * 50_000_000))))),
    );
    // An IMU without acceleration: not picked (a note), refused when named.
    let out = dir.path().join("noacc");
    make_bag(
        &csv,
        &out,
        &["--imu-csv", imu.to_str().unwrap(), "--imu-without-acceleration"],
    );
    let (got, warnings) = read_all(&out, &BagOptions::default());
    assert!(got.iter().all(|s| s.imu.is_none()));
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("topic /imu is not read as the sensor's IMU")
                && w.contains("linear_acceleration_covariance[0] is -1")),
        "{warnings:?}"
    );
    let named = BagOptions {
        imu_topic: MotionTopic::Named("/imu".into()),
        ..BagOptions::default()
    };
    let err = bag::open(&out, &named)
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap_err();
    assert!(
        err.to_string().contains("does not measure linear_acceleration"),
        "{err}"
    );
    // `none` turns the pick off, silently.
    let off = BagOptions {
        imu_topic: MotionTopic::from_flag(Some("none")),
        ..BagOptions::default()
    };
    assert!(read_all(&out, &off).1.is_empty());

    // Two pose topics: neither is picked; the warning names them.
    let pose = dir.path().join("pose.csv");
    write_stream(
        &pose,
        "t,px,py,pz,qw,qx,qy,qz",
        (0..10).map(|i| (i * 50_000_000, pose_values(&motion.pose(secs(i * 50_000_000))))),
    );
    // (the wrench log needs orientation columns for make_bags' --orientation-topic)
    let csv_q = dir.path().join("log_q.csv");
    write_csv(&csv_q, &samples, true);
    let two = dir.path().join("two_q");
    make_bag(
        &csv_q,
        &two,
        &[
            "--pose-csv",
            pose.to_str().unwrap(),
            "--orientation-topic",
            "/other_pose",
            "--orientation-type",
            "pose",
        ],
    );
    let (got, warnings) = read_all(&two, &BagOptions::default());
    assert!(
        got.iter()
            .all(|s| s.sensor_position_in_world.is_none() && s.world_from_sensor.is_none())
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("several geometry_msgs/msg/PoseStamped topics")
                && w.contains("/tool_pose")
                && w.contains("/other_pose")
                && w.contains("choose one by name")
                && !w.contains("--")),
        "{warnings:?}"
    );
    // Named, one of them is read.
    let (got, _) = read_all(
        &two,
        &BagOptions {
            pose_topic: MotionTopic::Named("/tool_pose".into()),
            ..BagOptions::default()
        },
    );
    assert!(got.iter().filter(|s| s.sensor_position_in_world.is_some()).count() > 400);
    // With --orientation-topic the pose is not picked automatically.
    let (got, _) = read_all(
        &two,
        &BagOptions {
            orientation_topic: Some("/other_pose".into()),
            ..BagOptions::default()
        },
    );
    assert!(
        got.iter()
            .all(|s| s.world_from_sensor.is_some() && s.sensor_position_in_world.is_none())
    );
}
