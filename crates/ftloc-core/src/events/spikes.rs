//! Spike removal: a Hampel filter with a small look-ahead, ahead of event
//! detection, so that an isolated outlier never starts, extends, splits or
//! joins an event, and never enters a baseline or an estimate.
//!
//! # Rule
//! With half-width `H` (1 to [`MAX_HALF_WIDTH`] samples), the sample `xᵢ`
//! is judged in the window `xᵢ₋ₕ … xᵢ₊ₕ` (truncated at the ends of the
//! stream). On each axis `a` let `med` be the window's median and `MAD` the
//! median of `|xⱼ - med|`. The sample is a **spike** when on some axis
//!
//! ```text
//! |xᵢ - med| > k · max(σₐ, 1.4826 · MAD)
//! ```
//!
//! with `σₐ` the axis' noise standard deviation and `k` =
//! [`super::EventConfig::spike_sigma`] (default 6). This is Hampel's
//! identifier (Hampel 1974; Pearson 2002) with the noise level as a floor
//! of the local scale. Its properties, which the event layer relies on:
//!
//! * a burst of up to `H` samples in a window of `2H + 1` moves neither the
//!   median nor the MAD much (50 % breakdown), so it is found whatever its
//!   size and axis; a burst of `H + 1` or more is not a spike (it is signal,
//!   or a transient for the detector's duration test);
//! * a monotone stretch (a rising or falling force, a step) never flags: the
//!   centre sample of a monotone window *is* its median;
//! * a smooth peak or ringing spreads the window, which raises the MAD with
//!   it, so real signal at the sensor's bandwidth is kept;
//! * on white Gaussian noise `xᵢ - med` has a standard deviation of about
//!   `1.1 σ`, so at `k = 6` a quiet sample is flagged with probability
//!   below `10⁻⁶`, and losing one quiet sample is harmless anyway.
//!
//! Spikes are **removed** (not replaced): the detector and the estimators
//! never see them, and they are counted.
//!
//! # Cost
//! On quiet stretches the nearest neighbours decide: once a majority of the
//! window lies within `kσₐ` of `xᵢ` on every axis, so does every axis'
//! median. Elsewhere one exact, branch-free count decides almost every axis:
//! the median of the `n` window samples lies in `[xᵢ - kσₐ, xᵢ + kσₐ]`
//! exactly when fewer than `⌈n/2⌉` of them lie below that band and fewer
//! than `⌈n/2⌉` above it (the median is an order statistic; for even `n`
//! both middle values are in the band). Then `|xᵢ - med| ≤ kσₐ ≤ k ·
//! scale` and `xᵢ` is no spike on that axis: quiet stretches, ramps, steps
//! and smooth peaks all pass here. Only the other axes (at a spike, or
//! where the signal turns faster than `kσₐ` a sample) compute the median
//! and MAD by sorting the window. The filter's memory is a fixed array; it
//! never allocates.
//!
//! # Delay
//! A sample is decided once the `H` samples after it have arrived:
//! [`SpikeFilter::push`] returns the sample `H` places back, and
//! [`SpikeFilter::flush`] the last `H` at the end of the stream.
//!
//! # References
//! * F. R. Hampel, "The influence curve and its role in robust estimation",
//!   JASA 69, 1974.
//! * R. K. Pearson, "Outliers in process modeling and identification",
//!   IEEE Trans. Control Systems Technology 10(1), 2002.

use crate::noise::NoiseModel;
use crate::noise_estimate::MAD_TO_SIGMA;
use crate::sample::TimedWrench;
use crate::wrench::Wrench;

/// Largest half-width of the filter (samples).
pub const MAX_HALF_WIDTH: usize = 4;

/// Ring capacity: a power of two at least `2 MAX_HALF_WIDTH + 1`, so that
/// the ring index is a mask.
const CAPACITY: usize = 16;
const MASK: usize = CAPACITY - 1;

/// What the filter decided about one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Filtered {
    /// A clean sample, to pass on.
    Clean(TimedWrench),
    /// A spike, removed.
    Spike(TimedWrench),
}

