//! An emulator of the ATI Net F/T on the loopback interface: the RDT
//! protocol over UDP and the device's web pages over HTTP, from a list of
//! wrenches, with injectable faults. Used by the tests, `ftloc sim-sensor`
//! and anyone without hardware.
//!
//! * It binds to **loopback addresses only** (127.0.0.0/8 or ::1); any other
//!   address is refused with [`NetFtError::NotLoopback`].
//! * **The sensor runs on its own clock**, as a device does. The wrenches
//!   are the sensor's signal at [`EmulatorConfig::rate_hz`]; they start
//!   playing at the first start command (so a client that connects late
//!   still sees the log from its first sample) and go on playing in wall
//!   clock time from then on, whether anyone streams them or not. A start
//!   command (0x0002 real-time, 0x0003/0x0004 buffered) streams from the
//!   sample being measured at that moment; a single-sample request (start
//!   with `sample_count` 1, what many clients send to poll) gets the current
//!   sample. When the wrenches run out the sensor holds the last one, loops,
//!   or falls silent ([`AfterEnd`]).
//! * **Sequence numbers as the Net F/T manual (9620-05-NET FT, RDT section)
//!   gives them**: `rdt_sequence` is the record's position in its output
//!   stream, [`EmulatorConfig::first_sequence`] (1 on a device) for the first
//!   record after every start command; `ft_sequence` is the internal sample
//!   counter, counted from power-up (the emulator's start) at
//!   [`INTERNAL_SAMPLE_RATE_HZ`] (or the record rate if higher) and never
//!   reset, so it advances by `7000 / rate_hz` per record and keeps
//!   advancing while the last sample is held, across loops and across stop
//!   and start.
//! * Real-time mode sends one record per datagram, buffered modes
//!   [`EmulatorConfig::buffer_size`] records, paced by the wall clock (late
//!   records are sent in a burst, so the mean rate holds). `sample_count` >
//!   0 stops after that many records; 0 streams until a stop command
//!   (0x0000). 0x0042 sets the software bias: the current sample becomes
//!   zero. A start command from another client takes the stream over (the
//!   RDT interface serves one client).
//! * HTTP serves what a device serves to clients: `/netftapi2.xml` (the
//!   active configuration), `/netftcalapi.xml` (the calibration) and `/`
//!   (a small home page); a query string (`?index=0`) is accepted and
//!   ignored.
//! * Faults are drawn per datagram from a seeded generator (same seed, same
//!   faults): loss (not sent), reordering (sent after the next datagram),
//!   duplication (sent twice), malformed (an extra datagram whose length is
//!   not a multiple of 36 bytes). The last datagram of a finite request is
//!   never lost or held back, so the client can tell where the stream ended.

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use ftloc_core::Wrench;
use ftloc_seeded::SplitMix64;

use super::calibration::DeviceConfig;
use super::error::NetFtError;
use super::protocol::{Command, RECORD_LEN, Record, Request};

/// The Net F/T's internal sample rate (Hz): `ft_sequence` counts samples at
/// this rate from power-up (manual 9620-05-NET FT, RDT section).
pub const INTERNAL_SAMPLE_RATE_HZ: f64 = 7000.0;

/// What the emulated sensor measures once the wrenches are used up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AfterEnd {
    /// Keep measuring the last wrench (a sensor at rest).
    Hold,
    /// Start again from the first wrench (both sequence numbers keep counting).
    Loop,
    /// Stop sending (the client will see a silent device, also after a new start).
    Stop,
}

/// Fault probabilities, each per datagram, in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// Probability that a datagram is not sent.
    pub loss: f64,
    /// Probability that a datagram is held back and sent after the next one.
    pub reorder: f64,
    /// Probability that a datagram is sent twice.
    pub duplicate: f64,
    /// Probability that an extra malformed datagram follows.
    pub malformed: f64,
}

