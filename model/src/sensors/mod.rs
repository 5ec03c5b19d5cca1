//! Sensor models (section 2.5, eqs. 24–28, Table 6): white noise plus 1st-order Gauss–Markov
//! biases, each channel sampled by a zero-order hold at its own rate.
//!
//! Every channel draws from its own ChaCha8 stream (`seed`, stream id below), so adding a
//! channel or a buoy never reshuffles the numbers of the others, and every channel draws
//! a fixed count of numbers per sample whatever its σ, outages or dropouts.

pub mod buoy_fix;
pub mod config;
pub mod depth;
pub mod dvl;
pub mod gauss_markov;
pub mod hold;
pub mod inertial;
pub mod range;

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

pub use config::SensorsConfig;

use crate::buoy::BuoyConfig;
use crate::channel::Channel;
use crate::measurement::{Measurement, MeasurementKind};
use crate::state::State12;

use buoy_fix::BuoyFixChannel;
use depth::DepthChannel;
use dvl::DvlChannel;
use hold::SampleClock;
use inertial::{wrap_attitude, Vec3Channel};
use range::RangeChannel;

/// RNG stream ids: fixed per channel (and per buoy), never reused.
pub mod stream {
    /// IMU velocity channel.
    pub const IMU_VELOCITY: u64 = 1;
    /// Attitude channel.
    pub const ATTITUDE: u64 = 2;
    /// Angular-rate channel.
    pub const ANGULAR_RATE: u64 = 3;
    /// DVL.
    pub const DVL: u64 = 4;
    /// Depth.
    pub const DEPTH: u64 = 5;
    /// Shared sound-speed error.
    pub const SOUND_SPEED: u64 = 6;
    /// Range link of buoy i: `RANGE + i`.
    pub const RANGE: u64 = 1000;
    /// GPS of buoy i: `BUOY_FIX + i`.
    pub const BUOY_FIX: u64 = 2000;
    /// Random walk of buoy i: `BUOY_WALK + i`.
    pub const BUOY_WALK: u64 = 3000;
}

/// The RNG of stream `id` under `seed`.
pub fn rng(seed: u64, id: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(id);
    r
}

/// The order in which samples with equal times are emitted: codes first (the input that
/// applies from this instant), buoy fixes before ranges (a ping carries the fresh fix).
pub const EMISSION_ORDER: [Channel; Channel::COUNT] = [
    Channel::ThrusterCodes,
    Channel::ImuVelocity,
    Channel::Attitude,
    Channel::AngularRate,
    Channel::Dvl,
    Channel::Depth,
    Channel::BuoyFix,
    Channel::SlantRange,
];

/// What the sensors see at a sample instant.
pub struct World<'a> {
    /// Vehicle state [η; ν].
    pub x: &'a State12,
    /// Thruster codes applied from this instant.
    pub codes: &'a [f64; 6],
    /// Buoy configuration (outage windows).
    pub buoys: &'a [BuoyConfig],
    /// True buoy positions.
    pub buoy_positions: &'a [Vector3<f64>],
}

/// All sensor channels of a mission.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SensorSuite {
    codes: SampleClock,
    imu_velocity: Vec3Channel,
    attitude: Vec3Channel,
    angular_rate: Vec3Channel,
    dvl: DvlChannel,
    depth: DepthChannel,
    buoy_fix: BuoyFixChannel,
    range: RangeChannel,
}

