//! The source method, reproduced faithfully as a named baseline: projected-line
//! intersection of two lines of action on the coordinate plane chosen by the
//! source's criterion, then a minimum-error search over candidates from
//! sequential pairs of samples.
//!
//! # Lines of action and their projections
//! A point contact at `p` gives `m = p × f`, i.e.
//!
//! ```text
//! Mx = y Fz - z Fy,   My = z Fx - x Fz,   Mz = x Fy - y Fx.
//! ```
//!
//! The point of the line with `x = 0` is `(0, -Mz/Fx, My/Fx)`, so the line is
//! `x/Fx = (y + Mz/Fx)/Fy = (z - My/Fx)/Fz`. **The source prints
//! `(z + My/Fx)/Fz`: a sign slip in the z term** (substitute any point of a
//! true line to see it fail; tested in this module).
//!
//! Eliminating one coordinate between two of the equations above gives the
//! source's projected lines, which *are* consistent with `m = p × f`:
//!
//! ```text
//! XOY: Fy Fz x - Fx Fz y = -Fx Mx - Fy My     (= Fz Mz when f·m = 0)
//! XOZ: Fy Fz x - Fx Fy z =  Fx Mx + Fz Mz
//! YOZ: Fx Fz y - Fx Fy z = -Fy My - Fz Mz
//! ```
//!
//! They are, however, multiplied by `Fz` (resp. `Fy`, `Fx`) and so collapse
//! to `0 = 0` when that component vanishes, and with noise (pitch
//! `h = f·m/|f|² ≠ 0`) each uses only two of the three torque equations.
//! This module therefore projects the least-squares line of action itself,
//! `a + s u` with `a = f × m/|f|²`, `u = f/|f|` ([`LineOfAction`]): for a
//! pure point contact its projections are exactly the source's lines (the
//! source's equation divided by `Fz`, etc.), and the 2-D intersection then
//! lies exactly on the projection of each 3-D line, so the lift below is exact.
//!
//! # Plane choice (the source's criterion)
//! ```text
//! θ_XOY = |Fy1/Fx1 - Fy2/Fx2|,  θ_XOZ = |Fz1/Fx1 - Fz2/Fx2|,  θ_YOZ = |Fy1/Fz1 - Fy2/Fz2|
//! ```
//! is a difference of the slopes of the projected lines (not an angle). It is
//! computed as `|n1 d2 - n2 d1| / |d1 d2|` on the unit forces (the same value,
//! without overflow). Reading for zero denominators: if the 2-D cross product
//! `n1 d2 - n2 d1` is zero (projections parallel, or a line orthogonal to the
//! plane) θ = 0; otherwise a zero denominator (one projected line has
//! infinite slope) gives θ = +∞, the meaningful limit. Ties go to the first
//! plane in the order XOY, XOZ, YOZ.
//!
//! # Lift and midpoint
//! On the chosen plane (coordinates `(i, j)`), with projected points `a₁, a₂`
//! and directions `d₁, d₂`, the 2-D intersection is `a₁ + s₁ d₁ = a₂ + s₂ d₂`,
//! `s₁ = (a₂-a₁) × d₂ / (d₁ × d₂)`, `s₂ = (a₂-a₁) × d₁ / (d₁ × d₂)`. The same
//! parameters on the 3-D lines give `P₁ = a₁ + s₁ u₁` and `P₂ = a₂ + s₂ u₂`
//! (the points whose projections are the 2-D intersection); the candidate is
//! `(P₁ + P₂)/2`. For intersecting lines this is the exact intersection, on
//! any plane where θ > 0.
//!
//! # Minimum-error search (how it is read here)
//! * **Sequential pairs**: samples `(i, i + stride)` for `i = 0 … N-1-stride`
//!   ([`PaperConfig::pair_stride`], default 1: literally consecutive samples).
//! * **Score** of a candidate `P`: the source's residual `δ = P × F - M`
//!   evaluated over *all* the collision's samples, reduced to its RMS
//!   `√(Σᵢ |P × Fᵢ - Mᵢ|² / N)`, computed naively per sample as the source does
//!   (O(N) per candidate, O(N²/stride) overall: this is deliberate, it is the
//!   cost the benchmarks compare with the O(N) least squares).
//!   [`PaperScore::OwnPair`] is the other possible reading (the residual of
//!   the pair's own two samples).
//! * The candidate with the least score wins.
//!
//! # Uncertainty and observability
//! The score of a candidate `P` is (up to a constant) the least-squares cost
//! at `P`, so the search returns the pair intersection nearest to the
//! least-squares optimum `p̂` in the metric of that cost: its error is the
//! least-squares error plus the known offset `d = P - p̂`. Its covariance is
//! reported as `H⁻¹ + d dᵀ`, with `H⁻¹` the least-squares covariance
//! ([`crate::lsq`]), conservative along `d`. The first-order covariance of
//! the winning pair alone, `J₁ Σ J₁ᵀ + J₂ Σ J₂ᵀ` ([`pair_covariance`]),
//! ignores that the search keeps the best of many noisy candidates and
//! overstates the error by orders of magnitude when consecutive samples are
//! paired at a high rate; it stays available for single pairs. The point is
//! reported exactly when the least-squares estimate of the same data is
//! observable ([`lsq::Observability`]); otherwise only the line.
//!
//! # References
//! * The source: a self-constrained collision position detection method for
//!   robot end-effectors with a six-axis force/torque sensor (projection of
//!   lines of action and minimum-error search).
//! * J. K. Salisbury, "Interpretation of contact geometries from force
//!   measurements", 1984 (lines of action from wrenches).

