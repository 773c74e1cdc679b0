//! Closed-form (generalised) least squares for the contact point, with
//! errors-in-variables bias correction, covariance and observability.
//!
//! # Model
//! For samples `(f̃ᵢ, m̃ᵢ)` of one contact at `p`, the residual
//! `rᵢ(p) = m̃ᵢ - p × f̃ᵢ = m̃ᵢ + [f̃ᵢ]× p` is linear in `p`. With a 3×3 weight
//! `W` and sample weights `ωᵢ`, minimising `Σ ωᵢ rᵢᵀ W rᵢ` gives the normal
//! equations
//!
//! ```text
//! H p = -g,   H = Σ ωᵢ [f̃ᵢ]×ᵀ W [f̃ᵢ]×,   g = Σ ωᵢ [f̃ᵢ]×ᵀ W m̃ᵢ.
//! ```
//!
//! For `W = I`, `H = Σ ωᵢ (|fᵢ|² I - fᵢ fᵢᵀ)` and `-g = Σ ωᵢ fᵢ × mᵢ`. Writing
//! `[f]× = Σ_c f_c E_c` with `E_c = [e_c]×`, both are linear in the moments
//! `Σ ω f fᵀ` and `Σ ω f mᵀ` ([`WrenchMoments`]), so a solve costs O(1)
//! whatever the number of samples.
//!
//! * **Generalised least squares.** The residual's covariance is
//!   `Σr(p) = B(p) Σ B(p)ᵀ` ([`NoiseModel::residual_covariance`]); setting
//!   `W = Σr(p̂)⁻¹` and iterating is the GLS / maximum-likelihood fixed point.
//!   Its inverse information `H⁻¹` is the estimate's covariance and, at the
//!   truth, the Cramér–Rao bound of this model.
//! * **Errors in variables.** Noise `e` on the force enters `H` squared:
//!   `E[[f̃]×ᵀW[f̃]×] = [f]×ᵀW[f]× + E[[e]×ᵀW[e]×]`, which pulls plain least
//!   squares toward the sensor origin. The expectation is the same linear map
//!   applied to `Σf`, so the correction subtracts `Σω · Σ_cd Σf_cd E_cᵀ W E_d`
//!   from `H` (and the cross term `Σω · Σ_c E_cᵀ W Σfm[c,:]ᵀ` from `g`). For
//!   `W = I` this is `Σω (tr Σf I - Σf)`.
//! * **Observability.** When all forces are parallel to `u`, `H u = 0`: the
//!   point slides along the line. The estimate is declared not observable
//!   when the force spread angle is below [`Observability::min_spread_deg`],
//!   or the standard deviation along the weakest eigenvector exceeds
//!   [`Observability::max_std_m`]; then only the line is returned.
//!
//! # References
//! * J. K. Salisbury, "Interpretation of contact geometries from force
//!   measurements", 1984.
//! * A. Bicchi, J. K. Salisbury, D. L. Brock, "Contact sensing from force
//!   measurements", IJRR 12(3), 1993.
//! * K. Kitagaki et al., "Methods to detect contact state by force sensing in
//!   an edge mating task", ICRA 1993.
//! * Y. Karayiannidis et al., "Online contact point estimation for uncalibrated
//!   tool use", ICRA 2014.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

use crate::error::{CoreError, Result};
use crate::estimate::{Diagnostics, Estimate, PointFix};
use crate::line::LineOfAction;
use crate::moments::WrenchMoments;
use crate::noise::NoiseModel;
use crate::wrench::{Wrench, skew};

mod sym3;
use sym3::SymEigen3;

/// When an estimate counts as a point rather than a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observability {
    /// Smallest spread of force directions (degrees) that fixes a point.
    pub min_spread_deg: f64,
    /// Largest standard deviation (m) along the worst direction for which a
    /// point is still reported.
    pub max_std_m: f64,
}

impl Default for Observability {
    fn default() -> Self {
        Self {
            min_spread_deg: 1.0,
            max_std_m: 0.05,
        }
    }
}

/// Settings of the least-squares estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LsqConfig {
    /// Noise of one sample; sets the weights, the covariance and the bias
    /// correction.
    pub noise: NoiseModel,
    /// Subtract the errors-in-variables bias of force noise.
    pub bias_correction: bool,
    /// Generalised least-squares re-weighting passes after the first
    /// (`W = I`) solve; 0 gives ordinary least squares.
    pub gls_iterations: usize,
    /// When a point is reported.
    pub observability: Observability,
}

