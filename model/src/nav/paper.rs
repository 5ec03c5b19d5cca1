//! Paper mode, eqs. (32)–(37), made discrete-time and multi-rate: the 12-state EKF over
//! [η; ν] with the shared process model, measurement = [slant-range fix x, y; depth;
//! attitude; MRC velocity; rates] with C = I, P0 = `paper_p0`·I, Q = 0, R of eq. (37).
//! Each sensor is fused when it arrives, through the rows of C = I that it provides; a
//! held (zero-order-hold) value is never fused twice. No innovation gate (the paper has none);
//! NIS is still computed and reported.
//!
//! MRC (eq. 36) needs the IMU and DVL velocities of the same instant: the first of the two to
//! arrive is held until its partner with the same timestamp arrives, or until time moves on,
//! when it is fused alone with its own channel.
//!
//! Where the state lives: the filter's x̂ and P are the navigator's
//! [`Estimate`](super::Estimate)'s `state` and `covariance` themselves, borrowed for each
//! operation through a [`PaperView`]; [`PaperFilter`] keeps only what the estimate does not
//! (the held velocity). Why: with its own copy, the navigator copied P (1152 bytes) into the
//! estimate after every measurement, ≈ 6 % of the paper-mode cycle (PERFORMANCE.md).

use nalgebra::{SVector, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::config::NavConfig;
use super::mrc::combine_velocity;
use super::process::{condition, predict_covariance, Process};
use super::update::{update, Batch, Row, UpdateResult};
use crate::angle::wrap_pi;
use crate::measurement::MeasurementKind;
use crate::state::{self, Cov12, State12};

/// A velocity sample waiting for its MRC partner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PendingVelocity {
    /// Sample time, s.
    pub t: f64,
    /// IMU velocity, if that channel sampled at `t`.
    pub imu: Option<[f64; 3]>,
    /// DVL velocity components, if that channel sampled at `t`.
    pub dvl: Option<[Option<f64>; 3]>,
}

/// The paper-mode filter's state besides x̂ and P (which the navigator's estimate holds,
/// module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PaperFilter {
    /// Velocity held for MRC pairing.
    pub pending: Option<PendingVelocity>,
}

impl PaperFilter {
    /// The filter `pending` over x̂ = `x`, P = `p`, for one operation.
    pub fn view<'a>(&'a mut self, x: &'a mut State12, p: &'a mut Cov12) -> PaperView<'a> {
        PaperView {
            x,
            p,
            pending: &mut self.pending,
        }
    }
}

/// P0 = `paper_p0`·I (eq. 37), the covariance x̂0 starts with.
pub fn initial_covariance(cfg: &NavConfig) -> Cov12 {
    Cov12::identity() * cfg.paper_p0
}

/// The paper-mode filter: x̂ and P where they are kept (the navigator's estimate, or any
/// pair a caller owns) and the held velocity.
#[derive(Debug)]
pub struct PaperView<'a> {
    /// [η; ν] estimate.
    pub x: &'a mut State12,
    /// Its covariance.
    pub p: &'a mut Cov12,
    /// Velocity held for MRC pairing.
    pub pending: &'a mut Option<PendingVelocity>,
}

/// Timestamps closer than this are "the same instant" for MRC pairing, s.
pub const SAME_INSTANT: f64 = 1e-9;

impl PaperView<'_> {
    /// One prediction step with Q = 0.
    pub fn predict(&mut self, process: &mut Process, tau: &Vector6<f64>, dt: f64) {
        // the paper's model has no current: f_e = 0
        let (f, next) = process.linearise_and_propagate(self.x, tau, &Vector3::zeros(), dt);
        if next.iter().all(|v| v.is_finite()) {
            *self.x = next;
        }
        predict_covariance(
            self.p,
            f,
            None,
            dt,
            &SVector::<f64, 12>::from_element(1.0),
            &SVector::<f64, 12>::zeros(), // Q = 0, eq. (37)
        );
        condition(self.x, self.p, &SVector::zeros());
    }

    /// Fuses rows `first..first+n` of C = I with values `z` (angles wrapped for φ θ ψ).
    pub fn fuse_rows(
        &mut self,
        first: usize,
        z: &[Option<f64>],
        cfg: &NavConfig,
    ) -> Option<UpdateResult> {
        let mut b = Batch::default();
        for (k, zk) in z.iter().enumerate() {
            if let Some(zk) = zk {
                let i = first + k;
                let mut y = zk - self.x[i];
                if (state::PHI..=state::PSI).contains(&i) {
                    y = wrap_pi(y);
                }
                b.push(Row::unit(i), y, cfg.paper_r[i]);
            }
        }
        if b.m == 0 {
            return None;
        }
        let res = update(self.x, self.p, &b, f64::INFINITY);
        condition(self.x, self.p, &SVector::zeros());
        Some(res)
    }

    /// Fuses the held velocity through MRC (eq. 36), rows u, v, w of C = I.
    pub fn flush(&mut self, cfg: &NavConfig) -> Option<UpdateResult> {
        let pv = self.pending.take()?;
        let c = combine_velocity(
            pv.imu,
            cfg.sigma_imu_velocity.powi(2),
            pv.dvl,
            cfg.sigma_dvl.powi(2),
        );
        let z = [
            c[0].map(|c| c.value),
            c[1].map(|c| c.value),
            c[2].map(|c| c.value),
        ];
        self.fuse_rows(state::U, &z, cfg)
    }

    /// Holds a velocity sample; returns the result of a fusion if this sample completed a
    /// pair (IMU + DVL at the same instant) or pushed out an incomplete one.
    pub fn hold_velocity(
        &mut self,
        t: f64,
        kind: &MeasurementKind,
        cfg: &NavConfig,
    ) -> Option<UpdateResult> {
        let mut out = None;
        let fits = |p: &PendingVelocity| {
            (p.t - t).abs() <= SAME_INSTANT
                && match kind {
                    MeasurementKind::ImuVelocity(_) => p.imu.is_none(),
                    _ => p.dvl.is_none(),
                }
        };
        if let Some(p) = &*self.pending {
            if !fits(p) {
                out = self.flush(cfg);
            }
        }
        let p = self.pending.get_or_insert(PendingVelocity {
            t,
            imu: None,
            dvl: None,
        });
        match kind {
            MeasurementKind::ImuVelocity(v) => p.imu = Some([v.x, v.y, v.z]),
            MeasurementKind::Dvl { u, v, w } => p.dvl = Some([Some(*u), Some(*v), *w]),
            _ => {}
        }
        if p.imu.is_some() && p.dvl.is_some() {
            out = self.flush(cfg);
        }
        out
    }

    /// Fuses a two-circle fix [x, y] (rows x, y of C = I).
    pub fn fuse_fix(
        &mut self,
        xy: &nalgebra::Vector2<f64>,
        cfg: &NavConfig,
    ) -> Option<UpdateResult> {
        self.fuse_rows(state::X, &[Some(xy.x), Some(xy.y)], cfg)
    }

    /// Fuses depth, attitude or rates (the rows they provide).
    pub fn fuse_direct(&mut self, kind: &MeasurementKind, cfg: &NavConfig) -> Option<UpdateResult> {
        let v3 = |v: &Vector3<f64>| [Some(v.x), Some(v.y), Some(v.z)];
        match kind {
            MeasurementKind::Depth(z) => self.fuse_rows(state::Z, &[Some(*z)], cfg),
            MeasurementKind::Attitude(a) => self.fuse_rows(state::PHI, &v3(a), cfg),
            MeasurementKind::AngularRate(w) => self.fuse_rows(state::P, &v3(w), cfg),
            _ => None,
        }
    }
}
