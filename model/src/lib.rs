//! auvnav-model: the MMT-300 AUV as a 6-DOF Fossen model, drifting surface buoys, the
//! navigation sensors, mission simulation, and the navigation filter of
//! Kramar, Kabanov & Dementiev, *J. Mar. Sci. Eng.* 2023, 11, 1847.
//!
//! Nothing here performs I/O or knows about FMI or MAVLink: the `fmu` and `mavlink-bridge`
//! crates translate between this crate and the outside world.
//!
//! Conventions: SI units and radians, NED local frame, FRD body frame (SNAME notation), f64.

#![warn(missing_docs)]

pub mod buoy;
pub mod controller;
pub mod measurement;
pub mod metrics;
pub mod mission;
pub mod nav;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod state;
pub mod stepper;
pub mod vehicle;

pub use measurement::{Measurement, MeasurementKind};
pub use state::{Cov12, State12};
