//! Contact localisation of a whole wrench log, one sample at a time, with
//! memory flat in the log's length (only the open events are buffered).
//!
//! # Stages, per sample
//! 1. **Checks** ([`SampleCheck`]): non-finite samples and samples whose time
//!    does not increase are skipped and counted; the first of each kind gives
//!    a warning ([`ContactLocator::warnings`]), [`ContactLocator::finish`]
//!    adds the totals. A payload without an orientation on the sample is an
//!    error ([`crate::CoreError::MissingOrientation`]).
//! 2. **Payload** when one is given: its biases, gravity and (with motion
//!    data) inertia removed ([`Compensator`]: from an IMU, the sensor's pose,
//!    or its orientation alone; half the differentiator's window late).
//! 3. **Start-up.** The first `noise_window_secs` (default 0.3 s) are
//!    buffered. From them come the sample rate (median interval) and, when
//!    no noise model is given, the noise ([`find_quiet_window`] on windows
//!    of a third of that; per-axis MAD, so spikes do not inflate it). If even
//!    the quietest window is not stationary (value-to-difference σ ratio
//!    above [`MAX_QUIET_NONSTATIONARITY`]: the log starts inside a contact
//!    or with motion), the noise is taken from first differences instead
//!    ([`estimate_noise_from_differences`]) and a warning says so. The
//!    buffered samples are then replayed through the stages below, so
//!    nothing is lost.
//! 4. **The event layer** ([`Segmenter`], see [`crate::events`]): spikes
//!    removed, optional low-pass ([`LowPass`], second order, primed with the
//!    start-up median), onset and end, two-sided robust baselines, ends at a
//!    settled level (hold or baseline shift), a log that starts in contact.
//!    The detector is given the filtered noise `r Σ`; the estimators the
//!    unfiltered `Σ` (the effective-sample-size correction of
//!    [`crate::preprocess`]).
//! 5. **Differences.** With `use_differences` (default) each sample of an
//!    event becomes `dF = F - b(t)`, `b` its [`BaselineModel`] (the quiet
//!    level before it, after it, or their interpolation).
//! 6. **Split** ([`crate::events::split`]) where the contact point changes;
//!    each part is located and flagged [`ContactFlag::Split`].
//! 7. **Estimate** by the chosen [`Method`]. Model mismatch: the
//!    [`residual_scale`] `s²` (median over the samples of the Mahalanobis
//!    torque residual `dᵢ²` at the estimate, over the χ²(3) median) is about 1
//!    under the noise model whatever a minority of outliers does. `lsq`: if
//!    `s² >` [`MISMATCH_SCALE`] (2), its covariance is multiplied by `s²`.
//!    `robust`: if the consensus rejected more than half of the samples
//!    ([`MAX_CONSENSUS_OUTLIERS`]: an inlier minority is more likely a
//!    mismatch, e.g. unmodelled inertia on a moving wrist, than outliers), it
//!    is recomputed with the noise scaled by `s²` of the least-squares fit.
//!    Both are flagged [`ContactFlag::ModelMismatch`]; the flags' chi-square
//!    stays under the sensor's own noise model.
//! 8. **Baseline uncertainty.** A level's noise `δ ~ N(0, Σ/n_b)` is common
//!    to every `dF` it is subtracted from, so it does not average out. To
//!    first order it moves the point by `δp = J δ`,
//!    `J = -C [Σ ωᵢ κᵢ fᵢ]×ᵀ W B(p̂)` (from the normal equations
//!    `Σ ωᵢ [fᵢ]×ᵀ W rᵢ = 0`, with `C = H⁻¹` the estimate's covariance,
//!    `W = Σr(p̂)⁻¹`, `B(p) = [-[p]×, I]`, and `κᵢ` the level's weight in
//!    `b(tᵢ)`), and `J (Σ/n_b) Jᵀ` of each level is added to the covariance
//!    (every method: the `paper` covariance is the least-squares one plus
//!    the search offset, see [`crate::paper`], and its `J` uses the
//!    least-squares `H⁻¹`, the offset being fixed).
//! 9. **Flags** ([`ContactFlag`]).
//!
//! # Flags: second contact or torsion
//! A single point contact has zero pitch `h = Σ f·m / Σ |f|²` and a
//! reduced chi-square near 1. With `k` = [`FlagThresholds::sigma`]:
//! * chi-square: flagged when `χ²/ν > 1 + k √(2/ν)` (k sigma of the χ²(ν)
//!   law) **and** `χ²/ν >` [`FlagThresholds::min_reduced_chi_square`] (so
//!   a slightly optimistic noise model alone does not flag every long
//!   event);
//! * pitch: flagged when `|h| > k σ_h` **and** `|h| >`
//!   [`FlagThresholds::min_pitch_m`], with the first-order noise of the
//!   pitch from the noise model, `σ_h² = (tr(Σm Sff) + tr(Σf Smm) +
//!   2 tr(Σmf Smf)) / (tr Sff)²` (`S..` the sums of the event's samples).
//!
//! # Memory
//! The event buffers hold one [`Sample`] per sample of the open events (an
//! event in progress, a contact that holds, one waiting for its
//! after-level), up to `max_event_samples` each (default 200 000, 11 MB); a
//! longer event is decimated by 2 (every other sample kept, and from then on
//! every other new one), repeatedly, and flagged [`ContactFlag::Decimated`].
//! The `paper` method, whose search is quadratic in the samples, is given at
//! most [`PAPER_MAX_SAMPLES`] evenly spaced samples (also flagged).
//!
//! # Watching the samples (plots)
//! [`ContactLocator::set_tap`] makes the locator queue every clean sample
//! the event layer sees (after payload compensation, spike removal and the
//! low-pass filter: the wrenches the events and baselines are made of) and
//! every removed spike, as [`Tapped`] items; the caller drains them with
//! [`ContactLocator::take_tapped`] after each push (the queue is not
//! bounded otherwise). [`ContactLocator::earliest_pending_secs`] says how
//! far back a result still to come can start, so that a caller keeping
//! samples for pictures of the events can drop the older ones and stay flat
//! in memory. Off by default: no cost, no allocation.

