//! Thruster allocation T(code) (eqs. 8–10, Table 4) and the static characteristic F(code)
//! (eq. 11, a degree-5 polynomial that is nearly even and never negative) made a force:
//! signed, zero at code 0, one scale for the whole curve.

use nalgebra::{Matrix6, Vector3, Vector6};

use super::params::VehicleParams;

/// Largest magnitude of a thruster code (eq. 9: code ∈ [−128, 128]).
pub const CODE_MAX: f64 = 128.0;

pub use super::params::polynomial;

/// The shape of F(code) the model uses (eq. 11 made signed): sign(c)·(F(|c|) − F(0)) with the
/// code clamped to [−128, 128] and NaN treated as 0. Unscaled (the paper's numbers);
/// multiply by [`Thrusters::scale`] for newtons.
#[inline]
pub fn signed_shape(a: &[f64; 6], code: f64) -> f64 {
    if code.is_nan() {
        return 0.0;
    }
    let c = code.clamp(-CODE_MAX, CODE_MAX);
    let v = polynomial(a, c.abs()) - a[0];
    if c > 0.0 {
        v
    } else if c < 0.0 {
        -v
    } else {
        0.0
    }
}

/// Thruster geometry and force curve, precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct Thrusters {
    /// Column i is t_i of eq. (8) for a unit force (1 N) of thruster i: [f̂_i; r_i × f̂_i].
    pub unit: Matrix6<f64>,
    /// Newtons per unit of the signed eq. (11) shape, chosen so full forward thrust (aft
    /// thrusters 1–4 at +128) balances the eq. (20) axial drag at the top speed.
    pub scale: f64,
    /// Force of one thruster at code ±128, N.
    pub max_force: f64,
    poly: [f64; 6],
    /// The inverse curve, tabulated for [`Thrusters::code_for_force`].
    table: ShapeTable,
}

/// Bins of equal shape width in [`ShapeTable::first`].
const BINS: usize = 512;

/// The unscaled shape F(code) − F(0) tabulated for inverting it without a search or an
/// iteration: its value at the integer codes 0..=128; per unit interval [k, k + 1] of width
/// w = value[k + 1] − value[k] the reciprocal 1/w and the inverse curve's end slopes in
/// interval units, w/F′(k) and w/F′(k + 1); per bin of equal shape width the interval that
/// contains the bin's start (fixed arrays: no allocation, cheap to clone).
#[derive(Debug, Clone, PartialEq)]
struct ShapeTable {
    /// Shape at codes 0..=128.
    value: [f64; 129],
    /// Per interval: 1/w, w/F′(k), w/F′(k + 1) (zeros for an empty interval).
    interval: [[f64; 3]; 128],
    /// Largest k ≤ 127 with value[k] ≤ b·value[128]/BINS, per bin b.
    first: [u8; BINS],
    /// BINS / value[128]: shape → bin index.
    per_bin: f64,
}

impl ShapeTable {
    fn new(a: &[f64; 6]) -> Self {
        let value: [f64; 129] = std::array::from_fn(|c| signed_shape(a, c as f64));
        let slope: [f64; 129] = std::array::from_fn(|c| derivative(a, c as f64));
        let end = |w: f64, d: f64| if d > 0.0 { w / d } else { 0.0 };
        let interval = std::array::from_fn(|k| {
            let w = value[k + 1] - value[k];
            if w > 0.0 {
                [1.0 / w, end(w, slope[k]), end(w, slope[k + 1])]
            } else {
                [0.0; 3]
            }
        });
        let bin = value[128] / BINS as f64;
        let first = std::array::from_fn(|b| {
            let start = b as f64 * bin;
            value[..128]
                .partition_point(|&v| v <= start)
                .saturating_sub(1) as u8
        });
        Self {
            value,
            interval,
            first,
            per_bin: if value[128] > 0.0 {
                BINS as f64 / value[128]
            } else {
                0.0
            },
        }
    }
}

