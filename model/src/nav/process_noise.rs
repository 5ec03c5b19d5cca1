//! The white process noise on the body velocity and rates ν = [u v w p q r] from the
//! commanded thrust, per prediction step (default mode).
//!
//! The filter knows the forces it commands (τ = T(code)·u, eqs. 4, 8–11), so the two terms of
//! the process noise that scale with them are evaluated at the command and speed of the step
//! instead of at full thrust on every thruster (the bound `scenario::tuning::body_process_noise`
//! derives, which stays the noise of a filter without thruster codes):
//!
//! - **thrust noise**: thruster j's force error e_j has σ_j² = (σ_f |F_j|)² + σ_N² (F_j its
//!   commanded force; exactly the truth's model, `crate::disturbance`), held over one control
//!   period 1/f_c: a white force of PSD σ_j²/f_c, so on ν̇ the diagonal of M⁻¹T Σ Tᵀ M⁻ᵀ / f_c,
//!   i.e. q_i = Σ_j (M⁻¹T)_ij² σ_j² / f_c (T the unit-force allocation of eq. 8, M the mass
//!   matrix of eqs. 12–15). Evaluated when the codes change ([`ProcessNoise::command`]).
//! - **model mismatch**: with the truth's M_t = M + ΔM, C_t, D_t = k_D·D, τ_t = k_T·τ and
//!   g_t = g + Δg, eq. (6) of the truth minus the model's at the same state is, per axis of a
//!   diagonal M (the MMT-300's),
//!
//!   ```text
//!   ν̇_t − ν̇ = M⁻¹ [ (k_T − 1)τ − (k_D − 1)D(ν_r)ν_r − ΔC(ν_r)ν_r − Δg(η) − ΔM ν̇ ]
//!   ```
//!
//!   (to first order in the factors: M_t⁻¹ ≈ M⁻¹), so its magnitude is bounded by
//!   a_i = M⁻¹_ii (|1 − k_T||τ_i| + |1 − k_D||D_i| + |ΔC ν|_i + |Δg|_i + |ΔM_ii||ν̇_i|)
//!   with |ΔC ν| from the bounds on the coefficients of eq. (16) (the diagonal masses for the
//!   force rows, their differences for the moment rows) times the products of ν_r that they
//!   multiply, |Δg| from the bounds on eq. (17)'s constant factors times |sin θ|,
//!   |cos θ sin φ|, |cos θ cos φ| (read from the rotation matrix R(η₂) the step's F carries
//!   in its kinematic rows), ν_r = ν₁ − Rᵀc with the estimated current c, and ν̇ the model's
//!   mean acceleration over the step (the propagated ν minus the prior ν, over dt). The filter
//!   tracks a slowly varying acceleration error a with the consistent lag PSD against the
//!   axis's velocity measurements of PSD r and the axis's own damping λ = −∂ν̇_i/∂ν_i (F's
//!   diagonal): the root of q³/r + λ²q² = 4a⁴ ([`damped_lag_psd`]), which is
//!   2^{2/3} a^{4/3} r^{1/3} = a·∛a·∛(4r) (∛(4r) precomputed) on an undamped axis and tends
//!   to 2a²/λ on a strongly damped one. A configured lower bound per axis
//!   (`CommandNoise::lower`, zero as tuned) is damped the same way ([`damped`]).
//! - **the drag's linearisation remainder** ([`drag_remainder_psd`]): the default mode
//!   statistically linearises eq. (20)'s x|x| under its own σ of ν_r, and what that leaves
//!   enters as white noise of the remainder's variance and colour, per step, on top of the
//!   model or its constant fallback. It replaced the estimated current's measured lower
//!   bound 10⁻⁶ on u, v, w.
//!
//! The thrust noise is the truth's at the estimated mismatch factors while they are states
//! ([`ProcessNoise::set_factors`]): the delivered force k_T·F, through the truth's masses.
//!
//! With the mismatch factors as filter states ([`super::mismatch`], `nav::tight::MISMATCH`)
//! their model carries the signed sum, and the lag term covers the fraction
//! `CommandNoise::mismatch_residual` of the factor terms of a_i (the water term is not the
//! factors' and is kept whole). Their first-order model left M_t⁻¹ r_t − [ν̇ + M⁻¹(Δr − ΔM ν̇)]
//! = −M⁻¹ΔM (ν̇_t − ν̇) for a diagonal M, at most |ΔM_ii|/M_ii × a_i on axis i (0.02–0.067 on
//! field.toml); their mean is now taken to all orders and carried through the Heun step,
//! which leaves a tenth of that at most, and `scenario::tuning::command_noise` sets the
//! fraction to zero (test `the_mismatch_bound_covers_the_model_error`).
//!
//! The constant parts (the factors' bounds, ∛r, the floors and the gust term, the thrust
//! noise's σ) are [`CommandNoise`] in the filter's configuration, derived by
//! `scenario::tuning::command_noise`; the matrix (M⁻¹T)² is built here once from the
//! process model's vehicle. The per-step work is a few dozen flops and five or six cube roots,
//! no allocation.
//!
//! Falls back to the configuration's constant `q_velocity`/`q_rate` (the full-thrust bound
//! when tuned, conservative) when the model is off, before the first thruster codes (an FMU
//! or bridge fed without them), without a vehicle model, for a non-diagonal M, and for any
//! non-finite value.

