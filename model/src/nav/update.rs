//! The one measurement-update step both filter modes share: a measurement of up to three
//! components with sparse Jacobian rows and diagonal R, gated as a whole by its normalised
//! innovation squared (NIS, χ² with m degrees of freedom), then applied as one m-dimensional
//! update in Joseph form, (I − K H) P (I − K H)ᵀ + K R Kᵀ, expanded algebraically so that it
//! costs O(m N²) (see [`update`]), exactly symmetric, with every variance checked positive
//! before it is committed.
//!
//! A gated or numerically refused update leaves x and P untouched.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// Most non-zeros in one Jacobian row (a slant range: x, y, z and a bias).
pub const ROW_NNZ: usize = 4;

/// An update is refused if it would leave a variance at or below this (zero: any positive
/// variance is kept, however small — with Q = 0 the paper mode legitimately drives stable
/// states' variances towards zero, and refusing those updates would stop it listening).
pub const MIN_VARIANCE: f64 = 0.0;

/// One sparse measurement row h (∂h/∂x), at most [`ROW_NNZ`] non-zeros.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    idx: [usize; ROW_NNZ],
    val: [f64; ROW_NNZ],
    len: usize,
}

impl Row {
    /// A row with a single 1 at state `i` (rows of C = I).
    pub fn unit(i: usize) -> Self {
        Self::new(&[(i, 1.0)])
    }

    /// A row from (state index, value) pairs; extra pairs beyond [`ROW_NNZ`] are ignored.
    pub fn new(entries: &[(usize, f64)]) -> Self {
        let mut r = Row::default();
        for &(i, v) in entries.iter().take(ROW_NNZ) {
            r.idx[r.len] = i;
            r.val[r.len] = v;
            r.len += 1;
        }
        r
    }

    /// h·v.
    #[inline]
    pub fn dot<const N: usize>(&self, v: &SVector<f64, N>) -> f64 {
        let mut s = 0.0;
        for k in 0..self.len {
            s += self.val[k] * v[self.idx[k]];
        }
        s
    }

