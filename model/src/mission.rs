//! A mission = a [`Simulation`] feeding a [`Navigator`], with metrics accumulated against
//! truth. Used by the demo, the FMU and the bridge's `simulate`.
//!
//! - [`Mission`]: Clone + Serialize + Deserialize; step it to a time, read truth, estimate
//!   and the measurements of the last step.
//! - [`monte_carlo`]: seeded runs of one or more filter modes on a scenario, returning a
//!   [`MonteCarloReport`] that prints as a table (`Display`) and serializes to JSON.

use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::measurement::Measurement;
use crate::metrics::consistency::nees;
use crate::metrics::table::{error, PAPER_RMSE_POSITION};
use crate::metrics::{
    ChannelNis, Consistency, Crlb, ErrorAccumulator, NeesSeries, NisAccumulator, Table7,
};
use crate::nav::{Estimate, FilterMode, NavConfig, Navigator, ReasonCounts};
use crate::scenario::Scenario;
use crate::sim::{Simulation, Truth};
use crate::state::State12;
use crate::stepper::Stepper;
use crate::vehicle::Vehicle;

/// Default evaluation step of a mission, s (the IMU rate of Table 6).
pub const EVAL_STEP: f64 = 0.02;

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
    /// Also run the posterior CRLB along the truth.
    pub crlb: bool,
    /// Record a per-sample time series.
    pub record: bool,
    /// Evaluation step, s.
    pub step: f64,
}

