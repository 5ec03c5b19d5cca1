//! The paper and field scenarios' truth and measurement streams are pinned bit for bit: a
//! change to the simulator that moves either (a new disturbance, time of flight, a new RNG
//! draw) fails here unless the scenario asks for it. The pins were taken from the simulator
//! before the `[disturbance]` section and time-of-flight ranges existed; the field pin is of
//! field.toml without its `[disturbance]` section and with instantaneous ranges (it gained
//! both since).
//!
//! Re-pinned once on purpose: the truth's RK4 now takes its stages' sines and cosines by
//! angle addition and eq. (6) for the MMT-300's diagonal M as its few non-zero products
//! (rounding-level changes, no discrete decision moved): over twelve 300 s missions (paper
//! and field, both filter modes, seeds 1–3, every 0.02 s) the true position moved by at most
//! 7.1·10⁻¹⁵ m and the estimates by 2.8·10⁻¹⁴ m against the previous pins' simulator.
//!
//! Re-pinned a second time on purpose, a model change: the truth's RK4 step is 0.02 s (the
//! control period) instead of 0.01 s, with the gust and the current's variation held on the
//! half steps (the old 0.01 s grid: the same draws). Sample instants, measurement counts and
//! buoy tracks are unchanged (bit for bit); the vehicle's truth moved, over 300 s (seeds 1
//! and 2), by at most 2.8·10⁻¹⁰ m on paper, 2.6·10⁻⁶ m on paper-disturbed and field and
//! 6.8·10⁻⁶ m on survey (7.4·10⁻⁶ m over its hour), the RK4 integration error at the
//! new step; against 16 sub-steps of the same held inputs the new step is within 1.5·10⁻⁶ m
//! over 300 s (`sim::tests::truth_step_converges`). These pins hash the samples' bits, which
//! any such change moves.
//!
//! Re-pinned a third time on purpose, a rounding-level change: the controller's thruster
//! codes come from a tabulated guess and two Newton steps instead of a searched interval, a
//! Hermite guess and a Halley step (`Thrusters::code_for_force`; both within ≈ 3·10⁻¹³ of the
//! exact inverse). Over the four 300 s missions of `cycle_ab truth` (paper and field, both
//! filter modes, seeds 1 and 7) the codes moved by at most 4.4·10⁻¹², the true position by
//! 1.4·10⁻¹⁴ m and the estimates by 7.1·10⁻¹⁴ m.
//!
//! Re-pinned a fourth time on purpose, a rounding-level change: the truth's RK4 step
//! (`Vehicle::rk4_step_truth`) and the controller's inversion (its cubic guess and Newton
//! steps) take fused multiply–adds where a product meets a sum. Over the four 300 s
//! missions of `cycle_ab truth` / `dump` the true position moved by at most 1.4·10⁻¹⁴ m,
//! the codes by 5.1·10⁻¹³ and the estimates' positions by 4.3·10⁻¹⁴ m.

use auvnav_model::scenario::Scenario;
use auvnav_model::sim::Simulation;

/// FNV-1a over bytes.
fn fnv(h: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *h ^= *b as u64;
        *h = h.wrapping_mul(0x100_0000_01b3);
    }
}

/// Hash of every measurement (postcard bytes) and of the true vehicle and buoy states at
/// every second of `seconds` s under `seed`.
fn stream_hash(s: &Scenario, seed: u64, seconds: usize) -> u64 {
    let mut sim = Simulation::new(s, seed);
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut out = Vec::new();
    for k in 1..=seconds {
        out.clear();
        sim.advance(k as f64, &mut out);
        fnv(&mut h, &postcard::to_allocvec(&out).unwrap());
        let tr = sim.truth();
        for v in tr
            .vehicle
            .iter()
            .chain(tr.buoys.iter().flat_map(|b| b.iter()))
        {
            fnv(&mut h, &v.to_bits().to_le_bytes());
        }
    }
    h
}

#[test]
fn paper_and_field_streams_are_pinned() {
    let paper = stream_hash(&Scenario::paper(), 1, 300);
    let mut old_field = Scenario::field();
    assert!(!old_field.disturbance.is_none());
    old_field.disturbance = Default::default();
    assert!(old_field.sensors.range.time_of_flight);
    old_field.sensors.range.time_of_flight = false;
    let field = stream_hash(&old_field, 7, 300);
    eprintln!("paper {paper:#018x} field {field:#018x}");
    assert_eq!(paper, PAPER);
    assert_eq!(field, FIELD);
}

const PAPER: u64 = 0xe099_97ed_be7d_169d;
const FIELD: u64 = 0xfc06_1775_5f46_3d47;

/// An explicit all-zero `[disturbance]` section is the absent one, bit for bit, and a disturbed
/// truth is seeded: the same seed gives the same numbers, another seed others.
#[test]
fn zero_disturbance_is_none_and_disturbed_runs_are_seeded() {
    let zero = format!(
        "{}\n[disturbance.gust]\nsigma_horizontal = 0.0\ntau_horizontal = 30.0\n[disturbance.thrust]\nsigma_fraction = 0.0\n[disturbance.mismatch]\nmass = 1.0\n",
        auvnav_model::scenario::PAPER_TOML
    );
    let zero = Scenario::from_toml_str(&zero).unwrap();
    assert_eq!(
        stream_hash(&zero, 1, 60),
        stream_hash(&Scenario::paper(), 1, 60)
    );
    let d = Scenario::paper_disturbed();
    let (a, b, c) = (
        stream_hash(&d, 3, 60),
        stream_hash(&d, 3, 60),
        stream_hash(&d, 4, 60),
    );
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_ne!(a, stream_hash(&Scenario::paper(), 3, 60));
}
