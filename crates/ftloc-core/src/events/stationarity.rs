//! Is the wrench sitting at one level? A sliding test over the last
//! `3n` samples of an event, O(1) per sample.
//!
//! # Statistic
//! The samples are whitened by the noise model (`z = L⁻¹ (w - r)`, `Σ = L Lᵀ`,
//! `r` a fixed reference), so pure noise has unit covariance. The window is
//! cut into three consecutive parts of `n` samples with means `z̄₁, z̄₂, z̄₃`;
//! over the window, `v` is the mean squared deviation per axis from the
//! window mean (≈ 1 for noise only). The window is **stationary** when
//!
//! ```text
//! v ≤ V_MAX                              (scatter: noise-like)
//! n/2 · |z̄ⱼ - z̄ₖ|² ≤ T · max(v, 1)       for every pair j < k (no trend, no bend)
//! ```
//!
//! With white noise only, `n/2 · |z̄ⱼ - z̄ₖ|²` is χ²(6) (with correlated
//! samples, after a low-pass filter, the bound is scaled by the variance
//! inflation of a mean: [`Stationarity::set_mean_inflation`]); `T` = [`MEAN_SHIFT_CHI2`]
//! (50, `P(χ²(6) > 50) ≈ 5·10⁻⁹`) keeps false "moving" verdicts out of a
//! still level, and `V_MAX` = [`MAX_SCATTER`] (2) allows a noise model
//! that is a little optimistic. Three parts rather than two catch a level
//! that rises and falls symmetrically inside the window (the inertial
//! wrench around the peak acceleration of a smooth move), where two halves
//! would have equal means.
//!
//! The test is strict on purpose: a wrench that still moves a little (a
//! hand that holds, a swaying cable) is not stationary, which only keeps an
//! event open; a transient mistaken for a new level would move the
//! baseline.
//!
//! The running sums are kept relative to the reference and recomputed from
//! the window every [`RESUM_EVERY`] samples, so rounding does not build up
//! over long events.

use nalgebra::Vector6;

/// Largest scatter (mean squared whitened deviation per axis) of a
/// stationary window.
pub const MAX_SCATTER: f64 = 2.0;
/// Chi-square(6) bound of a part-to-part mean difference.
pub const MEAN_SHIFT_CHI2: f64 = 50.0;
/// Fewest samples per part.
pub const MIN_PART_SAMPLES: usize = 8;
/// The running sums are recomputed from the window this often.
pub const RESUM_EVERY: usize = 4096;

const PARTS: usize = 3;

/// The sliding stationarity test (module docs). Allocates its window once.
#[derive(Debug, Clone)]
pub struct Stationarity {
    part: usize,
    capacity: usize,
    ring: Vec<Vector6<f64>>,
    head: usize,
    len: usize,
    /// Sums per part, newest part first.
    sums: [Vector6<f64>; PARTS],
    sum_sq: f64,
    since_resum: usize,
    mean_inflation: f64,
}

/// The verdict of a full window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Whether the window is stationary.
    pub stationary: bool,
    /// The window's mean whitened level.
    pub level: Vector6<f64>,
    /// The scatter `v`.
    pub scatter: f64,
}

impl Stationarity {
    /// A test over `3 · part` samples (`part` raised to
    /// [`MIN_PART_SAMPLES`]); the window can later be shortened (not
    /// lengthened) with [`Self::set_part`] without allocating.
    pub fn new(part: usize) -> Self {
        let part = part.max(MIN_PART_SAMPLES);
        Self {
            part,
            capacity: PARTS * part,
            ring: vec![Vector6::zeros(); PARTS * part],
            head: 0,
            len: 0,
            sums: [Vector6::zeros(); PARTS],
            sum_sq: 0.0,
            since_resum: 0,
            mean_inflation: 1.0,
        }
    }

    /// Samples that are correlated (a low-pass filter upstream) make a part
    /// mean vary more than white noise would: its variance is `inflation`
    /// times larger (`1/r` of [`crate::preprocess::LowPass::covariance_inflation`]),
    /// and the mean-shift bound grows with it. Default 1.
    pub fn set_mean_inflation(&mut self, inflation: f64) {
        self.mean_inflation = if inflation.is_finite() && inflation >= 1.0 {
            inflation
        } else {
            1.0
        };
    }

    /// Empties the window and sets its part length (at most the capacity
    /// given to [`Self::new`]; at least 1).
    pub fn set_part(&mut self, part: usize) {
        self.part = part.clamp(1, self.capacity / PARTS);
        self.reset();
    }

    /// Samples per part.
    pub fn part(&self) -> usize {
        self.part
    }

    /// Samples of the window (`3 · part`).
    pub fn window(&self) -> usize {
        PARTS * self.part
    }

    /// Empties the window.
    pub fn reset(&mut self) {
        self.head = 0;
        self.len = 0;
        self.sums = [Vector6::zeros(); PARTS];
        self.sum_sq = 0.0;
        self.since_resum = 0;
    }

    /// Whether the window is full.
    pub fn is_full(&self) -> bool {
        self.len == self.window()
    }

