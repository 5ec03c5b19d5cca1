//! The one measurement-update step both filter modes share: a measurement of up to three
//! components with sparse Jacobian rows and diagonal R, gated as a whole by its normalised
//! innovation squared (NIS, χ² with m degrees of freedom), then applied as one m-dimensional
//! optimal-gain update through the Cholesky factor of the innovation covariance,
//! P ← P − W Wᵀ (see [`update`]): O(m N²), exactly symmetric, with every variance checked
//! positive before it is committed.
//!
//! A gated or numerically refused update leaves x and P untouched.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// Most non-zeros in one Jacobian row (a slant range to a buoy with states, by time of
/// flight: vehicle x, y, z, range scale, buoy north, east, range bias, surface current ×2).
pub const ROW_NNZ: usize = 9;

/// An update is refused if it would leave a variance at or below this (zero: any positive
/// variance is kept, however small — with Q = 0 the paper mode legitimately drives stable
/// states' variances towards zero, and refusing those updates would stop it listening).
pub const MIN_VARIANCE: f64 = 0.0;

/// One sparse measurement row h (∂h/∂x), at most [`ROW_NNZ`] non-zeros. The state indices
/// are stored as bytes (every filter has fewer than 256 states): a row is 88 bytes instead of
/// 152, and a [`Batch`] is built, copied and cleared once per measurement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    idx: [u8; ROW_NNZ],
    len: u8,
    /// The largest of `idx[..len]` (0 for an empty row): what [`update_upper_live`]'s
    /// bound check reads (for the fixed index lists of the filters' rows it is a
    /// compile-time constant of [`Row::new`]; read from the index bytes one by one the check
    /// was ≈ 90 instructions an update, callgrind). In the padding before `val`: a row is
    /// 88 bytes either way.
    hi: u8,
    val: [f64; ROW_NNZ],
}

impl Row {
    /// A row with a single 1 at state `i` (rows of C = I).
    #[inline(always)]
    pub fn unit(i: usize) -> Self {
        Self::new(&[(i, 1.0)])
    }

    /// A row from (state index, value) pairs; extra pairs beyond [`ROW_NNZ`] are ignored.
    /// An index above 255 is stored as 255, which is beyond every filter's state: the update
    /// refuses such a row. Inlined, so that a row built from a fixed list of pairs is
    /// assembled in registers and stored once where the batch keeps it (built out of line,
    /// its index bytes were written one by one and read back by the copy into the batch
    /// through wider loads: a store-forwarding stall on every component, measured ≈ 7 % of a
    /// default-mode fusion).
    #[inline(always)]
    pub fn new(entries: &[(usize, f64)]) -> Self {
        let mut r = Row::default();
        for (k, &(i, v)) in entries.iter().take(ROW_NNZ).enumerate() {
            r.idx[k] = u8::try_from(i).unwrap_or(u8::MAX);
            r.hi = r.hi.max(r.idx[k]);
            r.val[k] = v;
            r.len = k as u8 + 1;
        }
        r
    }

    /// The number of non-zeros.
    #[inline(always)]
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    /// True for a row without non-zeros.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Non-zero `k`: its state index and value.
    #[inline(always)]
    pub fn entry(&self, k: usize) -> (usize, f64) {
        (usize::from(self.idx[k]), self.val[k])
    }

    /// h·v.
    #[inline]
    pub fn dot<const N: usize>(&self, v: &SVector<f64, N>) -> f64 {
        let mut s = 0.0;
        for k in 0..self.len() {
            let (i, h) = self.entry(k);
            s += h * v[i];
        }
        s
    }

    /// P hᵀ.
    #[inline]
    pub fn p_ht<const N: usize>(&self, p: &SMatrix<f64, N, N>) -> SVector<f64, N> {
        let mut u = SVector::<f64, N>::zeros();
        for k in 0..self.len() {
            let (i, h) = self.entry(k);
            u.axpy(h, &p.column(i), 1.0);
        }
        u
    }
}

/// A measurement of `m` ≤ 3 components: rows, innovations y = z − h(x̂) and variances r.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Batch {
    /// Jacobian rows.
    pub rows: [Row; 3],
    /// Innovations.
    pub y: [f64; 3],
    /// Measurement variances (diagonal R).
    pub r: [f64; 3],
    /// Number of components used.
    pub m: usize,
}

impl Batch {
    /// Appends one component.
    #[inline(always)]
    pub fn push(&mut self, row: Row, y: f64, r: f64) {
        if self.m < 3 {
            self.rows[self.m] = row;
            self.y[self.m] = y;
            self.r[self.m] = r;
            self.m += 1;
        }
    }
}

/// What became of an update.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum UpdateResult {
    /// Fused; NIS with `m` degrees of freedom.
    Applied {
        /// Normalised innovation squared before the update.
        nis: f64,
        /// Its degrees of freedom.
        dof: usize,
    },
    /// NIS above the gate: not fused.
    Gated {
        /// Normalised innovation squared.
        nis: f64,
        /// The gate it exceeded.
        threshold: f64,
    },
    /// The innovation covariance was not positive, or an update would have made a variance
    /// non-positive: not fused.
    Refused,
}

/// Makes P exactly symmetric: P ← (P + Pᵀ)/2.
pub fn symmetrise<const N: usize>(p: &mut SMatrix<f64, N, N>) {
    for c in 0..N {
        for r in (c + 1)..N {
            let m = 0.5 * (p[(r, c)] + p[(c, r)]);
            p[(r, c)] = m;
            p[(c, r)] = m;
        }
    }
}

/// The normalised innovation squared yᵀ S⁻¹ y of a batch, S = H P Hᵀ + R. `None` if S is
/// not positive definite.
pub fn nis<const N: usize>(p: &SMatrix<f64, N, N>, b: &Batch) -> Option<f64> {
    let mut s = Matrix3::<f64>::identity();
    let mut y = Vector3::<f64>::zeros();
    let mut u = [SVector::<f64, N>::zeros(); 3];
    for i in 0..b.m {
        u[i] = b.rows[i].p_ht(p);
    }
    for i in 0..b.m {
        y[i] = b.y[i];
        for j in 0..b.m {
            s[(i, j)] = b.rows[j].dot(&u[i]);
        }
        s[(i, i)] += b.r[i];
    }
    let chol = s.cholesky()?;
    let v = chol.solve(&y);
    let n = y.dot(&v);
    n.is_finite().then_some(n)
}

/// Gates the batch at `threshold` (χ²_m; `f64::INFINITY` disables the gate) and fuses it
/// as one m-dimensional update (for a diagonal R this equals m sequential scalar updates,
/// each innovation corrected for the earlier components, up to rounding). Angular
/// innovations must already be wrapped.
///
/// With C = P Hᵀ (a gather of a few columns: H is sparse), S = H C + R = L Lᵀ (Cholesky,
/// m ≤ 3, by hand, from the root-free L̃ D L̃ᵀ with L = L̃ D^½) and W = C L⁻ᵀ, the
/// optimal-gain update is
/// K = C S⁻¹ = W L⁻¹, x ← x + W (L⁻¹ y), P ← P − K S Kᵀ = P − W Wᵀ, NIS = ‖L⁻¹ y‖².
/// For a measurement that selects one state (H = e_i) this is the rank-one column operation
/// P ← P − P[:, i] P[i, :] / (P_ii + R). Each element is P_ij − Σ_a W_ia W_ja with the same
/// products summed in the same order for (i, j) and (j, i), so P stays exactly symmetric;
/// every new variance is computed exactly as it will be written and checked positive before
/// anything is written. O(m N²) with no pass over P except the one that writes it.
///
/// Reads and writes all of P; [`update_upper`] is the same update on the upper triangle only.
pub fn update<const N: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    update_dispatch::<N, N, WPAD, false>(x, p, b, threshold)
}

/// [`update`] on the upper triangle of P and its leading [`NAV`] × [`NAV`] block (the
/// navigation states): it reads only the elements P_ij with i ≤ j or i, j < [`NAV`] and
/// keeps those current; the rest of the strict lower triangle is not read and goes stale
/// (a few of its elements next to the diagonal are overwritten with meaningless values, so
/// that every column is processed in whole AVX2 vectors). Every element kept current gets
/// exactly the value [`update`] gives it (the same products in the same order), so with
/// [`mirror_lower`] afterwards the result is
/// bit-identical to [`update`]'s, at about 60 % of the arithmetic of the O(m N²) apply for
/// N = 29. The navigation block is kept whole because it is what the estimate copies after
/// every measurement and what the covariance prediction reads by columns; its columns are
/// then 12 rows long, three AVX2 vectors. The default-mode filter fuses four or five
/// measurements per 50 Hz cycle this way and lets its covariance prediction (which reads
/// only these elements and writes all of P) restore the lower triangle once per cycle.
pub fn update_upper<const N: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    update_dispatch::<N, N, WPAD, true>(x, p, b, threshold)
}

