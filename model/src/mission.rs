//! A mission = a [`Simulation`] feeding a [`Navigator`], with metrics accumulated against
//! truth. Used by the demo, the FMU and the bridge's `simulate`.
//!
//! - [`Mission`]: Clone + Serialize + Deserialize; step it to a time, read truth, estimate
//!   and the measurements of the last step.
//! - [`monte_carlo`] / [`monte_carlo_with`]: seeded runs of one or more filter modes on a
//!   scenario, returning a [`MonteCarloReport`] that prints as a table (`Display`) and
//!   serializes to JSON (the demo's `metrics.json`).
//!
//! Every figure is reported over the whole run and **after convergence** (t ≥
//! `converged_after`, default [`CONVERGED_AFTER`] s): the start-up transient (before the first
//! range pair, from an x̂0 0.22 m off) otherwise dominates the pooled MSE and the largest
//! error. Accuracy is judged against the truth's own bound ([`crate::metrics::pcrlb`],
//! computed once per seed, independent of the filter), consistency by the fraction of steps
//! inside the per-step χ² bounds ([`crate::metrics::consistency`]), and each run gets a
//! divergence verdict ([`DivergenceRule`]).

// NaN-aware comparisons are deliberate (a NaN error must break the divergence rule), and
// the x, y, z loops index several arrays at once.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::measurement::{Measurement, MeasurementKind};
use crate::metrics::pcrlb::{self, PcrlbRun};
use crate::metrics::smoothing_bound;
use crate::metrics::table::{error, PAPER_RMSE_POSITION};
use crate::metrics::{
    ChannelNis, Consistency, ErrorAccumulator, FilterModelBound, NeesSeries, NisAccumulator, Table7,
};
use crate::nav::{Estimate, FilterMode, NavConfig, Navigator, ReasonCounts, Recorder, Smoother};
use crate::scenario::Scenario;
use crate::sim::{Simulation, Truth};
use crate::state::State12;
use crate::stepper::Stepper;

mod nees;
use crate::vehicle::Vehicle;
use nees::NeesBatch;

/// Default evaluation step of a mission, s (the IMU rate of Table 6).
pub const EVAL_STEP: f64 = 0.02;

/// Default start of the "after convergence" figures, s: well after the first range pairs
/// (1 Hz) have pulled in the 0.22 m initial error.
pub const CONVERGED_AFTER: f64 = 20.0;

/// One sample of a recorded time series (for plots like Figures 13–14).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeriesSample {
    /// Time, s.
    pub t: f64,
    /// True state.
    pub truth: [f64; 12],
    /// Estimated state.
    pub estimate: [f64; 12],
    /// 1σ of the estimate.
    pub sigma: [f64; 12],
}

/// Options of a mission run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MissionOptions {
    /// Also run the filter-model bound (the default mode's own model along the truth).
    pub filter_model_bound: bool,
    /// Record a per-sample time series.
    pub record: bool,
    /// Evaluation step, s.
    pub step: f64,
    /// Start of the "after convergence" figures, s.
    pub converged_after: f64,
}

impl MissionOptions {
    /// The estimates and their scores alone: no filter-model bound (a second covariance
    /// recursion every step) and no recording. What benchmarks, A/B harnesses and Monte Carlo
    /// tests run.
    pub fn estimates_only() -> Self {
        Self {
            filter_model_bound: false,
            ..Self::default()
        }
    }
}

impl Default for MissionOptions {
    fn default() -> Self {
        Self {
            filter_model_bound: true,
            record: false,
            step: EVAL_STEP,
            converged_after: CONVERGED_AFTER,
        }
    }
}

/// The navigation state x̂0 = x0 + w, w ~ N(0, `variance`·I) (eq. 37, 0.05 read as a
/// variance), drawn from a stream of its own derived from `seed`.
pub fn initial_guess(x0: &State12, variance: f64, seed: u64) -> State12 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_f0e5_71a7);
    let n = Normal::new(0.0, variance.max(0.0).sqrt()).unwrap_or(Normal::new(0.0, 0.0).unwrap());
    State12::from_fn(|i, _| x0[i] + n.sample(&mut rng))
}

/// `m` with a slant range's emission time withheld (`emitted: None`); any other sample as is.
pub fn without_emission(m: &Measurement) -> Measurement {
    let mut m = *m;
    if let MeasurementKind::SlantRange { emitted, .. } = &mut m.kind {
        *emitted = None;
    }
    m
}

/// Room the smoother's recording of one run of `scenario` needs: the navigator makes one
/// prediction sub-step per `max_step` and at most one more per sample instant between, and
/// every channel but the ranges samples on the common grid of the fastest rate, so the
/// sub-steps are at most duration × max(1/max_step, fastest rate) plus one per range
/// reception (time of flight puts those off the grid) and per buoy fix, plus a margin. A
/// run that needs more is told by [`Recorder::complete`].
pub fn smoother_capacity(scenario: &Scenario, config: &NavConfig) -> usize {
    let s = &scenario.sensors;
    let fastest = [
        1.0 / config.max_step.max(1e-6),
        s.imu_velocity.rate,
        s.attitude.rate,
        s.angular_rate.rate,
        s.dvl.rate,
        s.depth.rate,
        s.thruster_codes.rate,
    ]
    .into_iter()
    .filter(|v| v.is_finite())
    .fold(0.0, f64::max);
    let buoys = scenario.buoys.len() as f64;
    let d = scenario.duration.max(0.0);
    let n = d * fastest + d * buoys * (s.range.rate + s.buoy_fix.rate);
    if n.is_finite() {
        n.ceil() as usize + 64
    } else {
        64
    }
}

/// A running mission: truth + sensors + navigator + metrics.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Mission {
    stepper: Stepper,
    bound: Option<FilterModelBound>,
    options: MissionOptions,
    errors: ErrorAccumulator,
    errors_converged: ErrorAccumulator,
    nis: NisAccumulator,
    /// Time of each scored step, s.
    times: Vec<f64>,
    /// Per-step NEES, position and full: NaN at the steps still in `nees_batch` (read
    /// them through [`Mission::nees_series`], which computes those first).
    nees_position: Vec<f64>,
    nees_full: Vec<f64>,
    nees_batch: NeesBatch,
    horizontal_error: Vec<f64>,
    series: Vec<SeriesSample>,
    finite: bool,
    max_horizontal_error: f64,
    max_horizontal_error_converged: f64,
    /// Σ of the filter-model bound's x, y, z variance: whole run, after convergence.
    bound_sums: [[f64; 3]; 2],
    bound_counts: [u64; 2],
}