/// Settings of the emulator.
#[derive(Debug, Clone)]
pub struct EmulatorConfig {
    /// UDP address for RDT (loopback only; port 0 picks a free port).
    pub rdt_addr: SocketAddr,
    /// TCP address serving `/netftapi2.xml` (loopback only), or none.
    pub http_addr: Option<SocketAddr>,
    /// Record rate (Hz), in `(0, 100_000]`.
    pub rate_hz: f64,
    /// The wrenches to stream (SI, sensor frame), one per record.
    pub wrenches: Arc<[Wrench]>,
    /// What happens after the last wrench.
    pub after_end: AfterEnd,
    /// Calibration and units the emulated device reports and applies.
    pub device: DeviceConfig,
    /// Records per datagram in buffered modes (≥ 1).
    pub buffer_size: usize,
    /// Fault injection.
    pub faults: Faults,
    /// Seed of the fault generator.
    pub seed: u64,
    /// `rdt_sequence` of the first record of every stream (1 on a device;
    /// set it near 2³² to exercise the wrap).
    pub first_sequence: u32,
    /// `ft_sequence` at power-up (0 on a device; set it near 2³² to
    /// exercise the wrap).
    pub first_ft_sequence: u32,
    /// Status word sent in every record (0 = healthy).
    pub status: u32,
    /// Run for this long, then close the sockets (none: until stopped).
    pub duration: Option<Duration>,
}

impl EmulatorConfig {
    /// Loopback defaults: RDT on 127.0.0.1:`rdt_port`, no HTTP, 1 kHz, hold
    /// the last wrench, streams numbered from 1, no faults.
    pub fn new(rdt_port: u16, wrenches: Arc<[Wrench]>, device: DeviceConfig) -> Self {
        Self {
            rdt_addr: SocketAddr::from(([127, 0, 0, 1], rdt_port)),
            http_addr: None,
            rate_hz: 1000.0,
            wrenches,
            after_end: AfterEnd::Hold,
            device,
            buffer_size: 1,
            faults: Faults::default(),
            seed: 0,
            first_sequence: 1,
            first_ft_sequence: 0,
            status: 0,
            duration: None,
        }
    }

    fn validate(&self) -> Result<(), NetFtError> {
        for addr in std::iter::once(self.rdt_addr).chain(self.http_addr) {
            if !addr.ip().is_loopback() {
                return Err(NetFtError::NotLoopback { addr });
            }
        }
        let bad = |name, value: String, reason| Err(NetFtError::InvalidSetting { name, value, reason });
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= 100_000.0) {
            return bad("rate_hz", self.rate_hz.to_string(), "must be in (0, 100000]");
        }
        if self.wrenches.is_empty() {
            return bad("wrenches", "[]".into(), "at least one wrench is needed");
        }
        if self.buffer_size == 0 || self.buffer_size > 1000 {
            return bad("buffer_size", self.buffer_size.to_string(), "must be in [1, 1000]");
        }
        let f = &self.faults;
        for (name, p) in [
            ("loss", f.loss),
            ("reorder", f.reorder),
            ("duplicate", f.duplicate),
            ("malformed", f.malformed),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return bad(name, p.to_string(), "a probability must be in [0, 1]");
            }
        }
        Ok(())
    }
}

/// What the emulator did (counts of records and datagrams).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EmulatorStats {
    /// Records produced by the stream (sent or not).
    pub records: u64,
    /// Datagrams sent (including duplicates, excluding malformed ones).
    pub datagrams_sent: u64,
    /// Records dropped by the loss fault.
    pub records_lost: u64,
    /// Datagrams held back and sent after the next one.
    pub datagrams_reordered: u64,
    /// Records in those reordered datagrams.
    pub records_reordered: u64,
    /// Datagrams sent twice.
    pub datagrams_duplicated: u64,
    /// Records in those duplicated datagrams.
    pub records_duplicated: u64,
    /// Malformed datagrams sent.
    pub malformed_sent: u64,
    /// Valid requests received.
    pub requests: u64,
    /// Datagrams received that were not valid requests.
    pub bad_requests: u64,
    /// HTTP requests answered.
    pub http_requests: u64,
}

