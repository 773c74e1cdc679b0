//! `ftloc live` (the real binary) against scripted devices that number
//! their records the two ways met in the field (issue 11): a device as the
//! Net F/T manual describes it (`rdt_sequence` from 1 on every start
//! request, `ft_sequence` on from power-up, several per record) and an
//! emulator whose `rdt_sequence` never resets while `ft_sequence` stands
//! still or restarts. Neither may show up as loss, reordering or a shifted
//! time base. 127.0.0.1 only; each run streams about three seconds.

use crate::live_support;

use std::net::{SocketAddr, UdpSocket};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use ftloc_core::Wrench;
use ftloc_io::netft::{Calibration, Command, Record, Request};
use live_support::*;

/// How the scripted device numbers record `k` (0-based, over the whole
/// script) and what it does between records.
#[derive(Clone, Copy)]
enum Numbering {
    /// The manual's device: ignores the first start request (a lost UDP
    /// datagram), then streams `rdt_sequence` from 1 with `ft_sequence`
    /// 7 per record; at record `restart_at` it pauses `pause_records`
    /// records' time and starts a new stream (numbered from 1 again, as
    /// after a second start request), `ft_sequence` going on meanwhile.
    Device { restart_at: usize, pause_records: usize },
    /// An emulator of the old kind: `rdt_sequence` from 30001 and never
    /// reset, `ft_sequence` counting the row and restarting every
    /// `ft_period` records, then frozen from `freeze_at` on.
    Continuous { ft_period: u32, freeze_at: usize },
}

struct Script {
    addr: SocketAddr,
    thread: JoinHandle<u32>,
}

/// Binds 127.0.0.1:0 and plays `ws` at 1 kHz to whoever sends start
/// requests; the thread returns the number of start requests it saw.
fn scripted_device(ws: Vec<Wrench>, numbering: Numbering) -> Script {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let addr = socket.local_addr().unwrap();
    socket.set_read_timeout(Some(Duration::from_millis(5))).unwrap();
    let calibration = Calibration::si(1e6, 1e6).unwrap();
    let thread = std::thread::spawn(move || {
        let mut buf = [0u8; 64];
        let mut starts = 0u32;
        let deadline = Instant::now() + Duration::from_secs(20);
        // Wait for the start request(s).
        let client = loop {
            assert!(Instant::now() < deadline, "no start request");
            if let Ok((n, from)) = socket.recv_from(&mut buf)
                && let Some(r) = Request::decode(&buf[..n])
                && r.command == Command::StartRealTime
            {
                starts += 1;
                let wanted = if matches!(numbering, Numbering::Device { .. }) {
                    2
                } else {
                    1
                };
                if starts >= wanted {
                    break from;
                }
            }
        };
        let t0 = Instant::now();
        let mut rdt = match numbering {
            Numbering::Device { .. } => 1u32,
            Numbering::Continuous { .. } => 30_001,
        };
        let mut delay_records = 0usize;
        for (k, w) in ws.iter().enumerate() {
            let ft = match numbering {
                Numbering::Device {
                    restart_at,
                    pause_records,
                } => {
                    if k == restart_at {
                        rdt = 1;
                        delay_records = pause_records;
                    }
                    500_000 + 7 * (k + delay_records) as u32
                }
                Numbering::Continuous { ft_period, freeze_at } => (k.min(freeze_at) as u32) % ft_period,
            };
            let due = t0 + Duration::from_secs_f64((k + delay_records) as f64 / RATE_HZ);
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
            let record = Record {
                rdt_sequence: rdt,
                ft_sequence: ft,
                status: 0,
                counts: calibration.to_counts(w),
            };
            socket.send_to(&record.encode(), client).unwrap();
            rdt = rdt.wrapping_add(1);
        }
        starts
    });
    Script { addr, thread }
}

fn live(addr: SocketAddr) -> std::process::Output {
    let netft = addr.to_string();
    ftloc(&[
        "live",
        "--netft",
        &netft,
        "--counts-per-force",
        "1000000",
        "--counts-per-torque",
        "1000000",
        "--rate",
        "1000",
        "--duration",
        "4.5",
        "--format",
        "jsonl",
    ])
}

#[test]
fn a_device_that_renumbers_each_stream_shows_no_loss_and_keeps_its_time_base() {
    let ws = wrenches(3.2, 21);
    let (restart_at, pause_records) = (2000, 100);
    let script = scripted_device(
        ws,
        Numbering::Device {
            restart_at,
            pause_records,
        },
    );
    let out = live(script.addr);
    let starts = script.thread.join().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (contacts, summary) = parse(&out);
    assert_eq!(starts, 2, "the lost start request was sent again");
    assert!(summary["start_requests"].as_u64().unwrap() >= 2, "{summary}");
    for (key, want) in [
        ("lost", 0),
        ("out_of_order", 0),
        ("duplicates", 0),
        ("stream_restarts", 1),
    ] {
        assert_eq!(summary[key], want, "{key}: {summary}");
    }
    assert_eq!(summary["received"], 3200, "{summary}");
    assert_eq!(summary["accepted"], 3200, "{summary}");
    // The contact after the restart comes at its own time: the device
    // measured `pause_records` samples that were never sent in between,
    // and ft_sequence says so.
    let shift = pause_records as f64 / RATE_HZ;
    let truths: Vec<Truth> = truths()
        .into_iter()
        .map(|t| {
            if t.start_secs > restart_at as f64 / RATE_HZ {
                Truth {
                    start_secs: t.start_secs + shift,
                    end_secs: t.end_secs + shift,
                    ..t
                }
            } else {
                t
            }
        })
        .collect();
    check_contacts(&contacts, &truths);
}

#[test]
fn an_emulator_whose_ft_sequence_stalls_or_restarts_shows_no_loss() {
    let ws = wrenches(3.2, 22);
    let script = scripted_device(
        ws,
        Numbering::Continuous {
            ft_period: 1000,
            freeze_at: 2500,
        },
    );
    let out = live(script.addr);
    let starts = script.thread.join().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (contacts, summary) = parse(&out);
    assert_eq!(starts, 1);
    for (key, want) in [
        ("lost", 0),
        ("out_of_order", 0),
        ("duplicates", 0),
        ("stream_restarts", 0),
    ] {
        assert_eq!(summary[key], want, "{key}: {summary}");
    }
    assert_eq!(summary["accepted"], 3200, "{summary}");
    check_contacts(&contacts, &truths());
}
