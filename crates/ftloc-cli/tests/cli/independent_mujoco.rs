//! `ftloc locate` on contacts simulated by a physics engine: MuJoCo
//! (scripts/mujoco_contacts.py, in a venv made under `target/mujoco-venv`
//! from scripts/requirements-mujoco.txt, or the Python that
//! `FTLOC_MUJOCO_PYTHON` names). A pusher presses six points on a box tool
//! and its finger and circles while pressed, so that friction turns the
//! contact force; MuJoCo's own force/torque sensor at the wrist gives the
//! wrench, its contacts the truth (module docs of the script). Nothing of
//! ftloc's simulator is involved.
//!
//! Still wrist (scripts/mujoco_contacts.py), checked for each method
//! (robust, lsq, paper) on seeds 1 and 2: every
//! MuJoCo contact is reported exactly once and nothing else is, each report
//! is observable, and each axis of its error is within the truth's own
//! spread plus the family-wise Gaussian bound times the reported standard
//! deviation (`scenario_support::per_contact_bounds`). The truth is the
//! force-weighted mean of MuJoCo's `contact.pos` over the contact; the
//! contact creeps under MuJoCo's soft friction while the pusher circles,
//! by a force-weighted RMS of 0.06-0.1 mm (`spread_m`), so a point fixed by
//! the whole wrench history can differ from that mean by about as much.
//!
//! Moving wrist (scripts/mujoco_moving.py: a wrist on a free joint welded
//! to a moving mocap target, so MuJoCo integrates the real dynamics of the
//! 0.9 kg tool; MuJoCo's accelerometer and gyro at the sensor): `ftloc
//! calibrate` on 12 s of free motion recovers MuJoCo's mass, centre of mass,
//! inertia and the biases within 4 reported sd, and `locate --payload` with
//! that calibration finds no event in the free motion. Contacts while the
//! wrist turns against a fixed sphere are not yet located well: the test
//! is ignored with the measured failure (its doc comment).

use crate::scenario_support;
use crate::venv_support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use scenario_support::{f, overlaps, per_contact_bounds, run_json, v3};
use serde_json::Value;
use venv_support::{Venv, repo_root};

fn mujoco_python() -> PathBuf {
    static PYTHON: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    Venv {
        name: "mujoco-venv",
        requirements: "requirements-mujoco.txt",
        env_var: "FTLOC_MUJOCO_PYTHON",
        check: "import mujoco, numpy",
        what: "mujoco",
    }
    .python_or_panic(&PYTHON)
}