    /// `i`-th newest entry (0 = newest).
    fn back(&self, i: usize) -> &Vector6<f64> {
        let cap = self.window();
        &self.ring[super::ring::wrap(self.head + cap - 1 - i, cap)]
    }

    /// Adds one whitened sample.
    pub fn push(&mut self, z: &Vector6<f64>) {
        let cap = self.window();
        if self.len == cap {
            let oldest = *self.back(cap - 1);
            self.sums[PARTS - 1] -= oldest;
            self.sum_sq -= oldest.norm_squared();
            self.len -= 1;
        }
        // The newest sample of each part but the last moves to the next.
        for k in (0..PARTS - 1).rev() {
            let boundary = (k + 1) * self.part - 1;
            if self.len > boundary {
                let moving = *self.back(boundary);
                self.sums[k] -= moving;
                self.sums[k + 1] += moving;
            }
        }
        self.ring[self.head] = *z;
        self.head = super::ring::next(self.head, cap);
        self.len += 1;
        self.sums[0] += z;
        self.sum_sq += z.norm_squared();
        self.since_resum += 1;
        if self.since_resum >= RESUM_EVERY {
            self.resum();
        }
    }

    fn resum(&mut self) {
        self.since_resum = 0;
        let mut sums = [Vector6::zeros(); PARTS];
        let mut sq = 0.0;
        for i in 0..self.len {
            let z = *self.back(i);
            sums[(i / self.part).min(PARTS - 1)] += z;
            sq += z.norm_squared();
        }
        self.sums = sums;
        self.sum_sq = sq;
    }