impl Default for MissionOptions {
    fn default() -> Self {
        Self {
            crlb: true,
            record: false,
            step: EVAL_STEP,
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

/// A running mission: truth + sensors + navigator + metrics.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Mission {
    stepper: Stepper,
    crlb: Option<Crlb>,
    options: MissionOptions,
    errors: ErrorAccumulator,
    nis: NisAccumulator,
    nees_position: Vec<f64>,
    nees_full: Vec<f64>,
    series: Vec<SeriesSample>,
    finite: bool,
    max_horizontal_error: f64,
}

impl Mission {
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
        let crlb = options.crlb.then(|| {
            let cfg = NavConfig {
                mode: FilterMode::Tight,
                ..config.clone()
            };
            Crlb::new(&cfg, Vehicle::new(scenario.vehicle.clone()), t0)
        });
        Self {
            stepper,
            crlb,
            options,
            errors: ErrorAccumulator::default(),
            nis: NisAccumulator::default(),
            nees_position: Vec::new(),
            nees_full: Vec::new(),
            series: Vec::new(),
            finite: true,
            max_horizontal_error: 0.0,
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
        let nis = &mut self.nis;
        self.stepper.step_to(
            t,
            |_| true,
            |_, r| {
                if let Ok(f) = r {
                    if let Some(v) = f.nis {
                        nis.add(f.channel, f.dof as usize, v);
                    }
                }
            },
        );
        // truth at the end of the step: the sensors sample within it
        let truth = self.stepper.truth().vehicle;
        let now = self.stepper.time();
        if let Some(c) = &mut self.crlb {
            for m in self.stepper.measurements() {
                c.predict(&truth, m.t);
                c.measure(&truth, &m.kind);
            }
            c.predict(&truth, now);
            c.sample();
        }
        self.score(&truth, now);
    }

    fn score(&mut self, truth: &State12, t: f64) {
        let est = self.stepper.estimate();
        let x = est.state;
        if !x.iter().all(|v| v.is_finite()) || !est.covariance.iter().all(|v| v.is_finite()) {
            self.finite = false;
            return;
        }
        self.errors.add(truth, &x);
        let e = error(truth, &x);
        let ep = Vector3::new(e[0], e[1], e[2]);
        let pp: Matrix3<f64> = est.covariance.fixed_view::<3, 3>(0, 0).into_owned();
        self.nees_position.push(nees(&ep, &pp).unwrap_or(f64::NAN));
        self.nees_full
            .push(nees(&e, &est.covariance).unwrap_or(f64::NAN));
        self.max_horizontal_error = self.max_horizontal_error.max(e[0].hypot(e[1]));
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
        RunSummary {
            table: self.errors.table(),
            finite: self.finite,
            max_horizontal_error: self.max_horizontal_error,
            rejections: self.stepper.estimate().health.rejected_by_reason,
            reinitialisations: self.stepper.estimate().health.reinitialisations,
            crlb_position: self.crlb.as_ref().map(|c| c.rms_bound()),
        }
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
    /// No NaN or infinity ever appeared in the estimate.
    pub finite: bool,
    /// Largest horizontal error seen, m.
    pub max_horizontal_error: f64,
    /// Rejections by reason.
    pub rejections: ReasonCounts,
    /// Controlled re-initialisations.
    pub reinitialisations: u64,
    /// RMS posterior CRLB of x, y, z, m.
    pub crlb_position: Option<[f64; 3]>,
}

/// Monte Carlo figures of one filter mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeReport {
    /// Filter mode.
    pub mode: FilterMode,
    /// Table 7 pooled over every sample of every run (RMSE = √MSE).
    pub table: Table7,
    /// Per-run position RMSE [x, y, z], m.
    pub rmse_per_run: Vec<[f64; 3]>,
    /// Averaged NEES of the position (3 dof).
    pub nees_position: Consistency,
    /// Averaged NEES of the full 12-state [η; ν].
    pub nees_full: Consistency,
    /// Time-averaged NIS per channel.
    pub nis: Vec<ChannelNis>,
    /// Rejections summed over runs.
    pub rejections: ReasonCounts,
    /// Re-initialisations summed over runs.
    pub reinitialisations: u64,
    /// Runs without any NaN or infinity.
    pub finite_runs: usize,
    /// Largest horizontal error over all runs, m.
    pub max_horizontal_error: f64,
    /// RMS posterior CRLB of x, y, z averaged over runs, m.
    pub crlb_position: [f64; 3],
    /// Time series of the first run, if requested.
    pub series: Vec<SeriesSample>,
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
pub fn monte_carlo(
    scenario: &Scenario,
    configs: &[NavConfig],
    runs: usize,
    seed: u64,
    record_first: bool,
    mut progress: impl FnMut(usize, usize),
) -> MonteCarloReport {
    let total = runs * configs.len();
    let mut done = 0;
    let mut modes = Vec::new();
    for cfg in configs {
        let mut pooled = ErrorAccumulator::default();
        let mut nis = NisAccumulator::default();
        let mut nees_p = NeesSeries::new(3);
        let mut nees_f = NeesSeries::new(12);
        let mut rejections = ReasonCounts::default();
        let mut rmse_per_run = Vec::new();
        let mut reinit = 0;
        let mut finite_runs = 0;
        let mut max_err: f64 = 0.0;
        let mut crlb_sum = [0.0; 3];
        let mut series = Vec::new();
        for i in 0..runs {
            let options = MissionOptions {
                crlb: cfg.mode == FilterMode::Tight,
                record: record_first && i == 0,
                step: EVAL_STEP,
            };
            let mut m = Mission::new(scenario, seed + i as u64, cfg, options);
            m.run_to_end();
            let s = m.summary();
            pooled.merge(&m.errors);
            nis.merge(&m.nis);
            nees_p.add_run(&m.nees_position);
            nees_f.add_run(&m.nees_full);
            let r = s.rejections;
            rejections.non_finite += r.non_finite;
            rejections.out_of_order += r.out_of_order;
            rejections.unknown_buoy += r.unknown_buoy;
            rejections.negative_range += r.negative_range;
            rejections.gated += r.gated;
            rejections.geometry += r.geometry;
            rejections.refused += r.refused;
            reinit += s.reinitialisations;
            finite_runs += usize::from(s.finite);
            max_err = max_err.max(s.max_horizontal_error);
            rmse_per_run.push([
                s.table.rmse_eta[0],
                s.table.rmse_eta[1],
                s.table.rmse_eta[2],
            ]);
            if let Some(c) = s.crlb_position {
                for k in 0..3 {
                    crlb_sum[k] += c[k] * c[k];
                }
            }
            if options.record {
                series = m.series.clone();
            }
            done += 1;
            progress(done, total);
        }
        let n = runs.max(1) as f64;
        modes.push(ModeReport {
            mode: cfg.mode,
            table: pooled.table(),
            rmse_per_run,
            nees_position: nees_p.verdict(),
            nees_full: nees_f.verdict(),
            nis: nis.verdicts(),
            rejections,
            reinitialisations: reinit,
            finite_runs,
            max_horizontal_error: max_err,
            crlb_position: crlb_sum.map(|v| (v / n).sqrt()),
            series,
        });
    }
    MonteCarloReport {
        scenario: scenario.name.clone(),
        runs,
        seed,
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
        write!(f, "{:<6}", "axis")?;
        for m in &self.modes {
            write!(f, " {:>14}", format!("{} mode", mode_name(m.mode)))?;
        }
        writeln!(f, " {:>14} {:>12}", "paper Table 7", "CRLB")?;
        let crlb = self
            .mode(FilterMode::Tight)
            .or(self.modes.first())
            .map(|m| m.crlb_position)
            .unwrap_or([0.0; 3]);
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            write!(f, "{axis:<6}")?;
            for m in &self.modes {
                write!(f, " {:>14.4}", m.table.rmse_eta[k])?;
            }
            writeln!(
                f,
                " {:>14.4} {:>12.4}",
                self.paper_rmse_position[k], crlb[k]
            )?;
        }
        for m in &self.modes {
            writeln!(f)?;
            writeln!(f, "{} mode (pooled over runs):", mode_name(m.mode))?;
            write!(f, "{}", m.table)?;
            let show = |c: &Consistency| {
                format!(
                    "{:.3} in [{:.3}, {:.3}]: {} ({:.0} % of steps inside)",
                    c.mean,
                    c.bounds[0],
                    c.bounds[1],
                    if c.inside { "inside" } else { "OUTSIDE" },
                    100.0 * c.fraction_inside
                )
            };
            writeln!(f, "NEES position (3 dof): {}", show(&m.nees_position))?;
            writeln!(f, "NEES full (12 dof):    {}", show(&m.nees_full))?;
            for c in &m.nis {
                writeln!(
                    f,
                    "NIS {:<14} ({} dof, n={}): {:.3} in [{:.3}, {:.3}]",
                    c.channel,
                    c.consistency.dof,
                    c.consistency.n,
                    c.consistency.mean,
                    c.consistency.bounds[0],
                    c.consistency.bounds[1]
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
                "finite runs {}/{}, max horizontal error {:.3} m",
                m.finite_runs, self.runs, m.max_horizontal_error
            )?;
        }
        Ok(())
    }
}
