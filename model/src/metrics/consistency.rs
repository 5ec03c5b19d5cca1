//! Filter consistency over Monte Carlo runs: the averaged normalised estimation error
//! squared (NEES) per time step and the time-averaged normalised innovation squared (NIS) per
//! channel, each against its two-sided 95 % χ² bounds (Bar-Shalom, Li & Kirubarajan, §5.4).

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::stats::averaged_chi2_bounds;
use crate::channel::{Channel, PerChannel};

/// NEES εᵀ P⁻¹ ε of a `D`-dimensional error; `None` if P is not positive definite.
pub fn nees<const D: usize>(e: &SVector<f64, D>, p: &SMatrix<f64, D, D>) -> Option<f64> {
    let chol = p.cholesky()?;
    let v = e.dot(&chol.solve(e));
    v.is_finite().then_some(v)
}

/// A verdict: the average, its bounds, and where it falls.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Consistency {
    /// Degrees of freedom of one sample.
    pub dof: usize,
    /// Samples averaged per bound (Monte Carlo runs for NEES, innovations for NIS).
    pub n: usize,
    /// The average (NEES: over runs, then over time).
    pub mean: f64,
    /// Two-sided 95 % bounds for an average of `n` χ²_dof samples.
    pub bounds: [f64; 2],
    /// Whether `mean` lies inside `bounds`.
    pub inside: bool,
    /// NEES only: fraction of time steps whose run-average lies inside `bounds` (≈ 0.95 for a
    /// consistent filter).
    pub fraction_inside: f64,
}

/// Per-time-step NEES summed over runs (all runs on the same time grid).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NeesSeries {
    /// Dimension of the error.
    pub dof: usize,
    sums: Vec<f64>,
    counts: Vec<u32>,
    runs: usize,
}

impl NeesSeries {
    /// An empty series for `dof`-dimensional errors.
    pub fn new(dof: usize) -> Self {
        Self {
            dof,
            ..Self::default()
        }
    }

    /// Adds one run's NEES samples (index = time step).
    pub fn add_run(&mut self, samples: &[f64]) {
        if self.sums.len() < samples.len() {
            self.sums.resize(samples.len(), 0.0);
            self.counts.resize(samples.len(), 0);
        }
        for (k, v) in samples.iter().enumerate() {
            if v.is_finite() {
                self.sums[k] += v;
                self.counts[k] += 1;
            }
        }
        self.runs += 1;
    }

    /// The run-averaged NEES at each step.
    pub fn averaged(&self) -> Vec<f64> {
        self.sums
            .iter()
            .zip(&self.counts)
            .map(|(s, c)| if *c > 0 { s / *c as f64 } else { 0.0 })
            .collect()
    }

    /// Mean over time of the run-averaged NEES, with the per-step bounds for N = runs.
    pub fn verdict(&self) -> Consistency {
        let avg = self.averaged();
        let bounds = averaged_chi2_bounds(self.dof, self.runs);
        let n = avg.len().max(1) as f64;
        let mean = avg.iter().sum::<f64>() / n;
        let inside = avg
            .iter()
            .filter(|v| **v >= bounds[0] && **v <= bounds[1])
            .count() as f64
            / n;
        Consistency {
            dof: self.dof,
            n: self.runs,
            mean,
            bounds,
            inside: mean >= bounds[0] && mean <= bounds[1],
            fraction_inside: inside,
        }
    }
}

/// NIS of one channel averaged over time (and runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelNis {
    /// The channel.
    pub channel: Channel,
    /// The verdict (bounds for an average of `n` χ²_dof samples).
    pub consistency: Consistency,
}

/// Sums of NIS per channel and degrees of freedom.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NisAccumulator {
    sums: PerChannel<[f64; 4]>,
    counts: PerChannel<[u64; 4]>,
}

impl NisAccumulator {
    /// Adds one NIS sample of `dof` (1–3) degrees of freedom for channel `channel`.
    pub fn add(&mut self, channel: Channel, dof: usize, nis: f64) {
        if (1..=3).contains(&dof) && nis.is_finite() {
            self.sums[channel][dof] += nis;
            self.counts[channel][dof] += 1;
        }
    }

    /// Pools another accumulator.
    pub fn merge(&mut self, o: &NisAccumulator) {
        for c in Channel::ALL {
            for d in 0..4 {
                self.sums[c][d] += o.sums[c][d];
                self.counts[c][d] += o.counts[c][d];
            }
        }
    }

    /// One verdict per channel and dimension that has samples.
    pub fn verdicts(&self) -> Vec<ChannelNis> {
        let mut out = Vec::new();
        for c in Channel::ALL {
            for d in 1..4 {
                let n = self.counts[c][d];
                if n == 0 {
                    continue;
                }
                let mean = self.sums[c][d] / n as f64;
                let bounds = averaged_chi2_bounds(d, n as usize);
                out.push(ChannelNis {
                    channel: c,
                    consistency: Consistency {
                        dof: d,
                        n: n as usize,
                        mean,
                        bounds,
                        inside: mean >= bounds[0] && mean <= bounds[1],
                        fraction_inside: f64::from(u8::from(
                            mean >= bounds[0] && mean <= bounds[1],
                        )),
                    },
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn nees_by_hand() {
        let e = SVector::<f64, 2>::new(1.0, 2.0);
        let p = SMatrix::<f64, 2, 2>::new(2.0, 0.0, 0.0, 4.0);
        assert!((nees(&e, &p).unwrap() - (0.5 + 1.0)).abs() < 1e-14);
        assert!(nees(&e, &SMatrix::<f64, 2, 2>::zeros()).is_none());
    }

    #[test]
    fn consistent_samples_fall_inside_and_biased_ones_do_not() {
        // 20 runs × 500 steps of 3-D unit-Gaussian errors with P = I: consistent
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut good = NeesSeries::new(3);
        let mut bad = NeesSeries::new(3);
        for _ in 0..20 {
            let run: Vec<f64> = (0..500)
                .map(|_| {
                    (0..3)
                        .map(|_| {
                            let z: f64 = StandardNormal.sample(&mut rng);
                            z * z
                        })
                        .sum()
                })
                .collect();
            good.add_run(&run);
            // an overconfident filter: P four times too small
            bad.add_run(&run.iter().map(|v| 4.0 * v).collect::<Vec<_>>());
        }
        let g = good.verdict();
        assert!(g.inside, "{g:?}");
        assert!(g.fraction_inside > 0.9, "{g:?}");
        let b = bad.verdict();
        assert!(!b.inside);
        assert!(b.fraction_inside < 0.05);
    }
}