impl Mission {
    /// The paper scenario, seed 1, the filter tuned for it, evaluated every `step` s, with
    /// neither the filter-model bound nor a recording: the mission the packaged mission FMU
    /// runs with its default parameters, in process. The FMU importer tests and the reference
    /// run pytest compares fmpy with start from this one constructor, so they cannot drift
    /// apart.
    pub fn paper_default(step: f64) -> Self {
        let scenario = Scenario::paper();
        let options = MissionOptions {
            step,
            ..MissionOptions::estimates_only()
        };
        Self::new(&scenario, 1, &NavConfig::tuned_for(&scenario), options)
    }

    /// Starts `scenario` with `seed`; the filter runs `config` from x̂0 = x0 + N(0, 0.05).
    pub fn new(
        scenario: &Scenario,
        seed: u64,
        config: &NavConfig,
        options: MissionOptions,
    ) -> Self {
        let guess = initial_guess(&scenario.initial_state(), config.init_variance, seed);
        let stepper = Stepper::new(scenario, seed, config, &guess);
        let t0 = stepper.time();
        let bound = options.filter_model_bound.then(|| {
            let cfg = NavConfig {
                mode: FilterMode::Tight,
                ..config.clone()
            };
            FilterModelBound::new(&cfg, Vehicle::new(scenario.vehicle.clone()), t0)
        });
        Self {
            stepper,
            bound,
            options,
            errors: ErrorAccumulator::default(),
            errors_converged: ErrorAccumulator::default(),
            nis: NisAccumulator::default(),
            times: Vec::new(),
            nees_position: Vec::new(),
            nees_full: Vec::new(),
            nees_batch: NeesBatch::default(),
            horizontal_error: Vec::new(),
            series: Vec::new(),
            finite: true,
            max_horizontal_error: 0.0,
            max_horizontal_error_converged: 0.0,
            bound_sums: [[0.0; 3]; 2],
            bound_counts: [0; 2],
        }
    }

    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.stepper.time()
    }

    /// True once the scenario's duration has been simulated.
    pub fn finished(&self) -> bool {
        self.stepper.finished()
    }

    /// The truth now.
    pub fn truth(&self) -> &Truth {
        self.stepper.truth()
    }

    /// The navigator's estimate, predicted to the simulation time.
    pub fn estimate(&self) -> &Estimate {
        self.stepper.estimate()
    }

    /// The measurements produced by the last step, in time order.
    pub fn last_measurements(&self) -> &[Measurement] {
        self.stepper.measurements()
    }

    /// The simulation, for overrides (thrusters, target, current).
    pub fn simulation_mut(&mut self) -> &mut Simulation {
        self.stepper.simulation_mut()
    }

    /// The navigator, at its last sample.
    pub fn navigator(&self) -> &Navigator {
        self.stepper.navigator()
    }

    /// Advances truth, sensors and navigator to `t` ([`Stepper::step_to`]) and scores the
    /// estimate predicted to `t` against the truth at `t`.
    pub fn step_to(&mut self, t: f64) {
        self.step(t, false);
    }

    /// [`Self::step_to`] with every slant range pushed to the filter without its emission
    /// time (`emitted: None`): a filter told nothing of the acoustic travel time, which fuses
    /// each range as instantaneous at its reception. The error of ignoring the time of flight.
    pub fn step_to_ignoring_time_of_flight(&mut self, t: f64) {
        self.step(t, true);
    }

    /// Starts recording the navigator's forward pass for the smoother, room for `steps`
    /// prediction sub-steps ([`smoother_capacity`]); false in paper mode.
    pub fn start_recording(&mut self, steps: usize) -> bool {
        self.stepper.start_recording(steps)
    }

    /// Stops recording and returns the forward pass (`None` when none was started).
    pub fn finish_recording(&mut self) -> Option<Recorder> {
        self.stepper.finish_recording()
    }

    fn step(&mut self, t: f64, ignore_time_of_flight: bool) {
        let nis = &mut self.nis;
        let grid = self.options.step;
        self.stepper.step_to_mapped(
            t,
            |m| {
                Some(if ignore_time_of_flight {
                    without_emission(m)
                } else {
                    *m
                })
            },
            |m, r| {
                if let Ok(f) = r {
                    if let Some(v) = f.nis {
                        // per-step NIS on the evaluation grid, the same in every run
                        let k = (m.t / grid).round().max(0.0) as usize;
                        nis.add(k, f.channel, f.dof as usize, v);
                    }
                }
            },
        );
        // truth at the end of the step: the sensors sample within it
        let truth = self.stepper.truth().vehicle;
        let now = self.stepper.time();
        if let Some(c) = &mut self.bound {
            // linearised at the truth's water current at the vehicle (mean, variation and
            // gust: what the filter's current states carry), as at its state
            c.set_current(self.stepper.truth().current_at_vehicle);
            for m in self.stepper.measurements() {
                c.predict(&truth, m.t);
                c.measure(&truth, &m.kind);
            }
            c.predict(&truth, now);
            c.sample();
            let v = c.position_variance();
            let conv = usize::from(self.converged(now));
            for i in 0..=conv {
                for k in 0..3 {
                    self.bound_sums[i][k] += v[k];
                }
                self.bound_counts[i] += 1;
            }
        }
        self.score(&truth, now);
    }

    /// Whether `t` is in the "after convergence" part of the run.
    fn converged(&self, t: f64) -> bool {
        t >= self.options.converged_after - 1e-9
    }

    fn score(&mut self, truth: &State12, t: f64) {
        let est = self.stepper.estimate();
        let x = est.state;
        if !(all_finite(x.as_slice()) & all_finite(est.covariance.as_slice())) {
            self.finite = false;
            return;
        }
        self.errors.add(truth, &x);
        let converged = self.converged(t);
        if converged {
            self.errors_converged.add(truth, &x);
        }
        let e = error(truth, &x);
        self.times.push(t);
        // position (the leading 3 × 3 block) and full, computed a few steps at a time
        self.nees_batch.push(
            &e,
            &est.covariance,
            &mut self.nees_position,
            &mut self.nees_full,
        );
        let eh = e[0].hypot(e[1]);
        self.horizontal_error.push(eh);
        self.max_horizontal_error = self.max_horizontal_error.max(eh);
        if converged {
            self.max_horizontal_error_converged = self.max_horizontal_error_converged.max(eh);
        }
        if self.options.record {
            let mut s = SeriesSample {
                t,
                truth: [0.0; 12],
                estimate: [0.0; 12],
                sigma: [0.0; 12],
            };
            for i in 0..12 {
                s.truth[i] = truth[i];
                s.estimate[i] = x[i];
                s.sigma[i] = est.covariance[(i, i)].max(0.0).sqrt();
            }
            self.series.push(s);
        }
    }

    /// Runs to the end of the scenario in steps of `options.step`.
    pub fn run_to_end(&mut self) {
        let step = self.options.step;
        let mut k: u64 = (self.stepper.time() / step).round() as u64;
        while !self.stepper.finished() {
            k += 1;
            self.step_to(k as f64 * step);
        }
    }

    /// The run's figures so far.
    pub fn summary(&self) -> RunSummary {
        let rms = |i: usize| {
            let n = self.bound_counts[i].max(1) as f64;
            self.bound_sums[i].map(|v| (v / n).sqrt())
        };
        RunSummary {
            table: self.errors.table(),
            table_converged: self.errors_converged.table(),
            finite: self.finite,
            max_horizontal_error: self.max_horizontal_error,
            max_horizontal_error_converged: self.max_horizontal_error_converged,
            rejections: self.stepper.estimate().health.rejected_by_reason,
            reinitialisations: self.stepper.estimate().health.reinitialisations,
            filter_model_bound_position: self.bound.as_ref().map(|_| rms(0)),
            filter_model_bound_position_converged: self.bound.as_ref().map(|_| rms(1)),
        }
    }

    /// The per-step NEES, position (3 dof) and full (12 dof), at the scored steps (NaN
    /// where the covariance is not positive definite), the steps still pending in the
    /// batch computed first.
    fn nees_series(&mut self) -> (&[f64], &[f64]) {
        self.nees_batch
            .flush(&mut self.nees_position, &mut self.nees_full);
        (&self.nees_position, &self.nees_full)
    }

    /// Horizontal position error at each scored step, m (times: [`Mission::times`]).
    pub fn horizontal_errors(&self) -> &[f64] {
        &self.horizontal_error
    }

    /// Times of the scored steps, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Recorded time series (empty unless `options.record`).
    pub fn series(&self) -> &[SeriesSample] {
        &self.series
    }
}

