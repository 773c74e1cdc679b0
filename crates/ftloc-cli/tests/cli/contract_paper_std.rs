//! CONTRACT.md: `std` and `covariance` "must be honest" for every method.
//! Regression: `--method paper` reported a 1-sigma of 10-90 mm for errors
//! of 0.2-2 mm, because the baseline-uncertainty term (pipeline stage 8)
//! used the paper covariance `H⁻¹ + d dᵀ` as the sensitivity `C = H⁻¹`.

use assert_cmd::Command;
use serde_json::Value;

const TRUTH_M: [f64; 3] = [0.012, -0.018, 0.14];

/// 1 kHz; 0.5 s quiet, a 1 s press whose direction sweeps a 25° cone twice,
/// 0.5 s quiet; Gaussian noise 0.05 N / 0.002 N*m and a constant bias.
fn log() -> String {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut gauss = move || (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
    let p = TRUTH_M;
    let bias = [0.3, -0.2, 0.5, 0.01, -0.005, 0.02];
    let half_cone = 12.5_f64.to_radians();
    let mut s = String::from("t,fx,fy,fz,tx,ty,tz\n");
    for i in 0..2000 {
        let t = i as f64 * 1e-3;
        let mut f = [0.0; 3];
        if (0.5..1.5).contains(&t) {
            let u = t - 0.5;
            let magnitude = 15.0 * (std::f64::consts::PI * u).sin();
            let turn = 2.0 * std::f64::consts::TAU * u;
            f = [
                magnitude * half_cone.sin() * turn.cos(),
                magnitude * half_cone.sin() * turn.sin(),
                -magnitude * half_cone.cos(),
            ];
        }
        let m = [
            p[1] * f[2] - p[2] * f[1],
            p[2] * f[0] - p[0] * f[2],
            p[0] * f[1] - p[1] * f[0],
        ];
        let mut row = vec![format!("{t}")];
        for k in 0..3 {
            row.push(format!("{}", f[k] + bias[k] + 0.05 * gauss()));
        }
        for k in 0..3 {
            row.push(format!("{}", m[k] + bias[3 + k] + 0.002 * gauss()));
        }
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

fn contact(path: &std::path::Path, method: &str) -> Value {
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .args(["locate", path.to_str().unwrap(), "--format", "json", "--method", method])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let contacts = v["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 1, "{v}");
    assert_eq!(contacts[0]["observable"], true);
    contacts[0].clone()
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
}

#[test]
fn paper_std_is_the_least_squares_std_plus_the_search_offset() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("press.csv");
    std::fs::write(&path, log()).unwrap();
    let lsq = contact(&path, "lsq");
    let paper = contact(&path, "paper");
    let (lsq_point, lsq_std) = (vec3(&lsq["point"]), vec3(&lsq["std"]));
    let (paper_point, paper_std) = (vec3(&paper["point"]), vec3(&paper["std"]));
    for k in 0..3 {
        // docs (paper.rs): covariance = H⁻¹ + d dᵀ, d = paper - lsq point;
        // a factor 2 covers the difference between paper's internal H⁻¹ and
        // lsq's reported covariance (both with the baseline term).
        let offset = paper_point[k] - lsq_point[k];
        let bound = 2.0 * (lsq_std[k].powi(2) + offset.powi(2)).sqrt();
        assert!(
            paper_std[k] <= bound,
            "axis {k}: paper std {} m > 2 sqrt(lsq std² + d²) = {bound} m",
            paper_std[k]
        );
        // And still covers the true error (5 sigma: p = 6e-7 per axis).
        let error = (paper_point[k] - TRUTH_M[k]).abs();
        assert!(
            error <= 5.0 * paper_std[k],
            "axis {k}: error {error} m > 5 std {} m",
            paper_std[k]
        );
    }
}
