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

use crate::channels::{Channels, NB};
use crate::common::{add_scenario_set, add_state, configured_scenario, EstimateVrs};
use crate::instance::{InitContext, Model};
use crate::table::{Role, Table, Values};

/// Value references of the mission's parameters.
mod vr {
    pub const SCENARIO: u32 = 0;
    pub const SEED: u32 = 1;
    pub const MODE: u32 = 2;
    pub const SIGMA_POS: u32 = 3;
    pub const SIGMA_ATT: u32 = 4;
    pub const SIGMA_VEL: u32 = 5;
    pub const USE_RANGES: u32 = 6;
    pub const CURRENT_ENABLE: u32 = 7;
    pub const CURRENT: u32 = 8; // n, e
    pub const OVERRIDE: u32 = 10;
    pub const THRUST_CMD: u32 = 11; // 6
    pub const TARGET_ENABLE: u32 = 17;
    pub const TARGET: u32 = 18; // x y z
    pub const TRUTH: u32 = 21; // 12
    pub const TRUTH_BUOY: u32 = 33; // 3 * NB
}

/// Output value references built with the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
struct Vrs {
    ch: Channels,
    est: EstimateVrs,
    set: u32,
}

fn build() -> (Table, Vrs) {
    let mut t = Table::default();
    let p = Role::Fixed;
    assert_eq!(
        t.string(
            "scenario.name",
            p,
            Some("paper"),
            "paper, field, a file in resources/ or a path"
        ),
        vr::SCENARIO
    );
    assert_eq!(
        t.integer(
            "seed",
            p,
            Some(1),
            "seed of every random generator of the run"
        ),
        vr::SEED
    );
    t.range(0.0, i32::MAX as f64);
    assert_eq!(
        t.string(
            "filter.mode",
            p,
            Some("scenario"),
            "scenario (as the scenario says), paper or tight"
        ),
        vr::MODE
    );
    assert_eq!(
        t.real(
            "init.sigma.pos",
            p,
            Some("m"),
            Some(0.0),
            "sigma of the initial-guess error of x, y, z (x0-hat = x0 + noise, eq. 37)"
        ),
        vr::SIGMA_POS
    );
    t.range(0.0, f64::INFINITY);
    assert_eq!(
        t.real(
            "init.sigma.att",
            p,
            Some("rad"),
            Some(0.0),
            "sigma of the initial-guess error of phi, theta, psi"
        ),
        vr::SIGMA_ATT
    );
    t.range(0.0, f64::INFINITY);
    assert_eq!(
        t.real(
            "init.sigma.vel",
            p,
            Some("m/s"),
            Some(0.0),
            "sigma of the initial-guess error of u, v, w"
        ),
        vr::SIGMA_VEL
    );
    t.range(0.0, f64::INFINITY);
    assert_eq!(
        t.boolean(
            "nav.use_ranges",
            Role::Tunable,
            Some(true),
            "fuse slant ranges (false: acoustic outage, dead reckoning)"
        ),
        vr::USE_RANGES
    );
    let i = Role::Input;
    assert_eq!(
        t.boolean(
            "current.enable",
            i,
            Some(false),
            "apply current.n/e instead of the scenario's surface current"
        ),
        vr::CURRENT_ENABLE
    );
    t.real(
        "current.n",
        i,
        Some("m/s"),
        Some(0.0),
        "surface current driving the buoys, north",
    );
    t.real(
        "current.e",
        i,
        Some("m/s"),
        Some(0.0),
        "surface current driving the buoys, east",
    );
    assert_eq!(
        t.boolean(
            "thruster.override",
            i,
            Some(false),
            "drive the thrusters with thruster.cmd instead of the waypoint controller"
        ),
        vr::OVERRIDE
    );
    for k in 1..=6 {
        t.real(
            format!("thruster.cmd[{k}]"),
            i,
            None,
            Some(0.0),
            format!("override code of thruster {k}, [-128, 128]"),
        );
        t.range(-128.0, 128.0);
    }
    assert_eq!(
        t.boolean(
            "target.enable",
            i,
            Some(false),
            "steer to target.x/y/z instead of the scenario's target"
        ),
        vr::TARGET_ENABLE
    );
    for c in ["x", "y", "z"] {
        t.real(
            format!("target.{c}"),
            i,
            Some("m"),
            Some(0.0),
            format!("target point, NED {c}"),
        );
    }
    assert_eq!(
        add_state(&mut t, "truth", Role::Output, None, "true"),
        vr::TRUTH
    );
    for b in 1..=NB {
        for c in ["x", "y", "z"] {
            t.real(
                format!("truth.buoy[{b}].{c}"),
                Role::Output,
                Some("m"),
                None,
                format!("true position of buoy {b}, NED {c}"),
            );
        }
    }
    let set = add_scenario_set(&mut t);
    let est = EstimateVrs::add(&mut t);
    let ch = Channels::add(&mut t, Role::Output);
    (t, Vrs { ch, est, set })
}

/// The mission model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Mission {
    stepper: Stepper,
    vrs: Vrs,
    /// FMU time of simulation time 0 (the channels' `.t` are FMU times).
    t0: f64,
    /// Inputs as last applied, to call the simulation only on change.
    applied_current: Option<[f64; 2]>,
    applied_override: Option<[f64; 6]>,
    applied_target: Option<[f64; 3]>,
}

