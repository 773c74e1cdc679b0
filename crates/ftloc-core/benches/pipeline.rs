//! Throughput of the log pipeline (`cargo bench -p ftloc-core --bench pipeline`):
//!
//! * `event_detector/push`: ns per sample of [`EventDetector::push`] on a
//!   1 kHz stream that is in contact 25 % of the time;
//! * `lowpass/filter`: ns per sample of [`LowPass::filter`] (second order);
//! * `contact_locator/<method>`: samples per second of [`ContactLocator`]
//!   (noise estimated from the log, payload-free, differences on) on a
//!   synthetic 60 s, 1 kHz log with a 0.5 s press every 2 s.

#[path = "../tests/pipeline_common/mod.rs"]
mod pipeline_common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ftloc_core::Sample;
use ftloc_core::events::{EventConfig, EventDetector};
use ftloc_core::pipeline::{ContactLocator, LocateConfig, Method};
use ftloc_core::preprocess::LowPass;
use nalgebra::Point3;
use pipeline_common::{Contact, LogBuilder, Sensor};

fn log(duration_secs: f64) -> Vec<Sample> {
    let mut b = LogBuilder::new(Sensor::default(), duration_secs);
    let mut t = 1.0;
    let mut k = 0;
    while t + 0.6 < duration_secs {
        let p = Point3::new(
            0.01 * ((k % 5) as f64 - 2.0),
            0.005 * (k % 3) as f64,
            0.12 + 0.01 * (k % 4) as f64,
        );
        b = b.contact(Contact::press(p, t, 0.5));
        t += 2.0;
        k += 1;
    }
    b.build(1)
}

fn benches(c: &mut Criterion) {
    let samples = log(60.0);
    let n = samples.len() as u64;

    let mut g = c.benchmark_group("event_detector");
    g.throughput(Throughput::Elements(n));
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    g.bench_function("push", |b| {
        b.iter(|| {
            let mut det = EventDetector::new(EventConfig::default(), Sensor::default().noise()).unwrap();
            for s in &samples {
                black_box(det.push(black_box(s)));
            }
        })
    });
    g.finish();

    let mut g = c.benchmark_group("lowpass");
    g.throughput(Throughput::Elements(n));
    g.sample_size(10).measurement_time(Duration::from_secs(2));
    g.bench_function("filter", |b| {
        b.iter(|| {
            let mut lp = LowPass::second_order(50.0, 1000.0).unwrap();
            for s in &samples {
                black_box(lp.filter(black_box(&s.wrench)));
            }
        })
    });
    g.finish();

    let mut g = c.benchmark_group("contact_locator");
    g.throughput(Throughput::Elements(n));
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for method in [Method::Lsq, Method::Robust] {
        g.bench_function(method.as_str(), |b| {
            b.iter(|| {
                let mut loc = ContactLocator::new(LocateConfig {
                    method,
                    ..LocateConfig::default()
                })
                .unwrap();
                let mut found = 0;
                for s in &samples {
                    found += usize::from(loc.push(s).unwrap().is_some());
                }
                found += usize::from(loc.finish().unwrap().is_some());
                assert_eq!(found, 30);
                found
            })
        });
    }
    g.finish();
}

criterion_group!(pipeline, benches);
criterion_main!(pipeline);
