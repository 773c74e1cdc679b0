//! `ftloc locate` output formats and flags as CONTRACT.md fixes them, on a
//! small generated log with one press at (10, -20, 150) mm.

use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;

/// 1 kHz, 1.5 s, one press whose direction turns (deterministic noise);
/// `time` false: no time column (for `--rate`); `nmm`: torque in N*mm.
fn log(time: bool, nmm: bool) -> String {
    let mut state: u64 = 0x853c_49e6_748f_ea9b;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut gauss = move || (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
    let p = [0.01, -0.02, 0.15];
    let scale = if nmm { 1000.0 } else { 1.0 };
    let mut s = String::from(if time {
        "t,fx,fy,fz,tx,ty,tz\n"
    } else {
        "fx,fy,fz,tx,ty,tz\n"
    });
    for i in 0..1500 {
        let t = i as f64 * 1e-3;
        let mut f = [0.0; 3];
        if (0.5..1.0).contains(&t) {
            let a = std::f64::consts::PI * (t - 0.5) / 0.5;
            let turn = std::f64::consts::TAU * (t - 0.5) / 0.5;
            f = [3.0 * a.sin() * turn.cos(), 3.0 * a.sin() * turn.sin(), -10.0 * a.sin()];
        }
        let m = [
            p[1] * f[2] - p[2] * f[1],
            p[2] * f[0] - p[0] * f[2],
            p[0] * f[1] - p[1] * f[0],
        ];
        let mut row: Vec<String> = Vec::new();
        if time {
            row.push(format!("{t:.3}"));
        }
        row.extend(f.iter().map(|v| format!("{:.5}", v + 0.02 * gauss())));
        row.extend(m.iter().map(|v| format!("{:.6}", (v + 0.002 * gauss()) * scale)));
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

fn run(path: &Path, args: &[&str]) -> (String, String) {
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .arg("locate")
        .arg(path)
        .args(args)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    (stdout, stderr)
}

fn json(path: &Path, args: &[&str]) -> Value {
    let mut all = vec!["--format", "json"];
    all.extend_from_slice(args);
    serde_json::from_str(&run(path, &all).0).unwrap()
}

/// The one contact's point, checked within 4 of its own sigmas of the truth.
fn check_point(out: &Value) {
    let contacts = out["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 1, "{out:#}");
    let c = &contacts[0];
    let truth = [0.01, -0.02, 0.15];
    for (i, &t) in truth.iter().enumerate() {
        let (p, s) = (c["point"][i].as_f64().unwrap(), c["std"][i].as_f64().unwrap());
        assert!((p - t).abs() < 4.0 * s, "axis {i}: {p} vs {t}, std {s}");
    }
    assert!((c["t_start"].as_f64().unwrap() - 0.5).abs() < 0.03, "{c}");
    assert!((c["t_end"].as_f64().unwrap() - 1.0).abs() < 0.03, "{c}");
}

#[test]
fn json_has_the_contract_fields() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    std::fs::write(&path, log(true, false)).unwrap();
    let out = json(&path, &[]);
    assert_eq!(out["frame"], "sensor");
    assert_eq!(
        out["units"],
        serde_json::json!({"time": "s", "length": "m", "force": "N", "torque": "N*m"})
    );
    assert_eq!(out["method"], "robust");
    let c = &out["contacts"][0];
    for key in [
        "t_start",
        "t_end",
        "samples",
        "observable",
        "point",
        "std",
        "covariance",
        "line",
        "residual_rms",
        "peak_force",
        "spread_deg",
    ] {
        assert!(c.get(key).is_some(), "missing {key}: {c}");
    }
    assert_eq!(c["covariance"].as_array().unwrap().len(), 3);
    assert_eq!(c["line"]["direction"].as_array().unwrap().len(), 3);
    check_point(&out);
}

#[test]
fn every_method_runs_and_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    std::fs::write(&path, log(true, false)).unwrap();
    for method in ["lsq", "robust", "paper"] {
        let out = json(&path, &["--method", method]);
        assert_eq!(out["method"], method);
        assert_eq!(out["contacts"].as_array().unwrap().len(), 1, "{method}: {out:#}");
    }
    check_point(&json(&path, &["--method", "lsq"]));
}

#[test]
fn rate_and_units_flags() {
    let dir = tempfile::tempdir().unwrap();
    let no_time = dir.path().join("no-time.csv");
    std::fs::write(&no_time, log(false, false)).unwrap();
    check_point(&json(&no_time, &["--rate", "1000"]));
    let nmm = dir.path().join("nmm.csv");
    std::fs::write(&nmm, log(true, true)).unwrap();
    check_point(&json(&nmm, &["--torque-unit", "Nmm"]));
}

#[test]
fn table_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    std::fs::write(&path, log(true, false)).unwrap();
    let (table, _) = run(&path, &[]);
    assert!(table.contains("1 contact found"), "{table}");
    assert!(table.contains("x (mm)  y (mm)  z (mm)"), "{table}");
    assert!(table.contains("Points are in the sensor frame"), "{table}");
    let (csv, _) = run(&path, &["--format", "csv"]);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 2, "{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let row: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(header.len(), row.len());
    let x = header.iter().position(|h| *h == "x_m").unwrap();
    let p: f64 = row[x].parse().unwrap();
    assert!((p - 0.01).abs() < 1e-3, "{csv}");
}

#[test]
fn no_contact_is_success() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("quiet.csv");
    let quiet: String = log(true, false)
        .lines()
        .enumerate()
        .filter(|(i, _)| *i == 0 || *i <= 400)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    std::fs::write(&path, quiet).unwrap();
    let out = json(&path, &[]);
    assert_eq!(out["contacts"].as_array().unwrap().len(), 0);
    let (table, _) = run(&path, &[]);
    assert!(table.contains("0 contacts found"), "{table}");
}
