//! `AuvNavMission`: the MMT-300 with its buoys and sensors (`model::sim::Simulation`) feeding
//! the navigator (`model::nav::Navigator`), as one Co-Simulation FMU.

use auvnav_model::nav::NavConfig;
use auvnav_model::stepper::Stepper;
use auvnav_model::State12;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::channels::NB;
use crate::common::{add_state, configured_scenario, NisSum, SharedVars};
use crate::error::ModelError;
use crate::instance::{InitContext, Model};
use crate::table::{BoolVar, IntVar, RealVar, RealVec, Role, StrVar, Table, Values};

/// The mission's variables, as the table builder returned them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
struct Vars {
    scenario: StrVar,
    seed: IntVar,
    mode: StrVar,
    /// init.sigma.pos, init.sigma.att, init.sigma.vel.
    sigma: [RealVar; 3],
    use_ranges: BoolVar,
    current_enable: BoolVar,
    /// current.n, current.e.
    current: RealVec<2>,
    thruster_override: BoolVar,
    thruster_cmd: RealVec<6>,
    target_enable: BoolVar,
    target: RealVec<3>,
    truth: RealVec<12>,
    truth_buoy: [RealVec<3>; NB],
    shared: SharedVars,
}

fn build() -> (Table, Vars) {
    let mut t = Table::default();
    let p = Role::Fixed;
    let scenario = t.string(
        "scenario.name",
        p,
        Some("paper"),
        "paper, field, a file in resources/ or a path",
    );
    let seed = t.integer(
        "seed",
        p,
        Some(1),
        "seed of every random generator of the run",
    );
    t.range(seed, 0.0, i32::MAX as f64);
    let mode = t.string(
        "filter.mode",
        p,
        Some("scenario"),
        "scenario (as the scenario says), paper or tight",
    );
    let sigma = [
        (
            "pos",
            "m",
            "sigma of the initial-guess error of x, y, z (x0-hat = x0 + noise, eq. 37)",
        ),
        (
            "att",
            "rad",
            "sigma of the initial-guess error of phi, theta, psi",
        ),
        ("vel", "m/s", "sigma of the initial-guess error of u, v, w"),
    ]
    .map(|(n, unit, d)| {
        let h = t.real(format!("init.sigma.{n}"), p, Some(unit), Some(0.0), d);
        t.range(h, 0.0, f64::INFINITY);
        h
    });
    let use_ranges = t.boolean(
        "nav.use_ranges",
        Role::Tunable,
        Some(true),
        "fuse slant ranges (false: acoustic outage, dead reckoning)",
    );
    let i = Role::Input;
    let current_enable = t.boolean(
        "current.enable",
        i,
        Some(false),
        "apply current.n/e instead of the scenario's surface current",
    );
    let current = t.reals(i, Some(0.0), |k| {
        let (c, d) = [("n", "north"), ("e", "east")][k];
        (
            format!("current.{c}"),
            Some("m/s"),
            format!("surface current driving the buoys, {d}"),
        )
    });
    let thruster_override = t.boolean(
        "thruster.override",
        i,
        Some(false),
        "drive the thrusters with thruster.cmd instead of the waypoint controller",
    );
    let thruster_cmd = t.reals(i, Some(0.0), |k| {
        (
            format!("thruster.cmd[{}]", k + 1),
            None,
            format!("override code of thruster {}, [-128, 128]", k + 1),
        )
    });
    t.range(thruster_cmd, -128.0, 128.0);
    let target_enable = t.boolean(
        "target.enable",
        i,
        Some(false),
        "steer to target.x/y/z instead of the scenario's target",
    );
    let target = t.reals(i, Some(0.0), |k| {
        let c = ["x", "y", "z"][k];
        (
            format!("target.{c}"),
            Some("m"),
            format!("target point, NED {c}"),
        )
    });
    let truth = add_state(&mut t, "truth", Role::Output, None, "true");
    let truth_buoy = std::array::from_fn(|b| {
        t.reals(Role::Output, None, |k| {
            let c = ["x", "y", "z"][k];
            (
                format!("truth.buoy[{}].{c}", b + 1),
                Some("m"),
                format!("true position of buoy {}, NED {c}", b + 1),
            )
        })
    });
    let shared = SharedVars::add(&mut t, Role::Output);
    let vars = Vars {
        scenario,
        seed,
        mode,
        sigma,
        use_ranges,
        current_enable,
        current,
        thruster_override,
        thruster_cmd,
        target_enable,
        target,
        truth,
        truth_buoy,
        shared,
    };
    (t, vars)
}

/// The mission model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Mission {
    stepper: Stepper,
    vars: Vars,
    nis: NisSum,
    /// FMU time of simulation time 0 (the channels' `.t` are FMU times).
    t0: f64,
    /// Inputs as last applied, to call the simulation only on change.
    applied_current: Option<[f64; 2]>,
    applied_override: Option<[f64; 6]>,
    applied_target: Option<[f64; 3]>,
}

