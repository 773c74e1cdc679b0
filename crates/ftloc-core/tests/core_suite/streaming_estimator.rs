//! The streaming estimator against the batch path and the truth.

use crate::common;
use crate::streaming_support;

use approx::assert_relative_eq;
use common::refused;
use ftloc_core::lsq;
use ftloc_core::streaming::{Status, StreamingConfig, StreamingEstimator};
use ftloc_core::{ContactResult, Sample, Wrench};
use nalgebra::{Point3, Vector3};
use streaming_support::{ContactSpec, noise, stream};

const RATE_HZ: f64 = 1000.0;
/// √χ²₃(0.999): radius of the 99.9 % error ellipsoid in Mahalanobis units.
const NEES_RADIUS_999: f64 = 4.034;

/// Every update's status, and the contacts closed by the updates and by the
/// final `finish`.
fn run(est: &mut StreamingEstimator, samples: &[Sample]) -> (Vec<ContactResult>, Vec<Status>) {
    let mut contacts = Vec::new();
    let mut statuses = Vec::with_capacity(samples.len());
    for s in samples {
        let st = est.update(s);
        if let Status::Closed { count } = st {
            assert_eq!(est.finished().count(), count);
            contacts.extend(est.finished().copied());
        }
        statuses.push(st);
    }
    while est.finish() > 0 {
        contacts.extend(est.finished().copied());
    }
    (contacts, statuses)
}

fn specs() -> Vec<ContactSpec> {
    let points = [
        Point3::new(0.01, -0.02, 0.15),
        Point3::new(-0.03, 0.0, 0.12),
        Point3::new(0.0, 0.025, 0.2),
        Point3::new(0.02, 0.02, 0.1),
    ];
    points
        .iter()
        .enumerate()
        .map(|(i, p)| ContactSpec::fixed(0.3 + 0.8 * i as f64, *p, 20.0))
        .collect()
}

#[test]
fn final_estimate_equals_batch_lsq_on_the_same_samples() {
    let specs = specs();
    let samples = stream(&specs, 3.5, RATE_HZ, 11);
    let config = StreamingConfig::new(noise());
    let mut est = StreamingEstimator::new(config).unwrap();
    let (contacts, _) = run(&mut est, &samples);
    assert_eq!(contacts.len(), specs.len());
    for c in &contacts {
        // The event's samples minus their (interpolated) baseline.
        let event: Vec<(f64, Wrench)> = samples
            .iter()
            .filter(|s| s.time_secs >= c.t_start && s.time_secs <= c.t_end)
            .map(|s| (s.time_secs, s.wrench - c.baseline.at(s.time_secs)))
            .collect();
        assert_eq!(event.len(), c.event_samples);
        let wrenches: Vec<Wrench> = event.iter().map(|(_, w)| *w).collect();
        let batch = lsq::estimate(&wrenches, &config.lsq).unwrap();
        let online = c.estimate;
        let (p, q) = (online.point().unwrap(), batch.point().unwrap());
        assert_relative_eq!(p, q, epsilon = 1e-10, max_relative = 1e-9);
        // Each level's share, with its weight in the interpolation.
        let (before, after) = (c.baseline.before.unwrap(), c.baseline.after.unwrap());
        assert!(before.samples >= 100 && after.samples >= 100, "{:?}", c.baseline);
        let mut expected = batch.covariance().unwrap();
        for (level, weight) in [(before, 0.0), (after, 1.0)] {
            let force_sum: Vector3<f64> = event
                .iter()
                .map(|(t, w)| {
                    let alpha = c.baseline.after_weight(*t);
                    w.force * (weight * alpha + (1.0 - weight) * (1.0 - alpha))
                })
                .sum();
            let noise = &config.lsq.noise;
            expected += lsq::baseline_covariance(
                &q,
                &batch.covariance().unwrap(),
                &force_sum,
                noise,
                noise,
                level.effective_samples,
            )
            .unwrap();
        }
        assert_relative_eq!(online.covariance().unwrap(), expected, max_relative = 1e-6);
        assert_relative_eq!(
            online.diagnostics.spread_deg,
            batch.diagnostics.spread_deg,
            epsilon = 1e-9
        );
        let peak = samples
            .iter()
            .filter(|s| s.time_secs >= c.t_start && s.time_secs <= c.t_end)
            .map(|s| (s.wrench - before.wrench).force.norm())
            .fold(0.0, f64::max);
        assert_relative_eq!(c.peak_force_n, peak, epsilon = 1e-12);
    }
}

