//! The whole pipeline on seeded synthetic logs: points within the
//! Cramér–Rao-derived tolerance, honest covariances (NEES), flags, NaN
//! handling, a log that starts in contact, several events in the start-up
//! window, decimation, saturation, low-pass filtering.

use crate::pipeline_common;

use ftloc_core::lsq;
use ftloc_core::noise::residual_map;
use ftloc_core::pipeline::{
    ContactFlag, ContactLocator, ContactResult, LocateConfig, LocatorWarning, Method, locate_all_with_warnings,
};
use ftloc_core::wrench::skew;
use ftloc_core::{NoiseModel, Sample, Wrench};
use nalgebra::{Matrix3, Point3, Vector3};
use pipeline_common::*;

/// The bound on the covariance of the point from one event's differences:
/// the Cramér–Rao bound of its noise-free forces, `C = H⁻¹`, plus the effect
/// of the baseline's noise, common to all samples of the event:
/// `J (Σ/n_b) Jᵀ`, `J = -C [Σ fᵢ]×ᵀ W B(p)`.
fn bound(forces: &[Vector3<f64>], point: &Point3<f64>, noise: &NoiseModel, baseline_samples: f64) -> Matrix3<f64> {
    let c = lsq::cramer_rao_bound(forces, point, noise).unwrap().unwrap();
    let sum: Vector3<f64> = forces.iter().sum();
    let w = noise.residual_covariance(point).try_inverse().unwrap();
    let j = -(c * skew(&sum).transpose() * w * residual_map(point));
    c + j * noise.covariance() * j.transpose() / baseline_samples
}

fn one(samples: &[Sample], config: &LocateConfig) -> (ContactResult, Vec<LocatorWarning>) {
    let (mut r, w) = locate_all_with_warnings(samples, config).unwrap();
    assert_eq!(r.len(), 1, "{r:?}");
    (r.remove(0), w)
}

/// A point in a 4 cm × 4 cm × (8..20 cm) tool volume.
fn random_point(rng: &mut Rng) -> Point3<f64> {
    Point3::new(
        0.04 * (rng.uniform() - 0.5),
        0.04 * (rng.uniform() - 0.5),
        0.08 + 0.12 * rng.uniform(),
    )
}

/// Seeded trials: every error inside the derived bound's 0.9999 ellipsoid;
/// mean NEES of the stated covariance within 4 standard errors of 3
/// (χ²(3) has variance 6); the stated covariance near the bound; no flag.
fn nees_trials(method: Method, lowpass_hz: Option<f64>, trials: usize, seed: u64) {
    let sensor = Sensor::default();
    let mut rng = Rng::new(seed);
    let mut nees_sum = 0.0;
    let mut efficiency = Vec::new();
    for trial in 0..trials {
        let point = random_point(&mut rng);
        let mut contact = Contact::press(point, 0.5, 0.4);
        contact.turns = 0.5 + rng.uniform();
        let log = LogBuilder::new(sensor, 1.2).contact(contact);
        let config = LocateConfig {
            method,
            lowpass_hz,
            ..LocateConfig::default()
        };
        let (r, warnings) = one(&log.build(seed * 1000 + trial as u64), &config);
        assert!(warnings.is_empty(), "{warnings:?}");
        assert!(r.flags.is_empty(), "trial {trial}: {:?}", r.flags);
        let e = &r.estimate;
        let p = e.point().expect("observable");
        let c_bound = bound(
            &log.contact_forces(0, 0.0),
            &point,
            &sensor.noise(),
            r.baseline.effective_samples(),
        );
        let err = p - point;
        let in_bound = err.dot(&(c_bound.try_inverse().unwrap() * err));
        assert!(
            in_bound < CHI2_3_Q9999,
            "{method} trial {trial}: error {err:?} outside the bound ({in_bound})"
        );
        nees_sum += e.nees(&point).unwrap();
        efficiency.push(e.covariance().unwrap().trace() / c_bound.trace());
    }
    let mean = nees_sum / trials as f64;
    let se = (6.0 / trials as f64).sqrt();
    assert!(
        (mean - 3.0).abs() < 4.0 * se,
        "{method}: mean NEES {mean} over {trials} trials"
    );
    let mean_eff = efficiency.iter().sum::<f64>() / trials as f64;
    assert!(
        (0.7..1.6).contains(&mean_eff),
        "{method}: stated/bound trace ratio {mean_eff}"
    );
}

