//! Mission simulation: truth (vehicle + buoys) integrated with RK4 and the sensors sampled by
//! zero-order holds, emitted as a time-ordered [`Measurement`] stream.
//!
//! CONTRACT: [`Simulation`] (Clone + Serialize + Deserialize, so an FMU can snapshot it and
//! restore it bit-identically, RNG included), [`Truth`], and the methods below.
//!
//! Timing. The truth lives on the grid t_n = n·h (h = `scenario.step`, n an integer — never
//! a float sum). On arriving at t_n the controller, when one of its updates k/control_rate
//! falls due, computes the codes applied from t_n on (held otherwise); then every sensor
//! sample k with t_k = k/rate in [t_n, t_{n+1}) is taken from the state at t_n (a zero-order
//! hold of the truth on its own grid); then RK4 steps, with the codes and thrust noise of t_n
//! held over the step and the current at the vehicle (its slow variation and the gust) held
//! on the half steps (see [`crate::disturbance`]).
//! Because every decision depends only on n and k, splitting a run into different
//! `advance` calls, or snapshotting and restoring in between, gives the same numbers.
//! Times are compared with a 1 ns tolerance so an FMU's 0.009999999999999998 reaches 0.01.
//!
//! The step. The shipped scenarios take h = 0.02 s, the control period: the codes change
//! only there, every sensor samples on that grid, and the gust's half-step grid is the 0.01 s
//! truth step of earlier versions (the same draws). Against the same held inputs integrated
//! with 16 sub-steps the position moves by ≤ 1.1·10⁻⁶ m over 300 s in these scenarios
//! (`truth_step_converges`). The survey takes 0.01 s: its current at the vehicle has an east
//! component (its random variation), the lateral drag's kink at zero relative velocity makes
//! the 0.02 s RK4 2.1·10⁻⁵ m off its sub-steps, 0.01 s 5.5·10⁻⁶ m. Closed loop against the 0.01 s RK4 the truth moved by
//! 2.8·10⁻¹⁰ m (paper), 2.6·10⁻⁶ m (paper-disturbed, field) and 6.8·10⁻⁶ m (survey) over
//! 300 s, for a quarter fewer instructions per simulated second (callgrind, the 300 s paper
//! mission: 139.5 M → 104.0 M).

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

pub(crate) mod current_variation;
pub(crate) mod truth_noise;

pub use current_variation::{CurrentVariationState, Currents, CURRENT_VARIATION_STREAM};
pub use truth_noise::{truth_params, TruthNoise};

use crate::buoy::Buoy;
use crate::controller::WaypointController;
use crate::measurement::Measurement;
use crate::scenario::Scenario;
use crate::sensors::{self, SensorSuite, World};
use crate::state::State12;
use crate::vehicle::kinematics::EulerTrig;
use crate::vehicle::Vehicle;

/// Tolerance on time comparisons, s: a sample or grid point within it of a step end belongs
/// to that step.
pub const TIME_TOL: f64 = 1e-9;

/// The true state of the world at the simulation's current time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Time of this state, s (on the internal grid n·step).
    pub t: f64,
    /// Vehicle state [η; ν].
    pub vehicle: State12,
    /// True buoy positions, NED m.
    pub buoys: Vec<Vector3<f64>>,
    /// Thruster codes applied from `t` to the next internal step.
    pub codes: [f64; 6],
    /// Surface current driving the buoys now, NED m/s.
    pub current: Vector3<f64>,
    /// Current acting on the vehicle now, NED m/s: `[current] at_vehicle` with its slow
    /// variation (sinusoid or Gauss–Markov), plus the gust.
    pub current_at_vehicle: Vector3<f64>,
    /// The `[disturbance.gust]` part of `current_at_vehicle`, NED m/s (zero without gusts).
    pub gust: Vector3<f64>,
}

/// A running mission: truth, sensors, controller, RNG.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Simulation {
    scenario: Scenario,
    vehicle: Vehicle,
    controller: WaypointController,
    target: Vector3<f64>,
    codes_override: Option<[f64; 6]>,
    /// Index k of the next controller update, at t = k/control_rate: an f64, exact to 2⁵³
    /// (k + 1 is exact, the same value as the integer's `k as f64`), so the step's test does
    /// not convert it (five instructions on baseline x86-64, twice a step).
    control_next: f64,
    /// τ = T(codes) for `tau_codes`, recomputed only when the codes change.
    tau: Vector6<f64>,
    tau_codes: [f64; 6],
    /// Internal steps per buoy random-walk increment (0.1 s).
    walk_every: u64,
    /// `walk_every as f64`, converted once.
    walk_every_f64: f64,
    surface_current: Vector3<f64>,
    vehicle_current: Vector3<f64>,
    /// Index of the internal step the truth is at.
    n: u64,
    /// `n as f64`, counted alongside (exact to 2⁵³): the step's times without converting
    /// `n` (five instructions on baseline x86-64, twice a step).
    n_f64: f64,
    /// The latest `until` reached, s.
    now: f64,
    truth: Truth,
    buoys: Vec<Buoy>,
    sensors: SensorSuite,
    suppressed: u64,
    diverged: bool,
    /// Gusts and thrust noise (`[disturbance]`).
    noise: TruthNoise,
    /// The currents' slow variation (`[current] variation`).
    variation: CurrentVariationState,
    /// The truth at t_{n+1} once computed (time-of-flight ranges need it before the step).
    lookahead: Option<State12>,
    /// The trig of `truth.vehicle` when the controller computed it (not serialized: a
    /// restored run recomputes the same values).
    #[serde(skip)]
    trig: Option<StateTrig>,
    /// The surface current of the two half steps of step n as `held_inputs` computed them
    /// (for the buoys' drift in `commit`, the same values; not serialized, and cleared when
    /// the surface current is set: then recomputed).
    #[serde(skip)]
    surface_halves: Option<[Vector3<f64>; 2]>,
    /// The mission's waypoints, flown through before `target`.
    waypoints: Vec<Vector3<f64>>,
    /// Index of the waypoint being flown to (= waypoints.len(): the target).
    leg: usize,
}

/// The controller's codes along the mission: through each waypoint in turn (the next one once
/// within `waypoint_radius` horizontally), then to the target, which it approaches and holds.
#[inline(always)]
fn steer(
    controller: &mut WaypointController,
    x: &State12,
    trig: &EulerTrig,
    waypoints: &[Vector3<f64>],
    leg: &mut usize,
    target: &Vector3<f64>,
    dt: f64,
) -> [f64; 6] {
    let radius = controller.config.waypoint_radius;
    while let Some(w) = waypoints.get(*leg) {
        if (w.x - x[0]).hypot(w.y - x[1]) < radius {
            *leg += 1;
        } else {
            return controller.steer(x, trig, w, dt, true);
        }
    }
    controller.steer(x, trig, target, dt, false)
}