use nalgebra::{SMatrix, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::config::{CommandNoise, NavConfig, ProcessKind};
use crate::state::State12;
use crate::vehicle::Vehicle;

/// The consistent lag PSD q of a slowly varying acceleration error `a` on a velocity axis
/// with damping λ (s⁻¹; ≤ 0 or not finite: none) whose velocity is measured with white
/// noise of PSD r, given as `cbrt_4r` = ∛(4r): the root of q³/r + λ²q² = 4a⁴, which is
/// (4a⁴r)^{1/3} = 2^{2/3} a^{4/3} r^{1/3} at λ = 0 (the undamped form of
/// `scenario::tuning::command_noise`) and tends to 2a²/λ for a strongly damped axis.
///
/// Derivation (the undamped one with the axis's own dynamics): the error obeys
/// ė = −λe + a − K(e + v) with the steady-state gain K = β − λ, β = √(λ² + q/r) (the
/// Riccati equation 0 = −2λP + q − P²/r gives P = K r); its mean is a/β and its variance
/// from the noise K²r/(2β). Consistency, mean² + variance = P, reduces to a² = βq/2. Why:
/// the undamped form assumes a random-walk velocity, whose lag a/ω only the measurements
/// correct; the model's own damping (the drag's 2k|u| on surge, the stabilisers' k_f|u| on
/// sway, heave, pitch and yaw, proportional to the speed) also pulls the error back, and the
/// model has it (F's diagonal). In the transit the undamped form was several times the
/// truth's residual (`rate_noise_budget` in `tests/field_state_consistency.rs`). A departure
/// from the paper's constant Q, named in the model README.
#[inline]
pub fn damped_lag_psd(a: f64, cbrt_4r: f64, lambda: f64) -> f64 {
    damped(a * a.cbrt() * cbrt_4r, cbrt_4r, lambda)
}

/// The damped form of an undamped lag PSD `q0` = (4a⁴r)^{1/3} ([`damped_lag_psd`], whose
/// docs derive it), `cbrt_4r` = ∛(4r); `q0` itself for λ ≤ 0, no measurement or a value
/// not finite.
#[inline]
pub fn damped(q0: f64, cbrt_4r: f64, lambda: f64) -> f64 {
    if !(lambda > 0.0 && q0 > 0.0 && cbrt_4r > 0.0 && q0.is_finite() && lambda.is_finite()) {
        return q0;
    }
    // q = q0·x with x³ + c·x² = 1, c = λ²r/q0: Newton from above (f convex and rising on
    // x > 0, f(1) = c ≥ 0 and f(1/√c) = c^{−3/2} > 0), so it decreases monotonically
    let r = 0.25 * cbrt_4r * cbrt_4r * cbrt_4r;
    let c = lambda * lambda * r / q0;
    let mut x = if c > 1.0 { 1.0 / c.sqrt() } else { 1.0 };
    for _ in 0..40 {
        let f = x * x * (x + c) - 1.0;
        let step = f / (x * (3.0 * x + 2.0 * c));
        x -= step;
        if !(step.abs() > 1e-13 * x) {
            break;
        }
    }
    if x.is_finite() && x > 0.0 {
        q0 * x
    } else {
        q0
    }
}

/// True when `t` is known to lie below [`damped_lag_psd`]`(a, cbrt_4r, lambda)` by a margin
/// far above that function's rounding, so that `t.min(damped_lag_psd(..))` is `t`, bit for
/// bit, without the cube root and the Newton iterations (false: not known, compute it).
///
/// Why it holds: the damped lag PSD is the root q of g(q) = q³/r + λ²q² = 4a⁴ (r = ∛(4r)³/4,
/// as [`damped`] computes it), and g rises on q > 0, so g(t) ≤ 4a⁴/(1 + η)³ puts the root
/// at or above t(1 + η); the test asks g(t) ≤ 4a⁴(1 − 10⁻⁶), so η > 3·10⁻⁷. What
/// [`damped_lag_psd`] returns is within about 10⁻¹² of that root: the cube root to an ulp,
/// the Newton iteration from above stopped by steps below 10⁻¹³ of x (or left above the
/// root), or q0 itself in its fallbacks: the undamped root (λ = 0 in g), which the test
/// takes for λ ≤ 0 or NaN, and above the damped one for the others (a value not finite:
/// g's λ² is then conservative, or g not finite and the test false). Each product
/// here rounds by 2⁻⁵³ relative, or by 2⁻¹⁰⁷⁴ absolute where it underflows, which the
/// margin covers while the bound 4a⁴(1 − 10⁻⁶) is a normal number (required: a subnormal
/// bound's own rounding may exceed the margin); a NaN or an overflow fails the test. Why:
/// the drag's remainder takes the smaller of its white equivalent and this lag PSD
/// ([`drag_remainder_psd`]), and on the paper mission the white one is the smaller in
/// 99 % of the axis steps (14 903 of 15 000 through the filter FMU; two in three on
/// field.toml), so the cube root and the iterations were spent for a value not taken.
#[inline]
pub fn below_damped_lag_psd(t: f64, a: f64, cbrt_4r: f64, lambda: f64) -> bool {
    let r = 0.25 * cbrt_4r * cbrt_4r * cbrt_4r;
    // λ ≤ 0 or NaN: `damped` returns the undamped root, g's with λ = 0
    let l = if lambda > 0.0 { lambda } else { 0.0 };
    let g = t * t * (t / r + l * l);
    let a2 = a * a;
    let bound = 4.0 * a2 * a2 * (1.0 - 1e-6);
    // ∛(4r) ≤ 0 or NaN: `damped_lag_psd` returns a q0 of that sign, not a root
    cbrt_4r > 0.0 && bound.is_normal() && g <= bound
}

/// Largest magnitude of a velocity, rate, damping coefficient or σ that
/// [`damping_is_finite`] accepts.
const DAMPING_BOUND: f64 = 1e30;

/// True when `d.damping(ν₁, ν₂)` ([`crate::vehicle::damping::DampingCoefficients::damping`])
/// is finite in every row for `nu` = [ν₁; ν₂], known from bounds alone (false: not known).
///
/// Why it holds: with every |ν_i|, every coefficient (k_D, k_L, the rotational K and K_pp,
/// k_f, x_f) and every positive σ of the statistical linearisation at most B = 10³⁰, each
/// factor of eq. (22) is finite and bounded: |u| or E|u| ≤ 2B (erf in [−1, 1], the density
/// term at most σ), x|x| or E[x|x|] ≤ 3B² (the same), so the stabilisers' coefficient is
/// at most 2B², their cross-flows 2B², their forces 4B⁴, and the largest row, x_f times
/// the heave force, 4B⁵ = 4·10¹⁵⁰, far below f64's 1.8·10³⁰⁸. A σ that is not positive
/// (zero, negative, NaN) takes the exact |u| and x|x|. A NaN anywhere fails the bounds.
/// Why: the mismatch bound multiplies D by the damping error, zero on the paper mission, so
/// D itself is not needed there — only that +0·|D_i| is +0 and not NaN.
#[inline]
fn damping_is_finite(d: &crate::vehicle::damping::DampingCoefficients, nu: [f64; 6]) -> bool {
    let b = DAMPING_BOUND;
    let (rl, rq) = (&d.rot_linear, &d.rot_quadratic);
    let values = [
        nu[0],
        nu[1],
        nu[2],
        nu[3],
        nu[4],
        nu[5],
        d.k_axial,
        d.k_lateral,
        d.fin_lift,
        d.fin_x,
        rl.x,
        rl.y,
        rl.z,
        rq.x,
        rq.y,
        rq.z,
    ];
    let mut ok = true;
    for x in values {
        ok &= x.abs() <= b;
    }
    // a σ the linearisation takes (> 0) must be bounded; any other takes the exact form
    let [s0, s1, s2] = d.drag_sigma;
    for s in [s0, s1, s2, d.fin_speed_sigma] {
        ok &= !(s > b);
    }
    ok
}

/// One prediction step as the per-step model reads it.
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    /// The step's F (rows 0..3, columns 6..9 are R(η₂), eq. 1; rows 6..12 ∂ν̇/∂x).
    pub f: &'a SMatrix<f64, 12, 12>,
    /// The prior navigation state.
    pub x: &'a State12,
    /// The propagated navigation state.
    pub next: &'a State12,
    /// The estimated water current at the vehicle (NED, m/s).
    pub current: &'a Vector3<f64>,
    /// The step's length, s.
    pub dt: f64,
}