#[test]
fn contacts_are_found_at_their_times_and_points_within_the_stated_uncertainty() {
    let specs = specs();
    let samples = stream(&specs, 3.5, RATE_HZ, 12);
    let mut est = StreamingEstimator::new(StreamingConfig::new(noise())).unwrap();
    let (contacts, _) = run(&mut est, &samples);
    assert_eq!(contacts.len(), specs.len());
    for (c, s) in contacts.iter().zip(&specs) {
        // The envelope is sin²: the onset is found once the force clears the
        // noise, within the first ramp (15 % of the contact).
        assert!(
            c.t_start >= s.start_secs - 0.01 && c.t_start < s.start_secs + 0.15 * s.duration_secs,
            "{c:?} vs {s:?}"
        );
        let end = s.start_secs + s.duration_secs;
        assert!(
            c.t_end <= end + 0.01 && c.t_end > end - 0.15 * s.duration_secs,
            "{c:?} vs {s:?}"
        );
        let e = c.estimate;
        assert!(e.observable());
        let nees = e.nees(&s.point_start).unwrap();
        assert!(nees.sqrt() < NEES_RADIUS_999, "NEES {nees} for {c:?}");
    }
}

#[test]
fn a_running_estimate_is_available_before_the_contact_ends() {
    let spec = ContactSpec::fixed(0.3, Point3::new(0.01, -0.02, 0.15), 25.0);
    let samples = stream(&[spec], 1.0, RATE_HZ, 13);
    let mut est = StreamingEstimator::new(StreamingConfig::new(noise())).unwrap();
    let (contacts, statuses) = run(&mut est, &samples);
    assert_eq!(contacts.len(), 1);
    // Half-way through the contact the running estimate is already inside
    // its own 99.9 % ellipsoid around the truth.
    let half = ((spec.start_secs + 0.5 * spec.duration_secs) * RATE_HZ) as usize;
    let Status::InContact {
        estimate: Some(e),
        samples,
        ..
    } = statuses[half]
    else {
        panic!("no running estimate at {half}: {:?}", statuses[half]);
    };
    assert!(samples > 100);
    assert!(e.observable());
    assert!(e.nees(&spec.point_start).unwrap().sqrt() < NEES_RADIUS_999);
    let fresh = statuses
        .iter()
        .filter(|s| matches!(s, Status::InContact { fresh: true, .. }))
        .count();
    let in_contact = statuses
        .iter()
        .filter(|s| matches!(s, Status::InContact { .. }))
        .count();
    assert!(
        (fresh as i64 - (in_contact / 16) as i64).abs() <= 1,
        "{fresh} vs {in_contact}"
    );
}

#[test]
fn forgetting_follows_a_slowly_moving_contact() {
    let spec = ContactSpec {
        start_secs: 0.3,
        duration_secs: 1.0,
        point_start: Point3::new(-0.01, 0.0, 0.15),
        point_end: Point3::new(0.01, 0.0, 0.15),
        peak_force_n: 10.0,
        cone_rad: 25f64.to_radians(),
        turns: 8.0,
    };
    let samples = stream(&[spec], 1.6, RATE_HZ, 14);
    let at = ((spec.start_secs + 0.8 * spec.duration_secs) * RATE_HZ) as usize;
    let truth_now = spec.point_at(samples[at].time_secs);
    let error_at = |lambda: f64| {
        let config = StreamingConfig::new(noise())
            .with_forgetting_factor(lambda)
            .unwrap()
            .with_solve_every(1)
            .unwrap();
        let mut est = StreamingEstimator::new(config).unwrap();
        let (_, statuses) = run(&mut est, &samples);
        let e = statuses[at].estimate().copied().unwrap();
        (e.point().unwrap() - truth_now).norm()
    };
    let fixed = error_at(1.0);
    // λ = 0.98: an exponential window of 50 samples (50 ms, 1 mm of travel
    // at 20 mm/s); the lag of its weighted centre is λ/(1-λ) = 49 ms.
    let forgetting = error_at(0.98);
    // Without forgetting the estimate sits near the mean position (5 mm behind here).
    assert!(fixed > 3e-3, "fixed {fixed}");
    assert!(forgetting < 2.5e-3, "forgetting {forgetting}");
    assert!(forgetting < 0.5 * fixed);
}

