//! Hydrodynamic damping D(ν)ν, eqs. (18)–(22) with S_L = 2πrL (eq. 19)
//! and signed drag k·u|u| (eq. 20) where the paper prints 2π·r·0.081 and k·u², plus the rotational
//! damping the paper lacks.
//!
//! The Munk moment of eq. (21), ν₁ × M_A^Tr ν₁, is *not* added here: the moment rows of
//! C_A(ν)ν from eq. (16) are ν₁ × M_A^Tr ν₁ + ν₂ × M_A^Rot ν₂ for a diagonal M_A, so the
//! term is already on the left side of eq. (3). Adding (21) in D again would count it twice
//! (and, unlike C, it is not energy-conserving when doubled). [`munk_moment`] keeps (21) as
//! a function so the tests can show that C_A contains it exactly once.

use nalgebra::{Matrix6, Vector3, Vector6};

use super::params::VehicleParams;

/// The damping coefficients, precomputed from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingCoefficients {
    /// Axial drag k_D = C_D·ρ/2·S_D, S_D = πr² (eqs. 18–20: 13.578 N·s²/m²).
    pub k_axial: f64,
    /// Cross-flow drag k_L = C_L·ρ/2·S_L, S_L = 2πrL (eq. 19 with L, not the printed 0.081; eq. 20: 910.624).
    pub k_lateral: f64,
    /// Linear rotational damping [K_p, M_q, N_r] (project addition).
    pub rot_linear: Vector3<f64>,
    /// Quadratic rotational damping [K_pp, M_qq, N_rr] (project addition).
    pub rot_quadratic: Vector3<f64>,
    /// Stabilizer lift slope k_f (project addition, see [`VehicleParams::fin_lift_coefficient`]).
    pub fin_lift: f64,
    /// Body x of the stabilizers, m.
    pub fin_x: f64,
    /// The filter's standard deviation of the relative surge speed u_r, m/s: when positive
    /// the stabilizers' |u_r| is statistically linearised under it ([`expected_abs`]);
    /// zero (the default, and always in the truth) keeps the exact |u_r| and sign(u_r).
    /// Set per prediction step by the default-mode filter from its covariance
    /// ([`crate::nav::tight::relative_surge_sigma`]); not part of the parameters, so not
    /// serialized (the filter sets it again before each use).
    pub fin_speed_sigma: f64,
}

impl DampingCoefficients {
    /// Coefficients of eqs. (18)–(20) from the parameters.
    pub fn new(p: &VehicleParams) -> Self {
        let s_d = std::f64::consts::PI * p.radius * p.radius; // eq. (19)
        let s_l = 2.0 * std::f64::consts::PI * p.radius * p.length; // eq. (19) as 2πrL (the printed 0.081 m is not L)
        Self {
            k_axial: p.drag_coefficient * 0.5 * p.rho * s_d, // eq. (20)
            k_lateral: p.lift_coefficient * 0.5 * p.rho * s_l, // eq. (20)
            rot_linear: Vector3::from(p.rot_damping_linear),
            rot_quadratic: Vector3::from(p.rot_damping_quadratic),
            fin_lift: p.fin_lift_coefficient,
            fin_x: p.fin_position_x,
            fin_speed_sigma: 0.0,
        }
    }

    /// The stabilizers' speed factor and its slope over u_r: |u| and sign(u) (+1 at 0)
    /// when `fin_speed_sigma` is zero (the truth, the paper mode: the exact model bit for
    /// bit), E|u_r| and ∂E|u_r|/∂μ under N(u, σ²) otherwise ([`expected_abs`]).
    #[inline]
    fn fin_speed(&self, u: f64) -> (f64, f64) {
        let s = self.fin_speed_sigma;
        if s > 0.0 {
            expected_abs(u, s)
        } else {
            (u.abs(), if u >= 0.0 { 1.0 } else { -1.0 })
        }
    }

