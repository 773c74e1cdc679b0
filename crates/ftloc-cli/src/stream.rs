//! The streaming pipeline shared by `ftloc live` (Net F/T, replay) and
//! `ftloc ros2`: timestamped samples → warm-up noise estimate →
//! [`StreamingEstimator`] → each finished contact and the running state to
//! a [`Sink`] (stdout as JSON lines or a live view; the ROS 2 node adds its
//! topics). See docs/live.md.

use std::io::Write;
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow};
use ftloc_core::ContactResult;
use ftloc_core::motion::Compensator;
use ftloc_core::noise_estimate::estimate_noise_from_differences;
use ftloc_core::payload::Payload;
use ftloc_core::streaming::{Status, StreamingConfig, StreamingEstimator};
use ftloc_core::{NoiseModel, Sample, Wrench};
use ftloc_io::contact_json::ContactJson;
use nalgebra::{Matrix3, Point3, Vector3};
use serde_json::json;

use crate::exit::RuntimeFailure;
use crate::warning::Warning;

/// Output formats of `ftloc live` and `ftloc ros2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LiveFormat {
    /// One JSON object per line per finished contact, then a summary line.
    Jsonl,
    /// A compact live view for people (current force, state, last contact).
    View,
}

/// The estimator settings shared by `ftloc live` and `ftloc ros2`.
#[derive(Debug, Clone, clap::Args)]
pub struct EstimatorArgs {
    /// Seconds at the start used to estimate the sensor noise (keep the tool untouched).
    #[arg(long, value_name = "SECS", default_value_t = 0.5, allow_negative_numbers = true)]
    pub warmup: f64,
    /// Force noise standard deviation (N), instead of estimating it.
    #[arg(long, value_name = "N", requires = "torque_std")]
    pub force_std: Option<f64>,
    /// Torque noise standard deviation (N*m), instead of estimating it.
    #[arg(long, value_name = "NM", requires = "force_std")]
    pub torque_std: Option<f64>,
    /// Forgetting factor per sample in (0, 1] for moving contacts (1 = none).
    #[arg(long, default_value_t = 1.0)]
    pub forgetting: f64,
    /// Re-solve the running estimate every N samples in contact.
    #[arg(long, value_name = "N", default_value_t = 16)]
    pub solve_every: usize,
}

/// Where the pipeline's results go.
pub trait Sink {
    /// One finished contact (`view.contacts` counts it).
    fn contact(&mut self, json: &ContactJson, view: &ViewState) -> anyhow::Result<()>;
    /// The state after any other sample.
    fn tick(&mut self, view: &ViewState) -> anyhow::Result<()>;
}

impl Sink for Output {
    fn contact(&mut self, json: &ContactJson, view: &ViewState) -> anyhow::Result<()> {
        Output::contact(self, json, view)
    }

    fn tick(&mut self, view: &ViewState) -> anyhow::Result<()> {
        Output::tick(self, view)
    }
}

/// Where the pipeline is in its life.
enum Phase {
    /// Collecting the first samples to estimate the noise.
    Warmup(Vec<Sample>),
    /// Streaming.
    Running(Box<StreamingEstimator>),
}

/// Everything after "a timestamped wrench arrived": shared by the Net F/T,
/// the replay and the ROS 2 node.
pub struct Pipeline {
    phase: Phase,
    warmup_secs: f64,
    /// The noise model, given or estimated.
    noise: Option<NoiseModel>,
    given_noise: Option<NoiseModel>,
    resolution: (f64, f64),
    forgetting: f64,
    solve_every: usize,
    /// The tool's payload, removed from each sample before the estimator.
    payload: Option<Payload>,
    /// Samples fed.
    pub samples: u64,
    /// Contacts reported.
    pub contacts: u64,
    /// Contacts that could not be solved.
    pub unsolved: u64,
    last_force: Vector3<f64>,
    last_time: f64,
    event_status_bits: u32,
    /// The device status bits seen (OR of every record's).
    pub status_bits: u32,
    /// The warnings printed so far, for the summary line.
    warnings: Vec<Warning>,
}