/// The spike filter (module docs). `Copy`-sized state, no allocation.
#[derive(Debug, Clone)]
pub struct SpikeFilter {
    half_width: usize,
    k: f64,
    sigma: [f64; 6],
    /// `k σₐ`, the cheap test's bound per axis.
    bound: [f64; 6],
    window: [TimedWrench; CAPACITY],
    /// The window's wrenches as rows `[f; m]` (same slots as `window`).
    rows: [[f64; 6]; CAPACITY],
    /// Index of the oldest sample held.
    head: usize,
    len: usize,
    /// Samples of the window that were already passed on (left of the
    /// next sample to decide).
    decided: usize,
    spikes: u64,
    /// Whether the previous sample sat in a quiet stretch (a majority of
    /// its window within kσ on every axis): only then is the majority test
    /// tried first.
    quiet_run: bool,
}

impl SpikeFilter {
    /// A filter of half-width `half_width` (0 passes every sample through
    /// at once; at most [`MAX_HALF_WIDTH`]) and threshold `k` local scales,
    /// for a stream with noise `noise`.
    pub fn new(half_width: usize, k: f64, noise: &NoiseModel) -> Self {
        let f = noise.force_std_n();
        let m = noise.torque_std_n_m();
        let sigma = [f.x, f.y, f.z, m.x, m.y, m.z];
        Self {
            half_width: half_width.min(MAX_HALF_WIDTH),
            k,
            sigma,
            bound: sigma.map(|s| k * s),
            window: [TimedWrench::new(0.0, Wrench::default()); CAPACITY],
            rows: [[0.0; 6]; CAPACITY],
            head: 0,
            len: 0,
            decided: 0,
            spikes: 0,
            quiet_run: true,
        }
    }

    /// The half-width for a stream at `rate_hz` (see
    /// [`super::EventConfig::spike_max_secs`]): `min(max_samples,
    /// max(1, ⌊max_secs · rate⌋))`, 0 when `max_samples` is 0.
    pub fn half_width_for(max_samples: usize, max_secs: f64, rate_hz: Option<f64>) -> usize {
        if max_samples == 0 {
            return 0;
        }
        let by_time = rate_hz
            .filter(|r| r.is_finite() && *r > 0.0)
            .map_or(max_samples, |r| ((max_secs * r).floor() as usize).max(1));
        max_samples.min(by_time).min(MAX_HALF_WIDTH)
    }

    /// The half-width `H` (the delay, in samples).
    pub fn half_width(&self) -> usize {
        self.half_width
    }

    /// Spikes removed so far.
    pub fn spikes(&self) -> u64 {
        self.spikes
    }

    /// Feeds one sample; returns the decision about the sample `H` places
    /// back, once there is one.
    pub fn push(&mut self, sample: &TimedWrench) -> Option<Filtered> {
        if self.half_width == 0 {
            return Some(Filtered::Clean(*sample));
        }
        if self.len == 2 * self.half_width + 1 {
            // Drop the oldest (already decided) sample.
            self.head = (self.head + 1) & MASK;
            self.len -= 1;
            self.decided -= 1;
        }
        let slot = (self.head + self.len) & MASK;
        self.window[slot] = *sample;
        let (f, m) = (sample.wrench.force, sample.wrench.torque);
        self.rows[slot] = [f.x, f.y, f.z, m.x, m.y, m.z];
        self.len += 1;
        // The next sample to decide has `H` samples after it?
        if self.len - self.decided > self.half_width {
            Some(self.decide_next())
        } else {
            None
        }
    }

    /// At the end of the stream: the decision about the next sample still
    /// held (the last `H`), oldest first; `None` once all are passed on,
    /// after which the filter is empty and takes a new stream.
    pub fn flush(&mut self) -> Option<Filtered> {
        if self.decided < self.len {
            Some(self.decide_next())
        } else {
            self.head = 0;
            self.len = 0;
            self.decided = 0;
            None
        }
    }

    fn get(&self, i: usize) -> &TimedWrench {
        &self.window[(self.head + i) & MASK]
    }

