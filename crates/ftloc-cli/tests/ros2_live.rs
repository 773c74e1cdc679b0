//! `ftloc ros2` against an independent DDS implementation: Eclipse Cyclone
//! DDS through its Python binding (scripts/ros2_peer.py, in a venv made
//! under `target/ros2-venv` from scripts/requirements-ros2.txt, or the
//! Python that `FTLOC_ROS2_PYTHON` names).
//!
//! Every run happens inside a network namespace made here that holds only
//! `lo` (`unshare -n`, or `unshare -rn` when not root): ftloc with
//! `--localhost-only`, Cyclone with multicast off and the unicast peer
//! 127.0.0.1, so no DDS packet can leave the machine. Where no namespace
//! can be made the tests print why and pass without running (there is no
//! safe place for DDS traffic then).
//!
//! Needs the cargo feature `ros2-live`:
//! `cargo test -p ftloc-cli --features ros2-live --test ros2_live`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

mod venv_support;
use venv_support::{Venv, repo_root};

/// The Python with `cyclonedds`; panics (failing the test) when there is none.
fn peer_python() -> PathBuf {
    static PYTHON: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    Venv {
        name: "ros2-venv",
        requirements: "requirements-ros2.txt",
        env_var: "FTLOC_ROS2_PYTHON",
        check: "import cyclonedds.domain, cyclonedds.idl",
        what: "cyclonedds",
    }
    .python_or_panic(&PYTHON)
}

/// The `unshare` arguments that make a network namespace here (`-n` as
/// root, `-rn` in a user namespace otherwise), or why none can be made.
fn namespace_args() -> Result<&'static [&'static str], String> {
    static ARGS: OnceLock<Result<&'static [&'static str], String>> = OnceLock::new();
    ARGS.get_or_init(|| {
        let mut reasons = Vec::new();
        for args in [&["-n"][..], &["-rn"][..]] {
            let out = Command::new("unshare")
                .args(args)
                .args(["sh", "-c", "ip link set lo up && ip -o link show | wc -l"])
                .output();
            match out {
                Ok(o) if o.status.success() && String::from_utf8_lossy(&o.stdout).trim() == "1" => return Ok(args),
                Ok(o) => reasons.push(format!(
                    "unshare {}: {} {}",
                    args.join(" "),
                    o.status,
                    String::from_utf8_lossy(&o.stderr).trim()
                )),
                Err(e) => reasons.push(format!("unshare {}: {e}", args.join(" "))),
            }
        }
        Err(reasons.join("; "))
    })
    .clone()
}

/// Runs scripts/ros2_peer.py in a fresh namespace holding only `lo`;
/// `None` (and a printed reason) when no namespace can be made.
fn run_peer(dir: &Path, extra: &[&str]) -> Option<(i32, Value, String)> {
    let ns = match namespace_args() {
        Ok(a) => a,
        Err(why) => {
            println!("SKIPPED: no network namespace can be made here ({why}); DDS runs only inside one");
            return None;
        }
    };
    let python = peer_python();
    let script = repo_root().join("scripts").join("ros2_peer.py");
    let out = Command::new("timeout")
        .arg("180")
        .arg("unshare")
        .args(ns)
        .args(["sh", "-c", "ip link set lo up && exec \"$@\"", "sh"])
        .arg(&python)
        .arg(&script)
        .arg("--ftloc")
        .arg(env!("CARGO_BIN_EXE_ftloc"))
        .arg("--csv")
        .arg(dir.join("wrench.csv"))
        .arg("--truth")
        .arg(dir.join("truth.json"))
        .args(extra)
        .output()
        .expect("run the peer");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let report: Value = stdout
        .lines()
        .rev()
        .find_map(|l| serde_json::from_str(l).ok())
        .unwrap_or_else(|| panic!("the peer printed no report ({}):\n{stdout}\n{stderr}", out.status));
    Some((out.status.code().unwrap_or(-1), report, stderr))
}

fn simulated(args: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ftloc"))
        .arg("simulate")
        .args(args)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    dir
}

fn simulated_press() -> tempfile::TempDir {
    simulated(&["press", "--seed", "1"])
}

fn assert_passed(code: i32, report: &Value, stderr: &str) {
    let pretty = serde_json::to_string_pretty(report).unwrap();
    assert_eq!(code, 0, "the peer's checks failed:\n{pretty}\n{stderr}");
    assert_eq!(report["failures"].as_array().map(Vec::len), Some(0), "{pretty}");
}