impl Pipeline {
    /// A pipeline with the estimator settings of `args`; `resolution` is
    /// the device's (force N, torque N·m) count, the noise floor when the
    /// noise is estimated.
    ///
    /// # Errors
    /// Invalid settings.
    pub fn new(args: &EstimatorArgs, resolution: (f64, f64)) -> anyhow::Result<Self> {
        let given_noise = match (args.force_std, args.torque_std) {
            (Some(f), Some(t)) => Some(NoiseModel::isotropic(f, t).context("--force-std/--torque-std")?),
            _ => None,
        };
        let pipeline = Self {
            phase: Phase::Warmup(Vec::with_capacity(8192)),
            warmup_secs: args.warmup,
            noise: None,
            given_noise,
            resolution,
            forgetting: args.forgetting,
            solve_every: args.solve_every,
            payload: None,
            samples: 0,
            contacts: 0,
            unsolved: 0,
            last_force: Vector3::zeros(),
            last_time: 0.0,
            event_status_bits: 0,
            status_bits: 0,
            warnings: Vec::new(),
        };
        // Check the estimator settings now (exit 2 on a bad flag).
        StreamingConfig::new(NoiseModel::isotropic(1.0, 1.0)?)
            .with_forgetting_factor(args.forgetting)
            .context("--forgetting")?
            .with_solve_every(args.solve_every)
            .context("--solve-every")?;
        Ok(pipeline)
    }

    /// This pipeline removing `payload` (its biases, gravity and, with an
    /// IMU or pose on the samples, its inertia) from each sample
    /// ([`StreamingConfig::payload`]); samples without the motion the
    /// compensation needs are skipped and counted ([`Self::uncompensated`]).
    ///
    /// # Errors
    /// An invalid payload.
    pub fn with_payload(mut self, payload: Payload) -> anyhow::Result<Self> {
        payload.validate().context("--payload")?;
        self.payload = Some(payload);
        Ok(self)
    }

    fn make_estimator(&mut self, noise: NoiseModel) -> anyhow::Result<StreamingEstimator> {
        self.noise = Some(noise);
        let mut config = StreamingConfig::new(noise)
            .with_forgetting_factor(self.forgetting)?
            .with_solve_every(self.solve_every)?;
        if let Some(payload) = self.payload {
            config = config.with_payload(payload);
        }
        Ok(StreamingEstimator::new(config)?)
    }

    /// Samples the payload compensation skipped for want of their motion
    /// (0 without a payload).
    pub fn uncompensated(&self) -> u64 {
        match &self.phase {
            Phase::Running(est) => est.uncompensated(),
            Phase::Warmup(_) => 0,
        }
    }

    /// The warm-up's wrenches as the estimator will see them: with a
    /// payload, compensated (its gravity and inertia removed), so that the
    /// noise includes what the IMU's or the pose's noise adds through the
    /// payload (at 7 kHz on `moving-contacts` the raw sensor noise alone
    /// made 44 events for 15 contacts).
    fn warmup_wrenches(&self, warm: &[Sample]) -> Vec<Wrench> {
        let Some(payload) = self.payload else {
            return warm.iter().map(|s| s.wrench).collect();
        };
        let motion = StreamingConfig::new(unreachable_noise()).motion;
        let Ok(mut compensator) = Compensator::new(payload, motion) else {
            return warm.iter().map(|s| s.wrench).collect();
        };
        let mut out = Vec::with_capacity(warm.len());
        for s in warm {
            if compensator.push(s).is_ok() {
                while let Some(c) = compensator.pop() {
                    out.push(c.wrench);
                }
            }
        }
        while let Some(c) = compensator.flush_next() {
            out.push(c.wrench);
        }
        out
    }

    /// Noise from the warm-up samples, floored at the quantisation step.
    fn estimate_noise(&mut self, warm: &[Sample]) -> NoiseModel {
        let (qf, qt) = self.resolution;
        let floor = |q: f64| q / 12f64.sqrt();
        let wrenches = self.warmup_wrenches(warm);
        let (f, t) = match estimate_noise_from_differences(&wrenches) {
            Ok(n) => (n.force_std_n(), n.torque_std_n_m()),
            Err(e) => {
                let warning = Warning::new(
                    "no_noise_level",
                    format!(
                        "cannot estimate the sensor noise from the warm-up ({e}); using the quantisation step (give \
                         --force-std and --torque-std)"
                    ),
                );
                crate::output::warn(&warning.text);
                self.warnings.push(warning);
                (Vector3::repeat(0.0), Vector3::repeat(0.0))
            }
        };
        let f = f.map(|x| x.max(floor(qf)));
        let t = t.map(|x| x.max(floor(qt)));
        NoiseModel::per_axis(f, t).unwrap_or_else(|_| {
            NoiseModel::isotropic(floor(qf).max(1e-9), floor(qt).max(1e-12)).unwrap_or_else(|_| unreachable_noise())
        })
    }

