//! A moving robot with motion data on the real binary (issue 13): `ftloc
//! locate --payload` on `moving-contacts` (IMU and pose columns) and
//! `moving-contacts-pose` (pose only), the same logs without `--payload`,
//! and `ftloc calibrate` on `free-motion` and `free-translation`, each
//! against the truth of `ftloc simulate`, for seeds 1-3
//! (`FTLOC_SCENARIO_SEEDS=4-20` or `=5,7` runs others). Only the JSON output
//! is read.
//!
//! # Locate: what is checked, and where the numbers come from
//! Matching is by time overlap of the closed intervals `[t_start, t_end]`,
//! as in `locate_scenarios.rs`, with the truth's contacts and its `motion`
//! events (the moves of the wrist; contacts fall both at rest and during
//! moves).
//!
//! * **No event in free motion**: every report overlaps a truth contact
//!   (none overlaps only a `motion`, or nothing).
//! * **Found once**: every truth contact overlaps exactly one report.
//! * **No merges**: no report overlaps two truth contacts (a contact
//!   during a move overlaps that move: that is not a merge).
//! * **Located**: every contact is reported observable and its error `e`
//!   is covered by its reported covariance `C` inflated by `1.5²` (the
//!   issue's "every contact within 1.5x its bound"): `eᵀ (1.5² C)⁻¹ e` and
//!   `|e_i| / (1.5 σ_i)` stay under the family-wise bounds of
//!   `locate_scenarios.rs` (χ²(3) at `1 − 10⁻³/N`, two-sided Gaussian at
//!   `1 − 10⁻³/(3N)`, `N` the log's contacts). The uninflated NEES is
//!   printed (`--nocapture`) beside them.
//!
//! Without `--payload` the tool's gravity change while it turns (up to
//! 2 m g) stays in the data and makes events of its own, merged with the
//! contacts during moves: only that the command succeeds and that every
//! contact at rest (inside a still interval of the truth) is overlapped by
//! some report is asserted.
//!
//! # Calibrate
//! `ftloc calibrate wrench.csv --format json` on `free-motion` (IMU and
//! pose; the IMU is used): mass within 0.5 % and centre of mass within
//! 0.5 mm of the truth (the figures); each element of the inertia
//! tensor within **4 reported standard deviations** (`fit.std_inertia_kgm2`)
//! and each bias component within 4 of its reported ones. The 4 σ bound,
//! not a 20 % tolerance, because it is the sharper test and the reported
//! uncertainties are honest here: over seeds 1-5 the inertia elements'
//! `|z|` reach 2.62 and the biases' 2.62 (docs/simulator.md); 20 % would
//! pass an inertia off by 10 %. With 18 inertia and 18 bias checks over
//! three seeds, an honest Gaussian fit breaks one with probability
//! `36 · 6.3·10⁻⁵ ≈ 2·10⁻³`. On `free-translation` (no rotation at all) the
//! inertia comes back `null`, named in `fit.not_identified` with a reason.

use std::fmt::Write as _;

use nalgebra::Vector3;
use serde_json::Value;

use crate::scenario_support;
use scenario_support::*;

/// The seeds every scenario runs with, unless `FTLOC_SCENARIO_SEEDS` says
/// otherwise.
const SEEDS: [u64; 3] = [1, 2, 3];
/// The allowance: every contact within 1.5x its bound.
const INFLATION: f64 = 1.5;

/// `FTLOC_SCENARIO_SEEDS` (`A-B` or `A,B,...`), else [`SEEDS`].
fn seeds() -> Vec<u64> {
    let Ok(text) = std::env::var("FTLOC_SCENARIO_SEEDS") else {
        return SEEDS.to_vec();
    };
    let bad = || panic!("FTLOC_SCENARIO_SEEDS={text:?}: give A-B or A,B,... (whole numbers)");
    let number = |s: &str| s.trim().parse::<u64>().unwrap_or_else(|_| bad());
    match text.split_once('-') {
        Some((a, b)) => (number(a)..=number(b)).collect(),
        None => text.split(',').map(number).collect(),
    }
}

/// One event of the truth.
struct Item {
    kind: String,
    t0: f64,
    t1: f64,
    point: Vector3<f64>,
}

impl Item {
    fn of(e: &Value) -> Self {
        Self {
            kind: e["kind"].as_str().unwrap().to_owned(),
            t0: f(&e["t_start"]),
            t1: f(&e["t_end"]),
            point: v3(&e["point_in_sensor"]),
        }
    }

    fn is_contact(&self) -> bool {
        matches!(self.kind.as_str(), "press" | "impact" | "hold")
    }
}

