//! The filter tuning a scenario implies: [`NavConfig::tuned_for`] copies the scenario's sensor
//! and buoy models into the filter's noise models. It lives in the scenario layer because it
//! reads a whole [`Scenario`]; the filter's configuration ([`NavConfig`]) is plain data below it.

// NaN-aware comparisons (`!(x > 0.0)` is true for NaN) are deliberate: a NaN gets the floor.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::Scenario;
use crate::nav::config::{CommandNoise, FilterMode, NavConfig, MAX_BUOYS};

/// Smallest white process noise on the attitude (rad²/s), body velocity (m²/s³) and rates
/// (rad²/s³): the filter's own model error on a noiseless truth, measured. From the true
/// state, one filter propagation step (Heun, 0.02 s, thruster codes held as the truth holds
/// them) against the truth's RK4 over the same interval along the paper mission: the mean
/// square of the residual accumulated over 0.02–10 s, per second, is at most 2.3·10⁻¹⁴ on
/// φ, θ, ψ, u, v, w, p, q, r (test `the_floor_covers_the_model_error`; the codes change only
/// at the 50 Hz control instants the filter also steps at, so holding them adds no
/// zero-order-hold error). The floor is the decade above that residual: it covers the model
/// error and keeps P positive definite, and no more. The earlier 10⁻⁵ (and 10⁻⁶ m²/s on the
/// position) was a hand value that made the filter distrust an exact model: on paper.toml
/// (20 runs, after 20 s) RMSE x/y/z 0.0091/0.0095/0.0054 m, 3.9/2.5/6.9 × the PCRLB, against
/// 0.0020/0.0035/0.0008 m with the measured floors (and the still-water and
/// constant-surface-current priors of [`NavConfig::tuned_for`]); position NEES inside on
/// 94 % and 98 % of the steps. The floor is no larger because the noiseless vehicle's
/// position over its 230 s hold is sensitive to it: a white PSD q on ν lets the position
/// wander by q·t³/3, 2 mm for q = 10⁻¹² — the RMSE itself — and with 10⁻¹² the position NEES
/// is inside on 78 % of the steps (22 % below).
pub const Q_MODEL_FLOOR: f64 = 1e-13;

/// Smallest process noise on each body rate, rad²/s³: the same measured model error as
/// [`Q_MODEL_FLOOR`].
pub const Q_RATE_FLOOR: f64 = Q_MODEL_FLOOR;

/// Smallest white process noise on the position, m²/s: the same measurement as
/// [`Q_MODEL_FLOOR`] gives at most 7.3·10⁻¹³ on x (over 10 s: the Heun step's position error
/// in the transit, a drift of 2·10⁻⁷ m/s, 10 µm over the run), 10⁻¹⁴ on y and z; the decade
/// above. The kinematics η̇₁ = R(η₂)ν₁ (eq. 1) are otherwise exact.
pub const Q_POSITION_FLOOR: f64 = 1e-12;

/// Whether [`NavConfig::tuned_for`] leaves the current at the vehicle to be estimated: the
/// `[filter]` does not pin it (`current_sigma` > 0) and the scenario has a current at the
/// vehicle or a horizontal gust (in still water the states are pinned at zero).
pub fn current_estimated(scenario: &Scenario) -> bool {
    let g = &scenario.disturbance.gust;
    let gusty = g.sigma_horizontal > 0.0 && g.tau_horizontal > 0.0;
    scenario.filter.current_sigma > 0.0 && (scenario.current.at_vehicle.is_some() || gusty)
}

/// Whether [`NavConfig::tuned_for`] gives the filter its vertical-current state
/// (`vertical_current_sigma` > 0, `nav::tight::VERTICAL_CURRENT`): the scenario has a
/// vertical gust (`[disturbance.gust]` σ_v, τ_v both positive), the truth's vertical water
/// velocity, a Gauss–Markov process the state then models with the same σ and τ. Without
/// one the state is off (pinned at zero, uncoupled), as the horizontal current's states are
/// pinned in still water.
pub fn vertical_current_estimated(scenario: &Scenario) -> bool {
    let g = &scenario.disturbance.gust;
    g.sigma_vertical > 0.0 && g.tau_vertical > 0.0
}

/// The gust's white part on u, v, w (m²/s³): its driving-noise PSD 2σ²/τ on each axis no
/// state carries — the horizontal gust is the current states' when they are on
/// (`current_sigma` > 0), the vertical one the vertical-current state's when there is one —
/// so that no disturbance is counted twice, once as a state and once as white noise.
fn white_gust_psd(scenario: &Scenario) -> [f64; 3] {
    let gust = |sigma: f64, tau: f64| {
        if sigma > 0.0 && tau > 0.0 {
            2.0 * sigma * sigma / tau
        } else {
            0.0
        }
    };
    let g = &scenario.disturbance.gust;
    let horizontal = if scenario.filter.current_sigma > 0.0 {
        0.0
    } else {
        gust(g.sigma_horizontal, g.tau_horizontal)
    };
    let vertical = if vertical_current_estimated(scenario) {
        0.0
    } else {
        gust(g.sigma_vertical, g.tau_vertical)
    };
    [horizontal, horizontal, vertical]
}

/// A constant unmodelled acceleration `a` on an axis whose velocity is measured with white
/// noise of spectral density `r`: the smallest white process-noise PSD q for which the
/// filter's steady-state lag stays within its own 1σ. A random-walk velocity observed
/// continuously has P = √(q r) and bandwidth ω = √(q/r), so a constant input a lags by
/// a/ω = a√(r/q); a√(r/q) ≤ (q r)^{1/4} ⇔ q ≥ a^{4/3} r^{1/3}. Zero without an input or
/// without a measurement of the axis (r not finite: there is no lag to bound).
pub fn lag_covering_psd(a: f64, r: f64) -> f64 {
    if a > 0.0 && r > 0.0 && r.is_finite() {
        a.powf(4.0 / 3.0) * r.cbrt()
    } else {
        0.0
    }
}

/// The white-noise PSD of each axis's velocity measurements (m²/s on u, v, w: the DVL and
/// the IMU velocity combined, the IMU alone on w when the DVL does not report it; rad²/s on
/// p, q, r: the gyro), σ²/rate per sensor; infinite for an axis nothing measures.
pub fn velocity_measurement_psd(scenario: &Scenario) -> [f64; 6] {
    let s = &scenario.sensors;
    let psd = |sigma: f64, rate: f64| {
        if sigma > 0.0 && rate > 0.0 {
            sigma * sigma / rate
        } else {
            f64::INFINITY
        }
    };
    let combine = |a: f64, b: f64| 1.0 / (1.0 / a + 1.0 / b);
    let imu = psd(s.imu_velocity.sigma, s.imu_velocity.rate);
    let dvl = psd(s.dvl.sigma, s.dvl.rate);
    let r_rot = psd(s.angular_rate.sigma, s.angular_rate.rate);
    [
        combine(imu, dvl),
        combine(imu, dvl),
        if s.dvl.heave { combine(imu, dvl) } else { imu },
        r_rot,
        r_rot,
        r_rot,
    ]
}

/// Whether [`NavConfig::tuned_for`] makes the model mismatch's factors filter states
/// (`mismatch_sigma`, `nav::mismatch`): the scenario's `[disturbance.mismatch]` is not the
/// identity (a truth whose vehicle is the model's needs none).
pub fn mismatch_estimated(scenario: &Scenario) -> bool {
    !scenario.disturbance.mismatch.is_identity()
}

