//! Rigid-body inertia (eqs. 12–13) and added mass (eqs. 14–15) of a solid cylinder.

use nalgebra::{Matrix3, Matrix6, Vector3};

use super::params::VehicleParams;

/// The skew-symmetric matrix S(a) with S(a)·b = a × b (section 2.3.2).
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Inertia tensor I_Ob of a solid cylinder about its centre, eq. (13).
pub fn cylinder_inertia(p: &VehicleParams) -> Matrix3<f64> {
    let (m, r, l) = (p.mass, p.radius, p.length);
    let ixx = 0.5 * m * r * r;
    let iyy = m * (3.0 * r * r + l * l) / 12.0;
    Matrix3::from_diagonal(&Vector3::new(ixx, iyy, iyy))
}

/// Rigid-body inertia matrix M_RB, eq. (12).
pub fn rigid_body_mass(p: &VehicleParams) -> Matrix6<f64> {
    let m = p.mass;
    let s = skew(&Vector3::from(p.r_g)) * m;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&s);
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&cylinder_inertia(p));
    out
}

/// Hydrodynamic derivatives [X_u̇, Y_v̇, Z_ẇ, K_ṗ, M_q̇, N_ṙ] of eq. (15) (all ≤ 0).
pub fn added_mass_derivatives(p: &VehicleParams) -> [f64; 6] {
    let (m, r, l, rho) = (p.mass, p.radius, p.length, p.rho);
    let lateral = -std::f64::consts::PI * rho * r * r * l; // eq. (15): Y_v̇ = Z_ẇ
    let rotational = lateral * l * l / 12.0; // eq. (15): M_q̇ = N_ṙ = −πρr²L³/12
    [-0.1 * m, lateral, lateral, 0.0, rotational, rotational]
}

/// Added-mass matrix M_A = −diag{X_u̇, …, N_ṙ}, eq. (14).
pub fn added_mass(p: &VehicleParams) -> Matrix6<f64> {
    let d = added_mass_derivatives(p);
    Matrix6::from_diagonal(&nalgebra::Vector6::from_iterator(d.iter().map(|x| -x)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn added_masses_match_eq15_values() {
        let d = added_mass_derivatives(&VehicleParams::default());
        assert!(close(d[0], -15.0, 1e-12));
        assert!(close(d[1], -209.16, 0.005), "Y_vdot = {}", d[1]);
        assert!(close(d[2], -209.16, 0.005));
        assert_eq!(d[3], 0.0);
        assert!(close(d[4], -165.45, 0.005), "M_qdot = {}", d[4]);
        assert!(close(d[5], -165.45, 0.005));
    }

    #[test]
    fn rigid_body_inertia_matches_eq12_13() {
        let p = VehicleParams::default();
        let m = rigid_body_mass(&p);
        assert!(close(m[(3, 3)], 1.6207, 5e-5), "Ixx = {}", m[(3, 3)]);
        assert!(close(m[(4, 4)], 119.467, 5e-4), "Iyy = {}", m[(4, 4)]);
        assert!(close(m[(5, 5)], 119.467, 5e-4));
        for i in 0..3 {
            assert_eq!(m[(i, i)], 150.0);
        }
        // r_g = 0 (Table 3): no coupling blocks.
        assert_eq!(m.fixed_view::<3, 3>(0, 3).norm(), 0.0);
        let ma = added_mass(&p);
        assert_eq!(ma[(0, 0)], 15.0);
        assert_eq!(ma[(3, 3)], 0.0);
    }

    #[test]
    fn offset_cg_gives_symmetric_coupling_blocks() {
        let p = VehicleParams {
            r_g: [0.1, -0.02, 0.03],
            ..Default::default()
        };
        let m = rigid_body_mass(&p);
        assert!((m - m.transpose()).norm() < 1e-12);
        // −m S(r_g) row 0: [0, m z_g, −m y_g]
        assert!(close(m[(0, 4)], 150.0 * 0.03, 1e-12));
        assert!(close(m[(0, 5)], 150.0 * 0.02, 1e-12));
    }

    #[test]
    fn skew_is_cross_product() {
        let a = Vector3::new(1.0, -2.0, 0.5);
        let b = Vector3::new(0.3, 0.7, -1.1);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }
}
