//! `ftloc live` without `--duration` runs until interrupted; SIGINT (Ctrl-C)
//! and SIGTERM end it cleanly with the summary line CONTRACT.md asks for.
//! Loopback only; each run lasts about two seconds.

use crate::live_support;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use ftloc_io::netft::Faults;
use live_support::*;

fn interrupted_run(signal: libc::c_int) -> (Vec<serde_json::Value>, serde_json::Value, std::process::ExitStatus) {
    let emu = emulator(wrenches(3.2, 1), Faults::default(), device("N", "N-m"), None);
    let rdt = emu.rdt_addr().to_string();
    let child = Command::new(assert_cmd::cargo::cargo_bin("ftloc"))
        .args([
            "live",
            "--netft",
            &rdt,
            "--counts-per-force",
            "1000000",
            "--counts-per-torque",
            "1000000",
            "--rate",
            "1000",
            "--format",
            "jsonl",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(2500));
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: sending a signal to our own child process.
    assert_eq!(unsafe { libc::kill(pid, signal) }, 0);
    let started = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "live did not stop after the signal"
    );
    let (contacts, summary) = parse(&out);
    (contacts, summary, out.status)
}

#[test]
fn sigint_ends_live_with_the_contacts_so_far_and_a_summary() {
    let (contacts, summary, status) = interrupted_run(libc::SIGINT);
    assert!(status.success(), "{status:?}");
    assert_eq!(summary["stopped"], "interrupted", "{summary}");
    let received = summary["received"].as_u64().unwrap();
    // 2.5 s at 1 kHz, less start-up: well over a thousand records.
    assert!(received > 1500, "{summary}");
    assert_eq!(summary["lost"], 0);
    // The first simulated contact ends before 2.5 s.
    assert!(!contacts.is_empty(), "{summary}");
}

#[test]
fn sigterm_ends_live_with_a_summary_too() {
    let (_, summary, status) = interrupted_run(libc::SIGTERM);
    assert!(status.success(), "{status:?}");
    assert_eq!(summary["stopped"], "interrupted", "{summary}");
}
