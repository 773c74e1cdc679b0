//! Bench binary for the streaming estimator (`cargo bench -p ftloc-core --bench streaming`).
//!
//! 1. Latency of `StreamingEstimator::update`: every call timed with
//!    `std::time::Instant` into a preallocated array; mean, p50, p99, p99.9
//!    and max, overall and per kind of call, for several solve periods.
//! 2. Cost of one `lsq::solve` alone (the running estimate's re-solve) on
//!    the moments of a contact, against the number of GLS passes.
//! 3. Delay from the true contact start to the first running estimate within
//!    1 mm of the truth, in samples, against the spread of force directions.
//!
//! Args: `--quick` for a short run (used by `cargo test --benches`).

#[path = "../tests/streaming_support/mod.rs"]
mod streaming_support;

use std::hint::black_box;
use std::time::Instant;

use ftloc_core::lsq::{self, LsqConfig};
use ftloc_core::streaming::{Status, StreamingConfig, StreamingEstimator, point_error_m};
use ftloc_core::{Wrench, WrenchMoments};
use nalgebra::Point3;
use streaming_support::{ContactSpec, noise, stream};

const RATE_HZ: f64 = 1000.0;

fn percentile(sorted: &[u64], q: f64) -> u64 {
    if sorted.is_empty() {
        return 0;
    }
    let i = ((sorted.len() as f64 - 1.0) * q).round() as usize;
    sorted[i]
}

fn summary(name: &str, ns: &mut [u64]) {
    if ns.is_empty() {
        return;
    }
    ns.sort_unstable();
    let mean = ns.iter().sum::<u64>() as f64 / ns.len() as f64;
    println!(
        "  {name:<14} n={:>8}  mean {:>7.1} ns  p50 {:>6} ns  p99 {:>6} ns  p99.9 {:>7} ns  max {:>8} ns",
        ns.len(),
        mean,
        percentile(ns, 0.5),
        percentile(ns, 0.99),
        percentile(ns, 0.999),
        ns[ns.len() - 1]
    );
}

fn latency(quick: bool) {
    // Contacts 0.4 s long every 0.8 s: half the samples in contact.
    let repeats = if quick { 1 } else { 40 };
    let specs: Vec<ContactSpec> = (0..25)
        .map(|i| {
            let p = Point3::new(0.01 * ((i % 5) as f64 - 2.0), 0.005 * (i % 3) as f64, 0.15);
            ContactSpec::fixed(0.2 + 0.8 * i as f64, p, 20.0)
        })
        .collect();
    let samples = stream(&specs, 20.2, RATE_HZ, 1);
    // Timer overhead.
    let mut overhead = vec![0u64; samples.len()];
    for o in overhead.iter_mut() {
        let t0 = Instant::now();
        *o = t0.elapsed().as_nanos() as u64;
    }
    summary("timer only", &mut overhead);
    for (solve_every, warm_start) in [(1usize, true), (16, true), (64, true), (16, false)] {
        let config = StreamingConfig::new(noise())
            .with_solve_every(solve_every)
            .unwrap()
            .with_warm_start(warm_start);
        let total = samples.len() * repeats;
        let mut all = vec![0u64; total];
        let mut kind = vec![0u8; total];
        let mut k = 0;
        for _ in 0..repeats {
            let mut est = StreamingEstimator::new(config).unwrap();
            for s in &samples {
                let t0 = Instant::now();
                let st = black_box(est.update(black_box(s)));
                all[k] = t0.elapsed().as_nanos() as u64;
                kind[k] = match st {
                    Status::Quiet => 0,
                    Status::Onset { .. } => 1,
                    Status::InContact { fresh: false, .. } => 2,
                    Status::InContact { fresh: true, .. } => 3,
                    Status::Closed { .. } => 4,
                };
                k += 1;
            }
        }
        println!(
            "update, solve_every = {solve_every}, warm_start = {warm_start} ({total} calls, 50 % in contact, 1 kHz stream):"
        );
        let mut by_kind: Vec<Vec<u64>> = vec![Vec::new(); 5];
        for (t, c) in all.iter().zip(&kind) {
            by_kind[*c as usize].push(*t);
        }
        summary("all", &mut all);
        for (name, v) in ["quiet", "onset", "contact", "contact+solve", "end"]
            .iter()
            .zip(by_kind.iter_mut())
        {
            summary(name, v);
        }
    }
}

