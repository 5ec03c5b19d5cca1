//! The NEES εᵀP⁻¹ε a mission scores at every step (position, 3 dof, and full, 12 dof), the
//! same numbers to the bit as [`crate::metrics::consistency::nees`] of the leading 3 × 3 block
//! and of the whole 12 × 12 covariance: nalgebra's Cholesky factorisation and its two
//! triangular solves, repeated operation for operation (the column updates `y += a·x` in the
//! same order, the divisions by the diagonal, the 8-way unrolled dot products of the back
//! substitution), on plain fixed-size arrays instead of nalgebra's generically sized views.
//!
//! The scoring is a chain of 12 square roots and ~100 dependent divisions per step, so its
//! time is latency, not arithmetic (≈ 10 % of a 300 s mission when scored step by step).
//! Hence:
//! - both figures come from one factorisation: the Cholesky factor of a leading principal
//!   block is the leading block of the full factor, and the first K steps of the forward
//!   substitution read only that block (element for element the operations of factoring the
//!   block on its own); the forward substitution runs inside the factorisation, a row behind
//!   it;
//! - [`NeesBatch`] scores [`LANES`] steps together, each step in its own lane of the same
//!   instructions, so the chain is waited for once per batch. The mission's series hold NaN
//!   at a step until its batch is computed; [`NeesBatch::flush`] computes a partial batch,
//!   and the mission flushes before anything reads the series.
//!
//! The figures the NEES feeds (the verdicts) stay identical.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// Steps scored together by [`NeesBatch`]: each step's arithmetic runs in its own lane, the
/// lanes side by side (two SSE2 vectors, or one AVX vector), so the chain of square roots and
/// divisions is waited for once per four steps instead of once per step.
pub(crate) const LANES: usize = 4;

/// The (ε, P) of scored steps waiting for a full set of [`LANES`]. They are always the last
/// `pending.len()` entries of the mission's series (which hold NaN there until
/// [`NeesBatch::flush`]): [`NeesBatch::push`] appends, and a flush empties the batch.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(crate) struct NeesBatch {
    pending: Vec<(SVector<f64, 12>, SMatrix<f64, 12, 12>)>,
    /// The factor's storage, kept from batch to batch (not serialized, not cloned).
    #[serde(skip)]
    scratch: Scratch,
}

/// The lanes' Cholesky factor by columns, as [`nees_lanes`] fills it (4.6 KB).
type Factor<const L: usize, const D: usize> = [[[f64; L]; D]; D];

/// Working storage for [`nees_lanes_in`], allocated at the first flush and reused: each
/// batch writes every element of the factor it then reads, so what a previous batch left
/// there is never read (a batch whose lanes all fail stops early, and the elements it did
/// not write feed only the results it drops). Zeroed per batch as a local, it was a
/// `memset` of 4.6 KB every four steps (callgrind: 2.7 % of a 300 s default-mode
/// mission's instructions). A clone starts without one.
#[derive(Debug, Default)]
struct Scratch(Option<Box<Factor<LANES, 12>>>);

impl Clone for Scratch {
    fn clone(&self) -> Self {
        Scratch(None)
    }
}

impl NeesBatch {
    /// Appends a step's position and full NEES to `position` and `full` (NaN for now), to be
    /// computed with the next steps: at the [`LANES`]-th pending step, or at [`Self::flush`].
    pub(crate) fn push(
        &mut self,
        e: &SVector<f64, 12>,
        p: &SMatrix<f64, 12, 12>,
        position: &mut Vec<f64>,
        full: &mut Vec<f64>,
    ) {
        position.push(f64::NAN);
        full.push(f64::NAN);
        if self.pending.capacity() == 0 {
            self.pending.reserve_exact(LANES);
        }
        self.pending.push((*e, *p));
        if self.pending.len() == LANES {
            self.flush(position, full);
        }
    }