/// [`update_upper`] over the leading `L` states only: the states `L..N` must be *off* —
/// uncoupled (their rows and columns of P zero off the diagonal) and read by no row of the
/// batch — as the default mode's vertical-current and model-mismatch states are while their
/// σ is 0 (`tight::live`). `W` is `L` rounded up to whole AVX2 vectors (the gathered
/// columns' length: 40 for `L` = 37, 36 for 33, 32 for 32).
///
/// The result is bit-identical to [`update_upper`]'s: for an off state j the gathered C_j is
/// Σ h·0 = +0, so W_j = +0, its column gets P_ij − W_i·0 (the same value: +0 stays +0, the
/// diagonal its variance), its row's new elements likewise and x_j += +0·z changes nothing;
/// the loops that skip those states leave the same values where they were. A batch with a
/// row on a state at or beyond `L` takes [`update_upper`] (no off state is ever measured;
/// the check reads each row's largest index, kept by [`Row::new`]).
///
/// Why a bound fixed at compile time and not found at run time: the run-time forms measured
/// before (a scan of P for zero columns in the update, 1.037×; the zero components of the
/// gain, 1.032×, PERFORMANCE.md) pay a scan per update and turn the column loops' trip counts
/// into run-time values; here the loops are those of an `L`-state filter (the 32-state
/// filter's code, padded to 32 rather than 40), chosen once per update by a match.
pub fn update_upper_live<const N: usize, const L: usize, const W: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    const { assert!(L <= N && L <= W && W.is_multiple_of(4) && W < L + 4 && NAV <= L) };
    let beyond = b.rows[..b.m.min(3)].iter().any(|r| usize::from(r.hi) >= L);
    if beyond {
        return update_upper(x, p, b, threshold);
    }
    update_dispatch::<N, L, W, true>(x, p, b, threshold)
}

/// The `S`/`T` of [`update_upper_select`] that stands for "no such entry": a row pattern of
/// one entry per component (`T` = `NONE`), or, for both, the batch's own rows read at run
/// time (every other entry point of this module).
pub const NONE: usize = usize::MAX;

/// [`update_upper_live`] for a batch of exactly `M` components whose rows are known to the
/// caller: row a is h = v·e_(S+a) + v′·e_(T+a) (two entries, in that order) or, with
/// `T` = [`NONE`], h = v·e_(S+a) — the rows of the measurements that select states (IMU
/// velocity u + b_u, attitude Θ + b_Θ, rates ω + b_g, DVL, depth: `tight::fill_batch`). The
/// values v are read from the batch; the state indices are constants, so the gather of
/// C = P Hᵀ and S = H C + R are compiled for them: each entry's split between the rows
/// kept in its column and those read from its row (`rows_kept`) is known at compile time
/// and its loops are straight-line code, where the run-time indices cost every entry its
/// loop set-up (≈ 55 instructions an entry, six entries for three pairs; the gather was
/// ≈ 670 of the ≈ 2 450 instructions of a three-component update, callgrind `cycle_ab
/// cycle tight 20`).
///
/// The same values in the same order as [`update_upper_live`] (the rows' indices are the
/// ones the run-time form reads): bit-identical. A batch whose rows are not that pattern
/// (another count, length or index) takes [`update_upper_live`]: the pattern is checked,
/// not trusted.
pub fn update_upper_select<
    const N: usize,
    const L: usize,
    const W: usize,
    const M: usize,
    const S: usize,
    const T: usize,
>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    const {
        assert!(L <= N && L <= W && W.is_multiple_of(4) && W < L + 4 && NAV <= L);
        assert!(M >= 1 && M <= 3 && S + M <= L && (T == NONE || T + M <= L));
    };
    if !rows_are::<M, S, T>(b) {
        return update_upper_live::<N, L, W>(x, p, b, threshold);
    }
    #[cfg(target_arch = "x86_64")]
    if avx2_fma() {
        // SAFETY: the CPU supports AVX2 and FMA (checked at run time just above).
        return unsafe { update_select_avx2::<N, L, W, M, S, T>(x, p, b, threshold) };
    }
    update_upper_body::<N, L, W, M, S, T>(x, p, b, threshold)
}

/// True when `b` has exactly `M` components, row a with the entries on states `S + a` and
/// (unless `T` is [`NONE`]) `T + a`, in that order: the pattern [`update_upper_select`] is
/// compiled for.
#[inline(always)]
fn rows_are<const M: usize, const S: usize, const T: usize>(b: &Batch) -> bool {
    let len = if T == NONE { 1 } else { 2 };
    let mut ok = b.m == M;
    for (a, row) in b.rows.iter().enumerate().take(M) {
        ok &= row.len() == len && usize::from(row.idx[0]) == S + a;
        if T != NONE {
            ok &= usize::from(row.idx[1]) == T + a;
        }
    }
    ok
}

/// [`update_upper_select`]'s update compiled for AVX2 and FMA (as [`update_m_avx2`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn update_select_avx2<
    const N: usize,
    const L: usize,
    const W: usize,
    const M: usize,
    const S: usize,
    const T: usize,
>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    update_upper_body::<N, L, W, M, S, T>(x, p, b, threshold)
}

/// The number of entries of row `a` of `b`: the batch's own, or the pattern's (`S`, `T`
/// not [`NONE`]: [`update_upper_select`], which has checked that they agree).
#[inline(always)]
fn row_len<const S: usize, const T: usize>(b: &Batch, a: usize) -> usize {
    if S == NONE {
        b.rows[a].len()
    } else if T == NONE {
        1
    } else {
        2
    }
}

/// Entry `k` of row `a` of `b` (state index, value): the index from the batch, or the
/// pattern's constant (`S`, `T` not [`NONE`]), the value from the batch either way.
#[inline(always)]
fn row_entry<const S: usize, const T: usize>(b: &Batch, a: usize, k: usize) -> (usize, f64) {
    if S == NONE {
        b.rows[a].entry(k)
    } else {
        (if k == 0 { S + a } else { T + a }, b.rows[a].val[k])
    }
}

/// The batch's component count m as the const parameter of [`update_m`] (one copy of the
/// match for [`update`], [`update_upper`] and [`update_upper_live`]; `L`, `W` the live
/// bound and its padded length, used by the upper-triangle form only).
#[inline(always)]
fn update_dispatch<const N: usize, const L: usize, const W: usize, const UPPER: bool>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    match b.m {
        0 => UpdateResult::Refused,
        1 => update_m::<N, L, W, 1, UPPER>(x, p, b, threshold),
        2 => update_m::<N, L, W, 2, UPPER>(x, p, b, threshold),
        _ => update_m::<N, L, W, 3, UPPER>(x, p, b, threshold),
    }
}

/// The leading block of P that [`update_upper`] keeps whole (both triangles): the 12
/// navigation states [η; ν].
pub const NAV: usize = 12;

/// Rows `0..rows_kept(j)` of column j are the elements [`update_upper`] keeps current: the
/// upper triangle, and the whole column inside the [`NAV`] block.
#[inline(always)]
pub fn rows_kept<const N: usize>(j: usize) -> usize {
    (j + 1).max(NAV).min(N)
}

/// Copies the [`NAV`] × [`NAV`] block of P (kept whole by [`update_upper`]) into `out`,
/// column by column in blocks of four rows — with AVX, one 32-byte load and store each. The
/// estimate copies this block after every measurement, right after an update has stored it
/// in those same blocks of four (the apply's AVX2 stores): loads of the same width and
/// address take their values straight from those stores, where the element-wise copy's
/// narrower loads (baseline x86-64: 16 bytes) waited for the stores to complete (perf: the
/// copy was ~4 % of the default cycle).
pub fn copy_nav_block<const N: usize>(p: &SMatrix<f64, N, N>, out: &mut SMatrix<f64, NAV, NAV>) {
    #[cfg(target_arch = "x86_64")]
    if avx2() {
        // SAFETY: the CPU supports AVX2 (checked at run time just above).
        unsafe { copy_nav_block_avx::<N>(p, out) };
        return;
    }
    copy_nav_block_body::<N>(p, out);
}

