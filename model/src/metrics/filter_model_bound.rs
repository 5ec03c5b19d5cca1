//! The **filter-model bound**: the posterior Cramér–Rao recursion (Tichavský, Muravchik &
//! Nehorai 1998) run with the *default mode's own* stochastic model — its states, its tuned
//! Q and its sensor R — along the true trajectory: J ← (Q + F J⁻¹ Fᵀ)⁻¹ between measurements
//! and J ← J + Σ HᵀR⁻¹H at each, F and H evaluated at the truth (its state and, through
//! [`FilterModelBound::set_current`], its water current at the vehicle), in covariance form
//! (B = J⁻¹: B ← F B Fᵀ + Q, B ← (B⁻¹ + hᵀ r⁻¹ h)⁻¹ one scalar at a time).
//!
//! Q is the filter's own per prediction sub-step: the white PSD on ν = [u v w p q r] from the
//! commanded thrust ([`crate::nav::process_noise`], through [`Process::body_noise`], the call
//! the filter's prediction makes) at the bound's linearisation point, then
//! [`tight::process_noise_for`], the function the filter's prediction and the smoother's
//! backward pass build Q with. The constant full-thrust Q of the configuration
//! ([`NavConfig::body_process_noise_nu`]) is what [`Process::body_noise`] falls back to where
//! the commanded model does not apply (before the first thruster codes, model off). The bound
//! ran that constant Q while the filter ran the per-step one (from 5b05a28 to bec7ea0), so it
//! was the bound of a filter wider than the one it reports on, and it linearised at zero water
//! current. Measured with `cargo xtask demo --all-scenarios --runs 20 --no-fmu` on bec7ea0
//! and with the change (9fc2cee; before the mismatch factor states of d3012f1) (seeds 1–20,
//! after 20 s, x / y / z m; every other figure of the table and of `metrics.json` identical):
//! paper-disturbed 0.0095 / 0.0095 / 0.0071 → 0.0093 / 0.0093 / 0.0056, field 0.1192 / 0.1630
//! / 0.0051 → 0.1191 / 0.1630 / 0.0048, survey 0.1193 / 0.2029 / 0.0055 → 0.1188 / 0.2020 /
//! 0.0050, paper unchanged (0.0023 / 0.0039 / 0.0008: no disturbance, the constant floors).
//! The change is z's: the commanded thrust's Q on w is below the full-thrust bound, and with
//! it the bound's z meets the filter's RMSE (0.0056, 0.0048, 0.0048 m), where the constant Q
//! had made the filter look 1.06–1.27× conservative in z. Apart (the same command with the
//! per-step Q alone): pd 0.0093 / 0.0094 / 0.0055, field 0.1191 / 0.1630 / 0.0047, survey
//! 0.1192 / 0.2027 / 0.0050, so z is the Q's and the true current moves the survey's x / y by
//! −0.0004 / −0.0007 m and z elsewhere by +0.0001 m.
//!
//! It is **not a lower bound on what a filter can reach**: it is what the filter's covariance
//! would be if the filter's model were the truth, so "RMSE ≈ filter-model bound" says the
//! filter is self-consistent, nothing more. The truth's own bound, from the scenario's noise,
//! biases, buoy motion and disturbances and independent of the filter's tuning, is
//! [`super::pcrlb`].

use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

