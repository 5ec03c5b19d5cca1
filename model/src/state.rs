//! The 12-element vehicle state x = [η; ν] of eqs. (1)–(2) and (6), and index names into it.

use nalgebra::{SMatrix, SVector};

/// x = [x y z φ θ ψ u v w p q r]ᵀ: NED position (m), Euler angles (rad), body linear
/// velocity (m/s) and body angular rate (rad/s).
pub type State12 = SVector<f64, 12>;
/// A 12×12 covariance over [`State12`].
pub type Cov12 = SMatrix<f64, 12, 12>;

/// True when every value is finite: the answer of `v.iter().all(|x| x.is_finite())`, for
/// the simulator's per-step and per-sample checks. x − x is +0 for every finite x and NaN for
/// ±∞ and NaN, so a sum of those differences is +0 exactly when every value is finite
/// (the order of the sum cannot matter: +0 + +0 is +0 and NaN stays NaN); summed into four
/// partial sums, which the compiler keeps in vector lanes. `is_finite` per value compiles to
/// integer bit tests on x86-64, six instructions a value with the move out of the vector
/// register; this is about two a value.
#[inline(always)]
pub fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    for (i, x) in v.iter().enumerate() {
        // x − x on purpose: +0 or NaN
        #[allow(clippy::eq_op)]
        {
            acc[i % 4] += x - x;
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) == 0.0
}

/// True when `x` is finite: `x.is_finite()` for every value (x − x is +0 for a finite x and
/// NaN for ±∞ and NaN), as a float subtraction and compare instead of `is_finite`'s integer
/// bit tests (LLVM folds `|x| < ∞` back into those).
#[inline(always)]
pub fn is_finite(x: f64) -> bool {
    // x − x on purpose: +0 or NaN
    #[allow(clippy::eq_op)]
    let d = x - x;
    d == 0.0
}

/// Index of north position x in [`State12`].
pub const X: usize = 0;
/// Index of east position y.
pub const Y: usize = 1;
/// Index of depth z (positive down).
pub const Z: usize = 2;
/// Index of roll φ.
pub const PHI: usize = 3;
/// Index of pitch θ.
pub const THETA: usize = 4;
/// Index of yaw ψ.
pub const PSI: usize = 5;
/// Index of surge u.
pub const U: usize = 6;
/// Index of sway v.
pub const V: usize = 7;
/// Index of heave w.
pub const W: usize = 8;
/// Index of roll rate p.
pub const P: usize = 9;
/// Index of pitch rate q.
pub const Q: usize = 10;
/// Index of yaw rate r.
pub const R: usize = 11;

/// Names of the state components, in order, as used in tables, CSV headers and FMU variables.
pub const NAMES: [&str; 12] = [
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
];

#[cfg(test)]
mod tests {
    use super::*;

    /// `all_finite` is `all(is_finite)`: 200 000 seeded slices of 0 to 15 values, each
    /// value finite (of any size, subnormal and ±0 among them) or NaN or ±∞.
    #[test]
    fn all_finite_is_all_is_finite() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(67);
        let odd = [
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            0.0,
            -0.0,
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE / 4.0,
        ];
        let mut bad = 0;
        for _ in 0..200_000 {
            let n = rng.gen_range(0..16);
            let v: Vec<f64> = (0..n)
                .map(|_| match rng.gen_range(0..40) {
                    0..=2 => odd[rng.gen_range(0..odd.len())],
                    _ => f64::from_bits(
                        rng.gen::<u64>() & !(0x7ffu64 << 52) | (rng.gen_range(0..0x7ffu64) << 52),
                    ),
                })
                .collect();
            let want = v.iter().all(|x| x.is_finite());
            bad += usize::from(!want);
            assert_eq!(all_finite(&v), want, "{v:?}");
        }
        assert!(bad > 10_000, "{bad} slices with a non-finite value");
    }
}
