//! A robust contact estimator: RANSAC on two-sample minimal sets, then
//! iteratively reweighted generalised least squares with a Huber or Tukey
//! loss on the noise-normalised (Mahalanobis) torque residual, then least
//! squares on the samples the loss keeps.
//!
//! # Algorithm
//! 1. **Sample-level pitch check** (optional, [`RobustConfig::pitch_chi2`]).
//!    A point contact has pitch `h = f·m/|f|² = 0` whatever the point, so a
//!    sample with `h² / var(h) > pitch_chi2` is rejected before anything else,
//!    with `var(h) ≈ (mᵀΣf m + fᵀΣm f + 2 mᵀΣfm f)/|f|⁴` from the noise model.
//!    If fewer than two samples survive, the check is skipped (the data then
//!    look like torsion or a second contact; the diagnostics' pitch and
//!    chi-square say so).
//! 2. **RANSAC** (MSAC cost). Draw two samples (the workspace's seeded
//!    [`SplitMix64`] of `ftloc-seeded`, from [`RobustConfig::seed`]); skip
//!    the pair when the angle of their forces is below
//!    [`RobustConfig::min_pair_angle_deg`]; the hypothesis is the midpoint
//!    of the exact closest points of their lines ([`crate::closest_points`]).
//!    Each sample scores `min(d², gate)` with `d² = rᵀ Σr(p)⁻¹ r`, `r = m - p × f`, `gate =`
//!    [`RobustConfig::inlier_chi2`]; the least total cost wins. The number of
//!    hypotheses adapts, `K = log(1-0.999)/log(1-w²)` for the best inlier
//!    fraction `w` so far, capped by [`RobustConfig::ransac_iterations`].
//! 3. **Local refit**: generalised least squares ([`lsq::solve`]) on the
//!    consensus set.
//! 4. **IRLS**: weights `ωᵢ = ψ(dᵢ)/dᵢ` of the loss at the current point,
//!    accumulated with [`crate::moments::WrenchMoments::push_weighted`], solved by
//!    [`lsq::solve`] (GLS and errors-in-variables correction included), until
//!    the point moves less than 1e-12 m (relative) or
//!    [`RobustConfig::irls_iterations`].
//! 5. **Inlier refit** (reweighted least squares, Rousseeuw & Leroy 1987):
//!    weights 1 for the samples with `d² ≤` [`RobustLoss::rejection_d2`]
//!    (`c²` for Tukey, [`HUBER_REJECT_CHI2`] for Huber) at the IRLS point, 0
//!    for the others, [`lsq::solve`] again, repeated until that set no longer
//!    changes (at most [`RobustConfig::irls_iterations`] passes).
//!
//! Why step 5: the IRLS weights depend on each sample's own noise (a large
//! residual, mostly force noise times the lever arm, gets a small weight), so
//! `E[ωᵢ eᵢ eᵢᵀ] < E[ωᵢ] Σf` and the errors-in-variables correction
//! `Σ ωᵢ E[[e]×ᵀ W [e]×]` of the soft-weighted fit over-corrects: for Tukey
//! `c = 5` and a χ(3) residual by `1 - E[ω d²]/(3 E[ω]) ≈ 16 %` in the
//! residual's directions. When the forces span a narrow cone that correction
//! is a large share of the weak eigenvalue of the normal matrix, and with a
//! contact ~0.15 m along the line the error is millimetres (RMS 2–4× that of
//! least squares at 1–5° cone half-angles). A 0/1 set truncated at `d ≈ 5`
//! lowers the second moment of the kept noise by ~1e-4 only, so on clean data
//! the result coincides with least squares, while gross outliers stay out.
//!
//! # Covariance
//! The final fit solves `Σ ωᵢ Jᵢᵀ W rᵢ = 0` (`ωᵢ ∈ {0, 1}`, `Jᵢ = [fᵢ]×`,
//! `W = Σr(p̂)⁻¹`); its covariance is the sandwich `H⁻¹ G H⁻¹` with, per
//! sample and with `Aᵢ = Jᵢᵀ W Jᵢ`,
//!
//! ```text
//! H = Σ ωᵢ Aᵢ      G = (3n/(3n-3)) Σ ωᵢ² (dᵢ²/3) Aᵢ
//! ```
//!
//! (`n` the samples with weight > 0; the errors-in-variables term is removed
//! from each `Aᵢ` when the bias correction is on): the least-squares `H⁻¹`
//! with its scale estimated from the residuals (the truncation at the
//! rejection radius is ignored). When the residuals vanish (noise-free data)
//! the refit's model covariance is used. The randomness of the inlier set is
//! ignored.
//!
//! # Breakdown
//! * RANSAC finds the contact when the inliers are the largest consistent
//!   set: a fraction ε of *unstructured* outliers is survived with failure
//!   probability `(1 - (1-ε)²)^K` (K = 256: 1e-32 at ε = 0.5, 3e-5 at 0.8,
//!   0.08 at 0.9); *structured* outliers (a second contact, a slipping phase)
//!   win once they outnumber the true contact's samples: breakdown 50 %.
//! * Tukey's loss is redescending (weight 0 beyond `c`), so the refit keeps
//!   that breakdown from a good start. Huber's weights never reach 0: its
//!   influence per sample is bounded in the residual but not in the force
//!   (leverage), so alone it breaks down with one wild sample; here it only
//!   polishes the RANSAC start, and the inlier refit then drops every sample
//!   beyond `d ≈ 5.09`.
//!
//! # Allocation
//! One `Vec<f64>` of N weights (returned), one `Vec<usize>` of candidate
//! indices and the candidates' wrenches copied once axis by axis and row by
//! row with a scratch column (`columns`: the per-sample passes run over
//! them, several samples at a time): O(N).
//!
//! # References
//! * M. A. Fischler, R. C. Bolles, "Random sample consensus", CACM 24(6), 1981.
//! * P. H. S. Torr, A. Zisserman, "MLESAC", CVIU 78, 2000 (the MSAC cost).
//! * P. J. Rousseeuw, A. M. Leroy, "Robust regression and outlier detection",
//!   Wiley, 1987 (reweighted least squares after a robust start).
//! * P. J. Huber, "Robust estimation of a location parameter", 1964;
//!   F. R. Hampel et al., "Robust statistics: the approach based on influence
//!   functions", 1986 (sandwich covariance).
//! * A. Bicchi, J. K. Salisbury, D. L. Brock, "Contact sensing from force
//!   measurements", IJRR 12(3), 1993.

mod columns;

use columns::CandidateColumns;
use ftloc_seeded::SplitMix64;
use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

use crate::error::{CoreError, Result};
use crate::estimate::{Estimate, PointFix};
use crate::line::{LineOfAction, MIN_FORCE_N, closest_points};
use crate::lsq;
use crate::noise::NoiseModel;
use crate::wrench::{Wrench, skew};

/// The robust loss on the Mahalanobis residual `d = √(rᵀ Σr⁻¹ r)` (which
/// follows a χ(3) law for an inlier).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobustLoss {
    /// Quadratic up to `k`, then linear: weight `min(1, k/d)`.
    Huber {
        /// Threshold (dimensionless, in units of the residual's standard deviation).
        k: f64,
    },
    /// Tukey's biweight: weight `(1 - (d/c)²)²` for `d < c`, 0 beyond.
    Tukey {
        /// Rejection point (dimensionless).
        c: f64,
    },
}

