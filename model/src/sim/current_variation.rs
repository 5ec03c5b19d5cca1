//! The currents' slow variation at run time (`[current] variation`, see
//! [`CurrentConfig`](crate::scenario::CurrentConfig)).
//!
//! # The discrete-time model (exact; the truth is integrated on the grid t_n = n·h)
//!
//! **`"sinusoid"`**: both currents are c̄·f(t), f(t) = 1 + A·sin(2πt/T), evaluated at the
//! half-step times; deterministic, no draws.
//!
//! **`"gauss-markov"`**: each current is c(t) = c̄ + |c̄|·ε(t), |c̄| its horizontal speed and
//! ε = (ε_n, ε_e, 0) two independent unit-free first-order Gauss–Markov processes per current
//! (surface, at the vehicle: four in all) of stationary σ_ε = `variation_sigma` and
//! correlation time τ = `variation_tau`, so δ = |c̄|·ε has σ_δ = σ_ε·|c̄| m/s per horizontal
//! axis. Like the gust ([`crate::disturbance`]) each ε is discretised exactly on the half
//! step h/2 of the truth's step (the times s_k = k·h/2):
//!
//! ```text
//! ε_j[k+1] = a·ε_j[k] + σ_ε·√(1 − a²)·w_j[k],   a = exp(−h/(2τ)),   w_j[k] ~ N(0, 1) iid
//! ε_j[0] ~ N(0, σ_ε²)                             (started stationary)
//! ```
//!
//! and held over its half step: over the RK4 step from t_n the vehicle feels the current
//! of ε[2n] over [t_n, t_n + h/2) and of ε[2n + 1] over the second half, and the buoys drift
//! with the surface current of the same two half steps. The draws come from an RNG stream of
//! their own ([`CURRENT_VARIATION_STREAM`]), in the order surface north, surface east, vehicle
//! north, vehicle east at every half step, so the other streams' draws — and every scenario
//! without a Gauss–Markov variation — are bit for bit unchanged. The scale |c̄| is taken from
//! the current in force (an FMU's override of a current keeps ε and rescales δ with it).
//! Continuous-time limit: δ̇ = −δ/τ + √(2σ_δ²/τ)·ξ (power spectral density 2σ_δ²/τ; the
//! lowest-frequency level an estimator modelling δ as a random walk would use).

use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::scenario::CurrentConfig;
use crate::sensors::gauss_markov::GaussMarkov;
use crate::sensors::{self};

/// RNG stream of the currents' Gauss–Markov variation (the gust is 4000, the thrust noise
/// 4001, the sensors 1–6 and 1000–3999).
pub const CURRENT_VARIATION_STREAM: u64 = 4002;

/// The surface current and the current at the vehicle over one half step, NED m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Currents {
    /// The surface current (drives the buoys).
    pub surface: Vector3<f64>,
    /// The current at the vehicle, before the gust.
    pub vehicle: Vector3<f64>,
}

/// The currents' variation of a running truth.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CurrentVariationState {
    config: CurrentConfig,
    /// The Gauss–Markov part, when the scenario has one.
    gm: Option<GmVariation>,
}

/// ε of the surface current (north, east) and of the current at the vehicle (north, east).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct GmVariation {
    rng: ChaCha8Rng,
    /// ε at the middle t_n + h/2 of the truth's current step (drawn one half step ahead).
    eps: [GaussMarkov; 4],
    /// ε at the grid point t_n, held over the first half of the step.
    start: [f64; 4],
}

/// c̄ + |c̄|·(ε_n, ε_e, 0).
fn displaced(c: &Vector3<f64>, en: f64, ee: f64) -> Vector3<f64> {
    let speed = c.x.hypot(c.y);
    Vector3::new(c.x + speed * en, c.y + speed * ee, c.z)
}

impl CurrentVariationState {
    /// The variation of `config` for a truth stepped every `h` seconds, under `seed`: ε(0)
    /// and ε(1) are drawn here (the gust's convention). Nothing is drawn for a sinusoid.
    pub fn new(config: &CurrentConfig, h: f64, seed: u64) -> Self {
        let gm = config.gauss_markov().then(|| {
            let mut rng = sensors::rng(seed, CURRENT_VARIATION_STREAM);
            let (sigma, tau) = (config.variation_sigma, config.variation_tau);
            let mut eps = [(); 4].map(|()| GaussMarkov::new(sigma, tau, 0.5 * h, &mut rng));
            let start = eps.each_ref().map(GaussMarkov::value);
            for e in &mut eps {
                e.step(&mut rng);
            }
            GmVariation { rng, eps, start }
        });
        Self {
            config: config.clone(),
            gm,
        }
    }

    /// The currents at the truth's grid point t_n = `t` (held over the step's first half),
    /// from the means `surface`, `vehicle`.
    #[inline]
    pub fn at_grid(&self, surface: &Vector3<f64>, vehicle: &Vector3<f64>, t: f64) -> Currents {
        match &self.gm {
            None => {
                let f = self.config.factor(t);
                Currents {
                    surface: surface * f,
                    vehicle: vehicle * f,
                }
            }
            Some(g) => Self::of(surface, vehicle, &g.start),
        }
    }

