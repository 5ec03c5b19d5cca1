//! The model-mismatch factors as filter states (default mode, `nav::tight::MISMATCH`): the
//! columns ∂ν̇/∂k of the four `[disturbance.mismatch]` factors k = [thrust k_T, damping k_D,
//! added mass k_A, mass k_m] at k = 1, in closed form.
//!
//! The truth's vehicle is the model's with τ_t = k_T τ, D_t = k_D D, and the masses, their
//! Coriolis differences (eq. 16 for a diagonal M) and eq. (17)'s constant factors of a vehicle
//! whose mass is k_m m and whose water density is k_A ρ (`sim::truth_params`). Each of those is
//! linear in its factor, so the model's eq. (6) with the factors, to first order in k − 1
//! (M_t⁻¹ ≈ M⁻¹ − M⁻¹ΔM M⁻¹), is
//!
//! ```text
//! ν̇(k) ≈ ν̇ + M⁻¹ [ τ, −D(ν_r)ν_r, −(∂M/∂k_A ν̇ + ∂C/∂k_A(ν_r)ν_r + ∂g/∂k_A),
//!                   −(∂M/∂k_m ν̇ + ∂C/∂k_m(ν_r)ν_r + ∂g/∂k_m) ] (k − 1)
//! ```
//!
//! the signed versions of the terms whose magnitudes `process_noise::ProcessNoise::
//! mismatch_acceleration` sums as a bound (that module's docs, with ν_r the relative velocity
//! and ν̇ the model's mean acceleration over the step). ∂M/∂k is the change of the diagonal
//! masses between the factor at 2 and at 1 (exact: every mass is linear in m and in ρ), and
//! likewise the Coriolis differences and the restoring factors.
//!
//! A departure from the paper (whose model is exact), named here, in `nav::tight` and in the
//! model README: the filter's transition gets Φ[ν, k] = J·dt and its mean ν + J·(k̂ − 1)·dt,
//! so the correlated part of the model error is carried in P, not as white noise. The mean
//! and Φ's columns are taken to all orders in k − 1 for the diagonal M
//! ([`MismatchColumns::all_orders`]: per axis M/M_t(k̂)·J δk, exact; the first-order mean
//! left −(ΔM/M)·J δk, in the transit of field.toml a mean residual of 6–7·10⁻⁴ m/s² on u and
//! w and 4–5·10⁻⁴ rad/s² on q at the truth's factors, against 0.7–1·10⁻⁴ and 2·10⁻⁴ to all
//! orders; `rate_noise_budget` in `tests/field_state_consistency.rs`). The mean is carried
//! through the Heun step ([`heun_increment`]: dt·a + dt²/2·F·a for the rate correction a,
//! not dt·a added after it), which leaves 7·10⁻⁶ rad/s² on q, 7·10⁻⁵ and −3·10⁻⁵ m/s² on u
//! and w, as the filter's Heun step with the truth's own parameters does (2·10⁻⁵, 6·10⁻⁵,
//! −2·10⁻⁵: the thrust noise's and the integrator's). The lag term then covers none of the
//! mismatch (`CommandNoise::mismatch_residual` zero, `scenario::tuning::command_noise`).
//! Inactive (zero columns) for a non-diagonal M.

