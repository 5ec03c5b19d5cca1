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

use super::config::ProcessKind;
use crate::angle::wrap_pi;
use crate::state::State12;
use crate::vehicle::kinematics::{
    eta_dot, euler_rate, floored_cos, rotation, rotation_partials, EulerTrig,
};
use crate::vehicle::Vehicle;

/// η̇ = J(η)ν, eq. (5), with the vehicle model's R_zyx and T(Θ).
pub fn kinematics(x: &State12) -> Vector6<f64> {
    let trig = EulerTrig::new(x[3], x[4], x[5]);
    let v = Vector3::new(x[6], x[7], x[8]);
    let w = Vector3::new(x[9], x[10], x[11]);
    let (p, a) = eta_dot(&trig, &v, &w);
    Vector6::new(p.x, p.y, p.z, a.x, a.y, a.z)
}

/// ∂η̇/∂x (6 × 12), analytic: columns φ, θ, ψ and ν are the only non-zero ones.
pub fn kinematics_jacobian(x: &State12) -> SMatrix<f64, 6, 12> {
    let trig = EulerTrig::new(x[3], x[4], x[5]);
    let (sf, cf) = trig.phi;
    let (st, ct) = trig.theta;
    let v = Vector3::new(x[6], x[7], x[8]);
    let w = Vector3::new(x[9], x[10], x[11]);
    let [d_phi, d_theta, d_psi] = rotation_partials(&trig);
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
    let mut j = SMatrix::<f64, 6, 12>::zeros();
    let cols = [d_phi * v, d_theta * v, d_psi * v];
    for (k, col) in cols.iter().enumerate() {
        j.fixed_view_mut::<3, 1>(0, 3 + k).copy_from(col);
    }
    j.fixed_view_mut::<3, 1>(3, 3).copy_from(&(dt_phi * w));
    j.fixed_view_mut::<3, 1>(3, 4).copy_from(&(dt_theta * w));
    j.fixed_view_mut::<3, 3>(0, 6).copy_from(&rotation(&trig));
    j.fixed_view_mut::<3, 3>(3, 9).copy_from(&euler_rate(&trig));
    j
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
pub fn condition<const N: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    bias_caps: &SVector<f64, N>,
) {
    x[3] = wrap_pi(x[3]);
    x[4] = x[4].clamp(-MAX_PITCH, MAX_PITCH);
    x[5] = wrap_pi(x[5]);
    // the common case (every variance positive and within its cap) without a branch per
    // state; the scaling factors only when a cap is exceeded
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
    /// ∂ν̇/∂[c_N, c_E], 6 × 2, refreshed with `dyn_jacobian`.
    current_jac: SMatrix<f64, 6, 2>,
}

impl Process {
    /// A process model over `vehicle` (ignored for [`ProcessKind::ConstantVelocity`]).
    pub fn new(vehicle: Vehicle, kind: ProcessKind, jacobian_period: f64) -> Self {
        Self {
            vehicle,
            kind,
            jacobian_period,
            dyn_jacobian: SMatrix::zeros(),
            dyn_age: 0.0,
            dyn_valid: false,
            current_jac: SMatrix::zeros(),
        }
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
        match self.kind {
            ProcessKind::Vehicle => {
                let mut out = self.vehicle.derivative(x, tau, current);
                if !out.fixed_rows::<6>(6).iter().all(|v| v.is_finite()) {
                    out.fixed_rows_mut::<6>(6).fill(0.0);
                }
                out
            }
            ProcessKind::ConstantVelocity => {
                let mut out = State12::zeros();
                out.fixed_rows_mut::<6>(0).copy_from(&kinematics(x));
                out
            }
        }
    }

