//! Motion inputs through the real binary: logs with IMU and pose columns
//! are located as before (the motion is not used without `--payload` yet)
//! and say what they carry; every fault exits 2 with one line naming the
//! place (file, line, column, or the bag's frames); `ftloc convert` writes
//! the motion columns so that the CSV reads back to the bag's samples.

use crate::bag_support;
use crate::motion_support;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use bag_support::{make_bag, write_csv};
use ftloc_core::Sample;
use ftloc_io::bag::{self, BagOptions};
use ftloc_io::csv_log::{CsvLogReader, CsvOptions};
use motion_support::{KnownMotion, imu_values, pose_values, secs, write_stream};
use serde_json::Value;

fn ftloc() -> Command {
    Command::cargo_bin("ftloc").expect("the ftloc binary")
}

/// `ftloc simulate press --seed 1`: the CSV path.
fn simulate(dir: &Path) -> PathBuf {
    let out = dir.join("sim");
    ftloc()
        .args(["simulate", "press", "--seed", "1", "--out"])
        .arg(&out)
        .assert()
        .success();
    out.join("wrench.csv")
}

/// The log at `csv` with the known motion's columns appended, written with
/// `header` names for (q, p, a, w) and the IMU in `accel_per_unit`,
/// `gyro_per_unit`.
fn with_motion(csv: &Path, out: &Path, names: &str, accel_per_unit: f64, gyro_per_unit: f64) {
    let motion = KnownMotion::default();
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let mut result = format!("{},{names}\n", lines.next().unwrap());
    for line in lines {
        let t: f64 = line.split(',').next().unwrap().parse().unwrap();
        let pose = pose_values(&motion.pose(t));
        let imu = imu_values(&motion.imu(t));
        let mut cells: Vec<String> = pose[3..].iter().chain(&pose[..3]).map(|v| v.to_string()).collect();
        cells.extend(imu[..3].iter().map(|v| (v / accel_per_unit).to_string()));
        cells.extend(imu[3..].iter().map(|v| (v / gyro_per_unit).to_string()));
        result.push_str(&format!("{line},{}\n", cells.join(",")));
    }
    std::fs::write(out, result).unwrap();
}

fn json_of(args: &[&str], file: &Path) -> Value {
    let out = ftloc()
        .arg("locate")
        .arg(file)
        .args(args)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Runs `ftloc ARGS`, expects exit 2 and one line on stderr containing every
/// one of `expected`.
fn fails_with(args: &[String], expected: &[&str]) {
    let out = ftloc().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: one line: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: {stderr}\nexpected: {e}");
    }
}

#[test]
fn logs_with_motion_columns_are_located_as_before_and_say_so() {
    let dir = bag_support::temp_dir();
    let csv = simulate(dir.path());
    let plain = json_of(&[], &csv);
    assert!(plain["log"]["motion"].is_null(), "{}", plain["log"]);
    assert!(!plain["contacts"].as_array().unwrap().is_empty());
    let degree = std::f64::consts::PI / 180.0;
    for (name, names, flags, a, w) in [
        ("si.csv", "qw,qx,qy,qz,px,py,pz,ax,ay,az,wx,wy,wz", &[][..], 1.0, 1.0),
        (
            "units.csv",
            "qw,qx,qy,qz,pos_x,pos_y,pos_z,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z",
            &["--accel-unit", "g", "--gyro-unit", "deg/s"][..],
            9.80665,
            degree,
        ),
        (
            "ros1.csv",
            "field.pose.orientation.w,field.pose.orientation.x,field.pose.orientation.y,field.pose.orientation.z,\
             field.pose.position.x,field.pose.position.y,field.pose.position.z,field.linear_acceleration.x,\
             field.linear_acceleration.y,field.linear_acceleration.z,field.angular_velocity.x,\
             field.angular_velocity.y,field.angular_velocity.z",
            &[][..],
            1.0,
            1.0,
        ),
    ] {
        let file = dir.path().join(name);
        with_motion(&csv, &file, names, a, w);
        let v = json_of(flags, &file);
        assert_eq!(
            v["contacts"], plain["contacts"],
            "{name}: the motion is not used without --payload"
        );
        assert_eq!(v["log"]["motion"], "imu+pose", "{name}");
        let sources = v["log"]["motion_sources"].as_array().unwrap();
        assert_eq!(sources.len(), 2, "{name}: {sources:?}");
        assert!(sources[0].as_str().unwrap().starts_with("IMU: columns "), "{sources:?}");
        if name == "units.csv" {
            assert_eq!(
                sources[0],
                "IMU: columns acc_x,acc_y,acc_z (g), gyro_x,gyro_y,gyro_z (deg/s)"
            );
            assert_eq!(sources[1], "pose: columns pos_x,pos_y,pos_z (m), qw,qx,qy,qz");
        }
        // The table names them under its first line.
        let out = ftloc().arg("locate").arg(&file).args(flags).output().unwrap();
        assert!(out.status.success());
        let table = String::from_utf8(out.stdout).unwrap();
        assert!(
            table
                .lines()
                .nth(1)
                .unwrap()
                .starts_with("Motion inputs: IMU: columns "),
            "{table}"
        );
    }
    // The IMU alone: "imu".
    let imu_only = dir.path().join("imu_only.csv");
    let text = std::fs::read_to_string(dir.path().join("si.csv")).unwrap();
    let stripped: String = text
        .lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            let keep: Vec<&str> = cells[..7].iter().chain(&cells[14..]).copied().collect();
            format!("{}\n", keep.join(","))
        })
        .collect();
    std::fs::write(&imu_only, stripped).unwrap();
    let v = json_of(&[], &imu_only);
    assert_eq!(v["log"]["motion"], "imu");
    assert_eq!(v["contacts"], plain["contacts"]);
}