    /// Feeds one sample; `status` is the device status word of its record.
    pub fn push(&mut self, sample: Sample, status: u32, out: &mut dyn Sink) -> anyhow::Result<()> {
        self.samples += 1;
        self.last_force = sample.wrench.force;
        self.last_time = sample.time_secs;
        if status != 0 {
            self.status_bits |= status;
            self.event_status_bits |= status;
        }
        let (t, force, contacts) = (self.last_time, self.last_force, self.contacts);
        match &mut self.phase {
            Phase::Warmup(buf) => {
                buf.push(sample);
                let span = buf.last().map_or(0.0, |s| s.time_secs) - buf.first().map_or(0.0, |s| s.time_secs);
                let enough = self.given_noise.is_some() || (span >= self.warmup_secs && buf.len() >= 20);
                if !enough {
                    return Ok(());
                }
                let warm = std::mem::take(buf);
                self.finish_warmup(warm, out)
            }
            Phase::Running(est) => {
                let st = est.update(&sample);
                let closed: Vec<ContactResult> = est.finished().copied().collect();
                let view = ViewState::of(est, t, force, contacts);
                self.handle_status(st, &closed, view, out)
            }
        }
    }

    /// Noise from the warm-up (or the flags), then the warm-up samples
    /// through the estimator.
    fn finish_warmup(&mut self, warm: Vec<Sample>, out: &mut dyn Sink) -> anyhow::Result<()> {
        let noise = match self.given_noise {
            Some(n) => n,
            None => self.estimate_noise(&warm),
        };
        let mut est = self.make_estimator(noise)?;
        for s in &warm {
            let st = est.update(s);
            let closed: Vec<ContactResult> = est.finished().copied().collect();
            let view = ViewState::of(&est, s.time_secs, s.wrench.force, self.contacts);
            self.handle_status(st, &closed, view, out)?;
        }
        self.phase = Phase::Running(Box::new(est));
        Ok(())
    }

    /// At the end of the input: a warm-up that never completed still runs,
    /// and the events still open are closed (a contact in progress is
    /// flagged open_at_end).
    pub fn finish(&mut self, out: &mut dyn Sink) -> anyhow::Result<()> {
        if let Phase::Warmup(buf) = &mut self.phase
            && !buf.is_empty()
        {
            let warm = std::mem::take(buf);
            self.finish_warmup(warm, out)?;
        }
        while let Phase::Running(est) = &mut self.phase {
            let n = est.finish();
            if n == 0 {
                break;
            }
            let closed: Vec<ContactResult> = est.finished().copied().collect();
            let view = ViewState::of(est, self.last_time, self.last_force, self.contacts);
            self.handle_status(Status::Closed { count: n }, &closed, view, out)?;
        }
        Ok(())
    }

    fn handle_status(
        &mut self,
        st: Status,
        closed: &[ContactResult],
        view: ViewState,
        out: &mut dyn Sink,
    ) -> anyhow::Result<()> {
        match st {
            Status::Closed { .. } => {
                let bits = std::mem::take(&mut self.event_status_bits);
                for contact in closed {
                    self.contacts += 1;
                    let view = ViewState {
                        contacts: self.contacts,
                        ..view
                    };
                    out.contact(&contact_json(contact, bits), &view)?;
                }
            }
            Status::Onset { .. } => {
                self.event_status_bits = 0;
                out.tick(&view)?;
            }
            _ => out.tick(&view)?,
        }
        Ok(())
    }

    /// Whether a contact is open now.
    pub fn open_contact(&self) -> bool {
        matches!(&self.phase, Phase::Running(e) if e.in_contact())
    }

    /// The warnings printed so far (they go into the summary line).
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// `summary` (the summary line's object) with the warnings as its
    /// `warnings` (texts) and `warning_details` (kind and text of each).
    pub fn with_warnings(&self, mut summary: serde_json::Value) -> serde_json::Value {
        if let Some(map) = summary.as_object_mut() {
            map.insert("warnings".into(), json!(Warning::texts(&self.warnings)));
            map.insert("warning_details".into(), json!(Warning::details(&self.warnings)));
        }
        summary
    }

    /// The noise model in use, as JSON (null before the warm-up ends).
    pub fn noise_json(&self) -> serde_json::Value {
        match &self.noise {
            Some(n) => json!({
                "force_std_n": <[f64; 3]>::from(n.force_std_n()),
                "torque_std_nm": <[f64; 3]>::from(n.torque_std_n_m()),
            }),
            None => serde_json::Value::Null,
        }
    }
}

fn unreachable_noise() -> NoiseModel {
    // 1 and 1 are valid standard deviations: this cannot fail.
    NoiseModel::isotropic(1.0, 1.0).unwrap_or_else(|_| unreachable_noise())
}

/// The state after a sample: what the live view shows and the ROS 2 node
/// publishes as its running estimate.
#[derive(Clone, Copy)]
pub struct ViewState {
    /// Time of the sample (s since the stream started).
    pub t: f64,
    /// |force - baseline| (N).
    pub force_n: f64,
    /// Whether a contact is open.
    pub in_contact: bool,
    /// The running estimate of the open contact's point (m).
    pub running_point: Option<Point3<f64>>,
    /// Its 1-sigma uncertainty (m).
    pub running_std: Option<Vector3<f64>>,
    /// Its covariance (m²; published by `ftloc ros2`).
    #[cfg_attr(not(feature = "ros2-live"), allow(dead_code))]
    pub running_covariance: Option<Matrix3<f64>>,
    /// Contacts so far.
    pub contacts: u64,
}

