//! Preprocessing of a wrench stream: tare (bias removal), the source's
//! differences `dF = F(t) - F(t₀)`, and an optional low-pass filter.
//!
//! # Differences
//! Inside one contact the sensor reads `F(t) = F_c(t) + b` with a constant
//! `b` (bias, and tool gravity at a fixed orientation). Subtracting the
//! reading just before the contact, `dF = F(t) - F(t₀)`, cancels `b`, and
//! `dF` obeys the same point-contact relation `dm = p × df` as the contact
//! wrench itself (source method, step 1). The reference's own noise is
//! common to every `dF` of the event; [`crate::pipeline`] adds its effect to
//! the stated covariance.
//!
//! # Low-pass filter and correlated noise
//! [`LowPass`] is a first-order (exponential) or second-order (Butterworth,
//! bilinear transform with pre-warping) IIR filter per axis, unit DC gain.
//! Filtering white noise of covariance `Σ` with impulse response `hₖ` gives
//! samples of covariance `r Σ`, `r = Σ hₖ²` ([`LowPass::variance_ratio`]),
//! but they are correlated: their long-run variance is still `(Σ hₖ)² Σ = Σ`.
//! A least-squares fit that treats `N` filtered samples as independent with
//! covariance `r Σ` therefore claims an information `N/(r Σ)` while the data
//! hold only about `N/Σ` (for signals slower than the cutoff): its stated
//! covariance is too small by the factor `r`. The correction is an
//! effective sample size `N_eff = r N` ([`LowPass::effective_samples`]),
//! i.e. multiply the stated covariance by `1/r`
//! ([`LowPass::covariance_inflation`]), or equivalently give the estimator
//! the noise model of the *unfiltered* signal (what [`crate::pipeline`]
//! does); the per-sample statistic of the event detector, on the other hand,
//! needs the filtered covariance `r Σ` ([`LowPass::filtered_noise`]).
//! For the first-order filter `y ← y + α (x - y)`, `α = 1 - e^{-2π f_c/f_s}`,
//! `r = α / (2 - α)`.
//!
//! The filter delays the signal (about `1/(2π f_c)` for the first order,
//! [`LowPass::group_delay_secs`]); event times measured on a filtered
//! stream are late by about that much.
//!
//! # References
//! * S. Butterworth, "On the theory of filter amplifiers", 1930.
//! * A. V. Oppenheim, R. W. Schafer, *Discrete-Time Signal Processing*,
//!   3rd ed., 2010, §7.1 (bilinear transform).
//! * G. E. P. Box, G. M. Jenkins, *Time Series Analysis*, 1976 (variance of
//!   the mean of a correlated series).

use nalgebra::Vector6;

use crate::error::{CoreError, Result};
use crate::noise::NoiseModel;
use crate::sample::Sample;
use crate::wrench::Wrench;

/// Subtracts `baseline` (the bias: the reading with no contact) from every
/// sample's wrench.
pub fn tare(samples: &mut [Sample], baseline: &Wrench) {
    for s in samples {
        s.wrench = s.wrench - *baseline;
    }
}

/// The differences `dF = F(t) - F(t₀)` of the source method, with
/// `reference = F(t₀)`.
pub fn differences(wrenches: &[Wrench], reference: &Wrench) -> Vec<Wrench> {
    wrenches.iter().map(|w| *w - *reference).collect()
}

/// The mean wrench, `None` for an empty slice.
pub fn mean_wrench(wrenches: &[Wrench]) -> Option<Wrench> {
    if wrenches.is_empty() {
        return None;
    }
    let sum: Vector6<f64> = wrenches.iter().map(Wrench::to_vector).sum();
    Some(Wrench::from_vector(&(sum / wrenches.len() as f64)))
}

/// Order of a [`LowPass`] filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FilterOrder {
    /// First order (exponential smoothing), −20 dB/decade.
    First,
    /// Second-order Butterworth, −40 dB/decade, no overshoot in gain.
    #[default]
    Second,
}

/// Settings of a [`LowPass`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPassConfig {
    /// Cut-off frequency (Hz), `0 < cutoff_hz < rate_hz / 2`.
    pub cutoff_hz: f64,
    /// Sample rate (Hz) of the stream.
    pub rate_hz: f64,
    /// Filter order.
    pub order: FilterOrder,
}

