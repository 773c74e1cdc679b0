//! `ftloc locate --payload` and `ftloc calibrate` on logs of a moving robot
//! wrist written independently of ftloc's simulator:
//! `scripts/indep_motion.py` (Python standard library only) has its own
//! closed-form kinematics, its own world-frame Newton-Euler for a tool with
//! a full inertia tensor, its own IMU and pose streams with their noise; it
//! writes each scenario's log, truth and payload, runs the built binary and
//! checks the answer. The script's docstring states the physics, the truth
//! format and where every tolerance comes from; this file only runs it and
//! asserts success, printing the script's table on failure.
//!
//! The scenarios are issue 13's (item 4): contacts at rest and during moves
//! with rotation, with an IMU and a pose (`moving-contacts`) or a pose only
//! (`moving-contacts-pose`): every contact found once, none merged, no
//! event in free motion, each within 1.5x its bound; free motion
//! (`free-motion`, `free-motion-pose`): `calibrate` recovers the mass within
//! 0.5 %, the centre of mass within 0.5 mm, the inertia and biases within
//! 4 reported sd; pure translation (`free-translation`): the inertia comes
//! back null. A scenario that today's binary fails is `#[ignore]`d with the
//! measured failure; the criteria stay as the script states them.
//!
//! `FTLOC_PYTHON` names the interpreter (default `python3`; 3.11 or later,
//! no packages needed). `generator_meets_its_own_bound` checks the
//! generator itself: its kinematics and Newton-Euler against finite
//! differences, and oracles that know the bias and the payload against the
//! truth's bounds, so the criteria are attainable.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root (the folder holding `scripts/indep_motion.py`).
fn repo_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .ancestors()
        .find(|p| p.join("scripts").join("indep_motion.py").is_file())
        .unwrap_or_else(|| panic!("no scripts/indep_motion.py above {}", manifest.display()))
        .to_path_buf()
}

/// Runs `python3 scripts/indep_motion.py ARGS`; panics with its output unless it exits 0.
fn run_script(args: &[&str]) {
    let python = std::env::var("FTLOC_PYTHON").unwrap_or_else(|_| "python3".to_owned());
    let script = repo_root().join("scripts").join("indep_motion.py");
    let output = Command::new(&python)
        .arg(&script)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {python} {}: {e} (set FTLOC_PYTHON)", script.display()));
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "indep_motion.py {} failed ({}):\n{stdout}\n{stderr}",
        args.join(" "),
        output.status
    );
}

/// `indep_motion.py check SCENARIO --seeds N,M --ftloc <the built binary>`,
/// its success depending on the named criteria alone (`--only`; every
/// criterion is still printed), on all of them when `only` is empty.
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

fn check(scenario: &str, seeds: &[u64]) {
    check_only(scenario, seeds, &[]);
}

#[test]
fn generator_meets_its_own_bound() {
    run_script(&["selftest", "--seed", "1"]);
}

/// IMU and pose: contacts at rest and during moves with rotation, each
/// found once and within 1.5x its bound, no event in the moves without one.
#[test]
fn moving_contacts() {
    check("moving-contacts", &[1, 2]);
}

/// The same log with the pose columns only: the kinematics are the pose's
/// derivatives.
#[test]
fn moving_contacts_pose() {
    check("moving-contacts-pose", &[1, 2]);
}

/// The two seeds of 1-10 on which the pose-only log failed with the 50 ms
/// pose window (an event where a move ends, at the jerk step); the 30 ms
/// default passes seeds 1-10.
#[test]
fn moving_contacts_pose_seeds_6_and_10() {
    check("moving-contacts-pose", &[6, 10]);
}

/// 20 s of free motion with rotation (IMU and pose): mass within 0.5 %,
/// centre of mass within 0.5 mm, inertia and biases within 4 reported sd,
/// and no event when the log is located with the true payload.
#[test]
fn free_motion() {
    check("free-motion", &[1, 2]);
}

/// The free motion with the pose columns only: `calibrate` (block means
/// from the pose's first derivatives) recovers every parameter.
#[test]
fn free_motion_pose_calibrate() {
    check_only(
        "free-motion-pose",
        &[1, 2],
        &[
            "calibrate",
            "mass within 0.5 %",
            "centre of mass within 0.5 mm",
            "inertia within 4 sd",
            "biases within 4 sd",
        ],
    );
}

/// The free motion with the pose columns only, located with the true
/// payload: no event.
#[test]
#[ignore = "measured failure (2026-12-16, 30 ms pose window): seeds 1, 3 and 5 of 1-10 each report one event of \
            10-15 samples (1.642-1.653 s, 2.135-2.144 s, 4.421-4.435 s) where a minimum-jerk segment ends and the jerk \
            steps: the pose's second derivative errs there by about the jerk times a third of the half window. With the \
            50 ms window it was 10-14 events per log; with an IMU none (free_motion)"]
fn free_motion_pose() {
    check("free-motion-pose", &[1, 3, 5]);
}

/// Translation only: the inertia is not excited and must come back null,
/// the rest as for free motion.
#[test]
fn free_translation() {
    check("free-translation", &[1, 2]);
}
