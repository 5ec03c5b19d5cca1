//! Slant ranges to every buoy (§3.1, eq. 28 applied to the range as the HNCS measures it):
//! r̃ = ‖p − p_b‖·(1 + s) + b + w (+ outlier), where w is white (Table 2 σ), b a per-buoy
//! Gauss–Markov bias, s a sound-speed error (fraction of range, one Gauss–Markov process
//! shared by all buoys: they ping through the same water), an outlier adds U(0, M) with
//! probability p_o (multipath paths are longer), and a ping is lost with probability p_d.
//! Each range carries the buoy position the buoy broadcast (its latest GPS fix, Figure 1c).
//!
//! Two models of the acoustic travel time (`[sensors.range] time_of_flight`):
//! - **instantaneous** (`false`, the paper's): the range is stamped at the epoch t_k = k/rate
//!   and computed from both positions at t_k; `emitted` is `None`.
//! - **one-way travel time** (`true`; Figure 1b/c: synchronised clocks, scheduled broadcasts):
//!   buoy i emits at t_e = k/rate from p_b = p_b,i(t_e); the vehicle receives at the t_r that
//!   solves ‖p(t_r) − p_b‖ = c_w·(t_r − t_e), c_w = c/(1 + s) the true sound speed (c the
//!   nominal `sound_speed`, s the sound-speed error), with p(t) the vehicle's position linearly
//!   interpolated between truth steps. The modem measures the travel time and reports
//!   r̃ = c·(t_r − t_e) + b + w (+ outlier) = ‖p(t_r) − p_b‖·(1 + s) + b + w: the same error
//!   model as the instantaneous one, with the geometry of emission and reception. Stamped
//!   t_r, `emitted = Some(t_e)`, `buoy_position` the fix the buoy broadcast at t_e. The noise
//!   is drawn at emission (the same numbers as the instantaneous model draws), so the two
//!   models differ by the geometry alone: by ≈ u_r·r/c for a vehicle moving at u_r along the
//!   line of sight (10 cm at 1.5 m/s and 100 m).

use crate::normal::standard_normal;
use nalgebra::Vector3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::config::RangeConfig;
use super::gauss_markov::GaussMarkov;
use super::hold::SampleClock;
use crate::buoy::BuoyConfig;
use crate::measurement::{Measurement, MeasurementKind};

/// Per-buoy part of the range channel.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Link {
    rng: ChaCha8Rng,
    bias: GaussMarkov,
}

/// A ping on its way from a buoy to the vehicle (time-of-flight model): what the buoy sent and
/// the errors drawn at emission.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ping {
    /// Buoy index.
    pub buoy: usize,
    /// Emission time t_e, s.
    pub emitted: f64,
    /// True buoy position at emission, NED m.
    pub from: Vector3<f64>,
    /// The buoy's broadcast position (its latest fix) at emission.
    pub reported: Vector3<f64>,
    /// 1 + s: the reported range per metre of geometry, and c/c_w.
    pub scale: f64,
    /// Bias + white noise + outlier, m.
    pub error: f64,
}

impl Ping {
    /// The true travel speed c_w = c/(1 + s), m/s.
    fn speed(&self, c: f64) -> f64 {
        c / self.scale
    }

    /// Reception time on the vehicle segment p(t) = p0 + (p1 − p0)·(t − t0)/(t1 − t0),
    /// t ∈ [t0, t1), if the ping reaches the vehicle before t1: the root of
    /// g(t) = t − t_e − ‖p(t) − p_b‖/c_w, which is increasing (the vehicle is slower than sound),
    /// found by the fixed-point iteration t ← t_e + ‖p(t) − p_b‖/c_w (a contraction with
    /// factor |ṗ|/c_w ≈ 10⁻³: three to four iterations reach 10⁻¹³ s).
    pub fn reception(
        &self,
        c: f64,
        (t0, p0): (f64, &Vector3<f64>),
        (t1, p1): (f64, &Vector3<f64>),
    ) -> Option<f64> {
        let cw = self.speed(c);
        let dt = t1 - t0;
        let at = |t: f64| {
            if dt > 0.0 {
                p0 + (p1 - p0) * ((t - t0) / dt)
            } else {
                *p0
            }
        };
        // not yet there at the end of the segment
        if t1 - self.emitted - (p1 - self.from).norm() / cw <= 0.0 {
            return None;
        }
        let lo = t0.max(self.emitted);
        let mut t = lo;
        for _ in 0..50 {
            let next = self.emitted + (at(t) - self.from).norm() / cw;
            let done = (next - t).abs() <= 1e-13;
            t = next;
            if done {
                break;
            }
        }
        t.is_finite().then_some(t.clamp(lo, t1))
    }
}

/// The slant-range channel of all buoys, pinged together.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RangeChannel {
    /// The sample schedule.
    pub clock: SampleClock,
    links: Vec<Link>,
    sound_rng: ChaCha8Rng,
    sound_speed: GaussMarkov,
    sigma: f64,
    outlier_probability: f64,
    outlier_magnitude: f64,
    dropout_probability: f64,
    time_of_flight: bool,
    /// Nominal speed of sound c, m/s.
    c: f64,
    /// Pings emitted and not yet received (time-of-flight model), in emission order.
    pending: Vec<Ping>,
}

