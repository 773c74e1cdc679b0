//! Quiet levels: the robust wrench level of a quiet stretch, from which an
//! event's baselines come.
//!
//! # Estimator
//! Per axis, the Huber M-estimate of location (Huber 1964) with the noise
//! standard deviation `σₐ` as its scale and tuning constant `c = 1.345`:
//! the solution of `Σⱼ ψ((xⱼ - μ)/σₐ) = 0`, `ψ(u) = max(-c, min(c, u))`,
//! found by iteratively reweighted means from the median (weights
//! `min(1, c/|u|)`; at most [`HUBER_ITERATIONS`] passes, stopped once a pass
//! moves `μ` by less than `10⁻⁴ σₐ`, a hundredth of the noise of the longest
//! level's mean). On Gaussian noise its variance is
//! `σₐ² / (0.95 n)` (95 % efficiency), so the level's effective sample count
//! is [`HUBER_EFFICIENCY`] `· n`; a minority of outliers (a spike the filter
//! missed, the edge of a contact) moves it by at most `c σₐ` each divided by
//! `n`, where a plain mean would move by the outlier's full size.
//!
//! The level's time is the mean time of its samples: under a linear drift the
//! level is the drifting value at that time, so two levels on either side of
//! an event interpolate the drift exactly ([`BaselineModel`]).
//!
//! # Memory
//! [`QuietRing`] holds the most recent quiet samples in a ring allocated
//! once; a level is computed in place over them (all six axes per pass, from
//! the plain mean: [`huber_level`]), so nothing here allocates per sample or
//! per event.
//!
//! # References
//! * P. J. Huber, "Robust estimation of a location parameter", Ann. Math.
//!   Statist. 35(1), 1964.

use nalgebra::Vector6;

use crate::sample::TimedWrench;
use crate::wrench::Wrench;

/// Huber's tuning constant for 95 % efficiency on Gaussian noise.
pub const HUBER_C: f64 = 1.345;
/// Asymptotic efficiency of the Huber location estimate at [`HUBER_C`].
pub const HUBER_EFFICIENCY: f64 = 0.95;
/// Most reweighting passes of the Huber estimate.
pub const HUBER_ITERATIONS: usize = 30;
/// Fewest quiet samples for a level.
pub const MIN_LEVEL_SAMPLES: usize = 3;

/// The robust wrench level of a quiet stretch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level {
    /// The level (after payload compensation and filtering).
    pub wrench: Wrench,
    /// Samples behind it.
    pub samples: usize,
    /// Effective sample count: its noise covariance is `Σ / effective_samples`.
    pub effective_samples: f64,
    /// Mean time (s) of its samples: the time the level stands for.
    pub time_secs: f64,
    /// Time (s) of its first sample.
    pub start_secs: f64,
    /// Time (s) of its last sample.
    pub end_secs: f64,
}

/// The baseline subtracted from an event's samples: the quiet level before
/// it, the one after it, both, or (for an estimate on raw wrenches) none.
///
/// With both levels the baseline at time `t` is the linear interpolation
/// `b(t) = (1 - α) b₋ + α b₊`, `α = (t - t₋)/(t₊ - t₋)` between the levels'
/// times (exact for a linear drift; a constant bias gives `b₋ ≈ b₊`); with
/// one level it is that level.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaselineModel {
    /// The quiet level before the event.
    pub before: Option<Level>,
    /// The quiet level after the event.
    pub after: Option<Level>,
}

impl BaselineModel {
    /// The weight `α` of the after-level at time `t` (0 with only a
    /// before-level, 1 with only an after-level, 0 with none).
    pub fn after_weight(&self, t: f64) -> f64 {
        match (&self.before, &self.after) {
            (Some(b), Some(a)) => {
                let span = a.time_secs - b.time_secs;
                if span > 0.0 {
                    ((t - b.time_secs) / span).clamp(0.0, 1.0)
                } else {
                    0.5
                }
            }
            (None, Some(_)) => 1.0,
            _ => 0.0,
        }
    }

