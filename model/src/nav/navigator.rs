//! The [`Navigator`]: validates each measurement, predicts to its time with the shared process
//! model, dispatches it to the configured mode, and keeps the [`Estimate`] and [`Health`].

use nalgebra::{Vector2, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::validate::ConfigError;

use super::chi2::gate_threshold;
use super::config::{NavConfig, MAX_BUOYS};
use super::geometry::slant_range_fix;
use super::health::{Divergence, NisWindow, AIDING_GATED_NIS_CAP, MIN_DOF};
use super::history::History;
use super::paper::{self, PaperFilter, SAME_INSTANT};
use super::process::Process;
use super::smoother::Recorder;
use super::tight::{self, TightFilter};
use super::update::{copy_nav_block, UpdateResult};
use super::{
    Action, Biases, Covariance, Estimate, FilterMode, FixReport, Fused, Health, Rejection,
};
use crate::channel::Channel;
use crate::measurement::{Measurement, MeasurementKind};
use crate::state::{self, State12};
use crate::vehicle::Vehicle;

/// Ranges of one buoy gated shorter than predicted with none of its ranges fused between,
/// while another buoy's latest range was fused, after which that buoy's state is
/// re-initialised from its broadcast position (`Navigator::buoy_state_suspect`). Two: a third
/// range is fused first often enough to do the damage (field seed 829: gated, gated, then
/// fused at NIS 19 and the surface current thrown to 1.3 m/s).
pub const BUOY_RESET_AFTER: u32 = 2;

/// The latest slant range heard from one buoy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct RangeSample {
    t: f64,
    range: f64,
    buoy_position: Vector3<f64>,
    /// Already used in a two-circle fix (never fused twice).
    used: bool,
}

/// Both variants are plain fixed-size data; boxing would put a heap allocation in `Clone`.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Serialize, Deserialize)]
enum Filter {
    Paper(PaperFilter),
    Tight(TightFilter),
}

/// The navigation filter. Clone + Serialize + Deserialize: it holds no pointers, so a
/// serialized copy restores bit-identically.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Navigator {
    config: NavConfig,
    t0: f64,
    t: f64,
    tau: Vector6<f64>,
    /// The codes `tau` was computed from (τ is recomputed only when they change).
    codes: [f64; 6],
    /// When the codes last arrived (`None`: never, or not taken): older than
    /// `input_timeout`, the command is forgotten for the process noise.
    codes_t: Option<f64>,
    process: Process,
    filter: Filter,
    ranges: [Option<RangeSample>; MAX_BUOYS],
    last_range_t: [Option<f64>; MAX_BUOYS],
    /// The filter's dead reckoning over the last second or so (late ranges).
    history: History,
    /// Windowed NIS of the divergence monitor.
    nis_window: NisWindow,
    /// The same over the slant ranges and buoy fixes alone.
    aiding_window: NisWindow,
    /// The verdict of the last refresh (recovery runs on its rising edge).
    was_diverging: bool,
    /// Per buoy: its ranges gated in a row, and whether its latest range was fused (the
    /// evidence that tells a wrong buoy state from a wrong vehicle position).
    buoy_gated: [u32; MAX_BUOYS],
    /// When a range was still gated right after its buoy was reset from the position it
    /// broadcast: the vehicle's position is at fault, and the next range within
    /// `pair_window` re-initialises it from the pair.
    vehicle_suspect: Option<f64>,
    buoy_fused: [bool; MAX_BUOYS],
    /// [`BUOY_RESET_AFTER`] (a test switches the rule off to exercise the NIS verdict alone).
    buoy_reset_after: u32,
    /// The forward pass recorded for the smoother (default mode, when started); not part of
    /// the navigator's serialized state, and not copied by `clone` (a clone does not record).
    #[serde(skip)]
    recorder: RecorderSlot,
    /// χ² gate thresholds indexed by degrees of freedom (index 0 unused).
    gates: [f64; 4],
    /// `tight::bias_caps(&config)`, the default mode's variance caps, built at the first
    /// prediction or measurement after a start, a restore or a reconfiguration instead of
    /// after every one (≈ 100 instructions a call, five or six calls a cycle). Derived from
    /// the configuration, so not serialized: a restored navigator builds it again.
    /// Whether the default mode's P meets them is P's own to know ([`tight::Covariance`]:
    /// every write of P but the tracked updates forgets it).
    #[serde(skip)]
    caps: Option<tight::StateN>,
    pub(super) estimate: Estimate,
}

impl Navigator {
    /// A navigator starting at time `t0` from the initial guess `x0` (x̂0 of eq. 37) with the
    /// MMT-300 vehicle model. The configuration is used as given; see [`Navigator::try_new`].
    pub fn new(config: &NavConfig, x0: &State12, t0: f64) -> Self {
        Self::with_vehicle(config, Vehicle::mmt300(), x0, t0)
    }

