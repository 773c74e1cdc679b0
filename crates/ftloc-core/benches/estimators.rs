//! Estimator benchmarks: least squares per sample over N = 10 … 1e5; the
//! source method's O(N²) search against least squares up to N = 1e4; the
//! robust estimator at N = 1e3 with 20 % outliers.
//!
//! Run: `cargo bench -p ftloc-core --bench estimators`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ftloc_core::{NoiseModel, Wrench, lsq, paper, robust};
// The seeded generator: the data are the same on every run.
use ftloc_seeded::SplitMix64;
use nalgebra::{Point3, Vector3};

const FORCE_STD_N: f64 = 0.05;
const TORQUE_STD_NM: f64 = 0.002;

/// `n` noisy samples of a contact at (0.02, -0.01, 0.15) m with forces of
/// 3–10 N sweeping a 25° cone; `outlier_share` of them replaced by random wrenches.
fn collision(n: usize, outlier_share: f64, seed: u64) -> Vec<Wrench> {
    let mut rng = SplitMix64::new(seed);
    let p = Point3::new(0.02, -0.01, 0.15);
    (0..n)
        .map(|i| {
            if (i as f64 + 0.5) / n as f64 * 10.0 % 1.0 < outlier_share {
                return Wrench::new(rng.gaussian3(5.0), rng.gaussian3(0.5));
            }
            let phase = i as f64 / n as f64 * std::f64::consts::TAU * 3.0;
            let tilt = 25f64.to_radians() * (0.3 + 0.7 * rng.uniform());
            let dir = Vector3::new(tilt.sin() * phase.cos(), tilt.sin() * phase.sin(), -tilt.cos());
            let f = dir * (3.0 + 7.0 * rng.uniform());
            Wrench::new(
                f + rng.gaussian3(FORCE_STD_N),
                p.coords.cross(&f) + rng.gaussian3(TORQUE_STD_NM),
            )
        })
        .collect()
}

fn noise() -> NoiseModel {
    NoiseModel::isotropic(FORCE_STD_N, TORQUE_STD_NM).expect("valid noise")
}

fn bench_lsq(c: &mut Criterion) {
    let config = lsq::LsqConfig::new(noise());
    let mut group = c.benchmark_group("lsq");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for n in [10usize, 100, 1_000, 10_000, 100_000] {
        let ws = collision(n, 0.0, 1);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &ws, |b, ws| {
            b.iter(|| lsq::estimate(black_box(ws), &config).expect("estimate"))
        });
    }
    group.finish();
}

fn bench_paper_vs_lsq(c: &mut Criterion) {
    let config = paper::PaperConfig::new(noise());
    let mut group = c.benchmark_group("paper");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for n in [10usize, 100, 1_000, 10_000] {
        let ws = collision(n, 0.0, 1);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &ws, |b, ws| {
            b.iter(|| paper::estimate(black_box(ws), &config).expect("estimate"))
        });
    }
    group.finish();
}

fn bench_robust(c: &mut Criterion) {
    let config = robust::RobustConfig::new(noise());
    let mut group = c.benchmark_group("robust");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let n = 1_000;
    let ws = collision(n, 0.2, 2);
    group.throughput(Throughput::Elements(n as u64));
    group.bench_with_input(BenchmarkId::new("outliers_20pct", n), &ws, |b, ws| {
        b.iter(|| robust::estimate(black_box(ws), &config).expect("estimate"))
    });
    // A press of the one-hour log's kind: 2 s at 1 kHz, no outliers.
    let n = 2_000;
    let ws = collision(n, 0.0, 3);
    group.throughput(Throughput::Elements(n as u64));
    group.bench_with_input(BenchmarkId::new("clean", n), &ws, |b, ws| {
        b.iter(|| robust::estimate(black_box(ws), &config).expect("estimate"))
    });
    group.finish();
}

criterion_group!(benches, bench_lsq, bench_paper_vs_lsq, bench_robust);
criterion_main!(benches);