/// The prior σ of the mismatch factors' states [thrust, damping, added mass, mass]:
/// |1 − factor| of `[disturbance.mismatch]` (zero, i.e. off, for a factor of 1 and for all
/// when [`mismatch_estimated`] is false). The scenario states the factors as the truth's
/// values; the filter takes only their magnitude as its uncertainty about the model (as
/// [`command_noise`]'s bounds do), with prior mean 1: it is not told the truth's sign or value.
///
/// Why states and not the white lag term alone: the mismatch's acceleration error is the
/// signed sum M⁻¹[(k_T − 1)τ − (k_D − 1)D ν_r − …] of a few constant factors times
/// quantities the filter knows at every step, a correlated error; as white noise it needs
/// the lag-covering PSD of its bound (the triangle sum of the terms), which the error stays
/// below most of the time, so the filter was conservative where the mismatch dominates.
/// Measured (`RUNS=20 [SCENARIO=paper-disturbed] cargo test --release -p auvnav-model --test
/// field_divergence -- --ignored --nocapture field_monte_carlo`, after 20 s; before: the lag
/// term of the whole bound): 12-D NEES inside its per-step bounds on field.toml 25 → 57 % of
/// the steps (mean 9.19 → 11.89 of 12), paper-disturbed.toml 26 → 53 % (9.08 → 11.92);
/// position NEES 93 → 93 % and 96 → 93 %; every NIS 93–96 % inside either way; RMSE ÷
/// PCRLB x/y/z 0.85/0.97/1.11 → 0.87/0.97/1.06 and 1.10/1.06/1.12 → 1.12/1.06/1.05;
/// survey.toml (`SCENARIO=survey`) 12-D NEES 20 → 15 % inside (mean 9.78 → 11.20: 72 % below,
/// 13 % above), position NEES 95 → 93 %, RMSE ÷ PCRLB 1.12/1.24/1.17 → 1.10/1.17/1.05.
/// The smoother on paper-disturbed.toml (`cargo xtask demo --scenario paper-disturbed
/// --no-fmu --runs 20 --smooth`): smoothed ÷ smoothing PCRLB 1.17/1.09/1.17 (bec7ea0) →
/// 1.16/1.06/1.08, below the forward filter on every axis. What stayed off 1 per state
/// (field.toml, 20 runs; the ignored harness `tests/field_state_consistency.rs`): roll φ and
/// p at 0.68–0.75 of their σ on every window (the states do not move them in the transit),
/// θ 1.16–1.20 and ψ 1.04–1.17 in the hold; the 12-D NEES mean is 8.7–9.6 in the transit
/// (20–80 s) and 12.5–12.7 in the hold. Roll's was the covariance transition's order, not the
/// mismatch (`nav::tight` module docs): with Φ to the Heun step's second order φ is at
/// 0.87–0.95 and p at 0.85–0.90, the 12-D NEES mean 9.35–10.12 in the transit and
/// 12.80–13.27 in the hold (θ and ψ as before).
/// Measured beside it and not kept: the lag term of the root-sum-square of the terms (thrust,
/// damping, the masses' together) instead of their sum, the factors independent: 12-D NEES
/// 42 % and 40 % (means 9.91, 9.82).
pub fn mismatch_sigma(scenario: &Scenario) -> [f64; 4] {
    if !mismatch_estimated(scenario) {
        return [0.0; 4];
    }
    scenario.disturbance.mismatch.deviations().map(f64::abs)
}

/// The full-thrust bound on the model mismatch's acceleration error per axis of ν (m/s²,
/// rad/s²): δ·(|M⁻¹| |T| F_max)_i with δ = |1 − thrust| + |1 − damping| + max(|1 − mass|,
/// |1 − added_mass|) (see [`body_process_noise`]).
fn full_thrust_mismatch(scenario: &Scenario, vehicle: &crate::vehicle::Vehicle) -> [f64; 6] {
    let m = &scenario.disturbance.mismatch;
    let th = &vehicle.thrusters;
    let delta = (1.0 - m.thrust).abs()
        + (1.0 - m.damping).abs()
        + (1.0 - m.mass).abs().max((1.0 - m.added_mass).abs());
    let reach = vehicle.mass_inverse.abs()
        * (th.unit.abs() * nalgebra::Vector6::from_element(th.max_force.abs()));
    std::array::from_fn(|i| delta * reach[i])
}

/// The white process-noise PSD on the body velocity (u, v, w; m²/s³) and rates (p, q, r;
/// rad²/s³) that `scenario`'s truth implies for the filter's model (eq. 6 with the model's
/// parameters), per axis, each the sum of:
///
/// - **thrust noise** (`[disturbance.thrust]`): each thruster's force error e_i,
///   σ_i² = (σ_f F_max)² + σ_N² (F_max the full-code force: the largest it gets), held over a
///   control period 1/f_c, is a white force of PSD Σ/f_c on the thrusters, so on ν̇ the
///   diagonal of M⁻¹TΣTᵀM⁻ᵀ/f_c (M the model's mass matrix with added mass, eqs. 12–15, T
///   the unit-force allocation of eq. 8) — the same term the truth's PCRLB carries;
/// - **gusts** (`[disturbance.gust]`, Gauss–Markov σ, τ): the vehicle follows the water
///   within its damping time (shorter than τ), so ν̇ carries the gust's driving noise, PSD
///   2σ²/τ. The horizontal gust is a current at the vehicle, which the filter's current
///   states (north, east) carry when they are on (`current_sigma` > 0); the vertical gust
///   is the vertical-current state's ([`vertical_current_estimated`]: whenever there is one),
///   so no gust enters w. Before that state it entered w as white noise, which it is not:
///   through the third column of ∂ν̇/∂c (`Vehicle::dynamics_jacobian`) a vertical water
///   velocity moves w, u and q in proportion to the speed, so no white q on w fitted both
///   the dive and the hold (paper-disturbed.toml, 20 runs, after 20 s: z RMSE ÷ PCRLB 1.44
///   with the white term, 1.37 with the state; the figures in the `nav::tight` module docs);
/// - **model mismatch** (`[disturbance.mismatch]`): factors on mass, added mass, damping and
///   thrust make the model's ν̇ wrong by up to a = δ·(|M⁻¹| |T| F_max)_i on axis i (the
///   largest force or moment the thrusters can put on the axis, through the model's inverse
///   mass; δ = |1 − thrust| + |1 − damping| + max(|1 − mass|, |1 − added_mass|): at full
///   thrust the forces and the drag they balance are off by those fractions, and the
///   acceleration by the mass's), a slowly varying error the filter must track:
///   [`lag_covering_psd`] of a against the axis's velocity measurements (DVL and IMU
///   velocity for u, v, w; the gyro for q, r). On u, v, w and on pitch and yaw, the axes the
///   controller steers (X, Y, Z, M, N); not on roll, which no thruster steers (every roll
///   moment is −0.03 m × a sway force, Table 4) and the restoring moment holds: there the
///   bound would be 5.9·10⁻⁴ rad²/s³ on field.toml against a measured mean roll-acceleration
///   error of 1.6·10⁻³ rad/s² (lag PSD 1.5·10⁻⁶), and the rate NIS falls to 73 % inside.
///   Measured on the sinusoid survey.toml (5 runs, f4cdd85: before its currents' variation
///   became a random process), where the turns and depth changes work pitch: with the
///   rate floor alone on q the 12-D NEES is inside on 32 % of the steps, with the pitch
///   term (9.9·10⁻⁵) 84 %;
/// - **the floors** [`Q_MODEL_FLOOR`], [`Q_RATE_FLOOR`]: the filter's own model error from
///   the true state. The EKF's own error while the current at the vehicle is estimated, the
///   drag's linearisation about an uncertain relative velocity ν_r = ν − ν_c (eqs. 18–22 are
///   quadratic in ν_r), is no constant: the default mode statistically linearises x|x| under
///   its σ of ν_r and adds the remainder per step (`nav::process_noise::drag_remainder_psd`,
///   on top of these values too). It replaced a measured lower bound of 10⁻⁶ on u, v, w
///   while the current was estimated (`Q_ESTIMATED_CURRENT_FLOOR`, the best decade of a sweep
///   on paper.toml with a current at the vehicle, noiseless vehicle, 20 runs: position NEES
///   inside on 28 % of the steps at 10⁻¹³, 95 % at 10⁻⁶). Field, 60 runs (`RUNS=60 cargo test
///   --release -p auvnav-model --test field_state_consistency -- --ignored --nocapture
///   per_state_error_over_sigma`), 12-D NEES mean 20–40/40–60/60–80/80–150/150– s: with the
///   bound 10.33/10.27/10.17/10.61/9.56 (u 0.77, w 0.82, r 0.73 of their σ after 150 s);
///   derived 10.40/10.38/10.43/11.64/11.31 (u 0.90, w 1.00, r 0.73), both on 73564ae. With
///   the transit's changes of 88d7aac..a40c602 (the factors' Heun carry, the current state's
///   τ matched to the gust's PSD): bound 11.15/11.19/11.15/11.22/9.91, derived (main 61809b1)
///   11.57/11.77/11.94/13.56/12.04 (80–150 s above 12: θ 1.13, u 1.07).
///
/// One departure from the sum, measured, that applies only without the vertical-current state
/// (a scenario without a vertical gust): when the DVL does not report w, heave gets at least
/// the surge's q. It was there for the vertical gust: with the state, on paper-disturbed.toml
/// (20 runs, after 20 s; the derived heave q 2.2·10⁻⁴ m²/s³ against the surge's 1.05·10⁻³;
/// `VARIANT=rule` of the ignored harness `variants` in `tests/vertical_current.rs`) the rule
/// costs z RMSE ÷ PCRLB 1.37 → 1.43, θ RMSE 2.8 → 3.1 mrad, w 6.8 → 10.2 mm/s (position NEES
/// 96 % either way, 12-D NEES 1 % and 6 % inside, both below), so with the state it goes. The
/// text below is the measurement that introduced it, before the state. With the derived heave q (1.3·10⁻⁴ m²/s³ on paper-disturbed.toml, whose
/// DVL does not report w) the 12-D NEES is inside on 6 % of the steps (20 runs) against 61 %
/// with the surge's; the heave model error in a dive (the Coriolis and added-mass coupling of
/// eq. 6 at cruise, which the full-thrust bound does not see) is larger than the bound, and
/// only the IMU's velocity (σ 0.05 m/s) sees it. With a DVL that reports w the derived value
/// is kept: on field.toml (200 runs, after 20 s) the surge's 1.06·10⁻³ against the derived
/// 1.66·10⁻⁴ made w's error 0.72 of its σ (conservative) and 7.2 mm RMS against 4.5 mm, the
/// DVL NIS inside on 55 % of the steps against 74 %, the position NEES 93.5 % against 96.7 %,
/// the RMSE x/y/z 0.1279/0.1882/0.00515 m against 0.1294/0.1850/0.00512 m; survey.toml
/// (the sinusoid survey of cdd5a75, 5 runs) is indifferent (0.1224/0.2491/0.0056 against
/// 0.1225/0.2492/0.0057 m).
///
/// Why the rate Q matters for the rate NIS: the gyro (σ 0.005 rad/s at 50 Hz) sees the rates
/// directly, so with q_rate = 10⁻³ the prediction adds q·dt = 2·10⁻⁵ rad²/s² per step,
/// as much as R = 2.6·10⁻⁵; the steady-state P⁻ is 3.5·10⁻⁵ and S = 6.1·10⁻⁵, while the
/// innovations' real variance is R plus the small filtered error, 3.5·10⁻⁵: NIS 0.57 per
/// degree of freedom, 1.71 for 3 (measured: 1.707, 85 % of steps below the bounds).
pub fn body_process_noise(scenario: &Scenario) -> ([f64; 3], [f64; 3]) {
    let d = &scenario.disturbance;
    let vehicle = crate::vehicle::Vehicle::new(scenario.vehicle.clone());
    let th = &vehicle.thrusters;
    let minv = vehicle.mass_inverse;
    let f_max = th.max_force.abs();
    let f_c = scenario.control_rate.max(1e-9);
    let sigma2 = (d.thrust.sigma_fraction * f_max).powi(2) + d.thrust.sigma_newton.powi(2);
    let mt = minv * th.unit;
    let q_thrust = (mt * mt.transpose()).diagonal() * (sigma2 / f_c);
    let a = full_thrust_mismatch(scenario, &vehicle);
    let s = &scenario.sensors;
    let r = velocity_measurement_psd(scenario);
    let (r_lin, r_rot) = ([r[0], r[1], r[2]], r[4]);
    let gusts = white_gust_psd(scenario);
    let vertical_state = vertical_current_estimated(scenario);
    let mut q1 = [0.0; 3];
    let mut q2 = [0.0; 3];
    for i in 0..3 {
        q1[i] = q_thrust[i] + gusts[i] + lag_covering_psd(a[i], r_lin[i]) + Q_MODEL_FLOOR;
        q2[i] = q_thrust[3 + i] + Q_RATE_FLOOR;
    }
    // pitch and yaw: the controller's moments M, N (roll is not steered)
    for i in 1..3 {
        q2[i] += lag_covering_psd(a[3 + i], r_rot);
    }
    if !s.dvl.heave && !vertical_state {
        q1[2] = q1[2].max(q1[0]);
    }
    (q1, q2)
}

