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
        (0..count).map(move |i| &self.ring[(self.head + cap - count + i) % cap])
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
        &self.ring[(self.head + cap - 1 - i) % cap]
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
        self.head = (self.head + 1) % cap;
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
}