#[test]
fn contacts_come_back_over_dds_to_cyclone() {
    let dir = simulated_press();
    let Some((code, report, stderr)) = run_peer(dir.path(), &["--rate", "1000", "--timeout", "30"]) else {
        return;
    };
    println!("{}", serde_json::to_string_pretty(&report).unwrap());
    assert_passed(code, &report, &stderr);
    // The press scenario has three presses; each came back on all three topics.
    assert_eq!(report["expected_contacts"], 3);
    for topic in ["contact", "pose", "markers"] {
        assert_eq!(report["received"][topic], 3, "{topic}");
    }
    let summary = &report["summary"];
    assert_eq!(summary["received"], 6201);
    assert_eq!(summary["lost"], 0);
    assert_eq!(summary["contacts"], 3);
    assert_eq!(summary["published_contacts"], 3);
    assert_eq!(summary["stopped"], "interrupted");
    // A clean press warns of nothing; the lists are there, as in `ftloc live`'s summary.
    assert_eq!(summary["warnings"], serde_json::json!([]), "{summary}");
    assert_eq!(summary["warning_details"], serde_json::json!([]), "{summary}");
}

#[test]
fn a_lone_wrench_topic_is_found_without_topic_and_the_domain_is_honoured() {
    let dir = simulated_press();
    let Some((code, report, stderr)) = run_peer(
        dir.path(),
        &[
            "--rate",
            "4000",
            "--topic",
            "/bota/ft_sensor/wrench",
            "--domain",
            "7",
            "--timeout",
            "30",
        ],
    ) else {
        return;
    };
    assert_passed(code, &report, &stderr);
    assert_eq!(report["summary"]["topic"], "/bota/ft_sensor/wrench");
    assert_eq!(report["summary"]["domain_id"], 7);
    assert!(
        report["ftloc_stderr"]
            .as_str()
            .is_some_and(|s| s.contains("listening on /bota/ft_sensor/wrench")),
        "{report}"
    );
}

#[test]
fn another_domain_hears_nothing() {
    let dir = simulated_press();
    let Some((code, report, _)) = run_peer(dir.path(), &["--domain", "3", "--ftloc-domain", "4", "--timeout", "4"])
    else {
        return;
    };
    // The peer never matches ftloc's subscription: a setup failure (3), and
    // ftloc exits cleanly on SIGINT with nothing received.
    assert_eq!(code, 3, "{report}");
    assert!(
        report["setup"].as_str().is_some_and(|s| s.contains("no match")),
        "{report}"
    );
    assert_eq!(report["ftloc_exit"], 0, "{report}");
    assert_eq!(report["summary"]["received"], 0, "{report}");
    assert_eq!(report["summary"]["domain_id"], 4, "{report}");
}

/// A moving robot: the first 7 s of `moving-contacts` (IMU and pose
/// columns, payload with inertia), its motion published beside the
/// wrenches as `mode` says; the peer checks the contacts against `ftloc
/// live --replay --payload` (the same pipeline), `ftloc locate --payload`
/// (within 3 sd) and the truth (1 mm), and that no sample went without its
/// motion.
fn moving_robot(mode: &str) -> Value {
    let dir = simulated(&["moving-contacts", "--seed", "1", "--duration-secs", "7"]);
    let payload = dir.path().join("payload.json");
    let Some((code, report, stderr)) = run_peer(
        dir.path(),
        &[
            "--rate",
            "2000",
            "--timeout",
            "30",
            "--motion",
            mode,
            "--payload",
            payload.to_str().unwrap(),
        ],
    ) else {
        return Value::Null;
    };
    println!("{}", serde_json::to_string_pretty(&report).unwrap());
    assert_passed(code, &report, &stderr);
    // Five presses start in the first 7 s, two of them while the wrist moves.
    assert_eq!(report["expected_contacts"], 5, "{report}");
    assert_eq!(report["summary"]["contacts"], 5, "{report}");
    assert_eq!(report["summary"]["received"], 7001, "{report}");
    // Every motion message, but for at most 0.1 % that best effort may drop
    // on a loaded machine (the peer's check; 7 of 7001).
    let lost = report["motion_lost"].as_i64();
    assert!(lost.is_some_and(|l| (0..=7).contains(&l)), "{report}");
    report
}

#[test]
fn a_moving_robot_with_an_imu_topic_is_compensated_live() {
    moving_robot("imu");
}

#[test]
fn a_moving_robot_with_a_pose_topic_is_compensated_live() {
    moving_robot("pose");
}

#[test]
fn a_moving_robot_with_the_pose_from_tf_is_compensated_live() {
    let report = moving_robot("tf");
    if !report.is_null() {
        assert_eq!(
            report["motion_summary"]["tf_chain"], "chain world → base_link → ft_sensor_link",
            "{report}"
        );
    }
}