/// Sines and cosines of the Euler angles of `x`, computed once per state for the controller
/// and the first RK4 stage (the truth's RK4 takes 4 × 3 sine–cosine pairs a step; these are
/// the same numbers whoever computes them).
#[derive(Debug, Clone, Copy)]
struct StateTrig {
    /// The angles φ, θ, ψ (bits) the values belong to.
    angles: [u64; 3],
    trig: EulerTrig,
}

impl StateTrig {
    fn new(x: &State12) -> Self {
        Self {
            angles: [x[3].to_bits(), x[4].to_bits(), x[5].to_bits()],
            trig: EulerTrig::new(x[3], x[4], x[5]),
        }
    }

    /// The values, if they are x's.
    fn of(&self, x: &State12) -> Option<&EulerTrig> {
        (self.angles == [x[3].to_bits(), x[4].to_bits(), x[5].to_bits()]).then_some(&self.trig)
    }
}

/// Codes clamped to the eq. (9) range [-128, 128]; a non-finite code becomes 0 (thruster off).
/// Finite as [`crate::state::is_finite`]: `is_finite` for every value, a float subtraction and
/// compare in place of its integer bit tests.
fn sanitize(codes: [f64; 6]) -> [f64; 6] {
    codes.map(|c| {
        if crate::state::is_finite(c) {
            c.clamp(-128.0, 128.0)
        } else {
            0.0
        }
    })
}

impl Simulation {
    /// Starts the scenario at t = 0 with the given seed. The scenario is assumed validated
    /// (every constructor of [`Scenario`] validates).
    ///
    /// An unvalidated scenario cannot hang or poison the run: a step that is not in
    /// (0, 1] s becomes the default step (0.02 s, the shipped scenarios'), a control rate that is not positive or above 1/step becomes
    /// 1/step, and a channel with a non-positive rate is silent.
    pub fn new(scenario: &Scenario, seed: u64) -> Self {
        let mut scenario = scenario.clone();
        if !(scenario.step.is_finite() && scenario.step > 0.0 && scenario.step <= 1.0) {
            scenario.step = crate::scenario::default_step();
        }
        let max_rate = 1.0 / scenario.step;
        if !(scenario.control_rate.is_finite()
            && scenario.control_rate > 0.0
            && scenario.control_rate <= max_rate * (1.0 + 1e-9))
        {
            scenario.control_rate = max_rate;
        }
        let scenario = &scenario;
        // The truth's vehicle carries the parameter mismatch (this seed's factors:
        // `Scenario::truth_mismatch`, the listed ones unless `draw = "per-seed"`); the
        // controller (onboard, like the filter) allocates for the scenario's nominal vehicle.
        let vehicle = Vehicle::new(truth_params(
            &scenario.vehicle,
            &scenario.truth_mismatch(seed),
        ));
        let mut controller =
            WaypointController::for_vehicle(scenario.controller.clone(), &scenario.vehicle);
        let target = scenario.target();
        let x0 = scenario.initial_state();
        let buoys: Vec<Buoy> = scenario
            .buoys
            .iter()
            .enumerate()
            .map(|(i, b)| Buoy::new(b, sensors::rng(seed, sensors::stream::BUOY_WALK + i as u64)))
            .collect();
        let positions: Vec<Vector3<f64>> = buoys.iter().map(|b| b.position).collect();
        let sensors = SensorSuite::new(&scenario.sensors, &scenario.buoys, &positions, seed);
        let waypoints: Vec<Vector3<f64>> = scenario
            .mission
            .waypoints
            .iter()
            .map(|w| Vector3::from(*w))
            .collect();
        let mut leg = 0;
        let trig = StateTrig::new(&x0);
        let codes = sanitize(steer(
            &mut controller,
            &x0,
            &trig.trig,
            &waypoints,
            &mut leg,
            &target,
            1.0 / scenario.control_rate,
        ));
        let mut noise = TruthNoise::new(&scenario.disturbance, scenario.step, seed);
        noise.draw_thrust(&vehicle.thrusters, &codes);
        let tau = if noise.thrust_on() {
            noise.tau(&vehicle.thrusters, &codes)
        } else {
            vehicle.thrust(&codes)
        };
        let surface_current = Vector3::from(scenario.current.surface);
        let vehicle_current = scenario.current.at_vehicle();
        let variation = CurrentVariationState::new(&scenario.current, scenario.step, seed);
        let now = variation.at_grid(&surface_current, &vehicle_current, 0.0);
        let gust = noise.gust();
        let walk_every = ((0.1 / scenario.step).round() as u64).max(1);
        Self {
            truth: Truth {
                t: 0.0,
                vehicle: x0,
                buoys: positions,
                codes,
                current: now.surface,
                current_at_vehicle: now.vehicle + gust,
                gust,
            },
            scenario: scenario.clone(),
            vehicle,
            controller,
            target,
            codes_override: None,
            control_next: 1.0,
            tau,
            tau_codes: codes,
            walk_every,
            walk_every_f64: walk_every as f64,
            surface_current,
            vehicle_current,
            n: 0,
            n_f64: 0.0,
            now: 0.0,
            buoys,
            sensors,
            suppressed: 0,
            diverged: false,
            noise,
            variation,
            lookahead: None,
            trig: Some(trig),
            surface_halves: None,
            waypoints,
            leg,
        }
    }

    /// Current simulation time, s: the latest `until` passed to [`advance`](Self::advance).
    /// The truth is at the internal grid point at or just before it ([`Truth::t`]).
    pub fn time(&self) -> f64 {
        self.now
    }

    /// The true state now.
    pub fn truth(&self) -> &Truth {
        &self.truth
    }