    /// As [`Navigator::new`], after [`NavConfig::validate`].
    pub fn try_new(config: &NavConfig, x0: &State12, t0: f64) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self::new(config, x0, t0))
    }

    /// The navigator a scenario describes: its `[vehicle]` as the process model and the filter
    /// tuned from its sensor models ([`NavConfig::tuned_for`]), the scenario's `[filter]` mode.
    /// What the FMUs run; `cargo xtask demo` and the bridge tune the same way.
    pub fn for_scenario(scenario: &crate::scenario::Scenario, x0: &State12, t0: f64) -> Self {
        let vehicle = Vehicle::new(scenario.vehicle.clone());
        Self::with_vehicle(&NavConfig::tuned_for(scenario), vehicle, x0, t0)
    }

    /// A navigator whose process model is `vehicle` (the scenario's `[vehicle]`).
    pub fn with_vehicle(config: &NavConfig, vehicle: Vehicle, x0: &State12, t0: f64) -> Self {
        let x0 = if x0.iter().all(|v| v.is_finite()) {
            *x0
        } else {
            State12::zeros()
        };
        let filter = match config.mode {
            FilterMode::Paper => Filter::Paper(PaperFilter::default()),
            FilterMode::Tight => Filter::Tight(TightFilter::new(&x0, config)),
        };
        let gates = [
            0.0,
            gate_threshold(1, config.gate_sigma),
            gate_threshold(2, config.gate_sigma),
            gate_threshold(3, config.gate_sigma),
        ];
        let mut nav = Self {
            config: config.clone(),
            t0,
            t: t0,
            tau: Vector6::zeros(),
            codes: [0.0; 6],
            codes_t: None,
            process: Process::new(vehicle, config.process, config.jacobian_period)
                .with_command_noise(&config.command_noise),
            filter,
            ranges: [None; MAX_BUOYS],
            last_range_t: [None; MAX_BUOYS],
            history: History::new(t0),
            nis_window: NisWindow::new(t0),
            aiding_window: NisWindow::with_cap(t0, AIDING_GATED_NIS_CAP),
            was_diverging: false,
            buoy_gated: [0; MAX_BUOYS],
            vehicle_suspect: None,
            buoy_fused: [false; MAX_BUOYS],
            buoy_reset_after: BUOY_RESET_AFTER,
            recorder: RecorderSlot(None),
            gates,
            caps: None,
            estimate: Estimate {
                t: t0,
                // paper mode's x̂ and P are these (`paper` module docs); the default mode's
                // refresh overwrites them
                state: x0,
                covariance: Covariance::new(paper::initial_covariance(config)),
                health: Health {
                    ok: true,
                    ..Health::default()
                },
                biases: Biases::default(),
            },
        };
        nav.refresh();
        nav
    }

    /// Replaces the tuning while running (a ground station changing a parameter), after
    /// [`NavConfig::validate`]. The estimate, its covariance and every history are kept; the new
    /// noise models, process noise, gate and re-initialisation rules apply from the next
    /// prediction or update; a state the new tuning switches off (`vertical_current_sigma`, a
    /// `mismatch_sigma` from positive to 0) is decoupled at its prior mean, and one it switches
    /// on starts at its prior
    /// ([`TightFilter::switch_states`](super::tight::TightFilter::switch_states)). What shapes the
    /// state or was consumed at start cannot change:
    /// `mode`, `process`, `buoys`, `jacobian_period` and the initial covariance (`init_variance`,
    /// `paper_p0`) are refused with their key when they differ. On any error nothing changes.
    pub fn reconfigure(&mut self, config: &NavConfig) -> Result<(), ConfigError> {
        config.validate()?;
        let c = &self.config;
        let fixed: [(&str, bool, &dyn std::fmt::Debug); 6] = [
            ("mode", config.mode != c.mode, &config.mode),
            ("process", config.process != c.process, &config.process),
            ("buoys", config.buoys != c.buoys, &config.buoys),
            (
                "jacobian_period",
                config.jacobian_period != c.jacobian_period,
                &config.jacobian_period,
            ),
            (
                "init_variance",
                config.init_variance != c.init_variance,
                &config.init_variance,
            ),
            ("paper_p0", config.paper_p0 != c.paper_p0, &config.paper_p0),
        ];
        if let Some((key, _, value)) = fixed.iter().find(|(_, changed, _)| *changed) {
            return Err(ConfigError::new(
                *key,
                value,
                "is fixed when the navigator starts",
            ));
        }
        self.gates = [
            0.0,
            gate_threshold(1, config.gate_sigma),
            gate_threshold(2, config.gate_sigma),
            gate_threshold(3, config.gate_sigma),
        ];
        // a state switched off is decoupled (the loops over the live states need it); one
        // switched on starts from its prior variance
        if let Filter::Tight(f) = &mut self.filter {
            f.switch_states(&self.config, config);
        }
        self.config = config.clone();
        self.caps = None;
        self.refresh();
        Ok(())
    }

    /// The configuration in use.
    pub fn config(&self) -> &NavConfig {
        &self.config
    }

    /// The filter time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The current estimate.
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// The process model with its per-step process noise as the last prediction left it
    /// (the diagnostics read its PSD and the stabilizers' remainder from it).
    pub fn process(&self) -> &Process {
        &self.process
    }

    /// The default mode's full augmented state and covariance (None in paper mode).
    pub fn augmented(&self) -> Option<&TightFilter> {
        match &self.filter {
            Filter::Tight(f) => Some(f),
            Filter::Paper(_) => None,
        }
    }

    /// Checks a measurement without touching the state.
    #[inline(always)]
    fn validate(&self, m: &Measurement) -> Result<(), Rejection> {
        let channel = m.kind.channel();
        if !m.t.is_finite() || !m.kind.is_finite() {
            return Err(Rejection::NonFinite { channel });
        }
        if m.t < self.t && !self.late_range_fusable(m) {
            return Err(Rejection::OutOfOrder {
                t: m.t,
                now: self.t,
            });
        }
        match m.kind {
            MeasurementKind::SlantRange { buoy, range, .. } => {
                if buoy >= self.config.buoys {
                    return Err(Rejection::UnknownBuoy {
                        buoy,
                        buoys: self.config.buoys,
                    });
                }
                if range < 0.0 {
                    return Err(Rejection::NegativeRange { buoy, range });
                }
            }
            MeasurementKind::BuoyFix { buoy, .. } if buoy >= self.config.buoys => {
                return Err(Rejection::UnknownBuoy {
                    buoy,
                    buoys: self.config.buoys,
                });
            }
            _ => {}
        }
        Ok(())
    }

    /// Predicts to the measurement's time and fuses it, or rejects it with a reason.
    /// Rejections are counted in [`Health`]; input errors leave the state unchanged.
    pub fn push(&mut self, m: &Measurement) -> Result<Fused, Rejection> {
        let res = self.fuse_counted(m);
        self.refresh();
        self.recover();
        res
    }

    /// Pushes `measurements` (in time order, as `push` expects them), each as
    /// [`Navigator::push`] would, and hands each outcome to `fused` with the measurement
    /// pushed: the outcomes, the navigator and its [`Estimate`] afterwards are bit for bit
    /// those of pushing them one at a time. What a push does for the estimate alone is done
    /// once, after the last: the copies of x̂, of P's navigation block and of the biases
    /// (≈ 150 instructions a push in the default mode) and the time since each buoy's range.
    /// The windowed NIS and the divergence verdict are still judged after every push, since
    /// the verdict's rising edge resets the confidence before the next push; where it does,
    /// the estimate is brought up to date first, as `push` has it then. `fused` runs right
    /// after each push, before the next measurement is drawn from `measurements`. For a
    /// cycle's measurements (the samples due at one instant) and a communication step's.
    pub fn push_all<I>(
        &mut self,
        measurements: I,
        mut fused: impl FnMut(&Measurement, &Result<Fused, Rejection>),
    ) where
        I: IntoIterator,
        I::Item: std::borrow::Borrow<Measurement>,
    {
        let mut stale = false;
        for m in measurements {
            let m = std::borrow::Borrow::<Measurement>::borrow(&m);
            let res = self.fuse_counted(m);
            self.refresh_verdict();
            if self.rising_edge() {
                // the estimate as `push` has it when its recovery starts
                self.refresh_estimate();
                self.reset_confidence();
                stale = false;
            } else {
                stale = true;
            }
            fused(m, &res);
        }
        if stale {
            self.refresh_estimate();
        }
    }

    /// A push up to its refresh: validation, prediction, dispatch and the health counters.
    #[inline(always)]
    fn fuse_counted(&mut self, m: &Measurement) -> Result<Fused, Rejection> {
        let ci = m.kind.channel();
        let res = match self.validate(m) {
            Ok(()) => {
                self.flush_pending_before(m.t);
                self.advance(m.t);
                self.dispatch(m)
            }
            Err(e) => Err(e),
        };
        let h = &mut self.estimate.health;
        match &res {
            Ok(_) => {
                h.accepted += 1;
                h.accepted_by_channel[ci] += 1;
            }
            Err(e) => {
                h.rejected += 1;
                h.rejected_by_channel[ci] += 1;
                e.count(&mut h.rejected_by_reason);
            }
        }
        res
    }

    /// Recovery from a divergence verdict (default mode, on its rising edge): the covariance
    /// of the navigation states, the current at the vehicle (north, east and the vertical
    /// state) and the gyro bias goes back to
    /// its initial value, decoupled from the rest, so the filter listens to its sensors again
    /// (a position far off is then gated range after range and re-initialised from a
    /// two-circle fix); the NIS window restarts. The gyro bias is reset with the navigation
    /// states because the rate rows (ω + b_g) split a diverged rate estimate's error into it:
    /// left confident, it would hold the wrong rate after the reset. The means stay (as the
    /// current's): the reset is of the confidence.
    fn recover(&mut self) {
        if self.rising_edge() {
            self.reset_confidence();
        }
    }

    /// Whether the last verdict is a recoverable divergence that the one before was not
    /// (and remembers it for the next call).
    #[inline(always)]
    fn rising_edge(&mut self) -> bool {
        let was = self.was_diverging;
        let now = self
            .estimate
            .health
            .divergence
            .is_some_and(|d| d.recoverable());
        self.was_diverging = now;
        now && !was
    }

    /// [`Navigator::recover`]'s reset, out of line: `recover` runs after every push and
    /// returns at its first test but for a rising edge (inlined, this body's frame was the
    /// early return's cost too: ≈ 12 instructions a push, callgrind).
    #[cold]
    #[inline(never)]
    fn reset_confidence(&mut self) {
        let Filter::Tight(f) = &mut self.filter else {
            return;
        };
        let p0 = tight::initial_covariance(&self.config);
        let reset = (0..12)
            .chain([tight::CURRENT, tight::CURRENT + 1, tight::VERTICAL_CURRENT])
            .chain(tight::GYRO_BIAS..tight::GYRO_BIAS + 3);
        for i in reset {
            f.decouple(i, p0[(i, i)]);
        }
        if let Some(Divergence::RangeNis { .. }) = self.estimate.health.divergence {
            // the ranges and fixes accuse the buoy states as much as the vehicle's: every
            // buoy starts again from its latest broadcast position (at most a second old:
            // 0.2 m of drift beside the fix's σ)
            let last: [Option<Vector3<f64>>; tight::BUOY_STATES] = std::array::from_fn(|i| {
                let b = f.last_fix[i];
                (f.buoy_ready[i] && b.iter().all(|v| v.is_finite()))
                    .then(|| Vector3::new(b.x, b.y, 0.0))
            });
            for (i, b) in last.iter().enumerate() {
                if let Some(b) = b {
                    self.reset_buoy(i, b, 0.0);
                }
            }
        }
        self.nis_window.clear(self.t);
        self.aiding_window.clear(self.t);
        let h = &mut self.estimate.health;
        h.divergence_resets += 1;
        h.reinitialisations += 1;
        self.refresh_estimate_only();
    }

    /// Copies the filter's state into the estimate without re-evaluating the verdict.
    fn refresh_estimate_only(&mut self) {
        if let Filter::Tight(f) = &self.filter {
            let e = &mut self.estimate;
            e.state.copy_from(&f.x.fixed_rows::<12>(0));
            copy_nav_block(&f.p, e.covariance.write());
        }
    }

    /// Predicts the state to time `t` without fusing anything (a held MRC velocity older
    /// than `t` is fused first, at its own time).
    pub fn predict_to(&mut self, t: f64) -> Result<(), Rejection> {
        if !t.is_finite() {
            return Err(Rejection::NonFiniteTime { t });
        }
        if t < self.t {
            return Err(Rejection::OutOfOrder { t, now: self.t });
        }
        self.flush_pending_before(t);
        self.advance(t);
        self.refresh();
        self.recover();
        Ok(())
    }

    fn flush_pending_before(&mut self, t: f64) {
        if let Filter::Paper(f) = &mut self.filter {
            if f.pending.is_some_and(|p| p.t < t - SAME_INSTANT) {
                let e = &mut self.estimate;
                let mut f = f.view(&mut e.state, &mut e.covariance);
                if let Some(UpdateResult::Refused) = f.flush(&self.config) {
                    self.estimate.health.rejected_by_reason.refused += 1;
                }
            }
        }
    }

    /// Prediction in steps of at most `max_step` (nothing when `t` is not later than the
    /// filter time: most pushes of a cycle share its time).
    #[inline(always)]
    fn advance(&mut self, t: f64) {
        if t - self.t > 0.0 {
            self.advance_steps(t);
        }
    }

    /// [`Navigator::advance`]'s steps, out of line: inlined, the prediction's frame was set
    /// up by every push, those with nothing to predict too (callgrind: ≈ 19 instructions
    /// a call of `advance`, five calls of six without a step). Its one caller has checked
    /// that `t` is after the filter time (`t - self.t > 0`, so not NaN either).
    #[inline(never)]
    fn advance_steps(&mut self, t: f64) {
        let mut remaining = t - self.t;
        debug_assert!(remaining > 0.0, "advance_steps without a step");
        // codes older than the timeout are no longer the known input (the whole step takes
        // the full-thrust bound: conservative by at most `input_timeout`)
        if self
            .codes_t
            .is_some_and(|tc| t - tc > self.config.input_timeout)
        {
            self.process.expire_command();
            self.codes_t = None;
        }
        let steps = (remaining / self.config.max_step).ceil().max(1.0);
        let dt = remaining / steps;
        let n = steps as u64;
        let mut now = self.t;
        for k in 0..n {
            let h = if k + 1 == n { remaining } else { dt };
            match &mut self.filter {
                Filter::Paper(f) => {
                    let e = &mut self.estimate;
                    let before = position(&e.state);
                    f.view(&mut e.state, &mut e.covariance).predict(
                        &mut self.process,
                        &self.tau,
                        h,
                    );
                    self.history.push(now + h, &(position(&e.state) - before));
                }
                Filter::Tight(f) => {
                    let before = Vector3::new(f.x[state::X], f.x[state::Y], f.x[state::Z]);
                    // the posterior before the step, copied only when recording (the
                    // recorder keeps the upper triangle, which is current)
                    let snapshot = self.recorder.0.as_ref().map(|_| (f.x, *f.p));
                    // F and G only for the recorder (copies of ≈ 1.8 KB a step otherwise)
                    let jac = if snapshot.is_some() {
                        Some(f.predict(&mut self.process, &self.tau, h, &self.config))
                    } else {
                        let caps = self
                            .caps
                            .get_or_insert_with(|| tight::bias_caps(&self.config));
                        f.predict_step_capped(&mut self.process, &self.tau, h, &self.config, caps);
                        None
                    };
                    let after = Vector3::new(f.x[state::X], f.x[state::Y], f.x[state::Z]);
                    self.history.push(now + h, &(after - before));
                    if let (Some(r), Some((x0, p0)), Some((jf, jg))) =
                        (&mut self.recorder.0, snapshot, jac)
                    {
                        let q = self.process.noise().last();
                        let fin: [f64; 6] = self.process.fin_remainder().into();
                        r.push(now, &x0, &p0, &jf, &jg, h, &f.x, &q, &fin);
                    }
                }
            }
            now += h;
            remaining -= h;
        }
        self.t = t;
    }

    /// A slant range received before the filter time but within `range_delay_horizon` and
    /// the dead-reckoning history (default mode): fused with the vehicle's position at
    /// reception.
    fn late_range_fusable(&self, m: &Measurement) -> bool {
        matches!(m.kind, MeasurementKind::SlantRange { .. })
            && matches!(self.filter, Filter::Tight(_))
            && self.t - m.t <= self.config.range_delay_horizon
            && m.t >= self.history.oldest()
    }

    /// Starts recording the forward pass for the smoother, with room for `steps` prediction
    /// sub-steps (allocated now; recording itself never allocates). Default mode only:
    /// returns false (and records nothing) in paper mode.
    pub fn start_recording(&mut self, steps: usize) -> bool {
        if !matches!(self.filter, Filter::Tight(_)) {
            return false;
        }
        self.recorder = RecorderSlot(Some(Recorder::with_capacity(steps + 1)));
        true
    }

    /// Stops recording and returns the forward pass, its last step the current posterior
    /// (`None` if no recording was started).
    pub fn finish_recording(&mut self) -> Option<Recorder> {
        let mut r = self.recorder.0.take()?;
        if let Filter::Tight(f) = &self.filter {
            let z12 = nalgebra::SMatrix::<f64, 12, 12>::zeros();
            let z3 = tight::Coupling::zeros();
            r.push(
                self.t, &f.x, &f.p, &z12, &z3, 0.0, &f.x, &[0.0; 6], &[0.0; 6],
            );
        }
        Some(r)
    }

    fn result_to(
        channel: Channel,
        r: Option<UpdateResult>,
        fix: Option<FixReport>,
    ) -> Result<Fused, Rejection> {
        match r {
            None => Ok(Fused {
                channel,
                action: Action::Held,
                nis: None,
                dof: 0,
                fix,
            }),
            Some(UpdateResult::Applied { nis, dof }) => Ok(Fused {
                channel,
                action: Action::Fused,
                nis: Some(nis),
                dof: dof as u8,
                fix,
            }),
            Some(UpdateResult::Gated { nis, threshold }) => Err(Rejection::Gated {
                channel,
                nis,
                threshold,
            }),
            Some(UpdateResult::Refused) => Err(Rejection::Refused { channel }),
        }
    }

    fn input(channel: Channel) -> Fused {
        Fused {
            channel,
            action: Action::Input,
            nis: None,
            dof: 0,
            fix: None,
        }
    }

    #[inline(always)]
    fn dispatch(&mut self, m: &Measurement) -> Result<Fused, Rejection> {
        let channel = m.kind.channel();
        match &m.kind {
            MeasurementKind::ThrusterCodes(c) => {
                if *c != self.codes || !self.process.noise().commanded() {
                    let tau = self.process.command(c);
                    if tau.iter().all(|v| v.is_finite()) {
                        self.tau = tau;
                        self.codes = *c;
                    }
                }
                // taken (finite): the known input from now, for `input_timeout`
                if *c == self.codes && self.process.noise().commanded() {
                    self.codes_t = Some(m.t);
                }
                return Ok(Self::input(channel));
            }
            MeasurementKind::BuoyFix { .. } if matches!(self.filter, Filter::Paper(_)) => {
                return Ok(Self::input(channel))
            }
            _ => {}
        }
        if let MeasurementKind::SlantRange {
            buoy,
            range,
            buoy_position,
            ..
        } = m.kind
        {
            self.ranges[buoy] = Some(RangeSample {
                t: m.t,
                range,
                buoy_position,
                used: false,
            });
            self.last_range_t[buoy] = Some(m.t);
        }
        let partner = match m.kind {
            MeasurementKind::SlantRange { buoy, .. } => self.partner(buoy, m.t),
            _ => None,
        };
        match &mut self.filter {
            Filter::Paper(f) => {
                let e = &mut self.estimate;
                let mut f = f.view(&mut e.state, &mut e.covariance);
                match &m.kind {
                    MeasurementKind::ImuVelocity(_) | MeasurementKind::Dvl { .. } => {
                        let r = f.hold_velocity(m.t, &m.kind, &self.config);
                        Self::result_to(channel, r, None)
                    }
                    MeasurementKind::SlantRange { buoy, .. } => {
                        let buoy = *buoy;
                        let Some(partner) = partner else {
                            return Self::result_to(channel, None, None);
                        };
                        let reference = Vector2::new(f.x[state::X], f.x[state::Y]);
                        let (a, b) = (self.ranges[buoy].unwrap(), self.ranges[partner].unwrap());
                        let fix = slant_range_fix(
                            &a.buoy_position,
                            a.range,
                            &b.buoy_position,
                            b.range,
                            f.x[state::Z],
                            &reference,
                        )?;
                        for i in [buoy, partner] {
                            if let Some(s) = &mut self.ranges[i] {
                                s.used = true;
                            }
                        }
                        let report = FixReport {
                            position: fix.position,
                            branch: fix.branch,
                            hdop: fix.hdop,
                        };
                        let r = f.fuse_fix(&fix.position, &self.config);
                        Self::result_to(channel, r, Some(report))
                    }
                    _ => {
                        let r = f.fuse_direct(&m.kind, &self.config);
                        Self::result_to(channel, r, None)
                    }
                }
            }
            Filter::Tight(_) => self.dispatch_tight(m),
        }
    }

    /// The default mode: buoy fixes into the buoy states, slant ranges by time of flight
    /// (late ones through the dead-reckoning history), everything else straight through.
    fn dispatch_tight(&mut self, m: &Measurement) -> Result<Fused, Rejection> {
        let channel = m.kind.channel();
        let cfg = &self.config;
        let Filter::Tight(f) = &mut self.filter else {
            return Self::result_to(channel, Some(UpdateResult::Refused), None);
        };
        match m.kind {
            MeasurementKind::BuoyFix { buoy, position } => {
                if tight::buoy_index(buoy).is_none() {
                    return Ok(Self::input(channel));
                }
                if !f.buoy_ready[buoy] {
                    f.init_buoy(buoy, &position, 0.0, cfg);
                    return Ok(Self::input(channel));
                }
                if f.last_fix[buoy] == position.xy() {
                    // a held position repeated: no new information
                    return Ok(Self::input(channel));
                }
                f.last_fix[buoy] = position.xy();
                let r = f.fuse(&m.kind, cfg, &self.gates, &tight::Context::default());
                monitor(&mut self.nis_window, cfg.health_window, m.t, &r);
                monitor_aiding(&mut self.aiding_window, cfg.health_window, m.t, &r, 2);
                Self::result_to(channel, r, None)
            }
            MeasurementKind::SlantRange {
                buoy,
                buoy_position,
                emitted,
                ..
            } => {
                // vehicle at reception (m.t), buoy at emission; the states are at self.t
                let delay = (self.t - m.t).max(0.0);
                let displacement = if delay > 0.0 {
                    match self.history.displacement_since(m.t) {
                        Some(d) => d,
                        None => {
                            return Err(Rejection::OutOfOrder {
                                t: m.t,
                                now: self.t,
                            })
                        }
                    }
                } else {
                    Vector3::zeros()
                };
                let lag = (self.t - emitted.unwrap_or(m.t).min(m.t)).max(0.0);
                // the broadcast position is a fix of the buoy at emission
                if tight::buoy_index(buoy).is_some() {
                    if !f.buoy_ready[buoy] {
                        f.init_buoy(buoy, &buoy_position, lag, cfg);
                    } else if f.last_fix[buoy] != buoy_position.xy() {
                        f.last_fix[buoy] = buoy_position.xy();
                        let fix = MeasurementKind::BuoyFix {
                            buoy,
                            position: buoy_position,
                        };
                        let ctx = tight::Context {
                            lag,
                            ..tight::Context::default()
                        };
                        let r = f.fuse(&fix, cfg, &self.gates, &ctx);
                        monitor(&mut self.nis_window, cfg.health_window, m.t, &r);
                        monitor_aiding(&mut self.aiding_window, cfg.health_window, m.t, &r, 2);
                        if let Some(UpdateResult::Gated { .. } | UpdateResult::Refused) = r {
                            let h = &mut self.estimate.health;
                            h.rejected_by_channel[Channel::BuoyFix] += 1;
                            if let Some(UpdateResult::Gated { .. }) = r {
                                h.rejected_by_reason.gated += 1;
                            } else {
                                h.rejected_by_reason.refused += 1;
                            }
                        }
                    }
                }
                let Filter::Tight(f) = &mut self.filter else {
                    return Self::result_to(channel, Some(UpdateResult::Refused), None);
                };
                let vel_var = 0.5 * (f.p[(state::U, state::U)] + f.p[(state::V, state::V)]);
                let ctx = tight::Context {
                    buoy_var: cfg.sigma_buoy_position.powi(2),
                    lag,
                    displacement,
                    extra_var: vel_var * delay * delay + cfg.buoy_walk_sigma.powi(2) * lag,
                };
                let mut r = f.fuse(&m.kind, cfg, &self.gates, &ctx);
                // a gated range shorter than predicted: multipath only ever lengthens a
                // range, so this one accuses the state (the innovation is read again only
                // for a gated range, whose update left the state as it was)
                let short = matches!(r, Some(UpdateResult::Gated { .. }))
                    && tight::batch_with(&f.x, &m.kind, cfg, &ctx).is_some_and(|b| b.y[0] < 0.0);
                if short {
                    self.buoy_gated[buoy] += 1;
                    if self.buoy_state_suspect(buoy) {
                        // the buoy's state is what is wrong: start it again from the position
                        // it broadcast and read this range against that
                        self.reset_buoy(buoy, &buoy_position, lag);
                        self.estimate.health.reinitialisations += 1;
                        self.estimate.health.buoy_resets += 1;
                        let Filter::Tight(f) = &mut self.filter else {
                            return Self::result_to(channel, Some(UpdateResult::Refused), None);
                        };
                        r = f.fuse(&m.kind, &self.config, &self.gates, &ctx);
                        // still gated against the position the buoy itself broadcast (its
                        // state at the fix variance): the buoy was not the fault, the
                        // vehicle's position is. Another buoy's fused range agrees with the
                        // vehicle only along its own line of sight, so without this an error
                        // across that line (3 m after a 30 s blackout, `tests/sensor_blackout.rs`)
                        // reset this buoy every other ping and never reached `reinit_after`.
                        // The partner's range of the same ping is usually pushed after this
                        // one (channel order), so the fix waits for it (`vehicle_suspect`).
                        if matches!(r, Some(UpdateResult::Gated { .. })) {
                            self.vehicle_suspect = Some(m.t);
                        }
                    }
                }
                let cfg = &self.config;
                monitor(&mut self.nis_window, cfg.health_window, m.t, &r);
                monitor_aiding(&mut self.aiding_window, cfg.health_window, m.t, &r, 1);
                let applied = matches!(r, Some(UpdateResult::Applied { .. }));
                self.buoy_fused[buoy] = applied;
                if applied {
                    self.buoy_gated[buoy] = 0;
                }
                // a vehicle fault found within `pair_window`: re-initialise from this range
                // and the accusing one
                if self
                    .vehicle_suspect
                    .is_some_and(|ts| m.t - ts <= self.config.pair_window)
                {
                    if let Some(fused) = self.reinitialise(buoy, m.t) {
                        self.vehicle_suspect = None;
                        self.buoy_gated = [0; MAX_BUOYS];
                        return Ok(fused);
                    }
                }
                match r {
                    Some(UpdateResult::Applied { .. }) => {
                        self.estimate.health.consecutive_range_rejections = 0;
                        Self::result_to(channel, r, None)
                    }
                    Some(UpdateResult::Gated { .. }) => {
                        self.estimate.health.consecutive_range_rejections += 1;
                        if self.estimate.health.consecutive_range_rejections
                            >= self.config.reinit_after
                        {
                            if let Some(fused) = self.reinitialise(buoy, m.t) {
                                return Ok(fused);
                            }
                        }
                        Self::result_to(channel, r, None)
                    }
                    _ => Self::result_to(channel, r.or(Some(UpdateResult::Refused)), None),
                }
            }
            _ => {
                let caps = self.caps.get_or_insert_with(|| tight::bias_caps(cfg));
                let ctx = tight::Context::default();
                let r = f.fuse_tracked(&m.kind, cfg, caps, &self.gates, &ctx);
                monitor(&mut self.nis_window, cfg.health_window, m.t, &r);
                Self::result_to(channel, r.or(Some(UpdateResult::Refused)), None)
            }
        }
    }

    /// Whether buoy `buoy`'s position states (not the vehicle's) are what the gated ranges
    /// accuse: [`BUOY_RESET_AFTER`] of its ranges were gated *shorter* than predicted with
    /// none fused between, while another buoy's latest range was fused, so the vehicle's
    /// position agrees with that buoy and the fault is at this one. Shorter, because multipath
    /// only lengthens a range: two outliers in a row (gated longer) are not a fault of the
    /// state, and resetting a converged buoy for them would cost its accuracy. What it
    /// catches: a multipath outlier fused as a buoy's first range, while the buoy's state is
    /// no better than its GPS fix and the gate cannot tell the two apart; it drags the buoy's
    /// state metres away from the vehicle, the correct ranges after it are then gated
    /// (shorter than predicted), and through the buoy's drift
    /// (ḃ = v_s) the surface current follows it with a collapsing variance, until the fixes
    /// are gated too and both buoy states walk away (measured on the field scenario: seeds
    /// 350, 442, 829 and 884 of 1 000 diverged this way).
    fn buoy_state_suspect(&self, buoy: usize) -> bool {
        tight::buoy_index(buoy).is_some()
            && self.buoy_gated[buoy] >= self.buoy_reset_after
            && (0..self.config.buoys).any(|i| i != buoy && self.buoy_fused[i])
    }

    /// Re-initialises buoy `buoy`'s position states from the position it broadcast (`lag`
    /// seconds before the filter time) with the fix variance, its range bias and the surface
    /// current back to their prior variances, all decorrelated from the rest (their means are
    /// kept: the fixes and ranges that follow correct them).
    fn reset_buoy(&mut self, buoy: usize, broadcast: &Vector3<f64>, lag: f64) {
        let Filter::Tight(f) = &mut self.filter else {
            return;
        };
        let Some(bi) = tight::buoy_index(buoy) else {
            return;
        };
        let p0 = tight::initial_covariance(&self.config);
        for i in [bi + 2, tight::SURFACE, tight::SURFACE + 1] {
            f.decouple(i, p0[(i, i)]);
        }
        f.init_buoy(buoy, broadcast, lag, &self.config);
        self.buoy_gated[buoy] = 0;
    }

    /// Another buoy with an unused range within `pair_window` of `t`, the freshest.
    fn partner(&self, buoy: usize, t: f64) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (i, s) in self.ranges.iter().enumerate().take(self.config.buoys) {
            if i == buoy {
                continue;
            }
            if let Some(s) = s {
                let age = t - s.t;
                if !s.used && age <= self.config.pair_window && best.is_none_or(|(_, a)| age < a) {
                    best = Some((i, age));
                }
            }
        }
        best.map(|(i, _)| i)
    }

    /// Controlled re-initialisation of the horizontal position from the latest two ranges
    /// (default mode, after `reinit_after` consecutive gated ranges).
    fn reinitialise(&mut self, buoy: usize, t: f64) -> Option<Fused> {
        let partner = self.partner(buoy, t)?;
        let Filter::Tight(f) = &mut self.filter else {
            return None;
        };
        let (a, b) = (self.ranges[buoy]?, self.ranges[partner]?);
        let reference = Vector2::new(f.x[state::X], f.x[state::Y]);
        let scale = 1.0 + f.x[tight::RANGE_SCALE];
        let fix = match slant_range_fix(
            &a.buoy_position,
            a.range / scale,
            &b.buoy_position,
            b.range / scale,
            f.x[state::Z],
            &reference,
        ) {
            Ok(fix) => fix,
            Err(_) => {
                self.estimate.health.rejected_by_reason.geometry += 1;
                return None;
            }
        };
        let sigma2 = self.config.sigma_range.powi(2)
            + self.config.range_bias_sigma.powi(2)
            + self.config.sigma_buoy_position.powi(2);
        let var = (fix.hdop.min(100.0).powi(2) * sigma2).max(sigma2);
        f.reset_position(&fix.position, var);
        for i in [buoy, partner] {
            if let Some(s) = &mut self.ranges[i] {
                s.used = true;
            }
        }
        let h = &mut self.estimate.health;
        h.reinitialisations += 1;
        h.consecutive_range_rejections = 0;
        Some(Fused {
            channel: Channel::SlantRange,
            action: Action::Reinitialised,
            nis: None,
            dof: 0,
            fix: Some(FixReport {
                position: fix.position,
                branch: fix.branch,
                hdop: fix.hdop,
            }),
        })
    }

    /// Copies the filter state into the [`Estimate`] and updates the health flags.
    fn refresh(&mut self) {
        self.estimate.t = self.t;
        self.refresh_copy();
        self.refresh_verdict();
        self.refresh_stale_ranges();
    }

    /// [`Navigator::refresh`] but for the verdict, which `push_all` has judged already
    /// (judging it again would move the NIS windows once more than `push` does, and a second
    /// move at the same time need not be a no-op: `NisWindow::roll_bins` adds the bins'
    /// widths with rounding).
    #[inline(never)]
    fn refresh_estimate(&mut self) {
        self.estimate.t = self.t;
        self.refresh_copy();
        self.refresh_stale_ranges();
    }

    /// [`Navigator::refresh`]'s copies of the filter's state into the estimate.
    #[inline(always)]
    fn refresh_copy(&mut self) {
        let e = &mut self.estimate;
        match &self.filter {
            // x̂ and P are the estimate's own (`paper` module docs); `biases` keeps the
            // default it started with
            Filter::Paper(_) => {}
            Filter::Tight(f) => {
                e.state.copy_from(&f.x.fixed_rows::<12>(0));
                // the navigation block is kept whole by the updates (`update_upper`)
                copy_nav_block(&f.p, e.covariance.write());
                let mut buoys = [None; tight::BUOY_STATES];
                let mut range_bias = [0.0; tight::BUOY_STATES];
                for (i, (b, r)) in buoys.iter_mut().zip(&mut range_bias).enumerate() {
                    let bi = tight::BUOY + 3 * i;
                    if f.buoy_ready[i] {
                        *b = Some(Vector2::new(f.x[bi], f.x[bi + 1]));
                    }
                    *r = f.x[bi + 2];
                }
                e.biases = Biases {
                    imu_velocity: f.x.fixed_rows::<3>(tight::IMU_BIAS).into_owned(),
                    attitude: f.x.fixed_rows::<3>(tight::ATT_BIAS).into_owned(),
                    angular_rate: f.x.fixed_rows::<3>(tight::GYRO_BIAS).into_owned(),
                    range_scale: f.x[tight::RANGE_SCALE],
                    current: tight::current(&f.x),
                    surface_current: tight::surface_current(&f.x),
                    buoys,
                    range_bias,
                };
            }
        }
    }

    /// [`Navigator::refresh`]'s windowed NIS and divergence verdict (what the recovery after
    /// a push reads).
    #[inline(always)]
    fn refresh_verdict(&mut self) {
        let e = &mut self.estimate;
        let (mean, dof) = self.nis_window.mean(self.t, self.config.health_window);
        e.health.windowed_nis = mean;
        let (aiding, aiding_dof) = self.aiding_window.mean(self.t, self.config.health_window);
        e.health.windowed_range_nis = aiding;
        let verdict = if dof >= MIN_DOF && mean > self.config.divergence_nis {
            Some(Divergence::Nis {
                mean,
                limit: self.config.divergence_nis,
            })
        } else if aiding_dof >= MIN_DOF && aiding > self.config.divergence_nis {
            Some(Divergence::RangeNis {
                mean: aiding,
                limit: self.config.divergence_nis,
            })
        } else if e.health.consecutive_range_rejections >= self.config.reinit_after {
            Some(Divergence::GatedRanges {
                count: e.health.consecutive_range_rejections,
            })
        } else {
            current_verdict(&self.filter, self.process.vehicle().params.top_speed)
        };
        e.health.diverging = verdict.is_some();
        e.health.divergence = verdict;
    }

    /// [`Navigator::refresh`]'s time since each buoy's last range and the `ok` flag.
    #[inline(always)]
    fn refresh_stale_ranges(&mut self) {
        let e = &mut self.estimate;
        let mut ok =
            !e.health.diverging && e.health.consecutive_range_rejections < self.config.reinit_after;
        // the configured buoys only: a range from any other is refused (`validate`), so its
        // `last_range_t` and `since_range` stay `None` from the start (and `buoys` is fixed
        // when the navigator starts, `reconfigure`); over all `MAX_BUOYS` this loop was a
        // tenth of `refresh`, which runs after every push (callgrind)
        let buoys = self.config.buoys.min(MAX_BUOYS);
        for (since, last) in e.health.since_range[..buoys]
            .iter_mut()
            .zip(&self.last_range_t[..buoys])
        {
            *since = last.map(|t| self.t - t);
            ok &= since.unwrap_or(self.t - self.t0) <= self.config.stale_range;
        }
        e.health.ok = ok;
    }
}