impl RangeChannel {
    /// One link per buoy on `link_rngs` (one stream each), the shared sound-speed error on
    /// `sound_rng`. Biases start stationary.
    pub fn new(
        config: &RangeConfig,
        link_rngs: Vec<ChaCha8Rng>,
        mut sound_rng: ChaCha8Rng,
    ) -> Self {
        let clock = SampleClock::new(config.rate);
        let dt = clock.period();
        let links = link_rngs
            .into_iter()
            .map(|mut rng| {
                let bias = GaussMarkov::new(config.bias_sigma, config.bias_tau, dt, &mut rng);
                Link { rng, bias }
            })
            .collect();
        let sound_speed = GaussMarkov::new(
            config.sound_speed_sigma,
            config.sound_speed_tau,
            dt,
            &mut sound_rng,
        );
        Self {
            clock,
            links,
            sound_rng,
            sound_speed,
            sigma: config.sigma,
            outlier_probability: config.outlier_probability,
            outlier_magnitude: config.outlier_magnitude,
            dropout_probability: config.dropout_probability,
            time_of_flight: config.time_of_flight,
            c: config.sound_speed,
            pending: Vec::with_capacity(8),
        }
    }

    /// Ranges at time `t` from vehicle position `p` to every buoy (true positions `truth`,
    /// broadcast positions `reported`), pushed in buoy order. Every link draws the same five
    /// numbers whether or not its ping is lost, so dropouts do not reshuffle later samples.
    /// With time of flight the pings are emitted at `t` instead (`p` unused) and wait in
    /// [`RangeChannel::pending`] for [`RangeChannel::receive`].
    #[allow(clippy::too_many_arguments)]
    pub fn sample(
        &mut self,
        t: f64,
        p: &Vector3<f64>,
        buoys: &[BuoyConfig],
        truth: &[Vector3<f64>],
        reported: &[Vector3<f64>],
        out: &mut Vec<Measurement>,
    ) {
        let s = self.sound_speed.step(&mut self.sound_rng);
        for (i, link) in self.links.iter_mut().enumerate() {
            let b = link.bias.step(&mut link.rng);
            let w: f64 = standard_normal(&mut link.rng);
            let u_drop: f64 = link.rng.gen();
            let u_out: f64 = link.rng.gen();
            let u_mag: f64 = link.rng.gen();
            if u_drop < self.dropout_probability || buoys[i].silent_at(t) {
                continue;
            }
            let outlier = if u_out < self.outlier_probability {
                u_mag * self.outlier_magnitude
            } else {
                0.0
            };
            if self.time_of_flight {
                self.pending.push(Ping {
                    buoy: i,
                    emitted: t,
                    from: truth[i],
                    reported: reported[i],
                    scale: 1.0 + s,
                    error: b + self.sigma * w + outlier,
                });
                continue;
            }
            let geometric = (p - truth[i]).norm();
            let mut range = geometric * (1.0 + s) + b + self.sigma * w;
            if u_out < self.outlier_probability {
                range += outlier;
            }
            let kind = MeasurementKind::SlantRange {
                buoy: i,
                range,
                buoy_position: reported[i],
                emitted: None,
            };
            if kind.is_finite() {
                out.push(Measurement { t, kind });
            }
        }
    }

    /// True when the time-of-flight model is on.
    pub fn time_of_flight(&self) -> bool {
        self.time_of_flight
    }

    /// Pings on their way (time-of-flight model).
    pub fn pending(&self) -> &[Ping] {
        &self.pending
    }

    /// The earliest reception among the pending pings on the vehicle segment from (t0, p0) to
    /// (t1, p1), as (index into [`RangeChannel::pending`], t_r), if one arrives before t1.
    pub fn next_reception(
        &self,
        a: (f64, &Vector3<f64>),
        b: (f64, &Vector3<f64>),
    ) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (k, ping) in self.pending.iter().enumerate() {
            if let Some(t) = ping.reception(self.c, a, b) {
                if best.is_none_or(|(_, tb)| t < tb) {
                    best = Some((k, t));
                }
            }
        }
        best
    }

    /// Receives pending ping `k` at time `t_r` with the vehicle at `p`: pushes the range
    /// c·(t_r − t_e) + errors, computed as ‖p − p_b‖·(1 + s) + errors. Returns 1 if the
    /// sample was not finite (dropped), else 0.
    pub fn receive(
        &mut self,
        k: usize,
        t_r: f64,
        p: &Vector3<f64>,
        out: &mut Vec<Measurement>,
    ) -> u64 {
        let ping = self.pending.remove(k);
        let kind = MeasurementKind::SlantRange {
            buoy: ping.buoy,
            range: (p - ping.from).norm() * ping.scale + ping.error,
            buoy_position: ping.reported,
            emitted: Some(ping.emitted),
        };
        if kind.is_finite() && t_r.is_finite() {
            out.push(Measurement { t: t_r, kind });
            0
        } else {
            1
        }
    }

    /// The current per-buoy range biases and the shared sound-speed fraction (for tests).
    pub fn biases(&self) -> (Vec<f64>, f64) {
        (
            self.links.iter().map(|l| l.bias.value()).collect(),
            self.sound_speed.value(),
        )
    }
}