impl Mission {
    fn apply_inputs(&mut self, v: &Values) {
        if v.boolean(vr::CURRENT_ENABLE) {
            let c = [v.real(vr::CURRENT), v.real(vr::CURRENT + 1)];
            if self.applied_current != Some(c) {
                self.stepper
                    .simulation_mut()
                    .set_surface_current(Vector3::new(c[0], c[1], 0.0));
                self.applied_current = Some(c);
            }
        }
        let ov = v.boolean(vr::OVERRIDE).then(|| {
            let mut c = [0.0; 6];
            for (k, x) in c.iter_mut().enumerate() {
                *x = v.real(vr::THRUST_CMD + k as u32);
            }
            c
        });
        if ov != self.applied_override {
            self.stepper.simulation_mut().set_thruster_override(ov);
            self.applied_override = ov;
        }
        if v.boolean(vr::TARGET_ENABLE) {
            let tg = [
                v.real(vr::TARGET),
                v.real(vr::TARGET + 1),
                v.real(vr::TARGET + 2),
            ];
            if self.applied_target != Some(tg) {
                self.stepper
                    .simulation_mut()
                    .set_target(Vector3::new(tg[0], tg[1], tg[2]));
                self.applied_target = Some(tg);
            }
        }
    }

    fn write_truth(&self, v: &mut Values) -> Result<(), String> {
        let tr = self.stepper.truth();
        if !tr.vehicle.iter().all(|x| x.is_finite()) {
            return Err(format!(
                "simulated vehicle state at t = {} s is not finite",
                tr.t
            ));
        }
        v.put12(vr::TRUTH, &tr.vehicle);
        for (b, p) in tr.buoys.iter().take(NB).enumerate() {
            v.put3(vr::TRUTH_BUOY + 3 * b as u32, p);
        }
        self.vrs.est.write(v, self.stepper.estimate())
    }
}

impl Model for Mission {
    const NAME: &'static str = "AuvNavMission";
    const GUID: &'static str = "{6f1d1d2a-3a57-4b8e-9a52-4d1a7e000001}";
    const DESCRIPTION: &'static str =
        "MMT-300 AUV, drifting buoys, sensors and navigation filter (Kramar et al. 2023)";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 300.0, 0.02);

    fn table() -> Table {
        build().0
    }

    fn initialize(v: &mut Values, t0: f64, ctx: &InitContext) -> Result<Self, String> {
        let vrs = build().1;
        let sc = configured_scenario(v, vr::SCENARIO, vrs.set, vr::MODE, ctx.resources.as_deref())?;
        let seed = v.ints[vr::SEED as usize] as u64;
        let x_start = sc.initial_state();
        let n_buoys = sc.buoys.len();
        if n_buoys > NB {
            return Err(format!(
                "scenario `{}` has {n_buoys} buoys; this FMU provides {NB}",
                sc.name
            ));
        }
        // x0-hat = x0 + N(0, init_variance) (eq. 37), drawn exactly as the in-process
        // `model::mission::Mission` draws it, plus the optional extra `init.sigma.*` error from
        // a stream of its own (default 0: none).
        let mut x0: State12 =
            auvnav_model::mission::initial_guess(&x_start, sc.filter.init_variance, seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6175_766e_6176_3078);
        for (range, sigma) in [
            (0..3, vr::SIGMA_POS),
            (3..6, vr::SIGMA_ATT),
            (6..9, vr::SIGMA_VEL),
        ] {
            let sd = v.real(sigma);
            if sd > 0.0 {
                let n = Normal::new(0.0, sd).map_err(|e| format!("init sigma {sd}: {e}"))?;
                for k in range {
                    x0[k] += n.sample(&mut rng);
                }
            }
        }
        // The mission stepper with the navigator the scenario describes (its vehicle as the
        // process model, the filter tuned from its sensors), as `cargo xtask demo` and
        // `model::mission::Mission` run it.
        let stepper = Stepper::new(&sc, seed, &NavConfig::tuned_for(&sc), &x0);
        let mut m = Mission {
            stepper,
            vrs,
            t0,
            applied_current: None,
            applied_override: None,
            applied_target: None,
        };
        m.apply_inputs(v);
        m.vrs.ch.clear(v);
        m.write_truth(v)?;
        Ok(m)
    }

    fn step(&mut self, v: &mut Values, until: f64) -> Result<(), String> {
        self.apply_inputs(v);
        let use_ranges = v.boolean(vr::USE_RANGES);
        self.stepper.step_to(
            until,
            |m| use_ranges || !matches!(m.kind, auvnav_model::MeasurementKind::SlantRange { .. }),
            |_, _| {},
        );
        // Every finite sample is published, fused or not; the navigator counts rejections
        // (a non-finite one is never published: outputs are never NaN). Within a step the
        // latest sample of each channel is the one the outputs hold.
        for m in self.stepper.measurements() {
            if m.kind.is_finite() {
                self.vrs.ch.write(v, m, self.t0)?;
            }
        }
        self.write_truth(v)
    }
}