impl SensorSuite {
    /// The suite for `config` with `buoys` at their initial positions `buoy_positions`.
    pub fn new(
        config: &SensorsConfig,
        buoys: &[BuoyConfig],
        buoy_positions: &[Vector3<f64>],
        seed: u64,
    ) -> Self {
        let n = buoys.len() as u64;
        Self {
            codes: SampleClock::new(config.thruster_codes.rate),
            imu_velocity: Vec3Channel::new(&config.imu_velocity, rng(seed, stream::IMU_VELOCITY)),
            attitude: Vec3Channel::new(&config.attitude, rng(seed, stream::ATTITUDE)),
            angular_rate: Vec3Channel::new(&config.angular_rate, rng(seed, stream::ANGULAR_RATE)),
            dvl: DvlChannel::new(&config.dvl, rng(seed, stream::DVL)),
            depth: DepthChannel::new(&config.depth, rng(seed, stream::DEPTH)),
            buoy_fix: BuoyFixChannel::new(
                config.buoy_fix.rate,
                buoys,
                buoy_positions,
                (0..n).map(|i| rng(seed, stream::BUOY_FIX + i)).collect(),
            ),
            range: RangeChannel::new(
                &config.range,
                (0..n).map(|i| rng(seed, stream::RANGE + i)).collect(),
                rng(seed, stream::SOUND_SPEED),
            ),
        }
    }

    fn clock(&self, c: Channel) -> &SampleClock {
        match c {
            Channel::ThrusterCodes => &self.codes,
            Channel::ImuVelocity => &self.imu_velocity.clock,
            Channel::Attitude => &self.attitude.clock,
            Channel::AngularRate => &self.angular_rate.clock,
            Channel::Dvl => &self.dvl.clock,
            Channel::Depth => &self.depth.clock,
            Channel::BuoyFix => &self.buoy_fix.clock,
            Channel::SlantRange => &self.range.clock,
        }
    }

    /// The channel with the earliest pending sample and its time (ties: [`EMISSION_ORDER`]).
    pub fn next(&self) -> (Channel, f64) {
        let first = EMISSION_ORDER[0];
        let mut best = (first, self.clock(first).next_time());
        for &c in &EMISSION_ORDER[1..] {
            let t = self.clock(c).next_time();
            if t < best.1 {
                best = (c, t);
            }
        }
        best
    }

    /// The earliest pending sample time and every channel whose next sample is at exactly
    /// that time, as a mask over [`EMISSION_ORDER`] (bit i: `EMISSION_ORDER[i]`). Emitting
    /// those channels in the order of their bits is what [`Self::next`] and [`Self::emit`]
    /// called in turn do (a pop only moves a channel's time later, strictly, so the
    /// channels left in the mask stay the earliest, in that order), with one scan of the
    /// clocks instead of one per sample: at the Table 6 rates every 0.02 s step has its
    /// samples at one instant, five to eight of them.
    #[inline]
    pub fn next_due(&self) -> (f64, u8) {
        earliest(&EMISSION_ORDER.map(|c| self.clock(c).next_time()))
    }

    /// Takes channel `c`'s pending sample of `world`, pushes it (or, for buoys, one per buoy)
    /// onto `out` and moves that channel's clock on. Non-finite samples are dropped, never
    /// emitted; the count dropped is returned.
    pub fn emit(&mut self, c: Channel, world: &World<'_>, out: &mut Vec<Measurement>) -> u64 {
        self.emit_inline::<false>(c, world, out)
    }

    /// [`Self::emit`] of every channel in `due` (a mask over [`EMISSION_ORDER`], as
    /// [`Self::next_due`] gives it), in the order of its bits: what `emit` called once per
    /// bit does, the same samples in the same order. One call per instant, each channel's
    /// arm inlined behind a test of its bit (the simulator's 0.02 s step has five to eight
    /// samples at one instant; one call each cost a call's register saves and restores and
    /// the dispatch on `c`). Returns the count dropped as non-finite.
    #[inline]
    pub fn emit_due(&mut self, due: u8, world: &World<'_>, out: &mut Vec<Measurement>) -> u64 {
        crate::simd::with_avx(EmitDue {
            suite: self,
            due,
            world,
            out,
        })
    }

