//! Bags and MCAP files as ROS tools see them (issue 11, items 6 and 7):
//! unstamped `geometry_msgs/msg/Wrench` with the recording time, the bag's
//! `header.frame_id` in the JSON, MCAP markers numbered like the table, and
//! `--start-time` for an MCAP made from a CSV. Bags are written, and ftloc's
//! MCAP read back, by the independent `rosbags` package.

use crate::bag_support;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use bag_support::{make_bag, press_log, verify_mcap, write_csv};
use serde_json::Value;

fn ftloc() -> Command {
    Command::cargo_bin("ftloc").expect("the ftloc binary")
}

fn locate(path: &Path, args: &[&str]) -> std::process::Output {
    ftloc()
        .arg("locate")
        .arg(path)
        .args(["--format", "json"])
        .args(args)
        .output()
        .unwrap()
}

fn json_of(out: &std::process::Output) -> Value {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// A press log CSV (times from 0) in `dir`.
fn log(dir: &Path) -> PathBuf {
    let csv = dir.join("log.csv");
    write_csv(&csv, &press_log(3000, 1000.0, 4), false);
    csv
}

#[test]
fn an_unstamped_wrench_topic_is_read_with_the_recording_time() {
    let dir = bag_support::temp_dir();
    let csv = log(dir.path());
    let stamped = dir.path().join("stamped");
    make_bag(
        &csv,
        &stamped,
        &["--storage", "mcap", "--record-offset-ns", "250000000"],
    );
    let unstamped = dir.path().join("unstamped");
    make_bag(
        &csv,
        &unstamped,
        &["--storage", "mcap", "--record-offset-ns", "250000000", "--unstamped"],
    );
    // Without the recording time: exit 2, saying what to do.
    for args in [&["--topic", "/ft_sensor/wrench"][..], &[][..]] {
        let out = locate(&unstamped, args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("--use-record-time"), "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    }
    // With it: the same contacts as the stamped bag timed the same way.
    let want = json_of(&locate(&stamped, &["--use-record-time"]));
    assert!(!want["contacts"].as_array().unwrap().is_empty());
    for args in [
        &["--use-record-time"][..],
        &["--use-record-time", "--topic", "/ft_sensor/wrench"][..],
    ] {
        let got = json_of(&locate(&unstamped, args));
        assert_eq!(got["contacts"], want["contacts"], "{args:?}");
        assert_eq!(got["frame"], "sensor", "an unstamped topic has no frame id");
    }
    // convert too; its times are the recording times.
    let out = ftloc()
        .arg("convert")
        .arg(&unstamped)
        .arg("--use-record-time")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let first = text.lines().nth(1).unwrap();
    assert!(first.starts_with("0.25,250000000,"), "{first}");
}

#[test]
fn the_json_frame_is_the_bags_frame_id_when_all_messages_share_it() {
    let dir = bag_support::temp_dir();
    let csv = log(dir.path());
    let one = dir.path().join("one");
    make_bag(&csv, &one, &["--storage", "mcap", "--frame-id", "ft_sensor_link"]);
    assert_eq!(json_of(&locate(&one, &[]))["frame"], "ft_sensor_link");
    let mixed = dir.path().join("mixed");
    make_bag(
        &csv,
        &mixed,
        &[
            "--storage",
            "mcap",
            "--frame-id",
            "ft_sensor_link",
            "--other-frame-id",
            "tool0",
            "--other-frame-every",
            "700",
        ],
    );
    assert_eq!(json_of(&locate(&mixed, &[]))["frame"], "sensor");
    assert_eq!(json_of(&locate(&csv, &[]))["frame"], "sensor");
    // The MCAP of a bag is written in the same frame.
    let mcap = dir.path().join("contacts.mcap");
    json_of(&locate(&one, &["--out", mcap.to_str().unwrap()]));
    let seen = verify_mcap(&mcap);
    assert!(
        seen["wrenches"]
            .as_array()
            .unwrap()
            .iter()
            .all(|w| w["frame_id"] == "ft_sensor_link")
    );
    // Mixed frame ids: the pass wrote the first messages' frame, so the
    // MCAP is written again in the JSON's frame.
    let mixed_mcap = dir.path().join("mixed.mcap");
    assert_eq!(
        json_of(&locate(&mixed, &["--out", mixed_mcap.to_str().unwrap()]))["frame"],
        "sensor"
    );
    let seen = verify_mcap(&mixed_mcap);
    let wrenches = seen["wrenches"].as_array().unwrap();
    assert!(!wrenches.is_empty());
    assert!(wrenches.iter().all(|w| w["frame_id"] == "sensor"), "{seen}");
}

#[test]
fn mcap_markers_count_contacts_from_1_like_the_table() {
    let dir = bag_support::temp_dir();
    let sim = dir.path().join("sim");
    ftloc()
        .args(["simulate", "press", "--seed", "5", "--out"])
        .arg(&sim)
        .assert()
        .success();
    let csv = sim.join("wrench.csv");
    let mcap = dir.path().join("contacts.mcap");
    let result = json_of(&locate(&csv, &["--out", mcap.to_str().unwrap()]));
    let contacts = result["contacts"].as_array().unwrap().len();
    assert_eq!(contacts, 3);
    let table = ftloc().arg("locate").arg(&csv).output().unwrap();
    let table = String::from_utf8_lossy(&table.stdout);
    let seen = verify_mcap(&mcap);
    let arrays = seen["markers"].as_array().unwrap();
    assert_eq!(arrays.len(), contacts);
    for (k, array) in arrays.iter().enumerate() {
        let number = k as u64 + 1;
        for m in array.as_array().unwrap() {
            assert_eq!(m["id"].as_u64(), Some(number), "{m}");
            if m["ns"] == "label" {
                let text = m["text"].as_str().unwrap();
                assert!(text.starts_with(&format!("contact {number} ")), "{text}");
            }
        }
    }
    // The table numbers them 1..3 too.
    for number in 1..=contacts {
        assert!(
            table.lines().any(|l| l.trim_start().starts_with(&number.to_string())),
            "{table}"
        );
    }
}

#[test]
fn start_time_places_an_mcap_from_a_csv_at_a_wall_clock_time() {
    let dir = bag_support::temp_dir();
    let csv = log(dir.path());
    // Without it: the log's own times (1970), and a warning that says how.
    let plain = dir.path().join("plain.mcap");
    let out = locate(&csv, &["--out", plain.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let result = json_of(&out);
    assert!(stderr.contains("1970") && stderr.contains("--start-time"), "{stderr}");
    let seen = verify_mcap(&plain);
    assert_eq!(seen["wrenches"][0]["log_ns"], 0);

    let start_ns: i64 = 1_767_225_600_000_000_000; // 2026-01-01T00:00:00Z
    for (name, flag) in [("rfc.mcap", "2026-01-01T00:00:00Z"), ("unix.mcap", "1767225600")] {
        let mcap = dir.path().join(name);
        let out = locate(&csv, &["--out", mcap.to_str().unwrap(), "--start-time", flag]);
        assert!(
            String::from_utf8_lossy(&out.stderr).is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            json_of(&out)["contacts"],
            result["contacts"],
            "the JSON keeps the log's time base"
        );
        let seen = verify_mcap(&mcap);
        let wrenches = seen["wrenches"].as_array().unwrap();
        assert_eq!(wrenches.len(), 3000);
        for (k, w) in wrenches.iter().enumerate().step_by(250) {
            let want = start_ns + k as i64 * 1_000_000;
            assert_eq!(w["t_ns"].as_i64(), Some(want), "stamp of sample {k}");
            assert_eq!(w["log_ns"].as_i64(), Some(want), "log time of sample {k}");
        }
        for (c, contact) in seen["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .zip(result["contacts"].as_array().unwrap())
        {
            let t_end_ns = (contact["t_end"].as_f64().unwrap() * 1e9).round() as i64;
            assert_eq!(c["t_ns"].as_i64(), Some(start_ns + t_end_ns), "{c}");
        }
    }
    // A bad time: exit 2, one line naming the flag.
    let out = locate(&csv, &["--out", plain.to_str().unwrap(), "--start-time", "yesterday"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--start-time"));
}
