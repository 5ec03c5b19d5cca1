//! Slant-range fix: the depth projection of eq. (29) and the two-circle intersection of
//! eqs. (30)–(31), with the paper's misprints fixed (first term p_b1, U⊥ = [U_y, −U_x], both candidates
//! returned, ambiguity resolved against a reference point), and the horizontal dilution of
//! precision (HDOP) of each fix.
//!
//! Every degenerate input returns a [`GeometryError`]; no function here returns NaN.

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Baselines shorter than this (m) are treated as degenerate: the two circles share a centre
/// and the intersection direction is undefined.
pub const MIN_BASELINE: f64 = 1e-6;

/// HDOP reported when the bearings to the buoys are parallel (on the baseline or its
/// extension) and the true HDOP is infinite; a finite cap keeps JSON and FMU outputs valid.
pub const HDOP_CAP: f64 = 1e9;

/// Why no fix could be computed. Each variant carries the offending values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, thiserror::Error)]
pub enum GeometryError {
    /// Eq. (29): the slant range is shorter than the vertical offset, r² − Δz² < 0.
    #[error("slant range {range} m is shorter than the vertical offset {dz} m (eq. 29)")]
    RangeBelowDepth {
        /// Slant range, m.
        range: f64,
        /// Vertical offset between vehicle and buoy, m.
        dz: f64,
    },
    /// Eq. (30): |cos α| > 1, the two horizontal circles do not meet.
    #[error("circles do not intersect: cos α = {cos_alpha} (eq. 30)")]
    NoIntersection {
        /// The value of eq. (30).
        cos_alpha: f64,
    },
    /// The buoys' horizontal positions coincide (baseline `d` below [`MIN_BASELINE`]).
    #[error("degenerate buoy baseline d = {d} m")]
    DegenerateBaseline {
        /// Horizontal buoy separation, m.
        d: f64,
    },
    /// An input was NaN or infinite, or a range was negative.
    #[error("invalid geometry input {value}")]
    InvalidInput {
        /// The offending value.
        value: f64,
    },
}

/// Which sign of the ± in eq. (31) was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Branch {
    /// `+ U⊥ (r̄ sin α)`.
    Plus,
    /// `− U⊥ (r̄ sin α)`.
    Minus,
}

/// A resolved two-circle fix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fix {
    /// The chosen horizontal position [x, y], NED m.
    pub position: Vector2<f64>,
    /// The rejected mirror candidate.
    pub mirror: Vector2<f64>,
    /// Which branch of eq. (31) was chosen.
    pub branch: Branch,
    /// Horizontal dilution of precision at the chosen point.
    pub hdop: f64,
    /// Distance between the two candidates, m: small means the ambiguity is hard to resolve.
    pub separation: f64,
}

fn check(v: f64) -> Result<f64, GeometryError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(GeometryError::InvalidInput { value: v })
    }
}

/// Eq. (29): the horizontal projection r̄ = √(r² − Δz²) of a slant range `range` with the
/// vehicle `dz` metres below the buoy (the paper writes z, assuming buoys at the surface).
pub fn horizontal_range(range: f64, dz: f64) -> Result<f64, GeometryError> {
    let range = check(range)?;
    let dz = check(dz)?;
    if range < 0.0 {
        return Err(GeometryError::InvalidInput { value: range });
    }
    let sq = range * range - dz * dz;
    if sq < 0.0 {
        return Err(GeometryError::RangeBelowDepth { range, dz });
    }
    Ok(sq.sqrt())
}

