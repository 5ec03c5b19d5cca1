//! The one process model both filter modes share: eq. (6) of the paper, η̇ = J(η)ν (eq. 5)
//! and ν̇ from the vehicle model with the known thruster forces τ = T(code)·u (eqs. 4, 8–11),
//! its Jacobian F = ∂f/∂x, and the covariance prediction P ← Φ P Φᵀ + Q_d.
//!
//! The Jacobian is structured: the kinematic rows (η̇) are analytic and exact at every step;
//! the hydrodynamic rows (ν̇) are the closed form [`Vehicle::dynamics_jacobian`] (C(ν)ν and
//! D(ν)ν are polynomial in ν, g(η) trigonometric; checked against central differences),
//! refreshed every `jacobian_period` seconds because they change slowly; the bias states are decoupled first-order Gauss–Markov processes.
//! The filter does not know the water current: it passes zero and covers the mismatch with Q.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::config::{CommandNoise, NavConfig, ProcessKind};
use super::mismatch::{MismatchColumns, FACTORS};
use super::process_noise::{ProcessNoise, Step};
use crate::angle::wrap_pi;
use crate::state::State12;
use crate::vehicle::kinematics::{
    eta_dot, euler_rate, floored_cos, rotation, rotation_partials, EulerTrig,
};
use crate::vehicle::Vehicle;

/// η̇ = J(η)ν, eq. (5), with the vehicle model's R_zyx and T(Θ).
pub fn kinematics(x: &State12) -> Vector6<f64> {
    kinematics_with(x, &EulerTrig::new(x[3], x[4], x[5]))
}

/// [`kinematics`] with the sines and cosines of x's Euler angles given.
fn kinematics_with(x: &State12, trig: &EulerTrig) -> Vector6<f64> {
    let v = Vector3::new(x[6], x[7], x[8]);
    let w = Vector3::new(x[9], x[10], x[11]);
    let (p, a) = eta_dot(trig, &v, &w);
    Vector6::new(p.x, p.y, p.z, a.x, a.y, a.z)
}

/// ∂η̇/∂x (6 × 12), analytic: columns φ, θ, ψ and ν are the only non-zero ones.
pub fn kinematics_jacobian(x: &State12) -> SMatrix<f64, 6, 12> {
    let mut j = SMatrix::<f64, 6, 12>::zeros();
    write_kinematics_jacobian(&mut j, x, &EulerTrig::new(x[3], x[4], x[5]));
    j
}

/// Writes the non-zero entries of ∂η̇/∂x (columns φ, θ, ψ and ν) into the first six rows of
/// `j` (whose other entries are left as they are: zero in a fresh matrix), from the sines and
/// cosines `trig` of x's Euler angles.
fn write_kinematics_jacobian<const R: usize>(
    j: &mut SMatrix<f64, R, 12>,
    x: &State12,
    trig: &EulerTrig,
) {
    let (sf, cf) = trig.phi;
    let (st, ct) = trig.theta;
    let v = Vector3::new(x[6], x[7], x[8]);
    let w = Vector3::new(x[9], x[10], x[11]);
    let [d_phi, d_theta, d_psi] = rotation_partials(trig);
    let c = floored_cos(ct);
    let tt = st / c;
    let sec2 = 1.0 / (c * c);
    let dt_phi = Matrix3::new(0.0, cf * tt, -sf * tt, 0.0, -sf, -cf, 0.0, cf / c, -sf / c);
    let dt_theta = Matrix3::new(
        0.0,
        sf * sec2,
        cf * sec2,
        0.0,
        0.0,
        0.0,
        0.0,
        sf * st * sec2,
        cf * st * sec2,
    );
    let cols = [d_phi * v, d_theta * v, d_psi * v];
    for (k, col) in cols.iter().enumerate() {
        j.fixed_view_mut::<3, 1>(0, 3 + k).copy_from(col);
    }
    j.fixed_view_mut::<3, 1>(3, 3).copy_from(&(dt_phi * w));
    j.fixed_view_mut::<3, 1>(3, 4).copy_from(&(dt_theta * w));
    j.fixed_view_mut::<3, 3>(0, 6).copy_from(&rotation(trig));
    j.fixed_view_mut::<3, 3>(3, 9).copy_from(&euler_rate(trig));
}

/// Largest |θ| the filter keeps, rad (85°): the Euler-angle kinematics of eq. (5) are
/// singular at ±90°, which the MMT-300 never reaches.
pub const MAX_PITCH: f64 = 85.0 * std::f64::consts::PI / 180.0;

/// Largest variance kept per navigation state [x y z φ θ ψ u v w p q r]: beyond these the
/// filter knows nothing anyway, and unbounded growth (absurd inputs, long gaps) would make P
/// numerically indefinite.
pub const MAX_VARIANCE: [f64; 12] = [
    1e8, 1e8, 1e8, 10.0, 10.0, 10.0, 1e4, 1e4, 1e4, 1e2, 1e2, 1e2,
];

/// Keeps the state inside the Euler-angle chart (φ, ψ wrapped, θ clamped to [`MAX_PITCH`])
/// and P bounded by [`MAX_VARIANCE`] (bias states by `bias_caps`) through the congruence
/// P ← D P D, D = diag(min(1, √(cap/P_ii))), which keeps P symmetric positive definite.
///
/// Returns true when P met its caps (every variance positive and at most its cap) and was
/// left as it was; false when it was rescaled or a state reset (a rescaled variance can
/// still be an ulp above its cap, so false says nothing of P on return).
pub fn condition<const N: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    bias_caps: &SVector<f64, N>,
) -> bool {
    keep_in_chart(x);
    // the common case (every variance positive and within its cap) answered first, without
    // a branch per state ([`within_caps`]); which check failed only when one did. The
    // branchy per-state form with the cap chosen by index was ≈ 530 instructions per call
    // for N = 33, called after every update and prediction (≈ 6 % of the default cycle).
    if within_caps(p, bias_caps) {
        return true;
    }
    let cap = |i: usize| {
        if i < 12 {
            MAX_VARIANCE[i]
        } else {
            bias_caps[i]
        }
    };
    let mut any = false;
    let mut bad = false;
    for i in 0..N {
        let v = p[(i, i)];
        any |= !(v <= cap(i));
        bad |= !(v > 0.0);
    }
    if any {
        let mut d = SVector::<f64, N>::from_element(1.0);
        for i in 0..N {
            let v = p[(i, i)];
            if !(v <= cap(i)) {
                d[i] = if v.is_finite() {
                    (cap(i) / v).sqrt()
                } else {
                    0.0
                };
            }
        }
        for c in 0..N {
            for r in 0..N {
                p[(r, c)] *= d[r] * d[c];
            }
        }
    }
    if any || bad {
        // a variance lost to rounding (Q = 0 lets P lose rank) or to a non-finite value:
        // decouple that state with a tiny positive variance, which keeps P semi-definite
        for i in 0..N {
            if !(p[(i, i)] > 0.0) || !p[(i, i)].is_finite() {
                for j in 0..N {
                    p[(i, j)] = 0.0;
                    p[(j, i)] = 0.0;
                }
                p[(i, i)] = RESET_VARIANCE;
            }
        }
    }
    false
}

/// The state's part of [`condition`] alone: φ and ψ wrapped, θ clamped to [`MAX_PITCH`]
/// (what a measurement update that leaves P within its caps needs,
/// `TightFilter::fuse_tracked`).
#[inline(always)]
pub fn keep_in_chart<const N: usize>(x: &mut SVector<f64, N>) {
    x[3] = wrap_pi(x[3]);
    x[4] = x[4].clamp(-MAX_PITCH, MAX_PITCH);
    x[5] = wrap_pi(x[5]);
}

/// True when every variance P_ii is positive and at most its cap ([`MAX_VARIANCE`] on the
/// navigation states, `bias_caps` beyond; NaN fails): the common case of [`condition`], one
/// loop per kind of cap so that neither chooses its cap by a branch (the compiler pairs the
/// compares in vectors).
///
/// Through [`within_caps_avx`] where the CPU has AVX2 (the same verdict: a property test
/// checks both against each other); the portable form is the reference.
#[inline(always)]
fn within_caps<const N: usize>(p: &SMatrix<f64, N, N>, bias_caps: &SVector<f64, N>) -> bool {
    #[cfg(target_arch = "x86_64")]
    if super::update::avx2() {
        // SAFETY: the CPU supports AVX2, hence AVX (checked at run time just above).
        return unsafe { within_caps_avx(p, bias_caps) };
    }
    within_caps_portable(p, bias_caps)
}

/// [`within_caps`] in baseline x86-64 (SSE2) code: the compiler pairs the compares, then
/// packs every pair's mask down to bytes for one test (≈ 250 instructions a call for N = 37,
/// ≈ 4 % of the default cycle: `condition` runs after every update and prediction).
#[inline(always)]
fn within_caps_portable<const N: usize>(
    p: &SMatrix<f64, N, N>,
    bias_caps: &SVector<f64, N>,
) -> bool {
    let ps = p.as_slice();
    let nav = N.min(12);
    let mut ok = true;
    for (i, c) in MAX_VARIANCE.iter().enumerate().take(nav) {
        let v = ps[i * (N + 1)];
        ok &= (v > 0.0) & (v <= *c);
    }
    for (i, c) in bias_caps.as_slice().iter().enumerate().skip(nav) {
        let v = ps[i * (N + 1)];
        ok &= (v > 0.0) & (v <= *c);
    }
    ok
}

/// [`within_caps`] with AVX vectors: the diagonal four variances to a register (scalar
/// loads: they are N + 1 apart), compared with the four caps (`MAX_VARIANCE` below 12 and
/// `bias_caps` from 12, a multiple of four: no group straddles the two), the verdicts
/// and-ed as masks and tested once (ordered compares: NaN fails both, as `>` and `<=` do;
/// −0 is not > 0). The same verdict as [`within_caps_portable`] in about a third of its
/// instructions.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn within_caps_avx<const N: usize>(
    p: &SMatrix<f64, N, N>,
    bias_caps: &SVector<f64, N>,
) -> bool {
    use std::arch::x86_64::{
        _mm256_and_pd, _mm256_cmp_pd, _mm256_loadu_pd, _mm256_movemask_pd, _mm256_set_pd,
        _mm256_setzero_pd, _CMP_GT_OQ, _CMP_LE_OQ,
    };
    const { assert!(MAX_VARIANCE.len().is_multiple_of(4)) };
    let ps = p.as_slice();
    let caps = bias_caps.as_slice();
    let d = |i: usize| ps[i * (N + 1)];
    let zero = _mm256_setzero_pd();
    let mut ok = _mm256_cmp_pd::<_CMP_LE_OQ>(zero, zero);
    let whole = N / 4 * 4;
    for i in (0..whole).step_by(4) {
        let v = _mm256_set_pd(d(i + 3), d(i + 2), d(i + 1), d(i));
        let c = if i < MAX_VARIANCE.len() {
            // SAFETY: i + 4 ≤ 12 = MAX_VARIANCE.len() (i is a multiple of four below 12)
            unsafe { _mm256_loadu_pd(MAX_VARIANCE.as_ptr().add(i)) }
        } else {
            // SAFETY: i + 4 ≤ whole ≤ N = caps.len()
            unsafe { _mm256_loadu_pd(caps.as_ptr().add(i)) }
        };
        let inside = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GT_OQ>(v, zero),
            _mm256_cmp_pd::<_CMP_LE_OQ>(v, c),
        );
        ok = _mm256_and_pd(ok, inside);
    }
    let mut all = _mm256_movemask_pd(ok) == 0b1111;
    for i in whole..N {
        let v = d(i);
        let c = if i < MAX_VARIANCE.len() {
            MAX_VARIANCE[i]
        } else {
            caps[i]
        };
        all &= (v > 0.0) & (v <= c);
    }
    all
}

/// The variance given to a state whose variance was lost to rounding.
pub const RESET_VARIANCE: f64 = 1e-12;

