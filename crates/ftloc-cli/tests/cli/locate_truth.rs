//! `ftloc locate LOG --truth TRUTH.json` on a log of `ftloc simulate`: each
//! contact's error and NEES, recomputed here from the two files, and the
//! summary (median, max, mean NEES); bad truth files exit 2 on one line.

use assert_cmd::Command;
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

fn ftloc(args: &[&str]) -> std::process::Output {
    Command::cargo_bin("ftloc").unwrap().args(args).output().unwrap()
}

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

#[test]
fn errors_and_nees_against_the_simulators_truth() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("sim");
    let out = ftloc(&["simulate", "press", "--seed", "3", "--out", sim.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (log, truth_path) = (sim.join("wrench.csv"), sim.join("truth.json"));
    let out = ftloc(&[
        "locate",
        log.to_str().unwrap(),
        "--truth",
        truth_path.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let truth: Value = serde_json::from_str(&std::fs::read_to_string(&truth_path).unwrap()).unwrap();
    let events = truth["events"].as_array().unwrap();
    let t = &v["truth"];
    assert_eq!(t["events"].as_u64().unwrap() as usize, events.len());
    assert_eq!(t["missed_events"], Value::Array(vec![]));
    let contacts = v["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), events.len());
    let mut errors = Vec::new();
    for (k, c) in contacts.iter().enumerate() {
        let row = &t["contacts"][k];
        assert_eq!(row["contact"].as_u64().unwrap() as usize, k + 1);
        // The press scenario's events come one after the other.
        assert_eq!(row["event"].as_u64().unwrap() as usize, k);
        let error = v3(&c["point"]) - v3(&events[k]["point_in_sensor"]);
        assert!((row["error_m"].as_f64().unwrap() - error.norm()).abs() < 1e-12);
        let cov = Matrix3::from_fn(|i, j| c["covariance"][i][j].as_f64().unwrap());
        let nees = (error.transpose() * cov.try_inverse().unwrap() * error)[(0, 0)];
        assert!((row["nees"].as_f64().unwrap() - nees).abs() < 1e-9 * nees.max(1.0));
        // A simulated press is located to well under a millimetre.
        assert!(error.norm() < 1e-3, "contact {k}: {} mm", error.norm() * 1e3);
        errors.push(error.norm());
    }
    errors.sort_by(f64::total_cmp);
    let s = &t["summary"];
    assert_eq!(s["compared"].as_u64().unwrap() as usize, errors.len());
    assert!((s["median_error_m"].as_f64().unwrap() - errors[errors.len() / 2]).abs() < 1e-12);
    assert!((s["max_error_m"].as_f64().unwrap() - errors[errors.len() - 1]).abs() < 1e-12);
    let band = s["mean_nees_band_99"].as_array().unwrap();
    assert!(band[0].as_f64().unwrap() < 3.0 && band[1].as_f64().unwrap() > 3.0);

    // The table: a column of errors and the summary line.
    let out = ftloc(&["locate", log.to_str().unwrap(), "--truth", truth_path.to_str().unwrap()]);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("error (mm)") && table.contains("NEES"), "{table}");
    assert!(
        table.contains(&format!("{} of {} events found", events.len(), events.len())),
        "{table}"
    );
    assert!(table.contains("error median") && table.contains("mean NEES"), "{table}");
    // CSV: three columns more.
    let out = ftloc(&[
        "locate",
        log.to_str().unwrap(),
        "--truth",
        truth_path.to_str().unwrap(),
        "--format",
        "csv",
    ]);
    let csv = String::from_utf8_lossy(&out.stdout);
    assert!(
        csv.lines().next().unwrap().ends_with(",flags,truth_event,error_m,nees"),
        "{csv}"
    );
}

#[test]
fn a_bad_truth_file_is_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    let rows: String = (0..100)
        .map(|i| format!("{:.3},0,0,-5,0.5,0,0\n", i as f64 * 1e-3))
        .collect();
    std::fs::write(&log, format!("t,fx,fy,fz,tx,ty,tz\n{rows}")).unwrap();
    for (name, content, needle) in [
        ("missing.json", None, "cannot read the truth file"),
        ("bad.json", Some("{not json"), "bad.json:1: not JSON"),
        (
            "other.json",
            Some("{\"format\": \"something else\"}"),
            "not a simulator truth file",
        ),
    ] {
        let path = dir.path().join(name);
        if let Some(c) = content {
            std::fs::write(&path, c).unwrap();
        }
        let out = ftloc(&["locate", log.to_str().unwrap(), "--truth", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(needle), "{stderr}");
    }
}