impl RobustLoss {
    /// The IRLS weight `ω(d) = ψ(d)/d` at Mahalanobis residual `d ≥ 0`.
    pub fn weight(&self, d: f64) -> f64 {
        match *self {
            RobustLoss::Huber { k } => {
                if d <= k {
                    1.0
                } else {
                    k / d
                }
            }
            RobustLoss::Tukey { c } => {
                if d < c {
                    let u = d / c;
                    (1.0 - u * u) * (1.0 - u * u)
                } else {
                    0.0
                }
            }
        }
    }

    /// The squared Mahalanobis radius beyond which the inlier refit drops a
    /// sample: `c²` for Tukey (its own rejection point), and
    /// [`HUBER_REJECT_CHI2`] for Huber (whose weights never reach 0).
    pub fn rejection_d2(&self) -> f64 {
        match *self {
            RobustLoss::Huber { .. } => HUBER_REJECT_CHI2,
            RobustLoss::Tukey { c } => c * c,
        }
    }

    fn parameter(&self) -> (&'static str, f64) {
        match *self {
            RobustLoss::Huber { k } => ("loss.huber.k", k),
            RobustLoss::Tukey { c } => ("loss.tukey.c", c),
        }
    }
}

/// Settings of the robust estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustConfig {
    /// The least-squares settings of every refit (noise model, bias
    /// correction, GLS passes, observability).
    pub lsq: lsq::LsqConfig,
    /// Upper bound on the number of RANSAC hypotheses (adaptive below it).
    pub ransac_iterations: usize,
    /// Two samples whose forces are closer than this angle (degrees) make no
    /// hypothesis (their intersection is ill-conditioned).
    pub min_pair_angle_deg: f64,
    /// Inlier gate on `rᵀ Σr⁻¹ r`: a χ²(3) quantile (default 11.34, the 0.99 quantile).
    pub inlier_chi2: f64,
    /// The IRLS loss.
    pub loss: RobustLoss,
    /// Seed of the internal generator: equal seeds give equal results.
    pub seed: u64,
    /// Largest number of IRLS passes (and of inlier-refit passes).
    pub irls_iterations: usize,
    /// Sample-level pitch gate on `h²/var(h)` (a χ²(1) quantile, default
    /// 10.83, the 0.999 quantile); `None` disables it.
    pub pitch_chi2: Option<f64>,
}

/// χ²(3) 0.99 quantile.
const CHI2_3_Q99: f64 = 11.344_866_730_144_373;
/// χ²(3) `1 − 1e-5` quantile (`d ≈ 5.09`): the inlier refit's rejection radius
/// under the Huber loss. Truncating a χ²(3) residual there lowers its second
/// moment by a relative 1.2e-4 (`P(χ²(5) > q)`), a negligible bias of the
/// errors-in-variables correction.
pub const HUBER_REJECT_CHI2: f64 = 25.901_749_745_662_05;
/// χ²(1) 0.999 quantile.
const CHI2_1_Q999: f64 = 10.827_566_170_662_733;

impl RobustConfig {
    /// Defaults for a noise model: 256 hypotheses, 3° pair angle gate,
    /// gate χ²(3; 0.99), Tukey with `c = 5` (weight 0 beyond 5 σ, where an
    /// inlier falls with probability 1.3e-5), 30 IRLS passes, pitch gate
    /// χ²(1; 0.999), seed `0x5EED`.
    pub fn new(noise: NoiseModel) -> Self {
        Self {
            lsq: lsq::LsqConfig::new(noise),
            ransac_iterations: 256,
            min_pair_angle_deg: 3.0,
            inlier_chi2: CHI2_3_Q99,
            loss: RobustLoss::Tukey { c: 5.0 },
            seed: 0x5EED,
            irls_iterations: 30,
            pitch_chi2: Some(CHI2_1_Q999),
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] naming the bad setting.
    pub fn validate(&self) -> Result<()> {
        self.lsq.validate()?;
        let bad = |name, value: f64, reason| {
            Err(CoreError::InvalidConfig {
                name,
                value: value.to_string(),
                reason,
            })
        };
        if self.ransac_iterations == 0 {
            return bad("ransac_iterations", 0.0, "must be >= 1");
        }
        if !(self.min_pair_angle_deg.is_finite() && (0.0..90.0).contains(&self.min_pair_angle_deg)) {
            return bad("min_pair_angle_deg", self.min_pair_angle_deg, "must be in [0, 90)");
        }
        if !(self.inlier_chi2.is_finite() && self.inlier_chi2 > 0.0) {
            return bad(
                "inlier_chi2",
                self.inlier_chi2,
                "must be finite and > 0 (a chi-square(3) quantile)",
            );
        }
        let (name, value) = self.loss.parameter();
        if !(value.is_finite() && value > 0.0) {
            return bad(name, value, "must be finite and > 0");
        }
        if let Some(g) = self.pitch_chi2
            && !(g.is_finite() && g > 0.0)
        {
            return bad("pitch_chi2", g, "must be finite and > 0 (a chi-square(1) quantile)");
        }
        Ok(())
    }
}

/// The robust estimate and what it made of each sample.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustEstimate {
    /// The estimate (point, sandwich covariance, line, diagnostics of the
    /// final weighted fit).
    pub estimate: Estimate,
    /// The final weight of each input sample, in input order: 1 for the
    /// samples of the final least-squares fit, 0 for rejected ones (soft IRLS
    /// weights in `[0, 1]` only when the data fixed no point).
    pub weights: Vec<f64>,
    /// Samples inside the χ² gate at the final point (all samples with
    /// weight > 0 when no point is observable).
    pub inliers: usize,
    /// `1 - inliers / N`.
    pub outlier_fraction: f64,
}

/// Robust estimate of the contact point (see the module docs).
///
/// # Errors
/// Non-finite wrenches, fewer than 2 samples, invalid settings.
pub fn estimate(wrenches: &[Wrench], config: &RobustConfig) -> Result<RobustEstimate> {
    config.validate()?;
    for w in wrenches {
        w.check_finite()?;
    }
    let n = wrenches.len();
    if n < 2 {
        return Err(CoreError::TooFewSamples { needed: 2, got: n });
    }
    let candidates = usable_samples(wrenches, config);
    let mut cols = CandidateColumns::new(wrenches, &candidates);
    let mut weights = vec![0.0; n];
    let start = ransac(&mut cols, config);
    consensus_weights(&mut cols, start.as_ref(), config, &mut weights)?;
    let mut fit = weighted_solve(&mut cols, &weights, &config.lsq)?;
    let point = irls(&mut cols, config, &mut weights, &mut fit)?;
    inlier_refit(&mut cols, point, config, &mut weights, &mut fit)?;
    let mut estimate = match fit {
        Some(e) => e,
        // Too few weighted samples left: fall back to every usable sample.
        None => {
            for &i in &candidates {
                weights[i] = 1.0;
            }
            weighted_solve(&mut cols, &weights, &config.lsq)?.ok_or(CoreError::TooFewSamples {
                needed: 2,
                got: candidates.len(),
            })?
        }
    };
    let inliers = count_inliers(&mut cols, &weights, &estimate, config)?;
    with_sandwich_covariance(&mut estimate, wrenches, &weights, config)?;
    Ok(RobustEstimate {
        estimate,
        weights,
        inliers,
        outlier_fraction: 1.0 - inliers as f64 / n as f64,
    })
}

