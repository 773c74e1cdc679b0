//! `ftloc locate` on the robot-log scenarios of `ftloc simulate` (issue 9:
//! spikes, a moving wrist, taps, a start in contact, a cable, drift,
//! press-and-hold), each against its truth, for seeds 1-3
//! (`FTLOC_SCENARIO_SEEDS=4-20` or `=5,7` runs others). Only the JSON
//! output is read (`--format json`), never the table.
//!
//! # What is checked, and where the numbers come from
//! Matching is by time overlap of the closed intervals `[t_start, t_end]` of
//! the reported contacts and of the truth's events (contacts, the `cable`
//! catch, the `motion`s of the wrist).
//!
//! * **Found once**: every truth contact overlaps exactly one report.
//! * **No merges**: no report overlaps a truth contact and another truth
//!   event (a second contact, a cable catch, a move).
//! * **No spurious events**: every report overlaps a truth event; one that
//!   overlaps only `cable`/`motion` truth is allowed (a load caught or a
//!   move of a wrist whose log has no accelerations is a real wrench).
//!   `spikes-only`: no report at all.
//! * **Located**: every truth contact matched one-to-one is reported
//!   observable (its force turns by 20°-30°; the first contact of
//!   `start-in-contact`, of which the log holds 0.2 s, may instead be
//!   reported not observable, with no point) and its error `e` is covered by
//!   its reported covariance `C`: `NEES = eᵀ C⁻¹ e` and `|e_i| / σ_i` on
//!   each axis stay under bounds set for the whole log at a family-wise
//!   level of 10⁻³ (Bonferroni over its `N` contacts: the χ²(3) quantile at
//!   `1 − 10⁻³/N` and the two-sided Gaussian quantile at `1 − 10⁻³/(3N)`,
//!   as `scripts/indep_logs.py` sets them): an honest Gaussian estimate
//!   breaks one of them in a log with probability at most 10⁻³. The
//!   scenarios' sensor has no cross-talk (ftloc-sim's robot logs), so the
//!   estimator's model (bias, linear drift, white noise) is exact and no
//!   floor is added.
//! * **Flags**: the first contact of `start-in-contact` is flagged
//!   `open_at_start` (and no other is); the `cable` catch gives at most one
//!   report of its own, flagged `baseline_shift`; each press-and-hold of
//!   `hold` is one report that spans its still plateau (to one sample).
//! * **Spikes**: the spike filter removes bursts of up to 3 samples (at
//!   1 kHz) whose deviation from the median of the 7 samples around them
//!   exceeds 6 local scales (`max(σ_a, 1.4826 MAD)`, `σ_a` the noise of the
//!   JSON's `noise`). Each injected spike of the truth that is that large in
//!   the log (computed here from the CSV) should be counted: `log.spikes`
//!   and each contact's `spikes` may differ from those counts by
//!   [`SPIKE_COUNT_SLACK`] at most.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

use crate::scenario_support;
use scenario_support::*;

/// `ftloc simulate SCENARIO --seed N --out DIR`: the log's path and the truth.
fn simulate_log(dir: &Path, scenario: &str, seed: u64) -> (PathBuf, Value) {
    let (out, truth) = simulate(dir, scenario, seed);
    (out.join("wrench.csv"), truth)
}

/// The seeds every scenario runs with, unless `FTLOC_SCENARIO_SEEDS` says
/// otherwise.
const SEEDS: [u64; 3] = [1, 2, 3];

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
/// Half-width of the spike filter at 1 kHz (samples).
const SPIKE_HALF_WIDTH: usize = 3;
/// Threshold of the spike filter (local scales).
const SPIKE_SIGMA: f64 = 6.0;
/// MAD to standard deviation of a Gaussian.
const MAD_TO_SIGMA: f64 = 1.4826;
/// How far a reported spike count may be from the count of injected spikes
/// above the filter's threshold: a quiet sample exceeds `6 · 1.1 σ` from its
/// window's median with probability ~10⁻⁷ per axis, so none is expected in
/// these logs (≤ 2·10⁴ samples); the slack is for a spike whose size sits on
/// the threshold, where the JSON's rounded noise figure decides.
const SPIKE_COUNT_SLACK: i64 = 1;