/// A running emulator; stops (and joins its threads) when dropped.
pub struct Emulator {
    rdt_addr: SocketAddr,
    http_addr: Option<SocketAddr>,
    stop: Arc<AtomicBool>,
    stats: Arc<Mutex<EmulatorStats>>,
    threads: Vec<JoinHandle<()>>,
}

impl Emulator {
    /// Binds the sockets and starts the emulator's threads.
    ///
    /// # Errors
    /// Invalid settings, a non-loopback address, or a socket that cannot be bound.
    pub fn start(config: EmulatorConfig) -> Result<Self, NetFtError> {
        config.validate()?;
        let udp = UdpSocket::bind(config.rdt_addr)
            .map_err(|e| NetFtError::io(format!("binding UDP {} for RDT", config.rdt_addr), e))?;
        udp.set_nonblocking(true)
            .map_err(|e| NetFtError::io("making the RDT socket non-blocking", e))?;
        let rdt_addr = udp
            .local_addr()
            .map_err(|e| NetFtError::io("reading the RDT socket address", e))?;
        let stop = Arc::new(AtomicBool::new(false));
        let stats = Arc::new(Mutex::new(EmulatorStats::default()));
        let deadline = config.duration.map(|d| Instant::now() + d);
        let mut threads = Vec::new();
        let mut http_addr = None;
        if let Some(addr) = config.http_addr {
            let listener =
                TcpListener::bind(addr).map_err(|e| NetFtError::io(format!("binding TCP {addr} for HTTP"), e))?;
            listener
                .set_nonblocking(true)
                .map_err(|e| NetFtError::io("making the HTTP socket non-blocking", e))?;
            http_addr = Some(
                listener
                    .local_addr()
                    .map_err(|e| NetFtError::io("reading the HTTP socket address", e))?,
            );
            let pages = Pages::of(&config.device);
            let (stop, stats) = (Arc::clone(&stop), Arc::clone(&stats));
            threads.push(std::thread::spawn(move || {
                serve_http(listener, pages, stop, stats, deadline)
            }));
        }
        let (stop2, stats2) = (Arc::clone(&stop), Arc::clone(&stats));
        threads.push(std::thread::spawn(move || {
            RdtServer::new(udp, config, stats2).run(&stop2, deadline);
        }));
        Ok(Self {
            rdt_addr,
            http_addr,
            stop,
            stats,
            threads,
        })
    }

    /// The UDP address the RDT server listens on.
    pub fn rdt_addr(&self) -> SocketAddr {
        self.rdt_addr
    }

    /// The TCP address of the HTTP server, if any.
    pub fn http_addr(&self) -> Option<SocketAddr> {
        self.http_addr
    }

    /// The counters so far.
    pub fn stats(&self) -> EmulatorStats {
        self.stats.lock().map(|s| *s).unwrap_or_default()
    }

    /// Whether the emulator has stopped by itself (its duration is over).
    pub fn is_finished(&self) -> bool {
        self.threads.iter().all(|t| t.is_finished())
    }

    /// Blocks until the emulator's duration is over (forever without one),
    /// then returns its counters.
    pub fn wait(mut self) -> EmulatorStats {
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        self.stats()
    }

    /// Stops the emulator, closes its sockets, and returns its counters.
    pub fn stop(mut self) -> EmulatorStats {
        self.shutdown();
        self.stats()
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        self.shutdown();
    }
}

struct Stream {
    client: SocketAddr,
    /// Records per datagram.
    group: usize,
    /// Records to send in all (0 = unbounded).
    limit: u64,
    /// Records produced so far in this stream.
    produced: u64,
    /// Sensor tick of the stream's first record.
    first_tick: u64,
    /// Sensor tick of the next record.
    next_tick: u64,
}

/// The emulated sensor's clock: sample `n` of the wrenches is measured at
/// `epoch + n / rate_hz`; the epoch is the first start command.
struct SensorClock {
    power_on: Instant,
    epoch: Option<Instant>,
    rate_hz: f64,
    internal_rate_hz: f64,
    first_ft_sequence: u32,
    /// Internal samples between power-up and the epoch.
    ft_at_epoch: u64,
}

