#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// Safe Rust throughout, except the calls of the AVX and AVX2 copies after their run-time CPU
// checks: `simd::with_avx` (the simulator's kernels and the NEES lanes), `nav::update::with_avx2`
// and the filter's AVX2 kernels, and the thrust curve's hand-written AVX intrinsics
// (`vehicle::thrusters`), each with its own narrow `allow` and a SAFETY comment.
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
pub(crate) mod simd;
pub mod state;
pub mod stepper;
pub mod validate;
pub mod vehicle;

pub use channel::{Channel, PerChannel};
pub use measurement::{Measurement, MeasurementKind};
pub use state::{Cov12, State12};
