//! The result every estimator returns: a point with its covariance, or the
//! honest statement that the data fix only a line.

use nalgebra::{Matrix3, Point3, Vector3};

use crate::line::LineOfAction;

/// A contact point the data fix, with its covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointFix {
    /// The contact point (m), in the frame of the input wrenches.
    pub point: Point3<f64>,
    /// The point's 3×3 covariance (m²) under the noise model.
    pub covariance: Matrix3<f64>,
}

impl PointFix {
    /// One-sigma standard deviations (m) of the point along the frame axes.
    pub fn std_m(&self) -> Vector3<f64> {
        let c = &self.covariance;
        Vector3::new(c[(0, 0)], c[(1, 1)], c[(2, 2)]).map(|v| v.max(0.0).sqrt())
    }

    /// Normalised estimation error squared `(p̂ - p)ᵀ Σ⁻¹ (p̂ - p)` against a
    /// known truth; follows χ²(3) when the covariance is honest. `None` when
    /// the covariance is singular.
    pub fn nees(&self, truth: &Point3<f64>) -> Option<f64> {
        let e = self.point - truth;
        let inv = self.covariance.try_inverse()?;
        Some(e.dot(&(inv * e)))
    }
}

/// A contact location estimate, in the frame of the input wrenches.
///
/// The point and its covariance come together or not at all: [`Self::fix`]
/// is `None` exactly when the data cannot fix the point (force directions
/// too close to parallel, or a point too uncertain to report; see
/// [`crate::lsq::Observability`]). The line of action is known in any case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The point and its covariance (the latter includes the baselines'
    /// uncertainty where a pipeline adds it), or `None` when the data fix
    /// only [`Self::line`].
    pub fix: Option<PointFix>,
    /// The line of action the data fix in any case: its direction is the
    /// principal force direction, its point the one nearest the origin.
    pub line: LineOfAction,
    /// Quality figures of the fit.
    pub diagnostics: Diagnostics,
}

impl Estimate {
    /// Whether the data fix the point ([`Self::fix`] is `Some`).
    pub fn observable(&self) -> bool {
        self.fix.is_some()
    }

    /// The contact point (m), if the data fix it.
    pub fn point(&self) -> Option<Point3<f64>> {
        self.fix.map(|f| f.point)
    }

    /// The point's covariance (m²), if the data fix the point.
    pub fn covariance(&self) -> Option<Matrix3<f64>> {
        self.fix.map(|f| f.covariance)
    }

    /// One-sigma standard deviations (m) of the point along the frame axes.
    pub fn std_m(&self) -> Option<Vector3<f64>> {
        self.fix.map(|f| f.std_m())
    }

    /// [`PointFix::nees`] of the fix, if any.
    pub fn nees(&self, truth: &Point3<f64>) -> Option<f64> {
        self.fix?.nees(truth)
    }
}

/// Figures of merit attached to every estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    /// Number of samples used.
    pub samples: usize,
    /// Spread of the force directions (degrees): `2 asin √(λ₃/λ₁)` of the
    /// (noise-corrected) matrix `Σ (|f|² I - f fᵀ)`; for two equal forces it
    /// is exactly the angle between them, for parallel forces 0.
    pub spread_deg: f64,
    /// Smallest eigenvalue of the information matrix (1/m²).
    pub min_information: f64,
    /// Standard deviation (m) along the worst-determined direction,
    /// `1/√λ_min`; infinite when the information is singular.
    pub weakest_std_m: f64,
    /// Unit vector of the worst-determined direction.
    pub weakest_direction: Vector3<f64>,
    /// Root-mean-square torque residual `|m - p × f|` (N·m) at the estimate
    /// (or on the line, when not observable).
    pub residual_rms_n_m: f64,
    /// Chi-square of the residuals under the noise model.
    pub chi_square: f64,
    /// Degrees of freedom of `chi_square` (`3 n - 3`, weighted).
    pub dof: f64,
    /// Force-weighted mean pitch `Σ f·m / Σ |f|²` (m); near 0 for a single
    /// point contact with no torsion.
    pub mean_pitch_m: f64,
}

impl Diagnostics {
    /// `chi_square / dof`: near 1 when the data fit a point contact under the
    /// noise model, far above it for a second contact, torsion, slip or a
    /// noise model that is too optimistic.
    pub fn reduced_chi_square(&self) -> f64 {
        if self.dof > 0.0 {
            self.chi_square / self.dof
        } else {
            f64::NAN
        }
    }
}
