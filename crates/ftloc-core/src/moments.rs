//! Running second moments of wrenches: the sufficient statistic of the
//! least-squares estimators.
//!
//! The torque residual of a sample at a candidate point `p` is
//! `r = B(p) w`, `w = [f; m]`, `B(p) = [-[p]×, I]` (see [`crate::noise`]).
//! Any quadratic cost `Σᵢ ωᵢ rᵢᵀ W rᵢ = tr(W B(p) S B(p)ᵀ)` therefore depends
//! on the data only through `S = Σᵢ ωᵢ wᵢ wᵢᵀ` (21 distinct numbers) and
//! `Σᵢ ωᵢ`. Accumulating them costs O(1) per sample, without allocation, and
//! they can be scaled (exponential forgetting), merged and downdated
//! (sliding windows).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::wrench::Wrench;

/// Running weighted sums `Σ ω`, `Σ ω [f;m]`, `Σ ω [f;m][f;m]ᵀ` and the sample count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchMoments {
    weight_sum: f64,
    count: usize,
    first: Vector6<f64>,
    second: Matrix6<f64>,
}

impl Default for WrenchMoments {
    fn default() -> Self {
        Self::new()
    }
}

impl WrenchMoments {
    /// Empty sums.
    pub const fn new() -> Self {
        Self {
            weight_sum: 0.0,
            count: 0,
            first: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            second: Matrix6::new(
                0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            ),
        }
    }