/// Holds the smoother's recording; a clone of the navigator starts without one (the stepper
/// clones its navigator every step to predict ahead: a recording must not be copied).
#[derive(Debug, Default)]
struct RecorderSlot(Option<Recorder>);

impl Clone for RecorderSlot {
    fn clone(&self) -> Self {
        RecorderSlot(None)
    }
}

/// The current verdict: the estimated water current at the vehicle above the vehicle's top
/// speed by more than 2σ of the estimate along its direction (default mode).
fn current_verdict(filter: &Filter, top_speed: f64) -> Option<Divergence> {
    let Filter::Tight(f) = filter else {
        return None;
    };
    let c = Vector2::new(f.x[tight::CURRENT], f.x[tight::CURRENT + 1]);
    let speed = c.norm();
    if !(speed > top_speed) {
        return None;
    }
    let u = c / speed;
    // the upper triangle (the lower one may be stale after an update)
    let (i, j) = (tight::CURRENT, tight::CURRENT + 1);
    let pc = nalgebra::Matrix2::new(f.p[(i, i)], f.p[(i, j)], f.p[(i, j)], f.p[(j, j)]);
    let sigma = (u.dot(&(pc * u))).max(0.0).sqrt();
    (speed - 2.0 * sigma > top_speed).then_some(Divergence::CurrentAboveTopSpeed {
        current: speed,
        top_speed,
    })
}