    /// D(ν_r)ν_r, eq. (22): signed quadratic drag [k_D u|u|, k_L v|v|, k_L w|w|] (eq. 20 with
    /// the sign that makes drag oppose motion), the rotational damping K_p p + K_pp p|p| etc., and the stabilizer
    /// lift (both project additions, on the left side of eq. 3 like D). `v1` is the
    /// velocity relative to the water, `v2` the angular rate.
    #[inline]
    pub fn damping(&self, v1: &Vector3<f64>, v2: &Vector3<f64>) -> Vector6<f64> {
        let rl = &self.rot_linear;
        let rq = &self.rot_quadratic;
        // Stabilizers at r_f = [x_f, 0, 0]: cross-flow there is v + r·x_f, w − q·x_f; the
        // (resisting) force is k_f|u|·(cross-flow), its moment r_f × f. Its power is
        // −k_f|u|·|cross-flow|² ≤ 0, so it only dissipates. In the filter |u| may be E|u_r|
        // (`fin_speed_sigma`, a departure named at [`expected_abs`]).
        let kf = self.fin_lift * self.fin_speed(v1.x).0;
        let fy = kf * (v1.y + v2.z * self.fin_x);
        let fz = kf * (v1.z - v2.y * self.fin_x);
        Vector6::new(
            self.k_axial * v1.x * v1.x.abs(),
            self.k_lateral * v1.y * v1.y.abs() + fy,
            self.k_lateral * v1.z * v1.z.abs() + fz,
            rl.x * v2.x + rq.x * v2.x * v2.x.abs(),
            rl.y * v2.y + rq.y * v2.y * v2.y.abs() - self.fin_x * fz,
            rl.z * v2.z + rq.z * v2.z * v2.z.abs() + self.fin_x * fy,
        )
    }

    /// ∂(D(ν_r)ν_r)/∂[ν_r1; ν₂] (6 × 6) of [`DampingCoefficients::damping`] in closed form:
    /// ∂(k v|v|)/∂v = 2k|v|, and the stabilizer's |u| differentiated as sign(u) with +1 at
    /// u = 0 (the side a forward difference takes); with `fin_speed_sigma` > 0, E|u_r| and
    /// its slope erf(μ/(σ√2)) ([`expected_abs`]).
    pub fn damping_jacobian(&self, v1: &Vector3<f64>, v2: &Vector3<f64>) -> Matrix6<f64> {
        let rl = &self.rot_linear;
        let rq = &self.rot_quadratic;
        let xf = self.fin_x;
        let (speed, su) = self.fin_speed(v1.x);
        let kf = self.fin_lift * speed;
        let dkf = self.fin_lift * su;
        // fy = kf (v + r x_f), fz = kf (w − q x_f): their partials over u, v, w, q, r
        let cy = v1.y + v2.z * xf;
        let cz = v1.z - v2.y * xf;
        let mut j = Matrix6::zeros();
        j[(0, 0)] = 2.0 * self.k_axial * v1.x.abs();
        j[(1, 0)] = dkf * cy;
        j[(1, 1)] = 2.0 * self.k_lateral * v1.y.abs() + kf;
        j[(1, 5)] = kf * xf;
        j[(2, 0)] = dkf * cz;
        j[(2, 2)] = 2.0 * self.k_lateral * v1.z.abs() + kf;
        j[(2, 4)] = -kf * xf;
        j[(3, 3)] = rl.x + 2.0 * rq.x * v2.x.abs();
        // row 4: − x_f fz; row 5: + x_f fy
        j[(4, 0)] = -xf * dkf * cz;
        j[(4, 2)] = -xf * kf;
        j[(4, 4)] = rl.y + 2.0 * rq.y * v2.y.abs() + xf * kf * xf;
        j[(5, 0)] = xf * dkf * cy;
        j[(5, 1)] = xf * kf;
        j[(5, 5)] = rl.z + 2.0 * rq.z * v2.z.abs() + xf * kf * xf;
        j
    }

    /// Axial drag force at surge speed `u`, N (eq. 20, signed).
    pub fn axial_drag(&self, u: f64) -> f64 {
        self.k_axial * u * u.abs()
    }
}