/// One run's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Table 7 of this run.
    pub table: Table7,
    /// Table 7 after convergence (t ≥ `converged_after`).
    pub table_converged: Table7,
    /// No NaN or infinity ever appeared in the estimate.
    pub finite: bool,
    /// Largest horizontal error seen, m.
    pub max_horizontal_error: f64,
    /// Largest horizontal error after convergence, m.
    pub max_horizontal_error_converged: f64,
    /// Rejections by reason.
    pub rejections: ReasonCounts,
    /// Controlled re-initialisations.
    pub reinitialisations: u64,
    /// Root of the time-averaged filter-model bound of x, y, z, m (not a lower bound: the
    /// default mode's own model along the truth).
    pub filter_model_bound_position: Option<[f64; 3]>,
    /// The same after convergence, m.
    pub filter_model_bound_position_converged: Option<[f64; 3]>,
}

/// When a run counts as **divergent**: after convergence (t ≥ `converged_after`) its
/// horizontal error exceeds `k_sigma` times the truth's horizontal bound σ_h = √(B_xx + B_yy)
/// (the PCRLB at that instant) **or** exceeds `distance`. Either criterion is switched off by
/// an infinite value. The k·σ test needs the PCRLB (skipped when it is not computed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DivergenceRule {
    /// Multiple of the PCRLB's horizontal σ.
    pub k_sigma: f64,
    /// Absolute horizontal distance, m.
    pub distance: f64,
}

impl Default for DivergenceRule {
    /// 20 σ of the truth's bound, or 10 m: far outside anything a working filter reaches on
    /// the shipped scenarios (their post-convergence errors stay within a few σ and below
    /// 2 m), and reached at once by a filter that has lost the vehicle.
    fn default() -> Self {
        Self {
            k_sigma: 20.0,
            distance: 10.0,
        }
    }
}

/// Why a run was judged divergent: the first step that broke the rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    /// Seed of the run.
    pub seed: u64,
    /// Time of the first offending step, s.
    pub t: f64,
    /// Horizontal error there, m.
    pub horizontal_error: f64,
    /// The threshold it exceeded, m (k·σ_h or the distance, whichever is smaller there).
    pub threshold: f64,
}

impl DivergenceRule {
    /// The first step with t ≥ `from` that breaks the rule, or `None`. `bound` (if any) is
    /// the PCRLB on the same grid as `times`.
    pub fn first_violation(
        &self,
        times: &[f64],
        horizontal_error: &[f64],
        bound: Option<&PcrlbRun>,
        from: f64,
    ) -> Option<(f64, f64, f64)> {
        for (k, (&t, &e)) in times.iter().zip(horizontal_error).enumerate() {
            if t < from - 1e-9 {
                continue;
            }
            let by_sigma = bound
                .and_then(|b| b.horizontal_sigma(k))
                .map_or(f64::INFINITY, |s| self.k_sigma * s);
            let threshold = by_sigma.min(self.distance);
            if !(e <= threshold) {
                return Some((t, e, threshold));
            }
        }
        None
    }
}

/// Options of [`monte_carlo_with`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloOptions {
    /// Record the time series of the first run of each mode (for plots).
    pub record_first: bool,
    /// Compute the truth's bound (PCRLB) once per seed.
    pub pcrlb: bool,
    /// Start of the "after convergence" figures, s.
    pub converged_after: f64,
    /// The divergence verdict.
    pub divergence: DivergenceRule,
    /// Also run the fixed-interval smoother over every default-mode run, and the smoothing
    /// PCRLB beside the forward one ([`ModeReport::smoother`]).
    pub smooth: bool,
    /// Also run the default mode with every range's emission time withheld from the filter
    /// ([`Mission::step_to_ignoring_time_of_flight`]), reported as one more mode entry (on a
    /// scenario whose ranges are by time of flight; elsewhere it would repeat the default).
    pub tof_ignored: bool,
}

impl Default for MonteCarloOptions {
    fn default() -> Self {
        Self {
            record_first: false,
            pcrlb: true,
            converged_after: CONVERGED_AFTER,
            divergence: DivergenceRule::default(),
            smooth: false,
            tof_ignored: false,
        }
    }
}