    fn row(&self, i: usize) -> &[f64; 6] {
        &self.rows[(self.head + i) & MASK]
    }

    /// Decides the sample at index `decided` of the window.
    fn decide_next(&mut self) -> Filtered {
        let c = self.decided;
        self.decided += 1;
        let sample = *self.get(c);
        // The window: up to H samples on each side of c.
        let lo = c.saturating_sub(self.half_width);
        let hi = (c + self.half_width + 1).min(self.len);
        if self.is_spike(c, lo, hi) {
            self.spikes += 1;
            Filtered::Spike(sample)
        } else {
            Filtered::Clean(sample)
        }
    }

    fn is_spike(&mut self, c: usize, lo: usize, hi: usize) -> bool {
        let n = hi - lo;
        if n < 3 {
            return false;
        }
        let x = *self.row(c);
        // Quiet stretches: a majority within kσ of x on every axis at once
        // puts every axis' median within kσ of x. Nearest neighbours first,
        // stopping as soon as they make a majority (the centre counts).
        let need = n / 2 + 1;
        let mut close = 1;
        for d in 1..=if self.quiet_run { self.half_width } else { 0 } {
            // (`c - d` is at least `lo` when `c >= d`, and wraps to an
            // index past `hi` when `c < d`.)
            for j in [c.wrapping_sub(d), c + d] {
                if j >= hi {
                    continue;
                }
                let y = self.row(j);
                let mut inside = true;
                for a in 0..6 {
                    inside &= (y[a] - x[a]).abs() <= self.bound[a];
                }
                close += usize::from(inside);
            }
            if close >= need {
                return false;
            }
        }
        // Per axis, how many window samples lie below `x - kσ` and above
        // `x + kσ` (branch-free; the centre counts in neither).
        let mut below = [0usize; 6];
        let mut above = [0usize; 6];
        for j in lo..hi {
            let y = self.row(j);
            for a in 0..6 {
                below[a] += usize::from(y[a] < x[a] - self.bound[a]);
                above[a] += usize::from(y[a] > x[a] + self.bound[a]);
            }
        }
        // All but `need` samples outside the band on some axis: the next
        // sample may well find its majority.
        let outside: usize = below.iter().chain(&above).sum();
        self.quiet_run = outside + need <= n;
        // The median lies within kσ of x exactly when fewer than
        // ⌈n/2⌉ samples lie on either side of that band; then x is no spike.
        let limit = n.div_ceil(2);
        let mut values = [0.0; CAPACITY];
        (0..6).any(|a| {
            if below[a] < limit && above[a] < limit {
                return false;
            }
            for (k, j) in (lo..hi).enumerate() {
                values[k] = self.row(j)[a];
            }
            self.axis_flags(&mut values[..n], x[a], a)
        })
    }

    /// Whether `x` (the centre of `values`) is a spike on axis `a`: the
    /// Hampel rule with the median and MAD of `values`.
    fn axis_flags(&self, values: &mut [f64], x: f64, a: usize) -> bool {
        let med = median_in_place(values);
        for v in values.iter_mut() {
            *v = (*v - med).abs();
        }
        let mad = median_in_place(values);
        let scale = self.sigma[a].max(MAD_TO_SIGMA * mad);
        (x - med).abs() > self.k * scale
    }
}

