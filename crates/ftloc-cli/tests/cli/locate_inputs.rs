//! Logs as people have them (issue 10), each through the real binary: the
//! same press, at (10, -20, 150) mm, written as a time column in ms or ns,
//! `ros2 topic echo --csv` without a header, `;`- and tab-separated, gzip and
//! zstd, cut short by a crash, on standard input, as a ROS 1 echo with its
//! own header stamps, and with epoch times. Each must give the press's point.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

const POINT_M: [f64; 3] = [0.01, -0.02, 0.15];
const EPOCH_SECS: i64 = 1_700_000_000;

/// One row of the press log: time (s from the start) and the six values as
/// text (deterministic noise, 1 kHz, 1.5 s, the press from 0.5 s to 1.0 s).
fn press_rows() -> Vec<(f64, [String; 6])> {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut gauss = move || (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
    let p = POINT_M;
    (0..1500)
        .map(|i| {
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
            let v = [
                format!("{:.5}", f[0] + 0.02 * gauss()),
                format!("{:.5}", f[1] + 0.02 * gauss()),
                format!("{:.5}", f[2] + 0.02 * gauss()),
                format!("{:.6}", m[0] + 0.002 * gauss()),
                format!("{:.6}", m[1] + 0.002 * gauss()),
                format!("{:.6}", m[2] + 0.002 * gauss()),
            ];
            (t, v)
        })
        .collect()
}

/// The press log with header `header` and each row from `row(i, t, values)`.
fn write_log(header: Option<&str>, row: impl Fn(usize, f64, &[String; 6]) -> String) -> String {
    let mut s = String::new();
    if let Some(h) = header {
        s.push_str(h);
        s.push('\n');
    }
    for (i, (t, v)) in press_rows().iter().enumerate() {
        s.push_str(&row(i, *t, v));
        s.push('\n');
    }
    s
}

fn plain_log() -> String {
    write_log(Some("t,fx,fy,fz,tx,ty,tz"), |_, t, v| format!("{t:.3},{}", v.join(",")))
}

struct Run {
    status: Option<i32>,
    stdout: String,
    stderr: String,
}

fn ftloc(args: &[&str], file: &Path, stdin: Option<&[u8]>) -> Run {
    let mut cmd = Command::cargo_bin("ftloc").unwrap();
    cmd.arg("locate").arg(file).args(args);
    if let Some(bytes) = stdin {
        cmd.write_stdin(bytes.to_vec());
    }
    let out = cmd.output().unwrap();
    let run = Run {
        status: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    run
}

/// `ftloc locate FILE --format json ARGS`: exit 0, and the JSON object.
fn json(file: &Path, args: &[&str], stdin: Option<&[u8]>) -> (Value, String) {
    let mut all = vec!["--format", "json"];
    all.extend_from_slice(args);
    let run = ftloc(&all, file, stdin);
    assert_eq!(run.status, Some(0), "stderr: {}", run.stderr);
    (serde_json::from_str(&run.stdout).unwrap(), run.stderr)
}

/// One contact at the press's point (within 4 sigma per axis plus 0.1 mm).
fn assert_press(v: &Value) {
    let contacts = v["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 1, "{v:#}");
    let c = &contacts[0];
    for k in 0..3 {
        let p = c["point"][k].as_f64().unwrap();
        let sd = c["std"][k].as_f64().unwrap();
        assert!(
            (p - POINT_M[k]).abs() < 4.0 * sd + 1e-4,
            "axis {k}: {p} vs {} ± {sd}",
            POINT_M[k]
        );
    }
}

fn dir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn file(dir: &tempfile::TempDir, name: &str, content: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, content).unwrap();
    path
}

#[test]
fn time_in_milliseconds_or_nanoseconds() {
    let d = dir();
    let ms = file(
        &d,
        "ms.csv",
        write_log(Some("t,fx,fy,fz,tx,ty,tz"), |i, _, v| format!("{i},{}", v.join(","))),
    );
    // Read as seconds (the default): refused, with the unit it looks like.
    let run = ftloc(&[], &ms, None);
    assert_eq!(run.status, Some(2), "{}", run.stderr);
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    assert!(run.stderr.contains("ms.csv:18, column 1 (t)"), "{}", run.stderr);
    assert!(
        run.stderr.contains("milliseconds (1000 Hz): pass --time-unit ms"),
        "{}",
        run.stderr
    );
    let (v, _) = json(&ms, &["--time-unit", "ms"], None);
    assert_press(&v);
    assert!((v["contacts"][0]["t_start"].as_f64().unwrap() - 0.5).abs() < 0.01);
    assert_eq!(v["log"]["time_unit"], "ms");
    // Epoch nanoseconds.
    let ns = file(
        &d,
        "ns.csv",
        write_log(Some("timestamp,fx,fy,fz,tx,ty,tz"), |i, _, v| {
            format!("{},{}", EPOCH_SECS * 1_000_000_000 + i as i64 * 1_000_000, v.join(","))
        }),
    );
    let run = ftloc(&[], &ns, None);
    assert_eq!(run.status, Some(2));
    assert!(run.stderr.contains("--time-unit ns"), "{}", run.stderr);
    let (v, _) = json(&ns, &["--time-unit", "ns"], None);
    assert_press(&v);
    let t_start = v["contacts"][0]["t_start"].as_f64().unwrap();
    assert!((t_start - (EPOCH_SECS as f64 + 0.5)).abs() < 0.01, "{t_start}");
    let run = ftloc(&["--time-unit", "min"], &ns, None);
    assert_eq!(run.status, Some(2));
    assert!(
        run.stderr.contains("--time-unit") && run.stderr.contains("s, ms, us, ns"),
        "{}",
        run.stderr
    );
}

#[test]
fn ros2_topic_echo_csv_and_headerless_files() {
    let d = dir();
    // `ros2 topic echo --csv /ft`: sec, nanosec, frame_id, force, torque; no header.
    let echo = file(
        &d,
        "echo.csv",
        write_log(None, |i, _, v| {
            let ns = i as i64 * 1_000_000;
            format!(
                "{},{},ft_sensor,{}",
                EPOCH_SECS + ns / 1_000_000_000,
                ns % 1_000_000_000,
                v.join(",")
            )
        }),
    );
    let (v, warnings) = json(&echo, &[], None);
    assert_press(&v);
    assert!(warnings.is_empty(), "{warnings}");
    assert_eq!(v["log"]["time_column"], "sec,nanosec");
    assert!(
        v["log"]["header"].as_str().unwrap().contains("ros2 topic echo --csv"),
        "{v:#}"
    );
    // Any headerless file, with --columns.
    let bare = file(
        &d,
        "bare.csv",
        write_log(None, |_, t, v| format!("{},{t:.3}", v.join(","))),
    );
    let run = ftloc(&[], &bare, None);
    assert_eq!(run.status, Some(2));
    assert!(run.stderr.contains("--columns"), "{}", run.stderr);
    let (v, _) = json(&bare, &["--columns", "fx,fy,fz,tx,ty,tz,t"], None);
    assert_press(&v);
    assert_eq!(v["log"]["header"], "--columns");
}

#[test]
fn semicolon_and_tab_separated() {
    let d = dir();
    for (name, sep) in [("semi.csv", ";"), ("tab.tsv", "\t")] {
        let path = file(&d, name, plain_log().replace(',', sep));
        let (v, _) = json(&path, &[], None);
        assert_press(&v);
        assert_eq!(v["log"]["delimiter"], if sep == ";" { ";" } else { "tab" });
        let (v, _) = json(&path, &["--delimiter", if sep == ";" { ";" } else { "tab" }], None);
        assert_press(&v);
    }
}

#[test]
fn gzip_and_zstd() {
    let d = dir();
    let plain = plain_log();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(plain.as_bytes()).unwrap();
    let gz = file(&d, "log.csv.gz", gz.finish().unwrap());
    let zst = file(&d, "log.csv.zst", zstd::encode_all(plain.as_bytes(), 3).unwrap());
    let (reference, _) = json(&file(&d, "log.csv", &plain), &[], None);
    for (path, format) in [(&gz, "csv+gzip"), (&zst, "csv+zstd")] {
        let (v, _) = json(path, &[], None);
        assert_press(&v);
        assert_eq!(v["contacts"], reference["contacts"], "{format}");
        assert_eq!(v["log"]["format"], format);
    }
}

#[test]
fn last_line_cut_short_by_a_crash() {
    let d = dir();
    let mut text = plain_log();
    text.push_str("1.500,0.01,-0.0");
    let path = file(&d, "crash.csv", text);
    let (v, warnings) = json(&path, &[], None);
    assert_press(&v);
    assert!(
        warnings.contains("crash.csv:1502: the last line is incomplete"),
        "{warnings}"
    );
    assert!(v["warnings"][0].as_str().unwrap().contains("1502"), "{v:#}");
    // The same warning as data: its kind, and the text stderr printed.
    let details = v["warning_details"].as_array().unwrap();
    assert_eq!(details.len(), v["warnings"].as_array().unwrap().len(), "{v:#}");
    assert_eq!(details[0]["kind"], "incomplete_last_line", "{v:#}");
    assert_eq!(details[0]["message"], v["warnings"][0], "{v:#}");
    let message = details[0]["message"].as_str().unwrap();
    assert!(warnings.contains(&format!("ftloc: warning: {message}\n")), "{warnings}");
    assert_eq!(v["log"]["samples"], 1500);
}

#[test]
fn standard_input() {
    let plain = plain_log();
    let (v, _) = json(Path::new("-"), &[], Some(plain.as_bytes()));
    assert_press(&v);
    assert_eq!(v["log"]["file"], "<stdin>");
    // Compressed on standard input too.
    let zst = zstd::encode_all(plain.as_bytes(), 3).unwrap();
    let (v, _) = json(Path::new("-"), &[], Some(&zst));
    assert_press(&v);
    // --out is written during the one pass: from standard input too, the
    // same bytes as from the file.
    let d = dir();
    let path = file(&d, "log.csv", plain.clone());
    let (from_file, from_stdin) = (d.path().join("file.mcap"), d.path().join("stdin.mcap"));
    let start = ["--start-time", "2026-01-01T00:00:00Z"];
    let run = ftloc(
        &[&["--out", from_file.to_str().unwrap()][..], &start].concat(),
        &path,
        None,
    );
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let run = ftloc(
        &[&["--out", from_stdin.to_str().unwrap()][..], &start].concat(),
        Path::new("-"),
        Some(plain.as_bytes()),
    );
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let bytes = std::fs::read(&from_file).unwrap();
    assert!(bytes.len() > 1000);
    assert_eq!(bytes, std::fs::read(&from_stdin).unwrap());
}

#[test]
fn ros1_echo_prefers_the_header_stamp() {
    // Received 0.25 s late and in bursts of 10; stamped at 1 kHz.
    let d = dir();
    let header = "%time,field.header.seq,field.header.stamp,field.header.frame_id,field.wrench.force.x,\
                  field.wrench.force.y,field.wrench.force.z,field.wrench.torque.x,field.wrench.torque.y,field.wrench.torque.z";
    let path = file(
        &d,
        "ros1.csv",
        write_log(Some(header), |i, _, v| {
            let stamp = EPOCH_SECS * 1_000_000_000 + i as i64 * 1_000_000;
            let received = stamp + 250_000_000 + (10 - (i as i64 % 10)) * 1_000_000 + i as i64;
            format!("{received},{i},{stamp},ft,{}", v.join(","))
        }),
    );
    let (v, _) = json(&path, &[], None);
    assert_press(&v);
    assert_eq!(v["log"]["time_column"], "field.header.stamp");
    let t_start = v["contacts"][0]["t_start"].as_f64().unwrap() - EPOCH_SECS as f64;
    assert!((t_start - 0.5).abs() < 0.01, "header stamp time base: {t_start}");
    let table = ftloc(&[], &path, None).stdout;
    assert!(table.contains("times from column field.header.stamp"), "{table}");
}

#[test]
fn epoch_times_stay_aligned_in_the_table() {
    let d = dir();
    let path = file(
        &d,
        "epoch.csv",
        write_log(Some("t,fx,fy,fz,tx,ty,tz"), |i, _, v| {
            // A second press 100 s later would widen the times: a jump in time.
            let t = EPOCH_SECS as f64 + i as f64 * 1e-3 + if i >= 1200 { 100.0 } else { 0.0 };
            format!("{t:.6},{}", v.join(","))
        }),
    );
    let run = ftloc(&[], &path, None);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let t = &run.stdout;
    assert!(t.contains(&format!("t0 = {EPOCH_SECS}.000000 s")), "{t}");
    let header = t.lines().find(|l| l.starts_with('#')).unwrap();
    let row = t.lines().find(|l| l.starts_with('1')).unwrap();
    // The numbers end where their column's header ends.
    let chars: Vec<char> = row.chars().collect();
    for head in [
        "start (s after t0)",
        "end (s after t0)",
        "samples",
        "z (mm)",
        "peak (N)",
    ] {
        let start = header.find(head).unwrap();
        let end = header[..start].chars().count() + head.chars().count();
        assert!(chars[end - 1].is_ascii_digit() && chars[end] == ' ', "{head}: {t}");
    }
    assert!(row.contains(" 0.50"), "times from t0: {t}");
}

#[test]
fn json_says_what_produced_it() {
    let d = dir();
    let path = file(&d, "log.csv", plain_log());
    let (v, _) = json(&path, &["--method", "lsq"], None);
    assert_eq!(v["ftloc_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["method"], "lsq");
    let log = &v["log"];
    assert_eq!(log["format"], "csv");
    assert_eq!(log["samples"], 1500);
    assert_eq!(log["time_column"], "t");
    assert!((log["rate_hz"].as_f64().unwrap() - 1000.0).abs() < 1e-6);
    assert_eq!(v["noise"]["source"], "estimated");
    // The log's noise is 0.02 N and 0.002 N*m per axis.
    for k in 0..3 {
        let f = v["noise"]["force_std_n"][k].as_f64().unwrap();
        let m = v["noise"]["torque_std_nm"][k].as_f64().unwrap();
        assert!((f / 0.02 - 1.0).abs() < 0.25 && (m / 0.002 - 1.0).abs() < 0.25, "{v:#}");
    }
    assert_eq!(v["warnings"], Value::Array(vec![]));
    assert_eq!(v["warning_details"], Value::Array(vec![]));
    let (v, _) = json(&path, &["--noise-force", "0.02", "--noise-torque", "0.002"], None);
    assert_eq!(v["noise"]["source"], "given");
    assert_eq!(v["noise"]["force_std_n"][1], 0.02);
}
