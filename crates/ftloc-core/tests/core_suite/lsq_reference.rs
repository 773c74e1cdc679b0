//! `lsq::solve` (closed-form 3×3 algebra) against the original formulation
//! kept here as a slow reference: `H` built from 3×3 matrix products
//! `Σ_cd A_cd E_cᵀ W E_d`, every decomposition by nalgebra's iterative
//! `SymmetricEigen`, residual covariances through the 3×6 map `B(p)`.
//!
//! Both compute the same quantities in a different order, so they agree to
//! rounding amplified by the conditioning: on well-conditioned data
//! (condition number of `H` ≲ 10⁴) that is far below the 1e-10 relative
//! tolerance used. The not-observable branch (parallel and nearly parallel
//! forces) is checked from first principles, not against the reference:
//! `parallel_forces_fix_the_line_through_the_contact_and_not_the_point`.

use crate::common;

use common::{NoiseSampler, Rng, cone_forces, exact_wrenches};
use ftloc_core::estimate::{Diagnostics, Estimate, PointFix};
use ftloc_core::line::LineOfAction;
use ftloc_core::lsq::{self, LsqConfig};
use ftloc_core::noise::{NoiseModel, residual_map};
use ftloc_core::wrench::skew;
use ftloc_core::{Wrench, WrenchMoments};
use nalgebra::{Matrix3, Matrix6, Point3, SymmetricEigen, Vector3};