impl Mission {
    fn apply_inputs(&mut self, v: &Values) {
        let vars = self.vars;
        if v.get(vars.current_enable) {
            let c: [f64; 2] = v.get(vars.current).into();
            if self.applied_current != Some(c) {
                self.stepper
                    .simulation_mut()
                    .set_surface_current(Vector3::new(c[0], c[1], 0.0));
                self.applied_current = Some(c);
            }
        }
        let ov = v
            .get(vars.thruster_override)
            .then(|| v.get(vars.thruster_cmd).into());
        if ov != self.applied_override {
            self.stepper.simulation_mut().set_thruster_override(ov);
            self.applied_override = ov;
        }
        if v.get(vars.target_enable) {
            let tg: [f64; 3] = v.get(vars.target).into();
            if self.applied_target != Some(tg) {
                self.stepper
                    .simulation_mut()
                    .set_target(Vector3::new(tg[0], tg[1], tg[2]));
                self.applied_target = Some(tg);
            }
        }
    }

    fn write_truth(&self, v: &mut Values) -> Result<(), ModelError> {
        let tr = self.stepper.truth();
        if !tr.vehicle.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NotFinite {
                what: "simulated vehicle state",
                t: tr.t,
            });
        }
        v.set(self.vars.truth, tr.vehicle);
        for (h, p) in self.vars.truth_buoy.iter().zip(&tr.buoys) {
            v.set(*h, *p);
        }
        let e = self.stepper.estimate();
        self.vars.shared.write_estimate(v, e, &self.nis)?;
        Ok(())
    }
}

impl Model for Mission {
    type Error = ModelError;
    const NAME: &'static str = "AuvNavMission";
    const GUID: &'static str = "{6f1d1d2a-3a57-4b8e-9a52-4d1a7e000001}";
    const DESCRIPTION: &'static str =
        "MMT-300 AUV, drifting buoys, sensors and navigation filter (Kramar et al. 2023)";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 300.0, 0.02);

    fn table() -> Table {
        build().0
    }

    fn initialize(v: &mut Values, t0: f64, ctx: &InitContext) -> Result<Self, ModelError> {
        let vars = build().1;
        let sc = configured_scenario(
            v,
            vars.scenario,
            vars.shared.set,
            vars.mode,
            ctx.resources.as_deref(),
        )?;
        let seed = v.get(vars.seed) as u64;
        let x_start = sc.initial_state();
        if sc.buoys.len() > NB {
            return Err(ModelError::TooManyBuoys {
                scenario: sc.name.clone(),
                buoys: sc.buoys.len(),
                max: NB,
            });
        }
        // x0-hat = x0 + N(0, init_variance) (eq. 37), drawn exactly as the in-process
        // `model::mission::Mission` draws it, plus the optional extra `init.sigma.*` error from
        // a stream of its own (default 0: none).
        let mut x0: State12 =
            auvnav_model::mission::initial_guess(&x_start, sc.filter.init_variance, seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6175_766e_6176_3078);
        for (g, sigma) in vars.sigma.into_iter().enumerate() {
            let sd = v.get(sigma);
            if sd > 0.0 {
                let n = Normal::new(0.0, sd)
                    .map_err(|source| ModelError::InitSigma { sigma: sd, source })?;
                for x in x0.iter_mut().skip(3 * g).take(3) {
                    *x += n.sample(&mut rng);
                }
            }
        }
        // The mission stepper with the navigator the scenario describes (its vehicle as the
        // process model, the filter tuned from its sensors), as `cargo xtask demo` and
        // `model::mission::Mission` run it.
        let stepper = Stepper::new(&sc, seed, &NavConfig::tuned_for(&sc), &x0);
        let mut m = Mission {
            stepper,
            vars,
            nis: NisSum::default(),
            t0,
            applied_current: None,
            applied_override: None,
            applied_target: None,
        };
        m.apply_inputs(v);
        m.vars.shared.ch.clear(v);
        m.write_truth(v)?;
        Ok(m)
    }

    fn step(&mut self, v: &mut Values, until: f64) -> Result<(), ModelError> {
        self.apply_inputs(v);
        let use_ranges = v.get(self.vars.use_ranges);
        let nis = &mut self.nis;
        self.stepper.step_to(
            until,
            |m| use_ranges || !matches!(m.kind, auvnav_model::MeasurementKind::SlantRange { .. }),
            |_, r| nis.add(r),
        );
        // Every sample is published, fused or not; the navigator counts rejections. Within a
        // step the latest sample of each channel is the one the outputs hold. No finiteness
        // check here: `Stepper::measurements` are the samples `Simulation::advance` pushed in
        // this `step_to` (it clears them first), and each of its four push sites (the sensor
        // suite's `emit`, the buoy fixes, the ranges at emission and at reception) pushes a
        // sample only after `MeasurementKind::is_finite` held on that same value, so the
        // outputs are never NaN without checking again (≈ 144 instructions a step).
        for m in self.stepper.measurements() {
            debug_assert!(m.kind.is_finite());
            self.vars.shared.ch.write(v, m, self.t0)?;
        }
        self.write_truth(v)
    }
}
