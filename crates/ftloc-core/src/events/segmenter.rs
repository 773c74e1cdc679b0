//! The segmenter: from a stream of samples to contact events with their
//! baselines, shared by [`crate::pipeline::ContactLocator`] (whole logs) and
//! [`crate::streaming::StreamingEstimator`] (a control loop). See the
//! [`crate::events`] module docs for the design; this file is its state
//! machine.
//!
//! # Protocol
//! [`Segmenter::push`] takes one sample and returns the clean sample that
//! came out of the spike filter (the filter delays by `H` samples), if any.
//! What that sample meant is then drained with [`Segmenter::pop_notice`], in
//! order: a consumer applies each [`Notice`] to its per-event state (a
//! buffer of samples, or running moments):
//!
//! * [`Notice::Opened`]: a new event; its samples so far are the newest
//!   `lookback` of [`Segmenter::recent`] (the current sample included). When
//!   `taken_from` names an event, those samples had been given to it (a held
//!   contact, see below) and must be taken back from it.
//! * [`Notice::Sample`]: the current sample belongs to this event.
//! * [`Notice::Spike`]: a spike was removed (counted for its event, if any).
//! * [`Notice::Held`]: the event holds (press and hold); it stays open and
//!   its newest `moved` samples are the first of its hold.
//! * [`Notice::Merged`]: event `from` is the continuation of event `into`
//!   (the release of a held contact): `from`'s samples become `into`'s.
//! * [`Notice::Ended`]: the event ended at `t_end`; the newest `drop_last`
//!   samples given to it (all after `t_end`) are not part of it, nor, with
//!   `drop_hold`, its hold samples.
//! * [`Notice::Closed`]: the event is complete; fit it with its
//!   [`BaselineModel`] ([`Segmenter::closed_baseline`]). Comes `post_baseline_secs` after `Ended` (sooner at the next
//!   onset or the end of the stream) so that the quiet level after the event
//!   is known.
//!
//! Every call is O(1) and allocation-free, except on the sample that opens
//! or closes an event (bounded by the buffers' capacities).

use nalgebra::Matrix3;

use super::config::EventConfig;
use super::detector::{DetectorStatus, EventDetector};
use super::level::{BaselineModel, HUBER_EFFICIENCY, Level, MIN_LEVEL_SAMPLES, QuietRing, huber_level};
use super::spikes::{Filtered, SpikeFilter};
use super::stationarity::{MIN_PART_SAMPLES, Stationarity};
use crate::error::{CoreError, Result};
use crate::lsq::{self, LsqConfig};
use crate::moments::WrenchMoments;
use crate::noise::NoiseModel;
use crate::preprocess::LowPass;
use crate::sample::{Sample, TimedWrench};
use crate::wrench::{Wrench, skew};

/// Identifies an event within one stream (counts from 0).
pub type EventId = u64;

/// Samples buffered to measure the sample rate when it is not given.
const RATE_WARMUP_SAMPLES: usize = 16;
/// Smallest look-back buffer the segmenter takes: its settle window (three
/// parts of at least [`MIN_PART_SAMPLES`]) must fit in it.
pub const MIN_LOOKBACK_SAMPLES: usize = 3 * MIN_PART_SAMPLES;
/// Length of the start check (s): a stream whose first samples are not
/// stationary starts inside a contact.
const START_CHECK_SECS: f64 = 0.05;
/// A settled level within this whitened distance of the event's
/// pre-contact level (or of a held event's) is a return to it, in units of
/// `end_sigma`.
const RETURN_DISTANCE_END_SIGMAS: f64 = 2.0;
/// Fewest quiet samples behind a level that replaces the detector's own
/// reference.
const MIN_REFERENCE_SAMPLES: usize = 20;
/// Chi-square(3) gate of the hold test (p = 10⁻⁵).
const HOLD_CHI2: f64 = 25.9;
/// Relative model tolerance of the hold test: gains and cross-talk of real
/// sensors are known to about 1 %.
const HOLD_MODEL_TOLERANCE: f64 = 0.01;
/// The hold test of an event with no point: the line's position is taken
/// to be known within this (m) across it...
const LINE_STD_M: f64 = 0.002;
/// ...and free (m) along it.
const LINE_FREE_M: f64 = 1.0;
/// Most ended events waiting for their after-levels at once (a burst of
/// short contacts); the oldest is closed early when a new one comes.
pub const MAX_PENDING: usize = 8;
/// An ended event waits at most this many times `post_baseline_secs` of
/// wall time for its quiet samples (a log mostly in contact).
const POST_WALL_FACTOR: f64 = 5.0;
/// Capacity of the notice queue (a sample gives at most about 8).
const QUEUE: usize = 32;

/// How an event ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndKind {
    /// The wrench returned to the level before the event (or, for an event
    /// open at the start, settled at the quiet level after it).
    Returned,
    /// The wrench settled at a new level that is not this contact holding
    /// (a cable that keeps pulling, a grasped part, a bias jump): the new
    /// level is the baseline from then on.
    Shifted,
    /// The stream ended inside the event (or while it held).
    OpenAtEnd,
}

/// What a pushed sample meant (module docs: the protocol).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Notice {
    /// A new event.
    Opened {
        /// The event.
        id: EventId,
        /// Its first sample's time (s): the refined onset.
        t_start: f64,
        /// Its samples so far: the newest `lookback` of [`Segmenter::recent`].
        lookback: usize,
        /// The held event those samples had been given to, if any.
        taken_from: Option<EventId>,
        /// The stream started inside this event.
        open_at_start: bool,
    },
    /// `sample` belongs to `id`.
    Sample {
        /// The event.
        id: EventId,
        /// The (clean, filtered) sample.
        sample: TimedWrench,
        /// Whether the sample was active (above the detector's thresholds);
        /// always true while an event holds or is open at the start.
        active: bool,
    },
    /// A spike was removed; `owner` is the event it fell in, if any.
    Spike {
        /// The spike.
        sample: TimedWrench,
        /// The event open when it came.
        owner: Option<EventId>,
    },
    /// The event holds from `t_hold` on (its newest `moved` samples are the
    /// first of the hold): it stays open, and its level is the quiet level
    /// for new onsets until it is released.
    Held {
        /// The event.
        id: EventId,
        /// Time (s) of the first sample of the hold.
        t_hold: f64,
        /// The newest samples given to it that already belong to the hold.
        moved: usize,
    },
    /// Event `from` continues event `into`: its samples become `into`'s.
    Merged {
        /// The event that ends as a part of `into`.
        from: EventId,
        /// The event that goes on.
        into: EventId,
    },
    /// The event ended.
    Ended {
        /// The event.
        id: EventId,
        /// Time (s) of its last sample.
        t_end: f64,
        /// The newest samples given to it that come after `t_end`.
        drop_last: usize,
        /// Its hold samples (see [`Notice::Held`]) are not part of it either:
        /// the held level turned out to be a baseline.
        drop_hold: bool,
        /// How it ended.
        kind: EndKind,
    },
    /// The event is complete: fit it.
    Closed {
        /// The event.
        id: EventId,
        /// How it ended.
        kind: EndKind,
        /// The stream started inside it.
        open_at_start: bool,
        /// It held at a level (press and hold) before it ended.
        held: bool,
    },
}

/// The event in progress.
#[derive(Debug, Clone, Copy)]
struct Active {
    id: EventId,
    t_start: f64,
    pre: Option<Level>,
    /// The pre-contact level (or, open at the start, the first sample).
    reference: Wrench,
    /// Moments of `w - reference` (the hold test's point).
    moments: WrenchMoments,
    open_at_start: bool,
    held: bool,
    /// Samples given to it since its last active one.
    since_active: usize,
}

/// An event that holds: the wrench sits at a level, which is the quiet
/// level for new onsets until the event is released.
#[derive(Debug, Clone, Copy)]
struct Held {
    event: Active,
    /// When the hold began (the settled stretch's first sample).
    hold_start_secs: f64,
    /// Another event opened on top of the hold: its level served as a
    /// baseline.
    served: bool,
}

/// The level a stretch of an event settled at (see
/// [`Segmenter::settled_level`]).
#[derive(Debug, Clone, Copy)]
struct Settled {
    /// Its robust (Huber) level.
    wrench: Wrench,
    /// Effective sample count of that level.
    effective_samples: f64,
    /// Time (s) of its first sample.
    start_secs: f64,
}

/// An ended event waiting for its after-level.
#[derive(Debug, Clone, Copy)]
struct Pending {
    id: EventId,
    /// Quiet samples since its end.
    quiet_samples: usize,
    t_end: f64,
    pre: Option<Level>,
    kind: EndKind,
    open_at_start: bool,
    held: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Measuring the sample rate.
    Rate,
    /// Deciding whether the stream starts quiet.
    Start,
    /// Running.
    Run,
}

/// The segmenter (module docs).
#[derive(Debug, Clone)]
pub struct Segmenter {
    config: EventConfig,
    raw_noise: NoiseModel,
    noise: NoiseModel,
    sigma: [f64; 6],
    phase: Phase,
    rate_hz: Option<f64>,
    warmup: [TimedWrench; RATE_WARMUP_SAMPLES],
    warmup_len: usize,
    start_len: usize,
    start_samples: usize,
    spikes: SpikeFilter,
    lowpass: Option<LowPass>,
    detector: EventDetector,
    quiet: QuietRing,
    level_since_secs: f64,
    stationarity: Stationarity,
    active: Option<Active>,
    held: Option<Held>,
    /// Ended events waiting for their after-levels, oldest first.
    pending: [Option<Pending>; MAX_PENDING],
    next_id: EventId,
    queue: [Option<Notice>; QUEUE],
    queue_head: usize,
    queue_len: usize,
    closed: [Option<(EventId, BaselineModel)>; QUEUE],
    closed_next: usize,
    spike_total: u64,
}