/// The original `lsq::solve` (before the closed-form rewrite), verbatim up to
/// error handling.
fn reference_solve(moments: &WrenchMoments, config: &LsqConfig) -> Estimate {
    let s = moments.second_moment();
    let n_w = moments.weight_sum();
    let sff = moments.force_force();
    let sfm = moments.force_torque();
    let noise = &config.noise;
    let eiv = if config.bias_correction { n_w } else { 0.0 };

    let mut geometric = sff.trace() * Matrix3::identity() - sff;
    let sf = noise.force_covariance();
    geometric -= eiv * (sf.trace() * Matrix3::identity() - sf);
    let geo = SymmetricEigen::new(geometric);
    let (i_min, i_max) = argmin_argmax(&geo.eigenvalues);
    let lambda_max = geo.eigenvalues[i_max];
    let ratio = if lambda_max > 0.0 {
        (geo.eigenvalues[i_min] / lambda_max).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let spread_deg = 2.0 * ratio.sqrt().asin().to_degrees();
    let mut direction: Vector3<f64> = geo.eigenvectors.column(i_min).into_owned();
    if direction.dot(&moments.force_sum()) < 0.0 {
        direction = -direction;
    }

    let mut weight = Matrix3::identity();
    let mut system = NormalSystem::build(&sff, &sfm, &weight, noise, eiv);
    let mut point = system.solve_full();
    let mut geometry_ok = spread_deg >= config.observability.min_spread_deg && point.is_some();
    if geometry_ok {
        for _ in 0..config.gls_iterations {
            let Some(p) = point else { break };
            let Some(w) = noise.residual_covariance(&Point3::from(p)).try_inverse() else {
                break;
            };
            weight = 0.5 * (w + w.transpose());
            system = NormalSystem::build(&sff, &sfm, &weight, noise, eiv);
            let next = system.solve_full();
            let converged = matches!((next, point), (Some(a), Some(b)) if (a - b).norm() < 1e-13);
            point = next;
            if point.is_none() || converged {
                break;
            }
        }
        geometry_ok = point.is_some();
    }
    let (min_information, weakest_direction) = system.weakest();
    let weakest_std_m = if min_information > 0.0 {
        min_information.sqrt().recip()
    } else {
        f64::INFINITY
    };
    let observable = geometry_ok && weakest_std_m <= config.observability.max_std_m;
    let (point, covariance, on_line) = if observable {
        let p = point.unwrap_or_default();
        (Some(p), system.inverse(), p)
    } else {
        weight = Matrix3::identity();
        system = NormalSystem::build(&sff, &sfm, &weight, noise, eiv);
        (None, None, system.solve_without(&direction))
    };
    let b = residual_map(&Point3::from(on_line));
    let rss = (b * s * b.transpose()).trace();
    let chi_weight = noise
        .residual_covariance(&Point3::from(on_line))
        .try_inverse()
        .unwrap_or_else(Matrix3::zeros);
    let chi_square = (chi_weight * b * s * b.transpose()).trace();
    let mean_pitch_m = if sff.trace() > 0.0 {
        sfm.trace() / sff.trace()
    } else {
        0.0
    };
    Estimate {
        fix: point.zip(covariance).map(|(p, covariance)| PointFix {
            point: Point3::from(p),
            covariance,
        }),
        line: LineOfAction {
            point: Point3::from(on_line - direction * on_line.dot(&direction)),
            direction,
            pitch_m: mean_pitch_m,
        },
        diagnostics: Diagnostics {
            samples: moments.count(),
            spread_deg,
            min_information,
            weakest_std_m,
            weakest_direction,
            residual_rms_n_m: (rss.max(0.0) / n_w).sqrt(),
            chi_square,
            dof: (3.0 * n_w - 3.0).max(0.0),
            mean_pitch_m,
        },
    }
}

struct NormalSystem {
    h: Matrix3<f64>,
    g: Vector3<f64>,
    eigen: SymmetricEigen<f64, nalgebra::U3>,
}

impl NormalSystem {
    fn build(sff: &Matrix3<f64>, sfm: &Matrix3<f64>, weight: &Matrix3<f64>, noise: &NoiseModel, eiv: f64) -> Self {
        let basis = [skew(&Vector3::x()), skew(&Vector3::y()), skew(&Vector3::z())];
        let sf = noise.force_covariance();
        let sfm_noise = noise.cross_covariance();
        let mut h = Matrix3::zeros();
        let mut g = Vector3::zeros();
        for c in 0..3 {
            let ec_t_w = basis[c].transpose() * weight;
            for d in 0..3 {
                h += (sff[(c, d)] - eiv * sf[(c, d)]) * ec_t_w * basis[d];
            }
            let row: Vector3<f64> = (sfm.row(c) - eiv * sfm_noise.row(c)).transpose();
            g += ec_t_w * row;
        }
        let h = 0.5 * (h + h.transpose());
        Self {
            h,
            g,
            eigen: SymmetricEigen::new(h),
        }
    }

    fn solve_full(&self) -> Option<Vector3<f64>> {
        let lambda = &self.eigen.eigenvalues;
        let max = lambda.max();
        if !(lambda.min() > max * 1e-14 && max > 0.0) {
            return None;
        }
        let v = &self.eigen.eigenvectors;
        let p = -(v * Matrix3::from_diagonal(&lambda.map(|l| 1.0 / l)) * v.transpose() * self.g);
        p.iter().all(|x| x.is_finite()).then_some(p)
    }

    fn solve_without(&self, direction: &Vector3<f64>) -> Vector3<f64> {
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

    fn weakest(&self) -> (f64, Vector3<f64>) {
        let (i, _) = argmin_argmax(&self.eigen.eigenvalues);
        (
            self.eigen.eigenvalues[i],
            self.eigen.eigenvectors.column(i).into_owned(),
        )
    }

    fn inverse(&self) -> Option<Matrix3<f64>> {
        let v = &self.eigen.eigenvectors;
        let lambda = &self.eigen.eigenvalues;
        if lambda.min() <= 0.0 {
            return None;
        }
        Some(v * Matrix3::from_diagonal(&lambda.map(|l| 1.0 / l)) * v.transpose())
    }
}

fn argmin_argmax(v: &Vector3<f64>) -> (usize, usize) {
    let mut i_min = 0;
    let mut i_max = 0;
    for i in 1..3 {
        if v[i] < v[i_min] {
            i_min = i;
        }
        if v[i] > v[i_max] {
            i_max = i;
        }
    }
    (i_min, i_max)
}

const REL: f64 = 1e-10;

fn close(a: f64, b: f64, scale: f64, what: &str, case: &str) {
    assert!(
        (a - b).abs() <= REL * scale.abs().max(f64::MIN_POSITIVE),
        "{case}: {what}: {a:e} vs reference {b:e}"
    );
}

fn close_vec(a: &Vector3<f64>, b: &Vector3<f64>, what: &str, case: &str) {
    assert!(
        (a - b).norm() <= REL * b.norm().max(f64::MIN_POSITIVE),
        "{case}: {what}: {a} vs reference {b}"
    );
}

/// Unit vectors equal up to sign (an eigenvector's sign is arbitrary).
fn same_axis(a: &Vector3<f64>, b: &Vector3<f64>, what: &str, case: &str) {
    let d = (a - b).norm().min((a + b).norm());
    assert!(d <= REL, "{case}: {what}: {a} vs reference {b}");
}

/// Compares everything; the weakest direction only when it is an isolated
/// eigenvector of the reference's final `H` (otherwise it is arbitrary within
/// an eigen-plane), judged from the reported information and the line.
fn compare(fast: &Estimate, slow: &Estimate, case: &str) {
    let (f, s) = (&fast.diagnostics, &slow.diagnostics);
    assert_eq!(fast.observable(), slow.observable(), "{case}: observable");
    assert_eq!(fast.point().is_some(), slow.point().is_some(), "{case}: point");
    assert_eq!(f.samples, s.samples);
    if let (Some(p), Some(q)) = (fast.point(), slow.point()) {
        close_vec(&p.coords, &q.coords, "point", case);
    }
    if let (Some(c), Some(d)) = (fast.covariance(), slow.covariance()) {
        assert!(
            (c - d).norm() <= REL * d.norm(),
            "{case}: covariance {c} vs reference {d}"
        );
    }
    close(f.spread_deg, s.spread_deg, s.spread_deg, "spread_deg", case);
    close(
        f.min_information,
        s.min_information,
        s.min_information,
        "min_information",
        case,
    );
    close(f.weakest_std_m, s.weakest_std_m, s.weakest_std_m, "weakest_std_m", case);
    close(
        f.residual_rms_n_m,
        s.residual_rms_n_m,
        s.residual_rms_n_m,
        "residual_rms_nm",
        case,
    );
    close(f.chi_square, s.chi_square, s.chi_square, "chi_square", case);
    close(f.dof, s.dof, s.dof, "dof", case);
    close(
        f.mean_pitch_m,
        s.mean_pitch_m,
        s.mean_pitch_m.abs().max(1e-300),
        "mean_pitch_m",
        case,
    );
    close_vec(&fast.line.direction, &slow.line.direction, "line direction", case);
    // The line point is compared relative to the line's scale (its distance
    // from the origin, or at least a millimetre).
    let scale = slow.line.point.coords.norm().max(1e-3);
    assert!(
        (fast.line.point - slow.line.point).norm() <= REL * scale,
        "{case}: line point {} vs reference {}",
        fast.line.point,
        slow.line.point
    );
    same_axis(&f.weakest_direction, &s.weakest_direction, "weakest direction", case);
}

fn noise_models() -> Vec<NoiseModel> {
    let mut full = Matrix6::zeros();
    let l = Matrix6::from_fn(|i, j| {
        if j > i {
            0.0
        } else if i == j {
            [0.05, 0.04, 0.06, 0.002, 0.003, 0.0015][i]
        } else {
            0.0003 * ((i * 7 + j * 3) % 5) as f64 - 0.0006
        }
    });
    full += l * l.transpose();
    vec![
        NoiseModel::isotropic(0.05, 0.002).unwrap(),
        NoiseModel::per_axis(Vector3::new(0.03, 0.05, 0.04), Vector3::new(0.002, 0.001, 0.0015)).unwrap(),
        NoiseModel::from_covariance(full).unwrap(),
    ]
}

fn configs(noise: NoiseModel) -> Vec<LsqConfig> {
    let default = LsqConfig::new(noise);
    vec![
        default,
        LsqConfig {
            gls_iterations: 0,
            ..default
        },
        LsqConfig {
            bias_correction: false,
            ..default
        },
        LsqConfig {
            gls_iterations: 8,
            ..default
        },
    ]
}

/// A seeded collision: `n` samples in a cone of half-angle `cone_deg`,
/// sample weights in [0.5, 1.5] when `weighted`.
fn moments(rng: &mut Rng, noise: &NoiseModel, n: usize, cone_deg: f64, weighted: bool) -> WrenchMoments {
    let truth = rng.point_in_cube(0.15);
    let axis = rng.unit_vector();
    let forces = cone_forces(rng, n, &axis, cone_deg.to_radians(), 2.0, 15.0);
    let ws: Vec<Wrench> = NoiseSampler::new(noise).add_all(rng, &exact_wrenches(&truth, &forces));
    let mut m = WrenchMoments::new();
    for w in &ws {
        let weight = if weighted { rng.range(0.5, 1.5) } else { 1.0 };
        m.push_weighted(w, weight);
    }
    m
}

#[test]
fn matches_the_reference_on_well_conditioned_data() {
    let mut rng = Rng::new(20261214);
    let mut observable = 0;
    for (k, noise) in noise_models().into_iter().enumerate() {
        for (c, config) in configs(noise).into_iter().enumerate() {
            for trial in 0..40 {
                let n = 5 + (rng.next_u64() % 200) as usize;
                let cone_deg = rng.range(10.0, 80.0);
                let m = moments(&mut rng, &noise, n, cone_deg, trial % 2 == 1);
                let fast = lsq::solve(&m, &config).unwrap();
                let slow = reference_solve(&m, &config);
                let case = format!("noise {k} config {c} trial {trial} (n {n}, cone {cone_deg:.1} deg)");
                observable += usize::from(slow.observable());
                compare(&fast, &slow, &case);
            }
        }
    }
    // Nearly all cases report a point, so the point and covariance are compared.
    assert!(observable >= 3 * 4 * 40 * 9 / 10, "{observable}");
}

/// Distance (m) of `p` from a line.
fn distance_from_line(p: &Point3<f64>, line: &LineOfAction) -> f64 {
    let r = p - line.point;
    (r - line.direction * r.dot(&line.direction)).norm()
}

/// The not-observable branch from first principles, not against a copy of
/// the code: noise-free point forces at a known contact `p`, in pairs of
/// equal magnitude along two directions at an angle `α` about a direction
/// `d` (their bisector). Every line of action passes through `p`.
///
/// The geometric matrix `Σ |f|² (I - f̂ f̂ᵀ)` of such pairs has the
/// eigenvalues `1 - cos α` along `d`, `1 + cos α` across it in the forces'
/// plane and 2 normal to that plane (times `Σ |f|²`): the spread
/// `2 asin √(λmin/λmax)` is `α` itself. Below `min_spread_deg` every point of
/// the line through `p` along `d` explains the data (exactly so at `α = 0`,
/// to within `sin²(α/2)` of the torque scale below it), so only that line may
/// be reported: no point, no covariance, `observable` false. Above the
/// threshold the point is `p`. With the spread above the threshold but a
/// `max_std_m` below any sd the data can give, the result is again the line
/// through `p` along the weakest direction, `d`.
#[test]
fn parallel_forces_fix_the_line_through_the_contact_and_not_the_point() {
    // Noise far below the forces (1e-9 N against 2-15 N): the bias
    // correction moves the spread by about 1e-19 relative. The estimator
    // weighs residuals by `Σr(p)⁻¹ = (σm² I + σf² [p]×[p]×ᵀ)⁻¹`; with
    // `σf |p| ≤ 1.5e-3 σm` that weight is isotropic to about 2e-6, so the
    // weakest direction of the information is `d` to within about 1e-6 rad.
    let noise = NoiseModel::isotropic(1e-9, 1e-7).unwrap();
    let config = LsqConfig::new(noise);
    let threshold_deg = config.observability.min_spread_deg;
    let mut rng = Rng::new(7);
    let mut outcomes = [0usize; 2];
    for trial in 0..20 {
        let p = rng.point_in_cube(0.15);
        let d = rng.unit_vector();
        let helper = if d.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let across = d.cross(&helper).normalize();
        let magnitudes: Vec<f64> = (0..10 + trial).map(|_| rng.range(2.0, 15.0)).collect();
        for alpha_deg in [0.0, 0.2, 0.9, 1.1, 3.0, 20.0] {
            let half = (alpha_deg / 2.0f64).to_radians();
            let mut m = WrenchMoments::new();
            for &magnitude in &magnitudes {
                for side in [1.0, -1.0] {
                    let f = (d * half.cos() + across * (side * half.sin())) * magnitude;
                    m.push(&Wrench::from_point_force(&p, &f));
                }
            }
            let case = format!("trial {trial}, alpha {alpha_deg} deg, p {p:?}, d {d:?}");
            let e = lsq::solve(&m, &config).unwrap();
            let spread = e.diagnostics.spread_deg;
            // Rounding of the eigenvalues (a few ulps of the largest) is all
            // that separates the spread from `α`: at `α = 0` it leaves
            // `2 asin √(16 ε)` ≈ 7e-6°, above that a relative 1e-6 is ample.
            let floor_deg = (2.0 * (16.0 * f64::EPSILON).sqrt()).to_degrees();
            assert!(
                (spread - alpha_deg).abs() <= floor_deg + 1e-6 * alpha_deg,
                "{case}: spread {spread}"
            );
            let observable = alpha_deg >= threshold_deg;
            outcomes[usize::from(observable)] += 1;
            assert_eq!(e.observable(), observable, "{case}");
            if observable {
                let q = e.point().unwrap_or_else(|| panic!("{case}: no point"));
                assert!((q - p).norm() < 1e-7, "{case}: point {q:?}");
                assert!(e.covariance().is_some(), "{case}");
            } else {
                assert!(e.point().is_none() && e.covariance().is_none(), "{case}: {e:?}");
                // The line: along the mean force, through the contact.
                assert!(
                    e.line.direction.dot(&d) > 1.0 - 1e-9,
                    "{case}: direction {:?}",
                    e.line.direction
                );
                assert!(distance_from_line(&p, &e.line) < 1e-9, "{case}: {:?}", e.line);
            }
            if alpha_deg == 20.0 {
                // Spread enough, but an sd limit no data can meet.
                let mut strict = config;
                strict.observability.max_std_m = 1e-30;
                let e = lsq::solve(&m, &strict).unwrap();
                assert!(
                    !e.observable() && e.point().is_none() && e.covariance().is_none(),
                    "{case}: {e:?}"
                );
                assert!(e.diagnostics.weakest_std_m > 1e-30, "{case}");
                assert!(e.diagnostics.weakest_direction.dot(&d).abs() > 1.0 - 1e-9, "{case}");
                assert!(
                    e.line.direction.dot(&d) > 1.0 - 1e-9,
                    "{case}: direction {:?}",
                    e.line.direction
                );
                assert!(distance_from_line(&p, &e.line) < 1e-9, "{case}: {:?}", e.line);
            }
        }
    }
    assert_eq!(outcomes, [60, 60]);
}
