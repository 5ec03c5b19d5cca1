//! The MMT-300 AUV as a 6-DOF Fossen model: eqs. (1)–(22) and Tables 3–4 of the paper, with
//! the ERRATA fixes.
//!
//! CONTRACT (other modules rely on these signatures; the owner of this module fills the
//! bodies and may add submodules, but keeps these):
//! - [`VehicleParams`]: every physical parameter, serde (scenario `[vehicle]` section,
//!   `#[serde(default, deny_unknown_fields)]`, defaults = MMT-300 of Table 3).
//! - [`Vehicle::new`], [`Vehicle::mmt300`], [`Vehicle::thrust`], [`Vehicle::derivative`],
//!   [`Vehicle::rk4_step`].

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::state::State12;

/// Physical parameters of the vehicle (Table 3, eqs. 15, 18–20) and of the water.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleParams {
    /// Mass m, kg.
    pub mass: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self { mass: 150.0 }
    }
}

/// The vehicle model with its constant matrices precomputed (M, M⁻¹, thruster geometry).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vehicle {
    /// The parameters this model was built from.
    pub params: VehicleParams,
}

impl Vehicle {
    /// Builds the model from parameters.
    pub fn new(params: VehicleParams) -> Self {
        Self { params }
    }

    /// The MMT-300 of Table 3.
    pub fn mmt300() -> Self {
        Self::new(VehicleParams::default())
    }

    /// Body-frame forces and moments τ = T(code)·u, eqs. (4), (8)–(11), for the six thruster
    /// codes in [-128, 128] (full load u = 1).
    pub fn thrust(&self, _codes: &[f64; 6]) -> Vector6<f64> {
        todo!("vehicle model owner")
    }

    /// ẋ of eq. (6) for state x = [η; ν], control forces τ (body) and the water current
    /// (NED, m/s) acting on the hull.
    pub fn derivative(
        &self,
        _x: &State12,
        _tau: &Vector6<f64>,
        _current_ned: &Vector3<f64>,
    ) -> State12 {
        todo!("vehicle model owner")
    }

    /// One fixed-step RK4 step of eq. (6) over `dt` seconds with τ and current held.
    pub fn rk4_step(
        &self,
        _x: &State12,
        _tau: &Vector6<f64>,
        _current_ned: &Vector3<f64>,
        _dt: f64,
    ) -> State12 {
        todo!("vehicle model owner")
    }
}
