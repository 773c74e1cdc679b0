//! `ftloc locate` on logs written by `ftloc simulate`, checked against the
//! simulator's truth (truth.json).
//!
//! # Tolerances
//! The simulator's sensor reports `y = (I + C) w + b + d t + n` (ftloc-sim
//! `sensor` module): cross-talk `C` (off-diagonal, ~1e-3), bias `b`, a slow
//! drift `d` and white noise `n`. The estimator's model has only `b` and `n`,
//! so two checks are made:
//!
//! * **On the log as written** (what a user has): each event is found once,
//!   at the right times, with the right observability, and every axis error
//!   is within `4 σᵢ + e_floor`. `e_floor` is the first-order effect of the
//!   cross-talk: the torque `m = p × f` is mis-read by `C_m m - p × C_f f`,
//!   which moves the point by at most `(|C_f| + |C_m|) |p|` across the line
//!   of action and by at most that over `sin(spread)` along it.
//! * **On the log with `C` and `d` undone** (`(I + C)⁻¹ (y - d t)`, from the
//!   truth, so only bias and noise remain: the estimator's own model): every
//!   axis error is within `4 σᵢ` with no floor, and over several seeds the
//!   mean NEES `eᵀ Σ⁻¹ e` lies in the 0.1 %–99.9 % band of `χ²(3N)/N`:
//!   the stated covariance is honest, neither optimistic nor pessimistic.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

fn ftloc() -> Command {
    Command::cargo_bin("ftloc").expect("the ftloc binary is built")
}

/// Runs `ftloc simulate SCENARIO --seed N --out DIR`; returns the log's path
/// and the truth.
fn simulate(dir: &Path, scenario: &str, seed: u64) -> (PathBuf, Value) {
    let out = dir.join(format!("{scenario}-{seed}"));
    ftloc()
        .args(["simulate", scenario, "--seed", &seed.to_string(), "--out"])
        .arg(&out)
        .assert()
        .success();
    let truth: Value = serde_json::from_slice(&std::fs::read(out.join("truth.json")).unwrap()).unwrap();
    (out.join("wrench.csv"), truth)
}

/// Runs `ftloc locate FILE --format json ARGS`: the parsed output and stderr.
fn locate(log: &Path, args: &[&str]) -> (Value, String) {
    let output = ftloc()
        .arg("locate")
        .arg(log)
        .args(["--format", "json"])
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "ftloc locate failed: {stderr}");
    (serde_json::from_slice(&output.stdout).unwrap(), stderr)
}

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

fn m3(v: &Value) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| v[i][j].as_f64().unwrap())
}

/// Largest-singular-value bound of `G - I`: its Frobenius norm.
fn gain_error(truth: &Value, key: &str) -> f64 {
    let g = m3(&truth["sensor_instance"][key]);
    (g - Matrix3::identity()).norm()
}

struct Matched {
    error_m: Vector3<f64>,
    covariance: Matrix3<f64>,
}

