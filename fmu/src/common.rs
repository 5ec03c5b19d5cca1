//! Parameters and outputs both models share: scenario selection, filter mode, estimates.

use std::path::Path;

use auvnav_model::nav::{Estimate, FilterMode};
use auvnav_model::scenario::Scenario;

use auvnav_model::state::NAMES;

use crate::channels::Channels;
use crate::error::ModelError;
use crate::table::{BoolVar, IntVar, RealVar, RealVec, Role, StrVar, Table, Values};

/// Units of the 12 state components.
pub const STATE_UNITS: [&str; 12] = [
    "m", "m", "m", "rad", "rad", "rad", "m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s",
];

/// Adds 12 state Reals named `<prefix>.<x..r>`.
pub fn add_state(
    t: &mut Table,
    prefix: &str,
    role: Role,
    start: Option<f64>,
    what: &str,
) -> RealVec<12> {
    t.reals(role, start, |i| {
        (
            format!("{prefix}.{}", NAMES[i]),
            Some(STATE_UNITS[i]),
            format!("{what} {}", NAMES[i]),
        )
    })
}

/// Value references of the estimate outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EstimateVars {
    /// est.x .. est.r.
    pub est: RealVec<12>,
    /// est.sigma.x .. est.sigma.r.
    pub sigma: RealVec<12>,
    /// health.accepted.
    pub accepted: IntVar,
    /// health.rejected.
    pub rejected: IntVar,
}

impl EstimateVars {
    /// Adds est.*, est.sigma.*, health.* outputs.
    pub fn add(t: &mut Table) -> Self {
        let est = add_state(t, "est", Role::Output, None, "navigation estimate of");
        let sigma = add_state(
            t,
            "est.sigma",
            Role::Output,
            None,
            "standard deviation (sqrt of P diagonal) of",
        );
        let accepted = t.integer(
            "health.accepted",
            Role::Output,
            None,
            "measurements fused so far",
        );
        let rejected = t.integer(
            "health.rejected",
            Role::Output,
            None,
            "measurements rejected so far (gate, non-finite, out of order)",
        );
        EstimateVars {
            est,
            sigma,
            accepted,
            rejected,
        }
    }

    /// Writes an estimate; a non-finite one is refused (outputs are never NaN) and nothing
    /// is written.
    pub fn write(&self, v: &mut Values, e: &Estimate) -> Result<(), ModelError> {
        // the 24 values' finiteness and-ed without an early exit (one test, no branch per
        // value; the chained iterator's early exit was ≈ 80 instructions a step)
        let p = &e.covariance;
        let d: [f64; 12] = std::array::from_fn(|i| p[(i, i)]);
        let mut finite = true;
        for (x, di) in e.state.iter().zip(&d) {
            finite &= x.is_finite() & di.is_finite();
        }
        if !finite {
            return Err(ModelError::NotFinite {
                what: "navigator estimate",
                t: e.t,
            });
        }
        v.set(self.est, e.state);
        // Never NaN: a (numerically) negative variance reads as 0.
        v.set(self.sigma, d.map(|p| p.max(0.0).sqrt()).into());
        v.set(self.accepted, e.health.accepted.min(i32::MAX as u64) as i32);
        v.set(self.rejected, e.health.rejected.min(i32::MAX as u64) as i32);
        Ok(())
    }
}

/// Outputs for consistency checks: the position covariance off-diagonals, the range NIS
/// accumulated over the run and the navigator's divergence verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct HealthVars {
    /// est.cov.xy, est.cov.xz, est.cov.yz.
    pub cov: RealVec<3>,
    /// health.nis.sum: sum of the NIS of every range update so far.
    pub nis_sum: RealVar,
    /// health.nis.count: range updates so far.
    pub nis_count: IntVar,
    /// health.diverging.
    pub diverging: BoolVar,
}

/// Range-update NIS accumulated by a model (kept in its FMU state).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NisSum {
    /// Sum of the NIS values.
    pub sum: f64,
    /// Their number.
    pub count: u64,
}

