//! Zero-order hold sampling schedule (section 4, Table 6: "zero-order extrapolators"): a
//! channel at rate f produces exactly one sample at each t_k = k/f, k = 1, 2, …; the held
//! value is never re-emitted. Times are computed from the integer k, never by summing floats.

use serde::{Deserialize, Serialize};

/// The sample schedule of one channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleClock {
    rate: f64,
    /// The index k of the next sample, held as an f64: every integer to 2⁵³ is exact, so
    /// k + 1 is exact and the value is the integer's `k as f64` — without the conversion,
    /// five instructions on baseline x86-64 (no unsigned convert before AVX-512), at every
    /// pop. (2⁵³ samples are 285 000 years at 1 kHz.)
    next: f64,
    /// next/rate, cached: the scheduler asks for it every internal step.
    next_t: f64,
}

impl SampleClock {
    /// A clock at `rate` Hz whose first sample is at t = 1/rate (the t = 0 sample would lie
    /// outside the first advance's half-open interval (0, until]).
    /// A rate that is not finite and positive (only possible for an unvalidated scenario)
    /// disables the channel instead of flooding the output.
    pub fn new(rate: f64) -> Self {
        let ok = rate.is_finite() && rate > 0.0;
        Self {
            rate,
            next: 1.0,
            next_t: if ok { 1.0 / rate } else { f64::INFINITY },
        }
    }

    /// The rate, Hz.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// The sample interval 1/rate, s.
    pub fn period(&self) -> f64 {
        1.0 / self.rate
    }

    /// Time of the next sample not yet emitted, s.
    pub fn next_time(&self) -> f64 {
        self.next_t
    }

    /// Marks the next sample emitted.
    /// Finiteness by [`crate::state::is_finite`] (the same answer for every value, in a
    /// float compare: `is_finite` compiles to integer bit tests, a move out of the vector
    /// register, two 64-bit constants, a mask and a compare), and the simulator pops five
    /// to eight clocks a step.
    #[inline]
    pub fn pop(&mut self) {
        if crate::state::is_finite(self.next_t) {
            self.next += 1.0;
            self.next_t = self.next / self.rate;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_rates_disable_the_channel() {
        for r in [0.0, -5.0, f64::NAN, f64::INFINITY] {
            let mut c = SampleClock::new(r);
            assert_eq!(c.next_time(), f64::INFINITY);
            c.pop();
            assert_eq!(c.next_time(), f64::INFINITY);
        }
    }

    #[test]
    fn times_come_from_the_index() {
        let mut c = SampleClock::new(50.0);
        for k in 1..=100_000u64 {
            assert_eq!(c.next_time(), k as f64 / 50.0);
            c.pop();
        }
        assert!((c.period() - 0.02).abs() < 1e-18);
    }
}