/// The shared process model with its cached hydrodynamic Jacobian block.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Process {
    vehicle: Vehicle,
    kind: ProcessKind,
    jacobian_period: f64,
    /// ∂ν̇/∂x, 6 × 12, last refreshed `dyn_age` seconds ago.
    dyn_jacobian: SMatrix<f64, 6, 12>,
    dyn_age: f64,
    dyn_valid: bool,
    /// ∂ν̇/∂[c_N, c_E, c_D], 6 × 3, refreshed with `dyn_jacobian` (the third column couples
    /// the default mode's vertical-current state, `tight::VERTICAL_CURRENT`).
    current_jac: SMatrix<f64, 6, 3>,
    /// The whole F of the last linearisation, kept so that each prediction rewrites only its
    /// kinematic rows in place (the hydrodynamic rows when `dyn_jacobian` is refreshed, the
    /// structural zeros never) instead of building, copying and returning 12 × 12. Derived
    /// from the fields above and `x`, so not serialized: a restored process has
    /// `f_synced` false and copies `dyn_jacobian` in at its next linearisation.
    #[serde(skip, default = "SMatrix::zeros")]
    f: SMatrix<f64, 12, 12>,
    /// `f`'s hydrodynamic rows hold `dyn_jacobian`.
    #[serde(skip)]
    f_synced: bool,
    /// The process noise on ν from the commanded thrust ([`super::process_noise`]).
    noise: ProcessNoise,
    /// The mismatch factors' columns ∂ν̇/∂k ([`super::mismatch`]).
    mismatch: MismatchColumns,
    /// The last default-mode prediction's stabilizer remainder ([`Process::set_fin_remainder`]).
    #[serde(skip, default = "Vector6::zeros")]
    fin_remainder: Vector6<f64>,
}

impl Process {
    /// A process model over `vehicle` (ignored for [`ProcessKind::ConstantVelocity`]).
    pub fn new(vehicle: Vehicle, kind: ProcessKind, jacobian_period: f64) -> Self {
        let noise = ProcessNoise::new(&vehicle, kind, &CommandNoise::default());
        let mismatch = MismatchColumns::new(&vehicle);
        Self {
            vehicle,
            kind,
            jacobian_period,
            dyn_jacobian: SMatrix::zeros(),
            dyn_age: 0.0,
            dyn_valid: false,
            current_jac: SMatrix::zeros(),
            f: SMatrix::zeros(),
            f_synced: false,
            noise,
            mismatch,
            fin_remainder: Vector6::zeros(),
        }
    }

    /// The same process with the process noise from the commanded thrust of `cn` (the
    /// filter's [`NavConfig::command_noise`](super::config::NavConfig)).
    pub fn with_command_noise(mut self, cn: &CommandNoise) -> Self {
        self.noise = ProcessNoise::new(&self.vehicle, self.kind, cn);
        self
    }

    /// Body forces τ for the commanded thruster codes ([`Process::thrust`]), and the thrust
    /// noise at those forces for the process noise ([`ProcessNoise::command`]; taken only when
    /// τ is finite, as the navigator takes τ).
    pub fn command(&mut self, codes: &[f64; 6]) -> Vector6<f64> {
        match self.kind {
            ProcessKind::Vehicle => {
                let th = &self.vehicle.thrusters;
                let forces: [f64; 6] = std::array::from_fn(|i| th.force(codes[i]));
                // the product of Thrusters::tau, the same bits as Process::thrust
                let tau = th.unit * Vector6::from(forces);
                if tau.iter().all(|v| v.is_finite()) {
                    self.noise.command(&forces, &tau);
                }
                tau
            }
            ProcessKind::ConstantVelocity => Vector6::zeros(),
        }
    }

    /// Forgets the command for the process noise ([`ProcessNoise::expire`]); τ is the
    /// caller's and stays as it was.
    pub fn expire_command(&mut self) {
        self.noise.expire();
    }

    /// The process noise's state ([`ProcessNoise`]).
    pub fn noise(&self) -> &ProcessNoise {
        &self.noise
    }

    /// The white process-noise PSD on [u v w p q r] for one prediction step
    /// ([`ProcessNoise::body_psd`]): from the commanded thrust when it applies, `cfg`'s
    /// constant values otherwise.
    pub fn body_noise(
        &mut self,
        cfg: &NavConfig,
        f: &SMatrix<f64, 12, 12>,
        x: &State12,
        next: &State12,
        current: &Vector3<f64>,
        dt: f64,
    ) -> [f64; 6] {
        let step = Step {
            f,
            x,
            next,
            current,
            dt,
        };
        self.noise.body_psd(cfg, &self.vehicle, &step)
    }

    /// The Jacobian F of the last [`Process::linearise_and_propagate`] (what it returned).
    pub fn last_jacobian(&self) -> &SMatrix<f64, 12, 12> {
        &self.f
    }

    /// [`Process::body_noise`] with F the last [`Process::linearise_and_propagate`]'s (read
    /// in place: the default mode's prediction needs no copy of it).
    pub fn body_noise_last(
        &mut self,
        cfg: &NavConfig,
        x: &State12,
        next: &State12,
        current: &Vector3<f64>,
        dt: f64,
    ) -> [f64; 6] {
        let step = Step {
            f: &self.f,
            x,
            next,
            current,
            dt,
        };
        self.noise.body_psd(cfg, &self.vehicle, &step)
    }

    /// ∂ν̇/∂k of the model-mismatch factors for one prediction step ([`super::mismatch`]):
    /// zero without a vehicle model.
    pub fn mismatch_columns(
        &self,
        f: &SMatrix<f64, 12, 12>,
        x: &State12,
        next: &State12,
        tau: &Vector6<f64>,
        current: &Vector3<f64>,
        dt: f64,
    ) -> SMatrix<f64, 6, FACTORS> {
        if self.kind != ProcessKind::Vehicle {
            return SMatrix::zeros();
        }
        let step = Step {
            f,
            x,
            next,
            current,
            dt,
        };
        self.mismatch.columns(&self.vehicle, &step, tau)
    }

    /// The mismatch factors' rate correction and Jacobian to all orders at the estimate `dk`
    /// = k̂ − 1, from the first-order columns `j` ([`MismatchColumns::all_orders`]).
    pub fn mismatch_all_orders(
        &self,
        j: &SMatrix<f64, 6, FACTORS>,
        dk: &nalgebra::SVector<f64, FACTORS>,
    ) -> (nalgebra::Vector6<f64>, SMatrix<f64, 6, FACTORS>) {
        self.mismatch.all_orders(j, dk)
    }

    /// Gives the commanded-thrust noise the mismatch factors' estimate `dk` = k̂ − 1 (order
    /// thrust, damping, added mass, mass): the truth's force error scales with k_T and acts
    /// through the truth's masses ([`ProcessNoise::set_factors`]).
    pub fn set_mismatch_estimate(&mut self, dk: &nalgebra::SVector<f64, FACTORS>) {
        let scale = self.mismatch.mass_scale(dk);
        self.noise.set_factors(1.0 + dk[0], &scale);
    }

    /// Sets the σ of the relative surge speed under which the vehicle model's stabilizer
    /// |u_r| is statistically linearised ([`DampingCoefficients::fin_speed_sigma`]; 0: the
    /// exact |u_r|). The default-mode filter sets it from its covariance before each
    /// prediction step; a restored process starts at 0 until then (not serialized).
    ///
    /// [`DampingCoefficients::fin_speed_sigma`]: crate::vehicle::damping::DampingCoefficients::fin_speed_sigma
    pub fn set_fin_speed_sigma(&mut self, sigma: f64) {
        self.vehicle.damping.fin_speed_sigma = sigma;
    }

    /// Sets the σ of the relative velocity [u_r, v_r, w_r] under which the vehicle model's
    /// quadratic drag is statistically linearised ([`DampingCoefficients::drag_sigma`]; 0:
    /// the exact x|x|) and whose remainder the per-step process noise carries
    /// ([`ProcessNoise::body_psd`]). Set by the default-mode filter before each prediction
    /// step; a restored process starts at 0 until then (not serialized).
    ///
    /// [`DampingCoefficients::drag_sigma`]: crate::vehicle::damping::DampingCoefficients::drag_sigma
    pub fn set_drag_sigma(&mut self, sigma: [f64; 3]) {
        self.vehicle.damping.drag_sigma = sigma;
    }

    /// Records the stabilizers' linearisation remainder of the last default-mode prediction
    /// ([`tight::filter_fin_remainder`](super::tight::filter_fin_remainder): the noise vector g, Q = g·gᵀ·dt;
    /// zero when there was none) for a smoother's recorder. Not serialized.
    pub fn set_fin_remainder(&mut self, g: Vector6<f64>) {
        self.fin_remainder = g;
    }

    /// The last prediction's remainder noise vector ([`Process::set_fin_remainder`]).
    pub fn fin_remainder(&self) -> Vector6<f64> {
        self.fin_remainder
    }

    /// The vehicle model in use.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// Body forces τ for thruster codes, eqs. (4), (8)–(11); zero without a vehicle model.
    pub fn thrust(&self, codes: &[f64; 6]) -> Vector6<f64> {
        match self.kind {
            ProcessKind::Vehicle => self.vehicle.thrust(codes),
            ProcessKind::ConstantVelocity => Vector6::zeros(),
        }
    }

    /// ẋ of eq. (6) with the water current `current` (NED; zero when not estimated). With
    /// the vehicle model this is one [`Vehicle::derivative`] call, whose kinematic rows are
    /// [`kinematics`] (the same products in the same order: one set of trigonometric calls
    /// per evaluation instead of two); a non-finite ν̇ is replaced by zero as in `dynamics`.
    pub fn f(&self, x: &State12, tau: &Vector6<f64>, current: &Vector3<f64>) -> State12 {
        self.f_with(x, &EulerTrig::new(x[3], x[4], x[5]), tau, current)
    }

    /// [`Process::f`] with the sines and cosines of x's Euler angles given.
    #[inline]
    fn f_with(
        &self,
        x: &State12,
        trig: &EulerTrig,
        tau: &Vector6<f64>,
        current: &Vector3<f64>,
    ) -> State12 {
        match self.kind {
            ProcessKind::Vehicle => {
                let mut out = self.vehicle.derivative_with(x, trig, tau, current);
                if !out.fixed_rows::<6>(6).iter().all(|v| v.is_finite()) {
                    out.fixed_rows_mut::<6>(6).fill(0.0);
                }
                out
            }
            ProcessKind::ConstantVelocity => {
                let mut out = State12::zeros();
                out.fixed_rows_mut::<6>(0)
                    .copy_from(&kinematics_with(x, trig));
                out
            }
        }
    }

    /// Integrates the state over `dt` with Heun's method (two evaluations of eq. 6), ψ wrapped.
    /// The second stage's sines and cosines come from the first stage's by angle addition
    /// ([`EulerTrig::stepped`]).
    pub fn propagate(
        &self,
        x: &State12,
        tau: &Vector6<f64>,
        current: &Vector3<f64>,
        dt: f64,
    ) -> State12 {
        self.propagate_with(x, &EulerTrig::new(x[3], x[4], x[5]), tau, current, dt)
    }

    /// [`Process::propagate`] with the sines and cosines of x's Euler angles given (those of
    /// Heun's first stage; the second stage's, at x + k₁·dt, follow from them by angle
    /// addition, [`EulerTrig::stepped`], as in the simulator's RK4 stages: a few ulps from
    /// `sin_cos`'s values, not the same bits).
    #[inline]
    fn propagate_with(
        &self,
        x: &State12,
        trig: &EulerTrig,
        tau: &Vector6<f64>,
        current: &Vector3<f64>,
        dt: f64,
    ) -> State12 {
        let k1 = self.f_with(x, trig, tau, current);
        let x1 = x + k1 * dt;
        let trig1 = trig.stepped([x[3], x[4], x[5]], [x1[3], x1[4], x1[5]]);
        let k2 = self.f_with(&x1, &trig1, tau, current);
        let mut out = x + (k1 + k2) * (0.5 * dt);
        out[5] = wrap_pi(out[5]);
        out
    }