impl Thrusters {
    /// Builds the allocation matrix and the thrust scale from the parameters.
    pub fn new(p: &VehicleParams, axial_drag_at_top_speed: f64) -> Self {
        let a = p.thruster_angle_deg.to_radians();
        let (s, c) = a.sin_cos();
        // eq. (10): force directions of thrusters 1–6 for F = 1.
        let dirs = [
            Vector3::new(c, 0.0, s),
            Vector3::new(c, s, 0.0),
            Vector3::new(c, 0.0, -s),
            Vector3::new(c, -s, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, -1.0),
        ];
        let mut unit = Matrix6::zeros();
        for (i, f) in dirs.iter().enumerate() {
            let r = Vector3::from(p.thruster_positions[i]);
            let m = r.cross(f); // eq. (8): t_i = [f_i; r_i × f_i]
            unit.set_column(i, &Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z));
        }
        let shape_max = polynomial(&p.thrust_polynomial, CODE_MAX) - p.thrust_polynomial[0];
        // Surge force of the four aft thrusters at +128 per unit scale.
        let surge_per_scale: f64 = (0..4).map(|i| unit[(0, i)]).sum::<f64>() * shape_max;
        let scale = axial_drag_at_top_speed / surge_per_scale;
        let table = ShapeTable::new(&p.thrust_polynomial);
        Self {
            unit,
            scale,
            max_force: scale * shape_max,
            poly: p.thrust_polynomial,
            table,
        }
    }

    /// Force of one thruster at `code`, N (signed, clamped, zero at 0 and for NaN).
    #[inline]
    pub fn force(&self, code: f64) -> f64 {
        self.scale * signed_shape(&self.poly, code)
    }

    /// The bits of what [`Thrusters::force`] and [`Thrusters::forces`] read: the scale and
    /// the eq. (11) polynomial. Curves with equal keys give the same forces for the same
    /// codes (a cache of forces checks it).
    #[inline]
    pub fn curve_key(&self) -> [u64; 7] {
        let p = &self.poly;
        [self.scale, p[0], p[1], p[2], p[3], p[4], p[5]].map(f64::to_bits)
    }

    /// τ = T(code)·u with full load u = 1, eqs. (4), (9): [`Thrusters::unit_times`] of
    /// [`Thrusters::forces`].
    #[inline]
    pub fn tau(&self, codes: &[f64; 6]) -> Vector6<f64> {
        self.unit_times(&self.forces(codes))
    }

    /// [`Thrusters::force`] of each of the six codes. Through an AVX copy where the CPU has
    /// AVX (run-time check; the six Horner passes side by side in two registers, the sign
    /// and NaN branches as masks): the same operations per code, the same bits (tested).
    #[inline]
    #[allow(
        unsafe_code,
        reason = "the AVX copy of the thrust curve, called after a run-time CPU check"
    )]
    pub fn forces(&self, codes: &[f64; 6]) -> [f64; 6] {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::available() {
            // SAFETY: the CPU supports AVX (checked at run time just above).
            return unsafe { avx::forces(self, codes) };
        }
        std::array::from_fn(|i| self.force(codes[i]))
    }

    /// T·f for the six thruster forces f (N): eq. (4)'s τ with full load. nalgebra's
    /// `unit * f` (column by column, τ = Σ_j t_j f_j in the order j = 1…6); through an AVX
    /// copy of the same sums where the CPU has AVX (run-time check), the same bits (tested).
    #[inline]
    #[allow(
        unsafe_code,
        reason = "the AVX copy of the allocation product, called after a run-time CPU check"
    )]
    pub fn unit_times(&self, f: &[f64; 6]) -> Vector6<f64> {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::available() {
            // SAFETY: the CPU supports AVX (checked at run time just above).
            return Vector6::from(unsafe { avx::unit_times(&self.unit, f) });
        }
        self.unit * Vector6::from(*f)
    }

    /// The code in [−128, 128] whose force is `force` N (saturating): the inverse of
    /// [`Thrusters::force`] on the monotone curve, for controllers. Not iterative: the unit
    /// code interval that holds the force comes from a bin of equal shape width (at most a few
    /// steps forward from the bin's first interval), a cubic Hermite interpolant of the inverse
    /// curve over it (end values k, k + 1 and end slopes 1/F′) gives the code to ≈ 6·10⁻⁴, and
    /// one Halley step on eq. (11) (cubic convergence) takes it to ≈ 10⁻¹².
    ///
    /// A force with no code — non-finite or zero — and a curve with no thrust scale (not > 0,
    /// NaN included: a NaN scale makes every force NaN, so no code is known to give any
    /// force) give 0, as in the batch copies ([`Thrusters::codes_for_forces`]).
    #[inline]
    pub fn code_for_force(&self, force: f64) -> f64 {
        // `scale > 0` negated, not `scale <= 0`: a NaN scale fails both comparisons, and
        // `<=` let it through to a NaN target that `min` replaced by the table's end (±128)
        let scaled = self.scale > 0.0;
        if !force.is_finite() || force == 0.0 || !scaled {
            return 0.0;
        }
        let tb = &self.table;
        let t = &tb.value;
        let target = (force.abs() / self.scale).min(t[128]);
        // the interval [lo, lo + 1] with t[lo] ≤ target ≤ t[lo + 1]
        let mut lo = tb.first[bin_of(target * tb.per_bin)] as usize;
        while lo < 127 && t[lo + 1] < target {
            lo += 1;
        }
        let hi = lo + 1;
        // cubic Hermite of the inverse: u ∈ [0, 1] across the interval, end slopes w/F′
        let [inv_w, m0, m1] = tb.interval[lo];
        let u = ((target - t[lo]) * inv_w).clamp(0.0, 1.0);
        let (u2, u3) = (u * u, u * u * u);
        let c = lo as f64 + (u3 - 2.0 * u2 + u) * m0 + (3.0 * u2 - 2.0 * u3) + (u3 - u2) * m1;
        // one Halley step: c − 2 f f′ / (2 f′² − f f″)
        let (f, d1, d2) = shape_and_derivatives(&self.poly, c);
        let f = f - target;
        let den = 2.0 * d1 * d1 - f * d2;
        let c = if den > 0.0 && d1 > 0.0 {
            (c - 2.0 * f * d1 / den).clamp(lo as f64, hi as f64)
        } else {
            c
        };
        c.copysign(force)
    }

    /// [`Thrusters::code_for_force`] of every force at once, the same numbers to the bit: the
    /// same operations per force, done stage by stage across the forces (bins and intervals,
    /// then the Hermite guesses, then the Halley steps). Each inversion is one long chain of
    /// dependent operations (two divisions, a Horner pass); interleaving the independent
    /// chains lets the CPU overlap them instead of waiting on each in turn — the controller
    /// inverts six forces per update.
    ///
    /// Up to eight forces go through a copy written with AVX vectors (four lanes to a
    /// register) where the CPU has AVX (x86-64, detected at run time; the build targets
    /// baseline x86-64, whose compiler leaves these stages scalar): each lane takes the
    /// operations of [`Thrusters::code_for_force`] in its order, without fused
    /// multiply–adds, so the codes are the same bits (a test checks both copies against it).
    #[inline]
    #[allow(
        unsafe_code,
        reason = "the AVX copy of the batch inversion, called after a run-time CPU check"
    )]
    pub fn codes_for_forces<const N: usize>(&self, forces: &[f64; N]) -> [f64; N] {
        #[cfg(target_arch = "x86_64")]
        if N <= avx::LANES && crate::simd::available() {
            // SAFETY: the CPU supports AVX (checked at run time just above).
            return unsafe { avx::codes_for_forces(self, forces) };
        }
        self.codes_for_forces_portable(forces)
    }

    /// [`Thrusters::codes_for_forces`] in plain scalar code, for any CPU and any N.
    // lanes index several arrays at once
    #[allow(clippy::needless_range_loop)]
    fn codes_for_forces_portable<const N: usize>(&self, forces: &[f64; N]) -> [f64; N] {
        let tb = &self.table;
        let t = &tb.value;
        let mut target = [0.0; N];
        let mut lo = [0usize; N];
        let mut code = [0.0; N];
        // a force with no code (non-finite, zero, or no thrust scale) is inverted as a zero
        // target and its code set to 0 at the end
        // finite and non-zero as two comparisons of |f| (NaN fails both)
        let live = forces.map(|f| 0.0 < f.abs() && f.abs() < f64::INFINITY && self.scale > 0.0);
        for i in 0..N {
            if live[i] {
                target[i] = (forces[i].abs() / self.scale).min(t[128]);
            }
        }
        for i in 0..N {
            let mut k = tb.first[bin_of(target[i] * tb.per_bin)] as usize;
            while k < 127 && t[k + 1] < target[i] {
                k += 1;
            }
            lo[i] = k;
        }
        for i in 0..N {
            let [inv_w, m0, m1] = tb.interval[lo[i]];
            let u = ((target[i] - t[lo[i]]) * inv_w).clamp(0.0, 1.0);
            let (u2, u3) = (u * u, u * u * u);
            code[i] =
                lo[i] as f64 + (u3 - 2.0 * u2 + u) * m0 + (3.0 * u2 - 2.0 * u3) + (u3 - u2) * m1;
        }
        // one Halley step per lane, Horner passes side by side (shape_and_derivatives' order)
        let (mut p, mut d1, mut d2) = ([self.poly[5]; N], [0.0; N], [0.0; N]);
        for k in (0..5).rev() {
            for i in 0..N {
                d2[i] = d2[i] * code[i] + 2.0 * d1[i];
                d1[i] = d1[i] * code[i] + p[i];
                p[i] = p[i] * code[i] + self.poly[k];
            }
        }
        for i in 0..N {
            let c = code[i];
            let f = (p[i] - self.poly[0]) - target[i];
            let den = 2.0 * d1[i] * d1[i] - f * d2[i];
            // computed for every lane, kept where the step is defined
            let step = (c - 2.0 * f * d1[i] / den).clamp(lo[i] as f64, (lo[i] + 1) as f64);
            let c = if den > 0.0 && d1[i] > 0.0 { step } else { c };
            code[i] = if live[i] { c.copysign(forces[i]) } else { 0.0 };
        }
        code
    }
}