    /// The scenario's initial state x0 (what x̂0 of eq. 37 perturbs).
    pub fn initial_state(&self) -> State12 {
        self.scenario.initial_state()
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The sensors (their biases, the buoys' broadcast positions).
    pub fn sensors(&self) -> &SensorSuite {
        &self.sensors
    }

    /// Samples dropped because they were not finite (a diverged vehicle, an absurd σ in an
    /// unvalidated scenario); 0 in a healthy run.
    pub fn suppressed(&self) -> u64 {
        self.suppressed
    }

    /// True if the vehicle model ever produced a non-finite state (the truth was then held).
    pub fn diverged(&self) -> bool {
        self.diverged
    }

    /// Integrates to time `until` (s), pushing onto `out`, in time order, every measurement
    /// sampled in (now, until]. Never emits NaN. `until` ≤ now, NaN or infinite is a no-op.
    pub fn advance(&mut self, until: f64, out: &mut Vec<Measurement>) {
        if !until.is_finite() || until <= self.now {
            return;
        }
        crate::simd::with_avx(Advance {
            sim: self,
            until,
            out,
        });
    }

    /// The vehicle's position at `t` in [t_n, t_next]: linear between the truth at t_n and
    /// the (look-ahead) truth at t_next = t_{n+1}.
    fn position_at(&mut self, t: f64, t_next: f64) -> Vector3<f64> {
        let x0 = self.truth.vehicle;
        let x1 = self.next_state();
        let t0 = self.n_f64 * self.scenario.step;
        let p0 = Vector3::new(x0[0], x0[1], x0[2]);
        let p1 = Vector3::new(x1[0], x1[1], x1[2]);
        let w = if t_next > t0 {
            ((t - t0) / (t_next - t0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        p0 + (p1 - p0) * w
    }

    /// The earliest reception of a ping in flight on this step's segment [t_n, t_next).
    fn reception(&mut self, t_next: f64) -> Option<(usize, f64)> {
        let x0 = self.truth.vehicle;
        let x1 = self.next_state();
        let t0 = self.n_f64 * self.scenario.step;
        let p0 = Vector3::new(x0[0], x0[1], x0[2]);
        let p1 = Vector3::new(x1[0], x1[1], x1[2]);
        self.sensors
            .range()
            .next_reception((t0, &p0), (t_next, &p1))
    }

    /// The truth at t_{n+1}, computed once (the step and the time-of-flight ranges, which need
    /// the vehicle between grid points, share it). A non-finite step holds the state.
    fn next_state(&mut self) -> State12 {
        self.next_state_inline()
    }

    /// [`Simulation::next_state`] always inlined (into `step`, which runs every step; the
    /// time-of-flight ranges call it through `next_state`).
    #[inline(always)]
    fn next_state_inline(&mut self) -> State12 {
        if let Some(x) = self.lookahead {
            return x;
        }
        let x1 = self.integrate();
        let x1 = if crate::state::all_finite(x1.as_slice()) {
            x1
        } else {
            self.diverged = true;
            self.truth.vehicle
        };
        self.lookahead = Some(x1);
        x1
    }

    /// One RK4 step of the truth from t_n to t_{n+1}, buoys drifted, codes for the next
    /// interval computed. Always inlined (into both copies of `advance`, its one caller).
    #[inline(always)]
    fn step(&mut self) {
        let h = self.scenario.step;
        self.truth.vehicle = self.next_state_inline();
        self.lookahead = None;
        self.trig = None;
        self.commit(h);
    }

    /// RK4 from t_n with the codes and thrust noise of t_n, and the current at the vehicle of
    /// each half step (see [`Simulation::held_inputs`]); the fused step
    /// ([`Vehicle::rk4_step_truth`]).
    fn integrate(&mut self) -> State12 {
        let h = self.scenario.step;
        let cv = self.held_inputs();
        let x = &self.truth.vehicle;
        let t = match self.trig.as_ref().and_then(|t| t.of(x)) {
            Some(t) => *t,
            None => EulerTrig::new(x[3], x[4], x[5]),
        };
        self.vehicle
            .rk4_step_truth(x, &t, &self.tau, [&cv[0], &cv[1]], h)
    }

    /// The inputs held over the step from t_n (zero-order holds): τ (left in `self.tau`) of
    /// the codes and thrust noise of t_n, held over the whole step (they change at controller
    /// updates only, and the step is at most the control period); the current at the vehicle
    /// (NED, returned) on the half-step grid: its slow variation and the gust of t_n over
    /// [t_n, t_n + h/2), those of t_n + h/2 over [t_n + h/2, t_{n+1}) (see
    /// [`crate::disturbance`]).
    fn held_inputs(&mut self) -> [Vector3<f64>; 2] {
        if self.noise.thrust_on() {
            // thrust noise (held over the control period): τ = T·(F(codes) + e)
            self.tau = self.noise.tau(&self.vehicle.thrusters, &self.truth.codes);
        } else if self.tau_codes != self.truth.codes {
            self.tau = self.vehicle.thrust(&self.truth.codes);
            self.tau_codes = self.truth.codes;
        }
        let [h0, h1] = self.half_step_currents();
        self.surface_halves = Some([h0.surface, h1.surface]);
        let (mut c0, mut c1) = (h0.vehicle, h1.vehicle);
        if self.noise.gust_on() {
            // the gusts g[2n] and g[2n + 1] (see crate::disturbance)
            c0 += self.noise.gust();
            c1 += self.noise.gust_mid();
        }
        [c0, c1]
    }

    /// The currents with their slow variation at t_n and at t_n + h/2, the times (2n)·(h/2)
    /// and (2n + 1)·(h/2) of the half-step grid.
    fn half_step_currents(&self) -> [Currents; 2] {
        self.variation.half_steps(
            &self.surface_current,
            &self.vehicle_current,
            self.n,
            self.scenario.step,
        )
    }

    /// The currents with their slow variation at the truth's grid point now.
    #[inline]
    fn currents_now(&self) -> Currents {
        self.variation
            .at_grid(&self.surface_current, &self.vehicle_current, self.truth.t)
    }

    /// Everything after the vehicle step: buoys, time, currents, gust, controller.
    /// Always inlined (into `step`, its one caller).
    #[inline(always)]
    fn commit(&mut self, h: f64) {
        // the buoys drift with the surface current of each half step (the half-step grid of
        // the current's variation, as the vehicle's)
        let cs = match self.surface_halves.take() {
            Some(cs) => cs,
            None => self.half_step_currents().map(|c| c.surface),
        };
        self.n += 1;
        self.n_f64 += 1.0;
        let walk = self.n.is_multiple_of(self.walk_every);
        let walk_dt = self.walk_every_f64 * h;
        for (b, p) in self.buoys.iter_mut().zip(self.truth.buoys.iter_mut()) {
            b.drift(&cs[0], 0.5 * h);
            b.drift(&cs[1], 0.5 * h);
            if walk {
                b.walk(walk_dt);
            }
            *p = b.position;
        }
        let t = self.n_f64 * h;
        self.truth.t = t;
        self.noise.step_gust();
        self.variation.step();
        let now = self.currents_now();
        self.truth.gust = self.noise.gust();
        self.truth.current = now.surface;
        self.truth.current_at_vehicle = now.vehicle + self.truth.gust;
        // The controller runs at its own rate; its codes are held in between.
        let rate = self.scenario.control_rate;
        let mut due = false;
        while self.control_next / rate <= t + TIME_TOL {
            self.control_next += 1.0;
            due = true;
        }
        if let Some(c) = self.codes_override {
            self.truth.codes = c;
        } else if due {
            let trig = StateTrig::new(&self.truth.vehicle);
            self.truth.codes = sanitize(steer(
                &mut self.controller,
                &self.truth.vehicle,
                &trig.trig,
                &self.waypoints,
                &mut self.leg,
                &self.target,
                1.0 / rate,
            ));
            self.trig = Some(trig);
        }
        if due {
            // a new control period: new thrust errors around the codes now applied
            self.noise
                .draw_thrust(&self.vehicle.thrusters, &self.truth.codes);
        }
    }

    /// True once the scenario's duration has been simulated.
    pub fn finished(&self) -> bool {
        self.now >= self.scenario.duration - TIME_TOL
    }

    /// Replaces the controller's thruster codes (None: the waypoint controller flies again
    /// from the next internal step). Takes effect at once; codes are clamped to [-128, 128].
    pub fn set_thruster_override(&mut self, codes: Option<[f64; 6]>) {
        self.codes_override = codes.map(sanitize);
        if let Some(c) = self.codes_override {
            self.truth.codes = c;
            // the step from t_n is flown with the new codes (a range already received on it
            // kept the old look-ahead: at most ½·|Δa|·step² of position)
            self.lookahead = None;
        }
    }

    /// Moves the mission's target point (NED, m); the controller steers to it from the next
    /// internal step. Non-finite targets are ignored.
    /// Remaining mission waypoints are dropped.
    pub fn set_target(&mut self, target: Vector3<f64>) {
        if target.iter().all(|v| v.is_finite()) {
            self.target = target;
            self.leg = self.waypoints.len();
        }
    }

    /// Index of the mission waypoint being flown to; the number of waypoints once only the
    /// target is left.
    pub fn leg(&self) -> usize {
        self.leg
    }

    /// The target the controller steers to.
    pub fn target(&self) -> Vector3<f64> {
        self.target
    }

    /// Sets the surface current (NED, m/s) that drives the buoys (before the scenario's slow
    /// variation: its factor, or c̄ + |c̄|·ε with this current as c̄). Non-finite values are
    /// ignored.
    pub fn set_surface_current(&mut self, current: Vector3<f64>) {
        if current.iter().all(|v| v.is_finite()) {
            self.surface_current = current;
            self.surface_halves = None;
            self.truth.current = self.currents_now().surface;
        }
    }

    /// Sets the current acting on the vehicle (NED, m/s; before the slow variation, as
    /// [`Self::set_surface_current`]). Non-finite values are ignored.
    pub fn set_vehicle_current(&mut self, current: Vector3<f64>) {
        if current.iter().all(|v| v.is_finite()) {
            self.vehicle_current = current;
            self.lookahead = None;
            self.truth.current_at_vehicle = self.currents_now().vehicle + self.truth.gust;
        }
    }
}

/// The body of [`Simulation::advance`] (`until` finite and after `now`), compiled twice by
/// [`crate::simd::with_avx`] (the AVX copy: no FMA, the same operations, the same bits), with
/// `step`, `commit` and the look-ahead always inlined into both copies.
struct Advance<'a> {
    sim: &'a mut Simulation,
    until: f64,
    out: &'a mut Vec<Measurement>,
}

impl crate::simd::Kernel for Advance<'_> {
    type Out = ();

    #[inline(always)]
    fn run<const AVX: bool>(self) {
        let Self { sim, until, out } = self;
        let h = sim.scenario.step;
        // The samples in time order (ties in EMISSION_ORDER), the channels due at one instant
        // taken together from one scan of the clocks and emitted by one call
        // (`SensorSuite::next_due` and `emit_due`: the order of one `SensorSuite::next` and
        // `emit` per sample). The scan is repeated only when a sample moved the clocks: the
        // one that ends a step's samples (its time at or beyond the step's end) is the first
        // of the next step's, which `step` leaves alone, and a reception moves no clock.
        let mut scan = sim.sensors.next_due();
        loop {
            let t_next = (sim.n_f64 + 1.0) * h;
            loop {
                let (t, due) = scan;
                let sample_due = t < t_next - TIME_TOL && t <= until + TIME_TOL;
                // Time of flight: a ping in the water reaches the vehicle on this step's
                // segment before the instant's samples (received, then looked for again).
                // Once none does, none does before any sample of the instant: the channels
                // emitted before the range (the last in EMISSION_ORDER) add no ping, and
                // nothing else the reception depends on changes within the step.
                if sim.sensors.pings_in_flight() {
                    if let Some((k, t_r)) = sim.reception(t_next) {
                        if t_r <= until + TIME_TOL && (!sample_due || t_r < t) {
                            let p = sim.position_at(t_r, t_next);
                            sim.suppressed += sim.sensors.receive(k, t_r, &p, out);
                            continue;
                        }
                    }
                }
                // (`due` is not empty when a sample is due: t is one of the clocks' times;
                // tested all the same, so that no scan can repeat without end)
                if !sample_due || due == 0 {
                    break;
                }
                let world = World {
                    x: &sim.truth.vehicle,
                    codes: &sim.truth.codes,
                    buoys: &sim.scenario.buoys,
                    buoy_positions: &sim.truth.buoys,
                };
                sim.suppressed += sim.sensors.emit_due(due, &world, out);
                scan = sim.sensors.next_due();
            }
            if t_next > until + TIME_TOL {
                break;
            }
            sim.step();
        }
        sim.now = until;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measurement::MeasurementKind as K;
    use proptest::prelude::*;

    fn run(sim: &mut Simulation, until: f64) -> Vec<Measurement> {
        let mut out = Vec::new();
        sim.advance(until, &mut out);
        out
    }

    /// The AVX copy of `advance` (its loop, `step`, `commit` and the look-ahead compiled
    /// for AVX) is the baseline copy bit for bit: each shipped scenario (field and
    /// paper-disturbed with time-of-flight ranges, whose receptions take the look-ahead's
    /// other callers) for 120 s in uneven chunks gives the same measurements and the same
    /// simulation (postcard bytes) both ways.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn advance_avx_copy_is_the_baseline_bit_for_bit() {
        use crate::simd::Kernel;
        if !crate::simd::available() {
            eprintln!("no AVX on this CPU: the copy is never called");
            return;
        }
        for s in [
            Scenario::paper(),
            Scenario::paper_disturbed(),
            Scenario::field(),
            Scenario::survey(),
        ] {
            let mut a = Simulation::new(&s, 11);
            let mut b = a.clone();
            let (mut out_a, mut out_b) = (Vec::new(), Vec::new());
            let mut t = 0.0;
            while t < 120.0 {
                t += 0.37;
                Advance {
                    sim: &mut a,
                    until: t,
                    out: &mut out_a,
                }
                .run::<false>();
                crate::simd::avx_copy(Advance {
                    sim: &mut b,
                    until: t,
                    out: &mut out_b,
                })
                .expect("AVX (checked at the top)");
            }
            assert!(out_a.len() > 30_000);
            crate::simd::assert_same_bytes(&out_a, &out_b);
            crate::simd::assert_same_bytes(&a, &b);
        }
    }

    #[test]
    fn same_seed_same_numbers_and_seed_matters() {
        let s = Scenario::field();
        let (mut a, mut b, mut c) = (
            Simulation::new(&s, 42),
            Simulation::new(&s, 42),
            Simulation::new(&s, 43),
        );
        let (ma, mb, mc) = (run(&mut a, 60.0), run(&mut b, 60.0), run(&mut c, 60.0));
        assert!(!ma.is_empty());
        assert_eq!(ma, mb);
        assert_eq!(a.truth(), b.truth());
        assert_ne!(ma, mc);
    }

    /// Splitting a run into arbitrary advance calls (including an FMU's jittery 0.01 steps
    /// and steps off the internal grid) gives exactly the uninterrupted run.
    #[test]
    fn chunking_does_not_change_the_run() {
        let s = Scenario::field();
        let mut one = Simulation::new(&s, 7);
        let whole = run(&mut one, 30.0);
        let mut split = Simulation::new(&s, 7);
        let mut parts = Vec::new();
        let mut t = 0.0;
        let mut n = 0u64;
        while t < 10.0 {
            n += 1;
            t = n as f64 * 0.01 - 1e-15 * (n % 3) as f64; // 0.009999999999999998 style
            split.advance(t, &mut parts);
        }
        let mut k = 0;
        while t < 30.0 {
            k += 1;
            t = (10.0 + k as f64 * 0.0137).min(30.0);
            split.advance(t, &mut parts);
        }
        assert_eq!(parts.len(), whole.len());
        assert_eq!(parts, whole);
        assert_eq!(split.truth(), one.truth());
    }

    /// A postcard snapshot at t = 100 s restored into a fresh value continues bit-identically.
    #[test]
    fn serde_round_trip_continues_exactly() {
        let s = Scenario::field();
        let mut a = Simulation::new(&s, 99);
        let mut ma = run(&mut a, 100.0);
        let bytes = postcard::to_allocvec(&a).unwrap();
        let mut b: Simulation = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(b.truth(), a.truth());
        ma.extend(run(&mut a, 200.0));
        let mb = run(&mut b, 200.0);
        let mut uninterrupted = Simulation::new(&s, 99);
        let mu = run(&mut uninterrupted, 200.0);
        assert_eq!(&ma[ma.len() - mb.len()..], &mb[..]);
        assert_eq!(ma, mu);
        assert_eq!(b.truth(), uninterrupted.truth());
    }

    #[test]
    fn advance_emits_in_order_within_the_interval() {
        let s = Scenario::paper();
        let mut sim = Simulation::new(&s, 1);
        let first = run(&mut sim, 5.0);
        assert!(first.windows(2).all(|w| w[0].t <= w[1].t));
        assert!(first.iter().all(|m| m.t > 0.0 && m.t <= 5.0 + 1e-9));
        assert!(run(&mut sim, 4.0).is_empty(), "until < now is a no-op");
        assert!(run(&mut sim, 5.0).is_empty(), "until == now is a no-op");
        assert!(run(&mut sim, f64::NAN).is_empty());
        assert!(run(&mut sim, f64::INFINITY).is_empty());
        assert_eq!(sim.time(), 5.0);
        let next = run(&mut sim, 6.0);
        assert!(next.iter().all(|m| m.t > 5.0 && m.t <= 6.0 + 1e-9));
        // one second at Table 6 rates: 50 + 50 + 50 + 25 + 50 + 50 codes + 2 fixes + 2 ranges
        assert_eq!(next.len(), 50 + 50 + 50 + 25 + 50 + 50 + 2 + 2);
        assert!(!sim.finished());
        run(&mut sim, s.duration);
        assert!(sim.finished());
    }

    /// The buoys drift at the surface current (4σ of the random walk's displacement).
    #[test]
    fn buoys_drift_with_the_current() {
        let s = Scenario::paper();
        let mut sim = Simulation::new(&s, 3);
        let p0 = sim.truth().buoys.clone();
        run(&mut sim, s.duration);
        let c = Vector3::from(s.current.surface);
        for (i, (a, b)) in p0.iter().zip(&sim.truth().buoys).enumerate() {
            let v = (b - a) / s.duration;
            let tol = 4.0 * s.buoys[i].walk_sigma / s.duration.sqrt();
            assert!(
                (v.x - c.x).abs() < tol && (v.y - c.y).abs() < tol,
                "buoy {i}: {v}"
            );
            assert_eq!(b.z, a.z);
        }
        assert_eq!(sim.truth().current, c);
    }

    /// Section 4 geometry: the vehicle's track never crosses the (drifting) buoy baseline and
    /// the two-range HDOP ≈ √(sec²ε₁ + sec²ε₂)/|sin α| stays small along it.
    #[test]
    fn paper_track_keeps_good_geometry() {
        let s = Scenario::paper();
        let mut sim = Simulation::new(&s, 5);
        let mut side = None;
        let mut worst: f64 = 0.0;
        let mut buf = Vec::new();
        for k in 1..=(s.duration as usize) {
            buf.clear();
            sim.advance(k as f64, &mut buf);
            let tr = sim.truth();
            let p = Vector3::new(tr.vehicle[0], tr.vehicle[1], tr.vehicle[2]);
            let (b1, b2) = (tr.buoys[0], tr.buoys[1]);
            let base = b2 - b1;
            let cross = base.x * (p.y - b1.y) - base.y * (p.x - b1.x);
            let sgn = cross.signum();
            assert_eq!(
                *side.get_or_insert(sgn),
                sgn,
                "crossed the baseline at t = {k}"
            );
            let (d1, d2) = ((b1 - p).xy(), (b2 - p).xy());
            let sin_a = (d1.x * d2.y - d1.y * d2.x).abs() / (d1.norm() * d2.norm());
            let sec2 = |d: nalgebra::Vector2<f64>| 1.0 + (p.z / d.norm()).powi(2);
            let hdop = (sec2(d1) + sec2(d2)).sqrt() / sin_a;
            worst = worst.max(hdop);
        }
        eprintln!("paper: worst HDOP {worst:.3}");
        assert!(worst < 2.5, "worst HDOP {worst}");
        let end = sim.truth().vehicle;
        let miss = (Vector3::new(end[0], end[1], end[2]) - s.target()).norm();
        eprintln!("paper: final miss {miss:.3} m");
        assert!(
            miss < 5.0,
            "the mission reaches its target point: miss {miss} m"
        );
    }

    #[test]
    fn overrides_and_setters_take_effect() {
        let s = Scenario::paper();
        let mut sim = Simulation::new(&s, 2);
        let codes = [50.0, 50.0, 0.0, 0.0, 0.0, 500.0];
        sim.set_thruster_override(Some(codes));
        let out = run(&mut sim, 1.0);
        let expect = [50.0, 50.0, 0.0, 0.0, 0.0, 128.0];
        assert_eq!(sim.truth().codes, expect);
        assert!(out
            .iter()
            .filter_map(|m| match m.kind {
                K::ThrusterCodes(c) => Some(c),
                _ => None,
            })
            .all(|c| c == expect));
        sim.set_surface_current(Vector3::new(0.0, -0.3, 0.0));
        assert_eq!(sim.truth().current, Vector3::new(0.0, -0.3, 0.0));
        sim.set_surface_current(Vector3::new(f64::NAN, 0.0, 0.0));
        assert_eq!(sim.truth().current, Vector3::new(0.0, -0.3, 0.0));
        sim.set_target(Vector3::new(-50.0, 0.0, 10.0));
        assert_eq!(sim.target(), Vector3::new(-50.0, 0.0, 10.0));
        sim.set_thruster_override(None);
        run(&mut sim, 2.0);
        assert_ne!(sim.truth().codes, expect, "the controller flies again");
        assert_eq!(sim.initial_state(), State12::zeros());
    }

    /// End to end on the moving vehicle: each sample is the truth at its own instant plus the
    /// configured noise (mean and σ within 4 standard errors), and field.toml's outage silences
    /// buoy 1 for its 60 s.
    #[test]
    fn samples_track_the_moving_truth() {
        let s = Scenario::field();
        let mut sim = Simulation::new(&s, 17);
        let mut out = Vec::new();
        let (mut dz, mut du, mut dpsi, mut dfix) = (vec![], vec![], vec![], vec![]);
        let mut silent = 0;
        let steps = (s.duration / s.step).round() as u64;
        for n in 1..=steps {
            out.clear();
            sim.advance(n as f64 * s.step, &mut out);
            let tr = sim.truth();
            for m in &out {
                if let K::SlantRange {
                    emitted: Some(te), ..
                } = m.kind
                {
                    // time of flight: emitted at its epoch k/rate, received on the last step
                    assert!((te - te.round()).abs() < 1e-9, "emitted at {te}");
                    assert!(m.t > te && m.t > tr.t - s.step - 1e-9 && m.t <= tr.t + 1e-9);
                    continue;
                }
                // k/rate and n·step agree to rounding
                assert!(
                    (m.t - tr.t).abs() < 1e-9,
                    "a sample is taken at its own grid instant"
                );
                match m.kind {
                    K::Depth(z) => dz.push(z - tr.vehicle[2]),
                    K::Dvl { u, .. } => du.push(u - tr.vehicle[6]),
                    K::Attitude(a) => dpsi.push(crate::angle::wrap_pi(a[2] - tr.vehicle[5])),
                    K::BuoyFix { buoy, position } => dfix.push(position.x - tr.buoys[buoy].x),
                    K::SlantRange { buoy: 1, .. } if (120.0..=180.0).contains(&m.t) => silent += 1,
                    _ => {}
                }
            }
        }
        assert_eq!(silent, 0, "buoy 1 is silent during its outage");
        let stats = |xs: &[f64]| {
            let n = xs.len() as f64;
            let m = xs.iter().sum::<f64>() / n;
            let sd = (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            (n, m, sd)
        };
        for (name, xs, sigma) in [
            ("depth", &dz, s.sensors.depth.sigma),
            ("dvl u", &du, s.sensors.dvl.sigma),
            ("gps x", &dfix, s.buoys[0].fix_sigma),
        ] {
            let (n, m, sd) = stats(xs);
            assert!(m.abs() < 4.0 * sigma / n.sqrt(), "{name}: mean {m}");
            assert!(
                (sd - sigma).abs() < 4.0 * sigma / (2.0 * n).sqrt(),
                "{name}: σ {sd}"
            );
        }
        // attitude: white σ plus a slowly varying bias; the total spread is bounded by both
        let (_, _, sd) = stats(&dpsi);
        let a = &s.sensors.attitude;
        assert!(
            sd >= a.sigma * 0.95 && sd < (a.sigma.powi(2) + 16.0 * a.bias_sigma.powi(2)).sqrt()
        );
        // fixes of buoy 1 are missing for the 60 s outage (61 epochs of 1 Hz)
        assert_eq!(dfix.len(), 2 * 300 - 61);
    }

    /// paper-disturbed: the gust is in the current acting on the vehicle, the truth leaves the
    /// undisturbed track by more than centimetres, and the mission is still flown (the
    /// controller copes with a 15 % heavier-damped, 5 % weaker vehicle).
    #[test]
    fn disturbed_truth_departs_from_the_model_and_still_flies_the_mission() {
        let d = Scenario::paper_disturbed();
        let mut p = d.clone();
        p.disturbance = Default::default();
        let (mut a, mut b) = (Simulation::new(&d, 8), Simulation::new(&p, 8));
        let mut gusts = Vec::new();
        let mut worst: f64 = 0.0;
        for k in 1..=(d.duration as usize) {
            run(&mut a, k as f64);
            run(&mut b, k as f64);
            let (ta, tb) = (a.truth(), b.truth());
            assert_eq!(
                ta.current_at_vehicle, ta.gust,
                "no mean current at the vehicle here"
            );
            assert_eq!(tb.gust, Vector3::zeros());
            gusts.push(ta.gust);
            let dp = Vector3::new(
                ta.vehicle[0] - tb.vehicle[0],
                ta.vehicle[1] - tb.vehicle[1],
                0.0,
            );
            worst = worst.max(dp.norm());
        }
        let rms = |f: fn(&Vector3<f64>) -> f64| {
            (gusts.iter().map(|g| f(g).powi(2)).sum::<f64>() / gusts.len() as f64).sqrt()
        };
        let g = &d.disturbance.gust;
        // 300 s of a τ = 30 s process: a loose (factor 3) check that the gust is the configured one
        let (n, z) = (rms(|g| g.x), rms(|g| g.z));
        eprintln!("gust rms north {n:.4} down {z:.4}; worst horizontal departure {worst:.3} m");
        assert!(
            n > g.sigma_horizontal / 3.0 && n < 3.0 * g.sigma_horizontal,
            "{n}"
        );
        assert!(
            z > g.sigma_vertical / 3.0 && z < 3.0 * g.sigma_vertical,
            "{z}"
        );
        assert!(worst > 0.1, "the disturbances move the truth: {worst} m");
        let end = a.truth().vehicle;
        let miss = (Vector3::new(end[0], end[1], end[2]) - d.target()).norm();
        assert!(miss < 5.0, "miss {miss} m");
    }

    /// (t_n, vehicle position, buoy positions) on the truth's grid.
    type Grid = Vec<(f64, Vector3<f64>, Vec<Vector3<f64>>)>;

    /// The paper scenario with time-of-flight ranges and no range noise, flown one truth step
    /// per `advance`: the truth's positions on the grid, and its ranges.
    fn tof_run(sound_speed_sigma: f64, tof: bool) -> (Scenario, Grid, Vec<Measurement>) {
        let mut s = Scenario::paper();
        s.duration = 120.0;
        s.sensors.range.sigma = 0.0;
        s.sensors.range.sound_speed_sigma = sound_speed_sigma;
        s.sensors.range.sound_speed_tau = 600.0;
        s.sensors.range.time_of_flight = tof;
        s.validate().unwrap();
        let mut sim = Simulation::new(&s, 21);
        let v = |x: &State12| Vector3::new(x[0], x[1], x[2]);
        let mut grid = vec![(0.0, v(&sim.truth().vehicle), sim.truth().buoys.clone())];
        let mut ranges = Vec::new();
        let mut out = Vec::new();
        // half a second more, for the last epoch's pings to arrive
        let steps = ((s.duration + 0.5) / s.step).round() as u64;
        for n in 1..=steps {
            out.clear();
            sim.advance(n as f64 * s.step, &mut out);
            let tr = sim.truth();
            grid.push((tr.t, v(&tr.vehicle), tr.buoys.clone()));
            ranges.extend(
                out.iter()
                    .filter(|m| matches!(m.kind, K::SlantRange { .. })),
            );
        }
        (s, grid, ranges)
    }

    /// The vehicle's position at `t`, linear between the grid points around it.
    fn interpolate(grid: &Grid, h: f64, t: f64) -> Vector3<f64> {
        let n = ((t / h).floor() as usize).min(grid.len() - 2);
        let (t0, p0, _) = &grid[n];
        let (t1, p1, _) = &grid[n + 1];
        p0 + (p1 - p0) * ((t - t0) / (t1 - t0))
    }

    /// Time of flight: each ping leaves its buoy at an epoch k/rate and arrives when
    /// ‖p(t_r) − p_b(t_e)‖ = c_w·(t_r − t_e), to 1e-9 s, with p interpolated between truth steps;
    /// the range is that geometry; and with a sound-speed error s the modem's range is still
    /// c·(t_r − t_e) (c nominal): the travel time is what it measures.
    #[test]
    fn tof_ranges_solve_the_travel_time_equation() {
        for sss in [0.0, 0.01] {
            let (s, grid, ranges) = tof_run(sss, true);
            let c = s.sensors.range.sound_speed;
            assert_eq!(ranges.len(), 2 * 120);
            let mut worst: f64 = 0.0;
            for m in &ranges {
                let K::SlantRange {
                    buoy,
                    range,
                    buoy_position,
                    emitted,
                } = m.kind
                else {
                    unreachable!()
                };
                let te = emitted.expect("time of flight says when it was emitted");
                assert!((te - te.round()).abs() < 1e-9, "emitted at the epoch: {te}");
                let k = (te / s.step).round() as usize;
                let from = grid[k].2[buoy];
                assert!(
                    (buoy_position - from).norm() < 0.1,
                    "the fix of emission (RTK)"
                );
                let p = interpolate(&grid, s.step, m.t);
                let geometric = (p - from).norm();
                let travel = m.t - te;
                assert!(travel > 0.0 && travel < 0.2, "{travel}");
                // the modem's range is c·Δt whatever the true speed
                assert!(
                    (range - c * travel).abs() < 1e-9 * c,
                    "{range} vs {}",
                    c * travel
                );
                if sss == 0.0 {
                    worst = worst.max((geometric / c - travel).abs());
                    assert!((range - geometric).abs() < 1e-9);
                }
            }
            if sss == 0.0 {
                eprintln!("tof: worst residual of the travel-time equation {worst:.2e} s");
                assert!(worst < 1e-9, "{worst}");
            }
        }
    }

    /// On the moving vehicle the time-of-flight range differs from the instantaneous one by the
    /// vehicle's motion along the line of sight during the travel time, ≈ u_r·r/c (to 1 mm),
    /// which reaches several centimetres in transit.
    #[test]
    fn tof_range_differs_from_instantaneous_by_radial_motion() {
        let (s, grid, mut tof) = tof_run(0.0, true);
        let (_, _, inst) = tof_run(0.0, false);
        // received in arrival order (the nearer buoy first): pair them by epoch and buoy
        let key = |m: &Measurement| match m.kind {
            K::SlantRange { buoy, emitted, .. } => ((emitted.unwrap() * 1e3).round() as i64, buoy),
            _ => unreachable!(),
        };
        tof.sort_by_key(key);
        let c = s.sensors.range.sound_speed;
        assert_eq!(tof.len(), inst.len());
        let (mut largest, mut worst): (f64, f64) = (0.0, 0.0);
        for (a, b) in tof.iter().zip(&inst) {
            let (
                K::SlantRange {
                    buoy,
                    range: ra,
                    emitted,
                    ..
                },
                K::SlantRange {
                    buoy: bb,
                    range: rb,
                    emitted: eb,
                    ..
                },
            ) = (a.kind, b.kind)
            else {
                unreachable!()
            };
            assert_eq!((buoy, eb), (bb, None));
            let te = emitted.unwrap();
            assert!((te - b.t).abs() < 1e-9, "same epoch");
            let k = (te / s.step).round() as usize;
            let (p, pb) = (grid[k].1, grid[k].2[buoy]);
            let u = (grid[k + 1].1 - grid[k].1) / s.step; // the vehicle's velocity, NED
            let los = (p - pb).normalize();
            let predicted = u.dot(&los) * rb / c;
            worst = worst.max((ra - rb - predicted).abs());
            largest = largest.max((ra - rb).abs());
        }
        eprintln!("tof − instantaneous: largest {largest:.4} m, worst deviation from u_r·r/c {worst:.2e} m");
        assert!(largest > 0.03, "{largest}");
        assert!(worst < 1e-3, "{worst}");
    }

    /// The truth's open-loop integration error at step `h`: the mission flown at `h` (one
    /// RK4 step per h) and, beside it, the same zero-order-held inputs (τ of the codes and the
    /// thrust noise; the current with the gust, of each half step) integrated by `m` (even) RK4
    /// substeps of h/m from the same start. Worst position difference over the first `seconds`, m. Open loop, so the
    /// controller does not pull the difference back: it only accumulates.
    fn step_error(s: &Scenario, h: f64, seed: u64, m: u32, seconds: f64) -> f64 {
        let mut s = s.clone();
        s.step = h;
        let mut sim = Simulation::new(&s, seed);
        let mut fine = sim.truth.vehicle;
        let mut worst: f64 = 0.0;
        let mut out = Vec::new();
        for n in 1..=(seconds.min(s.duration) / h).round() as u64 {
            // what `integrate` holds over this step (recomputed there, the same values)
            let cv = sim.held_inputs();
            let tau = sim.tau;
            for i in 0..m {
                let c = &cv[(2 * i / m) as usize];
                fine = sim.vehicle.rk4_step(&fine, &tau, c, h / m as f64);
            }
            out.clear();
            sim.advance(n as f64 * h, &mut out);
            let x = &sim.truth.vehicle;
            let d = Vector3::new(x[0] - fine[0], x[1] - fine[1], x[2] - fine[2]);
            worst = worst.max(d.norm());
        }
        worst
    }

    /// Step-size convergence of the truth: every shipped scenario (gusts, thrust noise and
    /// the slowly varying current included) flown for 300 s at its step (0.02 s; the survey
    /// 0.01 s) stays within 1e-5 m (open loop) of the same held inputs integrated with 16
    /// sub-steps — three orders below the finest sensor noise (1 cm ranges); so does half its
    /// step. Measured (seed 1, printed): paper 1.3e-9 m; paper-disturbed and field 1.1e-6 m
    /// (at 0.01 s: 3.8e-10, 2.0e-7 m); survey 5.5e-6 m at its 0.01 s. The survey's 0.02 s
    /// was 2.1e-5 m once its current at the vehicle gained an east component (the random
    /// variation δ; the same 0.006 m/s east as a constant alone gives 1.8e-5 m, a purely
    /// north current 1.5e-6 m): the lateral drag |v_r|v_r has a kink at v_r = 0, which a
    /// cross current makes the relative velocity cross, and RK4 converges there only as h².
    #[test]
    fn truth_step_converges() {
        for (name, s, step) in [
            ("paper", Scenario::paper(), 0.02),
            ("paper-disturbed", Scenario::paper_disturbed(), 0.02),
            ("field", Scenario::field(), 0.02),
            ("survey", Scenario::survey(), 0.01),
        ] {
            assert_eq!(s.step, step, "{name}");
            for h in [0.5 * s.step, s.step] {
                let e = step_error(&s, h, 1, 16, 300.0);
                eprintln!("{name:16} h {h}: open-loop position error vs h/16 over 300 s {e:.2e} m");
                assert!(e < 1e-5, "{name} at h = {h}: {e} m");
            }
        }
    }

    /// survey.toml: the controller flies through every waypoint (within its acceptance radius,
    /// at the waypoint's depth to 1.5 m) inside the hour, ends within 5 m of the target, and the
    /// track crosses the drifting buoys' baseline (between the buoys) on the survey lines.
    #[test]
    fn survey_flies_every_waypoint_and_crosses_the_baseline() {
        let s = Scenario::survey();
        let wps = s.mission.waypoints.clone();
        assert!(wps.len() >= 10);
        let mut sim = Simulation::new(&s, 4);
        let radius = s.controller.waypoint_radius;
        let mut reached = vec![None; wps.len()];
        let (mut side, mut crossings) = (None::<f64>, 0);
        let mut out = Vec::new();
        let steps = (s.duration / 0.1).round() as u64;
        for k in 1..=steps {
            out.clear();
            let before = sim.leg();
            sim.advance(k as f64 * 0.1, &mut out);
            let tr = sim.truth();
            let p = Vector3::new(tr.vehicle[0], tr.vehicle[1], tr.vehicle[2]);
            for (i, w) in wps.iter().enumerate().take(sim.leg()).skip(before) {
                let w = Vector3::from(*w);
                let d = (p - w).xy().norm();
                assert!(d < radius + 0.5, "waypoint {i} switched {d} m away");
                assert!(
                    (p.z - w.z).abs() < 1.5,
                    "waypoint {i}: depth {} vs {}",
                    p.z,
                    w.z
                );
                reached[i] = Some(tr.t);
            }
            let (b1, b2) = (tr.buoys[0], tr.buoys[1]);
            let base = b2 - b1;
            let cross = base.x * (p.y - b1.y) - base.y * (p.x - b1.x);
            let along = (p - b1).xy().dot(&base.xy()) / base.xy().norm_squared();
            if let Some(prev) = side {
                if prev != cross.signum() && (0.0..=1.0).contains(&along) {
                    crossings += 1;
                }
            }
            side = Some(cross.signum());
        }
        eprintln!("survey: waypoints reached at {reached:?}; {crossings} baseline crossings");
        assert!(reached.iter().all(Option::is_some), "{reached:?}");
        assert_eq!(sim.leg(), wps.len());
        assert!(crossings >= 1, "the track never crossed the baseline");
        let end = sim.truth().vehicle;
        let miss = (Vector3::new(end[0], end[1], end[2]) - s.target()).norm();
        assert!(miss < 5.0, "final miss {miss} m");
    }

    /// An unvalidated scenario (built in code) with a zero step, a negative rate and a NaN
    /// control rate neither hangs nor emits from the broken channel.
    #[test]
    fn unvalidated_scenarios_cannot_hang() {
        let mut s = Scenario::paper();
        s.step = 0.0;
        s.control_rate = f64::NAN;
        s.sensors.dvl.rate = -25.0;
        s.sensors.depth.rate = 0.0;
        let mut sim = Simulation::new(&s, 1);
        assert_eq!(
            sim.scenario().step,
            0.02,
            "the default step, the shipped scenarios'"
        );
        let out = run(&mut sim, 2.0);
        assert!(!out.is_empty());
        assert!(out
            .iter()
            .all(|m| !matches!(m.kind, K::Dvl { .. } | K::Depth(_))));
        assert!((sim.truth().t - 2.0).abs() < 1e-9);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
        /// Any number of paper.toml replaced by anything TOML can hold (NaN, ±inf, 0,
        /// negatives, huge, tiny): parsing never panics, and whatever validates simulates
        /// for 5 s without emitting a non-finite number.
        #[test]
        fn any_number_in_the_file_is_safe(
            which in 0usize..200,
            v in prop_oneof![
                Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), Just(0.0),
                Just(-1.0), Just(1e308), Just(1e-300), -1e6f64..1e6,
            ],
        ) {
            let text = crate::scenario::PAPER_TOML;
            let numeric: Vec<usize> = text
                .lines()
                .enumerate()
                .filter(|(_, l)| {
                    let l = l.trim_start();
                    !l.starts_with('#') && l.split_once('=').is_some_and(|(_, r)| {
                        r.trim_start().starts_with(|c: char| c.is_ascii_digit() || c == '-')
                    })
                })
                .map(|(i, _)| i)
                .collect();
            let target = numeric[which % numeric.len()];
            let lit = if v.is_nan() { "nan".to_string() } else if v.is_infinite() {
                if v > 0.0 { "inf".into() } else { "-inf".into() }
            } else { format!("{v:?}") };
            let edited: String = text
                .lines()
                .enumerate()
                .map(|(i, l)| {
                    if i == target {
                        let (k, r) = l.split_once('=').unwrap();
                        // keep arrays arrays: replace their first element
                        let r = r.trim_start();
                        if let Some(rest) = r.strip_prefix('[') {
                            let tail = rest.split_once(',').map_or("]", |(_, t)| t);
                            let sep = if tail == "]" { "" } else { "," };
                            format!("{k}= [{lit}{sep}{tail}")
                        } else {
                            format!("{k}= {lit}")
                        }
                    } else {
                        l.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n");
            if let Ok(mut s) = Scenario::from_toml_str(&edited) {
                s.duration = s.duration.min(5.0);
                let mut sim = Simulation::new(&s, 1);
                let mut out = Vec::new();
                sim.advance(5.0, &mut out);
                prop_assert!(out.iter().all(|m| m.t.is_finite() && m.kind.is_finite()));
            }
        }

        /// No NaN, whatever the seed and within-range perturbations of the scenario.
        #[test]
        fn never_emits_nan(
            seed in any::<u64>(),
            cur in prop::array::uniform3(-0.5f64..0.5),
            scale in 0.0f64..20.0,
            target in prop::array::uniform2(-150.0f64..150.0),
            depth in 0.0f64..30.0,
            p_out in 0.0f64..1.0,
        ) {
            let mut s = Scenario::field();
            s.duration = 20.0;
            s.current.surface = cur;
            s.current.at_vehicle = Some([cur[1], cur[0], 0.0]);
            s.current.variation_amplitude = 0.5;
            s.mission.target = target;
            s.mission.depth = depth;
            s.sensors.range.outlier_probability = p_out;
            s.sensors.range.sigma *= scale;
            s.sensors.imu_velocity.sigma *= scale;
            s.sensors.attitude.bias_sigma *= scale;
            s.buoys[0].position = [target[0], target[1], 0.0]; // a buoy right above the goal
            s.validate().unwrap();
            let mut sim = Simulation::new(&s, seed);
            let out = run(&mut sim, s.duration);
            prop_assert!(!out.is_empty());
            prop_assert!(out.iter().all(|m| m.t.is_finite() && m.kind.is_finite()));
            prop_assert!(sim.truth().vehicle.iter().all(|v| v.is_finite()));
        }
    }
}