/// Median of a short slice (sorted in place; insertion sort, n ≤ 9).
fn median_in_place(v: &mut [f64]) -> f64 {
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 && v[j - 1] > v[j] {
            v.swap(j - 1, j);
            j -= 1;
        }
    }
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// The rule of the module docs, computed the plain way: sort every
    /// axis' window, whatever the sample.
    fn hampel_reference(rows: &[[f64; 6]], h: usize, k: f64, sigma: &[f64; 6]) -> Vec<bool> {
        (0..rows.len())
            .map(|c| {
                let lo = c.saturating_sub(h);
                let hi = (c + h + 1).min(rows.len());
                if hi - lo < 3 {
                    return false;
                }
                (0..6).any(|a| {
                    let mut v: Vec<f64> = rows[lo..hi].iter().map(|r| r[a]).collect();
                    v.sort_by(f64::total_cmp);
                    let median = |v: &[f64]| {
                        let n = v.len();
                        if n % 2 == 1 {
                            v[n / 2]
                        } else {
                            0.5 * (v[n / 2 - 1] + v[n / 2])
                        }
                    };
                    let med = median(&v);
                    let mut d: Vec<f64> = v.iter().map(|x| (x - med).abs()).collect();
                    d.sort_by(f64::total_cmp);
                    let scale = sigma[a].max(MAD_TO_SIGMA * median(&d));
                    (rows[c][a] - med).abs() > k * scale
                })
            })
            .collect()
    }

    /// A xorshift generator: the test needs no crate.
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn normal(&mut self) -> f64 {
            let (u, v) = (self.uniform().max(1e-300), self.uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }
    }

    /// Quiet noise, ramps, steps, fast sines and spikes of every size, with
    /// the filter's decisions (including the flushed tail) equal to the
    /// plain rule's for every half-width.
    #[test]
    fn decisions_equal_the_plain_rule() {
        let noise = NoiseModel::isotropic(0.05, 0.002).unwrap();
        let sigma = [0.05, 0.05, 0.05, 0.002, 0.002, 0.002];
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut rows = Vec::new();
        for i in 0..6000 {
            let t = i as f64 * 1e-3;
            let segment = (i / 500) % 4;
            let mut r = [0.0; 6];
            for (a, x) in r.iter_mut().enumerate() {
                let s = sigma[a];
                let signal = match segment {
                    0 => 0.0,
                    1 => 400.0 * s * (t * 7.0 + a as f64).sin() * (1.0 + (t * 3.0).sin()),
                    2 => s * 20.0 * ((i / 37) % 3) as f64,
                    _ => s * 30.0 * (t * 180.0 + a as f64).sin(),
                };
                *x = signal + s * rng.normal();
            }
            if rng.uniform() < 0.03 {
                let a = (rng.uniform() * 6.0) as usize;
                let len = 1 + (rng.uniform() * 4.0) as usize;
                let size = sigma[a] * 200.0 * (rng.uniform() - 0.5);
                rows.push(r);
                for _ in 1..len {
                    let mut q = r;
                    q[a] += size;
                    rows.push(q);
                }
                rows.last_mut().unwrap()[a] += size;
            } else {
                rows.push(r);
            }
        }
        for h in 1..=MAX_HALF_WIDTH {
            let expected = hampel_reference(&rows, h, 6.0, &sigma);
            let mut filter = SpikeFilter::new(h, 6.0, &noise);
            let mut got = Vec::new();
            for (i, r) in rows.iter().enumerate() {
                let w = Wrench::new(Vector3::new(r[0], r[1], r[2]), Vector3::new(r[3], r[4], r[5]));
                got.extend(filter.push(&TimedWrench::new(i as f64, w)));
            }
            got.extend(std::iter::from_fn(|| filter.flush()));
            assert_eq!(got.len(), rows.len());
            for (i, (g, e)) in got.iter().zip(&expected).enumerate() {
                let (time, spike) = match g {
                    Filtered::Clean(s) => (s.time_secs, false),
                    Filtered::Spike(s) => (s.time_secs, true),
                };
                assert_eq!(time, i as f64, "h {h}: order");
                assert_eq!(spike, *e, "h {h}, sample {i}");
            }
            let flagged = expected.iter().filter(|x| **x).count();
            assert_eq!(filter.spikes(), flagged as u64);
            assert!(flagged > 50, "h {h}: the data must hold spikes ({flagged})");
        }
    }

    /// The half-width from the rate and its bounds; 0 passes every sample at
    /// once, whatever its size.
    #[test]
    fn the_half_width_follows_the_rate_within_its_bounds() {
        assert_eq!(SpikeFilter::half_width_for(0, 0.005, Some(1000.0)), 0);
        assert_eq!(SpikeFilter::half_width_for(3, 0.005, Some(1000.0)), 3);
        assert_eq!(SpikeFilter::half_width_for(3, 0.005, Some(400.0)), 2);
        assert_eq!(SpikeFilter::half_width_for(3, 0.005, Some(100.0)), 1);
        assert_eq!(SpikeFilter::half_width_for(9, 1.0, Some(1000.0)), MAX_HALF_WIDTH);
        for rate in [None, Some(0.0), Some(-5.0), Some(f64::NAN), Some(f64::INFINITY)] {
            assert_eq!(SpikeFilter::half_width_for(3, 0.005, rate), 3, "{rate:?}");
        }
        let noise = NoiseModel::isotropic(0.05, 0.002).unwrap();
        assert_eq!(SpikeFilter::new(9, 6.0, &noise).half_width(), MAX_HALF_WIDTH);
        assert_eq!(SpikeFilter::new(2, 6.0, &noise).half_width(), 2);
        let mut pass = SpikeFilter::new(0, 6.0, &noise);
        for i in 0..20 {
            let size = if i == 10 { 1e6 } else { 0.0 };
            let s = TimedWrench::new(i as f64, Wrench::new(Vector3::new(size, 0.0, 0.0), Vector3::zeros()));
            assert_eq!(pass.push(&s), Some(Filtered::Clean(s)));
        }
        assert_eq!(pass.flush(), None);
        assert_eq!(pass.spikes(), 0);
    }

    /// After a flush the filter takes a new stream as a new filter would
    /// (the same decisions, one spike more counted), and a stream shorter
    /// than the window is decided at the flush.
    #[test]
    fn a_flushed_filter_takes_a_new_stream() {
        let noise = NoiseModel::isotropic(0.05, 0.002).unwrap();
        let mut rng = crate::test_support::Rng::new(21);
        let stream: Vec<TimedWrench> = (0..40)
            .map(|i| {
                let spike = if i == 17 || i == 30 { 5.0 } else { 0.0 };
                let f = Vector3::new(
                    spike + 0.05 * rng.gaussian(),
                    0.05 * rng.gaussian(),
                    0.05 * rng.gaussian(),
                );
                TimedWrench::new(i as f64 * 1e-3, Wrench::new(f, Vector3::zeros()))
            })
            .collect();
        let decide = |filter: &mut SpikeFilter, samples: &[TimedWrench]| {
            let mut out: Vec<Filtered> = samples.iter().filter_map(|s| filter.push(s)).collect();
            out.extend(std::iter::from_fn(|| filter.flush()));
            out
        };
        for h in 1..=MAX_HALF_WIDTH {
            let mut filter = SpikeFilter::new(h, 6.0, &noise);
            let first = decide(&mut filter, &stream);
            let spikes: Vec<f64> = first
                .iter()
                .filter_map(|f| match f {
                    Filtered::Spike(s) => Some(s.time_secs),
                    Filtered::Clean(_) => None,
                })
                .collect();
            assert_eq!(spikes, vec![0.017, 0.030], "h {h}");
            assert_eq!(decide(&mut filter, &stream), first, "h {h}");
            assert_eq!(filter.spikes(), 4);
            // Two samples: no window of 3, both clean, in order.
            let mut short = SpikeFilter::new(h, 6.0, &noise);
            let two = decide(&mut short, &stream[16..18]);
            assert_eq!(
                two,
                vec![Filtered::Clean(stream[16]), Filtered::Clean(stream[17])],
                "h {h}"
            );
        }
    }

    /// The decisions of a filter over `rows` (one stream, flushed).
    fn decisions(filter: &mut SpikeFilter, rows: &[[f64; 6]]) -> Vec<bool> {
        let mut got = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            let w = Wrench::new(Vector3::new(r[0], r[1], r[2]), Vector3::new(r[3], r[4], r[5]));
            got.extend(filter.push(&TimedWrench::new(i as f64, w)));
        }
        got.extend(std::iter::from_fn(|| filter.flush()));
        got.iter().map(|f| matches!(f, Filtered::Spike(_))).collect()
    }

    /// The cases the long mixed stream above does not reach: spikes in
    /// the first and last samples (truncated windows, of even length too),
    /// a spike on all six axes at once (an electrical glitch), a new
    /// stream after a flush whose first samples sit at the old stream's
    /// level, and a sample exactly `k σ` from the median (kept: the rule
    /// is strict). The plain rule decides each.
    #[test]
    fn the_ends_of_a_stream_glitches_on_every_axis_and_the_threshold() {
        let noise = NoiseModel::isotropic(0.05, 0.002).unwrap();
        let sigma = [0.05, 0.05, 0.05, 0.002, 0.002, 0.002];
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        let mut quiet = |n: usize| -> Vec<[f64; 6]> {
            (0..n)
                .map(|_| std::array::from_fn(|a| sigma[a] * rng.normal()))
                .collect()
        };
        let spike = |r: &mut [f64; 6], axes: std::ops::Range<usize>| {
            for a in axes {
                r[a] += 100.0 * sigma[a];
            }
        };
        for h in 1..=MAX_HALF_WIDTH {
            for at in [0, 1, 2, 3, 20, 36, 37, 38, 39] {
                for axes in [0..1, 4..5, 0..6] {
                    let mut rows = quiet(40);
                    spike(&mut rows[at], axes.clone());
                    let expected = hampel_reference(&rows, h, 6.0, &sigma);
                    let got = decisions(&mut SpikeFilter::new(h, 6.0, &noise), &rows);
                    assert_eq!(got, expected, "h {h}, spike at {at} on {axes:?}");
                    if at >= h.min(2) && at + h.min(2) < 40 {
                        assert!(got[at], "h {h}, spike at {at} on {axes:?} found");
                    }
                }
            }
            // A stream at 5 N on x, flushed, then one that starts quiet
            // with a 5 N spike: the old samples are no part of the window.
            let mut filter = SpikeFilter::new(h, 6.0, &noise);
            let mut old = quiet(40);
            for r in &mut old {
                r[0] += 5.0;
            }
            decisions(&mut filter, &old);
            let mut rows = quiet(40);
            rows[0][0] += 5.0;
            rows[1][0] += 5.0 * f64::from(u8::from(h >= 2));
            let expected = hampel_reference(&rows, h, 6.0, &sigma);
            assert_eq!(decisions(&mut filter, &rows), expected, "h {h}, after a flush");
        }
        // Exactly at the threshold: median 0, MAD 1 (the local scale
        // 1.4826 above σ), |x - med| = k · 1.4826 · MAD as the filter
        // computes it: kept; one step of the floating point above: flagged.
        let t = 6.0 * (MAD_TO_SIGMA * 1.0);
        for (x, flagged) in [(t, false), (t.next_up(), true)] {
            let mut rows = vec![[0.0; 6]; 9];
            for (i, v) in [0.0, 0.0, -1.0, 1.0, x, 0.0, 1.0, -1.0, 0.0].into_iter().enumerate() {
                rows[i][0] = v;
            }
            let got = decisions(&mut SpikeFilter::new(4, 6.0, &noise), &rows);
            assert_eq!(got[4], flagged, "x = {x}");
            assert_eq!(got, hampel_reference(&rows, 4, 6.0, &sigma), "x = {x}");
        }
        // A window of four at the stream's start, whose median is the mean
        // of its middle two (0.2 here, not 0.4): x = 3.3 is 3.1 from it,
        // over 6 σ = 3.
        let coarse = NoiseModel::isotropic(0.5, 0.5).unwrap();
        let mut rows = vec![[0.0; 6]; 9];
        rows[0][0] = 3.3;
        rows[3][0] = 0.4;
        let got = decisions(&mut SpikeFilter::new(3, 6.0, &coarse), &rows);
        assert_eq!(got, hampel_reference(&rows, 3, 6.0, &[0.5; 6]));
        assert!(got[0] && got.iter().filter(|f| **f).count() == 1, "{got:?}");
    }
}