    /// The baseline wrench at time `t` (zero when there is no level).
    pub fn at(&self, t: f64) -> Wrench {
        let alpha = self.after_weight(t);
        let before = self.before.map_or(Wrench::default(), |l| l.wrench);
        let after = self.after.map_or(before, |l| l.wrench);
        let before = if self.before.is_some() { before } else { after };
        before * (1.0 - alpha) + after * alpha
    }

    /// Effective sample count of the baseline midway between the levels
    /// (`α = ½`): its noise covariance there is `Σ / n`, `1/n = ¼ (1/n₋ +
    /// 1/n₊)` with both levels, the one level's count with one, infinite
    /// with none.
    pub fn effective_samples(&self) -> f64 {
        match (&self.before, &self.after) {
            (Some(b), Some(a)) => 4.0 / (1.0 / b.effective_samples + 1.0 / a.effective_samples),
            (Some(l), None) | (None, Some(l)) => l.effective_samples,
            (None, None) => f64::INFINITY,
        }
    }

    /// Whether any level is subtracted.
    pub fn is_some(&self) -> bool {
        self.before.is_some() || self.after.is_some()
    }
}

/// Ring buffer of recent quiet samples (module docs).
#[derive(Debug, Clone)]
pub struct QuietRing {
    ring: Vec<TimedWrench>,
    head: usize,
    len: usize,
}

impl QuietRing {
    /// A ring for the last `capacity` (≥ 1) quiet samples.
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            ring: vec![TimedWrench::new(0.0, Wrench::default()); capacity],
            head: 0,
            len: 0,
        }
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no sample is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Forgets every sample (the quiet level changed).
    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }

    /// Adds a quiet sample (in time order), dropping the oldest when full.
    pub fn push(&mut self, sample: &TimedWrench) {
        let cap = self.ring.len();
        self.ring[self.head] = *sample;
        self.head = super::ring::next(self.head, cap);
        self.len = (self.len + 1).min(cap);
    }

    /// Drops the samples at or after `t` (they turned out to belong to an
    /// event: the onset was refined to before them).
    pub fn truncate_from(&mut self, t: f64) {
        while self.len > 0 && self.back(0).time_secs >= t {
            let cap = self.ring.len();
            self.head = super::ring::wrap(self.head + cap - 1, cap);
            self.len -= 1;
        }
    }

    /// Time (s) of the oldest sample held.
    pub fn oldest_secs(&self) -> Option<f64> {
        (self.len > 0).then(|| self.back(self.len - 1).time_secs)
    }

    /// The `i`-th newest sample (0 = newest); `i < len`.
    fn back(&self, i: usize) -> &TimedWrench {
        let cap = self.ring.len();
        &self.ring[super::ring::wrap(self.head + cap - 1 - i, cap)]
    }

    /// The robust level (module docs) of the held samples with time in
    /// `[from_secs, to_secs)`, scales `sigma` (`[f; m]`); `None` with fewer
    /// than [`MIN_LEVEL_SAMPLES`] of them.
    pub fn level(&mut self, from_secs: f64, to_secs: f64, sigma: &[f64; 6]) -> Option<Level> {
        self.level_newest(usize::MAX, from_secs, to_secs, sigma)
    }

    /// [`Self::level`] of at most the `count` newest samples in the range.
    pub fn level_newest(&mut self, count: usize, from_secs: f64, to_secs: f64, sigma: &[f64; 6]) -> Option<Level> {
        // The samples in range are a contiguous run of the ring, newest
        // first from index `skip`.
        let mut skip = 0;
        while skip < self.len && self.back(skip).time_secs >= to_secs {
            skip += 1;
        }
        let mut n = 0;
        while n < count && skip + n < self.len && self.back(skip + n).time_secs >= from_secs {
            n += 1;
        }
        if n < MIN_LEVEL_SAMPLES {
            return None;
        }
        let mut time_sum = 0.0;
        for i in 0..n {
            time_sum += self.back(skip + i).time_secs;
        }
        let level = huber_level((0..n).map(|i| self.back(skip + i)), sigma);
        Some(Level {
            wrench: Wrench::from_vector(&level),
            samples: n,
            effective_samples: HUBER_EFFICIENCY * n as f64,
            time_secs: time_sum / n as f64,
            start_secs: self.back(skip + n - 1).time_secs,
            end_secs: self.back(skip).time_secs,
        })
    }
}

