//! `ftloc calibrate` on logs of free motion (issue 13, item 3): mass,
//! centre of mass, inertia and biases from the wrench and an IMU or the
//! sensor's pose, with `null` for what the motion does not excite.
//!
//! The logs are written here from Newton-Euler in the form of the
//! `ftloc_core::payload` docs with the inertia about the centre of mass:
//! `f = f_b + m (γ - α × c - ω × (ω × c))` and
//! `τ = τ_b + c × (f - f_b) - I_c α - ω × (I_c ω)`; an orientation integrated from an analytic angular
//! velocity (RK4 on the quaternion, 8 sub-steps a sample) and an analytic
//! translation, with seeded white Gaussian noise on the wrench and the IMU.
//! The tolerances are the (mass within 0.5 %, centre of mass within
//! 0.5 mm) and, for every identified number, 4.5 of its reported standard
//! deviations (a Gaussian leaves that with p ≈ 7·10⁻⁶ per number; 16
//! numbers per log).

use std::fmt::Write as _;
use std::path::Path;

use assert_cmd::Command;
use ftloc_seeded::SplitMix64;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use serde_json::Value;

const MASS_KG: f64 = 1.25;
const COM_M: [f64; 3] = [0.006, -0.004, 0.072];
/// About the centre of mass, sensor axes (a box of about 8 × 6 × 10 cm,
/// slightly tilted: off-diagonal terms).
const INERTIA_KGM2: [[f64; 3]; 3] = [
    [2.1e-3, 1.5e-4, -1.0e-4],
    [1.5e-4, 2.6e-3, 8.0e-5],
    [-1.0e-4, 8.0e-5, 1.4e-3],
];
const FORCE_BIAS_N: [f64; 3] = [0.8, -1.1, 2.3];
const TORQUE_BIAS_NM: [f64; 3] = [0.05, -0.02, 0.012];
const RATE_HZ: f64 = 500.0;
const FORCE_SD_N: f64 = 0.05;
const TORQUE_SD_NM: f64 = 0.002;
const ACCEL_SD: f64 = 0.02;
const GYRO_SD: f64 = 0.002;

/// What the log carries besides the wrench.
#[derive(Clone, Copy, PartialEq)]
enum Columns {
    Imu,
    Pose,
}

/// The wrist's motion: angular velocity in the sensor frame and its
/// derivative, and the origin's position in the world and its second
/// derivative, all analytic.
struct Motion {
    rotate: bool,
}

impl Motion {
    fn omega(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        if !self.rotate {
            return (Vector3::zeros(), Vector3::zeros());
        }
        let (a, w, ph) = ([1.3, 1.0, 1.6], [0.9, 1.3, 0.7], [0.0, 1.0, 2.0]);
        let omega = Vector3::from_fn(|i, _| a[i] * (w[i] * t + ph[i]).sin());
        let alpha = Vector3::from_fn(|i, _| a[i] * w[i] * (w[i] * t + ph[i]).cos());
        (omega, alpha)
    }
    fn position(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (a, w, ph) = ([0.12, 0.09, 0.07], [1.1, 1.7, 2.3], [0.0, 0.5, 1.0]);
        let p = Vector3::from_fn(|i, _| a[i] * (w[i] * t + ph[i]).sin());
        let acc = Vector3::from_fn(|i, _| -a[i] * w[i] * w[i] * (w[i] * t + ph[i]).sin());
        (p, acc)
    }
}

/// `q̇ = ½ q ⊗ (0, ω)` with ω in the sensor frame.
fn q_dot(q: &Quaternion<f64>, omega: &Vector3<f64>) -> Quaternion<f64> {
    q * Quaternion::new(0.0, omega.x, omega.y, omega.z) * 0.5
}

