//! Each sensor preset's noise matches its settings: the sample variance of
//! `measured − ideal` lies inside a chi-square interval.

use ftloc_sim::{SENSOR_PRESETS, Scenario, SensorModel, simulate};

/// Quantile of χ²(k) by the Wilson–Hilferty approximation (relative error
/// below 1e-3 for k > 100), for the standard normal quantile `z`.
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Two-sided 1e-4 per axis: 24 checks have a 0.24 % family-wise chance of a
/// false alarm for a correct simulator; the seed is fixed so the test is
/// deterministic.
const Z: f64 = 3.891;

#[test]
fn every_preset_has_the_noise_it_says() {
    for name in SENSOR_PRESETS {
        let sensor = SensorModel::preset(name).unwrap();
        let rate = sensor.rate_hz;
        let (force_std, torque_std) = sensor.effective_noise_std();
        let out = simulate(&Scenario::quiet(sensor, 20_000.0 / rate), 1234).unwrap();
        let n = out.samples.len();
        assert!(n >= 20_000);
        for axis in 0..6 {
            let expected = if axis < 3 {
                force_std[axis]
            } else {
                torque_std[axis - 3]
            };
            let residuals: Vec<f64> = out
                .samples
                .iter()
                .zip(&out.clean)
                .map(|(s, c)| s.wrench.to_vector()[axis] - c.ideal_reading.to_vector()[axis])
                .collect();
            let mean = residuals.iter().sum::<f64>() / n as f64;
            let ss: f64 = residuals.iter().map(|r| (r - mean) * (r - mean)).sum();
            let k = (n - 1) as f64;
            let statistic = ss / (expected * expected);
            let (lo, hi) = (chi2_quantile(k, -Z), chi2_quantile(k, Z));
            assert!(
                statistic > lo && statistic < hi,
                "{name} axis {axis}: (n-1)s²/σ² = {statistic:.0} outside [{lo:.0}, {hi:.0}]"
            );
            assert!(
                mean.abs() < Z * expected / (n as f64).sqrt(),
                "{name} axis {axis}: mean {mean:e} (σ {expected:e})"
            );
        }
    }
}

#[test]
fn the_low_pass_reduces_the_noise_as_stated() {
    let mut sensor = SensorModel::preset("mini45").unwrap();
    sensor.low_pass_hz = Some(100.0);
    let a = sensor.low_pass_coefficient();
    let (force_std, _) = sensor.effective_noise_std();
    let out = simulate(&Scenario::quiet(sensor, 60.0), 99).unwrap();
    let r: Vec<f64> = out
        .samples
        .iter()
        .zip(&out.clean)
        .map(|(s, c)| s.wrench.force.x - c.ideal_reading.force.x)
        .collect();
    let n = r.len() as f64;
    let var = r.iter().map(|x| x * x).sum::<f64>() / n;
    // AR(1) samples with coefficient a: Var(s²) ≈ 2σ⁴/n · (1 + a²)/(1 − a²).
    let sd_of_ratio = (2.0 / n * (1.0 + a * a) / (1.0 - a * a)).sqrt();
    let ratio = var / (force_std.x * force_std.x);
    assert!(
        (ratio - 1.0).abs() < Z * sd_of_ratio,
        "variance ratio {ratio}, sd {sd_of_ratio}"
    );
}