use nalgebra::{Matrix3, Matrix3x6, Point3, Vector3};

use crate::error::{CoreError, Result};
use crate::estimate::{Estimate, PointFix};
use crate::line::{LineOfAction, MIN_FORCE_N};
use crate::lsq;
use crate::moments::WrenchMoments;
use crate::noise::{NoiseModel, residual_map};
use crate::wrench::Wrench;

/// A coordinate plane onto which the source projects the lines of action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ProjectionPlane {
    /// The x–y plane (z eliminated); criterion `|Fy1/Fx1 - Fy2/Fx2|`.
    Xoy,
    /// The x–z plane (y eliminated); criterion `|Fz1/Fx1 - Fz2/Fx2|`.
    Xoz,
    /// The y–z plane (x eliminated); criterion `|Fy1/Fz1 - Fy2/Fz2|`.
    Yoz,
}

impl ProjectionPlane {
    /// The three planes in the source's order (also the tie-break order).
    pub const ALL: [ProjectionPlane; 3] = [ProjectionPlane::Xoy, ProjectionPlane::Xoz, ProjectionPlane::Yoz];

    /// `(denominator axis, numerator axis)` of the criterion's slopes; also
    /// the plane's 2-D coordinates.
    const fn axes(self) -> (usize, usize) {
        match self {
            ProjectionPlane::Xoy => (0, 1),
            ProjectionPlane::Xoz => (0, 2),
            ProjectionPlane::Yoz => (2, 1),
        }
    }

    /// The source's criterion `θ` for forces `first` and `second` on this
    /// plane: the absolute difference of the projected slopes (see the module
    /// docs for the reading of zero denominators). Never NaN for finite input.
    pub fn criterion(self, first: &Vector3<f64>, second: &Vector3<f64>) -> f64 {
        let (Some(u1), Some(u2)) = (unit(first), unit(second)) else {
            return 0.0;
        };
        let (d, n) = self.axes();
        let cross = (u1[n] * u2[d] - u2[n] * u1[d]).abs();
        let denominator = (u1[d] * u2[d]).abs();
        if cross == 0.0 {
            0.0
        } else if denominator == 0.0 {
            f64::INFINITY
        } else {
            cross / denominator
        }
    }
}

fn unit(v: &Vector3<f64>) -> Option<Vector3<f64>> {
    let n = v.norm();
    (n.is_finite() && n > 0.0).then(|| v / n)
}

/// The source's intersection of two lines of action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairIntersection {
    /// The candidate contact point (m): the midpoint of `on_first` and `on_second`.
    pub point: Point3<f64>,
    /// `P₁`: the point of the first line whose projection is the 2-D intersection (m).
    pub on_first: Point3<f64>,
    /// `P₂`: the point of the second line whose projection is the 2-D intersection (m).
    pub on_second: Point3<f64>,
    /// The plane that was used.
    pub plane: ProjectionPlane,
    /// The criterion value θ of the chosen plane (the largest of the three; may be +∞).
    pub theta: f64,
}