/// `ftloc locate LOG --format json`.
fn locate(log: &Path) -> Value {
    run_json(&["locate"], log)
}

/// One event of the truth.
struct Item {
    kind: String,
    t0: f64,
    t1: f64,
    point: Vector3<f64>,
    observable: bool,
    hold: Option<[f64; 2]>,
}

impl Item {
    fn of(e: &Value) -> Self {
        Self {
            kind: e["kind"].as_str().unwrap().to_owned(),
            t0: f(&e["t_start"]),
            t1: f(&e["t_end"]),
            point: v3(&e["point_in_sensor"]),
            observable: e["observable"].as_bool().unwrap(),
            hold: e["hold_interval"].as_array().map(|h| [f(&h[0]), f(&h[1])]),
        }
    }

    fn is_contact(&self) -> bool {
        matches!(self.kind.as_str(), "press" | "impact" | "hold")
    }
}

/// One reported contact.
struct Report<'a> {
    json: &'a Value,
    t0: f64,
    t1: f64,
    flags: Vec<&'a str>,
}

impl<'a> Report<'a> {
    fn of(c: &'a Value) -> Self {
        Self {
            json: c,
            t0: f(&c["t_start"]),
            t1: f(&c["t_end"]),
            flags: c["flags"]
                .as_array()
                .map_or(Vec::new(), |a| a.iter().filter_map(Value::as_str).collect()),
        }
    }

    fn has(&self, flag: &str) -> bool {
        self.flags.contains(&flag)
    }
}

/// The wrench columns of a log written by `ftloc simulate` (header first,
/// `t,fx,fy,fz,tx,ty,tz`, SI units, no dropped samples in these scenarios).
fn read_rows(csv: &Path) -> Vec<[f64; 6]> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,fx,fy,fz,tx,ty,tz"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[1], v[2], v[3], v[4], v[5], v[6]]
        })
        .collect()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Whether the injected spike at `row` stands out of its window by more
/// than the filter's threshold on the axis it was added to.
fn spike_above_threshold(rows: &[[f64; 6]], row: usize, axis: usize, sigma: &[f64; 6]) -> bool {
    let lo = row.saturating_sub(SPIKE_HALF_WIDTH);
    let hi = (row + SPIKE_HALF_WIDTH + 1).min(rows.len());
    let mut window: Vec<f64> = rows[lo..hi].iter().map(|r| r[axis]).collect();
    let med = median(&mut window);
    let mut deviations: Vec<f64> = window.iter().map(|x| (x - med).abs()).collect();
    let mad = median(&mut deviations);
    (rows[row][axis] - med).abs() > SPIKE_SIGMA * sigma[axis].max(MAD_TO_SIGMA * mad)
}

/// The injected spikes that the filter should remove: their times.
fn detectable_spikes(truth: &Value, out: &Value, csv: &Path) -> Vec<f64> {
    let spikes = truth["faults"]["spikes"].as_array().unwrap();
    if spikes.is_empty() {
        return Vec::new();
    }
    let noise = &out["noise"];
    let (fs, ts) = (v3(&noise["force_std_n"]), v3(&noise["torque_std_nm"]));
    let sigma = [fs.x, fs.y, fs.z, ts.x, ts.y, ts.z];
    let rows = read_rows(csv);
    spikes
        .iter()
        .filter(|s| {
            let row = s["index"].as_u64().unwrap() as usize;
            let w: Vec<f64> = s["wrench"].as_array().unwrap().iter().map(f).collect();
            (0..6).any(|a| w[a] != 0.0 && spike_above_threshold(&rows, row, a, &sigma))
        })
        .map(|s| f(&s["t"]))
        .collect()
}

