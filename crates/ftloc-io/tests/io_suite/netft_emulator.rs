//! The RDT client against the loopback emulator: data integrity, fault
//! accounting, buffered mode, sequence wrap, HTTP configuration, bias, and
//! the silent / absent device. Loopback (127.0.0.1) only; each test is
//! bounded to well under a second of streaming.

use std::sync::Arc;
use std::time::{Duration, Instant};

use ftloc_core::Wrench;
use ftloc_io::netft::{
    self, AfterEnd, Calibration, ClientOptions, DeviceConfig, Emulator, EmulatorConfig, Faults, NetFtClient,
    NetFtError, Reading, StreamMode,
};
use nalgebra::Vector3;

fn si_device(rate_hz: f64) -> DeviceConfig {
    DeviceConfig {
        calibration: Calibration::si(1e6, 1e6).unwrap(),
        force_unit: "N".into(),
        torque_unit: "N-m".into(),
        rdt_rate_hz: Some(rate_hz),
        rdt_buffer_size: None,
        serial: None,
    }
}

/// A deterministic, varied wrench sequence.
fn wrenches(n: usize) -> Arc<[Wrench]> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 1e-3;
            Wrench::new(
                Vector3::new((3.0 * t).sin() * 5.0, (5.0 * t).cos() * 2.0, -10.0 + t),
                Vector3::new(0.1 * t.sin(), -0.2 * t.cos(), 0.05),
            )
        })
        .collect()
}

fn emulator(n: usize, rate_hz: f64, faults: Faults, seed: u64) -> (Emulator, Arc<[Wrench]>) {
    let ws = wrenches(n);
    let mut config = EmulatorConfig::new(0, Arc::clone(&ws), si_device(rate_hz));
    config.rate_hz = rate_hz;
    config.faults = faults;
    config.seed = seed;
    config.after_end = AfterEnd::Stop;
    (Emulator::start(config).unwrap(), ws)
}

fn client(device: std::net::SocketAddr, silence_ms: u64) -> NetFtClient {
    let options = ClientOptions {
        poll_interval: Duration::from_millis(20),
        silence_timeout: Duration::from_millis(silence_ms),
        ..ClientOptions::default()
    };
    NetFtClient::connect(device, Calibration::si(1e6, 1e6).unwrap(), options).unwrap()
}

/// Receives until `want` readings arrived, the device falls silent, or 5 s pass.
fn collect(client: &mut NetFtClient, want: usize) -> (Vec<Reading>, Option<NetFtError>) {
    let mut out = Vec::with_capacity(want.min(100_000));
    let deadline = Instant::now() + Duration::from_secs(5);
    while out.len() < want && Instant::now() < deadline {
        if let Err(e) = client.poll(|r| out.push(*r)) {
            return (out, Some(e));
        }
    }
    (out, None)
}

#[test]
fn clean_stream_delivers_every_record_in_order_and_exact_to_a_count() {
    let n = 1500;
    let (emu, ws) = emulator(n, 5000.0, Faults::default(), 1);
    let mut c = client(emu.rdt_addr(), 500);
    c.start(StreamMode::RealTime, n as u32).unwrap();
    let (got, err) = collect(&mut c, n);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(got.len(), n);
    for (i, r) in got.iter().enumerate() {
        assert_eq!(r.sequence, 1 + i as u64);
        // Quantisation: half a count, 5e-7 N and 5e-7 N·m.
        assert!((r.wrench.force - ws[i].force).amax() <= 5e-7 + 1e-12);
        assert!((r.wrench.torque - ws[i].torque).amax() <= 5e-7 + 1e-12);
        assert_eq!(r.status, 0);
    }
    let s = c.stats();
    assert_eq!(
        (
            s.records.lost,
            s.records.out_of_order,
            s.records.duplicates,
            s.malformed
        ),
        (0, 0, 0, 0)
    );
    assert_eq!(s.records.received, n as u64);
}

