//! The streaming estimator: contact onset, a running contact-point estimate
//! with covariance while the contact lasts, and the final answer when it
//! closes, one sample at a time, for a robot controller's loop.
//!
//! # Contract
//! [`StreamingEstimator::new`] validates the [`StreamingConfig`] and
//! allocates everything once (the event layer's buffers).
//! [`StreamingEstimator::update`] then never allocates, locks or panics, and
//! costs O(1) per sample, except on the samples that open or close an event
//! (bounded by the buffers' capacities: the onset's look-back, the robust
//! quiet level) and on the samples where it re-solves (a fixed 3×3 problem,
//! every [`StreamingConfig::solve_every`] samples).
//!
//! # Method
//! * Events come from the same event layer as whole logs
//!   ([`Segmenter`], see [`crate::events`]): spikes removed (a delay of up
//!   to 3 samples: a [`Status`] is about the sample that left the spike
//!   filter), onset and end, two-sided robust baselines, ends at a settled
//!   level (a contact that holds, or a baseline that moved), a stream that
//!   starts in contact.
//! * From the onset on, every sample `w` of the event contributes
//!   `u = w - r` (`r` its pre-contact level) with its time to running
//!   [`TimedMoments`]. With a forgetting factor `λ < 1` the sums are scaled
//!   by `λ` per sample, an exponential window of `1/(1 - λ)` samples that
//!   follows a slowly moving contact.
//! * Every `solve_every` samples [`lsq::solve`] turns the moments into an
//!   [`Estimate`] (point, covariance with the pre-contact level's share,
//!   observability): O(1), whatever the number of samples. [`Status`]
//!   carries the latest one, so a controller can act before the contact
//!   ends. With [`StreamingConfig::warm_start`] (the default) these running
//!   re-solves are [`lsq::solve_warm`]: GLS weighted first at the previous
//!   running point, since the moments change little between re-solves,
//!   usually one pass; the onset's and the final solve are full.
//! * When the event layer closes an event (its after-level known, or at
//!   once for a baseline shift), the moments are re-based on its
//!   [`BaselineModel`] (`d = w - b(t)`, exact for the interpolated level:
//!   [`TimedMoments::rebased`]) and solved; the covariance gets each level's
//!   share ([`lsq::baseline_covariance`]) and, when the residuals are far
//!   above the noise (reduced chi-square above
//!   [`crate::pipeline::MISMATCH_SCALE`]), is scaled by the reduced
//!   chi-square (flagged model mismatch). The result is a
//!   [`ContactResult`], the same type [`crate::pipeline::ContactLocator`]
//!   gives; [`Status::Closed`] says how many closed, and
//!   [`StreamingEstimator::finished`] holds them until the next update.
//!   With `λ = 1` the final answer is [`lsq::estimate`] of the event's
//!   samples minus their baseline (up to rounding; tested).
//!
//! # Limits
//! Splitting an event where its contact point changes needs the event's
//! samples ([`crate::events::split`]); the streaming estimator keeps only
//! moments and does not split (a merged or sliding contact shows as a model
//! mismatch instead).
//!
//! # References
//! * Y. Karayiannidis, C. Smith, F. Vina, D. Kragic, "Online contact point
//!   estimation for uncalibrated tool use", ICRA 2014 (recursive estimation
//!   with forgetting).
//! * L. Ljung, T. Söderström, *Theory and Practice of Recursive
//!   Identification*, MIT Press, 1983 (exponential forgetting).

use nalgebra::{Matrix3, Point3, Vector3};

use crate::contact::{ContactFlag, ContactFlags, ContactResult};
use crate::error::{CoreError, Result};
use crate::estimate::Estimate;
use crate::events::{BaselineModel, EndKind, EventConfig, EventId, Notice, Segmenter};
use crate::lsq::{self, LsqConfig};
use crate::moments::{TimedMoments, WrenchMoments};
use crate::motion::{Compensator, MotionConfig};
use crate::noise::NoiseModel;
use crate::payload::Payload;
use crate::pipeline::MISMATCH_SCALE;
use crate::pipeline::pitch_std;
use crate::sample::{Sample, SampleCheck, TimedWrench};
use crate::wrench::Wrench;

/// Warm-started running re-solves stop their GLS passes once a pass moves the
/// point by less than this many standard deviations ([`lsq::solve_warm`]).
const WARM_STEP_TOLERANCE_SIGMA: f64 = 0.01;

