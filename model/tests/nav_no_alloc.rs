//! The filter cycle performs no heap allocation: a counting global allocator wraps the system
//! one, and a warmed-up navigator processes several seconds of measurements (every channel,
//! both modes, gated outliers and re-initialisation included; one push each and, every other
//! cycle, `Navigator::push_all`) while the count must not move.
//! Besides the default configurations of both modes, the default mode as the field scenario
//! configures it (`NavConfig::tuned_for(&Scenario::field())`: the process noise from the
//! commanded thrust, the vertical-current state c_D and the model-mismatch factor states on),
//! whose extra states and noise terms run code the default configuration skips.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

use auvnav_model::measurement::{Measurement, MeasurementKind};
use auvnav_model::nav::{FilterMode, Navigator, ProcessKind};
use nalgebra::Vector3;

#[path = "../benches/support/cycle.rs"]
#[allow(dead_code)] // the benchmarks' cycle is not used here, only their start
mod workload;
use workload::{field_config, started, started_with};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    /// Set on the thread that runs the filter cycle: only its allocations count, not those
    /// the test harness makes on its own threads meanwhile (e.g. its timeout bookkeeping).
    /// Const-initialised `Cell<bool>`: no lazy init and no destructor inside the allocator.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; counting adds no state
// the allocator relies on.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller upholds `GlobalAlloc::alloc`'s contract, passed on as is.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator (i.e. `System`) with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new: usize) -> *mut u8 {
        count();
        // SAFETY: `ptr` came from this allocator (i.e. `System`) with `layout`.
        unsafe { System.realloc(ptr, layout, new) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A value the optimiser cannot fold, for the counter's own check.
fn k_probe() -> u64 {
    std::hint::black_box(7)
}

/// Measurement `j` of cycle `k` (None past the end of the cycle); fixed-size, no Vec.
fn measurement(k: u64, j: usize, outlier: bool) -> Option<Measurement> {
    let t = k as f64 * 0.02;
    let p = Vector3::new(t * 0.88, t * 0.48, 15.0);
    let b = [
        Vector3::new(-20.0, 60.0, 0.0),
        Vector3::new(80.0, 60.0, 0.0),
    ];
    let kind = match j {
        0 => MeasurementKind::ThrusterCodes([60.0, 60.0, 60.0, 60.0, 0.0, 0.0]),
        1 => MeasurementKind::ImuVelocity(Vector3::new(1.0, 0.0, 0.0)),
        2 => MeasurementKind::Dvl {
            u: 1.0,
            v: 0.0,
            w: None,
        },
        3 => MeasurementKind::Attitude(Vector3::new(0.0, 0.0, 0.5)),
        4 => MeasurementKind::AngularRate(Vector3::zeros()),
        5 => MeasurementKind::Depth(15.0),
        6 | 7 if k.is_multiple_of(50) => {
            let i = j - 6;
            let extra = if outlier { 50.0 } else { 0.0 };
            MeasurementKind::SlantRange {
                buoy: i,
                range: (p - b[i]).norm() + extra,
                buoy_position: b[i],
                emitted: None,
            }
        }
        8 if k.is_multiple_of(50) => MeasurementKind::BuoyFix {
            buoy: 0,
            position: b[0],
        },
        9 => MeasurementKind::Depth(f64::NAN), // rejected input
        _ => return None,
    };
    Some(Measurement { t, kind })
}

/// The navigators checked: both modes with either process model in the default
/// configuration, and the default mode configured for the field scenario.
fn navigators() -> Vec<(String, Navigator)> {
    let mut navs = Vec::new();
    for mode in [FilterMode::Tight, FilterMode::Paper] {
        for process in [ProcessKind::ConstantVelocity, ProcessKind::Vehicle] {
            navs.push((format!("{mode:?}/{process:?}"), started(mode, process)));
        }
    }
    // panics if the field configuration no longer turns on what it is here to exercise
    navs.push(("field".to_string(), started_with(&field_config())));
    navs
}

#[test]
fn filter_cycle_does_not_allocate() {
    for (name, mut nav) in navigators() {
        for k in 0..100 {
            for j in 0..10 {
                if let Some(m) = measurement(k, j, false) {
                    let _ = nav.push(&m);
                }
            }
        }
        // The counter works: an allocation on this thread while counting is seen.
        COUNTING.with(|c| c.set(true));
        let probe = ALLOCATIONS.load(Ordering::Relaxed);
        std::hint::black_box(Box::new(k_probe()));
        assert!(
            ALLOCATIONS.load(Ordering::Relaxed) > probe,
            "allocation counter is blind"
        );
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let mut fused = 0u32;
        for k in 100..600 {
            // outliers from 6 s to 8 s: gated, then a re-initialisation in tight mode
            let outlier = (300..400).contains(&k);
            if k % 2 == 0 {
                for j in 0..10 {
                    if let Some(m) = measurement(k, j, outlier) {
                        if nav.push(&m).is_ok() {
                            fused += 1;
                        }
                    }
                }
            } else {
                // the batch entry on every other cycle
                let cycle = (0..10).filter_map(|j| measurement(k, j, outlier));
                nav.push_all(cycle, |_, r| fused += u32::from(r.is_ok()));
            }
            let _ = nav.predict_to(k as f64 * 0.02 + 0.01);
            std::hint::black_box(nav.estimate());
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        COUNTING.with(|c| c.set(false));
        assert!(fused > 1000);
        assert_eq!(after - before, 0, "{name}: {} allocations", after - before);
    }
}