    /// Integrates the state over `dt` with Heun's method (two evaluations of eq. 6), ψ wrapped.
    pub fn propagate(
        &self,
        x: &State12,
        tau: &Vector6<f64>,
        current: &Vector3<f64>,
        dt: f64,
    ) -> State12 {
        let k1 = self.f(x, tau, current);
        let x1 = x + k1 * dt;
        let k2 = self.f(&x1, tau, current);
        let mut out = x + (k1 + k2) * (0.5 * dt);
        out[5] = wrap_pi(out[5]);
        out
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
        self.dyn_age += dt;
        if self.kind == ProcessKind::Vehicle
            && (force || !self.dyn_valid || self.dyn_age >= self.jacobian_period)
        {
            self.dyn_jacobian = self.dynamics_jacobian(x, tau, current);
            self.dyn_age = 0.0;
            self.dyn_valid = true;
        }
        let mut f = SMatrix::<f64, 12, 12>::zeros();
        f.fixed_view_mut::<6, 12>(0, 0)
            .copy_from(&kinematics_jacobian(x));
        if self.kind == ProcessKind::Vehicle {
            f.fixed_view_mut::<6, 12>(6, 0)
                .copy_from(&self.dyn_jacobian);
        }
        f
    }

    /// ∂ẋ/∂[c_N, c_E] (12 × 2; rows 6..12 only), refreshed with the hydrodynamic block.
    pub fn current_jacobian(&self) -> SMatrix<f64, 12, 2> {
        let mut g = SMatrix::<f64, 12, 2>::zeros();
        g.fixed_view_mut::<6, 2>(6, 0).copy_from(&self.current_jac);
        g
    }

    /// ∂ν̇/∂x and ∂ν̇/∂[c_N, c_E] in closed form ([`Vehicle::dynamics_jacobian`]; τ enters
    /// additively, so it does not appear), zero where the model is not finite (as
    /// [`Process::f`] zeroes a non-finite ν̇).
    fn dynamics_jacobian(
        &mut self,
        x: &State12,
        _tau: &Vector6<f64>,
        current: &Vector3<f64>,
    ) -> SMatrix<f64, 6, 12> {
        let (j, jc) = self.vehicle.dynamics_jacobian(x, current);
        if j.iter().chain(jc.iter()).all(|v| v.is_finite()) {
            self.current_jac = jc;
            j
        } else {
            self.current_jac = SMatrix::zeros();
            SMatrix::zeros()
        }
    }
}

/// P ← Φ P Φᵀ + Q_d for an N-state filter whose first 12 states follow eq. (6) (Φ_nn =
/// I + F·dt) and whose remaining states are independent Gauss–Markov processes with decay
/// factors `decay`, except that the navigation states may be driven by two of them
/// (`coupling` = (G, first index): Φ[0..12, i..i+2] = G·dt — the water current). Exploits
/// that block structure: a 12 × 12 by 12 × N product, a 12 × 12 by 12 × 12 one and the
/// bias columns by symmetry, instead of dense N × N products. Q_d is diagonal (`qd`).
/// Only the upper triangle of P and its navigation block (both triangles of the first 12
/// rows and columns) are read — what the default mode's updates keep current,
/// [`update_upper`](super::update::update_upper) — and all of P is written, so P comes out
/// exactly symmetric whatever the rest of its lower triangle held.
/// The loops run over fixed 12-element columns (vectorised; an AVX2 copy is taken when the
/// CPU has it, with the same operations in the same order, so the results are identical).
pub fn predict_covariance<const N: usize>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    #[cfg(target_arch = "x86_64")]
    if super::update::avx2() {
        // SAFETY: the CPU supports AVX2 (checked at run time just above).
        unsafe { predict_covariance_avx2(p, f, coupling, dt, decay, qd) };
        return;
    }
    predict_covariance_body(p, f, coupling, dt, decay, qd);
}

/// [`predict_covariance_body`] compiled for AVX2 (no FMA: the same roundings).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn predict_covariance_avx2<const N: usize>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    predict_covariance_body(p, f, coupling, dt, decay, qd);
}

/// One column of 12 navigation rows.
type Col12 = [f64; 12];

/// acc ← acc + s·v, element by element.
#[inline(always)]
fn axpy12(acc: &mut Col12, s: f64, v: &Col12) {
    for r in 0..12 {
        acc[r] += s * v[r];
    }
}