/// The constant parts of the process noise from the commanded thrust (`nav::process_noise`,
/// which documents the per-step model) that `scenario` implies:
///
/// - the truth's thrust-noise σ_f, σ_N and control rate (`[disturbance.thrust]`,
///   `control_rate`): at full thrust on every thruster the per-step thrust term is
///   [`body_process_noise`]'s, at zero command the σ_N part alone;
/// - bounds on what each factor of `[disturbance.mismatch]` changes in the model's eq. (6):
///   |1 − thrust| on τ, |1 − damping| on D(ν)ν, and on the diagonal masses, their differences
///   (eq. 16's coefficients for a diagonal M) and eq. (17)'s constant factors the sum of the
///   changes that the mass factor alone and the added-mass factor alone make
///   (as `sim::truth_params` applies them: the triangle bound, whatever the factors' signs). Checked
///   along the field mission with the gust and the thrust noise off: the bound is above the
///   true acceleration error of the model (truth's RK4 against the filter's Heun step from
///   the true state) on every step and axis, and its RMS within 1.0–2.0× of the error's
///   (surge 3.25·10⁻² against 3.15·10⁻² m/s² in the transit; test
///   `the_mismatch_bound_covers_the_model_error`);
/// - the lag term's measurement: ∛(4 r) per axis, r the PSD of the axis's velocity
///   measurements ([`velocity_measurement_psd`]), so that the per-step term is
///   q = 2^{2/3} a^{4/3} r^{1/3}, the smallest q for which the filter is *consistent* with the
///   lag of a slowly varying input a (its mean-square error equals its variance P): with the
///   steady-state gain ω = √(q/r) the error obeys ė = −ω e + a − ω v (v the measurement noise),
///   so its mean is the lag a/ω and its variance ω r/2 = P/2; a²/ω² + P/2 = P ⇔
///   q = 2^{2/3} a^{4/3} r^{1/3}, 1.59 × [`lag_covering_psd`] (whose lag of 1σ leaves a
///   mean-square error of 1.5 P: enough while a was the full-thrust bound, overconfident at
///   the commanded a: field.toml, 40 runs of 150 s, 12-D NEES mean 15.3 of 12, 57 % of the
///   steps above, against 11.6 and 15 % with the factor). That derivation takes the axis as
///   undamped (a random-walk velocity); the filter applies it with the axis's own damping
///   λ = −∂ν̇_i/∂ν_i of the step's F, the root of q³/r + λ²q² = 4a⁴
///   (`nav::process_noise::damped_lag_psd`, derived there), equal to the form above at
///   λ = 0 and below it wherever the drag or the stabilisers damp the axis — at speed. Why:
///   in the transit the undamped form put 9.6·10⁻⁷ rad²/s³ on q against the truth's
///   3.4–6.7·10⁻⁸ once the factors are known (`rate_noise_budget` in
///   `tests/field_state_consistency.rs`, 20–80 s), and a truth without the gust showed it
///   (q at 0.37–0.50 of its σ, w 0.40–0.56, u 0.58–0.69; `TRUTH=no-gust TUNE=truth` in that
///   harness).;
/// - with the mismatch factors as filter states ([`mismatch_estimated`]), the fraction of the
///   factor terms the lag term keeps (`mismatch_residual`): none. Their mean is taken to all
///   orders in the factors (`nav::mismatch::MismatchColumns::all_orders`) and carried
///   through the Heun step (`nav::mismatch::heun_increment`), which leaves at the truth's
///   factors at most a tenth of the first-order remainder |ΔM_ii|/M_ii × a_i that the lag
///   term covered before, and a mean 1 % of it (test `the_mismatch_bound_covers_the_model_error`);
///   the factors' own error is in P through their columns. Measured (field.toml, 60 runs,
///   after 20 s, with the carry; `RESIDUAL=` in `per_state_error_over_sigma` of
///   `tests/field_state_consistency.rs`): with the remainder's lag term the transit's (20–80 s)
///   12-D NEES mean was 10.15–10.32 of 12 and θ's error 0.86–0.93 of its σ, without it
///   10.78–10.82 and 0.94–0.99 (q 0.97 → 1.05–1.08); the hold within 0.2. The lag
///   term's PSD in the transit was 1.9·10⁻⁶ m²/s³ on u against the truth's white 1.7·10⁻⁷
///   (`rate_noise_budget`), 4.6·10⁻⁷ rad²/s³ on q against 3.4·10⁻⁸;
/// - the input-independent rest of [`body_process_noise`]: the floors and the gust term, the
///   heave ≥ surge rule (both only without the
///   vertical-current state); and the σ of the water velocity no state carries (the vertical
///   gust without the vertical-current state, the horizontal one when the current is not
///   estimated), whose effect on ν̇ goes through the model's ∂ν̇/∂ν₁ per step.
///
/// Roll gets the lag term only while the mismatch factors are not states: of what the
/// mismatch perturbs on roll (the damping and the restoring moment at the step's roll rate
/// and attitude, the sway thrust's roll moment), not the full-thrust 5.9·10⁻⁴ rad²/s³.
/// Without it, before the factor states, φ's error was 1.78 of its σ in the hold (field.toml
/// seeds 1–8), with it 0.57: the thrust factor's error on the static roll moment of the sway
/// thrust (−0.03 m × Y) offsets φ by (1 − k_T)·K/(BG·W), which only white noise on p could
/// cover. With the factors as states that term is theirs, signed, and the lag term would
/// cover only their first-order remainder (2 % on roll; none since their mean is taken to
/// all orders, `mismatch_residual`), which on a
/// restored axis does not accumulate: roll's restoring (∂ṗ/∂φ = −63 s⁻², ω = 7.9 rad/s) is
/// far faster than the gyro's tracking bandwidth √(q/r) ≈ 0.5 rad/s that the lag PSD's
/// derivation assumes (a random-walk rate tracked by its measurement), so a slow residual
/// torque a leaves a static φ offset a/ω² (≈ 2·10⁻⁶ rad for a = 10⁻⁴ rad/s², the truth's
/// mean residual in the hold, `rate_noise_budget` in `tests/field_state_consistency.rs`)
/// against σ_φ ≈ 1.6·10⁻⁵ rad. Measured with the second-order covariance transition
/// (`nav::process::heun_linearisation`; field.toml, 20 runs, after 20 s, `RUNS=20 cargo test
/// --release -p auvnav-model --test field_state_consistency -- --ignored --nocapture
/// roll_budget`): the lag term kept φ at 0.89–0.95 of its σ and p at 0.86–0.87 (its PSD on
/// p in the hold 2.9·10⁻⁸ of 1.32·10⁻⁷ rad²/s³), without it φ 0.90–1.01 and p 0.88–0.94
/// (the transit, where the term is 5·10⁻¹⁰, unchanged).
///
/// Measured before the vertical-current state: the commanded term alone left the pitch's
/// error outside its σ (θ error ÷ σ after 20 s, pooled over field.toml seeds 1–8, the measure
/// of nav_monte_carlo_attitude, limit 1.2: 1.86 against 1.11 with the constant bound; the
/// vertical gust's pitch moment, which only the state carries, was absorbed into θ through
/// the restoring moment, ∂q̇/∂θ = −0.36 s⁻², with the AHRS bias, τ = 500 s, free to drift),
/// and a floor at the full-thrust lag term on surge and pitch was needed (1.12). With the
/// state: 1.07 without any floor (0.97 with the floors, 1.01 with the constant bound), so
/// there is none.
///
/// Measured (field.toml, 200 runs, after 20 s, with the vertical-current state; `RUNS=200
/// cargo test --release -p auvnav-model --test field_divergence -- --ignored --nocapture
/// field_monte_carlo`; before: the constant full-thrust values, `command_noise.enabled =
/// false`): NIS inside angular rate 58 → 94 % of the steps (mean 2.71 → 2.96 of 3), DVL
/// 73 → 94 % (2.77 → 2.97), the others unchanged (93–95 %); position NEES 99 → 99 %; 12-D NEES
/// 0 → 1 % (mean 7.86 → 9.74 of 12: still below, from roll, φ and p at 0.5–0.65 of their σ
/// with the roll lag term, and q, u, w at 0.7–0.9; seeds 1–8); RMSE ÷ PCRLB 1.01/1.03/1.17 → 1.01/1.03/1.09; 0 divergent; θ, ψ
/// error ÷ σ (seeds 1–8) 1.01/1.11 → 1.07/1.09.
pub fn command_noise(scenario: &Scenario) -> CommandNoise {
    use crate::vehicle::{restoring, Vehicle, VehicleParams};
    let d = &scenario.disturbance;
    let m = &d.mismatch;
    let params = &scenario.vehicle;
    let model = Vehicle::new(params.clone());
    let diag = |v: &Vehicle| -> [f64; 6] { std::array::from_fn(|i| v.mass_matrix[(i, i)]) };
    let net = |p: &VehicleParams| {
        let (a, b, c, e) = restoring::net(
            p.weight(),
            p.buoyancy_n(),
            &nalgebra::Vector3::from(p.r_g),
            &nalgebra::Vector3::from(p.r_b),
        );
        [a, b, c, e]
    };
    let m0 = diag(&model);
    let (c0, g0) = (crate::vehicle::mass_differences(&m0), net(params));
    let mut mass_error = [0.0; 6];
    let mut coriolis_error = [0.0; 6];
    let mut restoring_error = [0.0; 4];
    // each factor alone as the truth's vehicle applies it (`sim::truth_params`, a layer above
    // this one; a test checks the two agree): the mass factor on m (rigid body, X_u̇ and a
    // buoyancy that follows the weight), the added-mass factor on ρ, which only the added
    // masses read of what is used here (truth_params divides the drag coefficients by it)
    let mut with_mass = params.clone();
    with_mass.mass *= m.mass;
    let mut with_added_mass = params.clone();
    with_added_mass.rho *= m.added_mass;
    for p in [with_mass, with_added_mass] {
        let mi = diag(&Vehicle::new(p.clone()));
        let ci = crate::vehicle::mass_differences(&mi);
        let gi = net(&p);
        for k in 0..6 {
            mass_error[k] += (mi[k] - m0[k]).abs();
            coriolis_error[k] += (ci[k] - c0[k]).abs();
        }
        for k in 0..4 {
            restoring_error[k] += (gi[k] - g0[k]).abs();
        }
    }
    let s = &scenario.sensors;
    let r = velocity_measurement_psd(scenario);
    // the consistent lag PSD 2^{2/3} a^{4/3} r^{1/3} = a·∛a·∛(4r) (see the doc)
    let mut lag_measurement_cbrt = r.map(|r| {
        if r > 0.0 && r.is_finite() {
            (4.0 * r).cbrt()
        } else {
            0.0
        }
    });
    // roll: no lag term while the factors are states (restored far faster than the gyro
    // tracks it, see the doc)
    if mismatch_estimated(scenario) {
        lag_measurement_cbrt[3] = 0.0;
    }

    let g = &d.gust;
    // the vertical gust is the vertical-current state's when there is one (as in
    // body_process_noise): no white term, nothing through ∂ν̇/∂w, no heave ≥ surge rule
    let [horizontal, _, vertical] = white_gust_psd(scenario);
    let vertical_state = vertical_current_estimated(scenario);
    CommandNoise {
        enabled: true,
        thrust_sigma_fraction: d.thrust.sigma_fraction,
        thrust_sigma_newton: d.thrust.sigma_newton,
        control_rate: scenario.control_rate.max(1e-9),
        thrust_error: (1.0 - m.thrust).abs(),
        damping_error: (1.0 - m.damping).abs(),
        mass_error,
        coriolis_error,
        restoring_error,
        lag_measurement_cbrt,
        base: [
            Q_MODEL_FLOOR + horizontal,
            Q_MODEL_FLOOR + horizontal,
            Q_MODEL_FLOOR + vertical,
            Q_RATE_FLOOR,
            Q_RATE_FLOOR,
            Q_RATE_FLOOR,
        ],
        // no lower bound: the drag's linearisation remainder that the estimated current's
        // bound (10⁻⁶ on u, v, w) stood for is derived per step (nav::process_noise::
        // drag_remainder_psd)
        lower: [0.0; 6],
        heave_at_least_surge: !s.dvl.heave && !vertical_state,
        water_sigma: [
            if horizontal > 0.0 {
                g.sigma_horizontal
            } else {
                0.0
            },
            if horizontal > 0.0 {
                g.sigma_horizontal
            } else {
                0.0
            },
            if vertical > 0.0 {
                g.sigma_vertical
            } else {
                0.0
            },
        ],
        // the factors as states (mismatch_estimated): their mean, to all orders and carried
        // through the Heun step, leaves the lag term none of the mismatch (see the doc)
        mismatch_residual: mismatch_estimated(scenario).then_some([0.0; 6]),
    }
}

