//! Every kind of bad input of issue 4, run through the real binary: exit 2
//! and exactly one line on stderr that names the place (file, line, column
//! when there is one) and says how to fix it; never a panic. Usable data
//! with a few missing values: exit 0 and a warning.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use ftloc_seeded::SplitMix64;

/// A small valid log: 1 kHz, 1.5 s, one press at (10, -20, 150) mm whose
/// direction turns, deterministic Gaussian noise (the seeded generator).
fn good_log(orientation: bool) -> String {
    let mut rng = SplitMix64::new(0x9e37_79b9_7f4a_7c15);
    let p = [0.01, -0.02, 0.15];
    let mut s = String::from("# a test log\nt,fx,fy,fz,tx,ty,tz");
    s.push_str(if orientation { ",qw,qx,qy,qz\n" } else { "\n" });
    for i in 0..1500 {
        let t = i as f64 * 1e-3;
        let mut f = [0.0; 3];
        if (0.5..1.0).contains(&t) {
            let a = std::f64::consts::PI * (t - 0.5) / 0.5;
            let turn = std::f64::consts::TAU * (t - 0.5) / 0.5;
            f = [3.0 * a.sin() * turn.cos(), 3.0 * a.sin() * turn.sin(), -10.0 * a.sin()];
        }
        let m = [
            p[1] * f[2] - p[2] * f[1],
            p[2] * f[0] - p[0] * f[2],
            p[0] * f[1] - p[1] * f[0],
        ];
        s.push_str(&format!("{t:.3}"));
        for v in f {
            s.push_str(&format!(",{:.5}", v + 0.02 * rng.gaussian()));
        }
        for v in m {
            s.push_str(&format!(",{:.6}", v + 0.002 * rng.gaussian()));
        }
        if orientation {
            s.push_str(",1,0,0,0");
        }
        s.push('\n');
    }
    s
}

struct Case {
    dir: tempfile::TempDir,
}

impl Case {
    fn new() -> Self {
        Self {
            dir: tempfile::tempdir().unwrap(),
        }
    }

    fn file(&self, name: &str, content: impl AsRef<[u8]>) -> PathBuf {
        let path = self.dir.path().join(name);
        std::fs::write(&path, content).unwrap();
        path
    }
}

fn ftloc(args: &[&str], file: &Path) -> std::process::Output {
    Command::cargo_bin("ftloc")
        .unwrap()
        .arg(args[0])
        .arg(file)
        .args(&args[1..])
        .output()
        .unwrap()
}