/// Feeds an update's NIS to the divergence monitor.
fn monitor(w: &mut NisWindow, window: f64, t: f64, r: &Option<UpdateResult>) {
    match *r {
        Some(UpdateResult::Applied { nis, dof }) => w.add(t, nis, dof, false, window),
        Some(UpdateResult::Gated { nis, threshold }) => {
            // the gate's degrees of freedom from its threshold are not known here: one per
            // component is the conservative reading (the cap is per degree of freedom)
            let _ = threshold;
            w.add(t, nis, 1, true, window)
        }
        _ => {}
    }
}

/// Feeds a range's or buoy fix's NIS (`dof` components) to the aiding window.
fn monitor_aiding(w: &mut NisWindow, window: f64, t: f64, r: &Option<UpdateResult>, dof: usize) {
    match *r {
        Some(UpdateResult::Applied { nis, dof }) => w.add(t, nis, dof, false, window),
        Some(UpdateResult::Gated { nis, .. }) => w.add(t, nis, dof, true, window),
        _ => {}
    }
}

/// The position part of a 12-state.
fn position(x: &State12) -> Vector3<f64> {
    Vector3::new(x[state::X], x[state::Y], x[state::Z])
}

#[cfg(test)]
mod reconfigure_tests {
    use super::*;
    use crate::nav::ProcessKind;