    /// One prediction step of the state: the Jacobian F at `x` ([`Process::jacobian`]) and
    /// the state propagated over `dt` ([`Process::propagate`]), the same values as those two
    /// calls, with one set of sines and cosines of x's Euler angles for the kinematic rows
    /// of F and Heun's first stage instead of one each.
    pub fn linearise_and_propagate(
        &mut self,
        x: &State12,
        tau: &Vector6<f64>,
        current: &Vector3<f64>,
        dt: f64,
    ) -> (&SMatrix<f64, 12, 12>, State12) {
        self.linearise_and_propagate_at(x, &EulerTrig::new(x[3], x[4], x[5]), tau, current, dt)
    }

    /// [`Process::linearise_and_propagate`] with the sines and cosines of x's Euler angles
    /// given (the default-mode step has them already: `tight::StepAttitude`).
    pub fn linearise_and_propagate_at(
        &mut self,
        x: &State12,
        trig: &EulerTrig,
        tau: &Vector6<f64>,
        current: &Vector3<f64>,
        dt: f64,
    ) -> (&SMatrix<f64, 12, 12>, State12) {
        self.linearise(x, trig, tau, current, dt, false);
        let next = self.propagate_with(x, trig, tau, current, dt);
        (&self.f, next)
    }

    /// Refreshes the hydrodynamic Jacobian block if it is older than `jacobian_period` (or
    /// unconditionally with `force`), then returns the full 12 × 12 F at `x`. The sensitivity
    /// of ν̇ to the current's north and east components is [`Process::current_jacobian`].
    pub fn jacobian(
        &mut self,
        x: &State12,
        tau: &Vector6<f64>,
        current: &Vector3<f64>,
        dt: f64,
        force: bool,
    ) -> SMatrix<f64, 12, 12> {
        self.linearise(
            x,
            &EulerTrig::new(x[3], x[4], x[5]),
            tau,
            current,
            dt,
            force,
        );
        self.f
    }

    /// [`Process::jacobian`] into `self.f`, with the sines and cosines of x's Euler angles
    /// given.
    #[inline]
    fn linearise(
        &mut self,
        x: &State12,
        trig: &EulerTrig,
        tau: &Vector6<f64>,
        current: &Vector3<f64>,
        dt: f64,
        force: bool,
    ) {
        self.dyn_age += dt;
        if self.kind == ProcessKind::Vehicle
            && (force || !self.dyn_valid || self.dyn_age >= self.jacobian_period)
        {
            self.dyn_jacobian = self.dynamics_jacobian(x, tau, current);
            self.dyn_age = 0.0;
            self.dyn_valid = true;
            self.f_synced = false;
        }
        write_kinematics_jacobian(&mut self.f, x, trig);
        if !self.f_synced {
            // zero without the vehicle model (and before the first refresh)
            self.f
                .fixed_view_mut::<6, 12>(6, 0)
                .copy_from(&self.dyn_jacobian);
            self.f_synced = true;
        }
    }

    /// ∂ẋ/∂[c_N, c_E] (12 × 2; rows 6..12 only), refreshed with the hydrodynamic block.
    pub fn current_jacobian(&self) -> SMatrix<f64, 12, 2> {
        let mut g = SMatrix::<f64, 12, 2>::zeros();
        g.fixed_view_mut::<6, 2>(6, 0)
            .copy_from(&self.current_jac.fixed_view::<6, 2>(0, 0));
        g
    }

    /// ∂ν̇/∂c_D, the sensitivity of the body accelerations to the vertical water velocity
    /// (the third column of [`Vehicle::dynamics_jacobian`]'s current block), refreshed with
    /// the hydrodynamic block: the coupling of the default mode's vertical-current state
    /// ([`tight::apply_vertical_current`](super::tight::apply_vertical_current)).
    pub fn vertical_current_jacobian(&self) -> Vector6<f64> {
        self.current_jac.column(2).into_owned()
    }

    /// ∂ν̇/∂x and ∂ν̇/∂[c_N, c_E, c_D] in closed form ([`Vehicle::dynamics_jacobian`]; τ enters
    /// additively, so it does not appear), zero where the model is not finite (as
    /// [`Process::f`] zeroes a non-finite ν̇).
    ///
    /// The finiteness test folds over the two matrices' slices (no early exit): the chained
    /// matrix iterators it replaces cost about ten instructions an element at each refresh,
    /// and the verdict is the same (all 90 elements finite).
    fn dynamics_jacobian(
        &mut self,
        x: &State12,
        _tau: &Vector6<f64>,
        current: &Vector3<f64>,
    ) -> SMatrix<f64, 6, 12> {
        let (j, jc) = self.vehicle.dynamics_jacobian(x, current);
        let finite = |m: &[f64]| m.iter().fold(true, |all, v| all & v.is_finite());
        if finite(j.as_slice()) & finite(jc.as_slice()) {
            self.current_jac = jc;
            j
        } else {
            self.current_jac = SMatrix::zeros();
            SMatrix::zeros()
        }
    }
}

/// The F′ and G′ whose first-order transition I + F′·dt (with the coupling G′·dt) is the
/// Jacobian of one Heun step of the mean ([`Process::propagate`]) to its order:
/// F′ = F + F·F·dt/2 and G′ = G + F·G·dt/2, i.e. Φ = I + F·dt + F²·dt²/2 and
/// Φ_G = G·dt + F·G·dt²/2 (the Heun step x + dt/2·(f(x) + f(x + dt·f(x))) differentiated,
/// with F at the intermediate point taken as F at x, as the step's one linearisation is; the
/// current c is held over the step). The default mode's prediction
/// ([`TightFilter::predict`](super::tight::TightFilter::predict)), its smoother's
/// transition and the filter-model bound use it; paper mode keeps the first-order I + F·dt.
///
/// Why: the mean is second order, and a first-order Φ misstates a stiff mode's damping.
/// Roll is one (MMT-300: ∂ṗ/∂φ = −63 s⁻², ∂ṗ/∂p = −3.1 s⁻¹, ω·dt = 0.16 at 50 Hz):
/// det(I + F·dt) of its 2 × 2 block is 1 − d·dt + ω²·dt² = 0.963 against the true
/// e^{−d·dt} = 0.940, so P's roll decayed at 1.9 s⁻¹ instead of 3.1 s⁻¹ and its stationary
/// P_p, ∝ q/d, was 1.65× the process's; with Φ to second order the determinant is 0.9395
/// (3.12 s⁻¹). Measured on field.toml (20 runs, after 20 s, `RUNS=20 cargo test --release
/// -p auvnav-model --test field_state_consistency -- --ignored --nocapture`): φ error ÷ σ
/// 0.70–0.74 → 0.89–0.95 per window, p 0.68–0.73 → 0.86–0.87, the other states within 0.03;
/// with a truth whose only disturbance is the thrust noise (whose PSD on p the filter's Q
/// matches to 7 %, `rate_noise_budget`) φ and p were at 0.77 with the first-order Φ.
///
/// F's position columns are zero (nothing depends on position), and so are F′'s: only
/// columns 3..12 of the product are formed (9 × 9 × 12 multiply-adds; G′ 9 × 2 × 12).
/// Compiled twice, the AVX2 copy taken where the CPU has it (`update::with_avx2`: the
/// 12-row columns are three 4-wide vectors instead of six 2-wide ones; separate multiplies
/// and adds in both copies, no FMA: the same bits).
pub fn heun_linearisation(
    f: &SMatrix<f64, 12, 12>,
    g: &SMatrix<f64, 12, 2>,
    dt: f64,
) -> (SMatrix<f64, 12, 12>, SMatrix<f64, 12, 2>) {
    /// [`heun_linearisation_body`] as a kernel compiled twice (portable and AVX2).
    struct Body<'a>(&'a SMatrix<f64, 12, 12>, &'a SMatrix<f64, 12, 2>, f64);
    impl super::update::Kernel for Body<'_> {
        type Out = (SMatrix<f64, 12, 12>, SMatrix<f64, 12, 2>);
        #[inline(always)]
        fn run(self) -> Self::Out {
            heun_linearisation_body(self.0, self.1, self.2)
        }
    }
    super::update::with_avx2(Body(f, g, dt))
}

/// [`heun_linearisation`]'s arithmetic (one copy for both builds), column by column through
/// [`heun_column`] (the copy the covariance prediction with the Heun step computes in place,
/// [`predict_covariance_heun_upper_live`]).
#[inline(always)]
fn heun_linearisation_body(
    f: &SMatrix<f64, 12, 12>,
    g: &SMatrix<f64, 12, 2>,
    dt: f64,
) -> (SMatrix<f64, 12, 12>, SMatrix<f64, 12, 2>) {
    let h = 0.5 * dt;
    let mut f2 = *f;
    let mut g2 = *g;
    for c in 3..12 {
        let col = heun_column(f, &column12(f.as_slice(), c), h, 0);
        f2.as_mut_slice()[c * 12..c * 12 + 12].copy_from_slice(&col);
    }
    for c in 0..2 {
        let col = heun_column(f, &column12(g.as_slice(), c), h, 0);
        g2.as_mut_slice()[c * 12..c * 12 + 12].copy_from_slice(&col);
    }
    (f2, g2)
}

/// Column `c` of a column-major matrix of 12 rows (`s` its elements).
#[inline(always)]
fn column12(s: &[f64], c: usize) -> Col12 {
    let mut v: Col12 = [0.0; 12];
    v.copy_from_slice(&s[c * 12..c * 12 + 12]);
    v
}

/// v + Σ_{k=3..12} F[:, k]·(v_k·h), the terms in increasing k: column c of F′ = F + F·F·h
/// for v = F[:, c], of G′ = G + F·G·h for v = G[:, c] (h = dt/2, [`heun_linearisation`];
/// F's position columns are zero, so k starts at 3), without the terms k whose bit is set
/// in `zero`: v_k is a structural zero there (`F_ZERO_ROWS`, `G_ZERO_ROWS`; 0 for the dense
/// product). The one copy of the Heun columns' arithmetic.
#[inline(always)]
fn heun_column(f: &SMatrix<f64, 12, 12>, v: &Col12, h: f64, zero: u16) -> Col12 {
    debug_assert!(
        (3..12).all(|k| zero >> k & 1 == 0 || v[k] == 0.0),
        "a structural zero that is not zero"
    );
    let fs = f.as_slice();
    let mut acc = *v;
    for k in 3..12 {
        if zero >> k & 1 == 1 {
            continue;
        }
        let a = v[k] * h;
        let fk = &fs[k * 12..k * 12 + 12];
        for r in 0..12 {
            acc[r] += fk[r] * a;
        }
    }
    acc
}

/// P ← Φ P Φᵀ + Q_d for an N-state filter whose first 12 states follow eq. (6) (Φ_nn =
/// I + F·dt for the F given: the default mode gives [`heun_linearisation`]'s F′) and whose remaining states are independent Gauss–Markov processes with decay
/// factors `decay`, except that the navigation states may be driven by two of them
/// (`coupling` = (G, first index): Φ[0..12, i..i+2] = G·dt — the water current). Exploits
/// that block structure: the 12 navigation rows of Φ P column by column (F has zero
/// position columns, so 9 columns of F·dt and the two of G·dt), written straight back into
/// the bias columns scaled by their decay; the navigation block as T·Φᵀ over its upper
/// triangle only (it is symmetric), mirrored; the bias block as decay·P·decay. Q_d is
/// diagonal (`qd`). Only the upper triangle of P and its navigation block (both triangles
/// of the first 12 rows and columns) are read — what the default mode's updates keep
/// current, [`update_upper`](super::update::update_upper) — and all of P is written, so P
/// comes out exactly symmetric whatever the rest of its lower triangle held
/// ([`predict_covariance_upper`] writes only what it reads).
///
/// The sums run in another order than the dense Φ P Φᵀ + Q's (and the upper triangle is
/// mirrored instead of both triangles averaged), so the result differs from it by rounding
/// only. The loops run over fixed 12-element columns. For more than the 12 navigation
/// states (the default mode's augmented filter), the products of Φ P and of its navigation
/// block with Φᵀ are accumulated by fused multiply–adds (`f64::mul_add`, one rounding a term
/// instead of two; the Heun columns of F′ and the bias block's products are not fused):
/// against the separate multiplies and adds a departure by rounding only, callgrind
/// `cycle_ab cycle tight 20` 58.08 M → 54.93 M (−5.4 %), the 300 s missions' position
/// estimates moved by at most 7.1e-14 m (`cycle_ab dump field|paper tight 1`). Paper mode's
/// 12 states keep the separate ones (their own AVX2 copy, without FMA): fused, its
/// instructions fell by 0.2 % only, and an earlier session measured the fused chains (9–11
/// dependent terms a column) slower in time there.
/// An AVX2 and FMA copy is taken when the CPU has both; the portable copy makes the same
/// fused operations through the library's `fma`, so the two give the same bits (tested).
pub fn predict_covariance<const N: usize>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    dispatch::<N, N, true, false>(p, f, coupling, dt, decay, qd);
}

