//! Property tests: frame equivariance and force-scale invariance of every
//! estimator; arbitrary (also NaN and infinite) input never panics and never
//! yields a NaN.

use crate::common;

use common::{NoiseSampler, Rng, cone_forces, exact_wrenches};
use ftloc_core::surface::{Cylinder, Plane, Probe, Sphere, Surface, estimate_on_surface};
use ftloc_core::wrench::skew;
use ftloc_core::{Estimate, NoiseModel, Wrench, lsq, paper, robust};
use nalgebra::{Isometry3, Matrix6, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

/// A noisy collision: contact, 8–30 samples in a 15–50° cone, per-axis noise.
fn noisy_scene(seed: u64) -> (Point3<f64>, Vec<Wrench>, NoiseModel) {
    let mut rng = Rng::new(seed);
    let truth = rng.point_in_cube(0.15);
    let axis = rng.unit_vector();
    let n = 8 + (rng.next_u64() % 23) as usize;
    let spread = rng.range(15f64.to_radians(), 50f64.to_radians());
    let forces = cone_forces(&mut rng, n, &axis, spread, 2.0, 15.0);
    let noise = NoiseModel::per_axis(Vector3::new(0.03, 0.05, 0.04), Vector3::new(0.002, 0.001, 0.0015)).unwrap();
    let ws = NoiseSampler::new(&noise).add_all(&mut rng, &exact_wrenches(&truth, &forces));
    (truth, ws, noise)
}

/// The noise model of the same sensor seen in frame B: `w_b = T w_a`,
/// `T = [[R, 0], [[t]× R, R]]`, `Σ_b = T Σ_a Tᵀ`.
fn transformed_noise(noise: &NoiseModel, b_from_a: &Isometry3<f64>) -> NoiseModel {
    let r = b_from_a.rotation.to_rotation_matrix().into_inner();
    let mut t = Matrix6::zeros();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    t.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    t.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(skew(&b_from_a.translation.vector) * r));
    let c = t * noise.covariance() * t.transpose();
    NoiseModel::from_covariance(0.5 * (c + c.transpose())).unwrap()
}

fn isometry(t: [f64; 3], euler: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_euler_angles(euler[0], euler[1], euler[2]),
    )
}

/// The three estimators.
fn estimates(ws: &[Wrench], noise: NoiseModel) -> [Estimate; 3] {
    [
        lsq::estimate(ws, &lsq::LsqConfig::new(noise)).unwrap(),
        paper::estimate(ws, &paper::PaperConfig::new(noise)).unwrap(),
        robust::estimate(ws, &robust::RobustConfig::new(noise))
            .unwrap()
            .estimate,
    ]
}

const NAMES: [&str; 3] = ["lsq", "paper", "robust"];