/// Intersects the lines of action of two wrenches the source's way: on the
/// projection plane with the largest criterion θ, lifted back to both lines,
/// midpoint.
///
/// Returns `Ok(None)` when the pair is degenerate: a force below
/// [`MIN_FORCE_N`], parallel forces (θ = 0 on every plane), or an
/// intersection that overflows.
///
/// # Errors
/// [`CoreError::NonFinite`] when a wrench has a NaN or infinite component.
pub fn intersect_pair(first: &Wrench, second: &Wrench) -> Result<Option<PairIntersection>> {
    first.check_finite()?;
    second.check_finite()?;
    let mut plane = ProjectionPlane::Xoy;
    let mut theta = 0.0;
    for candidate in ProjectionPlane::ALL {
        let t = candidate.criterion(&first.force, &second.force);
        if t > theta {
            theta = t;
            plane = candidate;
        }
    }
    if theta <= 0.0 {
        return Ok(None);
    }
    Ok(
        intersect_on_plane(first, second, plane).map(|(on_first, on_second)| PairIntersection {
            point: Point3::from(0.5 * (on_first.coords + on_second.coords)),
            on_first,
            on_second,
            plane,
            theta,
        }),
    )
}

/// `(P₁, P₂)` on a given plane, `None` when degenerate or not finite.
fn intersect_on_plane(first: &Wrench, second: &Wrench, plane: ProjectionPlane) -> Option<(Point3<f64>, Point3<f64>)> {
    let l1 = line_of(first)?;
    let l2 = line_of(second)?;
    let (i, j) = plane.axes();
    let cross2 = |a: (f64, f64), b: (f64, f64)| a.0 * b.1 - a.1 * b.0;
    let d1 = (l1.direction[i], l1.direction[j]);
    let d2 = (l2.direction[i], l2.direction[j]);
    let w = (l2.point[i] - l1.point[i], l2.point[j] - l1.point[j]);
    let det = cross2(d1, d2);
    if det == 0.0 {
        return None;
    }
    let s1 = cross2(w, d2) / det;
    let s2 = cross2(w, d1) / det;
    let on_first = l1.at(s1);
    let on_second = l2.at(s2);
    (on_first.iter().chain(on_second.iter()).all(|x| x.is_finite())).then_some((on_first, on_second))
}

fn line_of(w: &Wrench) -> Option<LineOfAction> {
    LineOfAction::from_wrench(w).ok()
}

/// Which samples score a candidate (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PaperScore {
    /// RMS of `|P × Fᵢ - Mᵢ|` over all the collision's samples (default).
    #[default]
    AllSamples,
    /// RMS of `|P × F - M|` over the two samples of the candidate's own pair.
    OwnPair,
}

/// Settings of the source method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperConfig {
    /// Candidates come from the pairs `(i, i + pair_stride)`; ≥ 1. The
    /// literal reading of "sequential pairs" is 1.
    pub pair_stride: usize,
    /// Noise of one sample: used for the covariance and the diagnostics only
    /// (the source's search does not weight).
    pub noise: NoiseModel,
    /// When a point is reported (the same rule as [`crate::lsq`]).
    pub observability: lsq::Observability,
    /// Which samples score a candidate.
    pub score: PaperScore,
    /// Errors-in-variables correction of the least-squares reference that
    /// gives the diagnostics and the covariance (see [`crate::lsq`]).
    pub bias_correction: bool,
}

impl PaperConfig {
    /// The literal reading: stride 1, score over all samples, default observability.
    pub fn new(noise: NoiseModel) -> Self {
        Self {
            pair_stride: 1,
            noise,
            observability: lsq::Observability::default(),
            score: PaperScore::AllSamples,
            bias_correction: true,
        }
    }

    /// The same settings with another pair stride, validated.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] for a stride of 0.
    pub fn with_pair_stride(mut self, pair_stride: usize) -> Result<Self> {
        self.pair_stride = pair_stride;
        self.validate()?;
        Ok(self)
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] for a zero stride or invalid observability thresholds.
    pub fn validate(&self) -> Result<()> {
        if self.pair_stride == 0 {
            return Err(CoreError::InvalidConfig {
                name: "pair_stride",
                value: "0".into(),
                reason: "pairs are (i, i + stride): the stride must be >= 1",
            });
        }
        self.lsq_config().validate()
    }

    fn lsq_config(&self) -> lsq::LsqConfig {
        lsq::LsqConfig {
            observability: self.observability,
            bias_correction: self.bias_correction,
            ..lsq::LsqConfig::new(self.noise)
        }
    }
}

/// The winning candidate of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperCandidate {
    /// Index of the pair's first sample.
    pub first_index: usize,
    /// Index of the pair's second sample.
    pub second_index: usize,
    /// The pair's intersection.
    pub intersection: PairIntersection,
    /// Its score: RMS torque residual (N·m).
    pub score_n_m: f64,
}

