//! Waypoint controller (heading, depth, surge) turning a target point into thruster codes, so
//! the "moves to a predetermined point" mission of section 4 can be flown.
//!
//! CONTRACT: [`ControllerConfig`] (scenario `[controller]`, serde default + deny_unknown_fields),
//! [`WaypointController::new`], [`WaypointController::codes`].

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::state::State12;

/// Gains and limits of the waypoint controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {}

/// A heading/depth/surge controller with its integrator state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaypointController {
    /// Its configuration.
    pub config: ControllerConfig,
}

impl WaypointController {
    /// A controller with zeroed internal state.
    pub fn new(config: ControllerConfig) -> Self {
        Self { config }
    }

    /// Thruster codes in [-128, 128] for the six thrusters of Table 4 that steer the vehicle at
    /// true (or estimated) state `x` toward `target` (NED, m); `dt` is the time since the last call.
    pub fn codes(&mut self, _x: &State12, _target: &Vector3<f64>, _dt: f64) -> [f64; 6] {
        todo!("vehicle model owner")
    }
}