/// Asserts exit 2 and one stderr line containing every `needles`; returns the line.
fn assert_bad(output: &std::process::Output, needles: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert_eq!(output.status.code(), Some(2), "exit status, stderr: {stderr}");
    assert!(
        output.stdout.is_empty(),
        "nothing on stdout: {}",
        String::from_utf8_lossy(&output.stdout)
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line on stderr: {stderr}");
    assert!(lines[0].starts_with("ftloc: error: "), "{stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "{n:?} missing in: {stderr}");
    }
    lines[0].to_owned()
}

fn locate_bad(name: &str, content: impl AsRef<[u8]>, extra: &[&str], needles: &[&str]) -> String {
    let case = Case::new();
    let path = case.file(name, content);
    let mut args = vec!["locate"];
    args.extend_from_slice(extra);
    assert_bad(&ftloc(&args, &path), needles)
}

#[test]
fn empty_file() {
    locate_bad("empty.csv", "", &[], &["empty.csv", "empty", "header"]);
    locate_bad(
        "comments.csv",
        "# only\n\n# comments\n",
        &[],
        &["comments.csv", "empty"],
    );
}

#[test]
fn header_only() {
    locate_bad("h.csv", "t,fx,fy,fz,tx,ty,tz\n", &[], &["h.csv:1", "no data rows"]);
}

#[test]
fn missing_columns() {
    let line = locate_bad(
        "m.csv",
        "t,fx,fy,fz,tx,ty\n0,1,2,3,4,5\n",
        &[],
        &["m.csv:1", "torque z", "found columns"],
    );
    assert!(line.contains("tx,ty,tz"), "lists the accepted names: {line}");
    locate_bad(
        "nt.csv",
        "fx,fy,fz,tx,ty,tz\n1,2,3,4,5,6\n",
        &[],
        &["nt.csv:1", "time", "--rate"],
    );
}

#[test]
fn unknown_units() {
    let log = good_log(false);
    locate_bad(
        "u.csv",
        &log,
        &["--torque-unit", "lbf*in"],
        &["--torque-unit", "Nm, Nmm"],
    );
    locate_bad("u.csv", &log, &["--force-unit", "kN"], &["--force-unit", "N, mN"]);
}

#[test]
fn non_numeric_field() {
    let mut log = good_log(false);
    log = log.replacen("\n0.700,", "\n0.700,oops,", 1);
    locate_bad("n.csv", log, &[], &["n.csv:", "column 2 (fx)", "\"oops\"", "number"]);
}

#[test]
fn short_row() {
    let log = good_log(false) + "1.500,1,2\n";
    locate_bad("s.csv", log, &[], &["s.csv:1503", "3 fields", "7"]);
}

#[test]
fn time_backwards_and_repeating() {
    let log = good_log(false) + "1.2,0,0,0,0,0,0\n";
    locate_bad("b.csv", log, &[], &["b.csv:1503", "column 1 (t)", "before", "sort"]);
    let log = good_log(false) + "1.499,0,0,0,0,0,0\n";
    locate_bad("r.csv", log, &[], &["r.csv:1503", "repeats"]);
}

#[test]
fn absurd_magnitude() {
    let log = good_log(false) + "1.6,1,2,3e8,4,5,6\n";
    locate_bad("a.csv", log, &[], &["a.csv:1503", "column 4 (fz)", "--force-unit"]);
}

#[test]
fn file_does_not_exist() {
    let case = Case::new();
    let missing = case.dir.path().join("nope.csv");
    assert_bad(
        &ftloc(&["locate"], &missing),
        &["nope.csv", "cannot open", "check the path"],
    );
    assert_bad(&ftloc(&["calibrate"], &missing), &["nope.csv", "cannot open"]);
}

#[test]
fn random_bytes() {
    // A fixed seeded stream: binary noise, and noise of printable bytes.
    let mut rng = SplitMix64::new(88_172_645_463_325_252);
    for round in 0..6 {
        let bytes: Vec<u8> = (0..4096)
            .map(|_| {
                let b = rng.next_u64() as u8;
                if round % 2 == 0 {
                    b
                } else {
                    b"0123456789,.-e\n#\"tfx "[b as usize % 21]
                }
            })
            .collect();
        locate_bad(&format!("rand{round}.csv"), bytes, &[], &[&format!("rand{round}.csv")]);
    }
}

#[test]
fn a_few_nan_and_infinite_values_are_skipped_with_a_warning() {
    let log = good_log(false)
        .replacen("\n0.200,", "\n0.200,NaN,", 1)
        .replacen("\n0.300,", "\n0.300,inf,", 1);
    let case = Case::new();
    let path = case.file("nan.csv", log);
    let output = ftloc(&["locate", "--format", "json"], &path);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("warning") && stderr.contains("skipped 2 of 1500 rows"),
        "{stderr}"
    );
    let out: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(out["contacts"].as_array().unwrap().len(), 1, "{out}");
}

#[test]
fn many_nan_values_are_an_error() {
    let mut log = good_log(false);
    for i in 0..100 {
        let t = format!("\n{:.3},", 0.1 + i as f64 * 1e-3);
        log = log.replacen(&t, &format!("{t}nan,"), 1);
    }
    locate_bad("many.csv", log, &[], &["many.csv", "100 of 1500 rows", "at most 5%"]);
}

#[test]
fn bad_quaternion() {
    let log = good_log(true).replace(",1,0,0,0\n", ",2,0,0,0\n");
    locate_bad("q.csv", log, &[], &["q.csv:3", "column 8 (qw)", "norm"]);
}

#[test]
fn bad_flags() {
    let log = good_log(false);
    locate_bad(
        "f.csv",
        &log,
        &["--method", "magic"],
        &["--method", "lsq, robust or paper"],
    );
    locate_bad("f.csv", &log, &["--format", "xml"], &["--format", "table, json or csv"]);
    locate_bad("f.csv", &log, &["--rate", "-3"], &["--rate", "positive"]);
    locate_bad("f.csv", &log, &["--noise-force", "0.02"], &["--noise-torque"]);
    locate_bad("f.csv", &log, &["--topic", "/wrench"], &["--topic", "ROS 2 bags"]);
}