/// Step 1: the usable samples, those with a line of action and (if the
/// pitch gate is on) a small pitch; the gate is skipped when fewer than 2
/// samples would pass it.
fn usable_samples(wrenches: &[Wrench], config: &RobustConfig) -> Vec<usize> {
    let noise = &config.lsq.noise;
    let mut candidates: Vec<usize> = (0..wrenches.len())
        .filter(|&i| wrenches[i].force.norm() >= MIN_FORCE_N)
        .collect();
    if let Some(gate) = config.pitch_chi2 {
        let blocks = PitchNoise::of(noise);
        let pass: Vec<bool> = candidates
            .iter()
            .map(|&i| blocks.statistic(&wrenches[i]) <= gate)
            .collect();
        if pass.iter().filter(|&&p| p).count() >= 2 {
            let mut k = 0;
            candidates.retain(|_| {
                k += 1;
                pass[k - 1]
            });
        }
    }
    candidates
}

/// Step 3: the weights of the local refit, 1 on RANSAC's consensus set
/// (samples within `inlier_chi2` of its point), or on every usable sample
/// when RANSAC found no hypothesis.
fn consensus_weights(
    cols: &mut CandidateColumns,
    start: Option<&Point3<f64>>,
    config: &RobustConfig,
    weights: &mut [f64],
) -> Result<()> {
    match start {
        Some(p) => {
            let w = residual_weight(&config.lsq.noise, p)?;
            let (index, d2) = cols.mahalanobis2(p, &w);
            for (&i, &d2) in index.iter().zip(d2.iter()) {
                weights[i] = if d2 <= config.inlier_chi2 { 1.0 } else { 0.0 };
            }
        }
        None => {
            for &i in cols.index() {
                weights[i] = 1.0;
            }
        }
    }
    Ok(())
}

/// Step 4: iteratively reweighted least squares from `fit`'s point, until
/// the point stops moving (or `irls_iterations`); `fit` ends as the last
/// refit. Returns the final point, `None` when a refit fixed none.
fn irls(
    cols: &mut CandidateColumns,
    config: &RobustConfig,
    weights: &mut [f64],
    fit: &mut Option<Estimate>,
) -> Result<Option<Point3<f64>>> {
    let Some(mut p) = fit.as_ref().and_then(|e| e.point()) else {
        return Ok(None);
    };
    for _ in 0..config.irls_iterations {
        update_weights(cols, &p, config, weights)?;
        *fit = weighted_solve(cols, weights, &config.lsq)?;
        let Some(next) = fit.as_ref().and_then(|e| e.point()) else {
            return Ok(None);
        };
        let moved = (next - p).norm();
        p = next;
        if moved <= 1e-12 * (1.0 + p.coords.norm()) {
            break;
        }
    }
    Ok(Some(p))
}

/// Step 5: the inlier refit, least squares (weights 0 or 1) on the samples
/// within the loss's rejection radius, repeated until that set stops
/// changing. (The IRLS weights depend on each sample's own noise, so the fit
/// with them over-corrects the errors-in-variables bias; see the module
/// docs.)
fn inlier_refit(
    cols: &mut CandidateColumns,
    point: Option<Point3<f64>>,
    config: &RobustConfig,
    weights: &mut [f64],
    fit: &mut Option<Estimate>,
) -> Result<()> {
    let Some(mut p) = point else { return Ok(()) };
    let reject_d2 = config.loss.rejection_d2();
    for _ in 0..config.irls_iterations.max(1) {
        if !hard_weights(cols, &p, reject_d2, &config.lsq.noise, weights)? {
            break; // `fit` is already the fit of these weights.
        }
        *fit = weighted_solve(cols, weights, &config.lsq)?;
        let Some(next) = fit.as_ref().and_then(|e| e.point()) else {
            break;
        };
        p = next;
    }
    Ok(())
}

/// The usable samples within `inlier_chi2` of the estimate's point, or,
/// without a point, the samples the final fit weighed.
fn count_inliers(
    cols: &mut CandidateColumns,
    weights: &[f64],
    estimate: &Estimate,
    config: &RobustConfig,
) -> Result<usize> {
    Ok(match estimate.point() {
        Some(p) => {
            let w = residual_weight(&config.lsq.noise, &p)?;
            let (_, d2) = cols.mahalanobis2(&p, &w);
            d2.iter().filter(|&&d2| d2 <= config.inlier_chi2).count()
        }
        None => weights.iter().filter(|&&w| w > 0.0).count(),
    })
}

/// Step 6: the reported covariance is the sandwich of the final weights
/// (the model covariance `H⁻¹` when the sandwich is not positive definite,
/// as for noise-free data); the weakest-direction figures follow it, and
/// the point is withdrawn when its worst sd exceeds `max_std_m`.
fn with_sandwich_covariance(
    estimate: &mut Estimate,
    wrenches: &[Wrench],
    weights: &[f64],
    config: &RobustConfig,
) -> Result<()> {
    let Some(p) = estimate.point() else { return Ok(()) };
    let Some(sandwich) = sandwich_covariance(wrenches, weights, &p, config)? else {
        estimate.fix = None;
        return Ok(());
    };
    // Noise-free data leave no residuals, so the empirical sandwich is zero
    // and not positive definite: fall back to the refit's model covariance
    // H⁻¹ instead of declaring the point unobservable.
    let mut cov = sandwich;
    let mut eigen = SymmetricEigen::new(cov);
    if let Some(model) = estimate.covariance()
        && (eigen.eigenvalues.min().is_nan() || eigen.eigenvalues.min() <= 0.0)
    {
        cov = model;
        eigen = SymmetricEigen::new(cov);
    }
    let (mut i_max, mut l_max) = (0, eigen.eigenvalues[0]);
    for k in 1..3 {
        if eigen.eigenvalues[k] > l_max {
            i_max = k;
            l_max = eigen.eigenvalues[k];
        }
    }
    let d = &mut estimate.diagnostics;
    d.weakest_std_m = l_max.max(0.0).sqrt();
    d.min_information = if l_max > 0.0 { 1.0 / l_max } else { f64::INFINITY };
    d.weakest_direction = eigen.eigenvectors.column(i_max).into_owned();
    estimate.fix =
        (d.weakest_std_m <= config.lsq.observability.max_std_m && eigen.eigenvalues.min() > 0.0).then_some(PointFix {
            point: p,
            covariance: cov,
        });
    Ok(())
}

/// `h² / var(h)` of one sample: its pitch normalised by the noise.
#[cfg(test)]
fn pitch_statistic(w: &Wrench, noise: &NoiseModel) -> f64 {
    PitchNoise::of(noise).statistic(w)
}