impl LsqConfig {
    /// Defaults for a noise model: bias correction on, 3 GLS passes.
    pub fn new(noise: NoiseModel) -> Self {
        Self {
            noise,
            bias_correction: true,
            gls_iterations: 3,
            observability: Observability::default(),
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] for a negative or non-finite threshold.
    pub fn validate(&self) -> Result<()> {
        let o = &self.observability;
        if !(o.min_spread_deg.is_finite() && o.min_spread_deg >= 0.0 && o.min_spread_deg < 180.0) {
            return Err(CoreError::InvalidConfig {
                name: "min_spread_deg",
                value: o.min_spread_deg.to_string(),
                reason: "must be in [0, 180)",
            });
        }
        if o.max_std_m.is_nan() || o.max_std_m <= 0.0 {
            return Err(CoreError::InvalidConfig {
                name: "max_std_m",
                value: o.max_std_m.to_string(),
                reason: "must be > 0",
            });
        }
        Ok(())
    }
}

/// Least-squares estimate from a slice of wrenches (all of weight 1).
///
/// # Errors
/// Non-finite wrenches, fewer than 2 samples, invalid settings.
pub fn estimate(wrenches: &[Wrench], config: &LsqConfig) -> Result<Estimate> {
    for w in wrenches {
        w.check_finite()?;
    }
    solve(&WrenchMoments::from_wrenches(wrenches), config)
}

/// Least-squares estimate from accumulated moments; O(1).
///
/// Cost: a few hundred floating-point operations and no allocation (every
/// 3×3 quantity is written out: the normal matrix by the formula of
/// `normal_matrix` (below), eigen-decompositions in closed form).
///
/// # Errors
/// Non-finite sums, fewer than 2 samples, invalid settings.
pub fn solve(moments: &WrenchMoments, config: &LsqConfig) -> Result<Estimate> {
    solve_impl(moments, config, None).map(|(e, _)| e)
}

/// [`solve`] with the GLS passes warm-started: the first pass weighs with
/// `W = Σr(start_point)⁻¹` (e.g. the previous estimate of a growing data
/// set) instead of the ordinary least-squares point. Passes continue, up to
/// [`LsqConfig::gls_iterations`] (at least one), only while a pass moves the
/// point by `step_tolerance_sigma` or more of its standard deviations
/// (`√(δᵀ H δ)`, `H = Cov⁻¹`). Everything else (observability,
/// diagnostics, the line) is as in [`solve`].
///
/// # Accuracy
/// GLS is a fixed-point iteration `p ← argmin Σ rᵢᵀ Σr(p)⁻¹ rᵢ`, a
/// contraction near the fixed point; once a pass moves the point by less
/// than `τ` standard deviations the remaining distance to the fixed point is
/// a fraction of `τ σ`. The streaming estimator's running re-solves use
/// `τ = 0.01` (see `StreamingConfig::warm_start`; measured against full
/// solves in `tests/core_suite/streaming_warm_start.rs`).
///
/// # Errors
/// As [`solve`].
pub fn solve_warm(
    moments: &WrenchMoments,
    config: &LsqConfig,
    start_point: &Point3<f64>,
    step_tolerance_sigma: f64,
) -> Result<Estimate> {
    solve_impl(moments, config, Some((start_point.coords, step_tolerance_sigma))).map(|(e, _)| e)
}

/// [`solve_warm`] that also returns `W = Σr(p)⁻¹` at the estimate's point
/// (zero when it cannot be inverted), for [`baseline_covariance_weighted`].
pub(crate) fn solve_warm_weighted(
    moments: &WrenchMoments,
    config: &LsqConfig,
    start_point: Option<&Point3<f64>>,
    step_tolerance_sigma: f64,
) -> Result<(Estimate, Matrix3<f64>)> {
    solve_impl(moments, config, start_point.map(|p| (p.coords, step_tolerance_sigma)))
}

fn solve_impl(
    moments: &WrenchMoments,
    config: &LsqConfig,
    warm: Option<(Vector3<f64>, f64)>,
) -> Result<(Estimate, Matrix3<f64>)> {
    config.validate()?;
    let m = CorrectedMoments::new(moments, config)?;
    // The geometric matrix tr(A) I - A is also the normal matrix for W = I.
    let mut geometric = NormalSystem::unweighted(&m.a, &m.b);
    let (spread_deg, direction) = force_geometry(&mut geometric, moments);
    let spread_ok = spread_deg >= config.observability.min_spread_deg;
    let warm = warm.filter(|(start, _)| start.iter().all(|x| x.is_finite()) && config.gls_iterations > 0);
    let (mut system, point) = if spread_ok {
        gls_passes(&m, geometric, warm, config.gls_iterations)
    } else {
        let mut system = geometric;
        let point = system.solve_full();
        (system, point)
    };
    let geometry_ok = spread_ok && point.is_some();
    let (min_information, weakest_direction) = system.weakest();
    let weakest_std_m = if min_information > 0.0 {
        min_information.sqrt().recip()
    } else {
        f64::INFINITY
    };
    let observable = geometry_ok && weakest_std_m <= config.observability.max_std_m;

    // The point and its covariance together: `inverse` succeeds whenever
    // the observability test above passed (the same eigenvalue floor).
    let fix = if observable { point.zip(system.inverse()) } else { None };
    let on_line = if let Some((p, _)) = fix {
        p
    } else {
        // Only the line: the least-squares point with the weak direction left out.
        geometric.solve_without(&direction)
    };
    let (rss, chi_square, chi_weight) = residual_figures(&m, &on_line);
    let mean_pitch_m = if m.sff.trace() > 0.0 {
        m.sfm.trace() / m.sff.trace()
    } else {
        0.0
    };
    let line = LineOfAction {
        point: Point3::from(on_line - direction * on_line.dot(&direction)),
        direction,
        pitch_m: mean_pitch_m,
    };
    Ok((
        Estimate {
            fix: fix.map(|(p, covariance)| PointFix {
                point: Point3::from(p),
                covariance,
            }),
            line,
            diagnostics: Diagnostics {
                samples: moments.count(),
                spread_deg,
                min_information,
                weakest_std_m,
                weakest_direction,
                residual_rms_n_m: (rss.max(0.0) / m.n_w).sqrt(),
                chi_square,
                dof: (3.0 * m.n_w - 3.0).max(0.0),
                mean_pitch_m,
            },
        },
        chi_weight,
    ))
}

/// The blocks of the second moment `S = Σ ωᵢ wᵢ wᵢᵀ` and their
/// noise-corrected versions `A = Sff - n_w Σf`, `B = Sfm - n_w Σfm`
/// (`n_w = Σ ωᵢ`; no correction without `bias_correction`): `H` and `g`
/// are linear in `A` and `B`.
struct CorrectedMoments {
    n_w: f64,
    sff: Matrix3<f64>,
    sfm: Matrix3<f64>,
    smm: Matrix3<f64>,
    a: Matrix3<f64>,
    b: Matrix3<f64>,
    noise: NoiseBlocks,
}

impl CorrectedMoments {
    /// # Errors
    /// Fewer than 2 samples or no positive weight; non-finite sums.
    fn new(moments: &WrenchMoments, config: &LsqConfig) -> Result<Self> {
        if moments.count() < 2 || moments.weight_sum().is_nan() || moments.weight_sum() <= 0.0 {
            return Err(CoreError::TooFewSamples {
                needed: 2,
                got: moments.count(),
            });
        }
        let s = moments.second_moment();
        if !s.iter().all(|x| x.is_finite()) {
            return Err(CoreError::NonFinite { what: "wrench sums" });
        }
        let n_w = moments.weight_sum();
        let sff: Matrix3<f64> = s.fixed_view::<3, 3>(0, 0).into_owned();
        let sfm: Matrix3<f64> = s.fixed_view::<3, 3>(0, 3).into_owned();
        let smm: Matrix3<f64> = s.fixed_view::<3, 3>(3, 3).into_owned();
        let noise = NoiseBlocks::new(&config.noise);
        let eiv = if config.bias_correction { n_w } else { 0.0 };
        Ok(Self {
            n_w,
            a: sff - eiv * noise.force,
            b: sfm - eiv * noise.cross,
            sff,
            sfm,
            smm,
            noise,
        })
    }
}

/// Spread of the force directions (degrees, `2 asin √(λ₁/λ₃)` of the
/// geometric matrix) and the principal direction (its eigenvector of the
/// smallest eigenvalue, turned along the force sum).
fn force_geometry(geometric: &mut NormalSystem, moments: &WrenchMoments) -> (f64, Vector3<f64>) {
    let geo_eigen = geometric.eigen();
    let lambda = &geo_eigen.values;
    let lambda_max = lambda[2];
    let ratio = if lambda_max > 0.0 {
        (lambda[0] / lambda_max).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let spread_deg = 2.0 * ratio.sqrt().asin().to_degrees();
    let mut direction: Vector3<f64> = geo_eigen.vectors.column(0).into_owned();
    if direction.dot(&moments.force_sum()) < 0.0 {
        direction = -direction;
    }
    (spread_deg, direction)
}

/// The point: a first pass with `W = I` (skipped with a warm start), then up
/// to `passes` GLS passes with `W = Σr(p)⁻¹` at the previous point, until a
/// pass moves it by less than 1e-13 m (or, warm, by less than the start's
/// tolerance in standard deviations). Returns the last system solved and
/// its point (`None` when no pass fixes one; a warm start that solves no
/// weighted pass falls back to the unweighted point).
fn gls_passes(
    m: &CorrectedMoments,
    geometric: NormalSystem,
    warm: Option<(Vector3<f64>, f64)>,
    passes: usize,
) -> (NormalSystem, Option<Vector3<f64>>) {
    let mut system = geometric;
    let mut point = if warm.is_some() { None } else { system.solve_full() };
    if warm.is_none() && point.is_none() {
        return (system, None);
    }
    // The point the next pass weighs with.
    let (mut weighing, step_tolerance) = match warm {
        Some((start, tolerance)) => (Some(start), Some(tolerance)),
        None => (point, None),
    };
    for _ in 0..passes {
        let Some(p) = weighing else { break };
        let Some(weight) = symmetric_inverse(&m.noise.residual_covariance(&p)) else {
            break;
        };
        system = NormalSystem::build(&m.a, &m.b, &weight);
        let next = system.solve_full();
        let converged = match (next, weighing, step_tolerance) {
            (Some(x), Some(y), Some(tolerance)) => {
                let d = x - y;
                d.dot(&(system.h * d)) < tolerance * tolerance
            }
            (Some(x), Some(y), None) => (x - y).norm() < 1e-13,
            _ => false,
        };
        point = next;
        weighing = next;
        if point.is_none() || converged {
            break;
        }
    }
    if point.is_none() && warm.is_some() {
        // No weighted pass solved: the unweighted point, as without a
        // warm start.
        system = geometric;
        point = system.solve_full();
    }
    (system, point)
}

/// The residual figures at `on_line`: `Σ |rᵢ|²`, the chi-square
/// `tr(W Σ rᵢ rᵢᵀ)` and `W = Σr⁻¹` there (zero when it cannot be inverted).
/// `Σ rᵢ rᵢᵀ = B S Bᵀ` with `B = [-[p]×, I]`:
/// `[p]× Sff [p]×ᵀ - ([p]× Sfm + ([p]× Sfm)ᵀ) + Smm`.
fn residual_figures(m: &CorrectedMoments, on_line: &Vector3<f64>) -> (f64, f64, Matrix3<f64>) {
    let pm = skew(on_line) * m.sfm;
    let residual_sum = normal_matrix(&m.sff, &(on_line * on_line.transpose())) - (pm + pm.transpose()) + m.smm;
    let rss = residual_sum.trace();
    let chi_weight = symmetric_inverse(&m.noise.residual_covariance(on_line)).unwrap_or_else(Matrix3::zeros);
    // tr(W R) for symmetric W and R.
    let chi_square = chi_weight.dot(&residual_sum);
    (rss, chi_square, chi_weight)
}

/// The covariance (m²) that the noise of a baseline, averaged over
/// `baseline_samples` samples and subtracted from every sample of an event,
/// adds to a point estimate at `point`.
///
/// The baseline's error `δ ~ N(0, Σ_b/n_b)` is common to all the event's
/// differences; to first order it moves the point by `J δ` with
/// `J = -C [Σ ωᵢ fᵢ]×ᵀ W B(p)` (from the normal equations), `C` the
/// estimate's sensitivity (`H⁻¹` of the least-squares fit), `W = Σr(p)⁻¹`
/// under `estimator_noise` and `B(p) = [-[p]×, I]`. So
/// `J (Σ_b/n_b) Jᵀ = C [Σf]×ᵀ W Σr_b(p) W [Σf]× C / n_b`, which reduces to
/// `C [Σf]×ᵀ W [Σf]× C / n_b` when the two noise models are the same.
/// `force_sum` is `Σ ωᵢ fᵢ` (N). `None` when `n_b` is not positive, `Σr`
/// cannot be inverted, or the result is not finite.
pub fn baseline_covariance(
    point: &Point3<f64>,
    sensitivity: &Matrix3<f64>,
    force_sum: &Vector3<f64>,
    estimator_noise: &NoiseModel,
    baseline_noise: &NoiseModel,
    baseline_samples: f64,
) -> Option<Matrix3<f64>> {
    if !(baseline_samples.is_finite() && baseline_samples > 0.0) {
        return None;
    }
    let w = symmetric_inverse(&residual_covariance(estimator_noise, &point.coords))?;
    let middle = if estimator_noise == baseline_noise {
        w
    } else {
        w * residual_covariance(baseline_noise, &point.coords) * w
    };
    baseline_covariance_weighted(&middle, sensitivity, force_sum, baseline_samples)
}

/// [`baseline_covariance`] for the same noise model in the estimate and the
/// baseline, given `W = Σr(p)⁻¹` at the point (as [`solve_warm_weighted`]
/// returns it): `C [Σf]×ᵀ W [Σf]× C / n_b`.
pub(crate) fn baseline_covariance_weighted(
    weight: &Matrix3<f64>,
    sensitivity: &Matrix3<f64>,
    force_sum: &Vector3<f64>,
    baseline_samples: f64,
) -> Option<Matrix3<f64>> {
    if !(baseline_samples.is_finite() && baseline_samples > 0.0) || *weight == Matrix3::zeros() {
        return None;
    }
    let information = normal_matrix(weight, &(force_sum * force_sum.transpose()));
    let extra = sensitivity * information * sensitivity / baseline_samples;
    let extra = 0.5 * (extra + extra.transpose());
    extra.iter().all(|x| x.is_finite()).then_some(extra)
}

pub(crate) fn residual_covariance(noise: &NoiseModel, point: &Vector3<f64>) -> Matrix3<f64> {
    NoiseBlocks::new(noise).residual_covariance(point)
}

/// The 3×3 blocks of the noise covariance, extracted once per solve.
struct NoiseBlocks {
    force: Matrix3<f64>,
    cross: Matrix3<f64>,
    torque: Matrix3<f64>,
}

impl NoiseBlocks {
    fn new(noise: &NoiseModel) -> Self {
        Self {
            force: noise.force_covariance(),
            cross: noise.cross_covariance(),
            torque: noise.torque_covariance(),
        }
    }

    /// [`NoiseModel::residual_covariance`] written with 3×3 blocks:
    /// `Σm + [p]× Σf [p]×ᵀ - ([p]× Σfm + ([p]× Σfm)ᵀ)`, exactly symmetric
    /// (`[p]× Σf [p]×ᵀ` is [`normal_matrix`] of `Σf` and `p pᵀ`).
    fn residual_covariance(&self, point: &Vector3<f64>) -> Matrix3<f64> {
        let pc = skew(point) * self.cross;
        self.torque + normal_matrix(&self.force, &(point * point.transpose())) - (pc + pc.transpose())
    }
}

/// The inverse of a symmetric 3×3 matrix by its adjugate (exactly
/// symmetric), `None` when the determinant is 0, like
/// [`Matrix3::try_inverse`].
pub(crate) fn symmetric_inverse(m: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let (m00, m01, m02, m11, m12, m22) = (m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 1)], m[(1, 2)], m[(2, 2)]);
    let c00 = m11 * m22 - m12 * m12;
    let c01 = m02 * m12 - m01 * m22;
    let c02 = m01 * m12 - m02 * m11;
    let det = m00 * c00 + m01 * c01 + m02 * c02;
    if det == 0.0 {
        return None;
    }
    let c11 = m00 * m22 - m02 * m02;
    let c12 = m01 * m02 - m00 * m12;
    let c22 = m00 * m11 - m01 * m01;
    Some(Matrix3::new(c00, c01, c02, c01, c11, c12, c02, c12, c22) / det)
}