/// The vehicle-derived constants of the commanded-thrust noise and the state of the command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcessNoise {
    /// (M⁻¹T)_ij² σ_f²/f_c: the thrust noise's PSD on axis i per N² of thruster j's force.
    gain: [[f64; 6]; 6],
    /// σ_N²/f_c Σ_j (M⁻¹T)_ij²: the part of the thrust noise that does not scale with force.
    floor: [f64; 6],
    /// diag M⁻¹.
    inv_mass: [f64; 6],
    /// The model applies: enabled, a vehicle model with a diagonal M.
    active: bool,
    /// Thruster codes have arrived.
    commanded: bool,
    /// How long the command has been unknown (s of prediction since
    /// [`ProcessNoise::expire`]); `None` while it is known or was never given.
    unknown_for: Option<f64>,
    /// The PSD per axis of a command known only to lie in the thrusters' range:
    /// Σ_j (M⁻¹T)_ij² F_max²/3 / f_c (each thruster's force uniform in ±F_max, drawn anew
    /// every control period, the thrust noise's own colour).
    unknown: [f64; 6],
    /// 1/f_c, s: the period `unknown` is white over.
    control_period: f64,
    /// The thrust noise's PSD per axis at the current command.
    thrust: [f64; 6],
    /// Its force-proportional part, Σ_j (M⁻¹T)_ij² σ_f² F_j²/f_c (`thrust` − `floor`).
    fraction: [f64; 6],
    /// The mismatch factors' estimate applied to the thrust noise
    /// ([`ProcessNoise::set_factors`]): k̂_T² on the force-proportional part and
    /// (M/M̂_t)² per axis on both; `None` while the factors are not states.
    factors: Option<([f64; 6], f64)>,
    /// |τ| per axis at the current command.
    abs_tau: [f64; 6],
    /// The PSD per axis of the last prediction step (what the smoother's record needs).
    last: [f64; 6],
}

/// The factor on the unknown command's per-period PSD after `age` s without codes:
/// max(1, 2·age/period) (departure 34 in model/README.md: the paper always knows the command). Why: an unknown command is not redrawn every control period but
/// held — the controller's last command, or whatever the vehicle was sent since — so its
/// force error is closer to a random constant over the outage than to white noise. A
/// constant acceleration error of variance σ_a² on a damped axis (rate λ) gives a velocity
/// error σ_a/λ and a position error σ_a·t/λ, variance σ_a²t²/λ²; a white PSD S(t) on the
/// acceleration grows the position variance at S(t)/λ², so S(t) = d/dt(σ_a²t²) = 2σ_a²·t
/// matches it at every t (the velocity variance it gives, S/2λ = σ_a²t/λ, is above the
/// constant's σ_a²/λ² once t > 1/λ: conservative there). Before the first period the
/// per-period white value σ_a²·period is the larger.
pub fn held_command_scale(age: f64, period: f64) -> f64 {
    if period > 0.0 && age.is_finite() {
        (2.0 * age / period).max(1.0)
    } else {
        1.0
    }
}

impl ProcessNoise {
    /// The constants for `vehicle` under `cfg`'s [`CommandNoise`] (inactive when it is off,
    /// without a vehicle model or for a non-diagonal M).
    pub fn new(vehicle: &Vehicle, kind: ProcessKind, cn: &CommandNoise) -> Self {
        let minv = vehicle.mass_inverse;
        let diagonal = (0..6).all(|i| (0..6).all(|j| i == j || minv[(i, j)] == 0.0));
        let mt = minv * vehicle.thrusters.unit;
        let f_c = cn.control_rate;
        let active = cn.enabled && kind == ProcessKind::Vehicle && diagonal && f_c > 0.0;
        let (sf2, sn2) = if active {
            (
                cn.thrust_sigma_fraction.powi(2) / f_c,
                cn.thrust_sigma_newton.powi(2) / f_c,
            )
        } else {
            (0.0, 0.0)
        };
        let gain = std::array::from_fn(|i| std::array::from_fn(|j| mt[(i, j)].powi(2) * sf2));
        let floor = std::array::from_fn(|i| (0..6).map(|j| mt[(i, j)].powi(2)).sum::<f64>() * sn2);
        let range2 = if f_c > 0.0 {
            vehicle.thrusters.max_force.powi(2) / 3.0 / f_c
        } else {
            0.0
        };
        let unknown =
            std::array::from_fn(|i| (0..6).map(|j| mt[(i, j)].powi(2)).sum::<f64>() * range2);
        Self {
            gain,
            floor,
            inv_mass: std::array::from_fn(|i| minv[(i, i)]),
            active,
            commanded: false,
            unknown_for: None,
            unknown,
            control_period: if f_c > 0.0 { 1.0 / f_c } else { 0.0 },
            thrust: floor,
            fraction: [0.0; 6],
            factors: None,
            abs_tau: [0.0; 6],
            last: [0.0; 6],
        }
    }

    /// Whether thruster codes have arrived (the commanded model is in use once they have).
    pub fn commanded(&self) -> bool {
        self.commanded
    }

    /// Forgets the command: the thruster codes stopped arriving (`NavConfig::input_timeout`).
    /// Until [`ProcessNoise::command`] is called again the steps take the constant values of
    /// a filter without codes plus the noise of a command known only to lie in the
    /// thrusters' range and held since (the held τ stays the mean; the PSD grows with the
    /// outage, [`held_command_scale`]): the vehicle may have been sent anything since. The constant values alone are not enough: they are the thrust *noise* at full
    /// thrust, zero for a noiseless truth (paper.toml), and a vehicle that stopped at its
    /// station while the filter held its last full-ahead codes stayed 3 m off after the
    /// sensors returned (`tests/sensor_blackout.rs`).
    pub fn expire(&mut self) {
        self.commanded = false;
        self.unknown_for = Some(0.0);
    }

