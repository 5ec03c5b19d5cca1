//! The sensor channels as FMU variables: outputs of `AuvNavMission`, inputs of
//! `AuvNavFilter`, with identical names so one can be wired to the other. Each channel carries
//! its sample time `<channel>.t`, so a held value is fused once: the filter fuses a channel
//! only when its `.t` moved forward.

use auvnav_model::{Measurement, MeasurementKind};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::ModelError;
use crate::table::{BoolVar, RealVar, RealVec, Role, Table, Values};

/// Buoys the variable tables provide for (the paper's and the field scenario's two).
pub const NB: usize = 2;
/// Number of channels: thrusters, IMU velocity, attitude, gyro, DVL, depth, NB fixes, NB ranges.
pub const NCH: usize = 6 + 2 * NB;

/// The first slant-range channel ([`order`]'s numbering: the channels from it on are ranges).
pub const FIRST_RANGE: usize = 6 + NB;

/// Sample time of a channel that has not been sampled yet (before any real time).
pub const NEVER: f64 = -1.0;

/// A buoy GPS fix channel: `buoy[i].x y z`, `buoy[i].t`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FixVars {
    /// The fix, NED.
    pub position: RealVec<3>,
    /// Its sample time.
    pub t: RealVar,
}

/// A slant-range channel: `range[i].r`, `range[i].t` (reception), `range[i].emitted` (the
/// emission time, for a range by time of flight), `range[i].x y z` (the buoy position sent
/// with the ping).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RangeVars {
    /// The range.
    pub r: RealVar,
    /// Its sample time: the reception.
    pub t: RealVar,
    /// When the buoy emitted the ping, on the FMU's clock; [`EMISSION_UNKNOWN`] (any negative
    /// or non-finite value) when not known.
    pub emitted: RealVar,
    /// The buoy position sent with it, NED.
    pub buoy: RealVec<3>,
}

/// `range[i].emitted` of a range whose emission time is not known (the paper's instantaneous
/// ranges): the filter reads any negative or non-finite value so, and fuses the range as
/// instantaneous at its reception `range[i].t`. A negative value, not NaN, so that it can be
/// a start value in modelDescription.xml and survives every importer; the price is that an
/// emission before FMU time 0 cannot be told (FMU clocks here start at 0 or later).
pub const EMISSION_UNKNOWN: f64 = -1.0;

/// The emission time a `range[i].emitted` value means: `None` when negative or not finite.
pub fn emission(value: f64) -> Option<f64> {
    (value.is_finite() && value >= 0.0).then_some(value)
}

/// The variables of every channel, each group's values with its sample time `.t`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Channels {
    /// thruster.code[1..6].
    pub thr: RealVec<6>,
    /// thruster.t.
    pub thr_t: RealVar,
    /// imu.u imu.v imu.w.
    pub imu: RealVec<3>,
    /// imu.t.
    pub imu_t: RealVar,
    /// att.phi att.theta att.psi.
    pub att: RealVec<3>,
    /// att.t.
    pub att_t: RealVar,
    /// gyro.p gyro.q gyro.r.
    pub gyro: RealVec<3>,
    /// gyro.t.
    pub gyro_t: RealVar,
    /// dvl.u dvl.v dvl.w.
    pub dvl: RealVec<3>,
    /// dvl.t.
    pub dvl_t: RealVar,
    /// dvl.w_valid.
    pub dvl_w_valid: BoolVar,
    /// depth.z.
    pub depth: RealVar,
    /// depth.t.
    pub depth_t: RealVar,
    /// `buoy[i].*`: buoy GPS fixes.
    pub fix: [FixVars; NB],
    /// `range[i].*`: slant ranges.
    pub range: [RangeVars; NB],
}

impl Channels {
    /// Adds the channels to `t` as outputs (no start) or inputs (start 0, `.t` = −1), all
    /// sample-and-hold: a channel changes only when a new sample arrives.
    pub fn add(t: &mut Table, role: Role) -> Self {
        t.discrete(|t| Self::add_vars(t, role))
    }

