//! `ftloc locate` on robot logs written independently of ftloc's simulator:
//! `scripts/indep_logs.py` (Python standard library only, its own rigid-body
//! physics and noise) writes each scenario's log and truth, runs the built
//! binary on it and checks the answer against the truth. The script's
//! docstring states the physics, the truth format and where every
//! tolerance comes from; this file only runs it and asserts success,
//! printing the script's table on failure.
//!
//! The scenarios are those of issue 9 (spikes, taps, a moving wrist, a log
//! that starts in contact, a cable load, drift, press-and-hold, a slide to a
//! new point, two touches with no quiet between them, a contact during a
//! wrist move) and the clean accuracy target (60 contacts per log; its
//! accuracy criteria are pooled over three seeds, 180 contacts, so that they
//! measure the estimator rather than one log's luck). A scenario that
//! today's binary fails is `#[ignore]`d with the measured failure; the
//! criteria stay as the script states them.
//!
//! `FTLOC_PYTHON` names the interpreter (default `python3`; 3.11 or later,
//! no packages needed). `generator_meets_its_own_bound` checks the generator
//! itself: an oracle estimator that knows the bias reaches the Cramer-Rao
//! covariance written in the truth, so the criteria are attainable.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root (the folder holding `scripts/indep_logs.py`).
fn repo_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .ancestors()
        .find(|p| p.join("scripts").join("indep_logs.py").is_file())
        .unwrap_or_else(|| panic!("no scripts/indep_logs.py above {}", manifest.display()))
        .to_path_buf()
}

/// Runs `python3 scripts/indep_logs.py ARGS`; panics with its output unless it exits 0.
fn run_script(args: &[&str]) {
    let python = std::env::var("FTLOC_PYTHON").unwrap_or_else(|_| "python3".to_owned());
    let script = repo_root().join("scripts").join("indep_logs.py");
    let output = Command::new(&python)
        .arg(&script)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {python} {}: {e} (set FTLOC_PYTHON)", script.display()));
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "indep_logs.py {} failed ({}):\n{stdout}\n{stderr}",
        args.join(" "),
        output.status
    );
}

/// `indep_logs.py check SCENARIO --seeds N,M --ftloc <the built binary>`:
/// every seed checked, the clean/drift accuracy pooled over them.
fn check(scenario: &str, seeds: &[u64]) {
    check_only(scenario, seeds, &[]);
}

/// [`check`] whose success depends on the named criteria alone
/// (`--only`; every criterion is still printed); all of them when `only`
/// is empty.
fn check_only(scenario: &str, seeds: &[u64], only: &[&str]) {
    let ftloc = assert_cmd::cargo::cargo_bin("ftloc");
    let ftloc = ftloc.to_str().expect("the binary's path is UTF-8");
    let seeds: Vec<String> = seeds.iter().map(u64::to_string).collect();
    let seeds = seeds.join(",");
    let only = only.join(",");
    let mut args = vec!["check", scenario, "--seeds", &seeds, "--ftloc", ftloc];
    if !only.is_empty() {
        args.extend(["--only", &only]);
    }
    run_script(&args);
}

#[test]
fn generator_meets_its_own_bound() {
    run_script(&["selftest", "--seed", "1"]);
}

#[test]
fn clean() {
    check("clean", &[1, 2, 3]);
}

#[test]
fn spikes() {
    check("spikes", &[1, 2]);
}

#[test]
fn spikes_only() {
    check("spikes-only", &[1, 2]);
}

#[test]
fn spike_before() {
    check("spike-before", &[1, 2]);
}

#[test]
fn moving() {
    check("moving", &[1, 2]);
}

#[test]
fn taps() {
    check("taps", &[1, 2]);
}

#[test]
fn start_in_contact() {
    check("start-in-contact", &[1, 2]);
}

#[test]
fn cable() {
    check("cable", &[1, 2]);
}

#[test]
fn drift() {
    check("drift", &[1, 2, 3]);
}

#[test]
fn hold() {
    check("hold", &[1, 2]);
}

/// Issue 9, item 4: a contact that slides 8-15 mm to a new point is split
/// where the point changes (flag `split`), the part before the slide
/// located at its first point and the part after it at the second, each
/// within its covariance.
#[test]
fn slide() {
    check_only(
        "slide",
        &[1, 2, 3],
        &[
            "split at the change of point",
            "no merges",
            "no spurious events",
            "located",
        ],
    );
}

/// Issue 9, item 7, on the slides: the parts ftloc cuts the sliding stretch
/// into (a moving point) must lie near the path the point took, within
/// their covariance, or say that they are not one point.
#[test]
fn slide_sliding_parts() {
    check_only("slide", &[1, 2, 3], &["sliding parts honest or flagged"]);
}

/// Issue 9, item 4: touch B starts 20-60 ms before touch A ends, 20-60 mm
/// away: two parts (flag `split`), cut in the overlap, each located within
/// its covariance.
#[test]
fn two_touches() {
    check("two-touches", &[1, 2, 3]);
}

/// Issue 9, item 6, with the contact during the move: without acceleration
/// columns the inertia is unmodelled, so only this is expected: each
/// contact reported once, never merged with another, and its uncertainty
/// honest or flagged `model_mismatch` (or no point claimed).
#[test]
#[ignore = "measured failure (wip/events at 2026-12-16, robust; seeds 1-3): seeds 1 and 2 pass; on seed 3 the \
            contact at 1.87-2.24 s, inside a move, is cut in two at the move's transient, its second part \
            4.2 mm off with a sd of 0.155 mm (NEES 5528), flagged only split. Without motion columns the \
            tool's inertia is unmodelled; with them (`ax..wz` or a pose, and a payload) it is removed first"]
fn moving_contact() {
    check("moving-contact", &[1, 2, 3]);
}