impl SensorClock {
    fn new(rate_hz: f64, first_ft_sequence: u32) -> Self {
        Self {
            power_on: Instant::now(),
            epoch: None,
            rate_hz,
            internal_rate_hz: INTERNAL_SAMPLE_RATE_HZ.max(rate_hz),
            first_ft_sequence,
            ft_at_epoch: 0,
        }
    }

    /// The tick being measured now (0 before the epoch); starts the clock
    /// when `start` and it is not running yet.
    fn tick_now(&mut self, start: bool) -> u64 {
        let now = Instant::now();
        match self.epoch {
            Some(epoch) => (now.duration_since(epoch).as_secs_f64() * self.rate_hz).floor() as u64,
            None => {
                if start {
                    self.epoch = Some(now);
                    self.ft_at_epoch =
                        (now.duration_since(self.power_on).as_secs_f64() * self.internal_rate_hz).floor() as u64;
                }
                0
            }
        }
    }

    /// When tick `n` is measured (`None` before the clock runs).
    fn time_of(&self, n: u64) -> Option<Instant> {
        self.epoch.map(|e| e + Duration::from_secs_f64(n as f64 / self.rate_hz))
    }

    /// `ft_sequence` of tick `n`.
    fn ft_sequence(&self, n: u64) -> u32 {
        let internal = self.ft_at_epoch + (n as f64 * self.internal_rate_hz / self.rate_hz).floor() as u64;
        // The counter wraps at 2^32 as the device's does.
        self.first_ft_sequence.wrapping_add(internal as u32)
    }
}

struct RdtServer {
    socket: UdpSocket,
    config: EmulatorConfig,
    stats: Arc<Mutex<EmulatorStats>>,
    local: EmulatorStats,
    rng: SplitMix64,
    clock: SensorClock,
    stream: Option<Stream>,
    bias_counts: [i32; 6],
    pending: Vec<u8>,
    pending_records: u64,
    held: Option<(Vec<u8>, u64)>,
}

impl RdtServer {
    fn new(socket: UdpSocket, config: EmulatorConfig, stats: Arc<Mutex<EmulatorStats>>) -> Self {
        let rng = SplitMix64::new(config.seed);
        let clock = SensorClock::new(config.rate_hz, config.first_ft_sequence);
        Self {
            socket,
            config,
            stats,
            local: EmulatorStats::default(),
            rng,
            clock,
            stream: None,
            bias_counts: [0; 6],
            pending: Vec::with_capacity(RECORD_LEN * 64),
            pending_records: 0,
            held: None,
        }
    }

    fn run(mut self, stop: &AtomicBool, deadline: Option<Instant>) {
        let mut buf = [0u8; 512];
        let mut last_publish = Instant::now();
        while !stop.load(Ordering::Relaxed) && deadline.is_none_or(|d| Instant::now() < d) {
            loop {
                match self.socket.recv_from(&mut buf) {
                    Ok((n, from)) => self.handle(&buf[..n], from),
                    Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                    // ICMP errors from an earlier send to a client that went away.
                    Err(_) => break,
                }
            }
            let wait = self.produce_due();
            if last_publish.elapsed() > Duration::from_millis(20) {
                self.publish();
                last_publish = Instant::now();
            }
            std::thread::sleep(wait.clamp(Duration::from_micros(20), Duration::from_millis(2)));
        }
        self.publish();
    }

    fn publish(&self) {
        if let Ok(mut s) = self.stats.lock() {
            let http = s.http_requests;
            *s = EmulatorStats {
                http_requests: http,
                ..self.local
            };
        }
    }

