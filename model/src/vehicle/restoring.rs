//! Gravitational and buoyancy forces and moments g(η), eq. (17).

use nalgebra::{Vector3, Vector6};

/// The net weight w − b and the moment coefficients r_g·w − r_b·b (x, y, z) of eq. (17).
#[inline]
pub fn net(w: f64, b: f64, rg: &Vector3<f64>, rb: &Vector3<f64>) -> (f64, f64, f64, f64) {
    (
        w - b,
        rg.x * w - rb.x * b,
        rg.y * w - rb.y * b,
        rg.z * w - rb.z * b,
    )
}

/// g(η) of eq. (17) for weight `w` = m·g and buoyancy `b` (N), centre of gravity `rg` and of
/// buoyancy `rb` (body FRD, m), given sin/cos of roll φ and pitch θ (computed once per
/// derivative call). It stands on the left side of eq. (3).
#[inline]
pub fn restoring(
    w: f64,
    b: f64,
    rg: &Vector3<f64>,
    rb: &Vector3<f64>,
    phi: (f64, f64),
    theta: (f64, f64),
) -> Vector6<f64> {
    restoring_from_net(net(w, b, rg, rb), phi, theta)
}

/// [`restoring`] from the vehicle's constant [`net`] weight and moments (w − b and
/// r_g·w − r_b·b), which the vehicle computes once instead of at every derivative.
#[inline]
pub fn restoring_from_net(
    net: (f64, f64, f64, f64),
    phi: (f64, f64),
    theta: (f64, f64),
) -> Vector6<f64> {
    restoring_from_net_with::<false>(net, phi, theta)
}

/// [`restoring_from_net`], `FUSED`: the moments' sums of products as fused multiply–adds (the
/// truth's RK4 step).
#[inline(always)]
pub(crate) fn restoring_from_net_with<const FUSED: bool>(
    (wb, mx, my, mz): (f64, f64, f64, f64),
    (sphi, cphi): (f64, f64),
    (sth, cth): (f64, f64),
) -> Vector6<f64> {
    let m = super::mac::<FUSED>;
    Vector6::new(
        wb * sth,
        -wb * cth * sphi,
        -wb * cth * cphi,
        m(mz * cth, sphi, -my * cth * cphi),
        m(mx * cth, cphi, mz * sth),
        m(-mx * cth, sphi, -(my * sth)),
    )
}

/// ∂g/∂φ and ∂g/∂θ of eq. (17) (the process model's Jacobian), same arguments as
/// [`restoring`].
#[inline]
pub fn restoring_partials(
    w: f64,
    b: f64,
    rg: &Vector3<f64>,
    rb: &Vector3<f64>,
    (sphi, cphi): (f64, f64),
    (sth, cth): (f64, f64),
) -> (Vector6<f64>, Vector6<f64>) {
    let (wb, mx, my, mz) = net(w, b, rg, rb);
    let d_phi = Vector6::new(
        0.0,
        -wb * cth * cphi,
        wb * cth * sphi,
        my * cth * sphi + mz * cth * cphi,
        -mx * cth * sphi,
        -mx * cth * cphi,
    );
    let d_theta = Vector6::new(
        wb * cth,
        wb * sth * sphi,
        wb * sth * cphi,
        my * sth * cphi - mz * sth * sphi,
        mz * cth - mx * sth * cphi,
        mx * sth * sphi - my * cth,
    );
    (d_phi, d_theta)
}

/// Potential energy of gravity and buoyancy relative to a level vehicle, J: the function
/// whose gradient g(η) is, used to check that energy never grows.
pub fn potential_energy(
    w: f64,
    b: f64,
    rg: &Vector3<f64>,
    rb: &Vector3<f64>,
    z: f64,
    (phi, theta): (f64, f64),
) -> f64 {
    // Third row of R_zyx: the NED depth of a body vector.
    let row = Vector3::new(
        -theta.sin(),
        theta.cos() * phi.sin(),
        theta.cos() * phi.cos(),
    );
    -w * (z + row.dot(rg)) + b * (z + row.dot(rb)) - (-w * rg.z + b * rb.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_issue_reference() {
        let (phi, theta) = (-0.05f64, 0.1f64);
        let g = restoring(
            1471.5,
            1500.0,
            &Vector3::new(0.0, 0.0, 0.02),
            &Vector3::zeros(),
            phi.sin_cos(),
            theta.sin_cos(),
        );
        let expected = [-2.845252, -1.41729, 28.322179, -1.463539, 2.938097, 0.0];
        for i in 0..6 {
            assert!(
                (g[i] - expected[i]).abs() < 1e-5,
                "g[{i}] = {} expected {}",
                g[i],
                expected[i]
            );
        }
    }

    /// The paper's Table 3 r_b = [0, 0, +0.07] (FRD) gives a moment that *increases* pitch:
    /// with g(η) on the left of eq. (3), M q̇ = −g₅ > 0 for θ > 0. The project's choice
    /// r_b = [0, 0, −0.07] restores.
    #[test]
    fn table3_sign_is_unstable_and_the_chosen_sign_rights() {
        let w = 1471.5;
        let theta = 0.1f64;
        let paper = restoring(
            w,
            w,
            &Vector3::zeros(),
            &Vector3::new(0.0, 0.0, 0.07),
            (0.0, 1.0),
            theta.sin_cos(),
        );
        assert!(
            -paper[4] > 0.0,
            "paper CB below CG pushes the nose further up"
        );
        let chosen = restoring(
            w,
            w,
            &Vector3::zeros(),
            &Vector3::new(0.0, 0.0, -0.07),
            (0.0, 1.0),
            theta.sin_cos(),
        );
        assert!(-chosen[4] < 0.0, "CB above CG pulls the nose down");
        let phi = 0.2f64;
        let roll = restoring(
            w,
            w,
            &Vector3::zeros(),
            &Vector3::new(0.0, 0.0, -0.07),
            phi.sin_cos(),
            (0.0, 1.0),
        );
        assert!(-roll[3] < 0.0, "CB above CG rights a roll");
    }

    /// g(η) is the gradient of the potential energy (checked by finite differences for a
    /// level-yaw vehicle where ν₂ = η̇₂ at φ = 0).
    #[test]
    fn restoring_is_gradient_of_potential() {
        let (w, b) = (1471.5, 1480.0);
        let rg = Vector3::new(0.01, 0.0, 0.02);
        let rb = Vector3::new(0.0, 0.0, -0.05);
        let (z, theta) = (3.0, 0.3f64);
        let h = 1e-6;
        let pe = |z: f64, th: f64| potential_energy(w, b, &rg, &rb, z, (0.0, th));
        let g = restoring(w, b, &rg, &rb, (0.0, 1.0), theta.sin_cos());
        let d_th = (pe(z, theta + h) - pe(z, theta - h)) / (2.0 * h);
        assert!((d_th - g[4]).abs() < 1e-5, "{d_th} vs {}", g[4]);
        // Heave: dPE/dz along the body z axis at pitch θ is cosθ·dPE/dz_ned − … ; check the
        // NED vertical: Z_ned force = −(W − B) ⇒ body g₃ = −(W − B)cosθ.
        let d_z = (pe(z + h, theta) - pe(z - h, theta)) / (2.0 * h);
        assert!((d_z * theta.cos() - g[2]).abs() < 1e-5);
    }
}
