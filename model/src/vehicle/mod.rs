//! The MMT-300 AUV as a 6-DOF Fossen model: eqs. (1)–(22) and Tables 3–4 of the paper, with
//! the fixes listed under "Departures from the paper" in model/README.md.
//!
//! CONTRACT (other modules rely on these signatures; the owner of this module fills the
//! bodies and may add submodules, but keeps these):
//! - [`VehicleParams`]: every physical parameter, serde (scenario `[vehicle]` section,
//!   `#[serde(default, deny_unknown_fields)]`, defaults = MMT-300 of Table 3).
//! - [`Vehicle::new`], [`Vehicle::mmt300`], [`Vehicle::thrust`], [`Vehicle::derivative`],
//!   [`Vehicle::rk4_step`].
//!
//! Submodules, one equation group each: [`params`] (Table 3), [`inertia`] (12–15),
//! [`coriolis`] (16), [`restoring`] (17), [`damping`] (18–22), [`kinematics`] (5),
//! [`thrusters`] (8–11, Table 4). This file assembles eq. (6) and integrates it with RK4.

pub mod coriolis;
pub mod damping;
pub mod inertia;
pub mod kinematics;
pub mod params;
pub mod restoring;
pub mod thrusters;

#[cfg(test)]
mod tests;

/// Central differences of `f` at `x` with step `h`: the tests' reference for the closed-form
/// Jacobians.
#[cfg(test)]
pub(crate) fn central_differences<const R: usize, const C: usize>(
    f: impl Fn(&nalgebra::SVector<f64, C>) -> nalgebra::SVector<f64, R>,
    x: &nalgebra::SVector<f64, C>,
    h: f64,
) -> SMatrix<f64, R, C> {
    let mut j = SMatrix::<f64, R, C>::zeros();
    for c in 0..C {
        let (mut p, mut m) = (*x, *x);
        p[c] += h;
        m[c] -= h;
        j.set_column(c, &((f(&p) - f(&m)) / (2.0 * h)));
    }
    j
}

use nalgebra::{Matrix6, SMatrix, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::state::State12;
use coriolis::{coriolis_jacobian, coriolis_times_nu, MassBlocks};
use damping::DampingCoefficients;
use kinematics::EulerTrig;
pub use params::VehicleParams;
use thrusters::Thrusters;

/// The vehicle model with its constant matrices precomputed (M, M⁻¹, thruster geometry).
///
/// Serialises as its [`VehicleParams`] only and rebuilds the precomputed parts when
/// deserialised, so a snapshot can never hold matrices inconsistent with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "VehicleParams", into = "VehicleParams")]
pub struct Vehicle {
    /// The parameters this model was built from.
    pub params: VehicleParams,
    /// Total inertia M = M_RB + M_A, eq. (3).
    pub mass_matrix: Matrix6<f64>,
    /// M⁻¹, precomputed for eq. (6).
    pub mass_inverse: Matrix6<f64>,
    blocks: MassBlocks,
    /// diag(M) and diag(M⁻¹) when M is exactly diagonal: the scalar form of eq. (6)
    /// ([`Vehicle::derivative_with`]) uses them.
    diagonal: Option<Diagonal>,
    /// Damping coefficients of eqs. (18)–(20) and the rotational additions.
    pub damping: DampingCoefficients,
    /// Thruster allocation and force curve, eqs. (8)–(11).
    pub thrusters: Thrusters,
    weight: f64,
    buoyancy: f64,
    r_g: Vector3<f64>,
    r_b: Vector3<f64>,
    /// The constant factors of eq. (17) ([`restoring::net`]), once.
    net: (f64, f64, f64, f64),
}

/// The diagonal of M and of M⁻¹ (both exactly diagonal), and the differences of M's
/// diagonal that ν_r1 × M₁₁ν_r1 and ν₂ × M₂₂ν₂ of eq. (16) reduce to.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Diagonal {
    m: [f64; 6],
    inv: [f64; 6],
    /// [m₃ − m₂, m₁ − m₃, m₂ − m₁, m₆ − m₅, m₄ − m₆, m₅ − m₄].
    differences: [f64; 6],
}

/// The differences of a diagonal mass matrix's entries that the Coriolis and centripetal
/// terms of a diagonal M multiply (eqs. 16–17): [m₃ − m₂, m₁ − m₃, m₂ − m₁, m₆ − m₅,
/// m₄ − m₆, m₅ − m₄]. Shared with the tuning, which bounds the error a mismatched mass puts on
/// those terms.
pub(crate) fn mass_differences(m: &[f64; 6]) -> [f64; 6] {
    [
        m[2] - m[1],
        m[0] - m[2],
        m[1] - m[0],
        m[5] - m[4],
        m[3] - m[5],
        m[4] - m[3],
    ]
}