/// The source's minimum-error search: the best candidate over the sequential
/// pairs, or `None` when every pair is degenerate. O(N²/stride) with the
/// default score.
///
/// # Errors
/// Non-finite wrenches, a zero stride.
pub fn search(wrenches: &[Wrench], config: &PaperConfig) -> Result<Option<PaperCandidate>> {
    config.validate()?;
    for w in wrenches {
        w.check_finite()?;
    }
    let stride = config.pair_stride;
    let mut best: Option<PaperCandidate> = None;
    for i in 0..wrenches.len().saturating_sub(stride) {
        let (a, b) = (&wrenches[i], &wrenches[i + stride]);
        let Some(intersection) = intersect_pair(a, b)? else {
            continue;
        };
        let score_n_m = match config.score {
            PaperScore::AllSamples => rms_residual(wrenches, &intersection.point),
            PaperScore::OwnPair => rms_residual(&[*a, *b], &intersection.point),
        };
        if !score_n_m.is_finite() {
            continue;
        }
        if best.is_none_or(|c| score_n_m < c.score_n_m) {
            best = Some(PaperCandidate {
                first_index: i,
                second_index: i + stride,
                intersection,
                score_n_m,
            });
        }
    }
    Ok(best)
}

/// The source's score, naively per sample: `√(Σ |P × Fᵢ - Mᵢ|² / N)` (N·m).
fn rms_residual(wrenches: &[Wrench], point: &Point3<f64>) -> f64 {
    let mut sum = 0.0;
    for w in wrenches {
        let f = &w.force;
        let m = &w.torque;
        let delta = Vector3::new(
            f.z * point.y - f.y * point.z - m.x,
            f.x * point.z - f.z * point.x - m.y,
            f.y * point.x - f.x * point.y - m.z,
        );
        sum += delta.norm_squared();
    }
    (sum / wrenches.len().max(1) as f64).sqrt()
}

/// The source method's estimate: [`search`], then the covariance of the
/// winning pair's intersection and the observability rule of [`crate::lsq`].
///
/// When the point is not observable (or no pair intersects) the estimate has
/// no point and gives the least-squares line.
///
/// # Errors
/// Non-finite wrenches, fewer than 2 samples, invalid settings.
pub fn estimate(wrenches: &[Wrench], config: &PaperConfig) -> Result<Estimate> {
    config.validate()?;
    for w in wrenches {
        w.check_finite()?;
    }
    let moments = WrenchMoments::from_wrenches(wrenches);
    let reference = lsq::solve(&moments, &config.lsq_config())?;
    let best = search(wrenches, config)?;
    let mut estimate = Estimate { fix: None, ..reference };
    let spread_ok = reference.diagnostics.spread_deg >= config.observability.min_spread_deg;
    let Some(best) = best else {
        return Ok(estimate);
    };
    let point = best.intersection.point;
    // Observability is a property of the data, judged as for least squares.
    let Some(reference_fix) = reference.fix else {
        return Ok(estimate);
    };
    if !spread_ok {
        return Ok(estimate);
    }
    // The searched candidate is the least-squares optimum plus a known
    // offset `d` (the search only visits pair intersections): its error is
    // `e_lsq + d`, so its covariance is taken as `H⁻¹ + d dᵀ` (conservative
    // along `d`). The covariance of the winning pair alone
    // ([`pair_covariance`]) ignores that the search picks the best of many
    // candidates and overstates the error by orders of magnitude at high
    // sample rates.
    let offset = point - reference_fix.point;
    let covariance = reference_fix.covariance + offset * offset.transpose();
    let d = &mut estimate.diagnostics;
    // Residual figures at the source's point.
    let s = moments.second_moment();
    let b = residual_map(&point);
    let bsb = b * s * b.transpose();
    let n_w = moments.weight_sum();
    d.residual_rms_n_m = (bsb.trace().max(0.0) / n_w).sqrt();
    d.chi_square = config
        .noise
        .residual_covariance(&point)
        .try_inverse()
        .map_or(f64::NAN, |w| (w * bsb).trace());
    let u = estimate.line.direction;
    estimate.line.point = point - u * point.coords.dot(&u);
    estimate.fix = Some(PointFix { point, covariance });
    Ok(estimate)
}

