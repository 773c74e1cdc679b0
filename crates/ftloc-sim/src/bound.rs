//! The accuracy limit of a simulated contact: the Cramér–Rao bound of the
//! point, plus the error a noisy pre-onset baseline adds when the estimate
//! is made on differences `dF = F − F₀`.
//!
//! # Bound
//! For noise-free contact forces `fᵢ` at the true point `p` and sample noise
//! `Σ`, the Fisher information is `H = Σᵢ [fᵢ]×ᵀ Σr(p)⁻¹ [fᵢ]×`
//! ([`ftloc_core::lsq::information_matrix`]); `C = H⁻¹` bounds the
//! covariance of any unbiased estimator.
//!
//! # Baseline
//! The baseline `F₀` is the mean of `n_b` quiet samples; its error
//! `δ ~ N(0, Σ/n_b)` is common to every difference, so it does not average
//! out. To first order it moves an efficient estimate by
//! `δp = J δ`, `J = −C [Σᵢ fᵢ]×ᵀ W B(p)` (`W = Σr(p)⁻¹`,
//! `B(p) = [−[p]×, I]`: the normal equations `Σᵢ [fᵢ]×ᵀ W rᵢ = 0` with the
//! residual `rᵢ` shifted by `B(p) δ`), adding `J (Σ/n_b) Jᵀ`. The same
//! expression is used by `ftloc_core::pipeline` for its reported covariance.

use nalgebra::{Matrix3, Point3, Vector3};

use ftloc_core::noise::residual_map;
use ftloc_core::wrench::skew;
use ftloc_core::{NoiseModel, lsq};

use crate::error::Result;

/// The covariance bound (m²) of the contact point estimated from samples
/// whose noise-free forces are `forces`, at `point`, under `noise`; with
/// `baseline_samples = Some(n_b)` the baseline term is added. `None` when
/// the information is singular (parallel forces: not observable).
///
/// # Errors
/// Non-finite input.
pub fn bound_covariance(
    forces: &[Vector3<f64>],
    point: &Point3<f64>,
    noise: &NoiseModel,
    baseline_samples: Option<f64>,
) -> Result<Option<Matrix3<f64>>> {
    let Some(crlb) = lsq::cramer_rao_bound(forces, point, noise)? else {
        return Ok(None);
    };
    let Some(n_b) = baseline_samples.filter(|n| *n > 0.0 && n.is_finite()) else {
        return Ok(Some(crlb));
    };
    let Some(weight) = noise.residual_covariance(point).try_inverse() else {
        return Ok(Some(crlb));
    };
    let force_sum: Vector3<f64> = forces.iter().sum();
    let j = -(crlb * skew(&force_sum).transpose() * weight * residual_map(point));
    let extra = j * noise.covariance() * j.transpose() / n_b;
    Ok(Some(crlb + 0.5 * (extra + extra.transpose())))
}

/// `√trace(C)`: the root-mean-square radial error (m) of a covariance.
pub fn rms_radius(covariance: &Matrix3<f64>) -> f64 {
    covariance.trace().max(0.0).sqrt()
}