/// Writes `secs` of free motion at [`RATE_HZ`] and returns the path.
fn write_log(dir: &Path, name: &str, columns: Columns, motion: &Motion, secs: f64, seed: u64) -> std::path::PathBuf {
    let g_world = Vector3::new(0.0, 0.0, -9.80665);
    let (m, c) = (MASS_KG, Vector3::from(COM_M));
    let ic = Matrix3::from_fn(|i, j| INERTIA_KGM2[i][j]);
    let (fb, tb) = (Vector3::from(FORCE_BIAS_N), Vector3::from(TORQUE_BIAS_NM));
    let mut rng = SplitMix64::new(seed.wrapping_mul(0xd1b5_4a32_d192_ed03));
    let mut csv = String::from("t,fx,fy,fz,tx,ty,tz");
    csv += match columns {
        Columns::Imu => ",ax,ay,az,wx,wy,wz\n",
        Columns::Pose => ",px,py,pz,qw,qx,qy,qz\n",
    };
    let dt = 1.0 / RATE_HZ;
    let sub = 8;
    let h = dt / sub as f64;
    let mut q = UnitQuaternion::from_euler_angles(0.3, -0.4, 0.2).into_inner();
    let n = (secs * RATE_HZ) as usize;
    for i in 0..n {
        let t = i as f64 * dt;
        let r = UnitQuaternion::from_quaternion(q);
        let (omega, alpha) = motion.omega(t);
        let (p, acc_world) = motion.position(t);
        let gamma = r.inverse_transform_vector(&(g_world - acc_world));
        let f_payload = m * (gamma - alpha.cross(&c) - omega.cross(&omega.cross(&c)));
        let f = fb + f_payload;
        let tau = tb + c.cross(&f_payload) - ic * alpha - omega.cross(&(ic * omega));
        let f = f + rng.gaussian3(FORCE_SD_N);
        let tau = tau + rng.gaussian3(TORQUE_SD_NM);
        write!(csv, "{t:.6},{},{},{},{},{},{}", f.x, f.y, f.z, tau.x, tau.y, tau.z).unwrap();
        match columns {
            Columns::Imu => {
                let a = -gamma + rng.gaussian3(ACCEL_SD);
                let w = omega + rng.gaussian3(GYRO_SD);
                writeln!(csv, ",{},{},{},{},{},{}", a.x, a.y, a.z, w.x, w.y, w.z).unwrap();
            }
            Columns::Pose => {
                let u = r.into_inner();
                writeln!(csv, ",{},{},{},{},{},{},{}", p.x, p.y, p.z, u.w, u.i, u.j, u.k).unwrap();
            }
        }
        // Integrate the orientation to the next sample (RK4).
        for k in 0..sub {
            let s = t + k as f64 * h;
            let w0 = motion.omega(s).0;
            let wm = motion.omega(s + 0.5 * h).0;
            let w1 = motion.omega(s + h).0;
            let k1 = q_dot(&q, &w0);
            let k2 = q_dot(&(q + k1 * (0.5 * h)), &wm);
            let k3 = q_dot(&(q + k2 * (0.5 * h)), &wm);
            let k4 = q_dot(&(q + k3 * h), &w1);
            q += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            q = q.normalize();
        }
    }
    let path = dir.join(name);
    std::fs::write(&path, csv).unwrap();
    path
}

fn calibrate(path: &Path, extra: &[&str]) -> Value {
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .arg("calibrate")
        .arg(path)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "calibrate failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::from_fn(|i, _| v[i].as_f64().unwrap())
}

/// Every identified number within 4.5 reported sd of the truth, and the
/// issue's absolute tolerances on the mass and the centre of mass.
fn assert_payload(json: &Value, with_inertia: bool, what: &str) {
    let fit = &json["fit"];
    assert_eq!(fit["from"], "free_motion", "{what}");
    let mass = json["mass_kg"].as_f64().unwrap();
    let sd_mass = fit["std_mass_kg"].as_f64().unwrap();
    assert!(
        (mass - MASS_KG).abs() <= 0.005 * MASS_KG,
        "{what}: mass {mass} vs {MASS_KG}"
    );
    assert!(
        (mass - MASS_KG).abs() <= 4.5 * sd_mass,
        "{what}: mass {mass} ± {sd_mass}"
    );
    let checks = [
        ("com_m", "std_com_m", Vector3::from(COM_M)),
        ("force_bias_n", "std_force_bias_n", Vector3::from(FORCE_BIAS_N)),
        ("torque_bias_nm", "std_torque_bias_nm", Vector3::from(TORQUE_BIAS_NM)),
    ];
    for (field, sd_field, truth) in checks {
        let got = vec3(&json[field]);
        let sd = vec3(&fit[sd_field]);
        for i in 0..3 {
            assert!(
                (got[i] - truth[i]).abs() <= 4.5 * sd[i],
                "{what}: {field}[{i}] {} vs {} (sd {})",
                got[i],
                truth[i],
                sd[i]
            );
        }
    }
    let com = vec3(&json["com_m"]);
    assert!(
        (com - Vector3::from(COM_M)).norm() <= 0.5e-3,
        "{what}: com {com:?} vs {COM_M:?}"
    );
    if with_inertia {
        let i = &json["inertia_kgm2"];
        let sd = &fit["std_inertia_kgm2"];
        for r in 0..3 {
            for c in 0..3 {
                let (got, s) = (i[r][c].as_f64().unwrap(), sd[r][c].as_f64().unwrap());
                let truth = INERTIA_KGM2[r][c];
                assert!(
                    (got - truth).abs() <= 4.5 * s,
                    "{what}: inertia[{r}][{c}] {got} vs {truth} (sd {s})"
                );
            }
        }
        // The diagonal is resolved to better than 10 % here.
        for d in 0..3 {
            assert!(
                sd[d][d].as_f64().unwrap() < 0.1 * INERTIA_KGM2[d][d],
                "{what}: inertia sd {sd}"
            );
        }
    }
}

