//! The sensor noise level estimated from the log itself.
//!
//! # Per-axis robust standard deviation
//! For each of the six axes, [`estimate_noise`] takes the median absolute
//! deviation from the median, `σ̂ = 1.4826 · MAD` (consistent for Gaussian
//! noise; 50 % breakdown, so a few spikes or the edge of a contact in the
//! window do not inflate it; Hampel 1974, Rousseeuw & Croux 1993).
//!
//! # Quantisation floor
//! A sensor that reports in steps of `q` (e.g. 0.01 N on a Robotiq FT 300)
//! can show a MAD of 0 when its noise is below the step. Rounding to a step
//! `q` adds an error uniform on `[-q/2, q/2]`, of variance `q²/12` (Widrow &
//! Kollár 2008), so the variance is floored at `q²/12`, with `q` the smallest
//! positive gap between distinct values of the axis. An axis that is
//! constant over the window borrows the smallest step found on the other axes
//! of its kind (force or torque); when all three are constant there is no way
//! to tell the noise level and the estimate is refused.
//!
//! The axes are treated as independent (a diagonal covariance). Give the
//! noise model explicitly when the sensor's axes are strongly correlated.
//!
//! # References
//! * F. R. Hampel, "The influence curve and its role in robust estimation",
//!   JASA 69, 1974.
//! * P. J. Rousseeuw, C. Croux, "Alternatives to the median absolute
//!   deviation", JASA 88, 1993.
//! * B. Widrow, I. Kollár, *Quantization Noise*, Cambridge UP, 2008.

use nalgebra::Vector3;

use crate::error::{CoreError, Result};
use crate::noise::NoiseModel;
use crate::sample::Sample;
use crate::wrench::Wrench;

/// `1/Φ⁻¹(3/4)`: makes the MAD a consistent estimator of a Gaussian σ.
pub const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

/// Fewest samples [`estimate_noise`] accepts.
pub const MIN_NOISE_SAMPLES: usize = 10;

/// Fewest samples per window of [`find_quiet_noise`]: windows are widened
/// to hold at least this many.
pub const MIN_WINDOW_SAMPLES: usize = 50;

/// Axis names, `[f; m]` order.
const AXES: [&str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];

/// Robust location and scale of one axis: (median, MAD-based σ, smallest
/// positive gap), sorting `values` in place.
fn axis_stats(values: &mut [f64]) -> (f64, f64, Option<f64>) {
    values.sort_by(f64::total_cmp);
    let median = median_sorted(values);
    let gap = values
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .min_by(f64::total_cmp);
    let mut dev: Vec<f64> = values.iter().map(|v| (v - median).abs()).collect();
    dev.sort_by(f64::total_cmp);
    (median, MAD_TO_SIGMA * median_sorted(&dev), gap)
}

