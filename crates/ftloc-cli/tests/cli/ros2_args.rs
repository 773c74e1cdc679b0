//! `ftloc ros2` usage errors: exit 2 with one line that says how to fix
//! it, checked before any DDS participant starts (so these tests send no
//! packet). Without the cargo feature `ros2-live` the command says how to
//! build it.

use assert_cmd::Command;

fn ros2(args: &[&str], env: &[(&str, &str)]) -> (Option<i32>, String) {
    let mut cmd = Command::cargo_bin("ftloc").unwrap();
    cmd.arg("ros2").args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    (out.status.code(), stderr)
}

fn assert_usage_error(args: &[&str], env: &[(&str, &str)], expected: &str) {
    let (code, stderr) = ros2(args, env);
    assert_eq!(code, Some(2), "{args:?} {env:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains(expected), "{args:?} {env:?}: {stderr}");
}

#[test]
fn bad_arguments_and_environment_exit_2_naming_the_fix() {
    assert_usage_error(&["--duration", "-1"], &[], "--duration -1 must be a finite number > 0");
    assert_usage_error(&["--topic", "/ft sensor/wrench"], &[], "not a ROS 2 topic name");
    assert_usage_error(&["--topic", "/ft//wrench"], &[], "not a ROS 2 topic name");
    assert_usage_error(&["--queue-depth", "0"], &[], "--queue-depth 0 must be in 1..=1000000");
    assert_usage_error(&["--running-rate", "-2"], &[], "--running-rate -2 must be >= 0");
    assert_usage_error(&["--node-name", "9lives"], &[], "not a ROS 2 node name");
    assert_usage_error(
        &["--duration", "1"],
        &[("ROS_DOMAIN_ID", "300")],
        "ROS_DOMAIN_ID=300: not a domain id",
    );
    assert_usage_error(
        &["--duration", "1"],
        &[("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")],
        "ROS_AUTOMATIC_DISCOVERY_RANGE=OFF turns discovery off",
    );
}

#[cfg(not(feature = "ros2-live"))]
#[test]
fn without_the_feature_it_says_how_to_build_it() {
    assert_usage_error(&["--duration", "1"], &[], "--features ros2-live");
}

#[test]
fn motion_flags_need_a_payload_and_a_payload_needs_motion() {
    let dir = tempfile::tempdir().unwrap();
    let payload = dir.path().join("payload.json");
    std::fs::write(
        &payload,
        r#"{"mass_kg": 0.85, "com_m": [0.0, 0.0, 0.05], "force_bias_n": [0, 0, 0], "torque_bias_nm": [0, 0, 0]}"#,
    )
    .unwrap();
    let payload = payload.to_str().unwrap();
    assert_usage_error(
        &["--payload", payload, "--duration", "1"],
        &[],
        "--payload needs the sensor's motion",
    );
    assert_usage_error(&["--imu-topic", "/imu", "--duration", "1"], &[], "--payload");
    assert_usage_error(&["--sensor-frame", "ft", "--duration", "1"], &[], "--world-frame");
    assert_usage_error(
        &["--payload", payload, "--imu-topic", "/imu data"],
        &[],
        "not a ROS 2 topic name",
    );
    assert_usage_error(
        &["--payload", payload, "--world-frame", "/ft", "--sensor-frame", "ft"],
        &[],
        "--world-frame and --sensor-frame are both",
    );
    assert_usage_error(
        &["--payload", payload, "--pose-topic", "/pose", "--world-frame", "world"],
        &[],
        "cannot be used with",
    );
}

#[cfg(feature = "ros2-live")]
#[test]
fn a_bad_payload_file_is_named_before_the_node_starts() {
    let dir = tempfile::tempdir().unwrap();
    let payload = dir.path().join("payload.json");
    std::fs::write(&payload, r#"{"mass_kg": -1, "com_m": [0, 0, 0]}"#).unwrap();
    let missing = dir.path().join("missing.json");
    for (file, name) in [(&payload, "payload.json"), (&missing, "missing.json")] {
        let (code, stderr) = ros2(
            &[
                "--payload",
                file.to_str().unwrap(),
                "--imu-topic",
                "/imu",
                "--duration",
                "1",
            ],
            &[],
        );
        assert_eq!(code, Some(2), "{stderr}");
        assert!(stderr.contains(name), "{stderr}");
    }
}