    /// Computes the pending steps' NEES into their places, the last entries of `position`
    /// and `full` (the series [`Self::push`] appended to; a partial set fills its idle lanes
    /// with a copy of its first step, whose results are dropped).
    pub(crate) fn flush(&mut self, position: &mut [f64], full: &mut [f64]) {
        let Some(first) = self.pending.first() else {
            return;
        };
        let e: [SVector<f64, 12>; LANES] =
            std::array::from_fn(|l| self.pending.get(l).unwrap_or(first).0);
        let p: [&SMatrix<f64, 12, 12>; LANES] =
            std::array::from_fn(|l| &self.pending.get(l).unwrap_or(first).1);
        let lc = self
            .scratch
            .0
            .get_or_insert_with(|| Box::new([[[0.0; LANES]; 12]; 12]));
        let r = crate::simd::with_avx(NeesLanes::<3, 12, LANES> { e: &e, p: &p, lc });
        let (position_from, full_from) = (
            position.len() - self.pending.len(),
            full.len() - self.pending.len(),
        );
        let (position, full) = (&mut position[position_from..], &mut full[full_from..]);
        for ((a, b), (np, nf)) in position.iter_mut().zip(full.iter_mut()).zip(r) {
            *a = np.unwrap_or(f64::NAN);
            *b = nf.unwrap_or(f64::NAN);
        }
        self.pending.clear();
    }
}

/// εᵀP⁻¹ε of the leading `K` × `K` block of P (with ε's first `K` components) and of all of
/// P: each `None` when that matrix is not positive definite or its result is not finite (the
/// contract of [`crate::metrics::consistency::nees`], bit for bit its values). One step of
/// [`nees_lanes`].
#[cfg(test)]
pub(crate) fn nees_pair<const K: usize, const D: usize>(
    e: &SVector<f64, D>,
    p: &SMatrix<f64, D, D>,
) -> (Option<f64>, Option<f64>) {
    nees_lanes::<K, D, 1>(&[*e], &[p])[0]
}

/// [`nees_lanes_in`] as a kernel of [`crate::simd::with_avx`]: through the AVX copy where the
/// CPU has it (the build targets baseline x86-64, whose SSE2 vectors hold two lanes: the four
/// lanes then take two instructions per operation, one with AVX). The same operations, no
/// fused multiply–adds: the same bits.
struct NeesLanes<'a, const K: usize, const D: usize, const L: usize> {
    e: &'a [SVector<f64, D>; L],
    p: &'a [&'a SMatrix<f64, D, D>; L],
    lc: &'a mut Factor<L, D>,
}

impl<const K: usize, const D: usize, const L: usize> crate::simd::Kernel
    for NeesLanes<'_, K, D, L>
{
    type Out = [(Option<f64>, Option<f64>); L];

    #[inline(always)]
    fn run<const AVX: bool>(self) -> Self::Out {
        nees_lanes_in::<K, D, L>(self.e, self.p, self.lc)
    }
}

/// [`nees_pair`] of `L` steps, lane by lane the same operations (lane `l` is step `l`),
/// with a factor storage of its own (zeroed; the tests' form).
#[cfg(test)]
fn nees_lanes<const K: usize, const D: usize, const L: usize>(
    e: &[SVector<f64, D>; L],
    p: &[&SMatrix<f64, D, D>; L],
) -> [(Option<f64>, Option<f64>); L] {
    nees_lanes_in::<K, D, L>(e, p, &mut [[[0.0; L]; D]; D])
}