/// `H = Σ_cd A_cd E_cᵀ W E_d` (`E_c = [e_c]×`) for symmetric `W` and `A`:
/// with `A = Σ ω f fᵀ` this is `Σ ω [f]×ᵀ W [f]×`. In indices
/// `H_ij = ε_iac ε_jbd W_ab A_cd`, which for cyclic `(i, i₁, i₂)`,
/// `(j, j₁, j₂)` has four terms:
///
/// ```text
/// H_ij = W_i₁j₁ A_i₂j₂ - W_i₁j₂ A_i₂j₁ - W_i₂j₁ A_i₁j₂ + W_i₂j₂ A_i₁j₁.
/// ```
///
/// For `W = I` it is `tr(A) I - A`. (It is the polarisation of the cofactor
/// matrix: `H = cof(W + A) - cof(W) - cof(A)`.) The upper triangle is computed
/// and mirrored, so `H` is exactly symmetric.
pub(crate) fn normal_matrix(weight: &Matrix3<f64>, a: &Matrix3<f64>) -> Matrix3<f64> {
    let w = weight;
    let entry = |i: usize, j: usize| {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
        w[(i1, j1)] * a[(i2, j2)] - w[(i1, j2)] * a[(i2, j1)] - w[(i2, j1)] * a[(i1, j2)] + w[(i2, j2)] * a[(i1, j1)]
    };
    let (h00, h01, h02) = (entry(0, 0), entry(0, 1), entry(0, 2));
    let (h11, h12, h22) = (entry(1, 1), entry(1, 2), entry(2, 2));
    Matrix3::new(h00, h01, h02, h01, h11, h12, h02, h12, h22)
}