    /// P hᵀ.
    #[inline]
    pub fn p_ht<const N: usize>(&self, p: &SMatrix<f64, N, N>) -> SVector<f64, N> {
        let mut u = SVector::<f64, N>::zeros();
        for k in 0..self.len {
            u.axpy(self.val[k], &p.column(self.idx[k]), 1.0);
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
/// as one m-dimensional Joseph-form update (for a diagonal R this equals m sequential scalar
/// updates, each innovation corrected for the earlier components, up to rounding). Angular
/// innovations must already be wrapped.
///
/// Joseph form, algebraically expanded so that it costs O(N²) with sparse H: with C = P Hᵀ
/// (a gather of a few columns), S = H C + R and any gain K,
/// (I − K H) P (I − K H)ᵀ + K R Kᵀ = P − K Cᵀ − C Kᵀ + K S Kᵀ = P + K Eᵀ + E Kᵀ,
/// E = ½ (K S) − C. This *is* the Joseph form (no optimal-gain simplification P − K S Kᵀ is
/// used: K S is computed numerically, not replaced by C), so it keeps its robustness to
/// gain errors. Only the upper triangle is computed and mirrored, so P stays exactly
/// symmetric. Every new variance is checked positive before anything is written.
pub fn update<const N: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    match b.m {
        0 => UpdateResult::Refused,
        1 => update_m::<N, 1>(x, p, b, threshold),
        2 => update_m::<N, 2>(x, p, b, threshold),
        _ => update_m::<N, 3>(x, p, b, threshold),
    }
}

/// [`update`] for exactly `M` components (the loops over components unroll).
#[inline]
fn update_m<const N: usize, const M: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    // C = P Hᵀ, one gathered column per component
    let mut c = [[0.0f64; N]; M];
    for (a, ca) in c.iter_mut().enumerate() {
        let row = &b.rows[a];
        for k in 0..row.len {
            let col = &p.as_slice()[row.idx[k] * N..(row.idx[k] + 1) * N];
            let v = row.val[k];
            for (ci, pi) in ca.iter_mut().zip(col) {
                *ci += v * pi;
            }
        }
    }
    // S = H P Hᵀ + R, symmetrised (H P Hᵀ is symmetric up to rounding)
    let mut s = SMatrix::<f64, M, M>::zeros();
    let mut y = SVector::<f64, M>::zeros();
    for a in 0..M {
        y[a] = b.y[a];
        for bb in 0..M {
            let row = &b.rows[bb];
            let mut v = 0.0;
            for k in 0..row.len {
                v += row.val[k] * c[a][row.idx[k]];
            }
            s[(a, bb)] = v;
        }
    }
    for a in 0..M {
        for bb in (a + 1)..M {
            let v = 0.5 * (s[(a, bb)] + s[(bb, a)]);
            s[(a, bb)] = v;
            s[(bb, a)] = v;
        }
        s[(a, a)] += b.r[a];
    }
    if !s.iter().all(|v| v.is_finite()) {
        return UpdateResult::Refused;
    }
    let si = if M == 1 {
        // a scalar: S > 0 is its Cholesky test
        if !(s[(0, 0)] > 0.0) {
            return UpdateResult::Refused;
        }
        SMatrix::<f64, M, M>::from_element(1.0 / s[(0, 0)])
    } else {
        let Some(chol) = s.cholesky() else {
            return UpdateResult::Refused;
        };
        chol.inverse()
    };
    let nis = y.dot(&(si * y));
    if !nis.is_finite() {
        return UpdateResult::Refused;
    }
    if nis > threshold {
        return UpdateResult::Gated { nis, threshold };
    }
    // K = C S⁻¹, D = K S (numerically), E = ½ D − C
    let mut k = [[0.0f64; N]; M];
    let mut e = [[0.0f64; N]; M];
    for i in 0..N {
        let mut ki = [0.0f64; M];
        for a in 0..M {
            let mut v = 0.0;
            for bb in 0..M {
                v += c[bb][i] * si[(bb, a)];
            }
            ki[a] = v;
            k[a][i] = v;
        }
        for a in 0..M {
            let mut d = 0.0;
            for bb in 0..M {
                d += ki[bb] * s[(bb, a)];
            }
            e[a][i] = 0.5 * d - c[a][i];
        }
    }
    // the new diagonal, P_ii + 2 Σ_a K_ia E_ia, must stay positive before anything moves
    for i in 0..N {
        let mut d = p[(i, i)];
        for a in 0..M {
            d += 2.0 * (k[a][i] * e[a][i]);
        }
        if !(d > MIN_VARIANCE) {
            return UpdateResult::Refused;
        }
    }
    apply::<N, M>(p, &k, &e);
    for a in 0..M {
        let ya = y[a];
        for i in 0..N {
            x[i] += k[a][i] * ya;
        }
    }
    UpdateResult::Applied { nis, dof: M }
}

/// P ← P + Σ_a (k_a e_aᵀ + e_a k_aᵀ) over the first `M` components, column by column
/// (contiguous, vectorisable). Element (i, j) adds, per component, k_ai·e_aj + e_ai·k_aj and
/// element (j, i) the same two products in the other order: floating-point products and a
/// sum of two commute exactly, so a symmetric P stays exactly symmetric without a pass.
#[inline]
fn apply<const N: usize, const M: usize>(
    p: &mut SMatrix<f64, N, N>,
    k: &[[f64; N]; M],
    e: &[[f64; N]; M],
) {
    let ps = p.as_mut_slice();
    for (j, chunk) in ps.chunks_exact_mut(N).enumerate() {
        // a fixed-length column: no bounds checks, so the loop over i vectorises
        let Ok(col) = <&mut [f64; N]>::try_from(chunk) else {
            continue;
        };
        let mut kj = [0.0f64; M];
        let mut ej = [0.0f64; M];
        for a in 0..M {
            kj[a] = k[a][j];
            ej[a] = e[a][j];
        }
        for i in 0..N {
            let mut t = col[i];
            for a in 0..M {
                t += k[a][i] * ej[a] + e[a][i] * kj[a];
            }
            col[i] = t;
        }
    }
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
