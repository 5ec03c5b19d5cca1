//! The NEES εᵀP⁻¹ε a mission scores at every step (position, 3 dof, and full, 12 dof), the
//! same number to the bit as [`crate::metrics::consistency::nees`]: nalgebra's Cholesky
//! factorisation and its two triangular solves, repeated operation for operation (the
//! column updates `y += a·x` in the same order, the divisions by the diagonal, the 8-way
//! unrolled dot products of the back substitution), on plain fixed-size arrays instead of
//! nalgebra's generically sized views. The scoring was ≈ 10 % of a 300 s mission; the
//! figures it feeds (the NEES verdicts) stay identical.

use nalgebra::{SMatrix, SVector};

/// εᵀP⁻¹ε, or `None` when P is not positive definite or the result is not finite (the
/// contract of [`crate::metrics::consistency::nees`]).
pub(crate) fn nees<const D: usize>(e: &SVector<f64, D>, p: &SMatrix<f64, D, D>) -> Option<f64> {
    // The factor by rows (lr[i][k] = L_ik, for the running sums) and by columns
    // (lc[k][i] = L_ik, for the back substitution). nalgebra updates column j in place,
    // L_ij ← (−L_jk)·L_ik + L_ij for k = 0, 1, …, j − 1, then divides it by √L_jj; each
    // element's sum is formed here in a register in the same order, so the same bits.
    let mut lr = [[0.0f64; D]; D];
    let mut lc = [[0.0f64; D]; D];
    for j in 0..D {
        let row_j = lr[j];
        let sum = |a: f64, row_i: &[f64; D]| {
            let mut acc = a;
            for k in 0..j {
                acc += -row_j[k] * row_i[k];
            }
            acc
        };
        let diag = sum(p[(j, j)], &row_j);
        // nalgebra: a zero diagonal, or one whose square root fails (negative, NaN), is
        // not positive definite
        if !(diag > 0.0) {
            return None;
        }
        let denom = diag.sqrt();
        lr[j][j] = denom;
        lc[j][j] = denom;
        for i in j + 1..D {
            let v = sum(p[(i, j)], &lr[i]) / denom;
            lr[i][j] = v;
            lc[j][i] = v;
        }
    }
    // L y = ε: nalgebra's b_r ← (−y_i)·L_ri + b_r for i = 0, 1, …, r − 1, then y_r = b_r / L_rr
    let mut b = [0.0f64; D];
    for r in 0..D {
        let mut acc = e[r];
        for i in 0..r {
            acc += -b[i] * lr[r][i];
        }
        b[r] = acc / lr[r][r];
    }
    // Lᵀ x = y
    for i in (0..D).rev() {
        let dot = unrolled_dot(&lc[i][i + 1..], &b[i + 1..]);
        b[i] = (b[i] - dot) / lc[i][i];
    }
    let v = e.dot(&SVector::<f64, D>::from(b));
    v.is_finite().then_some(v)
}

/// nalgebra's dot product of two dynamically sized views: eight accumulators over the first
/// multiple of 8, pairwise folded, then the rest in order.
#[inline(always)]
fn unrolled_dot(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len();
    let mut res = 0.0;
    let mut acc = [0.0f64; 8];
    let mut i = 0;
    while n - i >= 8 {
        for (k, a) in acc.iter_mut().enumerate() {
            *a += x[i + k] * y[i + k];
        }
        i += 8;
    }
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for k in i..n {
        res += x[k] * y[k];
    }
    res
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::consistency::nees as reference;
    use proptest::prelude::*;

    fn spd<const D: usize>(b: &[f64], jitter: f64) -> SMatrix<f64, D, D> {
        let b = SMatrix::<f64, D, D>::from_iterator(b.iter().copied());
        b * b.transpose() + SMatrix::<f64, D, D>::identity() * jitter
    }

    fn same<const D: usize>(e: &SVector<f64, D>, p: &SMatrix<f64, D, D>) -> bool {
        nees(e, p).map(f64::to_bits) == reference(e, p).map(f64::to_bits)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// Bit for bit the nalgebra-based NEES, for 12 and 3 dof, well and badly
        /// conditioned covariances, and matrices that are not positive definite.
        #[test]
        fn is_the_reference_bit_for_bit(
            b in proptest::collection::vec(-3.0f64..3.0, 144),
            e in proptest::collection::vec(-5.0f64..5.0, 12),
            jitter in prop_oneof![Just(0.0), Just(1e-12), 1e-6f64..10.0, -1.0f64..-1e-3],
            scale in prop_oneof![Just(1.0), Just(1e-6), Just(1e4)],
        ) {
            let p12: SMatrix<f64, 12, 12> = spd::<12>(&b, jitter) * scale;
            let e12 = SVector::<f64, 12>::from_column_slice(&e);
            prop_assert!(same(&e12, &p12));
            let p3: SMatrix<f64, 3, 3> = spd::<3>(&b[..9], jitter) * scale;
            let e3 = SVector::<f64, 3>::from_column_slice(&e[..3]);
            prop_assert!(same(&e3, &p3));
        }
    }

    #[test]
    fn refuses_what_the_reference_refuses() {
        let e = SVector::<f64, 3>::new(1.0, -2.0, 0.5);
        let mut p = SMatrix::<f64, 3, 3>::identity();
        assert_eq!(nees(&e, &p), reference(&e, &p));
        assert_eq!(nees(&e, &p), Some(5.25));
        for bad in [0.0, -0.0, -1.0, f64::NAN] {
            p[(1, 1)] = bad;
            assert_eq!(nees(&e, &p), None, "{bad}");
            assert_eq!(reference(&e, &p), None, "{bad}");
        }
        // an infinite variance is accepted by both alike (that axis then contributes 0)
        p[(1, 1)] = f64::INFINITY;
        assert_eq!(nees(&e, &p), reference(&e, &p));
        p[(1, 1)] = 1.0;
        let e = SVector::<f64, 3>::new(f64::NAN, 0.0, 0.0);
        assert_eq!(nees(&e, &p), None);
    }
}