mod config;
mod fit;
mod fit_thread;
mod flags;
mod warning;

use std::collections::VecDeque;

pub use config::{
    FlagThresholds, LocateConfig, MAX_CONSENSUS_OUTLIERS, MAX_QUIET_NONSTATIONARITY, MISMATCH_SCALE, Method,
    PAPER_MAX_SAMPLES,
};
pub use fit::residual_scale;
pub use flags::pitch_std;
pub use warning::LocatorWarning;

pub use crate::contact::{ContactFlag, ContactFlags, ContactResult};
use crate::error::Result;
use crate::events::{BaselineModel, EndKind, EventId, Notice, Segmenter};
use crate::lsq;
use crate::motion::{Compensator, MotionSource};
use crate::noise::NoiseModel;
use crate::noise_estimate::{estimate_noise_from_differences, find_quiet_window};
use crate::paper;
use crate::preprocess::LowPass;
use crate::robust;
use crate::sample::{Refusal, Sample, SampleCheck, TimedWrench};
use crate::wrench::Wrench;
use fit_thread::{CloseJob, FitThread};

/// Most samples buffered during start-up (caps `noise_window_secs` at high
/// rates).
const MAX_PREFIX_SAMPLES: usize = 1 << 16;

/// The samples of one open event.
#[derive(Debug, Clone)]
pub(crate) struct EventBuffer {
    id: EventId,
    t_start: f64,
    t_end: f64,
    samples: Vec<TimedWrench>,
    /// Keep every `stride`-th new sample (decimation).
    stride: usize,
    /// Samples offered to the buffer (before decimation).
    counter: usize,
    decimated: bool,
    /// Times of the spikes removed while the event was open.
    spike_times: Vec<f64>,
    open_at_start: bool,
}

impl EventBuffer {
    fn new(id: EventId, t_start: f64, open_at_start: bool) -> Self {
        Self {
            id,
            t_start,
            t_end: t_start,
            samples: Vec::new(),
            stride: 1,
            counter: 0,
            decimated: false,
            spike_times: Vec::new(),
            open_at_start,
        }
    }

    fn push(&mut self, sample: &TimedWrench, cap: usize) {
        if self.counter.is_multiple_of(self.stride) {
            self.samples.push(*sample);
        }
        self.counter += 1;
        self.t_end = sample.time_secs;
        if self.samples.len() >= cap {
            let kept = self.samples.len().div_ceil(2);
            for i in 0..kept {
                self.samples[i] = self.samples[2 * i];
            }
            self.samples.truncate(kept);
            self.stride *= 2;
            self.decimated = true;
        }
    }

