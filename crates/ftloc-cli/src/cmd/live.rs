//! `ftloc live`: contacts located live from an ATI Net F/T (RDT over UDP),
//! or from a CSV log replayed through the same pipeline.
//!
//! Pipeline: records → SI wrenches (counts per force/torque from the flags or
//! the device's netftapi2.xml) → timestamps (`rdt_sequence / rate`) → the
//! first `--warmup` seconds estimate the noise (first differences, robust) →
//! [`StreamingEstimator`] (online onset/end, running estimate) → one JSON
//! line per finished contact (`--format jsonl`) or a live view for people.
//! The last line is `{"summary": {...}}` with the stream's counters.
//! See docs/live.md.

use std::io::IsTerminal;
use std::net::{SocketAddr, ToSocketAddrs};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail};
use ftloc_core::{Sample, Wrench};
use ftloc_io::csv_log::{CsvLogReader, CsvOptions, ForceUnit, TorqueUnit};
use ftloc_io::netft::{self, Calibration, ClientOptions, DeviceConfig, NetFtClient, NetFtError, StreamMode};
use serde_json::json;

use crate::exit::RuntimeFailure;
pub use crate::stream::LiveFormat;
use crate::stream::{EstimatorArgs, Output, Pipeline};

/// RDT streaming modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModeArg {
    /// One record per datagram (command 0x0002).
    Realtime,
    /// Several records per datagram (command 0x0003).
    Buffered,
}

/// Arguments of `ftloc live`.
#[derive(Debug, clap::Args)]
pub struct LiveArgs {
    /// The Net F/T (or emulator) as HOST[:PORT]; the RDT port defaults to 49152.
    #[arg(
        long,
        value_name = "HOST[:PORT]",
        required_unless_present = "replay",
        conflicts_with = "replay"
    )]
    netft: Option<String>,
    /// Replay a wrench log CSV through the same pipeline instead of a device.
    #[arg(long, value_name = "FILE")]
    replay: Option<PathBuf>,
    /// Replay speed: 1 = real time, 2 = twice as fast, 0 = as fast as possible.
    #[arg(long, default_value_t = 1.0, requires = "replay", allow_negative_numbers = true)]
    speed: f64,
    /// Counts per force unit (N); with --counts-per-torque, skips reading netftapi2.xml.
    #[arg(
        long,
        value_name = "N",
        requires = "counts_per_torque",
        allow_negative_numbers = true
    )]
    counts_per_force: Option<f64>,
    /// Counts per torque unit (N*m); with --counts-per-force.
    #[arg(long, value_name = "N", requires = "counts_per_force", allow_negative_numbers = true)]
    counts_per_torque: Option<f64>,
    /// TCP port of the device's web server (netftapi2.xml): 80 on a device; for `ftloc sim-sensor`
    /// the port it was given (e.g. --http-port 8080 when it runs without root).
    #[arg(long, default_value_t = 80)]
    http_port: u16,
    /// RDT record rate (Hz) for the timestamps; default: netftapi2.xml's
    /// <comrdtrate>, else measured during the warm-up.
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    rate: Option<f64>,
    /// Stop after this many seconds (default: until the device stops or Ctrl-C).
    #[arg(long, value_name = "SECS", allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Output format (default: view on a terminal, jsonl otherwise).
    #[arg(long, value_enum)]
    format: Option<LiveFormat>,
    /// RDT streaming mode.
    #[arg(long, value_enum, default_value_t = ModeArg::Realtime)]
    mode: ModeArg,
    /// Send the software-bias command (0x0042) before streaming.
    #[arg(long)]
    bias: bool,
    /// Seconds without data after which the device counts as stopped (exit 1).
    #[arg(long, value_name = "SECS", default_value_t = 2.0, allow_negative_numbers = true)]
    timeout: f64,
    /// The estimator settings.
    #[command(flatten)]
    estimator: EstimatorArgs,
    /// Replay: torque unit of the CSV (Nm or Nmm).
    #[arg(long, default_value = "Nm", requires = "replay")]
    torque_unit: String,
    /// Replay: the tool's payload JSON; with the CSV's IMU or pose columns its
    /// gravity and inertia are removed from each sample (as `locate --payload`).
    #[arg(long, value_name = "FILE", requires = "replay")]
    payload: Option<PathBuf>,
    /// Replay: force unit of the CSV (N or mN).
    #[arg(long, default_value = "N", requires = "replay")]
    force_unit: String,
}