/// The noise model's blocks that the pitch statistic needs, taken out once
/// for all samples.
struct PitchNoise {
    force: Matrix3<f64>,
    torque: Matrix3<f64>,
    cross: Matrix3<f64>,
}

impl PitchNoise {
    fn of(noise: &NoiseModel) -> Self {
        Self {
            force: noise.force_covariance(),
            torque: noise.torque_covariance(),
            cross: noise.cross_covariance(),
        }
    }

    /// `h² / var(h)` of one sample: its pitch normalised by the noise.
    fn statistic(&self, w: &Wrench) -> f64 {
        let (f, m) = (&w.force, &w.torque);
        let f2 = f.norm_squared();
        let h = f.dot(m) / f2;
        let var = (m.dot(&(self.force * m)) + f.dot(&(self.torque * f)) + 2.0 * m.dot(&(self.cross * f))) / (f2 * f2);
        if var > 0.0 { h * h / var } else { f64::INFINITY }
    }
}

/// `Σr(p)⁻¹`.
fn residual_weight(noise: &NoiseModel, p: &Point3<f64>) -> Result<Matrix3<f64>> {
    noise
        .residual_covariance(p)
        .try_inverse()
        .map(|w| 0.5 * (w + w.transpose()))
        .ok_or(CoreError::NotPositiveDefinite {
            what: "residual covariance",
        })
}

fn mahalanobis2(wrench: &Wrench, p: &Point3<f64>, w: &Matrix3<f64>) -> f64 {
    let r = wrench.torque_residual(p);
    r.dot(&(w * r))
}

/// Step 2: the best RANSAC hypothesis, `None` when no pair passes the angle gate.
fn ransac(cols: &mut CandidateColumns, config: &RobustConfig) -> Option<Point3<f64>> {
    let n_c = cols.index().len();
    if n_c < 2 {
        return None;
    }
    let noise = &config.lsq.noise;
    let gate = config.inlier_chi2;
    let min_angle_rad = config.min_pair_angle_deg.to_radians();
    let mut rng = SplitMix64::new(config.seed);
    let mut best: Option<(f64, Point3<f64>)> = None;
    let mut needed = config.ransac_iterations;
    let mut hypotheses = 0;
    // Draws that fail the angle gate count a tenth: bounded even when all forces are parallel.
    let max_draws = config.ransac_iterations.saturating_mul(10);
    for _ in 0..max_draws {
        if hypotheses >= needed {
            break;
        }
        let a = rng.below(n_c);
        let mut b = rng.below(n_c - 1);
        if b >= a {
            b += 1;
        }
        let (Ok(la), Ok(lb)) = (
            LineOfAction::from_wrench(&cols.wrench(a)),
            LineOfAction::from_wrench(&cols.wrench(b)),
        ) else {
            continue;
        };
        let Some(closest) = closest_points(&la, &lb, min_angle_rad) else {
            continue;
        };
        hypotheses += 1;
        let p = closest.midpoint();
        let Some(w) = noise.residual_covariance(&p).try_inverse() else {
            continue;
        };
        let mut cost = 0.0;
        let mut inliers = 0usize;
        let (_, distances) = cols.mahalanobis2(&p, &w);
        for &d2 in distances.iter() {
            if d2 <= gate {
                inliers += 1;
                cost += d2;
            } else {
                cost += gate;
            }
        }
        if cost.is_finite() && best.is_none_or(|(c, _)| cost < c) {
            best = Some((cost, p));
            let w_in = inliers as f64 / n_c as f64;
            let fail = 1.0 - w_in * w_in;
            if fail <= 0.0 {
                needed = hypotheses;
            } else if fail < 1.0 {
                let k = (1.0f64 - 0.999).ln() / fail.ln();
                if k.is_finite() {
                    needed = needed.min(k.ceil().max(1.0) as usize);
                }
            }
        }
    }
    best.map(|(_, p)| p)
}

/// IRLS weights of the loss at `p`, in place; non-candidates stay 0.
fn update_weights(
    cols: &mut CandidateColumns,
    p: &Point3<f64>,
    config: &RobustConfig,
    weights: &mut [f64],
) -> Result<()> {
    let w = residual_weight(&config.lsq.noise, p)?;
    let (index, omega) = cols.loss_weights(p, &w, &config.loss);
    for (&i, &omega) in index.iter().zip(omega.iter()) {
        weights[i] = omega;
    }
    Ok(())
}

/// Weights 1 for the candidates with `d² ≤ reject_d2` at `p`, 0 otherwise, in
/// place; returns whether any weight changed.
fn hard_weights(
    cols: &mut CandidateColumns,
    p: &Point3<f64>,
    reject_d2: f64,
    noise: &NoiseModel,
    weights: &mut [f64],
) -> Result<bool> {
    let w = residual_weight(noise, p)?;
    let mut changed = false;
    let (index, d2) = cols.mahalanobis2(p, &w);
    for (&i, &d2) in index.iter().zip(d2.iter()) {
        let omega = if d2 <= reject_d2 { 1.0 } else { 0.0 };
        changed |= weights[i] != omega;
        weights[i] = omega;
    }
    Ok(changed)
}

/// `lsq::solve` on the weighted moments (of the candidates: the other
/// samples weigh 0); `None` when fewer than 2 samples carry weight.
fn weighted_solve(cols: &mut CandidateColumns, weights: &[f64], config: &lsq::LsqConfig) -> Result<Option<Estimate>> {
    let moments = cols.moments(weights);
    if moments.count() < 2 {
        return Ok(None);
    }
    lsq::solve(&moments, config).map(Some)
}