    /// The verdict on the window (module docs); `None` until it is full.
    pub fn verdict(&self) -> Option<Verdict> {
        if !self.is_full() {
            return None;
        }
        let n = self.part as f64;
        let means = self.sums.map(|s| s / n);
        let level = means.iter().sum::<Vector6<f64>>() / PARTS as f64;
        let total = PARTS as f64 * n;
        let scatter = ((self.sum_sq - total * level.norm_squared()) / ((total - 1.0) * 6.0)).max(0.0);
        let bound = MEAN_SHIFT_CHI2 * scatter.max(1.0) * self.mean_inflation * 2.0 / n;
        let mut still = scatter <= MAX_SCATTER;
        for j in 0..PARTS {
            for k in j + 1..PARTS {
                still &= (means[j] - means[k]).norm_squared() <= bound;
            }
        }
        Some(Verdict {
            stationary: still,
            level,
            scatter,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(i: usize) -> Vector6<f64> {
        // Deterministic, roughly unit-variance values.
        Vector6::from_fn(|a, _| {
            let x = ((i * 7919 + a * 104_729) % 1000) as f64 / 1000.0;
            (x - 0.5) * 12f64.sqrt()
        })
    }

    #[test]
    fn noise_is_stationary_a_ramp_or_a_bump_is_not() {
        let mut st = Stationarity::new(50);
        for i in 0..150 {
            st.push(&(noise(i) + Vector6::repeat(30.0)));
        }
        let v = st.verdict().unwrap();
        assert!(v.stationary, "{v:?}");
        assert!((v.level - Vector6::repeat(30.0)).norm() < 1.0);
        st.reset();
        assert!(st.verdict().is_none());
        for i in 0..150 {
            st.push(&(noise(i) + Vector6::repeat(0.05 * i as f64)));
        }
        assert!(!st.verdict().unwrap().stationary);
        // A symmetric bump: equal halves, but not still.
        st.reset();
        for i in 0..150 {
            let x = (i as f64 - 75.0) / 75.0;
            st.push(&(noise(i) + Vector6::repeat(3.0 * (1.0 - x * x))));
        }
        assert!(!st.verdict().unwrap().stationary);
    }

    /// The documented statistic computed from the last `3n` samples
    /// directly (no running sums): `(stationary, level, scatter)`.
    fn by_hand(window: &[Vector6<f64>], inflation: f64) -> (bool, Vector6<f64>, f64) {
        let n = window.len() / 3;
        let mean = |s: &[Vector6<f64>]| s.iter().sum::<Vector6<f64>>() / s.len() as f64;
        let level = mean(window);
        let v = window.iter().map(|z| (z - level).norm_squared()).sum::<f64>() / ((window.len() - 1) * 6) as f64;
        let parts: Vec<Vector6<f64>> = window.chunks(n).map(mean).collect();
        let mut still = v <= MAX_SCATTER;
        for j in 0..3 {
            for k in j + 1..3 {
                still &=
                    n as f64 / 2.0 * (parts[j] - parts[k]).norm_squared() <= MEAN_SHIFT_CHI2 * v.max(1.0) * inflation;
            }
        }
        (still, level, v)
    }

    #[test]
    fn the_running_verdict_is_the_statistic_of_the_last_window() {
        // A stream of noise with steps, ramps and a scatter that changes,
        // longer than the re-summing period, with the part length changed
        // and the mean inflation set (and rejected when below 1 or NaN):
        // after every sample the verdict is the documented statistic of the
        // last 3n samples, and both verdicts occur. (The part length is set
        // at sample 1000, which restarts the count to the re-summing at
        // 1000 + RESUM_EVERY.)
        let mut rng = crate::test_support::Rng::new(61);
        let mut st = Stationarity::new(12);
        let mut history: Vec<Vector6<f64>> = Vec::new();
        let mut seen = [0usize; 2];
        let mut inflation = 1.0;
        for i in 0..(RESUM_EVERY + 1600) {
            match i {
                1000 => {
                    st.set_part(9);
                    history.clear();
                }
                1500 => {
                    st.set_mean_inflation(4.0);
                    inflation = 4.0;
                }
                2000 => st.set_mean_inflation(f64::NAN),
                2100 => {
                    st.set_mean_inflation(0.5);
                    inflation = 1.0;
                }
                3000 => {
                    st.set_mean_inflation(2.5);
                    inflation = 2.5;
                }
                _ => {}
            }
            if i == 2000 {
                inflation = 1.0;
            }
            let sd = if (i / 300) % 3 == 2 { 1.6 } else { 1.0 };
            let level = match (i / 100) % 5 {
                0 => 0.0,
                1 => 3.0,
                2 => 0.02 * (i % 100) as f64,
                3 => -1.0,
                _ => 0.6 * ((i % 100) as f64 / 15.0).sin(),
            };
            let z = Vector6::from_fn(|_, _| sd * rng.gaussian() + level);
            st.push(&z);
            history.push(z);
            let window = 3 * st.part();
            // Every sample around the changes of settings and after the
            // re-summing, every 7th in between (debug builds are slow).
            if (1500..1000 + RESUM_EVERY).contains(&i) && i % 7 != 0 {
                continue;
            }
            match st.verdict() {
                None => assert!(history.len() < window, "sample {i}"),
                Some(v) => {
                    assert!(history.len() >= window, "sample {i}");
                    let (still, level, scatter) = by_hand(&history[history.len() - window..], inflation);
                    assert!((v.level - level).norm() <= 1e-9, "sample {i}");
                    assert!(
                        (v.scatter - scatter).abs() <= 1e-9,
                        "sample {i}: {} vs {scatter}",
                        v.scatter
                    );
                    assert_eq!(v.stationary, still, "sample {i}: {v:?}");
                    // The running sums per part, newest part first.
                    let n = st.part();
                    for (k, sum) in st.sums.iter().enumerate() {
                        let end = history.len() - k * n;
                        let by_hand: Vector6<f64> = history[end - n..end].iter().sum();
                        assert!((sum - by_hand).norm() <= 1e-9, "sample {i}, part {k}");
                    }
                    seen[usize::from(still)] += 1;
                }
            }
        }
        assert!(seen[0] > 100 && seen[1] > 100, "{seen:?}");
    }

    #[test]
    fn rounding_does_not_build_up_over_long_events() {
        // A level of 1e9 for RESUM_EVERY samples, then unit noise: the
        // running sum of squares subtracts terms of 1e18 and keeps their
        // rounding (~1e2) until the sums are recomputed from the window.
        // Once the large samples have left the window and the sums have been
        // recomputed, the scatter is the window's to rounding.
        let mut st = Stationarity::new(10);
        let mut rng = crate::test_support::Rng::new(71);
        let mut last = Vec::new();
        for i in 0..3 * RESUM_EVERY {
            let level = if i < RESUM_EVERY { 1e9 } else { 0.0 };
            let z = Vector6::from_fn(|_, _| level + rng.gaussian());
            st.push(&z);
            last.push(z);
        }
        let window = &last[last.len() - st.window()..];
        let (_, level, scatter) = by_hand(window, 1.0);
        let v = st.verdict().unwrap();
        assert!((v.scatter - scatter).abs() <= 1e-9, "{} vs {scatter}", v.scatter);
        assert!((v.level - level).norm() <= 1e-9);
    }

    #[test]
    fn the_part_is_clamped_to_the_allocated_window() {
        // `new` allocates the window once: `set_part` can shorten it, not
        // lengthen it, and a part of 0 is 1.
        let mut st = Stationarity::new(3);
        assert_eq!(st.part(), MIN_PART_SAMPLES);
        st.set_part(50);
        assert_eq!((st.part(), st.window()), (MIN_PART_SAMPLES, 3 * MIN_PART_SAMPLES));
        st.set_part(0);
        assert_eq!(st.part(), 1);
        st.set_part(5);
        for i in 0..14 {
            st.push(&noise(i));
            assert_eq!(st.is_full(), i >= 14, "{i}");
        }
        st.push(&noise(14));
        assert!(st.is_full() && st.verdict().is_some());
    }

    #[test]
    fn the_window_slides() {
        let mut st = Stationarity::new(10);
        for i in 0..1000 {
            let level = if i < 500 { 0.0 } else { 50.0 };
            st.push(&(noise(i) + Vector6::repeat(level)));
        }
        let v = st.verdict().unwrap();
        assert!(v.stationary);
        assert!((v.level - Vector6::repeat(50.0)).norm() < 2.0);
        st.set_part(5);
        assert_eq!(st.window(), 15);
        for i in 0..15 {
            st.push(&noise(i));
        }
        assert!(st.verdict().unwrap().stationary);
    }
}