/// Monte Carlo figures of one filter mode. "Converged" figures use t ≥ `converged_after`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeReport {
    /// Filter mode.
    pub mode: FilterMode,
    /// Table 7 pooled over every sample of every run (RMSE = √MSE).
    pub table: Table7,
    /// Table 7 pooled over the samples after convergence.
    pub table_converged: Table7,
    /// Position RMSE [x, y, z] after convergence, pooled over runs, m.
    pub rmse_position_converged: [f64; 3],
    /// Per-run position RMSE [x, y, z], whole run, m.
    pub rmse_per_run: Vec<[f64; 3]>,
    /// Per-run position RMSE [x, y, z] after convergence, m.
    pub rmse_per_run_converged: Vec<[f64; 3]>,
    /// Position NEES (3 dof) after convergence: the verdict.
    pub nees_position: Consistency,
    /// Position NEES over the whole run.
    pub nees_position_whole_run: Consistency,
    /// Full 12-state NEES of [η; ν] after convergence: the verdict.
    pub nees_full: Consistency,
    /// Full 12-state NEES over the whole run.
    pub nees_full_whole_run: Consistency,
    /// NIS per channel (whole run and after convergence).
    pub nis: Vec<ChannelNis>,
    /// Rejections summed over runs.
    pub rejections: ReasonCounts,
    /// Re-initialisations summed over runs.
    pub reinitialisations: u64,
    /// Runs without any NaN or infinity.
    pub finite_runs: usize,
    /// Runs judged divergent ([`DivergenceRule`]); a non-finite run counts as divergent.
    pub divergent_runs: usize,
    /// The divergent runs, with the first offending step.
    pub divergences: Vec<Divergence>,
    /// Largest horizontal error over all runs, whole run, m.
    pub max_horizontal_error: f64,
    /// Largest horizontal error over all runs after convergence, m.
    pub max_horizontal_error_converged: f64,
    /// Root of the time- and run-averaged filter-model bound of x, y, z (the default mode's
    /// own model; not a lower bound), whole run, m.
    pub filter_model_bound_position: [f64; 3],
    /// The same after convergence, m.
    pub filter_model_bound_position_converged: [f64; 3],
    /// Root of the time- and run-averaged PCRLB of the truth, whole run, m (None when not
    /// computed). The same for every mode: it does not depend on the filter.
    pub pcrlb_position: Option<[f64; 3]>,
    /// The same after convergence, m: what `rmse_position_converged` is judged against.
    pub pcrlb_position_converged: Option<[f64; 3]>,
    /// Time series of the first run, if requested.
    pub series: Vec<SeriesSample>,
    /// This entry is the mode with every range's emission time withheld from the filter
    /// ([`MonteCarloOptions::tof_ignored`]).
    #[serde(default)]
    pub tof_ignored: bool,
    /// The fixed-interval smoother over this mode's runs ([`MonteCarloOptions::smooth`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoother: Option<SmootherReport>,
}

/// The fixed-interval RTS smoother ([`crate::nav::smoother`]) over a mode's recorded forward
/// passes, after convergence, pooled over the runs whose recording was complete; beside it
/// the forward filter on the same samples and both bounds of the truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SmootherReport {
    /// Smoothed position RMSE [x, y, z] after convergence, m.
    pub rmse_position_converged: [f64; 3],
    /// The forward filter's position RMSE on the same samples, m.
    pub forward_rmse_position_converged: [f64; 3],
    /// Root of the time- and run-averaged smoothing PCRLB after convergence, m (None when the
    /// bound is not computed).
    pub smoothing_pcrlb_position_converged: Option<[f64; 3]>,
    /// The forward PCRLB over the same runs, m.
    pub pcrlb_position_converged: Option<[f64; 3]>,
    /// Runs smoothed (complete recordings).
    pub runs: usize,
    /// Runs whose recording did not fit its preallocated room (not smoothed).
    pub incomplete_runs: usize,
    /// Samples after convergence compared (over all smoothed runs).
    pub samples: usize,
    /// Evaluation instants with no recorded sub-step at that time (not compared).
    pub unmatched_samples: usize,
    /// Bytes the recording takes per prediction sub-step.
    pub bytes_per_step: usize,
    /// Most sub-steps one run recorded.
    pub max_steps: usize,
    /// Samples of the smoothing bound that kept the forward bound (where the figure is not a
    /// valid smoothing bound; 0 expected).
    pub bound_fallback_steps: u64,
}

impl SmootherReport {
    /// Smoothed RMSE / smoothing PCRLB per axis.
    pub fn ratio(&self) -> Option<[f64; 3]> {
        self.smoothing_pcrlb_position_converged.map(|b| {
            let r = self.rmse_position_converged;
            [r[0] / b[0], r[1] / b[1], r[2] / b[2]]
        })
    }

    /// The smoother's accuracy targets: RMSE ≤ 1.2 × the smoothing bound and below the forward
    /// filter's, on every axis.
    pub fn targets_met(&self) -> (bool, bool) {
        let r = self.rmse_position_converged;
        let f = self.forward_rmse_position_converged;
        (
            self.ratio().is_some_and(|q| q.iter().all(|v| *v <= 1.2)),
            (0..3).all(|k| r[k] < f[k]),
        )
    }
}

impl ModeReport {
    /// "default", "paper", or "tof-ignored" (the default mode told no emission times).
    pub fn label(&self) -> &'static str {
        if self.tof_ignored {
            "tof-ignored"
        } else {
            mode_name(self.mode)
        }
    }

    /// RMSE / PCRLB per axis after convergence.
    pub fn pcrlb_ratio_converged(&self) -> Option<[f64; 3]> {
        self.pcrlb_position_converged.map(|b| {
            let r = self.rmse_position_converged;
            [r[0] / b[0], r[1] / b[1], r[2] / b[2]]
        })
    }
}

/// Monte Carlo figures of every mode on one scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloReport {
    /// Scenario name.
    pub scenario: String,
    /// Runs per mode.
    pub runs: usize,
    /// Seed of the first run (run i uses seed + i).
    pub seed: u64,
    /// Start of the "after convergence" figures, s.
    pub converged_after: f64,
    /// The divergence rule applied.
    pub divergence_rule: DivergenceRule,
    /// The truth's vehicle has no process noise: its PCRLB on η, ν is the exact-model limit
    /// (see [`crate::metrics::pcrlb`]).
    pub noiseless_vehicle: bool,
    /// The paper's published RMSE of x, y, z (Table 7), m.
    pub paper_rmse_position: [f64; 3],
    /// One report per mode, in the order asked.
    pub modes: Vec<ModeReport>,
}

impl MonteCarloReport {
    /// The report of `mode`, if it ran.
    pub fn mode(&self, mode: FilterMode) -> Option<&ModeReport> {
        self.modes.iter().find(|m| m.mode == mode)
    }
}

/// Runs `runs` seeded missions (seeds `seed..seed+runs`) of `scenario` for each config in
/// `configs` (typically the same tuning in paper and default mode), calling `progress(done,
/// total)` after each run. The scenario's own `[filter]` is not used: pass it in `configs`.
/// [`monte_carlo_with`] with the default options (PCRLB on, convergence after 20 s).
pub fn monte_carlo(
    scenario: &Scenario,
    configs: &[NavConfig],
    runs: usize,
    seed: u64,
    record_first: bool,
    progress: impl FnMut(usize, usize),
) -> MonteCarloReport {
    let options = MonteCarloOptions {
        record_first,
        ..MonteCarloOptions::default()
    };
    monte_carlo_with(scenario, configs, runs, seed, &options, progress)
}