    fn depth(t: f64, z: f64) -> Measurement {
        Measurement {
            t,
            kind: MeasurementKind::Depth(z),
        }
    }

    /// The variance caps the navigator keeps are `tight::bias_caps` of its configuration:
    /// built at the first step, rebuilt after a reconfiguration and after a restore (not
    /// serialized), and the restored navigator continues bit-identically.
    #[test]
    fn the_kept_variance_caps_follow_the_configuration() {
        let cfg = NavConfig::default();
        let mut nav = Navigator::new(&cfg, &State12::zeros(), 0.0);
        assert_eq!(nav.caps, None);
        nav.push(&depth(0.02, 0.0)).unwrap();
        assert_eq!(nav.caps, Some(tight::bias_caps(&cfg)));
        let wider = NavConfig {
            imu_bias_sigma: 4.0 * cfg.imu_bias_sigma,
            range_bias_sigma: 3.0 * cfg.range_bias_sigma,
            ..cfg.clone()
        };
        assert_ne!(tight::bias_caps(&wider), tight::bias_caps(&cfg));
        nav.reconfigure(&wider).unwrap();
        nav.push(&depth(0.04, 0.0)).unwrap();
        assert_eq!(nav.caps, Some(tight::bias_caps(&wider)));
        let mut restored: Navigator =
            postcard::from_bytes(&postcard::to_allocvec(&nav).unwrap()).unwrap();
        assert_eq!(restored.caps, None);
        for k in 3..60 {
            let (a, b) = (
                nav.push(&depth(0.02 * k as f64, 0.1)),
                restored.push(&depth(0.02 * k as f64, 0.1)),
            );
            assert_eq!(a, b);
        }
        assert_eq!(restored.caps, Some(tight::bias_caps(&wider)));
        assert_eq!(nav.estimate(), restored.estimate());
    }

