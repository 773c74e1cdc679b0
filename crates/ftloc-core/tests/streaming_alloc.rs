//! `StreamingEstimator::update` does not allocate: a counting global
//! allocator (armed per thread) watches thousands of updates through quiet
//! stretches, onsets, running solves and ends. A test binary of its own, so
//! its allocator sees nothing else.

mod streaming_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use ftloc_core::streaming::{Status, StreamingConfig, StreamingEstimator};
use nalgebra::Point3;
use streaming_support::{ContactSpec, noise, stream};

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

#[test]
fn update_never_allocates() {
    let specs: Vec<ContactSpec> = (0..4)
        .map(|i| ContactSpec::fixed(0.2 + 0.6 * i as f64, Point3::new(0.01 * i as f64, -0.02, 0.15), 20.0))
        .collect();
    let samples = stream(&specs, 2.6, 1000.0, 3);
    let mut spikes = samples.clone();
    spikes[2400].wrench.force.x = f64::NAN;
    for config in [
        StreamingConfig::new(noise()),
        StreamingConfig::new(noise())
            .with_forgetting_factor(0.99)
            .unwrap()
            .with_solve_every(1)
            .unwrap(),
    ] {
        let mut est = StreamingEstimator::new(config).unwrap();
        let mut ends = 0usize;
        let mut running = 0usize;
        ALLOCATIONS.store(0, Ordering::SeqCst);
        ARMED.with(|a| a.set(true));
        for s in &spikes {
            match est.update(s) {
                Status::Closed { count } => ends += count,
                Status::InContact { fresh: true, .. } => running += 1,
                _ => {}
            }
        }
        // The last contact closes when the stream ends (its after-level is cut
        // short); that does not allocate either.
        loop {
            let n = est.finish();
            if n == 0 {
                break;
            }
            ends += n;
        }
        ARMED.with(|a| a.set(false));
        assert_eq!(ALLOCATIONS.load(Ordering::SeqCst), 0, "update allocated");
        assert_eq!(ends, specs.len());
        // 4 contacts of about 400 samples, one running solve per 16 (or per sample).
        assert!(running >= 4 * 20, "{running} running solves");
    }
    // The counter works: an allocation while armed is seen.
    ARMED.with(|a| a.set(true));
    let v = std::hint::black_box(vec![1u8; 16]);
    ARMED.with(|a| a.set(false));
    drop(v);
    assert!(ALLOCATIONS.load(Ordering::SeqCst) >= 1);
}