/// One mode's sums while the runs go.
#[derive(Default)]
struct ModeAcc {
    pooled: ErrorAccumulator,
    pooled_converged: ErrorAccumulator,
    nis: NisAccumulator,
    nees_p: NeesSeries,
    nees_f: NeesSeries,
    rejections: ReasonCounts,
    rmse_per_run: Vec<[f64; 3]>,
    rmse_per_run_converged: Vec<[f64; 3]>,
    reinit: u64,
    finite_runs: usize,
    divergences: Vec<Divergence>,
    max_err: f64,
    max_err_converged: f64,
    /// Σ over runs of the filter-model bound's mean variance: whole, converged.
    fmb: [[f64; 3]; 2],
    /// Σ of the PCRLB's variance and its sample count: whole, converged.
    pcrlb: [([f64; 3], usize); 2],
    first_converged: Option<usize>,
    series: Vec<SeriesSample>,
    smoother: SmootherAcc,
}

/// The smoother's sums while the runs go.
#[derive(Default)]
struct SmootherAcc {
    se: [f64; 3],
    se_forward: [f64; 3],
    samples: usize,
    unmatched: usize,
    runs: usize,
    incomplete: usize,
    bytes_per_step: usize,
    max_steps: usize,
    /// Σ of the smoothing and forward PCRLB's variance after convergence, and the count.
    bound: ([f64; 3], [f64; 3], usize),
    fallback: u64,
}

impl SmootherAcc {
    /// Smooths one recorded run and compares it with `samples` (t, true position, forward
    /// estimate) from `from` on.
    fn add(&mut self, rec: &Recorder, config: &NavConfig, samples: &[(f64, [f64; 6])], from: f64) {
        if !rec.complete() {
            self.incomplete += 1;
            return;
        }
        self.runs += 1;
        self.bytes_per_step = rec.bytes_per_step();
        self.max_steps = self.max_steps.max(rec.steps().len());
        let smoothed = Smoother::run(rec.steps(), config);
        let mut j = 0;
        for (t, v) in samples {
            if *t < from - 1e-9 {
                continue;
            }
            while j + 1 < smoothed.len() && smoothed[j].t < t - 1e-9 {
                j += 1;
            }
            let Some(sm) = smoothed.get(j).filter(|sm| (sm.t - t).abs() <= 1e-9) else {
                self.unmatched += 1;
                continue;
            };
            for k in 0..3 {
                self.se[k] += (sm.state[k] - v[k]).powi(2);
                self.se_forward[k] += (v[3 + k] - v[k]).powi(2);
            }
            self.samples += 1;
        }
    }

    fn add_bound(&mut self, b: &smoothing_bound::SmoothedBoundRun, from: f64) {
        let (s, n) = b.smoothed.mean_variance(from);
        let (f, _) = b.forward.mean_variance(from);
        for k in 0..3 {
            self.bound.0[k] += s[k];
            self.bound.1[k] += f[k];
        }
        self.bound.2 += n;
        self.fallback += b.fallback_steps;
    }

    fn report(&self, bounds: bool) -> SmootherReport {
        let n = self.samples.max(1) as f64;
        let c = self.bound.2;
        let root = |v: [f64; 3]| (bounds && c > 0).then(|| v.map(|x| (x / c as f64).sqrt()));
        SmootherReport {
            rmse_position_converged: self.se.map(|v| (v / n).sqrt()),
            forward_rmse_position_converged: self.se_forward.map(|v| (v / n).sqrt()),
            smoothing_pcrlb_position_converged: root(self.bound.0),
            pcrlb_position_converged: root(self.bound.1),
            runs: self.runs,
            incomplete_runs: self.incomplete,
            samples: self.samples,
            unmatched_samples: self.unmatched,
            bytes_per_step: self.bytes_per_step,
            max_steps: self.max_steps,
            bound_fallback_steps: self.fallback,
        }
    }
}

