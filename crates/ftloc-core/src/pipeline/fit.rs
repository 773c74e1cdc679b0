//! Fitting one event (or one part of a split event): the chosen estimator,
//! the model-mismatch safeguard, and the baselines' share of the
//! covariance (module docs of [`crate::pipeline`], stages 7 and 8).

use nalgebra::{Matrix3, Vector3};

use super::config::{MAX_CONSENSUS_OUTLIERS, MISMATCH_SCALE, Method, PAPER_MAX_SAMPLES};
use crate::error::Result;
use crate::estimate::Estimate;
use crate::events::BaselineModel;
use crate::lsq;
use crate::noise::NoiseModel;
use crate::paper;
use crate::robust;
use crate::wrench::Wrench;

/// Robust fits that set aside more than this fraction of the samples are
/// checked against least squares over all of them
/// ([`widen_by_disagreement`]).
pub const DISAGREEMENT_OUTLIER_FRACTION: f64 = 0.2;

/// χ²(3) at 0.999: a disagreement beyond it is not noise.
const CHI2_3_999: f64 = 16.266;

/// Median of the χ²(3) law.
const CHI2_3_MEDIAN: f64 = 2.365_973_884_375_82;

/// An event part's fit before flagging.
#[derive(Debug, Clone)]
pub(crate) struct Fit {
    pub estimate: Estimate,
    /// Factor of the noise covariance the estimate was computed with (1
    /// unless the residuals showed a model mismatch).
    pub scale: f64,
    /// The robust method's outlier fraction.
    pub outlier_fraction: Option<f64>,
    /// The paper method was given a thinned sample set.
    pub thinned: bool,
}

/// Estimates the point of `wrenches` (baseline-subtracted; `times` their
/// times) by `method` under `noise`, with the baseline uncertainty of
/// `baseline` added when `with_baseline` (module docs).
///
/// # Errors
/// Estimator errors (non-finite data, too few samples).
pub(crate) fn fit(
    wrenches: &[Wrench],
    times: &[f64],
    method: Method,
    noise: &NoiseModel,
    baseline: Option<&BaselineModel>,
) -> Result<Fit> {
    let mut scale = 1.0;
    let mut thinned = false;
    // `C = H⁻¹` of the baseline sensitivity when it is not the estimate's
    // own covariance (the paper method's).
    let mut sensitivity_covariance = None;
    let (mut estimate, weights, outlier_fraction) = match method {
        Method::Lsq => {
            let mut e = lsq::estimate(wrenches, &lsq::LsqConfig::new(*noise))?;
            let s2 = residual_scale(wrenches, &e, noise);
            if s2 > MISMATCH_SCALE {
                scale = s2;
                if let Some(fix) = &mut e.fix {
                    fix.covariance *= s2;
                }
            }
            (e, None, None)
        }
        Method::Robust => {
            let mut r = robust::estimate(wrenches, &robust::RobustConfig::new(*noise))?;
            if r.outlier_fraction > MAX_CONSENSUS_OUTLIERS {
                // A minority consensus: more likely a model mismatch than
                // outliers. Rescale the noise by the residuals' robust scale.
                let reference = lsq::estimate(wrenches, &lsq::LsqConfig::new(*noise))?;
                let s2 = residual_scale(wrenches, &reference, noise);
                if s2 > 1.0 {
                    r = robust::estimate(wrenches, &robust::RobustConfig::new(noise.scaled(s2)))?;
                    scale = s2;
                }
            }
            if r.outlier_fraction > DISAGREEMENT_OUTLIER_FRACTION {
                widen_by_disagreement(&mut r.estimate, wrenches, noise)?;
            }
            if !r.estimate.observable() {
                // The consensus can drop the few samples where the force
                // turns (a press that then holds still): when least squares
                // over all samples fixes the point and its residuals fit the
                // noise, that answer stands.
                let all = lsq::estimate(wrenches, &lsq::LsqConfig::new(*noise))?;
                if all.observable() && residual_scale(wrenches, &all, noise) <= MISMATCH_SCALE {
                    let fit = Fit {
                        estimate: all,
                        scale,
                        outlier_fraction: Some(0.0),
                        thinned,
                    };
                    return with_baseline(fit, wrenches, times, noise, baseline);
                }
            }
            (r.estimate, Some(r.weights), Some(r.outlier_fraction))
        }
        Method::Paper => {
            let input: Vec<Wrench> = if wrenches.len() > PAPER_MAX_SAMPLES {
                thinned = true;
                let n = wrenches.len();
                (0..PAPER_MAX_SAMPLES)
                    .map(|k| wrenches[k * (n - 1) / (PAPER_MAX_SAMPLES - 1)])
                    .collect()
            } else {
                wrenches.to_vec()
            };
            let e = paper::estimate(&input, &paper::PaperConfig::new(*noise))?;
            // The baseline moves the searched point as it moves the
            // least-squares optimum (the point is that optimum plus the
            // search offset): its sensitivity uses `H⁻¹`, not the reported
            // `H⁻¹ + d dᵀ` (whose `d dᵀ` would inflate `J`).
            sensitivity_covariance = lsq::estimate(&input, &lsq::LsqConfig::new(*noise))
                .ok()
                .and_then(|r| r.covariance());
            (e, None, None)
        }
    };
    if let Some(model) = baseline {
        add_baseline_uncertainty(
            &mut estimate,
            wrenches,
            times,
            weights.as_deref(),
            &noise.scaled(scale),
            noise,
            model,
            sensitivity_covariance,
        );
    }
    Ok(Fit {
        estimate,
        scale,
        outlier_fraction,
        thinned,
    })
}