impl NavConfig {
    /// The same tuning for `scenario` in both designs, `[default (tight), paper]`: what the
    /// demo's Monte Carlo and the accuracy tests compare.
    pub fn both_modes(scenario: &Scenario) -> [Self; 2] {
        let tuned = Self::tuned_for(scenario);
        [
            Self {
                mode: FilterMode::Tight,
                ..tuned.clone()
            },
            Self {
                mode: FilterMode::Paper,
                ..tuned
            },
        ]
    }

    /// The default-mode tuning for `scenario`: the filter's sensor noise models copied from
    /// the scenario's sensor models, the rest from the scenario's `[filter]` section.
    /// Every noise and bias model of the filter is overwritten from `[sensors]` and
    /// `[[buoys]]` (the gyro's bias model included: it is a state), the process noise on the
    /// body velocity and rates is derived (`body_process_noise`), on the position and the
    /// attitude it is the measured floor (their kinematics, eqs. 1–2, are exact); the other
    /// keys (mode, gate, …) keep the `[filter]` values.
    pub fn tuned_for(scenario: &Scenario) -> Self {
        let s = &scenario.sensors;
        let mut c = scenario.filter.clone();
        c.buoys = scenario.buoys.len().clamp(1, MAX_BUOYS);
        c.sigma_imu_velocity = s.imu_velocity.sigma;
        c.imu_bias_sigma = s.imu_velocity.bias_sigma;
        c.imu_bias_tau = s.imu_velocity.bias_tau;
        c.sigma_attitude = s.attitude.sigma;
        c.attitude_bias_sigma = s.attitude.bias_sigma;
        c.attitude_bias_tau = s.attitude.bias_tau;
        c.sigma_rate = s.angular_rate.sigma;
        // the gyro bias: three default-mode states, Gauss–Markov with the gyro's σ and τ
        c.rate_bias_sigma = s.angular_rate.bias_sigma;
        c.rate_bias_tau = s.angular_rate.bias_tau;
        c.sigma_dvl = s.dvl.sigma;
        c.sigma_depth = s.depth.sigma;
        c.sigma_range = s.range.sigma;
        c.range_bias_sigma = s.range.bias_sigma;
        c.range_bias_tau = s.range.bias_tau;
        c.range_scale_sigma = s.range.sound_speed_sigma;
        c.range_scale_tau = s.range.sound_speed_tau;
        c.sigma_buoy_position = scenario
            .buoys
            .iter()
            .map(|b| b.fix_sigma)
            .fold(0.0, f64::max);
        // the buoy model: the scenario's random walk; the surface current's variation
        // 1 + A·sin(2πt/T) as a Gauss–Markov process with τ = T/2π (the correlation time of
        // a sinusoid's phase), σ at least the variation's amplitude
        c.buoy_walk_sigma = scenario
            .buoys
            .iter()
            .map(|b| b.walk_sigma)
            .fold(0.0, f64::max);
        let cur = &scenario.current;
        let sinusoid = cur.variation_amplitude > 0.0 && cur.variation_period > 0.0;
        if sinusoid {
            let surface = nalgebra::Vector3::from(cur.surface).norm();
            c.surface_current_tau = c
                .surface_current_tau
                .min(cur.variation_period / std::f64::consts::TAU);
            c.surface_current_sigma = c
                .surface_current_sigma
                .max(surface * cur.variation_amplitude);
        }
        // a surface current without variation is a constant the filter does not know: a
        // Gauss–Markov state that never decays (τ as the bias taus' "none"), its prior σ the
        // `[filter]` value. Measured on paper.toml (20 runs, after 20 s, floors derived): τ =
        // 3 600 s (driving noise 2σ²/τ = 5·10⁻⁵ m²/s³ on the buoys' drift) left the buoy-fix
        // NIS at 1.82 of 2 (90 % of the steps inside), the constant 1.99 (95 %)
        if !sinusoid {
            c.surface_current_tau = 1e9;
        }
        // a Gauss–Markov variation c̄ + δ (`[current] variation = "gauss-markov"`, σ_δ, τ_δ):
        // the surface current as a random walk of δ's low-frequency PSD 2σ_δ²/τ_δ (its prior
        // σ the `[filter]` value: c̄ is unknown), i.e. the state's Gauss–Markov τ =
        // σ_prior²·τ_δ/σ_δ² (2σ_prior²/τ = 2σ_δ²/τ_δ); no new states. Not the GM (σ_δ, τ_δ)
        // itself: that would be a prior of σ_δ on c̄ (the filter would be told the mean)
        let sigma_s = cur.gauss_markov_sigma(&nalgebra::Vector3::from(cur.surface));
        if sigma_s > 0.0 {
            c.surface_current_tau =
                (c.surface_current_sigma.powi(2) * cur.variation_tau / sigma_s.powi(2)).min(1e9);
        }
        // still water at the vehicle (no `current.at_vehicle`, no horizontal gust): the
        // current states are pinned at zero (current_sigma = 0), as the scenario says. Their
        // prior (0.3 m/s) and driving noise (10⁻⁴ m²/s³ through ν_r) cost paper.toml x/y/z
        // 0.0020/0.0035/0.0008 → 0.0093/0.0083/0.0087 m with the measured floors (20 runs,
        // after 20 s; position NEES inside 98 % → 25 %, 75 % above: the floors cover the
        // model's error from the true state, not the EKF's linearisation of the drag about
        // an uncertain relative velocity)
        if !current_estimated(scenario) {
            c.current_sigma = 0.0;
        }
        // the current at the vehicle (states north, east, unless pinned at zero by
        // current_sigma = 0) carries the horizontal gust: its driving noise 2σ²/τ is the
        // gust's 2σ_h²/τ_h (and a Gauss–Markov variation of the current: 2σ_h²/τ_h +
        // 2σ_δ²/τ_δ). Its prior σ is the `[filter]` value (a prior as large as a strong
        // current makes the first seconds' estimate swing and trip the monitor), raised if
        // the `[filter]` τ needs more, and τ = σ²/(σ_h²/τ_h + σ_δ²/τ_δ) (the `[filter]` τ
        // when σ was raised): a state whose driving noise equals the water's, as the surface
        // current's Gauss–Markov variation is modelled above. Why: σ = 0.3 m/s at the
        // `[filter]` τ = 1 800 s drove it with 1.0·10⁻⁴ m²/s³ against field.toml's gust's
        // 6·10⁻⁵, and through ν_r the current's excess variance made the rates and
        // velocities conservative (field.toml, 60 runs, after 20 s, `CUR_TAU=` in
        // `per_state_error_over_sigma` of `tests/field_state_consistency.rs`: in the transit
        // r's error 0.90–0.94 of its σ → 1.00–1.04, the 12-D NEES mean 10.15–10.32 →
        // 10.47–10.64 of 12; the hold's 10.56/9.55 → 10.97/9.90). Still the slow random
        // walk of a current whose mean is unknown (σ 0.3 m/s), not the gust's own
        // Gauss–Markov process
        if c.current_sigma > 0.0 {
            let g = &scenario.disturbance.gust;
            let mut psd_half = 0.0;
            if g.sigma_horizontal > 0.0 && g.tau_horizontal > 0.0 {
                psd_half += g.sigma_horizontal.powi(2) / g.tau_horizontal;
            }
            let sigma_v = cur.gauss_markov_sigma(&cur.at_vehicle());
            if sigma_v > 0.0 {
                psd_half += sigma_v.powi(2) / cur.variation_tau;
            }
            if psd_half > 0.0 {
                c.current_sigma = c.current_sigma.max((psd_half * c.current_tau).sqrt());
                c.current_tau = c.current_sigma.powi(2) / psd_half;
            }
        }
        // the vertical water velocity at the vehicle: the scenario's vertical gust, modelled
        // by the filter's vertical-current state with the gust's σ and τ; off without one
        // (`vertical_current_estimated`)
        let g = &scenario.disturbance.gust;
        if vertical_current_estimated(scenario) {
            c.vertical_current_sigma = g.sigma_vertical;
            c.vertical_current_tau = g.tau_vertical;
        } else {
            c.vertical_current_sigma = 0.0;
        }
        // the stabilizers' linearisation remainder follows u_r, which in a hold is the
        // horizontal gust: its correlation time is the gust's (`tight::filter_fin_remainder`)
        c.fin_remainder_tau = if g.sigma_horizontal > 0.0 && g.tau_horizontal > 0.0 {
            g.tau_horizontal
        } else {
            0.0
        };
        // the position kinematics η̇₁ = R(η₂)ν₁ (eq. 1) are exact: the measured floor
        c.q_position = Q_POSITION_FLOOR;
        // the attitude kinematics η̇₂ = T(η₂)ν₂ (eq. 2) are exact, and with the gyro bias a
        // state (`nav::tight`, rate_bias_sigma / rate_bias_tau above) the rate estimate is
        // unbiased: the measured floor. While the bias was not a state its variance went into
        // the rate R, the rate estimate carried the fraction f of it that it follows
        // (f = 1 − a/√(a² + q/r), a the axis's rotational damping over inertia), and the
        // attitude integrated it: q_attitude was then the lag-covering PSD of f·σ_g against
        // the AHRS (2.8·10⁻⁵ rad²/s on field.toml). Measured on field.toml (20 runs cut to
        // 120 s, after 20 s; test field_consistency) with the bias states: that PSD left the
        // rate NIS inside on 87 % of the steps and the 12-D NEES on 1.6 %, the floor 92 % and
        // 12 %; without the states (and that PSD) 84 % and 1.9 %. At 200 runs (300 s, after
        // 20 s; field_monte_carlo_default_mode): rate NIS 22 % inside with that PSD, 58 % with
        // the floor (8 % without the states); θ/ψ RMSE 2.8/4.2 mrad against 2.3/3.8 mrad;
        // position NEES 97 % and 98 %; RMSE ÷ PCRLB 1.03/1.17/1.18 and 1.04/1.17/1.17
        c.q_attitude = Q_MODEL_FLOOR;
        let (q_nu1, q_nu2) = body_process_noise(scenario);
        let top1 = q_nu1.iter().copied().fold(0.0, f64::max);
        let top2 = q_nu2.iter().copied().fold(0.0, f64::max);
        c.q_velocity = top1;
        c.q_velocity_axes = q_nu1.map(|q| q / top1);
        c.q_rate = top2;
        c.q_rate_axes = q_nu2.map(|q| q / top2);
        // per prediction step from the commanded thrust (the constants above stay the noise
        // of a filter without thruster codes)
        c.command_noise = command_noise(scenario);
        // the model mismatch's factors as random-constant states with prior σ |1 − factor|
        // (nav::mismatch; the magnitude of the model's uncertainty, not the truth's signed
        // value); command_noise's lag term then covers only their first-order remainder
        c.mismatch_sigma = mismatch_sigma(scenario);
        // a noise-free channel (σ = 0) would make R singular: keep a tiny floor
        for v in [
            &mut c.sigma_imu_velocity,
            &mut c.sigma_attitude,
            &mut c.sigma_rate,
            &mut c.sigma_dvl,
            &mut c.sigma_depth,
            &mut c.sigma_range,
        ] {
            if !(*v > 1e-6) {
                *v = 1e-6;
            }
        }
        for t in [
            &mut c.imu_bias_tau,
            &mut c.attitude_bias_tau,
            &mut c.rate_bias_tau,
            &mut c.range_bias_tau,
            &mut c.range_scale_tau,
        ] {
            if !(*t > 0.0 && t.is_finite()) {
                *t = 1e9;
            }
        }
        c
    }
}

