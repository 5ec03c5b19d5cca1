//! Kinematics η̇ = J(η)ν of eq. (5): the rotation R_zyx(φ, θ, ψ) (body → NED) and the
//! Euler-rate matrix T(Θ) (the paper's J_k,o⁻¹).

use nalgebra::{Matrix3, Vector3};

/// |cos θ| is floored at this value in T(Θ), so η̇ stays finite at θ = ±90° (the Euler
/// singularity). Below it the roll and yaw rates are wrong but finite; the MMT-300 never
/// pitches near ±90° in normal operation.
pub const COS_THETA_MIN: f64 = 1e-6;

/// sin/cos of the three Euler angles, computed once per derivative call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerTrig {
    /// (sin φ, cos φ).
    pub phi: (f64, f64),
    /// (sin θ, cos θ).
    pub theta: (f64, f64),
    /// (sin ψ, cos ψ).
    pub psi: (f64, f64),
}

impl EulerTrig {
    /// Evaluates the six functions.
    #[inline]
    pub fn new(phi: f64, theta: f64, psi: f64) -> Self {
        Self {
            phi: phi.sin_cos(),
            theta: theta.sin_cos(),
            psi: psi.sin_cos(),
        }
    }
}

/// Largest angle step, rad, that [`EulerTrig::stepped`] takes by the angle-addition
/// formulas; beyond it (or for a non-finite step) it calls `sin_cos`. An RK4 stage of the
/// truth moves the angles by rate × dt/2 or rate × dt, ~10⁻³ rad at 0.1 rad/s.
pub const STEP_MAX: f64 = 1.0 / 128.0;

/// sin δ and cos δ for |δ| ≤ [`STEP_MAX`] by their Taylor polynomials through δ⁵ and δ⁶
/// (the first omitted terms, δ⁷/7! and δ⁸/8!, are below 4·10⁻¹⁹ and 4·10⁻²² there, under
/// the rounding of the result), the small corrections added last to δ and 1.
#[inline(always)]
fn small_sin_cos(d: f64) -> (f64, f64) {
    let d2 = d * d;
    let s = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0));
    let c = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
    (s, c)
}

impl EulerTrig {
    /// The functions of the angles `to`, given these (`self`) of the angles `from`: by
    /// sin(a + δ) = sin a cos δ + cos a sin δ, cos(a + δ) = cos a cos δ − sin a sin δ with
    /// δ = to − from when |δ| ≤ [`STEP_MAX`] (an RK4 stage moves the angles by rate × dt/2,
    /// ~10⁻³ rad), which costs a few products instead of a `sin_cos` call; otherwise by
    /// `sin_cos`. The values agree with `sin_cos`'s to a few ulps (10⁻¹⁶), not to the bit.
    ///
    /// On x86-64 φ and θ go through the same operations two lanes at a time (SSE2, the
    /// baseline: no run-time check), ψ as before: the same bits as [`Self::stepped_scalar`]
    /// (a test compares them), fewer instructions in the truth's RK4 stages.
    #[inline(always)]
    pub fn stepped(&self, from: [f64; 3], to: [f64; 3]) -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            self.stepped_sse2(from, to)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self.stepped_scalar(from, to)
        }
    }

    /// [`Self::stepped`] with φ and θ as the two lanes of SSE2 registers: per lane the
    /// scalar form's operations in its order (no FMA), a lane beyond [`STEP_MAX`] (or not
    /// finite) by `sin_cos`.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    #[allow(
        unsafe_code,
        reason = "SSE2 intrinsics (the x86-64 baseline) on local arrays"
    )]
    fn stepped_sse2(&self, from: [f64; 3], to: [f64; 3]) -> Self {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of the x86-64 baseline; the loads and stores are of local
        // two-element arrays.
        unsafe {
            let a = _mm_loadu_pd([from[0], from[1]].as_ptr());
            let b = _mm_loadu_pd([to[0], to[1]].as_ptr());
            let sa = _mm_loadu_pd([self.phi.0, self.theta.0].as_ptr());
            let ca = _mm_loadu_pd([self.phi.1, self.theta.1].as_ptr());
            let d = _mm_sub_pd(b, a);
            let abs = _mm_and_pd(d, _mm_castsi128_pd(_mm_set1_epi64x(i64::MAX)));
            let small = _mm_movemask_pd(_mm_cmple_pd(abs, _mm_set1_pd(STEP_MAX)));
            // small_sin_cos, lane by lane
            let d2 = _mm_mul_pd(d, d);
            let sd = _mm_add_pd(
                d,
                _mm_mul_pd(
                    _mm_mul_pd(d, d2),
                    _mm_add_pd(
                        _mm_set1_pd(-1.0 / 6.0),
                        _mm_mul_pd(d2, _mm_set1_pd(1.0 / 120.0)),
                    ),
                ),
            );
            let inner = _mm_sub_pd(
                _mm_set1_pd(1.0 / 24.0),
                _mm_mul_pd(d2, _mm_set1_pd(1.0 / 720.0)),
            );
            let cd = _mm_add_pd(
                _mm_set1_pd(1.0),
                _mm_mul_pd(d2, _mm_add_pd(_mm_set1_pd(-0.5), _mm_mul_pd(d2, inner))),
            );
            let s = _mm_add_pd(_mm_mul_pd(sa, cd), _mm_mul_pd(ca, sd));
            let c = _mm_sub_pd(_mm_mul_pd(ca, cd), _mm_mul_pd(sa, sd));
            let (mut sv, mut cv) = ([0.0f64; 2], [0.0f64; 2]);
            _mm_storeu_pd(sv.as_mut_ptr(), s);
            _mm_storeu_pd(cv.as_mut_ptr(), c);
            let mut phi = (sv[0], cv[0]);
            let mut theta = (sv[1], cv[1]);
            if small != 0b11 {
                if small & 1 == 0 {
                    phi = to[0].sin_cos();
                }
                if small & 2 == 0 {
                    theta = to[1].sin_cos();
                }
            }
            Self {
                phi,
                theta,
                psi: stepped_one(self.psi, from[2], to[2]),
            }
        }
    }

    /// [`Self::stepped`] angle by angle (the reference the SSE2 form is tested against; the
    /// form elsewhere).
    #[inline(always)]
    pub fn stepped_scalar(&self, from: [f64; 3], to: [f64; 3]) -> Self {
        Self {
            phi: stepped_one(self.phi, from[0], to[0]),
            theta: stepped_one(self.theta, from[1], to[1]),
            psi: stepped_one(self.psi, from[2], to[2]),
        }
    }
}

