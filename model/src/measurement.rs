//! The one currency between every sensor source (simulator, FMU inputs, MAVLink decoder) and
//! the [`Navigator`](crate::nav::Navigator).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::channel::Channel;

/// A timestamped sensor sample. `t` is seconds on the navigator's monotonic clock.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    /// Sample time, s.
    pub t: f64,
    /// What was measured.
    pub kind: MeasurementKind,
}

/// One variant per sensor channel (section 2.5 of the paper; the gyro's rates are a channel of their own).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum MeasurementKind {
    /// IMU integrated-velocity channel, eq. (24): body [u v w], m/s (white noise + Markov bias).
    ImuVelocity(Vector3<f64>),
    /// Attitude (AHRS) channel, eq. (25) (the paper's "gyro" outputs Euler angles): [φ θ ψ], rad.
    Attitude(Vector3<f64>),
    /// Gyro angular-rate channel: body [p q r], rad/s.
    AngularRate(Vector3<f64>),
    /// Doppler velocity log, eq. (27): body u, v, and w where the DVL reports it, m/s.
    Dvl {
        /// Surge, m/s.
        u: f64,
        /// Sway, m/s.
        v: f64,
        /// Heave, m/s, when configured.
        w: Option<f64>,
    },
    /// Pressure depth, eq. (26), m (positive down).
    Depth(f64),
    /// Slant range to buoy `buoy` (0-based), m, with the buoy's NED position as the buoy
    /// broadcast it in the ping (Figure 1c: positions embedded in the ping).
    ///
    /// Time of flight: [`Measurement::t`] is the *reception* time at the vehicle; `emitted` is
    /// the emission time at the buoy on the same (navigator) clock, and `buoy_position` is the
    /// buoy's position at emission. A one-way-travel-time range then satisfies
    /// `|p_vehicle(t) − buoy_position| = range` (with the range's own errors), the vehicle taken
    /// at reception and the buoy at emission. `emitted: None` is the instantaneous model: both
    /// positions at `t` (a source that does not know when the ping left the buoy).
    SlantRange {
        /// Buoy index, 0-based.
        buoy: usize,
        /// Measured slant range, m.
        range: f64,
        /// Buoy position (NED, m) reported with the ping: at emission when `emitted` is known.
        buoy_position: Vector3<f64>,
        /// Emission time at the buoy on the navigator clock, s (`≤ t`); `None` = instantaneous.
        emitted: Option<f64>,
    },
    /// A buoy's own GPS fix, NED m.
    BuoyFix {
        /// Buoy index, 0-based.
        buoy: usize,
        /// Position, NED m.
        position: Vector3<f64>,
    },
    /// Thruster control codes in [-128, 128] (eq. 9) as commanded: the filter's known input ū.
    ThrusterCodes([f64; 6]),
}

impl MeasurementKind {
    /// The channel this measurement belongs to.
    pub fn channel(&self) -> Channel {
        match self {
            MeasurementKind::ImuVelocity(_) => Channel::ImuVelocity,
            MeasurementKind::Attitude(_) => Channel::Attitude,
            MeasurementKind::AngularRate(_) => Channel::AngularRate,
            MeasurementKind::Dvl { .. } => Channel::Dvl,
            MeasurementKind::Depth(_) => Channel::Depth,
            MeasurementKind::SlantRange { .. } => Channel::SlantRange,
            MeasurementKind::BuoyFix { .. } => Channel::BuoyFix,
            MeasurementKind::ThrusterCodes(_) => Channel::ThrusterCodes,
        }
    }

    /// True when every number carried is finite.
    ///
    /// `#[inline]`: the sensors ask it of every sample they make (≈ 280 a simulated second),
    /// where the variant is known at the call site and the inlined match reduces to the
    /// variant's own checks; called, it cost ≈ 26 instructions a sample. `always`: a plain
    /// `#[inline]` was dropped by the optimiser in some builds (callgrind: still called).
    #[inline(always)]
    pub fn is_finite(&self) -> bool {
        let v3 = |v: &Vector3<f64>| crate::state::all_finite(v.as_slice());
        match self {
            MeasurementKind::ImuVelocity(v)
            | MeasurementKind::Attitude(v)
            | MeasurementKind::AngularRate(v) => v3(v),
            MeasurementKind::Dvl { u, v, w } => {
                u.is_finite() && v.is_finite() && w.is_none_or(f64::is_finite)
            }
            MeasurementKind::Depth(z) => z.is_finite(),
            MeasurementKind::SlantRange {
                range,
                buoy_position,
                emitted,
                ..
            } => range.is_finite() && v3(buoy_position) && emitted.is_none_or(f64::is_finite),
            MeasurementKind::BuoyFix { position, .. } => v3(position),
            MeasurementKind::ThrusterCodes(c) => crate::state::all_finite(c),
        }
    }
}
