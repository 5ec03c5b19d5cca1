//! Maximum-ratio combining of two noisy channels measuring the same quantity, eqs. (35)–(36):
//! s = (σ_y² s_x + σ_x² s_y)/(σ_x² + σ_y²), the inverse-variance weighted mean. Its variance,
//! σ_x² σ_y²/(σ_x² + σ_y²), is returned as well so the filter can use it when it wants to.
//!
//! A channel that has no sample at this instant is `None`; the other passes through with its
//! own variance.

use serde::{Deserialize, Serialize};

/// One combined value and the variance it carries.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Combined {
    /// The combined value.
    pub value: f64,
    /// Its variance under the channels' noise models.
    pub variance: f64,
    /// How many channels contributed (1 or 2).
    pub channels: u8,
}

/// Eq. (35) for channel x (variance `var_x`) and channel y (variance `var_y`); either sample
/// may be missing. Returns `None` when both are missing. Variances must be positive (the
/// configuration validates this); a non-positive variance makes its channel dominate.
pub fn combine(x: Option<f64>, var_x: f64, y: Option<f64>, var_y: f64) -> Option<Combined> {
    match (x, y) {
        (Some(sx), Some(sy)) => {
            let total = var_x + var_y;
            if !(total > 0.0) {
                return Some(Combined {
                    value: 0.5 * (sx + sy),
                    variance: 0.0,
                    channels: 2,
                });
            }
            Some(Combined {
                value: (var_y * sx + var_x * sy) / total, // eq. (35)
                variance: var_x * var_y / total,
                channels: 2,
            })
        }
        (Some(sx), None) => Some(Combined {
            value: sx,
            variance: var_x,
            channels: 1,
        }),
        (None, Some(sy)) => Some(Combined {
            value: sy,
            variance: var_y,
            channels: 1,
        }),
        (None, None) => None,
    }
}

/// Eq. (36): the IMU velocity channel combined with the DVL channel, component by component
/// (u, v, and w when both report it), with σ²_IMU and σ²_DVL from the configuration.
pub fn combine_velocity(
    imu: Option<[f64; 3]>,
    var_imu: f64,
    dvl: Option<[Option<f64>; 3]>,
    var_dvl: f64,
) -> [Option<Combined>; 3] {
    let mut out = [None; 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = combine(imu.map(|v| v[i]), var_imu, dvl.and_then(|d| d[i]), var_dvl);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq36_by_hand() {
        // σ²_IMU = 0.04, σ²_DVL = 0.01, ũ_IMU = 1.10, ũ_DVL = 1.00:
        // ũ = (0.01·1.10 + 0.04·1.00)/(0.05) = (0.011 + 0.04)/0.05 = 1.02
        let c = combine(Some(1.10), 0.04, Some(1.00), 0.01).unwrap();
        assert!((c.value - 1.02).abs() < 1e-12);
        assert!((c.variance - 0.0004 / 0.05).abs() < 1e-15);
        assert_eq!(c.channels, 2);
        // equal variances: plain mean
        let c = combine(Some(2.0), 0.3, Some(4.0), 0.3).unwrap();
        assert!((c.value - 3.0).abs() < 1e-12);
    }

    #[test]
    fn one_channel_missing_passes_through() {
        let c = combine(None, 0.04, Some(0.7), 0.01).unwrap();
        assert_eq!((c.value, c.variance, c.channels), (0.7, 0.01, 1));
        let c = combine(Some(0.9), 0.04, None, 0.01).unwrap();
        assert_eq!((c.value, c.variance, c.channels), (0.9, 0.04, 1));
        assert!(combine(None, 1.0, None, 1.0).is_none());
    }

    #[test]
    fn velocity_components_and_missing_heave() {
        let out = combine_velocity(
            Some([1.1, 0.2, 0.05]),
            0.04,
            Some([Some(1.0), Some(0.1), None]),
            0.01,
        );
        assert!((out[0].unwrap().value - 1.02).abs() < 1e-12);
        // v: (0.01·0.2 + 0.04·0.1)/0.05 = (0.002 + 0.004)/0.05 = 0.12
        assert!((out[1].unwrap().value - 0.12).abs() < 1e-12);
        // w only from the IMU
        assert_eq!(out[2].unwrap().channels, 1);
        assert_eq!(out[2].unwrap().value, 0.05);
        let none = combine_velocity(None, 0.04, None, 0.01);
        assert!(none.iter().all(Option::is_none));
    }
}
