//! A filter's P with what is known of it: [`Covariance`] derefs to its matrix for reading,
//! and the only ways to write it are its methods, so that the caps' verdict it keeps cannot
//! outlive a change of P.
//!
//! Both modes' P are one: the default mode's 37 × 37 (`nav::tight::TightFilter::p`) and paper
//! mode's 12 × 12, which is the navigator's [`Estimate::covariance`](super::Estimate::covariance)
//! itself (`nav::paper`'s docs say why). Why a type and not a flag beside P: the flag was
//! kept first beside the default mode's P in the navigator (about ten writers of P cleared
//! it by hand) and then beside paper mode's in `PaperFilter` (every writer of the estimate's
//! P would have had to clear it); a writer that forgot would silently skip the caps check.
//! Here a write that does not go through [`Covariance::condition`] or
//! [`Covariance::tracked`] goes through [`Covariance::write`], which forgets the verdict.

use nalgebra::{SMatrix, SVector};

use super::process::{condition, keep_in_chart};

/// P (N × N) and whether it met the variance caps at its last conditioning with nothing but
/// the tracked updates since ([`Covariance::tracked`]), which keep it so (they then skip the
/// caps' check: `nav::tight::TightFilter::fuse_tracked`, `nav::paper::PaperView`'s fusions).
/// Reading is through `Deref` (`p[(i, j)]`, `&*p`); every write goes through
/// [`Covariance::write`], which forgets the verdict, or through [`Covariance::condition`]
/// and [`Covariance::tracked`], which reach it. So a new writer of P cannot skip the check by
/// forgetting to clear a flag.
///
/// Serialized as the matrix alone (`transparent`: the bytes of a bare `SMatrix<f64, N, N>`,
/// the verdict skipped, so a restored filter checks again); equality and `Debug` are the
/// matrix's.
#[derive(Clone, Copy, serde::Serialize, serde::Deserialize)]
#[serde(transparent)]
pub struct Covariance<const N: usize> {
    m: SMatrix<f64, N, N>,
    /// P met the caps last passed to [`Covariance::condition`] and has changed since only
    /// through [`Covariance::tracked`]. The caller keeps those caps (the default mode's are
    /// `bias_caps` of its configuration, which only a reconfiguration changes, and
    /// `TightFilter::switch_states`, its hook, forgets the verdict; paper mode's are none
    /// beyond the navigation states' fixed ones, `process::MAX_VARIANCE`).
    #[serde(skip)]
    caps_met: bool,
}

impl<const N: usize> Covariance<N> {
    /// `m`, its caps not known.
    pub fn new(m: SMatrix<f64, N, N>) -> Self {
        Self { m, caps_met: false }
    }

    /// P to write: the verdict is forgotten (the next update checks the caps again).
    #[inline(always)]
    pub fn write(&mut self) -> &mut SMatrix<f64, N, N> {
        self.caps_met = false;
        &mut self.m
    }

    /// [`condition`] of x̂ and P against `caps`; its verdict is kept and returned.
    #[inline(always)]
    pub fn condition(&mut self, x: &mut SVector<f64, N>, caps: &SVector<f64, N>) -> bool {
        self.caps_met = condition(x, &mut self.m, caps);
        self.caps_met
    }

    /// A measurement update `update` of x̂ and P, then: while P met `caps` (the verdict
    /// held), x̂ kept in its chart alone ([`keep_in_chart`]); otherwise [`condition`], whose
    /// verdict is kept. Only for an update that never raises a variance and writes P only
    /// when every new variance is positive (`update::update_upper`'s and `update::update`'s):
    /// each new variance is P_ii − Σ_a W_ia², every term subtracted with one rounding (W² ≥ 0
    /// and rounding is monotone, so never above P_ii), so a P that met its caps still meets
    /// them and `condition` would change only the angles: their wrap and clamp alone, the
    /// same bits. A refused update leaves P as it was.
    #[inline(always)]
    pub fn tracked<R>(
        &mut self,
        x: &mut SVector<f64, N>,
        caps: &SVector<f64, N>,
        update: impl FnOnce(&mut SVector<f64, N>, &mut SMatrix<f64, N, N>) -> R,
    ) -> R {
        let r = update(x, &mut self.m);
        if self.caps_met {
            debug_assert!(
                {
                    let (mut x, mut m) = (*x, self.m);
                    condition(&mut x, &mut m, caps)
                },
                "a P said to meet its caps does not"
            );
            keep_in_chart(x);
        } else {
            self.caps_met = condition(x, &mut self.m, caps);
        }
        r
    }

    /// Forgets the verdict (the next update checks the caps again): what a change of the
    /// caps needs, or a verdict reached against caps the caller does not keep.
    #[inline(always)]
    pub fn forget(&mut self) {
        self.caps_met = false;
    }

    /// Whether P is known to meet the caps (the verdict the tracked updates rely on).
    pub fn caps_met(&self) -> bool {
        self.caps_met
    }
}

/// `m`, its caps not known ([`Covariance::new`]).
impl<const N: usize> From<SMatrix<f64, N, N>> for Covariance<N> {
    fn from(m: SMatrix<f64, N, N>) -> Self {
        Self::new(m)
    }
}

impl<const N: usize> std::ops::Deref for Covariance<N> {
    type Target = SMatrix<f64, N, N>;
    #[inline(always)]
    fn deref(&self) -> &SMatrix<f64, N, N> {
        &self.m
    }
}

impl<const N: usize> PartialEq for Covariance<N> {
    fn eq(&self, other: &Self) -> bool {
        self.m == other.m
    }
}

/// P compared with a bare matrix (what a test or a caller holding one compares).
impl<const N: usize> PartialEq<SMatrix<f64, N, N>> for Covariance<N> {
    fn eq(&self, other: &SMatrix<f64, N, N>) -> bool {
        self.m == *other
    }
}

impl<const N: usize> std::fmt::Debug for Covariance<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.m.fmt(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Serialized as the bare matrix, bit for bit, whatever the verdict (the state's bytes:
    /// no `STATE_VERSION` change), and restored with the verdict not known.
    #[test]
    fn serializes_as_the_bare_matrix_and_restores_unknown() {
        let m = SMatrix::<f64, 12, 12>::from_fn(|i, j| if i == j { 0.5 } else { 0.0 });
        let mut p = Covariance::new(m);
        let mut x = SVector::<f64, 12>::zeros();
        assert!(p.condition(&mut x, &SVector::zeros()));
        assert!(p.caps_met());
        let bytes = postcard::to_allocvec(&p).expect("serializes");
        assert_eq!(bytes, postcard::to_allocvec(&m).expect("serializes"));
        let back: Covariance<12> = postcard::from_bytes(&bytes).expect("deserializes");
        assert_eq!(back, m);
        assert!(!back.caps_met());
        // a write forgets the verdict, whatever it writes
        p.write()[(0, 0)] = 0.5;
        assert!(!p.caps_met());
    }
}