#[test]
fn lsq_points_are_within_the_bound_and_its_covariance_is_honest() {
    nees_trials(Method::Lsq, None, 30, 1);
}

#[test]
fn robust_points_are_within_the_bound_and_its_covariance_is_honest() {
    nees_trials(Method::Robust, None, 30, 2);
}

#[test]
fn a_low_pass_filter_keeps_the_covariance_honest() {
    // 50 Hz cut-off on 1 kHz: the noise is correlated over ~10 samples; the
    // estimators get the unfiltered noise model (effective sample size).
    nees_trials(Method::Lsq, Some(50.0), 20, 3);
}

#[test]
fn the_paper_method_runs_on_every_event() {
    let log = LogBuilder::new(Sensor::default(), 1.2).contact(Contact::press(Point3::new(0.01, 0.0, 0.12), 0.5, 0.4));
    let config = LocateConfig {
        method: Method::Paper,
        ..LocateConfig::default()
    };
    let (r, _) = one(&log.build(4), &config);
    // The source's covariance is of its winning consecutive pair: either it
    // fixes the point (then honestly) or it says it cannot.
    if let Some(nees) = r.estimate.nees(&Point3::new(0.01, 0.0, 0.12)) {
        assert!(nees < CHI2_3_Q9999);
    } else {
        assert!(!r.estimate.observable());
    }
}

#[test]
fn robust_survives_bursts_inside_the_event() {
    // Bursts of 6 samples: too long for the spike filter (3 at 1 kHz), so
    // they reach the estimators; the robust one rejects them.
    let point = Point3::new(0.0, 0.015, 0.13);
    let mut log = LogBuilder::new(Sensor::default(), 1.2).contact(Contact::press(point, 0.5, 0.4));
    let dt = Sensor::default().dt();
    for k in 0..12 {
        for j in 0..6 {
            log.spikes.push((
                0.56 + 0.025 * k as f64 + j as f64 * dt,
                Wrench::new(Vector3::new(4.0, -3.0, 2.0), Vector3::new(0.3, 0.2, -0.1)),
            ));
        }
    }
    let samples = log.build(5);
    let robust = one(&samples, &LocateConfig::default()).0;
    let c_bound = bound(
        &log.contact_forces(0, 0.0),
        &point,
        &Sensor::default().noise(),
        robust.baseline.effective_samples(),
    );
    let err = robust.estimate.point().unwrap() - point;
    assert!(
        err.dot(&(c_bound.try_inverse().unwrap() * err)) < CHI2_3_Q9999,
        "{err:?}"
    );
    let lsq = one(
        &samples,
        &LocateConfig {
            method: Method::Lsq,
            ..LocateConfig::default()
        },
    )
    .0;
    let lsq_err = lsq.estimate.point().map_or(f64::INFINITY, |p| (p - point).norm());
    assert!(lsq_err > 3.0 * err.norm(), "robust {} vs lsq {lsq_err}", err.norm());
}

#[test]
fn single_sample_spikes_never_reach_an_estimator() {
    // The same spikes one sample each: the spike filter removes them, so even
    // least squares stays within the bound, and they are counted.
    let point = Point3::new(0.0, 0.015, 0.13);
    let mut log = LogBuilder::new(Sensor::default(), 1.2).contact(Contact::press(point, 0.5, 0.4));
    for k in 0..12 {
        log.spikes.push((
            0.56 + 0.025 * k as f64,
            Wrench::new(Vector3::new(4.0, -3.0, 2.0), Vector3::new(0.3, 0.2, -0.1)),
        ));
    }
    let samples = log.build(5);
    for method in [Method::Lsq, Method::Robust] {
        let (r, _) = one(
            &samples,
            &LocateConfig {
                method,
                ..LocateConfig::default()
            },
        );
        assert_eq!(r.spikes, 12, "{method}");
        let c_bound = bound(
            &log.contact_forces(0, 0.0),
            &point,
            &Sensor::default().noise(),
            r.baseline.effective_samples(),
        );
        let err = r.estimate.point().unwrap() - point;
        assert!(
            err.dot(&(c_bound.try_inverse().unwrap() * err)) < CHI2_3_Q9999,
            "{method}: {err:?}"
        );
    }
}