/// Events open at once: one in progress, one holding, one waiting for its
/// after-level.
const SLOTS: usize = 3;

/// Most contacts that close on one update.
pub const MAX_FINISHED: usize = 4;

/// Settings of the [`StreamingEstimator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamingConfig {
    /// The least-squares settings, including the noise model of one sample.
    pub lsq: LsqConfig,
    /// Contact event detection and segmentation.
    pub events: EventConfig,
    /// Exponential forgetting factor `λ` in `(0, 1]` per sample; 1 keeps
    /// every sample of the event (a fixed contact), `1 - 1/N` follows a
    /// contact that moves over about `N` samples.
    pub forgetting_factor: f64,
    /// Re-solve the running estimate every this many samples in contact
    /// (≥ 1). The final estimate of an event is always solved.
    pub solve_every: usize,
    /// Running re-solves (not the onset's or the final one) warm-start the
    /// GLS weighting from the previous running point instead of
    /// [`lsq::solve`]'s OLS start; their passes stop once one moves the point
    /// by less than 0.01 standard deviation ([`lsq::solve_warm`]), usually
    /// after one pass instead of three. The running point then differs from
    /// the full solve's by a small fraction of its standard deviation
    /// (tested). The onset's and the final estimate are always full solves.
    pub warm_start: bool,
    /// The stream's sample rate (Hz) when known; otherwise it is measured
    /// from the first 16 samples.
    pub rate_hz: Option<f64>,
    /// The tool's payload: with it, its biases, gravity and inertia are
    /// removed from each sample first, from the samples' IMU, pose or
    /// orientation ([`Compensator`]).
    pub payload: Option<Payload>,
    /// How the compensation differentiates the motion: centred by default,
    /// which delays each sample by half a window (25 ms for the gyro, 15 ms
    /// for a pose), well inside the 0.2 s wait for a contact's after-level.
    /// A causal differentiator (no delay) lags a changing acceleration and
    /// leaves a residual wrench that the event layer takes for contacts: on
    /// `ftloc simulate moving-contacts --seed 1` (13 contacts) it gave 39
    /// events, centred 13, as `locate` (measured with `ftloc live --replay
    /// ... --payload`).
    pub motion: MotionConfig,
}

impl StreamingConfig {
    /// Defaults for a noise model: the default least squares and event
    /// layer (but a 0.2 s wait for the after-level, so that a contact comes
    /// out 0.2 s after it ends), no forgetting, a (warm-started) solve every
    /// 16 samples (see `benches/RESULTS.md` "Live and streaming").
    pub fn new(noise: NoiseModel) -> Self {
        Self {
            lsq: LsqConfig::new(noise),
            events: EventConfig {
                post_baseline_secs: 0.2,
                ..EventConfig::default()
            },
            forgetting_factor: 1.0,
            solve_every: 16,
            warm_start: true,
            rate_hz: None,
            payload: None,
            motion: MotionConfig {
                causal: false,
                ..MotionConfig::default()
            },
        }
    }

    /// This configuration with a payload to remove.
    pub fn with_payload(mut self, payload: Payload) -> Self {
        self.payload = Some(payload);
        self
    }

    /// This configuration with warm-started running re-solves on or off.
    pub fn with_warm_start(mut self, warm_start: bool) -> Self {
        self.warm_start = warm_start;
        self
    }

    /// This configuration with a known sample rate (Hz).
    pub fn with_rate_hz(mut self, rate_hz: f64) -> Self {
        self.rate_hz = Some(rate_hz);
        self
    }

    /// The noise model of one sample.
    pub fn noise(&self) -> &NoiseModel {
        &self.lsq.noise
    }

    /// This configuration with another forgetting factor.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] unless `0 < λ ≤ 1`.
    pub fn with_forgetting_factor(mut self, forgetting_factor: f64) -> Result<Self> {
        self.forgetting_factor = forgetting_factor;
        self.validate()?;
        Ok(self)
    }

