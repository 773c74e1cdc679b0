//! One pass of ContactLocator (lsq or robust) over the pipeline bench's
//! synthetic log (60 s, 1 kHz, a 0.5 s press every 2 s), for instruction counts.
#[path = "../tests/pipeline_common/mod.rs"]
mod pipeline_common;
use ftloc_core::pipeline::{ContactLocator, LocateConfig, Method};
use nalgebra::Point3;
use pipeline_common::{Contact, LogBuilder, Sensor};
fn main() {
    let method = match std::env::args().nth(1).as_deref() {
        Some("robust") => Method::Robust,
        _ => Method::Lsq,
    };
    let secs: f64 = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let mut b = LogBuilder::new(Sensor::default(), secs);
    let mut t = 1.0;
    let mut k = 0;
    while t + 0.6 < secs {
        let p = Point3::new(
            0.01 * ((k % 5) as f64 - 2.0),
            0.005 * (k % 3) as f64,
            0.12 + 0.01 * (k % 4) as f64,
        );
        b = b.contact(Contact::press(p, t, 0.5));
        t += 2.0;
        k += 1;
    }
    let samples = b.build(1);
    let start = std::time::Instant::now();
    let mut loc = ContactLocator::new(LocateConfig {
        method,
        ..LocateConfig::default()
    })
    .unwrap();
    let mut n = 0;
    for s in &samples {
        n += loc.push(s).unwrap().is_some() as usize;
    }
    n += loc.finish().unwrap().is_some() as usize;
    while loc.pop_ready().is_some() {
        n += 1;
    }
    let dt = start.elapsed().as_secs_f64();
    println!(
        "{n} contacts, {} samples, {:.1} ns/sample, {:.2} M samples/s",
        samples.len(),
        dt * 1e9 / samples.len() as f64,
        samples.len() as f64 / dt / 1e6
    );
}