    #[test]
    fn reconfigure_changes_the_gate_and_refuses_fixed_or_invalid_keys() {
        let cfg = NavConfig {
            process: ProcessKind::ConstantVelocity,
            ..NavConfig::default()
        };
        let mut nav = Navigator::new(&cfg, &State12::zeros(), 0.0);
        // 40 m away from a state with σ ≈ 0.22 m: outside the 5-sigma gate.
        assert!(matches!(
            nav.push(&depth(0.1, 40.0)),
            Err(Rejection::Gated { .. })
        ));
        let before = nav.clone();
        for (bad, key) in [
            (
                NavConfig {
                    gate_sigma: -1.0,
                    ..cfg.clone()
                },
                "gate_sigma",
            ),
            (
                NavConfig {
                    mode: FilterMode::Paper,
                    ..cfg.clone()
                },
                "mode",
            ),
            (
                NavConfig {
                    buoys: 3,
                    ..cfg.clone()
                },
                "buoys",
            ),
        ] {
            assert_eq!(nav.reconfigure(&bad).unwrap_err().key, key);
            assert_eq!(nav.config(), before.config());
        }
        let wide = NavConfig {
            gate_sigma: 1000.0,
            sigma_depth: 0.5,
            ..cfg.clone()
        };
        nav.reconfigure(&wide).unwrap();
        assert_eq!(nav.config().sigma_depth, 0.5);
        assert_eq!(nav.estimate().state, before.estimate().state);
        assert!(nav.push(&depth(0.2, 40.0)).is_ok());
        assert!(nav.estimate().state[crate::state::Z] > 1.0);
    }
}

#[cfg(test)]
mod switch_states_tests {
    use super::*;
    use crate::nav::tight;
    use crate::scenario::Scenario;

    fn at(t: f64, kind: MeasurementKind) -> Measurement {
        Measurement { t, kind }
    }

    /// A 50 Hz surge at steady thrust over the 0.02 s ticks `ticks`: thruster codes, IMU
    /// velocity, attitude, rates and depth each tick.
    fn drive(nav: &mut Navigator, ticks: std::ops::RangeInclusive<u32>) {
        for k in ticks {
            let t = f64::from(k) * 0.02;
            for kind in [
                MeasurementKind::ThrusterCodes([60.0, 60.0, 60.0, 60.0, 0.0, 0.0]),
                MeasurementKind::ImuVelocity(Vector3::new(1.0, 0.001, 0.0)),
                MeasurementKind::Attitude(Vector3::new(0.0, 0.01, 0.5)),
                MeasurementKind::AngularRate(Vector3::zeros()),
                MeasurementKind::Depth(0.1),
            ] {
                let _ = nav.push(&at(t, kind));
            }
        }
    }

