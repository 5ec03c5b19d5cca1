//! Mission simulation: truth (vehicle + buoys) integrated with RK4 and the sensors sampled by
//! zero-order holds, emitted as a time-ordered [`Measurement`] stream.
//!
//! CONTRACT: [`Simulation`] (Clone + Serialize + Deserialize, so an FMU can snapshot it and
//! restore it bit-identically, RNG included), [`Truth`], and the methods below.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::measurement::Measurement;
use crate::scenario::Scenario;
use crate::state::State12;

/// The true state of the world at the simulation's current time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Time, s.
    pub t: f64,
    /// Vehicle state [η; ν].
    pub vehicle: State12,
    /// Buoy positions, NED m.
    pub buoys: Vec<Vector3<f64>>,
    /// Thruster codes applied.
    pub codes: [f64; 6],
}

/// A running mission: truth, sensors, controller, RNG.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Simulation {
    truth: Truth,
}

impl Simulation {
    /// Starts the scenario at t = 0 with the given seed.
    pub fn new(_scenario: &Scenario, _seed: u64) -> Self {
        todo!("simulation owner")
    }

    /// Current simulation time, s.
    pub fn time(&self) -> f64 {
        self.truth.t
    }

    /// The true state now.
    pub fn truth(&self) -> &Truth {
        &self.truth
    }

    /// Integrates to time `until` (s), pushing onto `out`, in time order, every measurement
    /// sampled in (now, until]. Never emits NaN.
    pub fn advance(&mut self, _until: f64, _out: &mut Vec<Measurement>) {
        todo!("simulation owner")
    }

    /// True once the scenario's duration has been simulated.
    pub fn finished(&self) -> bool {
        todo!("simulation owner")
    }

    /// Replaces the controller's thruster codes (None: the waypoint controller flies).
    pub fn set_thruster_override(&mut self, _codes: Option<[f64; 6]>) {
        todo!("simulation owner")
    }

    /// Moves the mission's target point (NED, m).
    pub fn set_target(&mut self, _target: Vector3<f64>) {
        todo!("simulation owner")
    }

    /// Sets the surface current (NED, m/s) that drives the buoys.
    pub fn set_surface_current(&mut self, _current: Vector3<f64>) {
        todo!("simulation owner")
    }
}
