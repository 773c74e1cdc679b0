//! `ftloc locate` on contacts simulated by a physics engine: MuJoCo
//! (scripts/mujoco_contacts.py, in a venv made under `target/mujoco-venv`
//! from scripts/requirements-mujoco.txt, or the Python that
//! `FTLOC_MUJOCO_PYTHON` names). A pusher presses six points on a box tool
//! and its finger and circles while pressed, so that friction turns the
//! contact force; MuJoCo's own force/torque sensor at the wrist gives the
//! wrench, its contacts the truth (module docs of the script). Nothing of
//! ftloc's simulator is involved.
//!
//! Checked for each method (robust, lsq, paper) on seeds 1 and 2: every
//! MuJoCo contact is reported exactly once and nothing else is, each report
//! is observable, and each axis of its error is within the truth's own
//! spread plus the family-wise Gaussian bound times the reported standard
//! deviation (`scenario_support::per_contact_bounds`). The truth is the
//! force-weighted mean of MuJoCo's `contact.pos` over the contact; the
//! contact creeps under MuJoCo's soft friction while the pusher circles,
//! by a force-weighted RMS of 0.06-0.1 mm (`spread_m`), so a point fixed by
//! the whole wrench history can differ from that mean by about as much.

mod scenario_support;
mod venv_support;

use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use scenario_support::{f, overlaps, per_contact_bounds, run_json, v3};
use serde_json::Value;
use venv_support::{Venv, repo_root};

fn mujoco_python() -> std::path::PathBuf {
    static PYTHON: OnceLock<Result<std::path::PathBuf, String>> = OnceLock::new();
    Venv {
        name: "mujoco-venv",
        requirements: "requirements-mujoco.txt",
        env_var: "FTLOC_MUJOCO_PYTHON",
        check: "import mujoco, numpy",
        what: "mujoco",
    }
    .python_or_panic(&PYTHON)
}

/// Writes the MuJoCo log of `seed` into `dir`; its truth.
fn simulate(dir: &Path, seed: u64) -> Value {
    let out = Command::new(mujoco_python())
        .arg(repo_root().join("scripts").join("mujoco_contacts.py"))
        .arg("--out")
        .arg(dir)
        .args(["--seed", &seed.to_string()])
        .output()
        .expect("run scripts/mujoco_contacts.py");
    assert!(
        out.status.success(),
        "mujoco_contacts.py failed: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&std::fs::read(dir.join("truth.json")).unwrap()).unwrap()
}

/// The failures of one method's report against the truth, and a table.
fn check(label: &str, truth: &Value, out: &Value) -> (Vec<String>, String) {
    let events = truth["events"].as_array().unwrap();
    let reports = out["contacts"].as_array().unwrap();
    let span = |v: &Value| (f(&v["t_start"]), f(&v["t_end"]));
    let (_, z_bound) = per_contact_bounds(events.len());
    let mut failures = Vec::new();
    let mut table = format!("{label}:\n");
    for (j, r) in reports.iter().enumerate() {
        if !events.iter().any(|e| overlaps(span(e), span(r))) {
            failures.push(format!("{label}: report {j} {:?} overlaps no MuJoCo contact", span(r)));
        }
    }
    for e in events {
        let hits: Vec<&Value> = reports.iter().filter(|r| overlaps(span(e), span(r))).collect();
        let [r] = hits.as_slice() else {
            failures.push(format!(
                "{label}: MuJoCo contact {:?} has {} reports",
                span(e),
                hits.len()
            ));
            continue;
        };
        if r["point"].is_null() {
            failures.push(format!("{label}: contact {:?} reported not observable", span(e)));
            continue;
        }
        let err = v3(&r["point"]) - v3(&e["point_in_sensor"]);
        let std = v3(&r["std"]);
        let spread = f(&e["spread_m"]);
        let worst = (0..3)
            .map(|i| (err[i].abs() - spread).max(0.0) / std[i])
            .fold(0.0, f64::max);
        table.push_str(&format!(
            "  {:.3}-{:.3} s: |e| {:.3} mm, sd {:.3} mm, truth spread {:.3} mm, worst (|e_i| - spread)/sd_i {worst:.2}\n",
            f(&e["t_start"]),
            f(&e["t_end"]),
            err.norm() * 1e3,
            std.max() * 1e3,
            spread * 1e3
        ));
        if worst > z_bound {
            failures.push(format!(
                "{label}: contact {:?} off by {:?} mm (sd {:?} mm, spread {:.3} mm): {worst:.2} > {z_bound:.2}",
                span(e),
                (err * 1e3).as_slice(),
                (std * 1e3).as_slice(),
                spread * 1e3
            ));
        }
    }
    (failures, table)
}

#[test]
fn contacts_simulated_by_mujoco_are_located_by_every_method() {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    let mut tables = String::new();
    for seed in [1, 2] {
        let out_dir = dir.path().join(format!("seed-{seed}"));
        let truth = simulate(&out_dir, seed);
        assert_eq!(truth["events"].as_array().map(Vec::len), Some(6), "{truth}");
        let csv = out_dir.join("wrench.csv");
        for method in ["robust", "lsq", "paper"] {
            let out = run_json(&["locate", "--method", method], &csv);
            let (fail, table) = check(&format!("seed {seed} --method {method}"), &truth, &out);
            failures.extend(fail);
            tables.push_str(&table);
        }
    }
    eprintln!("{tables}");
    assert!(failures.is_empty(), "{}\n{tables}", failures.join("\n"));
}