impl NisSum {
    /// Adds a push result: a fused slant range with an update counts.
    pub fn add(&mut self, r: &Result<auvnav_model::nav::Fused, auvnav_model::nav::Rejection>) {
        if let Ok(f) = r {
            if f.channel == auvnav_model::Channel::SlantRange {
                if let Some(nis) = f.nis.filter(|x| x.is_finite()) {
                    self.sum += nis;
                    self.count += 1;
                }
            }
        }
    }
}

impl HealthVars {
    /// Adds the outputs (at the end of a table, so no other value reference moves).
    pub fn add(t: &mut Table) -> Self {
        let cov = t.reals(Role::Output, None, |i| {
            let c = ["xy", "xz", "yz"][i];
            (
                format!("est.cov.{c}"),
                Some("m2"),
                format!("position covariance P[{c}] of the estimate"),
            )
        });
        let nis_sum = t.real(
            "health.nis.sum",
            Role::Output,
            None,
            None,
            "sum of the NIS of every slant-range update so far (mean = sum / count)",
        );
        let nis_count = t.integer(
            "health.nis.count",
            Role::Output,
            None,
            "slant-range updates so far",
        );
        let diverging = t.boolean(
            "health.diverging",
            Role::Output,
            None,
            "the navigator's divergence verdict (windowed NIS, runs of gated ranges)",
        );
        HealthVars {
            cov,
            nis_sum,
            nis_count,
            diverging,
        }
    }

    /// Writes them (a non-finite covariance element reads as 0: outputs are never NaN).
    pub fn write(&self, v: &mut Values, e: &Estimate, nis: &NisSum) {
        let p = &e.covariance;
        let fin = |x: f64| if x.is_finite() { x } else { 0.0 };
        v.set(
            self.cov,
            nalgebra::Vector3::new(fin(p[(0, 1)]), fin(p[(0, 2)]), fin(p[(1, 2)])),
        );
        v.set(self.nis_sum, nis.sum);
        v.set(self.nis_count, nis.count.min(i32::MAX as u64) as i32);
        v.set(self.diverging, e.health.diverging);
    }
}

/// The estimates of the filter's states beyond the 12 of [`EstimateVars`] that an importer
/// asks for most: the gyro bias (default mode's states, eq. 25's rate channel; zero in paper
/// mode, whose gyro has no bias model) and the vertical water velocity c_D (default mode's
/// `VERTICAL_CURRENT` state; zero while it is off, as in the shipped scenarios' default
/// tuning). Values only: [`Estimate`] carries no covariance of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BiasVars {
    /// est.bias.gyro.p, est.bias.gyro.q, est.bias.gyro.r.
    pub gyro: RealVec<3>,
    /// est.current.d.
    pub current_down: RealVar,
}

impl BiasVars {
    /// Adds the outputs (at the end of a table, so no other value reference moves).
    pub fn add(t: &mut Table) -> Self {
        let gyro = t.reals(Role::Output, None, |i| {
            let c = ["p", "q", "r"][i];
            (
                format!("est.bias.gyro.{c}"),
                Some("rad/s"),
                format!("estimated gyro bias on {c} (default mode; 0 in paper mode)"),
            )
        });
        let current_down = t.real(
            "est.current.d",
            Role::Output,
            Some("m/s"),
            None,
            "estimated vertical water velocity at the vehicle, NED down (default mode's c_D state; 0 while it is off)",
        );
        BiasVars { gyro, current_down }
    }

    /// Writes them (a non-finite value reads as 0: outputs are never NaN).
    pub fn write(&self, v: &mut Values, e: &Estimate) {
        let fin = |x: f64| if x.is_finite() { x } else { 0.0 };
        v.set(self.gyro, e.biases.angular_rate.map(fin));
        v.set(self.current_down, fin(e.biases.current.z));
    }
}

/// The scenario an FMU's parameters name: `scenario.name` (value reference `name`) with the
/// `scenario.set` TOML (`set`) merged over it and the `filter.mode` override (`mode`) applied.
/// Both FMUs initialise from it.
pub fn configured_scenario(
    v: &Values,
    name: StrVar,
    set: StrVar,
    mode: StrVar,
    resources: Option<&Path>,
) -> Result<Scenario, ModelError> {
    let mut scenario = load_scenario(v.string(name), v.string(set), resources)?;
    apply_mode(&mut scenario, v.string(mode))?;
    Ok(scenario)
}

