#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// Safe Rust throughout, except the AVX and AVX2 builds of three kernels (`nav::process`,
// `nav::update`, `mission::nees`), which carry their own narrow `allow` and a SAFETY comment at
// each call.
#![deny(unsafe_code)]

pub mod angle;
pub mod buoy;
pub mod channel;
pub mod controller;
pub mod disturbance;
pub mod measurement;
pub mod metrics;
pub mod mission;
pub mod nav;
pub(crate) mod normal;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod state;
pub mod stepper;
pub mod validate;
pub mod vehicle;

pub use channel::{Channel, PerChannel};
pub use measurement::{Measurement, MeasurementKind};
pub use state::{Cov12, State12};