    /// Takes the thrusters' commanded forces `forces` (N) and the body force τ they give: the
    /// thrust noise's PSD per axis, Σ_j (M⁻¹T)_ij² ((σ_f F_j)² + σ_N²)/f_c, and |τ|.
    pub fn command(&mut self, forces: &[f64; 6], tau: &Vector6<f64>) {
        let mut q = self.floor;
        let mut fraction = [0.0; 6];
        for ((qi, si), g) in q.iter_mut().zip(&mut fraction).zip(&self.gain) {
            for (gij, fj) in g.iter().zip(forces) {
                let v = gij * (fj * fj);
                *qi += v;
                *si += v;
            }
        }
        self.thrust = q;
        self.fraction = fraction;
        self.abs_tau = std::array::from_fn(|i| tau[i].abs());
        self.commanded = true;
        self.unknown_for = None;
    }

    /// Takes the mismatch factors' estimate for the thrust noise: the truth's thruster
    /// delivers k_T·F (`sim::truth_params` scales the thrust with the thrust factor), so its
    /// force error has σ_f·k_T·|F_j|, and the force acts through the truth's masses, M_t⁻¹ =
    /// (M/M_t)·M⁻¹ per axis of a diagonal M. The PSD per axis becomes
    /// `mass_scale`_i² (σ_N part + k̂_T² × the σ_f part), with `thrust_factor` = k̂_T and
    /// `mass_scale` = M/M̂_t ([`super::mismatch::MismatchColumns::mass_scale`]). Why: at the
    /// commanded force alone the filter's PSD on p in the transit was 2.04·10⁻⁷ rad²/s³
    /// against the truth's 1.6–1.8·10⁻⁷ (field.toml, k_T = 0.95; `rate_noise_budget` in
    /// `tests/field_state_consistency.rs`), which left roll φ and p at 0.85–0.92 of their σ.
    /// At the prior (k̂_T = 1, M/M̂_t = 1) the PSD is the commanded one, bit for bit; a value
    /// that is not finite leaves the last estimate in use.
    pub fn set_factors(&mut self, thrust_factor: f64, mass_scale: &[f64; 6]) {
        if thrust_factor == 1.0 && mass_scale.iter().all(|s| *s == 1.0) {
            self.factors = None;
        } else if thrust_factor.is_finite() && mass_scale.iter().all(|s| s.is_finite()) {
            self.factors = Some((mass_scale.map(|s| s * s), thrust_factor * thrust_factor));
        }
    }

    /// The PSD on [u v w p q r] of the last [`ProcessNoise::body_psd`] (0 before one).
    pub fn last(&self) -> [f64; 6] {
        self.last
    }

    /// The thrust noise's PSD on [u v w p q r] at the current command (the σ_N part alone
    /// before the first).
    pub fn thrust_psd(&self) -> [f64; 6] {
        self.thrust
    }

    /// The white process-noise PSD on [u v w p q r] for `step`: the module's model, or
    /// `cfg`'s constant values where it does not apply.
    pub fn body_psd(&mut self, cfg: &NavConfig, vehicle: &Vehicle, step: &Step) -> [f64; 6] {
        let q = if self.active && self.commanded && step.dt > 0.0 {
            self.model(&cfg.command_noise, vehicle, step)
        } else {
            None
        };
        let mut q = q.unwrap_or_else(|| cfg.body_process_noise_nu());
        if let Some(age) = &mut self.unknown_for {
            let held = held_command_scale(*age, self.control_period);
            for (qi, ui) in q.iter_mut().zip(self.unknown) {
                *qi += ui * held;
            }
            *age += step.dt.max(0.0);
        }
        // the drag's linearisation remainder under the filter's σ of ν_r (zero without one)
        let drag = drag_remainder_psd(vehicle, step, cfg, &q);
        for (qi, di) in q.iter_mut().zip(drag) {
            *qi += di;
        }
        self.last = q;
        q
    }

    /// The module's model (`None` if a value is not finite).
    #[inline]
    fn model(&self, cn: &CommandNoise, vehicle: &Vehicle, step: &Step) -> Option<[f64; 6]> {
        let a = self.mismatch_acceleration(cn, vehicle, step);
        if !a.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut out = [0.0; 6];
        for i in 0..6 {
            // the consistent lag PSD of a on an axis with the model's damping λ = −∂ν̇_i/∂ν_i
            // (damped_lag_psd; 2^{2/3} a^{4/3} r^{1/3} at λ = 0, scenario::tuning::command_noise)
            let lag = if a[i] > 0.0 {
                damped_lag_psd(a[i], cn.lag_measurement_cbrt[i], -step.f[(6 + i, 6 + i)])
            } else {
                0.0
            };
            let thrust = match &self.factors {
                Some((scale, gain)) => scale[i] * (self.floor[i] + gain * self.fraction[i]),
                None => self.thrust[i],
            };
            out[i] = cn.base[i] + thrust + lag;
        }
        if !out.iter().all(|v| v.is_finite()) {
            return None;
        }
        if cn.heave_at_least_surge {
            out[2] = out[2].max(out[0]);
        }
        // a configured lower bound (none as tuned: the drag's remainder that the estimated
        // current's bound stood for is drag_remainder_psd), taken as an undamped lag PSD and
        // damped as the lag term is
        for (i, (o, l)) in out.iter_mut().zip(&cn.lower).enumerate() {
            let l = if *l > 0.0 {
                damped(*l, cn.lag_measurement_cbrt[i], -step.f[(6 + i, 6 + i)])
            } else {
                *l
            };
            *o = o.max(l);
        }
        Some(out)
    }

    /// The bound a_i on the model mismatch's acceleration error per axis of ν (m/s², rad/s²)
    /// for the step (module docs), plus the water velocity no state carries through
    /// ∂ν̇/∂ν₁ (`CommandNoise::water_sigma`).
    #[inline]
    pub fn mismatch_acceleration(
        &self,
        cn: &CommandNoise,
        vehicle: &Vehicle,
        step: &Step,
    ) -> [f64; 6] {
        self.mismatch_acceleration_with::<true>(cn, vehicle, step)
    }