/// `g = Σ_c E_cᵀ W b_c` with `b_c` the rows of `B = Σ ω f mᵀ`: with
/// `Q = W Bᵀ`, `g_i = ε_iac Q_ac`.
fn normal_vector(weight: &Matrix3<f64>, b: &Matrix3<f64>) -> Vector3<f64> {
    let q = weight * b.transpose();
    Vector3::new(q[(1, 2)] - q[(2, 1)], q[(2, 0)] - q[(0, 2)], q[(0, 1)] - q[(1, 0)])
}

/// `H p = -g`, with its eigen-decomposition computed when needed.
///
/// Solving only needs `H` positive definite with `λmin > 10⁻¹⁴ λmax`. That is
/// certain without eigenvalues when the invariants `e₁ = tr H`, `e₂` (sum of
/// the principal 2×2 minors) and `e₃ = det H` are positive and
/// `e₃/e₂ > 2·10⁻¹⁴ e₁`, because `λmin ≥ 1/tr(H⁻¹) = e₃/e₂` and
/// `λmax ≤ e₁` (the factor 2 absorbs rounding); then `H⁻¹ = adj(H)/e₃`.
/// Otherwise, and for the weakest direction, the closed-form
/// eigen-decomposition decides.
#[derive(Clone, Copy)]
struct NormalSystem {
    h: Matrix3<f64>,
    g: Vector3<f64>,
    eigen: Option<SymEigen3>,
}

impl NormalSystem {
    /// The system for weight `W` from the noise-corrected moments `A`
    /// (force-force) and `B` (force-torque).
    fn build(a: &Matrix3<f64>, b: &Matrix3<f64>, weight: &Matrix3<f64>) -> Self {
        Self {
            h: normal_matrix(weight, a),
            g: normal_vector(weight, b),
            eigen: None,
        }
    }

    /// The system for `W = I`: `H = tr(A) I - A`, `-g = Σ f × m` (corrected).
    fn unweighted(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Self {
        let h = a.trace() * Matrix3::identity() - a;
        let h = 0.5 * (h + h.transpose());
        let g = Vector3::new(b[(2, 1)] - b[(1, 2)], b[(0, 2)] - b[(2, 0)], b[(1, 0)] - b[(0, 1)]);
        Self {
            h,
            g,
            eigen: Some(sym3::eigen(&h)),
        }
    }

    fn eigen(&mut self) -> SymEigen3 {
        *self.eigen.get_or_insert_with(|| sym3::eigen(&self.h))
    }

    /// `H⁻¹` when it is certainly well conditioned (see the type's docs).
    fn certain_inverse(&self) -> Option<Matrix3<f64>> {
        let h = &self.h;
        let (h00, h01, h02, h11, h12, h22) = (h[(0, 0)], h[(0, 1)], h[(0, 2)], h[(1, 1)], h[(1, 2)], h[(2, 2)]);
        let c00 = h11 * h22 - h12 * h12;
        let c11 = h00 * h22 - h02 * h02;
        let c22 = h00 * h11 - h01 * h01;
        let c01 = h02 * h12 - h01 * h22;
        let c02 = h01 * h12 - h02 * h11;
        let c12 = h01 * h02 - h00 * h12;
        let e1 = h00 + h11 + h22;
        let e2 = c00 + c11 + c22;
        let e3 = h00 * c00 + h01 * c01 + h02 * c02;
        let certain = e1 > 0.0 && e2 > 0.0 && e3 > 0.0 && e3 / e2 > 2e-14 * e1 && e1.is_finite();
        certain.then(|| Matrix3::new(c00, c01, c02, c01, c11, c12, c02, c12, c22) / e3)
    }

    /// `-H⁻¹ g`, or `None` when `H` is not positive definite with
    /// `λmin > 10⁻¹⁴ λmax`.
    fn solve_full(&mut self) -> Option<Vector3<f64>> {
        let p = match self.certain_inverse() {
            Some(inv) => -(inv * self.g),
            None => {
                let e = self.eigen();
                let lambda = &e.values;
                let max = lambda[2];
                if !(lambda[0] > max * 1e-14 && max > 0.0) {
                    return None;
                }
                -(e.vectors * Matrix3::from_diagonal(&lambda.map(|l| 1.0 / l)) * e.vectors.transpose() * self.g)
            }
        };
        p.iter().all(|x| x.is_finite()).then_some(p)
    }

    /// The minimiser over the plane orthogonal to `direction`.
    fn solve_without(&self, direction: &Vector3<f64>) -> Vector3<f64> {
        // Project the system on the 2-D complement of `direction`.
        let basis = direction
            .cross(&if direction.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            })
            .normalize();
        let other = direction.cross(&basis);
        let q = nalgebra::Matrix3x2::from_columns(&[basis, other]);
        let h2 = q.transpose() * self.h * q;
        let g2 = q.transpose() * self.g;
        match h2.try_inverse() {
            Some(inv) if h2.determinant() > 1e-300 => {
                let p = -(q * (inv * g2));
                if p.iter().all(|x| x.is_finite()) {
                    p
                } else {
                    Vector3::zeros()
                }
            }
            _ => Vector3::zeros(),
        }
    }

    fn weakest(&mut self) -> (f64, Vector3<f64>) {
        let e = self.eigen();
        (e.values[0], e.vectors.column(0).into_owned())
    }

    fn inverse(&mut self) -> Option<Matrix3<f64>> {
        if let Some(inv) = self.certain_inverse() {
            return Some(inv);
        }
        let e = self.eigen();
        let (v, lambda) = (&e.vectors, &e.values);
        if lambda[0].is_nan() || lambda[0] <= 0.0 {
            return None;
        }
        Some(v * Matrix3::from_diagonal(&lambda.map(|l| 1.0 / l)) * v.transpose())
    }
}