/// [`monte_carlo`] with its options: the runs go seed by seed, and for each seed the truth's
/// PCRLB is computed once (it does not depend on the filter) and every mode runs on that
/// same truth.
pub fn monte_carlo_with(
    scenario: &Scenario,
    configs: &[NavConfig],
    runs: usize,
    seed: u64,
    options: &MonteCarloOptions,
    mut progress: impl FnMut(usize, usize),
) -> MonteCarloReport {
    // the modes asked, then (with `tof_ignored`) the first default-mode tuning again, told no
    // emission times
    let mut entries: Vec<(&NavConfig, bool)> = configs.iter().map(|c| (c, false)).collect();
    if options.tof_ignored && scenario.sensors.range.time_of_flight {
        if let Some(c) = configs.iter().find(|c| c.mode == FilterMode::Tight) {
            entries.push((c, true));
        }
    }
    let total = runs * entries.len();
    let mut done = 0;
    let mut acc: Vec<ModeAcc> = entries
        .iter()
        .map(|_| ModeAcc {
            nees_p: NeesSeries::new(3),
            nees_f: NeesSeries::new(12),
            ..ModeAcc::default()
        })
        .collect();
    let t_c = options.converged_after;
    let prior = configs.first().map_or(0.05, |c| c.init_variance);
    let mut noiseless_vehicle = false;
    for i in 0..runs {
        let run_seed = seed + i as u64;
        // with the smoother, the forward bound comes with the smoothing bound (the same
        // recursion: tested equal to `pcrlb::along_truth`)
        let smoothed_bound = (options.pcrlb && options.smooth)
            .then(|| smoothing_bound::along_truth(scenario, run_seed, prior, EVAL_STEP));
        let bound = match &smoothed_bound {
            Some(b) => Some(b.forward.clone()),
            None => options
                .pcrlb
                .then(|| pcrlb::along_truth(scenario, run_seed, prior, EVAL_STEP)),
        };
        if let Some(b) = &bound {
            noiseless_vehicle = b.noiseless_vehicle;
        }
        for (&(cfg, tof_ignored), a) in entries.iter().zip(acc.iter_mut()) {
            let cfg: &NavConfig = cfg;
            let mopt = MissionOptions {
                filter_model_bound: cfg.mode == FilterMode::Tight,
                record: options.record_first && i == 0,
                step: EVAL_STEP,
                converged_after: t_c,
            };
            let mut m = Mission::new(scenario, run_seed, cfg, mopt);
            let recording = options.smooth
                && !tof_ignored
                && m.start_recording(smoother_capacity(scenario, cfg));
            // (t, true position, forward estimate) for the smoother's comparison
            let mut samples: Vec<(f64, [f64; 6])> = Vec::new();
            if recording {
                samples.reserve((scenario.duration / EVAL_STEP).ceil().max(0.0) as usize + 1);
            }
            let mut k: u64 = (m.time() / EVAL_STEP).round() as u64;
            while !m.finished() {
                k += 1;
                let t = k as f64 * EVAL_STEP;
                if tof_ignored {
                    m.step_to_ignoring_time_of_flight(t);
                } else {
                    m.step_to(t);
                }
                if recording {
                    let (x, e) = (&m.truth().vehicle, &m.estimate().state);
                    samples.push((m.time(), [x[0], x[1], x[2], e[0], e[1], e[2]]));
                }
            }
            if recording {
                if let Some(rec) = m.finish_recording() {
                    a.smoother.add(&rec, cfg, &samples, t_c);
                }
                if let Some(b) = &smoothed_bound {
                    a.smoother.add_bound(b, t_c);
                }
            }
            let s = m.summary();
            a.pooled.merge(&m.errors);
            a.pooled_converged.merge(&m.errors_converged);
            a.nis.merge(&m.nis);
            let (nees_p, nees_f) = m.nees_series();
            a.nees_p.add_run(nees_p);
            a.nees_f.add_run(nees_f);
            if a.first_converged.is_none() {
                a.first_converged = Some(m.times.iter().take_while(|t| **t < t_c - 1e-9).count());
            }
            let r = s.rejections;
            let x = &mut a.rejections;
            x.non_finite += r.non_finite;
            x.out_of_order += r.out_of_order;
            x.unknown_buoy += r.unknown_buoy;
            x.negative_range += r.negative_range;
            x.gated += r.gated;
            x.geometry += r.geometry;
            x.refused += r.refused;
            a.reinit += s.reinitialisations;
            a.finite_runs += usize::from(s.finite);
            a.max_err = a.max_err.max(s.max_horizontal_error);
            a.max_err_converged = a.max_err_converged.max(s.max_horizontal_error_converged);
            let pos = |t: &Table7| [t.rmse_eta[0], t.rmse_eta[1], t.rmse_eta[2]];
            a.rmse_per_run.push(pos(&s.table));
            a.rmse_per_run_converged.push(pos(&s.table_converged));
            for (j, b) in [
                s.filter_model_bound_position,
                s.filter_model_bound_position_converged,
            ]
            .iter()
            .enumerate()
            {
                if let Some(b) = b {
                    for k in 0..3 {
                        a.fmb[j][k] += b[k] * b[k];
                    }
                }
            }
            if let Some(b) = &bound {
                for (j, from) in [0.0, t_c].iter().enumerate() {
                    let (v, n) = b.mean_variance(*from);
                    for k in 0..3 {
                        a.pcrlb[j].0[k] += v[k];
                    }
                    a.pcrlb[j].1 += n;
                }
            }
            let violation = options.divergence.first_violation(
                &m.times,
                &m.horizontal_error,
                bound.as_ref(),
                t_c,
            );
            if let Some((t, e, threshold)) = violation {
                a.divergences.push(Divergence {
                    seed: run_seed,
                    t,
                    horizontal_error: e,
                    threshold,
                });
            } else if !s.finite {
                a.divergences.push(Divergence {
                    seed: run_seed,
                    t: m.time(),
                    horizontal_error: f64::NAN,
                    threshold: options.divergence.distance,
                });
            }
            if mopt.record {
                a.series = m.series.clone();
            }
            done += 1;
            progress(done, total);
        }
    }
    let n = runs.max(1) as f64;
    let modes = entries
        .iter()
        .zip(acc)
        .map(|(&(cfg, tof_ignored), a)| {
            let first = a.first_converged.unwrap_or(0);
            let table_converged = a.pooled_converged.table();
            let pcrlb_rms = |j: usize| {
                let (v, c) = a.pcrlb[j];
                (options.pcrlb && c > 0).then(|| v.map(|x| (x / c as f64).sqrt()))
            };
            ModeReport {
                mode: cfg.mode,
                table: a.pooled.table(),
                rmse_position_converged: [
                    table_converged.rmse_eta[0],
                    table_converged.rmse_eta[1],
                    table_converged.rmse_eta[2],
                ],
                table_converged,
                rmse_per_run: a.rmse_per_run,
                rmse_per_run_converged: a.rmse_per_run_converged,
                nees_position: a.nees_p.verdict_from(first),
                nees_position_whole_run: a.nees_p.verdict(),
                nees_full: a.nees_f.verdict_from(first),
                nees_full_whole_run: a.nees_f.verdict(),
                nis: a
                    .nis
                    .verdicts((t_c / EVAL_STEP - 1e-9).ceil().max(0.0) as usize),
                rejections: a.rejections,
                reinitialisations: a.reinit,
                finite_runs: a.finite_runs,
                divergent_runs: a.divergences.len(),
                divergences: a.divergences,
                max_horizontal_error: a.max_err,
                max_horizontal_error_converged: a.max_err_converged,
                filter_model_bound_position: a.fmb[0].map(|v| (v / n).sqrt()),
                filter_model_bound_position_converged: a.fmb[1].map(|v| (v / n).sqrt()),
                pcrlb_position: pcrlb_rms(0),
                pcrlb_position_converged: pcrlb_rms(1),
                series: a.series,
                tof_ignored,
                smoother: (a.smoother.runs + a.smoother.incomplete > 0)
                    .then(|| a.smoother.report(options.pcrlb)),
            }
        })
        .collect();
    MonteCarloReport {
        scenario: scenario.name.clone(),
        runs,
        seed,
        converged_after: t_c,
        divergence_rule: options.divergence,
        noiseless_vehicle: options.pcrlb && noiseless_vehicle,
        paper_rmse_position: PAPER_RMSE_POSITION,
        modes,
    }
}

fn mode_name(m: FilterMode) -> &'static str {
    match m {
        FilterMode::Paper => "paper",
        FilterMode::Tight => "default",
    }
}

/// "95 % of 14001 steps inside [2.024, 4.165] (2 % below, 3 % above; mean 2.988): consistent".
fn show_consistency(c: &Consistency) -> String {
    format!(
        "{:.0} % of {} steps inside [{:.3}, {:.3}] ({:.0} % below, {:.0} % above; mean {}): {}",
        100.0 * c.fraction_inside,
        c.steps,
        c.bounds[0],
        c.bounds[1],
        100.0 * c.fraction_below,
        100.0 * c.fraction_above,
        show_statistic(c.mean),
        if c.inside {
            "consistent"
        } else {
            "NOT consistent"
        }
    )
}

/// A NEES or NIS mean to three decimals, or in exponent form once it is far off its bounds: a
/// diverged filter's mean (1e290 on the survey's paper mode) would otherwise print hundreds
/// of digits.
fn show_statistic(value: f64) -> String {
    if value.is_finite() && value.abs() >= 1e6 {
        format!("{value:.3e}")
    } else {
        format!("{value:.3}")
    }
}