/// Eqs. (30)–(31): both intersection points of the circles (p1, r1) and (p2, r2), in the order
/// [`Branch::Plus`], [`Branch::Minus`]. Uses p_b1 as the first term and U⊥ = [U_y, −U_x]
/// (eq. 31 prints the range as the first term). Tangent circles (|cos α| = 1) give two equal candidates.
pub fn intersections(
    p1: &Vector2<f64>,
    r1: f64,
    p2: &Vector2<f64>,
    r2: f64,
) -> Result<[Vector2<f64>; 2], GeometryError> {
    for v in [p1.x, p1.y, p2.x, p2.y, r1, r2] {
        check(v)?;
    }
    if r1 < 0.0 {
        return Err(GeometryError::InvalidInput { value: r1 });
    }
    if r2 < 0.0 {
        return Err(GeometryError::InvalidInput { value: r2 });
    }
    let delta = p2 - p1;
    let d = delta.norm();
    if !(d >= MIN_BASELINE && d.is_finite()) {
        return Err(GeometryError::DegenerateBaseline { d });
    }
    if r1 == 0.0 {
        // The vehicle is under buoy 1 and eq. (30) would divide by zero: the only candidate
        // is p_b1, consistent when r̄2 = d.
        if (r2 - d).abs() <= 1e-9 * d.max(1.0) {
            return Ok([*p1, *p1]);
        }
        return Err(GeometryError::NoIntersection {
            cos_alpha: f64::INFINITY,
        });
    }
    // eq. (30), cosine theorem
    let cos_alpha = (r1 * r1 + d * d - r2 * r2) / (2.0 * d * r1);
    if !cos_alpha.is_finite() {
        return Err(GeometryError::NoIntersection {
            cos_alpha: HDOP_CAP,
        });
    }
    if cos_alpha.abs() > 1.0 {
        return Err(GeometryError::NoIntersection { cos_alpha });
    }
    let u_d = delta / d;
    let u_perp = Vector2::new(u_d.y, -u_d.x); // U⊥ = [U_y, −U_x]
    let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
    let base = p1 + u_d * (r1 * cos_alpha); // first term is p_b1, not the range
    let off = u_perp * (r1 * sin_alpha);
    Ok([base + off, base - off]) // eq. (31), ±
}

/// HDOP of a two-range fix at horizontal point `p` with the vehicle `dz1`, `dz2` below the
/// buoys: √(sec²ε₁ + sec²ε₂)/|sin β|, β the angle between the horizontal bearings to the
/// buoys, ε the elevations. Equal to √trace((GᵀG)⁻¹) of the range geometry matrix G, whose
/// rows are ∂r_i/∂p. Capped at [`HDOP_CAP`] when β → 0 (on the baseline or its extension).
pub fn hdop(p: &Vector2<f64>, b1: &Vector2<f64>, dz1: f64, b2: &Vector2<f64>, dz2: f64) -> f64 {
    let g1 = p - b1;
    let g2 = p - b2;
    let r1 = (g1.norm_squared() + dz1 * dz1).sqrt();
    let r2 = (g2.norm_squared() + dz2 * dz2).sqrt();
    if !(r1 > 0.0 && r2 > 0.0) {
        return HDOP_CAP;
    }
    // rows of G: horizontal part of the unit line-of-sight, cos ε · u
    let a = g1 / r1;
    let b = g2 / r2;
    let det = a.x * b.y - a.y * b.x;
    let num = (a.norm_squared() + b.norm_squared()).sqrt();
    if !(det.abs() > 0.0) {
        return HDOP_CAP;
    }
    let h = num / det.abs();
    if h.is_finite() {
        h.min(HDOP_CAP)
    } else {
        HDOP_CAP
    }
}

