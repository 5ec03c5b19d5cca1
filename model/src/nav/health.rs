//! The divergence monitor: a windowed mean of the normalised innovations and the run of gated
//! ranges, turned into a verdict ([`Divergence`]) that [`Health`](super::Health) carries.
//!
//! A consistent filter's NIS has mean 1 per degree of freedom. A filter whose model no longer
//! describes the vehicle (a current above its top speed, a wrong vehicle model, a position
//! that has walked off) sees innovations far larger than its covariance predicts on the
//! channels it still fuses, and its ranges are gated one after the other. The monitor sums
//! NIS and degrees of freedom over the last `health_window` seconds in ten fixed bins (no
//! allocation, a few dozen bytes); a gated innovation counts with its NIS capped at
//! [`GATED_NIS_CAP`] per degree of freedom, so an isolated outlier does not trip the verdict
//! but a filter that gates everything cannot hide behind the updates it no longer makes.

use serde::{Deserialize, Serialize};

/// Bins per window.
pub const BINS: usize = 10;

/// A gated innovation counts with at most this NIS per degree of freedom.
pub const GATED_NIS_CAP: f64 = 100.0;

/// A gated range or buoy fix counts in the aiding window ([`Divergence::RangeNis`]) with at
/// most this NIS per degree of freedom: the 5σ gate's level, so that a gated multipath
/// outlier weighs like a just-accepted one and takes several in one window to move the mean
/// (2 % of the ranges are outliers: one or two per window), while a filter whose ranges and
/// fixes are all gated sits at this value, far above the limit.
pub const AIDING_GATED_NIS_CAP: f64 = 25.0;

/// Fewest degrees of freedom in the window before the NIS verdict is given.
pub const MIN_DOF: f64 = 20.0;

/// Why the navigator says its solution is diverging.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Divergence {
    /// The mean NIS per degree of freedom over the window is above the configured limit.
    Nis {
        /// Mean NIS per degree of freedom over the window.
        mean: f64,
        /// The limit (`divergence_nis`).
        limit: f64,
    },
    /// The mean NIS per degree of freedom of the slant ranges and buoy fixes alone over the
    /// window is above the configured limit: the aiding no longer agrees with the filter's
    /// position and buoy states. (The mean over every channel misses it: the 50 Hz inertial
    /// and DVL channels carry a hundred times the ranges' degrees of freedom.)
    RangeNis {
        /// Mean NIS per degree of freedom of the ranges and fixes over the window.
        mean: f64,
        /// The limit (`divergence_nis`).
        limit: f64,
    },
    /// Consecutive ranges were gated (at `reinit_after` the position is re-initialised).
    GatedRanges {
        /// Ranges gated in a row.
        count: u32,
    },
    /// The estimated water current at the vehicle exceeds the vehicle's top speed (by more
    /// than twice its σ): the vehicle cannot hold its course or station, it is carried away
    /// from the buoys, and the solution is about to lose its range geometry.
    CurrentAboveTopSpeed {
        /// Estimated current speed, m/s.
        current: f64,
        /// The vehicle's top speed through the water, m/s.
        top_speed: f64,
    },
}

impl Divergence {
    /// True for the verdicts a re-initialisation can cure (the filter's own state went
    /// wrong), false for a situation of the world (a current the vehicle cannot beat).
    pub fn recoverable(&self) -> bool {
        !matches!(self, Divergence::CurrentAboveTopSpeed { .. })
    }
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Divergence::Nis { mean, limit } => {
                write!(f, "mean NIS {mean:.2} per degree of freedom above {limit}")
            }
            Divergence::RangeNis { mean, limit } => write!(
                f,
                "mean NIS {mean:.2} per degree of freedom of the ranges and buoy fixes above {limit}"
            ),
            Divergence::GatedRanges { count } => write!(f, "{count} ranges gated in a row"),
            Divergence::CurrentAboveTopSpeed { current, top_speed } => write!(
                f,
                "current {current:.2} m/s above the vehicle's top speed {top_speed:.2} m/s"
            ),
        }
    }
}

