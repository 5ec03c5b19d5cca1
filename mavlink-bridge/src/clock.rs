//! One monotonic navigator clock from many senders' timestamps, which no single bad stamp can
//! take over.
//!
//! Every stream (sender system, component, message id, instance) is judged on its own:
//! - an equal stamp is a duplicate (the same message over two links or routers) and is dropped,
//!   never fused twice; a slightly older one is "in the past" and rejected;
//! - a stamp that does not fit the stream's current mapping — further ahead of the
//!   arrival-mapped time than `timing.max_ahead_s`, or further behind the stream's last stamp
//!   than `timing.reboot_threshold_s` — is rejected and remembered. Only when the stream's *next*
//!   stamp agrees with it (same new offset, time moving forward) is the stream re-synchronised:
//!   a sender reboot, a clock step (boot time → UNIX time) or a real gap is followed one message
//!   late, and one bad stamp, followed by normal ones, changes nothing;
//! - 32-bit stamps (`time_boot_ms`, u32 `time_usec`) that wrap are unwrapped; 64-bit
//!   microsecond stamps (boot or UNIX time) are exact in an f64 to well below a microsecond.
//!
//! [`ClockMode::Wall`]: each stream's clock is mapped onto the bridge's monotonic clock by its
//! own offset, the smallest transport delay seen (offset = min(arrival − stamp)), the jitter
//! filter ArduPilot uses for companion timestamps. The minimum is taken over the larger of each
//! two consecutive candidates, so one early stamp never lowers it, and re-learned every
//! window so clock drift is followed. A mapped time is never later than the arrival.
//!
//! [`ClockMode::Source`]: all senders share one time base (seconds since the vehicle's boot, or
//! the simulation's time) and navigator time is the stamp itself. "Ahead" is measured from the
//! latest accepted stamp of any stream, allowing the source clock to run at most
//! `timing.max_source_rate` times the wall clock while nothing arrives (`simulate --speed X`).

use std::collections::HashMap;

use crate::config::{ClockMode, TimingConfig};

/// Why a timestamp could not be used.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ClockError {
    /// The same stream repeated a timestamp.
    #[error("duplicate timestamp {stamp} s")]
    Duplicate {
        /// Message time, s.
        stamp: f64,
    },
    /// The stream went back in time (by less than a reboot, or an unconfirmed reboot).
    #[error("timestamp {stamp} s is in the past (previous {previous} s)")]
    Past {
        /// Message time, s.
        stamp: f64,
        /// The stream's previous time, s.
        previous: f64,
    },
    /// The stamp is further ahead of the arrival-mapped time than `max_ahead_s` (unconfirmed).
    #[error("timestamp {stamp} s is {ahead:.3} s ahead of the arrival-mapped time")]
    Ahead {
        /// Message time, s.
        stamp: f64,
        /// How far ahead, s.
        ahead: f64,
    },
    /// A non-finite stamp.
    #[error("timestamp is not finite")]
    NonFinite,
}

/// Identifies one stream of timestamps: sender system, component, message id and instance
/// (the beacon id of RANGING_BEACON, the IMU id of HIGHRES_IMU: one modem reports several
/// beacons with the same stamp, and those are not duplicates).
pub type StreamKey = (u8, u8, u32, u16);

/// A message timestamp in seconds, with the period after which its integer field wraps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stamp {
    /// Seconds on the sender's clock.
    pub secs: f64,
    /// Wrap period of the field, s (None: 64-bit, never wraps).
    pub wrap: Option<f64>,
}

/// A MAVLink 64-bit `time_usec` (boot or UNIX time, either works: only differences matter).
pub fn usec(t: u64) -> Stamp {
    Stamp {
        secs: t as f64 * 1e-6,
        wrap: None,
    }
}

/// A 32-bit microsecond stamp (SERVO_OUTPUT_RAW): wraps every 4294.967296 s.
pub fn usec32(t: u32) -> Stamp {
    Stamp {
        secs: t as f64 * 1e-6,
        wrap: Some(4_294.967_296),
    }
}

