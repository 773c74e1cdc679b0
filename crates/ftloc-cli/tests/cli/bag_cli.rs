//! `ftloc convert` and `ftloc locate` on ROS 2 bags written by the
//! independent `rosbags` library from `ftloc simulate` output.

use crate::bag_support;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use bag_support::{make_bag, mcap_in, verify_mcap};

fn ftloc() -> Command {
    Command::cargo_bin("ftloc").expect("the ftloc binary")
}

/// `ftloc simulate SCENARIO --seed 1 --out DIR`: the CSV path.
fn simulate(dir: &Path, scenario: &str) -> PathBuf {
    let out = dir.join(format!("sim-{scenario}"));
    ftloc()
        .args(["simulate", scenario, "--seed", "1", "--out"])
        .arg(&out)
        .assert()
        .success();
    out.join("wrench.csv")
}

/// The data rows of a CONTRACT CSV as numbers (comments and header skipped).
fn csv_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.trim().parse::<f64>().expect("a number"))
                .collect()
        })
        .collect()
}

/// The rows of `ftloc convert`'s CSV (`t,t_ns,fx,...`) with the `t_ns`
/// column checked against `t` (its exact decimal) and dropped, so they
/// compare with the simulated log's rows.
fn converted_rows(text: &str) -> Vec<Vec<f64>> {
    let mut lines = text.lines();
    let header = lines.next().expect("a header");
    assert!(
        header.starts_with("t,t_ns,fx,fy,fz,tx,ty,tz"),
        "plain CSV, header first: {header}"
    );
    for line in lines.clone().take(2000) {
        let mut cells = line.split(',');
        let (t, t_ns) = (cells.next().unwrap(), cells.next().unwrap());
        let (secs, frac) = t.split_once('.').unwrap_or((t, ""));
        let exact = secs.parse::<i64>().unwrap() * 1_000_000_000 + format!("{frac:0<9}").parse::<i64>().unwrap();
        assert_eq!(exact, t_ns.parse::<i64>().unwrap(), "{line}");
    }
    csv_rows(text)
        .into_iter()
        .map(|mut row| {
            row.remove(1);
            row
        })
        .collect()
}

fn stderr_of(output: &std::process::Output) -> String {
    String::from_utf8_lossy(&output.stderr).to_string()
}

#[test]
fn convert_gives_back_the_simulated_csv() {
    let dir = bag_support::temp_dir();
    let csv = simulate(dir.path(), "press");
    let expected = csv_rows(&std::fs::read_to_string(&csv).unwrap());
    assert!(expected.len() > 1000);
    for (name, args) in [
        ("mcap", &["--storage", "mcap", "--compression", "zstd"][..]),
        ("sqlite", &["--storage", "sqlite3", "--big-endian"][..]),
    ] {
        let bag = dir.path().join(name);
        make_bag(&csv, &bag, args);
        let out = ftloc().arg("convert").arg(&bag).args(["--to", "csv"]).output().unwrap();
        assert!(out.status.success(), "{}", stderr_of(&out));
        let text = String::from_utf8(out.stdout).unwrap();
        let got = converted_rows(&text);
        // Same rows: the decimals of the CSV, through the bag, back to the same f64.
        assert_eq!(got, expected, "{name}");
        // --out FILE writes the same text.
        let file = dir.path().join(format!("{name}.csv"));
        ftloc()
            .arg("convert")
            .arg(&bag)
            .args(["--to", "csv", "--out"])
            .arg(&file)
            .assert()
            .success();
        assert_eq!(std::fs::read_to_string(&file).unwrap(), text);
        // Its provenance beside it.
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join(format!("{name}.meta.json"))).unwrap())
                .unwrap();
        assert_eq!(meta["source"]["topic"], "/ft_sensor/wrench");
        assert_eq!(meta["source"]["time"], "header.stamp");
        assert_eq!(meta["columns"][1]["name"], "t_ns");
    }
    // The topic list.
    let out = ftloc()
        .arg("convert")
        .arg(dir.path().join("mcap"))
        .arg("--list-topics")
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains(&format!(
            "/ft_sensor/wrench\tgeometry_msgs/msg/WrenchStamped\t{}",
            expected.len()
        )),
        "{text}"
    );
}

