//! Online contact event detection: onset and end of a contact in a wrench
//! stream, O(1) per sample and allocation-free after [`EventDetector::new`].
//!
//! # Statistic
//! For each sample `w = [f; m]` and the current baseline `b`, the detector
//! computes the noise-normalised deviation (Mahalanobis radius)
//!
//! ```text
//! d = √( (w - b)ᵀ Σ⁻¹ (w - b) / (1 + 1/n_b) )
//! ```
//!
//! with `Σ` the 6×6 covariance of one sample ([`NoiseModel`]) and `n_b` the
//! effective number of samples averaged into `b` (the `1 + 1/n_b` accounts
//! for the baseline's own noise). With no contact `d²` follows χ²(6), so
//! `d` is *not* a one-axis sigma: its median is 2.3, `P(d > 5) = 3.4·10⁻⁴`,
//! `P(d > 6) = 2.8·10⁻⁶`, `P(d > 7) = 7.5·10⁻⁹` per sample. The whitening uses
//! the Cholesky factor `Σ = L Lᵀ`, `d² ∝ |L⁻¹ (w - b)|²`.
//!
//! # Thresholds, hysteresis, debounce
//! * A sample with `d > onset_sigma` starts a *candidate* event.
//! * A sample is *active* when `d > onset_sigma`, or when `d > end_sigma`
//!   and the previous sample also had `d > end_sigma` (`end_sigma <
//!   onset_sigma`: hysteresis, so a contact that fades below the onset level
//!   is not cut). The pair rule matters at high rates: 3.4·10⁻⁴ of quiet
//!   samples exceed 5, so at 7 kHz (350 samples per 50 ms debounce window)
//!   an isolated noise sample would move 11 % of the event ends up to
//!   `min_quiet_secs` late; two in a row happen with probability 1.2·10⁻⁷
//!   per sample (4·10⁻⁵ per window).
//! * The event ends when no sample has been active for `min_quiet_secs`
//!   (debounce: the ringing of an impact, which crosses zero, stays one
//!   event). Its end time is the time of the **last active sample**, not the
//!   time the end was decided.
//! * A candidate becomes an event (and [`DetectorStatus::Onset`] is
//!   reported) once an active sample lies `min_duration_secs` or more after
//!   the candidate's first sample (the first one over `onset_sigma`; the
//!   refined onset is earlier, but measuring from it would let the refinement
//!   lengthen a spike). Candidates that fall quiet before that (spikes,
//!   single-sample glitches, bursts shorter than `min_duration_secs`) are
//!   dropped silently: the detector keeps reporting [`DetectorStatus::Quiet`]
//!   for them. So `Onset` is reported about `min_duration_secs` after the
//!   contact became visible (5 ms by default), and its `lookback` counts
//!   every sample since the refined onset.
//!
//! # Onset refinement (CUSUM)
//! The first sample over `onset_sigma` is late: the force has been rising
//! for a while. At that sample the detector takes the whitened direction of
//! the deviation `u = L⁻¹(w - b)/|L⁻¹(w - b)|` and projects every buffered
//! sample on it, `zⱼ = uᵀ L⁻¹ (wⱼ - b)` (`N(0,1)` before the contact). The
//! change point is the maximiser of the backward cumulative sum
//!
//! ```text
//! k* = argmax_k Σ_{j=k..n} (zⱼ - ν),    ν = 1
//! ```
//!
//! the maximum-likelihood change time of the CUSUM test with reference
//! drift `ν` (Page 1954; Basseville & Nikiforov 1993, §2.2). Before the
//! change the sum falls by about `ν` per sample, so the search stops after
//! it has fallen 30 units below its best value, at the previous event's last
//! active sample, or at the ring buffer's oldest sample
//! (`max_lookback_samples`). The search runs twice: first against the
//! tracked baseline `b` (which may have absorbed part of a slow onset), then
//! against the clean mean of the window before the first change point. This
//! bounded O(lookback) work is done once per candidate, on its first sample.
//!
//! # Baseline
//! While quiet, the baseline tracks slow drift with an exponential average
//! of time constant `baseline_secs` (a plain running mean during the first
//! samples); each update is clipped to a Mahalanobis radius of `end_sigma`
//! so outliers cannot drag it. It is frozen from the candidate's first
//! sample on. At the refined onset the event's baseline is recomputed as
//! the mean of the buffered samples in `[t_onset - baseline_secs, t_onset)`
//! (and after the previous event's last active sample), i.e. strictly
//! **before** the contact, so the slow start of a press does not leak into
//! it; when the ring buffer holds fewer than 3 such samples the tracked
//! average is used instead. [`EventDetector::baseline_samples`] gives the
//! number of samples behind the baseline (for its uncertainty `Σ / n_b`).
//!
//! # Limits
//! * An event ends only when the wrench returns to within `end_sigma` of
//!   its pre-contact baseline: a permanent offset (a cable that stays
//!   pulled, a bias jump) keeps the event open until the end of the log.
//! * Non-finite samples and samples whose time does not increase are
//!   ignored (the status of the previous sample is repeated).
//! * The first 5 samples only train the baseline (no onset can fire).
//!
//! # References
//! * E. S. Page, "Continuous inspection schemes", Biometrika 41, 1954.
//! * M. Basseville, I. V. Nikiforov, *Detection of Abrupt Changes: Theory
//!   and Application*, Prentice Hall, 1993.

use nalgebra::{Matrix6, Vector6};

use super::config::EventConfig;
use crate::error::{CoreError, Result};
use crate::noise::NoiseModel;
use crate::sample::TimedWrench;
use crate::wrench::Wrench;

/// Samples that only train the baseline before any onset can fire.
const WARMUP_SAMPLES: usize = 5;
/// CUSUM reference drift `ν` (in units of the whitened noise).
const CUSUM_DRIFT: f64 = 1.0;
/// The backward CUSUM search stops this far below its best value.
const CUSUM_STOP: f64 = 30.0;
/// Fewest pre-onset samples for a windowed baseline.
const MIN_WINDOW_BASELINE: usize = 3;