/// Matches each truth event with the one contact overlapping it in time and
/// checks times, observability and points (`|error_i| < 4 σ_i + floor`,
/// the cross-talk floor only when `with_floor`); returns the observable
/// matches.
fn check_events(truth: &Value, out: &Value, label: &str, with_floor: bool, check_end: bool) -> Vec<Matched> {
    let events = truth["events"].as_array().unwrap();
    let contacts = out["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), events.len(), "{label}: one contact per event: {out:#}");
    let rate = truth["rate_hz"].as_f64().unwrap();
    let gains = gain_error(truth, "force_gain") + gain_error(truth, "torque_gain");
    let mut matched = Vec::new();
    for (e, c) in events.iter().zip(contacts) {
        let (t0, t1) = (e["t_start"].as_f64().unwrap(), e["t_end"].as_f64().unwrap());
        let (c0, c1) = (c["t_start"].as_f64().unwrap(), c["t_end"].as_f64().unwrap());
        // The force ramps up from and down to zero, so the detector sees the
        // contact only once it stands out of the noise: allow 5 % of the
        // event's length plus 2 samples at each end.
        let slack = 0.05 * (t1 - t0) + 2.0 / rate;
        assert!(
            (c0 - t0).abs() < slack && (!check_end || (c1 - t1).abs() < slack),
            "{label}: times {c0}..{c1} vs truth {t0}..{t1}"
        );
        let observable = e["observable"].as_bool().unwrap();
        assert_eq!(
            c["observable"].as_bool().unwrap(),
            observable,
            "{label}: observability: {c:#}"
        );
        let p = v3(&e["point_in_sensor"]);
        if !observable {
            assert!(
                c["point"].is_null() && c["std"].is_null() && c["covariance"].is_null(),
                "{c:#}"
            );
            continue;
        }
        let p_hat = v3(&c["point"]);
        let std = v3(&c["std"]);
        let spread = c["spread_deg"].as_f64().unwrap().to_radians();
        let floor_m = if with_floor {
            gains * p.norm() / spread.sin()
        } else {
            0.0
        };
        let error_m = p_hat - p;
        for i in 0..3 {
            assert!(
                error_m[i].abs() < 4.0 * std[i] + floor_m,
                "{label}: axis {i}: error {:.3} mm, 4 sigma {:.3} mm + floor {:.3} mm",
                error_m[i] * 1e3,
                4.0 * std[i] * 1e3,
                floor_m * 1e3
            );
        }
        matched.push(Matched {
            error_m,
            covariance: m3(&c["covariance"]),
        });
    }
    matched
}

/// Writes `log` with the simulator's cross-talk and drift undone,
/// `(I + C)⁻¹ (y - d t)` per block, in SI units with the same columns.
fn undistort(log: &Path, truth: &Value, out: &Path) -> PathBuf {
    use ftloc_io::csv_log::{CsvLogReader, CsvOptions};
    let torque_unit = truth["torque_unit"].as_str().unwrap().parse().unwrap();
    let force_unit = truth["force_unit"].as_str().unwrap().parse().unwrap();
    let options = CsvOptions {
        torque_unit,
        force_unit,
        rate_hz: None,
        ..CsvOptions::default()
    };
    let si = &truth["sensor_instance"];
    let gf = m3(&si["force_gain"]).try_inverse().unwrap();
    let gm = m3(&si["torque_gain"]).try_inverse().unwrap();
    let (df, dm) = (v3(&si["drift_force_n_per_s"]), v3(&si["drift_torque_nm_per_s"]));
    let reader = CsvLogReader::open(log, &options).unwrap();
    let mut text = String::from("t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz\n");
    for sample in reader {
        let s = sample.unwrap();
        let f = gf * (s.wrench.force - df * s.time_secs);
        let m = gm * (s.wrench.torque - dm * s.time_secs);
        let q = s
            .world_from_sensor
            .map_or([1.0, 0.0, 0.0, 0.0], |q| [q.w, q.i, q.j, q.k]);
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            s.time_secs, f.x, f.y, f.z, m.x, m.y, m.z, q[0], q[1], q[2], q[3]
        ));
    }
    std::fs::write(out, text).unwrap();
    out.to_path_buf()
}

/// Simulates `scenario` for each seed and locates its events, on the log as
/// written (checked with the cross-talk floor) and on the undistorted log
/// (checked without); returns the matches of the undistorted logs.
fn run_scenario(scenario: &str, seeds: std::ops::Range<u64>, extra: &[&str], check_end: bool) -> Vec<Matched> {
    let dir = tempfile::tempdir().unwrap();
    let mut all = Vec::new();
    for seed in seeds {
        let (log, truth) = simulate(dir.path(), scenario, seed);
        let mut args: Vec<&str> = extra.to_vec();
        if truth["torque_unit"] == "Nmm" {
            args.extend(["--torque-unit", "Nmm"]);
        }
        if truth["force_unit"] == "mN" {
            args.extend(["--force-unit", "mN"]);
        }
        let (out, stderr) = locate(&log, &args);
        assert!(!stderr.contains("panicked"), "{stderr}");
        check_events(&truth, &out, &format!("{scenario} seed {seed}"), true, check_end);

        let clean = undistort(&log, &truth, &dir.path().join(format!("{scenario}-{seed}-clean.csv")));
        let (out, _) = locate(&clean, extra);
        all.extend(check_events(
            &truth,
            &out,
            &format!("{scenario} seed {seed} (undistorted)"),
            false,
            check_end,
        ));
    }
    all
}

/// Mean NEES against the `χ²(3N)/N` band (0.1 % on each side, by the
/// Wilson-Hilferty approximation).
fn check_nees(label: &str, matched: &[Matched]) {
    let n = matched.len() as f64;
    let mean = matched
        .iter()
        .map(|m| m.error_m.dot(&(m.covariance.try_inverse().unwrap() * m.error_m)))
        .sum::<f64>()
        / n;
    let k = 3.0 * n;
    let z = 3.09;
    let q = |z: f64| k * (1.0 - 2.0 / (9.0 * k) + z * (2.0 / (9.0 * k)).sqrt()).powi(3) / n;
    let (low, high) = (q(-z), q(z));
    eprintln!(
        "{label}: {} events, mean NEES {mean:.2}, band [{low:.2}, {high:.2}]",
        matched.len()
    );
    assert!(
        mean > low,
        "{label}: mean NEES {mean:.2} < {low:.2}: the stated covariance is too pessimistic"
    );
    assert!(
        mean < high,
        "{label}: mean NEES {mean:.2} > {high:.2}: the stated covariance is too optimistic"
    );
}