#[test]
fn convert_with_orientation_and_record_time() {
    let dir = bag_support::temp_dir();
    let csv = simulate(dir.path(), "moving-payload");
    let expected = csv_rows(&std::fs::read_to_string(&csv).unwrap());
    assert_eq!(expected[0].len(), 11, "the moving-payload log has orientation columns");
    let bag = dir.path().join("bag");
    make_bag(
        &csv,
        &bag,
        &[
            "--storage",
            "mcap",
            "--orientation-topic",
            "/tool/pose",
            "--record-offset-ns",
            "500000000",
        ],
    );
    let out = ftloc()
        .arg("convert")
        .arg(&bag)
        .args(["--orientation-topic", "/tool/pose"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    let got = converted_rows(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(got.len(), expected.len());
    for (g, e) in got.iter().zip(&expected) {
        assert_eq!(g[..7], e[..7]);
        // A quaternion through the bag is renormalized: equal to rounding (or sign).
        let dot: f64 = g[7..].iter().zip(&e[7..]).map(|(a, b)| a * b).sum();
        assert!((dot.abs() - 1.0).abs() < 1e-12, "{g:?} vs {e:?}");
    }
    let out = ftloc()
        .arg("convert")
        .arg(&bag)
        .arg("--use-record-time")
        .output()
        .unwrap();
    let got = converted_rows(&String::from_utf8(out.stdout).unwrap());
    for (g, e) in got.iter().zip(&expected) {
        assert!((g[0] - (e[0] + 0.5)).abs() < 1e-9, "{} vs {}", g[0], e[0]);
    }
}

#[test]
fn bad_bags_exit_2_with_one_line() {
    let dir = bag_support::temp_dir();
    let csv = simulate(dir.path(), "press");
    let two = dir.path().join("two");
    make_bag(&csv, &two, &["--storage", "mcap", "--extra-wrench-topic", "/b/wrench"]);
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["convert".into(), two.display().to_string()],
            "several geometry_msgs/msg/WrenchStamped topics",
        ),
        (
            vec![
                "convert".into(),
                two.display().to_string(),
                "--topic".into(),
                "/x".into(),
            ],
            "no topic /x",
        ),
        (
            vec!["convert".into(), dir.path().join("none.mcap").display().to_string()],
            "none.mcap",
        ),
        (vec!["convert".into(), csv.display().to_string()], "not a ROS 2 bag"),
        (
            vec!["convert".into(), two.display().to_string(), "--to".into(), "xml".into()],
            "--to csv",
        ),
    ];
    for (args, expect) in cases {
        let out = ftloc().args(&args).output().unwrap();
        let err = stderr_of(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // A truncated MCAP file.
    let file = mcap_in(&two);
    let bytes = std::fs::read(&file).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let out = ftloc()
        .arg("convert")
        .arg(&cut)
        .args(["--topic", "/b/wrench"])
        .output()
        .unwrap();
    let err = stderr_of(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("cut.mcap") && err.contains("MCAP"), "{err}");
}

/// The acceptance: the same contacts (to 1e-9 m) from a bag and from
/// the CSV it was made of.
#[test]
fn locate_gives_the_same_contacts_from_a_bag_and_from_its_csv() {
    let dir = bag_support::temp_dir();
    let csv = simulate(dir.path(), "press");
    let locate = |path: &Path| -> serde_json::Value {
        let out = ftloc()
            .arg("locate")
            .arg(path)
            .args(["--format", "json"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}: {}", path.display(), stderr_of(&out));
        serde_json::from_slice(&out.stdout).expect("JSON")
    };
    let from_csv = locate(&csv);
    let contacts = from_csv["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 3, "the press scenario has three contacts");
    for (name, args) in [
        ("mcap", &["--storage", "mcap", "--compression", "lz4"][..]),
        ("sqlite", &["--storage", "sqlite3"][..]),
    ] {
        let bag = dir.path().join(name);
        make_bag(&csv, &bag, args);
        for path in [bag.clone(), if name == "mcap" { mcap_in(&bag) } else { bag.clone() }] {
            let from_bag = locate(&path);
            let got = from_bag["contacts"].as_array().unwrap();
            assert_eq!(got.len(), contacts.len(), "{}", path.display());
            for (g, e) in got.iter().zip(contacts) {
                for k in 0..3 {
                    let (a, b) = (g["point"][k].as_f64().unwrap(), e["point"][k].as_f64().unwrap());
                    assert!((a - b).abs() <= 1e-9, "{}: point {a} vs {b}", path.display());
                }
                assert_eq!(g["samples"], e["samples"]);
                assert!((g["t_start"].as_f64().unwrap() - e["t_start"].as_f64().unwrap()).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn locate_out_writes_an_mcap_that_rosbags_reads() {
    let dir = bag_support::temp_dir();
    let csv = simulate(dir.path(), "press");
    let rows = csv_rows(&std::fs::read_to_string(&csv).unwrap());
    let bag = dir.path().join("bag");
    make_bag(
        &csv,
        &bag,
        &[
            "--storage",
            "sqlite3",
            "--frame-id",
            "ft_link",
            "--record-offset-ns",
            "2000000000",
        ],
    );
    for (input, frame) in [(&bag, "ft_link"), (&csv, "sensor")] {
        let mcap = dir.path().join(format!("{frame}.mcap"));
        let out = ftloc()
            .arg("locate")
            .arg(input)
            .args(["--format", "json", "--out"])
            .arg(&mcap)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr_of(&out));
        let located: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let contacts = located["contacts"].as_array().unwrap();
        assert_eq!(contacts.len(), 3);
        let json = verify_mcap(&mcap);
        let topics = &json["topics"];
        assert_eq!(topics["/ftloc/wrench"]["count"].as_u64().unwrap(), rows.len() as u64);
        assert_eq!(topics["/ftloc/contact"]["count"].as_u64().unwrap(), 3);
        assert_eq!(topics["/ftloc/markers"]["count"].as_u64().unwrap(), 3);
        for (c, located) in json["contacts"].as_array().unwrap().iter().zip(contacts) {
            assert_eq!(c["frame_id"], frame);
            for k in 0..3 {
                let (a, b) = (c["point"][k].as_f64().unwrap(), located["point"][k].as_f64().unwrap());
                assert!((a - b).abs() < 1e-12, "{a} vs {b}");
            }
        }
    }
    // Recording time: the same contacts, 2 s later.
    let located = |extra: &[&str]| -> serde_json::Value {
        let out = ftloc()
            .arg("locate")
            .arg(&bag)
            .args(["--format", "json"])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr_of(&out));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let (stamped, recorded) = (located(&[]), located(&["--use-record-time"]));
    for (a, b) in stamped["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .zip(recorded["contacts"].as_array().unwrap())
    {
        let dt = b["t_start"].as_f64().unwrap() - a["t_start"].as_f64().unwrap();
        assert!((dt - 2.0).abs() < 1e-6, "{dt}");
        assert_eq!(a["samples"], b["samples"]);
    }
    // --use-record-time is for bags only.
    let out = ftloc()
        .arg("locate")
        .arg(&csv)
        .arg("--use-record-time")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr_of(&out).contains("--use-record-time"), "{}", stderr_of(&out));
}