    /// This configuration with another solve period.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] when `solve_every` is 0.
    pub fn with_solve_every(mut self, solve_every: usize) -> Result<Self> {
        self.solve_every = solve_every;
        self.validate()?;
        Ok(self)
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        self.lsq.validate()?;
        self.events.validate()?;
        self.motion.validate()?;
        if let Some(p) = &self.payload {
            p.validate()?;
        }
        if !(self.forgetting_factor > 0.0 && self.forgetting_factor <= 1.0) {
            return Err(CoreError::InvalidConfig {
                name: "forgetting_factor",
                value: self.forgetting_factor.to_string(),
                reason: "must be in (0, 1]",
            });
        }
        if self.solve_every == 0 {
            return Err(CoreError::InvalidConfig {
                name: "solve_every",
                value: "0".into(),
                reason: "must be >= 1",
            });
        }
        if let Some(r) = self.rate_hz
            && !(r.is_finite() && r > 0.0)
        {
            return Err(CoreError::InvalidConfig {
                name: "rate_hz",
                value: r.to_string(),
                reason: "must be finite and > 0",
            });
        }
        Ok(())
    }
}

/// What one [`StreamingEstimator::update`] call found. Small and `Copy`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Status {
    /// No contact.
    Quiet,
    /// A contact was confirmed with this sample (its samples since the
    /// refined onset are already in the estimate).
    Onset {
        /// Refined onset time (s).
        t_start: f64,
        /// The estimate from the samples so far, if it could be solved.
        estimate: Option<Estimate>,
    },
    /// Inside a contact.
    InContact {
        /// Samples of the event so far.
        samples: usize,
        /// The latest running estimate (solved at most `solve_every - 1`
        /// samples ago), if any.
        estimate: Option<Estimate>,
        /// Whether `estimate` was solved on this very sample.
        fresh: bool,
    },
    /// `count` contacts closed with this update (they are in
    /// [`StreamingEstimator::finished`]); a contact may be in progress too
    /// ([`StreamingEstimator::in_contact`]).
    Closed {
        /// How many.
        count: usize,
    },
}

impl Status {
    /// The running estimate this status carries, if any.
    pub fn estimate(&self) -> Option<&Estimate> {
        match self {
            Status::Onset { estimate, .. } | Status::InContact { estimate, .. } => estimate.as_ref(),
            _ => None,
        }
    }
}

/// The running state of one open event.
#[derive(Debug, Clone, Copy)]
struct Slot {
    id: EventId,
    t_start: f64,
    t_end: f64,
    /// Time of the newest sample given to it.
    t_last: f64,
    reference: Wrench,
    /// Effective samples of its pre-contact level (running covariance).
    reference_samples: f64,
    sums: TimedMoments,
    /// The samples of its hold (press and hold), kept apart until the event
    /// closes: a hold that turns out to be a baseline is dropped.
    hold: Option<TimedMoments>,
    peak_n: f64,
    spikes: u64,
    /// Times of its latest spikes (to leave out those after its end).
    recent_spikes: [f64; 8],
    open_at_start: bool,
}

/// The online estimator (see the module docs).
#[derive(Debug, Clone)]
pub struct StreamingEstimator {
    config: StreamingConfig,
    check: SampleCheck,
    compensator: Option<Compensator>,
    uncompensated: u64,
    segmenter: Segmenter,
    slots: [Option<Slot>; SLOTS],
    active: Option<EventId>,
    since_solve: usize,
    current: Option<Estimate>,
    finished: [Option<ContactResult>; MAX_FINISHED],
    finished_len: usize,
    last_contact: Option<ContactResult>,
    contacts: u64,
}

impl StreamingEstimator {
    /// An estimator with all its state allocated.
    ///
    /// # Errors
    /// Invalid settings ([`StreamingConfig::validate`]) or a noise model the
    /// detector cannot whiten.
    pub fn new(config: StreamingConfig) -> Result<Self> {
        config.validate()?;
        let segmenter = Segmenter::new(config.events, config.lsq.noise, None, config.rate_hz)?;
        Ok(Self {
            config,
            check: SampleCheck::new(),
            compensator: match config.payload {
                Some(p) => Some(Compensator::new(p, config.motion)?),
                None => None,
            },
            uncompensated: 0,
            segmenter,
            slots: [None; SLOTS],
            active: None,
            since_solve: 0,
            current: None,
            finished: [None; MAX_FINISHED],
            finished_len: 0,
            last_contact: None,
            contacts: 0,
        })
    }

    /// The settings.
    pub fn config(&self) -> &StreamingConfig {
        &self.config
    }

    /// Whether a contact is in progress (or holds).
    pub fn in_contact(&self) -> bool {
        self.segmenter.in_event()
    }

    /// The latest running estimate of the contact in progress.
    pub fn current_estimate(&self) -> Option<&Estimate> {
        if self.active.is_some() {
            self.current.as_ref()
        } else {
            None
        }
    }