    /// The sums of `wrenches`, each of weight 1.
    pub fn from_wrenches<'a>(wrenches: impl IntoIterator<Item = &'a Wrench>) -> Self {
        let mut m = Self::new();
        for w in wrenches {
            m.push(w);
        }
        m
    }

    /// Adds one sample of weight 1.
    pub fn push(&mut self, wrench: &Wrench) {
        self.push_weighted(wrench, 1.0);
    }

    /// Adds one sample of weight `weight` (≥ 0; 0 adds nothing but the count).
    pub fn push_weighted(&mut self, wrench: &Wrench, weight: f64) {
        let v = wrench.to_vector();
        // Full rank-one update `S += ω v vᵀ`: 36 independent multiply-adds over
        // contiguous columns vectorise better than the 21 of the triangle.
        self.second.ger(weight, &v, &v, 1.0);
        self.first += weight * v;
        self.weight_sum += weight;
        self.count += 1;
    }

    /// The sums of the samples `k` with `weights[k] > 0` of a wrench set
    /// given as rows `[f; m]` (`rows[k]`; at least as many as `weights`), in
    /// order of `k`.
    ///
    /// The same floating-point operations in the same order as
    /// [`Self::push_weighted`] of each such sample, so [`Self::second_moment`],
    /// [`Self::first_moment`], [`Self::weight_sum`] and [`Self::count`] are
    /// equal bit for bit; faster, as the sums stay in registers and only the
    /// upper triangle of the second moment is summed (the lower one mirrors
    /// it).
    ///
    /// # Panics
    /// When `rows` is shorter than `weights`.
    pub fn from_weighted_rows(rows: &[[f64; 6]], weights: &[f64]) -> Self {
        let rows = &rows[..weights.len()];
        let (upper, first, weight_sum, count) = weighted_sums(rows, weights);
        let mut second = Matrix6::zeros();
        for j in 0..6 {
            for i in 0..=j {
                second[(i, j)] = upper[j][i];
                second[(j, i)] = upper[j][i];
            }
        }
        Self {
            weight_sum,
            count,
            first: Vector6::from_row_slice(&first),
            second,
        }
    }

    /// Removes a sample previously added with weight `weight` (sliding
    /// windows). Exact up to rounding.
    pub fn remove_weighted(&mut self, wrench: &Wrench, weight: f64) {
        self.push_weighted(wrench, -weight);
        self.count = self.count.saturating_sub(2);
    }

    /// Multiplies all sums by `factor` (exponential forgetting, `0 < factor ≤ 1`).
    pub fn scale(&mut self, factor: f64) {
        self.second *= factor;
        self.first *= factor;
        self.weight_sum *= factor;
    }

    /// Adds the sums of `other`.
    pub fn merge(&mut self, other: &WrenchMoments) {
        self.second += other.second;
        self.first += other.first;
        self.weight_sum += other.weight_sum;
        self.count += other.count;
    }

    /// Removes the sums of `other` (a subset of these samples, e.g. a
    /// prefix of an event). Exact up to rounding.
    pub fn subtract(&mut self, other: &WrenchMoments) {
        self.second -= other.second;
        self.first -= other.first;
        self.weight_sum -= other.weight_sum;
        self.count = self.count.saturating_sub(other.count);
    }

    /// The sums of the same samples each offset by `offset`
    /// (`w ↦ w + c`): `Σω (w + c)(w + c)ᵀ = S + s cᵀ + c sᵀ + (Σω) c cᵀ`.
    pub fn shifted(&self, offset: &Wrench) -> WrenchMoments {
        let c = offset.to_vector();
        let mut out = *self;
        out.second += self.first * c.transpose() + c * self.first.transpose() + self.weight_sum * c * c.transpose();
        out.first += self.weight_sum * c;
        out
    }

    /// Sums given directly: `Σω`, the count, `Σω w`, `Σω w wᵀ` (symmetric).
    pub fn from_parts(weight_sum: f64, count: usize, first: Vector6<f64>, second: Matrix6<f64>) -> Self {
        Self {
            weight_sum,
            count,
            first,
            second,
        }
    }

    /// First-order standard deviation (m) of the mean pitch
    /// `h = tr Sfm / tr Sff` of these samples under `noise`:
    /// `σ_h² = (tr(Σm Sff) + tr(Σf Smm) + 2 tr(Σmf Smf)) / (tr Sff)²`
    /// (`S..` the blocks of the second moment); infinite without force.
    pub fn pitch_std(&self, noise: &crate::noise::NoiseModel) -> f64 {
        let sff = self.force_force();
        let smm = self.torque_torque();
        let smf = self.force_torque().transpose();
        let var = (noise.torque_covariance() * sff).trace()
            + (noise.force_covariance() * smm).trace()
            + 2.0 * (noise.cross_covariance().transpose() * smf).trace();
        let denom = sff.trace();
        if denom > 0.0 {
            var.max(0.0).sqrt() / denom
        } else {
            f64::INFINITY
        }
    }

    /// Number of samples pushed (not weighted).
    pub fn count(&self) -> usize {
        self.count
    }

    /// `Σ ω`.
    pub fn weight_sum(&self) -> f64 {
        self.weight_sum
    }

    /// `Σ ω [f; m]`, the weighted sum of the wrenches.
    pub fn first_moment(&self) -> Vector6<f64> {
        self.first
    }

    /// `Σ ω f` (N).
    pub fn force_sum(&self) -> Vector3<f64> {
        self.first.fixed_rows::<3>(0).into_owned()
    }

    /// `S = Σ ω [f;m][f;m]ᵀ`, symmetric.
    pub fn second_moment(&self) -> Matrix6<f64> {
        let mut s = self.second;
        for j in 0..6 {
            for i in 0..j {
                s[(j, i)] = s[(i, j)];
            }
        }
        s
    }

    /// `Σ ω f fᵀ` (N²).
    pub fn force_force(&self) -> Matrix3<f64> {
        self.second_moment().fixed_view::<3, 3>(0, 0).into_owned()
    }

    /// `Σ ω f mᵀ` (N²·m).
    pub fn force_torque(&self) -> Matrix3<f64> {
        self.second_moment().fixed_view::<3, 3>(0, 3).into_owned()
    }

    /// `Σ ω m mᵀ` (N²·m²).
    pub fn torque_torque(&self) -> Matrix3<f64> {
        self.second_moment().fixed_view::<3, 3>(3, 3).into_owned()
    }

    /// `Σ ω f × m` (N²·m), the right-hand side of the unweighted normal
    /// equations.
    pub fn force_cross_torque(&self) -> Vector3<f64> {
        let fm = self.force_torque();
        // (f × m)_x = f_y m_z - f_z m_y, etc.
        Vector3::new(
            fm[(1, 2)] - fm[(2, 1)],
            fm[(2, 0)] - fm[(0, 2)],
            fm[(0, 1)] - fm[(1, 0)],
        )
    }
}

