//! The robust estimator: survives 30 % gross outliers where least squares
//! does not; deterministic given its seed; flags what it rejected.

use crate::common;

use common::{NoiseSampler, Rng, cone_forces, exact_wrenches, refused};
use ftloc_core::robust::{self, RobustConfig, RobustLoss};
use ftloc_core::{CoreError, NoiseModel, Wrench, lsq};
use nalgebra::{Point3, Vector3};

struct Contaminated {
    truth: Point3<f64>,
    wrenches: Vec<Wrench>,
    is_outlier: Vec<bool>,
    noise: NoiseModel,
}

/// 60 samples of a contact, exactly 30 % of them (every i with i mod 10 < 3) replaced by gross outliers: wrenches
/// with a random force of the same size and a random torque (impacts, spikes).
fn contaminated(seed: u64) -> Contaminated {
    let mut rng = Rng::new(seed);
    let noise = NoiseModel::isotropic(0.05, 0.002).unwrap();
    let sampler = NoiseSampler::new(&noise);
    let truth = rng.point_in_cube(0.05) + Vector3::new(0.0, 0.0, 0.15);
    let axis = Vector3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), -1.0);
    let forces = cone_forces(&mut rng, 60, &axis, 25f64.to_radians(), 3.0, 10.0);
    let mut wrenches = sampler.add_all(&mut rng, &exact_wrenches(&truth, &forces));
    let mut is_outlier = vec![false; wrenches.len()];
    for i in 0..wrenches.len() {
        if i % 10 < 3 {
            is_outlier[i] = true;
            wrenches[i] = Wrench::new(
                rng.unit_vector() * rng.range(3.0, 10.0),
                rng.unit_vector() * rng.range(0.2, 2.0),
            );
        }
    }
    Contaminated {
        truth,
        wrenches,
        is_outlier,
        noise,
    }
}

/// Largest per-axis error in units of the estimate's own standard deviation.
fn sigmas(point: &Point3<f64>, std: &Vector3<f64>, truth: &Point3<f64>) -> f64 {
    (point - truth).component_div(std).abs().max()
}

#[test]
fn thirty_percent_gross_outliers_robust_within_3_sigma_lsq_not() {
    for seed in 0..5 {
        let c = contaminated(100 + seed);
        let share = c.is_outlier.iter().filter(|o| **o).count() as f64 / c.wrenches.len() as f64;
        assert!((share - 0.3).abs() < 1e-12);
        let r = robust::estimate(&c.wrenches, &RobustConfig::new(c.noise)).unwrap();
        let p = r.estimate.point().expect("observable");
        let std = r.estimate.std_m().unwrap();
        let k = sigmas(&p, &std, &c.truth);
        eprintln!(
            "seed {seed}: robust error {:.2e} m = {k:.2} sigma, outlier share {share:.2} found {:.2}",
            (p - c.truth).norm(),
            r.outlier_fraction
        );
        assert!(k <= 3.0, "seed {seed}: robust {k} sigma");
        // Every gross outlier is rejected (they are far outside the gate), no inlier lost in bulk.
        for (i, o) in c.is_outlier.iter().enumerate() {
            if *o {
                assert_eq!(r.weights[i], 0.0, "seed {seed}: outlier {i} kept");
            }
        }
        assert!(r.outlier_fraction >= share - 1e-12 && r.outlier_fraction <= share + 0.05);

        // Plain least squares, judged by the same yardstick (the robust sigma) and by its own.
        let l = lsq::estimate(&c.wrenches, &lsq::LsqConfig::new(c.noise)).unwrap();
        if let Some(q) = l.point() {
            assert!(
                sigmas(&q, &std, &c.truth) > 3.0,
                "seed {seed}: lsq within 3 robust sigma"
            );
            assert!(
                sigmas(&q, &l.std_m().unwrap(), &c.truth) > 3.0,
                "seed {seed}: lsq within its own 3 sigma"
            );
        }
    }
}

#[test]
fn huber_also_recovers_the_contact_and_clean_data_lose_nothing() {
    let c = contaminated(200);
    let config = RobustConfig {
        loss: RobustLoss::Huber { k: 2.8 },
        ..RobustConfig::new(c.noise)
    };
    let r = robust::estimate(&c.wrenches, &config).unwrap();
    let p = r.estimate.point().unwrap();
    let k = sigmas(&p, &r.estimate.std_m().unwrap(), &c.truth);
    eprintln!("huber: {k:.2} sigma");
    assert!(k <= 3.0);

    // Clean data: robust and least squares agree within a small fraction of sigma.
    let clean: Vec<Wrench> = c
        .wrenches
        .iter()
        .zip(&c.is_outlier)
        .filter(|(_, o)| !**o)
        .map(|(w, _)| *w)
        .collect();
    let r = robust::estimate(&clean, &RobustConfig::new(c.noise)).unwrap();
    let l = lsq::estimate(&clean, &lsq::LsqConfig::new(c.noise)).unwrap();
    let std = l.std_m().unwrap();
    assert!(sigmas(&r.estimate.point().unwrap(), &std, &l.point().unwrap()) < 0.5);
    assert!(r.outlier_fraction < 0.05);
}

