//! Noise-free recovery by every estimator; parallel forces (unobservable,
//! right line) and nearly parallel ones (covariance ~ 1/angle²).

use crate::common;

use common::{NoiseSampler, Rng, cone_forces, exact_wrenches};
use ftloc_core::{Estimate, NoiseModel, Wrench, lsq, paper, robust};
use nalgebra::{Point3, Vector3};

/// A noise model small enough that exact data are "noise-free" at 1e-9 m,
/// yet a valid (positive-definite) model.
fn tiny_noise() -> NoiseModel {
    NoiseModel::isotropic(1e-9, 1e-10).unwrap()
}

fn all_estimates(wrenches: &[Wrench], noise: NoiseModel) -> [(&'static str, Estimate); 3] {
    let lsq = lsq::estimate(wrenches, &lsq::LsqConfig::new(noise)).unwrap();
    let paper = paper::estimate(wrenches, &paper::PaperConfig::new(noise)).unwrap();
    let robust = robust::estimate(wrenches, &robust::RobustConfig::new(noise))
        .unwrap()
        .estimate;
    [("lsq", lsq), ("paper", paper), ("robust", robust)]
}

#[test]
fn every_method_recovers_a_random_noise_free_contact_to_1e9_m() {
    let mut rng = Rng::new(1);
    for scene in 0..40 {
        let truth = rng.point_in_cube(0.2);
        let axis = rng.unit_vector();
        let n = 3 + (rng.next_u64() % 30) as usize;
        let spread_rad = rng.range(0.2, 1.2);
        let forces = cone_forces(&mut rng, n, &axis, spread_rad, 1.0, 20.0);
        let ws = exact_wrenches(&truth, &forces);
        for (name, e) in all_estimates(&ws, tiny_noise()) {
            let p = e
                .point()
                .unwrap_or_else(|| panic!("{name}: scene {scene} not observable"));
            assert!(
                (p - truth).norm() < 1e-9,
                "{name} scene {scene}: error {:.3e} m",
                (p - truth).norm()
            );
            assert!(e.observable());
        }
    }
}

#[test]
fn parallel_forces_are_unobservable_by_every_method_with_the_right_line() {
    let truth = Point3::new(0.02, -0.03, 0.15);
    let u = Vector3::new(0.2, -0.3, -1.0).normalize();
    let forces: Vec<_> = [2.0, 5.0, -3.0, 8.0, 4.0, 6.5].iter().map(|s| u * *s).collect();
    let ws = exact_wrenches(&truth, &forces);
    for (name, e) in all_estimates(&ws, tiny_noise()) {
        assert!(
            e.point().is_none() && e.covariance().is_none(),
            "{name} invented a point"
        );
        assert!(!e.observable(), "{name}");
        assert!(
            e.line.direction.cross(&u).norm() < 1e-9,
            "{name}: direction {:?}",
            e.line.direction
        );
        assert!(e.line.distance_to(&truth) < 1e-9, "{name}: line misses the contact");
    }

    // The same with realistic noise: the line is right within its own noise.
    let noise = NoiseModel::isotropic(0.02, 0.002).unwrap();
    let sampler = NoiseSampler::new(&noise);
    let mut rng = Rng::new(2);
    let forces: Vec<_> = (0..200).map(|i| u * (4.0 + (i % 7) as f64)).collect();
    let ws = sampler.add_all(&mut rng, &exact_wrenches(&truth, &forces));
    // Position of one line across its direction: sd ~ sqrt(sm² + |p|² sf²)/|F|; the
    // mean line of n samples has sd / sqrt(n). Allow 5 of those.
    let mean_f = forces.iter().map(|f| f.norm()).sum::<f64>() / forces.len() as f64;
    let sd_line = (0.002f64.powi(2) + truth.coords.norm_squared() * 0.02f64.powi(2)).sqrt() / mean_f;
    let tolerance = 5.0 * sd_line / (forces.len() as f64).sqrt();
    for (name, e) in all_estimates(&ws, noise) {
        assert!(e.point().is_none(), "{name} invented a point from parallel forces");
        assert!(
            e.line.distance_to(&truth) < tolerance,
            "{name}: {} > {tolerance}",
            e.line.distance_to(&truth)
        );
    }
}

/// Largest eigenvalue of a covariance.
fn worst_variance(e: &Estimate) -> f64 {
    nalgebra::SymmetricEigen::new(e.covariance().expect("observable"))
        .eigenvalues
        .max()
}

#[test]
fn covariance_of_two_nearly_parallel_lines_grows_as_one_over_angle_squared() {
    // Two lines through the contact at angle α: the position along them is known
    // to ~ sd_line / sin α, so the worst variance scales as 1/α².
    let truth = Point3::new(0.01, 0.02, 0.12);
    let noise = NoiseModel::isotropic(0.01, 0.001).unwrap();
    let observability = lsq::Observability {
        min_spread_deg: 0.0,
        max_std_m: 1e3,
    };
    let angles_deg = [1.0, 2.0, 4.0, 8.0];
    let mut worst = [[0.0; 4]; 2];
    for (k, alpha_deg) in angles_deg.iter().enumerate() {
        let a = f64::to_radians(*alpha_deg);
        let f1 = Vector3::new(0.0, 0.0, -5.0);
        let f2 = Vector3::new(5.0 * a.sin(), 0.0, -5.0 * a.cos());
        let ws = exact_wrenches(&truth, &[f1, f2]);
        // The data are exact: no errors-in-variables term to remove from them.
        let lsq_config = lsq::LsqConfig {
            observability,
            bias_correction: false,
            ..lsq::LsqConfig::new(noise)
        };
        let paper_config = paper::PaperConfig {
            observability,
            bias_correction: false,
            ..paper::PaperConfig::new(noise)
        };
        worst[0][k] = worst_variance(&lsq::estimate(&ws, &lsq_config).unwrap());
        worst[1][k] = worst_variance(&paper::estimate(&ws, &paper_config).unwrap());
    }
    for (name, w) in ["lsq", "paper"].iter().zip(worst) {
        for k in 1..4 {
            // Doubling the angle divides the variance by ~4 (sin, not the angle: within 1 %).
            let slope = (w[k] / w[k - 1]).ln() / 2f64.ln();
            assert!(
                (slope + 2.0).abs() < 0.05,
                "{name}: log-log slope {slope} between {} and {} deg",
                angles_deg[k - 1],
                angles_deg[k]
            );
        }
    }
}
