//! Which periodic messages go out, and how often: one entry per message id, its rate taken
//! from its `[rates]` group (BR_RATE_* parameters) until SET_MESSAGE_INTERVAL or
//! REQUEST_DATA_STREAM sets it for that message.

// REQUEST_DATA_STREAM's streams are superseded by message intervals; ground stations still use them.
#![allow(deprecated)]

use std::time::{Duration, Instant};

use auvnav_mavlink_dialect::auvnav::*;
use mavlink_core::MessageData;

use crate::config::{CompanionOutput, Config, Mode, Rates};

/// The `[rates]` key a message's default rate comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// `rates.heartbeat`.
    Heartbeat,
    /// `rates.position`.
    Position,
    /// `rates.odometry`.
    Odometry,
    /// `rates.status`.
    Status,
    /// `rates.stats`.
    Stats,
}

impl Group {
    fn hz(self, r: &Rates) -> f64 {
        match self {
            Group::Heartbeat => r.heartbeat,
            Group::Position => r.position,
            Group::Odometry => r.odometry,
            Group::Status => r.status,
            Group::Stats => r.stats,
        }
    }
}

/// Fastest rate a SET_MESSAGE_INTERVAL may ask for (the config's bound on `[rates]`).
pub const MIN_INTERVAL_US: i32 = 1000;

#[derive(Debug, Clone, Copy)]
struct Entry {
    id: u32,
    group: Group,
    period: Option<Duration>,
    next: Instant,
}

/// The periodic messages of one bridge.
#[derive(Debug, Clone, Default)]
pub struct Schedule {
    entries: Vec<Entry>,
}

fn period(hz: f64) -> Option<Duration> {
    (hz.is_finite() && hz > 0.0).then(|| Duration::from_secs_f64(1.0 / hz))
}

impl Schedule {
    /// The messages of the configuration's mode at their group rates, all due at `now`.
    pub fn new(cfg: &Config, now: Instant) -> Self {
        use Group::*;
        let list: Vec<(u32, Group)> = match cfg.mode {
            Mode::Standalone => vec![
                (HEARTBEAT_DATA::ID, Heartbeat),
                (GLOBAL_POSITION_INT_DATA::ID, Position),
                (LOCAL_POSITION_NED_DATA::ID, Position),
                (ATTITUDE_DATA::ID, Position),
                (ODOMETRY_DATA::ID, Odometry),
                (SYS_STATUS_DATA::ID, Status),
                (EXTENDED_SYS_STATE_DATA::ID, Status),
                (ESTIMATOR_STATUS_DATA::ID, Status),
                (EKF_STATUS_REPORT_DATA::ID, Status),
                (GPS_GLOBAL_ORIGIN_DATA::ID, Status),
                (SYSTEM_TIME_DATA::ID, Status),
                (AUVNAV_BRIDGE_STATS_DATA::ID, Stats),
            ],
            Mode::Companion => vec![
                (HEARTBEAT_DATA::ID, Heartbeat),
                (
                    match cfg.identity.companion_output {
                        CompanionOutput::Odometry => ODOMETRY_DATA::ID,
                        CompanionOutput::GpsInput => GPS_INPUT_DATA::ID,
                    },
                    Position,
                ),
                // Sent until the autopilot answers with its GPS_GLOBAL_ORIGIN.
                (SET_GPS_GLOBAL_ORIGIN_DATA::ID, Status),
                (AUVNAV_BRIDGE_STATS_DATA::ID, Stats),
            ],
        };
        Schedule {
            entries: list
                .into_iter()
                .map(|(id, group)| Entry {
                    id,
                    group,
                    period: period(group.hz(&cfg.rates)),
                    next: now,
                })
                .collect(),
        }
    }

    /// Appends the ids due at `now` to `due` and schedules their next time.
    pub fn take_due(&mut self, now: Instant, due: &mut Vec<u32>) {
        for e in &mut self.entries {
            if let Some(p) = e.period {
                if now >= e.next {
                    e.next += p;
                    if e.next < now {
                        e.next = now + p;
                    }
                    due.push(e.id);
                }
            }
        }
    }

    /// Makes the messages of `groups` due at `now` (the last estimate before leaving).
    pub fn due_now(&mut self, groups: &[Group], now: Instant) {
        for e in self
            .entries
            .iter_mut()
            .filter(|e| groups.contains(&e.group))
        {
            e.next = now;
        }
    }

    /// True when message `id` is one of ours.
    pub fn has(&self, id: u32) -> bool {
        self.entries.iter().any(|e| e.id == id)
    }

    /// MESSAGE_INTERVAL.interval_us of `id`: the period, −1 when disabled, 0 when the bridge
    /// does not send it.
    pub fn interval_us(&self, id: u32) -> i32 {
        match self.entries.iter().find(|e| e.id == id) {
            None => 0,
            Some(Entry { period: None, .. }) => -1,
            Some(Entry {
                period: Some(p), ..
            }) => p.as_micros().min(i32::MAX as u128) as i32,
        }
    }