/// What one pushed sample meant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DetectorStatus {
    /// No contact (also while a candidate is not yet confirmed).
    Quiet,
    /// A contact was confirmed with this sample.
    Onset {
        /// Refined onset time (s): the time of the first sample of the event.
        onset_time_secs: f64,
        /// The wrench baseline from before the onset.
        baseline: Wrench,
        /// How many already-pushed samples (including this one) belong to
        /// the event, capped at the ring buffer's capacity; they are
        /// available from [`EventDetector::recent`].
        lookback: usize,
    },
    /// Inside a confirmed contact.
    InContact,
    /// The contact ended (decided `min_quiet_secs` after its last active
    /// sample; the samples pushed since then are quiet).
    End {
        /// Time (s) of the last active sample of the event.
        end_time_secs: f64,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    Quiet,
    Candidate,
    Contact,
}

/// Online contact event detector (see the module docs). Allocates its ring
/// buffer once in [`EventDetector::new`]; [`EventDetector::push`] is O(1)
/// except on a candidate's first sample (bounded O(`max_lookback_samples`)),
/// never allocates and never panics.
#[derive(Debug, Clone)]
pub struct EventDetector {
    config: EventConfig,
    noise: NoiseModel,
    whitening: Matrix6<f64>,
    ring: Vec<TimedWrench>,
    head: usize,
    len: usize,
    state: State,
    tracked: Vector6<f64>,
    tracked_count: usize,
    tracked_n_eff: f64,
    reference: Vector6<f64>,
    reference_n: f64,
    onset_time_secs: f64,
    last_active_secs: f64,
    first_active_secs: f64,
    quiet_since_secs: f64,
    event_len: usize,
    last_time_secs: f64,
    last_distance: f64,
    last_active: bool,
    previous_over: bool,
}

impl EventDetector {
    /// A detector for a stream whose samples have noise `noise`.
    ///
    /// # Errors
    /// Invalid settings ([`EventConfig::validate`]), or a noise covariance
    /// without a Cholesky factor.
    pub fn new(config: EventConfig, noise: NoiseModel) -> Result<Self> {
        config.validate()?;
        let chol = noise.covariance().cholesky().ok_or(CoreError::NotPositiveDefinite {
            what: "noise covariance",
        })?;
        let whitening = chol.l().try_inverse().ok_or(CoreError::NotPositiveDefinite {
            what: "noise covariance",
        })?;
        let empty = TimedWrench::new(0.0, Wrench::default());
        Ok(Self {
            config,
            noise,
            whitening,
            ring: vec![empty; config.max_lookback_samples],
            head: 0,
            len: 0,
            state: State::Quiet,
            tracked: Vector6::zeros(),
            tracked_count: 0,
            tracked_n_eff: 0.0,
            reference: Vector6::zeros(),
            reference_n: 0.0,
            onset_time_secs: f64::NAN,
            last_active_secs: f64::NAN,
            first_active_secs: f64::NAN,
            quiet_since_secs: f64::NEG_INFINITY,
            event_len: 0,
            last_time_secs: f64::NEG_INFINITY,
            last_distance: 0.0,
            last_active: false,
            previous_over: false,
        })
    }

    /// The settings.
    pub fn config(&self) -> &EventConfig {
        &self.config
    }

    /// The noise model of the statistic.
    pub fn noise(&self) -> &NoiseModel {
        &self.noise
    }

    /// The current quiet-level estimate: the tracked baseline while quiet,
    /// the frozen pre-onset baseline during a (candidate) event.
    pub fn baseline(&self) -> Wrench {
        Wrench::from_vector(&self.current_baseline())
    }

    /// Effective number of samples averaged into [`Self::baseline`]: its
    /// noise covariance is about `Σ / baseline_samples()`.
    pub fn baseline_samples(&self) -> f64 {
        match self.state {
            State::Quiet => self.tracked_n_eff,
            _ => self.reference_n,
        }
    }

    /// Whether the detector is inside a confirmed contact.
    pub fn in_contact(&self) -> bool {
        self.state == State::Contact
    }

    /// The Mahalanobis radius `d` of the last accepted sample.
    pub fn last_distance(&self) -> f64 {
        self.last_distance
    }

    /// Whether the last accepted sample was active (module docs: `d >
    /// onset_sigma`, or `d > end_sigma` twice in a row).
    pub fn last_was_active(&self) -> bool {
        self.last_active
    }

