//! Warm-started running re-solves (`StreamingConfig::warm_start`: GLS
//! weighted first at the previous running point, passes stopped once a step
//! is under 0.01 sigma) against full solves (OLS start, 3 passes) and the
//! converged GLS fixed point (300 passes) on the same stream: same decisions,
//! as close to the fixed point as the full solve, identical final estimates.

use crate::streaming_support;

use ftloc_core::streaming::{Status, StreamingConfig, StreamingEstimator};
use nalgebra::Point3;
use streaming_support::{ContactSpec, noise, stream};

const RATE_HZ: f64 = 1000.0;
/// The accuracy the warm start must keep when the model holds (a fixed
/// contact, or a moving one followed with forgetting), in standard deviations
/// of the estimate (Mahalanobis distance): wherever the full solve is at the
/// GLS fixed point (within 0.01 sigma), the warm one is within this of it:
/// a small fraction of the estimate's own error (1 sigma). In the first,
/// poorly determined samples of a contact neither is converged after its
/// 3 passes (the full solve is measured up to 1.25 sigma off): there the
/// warm point must stay within one standard deviation of the fixed point.
const MAX_SHIFT_SIGMA: f64 = 0.1;

fn fixed_specs() -> Vec<ContactSpec> {
    vec![
        ContactSpec::fixed(0.3, Point3::new(0.01, -0.02, 0.15), 20.0),
        ContactSpec::fixed(1.1, Point3::new(-0.03, 0.0, 0.12), 5.0),
        ContactSpec::fixed(1.9, Point3::new(0.0, 0.025, 0.2), 45.0),
        ContactSpec::fixed(2.7, Point3::new(0.02, 0.02, 0.1), 2.0),
    ]
}

fn moving_spec() -> ContactSpec {
    let mut moving = ContactSpec::fixed(0.3, Point3::new(0.0, 0.01, 0.12), 25.0);
    moving.point_end = Point3::new(0.02, -0.01, 0.14);
    moving
}

struct Comparison {
    compared: usize,
    /// Worst distance (sigma) of the warm point to the fixed point where the
    /// full solve is within 0.01 sigma of it.
    worst_where_full_converged: f64,
    /// Worst distances (sigma) to the fixed point over the stream.
    worst_warm: f64,
    worst_full: f64,
    flag_mismatches: usize,
}

fn compare(config: StreamingConfig, specs: &[ContactSpec], seed: u64) -> Comparison {
    let samples = stream(specs, specs.last().unwrap().start_secs + 0.8, RATE_HZ, seed);
    let mut warm = StreamingEstimator::new(config.with_warm_start(true)).unwrap();
    let mut full = StreamingEstimator::new(config.with_warm_start(false)).unwrap();
    let mut converged_config = config.with_warm_start(false);
    converged_config.lsq.gls_iterations = 300;
    let mut converged = StreamingEstimator::new(converged_config).unwrap();
    let max_std = config.lsq.observability.max_std_m;
    let mut c = Comparison {
        compared: 0,
        worst_where_full_converged: 0.0,
        worst_warm: 0.0,
        worst_full: 0.0,
        flag_mismatches: 0,
    };
    let mut ends = 0;
    for s in &samples {
        let (a, b) = (warm.update(s), full.update(s));
        let fixed_point = converged.update(s).estimate().and_then(|e| e.point());
        match (a, b) {
            (Status::Closed { count: n }, Status::Closed { count: m }) => {
                // The final estimate is always the full solve.
                assert_eq!(n, m);
                let (x, y): (Vec<_>, Vec<_>) = (warm.finished().copied().collect(), full.finished().copied().collect());
                assert_eq!(x, y);
                ends += n;
            }
            (
                Status::InContact {
                    estimate: Some(x),
                    fresh: true,
                    ..
                },
                Status::InContact {
                    estimate: Some(y),
                    fresh: true,
                    ..
                },
            ) => {
                // The spread does not depend on the weighting: same decision.
                assert_eq!(x.diagnostics.spread_deg, y.diagnostics.spread_deg);
                if x.observable() != y.observable() {
                    // Only the max_std test can differ, and only at its
                    // threshold: both sides within 10 % of it.
                    let (u, v) = (x.diagnostics.weakest_std_m, y.diagnostics.weakest_std_m);
                    assert!(
                        (u / max_std - 1.0).abs() < 0.1 && (v / max_std - 1.0).abs() < 0.1,
                        "t = {}: observable differs away from the threshold ({u} vs {v})",
                        s.time_secs
                    );
                    c.flag_mismatches += 1;
                }
                if let (Some(p), Some(q), Some(z), Some(cov)) = (x.point(), y.point(), fixed_point, y.covariance()) {
                    let information = cov.try_inverse().unwrap();
                    let sigmas = |u: Point3<f64>| (u - z).dot(&(information * (u - z))).sqrt();
                    let (warm_off, full_off) = (sigmas(p), sigmas(q));
                    if full_off <= 0.01 {
                        c.worst_where_full_converged = c.worst_where_full_converged.max(warm_off);
                    }
                    c.worst_warm = c.worst_warm.max(warm_off);
                    c.worst_full = c.worst_full.max(full_off);
                    c.compared += 1;
                }
            }
            (a, b) => assert_eq!(
                std::mem::discriminant(&a),
                std::mem::discriminant(&b),
                "t = {}",
                s.time_secs
            ),
        }
    }
    assert_eq!(ends, specs.len());
    c
}