    /// The currents of the two half steps of the truth's step n (h the step): at the times
    /// (2n)·h/2 and (2n + 1)·h/2.
    pub fn half_steps(
        &self,
        surface: &Vector3<f64>,
        vehicle: &Vector3<f64>,
        n: u64,
        h: f64,
    ) -> [Currents; 2] {
        match &self.gm {
            None => {
                let half = 0.5 * h;
                let k = 2 * n;
                let c = &self.config;
                [c.factor(k as f64 * half), c.factor((k + 1) as f64 * half)].map(|f| Currents {
                    surface: surface * f,
                    vehicle: vehicle * f,
                })
            }
            Some(g) => [
                Self::of(surface, vehicle, &g.start),
                Self::of(surface, vehicle, &g.eps.each_ref().map(GaussMarkov::value)),
            ],
        }
    }

    fn of(surface: &Vector3<f64>, vehicle: &Vector3<f64>, e: &[f64; 4]) -> Currents {
        Currents {
            surface: displaced(surface, e[0], e[1]),
            vehicle: displaced(vehicle, e[2], e[3]),
        }
    }

    /// t_n → t_{n+1}: two half steps of every ε (four normals per half step); nothing for a
    /// sinusoid.
    pub fn step(&mut self) {
        if let Some(g) = &mut self.gm {
            for e in &mut g.eps {
                e.step(&mut g.rng);
            }
            g.start = g.eps.each_ref().map(GaussMarkov::value);
            for e in &mut g.eps {
                e.step(&mut g.rng);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::CurrentVariation;

    fn gm_config(sigma: f64, tau: f64) -> CurrentConfig {
        CurrentConfig {
            surface: [0.3, -0.4, 0.0],
            at_vehicle: Some([0.0, 0.1, 0.02]),
            variation: CurrentVariation::GaussMarkov,
            variation_amplitude: 0.0,
            variation_period: 600.0,
            variation_sigma: sigma,
            variation_tau: tau,
        }
    }

    /// δ has σ_δ = σ_ε·|c̄| and lag correlation e^{−lag/τ} within their sampling error
    /// (T/τ = 10 000 correlation times: relative σ of either estimate ≈ √(2τ/T) ≈ 1.4 %), the
    /// four processes are independent, the down component is c̄'s.
    #[test]
    fn variation_has_the_configured_sigma_and_correlation_time() {
        let (sigma, tau, h) = (0.2, 1.0, 0.02);
        let c = gm_config(sigma, tau);
        let (s, v) = (Vector3::from(c.surface), c.at_vehicle());
        let mut x = CurrentVariationState::new(&c, h, 3);
        let steps = 500_000usize;
        let mut d = [
            Vec::with_capacity(steps),
            Vec::with_capacity(steps),
            Vec::with_capacity(steps),
        ];
        for n in 0..steps {
            let [a, b] = x.half_steps(&s, &v, n as u64, h);
            assert_eq!(x.at_grid(&s, &v, n as f64 * h), a);
            assert_eq!(a.vehicle.z, v.z);
            assert_eq!(b.surface.z, s.z);
            d[0].push(a.surface.x - s.x);
            d[1].push(a.surface.y - s.y);
            d[2].push(a.vehicle.x - v.x);
            x.step();
        }
        let lag = (tau / h) as usize;
        let tol = 4.0 * (2.0 * tau / (steps as f64 * h)).sqrt();
        for (k, want) in [(0, 0.5 * sigma), (1, 0.5 * sigma), (2, 0.1 * sigma)] {
            let (var, rho) = sensors::gauss_markov::variance_and_lag_correlation(&d[k], lag);
            assert!(
                (var.sqrt() / want - 1.0).abs() < tol,
                "{k}: σ {} vs {want}",
                var.sqrt()
            );
            assert!((rho - (-1f64).exp()).abs() < tol, "{k}: ρ(τ) {rho}");
        }
        let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for (a, b) in d[0].iter().zip(&d[2]) {
            sxy += a * b;
            sxx += a * a;
            syy += b * b;
        }
        let r = sxy / (sxx * syy).sqrt();
        assert!(
            r.abs() < 4.0 * (2.0 * tau / (steps as f64 * h)).sqrt(),
            "ρ {r}"
        );
    }

    /// A sinusoid is the scenario's f(t) at the half-step times, and draws nothing; a
    /// Gauss–Markov variation of σ 0 is none.
    #[test]
    fn sinusoid_and_zero_sigma() {
        let mut c = gm_config(0.0, 0.0);
        let (s, v) = (Vector3::from(c.surface), c.at_vehicle());
        let x = CurrentVariationState::new(&c, 0.02, 1);
        assert!(x.gm.is_none());
        assert_eq!(x.half_steps(&s, &v, 7, 0.02)[1].surface, s);
        c.variation = CurrentVariation::Sinusoid;
        c.variation_amplitude = 0.2;
        let x = CurrentVariationState::new(&c, 0.02, 1);
        let [a, b] = x.half_steps(&s, &v, 7, 0.02);
        assert_eq!(a.vehicle, v * c.factor(14.0 * 0.01));
        assert_eq!(b.surface, s * c.factor(15.0 * 0.01));
    }
}
