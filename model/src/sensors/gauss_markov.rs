//! First-order Gauss–Markov bias (eqs. 24, 25, 28: "modelled as a 1st-order Markov process"),
//! discretised exactly at the channel's sample interval so the process has the configured
//! stationary σ and time constant whatever the rate.

use crate::normal::standard_normal;
use nalgebra::Vector3;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Coefficients of the exact AR(1) discretisation b ← a·b + c·w, w ~ N(0, 1), with
/// a = e^{−Δt/τ} and c = σ_b·√(1 − a²): the stationary variance is σ_b² for any Δt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ar1 {
    /// e^{−Δt/τ}.
    pub a: f64,
    /// σ_b·√(1 − a²).
    pub c: f64,
}

impl Ar1 {
    /// Coefficients for stationary σ `sigma`, time constant `tau` (s) and step `dt` (s).
    /// A zero σ gives a process that stays at zero (and then τ is irrelevant).
    pub fn new(sigma: f64, tau: f64, dt: f64) -> Self {
        if sigma == 0.0 || tau.is_nan() || tau <= 0.0 {
            return Self { a: 0.0, c: 0.0 };
        }
        let a = (-dt / tau).exp();
        Self {
            a,
            c: sigma * (1.0 - a * a).max(0.0).sqrt(),
        }
    }

    /// The stationary σ these coefficients produce, σ_b = c/√(1 − a²).
    pub fn stationary_sigma(&self) -> f64 {
        if self.c == 0.0 {
            0.0
        } else {
            self.c / (1.0 - self.a * self.a).sqrt()
        }
    }
}

/// A scalar Gauss–Markov process started from its stationary distribution, so a channel's
/// bias statistics are the configured ones from the first sample on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaussMarkov {
    ar: Ar1,
    value: f64,
}

impl GaussMarkov {
    /// A process with stationary σ `sigma`, time constant `tau`, stepped every `dt` seconds,
    /// its initial value drawn from N(0, σ²).
    pub fn new<R: Rng>(sigma: f64, tau: f64, dt: f64, rng: &mut R) -> Self {
        let ar = Ar1::new(sigma, tau, dt);
        let w: f64 = standard_normal(rng);
        Self {
            ar,
            value: ar.stationary_sigma() * w,
        }
    }

    /// Advances one step and returns the new value. Always draws one normal, so the RNG
    /// stream does not depend on whether σ is zero.
    pub fn step<R: Rng>(&mut self, rng: &mut R) -> f64 {
        let w: f64 = standard_normal(rng);
        self.value = self.ar.a * self.value + self.ar.c * w;
        self.value
    }

    /// The current value.
    pub fn value(&self) -> f64 {
        self.value
    }

    /// The AR(1) coefficients.
    pub fn coefficients(&self) -> Ar1 {
        self.ar
    }
}

/// Three independent Gauss–Markov processes with common σ and τ (one per body axis).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaussMarkov3 {
    ar: Ar1,
    value: Vector3<f64>,
}

impl GaussMarkov3 {
    /// Three processes started from their stationary distribution.
    pub fn new<R: Rng>(sigma: f64, tau: f64, dt: f64, rng: &mut R) -> Self {
        let ar = Ar1::new(sigma, tau, dt);
        let s = ar.stationary_sigma();
        let value = Vector3::from_fn(|_, _| s * standard_normal(rng));
        Self { ar, value }
    }

    /// Advances one step (three normals drawn) and returns the new bias vector.
    ///
    /// Always inlined: its one hot caller, [`super::inertial::Vec3Channel::sample`] (three
    /// channels at 50 Hz), lost it to a call when unrelated code changed LLVM's inlining
    /// decision (43b232e; callgrind of the 300 s paper simulation 85.48 M → 87.45 M
    /// instructions with `step` out of line, 4.7 % more time).
    #[inline(always)]
    pub fn step<R: Rng>(&mut self, rng: &mut R) -> Vector3<f64> {
        for i in 0..3 {
            let w: f64 = standard_normal(rng);
            self.value[i] = self.ar.a * self.value[i] + self.ar.c * w;
        }
        self.value
    }

    /// The current bias vector.
    pub fn value(&self) -> Vector3<f64> {
        self.value
    }
}

/// A sample's variance (about its own mean) and its correlation coefficient at `lag` samples:
/// what the Gauss–Markov processes' tests compare with σ² and e^{−lag·h/τ}.
#[cfg(test)]
pub(crate) fn variance_and_lag_correlation(x: &[f64], lag: usize) -> (f64, f64) {
    let n = x.len();
    let m = x.iter().sum::<f64>() / n as f64;
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n as f64;
    let cov = (0..n - lag)
        .map(|i| (x[i] - m) * (x[i + lag] - m))
        .sum::<f64>()
        / (n - lag) as f64;
    (var, cov / var)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The sample lag-k autocorrelation of a long realisation equals e^{−kΔt/τ}, and its
    /// σ equals the configured one, within 4 standard errors of the estimators.
    #[test]
    fn time_constant_and_sigma() {
        let (sigma, tau, dt) = (0.3, 20.0, 0.5);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut gm = GaussMarkov::new(sigma, tau, dt, &mut rng);
        let n = 400_000;
        let xs: Vec<f64> = (0..n).map(|_| gm.step(&mut rng)).collect();
        let lag = (tau / dt) as usize; // lag τ
        let (var, rho) = variance_and_lag_correlation(&xs, lag);
        // Effective sample size of a strongly correlated series: n·(1−a)/(1+a).
        let a = (-dt / tau).exp();
        let n_eff = n as f64 * (1.0 - a) / (1.0 + a);
        // SE of a sample variance ≈ σ²√(2/n_eff); of the lag correlation ≈ √((1+ρ²)/n_eff)·…
        let se_var = sigma * sigma * (2.0 / n_eff).sqrt();
        assert!(
            (var - sigma * sigma).abs() < 4.0 * se_var,
            "var {var} vs {}",
            sigma * sigma
        );
        let se_rho = ((1.0 + rho * rho) / n_eff).sqrt() * 2.0;
        assert!(
            (rho - (-1.0f64).exp()).abs() < 4.0 * se_rho,
            "rho(τ) {rho} vs e^-1, se {se_rho}"
        );
        assert!((gm.coefficients().a - a).abs() < 1e-15);
    }

    /// The discretisation is exact: one step of 2Δt equals the variance of two steps of Δt.
    #[test]
    fn exact_discretisation_composes() {
        let one = Ar1::new(1.0, 10.0, 2.0);
        let half = Ar1::new(1.0, 10.0, 1.0);
        assert!((one.a - half.a * half.a).abs() < 1e-15);
        // Var after two half steps from 0: c²(1 + a²) must equal c_one².
        let two_var = half.c * half.c * (1.0 + half.a * half.a);
        assert!((two_var - one.c * one.c).abs() < 1e-14);
        assert!((one.stationary_sigma() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn zero_sigma_stays_zero() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut gm = GaussMarkov3::new(0.0, 0.0, 0.1, &mut rng);
        for _ in 0..100 {
            assert_eq!(gm.step(&mut rng), Vector3::zeros());
        }
    }
}
