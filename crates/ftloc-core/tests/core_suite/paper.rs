//! The source method: equal to the exact two-line intersection on noise-free
//! pairs whichever plane it picks; its plane choice follows its criterion;
//! the pair covariance is honest; the search is a minimum over sequential pairs.

use crate::common;

use std::collections::HashSet;

use common::{NoiseSampler, Rng, cone_forces, exact_wrenches};
use ftloc_core::paper::{self, PaperConfig, PaperScore, ProjectionPlane, intersect_pair};
use ftloc_core::{LineOfAction, NoiseModel, Wrench, closest_points};
use nalgebra::{Point3, Vector3};

/// The criterion exactly as the source prints it, for non-zero denominators.
fn source_theta(plane: ProjectionPlane, f1: &Vector3<f64>, f2: &Vector3<f64>) -> f64 {
    match plane {
        ProjectionPlane::Xoy => (f1.y / f1.x - f2.y / f2.x).abs(),
        ProjectionPlane::Xoz => (f1.z / f1.x - f2.z / f2.x).abs(),
        ProjectionPlane::Yoz => (f1.y / f1.z - f2.y / f2.z).abs(),
    }
}

#[test]
fn equals_the_exact_intersection_whichever_plane_it_picks() {
    let mut rng = Rng::new(11);
    let mut planes_seen = HashSet::new();
    for trial in 0..3000 {
        let truth = rng.point_in_cube(0.3);
        let f1 = rng.unit_vector() * rng.range(0.5, 20.0);
        let f2 = rng.unit_vector() * rng.range(0.5, 20.0);
        if f1.normalize().cross(&f2.normalize()).norm() < 0.05 {
            continue; // nearly parallel: rounding, not the method, would dominate
        }
        let (w1, w2) = (
            Wrench::from_point_force(&truth, &f1),
            Wrench::from_point_force(&truth, &f2),
        );
        let hit = intersect_pair(&w1, &w2).unwrap().expect("non-parallel lines intersect");
        let exact = closest_points(
            &LineOfAction::from_wrench(&w1).unwrap(),
            &LineOfAction::from_wrench(&w2).unwrap(),
            0.0,
        )
        .unwrap();
        assert!(
            (hit.point - exact.midpoint()).norm() < 1e-9,
            "trial {trial} on {:?}",
            hit.plane
        );
        assert!((hit.point - truth).norm() < 1e-9, "trial {trial}");
        assert!((hit.on_first - truth).norm() < 1e-9 && (hit.on_second - truth).norm() < 1e-9);

        // The plane choice follows the criterion, which matches the printed formula.
        let thetas = ProjectionPlane::ALL.map(|p| p.criterion(&f1, &f2));
        for (plane, theta) in ProjectionPlane::ALL.iter().zip(thetas) {
            let printed = source_theta(*plane, &f1, &f2);
            assert!(
                (theta - printed).abs() <= 1e-12 * printed.max(1.0),
                "{plane:?}: {theta} vs {printed}"
            );
        }
        let max = thetas.iter().cloned().fold(0.0, f64::max);
        assert_eq!(hit.theta, max);
        let first_max = ProjectionPlane::ALL[thetas.iter().position(|t| *t == max).unwrap()];
        assert_eq!(hit.plane, first_max);
        planes_seen.insert(hit.plane);
    }
    assert_eq!(planes_seen.len(), 3, "every plane was exercised");
}

#[test]
fn zero_force_components_choose_the_meaningful_plane() {
    let truth = Point3::new(0.02, 0.05, 0.1);
    // Fx1 = 0: its XOY and XOZ slopes are infinite, the other's are finite: θ = ∞ on XOY (first).
    let f1 = Vector3::new(0.0, 1.0, -2.0);
    let f2 = Vector3::new(1.0, 0.5, -2.0);
    let hit = intersect_pair(
        &Wrench::from_point_force(&truth, &f1),
        &Wrench::from_point_force(&truth, &f2),
    )
    .unwrap()
    .unwrap();
    assert_eq!(hit.plane, ProjectionPlane::Xoy);
    assert_eq!(hit.theta, f64::INFINITY);
    assert!((hit.point - truth).norm() < 1e-12);
    // Both forces in the YOZ plane (Fx = 0): XOY and XOZ projections are parallel (θ = 0), YOZ is used.
    let f1 = Vector3::new(0.0, 1.0, -2.0);
    let f2 = Vector3::new(0.0, -1.0, -2.0);
    let hit = intersect_pair(
        &Wrench::from_point_force(&truth, &f1),
        &Wrench::from_point_force(&truth, &f2),
    )
    .unwrap()
    .unwrap();
    assert_eq!(hit.plane, ProjectionPlane::Yoz);
    assert!((hit.theta - 1.0).abs() < 1e-15);
    assert!((hit.point - truth).norm() < 1e-12);
    // Parallel and zero forces are degenerate, NaN is an error.
    let w = Wrench::from_point_force(&truth, &f1);
    assert!(
        intersect_pair(&w, &Wrench::from_point_force(&truth, &(f1 * -3.0)))
            .unwrap()
            .is_none()
    );
    assert!(intersect_pair(&w, &Wrench::default()).unwrap().is_none());
    let nan = Wrench::new(Vector3::new(f64::NAN, 0.0, 1.0), Vector3::zeros());
    assert!(intersect_pair(&w, &nan).is_err());
}

