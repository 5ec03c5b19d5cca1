//! The three-axis inertial channels: IMU integrated velocity (eq. 24), attitude (eq. 25 as
//! read as an AHRS output of φ θ ψ: the paper calls it a gyro that outputs Euler angles) and gyro angular rate. Each is
//! truth + white noise + 1st-order Gauss–Markov bias.

use crate::normal::standard_normal;
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::config::Vec3ChannelConfig;
use super::gauss_markov::GaussMarkov3;
use super::hold::SampleClock;
use crate::angle::wrap_pi;

/// ṽ = v + w + b with w ~ N(0, σ²) and b a Gauss–Markov process, per axis (eqs. 24–25).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Vec3Channel {
    /// The sample schedule.
    pub clock: SampleClock,
    rng: ChaCha8Rng,
    sigma: f64,
    bias: GaussMarkov3,
}

impl Vec3Channel {
    /// A channel drawing from its own RNG stream; the bias starts stationary.
    pub fn new(config: &Vec3ChannelConfig, mut rng: ChaCha8Rng) -> Self {
        let clock = SampleClock::new(config.rate);
        let bias = GaussMarkov3::new(config.bias_sigma, config.bias_tau, clock.period(), &mut rng);
        Self {
            clock,
            rng,
            sigma: config.sigma,
            bias,
        }
    }

    /// One sample of `truth` (bias stepped by one sample interval, then white noise added).
    pub fn sample(&mut self, truth: &Vector3<f64>) -> Vector3<f64> {
        self.sample_inline(truth)
    }

    /// [`Self::sample`] always inlined (`INLINE`) or as the call the compiler chooses.
    #[inline(always)]
    pub(crate) fn sample_with<const INLINE: bool>(&mut self, truth: &Vector3<f64>) -> Vector3<f64> {
        if INLINE {
            self.sample_inline(truth)
        } else {
            self.sample(truth)
        }
    }

    /// The body of [`Self::sample`].
    #[inline(always)]
    fn sample_inline(&mut self, truth: &Vector3<f64>) -> Vector3<f64> {
        let b = self.bias.step(&mut self.rng);
        let mut y = *truth + b;
        for i in 0..3 {
            let w: f64 = standard_normal(&mut self.rng);
            y[i] += self.sigma * w;
        }
        y
    }

    /// The bias now (truth for tests and for filters that estimate it).
    pub fn bias(&self) -> Vector3<f64> {
        self.bias.value()
    }
}

/// An attitude sample with roll and heading wrapped to (−π, π] (pitch is left as is: it
/// lives in [−π/2, π/2] and noise must not fold it).
pub fn wrap_attitude(mut a: Vector3<f64>) -> Vector3<f64> {
    a[0] = wrap_pi(a[0]);
    a[2] = wrap_pi(a[2]);
    a
}