#[test]
fn injected_faults_are_counted_exactly() {
    let n = 4000;
    let faults = Faults {
        loss: 0.02,
        reorder: 0.01,
        duplicate: 0.01,
        malformed: 0.02,
    };
    let (emu, _) = emulator(n, 7000.0, faults, 42);
    let mut c = client(emu.rdt_addr(), 300);
    c.start(StreamMode::RealTime, n as u32).unwrap();
    // Until the last record (never faulted) arrives.
    let mut last = 0;
    let deadline = Instant::now() + Duration::from_secs(5);
    while last < n as u64 && Instant::now() < deadline {
        c.poll(|r| last = r.sequence).unwrap();
    }
    std::thread::sleep(Duration::from_millis(30));
    while c.poll(|_| {}).unwrap_or(0) > 0 {}
    let e = emu.stop();
    let s = c.stats();
    assert!(e.records_lost > 0 && e.records_reordered > 0 && e.records_duplicated > 0 && e.malformed_sent > 0);
    assert_eq!(s.records.lost, e.records_lost);
    assert_eq!(s.records.out_of_order, e.records_reordered);
    assert_eq!(s.records.duplicates, e.records_duplicated);
    assert_eq!(s.malformed, e.malformed_sent);
    assert_eq!(s.records.accepted, n as u64 - e.records_lost - e.records_reordered);
}

#[test]
fn buffered_mode_packs_records_and_loses_whole_datagrams() {
    let n = 1200;
    let ws = wrenches(n);
    let mut config = EmulatorConfig::new(0, Arc::clone(&ws), si_device(6000.0));
    config.rate_hz = 6000.0;
    config.buffer_size = 12;
    config.faults.loss = 0.05;
    config.seed = 7;
    let emu = Emulator::start(config).unwrap();
    let mut c = client(emu.rdt_addr(), 300);
    c.start(StreamMode::Buffered, n as u32).unwrap();
    let (got, _) = collect(&mut c, n);
    let e = emu.stop();
    assert!(e.records_lost > 0);
    assert_eq!(e.records_lost % 12, 0);
    assert_eq!(c.stats().records.lost, e.records_lost);
    assert_eq!(got.len() as u64, n as u64 - e.records_lost);
    assert!(c.stats().records.received <= c.stats().datagrams * 12);
    for r in &got {
        let i = (r.sequence - 1) as usize;
        assert!((r.wrench.force - ws[i].force).amax() <= 5e-7 + 1e-12);
    }
}

#[test]
fn sequence_numbers_wrap_at_32_bits_without_false_loss() {
    let n = 300;
    let ws = wrenches(n);
    let mut config = EmulatorConfig::new(0, ws, si_device(5000.0));
    config.rate_hz = 5000.0;
    config.first_sequence = u32::MAX - 99;
    let emu = Emulator::start(config).unwrap();
    let mut c = client(emu.rdt_addr(), 300);
    c.start(StreamMode::RealTime, n as u32).unwrap();
    let (got, _) = collect(&mut c, n);
    assert_eq!(got.len(), n);
    assert_eq!(got[n - 1].sequence - got[0].sequence, n as u64 - 1);
    assert!(got[n - 1].sequence > u64::from(u32::MAX));
    assert_eq!(c.stats().records.lost, 0);
}

#[test]
fn configuration_is_read_over_http_and_units_are_applied() {
    let device = DeviceConfig {
        calibration: Calibration::with_units(
            1_000_000.0,
            1_000.0,
            netft::calibration::newtons_per_force_unit("lbf").unwrap(),
            netft::calibration::newton_metres_per_torque_unit("lbf-in").unwrap(),
        )
        .unwrap(),
        force_unit: "lbf".into(),
        torque_unit: "lbf-in".into(),
        rdt_rate_hz: Some(2000.0),
        rdt_buffer_size: Some(1),
        serial: Some("FT-TEST".into()),
    };
    let ws = wrenches(200);
    let mut config = EmulatorConfig::new(0, Arc::clone(&ws), device.clone());
    config.http_addr = Some("127.0.0.1:0".parse().unwrap());
    config.rate_hz = 2000.0;
    let emu = Emulator::start(config).unwrap();
    let http = emu.http_addr().unwrap();
    let xml = netft::http::get("127.0.0.1", http.port(), netft::CONFIG_PATH, Duration::from_secs(2)).unwrap();
    let read = DeviceConfig::parse_xml(&xml).unwrap();
    assert_eq!(read.calibration, device.calibration);
    assert_eq!(read.rdt_rate_hz, Some(2000.0));
    assert_eq!(read.serial.as_deref(), Some("FT-TEST"));
    let missing = netft::http::get("127.0.0.1", http.port(), "/nothing.xml", Duration::from_secs(2));
    assert!(matches!(missing, Err(NetFtError::Http { .. })), "{missing:?}");

    let options = ClientOptions {
        poll_interval: Duration::from_millis(20),
        silence_timeout: Duration::from_millis(300),
        ..ClientOptions::default()
    };
    let mut c = NetFtClient::connect(emu.rdt_addr(), read.calibration, options).unwrap();
    c.start(StreamMode::RealTime, 100).unwrap();
    let (got, _) = collect(&mut c, 100);
    assert_eq!(got.len(), 100);
    let (df, dt) = read.calibration.resolution();
    for (i, r) in got.iter().enumerate() {
        assert!((r.wrench.force - ws[i].force).amax() <= 0.5 * df * (1.0 + 1e-9));
        assert!((r.wrench.torque - ws[i].torque).amax() <= 0.5 * dt * (1.0 + 1e-9));
    }
}