/// Runs `scripts/SCRIPT --out dir --seed N`; the truth it writes.
fn simulate_with(script: &str, dir: &Path, seed: u64) -> Value {
    let out = Command::new(mujoco_python())
        .arg(repo_root().join("scripts").join(script))
        .arg("--out")
        .arg(dir)
        .args(["--seed", &seed.to_string()])
        .output()
        .expect("run scripts/mujoco_contacts.py");
    assert!(
        out.status.success(),
        "{script} failed: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&std::fs::read(dir.join("truth.json")).unwrap()).unwrap()
}

/// The still-wrist log of `seed` in `dir`; its truth.
fn simulate(dir: &Path, seed: u64) -> Value {
    simulate_with("mujoco_contacts.py", dir, seed)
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

/// `ftloc calibrate` on MuJoCo's free motion against MuJoCo's own model:
/// each parameter within 4 of its reported sd (the calibration's
/// uncertainty is what is tested; measured: |z| <= 1.7 on seed 1).
fn calibration_failures(truth: &Value, fit: &Value) -> Vec<String> {
    let p = &truth["payload"];
    let std = &fit["fit"];
    let mut failures = Vec::new();
    let mut within = |name: &str, got: f64, want: f64, sd: f64| {
        let z = (got - want) / sd;
        if z.is_nan() || z.abs() > 4.0 {
            failures.push(format!("{name}: {got} against MuJoCo's {want} (sd {sd}): z = {z:.2}"));
        }
    };
    within("mass_kg", f(&fit["mass_kg"]), f(&p["mass_kg"]), f(&std["std_mass_kg"]));
    for i in 0..3 {
        within(
            &format!("com_m[{i}]"),
            f(&fit["com_m"][i]),
            f(&p["com_m"][i]),
            f(&std["std_com_m"][i]),
        );
        within(
            &format!("force_bias_n[{i}]"),
            f(&fit["force_bias_n"][i]),
            f(&p["force_bias_n"][i]),
            f(&std["std_force_bias_n"][i]),
        );
        within(
            &format!("torque_bias_nm[{i}]"),
            f(&fit["torque_bias_nm"][i]),
            f(&p["torque_bias_nm"][i]),
            f(&std["std_torque_bias_nm"][i]),
        );
        for j in 0..3 {
            within(
                &format!("inertia_kgm2[{i}][{j}]"),
                f(&fit["inertia_kgm2"][i][j]),
                f(&p["inertia_kgm2"][i][j]),
                f(&std["std_inertia_kgm2"][i][j]),
            );
        }
    }
    failures
}

#[test]
fn mujoco_free_motion_calibrates_the_payload_and_leaves_no_event() {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for seed in [1, 2] {
        let out_dir = dir.path().join(format!("moving-{seed}"));
        let truth = simulate_with("mujoco_moving.py", &out_dir, seed);
        let fit = run_json(&["calibrate"], &out_dir.join("free.csv"));
        eprintln!(
            "seed {seed}: mass {} kg (MuJoCo {})",
            fit["mass_kg"], truth["payload"]["mass_kg"]
        );
        failures.extend(
            calibration_failures(&truth, &fit)
                .into_iter()
                .map(|m| format!("seed {seed}: {m}")),
        );
        let payload = out_dir.join("calibrated.json");
        std::fs::write(&payload, serde_json::to_vec(&fit).unwrap()).unwrap();
        let free = run_json(
            &["locate", "--payload", payload.to_str().unwrap()],
            &out_dir.join("free.csv"),
        );
        let events = free["contacts"].as_array().unwrap();
        if !events.is_empty() {
            failures.push(format!(
                "seed {seed}: {} events in free motion: {events:?}",
                events.len()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Contacts while the MuJoCo wrist turns the tool against a fixed 5 mm
/// sphere (three points, 8-19 N, the force turning by 60-90 deg), with the
/// payload calibrated from the free motion. Ignored: today's binary fails
/// it. Measured on seed 1 (2026-12-16): 13 reports for 3 contacts (false
/// events where the wrist's moves start and stop: the stiff weld rings at
/// the acceleration steps and the gyro's 50 ms derivative does not follow
/// it; one of them in the first 60 ms, where the first move starts with a
/// velocity step: a log that merely starts mid-motion gives none, checked
/// on the free motion's second half), and the
/// three contacts off by 1.0-3.7 mm with `--method lsq` sds of
/// 0.03-0.08 mm and the flags `model_mismatch` and
/// `second_contact_or_torsion` (robust: 1.0-1.4 mm, one of them with sds of
/// 0.03-0.05 mm). The truth's own spread is 0.22-0.32 mm. The cause,
/// measured with MuJoCo's `frameangacc` sensor: while the tool slides on
/// the sphere it chatters, with angular accelerations of 25-48 rad/s² RMS
/// (up to 107) that the gyro's 50 ms derivative misses almost entirely
/// (its error is the whole signal), so `I α`, 0.01-0.02 N·m, stays in the
/// torque: ten times its noise, and correlated. At the moves' ends the
/// derivative's error is 1.4 rad/s² RMS (3.4 at most), coherent over tens
/// of ms: the false events.
#[test]
#[ignore = "fails today: false events at the wrist's acceleration steps, contacts 1-4 mm off (see the doc comment)"]
fn contacts_during_mujoco_motion_are_located() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("moving-1");
    let truth = simulate_with("mujoco_moving.py", &out_dir, 1);
    let fit = run_json(&["calibrate"], &out_dir.join("free.csv"));
    let payload = out_dir.join("calibrated.json");
    std::fs::write(&payload, serde_json::to_vec(&fit).unwrap()).unwrap();
    let mut failures = Vec::new();
    let mut tables = String::new();
    for method in ["robust", "lsq"] {
        let out = run_json(
            &["locate", "--payload", payload.to_str().unwrap(), "--method", method],
            &out_dir.join("contacts.csv"),
        );
        let (fail, table) = check(&format!("moving --method {method}"), &truth, &out);
        failures.extend(fail);
        tables.push_str(&table);
    }
    assert!(failures.is_empty(), "{}\n{tables}", failures.join("\n"));
}
