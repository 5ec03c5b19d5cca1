//! Angle wrapping: the one convention every crate uses for roll, heading and angle
//! differences.

use std::f64::consts::{PI, TAU};

/// Wraps an angle to the half-open interval (−π, π]: −π maps to π, an angle already inside
/// is returned unchanged (bit for bit), and NaN or ±∞ gives NaN.
///
/// ```
/// use auvnav_model::angle::wrap_pi;
/// use std::f64::consts::PI;
/// assert_eq!(wrap_pi(0.3), 0.3);
/// assert_eq!(wrap_pi(-PI), PI);
/// assert!((wrap_pi(1.5 * PI) + 0.5 * PI).abs() < 1e-12);
/// assert!(wrap_pi(f64::INFINITY).is_nan());
/// ```
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let r = a - TAU * ((a + PI) / TAU).floor();
    if r <= -PI {
        r + TAU
    } else if r > PI {
        r - TAU
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_is_half_open_minus_pi_to_pi() {
        assert_eq!(wrap_pi(PI), PI);
        assert_eq!(wrap_pi(-PI), PI);
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-3.5 * PI) - 0.5 * PI).abs() < 1e-12);
        assert!((wrap_pi(-7.0) - (-7.0 + TAU)).abs() < 1e-12);
        for i in -2000..2000 {
            let a = i as f64 * 0.0137;
            let w = wrap_pi(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            let turns = (a - w) / TAU;
            assert!((turns - turns.round()).abs() < 1e-9, "{a} -> {w}");
        }
        assert!(wrap_pi(f64::NAN).is_nan());
        assert!(wrap_pi(f64::NEG_INFINITY).is_nan());
    }
}
