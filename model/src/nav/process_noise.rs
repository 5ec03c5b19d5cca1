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
//!   tracks a slowly varying acceleration error a with the lag-covering PSD
//!   q = a^{4/3} r^{1/3} against the axis's velocity measurements of PSD r
//!   (`scenario::tuning::lag_covering_psd`), computed as a·∛a·∛r with ∛r precomputed.
//!
//! With the mismatch factors as filter states ([`super::mismatch`], `nav::tight::MISMATCH`)
//! their first-order model carries the signed sum, and the lag term covers only what it
//! leaves: M_t⁻¹ r_t − [ν̇ + M⁻¹(Δr − ΔM ν̇)] = −M⁻¹ΔM (ν̇_t − ν̇) exactly for a diagonal M, at
//! most |ΔM_ii|/M_ii × a_i on axis i (`CommandNoise::mismatch_residual`, 0.02–0.067 on
//! field.toml) times the factor terms of a_i (the water term is not the factors' and is kept
//! whole). Checked along the field mission (test `the_mismatch_bound_covers_the_model_error`).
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
    /// The thrust noise's PSD per axis at the current command.
    thrust: [f64; 6],
    /// |τ| per axis at the current command.
    abs_tau: [f64; 6],
    /// The PSD per axis of the last prediction step (what the smoother's record needs).
    last: [f64; 6],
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
        Self {
            gain,
            floor,
            inv_mass: std::array::from_fn(|i| minv[(i, i)]),
            active,
            commanded: false,
            thrust: floor,
            abs_tau: [0.0; 6],
            last: [0.0; 6],
        }
    }

    /// Whether thruster codes have arrived (the commanded model is in use once they have).
    pub fn commanded(&self) -> bool {
        self.commanded
    }

    /// Takes the thrusters' commanded forces `forces` (N) and the body force τ they give: the
    /// thrust noise's PSD per axis, Σ_j (M⁻¹T)_ij² ((σ_f F_j)² + σ_N²)/f_c, and |τ|.
    pub fn command(&mut self, forces: &[f64; 6], tau: &Vector6<f64>) {
        let mut q = self.floor;
        for (qi, g) in q.iter_mut().zip(&self.gain) {
            for (gij, fj) in g.iter().zip(forces) {
                *qi += gij * (fj * fj);
            }
        }
        self.thrust = q;
        self.abs_tau = std::array::from_fn(|i| tau[i].abs());
        self.commanded = true;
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
        let q = q.unwrap_or_else(|| cfg.body_process_noise_nu());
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
            // the consistent lag PSD 2^{2/3} a^{4/3} r^{1/3} (scenario::tuning::command_noise)
            let lag = if a[i] > 0.0 {
                a[i] * a[i].cbrt() * cn.lag_measurement_cbrt[i]
            } else {
                0.0
            };
            out[i] = cn.base[i] + self.thrust[i] + lag;
        }
        if !out.iter().all(|v| v.is_finite()) {
            return None;
        }
        if cn.heave_at_least_surge {
            out[2] = out[2].max(out[0]);
        }
        for (o, l) in out.iter_mut().zip(&cn.lower) {
            *o = o.max(*l);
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
        // eq. (22) at ν_r
        let d = vehicle
            .damping
            .damping(&Vector3::new(u, v, w), &Vector3::new(p, q, rr));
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