/// E|u| and ∂E|u|/∂μ for u ~ N(μ, σ²), σ > 0: σ√(2/π)·exp(−μ²/2σ²) + μ·erf(μ/(σ√2)) and
/// erf(μ/(σ√2)) — the statistical linearisation of |u| (Gelb, *Applied Optimal
/// Estimation*, 1974, §6.2: the describing function of a memoryless nonlinearity under a
/// Gaussian input, the value and slope that minimise the mean-square error of the
/// linearised term).
///
/// A departure from the exact model, in the filter only (the stabilizers themselves are a
/// project addition, [`VehicleParams::fin_lift_coefficient`]): in the station hold u_r is
/// the gust, a few cm/s either side of 0, where |u| has its kink; linearised at its
/// estimate û_r the fin force k_f|û_r|·(cross-flow) and its uncertainty vanish whenever û_r
/// crosses 0, and sign(û_r) feeds the current wrongly-signed information
/// (`model/tests/hold_attitude.rs`). Under the filter's own σ of u_r the coefficient is the
/// expected |u_r| instead. As σ/|μ| → 0 it is |μ| and sign(μ) (to the last bit once
/// |μ| > 9σ: erf rounds to ±1 and the exponential under-flows against μ).
pub fn expected_abs(mu: f64, sigma: f64) -> (f64, f64) {
    let z = mu / (sigma * std::f64::consts::SQRT_2);
    let slope = libm::erf(z);
    let density = sigma * std::f64::consts::FRAC_2_SQRT_PI * std::f64::consts::FRAC_1_SQRT_2;
    (density * (-z * z).exp() + mu * slope, slope)
}

/// Var|u| and Var e for u ~ N(μ, σ²), σ > 0, e = |u| − E|u| − s·(u − μ) the remainder of
/// the statistical linearisation of [`expected_abs`] (s = erf(μ/(σ√2)) its slope): Var|u| =
/// μ² + σ² − (E|u|)², and, e being uncorrelated with u − μ by the choice of s (Gelb 1974
/// §6.1), Var e = Var|u| − s²σ². Both ≥ 0 (clamped against rounding: far from the kink,
/// |μ| ≫ σ, Var|u| → σ² and Var e → 0 through a cancellation). What the linearised fin term
/// leaves out ([`crate::nav::tight::fin_remainder`]).
pub fn abs_residual_variances(mu: f64, sigma: f64) -> (f64, f64) {
    let (mean, slope) = expected_abs(mu, sigma);
    let var_abs = ((mu * mu + sigma * sigma) - mean * mean).max(0.0);
    let var_e = (var_abs - slope * slope * sigma * sigma).max(0.0);
    (var_abs, var_e)
}