    fn add_vars(t: &mut Table, role: Role) -> Self {
        let input = role == Role::Input;
        let st = input.then_some(0.0);
        let what = if input { "fused when" } else { "sampled at" };
        let time = |t: &mut Table, ch: &str| {
            t.real(
                format!("{ch}.t"),
                role,
                Some("s"),
                input.then_some(NEVER),
                format!("time of the latest {ch} sample, s ({what} it increases; -1: none yet)"),
            )
        };
        let thr = t.reals(role, st, |i| {
            (
                format!("thruster.code[{}]", i + 1),
                Some("1"),
                format!("thruster {} code in [-128, 128] (eq. 9)", i + 1),
            )
        });
        let thr_t = time(t, "thruster");
        let imu = t.reals(role, st, |i| {
            (
                format!("imu.{}", ["u", "v", "w"][i]),
                Some("m/s"),
                format!(
                    "IMU velocity channel, {} (eq. 24)",
                    ["surge", "sway", "heave"][i]
                ),
            )
        });
        let imu_t = time(t, "imu");
        let att = t.reals(role, st, |i| {
            let c = ["phi", "theta", "psi"][i];
            (
                format!("att.{c}"),
                Some("rad"),
                format!("attitude channel {c} (eq. 25)"),
            )
        });
        let att_t = time(t, "att");
        let gyro = t.reals(role, st, |i| {
            let c = ["p", "q", "r"][i];
            (
                format!("gyro.{c}"),
                Some("rad/s"),
                format!("gyro angular rate {c}"),
            )
        });
        let gyro_t = time(t, "gyro");
        let dvl = t.reals(role, st, |i| {
            let c = ["u", "v", "w"][i];
            (
                format!("dvl.{c}"),
                Some("m/s"),
                format!("DVL body velocity {c} (eq. 27)"),
            )
        });
        let dvl_t = time(t, "dvl");
        let dvl_w_valid = t.boolean(
            "dvl.w_valid",
            role,
            input.then_some(false),
            "the DVL sample includes heave w",
        );
        let depth = t.real(
            "depth.z",
            role,
            Some("m"),
            st,
            "pressure depth, positive down (eq. 26)",
        );
        let depth_t = time(t, "depth");
        let fix = std::array::from_fn(|b| {
            let position = t.reals(role, st, |i| {
                let c = ["x", "y", "z"][i];
                (
                    format!("buoy[{}].{c}", b + 1),
                    Some("m"),
                    format!("buoy {} GPS fix, NED {c}", b + 1),
                )
            });
            FixVars {
                position,
                t: time(t, &format!("buoy[{}]", b + 1)),
            }
        });
        let range = std::array::from_fn(|b| {
            let r = t.real(
                format!("range[{}].r", b + 1),
                role,
                Some("m"),
                st,
                format!("slant range to buoy {}", b + 1),
            );
            let rt = time(t, &format!("range[{}]", b + 1));
            let emitted = t.real(
                format!("range[{}].emitted", b + 1),
                role,
                Some("s"),
                input.then_some(EMISSION_UNKNOWN),
                format!(
                    "when buoy {} emitted the ping, s on the FMU clock (time of flight: range[{}].t is the reception); negative or NaN: unknown, the range is taken as instantaneous at its reception",
                    b + 1,
                    b + 1
                ),
            );
            let buoy = t.reals(role, st, |i| {
                let c = ["x", "y", "z"][i];
                (
                    format!("range[{}].{c}", b + 1),
                    Some("m"),
                    format!("buoy {} position sent with the ping, NED {c}", b + 1),
                )
            });
            RangeVars {
                r,
                t: rt,
                emitted,
                buoy,
            }
        });
        Channels {
            thr,
            thr_t,
            imu,
            imu_t,
            att,
            att_t,
            gyro,
            gyro_t,
            dvl,
            dvl_t,
            dvl_w_valid,
            depth,
            depth_t,
            fix,
            range,
        }
    }

    /// The sample time of channel `ch` (the order of [`order`]).
    pub fn t(&self, ch: usize) -> RealVar {
        match ch {
            0 => self.thr_t,
            1 => self.imu_t,
            2 => self.att_t,
            3 => self.gyro_t,
            4 => self.dvl_t,
            5 => self.depth_t,
            c if c < 6 + NB => self.fix[c - 6].t,
            c => self.range[c - 6 - NB].t,
        }
    }

