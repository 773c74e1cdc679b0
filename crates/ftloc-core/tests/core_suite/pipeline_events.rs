//! Contact event detection on seeded synthetic streams: onset and end near
//! the truth (tolerances from the rate, the thresholds and the noise-free
//! statistic), baseline from before the onset, impacts and presses, quiet
//! gaps, spikes, drift.

use crate::pipeline_common;

use ftloc_core::events::{DetectorStatus, EventConfig, EventDetector};
use ftloc_core::{NoiseModel, Sample, Wrench};
use nalgebra::{Point3, Vector3};
use pipeline_common::*;

/// χ²(6) 0.9999 quantile.
const CHI2_6_Q9999: f64 = 27.856;

/// Extra samples the CUSUM change point may fall *before* the true onset:
/// before the change the backward sum is a Gaussian random walk with drift
/// `-ν = -1` per sample, so it climbs back above its value at the change
/// `k` samples earlier with probability `Φ(-√k)`; summed over `k >= 8` that is
/// below 1 %.
const EARLY_SAMPLES: f64 = 8.0;

#[derive(Debug, Clone, Copy)]
struct Event {
    onset_secs: f64,
    end_secs: f64,
    baseline: Wrench,
    baseline_samples: f64,
    lookback: usize,
    lookback_first_secs: f64,
}

fn detect(samples: &[Sample], noise: NoiseModel, config: EventConfig) -> Vec<Event> {
    let mut det = EventDetector::new(config, noise).unwrap();
    let mut out: Vec<Event> = Vec::new();
    let mut open: Option<Event> = None;
    for s in samples {
        match det.push(s) {
            DetectorStatus::Onset {
                onset_time_secs,
                baseline,
                lookback,
            } => {
                assert!(open.is_none());
                let first = det.recent(lookback).next().unwrap().time_secs;
                assert_eq!(det.recent(lookback).count(), lookback);
                assert_eq!(det.recent(lookback).last().unwrap().time_secs, s.time_secs);
                open = Some(Event {
                    onset_secs: onset_time_secs,
                    end_secs: f64::NAN,
                    baseline,
                    baseline_samples: det.baseline_samples(),
                    lookback,
                    lookback_first_secs: first,
                });
            }
            DetectorStatus::End { end_time_secs } => {
                let mut e = open.take().expect("an end follows an onset");
                e.end_secs = end_time_secs;
                out.push(e);
            }
            DetectorStatus::Quiet => assert!(open.is_none()),
            DetectorStatus::InContact => assert!(open.is_some()),
        }
    }
    assert!(open.is_none(), "an event was left open: {open:?}");
    out
}

/// First and last sample times at which the noise-free Mahalanobis radius of
/// the contact wrench exceeds `x`.
fn crossing(log: &LogBuilder, x: f64) -> (f64, f64) {
    let inv = log.sensor.noise().covariance().try_inverse().unwrap();
    let n = (log.duration_secs * log.sensor.rate_hz).round() as usize;
    let times: Vec<f64> = (0..n)
        .map(|i| i as f64 / log.sensor.rate_hz)
        .filter(|&t| {
            let v = log.contact_wrench(t).to_vector();
            v.dot(&(inv * v)) > x * x
        })
        .collect();
    (times[0], *times.last().unwrap())
}

/// Noise-free radius by which the change point cannot still be later: a
/// later pick needs the projected samples `zⱼ` before it to sum below their
/// drift `ν = 1`, a 3σ event for even one sample once `zⱼ ≥ ν + 3`; the
/// projection direction comes from a noisy sample of radius ≥ 7, whose
/// angular error (≈ √5/7 rad) leaves `zⱼ ≥ 0.9 ×` the radius.
const LATE_RADIUS: f64 = (1.0 + 3.0) / 0.9;

/// The onset lies between `EARLY_SAMPLES` before the truth and the first
/// sample where the noise-free radius reaches `LATE_RADIUS`; the end between the
/// last sample where it exceeds `end_sigma + 3` and the last where it exceeds
/// `end_sigma - 3` (three units of the radius' noise either side of the end
/// threshold), one sample either way.
fn assert_event_matches(e: &Event, log: &LogBuilder, config: &EventConfig, truth_start: f64) {
    let dt = log.sensor.dt();
    let (late_onset, _) = crossing(log, LATE_RADIUS);
    assert!(
        e.onset_secs >= truth_start - EARLY_SAMPLES * dt - 1e-9 && e.onset_secs <= late_onset + dt + 1e-9,
        "onset {} not in [{}, {}]",
        e.onset_secs,
        truth_start - EARLY_SAMPLES * dt,
        late_onset + dt
    );
    let (_, early_end) = crossing(log, config.end_sigma + 3.0);
    let (_, late_end) = crossing(log, (config.end_sigma - 3.0).max(0.5));
    assert!(
        e.end_secs >= early_end - dt - 1e-9 && e.end_secs <= late_end + dt + 1e-9,
        "end {} not in [{}, {}]",
        e.end_secs,
        early_end - dt,
        late_end + dt
    );
    assert!((e.lookback_first_secs - e.onset_secs).abs() < 1e-12);
}

