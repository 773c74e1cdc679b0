//! Seeded Monte-Carlo checks of the stated uncertainty: least squares with
//! the errors-in-variables correction is unbiased within its standard error,
//! its NEES averages 3; without the correction the bias toward the sensor
//! origin is visible; the robust estimator's sandwich covariance is honest.

use crate::common;

use common::{NoiseSampler, Rng, cone_forces, exact_wrenches, mean_and_standard_error};
use ftloc_core::{NoiseModel, lsq, robust};
use nalgebra::{Point3, Vector3};

/// One fixed geometry, fresh forces and noise per trial: 20 samples, 20° cone,
/// 4–8 N, contact 0.15 m from the sensor; force noise 2 % of the force.
struct Scene {
    truth: Point3<f64>,
    axis: Vector3<f64>,
    noise: NoiseModel,
}

const TRIALS: usize = 600;
const SAMPLES: usize = 20;

fn scene() -> Scene {
    Scene {
        truth: Point3::new(0.03, -0.02, 0.145),
        axis: Vector3::new(0.3, 0.1, -1.0),
        noise: NoiseModel::per_axis(Vector3::new(0.12, 0.12, 0.15), Vector3::new(0.004, 0.004, 0.003)).unwrap(),
    }
}

fn errors(config: &lsq::LsqConfig, seed: u64) -> (Vec<Vector3<f64>>, Vec<f64>) {
    let s = scene();
    let sampler = NoiseSampler::new(&s.noise);
    let mut rng = Rng::new(seed);
    let mut errs = Vec::new();
    let mut nees = Vec::new();
    for _ in 0..TRIALS {
        let forces = cone_forces(&mut rng, SAMPLES, &s.axis, 20f64.to_radians(), 4.0, 8.0);
        let ws = sampler.add_all(&mut rng, &exact_wrenches(&s.truth, &forces));
        let e = lsq::estimate(&ws, config).unwrap();
        errs.push(e.point().expect("observable") - s.truth);
        nees.push(e.nees(&s.truth).unwrap());
    }
    (errs, nees)
}

#[test]
fn corrected_least_squares_is_unbiased_and_its_nees_averages_3() {
    let config = lsq::LsqConfig::new(scene().noise);
    let (errs, nees) = errors(&config, 21);
    let (mean, se) = mean_and_standard_error(&errs);
    eprintln!("lsq+EIV: mean error {mean:?} m, standard error {se:?} m");
    for k in 0..3 {
        // 4 standard errors per axis: a false alarm has probability 6e-5 per axis.
        assert!(
            mean[k].abs() <= 4.0 * se[k],
            "axis {k}: bias {} > 4 x {}",
            mean[k],
            se[k]
        );
    }
    let nees_mean = nees.iter().sum::<f64>() / nees.len() as f64;
    eprintln!(
        "lsq+EIV: NEES mean {nees_mean:.3} over {TRIALS} trials (chi2(3): 3, sd of mean {:.3})",
        (6.0 / TRIALS as f64).sqrt()
    );
    assert!((2.5..=3.5).contains(&nees_mean), "NEES mean {nees_mean}");
}

#[test]
fn without_the_correction_the_estimate_is_pulled_toward_the_origin() {
    let config = lsq::LsqConfig {
        bias_correction: false,
        ..lsq::LsqConfig::new(scene().noise)
    };
    let (errs, _) = errors(&config, 21);
    let truth = scene().truth;
    let radial: Vec<Vector3<f64>> = errs
        .iter()
        .map(|e| Vector3::repeat(e.dot(&truth.coords.normalize())))
        .collect();
    let (mean, se) = mean_and_standard_error(&radial);
    eprintln!(
        "lsq without EIV: radial bias {:.3e} m, standard error {:.3e} m",
        mean.x, se.x
    );
    // Toward the origin, by more than 4 standard errors.
    assert!(mean.x < -4.0 * se.x, "radial bias {} (se {})", mean.x, se.x);
}

#[test]
fn robust_covariance_is_honest_on_clean_and_contaminated_data() {
    let s = scene();
    let sampler = NoiseSampler::new(&s.noise);
    let config = robust::RobustConfig::new(s.noise);
    for (outlier_share, seed) in [(0.0, 31), (0.3, 32)] {
        let mut rng = Rng::new(seed);
        let trials = 300;
        let n = 40;
        let mut nees = 0.0;
        for _ in 0..trials {
            let forces = cone_forces(&mut rng, n, &s.axis, 20f64.to_radians(), 4.0, 8.0);
            let mut ws = sampler.add_all(&mut rng, &exact_wrenches(&s.truth, &forces));
            let n_out = (outlier_share * n as f64) as usize;
            for w in ws.iter_mut().take(n_out) {
                w.torque += rng.unit_vector() * rng.range(0.2, 1.0);
            }
            let r = robust::estimate(&ws, &config).unwrap();
            nees += r.estimate.nees(&s.truth).expect("observable");
        }
        let mean = nees / trials as f64;
        eprintln!("robust NEES mean {mean:.3} over {trials} trials, outliers {outlier_share}");
        assert!(
            (2.5..=3.5).contains(&mean),
            "robust NEES mean {mean} at outlier share {outlier_share}"
        );
    }
}

/// The source method on a press-like event (the force direction sweeps
/// smoothly, consecutive samples paired): its stated covariance `H⁻¹ + d dᵀ`
/// must cover its errors. It is conservative along the search offset `d`, so
/// the NEES mean may sit below 3, never above the χ²(3) band.
#[test]
fn paper_covariance_covers_its_errors_on_a_sweeping_press() {
    let s = scene();
    let sampler = NoiseSampler::new(&s.noise);
    let mut rng = Rng::new(77);
    let config = ftloc_core::paper::PaperConfig::new(s.noise);
    let trials = 300;
    let samples = 150;
    let mut nees = Vec::with_capacity(trials);
    for _ in 0..trials {
        let phase = rng.range(0.0, std::f64::consts::TAU);
        let forces: Vec<Vector3<f64>> = (0..samples)
            .map(|i| {
                let t = i as f64 / samples as f64;
                let angle = phase + std::f64::consts::TAU * t;
                let magnitude = 2.0 + 6.0 * (std::f64::consts::PI * t).sin();
                Vector3::new(0.35 * angle.cos(), 0.35 * angle.sin(), -1.0).normalize() * magnitude
            })
            .collect();
        let ws = sampler.add_all(&mut rng, &exact_wrenches(&s.truth, &forces));
        let e = ftloc_core::paper::estimate(&ws, &config).unwrap();
        nees.push(e.nees(&s.truth).expect("observable"));
    }
    let mean = nees.iter().sum::<f64>() / trials as f64;
    // chi2(3) has variance 6: the mean of 300 has sd 0.14; 3.5 is 3.5 sd above 3.
    eprintln!("paper NEES mean {mean:.3} over {trials} trials");
    assert!(mean <= 3.5, "paper NEES mean {mean}: its covariance is too optimistic");
    // Not uselessly loose either: a covariance 4x too large would give 0.75.
    assert!(
        mean >= 1.0,
        "paper NEES mean {mean}: its covariance is far too pessimistic"
    );
}