#[cfg(test)]
mod q_tests {
    use super::*;

    #[test]
    fn process_noise_follows_the_disturbance_model_above_the_floor() {
        let mut s = Scenario::paper();
        let c = NavConfig::tuned_for(&s);
        assert_eq!(
            c.body_process_noise(),
            ([Q_MODEL_FLOOR; 3], [Q_RATE_FLOOR; 3])
        );
        assert_eq!(
            c.vertical_current_sigma, 0.0,
            "no vertical gust: the state is off"
        );
        // a vertical gust is the vertical-current state's (its σ and τ), not w's white noise
        s.disturbance.gust.sigma_vertical = 0.1;
        s.disturbance.gust.tau_vertical = 10.0;
        assert!(vertical_current_estimated(&s));
        let c = NavConfig::tuned_for(&s);
        assert_eq!(
            (c.vertical_current_sigma, c.vertical_current_tau),
            (0.1, 10.0)
        );
        let (v, _) = body_process_noise(&s);
        assert_eq!(v, [Q_MODEL_FLOOR; 3]);
        // a horizontal gust is carried by the current states (u, v keep the floor: the
        // drag's remainder is the filter's per step); without them it enters u, v
        s.disturbance.gust.sigma_horizontal = 0.3;
        s.disturbance.gust.tau_horizontal = 20.0;
        assert!(current_estimated(&s));
        assert_eq!(body_process_noise(&s).0[0], Q_MODEL_FLOOR);
        s.filter.current_sigma = 0.0;
        let (v, _) = body_process_noise(&s);
        assert!(
            (v[0] - Q_MODEL_FLOOR - 2.0 * 0.09 / 20.0).abs() < 1e-15,
            "{v:?}"
        );
        // thrust noise raises every axis it reaches, the rates included
        s.disturbance.thrust.sigma_newton = 5.0;
        let (v2, w2) = body_process_noise(&s);
        assert!(
            v2[0] > v[0] && w2.iter().any(|q| *q > Q_RATE_FLOOR),
            "{v2:?} {w2:?}"
        );
        // a mismatch adds the lag-covering term on u, v, w, pitch and yaw, not on roll
        let mut m = Scenario::paper();
        m.disturbance.mismatch.damping = 1.15;
        let (v3, w3) = body_process_noise(&m);
        assert!(v3.iter().all(|q| *q > 2.0 * Q_MODEL_FLOOR), "{v3:?}");
        assert_eq!(w3[0], Q_RATE_FLOOR);
        assert!(
            w3[1] > 2.0 * Q_RATE_FLOOR && w3[2] > 2.0 * Q_RATE_FLOOR,
            "{w3:?}"
        );
        // the tuned config reproduces the per-axis values
        let c = NavConfig::tuned_for(&m);
        let (a, b) = c.body_process_noise();
        for i in 0..3 {
            assert!((a[i] - v3[i]).abs() <= 1e-15 * v3[i].abs().max(1.0));
            assert!((b[i] - w3[i]).abs() <= 1e-15 * w3[i].abs().max(1.0));
        }
        // the buoy model comes from the buoys
        s.buoys[0].walk_sigma = 0.04;
        assert_eq!(NavConfig::tuned_for(&s).buoy_walk_sigma, 0.04);
    }