#[test]
fn bad_motion_columns_and_flags_exit_2_naming_the_place() {
    let dir = bag_support::temp_dir();
    let write = |name: &str, text: &str| -> String {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let rows = |extra: &str, n: usize| -> String {
        (0..n)
            .map(|k| format!("{:.3},1,0,-4,0,0,0{extra}\n", k as f64 * 1e-3))
            .collect()
    };
    let partial = write(
        "partial.csv",
        &format!("t,fx,fy,fz,tx,ty,tz,ax,ay,wx,wy,wz\n{}", rows(",0,0,0,0,0", 20)),
    );
    let alone = write(
        "alone.csv",
        &format!("t,fx,fy,fz,tx,ty,tz,px,py,pz\n{}", rows(",0,0,0", 20)),
    );
    let mut text = format!("t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz\n{}", rows(",0,0,9.8,0,0,0", 20));
    text.push_str("0.020,1,0,-4,0,0,0,0,0,9.8,0,0,fast\n");
    let wordy = write("wordy.csv", &text);
    let mut text = format!("t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz\n{}", rows(",0,0,9.8,0,0,0", 20));
    text.push_str("0.020,1,0,-4,0,0,0,0,0,9.8,0,0,300\n");
    let fast = write("fast.csv", &text);
    let s = |v: &[&str]| v.iter().map(|x| (*x).to_owned()).collect::<Vec<_>>();
    fails_with(
        &s(&["locate", &partial]),
        &[
            &format!("{partial}:1: accelerometer columns incomplete: found ax,ay, missing az"),
            "give all three (ax,ay,az) or none",
        ],
    );
    fails_with(
        &s(&["locate", &alone]),
        &[
            &format!("{alone}:1: position columns px,py,pz but no orientation columns"),
            "add qw,qx,qy,qz",
        ],
    );
    fails_with(
        &s(&["locate", &wordy]),
        &[&format!("{wordy}:22, column 13 (wz): \"fast\" is not a number")],
    );
    fails_with(
        &s(&["locate", &fast]),
        &[
            &format!("{fast}:22, column 13 (wz): angular velocity 3e2 rad/s"),
            "check --gyro-unit",
        ],
    );
    // with the right unit it is fine
    ftloc()
        .args(["locate", &fast, "--gyro-unit", "deg/s"])
        .assert()
        .success();
    fails_with(
        &s(&["locate", &fast, "--gyro-unit", "rpm"]),
        &["--gyro-unit", "unknown angular velocity unit \"rpm\"", "rad/s, deg/s"],
    );
    fails_with(
        &s(&["locate", &fast, "--accel-unit", "ft/s2"]),
        &["--accel-unit", "m/s2, g"],
    );
    fails_with(&s(&["calibrate", &partial]), &["accelerometer columns incomplete"]);
    // bag flags on a CSV log
    fails_with(
        &s(&["locate", &fast, "--imu-topic", "/imu", "--world-frame", "world"]),
        &["--imu-topic, --world-frame apply to ROS 2 bags", "drop them"],
    );
}

/// A bag of the simulated press with an IMU from 0.5 s to 4.5 s (so some
/// samples have none), a pose topic and the /tf chain world → tool →
/// ft_sensor; returns it and the CSV it was made from.
fn motion_bag(dir: &Path) -> PathBuf {
    let motion = KnownMotion::default();
    let csv = simulate(dir);
    let imu = dir.join("imu.csv");
    write_stream(
        &imu,
        "t,ax,ay,az,wx,wy,wz",
        (0..=800).map(|i| {
            let ns = 500_000_000 + i * 5_000_000;
            (ns, imu_values(&motion.imu(secs(ns))))
        }),
    );
    let pose = dir.join("pose.csv");
    write_stream(
        &pose,
        "t,px,py,pz,qw,qx,qy,qz",
        (0..=620).map(|i| {
            let ns = 1_300_000 + i * 10_000_000;
            (ns, pose_values(&motion.pose(secs(ns))))
        }),
    );
    let tf = dir.join("tf.csv");
    let mut text = String::from("t,parent,child,px,py,pz,qw,qx,qy,qz\n");
    for i in 0..=310 {
        let ns = i * 20_000_000;
        let v: Vec<String> = pose_values(&motion.pose(secs(ns)))
            .iter()
            .map(|x| x.to_string())
            .collect();
        text.push_str(&format!(
            "{},world,tool,{}\n",
            motion_support::secs_text(ns),
            v.join(",")
        ));
    }
    std::fs::write(&tf, text).unwrap();
    let tf_static = dir.join("tf_static.csv");
    std::fs::write(
        &tf_static,
        "parent,child,px,py,pz,qw,qx,qy,qz\ntool,ft_sensor,0,0,0.05,1,0,0,0\n",
    )
    .unwrap();
    let out = dir.join("bag");
    make_bag(
        &csv,
        &out,
        &[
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
        ],
    );
    out
}

fn bag_samples(bag_path: &Path, options: &BagOptions) -> Vec<Sample> {
    bag::open(bag_path, options)
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap()
}

fn csv_samples(text: &str) -> Vec<Sample> {
    CsvLogReader::from_reader("converted.csv", text.as_bytes(), &CsvOptions::default())
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap()
}

/// Equal samples: everything bit for bit but the orientation, which the
/// CSV reader normalises once more (equal to rounding).
fn assert_same(csv: &[Sample], bag: &[Sample], what: &str) {
    assert_eq!(csv.len(), bag.len(), "{what}");
    for (k, (c, b)) in csv.iter().zip(bag).enumerate() {
        assert_eq!(c.time_secs, b.time_secs, "{what} {k}");
        assert_eq!(c.wrench, b.wrench, "{what} {k}");
        assert_eq!(c.imu, b.imu, "{what} {k}");
        assert_eq!(c.sensor_position_in_world, b.sensor_position_in_world, "{what} {k}");
        match (c.world_from_sensor, b.world_from_sensor) {
            (Some(x), Some(y)) => assert!(x.angle_to(&y) < 1e-15, "{what} {k}"),
            (None, None) => {}
            other => panic!("{what} {k}: {other:?}"),
        }
    }
}

#[test]
fn convert_writes_the_motion_columns_and_they_read_back_to_the_bag_samples() {
    let dir = bag_support::temp_dir();
    let bag_path = motion_bag(dir.path());
    let bag_arg = bag_path.display().to_string();
    // The bag's only Imu and PoseStamped topics, picked without flags.
    let out = ftloc().args(["convert", &bag_arg, "--to", "csv"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "t,t_ns,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,px,py,pz,ax,ay,az,wx,wy,wz"
    );
    assert!(
        stderr.contains("are outside the IMU topic /imu's time span"),
        "{stderr}"
    );
    let from_bag = bag_samples(&bag_path, &BagOptions::default());
    assert!(from_bag.iter().any(|s| s.imu.is_none()) && from_bag.iter().any(|s| s.imu.is_some()));
    assert_same(&csv_samples(&text), &from_bag, "topics");
    // The /tf chain, IMU off.
    let out = ftloc()
        .args([
            "convert",
            &bag_arg,
            "--world-frame",
            "world",
            "--imu-topic",
            "none",
            "--out",
        ])
        .arg(dir.path().join("tf.csv"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(dir.path().join("tf.csv")).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "t,t_ns,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,px,py,pz"
    );
    let options = BagOptions {
        world_frame: Some("world".into()),
        imu_topic: bag::MotionTopic::Off,
        ..BagOptions::default()
    };
    assert_same(&csv_samples(&text), &bag_samples(&bag_path, &options), "tf");
    let meta: Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("tf.meta.json")).unwrap()).unwrap();
    assert_eq!(meta["source"]["pose"], "the /tf chain world → tool → ft_sensor");
    assert!(meta["source"]["imu_topic"].is_null());
    assert_eq!(meta["columns"][12]["name"], "px");
    // locate on the bag says where the motion came from, and finds what the
    // bag's wrenches give without motion (not used yet without --payload).
    let v = json_of(&[], &bag_path);
    assert_eq!(v["log"]["motion"], "imu+pose");
    assert_eq!(
        v["log"]["motion_sources"],
        serde_json::json!(["IMU: topic /imu", "pose: the pose topic /tool_pose"])
    );
    let none = json_of(&["--imu-topic", "none", "--pose-topic", "none"], &bag_path);
    assert!(none["log"]["motion"].is_null());
    assert_eq!(v["contacts"], none["contacts"]);
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("the IMU topic /imu")),
        "{}",
        v["warnings"]
    );
}