/// Upper triangle of `Σ ω v vᵀ` by column (`[j][i]` for `i ≤ j`; the rest
/// unspecified), `Σ ω v`, `Σ ω` and the count, over the rows of weight > 0
/// (see [`WrenchMoments::from_weighted_rows`]): `S_ij += (ω v_j) v_i`, the
/// operations of nalgebra's `ger` in [`WrenchMoments::push_weighted`].
#[cfg(target_arch = "x86_64")]
fn weighted_sums(rows: &[[f64; 6]], weights: &[f64]) -> ([[f64; 6]; 6], [f64; 6], f64, usize) {
    // SAFETY: SSE2 is part of the x86_64 baseline, always available.
    unsafe { weighted_sums_sse2(rows, weights) }
}

/// [`weighted_sums`] with SSE2 (two f64 lanes).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse2")]
fn weighted_sums_sse2(rows: &[[f64; 6]], weights: &[f64]) -> ([[f64; 6]; 6], [f64; 6], f64, usize) {
    use std::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_loadu_pd, _mm_mul_pd, _mm_set1_pd, _mm_setzero_pd, _mm_storeu_pd, _mm_unpackhi_pd,
        _mm_unpacklo_pd,
    };
    // Each lane does one product and one sum of the scalar formula, so the
    // results are those of the scalar code bit for bit. Column `j` of the
    // upper triangle is rows `0..=j`, summed as pairs of rows (`s[j][p]` is
    // rows `2p, 2p + 1` of column `j`, the second one of a last pair below
    // the diagonal when `j` is even).
    let zero = _mm_setzero_pd();
    let mut s: [[__m128d; 3]; 6] = [[zero; 3]; 6];
    let mut first = [zero; 3];
    let mut weight_sum = 0.0;
    let mut count = 0usize;
    for (row, &weight) in rows.iter().zip(weights) {
        // The callers' `ω > 0` (NaN: skipped).
        if weight <= 0.0 || weight.is_nan() {
            continue;
        }
        // SAFETY: each load reads two of the row's six f64.
        let v = unsafe {
            [
                _mm_loadu_pd(row.as_ptr()),
                _mm_loadu_pd(row.as_ptr().add(2)),
                _mm_loadu_pd(row.as_ptr().add(4)),
            ]
        };
        let w = _mm_set1_pd(weight);
        let wv = [_mm_mul_pd(w, v[0]), _mm_mul_pd(w, v[1]), _mm_mul_pd(w, v[2])];
        for p in 0..3 {
            let lo = _mm_unpacklo_pd(wv[p], wv[p]);
            let hi = _mm_unpackhi_pd(wv[p], wv[p]);
            let (j0, j1) = (2 * p, 2 * p + 1);
            for q in 0..=p {
                s[j0][q] = _mm_add_pd(s[j0][q], _mm_mul_pd(lo, v[q]));
                s[j1][q] = _mm_add_pd(s[j1][q], _mm_mul_pd(hi, v[q]));
            }
            first[p] = _mm_add_pd(first[p], wv[p]);
        }
        weight_sum += weight;
        count += 1;
    }
    let mut upper = [[0.0; 6]; 6];
    for (j, (column, pairs)) in upper.iter_mut().zip(&s).enumerate() {
        for (p, &pair) in pairs.iter().enumerate().take(j / 2 + 1) {
            // SAFETY: stores two f64 into rows 2p, 2p + 1 ≤ 5 of the column.
            unsafe { _mm_storeu_pd(column.as_mut_ptr().add(2 * p), pair) };
        }
    }
    let mut first_out = [0.0; 6];
    for (p, &pair) in first.iter().enumerate() {
        // SAFETY: stores two f64 into entries 2p, 2p + 1 ≤ 5.
        unsafe { _mm_storeu_pd(first_out.as_mut_ptr().add(2 * p), pair) };
    }
    (upper, first_out, weight_sum, count)
}