impl Diagonal {
    fn new(m: [f64; 6], inv: [f64; 6]) -> Self {
        Self {
            differences: mass_differences(&m),
            m,
            inv,
        }
    }
}

impl From<VehicleParams> for Vehicle {
    fn from(p: VehicleParams) -> Self {
        Self::new(p)
    }
}

impl From<Vehicle> for VehicleParams {
    fn from(v: Vehicle) -> Self {
        v.params
    }
}

impl Vehicle {
    /// Builds the model from parameters. Call [`VehicleParams::validate`] first: invalid
    /// parameters (e.g. a zero mass) give a singular M, replaced by a zero M⁻¹ so the model
    /// stays finite but inert.
    pub fn new(params: VehicleParams) -> Self {
        let mass_matrix = inertia::rigid_body_mass(&params) + inertia::added_mass(&params);
        let mass_inverse = mass_matrix.try_inverse().unwrap_or_else(Matrix6::zeros);
        let damping = DampingCoefficients::new(&params);
        let thrusters = Thrusters::new(&params, damping.axial_drag(params.top_speed));
        let exactly_diagonal =
            |m: &Matrix6<f64>| (0..6).all(|i| (0..6).all(|j| i == j || m[(i, j)] == 0.0));
        let diagonal =
            (exactly_diagonal(&mass_matrix) && exactly_diagonal(&mass_inverse)).then(|| {
                Diagonal::new(
                    std::array::from_fn(|i| mass_matrix[(i, i)]),
                    std::array::from_fn(|i| mass_inverse[(i, i)]),
                )
            });
        Self {
            diagonal,
            blocks: MassBlocks::new(&mass_matrix),
            mass_matrix,
            mass_inverse,
            damping,
            thrusters,
            weight: params.weight(),
            buoyancy: params.buoyancy_n(),
            r_g: Vector3::from(params.r_g),
            r_b: Vector3::from(params.r_b),
            net: restoring::net(
                params.weight(),
                params.buoyancy_n(),
                &Vector3::from(params.r_g),
                &Vector3::from(params.r_b),
            ),
            params,
        }
    }

    /// Whether M and M⁻¹ are exactly diagonal (the MMT-300's): then column j of M⁻¹ has
    /// its only non-zero entry in row j, which loops over M⁻¹'s rows may use.
    #[inline]
    pub fn mass_is_diagonal(&self) -> bool {
        self.diagonal.is_some()
    }

    /// The MMT-300 of Table 3.
    pub fn mmt300() -> Self {
        Self::new(VehicleParams::default())
    }

    /// Body-frame forces and moments τ = T(code)·u, eqs. (4), (8)–(11), for the six thruster
    /// codes in [-128, 128] (full load u = 1).
    #[inline]
    pub fn thrust(&self, codes: &[f64; 6]) -> Vector6<f64> {
        self.thrusters.tau(codes)
    }

    /// The current's effect written as the eq. (3) disturbance J^T(η) f_e (body frame).
    ///
    /// The hull feels the water through the relative velocity ν_r = ν − ν_c with
    /// ν_c = [R^T v_c; 0] (Fossen's model for a constant, irrotational current v_c in NED):
    /// M ν̇_r + C(ν_r)ν_r + D(ν_r)ν_r + g(η) = τ, with ν̇_c = [ν_c1 × ν₂; 0] because v_c is
    /// constant in NED. Rearranged into eq. (3):
    ///
    /// J^T f_e = M ν̇_c + C(ν)ν − C(ν_r)ν_r + D(ν)ν − D(ν_r)ν_r.
    ///
    /// The rigid-body parts cancel exactly (M_RB ν̇ + C_RB(ν)ν = M_RB ν̇_r + C_RB(ν_r)ν_r for
    /// such a current), so only added mass (C_A, incl. the Munk moment) and damping see ν_r.
    pub fn current_disturbance(&self, x: &State12, current_ned: &Vector3<f64>) -> Vector6<f64> {
        let t = EulerTrig::new(x[3], x[4], x[5]);
        let v1 = Vector3::new(x[6], x[7], x[8]);
        let v2 = Vector3::new(x[9], x[10], x[11]);
        let vc = kinematics::rotation(&t).transpose() * current_ned;
        let vc_dot = vc.cross(&v2);
        let nu_c_dot = Vector6::new(vc_dot.x, vc_dot.y, vc_dot.z, 0.0, 0.0, 0.0);
        let v1r = v1 - vc;
        self.mass_matrix * nu_c_dot + coriolis_times_nu(&self.blocks, &v1, &v2)
            - coriolis_times_nu(&self.blocks, &v1r, &v2)
            + self.damping.damping(&v1, &v2)
            - self.damping.damping(&v1r, &v2)
    }