/// Runs the command.
pub fn run(args: LiveArgs) -> anyhow::Result<()> {
    validate(&args)?;
    let format = args.format.unwrap_or(if std::io::stdout().is_terminal() {
        LiveFormat::View
    } else {
        LiveFormat::Jsonl
    });
    let mut out = Output::new(format);
    match &args.replay {
        Some(path) => run_replay(&args, path, &mut out),
        None => run_device(&args, &mut out),
    }
}

fn validate(args: &LiveArgs) -> anyhow::Result<()> {
    let positive = |name: &str, v: f64| -> anyhow::Result<()> {
        if !(v.is_finite() && v > 0.0) {
            bail!("{name} {v} must be a finite number > 0");
        }
        Ok(())
    };
    if let Some(d) = args.duration {
        positive("--duration", d)?;
    }
    if let Some(r) = args.rate {
        positive("--rate", r)?;
    }
    positive("--timeout", args.timeout)?;
    positive("--warmup", args.estimator.warmup)?;
    if !(args.speed.is_finite() && args.speed >= 0.0) {
        bail!("--speed {} must be >= 0 (0 = as fast as possible)", args.speed);
    }
    Ok(())
}

fn parse_device(spec: &str) -> anyhow::Result<(String, SocketAddr)> {
    let (host, port) = match spec.rsplit_once(':') {
        Some((h, p)) if !h.contains(':') || h.starts_with('[') => {
            let port: u16 = p
                .parse()
                .map_err(|_| anyhow!("--netft {spec}: `{p}` is not a port number (give HOST or HOST:PORT)"))?;
            (h.trim_start_matches('[').trim_end_matches(']').to_string(), port)
        }
        _ => (spec.to_string(), netft::RDT_PORT),
    };
    let addr = (host.as_str(), port)
        .to_socket_addrs()
        .map_err(|e| anyhow!("--netft {spec}: cannot resolve `{host}`: {e}"))?
        .next()
        .ok_or_else(|| anyhow!("--netft {spec}: `{host}` has no address"))?;
    Ok((host, addr))
}