fn solve_alone(quick: bool) {
    let spec = ContactSpec::fixed(0.3, Point3::new(0.01, -0.02, 0.15), 20.0);
    let samples = stream(&[spec], 1.0, RATE_HZ, 7);
    let baseline = samples[0].wrench;
    let end = spec.start_secs + spec.duration_secs;
    let event: Vec<Wrench> = samples
        .iter()
        .filter(|s| s.time_secs >= spec.start_secs && s.time_secs <= end)
        .map(|s| s.wrench - baseline)
        .collect();
    let moments = WrenchMoments::from_wrenches(&event);
    let calls = if quick { 2_000 } else { 200_000 };
    println!(
        "lsq::solve alone ({} samples of a 20 deg contact, {calls} calls each, every call timed):",
        event.len()
    );
    for gls in [0usize, 1, 3] {
        let config = LsqConfig {
            gls_iterations: gls,
            ..LsqConfig::new(noise())
        };
        let mut ns = vec![0u64; calls];
        for t in ns.iter_mut() {
            let t0 = Instant::now();
            black_box(lsq::solve(black_box(&moments), &config).ok());
            *t = t0.elapsed().as_nanos() as u64;
        }
        summary(&format!("gls passes {gls}"), &mut ns);
    }
}

fn delay_to_1mm(quick: bool) {
    println!("delay from the true contact start to the first running estimate within 1 mm");
    println!("(solve_every = 1, 1 kHz, 10 N peak, sigma_f = 0.02 N, sigma_m = 0.001 N*m, point 0.15 m out;");
    println!(" the force direction sweeps a cone of the given half-angle once per 0.4 s contact; median of seeds)");
    println!("  cone_deg  final_spread_deg  onset_after_start  first_within_1mm  (samples since true start)");
    let seeds = if quick { 3 } else { 25 };
    for cone_deg in [2.0, 5.0, 10.0, 20.0, 30.0, 45.0] {
        let spec = ContactSpec::fixed(0.3, Point3::new(0.01, -0.02, 0.15), cone_deg);
        let config = StreamingConfig::new(noise()).with_solve_every(1).unwrap();
        let start = (spec.start_secs * RATE_HZ) as usize;
        let mut onsets = Vec::new();
        let mut delays = Vec::new();
        let mut spreads = Vec::new();
        let mut never = 0;
        for seed in 0..seeds {
            let samples = stream(&[spec], 1.0, RATE_HZ, 1000 + seed);
            let mut est = StreamingEstimator::new(config).unwrap();
            let mut first = None;
            let mut onset = None;
            for (i, s) in samples.iter().enumerate() {
                let st = est.update(s);
                if let Status::Onset { .. } = st {
                    onset = Some(i - start);
                }
                if let Status::Closed { .. } = st {
                    spreads.extend(est.finished().map(|c| c.estimate.diagnostics.spread_deg));
                }
                if first.is_none() && point_error_m(st.estimate(), &spec.point_start) < 1e-3 {
                    first = Some(i - start);
                }
            }
            onsets.extend(onset);
            match first {
                Some(d) => delays.push(d),
                None => never += 1,
            }
        }
        onsets.sort_unstable();
        delays.sort_unstable();
        spreads.sort_by(f64::total_cmp);
        let median = |v: &[usize]| v.get(v.len() / 2).map_or("-".to_string(), |x| x.to_string());
        let spread = spreads.get(spreads.len() / 2).copied().unwrap_or(f64::NAN);
        println!(
            "  {cone_deg:>8.0}  {spread:>16.1}  {:>17}  {:>16}  {}",
            median(&onsets),
            median(&delays),
            if never > 0 {
                format!("({never}/{seeds} never within 1 mm)")
            } else {
                String::new()
            }
        );
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick" || a == "--test");
    latency(quick);
    solve_alone(quick);
    delay_to_1mm(quick);
}