#[test]
fn press_static_pose_with_bias() {
    let m = run_scenario("press", 1..5, &[], true);
    check_nees("press", &m);
}

#[test]
fn impacts_at_7khz() {
    // Event ends are checked in `impact_events_end_on_time`.
    let m = run_scenario("impact", 1..4, &[], false);
    check_nees("impact", &m);
}

#[test]
fn impact_events_end_on_time() {
    run_scenario("impact", 1..4, &[], true);
}

#[test]
fn spikes_and_dropped_samples() {
    let m = run_scenario("spikes", 1..4, &[], true);
    check_nees("spikes", &m);
}

#[test]
fn torque_in_newton_millimetres() {
    let m = run_scenario("nmm", 1..5, &[], true);
    check_nees("nmm", &m);
}

#[test]
fn renamed_columns() {
    run_scenario("renamed-columns", 1..2, &[], true);
}

#[test]
fn parallel_forces_give_only_a_line() {
    let dir = tempfile::tempdir().unwrap();
    let (log, truth) = simulate(dir.path(), "parallel", 1);
    let (out, _) = locate(&log, &[]);
    check_events(&truth, &out, "parallel", true, true);
    // The line of action holds the true point, to within its own noise.
    for (e, c) in truth["events"]
        .as_array()
        .unwrap()
        .iter()
        .zip(out["contacts"].as_array().unwrap())
    {
        let p = v3(&e["point_in_sensor"]);
        let a = v3(&c["line"]["point"]);
        let u = v3(&c["line"]["direction"]);
        let off = (p - a) - u * u.dot(&(p - a));
        assert!(off.norm() < 1e-3, "line misses the point by {:.3} mm", off.norm() * 1e3);
    }
}

/// Writes the truth's payload as a payload JSON file.
fn payload_file(truth: &Value, path: &Path) -> PathBuf {
    std::fs::write(path, truth["payload"].to_string()).unwrap();
    path.to_path_buf()
}

/// Starts, observability and points on the moving wrist with the payload
/// removed. Event ends are not checked here: see the next test.
#[test]
fn moving_wrist_with_payload() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 1..4 {
        let (log, truth) = simulate(dir.path(), "moving-payload", seed);
        let payload = payload_file(&truth, &dir.path().join(format!("payload-{seed}.json")));
        let (out, _) = locate(&log, &["--payload", payload.to_str().unwrap()]);
        check_events(&truth, &out, &format!("moving-payload seed {seed}"), true, false);
    }
}

/// The log has no accelerations: the tool's inertial wrench while the wrist
/// moves after the last press is an event of its own, which must not keep
/// the press open (before issue 9 it did: seed 1 ended at 6.886 s, not 5.9 s).
#[test]
fn moving_wrist_event_ends() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 1..4 {
        let (log, truth) = simulate(dir.path(), "moving-payload", seed);
        let payload = payload_file(&truth, &dir.path().join(format!("payload-{seed}.json")));
        let (out, _) = locate(&log, &["--payload", payload.to_str().unwrap()]);
        check_events(&truth, &out, &format!("moving-payload seed {seed}"), true, true);
    }
}

#[test]
fn second_contact_is_flagged() {
    let dir = tempfile::tempdir().unwrap();
    let (log, truth) = simulate(dir.path(), "second-contact", 1);
    let (out, _) = locate(&log, &[]);
    let contacts = out["contacts"].as_array().unwrap();
    let events = truth["events"].as_array().unwrap();
    assert_eq!(contacts.len(), events.len(), "{out:#}");
    for (e, c) in events.iter().zip(contacts) {
        let flags: Vec<&str> = c["flags"]
            .as_array()
            .map_or(vec![], |f| f.iter().filter_map(Value::as_str).collect());
        let single = e["single_contact"].as_bool().unwrap();
        let flagged = flags.contains(&"second_contact_or_torsion") || flags.contains(&"outliers");
        assert_eq!(flagged, !single, "event at {}: flags {flags:?}", e["t_start"]);
    }
}