#[inline(always)]
pub(crate) fn predict_covariance_body<const N: usize>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, 12, 12>,
    coupling: Option<(&SMatrix<f64, 12, 2>, usize)>,
    dt: f64,
    decay: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    // Φ = [[I + F·dt, G·dt at columns i0, i0+1], [0, diag(decay)]]; F has zero columns
    // x, y, z (nothing depends on position), so only columns 3..12 of F contribute.
    let mut gd = [[0.0f64; 12]; 2];
    let i0 = match coupling {
        Some((g, i0)) if i0 + 2 <= N && i0 >= 12 => {
            for (k, gk) in gd.iter_mut().enumerate() {
                for r in 0..12 {
                    gk[r] = g[(r, k)] * dt;
                }
            }
            i0
        }
        _ => usize::MAX,
    };
    let coupled = i0 != usize::MAX;
    // only the upper triangle of P and its navigation block are read (an update may have
    // left the rest of the lower triangle stale, see `update_upper`); every element is
    // written, so P leaves exactly symmetric. The values read are those of the symmetric
    // P, so the result is the same bit for bit. Rows i0, i0 + 1 are gathered from the upper
    // triangle.
    let mut grow = [[0.0f64; N]; 2];
    if coupled {
        for (k, gk) in grow.iter_mut().enumerate() {
            for (c, v) in gk.iter_mut().enumerate() {
                *v = super::update::upper(p, i0 + k, c);
            }
        }
    }
    // columns 3..12 of F·dt
    let mut fd = [[0.0f64; 12]; 9];
    for (k, fk) in fd.iter_mut().enumerate() {
        for r in 0..12 {
            fk[r] = f[(r, k + 3)] * dt;
        }
    }
    // T = Φ_top P (rows 0..12 of Φ P), column by column; the bias rows of Φ P are not needed
    // (the bias columns of P' follow from T by symmetry, the bias block is decay·P·decay).
    // Rows 0..12 of column c are in the upper triangle for c ≥ 12, in the navigation block
    // for c < 12.
    let mut t = [[0.0f64; 12]; N];
    {
        let ps = p.as_slice();
        for (c, tc) in t.iter_mut().enumerate() {
            let col = &ps[c * N..(c + 1) * N];
            let mut acc: Col12 = [0.0; 12];
            acc.copy_from_slice(&col[..12]);
            for (k, fk) in fd.iter().enumerate() {
                axpy12(&mut acc, col[k + 3], fk);
            }
            if coupled {
                axpy12(&mut acc, grow[0][c], &gd[0]);
                axpy12(&mut acc, grow[1][c], &gd[1]);
            }
            *tc = acc;
        }
    }
    // bias block first (it reads P before it is overwritten): (d_r d_c) P_rc from the upper
    // triangle, written to both, exactly symmetric; bias columns of the navigation rows:
    // d_c T[:, c], mirrored
    for c in 12..N {
        let dc = decay[c];
        for r in 12..=c {
            let v = p[(r, c)] * (decay[r] * dc);
            p[(r, c)] = v;
            p[(c, r)] = v;
        }
        for r in 0..12 {
            let v = dc * t[c][r];
            p[(r, c)] = v;
            p[(c, r)] = v;
        }
    }
    // navigation block: P'[:, j] = T[:, j] + Σ_k Φ[j, k] T[:, k] over the non-identity part
    for j in 0..12 {
        let mut col = t[j];
        for (k, fk) in fd.iter().enumerate() {
            let a = fk[j];
            if a != 0.0 {
                axpy12(&mut col, a, &t[k + 3]);
            }
        }
        if coupled {
            axpy12(&mut col, gd[0][j], &t[i0]);
            axpy12(&mut col, gd[1][j], &t[i0 + 1]);
        }
        p.as_mut_slice()[j * N..j * N + 12].copy_from_slice(&col);
    }
    // the navigation block is symmetric up to rounding: make it exact
    for c in 0..12 {
        for r in (c + 1)..12 {
            let m = 0.5 * (p[(r, c)] + p[(c, r)]);
            p[(r, c)] = m;
            p[(c, r)] = m;
        }
    }
    for i in 0..N {
        p[(i, i)] += qd[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        predict_covariance(&mut stale, &f, Some((&g, 13)), 0.02, &decay, &qd);
        assert_eq!(stale, p);
        // the dispatched (AVX2 where available) and the portable paths agree to the bit
        predict_covariance_body(&mut portable, &f, Some((&g, 13)), 0.02, &decay, &qd);
        assert_eq!(p, portable);
    }
}