/// The smoother's block of a mode: smoothed and forward RMSE after convergence beside the
/// smoothing and forward PCRLB, the targets, the recording's size.
fn show_smoother(
    f: &mut std::fmt::Formatter<'_>,
    sm: &SmootherReport,
    converged_after: f64,
) -> std::fmt::Result {
    writeln!(
        f,
        "RTS smoother over {} runs ({} incomplete), after convergence (t ≥ {converged_after} s), m:",
        sm.runs, sm.incomplete_runs
    )?;
    writeln!(
        f,
        "{:<6} {:>10} {:>16} {:>10} {:>10} {:>10}",
        "axis", "smoothed", "smoothing PCRLB", "ratio", "forward", "PCRLB"
    )?;
    let dash = |v: Option<f64>, p: usize| v.map_or("—".to_string(), |x| format!("{x:.p$}"));
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        writeln!(
            f,
            "{axis:<6} {:>10.4} {:>16} {:>10} {:>10.4} {:>10}",
            sm.rmse_position_converged[k],
            dash(sm.smoothing_pcrlb_position_converged.map(|b| b[k]), 4),
            dash(sm.ratio().map(|r| r[k]), 2),
            sm.forward_rmse_position_converged[k],
            dash(sm.pcrlb_position_converged.map(|b| b[k]), 4),
        )?;
    }
    let (bound_ok, below) = sm.targets_met();
    writeln!(
        f,
        "targets: RMSE ≤ 1.2 × smoothing PCRLB on every axis: {}; below the forward filter on every axis: {}; {} samples ({} unmatched); recording {} B per sub-step, up to {} sub-steps a run ({:.1} MB); bound: {} fallback",
        if bound_ok { "met" } else { "NOT met" },
        if below { "met" } else { "NOT met" },
        sm.samples,
        sm.unmatched_samples,
        sm.bytes_per_step,
        sm.max_steps,
        (sm.bytes_per_step * sm.max_steps) as f64 / 1e6,
        sm.bound_fallback_steps
    )
}

impl std::fmt::Display for MonteCarloReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "scenario `{}`, {} runs (seeds {}–{}); position RMSE per axis, m",
            self.scenario,
            self.runs,
            self.seed,
            (self.seed + self.runs as u64).saturating_sub(1)
        )?;
        let fmb = self
            .mode(FilterMode::Tight)
            .or(self.modes.first())
            .map(|m| {
                (
                    m.filter_model_bound_position,
                    m.filter_model_bound_position_converged,
                )
            })
            .unwrap_or(([0.0; 3], [0.0; 3]));
        let pcrlb = self.modes.first().and_then(|m| m.pcrlb_position_converged);
        writeln!(f, "whole run:")?;
        write!(f, "{:<6}", "axis")?;
        for m in &self.modes {
            write!(f, " {:>14}", format!("{} mode", m.label()))?;
        }
        writeln!(f, " {:>14} {:>19}", "paper Table 7", "filter-model bound")?;
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            write!(f, "{axis:<6}")?;
            for m in &self.modes {
                write!(f, " {:>14.4}", m.table.rmse_eta[k])?;
            }
            writeln!(
                f,
                " {:>14.4} {:>19.4}",
                self.paper_rmse_position[k], fmb.0[k]
            )?;
        }
        writeln!(f, "after convergence (t ≥ {} s):", self.converged_after)?;
        write!(f, "{:<6}", "axis")?;
        for m in &self.modes {
            write!(f, " {:>14}", format!("{} mode", m.label()))?;
        }
        write!(f, " {:>10}", "PCRLB")?;
        for m in &self.modes {
            write!(f, " {:>14}", format!("{}/PCRLB", m.label()))?;
        }
        writeln!(f, " {:>19}", "filter-model bound")?;
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            write!(f, "{axis:<6}")?;
            for m in &self.modes {
                write!(f, " {:>14.4}", m.rmse_position_converged[k])?;
            }
            match pcrlb {
                Some(b) => write!(f, " {:>10.4}", b[k])?,
                None => write!(f, " {:>10}", "—")?,
            }
            for m in &self.modes {
                match m.pcrlb_ratio_converged() {
                    Some(r) => write!(f, " {:>14.2}", r[k])?,
                    None => write!(f, " {:>14}", "—")?,
                }
            }
            writeln!(f, " {:>19.4}", fmb.1[k])?;
        }
        if self.noiseless_vehicle {
            writeln!(
                f,
                "(noiseless vehicle in this truth: the PCRLB is the exact-model limit, reached only by an estimator that trusts the vehicle model exactly)"
            )?;
        }
        for m in &self.modes {
            writeln!(f)?;
            writeln!(f, "{} mode (pooled over runs, whole run):", m.label())?;
            write!(f, "{}", m.table)?;
            writeln!(
                f,
                "NEES position (3 dof), after convergence: {}",
                show_consistency(&m.nees_position)
            )?;
            writeln!(
                f,
                "NEES position (3 dof), whole run:         {}",
                show_consistency(&m.nees_position_whole_run)
            )?;
            writeln!(
                f,
                "NEES full (12 dof), after convergence:    {}",
                show_consistency(&m.nees_full)
            )?;
            writeln!(
                f,
                "NEES full (12 dof), whole run:            {}",
                show_consistency(&m.nees_full_whole_run)
            )?;
            for c in &m.nis {
                writeln!(
                    f,
                    "NIS {:<14} ({} dof, n={}), after convergence: {}",
                    c.channel,
                    c.converged.dof,
                    c.converged.n,
                    show_consistency(&c.converged)
                )?;
            }
            let r = &m.rejections;
            writeln!(
                f,
                "rejections: gated {}, geometry {}, refused {}, non-finite {}, out-of-order {}, unknown buoy {}, negative range {}; re-initialisations {}",
                r.gated, r.geometry, r.refused, r.non_finite, r.out_of_order, r.unknown_buoy, r.negative_range, m.reinitialisations
            )?;
            writeln!(
                f,
                "finite runs {}/{}; divergent runs {} (error > {}·σ_PCRLB or > {} m after {} s); max horizontal error {:.3} m (after convergence {:.3} m)",
                m.finite_runs,
                self.runs,
                m.divergent_runs,
                self.divergence_rule.k_sigma,
                self.divergence_rule.distance,
                self.converged_after,
                m.max_horizontal_error,
                m.max_horizontal_error_converged
            )?;
            for d in m.divergences.iter().take(5) {
                writeln!(
                    f,
                    "  divergent: seed {} at t = {:.2} s, horizontal error {:.3} m > {:.3} m",
                    d.seed, d.t, d.horizontal_error, d.threshold
                )?;
            }
            if let Some(sm) = &m.smoother {
                show_smoother(f, sm, self.converged_after)?;
            }
        }
        Ok(())
    }
}

