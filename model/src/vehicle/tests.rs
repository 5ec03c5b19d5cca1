//! Whole-model tests of eq. (6): equilibrium, energy, top speed, stability, NaN-freedom.

use nalgebra::{Vector3, Vector6};
use proptest::prelude::*;

use super::*;
use crate::simd::Kernel;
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
    assert!((u - 2.0).abs() <= 0.05 * 2.0, "u = {u}");
    assert!(
        (later[6] - x[6]).abs() < 1e-3,
        "settled: {} vs {}",
        later[6],
        x[6]
    );
}

/// Table 3's r_b sign flipped (documented choice): a vehicle released pitched nose-up 0.3 rad
/// and rolled 0.3 rad rights itself.
#[test]
fn pitched_and_rolled_vehicle_rights_itself() {
    let v = Vehicle::mmt300();
    let x = run(
        &v,
        state([0.0, 0.0, 10.0, 0.3, 0.3, 0.0], [0.0; 6]),
        [0.0; 6],
        Vector3::zeros(),
        120.0,
    );
    assert!(
        x[3].abs() < 0.01 && x[4].abs() < 0.01,
        "phi = {}, theta = {}",
        x[3],
        x[4]
    );
    // With the paper's printed r_b = [0, 0, +0.07] the same vehicle capsizes.
    let paper = Vehicle::new(VehicleParams {
        r_b: [0.0, 0.0, 0.07],
        ..Default::default()
    });
    let y = run(
        &paper,
        state([0.0, 0.0, 10.0, 0.0, 0.05, 0.0], [0.0; 6]),
        [0.0; 6],
        Vector3::zeros(),
        30.0,
    );
    assert!(y[4].abs() > 0.5, "theta = {}", y[4]);
}

/// eq. (21) enters once (through C_A): a level vehicle translating with u and w but not
/// rotating gets exactly the pitch acceleration (Z_ẇ − X_u̇)… = −(ν₁ × M_A^Tr ν₁)_y / M₅₅
/// (plus the stabilizer moment, which is switched off here).
#[test]
fn munk_moment_counted_once_in_the_dynamics() {
    let p = VehicleParams {
        fin_lift_coefficient: 0.0,
        ..Default::default()
    };
    let v = Vehicle::new(p.clone());
    let (u, w) = (1.5, 0.2);
    let xd = v.derivative(
        &state([0.0; 6], [u, 0.0, w, 0.0, 0.0, 0.0]),
        &Vector6::zeros(),
        &Vector3::zeros(),
    );
    let ma = inertia::added_mass(&p);
    let munk = damping::munk_moment(
        &Vector3::new(ma[(0, 0)], ma[(1, 1)], ma[(2, 2)]),
        &Vector3::new(u, 0.0, w),
    );
    let expected = -munk.y / v.mass_matrix[(4, 4)];
    assert!(munk.y.abs() > 10.0);
    assert!(
        (xd[10] - expected).abs() < 1e-12,
        "q_dot = {} expected {}",
        xd[10],
        expected
    );
}

/// A vehicle at rest in a current ends up drifting with it (ν_r → 0).
#[test]
fn current_carries_the_vehicle() {
    let v = Vehicle::mmt300();
    let c = Vector3::new(0.2, -0.1, 0.0);
    let x0 = state([0.0, 0.0, 10.0, 0.0, 0.0, 0.7], [0.0; 6]);
    let dist = v.current_disturbance(&x0, &c);
    assert!(dist.norm() > 0.0);
    let x = run(&v, x0, [0.0; 6], c, 1200.0);
    let vel_ned = kinematics::rotation(&kinematics::EulerTrig::new(x[3], x[4], x[5]))
        * Vector3::new(x[6], x[7], x[8]);
    assert!((vel_ned - c).norm() < 0.02, "vel = {vel_ned}");
}