    /// Drops the samples after `t` (`strictly_after`) or from `t` on.
    fn truncate_after(&mut self, t: f64, strictly_after: bool) {
        while let Some(last) = self.samples.last() {
            let drop = if strictly_after {
                last.time_secs > t
            } else {
                last.time_secs >= t
            };
            if !drop {
                break;
            }
            self.samples.pop();
            self.counter = self.counter.saturating_sub(self.stride);
        }
    }
}

/// What the tap of [`ContactLocator::set_tap`] saw (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tapped {
    /// A clean sample as the event layer sees it (compensated, spikes
    /// removed, filtered), in time order.
    Clean(TimedWrench),
    /// A spike the event layer removed (its raw wrench).
    Spike(TimedWrench),
}

/// Streaming contact localiser: push samples in time order; results come
/// out when events close (module docs).
#[derive(Debug)]
pub struct ContactLocator {
    config: LocateConfig,
    noise: Option<NoiseModel>,
    check: SampleCheck,
    prefix: Vec<Sample>,
    started: bool,
    compensator: Option<Compensator>,
    segmenter: Option<Segmenter>,
    events: Vec<EventBuffer>,
    ready: VecDeque<ContactResult>,
    warnings: Vec<LocatorWarning>,
    /// Time intervals of saturated raw samples, oldest first.
    saturated: VecDeque<(f64, f64)>,
    last_was_saturated: bool,
    rate_hz: Option<f64>,
    /// The tap's queue, `None` when off.
    tap: Option<Vec<Tapped>>,
    /// The fits of closed events, when they run on a thread of their own.
    fits: Option<FitThread>,
}

impl ContactLocator {
    /// A locator with these settings.
    ///
    /// # Errors
    /// Invalid settings.
    pub fn new(config: LocateConfig) -> Result<Self> {
        config.validate()?;
        if let Some(noise) = config.noise {
            // Validate the estimator settings up front.
            estimator_check(config.method, noise)?;
        }
        Ok(Self {
            config,
            noise: config.noise,
            check: SampleCheck::new(),
            prefix: Vec::new(),
            started: false,
            compensator: match config.payload {
                Some(p) => Some(Compensator::new(p, config.motion)?),
                None => None,
            },
            segmenter: None,
            events: Vec::new(),
            ready: VecDeque::new(),
            warnings: Vec::new(),
            saturated: VecDeque::new(),
            last_was_saturated: false,
            rate_hz: None,
            tap: None,
            fits: None,
        })
    }

    /// From now on fits closed events on a thread of their own instead of
    /// the caller's. Detection then goes on while an event is located, and
    /// a result comes out of a later [`Self::push`] than the one that
    /// closed its event: in the same order, with the same numbers;
    /// [`Self::finish`] waits for them all. For a whole log read as fast as
    /// it can be (`ftloc locate`); a live stream that wants each result at
    /// once does not call it. An estimator error comes out of the `push` or
    /// `finish` that collects it.
    ///
    /// # Errors
    /// When the operating system cannot start a thread (the fits then stay
    /// on the caller's thread).
    pub fn fit_in_background(&mut self) -> std::io::Result<()> {
        if self.fits.is_none() {
            self.fits = Some(FitThread::spawn(self.config)?);
        }
        Ok(())
    }

    /// Moves the finished background fits into the queue of results
    /// (`wait`: all of them, blocking until they are done).
    fn collect_fits(&mut self, wait: bool) -> Result<()> {
        let Some(fits) = &mut self.fits else {
            return Ok(());
        };
        while let Some(results) = fits.next_done(wait) {
            self.ready.extend(results?);
        }
        Ok(())
    }

    /// Turns the tap on or off (module docs, "Watching the samples"):
    /// while on, every clean sample and removed spike is queued for
    /// [`Self::take_tapped`].
    pub fn set_tap(&mut self, on: bool) {
        self.tap = on.then(Vec::new);
    }