/// Windowed NIS sums, with their totals kept running (the mean is read after every
/// measurement; the totals are summed again from the bins whenever the window moves on, so
/// rounding does not accumulate).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NisWindow {
    nis: [f64; BINS],
    dof: [f64; BINS],
    /// Σ of `nis` and `dof` over the bins.
    total: [f64; 2],
    /// Start time of the current bin, s.
    bin_t0: f64,
    head: usize,
    /// NIS per degree of freedom a gated innovation counts with at most.
    cap: f64,
}

impl NisWindow {
    /// An empty window starting at `t0`, gated innovations capped at [`GATED_NIS_CAP`].
    pub fn new(t0: f64) -> Self {
        Self::with_cap(t0, GATED_NIS_CAP)
    }

    /// An empty window starting at `t0`, gated innovations capped at `cap` per degree of
    /// freedom.
    pub fn with_cap(t0: f64, cap: f64) -> Self {
        Self {
            nis: [0.0; BINS],
            dof: [0.0; BINS],
            total: [0.0; 2],
            bin_t0: t0,
            head: 0,
            cap,
        }
    }

    /// Moves the window to time `t` (bins older than the window are emptied). The test
    /// inlined, the move out of line: the monitor reads the window three times a push
    /// (an add and the two means) and moves it once in ten of its bins' widths, so the call
    /// was most of the cost (callgrind `cycle_ab cycle tight 20`: ≈ 39 000 calls of ≈ 7
    /// instructions and their set-up).
    #[inline(always)]
    fn roll(&mut self, t: f64, window: f64) {
        let width = window / BINS as f64;
        if !(t - self.bin_t0 < width) {
            self.roll_bins(t, width);
        }
    }

    /// [`NisWindow::roll`]'s move: at least one bin's width since the current bin began.
    #[inline(never)]
    fn roll_bins(&mut self, t: f64, width: f64) {
        let steps = ((t - self.bin_t0) / width).floor();
        let n = if steps.is_finite() {
            (steps as usize).min(BINS)
        } else {
            BINS
        };
        for _ in 0..n {
            self.head = (self.head + 1) % BINS;
            self.nis[self.head] = 0.0;
            self.dof[self.head] = 0.0;
        }
        self.bin_t0 = if n == BINS {
            t
        } else {
            self.bin_t0 + n as f64 * width
        };
        self.total = [self.nis.iter().sum(), self.dof.iter().sum()];
    }

    /// Adds one innovation of `dof` degrees of freedom at time `t` (a gated one capped).
    pub fn add(&mut self, t: f64, nis: f64, dof: usize, gated: bool, window: f64) {
        self.roll(t, window);
        let d = dof as f64;
        let v = if gated { nis.min(self.cap * d) } else { nis };
        if v.is_finite() && d > 0.0 {
            self.nis[self.head] += v;
            self.dof[self.head] += d;
            self.total[0] += v;
            self.total[1] += d;
        }
    }

    /// Mean NIS per degree of freedom over the window ending at `t`, and the degrees of
    /// freedom it holds.
    #[inline]
    pub fn mean(&mut self, t: f64, window: f64) -> (f64, f64) {
        self.roll(t, window);
        let [nis, dof] = self.total;
        if dof > 0.0 {
            (nis / dof, dof)
        } else {
            (0.0, 0.0)
        }
    }

    /// Empties the window (after a re-initialisation).
    pub fn clear(&mut self, t: f64) {
        *self = Self::with_cap(t, self.cap);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_forgets_old_innovations_and_caps_gated_ones() {
        let mut w = NisWindow::new(0.0);
        for k in 0..100 {
            w.add(k as f64 * 0.1, 1.0, 1, false, 10.0);
        }
        let (m, d) = w.mean(9.95, 10.0);
        assert!((m - 1.0).abs() < 1e-12 && d == 100.0, "{m} {d}");
        // 20 s later nothing is left
        assert_eq!(w.mean(30.0, 10.0), (0.0, 0.0));
        // a gated outlier counts at most GATED_NIS_CAP per dof
        w.add(30.0, 1e9, 1, true, 10.0);
        assert_eq!(w.mean(30.0, 10.0).0, GATED_NIS_CAP);
        // half the window later the big one is still there, 1.5 windows later it is gone
        for k in 0..50 {
            w.add(30.0 + k as f64 * 0.1, 1.0, 1, false, 10.0);
        }
        assert!(w.mean(35.0, 10.0).0 > 1.5);
        assert!(w.mean(45.0, 10.0).0 <= 1.0);
    }
}
