//! Mission simulation: truth (vehicle + buoys) integrated with RK4 and the sensors sampled by
//! zero-order holds, emitted as a time-ordered [`Measurement`] stream.
//!
//! CONTRACT: [`Simulation`] (Clone + Serialize + Deserialize, so an FMU can snapshot it and
//! restore it bit-identically, RNG included), [`Truth`], and the methods below.
//!
//! Timing. The truth lives on the grid t_n = n·h (h = `scenario.step`, n an integer — never
//! a float sum). On arriving at t_n the controller computes the codes applied over
//! [t_n, t_{n+1}); then every sensor sample k with t_k = k/rate in [t_n, t_{n+1}) is taken
//! from the state at t_n (a zero-order hold of the truth on its own grid); then RK4 steps.
//! Because every decision depends only on n and k, splitting a run into different
//! `advance` calls, or snapshotting and restoring in between, gives the same numbers.
//! Times are compared with a 1 ns tolerance so an FMU's 0.009999999999999998 reaches 0.01.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::buoy::Buoy;
use crate::controller::WaypointController;
use crate::measurement::Measurement;
use crate::scenario::Scenario;
use crate::sensors::{self, SensorSuite, World};
use crate::state::State12;
use crate::vehicle::Vehicle;

/// Tolerance on time comparisons, s.
const TIME_TOL: f64 = 1e-9;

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
    /// Current acting on the vehicle now, NED m/s.
    pub current_at_vehicle: Vector3<f64>,
}

/// A running mission: truth, sensors, controller, RNG.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Simulation {
    scenario: Scenario,
    vehicle: Vehicle,
    controller: WaypointController,
    target: Vector3<f64>,
    codes_override: Option<[f64; 6]>,
    surface_current: Vector3<f64>,
    vehicle_current: Vector3<f64>,
    /// Index of the internal step the truth is at.
    n: u64,
    /// The latest `until` reached, s.
    now: f64,
    truth: Truth,
    buoys: Vec<Buoy>,
    sensors: SensorSuite,
    suppressed: u64,
    diverged: bool,
}

/// Codes clamped to the eq. (9) range [-128, 128]; a non-finite code becomes 0 (thruster off).
fn sanitize(codes: [f64; 6]) -> [f64; 6] {
    codes.map(|c| {
        if c.is_finite() {
            c.clamp(-128.0, 128.0)
        } else {
            0.0
        }
    })
}

impl Simulation {
    /// Starts the scenario at t = 0 with the given seed. The scenario is assumed validated
    /// (every constructor of [`Scenario`] validates).
    pub fn new(scenario: &Scenario, seed: u64) -> Self {
        let vehicle = Vehicle::new(scenario.vehicle.clone());
        let mut controller = WaypointController::new(scenario.controller.clone());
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
        let codes = sanitize(controller.codes(&x0, &target, scenario.step));
        let surface_current = Vector3::from(scenario.current.surface);
        let vehicle_current = scenario.current.at_vehicle();
        let f = scenario.current.factor(0.0);
        Self {
            truth: Truth {
                t: 0.0,
                vehicle: x0,
                buoys: positions,
                codes,
                current: surface_current * f,
                current_at_vehicle: vehicle_current * f,
            },
            scenario: scenario.clone(),
            vehicle,
            controller,
            target,
            codes_override: None,
            surface_current,
            vehicle_current,
            n: 0,
            now: 0.0,
            buoys,
            sensors,
            suppressed: 0,
            diverged: false,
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

    /// Samples dropped because they were not finite (0 unless the vehicle model diverged).
    pub fn suppressed(&self) -> u64 {
        self.suppressed
    }

    /// True if the vehicle model ever produced a non-finite state (the truth was then held).
    pub fn diverged(&self) -> bool {
        self.diverged
    }

    /// Integrates to time `until` (s), pushing onto `out`, in time order, every measurement
    /// sampled in (now, until]. Never emits NaN. `until` ≤ now (or NaN) is a no-op.
    pub fn advance(&mut self, until: f64, out: &mut Vec<Measurement>) {
        if until.is_nan() || until <= self.now {
            return;
        }
        let h = self.scenario.step;
        loop {
            let t_next = (self.n + 1) as f64 * h;
            loop {
                let (c, t) = self.sensors.next();
                if t >= t_next - TIME_TOL || t > until + TIME_TOL {
                    break;
                }
                let world = World {
                    x: &self.truth.vehicle,
                    codes: &self.truth.codes,
                    buoys: &self.scenario.buoys,
                    buoy_positions: &self.truth.buoys,
                };
                self.suppressed += self.sensors.emit(c, &world, out);
            }
            if t_next > until + TIME_TOL {
                break;
            }
            self.step();
        }
        self.now = until;
    }

    /// One RK4 step of the truth from t_n to t_{n+1}, buoys drifted, codes for the next
    /// interval computed.
    fn step(&mut self) {
        let h = self.scenario.step;
        let f = self.scenario.current.factor(self.n as f64 * h);
        let tau = self.vehicle.thrust(&self.truth.codes);
        let cv = self.vehicle_current * f;
        let x1 = self.vehicle.rk4_step(&self.truth.vehicle, &tau, &cv, h);
        if x1.iter().all(|v| v.is_finite()) {
            self.truth.vehicle = x1;
        } else {
            self.diverged = true;
        }
        let cs = self.surface_current * f;
        for (b, p) in self.buoys.iter_mut().zip(self.truth.buoys.iter_mut()) {
            b.step(&cs, h);
            *p = b.position;
        }
        self.n += 1;
        let t = self.n as f64 * h;
        self.truth.t = t;
        let f1 = self.scenario.current.factor(t);
        self.truth.current = self.surface_current * f1;
        self.truth.current_at_vehicle = self.vehicle_current * f1;
        self.truth.codes = match self.codes_override {
            Some(c) => c,
            None => sanitize(self.controller.codes(&self.truth.vehicle, &self.target, h)),
        };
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
        }
    }

    /// Moves the mission's target point (NED, m); the controller steers to it from the next
    /// internal step. Non-finite targets are ignored.
    pub fn set_target(&mut self, target: Vector3<f64>) {
        if target.iter().all(|v| v.is_finite()) {
            self.target = target;
        }
    }

    /// The target the controller steers to.
    pub fn target(&self) -> Vector3<f64> {
        self.target
    }

    /// Sets the surface current (NED, m/s) that drives the buoys (before the scenario's slow
    /// variation factor). Non-finite values are ignored.
    pub fn set_surface_current(&mut self, current: Vector3<f64>) {
        if current.iter().all(|v| v.is_finite()) {
            self.surface_current = current;
            self.truth.current = current * self.scenario.current.factor(self.truth.t);
        }
    }

    /// Sets the current acting on the vehicle (NED, m/s). Non-finite values are ignored.
    pub fn set_vehicle_current(&mut self, current: Vector3<f64>) {
        if current.iter().all(|v| v.is_finite()) {
            self.vehicle_current = current;
            self.truth.current_at_vehicle = current * self.scenario.current.factor(self.truth.t);
        }
    }
}
