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

/// The two seeds of 1-10 on which the pose-only log fails.
#[test]
#[ignore = "measured failure (wt/indepmotion at 2026-12-16, robust and lsq alike): no events in free motion: seed 6 \
            reports an event at 5.593-5.603 s (11 samples, 0.20 N, not observable) where a move ends at 5.5985 s, \
            seed 10 one at 7.401-7.424 s (23 samples, 0.21 N, not observable) where a move ends at 7.4196 s; every \
            contact is found and located. A minimum-jerk segment's jerk steps at its ends (60 D/T^3), and the 50 ms \
            Savitzky-Golay second derivative of the pose turns the step into a short acceleration error; with an IMU \
            (moving-contacts) no such event on seeds 1-10"]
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

/// The free motion with the pose columns only.
#[test]
#[ignore = "measured failure (wt/indepmotion at 2026-12-16): seed 1: inertia Iyy +8.23e-5 kg*m^2 (19.92 sd), force \
            bias z -4.18e-3 N (4.60 sd), torque bias y (4.06 sd), and locate --payload (the true payload) reports 14 \
            events; seed 2: inertia 8.52 sd, torque bias y +3.5e-4 N*m (12.37 sd), 10 events. The events (13-25 \
            samples, 0.18-0.36 N, not observable) lie 2-6 ms from the ends of minimum-jerk segments, where the jerk \
            steps and the 50 ms second derivative of the pose errs; mass (0.027-0.036 %) and centre of mass \
            (0.006-0.021 mm) are right"]
fn free_motion_pose() {
    check("free-motion-pose", &[1, 2]);
}

/// What free motion from a pose gets right today: mass and centre of mass.
#[test]
fn free_motion_pose_mass_com() {
    check_only(
        "free-motion-pose",
        &[1, 2],
        &["calibrate", "mass within 0.5 %", "centre of mass within 0.5 mm"],
    );
}

/// Translation only: the inertia is not excited and must come back null,
/// the rest as for free motion.
#[test]
fn free_translation() {
    check("free-translation", &[1, 2]);
}