fn run_device(args: &LiveArgs, out: &mut Output) -> anyhow::Result<()> {
    let spec = args.netft.as_deref().unwrap_or_default();
    let (host, device) = parse_device(spec)?;
    let (calibration, xml_rate) = match (args.counts_per_force, args.counts_per_torque) {
        (Some(f), Some(t)) => (
            Calibration::si(f, t).map_err(|e| anyhow!("--counts-per-force/--counts-per-torque: {e}"))?,
            None,
        ),
        _ => {
            let xml = netft::http::get(&host, args.http_port, netft::CONFIG_PATH, Duration::from_secs(3))
                .map_err(|e| anyhow!(RuntimeFailure(e.to_string())))?;
            let config = DeviceConfig::parse_xml(&xml).map_err(|e| {
                anyhow!(RuntimeFailure(format!(
                    "{e} (from http://{host}:{}/netftapi2.xml)",
                    args.http_port
                )))
            })?;
            (config.calibration, config.rdt_rate_hz)
        }
    };
    let options = ClientOptions {
        poll_interval: Duration::from_millis(20),
        silence_timeout: Duration::from_secs_f64(args.timeout),
        ..ClientOptions::default()
    };
    let mut client =
        NetFtClient::connect(device, calibration, options).map_err(|e| anyhow!(RuntimeFailure(e.to_string())))?;
    let mut pipeline = Pipeline::new(&args.estimator, calibration.resolution())?;
    let mut clock = Clock::new(args.rate.or(xml_rate), args.estimator.warmup);
    let started = Instant::now();
    let stop_at = args.duration.map(Duration::from_secs_f64);
    let runtime = |e: NetFtError| anyhow!(RuntimeFailure(e.to_string()));
    if args.bias {
        client.bias().map_err(runtime)?;
    }
    let mode = match args.mode {
        ModeArg::Realtime => StreamMode::RealTime,
        ModeArg::Buffered => StreamMode::Buffered,
    };
    client.start(mode, 0).map_err(runtime)?;
    // UDP may lose the start request: ask again until the first record
    // arrives (a device restarts its numbering on each request, which the
    // sequence check takes as a new stream, not as loss).
    let mut last_request = Instant::now();
    let mut requests = 1u32;
    let mut failure: Option<NetFtError> = None;
    let mut error: Option<anyhow::Error> = None;
    let mut stopped = "duration";
    let mut batch: Vec<netft::Reading> = Vec::with_capacity(2048);
    crate::interrupt::install();
    loop {
        if stop_at.is_some_and(|d| started.elapsed() >= d) {
            break;
        }
        if crate::interrupt::requested() {
            stopped = "interrupted";
            break;
        }
        if client.stats().records.received == 0 && last_request.elapsed() >= START_RETRY_INTERVAL {
            if let Err(e) = client.send(netft::Request::new(mode.command(), 0)) {
                stopped = "device_silent";
                failure = Some(e);
                break;
            }
            last_request = Instant::now();
            requests += 1;
        }
        batch.clear();
        match client.poll(|r| batch.push(*r)) {
            Ok(_) => {}
            Err(e) => {
                stopped = "device_silent";
                failure = Some(e);
                break;
            }
        }
        for r in &batch {
            for (t, w, status) in clock.push(r.sequence, r.received_at, r.wrench, r.status) {
                if let Err(e) = pipeline.push(Sample::new(t, w), status, out) {
                    error = Some(e);
                }
            }
        }
        if let Some(e) = error.take() {
            return Err(e);
        }
    }
    let _ = client.stop();
    // A device that went silent during the warm-up: flush what was timed.
    for (t, w, status) in clock.flush() {
        pipeline.push(Sample::new(t, w), status, out)?;
    }
    pipeline.finish(out)?;
    let stats = client.stats();
    let elapsed = started.elapsed().as_secs_f64();
    out.summary(pipeline.with_warnings(json!({
        "received": stats.records.received,
        "accepted": stats.records.accepted,
        "lost": stats.records.lost,
        "out_of_order": stats.records.out_of_order,
        "duplicates": stats.records.duplicates,
        "stream_restarts": stats.records.stream_restarts,
        "start_requests": requests,
        "malformed": stats.malformed,
        "datagrams": stats.datagrams,
        "status_nonzero": stats.status_nonzero,
        "status_bits": format!("0x{:08x}", pipeline.status_bits),
        "samples": pipeline.samples,
        "contacts": pipeline.contacts,
        "unsolved": pipeline.unsolved,
        "open_contact": pipeline.open_contact(),
        "rate_hz": clock.rate_hz,
        "elapsed_secs": elapsed,
        "samples_per_sec": pipeline.samples as f64 / elapsed.max(1e-9),
        "noise": pipeline.noise_json(),
        "stopped": stopped,
        "source": format!("netft://{device}"),
    })))?;
    match failure {
        Some(e) => Err(anyhow!(RuntimeFailure(e.to_string()))),
        None => Ok(()),
    }
}

/// How long to wait for the first record before sending the start request again.
const START_RETRY_INTERVAL: Duration = Duration::from_millis(500);

/// Timestamps from the unwrapped RDT sequence: `t = (seq - seq₀) / rate`.
/// Without a known rate, records are held during the warm-up and the rate is
/// measured from their arrival times, then fixed.
struct Clock {
    rate_hz: Option<f64>,
    warmup_secs: f64,
    first: Option<(u64, Instant)>,
    held: Vec<(u64, Instant, Wrench, u32)>,
}

impl Clock {
    fn new(rate_hz: Option<f64>, warmup_secs: f64) -> Self {
        Self {
            rate_hz,
            warmup_secs,
            first: None,
            held: Vec::with_capacity(4096),
        }
    }

    fn time(&self, seq: u64, rate: f64) -> f64 {
        let first = self.first.map_or(seq, |f| f.0);
        seq.saturating_sub(first) as f64 / rate
    }

