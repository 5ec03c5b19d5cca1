//! Default mode, tightly coupled: the 12 states of eq. (6) plus Gauss–Markov bias states, each
//! sensor fused as its own gated update, each slant range a scalar ‖p − b_i‖(1 + s) − r_i with
//! its own Jacobian (as ArduPilot EKF3 and PX4 EKF2 fuse range beacons).
//!
//! State layout ([`N`] = 21): `0..12` [η; ν]; `12..15` IMU velocity bias (eq. 24);
//! `15..18` attitude (AHRS) bias (eq. 25); `18` relative range scale error s (sound speed);
//! `19..21` the water current at the vehicle, north and east (m/s), which enters eq. (3)
//! through the relative velocity and which the paper's filter does not model.
//! Angular-rate bias is not a state (the rates barely touch position): its variance is added
//! to the rate R. Additive range bias (eq. 28) and the buoy-position noise are added to the
//! range R as well.

use nalgebra::{SMatrix, SVector, Vector6};

use super::config::NavConfig;
use super::process::{condition, predict_covariance, Process};
use super::update::{update, Batch, Row, UpdateResult};
use crate::angle::wrap_pi;
use crate::measurement::MeasurementKind;
use crate::state::{self, State12};

/// State dimension of the default mode.
pub const N: usize = 21;
/// First IMU velocity bias index.
pub const IMU_BIAS: usize = 12;
/// First attitude bias index.
pub const ATT_BIAS: usize = 15;
/// Range scale error index.
pub const RANGE_SCALE: usize = 18;
/// First water-current index (north, then east).
pub const CURRENT: usize = 19;

/// The augmented state.
pub type StateN = SVector<f64, N>;
/// Its covariance.
pub type CovN = SMatrix<f64, N, N>;

/// Initial covariance: `init_variance` on the navigation states, the stationary bias
/// variances on the bias states.
pub fn initial_covariance(cfg: &NavConfig) -> CovN {
    let mut p = CovN::zeros();
    for i in 0..12 {
        p[(i, i)] = cfg.init_variance;
    }
    for i in 0..3 {
        p[(IMU_BIAS + i, IMU_BIAS + i)] = cfg.imu_bias_sigma.powi(2).max(1e-12);
        p[(ATT_BIAS + i, ATT_BIAS + i)] = cfg.attitude_bias_sigma.powi(2).max(1e-12);
    }
    p[(RANGE_SCALE, RANGE_SCALE)] = cfg.range_scale_sigma.powi(2).max(1e-14);
    for i in 0..2 {
        p[(CURRENT + i, CURRENT + i)] = cfg.current_sigma.powi(2).max(1e-14);
    }
    p
}

/// Variance caps of the bias states: ten times their stationary variance (the diagonal of
/// [`initial_covariance`], computed directly: this runs after every predict and update).
pub fn bias_caps(cfg: &NavConfig) -> StateN {
    let mut c = StateN::from_element(10.0 * cfg.init_variance);
    let imu = 10.0 * cfg.imu_bias_sigma.powi(2).max(1e-12);
    let att = 10.0 * cfg.attitude_bias_sigma.powi(2).max(1e-12);
    for i in 0..3 {
        c[IMU_BIAS + i] = imu;
        c[ATT_BIAS + i] = att;
    }
    c[RANGE_SCALE] = 10.0 * cfg.range_scale_sigma.powi(2).max(1e-14);
    let cur = 10.0 * cfg.current_sigma.powi(2).max(1e-14);
    c[CURRENT] = cur;
    c[CURRENT + 1] = cur;
    c
}