/// The baseline is the bias, within the noise of an `n_b`-sample mean.
fn assert_baseline_is_bias(e: &Event, sensor: &Sensor) {
    let d = (e.baseline - sensor.bias).to_vector();
    let inv = sensor.noise().covariance().try_inverse().unwrap() * e.baseline_samples;
    let chi2 = d.dot(&(inv * d));
    assert!(chi2 < CHI2_6_Q9999, "baseline off the bias: chi2 = {chi2}");
}

#[test]
fn a_step_press_starts_and_ends_on_its_samples() {
    let sensor = Sensor::default();
    let mut c = Contact::press(Point3::new(0.01, -0.02, 0.15), 0.6, 0.8);
    c.profile = Profile::Press {
        peak_n: 10.0,
        ramp_secs: 0.0,
    };
    let log = LogBuilder::new(sensor, 2.0).contact(c);
    let config = EventConfig::default();
    for seed in 0..5 {
        let events = detect(&log.build(seed), sensor.noise(), config);
        assert_eq!(events.len(), 1, "seed {seed}: {events:?}");
        let e = &events[0];
        assert_event_matches(e, &log, &config, 0.6);
        // A step: the end is the last loaded sample (1.399 s or, by rounding of
        // 1.4 - 0.6, 1.4 s).
        assert!(e.end_secs >= 1.399 - 1e-9 && e.end_secs <= 1.4 + 1e-9, "{}", e.end_secs);
        assert_baseline_is_bias(e, &sensor);
        assert!((e.baseline_samples - 100.0).abs() <= EARLY_SAMPLES + 1.0);
    }
}

#[test]
fn a_ramped_press_is_found_within_the_derived_window() {
    let sensor = Sensor::default();
    let log = LogBuilder::new(sensor, 2.0).contact(Contact::press(Point3::new(0.0, 0.03, 0.12), 0.5, 1.0));
    let config = EventConfig::default();
    for seed in 10..15 {
        let events = detect(&log.build(seed), sensor.noise(), config);
        assert_eq!(events.len(), 1, "seed {seed}");
        assert_event_matches(&events[0], &log, &config, 0.5);
        assert_baseline_is_bias(&events[0], &sensor);
    }
}

#[test]
fn the_baseline_comes_from_before_a_slow_onset() {
    // A 0.4 s ramp: a baseline tracked up to the first over-threshold sample
    // would hold part of the ramp.
    let sensor = Sensor::default();
    let mut c = Contact::press(Point3::new(0.02, 0.0, 0.1), 0.5, 1.2);
    c.profile = Profile::Press {
        peak_n: 5.0,
        ramp_secs: 0.4,
    };
    let log = LogBuilder::new(sensor, 2.0).contact(c);
    let config = EventConfig::default();
    for seed in 20..25 {
        let events = detect(&log.build(seed), sensor.noise(), config);
        assert_eq!(events.len(), 1);
        let e = &events[0];
        assert_event_matches(e, &log, &config, 0.5);
        assert_baseline_is_bias(e, &sensor);
        // The onset was refined backward past many samples below the threshold.
        let (first_over_onset, _) = crossing(&log, config.onset_sigma);
        assert!(e.onset_secs < first_over_onset - 5.0 * sensor.dt());
    }
}

#[test]
fn short_impacts_and_long_presses_are_both_single_events() {
    let sensor = Sensor::default();
    let config = EventConfig::default();
    let mut impact = Contact::press(Point3::new(0.0, 0.0, 0.2), 0.4, 0.03);
    impact.profile = Profile::Impact { peak_n: 20.0 };
    let log = LogBuilder::new(sensor, 1.0).contact(impact);
    let events = detect(&log.build(31), sensor.noise(), config);
    assert_eq!(events.len(), 1);
    assert_event_matches(&events[0], &log, &config, 0.4);

    // Ringing that crosses zero for ~60 ms after a 20 ms impact: one event.
    let mut ringing = impact;
    ringing.duration_secs = 0.02;
    ringing.profile = Profile::RingingImpact {
        peak_n: 20.0,
        ring_hz: 80.0,
    };
    let log = LogBuilder::new(sensor, 1.0).contact(ringing);
    let events = detect(&log.build(32), sensor.noise(), config);
    assert_eq!(events.len(), 1, "{events:?}");
    assert!((events[0].onset_secs - 0.4).abs() <= EARLY_SAMPLES * sensor.dt());

    // A 3 s press.
    let log = LogBuilder::new(sensor, 4.0).contact(Contact::press(Point3::new(0.0, 0.0, 0.2), 0.5, 3.0));
    let events = detect(&log.build(33), sensor.noise(), config);
    assert_eq!(events.len(), 1);
    assert_event_matches(&events[0], &log, &config, 0.5);
}