    /// The samples and spikes the tap queued since the last call, oldest
    /// first (nothing when the tap is off).
    pub fn take_tapped(&mut self) -> impl Iterator<Item = Tapped> + '_ {
        self.tap.iter_mut().flat_map(|queue| queue.drain(..))
    }

    /// The earliest time (s) a result still to come can start: the oldest
    /// open or waiting event's onset, the oldest clean sample a new event
    /// could reach back to, a queued result's onset. `None` before start-up
    /// (nothing can be ruled out yet); infinite when no event can come (no
    /// noise model).
    pub fn earliest_pending_secs(&self) -> Option<f64> {
        if !self.started {
            return None;
        }
        let Some(seg) = &self.segmenter else {
            return Some(f64::INFINITY);
        };
        let ring = seg.recent(usize::MAX).next().map_or(f64::INFINITY, |s| s.time_secs);
        let open = self.events.iter().map(|e| e.t_start).fold(ring, f64::min);
        let fitting = self
            .fits
            .as_ref()
            .map_or(open, |f| f.earliest_secs().fold(open, f64::min));
        Some(self.ready.iter().map(|r| r.t_start).fold(fitting, f64::min))
    }

    /// The settings.
    pub fn config(&self) -> &LocateConfig {
        &self.config
    }

    /// The noise model of one unfiltered sample: given, or estimated once the
    /// start-up window is complete.
    pub fn noise(&self) -> Option<&NoiseModel> {
        self.noise.as_ref()
    }

    /// The sample rate (Hz) estimated during start-up.
    pub fn rate_hz(&self) -> Option<f64> {
        self.rate_hz
    }

    /// Warnings so far (skipped samples, start-up fallbacks, unlocalised
    /// events).
    pub fn warnings(&self) -> &[LocatorWarning] {
        &self.warnings
    }

    /// Samples skipped as non-finite, and as not later than their
    /// predecessor.
    pub fn skipped(&self) -> (usize, usize) {
        (self.check.non_finite() as usize, self.check.not_later() as usize)
    }

    /// Spikes removed so far (over the whole log, inside events or not).
    pub fn spikes(&self) -> u64 {
        self.segmenter.as_ref().map_or(0, Segmenter::spikes)
    }

    /// Takes the next finished result that [`Self::push`] or
    /// [`Self::finish`] has not returned yet (several events can close at
    /// once). Call it after `finish` until it gives `None`.
    pub fn pop_ready(&mut self) -> Option<ContactResult> {
        self.ready.pop_front()
    }

    /// Feeds one sample (in time order). Returns a result when an event
    /// closes (the oldest one not returned yet: [`Self::feed`] then
    /// [`Self::pop_ready`]).
    ///
    /// # Errors
    /// [`crate::CoreError::MissingOrientation`] when a payload is configured and the
    /// sample has no orientation; estimator errors.
    pub fn push(&mut self, sample: &Sample) -> Result<Option<ContactResult>> {
        self.feed(sample)?;
        Ok(self.ready.pop_front())
    }

    /// Feeds one sample (in time order), as [`Self::push`] does, but leaves
    /// the results in the queue of [`Self::pop_ready`]: `true` when one is
    /// waiting there. For loops at the sample rate: a result is large (some
    /// 900 bytes), and `push` returns one, or its absence, for every sample.
    ///
    /// # Errors
    /// As [`Self::push`].
    pub fn feed(&mut self, sample: &Sample) -> Result<bool> {
        match self.check.check(sample) {
            Ok(()) => {}
            Err(Refusal::NonFinite) => {
                if self.check.non_finite() == 1 {
                    self.warnings.push(LocatorWarning::NonFinite {
                        time_secs: sample.time_secs,
                    });
                }
                return Ok(!self.ready.is_empty());
            }
            Err(Refusal::NotLater) => {
                if self.check.not_later() == 1 {
                    self.warnings.push(LocatorWarning::NotLater {
                        time_secs: sample.time_secs,
                        previous_secs: self.check.last_time_secs(),
                    });
                }
                return Ok(!self.ready.is_empty());
            }
        }
        self.note_saturation(sample);
        match self.compensator.as_mut() {
            Some(c) => {
                c.push(sample)?;
                while let Some(s) = self.compensator.as_mut().and_then(Compensator::pop) {
                    self.compensated(&s)?;
                }
            }
            None => self.compensated(sample)?,
        }
        self.collect_fits(false)?;
        Ok(!self.ready.is_empty())
    }

    /// Start-up buffering, then the event layer, for a sample whose payload
    /// wrench was removed.
    fn compensated(&mut self, s: &Sample) -> Result<()> {
        if self.started {
            self.process(s)?;
        } else {
            self.prefix.push(*s);
            let t0 = self.prefix[0].time_secs;
            if s.time_secs - t0 >= self.config.noise_window_secs || self.prefix.len() >= MAX_PREFIX_SAMPLES {
                self.start()?;
            }
        }
        Ok(())
    }

    /// The motion input the payload compensation found (`None` without a
    /// payload or before the first sample).
    pub fn motion_source(&self) -> Option<MotionSource> {
        self.compensator.as_ref().and_then(Compensator::source)
    }

    /// Ends the log: starts up on a short log, closes the open events
    /// (flagged [`ContactFlag::OpenAtEnd`] when still in contact) and adds
    /// the skipped-sample totals to the warnings. Returns the first result
    /// not yet returned; drain the rest with [`Self::pop_ready`].
    ///
    /// # Errors
    /// Estimator errors.
    pub fn finish(&mut self) -> Result<Option<ContactResult>> {
        while let Some(s) = self.compensator.as_mut().and_then(Compensator::flush_next) {
            self.compensated(&s)?;
        }
        if !self.started {
            self.start()?;
        }
        if self.segmenter.is_some() {
            loop {
                let clean = self.segmenter.as_mut().and_then(Segmenter::finish_next);
                if let (Some(s), Some(tap)) = (clean, &mut self.tap) {
                    tap.push(Tapped::Clean(s));
                }
                let more = clean.is_some();
                self.drain()?;
                if !more {
                    break;
                }
            }
        }
        self.collect_fits(true)?;
        let (non_finite, not_later) = self.skipped();
        if non_finite > 0 {
            self.warnings.push(LocatorWarning::NonFiniteTotal { count: non_finite });
        }
        if not_later > 0 {
            self.warnings.push(LocatorWarning::NotLaterTotal { count: not_later });
        }
        Ok(self.ready.pop_front())
    }

    fn note_saturation(&mut self, sample: &Sample) {
        let Some(limit) = &self.config.saturation else {
            return;
        };
        let v = sample.wrench.to_vector();
        let l = limit.to_vector();
        let saturated = (0..6).any(|i| v[i].abs() >= 0.99 * l[i]);
        if saturated {
            let t = sample.time_secs;
            match self.saturated.back_mut() {
                Some(last) if self.last_was_saturated => last.1 = t,
                _ => self.saturated.push_back((t, t)),
            }
        }
        self.last_was_saturated = saturated;
    }

    /// Start-up: rate, noise, filter and segmenter from the buffered
    /// prefix, then the prefix replayed.
    fn start(&mut self) -> Result<()> {
        self.started = true;
        let prefix = std::mem::take(&mut self.prefix);
        if prefix.len() >= 2 {
            let mut dts: Vec<f64> = prefix.windows(2).map(|w| w[1].time_secs - w[0].time_secs).collect();
            dts.sort_by(f64::total_cmp);
            let dt = dts[dts.len() / 2];
            if dt > 0.0 {
                self.rate_hz = Some(1.0 / dt);
            }
        }
        if self.noise.is_none() {
            self.noise = self.estimate_noise(&prefix);
            if let Some(noise) = self.noise {
                estimator_check(self.config.method, noise)?;
            }
        }
        let Some(noise) = self.noise else {
            return Ok(());
        };
        let mut lowpass = None;
        if let Some(hz) = self.config.lowpass_hz {
            match self.rate_hz {
                Some(rate) => {
                    let mut lp = LowPass::second_order(hz, rate)?;
                    // Start from the start-up window's per-axis median, not
                    // from the first (noisy) sample.
                    if let Some(level) = median_wrench(&prefix) {
                        lp.prime(&level);
                    }
                    lowpass = Some(lp);
                }
                None => self.warnings.push(LocatorWarning::LowpassWithoutRate),
            }
        }
        self.segmenter = Some(Segmenter::new(self.config.events, noise, lowpass, self.rate_hz)?);
        for s in &prefix {
            self.process(s)?;
        }
        Ok(())
    }

    fn estimate_noise(&mut self, prefix: &[Sample]) -> Option<NoiseModel> {
        match find_quiet_window(prefix, self.config.noise_window_secs / 3.0) {
            Ok(q) if q.nonstationarity <= MAX_QUIET_NONSTATIONARITY || q.nonstationarity.is_nan() => Some(q.noise),
            Ok(q) => {
                let wrenches: Vec<Wrench> = prefix.iter().map(|s| s.wrench).collect();
                let noise = estimate_noise_from_differences(&wrenches).unwrap_or(q.noise);
                self.warnings.push(LocatorWarning::StartsInContact {
                    window_secs: self.config.noise_window_secs,
                    ratio: q.nonstationarity,
                });
                Some(noise)
            }
            Err(e) => {
                if !prefix.is_empty() {
                    self.warnings.push(LocatorWarning::NoNoiseLevel {
                        window_secs: self.config.noise_window_secs,
                        samples: prefix.len(),
                        reason: e.to_string(),
                    });
                }
                None
            }
        }
    }

    fn process(&mut self, sample: &Sample) -> Result<()> {
        if let Some(seg) = &mut self.segmenter {
            let clean = seg.push(sample);
            if let (Some(s), Some(tap)) = (clean, &mut self.tap) {
                tap.push(Tapped::Clean(s));
            }
            self.drain()?;
        }
        Ok(())
    }

    fn buffer(&mut self, id: EventId) -> Option<&mut EventBuffer> {
        self.events.iter_mut().find(|e| e.id == id)
    }

    /// Applies the segmenter's notices (see [`Segmenter`]: the protocol).
    fn drain(&mut self) -> Result<()> {
        let cap = self.config.max_event_samples;
        loop {
            let Some(notice) = self.segmenter.as_mut().and_then(Segmenter::pop_notice) else {
                return Ok(());
            };
            match notice {
                Notice::Opened {
                    id,
                    t_start,
                    lookback,
                    taken_from,
                    open_at_start,
                } => {
                    if let Some(from) = taken_from
                        && let Some(b) = self.buffer(from)
                    {
                        b.truncate_after(t_start, false);
                    }
                    let mut buffer = EventBuffer::new(id, t_start, open_at_start);
                    let seg = self.segmenter.as_ref().expect("notices come from the segmenter");
                    for s in seg.recent(lookback) {
                        buffer.push(s, cap);
                    }
                    self.events.push(buffer);
                }
                Notice::Sample { id, sample, .. } => {
                    if let Some(b) = self.buffer(id) {
                        b.push(&sample, cap);
                    }
                }
                Notice::Spike { owner, sample } => {
                    if let Some(tap) = &mut self.tap {
                        tap.push(Tapped::Spike(sample));
                    }
                    if let Some(b) = owner.and_then(|id| self.buffer(id)) {
                        b.spike_times.push(sample.time_secs);
                    }
                }
                Notice::Merged { from, into } => {
                    if let Some(i) = self.events.iter().position(|e| e.id == from) {
                        let part = self.events.swap_remove(i);
                        if let Some(b) = self.buffer(into) {
                            for s in &part.samples {
                                b.push(s, cap);
                            }
                            b.spike_times.extend_from_slice(&part.spike_times);
                            b.decimated |= part.decimated;
                        }
                    }
                }
                Notice::Held { .. } => {}
                Notice::Ended { id, t_end, .. } => {
                    if let Some(b) = self.buffer(id) {
                        b.truncate_after(t_end, true);
                        b.t_end = t_end;
                    }
                }
                Notice::Closed {
                    id,
                    kind,
                    open_at_start,
                    ..
                } => {
                    let baseline = self
                        .segmenter
                        .as_ref()
                        .and_then(|seg| seg.closed_baseline(id))
                        .unwrap_or_default();
                    if let Some(i) = self.events.iter().position(|e| e.id == id) {
                        let buffer = self.events.swap_remove(i);
                        self.close(buffer, baseline, kind, open_at_start)?;
                    }
                }
            }
        }
    }

    /// Fits a closed event (split where its point changes) and queues the
    /// results, or sends it to the fit thread.
    fn close(
        &mut self,
        buffer: EventBuffer,
        baseline: BaselineModel,
        kind: EndKind,
        open_at_start: bool,
    ) -> Result<()> {
        let Some(noise) = self.noise else {
            return Ok(());
        };
        let n = buffer.samples.len();
        if n < 2 {
            self.warnings.push(LocatorWarning::TooFewSamples {
                t_start_secs: buffer.t_start,
                samples: n,
            });
            return Ok(());
        }
        let saturated = self.saturated_between(buffer.t_start, buffer.t_end);
        // Saturation intervals before every open event can go.
        let oldest_open = self.events.iter().map(|e| e.t_start).fold(buffer.t_end, f64::min);
        while self.saturated.front().is_some_and(|(_, b)| *b < oldest_open) {
            self.saturated.pop_front();
        }
        let job = CloseJob {
            buffer,
            baseline,
            kind,
            open_at_start,
            noise,
            saturated,
        };
        let job = match &mut self.fits {
            Some(fits) => match fits.send(job) {
                None => return Ok(()),
                // The thread is gone: fit here.
                Some(job) => job,
            },
            None => job,
        };
        self.ready.extend(job.run(&self.config)?);
        Ok(())
    }

    fn saturated_between(&self, a: f64, b: f64) -> bool {
        self.saturated.iter().any(|(s, e)| *e >= a && *s <= b)
    }
}