    /// The contacts closed by the last update (see [`Status::Closed`]).
    pub fn finished(&self) -> impl Iterator<Item = &ContactResult> + '_ {
        self.finished[..self.finished_len].iter().flatten()
    }

    /// The most recent closed contact.
    pub fn last_contact(&self) -> Option<&ContactResult> {
        self.last_contact.as_ref()
    }

    /// Contacts closed so far.
    pub fn contacts(&self) -> u64 {
        self.contacts
    }

    /// Spikes removed so far.
    pub fn spikes(&self) -> u64 {
        self.segmenter.spikes()
    }

    /// The samples refused by the sample check: (non-finite, not later).
    pub fn skipped(&self) -> (u64, u64) {
        (self.check.non_finite(), self.check.not_later())
    }

    /// The detector's current baseline (quiet level) estimate.
    pub fn baseline(&self) -> Wrench {
        self.segmenter.detector().baseline()
    }

    /// The detector's noise-normalised distance of the last sample.
    pub fn last_distance(&self) -> f64 {
        self.segmenter.detector().last_distance()
    }

    /// Samples ignored because the payload compensation lacked their motion
    /// (an IMU or pose that stopped, a non-finite motion value).
    pub fn uncompensated(&self) -> u64 {
        self.uncompensated
    }

    /// Feeds one sample (in time order). Non-finite samples, samples whose
    /// time does not increase, and (with a payload) samples without the
    /// motion data the compensation needs are ignored (the previous state is
    /// repeated).
    pub fn update(&mut self, sample: &Sample) -> Status {
        self.finished_len = 0;
        if self.check.check(sample).is_err() {
            return self.repeat_status();
        }
        let Some(c) = self.compensator.as_mut() else {
            self.segmenter.push(sample);
            return self.drain();
        };
        if c.push(sample).is_err() {
            self.uncompensated += 1;
            return self.repeat_status();
        }
        let mut status = None;
        while let Some(s) = self.compensator.as_mut().and_then(Compensator::pop) {
            self.segmenter.push(&s);
            let st = self.drain();
            status = Some(match (status, st) {
                // `count` is the total closed in this update so far.
                (_, Status::Closed { count }) => Status::Closed { count },
                (Some(Status::Closed { count }), _) => Status::Closed { count },
                (Some(Status::Onset { t_start, estimate }), Status::InContact { .. }) => {
                    Status::Onset { t_start, estimate }
                }
                (_, st) => st,
            });
        }
        status.unwrap_or_else(|| self.repeat_status())
    }

    /// Ends the stream: flushes the event layer and closes every open event
    /// (flagged open at the end when in contact). Returns how many closed;
    /// they are in [`Self::finished`] (up to [`MAX_FINISHED`]; call
    /// `finish` again until it returns 0).
    pub fn finish(&mut self) -> usize {
        self.finished_len = 0;
        while let Some(s) = self.compensator.as_mut().and_then(Compensator::flush_next) {
            self.segmenter.push(&s);
            let _ = self.drain();
        }
        loop {
            let more = self.segmenter.finish_next().is_some();
            let _ = self.drain();
            if !more || self.finished_len >= MAX_FINISHED {
                break;
            }
        }
        self.finished_len
    }

    fn slot(&mut self, id: EventId) -> Option<&mut Slot> {
        self.slots.iter_mut().flatten().find(|s| s.id == id)
    }

    fn take_slot(&mut self, id: EventId) -> Option<Slot> {
        self.slots
            .iter_mut()
            .find(|s| s.is_some_and(|s| s.id == id))
            .and_then(Option::take)
    }

    fn drain(&mut self) -> Status {
        let lambda = self.config.forgetting_factor;
        let mut onset = None;
        let mut got_active_sample = false;
        while let Some(notice) = self.segmenter.pop_notice() {
            match notice {
                Notice::Opened {
                    id,
                    t_start,
                    lookback,
                    taken_from,
                    open_at_start,
                } => {
                    if let Some(from) = taken_from {
                        self.take_back(from, lookback.saturating_sub(1), t_start);
                    }
                    let reference = self
                        .segmenter
                        .recent(lookback)
                        .next()
                        .map(|first| {
                            if open_at_start {
                                first.wrench
                            } else {
                                Wrench::from_vector(&self.segmenter.detector().reference())
                            }
                        })
                        .unwrap_or_default();
                    let mut slot = Slot {
                        id,
                        t_start,
                        t_end: t_start,
                        t_last: t_start,
                        reference,
                        reference_samples: self.segmenter.detector().baseline_samples().max(1.0),
                        sums: TimedMoments::new(),
                        hold: None,
                        peak_n: 0.0,
                        spikes: 0,
                        recent_spikes: [f64::NEG_INFINITY; 8],
                        open_at_start,
                    };
                    for s in self.segmenter.recent(lookback) {
                        push_sample(&mut slot, s, lambda);
                    }
                    if let Some(free) = self.slots.iter_mut().find(|s| s.is_none()) {
                        *free = Some(slot);
                    }
                    self.active = Some(id);
                    self.since_solve = 0;
                    self.current = self.running(&slot.sums.moments, &slot, None);
                    onset = Some(Status::Onset {
                        t_start,
                        estimate: self.current,
                    });
                }
                Notice::Sample { id, sample, .. } => {
                    if let Some(slot) = self.slot(id) {
                        push_sample(slot, &sample, lambda);
                    }
                    if self.active == Some(id) {
                        got_active_sample = true;
                    }
                }
                Notice::Spike { owner, sample } => {
                    if let Some(slot) = owner.and_then(|id| self.slot(id)) {
                        slot.recent_spikes[(slot.spikes % 8) as usize] = sample.time_secs;
                        slot.spikes += 1;
                    }
                }
                Notice::Held { id, moved, .. } => self.start_hold(id, moved),
                Notice::Merged { from, into } => {
                    if let Some(part) = self.take_slot(from)
                        && let Some(slot) = self.slot(into)
                    {
                        if let Some(hold) = slot.hold.take() {
                            slot.sums.merge_shifted(&hold, &Wrench::default(), 0.0);
                        }
                        if lambda < 1.0 {
                            slot.sums.scale(lambda.powi(part.sums.moments.count() as i32));
                        }
                        slot.sums.merge_shifted(
                            &part.sums,
                            &(part.reference - slot.reference),
                            part.t_start - slot.t_start,
                        );
                        slot.peak_n = slot.peak_n.max(part.peak_n);
                        slot.spikes += part.spikes;
                        slot.t_last = part.t_last;
                    }
                    if self.active == Some(from) {
                        self.active = None;
                    }
                }
                Notice::Ended {
                    id,
                    t_end,
                    drop_last,
                    drop_hold,
                    ..
                } => {
                    self.take_back(id, drop_last, f64::INFINITY);
                    if let Some(slot) = self.slot(id) {
                        slot.t_end = t_end;
                        if let Some(hold) = slot.hold.take()
                            && !drop_hold
                        {
                            slot.sums.merge_shifted(&hold, &Wrench::default(), 0.0);
                        }
                    }
                    if self.active == Some(id) {
                        self.active = None;
                        self.current = None;
                    }
                }
                Notice::Closed {
                    id,
                    kind,
                    open_at_start,
                    ..
                } => {
                    let baseline = self.segmenter.closed_baseline(id).unwrap_or_default();
                    if let Some(slot) = self.take_slot(id)
                        && let Some(result) = self.close(&slot, &baseline, kind, open_at_start)
                    {
                        self.contacts += 1;
                        self.last_contact = Some(result);
                        if self.finished_len < MAX_FINISHED {
                            self.finished[self.finished_len] = Some(result);
                            self.finished_len += 1;
                        }
                    }
                }
            }
        }
        let mut status = Status::Quiet;
        if let Some(o) = onset {
            status = o;
        } else if let Some(id) = self.active {
            if got_active_sample {
                self.since_solve += 1;
            }
            let fresh = got_active_sample && self.since_solve >= self.config.solve_every;
            let samples = self
                .slots
                .iter()
                .flatten()
                .find(|s| s.id == id)
                .map_or(0, |s| s.sums.moments.count());
            if fresh {
                self.since_solve = 0;
                let start = if self.config.warm_start {
                    self.current.and_then(|e| e.point())
                } else {
                    None
                };
                if let Some(slot) = self.slots.iter().flatten().find(|s| s.id == id) {
                    let estimate = self.running(&slot.sums.moments, slot, start);
                    self.current = estimate;
                }
            }
            status = Status::InContact {
                samples,
                estimate: self.current,
                fresh,
            };
        }
        if self.finished_len > 0 {
            status = Status::Closed {
                count: self.finished_len,
            };
        }
        status
    }

    /// Removes from event `id` the newest samples given to it, up to
    /// `count`, that are at or after `from_secs` (all of them for
    /// `INFINITY`... see the notices: the dropped samples are the newest of
    /// the event layer's ring).
    fn take_back(&mut self, id: EventId, count: usize, from_secs: f64) {
        if count == 0 {
            return;
        }
        let lambda = self.config.forgetting_factor;
        let Some(index) = self.slots.iter().position(|s| s.is_some_and(|s| s.id == id)) else {
            return;
        };
        let mut slot = self.slots[index].expect("found");
        let t_last = slot.t_last;
        // The newest `count` samples given to the event are the newest of the
        // ring at or before `t_last`.
        let mut k = 0i32;
        let mut newest_kept = slot.t_start;
        let mut removed = 0;
        for s in self.segmenter.newest(count + 2) {
            if s.time_secs > t_last {
                continue;
            }
            if removed < count && (from_secs.is_infinite() || s.time_secs >= from_secs) {
                let u = s.wrench - slot.reference;
                let tau = s.time_secs - slot.t_start;
                slot.hold
                    .as_mut()
                    .unwrap_or(&mut slot.sums)
                    .push_weighted(&u, tau, -lambda.powi(k));
                removed += 1;
            } else {
                newest_kept = s.time_secs;
                break;
            }
            k += 1;
        }
        slot.t_last = newest_kept;
        self.slots[index] = Some(slot);
    }

    /// The event holds: its newest `moved` samples move to its hold sums,
    /// where its next samples go too.
    fn start_hold(&mut self, id: EventId, moved: usize) {
        let lambda = self.config.forgetting_factor;
        let Some(index) = self.slots.iter().position(|s| s.is_some_and(|s| s.id == id)) else {
            return;
        };
        let mut slot = self.slots[index].expect("found");
        let mut hold = TimedMoments::new();
        let mut k = 0i32;
        for s in self.segmenter.newest(moved + 2) {
            if s.time_secs > slot.t_last {
                continue;
            }
            if k as usize == moved {
                break;
            }
            let u = s.wrench - slot.reference;
            let w = lambda.powi(k);
            slot.sums.push_weighted(&u, s.time_secs - slot.t_start, -w);
            hold.push_weighted(&u, s.time_secs - slot.t_start, w);
            k += 1;
        }
        slot.hold = Some(hold);
        self.slots[index] = Some(slot);
    }

    /// A running solve: the moments of `w - r` with the pre-contact level's
    /// share of the covariance.
    fn running(&self, moments: &WrenchMoments, slot: &Slot, start: Option<Point3<f64>>) -> Option<Estimate> {
        let config = &self.config.lsq;
        // The weight at the point serves the baseline's share too (the same
        // noise model in both).
        let (mut e, weight) =
            lsq::solve_warm_weighted(moments, config, start.as_ref(), WARM_STEP_TOLERANCE_SIGMA).ok()?;
        if !slot.open_at_start
            && let Some(fix) = e.fix.as_mut()
            && let Some(extra) = lsq::baseline_covariance_weighted(
                &weight,
                &fix.covariance,
                &moments.force_sum(),
                slot.reference_samples,
            )
        {
            fix.covariance += extra;
        }
        Some(e)
    }

    /// The final answer of a closed event.
    fn close(
        &self,
        slot: &Slot,
        baseline: &BaselineModel,
        kind: EndKind,
        open_at_start: bool,
    ) -> Option<ContactResult> {
        let noise = self.config.lsq.noise;
        // b(t) - r = g + τ h with τ = t - t_start.
        let (g, h) = linear_baseline(baseline, slot);
        let moments = slot.sums.rebased(&g, &h);
        if moments.count() < 2 {
            return None;
        }
        let mut estimate = lsq::solve(&moments, &self.config.lsq).ok()?;
        let red = estimate.diagnostics.reduced_chi_square();
        let scale = if red.is_finite() && red > MISMATCH_SCALE {
            red
        } else {
            1.0
        };
        let mut flags = ContactFlags::empty();
        if scale > 1.0 {
            flags.insert(ContactFlag::ModelMismatch);
            if let Some(fix) = estimate.fix.as_mut() {
                fix.covariance *= scale;
            }
        }
        // Each level's share of the covariance.
        if let Some(fix) = estimate.fix.as_mut() {
            let (p, c) = (fix.point, fix.covariance);
            let force_sum = moments.force_sum();
            let tf = slot.sums.rebased_time_first(&g, &h);
            let tau_force = Vector3::new(tf[0], tf[1], tf[2]);
            let after_sum = after_force_sum(baseline, slot, &force_sum, &tau_force);
            let mut total: Matrix3<f64> = c;
            for (level, sum) in [(&baseline.before, force_sum - after_sum), (&baseline.after, after_sum)] {
                let Some(level) = level else { continue };
                if let Some(extra) =
                    lsq::baseline_covariance(&p, &c, &sum, &noise.scaled(scale), &noise, level.effective_samples)
                {
                    total += extra;
                }
            }
            if total.iter().all(|x| x.is_finite()) {
                fix.covariance = total;
            }
        }
        if open_at_start || slot.open_at_start {
            flags.insert(ContactFlag::OpenAtStart);
        }
        match kind {
            EndKind::OpenAtEnd => flags.insert(ContactFlag::OpenAtEnd),
            EndKind::Shifted => flags.insert(ContactFlag::BaselineShift),
            EndKind::Returned => {}
        }
        Some(ContactResult {
            t_start: slot.t_start,
            t_end: slot.t_end,
            estimate,
            peak_force_n: slot.peak_n,
            flags,
            baseline: *baseline,
            event_samples: moments.count(),
            // Those after the end (in the debounce) are not the event's.
            spikes: slot.spikes - slot.recent_spikes.iter().filter(|t| **t > slot.t_end).count() as u64,
            outlier_fraction: None,
            pitch_std_m: pitch_std(&moments, &noise),
            mean_wrench: None,
        })
    }

    fn repeat_status(&self) -> Status {
        if self.active.is_some() {
            Status::InContact {
                samples: 0,
                estimate: self.current,
                fresh: false,
            }
        } else {
            Status::Quiet
        }
    }
}