use crate::measurement::MeasurementKind;
use crate::nav::process::{heun_linearisation, predict_covariance, Process};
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
    /// The stabilisers' remainder's spread memory, as the filter keeps its own
    /// (`tight::SpreadMemory`), stepped at the truth's û_r and the bound's σ of u_r.
    #[serde(default)]
    spread: tight::SpreadMemory,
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
            // the filter's process model, its commanded-thrust process noise included
            // (`Navigator::new` builds it the same way)
            process: Process::new(vehicle, config.process, config.jacobian_period)
                .with_command_noise(&config.command_noise),
            config: config.clone(),
            t: t0,
            tau: Vector6::zeros(),
            sum_var: [0.0; 3],
            n: 0,
            current: nalgebra::Vector3::zeros(),
            last_fix: [None; tight::BUOY_STATES],
            spread: tight::SpreadMemory::default(),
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

    /// Known thruster codes from now on: τ and the commanded forces' thrust noise
    /// ([`Process::command`], as the navigator takes them).
    pub fn set_codes(&mut self, codes: &[f64; 6]) {
        let tau = self.process.command(codes);
        if tau.iter().all(|v| v.is_finite()) {
            self.tau = tau;
        }
    }

    /// J ← (Q + F J⁻¹ Fᵀ)⁻¹ from the bound's time to `t`, F and the per-step Q at the true
    /// state (the model's propagation of it over the sub-step gives Q's mean acceleration,
    /// as the filter's propagated estimate gives the filter's).
    pub fn predict(&mut self, truth: &State12, t: f64) {
        let mut remaining = t - self.t;
        if !(remaining > 0.0) {
            return;
        }
        let steps = (remaining / self.config.max_step).ceil().max(1.0) as u64;
        let dt = remaining / steps as f64;
        for k in 0..steps {
            let h = if k + 1 == steps { remaining } else { dt };
            self.step(truth, h);
            remaining -= h;
        }
        self.t = t;
    }

    /// One prediction sub-step of `h` seconds linearised at `truth`, the filter's
    /// `TightFilter::predict` in covariance form.
    fn step(&mut self, truth: &State12, h: f64) {
        // the same F as `Process::jacobian` (the filter's call), and the model's
        // propagated state that the per-step Q reads
        // the stabilizers' |u_r| under the bound's σ of u_r and their remainder, as the
        // filter's prediction takes them from its own P (`tight::filter_fin_remainder`)
        let mut xa = augmented(truth);
        xa[tight::CURRENT] = self.current.x;
        xa[tight::CURRENT + 1] = self.current.y;
        xa[tight::VERTICAL_CURRENT] = self.current.z;
        let sigma_u = tight::relative_surge_sigma(&xa, &self.b);
        let rot = tight::StepAttitude::of(&xa).rot;
        let (w, spread) = self.spread.step_at(&xa, &rot, sigma_u, &self.config, h);
        self.process
            .set_fin_speed_sigma(tight::fin_linearisation_sigma(sigma_u, spread));
        self.process
            .set_drag_sigma(tight::relative_velocity_sigma(&xa, &self.b));
        let (f, next) = self
            .process
            .linearise_and_propagate(truth, &self.tau, &self.current, h);
        let f = *f;
        let fin =
            tight::filter_fin_remainder(&xa, &self.b, self.process.vehicle(), &f, &self.config, w);
        let g = self.process.current_jacobian();
        let q_nu = self
            .process
            .body_noise(&self.config, &f, truth, &next, &self.current, h);
        // the mismatch factors', the vertical current's and the buoy drift's parts of the
        // filter's Φ (their means are not needed here), as the filter applies them
        if let Some(j) = tight::mismatch_columns(
            &self.process,
            &self.config,
            &f,
            truth,
            &next,
            &self.tau,
            &self.current,
            h,
        ) {
            tight::apply_mismatch(&mut self.b, &j, h);
        }
        if tight::vertical_current_on(&self.config) {
            let g_d = self.process.vertical_current_jacobian();
            tight::apply_vertical_current(&mut self.b, &g_d, h);
        }
        tight::apply_buoy_drift(&mut StateN::zeros(), &mut self.b, h);
        let d = tight::decay(&self.config, h);
        // Φ to the Heun step's order, as the filter's
        let (f, g) = heun_linearisation(&f, &g, h);
        predict_covariance(
            &mut self.b,
            &f,
            Some((&g, tight::CURRENT)),
            h,
            &d,
            &tight::process_noise_for(&self.config, h, &d, &q_nu),
        );
        if let Some(g) = &fin {
            tight::apply_fin_remainder(&mut self.b, g, h);
        }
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
    /// The bound's prediction is the filter's own P recursion: along a recorded default-mode
    /// run (paper-disturbed tuning: the commanded-thrust Q and the vertical current on) fed
    /// only its thruster codes, the bound run on its own from the filter's initial covariance,
    /// linearised at the filter's recorded estimate (state and current) and given the same
    /// codes at the same instants and the same sub-steps, equals the filter's P at every
    /// recorded step to 1e-9 of √(P_ii P_jj) (the two accumulate rounding independently over
    /// 2 000 steps), through the dive and the hold; with the configuration's constant Q
    /// (what the bound ran before) it does not.
    #[test]
    fn the_bounds_prediction_is_the_filters_p_recursion_along_a_run() {
        use crate::nav::tight::N;
        let mut s = crate::scenario::Scenario::paper_disturbed();
        s.duration = 40.0;
        let cfg = NavConfig::tuned_for(&s);
        assert!(tight::vertical_current_on(&cfg) && cfg.command_noise.enabled);
        let vehicle = Vehicle::new(s.vehicle.clone());
        let mut sim = crate::sim::Simulation::new(&s, 1);
        let x0 = s.initial_state();
        let mut nav = crate::stepper::navigator(&s, &cfg, &x0, 0.0);
        assert!(nav.start_recording(2100));
        let mut codes: Vec<(f64, [f64; 6])> = Vec::new();
        let mut out = Vec::with_capacity(64);
        for k in 1..=2000u64 {
            out.clear();
            sim.advance(k as f64 * 0.02, &mut out);
            for m in &out {
                if let MeasurementKind::ThrusterCodes(c) = m.kind {
                    let _ = nav.push(m);
                    codes.push((m.t, c));
                }
            }
        }
        let rec = nav.finish_recording().unwrap();
        assert!(rec.complete());
        let steps = rec.steps();
        assert!(steps.len() > 1900, "{}", steps.len());
        assert!(codes.len() > 1900, "{}", codes.len());
        // the bound replayed: codes received at t take effect from the sub-step starting at t
        let run = |constant_q: bool| {
            // constant Q: the per-step model off, the configuration's full-thrust PSD
            let mut bound_cfg = cfg.clone();
            bound_cfg.command_noise.enabled = !constant_q;
            let mut c = FilterModelBound::new(&bound_cfg, vehicle.clone(), 0.0);
            assert_eq!(c.b, tight::initial_covariance(&cfg));
            let mut next_code = 0;
            let mut worst = 0.0f64;
            let mut commanded = 0;
            for w in steps.windows(2) {
                let (a, b) = (&w[0], &w[1]);
                while next_code < codes.len() && codes[next_code].0 <= a.t + 1e-9 {
                    c.measure(
                        &State12::zeros(),
                        &MeasurementKind::ThrusterCodes(codes[next_code].1),
                    );
                    next_code += 1;
                }
                let x: State12 = a.x.fixed_rows::<12>(0).into_owned();
                c.set_current(tight::current(&a.x));
                c.step(&x, a.dt);
                commanded += usize::from(c.process.noise().commanded());
                if !constant_q {
                    // the very same q_nu the filter recorded for the smoother
                    assert_eq!(c.process.noise().last(), a.q_nu, "t {}", a.t);
                }
                let p = b.covariance();
                for col in 0..N {
                    for row in 0..=col {
                        let scale = (p[(row, row)] * p[(col, col)]).sqrt();
                        let e = (c.b[(row, col)] - p[(row, col)]).abs() / scale;
                        worst = worst.max(e);
                    }
                }
            }
            (worst, commanded)
        };
        let (worst, commanded) = run(false);
        assert!(commanded > 1900, "{commanded} steps with the commanded Q");
        assert!(worst < 1e-9, "worst relative difference {worst:e}");
        let (worst_constant, _) = run(true);
        eprintln!("relative difference to the filter's P: {worst:e}; with the constant Q {worst_constant:e}");
        assert!(worst_constant > 1e-3, "constant Q: {worst_constant:e}");
    }
}
