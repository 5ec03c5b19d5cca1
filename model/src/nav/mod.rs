//! Navigation: slant-range fix (eqs. 29–31), maximum-ratio combining (eqs. 35–36) and the
//! extended Kalman filter (eqs. 32–37) in the paper's mode and a tightly coupled default mode.
//!
//! CONTRACT (used unchanged by the FMU and the MAVLink bridge): [`NavConfig`] (scenario
//! `[filter]`, serde default + deny_unknown_fields, [`NavConfig::validate`] → [`ConfigError`](crate::validate::ConfigError)),
//! [`FilterMode`], [`Navigator`] (Clone + Serialize + Deserialize; a restored copy continues
//! bit-identically) with `new`, `push`, `predict_to`, `estimate`; [`Estimate`], [`Health`],
//! [`Rejection`]. `push` returns a [`Fused`] describing what the measurement did.
//!
//! Submodules, one job each: [`chi2`] (normal and χ² quantiles, the innovation gate), [`geometry`] (the two-circle fix, HDOP), [`mrc`] (eqs. 35–36),
//! [`process`] (the shared process model, its Jacobian and covariance prediction),
//! [`process_noise`] (the default mode's process noise on ν from the commanded thrust), [`covariance`]
//! (a P that keeps its caps' verdict, both modes), [`update`]
//! (the shared gated Joseph-form update), [`paper`] and [`tight`] (the two modes),
//! [`config`], and the [`Navigator`] that ties them together.

// NaN-aware comparisons (`!(x > 0.0)` is true for NaN) are deliberate throughout: a NaN must
// fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod chi2;
pub mod config;
pub mod covariance;
pub mod geometry;
pub mod health;
pub mod history;
pub mod mismatch;
pub mod mrc;
pub mod navigator;
pub mod paper;
#[allow(
    unsafe_code,
    reason = "the AVX2 build of the covariance prediction, called after a run-time CPU check"
)]
pub mod process;
pub mod process_noise;
pub mod smoother;
pub mod tight;
#[allow(
    unsafe_code,
    reason = "the AVX2 build of the Joseph update, called after a run-time CPU check"
)]
pub mod update;

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

pub use config::{FilterMode, NavConfig, ProcessKind, MAX_BUOYS};
pub use covariance::Covariance;
pub use geometry::{Branch, GeometryError};
pub use health::Divergence;
pub use navigator::Navigator;
pub use smoother::{Recorder, Smoothed, Smoother};

use crate::channel::{Channel, PerChannel};
use crate::state::State12;

/// Sensor biases estimated by the default mode (zero in paper mode).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Biases {
    /// IMU velocity channel bias, m/s (eq. 24).
    pub imu_velocity: Vector3<f64>,
    /// Attitude channel bias, rad (eq. 25).
    pub attitude: Vector3<f64>,
    /// Gyro (angular-rate) bias on p, q, r, rad/s (default-mode states; the paper's gyro
    /// has no bias model).
    pub angular_rate: Vector3<f64>,
    /// Relative slant-range scale error (sound speed), dimensionless.
    pub range_scale: f64,
    /// Estimated water current at the vehicle, NED m/s (down: the vertical-current state,
    /// zero while that is off).
    pub current: Vector3<f64>,
    /// Estimated surface current that drives the buoys, NED m/s (down zero; default mode).
    pub surface_current: Vector3<f64>,
    /// Estimated horizontal positions of the buoys with states (NED m; `None` before a
    /// buoy's first fix, and for buoys without states).
    pub buoys: [Option<Vector2<f64>>; tight::BUOY_STATES],
    /// Estimated additive range bias per buoy with states, m (eq. 28).
    pub range_bias: [f64; tight::BUOY_STATES],
}

/// State, covariance and health at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Time, s.
    pub t: f64,
    /// [η; ν] estimate.
    pub state: State12,
    /// Covariance of `state`: read through `Deref` as the [`Cov12`](crate::state::Cov12); written only through
    /// [`Covariance`]'s methods (paper mode's P is this one, and keeps its caps' verdict
    /// here: `paper` module docs). Serialized as the bare matrix.
    pub covariance: Covariance<12>,
    /// Health summary.
    pub health: Health,
    /// Estimated sensor biases.
    pub biases: Biases,
}

/// Rejections counted by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReasonCounts {
    /// NaN or infinite values.
    pub non_finite: u64,
    /// Timestamps before the filter time.
    pub out_of_order: u64,
    /// Ranges to an unknown buoy.
    pub unknown_buoy: u64,
    /// Negative ranges.
    pub negative_range: u64,
    /// Innovations outside the χ² gate.
    pub gated: u64,
    /// Two-circle fixes that could not be computed (paper mode, re-initialisation).
    pub geometry: u64,
    /// Numerically refused updates (non-positive innovation variance or posterior variance).
    pub refused: u64,
}