    /// ẋ of eq. (6) for state x = [η; ν], control forces τ (body) and the water current
    /// (NED, m/s) acting on the hull:
    /// η̇ = J(η)ν (eq. 5), ν̇ = M⁻¹(τ + J^T f_e − C(ν)ν − D(ν)ν − g(η)), evaluated as
    /// ν̇ = M⁻¹(τ − C(ν_r)ν_r − D(ν_r)ν_r − g(η)) + ν̇_c (see [`Vehicle::current_disturbance`]
    /// for the identity). No allocation, one set of trig calls, C(ν)ν by cross products.
    #[inline]
    pub fn derivative(
        &self,
        x: &State12,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> State12 {
        self.derivative_with(x, &EulerTrig::new(x[3], x[4], x[5]), tau, current_ned)
    }

    /// [`Vehicle::derivative`] with the sines and cosines of x's Euler angles given (`t` must
    /// be `EulerTrig::new(x[3], x[4], x[5])`): the simulator's controller has them already for
    /// the state its RK4 step starts from.
    ///
    /// When M is diagonal (the MMT-300: r_g = 0 and a diagonal M_A) the equations are written
    /// out as their few non-zero products (`derivative_diagonal`), equal to the
    /// matrix form to rounding.
    #[inline]
    pub fn derivative_with(
        &self,
        x: &State12,
        t: &EulerTrig,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> State12 {
        match &self.diagonal {
            // the truth and paper mode: D(ν_r)ν_r inlined (`damping_exact`, the same bits)
            Some(d) if self.damping.is_exact() => {
                Self::derivative_diagonal::<true, false>(self, d, x, t, tau, current_ned)
            }
            Some(d) => Self::derivative_diagonal::<false, false>(self, d, x, t, tau, current_ned),
            None => self.derivative_matrix(x, t, tau, current_ned),
        }
    }

    /// [`Vehicle::derivative_with`] in matrix form, for any M (the reference the scalar form
    /// is tested against).
    #[inline]
    fn derivative_matrix(
        &self,
        x: &State12,
        t: &EulerTrig,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> State12 {
        let t = *t;
        let rot = kinematics::rotation(&t);
        let v1 = Vector3::new(x[6], x[7], x[8]);
        let v2 = Vector3::new(x[9], x[10], x[11]);
        // eq. (5)
        let p_dot = rot * v1;
        let a_dot = kinematics::euler_rate(&t) * v2;
        // Relative velocity (the current as J^T f_e of eq. 3); in still water ν_r = ν and
        // ν̇_c = 0 without the products (the same values: R^T·0 = 0)
        let still = current_ned.x == 0.0 && current_ned.y == 0.0 && current_ned.z == 0.0;
        let (v1r, vc_dot) = if still {
            (v1, Vector3::zeros())
        } else {
            let vc = rot.transpose() * current_ned;
            (v1 - vc, vc.cross(&v2))
        };
        // eq. (16) as cross products, eq. (22), eq. (17)
        let c = coriolis_times_nu(&self.blocks, &v1r, &v2);
        let d = self.damping.damping(&v1r, &v2);
        let g = restoring::restoring_from_net(self.net, t.phi, t.theta);
        // eq. (6)
        let rhs = tau - c - d - g;
        let nu_dot = self.mass_inverse * rhs;
        State12::from_column_slice(&[
            p_dot.x,
            p_dot.y,
            p_dot.z,
            a_dot.x,
            a_dot.y,
            a_dot.z,
            nu_dot[0] + vc_dot.x,
            nu_dot[1] + vc_dot.y,
            nu_dot[2] + vc_dot.z,
            nu_dot[3],
            nu_dot[4],
            nu_dot[5],
        ])
    }

    /// Eq. (6) for a diagonal M = diag(m) with M⁻¹ = diag(inv), written as its few non-zero
    /// products: R_zyx and T(Θ) entry by entry (eq. 5), C(ν_r)ν_r of eq. (16) with
    /// a₁ = M₁₁ν_r1, a₂ = M₂₂ν₂ diagonal, so ν_r1 × a₁ = [(m₃ − m₂)v w, (m₁ − m₃)w u,
    /// (m₂ − m₁)u v] and likewise ν₂ × a₂ (the differences precomputed), D(ν_r)ν_r (eq. 22)
    /// and g(η) (eq. 17) as their scalar formulas. The matrix form
    /// ([`Vehicle::derivative_matrix`]) sums the same terms with its zero products and in
    /// another order: the two agree to rounding (a test checks 10⁻¹³ relative).
    ///
    /// `EXACT` (the caller has checked [`DampingCoefficients::is_exact`]): D(ν_r)ν_r through
    /// [`DampingCoefficients::damping_exact`], always inlined, the same operations as
    /// [`DampingCoefficients::damping`] — without the call, across which every live value
    /// of this function was saved to the stack and reloaded (all vector registers are the
    /// caller's to save).
    ///
    /// Always inlined, into its two callers: [`Vehicle::derivative_with`] (both `EXACT`
    /// copies; out of line itself where LLVM chooses) and `ExactDiagonal::eval` (the truth's
    /// RK4 stage, kept out of line). It was an `#[inline]` wrapper around an
    /// `#[inline(always)]` body until the eleventh session; merged, the machine code of
    /// `cycle_ab` and `sim_parts` is the same instruction for instruction (objdump, the
    /// symbols' LLVM hash suffixes aside): LLVM had inlined the wrapper into
    /// `derivative_with` already.
    #[inline(always)]
    fn derivative_diagonal<const EXACT: bool, const FUSED: bool>(
        &self,
        dg: &Diagonal,
        x: &State12,
        t: &EulerTrig,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> State12 {
        let (sf, cf) = t.phi;
        let (st, ct) = t.theta;
        let (sp, cp) = t.psi;
        let (u, v, w) = (x[6], x[7], x[8]);
        let (p, q, r) = (x[9], x[10], x[11]);
        // eq. (5): R_zyx (kinematics::rotation) and T(Θ) (kinematics::euler_rate)
        let m = mac::<FUSED>;
        let (cpst, spst) = (cp * st, sp * st);
        let r00 = cp * ct;
        let r01 = m(cpst, sf, -(sp * cf));
        let r02 = m(cpst, cf, sp * sf);
        let r10 = sp * ct;
        let r11 = m(spst, sf, cp * cf);
        let r12 = m(spst, cf, -(cp * sf));
        let r20 = -st;
        let r21 = ct * sf;
        let r22 = ct * cf;
        let ict = 1.0 / kinematics::floored_cos(ct);
        let (sq, cr) = (sf * q, cf * r);
        let pos = [
            m(r02, w, m(r01, v, r00 * u)),
            m(r12, w, m(r11, v, r10 * u)),
            m(r22, w, m(r21, v, r20 * u)),
        ];
        let att = [
            m(sq + cr, st * ict, p),
            m(cf, q, -(sf * r)),
            (sq + cr) * ict,
        ];
        // ν_r = ν₁ − Rᵀc and ν̇_c = Rᵀc × ν₂ (none in still water)
        let still = current_ned.x == 0.0 && current_ned.y == 0.0 && current_ned.z == 0.0;
        let (ur, vr, wr, cx, cy, cz) = if still {
            (u, v, w, 0.0, 0.0, 0.0)
        } else {
            let (c0, c1, c2) = (current_ned.x, current_ned.y, current_ned.z);
            let vcx = m(r20, c2, m(r10, c1, r00 * c0));
            let vcy = m(r21, c2, m(r11, c1, r01 * c0));
            let vcz = m(r22, c2, m(r12, c1, r02 * c0));
            (
                u - vcx,
                v - vcy,
                w - vcz,
                m(vcy, r, -(vcz * q)),
                m(vcz, p, -(vcx * r)),
                m(vcx, q, -(vcy * p)),
            )
        };
        // eq. (16): C(ν_r)ν_r = [ν₂ × a₁; ν_r1 × a₁ + ν₂ × a₂]
        let c = coriolis_diagonal_with::<FUSED>(&dg.m, &dg.differences, [ur, vr, wr], [p, q, r]);
        // eq. (22) and eq. (17)
        let (v1r, v2) = (Vector3::new(ur, vr, wr), Vector3::new(p, q, r));
        let d = if EXACT {
            self.damping.damping_exact_with::<FUSED>(&v1r, &v2)
        } else {
            self.damping.damping(&v1r, &v2)
        };
        let g = restoring::restoring_from_net_with::<FUSED>(self.net, t.phi, t.theta);
        // eq. (6): ν̇ = M⁻¹(τ − C − D − g) + ν̇_c
        let nu = |i: usize| dg.inv[i] * (tau[i] - c[i] - d[i] - g[i]);
        let nuc = |i: usize, ci: f64| m(dg.inv[i], tau[i] - c[i] - d[i] - g[i], ci);
        State12::from([
            pos[0],
            pos[1],
            pos[2],
            att[0],
            att[1],
            att[2],
            nuc(0, cx),
            nuc(1, cy),
            nuc(2, cz),
            nu(3),
            nu(4),
            nu(5),
        ])
    }

    /// ∂ν̇/∂x (6 × 12; the position columns are zero) and ∂ν̇/∂[c_N, c_E, c_D] (6 × 3) of
    /// [`Vehicle::derivative`] in closed form (C(ν)ν and D(ν)ν are polynomial in ν, g(η) is
    /// trigonometric in φ, θ; τ enters additively). With ν_r = [ν₁ − v_c; ν₂], v_c = Rᵀc and
    /// r(ν_r, η) = τ − C(ν_r)ν_r − D(ν_r)ν_r − g(η), ν̇ = M⁻¹ r + [v_c × ν₂; 0]:
    /// ∂ν̇/∂ν = M⁻¹ ∂r/∂ν_r + [[0, S(v_c)], [0, 0]];
    /// ∂ν̇/∂α = M⁻¹(−∂r/∂ν_r1 · ∂v_c/∂α − ∂g/∂α) − [S(ν₂) ∂v_c/∂α; 0] for α = φ, θ, ψ with
    /// ∂v_c/∂α = (∂R/∂α)ᵀc; the current columns likewise with ∂v_c/∂c_k = Rᵀe_k. The third
    /// (down) column is the vertical water velocity's, a default-mode state (`nav::tight`,
    /// `VERTICAL_CURRENT`): in a pitched vehicle it moves u as well as w, and through the
    /// drag and Coriolis terms q, in proportion to the speed. The filter's process model uses it in place of forward differences (a test checks it
    /// against central differences of [`Vehicle::derivative`]).
    pub fn dynamics_jacobian(
        &self,
        x: &State12,
        current_ned: &Vector3<f64>,
    ) -> (SMatrix<f64, 6, 12>, SMatrix<f64, 6, 3>) {
        let t = EulerTrig::new(x[3], x[4], x[5]);
        let rot = kinematics::rotation(&t);
        let v1 = Vector3::new(x[6], x[7], x[8]);
        let v2 = Vector3::new(x[9], x[10], x[11]);
        let vc = rot.transpose() * current_ned;
        let v1r = v1 - vc;
        // ∂r/∂ν_r
        let jr = -(coriolis_jacobian(&self.blocks, &v1r, &v2)
            + self.damping.damping_jacobian(&v1r, &v2));
        let minv = |v: &Vector6<f64>| match &self.diagonal {
            Some(d) => Vector6::from(d.inv).component_mul(v),
            None => self.mass_inverse * v,
        };
        let mut j = SMatrix::<f64, 6, 12>::zeros();
        for c in 0..6 {
            let col = minv(&jr.column(c).into_owned());
            j.set_column(6 + c, &col);
        }
        let svc = inertia::skew(&vc);
        for r in 0..3 {
            for c in 0..3 {
                j[(r, 9 + c)] += svc[(r, c)];
            }
        }
        let (w, b, rg, rb) = self.ballast();
        let (g_phi, g_theta) = restoring::restoring_partials(w, b, rg, rb, t.phi, t.theta);
        let jr1 = jr.fixed_view::<6, 3>(0, 0).into_owned();
        let s2 = inertia::skew(&v2);
        // the column of a change dv_c of the current's body-frame projection (plus ∂g)
        let through_current = |dvc: &Vector3<f64>, dg: &Vector6<f64>| {
            let mut col = minv(&(-(jr1 * dvc) - dg));
            let dvc_dot = -(s2 * dvc);
            for r in 0..3 {
                col[r] += dvc_dot[r];
            }
            col
        };
        let parts = kinematics::rotation_partials(&t);
        let dgs = [g_phi, g_theta, Vector6::zeros()];
        for k in 0..3 {
            let dvc = parts[k].transpose() * current_ned;
            j.set_column(3 + k, &through_current(&dvc, &dgs[k]));
        }
        let mut jc = SMatrix::<f64, 6, 3>::zeros();
        for k in 0..3 {
            let dvc = rot.row(k).transpose();
            jc.set_column(k, &through_current(&dvc, &Vector6::zeros()));
        }
        (j, jc)
    }

    /// One fixed-step RK4 step of eq. (6) over `dt` seconds with τ and current held.
    /// The Euler angles are not wrapped (the caller wraps for display). Stages 2–4 take
    /// their sines and cosines from stage 1's by angle addition ([`EulerTrig::stepped`]),
    /// which agrees with `sin_cos` to a few ulps: the step is RK4 to rounding, not
    /// bit-identical to four [`Vehicle::derivative`] calls.
    #[inline]
    pub fn rk4_step(
        &self,
        x: &State12,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
        dt: f64,
    ) -> State12 {
        self.rk4_step_with(x, &EulerTrig::new(x[3], x[4], x[5]), tau, current_ned, dt)
    }

    /// [`Vehicle::rk4_step`] with the sines and cosines of x's Euler angles given (see
    /// [`Vehicle::derivative_with`]); the same numbers as [`Vehicle::rk4_step`].
    #[inline]
    pub fn rk4_step_with(
        &self,
        x: &State12,
        t: &EulerTrig,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
        dt: f64,
    ) -> State12 {
        self.rk4_step_halves(x, t, tau, [current_ned, current_ned], dt)
    }

    /// [`Vehicle::rk4_step_with`] with the current held at `current_ned[0]` over the first half
    /// of the step and at `current_ned[1]` over the second (the simulator's half-step grid of
    /// the gust, see [`crate::disturbance`]): stages 1 and 2 (t, and t + dt/2 predicted from
    /// the left) take the first, stages 3 and 4 (t + dt/2 corrected, and t + dt) the second.
    /// RK4's weights 1/6 + 2/6 | 2/6 + 1/6 then give each half's current exactly half the
    /// step, so a current entering linearly is integrated as its two holds; with equal halves
    /// this is plain RK4, the same operations as one current for the whole step.
    #[inline]
    pub fn rk4_step_halves(
        &self,
        x: &State12,
        t: &EulerTrig,
        tau: &Vector6<f64>,
        current_ned: [&Vector3<f64>; 2],
        dt: f64,
    ) -> State12 {
        match &self.diagonal {
            // the truth's vehicle (and paper mode's process model)
            Some(d) if self.damping.is_exact() => crate::simd::with_avx(ExactRk4 {
                f: ExactDiagonalInline { v: self, d, tau },
                x,
                t,
                current_ned,
                dt,
            }),
            _ => Self::rk4_stages(&General { v: self, tau }, x, t, current_ned, dt),
        }
    }

    /// The truth's RK4 step ([`Vehicle::rk4_step_halves`]'s stages, currents and trig) with
    /// fused multiply–adds where a product meets a sum: in eq. (6) (the rotation and the
    /// kinematics, ν̇_c, the Coriolis, damping and restoring sums, ν̇ + ν̇_c) and in the
    /// stages' x + k·s and the weighted sum. One rounding in place of two shortens each
    /// stage's chain of dependent operations (the simulator's step waits on four of them);
    /// the step moves at rounding level from [`Vehicle::rk4_step_halves`]. Where the CPU has
    /// AVX and FMA, a copy compiled for both (the evaluations inlined, one instruction a
    /// fused operation); elsewhere the same operations through the library's `fma` (the same
    /// bits, slowly on a CPU without the instruction: a test compares the copies). For a
    /// vehicle without a diagonal M or with the filter's linearised damping (never the
    /// shipped truth), [`Vehicle::rk4_step_halves`] itself.
    #[inline]
    pub fn rk4_step_truth(
        &self,
        x: &State12,
        t: &EulerTrig,
        tau: &Vector6<f64>,
        current_ned: [&Vector3<f64>; 2],
        dt: f64,
    ) -> State12 {
        match &self.diagonal {
            Some(d) if self.damping.is_exact() => crate::simd::with_avx_fma(TruthRk4 {
                f: FusedDiagonal { v: self, d, tau },
                x,
                t,
                current_ned,
                dt,
            }),
            _ => self.rk4_step_halves(x, t, tau, current_ned, dt),
        }
    }

    /// RK4 of ẋ = `f(x, trig(x), current)` over `dt`, the current `current_ned[0]` in the
    /// first two stages and `current_ned[1]` in the last two (see
    /// [`Vehicle::rk4_step_halves`]); stages 2–4 take their sines and cosines from x's by
    /// angle addition ([`EulerTrig::stepped`]).
    #[inline(always)]
    fn rk4_stages(
        f: &impl Eq6,
        x: &State12,
        t: &EulerTrig,
        current_ned: [&Vector3<f64>; 2],
        dt: f64,
    ) -> State12 {
        Self::rk4_stages_with::<false>(f, x, t, current_ned, dt)
    }

    /// [`Vehicle::rk4_stages`], `FUSED`: each x + k·s and the weights' sum by fused
    /// multiply–adds (the truth's step, [`Vehicle::rk4_step_truth`]; unfused, the same
    /// operations as written `x + k * s`).
    #[inline(always)]
    fn rk4_stages_with<const FUSED: bool>(
        f: &impl Eq6,
        x: &State12,
        t: &EulerTrig,
        current_ned: [&Vector3<f64>; 2],
        dt: f64,
    ) -> State12 {
        let [c0, c1] = current_ned;
        // x + k·s, element by element (fused: one rounding each)
        let ax = |k: &State12, s: f64| -> State12 {
            State12::from(std::array::from_fn::<f64, 12, _>(|i| {
                mac::<FUSED>(k[i], s, x[i])
            }))
        };
        // the stages' sines and cosines from x's by angle addition (EulerTrig::stepped)
        let angles = |x: &State12| [x[3], x[4], x[5]];
        let a0 = angles(x);
        let k1 = f.eval(x, t, c0);
        let x2 = ax(&k1, 0.5 * dt);
        let k2 = f.eval(&x2, &t.stepped(a0, angles(&x2)), c0);
        let x3 = ax(&k2, 0.5 * dt);
        let k3 = f.eval(&x3, &t.stepped(a0, angles(&x3)), c1);
        let x4 = ax(&k3, dt);
        let k4 = f.eval(&x4, &t.stepped(a0, angles(&x4)), c1);
        let sum = State12::from(std::array::from_fn::<f64, 12, _>(|i| {
            mac::<FUSED>(k2[i] + k3[i], 2.0, k1[i]) + k4[i]
        }));
        ax(&sum, dt / 6.0)
    }

    /// Weight, buoyancy, r_g and r_b: the arguments of eq. (17).
    #[inline]
    fn ballast(&self) -> (f64, f64, &Vector3<f64>, &Vector3<f64>) {
        (self.weight, self.buoyancy, &self.r_g, &self.r_b)
    }

    /// Kinetic energy ½νᵀMν, J (M includes the added mass).
    pub fn kinetic_energy(&self, x: &State12) -> f64 {
        let nu = Vector6::from_fn(|i, _| x[6 + i]);
        0.5 * nu.dot(&(self.mass_matrix * nu))
    }

    /// Kinetic plus gravitational/buoyancy potential energy relative to a level vehicle, J.
    pub fn mechanical_energy(&self, x: &State12) -> f64 {
        self.kinetic_energy(x)
            + restoring::potential_energy(
                self.weight,
                self.buoyancy,
                &self.r_g,
                &self.r_b,
                x[2],
                (x[3], x[4]),
            )
    }
}

/// Eq. (6) with τ held, as [`Vehicle::rk4_stages`] evaluates it.
trait Eq6 {
    /// ẋ at `x` (`t` its Euler angles' sines and cosines) with the current `c` (NED).
    fn eval(&self, x: &State12, t: &EulerTrig, c: &Vector3<f64>) -> State12;
}

/// Eq. (6) through [`Vehicle::derivative_with`], any vehicle.
struct General<'a> {
    v: &'a Vehicle,
    tau: &'a Vector6<f64>,
}

impl Eq6 for General<'_> {
    #[inline(always)]
    fn eval(&self, x: &State12, t: &EulerTrig, c: &Vector3<f64>) -> State12 {
        self.v.derivative_with(x, t, self.tau, c)
    }
}

/// Eq. (6) for a diagonal M and the exact damping (`derivative_diagonal::<true, FUSED>`, what
/// [`Vehicle::derivative_with`] evaluates for such a vehicle unfused), without the dispatch.
///
/// Not inlined into the baseline RK4 step: the four evaluations inlined into one body took
/// fewer instructions (callgrind of the 300 s paper simulation 85.9 M → 83.7 M) and more
/// time (1.05×, 25 interleaved pairs of `cycle_ab sim paper 1 5`, load ≈ 8). The AVX copy
/// of [`DiagonalRk4`] inlines them ([`DiagonalInline`]): 0.96× the time of the baseline
/// step's simulation (12 pairs, load ≈ 3.5). The out-of-line call of
/// [`DiagonalInline`]'s evaluation, which holds the one copy of it.
struct ExactDiagonal<'a, const FUSED: bool>(DiagonalInline<'a, FUSED>);

impl<const FUSED: bool> Eq6 for ExactDiagonal<'_, FUSED> {
    #[inline(never)]
    fn eval(&self, x: &State12, t: &EulerTrig, c: &Vector3<f64>) -> State12 {
        self.0.eval(x, t, c)
    }
}