#[test]
fn a_second_contact_or_a_torsion_is_flagged() {
    let sensor = Sensor::default();
    // Torsion: 5 mm of pitch (a soft finger twisting).
    let mut twisted = Contact::press(Point3::new(0.0, 0.0, 0.12), 0.5, 0.4);
    twisted.torsion_m = 0.005;
    let log = LogBuilder::new(sensor, 1.2).contact(twisted);
    let (r, _) = one(&log.build(6), &LocateConfig::default());
    assert!(r.flags.contains(ContactFlag::SecondContactOrTorsion), "{r:?}");
    // Two contacts 6 cm apart, the second starting later.
    let a = Contact::press(Point3::new(0.03, 0.0, 0.12), 0.5, 0.5);
    let mut b = Contact::press(Point3::new(-0.03, 0.0, 0.12), 0.65, 0.3);
    b.axis = Vector3::new(0.3, 0.0, -1.0);
    let log = LogBuilder::new(sensor, 1.5).contact(a).contact(b);
    for method in [Method::Lsq, Method::Robust] {
        let config = LocateConfig {
            method,
            ..LocateConfig::default()
        };
        let (r, _) = one(&log.build(7), &config);
        assert!(
            r.flags.contains(ContactFlag::SecondContactOrTorsion) || r.flags.contains(ContactFlag::Outliers),
            "{method}: {:?}",
            r.flags
        );
    }
}

#[test]
fn nan_samples_are_skipped_and_counted() {
    let point = Point3::new(0.01, -0.01, 0.1);
    let log = LogBuilder::new(Sensor::default(), 1.2).contact(Contact::press(point, 0.5, 0.4));
    let mut samples = log.build(8);
    for i in [100usize, 600, 601, 700] {
        samples[i].wrench.force.y = f64::NAN;
    }
    samples[650].wrench.torque.z = f64::INFINITY;
    let (r, warnings) = one(&samples, &LocateConfig::default());
    assert!(r.estimate.nees(&point).unwrap() < CHI2_3_Q9999);
    assert!(
        warnings.contains(&LocatorWarning::NonFiniteTotal { count: 5 }),
        "{warnings:?}"
    );
    assert!(
        warnings.iter().any(|w| w.to_string().contains("5 non-finite")),
        "{warnings:?}"
    );
    // Time going backwards is skipped too.
    let mut samples = log.build(8);
    samples[300].time_secs = samples[299].time_secs;
    let (_, warnings) = one(&samples, &LocateConfig::default());
    assert!(
        warnings.iter().any(|w| matches!(w, LocatorWarning::NotLater { .. })),
        "{warnings:?}"
    );
    assert!(
        warnings.contains(&LocatorWarning::NotLaterTotal { count: 1 }),
        "{warnings:?}"
    );
}

