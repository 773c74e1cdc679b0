//! `ftloc live` (the real binary) against the in-process loopback emulator
//! and `ftloc sim-sensor`, and `--replay`. 127.0.0.1 only; each run streams
//! at most a few seconds.

use crate::live_support;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use ftloc_io::netft::Faults;
use live_support::*;

#[test]
fn live_finds_the_contacts_from_the_device_with_counts_from_netftapi2_xml() {
    let emu = emulator(wrenches(3.2, 1), Faults::default(), device("N", "N-m"), None);
    let rdt = emu.rdt_addr().to_string();
    let http = emu.http_addr().unwrap().port().to_string();
    let out = ftloc(&[
        "live",
        "--netft",
        &rdt,
        "--http-port",
        &http,
        "--duration",
        "3.3",
        "--format",
        "jsonl",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (contacts, summary) = parse(&out);
    check_contacts(&contacts, &truths());
    assert_eq!(summary["lost"], 0);
    assert_eq!(summary["out_of_order"], 0);
    assert!(summary["received"].as_u64().unwrap() >= 3200);
    assert_eq!(emu.stats().http_requests, 1);
}

#[test]
fn live_survives_loss_reordering_and_malformed_datagrams_and_counts_them() {
    let faults = Faults {
        loss: 0.02,
        reorder: 0.01,
        duplicate: 0.005,
        malformed: 0.01,
    };
    let emu = emulator(wrenches(3.2, 2), faults, device("N", "N-m"), None);
    let rdt = emu.rdt_addr().to_string();
    let out = ftloc(&[
        "live",
        "--netft",
        &rdt,
        "--counts-per-force",
        "1000000",
        "--counts-per-torque",
        "1000000",
        "--rate",
        "1000",
        "--duration",
        "3.3",
        "--format",
        "jsonl",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let e = emu.stop();
    let (contacts, summary) = parse(&out);
    check_contacts(&contacts, &truths());
    let get = |k: &str| {
        summary[k]
            .as_u64()
            .unwrap_or_else(|| panic!("{k} missing in {summary}"))
    };
    // The emulator keeps streaming for the moment between live's last read
    // and its stop command: allow a few records of difference at the tail.
    let near = |a: u64, b: u64| a.abs_diff(b) <= 3;
    assert!(e.records_lost > 30 && e.records_reordered > 10 && e.malformed_sent > 10);
    assert!(near(get("lost"), e.records_lost), "{summary} vs {e:?}");
    assert!(near(get("out_of_order"), e.records_reordered), "{summary} vs {e:?}");
    assert!(near(get("duplicates"), e.records_duplicated), "{summary} vs {e:?}");
    assert!(near(get("malformed"), e.malformed_sent), "{summary} vs {e:?}");
}

#[test]
fn a_device_in_lbf_and_lbf_in_is_converted_to_si() {
    let emu = emulator(wrenches(3.2, 3), Faults::default(), device("lbf", "lbf-in"), None);
    let rdt = emu.rdt_addr().to_string();
    let http = emu.http_addr().unwrap().port().to_string();
    let out = ftloc(&[
        "live",
        "--netft",
        &rdt,
        "--http-port",
        &http,
        "--duration",
        "3.3",
        "--format",
        "jsonl",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (contacts, _) = parse(&out);
    check_contacts(&contacts, &truths());
}

#[test]
fn a_stopped_emulator_ends_live_with_a_clear_message_and_exit_1() {
    let emu = emulator(wrenches(1.0, 4), Faults::default(), device("N", "N-m"), Some(1.0));
    let rdt = emu.rdt_addr().to_string();
    let http = emu.http_addr().unwrap().port().to_string();
    let out = ftloc(&[
        "live",
        "--netft",
        &rdt,
        "--http-port",
        &http,
        "--timeout",
        "0.5",
        "--format",
        "jsonl",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("no data from the Net F/T at") && stderr.contains(&rdt),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    let (_, summary) = parse(&out);
    assert_eq!(summary["stopped"], "device_silent");
    assert!(summary["received"].as_u64().unwrap() > 500);
}

#[test]
fn no_device_at_all_is_a_clear_runtime_failure() {
    // Nothing serves HTTP on this port (an emulator bound and released it).
    let emu = emulator(wrenches(0.1, 5), Faults::default(), device("N", "N-m"), None);
    let (rdt, http) = (emu.rdt_addr().to_string(), emu.http_addr().unwrap().port().to_string());
    drop(emu);
    let out = ftloc(&["live", "--netft", &rdt, "--http-port", &http, "--format", "jsonl"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("netftapi2.xml") && stderr.contains("--counts-per-force"),
        "{stderr}"
    );
}

#[test]
fn replay_runs_a_csv_through_the_same_pipeline() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    write_csv(&path, &wrenches(3.2, 6));
    let out = ftloc(&[
        "live",
        "--replay",
        path.to_str().unwrap(),
        "--speed",
        "0",
        "--format",
        "jsonl",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (contacts, summary) = parse(&out);
    check_contacts(&contacts, &truths());
    assert_eq!(summary["received"], 3200);
    assert_eq!(summary["stopped"], "end_of_replay");
    assert_eq!(summary["warnings"], serde_json::json!([]), "{summary}");
    assert_eq!(summary["warning_details"], serde_json::json!([]), "{summary}");
}

#[test]
fn replay_warnings_are_in_the_summary_as_data() {
    // Two samples: no noise level from the warm-up; the warning printed on
    // stderr is in the summary line too, with its kind.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("short.csv");
    std::fs::write(&path, "t,fx,fy,fz,tx,ty,tz\n0,1,2,3,0,0,0\n0.001,1,2,3,0,0,0\n").unwrap();
    let out = ftloc(&[
        "live",
        "--replay",
        path.to_str().unwrap(),
        "--speed",
        "0",
        "--format",
        "jsonl",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let (_, summary) = parse(&out);
    let details = summary["warning_details"].as_array().unwrap();
    assert_eq!(details.len(), 1, "{summary}");
    assert_eq!(details[0]["kind"], "no_noise_level", "{summary}");
    assert_eq!(details[0]["message"], summary["warnings"][0], "{summary}");
    let message = details[0]["message"].as_str().unwrap();
    assert!(message.contains("--force-std"), "{message}");
    assert!(stderr.contains(&format!("ftloc: warning: {message}")), "{stderr}");
}

#[test]
fn live_against_the_sim_sensor_binary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    write_csv(&path, &wrenches(3.2, 7));
    let bin = assert_cmd::cargo::cargo_bin("ftloc");
    let mut emu = Command::new(&bin)
        .args([
            "sim-sensor",
            "--csv",
            path.to_str().unwrap(),
            "--port",
            "0",
            "--http-port",
            "0",
        ])
        .args(["--duration", "8", "--loss", "0.02", "--reorder", "0.01", "--seed", "3"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(emu.stdout.take().unwrap()).lines();
    let ready: serde_json::Value = serde_json::from_str(&lines.next().unwrap().unwrap()).unwrap();
    let rdt = ready["ready"]["rdt"].as_str().unwrap().to_string();
    let http = ready["ready"]["http"]
        .as_str()
        .unwrap()
        .rsplit(':')
        .next()
        .unwrap()
        .to_string();
    assert!(rdt.starts_with("127.0.0.1:"));
    let out = ftloc(&[
        "live",
        "--netft",
        &rdt,
        "--http-port",
        &http,
        "--duration",
        "3.3",
        "--format",
        "jsonl",
    ]);
    let _ = emu.kill();
    let _ = emu.wait();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (contacts, summary) = parse(&out);
    check_contacts(&contacts, &truths());
    assert!(summary["lost"].as_u64().unwrap() > 10, "{summary}");
    assert!(summary["out_of_order"].as_u64().unwrap() > 3, "{summary}");
}

#[test]
fn bad_usage_exits_2() {
    let out = ftloc(&["live"]);
    assert_eq!(out.status.code(), Some(2));
    let out = ftloc(&[
        "live",
        "--netft",
        "127.0.0.1:notaport",
        "--counts-per-force",
        "1",
        "--counts-per-torque",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a port number"));
    let out = ftloc(&[
        "live",
        "--netft",
        "127.0.0.1",
        "--counts-per-force",
        "0",
        "--counts-per-torque",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = ftloc(&["sim-sensor", "--csv", "x.csv", "--rate", "8000"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("7000"));
}
