//! The **filter-model bound**: the posterior Cramér–Rao recursion (Tichavský, Muravchik &
//! Nehorai 1998) run with the *default mode's own* stochastic model — its states, its tuned
//! Q and its sensor R — along the true trajectory: J ← (Q + F J⁻¹ Fᵀ)⁻¹ between measurements
//! and J ← J + Σ HᵀR⁻¹H at each, F and H evaluated at the truth, in covariance form
//! (B = J⁻¹: B ← F B Fᵀ + Q, B ← (B⁻¹ + hᵀ r⁻¹ h)⁻¹ one scalar at a time).
//!
//! It is **not a lower bound on what a filter can reach**: it is what the filter's covariance
//! would be if the filter's model were the truth, so "RMSE ≈ filter-model bound" says the
//! filter is self-consistent, nothing more. The truth's own bound, from the scenario's noise,
//! biases, buoy motion and disturbances and independent of the filter's tuning, is
//! [`super::pcrlb`].

use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

use crate::measurement::MeasurementKind;
use crate::nav::process::{predict_covariance, Process};
use crate::nav::tight::{self, CovN, StateN};
use crate::nav::update::{update, Batch};
use crate::nav::NavConfig;
use crate::state::State12;
use crate::vehicle::Vehicle;

/// The bound's recursion state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FilterModelBound {
    b: CovN,
    process: Process,
    config: NavConfig,
    t: f64,
    tau: Vector6<f64>,
    sum_var: [f64; 3],
    n: u64,
    current: nalgebra::Vector3<f64>,
    /// The last broadcast position of each buoy with states (fused once, as the filter does).
    last_fix: [Option<nalgebra::Vector2<f64>>; tight::BUOY_STATES],
}

fn augmented(truth: &State12) -> StateN {
    let mut x = StateN::zeros();
    x.fixed_rows_mut::<12>(0).copy_from(truth);
    x
}

impl FilterModelBound {
    /// Starts at `t0` with J₀⁻¹ = the default mode's initial covariance.
    pub fn new(config: &NavConfig, vehicle: Vehicle, t0: f64) -> Self {
        Self {
            b: tight::initial_covariance(config),
            process: Process::new(vehicle, config.process, config.jacobian_period),
            config: config.clone(),
            t: t0,
            tau: Vector6::zeros(),
            sum_var: [0.0; 3],
            n: 0,
            current: nalgebra::Vector3::zeros(),
            last_fix: [None; tight::BUOY_STATES],
        }
    }

    /// The bound's time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The true water current at the vehicle (NED), where the linearisation needs it.
    pub fn set_current(&mut self, current: nalgebra::Vector3<f64>) {
        if current.iter().all(|v| v.is_finite()) {
            self.current = current;
        }
    }

    /// Known thruster codes from now on.
    pub fn set_codes(&mut self, codes: &[f64; 6]) {
        let tau = self.process.thrust(codes);
        if tau.iter().all(|v| v.is_finite()) {
            self.tau = tau;
        }
    }

    /// J ← (Q + F J⁻¹ Fᵀ)⁻¹ from the bound's time to `t`, F at the true state.
    pub fn predict(&mut self, truth: &State12, t: f64) {
        let mut remaining = t - self.t;
        if !(remaining > 0.0) {
            return;
        }
        let steps = (remaining / self.config.max_step).ceil().max(1.0) as u64;
        let dt = remaining / steps as f64;
        for k in 0..steps {
            let h = if k + 1 == steps { remaining } else { dt };
            let f = self
                .process
                .jacobian(truth, &self.tau, &self.current, h, false);
            let g = self.process.current_jacobian();
            // the vertical current's and the buoy drift's parts of the filter's Φ (their
            // means are not needed here), as the filter applies them
            if tight::vertical_current_on(&self.config) {
                let g_d = self.process.vertical_current_jacobian();
                tight::apply_vertical_current(&mut self.b, &g_d, h);
            }
            tight::apply_buoy_drift(&mut StateN::zeros(), &mut self.b, h);
            predict_covariance(
                &mut self.b,
                &f,
                Some((&g, tight::CURRENT)),
                h,
                &tight::decay(&self.config, h),
                &tight::process_noise(&self.config, h),
            );
            remaining -= h;
        }
        self.t = t;
    }