/// The M-estimator sandwich `H⁻¹ G H⁻¹` at `p` (see the module docs).
fn sandwich_covariance(
    wrenches: &[Wrench],
    weights: &[f64],
    p: &Point3<f64>,
    config: &RobustConfig,
) -> Result<Option<Matrix3<f64>>> {
    let noise = &config.lsq.noise;
    let w = residual_weight(noise, p)?;
    // E[[e]×ᵀ W [e]×] for force noise e: the errors-in-variables term of each Aᵢ.
    let eiv = if config.lsq.bias_correction {
        let basis = [skew(&Vector3::x()), skew(&Vector3::y()), skew(&Vector3::z())];
        let sf = noise.force_covariance();
        let mut c = Matrix3::zeros();
        for a in 0..3 {
            for b in 0..3 {
                c += sf[(a, b)] * basis[a].transpose() * w * basis[b];
            }
        }
        c
    } else {
        Matrix3::zeros()
    };
    let mut h = Matrix3::zeros();
    let mut g = Matrix3::zeros();
    let mut used = 0usize;
    for (wrench, &omega) in wrenches.iter().zip(weights) {
        if omega <= 0.0 {
            continue;
        }
        used += 1;
        let j = skew(&wrench.force);
        let a = j.transpose() * w * j - eiv;
        let d = mahalanobis2(wrench, p, &w).max(0.0).sqrt();
        h += omega * a;
        g += (omega * omega * d * d / 3.0) * a;
    }
    if used < 2 {
        return Ok(None);
    }
    let dof = 3.0 * used as f64;
    g *= dof / (dof - 3.0);
    let inverse = |m: Matrix3<f64>| {
        let m = 0.5 * (m + m.transpose());
        let e = SymmetricEigen::new(m);
        (e.eigenvalues.min() > 0.0 && e.eigenvalues.max().is_finite()).then(|| {
            let inv = e.eigenvalues.map(|l| 1.0 / l);
            e.eigenvectors * Matrix3::from_diagonal(&inv) * e.eigenvectors.transpose()
        })
    };
    let Some(h_inv) = inverse(h) else {
        return Ok(None);
    };
    let cov = h_inv * g * h_inv;
    let cov = 0.5 * (cov + cov.transpose());
    Ok(cov.iter().all(|x| x.is_finite()).then_some(cov))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{NoiseSampler, Rng, exact_wrenches};

    /// `n` forces of 4..10 N spread over a cone of half-angle
    /// `half_angle_deg` around -z.
    fn cone(n: usize, half_angle_deg: f64) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|k| {
                let azimuth = 2.4 * k as f64;
                let polar = half_angle_deg.to_radians() * ((k as f64 + 0.5) / n as f64).sqrt();
                let magnitude = 4.0 + 6.0 * ((k * 7) % n) as f64 / n as f64;
                Vector3::new(polar.sin() * azimuth.cos(), polar.sin() * azimuth.sin(), -polar.cos()) * magnitude
            })
            .collect()
    }

    const TRUTH: Point3<f64> = Point3::new(0.02, -0.01, 0.13);

    #[test]
    fn the_covariance_follows_the_residuals_not_the_noise_model() {
        // A noise model that overstates the noise (sd ×2) makes the model
        // covariance H⁻¹ 4× too large; the sandwich takes its scale from the
        // residuals, so it is the same as under the true model and about a
        // quarter of H⁻¹ (the residual scale of 40 samples has a relative sd
        // of about √(2/117) = 13 %; 0.25 ± 0.1 is 3 sd).
        let true_noise =
            NoiseModel::per_axis(Vector3::new(0.03, 0.05, 0.04), Vector3::new(0.002, 0.003, 0.001)).unwrap();
        let config = |noise: NoiseModel| RobustConfig {
            lsq: lsq::LsqConfig {
                bias_correction: false,
                ..lsq::LsqConfig::new(noise)
            },
            ..RobustConfig::new(noise)
        };
        let mut rng = Rng::new(21);
        let ws = NoiseSampler::new(&true_noise).add_all(&mut rng, &exact_wrenches(&TRUTH, &cone(40, 30.0)));
        let overstated = config(true_noise.scaled(4.0));
        let r = estimate(&ws, &overstated).unwrap();
        assert!(r.weights.iter().all(|w| *w == 1.0), "clean data: every sample kept");
        assert_eq!(
            (r.inliers, r.outlier_fraction),
            (40, 0.0),
            "all inside the gate at half their sd"
        );
        let covariance = r.estimate.covariance().unwrap();
        let honest = estimate(&ws, &config(true_noise))
            .unwrap()
            .estimate
            .covariance()
            .unwrap();
        assert!((covariance - honest).norm() <= 1e-6 * honest.norm());
        let model = lsq::estimate(&ws, &overstated.lsq).unwrap().covariance().unwrap();
        let ratio = covariance.trace() / model.trace();
        assert!((ratio - 0.25).abs() < 0.1, "sandwich / model covariance {ratio}");
        assert!(SymmetricEigen::new(covariance).eigenvalues.min() > 0.0);
    }

    /// `[v]×` column by column, `[v]× eⱼ = v × eⱼ` (not [`skew`]).
    fn cross_matrix(v: &Vector3<f64>) -> Matrix3<f64> {
        Matrix3::from_columns(&[v.cross(&Vector3::x()), v.cross(&Vector3::y()), v.cross(&Vector3::z())])
    }

    /// The sandwich `H⁻¹ G H⁻¹` of the module docs written out sample by
    /// sample from the 6×6 noise covariance, independently of
    /// `sandwich_covariance`: `W = (B Σ Bᵀ)⁻¹` with `B = [-[p]×, I]`, the
    /// errors-in-variables term `E[[e]×ᵀ W [e]×] = Σₖ [Lₖ]×ᵀ W [Lₖ]×` for
    /// `e = L z`, `L Lᵀ = Σf`, and the `3n/(3n-3)` factor.
    fn sandwich_by_hand(
        ws: &[Wrench],
        weights: &[f64],
        p: &Point3<f64>,
        noise: &NoiseModel,
        bias_correction: bool,
    ) -> Matrix3<f64> {
        let sigma = noise.covariance();
        let mut b = nalgebra::Matrix3x6::zeros();
        b.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-cross_matrix(&p.coords)));
        b.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
        let w = (b * sigma * b.transpose()).try_inverse().unwrap();
        let sf: Matrix3<f64> = sigma.fixed_view::<3, 3>(0, 0).into_owned();
        let l = nalgebra::Cholesky::new(sf).unwrap().l();
        let eiv: Matrix3<f64> = (0..3)
            .map(|k| {
                let c = cross_matrix(&l.column(k).into_owned());
                c.transpose() * w * c
            })
            .sum();
        let (mut h, mut g, mut n) = (Matrix3::zeros(), Matrix3::zeros(), 0.0);
        for (x, &omega) in ws.iter().zip(weights) {
            if omega == 0.0 {
                continue;
            }
            let j = cross_matrix(&x.force);
            let mut a = j.transpose() * w * j;
            if bias_correction {
                a -= eiv;
            }
            let r = x.torque - p.coords.cross(&x.force);
            h += omega * a;
            g += omega * omega * r.dot(&(w * r)) / 3.0 * a;
            n += 1.0;
        }
        let h_inv = h.try_inverse().unwrap();
        h_inv * (g * (3.0 * n / (3.0 * n - 3.0))) * h_inv
    }

    #[test]
    fn the_reported_covariance_is_the_sandwich_of_the_final_fit() {
        // Few samples (8 kept: the factor 3n/(3n-3) is 24/21), correlated
        // force/torque noise, two gross outliers (weight 0, not counted in
        // n), bias correction on and off: the reported covariance is the
        // sandwich at the reported point with the reported weights, to
        // rounding.
        let mut rng = Rng::new(31);
        let mut l = nalgebra::Matrix6::zeros();
        let scale = [0.05, 0.04, 0.06, 0.004, 0.003, 0.005];
        for i in 0..6 {
            for j in 0..=i {
                l[(i, j)] = scale[i] * if i == j { 1.0 } else { 0.4 * rng.gaussian() };
            }
        }
        let noise = NoiseModel::from_covariance(l * l.transpose()).unwrap();
        assert!(noise.cross_covariance().norm() > 0.1 * noise.torque_covariance().norm().sqrt() * 0.05);
        let sampler = NoiseSampler::new(&noise);
        let mut ws = sampler.add_all(&mut rng, &exact_wrenches(&TRUTH, &cone(10, 40.0)));
        ws[3].torque += Vector3::new(0.3, -0.2, 0.1);
        ws[7].torque += Vector3::new(-0.2, 0.4, 0.2);
        for bias_correction in [true, false] {
            let config = RobustConfig {
                lsq: lsq::LsqConfig {
                    bias_correction,
                    ..lsq::LsqConfig::new(noise)
                },
                ..RobustConfig::new(noise)
            };
            let r = estimate(&ws, &config).unwrap();
            assert_eq!((r.weights[3], r.weights[7]), (0.0, 0.0), "the outliers are dropped");
            assert_eq!(r.weights.iter().filter(|w| **w == 1.0).count(), 8);
            let p = r.estimate.point().unwrap();
            let expected = sandwich_by_hand(&ws, &r.weights, &p, &noise, bias_correction);
            let reported = r.estimate.covariance().unwrap();
            assert!(
                (reported - expected).norm() <= 1e-9 * expected.norm(),
                "bias correction {bias_correction}: {reported} vs {expected}"
            );
        }
    }

    #[test]
    fn a_sandwich_sd_above_max_std_withholds_the_point() {
        // The noise model understates the noise 3× (sd): the sandwich sd is
        // about 3× the model's. A loss and gate wide enough to keep every
        // sample keep the model sd of each refit near that of least squares,
        // so the refits all report a point; `max_std_m` at 1.7× the model sd
        // lies between the two, and only the sandwich's sd withholds the point.
        let model = NoiseModel::isotropic(0.02, 0.002).unwrap();
        let sampler = NoiseSampler::new(&model.scaled(9.0));
        let mut rng = Rng::new(41);
        let ws = sampler.add_all(&mut rng, &exact_wrenches(&TRUTH, &cone(60, 10.0)));
        let wide = |max_std_m: f64| RobustConfig {
            lsq: lsq::LsqConfig {
                observability: lsq::Observability {
                    min_spread_deg: 1.0,
                    max_std_m,
                },
                ..lsq::LsqConfig::new(model)
            },
            loss: RobustLoss::Tukey { c: 60.0 },
            inlier_chi2: 3600.0,
            pitch_chi2: None,
            ..RobustConfig::new(model)
        };
        let model_std = lsq::estimate(&ws, &wide(1.0).lsq).unwrap().diagnostics.weakest_std_m;
        let open = estimate(&ws, &wide(1.0)).unwrap();
        assert!(open.weights.iter().all(|w| *w == 1.0));
        let sandwich_std = open.estimate.diagnostics.weakest_std_m;
        assert!(sandwich_std > 2.4 * model_std, "{sandwich_std} vs model {model_std}");
        let strict = wide(1.7 * model_std);
        let lsq_fit = lsq::estimate(&ws, &strict.lsq).unwrap();
        assert!(lsq_fit.point().is_some());
        let r = estimate(&ws, &strict).unwrap();
        assert!(r.estimate.point().is_none() && r.estimate.covariance().is_none());
        assert!(!r.estimate.observable());
        assert!(r.estimate.diagnostics.weakest_std_m > strict.lsq.observability.max_std_m);
    }

    #[test]
    fn the_weakest_direction_and_max_std_come_from_the_reported_covariance() {
        // The noise model understates the noise (true sd ×2): the sandwich sd
        // is about twice the model's. With `max_std_m` between the two the
        // robust point is not reported, though least squares (model
        // covariance) reports it.
        let model_noise = NoiseModel::isotropic(0.02, 0.002).unwrap();
        let sampler = NoiseSampler::new(&model_noise.scaled(4.0));
        let mut rng = Rng::new(23);
        let ws = sampler.add_all(&mut rng, &exact_wrenches(&TRUTH, &cone(60, 8.0)));
        let open = RobustConfig {
            lsq: lsq::LsqConfig {
                observability: lsq::Observability {
                    min_spread_deg: 1.0,
                    max_std_m: 1.0,
                },
                ..lsq::LsqConfig::new(model_noise)
            },
            ..RobustConfig::new(model_noise)
        };
        let r = estimate(&ws, &open).unwrap();
        let covariance = r.estimate.covariance().unwrap();
        let eigen = SymmetricEigen::new(covariance);
        let largest = eigen.eigenvalues.max();
        let d = &r.estimate.diagnostics;
        assert!((d.weakest_std_m - largest.sqrt()).abs() <= 1e-9 * largest.sqrt());
        assert!((d.min_information - 1.0 / largest).abs() <= 1e-9 / largest);
        assert!((covariance * d.weakest_direction - largest * d.weakest_direction).norm() <= 1e-6 * largest);
        assert!(d.weakest_direction.z.abs() > 0.9, "along the narrow cone's axis");
        // The model sd of the final refit's own samples.
        let kept: Vec<Wrench> = ws
            .iter()
            .zip(&r.weights)
            .filter(|(_, w)| **w > 0.0)
            .map(|(w, _)| *w)
            .collect();
        let model_std = lsq::estimate(&kept, &open.lsq).unwrap().diagnostics.weakest_std_m;
        assert!(
            d.weakest_std_m > 1.6 * model_std,
            "{} vs model {model_std}",
            d.weakest_std_m
        );
        let between = (model_std * d.weakest_std_m).sqrt();
        let strict = RobustConfig {
            lsq: lsq::LsqConfig {
                observability: lsq::Observability {
                    min_spread_deg: 1.0,
                    max_std_m: between,
                },
                ..open.lsq
            },
            ..open
        };
        assert!(lsq::estimate(&ws, &strict.lsq).unwrap().point().is_some());
        let r = estimate(&ws, &strict).unwrap();
        assert!(r.estimate.point().is_none() && r.estimate.covariance().is_none());
        assert!(!r.estimate.observable());
    }

    #[test]
    fn the_pitch_gate_rejects_moderate_torsion_that_the_residual_keeps() {
        // Torsion of √12 sd of the pitch (h²/var(h) = 12 > 10.83) on every
        // fifth sample: mostly inside the inlier refit's radius (d² ≤ 25),
        // so only the pitch gate drops all of them.
        let noise = NoiseModel::isotropic(0.02, 0.001).unwrap();
        let sampler = NoiseSampler::new(&noise);
        let mut rng = Rng::new(25);
        let mut ws = sampler.add_all(&mut rng, &exact_wrenches(&TRUTH, &cone(50, 25.0)));
        for w in ws.iter_mut().step_by(5) {
            let (f, m) = (w.force, w.torque);
            let f2 = f.norm_squared();
            let var = (m.dot(&(noise.force_covariance() * m)) + f.dot(&(noise.torque_covariance() * f))) / (f2 * f2);
            let h = f.dot(&m) / f2;
            w.torque += f * (12f64.sqrt() * var.sqrt() - h);
            assert!((pitch_statistic(w, &noise) - 12.0).abs() < 0.5);
        }
        let gated = estimate(&ws, &RobustConfig::new(noise)).unwrap();
        let ungated = estimate(
            &ws,
            &RobustConfig {
                pitch_chi2: None,
                ..RobustConfig::new(noise)
            },
        )
        .unwrap();
        let torsion = |r: &RobustEstimate| r.weights.iter().step_by(5).filter(|w| **w > 0.0).count();
        assert_eq!(torsion(&gated), 0, "{:?}", gated.weights);
        assert!(
            torsion(&ungated) >= 7,
            "without the gate the residual keeps them: {:?}",
            ungated.weights
        );
        assert!(gated.estimate.point().is_some());
        // Every sample twisted: the gate is skipped rather than leaving nothing.
        let mut twisted = ws.clone();
        for w in twisted.iter_mut() {
            w.torque += w.force * 0.01;
        }
        let r = estimate(&twisted, &RobustConfig::new(noise)).unwrap();
        assert!(r.weights.iter().any(|w| *w > 0.0));
    }

    #[test]
    fn huber_irls_leaves_a_start_on_the_minority_contact() {
        // A third of the samples come from a second contact 1 cm away (a
        // structured minority, below the 50 % breakdown). In this seeded
        // scene RANSAC's best pair lies on the minority; the Huber IRLS
        // passes move the point back to the majority before the inlier
        // refit, which on its own would keep the minority's samples.
        let noise = NoiseModel::isotropic(0.05, 0.003).unwrap();
        let sampler = NoiseSampler::new(&noise);
        let mut rng = Rng::new(1070);
        let mut ws = sampler.add_all(&mut rng, &exact_wrenches(&TRUTH, &cone(30, 25.0)));
        let other = TRUTH + Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.01;
        for w in ws.iter_mut().skip(1).step_by(3) {
            *w = sampler.add(&mut rng, &Wrench::from_point_force(&other, &w.force));
        }
        let config = RobustConfig {
            loss: RobustLoss::Huber { k: 1.345 },
            ..RobustConfig::new(noise)
        };
        let candidates: Vec<usize> = (0..ws.len()).collect();
        let start = ransac(&mut CandidateColumns::new(&ws, &candidates), &config).unwrap();
        assert!(
            (start - other).norm() < 0.2 * (start - TRUTH).norm(),
            "RANSAC starts on the minority"
        );
        let r = estimate(&ws, &config).unwrap();
        // Within the χ²(3) 0.999 quantile of the majority contact.
        let nees = r.estimate.nees(&TRUTH).unwrap();
        assert!(nees < 16.27, "NEES {nees} at the majority contact");
    }

    #[test]
    fn out_of_range_settings_are_rejected() {
        let noise = NoiseModel::isotropic(0.01, 0.001).unwrap();
        let base = RobustConfig::new(noise);
        let bad = [
            RobustConfig {
                min_pair_angle_deg: 95.0,
                ..base
            },
            RobustConfig {
                inlier_chi2: -1.0,
                ..base
            },
            RobustConfig {
                inlier_chi2: 0.0,
                ..base
            },
            RobustConfig {
                loss: RobustLoss::Tukey { c: -2.0 },
                ..base
            },
            RobustConfig {
                pitch_chi2: Some(0.0),
                ..base
            },
            RobustConfig {
                pitch_chi2: Some(-1.0),
                ..base
            },
        ];
        for config in bad {
            assert!(
                matches!(config.validate(), Err(CoreError::InvalidConfig { .. })),
                "{config:?}"
            );
        }
        let good = RobustConfig {
            min_pair_angle_deg: 0.0,
            pitch_chi2: None,
            ..base
        };
        assert!(good.validate().is_ok());
    }

    #[test]
    fn weights_follow_their_loss() {
        let huber = RobustLoss::Huber { k: 2.0 };
        assert_eq!(huber.weight(1.0), 1.0);
        assert_eq!(huber.weight(4.0), 0.5);
        let tukey = RobustLoss::Tukey { c: 4.0 };
        assert_eq!(tukey.weight(0.0), 1.0);
        assert_eq!(tukey.weight(4.0), 0.0);
        assert!((tukey.weight(2.0) - 0.5625).abs() < 1e-15);
        assert_eq!(tukey.rejection_d2(), 16.0);
        assert_eq!(huber.rejection_d2(), HUBER_REJECT_CHI2);
    }

    #[test]
    fn the_pitch_statistic_is_normalised_by_the_scatter_of_the_pitch() {
        // Torque noise correlated with the force noise, `δm = A δf + ε` with
        // `A = -½ (|m|/|f|) f̂ m̂ᵀ`: the cross term `2 mᵀΣfm f` then cancels
        // most of the others. The statistic's variance `h²/stat` at a small
        // pitch matches the scatter of the pitch `f·m/|f|²` over 4000 noisy
        // copies of the contact's wrench (relative sd of a sample variance
        // √(2/4000) = 2.2 %: 10 % is 4.5 sd); with the cross term's sign
        // flipped it would be several times larger.
        let force = Vector3::new(2.0, -1.0, -7.0);
        let w0 = Wrench::from_point_force(&TRUTH, &force);
        let (f_hat, m_hat) = (force.normalize(), w0.torque.normalize());
        let a = -0.5 * w0.torque.norm() / force.norm() * f_hat * m_hat.transpose();
        let (sf2, se2) = (0.05f64.powi(2), 0.0005f64.powi(2));
        let mut cov = nalgebra::Matrix6::zeros();
        cov.fixed_view_mut::<3, 3>(0, 0).copy_from(&(sf2 * Matrix3::identity()));
        cov.fixed_view_mut::<3, 3>(0, 3).copy_from(&(sf2 * a.transpose()));
        cov.fixed_view_mut::<3, 3>(3, 0).copy_from(&(sf2 * a));
        cov.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(sf2 * a * a.transpose() + se2 * Matrix3::identity()));
        let noise = NoiseModel::from_covariance(cov).unwrap();
        let sampler = NoiseSampler::new(&noise);
        let mut rng = Rng::new(47);
        let pitches: Vec<f64> = (0..4000)
            .map(|_| {
                let w = sampler.add(&mut rng, &w0);
                w.force.dot(&w.torque) / w.force.norm_squared()
            })
            .collect();
        let mean = pitches.iter().sum::<f64>() / pitches.len() as f64;
        let scatter = pitches.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / (pitches.len() - 1) as f64;
        let h = 1e-6;
        let twisted = Wrench::new(w0.force, w0.torque + h * w0.force);
        let predicted = h * h / pitch_statistic(&twisted, &noise);
        assert!(
            (predicted / scatter - 1.0).abs() < 0.1,
            "{predicted} vs scatter {scatter}"
        );
        let cross = 2.0 * w0.torque.dot(&(noise.cross_covariance() * force)) / force.norm_squared().powi(2);
        assert!(
            cross.abs() > 2.0 * predicted,
            "the cross term matters: {cross} vs {predicted}"
        );
    }

    #[test]
    fn gross_outliers_are_left_out_from_the_consensus_refit_on() {
        // 30 samples of the contact and 20 with torques far off it, each a
        // point force elsewhere (the torque error orthogonal to the force:
        // no pitch, so the pitch gate keeps them): the consensus set's refit
        // starts the IRLS at the contact, and the outliers end with weight 0
        // (Tukey redescends to 0: from a start among the outliers nothing
        // would be kept, and a refit on the outliers fixes no point).
        let noise = NoiseModel::isotropic(0.03, 0.002).unwrap();
        let sampler = NoiseSampler::new(&noise);
        let mut rng = Rng::new(43);
        let mut ws = sampler.add_all(&mut rng, &exact_wrenches(&TRUTH, &cone(50, 30.0)));
        for (_, w) in ws.iter_mut().enumerate().filter(|(i, _)| i % 5 == 1 || i % 5 == 3) {
            let error = Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.5;
            let along = w.force.normalize();
            w.torque += error - along * along.dot(&error);
        }
        let r = estimate(&ws, &RobustConfig::new(noise)).unwrap();
        for (i, w) in r.weights.iter().enumerate() {
            let outlier = i % 5 == 1 || i % 5 == 3;
            assert_eq!(*w, if outlier { 0.0 } else { 1.0 }, "sample {i}: {:?}", r.weights);
        }
        let nees = r.estimate.nees(&TRUTH).unwrap();
        assert!(nees < 16.27, "NEES {nees}");
    }

    #[test]
    fn ransac_starts_at_the_contact_whatever_the_order_of_the_outliers() {
        // 40 % gross outliers: the least MSAC cost is the contact's, in any
        // order of the samples (the cost is a sum: the first or the last
        // sample being an outlier changes nothing). A RANSAC start among
        // the outliers would be centimetres off (torque errors of 0.5 N·m
        // on 4-10 N); the contact's is within a millimetre or so.
        let noise = NoiseModel::isotropic(0.03, 0.002).unwrap();
        let sampler = NoiseSampler::new(&noise);
        let mut rng = Rng::new(67);
        let mut ws = sampler.add_all(&mut rng, &exact_wrenches(&TRUTH, &cone(50, 30.0)));
        for (_, w) in ws.iter_mut().enumerate().filter(|(i, _)| i % 5 == 0 || i % 5 == 3) {
            w.torque += Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.5;
        }
        let config = RobustConfig::new(noise);
        let candidates: Vec<usize> = (0..ws.len()).collect();
        for _ in 0..5 {
            let start = ransac(&mut CandidateColumns::new(&ws, &candidates), &config).unwrap();
            assert!((start - TRUTH).norm() < 0.005, "start {start} vs {TRUTH}");
            ws.rotate_left(1);
        }
        // All candidates without a force: no hypothesis, and no point.
        let none = vec![Wrench::default(); 3];
        assert!(ransac(&mut CandidateColumns::new(&none, &[]), &config).is_none());
        assert!(matches!(estimate(&none, &config), Err(CoreError::TooFewSamples { .. })));
    }

    #[test]
    fn without_a_point_the_inliers_are_the_samples_with_weight() {
        // Parallel forces fix only the line; the two samples without a force
        // are no candidates (weight 0) and no inliers.
        let noise = NoiseModel::isotropic(0.01, 0.001).unwrap();
        let forces: Vec<Vector3<f64>> = [3.0, 5.0, 8.0, 4.0, 6.0]
            .iter()
            .map(|k| Vector3::new(0.0, 0.0, -k))
            .collect();
        let mut ws = exact_wrenches(&TRUTH, &forces);
        ws.insert(2, Wrench::default());
        ws.push(Wrench::default());
        let r = estimate(&ws, &RobustConfig::new(noise)).unwrap();
        assert!(r.estimate.point().is_none());
        assert_eq!(r.weights, vec![1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0]);
        assert_eq!(r.inliers, 5);
        assert!((r.outlier_fraction - 2.0 / 7.0).abs() < 1e-15);
    }

    #[test]
    fn exact_residuals_fall_back_to_the_model_covariance() {
        // A contact at the sensor's origin without noise: the torques are
        // exactly 0, so is the estimate and every residual, and the sandwich
        // is exactly 0. The point is still reported, with the refit's model
        // covariance.
        let noise = NoiseModel::isotropic(0.02, 0.002).unwrap();
        let config = RobustConfig::new(noise);
        let ws = exact_wrenches(&Point3::origin(), &cone(20, 30.0));
        let r = estimate(&ws, &config).unwrap();
        assert_eq!(r.estimate.point(), Some(Point3::origin()));
        let model = lsq::estimate(&ws, &config.lsq).unwrap().covariance().unwrap();
        assert!((r.estimate.covariance().unwrap() - model).norm() <= 1e-12 * model.norm());
        assert!(r.estimate.observable());
    }

    #[test]
    fn the_weakest_std_is_the_largest_eigenvalue_in_every_orientation() {
        // Wide cones about several axes: wherever the decomposition puts
        // the largest eigenvalue of the covariance, the weakest sd and
        // direction are its.
        let noise = NoiseModel::isotropic(0.02, 0.002).unwrap();
        let sampler = NoiseSampler::new(&noise);
        let mut rng = Rng::new(59);
        let mut not_first = 0;
        for axis in [
            Vector3::new(0.0, 1.2, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.4, -0.8, 0.3),
            Vector3::new(0.0, 0.0, 0.0),
        ] {
            let rotation = nalgebra::Rotation3::from_scaled_axis(axis);
            let forces: Vec<Vector3<f64>> = cone(30, 80.0).iter().map(|f| rotation * f).collect();
            let ws = sampler.add_all(&mut rng, &exact_wrenches(&TRUTH, &forces));
            let r = estimate(&ws, &RobustConfig::new(noise)).unwrap();
            let covariance = r.estimate.covariance().unwrap();
            let eigen = SymmetricEigen::new(covariance);
            let largest = eigen.eigenvalues.max();
            not_first += usize::from(eigen.eigenvalues.imax() != 0);
            let d = &r.estimate.diagnostics;
            assert!((d.weakest_std_m - largest.sqrt()).abs() <= 1e-9 * largest.sqrt());
            assert!((covariance * d.weakest_direction - largest * d.weakest_direction).norm() <= 1e-6 * largest);
        }
        assert!(
            not_first > 0,
            "some decomposition puts the largest eigenvalue elsewhere than first"
        );
    }

    #[test]
    fn two_samples_are_enough_and_fewer_are_an_error() {
        let noise = NoiseModel::isotropic(0.01, 0.001).unwrap();
        let config = RobustConfig::new(noise);
        let ws = exact_wrenches(&TRUTH, &[Vector3::new(1.0, 0.0, -5.0), Vector3::new(-2.0, 1.0, -4.0)]);
        for n in 0..2 {
            assert!(
                matches!(
                    estimate(&ws[..n], &config),
                    Err(CoreError::TooFewSamples { needed: 2, got }) if got == n
                ),
                "{n} samples"
            );
        }
        let r = estimate(&ws, &config).unwrap();
        assert_eq!(r.weights.len(), 2);
        assert!(r.weights.iter().all(|w| *w > 0.0), "{:?}", r.weights);
        // Two samples fix the point (3 degrees of freedom left), with a
        // sandwich covariance of their 6 residuals.
        assert!(r.estimate.point().is_some() && r.estimate.covariance().is_some());
    }

    #[test]
    fn bad_settings_are_rejected() {
        let noise = NoiseModel::isotropic(0.01, 0.001).unwrap();
        let mut c = RobustConfig::new(noise);
        assert!(c.validate().is_ok());
        c.inlier_chi2 = f64::NAN;
        assert!(c.validate().is_err());
        let mut c = RobustConfig::new(noise);
        c.loss = RobustLoss::Huber { k: 0.0 };
        assert!(c.validate().is_err());
        let mut c = RobustConfig::new(noise);
        c.ransac_iterations = 0;
        assert!(c.validate().is_err());
    }
}