/// A MAVLink `time_boot_ms`: wraps every 49.7 days.
pub fn ms(t: u32) -> Stamp {
    Stamp {
        secs: t as f64 * 1e-3,
        wrap: Some(4_294_967.296),
    }
}

/// Minimum-delay window, s.
const WINDOW_S: f64 = 10.0;

#[derive(Debug, Clone, Copy)]
struct Stream {
    /// Last accepted (unwrapped) stamp; −∞ before the first.
    last: f64,
    /// Wrap periods added to the raw stamps.
    epoch: f64,
    /// Wall mode: arrival − stamp of the stream's clock.
    offset: f64,
    /// The previous candidate offset (the minimum is over pairwise maxima).
    prev_cand: f64,
    window_min: f64,
    window_start: f64,
    /// A stamp that did not fit, waiting for the next one to confirm it: (stamp, arrival).
    pending: Option<(f64, f64)>,
}

/// The clock mapper.
#[derive(Debug, Clone)]
pub struct ClockMap {
    mode: ClockMode,
    reboot_threshold: f64,
    max_ahead: f64,
    max_rate: f64,
    streams: HashMap<StreamKey, Stream>,
    /// Source mode: the latest accepted stamp of any stream and its arrival.
    latest: Option<(f64, f64)>,
    resyncs: u64,
}

impl ClockMap {
    /// A mapper with no history, with the mode and limits of `timing`.
    pub fn new(timing: &TimingConfig) -> Self {
        ClockMap {
            mode: timing.clock,
            reboot_threshold: timing.reboot_threshold_s,
            max_ahead: timing.max_ahead_s,
            max_rate: timing.max_source_rate,
            streams: HashMap::new(),
            latest: None,
            resyncs: 0,
        }
    }

    /// Streams re-synchronised so far (sender reboots, clock steps, confirmed jumps).
    pub fn resyncs(&self) -> u64 {
        self.resyncs
    }