impl LowPassConfig {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] for a non-finite or non-positive rate or
    /// cut-off, or a cut-off at or above the Nyquist frequency.
    pub fn validate(&self) -> Result<()> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(CoreError::InvalidConfig {
                name: "rate_hz",
                value: self.rate_hz.to_string(),
                reason: "must be finite and > 0",
            });
        }
        if !(self.cutoff_hz.is_finite() && self.cutoff_hz > 0.0 && self.cutoff_hz < 0.5 * self.rate_hz) {
            return Err(CoreError::InvalidConfig {
                name: "cutoff_hz",
                value: self.cutoff_hz.to_string(),
                reason: "must be > 0 and below half the sample rate (Nyquist)",
            });
        }
        Ok(())
    }
}

/// Per-axis IIR low-pass filter of a wrench stream (module docs). Fixed
/// state; [`LowPass::filter`] is O(1), allocation-free and starts at steady
/// state on the first sample (no start-up transient).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass {
    config: LowPassConfig,
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
    z1: Vector6<f64>,
    z2: Vector6<f64>,
    started: bool,
    variance_ratio: f64,
}

impl LowPass {
    /// A filter with these settings.
    ///
    /// # Errors
    /// Invalid settings ([`LowPassConfig::validate`]).
    pub fn new(config: LowPassConfig) -> Result<Self> {
        config.validate()?;
        let ratio = config.cutoff_hz / config.rate_hz;
        let (b0, b1, b2, a1, a2) = match config.order {
            FilterOrder::First => {
                let alpha = -(-2.0 * std::f64::consts::PI * ratio).exp_m1();
                (alpha, 0.0, 0.0, alpha - 1.0, 0.0)
            }
            FilterOrder::Second => {
                let k = (std::f64::consts::PI * ratio).tan();
                let sqrt2 = std::f64::consts::SQRT_2;
                let norm = 1.0 / (1.0 + sqrt2 * k + k * k);
                let b0 = k * k * norm;
                (
                    b0,
                    2.0 * b0,
                    b0,
                    2.0 * (k * k - 1.0) * norm,
                    (1.0 - sqrt2 * k + k * k) * norm,
                )
            }
        };
        let mut filter = Self {
            config,
            b0,
            b1,
            b2,
            a1,
            a2,
            z1: Vector6::zeros(),
            z2: Vector6::zeros(),
            started: false,
            variance_ratio: 1.0,
        };
        filter.variance_ratio = match config.order {
            FilterOrder::First => b0 / (2.0 - b0),
            FilterOrder::Second => filter.impulse_energy(),
        };
        Ok(filter)
    }

    /// A first-order filter.
    ///
    /// # Errors
    /// Invalid settings.
    pub fn first_order(cutoff_hz: f64, rate_hz: f64) -> Result<Self> {
        Self::new(LowPassConfig {
            cutoff_hz,
            rate_hz,
            order: FilterOrder::First,
        })
    }

    /// A second-order Butterworth filter.
    ///
    /// # Errors
    /// Invalid settings.
    pub fn second_order(cutoff_hz: f64, rate_hz: f64) -> Result<Self> {
        Self::new(LowPassConfig {
            cutoff_hz,
            rate_hz,
            order: FilterOrder::Second,
        })
    }

    /// `Σ hₖ²` of the scalar impulse response, summed until the state is
    /// negligible.
    fn impulse_energy(&self) -> f64 {
        let (mut z1, mut z2) = (0.0f64, 0.0f64);
        let mut energy = 0.0;
        let mut x = 1.0;
        for k in 0..50_000_000u64 {
            let y = self.b0 * x + z1;
            z1 = self.b1 * x - self.a1 * y + z2;
            z2 = self.b2 * x - self.a2 * y;
            x = 0.0;
            energy += y * y;
            if k > 16 && (z1.abs() + z2.abs()).powi(2) < 1e-16 * energy {
                break;
            }
        }
        energy
    }

    /// The settings.
    pub fn config(&self) -> &LowPassConfig {
        &self.config
    }

    /// Filters one wrench.
    pub fn filter(&mut self, w: &Wrench) -> Wrench {
        let x = w.to_vector();
        if !self.started {
            self.prime(w);
        }
        let y = self.b0 * x + self.z1;
        self.z1 = self.b1 * x - self.a1 * y + self.z2;
        self.z2 = self.b2 * x - self.a2 * y;
        Wrench::from_vector(&y)
    }