/// Per-axis median of the samples' wrenches.
fn median_wrench(samples: &[Sample]) -> Option<Wrench> {
    if samples.is_empty() {
        return None;
    }
    let mut values: Vec<f64> = Vec::with_capacity(samples.len());
    let mut out = nalgebra::Vector6::zeros();
    for axis in 0..6 {
        values.clear();
        values.extend(samples.iter().map(|s| s.wrench.to_vector()[axis]));
        values.sort_by(f64::total_cmp);
        out[axis] = values[values.len() / 2];
    }
    Some(Wrench::from_vector(&out))
}

/// Validates the estimator settings a noise model gives.
fn estimator_check(method: Method, noise: NoiseModel) -> Result<()> {
    match method {
        Method::Lsq => lsq::LsqConfig::new(noise).validate(),
        Method::Robust => robust::RobustConfig::new(noise).validate(),
        Method::Paper => paper::PaperConfig::new(noise).validate(),
    }
}

/// Runs a [`ContactLocator`] over a whole slice of samples.
///
/// # Errors
/// As [`ContactLocator::new`] and [`ContactLocator::push`].
pub fn locate_all(samples: &[Sample], config: &LocateConfig) -> Result<Vec<ContactResult>> {
    Ok(locate_all_with_warnings(samples, config)?.0)
}

