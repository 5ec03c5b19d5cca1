//! One monotonic navigator clock from many senders' timestamps.
//!
//! Each stream (sender system, component, message kind) keeps its last timestamp: an equal one
//! is a duplicate (the same message over two links or routers) and is dropped, never fused
//! twice; an older one is "in the past" and rejected, unless it is so much older that the
//! source has rebooted.
//!
//! In [`ClockMode::Wall`] each sender's clock is mapped onto the bridge's monotonic clock by the
//! smallest transport delay seen (offset = min(arrival − stamp)), the jitter filter ArduPilot
//! uses for companion timestamps; the minimum is re-learned every window so clock drift is
//! followed. In [`ClockMode::Source`] all senders share one time base (seconds since the
//! vehicle's boot, or the simulation's time) and navigator time is the stamp itself.

use std::collections::HashMap;

use crate::config::ClockMode;

/// Why a timestamp could not be used.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ClockError {
    /// The same stream repeated a timestamp.
    #[error("duplicate timestamp {stamp} s")]
    Duplicate {
        /// Message time, s.
        stamp: f64,
    },
    /// The stream went back in time.
    #[error("timestamp {stamp} s is in the past (previous {previous} s)")]
    Past {
        /// Message time, s.
        stamp: f64,
        /// The stream's previous time, s.
        previous: f64,
    },
    /// A non-finite stamp.
    #[error("timestamp is not finite")]
    NonFinite,
}

/// Identifies one stream of timestamps: sender system, component, message id and instance
/// (the beacon id of RANGING_BEACON, the IMU id of HIGHRES_IMU: one modem reports several
/// beacons with the same stamp, and those are not duplicates).
pub type StreamKey = (u8, u8, u32, u16);

#[derive(Debug, Clone, Copy)]
struct Stream {
    last: f64,
}

#[derive(Debug, Clone, Copy)]
struct Sender {
    offset: f64,
    window_min: f64,
    window_start: f64,
}

/// Minimum-delay window, s.
const WINDOW_S: f64 = 10.0;

/// The clock mapper.
#[derive(Debug, Clone)]
pub struct ClockMap {
    mode: ClockMode,
    reboot_threshold: f64,
    streams: HashMap<StreamKey, Stream>,
    senders: HashMap<(u8, u8), Sender>,
}

impl ClockMap {
    /// A mapper with no history.
    pub fn new(mode: ClockMode, reboot_threshold: f64) -> Self {
        ClockMap {
            mode,
            reboot_threshold,
            streams: HashMap::new(),
            senders: HashMap::new(),
        }
    }

    /// Navigator time (s) of a message stamped `stamp` (s, sender's clock) that arrived at
    /// `arrival` (s, bridge monotonic clock).
    pub fn map(&mut self, key: StreamKey, stamp: f64, arrival: f64) -> Result<f64, ClockError> {
        if !stamp.is_finite() {
            return Err(ClockError::NonFinite);
        }
        let mut rebooted = false;
        if let Some(s) = self.streams.get(&key) {
            if stamp == s.last {
                return Err(ClockError::Duplicate { stamp });
            }
            if stamp < s.last {
                if s.last - stamp < self.reboot_threshold {
                    return Err(ClockError::Past {
                        stamp,
                        previous: s.last,
                    });
                }
                rebooted = true;
            }
        }
        self.streams.insert(key, Stream { last: stamp });
        match self.mode {
            ClockMode::Source => Ok(stamp),
            ClockMode::Wall => {
                let cand = arrival - stamp;
                let sender = (key.0, key.1);
                let s = self.senders.entry(sender).or_insert(Sender {
                    offset: cand,
                    window_min: cand,
                    window_start: arrival,
                });
                if rebooted {
                    *s = Sender {
                        offset: cand,
                        window_min: cand,
                        window_start: arrival,
                    };
                }
                if cand < s.offset {
                    s.offset = cand;
                }
                s.window_min = s.window_min.min(cand);
                if arrival - s.window_start > WINDOW_S {
                    // Re-learn: follows a sender clock that runs slow.
                    s.offset = s.window_min;
                    s.window_min = cand;
                    s.window_start = arrival;
                }
                // Never in the future of the arrival.
                Ok((stamp + s.offset).min(arrival))
            }
        }
    }
}

/// Seconds of a MAVLink `time_usec` (boot or UNIX time, either works: only differences matter).
pub fn usec(t: u64) -> f64 {
    t as f64 * 1e-6
}

/// Seconds of a MAVLink `time_boot_ms`.
pub fn ms(t: u32) -> f64 {
    t as f64 * 1e-3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_mode_removes_a_constant_offset_and_jitter() {
        let mut c = ClockMap::new(ClockMode::Wall, 60.0);
        // Sender clock 1000 s ahead; delays 2 ms ± 1 ms.
        let mut out = Vec::new();
        for k in 0..100 {
            let t = k as f64 * 0.1;
            let delay = 0.002 + 0.001 * ((k * 7 % 5) as f64 - 2.0) / 2.0;
            out.push(c.map((1, 1, 30, 0), 1000.0 + t, t + delay).unwrap());
        }
        // After the first few, mapped times are the send times + the minimum delay (1 ms).
        for (k, m) in out.iter().enumerate().skip(5) {
            let t = k as f64 * 0.1;
            assert!((m - (t + 0.001)).abs() < 1e-9, "{k}: {m}");
        }
    }

    #[test]
    fn duplicates_and_past_stamps_are_refused_reboot_resyncs() {
        let mut c = ClockMap::new(ClockMode::Wall, 60.0);
        c.map((1, 1, 30, 0), 100.0, 5.0).unwrap();
        assert_eq!(
            c.map((1, 1, 30, 0), 100.0, 5.1),
            Err(ClockError::Duplicate { stamp: 100.0 })
        );
        assert!(matches!(
            c.map((1, 1, 30, 0), 90.0, 5.2),
            Err(ClockError::Past { .. })
        ));
        // Another stream of the same sender is independent.
        assert!(c.map((1, 1, 31, 0), 90.0, 5.2).is_ok());
        // A reboot: stamp restarts near zero.
        let t = c.map((1, 1, 30, 0), 0.5, 10.0).unwrap();
        assert!((t - 10.0).abs() < 1e-9);
        assert_eq!(
            c.map((1, 1, 30, 0), f64::NAN, 10.0),
            Err(ClockError::NonFinite)
        );
    }

    #[test]
    fn source_mode_uses_the_stamps() {
        let mut c = ClockMap::new(ClockMode::Source, 60.0);
        assert_eq!(c.map((1, 1, 30, 0), 12.0, 999.0).unwrap(), 12.0);
        assert_eq!(c.map((2, 1, 30, 0), 12.5, 0.0).unwrap(), 12.5);
    }
}