/// [`weighted_sums`] in plain scalar code (targets without SSE2's `x86_64`).
#[cfg(not(target_arch = "x86_64"))]
fn weighted_sums(rows: &[[f64; 6]], weights: &[f64]) -> ([[f64; 6]; 6], [f64; 6], f64, usize) {
    let mut upper = [[0.0; 6]; 6];
    let mut first = [0.0; 6];
    let mut weight_sum = 0.0;
    let mut count = 0usize;
    for (v, &weight) in rows.iter().zip(weights) {
        // The callers' `ω > 0` (NaN: skipped).
        if weight <= 0.0 || weight.is_nan() {
            continue;
        }
        let wv = v.map(|x| weight * x);
        for j in 0..6 {
            for i in 0..=j {
                upper[j][i] += wv[j] * v[i];
            }
        }
        for i in 0..6 {
            first[i] += wv[i];
        }
        weight_sum += weight;
        count += 1;
    }
    (upper, first, weight_sum, count)
}

/// [`WrenchMoments`] of `u = w - r` with the time sums that subtracting a
/// linearly interpolated baseline needs (see
/// [`crate::events::BaselineModel`]): with `τ = t - t₀`, also `Σω τ u`,
/// `Σω τ` and `Σω τ²`. For a baseline `b(t) = r + g + τ h` the moments of
/// `d = w - b(t) = u - g - τ h` follow exactly ([`Self::rebased`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedMoments {
    /// Moments of `u`.
    pub moments: WrenchMoments,
    /// `Σω τ u`.
    pub time_first: Vector6<f64>,
    /// `Σω τ`.
    pub time_sum: f64,
    /// `Σω τ²`.
    pub time_sq_sum: f64,
}

impl Default for TimedMoments {
    fn default() -> Self {
        Self::new()
    }
}

impl TimedMoments {
    /// Empty sums.
    pub const fn new() -> Self {
        Self {
            moments: WrenchMoments::new(),
            time_first: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            time_sum: 0.0,
            time_sq_sum: 0.0,
        }
    }

    /// Adds `u` at `τ` with weight `weight` (a negative weight removes it,
    /// see [`WrenchMoments::remove_weighted`]).
    pub fn push_weighted(&mut self, u: &Wrench, tau: f64, weight: f64) {
        if weight >= 0.0 {
            self.moments.push_weighted(u, weight);
        } else {
            self.moments.remove_weighted(u, -weight);
        }
        self.time_first += (weight * tau) * u.to_vector();
        self.time_sum += weight * tau;
        self.time_sq_sum += weight * tau * tau;
    }

    /// Multiplies all sums by `factor` (forgetting).
    pub fn scale(&mut self, factor: f64) {
        self.moments.scale(factor);
        self.time_first *= factor;
        self.time_sum *= factor;
        self.time_sq_sum *= factor;
    }

    /// Adds `other`, whose samples are `u' = u - c` at `τ' = τ - s` (another
    /// reference `r + c` and origin `t₀ + s`).
    pub fn merge_shifted(&mut self, other: &TimedMoments, c: &Wrench, s: f64) {
        let w = other.moments.weight_sum();
        let s1 = other.moments.first_moment();
        let cv = c.to_vector();
        self.moments.merge(&other.moments.shifted(c));
        self.time_first += other.time_first + other.time_sum * cv + s * s1 + (s * w) * cv;
        self.time_sum += other.time_sum + s * w;
        self.time_sq_sum += other.time_sq_sum + 2.0 * s * other.time_sum + s * s * w;
    }

