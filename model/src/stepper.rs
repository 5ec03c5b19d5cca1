//! The one mission stepper: truth + sensors ([`Simulation`]) feeding the navigator
//! ([`Navigator`]), advanced to a communication point. [`Mission`](crate::mission::Mission)
//! (the demo, the Monte Carlo runs), both FMUs and the bridge's `simulate` all step through
//! [`Stepper::step_to`]; none repeats it.
//!
//! Time. Everything is counted from the start of the run (t = 0), on integer grids: the truth
//! on n·h (h the scenario's step), each sensor channel on k/rate, so every decision depends on
//! integers and the step end only. A sample stamped within [`TIME_TOL`] of a step end belongs to
//! that step (always the same side, whatever the caller's rounding). A caller whose clock starts
//! elsewhere (an FMU's startTime) subtracts its start once and passes the elapsed time.
//!
//! The navigator is pushed every sample of the step, in time order, and is never predicted
//! past the last one: the estimate at the step end ([`Stepper::estimate`]) is a copy predicted
//! to it. So the navigator's own sequence of predictions and updates is the same whatever the
//! communication grid, and the estimate at a common instant is the same on every grid. The
//! filter learns the thruster codes ū only from the thruster channel of the sensor stream, as
//! the filter FMU and the bridge receive them.

use serde::{Deserialize, Serialize};

use crate::measurement::Measurement;
use crate::nav::{Estimate, Fused, NavConfig, Navigator, Recorder, Rejection};
use crate::scenario::Scenario;
pub use crate::sim::TIME_TOL;
use crate::sim::{Simulation, Truth};
use crate::state::State12;
use crate::vehicle::Vehicle;

/// Builds the navigator of `scenario`: its vehicle as the process model, `config` as the
/// filter, x̂0 = `x0` at time `t0`. The one place a mission's navigator is built
/// ([`Navigator::for_scenario`] is this with `NavConfig::tuned_for(scenario)`).
pub fn navigator(scenario: &Scenario, config: &NavConfig, x0: &State12, t0: f64) -> Navigator {
    Navigator::with_vehicle(config, Vehicle::new(scenario.vehicle.clone()), x0, t0)
}

/// Truth + sensors + navigator, advanced together.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Stepper {
    sim: Simulation,
    nav: Navigator,
    /// `nav` predicted to the step end (meaningful when `use_ahead`).
    ahead: Navigator,
    /// The step end is after the navigator's last sample: the estimate is `ahead`'s.
    use_ahead: bool,
    /// The measurements of the last step, in time order.
    last: Vec<Measurement>,
}

impl Stepper {
    /// Starts `scenario` with `seed` at t = 0; the navigator runs `config` from x̂0 = `x0`.
    pub fn new(scenario: &Scenario, seed: u64, config: &NavConfig, x0: &State12) -> Self {
        let sim = Simulation::new(scenario, seed);
        let nav = navigator(scenario, config, x0, sim.time());
        Stepper {
            sim,
            ahead: nav.clone(),
            nav,
            use_ahead: false,
            last: Vec::with_capacity(64),
        }
    }

    /// Advances truth and sensors to `until` (s since the start), pushes to the navigator
    /// every sample of the step for which `fuse` says yes (in time order), hands each push's
    /// outcome to `fused`, and predicts a copy of the navigator to `until`. A no-op when
    /// `until` is not after the current time.
    pub fn step_to(
        &mut self,
        until: f64,
        mut fuse: impl FnMut(&Measurement) -> bool,
        fused: impl FnMut(&Measurement, &Result<Fused, Rejection>),
    ) {
        self.step_to_mapped(until, |m| fuse(m).then_some(*m), fused);
    }

    /// [`Self::step_to`] with each sample mapped before the navigator sees it: `map` returns
    /// what to push (`None`: nothing), and `fused` gets the pushed measurement. The truth and
    /// [`Self::measurements`] keep the samples as simulated. (A variant of the filter that is
    /// told less than the sensors give, e.g. ranges without their emission time.)
    pub fn step_to_mapped(
        &mut self,
        until: f64,
        mut map: impl FnMut(&Measurement) -> Option<Measurement>,
        mut fused: impl FnMut(&Measurement, &Result<Fused, Rejection>),
    ) {
        self.last.clear();
        if !(until.is_finite() && until > self.sim.time()) {
            return;
        }
        self.sim.advance(until, &mut self.last);
        // one batch: the estimate is brought up to date after the last sample only
        // (`Navigator::push_all`, the same bits as a push each)
        self.nav
            .push_all(self.last.iter().filter_map(&mut map), &mut fused);
        self.use_ahead = self.nav.time() < until - TIME_TOL;
        if self.use_ahead {
            self.ahead.clone_from(&self.nav);
            // `until` is after the navigator's time, so the prediction cannot be refused.
            let _ = self.ahead.predict_to(until);
        }
    }

    /// Time reached, s since the start (the latest `until`).
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// The truth now: the state at the truth's grid point at or just before [`Self::time`].
    pub fn truth(&self) -> &Truth {
        self.sim.truth()
    }

    /// The estimate predicted to [`Self::time`] (or at the last sample, when that is within
    /// [`TIME_TOL`] of it).
    pub fn estimate(&self) -> &Estimate {
        if self.use_ahead {
            self.ahead.estimate()
        } else {
            self.nav.estimate()
        }
    }