/// Checks one scenario and seed; returns the failures and a table of the
/// matches (printed when something fails).
fn check_log(scenario: &str, seed: u64, truth: &Value, out: &Value, csv: &Path) -> (Vec<String>, String) {
    let items: Vec<Item> = truth["events"].as_array().unwrap().iter().map(Item::of).collect();
    let reports: Vec<Report> = out["contacts"].as_array().unwrap().iter().map(Report::of).collect();
    let by_item: Vec<Vec<usize>> = items
        .iter()
        .map(|i| {
            (0..reports.len())
                .filter(|&j| overlaps((i.t0, i.t1), (reports[j].t0, reports[j].t1)))
                .collect()
        })
        .collect();
    let by_report: Vec<Vec<usize>> = reports
        .iter()
        .map(|r| {
            (0..items.len())
                .filter(|&k| overlaps((items[k].t0, items[k].t1), (r.t0, r.t1)))
                .collect()
        })
        .collect();
    let contacts: Vec<usize> = (0..items.len()).filter(|&k| items[k].is_contact()).collect();
    let mut fail = Vec::new();
    let mut table = format!("{scenario} seed {seed}:\n");

    // Found once, no merges, no spurious events.
    if scenario == "spikes-only" && !reports.is_empty() {
        fail.push(format!(
            "{} contact(s) reported in a log without contact",
            reports.len()
        ));
    }
    for &k in &contacts {
        if by_item[k].len() != 1 {
            fail.push(format!("truth contact {k}: {} overlapping reports", by_item[k].len()));
        }
    }
    for (j, ks) in by_report.iter().enumerate() {
        if ks.is_empty() {
            fail.push(format!(
                "report {j} ({:.3}-{:.3} s) overlaps no truth event",
                reports[j].t0, reports[j].t1
            ));
        } else if ks.len() > 1 && ks.iter().any(|&k| items[k].is_contact()) {
            fail.push(format!("report {j} merges truth events {ks:?}"));
        }
    }

    // Located.
    let (nees_max, z_max) = per_contact_bounds(contacts.len());
    for (n, &k) in contacts.iter().enumerate() {
        let item = &items[k];
        let Some(&j) = by_item[k]
            .first()
            .filter(|_| by_item[k].len() == 1 && by_report[by_item[k][0]] == [k])
        else {
            continue;
        };
        let r = &reports[j];
        let _ = write!(
            table,
            "  truth {k} {} {:.3}-{:.3} s -> report {j} {:.3}-{:.3} s flags {:?} spikes {}",
            item.kind, item.t0, item.t1, r.t0, r.t1, r.flags, r.json["spikes"]
        );
        let may_be_unobservable = scenario == "start-in-contact" && n == 0;
        if r.json["point"].is_null() {
            table.push_str(" not observable\n");
            let allowed = may_be_unobservable && r.json["observable"] == false;
            if !allowed {
                fail.push(format!(
                    "truth contact {k}: no point (observable in the truth: {})",
                    item.observable
                ));
            }
            continue;
        }
        let e = v3(&r.json["point"]) - item.point;
        let std = v3(&r.json["std"]);
        let c = Matrix3::from_fn(|a, b| f(&r.json["covariance"][a][b]));
        let nees = c.try_inverse().map_or(f64::INFINITY, |ci| e.dot(&(ci * e)));
        let z = (0..3).map(|a| (e[a] / std[a]).abs()).fold(0.0, f64::max);
        let _ = writeln!(
            table,
            " |e| {:.3} mm, sd {:.3} mm, NEES {nees:.2}, max|z| {z:.2}",
            e.norm() * 1e3,
            std.norm() * 1e3
        );
        if !(nees < nees_max && z < z_max) {
            fail.push(format!(
                "truth contact {k}: |e| {:.3} mm, NEES {nees:.2} (bound {nees_max:.2}), max|z| {z:.2} (bound {z_max:.2})",
                e.norm() * 1e3
            ));
        }
    }

    // Flags.
    for (j, r) in reports.iter().enumerate() {
        let first_of_start = scenario == "start-in-contact" && by_report[j].contains(&0);
        if r.has("open_at_start") != first_of_start {
            fail.push(format!(
                "report {j}: open_at_start is {}, expected {first_of_start}",
                r.has("open_at_start")
            ));
        }
    }
    if scenario == "start-in-contact" && by_item[0].is_empty() {
        fail.push("the contact the log starts in is not reported".into());
    }
    for (k, item) in items.iter().enumerate().filter(|(_, i)| i.kind == "cable") {
        let own: Vec<usize> = by_item[k].iter().copied().filter(|&j| by_report[j] == [k]).collect();
        if own.len() > 1 {
            fail.push(format!("the cable catch gives {} reports of its own", own.len()));
        }
        for &j in &own {
            let _ = writeln!(
                table,
                "  cable {:.3}-{:.3} s -> report {j} flags {:?}",
                item.t0, item.t1, reports[j].flags
            );
            if !reports[j].has("baseline_shift") {
                fail.push(format!("the cable catch (report {j}) is not flagged baseline_shift"));
            }
        }
    }
    let sample = 1.0 / f(&truth["rate_hz"]) + 1e-9;
    for &k in &contacts {
        if let (Some([h0, h1]), [j]) = (items[k].hold, by_item[k].as_slice()) {
            let r = &reports[*j];
            if !(r.t0 <= h0 + sample && r.t1 >= h1 - sample) {
                fail.push(format!(
                    "hold {k}: report {:.3}-{:.3} s does not span the plateau {h0:.3}-{h1:.3} s",
                    r.t0, r.t1
                ));
            }
        }
    }

    // Spikes.
    let spikes = detectable_spikes(truth, out, csv);
    let reported = out["log"]["spikes"].as_u64().unwrap() as i64;
    let _ = writeln!(
        table,
        "  spikes: {} injected, {} above the threshold, {reported} reported",
        truth["faults"]["spikes"].as_array().unwrap().len(),
        spikes.len()
    );
    if (reported - spikes.len() as i64).abs() > SPIKE_COUNT_SLACK {
        fail.push(format!(
            "log.spikes {reported}, {} injected above the threshold",
            spikes.len()
        ));
    }
    for (j, r) in reports.iter().enumerate() {
        let inside = spikes.iter().filter(|&&t| t >= r.t0 && t <= r.t1).count() as i64;
        let counted = r.json["spikes"].as_u64().unwrap() as i64;
        if (counted - inside).abs() > SPIKE_COUNT_SLACK {
            fail.push(format!(
                "report {j}: {counted} spikes, {inside} injected above the threshold in it"
            ));
        }
    }
    let label = format!("{scenario} seed {seed}");
    (fail.into_iter().map(|m| format!("{label}: {m}")).collect(), table)
}

