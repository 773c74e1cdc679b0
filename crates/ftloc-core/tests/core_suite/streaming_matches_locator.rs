//! One event layer for whole logs and control loops: on the same samples the
//! streaming estimator (moments, λ = 1) and the log pipeline (samples,
//! least squares) find the same events, with the same baselines, flags and
//! (up to rounding) the same points and covariances, through spikes, drift
//! and contacts 25 ms apart.

use crate::pipeline_common;

use approx::assert_relative_eq;
use ftloc_core::pipeline::{LocateConfig, Method, locate_all};
use ftloc_core::streaming::{Status, StreamingConfig, StreamingEstimator};
use ftloc_core::{ContactResult, Sample, Wrench};
use nalgebra::{Point3, Vector3};
use pipeline_common::{Contact, LogBuilder, Profile, Sensor};

fn streamed(samples: &[Sample], config: StreamingConfig) -> Vec<ContactResult> {
    let mut est = StreamingEstimator::new(config).unwrap();
    let mut out = Vec::new();
    for s in samples {
        if let Status::Closed { .. } = est.update(s) {
            out.extend(est.finished().copied());
        }
    }
    while est.finish() > 0 {
        out.extend(est.finished().copied());
    }
    out.sort_by(|a, b| a.t_start.total_cmp(&b.t_start));
    out
}

fn log() -> LogBuilder {
    let sensor = Sensor::default();
    let mut log = LogBuilder::new(sensor, 4.0);
    let points = [
        Point3::new(0.01, -0.02, 0.15),
        Point3::new(-0.02, 0.01, 0.12),
        Point3::new(0.0, 0.02, 0.18),
        Point3::new(0.015, 0.0, 0.1),
    ];
    // Two presses 0.5 s apart, then two taps 25 ms apart (step edges).
    log = log.contact(Contact::press(points[0], 0.5, 0.4));
    log = log.contact(Contact::press(points[1], 1.4, 0.4));
    let mut tap = Contact::press(points[2], 2.5, 0.12);
    tap.profile = Profile::Press {
        peak_n: 12.0,
        ramp_secs: 0.0,
    };
    tap.turns = 0.5;
    let mut second = tap;
    second.point_m = points[3];
    second.start_secs = 2.645;
    log = log.contact(tap).contact(second);
    log.drift_per_sec = (0.02, 0.0004);
    for k in 0..40 {
        let t = 0.37 + 0.0913 * k as f64;
        log.spikes.push((
            t,
            Wrench::new(Vector3::new(0.0, 15.0 + k as f64, 0.0), Vector3::zeros()),
        ));
    }
    log
}

#[test]
fn the_streaming_estimator_finds_what_the_locator_finds() {
    let log = log();
    let samples = log.build(7);
    let noise = log.sensor.noise();
    let batch = locate_all(
        &samples,
        &LocateConfig {
            method: Method::Lsq,
            noise: Some(noise),
            ..LocateConfig::default()
        },
    )
    .unwrap();
    let mut config = StreamingConfig::new(noise);
    // The same wait for the after-level as the locator's default.
    config.events.post_baseline_secs = LocateConfig::default().events.post_baseline_secs;
    let online = streamed(&samples, config);
    assert_eq!(batch.len(), 4, "{batch:#?}");
    assert_eq!(online.len(), batch.len());
    for (b, o) in batch.iter().zip(&online) {
        assert_eq!(b.t_start, o.t_start);
        assert_eq!(b.t_end, o.t_end);
        assert_eq!(b.event_samples, o.event_samples);
        assert_eq!(b.spikes, o.spikes);
        assert_eq!(b.baseline, o.baseline);
        assert_eq!(b.flags, o.flags);
        let (p, q) = (b.estimate.point().unwrap(), o.estimate.point().unwrap());
        assert_relative_eq!(p, q, epsilon = 1e-9, max_relative = 1e-7);
        assert_relative_eq!(
            b.estimate.covariance().unwrap(),
            o.estimate.covariance().unwrap(),
            max_relative = 1e-6
        );
    }
    // Every spike was removed, inside events or not.
    assert_eq!(
        batch.iter().map(|r| r.spikes).sum::<u64>(),
        online.iter().map(|r| r.spikes).sum::<u64>()
    );
    // The taps 25 ms apart stayed two events.
    assert!(batch[3].t_start - batch[2].t_end > 0.02);
}