/// Rounding-level agreement: far below the estimate's own standard deviation.
fn rounding_tolerance(e: &Estimate) -> f64 {
    1e-12 + 1e-6 * e.covariance().map_or(0.0, |c| c.trace().sqrt())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, .. ProptestConfig::default() })]

    #[test]
    fn noisy_estimates_move_with_the_frame(
        seed in any::<u64>(),
        t in prop::array::uniform3(-1.0f64..1.0),
        euler in prop::array::uniform3(-3.1f64..3.1),
    ) {
        let (_, ws_a, noise_a) = noisy_scene(seed);
        let b_from_a = isometry(t, euler);
        let ws_b: Vec<Wrench> = ws_a.iter().map(|w| w.transformed(&b_from_a)).collect();
        let noise_b = transformed_noise(&noise_a, &b_from_a);
        let (ea, eb) = (estimates(&ws_a, noise_a), estimates(&ws_b, noise_b));
        for k in [0, 2] {
            // Least squares and robust: exactly equivariant (GLS, EIV and Mahalanobis
            // gates only see frame-free quantities when the noise model moves too).
            prop_assert_eq!(ea[k].point().is_some(), eb[k].point().is_some(), "{}", NAMES[k]);
            if let (Some(pa), Some(pb)) = (ea[k].point(), eb[k].point()) {
                let moved = b_from_a * pa;
                prop_assert!((moved - pb).norm() <= rounding_tolerance(&ea[k]), "{}: {:e}", NAMES[k], (moved - pb).norm());
                let (ca, cb) = (ea[k].covariance().unwrap(), eb[k].covariance().unwrap());
                let r = b_from_a.rotation.to_rotation_matrix().into_inner();
                prop_assert!((r * ca * r.transpose() - cb).norm() <= 1e-6 * ca.norm());
            }
        }
        // The source method is translation-equivariant with noise (its plane choice
        // depends only on the forces' directions in the frame)...
        let shift = isometry(t, [0.0; 3]);
        let ws_s: Vec<Wrench> = ws_a.iter().map(|w| w.transformed(&shift)).collect();
        let es = paper::estimate(&ws_s, &paper::PaperConfig::new(transformed_noise(&noise_a, &shift))).unwrap();
        if let (Some(pa), Some(ps)) = (ea[1].point(), es.point()) {
            prop_assert!((pa + shift.translation.vector - ps).norm() <= rounding_tolerance(&ea[1]));
        }
    }

    #[test]
    fn noise_free_estimates_move_with_the_frame(
        seed in any::<u64>(),
        t in prop::array::uniform3(-1.0f64..1.0),
        euler in prop::array::uniform3(-3.1f64..3.1),
    ) {
        // ...and, like every method, fully equivariant on exact data.
        let mut rng = Rng::new(seed);
        let truth = rng.point_in_cube(0.15);
        let axis = rng.unit_vector();
        let forces = cone_forces(&mut rng, 12, &axis, 0.6, 2.0, 15.0);
        let ws_a = exact_wrenches(&truth, &forces);
        let b_from_a = isometry(t, euler);
        let ws_b: Vec<Wrench> = ws_a.iter().map(|w| w.transformed(&b_from_a)).collect();
        let noise = NoiseModel::isotropic(1e-9, 1e-10).unwrap();
        let truth_b = b_from_a * truth;
        for (k, e) in estimates(&ws_b, transformed_noise(&noise, &b_from_a)).iter().enumerate() {
            prop_assert!((e.point().unwrap() - truth_b).norm() < 1e-9, "{}", NAMES[k]);
        }
    }

    #[test]
    fn estimates_do_not_depend_on_the_force_scale(seed in any::<u64>(), log_scale in -3.0f64..3.0) {
        // Scaling every wrench by s (and the noise standard deviations with it)
        // leaves every line, weight and gate unchanged.
        let s = 10f64.powf(log_scale);
        let (_, ws, noise) = noisy_scene(seed);
        let scaled: Vec<Wrench> = ws.iter().map(|w| Wrench::new(w.force * s, w.torque * s)).collect();
        let (e1, e2) = (estimates(&ws, noise), estimates(&scaled, noise.scaled(s * s)));
        for k in 0..3 {
            prop_assert_eq!(e1[k].point().is_some(), e2[k].point().is_some(), "{}", NAMES[k]);
            if let (Some(p1), Some(p2)) = (e1[k].point(), e2[k].point()) {
                prop_assert!((p1 - p2).norm() <= rounding_tolerance(&e1[k]), "{}: {:e}", NAMES[k], (p1 - p2).norm());
                prop_assert!((e1[k].covariance().unwrap() - e2[k].covariance().unwrap()).norm() <= 1e-6 * e1[k].covariance().unwrap().norm());
            }
        }
    }

    #[test]
    fn arbitrary_input_never_panics_and_never_yields_nan(
        values in prop::collection::vec(prop::array::uniform6(prop::num::f64::ANY), 0..6),
    ) {
        let ws: Vec<Wrench> = values
            .iter()
            .map(|v| Wrench::new(Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5])))
            .collect();
        let any_non_finite = values.iter().flatten().any(|x| !x.is_finite());
        let noise = NoiseModel::isotropic(0.01, 0.001).unwrap();
        let finite_estimate = |e: &Estimate| {
            e.point().is_none_or(|p| p.iter().all(|x| x.is_finite()))
                && e.covariance().is_none_or(|c| c.iter().all(|x| x.is_finite()))
                && e.line.direction.iter().chain(e.line.point.iter()).all(|x| x.is_finite())
        };
        let results = [
            lsq::estimate(&ws, &lsq::LsqConfig::new(noise)),
            paper::estimate(&ws, &paper::PaperConfig::new(noise)),
            robust::estimate(&ws, &robust::RobustConfig::new(noise)).map(|r| r.estimate),
        ];
        for (k, r) in results.iter().enumerate() {
            if any_non_finite {
                prop_assert!(r.is_err(), "{} accepted a non-finite sample", NAMES[k]);
            }
            if let Ok(e) = r {
                prop_assert!(finite_estimate(e), "{} produced a non-finite estimate {:?}", NAMES[k], e);
            }
        }
        if ws.len() >= 2 {
            match paper::intersect_pair(&ws[0], &ws[1]) {
                Ok(Some(hit)) => prop_assert!(hit.point.iter().all(|x| x.is_finite())),
                Ok(None) => {}
                Err(_) => prop_assert!(values[..2].iter().flatten().any(|x| !x.is_finite())),
            }
        }
        let surfaces: [&dyn Surface; 4] = [
            &Plane::new(Point3::new(0.0, 0.0, 0.1), Vector3::z()).unwrap(),
            &Sphere::new(Point3::origin(), 0.1).unwrap(),
            &Cylinder::new(Point3::origin(), Vector3::z(), 0.2, 0.05).unwrap(),
            &Probe::new(Vector3::z(), 0.15).unwrap(),
        ];
        for surface in surfaces {
            for w in &ws {
                if let Ok(Some(c)) = surface.intersect(w) {
                    prop_assert!(c.point.iter().chain(c.normal.iter()).all(|x| x.is_finite()));
                }
            }
            match estimate_on_surface(&ws, surface) {
                Ok(Some(p)) => prop_assert!(p.iter().all(|x| x.is_finite())),
                Ok(None) => {}
                Err(_) => {}
            }
            if any_non_finite {
                prop_assert!(estimate_on_surface(&ws, surface).is_err());
            }
        }
    }
}