/// True when every value is finite. The checks are and-ed without an early exit, so the
/// 156 of an estimate run as a few vector compares instead of a test and a branch per
/// element (`iter().all`): 15–20 % of the scoring's instructions before.
fn all_finite(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_diverged_mean_prints_in_exponent_form_and_a_sane_one_to_three_decimals() {
        assert_eq!(show_statistic(2.98765), "2.988");
        assert_eq!(show_statistic(4.9e290), "4.900e290");
        assert_eq!(show_statistic(f64::NAN), "NaN");
        assert!(show_statistic(1.5e30).len() < 12);
    }

    #[test]
    fn all_finite_is_iter_all_is_finite() {
        let cases: [&[f64]; 7] = [
            &[],
            &[1.0, -0.0, f64::MAX, f64::MIN_POSITIVE, -1e-310],
            &[f64::NAN],
            &[1.0, 2.0, f64::INFINITY],
            &[f64::NEG_INFINITY, 1.0],
            &[0.0; 156],
            &[3.0, f64::NAN, 4.0, 5.0, 6.0],
        ];
        for v in cases {
            assert_eq!(all_finite(v), v.iter().all(|x| x.is_finite()), "{v:?}");
        }
        let mut long = [0.5; 156];
        for i in [0, 77, 155] {
            long[i] = f64::NAN;
            assert!(!all_finite(&long));
            long[i] = 0.5;
        }
        assert!(all_finite(&long));
    }

    /// The per-step NEES the batch fills in is the reference's (`consistency::nees` of the
    /// leading 3 × 3 block and of all of P, computed here step by step from the same truth
    /// and estimate) at every step, bit for bit, in both modes: a run that ends mid-batch
    /// (503 steps) read after its end, and one stopped early, mid-batch (101 steps), read
    /// there.
    #[test]
    fn batched_nees_is_the_reference_at_every_step() {
        use crate::metrics::consistency::nees;
        for mode in [FilterMode::Tight, FilterMode::Paper] {
            for (duration, stop) in [(10.06, u64::MAX), (40.0, 101)] {
                let mut s = Scenario::paper();
                s.duration = duration;
                let cfg = NavConfig {
                    mode,
                    ..NavConfig::tuned_for(&s)
                };
                let opts = MissionOptions::estimates_only();
                let mut m = Mission::new(&s, 3, &cfg, opts);
                let bits = |v: Option<f64>| v.unwrap_or(f64::NAN).to_bits();
                let mut want = Vec::new();
                let mut k = 0u64;
                while !m.finished() && k < stop {
                    k += 1;
                    m.step_to(k as f64 * opts.step);
                    let est = m.estimate();
                    let e = error(&m.truth().vehicle, &est.state);
                    let e3 = nalgebra::Vector3::new(e[0], e[1], e[2]);
                    let p3: nalgebra::Matrix3<f64> =
                        est.covariance.fixed_view::<3, 3>(0, 0).into_owned();
                    want.push((bits(nees(&e3, &p3)), bits(nees(&e, &est.covariance))));
                }
                assert_eq!(k, if stop == u64::MAX { 503 } else { 101 });
                // mid-batch, with finite position figures at the last steps: what a missing
                // flush would leave NaN (paper mode's 12-D NEES may itself be undefined there:
                // its P is near-singular outside the position, NEES ~1e8–1e9, so only the
                // position figure is required finite)
                assert!(!k.is_multiple_of(nees::LANES as u64));
                let nan = f64::NAN.to_bits();
                assert!(want.iter().rev().take(3).all(|w| w.0 != nan));
                let (np, nf) = m.nees_series();
                let got: Vec<(u64, u64)> = np
                    .iter()
                    .zip(nf)
                    .map(|(a, b)| (a.to_bits(), b.to_bits()))
                    .collect();
                assert_eq!(got, want, "{mode:?} {duration}");
            }
        }
    }

    /// `smooth` and `tof_ignored` on a short run of the paper mission with ranges by time of
    /// flight, gusts and thrust noise: the default mode gets a smoother report (one complete
    /// recording, every evaluation instant matched, its forward figures the mode's own, the
    /// smoothed RMSE below the forward one and the smoothing bound below the forward bound on
    /// every axis); paper mode gets none; the `tof-ignored` entry is the default mode told no
    /// emission times, and its error differs. Without time of flight there is no such entry.
    #[test]
    fn smoother_and_tof_ignored_entries() {
        let mut s = Scenario::paper();
        s.duration = 40.0;
        s.sensors.range.time_of_flight = true;
        s.disturbance.gust.sigma_horizontal = 0.03;
        s.disturbance.gust.tau_horizontal = 30.0;
        s.disturbance.thrust.sigma_newton = 0.5;
        let cfgs = NavConfig::both_modes(&s);
        let opts = MonteCarloOptions {
            smooth: true,
            tof_ignored: true,
            ..MonteCarloOptions::default()
        };
        let r = monte_carlo_with(&s, &cfgs, 1, 3, &opts, |_, _| {});
        assert_eq!(r.modes.len(), 3);
        let d = r.mode(FilterMode::Tight).unwrap();
        assert!(!d.tof_ignored);
        let sm = d.smoother.as_ref().unwrap();
        assert_eq!(
            (sm.runs, sm.incomplete_runs, sm.unmatched_samples),
            (1, 0, 0)
        );
        assert!(sm.samples > 900, "{}", sm.samples);
        assert_eq!(sm.bytes_per_step, 7096);
        let (b, fb) = (
            sm.smoothing_pcrlb_position_converged.unwrap(),
            sm.pcrlb_position_converged.unwrap(),
        );
        let mode_bound = d.pcrlb_position_converged.unwrap();
        for k in 0..3 {
            let (f, m) = (
                sm.forward_rmse_position_converged[k],
                d.rmse_position_converged[k],
            );
            assert!((f - m).abs() <= 1e-12 * m, "axis {k}: {f} vs {m}");
            assert!((fb[k] - mode_bound[k]).abs() <= 1e-12 * mode_bound[k]);
            assert!(sm.rmse_position_converged[k] < f, "axis {k}");
            assert!(b[k] < fb[k], "axis {k}: {b:?} vs {fb:?}");
        }
        assert_eq!(sm.bound_fallback_steps, 0);
        assert!(r.mode(FilterMode::Paper).unwrap().smoother.is_none());
        let t = &r.modes[2];
        assert!(t.tof_ignored && t.mode == FilterMode::Tight && t.smoother.is_none());
        assert_eq!(t.label(), "tof-ignored");
        assert_ne!(t.rmse_position_converged, d.rmse_position_converged);
        s.sensors.range.time_of_flight = false;
        let r = monte_carlo_with(&s, &cfgs, 1, 3, &opts, |_, _| {});
        assert_eq!(r.modes.len(), 2);
    }
}
