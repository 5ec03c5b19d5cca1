//! Coriolis and centripetal forces C(ν) = C_RB(ν) + C_A(ν) from the blocks of M, eq. (16)
//! (Fossen's `m2c`).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::inertia::skew;

/// The four 3×3 blocks of a 6×6 inertia matrix, kept so C(ν)ν costs four 3×3 products and
/// three cross products instead of building a 6×6 matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassBlocks {
    /// M₁₁ (translation–translation).
    pub m11: Matrix3<f64>,
    /// M₁₂ (translation–rotation).
    pub m12: Matrix3<f64>,
    /// M₂₁ (rotation–translation).
    pub m21: Matrix3<f64>,
    /// M₂₂ (rotation–rotation).
    pub m22: Matrix3<f64>,
    /// False when M₁₂ = M₂₁ = 0 (r_g = 0, Table 3), so the hot path skips two products.
    pub coupled: bool,
}

impl MassBlocks {
    /// Splits M into its blocks.
    pub fn new(m: &Matrix6<f64>) -> Self {
        let m12 = m.fixed_view::<3, 3>(0, 3).into_owned();
        let m21 = m.fixed_view::<3, 3>(3, 0).into_owned();
        Self {
            m11: m.fixed_view::<3, 3>(0, 0).into_owned(),
            coupled: m12.iter().chain(m21.iter()).any(|x| *x != 0.0),
            m12,
            m21,
            m22: m.fixed_view::<3, 3>(3, 3).into_owned(),
        }
    }

    /// The momenta a₁ = M₁₁ν₁ + M₁₂ν₂ and a₂ = M₂₁ν₁ + M₂₂ν₂ that eq. (16) is built from.
    #[inline(always)]
    fn momenta(&self, v1: &Vector3<f64>, v2: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        if self.coupled {
            (self.m11 * v1 + self.m12 * v2, self.m21 * v1 + self.m22 * v2)
        } else {
            (self.m11 * v1, self.m22 * v2)
        }
    }
}

/// The full matrix C(ν) of eq. (16) for any M (reference form, used in tests and analysis):
/// C = [[0, −S(a₁)], [−S(a₁), −S(a₂)]].
pub fn coriolis_matrix(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let b = MassBlocks::new(m);
    let v1 = nu.fixed_rows::<3>(0).into_owned();
    let v2 = nu.fixed_rows::<3>(3).into_owned();
    let (a1, a2) = b.momenta(&v1, &v2);
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&a1)));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-skew(&a1)));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-skew(&a2)));
    c
}