/// The information matrix `Σ [fᵢ]×ᵀ Σr(p)⁻¹ [fᵢ]×` (1/m²) of noise-free forces
/// at the true point: its inverse is the Cramér–Rao bound on the covariance of
/// any unbiased estimator of `p` (force noise treated through `Σr`, the
/// standard first-order errors-in-variables approximation).
///
/// # Errors
/// Non-finite input, or a residual covariance that cannot be inverted.
pub fn information_matrix(forces: &[Vector3<f64>], point: &Point3<f64>, noise: &NoiseModel) -> Result<Matrix3<f64>> {
    let w = noise
        .residual_covariance(point)
        .try_inverse()
        .ok_or(CoreError::NotPositiveDefinite {
            what: "residual covariance",
        })?;
    let mut h = Matrix3::zeros();
    for f in forces {
        crate::error::ensure_finite(f, "force")?;
        let fx = skew(f);
        h += fx.transpose() * w * fx;
    }
    Ok(h)
}

/// The Cramér–Rao bound (m²) on the covariance of the contact point:
/// the inverse of [`information_matrix`], `None` when it is singular.
///
/// # Errors
/// As [`information_matrix`].
pub fn cramer_rao_bound(
    forces: &[Vector3<f64>],
    point: &Point3<f64>,
    noise: &NoiseModel,
) -> Result<Option<Matrix3<f64>>> {
    let h = information_matrix(forces, point, noise)?;
    Ok(h.try_inverse()
        .filter(|_| SymmetricEigen::new(h).eigenvalues.min() > 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{NoiseSampler, Rng, exact_wrenches};
    use nalgebra::Matrix6;

    /// Forces of one collision: `n` directions spread over a cone of
    /// half-angle `half_angle_deg` around -z, magnitudes 4..10 N.
    fn cone(n: usize, half_angle_deg: f64) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|k| {
                let azimuth = 2.4 * k as f64; // golden-angle-like spiral
                let polar = half_angle_deg.to_radians() * ((k as f64 + 0.5) / n as f64).sqrt();
                let magnitude = 4.0 + 6.0 * ((k * 7) % n) as f64 / n as f64;
                Vector3::new(polar.sin() * azimuth.cos(), polar.sin() * azimuth.sin(), -polar.cos()) * magnitude
            })
            .collect()
    }

    fn noise() -> NoiseModel {
        NoiseModel::per_axis(Vector3::new(0.05, 0.08, 0.03), Vector3::new(0.004, 0.002, 0.006)).unwrap()
    }

    #[test]
    fn invalid_thresholds_are_rejected_naming_the_setting() {
        let with = |min_spread_deg, max_std_m| LsqConfig {
            observability: Observability {
                min_spread_deg,
                max_std_m,
            },
            ..LsqConfig::new(noise())
        };
        let moments =
            WrenchMoments::from_wrenches(&exact_wrenches(&nalgebra::Point3::new(0.0, 0.0, 0.1), &cone(8, 30.0)));
        for (config, field) in [
            (with(-0.5, 0.05), "min_spread_deg"),
            (with(f64::NAN, 0.05), "min_spread_deg"),
            (with(f64::INFINITY, 0.05), "min_spread_deg"),
            (with(180.0, 0.05), "min_spread_deg"),
            (with(1.0, 0.0), "max_std_m"),
            (with(1.0, -1.0), "max_std_m"),
            (with(1.0, f64::NAN), "max_std_m"),
        ] {
            for result in [config.validate(), solve(&moments, &config).map(|_| ())] {
                match result {
                    Err(CoreError::InvalidConfig { name, .. }) => assert_eq!(name, field),
                    other => panic!("{field}: {other:?}"),
                }
            }
        }
        // The bounds themselves: a zero spread and an infinite sd are allowed.
        for config in [
            with(0.0, 0.05),
            with(179.0, 0.05),
            with(1.0, f64::INFINITY),
            with(1.0, 1e-9),
        ] {
            assert!(config.validate().is_ok(), "{:?}", config.observability);
        }
    }

    #[test]
    fn fewer_than_two_samples_or_no_weight_is_an_error() {
        let ws = exact_wrenches(&nalgebra::Point3::new(0.01, 0.0, 0.1), &cone(4, 30.0));
        let config = LsqConfig::new(noise());
        let too_few = |m: &WrenchMoments| matches!(solve(m, &config), Err(CoreError::TooFewSamples { needed: 2, .. }));
        assert!(too_few(&WrenchMoments::new()));
        assert!(too_few(&WrenchMoments::from_wrenches(&ws[..1])));
        assert!(solve(&WrenchMoments::from_wrenches(&ws[..2]), &config).is_ok());
        for weight in [0.0, -1.0, f64::NAN] {
            let mut m = WrenchMoments::new();
            for w in &ws {
                m.push_weighted(w, weight);
            }
            assert!(too_few(&m), "weight {weight}");
        }
    }

    #[test]
    fn a_non_finite_or_unused_warm_start_is_ignored() {
        let truth = Point3::new(0.02, -0.01, 0.12);
        let mut rng = Rng::new(5);
        let ws = NoiseSampler::new(&noise()).add_all(&mut rng, &exact_wrenches(&truth, &cone(30, 25.0)));
        let moments = WrenchMoments::from_wrenches(&ws);
        let config = LsqConfig::new(noise());
        let cold = solve(&moments, &config).unwrap();
        for start in [Point3::new(f64::NAN, 0.0, 0.0), Point3::new(0.0, f64::INFINITY, 0.0)] {
            let warm = solve_warm(&moments, &config, &start, 0.1).unwrap();
            assert_eq!(warm.point(), cold.point(), "start {start}");
            assert_eq!(warm.covariance(), cold.covariance());
        }
        // Without GLS passes there is nothing to warm-start: ordinary least squares.
        let ols = LsqConfig {
            gls_iterations: 0,
            ..config
        };
        let far = Point3::new(1.0, 1.0, 1.0);
        assert_eq!(
            solve_warm(&moments, &ols, &far, 0.1).unwrap().point(),
            solve(&moments, &ols).unwrap().point()
        );
    }

    #[test]
    fn warm_passes_stop_once_a_step_is_below_the_tolerance() {
        // The documented rule, followed by hand with one pass at a time: a
        // pass from the previous point, its step measured in the new
        // covariance's metric √(δᵀ H δ); stop below τ. Starting well away
        // from the optimum under strongly anisotropic noise (so that the
        // weights depend on the point) takes several passes.
        let truth = Point3::new(0.03, -0.02, 0.15);
        let noise = NoiseModel::per_axis(Vector3::new(0.4, 0.05, 0.2), Vector3::new(0.001, 0.02, 0.004)).unwrap();
        let mut rng = Rng::new(9);
        let ws = NoiseSampler::new(&noise).add_all(&mut rng, &exact_wrenches(&truth, &cone(40, 35.0)));
        let moments = WrenchMoments::from_wrenches(&ws);
        let config = LsqConfig {
            gls_iterations: 12,
            ..LsqConfig::new(noise)
        };
        let one_pass = LsqConfig {
            gls_iterations: 1,
            ..config
        };
        let full = solve(&moments, &config).unwrap();
        let start = truth + Vector3::new(0.3, -0.2, 0.25);
        // Here the steps are about 230, 1.8 and 0.007 sd: each tolerance below
        // stops after a different pass, or between two of them by its square.
        for tolerance in [3.0, 0.5, 0.1, 0.001] {
            let mut point = start;
            let mut passes = 0;
            for _ in 0..config.gls_iterations {
                let next = solve_warm(&moments, &one_pass, &point, f64::INFINITY).unwrap();
                let information = next.covariance().unwrap().try_inverse().unwrap();
                let step = next.point().unwrap() - point;
                point = next.point().unwrap();
                passes += 1;
                if step.dot(&(information * step)).sqrt() < tolerance {
                    break;
                }
            }
            assert!(passes >= 2, "the start is several passes away");
            let warm = solve_warm(&moments, &config, &start, tolerance)
                .unwrap()
                .point()
                .unwrap();
            let rel = (warm - point).norm() / point.coords.norm();
            assert!(
                rel < 1e-12,
                "tolerance {tolerance}: {warm} vs by hand {point} ({passes} passes)"
            );
            // And the stop is near the fixed point, within a fraction of τ σ.
            let information = full.covariance().unwrap().try_inverse().unwrap();
            let off = warm - full.point().unwrap();
            assert!(
                off.dot(&(information * off)).sqrt() < tolerance,
                "tolerance {tolerance}"
            );
        }
    }

    /// The scatter of least-squares points whose data share one baseline
    /// error `δ ~ N(0, Σ_b/n_b)` (no other noise) against
    /// [`baseline_covariance`]: `(‖S - C‖_F / ‖C‖_F, C)`. `C` has rank 2
    /// (nothing moves the point along `Σf`), so it is compared as a matrix,
    /// not through a NEES; over 1000 draws the sample covariance's relative
    /// error is about √(2/1000) = 4.5 % per direction.
    fn baseline_scatter(estimator_noise: &NoiseModel, baseline_noise: &NoiseModel, seed: u64) -> (f64, Matrix3<f64>) {
        let truth = Point3::new(0.02, 0.03, 0.14);
        let exact = exact_wrenches(&truth, &cone(10, 30.0));
        let config = LsqConfig {
            bias_correction: false,
            ..LsqConfig::new(*estimator_noise)
        };
        let reference = solve(&WrenchMoments::from_wrenches(&exact), &config).unwrap();
        let force_sum: Vector3<f64> = exact.iter().map(|w| w.force).sum();
        let baseline_samples = 40.0;
        let covariance = baseline_covariance(
            &truth,
            &reference.covariance().unwrap(),
            &force_sum,
            estimator_noise,
            baseline_noise,
            baseline_samples,
        )
        .unwrap();
        let sampler = NoiseSampler::new(&baseline_noise.scaled(1.0 / baseline_samples));
        let mut rng = Rng::new(seed);
        let trials = 1000;
        let mut scatter = Matrix3::zeros();
        for _ in 0..trials {
            let delta = sampler.add(&mut rng, &Wrench::default());
            let shifted: Vec<Wrench> = exact
                .iter()
                .map(|w| Wrench::new(w.force - delta.force, w.torque - delta.torque))
                .collect();
            let e = solve(&WrenchMoments::from_wrenches(&shifted), &config)
                .unwrap()
                .point()
                .unwrap()
                - truth;
            scatter += e * e.transpose();
        }
        let scatter = scatter / trials as f64;
        ((scatter - covariance).norm() / covariance.norm(), covariance)
    }

    #[test]
    fn the_baseline_covariance_describes_a_shared_baseline_error() {
        let estimator = noise();
        let (same, c_same) = baseline_scatter(&estimator, &estimator, 3);
        assert!(same < 0.15, "same noise: relative error {same}");
        // A baseline noisier than the samples and shaped differently.
        let baseline = NoiseModel::per_axis(Vector3::new(0.3, 0.05, 0.1), Vector3::new(0.002, 0.02, 0.01)).unwrap();
        let (separate, c_separate) = baseline_scatter(&estimator, &baseline, 4);
        assert!(separate < 0.15, "separate noise: relative error {separate}");
        assert!(
            (c_separate - c_same).norm() > 0.5 * c_same.norm(),
            "the baseline's own noise matters"
        );
    }

    #[test]
    fn no_baseline_covariance_without_baseline_samples_or_weight() {
        let (p, c, f) = (
            Point3::new(0.0, 0.0, 0.1),
            Matrix3::identity() * 1e-4,
            Vector3::new(0.0, 0.0, -50.0),
        );
        let n = noise();
        assert!(baseline_covariance(&p, &c, &f, &n, &n, 10.0).is_some());
        for samples in [0.0, -3.0, f64::NAN, f64::INFINITY] {
            assert!(baseline_covariance(&p, &c, &f, &n, &n, samples).is_none(), "{samples}");
        }
        assert!(baseline_covariance_weighted(&Matrix3::zeros(), &c, &f, 10.0).is_none());
        let w = symmetric_inverse(&residual_covariance(&n, &p.coords)).unwrap();
        assert!(baseline_covariance_weighted(&w, &c, &f, 10.0).is_some());
        for samples in [0.0, -3.0, f64::NAN, f64::INFINITY] {
            assert!(baseline_covariance_weighted(&w, &c, &f, samples).is_none(), "{samples}");
        }
    }

    #[test]
    fn at_the_truth_the_covariance_is_the_cramer_rao_bound() {
        // Noise-free forces: GLS lands on the truth and weighs with Σr(truth)⁻¹,
        // so its H⁻¹ is the inverse of the information matrix there.
        let truth = Point3::new(0.02, -0.03, 0.11);
        let forces = cone(12, 40.0);
        let noise = noise();
        let config = LsqConfig {
            bias_correction: false,
            ..LsqConfig::new(noise)
        };
        let e = solve(&WrenchMoments::from_wrenches(&exact_wrenches(&truth, &forces)), &config).unwrap();
        let bound = cramer_rao_bound(&forces, &truth, &noise).unwrap().unwrap();
        assert!((e.covariance().unwrap() - bound).norm() <= 1e-9 * bound.norm());
        let information = information_matrix(&forces, &truth, &noise).unwrap();
        assert!((information * bound - Matrix3::identity()).norm() < 1e-9);
        // One direction of force: no bound; a non-finite force is an error.
        let parallel = [forces[0], 2.0 * forces[0], -forces[0]];
        assert!(cramer_rao_bound(&parallel, &truth, &noise).unwrap().is_none());
        let nan = [forces[0], Vector3::new(f64::NAN, 0.0, 1.0)];
        assert!(matches!(
            cramer_rao_bound(&nan, &truth, &noise),
            Err(CoreError::NonFinite { .. })
        ));
    }

    #[test]
    fn no_force_gives_no_spread_and_no_point() {
        // Samples of zero force (a sensor at rest after taring): no
        // direction at all, so a spread of 0 (not NaN) and only a line.
        let config = LsqConfig {
            bias_correction: false,
            ..LsqConfig::new(noise())
        };
        let ws = vec![Wrench::new(Vector3::zeros(), Vector3::new(0.0, 0.0, 0.001)); 5];
        let e = estimate(&ws, &config).unwrap();
        assert_eq!(e.diagnostics.spread_deg, 0.0);
        assert_eq!(e.diagnostics.mean_pitch_m, 0.0);
        assert!(!e.observable() && e.point().is_none());
    }

    /// The least-squares estimate written out sample by sample with
    /// nalgebra's general routines (a compact form of
    /// `tests/core_suite/lsq_reference.rs`, here so that the unit tests alone check the
    /// closed-form algebra): `(point, covariance, spread_deg, chi_square,
    /// residual_rms_n_m, mean_pitch_m, weakest_std_m)`.
    #[allow(clippy::type_complexity)]
    fn by_hand(samples: &[(Wrench, f64)], config: &LsqConfig) -> (Point3<f64>, Matrix3<f64>, f64, f64, f64, f64, f64) {
        let noise = &config.noise;
        let n_w: f64 = samples.iter().map(|(_, w)| w).sum();
        let eiv = if config.bias_correction { n_w } else { 0.0 };
        let (sf, sfm) = (noise.force_covariance(), noise.cross_covariance());
        let basis = [skew(&Vector3::x()), skew(&Vector3::y()), skew(&Vector3::z())];
        let system = |weight: &Matrix3<f64>| {
            let mut h = Matrix3::zeros();
            let mut g = Vector3::zeros();
            for (w, omega) in samples {
                h += *omega * skew(&w.force).transpose() * weight * skew(&w.force);
                g += *omega * skew(&w.force).transpose() * weight * w.torque;
            }
            for c in 0..3 {
                for d in 0..3 {
                    h -= eiv * sf[(c, d)] * basis[c].transpose() * weight * basis[d];
                }
                g -= eiv * basis[c].transpose() * weight * sfm.row(c).transpose();
            }
            (h, g)
        };
        let (geometric, _) = system(&Matrix3::identity());
        let geo = SymmetricEigen::new(geometric);
        let ratio = (geo.eigenvalues.min() / geo.eigenvalues.max()).clamp(0.0, 1.0);
        let spread_deg = 2.0 * ratio.sqrt().asin().to_degrees();
        let (h, g) = system(&Matrix3::identity());
        let mut point = Point3::from(-(h.try_inverse().unwrap() * g));
        let mut h_final = h;
        for _ in 0..config.gls_iterations {
            let (h, g) = system(&noise.residual_covariance(&point).try_inverse().unwrap());
            point = Point3::from(-(h.try_inverse().unwrap() * g));
            h_final = h;
        }
        let weight = noise.residual_covariance(&point).try_inverse().unwrap();
        let (mut chi_square, mut rss, mut fm, mut ff) = (0.0, 0.0, 0.0, 0.0);
        for (w, omega) in samples {
            let r = w.torque_residual(&point);
            chi_square += omega * r.dot(&(weight * r));
            rss += omega * r.norm_squared();
            fm += omega * w.force.dot(&w.torque);
            ff += omega * w.force.norm_squared();
        }
        let covariance = h_final.try_inverse().unwrap();
        let weakest_std_m = SymmetricEigen::new(h_final).eigenvalues.min().sqrt().recip();
        (
            point,
            covariance,
            spread_deg,
            chi_square,
            (rss / n_w).sqrt(),
            fm / ff,
            weakest_std_m,
        )
    }

    #[test]
    fn the_closed_form_matches_the_estimate_written_out_by_hand() {
        // Correlated force and torque noise, weighted samples, every
        // combination of bias correction and GLS passes, forces and noise
        // scaled together from 0.01 to 100 (the normal matrix of W = I
        // from about 0.1 to 1e7).
        let l = Matrix6::from_fn(|i, j| match (i, j) {
            _ if j > i => 0.0,
            _ if i == j => [0.05, 0.04, 0.06, 0.002, 0.003, 0.0015][i],
            _ => 0.0003 * ((i * 7 + j * 3) % 5) as f64 - 0.0006,
        });
        let mut rng = Rng::new(31);
        let truth = Point3::new(-0.03, 0.02, 0.16);
        for (k, (bias_correction, gls_iterations, scale)) in [
            (true, 3, 1.0),
            (false, 3, 1.0),
            (true, 0, 1.0),
            (false, 1, 1.0),
            (true, 0, 0.01),
            (false, 0, 100.0),
            (true, 2, 0.01),
            (true, 1, 100.0),
        ]
        .into_iter()
        .enumerate()
        {
            let noise = NoiseModel::from_covariance(l * l.transpose() * (scale * scale)).unwrap();
            let sampler = NoiseSampler::new(&noise);
            let forces: Vec<Vector3<f64>> = cone(25 + 5 * (k % 4), 20.0 + 10.0 * (k % 4) as f64)
                .iter()
                .map(|f| f * scale)
                .collect();
            let ws = sampler.add_all(&mut rng, &exact_wrenches(&truth, &forces));
            let samples: Vec<(Wrench, f64)> = ws.iter().map(|w| (*w, 0.5 + rng.uniform())).collect();
            let mut moments = WrenchMoments::new();
            for (w, omega) in &samples {
                moments.push_weighted(w, *omega);
            }
            // (Without GLS passes `H⁻¹` is in the units of W = I: no sd limit.)
            let config = LsqConfig {
                bias_correction,
                gls_iterations,
                observability: Observability {
                    min_spread_deg: 1.0,
                    max_std_m: f64::INFINITY,
                },
                ..LsqConfig::new(noise)
            };
            let e = solve(&moments, &config).unwrap();
            let (point, covariance, spread_deg, chi_square, rms, pitch, weakest) = by_hand(&samples, &config);
            let case = format!("bias correction {bias_correction}, {gls_iterations} GLS passes, scale {scale}");
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-300);
            assert!(
                (e.point().unwrap() - point).norm() <= 1e-9 * point.coords.norm(),
                "{case}: point"
            );
            assert!(
                (e.covariance().unwrap() - covariance).norm() <= 1e-8 * covariance.norm(),
                "{case}"
            );
            let d = &e.diagnostics;
            assert!(
                close(d.spread_deg, spread_deg),
                "{case}: spread {} vs {spread_deg}",
                d.spread_deg
            );
            assert!(
                close(d.chi_square, chi_square),
                "{case}: chi-square {} vs {chi_square}",
                d.chi_square
            );
            assert!(close(d.residual_rms_n_m, rms), "{case}: rms");
            assert!(close(d.mean_pitch_m, pitch), "{case}: pitch");
            assert!(close(d.weakest_std_m, weakest), "{case}: weakest sd");
            assert!(close(d.min_information, weakest.powi(-2)), "{case}: information");
            let n_w: f64 = samples.iter().map(|(_, w)| w).sum();
            assert!(close(d.dof, 3.0 * n_w - 3.0) && d.samples == samples.len(), "{case}");
            let weakest_direction = SymmetricEigen::new(covariance.try_inverse().unwrap());
            let i_min = weakest_direction.eigenvalues.imin();
            assert!(
                d.weakest_direction
                    .dot(&weakest_direction.eigenvectors.column(i_min))
                    .abs()
                    > 1.0 - 1e-9
            );
            // The line: through the point, along the mean force.
            assert!(e.line.distance_to(&point) <= 1e-9 * point.coords.norm());
            assert!(e.line.direction.dot(&moments.force_sum()) > 0.0);
            assert!(e.line.point.coords.dot(&e.line.direction).abs() < 1e-12);
        }
    }

    #[test]
    fn an_indefinite_normal_matrix_gives_no_point() {
        // Noise only (a sensor at rest): the bias correction removes about
        // all of Σ f fᵀ, so the corrected normal matrix of W = I is
        // indefinite about as often as not, with one or two negative
        // eigenvalues. With no spread threshold the solve itself must then
        // refuse a point (H is not positive definite), whatever the signs
        // of its invariants.
        let noise = noise();
        let sampler = NoiseSampler::new(&noise);
        let config = LsqConfig {
            gls_iterations: 0,
            observability: Observability {
                min_spread_deg: 0.0,
                max_std_m: f64::INFINITY,
            },
            ..LsqConfig::new(noise)
        };
        let mut rng = Rng::new(37);
        let mut seen = [0usize; 3];
        for _ in 0..400 {
            let ws = sampler.add_all(&mut rng, &vec![Wrench::default(); 20]);
            let moments = WrenchMoments::from_wrenches(&ws);
            let n = moments.weight_sum();
            let a = moments.force_force() - n * noise.force_covariance();
            let h = a.trace() * Matrix3::identity() - a;
            let negative = SymmetricEigen::new(h).eigenvalues.iter().filter(|l| **l <= 0.0).count();
            seen[negative.min(2)] += 1;
            let e = solve(&moments, &config).unwrap();
            if negative > 0 {
                assert!(
                    e.point().is_none() && e.covariance().is_none(),
                    "{negative} eigenvalues <= 0"
                );
            }
        }
        assert!(seen[1] > 0 && seen[2] > 0, "both kinds of indefinite matrix: {seen:?}");
    }

    #[test]
    fn the_solve_refuses_every_normal_matrix_that_is_not_positive_definite() {
        // Two negative eigenvalues and one positive: `det H > 0`, and either
        // the sum of the principal minors is positive (`-1, -1, 0.1`: only
        // the trace is negative) or the trace is (`-1, -1, 3`: only the sum
        // of the minors is negative). Each invariant alone must refuse the
        // fast inverse, on the diagonal in every order and rotated, and the
        // eigen path then refuses the point. A definite matrix of the same
        // sizes is solved, `H p = -g`.
        let rotation = nalgebra::Rotation3::from_scaled_axis(Vector3::new(0.3, -0.5, 0.7));
        let g = Vector3::new(0.2, -0.1, 0.4);
        for values in [
            [-1.0, -1.0, 0.1],
            [-1.0, -1.0, 3.0],
            [-0.5, -2.0, 0.2],
            [-0.5, -2.0, 4.0],
        ] {
            for shift in 0..3 {
                let d = Vector3::new(values[shift], values[(shift + 1) % 3], values[(shift + 2) % 3]);
                for h in [
                    Matrix3::from_diagonal(&d),
                    rotation * Matrix3::from_diagonal(&d) * rotation.transpose(),
                ] {
                    let mut system = NormalSystem { h, g, eigen: None };
                    assert!(system.certain_inverse().is_none(), "{h}");
                    assert!(system.solve_full().is_none(), "{h}");
                    let d = d.map(f64::abs);
                    let definite = rotation * Matrix3::from_diagonal(&d) * rotation.transpose();
                    let mut system = NormalSystem {
                        h: definite,
                        g,
                        eigen: None,
                    };
                    let p = system.solve_full().unwrap();
                    assert!((definite * p + g).norm() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn a_badly_conditioned_but_definite_system_is_still_solved() {
        // Noise-free forces within θ ≈ 1e-7 rad of each other: λmin/λmax of
        // H is a few 1e-14, above the solver's 1e-14 floor, so the point is
        // solved (to cond(H)·ε·|p| ≈ 1e-3 m); no spread threshold. Closer
        // forces (ratio below 1e-15) give none.
        let truth = Point3::new(0.03, -0.02, 0.15);
        let config = LsqConfig {
            bias_correction: false,
            gls_iterations: 0,
            observability: Observability {
                min_spread_deg: 0.0,
                max_std_m: f64::INFINITY,
            },
            ..LsqConfig::new(noise())
        };
        let (mut solved, mut singular) = (0, 0);
        for k in 0..110 {
            let theta = 1e-10 * 1.1f64.powi(k);
            let forces = [
                Vector3::new(0.0, 0.0, -5.0),
                Vector3::new(theta.sin(), 0.0, -theta.cos()) * 5.0,
                Vector3::new(0.0, theta.sin(), -theta.cos()) * 6.0,
            ];
            let h: Matrix3<f64> = forces.iter().map(|f| skew(f).transpose() * skew(f)).sum();
            let eigen = SymmetricEigen::new(h);
            let ratio = eigen.eigenvalues.min() / eigen.eigenvalues.max();
            if ratio < 1e-15 {
                // Below the floor (numerically singular): no point.
                let e = solve(&WrenchMoments::from_wrenches(&exact_wrenches(&truth, &forces)), &config).unwrap();
                assert!(e.point().is_none(), "θ {theta}: ratio {ratio}");
                singular += 1;
            }
            if !(2e-14..5e-14).contains(&ratio) {
                continue;
            }
            let e = solve(&WrenchMoments::from_wrenches(&exact_wrenches(&truth, &forces)), &config).unwrap();
            let point = e.point().unwrap_or_else(|| panic!("θ {theta}: ratio {ratio}"));
            assert!((point - truth).norm() < 0.02, "θ {theta}: {point}");
            // Its covariance (W = I units) is H⁻¹: eigenvalues 1/λ(H), to the
            // relative accuracy cond(H)·ε ≈ 1e-2 of the weakest.
            let covariance = SymmetricEigen::new(e.covariance().unwrap()).eigenvalues;
            let mut expected: Vec<f64> = eigen.eigenvalues.iter().map(|l| 1.0 / l).collect();
            let mut got: Vec<f64> = covariance.iter().copied().collect();
            expected.sort_by(f64::total_cmp);
            got.sort_by(f64::total_cmp);
            for (g, x) in got.iter().zip(&expected) {
                assert!((g - x).abs() <= 0.05 * x, "θ {theta}: {got:?} vs {expected:?}");
            }
            solved += 1;
        }
        assert!(solved > 0 && singular > 0, "{solved} solved, {singular} singular");
    }

    #[test]
    fn parallel_forces_along_any_axis_give_the_line_through_the_contact() {
        // Not observable, so only the line: it must pass through the
        // contact whichever axis the forces follow (noise-free data: no
        // bias correction).
        let truth = Point3::new(0.03, -0.02, 0.15);
        let config = LsqConfig {
            bias_correction: false,
            ..LsqConfig::new(noise())
        };
        for axis in [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            Vector3::new(1.0, 1.0, -1.0).normalize(),
        ] {
            let forces = [axis * 3.0, axis * 5.0, axis * -2.0, axis * 8.0];
            let e = solve(&WrenchMoments::from_wrenches(&exact_wrenches(&truth, &forces)), &config).unwrap();
            assert!(e.point().is_none());
            assert!(e.line.distance_to(&truth) < 1e-6, "axis {axis}: {:?}", e.line);
            assert!(e.line.direction.cross(&axis).norm() < 1e-9);
        }
    }
}
