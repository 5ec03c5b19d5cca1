//! The sensor channels: one identity shared by the measurements, the simulator's sensors, the
//! navigator's health counters, the metrics and every crate that translates measurements.

use std::fmt;
use std::ops::{Index, IndexMut};

use serde::{Deserialize, Serialize};

/// One sensor channel. The declaration order is the order of [`Channel::ALL`], of
/// [`PerChannel`] counters and of per-channel reports; the serialized form is the
/// [`name`](Channel::name) (`"imu_velocity"`, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// IMU integrated velocity, eq. (24).
    ImuVelocity,
    /// Attitude (AHRS), eq. (25).
    Attitude,
    /// Gyro angular rate.
    AngularRate,
    /// Doppler velocity log, eq. (27).
    Dvl,
    /// Pressure depth, eq. (26).
    Depth,
    /// Slant range to a buoy.
    SlantRange,
    /// A buoy's own GPS fix.
    BuoyFix,
    /// Thruster codes (the known input).
    ThrusterCodes,
}

/// A channel name that is not one of [`Channel::ALL`]'s.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown channel `{0}` (known: imu_velocity, attitude, angular_rate, dvl, depth, slant_range, buoy_fix, thruster_codes)")]
pub struct UnknownChannel(pub String);

impl Channel {
    /// Number of channels.
    pub const COUNT: usize = 8;

    /// Every channel, in declaration order.
    pub const ALL: [Channel; Channel::COUNT] = [
        Channel::ImuVelocity,
        Channel::Attitude,
        Channel::AngularRate,
        Channel::Dvl,
        Channel::Depth,
        Channel::SlantRange,
        Channel::BuoyFix,
        Channel::ThrusterCodes,
    ];

    /// Position in [`Channel::ALL`] (and in a [`PerChannel`]).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Short name for logs, CSV headers, reports and serialized data.
    pub const fn name(self) -> &'static str {
        match self {
            Channel::ImuVelocity => "imu_velocity",
            Channel::Attitude => "attitude",
            Channel::AngularRate => "angular_rate",
            Channel::Dvl => "dvl",
            Channel::Depth => "depth",
            Channel::SlantRange => "slant_range",
            Channel::BuoyFix => "buoy_fix",
            Channel::ThrusterCodes => "thruster_codes",
        }
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl std::str::FromStr for Channel {
    type Err = UnknownChannel;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Channel::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| UnknownChannel(s.to_string()))
    }
}

/// One value per [`Channel`], indexed by it. Serializes as a plain array in
/// [`Channel::ALL`] order.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct PerChannel<T>(pub [T; Channel::COUNT]);

impl<T> PerChannel<T> {
    /// `(channel, value)` pairs in [`Channel::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Channel, &T)> {
        Channel::ALL.into_iter().zip(self.0.iter())
    }

    /// The values in [`Channel::ALL`] order.
    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.0.iter()
    }
}

impl<T> Index<Channel> for PerChannel<T> {
    type Output = T;

    fn index(&self, c: Channel) -> &T {
        &self.0[c.index()]
    }
}

impl<T> IndexMut<Channel> for PerChannel<T> {
    fn index_mut(&mut self, c: Channel) -> &mut T {
        &mut self.0[c.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_index_follows_all() {
        for (i, c) in Channel::ALL.into_iter().enumerate() {
            assert_eq!(c.index(), i);
            assert_eq!(c.name().parse::<Channel>(), Ok(c));
            assert_eq!(c.to_string(), c.name());
            let json = serde_json_like(c);
            assert_eq!(json, c.name());
        }
    }

    fn serde_json_like(c: Channel) -> String {
        // the serialized form is the name: TOML renders a bare string value
        #[derive(Serialize)]
        struct W {
            c: Channel,
        }
        let t = toml::to_string(&W { c }).unwrap();
        t.trim()
            .trim_start_matches("c = ")
            .trim_matches('"')
            .to_string()
    }

    #[test]
    fn an_unknown_name_is_an_error_not_a_default() {
        let e = "gps".parse::<Channel>().unwrap_err();
        assert_eq!(e, UnknownChannel("gps".into()));
        assert!(e.to_string().contains("`gps`"));
    }

    #[test]
    fn per_channel_indexes_by_channel() {
        let mut p = PerChannel::<u64>::default();
        p[Channel::Dvl] += 2;
        p[Channel::ThrusterCodes] += 1;
        assert_eq!(p.0, [0, 0, 0, 2, 0, 0, 0, 1]);
        assert_eq!(p.values().sum::<u64>(), 3);
        assert_eq!(
            p.iter().find(|(_, v)| **v == 2).map(|(c, _)| c),
            Some(Channel::Dvl)
        );
    }
}
