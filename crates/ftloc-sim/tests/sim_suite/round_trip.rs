//! Simulate, then locate with the library pipeline (`ftloc_core::pipeline`,
//! what `ftloc locate` runs): each contact is recovered within the
//! Cramér–Rao-derived tolerance.

use nalgebra::{Point3, Vector3};

use ftloc_core::pipeline::{LocateConfig, Method, locate_all};
use ftloc_sim::bound::bound_covariance;
use ftloc_sim::{Scenario, SimOutput, simulate};

/// χ²(3) 0.999 quantile.
const CHI2_3_Q999: f64 = 16.266;
/// The estimators must reach at least half the efficiency of the bound:
/// the tolerance ellipsoid is that of `EFFICIENCY_FLOOR⁻¹ · C_bound`.
const EFFICIENCY_FLOOR: f64 = 0.5;

fn forces_of_event(out: &SimOutput, t0: f64, t1: f64) -> Vec<Vector3<f64>> {
    out.clean
        .iter()
        .filter(|c| c.time_secs >= t0 && c.time_secs <= t1)
        .map(|c| c.contact.force)
        .filter(|f| f.norm() > 0.0)
        .collect()
}

fn check(name: &str, method: Method, seeds: std::ops::Range<u64>) {
    for seed in seeds {
        // An ideal calibration: the bound knows only the noise.
        let scenario = Scenario::by_name(name).unwrap();
        let sensor = scenario.sensor.clone().ideal_calibration();
        let noise = sensor.noise_model().unwrap();
        let out = simulate(&scenario.with_sensor(sensor), seed).unwrap();
        let config = LocateConfig {
            method,
            noise: Some(noise),
            ..LocateConfig::default()
        };
        let results = locate_all(&out.samples, &config).unwrap();
        assert_eq!(
            results.len(),
            out.truth.events.len(),
            "{name} seed {seed}: events found"
        );
        for (event, result) in out.truth.localizable_events().zip(&results) {
            assert!(
                result.t_start < event.t_end && result.t_end > event.t_start,
                "event times overlap"
            );
            let truth = Point3::from(event.point_in_sensor);
            let forces = forces_of_event(&out, result.t_start, result.t_end);
            let bound = bound_covariance(&forces, &truth, &noise, Some(result.baseline.effective_samples()))
                .unwrap()
                .expect("observable");
            let point = result.estimate.point().expect("observable");
            let e = point - truth;
            let nees = e.dot(&(bound.try_inverse().unwrap() * e)) * EFFICIENCY_FLOOR;
            assert!(
                nees < CHI2_3_Q999,
                "{name} seed {seed} {method}: error {:.3} mm, normalised {nees:.1}",
                e.norm() * 1e3
            );
        }
    }
}

#[test]
fn presses_are_recovered_within_the_bound() {
    check("press", Method::Lsq, 0..3);
    check("press", Method::Robust, 0..2);
}

#[test]
fn impacts_are_recovered_within_the_bound() {
    check("impact", Method::Lsq, 0..2);
}

#[test]
fn the_parallel_scenario_gives_only_a_line() {
    let scenario = Scenario::by_name("parallel").unwrap();
    let noise = scenario.sensor.noise_model().unwrap();
    let out = simulate(&scenario, 1).unwrap();
    let config = LocateConfig {
        method: Method::Lsq,
        noise: Some(noise),
        ..LocateConfig::default()
    };
    let results = locate_all(&out.samples, &config).unwrap();
    assert_eq!(results.len(), 2);
    let (sf, sm) = (noise.force_std_n().max(), noise.torque_std_n_m().max());
    for (r, e) in results.iter().zip(&out.truth.events) {
        assert!(r.estimate.point().is_none(), "a point was invented for parallel forces");
        // The line still passes near the truth point: within 6 sigma of the
        // line's lateral position, sigma = sqrt(sm² + |p|² sf²) / |f| per sample,
        // averaged over the event's samples plus the baseline's.
        let p = Point3::from(e.point_in_sensor);
        let sd_line = (sm * sm + p.coords.norm_squared() * sf * sf).sqrt() / r.peak_force_n;
        let n = r.estimate.diagnostics.samples as f64;
        let tolerance = 6.0 * sd_line * (1.0 / n + 1.0 / r.baseline.effective_samples()).sqrt();
        let line = &r.estimate.line;
        let off = (p - line.point) - line.direction * (p - line.point).dot(&line.direction);
        assert!(
            off.norm() < tolerance,
            "line misses the point by {} m (tolerance {tolerance})",
            off.norm()
        );
    }
}