#[test]
fn the_estimated_noise_is_close_to_the_truth_and_gives_the_same_events() {
    let sensor = Sensor::default();
    let point = Point3::new(0.0, 0.01, 0.15);
    let log = LogBuilder::new(sensor, 1.5).contact(Contact::press(point, 0.6, 0.5));
    let samples = log.build(9);
    let mut locator = ContactLocator::new(LocateConfig::default()).unwrap();
    let mut found = Vec::new();
    for s in &samples {
        found.extend(locator.push(s).unwrap());
    }
    found.extend(locator.finish().unwrap());
    assert_eq!(found.len(), 1);
    // 300 samples: a MAD-based σ has relative sd ≈ 1.17/√(2·300) = 5 %; 4 sd.
    let estimated = locator.noise().unwrap();
    for s in estimated.force_std_n().iter() {
        assert!((s / sensor.force_std_n - 1.0).abs() < 0.2, "{s}");
    }
    for s in estimated.torque_std_n_m().iter() {
        assert!((s / sensor.torque_std_n_m - 1.0).abs() < 0.2, "{s}");
    }
    let given = one(
        &samples,
        &LocateConfig {
            noise: Some(sensor.noise()),
            ..LocateConfig::default()
        },
    )
    .0;
    assert!((given.t_start - found[0].t_start).abs() < 0.01);
    assert!(given.estimate.nees(&point).unwrap() < CHI2_3_Q9999);
}

#[test]
fn a_log_that_starts_inside_a_contact_is_warned_about() {
    let mut c = Contact::press(Point3::new(0.0, 0.0, 0.1), 0.0, 0.6);
    c.profile = Profile::Press {
        peak_n: 10.0,
        ramp_secs: 0.0,
    };
    let log = LogBuilder::new(Sensor::default(), 1.5).contact(c);
    let (_, warnings) = locate_all_with_warnings(&log.build(10), &LocateConfig::default()).unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| matches!(w, LocatorWarning::StartsInContact { .. })
                && w.to_string().contains("start inside a contact")),
        "{warnings:?}"
    );
}

/// A `duration_secs` log with two impacts inside the start-up window (at
/// 0.1 and 0.2 s): both close at the same sample.
fn two_impacts_at_start_up(sensor: Sensor, duration_secs: f64) -> LogBuilder {
    let mut log = LogBuilder::new(sensor, duration_secs);
    for (k, start) in [0.1, 0.2].iter().enumerate() {
        let mut impact = Contact::press(Point3::new(0.0, 0.01 * k as f64, 0.15), *start, 0.03);
        impact.profile = Profile::Impact { peak_n: 20.0 };
        log = log.contact(impact);
    }
    log
}

#[test]
fn several_events_in_the_start_up_window_all_come_out_in_order() {
    let sensor = Sensor::default();
    let samples = two_impacts_at_start_up(sensor, 0.6).build(11);
    let config = LocateConfig {
        noise: Some(sensor.noise()),
        ..LocateConfig::default()
    };
    let mut locator = ContactLocator::new(config).unwrap();
    let mut found = Vec::new();
    for s in &samples {
        found.extend(locator.push(s).unwrap());
    }
    found.extend(locator.finish().unwrap());
    while let Some(r) = locator.pop_ready() {
        found.push(r);
    }
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found[0].t_start < 0.11 && found[1].t_start > 0.19 && found[1].t_start < 0.21);
}

#[test]
fn feed_then_pop_ready_gives_what_push_gives_sample_by_sample() {
    // Two impacts inside the start-up window close at the same sample, and
    // a press after it: results queue up, and each one comes out at the
    // same sample through `feed` and `pop_ready` as through `push`.
    let sensor = Sensor::default();
    let mut samples = two_impacts_at_start_up(sensor, 1.6)
        .contact(Contact::press(Point3::new(0.01, 0.0, 0.12), 1.0, 0.3))
        .build(12);
    // A non-finite sample and a repeated one: skipped, and still answered.
    samples[700].wrench.force.x = f64::NAN;
    samples.insert(900, samples[899]);
    let config = LocateConfig {
        noise: Some(sensor.noise()),
        ..LocateConfig::default()
    };
    let mut pushed = ContactLocator::new(config).unwrap();
    let mut fed = ContactLocator::new(config).unwrap();
    let mut results = 0;
    for (i, s) in samples.iter().enumerate() {
        let by_push = pushed.push(s).unwrap();
        let waiting = fed.feed(s).unwrap();
        let by_feed = if waiting { fed.pop_ready() } else { None };
        assert_eq!(waiting, by_feed.is_some(), "sample {i}");
        assert_eq!(by_push, by_feed, "sample {i}");
        results += usize::from(by_push.is_some());
    }
    // Some results were still queued when the log ended.
    let last = pushed.finish().unwrap();
    assert_eq!(last, fed.finish().unwrap());
    let mut queued = usize::from(last.is_some());
    while let Some(r) = pushed.pop_ready() {
        assert_eq!(Some(r), fed.pop_ready());
        queued += 1;
    }
    assert_eq!(fed.pop_ready(), None);
    assert_eq!(results + queued, 3, "{results} during the log, {queued} at its end");
    assert!(results >= 1);
    assert_eq!(fed.skipped(), (1, 1));
}