/// Resolves the `scenario` parameter (`paper`, `field`, a file in the FMU's resources/ with
/// or without `.toml`, or a path) and merges the `scenario.set` TOML over it, so any scenario
/// key (sensor noise levels, rates, filter tuning) can be set from the importer; the
/// scenario's own validation then names any bad key.
pub fn load_scenario(
    name: &str,
    set: &str,
    resources: Option<&Path>,
) -> Result<Scenario, ModelError> {
    let text = scenario_text(name, resources)?;
    if set.trim().is_empty() {
        return Scenario::from_toml_str(&text).map_err(|source| ModelError::Scenario {
            with_set: false,
            source,
        });
    }
    let mut base: toml::Table =
        toml::from_str(&text).map_err(|source| ModelError::ScenarioToml {
            name: name.to_string(),
            source,
        })?;
    let over: toml::Table = toml::from_str(set).map_err(ModelError::SetNotToml)?;
    merge(&mut base, over);
    let merged = toml::to_string(&base).map_err(ModelError::SetWrite)?;
    Scenario::from_toml_str(&merged).map_err(|source| ModelError::Scenario {
        with_set: true,
        source,
    })
}

fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

fn scenario_text(name: &str, resources: Option<&Path>) -> Result<String, ModelError> {
    match name {
        "paper" => return Ok(auvnav_model::scenario::PAPER_TOML.to_string()),
        "field" => return Ok(auvnav_model::scenario::FIELD_TOML.to_string()),
        _ => {}
    }
    let mut tried = Vec::new();
    let mut cands = Vec::new();
    if let Some(r) = resources {
        cands.push(r.join(name));
        cands.push(r.join(format!("{name}.toml")));
    }
    cands.push(Path::new(name).to_path_buf());
    for c in cands {
        if c.is_file() {
            return std::fs::read_to_string(&c).map_err(|source| ModelError::ScenarioRead {
                path: c.display().to_string(),
                source,
            });
        }
        tried.push(c.display().to_string());
    }
    Err(ModelError::ScenarioNotFound {
        name: name.to_string(),
        tried,
    })
}

/// Adds the `scenario.set` parameter.
pub fn add_scenario_set(t: &mut Table) -> StrVar {
    t.string(
        "scenario.set",
        Role::Fixed,
        Some(""),
        "TOML merged over the scenario, e.g. `sensors.dvl.sigma = 0.02` (noise levels, rates, filter tuning)",
    )
}

/// The variables both models' tables end with, in this order: the scenario's parameter set
/// (`scenario.set`), the estimate, the sensor channels (the filter's inputs, the mission's
/// outputs: `channels`), the health outputs and the biases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SharedVars {
    /// `scenario.set`.
    pub set: StrVar,
    /// `est.*` (the 12 states, their σ).
    pub est: EstimateVars,
    /// The sensor channels.
    pub ch: Channels,
    /// The consistency outputs.
    pub health: HealthVars,
    /// The bias estimates.
    pub bias: BiasVars,
}

impl SharedVars {
    /// Adds them to `t`, the channels with role `channels`.
    pub fn add(t: &mut Table, channels: Role) -> Self {
        Self {
            set: add_scenario_set(t),
            est: EstimateVars::add(t),
            ch: Channels::add(t, channels),
            health: HealthVars::add(t),
            bias: BiasVars::add(t),
        }
    }

    /// Writes the estimate `e`, its health (with the range NIS `nis`) and its biases.
    #[inline]
    pub fn write_estimate(
        &self,
        v: &mut Values,
        e: &Estimate,
        nis: &NisSum,
    ) -> Result<(), ModelError> {
        self.est.write(v, e)?;
        self.health.write(v, e, nis);
        self.bias.write(v, e);
        Ok(())
    }
}

/// Applies the `filter.mode` parameter to the scenario's filter configuration.
pub fn apply_mode(s: &mut Scenario, mode: &str) -> Result<(), ModelError> {
    s.filter.mode = match mode {
        "scenario" | "" => return Ok(()),
        "paper" => FilterMode::Paper,
        "tight" => FilterMode::Tight,
        m => return Err(ModelError::FilterMode(m.to_string())),
    };
    Ok(())
}