/// [`predict_covariance`] writing only what it reads: the upper triangle of P and its
/// navigation block, the layout the default mode's updates keep current
/// ([`update_upper`](super::update::update_upper)); the rest of the strict lower triangle
/// is left as it was (stale). The same values in the elements written, without the
/// strided stores of the mirror (the bias rows: about 430 of the 32-state prediction's
/// elements).
pub fn predict_covariance_upper<const N: usize>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    dispatch::<N, N, false, false>(p, f, coupling, dt, decay, qd);
}

/// [`predict_covariance_upper`] over the leading `L` states: the states `L..N` must be off
/// (uncoupled: their rows and columns of P zero off the diagonal, decay 1, Q 0, not the
/// coupling's), as the default mode's vertical-current and mismatch states are while their
/// σ is 0 (`tight::live`). Bit-identical to [`predict_covariance_upper`]: for an off column
/// c its navigation rows are d_c·(0 + Σ F·dt·0) = +0, its bias rows 0·d_r·d_c = +0 and its
/// variance P_cc·1·1 + 0, the values it holds; the loops skip those columns.
pub fn predict_covariance_upper_live<const N: usize, const L: usize>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    const { assert!(12 <= L && L <= N) };
    if coupling.is_some_and(|(_, i0)| i0 + 2 > L) {
        // a coupling beyond the live states (not the default mode's): the whole prediction
        return predict_covariance_upper(p, f, coupling, dt, decay, qd);
    }
    dispatch::<N, L, false, false>(p, f, coupling, dt, decay, qd);
}

/// [`predict_covariance_upper_live`] with Φ to the Heun step's order: from the plain F and
/// G of the step, the transition of [`heun_linearisation`]'s F′ = F + F·F·dt/2 and
/// G′ = G + F·G·dt/2 — the default mode's prediction, without F′ and G′ as matrices: the
/// prediction computes the nine columns of F′·dt and the two of G′·dt it reads straight
/// into its own arrays, inside its AVX2 copy, where the separate step built two matrices
/// (1.3 KB) and moved them through three copies before this read them (≈ 2 % of the default
/// cycle's instructions, callgrind).
///
/// Value-identical to [`heun_linearisation`] followed by [`predict_covariance_upper_live`]
/// with its F′ and G′ (every element `==`), not bit-identical: the Heun products here leave
/// out the terms F_rk·(v_k·h) whose v_k = F_kc (G_kc) is a structural zero of the model —
/// the attitude rates' independence of ψ and ν₁, T(Θ)'s zeros, the current's absence from
/// the kinematic rows (21 of the 99 column terms; `F_ZERO_ROWS`, `G_ZERO_ROWS`). Each left-out
/// product is ±0 exactly: F is finite (its kinematic rows from a finite x̂ and the floored
/// cos θ, its dynamics block zeroed by the process model where not finite, the damping
/// factor's rows added only when finite) and a finite number times ±0 is ±0; no FMA in the
/// Heun product, so every other operation rounds as before, and adding ±0 to a sum changes
/// nothing unless the sum is itself zero — then at most its sign (in round-to-nearest a
/// sum is −0 only when every term is a zero). From F′ on the prediction, the updates and the
/// rest of the cycle only add, subtract, multiply (fused or not), compare and take square roots of P, the
/// gain and x̂ — all of which map operands equal in value to results equal in value — and
/// divide only by quantities tested positive first (the update's pivots, the σs of ν_r,
/// `condition`'s variances above their cap) or not derived from P (dt, ranges above 1 mm,
/// the floored cos θ); nothing in the cycle applies atan2, copysign, `signum` or a sign test
/// to them. So a zero whose sign differs stays a zero of that sign, where only a serialized
/// state's bytes could show it. The four `cycle_ab` dumps (`field|paper tight 1`, `paper
/// paper 1`, `field paper 7`) came out byte-equal; a property test checks the two forms
/// value for value, with decoupled states and signed zeros where such differences arise.
pub fn predict_covariance_heun_upper_live<const N: usize, const L: usize>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    const { assert!(12 <= L && L <= N) };
    if coupling.is_some_and(|(_, i0)| i0 + 2 > L) {
        // a coupling beyond the live states (not the default mode's): the whole prediction
        return dispatch::<N, N, false, true>(p, f, coupling, dt, decay, qd);
    }
    dispatch::<N, L, false, true>(p, f, coupling, dt, decay, qd);
}

/// The AVX2 copy where the CPU has it, the portable one otherwise; `LOWER`: also
/// write the strict lower triangle outside the navigation block; `HEUN`: `f` and the
/// coupling's G are the plain ones, Φ is built from [`heun_linearisation`]'s F′ and G′.
#[inline(always)]
fn dispatch<const N: usize, const L: usize, const LOWER: bool, const HEUN: bool>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    /// [`predict_covariance_kernel`] as a kernel compiled twice (portable and vector).
    struct Body<'a, const N: usize, const L: usize, const LOWER: bool, const HEUN: bool> {
        p: &'a mut SMatrix<f64, N, N>,
        f: &'a SMatrix<f64, 12, 12>,
        coupling: Option<(&'a SMatrix<f64, 12, 2>, usize)>,
        dt: f64,
        decay: &'a SVector<f64, N>,
        qd: &'a SVector<f64, N>,
    }
    impl<const N: usize, const L: usize, const LOWER: bool, const HEUN: bool> super::update::Kernel
        for Body<'_, N, L, LOWER, HEUN>
    {
        type Out = ();
        #[inline(always)]
        fn run(self) {
            predict_covariance_kernel::<N, L, LOWER, HEUN>(
                self.p,
                self.f,
                self.coupling,
                self.dt,
                self.decay,
                self.qd,
            );
        }
    }
    let k = Body::<N, L, LOWER, HEUN> {
        p,
        f,
        coupling,
        dt,
        decay,
        qd,
    };
    if N > 12 {
        // the augmented filter's fused accumulations ([`predict_covariance`])
        super::update::with_avx2_fma(k)
    } else {
        // paper mode's 12 states: no FMA, the same roundings as the portable copy
        super::update::with_avx2(k)
    }
}

/// Per column c of F, the rows k (bit k) where F_kc is a structural zero of the model, which
/// the default mode's Heun product skips ([`predict_covariance_heun_upper_live`] says why
/// that changes no value):
/// eq. (5)'s kinematic rows are written by `write_kinematics_jacobian` only where J(η)ν
/// depends on the state — the attitude rates Θ̇ = T(Θ)ω not on ψ or the linear velocities,
/// θ̇ and ψ̇ not on p (T(Θ)'s literal 0s), θ̇'s ∂/∂θ the product of ∂T/∂θ's zero row with ω
/// (±0) — and nothing else writes them. Only rows 3..12 are read (the Heun product's k
/// starts at 3: F's position columns are zero).
const F_ZERO_ROWS: [u16; 12] = {
    let mut z = [0u16; 12];
    let att = 0b111 << 3;
    // ψ, u, v, w: no attitude rate depends on them
    z[5] = att;
    z[6] = att;
    z[7] = att;
    z[8] = att;
    // θ: θ̇'s row of ∂T/∂θ is zero; p: T(Θ)'s column p is (1, 0, 0)
    z[4] = 1 << 4;
    z[9] = 0b11 << 4;
    z
};

/// The rows of G (∂ẋ/∂[c_N, c_E], `Process::current_jacobian`) that are zero: the
/// kinematic rows 0..6 (the current enters ν̇ only).
const G_ZERO_ROWS: u16 = 0b11_1111;

/// Column `C` of F′·dt: [`heun_column`] of F's column `C` with its structural zeros `Z`
/// (`F_ZERO_ROWS[C]`), times dt.
#[inline(always)]
fn heun_fd<const C: usize, const Z: u16>(f: &SMatrix<f64, 12, 12>, h: f64, dt: f64) -> Col12 {
    let fc = heun_column(f, &column12(f.as_slice(), C), h, Z);
    let mut out: Col12 = [0.0; 12];
    for r in 0..12 {
        out[r] = fc[r] * dt;
    }
    out
}

/// One column of 12 navigation rows.
type Col12 = [f64; 12];

/// acc + a·b, fused (one rounding) or not: the prediction's accumulations
/// ([`predict_covariance`] says which are fused).
#[inline(always)]
fn mac(fused: bool, acc: f64, a: f64, b: f64) -> f64 {
    if fused {
        a.mul_add(b, acc)
    } else {
        acc + a * b
    }
}

/// acc ← acc + s·v, element by element.
#[inline(always)]
fn axpy12(fused: bool, acc: &mut Col12, s: f64, v: &Col12) {
    for r in 0..12 {
        acc[r] = mac(fused, acc[r], s, v[r]);
    }
}

/// Column `c` of the navigation rows of Φ P: P[0..12, c] + Σ_k F·dt[:, k+3] P[k+3, c]
/// + G·dt (rows i0, i0 + 1 of P at column c, gathered in `grow`).
#[inline(always)]
fn phi_p_column(
    fused: bool,
    col: &[f64],
    fd: &[Col12; 9],
    coupled: Option<(&[Col12; 2], [f64; 2])>,
) -> Col12 {
    let mut acc: Col12 = [0.0; 12];
    acc.copy_from_slice(&col[..12]);
    for (k, fk) in fd.iter().enumerate() {
        axpy12(fused, &mut acc, col[k + 3], fk);
    }
    if let Some((gd, g)) = coupled {
        axpy12(fused, &mut acc, g[0], &gd[0]);
        axpy12(fused, &mut acc, g[1], &gd[1]);
    }
    acc
}

/// The portable prediction with the plain Φ = I + F·dt (the tests' handle on the portable
/// copy).
#[cfg(test)]
#[inline(always)]
pub(crate) fn predict_covariance_body<const N: usize, const L: usize, const LOWER: bool>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    predict_covariance_kernel::<N, L, LOWER, false>(p, f, coupling, dt, decay, qd);
}

/// The prediction's arithmetic, one copy for every form (`HEUN`: Φ from F′ and G′,
/// [`predict_covariance_heun_upper_live`]).
#[inline(always)]
pub(crate) fn predict_covariance_kernel<
    const N: usize,
    const L: usize,
    const LOWER: bool,
    const HEUN: bool,
