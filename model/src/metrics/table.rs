//! Table 7 of the paper: MSE, MAE and RMSE of each component of η and ν.

use serde::{Deserialize, Serialize};

use crate::angle::wrap_pi;
use crate::state::{State12, NAMES};

/// Running sums of e, e² and |e| per state component (angle errors wrapped to (−π, π]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ErrorAccumulator {
    sum_sq: [f64; 12],
    sum_abs: [f64; 12],
    n: u64,
}

impl ErrorAccumulator {
    /// Adds the error of `estimate` against `truth` at one instant.
    pub fn add(&mut self, truth: &State12, estimate: &State12) {
        let e = error(truth, estimate);
        for i in 0..12 {
            self.sum_sq[i] += e[i] * e[i];
            self.sum_abs[i] += e[i].abs();
        }
        self.n += 1;
    }

    /// Pools another accumulator's samples into this one.
    pub fn merge(&mut self, other: &ErrorAccumulator) {
        for i in 0..12 {
            self.sum_sq[i] += other.sum_sq[i];
            self.sum_abs[i] += other.sum_abs[i];
        }
        self.n += other.n;
    }

    /// Samples accumulated.
    pub fn len(&self) -> u64 {
        self.n
    }

    /// True before the first sample.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The table over everything accumulated (zeros when empty).
    pub fn table(&self) -> Table7 {
        let n = self.n.max(1) as f64;
        let mut t = Table7::default();
        for i in 0..12 {
            let mse = self.sum_sq[i] / n;
            let mae = self.sum_abs[i] / n;
            let (dst_mse, dst_mae, dst_rmse, j) = if i < 6 {
                (&mut t.mse_eta, &mut t.mae_eta, &mut t.rmse_eta, i)
            } else {
                (&mut t.mse_nu, &mut t.mae_nu, &mut t.rmse_nu, i - 6)
            };
            dst_mse[j] = mse;
            dst_mae[j] = mae;
            dst_rmse[j] = mse.sqrt();
        }
        t.samples = self.n;
        t
    }
}

/// x̂ − x with the angle components wrapped.
pub fn error(truth: &State12, estimate: &State12) -> State12 {
    let mut e = estimate - truth;
    for i in 3..6 {
        e[i] = wrap_pi(e[i]);
    }
    e
}

/// MSE, MAE and RMSE of η = [x y z φ θ ψ] and ν = [u v w p q r], as rows of Table 7.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Table7 {
    /// Mean squared error of η (m², rad²).
    pub mse_eta: [f64; 6],
    /// Mean squared error of ν ((m/s)², (rad/s)²).
    pub mse_nu: [f64; 6],
    /// Mean absolute error of η.
    pub mae_eta: [f64; 6],
    /// Mean absolute error of ν.
    pub mae_nu: [f64; 6],
    /// Root-mean-square error of η (= √MSE).
    pub rmse_eta: [f64; 6],
    /// Root-mean-square error of ν (= √MSE).
    pub rmse_nu: [f64; 6],
    /// Number of samples behind the figures.
    pub samples: u64,
}

/// The paper's published RMSE(η) position entries (Table 7): x, y, z in m.
pub const PAPER_RMSE_POSITION: [f64; 3] = [0.074581, 0.116712, 0.139543];

impl std::fmt::Display for Table7 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:<10}", "metric")?;
        for n in NAMES {
            write!(f, " {n:>10}")?;
        }
        writeln!(f)?;
        let rows: [(&str, &[f64; 6], &[f64; 6]); 3] = [
            ("MSE", &self.mse_eta, &self.mse_nu),
            ("MAE", &self.mae_eta, &self.mae_nu),
            ("RMSE", &self.rmse_eta, &self.rmse_nu),
        ];
        for (name, eta, nu) in rows {
            write!(f, "{name:<10}")?;
            for v in eta.iter().chain(nu.iter()) {
                write!(f, " {v:>10.6}")?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_by_hand_and_consistent() {
        let truth = State12::zeros();
        let mut acc = ErrorAccumulator::default();
        let mut a = State12::zeros();
        a[0] = 1.0;
        a[6] = -2.0;
        a[5] = 2.0 * std::f64::consts::PI - 0.1; // wraps to −0.1
        let mut b = State12::zeros();
        b[0] = -3.0;
        acc.add(&truth, &a);
        acc.add(&truth, &b);
        let t = acc.table();
        assert!((t.mse_eta[0] - 5.0).abs() < 1e-12); // (1 + 9)/2
        assert!((t.mae_eta[0] - 2.0).abs() < 1e-12); // (1 + 3)/2
        assert!((t.rmse_eta[0] - 5f64.sqrt()).abs() < 1e-12);
        assert!((t.mse_nu[0] - 2.0).abs() < 1e-12);
        assert!((t.mae_eta[5] - 0.05).abs() < 1e-9);
        for i in 0..6 {
            assert_eq!(t.rmse_eta[i], t.mse_eta[i].sqrt());
            assert_eq!(t.rmse_nu[i], t.mse_nu[i].sqrt());
            assert!(t.mae_eta[i] <= t.rmse_eta[i] + 1e-15);
        }
        let mut pooled = ErrorAccumulator::default();
        pooled.merge(&acc);
        pooled.merge(&acc);
        assert_eq!(pooled.table().mse_eta, t.mse_eta);
        assert_eq!(pooled.len(), 4);
        assert!(format!("{t}").contains("RMSE"));
    }
}
