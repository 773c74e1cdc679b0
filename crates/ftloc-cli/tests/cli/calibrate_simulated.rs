//! `ftloc calibrate` on `ftloc simulate static-poses` logs: the payload is
//! recovered (mass within 0.5 %, centre of mass within 0.5 mm, biases
//! within 3 noise standard deviations of one sample), the stated
//! uncertainties cover the errors, and the output loads with
//! `ftloc locate --payload`.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use nalgebra::Vector3;
use serde_json::Value;

fn ftloc() -> Command {
    Command::cargo_bin("ftloc").expect("the ftloc binary is built")
}

fn simulate(dir: &Path, scenario: &str, seed: u64) -> (PathBuf, Value) {
    let out = dir.join(format!("{scenario}-{seed}"));
    ftloc()
        .args(["simulate", scenario, "--seed", &seed.to_string(), "--out"])
        .arg(&out)
        .assert()
        .success();
    let truth = serde_json::from_slice(&std::fs::read(out.join("truth.json")).unwrap()).unwrap();
    (out.join("wrench.csv"), truth)
}

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

fn calibrate(log: &Path, args: &[&str]) -> Value {
    let output = ftloc().arg("calibrate").arg(log).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    serde_json::from_slice(&output.stdout).unwrap()
}

#[test]
fn recovers_the_simulated_payload() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 1..4 {
        let (log, truth) = simulate(dir.path(), "static-poses", seed);
        let fit = calibrate(&log, &["--format", "json"]);
        let p = &truth["payload"];
        let label = format!("seed {seed}");

        let (mass, mass_true) = (fit["mass_kg"].as_f64().unwrap(), p["mass_kg"].as_f64().unwrap());
        assert!(
            ((mass - mass_true) / mass_true).abs() < 0.005,
            "{label}: mass {mass} vs {mass_true}"
        );
        let com_err = v3(&fit["com_m"]) - v3(&p["com_m"]);
        assert!(com_err.amax() < 0.5e-3, "{label}: centre of mass off by {com_err:?} m");

        let noise_f = v3(&truth["noise_std"]["force_n"]);
        let noise_m = v3(&truth["noise_std"]["torque_nm"]);
        let bias_f = v3(&fit["force_bias_n"]) - v3(&p["force_bias_n"]);
        let bias_m = v3(&fit["torque_bias_nm"]) - v3(&p["torque_bias_nm"]);
        for i in 0..3 {
            assert!(
                bias_f[i].abs() < 3.0 * noise_f[i],
                "{label}: force bias axis {i} off by {}",
                bias_f[i]
            );
            assert!(
                bias_m[i].abs() < 3.0 * noise_m[i],
                "{label}: torque bias axis {i} off by {}",
                bias_m[i]
            );
        }

        // The stated one-sigma uncertainties cover the mass and centre of
        // mass errors at 4 sigma.
        let f = &fit["fit"];
        assert!(
            (mass - mass_true).abs() < 4.0 * f["std_mass_kg"].as_f64().unwrap(),
            "{label}: {f}"
        );
        let std_com = v3(&f["std_com_m"]);
        for i in 0..3 {
            assert!(
                com_err[i].abs() < 4.0 * std_com[i],
                "{label}: com axis {i}: {} vs std {}",
                com_err[i],
                std_com[i]
            );
        }
        assert_eq!(
            f["poses"].as_u64().unwrap(),
            truth["still_intervals"].as_array().unwrap().len() as u64
        );
        assert_eq!(v3(&fit["gravity_world"]), Vector3::new(0.0, 0.0, -9.80665));
    }
}

fn locate_with_payload(log: &Path, payload: &Path) -> Value {
    let located = ftloc()
        .arg("locate")
        .arg(log)
        .args(["--format", "json", "--payload"])
        .arg(payload)
        .output()
        .unwrap();
    assert!(located.status.success(), "{}", String::from_utf8_lossy(&located.stderr));
    serde_json::from_slice(&located.stdout).unwrap()
}

#[test]
fn output_loads_as_a_payload_for_locate() {
    let dir = tempfile::tempdir().unwrap();
    let (log, truth) = simulate(dir.path(), "static-poses", 7);
    let output = ftloc()
        .arg("calibrate")
        .arg(&log)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(output.status.success());
    let payload = dir.path().join("payload.json");
    std::fs::write(&payload, &output.stdout).unwrap();
    let true_payload = dir.path().join("true-payload.json");
    std::fs::write(&true_payload, truth["payload"].to_string()).unwrap();
    // The log has no contact, but the moves between the poses carry inertial
    // wrenches that a static payload does not explain: whatever events they
    // make, the calibrated payload gives the same ones as the true payload.
    let with_fit = locate_with_payload(&log, &payload);
    let with_truth = locate_with_payload(&log, &true_payload);
    let times = |v: &Value| -> Vec<f64> {
        v["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["t_start"].as_f64().unwrap())
            .collect()
    };
    let (a, b) = (times(&with_fit), times(&with_truth));
    assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 0.05), "{a:?} vs {b:?}");
}

#[test]
fn table_report_for_people() {
    let dir = tempfile::tempdir().unwrap();
    let (log, _) = simulate(dir.path(), "static-poses", 1);
    let output = ftloc()
        .arg("calibrate")
        .arg(&log)
        .args(["--format", "table"])
        .output()
        .unwrap();
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        text.contains("mass") && text.contains("centre of mass") && text.contains("condition number"),
        "{text}"
    );
}

#[test]
fn too_few_poses_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (log, _) = simulate(dir.path(), "static-poses", 1);
    // Keep the first two static poses only (the log's first 3 s).
    let text = std::fs::read_to_string(&log).unwrap();
    let short: String = text
        .lines()
        .filter(|l| {
            l.starts_with('#')
                || l.starts_with('t')
                || l.split(',')
                    .next()
                    .and_then(|t| t.parse::<f64>().ok())
                    .is_some_and(|t| t < 3.0)
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let short_log = dir.path().join("two-poses.csv");
    std::fs::write(&short_log, short).unwrap();
    let output = ftloc().arg("calibrate").arg(&short_log).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("two-poses.csv") && stderr.contains("cannot identify the payload"),
        "{stderr}"
    );
}
