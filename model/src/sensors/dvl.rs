//! Doppler velocity log, eq. (27): body u, v (and w when configured) + white noise.

use crate::normal::standard_normal;
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::config::DvlConfig;
use super::hold::SampleClock;
use crate::measurement::MeasurementKind;

/// The DVL channel.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DvlChannel {
    /// The sample schedule.
    pub clock: SampleClock,
    rng: ChaCha8Rng,
    sigma: f64,
    heave: bool,
}

impl DvlChannel {
    /// A DVL on its own RNG stream.
    pub fn new(config: &DvlConfig, rng: ChaCha8Rng) -> Self {
        Self {
            clock: SampleClock::new(config.rate),
            rng,
            sigma: config.sigma,
            heave: config.heave,
        }
    }

    /// One sample of the body velocity `v` (u, v, w). Three normals are drawn even without
    /// heave so switching w on or off does not reshuffle u and v.
    pub fn sample(&mut self, v: &Vector3<f64>) -> MeasurementKind {
        self.sample_inline(v)
    }

    /// [`Self::sample`] always inlined (`INLINE`) or as the call the compiler chooses.
    #[inline(always)]
    pub(crate) fn sample_with<const INLINE: bool>(&mut self, v: &Vector3<f64>) -> MeasurementKind {
        if INLINE {
            self.sample_inline(v)
        } else {
            self.sample(v)
        }
    }

    /// The body of [`Self::sample`].
    #[inline(always)]
    fn sample_inline(&mut self, v: &Vector3<f64>) -> MeasurementKind {
        let mut n = [0.0; 3];
        for x in &mut n {
            *x = standard_normal(&mut self.rng);
        }
        MeasurementKind::Dvl {
            u: v[0] + self.sigma * n[0],
            v: v[1] + self.sigma * n[1],
            w: self.heave.then(|| v[2] + self.sigma * n[2]),
        }
    }
}