#[test]
fn software_bias_zeroes_the_current_reading() {
    let ws: Arc<[Wrench]> = vec![Wrench::new(Vector3::new(1.0, -2.0, 3.0), Vector3::new(0.1, 0.2, -0.3)); 10].into();
    let mut config = EmulatorConfig::new(0, ws, si_device(2000.0));
    config.rate_hz = 2000.0;
    let emu = Emulator::start(config).unwrap();
    let mut c = client(emu.rdt_addr(), 300);
    c.bias().unwrap();
    c.start(StreamMode::RealTime, 50).unwrap();
    let (got, _) = collect(&mut c, 50);
    assert_eq!(got.len(), 50);
    assert!(
        got.iter()
            .all(|r| r.wrench.force.amax() == 0.0 && r.wrench.torque.amax() == 0.0)
    );
}

#[test]
fn a_device_that_stops_is_reported_silent() {
    let ws = wrenches(10);
    let mut config = EmulatorConfig::new(0, ws, si_device(2000.0));
    config.rate_hz = 2000.0;
    config.duration = Some(Duration::from_millis(200));
    let emu = Emulator::start(config).unwrap();
    let mut c = client(emu.rdt_addr(), 250);
    c.start(StreamMode::RealTime, 0).unwrap();
    let started = Instant::now();
    let (got, err) = collect(&mut c, usize::MAX);
    assert!(!got.is_empty());
    match err {
        Some(NetFtError::Silent { received, .. }) => assert_eq!(received, got.len() as u64),
        other => panic!("expected a silent device, got {other:?}"),
    }
    assert!(started.elapsed() < Duration::from_secs(3));
    assert!(emu.is_finished());
}

#[test]
fn an_absent_device_is_refused_or_silent() {
    // Bind and drop an emulator to get a port that is very likely free.
    let emu = Emulator::start(EmulatorConfig::new(0, wrenches(1), si_device(1000.0))).unwrap();
    let addr = emu.rdt_addr();
    drop(emu);
    let mut c = client(addr, 200);
    c.start(StreamMode::RealTime, 0).unwrap();
    let (got, err) = collect(&mut c, 1);
    assert!(got.is_empty());
    let msg = err.expect("an error").to_string();
    assert!(msg.contains(&addr.to_string()), "{msg}");
}

/// Index of the wrench a reading carries (the wrenches of [`indexed`]).
fn index_of(r: &Reading) -> usize {
    (r.wrench.force.x * 1000.0).round() as usize
}

/// Wrenches whose force x is their index / 1000 (N): a reading names its row.
fn indexed(n: usize) -> Arc<[Wrench]> {
    (0..n)
        .map(|i| Wrench::new(Vector3::new(i as f64 * 1e-3, 0.0, -1.0), Vector3::zeros()))
        .collect()
}