    /// The last `count` accepted samples (at most the buffer's content),
    /// oldest first. With `count` = the `lookback` of an `Onset`, these are
    /// the event's samples so far.
    pub fn recent(&self, count: usize) -> impl Iterator<Item = &TimedWrench> + Clone + '_ {
        let count = count.min(self.len);
        let cap = self.ring.len();
        (0..count).map(move |i| &self.ring[super::ring::wrap(self.head + cap - count + i, cap)])
    }

    /// The whitening matrix `L⁻¹` (`Σ = L Lᵀ`, the noise covariance of the
    /// statistic): `L⁻¹ w` has unit covariance when `w` is noise.
    pub fn whitening(&self) -> &Matrix6<f64> {
        &self.whitening
    }

    /// Whether a candidate onset is pending (not yet confirmed).
    pub fn in_candidate(&self) -> bool {
        self.state == State::Candidate
    }

    /// The reference level of the statistic (the tracked baseline while
    /// quiet, the frozen pre-onset level during a (candidate) event), as a
    /// vector `[f; m]`.
    pub fn reference(&self) -> Vector6<f64> {
        self.current_baseline()
    }

    /// The time (s) of the last accepted sample.
    pub fn last_time_secs(&self) -> f64 {
        self.last_time_secs
    }

    /// Ends any (candidate) event and restarts quiet tracking at `level`,
    /// averaged over `samples` samples, as of `since_secs`: the onset
    /// refinement never looks back before that time. Used when the quiet
    /// level moved (a persistent load, a held contact) or a stationary level
    /// ended an event.
    pub fn rebase(&mut self, level: &Wrench, samples: f64, since_secs: f64) {
        self.state = State::Quiet;
        self.tracked = level.to_vector();
        self.tracked_count = self.tracked_count.max(WARMUP_SAMPLES);
        self.tracked_n_eff = samples.max(1.0);
        self.reference = self.tracked;
        self.reference_n = self.tracked_n_eff;
        self.quiet_since_secs = since_secs;
        self.previous_over = false;
        self.last_active = false;
    }

    /// The last `count` accepted samples (at most the buffer's content),
    /// newest first.
    pub fn newest(&self, count: usize) -> impl Iterator<Item = &TimedWrench> + '_ {
        (0..count.min(self.len)).map(move |i| self.back(i))
    }

    /// Replaces the frozen reference level of the (candidate or confirmed)
    /// event with a better estimate averaged over `samples` samples (the
    /// segmenter's robust level before the onset); the end test uses it.
    pub fn set_reference(&mut self, level: &Wrench, samples: f64) {
        if self.state != State::Quiet {
            self.reference = level.to_vector();
            self.reference_n = samples.max(1.0);
        }
    }

    /// Clears all state (baseline, buffer, event) but keeps the settings.
    pub fn reset(&mut self) {
        self.head = 0;
        self.len = 0;
        self.state = State::Quiet;
        self.tracked_count = 0;
        self.tracked_n_eff = 0.0;
        self.quiet_since_secs = f64::NEG_INFINITY;
        self.last_time_secs = f64::NEG_INFINITY;
        self.last_distance = 0.0;
        self.last_active = false;
        self.previous_over = false;
    }

    fn current_baseline(&self) -> Vector6<f64> {
        match self.state {
            State::Quiet => self.tracked,
            _ => self.reference,
        }
    }

    fn status_without_sample(&self) -> DetectorStatus {
        match self.state {
            State::Contact => DetectorStatus::InContact,
            _ => DetectorStatus::Quiet,
        }
    }

    /// The `i`-th newest buffered sample (0 = newest).
    fn back(&self, i: usize) -> &TimedWrench {
        let cap = self.ring.len();
        &self.ring[super::ring::wrap(self.head + cap - 1 - i, cap)]
    }

    /// Feeds one sample (in time order) and says what it meant.
    pub fn push(&mut self, sample: impl Into<TimedWrench>) -> DetectorStatus {
        let sample: TimedWrench = sample.into();
        let t = sample.time_secs;
        let v = sample.wrench.to_vector();
        if !(t.is_finite() && v.iter().all(|x| x.is_finite())) || t <= self.last_time_secs {
            return self.status_without_sample();
        }
        let dt = t - self.last_time_secs;
        self.last_time_secs = t;
        let cap = self.ring.len();
        self.ring[self.head] = sample;
        self.head = super::ring::next(self.head, cap);
        self.len = (self.len + 1).min(cap);

        if self.tracked_count == 0 {
            self.tracked = v;
            self.tracked_count = 1;
            self.tracked_n_eff = 1.0;
            self.last_distance = 0.0;
            self.last_active = false;
            return DetectorStatus::Quiet;
        }
        let baseline = self.current_baseline();
        let n_b = self.baseline_samples().max(1.0);
        let whitened = self.whitening * (v - baseline);
        let d = (whitened.norm_squared() / (1.0 + 1.0 / n_b)).sqrt();
        self.last_distance = d;
        let over = d > self.config.end_sigma;
        let active = d > self.config.onset_sigma || (over && self.previous_over);
        self.previous_over = over;
        self.last_active = active;

        match self.state {
            State::Quiet => {
                if self.tracked_count >= WARMUP_SAMPLES && d > self.config.onset_sigma {
                    self.start_candidate();
                    self.last_active_secs = t;
                    self.first_active_secs = t;
                    self.maybe_confirm()
                } else {
                    self.track(&v, d, dt);
                    DetectorStatus::Quiet
                }
            }
            State::Candidate => {
                self.event_len = (self.event_len + 1).min(cap);
                if active {
                    self.last_active_secs = t;
                }
                if t - self.last_active_secs >= self.config.min_quiet_secs {
                    // Too short: a spike. Drop it, resume tracking.
                    self.state = State::Quiet;
                    DetectorStatus::Quiet
                } else {
                    self.maybe_confirm()
                }
            }
            State::Contact => {
                if active {
                    self.last_active_secs = t;
                    DetectorStatus::InContact
                } else if t - self.last_active_secs >= self.config.min_quiet_secs {
                    self.state = State::Quiet;
                    self.tracked = self.reference;
                    self.tracked_n_eff = self.reference_n.max(1.0);
                    self.quiet_since_secs = self.last_active_secs;
                    DetectorStatus::End {
                        end_time_secs: self.last_active_secs,
                    }
                } else {
                    DetectorStatus::InContact
                }
            }
        }
    }

    fn maybe_confirm(&mut self) -> DetectorStatus {
        if self.last_active_secs - self.first_active_secs >= self.config.min_duration_secs {
            self.state = State::Contact;
            DetectorStatus::Onset {
                onset_time_secs: self.onset_time_secs,
                baseline: Wrench::from_vector(&self.reference),
                lookback: self.event_len,
            }
        } else {
            DetectorStatus::Quiet
        }
    }

    /// Drift tracking while quiet: running mean, then an exponential average
    /// of time constant `baseline_secs`, each step clipped to `end_sigma`.
    fn track(&mut self, v: &Vector6<f64>, d: f64, dt: f64) {
        let alpha_tau = if dt.is_finite() && dt > 0.0 {
            -(-dt / self.config.baseline_secs).exp_m1()
        } else {
            0.0
        };
        let k = self.tracked_count as f64;
        let alpha = (1.0 / (k + 1.0)).max(alpha_tau).clamp(0.0, 1.0);
        let clip = if d > self.config.end_sigma {
            self.config.end_sigma / d
        } else {
            1.0
        };
        self.tracked += alpha * clip * (v - self.tracked);
        self.tracked_count = self.tracked_count.saturating_add(1);
        let stationary = if alpha > 0.0 {
            (2.0 - alpha) / alpha
        } else {
            f64::INFINITY
        };
        self.tracked_n_eff = (k + 1.0).min(stationary);
    }

    /// A candidate starts at the newest sample: refine its onset backward
    /// (CUSUM) and take the baseline from before it.
    fn start_candidate(&mut self) {
        // Pass 1 against the tracked baseline (which may have absorbed some
        // of a slow onset), pass 2 against the clean window before pass 1's
        // change point.
        let (mut reference, mut reference_n) = (self.tracked, self.tracked_n_eff.max(1.0));
        let mut best_k = 0;
        for _ in 0..2 {
            best_k = self.change_point(&reference);
            if let Some((mean, n)) = self.window_mean(best_k) {
                reference = mean;
                reference_n = n;
            }
        }
        self.reference = reference;
        self.reference_n = reference_n;
        self.onset_time_secs = self.back(best_k).time_secs;
        self.event_len = best_k + 1;
        self.state = State::Candidate;
    }

    /// CUSUM change point (index back from the newest sample) of the shift
    /// from `reference` along the whitened direction of the newest sample.
    fn change_point(&self, reference: &Vector6<f64>) -> usize {
        let newest = self.whitening * (self.back(0).wrench.to_vector() - reference);
        let norm = newest.norm();
        if norm.is_nan() || norm <= 0.0 {
            return 0;
        }
        // z_j = uᵀ L⁻¹ (w_j - b), u = newest / |newest|.
        let row = (newest / norm).transpose() * self.whitening;
        let mut sum = 0.0;
        let mut best = f64::NEG_INFINITY;
        let mut best_k = 0;
        for k in 0..self.len {
            let s = self.back(k);
            if s.time_secs <= self.quiet_since_secs {
                break;
            }
            let z = (row * (s.wrench.to_vector() - reference))[0];
            sum += z - CUSUM_DRIFT;
            if sum > best {
                best = sum;
                best_k = k;
            }
            if sum < best - CUSUM_STOP {
                break;
            }
        }
        best_k
    }

    /// Mean of the buffered samples strictly before the `k`-th newest, within
    /// `baseline_secs` of it and after the previous event; `None` with fewer
    /// than `MIN_WINDOW_BASELINE` of them.
    fn window_mean(&self, k: usize) -> Option<(Vector6<f64>, f64)> {
        let from = self.back(k).time_secs - self.config.baseline_secs;
        let mut acc = Vector6::zeros();
        let mut n = 0usize;
        for j in (k + 1)..self.len {
            let s = self.back(j);
            if s.time_secs < from || s.time_secs <= self.quiet_since_secs {
                break;
            }
            acc += s.wrench.to_vector();
            n += 1;
        }
        (n >= MIN_WINDOW_BASELINE).then(|| (acc / n as f64, n as f64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Sample;
    use nalgebra::Vector3;

    /// Deterministic uniform noise in [-a, a] (variance a²/3): enough for
    /// unit tests; the Gaussian generator lives in the integration tests.
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    fn noise() -> NoiseModel {
        NoiseModel::isotropic(0.05, 0.002).unwrap()
    }

    fn noisy(rng: &mut Lcg, w: Wrench) -> Wrench {
        let a_f = 0.05 * 3f64.sqrt();
        let a_m = 0.002 * 3f64.sqrt();
        Wrench::new(
            w.force + Vector3::new(rng.next(), rng.next(), rng.next()) * a_f,
            w.torque + Vector3::new(rng.next(), rng.next(), rng.next()) * a_m,
        )
    }

    fn run(
        det: &mut EventDetector,
        signal: impl Fn(f64) -> Wrench,
        n: usize,
        rate: f64,
    ) -> Vec<(usize, DetectorStatus)> {
        let mut rng = Lcg(7);
        let bias = Wrench::new(Vector3::new(1.0, -2.0, 3.0), Vector3::new(0.1, 0.0, -0.05));
        let mut out = Vec::new();
        for i in 0..n {
            let t = i as f64 / rate;
            let s = Sample::new(t, noisy(&mut rng, bias + signal(t)));
            let st = det.push(s);
            if st != DetectorStatus::Quiet && st != DetectorStatus::InContact {
                out.push((i, st));
            }
        }
        out
    }

    #[test]
    fn a_step_press_is_one_event_with_onset_and_end_on_the_step() {
        let mut det = EventDetector::new(EventConfig::default(), noise()).unwrap();
        let press = |t: f64| {
            if (0.5..1.0).contains(&t) {
                Wrench::from_point_force(&nalgebra::Point3::new(0.0, 0.0, 0.1), &Vector3::new(0.0, 0.0, -2.0))
            } else {
                Wrench::default()
            }
        };
        let ev = run(&mut det, press, 2000, 1000.0);
        assert_eq!(ev.len(), 2, "{ev:?}");
        match ev[0].1 {
            DetectorStatus::Onset {
                onset_time_secs,
                baseline,
                lookback,
            } => {
                assert!((onset_time_secs - 0.5).abs() < 1.5e-3, "{onset_time_secs}");
                assert!((baseline.force - Vector3::new(1.0, -2.0, 3.0)).norm() < 0.05);
                assert_eq!(lookback, ev[0].0 - 500 + 1);
            }
            other => panic!("{other:?}"),
        }
        match ev[1].1 {
            DetectorStatus::End { end_time_secs } => assert!((end_time_secs - 0.999).abs() < 1.5e-3),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_single_spike_is_dropped() {
        let mut det = EventDetector::new(EventConfig::default(), noise()).unwrap();
        let spike = |t: f64| {
            if (0.5..0.5005).contains(&t) {
                Wrench::new(Vector3::new(5.0, 0.0, 0.0), Vector3::zeros())
            } else {
                Wrench::default()
            }
        };
        assert!(run(&mut det, spike, 1000, 1000.0).is_empty());
    }

    #[test]
    fn non_finite_and_repeated_samples_are_ignored() {
        let mut det = EventDetector::new(EventConfig::default(), noise()).unwrap();
        let mut w = Wrench::default();
        assert_eq!(det.push(Sample::new(0.0, w)), DetectorStatus::Quiet);
        w.force.x = f64::NAN;
        assert_eq!(det.push(Sample::new(0.001, w)), DetectorStatus::Quiet);
        assert_eq!(det.push(Sample::new(0.0, Wrench::default())), DetectorStatus::Quiet);
        assert_eq!(det.recent(10).count(), 1);
    }

    #[test]
    fn bad_settings_are_rejected() {
        let mut c = EventConfig {
            end_sigma: 8.0,
            ..EventConfig::default()
        };
        assert!(c.validate().is_err());
        c = EventConfig {
            max_lookback_samples: 1,
            ..EventConfig::default()
        };
        assert!(EventDetector::new(c, noise()).is_err());
        c = EventConfig {
            baseline_secs: f64::NAN,
            ..EventConfig::default()
        };
        assert!(c.validate().is_err());
    }

    /// Samples at 1024 Hz (times exact in binary, so no time comparison of
    /// the rules is a floating-point tie).
    const RATE: f64 = 1024.0;

    /// The noise of `noise()` in units of its standard deviation: `s` (six
    /// whitened units) as a wrench offset.
    fn sigmas(s: [f64; 6]) -> Vector6<f64> {
        Vector6::new(
            0.05 * s[0],
            0.05 * s[1],
            0.05 * s[2],
            0.002 * s[3],
            0.002 * s[4],
            0.002 * s[5],
        )
    }

    fn bias() -> Vector6<f64> {
        Vector6::new(1.0, -2.0, 3.0, 0.1, 0.0, -0.05)
    }

    /// Sample `i` of a stream: the bias, `signal` (whitened units), Gaussian noise.
    fn draw(rng: &mut crate::test_support::Rng, i: usize, signal: Vector6<f64>) -> TimedWrench {
        // `noise()` is isotropic: independent axes.
        let z = sigmas(std::array::from_fn(|_| rng.gaussian()));
        TimedWrench::new(i as f64 / RATE, Wrench::from_vector(&(bias() + signal + z)))
    }

    /// The documented statistic of a sample against a baseline of `n_b` samples.
    fn statistic(w: &Wrench, baseline: &Wrench, n_b: f64) -> f64 {
        let l = noise().covariance().cholesky().unwrap().l();
        let z = l
            .solve_lower_triangular(&(w.to_vector() - baseline.to_vector()))
            .unwrap();
        (z.norm_squared() / (1.0 + 1.0 / n_b.max(1.0))).sqrt()
    }

    #[test]
    fn the_accessors_give_the_settings_and_the_whitening() {
        let config = EventConfig {
            onset_sigma: 9.0,
            end_sigma: 4.0,
            ..EventConfig::default()
        };
        let noise = NoiseModel::isotropic(0.3, 0.01).unwrap();
        let det = EventDetector::new(config, noise).unwrap();
        assert_eq!(*det.config(), config);
        assert_eq!(*det.noise(), noise);
        let l = det.whitening();
        let unit = l * noise.covariance() * l.transpose();
        assert!((unit - Matrix6::identity()).norm() < 1e-12, "{unit}");
        assert!(!det.in_contact() && !det.in_candidate() && !det.last_was_active());
        assert_eq!(det.last_time_secs(), f64::NEG_INFINITY);
        assert_eq!(det.recent(5).count(), 0);
        assert_eq!(det.newest(5).count(), 0);
    }

    /// The first samples: the baseline is their plain running mean with that
    /// many samples behind it, each sample's statistic is the documented one
    /// against the baseline before it, and the buffer gives the newest
    /// samples in both orders across its wrap-around. A gross outlier during
    /// the warm-up starts no event and moves the baseline by at most its
    /// clipped step.
    #[test]
    fn the_first_samples_are_a_running_mean_and_an_outlier_is_clipped() {
        let config = EventConfig {
            max_lookback_samples: 16,
            ..EventConfig::default()
        };
        let mut det = EventDetector::new(config, noise()).unwrap();
        let mut rng = crate::test_support::Rng::new(3);
        let mut pushed: Vec<TimedWrench> = Vec::new();
        for i in 0..60 {
            let s = draw(&mut rng, i, Vector6::zeros());
            let (before, n_before) = (det.baseline(), det.baseline_samples());
            assert_eq!(det.push(s), DetectorStatus::Quiet);
            pushed.push(s);
            let expected_d = if i == 0 {
                0.0
            } else {
                statistic(&s.wrench, &before, n_before)
            };
            assert!((det.last_distance() - expected_d).abs() < 1e-9, "{i}");
            let mean = pushed.iter().map(|x| x.wrench.to_vector()).sum::<Vector6<f64>>() / pushed.len() as f64;
            assert!((det.baseline().to_vector() - mean).norm() < 1e-12, "{i}");
            assert_eq!(det.reference(), det.baseline().to_vector());
            assert_eq!(det.baseline_samples(), (i + 1) as f64, "{i}");
            assert_eq!(det.last_time_secs(), s.time_secs);
            assert!(!det.last_was_active() && !det.in_candidate() && !det.in_contact());
            let recent: Vec<f64> = det.recent(100).map(|x| x.time_secs).collect();
            let newest: Vec<f64> = det.newest(100).map(|x| x.time_secs).collect();
            let held = (i + 1).min(16);
            let want: Vec<f64> = pushed[i + 1 - held..].iter().map(|x| x.time_secs).collect();
            assert_eq!(recent, want, "{i}");
            assert_eq!(newest, want.iter().rev().copied().collect::<Vec<_>>(), "{i}");
            assert_eq!(det.recent(3).count(), 3.min(i + 1));
            assert_eq!(det.recent(3).last().unwrap().time_secs, s.time_secs);
        }
        // An outlier of 1000 σ as the second sample: the step toward it is
        // clipped to end_sigma (half of it, the running mean's weight), and
        // 58 more samples average that down to below the mean's own noise.
        let mut det = EventDetector::new(config, noise()).unwrap();
        let mut rng = crate::test_support::Rng::new(4);
        for i in 0..60 {
            let signal = if i == 1 {
                sigmas([1000.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            } else {
                Vector6::zeros()
            };
            assert_eq!(det.push(draw(&mut rng, i, signal)), DetectorStatus::Quiet, "{i}");
            assert!(!det.in_candidate());
            if i == 1 {
                let moved = statistic(&det.baseline(), &Wrench::from_vector(&bias()), f64::INFINITY);
                assert!(moved < 0.5 * config.end_sigma * 2f64.sqrt() + 3.0, "{moved}");
            }
        }
        // Noise of the mean of 59 samples: |z|² ~ χ²(6)/59, below 27.9/59 at 0.9999.
        let off = statistic(&det.baseline(), &Wrench::from_vector(&bias()), f64::INFINITY);
        assert!(off < (27.9f64 / 59.0).sqrt() + 2.5 / 60.0 * 2.0, "{off}");
    }

    /// After the running mean, the tracked baseline is an exponential average
    /// of time constant `baseline_secs`: over seeded streams its error has
    /// the covariance `Σ / baseline_samples()` (±15 %: 1500 degrees of
    /// freedom, 4 sd), for a long time constant (20 samples: about 40
    /// behind it) and a short one (2 samples: about 4, where `(2 - α)/α`
    /// and a formula off by `2α` differ by half).
    #[test]
    fn the_tracked_baseline_has_the_noise_of_its_sample_count() {
        for (tau_samples, length, seed) in [(20.0, 100, 5), (2.0, 30, 15)] {
            let config = EventConfig {
                baseline_secs: tau_samples / RATE,
                ..EventConfig::default()
            };
            let streams = 250;
            let mut sum_sq = 0.0;
            let mut counts = Vec::new();
            let mut rng = crate::test_support::Rng::new(seed);
            for _ in 0..streams {
                let mut det = EventDetector::new(config, noise()).unwrap();
                for i in 0..length {
                    det.push(draw(&mut rng, i, Vector6::zeros()));
                }
                let z = statistic(&det.baseline(), &Wrench::from_vector(&bias()), f64::INFINITY);
                sum_sq += z * z;
                counts.push(det.baseline_samples());
            }
            let n_eff = counts[0];
            assert!(counts.iter().all(|c| *c == n_eff));
            assert!(
                n_eff > 1.5 * tau_samples && n_eff < 3.0 * tau_samples,
                "{n_eff}: neither the running mean nor one sample"
            );
            let measured = sum_sq / (6.0 * streams as f64);
            let ratio = measured * n_eff;
            assert!(
                (ratio - 1.0).abs() < 0.15,
                "τ {tau_samples}: variance × n_eff = {ratio} (n_eff {n_eff})"
            );
        }
    }

    /// Pushes `n` samples of `signal(i)` (whitened units) and returns the
    /// non-quiet statuses by sample index.
    fn run_signal(
        det: &mut EventDetector,
        seed: u64,
        n: usize,
        signal: impl Fn(usize) -> f64,
    ) -> Vec<(usize, DetectorStatus)> {
        let mut rng = crate::test_support::Rng::new(seed);
        let mut out = Vec::new();
        for i in 0..n {
            let st = det.push(draw(&mut rng, i, sigmas([signal(i), 0.0, 0.0, 0.0, 0.0, 0.0])));
            if !matches!(st, DetectorStatus::Quiet | DetectorStatus::InContact) {
                out.push((i, st));
            }
        }
        out
    }

    /// The first index at or after `from` whose time is `secs` or more after
    /// sample `at`'s.
    fn index_after(at: usize, secs: f64) -> usize {
        (at..).find(|j| (*j as f64 - at as f64) / RATE >= secs).unwrap()
    }

    /// A press at 40 σ from sample 500 to 599, then a stretch at 8 σ (below
    /// onset 12, above end 4): the hysteresis keeps the event open through
    /// it, and it ends at its last sample. An isolated sample at 8 σ after
    /// the end is no active sample (the pair rule). The onset is confirmed
    /// at the first sample `min_duration_secs` after the first crossing, the
    /// end decided `min_quiet_secs` after the last active sample, and after
    /// the end the baseline is the pre-onset one again.
    #[test]
    fn the_end_hysteresis_keeps_a_fading_contact_and_the_pair_rule_ignores_one_sample() {
        let config = EventConfig {
            onset_sigma: 12.0,
            end_sigma: 4.0,
            ..EventConfig::default()
        };
        let mut det = EventDetector::new(config, noise()).unwrap();
        let signal = |i: usize| match i {
            500..600 => 40.0,
            600..800 => 8.0,
            805 => 8.0,
            _ => 0.0,
        };
        let mut rng = crate::test_support::Rng::new(6);
        let mut statuses = Vec::new();
        let mut onset_baseline = None;
        for i in 0..1100 {
            let st = det.push(draw(&mut rng, i, sigmas([signal(i), 0.0, 0.0, 0.0, 0.0, 0.0])));
            let active = det.last_was_active();
            match i {
                500..800 => assert!(active, "{i}"),
                805 => assert!(!active, "{i}: a single sample over end_sigma"),
                _ => {}
            }
            if (500..504).contains(&i) {
                assert!(det.in_candidate() && !det.in_contact(), "{i}");
            }
            if let DetectorStatus::Onset { baseline, lookback, .. } = st {
                onset_baseline = Some((baseline, det.baseline_samples()));
                assert_eq!(
                    lookback,
                    det.recent(usize::MAX).filter(|x| x.time_secs >= 500.0 / RATE).count()
                );
            }
            if (520..800).contains(&i) {
                assert!(det.in_contact() && !det.in_candidate(), "{i}");
            }
            if let DetectorStatus::End { .. } = st {
                // Quiet tracking resumes from the pre-onset level.
                let (baseline, n) = onset_baseline.unwrap();
                assert_eq!(det.baseline(), baseline);
                assert_eq!(det.baseline_samples(), n);
                assert!(!det.in_contact());
            }
            if !matches!(st, DetectorStatus::Quiet | DetectorStatus::InContact) {
                statuses.push((i, st));
            }
            // An ignored sample repeats the status.
            if i == 700 {
                assert_eq!(
                    det.push(TimedWrench::new(i as f64 / RATE, Wrench::default())),
                    DetectorStatus::InContact
                );
                let mut bad = Wrench::from_vector(&bias());
                bad.torque.z = f64::INFINITY;
                assert_eq!(det.push(TimedWrench::new(700.5 / RATE, bad)), DetectorStatus::InContact);
                assert_eq!(det.push(TimedWrench::new(f64::NAN, bad)), DetectorStatus::InContact);
                assert_eq!(det.last_time_secs(), 700.0 / RATE);
            }
        }
        let confirm = index_after(500, config.min_duration_secs);
        let end = index_after(799, config.min_quiet_secs);
        assert_eq!(statuses.len(), 2, "{statuses:?}");
        assert_eq!(statuses[0].0, confirm);
        match statuses[0].1 {
            DetectorStatus::Onset { onset_time_secs, .. } => {
                assert!(
                    (onset_time_secs - 500.0 / RATE).abs() <= 1.5 / RATE,
                    "{onset_time_secs}"
                )
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(
            statuses[1],
            (
                end,
                DetectorStatus::End {
                    end_time_secs: 799.0 / RATE
                }
            )
        );
        assert_eq!(
            det.push(TimedWrench::new(0.0, Wrench::default())),
            DetectorStatus::Quiet
        );
    }

    /// At the refined onset the event's baseline is the mean of the samples
    /// in `[t_onset - baseline_secs, t_onset)`, with that many behind it;
    /// for a second event soon after a first, only those after the first
    /// one's last active sample.
    #[test]
    fn the_onset_baseline_is_the_mean_of_the_window_before_it() {
        // A window of 0.1 s (102.4 sample intervals), and one of exactly 100
        // intervals: its first sample is at `t_onset - baseline_secs` and
        // belongs to it.
        for (baseline_secs, first_window) in [(0.1, 102), (100.0 / RATE, 100)] {
            onset_windows(baseline_secs, first_window);
        }
    }

    fn onset_windows(baseline_secs: f64, first_window: usize) {
        let config = EventConfig {
            baseline_secs,
            ..EventConfig::default()
        };
        let mut det = EventDetector::new(config, noise()).unwrap();
        let signal = |i: usize| match i {
            600..700 => 50.0,
            760..860 => 50.0,
            _ => 0.0,
        };
        let mut rng = crate::test_support::Rng::new(7);
        let mut onsets = 0;
        let mut last_end = f64::NEG_INFINITY;
        for i in 0..1000 {
            let s = draw(&mut rng, i, sigmas([signal(i), 0.0, 0.0, 0.0, 0.0, 0.0]));
            match det.push(s) {
                DetectorStatus::Onset {
                    onset_time_secs,
                    baseline,
                    lookback,
                } => {
                    onsets += 1;
                    let before: Vec<&TimedWrench> = det
                        .recent(usize::MAX)
                        .filter(|x| {
                            x.time_secs < onset_time_secs
                                && x.time_secs >= onset_time_secs - config.baseline_secs
                                && x.time_secs > last_end
                        })
                        .collect();
                    assert!(before.len() >= 3, "{}", before.len());
                    let mean = before.iter().map(|x| x.wrench.to_vector()).sum::<Vector6<f64>>() / before.len() as f64;
                    assert!((baseline.to_vector() - mean).norm() < 1e-12, "onset {onsets}");
                    assert_eq!(det.baseline(), baseline);
                    assert_eq!(det.baseline_samples(), before.len() as f64);
                    assert_eq!(det.reference(), baseline.to_vector());
                    let t0 = if onsets == 1 { 600.0 } else { 760.0 } / RATE;
                    assert!((onset_time_secs - t0).abs() <= 1.5 / RATE, "{onset_time_secs}");
                    assert_eq!(
                        lookback,
                        det.recent(usize::MAX)
                            .filter(|x| x.time_secs >= onset_time_secs)
                            .count()
                    );
                    if onsets == 1 {
                        assert_eq!(before.len(), first_window);
                    } else {
                        assert!(before.len() < 70, "{}", before.len());
                    }
                }
                DetectorStatus::End { end_time_secs } => last_end = end_time_secs,
                _ => {}
            }
        }
        assert_eq!(onsets, 2);
    }

    /// The backward search goes on while its sum stays within 30 of its
    /// best: a precursor below the thresholds 15 samples before a step of
    /// 11 σ (the sum about 5 below zero when it comes, 15 below its best) is
    /// part of the event; one 45 samples before, past the point where the
    /// sum has fallen 30 below its best, is not. Noise-free, so the sums
    /// are exact.
    #[test]
    fn the_backward_search_stops_thirty_below_its_best() {
        for (gap, refined_to_precursor) in [(15, true), (45, false)] {
            let mut det = EventDetector::new(EventConfig::default(), noise()).unwrap();
            let precursor = 500 - gap - 8..500 - gap;
            let mut onset = None;
            for i in 0..600 {
                let x = if i >= 500 {
                    11.0
                } else if precursor.contains(&i) {
                    4.0
                } else {
                    0.0
                };
                let w = TimedWrench::new(
                    i as f64 / RATE,
                    Wrench::from_vector(&(bias() + sigmas([x, 0.0, 0.0, 0.0, 0.0, 0.0]))),
                );
                if let DetectorStatus::Onset { onset_time_secs, .. } = det.push(w) {
                    onset = Some(onset_time_secs * RATE);
                }
            }
            let want = if refined_to_precursor {
                precursor.start as f64
            } else {
                500.0
            };
            assert_eq!(onset, Some(want), "gap {gap}");
        }
    }

    /// A slow onset (a ramp over 60 ms to 60 σ): the first crossing is
    /// late, and the CUSUM refinement puts the onset back near the ramp's
    /// start (at most 8 samples early, a few late: where the ramp reaches
    /// the drift of 1 σ).
    #[test]
    fn the_onset_of_a_ramp_is_refined_back_to_its_start() {
        for seed in 0..4 {
            let mut det = EventDetector::new(EventConfig::default(), noise()).unwrap();
            let start = 700;
            let signal = |i: usize| {
                if (start..start + 200).contains(&i) {
                    ((i - start) as f64).min(60.0)
                } else {
                    0.0
                }
            };
            let ev = run_signal(&mut det, seed, 1200, signal);
            let DetectorStatus::Onset {
                onset_time_secs,
                lookback,
                ..
            } = ev[0].1
            else {
                panic!("{ev:?}")
            };
            let first = onset_time_secs * RATE;
            assert!(
                first >= start as f64 - 8.0 && first <= start as f64 + 4.0,
                "seed {seed}: {first}"
            );
            assert_eq!(lookback, ev[0].0 + 1 - first.round() as usize);
            assert!(matches!(ev[1].1, DetectorStatus::End { .. }) && ev.len() == 2, "{ev:?}");
        }
    }

    /// Bursts shorter than `min_duration_secs` are dropped (the detector
    /// stays quiet and its baseline is untouched by them); one as long is an
    /// event.
    #[test]
    fn bursts_shorter_than_the_minimum_duration_are_dropped() {
        let config = EventConfig::default();
        let short = index_after(0, config.min_duration_secs); // samples to confirm
        let mut det = EventDetector::new(config, noise()).unwrap();
        let ev = run_signal(&mut det, 8, 1000, |i| {
            if (500..500 + short).contains(&i) { 30.0 } else { 0.0 }
        });
        assert!(ev.is_empty(), "{ev:?}");
        let off = statistic(&det.baseline(), &Wrench::from_vector(&bias()), f64::INFINITY);
        assert!(off < 1.0, "{off}");
        let mut det = EventDetector::new(config, noise()).unwrap();
        let ev = run_signal(&mut det, 8, 1000, |i| {
            if (500..501 + short).contains(&i) { 30.0 } else { 0.0 }
        });
        assert_eq!(ev.len(), 2, "{ev:?}");
        assert_eq!(ev[0].0, 500 + short);
        assert_eq!(
            ev[1].1,
            DetectorStatus::End {
                end_time_secs: (500 + short) as f64 / RATE
            }
        );
    }

    /// `reset` gives a detector that behaves as a new one (from the middle of
    /// a contact, with earlier times); `rebase` ends a contact silently and
    /// measures from the new level; `set_reference` replaces the level of an
    /// event (the end test then uses it) and is ignored while quiet.
    #[test]
    fn reset_rebase_and_set_reference_change_the_level_as_documented() {
        let press = |i: usize| if (500..900).contains(&i) { 40.0 } else { 0.0 };
        let mut det = EventDetector::new(EventConfig::default(), noise()).unwrap();
        run_signal(&mut det, 9, 700, press);
        assert!(det.in_contact());
        det.reset();
        assert!(!det.in_contact() && det.recent(10).count() == 0);
        assert_eq!(det.last_time_secs(), f64::NEG_INFINITY);
        assert_eq!(det.baseline_samples(), 0.0);
        let mut fresh = EventDetector::new(EventConfig::default(), noise()).unwrap();
        assert_eq!(
            run_signal(&mut det, 10, 1200, press),
            run_signal(&mut fresh, 10, 1200, press)
        );

        // Rebase in contact to the contact's level: no end, and the samples
        // at that level are quiet; a press on top is measured against it.
        let mut det = EventDetector::new(EventConfig::default(), noise()).unwrap();
        run_signal(&mut det, 11, 700, press);
        let level = Wrench::from_vector(&(bias() + sigmas([40.0, 0.0, 0.0, 0.0, 0.0, 0.0])));
        det.rebase(&level, 50.0, 699.0 / RATE);
        assert!(!det.in_contact() && !det.last_was_active());
        assert_eq!(det.baseline(), level);
        assert_eq!(det.baseline_samples(), 50.0);
        let mut rng = crate::test_support::Rng::new(12);
        for i in 700..1000 {
            let extra = if i >= 900 { 40.0 } else { 0.0 };
            let st = det.push(draw(&mut rng, i, sigmas([40.0 + extra, 0.0, 0.0, 0.0, 0.0, 0.0])));
            if i < 900 {
                assert_eq!(st, DetectorStatus::Quiet, "{i}");
            }
            if let DetectorStatus::Onset {
                onset_time_secs,
                baseline,
                ..
            } = st
            {
                assert!((onset_time_secs * RATE - 900.0).abs() <= 1.5, "{onset_time_secs}");
                assert!(statistic(&baseline, &level, f64::INFINITY) < 1.0);
            }
        }
        assert!(det.in_contact());
        // set_reference to the contact's own level: the contact ends.
        let top = Wrench::from_vector(&(bias() + sigmas([80.0, 0.0, 0.0, 0.0, 0.0, 0.0])));
        det.set_reference(&top, 30.0);
        assert_eq!(det.baseline(), top);
        assert_eq!(det.baseline_samples(), 30.0);
        let mut ended = None;
        for i in 1000..1100 {
            if let DetectorStatus::End { end_time_secs } =
                det.push(draw(&mut rng, i, sigmas([80.0, 0.0, 0.0, 0.0, 0.0, 0.0])))
            {
                ended = Some(end_time_secs);
                break;
            }
        }
        assert!(ended.is_some_and(|t| t < 1001.0 / RATE), "{ended:?}");
        assert_eq!(det.baseline(), top);
        // Quiet: ignored.
        det.set_reference(&level, 7.0);
        assert_eq!(det.baseline(), top);
        assert_eq!(det.baseline_samples(), 30.0);

        // Right after a rebase there are fewer than 3 samples for a window
        // baseline: the onset is measured against the rebased level.
        let mut det = EventDetector::new(EventConfig::default(), noise()).unwrap();
        run_signal(&mut det, 13, 300, |_| 0.0);
        let level = Wrench::from_vector(&bias());
        det.rebase(&level, 77.0, 299.5 / RATE);
        let ev = run_signal(&mut det, 14, 400, |i| if i >= 300 { 40.0 } else { 0.0 });
        match ev[0].1 {
            DetectorStatus::Onset {
                onset_time_secs,
                baseline,
                ..
            } => {
                assert_eq!(onset_time_secs, 300.0 / RATE);
                assert_eq!(baseline, level);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(det.baseline_samples(), 77.0);
    }
}