/// The derivative with a current equals eq. (6) with no current and the documented
/// disturbance J^T f_e added to τ.
#[test]
fn current_is_the_documented_disturbance() {
    let v = Vehicle::mmt300();
    let x = state(
        [1.0, 2.0, 12.0, 0.1, -0.2, 0.8],
        [1.2, 0.1, -0.05, 0.03, 0.02, -0.1],
    );
    let c = Vector3::new(0.25, -0.15, 0.02);
    let tau = v.thrust(&[60.0, 40.0, 60.0, 80.0, 10.0, -20.0]);
    let with_current = v.derivative(&x, &tau, &c);
    let as_disturbance = v.derivative(
        &x,
        &(tau + v.current_disturbance(&x, &c)),
        &Vector3::zeros(),
    );
    assert!((with_current - as_disturbance).norm() < 1e-12);
    assert!((with_current - v.derivative(&x, &tau, &Vector3::zeros())).norm() > 1e-3);
}

#[test]
fn serde_round_trip_rebuilds_the_model() {
    let v = Vehicle::new(VehicleParams {
        mass: 160.0,
        ..Default::default()
    });
    let text = toml::to_string(&v).unwrap();
    let back: Vehicle = toml::from_str(&text).unwrap();
    assert_eq!(back, v);
}

fn finite_state() -> impl Strategy<Value = State12> {
    proptest::collection::vec(-1e6f64..1e6, 12).prop_map(|v| State12::from_column_slice(&v))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// With r_g = r_b (no restoring moment), no thrust and no current, ½νᵀMν never grows:
    /// C does no work and every damping term dissipates.
    #[test]
    fn kinetic_energy_never_grows(nu in proptest::array::uniform6(-1.5f64..1.5)) {
        let v = Vehicle::new(VehicleParams { r_b: [0.0; 3], ..Default::default() });
        let mut x = state([0.0; 6], nu);
        let mut e = v.kinetic_energy(&x);
        for _ in 0..300 {
            x = v.rk4_step(&x, &Vector6::zeros(), &Vector3::zeros(), DT);
            let e1 = v.kinetic_energy(&x);
            prop_assert!(e1 <= e * (1.0 + 1e-12) + 1e-12, "{} -> {}", e, e1);
            e = e1;
        }
    }

    /// The default vehicle (CB above CG): kinetic + potential energy never grows, so the
    /// kinetic energy never exceeds its start from a level attitude.
    #[test]
    fn mechanical_energy_never_grows(nu in proptest::array::uniform6(-1.5f64..1.5)) {
        let v = Vehicle::mmt300();
        let mut x = state([0.0; 6], nu);
        let k0 = v.kinetic_energy(&x);
        let mut e = v.mechanical_energy(&x);
        for _ in 0..300 {
            x = v.rk4_step(&x, &Vector6::zeros(), &Vector3::zeros(), DT);
            let e1 = v.mechanical_energy(&x);
            prop_assert!(e1 <= e + 1e-9 * (1.0 + e.abs()), "{} -> {}", e, e1);
            prop_assert!(v.kinetic_energy(&x) <= k0 + 1e-9 * (1.0 + k0));
            e = e1;
        }
    }

    #[test]
    fn derivative_is_finite_for_finite_input(
        x in finite_state(),
        codes in proptest::array::uniform6(-1e4f64..1e4),
        cur in proptest::array::uniform3(-5.0f64..5.0),
    ) {
        let v = Vehicle::mmt300();
        let tau = v.thrust(&codes);
        let d = v.derivative(&x, &tau, &Vector3::from(cur));
        prop_assert!(d.iter().all(|c| c.is_finite()), "{d}");
        let d = v.derivative(&x, &tau, &Vector3::from(cur));
        prop_assert!(d.iter().all(|c| c.is_finite()));
    }

    #[test]
    fn thrust_is_finite_and_bounded(codes in proptest::array::uniform6(-1e6f64..1e6)) {
        let v = Vehicle::mmt300();
        let tau = v.thrust(&codes);
        prop_assert!(tau.iter().all(|c| c.is_finite()));
        prop_assert!(tau.norm() <= 6.0 * 2.0 * v.thrusters.max_force);
    }
}

/// Why the stabilizer lift exists: the paper's finless hull is statically unstable in pitch
/// at speed (Munk moment ≈ 194·u·w N·m against ≈ 103 N·m/rad of restoring moment), so under
/// full forward thrust it pitches away instead of settling.
#[test]
fn finless_hull_does_not_settle_at_full_thrust() {
    let v = Vehicle::new(VehicleParams {
        fin_lift_coefficient: 0.0,
        ..Default::default()
    });
    let x = run(
        &v,
        State12::zeros(),
        [128.0, 128.0, 128.0, 128.0, 0.0, 0.0],
        Vector3::zeros(),
        130.0,
    );
    assert!(x[4].abs() > 0.1, "theta = {}", x[4]);
    let finned = Vehicle::mmt300();
    let y = run(
        &finned,
        State12::zeros(),
        [128.0, 128.0, 128.0, 128.0, 0.0, 0.0],
        Vector3::zeros(),
        130.0,
    );
    assert!(y[4].abs() < 0.02, "theta = {}", y[4]);
}