/// The per-axis Huber M-estimates of location (module docs) of `samples`,
/// all six axes in each pass, started from the plain mean (the Huber
/// objective is convex, so the reweighted means converge from any start; with
/// spikes already removed the mean is close and a few passes suffice).
/// `NaN` for no samples.
pub fn huber_level<'a>(samples: impl Iterator<Item = &'a TimedWrench> + Clone, sigma: &[f64; 6]) -> Vector6<f64> {
    let mut mu = [0.0; 6];
    let mut n = 0usize;
    for s in samples.clone() {
        let x = rows(&s.wrench);
        for a in 0..6 {
            mu[a] += x[a];
        }
        n += 1;
    }
    if n == 0 {
        return Vector6::repeat(f64::NAN);
    }
    for m in &mut mu {
        *m /= n as f64;
    }
    let c: [f64; 6] = sigma.map(|s| HUBER_C * s);
    let mut done = [false; 6];
    for (a, d) in done.iter_mut().enumerate() {
        *d = !(c[a].is_finite() && c[a] > 0.0);
    }
    for _ in 0..HUBER_ITERATIONS {
        let (mut num, mut den) = ([0.0; 6], [0.0; 6]);
        for s in samples.clone() {
            let x = rows(&s.wrench);
            for a in 0..6 {
                let r = (x[a] - mu[a]).abs();
                let w = if r <= c[a] { 1.0 } else { c[a] / r };
                num[a] += w * x[a];
                den[a] += w;
            }
        }
        let mut all = true;
        for a in 0..6 {
            if done[a] {
                continue;
            }
            let next = num[a] / den[a];
            // 10⁻⁴ σ: a hundredth of the noise of a mean of 8192 samples.
            done[a] = (next - mu[a]).abs() < 1e-4 * sigma[a];
            mu[a] = next;
            all &= done[a];
        }
        if all {
            break;
        }
    }
    Vector6::from_row_slice(&mu)
}

/// `[f; m]` as an array.
fn rows(w: &Wrench) -> [f64; 6] {
    [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z]
}