    /// The sample times of the channels in [`order`]'s order ([`Channels::t`] of each).
    pub fn stamps(&self) -> [RealVar; NCH] {
        let mut s = [self.thr_t; NCH];
        s[1] = self.imu_t;
        s[2] = self.att_t;
        s[3] = self.gyro_t;
        s[4] = self.dvl_t;
        s[5] = self.depth_t;
        for b in 0..NB {
            s[6 + b] = self.fix[b].t;
            s[FIRST_RANGE + b] = self.range[b].t;
        }
        s
    }

    /// Marks every channel as never sampled (outputs carry no start value, so the model
    /// writes this at initialisation).
    pub fn clear(&self, v: &mut Values) {
        for ch in 0..NCH {
            v.set(self.t(ch), NEVER);
        }
        for r in &self.range {
            v.set(r.emitted, EMISSION_UNKNOWN);
        }
    }

    /// Writes a measurement into its channel's variables (time offset by `t_offset`).
    pub fn write(&self, v: &mut Values, m: &Measurement, t_offset: f64) -> Result<(), ModelError> {
        let ch = order(&m.kind).ok_or_else(|| ModelError::BuoyBeyondTable {
            channel: m.kind.channel(),
            buoy: match m.kind {
                MeasurementKind::BuoyFix { buoy, .. }
                | MeasurementKind::SlantRange { buoy, .. } => buoy,
                _ => 0,
            },
            max: NB,
        })?;
        match m.kind {
            MeasurementKind::ThrusterCodes(c) => v.set(self.thr, c.into()),
            MeasurementKind::ImuVelocity(x) => v.set(self.imu, x),
            MeasurementKind::Attitude(x) => v.set(self.att, x),
            MeasurementKind::AngularRate(x) => v.set(self.gyro, x),
            MeasurementKind::Dvl { u, v: sway, w } => {
                v.set(self.dvl, Vector3::new(u, sway, w.unwrap_or(0.0)));
                v.set(self.dvl_w_valid, w.is_some());
            }
            MeasurementKind::Depth(z) => v.set(self.depth, z),
            MeasurementKind::BuoyFix { buoy, position } => v.set(self.fix[buoy].position, position),
            MeasurementKind::SlantRange {
                buoy,
                range,
                buoy_position,
                emitted,
            } => {
                v.set(self.range[buoy].r, range);
                v.set(self.range[buoy].buoy, buoy_position);
                v.set(
                    self.range[buoy].emitted,
                    emitted.map_or(EMISSION_UNKNOWN, |e| e + t_offset),
                );
            }
        }
        v.set(self.t(ch), m.t + t_offset);
        Ok(())
    }

    /// Reads channel `ch` as a measurement stamped with its `.t` (a range's emission time, if
    /// known, also on the FMU clock).
    #[inline(always)]
    pub fn read(&self, v: &Values, ch: usize) -> Measurement {
        let kind = match ch {
            0 => MeasurementKind::ThrusterCodes(v.get(self.thr).into()),
            1 => MeasurementKind::ImuVelocity(v.get(self.imu)),
            2 => MeasurementKind::Attitude(v.get(self.att)),
            3 => MeasurementKind::AngularRate(v.get(self.gyro)),
            4 => {
                let d = v.get(self.dvl);
                MeasurementKind::Dvl {
                    u: d.x,
                    v: d.y,
                    w: v.get(self.dvl_w_valid).then_some(d.z),
                }
            }
            5 => MeasurementKind::Depth(v.get(self.depth)),
            c if c < 6 + NB => MeasurementKind::BuoyFix {
                buoy: c - 6,
                position: v.get(self.fix[c - 6].position),
            },
            c => {
                let r = &self.range[c - 6 - NB];
                MeasurementKind::SlantRange {
                    buoy: c - 6 - NB,
                    range: v.get(r.r),
                    buoy_position: v.get(r.buoy),
                    emitted: emission(v.get(r.emitted)),
                }
            }
        };
        Measurement {
            t: v.get(self.t(ch)),
            kind,
        }
    }
}