    /// The gyro's bias model reaches the filter's bias states, and the attitude gets the
    /// floor: its kinematics (eq. 2) are exact once the rate estimate is unbiased.
    #[test]
    fn the_gyro_bias_is_a_state_and_the_attitude_gets_the_floor() {
        let mut s = Scenario::field();
        s.sensors.angular_rate.bias_sigma = 2e-3;
        s.sensors.angular_rate.bias_tau = 300.0;
        let c = NavConfig::tuned_for(&s);
        assert_eq!((c.rate_bias_sigma, c.rate_bias_tau), (2e-3, 300.0));
        assert_eq!(c.q_attitude, Q_MODEL_FLOOR);
        // a gyro without a bias model: τ = 0 is "none", as the other biases' τ
        s.sensors.angular_rate.bias_sigma = 0.0;
        s.sensors.angular_rate.bias_tau = 0.0;
        let c = NavConfig::tuned_for(&s);
        assert!(c.validate().is_ok());
        assert_eq!(c.rate_bias_tau, 1e9);
        let p = crate::nav::tight::initial_covariance(&c);
        let g = crate::nav::tight::GYRO_BIAS;
        assert_eq!(p[(g, g)], 1e-12);
    }

    #[test]
    fn tuned_for_reads_the_currents_from_the_scenario() {
        // paper.toml: still water at the vehicle, a constant surface current
        let p = NavConfig::tuned_for(&Scenario::paper());
        assert_eq!(p.current_sigma, 0.0);
        assert_eq!(p.surface_current_tau, 1e9);
        assert_eq!(p.q_position, Q_POSITION_FLOOR);
        // field.toml: a horizontal gust, carried by the current states
        let f = NavConfig::tuned_for(&Scenario::field());
        assert!(f.current_sigma > 0.0);
        // survey.toml: a current at the vehicle, both currents varying randomly: the surface
        // current a random walk of δ's PSD 2σ_δ²/τ_δ from the `[filter]` prior σ
        let sv = Scenario::survey();
        let s = NavConfig::tuned_for(&sv);
        assert!(s.current_sigma > 0.0 && s.surface_current_tau < 1e9);
        assert_eq!(s.surface_current_sigma, sv.filter.surface_current_sigma);
        let sigma_d = sv
            .current
            .gauss_markov_sigma(&nalgebra::Vector3::from(sv.current.surface));
        let psd = 2.0 * s.surface_current_sigma.powi(2) / s.surface_current_tau;
        let want = 2.0 * sigma_d.powi(2) / sv.current.variation_tau;
        assert!((psd / want - 1.0).abs() < 1e-12, "{psd} vs {want}");
        // an estimated current puts no lower bound on u, v, w (the drag's linearisation
        // remainder is derived per step in the filter, nav::process_noise::drag_remainder_psd)
        let mut p = Scenario::paper();
        p.current.at_vehicle = Some([0.1, 0.05, 0.0]);
        assert!(current_estimated(&p));
        assert_eq!(body_process_noise(&p).0, [Q_MODEL_FLOOR; 3]);
        assert_eq!(command_noise(&p).lower, [0.0; 6]);
    }

    /// The process noise from the commanded thrust (field.toml): before any thruster codes
    /// the constant (full-thrust) bound; at zero command from rest the floors and the σ_N
    /// part of the thrust noise alone; at full
    /// thrust on every thruster the thrust-noise term is the full-thrust bound's
    /// (body_process_noise's q_thrust); a non-finite state or no vehicle model falls back to
    /// the constant bound.
    #[test]
    fn the_commanded_noise_is_the_sigma_n_floor_at_rest_and_the_bound_at_full_thrust() {
        use crate::nav::process::Process;
        use crate::nav::ProcessKind;
        let s = Scenario::field();
        let cfg = NavConfig::tuned_for(&s);
        let cn = &cfg.command_noise;
        assert!(cn.enabled && cfg.validate().is_ok());
        let vehicle = crate::vehicle::Vehicle::new(s.vehicle.clone());
        let mut process =
            Process::new(vehicle.clone(), ProcessKind::Vehicle, 0.1).with_command_noise(cn);
        let constant = cfg.body_process_noise_nu();
        let x = crate::state::State12::zeros();
        let c = nalgebra::Vector3::zeros();
        let step = |process: &mut Process, x: &crate::state::State12, tau| {
            let f = process.jacobian(x, &tau, &c, 0.02, true);
            let next = process.propagate(x, &tau, &c, 0.02);
            process.body_noise(&cfg, &f, x, &next, &c, 0.02)
        };
        assert_eq!(step(&mut process, &x, nalgebra::Vector6::zeros()), constant);
        // zero command, at rest, level, neutral: every mismatch term is zero
        let tau = process.command(&[0.0; 6]);
        assert_eq!(tau, nalgebra::Vector6::zeros());
        let mt = vehicle.mass_inverse * vehicle.thrusters.unit;
        let f_c = s.control_rate;
        let sn2 = s.disturbance.thrust.sigma_newton.powi(2);
        let q = step(&mut process, &x, tau);
        for i in 0..6 {
            let sigma_n: f64 = (0..6).map(|j| mt[(i, j)].powi(2)).sum::<f64>() * sn2 / f_c;
            let want = (cn.base[i] + sigma_n).max(cn.lower[i]);
            assert!(
                (q[i] - want).abs() <= 1e-12 * want,
                "{i}: {} vs {want}",
                q[i]
            );
            assert!(q[i] <= constant[i], "{i}");
        }
        assert!(
            q[3] < 0.1 * constant[3],
            "roll: {} vs {}",
            q[3],
            constant[3]
        );
        // full thrust on every thruster: the full-thrust bound's thrust-noise term
        let f_max = vehicle.thrusters.max_force.abs();
        let sigma2 = (s.disturbance.thrust.sigma_fraction * f_max).powi(2) + sn2;
        let bound = (mt * mt.transpose()).diagonal() * (sigma2 / f_c);
        let tau = process.command(&[128.0; 6]);
        let thrust = process.noise().thrust_psd();
        for i in 0..6 {
            assert!((thrust[i] - bound[i]).abs() <= 1e-12 * bound[i], "{i}");
        }
        let q = step(&mut process, &x, tau);
        assert!((0..6).all(|i| q[i] >= thrust[i] + cn.base[i]), "{q:?}");
        // a non-finite state: the constant bound, never a NaN
        let mut bad = x;
        bad[10] = f64::NAN;
        let f = process.jacobian(&x, &tau, &c, 0.02, true);
        assert_eq!(process.body_noise(&cfg, &f, &bad, &x, &c, 0.02), constant);
        // no vehicle model: the constant bound
        let mut cv =
            Process::new(vehicle, ProcessKind::ConstantVelocity, 0.1).with_command_noise(cn);
        let _ = cv.command(&[128.0; 6]);
        assert!(!cv.noise().commanded());
        assert_eq!(step(&mut cv, &x, nalgebra::Vector6::zeros()), constant);
        // paper.toml (no disturbance): the floors, as the constant values
        let p = Scenario::paper();
        let cp = NavConfig::tuned_for(&p);
        let mut pp = Process::new(
            crate::vehicle::Vehicle::new(p.vehicle.clone()),
            ProcessKind::Vehicle,
            0.1,
        )
        .with_command_noise(&cp.command_noise);
        let tau = pp.command(&[128.0, 128.0, 128.0, 128.0, 0.0, 0.0]);
        let f = pp.jacobian(&x, &tau, &c, 0.02, true);
        let next = pp.propagate(&x, &tau, &c, 0.02);
        assert_eq!(
            pp.body_noise(&cp, &f, &x, &next, &c, 0.02),
            cp.body_process_noise_nu()
        );
    }