/// The uninflated NEES and max |z| of every located contact, for the
/// summary line.
type Neeses = Vec<(f64, f64)>;

/// Checks `ftloc locate --payload` output against the truth (module docs);
/// returns the failures, a table of the matches and the NEES values.
fn check_located(label: &str, truth: &Value, out: &Value) -> (Vec<String>, String, Neeses) {
    let items: Vec<Item> = truth["events"].as_array().unwrap().iter().map(Item::of).collect();
    let reports: Vec<&Value> = out["contacts"].as_array().unwrap().iter().collect();
    let span = |r: &Value| (f(&r["t_start"]), f(&r["t_end"]));
    let by_item: Vec<Vec<usize>> = items
        .iter()
        .map(|i| {
            (0..reports.len())
                .filter(|&j| overlaps((i.t0, i.t1), span(reports[j])))
                .collect()
        })
        .collect();
    let by_report: Vec<Vec<usize>> = reports
        .iter()
        .map(|r| {
            (0..items.len())
                .filter(|&k| overlaps((items[k].t0, items[k].t1), span(r)))
                .collect()
        })
        .collect();
    let contacts: Vec<usize> = (0..items.len()).filter(|&k| items[k].is_contact()).collect();
    let mut fail = Vec::new();
    let mut table = format!("{label}:\n");
    let mut neeses = Vec::new();

    for (j, ks) in by_report.iter().enumerate() {
        let (t0, t1) = span(reports[j]);
        let touching: Vec<usize> = ks.iter().copied().filter(|&k| items[k].is_contact()).collect();
        if touching.is_empty() {
            let what = if ks.is_empty() {
                "no truth event"
            } else {
                "only free motion"
            };
            fail.push(format!(
                "report {j} ({t0:.3}-{t1:.3} s) overlaps {what}: an event in free motion"
            ));
        } else if touching.len() > 1 {
            fail.push(format!("report {j} merges truth contacts {touching:?}"));
        }
    }
    for &k in &contacts {
        if by_item[k].len() != 1 {
            fail.push(format!("truth contact {k}: {} overlapping reports", by_item[k].len()));
        }
    }

    let (nees_max, z_max) = per_contact_bounds(contacts.len());
    let scale = INFLATION * INFLATION;
    for &k in &contacts {
        let item = &items[k];
        let Some(&j) = by_item[k].first().filter(|_| by_item[k].len() == 1) else {
            continue;
        };
        let r = reports[j];
        let moving = items
            .iter()
            .any(|m| m.kind == "motion" && item.t0 > m.t0 && item.t1 < m.t1);
        let _ = write!(
            table,
            "  truth {k} {:.3}-{:.3} s {} -> report {j} {:.3}-{:.3} s",
            item.t0,
            item.t1,
            if moving { "moving " } else { "at rest" },
            span(r).0,
            span(r).1
        );
        if r["point"].is_null() {
            table.push_str(" not observable\n");
            fail.push(format!("truth contact {k}: no point"));
            continue;
        }
        let e = v3(&r["point"]) - item.point;
        let std = v3(&r["std"]);
        let c = m3(&r["covariance"]);
        let nees = c.try_inverse().map_or(f64::INFINITY, |ci| e.dot(&(ci * e)));
        let z = (0..3).map(|a| (e[a] / std[a]).abs()).fold(0.0, f64::max);
        neeses.push((nees, z));
        let _ = writeln!(
            table,
            " |e| {:.3} mm, sd {:.3} mm, NEES {nees:.2}, max|z| {z:.2}",
            e.norm() * 1e3,
            std.norm() * 1e3
        );
        if !(nees / scale < nees_max && z / INFLATION < z_max) {
            fail.push(format!(
                "truth contact {k}: |e| {:.3} mm, NEES {nees:.2} (bound {:.2} = 1.5² x {nees_max:.2}), max|z| {z:.2} (bound {:.2} = 1.5 x {z_max:.2})",
                e.norm() * 1e3,
                nees_max * scale,
                z_max * INFLATION
            ));
        }
    }
    (
        fail.into_iter().map(|m| format!("{label}: {m}")).collect(),
        table,
        neeses,
    )
}