fn median_sorted(v: &[f64]) -> f64 {
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Per-axis standard deviations `[f; m]` of a quiet stretch (see the module
/// docs).
///
/// # Errors
/// Fewer than [`MIN_NOISE_SAMPLES`] wrenches, a non-finite wrench, or three
/// constant axes of one kind.
pub fn estimate_noise_std(wrenches: &[Wrench]) -> Result<[f64; 6]> {
    if wrenches.len() < MIN_NOISE_SAMPLES {
        return Err(CoreError::TooFewSamples {
            needed: MIN_NOISE_SAMPLES,
            got: wrenches.len(),
        });
    }
    for w in wrenches {
        w.check_finite()?;
    }
    let mut values = vec![0.0; wrenches.len()];
    let mut sigma = [0.0; 6];
    let mut gaps = [None; 6];
    for axis in 0..6 {
        for (v, w) in values.iter_mut().zip(wrenches) {
            *v = w.to_vector()[axis];
        }
        let (_, s, gap) = axis_stats(&mut values);
        sigma[axis] = s;
        gaps[axis] = gap;
    }
    let mut std = [0.0; 6];
    for kind in [0usize, 3] {
        let smallest_gap = gaps[kind..kind + 3].iter().flatten().copied().min_by(f64::total_cmp);
        for axis in kind..kind + 3 {
            let Some(q) = gaps[axis].or(smallest_gap) else {
                return Err(CoreError::Degenerate {
                    reason: format!(
                        "the {} axes are constant over the quiet window (e.g. {}): their noise level \
                         cannot be estimated; give the noise model explicitly",
                        if kind == 0 { "force" } else { "torque" },
                        AXES[axis]
                    ),
                });
            };
            std[axis] = (sigma[axis] * sigma[axis]).max(q * q / 12.0).sqrt();
        }
    }
    Ok(std)
}

/// The noise model of a quiet stretch: per-axis robust standard deviations
/// with the quantisation floor (module docs), independent axes.
///
/// # Errors
/// As [`estimate_noise_std`].
pub fn estimate_noise(wrenches: &[Wrench]) -> Result<NoiseModel> {
    let s = estimate_noise_std(wrenches)?;
    NoiseModel::per_axis(Vector3::new(s[0], s[1], s[2]), Vector3::new(s[3], s[4], s[5]))
}

/// The noise of the quietest part of `samples` (typically a prefix of the
/// log).
///
/// The samples are cut into consecutive windows of `window_secs` (widened to
/// at least [`MIN_WINDOW_SAMPLES`] samples; a single window when there are
/// fewer than twice that), and each window's per-axis σ is estimated. The
/// quietest window minimises `Σ ln σ_axis²` (a scale-free "volume" of the
/// noise); every window whose σ is within 1.5× of the quietest's on all axes
/// is pooled (mean of the variances), which keeps the estimate from being
/// biased low by picking a minimum, while excluding windows that hold a
/// contact or motion. Non-finite samples are skipped.
///
/// # Errors
/// Fewer than [`MIN_NOISE_SAMPLES`] finite samples, a non-positive window,
/// or constant axes (see [`estimate_noise_std`]).
pub fn find_quiet_noise(samples: &[Sample], window_secs: f64) -> Result<NoiseModel> {
    find_quiet_window(samples, window_secs).map(|q| q.noise)
}

/// What [`find_quiet_window`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuietWindow {
    /// The pooled noise model (as [`find_quiet_noise`]).
    pub noise: NoiseModel,
    /// Time (s) of the quietest window's first sample.
    pub start_secs: f64,
    /// Time (s) of the quietest window's last sample.
    pub end_secs: f64,
    /// [`nonstationarity_ratio`] of the quietest window (about 1 for white
    /// noise; much more when even the quietest window holds a varying
    /// force).
    pub nonstationarity: f64,
    /// Number of windows pooled into `noise`.
    pub pooled_windows: usize,
}

/// [`find_quiet_noise`] with the location and stationarity of the quietest
/// window.
///
/// # Errors
/// As [`find_quiet_noise`].
pub fn find_quiet_window(samples: &[Sample], window_secs: f64) -> Result<QuietWindow> {
    if !(window_secs.is_finite() && window_secs > 0.0) {
        return Err(CoreError::InvalidConfig {
            name: "window_secs",
            value: window_secs.to_string(),
            reason: "must be finite and > 0",
        });
    }
    let finite: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.time_secs.is_finite() && s.wrench.check_finite().is_ok())
        .collect();
    if finite.len() < MIN_NOISE_SAMPLES {
        return Err(CoreError::TooFewSamples {
            needed: MIN_NOISE_SAMPLES,
            got: finite.len(),
        });
    }
    // Window boundaries by time, widened to MIN_WINDOW_SAMPLES.
    let mut windows: Vec<(usize, usize)> = Vec::new();
    if finite.len() < 2 * MIN_WINDOW_SAMPLES {
        windows.push((0, finite.len()));
    } else {
        let mut start = 0;
        while start < finite.len() {
            let t0 = finite[start].time_secs;
            let mut end = start;
            while end < finite.len() && (finite[end].time_secs - t0 < window_secs || end - start < MIN_WINDOW_SAMPLES) {
                end += 1;
            }
            if finite.len() - end < MIN_WINDOW_SAMPLES {
                end = finite.len();
            }
            windows.push((start, end));
            start = end;
        }
    }
    // (window index, per-axis σ) of every window that could be estimated.
    let mut stds: Vec<(usize, [f64; 6])> = Vec::with_capacity(windows.len());
    let mut first_error = None;
    let mut wrenches = Vec::new();
    for (k, &(a, b)) in windows.iter().enumerate() {
        wrenches.clear();
        wrenches.extend(finite[a..b].iter().map(|s| s.wrench));
        match estimate_noise_std(&wrenches) {
            Ok(s) => stds.push((k, s)),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    let score = |s: &[f64; 6]| s.iter().map(|x| (x * x).ln()).sum::<f64>();
    let Some((best, quietest)) = stds.iter().min_by(|a, b| score(&a.1).total_cmp(&score(&b.1))).copied() else {
        return Err(first_error.unwrap_or(CoreError::TooFewSamples {
            needed: MIN_NOISE_SAMPLES,
            got: finite.len(),
        }));
    };
    let mut pooled = [0.0; 6];
    let mut count = 0usize;
    for (_, s) in stds.iter().filter(|(_, s)| (0..6).all(|i| s[i] <= 1.5 * quietest[i])) {
        for i in 0..6 {
            pooled[i] += s[i] * s[i];
        }
        count += 1;
    }
    let c = count.max(1) as f64;
    let p = pooled.map(|v| (v / c).sqrt());
    let (a, b) = windows[best];
    wrenches.clear();
    wrenches.extend(finite[a..b].iter().map(|s| s.wrench));
    Ok(QuietWindow {
        noise: NoiseModel::per_axis(Vector3::new(p[0], p[1], p[2]), Vector3::new(p[3], p[4], p[5]))?,
        start_secs: finite[a].time_secs,
        end_secs: finite[b - 1].time_secs,
        nonstationarity: nonstationarity_ratio(&wrenches),
        pooled_windows: count,
    })
}

/// A stationarity check for a stretch assumed quiet: the ratio, per axis, of
/// the robust σ of the values to the robust σ of the first differences
/// divided by √2. White noise gives about 1; a varying force (a contact,
/// motion) gives much more. Returns the largest ratio over the six axes
/// (`NaN` for fewer than [`MIN_NOISE_SAMPLES`] wrenches).
///
/// Sensor-internal low-pass filters raise the ratio too (correlated noise),
/// so use it with a generous threshold.
pub fn nonstationarity_ratio(wrenches: &[Wrench]) -> f64 {
    if wrenches.len() < MIN_NOISE_SAMPLES || wrenches.iter().any(|w| w.check_finite().is_err()) {
        return f64::NAN;
    }
    let diffs: Vec<Wrench> = wrenches.windows(2).map(|w| w[1] - w[0]).collect();
    let mut worst: f64 = 0.0;
    let mut values = vec![0.0; wrenches.len()];
    let mut dvalues = vec![0.0; diffs.len()];
    for axis in 0..6 {
        for (v, w) in values.iter_mut().zip(wrenches) {
            *v = w.to_vector()[axis];
        }
        for (v, w) in dvalues.iter_mut().zip(&diffs) {
            *v = w.to_vector()[axis];
        }
        let (_, s, gap) = axis_stats(&mut values);
        let (_, sd, _) = axis_stats(&mut dvalues);
        let floor = gap.map_or(0.0, |q| q / 12f64.sqrt());
        let level = s.max(floor);
        let diff = (sd / std::f64::consts::SQRT_2).max(floor);
        if diff > 0.0 {
            worst = worst.max(level / diff);
        }
    }
    worst
}

/// Per-axis noise from first differences, `σ̂ = 1.4826 · MAD(Δw) / √2`
/// (with the quantisation floor): insensitive to a slowly varying signal,
/// so usable when the log starts inside a contact. Underestimates noise
/// that is correlated between samples (filtered sensors).
///
/// # Errors
/// As [`estimate_noise`].
pub fn estimate_noise_from_differences(wrenches: &[Wrench]) -> Result<NoiseModel> {
    if wrenches.len() < MIN_NOISE_SAMPLES + 1 {
        return Err(CoreError::TooFewSamples {
            needed: MIN_NOISE_SAMPLES + 1,
            got: wrenches.len(),
        });
    }
    let diffs: Vec<Wrench> = wrenches.windows(2).map(|w| w[1] - w[0]).collect();
    let s = estimate_noise_std(&diffs)?;
    let r = std::f64::consts::FRAC_1_SQRT_2;
    NoiseModel::per_axis(Vector3::new(s[0], s[1], s[2]) * r, Vector3::new(s[3], s[4], s[5]) * r)
}

/// White-noise standard deviation per axis from differences of `order`
/// (2 or 3), `σ̂ = MAD_TO_SIGMA · MAD(Δᵏx) / √C(2k, k)`: a smooth motion's `k`-th
/// difference (`x⁽ᵏ⁾ Δtᵏ`) is far below the noise's, where first
/// differences still carry `ẋ Δt` (a turning gyro changes by more than its
/// noise from one reading to the next; a pose needs the third, its second
/// difference `p̈ Δt²` is of the order of micrometres). `None` for fewer
/// than 8 values or another order.
pub fn noise_sd_from_differences(values: &[Vector3<f64>], order: usize) -> Option<Vector3<f64>> {
    let (stencil, norm): (&[f64], f64) = match order {
        2 => (&[1.0, -2.0, 1.0], 6.0),
        3 => (&[-1.0, 3.0, -3.0, 1.0], 20.0),
        _ => return None,
    };
    if values.len() < 8 {
        return None;
    }
    let mut sd = Vector3::zeros();
    let mut d: Vec<f64> = Vec::with_capacity(values.len());
    for axis in 0..3 {
        d.clear();
        d.extend(
            values
                .windows(stencil.len())
                .map(|w| w.iter().zip(stencil).map(|(v, c)| v[axis] * c).sum::<f64>()),
        );
        if d.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let median = median_in_place(&mut d);
        for x in d.iter_mut() {
            *x = (*x - median).abs();
        }
        sd[axis] = MAD_TO_SIGMA * median_in_place(&mut d) / norm.sqrt();
    }
    Some(sd)
}

/// The median of finite values (reorders them; the upper middle one of an
/// even count).
fn median_in_place(v: &mut [f64]) -> f64 {
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftloc_seeded::SplitMix64;

    #[test]
    fn differences_see_the_noise_not_the_motion() {
        // A ramp-like signal changing by 5 sd per reading plus noise of sd 1.
        let mut state = 0x1234_5678_u64;
        let mut gauss = || {
            let mut u = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            };
            let (a, b) = (u().max(1e-300), u());
            (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
        };
        let v: Vec<Vector3<f64>> = (0..4000)
            .map(|i| {
                let x = i as f64;
                Vector3::new(
                    5.0 * x + gauss(),
                    0.001 * x * x + 2.0 * gauss(),
                    (x / 300.0).sin() * 400.0 + 0.5 * gauss(),
                )
            })
            .collect();
        let sd = noise_sd_from_differences(&v, 2).expect("enough");
        let sd3 = noise_sd_from_differences(&v, 3).expect("enough");
        for (got, want) in sd3.iter().zip([1.0, 2.0, 0.5]) {
            assert!((got / want - 1.0).abs() < 0.08, "third differences: {got} vs {want}");
        }
        for (got, want) in sd.iter().zip([1.0, 2.0, 0.5]) {
            assert!((got / want - 1.0).abs() < 0.06, "{got} vs {want}");
        }
        assert!(noise_sd_from_differences(&v[..7], 2).is_none());
        assert!(noise_sd_from_differences(&v, 4).is_none());
    }

    /// `n` wrenches of a constant load in Gaussian noise of sds `sf` (N) and `sm` (N·m).
    fn quiet(n: usize, sf: f64, sm: f64, rng: &mut SplitMix64) -> Vec<Wrench> {
        (0..n)
            .map(|_| {
                Wrench::new(
                    Vector3::new(
                        1.0 + sf * rng.gaussian(),
                        -2.0 + sf * rng.gaussian(),
                        3.0 + sf * rng.gaussian(),
                    ),
                    Vector3::new(sm * rng.gaussian(), sm * rng.gaussian(), 0.5 + sm * rng.gaussian()),
                )
            })
            .collect()
    }

    #[test]
    fn robust_std_is_close_to_the_truth() {
        let mut rng = SplitMix64::new(3);
        let ws = quiet(4000, 0.05, 0.002, &mut rng);
        let n = estimate_noise(&ws).unwrap();
        // MAD-based σ has relative sd ≈ 1.17/√(2n) ≈ 1.3 %: 5 sd = 7 %.
        for s in n.force_std_n().iter() {
            assert!((s / 0.05 - 1.0).abs() < 0.07, "{s}");
        }
        for s in n.torque_std_n_m().iter() {
            assert!((s / 0.002 - 1.0).abs() < 0.07, "{s}");
        }
    }

    #[test]
    fn quantised_constant_data_uses_the_step_floor_or_refuses() {
        // Noise far below the step: most values equal.
        let mut ws = vec![Wrench::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.1, 0.2, 0.3)); 100];
        ws[10].force.x += 0.01;
        ws[20].torque.y += 0.001;
        let n = estimate_noise(&ws).unwrap();
        let floor_f = 0.01 / 12f64.sqrt();
        for s in n.force_std_n().iter() {
            assert!((s - floor_f).abs() < 1e-9 * floor_f.max(1.0), "{s}");
        }
        let flat = vec![Wrench::default(); 100];
        assert!(matches!(estimate_noise(&flat), Err(CoreError::Degenerate { .. })));
    }

    #[test]
    fn the_quiet_window_is_preferred_over_a_contact() {
        let mut rng = SplitMix64::new(11);
        let ws = quiet(600, 0.05, 0.002, &mut rng);
        let mut samples: Vec<Sample> = ws
            .iter()
            .enumerate()
            .map(|(i, w)| Sample::new(i as f64 * 1e-3, *w))
            .collect();
        // A ramp in the second half.
        for (i, s) in samples.iter_mut().enumerate().skip(300) {
            s.wrench.force.z += (i - 300) as f64 * 0.01;
        }
        let n = find_quiet_noise(&samples, 0.1).unwrap();
        for s in n.force_std_n().iter() {
            assert!((s / 0.05 - 1.0).abs() < 0.25, "{s}");
        }
        let contact: Vec<Wrench> = samples.iter().map(|s| s.wrench).collect();
        assert!(nonstationarity_ratio(&contact[300..]) > 5.0);
        assert!(nonstationarity_ratio(&contact[..300]) < 1.5);
        let d = estimate_noise_from_differences(&contact[300..]).unwrap();
        assert!((d.force_std_n().z / 0.05 - 1.0).abs() < 0.3);
    }
}