    /// Sets the state to the steady state of a constant input `level`, so
    /// that the filter starts from it instead of from its first (noisy)
    /// sample. Priming with the mean or median of a quiet stretch avoids a
    /// start-up transient of the size of one raw sample's noise.
    pub fn prime(&mut self, level: &Wrench) {
        let x = level.to_vector();
        self.z2 = (self.b2 - self.a2) * x;
        self.z1 = (self.b1 - self.a1) * x + self.z2;
        self.started = true;
    }

    /// Forgets the state (the next sample restarts at steady state).
    pub fn reset(&mut self) {
        self.started = false;
    }

    /// `r = Σ hₖ²`: the variance of filtered white noise over its input
    /// variance (< 1).
    pub fn variance_ratio(&self) -> f64 {
        self.variance_ratio
    }

    /// The per-sample noise of the filtered stream, `r Σ` (for the event
    /// detector's statistic).
    pub fn filtered_noise(&self, raw: &NoiseModel) -> NoiseModel {
        raw.scaled(self.variance_ratio)
    }

    /// The effective number of independent samples in `n` filtered samples,
    /// `r n` (module docs).
    pub fn effective_samples(&self, n: usize) -> f64 {
        n as f64 * self.variance_ratio
    }

    /// Factor `1/r` by which a covariance computed as if filtered samples of
    /// covariance `r Σ` were independent must be multiplied.
    pub fn covariance_inflation(&self) -> f64 {
        1.0 / self.variance_ratio
    }

    /// Group delay (s) at low frequency: `(1-α)/α` samples for the first
    /// order, `√2 / (2π f_c)` for the second.
    pub fn group_delay_secs(&self) -> f64 {
        match self.config.order {
            FilterOrder::First => (1.0 - self.b0) / self.b0 / self.config.rate_hz,
            FilterOrder::Second => std::f64::consts::SQRT_2 / (2.0 * std::f64::consts::PI * self.config.cutoff_hz),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::refused;
    use approx::assert_relative_eq;
    use nalgebra::Vector3;

    #[test]
    fn unit_dc_gain_and_no_start_transient() {
        for order in [FilterOrder::First, FilterOrder::Second] {
            let mut f = LowPass::new(LowPassConfig {
                cutoff_hz: 20.0,
                rate_hz: 1000.0,
                order,
            })
            .unwrap();
            let w = Wrench::new(Vector3::new(1.0, -2.0, 3.0), Vector3::new(0.1, 0.2, -0.3));
            for _ in 0..10 {
                let y = f.filter(&w);
                assert_relative_eq!(y.force, w.force, epsilon = 1e-12);
                assert_relative_eq!(y.torque, w.torque, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn variance_ratio_matches_the_impulse_response() {
        let f1 = LowPass::first_order(10.0, 1000.0).unwrap();
        // Closed form against the numerical sum.
        assert_relative_eq!(f1.variance_ratio(), f1.impulse_energy(), max_relative = 1e-9);
        let f2 = LowPass::second_order(10.0, 1000.0).unwrap();
        // Butterworth of order 2: equivalent noise bandwidth π f_c / (4 sin(π/4))
        // = 1.1107 f_c per side, so r ≈ 2 · 1.1107 f_c / f_s (bilinear warping is
        // negligible at f_c = f_s / 100).
        let r = f2.variance_ratio();
        assert!((r / (2.0 * 1.1107 * 10.0 / 1000.0) - 1.0).abs() < 0.02, "{r}");
    }

    #[test]
    fn bad_settings_are_rejected() {
        assert_eq!(
            refused(LowPass::first_order(600.0, 1000.0)),
            "cutoff_hz",
            "above Nyquist"
        );
        assert_eq!(refused(LowPass::second_order(500.0, 1000.0)), "cutoff_hz", "at Nyquist");
        assert_eq!(refused(LowPass::second_order(0.0, 1000.0)), "cutoff_hz");
        assert_eq!(refused(LowPass::second_order(10.0, f64::NAN)), "rate_hz");
        assert_eq!(refused(LowPass::second_order(10.0, -1000.0)), "rate_hz");
        assert!(LowPass::second_order(499.0, 1000.0).is_ok());
    }

    #[test]
    fn tare_and_differences_subtract() {
        let b = Wrench::new(Vector3::new(1.0, 1.0, 1.0), Vector3::new(0.1, 0.1, 0.1));
        let mut s = [Sample::new(0.0, b + b)];
        tare(&mut s, &b);
        assert_eq!(s[0].wrench, b);
        assert_eq!(differences(&[b + b], &b), vec![b]);
        assert_eq!(mean_wrench(&[b, b + b + b]), Some(b + b));
        assert_eq!(mean_wrench(&[]), None);
    }
}