/// The full slant-range fix: project both ranges with the vehicle depth `z` (eq. 29),
/// intersect (eqs. 30–31), and choose the candidate nearest `reference` — the filter's
/// predicted position, or the previous fix at start-up (§3.2 uses the previous fix, which fails at start-up and on the baseline).
pub fn slant_range_fix(
    b1: &Vector3<f64>,
    r1: f64,
    b2: &Vector3<f64>,
    r2: f64,
    z: f64,
    reference: &Vector2<f64>,
) -> Result<Fix, GeometryError> {
    check(reference.x)?;
    check(reference.y)?;
    let dz1 = z - b1.z;
    let dz2 = z - b2.z;
    let h1 = horizontal_range(r1, dz1)?;
    let h2 = horizontal_range(r2, dz2)?;
    let p1 = b1.xy();
    let p2 = b2.xy();
    let [plus, minus] = intersections(&p1, h1, &p2, h2)?;
    let (position, mirror, branch) =
        if (plus - reference).norm_squared() <= (minus - reference).norm_squared() {
            (plus, minus, Branch::Plus)
        } else {
            (minus, plus, Branch::Minus)
        };
    Ok(Fix {
        position,
        mirror,
        branch,
        hdop: hdop(&position, &p1, dz1, &p2, dz2),
        separation: (plus - minus).norm(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v2(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    #[test]
    fn projection_by_hand() {
        // 5-4-3 triangle
        assert!((horizontal_range(5.0, 3.0).unwrap() - 4.0).abs() < 1e-12);
        assert_eq!(
            horizontal_range(2.0, 3.0),
            Err(GeometryError::RangeBelowDepth {
                range: 2.0,
                dz: 3.0
            })
        );
        assert!(matches!(
            horizontal_range(-1.0, 0.0),
            Err(GeometryError::InvalidInput { .. })
        ));
    }

    #[test]
    fn intersection_by_hand_both_branches() {
        // buoys at (0,0) and (100,0); vehicle at (30, 40) or (30, −40):
        // r1 = 50, r2 = √(70² + 40²) = √6500.
        let p1 = v2(0.0, 0.0);
        let p2 = v2(100.0, 0.0);
        let [plus, minus] = intersections(&p1, 50.0, &p2, 6500f64.sqrt()).unwrap();
        // U_d = [1, 0], U⊥ = [0, −1]: the + branch is y = −40.
        assert!((plus - v2(30.0, -40.0)).norm() < 1e-9, "{plus}");
        assert!((minus - v2(30.0, 40.0)).norm() < 1e-9, "{minus}");
    }

    #[test]
    fn intersection_rotated_baseline_by_hand() {
        // buoys at (10,10) and (10,110) (baseline along +y); vehicle at (−20, 50):
        // r1 = √(30² + 40²) = 50, r2 = √(30² + 60²) = √4500. U_d = [0,1], U⊥ = [1, 0].
        let p1 = v2(10.0, 10.0);
        let p2 = v2(10.0, 110.0);
        let [plus, minus] = intersections(&p1, 50.0, &p2, 4500f64.sqrt()).unwrap();
        assert!((plus - v2(40.0, 50.0)).norm() < 1e-9, "{plus}");
        assert!((minus - v2(-20.0, 50.0)).norm() < 1e-9, "{minus}");
    }

    #[test]
    fn fix_projects_depth_and_resolves_against_reference() {
        let b1 = Vector3::new(0.0, 0.0, 0.0);
        let b2 = Vector3::new(100.0, 0.0, 0.0);
        let truth = Vector3::new(30.0, 40.0, 15.0);
        let r1 = (truth - b1).norm();
        let r2 = (truth - b2).norm();
        let f = slant_range_fix(&b1, r1, &b2, r2, 15.0, &v2(25.0, 35.0)).unwrap();
        assert!((f.position - truth.xy()).norm() < 1e-9);
        assert_eq!(f.branch, Branch::Minus);
        assert!((f.mirror - v2(30.0, -40.0)).norm() < 1e-9);
        let g = slant_range_fix(&b1, r1, &b2, r2, 15.0, &v2(25.0, -35.0)).unwrap();
        assert_eq!(g.branch, Branch::Plus);
        assert!((g.position - v2(30.0, -40.0)).norm() < 1e-9);
    }

    #[test]
    fn crossing_the_baseline_follows_the_reference() {
        // The vehicle crosses the baseline y = 0 going north-to-south at x = 40; the reference
        // is the truth one step earlier (as the filter's prediction would be).
        let b1 = Vector3::new(0.0, 0.0, 0.0);
        let b2 = Vector3::new(100.0, 0.0, 0.0);
        let mut prev = v2(40.0, 5.0);
        let mut rejected = 0;
        for k in 0..=100 {
            let y = 5.0 - 0.1 * k as f64;
            let truth = Vector3::new(40.0, y, 12.0);
            let r1 = (truth - b1).norm();
            let r2 = (truth - b2).norm();
            match slant_range_fix(&b1, r1, &b2, r2, 12.0, &prev) {
                Ok(f) => {
                    // the mirror image is ambiguous only up to |y|; choose right when |y| > step
                    assert!(
                        (f.position - truth.xy()).norm() < 1e-6 + 2.0 * y.abs().min(0.06),
                        "k={k}: {} vs {}",
                        f.position,
                        truth.xy()
                    );
                    assert!(f.hdop >= 1.0);
                    prev = truth.xy();
                }
                Err(GeometryError::NoIntersection { .. }) => {
                    rejected += 1;
                    prev = truth.xy();
                }
                Err(e) => panic!("unexpected {e}"),
            }
        }
        assert!(rejected <= 1);
    }

    #[test]
    fn hdop_by_hand_and_on_the_baseline() {
        // vehicle at (50, 50) with surface buoys at (0,0) and (100,0), no depth: bearings
        // at ±45° → β = 90°, ε = 0: HDOP = √2.
        let h = hdop(&v2(50.0, 50.0), &v2(0.0, 0.0), 0.0, &v2(100.0, 0.0), 0.0);
        assert!((h - 2f64.sqrt()).abs() < 1e-12);
        // with depth 50: the elevation to each buoy has cos ε = √5000/√7500
        let h = hdop(&v2(50.0, 50.0), &v2(0.0, 0.0), 50.0, &v2(100.0, 0.0), 50.0);
        let sec2: f64 = 7500.0 / 5000.0;
        assert!((h - (2.0 * sec2).sqrt()).abs() < 1e-12);
        // on the baseline the bearings are antiparallel
        let h = hdop(&v2(50.0, 0.0), &v2(0.0, 0.0), 10.0, &v2(100.0, 0.0), 10.0);
        assert_eq!(h, HDOP_CAP);
    }

    #[test]
    fn degenerate_cases_have_their_rejection() {
        let p = v2(3.0, 4.0);
        assert!(matches!(
            intersections(&p, 5.0, &p, 5.0),
            Err(GeometryError::DegenerateBaseline { .. })
        ));
        assert!(matches!(
            intersections(&v2(0.0, 0.0), 10.0, &v2(100.0, 0.0), 10.0),
            Err(GeometryError::NoIntersection { cos_alpha }) if cos_alpha > 1.0
        ));
        assert!(matches!(
            intersections(&v2(0.0, 0.0), 1.0, &v2(100.0, 0.0), 200.0),
            Err(GeometryError::NoIntersection { cos_alpha }) if cos_alpha < -1.0
        ));
        assert!(matches!(
            intersections(&v2(0.0, f64::NAN), 1.0, &v2(100.0, 0.0), 200.0),
            Err(GeometryError::InvalidInput { .. })
        ));
        let b = Vector3::new(0.0, 0.0, 0.0);
        let c = Vector3::new(100.0, 0.0, 0.0);
        assert!(matches!(
            slant_range_fix(&b, 5.0, &c, 100.0, 20.0, &v2(0.0, 0.0)),
            Err(GeometryError::RangeBelowDepth { .. })
        ));
        // under buoy 1
        let [a, bb] = intersections(&v2(0.0, 0.0), 0.0, &v2(100.0, 0.0), 100.0).unwrap();
        assert_eq!(a, bb);
    }

    proptest! {
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(29), ..ProptestConfig::default() })]
        #[test]
        fn never_nan(
            b1x in -1e4f64..1e4, b1y in -1e4f64..1e4, b1z in -5f64..5.0,
            b2x in -1e4f64..1e4, b2y in -1e4f64..1e4, b2z in -5f64..5.0,
            r1 in -10f64..2e4, r2 in -10f64..2e4, z in -10f64..500.0,
            rx in -1e4f64..1e4, ry in -1e4f64..1e4, same in proptest::bool::ANY,
        ) {
            let b1 = Vector3::new(b1x, b1y, b1z);
            let b2 = if same { b1 } else { Vector3::new(b2x, b2y, b2z) };
            match slant_range_fix(&b1, r1, &b2, r2, z, &v2(rx, ry)) {
                Ok(f) => {
                    prop_assert!(f.position.iter().all(|v| v.is_finite()));
                    prop_assert!(f.mirror.iter().all(|v| v.is_finite()));
                    prop_assert!(f.hdop.is_finite() && f.hdop > 0.0);
                    prop_assert!(f.separation.is_finite());
                    // the chosen point reproduces both slant ranges
                    let p = Vector3::new(f.position.x, f.position.y, z);
                    let tol = 1e-6 * (1.0 + r1.abs() + r2.abs());
                    prop_assert!(((p - b1).norm() - r1).abs() < tol);
                    prop_assert!(((p - b2).norm() - r2).abs() < tol);
                }
                Err(GeometryError::RangeBelowDepth { range, dz }) => {
                    prop_assert!(range.is_finite() && dz.is_finite())
                }
                Err(GeometryError::NoIntersection { cos_alpha }) => {
                    prop_assert!(!cos_alpha.is_nan())
                }
                Err(GeometryError::DegenerateBaseline { d }) => prop_assert!(!d.is_nan()),
                Err(GeometryError::InvalidInput { value }) => prop_assert!(value < 0.0),
            }
        }

        #[test]
        fn random_truth_is_recovered(
            x in -300f64..300.0, y in -300f64..300.0, z in 0f64..50.0,
            d in 10f64..300.0, ang in 0f64..6.2,
        ) {
            let b1 = Vector3::new(0.0, 0.0, 0.0);
            let b2 = Vector3::new(d * ang.cos(), d * ang.sin(), 0.0);
            let truth = Vector3::new(x, y, z);
            let f = slant_range_fix(&b1, (truth - b1).norm(), &b2, (truth - b2).norm(), z, &truth.xy());
            // with an exact reference the true point is always chosen (if it is resolvable)
            if let Ok(f) = f {
                prop_assert!((f.position - truth.xy()).norm() < 1e-4 * (1.0 + f.hdop));
            }
        }
    }
}