/// [`locate_all`] with the locator's warnings.
///
/// # Errors
/// As [`locate_all`].
pub fn locate_all_with_warnings(
    samples: &[Sample],
    config: &LocateConfig,
) -> Result<(Vec<ContactResult>, Vec<LocatorWarning>)> {
    let mut locator = ContactLocator::new(*config)?;
    let mut out = Vec::new();
    for s in samples {
        out.extend(locator.push(s)?);
    }
    out.extend(locator.finish()?);
    while let Some(r) = locator.pop_ready() {
        out.push(r);
    }
    out.sort_by(|a, b| a.t_start.total_cmp(&b.t_start));
    Ok((out, locator.warnings().to_vec()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::CoreError;
    use crate::test_support::refused;

    #[test]
    fn method_names_round_trip() {
        for m in Method::ALL {
            assert_eq!(m.as_str().parse::<Method>().unwrap(), m);
            assert_eq!(m.to_string(), m.as_str());
        }
        assert!("ransac".parse::<Method>().is_err());
        assert_eq!(Method::default(), Method::Robust);
    }

    #[test]
    fn bad_settings_are_rejected() {
        let c = LocateConfig {
            noise_window_secs: 0.0,
            ..LocateConfig::default()
        };
        assert_eq!(refused(ContactLocator::new(c)), "noise_window_secs");
        let c = LocateConfig {
            lowpass_hz: Some(f64::NAN),
            ..LocateConfig::default()
        };
        assert_eq!(refused(c.validate()), "lowpass_hz");
    }

    #[test]
    fn an_empty_or_tiny_log_gives_no_contact_and_no_error() {
        let mut loc = ContactLocator::new(LocateConfig::default()).unwrap();
        assert_eq!(loc.finish().unwrap(), None);
        assert!(loc.warnings().is_empty());
        let mut loc = ContactLocator::new(LocateConfig::default()).unwrap();
        for i in 0..3 {
            assert_eq!(
                loc.push(&Sample::new(i as f64 * 1e-3, Wrench::default())).unwrap(),
                None
            );
        }
        assert_eq!(loc.finish().unwrap(), None);
        assert_eq!(loc.warnings().len(), 1);
    }

    /// A log with one press (force along a turning direction about a fixed
    /// point) in deterministic pseudo-noise, and a spike.
    fn press_log() -> Vec<Sample> {
        let point = nalgebra::Vector3::new(0.01, -0.02, 0.15);
        let mut rng = ftloc_seeded::SplitMix64::new(12345);
        let mut noise = move || 0.01 * rng.symmetric();
        (0..3000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                let load = if (1.0..1.6).contains(&t) {
                    (std::f64::consts::PI * (t - 1.0) / 0.6).sin() * 8.0
                } else {
                    0.0
                };
                let angle = 3.0 * t;
                let f = nalgebra::Vector3::new(0.3 * angle.cos(), 0.3 * angle.sin(), -1.0).normalize() * load;
                let m = point.cross(&f);
                let mut v = nalgebra::Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
                for k in 0..6 {
                    v[k] += noise() * if k < 3 { 1.0 } else { 0.01 };
                }
                if i == 2500 {
                    v[0] += 5.0;
                }
                Sample::new(t, Wrench::from_vector(&v))
            })
            .collect()
    }

    #[test]
    fn the_tap_sees_every_sample_and_the_pending_time_bounds_every_result() {
        let samples = press_log();
        let mut loc = ContactLocator::new(LocateConfig::default()).unwrap();
        loc.set_tap(true);
        let (mut clean, mut spikes, mut last) = (0, 0, f64::NEG_INFINITY);
        let mut earliest: Vec<f64> = Vec::new();
        let mut results = Vec::new();
        let mut watch = |loc: &mut ContactLocator, earliest: &mut Vec<f64>| {
            for item in loc.take_tapped() {
                match item {
                    Tapped::Clean(s) => {
                        assert!(s.time_secs > last, "clean samples come in time order");
                        last = s.time_secs;
                        clean += 1;
                    }
                    Tapped::Spike(_) => spikes += 1,
                }
            }
            earliest.extend(loc.earliest_pending_secs());
        };
        for s in &samples {
            let before = earliest.last().copied().unwrap_or(f64::NEG_INFINITY);
            if let Some(r) = loc.push(s).unwrap() {
                // Every result starts no earlier than the bound given before it came.
                assert!(r.t_start >= before, "{} < {before}", r.t_start);
                results.push(r);
            }
            watch(&mut loc, &mut earliest);
        }
        results.extend(loc.finish().unwrap());
        results.extend(std::iter::from_fn(|| loc.pop_ready()));
        watch(&mut loc, &mut earliest);
        assert_eq!(results.len(), 1, "{results:?}");
        assert_eq!(spikes, 1);
        assert_eq!(clean + spikes, samples.len());
        // Off: nothing is queued.
        let mut off = ContactLocator::new(LocateConfig::default()).unwrap();
        for s in &samples[..500] {
            off.push(s).unwrap();
        }
        assert_eq!(off.take_tapped().count(), 0);
    }

    /// Every result of `samples`, with the fits in the background or not.
    fn all_results(samples: &[Sample], config: LocateConfig, background: bool) -> Vec<ContactResult> {
        let mut loc = ContactLocator::new(config).unwrap();
        if background {
            loc.fit_in_background().unwrap();
        }
        let mut results = Vec::new();
        for s in samples {
            let before = loc.earliest_pending_secs().unwrap_or(f64::NEG_INFINITY);
            if let Some(r) = loc.push(s).unwrap() {
                // In flight or not, the pending bound holds.
                assert!(r.t_start >= before, "{} < {before}", r.t_start);
                results.push(r);
            }
        }
        results.extend(loc.finish().unwrap());
        results.extend(std::iter::from_fn(|| loc.pop_ready()));
        results
    }

    #[test]
    fn fits_in_the_background_give_the_same_results_in_the_same_order() {
        // Four presses, 3 s apart.
        let one = press_log();
        let samples: Vec<Sample> = (0..4)
            .flat_map(|k| {
                one.iter().map(move |s| {
                    let mut s = *s;
                    s.time_secs += 3.0 * k as f64;
                    s
                })
            })
            .collect();
        for method in [Method::Lsq, Method::Robust, Method::Paper] {
            let config = LocateConfig {
                method,
                ..LocateConfig::default()
            };
            let here = all_results(&samples, config, false);
            let there = all_results(&samples, config, true);
            assert_eq!(here.len(), 4, "{method:?}: {here:?}");
            assert_eq!(here, there, "{method:?}");
        }
    }

    #[test]
    fn a_payload_needs_orientations() {
        let c = LocateConfig {
            payload: Some(crate::payload::Payload::default()),
            ..LocateConfig::default()
        };
        let mut loc = ContactLocator::new(c).unwrap();
        assert!(matches!(
            loc.push(&Sample::new(0.0, Wrench::default())),
            Err(CoreError::MissingOrientation { .. })
        ));
    }
}