    /// SET_MESSAGE_INTERVAL: `interval_us` −1 disables, 0 restores the group rate of `rates`,
    /// a positive value sets the period. False for a message the bridge does not send or an
    /// interval below [`MIN_INTERVAL_US`].
    pub fn set_interval(&mut self, id: u32, interval_us: i32, rates: &Rates, now: Instant) -> bool {
        let Some(e) = self.entries.iter_mut().find(|e| e.id == id) else {
            return false;
        };
        e.period = match interval_us {
            -1 => None,
            0 => period(e.group.hz(rates)),
            us if us >= MIN_INTERVAL_US => Some(Duration::from_micros(us as u64)),
            _ => return false,
        };
        e.next = now;
        true
    }

    /// REQUEST_DATA_STREAM: starts (at `hz`, or the group rate when 0) or stops the messages of
    /// a legacy stream. The heartbeat is never stopped.
    pub fn set_stream(
        &mut self,
        stream: MavDataStream,
        hz: u16,
        start: bool,
        rates: &Rates,
        now: Instant,
    ) {
        use MavDataStream::*;
        let ids: &[u32] = match stream {
            MAV_DATA_STREAM_ALL => &[],
            MAV_DATA_STREAM_EXTENDED_STATUS => &[
                SYS_STATUS_DATA::ID,
                EXTENDED_SYS_STATE_DATA::ID,
                GPS_GLOBAL_ORIGIN_DATA::ID,
                SYSTEM_TIME_DATA::ID,
            ],
            MAV_DATA_STREAM_POSITION => &[
                GLOBAL_POSITION_INT_DATA::ID,
                LOCAL_POSITION_NED_DATA::ID,
                ODOMETRY_DATA::ID,
                GPS_INPUT_DATA::ID,
            ],
            MAV_DATA_STREAM_EXTRA1 => &[ATTITUDE_DATA::ID],
            MAV_DATA_STREAM_EXTRA3 => &[
                EKF_STATUS_REPORT_DATA::ID,
                ESTIMATOR_STATUS_DATA::ID,
                AUVNAV_BRIDGE_STATS_DATA::ID,
            ],
            _ => return,
        };
        let all = matches!(stream, MAV_DATA_STREAM_ALL);
        for e in self
            .entries
            .iter_mut()
            .filter(|e| e.group != Group::Heartbeat && (all || ids.contains(&e.id)))
        {
            e.period = match (start, hz) {
                (false, _) => None,
                (true, 0) => period(e.group.hz(rates)),
                (true, hz) => period(hz as f64),
            };
            e.next = now;
        }
    }

    /// New `[rates]` (a BR_RATE_* parameter changed): every message of a changed group goes
    /// back to its group rate.
    pub fn set_rates(&mut self, old: &Rates, new: &Rates, now: Instant) {
        for e in &mut self.entries {
            if e.group.hz(old) != e.group.hz(new) {
                e.period = period(e.group.hz(new));
                e.next = now;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_follow_groups_commands_and_streams() {
        let cfg = Config::default();
        let t0 = Instant::now();
        let mut s = Schedule::new(&cfg, t0);
        let mut due = Vec::new();
        s.take_due(t0, &mut due);
        assert!(due.contains(&HEARTBEAT_DATA::ID) && due.contains(&SYS_STATUS_DATA::ID));
        assert_eq!(s.interval_us(GLOBAL_POSITION_INT_DATA::ID), 100_000);
        assert_eq!(s.interval_us(GPS_INPUT_DATA::ID), 0);
        // 2 Hz for GLOBAL_POSITION_INT only.
        assert!(s.set_interval(GLOBAL_POSITION_INT_DATA::ID, 500_000, &cfg.rates, t0));
        assert_eq!(s.interval_us(GLOBAL_POSITION_INT_DATA::ID), 500_000);
        assert_eq!(s.interval_us(LOCAL_POSITION_NED_DATA::ID), 100_000);
        assert!(!s.set_interval(GLOBAL_POSITION_INT_DATA::ID, 10, &cfg.rates, t0));
        assert!(!s.set_interval(GPS_INPUT_DATA::ID, 500_000, &cfg.rates, t0));
        assert!(s.set_interval(ATTITUDE_DATA::ID, -1, &cfg.rates, t0));
        assert_eq!(s.interval_us(ATTITUDE_DATA::ID), -1);
        let mut due = Vec::new();
        s.take_due(t0 + Duration::from_secs(2), &mut due);
        assert!(!due.contains(&ATTITUDE_DATA::ID));
        assert!(s.set_interval(ATTITUDE_DATA::ID, 0, &cfg.rates, t0));
        assert_eq!(s.interval_us(ATTITUDE_DATA::ID), 100_000);
        // Legacy streams: stop all but the heartbeat, then position at 4 Hz.
        s.set_stream(MavDataStream::MAV_DATA_STREAM_ALL, 0, false, &cfg.rates, t0);
        assert_eq!(s.interval_us(SYS_STATUS_DATA::ID), -1);
        assert_eq!(s.interval_us(HEARTBEAT_DATA::ID), 1_000_000);
        s.set_stream(
            MavDataStream::MAV_DATA_STREAM_POSITION,
            4,
            true,
            &cfg.rates,
            t0,
        );
        assert_eq!(s.interval_us(LOCAL_POSITION_NED_DATA::ID), 250_000);
        // A changed group rate resets its messages.
        let mut fast = cfg.rates;
        fast.status = 4.0;
        s.set_rates(&cfg.rates, &fast, t0);
        assert_eq!(s.interval_us(SYS_STATUS_DATA::ID), 250_000);
        assert_eq!(s.interval_us(LOCAL_POSITION_NED_DATA::ID), 250_000);
    }
}
