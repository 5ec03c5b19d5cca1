//! The benchmarks' 50 Hz filter cycle and start, shared by `benches/filter.rs`, the A/B
//! harness `examples/cycle_ab.rs` and `tests/nav_no_alloc.rs` (included with `#[path]`), so
//! they time and check the same workload.

use auvnav_model::measurement::{Measurement, MeasurementKind};
use auvnav_model::nav::{FilterMode, NavConfig, Navigator, ProcessKind};
use auvnav_model::state::State12;
use nalgebra::Vector3;

/// The measurements of 50 Hz cycle `k` of a straight track at 1 m/s (DVL every 2nd cycle,
/// ranges to both buoys every 50th).
pub fn cycle(k: u64) -> Vec<Measurement> {
    let t = k as f64 * 0.02;
    let p = Vector3::new(t * 0.88, t * 0.48, 15.0);
    let buoys = [
        Vector3::new(-20.0, 60.0, 0.0),
        Vector3::new(80.0, 60.0, 0.0),
    ];
    let mut out = vec![
        Measurement {
            t,
            kind: MeasurementKind::ThrusterCodes([60.0, 60.0, 60.0, 60.0, 0.0, 0.0]),
        },
        Measurement {
            t,
            kind: MeasurementKind::ImuVelocity(Vector3::new(1.0, 0.001, 0.0)),
        },
        Measurement {
            t,
            kind: MeasurementKind::Attitude(Vector3::new(0.0, 0.0, 0.5)),
        },
        Measurement {
            t,
            kind: MeasurementKind::AngularRate(Vector3::zeros()),
        },
        Measurement {
            t,
            kind: MeasurementKind::Depth(15.0),
        },
    ];
    if k.is_multiple_of(2) {
        out.push(Measurement {
            t,
            kind: MeasurementKind::Dvl {
                u: 1.0,
                v: 0.0,
                w: Some(0.0),
            },
        });
    }
    if k.is_multiple_of(50) {
        for (i, b) in buoys.iter().enumerate() {
            out.push(Measurement {
                t,
                kind: MeasurementKind::SlantRange {
                    buoy: i,
                    range: (p - b).norm(),
                    buoy_position: *b,
                    emitted: None,
                },
            });
        }
    }
    out
}

/// A navigator in `mode` with `process`, started at t = 0 at 15 m depth heading 0.5 rad at
/// 1 m/s (the start the benchmarks and the no-allocation test share).
pub fn started(mode: FilterMode, process: ProcessKind) -> Navigator {
    started_with(&NavConfig {
        mode,
        process,
        ..NavConfig::default()
    })
}

/// The default-mode configuration the field scenario runs with
/// (`NavConfig::tuned_for(&Scenario::field())`): the process noise from the commanded thrust
/// the vertical-current state c_D and the model-mismatch factor states on, which [`started`]'s
/// `NavConfig::default()` leaves off. Panics if any is off (the benchmark would then not time
/// what its name says).
#[allow(dead_code)]
pub fn field_config() -> NavConfig {
    let cfg = NavConfig {
        mode: FilterMode::Tight,
        process: ProcessKind::Vehicle,
        ..NavConfig::tuned_for(&auvnav_model::scenario::Scenario::field())
    };
    assert!(cfg.command_noise.enabled, "field: command noise off");
    assert!(
        auvnav_model::nav::tight::vertical_current_on(&cfg),
        "field: vertical current off"
    );
    assert!(
        cfg.mismatch_sigma.iter().any(|s| *s > 0.0),
        "field: mismatch factor states off"
    );
    cfg
}

/// A navigator with `cfg`, started as [`started`].
pub fn started_with(cfg: &NavConfig) -> Navigator {
    let mut x0 = State12::zeros();
    x0[2] = 15.0;
    x0[5] = 0.5;
    x0[6] = 1.0;
    Navigator::new(cfg, &x0, 0.0)
}

/// [`started`], warmed by cycles 0–499 (past the start-up transient, buoys initialised).
pub fn warmed(mode: FilterMode, process: ProcessKind) -> Navigator {
    warm(started(mode, process))
}

/// [`started_with`] `cfg`, warmed as [`warmed`].
#[allow(dead_code)]
pub fn warmed_with(cfg: &NavConfig) -> Navigator {
    warm(started_with(cfg))
}

/// `nav` fed cycles 0–499.
fn warm(mut nav: Navigator) -> Navigator {
    for k in 0..500 {
        for m in cycle(k) {
            let _ = nav.push(&m);
        }
    }
    nav
}