/// [`copy_nav_block_body`] compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn copy_nav_block_avx<const N: usize>(
    p: &SMatrix<f64, N, N>,
    out: &mut SMatrix<f64, NAV, NAV>,
) {
    copy_nav_block_body::<N>(p, out);
}

#[inline(always)]
fn copy_nav_block_body<const N: usize>(p: &SMatrix<f64, N, N>, out: &mut SMatrix<f64, NAV, NAV>) {
    const { assert!(NAV <= N) };
    let src = p.as_slice();
    for (j, col) in out.as_mut_slice().chunks_exact_mut(NAV).enumerate() {
        let from = &src[j * N..j * N + NAV];
        for (d, s) in col
            .as_chunks_mut::<4>()
            .0
            .iter_mut()
            .zip(from.as_chunks::<4>().0)
        {
            *d = *s;
        }
    }
}

/// Copies the upper triangle of P onto the lower one (P_ji ← P_ij for i < j): what a P
/// last written by [`update_upper`] needs before anything reads its lower triangle.
pub fn mirror_lower<const N: usize>(p: &mut SMatrix<f64, N, N>) {
    for c in 1..N {
        for r in 0..c {
            p[(c, r)] = p[(r, c)];
        }
    }
}

/// P_ij of a symmetric P of which only the upper triangle (and the [`NAV`] block) is
/// current.
#[inline(always)]
pub fn upper<const N: usize>(p: &SMatrix<f64, N, N>, i: usize, j: usize) -> f64 {
    if i <= j {
        p[(i, j)]
    } else {
        p[(j, i)]
    }
}

/// [`update`] for exactly `M` components, through the widest vector unit the CPU has (the
/// same operations in the same order on every path: the results are bit-identical).
#[inline]
fn update_m<const N: usize, const L: usize, const W: usize, const M: usize, const UPPER: bool>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    #[cfg(target_arch = "x86_64")]
    if avx2_fma() {
        // SAFETY: the CPU supports AVX2 and FMA (checked at run time just above).
        return unsafe { update_m_avx2::<N, L, W, M, UPPER>(x, p, b, threshold) };
    }
    update_m_body_live::<N, L, W, M, UPPER>(x, p, b, threshold)
}

/// [`update_m_body`] compiled for AVX2 and FMA: every `f64::mul_add` of the update becomes
/// one fused vector instruction. The portable path computes the same fused operations
/// through the standard library's correctly rounded `mul_add` (slower where the CPU has no
/// FMA unit, the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn update_m_avx2<
    const N: usize,
    const L: usize,
    const W: usize,
    const M: usize,
    const UPPER: bool,
>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    update_m_body_live::<N, L, W, M, UPPER>(x, p, b, threshold)
}

/// a − b·c rounded once (fused multiply–add): every accumulation of the update.
#[inline(always)]
fn nmadd(a: f64, b: f64, c: f64) -> f64 {
    (-b).mul_add(c, a)
}

/// a + b·c rounded once (fused multiply–add).
#[inline(always)]
fn madd(a: f64, b: f64, c: f64) -> f64 {
    b.mul_add(c, a)
}

/// The update for exactly `M` components (the loops over components unroll; the O(N²)
/// loop runs over contiguous column segments and vectorises). `UPPER`: P's upper triangle
/// only (see [`update_upper`]), through [`update_upper_body`].
///
/// Every sum of products is accumulated by fused multiply–adds, in the order of the
/// components and of the row entries: one rounding per term instead of two. (This departs
/// from the plain products and sums by rounding only: a 300 s mission's position estimates
/// move by less than 1e-9 m.)
#[inline(always)]
#[cfg(test)]
pub(crate) fn update_m_body<const N: usize, const M: usize, const UPPER: bool>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    update_m_body_live::<N, N, WPAD, M, UPPER>(x, p, b, threshold)
}

/// [`update_m_body`] with the live bound `L` and its padded length `W` of the
/// upper-triangle form ([`update_upper_live`]; the full form reads neither).
#[inline(always)]
pub(crate) fn update_m_body_live<
    const N: usize,
    const L: usize,
    const W: usize,
    const M: usize,
    const UPPER: bool,
>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    if UPPER {
        return update_upper_body::<N, L, W, M, NONE, NONE>(x, p, b, threshold);
    }
    let ps = p.as_mut_slice();
    // C = P Hᵀ, one gathered column per component (later turned into W in place)
    let mut w = [[0.0f64; N]; M];
    for (a, ca) in w.iter_mut().enumerate() {
        let row = &b.rows[a];
        for k in 0..row.len() {
            let (idx, v) = row.entry(k);
            let Some(col) = ps.get(idx * N..(idx + 1) * N) else {
                return UpdateResult::Refused;
            };
            for (ci, pi) in ca.iter_mut().zip(col) {
                *ci = madd(*ci, v, *pi);
            }
        }
    }
    let (l, inv_diag, z, nis) = match factor::<M, N, NONE, NONE>(&w, b, threshold) {
        Ok(f) => f,
        Err(r) => return r,
    };
    whiten_columns(&mut w, &l, &inv_diag);
    // the new diagonal, P_ii − Σ_a W_ia², exactly as it will be written, must stay positive
    // (all of it checked without an early exit: no branch per element; NaN fails too)
    let mut positive = true;
    for (i, di) in ps.iter().step_by(N + 1).enumerate().take(N) {
        positive &= downdate::<N, M>(*di, &w, i, i) > MIN_VARIANCE;
    }
    if !positive {
        return UpdateResult::Refused;
    }
    // P ← P − W Wᵀ, column by column in blocks of four rows (contiguous: one AVX2 vector
    // each)
    let w4: [&[[f64; 4]]; M] = std::array::from_fn(|a| w[a].as_chunks::<4>().0);
    for (j, chunk) in ps.chunks_exact_mut(N).enumerate() {
        let mut wj = [0.0f64; M];
        for a in 0..M {
            wj[a] = w[a][j];
        }
        let (c4, rem) = chunk.as_chunks_mut::<4>();
        let full = c4.len() * 4;
        for (q, cq) in c4.iter_mut().enumerate() {
            for l in 0..4 {
                let mut t = cq[l];
                for a in 0..M {
                    t = nmadd(t, w4[a][q][l], wj[a]);
                }
                cq[l] = t;
            }
        }
        for (l, ci) in rem.iter_mut().enumerate() {
            let i = full + l;
            let mut t = *ci;
            for a in 0..M {
                t = nmadd(t, w[a][i], wj[a]);
            }
            *ci = t;
        }
    }
    add_gain(x, &w, &z, N);
    UpdateResult::Applied { nis, dof: M }
}

