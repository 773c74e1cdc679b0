//! The usable samples of a robust fit axis by axis (a structure of arrays),
//! and the per-sample passes over them: the squared Mahalanobis residuals at
//! a point, the loss's weights, the weighted moments.
//!
//! Each pass does per sample the same floating-point operations in the same
//! order as the sample-by-sample code it replaces ([`super::mahalanobis2`],
//! [`super::RobustLoss::weight`], [`WrenchMoments::push_weighted`]), so the
//! results are equal bit for bit; the residuals of different samples are
//! independent, so the compiler computes several at once (SIMD), where the
//! array of [`Wrench`]es made it go one by one.

use nalgebra::{Matrix3, Point3, Vector3};

use super::RobustLoss;
use crate::moments::WrenchMoments;
use crate::wrench::Wrench;

/// The candidates of a robust fit (their indices into the wrenches, in
/// increasing order) with their `[f; m]` rows as six columns, and a scratch
/// column for per-sample values.
#[derive(Debug, Clone)]
pub(super) struct CandidateColumns {
    index: Vec<usize>,
    axes: [Vec<f64>; 6],
    /// The same rows sample by sample, for the moments.
    rows: Vec<[f64; 6]>,
    scratch: Vec<f64>,
}

impl CandidateColumns {
    /// The columns of `wrenches[i]` for `i` in `candidates` (increasing).
    pub(super) fn new(wrenches: &[Wrench], candidates: &[usize]) -> Self {
        let axes = std::array::from_fn(|a| {
            candidates
                .iter()
                .map(|&i| {
                    let w = &wrenches[i];
                    if a < 3 { w.force[a] } else { w.torque[a - 3] }
                })
                .collect()
        });
        let rows = candidates
            .iter()
            .map(|&i| {
                let w = &wrenches[i];
                [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z]
            })
            .collect();
        Self {
            index: candidates.to_vec(),
            axes,
            rows,
            scratch: vec![0.0; candidates.len()],
        }
    }

    /// The candidates' indices into the wrenches.
    pub(super) fn index(&self) -> &[usize] {
        &self.index
    }

    /// The wrench of the `k`-th candidate.
    pub(super) fn wrench(&self, k: usize) -> Wrench {
        let r = &self.rows[k];
        Wrench::new(Vector3::new(r[0], r[1], r[2]), Vector3::new(r[3], r[4], r[5]))
    }

    /// `d² = rᵀ W r`, `r = m - p × f`, of every candidate (in the order of
    /// [`Self::index`]), with the candidates' indices.
    pub(super) fn mahalanobis2(&mut self, p: &Point3<f64>, w: &Matrix3<f64>) -> (&[usize], &mut [f64]) {
        let n = self.index.len();
        let [fx, fy, fz, mx, my, mz] = &self.axes;
        let (fx, fy, fz, mx, my, mz) = (&fx[..n], &fy[..n], &fz[..n], &mx[..n], &my[..n], &mz[..n]);
        let out = &mut self.scratch[..n];
        let (px, py, pz) = (p.x, p.y, p.z);
        let (w00, w10, w20) = (w[(0, 0)], w[(1, 0)], w[(2, 0)]);
        let (w01, w11, w21) = (w[(0, 1)], w[(1, 1)], w[(2, 1)]);
        let (w02, w12, w22) = (w[(0, 2)], w[(1, 2)], w[(2, 2)]);
        for k in 0..n {
            // `Wrench::torque_residual`: m - p × f.
            let r0 = mx[k] - (py * fz[k] - pz * fy[k]);
            let r1 = my[k] - (pz * fx[k] - px * fz[k]);
            let r2 = mz[k] - (px * fy[k] - py * fx[k]);
            // `W r` column by column (nalgebra's gemv), then `r · (W r)`.
            let q0 = w00 * r0 + w01 * r1 + w02 * r2;
            let q1 = w10 * r0 + w11 * r1 + w12 * r2;
            let q2 = w20 * r0 + w21 * r1 + w22 * r2;
            out[k] = r0 * q0 + r1 * q1 + r2 * q2;
        }
        (&self.index, out)
    }

