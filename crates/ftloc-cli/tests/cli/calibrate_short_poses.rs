//! `ftloc calibrate` on still stretches shorter than the old fixed 0.5 s:
//! a pose is decided by its samples, and a refusal says what was found and
//! which flag would take it.

use std::fmt::Write as _;
use std::path::Path;

use assert_cmd::Command;
use nalgebra::{UnitQuaternion, Vector3};

const MASS_KG: f64 = 0.9;
const COM_M: [f64; 3] = [0.005, -0.004, 0.07];

/// Nine static poses of `pose_secs` at 1 kHz, 0.2 s of rotation between
/// them; deterministic noise of about 0.02 N and 0.0005 N*m.
fn write_log(path: &Path, pose_secs: f64) {
    let g = Vector3::new(0.0, 0.0, -9.80665);
    let c = Vector3::from(COM_M);
    let poses: Vec<UnitQuaternion<f64>> = (0..9)
        .map(|k| {
            UnitQuaternion::from_euler_angles(
                0.5 * ((k % 3) as f64 - 1.0),
                0.4 * ((k / 3) as f64 - 1.0),
                0.3 * k as f64,
            )
        })
        .collect();
    let mut csv = String::from("t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz\n");
    let mut t = 0.0;
    let mut i = 0u64;
    let mut noise = |scale: f64| {
        i += 1;
        let x = ((i.wrapping_mul(2_654_435_761) % 10_007) as f64 / 10_007.0 - 0.5) * 3.46;
        x * scale
    };
    for (k, q) in poses.iter().enumerate() {
        let next = poses.get(k + 1).copied().unwrap_or(*q);
        let steps = (pose_secs * 1000.0) as usize + if k + 1 < poses.len() { 200 } else { 0 };
        for j in 0..steps {
            let s = j as f64 / 1000.0;
            let r = if s < pose_secs {
                *q
            } else {
                q.slerp(&next, (s - pose_secs) / 0.2)
            };
            let weight = MASS_KG * r.inverse_transform_vector(&g);
            let torque = c.cross(&weight);
            let _ = writeln!(
                csv,
                "{t:.3},{},{},{},{},{},{},{},{},{},{}",
                weight.x + noise(0.02),
                weight.y + noise(0.02),
                weight.z + noise(0.02),
                torque.x + noise(0.0005),
                torque.y + noise(0.0005),
                torque.z + noise(0.0005),
                r.w,
                r.i,
                r.j,
                r.k
            );
            t += 0.001;
        }
    }
    std::fs::write(path, csv).unwrap();
}

#[test]
fn nine_poses_of_0_4_s_at_1_khz_are_enough() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("poses.csv");
    write_log(&log, 0.4);
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .args(["calibrate", log.to_str().unwrap(), "--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["fit"]["poses"].as_u64(), Some(9), "{json:#}");
    let mass = json["mass_kg"].as_f64().unwrap();
    assert!((mass - MASS_KG).abs() < 0.005 * MASS_KG, "{mass}");
    for (k, c) in COM_M.iter().enumerate() {
        let got = json["com_m"][k].as_f64().unwrap();
        assert!((got - c).abs() < 5e-4, "com {k}: {got} vs {c}");
    }
}

#[test]
fn poses_too_short_are_refused_with_what_was_found_and_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("short.csv");
    // 0.12 s still: 20 samples after the 0.1 s settling time, 50 needed.
    write_log(&log, 0.12);
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .args(["calibrate", log.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("9 still stretch(es) too short"), "{stderr}");
    assert!(stderr.contains("--min-pose-samples"), "{stderr}");
    // The flag it names takes them.
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .args([
            "calibrate",
            log.to_str().unwrap(),
            "--settle-secs",
            "0.05",
            "--min-pose-samples",
            "20",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}