    /// The factors applied one at a time as the truth applies them: `command_noise`'s own
    /// application (a layer below `sim`) gives the masses and restoring factors of
    /// `sim::truth_params`.
    #[test]
    fn command_noise_applies_the_mismatch_as_the_truth_does() {
        use crate::disturbance::ParameterMismatch;
        use crate::vehicle::Vehicle;
        let s = Scenario::field();
        let cn = command_noise(&s);
        let m = &s.disturbance.mismatch;
        let model = Vehicle::new(s.vehicle.clone());
        let mut mass = [0.0; 6];
        for alone in [
            ParameterMismatch {
                mass: m.mass,
                ..Default::default()
            },
            ParameterMismatch {
                added_mass: m.added_mass,
                ..Default::default()
            },
        ] {
            let t = Vehicle::new(crate::sim::truth_params(&s.vehicle, &alone));
            for (k, e) in mass.iter_mut().enumerate() {
                *e += (t.mass_matrix[(k, k)] - model.mass_matrix[(k, k)]).abs();
            }
        }
        assert_eq!(cn.mass_error, mass);
        assert!(
            cn.mass_error.iter().all(|e| *e > 0.0),
            "{:?}",
            cn.mass_error
        );
        // the neutral MMT-300 (buoyancy follows the weight): only the moment factor moves
        assert_eq!(&cn.restoring_error[..3], &[0.0; 3]);
        assert!(cn.restoring_error[3] > 0.0);
    }

    /// The mismatch bound of the per-step model covers the model's true acceleration error:
    /// along field.toml's mission with the gust and the thrust noise off (the mismatch
    /// alone), the filter's Heun step from the true state against the truth's RK4 over the
    /// same 0.02 s, |Δν̇_i| ≤ a_i on every step and axis (measured: the largest error ÷
    /// bound 0.98; over the transit, 20–80 s, the bound's RMS over the error's 1.03 on
    /// surge, 1.09 on heave, 3.1 on pitch). And what the factor states' mean leaves at the
    /// truth's factors (to all orders, carried through the Heun step: what the filter
    /// applies) is below a fifth of the first-order residual bound |ΔM_ii|/M_ii × a_i that the
    /// lag term covered before, on every step (measured 0.095; 4.9 without the carry), and
    /// its mean over the mission below 5 % of that bound's (measured ≤ 1.3 %: −3·10⁻⁷,
    /// −2·10⁻⁶, −3·10⁻⁶ on u, w, q against 1.7, 1.5, 2.3·10⁻⁴; without the carry 1.8, 3.2,
    /// 4.4·10⁻⁵): why `mismatch_residual` is zero (`command_noise`).
    #[test]
    fn the_mismatch_bound_covers_the_model_error() {
        use crate::nav::process::Process;
        use crate::nav::ProcessKind;
        let mut s = Scenario::field();
        s.disturbance.gust = Default::default();
        s.disturbance.thrust = Default::default();
        let cfg = NavConfig::tuned_for(&s);
        // the whole bound (the factors not states) and the residual with them
        let residual = cfg.command_noise.clone();
        assert!(residual.mismatch_residual.is_some());
        let cn = &CommandNoise {
            mismatch_residual: None,
            ..residual.clone()
        };
        let mut process = Process::new(
            crate::vehicle::Vehicle::new(s.vehicle.clone()),
            ProcessKind::Vehicle,
            0.1,
        )
        .with_command_noise(cn);
        let dk = nalgebra::Vector4::from(s.disturbance.mismatch.deviations());
        let mut sim = crate::sim::Simulation::new(&s, 1);
        let h = 0.02;
        let (mut buf, mut k, mut worst) = (Vec::new(), 0u64, 0.0f64);
        let (mut worst_residual, mut e2, mut r2) = (0.0f64, 0.0f64, 0.0f64);
        let (mut e_max, mut sum_err, mut sum_res, mut n) = ([0.0f64; 6], [0.0; 6], [0.0; 6], 0.0);
        let c = nalgebra::Vector3::zeros();
        while !sim.finished() {
            let (x, codes) = {
                let t = sim.truth();
                (t.vehicle, t.codes)
            };
            k += 1;
            buf.clear();
            sim.advance(k as f64 * h, &mut buf);
            let tau = process.command(&codes);
            let f = process.jacobian(&x, &tau, &c, h, true);
            let next = process.propagate(&x, &tau, &c, h);
            let step = crate::nav::process_noise::Step {
                f: &f,
                x: &x,
                next: &next,
                current: &c,
                dt: h,
            };
            let a = process
                .noise()
                .mismatch_acceleration(cn, process.vehicle(), &step);
            let truth = sim.truth().vehicle;
            for i in 0..6 {
                let err = ((truth[6 + i] - next[6 + i]) / h).abs();
                // the Heun step's own error (the floor's, ≤ 10⁻⁶ m/s² here) is not the
                // mismatch's: compared with a margin of that size
                assert!(
                    err <= a[i] + 1e-6,
                    "step {k}, axis {i}: {err:e} > {:e}",
                    a[i]
                );
                if a[i] > 0.0 {
                    worst = worst.max(err / a[i]);
                }
            }
            // the filter's mean with the factors at the truth's values: to all orders
            // (nav::mismatch::MismatchColumns::all_orders) and carried through the Heun
            // step (nav::mismatch::heun_increment); against the first-order residual
            // bound the lag term covered before, |ΔM_ii|/M_ii × a_i
            let j = process.mismatch_columns(&f, &x, &next, &tau, &c, h);
            let (rate, _) = process.mismatch_all_orders(&j, &dk);
            let inc = crate::nav::mismatch::heun_increment(&f, &rate, h);
            let first_order = CommandNoise {
                mismatch_residual: Some(std::array::from_fn(|i| {
                    cn.mass_error[i] / process.vehicle().mass_matrix[(i, i)]
                })),
                ..residual.clone()
            };
            let a_res =
                process
                    .noise()
                    .mismatch_acceleration(&first_order, process.vehicle(), &step);
            for i in 0..6 {
                let err = ((truth[6 + i] - next[6 + i] - inc[6 + i]) / h).abs();
                // the Heun step's own error margin as above
                assert!(
                    err <= 0.2 * a_res[i] + 1e-6,
                    "step {k}, axis {i}: the factors' mean leaves {err:e} > 0.2 × {:e}",
                    a_res[i]
                );
                e_max[i] = e_max[i].max(err);
                sum_err[i] += (truth[6 + i] - next[6 + i] - inc[6 + i]) / h;
                sum_res[i] += a_res[i];
                if a_res[i] > 0.0 {
                    worst_residual = worst_residual.max(err / a_res[i]);
                }
                if i == 0 {
                    e2 += err * err;
                    r2 += ((truth[6] - next[6]) / h).powi(2);
                }
            }
            n += 1.0;
        }
        let e = |v: [f64; 6]| v.map(|x| format!("{x:.1e}")).join(" ");
        println!(
            "largest error / bound: {worst:.3}; with the factors to all orders and carried, \
             largest error / first-order residual bound {worst_residual:.3}, largest error \
             per axis {}, mean {} against the bound's {}, surge RMS error with ÷ without {:.4}",
            e(e_max),
            e(sum_err.map(|v| v / n)),
            e(sum_res.map(|v| v / n)),
            (e2 / r2).sqrt()
        );
        assert!(worst > 0.5, "the bound is not loose by orders: {worst}");
        for i in 0..6 {
            assert!(
                (sum_err[i] / n).abs() <= 0.05 * sum_res[i] / n,
                "axis {i}: mean error {:e} against the first-order residual bound's {:e}",
                sum_err[i] / n,
                sum_res[i] / n
            );
        }
    }