#[test]
fn parallel_forces_give_a_line_not_a_point() {
    let mut spec = ContactSpec::fixed(0.3, Point3::new(0.0, 0.0, 0.15), 0.0);
    spec.turns = 0.0;
    let samples = stream(&[spec], 1.0, RATE_HZ, 15);
    let mut est = StreamingEstimator::new(StreamingConfig::new(noise())).unwrap();
    let (contacts, _) = run(&mut est, &samples);
    assert_eq!(contacts.len(), 1);
    let e = contacts[0].estimate;
    assert!(!e.observable());
    assert!(e.point().is_none() && e.covariance().is_none());
    // The line passes near the true point.
    let line = e.line;
    let to_point = spec.point_start - line.point;
    let off_line = (to_point - line.direction * to_point.dot(&line.direction)).norm();
    assert!(off_line < 1e-3, "{off_line}");
}

#[test]
fn bad_and_non_finite_samples_are_ignored() {
    let spec = ContactSpec::fixed(0.3, Point3::new(0.01, -0.02, 0.15), 20.0);
    let clean = stream(&[spec], 1.0, RATE_HZ, 16);
    let mut dirty = clean.clone();
    let nan = Sample::new(0.5005, Wrench::new(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros()));
    dirty.insert(500, nan);
    dirty.insert(600, clean[100]); // time going backwards
    let mut a = StreamingEstimator::new(StreamingConfig::new(noise())).unwrap();
    let mut b = StreamingEstimator::new(StreamingConfig::new(noise())).unwrap();
    let (ca, _) = run(&mut a, &clean);
    let (cb, _) = run(&mut b, &dirty);
    assert_eq!(ca, cb);
    assert_eq!(ca.len(), 1);
}

#[test]
fn settings_are_validated() {
    let c = StreamingConfig::new(noise());
    for factor in [0.0, 1.01, f64::NAN] {
        assert_eq!(
            refused(c.with_forgetting_factor(factor)),
            "forgetting_factor",
            "{factor}"
        );
    }
    assert!(c.with_forgetting_factor(1.0).is_ok());
    assert_eq!(refused(c.with_solve_every(0)), "solve_every");
    let mut bad = c;
    bad.events.end_sigma = -1.0;
    assert_eq!(refused(StreamingEstimator::new(bad)), "end_sigma");
}

#[test]
fn stated_covariance_is_honest_over_many_contacts() {
    // Mean NEES of 40 contacts: χ²(3) has mean 3 and variance 6, so the mean
    // of 40 has standard deviation √(6/40) = 0.39; accept 3 ± 3.5 σ.
    let specs = specs();
    let mut nees = Vec::new();
    for seed in 100..110 {
        let samples = stream(&specs, 3.5, RATE_HZ, seed);
        let mut est = StreamingEstimator::new(StreamingConfig::new(noise())).unwrap();
        let (contacts, _) = run(&mut est, &samples);
        assert_eq!(contacts.len(), specs.len());
        for (c, s) in contacts.iter().zip(&specs) {
            nees.push(c.estimate.nees(&s.point_start).unwrap());
        }
    }
    let mean = nees.iter().sum::<f64>() / nees.len() as f64;
    let half_width = 3.5 * (6.0 / nees.len() as f64).sqrt();
    eprintln!("mean NEES {mean:.3} over {} contacts", nees.len());
    assert!(
        (mean - 3.0).abs() < half_width,
        "mean NEES {mean} over {} contacts",
        nees.len()
    );
}