/// [`nees_lanes`] in the factor storage `lc`, whatever it holds ([`Scratch`]).
#[inline(always)]
fn nees_lanes_in<const K: usize, const D: usize, const L: usize>(
    e: &[SVector<f64, D>; L],
    p: &[&SMatrix<f64, D, D>; L],
    lc: &mut Factor<L, D>,
) -> [(Option<f64>, Option<f64>); L] {
    const { assert!(K <= D) };
    type V<const L: usize> = [f64; L];
    // The factor by columns (lc[k][i] = L_ik), each entry a lane vector. nalgebra updates
    // column j in place, L_ij ← (−L_jk)·L_ik + L_ij for k = 0, 1, …, j − 1, then divides it
    // by √L_jj; each element's sum is formed here in the same order, so the same bits. (The
    // running sums read row j and row i of the factor across the columns already done: a
    // stride of one column, 4.6 KB in all, in the first-level cache; a second copy of the
    // factor by rows, and the copy of row j each column took, cost more than the stride.)
    // Column j's rows j.. are written at step j, before any later step reads them.
    // the forward substitution L y = ε: nalgebra's b_r ← (−y_i)·L_ri + b_r for i = 0, 1, …,
    // r − 1, then y_r = b_r / L_rr; y_j is taken as soon as row j of the factor is known
    let mut y = [[0.0f64; L]; D];
    // per lane, the first column whose pivot is not positive (D: none); a lane that failed
    // goes on with meaningless values, which are dropped
    let mut failed = [D; L];
    for j in 0..D {
        let sum = |i: usize, lc: &[[V<L>; D]; D]| {
            let mut acc: V<L> = std::array::from_fn(|l| p[l][(i, j)]);
            for col in &lc[..j] {
                for l in 0..L {
                    acc[l] += -col[j][l] * col[i][l];
                }
            }
            acc
        };
        let diag = sum(j, lc);
        let mut denom = [0.0f64; L];
        for l in 0..L {
            // nalgebra: a zero diagonal, or one whose square root fails (negative, NaN), is
            // not positive definite
            if !(diag[l] > 0.0) && failed[l] == D {
                failed[l] = j;
            }
            denom[l] = diag[l].sqrt();
        }
        if failed.iter().all(|f| *f < D) {
            break;
        }
        lc[j][j] = denom;
        let mut acc: V<L> = std::array::from_fn(|l| e[l][j]);
        for (yi, col) in y[..j].iter().zip(&lc[..j]) {
            for l in 0..L {
                acc[l] += -yi[l] * col[j][l];
            }
        }
        for l in 0..L {
            y[j][l] = acc[l] / denom[l];
        }
        for i in j + 1..D {
            let s = sum(i, lc);
            let mut v = [0.0f64; L];
            for l in 0..L {
                v[l] = s[l] / denom[l];
            }
            lc[j][i] = v;
        }
    }
    let position = back_substitute::<K, D, L>(e, lc, &y);
    let full = back_substitute::<D, D, L>(e, lc, &y);
    std::array::from_fn(|l| {
        (
            (failed[l] >= K).then_some(position[l]).flatten(),
            (failed[l] == D).then_some(full[l]).flatten(),
        )
    })
}

/// Per lane, εᵀx for Lᵀ x = y over the leading `K` × `K` block of the factor (`lc` by
/// columns, `y` = L⁻¹ε from the forward substitution), as nalgebra's upper-triangular solve
/// of the adjoint and its dot product; `None` if not finite.
#[inline(always)]
fn back_substitute<const K: usize, const D: usize, const L: usize>(
    e: &[SVector<f64, D>; L],
    lc: &[[[f64; L]; D]; D],
    y: &[[f64; L]; D],
) -> [Option<f64>; L] {
    let mut b = [[0.0f64; L]; K];
    b.copy_from_slice(&y[..K]);
    for i in (0..K).rev() {
        let dot = unrolled_dot::<L>(&lc[i][i + 1..K], &b[i + 1..]);
        for l in 0..L {
            b[i][l] = (b[i][l] - dot[l]) / lc[i][i][l];
        }
    }
    std::array::from_fn(|l| {
        let ek = SVector::<f64, K>::from_fn(|i, _| e[l][i]);
        let x = SVector::<f64, K>::from_fn(|i, _| b[i][l]);
        let v = ek.dot(&x);
        v.is_finite().then_some(v)
    })
}