    /// The body of [`Self::emit`], inlined into it and into [`Self::emit_due`] (whose
    /// loop over [`EMISSION_ORDER`] dispatches on `c`); `INLINE_SAMPLES`: the channels'
    /// samples always inlined (`emit_due`'s AVX copy) or left to the compiler (`emit` and
    /// the baseline copy, where inlining them measured slower: 1.014×, the twelfth session).
    #[inline(always)]
    fn emit_inline<const INLINE_SAMPLES: bool>(
        &mut self,
        c: Channel,
        world: &World<'_>,
        out: &mut Vec<Measurement>,
    ) -> u64 {
        let t = self.clock(c).next_time();
        let x = world.x;
        let v3 = |i: usize| Vector3::new(x[i], x[i + 1], x[i + 2]);
        // Each arm pushes its own variant (`push_finite`) rather than all arms merging into
        // one `Option<MeasurementKind>` that is checked and pushed after the match: one
        // stack copy of the sample fewer (the merged value was stored field by field and
        // reloaded by wider loads, which cannot be forwarded from those stores).
        match c {
            Channel::ThrusterCodes => {
                self.codes.pop();
                push_finite(out, t, MeasurementKind::ThrusterCodes(*world.codes))
            }
            Channel::ImuVelocity => {
                self.imu_velocity.clock.pop();
                // eq. (24)
                let v = self.imu_velocity.sample_with::<INLINE_SAMPLES>(&v3(6));
                push_finite(out, t, MeasurementKind::ImuVelocity(v))
            }
            Channel::Attitude => {
                self.attitude.clock.pop();
                // eq. (25) as corrected: attitude φ θ ψ with roll and heading wrapped
                let a = wrap_attitude(self.attitude.sample_with::<INLINE_SAMPLES>(&v3(3)));
                push_finite(out, t, MeasurementKind::Attitude(a))
            }
            Channel::AngularRate => {
                self.angular_rate.clock.pop();
                let w = self.angular_rate.sample_with::<INLINE_SAMPLES>(&v3(9));
                push_finite(out, t, MeasurementKind::AngularRate(w))
            }
            Channel::Dvl => {
                self.dvl.clock.pop();
                // eq. (27)
                let kind = self.dvl.sample_with::<INLINE_SAMPLES>(&v3(6));
                push_finite(out, t, kind)
            }
            Channel::Depth => {
                self.depth.clock.pop();
                // eq. (26)
                let z = self.depth.sample(x[2]);
                push_finite(out, t, MeasurementKind::Depth(z))
            }
            Channel::BuoyFix => {
                self.buoy_fix.clock.pop();
                self.buoy_fix
                    .sample(t, world.buoys, world.buoy_positions, out);
                0
            }
            Channel::SlantRange => {
                self.range.clock.pop();
                self.range.sample(
                    t,
                    &v3(0),
                    world.buoys,
                    world.buoy_positions,
                    self.buoy_fix.reported(),
                    out,
                );
                0
            }
        }
    }

    /// True when pings are on their way to the vehicle (time-of-flight ranges).
    pub fn pings_in_flight(&self) -> bool {
        !self.range.pending().is_empty()
    }

    /// The range channel (its pending pings, its time-of-flight switch).
    pub fn range(&self) -> &RangeChannel {
        &self.range
    }

    /// Receives pending ping `k` at `t_r` with the vehicle at `p` (see
    /// [`RangeChannel::receive`]); returns the count dropped as non-finite.
    pub fn receive(
        &mut self,
        k: usize,
        t_r: f64,
        p: &Vector3<f64>,
        out: &mut Vec<Measurement>,
    ) -> u64 {
        self.range.receive(k, t_r, p, out)
    }

    /// The latest fix each buoy broadcast.
    pub fn reported_buoy_positions(&self) -> &[Vector3<f64>] {
        self.buoy_fix.reported()
    }

    /// The sensor biases now: IMU velocity, attitude, angular rate (truth for consistency
    /// checks of filters that estimate them).
    pub fn inertial_biases(&self) -> [Vector3<f64>; 3] {
        [
            self.imu_velocity.bias(),
            self.attitude.bias(),
            self.angular_rate.bias(),
        ]
    }

