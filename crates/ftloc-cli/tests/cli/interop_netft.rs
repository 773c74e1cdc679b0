//! `ftloc sim-sensor` (the real binary) driven by the Net F/T clients its
//! users run (issue 11): pynetft (HTTP discovery, then RDT streaming; it
//! checks that `ft_sequence` advances and that `rdt_sequence` numbers each
//! stream) and NetFT (`getMeasurement()`: one single-sample request per
//! reading). 127.0.0.1 and free ports only; each run streams a few seconds.

use crate::interop_support;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

use serde_json::Value;

/// A running `ftloc sim-sensor`, killed when dropped.
struct SimSensor {
    child: Child,
    rdt_port: String,
    http_port: String,
}

impl Drop for SimSensor {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn sim_sensor(csv: &Path, extra: &[&str]) -> SimSensor {
    // The clients' venv first (it may take a while to make), then the device.
    interop_support::interop_python();
    let bin = assert_cmd::cargo::cargo_bin("ftloc");
    let mut child = Command::new(bin)
        .arg("sim-sensor")
        .arg("--csv")
        .arg(csv)
        .args(["--port", "0", "--http-port", "0", "--duration", "30"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let ready: Value = serde_json::from_str(&lines.next().unwrap().unwrap()).unwrap();
    let port = |key: &str| {
        ready["ready"][key]
            .as_str()
            .unwrap()
            .rsplit(':')
            .next()
            .unwrap()
            .to_string()
    };
    SimSensor {
        rdt_port: port("rdt"),
        http_port: port("http"),
        child,
    }
}

/// A log of `rows` rows at 1 kHz whose fx is the row index in mN (so a
/// reading's counts, 10⁶ per N, say which row it is: `fx_counts / 1000`).
fn indexed_log(dir: &Path, rows: usize) -> std::path::PathBuf {
    let mut text = String::from("t,fx,fy,fz,tx,ty,tz\n");
    for i in 0..rows {
        text.push_str(&format!(
            "{},{},0.5,-2,0.01,0,0\n",
            i as f64 / 1000.0,
            i as f64 / 1000.0
        ));
    }
    let path = dir.join("log.csv");
    std::fs::write(&path, text).unwrap();
    path
}

fn row_of(sample: &Value) -> i64 {
    sample[2][0].as_i64().unwrap() / 1000
}

fn u(v: &Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("not a count: {v}"))
}

/// Checks one pynetft run: no fault, nothing lost or stalled, `rdt_sequence`
/// 1, 2, 3, ... and `ft_sequence` strictly increasing.
fn check_run(run: &Value, want: usize) {
    let samples = run["samples"].as_array().unwrap();
    let health = &run["health"];
    assert_eq!(samples.len(), want, "{health}");
    assert_eq!(health["fault_code"], "none", "{health}");
    for key in [
        "lost_count",
        "ft_stall_count",
        "ft_backward_count",
        "ft_restart_count",
        "out_of_order_count",
    ] {
        assert_eq!(u(&health[key]), 0, "{key}: {health}");
    }
    for (k, s) in samples.iter().enumerate() {
        assert_eq!(u(&s[0]), k as u64 + 1, "rdt_sequence numbers the stream from 1");
    }
    for w in samples.windows(2) {
        assert!(
            u(&w[1][1]) > u(&w[0][1]),
            "ft_sequence advances: {} then {}",
            w[0],
            w[1]
        );
    }
}

#[test]
fn pynetft_streams_past_the_end_of_a_short_log_and_across_stop_and_start() {
    // Was: the first 50 samples, then a timeout (ft_sequence froze), and
    // after a stop and a start the first 300 dropped (it restarted at 0).
    let dir = tempfile::tempdir().unwrap();
    let sensor = sim_sensor(&indexed_log(dir.path(), 50), &["--after-end", "hold"]);
    let out = interop_support::client(&[
        "pynetft",
        &sensor.rdt_port,
        &sensor.http_port,
        "--samples",
        "1000",
        "--restart-after",
        "400",
    ]);
    assert!(out["error"].is_null(), "{}", out["error"]);
    let runs = out["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    check_run(&runs[0], 400);
    check_run(&runs[1], 600);
    // The calibration came from netftapi2.xml.
    let cal = &runs[0]["health"]["sensor_configuration"]["calibration"];
    assert_eq!(cal["counts_per_force_unit"].as_f64(), Some(1e6), "{cal}");
    // The log played from its first row, then its last row was held.
    let first = runs[0]["samples"].as_array().unwrap();
    assert_eq!(row_of(&first[0]), 0);
    assert!(first[100..].iter().all(|s| row_of(s) == 49));
    // The device measured on between the runs.
    let second = runs[1]["samples"].as_array().unwrap();
    assert!(u(&second[0][1]) > u(&first[399][1]));
}

#[test]
fn pynetft_streams_a_looping_log_without_dropping_samples() {
    // Was: 1,470 of 1,500 dropped (ft_sequence went back at each loop).
    let dir = tempfile::tempdir().unwrap();
    let sensor = sim_sensor(&indexed_log(dir.path(), 50), &["--after-end", "loop"]);
    let out = interop_support::client(&["pynetft", &sensor.rdt_port, &sensor.http_port, "--samples", "1500"]);
    assert!(out["error"].is_null(), "{}", out["error"]);
    let run = &out["runs"][0];
    check_run(run, 1500);
    let samples = run["samples"].as_array().unwrap();
    for (k, s) in samples.iter().enumerate() {
        assert_eq!(row_of(s), (k % 50) as i64, "sample {k}");
    }
}

#[test]
fn netft_single_sample_requests_follow_the_log_in_time() {
    // Was: every getMeasurement() returned row 0.
    let dir = tempfile::tempdir().unwrap();
    let sensor = sim_sensor(&indexed_log(dir.path(), 20_000), &[]);
    let out = interop_support::client(&["netft", &sensor.rdt_port, "--requests", "6", "--interval-secs", "0.1"]);
    let readings = out["readings"].as_array().unwrap();
    let rows: Vec<(f64, f64)> = readings
        .iter()
        .map(|r| {
            (
                r["at_secs"].as_f64().unwrap(),
                r["counts"][0].as_f64().unwrap() / 1000.0,
            )
        })
        .collect();
    assert_eq!(rows[0].1, 0.0, "the first request starts the log: {rows:?}");
    for w in rows.windows(2) {
        let advance = w[1].1 - w[0].1;
        let elapsed_rows = (w[1].0 - w[0].0) * 1000.0;
        // The sensor runs at 1 kHz on the wall clock; a reading is at most a
        // few ms older than its request (a loaded machine).
        assert!(advance > 0.0, "{rows:?}");
        assert!((advance - elapsed_rows).abs() < 30.0, "{rows:?}");
    }
}

#[test]
fn sim_sensor_help_says_which_http_port_to_use() {
    let out = assert_cmd::Command::cargo_bin("ftloc")
        .unwrap()
        .args(["sim-sensor", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("[default: 80]"), "{help}");
    assert!(help.contains("--http-port 8080"), "{help}");
}