    /// J ← J + HᵀR⁻¹H for one measurement, H at the true state.
    pub fn measure(&mut self, truth: &State12, kind: &MeasurementKind) {
        if let MeasurementKind::ThrusterCodes(c) = kind {
            self.set_codes(c);
            return;
        }
        let mut x = augmented(truth);
        // the buoy states (the filter's first two buoys) at the broadcast position; a new
        // broadcast position is a fix of them, as in the filter (a repeated one is not)
        let broadcast = match kind {
            MeasurementKind::SlantRange {
                buoy,
                buoy_position,
                ..
            } => Some((*buoy, *buoy_position)),
            MeasurementKind::BuoyFix { buoy, position } => Some((*buoy, *position)),
            _ => None,
        };
        if let Some((buoy, pos)) = broadcast {
            let Some(bi) = tight::buoy_index(buoy) else {
                if let MeasurementKind::BuoyFix { .. } = kind {
                    return;
                }
                return self.fuse(&x, kind);
            };
            x[bi] = pos.x;
            x[bi + 1] = pos.y;
            if self.last_fix[buoy].is_none() {
                // the first broadcast position initialises the buoy, as in the filter
                self.last_fix[buoy] = Some(pos.xy());
                let var = tight::fix_variance(&self.config);
                for i in [bi, bi + 1] {
                    for j in 0..tight::N {
                        self.b[(i, j)] = 0.0;
                        self.b[(j, i)] = 0.0;
                    }
                    self.b[(i, i)] = var;
                }
            } else if self.last_fix[buoy] != Some(pos.xy()) {
                self.last_fix[buoy] = Some(pos.xy());
                let fix = MeasurementKind::BuoyFix {
                    buoy,
                    position: pos,
                };
                self.fuse(&x, &fix);
            }
            if let MeasurementKind::BuoyFix { .. } = kind {
                return;
            }
        }
        self.fuse(&x, kind);
    }

    /// J ← J + HᵀR⁻¹H for one measurement with H at `x`.
    fn fuse(&mut self, x: &StateN, kind: &MeasurementKind) {
        let Some(mut b) = tight::batch(
            x,
            kind,
            &self.config,
            self.config.sigma_buoy_position.powi(2),
        ) else {
            return;
        };
        // zero innovations: only the information matters
        b.y = [0.0; 3];
        let mut xs = *x;
        let _ = update(&mut xs, &mut self.b, &Batch { ..b }, f64::INFINITY);
    }

    /// Records the current position bound for the time average.
    pub fn sample(&mut self) {
        for i in 0..3 {
            self.sum_var[i] += self.b[(i, i)];
        }
        self.n += 1;
    }

    /// Current lower bound on the position variance [x, y, z], m².
    pub fn position_variance(&self) -> [f64; 3] {
        [self.b[(0, 0)], self.b[(1, 1)], self.b[(2, 2)]]
    }

    /// Root of the time-averaged position bound (comparable with an RMSE), m.
    pub fn rms_bound(&self) -> [f64; 3] {
        let n = self.n.max(1) as f64;
        [
            (self.sum_var[0] / n).sqrt(),
            (self.sum_var[1] / n).sqrt(),
            (self.sum_var[2] / n).sqrt(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::ProcessKind;
    use nalgebra::Vector3;

    #[test]
    fn bound_for_a_static_vehicle_matches_closed_form() {
        // Ranges from two buoys at right angles through the vehicle's horizontal position:
        // after n range pairs the horizontal information is J0 + n/σ² per axis (lines of
        // sight along x and y). Between the pairs the prediction has zero length, then a
        // second phase checks that prediction with unknown velocity only loosens the bound.
        let cfg = NavConfig {
            process: ProcessKind::ConstantVelocity,
            q_position: 0.0,
            q_attitude: 0.0,
            q_velocity: 0.0,
            q_rate: 0.0,
            range_bias_sigma: 0.0,
            range_scale_sigma: 0.0,
            current_sigma: 0.0,
            sigma_buoy_position: 0.0,
            ..NavConfig::default()
        };
        let mut c = FilterModelBound::new(&cfg, Vehicle::mmt300(), 0.0);
        let truth = State12::zeros();
        let b1 = Vector3::new(-50.0, 0.0, 0.0);
        let b2 = Vector3::new(0.0, -50.0, 0.0);
        let n = 10;
        for _ in 1..=n {
            c.predict(&truth, 0.0);
            for (i, b) in [b1, b2].iter().enumerate() {
                c.measure(
                    &truth,
                    &MeasurementKind::SlantRange {
                        buoy: i,
                        range: 50.0,
                        buoy_position: *b,
                        emitted: None,
                    },
                );
            }
        }
        let want = 1.0 / (1.0 / cfg.init_variance + n as f64 / cfg.sigma_range.powi(2));
        let v = c.position_variance();
        // the range-scale state keeps a 1e-14 variance floor: ρ²·1e-14 = 2.5e-11 m² of
        // common-mode error that averaging cannot remove, 2.5e-6 of `want`
        assert!((v[0] - want).abs() / want < 1e-5, "{} vs {want}", v[0]);
        assert!((v[1] - want).abs() / want < 1e-5);
        // depth is not observed by ranges from surface buoys in the horizontal plane
        assert!((v[2] - cfg.init_variance).abs() < 1e-9);
        c.sample();
        assert!((c.rms_bound()[0] - v[0].sqrt()).abs() < 1e-15);
        c.predict(&truth, 1.0);
        assert!(c.position_variance()[0] > v[0]);
    }
}
