//! Criterion benchmarks of the vehicle hot path: one eq. (6) derivative and one RK4 step
//! (four derivatives). The simulator's ≥ 20 000× real-time target at 0.01 s needs an RK4 step
//! well under 500 ns.
//!
//! Run: `cargo bench -p auvnav-model --bench dynamics -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use auvnav_model::controller::{ControllerConfig, WaypointController};
use auvnav_model::state::State12;
use auvnav_model::vehicle::Vehicle;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;

fn moving_state() -> State12 {
    State12::from_column_slice(&[
        10.0, -5.0, 12.0, 0.05, -0.08, 0.7, 1.4, 0.05, -0.03, 0.01, 0.02, -0.03,
    ])
}

fn dynamics(c: &mut Criterion) {
    let v = Vehicle::mmt300();
    let x = moving_state();
    let tau = v.thrust(&[100.0, 90.0, 100.0, 110.0, 5.0, -10.0]);
    let current = Vector3::new(0.2, -0.1, 0.0);
    c.bench_function("vehicle_derivative", |b| {
        b.iter(|| v.derivative(black_box(&x), black_box(&tau), black_box(&current)))
    });
    c.bench_function("vehicle_rk4_step_0.01s", |b| {
        b.iter(|| v.rk4_step(black_box(&x), black_box(&tau), black_box(&current), 0.01))
    });
    // The share of the derivative spent in the three sin/cos pairs.
    c.bench_function("euler_trig", |b| {
        b.iter(|| {
            auvnav_model::vehicle::kinematics::EulerTrig::new(
                black_box(0.05),
                black_box(-0.08),
                black_box(0.7),
            )
        })
    });
    c.bench_function("vehicle_thrust", |b| {
        b.iter(|| v.thrust(black_box(&[100.0, 90.0, 100.0, 110.0, 5.0, -10.0])))
    });
    let mut ctl = WaypointController::new(ControllerConfig::default());
    let target = Vector3::new(80.0, 60.0, 15.0);
    c.bench_function("controller_codes", |b| {
        b.iter(|| ctl.codes(black_box(&x), black_box(&target), 0.1))
    });
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