    fn handle(&mut self, bytes: &[u8], from: SocketAddr) {
        let Some(request) = Request::decode(bytes) else {
            self.local.bad_requests += 1;
            return;
        };
        self.local.requests += 1;
        let group = match request.command {
            Command::StartRealTime => 1,
            Command::StartBuffered | Command::StartMultiUnitBuffered => self.config.buffer_size,
            Command::Stop => {
                self.finish_stream();
                return;
            }
            Command::SetSoftwareBias => {
                let tick = self.clock.tick_now(false);
                let row = self.row(tick).unwrap_or(self.config.wrenches.len() - 1);
                self.bias_counts = self.raw_counts(row);
                return;
            }
            Command::ResetThresholdLatch => return,
        };
        self.finish_stream();
        let tick = self.clock.tick_now(true);
        if self.row(tick).is_none() {
            // AfterEnd::Stop and the wrenches are used up: a silent sensor.
            return;
        }
        self.stream = Some(Stream {
            client: from,
            group,
            limit: u64::from(request.sample_count),
            produced: 0,
            first_tick: tick,
            next_tick: tick,
        });
    }

    /// The wrench index measured at `tick`, `None` once the wrenches are used
    /// up with [`AfterEnd::Stop`].
    fn row(&self, tick: u64) -> Option<usize> {
        let n = self.config.wrenches.len() as u64;
        match self.config.after_end {
            AfterEnd::Hold => Some(tick.min(n - 1) as usize),
            AfterEnd::Loop => Some((tick % n) as usize),
            AfterEnd::Stop => (tick < n).then_some(tick as usize),
        }
    }

    fn raw_counts(&self, index: usize) -> [i32; 6] {
        self.config.device.calibration.to_counts(&self.config.wrenches[index])
    }

    /// Produces every record due by now; returns the time to the next one.
    fn produce_due(&mut self) -> Duration {
        if self.stream.is_none() {
            return Duration::from_millis(1);
        }
        let now_tick = self.clock.tick_now(false);
        while let Some(stream) = &self.stream
            && stream.next_tick <= now_tick
        {
            self.produce_one();
        }
        let Some(next) = self.stream.as_ref().and_then(|s| self.clock.time_of(s.next_tick)) else {
            return Duration::from_millis(1);
        };
        next.saturating_duration_since(Instant::now())
    }

    fn produce_one(&mut self) {
        let Some((tick, first_tick)) = self.stream.as_ref().map(|s| (s.next_tick, s.first_tick)) else {
            return;
        };
        let Some(row) = self.row(tick) else {
            // The wrenches ran out (AfterEnd::Stop): the sensor falls silent.
            self.flush(true);
            self.stream = None;
            return;
        };
        let raw = self.raw_counts(row);
        let mut counts = [0i32; 6];
        for i in 0..6 {
            counts[i] = raw[i].saturating_sub(self.bias_counts[i]);
        }
        let record = Record {
            rdt_sequence: self.config.first_sequence.wrapping_add((tick - first_tick) as u32),
            ft_sequence: self.clock.ft_sequence(tick),
            status: self.config.status,
            counts,
        };
        self.local.records += 1;
        self.pending.extend_from_slice(&record.encode());
        self.pending_records += 1;
        let source_ends = self.row(tick + 1).is_none();
        let Some(stream) = self.stream.as_mut() else { return };
        stream.produced += 1;
        stream.next_tick += 1;
        let last = (stream.limit > 0 && stream.produced >= stream.limit) || source_ends;
        if self.pending_records as usize >= stream.group || last {
            self.flush(last);
        }
        if last {
            self.stream = None;
        }
    }