/// Eq. (6) for a diagonal M and the exact damping, always inlined: the evaluations of the
/// AVX copies of the RK4 steps ([`DiagonalRk4`]), which compile inside them with their target
/// features; [`ExactDiagonal`] calls it out of line. `FUSED`: with fused multiply–adds where
/// a product meets a sum (the truth's step, [`Vehicle::rk4_step_truth`]).
struct DiagonalInline<'a, const FUSED: bool> {
    v: &'a Vehicle,
    d: &'a Diagonal,
    tau: &'a Vector6<f64>,
}

/// The unfused evaluation ([`Vehicle::rk4_step_halves`]: paper mode's process model).
type ExactDiagonalInline<'a> = DiagonalInline<'a, false>;
/// The fused evaluation ([`Vehicle::rk4_step_truth`]: the truth).
type FusedDiagonal<'a> = DiagonalInline<'a, true>;

impl<const FUSED: bool> Eq6 for DiagonalInline<'_, FUSED> {
    #[inline(always)]
    fn eval(&self, x: &State12, t: &EulerTrig, c: &Vector3<f64>) -> State12 {
        self.v
            .derivative_diagonal::<true, FUSED>(self.d, x, t, self.tau, c)
    }
}

/// An RK4 step for a diagonal M and the exact damping: the stages of
/// [`Vehicle::rk4_stages_with`] calling `derivative_diagonal::<true, FUSED>` without the
/// dispatch of each call.
///
/// Unfused ([`ExactRk4`], [`Vehicle::rk4_step_halves`]), through [`crate::simd::with_avx`]:
/// the AVX copy (no FMA: the same bits — a test compares the two copies) inlines the four
/// eq. (6) evaluations ([`DiagonalInline`]), the baseline copy calls them out of line
/// ([`ExactDiagonal`]). Why: the VEX encoding's three-operand forms drop the register copies
/// that SSE2's two-operand forms need (eq. (6) 322 → 234 instructions a call out of line),
/// and with the evaluations inlined the step keeps τ, M⁻¹ and the coefficients in registers
/// across the stages instead of a call's argument set-up, 96-byte return and reload
/// (callgrind `cycle_ab sim paper 1 1`: eq. (6) and the step 26.60 M → 19.22 M).
///
/// Fused ([`TruthRk4`], [`Vehicle::rk4_step_truth`]), through [`crate::simd::with_avx_fma`]:
/// the AVX + FMA copy and the portable copy (`mul_add` through the library's `fma`) make the
/// same operations, the same bits, both with the evaluations inlined.
struct DiagonalRk4<'a, const FUSED: bool> {
    f: DiagonalInline<'a, FUSED>,
    x: &'a State12,
    t: &'a EulerTrig,
    current_ned: [&'a Vector3<f64>; 2],
    dt: f64,
}

