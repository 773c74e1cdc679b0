//! Closed-form eigen-decomposition of a symmetric 3×3 matrix, without
//! iteration or allocation: the solver's hot path (several per solve).
//!
//! # Method
//! With `q = tr(A)/3`, `p = √(tr((A - qI)²)/6)` and `r = det((A - qI)/p)/2`
//! the eigenvalues are `q + 2p cos(φ + 2πk/3)`, `φ = acos(r)/3` (O. K. Smith,
//! "Eigenvalues of a symmetric 3 × 3 matrix", CACM 4(4), 1961). That formula
//! alone loses half the digits of the two eigenvalues that are close when
//! `|r| → 1` (`acos` has an infinite slope there), so only the eigenvalue that
//! is well separated from the other two is taken from it (the largest when
//! `r ≥ 0`, else the smallest; its gap to the others is at least `√3 p`). Its
//! eigenvector is the largest cross product of two rows of `A - λI`; the
//! remaining pair comes from the stable 2×2 symmetric eigen-problem of `A`
//! restricted to the plane orthogonal to it (the hybrid scheme of J. Kopp,
//! "Efficient numerical diagonalization of hermitian 3×3 matrices", Int. J.
//! Mod. Phys. C 19(3), 2008). Eigenvalues are accurate to a few ulps of
//! `‖A‖`, like a QR iteration; eigenvectors to `ε‖A‖/gap`, as inherent to the
//! problem.

use nalgebra::{Matrix3, Vector3};

/// Eigenvalues in ascending order with unit eigenvectors as the matching
/// columns.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SymEigen3 {
    pub(crate) values: Vector3<f64>,
    pub(crate) vectors: Matrix3<f64>,
}

/// The eigen-decomposition of the symmetric matrix `a` (only its upper
/// triangle is read). Non-finite input gives NaN eigenvalues.
pub(crate) fn eigen(a: &Matrix3<f64>) -> SymEigen3 {
    let scale = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !scale.is_finite() || a.iter().any(|x| x.is_nan()) {
        return SymEigen3 {
            values: Vector3::repeat(f64::NAN),
            vectors: Matrix3::identity(),
        };
    }
    if scale == 0.0 {
        return SymEigen3 {
            values: Vector3::zeros(),
            vectors: Matrix3::identity(),
        };
    }
    let inv = scale.recip();
    let (a00, a11, a22) = (a[(0, 0)] * inv, a[(1, 1)] * inv, a[(2, 2)] * inv);
    let (a01, a02, a12) = (a[(0, 1)] * inv, a[(0, 2)] * inv, a[(1, 2)] * inv);
    let q = (a00 + a11 + a22) / 3.0;
    // b = A/scale - qI, symmetric.
    let b = Matrix3::new(a00 - q, a01, a02, a01, a11 - q, a12, a02, a12, a22 - q);
    let off = a01 * a01 + a02 * a02 + a12 * a12;
    let p2 = b[(0, 0)] * b[(0, 0)] + b[(1, 1)] * b[(1, 1)] + b[(2, 2)] * b[(2, 2)] + 2.0 * off;
    if p2 == 0.0 {
        return SymEigen3 {
            values: Vector3::repeat(q * scale),
            vectors: Matrix3::identity(),
        };
    }
    let p = (p2 / 6.0).sqrt();
    // From here on in units of p, `(A/scale - qI)/p` (entries of order 1):
    // for a nearly isotropic A the entries of b are tiny and their
    // determinant, cross products and squares would underflow.
    let b = b / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let largest_is_distinct = r >= 0.0;
    // Shift of the distinct eigenvalue from q, in units of p.
    let d = if largest_is_distinct {
        2.0 * phi.cos()
    } else {
        2.0 * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos()
    };
    let v = null_vector(&(b - Matrix3::from_diagonal_element(d)));
    // Orthonormal basis (u, w) of the plane orthogonal to v.
    let helper = if v.x.abs() <= v.y.abs() && v.x.abs() <= v.z.abs() {
        Vector3::x()
    } else if v.y.abs() <= v.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let u = v.cross(&helper).normalize();
    let w = v.cross(&u);
    let bu = b * u;
    let bw = b * w;
    let (m00, m01, m11) = (u.dot(&bu), u.dot(&bw), w.dot(&bw));
    let mean = 0.5 * (m00 + m11);
    let half = 0.5 * (m00 - m11);
    // Entries of order 1 (|b| ≤ √6): no overflow without `hypot`.
    let rad = (half * half + m01 * m01).sqrt();
    // Eigenvector of the larger root, written without cancellation.
    let (c, s) = if half >= 0.0 {
        (half + rad, m01)
    } else {
        (m01, rad - half)
    };
    let norm = (c * c + s * s).sqrt();
    let (c, s) = if norm > 0.0 { (c / norm, s / norm) } else { (1.0, 0.0) };
    let v_hi = c * u + s * w;
    let v_lo = c * w - s * u;
    let (lo, hi) = (mean - rad, mean + rad);
    let mut pairs = if largest_is_distinct {
        [(lo, v_lo), (hi, v_hi), (d, v)]
    } else {
        [(d, v), (lo, v_lo), (hi, v_hi)]
    };
    // Rounding can only swap neighbours that are (nearly) equal.
    if pairs[0].0 > pairs[1].0 {
        pairs.swap(0, 1);
    }
    if pairs[1].0 > pairs[2].0 {
        pairs.swap(1, 2);
    }
    if pairs[0].0 > pairs[1].0 {
        pairs.swap(0, 1);
    }
    SymEigen3 {
        values: Vector3::new(pairs[0].0 * p + q, pairs[1].0 * p + q, pairs[2].0 * p + q) * scale,
        vectors: Matrix3::from_columns(&[pairs[0].1, pairs[1].1, pairs[2].1]),
    }
}