    /// [`ProcessNoise::mismatch_acceleration`]; `SKIP`: D(ν_r)ν_r left out where its term
    /// is known to be +0 (false: always evaluated, the reference the test compares with).
    #[inline(always)]
    fn mismatch_acceleration_with<const SKIP: bool>(
        &self,
        cn: &CommandNoise,
        vehicle: &Vehicle,
        step: &Step,
    ) -> [f64; 6] {
        let Step {
            f,
            x,
            next,
            current,
            dt,
        } = *step;
        // R(η₂) from F's kinematic rows (∂ṗ/∂ν₁ = R, eq. 1)
        let r = |i: usize, j: usize| f[(i, 6 + j)];
        let (c_n, c_e) = (current.x, current.y);
        // ν_r = ν₁ − Rᵀc (eq. 3's relative velocity; the current's down component is zero)
        let (u, v, w) = (
            x[6] - (r(0, 0) * c_n + r(1, 0) * c_e),
            x[7] - (r(0, 1) * c_n + r(1, 1) * c_e),
            x[8] - (r(0, 2) * c_n + r(1, 2) * c_e),
        );
        let (p, q, rr) = (x[9], x[10], x[11]);
        // eq. (22) at ν_r, where its error enters: with a damping error of +0 its term is
        // +0·|D_i| = +0 for a finite D, which `damping_is_finite` proves without it
        let d = if SKIP
            && cn.damping_error.to_bits() == 0
            && damping_is_finite(&vehicle.damping, [u, v, w, p, q, rr])
        {
            Vector6::zeros()
        } else {
            vehicle
                .damping
                .damping(&Vector3::new(u, v, w), &Vector3::new(p, q, rr))
        };
        // eq. (16)'s coefficients' errors times the products of ν_r they multiply
        let m = &cn.mass_error;
        let c = &cn.coriolis_error;
        let coriolis = [
            m[2] * (q * w).abs() + m[1] * (rr * v).abs(),
            m[0] * (rr * u).abs() + m[2] * (p * w).abs(),
            m[1] * (p * v).abs() + m[0] * (q * u).abs(),
            c[0] * (v * w).abs() + c[3] * (q * rr).abs(),
            c[1] * (w * u).abs() + c[4] * (rr * p).abs(),
            c[2] * (u * v).abs() + c[5] * (p * q).abs(),
        ];
        // eq. (17)'s factors' errors: −sin θ = R₂₀, cos θ sin φ = R₂₁, cos θ cos φ = R₂₂
        let g = &cn.restoring_error;
        let (s0, s1, s2) = (r(2, 0).abs(), r(2, 1).abs(), r(2, 2).abs());
        let restoring = [
            g[0] * s0,
            g[0] * s1,
            g[0] * s2,
            g[2] * s2 + g[3] * s1,
            g[3] * s0 + g[1] * s2,
            g[1] * s1 + g[2] * s0,
        ];
        let inv_dt = 1.0 / dt;
        std::array::from_fn(|i| {
            let nu_dot = (next[6 + i] - x[6 + i]) * inv_dt;
            let water = cn.water_sigma[0] * f[(6 + i, 6)].abs()
                + cn.water_sigma[1] * f[(6 + i, 7)].abs()
                + cn.water_sigma[2] * f[(6 + i, 8)].abs();
            let factors = cn.thrust_error * self.abs_tau[i]
                + cn.damping_error * d[i].abs()
                + coriolis[i]
                + restoring[i]
                + m[i] * nu_dot.abs();
            let factors = match &cn.mismatch_residual {
                Some(r) => r[i] * factors,
                None => factors,
            };
            self.inv_mass[i] * factors + water
        })
    }
}