impl ViewState {
    fn of(est: &StreamingEstimator, t: f64, force: Vector3<f64>, contacts: u64) -> Self {
        let current = est.current_estimate();
        Self {
            t,
            force_n: (force - est.baseline().force).norm(),
            in_contact: est.in_contact(),
            running_point: current.and_then(|e| e.point()),
            running_std: current.and_then(|e| e.std_m()),
            running_covariance: current.and_then(|e| e.covariance()),
            contacts,
        }
    }
}

fn contact_json(c: &ContactResult, status_bits: u32) -> ContactJson {
    let mut json = ContactJson::from_result(c);
    if status_bits != 0 {
        json.flags.push(format!("device_status_0x{status_bits:08x}"));
    }
    json
}

/// stdout, as JSON lines or as a live view.
pub struct Output {
    format: LiveFormat,
    stdout: std::io::Stdout,
    last_tick: Instant,
    last_contact: Option<String>,
}

impl Output {
    /// stdout in `format`.
    pub fn new(format: LiveFormat) -> Self {
        Self {
            format,
            stdout: std::io::stdout(),
            last_tick: Instant::now(),
            last_contact: None,
        }
    }

    fn write_line(&mut self, line: &str) -> anyhow::Result<()> {
        let mut lock = self.stdout.lock();
        writeln!(lock, "{line}")
            .and_then(|_| lock.flush())
            .map_err(|e| anyhow!(RuntimeFailure(format!("cannot write to stdout: {e}"))))
    }

    /// One finished contact.
    pub fn contact(&mut self, json: &ContactJson, view: &ViewState) -> anyhow::Result<()> {
        match self.format {
            LiveFormat::Jsonl => {
                let line = serde_json::to_string(json)?;
                self.write_line(&line)
            }
            LiveFormat::View => {
                let text = match (json.point, json.std) {
                    (Some(p), Some(s)) => format!(
                        "contact {} at {:.3}-{:.3} s: point ({:.1}, {:.1}, {:.1}) mm ± ({:.2}, {:.2}, {:.2}) mm, \
                         peak {:.2} N, spread {:.1}°",
                        view.contacts,
                        json.t_start,
                        json.t_end,
                        p[0] * 1e3,
                        p[1] * 1e3,
                        p[2] * 1e3,
                        s[0] * 1e3,
                        s[1] * 1e3,
                        s[2] * 1e3,
                        json.peak_force,
                        json.spread_deg
                    ),
                    _ => format!(
                        "contact {} at {:.3}-{:.3} s: not observable (spread {:.1}°), line through ({:.1}, {:.1}, {:.1}) mm",
                        view.contacts,
                        json.t_start,
                        json.t_end,
                        json.spread_deg,
                        json.line.point[0] * 1e3,
                        json.line.point[1] * 1e3,
                        json.line.point[2] * 1e3
                    ),
                };
                self.last_contact = Some(text.clone());
                self.write_line(&format!("\r\x1b[2K{text}"))
            }
        }
    }

    /// The state after a sample (the view redraws at most every 100 ms).
    pub fn tick(&mut self, view: &ViewState) -> anyhow::Result<()> {
        if self.format != LiveFormat::View || self.last_tick.elapsed() < Duration::from_millis(100) {
            return Ok(());
        }
        self.last_tick = Instant::now();
        let state = if view.in_contact { "CONTACT" } else { "quiet  " };
        let estimate = match (view.running_point, view.running_std) {
            (Some(p), Some(s)) => format!(
                "  estimate ({:.1}, {:.1}, {:.1}) mm ±{:.2} mm",
                p.x * 1e3,
                p.y * 1e3,
                p.z * 1e3,
                s.max() * 1e3
            ),
            _ => String::new(),
        };
        let mut lock = self.stdout.lock();
        let _ = write!(
            lock,
            "\r\x1b[2Kt {:>8.2} s  |F| {:>7.3} N  {state}  contacts {}{estimate}",
            view.t, view.force_n, view.contacts
        );
        let _ = lock.flush();
        Ok(())
    }

    /// The last line, `{"summary": ...}`.
    pub fn summary(&mut self, summary: serde_json::Value) -> anyhow::Result<()> {
        let line = serde_json::to_string(&json!({ "summary": summary }))?;
        if self.format == LiveFormat::View {
            self.write_line("\r\x1b[2K")?;
        }
        self.write_line(&line)
    }
}