    /// The samples that can be timed now.
    fn push(
        &mut self,
        seq: u64,
        at: Instant,
        wrench: Wrench,
        status: u32,
    ) -> impl Iterator<Item = (f64, Wrench, u32)> + use<> {
        if self.first.is_none() {
            self.first = Some((seq, at));
        }
        let mut ready = Vec::new();
        if let Some(rate) = self.rate_hz {
            ready.push((self.time(seq, rate), wrench, status));
            return ready.into_iter();
        }
        self.held.push((seq, at, wrench, status));
        let (s0, t0) = self.first.unwrap_or((seq, at));
        let span = at.duration_since(t0).as_secs_f64();
        if span >= self.warmup_secs.min(1.0) && seq > s0 + 10 {
            self.rate_hz = Some((seq - s0) as f64 / span);
            return self.flush().into_iter();
        }
        ready.into_iter()
    }

    /// Times the held records (rate from what arrived, or 1 kHz if too few).
    fn flush(&mut self) -> Vec<(f64, Wrench, u32)> {
        if self.held.is_empty() {
            return Vec::new();
        }
        let rate = self.rate_hz.unwrap_or_else(|| {
            let (s0, t0) = self.first.map_or((0, Instant::now()), |f| f);
            let (s1, t1, ..) = self.held[self.held.len() - 1];
            let span = t1.duration_since(t0).as_secs_f64();
            if s1 > s0 && span > 0.0 {
                (s1 - s0) as f64 / span
            } else {
                1000.0
            }
        });
        self.rate_hz = Some(rate);
        let held = std::mem::take(&mut self.held);
        held.into_iter()
            .map(|(s, _, w, st)| (self.time(s, rate), w, st))
            .collect()
    }
}

fn run_replay(args: &LiveArgs, path: &std::path::Path, out: &mut Output) -> anyhow::Result<()> {
    let options = CsvOptions {
        torque_unit: args
            .torque_unit
            .parse::<TorqueUnit>()
            .map_err(|e| anyhow!("--torque-unit: {e}"))?,
        force_unit: args
            .force_unit
            .parse::<ForceUnit>()
            .map_err(|e| anyhow!("--force-unit: {e}"))?,
        rate_hz: args.rate,
        ..CsvOptions::default()
    };
    let reader = CsvLogReader::open(path, &options)?;
    // Quantisation unknown for a log: a floor far below any sensor's noise.
    let mut pipeline = Pipeline::new(&args.estimator, (1e-9, 1e-12))?;
    if let Some(payload) = &args.payload {
        pipeline = pipeline.with_payload(ftloc_io::payload_json::read_payload(payload)?)?;
    }
    let started = Instant::now();
    let mut first_t: Option<f64> = None;
    let mut stopped = "end_of_replay";
    crate::interrupt::install();
    for sample in reader {
        if crate::interrupt::requested() {
            stopped = "interrupted";
            break;
        }
        let sample = sample?;
        let t0 = *first_t.get_or_insert(sample.time_secs);
        let t = sample.time_secs - t0;
        if let Some(d) = args.duration
            && t > d
        {
            stopped = "duration";
            break;
        }
        if args.speed > 0.0 {
            let due = Duration::from_secs_f64(t / args.speed);
            if let Some(wait) = due.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        pipeline.push(Sample { time_secs: t, ..sample }, 0, out)?;
    }
    pipeline.finish(out)?;
    let elapsed = started.elapsed().as_secs_f64();
    out.summary(pipeline.with_warnings(json!({
        "received": pipeline.samples,
        "accepted": pipeline.samples,
        "lost": 0,
        "out_of_order": 0,
        "duplicates": 0,
        "malformed": 0,
        "samples": pipeline.samples,
        "contacts": pipeline.contacts,
        "unsolved": pipeline.unsolved,
        "open_contact": pipeline.open_contact(),
        "uncompensated": pipeline.uncompensated(),
        "elapsed_secs": elapsed,
        "samples_per_sec": pipeline.samples as f64 / elapsed.max(1e-9),
        "noise": pipeline.noise_json(),
        "stopped": stopped,
        "source": path.display().to_string(),
    })))
}