/// The quadratic drag's statistical-linearisation remainder as white process noise on
/// [u v w p q r] (m²/s³, rad²/s³), added to the step's PSD `q_nu` (which it reads): what
/// the filter's model of eq. (20) leaves out when it takes E[x|x|] and its slope under its
/// own σ of each relative velocity component (`vehicle.damping.drag_sigma`, set from P by the
/// default mode: [`crate::nav::tight::relative_velocity_sigma`]; zero: none, as in the paper
/// mode). A departure from the paper, in the filter only. It replaces the estimated
/// current's measured lower bound of 10⁻⁶ on u, v, w (`scenario::tuning`), which stood for
/// this error: the drag's linearisation about an uncertain ν_r.
///
/// The remainder e_j of x|x| on axis j (x = u_r, v_r, w_r at the step's ν_r = ν₁ − Rᵀc) has
/// variance Var e_j and white-equivalent time w_j/β_j
/// ([`signed_square_remainder`](crate::vehicle::damping::signed_square_remainder) derives
/// Var e and w for an error decorrelating as e^{−β|Δt|}). β_j is the decay rate of ν_r,j's
/// error under the filter's own model, a scalar view of it: the error is driven by the white
/// PSD q_j = q_ν,j + (R₀ⱼ² + R₁ⱼ²)·q_h + R₂ⱼ²·q_v (the axis's own process noise and the
/// current states' Gauss–Markov driving noise 2σ²/τ through the rotation) and, without
/// measurements, decays at ρ_j = (q_ν,j·λ_j + (R₀ⱼ² + R₁ⱼ²)·q_h/τ_h + R₂ⱼ²·q_v/τ_v)/q_j
/// (the q-weighted mean of the axis's damping λ_j = −∂ν̇_j/∂ν_j and the current states'
/// 1/τ). A scalar Gauss–Markov error of decay ρ and driving PSD q whose filter holds it at the
/// variance P decays at β = q/P − ρ (the Riccati equation 0 = −2ρP + q − P²/r and the
/// closed-loop rate β = ρ + P/r), and at no less than ρ (no measurement: P = q/2ρ), so β_j =
/// max(q_j/σ_j² − ρ_j, ρ_j). In the field hold σ of v_r is about 0.02 m/s and β ≈ 0.25 s⁻¹
/// (4 s against the gust's 30 s: the measurements correct the current's error faster than
/// the gust changes). Measured with the gust's τ instead (the stabilizers' remainder's
/// colour, `NavConfig::fin_remainder_tau`; field, 60 runs, t ≥ 80 s, on 73564ae): v at 0.77–0.80 of
/// its σ, 12-D NEES mean 10.46/9.76 (80–150 s / after), below the statistical linearisation
/// without a remainder (11.98/11.77): not kept.
///
/// The force k_j·e_j acts on ν̇ through column j of M⁻¹; on a row without a restoring
/// stiffness its PSD is (w_j/β_j)·Var e_j·(M⁻¹_ij k_j)², on a restored one (pitch, roll:
/// damping c and stiffness K from F's diagonal) the quasi-static white equivalent combined
/// as in [`crate::nav::tight::filter_fin_remainder`], κ = 1/(β_j/w_j + K/(2c)). The white
/// equivalent is the limit of a correlation time short against the axis's filter; in the
/// other limit (an uncertain P far above its steady state: the first seconds, β_j → ρ_j)
/// the remainder is a constant acceleration error of mean square a² = Var e_j·(M⁻¹_ij k_j)²,
/// which the consistent lag PSD against the axis's velocity measurements covers
/// ([`damped_lag_psd`], the mismatch's lag term; exact for a random constant, whose
/// mean-square lag is that of a constant of RMS a). A coloured input of either form needs
/// no more than the smaller (the filter low-passes it: less error than white noise of the
/// same low-frequency PSD, and less than the constant of the same variance), so each row
/// takes the smaller of the two; an axis without velocity measurements
/// (`lag_measurement_cbrt` zero) the white equivalent. Only with the per-step model on
/// (`CommandNoise::enabled`, as tuned): the untuned filter keeps its constant Q.
/// Left out, named:
/// the off-diagonal terms (the e_j are treated as uncorrelated: their Hermite terms correlate
/// through the current states' cross-covariance; for a diagonal M, the MMT-300's, each force
/// reaches only its own row), and the rotational drag's p|p|, q|q|, r|r|, which keep their
/// exact form (the rates are the gyro's, not relative to the water, and their σ is small).
pub fn drag_remainder_psd(
    vehicle: &Vehicle,
    step: &Step,
    cfg: &NavConfig,
    q_nu: &[f64; 6],
) -> [f64; 6] {
    let d = &vehicle.damping;
    let cn = &cfg.command_noise;
    let mut out = [0.0; 6];
    if !cn.enabled || d.drag_sigma == [0.0; 3] {
        return out;
    }
    let f = step.f;
    let (x, c) = (step.x, step.current);
    // R(η₂) from F's kinematic rows; ν_r = ν₁ − Rᵀc (eq. 3's relative velocity)
    let r = |i: usize, j: usize| f[(i, 6 + j)];
    let k = [d.k_axial, d.k_lateral, d.k_lateral];
    let minv = &vehicle.mass_inverse;
    let diagonal = vehicle.mass_is_diagonal();
    // the current states' Gauss–Markov driving PSD 2σ²/τ and decay 1/τ (zero when off)
    let gm = |sigma: f64, tau: f64| {
        if sigma > 0.0 && tau > 0.0 && tau.is_finite() {
            (2.0 * sigma * sigma / tau, 1.0 / tau)
        } else {
            (0.0, 0.0)
        }
    };
    let (q_h, b_h) = gm(cfg.current_sigma, cfg.current_tau);
    let (q_v, b_v) = gm(cfg.vertical_current_sigma, cfg.vertical_current_tau);
    for j in 0..3 {
        let sigma = d.drag_sigma[j];
        if sigma.is_nan() || sigma <= 0.0 {
            continue;
        }
        let nu_r = x[6 + j] - (r(0, j) * c.x + r(1, j) * c.y + r(2, j) * c.z);
        let (var, w) = crate::vehicle::damping::signed_square_remainder(nu_r, sigma);
        // the correlation time of ν_r's error under the filter's own model (see the doc)
        let (h2, v2) = (r(0, j) * r(0, j) + r(1, j) * r(1, j), r(2, j) * r(2, j));
        let lambda = (-f[(6 + j, 6 + j)]).max(0.0);
        let q = q_nu[j] + h2 * q_h + v2 * q_v;
        let open = (q_nu[j] * lambda + h2 * q_h * b_h + v2 * q_v * b_v) / q;
        let beta = (q / (sigma * sigma) - open).max(open);
        if !(beta > 0.0 && beta.is_finite()) {
            continue;
        }
        let white = w / beta;
        // M⁻¹ diagonal: only row j of column j is non-zero, and the other rows' a = 0·k_j
        // = 0 (k_j finite) are skipped anyway: the same rows, without testing five zeros
        let rows = if diagonal && k[j].is_finite() {
            j..j + 1
        } else {
            0..6
        };
        for i in rows {
            let o = &mut out[i];
            let a = minv[(i, j)] * k[j];
            if a == 0.0 {
                continue;
            }
            let lambda_i = -f[(6 + i, 6 + i)];
            let mut kappa = white;
            if i >= 3 {
                let stiffness = -f[(6 + i, i)];
                if lambda_i > 0.0 && stiffness > 0.0 {
                    kappa = 1.0 / (1.0 / white + stiffness / (2.0 * lambda_i));
                }
            }
            let coloured = kappa * var * a * a;
            // at most the consistent lag PSD of its RMS as a constant acceleration error
            // (the limit of a long correlation time, see the doc)
            let cbrt = cn.lag_measurement_cbrt[i];
            *o += if cbrt > 0.0 {
                let rms = var.sqrt() * a.abs();
                // the white equivalent is the smaller on most steps: known so without the
                // lag PSD's cube root and iterations (below_damped_lag_psd), the same bits
                if below_damped_lag_psd(coloured, rms, cbrt, lambda_i) {
                    coloured
                } else {
                    coloured.min(damped_lag_psd(rms, cbrt, lambda_i))
                }
            } else {
                coloured
            };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The held command's factor: the per-period value until half a period has passed, then
    /// 2·age/period (the PSD 2σ_a²·age); 1 for a degenerate period or age.
    #[test]
    fn the_held_command_grows_from_the_per_period_value() {
        let period = 0.02;
        assert_eq!(held_command_scale(0.0, period), 1.0);
        assert_eq!(held_command_scale(0.005, period), 1.0);
        assert_eq!(held_command_scale(0.01, period), 1.0);
        assert!((held_command_scale(1.0, period) - 100.0).abs() < 1e-12);
        assert!((held_command_scale(30.0, period) - 3000.0).abs() < 1e-9);
        assert_eq!(held_command_scale(30.0, 0.0), 1.0);
        assert_eq!(held_command_scale(f64::INFINITY, period), 1.0);
        assert_eq!(held_command_scale(f64::NAN, period), 1.0);
    }

    /// The damped lag PSD is the root of q³/r + λ²q² = 4a⁴: at λ = 0 the undamped
    /// a·∛a·∛(4r) bit for bit, the cubic's residual at rounding for λ from 10⁻³ to 10³ s⁻¹,
    /// and 2a²/λ to 1 % on a strongly damped axis.
    #[test]
    fn the_damped_lag_psd_solves_its_cubic() {
        let (a, r) = (3e-4f64, 1.2e-5f64);
        let cbrt = (4.0 * r).cbrt();
        let q0 = a * a.cbrt() * cbrt;
        assert_eq!(damped_lag_psd(a, cbrt, 0.0), q0);
        assert_eq!(damped_lag_psd(a, cbrt, -1.0), q0);
        assert_eq!(damped_lag_psd(a, cbrt, f64::NAN), q0);
        let r_back = 0.25 * cbrt * cbrt * cbrt;
        for lambda in [1e-3, 0.01, 0.1, 0.25, 1.0, 1.25, 10.0, 1e3] {
            let q = damped_lag_psd(a, cbrt, lambda);
            assert!(q > 0.0 && q <= q0, "λ {lambda}: {q} vs {q0}");
            let residual = q * q * q / r_back + lambda * lambda * q * q - 4.0 * a.powi(4);
            assert!(
                residual.abs() <= 1e-10 * 4.0 * a.powi(4),
                "λ {lambda}: residual {residual:e}"
            );
        }
        let lambda = 1e3;
        let q = damped_lag_psd(a, cbrt, lambda);
        assert!((q / (2.0 * a * a / lambda) - 1.0).abs() < 0.01, "{q}");
    }

    /// What the damped form is for: a scalar Kalman filter on a damped velocity
    /// v̇ = −λv (the model) whose truth adds a constant acceleration a, measured with white
    /// noise of PSD r (1 ms steps, 400 s after a 20 s transient, seeded): with the damped q its
    /// mean-square error equals its own variance P within 5 % (measured 0.99); with the
    /// undamped q (the form before, 1.76× the damped one at these values) it is below 0.85 of
    /// P (measured 0.56) — conservative, as the transit's rates and velocities were.
    #[test]
    fn the_damped_lag_psd_is_consistent_on_a_damped_axis() {
        let (a, r, lambda) = (0.01f64, 1e-4f64, 2.0f64);
        let cbrt = (4.0 * r).cbrt();
        let run = |q: f64| {
            let dt = 1e-3f64;
            let phi = (-lambda * dt).exp();
            let big_r = r / dt;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
            let (mut v, mut est, mut p) = (0.0f64, 0.0f64, 1e-2f64);
            let (mut e2, mut ps, mut n) = (0.0, 0.0, 0.0);
            for k in 0..420_000 {
                v = phi * v + a * dt;
                est *= phi;
                p = phi * phi * p + q * dt;
                let z = v + big_r.sqrt() * crate::normal::standard_normal(&mut rng);
                let gain = p / (p + big_r);
                est += gain * (z - est);
                p *= 1.0 - gain;
                if k >= 20_000 {
                    e2 += (est - v) * (est - v);
                    ps += p;
                    n += 1.0;
                }
            }
            (e2 / n) / (ps / n)
        };
        let q = damped_lag_psd(a, cbrt, lambda);
        let q0 = damped_lag_psd(a, cbrt, 0.0);
        assert!(q0 > 1.5 * q, "{q0} vs {q}");
        let consistent = run(q);
        assert!((consistent - 1.0).abs() < 0.05, "damped: {consistent}");
        let undamped = run(q0);
        assert!(undamped < 0.85, "undamped: {undamped}");
    }

    /// `damping_is_finite` is never wrong: wherever it says so, every row of
    /// `DampingCoefficients::damping` is finite — 200 000 seeded draws of ν, the coefficients
    /// and the σs log-uniform up to and beyond the bound (10⁻³⁰⁰…10⁶⁰, either sign), the
    /// special values (0, NaN, ±∞, subnormals) among them, the σs also zero or negative. It
    /// must also say so for every draw plainly within the bound, or it would save nothing.
    #[test]
    fn damping_is_finite_never_claims_wrongly() {
        use rand::Rng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        let special = [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            1e-310,
            5e-324,
        ];
        let value = |rng: &mut rand_chacha::ChaCha8Rng, hi: f64| -> f64 {
            if rng.gen_range(0..40) == 0 {
                return special[rng.gen_range(0..special.len())];
            }
            let m = 10f64.powf(rng.gen_range(-300.0..hi));
            if rng.gen_bool(0.5) {
                -m
            } else {
                m
            }
        };
        let base = Vehicle::mmt300().damping;
        let (mut claimed, mut plains) = (0u32, 0u32);
        for k in 0..200_000u32 {
            // a third near the bound from either side, the rest over the ordinary range too
            let hi = if k % 3 == 0 { 31.0 } else { 60.0 };
            let mut d = base;
            d.k_axial = value(&mut rng, hi);
            d.k_lateral = value(&mut rng, hi);
            d.fin_lift = value(&mut rng, hi);
            d.fin_x = value(&mut rng, hi);
            for i in 0..3 {
                d.rot_linear[i] = value(&mut rng, hi);
                d.rot_quadratic[i] = value(&mut rng, hi);
                d.drag_sigma[i] = if k % 2 == 0 { 0.0 } else { value(&mut rng, hi) };
            }
            d.fin_speed_sigma = if k % 4 < 2 { 0.0 } else { value(&mut rng, hi) };
            let nu: [f64; 6] = std::array::from_fn(|_| value(&mut rng, hi));
            let v1 = Vector3::new(nu[0], nu[1], nu[2]);
            let v2 = Vector3::new(nu[3], nu[4], nu[5]);
            let plain = nu
                .iter()
                .chain([d.k_axial, d.k_lateral, d.fin_lift, d.fin_x].iter())
                .chain(d.rot_linear.iter())
                .chain(d.rot_quadratic.iter())
                .chain(d.drag_sigma.iter())
                .chain([d.fin_speed_sigma].iter())
                .all(|x| x.is_finite() && x.abs() <= 1e29);
            if damping_is_finite(&d, nu) {
                claimed += 1;
                let out = d.damping(&v1, &v2);
                assert!(
                    out.iter().all(|x| x.is_finite()),
                    "ν {nu:?}, {d:?}: {out:?}"
                );
            } else {
                assert!(!plain, "ν {nu:?}, {d:?} plainly within the bound");
            }
            plains += u32::from(plain);
        }
        assert!(
            plains > 10_000 && claimed >= plains,
            "{claimed} claimed, {plains} plain"
        );
        // the vehicle's own coefficients at ordinary speeds
        let mut d = base;
        d.drag_sigma = [0.02, 0.01, 0.005];
        d.fin_speed_sigma = 0.03;
        assert!(damping_is_finite(&d, [1.5, -0.1, 0.05, 0.01, -0.02, 0.03]));
    }

    /// The mismatch bound with D(ν_r)ν_r left out where its term is +0 is the bound with D
    /// evaluated, bit for bit (a NaN for a NaN): 20 000 seeded steps of the MMT-300's filter model (ν, the
    /// rotation's rows, the current and F's damping columns drawn, one value in fifty NaN or
    /// ±∞ or huge), with the damping error zero (the paper mission's), +0.1 and −0.0 (not
    /// +0: evaluated), the drag's and the stabilisers' σ off and on.
    #[test]
    fn the_mismatch_bound_without_the_damping_is_the_bound_with_it() {
        use rand::Rng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(29);
        let mut vehicle = Vehicle::mmt300();
        let mut cn = CommandNoise {
            enabled: true,
            control_rate: 50.0,
            thrust_error: 0.05,
            mass_error: [1.0, 2.0, 2.0, 0.1, 0.2, 0.2],
            coriolis_error: [1.0, 1.5, 0.5, 0.1, 0.2, 0.1],
            restoring_error: [2.0, 0.1, 0.1, 0.2],
            water_sigma: [0.01, 0.01, 0.005],
            ..CommandNoise::default()
        };
        let mut noise = ProcessNoise::new(&vehicle, ProcessKind::Vehicle, &cn);
        noise.command(
            &[10.0, -5.0, 3.0, 8.0, -2.0, 1.0],
            &Vector6::new(20.0, -1.0, 3.0, 0.1, -0.5, 0.7),
        );
        let odd = [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e200, -1e300];
        let draw = |rng: &mut rand_chacha::ChaCha8Rng, scale: f64| -> f64 {
            if rng.gen_range(0..50) == 0 {
                odd[rng.gen_range(0..odd.len())]
            } else {
                scale * rng.gen_range(-1.0..1.0)
            }
        };
        let mut skipped = 0u32;
        for k in 0..20_000u32 {
            cn.damping_error = [0.0, 0.1, -0.0][k as usize % 3];
            vehicle.damping.drag_sigma = if k % 2 == 0 {
                [0.0; 3]
            } else {
                [0.02, 0.01, 0.005]
            };
            vehicle.damping.fin_speed_sigma = if k % 4 < 2 { 0.0 } else { 0.03 };
            let mut f = SMatrix::<f64, 12, 12>::zeros();
            for i in 0..3 {
                for j in 0..3 {
                    f[(i, 6 + j)] = draw(&mut rng, 1.0);
                }
            }
            for i in 0..6 {
                for j in 0..3 {
                    f[(6 + i, 6 + j)] = draw(&mut rng, 2.0);
                }
            }
            let x = State12::from_fn(|_, _| draw(&mut rng, 2.0));
            let next = State12::from_fn(|i, _| x[i] + draw(&mut rng, 0.01));
            let current = Vector3::new(draw(&mut rng, 0.5), draw(&mut rng, 0.5), 0.0);
            let step = Step {
                f: &f,
                x: &x,
                next: &next,
                current: &current,
                dt: 0.01,
            };
            let fast = noise.mismatch_acceleration_with::<true>(&cn, &vehicle, &step);
            let full = noise.mismatch_acceleration_with::<false>(&cn, &vehicle, &step);
            // (a NaN's sign and payload are the instruction order's, not the value's)
            let bits = |a: [f64; 6]| a.map(|v| if v.is_nan() { None } else { Some(v.to_bits()) });
            assert_eq!(bits(fast), bits(full), "step {k}: {fast:?} vs {full:?}");
            skipped +=
                u32::from(cn.damping_error.to_bits() == 0 && fast.iter().all(|a| a.is_finite()));
        }
        assert!(skipped > 3_000, "{skipped}");
    }

    /// `below_damped_lag_psd` is never wrong: wherever it says t lies below the damped lag
    /// PSD, `t.min(damped_lag_psd(..))` is t bit for bit — 400 000 seeded draws, log-uniform
    /// over 10⁻¹⁸⁰…10¹⁸⁰ in a and t's ratio to the lag PSD over 10⁻⁸…10⁸ (and right at it,
    /// within 10⁻⁵), with λ over ±10⁻³…10⁴ and zero, ∛(4r) over 10⁻⁶⁰…10⁶⁰, and the special
    /// values (0, NaN, ±∞, subnormals) among them. It must also say so where t is plainly
    /// below (ratio ≤ 0.999 with every value in the normal range: each such draw), or it would
    /// save nothing.
    #[test]
    fn below_damped_lag_psd_never_claims_wrongly() {
        use rand::Rng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let special = [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            -1.0,
            1e-310,
            5e-324,
            f64::MAX,
        ];
        let log =
            |rng: &mut rand_chacha::ChaCha8Rng, lo: f64, hi: f64| 10f64.powf(rng.gen_range(lo..hi));
        let (mut claimed, mut plains) = (0u32, 0u32);
        for k in 0..400_000u32 {
            let a = log(&mut rng, -180.0, 180.0);
            let cbrt = log(&mut rng, -60.0, 60.0);
            let lambda = match k % 4 {
                0 => 0.0,
                1 => -log(&mut rng, -3.0, 4.0),
                _ => log(&mut rng, -3.0, 4.0),
            };
            let d = damped_lag_psd(a, cbrt, lambda);
            let ratio = if k % 3 == 0 {
                1.0 - log(&mut rng, -16.0, -5.0)
            } else {
                log(&mut rng, -8.0, 8.0)
            };
            let mut t = d * ratio;
            let (mut a, mut cbrt, mut lambda) = (a, cbrt, lambda);
            match k % 97 {
                0 => t = special[(k / 97) as usize % special.len()],
                1 => a = special[(k / 97) as usize % special.len()],
                2 => cbrt = special[(k / 97) as usize % special.len()],
                3 => lambda = special[(k / 97) as usize % special.len()],
                _ => {}
            }
            // plainly below, every product of the test in the normal range
            let plain = k % 97 > 3
                && ratio <= 0.999
                && [d, t * t, 4.0 * a * a * a * a]
                    .iter()
                    .all(|v| v.is_normal());
            if below_damped_lag_psd(t, a, cbrt, lambda) {
                claimed += 1;
                let full = t.min(damped_lag_psd(a, cbrt, lambda));
                assert_eq!(
                    full.to_bits(),
                    t.to_bits(),
                    "t {t:e}, a {a:e}, ∛(4r) {cbrt:e}, λ {lambda:e}: {full:e}"
                );
            } else {
                assert!(
                    !plain,
                    "t {t:e} plainly below {d:e} (a {a:e}, ∛(4r) {cbrt:e}, λ {lambda:e})"
                );
            }
            plains += u32::from(plain);
        }
        assert!(
            plains > 10_000 && claimed >= plains,
            "{claimed} claimed, {plains} plain"
        );
    }
}