    /// field.toml's filter model at a state moving on every axis, pitched and rolled, with
    /// every thruster commanded, and its mismatch factors' columns over a 0.02 s step (the
    /// model's mean acceleration over the step taken as its ν̇ at the state, an Euler step):
    /// the case the mismatch-column tests check against the truth.
    struct MismatchCase {
        model: crate::vehicle::Vehicle,
        process: crate::nav::process::Process,
        x: crate::state::State12,
        tau: nalgebra::Vector6<f64>,
        c: nalgebra::Vector3<f64>,
        j: nalgebra::SMatrix<f64, 6, 4>,
    }

    impl MismatchCase {
        fn field() -> Self {
            use crate::nav::process::Process;
            use crate::nav::ProcessKind;
            use crate::vehicle::Vehicle;
            let s = Scenario::field();
            let model = Vehicle::new(s.vehicle.clone());
            let mut process = Process::new(model.clone(), ProcessKind::Vehicle, 0.1);
            let x = crate::state::State12::from([
                3.0, -2.0, 10.0, 0.05, -0.12, 0.7, 1.2, 0.15, -0.1, 0.03, -0.04, 0.06,
            ]);
            let tau = process.command(&[90.0, -40.0, 60.0, 100.0, -70.0, 30.0]);
            let c = nalgebra::Vector3::zeros();
            let dt = 0.02;
            let f = process.jacobian(&x, &tau, &c, dt, true);
            let next = x + model.derivative(&x, &tau, &c) * dt;
            let j = process.mismatch_columns(&f, &x, &next, &tau, &c, dt);
            MismatchCase {
                model,
                process,
                x,
                tau,
                c,
                j,
            }
        }
    }

    /// The mismatch factors' columns ∂ν̇/∂k (`nav::mismatch`) are the derivative of the
    /// truth's eq. (6) in each factor as `sim::truth_params` applies it: central differences
    /// of the truth's ν̇ at k = 1 ± h against the closed form, at a state moving on every
    /// axis, pitched and rolled, with every thruster commanded; the model's mean acceleration
    /// over the step taken as its ν̇ at the state (an Euler step), which is what the mass
    /// column multiplies.
    #[test]
    fn the_mismatch_columns_are_the_truths_derivative_in_each_factor() {
        use crate::disturbance::ParameterMismatch;
        use crate::vehicle::Vehicle;
        let s = Scenario::field();
        let MismatchCase { x, tau, c, j, .. } = MismatchCase::field();
        let h = 1e-5;
        for k in 0..4 {
            let at = |v: f64| {
                let mut m = ParameterMismatch::default();
                match k {
                    0 => m.thrust = v,
                    1 => m.damping = v,
                    2 => m.added_mass = v,
                    _ => m.mass = v,
                }
                Vehicle::new(crate::sim::truth_params(&s.vehicle, &m)).derivative(
                    &x,
                    &(tau * m.thrust),
                    &c,
                )
            };
            let fd = (at(1.0 + h) - at(1.0 - h)) / (2.0 * h);
            for i in 0..6 {
                let want = fd[6 + i];
                assert!(
                    (j[(i, k)] - want).abs() <= 1e-6 * want.abs().max(1e-3),
                    "factor {k}, axis {i}: {} vs {want}",
                    j[(i, k)]
                );
            }
            assert!(j.column(k).amax() > 1e-4, "factor {k} moves something");
        }
    }

    /// The factors' term to all orders (`nav::mismatch::MismatchColumns::all_orders`) is the
    /// truth's ν̇ − the model's at the truth's factors (field.toml's, every factor off 1),
    /// at a state moving on every axis with every thruster commanded: to rounding (1e-9 of
    /// the difference), where the first-order J δk is off by |ΔM|/M of it (≥ 10⁻³ on an
    /// axis); its Jacobian is the central difference of the rate in each factor.
    #[test]
    fn the_mismatch_term_to_all_orders_is_the_truths() {
        use crate::vehicle::Vehicle;
        let s = Scenario::field();
        let m = s.disturbance.mismatch.clone();
        let truth = Vehicle::new(crate::sim::truth_params(&s.vehicle, &m));
        let MismatchCase {
            model,
            process,
            x,
            tau,
            c,
            j,
        } = MismatchCase::field();
        let dk = nalgebra::SVector::<f64, 4>::from(m.deviations());
        let (rate, jac) = process.mismatch_all_orders(&j, &dk);
        let want = truth.derivative(&x, &(tau * m.thrust), &c) - model.derivative(&x, &tau, &c);
        let first = j * dk;
        let mut worst_first = 0.0f64;
        for i in 0..6 {
            let w = want[6 + i];
            assert!(
                (rate[i] - w).abs() <= 1e-9 * w.abs().max(1e-6),
                "axis {i}: {} vs {w}",
                rate[i]
            );
            worst_first = worst_first.max((first[i] - w).abs() / w.abs().max(1e-6));
        }
        assert!(worst_first > 1e-3, "first order off by {worst_first}");
        let h = 1e-6;
        for l in 0..4 {
            let mut up = dk;
            up[l] += h;
            let mut down = dk;
            down[l] -= h;
            let fd = (process.mismatch_all_orders(&j, &up).0
                - process.mismatch_all_orders(&j, &down).0)
                / (2.0 * h);
            for i in 0..6 {
                assert!(
                    (jac[(i, l)] - fd[i]).abs() <= 1e-6 * fd[i].abs().max(1e-3),
                    "factor {l}, axis {i}: {} vs {}",
                    jac[(i, l)],
                    fd[i]
                );
            }
        }
        // at the prior the first-order pair, bit for bit
        let zero = nalgebra::SVector::<f64, 4>::zeros();
        let (r0, j0) = process.mismatch_all_orders(&j, &zero);
        assert_eq!(r0, j * zero);
        assert_eq!(j0, j);
    }

    #[test]
    fn lag_covering_psd_keeps_a_constant_input_within_one_sigma() {
        // steady state of a random walk (PSD q) observed with white noise (PSD r): P = √(qr),
        // lag of a constant input a: a·√(r/q); at q = a^{4/3} r^{1/3} the lag is exactly 1σ
        let (a, r) = (0.05, 1.2e-5);
        let q = lag_covering_psd(a, r);
        let lag = a * (r / q).sqrt();
        let sigma = (q * r).sqrt().sqrt();
        assert!((lag / sigma - 1.0).abs() < 1e-12, "{lag} {sigma}");
        assert_eq!(lag_covering_psd(0.0, r), 0.0);
        assert_eq!(lag_covering_psd(a, f64::INFINITY), 0.0);
    }

    /// The floor covers the filter's model error: the filter's one-step Heun prediction from
    /// the true state against the truth's RK4 along the noiseless paper mission, as a white
    /// PSD per axis of [η; ν] (block variance of the accumulated error over 0.02–10 s, per
    /// second): measured at most 2.3·10⁻¹⁴ on attitude, velocity and rates and 7.3·10⁻¹³ on
    /// the position (x), below their floors.
    #[test]
    fn the_floor_covers_the_model_error() {
        use crate::nav::process::Process;
        use crate::nav::ProcessKind;
        let s = Scenario::paper();
        let process = Process::new(
            crate::vehicle::Vehicle::new(s.vehicle.clone()),
            ProcessKind::Vehicle,
            0.1,
        );
        let mut sim = crate::sim::Simulation::new(&s, 1);
        let h = 0.02;
        let mut buf = Vec::new();
        let mut errors = Vec::new();
        let mut k = 0u64;
        while !sim.finished() {
            let (x, codes, current) = {
                let t = sim.truth();
                (t.vehicle, t.codes, t.current_at_vehicle)
            };
            k += 1;
            buf.clear();
            sim.advance(k as f64 * h, &mut buf);
            let pred = process.propagate(&x, &process.thrust(&codes), &current, h);
            let truth = sim.truth().vehicle;
            errors.push(crate::state::State12::from_fn(|i, _| truth[i] - pred[i]));
        }
        let (mut worst_position, mut worst): (f64, f64) = (0.0, 0.0);
        for block in [1usize, 5, 25, 100, 500] {
            let sums: Vec<_> = errors
                .chunks_exact(block)
                .map(|c| c.iter().sum::<crate::state::State12>())
                .collect();
            let n = sums.len() as f64;
            for i in 0..12 {
                let ms = sums.iter().map(|v| v[i] * v[i]).sum::<f64>() / n;
                let psd = ms / (block as f64 * h);
                if i < 3 {
                    worst_position = worst_position.max(psd);
                } else {
                    worst = worst.max(psd);
                }
            }
        }
        println!("largest model-error PSD: position {worst_position:e}, the rest {worst:e}");
        assert!(
            worst.is_finite() && worst < Q_MODEL_FLOOR.min(Q_RATE_FLOOR),
            "{worst:e}"
        );
        assert!(
            worst_position.is_finite() && worst_position < Q_POSITION_FLOOR,
            "{worst_position:e}"
        );
    }
}