#[test]
fn tf_faults_and_csv_flags_on_a_bag_exit_2_naming_the_frames() {
    let dir = bag_support::temp_dir();
    let bag_path = motion_bag(dir.path());
    let b = bag_path.display().to_string();
    let s = |v: &[&str]| v.iter().map(|x| (*x).to_owned()).collect::<Vec<_>>();
    fails_with(
        &s(&["locate", &b, "--world-frame", "map", "--sensor-frame", "ft_sensor"]),
        &[
            "--world-frame map: no such frame in /tf and /tf_static",
            "world (root)",
            "tool (child of world)",
            "ft_sensor (child of tool)",
        ],
    );
    fails_with(
        &s(&["convert", &b, "--world-frame", "world", "--sensor-frame", "camera"]),
        &["--sensor-frame camera: no such frame"],
    );
    fails_with(
        &s(&["locate", &b, "--world-frame", "world", "--pose-topic", "/tool_pose"]),
        &["--pose-topic and --world-frame/--sensor-frame both give the sensor orientation"],
    );
    fails_with(
        &s(&["locate", &b, "--imu-topic", "/nope"]),
        &["no topic /nope", "/imu (sensor_msgs/msg/Imu"],
    );
    fails_with(
        &s(&["locate", &b, "--gyro-unit", "deg/s"]),
        &["--gyro-unit applies to CSV logs", "drop it"],
    );
    // A chain that does not connect.
    let csv = dir.path().join("short.csv");
    write_csv(&csv, &bag_support::press_log(200, 1000.0, 3), false);
    let tf = dir.path().join("broken_tf.csv");
    std::fs::write(
        &tf,
        "t,parent,child,px,py,pz,qw,qx,qy,qz\n0,flange,ft_sensor,0,0,0,1,0,0,0\n0.1,flange,ft_sensor,0,0,0,1,0,0,0\n",
    )
    .unwrap();
    let tf_static = dir.path().join("broken_static.csv");
    std::fs::write(
        &tf_static,
        "parent,child,px,py,pz,qw,qx,qy,qz
world,base,0,0,0,1,0,0,0
",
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
    fails_with(
        &s(&[
            "locate",
            broken.to_str().unwrap(),
            "--world-frame",
            "world",
            "--sensor-frame",
            "ft_sensor",
        ]),
        &[
            "no chain of transforms from world to ft_sensor in /tf and /tf_static: ft_sensor leads up to flange and world to world",
            "base (child of world), flange (root), ft_sensor (child of flange), world (root)",
        ],
    );
}