/// Health of the navigation solution.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Health {
    /// Measurements accepted (fused, held for fusion, or stored as inputs).
    pub accepted: u64,
    /// Measurements rejected.
    pub rejected: u64,
    /// Accepted per channel.
    pub accepted_by_channel: PerChannel<u64>,
    /// Rejected per channel.
    pub rejected_by_channel: PerChannel<u64>,
    /// Rejected per reason.
    pub rejected_by_reason: ReasonCounts,
    /// Seconds since the last accepted range per buoy (`None`: never heard).
    pub since_range: [Option<f64>; MAX_BUOYS],
    /// Ranges rejected in a row (default mode): at `reinit_after` the position is re-initialised.
    pub consecutive_range_rejections: u32,
    /// Controlled position re-initialisations from a two-circle fix.
    pub reinitialisations: u64,
    /// Buoy states re-initialised from their broadcast position after a run of their ranges
    /// was gated while another buoy's fitted (also counted in `reinitialisations`).
    pub buoy_resets: u64,
    /// False when degraded: a known buoy unheard for longer than `stale_range`, a run of
    /// rejected ranges, or a divergence verdict.
    pub ok: bool,
    /// Mean NIS per degree of freedom over the last `health_window` seconds (gated
    /// innovations included, capped), 0 before any update.
    pub windowed_nis: f64,
    /// The same over the slant ranges and buoy fixes alone (gated ones capped at the gate's
    /// level), 0 before any: what [`Divergence::RangeNis`] judges.
    pub windowed_range_nis: f64,
    /// The divergence verdict: true while the monitor finds the solution diverging.
    pub diverging: bool,
    /// Why, while `diverging`.
    pub divergence: Option<Divergence>,
    /// Re-initialisations triggered by the divergence verdict (also counted in
    /// `reinitialisations`).
    pub divergence_resets: u64,
}

/// What a fix did: the chosen branch of eq. (31) and its HDOP.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FixReport {
    /// Chosen horizontal position, NED m.
    pub position: Vector2<f64>,
    /// Chosen branch.
    pub branch: Branch,
    /// Horizontal dilution of precision.
    pub hdop: f64,
}

/// What an accepted measurement did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// Fused now.
    Fused,
    /// Held: waiting for its partner (MRC pairing, the second range of a fix).
    Held,
    /// Stored as a known input or buoy information; no update.
    Input,
    /// Triggered a controlled re-initialisation of the position from a two-circle fix.
    Reinitialised,
}

/// The Ok value of [`Navigator::push`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fused {
    /// The measurement's channel.
    pub channel: Channel,
    /// What happened.
    pub action: Action,
    /// Normalised innovation squared of the update, when one ran.
    pub nis: Option<f64>,
    /// Its degrees of freedom (0 when no update ran).
    pub dof: u8,
    /// The two-circle fix used, if any.
    pub fix: Option<FixReport>,
}

/// Why a measurement was not fused. Input errors (non-finite, out of order, unknown buoy,
/// negative range) leave the state unchanged; the others come after the prediction to the
/// measurement's time, and the update itself changed nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Rejection {
    /// A NaN or infinite value in a measurement (or its time stamp).
    #[error("{channel}: non-finite value")]
    NonFinite {
        /// The measurement's channel.
        channel: Channel,
    },
    /// A non-finite time given to [`Navigator::predict_to`].
    #[error("non-finite time {t} s")]
    NonFiniteTime {
        /// The time given.
        t: f64,
    },
    /// A timestamp before the filter's time.
    #[error("timestamp {t} s is before the filter time {now} s")]
    OutOfOrder {
        /// Measurement time.
        t: f64,
        /// Filter time.
        now: f64,
    },
    /// A range or fix from a buoy index the configuration does not know.
    #[error("buoy {buoy} is unknown (configured buoys: {buoys})")]
    UnknownBuoy {
        /// Buoy index received.
        buoy: usize,
        /// Number of configured buoys.
        buoys: usize,
    },
    /// A negative slant range.
    #[error("negative slant range {range} m to buoy {buoy}")]
    NegativeRange {
        /// Buoy index.
        buoy: usize,
        /// The range, m.
        range: f64,
    },
    /// The innovation fell outside the χ² gate.
    #[error("{channel}: NIS {nis:.3} above the gate {threshold:.3}")]
    Gated {
        /// The measurement's channel.
        channel: Channel,
        /// Normalised innovation squared.
        nis: f64,
        /// Gate threshold.
        threshold: f64,
    },
    /// The two-circle fix failed.
    #[error("slant-range fix: {0}")]
    Geometry(#[from] GeometryError),
    /// The update would have made the covariance invalid.
    #[error("{channel}: update refused (non-positive variance)")]
    Refused {
        /// The measurement's channel.
        channel: Channel,
    },
}

impl Rejection {
    /// The counter this rejection increments.
    fn count(&self, c: &mut ReasonCounts) {
        match self {
            Rejection::NonFinite { .. } | Rejection::NonFiniteTime { .. } => c.non_finite += 1,
            Rejection::OutOfOrder { .. } => c.out_of_order += 1,
            Rejection::UnknownBuoy { .. } => c.unknown_buoy += 1,
            Rejection::NegativeRange { .. } => c.negative_range += 1,
            Rejection::Gated { .. } => c.gated += 1,
            Rejection::Geometry(_) => c.geometry += 1,
            Rejection::Refused { .. } => c.refused += 1,
        }
    }
}

#[cfg(test)]
mod tests;