/// Without `--payload`: every truth contact at rest is overlapped by a report.
fn check_at_rest_found(label: &str, truth: &Value, out: &Value) -> Vec<String> {
    let still: Vec<(f64, f64)> = truth["still_intervals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| (f(&s[0]), f(&s[1])))
        .collect();
    let reports: Vec<(f64, f64)> = out["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (f(&r["t_start"]), f(&r["t_end"])))
        .collect();
    let mut fail = Vec::new();
    let mut at_rest = 0;
    for (k, item) in truth["events"].as_array().unwrap().iter().map(Item::of).enumerate() {
        if !item.is_contact() || !still.iter().any(|s| item.t0 >= s.0 && item.t1 <= s.1) {
            continue;
        }
        at_rest += 1;
        if !reports.iter().any(|r| overlaps(*r, (item.t0, item.t1))) {
            fail.push(format!(
                "{label}: truth contact {k} at rest ({:.3}-{:.3} s) not found",
                item.t0, item.t1
            ));
        }
    }
    if at_rest == 0 {
        fail.push(format!("{label}: no contact at rest in the truth"));
    }
    fail
}

/// `locate --payload` on `scenario` for [`seeds`], then without it.
fn check_moving(scenario: &str) {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    let mut tables = String::new();
    let mut all = Vec::new();
    for seed in seeds() {
        let (out_dir, truth) = simulate(dir.path(), scenario, seed);
        let csv = out_dir.join("wrench.csv");
        let payload = out_dir.join("payload.json");
        let label = format!("{scenario} seed {seed}");
        let with = run_json(&["locate", "--payload", payload.to_str().unwrap()], &csv);
        let (fail, table, neeses) = check_located(&label, &truth, &with);
        failures.extend(fail);
        tables.push_str(&table);
        all.extend(neeses);
        let without = run_json(&["locate"], &csv);
        failures.extend(check_at_rest_found(
            &format!("{label} without --payload"),
            &truth,
            &without,
        ));
        let _ = writeln!(
            tables,
            "  without --payload: {} reports",
            without["contacts"].as_array().unwrap().len()
        );
    }
    let mean = all.iter().map(|x| x.0).sum::<f64>() / all.len().max(1) as f64;
    let worst = all.iter().map(|x| x.0).fold(0.0, f64::max);
    let worst_z = all.iter().map(|x| x.1).fold(0.0, f64::max);
    eprintln!(
        "{tables}{scenario}: {} contacts located, mean NEES {mean:.2}, worst {worst:.2}, worst max|z| {worst_z:.2} (uninflated)",
        all.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_bounds_are_the_chi_square_and_gaussian_quantiles() {
    // Tabulated: χ²(3) upper 10⁻³ quantile 16.266; Gaussian two-sided 10⁻³/3: 3.5879.
    let (nees, z) = per_contact_bounds(1);
    assert!((nees - 16.266).abs() < 1e-3 && (z - 3.5879).abs() < 1e-4, "{nees} {z}");
}

/// The checks fail on wrong answers: the real output of one log, changed in
/// one way each, gives the failure meant for it.
#[test]
fn the_checks_catch_what_they_are_for() {
    let dir = tempfile::tempdir().unwrap();
    let (out_dir, truth) = simulate(dir.path(), "moving-contacts", 1);
    let csv = out_dir.join("wrench.csv");
    let payload = out_dir.join("payload.json");
    let out = run_json(&["locate", "--payload", payload.to_str().unwrap()], &csv);
    let failures = |o: &Value| check_located("l", &truth, o).0.join("\n");
    assert_eq!(failures(&out), "", "the real output passes");
    let changed = |change: &dyn Fn(&mut Value)| {
        let mut o = out.clone();
        change(&mut o);
        failures(&o)
    };
    let missed = changed(&|o| {
        o["contacts"].as_array_mut().unwrap().remove(2);
    });
    assert!(missed.contains("truth contact 3: 0 overlapping reports"), "{missed}");
    // A report inside the first move (1.1-2.7 s) but clear of its contact
    // (1.34-1.79 s).
    let in_motion = changed(&|o| {
        let mut extra = o["contacts"][0].clone();
        extra["t_start"] = 2.2.into();
        extra["t_end"] = 2.4.into();
        o["contacts"].as_array_mut().unwrap().insert(2, extra);
    });
    assert!(in_motion.contains("overlaps only free motion"), "{in_motion}");
    let merged = changed(&|o| {
        let end = o["contacts"][1]["t_end"].clone();
        o["contacts"][0]["t_end"] = end;
        o["contacts"].as_array_mut().unwrap().remove(1);
    });
    assert!(merged.contains("report 0 merges truth contacts [0, 2]"), "{merged}");
    let off = changed(&|o| {
        let c = &mut o["contacts"][4];
        let x = f(&c["point"][0]) + 1.5 * 6.0 * f(&c["std"][0]);
        c["point"][0] = x.into();
    });
    assert!(off.contains("|e|"), "{off}");
    let none = changed(&|o| o["contacts"][1]["point"] = Value::Null);
    assert!(none.contains("no point"), "{none}");
    // Without the payload, a contact at rest that no report covers.
    let mut rest = out.clone();
    rest["contacts"].as_array_mut().unwrap().remove(0);
    let lost = check_at_rest_found("w", &truth, &rest).join("\n");
    assert!(lost.contains("truth contact 0 at rest"), "{lost}");
}

#[test]
fn moving_contacts_with_imu_are_located_within_1_5x_their_bound_and_nothing_in_free_motion() {
    check_moving("moving-contacts");
}

#[test]
fn moving_contacts_with_the_pose_only_are_located_within_1_5x_their_bound() {
    check_moving("moving-contacts-pose");
}

/// Checks the output of `ftloc calibrate` on `free-motion` against the
/// truth (module docs): the failures and a one-line summary.
/// The streaming pipeline (`ftloc live --replay --payload`: the code of
/// `ftloc ros2 --payload`, which feeds it from topics) on the first 10 s of
/// `moving-contacts` at 1 kHz and at 7 kHz, under the same checks as
/// `locate` above: no event in free motion, every contact found once and
/// located within 1.5x its bound. Its noise comes from the compensated
/// warm-up (the IMU's noise reaches the wrench through the payload, and per
/// sample it grows with the rate): from the raw wrench, 7 kHz made 44
/// events for 15 contacts.
#[test]
fn the_streaming_pipeline_locates_moving_contacts_at_1_and_7_khz() {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for rate in ["1000", "7000"] {
        let out_dir = dir.path().join(rate);
        ftloc()
            .args([
                "simulate",
                "moving-contacts",
                "--seed",
                "1",
                "--duration-secs",
                "10",
                "--rate",
                rate,
            ])
            .arg("--out")
            .arg(&out_dir)
            .assert()
            .success();
        let truth: Value = serde_json::from_slice(&std::fs::read(out_dir.join("truth.json")).unwrap()).unwrap();
        let output = ftloc()
            .args(["live", "--speed", "0", "--format", "jsonl", "--replay"])
            .arg(out_dir.join("wrench.csv"))
            .arg("--payload")
            .arg(out_dir.join("payload.json"))
            .output()
            .unwrap();
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let lines: Vec<Value> = String::from_utf8_lossy(&output.stdout)
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let (contacts, summary): (Vec<Value>, Vec<Value>) = lines.into_iter().partition(|l| l.get("summary").is_none());
        assert_eq!(summary[0]["summary"]["uncompensated"], 0, "{summary:?}");
        let (fail, table, _) = check_located(
            &format!("live --replay at {rate} Hz"),
            &truth,
            &serde_json::json!({ "contacts": contacts }),
        );
        eprintln!("{table}");
        failures.extend(fail);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn calibration_failures(truth: &Value, fit: &Value) -> (Vec<String>, String) {
    let p = &truth["payload"];
    let mut fail = Vec::new();
    let mut report = String::new();
    let (m, m_true) = (f(&fit["mass_kg"]), f(&p["mass_kg"]));
    let mass_err = (m / m_true - 1.0).abs();
    let _ = write!(report, "mass {:.4} %", 100.0 * mass_err);
    if mass_err > 0.005 {
        fail.push(format!(
            "mass {m} kg, truth {m_true} kg: off by {:.3} %",
            100.0 * mass_err
        ));
    }
    let com_err = (v3(&fit["com_m"]) - v3(&p["com_m"])).norm();
    let _ = write!(report, ", com {:.4} mm", com_err * 1e3);
    if com_err > 0.5e-3 {
        fail.push(format!("centre of mass off by {:.3} mm", com_err * 1e3));
    }
    let s = &fit["fit"];
    if s["motion"] != "imu" {
        fail.push(format!("motion input {}, expected the IMU", s["motion"]));
    }
    if !fit["inertia_kgm2"].is_array() {
        fail.push(format!("the inertia is not identified: {}", s["not_identified"]));
        return (fail, report);
    }
    let (i, i_true, i_std) = (
        m3(&fit["inertia_kgm2"]),
        m3(&p["inertia_kgm2"]),
        m3(&s["std_inertia_kgm2"]),
    );
    let mut worst: f64 = 0.0;
    for a in 0..3 {
        for b in a..3 {
            let z = (i[(a, b)] - i_true[(a, b)]) / i_std[(a, b)];
            worst = worst.max(z.abs());
            if z.abs() >= 4.0 || z.is_nan() {
                fail.push(format!(
                    "inertia [{a}][{b}] {:.4e}, truth {:.4e}, sd {:.2e}: z {z:.2}",
                    i[(a, b)],
                    i_true[(a, b)],
                    i_std[(a, b)]
                ));
            }
        }
    }
    let _ = write!(report, ", inertia max|z| {worst:.2}");
    let mut worst: f64 = 0.0;
    for (key, std_key) in [
        ("force_bias_n", "std_force_bias_n"),
        ("torque_bias_nm", "std_torque_bias_nm"),
    ] {
        let (b, b_true, b_std) = (v3(&fit[key]), v3(&p[key]), v3(&s[std_key]));
        for k in 0..3 {
            let z = (b[k] - b_true[k]) / b_std[k];
            worst = worst.max(z.abs());
            if z.abs() >= 4.0 || z.is_nan() {
                fail.push(format!(
                    "{key}[{k}] {}, truth {}, sd {}: z {z:.2}",
                    b[k], b_true[k], b_std[k]
                ));
            }
        }
    }
    let _ = write!(report, ", biases max|z| {worst:.2}");
    (fail, report)
}

/// `ftloc calibrate` on `free-motion`, seed `seed`: the truth and the output.
fn calibrate_free_motion(seed: u64) -> (Value, Value) {
    let dir = tempfile::tempdir().unwrap();
    let (out_dir, truth) = simulate(dir.path(), "free-motion", seed);
    let fit = run_json(&["calibrate"], &out_dir.join("wrench.csv"));
    (truth, fit)
}

fn check_free_motion(seed: u64) {
    let (truth, fit) = calibrate_free_motion(seed);
    let (fail, report) = calibration_failures(&truth, &fit);
    eprintln!("free-motion seed {seed}: {report}");
    assert!(fail.is_empty(), "free-motion seed {seed}: {}", fail.join("; "));
}

/// Seed 1, and the calibration checks fail on wrong answers: its real
/// output, changed in one way each, gives the failure meant for it.
#[test]
fn calibrate_recovers_the_free_motion_payload_seed_1() {
    let (truth, fit) = calibrate_free_motion(1);
    let (fail, report) = calibration_failures(&truth, &fit);
    eprintln!("free-motion seed 1: {report}");
    assert!(fail.is_empty(), "free-motion seed 1: {}", fail.join("; "));
    let changed = |change: &dyn Fn(&mut Value)| {
        let mut o = fit.clone();
        change(&mut o);
        calibration_failures(&truth, &o).0.join("; ")
    };
    let heavy = changed(&|o| o["mass_kg"] = (f(&o["mass_kg"]) * 1.006).into());
    assert!(heavy.contains("mass"), "{heavy}");
    let shifted = changed(&|o| o["com_m"][2] = (f(&o["com_m"][2]) + 0.6e-3).into());
    assert!(shifted.contains("centre of mass off"), "{shifted}");
    // 4.5 reported standard deviations from the truth.
    let p = &truth["payload"];
    let inertia = changed(&|o| {
        let x = f(&p["inertia_kgm2"][0][2]) + 4.5 * f(&o["fit"]["std_inertia_kgm2"][0][2]);
        o["inertia_kgm2"][0][2] = x.into();
    });
    assert!(inertia.contains("inertia [0][2]"), "{inertia}");
    let bias = changed(&|o| {
        let x = f(&p["torque_bias_nm"][1]) - 4.5 * f(&o["fit"]["std_torque_bias_nm"][1]);
        o["torque_bias_nm"][1] = x.into();
    });
    assert!(bias.contains("torque_bias_nm[1]"), "{bias}");
    let missing = changed(&|o| o["inertia_kgm2"] = Value::Null);
    assert!(missing.contains("not identified"), "{missing}");
}

#[test]
fn calibrate_recovers_the_free_motion_payload_seed_2() {
    check_free_motion(2);
}

#[test]
fn calibrate_recovers_the_free_motion_payload_seed_3() {
    check_free_motion(3);
}

#[test]
fn calibrate_leaves_the_inertia_of_a_pure_translation_unidentified() {
    let dir = tempfile::tempdir().unwrap();
    let (out_dir, _) = simulate(dir.path(), "free-translation", 1);
    let fit = run_json(&["calibrate"], &out_dir.join("wrench.csv"));
    assert!(fit["inertia_kgm2"].is_null(), "{}", fit["inertia_kgm2"]);
    assert!(fit["fit"]["std_inertia_kgm2"].is_null());
    let reasons = fit["fit"]["not_identified"].as_array().unwrap();
    let inertia = reasons
        .iter()
        .find(|r| r["field"] == "inertia_kgm2")
        .unwrap_or_else(|| panic!("the inertia is not named: {reasons:?}"));
    let reason = inertia["reason"].as_str().unwrap();
    assert!(reason.len() > 20 && reason.contains("rotat"), "{reason}");
}
