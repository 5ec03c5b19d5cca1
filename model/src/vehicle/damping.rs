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
    /// The filter's standard deviations of the relative velocity [u_r, v_r, w_r], m/s: where
    /// positive, that axis's quadratic drag k·x|x| is statistically linearised under it
    /// ([`expected_signed_square`]); zero (the default, and always in the truth) keeps the
    /// exact x|x| and 2|x|. Set per prediction step by the default-mode filter from its
    /// covariance ([`crate::nav::tight::relative_velocity_sigma`]); not serialized, as
    /// `fin_speed_sigma`.
    pub drag_sigma: [f64; 3],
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
            drag_sigma: [0.0; 3],
        }
    }

    /// Axis `i`'s (u, v, w) signed square x|x| and its slope: exactly x|x| and 2|x| when
    /// `drag_sigma[i]` is zero (the truth, the paper mode: the same bits as before it),
    /// E[x|x|] and ∂E[x|x|]/∂μ = 2E|x| under N(x, σ²) otherwise ([`expected_signed_square`]).
    #[inline]
    fn signed_square(&self, i: usize, x: f64) -> (f64, f64) {
        let s = self.drag_sigma[i];
        if s > 0.0 {
            expected_signed_square(x, s)
        } else {
            (x * x.abs(), 2.0 * x.abs())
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
        // Stabilizers at r_f = [x_f, 0, 0]: cross-flow there is v + r·x_f, w − q·x_f; the
        // (resisting) force is k_f|u|·(cross-flow), its moment r_f × f. Its power is
        // −k_f|u|·|cross-flow|² ≤ 0, so it only dissipates. In the filter |u| may be E|u_r|
        // (`fin_speed_sigma`, a departure named at [`expected_abs`]).
        let kf = self.fin_lift * self.fin_speed(v1.x).0;
        // eq. (20)'s k·x|x|; in the filter E[x|x|] (`drag_sigma`, [`expected_signed_square`])
        // (the exact products in their order of before: the truth's bits)
        let drag = if self.drag_sigma == [0.0; 3] {
            self.exact_drag(v1)
        } else {
            [
                self.k_axial * self.signed_square(0, v1.x).0,
                self.k_lateral * self.signed_square(1, v1.y).0,
                self.k_lateral * self.signed_square(2, v1.z).0,
            ]
        };
        self.assemble::<false>(kf, drag, v1, v2)
    }

    /// True when [`Self::damping`] is the exact model: no statistical linearisation
    /// (`fin_speed_sigma` not positive, every `drag_sigma` zero) — always in the truth and
    /// in paper mode. Then [`Self::damping_exact`] gives the same bits.
    #[inline(always)]
    pub fn is_exact(&self) -> bool {
        // (`fin_speed`'s test, `s > 0`, negated: a NaN σ is the exact |u| there too)
        if self.fin_speed_sigma > 0.0 {
            false
        } else {
            self.drag_sigma == [0.0; 3]
        }
    }

    /// [`Self::damping`] when [`Self::is_exact`] holds, the same operations in the same
    /// order (the same bits), always inlined: no call inside eq. (6), so its caller keeps its
    /// values in registers instead of saving them around a call (the truth's RK4 evaluates
    /// eq. (6) four times a step).
    #[inline(always)]
    pub fn damping_exact(&self, v1: &Vector3<f64>, v2: &Vector3<f64>) -> Vector6<f64> {
        self.damping_exact_with::<false>(v1, v2)
    }

    /// [`Self::damping_exact`], `FUSED`: the rotational damping's and the stabilizers' sums
    /// of products as fused multiply–adds (the truth's RK4 step).
    #[inline(always)]
    pub(crate) fn damping_exact_with<const FUSED: bool>(
        &self,
        v1: &Vector3<f64>,
        v2: &Vector3<f64>,
    ) -> Vector6<f64> {
        let kf = self.fin_lift * v1.x.abs();
        self.assemble::<FUSED>(kf, self.exact_drag(v1), v1, v2)
    }

    /// Eq. (20)'s k·x|x| of the three axes, exactly.
    #[inline(always)]
    fn exact_drag(&self, v1: &Vector3<f64>) -> [f64; 3] {
        [
            self.k_axial * v1.x * v1.x.abs(),
            self.k_lateral * v1.y * v1.y.abs(),
            self.k_lateral * v1.z * v1.z.abs(),
        ]
    }

    /// D(ν_r)ν_r from the stabilizers' coefficient k_f|u| (`kf`) and the quadratic drag of
    /// the three axes (`drag`): the stabilizers' force and moment and the rotational damping
    /// added (shared by [`Self::damping`] and [`Self::damping_exact`]).
    #[inline(always)]
    fn assemble<const FUSED: bool>(
        &self,
        kf: f64,
        drag: [f64; 3],
        v1: &Vector3<f64>,
        v2: &Vector3<f64>,
    ) -> Vector6<f64> {
        let rl = &self.rot_linear;
        let rq = &self.rot_quadratic;
        let m = super::mac::<FUSED>;
        let xf = self.fin_x;
        let fy = kf * m(v2.z, xf, v1.y);
        let fz = kf * m(-v2.y, xf, v1.z);
        let [du, dv, dw] = drag;
        Vector6::new(
            du,
            dv + fy,
            dw + fz,
            m(rq.x * v2.x, v2.x.abs(), rl.x * v2.x),
            m(-xf, fz, m(rq.y * v2.y, v2.y.abs(), rl.y * v2.y)),
            m(xf, fy, m(rq.z * v2.z, v2.z.abs(), rl.z * v2.z)),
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
        // ∂(k x|x|)/∂x = 2k|x|, or k·2E|x| under `drag_sigma` ([`expected_signed_square`])
        let (du, dv, dw) = if self.drag_sigma == [0.0; 3] {
            (
                2.0 * self.k_axial * v1.x.abs(),
                2.0 * self.k_lateral * v1.y.abs(),
                2.0 * self.k_lateral * v1.z.abs(),
            )
        } else {
            (
                self.k_axial * self.signed_square(0, v1.x).1,
                self.k_lateral * self.signed_square(1, v1.y).1,
                self.k_lateral * self.signed_square(2, v1.z).1,
            )
        };
        j[(0, 0)] = du;
        j[(1, 0)] = dkf * cy;
        j[(1, 1)] = dv + kf;
        j[(1, 5)] = kf * xf;
        j[(2, 0)] = dkf * cz;
        j[(2, 2)] = dw + kf;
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
///
/// Far from the kink, |z| = |μ|/(σ√2) ≥ 6.5, it returns |μ| and sign(μ) without `erf` and
/// `exp`: the same bits as the full form, which there has erf(z) = ±1 exactly (libm's erf
/// is 1 − 2⁻¹⁰²² from |z| ≥ 6) and adds σ√(2/π)·e^{−z²} < 4·10⁻²⁰·|μ|, under half an ulp
/// of |μ| (a property test checks the bits against the full form). The filter's surge
/// in transit, |u_r| ≈ 1 m/s against σ of a few cm/s, takes it in both Heun stages.
pub fn expected_abs(mu: f64, sigma: f64) -> (f64, f64) {
    let z = mu / (sigma * std::f64::consts::SQRT_2);
    if z.abs() >= 6.5 && mu.is_normal() {
        let s = if z > 0.0 { 1.0 } else { -1.0 };
        return (mu * s, s);
    }
    expected_abs_full(mu, z, sigma)
}

/// [`expected_abs`]'s full form at z = μ/(σ√2) (the fast path's reference).
#[inline]
fn expected_abs_full(mu: f64, z: f64, sigma: f64) -> (f64, f64) {
    let slope = libm::erf(z);
    let density = sigma * std::f64::consts::FRAC_2_SQRT_PI * std::f64::consts::FRAC_1_SQRT_2;
    (density * (-z * z).exp() + mu * slope, slope)
}

/// Var|u| and Var e for u ~ N(μ, σ²), σ > 0, e = |u| − E|u| − s·(u − μ) the remainder of
/// the statistical linearisation of [`expected_abs`] (s = erf(μ/(σ√2)) its slope): Var|u| =
/// μ² + σ² − (E|u|)², and, e being uncorrelated with u − μ by the choice of s (Gelb 1974
/// §6.1), Var e = Var|u| − s²σ². Both ≥ 0 (clamped against rounding: far from the kink,
/// |μ| ≫ σ, Var|u| → σ² and Var e → 0 through a cancellation). What the linearised fin term
/// leaves out ([`crate::nav::tight::filter_fin_remainder`]).
pub fn abs_residual_variances(mu: f64, sigma: f64) -> (f64, f64) {
    let (mean, slope) = expected_abs(mu, sigma);
    let var_abs = ((mu * mu + sigma * sigma) - mean * mean).max(0.0);
    let var_e = (var_abs - slope * slope * sigma * sigma).max(0.0);
    (var_abs, var_e)
}

/// E[x|x|] and its slope ∂E[x|x|]/∂μ = E[2|x|] for x ~ N(μ, σ²), σ > 0: with m = μ/σ,
/// E = erf(m/√2) and φ = φ(m) the standard normal density, E[x|x|] = (μ² + σ²)E + 2μσφ and
/// E[2|x|] = 2(2σφ + μE) (the derivative of the first, and by Stein's lemma the slope that
/// minimises the mean-square error of the linearised term: Gelb 1974 §6.1, as
/// [`expected_abs`] for |u|). The statistical linearisation of eq. (20)'s quadratic drag
/// k·x|x| about an uncertain relative velocity.
///
/// A departure from the exact model, in the filter only: linearised at its estimate x̂ the
/// drag's slope 2k|x̂| vanishes at x̂ = 0 (the station hold, where v_r and w_r are the gust
/// either side of 0), while under the filter's own σ of x the drag's expected slope is
/// 2k·σ√(2/π) there. As σ/|μ| → 0 it is x|x| + σ²·sign(μ) (the mean of x² is μ² + σ²) and
/// 2|μ|.
///
/// Far from the kink, |m| ≥ 9, it returns (μ² + σ²)·sign(μ) and 2|μ| without `erf` and
/// `exp`: the same bits as the full form, which there has erf(m/√2) = ±1 exactly (libm's
/// erf is 1 − 2⁻¹⁰²² from 6) and adds 2μσφ(m) < 2.3·10⁻¹⁹·(μ² + σ²) and 2σφ(m) <
/// 2.3·10⁻¹⁹·|μ|, each under half an ulp of what it is added to (a property test checks
/// the bits against the full form). The filter's surge in transit takes it.
pub fn expected_signed_square(mu: f64, sigma: f64) -> (f64, f64) {
    let m = mu / sigma;
    if m.abs() >= 9.0 {
        let s2 = mu * mu + sigma * sigma;
        if s2.is_normal() {
            let e = if m > 0.0 { 1.0 } else { -1.0 };
            return (s2 * e, 2.0 * (mu * e));
        }
    }
    expected_signed_square_full(mu, m, sigma)
}

/// [`expected_signed_square`]'s full form at m = μ/σ (the fast path's reference).
#[inline]
fn expected_signed_square_full(mu: f64, m: f64, sigma: f64) -> (f64, f64) {
    let e = libm::erf(m * std::f64::consts::FRAC_1_SQRT_2);
    let phi = standard_density(m);
    (
        (mu * mu + sigma * sigma) * e + 2.0 * mu * sigma * phi,
        2.0 * (2.0 * sigma * phi + mu * e),
    )
}

/// The standard normal density φ(m).
#[inline]
fn standard_density(m: f64) -> f64 {
    const INV_SQRT_TAU: f64 = 0.398_942_280_401_432_7; // 1/√(2π)
    INV_SQRT_TAU * (-0.5 * m * m).exp()
}

/// The remainder of [`expected_signed_square`]'s linearisation, e = x|x| − E[x|x|] −
/// s·(x − μ) for x ~ N(μ, σ²), σ > 0: its variance Var e, and the white-noise equivalent
/// time w of e when x's error is a Gauss–Markov process of time constant τ (e's PSD at low
/// frequency is w·τ·Var e; w ∈ (0, 1]).
///
/// Var e = E x⁴ − (E[x|x|])² − s²σ² (e is uncorrelated with x − μ by the choice of s), in a
/// form without the cancellation of μ⁴ terms far from the kink: with m = |μ|/σ, δ =
/// erfc(m/√2), φ = φ(m), A = (m² + 1)δ − 2mφ and B = 2φ − mδ,
/// Var e / σ⁴ = 2 + 2(m² + 1)A − A² − 8mB − 4B² (even in μ): (3 − 8/π)σ⁴ at the kink, 2σ⁴
/// (x²'s remainder) far from it.
///
/// The colour, derived as [`crate::nav::tight::filter_fin_remainder`]'s for |u|: in the Hermite
/// expansion x|x| = Σ c_n He_n(z), z = (x − μ)/σ, c_n = σⁿ E[f⁽ⁿ⁾(x)]/n! (Gaussian
/// integration by parts), the remainder is the terms n ≥ 2, of variances v_n = n! c_n²:
/// f'' = 2 sign x gives v₂ = 2σ⁴ erf²(m/√2), f''' = 4δ(x) and its derivatives give v_n =
/// 16σ⁴ φ(m)² He_{n−3}(m)²/n! for n ≥ 3. Two samples whose z are correlated by ρ have
/// Cov(He_n, He_n) = n! ρⁿ (zero across n), so e's autocorrelation is Σ v_n ρⁿ, and with ρ =
/// e^{−|Δt|/τ} its integral is 2τ Σ v_n/n: w = 2 Σ v_n/n ÷ Var e, v₂ … v₅ exactly and the
/// rest (Var e − v₂ − … − v₅, under 2 % of Var e at the kink) at n = 6, its largest share.
/// Far from the kink all of e is n = 2 (w = 1, τ·Var e: the fin's form); at the kink none
/// of it (x|x| is odd), 94 % is n = 3 and w ≈ 0.67.
///
/// Far from the kink, 12 ≤ m ≤ 10¹⁵⁰, it returns (2σ⁴, 1) without `erfc` and `exp`: the
/// same bits as the full form, whose terms in δ and φ there are below 10⁻²⁷ of the sums
/// they enter (δ, φ < 3·10⁻³² at m = 12 and falling faster than any power of m grows), so
/// each sum rounds to its leading term (a property test checks the bits against the full
/// form; towards m² 's overflow the full form's ∞·0 gives its own answer, so not there).
pub fn signed_square_remainder(mu: f64, sigma: f64) -> (f64, f64) {
    let m = (mu / sigma).abs();
    if (12.0..=1e150).contains(&m) {
        let s4 = sigma * sigma * sigma * sigma;
        let var = 2.0 * s4;
        if s4.is_normal() && var.is_finite() {
            return (var, 1.0);
        }
    }
    signed_square_remainder_full(m, sigma)
}

/// [`signed_square_remainder`]'s full form at m = |μ/σ| (the fast path's reference).
#[inline]
fn signed_square_remainder_full(m: f64, sigma: f64) -> (f64, f64) {
    let delta = libm::erfc(m * std::f64::consts::FRAC_1_SQRT_2);
    let phi = standard_density(m);
    let m2 = m * m;
    let a = (m2 + 1.0) * delta - 2.0 * m * phi;
    let b = 2.0 * phi - m * delta;
    let s4 = sigma * sigma * sigma * sigma;
    let var = (2.0 + 2.0 * (m2 + 1.0) * a - a * a - 8.0 * m * b - 4.0 * b * b).max(0.0) * s4;
    if !var.is_finite() || var <= 0.0 {
        return (0.0, 1.0);
    }
    let e = 1.0 - delta;
    let p2 = phi * phi;
    let v = [
        2.0 * e * e * s4,
        8.0 / 3.0 * p2 * s4,
        2.0 / 3.0 * m2 * p2 * s4,
        2.0 / 15.0 * (m2 - 1.0) * (m2 - 1.0) * p2 * s4,
    ];
    let rest = (var - v.iter().sum::<f64>()).max(0.0);
    let weighted = v[0] / 2.0 + v[1] / 3.0 + v[2] / 4.0 + v[3] / 5.0 + rest / 6.0;
    (var, (2.0 * weighted / var).min(1.0))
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

    /// Simpson's rule over ±12σ of g(x) under N(μ, σ²) (40 000 intervals).
    fn gaussian_mean(mu: f64, sigma: f64, g: impl Fn(f64) -> f64) -> f64 {
        let n = 40_000;
        let h = 24.0 * sigma / n as f64;
        let mut sum = 0.0;
        for k in 0..=n {
            let x = mu - 12.0 * sigma + k as f64 * h;
            let w = match k {
                0 => 1.0,
                _ if k == n => 1.0,
                _ if k % 2 == 1 => 4.0,
                _ => 2.0,
            };
            let pdf = (-(x - mu) * (x - mu) / (2.0 * sigma * sigma)).exp()
                / (sigma * (2.0 * std::f64::consts::PI).sqrt());
            sum += w * g(x) * pdf;
        }
        sum * h / 3.0
    }

    /// E[x|x|], its slope and the remainder's variance against quadratures of x|x| under
    /// N(μ, σ²), the slope also against a central difference of the value; the closed forms
    /// at the kink ((3 − 8/π)σ⁴) and far from it (x² + σ², 2σ⁴).
    #[test]
    fn expected_signed_square_is_the_gaussian_mean_of_x_abs_x() {
        for (mu, sigma) in [
            (0.0, 0.02),
            (0.01, 0.02),
            (-0.03, 0.02),
            (0.05, 0.02),
            (0.2, 0.1),
            (-1.0, 0.5),
            (1.4, 0.03),
        ] {
            let scale = sigma * sigma * (1.0 + (mu / sigma) * (mu / sigma));
            let (value, slope) = expected_signed_square(mu, sigma);
            let quad = gaussian_mean(mu, sigma, |x| x * x.abs());
            assert!(
                (value - quad).abs() < 1e-9 * scale,
                "E x|x| {value} vs {quad}"
            );
            let quad_slope = gaussian_mean(mu, sigma, |x| 2.0 * x.abs());
            assert!((slope - quad_slope).abs() < 1e-9 * (1.0 + slope.abs()));
            let e = 1e-6 * sigma;
            let fd = (expected_signed_square(mu + e, sigma).0
                - expected_signed_square(mu - e, sigma).0)
                / (2.0 * e);
            assert!(
                (slope - fd).abs() < 1e-6 * (1.0 + slope.abs()),
                "{slope} vs {fd}"
            );
            let (var_e, w) = signed_square_remainder(mu, sigma);
            let q_e = gaussian_mean(mu, sigma, |x| {
                let r = x * x.abs() - value - slope * (x - mu);
                r * r
            });
            let s4 = sigma.powi(4);
            assert!(
                (var_e - q_e).abs() < 1e-8 * s4,
                "Var e {var_e} vs {q_e} ({mu}, {sigma})"
            );
            assert!(w > 0.0 && w <= 1.0, "{w}");
            assert_eq!(signed_square_remainder(-mu, sigma), (var_e, w));
        }
        let s4 = 0.02f64.powi(4);
        let (v0, w0) = signed_square_remainder(0.0, 0.02);
        assert!((v0 / s4 - (3.0 - 8.0 / std::f64::consts::PI)).abs() < 1e-14);
        assert!((w0 - 0.648).abs() < 1e-3, "{w0}");
        let (vf, wf) = signed_square_remainder(1.0, 0.01);
        assert!((vf / 1e-8 - 2.0).abs() < 1e-12 && wf == 1.0, "{vf} {wf}");
        let (m, s) = expected_signed_square(1.0, 0.01);
        assert_eq!((m, s), (1.0 + 1e-4, 2.0));
    }

    /// The remainder's white-equivalent time against its autocorrelation integrated by
    /// quadrature: with x's error a Gauss–Markov process (correlation ρ = e^{−|Δt|/τ}),
    /// ∫ Cov(e(0), e(Δt)) dΔt = 2τ ∫₀¹ C(ρ)/ρ dρ, C(ρ) = E[e(x₁)e(x₂)] over the bivariate
    /// normal of correlation ρ (Simpson in z₁, z₂ over ±8 and in ρ): w = that ÷ (τ Var e),
    /// within 0.5 % (w takes the terms beyond n = 5 at n = 6, their largest share).
    #[test]
    fn the_signed_square_remainders_colour_is_its_hermite_series() {
        let simpson = |n: usize, k: usize| match k {
            0 => 1.0,
            _ if k == n => 1.0,
            _ if k % 2 == 1 => 4.0,
            _ => 2.0,
        };
        for (mu, sigma) in [(0.0, 1.0), (0.7, 1.0), (1.5, 1.0), (3.0, 1.0)] {
            let (value, slope) = expected_signed_square(mu, sigma);
            let e = |x: f64| x * x.abs() - value - slope * (x - mu);
            let (var_e, w) = signed_square_remainder(mu, sigma);
            let nz = 320;
            let hz = 16.0 / nz as f64;
            let z: Vec<f64> = (0..=nz).map(|k| -8.0 + k as f64 * hz).collect();
            let wz: Vec<f64> = (0..=nz)
                .map(|k| {
                    simpson(nz, k) * hz / 3.0 * (-0.5 * z[k] * z[k]).exp()
                        / (2.0 * std::f64::consts::PI).sqrt()
                })
                .collect();
            let c = |rho: f64| {
                let s = (1.0 - rho * rho).sqrt();
                let mut sum = 0.0;
                for (z1, w1) in z.iter().zip(&wz) {
                    let e1 = e(mu + sigma * z1);
                    for (z2, w2) in z.iter().zip(&wz) {
                        sum += w1 * w2 * e1 * e(mu + sigma * (rho * z1 + s * z2));
                    }
                }
                sum
            };
            let nr = 40;
            let hr = 1.0 / nr as f64;
            let mut integral = 0.0;
            for k in 1..=nr {
                let rho = k as f64 * hr;
                let cr = if k == nr { var_e } else { c(rho) };
                integral += simpson(nr, k) * cr / rho;
            }
            let w_quad = 2.0 * integral * hr / 3.0 / var_e;
            assert!(
                (w - w_quad).abs() < 5e-3 * w_quad,
                "μ {mu}: w {w} vs {w_quad}"
            );
        }
    }

    /// With the filter's σ of u_r set (and of u_r, v_r, w_r for the drag), the closed-form
    /// Jacobian is the derivative of the statistically linearised force (u_r at and around
    /// the kink); with them zero the force is the exact model's.
    #[test]
    fn statistically_linearised_fin_term_and_its_jacobian() {
        let exact = DampingCoefficients::new(&VehicleParams::default());
        let mut d = exact;
        d.fin_speed_sigma = 0.02;
        let mut with_drag = d;
        with_drag.drag_sigma = [0.02, 0.01, 0.005];
        for (d, u) in [0.0, 0.004, -0.015, 0.05]
            .into_iter()
            .flat_map(|u| [(d, u), (with_drag, u)])
        {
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

    /// (μ, σ) over the ranges the fast paths' thresholds cut: σ log-uniform over 10⁻³⁰⁰ …
    /// 10³⁰⁰ (the filter's are 10⁻⁴ … 1 m/s) and m = μ/σ of either sign log-uniform over
    /// 10⁻³ … 10²⁰⁰, with a third of the cases within 1 of a threshold (6.5·√2, 9, 12).
    fn far_case(ls: f64, lm: f64, near: f64, pick: u8, neg: bool) -> (f64, f64) {
        let sigma = 10f64.powf(ls);
        let m = match pick % 3 {
            0 => 10f64.powf(lm),
            _ => [6.5 * std::f64::consts::SQRT_2, 9.0, 12.0][(pick / 3 % 3) as usize] + near,
        };
        (if neg { -m * sigma } else { m * sigma }, sigma)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(4096))]

        /// The far-from-kink fast paths of [`expected_abs`], [`expected_signed_square`] and
        /// [`signed_square_remainder`] give the full forms' bits (the value, the slope, the
        /// variance and the white-equivalent factor), wherever either is taken.
        #[test]
        fn far_from_the_kink_the_fast_paths_are_the_full_forms(
            ls in -300.0f64..300.0,
            lm in -3.0f64..200.0,
            near in -1.0f64..1.0,
            pick in 0u8..9,
            neg: bool,
        ) {
            let (mu, sigma) = far_case(ls, lm, near, pick, neg);
            let bits = |(a, b): (f64, f64)| (a.to_bits(), b.to_bits());
            let z = mu / (sigma * std::f64::consts::SQRT_2);
            proptest::prop_assert_eq!(
                bits(expected_abs(mu, sigma)),
                bits(expected_abs_full(mu, z, sigma)),
                "E|u| at mu {} sigma {}", mu, sigma
            );
            proptest::prop_assert_eq!(
                bits(expected_signed_square(mu, sigma)),
                bits(expected_signed_square_full(mu, mu / sigma, sigma)),
                "E x|x| at mu {} sigma {}", mu, sigma
            );
            proptest::prop_assert_eq!(
                bits(signed_square_remainder(mu, sigma)),
                bits(signed_square_remainder_full((mu / sigma).abs(), sigma)),
                "remainder at mu {} sigma {}", mu, sigma
            );
        }
    }

    /// The fast paths are taken where the filter's surge is in transit (|u_r| ≈ 1 m/s, σ of a
    /// few cm/s) and not at the kink, and give there what the far-field limits say.
    #[test]
    fn the_fast_paths_cover_the_transit_surge() {
        let (mu, sigma) = (1.0, 0.03);
        assert_eq!(expected_abs(mu, sigma), (1.0, 1.0));
        assert_eq!(expected_abs(-mu, sigma), (1.0, -1.0));
        assert_eq!(
            expected_signed_square(mu, sigma),
            (mu * mu + sigma * sigma, 2.0)
        );
        assert_eq!(
            expected_signed_square(-mu, sigma),
            (-(mu * mu + sigma * sigma), 2.0)
        );
        assert_eq!(
            signed_square_remainder(mu, sigma),
            (2.0 * (sigma * sigma * sigma * sigma), 1.0)
        );
        // at the kink the full forms
        assert_eq!(
            expected_abs(0.01, sigma),
            expected_abs_full(0.01, 0.01 / (sigma * std::f64::consts::SQRT_2), sigma)
        );
        assert!(expected_signed_square(0.01, sigma).1 > 2.0 * 0.01);
        assert!(signed_square_remainder(0.01, sigma).1 < 1.0);
    }
}
