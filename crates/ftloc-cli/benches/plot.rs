//! The pictures of `ftloc locate --plot` on a one-hour 1 kHz press log (the
//! `press` scenario repeated, as `ftloc simulate press --duration-secs
//! 3600`: 3.6 M samples, 1799 contacts), simulated once in memory and
//! located once with the plot collector: the time to draw `timeline.png`
//! (whose cost is the log's length: a 4096-bin envelope) and one
//! `contact-NN.png` (the cost of each contact); and the locate pass itself
//! with and without the collector (what collecting costs).
//!
//! `cargo bench -p ftloc-cli --bench plot`; set `FTLOC_BENCH_PLOT_SECS` to
//! another log length (s) for a quicker run.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ftloc_cli::input::Input;
use ftloc_cli::input::arrays::{ArrayInput, ArrayLog};
use ftloc_cli::locate::locate_with;
use ftloc_cli::report::plot_contact::draw_contact;
use ftloc_cli::report::plot_data::PlotCollector;
use ftloc_cli::report::plot_timeline::draw_timeline;
use ftloc_core::pipeline::LocateConfig;
use ftloc_sim::{Scenario, Simulator};

fn plots(c: &mut Criterion) {
    let secs: f64 = std::env::var("FTLOC_BENCH_PLOT_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3600.0);
    let scenario = Scenario::by_name("press").unwrap().with_duration(secs);
    let (mut t, mut wrench) = (Vec::new(), Vec::new());
    for step in Simulator::new(&scenario, 1).unwrap() {
        t.push(step.sample.time_secs);
        wrench.extend_from_slice(step.sample.wrench.to_vector().as_slice());
    }
    let log = ArrayLog {
        t: &t,
        wrench: &wrench,
        orientation: None,
        position: None,
        accel: None,
        gyro: None,
    };
    let config = LocateConfig::default();
    let mut collector = PlotCollector::new(config.use_differences);
    let source = Input::Arrays(Box::new(ArrayInput::new(log).unwrap()));
    let report = locate_with(source, config, "N*m", Some(&mut collector)).unwrap();
    let data = collector.finish();
    eprintln!(
        "{} samples, {} contacts, timeline {} bins of {} samples",
        t.len(),
        data.contacts.len(),
        data.timeline.bins().len(),
        data.timeline.per_bin()
    );
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("plot");
    group.sample_size(10);
    let run = |collect: bool| {
        let source = Input::Arrays(Box::new(ArrayInput::new(log).unwrap()));
        let mut collector = collect.then(|| PlotCollector::new(config.use_differences));
        let report = locate_with(source, config, "N*m", collector.as_mut()).unwrap();
        black_box((report.json.contacts.len(), collector.map(PlotCollector::finish)))
    };
    group.bench_function("locate", |b| b.iter(|| run(false)));
    group.bench_function("locate_with_collector", |b| b.iter(|| run(true)));
    group.bench_function("timeline_png", |b| {
        b.iter(|| draw_timeline(&dir.path().join("timeline.png"), black_box(&data), &report.json).unwrap())
    });
    group.bench_function("contact_png", |b| {
        b.iter(|| {
            draw_contact(
                &dir.path().join("contact-01.png"),
                1,
                black_box(&data.contacts[0]),
                &report.json.contacts[0],
                &data,
                &report.json,
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, plots);
criterion_main!(benches);