#[test]
fn deterministic_given_the_seed() {
    let c = contaminated(300);
    let config = RobustConfig::new(c.noise);
    let a = robust::estimate(&c.wrenches, &config).unwrap();
    let b = robust::estimate(&c.wrenches, &config).unwrap();
    assert_eq!(a, b);
    let other = robust::estimate(&c.wrenches, &RobustConfig { seed: 99, ..config }).unwrap();
    // Another seed finds the same contact (to well within its uncertainty).
    let std = a.estimate.std_m().unwrap();
    assert!(sigmas(&other.estimate.point().unwrap(), &std, &a.estimate.point().unwrap()) < 0.1);
}

#[test]
fn the_pitch_check_rejects_torsion_spikes() {
    // Spikes of pure torque about the force (pitch ≠ 0) leave the residual
    // small at some points but are caught sample by sample.
    let mut rng = Rng::new(400);
    let noise = NoiseModel::isotropic(0.02, 0.001).unwrap();
    let sampler = NoiseSampler::new(&noise);
    let truth = Point3::new(0.01, 0.02, 0.12);
    let forces = cone_forces(&mut rng, 50, &Vector3::new(0.0, 0.0, -1.0), 0.4, 3.0, 8.0);
    let mut ws = sampler.add_all(&mut rng, &exact_wrenches(&truth, &forces));
    for w in ws.iter_mut().step_by(5) {
        w.torque += w.force.normalize() * 0.05; // 0.05 N·m of torsion, 50 sigma
    }
    let r = robust::estimate(&ws, &RobustConfig::new(noise)).unwrap();
    for (i, w) in r.weights.iter().enumerate() {
        if i % 5 == 0 {
            assert_eq!(*w, 0.0, "torsion sample {i} kept");
        }
    }
    assert!(r.estimate.point().is_some());
}

#[test]
fn too_few_samples_and_bad_settings_are_errors() {
    let noise = NoiseModel::isotropic(0.02, 0.001).unwrap();
    let w = Wrench::from_point_force(&Point3::origin(), &Vector3::z());
    for n in 0..2 {
        assert!(
            matches!(
                robust::estimate(&vec![w; n], &RobustConfig::new(noise)),
                Err(CoreError::TooFewSamples { needed: 2, got }) if got == n
            ),
            "{n} samples"
        );
    }
    let bad = RobustConfig {
        min_pair_angle_deg: -1.0,
        ..RobustConfig::new(noise)
    };
    assert_eq!(refused(robust::estimate(&[w, w], &bad)), "min_pair_angle_deg");
}

// ---------------------------------------------------------------------------
// Clean data with a narrow, smoothly sweeping force direction.

/// Mini45-like noise: σf = 0.0625 N, σm = 0.00133 N·m per axis.
fn mini45() -> NoiseModel {
    NoiseModel::isotropic(0.0625, 0.00133).unwrap()
}

/// One clean press of `n` samples at a contact about 0.15 m from the sensor:
/// magnitude `2 + 8 sin(πτ)` N over τ ∈ [0, 1], direction wandering smoothly
/// inside a cone of half-angle `cone_deg` about a push direction within 20° of
/// −z (two sinusoids per tangent axis near 1.5 Hz and twice it, as the
/// simulator's friction-cone wander).
fn narrow_cone_press(rng: &mut Rng, n: usize, cone_deg: f64, noise: &NoiseModel) -> (Point3<f64>, Vec<Wrench>) {
    use std::f64::consts::{PI, TAU};
    let truth = rng.point_in_cube(0.02) + Vector3::new(0.0, 0.0, 0.15);
    let tilt = rng.range(0.0, 20f64.to_radians());
    let az = rng.range(0.0, TAU);
    let axis = Vector3::new(tilt.sin() * az.cos(), tilt.sin() * az.sin(), -tilt.cos());
    let helper = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let e1 = axis.cross(&helper).normalize();
    let e2 = axis.cross(&e1);
    let freq = [
        rng.range(1.2, 1.8),
        rng.range(2.7, 3.9),
        rng.range(1.2, 1.8),
        rng.range(2.7, 3.9),
    ];
    let phase = [
        rng.range(0.0, TAU),
        rng.range(0.0, TAU),
        rng.range(0.0, TAU),
        rng.range(0.0, TAU),
    ];
    let tan_a = cone_deg.to_radians().tan();
    let forces: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            let tau = i as f64 / (n - 1) as f64;
            let s = |k: usize| (TAU * freq[k] * tau + phase[k]).sin();
            let (mut x, mut y) = (0.6 * s(0) + 0.4 * s(1), 0.6 * s(2) + 0.4 * s(3));
            let r = (x * x + y * y).sqrt();
            if r > 1.0 {
                x /= r;
                y /= r;
            }
            (axis + (e1 * x + e2 * y) * tan_a).normalize() * (2.0 + 8.0 * (PI * tau).sin())
        })
        .collect();
    let sampler = NoiseSampler::new(noise);
    (truth, sampler.add_all(rng, &exact_wrenches(&truth, &forces)))
}