/// C(ν)ν of eq. (16) without forming C: [ν₂ × a₁; ν₁ × a₁ + ν₂ × a₂], because
/// −S(a)b = b × a. The hot path of the dynamics.
#[inline]
pub fn coriolis_times_nu(b: &MassBlocks, v1: &Vector3<f64>, v2: &Vector3<f64>) -> Vector6<f64> {
    let (a1, a2) = b.momenta(v1, v2);
    let f = v2.cross(&a1);
    let t = v1.cross(&a1) + v2.cross(&a2);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

/// ∂(C(ν)ν)/∂ν (6 × 6) of eq. (16) in closed form, from the cross-product form of
/// [`coriolis_times_nu`] with a₁ = M₁₁ν₁ + M₁₂ν₂, a₂ = M₂₁ν₁ + M₂₂ν₂ and
/// ∂(a × b) = S(a)∂b − S(b)∂a:
/// rows 0..3 [S(ν₂)M₁₁, −S(a₁) + S(ν₂)M₁₂], rows 3..6
/// [−S(a₁) + S(ν₁)M₁₁ + S(ν₂)M₂₁, S(ν₁)M₁₂ − S(a₂) + S(ν₂)M₂₂]. The process model's Jacobian.
pub fn coriolis_jacobian(b: &MassBlocks, v1: &Vector3<f64>, v2: &Vector3<f64>) -> Matrix6<f64> {
    let (a1, a2) = b.momenta(v1, v2);
    let (s1, s2) = (skew(v1), skew(v2));
    let (sa1, sa2) = (skew(&a1), skew(&a2));
    let mut j = Matrix6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(s2 * b.m11));
    j.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(s2 * b.m12 - sa1));
    j.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(s1 * b.m11 + s2 * b.m21 - sa1));
    j.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(s1 * b.m12 + s2 * b.m22 - sa2));
    j
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn issue_m() -> Matrix6<f64> {
        Matrix6::from_row_slice(&[
            152.89, 0.0, 0.0, 0.0, 3.0, 0.0, //
            0.0, 294.4, 0.0, -3.0, 0.0, 0.0, //
            0.0, 0.0, 294.4, 0.0, 0.0, 0.0, //
            0.0, -3.0, 0.0, 1.69, 0.0, 0.0, //
            3.0, 0.0, 0.0, 0.0, 135.8, 0.0, //
            0.0, 0.0, 0.0, 0.0, 0.0, 135.8,
        ])
    }

    fn issue_nu() -> Vector6<f64> {
        Vector6::new(1.5, 0.1, -0.05, 0.02, -0.03, 0.04)
    }

    #[test]
    fn matches_fossen_m2c_reference() {
        let expected = Matrix6::from_row_slice(&[
            0.0, 0.0, 0.0, 0.0, -14.72, -29.38, //
            0.0, 0.0, 0.0, 14.72, 0.0, 229.245, //
            0.0, 0.0, 0.0, 29.38, -229.245, 0.0, //
            0.0, -14.72, -29.38, 0.0, 5.432, -0.426, //
            14.72, 0.0, 229.245, -5.432, 0.0, -0.2662, //
            29.38, -229.245, 0.0, 0.426, 0.2662, 0.0,
        ]);
        let c = coriolis_matrix(&issue_m(), &issue_nu());
        for i in 0..6 {
            for j in 0..6 {
                assert!(
                    (c[(i, j)] - expected[(i, j)]).abs() < 1e-9,
                    "C[{i},{j}] = {} expected {}",
                    c[(i, j)],
                    expected[(i, j)]
                );
            }
        }
    }

    #[test]
    fn cross_product_form_equals_matrix_form() {
        let m = issue_m();
        let nu = issue_nu();
        let fast = coriolis_times_nu(
            &MassBlocks::new(&m),
            &nu.fixed_rows::<3>(0).into_owned(),
            &nu.fixed_rows::<3>(3).into_owned(),
        );
        assert!((fast - coriolis_matrix(&m, &nu) * nu).norm() < 1e-10);
    }

    #[test]
    fn closed_form_jacobian_matches_central_differences() {
        let m = issue_m(); // coupled blocks (M₁₂ ≠ 0) exercise every term
        let b = MassBlocks::new(&m);
        let nu = issue_nu();
        let f = |n: &Vector6<f64>| {
            coriolis_times_nu(
                &b,
                &n.fixed_rows::<3>(0).into_owned(),
                &n.fixed_rows::<3>(3).into_owned(),
            )
        };
        let j = coriolis_jacobian(
            &b,
            &nu.fixed_rows::<3>(0).into_owned(),
            &nu.fixed_rows::<3>(3).into_owned(),
        );
        let d = crate::vehicle::central_differences(f, &nu, 1e-6);
        for c in 0..6 {
            for r in 0..6 {
                let (a, b) = (j[(r, c)], d[(r, c)]);
                assert!((a - b).abs() < 1e-6, "({r},{c}) {a} vs {b}");
            }
        }
    }

    proptest! {
        #[test]
        fn c_does_no_work(nu in proptest::array::uniform6(-5.0f64..5.0)) {
            let nu = Vector6::from(nu);
            let m = issue_m();
            let c = coriolis_matrix(&m, &nu);
            let scale = 1.0 + (m * nu).norm() * nu.norm() * nu.norm();
            prop_assert!((nu.transpose() * c * nu)[0].abs() <= 1e-12 * scale);
            let fast = coriolis_times_nu(
                &MassBlocks::new(&m),
                &nu.fixed_rows::<3>(0).into_owned(),
                &nu.fixed_rows::<3>(3).into_owned(),
            );
            prop_assert!(nu.dot(&fast).abs() <= 1e-12 * scale);
            // C(ν) is skew-symmetric for symmetric M.
            prop_assert!((c + c.transpose()).norm() <= 1e-12 * scale);
        }
    }
}