#[test]
fn quiet_gaps_longer_than_the_debounce_separate_events() {
    let sensor = Sensor::default();
    let config = EventConfig::default();
    let p = Point3::new(0.01, 0.01, 0.1);
    // 0.2 s gap (> min_quiet_secs = 0.015 s): two events.
    let log = LogBuilder::new(sensor, 2.0)
        .contact(Contact::press(p, 0.4, 0.4))
        .contact(Contact::press(p, 1.0, 0.4));
    let events = detect(&log.build(41), sensor.noise(), config);
    assert_eq!(events.len(), 2, "{events:?}");
    assert!(events[0].end_secs < 0.8 && events[1].onset_secs > 0.95);
    // The second baseline is taken after the first event.
    assert!(events[1].onset_secs - events[1].baseline_samples * sensor.dt() >= events[0].end_secs);
    assert_baseline_is_bias(&events[1], &sensor);
    // Step profiles, so the force is really zero in the gap: a 10 ms gap
    // (< the 15 ms debounce) is one event, a 20 ms gap two (issue 9: contacts
    // 20 ms apart stay apart).
    let mut a = Contact::press(p, 0.4, 0.4);
    a.profile = Profile::Press {
        peak_n: 10.0,
        ramp_secs: 0.0,
    };
    for (gap_secs, expected) in [(0.010, 1), (0.020, 2)] {
        let mut b = a;
        b.start_secs = 0.8 + gap_secs;
        let log = LogBuilder::new(sensor, 2.0).contact(a).contact(b);
        let events = detect(&log.build(42), sensor.noise(), config);
        assert_eq!(events.len(), expected, "gap {gap_secs} s: {events:?}");
    }
}

#[test]
fn spikes_and_bursts_shorter_than_min_duration_are_dropped() {
    let sensor = Sensor::default();
    let config = EventConfig::default();
    let mut log = LogBuilder::new(sensor, 2.0);
    for k in 0..10 {
        log.spikes.push((
            0.3 + 0.15 * k as f64,
            Wrench::new(Vector3::new(3.0, -2.0, 1.0), Vector3::new(0.2, 0.0, 0.0)),
        ));
    }
    assert!(detect(&log.build(51), sensor.noise(), config).is_empty());
    // A 3 ms burst (< 5 ms).
    let mut burst = Contact::press(Point3::new(0.0, 0.0, 0.1), 1.0, 0.003);
    burst.profile = Profile::Press {
        peak_n: 10.0,
        ramp_secs: 0.0,
    };
    let log = LogBuilder::new(sensor, 2.0).contact(burst);
    assert!(detect(&log.build(52), sensor.noise(), config).is_empty());
}

#[test]
fn slow_drift_is_tracked_while_quiet() {
    let sensor = Sensor::default();
    let config = EventConfig::default();
    // 0.1 N/s and 0.004 N·m/s: 20 σ of drift over 10 s, 0.04 σ per baseline window.
    let mut log = LogBuilder::new(sensor, 10.0).contact(Contact::press(Point3::new(0.0, 0.02, 0.15), 8.0, 0.5));
    log.drift_per_sec = (0.1, 0.004);
    let events = detect(&log.build(61), sensor.noise(), config);
    assert_eq!(events.len(), 1, "{events:?}");
    assert!((events[0].onset_secs - 8.0).abs() <= EARLY_SAMPLES * sensor.dt());
}

#[test]
fn low_rate_sensors_work_too() {
    // 100 Hz (Robotiq-like rate): a 0.5 s press is 50 samples.
    let sensor = Sensor {
        rate_hz: 100.0,
        ..Sensor::default()
    };
    let config = EventConfig::default();
    let log = LogBuilder::new(sensor, 3.0).contact(Contact::press(Point3::new(0.0, 0.0, 0.1), 1.5, 0.5));
    let events = detect(&log.build(71), sensor.noise(), config);
    assert_eq!(events.len(), 1);
    assert_event_matches(&events[0], &log, &config, 1.5);
    assert!(events[0].lookback >= 1);
}

#[test]
fn at_7khz_isolated_noise_samples_do_not_extend_the_end() {
    // 350 samples per debounce window: without the two-in-a-row rule about
    // one event in nine would end up to 50 ms late.
    let sensor = Sensor {
        rate_hz: 7000.0,
        ..Sensor::default()
    };
    let config = EventConfig::default();
    let mut impact = Contact::press(Point3::new(0.0, 0.01, 0.15), 0.3, 0.03);
    impact.profile = Profile::Impact { peak_n: 20.0 };
    let log = LogBuilder::new(sensor, 0.5).contact(impact);
    for seed in 0..20 {
        let events = detect(&log.build(100 + seed), sensor.noise(), config);
        assert_eq!(events.len(), 1, "seed {seed}");
        assert_event_matches(&events[0], &log, &config, 0.3);
    }
}