/// One angle of [`EulerTrig::stepped`]: sin and cos of `b` from those of `a`.
#[inline(always)]
fn stepped_one((sa, ca): (f64, f64), a: f64, b: f64) -> (f64, f64) {
    let d = b - a;
    if d.abs() <= STEP_MAX {
        let (sd, cd) = small_sin_cos(d);
        (sa * cd + ca * sd, ca * cd - sa * sd)
    } else {
        b.sin_cos()
    }
}

/// R_zyx = R_z(ψ)R_y(θ)R_x(φ), body → NED (eq. 5, R_B^I).
#[inline]
pub fn rotation(t: &EulerTrig) -> Matrix3<f64> {
    let (sf, cf) = t.phi;
    let (st, ct) = t.theta;
    let (sp, cp) = t.psi;
    Matrix3::new(
        cp * ct,
        -sp * cf + cp * st * sf,
        sp * sf + cp * cf * st,
        sp * ct,
        cp * cf + sf * st * sp,
        -cp * sf + st * sp * cf,
        -st,
        ct * sf,
        ct * cf,
    )
}

/// ∂R_zyx/∂φ, ∂R_zyx/∂θ, ∂R_zyx/∂ψ (the kinematic Jacobian of eq. 5 and the current's
/// body-frame projection Rᵀv_c need them).
#[inline]
pub fn rotation_partials(t: &EulerTrig) -> [Matrix3<f64>; 3] {
    let (sf, cf) = t.phi;
    let (st, ct) = t.theta;
    let (sp, cp) = t.psi;
    let d_phi = Matrix3::new(
        0.0,
        sp * sf + cp * st * cf,
        sp * cf - cp * sf * st,
        0.0,
        -cp * sf + cf * st * sp,
        -cp * cf - st * sp * sf,
        0.0,
        ct * cf,
        -ct * sf,
    );
    let d_theta = Matrix3::new(
        -cp * st,
        cp * ct * sf,
        cp * cf * ct,
        -sp * st,
        sf * ct * sp,
        ct * sp * cf,
        -ct,
        -st * sf,
        -st * cf,
    );
    let d_psi = Matrix3::new(
        -sp * ct,
        -cp * cf - sp * st * sf,
        cp * sf - sp * cf * st,
        cp * ct,
        -sp * cf + sf * st * cp,
        sp * sf + st * cp * cf,
        0.0,
        0.0,
        0.0,
    );
    [d_phi, d_theta, d_psi]
}

/// cos θ with its magnitude floored at [`COS_THETA_MIN`] (sign kept), the divisor T(Θ) and
/// its derivatives use.
#[inline]
pub fn floored_cos(ct: f64) -> f64 {
    if ct.abs() < COS_THETA_MIN {
        COS_THETA_MIN.copysign(ct)
    } else {
        ct
    }
}

/// T(Θ): Θ̇ = T(Θ)ν₂ (eq. 5, J_k,o⁻¹), with |cos θ| floored at [`COS_THETA_MIN`].
#[inline]
pub fn euler_rate(t: &EulerTrig) -> Matrix3<f64> {
    let (sf, cf) = t.phi;
    let (st, ct) = t.theta;
    let ct = floored_cos(ct);
    let ict = 1.0 / ct;
    let tt = st * ict;
    Matrix3::new(1.0, sf * tt, cf * tt, 0.0, cf, -sf, 0.0, sf * ict, cf * ict)
}