    /// Sends the pending records as one datagram, with faults unless `last`.
    fn flush(&mut self, last: bool) {
        let Some(client) = self.stream.as_ref().map(|s| s.client) else {
            return;
        };
        if self.pending_records > 0 {
            let datagram = std::mem::take(&mut self.pending);
            let records = std::mem::take(&mut self.pending_records);
            let faults = self.config.faults;
            if !last && self.rng.chance(faults.loss) {
                self.local.records_lost += records;
            } else if !last && self.held.is_none() && self.rng.chance(faults.reorder) {
                self.local.datagrams_reordered += 1;
                self.local.records_reordered += records;
                self.held = Some((datagram, records));
            } else {
                self.send(&datagram, client);
                if self.rng.chance(faults.duplicate) {
                    self.local.datagrams_duplicated += 1;
                    self.local.records_duplicated += records;
                    self.send(&datagram, client);
                }
                if let Some((held, _)) = self.held.take() {
                    self.send(&held, client);
                }
                self.pending = datagram;
                self.pending.clear();
            }
            if self.rng.chance(faults.malformed) {
                let len = 1 + (self.rng.next_u64() % 71) as usize;
                let len = if len.is_multiple_of(RECORD_LEN) { len + 1 } else { len };
                let junk: Vec<u8> = (0..len).map(|_| self.rng.next_u64() as u8).collect();
                let _ = self.socket.send_to(&junk, client);
                self.local.malformed_sent += 1;
            }
        }
        if last && let Some((held, _)) = self.held.take() {
            self.send(&held, client);
        }
    }

    fn send(&mut self, datagram: &[u8], client: SocketAddr) {
        if self.socket.send_to(datagram, client).is_ok() {
            self.local.datagrams_sent += 1;
        }
    }

    fn finish_stream(&mut self) {
        self.flush(true);
        self.pending.clear();
        self.pending_records = 0;
        self.stream = None;
    }
}

/// The documents the emulated device serves over HTTP.
struct Pages {
    config_xml: String,
    calibration_xml: String,
    home_html: String,
}

impl Pages {
    fn of(device: &DeviceConfig) -> Self {
        Self {
            config_xml: device.to_xml(),
            calibration_xml: device.to_calibration_xml(),
            home_html: device.to_home_html(),
        }
    }

    /// The body and content type of `path` (query string removed).
    fn get(&self, path: &str) -> Option<(&str, &'static str)> {
        match path {
            "/netftapi2.xml" => Some((&self.config_xml, "text/xml")),
            "/netftcalapi.xml" => Some((&self.calibration_xml, "text/xml")),
            "/" | "/index.htm" | "/index.html" => Some((&self.home_html, "text/html")),
            _ => None,
        }
    }
}

fn serve_http(
    listener: TcpListener,
    pages: Pages,
    stop: Arc<AtomicBool>,
    stats: Arc<Mutex<EmulatorStats>>,
    deadline: Option<Instant>,
) {
    while !stop.load(Ordering::Relaxed) && deadline.is_none_or(|d| Instant::now() < d) {
        match listener.accept() {
            Ok((stream, _)) => {
                if answer_http(stream, &pages).is_ok()
                    && let Ok(mut s) = stats.lock()
                {
                    s.http_requests += 1;
                }
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => std::thread::sleep(Duration::from_millis(5)),
            Err(_) => std::thread::sleep(Duration::from_millis(5)),
        }
    }
}

fn answer_http(mut stream: TcpStream, pages: &Pages) -> std::io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_read_timeout(Some(Duration::from_secs(1)))?;
    stream.set_write_timeout(Some(Duration::from_secs(1)))?;
    let mut request = Vec::with_capacity(512);
    let mut chunk = [0u8; 512];
    while !request.windows(4).any(|w| w == b"\r\n\r\n") && request.len() < 8192 {
        let n = stream.read(&mut chunk)?;
        if n == 0 {
            break;
        }
        request.extend_from_slice(&chunk[..n]);
    }
    let text = String::from_utf8_lossy(&request);
    let mut words = text.split_whitespace();
    let method = words.next().unwrap_or("");
    let target = words.next().unwrap_or("");
    let path = target.split('?').next().unwrap_or("");
    let response = match (method, pages.get(path)) {
        ("GET" | "HEAD", Some((body, content_type))) => {
            let head = format!(
                "HTTP/1.0 200 OK\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                body.len()
            );
            if method == "GET" { head + body } else { head }
        }
        ("GET" | "HEAD", None) => {
            "HTTP/1.0 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n".to_string()
        }
        _ => "HTTP/1.0 405 Method Not Allowed\r\nAllow: GET, HEAD\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"
            .to_string(),
    };
    stream.write_all(response.as_bytes())?;
    stream.flush()
}
