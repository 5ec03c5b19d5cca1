//! The buoys' own GPS fixes (Table 6 "GPS", 1 Hz). The latest fix is also what each buoy
//! embeds in its acoustic ping (Figure 1c), so the range channel reads [`BuoyFixChannel::reported`].

use crate::normal::standard_normal;
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::hold::SampleClock;
use crate::buoy::BuoyConfig;
use crate::measurement::{Measurement, MeasurementKind};

/// GPS receivers of all buoys, sampled together.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BuoyFixChannel {
    /// The sample schedule.
    pub clock: SampleClock,
    rngs: Vec<ChaCha8Rng>,
    sigmas: Vec<f64>,
    reported: Vec<Vector3<f64>>,
}

impl BuoyFixChannel {
    /// One receiver per buoy, each on its own RNG stream. Each buoy starts with a fix taken at
    /// t = 0 (a buoy has a fix before the mission starts).
    pub fn new(
        rate: f64,
        buoys: &[BuoyConfig],
        truth: &[Vector3<f64>],
        mut rngs: Vec<ChaCha8Rng>,
    ) -> Self {
        let sigmas: Vec<f64> = buoys.iter().map(|b| b.fix_sigma).collect();
        let reported = truth
            .iter()
            .zip(rngs.iter_mut())
            .zip(&sigmas)
            .map(|((p, rng), s)| noisy(p, *s, rng))
            .collect();
        Self {
            clock: SampleClock::new(rate),
            rngs,
            sigmas,
            reported,
        }
    }

    /// Fixes at time `t` of every buoy not in an outage, pushed in buoy order. Noise is drawn
    /// for silent buoys too, so an outage does not reshuffle later fixes.
    pub fn sample(
        &mut self,
        t: f64,
        buoys: &[BuoyConfig],
        truth: &[Vector3<f64>],
        out: &mut Vec<Measurement>,
    ) {
        for (i, p) in truth.iter().enumerate() {
            let fix = noisy(p, self.sigmas[i], &mut self.rngs[i]);
            if buoys[i].silent_at(t) {
                continue;
            }
            self.reported[i] = fix;
            let kind = MeasurementKind::BuoyFix {
                buoy: i,
                position: fix,
            };
            if kind.is_finite() {
                out.push(Measurement { t, kind });
            }
        }
    }

    /// The latest fix of each buoy, as it would broadcast it.
    pub fn reported(&self) -> &[Vector3<f64>] {
        &self.reported
    }
}

/// p + σ·(n_x, n_y, 0): GPS noise on the horizontal axes only; a floating transducer's depth
/// is known.
fn noisy(p: &Vector3<f64>, sigma: f64, rng: &mut ChaCha8Rng) -> Vector3<f64> {
    let nx: f64 = standard_normal(rng);
    let ny: f64 = standard_normal(rng);
    Vector3::new(p.x + sigma * nx, p.y + sigma * ny, p.z)
}