>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    let h = 0.5 * dt;
    // the augmented filter's products fused, paper mode's 12 states' not
    // ([`predict_covariance`])
    let fused = N > 12;
    // Φ = [[I + F·dt, G·dt at columns i0, i0+1], [0, diag(decay)]]; F has zero columns
    // x, y, z (nothing depends on position), so only columns 3..12 of F contribute.
    let mut gd = [[0.0f64; 12]; 2];
    // the states L..N are off ([`predict_covariance_upper_live`]): left as they are
    let i0 = match coupling {
        Some((g, i0)) if i0 + 2 <= L && i0 >= 12 => {
            for (k, gk) in gd.iter_mut().enumerate() {
                if HEUN {
                    let gc = heun_column(f, &column12(g.as_slice(), k), h, G_ZERO_ROWS);
                    for r in 0..12 {
                        gk[r] = gc[r] * dt;
                    }
                } else {
                    for r in 0..12 {
                        gk[r] = g[(r, k)] * dt;
                    }
                }
            }
            i0
        }
        _ => usize::MAX,
    };
    let coupled = i0 != usize::MAX;
    // only the upper triangle of P and its navigation block are read (an update may have
    // left the rest of the lower triangle stale, see `update_upper`); every element is
    // written, so P leaves exactly symmetric. Rows i0, i0 + 1 are gathered from the upper
    // triangle first (the bias columns' navigation rows are overwritten below).
    let mut grow = [[0.0f64; L]; 2];
    if coupled {
        let ps = p.as_slice();
        for (k, gk) in grow.iter_mut().enumerate() {
            // P_rc from the upper triangle (`update::upper`): left of the diagonal it is
            // column r's element c, one contiguous copy; from the diagonal on, row r of the
            // columns c ≥ r (a test per element, as `upper` read them, was ≈ 3 instructions
            // an element of the 64)
            let r = i0 + k;
            let (left, right) = gk.split_at_mut(r);
            left.copy_from_slice(&ps[r * N..r * N + r]);
            for (v, col) in right.iter_mut().zip(ps[r * N..].chunks_exact(N)) {
                *v = col[r];
            }
        }
    }
    let g_at = |c: usize| coupled.then(|| (&gd, [grow[0][c], grow[1][c]]));
    // columns 3..12 of F·dt (of F′·dt with `HEUN`)
    let mut fd = [[0.0f64; 12]; 9];
    // (the plain form element by element from F: through a copy of each column, as the
    // Heun form reads it, paper mode's prediction took 3.6 % more instructions)
    if HEUN {
        // one call per column with its structural zeros constants (`F_ZERO_ROWS`)
        fd = [
            heun_fd::<3, { F_ZERO_ROWS[3] }>(f, h, dt),
            heun_fd::<4, { F_ZERO_ROWS[4] }>(f, h, dt),
            heun_fd::<5, { F_ZERO_ROWS[5] }>(f, h, dt),
            heun_fd::<6, { F_ZERO_ROWS[6] }>(f, h, dt),
            heun_fd::<7, { F_ZERO_ROWS[7] }>(f, h, dt),
            heun_fd::<8, { F_ZERO_ROWS[8] }>(f, h, dt),
            heun_fd::<9, { F_ZERO_ROWS[9] }>(f, h, dt),
            heun_fd::<10, { F_ZERO_ROWS[10] }>(f, h, dt),
            heun_fd::<11, { F_ZERO_ROWS[11] }>(f, h, dt),
        ];
    } else {
        // column k + 3 of F is contiguous: one slice per column (through the matrix's
        // checked index, element by element, these 108 products were ≈ 330 scalar
        // instructions a paper-mode prediction, callgrind)
        let fs = f.as_slice();
        for (fk, col) in fd.iter_mut().zip(fs[36..].chunks_exact(12)) {
            for (o, v) in fk.iter_mut().zip(col) {
                *o = v * dt;
            }
        }
    }
    // T = Φ_top P (rows 0..12 of Φ P), column by column; the bias rows of Φ P are not needed
    // (the bias columns of P' follow from T by symmetry, the bias block is decay·P·decay).
    // Rows 0..12 of column c are in the upper triangle for c ≥ 12, in the navigation block
    // for c < 12. The navigation columns and the coupled ones are kept for T Φᵀ.
    let mut t = [[0.0f64; 12]; 12];
    let mut tg = [[0.0f64; 12]; 2];
    for (c, tc) in t.iter_mut().enumerate() {
        *tc = phi_p_column(fused, &p.as_slice()[c * N..c * N + 12], &fd, g_at(c));
    }
    // the bias columns: the navigation rows of P' are d_c T[:, c], written over the rows of
    // P they were computed from (no other column reads them: rows i0, i0 + 1 were gathered),
    // mirrored into row c; then the bias block (d_r d_c) P_rc from the upper triangle,
    // written to both triangles
    for c in 12..L {
        let dc = decay[c];
        let tc = phi_p_column(fused, &p.as_slice()[c * N..c * N + 12], &fd, g_at(c));
        if coupled && (c == i0 || c == i0 + 1) {
            tg[c - i0] = tc;
        }
        for (v, t) in p.as_mut_slice()[c * N..c * N + 12].iter_mut().zip(&tc) {
            *v = dc * t;
        }
    }
    // the bias block, then the mirror into row c (`LOWER`) and Q_d's diagonal, one call per
    // column with its index a literal: inside the loop above each column's run of c − 11
    // elements was a vector loop of run-time length (its set-up, an overlap check and a
    // scalar remainder: ≈ 730 instructions of the default prediction, callgrind); here each
    // run is straight-line code. No other column reads these elements (the loop above
    // reads rows 0..12 only), so the order between the two passes changes no value
    // the decay factors as a local copy: read through the kernel's reference LLVM cannot
    // tell them apart from P's elements, and left the straight-line runs scalar
    let mut dl = [0.0f64; N];
    dl.copy_from_slice(decay.as_slice());
    macro_rules! bias_columns {
        ($($c:literal)*) => {
            $(bias_block_column::<N, L, LOWER, $c>(p, &dl, qd);)*
        };
    }
    const { assert!(L <= 40) };
    bias_columns!(12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39);
    // navigation block, upper triangle: P'[0..=j, j] = T[:, j] + Σ_k Φ[j, k] T[:, k] over
    // the non-identity part of row j of Φ, over whole groups of four rows (the rows beyond
    // j of the last group are written too and overwritten by the mirror below)
    let gt = coupled.then_some((&gd, &tg));
    for j in 0..4 {
        store_nav_column::<N, 4>(fused, p, j, &t, &fd, gt);
    }
    for j in 4..8 {
        store_nav_column::<N, 8>(fused, p, j, &t, &fd, gt);
    }
    for j in 8..12 {
        store_nav_column::<N, 12>(fused, p, j, &t, &fd, gt);
    }
    // the upper triangle mirrored: exactly symmetric
    for c in 0..12 {
        for r in (c + 1)..12 {
            p[(r, c)] = p[(c, r)];
        }
        p[(c, c)] += qd[c];
    }
}

/// Column `C` of the prediction's bias block (nothing for C ≥ L): rows 12..=C scaled by
/// d_r d_c (each element P_rc·(d_r·d_c), the product as before), mirrored into row C with
/// `LOWER` (the whole column 0..=C, its navigation rows already written), then Q_d's
/// diagonal element added. A fixed count of contiguous rows (vectorised without a loop).
#[inline(always)]
fn bias_block_column<const N: usize, const L: usize, const LOWER: bool, const C: usize>(
    p: &mut SMatrix<f64, N, N>,
    decay: &[f64; N],
    qd: &SVector<f64, N>,
) {
    if C >= L {
        return;
    }
    let dc = decay[C];
    let bias = &mut p.as_mut_slice()[C * N + 12..C * N + C + 1];
    for (v, d) in bias.iter_mut().zip(&decay[12..=C]) {
        *v *= d * dc;
    }
    if LOWER {
        for r in 0..=C {
            p[(C, r)] = p[(r, C)];
        }
    }
    p[(C, C)] += qd[C];
}