#[test]
fn the_pair_covariance_is_honest_nees_near_3() {
    // Two samples give one candidate, so there is no selection effect: the
    // linearised covariance should make the NEES follow χ²(3), mean 3 (sd of the
    // mean over 600 trials: √6/√600 = 0.1).
    let noise = NoiseModel::isotropic(0.02, 0.002).unwrap();
    let sampler = NoiseSampler::new(&noise);
    let config = PaperConfig::new(noise);
    let mut rng = Rng::new(12);
    let mut sum = 0.0;
    let trials = 600;
    for _ in 0..trials {
        let truth = rng.point_in_cube(0.1);
        let axis = rng.unit_vector();
        let helper = axis.cross(&rng.unit_vector()).normalize();
        // Two forces 60 degrees apart, 10 N.
        let f1 = axis * 10.0;
        let f2 = (axis * 0.5 + helper * 0.75f64.sqrt()) * 10.0;
        let ws = sampler.add_all(&mut rng, &exact_wrenches(&truth, &[f1, f2]));
        let e = paper::estimate(&ws, &config).unwrap();
        sum += e.nees(&truth).expect("observable");
    }
    let mean = sum / trials as f64;
    eprintln!("paper pair NEES mean over {trials} trials: {mean:.3}");
    assert!((2.5..=3.5).contains(&mean), "paper pair NEES mean {mean}");
}

#[test]
fn the_search_keeps_the_least_score_over_sequential_pairs() {
    let noise = NoiseModel::isotropic(0.05, 0.005).unwrap();
    let sampler = NoiseSampler::new(&noise);
    let mut rng = Rng::new(13);
    let truth = Point3::new(0.03, -0.01, 0.14);
    let forces = cone_forces(&mut rng, 40, &Vector3::new(0.1, 0.2, -1.0), 0.5, 3.0, 12.0);
    let ws = sampler.add_all(&mut rng, &exact_wrenches(&truth, &forces));
    for stride in [1, 3, 20] {
        let config = PaperConfig::new(noise).with_pair_stride(stride).unwrap();
        let best = paper::search(&ws, &config).unwrap().unwrap();
        assert_eq!(best.second_index, best.first_index + stride);
        // Brute force: the RMS residual of every sequential pair's candidate.
        let rms = |p: &Point3<f64>| {
            (ws.iter().map(|w| w.torque_residual(p).norm_squared()).sum::<f64>() / ws.len() as f64).sqrt()
        };
        let mut min = f64::INFINITY;
        for i in 0..ws.len() - stride {
            if let Some(hit) = intersect_pair(&ws[i], &ws[i + stride]).unwrap() {
                min = min.min(rms(&hit.point));
            }
        }
        assert!((best.score_n_m - min).abs() <= 1e-12 * min, "stride {stride}");
        assert!((rms(&best.intersection.point) - best.score_n_m).abs() <= 1e-12 * min);
        let estimate = paper::estimate(&ws, &config).unwrap();
        assert_eq!(estimate.point(), Some(best.intersection.point));
    }
    // The other reading of the score: the pair's own residual.
    let own = PaperConfig {
        score: PaperScore::OwnPair,
        ..PaperConfig::new(noise)
    };
    let best = paper::search(&ws, &own).unwrap().unwrap();
    let pair = [ws[best.first_index], ws[best.second_index]];
    let own_rms = (pair
        .iter()
        .map(|w| w.torque_residual(&best.intersection.point).norm_squared())
        .sum::<f64>()
        / 2.0)
        .sqrt();
    assert!((own_rms - best.score_n_m).abs() <= 1e-12 * own_rms.max(1e-300));
}