#[test]
fn long_events_are_decimated_and_saturation_is_flagged() {
    let sensor = Sensor::default();
    let point = Point3::new(0.01, 0.0, 0.12);
    let log = LogBuilder::new(sensor, 1.5).contact(Contact::press(point, 0.5, 0.6));
    let samples = log.build(12);
    let config = LocateConfig {
        method: Method::Lsq,
        max_event_samples: 64,
        saturation: Some(Wrench::new(Vector3::repeat(1e3), Vector3::new(1e3, 1e3, 1e3))),
        ..LocateConfig::default()
    };
    let (r, _) = one(&samples, &config);
    assert!(r.flags.contains(ContactFlag::Decimated));
    assert!(!r.flags.contains(ContactFlag::Saturated));
    assert!(r.estimate.diagnostics.samples <= 64 && r.event_samples > 500);
    assert!(r.estimate.nees(&point).unwrap() < CHI2_3_Q9999);
    // A limit that the press (fz = 4 N bias - 10 N cos 25° = -5.06 N) reaches
    // and the quiet bias does not.
    let config = LocateConfig {
        saturation: Some(Wrench::new(Vector3::new(100.0, 100.0, 5.0), Vector3::repeat(100.0))),
        ..LocateConfig::default()
    };
    let (r, _) = one(&samples, &config);
    assert!(r.flags.contains(ContactFlag::Saturated), "{:?}", r.flags);
}

#[test]
fn an_event_open_at_the_end_of_the_log_is_closed_and_flagged() {
    let point = Point3::new(0.0, 0.0, 0.12);
    let log = LogBuilder::new(Sensor::default(), 1.0).contact(Contact::press(point, 0.5, 1.0));
    let (r, _) = one(&log.build(13), &LocateConfig::default());
    assert!(r.flags.contains(ContactFlag::OpenAtEnd));
    assert!(r.t_end > 0.99);
}

#[test]
fn extra_noise_during_contact_is_flagged_and_the_covariance_scaled() {
    // Contact vibration: torque noise 3σ_m on top of the sensor's while in
    // contact, which the (quiet-start) noise model does not know. Residual
    // scale ≈ 1 + 3² = 10 on the torque part.
    let sensor = Sensor::default();
    let point = Point3::new(0.01, -0.01, 0.13);
    let log = LogBuilder::new(sensor, 1.2).contact(Contact::press(point, 0.5, 0.4));
    for (seed, method) in [(14, Method::Lsq), (15, Method::Robust)] {
        let mut samples = log.build(seed);
        let mut rng = Rng::new(seed + 100);
        for s in samples.iter_mut() {
            if log.contact_wrench(s.time_secs).force.norm() > 0.0 {
                s.wrench.torque +=
                    Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 3.0 * sensor.torque_std_n_m;
            }
        }
        let config = LocateConfig {
            method,
            ..LocateConfig::default()
        };
        let (r, _) = one(&samples, &config);
        // lsq scales its covariance; robust down-weights the noisiest
        // samples (its sandwich covariance takes the residual scale) or, when
        // most are rejected, refits with the scaled noise.
        assert!(
            r.flags.contains(ContactFlag::ModelMismatch)
                || (method == Method::Robust && r.flags.contains(ContactFlag::Outliers)),
            "{method}: {:?}",
            r.flags
        );
        let nees = r.estimate.nees(&point).unwrap();
        assert!(nees < CHI2_3_Q9999, "{method}: NEES {nees}");
    }
}