/// The first `ROWS` rows (0..=j and the rest of their group of four) of column j of the
/// navigation block of Φ P Φᵀ (T = Φ_top P), written to column j of P: a fixed count of
/// contiguous rows, so that the column stays in registers.
#[inline(always)]
fn store_nav_column<const N: usize, const ROWS: usize>(
    fused: bool,
    p: &mut SMatrix<f64, N, N>,
    j: usize,
    t: &[Col12; 12],
    fd: &[Col12; 9],
    coupled: Option<(&[Col12; 2], &[Col12; 2])>,
) {
    let mut col = [0.0f64; ROWS];
    col.copy_from_slice(&t[j][..ROWS]);
    // without a test for the zeros of row j (a branch per term costs more than the
    // multiply-adds it would save; a zero term adds exactly nothing)
    for (k, fk) in fd.iter().enumerate() {
        let a = fk[j];
        let tk = &t[k + 3];
        for r in 0..ROWS {
            col[r] = mac(fused, col[r], a, tk[r]);
        }
    }
    if let Some((gd, tg)) = coupled {
        for (gk, tk) in gd.iter().zip(tg) {
            let a = gk[j];
            for r in 0..ROWS {
                col[r] = mac(fused, col[r], a, tk[r]);
            }
        }
    }
    p.as_mut_slice()[j * N..j * N + ROWS].copy_from_slice(&col);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`condition`]'s covariance part in its straightforward form (the cap chosen per
    /// state, any and bad found by one pass): what the fast path must reproduce.
    fn condition_reference<const N: usize>(p: &mut SMatrix<f64, N, N>, caps: &SVector<f64, N>) {
        let cap = |i: usize| if i < 12 { MAX_VARIANCE[i] } else { caps[i] };
        let any = (0..N).any(|i| !(p[(i, i)] <= cap(i)));
        let bad = (0..N).any(|i| !(p[(i, i)] > 0.0));
        if any {
            let d = SVector::<f64, N>::from_fn(|i, _| {
                let v = p[(i, i)];
                match (v <= cap(i), v.is_finite()) {
                    (true, _) => 1.0,
                    (false, true) => (cap(i) / v).sqrt(),
                    (false, false) => 0.0,
                }
            });
            for c in 0..N {
                for r in 0..N {
                    p[(r, c)] *= d[r] * d[c];
                }
            }
        }
        if any || bad {
            for i in 0..N {
                if !(p[(i, i)] > 0.0) || !p[(i, i)].is_finite() {
                    for j in 0..N {
                        p[(i, j)] = 0.0;
                        p[(j, i)] = 0.0;
                    }
                    p[(i, i)] = RESET_VARIANCE;
                }
            }
        }
    }

    #[test]
    fn condition_matches_its_straightforward_form() {
        const N: usize = 33;
        let caps = SVector::<f64, N>::from_fn(|i, _| 0.5 + i as f64);
        let base = SMatrix::<f64, N, N>::from_fn(|r, c| {
            if r == c {
                0.25
            } else {
                0.01 / (1.0 + (r + c) as f64)
            }
        });
        // (state, variance): inside every cap, above a navigation cap, above a bias cap,
        // zero, negative, NaN, +∞, and two at once
        let cases: [&[(usize, f64)]; 9] = [
            &[],
            &[(3, 11.0)],
            &[(20, 30.0)],
            &[(7, 0.0)],
            &[(14, -1e-9)],
            &[(25, f64::NAN)],
            &[(1, f64::INFINITY)],
            &[(0, 2e8), (32, 0.0)],
            &[(11, MAX_VARIANCE[11]), (12, caps[12])],
        ];
        for case in cases {
            let mut p = base;
            for &(i, v) in case {
                p[(i, i)] = v;
            }
            let mut want = p;
            condition_reference(&mut want, &caps);
            let before = p;
            let mut x = SVector::<f64, N>::zeros();
            let met = condition(&mut x, &mut p, &caps);
            for (a, b) in p.iter().zip(want.iter()) {
                assert_eq!(a.to_bits(), b.to_bits(), "case {case:?}");
            }
            // the verdict: met exactly for the first and last cases (inside every cap, and
            // at two caps exactly), and then P is untouched
            assert_eq!(
                met,
                case.is_empty() || case.len() == 2 && case[0].0 == 11,
                "{case:?}"
            );
            if met {
                assert!(p
                    .iter()
                    .zip(before.iter())
                    .all(|(a, b)| a.to_bits() == b.to_bits()));
            }
        }
    }

    /// A covariance of `N` states with the diagonal `diag` (the rest a small pattern) and
    /// the caps `caps`, for [`within_caps`]'s two forms.
    fn caps_case<const N: usize>(
        diag: &[f64],
        caps: &[f64],
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let p = SMatrix::<f64, N, N>::from_fn(|r, c| {
            if r == c {
                diag[r]
            } else {
                0.01 / (1.0 + (r + c) as f64)
            }
        });
        (p, SVector::<f64, N>::from_fn(|i, _| caps[i]))
    }

    /// The variance a (kind, u) pick stands for against cap `c`: inside (u·c, u > 0), at
    /// the cap, one ulp above it, far above, zero of either sign, negative, NaN, +∞, the
    /// smallest subnormal.
    fn caps_pick(kind: usize, u: f64, c: f64) -> f64 {
        match kind {
            0 => c * u.max(1e-300),
            1 => c,
            2 => c.next_up(),
            3 => 2.0 * c + 1.0,
            4 => 0.0,
            5 => -0.0,
            6 => -u - 1e-12,
            7 => f64::NAN,
            8 => f64::INFINITY,
            _ => f64::from_bits(1),
        }
    }

    /// [`within_caps`] (the AVX copy where the CPU has it) gives [`within_caps_portable`]'s
    /// verdict for the filters' sizes (12, 37) and sizes with a tail (6, 13, 38), over
    /// diagonals inside every cap with up to three picks at or beyond an edge, and caps
    /// with up to two that are zero, negative, NaN or +∞.
    fn check_caps<const N: usize>(
        base: &[(f64, f64)],
        picks: &[(usize, usize, f64)],
        cap_picks: &[(usize, usize)],
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        let mut caps: Vec<f64> = base.iter().take(N).map(|&(c, _)| c).collect();
        for &(i, k) in cap_picks {
            caps[i % N] = [0.0, -1.0, f64::NAN, f64::INFINITY][k];
        }
        let cap = |i: usize| if i < 12 { MAX_VARIANCE[i] } else { caps[i] };
        let mut diag: Vec<f64> = (0..N).map(|i| cap(i) * base[i].1).collect();
        for &(i, kind, u) in picks {
            diag[i % N] = caps_pick(kind, u, cap(i % N));
        }
        let (p, c) = caps_case::<N>(&diag, &caps);
        proptest::prop_assert_eq!(within_caps(&p, &c), within_caps_portable(&p, &c));
        Ok(())
    }

    /// A state, thrust and horizontal current from a proptest draw: `xs[..12]` the state,
    /// `xs[12..18]` τ.
    fn step_inputs(xs: &[f64], current: (f64, f64)) -> (State12, Vector6<f64>, Vector3<f64>) {
        (
            State12::from_fn(|i, _| xs[i]),
            Vector6::new(xs[12], xs[13], xs[14], xs[15], xs[16], xs[17]),
            Vector3::new(current.0, current.1, 0.0),
        )
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]
        #[test]
        fn within_caps_has_one_verdict_on_every_path(
            base in proptest::collection::vec((1e-14f64..1e4, 1e-6f64..=1.0), 38),
            picks in proptest::collection::vec((0usize..38, 0usize..10, 0.0f64..1.0), 0..=3),
            cap_picks in proptest::collection::vec((12usize..38, 0usize..4), 0..=2),
        ) {
            check_caps::<12>(&base, &picks, &[])?;
            check_caps::<37>(&base, &picks, &cap_picks)?;
            check_caps::<6>(&base, &picks, &[])?;
            check_caps::<13>(&base, &picks, &cap_picks)?;
            check_caps::<38>(&base, &picks, &cap_picks)?;
        }
    }

    fn sample() -> State12 {
        State12::from_column_slice(&[
            3.0, -2.0, 12.0, 0.1, -0.2, 0.7, 1.2, 0.1, -0.05, 0.02, -0.03, 0.04,
        ])
    }

    #[test]
    fn rotation_matches_reference_value() {
        // hand-computed reference: R_zyx(0.1, −0.2, 0.3)
        let r = rotation(&EulerTrig::new(0.1, -0.2, 0.3));
        let want = Matrix3::new(
            0.936293, -0.312992, -0.159345, 0.289629, 0.944702, -0.153792, 0.198669, 0.097843,
            0.97517,
        );
        assert!((r - want).abs().max() < 1e-6, "{r}");
    }

    #[test]
    fn kinematic_jacobian_matches_finite_differences() {
        let x = sample();
        let j = kinematics_jacobian(&x);
        for c in 0..12 {
            let h = 1e-6;
            let mut xp = x;
            let mut xm = x;
            xp[c] += h;
            xm[c] -= h;
            let d = (kinematics(&xp) - kinematics(&xm)) / (2.0 * h);
            for r in 0..6 {
                assert!(
                    (j[(r, c)] - d[r]).abs() < 1e-7,
                    "({r},{c}) {} vs {}",
                    j[(r, c)],
                    d[r]
                );
            }
        }
    }

    /// The hydrodynamic block against the forward differences the process model used before
    /// The hydrodynamic block and the current's columns are zeroed together when any of the
    /// 90 elements is not finite (NaN, +inf or -inf, in the state's or the current's
    /// columns), and kept when all are finite: the slices' fold gives the verdict of the
    /// element-by-element test it replaced.
    #[test]
    fn a_non_finite_dynamics_jacobian_is_zeroed_with_its_current_columns() {
        let tau = Vector6::new(20.0, 1.0, -2.0, 0.1, 0.5, -0.3);
        let current = Vector3::new(0.15, -0.1, 0.02);
        let mut proc = Process::new(Vehicle::mmt300(), ProcessKind::Vehicle, 0.1);
        let f = proc.jacobian(&sample(), &tau, &current, 0.02, true);
        assert!(f.fixed_view::<6, 12>(6, 0).iter().any(|v| *v != 0.0));
        assert!(proc.current_jacobian().iter().any(|v| *v != 0.0));
        assert!(proc.vertical_current_jacobian().iter().any(|v| *v != 0.0));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for (i, c) in [(6, current), (9, current), (0, Vector3::new(bad, 0.0, 0.0))] {
                let mut x = sample();
                if i > 0 {
                    x[i] = bad;
                }
                let f = proc.jacobian(&x, &tau, &c, 0.02, true);
                assert!(
                    f.fixed_view::<6, 12>(6, 0).iter().all(|v| *v == 0.0),
                    "{bad} at {i}"
                );
                assert!(proc.current_jacobian().iter().all(|v| *v == 0.0));
                assert!(proc.vertical_current_jacobian().iter().all(|v| *v == 0.0));
            }
        }
    }

    /// the closed form (the straightforward reference), at a state with a current.
    #[test]
    fn hydrodynamic_jacobian_matches_forward_differences() {
        let x = sample();
        let tau = Vector6::new(20.0, 1.0, -2.0, 0.1, 0.5, -0.3);
        let current = Vector3::new(0.15, -0.1, 0.0);
        let mut proc = Process::new(Vehicle::mmt300(), ProcessKind::Vehicle, 0.1);
        let f = proc.jacobian(&x, &tau, &current, 0.02, true);
        let g = proc.current_jacobian();
        let nu_dot = |x: &State12, c: &Vector3<f64>| {
            proc.vehicle()
                .derivative(x, &tau, c)
                .fixed_rows::<6>(6)
                .into_owned()
        };
        let base = nu_dot(&x, &current);
        for c in 0..12 {
            let h = 1e-6 * (1.0 + x[c].abs());
            let mut xp = x;
            xp[c] += h;
            let d = (nu_dot(&xp, &current) - base) / h;
            for r in 0..6 {
                assert!(
                    (f[(6 + r, c)] - d[r]).abs() < 1e-4 * (1.0 + d[r].abs()),
                    "({r},{c})"
                );
            }
        }
        for k in 0..2 {
            let h = 1e-6 * (1.0 + current[k].abs());
            let mut cp = current;
            cp[k] += h;
            let d = (nu_dot(&x, &cp) - base) / h;
            for r in 0..6 {
                assert!(
                    (g[(6 + r, k)] - d[r]).abs() < 1e-4 * (1.0 + d[r].abs()),
                    "c ({r},{k})"
                );
            }
        }
    }

    /// [`heun_linearisation`]'s Φ = I + F′·dt is the linearised model's transition e^{F·dt}
    /// to second order and closer to the Heun step's Jacobian (central differences of
    /// [`Process::propagate`]; the rest is the change of F along the step) than the
    /// first-order I + F·dt, at a moving, rolled and pitched state with every axis commanded
    /// and a current. Measured (largest entry of the difference, F′ against F): e^{F·dt}
    /// 4.2·10⁻³ against 4.3·10⁻², within the third-order term F³dt³/6 (4.3·10⁻³); the Heun
    /// step 1.4·10⁻³ against 4.0·10⁻²; its current columns 3.7·10⁻⁴ against 1.3·10⁻³. On
    /// roll's 2 × 2 block (φ, p) the determinant, the decay of P's roll mode over the step,
    /// is e^{−d·dt} (d = −∂ṗ/∂p) to 4.8·10⁻⁴ with F′ and 2.5·10⁻² off with F.
    #[test]
    fn heun_linearisation_is_the_heun_steps_jacobian() {
        let x = sample();
        let tau = Vector6::new(20.0, 1.0, -2.0, 0.1, 0.5, -0.3);
        let current = Vector3::new(0.15, -0.1, 0.0);
        let dt = 0.02;
        let mut proc = Process::new(Vehicle::mmt300(), ProcessKind::Vehicle, 0.1);
        let f = proc.jacobian(&x, &tau, &current, dt, true);
        let g = proc.current_jacobian();
        let (f2, g2) = heun_linearisation(&f, &g, dt);
        assert!((0..12).all(|r| (0..3).all(|c| f2[(r, c)] == 0.0)));
        let eye = SMatrix::<f64, 12, 12>::identity();
        let (phi1, phi2) = (eye + f * dt, eye + f2 * dt);
        let exact = (f * dt).exp();
        let (e1, e2) = ((phi1 - exact).abs().max(), (phi2 - exact).abs().max());
        // the third-order term F³dt³/6
        let third = (f * f * f).abs().max() * dt.powi(3) / 6.0;
        assert!(
            e2 <= 2.0 * third && e2 < 0.2 * e1,
            "e^(F dt): {e2:e} vs {e1:e} (F³dt³/6 {third:e})"
        );
        // the Heun step's Jacobian, central differences
        let mut jac = SMatrix::<f64, 12, 12>::zeros();
        for c in 0..12 {
            let h = 1e-6 * (1.0 + x[c].abs());
            let (mut xp, mut xm) = (x, x);
            xp[c] += h;
            xm[c] -= h;
            let d = (proc.propagate(&xp, &tau, &current, dt)
                - proc.propagate(&xm, &tau, &current, dt))
                / (2.0 * h);
            jac.set_column(c, &d);
        }
        let (j1, j2) = ((phi1 - jac).abs().max(), (phi2 - jac).abs().max());
        assert!(j2 < 0.2 * j1, "Heun step: {j2:e} vs {j1:e}");
        let mut jc = SMatrix::<f64, 12, 2>::zeros();
        for k in 0..2 {
            let h = 1e-6;
            let (mut cp, mut cm) = (current, current);
            cp[k] += h;
            cm[k] -= h;
            let d =
                (proc.propagate(&x, &tau, &cp, dt) - proc.propagate(&x, &tau, &cm, dt)) / (2.0 * h);
            jc.set_column(k, &d);
        }
        let (c1, c2) = ((g * dt - jc).abs().max(), (g2 * dt - jc).abs().max());
        assert!(c2 < 0.5 * c1, "current: {c2:e} vs {c1:e}");
        // roll's block (φ = 3, p = 9)
        let det = |m: &SMatrix<f64, 12, 12>| m[(3, 3)] * m[(9, 9)] - m[(3, 9)] * m[(9, 3)];
        let decay = (f[(9, 9)] * dt).exp();
        let (r1, r2) = (
            (det(&phi1) / decay - 1.0).abs(),
            (det(&phi2) / decay - 1.0).abs(),
        );
        assert!(r2 < 1e-3 && r1 > 2e-2, "roll: {r2:e} vs {r1:e}");
        eprintln!("e^(F dt) {e2:e} vs {e1:e}; Heun step {j2:e} vs {j1:e}; current {c2:e} vs {c1:e}; roll det {r2:e} vs {r1:e}");
    }

    #[test]
    fn covariance_prediction_equals_dense_product() {
        let x = sample();
        let mut proc = Process::new(Vehicle::mmt300(), ProcessKind::ConstantVelocity, 0.1);
        let f = proc.jacobian(&x, &Vector6::zeros(), &Vector3::zeros(), 0.02, true);
        let mut g = SMatrix::<f64, 12, 2>::zeros();
        g[(6, 0)] = 0.4;
        g[(7, 1)] = -0.3;
        g[(9, 1)] = 0.1;
        let mut p = SMatrix::<f64, 15, 15>::identity() * 0.3;
        p[(0, 13)] = 0.1;
        p[(13, 0)] = 0.1;
        p[(4, 7)] = -0.05;
        p[(7, 4)] = -0.05;
        let decay = SVector::<f64, 15>::from_fn(|i, _| if i < 12 { 1.0 } else { 0.99 });
        let qd = SVector::<f64, 15>::from_element(1e-4);
        let mut phi = SMatrix::<f64, 15, 15>::identity();
        phi.fixed_view_mut::<12, 12>(0, 0)
            .copy_from(&(SMatrix::<f64, 12, 12>::identity() + f * 0.02));
        for i in 12..15 {
            phi[(i, i)] = 0.99;
        }
        phi.fixed_view_mut::<12, 2>(0, 13).copy_from(&(g * 0.02));
        let want = phi * p * phi.transpose() + SMatrix::<f64, 15, 15>::from_diagonal(&qd);
        let mut portable = p;
        // only the upper triangle and the navigation block are read: NaN in the rest of
        // the lower triangle gives the same bits
        let mut stale = p;
        for c in 0..15 {
            for r in crate::nav::update::rows_kept::<15>(c)..15 {
                stale[(r, c)] = f64::NAN;
            }
        }
        predict_covariance(&mut p, &f, Some((&g, 13)), 0.02, &decay, &qd);
        assert!((p - want).abs().max() < 1e-14);
        assert_eq!(p, p.transpose());
        predict_covariance(&mut stale, &f, Some((&g, 13)), 0.02, &decay, &qd);
        assert_eq!(stale, p);
        // the dispatched (AVX2 where available) and the portable paths agree to the bit
        predict_covariance_body::<15, 15, true>(
            &mut portable,
            &f,
            Some((&g, 13)),
            0.02,
            &decay,
            &qd,
        );
        assert_eq!(p, portable);
    }

    /// The F kept between linearisations is not serialized: a restored process rebuilds it
    /// and gives the same F as the one it was saved from, before and after a refresh of
    /// the hydrodynamic rows.
    #[test]
    fn a_restored_process_linearises_as_the_original() {
        let tau = Vector6::new(20.0, 1.0, -2.0, 0.1, 0.5, -0.3);
        let c = Vector3::new(0.1, -0.05, 0.0);
        let mut a = Process::new(Vehicle::mmt300(), ProcessKind::Vehicle, 0.1);
        let mut x = sample();
        for _ in 0..3 {
            let _ = a.linearise_and_propagate(&x, &tau, &c, 0.02);
            x[6] += 0.05;
        }
        let mut b: Process = postcard::from_bytes(&postcard::to_allocvec(&a).unwrap()).unwrap();
        for _ in 0..8 {
            let (fa, na) = a.linearise_and_propagate(&x, &tau, &c, 0.02);
            let fa = *fa;
            let (fb, nb) = b.linearise_and_propagate(&x, &tau, &c, 0.02);
            assert_eq!(fa, *fb);
            assert_eq!(na, nb);
            assert_eq!(a.current_jacobian(), b.current_jacobian());
            // the hydrodynamic rows are there (not the zeros of a fresh matrix)
            assert!(fa.fixed_view::<6, 6>(6, 6).abs().max() > 0.0);
            x = na;
        }
    }

    /// Φ P Φᵀ + Q the straightforward way (dense N × N products), with the element-wise
    /// bound of its rounding error: both it and the structured form sum at most 14 products
    /// per element in each of their two products (12 navigation columns of Φ and the two
    /// coupled ones), so each is within γ₁₄ ≈ 14ε of the exact value per product, relative to
    /// |Φ||P||Φ|ᵀ (Higham, Accuracy and Stability of Numerical Algorithms, §3.5), and the two
    /// within 2·2·14ε of each other; Q enters with one rounding.
    fn dense_reference<const N: usize>(
        p: &SMatrix<f64, N, N>,
        f: &SMatrix<f64, 12, 12>,
        coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
        dt: f64,
        decay: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SMatrix<f64, N, N>) {
        let mut phi = SMatrix::<f64, N, N>::from_diagonal(decay);
        phi.fixed_view_mut::<12, 12>(0, 0)
            .copy_from(&(SMatrix::<f64, 12, 12>::identity() + f * dt));
        if let Some((g, i0)) = coupling {
            phi.fixed_view_mut::<12, 2>(0, i0).copy_from(&(g * dt));
        }
        let q = SMatrix::<f64, N, N>::from_diagonal(qd);
        let want = phi * p * phi.transpose() + q;
        let scale = phi.abs() * p.abs() * phi.abs().transpose() + q.abs();
        (
            want,
            scale * (4.0 * 14.0 * f64::EPSILON) + q.abs() * f64::EPSILON,
        )
    }

    /// A random state, vehicle-model Jacobian (kinematic rows, hydrodynamic block, current
    /// columns) and symmetric positive definite P over `N` states.
    fn random_case<const N: usize>(
        xs: &[f64],
        seed: &[f64],
        current: (f64, f64),
    ) -> (
        SMatrix<f64, N, N>,
        SMatrix<f64, 12, 12>,
        SMatrix<f64, 12, 2>,
    ) {
        let x = State12::from_fn(|i, _| xs[i] * if (3..6).contains(&i) { 0.15 } else { 1.0 });
        let tau = Vector6::new(
            xs[12],
            xs[13],
            xs[14],
            0.1 * xs[15],
            0.1 * xs[16],
            0.1 * xs[17],
        );
        let mut proc = Process::new(Vehicle::mmt300(), ProcessKind::Vehicle, 0.1);
        let c = Vector3::new(current.0, current.1, 0.0);
        let f = proc.jacobian(&x, &tau, &c, 0.02, true);
        let g = proc.current_jacobian();
        let a = SMatrix::<f64, N, N>::from_fn(|i, j| {
            seed[(i * 7 + j * 3) % seed.len()] * (1.0 + (i % 5) as f64)
        });
        (
            a * a.transpose() + SMatrix::<f64, N, N>::identity() * 0.05,
            f,
            g,
        )
    }

    /// A prior for a prediction over the first `L` of N states: the states beyond `L` off
    /// (zero rows and columns, the floor variance, decay 1, Q 0) and the stale lower
    /// triangle NaN, with `decays` (states 12..) and `qs` the live states' decay and Q.
    fn live_case<const L: usize>(
        p0: &SMatrix<f64, { crate::nav::tight::N }, { crate::nav::tight::N }>,
        decays: &[f64],
        qs: &[f64],
    ) -> (
        SMatrix<f64, { crate::nav::tight::N }, { crate::nav::tight::N }>,
        SVector<f64, { crate::nav::tight::N }>,
        SVector<f64, { crate::nav::tight::N }>,
    ) {
        const N: usize = crate::nav::tight::N;
        let mut p0 = *p0;
        for i in L..N {
            for j in 0..N {
                p0[(i, j)] = 0.0;
                p0[(j, i)] = 0.0;
            }
            p0[(i, i)] = 1e-14;
        }
        for c in 0..N {
            for r in crate::nav::update::rows_kept::<N>(c)..N {
                p0[(r, c)] = f64::NAN;
            }
        }
        let decay = SVector::<f64, N>::from_fn(|i, _| match i {
            0..12 => 1.0,
            _ if i < L => decays[i - 12],
            _ => 1.0,
        });
        let qd = SVector::<f64, N>::from_fn(|i, _| if i < L { qs[i] } else { 0.0 });
        (p0, decay, qd)
    }

    /// What leaving out a structural zero's terms can change: a zero's sign, nothing else.
    /// F′'s roll row at column u where every term but a left-out one is −0 (the dense sum
    /// +0, the structured −0): equal values, different bits; every other element the same
    /// bits.
    #[test]
    fn the_left_out_terms_change_only_a_zeros_sign() {
        let (_, mut f, _) = random_case::<12>(
            &[0.3; 18],
            &[0.5, -0.2, 0.7, 0.1, -0.4, 0.9, 0.2],
            (0.1, 0.05),
        );
        let (r, c, h) = (9, 6, 0.01);
        // the left-out term F_r3·(F_3c·h) = 1·(+0) = +0; every other term of row r a −0
        f[(6, 6)] = 0.5;
        for k in 3..12 {
            // F_rk·(F_kc·h) a −0: F_rk a zero of the sign opposite to F_kc's (F_rc's for
            // k = r: F_rr·(F_rc·h), with F_rc = −0 and F_rr = +0 below)
            let other = if k == r { f[(r, c)] } else { f[(k, c)] };
            let negative = k == c || k == r || other > 0.0 || other.to_bits() == 0;
            f[(r, k)] = match (k, negative) {
                (3, _) => 1.0,
                (_, true) => -0.0,
                (_, false) => 0.0,
            };
        }
        f[(r, r)] = 0.0;
        let dense = heun_column(&f, &column12(f.as_slice(), c), h, 0);
        let sparse = heun_column(&f, &column12(f.as_slice(), c), h, F_ZERO_ROWS[c]);
        assert_eq!(dense[r].to_bits(), 0.0f64.to_bits());
        assert_eq!(sparse[r].to_bits(), (-0.0f64).to_bits());
        for i in 0..12 {
            assert!(dense[i] == sparse[i], "row {i}");
            if i != r {
                assert_eq!(dense[i].to_bits(), sparse[i].to_bits(), "row {i}");
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(96))]
        /// [`heun_linearisation`] (the AVX2 copy where the CPU has it) against the plain
        /// form F + F·(F·h), G + F·(G·h) written element by element — each product's terms
        /// over k = 3..12 in order, the dt/2 applied to F_kc (G_kc) first — bit for bit,
        /// over random Jacobians and steps; F′'s position columns stay F's (zero).
        #[test]
        fn heun_linearisation_is_its_plain_form_bit_for_bit(
            xs in proptest::collection::vec(-2.0f64..2.0, 18),
            seed in proptest::collection::vec(-1.0f64..1.0, 7..40),
            current in (-0.3f64..0.3, -0.3f64..0.3),
            dt in 1e-3f64..0.1,
        ) {
            let (_, f, g) = random_case::<12>(&xs, &seed, current);
            let (f2, g2) = heun_linearisation(&f, &g, dt);
            let h = 0.5 * dt;
            for r in 0..12 {
                for c in 0..12 {
                    let mut want = f[(r, c)];
                    if c >= 3 {
                        for k in 3..12 {
                            want += f[(r, k)] * (f[(k, c)] * h);
                        }
                    }
                    proptest::prop_assert_eq!(f2[(r, c)].to_bits(), want.to_bits(), "F ({}, {})", r, c);
                }
                for c in 0..2 {
                    let mut want = g[(r, c)];
                    for k in 3..12 {
                        want += f[(r, k)] * (g[(k, c)] * h);
                    }
                    proptest::prop_assert_eq!(g2[(r, c)].to_bits(), want.to_bits(), "G ({}, {})", r, c);
                }
            }
        }

        /// The structured prediction against the dense Φ P Φᵀ + Q, within the rounding bound
        /// of [`dense_reference`], over random states, Jacobians, covariances, steps, decays
        /// and noise: the default mode's N states coupled to the current at 19 (its layout) and
        /// 12 uncoupled (paper mode). Exactly symmetric; the same bits from a P whose lower
        /// triangle outside the navigation block is NaN; the portable copy gives the same
        /// bits as the dispatched one.
        #[test]
        fn covariance_prediction_within_rounding_of_the_dense_product(
            xs in proptest::collection::vec(-2.0f64..2.0, 18),
            seed in proptest::collection::vec(-1.0f64..1.0, 7..40),
            current in (-0.3f64..0.3, -0.3f64..0.3),
            dt in 1e-3f64..0.1,
            decays in proptest::collection::vec(0.5f64..1.0, crate::nav::tight::N - 12),
            qs in proptest::collection::vec(0.0f64..1e-2, crate::nav::tight::N),
        ) {
            const N: usize = crate::nav::tight::N;
            let (p0, f, g) = random_case::<N>(&xs, &seed, current);
            let decay = SVector::<f64, N>::from_fn(|i, _| if i < 12 { 1.0 } else { decays[i - 12] });
            let qd = SVector::<f64, N>::from_column_slice(&qs);
            let (want, tol) = dense_reference(&p0, &f, Some((&g, 19)), dt, &decay, &qd);
            let mut p = p0;
            predict_covariance(&mut p, &f, Some((&g, 19)), dt, &decay, &qd);
            for c in 0..N {
                for r in 0..N {
                    proptest::prop_assert!(
                        (p[(r, c)] - want[(r, c)]).abs() <= tol[(r, c)],
                        "({}, {}): {} vs {} (bound {})", r, c, p[(r, c)], want[(r, c)], tol[(r, c)]
                    );
                }
            }
            proptest::prop_assert_eq!(p, p.transpose());
            let mut stale = p0;
            for c in 0..N {
                for r in crate::nav::update::rows_kept::<N>(c)..N {
                    stale[(r, c)] = f64::NAN;
                }
            }
            let mut upper = stale;
            predict_covariance(&mut stale, &f, Some((&g, 19)), dt, &decay, &qd);
            proptest::prop_assert_eq!(stale, p);
            // the upper-triangle variant: the same bits where it writes, the stale rest
            // untouched
            predict_covariance_upper(&mut upper, &f, Some((&g, 19)), dt, &decay, &qd);
            let mut portable_upper = p0;
            predict_covariance_body::<N, N, false>(&mut portable_upper, &f, Some((&g, 19)), dt, &decay, &qd);
            for c in 0..N {
                for r in 0..N {
                    let kept = r < crate::nav::update::rows_kept::<N>(c);
                    let (u, pu) = (upper[(r, c)], portable_upper[(r, c)]);
                    if kept {
                        proptest::prop_assert_eq!(u.to_bits(), p[(r, c)].to_bits(), "({}, {})", r, c);
                        proptest::prop_assert_eq!(pu.to_bits(), p[(r, c)].to_bits(), "({}, {})", r, c);
                    } else {
                        proptest::prop_assert!(u.is_nan(), "({}, {})", r, c);
                        proptest::prop_assert_eq!(pu.to_bits(), p0[(r, c)].to_bits(), "({}, {})", r, c);
                    }
                }
            }
            let mut portable = p0;
            predict_covariance_body::<N, N, true>(&mut portable, &f, Some((&g, 19)), dt, &decay, &qd);
            proptest::prop_assert_eq!(portable, p);

            let (p0, f, _) = random_case::<12>(&xs, &seed, (0.0, 0.0));
            let ones = SVector::<f64, 12>::from_element(1.0);
            let q12 = SVector::<f64, 12>::from_column_slice(&qs[..12]);
            let (want, tol) = dense_reference(&p0, &f, None, dt, &ones, &q12);
            let mut p = p0;
            predict_covariance(&mut p, &f, None, dt, &ones, &q12);
            for c in 0..12 {
                for r in 0..12 {
                    proptest::prop_assert!((p[(r, c)] - want[(r, c)]).abs() <= tol[(r, c)], "({}, {})", r, c);
                }
            }
            proptest::prop_assert_eq!(p, p.transpose());
            let mut portable = p0;
            predict_covariance_body::<12, 12, true>(&mut portable, &f, None, dt, &ones, &q12);
            proptest::prop_assert_eq!(portable, p);
        }

        /// [`predict_covariance_upper_live`] against [`predict_covariance_upper`] with the
        /// states beyond the bound off (zero rows and columns, the floor variance, decay 1,
        /// Q 0) and the stale lower triangle NaN: the same bits on every element kept
        /// current, the rest NaN in both.
        #[test]
        fn the_live_prediction_is_the_whole_one_bit_for_bit(
            xs in proptest::collection::vec(-2.0f64..2.0, 18),
            seed in proptest::collection::vec(-1.0f64..1.0, 7..40),
            current in (-0.3f64..0.3, -0.3f64..0.3),
            dt in 1e-3f64..0.1,
            decays in proptest::collection::vec(0.5f64..1.0, crate::nav::tight::N - 12),
            qs in proptest::collection::vec(0.0f64..1e-2, crate::nav::tight::N),
        ) {
            const N: usize = crate::nav::tight::N;
            fn check<const L: usize>(
                p0: &SMatrix<f64, N, N>,
                f: &SMatrix<f64, 12, 12>,
                g: &SMatrix<f64, 12, 2>,
                dt: f64,
                decays: &[f64],
                qs: &[f64],
            ) -> Result<(), proptest::test_runner::TestCaseError> {
                let (p0, decay, qd) = live_case::<L>(p0, decays, qs);
                let (mut whole, mut live) = (p0, p0);
                predict_covariance_upper(&mut whole, f, Some((g, 19)), dt, &decay, &qd);
                predict_covariance_upper_live::<N, L>(&mut live, f, Some((g, 19)), dt, &decay, &qd);
                for c in 0..N {
                    for r in 0..N {
                        if r < crate::nav::update::rows_kept::<N>(c) {
                            proptest::prop_assert_eq!(whole[(r, c)].to_bits(), live[(r, c)].to_bits(), "({}, {})", r, c);
                        } else {
                            proptest::prop_assert!(whole[(r, c)].is_nan() && live[(r, c)].is_nan());
                        }
                    }
                }
                Ok(())
            }
            let (p0, f, g) = random_case::<N>(&xs, &seed, current);
            check::<32>(&p0, &f, &g, dt, &decays, &qs)?;
            check::<33>(&p0, &f, &g, dt, &decays, &qs)?;
            check::<N>(&p0, &f, &g, dt, &decays, &qs)?;
        }

        /// [`predict_covariance_heun_upper_live`] (Φ from the plain F and G, the Heun
        /// product without F's and G's structural zeros) against [`heun_linearisation`]
        /// (the dense product) followed by [`predict_covariance_upper_live`] with its F′ and
        /// G′: the same value on every element kept current (`==`, so +0 and −0 agree; the
        /// stale rest NaN in both), for the live bounds the default mode uses and the whole
        /// state, also with live states decoupled (zero rows and columns, as an unseen
        /// buoy's) and with rows of F and G of signed zeros: where a zero's sign can differ;
        /// the portable copy gives the same bits as the dispatched one.
        #[test]
        fn the_heun_prediction_is_heun_then_predict_value_for_value(
            xs in proptest::collection::vec(-2.0f64..2.0, 18),
            seed in proptest::collection::vec(-1.0f64..1.0, 7..40),
            current in (-0.3f64..0.3, -0.3f64..0.3),
            dt in 1e-3f64..0.1,
            decays in proptest::collection::vec(0.5f64..1.0, crate::nav::tight::N - 12),
            qs in proptest::collection::vec(0.0f64..1e-2, crate::nav::tight::N),
            decoupled in proptest::collection::vec(0usize..32, 0..6),
            zero_rows in proptest::collection::vec((3usize..12, proptest::bits::u16::ANY), 0..4),
        ) {
            const N: usize = crate::nav::tight::N;
            fn check<const L: usize>(
                p0: &SMatrix<f64, N, N>,
                f: &SMatrix<f64, 12, 12>,
                g: &SMatrix<f64, 12, 2>,
                dt: f64,
                decays: &[f64],
                qs: &[f64],
            ) -> Result<(), proptest::test_runner::TestCaseError> {
                let (p0, decay, qd) = live_case::<L>(p0, decays, qs);
                let (f2, g2) = heun_linearisation(f, g, dt);
                let (mut two_steps, mut fused, mut portable) = (p0, p0, p0);
                predict_covariance_upper_live::<N, L>(&mut two_steps, &f2, Some((&g2, 19)), dt, &decay, &qd);
                predict_covariance_heun_upper_live::<N, L>(&mut fused, f, Some((g, 19)), dt, &decay, &qd);
                predict_covariance_kernel::<N, L, false, true>(&mut portable, f, Some((g, 19)), dt, &decay, &qd);
                for c in 0..N {
                    for r in 0..N {
                        let (a, b, q) = (two_steps[(r, c)], fused[(r, c)], portable[(r, c)]);
                        if r < crate::nav::update::rows_kept::<N>(c) {
                            proptest::prop_assert!(a == b, "({}, {}): {:e} vs {:e}", r, c, a, b);
                            proptest::prop_assert_eq!(b.to_bits(), q.to_bits(), "({}, {})", r, c);
                        } else {
                            proptest::prop_assert!(a.is_nan() && b.is_nan() && q.is_nan());
                        }
                    }
                }
                Ok(())
            }
            let (mut p0, mut f, mut g) = random_case::<N>(&xs, &seed, current);
            for &i in &decoupled {
                for j in 0..N {
                    if j != i {
                        p0[(i, j)] = 0.0;
                        p0[(j, i)] = 0.0;
                    }
                }
            }
            for &(r, signs) in &zero_rows {
                // a row of F and G of signed zeros (F′'s roll row is zero in ψ and ν₁ and G′'s
                // by the MMT-300's coefficients): F′'s row is then a sum of zeros, whose sign
                // the left-out terms could change
                for c in 0..12 {
                    f[(r, c)] = if signs >> c & 1 == 1 { -0.0 } else { 0.0 };
                }
                g[(r, 0)] = if signs >> 12 & 1 == 1 { -0.0 } else { 0.0 };
                g[(r, 1)] = if signs >> 13 & 1 == 1 { -0.0 } else { 0.0 };
            }
            check::<32>(&p0, &f, &g, dt, &decays, &qs)?;
            check::<33>(&p0, &f, &g, dt, &decays, &qs)?;
            check::<N>(&p0, &f, &g, dt, &decays, &qs)?;
        }

        /// The structural zeros the Heun product skips (`F_ZERO_ROWS`, `G_ZERO_ROWS`) are
        /// zeros of the process model's F and G, over random states, inputs and currents,
        /// with the vehicle model and without.
        #[test]
        fn the_skipped_entries_of_f_and_g_are_zero(
            xs in proptest::collection::vec(-2.0f64..2.0, 18),
            current in (-0.3f64..0.3, -0.3f64..0.3),
        ) {
            let (x, tau, c) = step_inputs(&xs, current);
            for kind in [ProcessKind::Vehicle, ProcessKind::ConstantVelocity] {
                let mut proc = Process::new(Vehicle::mmt300(), kind, 0.1);
                let f = proc.jacobian(&x, &tau, &c, 0.02, true);
                let g = proc.current_jacobian();
                for col in 0..12 {
                    for k in 0..12 {
                        if F_ZERO_ROWS[col] >> k & 1 == 1 {
                            proptest::prop_assert!(f[(k, col)] == 0.0, "F ({}, {})", k, col);
                        }
                    }
                }
                for k in 0..12 {
                    if G_ZERO_ROWS >> k & 1 == 1 {
                        proptest::prop_assert!(g[(k, 0)] == 0.0 && g[(k, 1)] == 0.0, "G row {}", k);
                    }
                }
            }
        }

        /// One prediction step through [`Process::linearise_and_propagate`] gives the bits of
        /// [`Process::jacobian`] and [`Process::propagate`] called one after the other.
        #[test]
        fn shared_trigonometry_gives_the_same_step(
            xs in proptest::collection::vec(-2.0f64..2.0, 18),
            current in (-0.3f64..0.3, -0.3f64..0.3),
        ) {
            let (x, tau, c) = step_inputs(&xs, current);
            for kind in [ProcessKind::Vehicle, ProcessKind::ConstantVelocity] {
                let mut a = Process::new(Vehicle::mmt300(), kind, 0.1);
                let mut b = a.clone();
                let (f, next) = a.linearise_and_propagate(&x, &tau, &c, 0.02);
                let f = *f;
                let fb = b.jacobian(&x, &tau, &c, 0.02, false);
                let nb = b.propagate(&x, &tau, &c, 0.02);
                proptest::prop_assert_eq!(f, fb);
                proptest::prop_assert_eq!(next, nb);
                proptest::prop_assert_eq!(a.current_jacobian(), b.current_jacobian());
            }
        }
    }
}