use nalgebra::{SMatrix, SVector, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::process_noise::Step;
use crate::vehicle::{restoring, Vehicle, VehicleParams};

/// The factors' increment of the navigation state over one Heun step of `dt`, for their
/// rate correction a = `rate` on ν (ν̇(k̂) − ν̇(1), [`MismatchColumns::all_orders`]) and the
/// step's F (∂ẋ/∂x of eq. 6 at the prior state): dt·[0; a] + dt²/2·F·[0; a].
///
/// Why: Heun's step of ẋ = f(x) + [0; a] is x + dt/2·(k₁ + k₂) with k₁ = f(x) + [0; a] and
/// k₂ = f(x + dt·k₁) + [0; a] ≈ f(x + dt·f(x)) + F·dt·[0; a] + [0; a], so it exceeds the
/// step without the factors by dt·[0; a] + dt²/2·F·[0; a] (exactly, for a linear f): the
/// axis's own damping acting on the correction within the step, and its carry into the
/// position and attitude rows. Added after the step as dt·a alone, the correction missed
/// λ·dt/2 of itself on an axis with damping λ (pitch: 2·10⁻⁴ of a 4·10⁻³ rad/s² mismatch in
/// the transit of field.toml, `rate_noise_budget` in `tests/field_state_consistency.rs`), a
/// signed, steady error that the factor estimates and the lag term absorbed. The
/// discretisation is the project's (the paper's model is continuous and has no factors).
#[inline]
pub fn heun_increment(
    f: &SMatrix<f64, 12, 12>,
    rate: &Vector6<f64>,
    dt: f64,
) -> crate::state::State12 {
    let h = 0.5 * dt * dt;
    let mut out = crate::state::State12::zeros();
    for r in 0..12 {
        let mut v = 0.0;
        for (k, a) in rate.iter().enumerate() {
            v += f[(r, 6 + k)] * a;
        }
        out[r] = h * v;
    }
    for (k, a) in rate.iter().enumerate() {
        out[6 + k] += a * dt;
    }
    out
}

/// The number of factor states: thrust, damping, added mass, mass.
pub const FACTORS: usize = 4;

/// The per-unit-factor constants of the two mass-like factors (added mass, mass).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MismatchColumns {
    /// diag M⁻¹ of the model.
    inv_mass: [f64; 6],
    /// ∂(diag M)/∂k for k_A and k_m.
    mass: [[f64; 6]; 2],
    /// ∂(Coriolis differences of eq. 16)/∂k for k_A and k_m.
    coriolis: [[f64; 6]; 2],
    /// ∂(w − b, r_g w − r_b b)/∂k for k_A and k_m (eq. 17's constant factors).
    restoring: [[f64; 4]; 2],
    /// M is diagonal (the closed form applies).
    active: bool,
}

fn diag(v: &Vehicle) -> [f64; 6] {
    std::array::from_fn(|i| v.mass_matrix[(i, i)])
}

fn net(p: &VehicleParams) -> [f64; 4] {
    let (a, b, c, e) = restoring::net(
        p.weight(),
        p.buoyancy_n(),
        &Vector3::from(p.r_g),
        &Vector3::from(p.r_b),
    );
    [a, b, c, e]
}

impl MismatchColumns {
    /// The constants of `vehicle` (the filter's model).
    pub fn new(vehicle: &Vehicle) -> Self {
        let minv = vehicle.mass_inverse;
        let m = &vehicle.mass_matrix;
        let diagonal =
            (0..6).all(|i| (0..6).all(|j| i == j || (minv[(i, j)] == 0.0 && m[(i, j)] == 0.0)));
        let p = &vehicle.params;
        let m0 = diag(vehicle);
        let c0 = crate::vehicle::mass_differences(&m0);
        let g0 = net(p);
        // the factor at 2 against at 1: each quantity is linear in m and in ρ
        let mut with_added = p.clone();
        with_added.rho *= 2.0;
        let mut with_mass = p.clone();
        with_mass.mass *= 2.0;
        let mut mass = [[0.0; 6]; 2];
        let mut coriolis = [[0.0; 6]; 2];
        let mut rest = [[0.0; 4]; 2];
        for (f, q) in [with_added, with_mass].into_iter().enumerate() {
            let mi = diag(&Vehicle::new(q.clone()));
            let ci = crate::vehicle::mass_differences(&mi);
            let gi = net(&q);
            for k in 0..6 {
                mass[f][k] = mi[k] - m0[k];
                coriolis[f][k] = ci[k] - c0[k];
            }
            for k in 0..4 {
                rest[f][k] = gi[k] - g0[k];
            }
        }
        let all_finite = mass
            .iter()
            .chain(&coriolis)
            .flatten()
            .chain(rest.iter().flatten())
            .all(|v| v.is_finite());
        Self {
            inv_mass: std::array::from_fn(|i| minv[(i, i)]),
            mass,
            coriolis,
            restoring: rest,
            active: diagonal && all_finite,
        }
    }