/// Huber M-estimate of location of `values` with scale `sigma` (module
/// docs); reorders `values`. `NaN` for an empty slice.
pub fn huber_location(values: &mut [f64], sigma: f64) -> f64 {
    let n = values.len();
    if n == 0 {
        return f64::NAN;
    }
    let mid = n / 2;
    let (_, m, _) = values.select_nth_unstable_by(mid, f64::total_cmp);
    let mut mu = *m;
    if !(sigma.is_finite() && sigma > 0.0) {
        return mu;
    }
    let c = HUBER_C * sigma;
    for _ in 0..HUBER_ITERATIONS {
        let (mut num, mut den) = (0.0, 0.0);
        for &x in values.iter() {
            let r = (x - mu).abs();
            let w = if r <= c { 1.0 } else { c / r };
            num += w * x;
            den += w;
        }
        let next = num / den;
        let step = (next - mu).abs();
        mu = next;
        // 10⁻⁴ σ: a hundredth of the noise of a mean of 8192 samples.
        if step < 1e-4 * sigma {
            break;
        }
    }
    mu
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huber_ignores_a_minority_of_outliers() {
        let mut v: Vec<f64> = (0..101).map(|i| ((i * 37) % 101) as f64 / 101.0 - 0.5).collect();
        let clean = huber_location(&mut v.clone(), 0.3);
        v[3] = 1000.0;
        v[50] = -400.0;
        let with = huber_location(&mut v, 0.3);
        // Each outlier moves the estimate by at most c σ / n.
        assert!((with - clean).abs() < 2.0 * HUBER_C * 0.3 / 90.0, "{clean} {with}");
    }

    #[test]
    fn levels_interpolate_a_linear_drift() {
        let mut ring = QuietRing::new(100);
        for i in 0..50 {
            let t = i as f64 * 0.01;
            ring.push(&TimedWrench::new(
                t,
                Wrench::new(nalgebra::Vector3::new(2.0 * t, 0.0, 0.0), nalgebra::Vector3::zeros()),
            ));
        }
        let sigma = [0.1; 6];
        let before = ring.level(0.0, 0.2, &sigma).unwrap();
        let after = ring.level(0.3, 1.0, &sigma).unwrap();
        assert_eq!(before.samples, 20);
        assert_eq!(after.samples, 20);
        let model = BaselineModel {
            before: Some(before),
            after: Some(after),
        };
        for t in [0.2, 0.25, 0.29] {
            assert!((model.at(t).force.x - 2.0 * t).abs() < 1e-4, "{t}");
        }
        ring.truncate_from(0.45);
        assert_eq!(ring.len(), 45);
        assert!(ring.level(0.44, 0.2, &sigma).is_none());
    }

    fn level_at(time_secs: f64, effective_samples: f64, fx: f64) -> Level {
        Level {
            wrench: Wrench::new(nalgebra::Vector3::new(fx, 0.0, 0.0), nalgebra::Vector3::zeros()),
            samples: effective_samples.ceil() as usize,
            effective_samples,
            time_secs,
            start_secs: time_secs - 0.1,
            end_secs: time_secs + 0.1,
        }
    }

    /// The interpolation weight and baseline of every kind of model: both
    /// levels (inside, before, after, and at equal times), one, none.
    #[test]
    fn the_baseline_interpolates_between_its_levels_and_is_constant_outside() {
        let (b, a) = (level_at(1.0, 10.0, 2.0), level_at(3.0, 30.0, 6.0));
        let both = BaselineModel {
            before: Some(b),
            after: Some(a),
        };
        for (t, alpha) in [
            (0.0, 0.0),
            (1.0, 0.0),
            (1.5, 0.25),
            (2.0, 0.5),
            (2.5, 0.75),
            (3.0, 1.0),
            (9.0, 1.0),
        ] {
            assert!((both.after_weight(t) - alpha).abs() < 1e-15, "{t}");
            assert!((both.at(t).force.x - (2.0 + 4.0 * alpha)).abs() < 1e-12, "{t}");
        }
        // Levels at one time: the midpoint.
        let same = BaselineModel {
            before: Some(b),
            after: Some(level_at(1.0, 30.0, 6.0)),
        };
        assert_eq!(same.after_weight(7.0), 0.5);
        assert!((same.at(7.0).force.x - 4.0).abs() < 1e-12);
        let before = BaselineModel {
            before: Some(b),
            after: None,
        };
        let after = BaselineModel {
            before: None,
            after: Some(a),
        };
        for t in [0.0, 2.0, 5.0] {
            assert_eq!(before.after_weight(t), 0.0);
            assert_eq!(after.after_weight(t), 1.0);
            assert_eq!(before.at(t).force.x, 2.0);
            assert_eq!(after.at(t).force.x, 6.0);
            assert_eq!(BaselineModel::default().after_weight(t), 0.0);
            assert_eq!(BaselineModel::default().at(t), Wrench::default());
        }
        assert!(both.is_some() && before.is_some() && after.is_some());
        assert!(!BaselineModel::default().is_some());
        // Σ/n midway: the variance of (b₋ + b₊)/2 is ¼ (1/n₋ + 1/n₊).
        assert!((both.effective_samples() - 4.0 / (1.0 / 10.0 + 1.0 / 30.0)).abs() < 1e-12);
        assert_eq!(before.effective_samples(), 10.0);
        assert_eq!(after.effective_samples(), 30.0);
        assert_eq!(BaselineModel::default().effective_samples(), f64::INFINITY);
    }

    fn sample(t: f64, v: [f64; 6]) -> TimedWrench {
        TimedWrench::new(
            t,
            Wrench::new(
                nalgebra::Vector3::new(v[0], v[1], v[2]),
                nalgebra::Vector3::new(v[3], v[4], v[5]),
            ),
        )
    }

    /// The ring keeps the newest `capacity` samples across wrap-arounds,
    /// clears, truncates from a time, and a level covers exactly the samples
    /// of its time range (the newest `count` of them).
    #[test]
    fn the_ring_keeps_the_newest_samples_and_a_level_covers_its_range() {
        let mut ring = QuietRing::new(7);
        assert!(ring.is_empty());
        assert_eq!(ring.len(), 0);
        assert_eq!(ring.oldest_secs(), None);
        assert_eq!(QuietRing::new(0).ring.len(), 1);
        let sigma = [1.0; 6];
        // Sample i has force x = i: a level's mean is the mean index.
        for i in 0..19 {
            ring.push(&sample(i as f64, [i as f64, 0.0, 0.0, 0.0, 0.0, 0.0]));
            assert_eq!(ring.len(), (i + 1).min(7));
            assert!(!ring.is_empty());
            assert_eq!(ring.oldest_secs(), Some((i as f64 - 6.0).max(0.0)));
        }
        // Held: 12..=18.
        let all = ring.level(f64::NEG_INFINITY, f64::INFINITY, &sigma).unwrap();
        assert_eq!(all.samples, 7);
        assert_eq!(all.effective_samples, HUBER_EFFICIENCY * 7.0);
        assert_eq!((all.start_secs, all.end_secs, all.time_secs), (12.0, 18.0, 15.0));
        assert!((all.wrench.force.x - 15.0).abs() < 1e-4);
        // [13, 17): 13..=16.
        let mid = ring.level(13.0, 17.0, &sigma).unwrap();
        assert_eq!(
            (mid.samples, mid.start_secs, mid.end_secs, mid.time_secs),
            (4, 13.0, 16.0, 14.5)
        );
        // The newest 3 of [13, 17).
        let newest = ring.level_newest(3, 13.0, 17.0, &sigma).unwrap();
        assert_eq!((newest.samples, newest.start_secs, newest.end_secs), (3, 14.0, 16.0));
        assert!((newest.wrench.force.x - 15.0).abs() < 1e-4);
        assert!(ring.level_newest(2, 13.0, 17.0, &sigma).is_none());
        assert!(ring.level(16.0, 18.0, &sigma).is_none()); // 2 samples
        assert_eq!(ring.level(16.0, 19.0, &sigma).unwrap().samples, 3);
        // Truncation drops the samples at or after the time, newest first.
        ring.truncate_from(16.0);
        assert_eq!(ring.len(), 4);
        assert_eq!(ring.oldest_secs(), Some(12.0));
        assert_eq!(
            ring.level(f64::NEG_INFINITY, f64::INFINITY, &sigma).unwrap().end_secs,
            15.0
        );
        ring.truncate_from(16.0);
        assert_eq!(ring.len(), 4);
        // After a truncation the ring goes on from its newest sample.
        ring.push(&sample(30.0, [30.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        let after = ring.level(f64::NEG_INFINITY, f64::INFINITY, &sigma).unwrap();
        assert_eq!((after.samples, after.start_secs, after.end_secs), (5, 12.0, 30.0));
        ring.truncate_from(f64::NEG_INFINITY);
        assert!(ring.is_empty());
        // A full ring whose every sample is at or after the range's end
        // (here with its newest slot the last of the buffer): no level, and
        // no slot beyond the held samples is read.
        let mut full = QuietRing::new(7);
        for i in 0..7 {
            full.push(&sample(i as f64, [0.0; 6]));
        }
        assert!(full.level(f64::NEG_INFINITY, 0.0, &sigma).is_none());
        assert_eq!(full.level(f64::NEG_INFINITY, 0.5, &sigma), None);
        assert_eq!(full.level(f64::NEG_INFINITY, 3.0, &sigma).unwrap().samples, 3);
        ring.push(&sample(40.0, [0.0; 6]));
        ring.clear();
        assert!(ring.is_empty());
        assert_eq!(ring.oldest_secs(), None);
        assert!(ring.level(f64::NEG_INFINITY, f64::INFINITY, &sigma).is_none());
    }

    /// `Σ ψ((xⱼ - μ)/σ)` at `μ`: zero at the Huber estimate.
    fn psi_sum(values: &[f64], mu: f64, sigma: f64) -> f64 {
        values.iter().map(|x| ((x - mu) / sigma).clamp(-HUBER_C, HUBER_C)).sum()
    }

    /// Seeded Gaussian values with a few gross outliers, one sided: the
    /// plain mean and the median are both off the Huber estimate.
    fn contaminated(seed: u64, n: usize, sigma: f64, centre: f64) -> Vec<f64> {
        let mut rng = crate::test_support::Rng::new(seed);
        (0..n)
            .map(|j| {
                let x = centre + sigma * rng.gaussian();
                if j % 9 == 4 { x + 40.0 * sigma } else { x }
            })
            .collect()
    }

    /// Each axis' level solves Huber's estimating equation (to the stopping
    /// rule's 10⁻⁴ σ a pass, far inside the level's own noise), on every
    /// axis with its own scale, whatever the plain mean and the median are;
    /// an axis without a usable scale gives the plain mean.
    #[test]
    fn the_level_solves_hubers_equation_on_every_axis() {
        let sigma = [0.05, 0.2, 1.0, 0.002, 0.01, 3.0];
        let n = 90;
        let axes: Vec<Vec<f64>> = (0..6)
            .map(|a| contaminated(11 + a as u64, n, sigma[a], a as f64 - 2.0))
            .collect();
        let samples: Vec<TimedWrench> = (0..n)
            .map(|j| sample(j as f64, std::array::from_fn(|a| axes[a][j])))
            .collect();
        let level = huber_level(samples.iter(), &sigma);
        for a in 0..6 {
            let s = sigma[a];
            let mean = axes[a].iter().sum::<f64>() / n as f64;
            // The outliers pull the mean by 10/90 · 40 σ ≈ 4.4 σ; the Huber
            // estimate stays within c σ · 10/n of the clean centre's noise.
            assert!((mean - level[a]).abs() > 2.0 * s, "axis {a}");
            let psi = psi_sum(&axes[a], level[a], s);
            // A pass moves μ by (Σψ) σ / Σw; stopped below 10⁻⁴ σ.
            assert!(psi.abs() < 1e-3 * n as f64 * 1e-1, "axis {a}: Σψ = {psi}");
            let mut v = axes[a].clone();
            let location = huber_location(&mut v, s);
            assert!(
                (location - level[a]).abs() < 1e-3 * s,
                "axis {a}: {location} {}",
                level[a]
            );
            assert!(psi_sum(&axes[a], location, s).abs() < 1e-2, "axis {a}");
        }
        // No scale (0, ∞, NaN) on an axis: its plain mean; the others as before.
        let odd = [0.0, f64::INFINITY, f64::NAN, 0.002, 0.01, 3.0];
        let plain = huber_level(samples.iter(), &odd);
        for a in 0..3 {
            let mean = axes[a].iter().sum::<f64>() / n as f64;
            assert!((plain[a] - mean).abs() < 1e-12, "axis {a}");
        }
        for a in 3..6 {
            assert!((plain[a] - level[a]).abs() < 1e-3 * sigma[a], "axis {a}");
        }
        assert!(huber_level(samples[..0].iter(), &sigma).iter().all(|x| x.is_nan()));
    }

    /// The location of a slice: Huber's equation solved from the median; the
    /// median without a usable scale; NaN for none.
    #[test]
    fn the_location_solves_hubers_equation_from_the_median() {
        for (seed, n, sigma) in [(1, 40, 0.3), (2, 41, 2.0), (3, 7, 0.01)] {
            let values = contaminated(seed, n, sigma, 5.0);
            let mut v = values.clone();
            let mu = huber_location(&mut v, sigma);
            assert!(psi_sum(&values, mu, sigma).abs() < 1e-2, "{seed}");
            let mut sorted = values.clone();
            sorted.sort_by(f64::total_cmp);
            let median = sorted[n / 2];
            let mean = values.iter().sum::<f64>() / n as f64;
            assert!((mu - mean).abs() > 0.5 * sigma, "{seed}");
            for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
                assert_eq!(huber_location(&mut values.clone(), bad), median, "{seed} {bad}");
            }
        }
        assert!(huber_location(&mut [], 1.0).is_nan());
        assert_eq!(huber_location(&mut [3.0], 1.0), 3.0);
        // A single pass from the median can already be within the stopping
        // rule; a long tail needs many: the result must not depend on it.
        let mut v: Vec<f64> = (0..50).map(|i| if i < 30 { 0.0 } else { 100.0 + i as f64 }).collect();
        let values = v.clone();
        let mu = huber_location(&mut v, 1.0);
        assert!(psi_sum(&values, mu, 1.0).abs() < 1e-2, "{mu}");
    }
}
