//! The one measurement-update step both filter modes share: a measurement of up to three
//! components with sparse Jacobian rows and diagonal R, gated as a whole by its normalised
//! innovation squared (NIS, χ² with m degrees of freedom), then applied as sequential scalar
//! updates in Joseph form, (I − K h)ᵀ P (I − K h) + K r Kᵀ, symmetrised, with every variance
//! checked positive before it is committed.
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

/// One scalar Joseph-form update with row h, innovation y and variance r, in place.
/// Returns false (x, P untouched) if it would make a variance non-positive.
fn scalar_joseph<const N: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    h: &Row,
    y: f64,
    r: f64,
) -> bool {
    let u = h.p_ht(p); // P hᵀ
    let s = h.dot(&u) + r;
    if !(s > 0.0 && s.is_finite()) {
        return false;
    }
    let k = u / s;
    // w = A hᵀ with A = P − k uᵀ, computed numerically (the Joseph form's robustness)
    let mut w = u;
    for j in 0..h.len {
        w.axpy(-h.val[j] * u[h.idx[j]], &k, 1.0);
    }
    // P' = (I − k h) P (I − k h)ᵀ + r k kᵀ = P − k uᵀ − w kᵀ + r k kᵀ, symmetrised:
    // column c: P[:,c] + k (r k_c − ½ v_c) − ½ k_c v, with v = u + w.
    let v = u + w;
    // the new diagonal, P_ii − k_i v_i + r k_i², must stay positive before anything moves
    for i in 0..N {
        let d = p[(i, i)] - k[i] * v[i] + r * k[i] * k[i];
        if !(d > MIN_VARIANCE) {
            return false;
        }
    }
    // element (i, c) is P_ic + r·(k_i k_c) − ½(k_i v_c + v_i k_c): every term is the same
    // floating-point value for (c, i) (products and sums commute exactly), so a symmetric P
    // stays exactly symmetric without a separate pass
    for c in 0..N {
        let (kc, vc) = (k[c], v[c]);
        let mut col = p.column_mut(c);
        for i in 0..N {
            col[i] += r * (k[i] * kc) - 0.5 * (k[i] * vc + v[i] * kc);
        }
    }
    x.axpy(y, &k, 1.0);
    true
}

/// Gates the batch at `threshold` (χ²_m; `f64::INFINITY` disables the gate) and fuses it
/// as sequential scalar Joseph updates, each innovation corrected to first order for the
/// earlier components' state change. Angular innovations must already be wrapped.
pub fn update<const N: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    b: &Batch,
    threshold: f64,
) -> UpdateResult {
    if b.m == 0 {
        return UpdateResult::Refused;
    }
    let Some(nis) = nis(p, b) else {
        return UpdateResult::Refused;
    };
    if nis > threshold {
        return UpdateResult::Gated { nis, threshold };
    }
    let x0 = *x;
    if b.m == 1 {
        if !scalar_joseph(x, p, &b.rows[0], b.y[0], b.r[0]) {
            return UpdateResult::Refused;
        }
    } else {
        let p0 = *p;
        for i in 0..b.m {
            let dx = *x - x0;
            let y = b.y[i] - b.rows[i].dot(&dx);
            if !scalar_joseph(x, p, &b.rows[i], y, b.r[i]) {
                *x = x0;
                *p = p0;
                return UpdateResult::Refused;
            }
        }
    }
    UpdateResult::Applied { nis, dof: b.m }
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