#[test]
fn warm_running_estimates_are_as_close_to_the_gls_fixed_point_as_full_solves() {
    let base = StreamingConfig::new(noise());
    let fixed = fixed_specs();
    let moving = [moving_spec()];
    let cases: [(StreamingConfig, &[ContactSpec], &str); 3] = [
        (base, &fixed, "fixed contacts, default"),
        (
            base.with_solve_every(1).unwrap(),
            &fixed,
            "fixed contacts, solve_every 1",
        ),
        (
            base.with_forgetting_factor(0.98).unwrap().with_solve_every(4).unwrap(),
            &moving,
            "moving contact, forgetting 0.98",
        ),
    ];
    for (config, specs, name) in cases {
        for seed in [1, 2, 3] {
            let c = compare(config, specs, seed);
            println!(
                "{name} seed {seed}: {} running estimates; off the fixed point (sigma): warm {:.2e} where full \
                 converged, worst warm {:.2e}, worst full {:.2e}; {} flag flips at the threshold",
                c.compared, c.worst_where_full_converged, c.worst_warm, c.worst_full, c.flag_mismatches
            );
            assert!(
                c.compared > 20,
                "{name}: only {} running estimates compared",
                c.compared
            );
            assert!(
                c.flag_mismatches * 100 <= c.compared,
                "{name}: {} flag flips",
                c.flag_mismatches
            );
            assert!(
                c.worst_where_full_converged <= MAX_SHIFT_SIGMA,
                "{name} seed {seed}: warm point {} sigma off the fixed point",
                c.worst_where_full_converged
            );
            assert!(
                c.worst_warm < 1.0,
                "{name} seed {seed}: warm worst {} sigma off the fixed point (full: {})",
                c.worst_warm,
                c.worst_full
            );
        }
    }
}

/// A moving contact without forgetting violates the fixed-point model: the
/// stated standard deviation is far smaller than the error against the
/// truth, and the one-pass warm start lags the full solve by up to a few of
/// those (overconfident) sigmas. The lag stays a small fraction of the
/// running estimate's actual error against the true (moving) point.
#[test]
fn under_model_mismatch_the_warm_lag_is_small_against_the_actual_error() {
    let spec = moving_spec();
    let config = StreamingConfig::new(noise());
    for seed in [1, 2, 3] {
        let samples = stream(&[spec], spec.start_secs + 0.8, RATE_HZ, seed);
        let mut warm = StreamingEstimator::new(config.with_warm_start(true)).unwrap();
        let mut full = StreamingEstimator::new(config.with_warm_start(false)).unwrap();
        let mut worst_ratio = 0.0_f64;
        for s in &samples {
            let (a, b) = (warm.update(s), full.update(s));
            if let (
                Status::InContact {
                    estimate: Some(x),
                    fresh: true,
                    ..
                },
                Status::InContact {
                    estimate: Some(y),
                    fresh: true,
                    ..
                },
            ) = (a, b)
                && let (Some(p), Some(q)) = (x.point(), y.point())
            {
                let f = ((s.time_secs - spec.start_secs) / spec.duration_secs).clamp(0.0, 1.0);
                let truth = spec.point_start + (spec.point_end - spec.point_start) * f;
                worst_ratio = worst_ratio.max((p - q).norm() / (q - truth).norm());
            }
        }
        println!("moving contact, no forgetting, seed {seed}: worst lag / error {worst_ratio:.3}");
        assert!(worst_ratio < 0.1, "seed {seed}: lag {worst_ratio} of the error");
    }
}