/// Per lane, nalgebra's dot product of two dynamically sized views: eight accumulators over
/// the first multiple of 8, pairwise folded, then the rest in order.
#[inline(always)]
fn unrolled_dot<const L: usize>(x: &[[f64; L]], y: &[[f64; L]]) -> [f64; L] {
    let n = x.len();
    let mut res = [0.0f64; L];
    let mut acc = [[0.0f64; L]; 8];
    let mut i = 0;
    while n - i >= 8 {
        for (k, a) in acc.iter_mut().enumerate() {
            for l in 0..L {
                a[l] += x[i + k][l] * y[i + k][l];
            }
        }
        i += 8;
    }
    for l in 0..L {
        res[l] += acc[0][l] + acc[4][l];
        res[l] += acc[1][l] + acc[5][l];
        res[l] += acc[2][l] + acc[6][l];
        res[l] += acc[3][l] + acc[7][l];
        for k in i..n {
            res[l] += x[k][l] * y[k][l];
        }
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

    fn bits(v: Option<f64>) -> Option<u64> {
        v.map(f64::to_bits)
    }

    /// The pair against the reference on the leading 3 × 3 block and on all of P, bit for
    /// bit.
    fn same(e: &SVector<f64, 12>, p: &SMatrix<f64, 12, 12>) -> bool {
        let (pos, full) = nees_pair::<3, 12>(e, p);
        let e3 = SVector::<f64, 3>::new(e[0], e[1], e[2]);
        let p3: SMatrix<f64, 3, 3> = p.fixed_view::<3, 3>(0, 0).into_owned();
        bits(pos) == bits(reference(&e3, &p3)) && bits(full) == bits(reference(e, p))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// Bit for bit the nalgebra-based NEES of the leading 3 × 3 block and of all of P,
        /// for well and badly conditioned covariances, matrices that are not positive
        /// definite, and matrices whose leading block is positive definite while the whole
        /// is not (`broken`: a later pivot driven negative).
        #[test]
        fn is_the_reference_bit_for_bit(
            b in proptest::collection::vec(-3.0f64..3.0, 144),
            e in proptest::collection::vec(-5.0f64..5.0, 12),
            jitter in prop_oneof![Just(0.0), Just(1e-12), 1e-6f64..10.0, -1.0f64..-1e-3],
            scale in prop_oneof![Just(1.0), Just(1e-6), Just(1e4)],
            broken in proptest::option::of(3usize..12),
        ) {
            let mut p12: SMatrix<f64, 12, 12> = spd::<12>(&b, jitter) * scale;
            if let Some(k) = broken {
                p12[(k, k)] = -p12[(k, k)].abs();
            }
            let e12 = SVector::<f64, 12>::from_column_slice(&e);
            prop_assert!(same(&e12, &p12));
            // K = D: the pair on a 3 × 3 matrix gives its NEES twice
            let p3: SMatrix<f64, 3, 3> = spd::<3>(&b[..9], jitter) * scale;
            let e3 = SVector::<f64, 3>::from_column_slice(&e[..3]);
            let (a, c) = nees_pair::<3, 3>(&e3, &p3);
            prop_assert_eq!(bits(a), bits(reference(&e3, &p3)));
            prop_assert_eq!(bits(c), bits(reference(&e3, &p3)));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Four different steps side by side, some not positive definite (wholly or past the
        /// position block): each lane's pair is the reference's, bit for bit, whatever the
        /// other lanes hold and whatever the factor storage held before — and so through a
        /// batch pushed into a series, partial or full (one storage reused batch after batch).
        #[test]
        fn lanes_are_independent_and_the_reference_bit_for_bit(
            cases in proptest::collection::vec((
                proptest::collection::vec(-3.0f64..3.0, 144),
                proptest::collection::vec(-5.0f64..5.0, 12),
                prop_oneof![Just(0.0), 1e-6f64..10.0, -1.0f64..-1e-3],
                proptest::option::of(0usize..12),
            ), 1..10),
        ) {
            let steps: Vec<(SVector<f64, 12>, SMatrix<f64, 12, 12>)> = cases
                .iter()
                .map(|(b, e, jitter, broken)| {
                    let mut p = spd::<12>(b, *jitter);
                    if let Some(k) = broken {
                        p[(*k, *k)] = -p[(*k, *k)].abs();
                    }
                    (SVector::<f64, 12>::from_column_slice(e), p)
                })
                .collect();
            let want: Vec<(Option<u64>, Option<u64>)> = steps
                .iter()
                .map(|(e, p)| {
                    let e3 = SVector::<f64, 3>::new(e[0], e[1], e[2]);
                    let p3: SMatrix<f64, 3, 3> = p.fixed_view::<3, 3>(0, 0).into_owned();
                    (bits(reference(&e3, &p3)), bits(reference(e, p)))
                })
                .collect();
            if steps.len() >= LANES {
                let e: [SVector<f64, 12>; LANES] = std::array::from_fn(|l| steps[l].0);
                let p: [&SMatrix<f64, 12, 12>; LANES] = std::array::from_fn(|l| &steps[l].1);
                let got = nees_lanes::<3, 12, LANES>(&e, &p);
                // in a factor storage holding NaN (what a previous batch leaves is never read)
                let stale = nees_lanes_in::<3, 12, LANES>(&e, &p, &mut [[[f64::NAN; LANES]; 12]; 12]);
                for l in 0..LANES {
                    prop_assert_eq!((bits(got[l].0), bits(got[l].1)), want[l]);
                    prop_assert_eq!((bits(stale[l].0), bits(stale[l].1)), want[l]);
                }
            }
            let mut batch = NeesBatch::default();
            let (mut pos, mut full) = (Vec::new(), Vec::new());
            for (e, p) in &steps {
                batch.push(e, p, &mut pos, &mut full);
            }
            batch.flush(&mut pos, &mut full);
            prop_assert_eq!(pos.len(), steps.len());
            for (k, w) in want.iter().enumerate() {
                let nan = |v: Option<u64>| v.unwrap_or(f64::NAN.to_bits());
                prop_assert_eq!(pos[k].to_bits(), nan(w.0));
                prop_assert_eq!(full[k].to_bits(), nan(w.1));
            }
        }
    }

    #[test]
    fn refuses_what_the_reference_refuses() {
        let mut e = SVector::<f64, 12>::from_fn(|i, _| 0.5 - 0.25 * i as f64);
        let mut p = SMatrix::<f64, 12, 12>::identity();
        assert!(same(&e, &p));
        // position: 0.25 + 0.0625 + 0 = 0.3125
        assert_eq!(nees_pair::<3, 12>(&e, &p).0, Some(0.3125));
        for (i, bad) in [
            (1, 0.0),
            (1, -0.0),
            (1, -1.0),
            (1, f64::NAN),
            (7, -1.0),
            (11, 0.0),
        ] {
            p[(i, i)] = bad;
            assert!(same(&e, &p), "{i} {bad}");
            let (pos, full) = nees_pair::<3, 12>(&e, &p);
            assert_eq!(full, None, "{i} {bad}");
            // a bad variance beyond the position block leaves the position NEES
            assert_eq!(pos.is_some(), i >= 3, "{i} {bad}");
            p[(i, i)] = 1.0;
        }
        // an infinite variance is accepted by both alike (that axis then contributes 0)
        p[(1, 1)] = f64::INFINITY;
        assert!(same(&e, &p));
        p[(1, 1)] = 1.0;
        e[0] = f64::NAN;
        assert!(same(&e, &p));
        assert_eq!(nees_pair::<3, 12>(&e, &p), (None, None));
    }
}