/// Gauss–Markov decay factors e^{−dt/τ} (1 on the navigation states).
pub fn decay(cfg: &NavConfig, dt: f64) -> StateN {
    let mut d = StateN::from_element(1.0);
    let a = (-dt / cfg.imu_bias_tau).exp();
    let b = (-dt / cfg.attitude_bias_tau).exp();
    for i in 0..3 {
        d[IMU_BIAS + i] = a;
        d[ATT_BIAS + i] = b;
    }
    d[RANGE_SCALE] = (-dt / cfg.range_scale_tau).exp();
    let c = (-dt / cfg.current_tau).exp();
    d[CURRENT] = c;
    d[CURRENT + 1] = c;
    d
}

/// Diagonal discrete process noise over `dt`: q·dt on the navigation states, σ²(1 − e^{−2dt/τ})
/// on the biases (keeps their stationary variance σ²).
pub fn process_noise(cfg: &NavConfig, dt: f64) -> StateN {
    process_noise_with(cfg, dt, &decay(cfg, dt))
}

/// [`process_noise`] from the decay factors of the same `dt` (e^{−2dt/τ} = d², which saves
/// the exponentials in the prediction).
pub fn process_noise_with(cfg: &NavConfig, dt: f64, d: &StateN) -> StateN {
    let mut q = StateN::zeros();
    for i in 0..3 {
        q[state::X + i] = cfg.q_position * dt;
        q[state::PHI + i] = cfg.q_attitude * dt;
        q[state::U + i] = cfg.q_velocity * dt;
        q[state::P + i] = cfg.q_rate * dt;
        let a = d[IMU_BIAS + i];
        q[IMU_BIAS + i] = cfg.imu_bias_sigma.powi(2) * (1.0 - a * a);
        let b = d[ATT_BIAS + i];
        q[ATT_BIAS + i] = cfg.attitude_bias_sigma.powi(2) * (1.0 - b * b);
    }
    let s = d[RANGE_SCALE];
    q[RANGE_SCALE] = cfg.range_scale_sigma.powi(2) * (1.0 - s * s);
    let c = d[CURRENT];
    let qc = cfg.current_sigma.powi(2) * (1.0 - c * c);
    q[CURRENT] = qc;
    q[CURRENT + 1] = qc;
    q
}

/// The current estimate as a NED vector (down component zero).
pub fn current(x: &StateN) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(x[CURRENT], x[CURRENT + 1], 0.0)
}

/// Builds the update for one measurement at state `x`: rows, innovations and R. `None` for
/// channels that carry no update (inputs, buoy fixes) or a degenerate range (vehicle at the
/// buoy). `buoy_var` is the horizontal variance of the buoy position in a range (the
/// smoothed one's, or σ²_buoy of the configuration).
pub fn batch(x: &StateN, kind: &MeasurementKind, cfg: &NavConfig, buoy_var: f64) -> Option<Batch> {
    let mut b = Batch::default();
    match kind {
        MeasurementKind::ImuVelocity(z) => {
            let r = cfg.sigma_imu_velocity.powi(2);
            for i in 0..3 {
                let row = Row::new(&[(state::U + i, 1.0), (IMU_BIAS + i, 1.0)]);
                b.push(row, z[i] - x[state::U + i] - x[IMU_BIAS + i], r);
            }
        }
        MeasurementKind::Dvl { u, v, w } => {
            let r = cfg.sigma_dvl.powi(2);
            b.push(Row::unit(state::U), u - x[state::U], r);
            b.push(Row::unit(state::V), v - x[state::V], r);
            if let Some(w) = w {
                b.push(Row::unit(state::W), w - x[state::W], r);
            }
        }
        MeasurementKind::Depth(z) => {
            b.push(
                Row::unit(state::Z),
                z - x[state::Z],
                cfg.sigma_depth.powi(2),
            );
        }
        MeasurementKind::Attitude(z) => {
            let r = cfg.sigma_attitude.powi(2);
            for i in 0..3 {
                let row = Row::new(&[(state::PHI + i, 1.0), (ATT_BIAS + i, 1.0)]);
                let y = wrap_pi(z[i] - x[state::PHI + i] - x[ATT_BIAS + i]);
                b.push(row, y, r);
            }
        }
        MeasurementKind::AngularRate(z) => {
            let r = cfg.sigma_rate.powi(2) + cfg.rate_bias_sigma.powi(2);
            for i in 0..3 {
                b.push(Row::unit(state::P + i), z[i] - x[state::P + i], r);
            }
        }
        MeasurementKind::SlantRange {
            range,
            buoy_position,
            ..
        } => {
            let d = nalgebra::Vector3::new(
                x[state::X] - buoy_position.x,
                x[state::Y] - buoy_position.y,
                x[state::Z] - buoy_position.z,
            );
            let rho = d.norm();
            if !(rho > 1e-3) {
                return None;
            }
            let scale = 1.0 + x[RANGE_SCALE];
            let row = Row::new(&[
                (state::X, scale * d.x / rho),
                (state::Y, scale * d.y / rho),
                (state::Z, scale * d.z / rho),
                (RANGE_SCALE, rho),
            ]);
            let horiz = (d.x * d.x + d.y * d.y) / (rho * rho);
            let r = cfg.sigma_range.powi(2) + cfg.range_bias_sigma.powi(2) + horiz * buoy_var;
            b.push(row, range - scale * rho, r);
        }
        MeasurementKind::BuoyFix { .. } | MeasurementKind::ThrusterCodes(_) => return None,
    }
    Some(b)
}

