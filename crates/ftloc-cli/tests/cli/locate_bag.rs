//! `ftloc locate` on a ROS 2 bag (`.mcap`) gives the same contacts as on the
//! CSV log it was made from. The bag is written by ftloc's own MCAP writer
//! (`ftloc_io::bag::write_contacts_mcap`, checked against the independent
//! `rosbags` implementation in ftloc-io's bag tests).

use std::path::Path;

use assert_cmd::Command;
use ftloc_io::csv_log::{CsvLogReader, CsvOptions};
use serde_json::Value;

fn locate_json(path: &Path, args: &[&str]) -> Value {
    let output = Command::cargo_bin("ftloc")
        .unwrap()
        .arg("locate")
        .arg(path)
        .args(["--format", "json"])
        .args(args)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&output.stdout).unwrap()
}

#[test]
fn bag_and_csv_give_the_same_contacts() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("press");
    Command::cargo_bin("ftloc")
        .unwrap()
        .args(["simulate", "press", "--seed", "3", "--out"])
        .arg(&sim)
        .assert()
        .success();
    let csv = sim.join("wrench.csv");
    let samples: Vec<_> = CsvLogReader::open(&csv, &CsvOptions::default())
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let bag = dir.path().join("press.mcap");
    ftloc_io::bag::write_contacts_mcap(&bag, &samples, &[], "ft_sensor").unwrap();

    let from_csv = locate_json(&csv, &[]);
    let from_bag = locate_json(&bag, &[]);
    let a = from_csv["contacts"].as_array().unwrap();
    let b = from_bag["contacts"].as_array().unwrap();
    assert_eq!(a.len(), 3, "{from_csv:#}");
    assert_eq!(a.len(), b.len(), "{from_bag:#}");
    for (x, y) in a.iter().zip(b) {
        // Stamps are integer nanoseconds.
        let dt = y["t_start"].as_f64().unwrap() - x["t_start"].as_f64().unwrap();
        assert!(dt.abs() < 1e-9, "t_start differs by {dt}");
        assert_eq!(x["samples"], y["samples"]);
        for i in 0..3 {
            let (p, q) = (x["point"][i].as_f64().unwrap(), y["point"][i].as_f64().unwrap());
            let s = x["std"][i].as_f64().unwrap();
            assert!((p - q).abs() < 1e-3 * s, "point axis {i}: {p} vs {q} (std {s})");
        }
    }
}

#[test]
fn bag_errors_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let fake = dir.path().join("fake.mcap");
    std::fs::write(&fake, "t,fx,fy,fz,tx,ty,tz\n0,0,0,0,0,0,0\n").unwrap();
    for (path, needle) in [(fake.clone(), "fake.mcap"), (dir.path().to_path_buf(), "metadata.yaml")] {
        let output = Command::cargo_bin("ftloc")
            .unwrap()
            .arg("locate")
            .arg(&path)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(needle) && !stderr.contains("panicked"), "{stderr}");
    }
}