/// A unit vector `v` with `m v ≈ 0` for a symmetric `m` of rank 2: the
/// largest cross product of two of its rows.
fn null_vector(m: &Matrix3<f64>) -> Vector3<f64> {
    let r0 = Vector3::new(m[(0, 0)], m[(0, 1)], m[(0, 2)]);
    let r1 = Vector3::new(m[(1, 0)], m[(1, 1)], m[(1, 2)]);
    let r2 = Vector3::new(m[(2, 0)], m[(2, 1)], m[(2, 2)]);
    let candidates = [r0.cross(&r1), r0.cross(&r2), r1.cross(&r2)];
    let mut best = candidates[0];
    let mut best_norm2 = best.norm_squared();
    for c in &candidates[1..] {
        let n2 = c.norm_squared();
        if n2 > best_norm2 {
            best = *c;
            best_norm2 = n2;
        }
    }
    if best_norm2 > 0.0 && best_norm2.is_finite() {
        best / best_norm2.sqrt()
    } else {
        Vector3::x()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SymmetricEigen;

    fn check(a: Matrix3<f64>) {
        let e = eigen(&a);
        let reference = SymmetricEigen::new(a);
        let mut expected: Vec<f64> = reference.eigenvalues.iter().copied().collect();
        expected.sort_by(f64::total_cmp);
        let norm = a.amax();
        for k in 0..3 {
            assert!(
                (e.values[k] - expected[k]).abs() <= 1e-14 * norm,
                "{a} -> {:?} vs {expected:?}",
                e.values
            );
        }
        // A V = V Λ and VᵀV = I to rounding.
        let residual = a * e.vectors - e.vectors * Matrix3::from_diagonal(&e.values);
        assert!(residual.amax() <= 1e-13 * norm, "{a}: residual {residual}");
        assert!((e.vectors.transpose() * e.vectors - Matrix3::identity()).norm() < 1e-13);
    }

    #[test]
    fn matches_the_iterative_decomposition() {
        // Generic, diagonal, repeated, rank-deficient, nearly repeated, tiny.
        check(Matrix3::new(4.0, 1.0, -2.0, 1.0, 3.0, 0.5, -2.0, 0.5, 1.0));
        check(Matrix3::from_diagonal(&Vector3::new(3.0, -1.0, 2.0)));
        check(Matrix3::identity() * 2.5);
        let u = Vector3::new(1.0, 2.0, -0.5).normalize();
        check(u * u.transpose());
        check(Matrix3::identity() - u * u.transpose());
        check(
            Matrix3::identity() - u * u.transpose() + 1e-9 * Matrix3::new(1.0, 0.2, 0.0, 0.2, 0.0, 0.1, 0.0, 0.1, -1.0),
        );
        check(1e-200 * Matrix3::new(4.0, 1.0, -2.0, 1.0, 3.0, 0.5, -2.0, 0.5, 1.0));
        check(Matrix3::zeros());
    }

    #[test]
    fn every_kind_of_spectrum_is_decomposed_to_rounding() {
        // Seeded rotations of spectra with a distinct largest or smallest
        // eigenvalue, a close pair at the top or the bottom (gaps of 1e-4 to
        // 1e-12 of the norm: the formula alone would lose half the digits),
        // mixed signs, a near triple, at scales from 1e-150 to 1e150, and
        // the same spectra on the diagonal in every order (zero
        // off-diagonals: the helper axis and the cross product of the rows
        // are then chosen among exact ties).
        let mut rng = crate::test_support::Rng::new(53);
        let mut spectra = vec![
            [1.0, 2.0, 3.0],
            [-3.0, 0.5, 1.0],
            [0.0, 0.0, 1.0],
            [0.0, 1.0, 1.0],
            [-1.0, -1.0, 2.0],
            [1.0, 1.0 + 1e-7, 1.0 + 2e-7],
        ];
        for gap in [1e-4, 1e-8, 1e-12] {
            spectra.push([0.3, 1.0, 1.0 + gap]);
            spectra.push([1.0, 1.0 + gap, 4.0]);
            spectra.push([-2.0, -2.0 + gap, 1.0]);
            spectra.push([-1.0, 2.0 - gap, 2.0]);
        }
        for values in spectra {
            for shift in 0..3 {
                let d = Vector3::new(values[shift], values[(shift + 1) % 3], values[(shift + 2) % 3]);
                check(Matrix3::from_diagonal(&d));
                check(Matrix3::from_diagonal(&Vector3::new(d.x, d.z, d.y)));
                for scale in [1e-150, 1.0, 1e150] {
                    let axis = Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian());
                    let r = nalgebra::Rotation3::from_scaled_axis(axis).into_inner();
                    let a = scale * r * Matrix3::from_diagonal(&d) * r.transpose();
                    check(0.5 * (a + a.transpose()));
                }
            }
        }
        // Rotations about one axis only: one row of the shifted matrix
        // vanishes, so two of the three cross products do.
        for (k, angle) in [0.3f64, 1.1, 2.0].iter().enumerate() {
            let mut axis = Vector3::zeros();
            axis[k] = *angle;
            let r = nalgebra::Rotation3::from_scaled_axis(axis).into_inner();
            for values in [[1.0, 2.0, 5.0], [1.0, 4.0, 5.0], [-1.0, 3.0, 3.0 + 1e-9]] {
                let a = r * Matrix3::from_diagonal(&Vector3::from(values)) * r.transpose();
                check(0.5 * (a + a.transpose()));
            }
        }
    }

    #[test]
    fn a_nearly_isotropic_matrix_keeps_its_eigenvalues() {
        // `I + ε S` with ε from 1e-100 to 1e-160: `A - qI` is of size ε, its
        // determinant (ε³) and `p³` underflow to 0 below ε ≈ 1e-103, and
        // `det(A - qI) / (2p³)` was 0/0, a NaN eigenvalue; `det((A - qI)/p)`
        // (the formula of the module docs) is of order 1, and so are the
        // rows' cross products and the 2×2 problem when the work is done in
        // units of p: the eigenvalues are 1 to an ulp, the eigenvectors
        // orthonormal.
        let s = Matrix3::new(0.0, 1.0, 0.5, 1.0, 0.0, -0.3, 0.5, -0.3, 0.0);
        for e in [1e-100, 1e-110, 1e-120, 1e-150, 1e-155, 1e-160] {
            check(Matrix3::identity() + e * s);
        }
    }

    #[test]
    fn non_finite_input_gives_nan() {
        let mut a = Matrix3::identity();
        a[(1, 2)] = f64::NAN;
        assert!(eigen(&a).values.iter().all(|x| x.is_nan()));
        a[(1, 2)] = f64::INFINITY;
        assert!(eigen(&a).values.iter().all(|x| x.is_nan()));
    }
}