/// The bin of a shape value scaled to bins (`value · per_bin`, in [0, BINS] for the targets,
/// which are clamped to the table's end): its integer part, at most `BINS − 1`. Through `i32`
/// (one truncating conversion, where `as usize` from f64 takes a longer saturating sequence),
/// the same index for every value in that range.
#[inline(always)]
fn bin_of(scaled: f64) -> usize {
    (scaled as i32).clamp(0, BINS as i32 - 1) as usize
}

/// The batch inversion with AVX vectors: see [`Thrusters::codes_for_forces`].
#[cfg(target_arch = "x86_64")]
#[allow(
    unsafe_code,
    reason = "AVX intrinsics on the lanes' arrays, behind the caller's run-time CPU check"
)]
mod avx {
    use super::{bin_of, Thrusters, CODE_MAX};
    use nalgebra::Matrix6;
    use std::arch::x86_64::*;

    /// [`Thrusters::force`] of six codes: lanes 0–3 and 4–5 (two padding zeros) of two
    /// registers. Per lane the operations of `signed_shape` (the code clamped to
    /// [−128, 128] as `max_pd(−128, c)` then `min_pd(128, ·)`, which keep a NaN; Horner's
    /// rule from 0 as `polynomial` folds it, first product included; v = F(|c|) − F(0);
    /// v for c > 0, −v for c < 0, 0 otherwise, so a NaN code gives 0) and the scale's product.
    #[target_feature(enable = "avx")]
    pub(super) fn forces(th: &Thrusters, codes: &[f64; 6]) -> [f64; 6] {
        let c = load_padded(codes);
        let zero = _mm256_setzero_pd();
        let sign = _mm256_set1_pd(-0.0);
        let (lo, hi) = (_mm256_set1_pd(-CODE_MAX), _mm256_set1_pd(CODE_MAX));
        let scale = _mm256_set1_pd(th.scale);
        let mut out = [0.0; LANES];
        for (h, ch) in c.into_iter().enumerate() {
            let x = _mm256_min_pd(hi, _mm256_max_pd(lo, ch));
            let a = _mm256_andnot_pd(sign, x);
            let mut acc = zero;
            for k in (0..6).rev() {
                acc = _mm256_add_pd(_mm256_mul_pd(acc, a), _mm256_set1_pd(th.poly[k]));
            }
            let v = _mm256_sub_pd(acc, _mm256_set1_pd(th.poly[0]));
            let pos = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(x, zero), v);
            let neg = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(x, zero), _mm256_xor_pd(v, sign));
            let f = _mm256_mul_pd(scale, _mm256_or_pd(pos, neg));
            // SAFETY: stores four lanes inside `out` (8 values) at 0 or 4.
            unsafe { _mm256_storeu_pd(out.as_mut_ptr().add(4 * h), f) };
        }
        std::array::from_fn(|i| out[i])
    }

    /// `unit · f` as nalgebra computes it (y = t₁f₁, then y ← t_j f_j + y for j = 2…6, row
    /// by row), rows 0–3 in one register and rows 4–5 in a half one.
    #[target_feature(enable = "avx")]
    pub(super) fn unit_times(unit: &Matrix6<f64>, f: &[f64; 6]) -> [f64; 6] {
        let m = unit.as_slice();
        // SAFETY: column j of the column-major 6 × 6 is m[6j..6j + 6]; the loads read
        // m[6j..6j + 4] and m[6j + 4..6j + 6], inside the 36 values.
        let col = |j: usize| unsafe {
            (
                _mm256_loadu_pd(m.as_ptr().add(6 * j)),
                _mm_loadu_pd(m.as_ptr().add(6 * j + 4)),
            )
        };
        let (c0, d0) = col(0);
        let mut top = _mm256_mul_pd(c0, _mm256_set1_pd(f[0]));
        let mut low = _mm_mul_pd(d0, _mm_set1_pd(f[0]));
        for (j, fj) in f.iter().enumerate().skip(1) {
            let (c, d) = col(j);
            top = _mm256_add_pd(_mm256_mul_pd(c, _mm256_set1_pd(*fj)), top);
            low = _mm_add_pd(_mm_mul_pd(d, _mm_set1_pd(*fj)), low);
        }
        let mut out = [0.0; 6];
        // SAFETY: stores rows 0–3 and 4–5 inside `out` (6 values).
        unsafe {
            _mm256_storeu_pd(out.as_mut_ptr(), top);
            _mm_storeu_pd(out.as_mut_ptr().add(4), low);
        }
        out
    }

    /// The most forces one call inverts: two registers of four.
    pub(super) const LANES: usize = 8;

    /// Eight lanes as two AVX registers.
    type Pair = [__m256d; 2];

    /// `N` ≤ [`LANES`] values as two registers, the lanes after them zero. Six (the
    /// thrusters) are loaded from `v` itself — lanes 0–3 and 4–5, 6–7 zero — not from a
    /// padded copy just stored, whose second 32-byte load straddles the copy's last store and
    /// its zeros and so cannot be forwarded from them (a stall on every call: the thrust curve
    /// `forces` 0.99× the time of the simulation, 40 interleaved pairs each way); other
    /// counts through the padded copy.
    #[target_feature(enable = "avx")]
    #[inline]
    fn load_padded<const N: usize>(v: &[f64; N]) -> Pair {
        if N == 6 {
            // SAFETY: a four-lane load of values 0–3 and a two-lane load of 4–5: inside
            // `v`, which holds six values here.
            unsafe {
                [
                    _mm256_loadu_pd(v.as_ptr()),
                    _mm256_zextpd128_pd256(_mm_loadu_pd(v.as_ptr().add(4))),
                ]
            }
        } else {
            let mut c = [0.0; LANES];
            c[..N].copy_from_slice(v);
            load(&c)
        }
    }

    /// `lanes` loaded as two registers.
    #[target_feature(enable = "avx")]
    #[inline]
    fn load(lanes: &[f64; LANES]) -> Pair {
        // SAFETY: both four-lane loads read inside `lanes` (8 values); unaligned loads.
        unsafe {
            [
                _mm256_loadu_pd(lanes.as_ptr()),
                _mm256_loadu_pd(lanes.as_ptr().add(4)),
            ]
        }
    }

    /// [`Thrusters::code_for_force`] of every force (N ≤ [`LANES`]), stage by stage as
    /// `codes_for_forces_portable`: the live mask and targets (vectors), the interval
    /// search and the table rows (scalar, per force), the Hermite guess, the Horner pass and
    /// the Halley step (vectors). `f64::min` and `f64::clamp` become `min_pd`/`max_pd` with
    /// the operands ordered so that each returns what the comparison `clamp` makes would
    /// (`max_pd(lo, x)` is `lo > x ? lo : x`, which keeps x when x is NaN or a zero equal to
    /// lo), the branch on the step's denominator a blend; padding lanes hold zero forces,
    /// whose codes are dropped.
    ///
    /// # Safety
    /// The CPU must support AVX.
    #[target_feature(enable = "avx")]
    pub(super) unsafe fn codes_for_forces<const N: usize>(
        th: &Thrusters,
        forces: &[f64; N],
    ) -> [f64; N] {
        let mut codes = [0.0; N];
        // (a NaN scale is no scale, as in the portable copy)
        let scaled = th.scale > 0.0;
        if !scaled || N > LANES {
            // no thrust scale: every code is 0 (more lanes are never passed)
            return codes;
        }
        let tb = &th.table;
        let t = &tb.value;
        let f = load_padded(forces);
        let zero = _mm256_setzero_pd();
        let one = _mm256_set1_pd(1.0);
        let two = _mm256_set1_pd(2.0);
        let three = _mm256_set1_pd(3.0);
        let sign = _mm256_set1_pd(-0.0);
        // a force with no code (non-finite or zero) is inverted as a zero target and its code
        // set to 0 at the end: finite and non-zero as 0 < |f| < ∞ (NaN fails both)
        let (scale, top, inf) = (
            _mm256_set1_pd(th.scale),
            _mm256_set1_pd(t[128]),
            _mm256_set1_pd(f64::INFINITY),
        );
        let mut live = [zero; 2];
        let mut target = [0.0; LANES];
        for h in 0..2 {
            let a = _mm256_andnot_pd(sign, f[h]);
            live[h] = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(zero, a),
                _mm256_cmp_pd::<_CMP_LT_OQ>(a, inf),
            );
            // (|f| / scale).min(top): min_pd(q, top) is q < top ? q : top
            let q = _mm256_min_pd(_mm256_div_pd(a, scale), top);
            // SAFETY: stores four lanes inside `target` (8 values) at 0 or 4.
            unsafe { _mm256_storeu_pd(target.as_mut_ptr().add(4 * h), _mm256_and_pd(live[h], q)) };
        }
        // the interval [lo, lo + 1] with t[lo] ≤ target ≤ t[lo + 1], and its table row
        let (mut lo, mut t_lo) = ([0.0; LANES], [0.0; LANES]);
        let (mut inv_w, mut m0, mut m1) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for i in 0..N {
            let mut k = tb.first[bin_of(target[i] * tb.per_bin)] as usize;
            while k < 127 && t[k + 1] < target[i] {
                k += 1;
            }
            lo[i] = k as f64;
            t_lo[i] = t[k];
            [inv_w[i], m0[i], m1[i]] = tb.interval[k];
        }
        let (target, lo, t_lo) = (load(&target), load(&lo), load(&t_lo));
        let (inv_w, m0, m1) = (load(&inv_w), load(&m0), load(&m1));
        let mut out = [0.0; LANES];
        for h in 0..2 {
            // cubic Hermite of the inverse: u ∈ [0, 1] across the interval, end slopes w/F′
            let u = _mm256_mul_pd(_mm256_sub_pd(target[h], t_lo[h]), inv_w[h]);
            let u = _mm256_min_pd(one, _mm256_max_pd(zero, u));
            let u2 = _mm256_mul_pd(u, u);
            let u3 = _mm256_mul_pd(u2, u);
            // lo + (u3 − 2u2 + u)·m0 + (3u2 − 2u3) + (u3 − u2)·m1, left to right
            let a = _mm256_add_pd(_mm256_sub_pd(u3, _mm256_mul_pd(two, u2)), u);
            let b = _mm256_sub_pd(_mm256_mul_pd(three, u2), _mm256_mul_pd(two, u3));
            let c = _mm256_sub_pd(u3, u2);
            let code = _mm256_add_pd(
                _mm256_add_pd(_mm256_add_pd(lo[h], _mm256_mul_pd(a, m0[h])), b),
                _mm256_mul_pd(c, m1[h]),
            );
            // one Halley step: F − F(0) − target, F′ and F″ in one Horner pass
            let (mut p, mut d1, mut d2) = (_mm256_set1_pd(th.poly[5]), zero, zero);
            for k in (0..5).rev() {
                d2 = _mm256_add_pd(_mm256_mul_pd(d2, code), _mm256_mul_pd(two, d1));
                d1 = _mm256_add_pd(_mm256_mul_pd(d1, code), p);
                p = _mm256_add_pd(_mm256_mul_pd(p, code), _mm256_set1_pd(th.poly[k]));
            }
            let fv = _mm256_sub_pd(_mm256_sub_pd(p, _mm256_set1_pd(th.poly[0])), target[h]);
            let den = _mm256_sub_pd(
                _mm256_mul_pd(_mm256_mul_pd(two, d1), d1),
                _mm256_mul_pd(fv, d2),
            );
            let step = _mm256_sub_pd(
                code,
                _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(two, fv), d1), den),
            );
            // .clamp(lo, lo + 1)
            let step = _mm256_max_pd(lo[h], step);
            let step = _mm256_min_pd(_mm256_add_pd(lo[h], one), step);
            let defined = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GT_OQ>(den, zero),
                _mm256_cmp_pd::<_CMP_GT_OQ>(d1, zero),
            );
            let code = _mm256_blendv_pd(code, step, defined);
            // code.copysign(force), 0 where there is no code
            let signed = _mm256_or_pd(_mm256_andnot_pd(sign, code), _mm256_and_pd(sign, f[h]));
            // SAFETY: stores four lanes inside `out` (8 values) at 0 or 4.
            unsafe {
                _mm256_storeu_pd(out.as_mut_ptr().add(4 * h), _mm256_and_pd(live[h], signed))
            };
        }
        codes.copy_from_slice(&out[..N]);
        codes
    }
}