/// Canonical channel order: both FMUs fuse simultaneous samples in this order, so the filter
/// FMU fed with the mission's outputs repeats the mission's filter exactly.
pub fn order(k: &MeasurementKind) -> Option<usize> {
    Some(match k {
        MeasurementKind::ThrusterCodes(_) => 0,
        MeasurementKind::ImuVelocity(_) => 1,
        MeasurementKind::Attitude(_) => 2,
        MeasurementKind::AngularRate(_) => 3,
        MeasurementKind::Dvl { .. } => 4,
        MeasurementKind::Depth(_) => 5,
        MeasurementKind::BuoyFix { buoy, .. } if *buoy < NB => 6 + buoy,
        MeasurementKind::SlantRange { buoy, .. } if *buoy < NB => 6 + NB + buoy,
        _ => return None,
    })
}

/// A sample due in the filter's step: its time `t` (navigator time), `t`'s [`time_key`] and
/// its channel `ch` ([`order`]'s numbering); what the step gathers and sorts, reading the
/// channel's values only when it pushes the sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Due {
    /// [`time_key`] of `t`.
    pub key: i64,
    /// The sample's time.
    pub t: f64,
    /// Its channel.
    pub ch: usize,
}

impl Due {
    /// Channel `ch`'s sample at `t`.
    #[inline]
    pub fn new(t: f64, ch: usize) -> Self {
        Due {
            key: time_key(t),
            t,
            ch,
        }
    }
}

/// An integer that orders as [`f64::total_cmp`] orders the times: `a.total_cmp(&b)` is
/// `time_key(a).cmp(&time_key(b))` (the standard library's own transformation: the bits,
/// with the magnitude bits flipped for negative values), computed once per sample instead
/// of in every comparison of the sort.
#[inline]
pub fn time_key(t: f64) -> i64 {
    let bits = t.to_bits() as i64;
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

/// [`sort`] for samples gathered in channel order, one per channel at most (the filter's step
/// reads the channels in [`order`]'s order): the same order, by a stable insertion sort on the
/// time alone — among equal times the gathering order is the channel order already. One time
/// comparison per sample when they are in time order too (a step's channels all sampled at its
/// end), where [`sort`] compares (time, channel order) pairs; the times compared as their
/// [`time_key`]s (the order of `total_cmp`, one integer comparison each).
pub fn sort_gathered(ds: &mut [Due]) {
    debug_assert!(ds.windows(2).all(|w| w[0].ch < w[1].ch));
    for i in 1..ds.len() {
        let mut j = i;
        while j > 0 && ds[j - 1].key > ds[j].key {
            ds.swap(j - 1, j);
            j -= 1;
        }
    }
}

/// `x.round()` (half away from zero), bit for bit, without the library call that baseline
/// x86-64 makes of it (it has no rounding instruction; ≈ 25 instructions a call, five or six
/// calls a step in the filter's stamp conversion): below 2⁵² in magnitude by truncation
/// through `i64` (exact there), the difference to it (exact: it is x's fractional part)
/// deciding the step away from zero, and x's sign kept on a zero (−0.3 rounds to −0);
/// from 2⁵² on (every such value is a whole number already), ±∞ and NaN by `f64::round`.
#[inline]
pub fn round(x: f64) -> f64 {
    const WHOLE: f64 = 4_503_599_627_370_496.0; // 2⁵²
    if x.is_nan() || x.abs() >= WHOLE {
        return x.round();
    }
    let t = x as i64 as f64;
    let d = x - t;
    let r = if d >= 0.5 {
        t + 1.0
    } else if d <= -0.5 {
        t - 1.0
    } else {
        t
    };
    r.copysign(x)
}

/// Sorts by (time, channel order) without allocating.
pub fn sort(ms: &mut [Measurement]) {
    ms.sort_unstable_by(|a, b| {
        a.t.total_cmp(&b.t).then(
            order(&a.kind)
                .unwrap_or(usize::MAX)
                .cmp(&order(&b.kind).unwrap_or(usize::MAX)),
        )
    });
}