/// The unfused step ([`Vehicle::rk4_step_halves`]).
type ExactRk4<'a> = DiagonalRk4<'a, false>;
/// The fused step ([`Vehicle::rk4_step_truth`]).
type TruthRk4<'a> = DiagonalRk4<'a, true>;

impl<const FUSED: bool> crate::simd::Kernel for DiagonalRk4<'_, FUSED> {
    type Out = State12;

    #[inline(always)]
    fn run<const AVX: bool>(self) -> State12 {
        let Self {
            f,
            x,
            t,
            current_ned,
            dt,
        } = self;
        if AVX || FUSED {
            Vehicle::rk4_stages_with::<FUSED>(&f, x, t, current_ned, dt)
        } else {
            Vehicle::rk4_stages_with::<FUSED>(&ExactDiagonal(f), x, t, current_ned, dt)
        }
    }
}

/// Eq. (16) for a diagonal mass matrix, C(ν_r)ν_r = [ν₂ × a₁; ν_r1 × a₁ + ν₂ × a₂] with
/// a₁ = M₁₁ν_r1, written out: `m` the diagonal masses (the first three are read), `differences` the six mass
/// differences that multiply the products of ν (the moment rows), `nu_r1` = [u v w]_r,
/// `nu2` = [p q r]. The vehicle's dynamics and the mismatch factors' columns
/// (`nav::mismatch`, with the masses' changes in place of the masses) share it.
#[inline(always)]
pub(crate) fn coriolis_diagonal(
    m: &[f64; 6],
    differences: &[f64; 6],
    nu_r1: [f64; 3],
    nu2: [f64; 3],
) -> [f64; 6] {
    coriolis_diagonal_with::<false>(m, differences, nu_r1, nu2)
}

/// [`coriolis_diagonal`], `FUSED`: each product's sum as one fused multiply–add ([`mac`]).
#[inline(always)]
pub(crate) fn coriolis_diagonal_with<const FUSED: bool>(
    m: &[f64; 6],
    differences: &[f64; 6],
    nu_r1: [f64; 3],
    nu2: [f64; 3],
) -> [f64; 6] {
    let [u, v, w] = nu_r1;
    let [p, q, r] = nu2;
    let (a1x, a1y, a1z) = (m[0] * u, m[1] * v, m[2] * w);
    let dm = differences;
    let f = mac::<FUSED>;
    [
        f(q, a1z, -(r * a1y)),
        f(r, a1x, -(p * a1z)),
        f(p, a1y, -(q * a1x)),
        f(dm[0] * v, w, dm[3] * q * r),
        f(dm[1] * w, u, dm[4] * r * p),
        f(dm[2] * u, v, dm[5] * p * q),
    ]
}

/// a·b + c: one fused multiply–add (one rounding) when `FUSED`, else the product rounded and
/// then the sum (the same as writing `a * b + c`).
#[inline(always)]
pub(crate) fn mac<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}