/// The moment of eq. (21), M_DAMP = ν₁ × M_A^Tr ν₁ (the Munk moment). Already part of
/// C_A(ν)ν, so the dynamics do not add it a second time; kept for tests and analysis.
pub fn munk_moment(ma_tr_diag: &Vector3<f64>, v1: &Vector3<f64>) -> Vector3<f64> {
    v1.cross(&ma_tr_diag.component_mul(v1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::coriolis::{coriolis_times_nu, MassBlocks};
    use crate::vehicle::inertia::added_mass;

    #[test]
    fn coefficients_match_eq20_with_errata_area() {
        let d = DampingCoefficients::new(&VehicleParams::default());
        assert!((d.k_axial - 13.578).abs() < 5e-3, "{}", d.k_axial);
        assert!((d.k_lateral - 910.624).abs() < 0.05, "{}", d.k_lateral);
        let p = VehicleParams::default();
        let s_l = 2.0 * std::f64::consts::PI * p.radius * p.length;
        assert!((s_l - 2.8457).abs() < 1e-4);
    }

    #[test]
    fn drag_opposes_motion_in_every_direction() {
        let d = DampingCoefficients::new(&VehicleParams::default());
        for s in [-1.0, 1.0] {
            let v1 = Vector3::new(s * 1.2, s * 0.3, -s * 0.4);
            let v2 = Vector3::new(s * 0.1, -s * 0.2, s * 0.3);
            let f = d.damping(&v1, &v2);
            let nu = Vector6::new(v1.x, v1.y, v1.z, v2.x, v2.y, v2.z);
            for i in 0..6 {
                assert!(f[i] * nu[i] > 0.0, "component {i} does not oppose motion");
            }
        }
        assert!((d.axial_drag(-2.0) + 13.578 * 4.0).abs() < 0.02);
    }

    /// Every entry of a closed-form 6 × 6 Jacobian within 1e-6·(1 + |fd|) of its central
    /// difference (`what` names the case in the message).
    fn assert_jacobian_near(j: &Matrix6<f64>, fd: &Matrix6<f64>, what: &str) {
        for c in 0..6 {
            for r in 0..6 {
                let (a, b) = (j[(r, c)], fd[(r, c)]);
                assert!(
                    (a - b).abs() < 1e-6 * (1.0 + b.abs()),
                    "{what} ({r},{c}) {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn closed_form_jacobian_matches_central_differences() {
        let d = DampingCoefficients::new(&VehicleParams::default());
        for s in [-1.0, 1.0] {
            let nu = Vector6::new(s * 1.2, -s * 0.3, s * 0.4, 0.1, -s * 0.2, 0.3);
            let f = |n: &Vector6<f64>| {
                d.damping(
                    &n.fixed_rows::<3>(0).into_owned(),
                    &n.fixed_rows::<3>(3).into_owned(),
                )
            };
            let j = d.damping_jacobian(
                &nu.fixed_rows::<3>(0).into_owned(),
                &nu.fixed_rows::<3>(3).into_owned(),
            );
            let fd = crate::vehicle::central_differences(f, &nu, 1e-6);
            assert_jacobian_near(&j, &fd, "");
        }
    }

    /// E|u| and its slope against a quadrature of |u| under N(μ, σ²) (Simpson over ±12σ)
    /// and a central difference of the value; far from the kink they are |μ| and sign(μ)
    /// to the last bit.
    #[test]
    fn expected_abs_is_the_gaussian_mean_of_abs_u() {
        for (mu, sigma) in [
            (0.0, 0.02),
            (0.01, 0.02),
            (-0.03, 0.02),
            (0.2, 0.1),
            (-1.0, 0.5),
        ] {
            let n = 40_000;
            let h = 24.0 * sigma / n as f64;
            let pdf = |u: f64| {
                (-(u - mu) * (u - mu) / (2.0 * sigma * sigma)).exp()
                    / (sigma * (2.0 * std::f64::consts::PI).sqrt())
            };
            // Simpson's rule over ±12 σ: its nodes and weights
            let node = |k: usize| mu - 12.0 * sigma + k as f64 * h;
            let weight = |k: usize| match k {
                0 => 1.0,
                _ if k == n => 1.0,
                _ if k % 2 == 1 => 4.0,
                _ => 2.0,
            };
            let mut sum = 0.0;
            for k in 0..=n {
                let (u, w) = (node(k), weight(k));
                sum += w * u.abs() * pdf(u);
            }
            let quad = sum * h / 3.0;
            let (value, slope) = expected_abs(mu, sigma);
            assert!((value - quad).abs() < 1e-9, "E|u| {value} vs {quad}");
            // Var|u| and the remainder's variance by the same quadrature
            let (mut s_abs, mut s_e) = (0.0, 0.0);
            for k in 0..=n {
                let (u, w) = (node(k), weight(k));
                let d = u.abs() - value;
                let e = d - slope * (u - mu);
                s_abs += w * d * d * pdf(u);
                s_e += w * e * e * pdf(u);
            }
            let (var_abs, var_e) = abs_residual_variances(mu, sigma);
            let (q_abs, q_e) = (s_abs * h / 3.0, s_e * h / 3.0);
            assert!(
                (var_abs - q_abs).abs() < 1e-9 * sigma * sigma,
                "Var|u| {var_abs} vs {q_abs}"
            );
            assert!(
                (var_e - q_e).abs() < 1e-9 * sigma * sigma,
                "Var e {var_e} vs {q_e}"
            );
            assert!(var_e <= var_abs && var_e >= 0.0);
            let e = 1e-6;
            let fd = (expected_abs(mu + e, sigma).0 - expected_abs(mu - e, sigma).0) / (2.0 * e);
            assert!((slope - fd).abs() < 1e-7, "slope {slope} vs {fd}");
        }
        for mu in [0.5, -0.5, 1.5, -1.2] {
            assert_eq!(expected_abs(mu, mu.abs() / 9.5), (mu.abs(), mu.signum()));
        }
        // at the kink Var|u| = σ²(1 − 2/π) and e is all of it (the slope is 0); far from it
        // |u| is linear: no remainder
        let (va, ve) = abs_residual_variances(0.0, 0.02);
        let exact = 0.02f64.powi(2) * (1.0 - 2.0 / std::f64::consts::PI);
        assert!((va - exact).abs() < 1e-15 && (ve - exact).abs() < 1e-15);
        assert!(abs_residual_variances(1.0, 0.01).1 < 1e-12);
    }

    /// With the filter's σ of u_r set, the closed-form Jacobian is the derivative of the
    /// statistically linearised force (u_r at and around the kink); with it zero the force
    /// is the exact model's.
    #[test]
    fn statistically_linearised_fin_term_and_its_jacobian() {
        let exact = DampingCoefficients::new(&VehicleParams::default());
        let mut d = exact;
        d.fin_speed_sigma = 0.02;
        for u in [0.0, 0.004, -0.015, 0.05] {
            let nu = Vector6::new(u, -0.03, 0.04, 0.1, -0.2, 0.3);
            let f = |n: &Vector6<f64>| {
                d.damping(
                    &n.fixed_rows::<3>(0).into_owned(),
                    &n.fixed_rows::<3>(3).into_owned(),
                )
            };
            let (v1, v2) = (
                nu.fixed_rows::<3>(0).into_owned(),
                nu.fixed_rows::<3>(3).into_owned(),
            );
            let j = d.damping_jacobian(&v1, &v2);
            let fd = crate::vehicle::central_differences(f, &nu, 1e-8);
            assert_jacobian_near(&j, &fd, &format!("u {u}"));
            // the fin's pitch moment keeps a coefficient at u_r = 0: k_f σ√(2/π) > 0
            let kf = d.fin_lift * expected_abs(u, d.fin_speed_sigma).0;
            assert!(kf > 0.0 && (f(&nu)[2] - exact.damping(&v1, &v2)[2]).abs() > 0.0);
        }
        let v1 = Vector3::<f64>::new(-0.02, 0.1, -0.05);
        let v2 = Vector3::new(0.1, 0.05, -0.2);
        let kf = exact.fin_lift * v1.x.abs();
        let fz = kf * (v1.z - v2.y * exact.fin_x);
        assert_eq!(
            exact.damping(&v1, &v2)[2],
            exact.k_lateral * v1.z * v1.z.abs() + fz
        );
    }

    /// The Munk moment of eq. (21) is contained exactly once in C_A(ν)ν: for a purely
    /// translating body, C_A(ν)ν's moment rows equal ν₁ × M_A^Tr ν₁.
    #[test]
    fn munk_moment_is_already_in_c_a() {
        let ma = added_mass(&VehicleParams::default());
        let v1 = Vector3::new(1.5, -0.2, 0.3);
        let v2 = Vector3::new(0.05, -0.1, 0.2);
        let ca = coriolis_times_nu(&MassBlocks::new(&ma), &v1, &v2);
        let ma_tr = Vector3::new(ma[(0, 0)], ma[(1, 1)], ma[(2, 2)]);
        let ma_rot = Vector3::new(ma[(3, 3)], ma[(4, 4)], ma[(5, 5)]);
        let moment = Vector3::new(ca[3], ca[4], ca[5]);
        let expected = munk_moment(&ma_tr, &v1) + v2.cross(&ma_rot.component_mul(&v2));
        assert!((moment - expected).norm() < 1e-10);
        assert!(
            munk_moment(&ma_tr, &v1).norm() > 10.0,
            "the test must exercise a real moment"
        );
    }
}