impl Segmenter {
    /// A segmenter for a stream whose raw samples have noise `noise`; with
    /// `lowpass`, samples are filtered after spike removal (and the detector
    /// uses the filtered noise). `rate_hz`: the sample rate when known
    /// (otherwise measured from the first samples).
    ///
    /// # Errors
    /// Invalid settings (here also a `max_lookback_samples` below
    /// [`MIN_LOOKBACK_SAMPLES`]), or a noise covariance the detector cannot
    /// whiten.
    pub fn new(config: EventConfig, noise: NoiseModel, lowpass: Option<LowPass>, rate_hz: Option<f64>) -> Result<Self> {
        config.validate()?;
        if config.max_lookback_samples < MIN_LOOKBACK_SAMPLES {
            return Err(CoreError::InvalidConfig {
                name: "max_lookback_samples",
                value: config.max_lookback_samples.to_string(),
                reason: "must be at least 24 for event segmentation (the settle window, three parts of at least 8 \
                         samples, lies in the look-back buffer)",
            });
        }
        let filtered = lowpass.as_ref().map_or(noise, |lp| lp.filtered_noise(&noise));
        let detector = EventDetector::new(config, filtered)?;
        let f = filtered.force_std_n();
        let m = filtered.torque_std_n_m();
        let empty = TimedWrench::new(0.0, Wrench::default());
        let mut s = Self {
            config,
            raw_noise: noise,
            noise: filtered,
            sigma: [f.x, f.y, f.z, m.x, m.y, m.z],
            phase: Phase::Rate,
            rate_hz: None,
            warmup: [empty; RATE_WARMUP_SAMPLES],
            warmup_len: 0,
            start_len: 0,
            start_samples: 3 * MIN_PART_SAMPLES,
            spikes: SpikeFilter::new(0, config.spike_sigma, &noise),
            lowpass,
            detector,
            quiet: QuietRing::new(config.max_baseline_samples),
            level_since_secs: f64::NEG_INFINITY,
            stationarity: Stationarity::new((config.max_lookback_samples / 3).max(MIN_PART_SAMPLES)),
            active: None,
            held: None,
            pending: [None; MAX_PENDING],
            next_id: 0,
            queue: [None; QUEUE],
            queue_head: 0,
            queue_len: 0,
            closed: [None; QUEUE],
            closed_next: 0,
            spike_total: 0,
        };
        if let Some(lp) = &s.lowpass {
            s.stationarity.set_mean_inflation(lp.covariance_inflation());
        }
        if let Some(rate) = rate_hz.filter(|r| r.is_finite() && *r > 0.0) {
            s.configure(rate);
        }
        Ok(s)
    }

    /// The settings.
    pub fn config(&self) -> &EventConfig {
        &self.config
    }

    /// The noise of the samples the detector sees (filtered when a low-pass
    /// filter is used).
    pub fn noise(&self) -> &NoiseModel {
        &self.noise
    }

    /// The raw samples' noise.
    pub fn raw_noise(&self) -> &NoiseModel {
        &self.raw_noise
    }

    /// The sample rate (Hz), once known.
    pub fn rate_hz(&self) -> Option<f64> {
        self.rate_hz
    }

    /// Spikes removed so far.
    pub fn spikes(&self) -> u64 {
        self.spike_total
    }

    /// The spike filter's delay (samples).
    pub fn delay_samples(&self) -> usize {
        self.spikes.half_width()
    }

    /// The detector (its statistic, baseline and ring buffer).
    pub fn detector(&self) -> &EventDetector {
        &self.detector
    }

