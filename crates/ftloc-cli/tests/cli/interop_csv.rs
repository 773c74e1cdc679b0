//! The CSV that `ftloc simulate` and `ftloc convert` write, read by the
//! default call of pandas, polars, pyarrow and numpy (issue 11, items 4 and
//! 5), and read back by `ftloc locate` (the exact `t_ns` column first; the
//! old files with `#` lines still). The bags are written by `rosbags`.

use crate::bag_support;
use crate::interop_support;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

fn ftloc() -> Command {
    Command::cargo_bin("ftloc").expect("the ftloc binary")
}

fn json_file(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

fn locate_json(path: &Path) -> Value {
    let out = ftloc()
        .arg("locate")
        .arg(path)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// What every reader saw, checked against the expected column names and
/// row count: one frame of that shape, a plain index, numbers only.
fn check_default_readers(seen: &Value, columns: &[&str], rows: usize) {
    let pandas = &seen["pandas"];
    assert_eq!(
        pandas["shape"],
        serde_json::json!([rows, columns.len()]),
        "pandas: {pandas}"
    );
    assert_eq!(pandas["columns"], serde_json::json!(columns), "pandas");
    assert_eq!(
        pandas["index_is_range"], true,
        "pandas made an index of a column: {pandas}"
    );
    for (name, dtype) in pandas["dtypes"].as_object().unwrap() {
        let want = if name == "t_ns" { "int64" } else { "float64" };
        assert_eq!(dtype, want, "pandas dtype of {name}");
    }
    let polars = &seen["polars"];
    assert_eq!(
        polars["shape"],
        serde_json::json!([rows, columns.len()]),
        "polars: {polars}"
    );
    assert_eq!(polars["columns"], serde_json::json!(columns), "polars");
    for (name, dtype) in polars["dtypes"].as_object().unwrap() {
        let want = if name == "t_ns" { "Int64" } else { "Float64" };
        assert_eq!(dtype, want, "polars dtype of {name}");
    }
    let arrow = &seen["pyarrow"];
    assert_eq!(
        arrow["shape"],
        serde_json::json!([rows, columns.len()]),
        "pyarrow: {arrow}"
    );
    assert_eq!(arrow["columns"], serde_json::json!(columns), "pyarrow");
    let numpy = &seen["numpy"];
    assert_eq!(numpy["rows"], rows, "numpy: {numpy}");
    assert_eq!(numpy["names"], serde_json::json!(columns), "numpy");
    assert_eq!(numpy["nan_cells"], 0, "numpy read cells as NaN: {numpy}");
}

#[test]
fn simulate_writes_plain_csv_that_default_readers_take_and_a_sidecar() {
    interop_support::interop_python();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("press");
    ftloc()
        .args(["simulate", "press", "--seed", "2", "--out"])
        .arg(&out)
        .assert()
        .success();
    let csv = out.join("wrench.csv");
    let truth = json_file(&out.join("truth.json"));
    let rows = truth["samples_written"].as_u64().unwrap() as usize;
    let seen = interop_support::client(&["read-csv", csv.to_str().unwrap()]);
    check_default_readers(&seen, &["t", "fx", "fy", "fz", "tx", "ty", "tz"], rows);
    assert_eq!(seen["pandas"]["first_row"][0], 0.0, "{}", seen["pandas"]);
    let meta = json_file(&out.join("wrench.meta.json"));
    assert_eq!(meta["csv"], "wrench.csv");
    assert_eq!(meta["source"]["scenario"], "press");
    assert_eq!(meta["source"]["seed"], 2);
    assert_eq!(meta["source"]["samples"], rows);
    assert_eq!(meta["columns"][4]["unit"], "N*m");
    // Renamed columns and N*mm torques: the sidecar says so.
    for (scenario, first, torque) in [("renamed-columns", "time", "N*m"), ("nmm", "t", "N*mm")] {
        let folder = dir.path().join(scenario);
        ftloc()
            .args(["simulate", scenario, "--out"])
            .arg(&folder)
            .assert()
            .success();
        let meta = json_file(&folder.join("wrench.meta.json"));
        assert_eq!(meta["columns"][0]["name"], first, "{meta:#}");
        assert_eq!(meta["columns"][4]["unit"], torque, "{meta:#}");
    }
}

/// Exact epoch stamps with nanoseconds that no `f64` of seconds holds, as
/// the decimal text of `t`, for `make_bags.py` (which converts them exactly).
fn epoch_csv(dir: &Path, n: usize) -> (PathBuf, Vec<i64>) {
    let samples = bag_support::press_log(n, 1000.0, 9);
    let stamps: Vec<i64> = (0..n as i64)
        .map(|k| 1_767_225_600_123_456_789 + k * 1_000_000 + (k * 7919) % 1000)
        .collect();
    let mut text = String::from("t,fx,fy,fz,tx,ty,tz\n");
    for (s, ns) in samples.iter().zip(&stamps) {
        let (f, m) = (s.wrench.force, s.wrench.torque);
        text.push_str(&format!(
            "{}.{:09},{},{},{},{},{},{}\n",
            ns / 1_000_000_000,
            ns % 1_000_000_000,
            f.x,
            f.y,
            f.z,
            m.x,
            m.y,
            m.z
        ));
    }
    let path = dir.join("epoch.csv");
    std::fs::write(&path, text).unwrap();
    (path, stamps)
}

#[test]
fn convert_keeps_the_stamps_to_the_nanosecond_and_locate_reads_them() {
    interop_support::interop_python();
    let dir = bag_support::temp_dir();
    let n = 3000;
    let (csv, stamps) = epoch_csv(dir.path(), n);
    let bag = dir.path().join("bag");
    bag_support::make_bag(&csv, &bag, &["--storage", "mcap", "--frame-id", "ft_sensor_link"]);
    let converted = dir.path().join("converted.csv");
    ftloc()
        .arg("convert")
        .arg(&bag)
        .args(["--to", "csv", "--out"])
        .arg(&converted)
        .assert()
        .success();

    // Default readers: one frame, and t_ns is header.stamp exactly.
    let seen = interop_support::client(&["read-csv", converted.to_str().unwrap()]);
    check_default_readers(&seen, &["t", "t_ns", "fx", "fy", "fz", "tx", "ty", "tz"], n);
    let exact = serde_json::json!(stamps);
    assert_eq!(seen["pandas"]["t_ns"], exact, "pandas t_ns");
    assert_eq!(seen["polars"]["t_ns"], exact, "polars t_ns");
    // And the text of t is the same time as an exact decimal.
    let text = std::fs::read_to_string(&converted).unwrap();
    for (line, ns) in text.lines().skip(1).zip(&stamps) {
        let t = line.split(',').next().unwrap();
        let want = format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000);
        assert_eq!(t, want.trim_end_matches('0'), "{line}");
    }
    let meta = json_file(&dir.path().join("converted.meta.json"));
    assert_eq!(meta["source"]["frame_id"], "ft_sensor_link", "{meta:#}");

    // locate reads t_ns: the same contacts as from the bag, to the bit.
    let from_bag = locate_json(&bag);
    let from_csv = locate_json(&converted);
    assert!(!from_bag["contacts"].as_array().unwrap().is_empty(), "{from_bag:#}");
    assert_eq!(from_csv["contacts"], from_bag["contacts"]);
    assert_eq!(from_bag["frame"], "ft_sensor_link");
    assert_eq!(from_csv["frame"], "sensor");

    // The old form (a `#` line first) is still read, to the same contacts.
    let old = dir.path().join("old.csv");
    std::fs::write(
        &old,
        format!("# ftloc convert {} (topic /ft_sensor/wrench)\n{text}", bag.display()),
    )
    .unwrap();
    assert_eq!(locate_json(&old)["contacts"], from_bag["contacts"]);
}