/// The factors of S = H C + R (C = P Hᵀ gathered in `w`): the Cholesky factor L (as its
/// off-diagonal entries and the inverses of its diagonal), z = L⁻¹ y and NIS = ‖z‖²; or the
/// update's result when S is not positive definite or the gate rejects the innovation.
#[allow(clippy::type_complexity)]
#[inline(always)]
fn factor<const M: usize, const W: usize, const S: usize, const T: usize>(
    w: &[[f64; W]; M],
    b: &Batch,
    threshold: f64,
) -> Result<([[f64; M]; M], [f64; M], [f64; M], f64), UpdateResult> {
    // S = H P Hᵀ + R, symmetrised (H P Hᵀ is symmetric up to rounding). Each s_ab is the
    // sum over row b's entries in their order from 0; the entries are the outer loop, each
    // read once and used for every a (with a outside, the compiler read all nine possible
    // entries of every row up front for the M passes and kept them on the stack: ≈ 80
    // instructions an update)
    let mut s = [[0.0f64; M]; M];
    for bb in 0..M {
        for k in 0..row_len::<S, T>(b, bb) {
            let (i, h) = row_entry::<S, T>(b, bb, k);
            for a in 0..M {
                s[a][bb] = madd(s[a][bb], h, w[a][i]);
            }
        }
    }
    for a in 0..M {
        for bb in (a + 1)..M {
            let v = 0.5 * (s[a][bb] + s[bb][a]);
            s[a][bb] = v;
            s[bb][a] = v;
        }
        s[a][a] += b.r[a];
    }
    // S = L̃ D L̃ᵀ (L̃ unit lower triangular): the pivots d_a chain through one division each,
    // the square roots of the symmetric factor L = L̃ D^½ are taken beside that chain rather
    // than on it (a departure from the Cholesky recurrence by rounding only); a pivot that is
    // not positive (or NaN) means S is not positive definite
    let mut lt = [[0.0f64; M]; M];
    let mut u = [[0.0f64; M]; M];
    let mut rd = [0.0f64; M];
    for a in 0..M {
        for bb in 0..a {
            // u_ab = l̃_ab d_b = s_ab − Σ_k l̃_ak l̃_bk d_k
            let mut v = s[a][bb];
            for k in 0..bb {
                v = nmadd(v, lt[a][k], u[bb][k]);
            }
            u[a][bb] = v;
            lt[a][bb] = v * rd[bb];
        }
        let mut v = s[a][a];
        for k in 0..a {
            v = nmadd(v, lt[a][k], u[a][k]);
        }
        // v positive and finite (NaN fails both tests): v > 0 leaves +∞ out only through
        // its reciprocal, 1/∞ = +0 (a positive subnormal's is +∞ > 0, kept as before).
        // Written as `v > 0 && v.is_finite()`, or as v < ∞, LLVM merges the tests into a
        // floating-point class test lowered to integer bit tests on v (≈ 25 instructions a
        // pivot, callgrind); the reciprocal is needed anyway
        let r = 1.0 / v;
        if !(v > 0.0 && r > 0.0) {
            return Err(UpdateResult::Refused);
        }
        rd[a] = r;
        u[a][a] = v;
    }
    let mut l = [[0.0f64; M]; M];
    let mut inv_diag = [0.0f64; M];
    let mut root = [0.0f64; M];
    for a in 0..M {
        root[a] = u[a][a].sqrt();
        inv_diag[a] = 1.0 / root[a];
        for k in 0..a {
            l[a][k] = lt[a][k] * root[k];
        }
    }
    // z = L⁻¹ y; NIS = ‖z‖²
    let mut z = [0.0f64; M];
    let mut nis = 0.0;
    for a in 0..M {
        let mut v = b.y[a];
        for k in 0..a {
            v = nmadd(v, l[a][k], z[k]);
        }
        z[a] = v * inv_diag[a];
        nis = madd(nis, z[a], z[a]);
    }
    if !nis.is_finite() {
        return Err(UpdateResult::Refused);
    }
    if nis > threshold {
        return Err(UpdateResult::Gated { nis, threshold });
    }
    Ok((l, inv_diag, z, nis))
}

/// Width of the gathered columns in [`update_upper_body`]: whole AVX2 vectors for every
/// N ≤ 40 (the padding rows stay zero; the default mode's N is 37 since the model-mismatch
/// factor states, `tight::MISMATCH`; 40 is the smallest whole-vector pad ≥ 37).
const WPAD: usize = 40;

/// [`update_m_body`] on the upper triangle and the [`NAV`] block ([`update_upper`]): the
/// same operations in the same order for every element kept current, arranged for the
/// 29-state filter. The gathered columns are padded to whole vectors (W = C L⁻ᵀ runs over
/// whole padded columns, the new diagonal and the apply element by element; the rows of a
/// column beyond those kept current are read from its row, by whole columns of P rather
/// than by a computed index per element: that halved the gather's time in a
/// cycle-counter profile of the update); each column of P is processed
/// only down to the rows kept current, rounded up to whole blocks of four (the rows beyond
/// are outside the elements kept current: what they get is not read). Against the layout
/// of [`update_m_body`] (unpadded columns, W column by column) this took about 15 % less
/// time per 29-state update in a micro-benchmark; for the 12 states of paper mode it took
/// about 10 % more, so the full update keeps that layout. The apply takes the columns four
/// at a time (the four share their block count; each block of W is loaded once for them
/// and their W_j stay in registers): callgrind `cycle_ab cycle tight 20` 76.23 M → 71.67 M
/// instructions against one column at a time, the same bits.
#[inline(always)]
fn update_upper_body<
    const N: usize,
    const L: usize,
    const W: usize,
    const M: usize,
    const S: usize,
    const T: usize,
>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    // `L` ≤ N live states ([`update_upper_live`]; N for [`update_upper`]), gathered into
    // columns of `W` rows (whole vectors)
    const { assert!(N <= WPAD && L <= N && L <= W && W.is_multiple_of(4)) };
    let ps = p.as_mut_slice();
    // C = P Hᵀ, one gathered column per component (later turned into W in place): the
    // batch's own rows, or the pattern of [`update_upper_select`] (constant indices)
    let mut w = [[0.0f64; W]; M];
    if S == NONE {
        for (a, ca) in w.iter_mut().enumerate() {
            for k in 0..b.rows[a].len() {
                let (idx, v) = b.rows[a].entry(k);
                if idx >= L {
                    return UpdateResult::Refused;
                }
                // the rows kept current from column idx, the rest from row idx (P_r,idx =
                // P_idx,r): the same values, summed in the same order, as the full column
                let kept = rows_kept::<L>(idx);
                let (head, tail) = ca[..L].split_at_mut(kept);
                for (ci, pi) in head.iter_mut().zip(&ps[idx * N..]) {
                    *ci = madd(*ci, v, *pi);
                }
                for (ci, col) in tail.iter_mut().zip(ps[kept * N..].chunks_exact(N)) {
                    *ci = madd(*ci, v, col[idx]);
                }
            }
        }
    } else {
        // one call per component with its index a a literal: every split below constant
        gather_pattern::<N, L, W, S, T>(ps, b, 0, &mut w[0]);
        if M > 1 {
            gather_pattern::<N, L, W, S, T>(ps, b, 1, &mut w[1]);
        }
        if M > 2 {
            gather_pattern::<N, L, W, S, T>(ps, b, 2, &mut w[2]);
        }
    }
    let (l, inv_diag, z, nis) = match factor::<M, W, S, T>(&w, b, threshold) {
        Ok(f) => f,
        Err(r) => return r,
    };
    whiten_columns(&mut w, &l, &inv_diag);
    // the new diagonal over whole padded vectors: P's diagonal gathered first (the padding
    // rows 1, with W zero there: positive), then the same downdate per element
    let mut dg = [1.0f64; W];
    for (i, d) in dg.iter_mut().enumerate().take(L) {
        *d = ps[i * (N + 1)];
    }
    let mut positive = true;
    for (i, d) in dg.iter().enumerate() {
        positive &= downdate::<W, M>(*d, &w, i, i) > MIN_VARIANCE;
    }
    if !positive {
        return UpdateResult::Refused;
    }
    // whole blocks of four rows within both the column (N rows) and W's (W rows)
    let full = W.min(N) / 4;
    // the columns four at a time: the four columns 4g..4g + 4 keep the same number of
    // blocks (rows_kept(j).div_ceil(4) = max(g + 1, 3) for each of them, L ≥ NAV), so each block
    // of W is loaded once for the four and their W_j stay in registers, where the column
    // loop below (for the columns beyond the last whole group of four) loads each block of
    // W again per column and recomputes its block count. The same operations per element
    // as that loop (each element is its own chain of M fused multiply–adds): the same bits
    let quads = L / 4;
    if let Some(cols) = ps.as_chunks_mut::<N>().0.get_mut(..4 * quads) {
        for (g, quad) in cols.as_chunks_mut::<4>().0.iter_mut().enumerate() {
            let mut wq = [[0.0f64; M]; 4];
            for (c, wc) in wq.iter_mut().enumerate() {
                for a in 0..M {
                    wc[a] = w[a][4 * g + c];
                }
            }
            let nq = rows_kept::<L>(4 * g).div_ceil(4).min(full);
            debug_assert_eq!(nq, rows_kept::<L>(4 * g + 3).div_ceil(4).min(full));
            for q in 0..nq {
                for (col, wc) in quad.iter_mut().zip(&wq) {
                    apply_block(col, &w, wc, q);
                }
            }
            // rows kept beyond the whole blocks (only where L > 4·full: never for the
            // default mode's bounds), element by element as below
            if L > 4 * full {
                for (c, (col, wc)) in quad.iter_mut().zip(&wq).enumerate() {
                    if rows_kept::<L>(4 * g + c) > 4 * full {
                        apply_rows(col, &w, wc, 4 * full..L);
                    }
                }
            }
        }
    }
    for j in 4 * quads..L {
        let mut wj = [0.0f64; M];
        for a in 0..M {
            wj[a] = w[a][j];
        }
        let rows = rows_kept::<L>(j);
        let col = &mut ps[j * N..j * N + N];
        let nq = rows.div_ceil(4).min(full);
        for q in 0..nq {
            apply_block(col, &w, &wj, q);
        }
        if rows > 4 * full {
            apply_rows(col, &w, &wj, 4 * full..L);
        }
    }
    add_gain(x, &w, &z, L);
    UpdateResult::Applied { nis, dof: M }
}

