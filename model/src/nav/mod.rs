//! Navigation: slant-range fix (eqs. 29–31), maximum-ratio combining (eqs. 35–36) and the
//! extended Kalman filter (eqs. 32–37) in the paper's mode and a tightly coupled default mode.
//!
//! CONTRACT (used unchanged by the FMU and the MAVLink bridge): [`NavConfig`] (scenario
//! `[filter]`, serde default + deny_unknown_fields), [`FilterMode`], [`Navigator`] (Clone +
//! Serialize + Deserialize) with `new`, `push`, `predict_to`, `estimate`; [`Estimate`],
//! [`Health`], [`Rejection`].

use serde::{Deserialize, Serialize};

use crate::measurement::Measurement;
use crate::state::{Cov12, State12};

/// Which filter design runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FilterMode {
    /// The article's loosely coupled design: two-circle fix + MRC velocity → 12-D measurement,
    /// C = I, P0 = I, Q = 0, R of eq. (37).
    Paper,
    /// Tightly coupled: each slant range fused as a gated scalar update, Q > 0, bias states.
    #[default]
    Tight,
}

/// Filter tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct NavConfig {
    /// Filter design.
    pub mode: FilterMode,
}

/// State, covariance and health at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Time, s.
    pub t: f64,
    /// [η; ν] estimate.
    pub state: State12,
    /// Covariance of `state`.
    pub covariance: Cov12,
    /// Health summary.
    pub health: Health,
}

/// Health of the navigation solution.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Health {
    /// Measurements accepted.
    pub accepted: u64,
    /// Measurements rejected.
    pub rejected: u64,
}

/// Why a measurement was not fused. The state is unchanged whenever one is returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Rejection {
    /// A NaN or infinite value.
    #[error("{channel}: non-finite value")]
    NonFinite {
        /// Channel name.
        channel: &'static str,
    },
    /// A timestamp before the filter's time.
    #[error("timestamp {t} s is before the filter time {now} s")]
    OutOfOrder {
        /// Measurement time.
        t: f64,
        /// Filter time.
        now: f64,
    },
}

/// The navigation filter.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Navigator {
    estimate: Estimate,
}

impl Navigator {
    /// A navigator starting at time `t0` from the initial guess `x0` (x̂0 of eq. 37).
    pub fn new(_config: &NavConfig, _x0: &State12, _t0: f64) -> Self {
        todo!("navigation owner")
    }

    /// Predicts to the measurement's time and fuses it, or rejects it with a reason.
    pub fn push(&mut self, _m: &Measurement) -> Result<(), Rejection> {
        todo!("navigation owner")
    }

    /// Predicts the state to time `t` without fusing anything.
    pub fn predict_to(&mut self, _t: f64) -> Result<(), Rejection> {
        todo!("navigation owner")
    }

    /// The current estimate.
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }
}
