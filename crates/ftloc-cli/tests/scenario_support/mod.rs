//! What the scenario tests (`locate_scenarios.rs`, `motion_scenarios.rs`)
//! share: running the binary, reading its JSON, and the family-wise bounds
//! of their statistical checks.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

/// Family-wise false-alarm probability of a log's checks: each of `n`
/// contacts is tested at `FAMILY_ALPHA / n` (Bonferroni).
pub const FAMILY_ALPHA: f64 = 1e-3;

pub fn ftloc() -> Command {
    Command::cargo_bin("ftloc").expect("the ftloc binary is built")
}

pub fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

pub fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(f(&v[0]), f(&v[1]), f(&v[2]))
}

pub fn m3(v: &Value) -> Matrix3<f64> {
    Matrix3::from_fn(|a, b| f(&v[a][b]))
}

pub fn overlaps(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 <= b.1 && a.1 >= b.0
}

/// `P(χ²(dof) ≤ x)`: the regularised lower incomplete gamma `P(dof/2, x/2)`
/// by its power series (`dof` 1 or 3 here).
pub fn chi2_cdf(dof: u32, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let a = f64::from(dof) / 2.0;
    let y = x / 2.0;
    // ln Γ(a + 1) for a half-integer a: Γ(1/2) = √π, Γ(z + 1) = z Γ(z).
    let (mut ln_gamma, mut z) = (0.5 * std::f64::consts::PI.ln(), 0.5);
    while z < a + 1.0 - 1e-9 {
        ln_gamma += z.ln();
        z += 1.0;
    }
    let (mut sum, mut term, mut n) = (1.0, 1.0, 1.0);
    while term > sum * 1e-17 {
        term *= y / (a + n);
        sum += term;
        n += 1.0;
    }
    ((-y + a * y.ln() - ln_gamma).exp() * sum).min(1.0)
}

/// The `x` with `P(χ²(dof) > x) = tail`, by bisection.
pub fn chi2_upper_quantile(dof: u32, tail: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 200.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if 1.0 - chi2_cdf(dof, mid) > tail {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `(NEES bound, per-axis |z| bound)` for a log of `n` contacts at the
/// family-wise level (module docs).
pub fn per_contact_bounds(n: usize) -> (f64, f64) {
    let n = n.max(1) as f64;
    let nees = chi2_upper_quantile(3, FAMILY_ALPHA / n);
    let z = chi2_upper_quantile(1, FAMILY_ALPHA / (3.0 * n)).sqrt();
    (nees, z)
}

/// `ftloc simulate SCENARIO --seed N --out DIR`: the folder and the truth.
pub fn simulate(dir: &Path, scenario: &str, seed: u64) -> (PathBuf, Value) {
    let out = dir.join(format!("{scenario}-{seed}"));
    ftloc()
        .args(["simulate", scenario, "--seed", &seed.to_string(), "--out"])
        .arg(&out)
        .assert()
        .success();
    let truth = serde_json::from_slice(&std::fs::read(out.join("truth.json")).unwrap()).unwrap();
    (out, truth)
}

/// `ftloc ARGS --format json`: the JSON on stdout (the command must succeed
/// and not panic).
pub fn run_json(args: &[&str], file: &Path) -> Value {
    let output = ftloc()
        .arg(args[0])
        .arg(file)
        .args(&args[1..])
        .args(["--format", "json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "ftloc {args:?} {} failed: {stderr}",
        file.display()
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    serde_json::from_slice(&output.stdout).unwrap()
}
