//! Whole-model tests of eq. (6): equilibrium, energy, top speed, stability, NaN-freedom.

use nalgebra::{Vector3, Vector6};
use proptest::prelude::*;

use super::*;
use crate::state::State12;

const DT: f64 = 0.01;

fn state(eta: [f64; 6], nu: [f64; 6]) -> State12 {
    let mut x = State12::zeros();
    for i in 0..6 {
        x[i] = eta[i];
        x[6 + i] = nu[i];
    }
    x
}

fn run(v: &Vehicle, x0: State12, codes: [f64; 6], current: Vector3<f64>, seconds: f64) -> State12 {
    let tau = v.thrust(&codes);
    let mut x = x0;
    for _ in 0..(seconds / DT).round() as usize {
        x = v.rk4_step(&x, &tau, &current, DT);
    }
    x
}

#[test]
fn neutral_vehicle_at_rest_stays_put() {
    let v = Vehicle::mmt300();
    let x0 = state([12.0, -3.0, 15.0, 0.0, 0.0, 1.2], [0.0; 6]);
    assert_eq!(
        v.derivative(&x0, &Vector6::zeros(), &Vector3::zeros()),
        State12::zeros()
    );
    let x = run(&v, x0, [0.0; 6], Vector3::zeros(), 60.0);
    assert_eq!(x, x0);
}

#[test]
fn full_forward_thrust_settles_at_top_speed() {
    let v = Vehicle::mmt300();
    let x = run(
        &v,
        State12::zeros(),
        [128.0, 128.0, 128.0, 128.0, 0.0, 0.0],
        Vector3::zeros(),
        120.0,
    );
    let later = run(
        &v,
        x,
        [128.0, 128.0, 128.0, 128.0, 0.0, 0.0],
        Vector3::zeros(),
        10.0,
    );
    let u = later[6];
    eprintln!("u = {u}, x = {later}");
    assert!((u - 2.0).abs() <= 0.05 * 2.0, "u = {u}");
    assert!(
        (later[6] - x[6]).abs() < 1e-3,
        "settled: {} vs {}",
        later[6],
        x[6]
    );
}
