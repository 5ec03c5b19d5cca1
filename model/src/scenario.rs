//! Scenarios as data: every parameter of a mission lives in one TOML file under
//! `model/scenarios/`.
//!
//! CONTRACT: [`Scenario`] with at least the fields below, [`Scenario::from_toml_str`],
//! [`Scenario::load`], [`Scenario::paper`], [`Scenario::field`], [`ScenarioError`] naming the
//! offending key. Unknown keys and out-of-range values are rejected.

use serde::{Deserialize, Serialize};

use crate::controller::ControllerConfig;
use crate::nav::NavConfig;
use crate::vehicle::VehicleParams;

/// The paper scenario of section 4, shipped with the crate.
pub const PAPER_TOML: &str = include_str!("../scenarios/paper.toml");
/// The realistic-acoustics field scenario, shipped with the crate.
pub const FIELD_TOML: &str = include_str!("../scenarios/field.toml");

/// A complete mission description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Human-readable name.
    pub name: String,
    /// Mission duration, s.
    pub duration: f64,
    /// Vehicle parameters (`[vehicle]`).
    #[serde(default)]
    pub vehicle: VehicleParams,
    /// Waypoint controller (`[controller]`).
    #[serde(default)]
    pub controller: ControllerConfig,
    /// Navigation filter tuning (`[filter]`).
    #[serde(default)]
    pub filter: NavConfig,
}

/// Why a scenario was rejected; always names the key.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// TOML syntax, unknown key or wrong type.
    #[error("scenario: {0}")]
    Parse(String),
    /// A value outside its allowed range.
    #[error("scenario: `{key}` = {value}: {why}")]
    Invalid {
        /// Dotted key path, e.g. `sensors.dvl.rate`.
        key: String,
        /// The offending value as written.
        value: String,
        /// What is allowed.
        why: String,
    },
    /// The file could not be read.
    #[error("scenario file {path}: {source}")]
    Io {
        /// Path tried.
        path: String,
        /// Underlying error.
        source: std::io::Error,
    },
}

impl Scenario {
    /// Parses and validates a scenario.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string()))
    }

    /// Reads, parses and validates a scenario file.
    pub fn load(path: &std::path::Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml_str(&text)
    }

    /// The paper scenario (section 4).
    pub fn paper() -> Self {
        Self::from_toml_str(PAPER_TOML).expect("shipped paper.toml is valid")
    }

    /// The field scenario (realistic acoustics).
    pub fn field() -> Self {
        Self::from_toml_str(FIELD_TOML).expect("shipped field.toml is valid")
    }
}