    /// The field tuning (the vertical current and the mismatch factors on) run for 2 s, then
    /// reconfigured with both off: those states are decoupled at zero, and the filter's next
    /// update over the live states only is the full update bit for bit.
    #[test]
    fn a_state_switched_off_is_decoupled_and_the_live_update_stays_exact() {
        let cfg = NavConfig::tuned_for(&Scenario::field());
        assert_eq!(tight::live(&cfg), tight::N);
        let mut nav = Navigator::new(&cfg, &State12::zeros(), 0.0);
        drive(&mut nav, 1..=100);
        let f = nav.augmented().unwrap();
        let coupled = |f: &tight::TightFilter, i: usize| {
            (0..tight::N).any(|j| j != i && tight::TightFilter::covariance(f)[(i, j)] != 0.0)
        };
        assert!(coupled(f, tight::VERTICAL_CURRENT) && coupled(f, tight::MISMATCH));
        let off = NavConfig {
            vertical_current_sigma: 0.0,
            mismatch_sigma: [0.0; 4],
            ..cfg.clone()
        };
        nav.reconfigure(&off).unwrap();
        assert_eq!(tight::live(&off), tight::VERTICAL_CURRENT);
        let f = nav.augmented().unwrap().clone();
        let p0 = tight::initial_covariance(&off);
        for i in tight::VERTICAL_CURRENT..tight::N {
            assert!(!coupled(&f, i), "state {i}");
            assert_eq!(f.x[i], 0.0);
            assert_eq!(f.p[(i, i)], p0[(i, i)]);
        }
        // the next update: the live one (through `fuse`) against the full one
        let kind = MeasurementKind::Depth(0.3);
        let mut live = f.clone();
        let r = live.fuse(
            &kind,
            &off,
            &[0.0, 25.0, 25.0, 25.0],
            &tight::Context::default(),
        );
        let b = tight::batch(&f.x, &kind, &off, 0.0).unwrap();
        let mut full = f.clone();
        let r2 = crate::nav::update::update_upper(&mut full.x, full.p.write(), &b, 25.0);
        crate::nav::process::condition(&mut full.x, full.p.write(), &tight::bias_caps(&off));
        assert_eq!(r, Some(r2));
        assert!(matches!(r2, UpdateResult::Applied { .. }));
        // bit for bit (not `==`: the unset buoy fixes are NaN)
        let bits = |f: &tight::TightFilter| {
            let v: Vec<u64> = f.x.iter().chain(f.p.iter()).map(|v| v.to_bits()).collect();
            v
        };
        assert_eq!(bits(&live), bits(&full));
    }

    /// The field tuning with the mismatch factors off, then switched on: each factor starts at
    /// its prior (zero, uncorrelated, variance σ²), not at the floor, and the next updates
    /// move it (it is a random constant: from the floor it never would).
    #[test]
    fn a_state_switched_on_starts_from_its_prior_variance() {
        let on = NavConfig::tuned_for(&Scenario::field());
        let off = NavConfig {
            mismatch_sigma: [0.0; 4],
            ..on.clone()
        };
        let mut nav = Navigator::new(&off, &State12::zeros(), 0.0);
        let _ = nav.push(&at(0.02, MeasurementKind::Depth(0.1)));
        nav.reconfigure(&on).unwrap();
        let f = nav.augmented().unwrap();
        for k in 0..4 {
            let i = tight::MISMATCH + k;
            assert!(on.mismatch_sigma[k] > 0.0);
            assert_eq!(f.p[(i, i)], on.mismatch_sigma[k].powi(2), "factor {k}");
            assert_eq!(f.x[i], 0.0);
        }
        drive(&mut nav, 2..=200);
        let f = nav.augmented().unwrap();
        let i = tight::MISMATCH;
        assert!(
            f.x[i] != 0.0 && f.x[i].is_finite(),
            "thrust factor {}",
            f.x[i]
        );
        assert!(f.p[(i, i)] < on.mismatch_sigma[0].powi(2));
    }
}

#[cfg(test)]
mod divergence_tests {
    use super::*;
    use crate::metrics::pcrlb;
    use crate::mission::{initial_guess, DivergenceRule, EVAL_STEP};
    use crate::scenario::Scenario;
    use crate::sim::Simulation;

    /// Field seed `seed` with the buoy-state reset after `reset_after` gated ranges: the first
    /// divergence verdict (time, why), the first break of the Monte Carlo's divergence rule
    /// (t, error, limit) and the divergence resets.
    fn field_run(seed: u64, reset_after: u32) -> (Option<(f64, Divergence)>, Option<f64>, u64) {
        let s = Scenario::field();
        let cfg = NavConfig::tuned_for(&s);
        let x0 = initial_guess(&s.initial_state(), cfg.init_variance, seed);
        let mut sim = Simulation::new(&s, seed);
        let mut nav = crate::stepper::navigator(&s, &cfg, &x0, sim.time());
        nav.buoy_reset_after = reset_after;
        let bound = pcrlb::along_truth(&s, seed, cfg.init_variance, EVAL_STEP);
        let (mut out, mut times, mut errors) = (Vec::new(), Vec::new(), Vec::new());
        let mut first = None;
        let mut k = 0u64;
        while !sim.finished() {
            k += 1;
            let t = k as f64 * EVAL_STEP;
            out.clear();
            sim.advance(t, &mut out);
            for m in &out {
                let _ = nav.push(m);
                if let (None, Some(d)) = (first, nav.estimate().health.divergence) {
                    first = Some((nav.time(), d));
                }
            }
            let mut ahead = nav.clone();
            let _ = ahead.predict_to(t);
            let (e, x) = (&ahead.estimate().state, &sim.truth().vehicle);
            times.push(t);
            errors.push((e[0] - x[0]).hypot(e[1] - x[1]));
        }
        let violation = DivergenceRule::default()
            .first_violation(&times, &errors, Some(&bound), 20.0)
            .map(|(t, _, _)| t);
        (first, violation, nav.estimate().health.divergence_resets)
    }

    /// The updates that skip the caps' check while P is known to meet them
    /// ([`tight::Covariance::caps_met`], [`TightFilter::fuse_tracked`]) give the bits of those
    /// that always check: a field mission (ranges, buoy fixes, the field tuning) and the same
    /// pushes into a twin whose P forgets its verdict before every push, x̂ and P compared
    /// after every push; the skip taken for most of the pushes, and P within its caps whenever
    /// it is taken.
    #[test]
    fn the_updates_that_skip_the_caps_check_are_the_checked_ones_bit_for_bit() {
        let s = Scenario::field();
        let cfg = NavConfig::tuned_for(&s);
        let seed = 3;
        let x0 = initial_guess(&s.initial_state(), cfg.init_variance, seed);
        let mut sim = Simulation::new(&s, seed);
        let mut nav = crate::stepper::navigator(&s, &cfg, &x0, sim.time());
        let mut twin = nav.clone();
        let caps = tight::bias_caps(&cfg);
        let bits = |n: &Navigator| {
            let Filter::Tight(f) = &n.filter else {
                panic!("the field tuning is the default mode")
            };
            let v: Vec<u64> = f.x.iter().chain(f.p.iter()).map(|v| v.to_bits()).collect();
            v
        };
        let (mut pushes, mut skipped, mut ranges) = (0u32, 0u32, 0u32);
        let mut out = Vec::new();
        let mut k = 0u64;
        while sim.time() < 60.0 {
            k += 1;
            out.clear();
            sim.advance(k as f64 * EVAL_STEP, &mut out);
            for m in &out {
                let Filter::Tight(f) = &nav.filter else {
                    panic!("the field tuning is the default mode")
                };
                if f.p.caps_met() {
                    skipped += 1;
                    let mut p = *f.p;
                    assert!(crate::nav::process::condition(
                        &mut f.x.clone(),
                        &mut p,
                        &caps
                    ));
                }
                ranges += u32::from(matches!(m.kind, MeasurementKind::SlantRange { .. }));
                let Filter::Tight(t) = &mut twin.filter else {
                    panic!("the field tuning is the default mode")
                };
                t.p.forget();
                assert_eq!(nav.push(m), twin.push(m), "t {}", m.t);
                assert!(bits(&nav) == bits(&twin), "t {}", m.t);
                pushes += 1;
            }
        }
        assert!(ranges > 20, "{ranges} ranges");
        assert!(skipped > pushes / 2, "{skipped} of {pushes}");
    }