#[test]
fn payload_problems() {
    let case = Case::new();
    let log = case.file("p.csv", good_log(false));
    let good = case.file(
        "payload.json",
        r#"{"mass_kg": 0.5, "com_m": [0, 0, 0.05], "force_bias_n": [0, 0, 0], "torque_bias_nm": [0, 0, 0]}"#,
    );
    // A payload needs orientation columns.
    let out = ftloc(&["locate", "--payload", good.to_str().unwrap()], &log);
    assert_bad(&out, &["p.csv", "--payload", "qw,qx,qy,qz"]);
    // A payload file that is missing, not JSON, or lacks a field.
    let with_q = case.file("q.csv", good_log(true));
    let missing = case.dir.path().join("none.json");
    assert_bad(
        &ftloc(&["locate", "--payload", missing.to_str().unwrap()], &with_q),
        &["none.json", "cannot open"],
    );
    let broken = case.file("broken.json", "{\"mass_kg\": 0.5,\n \"com_m\": [0, 0]\n}");
    assert_bad(
        &ftloc(&["locate", "--payload", broken.to_str().unwrap()], &with_q),
        &["broken.json:2", "payload"],
    );
    let negative = case.file(
        "neg.json",
        r#"{"mass_kg": -1, "com_m": [0, 0, 0], "force_bias_n": [0, 0, 0], "torque_bias_nm": [0, 0, 0]}"#,
    );
    assert_bad(
        &ftloc(&["locate", "--payload", negative.to_str().unwrap()], &with_q),
        &["neg.json", "mass"],
    );
    // And the good payload with orientation columns works.
    let ok = ftloc(&["locate", "--payload", good.to_str().unwrap()], &with_q);
    assert_eq!(ok.status.code(), Some(0), "{}", String::from_utf8_lossy(&ok.stderr));
}

#[test]
fn calibrate_refusals() {
    let case = Case::new();
    // No orientation columns.
    let log = case.file("c.csv", good_log(false));
    assert_bad(&ftloc(&["calibrate"], &log), &["c.csv", "qw,qx,qy,qz"]);
    // One orientation only: the payload cannot be determined.
    let one = case.file("one.csv", good_log(true));
    assert_bad(
        &ftloc(&["calibrate"], &one),
        &["one.csv", "cannot identify the payload"],
    );
    assert_bad(
        &ftloc(&["calibrate", "--gravity", "0,0"], &one),
        &["--gravity", "three numbers"],
    );
    assert_bad(&ftloc(&["calibrate", "--format", "yaml"], &one), &["--format"]);
}

#[test]
fn torque_unit_mistake_is_warned_about() {
    // Torques written in N*mm but read as N*m: the points come out 1000
    // times too far, and a warning names the flag.
    let log: String = good_log(false)
        .lines()
        .map(|l| {
            if l.starts_with('#') || l.starts_with('t') {
                return format!("{l}\n");
            }
            let mut v: Vec<String> = l.split(',').map(str::to_owned).collect();
            for x in v.iter_mut().skip(4) {
                *x = format!("{}", x.parse::<f64>().unwrap() * 1000.0);
            }
            format!("{}\n", v.join(","))
        })
        .collect();
    let case = Case::new();
    let path = case.file("nmm.csv", log);
    let output = ftloc(&["locate"], &path);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("--torque-unit Nmm"), "{stderr}");
    let output = ftloc(&["locate", "--torque-unit", "Nmm"], &path);
    assert!(
        output.status.success() && output.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn no_command_is_one_line_and_exit_2() {
    let out = assert_cmd::Command::cargo_bin("ftloc").unwrap().output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("a command is needed"), "{stderr}");
}

/// A folder that is not a rosbag2 folder (no metadata.yaml): the same one
/// line and exit 2 from `locate` and `calibrate`, with and without the bag
/// flags (which a folder takes), naming the folder and what to give instead.
/// A folder with metadata.yaml is read as a bag (tests/cli/locate_bag.rs).
#[test]
fn folder_without_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("recording");
    std::fs::create_dir(&folder).unwrap();
    // A CSV inside does not make the folder a log.
    std::fs::write(folder.join("wrench.csv"), good_log(false)).unwrap();
    let expected = format!(
        "ftloc: error: {}: not a ROS 2 bag: the folder has no metadata.yaml; give the folder `ros2 bag record` wrote, \
         or its .mcap or .db3 file",
        folder.display()
    );
    for args in [
        &["locate"][..],
        &["locate", "--topic", "/wrench"],
        &["locate", "--format", "json"],
        &["calibrate"],
    ] {
        let line = assert_bad(&ftloc(args, &folder), &[]);
        assert_eq!(line, expected, "{args:?}");
    }
}