/// Runs `scenario` for every seed of [`seeds`] and asserts that nothing failed.
fn check(scenario: &str) {
    check_seeds(scenario, &seeds());
}

/// Runs `scenario` for `seeds` and asserts that nothing failed.
fn check_seeds(scenario: &str, seeds: &[u64]) {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    let mut tables = String::new();
    for &seed in seeds {
        let (csv, truth) = simulate_log(dir.path(), scenario, seed);
        let out = locate(&csv);
        let (fail, table) = check_log(scenario, seed, &truth, &out, &csv);
        failures.extend(fail);
        tables.push_str(&table);
    }
    eprintln!("{tables}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_bounds_are_the_chi_square_and_gaussian_quantiles() {
    // Tabulated: χ²(3) upper 10⁻³ quantile 16.266; Gaussian two-sided
    // 10⁻³ and 10⁻³/3: 3.2905 and 3.5879.
    let (nees, z) = per_contact_bounds(1);
    assert!((nees - 16.266).abs() < 1e-3 && (z - 3.5879).abs() < 1e-4, "{nees} {z}");
    let z = chi2_upper_quantile(1, 1e-3).sqrt();
    assert!((z - 3.2905).abs() < 1e-4, "{z}");
    // 60 contacts: 24.841 and 4.5426, as `indep_logs.py`'s per_contact_bounds(60).
    let (nees, z) = per_contact_bounds(60);
    assert!((nees - 24.841).abs() < 1e-3 && (z - 4.5426).abs() < 1e-4, "{nees} {z}");
}

/// The checks above fail on wrong answers: the real output of two logs,
/// each changed in one way, gives the failure meant for it.
#[test]
fn the_checks_catch_what_they_are_for() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, truth) = simulate_log(dir.path(), "start-in-contact", 1);
    let out = locate(&csv);
    let failures = |out: &Value| check_log("start-in-contact", 1, &truth, out, &csv).0.join("\n");
    assert_eq!(failures(&out), "", "the real output passes");
    let changed = |change: &dyn Fn(&mut Value)| {
        let mut o = out.clone();
        change(&mut o);
        failures(&o)
    };
    let missed = changed(&|o| {
        o["contacts"].as_array_mut().unwrap().remove(2);
    });
    assert!(missed.contains("truth contact 2: 0 overlapping reports"), "{missed}");
    let merged = changed(&|o| {
        let end = o["contacts"][4]["t_end"].clone();
        o["contacts"][3]["t_end"] = end;
        o["contacts"].as_array_mut().unwrap().remove(4);
    });
    assert!(merged.contains("report 3 merges truth events [3, 4]"), "{merged}");
    let spurious = changed(&|o| {
        let mut extra = o["contacts"][4].clone();
        extra["t_start"] = 4.3.into();
        extra["t_end"] = 4.4.into();
        o["contacts"].as_array_mut().unwrap().push(extra);
    });
    assert!(
        spurious.contains("report 5 (4.300-4.400 s) overlaps no truth event"),
        "{spurious}"
    );
    let off = changed(&|o| {
        let c = &mut o["contacts"][1];
        let x = f(&c["point"][0]) + 6.0 * f(&c["std"][0]);
        c["point"][0] = x.into();
    });
    assert!(off.contains("truth contact 1: |e|"), "{off}");
    let unflagged = changed(&|o| o["contacts"][0]["flags"] = Value::Array(Vec::new()));
    assert!(unflagged.contains("report 0: open_at_start is false"), "{unflagged}");
    let spikes = changed(&|o| o["log"]["spikes"] = 2.into());
    assert!(spikes.contains("log.spikes 2, 0 injected"), "{spikes}");

    let (csv, truth) = simulate_log(dir.path(), "hold", 1);
    let out = locate(&csv);
    let failures = |out: &Value| check_log("hold", 1, &truth, out, &csv).0.join("\n");
    assert_eq!(failures(&out), "", "the real output passes");
    let mut cut = out.clone();
    let h1 = f(&truth["events"][1]["hold_interval"][1]);
    cut["contacts"][1]["t_end"] = (h1 - 0.1).into();
    let cut = failures(&cut);
    assert!(cut.contains("hold 1: report"), "{cut}");

    let (csv, truth) = simulate_log(dir.path(), "cable", 1);
    let out = locate(&csv);
    let failures = |out: &Value| check_log("cable", 1, &truth, out, &csv).0.join("\n");
    assert_eq!(failures(&out), "", "the real output passes");
    let mut unflagged = out.clone();
    unflagged["contacts"][0]["flags"] = Value::Array(Vec::new());
    let unflagged = failures(&unflagged);
    assert!(unflagged.contains("not flagged baseline_shift"), "{unflagged}");
    let mut twice = out.clone();
    let mut second = twice["contacts"][0].clone();
    second["t_start"] = 0.79.into();
    second["t_end"] = 0.8.into();
    twice["contacts"].as_array_mut().unwrap().insert(1, second);
    let twice = failures(&twice);
    assert!(twice.contains("the cable catch gives 2 reports of its own"), "{twice}");
}

#[test]
fn dense_spikes() {
    check("dense-spikes");
}

#[test]
fn spikes_only() {
    check("spikes-only");
}

#[test]
fn spike_before() {
    check("spike-before");
}

#[test]
fn moving_wrist() {
    check("moving-wrist");
}

#[test]
fn taps() {
    check("taps");
}

#[test]
fn start_in_contact() {
    check("start-in-contact");
}

#[test]
fn cable() {
    check("cable");
}

#[test]
fn drift() {
    check("drift");
}

#[test]
fn hold() {
    check("hold");
}

/// More seeds of `dense-spikes` (4-30): each contact counts only the spikes
/// within its own span.
#[test]
fn dense_spikes_seeds_4_to_30() {
    check_seeds("dense-spikes", &(4..=30).collect::<Vec<_>>());
}

/// More seeds of `hold` (4-30): with the turning ramp set aside the robust
/// fit falls back to least squares rather than losing the point.
#[test]
fn hold_seeds_4_to_30() {
    check_seeds("hold", &(4..=30).collect::<Vec<_>>());
}