#[test]
fn sequence_numbers_behave_as_the_manual_says() {
    // rdt_sequence: 1 for the first record of every stream; ft_sequence:
    // the internal counter at 7000 per second, 7 per record at 1 kHz, never
    // reset: on while the last sample is held and across stop and start.
    let n = 100;
    let mut config = EmulatorConfig::new(0, indexed(n), si_device(1000.0));
    config.after_end = AfterEnd::Hold;
    let emu = Emulator::start(config).unwrap();
    let mut c = client(emu.rdt_addr(), 500);
    c.start(StreamMode::RealTime, 300).unwrap();
    let (first, _) = collect(&mut c, 300);
    assert_eq!(first.len(), 300);
    for (k, r) in first.iter().enumerate() {
        assert_eq!(r.sequence, 1 + k as u64);
        assert_eq!(
            index_of(r),
            k.min(n - 1),
            "rows play from the first, then the last is held"
        );
    }
    for w in first.windows(2) {
        assert_eq!(
            w[1].ft_sequence.wrapping_sub(w[0].ft_sequence),
            7,
            "7 internal samples per record"
        );
    }
    std::thread::sleep(Duration::from_millis(100));
    let mut c2 = client(emu.rdt_addr(), 500);
    c2.start(StreamMode::RealTime, 50).unwrap();
    let (second, _) = collect(&mut c2, 50);
    assert_eq!(second.len(), 50);
    let r2: Vec<u64> = second.iter().map(|r| r.sequence).collect();
    assert_eq!(r2, (1..=50).collect::<Vec<u64>>(), "a new stream is numbered from 1");
    let ft_pause = second[0].ft_sequence.wrapping_sub(first[299].ft_sequence);
    // 100 ms of sleep (and the set-up) at 7000 internal samples per second.
    assert!((700..7000).contains(&ft_pause), "ft_sequence went on by {ft_pause}");
    assert_eq!(c2.stats().records.lost, 0);
}

#[test]
fn single_sample_requests_return_the_current_sample() {
    // What NetFT's getMeasurement() does: start with sample_count 1, read one record.
    let n = 5000;
    let mut config = EmulatorConfig::new(0, indexed(n), si_device(1000.0));
    config.after_end = AfterEnd::Hold;
    let emu = Emulator::start(config).unwrap();
    let mut c = client(emu.rdt_addr(), 500);
    let started = Instant::now();
    let mut rows = Vec::new();
    for _ in 0..5 {
        c.start(StreamMode::RealTime, 1).unwrap();
        let (got, _) = collect(&mut c, 1);
        assert_eq!(got.len(), 1);
        rows.push((index_of(&got[0]), started.elapsed().as_secs_f64()));
        std::thread::sleep(Duration::from_millis(60));
    }
    assert_eq!(rows[0].0, 0, "the first request starts the sensor's clock");
    for w in rows.windows(2) {
        let (a, b) = (w[0].0 as f64, w[1].0 as f64);
        let elapsed_ms = (w[1].1 - w[0].1) * 1e3;
        // The rows advance with the wall clock at 1 kHz (a loaded machine may lag a little).
        assert!(b > a, "{rows:?}");
        assert!((b - a - elapsed_ms).abs() < 30.0, "{rows:?}");
    }
}

#[test]
fn the_device_web_pages_are_served() {
    let mut config = EmulatorConfig::new(0, wrenches(10), si_device(1000.0));
    config.http_addr = Some("127.0.0.1:0".parse().unwrap());
    let emu = Emulator::start(config).unwrap();
    let port = emu.http_addr().unwrap().port();
    let get = |path: &str| netft::http::get("127.0.0.1", port, path, Duration::from_secs(2));
    let cal = get("/netftcalapi.xml").unwrap();
    for element in [
        "<netftCalibration>",
        "<calsn>",
        "<calcpf>1000000</calcpf>",
        "<scalfu>N</scalfu>",
    ] {
        assert!(cal.contains(element), "{element} in {cal}");
    }
    let config_xml = get("/netftapi2.xml?index=0").unwrap();
    for element in [
        "<prodname>",
        "<setcfgsel>0</setcfgsel>",
        "<cfgcalsel>0</cfgcalsel>",
        "<cfgfu>2</cfgfu>",
    ] {
        assert!(config_xml.contains(element), "{element} in {config_xml}");
    }
    assert!(get("/").unwrap().contains("netftapi2.xml"));
    assert!(get("/nothing.xml").is_err());
}