    /// The newest `count` clean samples (oldest first), as given to the
    /// events: see [`Notice::Opened`] and [`Notice::Ended`].
    pub fn recent(&self, count: usize) -> impl Iterator<Item = &TimedWrench> + Clone + '_ {
        self.detector.recent(count)
    }

    /// The newest `count` clean samples, newest first.
    pub fn newest(&self, count: usize) -> impl Iterator<Item = &TimedWrench> + '_ {
        self.detector.newest(count)
    }

    /// Whether an event is in progress (open or holding).
    pub fn in_event(&self) -> bool {
        self.active.is_some() || self.held.is_some()
    }

    /// The next notice about the last pushed sample, in order.
    pub fn pop_notice(&mut self) -> Option<Notice> {
        if self.queue_len == 0 {
            return None;
        }
        let n = self.queue[self.queue_head].take();
        self.queue_head = (self.queue_head + 1) % QUEUE;
        self.queue_len -= 1;
        n
    }

    /// Queues `Closed` for an event, keeping its baseline for
    /// [`Self::closed_baseline`].
    fn notify_closed(&mut self, baseline: BaselineModel, notice: Notice) {
        if let Notice::Closed { id, .. } = notice {
            self.closed[self.closed_next % QUEUE] = Some((id, baseline));
            self.closed_next += 1;
        }
        self.notify(notice);
    }

    /// The baseline of an event announced [`Notice::Closed`] (among the last
    /// few): the quiet levels to subtract from its samples.
    pub fn closed_baseline(&self, id: EventId) -> Option<BaselineModel> {
        self.closed.iter().flatten().find(|(i, _)| *i == id).map(|(_, b)| *b)
    }

    fn notify(&mut self, notice: Notice) {
        if self.queue_len < QUEUE {
            self.queue[(self.queue_head + self.queue_len) % QUEUE] = Some(notice);
            self.queue_len += 1;
        }
    }

    /// Sets the rate-dependent sizes.
    fn configure(&mut self, rate_hz: f64) {
        self.rate_hz = Some(rate_hz);
        let c = &self.config;
        let half_width = SpikeFilter::half_width_for(c.spike_max_samples, c.spike_max_secs, Some(rate_hz));
        self.spikes = SpikeFilter::new(half_width, c.spike_sigma, &self.raw_noise);
        let cap = c.max_lookback_samples;
        // (`set_part` caps the part at the stationarity's capacity, a third
        // of the look-back buffer.)
        let part = ((c.settle_secs * rate_hz / 3.0).round() as usize).max(MIN_PART_SAMPLES);
        self.stationarity.set_part(part);
        self.start_samples = ((START_CHECK_SECS * rate_hz).round() as usize)
            .max(3 * MIN_PART_SAMPLES)
            .min(cap);
        self.phase = Phase::Start;
    }

    /// Feeds one sample (finite, in time order: see
    /// [`crate::sample::SampleCheck`]). Returns the clean sample that came
    /// out of the spike filter, if any; drain [`Self::pop_notice`] after it.
    /// When the rate is measured (not given), the first 16 samples are held
    /// until it is known and then filtered at once: only the last clean
    /// one of them is returned (the events see them all), and a stream of
    /// fewer than 16 returns only the clean samples of [`Self::finish_next`].
    pub fn push(&mut self, sample: &Sample) -> Option<TimedWrench> {
        self.push_timed(&TimedWrench::from(sample))
    }

    /// [`Self::push`] of a sample's time and wrench.
    pub fn push_timed(&mut self, sample: &TimedWrench) -> Option<TimedWrench> {
        if self.phase == Phase::Rate {
            self.warmup[self.warmup_len] = *sample;
            self.warmup_len += 1;
            if self.warmup_len < RATE_WARMUP_SAMPLES {
                return None;
            }
            let rate = warmup_rate(&self.warmup[..self.warmup_len]);
            self.configure(rate);
            let mut last = None;
            for i in 0..self.warmup_len {
                let s = self.warmup[i];
                if let Some(out) = self.filter(&s) {
                    last = Some(out);
                }
            }
            self.warmup_len = 0;
            return last;
        }
        self.filter(sample)
    }

    /// Ends the stream: flushes the spike filter and closes every event.
    /// Drain [`Self::pop_notice`] after each returned sample; the last
    /// notices (the closures) come after the iterator is exhausted, from
    /// [`Self::pop_notice`] as well.
    pub fn finish_next(&mut self) -> Option<TimedWrench> {
        if self.phase == Phase::Rate && self.warmup_len > 0 {
            // A stream of fewer than 16 samples.
            let rate = warmup_rate(&self.warmup[..self.warmup_len]);
            self.configure(rate);
            for i in 0..self.warmup_len {
                let s = self.warmup[i];
                let _ = self.filter(&s);
            }
            self.warmup_len = 0;
        }
        loop {
            match self.spikes.flush() {
                Some(Filtered::Clean(mut s)) => {
                    if let Some(lp) = &mut self.lowpass {
                        s.wrench = lp.filter(&s.wrench);
                    }
                    self.process(&s);
                    return Some(s);
                }
                Some(Filtered::Spike(s)) => self.spike(&s),
                None => break,
            }
        }
        if self.phase == Phase::Start {
            self.decide_start();
        }
        if self.phase != Phase::Rate {
            self.close_all();
            self.phase = Phase::Rate;
        }
        None
    }

    fn spike(&mut self, s: &TimedWrench) {
        self.spike_total += 1;
        let owner = self.owner();
        self.notify(Notice::Spike { sample: *s, owner });
    }

    fn owner(&self) -> Option<EventId> {
        self.active.map(|a| a.id).or(self.held.map(|h| h.event.id))
    }

    /// Spike filter, then low-pass, then the state machine.
    fn filter(&mut self, sample: &TimedWrench) -> Option<TimedWrench> {
        match self.spikes.push(sample) {
            None => None,
            Some(Filtered::Spike(s)) => {
                self.spike(&s);
                None
            }
            Some(Filtered::Clean(mut s)) => {
                if let Some(lp) = &mut self.lowpass {
                    s.wrench = lp.filter(&s.wrench);
                }
                self.process(&s);
                Some(s)
            }
        }
    }

    fn process(&mut self, s: &TimedWrench) {
        let status = self.detector.push(*s);
        match self.phase {
            Phase::Rate => {}
            Phase::Start => {
                self.start_len += 1;
                if self.start_len >= self.start_samples {
                    self.decide_start();
                }
            }
            Phase::Run => self.run(s, status),
        }
    }

    /// The first `start_samples` decide whether the stream starts quiet.
    fn decide_start(&mut self) {
        if self.phase != Phase::Start {
            return;
        }
        self.phase = Phase::Run;
        let n = self.start_len.min(self.config.max_lookback_samples);
        let Some(first) = self.detector.recent(n).next().copied() else {
            return;
        };
        let whitening = *self.detector.whitening();
        let settle_part = self.stationarity.part();
        self.stationarity.set_part(n / 3);
        for x in self.detector.recent(n).skip(n % 3) {
            self.stationarity
                .push(&(whitening * (x.wrench - first.wrench).to_vector()));
        }
        let quiet_start = self.stationarity.verdict().is_none_or(|v| v.stationary);
        self.stationarity.set_part(settle_part);
        if quiet_start {
            for x in self.detector.recent(n) {
                self.quiet.push(x);
            }
            if let Some(level) = self.quiet.level(f64::NEG_INFINITY, f64::INFINITY, &self.sigma) {
                // The onset refinement may look back to the stream's start.
                self.detector
                    .rebase(&level.wrench, level.effective_samples, f64::NEG_INFINITY);
            }
            return;
        }
        // Open at the start: every sample so far is the event's.
        let id = self.new_id();
        let mut a = Active {
            id,
            t_start: first.time_secs,
            pre: None,
            reference: first.wrench,
            moments: WrenchMoments::new(),
            open_at_start: true,
            held: false,
            since_active: 0,
        };
        for x in self.detector.recent(n) {
            let u = x.wrench - a.reference;
            a.moments.push(&u);
            self.stationarity.push(&(whitening * u.to_vector()));
        }
        self.active = Some(a);
        self.notify(Notice::Opened {
            id,
            t_start: first.time_secs,
            lookback: n,
            taken_from: None,
            open_at_start: true,
        });
    }

    fn new_id(&mut self) -> EventId {
        let id = self.next_id;
        self.next_id += 1;
        id
    }

    fn run(&mut self, s: &TimedWrench, status: DetectorStatus) {
        let Some(a) = self.active.as_ref() else {
            match status {
                DetectorStatus::Onset {
                    onset_time_secs,
                    lookback,
                    ..
                } => self.open(onset_time_secs, lookback),
                _ => self.quiet_sample(s),
            }
            return;
        };
        let end = match status {
            DetectorStatus::End { end_time_secs } if !a.open_at_start => Some(end_time_secs),
            _ => None,
        };
        let Some(t_end) = end else {
            let active = a.open_at_start || self.detector.last_was_active();
            self.in_event_sample(s, active);
            self.settle_check();
            return;
        };
        // The wrench returned: the tail after the last active sample, and
        // this sample, are quiet.
        let Some(a) = self.active.take() else { return };
        let tail = a.since_active;
        self.notify(Notice::Ended {
            id: a.id,
            t_end,
            drop_last: tail,
            drop_hold: false,
            kind: EndKind::Returned,
        });
        for x in self.detector.recent(tail + 1).take(tail) {
            self.quiet.push(x);
        }
        // Quiet tracking resumes from the robust level before the event: the
        // detector's end resumed it from its reference, which `open` set to
        // that level (with at least MIN_REFERENCE_SAMPLES behind it).
        self.push_pending(Pending {
            id: a.id,
            quiet_samples: tail,
            t_end,
            pre: a.pre,
            kind: EndKind::Returned,
            open_at_start: false,
            held: a.held,
        });
        self.quiet_sample(s);
    }

    /// A sample of the active event.
    fn in_event_sample(&mut self, s: &TimedWrench, active: bool) {
        // In place: the active event is a few hundred bytes.
        let Some(a) = self.active.as_mut() else { return };
        let u = s.wrench - a.reference;
        a.moments.push(&u);
        self.stationarity.push(&(self.detector.whitening() * u.to_vector()));
        if active {
            a.since_active = 0;
        } else {
            a.since_active += 1;
        }
        let id = a.id;
        self.notify(Notice::Sample { id, sample: *s, active });
    }

    /// A sample outside any active event.
    fn quiet_sample(&mut self, s: &TimedWrench) {
        if !self.detector.in_candidate() {
            self.quiet.push(s);
        }
        if let Some(h) = &self.held {
            // (Its moments stay those of the way in: the hold test, the only
            // reader of an event's moments, is over for a held event.)
            let id = h.event.id;
            self.notify(Notice::Sample {
                id,
                sample: *s,
                active: true,
            });
        }
        let need = self.samples_for(self.config.post_baseline_secs);
        let wall = POST_WALL_FACTOR * self.config.post_baseline_secs;
        for i in 0..MAX_PENDING {
            let Some(p) = self.pending[i].as_mut() else { continue };
            if !self.detector.in_candidate() {
                p.quiet_samples += 1;
            }
            if p.quiet_samples >= need || s.time_secs - p.t_end >= wall {
                self.close_pending(i);
            }
        }
    }

    /// Quiet samples for a duration (at least [`MIN_LEVEL_SAMPLES`], at most
    /// the quiet buffer's capacity).
    fn samples_for(&self, secs: f64) -> usize {
        let rate = self.rate_hz.unwrap_or(1000.0);
        ((secs * rate).round() as usize).clamp(MIN_LEVEL_SAMPLES, self.config.max_baseline_samples)
    }

    /// Queues an ended event for its after-level (closing the oldest waiting
    /// one when the queue is full).
    fn push_pending(&mut self, p: Pending) {
        if self.pending.iter().all(Option::is_some) {
            self.close_pending(0);
        }
        let free = self.pending.iter().position(Option::is_none).expect("a slot was freed");
        self.pending[free] = Some(p);
    }

    /// Closes every waiting event with what it has (the quiet level is about
    /// to change, or the stream ended).
    fn close_all_pending(&mut self) {
        for i in 0..MAX_PENDING {
            if self.pending[i].is_some() {
                self.close_pending(i);
            }
        }
    }

    /// Opens an event at a confirmed onset.
    fn open(&mut self, t_onset: f64, lookback: usize) {
        self.quiet.truncate_from(t_onset);
        let count = self.samples_for(self.config.baseline_max_secs);
        let pre = self
            .quiet
            .level_newest(count, self.level_since_secs, t_onset, &self.sigma)
            .or_else(|| {
                // Too few quiet samples (right after a level change): the
                // detector's reference level.
                let b = self.detector.reference();
                Some(Level {
                    wrench: Wrench::from_vector(&b),
                    samples: 1,
                    effective_samples: self.detector.baseline_samples().max(1.0),
                    time_secs: t_onset,
                    start_secs: t_onset,
                    end_secs: t_onset,
                })
            });
        let reference = pre.map_or(Wrench::default(), |l| l.wrench);
        if let Some(level) = &pre
            && level.samples >= MIN_REFERENCE_SAMPLES
        {
            self.detector.set_reference(&level.wrench, level.effective_samples);
        }
        let id = self.new_id();
        let mut a = Active {
            id,
            t_start: t_onset,
            pre,
            reference,
            moments: WrenchMoments::new(),
            open_at_start: false,
            held: false,
            since_active: 0,
        };
        self.stationarity.reset();
        let whitening = *self.detector.whitening();
        for x in self.detector.recent(lookback) {
            let u = x.wrench - reference;
            a.moments.push(&u);
            self.stationarity.push(&(whitening * u.to_vector()));
        }
        let taken_from = self.held.map(|h| h.event.id);
        if let Some(h) = self.held.as_mut() {
            h.served = true;
        }
        self.active = Some(a);
        self.notify(Notice::Opened {
            id,
            t_start: t_onset,
            lookback,
            taken_from,
            open_at_start: false,
        });
    }

    /// Closes the waiting event in slot `i` with the quiet samples after its
    /// end.
    fn close_pending(&mut self, i: usize) {
        let Some(p) = self.pending[i].take() else { return };
        let from = p.t_end.max(self.level_since_secs);
        let after = self
            .quiet
            .level_newest(p.quiet_samples.max(MIN_LEVEL_SAMPLES), from, f64::INFINITY, &self.sigma);
        let before = if p.open_at_start { None } else { p.pre };
        self.notify_closed(
            BaselineModel { before, after },
            Notice::Closed {
                id: p.id,
                kind: p.kind,
                open_at_start: p.open_at_start,
                held: p.held,
            },
        );
    }

    /// The settled level of the newest `n` samples: `n` is at least 3 (the
    /// settle window, or 3 or more samples counted at the level), and so is
    /// the buffer ([`MIN_LOOKBACK_SAMPLES`]).
    fn settled_level(&mut self, n: usize) -> Option<Settled> {
        let samples: usize = n.min(self.config.max_lookback_samples);
        let start_secs = self.detector.recent(samples).next()?.time_secs;
        let level = huber_level(self.detector.recent(samples), &self.sigma);
        Some(Settled {
            wrench: Wrench::from_vector(&level),
            effective_samples: HUBER_EFFICIENCY * samples as f64,
            start_secs,
        })
    }

    /// How many of the newest samples (at most `limit`) sit at `level`:
    /// counted back to the newest one that is active against it (above
    /// `onset_sigma`, or above `end_sigma` with its older neighbour).
    fn samples_at_level(&self, level: &Wrench, limit: usize) -> usize {
        let whitening = self.detector.whitening();
        let (onset, end) = (self.config.onset_sigma, self.config.end_sigma);
        let mut newer_over = false;
        for (i, x) in self.detector.newest(limit).enumerate() {
            let d = (whitening * (x.wrench - *level).to_vector()).norm();
            let over = d > end;
            if over && newer_over {
                // The newer sample is active: over `end_sigma` with its older
                // neighbour `x` (whatever `x`'s own distance).
                return i - 1;
            }
            if d > onset {
                return i;
            }
            newer_over = over;
        }
        limit
    }

    /// Whitened distance between two wrenches.
    fn distance(&self, a: &Wrench, b: &Wrench) -> f64 {
        (self.detector.whitening() * (*a - *b).to_vector()).norm()
    }

    /// The active event's stationarity test, and what a settled level means
    /// (module docs of [`crate::events`]).
    fn settle_check(&mut self) {
        if self.active.is_none() {
            return;
        }
        let Some(v) = self.stationarity.verdict() else {
            return;
        };
        if !v.stationary {
            return;
        }
        let Some(a) = self.active else { return };
        let window = self.stationarity.window();
        let Some(rough) = self.settled_level(window) else {
            return;
        };
        // The event's last sample: the newest one still off the settled
        // level (the detector's active rule, against that level).
        let after = self.samples_at_level(&rough.wrench, a.moments.count());
        let window = if after >= 3 { after } else { window };
        let Some(level) = self.settled_level(window) else {
            return;
        };
        let window_start = level.start_secs;
        let t_end = self
            .detector
            .recent(window + 1)
            .next()
            .map_or(a.t_start, |x| x.time_secs)
            .max(a.t_start);
        let near = RETURN_DISTANCE_END_SIGMAS * self.config.end_sigma;
        // Events still waiting for their after-level take the old quiet level
        // as it was.
        self.close_all_pending();
        self.active = None;
        self.stationarity.reset();
        if a.open_at_start {
            // The quiet level after an event the stream started in.
            self.end_active(&a, t_end, window, EndKind::Returned, true);
        } else if self.distance(&level.wrench, &a.reference) <= near {
            self.end_active(&a, t_end, window, EndKind::Returned, false);
        } else if let Some(h) = self.held
            && self.distance(&level.wrench, &h.event.reference) <= near
        {
            // The release of the held contact: `a` was its way back.
            self.held = None;
            self.notify(Notice::Merged {
                from: a.id,
                into: h.event.id,
            });
            let mut merged = h.event;
            merged.held = true;
            self.end_active(&merged, t_end, window, EndKind::Returned, false);
        } else if self.holds(&a, &level) {
            if let Some(h) = self.held.take() {
                // The earlier hold's level is gone: that contact ended there.
                self.close_held(h, a.t_start, false);
            }
            let mut event = a;
            event.held = true;
            self.notify(Notice::Held {
                id: a.id,
                t_hold: window_start,
                moved: window,
            });
            self.held = Some(Held {
                event,
                hold_start_secs: window_start,
                served: false,
            });
        } else {
            self.end_active(&a, t_end, window, EndKind::Shifted, false);
            if let Some(h) = self.held.take() {
                self.close_held(h, a.t_start, false);
            }
        }
        // The settled samples are the new quiet level (an event that just
        // ended waits for more of them).
        self.quiet.clear();
        for x in self.detector.recent(window) {
            self.quiet.push(x);
        }
        for p in self.pending.iter_mut().flatten() {
            p.quiet_samples = window;
        }
        self.level_since_secs = window_start;
        self.detector
            .rebase(&level.wrench, level.effective_samples, window_start - f64::EPSILON);
    }

    /// Ends the active (or merged) event `a` at `t_end`, dropping the newest
    /// `drop_last` samples; a shift closes it at once (no after-level), a
    /// return waits for its after-level.
    fn end_active(&mut self, a: &Active, t_end: f64, drop_last: usize, kind: EndKind, open_at_start: bool) {
        self.notify(Notice::Ended {
            id: a.id,
            t_end,
            drop_last,
            drop_hold: false,
            kind,
        });
        match kind {
            EndKind::Returned => {
                self.push_pending(Pending {
                    id: a.id,
                    quiet_samples: 0,
                    t_end,
                    pre: a.pre,
                    kind,
                    open_at_start: open_at_start || a.open_at_start,
                    held: a.held,
                });
            }
            _ => self.notify_closed(
                BaselineModel {
                    before: a.pre,
                    after: None,
                },
                Notice::Closed {
                    id: a.id,
                    kind,
                    open_at_start: a.open_at_start,
                    held: a.held,
                },
            ),
        }
    }

    /// Closes a held event whose level was left at `departure_secs` (or, with
    /// `at_end`, at the end of the stream). A hold that other events were
    /// measured against was a baseline: the event is the transient before
    /// it, ending at the hold's start, flagged as a shift. Otherwise the
    /// contact held until it changed (a shift) or until the end.
    fn close_held(&mut self, h: Held, departure_secs: f64, at_end: bool) {
        let (kind, t_end, drop_hold) = if h.served {
            (EndKind::Shifted, h.hold_start_secs, true)
        } else if at_end {
            (EndKind::OpenAtEnd, departure_secs, false)
        } else {
            (EndKind::Shifted, departure_secs, false)
        };
        self.notify(Notice::Ended {
            id: h.event.id,
            t_end,
            drop_last: 0,
            drop_hold,
            kind,
        });
        self.notify_closed(
            BaselineModel {
                before: h.event.pre,
                after: None,
            },
            Notice::Closed {
                id: h.event.id,
                kind,
                open_at_start: h.event.open_at_start,
                held: true,
            },
        );
    }

    /// The hold test: does the settled level's offset from the pre-contact
    /// level pass through the event's point (module docs of
    /// [`crate::events`])?
    fn holds(&self, a: &Active, level: &Settled) -> bool {
        let Ok(estimate) = lsq::solve(&a.moments, &LsqConfig::new(self.noise)) else {
            return false;
        };
        // Without a point, anywhere on the line: its point nearest the
        // origin, free along the line, within LINE_STD_M across it.
        let u = estimate.line.direction;
        let (p, c) = match estimate.fix {
            Some(fix) => (fix.point, fix.covariance),
            None => (
                estimate.line.point,
                (Matrix3::identity() - u * u.transpose()) * (LINE_STD_M * LINE_STD_M)
                    + u * u.transpose() * (LINE_FREE_M * LINE_FREE_M),
            ),
        };
        let mismatch = estimate.diagnostics.reduced_chi_square();
        let c = if mismatch.is_finite() && mismatch > 1.0 {
            c * mismatch
        } else {
            c
        };
        let delta = level.wrench - a.reference;
        let r = delta.torque - p.coords.cross(&delta.force);
        let fx = skew(&delta.force);
        let tolerance = HOLD_MODEL_TOLERANCE * p.coords.norm() * delta.force.norm();
        let v: Matrix3<f64> = self.noise.residual_covariance(&p) / level.effective_samples.max(1.0)
            + fx * c * fx.transpose()
            + Matrix3::identity() * tolerance * tolerance;
        v.try_inverse().is_some_and(|vi| r.dot(&(vi * r)) <= HOLD_CHI2)
    }

    /// End of stream: every event is closed.
    fn close_all(&mut self) {
        let t_last = self.detector.last_time_secs();
        if let Some(a) = self.active.take() {
            let pre = if a.open_at_start {
                // A stream that never left the contact: differences from its
                // first sample, as the source does inside a collision.
                self.detector.recent(usize::MAX).next().map(|first| Level {
                    wrench: a.reference,
                    samples: 1,
                    effective_samples: 1.0,
                    time_secs: first.time_secs,
                    start_secs: first.time_secs,
                    end_secs: first.time_secs,
                })
            } else {
                a.pre
            };
            let t_end = if a.since_active > 0 && !a.open_at_start {
                self.detector
                    .recent(a.since_active + 1)
                    .next()
                    .map_or(t_last, |x| x.time_secs)
            } else {
                t_last
            };
            self.notify(Notice::Ended {
                id: a.id,
                t_end,
                drop_last: if a.open_at_start { 0 } else { a.since_active },
                drop_hold: false,
                kind: EndKind::OpenAtEnd,
            });
            self.notify_closed(
                BaselineModel {
                    before: pre,
                    after: None,
                },
                Notice::Closed {
                    id: a.id,
                    kind: EndKind::OpenAtEnd,
                    open_at_start: a.open_at_start,
                    held: a.held,
                },
            );
        }
        if let Some(h) = self.held.take() {
            self.close_held(h, t_last, true);
        }
        self.close_all_pending();
    }
}