    /// The loss's IRLS weight `ω(√max(d², 0))` of every candidate at `p`
    /// (see [`Self::mahalanobis2`]), with the candidates' indices.
    pub(super) fn loss_weights(
        &mut self,
        p: &Point3<f64>,
        w: &Matrix3<f64>,
        loss: &RobustLoss,
    ) -> (&[usize], &mut [f64]) {
        let (index, values) = self.mahalanobis2(p, w);
        // One loop per loss, each without branches (a select), so that the
        // square roots and divisions run several at a time.
        match *loss {
            RobustLoss::Huber { k } => {
                for x in values.iter_mut() {
                    let d = x.max(0.0).sqrt();
                    let down = k / d;
                    *x = if d <= k { 1.0 } else { down };
                }
            }
            RobustLoss::Tukey { c } => {
                for x in values.iter_mut() {
                    let d = x.max(0.0).sqrt();
                    let u = d / c;
                    let kept = (1.0 - u * u) * (1.0 - u * u);
                    *x = if d < c { kept } else { 0.0 };
                }
            }
        }
        (index, values)
    }

    /// The weighted moments of the candidates, `weights` indexed like the
    /// wrenches (non-candidates must weigh 0): bit for bit those of pushing
    /// every wrench of weight > 0 in order ([`WrenchMoments::from_weighted_rows`]).
    pub(super) fn moments(&mut self, weights: &[f64]) -> WrenchMoments {
        let n = self.index.len();
        let own = &mut self.scratch[..n];
        for (o, &i) in own.iter_mut().zip(&self.index) {
            *o = weights[i];
        }
        WrenchMoments::from_weighted_rows(&self.rows, own)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::NoiseModel;
    use crate::test_support::Rng;

    /// Random wrenches of 0.01–30 N and their torques about random points,
    /// plus noise, and a point and weight matrix from a noise model.
    fn data(seed: u64, n: usize) -> (Vec<Wrench>, Point3<f64>, Matrix3<f64>) {
        let mut rng = Rng::new(seed);
        let ws: Vec<Wrench> = (0..n)
            .map(|k| {
                let scale = 10f64.powi((k % 4) as i32 - 2) * 30.0;
                let f = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)) * scale;
                let q = Vector3::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2), rng.range(-0.2, 0.2));
                let m = q.cross(&f) + Vector3::new(rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), rng.range(-0.1, 0.1));
                Wrench::new(f, m)
            })
            .collect();
        let noise = NoiseModel::per_axis(Vector3::new(0.03, 0.05, 0.04), Vector3::new(0.002, 0.003, 0.001)).unwrap();
        let p = Point3::new(0.021, -0.013, 0.127);
        let w = super::super::residual_weight(&noise, &p).unwrap();
        (ws, p, w)
    }

    #[test]
    fn the_column_passes_equal_the_sample_by_sample_code_bit_for_bit() {
        let (ws, p, w) = data(5, 20_000);
        let candidates: Vec<usize> = (0..ws.len()).filter(|i| i % 7 != 3).collect();
        let mut cols = CandidateColumns::new(&ws, &candidates);
        let (index, d2) = cols.mahalanobis2(&p, &w);
        assert_eq!(index, candidates.as_slice());
        for (&i, &d2) in index.iter().zip(d2.iter()) {
            assert_eq!(
                d2.to_bits(),
                super::super::mahalanobis2(&ws[i], &p, &w).to_bits(),
                "sample {i}"
            );
        }
        for loss in [RobustLoss::Tukey { c: 5.0 }, RobustLoss::Huber { k: 1.345 }] {
            let mut weights = vec![0.0; ws.len()];
            let (index, omega) = cols.loss_weights(&p, &w, &loss);
            for (&i, &omega) in index.iter().zip(omega.iter()) {
                let d = super::super::mahalanobis2(&ws[i], &p, &w).max(0.0).sqrt();
                assert_eq!(omega.to_bits(), loss.weight(d).to_bits(), "{loss:?} sample {i}");
                weights[i] = omega;
            }
            assert!(weights.contains(&0.0) && weights.iter().any(|&x| x > 0.0 && x < 1.0));
            let mut pushed = WrenchMoments::new();
            for (wrench, &omega) in ws.iter().zip(&weights) {
                if omega > 0.0 {
                    pushed.push_weighted(wrench, omega);
                }
            }
            let summed = cols.moments(&weights);
            assert_eq!(summed.count(), pushed.count());
            assert_eq!(summed.weight_sum().to_bits(), pushed.weight_sum().to_bits());
            let bits = |m: &WrenchMoments| -> Vec<u64> {
                m.second_moment()
                    .iter()
                    .chain(m.first_moment().iter())
                    .map(|x| x.to_bits())
                    .collect()
            };
            assert_eq!(bits(&summed), bits(&pushed), "{loss:?}");
        }
    }
}