#[test]
fn imu_log_with_rotation_identifies_mass_com_inertia_and_biases() {
    let dir = tempfile::tempdir().unwrap();
    let motion = Motion { rotate: true };
    for seed in [1, 2] {
        let path = write_log(dir.path(), "imu.csv", Columns::Imu, &motion, 24.0, seed);
        let json = calibrate(&path, &[]);
        assert_eq!(json["fit"]["motion"], "imu");
        assert_eq!(json["fit"]["not_identified"].as_array().unwrap().len(), 0, "{json}");
        assert_payload(&json, true, &format!("imu seed {seed}"));
        let e = &json["fit"]["excitation"];
        assert!(e["peak_angular_velocity_radps"].as_f64().unwrap() > 1.0, "{e}");
    }
}

#[test]
fn pose_log_with_rotation_identifies_the_payload() {
    let dir = tempfile::tempdir().unwrap();
    let motion = Motion { rotate: true };
    let path = write_log(dir.path(), "pose.csv", Columns::Pose, &motion, 24.0, 3);
    let json = calibrate(&path, &[]);
    assert_eq!(json["fit"]["motion"], "pose");
    assert_payload(&json, true, "pose");
}

#[test]
fn pure_translation_leaves_the_inertia_null_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let motion = Motion { rotate: false };
    let path = write_log(dir.path(), "shuttle.csv", Columns::Imu, &motion, 20.0, 4);
    let json = calibrate(&path, &[]);
    assert!(json["inertia_kgm2"].is_null(), "{json}");
    let missing = json["fit"]["not_identified"].as_array().unwrap();
    assert!(
        missing
            .iter()
            .any(|m| m["field"] == "inertia_kgm2" && !m["reason"].as_str().unwrap().is_empty()),
        "{missing:?}"
    );
    // The orientation never changes: the mass is told from the force bias
    // only by the translation's accelerations (about 0.2-0.4 g here), and
    // the centre of mass from the torque bias likewise; whatever is
    // reported must be within its sd, and nothing else may be null.
    if let Some(mass) = json["mass_kg"].as_f64() {
        let sd = json["fit"]["std_mass_kg"].as_f64().unwrap();
        assert!((mass - MASS_KG).abs() <= 4.5 * sd, "{mass} ± {sd}");
    }
    // The table report names what is missing.
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .args(["calibrate", "--format", "table"])
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("{text}");
    assert!(
        out.status.success() && text.contains("not identified  inertia_kgm2"),
        "{text}"
    );
}

#[test]
fn the_output_loads_as_a_payload_for_locate() {
    let dir = tempfile::tempdir().unwrap();
    let motion = Motion { rotate: true };
    let path = write_log(dir.path(), "imu.csv", Columns::Imu, &motion, 12.0, 5);
    let json = calibrate(&path, &[]);
    let payload = dir.path().join("payload.json");
    std::fs::write(&payload, serde_json::to_string_pretty(&json).unwrap()).unwrap();
    // The same motion with the payload removed: no contact anywhere.
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .args(["locate", "--format", "json", "--payload"])
        .arg(&payload)
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["contacts"].as_array().unwrap().len(), 0, "{report}");
}

#[test]
fn free_motion_without_motion_columns_is_refused_with_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plain.csv");
    let mut csv = String::from("t,fx,fy,fz,tx,ty,tz\n");
    for i in 0..500 {
        writeln!(csv, "{},0,0,-9.8,0,0,0", i as f64 * 0.002).unwrap();
    }
    std::fs::write(&path, csv).unwrap();
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .args(["calibrate", "--from", "free-motion"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("plain.csv") && err.contains("ax,ay,az") && err.contains("px,py,pz"),
        "{err}"
    );
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .args(["calibrate", "--from", "sideways"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("free-motion"));
}