/// The sample rate from the median interval of a few samples.
fn warmup_rate(samples: &[TimedWrench]) -> f64 {
    let mut dts = [0.0; RATE_WARMUP_SAMPLES];
    let n = samples.len().saturating_sub(1);
    for i in 0..n {
        dts[i] = samples[i + 1].time_secs - samples[i].time_secs;
    }
    let dts = &mut dts[..n];
    dts.sort_by(f64::total_cmp);
    let dt = if n > 0 { dts[n / 2] } else { 0.0 };
    if dt > 0.0 { 1.0 / dt } else { 1000.0 }
}

#[cfg(test)]
#[path = "segmenter_hold_tests.rs"]
mod hold_tests;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{NoiseSampler, Rng};
    use nalgebra::{Point3, Vector3};

    pub(super) fn noise() -> NoiseModel {
        NoiseModel::isotropic(0.05, 0.002).unwrap()
    }

    /// A segmenter with the default settings for a 1 kHz stream of
    /// [`noise`].
    pub(super) fn segmenter() -> Segmenter {
        Segmenter::new(EventConfig::default(), noise(), None, Some(1000.0)).unwrap()
    }

    /// What a consumer of the protocol (module docs) ends up with for one
    /// event.
    #[derive(Debug, Clone, Default)]
    pub(super) struct Event {
        pub(super) id: EventId,
        pub(super) t_start: f64,
        pub(super) samples: Vec<TimedWrench>,
        pub(super) t_end: Option<f64>,
        pub(super) ended: Option<EndKind>,
        pub(super) open_at_start: bool,
        pub(super) held_at: Option<f64>,
        pub(super) merged_into: Option<EventId>,
        pub(super) closed: Option<(EndKind, bool, bool)>,
        pub(super) closed_at: f64,
        /// The detector's time when `Opened` and `Ended` were drained.
        pub(super) opened_at: f64,
        pub(super) ended_at: f64,
        /// The detector's baseline (its reference, during the event) after
        /// the sample that opened it, and after the one that ended it.
        pub(super) level_at_open: Wrench,
        pub(super) level_at_end: Wrench,
        pub(super) baseline: Option<BaselineModel>,
        pub(super) spikes: usize,
    }

    #[derive(Debug, Default)]
    pub(super) struct Outcome {
        pub(super) events: Vec<Event>,
        pub(super) spikes_outside: usize,
        pub(super) clean: Vec<TimedWrench>,
        /// Whether an event was in progress after each pushed sample.
        pub(super) in_event: Vec<bool>,
    }

    impl Event {
        /// Everything but the samples (for messages).
        fn summary(&self) -> String {
            format!(
                "#{} [{:.4}, {:?}] {} samples, ended {:?}, held at {:?}, merged into {:?}, closed {:?} at {:.4}, {} spikes",
                self.id,
                self.t_start,
                self.t_end,
                self.samples.len(),
                self.ended,
                self.held_at,
                self.merged_into,
                self.closed,
                self.closed_at,
                self.spikes
            )
        }
    }

    impl Outcome {
        pub(super) fn summary(&self) -> Vec<String> {
            self.events.iter().map(Event::summary).collect()
        }

        fn event(&mut self, id: EventId) -> &mut Event {
            self.events
                .iter_mut()
                .find(|e| e.id == id)
                .expect("a notice names a known event")
        }

        /// The events that were not merged into another.
        fn kept(&self) -> Vec<&Event> {
            self.events.iter().filter(|e| e.merged_into.is_none()).collect()
        }
    }

    pub(super) fn drain(seg: &mut Segmenter, out: &mut Outcome) {
        let now = seg.detector().last_time_secs();
        while let Some(n) = seg.pop_notice() {
            match n {
                Notice::Opened {
                    id,
                    t_start,
                    lookback,
                    taken_from,
                    open_at_start,
                } => {
                    if let Some(from) = taken_from {
                        out.event(from).samples.retain(|s| s.time_secs < t_start);
                    }
                    let samples: Vec<TimedWrench> = seg.recent(lookback).copied().collect();
                    assert_eq!(samples.len(), lookback);
                    assert!(samples[0].time_secs >= t_start, "{t_start} {:?}", samples[0]);
                    out.events.push(Event {
                        id,
                        t_start,
                        samples,
                        open_at_start,
                        opened_at: now,
                        level_at_open: seg.detector().baseline(),
                        ..Event::default()
                    });
                }
                Notice::Sample { id, sample, .. } => out.event(id).samples.push(sample),
                Notice::Spike { owner, .. } => match owner {
                    Some(id) => out.event(id).spikes += 1,
                    None => out.spikes_outside += 1,
                },
                Notice::Held { id, t_hold, moved } => {
                    let e = out.event(id);
                    let n = e.samples.len();
                    assert!(e.samples[n - moved..].iter().all(|s| s.time_secs >= t_hold));
                    e.held_at = Some(t_hold);
                }
                Notice::Merged { from, into } => {
                    let part = std::mem::take(&mut out.event(from).samples);
                    out.event(from).merged_into = Some(into);
                    out.event(into).samples.extend(part);
                }
                Notice::Ended {
                    id,
                    t_end,
                    drop_last,
                    drop_hold,
                    kind,
                } => {
                    let e = out.event(id);
                    let n = e.samples.len();
                    assert!(e.samples[n - drop_last..].iter().all(|s| s.time_secs > t_end), "{id}");
                    e.samples.truncate(n - drop_last);
                    if drop_hold && let Some(t_hold) = e.held_at {
                        e.samples.retain(|s| s.time_secs < t_hold);
                    }
                    e.samples.retain(|s| s.time_secs <= t_end);
                    e.t_end = Some(t_end);
                    e.ended = Some(kind);
                    e.ended_at = now;
                    e.level_at_end = seg.detector().baseline();
                }
                Notice::Closed {
                    id,
                    kind,
                    open_at_start,
                    held,
                } => {
                    let baseline = seg.closed_baseline(id);
                    let e = out.event(id);
                    assert!(e.closed.is_none());
                    assert_eq!(e.ended, Some(kind));
                    assert_eq!(e.open_at_start, open_at_start);
                    e.closed = Some((kind, open_at_start, held));
                    e.closed_at = now;
                    e.baseline = baseline;
                }
            }
        }
    }

    pub(super) fn segment(seg: &mut Segmenter, samples: &[TimedWrench]) -> Outcome {
        let mut out = Outcome::default();
        for s in samples {
            let sample = Sample::new(s.time_secs, s.wrench);
            out.clean.extend(seg.push(&sample));
            drain(seg, &mut out);
            out.in_event.push(seg.in_event());
        }
        while let Some(s) = seg.finish_next() {
            out.clean.push(s);
            drain(seg, &mut out);
        }
        drain(seg, &mut out);
        assert!(seg.pop_notice().is_none());
        for e in &out.events {
            assert!(e.closed.is_some() || e.merged_into.is_some(), "{}", e.summary());
        }
        out
    }

    /// A stream at 1 kHz: `wrench(t)` (exact) plus the model's noise, plus
    /// spikes of 5 N on x at the given times.
    pub(super) fn stream(seconds: f64, seed: u64, spikes: &[f64], wrench: impl Fn(f64) -> Wrench) -> Vec<TimedWrench> {
        let sampler = NoiseSampler::new(&noise());
        let mut rng = Rng::new(seed);
        (0..(seconds * 1000.0).round() as usize)
            .map(|i| {
                let t = i as f64 * 1e-3;
                let mut w = sampler.add(&mut rng, &wrench(t));
                if spikes.iter().any(|s| ((s - t) * 1000.0).abs() < 0.5) {
                    w.force.x += 5.0;
                }
                TimedWrench::new(t, w)
            })
            .collect()
    }

    pub(super) fn point() -> Point3<f64> {
        Point3::new(0.01, -0.02, 0.15)
    }

    /// A press at `point()` from `t0` to `t1`: `peak` N on a half sine, its
    /// direction turning.
    pub(super) fn press(t: f64, t0: f64, t1: f64, peak: f64) -> Wrench {
        if !(t0..t1).contains(&t) {
            return Wrench::default();
        }
        let load = (std::f64::consts::PI * (t - t0) / (t1 - t0)).sin() * peak;
        let angle = 20.0 * t;
        let f = Vector3::new(0.4 * angle.cos(), 0.4 * angle.sin(), -1.0).normalize() * load;
        Wrench::from_point_force(&point(), &f)
    }

    /// 2.5 s of log: a press from 1.0 to 1.3 s, then the level shifts
    /// (a twist ramped in over 50 ms at 1.5 s), 0.2 s after the press ends.
    pub(super) fn press_then_shift(seed: u64) -> Vec<TimedWrench> {
        let twist = Wrench::new(Vector3::new(2.0, 0.0, 0.0), Vector3::new(0.06, 0.0, 0.0));
        stream(2.5, seed, &[], |t| {
            press(t, 1.0, 1.3, 8.0) + twist * ((t - 1.5) / 0.05).clamp(0.0, 1.0)
        })
    }

    /// Whitened distance of a level from an exact wrench.
    pub(super) fn off(seg: &Segmenter, level: &Level, truth: &Wrench) -> f64 {
        (seg.detector().whitening() * (level.wrench - *truth).to_vector()).norm()
    }

    /// A press between quiet stretches, with a spike inside it and one
    /// outside: one event from its onset to its end, with the samples in
    /// between, its spike, ended by the return, closed once its quiet level
    /// after it is known, measured against the quiet levels on both sides.
    /// The same when the rate is measured.
    #[test]
    fn a_press_is_one_event_between_its_quiet_levels() {
        let samples = stream(3.0, 1, &[0.5, 1.65], |t| press(t, 1.5, 1.8, 8.0));
        let config = EventConfig::default();
        let mut seg = Segmenter::new(config, noise(), None, Some(1000.0)).unwrap();
        assert_eq!(seg.rate_hz(), Some(1000.0));
        assert_eq!(seg.delay_samples(), 3);
        assert_eq!(*seg.config(), config);
        assert_eq!(*seg.noise(), noise());
        assert_eq!(*seg.raw_noise(), noise());
        let out = segment(&mut seg, &samples);
        assert_eq!(seg.spikes(), 2);
        assert_eq!(out.spikes_outside, 1);
        assert_eq!(out.clean.len(), samples.len() - 2);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        assert_eq!(e.spikes, 1);
        assert!((e.t_start - 1.5).abs() < 0.01, "{}", e.t_start);
        let t_end = e.t_end.unwrap();
        assert!((t_end - 1.8).abs() < 0.01, "{t_end}");
        assert_eq!(e.closed, Some((EndKind::Returned, false, false)));
        // Closed once the quiet level after it is known (0.5 s of quiet).
        assert!(
            (e.closed_at - t_end - config.post_baseline_secs).abs() < 0.03,
            "{}",
            e.closed_at
        );
        // Its samples: every clean sample from its onset to its end.
        let want: Vec<TimedWrench> = out
            .clean
            .iter()
            .filter(|s| s.time_secs >= e.t_start && s.time_secs <= t_end)
            .copied()
            .collect();
        assert_eq!(e.samples, want);
        let b = e.baseline.unwrap();
        let (before, after) = (b.before.unwrap(), b.after.unwrap());
        assert!(before.end_secs < e.t_start && after.start_secs > t_end, "{b:?}");
        // At most `baseline_max_secs` (1 s) before, `post_baseline_secs` after.
        assert_eq!(before.samples, 1000, "{b:?}");
        // The detector's reference during the event, and its quiet level
        // right after it, are that robust level of 1000 samples, not its
        // own mean of the 0.1 s before the onset (about 0.25 whitened off).
        let (at_open, at_end) = (
            off(&seg, &before, &e.level_at_open),
            off(&seg, &before, &e.level_at_end),
        );
        assert!(at_open < 1e-9 && at_end < 0.05, "{at_open} {at_end}");
        assert!(before.start_secs > e.t_start - 1.01, "{b:?}");
        assert!((after.samples as f64 - 500.0).abs() <= 3.0, "{b:?}");
        for level in [before, after] {
            assert!(off(&seg, &level, &Wrench::default()) < 0.5, "{level:?}");
        }
        // In an event exactly while it is open (the filter's delay of 3).
        for (i, s) in samples.iter().enumerate() {
            if s.time_secs > e.t_start + 0.02 && s.time_secs < t_end - 0.01 {
                assert!(out.in_event[i], "{i}");
            }
            if s.time_secs < 1.49 || s.time_secs > t_end + 0.03 {
                assert!(!out.in_event[i], "{i}");
            }
        }
        // The rate measured from the first samples: the same.
        let mut measured = Segmenter::new(config, noise(), None, None).unwrap();
        assert_eq!(measured.rate_hz(), None);
        let again = segment(&mut measured, &samples);
        assert!((measured.rate_hz().unwrap() - 1000.0).abs() < 1e-6);
        assert_eq!(again.events.len(), 1);
        assert_eq!(again.events[0].samples, e.samples);
        assert_eq!(again.events[0].baseline, e.baseline);
        // (During the warm-up only the last clean sample is returned.)
        assert_eq!(again.clean[..], out.clean[out.clean.len() - again.clean.len()..]);
    }

    /// A press that holds still for 0.5 s and is then released: one event,
    /// held, its release merged into it, closed as a return. The same on
    /// top of a sensor bias (the event's moments are of the differences
    /// from the level before it).
    #[test]
    fn a_press_and_hold_is_one_event_until_its_release() {
        let bias = Wrench::new(Vector3::new(30.0, -20.0, 50.0), Vector3::new(1.0, 0.5, -2.0));
        for (seed, bias) in [(2, Wrench::default()), (21, bias)] {
            press_and_hold(seed, bias);
        }
    }

    fn press_and_hold(seed: u64, bias: Wrench) {
        let f_hold = Vector3::new(0.4, 0.0, -1.0).normalize() * 6.0;
        let wrench = |t: f64| {
            let s = if (1.0..1.15).contains(&t) {
                (t - 1.0) / 0.15
            } else if (1.15..1.75).contains(&t) {
                1.0
            } else if (1.75..1.9).contains(&t) {
                (1.9 - t) / 0.15
            } else {
                0.0
            };
            // Turning on the way in and out, still while held.
            let turn = if (1.15..1.75).contains(&t) {
                0.0
            } else {
                (1.0 - s) * (30.0 * t).sin()
            };
            let f = Vector3::new(f_hold.x * (1.0 + turn), f_hold.y + 2.0 * turn, f_hold.z) * s;
            Wrench::from_point_force(&point(), &f) + bias
        };
        let samples = stream(3.0, seed, &[1.5], wrench);
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        let kept = out.kept();
        assert_eq!(kept.len(), 1, "{:?}", out.summary());
        let e = kept[0];
        assert!(e.held_at.is_some_and(|t| (t - 1.15).abs() < 0.01), "{}", e.summary());
        // The spike during the hold is the held event's.
        assert_eq!(e.spikes, 1);
        assert_eq!(out.spikes_outside, 0);
        assert_eq!(e.closed, Some((EndKind::Returned, false, true)));
        assert!(
            (e.t_start - 1.0).abs() < 0.02 && (e.t_end.unwrap() - 1.9).abs() < 0.02,
            "{}",
            e.summary()
        );
        assert!(out.events.len() == 1 || out.events.iter().any(|x| x.merged_into == Some(e.id)));
        let b = e.baseline.unwrap();
        assert!(off(&seg, &b.before.unwrap(), &bias) < 0.5);
        assert!(off(&seg, &b.after.unwrap(), &bias) < 0.5);
        // Its samples: every clean sample from onset to release (the
        // release's own included).
        let t_end = e.t_end.unwrap();
        let want: Vec<&TimedWrench> = out
            .clean
            .iter()
            .filter(|s| s.time_secs >= e.t_start && s.time_secs <= t_end)
            .collect();
        assert_eq!(e.samples.iter().collect::<Vec<_>>(), want);
    }

    /// A step to a force with a couple (a pitch of 30 mm: a bias jump, or a
    /// cable that pulls and twists) is no contact holding: the event ends
    /// as a shift, closed at once with the level before it only, and a press
    /// on top of the new level is measured against it.
    #[test]
    fn a_baseline_shift_ends_the_event_and_becomes_the_quiet_level() {
        let twist = Wrench::new(Vector3::new(2.0, 0.0, 0.0), Vector3::new(0.06, 0.0, 0.0));
        let wrench = |t: f64| {
            let s = ((t - 1.0) / 0.05).clamp(0.0, 1.0);
            twist * s + press(t, 2.0, 2.3, 8.0)
        };
        let samples = stream(3.5, 3, &[], wrench);
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 2, "{:?}", out.summary());
        let (shift, on_top) = (&out.events[0], &out.events[1]);
        assert_eq!(shift.closed, Some((EndKind::Shifted, false, false)));
        assert!((shift.t_start - 1.0).abs() < 0.01, "{}", shift.summary());
        // It ends where the wrench reaches its new level.
        assert!((shift.t_end.unwrap() - 1.05).abs() < 0.01, "{}", shift.summary());
        // Closed once the new level has held for about `settle_secs` (0.2 s:
        // three parts of 67 samples at 1 kHz; the last samples of the ramp
        // are within the noise of the level), not before.
        assert!(
            shift.closed_at > 1.05 + 0.15 && shift.closed_at < 1.35,
            "closed when settled: {}",
            shift.closed_at
        );
        let b = shift.baseline.unwrap();
        assert!(b.after.is_none());
        assert!(off(&seg, &b.before.unwrap(), &Wrench::default()) < 0.5);
        assert_eq!(on_top.closed, Some((EndKind::Returned, false, false)));
        assert!(
            (on_top.t_start - 2.0).abs() < 0.01 && (on_top.t_end.unwrap() - 2.3).abs() < 0.01,
            "{}",
            on_top.summary()
        );
        let b = on_top.baseline.unwrap();
        for level in [b.before.unwrap(), b.after.unwrap()] {
            assert!(off(&seg, &level, &twist) < 0.5, "{level:?}");
        }
        // The press is located against the twisted level: its samples less
        // that level are a point contact at `point()`.
        let diffs: Vec<Wrench> = on_top.samples.iter().map(|s| s.wrench - b.at(s.time_secs)).collect();
        let e = lsq::solve(&WrenchMoments::from_wrenches(&diffs), &LsqConfig::new(noise())).unwrap();
        assert!(e.nees(&point()).unwrap() < 25.0, "{:?}", e.point());
    }

    /// A stream that starts inside a moving contact: one event from the
    /// first sample, open at the start, measured against the quiet level
    /// after it; a stream that ends in a press closes it against the level
    /// before it.
    #[test]
    fn streams_that_start_or_end_in_contact() {
        let wrench = |t: f64| {
            if t < 0.3 {
                let load = 6.0 * (1.0 - t / 0.3);
                let f = Vector3::new((25.0 * t).cos(), (25.0 * t).sin(), -2.0).normalize() * load;
                Wrench::from_point_force(&point(), &f)
            } else {
                Wrench::default()
            }
        };
        let samples = stream(1.5, 4, &[], wrench);
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        assert!(e.open_at_start && e.t_start == 0.0, "{}", e.summary());
        assert_eq!(e.closed, Some((EndKind::Returned, true, false)));
        assert!(e.t_end.unwrap() > 0.25 && e.t_end.unwrap() < 0.45, "{}", e.summary());
        let b = e.baseline.unwrap();
        assert!(b.before.is_none());
        assert!(off(&seg, &b.after.unwrap(), &Wrench::default()) < 0.5);

        let samples = stream(1.5, 5, &[], |t| press(t, 1.0, 3.0, 8.0));
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        assert_eq!(e.closed, Some((EndKind::OpenAtEnd, false, false)));
        assert!((e.t_end.unwrap() - 1.499).abs() < 1e-9, "{}", e.summary());
        assert_eq!(e.samples.last().map(|s| s.time_secs), e.t_end);
        let b = e.baseline.unwrap();
        assert!(b.after.is_none());
        assert!(off(&seg, &b.before.unwrap(), &Wrench::default()) < 0.5);

        // A press that ends 10 ms before the stream does: it ends at its
        // last active sample, the quiet samples after it are not its own.
        let samples = stream(1.5, 7, &[], |t| press(t, 1.0, 1.49, 8.0));
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        assert_eq!(e.closed, Some((EndKind::OpenAtEnd, false, false)));
        let t_end = e.t_end.unwrap();
        assert!(t_end < 1.492 && t_end > 1.48, "{}", e.summary());
        assert_eq!(e.samples.last().map(|s| s.time_secs), Some(t_end));
    }

    /// Two presses 50 ms apart are two events; the first waits for its
    /// quiet level after it through the second (500 quiet samples: the 50
    /// between them and 450 after the second).
    #[test]
    fn presses_close_together_are_separate_and_each_gets_its_quiet_levels() {
        let samples = stream(3.0, 8, &[], |t| press(t, 1.0, 1.3, 8.0) + press(t, 1.35, 1.65, 8.0));
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 2, "{:?}", out.summary());
        for (e, (t0, t1)) in out.events.iter().zip([(1.0, 1.3), (1.35, 1.65)]) {
            assert_eq!(e.closed, Some((EndKind::Returned, false, false)), "{}", e.summary());
            assert!(
                (e.t_start - t0).abs() < 0.01 && (e.t_end.unwrap() - t1).abs() < 0.01,
                "{}",
                e.summary()
            );
            let b = e.baseline.unwrap();
            for level in [b.before.unwrap(), b.after.unwrap()] {
                assert!(off(&seg, &level, &Wrench::default()) < 0.5, "{level:?}");
                assert!(
                    level.end_secs < e.t_start || level.start_secs > e.t_end.unwrap(),
                    "{level:?}"
                );
            }
            assert!((b.after.unwrap().samples as f64 - 500.0).abs() <= 3.0, "{b:?}");
        }
        let first = &out.events[0];
        assert!((first.closed_at - 2.1).abs() < 0.02, "{}", first.summary());
    }

    /// Ten taps 60 ms apart: ten events; at most eight wait for their quiet
    /// level after them, so the oldest is closed (with the quiet samples it
    /// has) when the ninth ends.
    #[test]
    fn a_burst_of_taps_closes_the_oldest_waiting_event_early() {
        let taps = |t: f64| {
            (0..10)
                .map(|k| press(t, 1.0 + 0.06 * k as f64, 1.03 + 0.06 * k as f64, 8.0))
                .fold(Wrench::default(), |a, b| a + b)
        };
        let samples = stream(2.5, 9, &[], taps);
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 10, "{:?}", out.summary());
        for e in &out.events {
            assert_eq!(e.closed, Some((EndKind::Returned, false, false)), "{}", e.summary());
            assert!(e.baseline.unwrap().after.is_some(), "{}", e.summary());
        }
        // The baselines of the last closed events stay available after
        // their notices, each its own.
        for e in &out.events {
            assert_eq!(seg.closed_baseline(e.id), e.baseline, "{}", e.summary());
        }
        assert_eq!(seg.closed_baseline(99), None);
        let ninth_end = out.events[8].t_end.unwrap();
        assert!(out.events[0].closed_at < ninth_end + 0.02, "{:?}", out.summary());
        assert!(out.events[1].closed_at > ninth_end + 0.02, "{:?}", out.summary());
    }

    /// A quiet stream shorter than the rate's warm-up: every sample comes
    /// out at the end, at the rate of its median interval; no event.
    /// The start check covers the first 50 ms whole: a stream that starts
    /// in a contact released within 25 ms starts in an event (ended by the
    /// return), and a press 0.2 s after a quiet start has its onset there.
    #[test]
    fn the_start_check_covers_the_first_50_ms() {
        let release = |t: f64| {
            let load = 6.0 * (1.0 - t / 0.025).max(0.0);
            let f = Vector3::new((25.0 * t).cos(), (25.0 * t).sin(), -2.0).normalize() * load;
            Wrench::from_point_force(&point(), &f)
        };
        let samples = stream(1.0, 14, &[], release);
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        assert!(e.open_at_start && e.t_start == 0.0, "{}", e.summary());
        assert_eq!(e.closed, Some((EndKind::Returned, true, false)));
        assert!(e.t_end.unwrap() < 0.1, "{}", e.summary());

        let samples = stream(1.0, 15, &[], |t| press(t, 0.2, 0.5, 8.0));
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        // The onset refined back to the press's start (to the sample: the
        // first sample over the threshold is 2 ms later here), which a
        // quiet start lets it look back to.
        assert!(
            !e.open_at_start && e.t_start > 0.19 && e.t_start <= 0.2005,
            "{}",
            e.summary()
        );
        assert!((e.t_end.unwrap() - 0.5).abs() < 0.01, "{}", e.summary());
    }

    /// An event waiting for its quiet level after it is closed with the
    /// quiet level it has when a new level settles (a baseline shift 0.2 s
    /// after it: its after-level is the old quiet level, from its first
    /// quiet sample on), and when the log pauses for longer than five times
    /// `post_baseline_secs` (at the first sample after the pause).
    #[test]
    fn a_waiting_event_closes_at_a_shift_and_after_a_pause() {
        let samples = press_then_shift(16);
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 2, "{:?}", out.summary());
        let (a, shift) = (&out.events[0], &out.events[1]);
        assert_eq!(a.closed, Some((EndKind::Returned, false, false)), "{}", a.summary());
        assert_eq!(
            shift.closed,
            Some((EndKind::Shifted, false, false)),
            "{}",
            shift.summary()
        );
        assert!(a.closed_at < 1.8 && a.closed_at >= shift.closed_at, "{}", a.summary());
        let after = a.baseline.unwrap().after.unwrap();
        assert!(off(&seg, &after, &Wrench::default()) < 0.5, "{after:?}");
        let t_end = a.t_end.unwrap();
        assert!(
            (after.start_secs - (t_end + 1e-3)).abs() < 1e-9,
            "{after:?} {}",
            a.summary()
        );
        assert!(after.end_secs < 1.5, "{after:?}");

        // A pause from 10.4 s to 13 s, 2.7 s after the press's end.
        let samples: Vec<TimedWrench> = stream(14.0, 17, &[], |t| press(t, 10.0, 10.3, 8.0))
            .into_iter()
            .filter(|s| !(10.4..13.0).contains(&s.time_secs))
            .collect();
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        assert!((e.closed_at - 13.0).abs() < 0.01, "{}", e.summary());
        let after = e.baseline.unwrap().after.unwrap();
        assert!(after.end_secs <= 13.0 && after.samples < 110, "{after:?}");
    }

    /// A stream that starts inside a moving contact stays one event when
    /// the wrench passes back by its first level for a while (the
    /// detector, whose reference is that level, sees a return there): it
    /// ends at the release, not at the pass.
    #[test]
    fn a_start_in_contact_ends_at_the_release_not_at_its_first_level() {
        let f0 = Vector3::new(0.0, 0.0, -6.0);
        let wrench = |t: f64| {
            let f = if t < 0.01 || (0.1..0.15).contains(&t) {
                f0
            } else if t < 0.5 {
                let a = 0.6 * (40.0 * (t - 0.01)).sin();
                Vector3::new(6.0 * a.sin(), 3.0 * a, -6.0 * a.cos())
            } else {
                f0 * (1.0 - (t - 0.5) / 0.05).max(0.0)
            };
            Wrench::from_point_force(&point(), &f)
        };
        let samples = stream(1.5, 18, &[], wrench);
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        assert!(e.open_at_start, "{}", e.summary());
        assert!(e.t_end.unwrap() > 0.5 && e.t_end.unwrap() < 0.6, "{}", e.summary());
    }

    /// A way in that turns about a point (so its fit has one) and then
    /// settles with a couple of 5 mN·m along the force come in at its end
    /// (2.5 σ of one torque sample, 34 σ of the settled level): not a
    /// contact holding but a shift (a cable that catches and twists; a
    /// couple across the force would look like a shifted point). Without
    /// the couple the same stream holds.
    #[test]
    fn a_level_off_the_contacts_line_is_a_shift_not_a_hold() {
        // Near the sensor's origin the hold test's model tolerance (1 % of
        // |p| |f|, 0.7 mN·m here) is below a single sample's torque noise
        // (2 mN·m), so the settled level's own noise (0.15 mN·m over its
        // 190 effective samples) decides.
        let p = Point3::new(0.01, -0.005, 0.005);
        let f_end = Vector3::new(0.0, 0.0, -6.0);
        for (couple, held) in [(Vector3::new(0.0, 0.0, 0.005), false), (Vector3::zeros(), true)] {
            let wrench = |t: f64| {
                if t < 1.0 {
                    return Wrench::default();
                }
                let s = ((t - 1.0) / 0.15).min(1.0);
                let turn = (1.0 - s) * (30.0 * t).sin();
                let f = Vector3::new(4.0 * turn, 2.0 * turn, f_end.z) * s;
                let mut w = Wrench::from_point_force(&p, &f);
                // The couple comes in with the last 10 ms of the way in.
                w.torque += couple * ((t - 1.14) / 0.01).clamp(0.0, 1.0);
                w
            };
            let samples = stream(2.5, 19, &[], wrench);
            let mut seg = segmenter();
            let out = segment(&mut seg, &samples);
            let e = &out.events[0];
            assert_eq!(e.held_at.is_some(), held, "{:?}", out.summary());
            if !held {
                assert_eq!(e.closed, Some((EndKind::Shifted, false, false)), "{}", e.summary());
            }
        }
    }

    /// The rate-dependent sizes (`configure`): the settle time is
    /// `settle_secs`, capped at the look-back buffer (three parts of at
    /// most a third of it); a stream that starts in contact is decided on
    /// its first 50 ms, and on at least 24 samples (three parts of 8) at low
    /// rates; the spike filter's delay is `⌊spike_max_secs · rate⌋` samples
    /// (at least 1, at most `spike_max_samples`); the rate comes from the
    /// first 16 samples' intervals when it is not given.
    #[test]
    fn the_sizes_follow_the_rate_and_the_settings() {
        let twist = Wrench::new(Vector3::new(2.0, 0.0, 0.0), Vector3::new(0.06, 0.0, 0.0));
        let shift = |t: f64| twist * ((t - 1.0) / 0.05).clamp(0.0, 1.0);
        let samples = stream(2.5, 11, &[], shift);
        // 0.6 s asked, a buffer of 300 samples: three parts of 100.
        let config = EventConfig {
            settle_secs: 0.6,
            max_lookback_samples: 300,
            ..EventConfig::default()
        };
        let mut seg = Segmenter::new(config, noise(), None, Some(1000.0)).unwrap();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        assert_eq!(e.closed, Some((EndKind::Shifted, false, false)));
        assert!(e.closed_at > 1.05 + 0.25 && e.closed_at < 1.05 + 0.4, "{}", e.summary());
        // The smallest buffer that holds the settle window still ends the
        // shift, at its own settle time; a smaller one is refused by name.
        let config = EventConfig {
            max_lookback_samples: MIN_LOOKBACK_SAMPLES,
            ..EventConfig::default()
        };
        let mut seg = Segmenter::new(config, noise(), None, Some(1000.0)).unwrap();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        let e = &out.events[0];
        assert_eq!(e.closed, Some((EndKind::Shifted, false, false)), "{}", e.summary());
        assert!(e.closed_at > 1.05 && e.closed_at < 1.05 + 0.1, "{}", e.summary());
        let config = EventConfig {
            max_lookback_samples: MIN_LOOKBACK_SAMPLES - 1,
            ..EventConfig::default()
        };
        match Segmenter::new(config, noise(), None, None) {
            Err(CoreError::InvalidConfig { name, .. }) => assert_eq!(name, "max_lookback_samples"),
            other => panic!("{:?}", other.map(|_| ())),
        }

        // Starting in contact: decided after 50 samples at 1 kHz, 24 at 250 Hz.
        let moving = |t: f64| {
            let f = Vector3::new((25.0 * t).cos(), (25.0 * t).sin(), -2.0).normalize() * 6.0;
            Wrench::from_point_force(&point(), &f)
        };
        for (rate, decided_after) in [(1000.0, 50), (250.0, 24)] {
            let samples: Vec<TimedWrench> = stream(0.5, 12, &[], moving)
                .into_iter()
                .filter(|s| ((s.time_secs * rate).round() - s.time_secs * rate).abs() < 1e-6)
                .collect();
            let mut seg = Segmenter::new(EventConfig::default(), noise(), None, Some(rate)).unwrap();
            let out = segment(&mut seg, &samples);
            let e = &out.events[0];
            assert!(e.open_at_start, "{}", e.summary());
            let expected = samples[decided_after - 1].time_secs;
            assert!((e.opened_at - expected).abs() < 1e-9, "{rate} Hz: {}", e.summary());
            assert_eq!(e.samples.len(), samples.len(), "{rate} Hz: every sample is the event's");
        }

        // The spike filter's delay and the measured rate.
        for (rate, delay) in [(1000.0, 3), (400.0, 2), (250.0, 1)] {
            let samples: Vec<TimedWrench> = (0..40)
                .map(|i| TimedWrench::new(i as f64 / rate, Wrench::default()))
                .collect();
            let mut seg = Segmenter::new(EventConfig::default(), noise(), None, None).unwrap();
            let out = segment(&mut seg, &samples);
            assert!((seg.rate_hz().unwrap() - rate).abs() < 1e-6, "{rate} Hz");
            assert_eq!(seg.delay_samples(), delay, "{rate} Hz");
            assert!(out.events.is_empty());
            let given = Segmenter::new(EventConfig::default(), noise(), None, Some(rate)).unwrap();
            assert_eq!(given.delay_samples(), delay, "{rate} Hz, given");
        }
    }

    #[test]
    fn a_short_stream_is_measured_and_passed_through() {
        let samples = stream(0.01, 6, &[], |_| Wrench::default());
        let mut seg = Segmenter::new(EventConfig::default(), noise(), None, None).unwrap();
        let out = segment(&mut seg, &samples);
        assert!(out.events.is_empty());
        assert_eq!(seg.recent(100).count(), 10);
        let custom = EventConfig {
            settle_secs: 0.3,
            ..EventConfig::default()
        };
        let other = Segmenter::new(custom, noise(), None, None).unwrap();
        assert_eq!(other.config(), &custom);
        // The newest samples, newest first: the recent ones reversed.
        let newest: Vec<TimedWrench> = seg.newest(4).copied().collect();
        let mut recent: Vec<TimedWrench> = seg.recent(4).copied().collect();
        recent.reverse();
        assert_eq!(newest, recent);
        assert_eq!(newest[0], samples[9]);
        assert!((seg.rate_hz().unwrap() - 1000.0).abs() < 1e-6);
        assert_eq!(warmup_rate(&samples[..1]), 1000.0);
        let slow: Vec<TimedWrench> = (0..5)
            .map(|i| TimedWrench::new(i as f64 * 0.25, Wrench::default()))
            .collect();
        assert_eq!(warmup_rate(&slow), 4.0);
        // The median interval, not the mean: intervals 1, 2, 3, 4, 100 s.
        let jitter: Vec<TimedWrench> = [0.0, 1.0, 3.0, 6.0, 10.0, 110.0]
            .iter()
            .map(|t| TimedWrench::new(*t, Wrench::default()))
            .collect();
        assert_eq!(warmup_rate(&jitter), 1.0 / 3.0);
        assert_eq!(warmup_rate(&jitter[..0]), 1000.0);
        // No sample: no rate, no event, and finishing again changes nothing.
        let mut seg = Segmenter::new(EventConfig::default(), noise(), None, None).unwrap();
        assert!(segment(&mut seg, &[]).events.is_empty());
        assert_eq!(seg.rate_hz(), None);
        assert!(seg.finish_next().is_none() && seg.pop_notice().is_none());
        assert_eq!(seg.rate_hz(), None);
        // 30 ms inside a moving contact (shorter than the 50 ms start
        // check): decided at the end, one event open at both ends.
        let moving = |t: f64| {
            let f = Vector3::new((25.0 * t).cos(), (25.0 * t).sin(), -2.0).normalize() * 6.0;
            Wrench::from_point_force(&point(), &f)
        };
        let samples = stream(0.03, 13, &[], moving);
        let mut seg = Segmenter::new(EventConfig::default(), noise(), None, None).unwrap();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{:?}", out.summary());
        assert_eq!(out.events[0].closed, Some((EndKind::OpenAtEnd, true, false)));
        assert_eq!(out.events[0].samples.len(), 30);
        // With a low-pass filter the detector sees the filtered noise.
        let lp = LowPass::first_order(50.0, 1000.0).unwrap();
        let seg = Segmenter::new(EventConfig::default(), noise(), Some(lp), Some(1000.0)).unwrap();
        assert_eq!(*seg.noise(), lp.filtered_noise(&noise()));
        assert_eq!(*seg.detector().noise(), lp.filtered_noise(&noise()));
        assert_eq!(*seg.raw_noise(), noise());
    }
}