/// Component `a` of C = P Hᵀ for [`update_upper_select`]'s row pattern (`S`, `T` not
/// [`NONE`]; the batch checked against it), into `out`: element r is
/// madd(madd(+0, v, P_r,S+a), v′, P_r,T+a) — the run-time gather's accumulation onto its
/// zeroed column, the same two fused operations in the same order, so the same bits — with
/// each P_r,i read from column i for the rows it keeps current (`rows_kept`) and from row i
/// beyond. With the indices constant, the rows split into at most three ranges of constant
/// bounds (both entries from their columns, one from its column, both from their rows),
/// each element computed and stored once instead of accumulated through memory entry by
/// entry; the padding rows `L..W` stay zero.
#[inline(always)]
fn gather_pattern<
    const N: usize,
    const L: usize,
    const W: usize,
    const S: usize,
    const T: usize,
>(
    ps: &[f64],
    b: &Batch,
    a: usize,
    out: &mut [f64; W],
) {
    let (i0, v0) = row_entry::<S, T>(b, a, 0);
    let k0 = rows_kept::<L>(i0);
    let col0 = &ps[i0 * N..i0 * N + k0];
    // the columns of P from row r on, one chunk per column (P_r,i = column r's element i)
    let cols_from = |r: usize| ps[r * N..].chunks_exact(N);
    if T == NONE {
        for (o, pc) in out[..k0].iter_mut().zip(col0) {
            *o = madd(0.0, v0, *pc);
        }
        for (o, c) in out[k0..L].iter_mut().zip(cols_from(k0)) {
            *o = madd(0.0, v0, c[i0]);
        }
        return;
    }
    let (i1, v1) = row_entry::<S, T>(b, a, 1);
    let k1 = rows_kept::<L>(i1);
    let (lo, hi) = (k0.min(k1), k0.max(k1));
    let col1 = &ps[i1 * N..i1 * N + k1];
    for ((o, p0), p1) in out[..lo].iter_mut().zip(col0).zip(col1) {
        *o = madd(madd(0.0, v0, *p0), v1, *p1);
    }
    // rows lo..hi: exactly one of the two entries is in its column's kept rows
    if k0 > k1 {
        for ((o, p0), c) in out[lo..hi].iter_mut().zip(&col0[lo..]).zip(cols_from(lo)) {
            *o = madd(madd(0.0, v0, *p0), v1, c[i1]);
        }
    } else {
        for ((o, p1), c) in out[lo..hi].iter_mut().zip(&col1[lo..]).zip(cols_from(lo)) {
            *o = madd(madd(0.0, v0, c[i0]), v1, *p1);
        }
    }
    for (o, c) in out[hi..L].iter_mut().zip(cols_from(hi)) {
        *o = madd(madd(0.0, v0, c[i0]), v1, c[i1]);
    }
}

/// Rows 4q..4q + 4 of a column of P less their terms of W Wᵀ (`wj`: the column's W_j,
/// one per component): each element its own chain of M fused multiply–adds, the components
/// in order (the apply of [`update_upper_body`], whose grouped columns and column tail both
/// take it: one AVX2 vector per block).
#[inline(always)]
fn apply_block<const W: usize, const M: usize>(
    col: &mut [f64],
    w: &[[f64; W]; M],
    wj: &[f64; M],
    q: usize,
) {
    apply_rows(col, w, wj, 4 * q..4 * q + 4);
}

/// Rows `rows` of a column of P less their terms of W Wᵀ, one by one: p − Σ_a W_ia W_ja,
/// the components subtracted in order (the same chain as [`downdate`]); [`apply_block`]
/// for a whole block, and alone for the rows beyond the whole blocks.
#[inline(always)]
fn apply_rows<const W: usize, const M: usize>(
    col: &mut [f64],
    w: &[[f64; W]; M],
    wj: &[f64; M],
    rows: std::ops::Range<usize>,
) {
    for i in rows {
        let mut t = col[i];
        for a in 0..M {
            t = nmadd(t, w[a][i], wj[a]);
        }
        col[i] = t;
    }
}

/// W = C L⁻ᵀ in place (`w` holds C on entry), column by column: forward substitution over
/// the components, each step over whole columns (`W` is the column length, `N` or the padded
/// one: the same operations per element either way). The one whitening of both layouts.
#[inline(always)]
fn whiten_columns<const W: usize, const M: usize>(
    w: &mut [[f64; W]; M],
    l: &[[f64; M]; M],
    inv_diag: &[f64; M],
) {
    for a in 0..M {
        let (done, rest) = w.split_at_mut(a);
        let wa = &mut rest[0];
        for k in 0..a {
            let lk = l[a][k];
            for (wi, wk) in wa.iter_mut().zip(&done[k]) {
                *wi = nmadd(*wi, lk, *wk);
            }
        }
        let d = inv_diag[a];
        for wi in wa.iter_mut() {
            *wi *= d;
        }
    }
}

/// x ← x + W z (the gain times the whitened innovation, K y = W L⁻¹ y), summed over the
/// components in order: the one state increment of both layouts (`W` is the column length,
/// `N` or the padded one), over the states `0..live` (the rest are off and their gain is
/// zero, [`update_upper_live`]).
#[inline(always)]
fn add_gain<const N: usize, const W: usize, const M: usize>(
    x: &mut SVector<f64, N>,
    w: &[[f64; W]; M],
    z: &[f64; M],
    live: usize,
) {
    for i in 0..live.min(N) {
        let mut dx = w[0][i] * z[0];
        for a in 1..M {
            dx = madd(dx, w[a][i], z[a]);
        }
        x[i] += dx;
    }
}

/// p − (W Wᵀ)_ij, the components subtracted in order (the same expression as the apply
/// loop: what the element will be).
#[inline(always)]
fn downdate<const W: usize, const M: usize>(p: f64, w: &[[f64; W]; M], i: usize, j: usize) -> f64 {
    let mut t = p;
    for a in 0..M {
        t = nmadd(t, w[a][i], w[a][j]);
    }
    t
}

/// A small kernel outside this module that [`with_avx2`] compiles twice: its `run` must be
/// `#[inline(always)]` (so that it is inlined into the AVX2 copy; a closure is not).
pub(crate) trait Kernel {
    /// What the kernel returns.
    type Out;
    /// The kernel's body.
    fn run(self) -> Self::Out;
}

/// `k.run()` compiled for AVX2 (without FMA: the same roundings as the portable build) where
/// the CPU has it, the portable build otherwise.
#[inline(always)]
pub(crate) fn with_avx2<K: Kernel>(k: K) -> K::Out {
    #[cfg(target_arch = "x86_64")]
    if avx2() {
        // SAFETY: the CPU supports AVX2 (checked at run time just above).
        return unsafe { run_avx2(k) };
    }
    k.run()
}

/// [`with_avx2`]'s AVX2 copy.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_avx2<K: Kernel>(k: K) -> K::Out {
    k.run()
}

/// `k.run()` compiled for AVX2 and FMA where the CPU has both, the portable build otherwise:
/// for kernels whose fused operations are written out (`f64::mul_add`; the compiler fuses
/// nothing else), so that both copies give the same bits.
#[inline(always)]
pub(crate) fn with_avx2_fma<K: Kernel>(k: K) -> K::Out {
    #[cfg(target_arch = "x86_64")]
    if avx2_fma() {
        // SAFETY: the CPU supports AVX2 and FMA (checked at run time just above).
        return unsafe { run_avx2_fma(k) };
    }
    k.run()
}

/// [`with_avx2_fma`]'s AVX2 and FMA copy.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2_fma<K: Kernel>(k: K) -> K::Out {
    k.run()
}