/// The diagonal fast path and the general M⁻¹ path agree (an offset CG makes M non-diagonal).
#[test]
fn offset_cg_uses_the_full_inverse_consistently() {
    let v = Vehicle::new(VehicleParams {
        r_g: [0.02, 0.0, 0.01],
        ..Default::default()
    });
    let x = state(
        [0.0, 0.0, 5.0, 0.1, -0.1, 0.3],
        [1.0, 0.1, 0.05, 0.02, -0.01, 0.03],
    );
    let tau = v.thrust(&[50.0, 40.0, 30.0, 60.0, 5.0, -5.0]);
    let d = v.derivative(&x, &tau, &Vector3::new(0.1, 0.0, 0.0));
    // M ν̇ must equal the right-hand side of eq. (6) computed independently with the 6×6 C.
    let nu = Vector6::from_fn(|i, _| x[6 + i]);
    let nu_dot = Vector6::from_fn(|i, _| d[6 + i]);
    let lhs = v.mass_matrix * nu_dot;
    let rhs = tau + v.current_disturbance(&x, &Vector3::new(0.1, 0.0, 0.0))
        - coriolis::coriolis_matrix(&v.mass_matrix, &nu) * nu
        - v.damping.damping(
            &Vector3::new(nu[0], nu[1], nu[2]),
            &Vector3::new(nu[3], nu[4], nu[5]),
        )
        - restoring::restoring(
            v.params.weight(),
            v.params.buoyancy_n(),
            &Vector3::from(v.params.r_g),
            &Vector3::from(v.params.r_b),
            x[3].sin_cos(),
            x[4].sin_cos(),
        );
    assert!((lhs - rhs).norm() < 1e-9, "{}", (lhs - rhs).norm());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// The closed-form ∂ν̇/∂x and ∂ν̇/∂c against central differences of `derivative`, with
    /// and without a current, for the MMT-300 and a vehicle with r_g ≠ 0 (coupled M).
    #[test]
    fn dynamics_jacobian_matches_central_differences(
        eta in proptest::array::uniform6(-1.2f64..1.2),
        nu in proptest::array::uniform6(-2.0f64..2.0),
        c in proptest::array::uniform3(-0.5f64..0.5),
        coupled in any::<bool>(),
    ) {
        let v = if coupled {
            Vehicle::new(VehicleParams {
                r_g: [0.01, -0.02, 0.03],
                ..VehicleParams::default()
            })
        } else {
            Vehicle::mmt300()
        };
        let x = state(eta, nu);
        let tau = v.thrust(&[40.0, -20.0, 60.0, 10.0, 5.0, -30.0]);
        for current in [Vector3::zeros(), Vector3::from(c)] {
            let (j, jc) = v.dynamics_jacobian(&x, &current);
            let nu_dot = |x: &State12, cur: &Vector3<f64>| {
                v.derivative(x, &tau, cur).fixed_rows::<6>(6).into_owned()
            };
            let d = central_differences(|x| nu_dot(x, &current), &x, 1e-6);
            let dc = central_differences(|c| nu_dot(&x, c), &current, 1e-6);
            for (r, col) in (0..6).flat_map(|r| (0..12).map(move |c| (r, c))) {
                let (a, b) = (j[(r, col)], d[(r, col)]);
                prop_assert!((a - b).abs() <= 1e-5 * (1.0 + b.abs()), "({}, {}) {} vs {}", r, col, a, b);
            }
            // all three current columns: north, east and the down one (the vertical current
            // state's, `nav::tight::VERTICAL_CURRENT`)
            for (r, k) in (0..6).flat_map(|r| (0..3).map(move |k| (r, k))) {
                let (a, b) = (jc[(r, k)], dc[(r, k)]);
                prop_assert!((a - b).abs() <= 1e-5 * (1.0 + b.abs()), "current ({}, {}) {} vs {}", r, k, a, b);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The scalar form of eq. (6) for a diagonal M is the matrix form to rounding (10⁻¹³ of
    /// the largest component), in still water and in a current, at any attitude (the Euler
    /// singularity included), and at rest both are exactly zero.
    #[test]
    fn scalar_derivative_is_the_matrix_form(
        eta in proptest::array::uniform6(-4.0f64..4.0),
        nu in proptest::array::uniform6(-3.0f64..3.0),
        tau in proptest::array::uniform6(-200.0f64..200.0),
        c in proptest::array::uniform3(-0.5f64..0.5),
        still in any::<bool>(),
    ) {
        let v = Vehicle::mmt300();
        prop_assert!(v.diagonal.is_some(), "the MMT-300's M is diagonal");
        let x = state(eta, nu);
        let tau = Vector6::from(tau);
        let c = if still { Vector3::zeros() } else { Vector3::from(c) };
        let t = EulerTrig::new(x[3], x[4], x[5]);
        let fast = v.derivative_with(&x, &t, &tau, &c);
        let reference = v.derivative_matrix(&x, &t, &tau, &c);
        let tol = 1e-13 * (1.0 + reference.amax());
        for i in 0..12 {
            prop_assert!((fast[i] - reference[i]).abs() <= tol, "component {}: {} vs {}", i, fast[i], reference[i]);
        }
        let rest = state([eta[0], eta[1], eta[2], 0.0, 0.0, eta[5]], [0.0; 6]);
        let t = EulerTrig::new(0.0, 0.0, eta[5]);
        prop_assert_eq!(v.derivative_with(&rest, &t, &Vector6::zeros(), &Vector3::zeros()), State12::zeros());
    }
}

/// An offset centre of gravity couples M's blocks: the matrix form is used.
#[test]
fn coupled_mass_matrix_takes_the_matrix_form() {
    let v = Vehicle::new(VehicleParams {
        r_g: [0.05, 0.0, 0.02],
        ..Default::default()
    });
    assert!(v.diagonal.is_none());
}

/// RK4 with the stages' sines and cosines by angle addition is RK4 with `sin_cos` in every
/// stage to rounding: 120 s of a turning, diving, rolling vehicle in a current (rates up to
/// 1.7 rad/s, so some stages fall back to `sin_cos`) stay within 10⁻¹⁰ of the reference
/// (2·10⁻¹⁴ measured).
#[test]
fn rk4_step_is_plain_rk4_to_rounding() {
    let v = Vehicle::mmt300();
    let tau = v.thrust(&[100.0, 60.0, -40.0, 128.0, 90.0, -70.0]);
    let current = Vector3::new(0.2, -0.1, 0.05);
    let plain = |x: &State12| {
        let k1 = v.derivative(x, &tau, &current);
        let k2 = v.derivative(&(x + k1 * (0.5 * DT)), &tau, &current);
        let k3 = v.derivative(&(x + k2 * (0.5 * DT)), &tau, &current);
        let k4 = v.derivative(&(x + k3 * DT), &tau, &current);
        x + (k1 + (k2 + k3) * 2.0 + k4) * (DT / 6.0)
    };
    let (mut a, mut b) = (
        state(
            [0.0, 0.0, 5.0, 0.3, -0.2, 0.0],
            [0.5, 0.0, 0.0, 0.5, 0.1, 0.2],
        ),
        State12::zeros(),
    );
    b.copy_from(&a);
    let (mut worst, mut fastest): (f64, f64) = (0.0, 0.0);
    for _ in 0..12_000 {
        a = v.rk4_step(&a, &tau, &current, DT);
        b = plain(&b);
        worst = worst.max((a - b).amax());
        fastest = fastest.max(a.fixed_rows::<3>(9).amax());
    }
    eprintln!("stepped-trig RK4 vs plain RK4 over 120 s: {worst:e} (fastest rate {fastest} rad/s)");
    assert!(worst <= 1e-10, "{worst}");
    assert!((a - State12::zeros()).amax() > 10.0, "the vehicle moved");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// The truth's fast paths are their references bit for bit: `damping_exact` is
    /// `damping` with the filter's linearisation off, and the RK4 step of a diagonal M with
    /// the exact damping (`ExactRk4`, eq. 6 without the per-call dispatch) is the
    /// stages through `derivative_with` — at any state, in still water and in a current (two
    /// halves), the stages' angle steps past `STEP_MAX` (the `sin_cos` fallback) included.
    #[test]
    fn truth_fast_paths_are_their_references_bit_for_bit(
        eta in proptest::array::uniform6(-4.0f64..4.0),
        nu in proptest::array::uniform6(-3.0f64..3.0),
        tau in proptest::array::uniform6(-200.0f64..200.0),
        c0 in proptest::array::uniform3(-0.5f64..0.5),
        c1 in proptest::array::uniform3(-0.5f64..0.5),
        still in any::<bool>(),
        dt in prop_oneof![Just(0.02), Just(0.01), 0.001f64..0.1],
    ) {
        let v = Vehicle::mmt300();
        prop_assert!(v.damping.is_exact());
        let x = state(eta, nu);
        let (v1, v2) = (Vector3::new(nu[0], nu[1], nu[2]), Vector3::new(nu[3], nu[4], nu[5]));
        let (fast, reference) = (v.damping.damping_exact(&v1, &v2), v.damping.damping(&v1, &v2));
        for i in 0..6 {
            prop_assert_eq!(fast[i].to_bits(), reference[i].to_bits());
        }
        let tau = Vector6::from(tau);
        let (c0, c1) = if still {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            (Vector3::from(c0), Vector3::from(c1))
        };
        let t = EulerTrig::new(x[3], x[4], x[5]);
        let fast = v.rk4_step_halves(&x, &t, &tau, [&c0, &c1], dt);
        let reference = Vehicle::rk4_stages(&General { v: &v, tau: &tau }, &x, &t, [&c0, &c1], dt);
        for i in 0..12 {
            prop_assert_eq!(fast[i].to_bits(), reference[i].to_bits(), "component {}", i);
        }
    }
}

/// The RK4 copy tests' two vehicles: the MMT-300 and the field truth's mismatched one.
#[cfg(target_arch = "x86_64")]
fn rk4_test_vehicles() -> [Vehicle; 2] {
    let field = crate::scenario::Scenario::field();
    [
        Vehicle::mmt300(),
        Vehicle::new(crate::sim::truth_params(
            &field.vehicle,
            &field.truth_mismatch(1),
        )),
    ]
}

/// Step `k`'s state for the RK4 copy tests: components uniform in ±`scale`, and on every
/// seventh step one of them replaced by one of the `odd` values.
#[cfg(target_arch = "x86_64")]
fn random_rk4_state(rng: &mut impl rand::Rng, k: u32, scale: f64, odd: &[f64]) -> State12 {
    let mut x = State12::from_fn(|_, _| scale * rng.gen_range(-1.0..1.0));
    if k.is_multiple_of(7) {
        let i = rng.gen_range(0..12);
        x[i] = odd[rng.gen_range(0..odd.len())];
    }
    x
}

/// The AVX copy of the truth's RK4 step (`ExactRk4` through `simd::with_avx`: compiled for
/// AVX, its four eq. (6) evaluations inlined) is the baseline copy bit for bit:
/// 200 000 seeded steps of the MMT-300 and of the field truth's mismatched vehicle, states up
/// to ±10³ (the pitch singularity, zeros of either sign, NaN and ±∞ among the components),
/// still water and two different half-step currents, steps of 0.001–0.1 s. Every value that
/// is not NaN has the same bits; a NaN is NaN in both.
#[cfg(target_arch = "x86_64")]
#[test]
fn rk4_avx_copy_is_the_baseline_bit_for_bit() {
    use rand::{Rng, SeedableRng};
    if !crate::simd::available() {
        eprintln!("no AVX on this CPU: the copy is never called");
        return;
    }
    let vehicles = rk4_test_vehicles();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(47);
    let odd = [
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
        0.0,
        -0.0,
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
    ];
    for k in 0..200_000u32 {
        let v = &vehicles[(k % 2) as usize];
        let d = v.diagonal.as_ref().expect("a diagonal M");
        assert!(v.damping.is_exact());
        let scale = [1.0, 10.0, 1e3][(k % 3) as usize];
        let x = random_rk4_state(&mut rng, k, scale, &odd);
        let tau = Vector6::from_fn(|_, _| rng.gen_range(-200.0..200.0));
        let mut current = || Vector3::from_fn(|_, _| rng.gen_range(-0.5..0.5));
        let (c0, c1) = match k % 3 {
            0 => (Vector3::zeros(), Vector3::zeros()),
            1 => {
                let c = current();
                (c, c)
            }
            _ => (current(), current()),
        };
        let dt = [0.02, 0.01, rng.gen_range(0.001..0.1)][(k % 3) as usize];
        let t = EulerTrig::new(x[3], x[4], x[5]);
        let kernel = || ExactRk4 {
            f: ExactDiagonalInline { v, d, tau: &tau },
            x: &x,
            t: &t,
            current_ned: [&c0, &c1],
            dt,
        };
        let base = kernel().run::<false>();
        let avx = crate::simd::avx_copy(kernel()).expect("AVX (checked at the top)");
        // a NaN as NaN: which operand's NaN an x86 operation passes on depends on the order
        // the compiler gives a commutative operation's operands, which the two copies need
        // not share (the simulator holds a non-finite step; no NaN is kept or emitted)
        let bits = |v: f64| (!v.is_nan()).then_some(v.to_bits());
        for i in 0..12 {
            assert_eq!(
                bits(avx[i]),
                bits(base[i]),
                "step {k}, component {i}: {x:?}"
            );
        }
    }
}

/// The truth's fused RK4 step (`TruthRk4` through `simd::with_avx_fma`): the AVX + FMA copy
/// is the portable copy (`mul_add` through the library's `fma`) bit for bit, over 100 000
/// seeded steps of the MMT-300 and of the field truth's mismatched vehicle as in
/// `rk4_avx_copy_is_the_baseline_bit_for_bit` (states to ±10³ with odd values, still water
/// and two half-step currents, steps of 0.001–0.1 s); and at the shipped scales (states to
/// ±1, 0.02 s) it is the unfused step (`rk4_step_halves`) to rounding, 10⁻¹³ relative.
#[cfg(target_arch = "x86_64")]
#[test]
fn rk4_truth_fma_copy_is_the_portable_copy_bit_for_bit() {
    use rand::{Rng, SeedableRng};
    let vehicles = rk4_test_vehicles();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(53);
    let odd = [
        f64::NAN,
        f64::INFINITY,
        0.0,
        -0.0,
        std::f64::consts::FRAC_PI_2,
    ];
    for k in 0..100_000u32 {
        let v = &vehicles[(k % 2) as usize];
        let d = v.diagonal.as_ref().expect("a diagonal M");
        let scale = [1.0, 10.0, 1e3][(k % 3) as usize];
        let x = random_rk4_state(&mut rng, k, scale, &odd);
        let tau = Vector6::from_fn(|_, _| rng.gen_range(-200.0..200.0));
        let (c0, c1) = if k % 2 == 0 {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            (
                Vector3::from_fn(|_, _| rng.gen_range(-0.5..0.5)),
                Vector3::from_fn(|_, _| rng.gen_range(-0.5..0.5)),
            )
        };
        let dt = [0.02, 0.01, rng.gen_range(0.001..0.1)][(k % 3) as usize];
        let t = EulerTrig::new(x[3], x[4], x[5]);
        let kernel = || TruthRk4 {
            f: FusedDiagonal { v, d, tau: &tau },
            x: &x,
            t: &t,
            current_ned: [&c0, &c1],
            dt,
        };
        let portable = kernel().run::<false>();
        let bits = |v: f64| (!v.is_nan()).then_some(v.to_bits());
        if crate::simd::available_fma() {
            let fma = crate::simd::with_avx_fma(kernel());
            for i in 0..12 {
                assert_eq!(bits(fma[i]), bits(portable[i]), "step {k}, component {i}");
            }
        }
        if scale == 1.0 && k % 7 != 0 && dt == 0.02 {
            let plain = v.rk4_step_halves(&x, &t, &tau, [&c0, &c1], dt);
            let truth = v.rk4_step_truth(&x, &t, &tau, [&c0, &c1], dt);
            for i in 0..12 {
                let tol = 1e-13 * plain[i].abs().max(x[i].abs()).max(1.0);
                assert!(
                    (truth[i] - plain[i]).abs() <= tol,
                    "step {k}, component {i}"
                );
            }
        }
    }
}