    /// The moments of `d = u - g - τ h`.
    pub fn rebased(&self, g: &Wrench, h: &Wrench) -> WrenchMoments {
        let (gv, hv) = (g.to_vector(), h.to_vector());
        let w = self.moments.weight_sum();
        let s1 = self.moments.first_moment();
        let e_first = w * gv + self.time_sum * hv;
        // Σ u eᵀ with e = g + τ h.
        let u_e = s1 * gv.transpose() + self.time_first * hv.transpose();
        let e_e = w * gv * gv.transpose()
            + self.time_sum * (gv * hv.transpose() + hv * gv.transpose())
            + self.time_sq_sum * hv * hv.transpose();
        let second = self.moments.second_moment() - u_e - u_e.transpose() + e_e;
        WrenchMoments::from_parts(w, self.moments.count(), s1 - e_first, second)
    }

    /// `Σω τ d` for `d = u - g - τ h` (the force part gives the after-level's
    /// weighted force sum).
    pub fn rebased_time_first(&self, g: &Wrench, h: &Wrench) -> Vector6<f64> {
        self.time_first - self.time_sum * g.to_vector() - self.time_sq_sum * h.to_vector()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_sums_of_rows_equal_pushing_bit_for_bit() {
        // Wide-ranging values and weights (some zero, negative, NaN: skipped
        // as `push_weighted`'s callers skip them), 50 000 samples.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let n = 50_000;
        let mut rows = Vec::with_capacity(n);
        let mut weights = Vec::with_capacity(n);
        let mut pushed = WrenchMoments::new();
        for k in 0..n {
            let v: [f64; 6] = std::array::from_fn(|a| next() * 10f64.powi((a as i32 + k as i32) % 7 - 3));
            let weight = match k % 11 {
                0 => 0.0,
                1 => -0.5,
                2 => f64::NAN,
                3 => 1.0,
                _ => next() + 0.5,
            };
            if weight > 0.0 {
                pushed.push_weighted(&Wrench::from_vector(&Vector6::from_row_slice(&v)), weight);
            }
            rows.push(v);
            weights.push(weight);
        }
        let summed = WrenchMoments::from_weighted_rows(&rows, &weights);
        let bits = |m: &WrenchMoments| {
            let mut b: Vec<u64> = m.second_moment().iter().map(|x| x.to_bits()).collect();
            b.extend(m.first_moment().iter().map(|x| x.to_bits()));
            b.push(m.weight_sum().to_bits());
            b
        };
        assert_eq!(bits(&summed), bits(&pushed));
        assert_eq!(summed.count(), pushed.count());
        assert_eq!(summed.second_moment(), summed.second);
    }

    #[test]
    fn sums_match_direct_accumulation() {
        let ws = [
            Wrench::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.1, -0.2, 0.3)),
            Wrench::new(Vector3::new(-2.0, 0.5, 1.0), Vector3::new(0.0, 0.4, -0.1)),
        ];
        let m = WrenchMoments::from_wrenches(&ws);
        let direct: Vector3<f64> = ws.iter().map(|w| w.force.cross(&w.torque)).sum();
        assert_relative_eq!(m.force_cross_torque(), direct, epsilon = 1e-14);
        let s: Matrix6<f64> = ws.iter().map(|w| w.to_vector() * w.to_vector().transpose()).sum();
        assert_relative_eq!(m.second_moment(), s, epsilon = 1e-14);
        let mut d = m;
        d.remove_weighted(&ws[1], 1.0);
        assert_eq!(d.count(), 1);
        assert_relative_eq!(
            d.second_moment(),
            ws[0].to_vector() * ws[0].to_vector().transpose(),
            epsilon = 1e-14
        );
    }
}