/// True when the CPU has AVX2 (x86-64, detected once at run time; the build itself targets
/// baseline x86-64, so the binary stays portable). The hot loops of the update and of the
/// covariance prediction are compiled twice and take the AVX2 copy when this holds.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// True when the CPU has AVX2 and FMA (x86-64, detected once at run time): the update's
/// vector path.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_update_matches_textbook_form() {
        let mut p = SMatrix::<f64, 4, 4>::new(
            2.0, 0.3, 0.1, 0.0, 0.3, 1.0, 0.2, 0.1, 0.1, 0.2, 1.5, 0.0, 0.0, 0.1, 0.0, 0.7,
        );
        let mut x = SVector::<f64, 4>::new(1.0, 2.0, 3.0, 4.0);
        let h = SMatrix::<f64, 1, 4>::new(0.5, 0.0, -1.0, 0.0);
        let r = 0.2;
        let y = 0.4;
        let s = (h * p * h.transpose())[(0, 0)] + r;
        let k = p * h.transpose() / s;
        let want_p = (SMatrix::<f64, 4, 4>::identity() - k * h)
            * p
            * (SMatrix::<f64, 4, 4>::identity() - k * h).transpose()
            + k * k.transpose() * r;
        let want_x = x + k * y;
        let mut b = Batch::default();
        b.push(Row::new(&[(0, 0.5), (2, -1.0)]), y, r);
        let res = update(&mut x, &mut p, &b, f64::INFINITY);
        assert!(matches!(res, UpdateResult::Applied { dof: 1, .. }));
        assert!((p - want_p).abs().max() < 1e-14);
        assert!((x - want_x).abs().max() < 1e-14);
        if let UpdateResult::Applied { nis, .. } = res {
            assert!((nis - y * y / s).abs() < 1e-14);
        }
    }

    #[test]
    fn gated_update_changes_nothing() {
        let mut p = SMatrix::<f64, 3, 3>::identity();
        let mut x = SVector::<f64, 3>::zeros();
        let mut b = Batch::default();
        b.push(Row::unit(0), 100.0, 1.0);
        let res = update(&mut x, &mut p, &b, 25.0);
        assert!(matches!(res, UpdateResult::Gated { .. }));
        assert_eq!(x, SVector::<f64, 3>::zeros());
        assert_eq!(p, SMatrix::<f64, 3, 3>::identity());
    }

    /// The textbook update the fast path must reproduce: dense H, K = P Hᵀ S⁻¹,
    /// x + K y and the Joseph form (I − K H) P (I − K H)ᵀ + K R Kᵀ, NIS = yᵀ S⁻¹ y.
    fn reference<const N: usize>(
        x: &SVector<f64, N>,
        p: &SMatrix<f64, N, N>,
        b: &Batch,
    ) -> (SVector<f64, N>, SMatrix<f64, N, N>, f64) {
        let m = b.m;
        let mut h = nalgebra::DMatrix::<f64>::zeros(m, N);
        for a in 0..m {
            let row = &b.rows[a];
            for k in 0..row.len() {
                let (i, v) = row.entry(k);
                h[(a, i)] += v;
            }
        }
        let pd = nalgebra::DMatrix::<f64>::from_column_slice(N, N, p.as_slice());
        let r = nalgebra::DMatrix::<f64>::from_fn(m, m, |i, j| if i == j { b.r[i] } else { 0.0 });
        let y = nalgebra::DVector::<f64>::from_fn(m, |i, _| b.y[i]);
        let s = &h * &pd * h.transpose() + &r;
        let si = s.clone().try_inverse().unwrap();
        let k = &pd * h.transpose() * &si;
        let ikh = nalgebra::DMatrix::<f64>::identity(N, N) - &k * &h;
        let pn = &ikh * &pd * ikh.transpose() + &k * &r * k.transpose();
        let xn = nalgebra::DVector::<f64>::from_column_slice(x.as_slice()) + &k * &y;
        let nis = (y.transpose() * &si * &y)[(0, 0)];
        (
            SVector::<f64, N>::from_column_slice(xn.as_slice()),
            SMatrix::<f64, N, N>::from_column_slice(pn.as_slice()),
            nis,
        )
    }

    const NT: usize = crate::nav::tight::N;

    /// A random symmetric positive definite covariance with correlated states.
    fn spd(seed: &[f64]) -> SMatrix<f64, NT, NT> {
        let a = SMatrix::<f64, NT, NT>::from_fn(|i, j| {
            seed[(i * 7 + j * 3) % seed.len()] * (1.0 + ((i + j) % 5) as f64)
        });
        a * a.transpose() / NT as f64 + SMatrix::<f64, NT, NT>::identity() * 0.05
    }

    /// Rows of the shapes the filters use: a selected state, state + bias, a slant range, a
    /// slant range to a buoy with states (by time of flight: all nine entries).
    fn row_of(kind: u8, i: usize, v: &[f64; 4]) -> Row {
        match kind % 4 {
            0 => Row::unit(i % NT),
            1 => Row::new(&[(i % 12, 1.0), (12 + i % 9, 1.0)]),
            2 => Row::new(&[(0, v[0]), (1, v[1]), (2, v[2]), (18, v[3])]),
            _ => Row::new(&[
                (0, v[0]),
                (1, v[1]),
                (2, v[2]),
                (18, v[3]),
                (23, -v[0]),
                (24, -v[1]),
                (25, 1.0),
                (21, 0.1 * v[0]),
                (22, 0.1 * v[1]),
            ]),
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        #[test]
        fn fast_update_matches_the_textbook_joseph_form(
            seed in proptest::collection::vec(-1.0f64..1.0, 11..40),
            xs in proptest::collection::vec(-10.0f64..10.0, NT),
            comps in proptest::collection::vec((0u8..4, 0usize..NT, -2.0f64..2.0, 1e-4f64..1.0), 1..4),
            v in proptest::array::uniform4(-1.0f64..1.0),
        ) {
            let p0 = spd(&seed);
            let x0 = SVector::<f64, NT>::from_column_slice(&xs);
            let mut b = Batch::default();
            let mut used = Vec::new();
            for &(kind, i, y, r) in &comps {
                let row = row_of(kind, i, &v);
                // linearly dependent rows would make the reference's S singular only with
                // r → 0; keep distinct rows so the comparison is well conditioned
                if used.contains(&row) {
                    continue;
                }
                used.push(row);
                b.push(row, y, r);
            }
            let (xr, pr, nr) = reference(&x0, &p0, &b);
            let mut x = x0;
            let mut p = p0;
            let res = update(&mut x, &mut p, &b, f64::INFINITY);
            let UpdateResult::Applied { nis, dof } = res else {
                return Err(proptest::test_runner::TestCaseError::fail(format!("{res:?}")));
            };
            proptest::prop_assert_eq!(dof, b.m);
            let scale = p0.abs().max();
            proptest::prop_assert!((p - pr).abs().max() <= 1e-11 * scale, "P {}", (p - pr).abs().max());
            proptest::prop_assert!((x - xr).abs().max() <= 1e-10 * (1.0 + xr.abs().max()));
            proptest::prop_assert!((nis - nr).abs() <= 1e-10 * (1.0 + nr));
            // exactly symmetric, positive definite
            proptest::prop_assert_eq!(p, p.transpose());
            proptest::prop_assert!(p.cholesky().is_some());
            // the portable path gives the same bits as the dispatched one
            let (mut x2, mut p2) = (x0, p0);
            let r2 = match b.m {
                1 => update_m_body::<NT, 1, false>(&mut x2, &mut p2, &b, f64::INFINITY),
                2 => update_m_body::<NT, 2, false>(&mut x2, &mut p2, &b, f64::INFINITY),
                _ => update_m_body::<NT, 3, false>(&mut x2, &mut p2, &b, f64::INFINITY),
            };
            proptest::prop_assert_eq!(r2, res);
            proptest::prop_assert_eq!(p2, p);
            proptest::prop_assert_eq!(x2, x);
            // the upper-triangle update, from a P whose strict lower triangle outside the
            // navigation block is NaN (so reading it would show): the same elements kept,
            // state and result bit for bit, the rest untouched; mirrored it is the full
            // update's P
            let mut p4 = p0;
            for c in 0..NT {
                for r in rows_kept::<NT>(c)..NT {
                    p4[(r, c)] = f64::NAN;
                }
            }
            let mut x4 = x0;
            let r4 = update_upper(&mut x4, &mut p4, &b, f64::INFINITY);
            proptest::prop_assert_eq!(r4, res);
            proptest::prop_assert_eq!(x4, x);
            for c in 0..NT {
                for r in 0..NT {
                    if r < rows_kept::<NT>(c) {
                        proptest::prop_assert_eq!(p4[(r, c)].to_bits(), p[(r, c)].to_bits());
                    } else {
                        proptest::prop_assert!(p4[(r, c)].is_nan());
                    }
                    proptest::prop_assert_eq!(upper(&p4, r, c).to_bits(), p[(r, c)].to_bits());
                }
            }
            // its portable path gives the same bits as the dispatched one
            let mut p5 = p4;
            let (mut x5, mut p6) = (x0, p0);
            let r5 = match b.m {
                1 => update_m_body::<NT, 1, true>(&mut x5, &mut p6, &b, f64::INFINITY),
                2 => update_m_body::<NT, 2, true>(&mut x5, &mut p6, &b, f64::INFINITY),
                _ => update_m_body::<NT, 3, true>(&mut x5, &mut p6, &b, f64::INFINITY),
            };
            proptest::prop_assert_eq!(r5, res);
            proptest::prop_assert_eq!(x5, x);
            mirror_lower(&mut p5);
            mirror_lower(&mut p6);
            proptest::prop_assert_eq!(p5, p);
            proptest::prop_assert_eq!(p6, p);
            // a batch equals its components fused one after the other (diagonal R)
            let (mut x3, mut p3) = (x0, p0);
            let mut nis3 = 0.0;
            for a in 0..b.m {
                let mut one = Batch::default();
                // the innovation of a later component sees the earlier corrections
                let y = b.y[a] - b.rows[a].dot(&(x3 - x0));
                one.push(b.rows[a], y, b.r[a]);
                if let UpdateResult::Applied { nis, .. } = update(&mut x3, &mut p3, &one, f64::INFINITY) {
                    nis3 += nis;
                }
            }
            proptest::prop_assert!((p3 - p).abs().max() <= 1e-10 * scale);
            proptest::prop_assert!((x3 - x).abs().max() <= 1e-9 * (1.0 + x.abs().max()));
            proptest::prop_assert!((nis3 - nis).abs() <= 1e-9 * (1.0 + nis));
        }
    }

    /// The start of [`live_matches`] and [`select_matches`]: x̂ from `xs` and P from
    /// `spd(seed)` with the states `L..` off (zero rows and columns, the floor variance on
    /// the diagonal, zero state) and the stale lower triangle NaN.
    fn live_start<const L: usize>(
        seed: &[f64],
        xs: &[f64],
    ) -> (SVector<f64, NT>, SMatrix<f64, NT, NT>) {
        let mut p0 = spd(seed);
        let mut x0 = SVector::<f64, NT>::from_column_slice(xs);
        for i in L..NT {
            for j in 0..NT {
                p0[(i, j)] = 0.0;
                p0[(j, i)] = 0.0;
            }
            p0[(i, i)] = 1e-14;
            x0[i] = 0.0;
        }
        for c in 0..NT {
            for r in rows_kept::<NT>(c)..NT {
                p0[(r, c)] = f64::NAN;
            }
        }
        (x0, p0)
    }

    /// The same state and kept elements of P (`rows_kept`) bit for bit, the rest NaN in both.
    fn same_kept_bits(
        x1: &SVector<f64, NT>,
        p1: &SMatrix<f64, NT, NT>,
        x: &SVector<f64, NT>,
        p: &SMatrix<f64, NT, NT>,
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        for i in 0..NT {
            proptest::prop_assert_eq!(x1[i].to_bits(), x[i].to_bits(), "x {}", i);
        }
        for c in 0..NT {
            for r in 0..NT {
                if r < rows_kept::<NT>(c) {
                    proptest::prop_assert_eq!(
                        p1[(r, c)].to_bits(),
                        p[(r, c)].to_bits(),
                        "({}, {})",
                        r,
                        c
                    );
                } else {
                    proptest::prop_assert!(p1[(r, c)].is_nan() && p[(r, c)].is_nan());
                }
            }
        }
        Ok(())
    }

    /// [`update_upper_live`] for a live bound `L` against [`update_upper`], from a P whose
    /// states `L..` are off (zero rows and columns, the floor variance on the diagonal) and
    /// whose stale lower triangle is NaN: the same result, state and kept elements bit for
    /// bit, the rest NaN in both. Rows on a state beyond `L` (the `i % NT` of `row_of`)
    /// take the fallback.
    fn live_matches<const L: usize, const W: usize>(
        seed: &[f64],
        xs: &[f64],
        comps: &[(u8, usize, f64, f64)],
        v: &[f64; 4],
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        let (x0, p0) = live_start::<L>(seed, xs);
        let mut b = Batch::default();
        for &(kind, i, y, r) in comps {
            b.push(row_of(kind, i, v), y, r);
        }
        let (mut x1, mut p1) = (x0, p0);
        let r1 = update_upper(&mut x1, &mut p1, &b, 30.0);
        let (mut x2, mut p2) = (x0, p0);
        let r2 = update_upper_live::<NT, L, W>(&mut x2, &mut p2, &b, 30.0);
        proptest::prop_assert_eq!(r1, r2);
        same_kept_bits(&x1, &p1, &x2, &p2)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        #[test]
        fn the_live_update_is_the_full_one_bit_for_bit(
            seed in proptest::collection::vec(-1.0f64..1.0, 11..40),
            xs in proptest::collection::vec(-10.0f64..10.0, NT),
            comps in proptest::collection::vec((0u8..4, 0usize..NT, -2.0f64..2.0, 1e-4f64..1.0), 1..4),
            v in proptest::array::uniform4(-1.0f64..1.0),
        ) {
            live_matches::<32, 32>(&seed, &xs, &comps, &v)?;
            live_matches::<33, 36>(&seed, &xs, &comps, &v)?;
            live_matches::<NT, 40>(&seed, &xs, &comps, &v)?;
        }
    }

    /// [`update_upper_select`] for the row pattern (`M`, `S`, `T`) against
    /// [`update_upper_live`] and against its own portable body, from the P of
    /// [`live_matches`] (states `L..` off, the stale lower triangle NaN): the same result,
    /// state and kept elements bit for bit. `comps` gives each component's innovation,
    /// variance and row values; `bend` (when set) moves one index of the batch off the
    /// pattern, which must then take the run-time form (the pattern is checked).
    fn select_matches<
        const L: usize,
        const W: usize,
        const M: usize,
        const S: usize,
        const T: usize,
    >(
        seed: &[f64],
        xs: &[f64],
        comps: &[(f64, f64, f64, f64); 3],
        bend: Option<usize>,
        gate: f64,
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        let (x0, p0) = live_start::<L>(seed, xs);
        let mut b = Batch::default();
        for (a, &(y, r, v0, v1)) in comps.iter().enumerate().take(M) {
            let row = if T == NONE {
                Row::new(&[(S + a, v0)])
            } else {
                Row::new(&[(S + a, v0), (T + a, v1)])
            };
            b.push(row, y, r);
        }
        if let Some(k) = bend {
            // another state for the first entry of one component: not the pattern
            let a = k % M;
            let i = usize::from(b.rows[a].idx[0]);
            b.rows[a] = Row::new(&[((i + 1 + k / M) % L, 1.0)]);
            proptest::prop_assert!(!rows_are::<M, S, T>(&b));
        } else {
            proptest::prop_assert!(rows_are::<M, S, T>(&b));
        }
        let (mut x1, mut p1) = (x0, p0);
        let r1 = update_upper_live::<NT, L, W>(&mut x1, &mut p1, &b, gate);
        let (mut x2, mut p2) = (x0, p0);
        let r2 = update_upper_select::<NT, L, W, M, S, T>(&mut x2, &mut p2, &b, gate);
        proptest::prop_assert_eq!(r1, r2);
        let mut others = vec![(x2, p2)];
        if bend.is_none() {
            // the portable copy of the pattern's update (the dispatched one is AVX2 where
            // the CPU has it)
            let (mut x3, mut p3) = (x0, p0);
            let r3 = update_upper_body::<NT, L, W, M, S, T>(&mut x3, &mut p3, &b, gate);
            proptest::prop_assert_eq!(r1, r3);
            others.push((x3, p3));
        }
        for (x, p) in &others {
            same_kept_bits(&x1, &p1, x, p)?;
        }
        Ok(())
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// The default mode's selecting rows (`tight::fuse_live`: u + b_u at 6 and 12,
        /// Θ + b_Θ at 3 and 15, ω + b_g at 9 and 29, the DVL's u, v, w, depth z) and two
        /// patterns of no filter's, each for the three live bounds, with and without the
        /// gate (a gated batch leaves x and P), and bent off the pattern.
        #[test]
        fn the_select_update_is_the_live_one_bit_for_bit(
            seed in proptest::collection::vec(-1.0f64..1.0, 11..40),
            xs in proptest::collection::vec(-10.0f64..10.0, NT),
            comps in proptest::array::uniform3((-2.0f64..2.0, 1e-4f64..1.0, -2.0f64..2.0, -2.0f64..2.0)),
            bend in proptest::option::of(0usize..12),
            gated in proptest::bool::ANY,
        ) {
            let gate = if gated { 0.5 } else { f64::INFINITY };
            fn all<const L: usize, const W: usize>(
                seed: &[f64],
                xs: &[f64],
                comps: &[(f64, f64, f64, f64); 3],
                bend: Option<usize>,
                gate: f64,
            ) -> Result<(), proptest::test_runner::TestCaseError> {
                select_matches::<L, W, 3, 6, 12>(seed, xs, comps, bend, gate)?;
                select_matches::<L, W, 3, 3, 15>(seed, xs, comps, bend, gate)?;
                select_matches::<L, W, 3, 9, 29>(seed, xs, comps, bend, gate)?;
                select_matches::<L, W, 3, 6, NONE>(seed, xs, comps, bend, gate)?;
                select_matches::<L, W, 1, 2, NONE>(seed, xs, comps, bend, gate)?;
                select_matches::<L, W, 2, 18, 0>(seed, xs, comps, bend, gate)?;
                select_matches::<L, W, 2, 23, 26>(seed, xs, comps, bend, gate)
            }
            all::<32, 32>(&seed, &xs, &comps, bend, gate)?;
            all::<33, 36>(&seed, &xs, &comps, bend, gate)?;
            all::<NT, 40>(&seed, &xs, &comps, bend, gate)?;
        }
    }

    #[test]
    fn an_update_that_would_leave_a_non_positive_variance_is_refused() {
        // P = [[1, 1], [1, 1]] (singular) measured exactly on state 0: state 1's variance
        // would become 0 and is refused; nothing moves
        let mut p = SMatrix::<f64, 2, 2>::from_element(1.0);
        let mut x = SVector::<f64, 2>::zeros();
        let mut b = Batch::default();
        b.push(Row::unit(0), 1.0, 0.0);
        let res = update(&mut x, &mut p, &b, f64::INFINITY);
        assert_eq!(res, UpdateResult::Refused);
        assert_eq!(p, SMatrix::<f64, 2, 2>::from_element(1.0));
        assert_eq!(x, SVector::<f64, 2>::zeros());
    }

    /// The pivot test keeps exactly the positive finite pivots: with C = 0 the one pivot
    /// is R, refused at +∞, NaN, ±0 and below, kept from the smallest positive subnormal
    /// to the largest finite value (the gate open).
    #[test]
    fn the_pivot_must_be_positive_and_finite() {
        for (r, kept) in [
            (f64::INFINITY, false),
            (f64::NAN, false),
            (0.0, false),
            (-0.0, false),
            (-1.0, false),
            (f64::NEG_INFINITY, false),
            (f64::from_bits(1), true),
            (f64::MIN_POSITIVE, true),
            (1.0, true),
            (f64::MAX, true),
        ] {
            let mut b = Batch::default();
            b.push(Row::unit(0), 0.0, r);
            let w = [[0.0f64; 4]; 1];
            let res = factor::<1, 4, NONE, NONE>(&w, &b, f64::INFINITY);
            assert_eq!(res.is_ok(), kept, "R = {r:e}");
            if !kept {
                assert!(matches!(res, Err(UpdateResult::Refused)), "R = {r:e}");
            }
        }
    }

    #[test]
    fn a_row_beyond_the_state_is_refused_by_both_updates() {
        // indices are stored as bytes: 300 is kept as 255, beyond every state
        for i in [NT, 255, 300, usize::MAX] {
            let mut b = Batch::default();
            b.push(Row::unit(0), 0.1, 1.0);
            b.push(Row::new(&[(1, 1.0), (i, 1.0)]), 0.1, 1.0);
            let p0 = SMatrix::<f64, NT, NT>::identity();
            let (mut x, mut p) = (SVector::<f64, NT>::zeros(), p0);
            assert_eq!(
                update(&mut x, &mut p, &b, f64::INFINITY),
                UpdateResult::Refused
            );
            assert_eq!(
                update_upper(&mut x, &mut p, &b, f64::INFINITY),
                UpdateResult::Refused
            );
            assert_eq!((x, p), (SVector::zeros(), p0));
        }
        let r = Row::new(&[(3, 2.0), (300, 1.0)]);
        assert_eq!((r.len(), r.entry(0), r.entry(1)), (2, (3, 2.0), (255, 1.0)));
        assert!(Row::default().is_empty());
        // the bound check's largest index, whatever the entries' order
        assert_eq!(r.hi, 255);
        assert_eq!(Row::new(&[(7, 1.0), (3, 1.0), (20, 1.0), (5, 1.0)]).hi, 20);
        assert_eq!(Row::unit(0).hi, 0);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        /// The root-free factor (L = L̃ D^½, the pivots through divisions, the roots beside)
        /// against nalgebra's Cholesky of the same S, and z = L⁻¹ y, NIS = yᵀ S⁻¹ y against
        /// its solve: equal to rounding. S = A Aᵀ + 0.5 I + R with |A_ij| ≤ 1 has its
        /// eigenvalues in [0.5, 10.5] (‖A‖₂ ≤ ‖A‖_F ≤ 3, R ≤ I): well conditioned, so each entry
        /// agrees to a few ulps of the largest (1e-13 relative).
        #[test]
        fn root_free_factor_matches_the_cholesky_factor(
            a in proptest::array::uniform9(-1.0f64..1.0),
            r in proptest::array::uniform3(1e-3f64..1.0),
            y in proptest::array::uniform3(-3.0f64..3.0),
        ) {
            let am = Matrix3::from_row_slice(&a);
            let p = am * am.transpose() + Matrix3::identity() * 0.5;
            let mut b = Batch::default();
            for i in 0..3 {
                b.push(Row::unit(i), y[i], r[i]);
            }
            // C = P Hᵀ = P for H = I
            let w: [[f64; 3]; 3] = std::array::from_fn(|c| std::array::from_fn(|i| p[(i, c)]));
            let Ok((l, inv_diag, z, nis)) = factor::<3, 3, NONE, NONE>(&w, &b, f64::INFINITY) else {
                return Err(proptest::test_runner::TestCaseError::fail("refused"));
            };
            let s = p + Matrix3::from_diagonal(&Vector3::new(r[0], r[1], r[2]));
            let chol = s.cholesky().unwrap();
            let lr = chol.l();
            let scale = lr.abs().max();
            for i in 0..3 {
                proptest::prop_assert!((1.0 / inv_diag[i] - lr[(i, i)]).abs() <= 1e-13 * scale);
                for k in 0..i {
                    proptest::prop_assert!((l[i][k] - lr[(i, k)]).abs() <= 1e-13 * scale);
                }
            }
            let yv = Vector3::new(y[0], y[1], y[2]);
            let zr = lr.solve_lower_triangular(&yv).unwrap();
            let nr = yv.dot(&chol.solve(&yv));
            for i in 0..3 {
                proptest::prop_assert!((z[i] - zr[i]).abs() <= 1e-12 * (1.0 + zr.abs().max()));
            }
            proptest::prop_assert!((nis - nr).abs() <= 1e-12 * (1.0 + nr));
        }
    }

    #[test]
    fn copy_nav_block_is_the_leading_block() {
        fn check<const N: usize>() {
            let p = SMatrix::<f64, N, N>::from_fn(|i, j| (i * 100 + j) as f64 + 0.5);
            let want: SMatrix<f64, NAV, NAV> = p.fixed_view::<NAV, NAV>(0, 0).into_owned();
            let mut got = SMatrix::<f64, NAV, NAV>::from_element(f64::NAN);
            copy_nav_block(&p, &mut got);
            assert_eq!(got, want);
            let mut body = SMatrix::<f64, NAV, NAV>::from_element(f64::NAN);
            copy_nav_block_body(&p, &mut body);
            assert_eq!(body, want);
        }
        check::<12>();
        check::<NT>();
        check::<37>();
    }

    #[test]
    fn vector_nis_by_hand() {
        // P = I, R = I, y = [1, 2]: S = 2I, NIS = (1 + 4)/2
        let p = SMatrix::<f64, 3, 3>::identity();
        let mut b = Batch::default();
        b.push(Row::unit(0), 1.0, 1.0);
        b.push(Row::unit(1), 2.0, 1.0);
        assert!((nis(&p, &b).unwrap() - 2.5).abs() < 1e-14);
    }
}