    /// ∂ν̇/∂k (6 × [`FACTORS`]) at k = 1 for the step (module docs); τ the commanded body
    /// force. Zero columns when inactive or where a value is not finite (the factors are then
    /// uncoupled for the step, never a NaN).
    #[inline]
    pub fn columns(
        &self,
        vehicle: &Vehicle,
        step: &Step,
        tau: &Vector6<f64>,
    ) -> SMatrix<f64, 6, FACTORS> {
        let mut j = SMatrix::<f64, 6, FACTORS>::zeros();
        if !self.active || !(step.dt > 0.0) {
            return j;
        }
        let Step {
            f,
            x,
            next,
            current,
            dt,
        } = *step;
        // R(η₂) from F's kinematic rows (∂ṗ/∂ν₁ = R, eq. 1)
        let r = |i: usize, k: usize| f[(i, 6 + k)];
        let (c_n, c_e, c_d) = (current.x, current.y, current.z);
        // ν_r = ν₁ − Rᵀc (eq. 3)
        let vr: [f64; 3] =
            std::array::from_fn(|k| x[6 + k] - (r(0, k) * c_n + r(1, k) * c_e + r(2, k) * c_d));
        let (u, v, w) = (vr[0], vr[1], vr[2]);
        let (p, q, rr) = (x[9], x[10], x[11]);
        // eq. (22) at ν_r
        let d = vehicle
            .damping
            .damping(&Vector3::new(u, v, w), &Vector3::new(p, q, rr));
        // eq. (17)'s trigonometric factors: sin θ = −R₂₀, cos θ sin φ = R₂₁, cos θ cos φ = R₂₂
        let (sth, ctsf, ctcf) = (-r(2, 0), r(2, 1), r(2, 2));
        let inv_dt = 1.0 / dt;
        for i in 0..6 {
            j[(i, 0)] = self.inv_mass[i] * tau[i];
            j[(i, 1)] = -self.inv_mass[i] * d[i];
        }
        for fct in 0..2 {
            let dm = &self.mass[fct];
            let dd = &self.coriolis[fct];
            let (wb, mx, my, mz) = (
                self.restoring[fct][0],
                self.restoring[fct][1],
                self.restoring[fct][2],
                self.restoring[fct][3],
            );
            // eq. (16) with the mass change: [ν₂ × a₁; ν_r1 × a₁ + ν₂ × a₂], a₁ = ΔM₁₁ν_r1
            let c = crate::vehicle::coriolis_diagonal(dm, dd, [u, v, w], [p, q, rr]);
            // eq. (17) with the change of its constant factors (restoring::restoring_from_net)
            let g = [
                wb * sth,
                -wb * ctsf,
                -wb * ctcf,
                -my * ctcf + mz * ctsf,
                mz * sth + mx * ctcf,
                -mx * ctsf - my * sth,
            ];
            for i in 0..6 {
                let nu_dot = (next[6 + i] - x[6 + i]) * inv_dt;
                j[(i, 2 + fct)] = -self.inv_mass[i] * (dm[i] * nu_dot + c[i] + g[i]);
            }
        }
        if !j.iter().all(|v| v.is_finite()) {
            j.fill(0.0);
        }
        j
    }

    /// M_ii / M̂_t,ii per axis at the estimate `dk` = k̂ − 1: the model's diagonal mass over
    /// the truth's with the estimated added-mass and mass factors (ΔM_ii = ΔM_ii,A δk_A +
    /// ΔM_ii,m δk_m, each mass linear in its factor); 1 where a mass would fall below half
    /// the model's, a value is not finite, or the closed form does not apply.
    #[inline]
    pub fn mass_scale(&self, dk: &SVector<f64, FACTORS>) -> [f64; 6] {
        std::array::from_fn(|i| {
            let ratio = self.inv_mass[i] * (self.mass[0][i] * dk[2] + self.mass[1][i] * dk[3]);
            if self.active && ratio > -0.5 && ratio.is_finite() {
                1.0 / (1.0 + ratio)
            } else {
                1.0
            }
        })
    }