    /// [`Navigator::push_all`] is [`Navigator::push`] on each measurement in turn, bit for
    /// bit: the outcomes, the serialized navigator and the estimate after every batch. Field
    /// seed 829 without the buoy-state reset (its range NIS verdict's recovery inside a batch,
    /// the buoy states restarted from their broadcast positions) and paper mode on the paper scenario, in batches of
    /// 0.1 s and 1 s (several instants each), with a non-finite, an out-of-order and an
    /// unknown buoy's measurement among them.
    #[test]
    fn a_batch_is_its_pushes_one_at_a_time_bit_for_bit() {
        for (s, seed, chunk) in [
            (Scenario::field(), 829, 0.1),
            (Scenario::field(), 829, 1.0),
            (Scenario::paper(), 5, 0.1),
            (Scenario::paper(), 5, 1.0),
        ] {
            let cfg = NavConfig::tuned_for(&s);
            let x0 = initial_guess(&s.initial_state(), cfg.init_variance, seed);
            let mut sim = Simulation::new(&s, seed);
            let mut nav = crate::stepper::navigator(&s, &cfg, &x0, sim.time());
            nav.buoy_reset_after = u32::MAX;
            let mut twin = nav.clone();
            let mut out = Vec::new();
            let (mut k, mut pushes) = (0u64, 0usize);
            while sim.time() < 40.0 {
                k += 1;
                out.clear();
                sim.advance(k as f64 * chunk, &mut out);
                if k % 7 == 0 {
                    let m = out[out.len() - 1];
                    out.push(Measurement {
                        t: m.t,
                        kind: MeasurementKind::Depth(f64::NAN),
                    });
                    out.push(Measurement {
                        t: m.t - 1.0,
                        kind: MeasurementKind::Depth(1.0),
                    });
                    out.push(Measurement {
                        t: m.t,
                        kind: MeasurementKind::BuoyFix {
                            buoy: MAX_BUOYS,
                            position: Vector3::zeros(),
                        },
                    });
                }
                let mut got = Vec::new();
                nav.push_all(&out, |m, r| got.push((*m, r.clone())));
                let want: Vec<_> = out.iter().map(|m| (*m, twin.push(m))).collect();
                // (the measurement by its Debug form: one of them is NaN)
                let got: Vec<_> = got.iter().map(|(m, r)| (format!("{m:?}"), r)).collect();
                let want: Vec<_> = want.iter().map(|(m, r)| (format!("{m:?}"), r)).collect();
                assert_eq!(got, want, "seed {seed} at {} s", sim.time());
                assert_eq!(nav.estimate(), twin.estimate(), "at {} s", sim.time());
                assert_eq!(
                    postcard::to_allocvec(&nav).unwrap(),
                    postcard::to_allocvec(&twin).unwrap(),
                    "at {} s",
                    sim.time()
                );
                pushes += out.len();
            }
            let h = &nav.estimate().health;
            assert!(pushes > 1000, "{pushes} pushes");
            let r = &h.rejected_by_reason;
            assert!(
                r.non_finite > 4 && r.out_of_order > 4 && r.unknown_buoy > 4,
                "{r:?}"
            );
            if s.name == Scenario::field().name {
                assert!(
                    h.divergence_resets >= 1,
                    "seed {seed}: no recovery exercised"
                );
            }
        }
    }

    /// Without the buoy-state reset, the two field seeds that diverged earliest and latest
    /// (829 at 21 s, 350 at 75 s on the old code) are caught by the ranges' and fixes' windowed
    /// NIS a few seconds after the outlier, and the recovery (buoy states from their broadcast
    /// positions, navigation covariance to its prior) keeps them inside their bound.
    #[test]
    fn the_range_nis_verdict_catches_a_lost_buoy_state_and_recovers() {
        for seed in [829, 350] {
            let (first, violation, resets) = field_run(seed, u32::MAX);
            let (t, why) = first.unwrap_or_else(|| panic!("seed {seed}: never flagged"));
            eprintln!("seed {seed}: {why} at {t:.2} s, divergence resets {resets}");
            assert!(
                matches!(why, Divergence::RangeNis { .. }),
                "seed {seed}: {why}"
            );
            // measured: both at 4.07 s, the second range after the outlier
            assert!(t <= 10.0, "seed {seed}: flagged at {t} s");
            assert!(resets >= 1, "seed {seed}");
            assert_eq!(violation, None, "seed {seed}: divergent");
        }
    }
}

#[cfg(test)]
mod paper_state_tests {
    use super::*;

    /// 50 Hz ticks `ticks` of paper mode's sensors: codes, IMU velocity, attitude, rates and
    /// depth each tick, the DVL every second one (its MRC partner; on the other ticks the
    /// IMU velocity is held until time moves on).
    fn drive(nav: &mut Navigator, ticks: std::ops::RangeInclusive<u32>) -> Vec<Option<f64>> {
        let mut nis = Vec::new();
        for k in ticks {
            let t = f64::from(k) * 0.02;
            let s = (0.3 * t).sin();
            let mut kinds = vec![
                MeasurementKind::ThrusterCodes([60.0, 60.0, 60.0, 60.0, 0.0, 0.0]),
                MeasurementKind::ImuVelocity(Vector3::new(1.0 + 0.1 * s, 0.01 * s, 0.0)),
                MeasurementKind::Attitude(Vector3::new(0.01 * s, 0.02, 0.5 + 0.1 * s)),
                MeasurementKind::AngularRate(Vector3::new(0.0, 0.0, 0.03 * s)),
                MeasurementKind::Depth(15.0 + s),
            ];
            if k % 2 == 0 {
                kinds.push(MeasurementKind::Dvl {
                    u: 1.0 + 0.05 * s,
                    v: 0.0,
                    w: Some(0.0),
                });
            }
            for kind in kinds {
                nis.push(nav.push(&Measurement { t, kind }).ok().and_then(|f| f.nis));
            }
        }
        nis
    }

    fn paper() -> Navigator {
        let cfg = NavConfig {
            mode: FilterMode::Paper,
            ..NavConfig::default()
        };
        let mut x0 = State12::zeros();
        x0[state::Z] = 15.0;
        x0[state::PSI] = 0.5;
        x0[state::U] = 1.0;
        Navigator::new(&cfg, &x0, 0.0)
    }

    /// Paper mode keeps x̂ and P in the estimate alone (`paper` module docs): it starts at
    /// x̂0 and P0 = `paper_p0`·I, and a serialized navigator (an odd tick: an IMU velocity
    /// held for its partner) continues bit-identically from what it restores.
    #[test]
    fn the_paper_estimate_is_the_filter_and_round_trips() {
        let nav = paper();
        let e = nav.estimate();
        assert_eq!(
            e.covariance,
            crate::state::Cov12::identity() * nav.config().paper_p0
        );
        assert_eq!((e.state[state::Z], e.state[state::U]), (15.0, 1.0));
        let mut a = nav;
        let fused = drive(&mut a, 1..=101);
        assert!(fused.iter().filter(|n| n.is_some()).count() > 300);
        assert!(matches!(&a.filter, Filter::Paper(f) if f.pending.is_some()));
        let mut b: Navigator = postcard::from_bytes(&postcard::to_allocvec(&a).unwrap()).unwrap();
        assert_eq!(drive(&mut a, 102..=300), drive(&mut b, 102..=300));
        let (ea, eb) = (a.estimate(), b.estimate());
        assert_eq!(ea, eb);
        assert!(ea.covariance != crate::state::Cov12::identity() * a.config().paper_p0);
        assert!(
            (ea.state[state::Z] - 15.0).abs() < 1.5,
            "{}",
            ea.state[state::Z]
        );
    }
}