/// A least-squares fit with the baselines' share of the covariance.
fn with_baseline(
    mut fit: Fit,
    wrenches: &[Wrench],
    times: &[f64],
    noise: &NoiseModel,
    baseline: Option<&BaselineModel>,
) -> Result<Fit> {
    if let Some(model) = baseline {
        add_baseline_uncertainty(&mut fit.estimate, wrenches, times, None, noise, noise, model, None);
    }
    Ok(fit)
}

/// When the robust consensus set aside a large part of the samples, the
/// event may not be one contact (a contact during a move, two contacts, a
/// slide): its point is that of the majority, but the covariance of the
/// majority's fit alone would claim more than the event shows. When the
/// least-squares point of *all* the samples (its covariance scaled by its
/// residuals) lies outside the robust point's 99.9 % ellipsoid, the
/// covariance is widened by the disagreement `d = p_robust - p_lsq` in
/// every direction (the bias of a mixed event has none that is known):
/// `C + |d|² I`.
fn widen_by_disagreement(estimate: &mut Estimate, wrenches: &[Wrench], noise: &NoiseModel) -> Result<()> {
    let Some(fix) = &mut estimate.fix else {
        return Ok(());
    };
    let (p, c) = (fix.point, fix.covariance);
    let all = lsq::estimate(wrenches, &lsq::LsqConfig::new(*noise))?;
    let Some(q) = all.point() else { return Ok(()) };
    let d = p - q;
    let s2 = residual_scale(wrenches, &all, noise).max(1.0);
    let combined = c + all.covariance().map_or(c, |k| k * s2);
    let far = combined.try_inverse().is_some_and(|w| d.dot(&(w * d)) > CHI2_3_999);
    if far {
        // The bias of a mixed event has no known direction: widen in all.
        fix.covariance = c + Matrix3::identity() * d.norm_squared();
    }
    Ok(())
}

/// Robust scale of the residuals at an estimate: the median over the
/// samples of `dᵢ² = rᵢᵀ Σr(p)⁻¹ rᵢ` divided by the χ²(3) median 2.366, so
/// about 1 when the noise model is right, whatever a minority of outliers
/// does; at the point, or at the line's point when none is observable.
pub fn residual_scale(wrenches: &[Wrench], estimate: &Estimate, noise: &NoiseModel) -> f64 {
    let p = estimate.point().unwrap_or(estimate.line.point);
    let Some(w) = noise.residual_covariance(&p).try_inverse() else {
        return 1.0;
    };
    let mut d2: Vec<f64> = wrenches
        .iter()
        .map(|x| {
            let r = x.torque_residual(&p);
            r.dot(&(w * r))
        })
        .filter(|v| v.is_finite())
        .collect();
    if d2.is_empty() {
        return 1.0;
    }
    let mid = d2.len() / 2;
    let (_, m, _) = d2.select_nth_unstable_by(mid, f64::total_cmp);
    *m / CHI2_3_MEDIAN
}

/// Adds the baselines' share `Σ_side J_side (Σ/n_side) J_sideᵀ` to the
/// estimate's covariance, `J_side = -C [Σ ωᵢ κᵢ fᵢ]×ᵀ W B(p̂)` with
/// `κᵢ = 1 - αᵢ` for the level before and `αᵢ` for the level after
/// ([`BaselineModel::after_weight`]); `W` from the noise the estimate was
/// computed with, `Σ` the sensor's; `C` is `sensitivity_covariance` when
/// given (the paper method's `H⁻¹`), else the estimate's covariance.
#[allow(clippy::too_many_arguments)]
fn add_baseline_uncertainty(
    estimate: &mut Estimate,
    wrenches: &[Wrench],
    times: &[f64],
    weights: Option<&[f64]>,
    estimator_noise: &NoiseModel,
    baseline_noise: &NoiseModel,
    model: &BaselineModel,
    sensitivity_covariance: Option<Matrix3<f64>>,
) {
    let Some(fix) = &mut estimate.fix else {
        return;
    };
    let (p, c) = (fix.point, fix.covariance);
    let sensitivity = sensitivity_covariance.unwrap_or(c);
    let mut before_sum = Vector3::zeros();
    let mut after_sum = Vector3::zeros();
    for (i, (w, t)) in wrenches.iter().zip(times).enumerate() {
        let weight = weights.map_or(1.0, |ws| ws[i]);
        let alpha = model.after_weight(*t);
        before_sum += w.force * (weight * (1.0 - alpha));
        after_sum += w.force * (weight * alpha);
    }
    let mut total = c;
    for (level, sum) in [(&model.before, before_sum), (&model.after, after_sum)] {
        let Some(level) = level else { continue };
        if let Some(extra) = lsq::baseline_covariance(
            &p,
            &sensitivity,
            &sum,
            estimator_noise,
            baseline_noise,
            level.effective_samples,
        ) {
            total += extra;
        }
    }
    if total.iter().all(|x| x.is_finite()) {
        fix.covariance = total;
    }
}