/// The default-mode filter state.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TightFilter {
    /// Augmented state.
    pub x: StateN,
    /// Its covariance.
    pub p: CovN,
}

impl TightFilter {
    /// Starts at x̂0 with [`initial_covariance`], biases zero.
    pub fn new(x0: &State12, cfg: &NavConfig) -> Self {
        let mut x = StateN::zeros();
        x.fixed_rows_mut::<12>(0).copy_from(x0);
        Self {
            x,
            p: initial_covariance(cfg),
        }
    }

    /// One prediction step of `dt` seconds.
    pub fn predict(&mut self, process: &mut Process, tau: &Vector6<f64>, dt: f64, cfg: &NavConfig) {
        let nav: State12 = self.x.fixed_rows::<12>(0).into_owned();
        let c = current(&self.x);
        let f = process.jacobian(&nav, tau, &c, dt, false);
        let g = process.current_jacobian();
        let next = process.propagate(&nav, tau, &c, dt);
        if next.iter().all(|v| v.is_finite()) {
            self.x.fixed_rows_mut::<12>(0).copy_from(&next);
        }
        let d = decay(cfg, dt);
        for i in 12..N {
            self.x[i] *= d[i];
        }
        predict_covariance(
            &mut self.p,
            &f,
            Some((&g, CURRENT)),
            dt,
            &d,
            &process_noise_with(cfg, dt, &d),
        );
        condition(&mut self.x, &mut self.p, &bias_caps(cfg));
    }

    /// Fuses one measurement through the shared update step (`buoy_var`: see [`batch`]).
    pub fn fuse(
        &mut self,
        kind: &MeasurementKind,
        cfg: &NavConfig,
        gates: &[f64; 4],
        buoy_var: f64,
    ) -> Option<UpdateResult> {
        let b = batch(&self.x, kind, cfg, buoy_var)?;
        let res = update(&mut self.x, &mut self.p, &b, gates[b.m]);
        condition(&mut self.x, &mut self.p, &bias_caps(cfg));
        Some(res)
    }

    /// Controlled re-initialisation of the horizontal position to a two-circle fix with
    /// variance `var` per axis: cross-covariances of x and y are cleared.
    pub fn reset_position(&mut self, xy: &nalgebra::Vector2<f64>, var: f64) {
        self.x[state::X] = xy.x;
        self.x[state::Y] = xy.y;
        for i in [state::X, state::Y] {
            for j in 0..N {
                self.p[(i, j)] = 0.0;
                self.p[(j, i)] = 0.0;
            }
            self.p[(i, i)] = var;
        }
    }
}