/// First-order covariance (m²) of the intersection of `first` and `second`
/// on `plane` under independent sample noise `noise`: `J₁ Σ J₁ᵀ + J₂ Σ J₂ᵀ`,
/// Jacobians by central differences. `None` when the intersection is
/// degenerate near these wrenches.
pub fn pair_covariance(
    first: &Wrench,
    second: &Wrench,
    plane: ProjectionPlane,
    noise: &NoiseModel,
) -> Option<Matrix3<f64>> {
    let midpoint = |a: &Wrench, b: &Wrench| intersect_on_plane(a, b, plane).map(|(p, q)| 0.5 * (p.coords + q.coords));
    midpoint(first, second)?;
    let mut covariance = Matrix3::zeros();
    for k in 0..2 {
        let base = if k == 0 { *first } else { *second };
        let f_n = base.force.norm();
        let steps = [1e-6 * f_n, 1e-6 * base.torque.norm().max(0.01 * f_n).max(MIN_FORCE_N)];
        let mut jacobian = Matrix3x6::zeros();
        for c in 0..6 {
            let h = steps[c / 3];
            let mut v = base.to_vector();
            v[c] += h;
            let plus = Wrench::from_vector(&v);
            v[c] -= 2.0 * h;
            let minus = Wrench::from_vector(&v);
            let (p_plus, p_minus) = if k == 0 {
                (midpoint(&plus, second)?, midpoint(&minus, second)?)
            } else {
                (midpoint(first, &plus)?, midpoint(first, &minus)?)
            };
            jacobian.set_column(c, &((p_plus - p_minus) / (2.0 * h)));
        }
        covariance += jacobian * noise.covariance() * jacobian.transpose();
    }
    let covariance = 0.5 * (covariance + covariance.transpose());
    covariance.iter().all(|x| x.is_finite()).then_some(covariance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{NoiseSampler, Rng, exact_wrenches, refused};
    use approx::assert_relative_eq;

    #[test]
    fn the_source_parametric_form_has_a_sign_slip_in_z() {
        let p = Vector3::<f64>::new(0.03, -0.02, 0.11);
        let f = Vector3::new(2.0, -1.0, 3.0);
        let m = p.cross(&f);
        // Corrected form: x/Fx = (y + Mz/Fx)/Fy = (z - My/Fx)/Fz.
        let t = p.x / f.x;
        assert_relative_eq!((p.y + m.z / f.x) / f.y, t, epsilon = 1e-12);
        assert_relative_eq!((p.z - m.y / f.x) / f.z, t, epsilon = 1e-12);
        // The printed form fails.
        assert!(((p.z + m.y / f.x) / f.z - t).abs() > 1e-3);
    }

    #[test]
    fn the_source_projected_lines_hold_for_a_point_contact() {
        let p = Point3::new(0.03, -0.02, 0.11);
        let f = Vector3::new(2.0, -1.0, 3.0);
        let m = p.coords.cross(&f);
        let (x, y, z) = (p.x, p.y, p.z);
        assert_relative_eq!(f.y * f.z * x - f.x * f.z * y, -f.x * m.x - f.y * m.y, epsilon = 1e-12);
        assert_relative_eq!(f.y * f.z * x - f.x * f.y * z, f.x * m.x + f.z * m.z, epsilon = 1e-12);
        assert_relative_eq!(f.x * f.z * y - f.x * f.y * z, -f.y * m.y - f.z * m.z, epsilon = 1e-12);
    }

    #[test]
    fn criterion_handles_zero_denominators() {
        let a = Vector3::new(0.0, 1.0, 1.0);
        let b = Vector3::new(1.0, 1.0, 0.5);
        assert_eq!(ProjectionPlane::Xoy.criterion(&a, &b), f64::INFINITY);
        let c = Vector3::new(0.0, 2.0, 1.0);
        // Both vertical in XOY and XOZ: parallel projections.
        assert_eq!(ProjectionPlane::Xoy.criterion(&a, &c), 0.0);
        assert_relative_eq!(ProjectionPlane::Yoz.criterion(&a, &c), 1.0, epsilon = 1e-15);
        assert_eq!(ProjectionPlane::Xoy.criterion(&Vector3::zeros(), &c), 0.0);
    }

    #[test]
    fn a_pair_meets_at_the_contact() {
        let p = Point3::new(0.01, 0.02, 0.2);
        let w1 = Wrench::from_point_force(&p, &Vector3::new(1.0, 0.2, -3.0));
        let w2 = Wrench::from_point_force(&p, &Vector3::new(-0.5, 1.0, -2.0));
        let hit = intersect_pair(&w1, &w2).unwrap().unwrap();
        assert_relative_eq!(hit.point, p, epsilon = 1e-12);
        assert_relative_eq!(hit.on_first, p, epsilon = 1e-12);
        let parallel = Wrench::from_point_force(&p, &Vector3::new(2.0, 0.4, -6.0));
        assert!(intersect_pair(&w1, &parallel).unwrap().is_none());
    }

    #[test]
    fn the_search_recovers_a_noise_free_contact() {
        let p = Point3::new(-0.02, 0.01, 0.18);
        let forces = [
            Vector3::new(0.0, 0.0, -5.0),
            Vector3::new(2.0, 0.5, -5.0),
            Vector3::new(0.3, 2.0, -4.0),
            Vector3::new(-1.0, -1.5, -6.0),
        ];
        let wrenches: Vec<Wrench> = forces.iter().map(|f| Wrench::from_point_force(&p, f)).collect();
        let config = PaperConfig::new(NoiseModel::isotropic(0.01, 0.001).unwrap());
        let estimate = estimate(&wrenches, &config).unwrap();
        assert!(estimate.observable());
        assert_relative_eq!(estimate.point().unwrap(), p, epsilon = 1e-12);
        assert!(estimate.covariance().unwrap().trace() > 0.0);
        assert_eq!(
            refused(PaperConfig::new(config.noise).with_pair_stride(0)),
            "pair_stride"
        );
    }

    #[test]
    fn the_pair_covariance_describes_the_scatter_of_noisy_pairs() {
        // One pair and no search: the first-order covariance of its
        // intersection must describe where the intersections of noisy copies
        // fall. Over 2000 draws the NEES has mean 3 (sd of the mean
        // √(6/2000) = 0.055; ±0.3 is 5 sd plus the small linearisation
        // error) and the scatter's trace is the predicted one (sd of the
        // ratio ≈ √(2/2000) = 3 %; ±12 %).
        let noise = NoiseModel::per_axis(Vector3::new(0.02, 0.03, 0.015), Vector3::new(0.002, 0.001, 0.003)).unwrap();
        let truth = Point3::new(0.02, -0.03, 0.12);
        let exact = exact_wrenches(&truth, &[Vector3::new(1.0, 2.0, -9.0), Vector3::new(-6.0, 1.0, -7.0)]);
        let plane = intersect_pair(&exact[0], &exact[1]).unwrap().unwrap().plane;
        let covariance = pair_covariance(&exact[0], &exact[1], plane, &noise).expect("a regular pair");
        assert_relative_eq!(covariance, covariance.transpose(), epsilon = 1e-18);
        let inverse = covariance.try_inverse().expect("positive definite");
        let sampler = NoiseSampler::new(&noise);
        let mut rng = Rng::new(41);
        let trials = 2000;
        let (mut nees, mut scatter) = (0.0, Matrix3::zeros());
        for _ in 0..trials {
            let ws = sampler.add_all(&mut rng, &exact);
            let (p, q) = intersect_on_plane(&ws[0], &ws[1], plane).unwrap();
            let e = Point3::from(0.5 * (p.coords + q.coords)) - truth;
            nees += e.dot(&(inverse * e));
            scatter += e * e.transpose();
        }
        let nees = nees / trials as f64;
        let ratio = scatter.trace() / trials as f64 / covariance.trace();
        assert!((nees - 3.0).abs() < 0.3, "NEES mean {nees}");
        assert!((ratio - 1.0).abs() < 0.12, "scatter / predicted trace {ratio}");
    }

    #[test]
    fn a_degenerate_pair_has_no_covariance() {
        let noise = NoiseModel::isotropic(0.02, 0.002).unwrap();
        let p = Point3::new(0.01, 0.02, 0.2);
        let f = Vector3::new(1.0, 0.2, -3.0);
        let parallel = exact_wrenches(&p, &[f, 2.0 * f]);
        for plane in ProjectionPlane::ALL {
            assert!(pair_covariance(&parallel[0], &parallel[1], plane, &noise).is_none());
        }
    }

    #[test]
    fn an_unobservable_point_is_not_reported_though_pairs_intersect() {
        // Forces within 0.4° of each other (spread below the 1° default) and
        // no noise: every pair intersects at the contact, but the data do not
        // fix the point, so only the line is reported.
        let noise = NoiseModel::isotropic(0.01, 0.001).unwrap();
        let p = Point3::new(0.02, -0.01, 0.15);
        let forces: Vec<Vector3<f64>> = (0..6)
            .map(|k| {
                let a = (0.2f64 * k as f64 / 5.0).to_radians();
                Vector3::new(a.sin(), 0.3 * a.sin(), -a.cos()) * 5.0
            })
            .collect();
        let ws = exact_wrenches(&p, &forces);
        let config = PaperConfig::new(noise);
        assert!(search(&ws, &config).unwrap().is_some(), "pairs intersect");
        let e = estimate(&ws, &config).unwrap();
        assert!(!e.observable());
        assert!(e.point().is_none() && e.covariance().is_none());
        assert!(e.line.distance_to(&p) < 1e-6, "the line is still reported");
        // Spread enough but the point's sd above max_std_m: not reported either.
        let wide: Vec<Vector3<f64>> = [0.0f64, 10.0, 20.0, 30.0]
            .iter()
            .map(|deg| Vector3::new(deg.to_radians().sin(), 0.0, -deg.to_radians().cos()) * 5.0)
            .collect();
        let ws = exact_wrenches(&p, &wide);
        let strict = PaperConfig {
            observability: lsq::Observability {
                min_spread_deg: 1.0,
                max_std_m: 1e-6,
            },
            ..config
        };
        assert!(estimate(&ws, &config).unwrap().point().is_some());
        let e = estimate(&ws, &strict).unwrap();
        assert!(!e.observable() && e.point().is_none() && e.covariance().is_none());
    }

    #[test]
    fn the_criterion_does_not_depend_on_the_force_scale() {
        // θ is a difference of slopes: the same for any magnitudes, also
        // where products of two components would overflow or underflow
        // (|f| up to 1e150 N, whose square still has a norm).
        let a = Vector3::new(1.0, 2.0, -3.0);
        let b = Vector3::new(-2.0, 0.5, -1.0);
        for plane in ProjectionPlane::ALL {
            let theta = plane.criterion(&a, &b);
            assert!(theta > 0.0 && theta.is_finite());
            for scale in [1e-100, 1e-3, 7.0, 1e100, 1e150] {
                assert_relative_eq!(plane.criterion(&(scale * a), &(scale * b)), theta, max_relative = 1e-14);
                assert_relative_eq!(plane.criterion(&a, &(scale * b)), theta, max_relative = 1e-14);
            }
        }
    }

    #[test]
    fn a_tie_of_criteria_goes_to_the_first_plane() {
        // f₁ = (1, 1, 1), f₂ = (1, -1, -1): θ_XOY = θ_XOZ = 2, θ_YOZ = 0.
        let p = Point3::new(0.01, -0.02, 0.1);
        let ws = exact_wrenches(&p, &[Vector3::new(1.0, 1.0, 1.0), Vector3::new(1.0, -1.0, -1.0)]);
        let hit = intersect_pair(&ws[0], &ws[1]).unwrap().unwrap();
        assert_eq!(hit.plane, ProjectionPlane::Xoy);
        assert_relative_eq!(hit.theta, 2.0, epsilon = 1e-15);
        assert_relative_eq!(hit.point, p, epsilon = 1e-12);
    }

    /// A noisy collision: 30 samples of 3..12 N forces within about 30° of -z.
    fn noisy_collision(noise: &NoiseModel, seed: u64) -> (Point3<f64>, Vec<Wrench>) {
        let truth = Point3::new(0.03, -0.01, 0.14);
        let forces: Vec<Vector3<f64>> = (0..30)
            .map(|k| {
                let (azimuth, polar) = (2.4 * k as f64, 0.5 * ((k as f64 + 0.5) / 30.0).sqrt());
                Vector3::new(polar.sin() * azimuth.cos(), polar.sin() * azimuth.sin(), -polar.cos())
                    * (3.0 + 0.3 * k as f64)
            })
            .collect();
        let mut rng = Rng::new(seed);
        (
            truth,
            NoiseSampler::new(noise).add_all(&mut rng, &exact_wrenches(&truth, &forces)),
        )
    }

    #[test]
    fn the_search_keeps_the_least_score_of_the_sequential_pairs() {
        let noise = NoiseModel::isotropic(0.05, 0.005).unwrap();
        let (_, ws) = noisy_collision(&noise, 13);
        let rms = |sample: &[Wrench], p: &Point3<f64>| {
            (sample.iter().map(|w| w.torque_residual(p).norm_squared()).sum::<f64>() / sample.len() as f64).sqrt()
        };
        for stride in [1, 3, 7] {
            for score in [PaperScore::AllSamples, PaperScore::OwnPair] {
                let config = PaperConfig {
                    score,
                    ..PaperConfig::new(noise).with_pair_stride(stride).unwrap()
                };
                let best = search(&ws, &config).unwrap().unwrap();
                assert_eq!(best.second_index, best.first_index + stride);
                let own = [ws[best.first_index], ws[best.second_index]];
                let expected = intersect_pair(&own[0], &own[1]).unwrap().unwrap();
                assert_eq!(best.intersection, expected);
                // Brute force: no sequential pair scores less.
                let scored: &[Wrench] = if score == PaperScore::AllSamples { &ws } else { &own };
                assert_relative_eq!(best.score_n_m, rms(scored, &expected.point), max_relative = 1e-12);
                for i in 0..ws.len() - stride {
                    let hit = intersect_pair(&ws[i], &ws[i + stride]).unwrap().unwrap();
                    let pair = [ws[i], ws[i + stride]];
                    let sample: &[Wrench] = if score == PaperScore::AllSamples { &ws } else { &pair };
                    assert!(
                        rms(sample, &hit.point) >= best.score_n_m * (1.0 - 1e-12),
                        "stride {stride} pair {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_covariance_is_that_of_least_squares_plus_the_known_offset() {
        // `H⁻¹ + d dᵀ`, with `H⁻¹` and the diagnostics from the least squares of
        // the same settings, bias correction included or not.
        let noise = NoiseModel::isotropic(0.2, 0.01).unwrap();
        let (_, ws) = noisy_collision(&noise, 17);
        for bias_correction in [true, false] {
            let config = PaperConfig {
                bias_correction,
                ..PaperConfig::new(noise)
            };
            let lsq_config = lsq::LsqConfig {
                bias_correction,
                ..lsq::LsqConfig::new(noise)
            };
            let reference = lsq::estimate(&ws, &lsq_config).unwrap();
            let e = estimate(&ws, &config).unwrap();
            let d = e.point().unwrap() - reference.point().unwrap();
            assert!(d.norm() > 0.0);
            assert_relative_eq!(
                e.covariance().unwrap(),
                reference.covariance().unwrap() + d * d.transpose(),
                max_relative = 1e-12
            );
            assert_eq!(e.diagnostics.spread_deg, reference.diagnostics.spread_deg);
        }
        // The correction changes the reference here (noise of 0.2 N on 3..12 N).
        let with = estimate(&ws, &PaperConfig::new(noise)).unwrap();
        let without = estimate(
            &ws,
            &PaperConfig {
                bias_correction: false,
                ..PaperConfig::new(noise)
            },
        )
        .unwrap();
        assert!(with.covariance() != without.covariance());
    }

    #[test]
    fn no_intersecting_pair_reports_only_the_line() {
        // Forces a, b, a, b with stride 2: each pair is parallel, so the
        // search has no candidate although least squares fixes the point.
        let p = Point3::new(0.02, -0.01, 0.15);
        let (a, b) = (Vector3::new(1.0, 0.0, -4.0), Vector3::new(-1.0, 2.0, -4.0));
        let ws = exact_wrenches(&p, &[a, b, 2.0 * a, 0.5 * b]);
        let config = PaperConfig::new(NoiseModel::isotropic(0.01, 0.001).unwrap())
            .with_pair_stride(2)
            .unwrap();
        assert!(search(&ws, &config).unwrap().is_none());
        let reference = lsq::estimate(&ws, &config.lsq_config()).unwrap();
        assert!(reference.point().is_some());
        let e = estimate(&ws, &config).unwrap();
        assert!(e.point().is_none() && e.covariance().is_none() && !e.observable());
        assert_eq!(e.line, reference.line);
        assert!(e.line.distance_to(&p) < 1e-5);
    }

    #[test]
    fn the_diagnostics_are_those_of_the_source_point() {
        // Residual RMS and chi-square at the searched point (not at the
        // least-squares point), and the line through it.
        let noise = NoiseModel::per_axis(Vector3::new(0.05, 0.03, 0.08), Vector3::new(0.004, 0.006, 0.002)).unwrap();
        let (_, ws) = noisy_collision(&noise, 19);
        let config = PaperConfig::new(noise);
        let best = search(&ws, &config).unwrap().unwrap();
        let e = estimate(&ws, &config).unwrap();
        let p = e.point().unwrap();
        assert_eq!(p, best.intersection.point);
        assert_relative_eq!(e.diagnostics.residual_rms_n_m, best.score_n_m, max_relative = 1e-9);
        let weight = noise.residual_covariance(&p).try_inverse().unwrap();
        let chi_square: f64 = ws
            .iter()
            .map(|w| {
                let r = w.torque_residual(&p);
                r.dot(&(weight * r))
            })
            .sum();
        assert_relative_eq!(e.diagnostics.chi_square, chi_square, max_relative = 1e-9);
        assert!(e.line.distance_to(&p) < 1e-12);
        assert!(e.line.point.coords.dot(&e.line.direction).abs() < 1e-12);
        let reference = lsq::estimate(&ws, &config.lsq_config()).unwrap();
        assert!(reference.line.distance_to(&p) > 1e-6, "the two points differ");
    }
}