/// F(c) − F(0), dF/dc and d²F/dc² of eq. (11) in one Horner pass.
#[inline]
fn shape_and_derivatives(a: &[f64; 6], c: f64) -> (f64, f64, f64) {
    let (mut p, mut d1, mut d2) = (a[5], 0.0, 0.0);
    for k in (0..5).rev() {
        d2 = d2 * c + 2.0 * d1;
        d1 = d1 * c + p;
        p = p * c + a[k];
    }
    (p - a[0], d1, d2)
}

/// dF/dcode of eq. (11).
#[inline]
fn derivative(a: &[f64; 6], c: f64) -> f64 {
    (1..6).rev().fold(0.0, |acc, k| acc * c + k as f64 * a[k])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::damping::DampingCoefficients;

    fn thrusters() -> Thrusters {
        let p = VehicleParams::default();
        let d = DampingCoefficients::new(&p);
        Thrusters::new(&p, d.axial_drag(p.top_speed))
    }

    #[test]
    fn raw_polynomial_is_the_papers_curve() {
        let a = VehicleParams::default().thrust_polynomial;
        assert!((polynomial(&a, 0.0) - 0.1332).abs() < 1e-12);
        assert!((polynomial(&a, 128.0) - 0.335).abs() < 1e-3);
        assert!((polynomial(&a, -128.0) - 0.332).abs() < 1e-3);
    }

    #[test]
    fn force_is_signed_odd_zero_at_zero_and_clamped() {
        let t = thrusters();
        assert_eq!(t.force(0.0), 0.0);
        assert_eq!(t.force(f64::NAN), 0.0);
        for c in [1.0, 17.0, 64.0, 128.0] {
            assert!(t.force(c) > 0.0);
            assert_eq!(t.force(-c), -t.force(c));
        }
        assert_eq!(t.force(500.0), t.force(128.0));
        assert_eq!(t.force(-500.0), -t.force(128.0));
        let mut prev = 0.0;
        for c in 1..=128 {
            let f = t.force(c as f64);
            assert!(f > prev, "F must rise with the code (c = {c})");
            prev = f;
        }
    }

    /// The scale is whatever makes 4·cos 22°·F(128) equal to 13.578·2.0² N (eq. 20).
    #[test]
    fn scale_balances_axial_drag_at_top_speed() {
        let t = thrusters();
        let tau = t.tau(&[128.0, 128.0, 128.0, 128.0, 0.0, 0.0]);
        let d = DampingCoefficients::new(&VehicleParams::default());
        assert!((tau[0] - d.axial_drag(2.0)).abs() < 1e-9);
        assert!((tau[0] - 54.31).abs() < 0.05, "X = {}", tau[0]);
        // Pairs 1/3 and 2/4 cancel each other's side and vertical forces.
        assert!(tau[1].abs() < 1e-12 && tau[2].abs() < 1e-12);
    }

    #[test]
    fn allocation_columns_follow_eq10_and_table4() {
        let t = thrusters();
        let s = 22f64.to_radians().sin();
        // Thruster 5 (bow, +y): sway force and a positive (starboard) yaw moment 1.33 m·F.
        assert!((t.unit.column(4) - Vector6::new(0.0, 1.0, 0.0, -0.03, 0.0, 1.33)).norm() < 1e-12);
        // Thruster 6 (vertical, −z): lift and a nose-up moment 0.882 m·F.
        assert!((t.unit.column(5) - Vector6::new(0.0, 0.0, -1.0, 0.0, 0.882, 0.0)).norm() < 1e-12);
        // Thruster 1's vertical component is +F sin 22° (down) at x = −1.33 m: nose up.
        assert!((t.unit[(2, 0)] - s).abs() < 1e-12);
        assert!(t.unit[(4, 0)] > 0.0);
        // Roll is −0.03 × sway for every thruster: the roll axis is not controllable (5 DOF).
        for i in 0..6 {
            assert!((t.unit[(3, i)] + 0.03 * t.unit[(1, i)]).abs() < 1e-12);
        }
    }

    #[test]
    fn shape_derivatives_match_finite_differences() {
        let a = VehicleParams::default().thrust_polynomial;
        for c in [0.0, 0.5, 17.0, 64.0, 127.5] {
            let (f, d1, d2) = shape_and_derivatives(&a, c);
            assert!((f - (polynomial(&a, c) - a[0])).abs() < 1e-15);
            assert!((d1 - derivative(&a, c)).abs() < 1e-15);
            let h = 1e-3;
            let fd2 = (derivative(&a, c + h) - derivative(&a, c - h)) / (2.0 * h);
            assert!((d2 - fd2).abs() < 1e-10, "{c}: {d2} vs {fd2}");
        }
    }

    #[test]
    fn code_for_force_inverts_force_everywhere() {
        // a dense sweep (every 1/64 code) and the ends of every unit interval
        let t = thrusters();
        for k in 0..=128 * 64 {
            let c = k as f64 / 64.0;
            for c in [c, -c] {
                let back = t.code_for_force(t.force(c));
                assert!((back - c).abs() < 1e-9, "{c} -> {back}");
            }
        }
        // the bins' table is consistent: every interval found brackets its force
        for k in 1..=4096 {
            let f = t.max_force * k as f64 / 4096.0;
            let c = t.code_for_force(f);
            assert!((t.force(c) - f).abs() <= 1e-9 * t.max_force, "{f} N -> {c}");
        }
    }

    /// The batch inversion is the one-by-one inversion, bit for bit: a dense sweep of forces
    /// over the whole range (both signs, beyond saturation), zeros, NaN and infinities, in
    /// batches of six mixing them.
    #[test]
    fn codes_for_forces_is_code_for_force_bit_for_bit() {
        let t = thrusters();
        let mut forces: Vec<f64> = (0..=20_000)
            .flat_map(|k| {
                let f = t.max_force * 1.1 * k as f64 / 20_000.0;
                [f, -f, f * 1e-6]
            })
            .collect();
        forces.extend([
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            1e300,
        ]);
        for chunk in forces.chunks(6) {
            let mut six = [0.0; 6];
            six[..chunk.len()].copy_from_slice(chunk);
            let batch = t.codes_for_forces(&six);
            let portable = t.codes_for_forces_portable(&six);
            for ((f, c), p) in six.iter().zip(batch).zip(portable) {
                assert_eq!(c.to_bits(), t.code_for_force(*f).to_bits(), "{f} N");
                assert_eq!(p.to_bits(), t.code_for_force(*f).to_bits(), "{f} N");
            }
        }
        // no thrust scale (zero, negative or NaN): every copy gives code 0 for every force
        for scale in [0.0, -1.0, f64::NAN] {
            let mut dead = t.clone();
            dead.scale = scale;
            let forces = [1.0, -2.0, t.max_force, 1e9, f64::NAN, 0.0];
            let zeros = [0u64; 6];
            let one_by_one = forces.map(|f| dead.code_for_force(f).to_bits());
            assert_eq!(one_by_one, zeros, "code_for_force, scale {scale}");
            let batch = dead.codes_for_forces(&forces).map(f64::to_bits);
            assert_eq!(batch, zeros, "codes_for_forces, scale {scale}");
            let portable = dead.codes_for_forces_portable(&forces).map(f64::to_bits);
            assert_eq!(portable, zeros, "portable, scale {scale}");
        }
        // more forces than the vector copy's lanes: the portable copy, the same values
        let many: [f64; 9] = std::array::from_fn(|i| t.max_force * (i as f64 - 4.0) / 5.0);
        for (f, c) in many.iter().zip(t.codes_for_forces(&many)) {
            assert_eq!(c.to_bits(), t.code_for_force(*f).to_bits(), "{f} N");
        }
    }

    /// τ through `forces` and `unit_times` (the AVX copies on a CPU with AVX) is the
    /// portable `force` per code and nalgebra's `unit * f`, bit for bit: codes across the
    /// range and beyond, ±0, NaN and infinities, in mixed sets of six.
    #[test]
    fn tau_is_force_and_nalgebra_product_bit_for_bit() {
        let t = thrusters();
        let mut codes: Vec<f64> = (0..=4000)
            .flat_map(|k| {
                let c = 150.0 * k as f64 / 4000.0;
                [c, -c, c * 1e-9]
            })
            .collect();
        codes.extend([
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            128.0,
            -128.0,
        ]);
        for chunk in codes.chunks(6) {
            let mut six = [0.0; 6];
            six[..chunk.len()].copy_from_slice(chunk);
            let f = t.forces(&six);
            let want: [f64; 6] = std::array::from_fn(|i| t.force(six[i]));
            assert_eq!(f.map(f64::to_bits), want.map(f64::to_bits), "{six:?}");
            let tau = t.tau(&six);
            let want = t.unit * Vector6::from(want);
            for (a, b) in tau.iter().zip(want.iter()) {
                assert_eq!(a.to_bits(), b.to_bits(), "{six:?}");
            }
        }
    }

    #[test]
    fn code_for_force_inverts_force() {
        let t = thrusters();
        for c in [
            -128.0, -90.5, -3.0, -0.25, 0.0, 0.01, 2.0, 40.0, 64.5, 127.0, 127.9,
        ] {
            let back = t.code_for_force(t.force(c));
            assert!((back - c).abs() < 1e-9, "{c} -> {back}");
        }
        for k in 0..=2560 {
            let c = k as f64 * 0.05;
            let back = t.code_for_force(t.force(c));
            assert!((back - c).abs() < 1e-9, "{c} -> {back}");
        }
        assert_eq!(t.code_for_force(1e9), t.code_for_force(t.max_force));
    }
}