    /// Per-buoy range biases and the sound-speed fraction now.
    pub fn range_biases(&self) -> (Vec<f64>, f64) {
        self.range.biases()
    }
}

/// The body of [`SensorSuite::emit_due`], compiled twice by [`crate::simd::with_avx`]: the
/// AVX copy (no FMA: the same operations, the same bits) with the channels' samples inlined
/// into it, the baseline copy without.
struct EmitDue<'a, 'w> {
    suite: &'a mut SensorSuite,
    due: u8,
    world: &'a World<'w>,
    out: &'a mut Vec<Measurement>,
}

impl crate::simd::Kernel for EmitDue<'_, '_> {
    type Out = u64;

    #[inline(always)]
    fn run<const AVX: bool>(self) -> u64 {
        let mut dropped = 0;
        for (i, &c) in EMISSION_ORDER.iter().enumerate() {
            if self.due & (1 << i) != 0 {
                dropped += self.suite.emit_inline::<AVX>(c, self.world, self.out);
            }
        }
        dropped
    }
}

/// The least of the clocks' times and the mask of the times equal to it (bit i: `times[i]`),
/// as a scan for the first strictly smaller time and a compare of each finds them.
///
/// On x86-64 through SSE2 (the baseline, no run-time check): the minimum of the four pairs'
/// minima, then four equality compares and their sign masks (≈ 20 instructions, where the
/// scan's serial compares and the mask's eight shifted bits took ≈ 90 a step). The same
/// value and mask: a clock's time is k/rate with k ≥ 1 and rate finite and positive, or +∞
/// (a disabled clock), so never NaN or zero, and for such values `min` is associative and
/// commutative and its result is one of the times, the one the scan keeps (a test compares
/// the two forms, ties and infinities included).
#[inline(always)]
pub(crate) fn earliest(times: &[f64; Channel::COUNT]) -> (f64, u8) {
    #[cfg(target_arch = "x86_64")]
    {
        earliest_sse2(times)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        earliest_scan(times)
    }
}

/// [`earliest`] as a scan (the reference, and the form off x86-64).
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
pub(crate) fn earliest_scan(times: &[f64; Channel::COUNT]) -> (f64, u8) {
    let mut t = times[0];
    for &ti in &times[1..] {
        if ti < t {
            t = ti;
        }
    }
    let mut due = 0u8;
    for (i, &ti) in times.iter().enumerate() {
        due |= u8::from(ti == t) << i;
    }
    (t, due)
}

/// [`earliest`] with SSE2, two times to a register.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
#[allow(
    unsafe_code,
    reason = "SSE2 intrinsics (the x86-64 baseline) on a local array"
)]
fn earliest_sse2(times: &[f64; Channel::COUNT]) -> (f64, u8) {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of the x86-64 baseline; the loads read `times`' eight elements.
    unsafe {
        let p = times.as_ptr();
        let a = [
            _mm_loadu_pd(p),
            _mm_loadu_pd(p.add(2)),
            _mm_loadu_pd(p.add(4)),
            _mm_loadu_pd(p.add(6)),
        ];
        let m = _mm_min_pd(_mm_min_pd(a[0], a[1]), _mm_min_pd(a[2], a[3]));
        let m = _mm_min_pd(m, _mm_unpackhi_pd(m, m));
        let t = _mm_unpacklo_pd(m, m);
        let bits = |i: usize| _mm_movemask_pd(_mm_cmpeq_pd(a[i], t)) << (2 * i);
        let due = bits(0) | bits(1) | bits(2) | bits(3);
        (_mm_cvtsd_f64(t), due as u8)
    }
}

/// Pushes the sample `kind` at `t` onto `out` if it is finite; the count dropped (0 or 1).
#[inline(always)]
fn push_finite(out: &mut Vec<Measurement>, t: f64, kind: MeasurementKind) -> u64 {
    if kind.is_finite() {
        out.push(Measurement { t, kind });
        0
    } else {
        1
    }
}

#[cfg(test)]
mod tests;