/// η̇ = J(η)ν of eq. (5), split into position and attitude rates.
#[inline]
pub fn eta_dot(
    t: &EulerTrig,
    v1: &Vector3<f64>,
    v2: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    (rotation(t) * v1, euler_rate(t) * v2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_matches_issue_reference() {
        let r = rotation(&EulerTrig::new(0.1, -0.2, 0.3));
        let expected = Matrix3::new(
            0.936293, -0.312992, -0.159345, //
            0.289629, 0.944702, -0.153792, //
            0.198669, 0.097843, 0.97517,
        );
        assert!((r - expected).abs().max() < 1e-6, "{r}");
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
    }

    /// T(Θ) is the inverse of the map Θ̇ → ν₂ (Fossen's T⁻¹ = [[1,0,−sθ],[0,cφ,cθsφ],[0,−sφ,cθcφ]]).
    #[test]
    fn euler_rate_inverts_body_rate_map() {
        let (phi, theta) = (0.4f64, -0.7f64);
        let t = euler_rate(&EulerTrig::new(phi, theta, 1.0));
        let tinv = Matrix3::new(
            1.0,
            0.0,
            -theta.sin(),
            0.0,
            phi.cos(),
            theta.cos() * phi.sin(),
            0.0,
            -phi.sin(),
            theta.cos() * phi.cos(),
        );
        assert!((t * tinv - Matrix3::identity()).norm() < 1e-12);
    }

    /// The angle-addition step agrees with `sin_cos` to 4·10⁻¹⁶ over steps up to the limit
    /// (and falls back to it beyond), at any angle.
    #[test]
    fn stepped_trig_matches_sin_cos() {
        let mut worst: f64 = 0.0;
        for i in 0..2000 {
            let a = -7.0 + 14.0 * (i as f64 / 1999.0);
            let base = EulerTrig::new(a, 0.5 * a, -a);
            for k in -40..=40 {
                let d = STEP_MAX * k as f64 / 40.0 * 1.3; // beyond the limit too
                let to = [a + d, 0.5 * a - d, -a + 0.3 * d];
                let got = base.stepped([a, 0.5 * a, -a], to);
                let want = EulerTrig::new(to[0], to[1], to[2]);
                for (g, w) in [
                    (got.phi, want.phi),
                    (got.theta, want.theta),
                    (got.psi, want.psi),
                ] {
                    worst = worst.max((g.0 - w.0).abs()).max((g.1 - w.1).abs());
                }
            }
        }
        eprintln!("stepped sin/cos vs sin_cos: worst {worst:e}");
        assert!(worst <= 4e-16, "{worst}");
        let nan = EulerTrig::new(0.1, 0.2, 0.3).stepped([0.1, 0.2, 0.3], [f64::NAN, 0.2, 0.3]);
        assert!(nan.phi.0.is_nan() && nan.theta == (0.2f64).sin_cos());
    }

    /// The SSE2 form of `stepped` is the scalar one bit for bit: 400 000 seeded angle pairs,
    /// steps within and beyond the limit (either lane or both), NaN and ±∞ among them.
    #[test]
    fn stepped_is_the_scalar_form_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let odd = [f64::NAN, f64::INFINITY, -f64::INFINITY, 0.0, -0.0];
        let bits = |t: &EulerTrig| {
            [t.phi.0, t.phi.1, t.theta.0, t.theta.1, t.psi.0, t.psi.1].map(|v| {
                if v.is_nan() {
                    None
                } else {
                    Some(v.to_bits())
                }
            })
        };
        for k in 0..400_000u32 {
            let from: [f64; 3] = std::array::from_fn(|_| rng.gen_range(-7.0..7.0));
            let to: [f64; 3] = std::array::from_fn(|i| {
                let scale = if (k >> i) % 5 == 0 {
                    2.0 * STEP_MAX
                } else {
                    STEP_MAX
                };
                match rng.gen_range(0..200) {
                    0 => odd[rng.gen_range(0..odd.len())],
                    1 => from[i] + STEP_MAX,
                    2 => from[i] - STEP_MAX,
                    _ => from[i] + scale * rng.gen_range(-1.0..1.0),
                }
            });
            let base = EulerTrig::new(from[0], from[1], from[2]);
            let (got, want) = (base.stepped(from, to), base.stepped_scalar(from, to));
            assert_eq!(bits(&got), bits(&want), "{from:?} → {to:?}");
        }
    }

    #[test]
    fn finite_at_the_singularity() {
        for theta in [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2] {
            let t = euler_rate(&EulerTrig::new(0.3, theta, 0.0));
            assert!(t.iter().all(|x| x.is_finite()));
        }
    }
}
