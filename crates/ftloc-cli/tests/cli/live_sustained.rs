//! Long runs, not part of the default test run (`--ignored`):
//! * 7 kHz for 60 s on loopback through the real `ftloc live` binary (built
//!   in release for honest figures: `cargo test --release -p ftloc-cli
//!   --test cli live_sustained:: -- --ignored --nocapture`): no record may be lost,
//!   reordered or duplicated, and every contact must be found;
//! * samples per second of the full pipeline on a replayed log (`--speed 0`).

use crate::live_support;

use std::sync::Arc;

use ftloc_core::Wrench;
use ftloc_io::netft::{AfterEnd, EmulatorConfig, Faults};
use live_support::*;

/// The 3.2 s pattern of [`wrenches_at`] (3 contacts) at 7 kHz, with fresh
/// noise in every repetition, to fill `secs`.
fn stream_7khz(secs: f64) -> Vec<Wrench> {
    let reps = (secs / 3.2).ceil() as u64;
    (0..reps).flat_map(|k| wrenches_at(3.2, 7000.0, 100 + k)).collect()
}

/// Datagrams the kernel dropped for a full UDP receive buffer (Linux
/// `/proc/net/snmp`, `Udp: RcvbufErrors`), machine-wide.
fn udp_rcvbuf_errors() -> Option<u64> {
    let snmp = std::fs::read_to_string("/proc/net/snmp").ok()?;
    let mut lines = snmp.lines().filter(|l| l.starts_with("Udp:"));
    let (names, values) = (lines.next()?, lines.next()?);
    let i = names.split_whitespace().position(|n| n == "RcvbufErrors")?;
    values.split_whitespace().nth(i)?.parse().ok()
}

#[test]
#[ignore = "60 s at 7 kHz; run with --ignored"]
fn sustains_7_khz_for_60_s_without_loss() {
    let secs = 60.0;
    let ws: Arc<[Wrench]> = stream_7khz(secs + 1.0).into();
    let mut dev = device("N", "N-m");
    dev.rdt_rate_hz = Some(7000.0);
    let mut config = EmulatorConfig::new(0, ws, dev);
    config.rate_hz = 7000.0;
    config.faults = Faults::default();
    config.after_end = AfterEnd::Hold;
    let emu = ftloc_io::netft::Emulator::start(config).unwrap();
    let rdt = emu.rdt_addr().to_string();
    let rcvbuf_before = udp_rcvbuf_errors();
    let started = std::time::Instant::now();
    let out = ftloc(&[
        "live",
        "--netft",
        &rdt,
        "--counts-per-force",
        "1000000",
        "--counts-per-torque",
        "1000000",
        "--rate",
        "7000",
        "--duration",
        "60",
        "--format",
        "jsonl",
    ]);
    let wall = started.elapsed().as_secs_f64();
    let e = emu.stop();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (contacts, summary) = parse(&out);
    let rcvbuf = udp_rcvbuf_errors().zip(rcvbuf_before).map(|(a, b)| a - b);
    println!("7 kHz x 60 s: wall {wall:.1} s, kernel UDP receive-buffer drops {rcvbuf:?}, emulator {e:?}");
    println!("summary: {summary}");
    let received = summary["received"].as_u64().unwrap();
    assert!(received as f64 > 0.99 * 7000.0 * secs, "{received}");
    assert_eq!(summary["lost"], 0);
    assert_eq!(summary["out_of_order"], 0);
    assert_eq!(summary["duplicates"], 0);
    // 3 contacts per 3.2 s pattern; the last pattern may be cut by the duration.
    let expected = (secs / 3.2).floor() as usize * 3;
    assert!(
        contacts.len() >= expected,
        "{} contacts, expected >= {expected}",
        contacts.len()
    );
}

#[test]
#[ignore = "throughput figure; run with --ignored"]
fn replay_throughput() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long.csv");
    let base = wrenches(3.2, 10);
    let ws: Vec<Wrench> = (0..100).flat_map(|_| base.iter().copied()).collect();
    write_csv(&path, &ws);
    let started = std::time::Instant::now();
    let out = ftloc(&[
        "live",
        "--replay",
        path.to_str().unwrap(),
        "--speed",
        "0",
        "--format",
        "jsonl",
    ]);
    let wall = started.elapsed().as_secs_f64();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (contacts, summary) = parse(&out);
    println!(
        "replay: {} samples, {} contacts, wall {wall:.2} s (process), pipeline {} samples/s",
        summary["samples"],
        contacts.len(),
        summary["samples_per_sec"]
    );
    assert_eq!(contacts.len(), 300);
}