    /// The factors' term of ν̇ to all orders in k − 1 and its Jacobian, from the first-order
    /// columns `j` ([`MismatchColumns::columns`]) at the estimate `dk` = k̂ − 1: per axis of
    /// the diagonal M,
    ///
    /// ```text
    /// ν̇(k) − ν̇(1) = s_i(k)·(J δk)_i,   s_i = M_ii / (M_ii + ΔM_ii(δk))
    /// ∂/∂δk_l = s_i J_il − s_i² (J δk)_i ΔM_ii,l / M_ii
    /// ```
    ///
    /// with ΔM_ii(δk) = ΔM_ii,A δk_A + ΔM_ii,m δk_m (each mass is linear in its factor). Exact
    /// for a diagonal M: with r the model's forces and Δr their change (linear in k, as the
    /// columns are), ν̇(k) − ν̇(1) = (r + Δr)/(M + ΔM) − r/M = M/(M + ΔM)·(Δr − ΔM r/M)/M.
    /// Why: the first-order mean J δk leaves −(ΔM/M)·J δk, which the lag term covered as a
    /// bound (`CommandNoise::mismatch_residual`, the prior's |ΔM|/M), a signed, slowly varying
    /// error the states can carry instead. Returns the rate correction (ν̇(k) − ν̇(1), which
    /// [`heun_increment`] integrates over the step) and the Jacobian; the first-order pair (J δk, J) where a mass would
    /// fall below half the model's or a value is not finite (never a NaN). At δk = 0 both are
    /// J's own values, bit for bit.
    #[inline]
    pub fn all_orders(
        &self,
        j: &SMatrix<f64, 6, FACTORS>,
        dk: &SVector<f64, FACTORS>,
    ) -> (Vector6<f64>, SMatrix<f64, 6, FACTORS>) {
        let y = j * dk;
        if !self.active {
            return (y, *j);
        }
        let mut rate = y;
        let mut jac = *j;
        for i in 0..6 {
            let dm_a = self.mass[0][i];
            let dm_m = self.mass[1][i];
            let ratio = self.inv_mass[i] * (dm_a * dk[2] + dm_m * dk[3]);
            if !(ratio > -0.5) || !ratio.is_finite() {
                continue;
            }
            let s = 1.0 / (1.0 + ratio);
            let g = s * s * self.inv_mass[i] * y[i];
            let row = [
                s * j[(i, 0)],
                s * j[(i, 1)],
                s * j[(i, 2)] - g * dm_a,
                s * j[(i, 3)] - g * dm_m,
            ];
            let r = s * y[i];
            if r.is_finite() && row.iter().all(|v| v.is_finite()) {
                rate[i] = r;
                for (l, v) in row.into_iter().enumerate() {
                    jac[(i, l)] = v;
                }
            }
        }
        (rate, jac)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::State12;

    /// Heun's step of a linear ẋ = F·x + [0; a] exceeds the step of ẋ = F·x by exactly the
    /// increment (to rounding), for an F with every block filled (kinematic rows too).
    #[test]
    fn the_heun_increment_is_the_heun_step_of_the_correction() {
        let f = SMatrix::<f64, 12, 12>::from_fn(|r, c| ((r * 7 + c * 3) % 11) as f64 * 0.1 - 0.5);
        let x = State12::from_fn(|r, _| (r as f64 * 0.37).sin());
        let a = Vector6::new(3e-2, -1e-3, 7e-3, 2e-4, -4e-3, 1e-3);
        let b = State12::from_fn(|r, _| if r >= 6 { a[r - 6] } else { 0.0 });
        let dt = 0.02;
        let heun = |b: &State12| {
            let k1 = f * x + b;
            let k2 = f * (x + k1 * dt) + b;
            x + (k1 + k2) * (0.5 * dt)
        };
        let want = heun(&b) - heun(&State12::zeros());
        let got = heun_increment(&f, &a, dt);
        for r in 0..12 {
            assert!(
                (got[r] - want[r]).abs() <= 1e-15,
                "row {r}: {} vs {}",
                got[r],
                want[r]
            );
        }
        // the carry is what dt·a alone leaves out: nonzero in every row here
        for r in 0..12 {
            let alone = if r >= 6 { a[r - 6] * dt } else { 0.0 };
            assert!((got[r] - alone).abs() > 1e-9, "row {r}");
        }
    }
}