/// Squared errors of lsq and robust over `trials` presses (a trial where
/// either gives no point is skipped), and the number skipped.
fn squared_errors(
    seed: u64,
    trials: usize,
    n: usize,
    cone_deg: f64,
    config: &RobustConfig,
) -> (Vec<f64>, Vec<f64>, usize) {
    let noise = mini45();
    let mut rng = Rng::new(seed);
    let (mut e_lsq, mut e_rob, mut skipped) = (Vec::new(), Vec::new(), 0);
    for _ in 0..trials {
        let (truth, ws) = narrow_cone_press(&mut rng, n, cone_deg, &noise);
        let l = lsq::estimate(&ws, &lsq::LsqConfig::new(noise)).unwrap();
        let r = robust::estimate(&ws, config).unwrap();
        match (l.point(), r.estimate.point()) {
            (Some(q), Some(p)) => {
                e_lsq.push((q - truth).norm_squared());
                e_rob.push((p - truth).norm_squared());
            }
            // Near the observability limit (1°) the two covariances (model
            // vs sandwich with the residual scale) may fall on either side of
            // `max_std_m`: such trials are skipped and counted.
            _ => skipped += 1,
        }
    }
    (e_lsq, e_rob, skipped)
}

/// Ratio `R = Σ e²_robust / Σ e²_lsq` of paired squared errors and its Monte-Carlo
/// standard error (delta method: `var R ≈ var(aᵢ − R bᵢ) / (n b̄²)`).
fn mse_ratio(e_lsq: &[f64], e_rob: &[f64]) -> (f64, f64) {
    let n = e_lsq.len() as f64;
    let mean_lsq = e_lsq.iter().sum::<f64>() / n;
    let ratio = e_rob.iter().sum::<f64>() / e_lsq.iter().sum::<f64>();
    let var = e_rob
        .iter()
        .zip(e_lsq)
        .map(|(a, b)| (a - ratio * b).powi(2))
        .sum::<f64>()
        / (n - 1.0);
    (ratio, (var / n).sqrt() / mean_lsq)
}

/// On clean data the robust estimate must be as good as least squares up to
/// the efficiency loss of its loss: Tukey c = 5 (then least squares on the
/// samples within 5 σ) keeps > 99 % of the Gaussian efficiency, so its mean
/// squared error may exceed the least-squares one by at most a factor 1/0.9
/// (a generous 90 % efficiency), plus 3 Monte-Carlo standard errors of the
/// ratio. The soft-weighted IRLS fit it replaced gave ratios of 4–14 here.
fn assert_robust_as_good_as_lsq_on_clean_narrow_cones(seed: u64, trials: usize, n: usize, cones_deg: &[f64]) {
    let config = RobustConfig::new(mini45());
    for &cone in cones_deg {
        let (e_lsq, e_rob, skipped) = squared_errors(seed, trials, n, cone, &config);
        let (ratio, se) = mse_ratio(&e_lsq, &e_rob);
        let rms = |e: &[f64]| (e.iter().sum::<f64>() / e.len() as f64).sqrt() * 1e3;
        eprintln!(
            "cone {cone}°: rms lsq {:.3} mm, robust {:.3} mm, MSE ratio {ratio:.3} ± {se:.3} ({} trials, {skipped} without a point)",
            rms(&e_lsq),
            rms(&e_rob),
            e_lsq.len()
        );
        assert!(e_lsq.len() >= trials / 2, "cone {cone}°: too few observable trials");
        assert!(
            ratio <= 1.0 / 0.9 + 3.0 * se,
            "cone {cone}°: robust MSE {ratio:.3} x lsq (se {se:.3})"
        );
    }
}

#[test]
fn clean_narrow_cone_robust_is_as_good_as_least_squares() {
    assert_robust_as_good_as_lsq_on_clean_narrow_cones(11, 40, 1000, &[2.0, 3.0]);
}

/// The full sweep of the experiment's narrow cones (1000 samples, 50 presses):
/// `cargo test --release -p ftloc-core --test core_suite robust:: -- --ignored --nocapture`.
#[test]
#[ignore = "slow in debug; run with --release"]
fn clean_narrow_cone_sweep_robust_is_as_good_as_least_squares() {
    assert_robust_as_good_as_lsq_on_clean_narrow_cones(7, 50, 1000, &[1.0, 2.0, 3.0, 5.0]);
}
