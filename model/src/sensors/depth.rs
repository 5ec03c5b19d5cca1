//! Pressure depth sensor, eq. (26): z̃ = z + w_z.

use crate::normal::standard_normal;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::config::DepthConfig;
use super::hold::SampleClock;

/// The depth channel.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DepthChannel {
    /// The sample schedule.
    pub clock: SampleClock,
    rng: ChaCha8Rng,
    sigma: f64,
}

impl DepthChannel {
    /// A depth sensor on its own RNG stream.
    pub fn new(config: &DepthConfig, rng: ChaCha8Rng) -> Self {
        Self {
            clock: SampleClock::new(config.rate),
            rng,
            sigma: config.sigma,
        }
    }

    /// One sample of true depth `z` (m, positive down).
    pub fn sample(&mut self, z: f64) -> f64 {
        let w: f64 = standard_normal(&mut self.rng);
        z + self.sigma * w
    }
}