    /// The measurements of the last step, in time order (fused or not). Every number in them
    /// is finite: they are exactly what [`Simulation::advance`] pushed in that step, and it
    /// pushes a sample only after [`MeasurementKind::is_finite`](crate::MeasurementKind::is_finite)
    /// held on it (the mission FMU publishes them without checking again).
    pub fn measurements(&self) -> &[Measurement] {
        &self.last
    }

    /// The navigator, at its last sample.
    pub fn navigator(&self) -> &Navigator {
        &self.nav
    }

    /// Starts recording the navigator's forward pass for the smoother, room for `steps`
    /// prediction sub-steps ([`Navigator::start_recording`]; false in paper mode).
    pub fn start_recording(&mut self, steps: usize) -> bool {
        self.nav.start_recording(steps)
    }

    /// Stops recording and returns the forward pass ([`Navigator::finish_recording`]).
    pub fn finish_recording(&mut self) -> Option<Recorder> {
        self.nav.finish_recording()
    }

    /// The simulation.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The simulation, for overrides (thrusters, target, current).
    pub fn simulation_mut(&mut self) -> &mut Simulation {
        &mut self.sim
    }

    /// True once the scenario's duration has been simulated.
    pub fn finished(&self) -> bool {
        self.sim.finished()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(grid: &[f64], config: &NavConfig) -> Vec<(f64, State12, Truth)> {
        let s = Scenario::paper();
        let x0 = s.initial_state();
        let mut st = Stepper::new(&s, 3, config, &x0);
        grid.iter()
            .map(|&t| {
                st.step_to(t, |_| true, |_, _| {});
                (t, st.estimate().state, st.truth().clone())
            })
            .collect()
    }

    /// The estimate at an instant common to two communication grids is the same on both
    /// (0.02 s vs 0.03 s vs an irregular grid vs a grid with rounding jitter), and so is the
    /// truth, to the bit.
    #[test]
    fn the_estimate_does_not_depend_on_the_grid() {
        let n = 3000; // 60 s
        let a: Vec<f64> = (1..=n).map(|k| k as f64 * 0.02).collect();
        let b: Vec<f64> = (1..=2 * n / 3).map(|k| k as f64 * 0.03).collect();
        let mut c = Vec::new();
        let mut t: f64 = 0.0;
        let mut k = 0u64;
        while t < 60.0 {
            k += 1;
            // irregular steps, with 0.06 s multiples landing on the common grid
            t = if k.is_multiple_of(7) {
                (t / 0.06).ceil() * 0.06
            } else {
                t + 0.001 + 0.0137 * (k % 5) as f64
            };
            c.push(t.min(60.0));
        }
        let mut d = Vec::new();
        let mut t = 0.0;
        for _ in 0..n {
            t += 0.02; // an accumulating master clock
            d.push(t);
        }
        for config in NavConfig::both_modes(&Scenario::paper()) {
            let (ra, rb, rc, rd) = (
                run(&a, &config),
                run(&b, &config),
                run(&c, &config),
                run(&d, &config),
            );
            let common = |x: &[(f64, State12, Truth)], y: &[(f64, State12, Truth)]| {
                let mut worst: f64 = 0.0;
                let mut n = 0;
                for (t, e, tr) in x {
                    if let Some((_, e2, tr2)) = y.iter().find(|(t2, _, _)| (t2 - t).abs() < 1e-9) {
                        assert_eq!(tr.vehicle, tr2.vehicle, "truth at t = {t}");
                        worst = worst.max((e.fixed_rows::<3>(0) - e2.fixed_rows::<3>(0)).norm());
                        n += 1;
                    }
                }
                assert!(n > 100, "{n} common instants");
                worst
            };
            for (name, other) in [("0.03", &rb), ("irregular", &rc), ("accumulating", &rd)] {
                let w = common(&ra, other);
                eprintln!("{:?} mode, 0.02 s grid vs {name}: position estimates differ by at most {w:e} m", config.mode);
                assert!(w < 1e-6, "{name}: estimates differ by {w} m");
            }
        }
    }

    /// A sample stamped a few ulps after the step end (0.66 vs 0.6599999999999999) goes into
    /// the step, and nothing is refused or rejected as out of order.
    #[test]
    fn jittery_step_ends_lose_nothing() {
        let s = Scenario::paper();
        let x0 = s.initial_state();
        let mut st = Stepper::new(&s, 1, &NavConfig::tuned_for(&s), &x0);
        let mut out_of_order = 0;
        let mut t = 0.0;
        for _ in 0..1000 {
            t += 0.03;
            st.step_to(
                t,
                |_| true,
                |_, r| {
                    if matches!(r, Err(Rejection::OutOfOrder { .. })) {
                        out_of_order += 1
                    }
                },
            );
            assert!(
                (st.estimate().t - t).abs() <= TIME_TOL,
                "{}",
                st.estimate().t
            );
        }
        assert_eq!(out_of_order, 0);
        assert_eq!(
            st.navigator()
                .estimate()
                .health
                .rejected_by_reason
                .out_of_order,
            0
        );
    }
}