/// Distance (m) from `point` to an estimate's point, infinite when the
/// estimate has none: a helper for latency studies.
pub fn point_error_m(estimate: Option<&Estimate>, point: &Point3<f64>) -> f64 {
    estimate
        .and_then(|e| e.point())
        .map_or(f64::INFINITY, |p| (p - point).norm())
}

/// Adds one sample to a slot (to its hold while it holds).
fn push_sample(slot: &mut Slot, s: &TimedWrench, lambda: f64) {
    if lambda < 1.0 {
        slot.sums.scale(lambda);
        if let Some(h) = slot.hold.as_mut() {
            h.scale(lambda);
        }
    }
    let u = s.wrench - slot.reference;
    let sums = slot.hold.as_mut().unwrap_or(&mut slot.sums);
    sums.push_weighted(&u, s.time_secs - slot.t_start, 1.0);
    slot.peak_n = slot.peak_n.max(u.force.norm());
    slot.t_last = s.time_secs;
    slot.t_end = s.time_secs;
}

/// The baseline relative to the slot's reference as `g + τ h`,
/// `τ = t - t_start` (see [`BaselineModel::at`]).
fn linear_baseline(model: &BaselineModel, slot: &Slot) -> (Wrench, Wrench) {
    match (&model.before, &model.after) {
        (Some(b), Some(a)) if a.time_secs > b.time_secs => {
            let span = a.time_secs - b.time_secs;
            let slope = (a.wrench - b.wrench) * (1.0 / span);
            let at_start = b.wrench + (a.wrench - b.wrench) * ((slot.t_start - b.time_secs) / span);
            (at_start - slot.reference, slope)
        }
        _ => (model.at(slot.t_start) - slot.reference, Wrench::default()),
    }
}

/// `Σ αᵢ fᵢ` of the re-based samples: `α = α₀ + τ/T` with both levels,
/// 1 with only the after-level, 0 otherwise.
fn after_force_sum(
    model: &BaselineModel,
    slot: &Slot,
    force_sum: &Vector3<f64>,
    tau_force: &Vector3<f64>,
) -> Vector3<f64> {
    match (&model.before, &model.after) {
        (Some(b), Some(a)) if a.time_secs > b.time_secs => {
            let span = a.time_secs - b.time_secs;
            force_sum * ((slot.t_start - b.time_secs) / span) + tau_force / span
        }
        (None, Some(_)) => *force_sum,
        _ => Vector3::zeros(),
    }
}
