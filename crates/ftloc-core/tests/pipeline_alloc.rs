//! The per-sample paths of the log pipeline do not allocate:
//! `EventDetector::push` (through quiet stretches, candidates, onsets with
//! their CUSUM refinement, contacts, ends and dropped spikes),
//! `LowPass::filter` and `StaticPoseFinder::push`. A counting global
//! allocator, armed per thread; a test binary of its own.

mod pipeline_common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use ftloc_core::Wrench;
use ftloc_core::events::{DetectorStatus, EventConfig, EventDetector};
use ftloc_core::payload::{StaticPoseConfig, StaticPoseFinder};
use ftloc_core::preprocess::LowPass;
use nalgebra::{Point3, UnitQuaternion, Vector3};
use pipeline_common::{Contact, LogBuilder, Profile, Sensor};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if ARMED.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` with the counter armed on this thread; returns the allocations.
fn count(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn the_per_sample_paths_never_allocate() {
    let sensor = Sensor::default();
    let mut log = LogBuilder::new(sensor, 3.0)
        .contact(Contact::press(Point3::new(0.01, 0.0, 0.12), 0.5, 0.5))
        .contact(Contact::press(Point3::new(0.0, 0.02, 0.15), 1.5, 0.3));
    let mut impact = Contact::press(Point3::new(0.0, 0.0, 0.1), 2.3, 0.03);
    impact.profile = Profile::Impact { peak_n: 20.0 };
    log = log.contact(impact);
    log.spikes
        .push((2.0, Wrench::new(Vector3::new(5.0, 0.0, 0.0), Vector3::zeros())));
    log.orientation = Some(|t| UnitQuaternion::from_euler_angles(0.0, if t < 1.5 { 0.0 } else { 0.5 }, 0.0));
    let samples = log.build(1);

    let mut detector = EventDetector::new(EventConfig::default(), sensor.noise()).unwrap();
    let mut lowpass = LowPass::second_order(50.0, sensor.rate_hz).unwrap();
    let mut finder = StaticPoseFinder::new(StaticPoseConfig::default()).unwrap();
    let mut onsets = 0usize;
    let mut ends = 0usize;
    let mut poses = 0usize;
    let mut nan = samples[100];
    nan.wrench.force.x = f64::NAN;
    let allocations = count(|| {
        for s in samples.iter().chain(std::iter::once(&nan)) {
            match detector.push(s) {
                DetectorStatus::Onset { lookback, .. } => {
                    onsets += 1;
                    assert!(detector.recent(lookback).count() == lookback);
                }
                DetectorStatus::End { .. } => ends += 1,
                _ => {}
            }
            std::hint::black_box(lowpass.filter(&s.wrench));
            poses += usize::from(finder.push(s).is_some());
        }
        poses += usize::from(finder.finish().is_some());
    });
    assert_eq!(allocations, 0);
    // The run went through every state: three events, two poses (the
    // orientation change at 1.5 s; the contacts break stretches too, so at
    // least two).
    assert_eq!((onsets, ends), (3, 3));
    assert!(poses >= 2);
    // The counter does see allocations.
    assert!(count(|| drop(std::hint::black_box(vec![0u8; 16]))) > 0);
}
