//! The sensor noise model: the covariance of one wrench sample.
//!
//! A measured sample is `[f̃; m̃] = [f; m] + [e; ε]` with zero-mean noise of
//! 6×6 covariance `Σ = [[Σf, Σfm], [Σmf, Σm]]`, independent between samples.
//! For a candidate point `p` the torque residual `r = m̃ - p × f̃ = B(p) [f̃; m̃]`,
//! `B(p) = [-[p]×, I]`, has covariance
//!
//! ```text
//! Σr(p) = B(p) Σ B(p)ᵀ = Σm + [p]× Σf [p]×ᵀ - [p]× Σfm - Σmf [p]×ᵀ
//! ```
//!
//! which is the weight of the generalised least squares in [`crate::lsq`].

use nalgebra::{Matrix3, Matrix3x6, Matrix6, Point3, Vector3};

use crate::error::{CoreError, Result};
use crate::wrench::skew;

/// Covariance of the noise of one wrench sample, `[f; m]` order, SI units
/// (N², N²·m, N²·m²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    covariance: Matrix6<f64>,
}

impl NoiseModel {
    /// Independent noise with the same standard deviation on every force
    /// axis (N) and on every torque axis (N·m).
    ///
    /// # Errors
    /// When a standard deviation is not finite or not positive.
    pub fn isotropic(force_std_n: f64, torque_std_n_m: f64) -> Result<Self> {
        Self::per_axis(Vector3::repeat(force_std_n), Vector3::repeat(torque_std_n_m))
    }

    /// Independent noise with per-axis standard deviations: force (N) and
    /// torque (N·m).
    ///
    /// # Errors
    /// When a standard deviation is not finite or not positive.
    pub fn per_axis(force_std_n: Vector3<f64>, torque_std_n_m: Vector3<f64>) -> Result<Self> {
        for (name, v) in [("force_std_n", force_std_n), ("torque_std_nm", torque_std_n_m)] {
            if let Some(bad) = v.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                return Err(CoreError::InvalidConfig {
                    name,
                    value: bad.to_string(),
                    reason: "a standard deviation must be finite and > 0",
                });
            }
        }
        let mut covariance = Matrix6::zeros();
        for i in 0..3 {
            covariance[(i, i)] = force_std_n[i] * force_std_n[i];
            covariance[(i + 3, i + 3)] = torque_std_n_m[i] * torque_std_n_m[i];
        }
        Ok(Self { covariance })
    }

    /// A full 6×6 covariance, `[f; m]` order.
    ///
    /// # Errors
    /// When it is not finite, not symmetric, or not positive definite.
    pub fn from_covariance(covariance: Matrix6<f64>) -> Result<Self> {
        let err = CoreError::NotPositiveDefinite {
            what: "noise covariance",
        };
        if !covariance.iter().all(|x| x.is_finite()) {
            return Err(CoreError::NonFinite {
                what: "noise covariance",
            });
        }
        let scale = covariance.abs().max();
        if (covariance - covariance.transpose()).abs().max() > 1e-12 * scale {
            return Err(err);
        }
        let sym = 0.5 * (covariance + covariance.transpose());
        if sym.cholesky().is_none() {
            return Err(err);
        }
        Ok(Self { covariance: sym })
    }

    /// The 6×6 covariance, `[f; m]` order.
    pub fn covariance(&self) -> &Matrix6<f64> {
        &self.covariance
    }

    /// The force block `Σf` (N²).
    pub fn force_covariance(&self) -> Matrix3<f64> {
        self.covariance.fixed_view::<3, 3>(0, 0).into_owned()
    }

    /// The torque block `Σm` (N²·m²).
    pub fn torque_covariance(&self) -> Matrix3<f64> {
        self.covariance.fixed_view::<3, 3>(3, 3).into_owned()
    }

    /// The cross block `Σfm = E[e εᵀ]` (N²·m).
    pub fn cross_covariance(&self) -> Matrix3<f64> {
        self.covariance.fixed_view::<3, 3>(0, 3).into_owned()
    }

    /// Per-axis standard deviations of the force (N).
    pub fn force_std_n(&self) -> Vector3<f64> {
        Vector3::new(
            self.covariance[(0, 0)],
            self.covariance[(1, 1)],
            self.covariance[(2, 2)],
        )
        .map(f64::sqrt)
    }

    /// Per-axis standard deviations of the torque (N·m).
    pub fn torque_std_n_m(&self) -> Vector3<f64> {
        Vector3::new(
            self.covariance[(3, 3)],
            self.covariance[(4, 4)],
            self.covariance[(5, 5)],
        )
        .map(f64::sqrt)
    }

    /// Covariance `Σr(p)` of the torque residual `m̃ - p × f̃` at `point` (m).
    pub fn residual_covariance(&self, point: &Point3<f64>) -> Matrix3<f64> {
        let b = residual_map(point);
        b * self.covariance * b.transpose()
    }

    /// The same model with every variance multiplied by `factor` (> 0).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            covariance: self.covariance * factor,
        }
    }
}

/// `B(p) = [-[p]×, I]`: maps `[f; m]` to the torque residual `m - p × f`.
pub fn residual_map(point: &Point3<f64>) -> Matrix3x6<f64> {
    let mut b = Matrix3x6::zeros();
    b.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-skew(&point.coords)));
    b.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::refused;
    use approx::assert_relative_eq;

    #[test]
    fn residual_covariance_matches_the_expanded_form() {
        let noise = NoiseModel::per_axis(Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.01, 0.02, 0.03)).unwrap();
        let p = Point3::new(0.01, -0.05, 0.2);
        let px = skew(&p.coords);
        let expected = noise.torque_covariance() + px * noise.force_covariance() * px.transpose();
        assert_relative_eq!(noise.residual_covariance(&p), expected, epsilon = 1e-15);
    }

    #[test]
    fn bad_settings_are_rejected() {
        assert_eq!(refused(NoiseModel::isotropic(0.0, 1.0)), "force_std_n");
        assert_eq!(refused(NoiseModel::isotropic(f64::NAN, 1.0)), "force_std_n");
        assert_eq!(refused(NoiseModel::isotropic(1.0, -1.0)), "torque_std_nm");
        assert!(matches!(
            NoiseModel::from_covariance(-Matrix6::identity()),
            Err(CoreError::NotPositiveDefinite {
                what: "noise covariance"
            })
        ));
    }
}