    /// Navigator time (s) of a message stamped `stamp` (sender's clock) that arrived at
    /// `arrival` (s, bridge monotonic clock).
    pub fn map(&mut self, key: StreamKey, stamp: Stamp, arrival: f64) -> Result<f64, ClockError> {
        if !stamp.secs.is_finite() || !arrival.is_finite() {
            return Err(ClockError::NonFinite);
        }
        let (mode, threshold, max_ahead, max_rate) = (
            self.mode,
            self.reboot_threshold,
            self.max_ahead,
            self.max_rate,
        );
        let latest = self.latest;
        let s = self.streams.entry(key).or_insert(Stream {
            last: f64::NEG_INFINITY,
            epoch: 0.0,
            offset: f64::NAN,
            prev_cand: f64::NAN,
            window_min: f64::INFINITY,
            window_start: arrival,
            pending: None,
        });
        // Unwrap a 32-bit field that rolled over: back by more than half a period, and forward
        // of the last stamp once a period is added.
        let mut epoch = s.epoch;
        let mut t = stamp.secs + epoch;
        if let Some(p) = stamp.wrap {
            if s.last.is_finite() && t < s.last - p / 2.0 && t + p >= s.last {
                epoch += p;
                t += p;
            }
        }
        if t == s.last {
            return Err(ClockError::Duplicate { stamp: t });
        }
        let cand = arrival - t;
        // Does the stamp fit the stream's mapping?
        let ahead = match mode {
            ClockMode::Wall if s.offset.is_finite() => t + s.offset - arrival,
            ClockMode::Wall => 0.0,
            ClockMode::Source => match latest {
                Some((top, at)) => t - top - max_rate * (arrival - at).max(0.0),
                None => 0.0,
            },
        };
        let behind_reboot = t < s.last - threshold
            || (mode == ClockMode::Wall && s.offset.is_finite() && ahead < -threshold);
        let fits = ahead <= max_ahead && !behind_reboot;
        if !fits {
            let confirmed = s.pending.is_some_and(|(pt, pa)| {
                t > pt
                    && match mode {
                        ClockMode::Wall => (cand - (pa - pt)).abs() <= max_ahead,
                        ClockMode::Source => t - pt <= max_ahead + max_rate * (arrival - pa),
                    }
            });
            if !confirmed {
                s.pending = Some((t, arrival));
                return Err(if behind_reboot {
                    ClockError::Past {
                        stamp: t,
                        previous: s.last,
                    }
                } else {
                    ClockError::Ahead { stamp: t, ahead }
                });
            }
            // Re-synchronise the stream on the new mapping.
            self.resyncs += 1;
            s.offset = cand;
            s.prev_cand = cand;
            s.window_min = cand;
            s.window_start = arrival;
        } else if t < s.last {
            return Err(ClockError::Past {
                stamp: t,
                previous: s.last,
            });
        }
        s.pending = None;
        s.last = t;
        s.epoch = epoch;
        match mode {
            ClockMode::Source => {
                if latest.is_none_or(|(top, _)| t > top) {
                    self.latest = Some((t, arrival));
                }
                Ok(t)
            }
            ClockMode::Wall => {
                if !s.offset.is_finite() {
                    s.offset = cand;
                    s.prev_cand = cand;
                    s.window_min = cand;
                    s.window_start = arrival;
                }
                // The larger of two consecutive candidates: a lone early stamp cannot lower it.
                let pair = cand.max(s.prev_cand);
                s.prev_cand = cand;
                if pair < s.offset {
                    s.offset = pair;
                }
                s.window_min = s.window_min.min(pair);
                if arrival - s.window_start > WINDOW_S {
                    // Re-learn: follows a sender clock that runs slow.
                    s.offset = s.window_min;
                    s.window_min = pair;
                    s.window_start = arrival;
                }
                // Never in the future of the arrival.
                Ok((t + s.offset).min(arrival))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clock(mode: ClockMode) -> ClockMap {
        ClockMap::new(&TimingConfig {
            clock: mode,
            ..TimingConfig::default()
        })
    }

    fn s(secs: f64) -> Stamp {
        Stamp { secs, wrap: None }
    }

    const K: StreamKey = (1, 1, 30, 0);

    #[test]
    fn wall_mode_removes_a_constant_offset_and_jitter() {
        let mut c = clock(ClockMode::Wall);
        // Sender clock 1000 s ahead; delays 2 ms ± 1 ms, the smallest (1 ms) twice in a row
        // every ten messages.
        let mut out = Vec::new();
        for k in 0..100 {
            let t = k as f64 * 0.1;
            let delay = if k % 10 < 2 {
                0.001
            } else {
                0.002 + 0.001 * ((k * 7 % 5) as f64 - 2.0) / 2.0
            };
            out.push(c.map(K, s(1000.0 + t), t + delay).unwrap());
        }
        // Once the two smallest delays have been seen, mapped times are the send times + 1 ms.
        for (k, m) in out.iter().enumerate().skip(2) {
            let t = k as f64 * 0.1;
            assert!((m - (t + 0.001)).abs() < 1e-9, "{k}: {m}");
        }
    }

    #[test]
    fn duplicates_and_past_stamps_are_refused_a_confirmed_reboot_resyncs() {
        let mut c = clock(ClockMode::Wall);
        c.map(K, s(100.0), 5.0).unwrap();
        assert_eq!(
            c.map(K, s(100.0), 5.1),
            Err(ClockError::Duplicate { stamp: 100.0 })
        );
        assert!(matches!(
            c.map(K, s(90.0), 5.2),
            Err(ClockError::Past { .. })
        ));
        // Another stream of the same sender is independent.
        assert!(c.map((1, 1, 31, 0), s(90.0), 5.2).is_ok());
        // A reboot: stamps restart near zero; the first is held, the second confirms it.
        assert!(matches!(
            c.map(K, s(0.5), 10.0),
            Err(ClockError::Past { .. })
        ));
        let t = c.map(K, s(0.6), 10.1).unwrap();
        assert!((t - 10.1).abs() < 1e-9, "{t}");
        assert_eq!(c.resyncs(), 1);
        assert_eq!(c.map(K, s(f64::NAN), 10.0), Err(ClockError::NonFinite));
    }

    #[test]
    fn one_stamp_far_ahead_is_refused_and_moves_nothing() {
        for mode in [ClockMode::Wall, ClockMode::Source] {
            let mut c = clock(mode);
            for k in 0..10 {
                let t = 50.0 + k as f64 * 0.1;
                c.map(K, s(t), t - 50.0 + 0.01).unwrap();
            }
            // Two days ahead: refused.
            assert!(matches!(
                c.map(K, s(51.0 + 172_800.0), 1.01),
                Err(ClockError::Ahead { .. })
            ));
            // Two seconds ahead of the arrival: refused on the wall clock (the source clock
            // may run `max_source_rate` times faster than the wall).
            if mode == ClockMode::Wall {
                assert!(matches!(
                    c.map(K, s(53.1), 1.06),
                    Err(ClockError::Ahead { .. })
                ));
            }
            // The stream carries on where it was, at once, with the same mapping.
            for k in 11..20 {
                let t = 50.0 + k as f64 * 0.1;
                let m = c.map(K, s(t), t - 50.0 + 0.01).unwrap();
                let want = if mode == ClockMode::Wall {
                    t - 50.0 + 0.01
                } else {
                    t
                };
                assert!((m - want).abs() < 1e-9, "{mode:?} {k}: {m}");
            }
            assert_eq!(c.resyncs(), 0);
        }
    }

    #[test]
    fn a_real_clock_step_is_followed_one_message_late() {
        // Boot time → UNIX time in the sender (wall mode), stamps in µs.
        let mut c = clock(ClockMode::Wall);
        c.map(K, usec(10_000_000), 1.0).unwrap();
        c.map(K, usec(10_100_000), 1.1).unwrap();
        let unix = 1_765_000_000_000_000u64;
        assert!(matches!(
            c.map(K, usec(unix), 1.2),
            Err(ClockError::Ahead { .. })
        ));
        let t = c.map(K, usec(unix + 100_000), 1.3).unwrap();
        assert!((t - 1.3).abs() < 1e-6, "{t}");
        let t = c.map(K, usec(unix + 200_000), 1.4).unwrap();
        assert!((t - 1.4).abs() < 1e-6, "{t}");
    }

    #[test]
    fn source_mode_uses_the_stamps_and_allows_gaps_in_proportion_to_the_wall() {
        let mut c = clock(ClockMode::Source);
        assert_eq!(c.map(K, s(12.0), 999.0).unwrap(), 12.0);
        assert_eq!(c.map((2, 1, 30, 0), s(12.5), 999.0).unwrap(), 12.5);
        // 30 s of source time after 1 s of wall silence (a blackout at --speed 30): fine.
        assert_eq!(c.map(K, s(42.0), 1000.0).unwrap(), 42.0);
        // 30 s more with no wall time passing: held, then confirmed by the next stamp.
        assert!(matches!(
            c.map(K, s(72.0), 1000.0),
            Err(ClockError::Ahead { .. })
        ));
        assert_eq!(c.map(K, s(72.1), 1000.0).unwrap(), 72.1);
    }

    #[test]
    fn wrapping_32_bit_stamps_are_unwrapped() {
        let mut c = clock(ClockMode::Source);
        let t0 = c.map(K, ms(u32::MAX - 50), 0.0).unwrap();
        let t1 = c.map(K, ms(49), 0.1).unwrap();
        assert!((t1 - t0 - 0.1).abs() < 1e-9, "{t0} {t1}");
        let t2 = c.map(K, ms(149), 0.2).unwrap();
        assert!((t2 - t1 - 0.1).abs() < 1e-9);
        let mut c = clock(ClockMode::Wall);
        let a = c.map(K, usec32(u32::MAX - 5_000), 0.0).unwrap();
        let b = c.map(K, usec32(5_000), 0.01).unwrap();
        assert!((b - a - 0.01).abs() < 1e-6, "{a} {b}");
    }
}
