//! Scenarios as data: every parameter of a mission lives in one TOML file under
//! `model/scenarios/`.
//!
//! CONTRACT: [`Scenario`] with at least the fields below, [`Scenario::from_toml_str`],
//! [`Scenario::load`], [`Scenario::paper`], [`Scenario::field`], [`ScenarioError`] naming the
//! offending key. Unknown keys and out-of-range values are rejected.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::buoy::BuoyConfig;
use crate::controller::ControllerConfig;
use crate::disturbance::DisturbanceConfig;
use crate::nav::config::NavConfig;
use crate::sensors::SensorsConfig;
use crate::state::State12;
use crate::validate::{self, ConfigError};
use crate::vehicle::VehicleParams;

mod tuning;

/// The paper scenario of section 4, shipped with the crate.
pub const PAPER_TOML: &str = include_str!("../scenarios/paper.toml");
/// The realistic-acoustics field scenario, shipped with the crate.
pub const FIELD_TOML: &str = include_str!("../scenarios/field.toml");
/// field.toml flown by a fleet: each seed's truth draws its model mismatch from the prior the
/// filter is told (`[disturbance.mismatch] draw = "per-seed"`), field.toml otherwise.
pub const FIELD_FLEET_TOML: &str = include_str!("../scenarios/field-fleet.toml");
/// A one-hour lawnmower survey over 400 × 400 m with drifting buoys (waypoints).
pub const SURVEY_TOML: &str = include_str!("../scenarios/survey.toml");
/// The paper mission flown by a disturbed truth (gusts, thrust noise, model mismatch).
pub const PAPER_DISTURBED_TOML: &str = include_str!("../scenarios/paper-disturbed.toml");

/// A complete mission description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Human-readable name.
    pub name: String,
    /// Mission duration, s.
    pub duration: f64,
    /// Internal integration step of the truth (RK4), s; the gust and the currents' slow
    /// variation are held on its half steps (see [`crate::disturbance`]). Sensor rates may not
    /// exceed 1/step. Default 0.02 s, the default control period: every sensor of Table 6
    /// samples on that grid, and against 16 sub-steps the truth's position moves by at most
    /// 1.1e-6 m over 300 s in paper, paper-disturbed and field (`sim::tests::truth_step_converges`;
    /// survey.toml takes 0.01 s for its cross current, 5.5e-6 m).
    #[serde(default = "default_step")]
    pub step: f64,
    /// Rate at which the waypoint controller runs, Hz (its codes are held in between, as on
    /// a real autopilot). At most 1/step; default 50 Hz, the IMU rate of Table 6.
    #[serde(default = "default_control_rate")]
    pub control_rate: f64,
    /// Geodetic origin of the local NED frame (`[origin]`).
    #[serde(default)]
    pub origin: Origin,
    /// Vehicle parameters (`[vehicle]`).
    #[serde(default)]
    pub vehicle: VehicleParams,
    /// Waypoint controller (`[controller]`).
    #[serde(default)]
    pub controller: ControllerConfig,
    /// Start and target of the mission (`[mission]`).
    pub mission: MissionConfig,
    /// Water currents (`[current]`).
    pub current: CurrentConfig,
    /// The surface buoys (`[[buoys]]`, at least two).
    pub buoys: Vec<BuoyConfig>,
    /// Sensor channels (`[sensors.*]`).
    #[serde(default)]
    pub sensors: SensorsConfig,
    /// Navigation filter tuning (`[filter]`).
    #[serde(default)]
    pub filter: NavConfig,
    /// Physical disturbances of the truth (`[disturbance]`; absent: none).
    #[serde(default)]
    pub disturbance: DisturbanceConfig,
}

pub(crate) fn default_step() -> f64 {
    0.02
}

fn default_control_rate() -> f64 {
    50.0
}

/// Geodetic origin of the local NED frame; default: the paper's field-trial site (§5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
}

impl Default for Origin {
    fn default() -> Self {
        Self {
            lat_deg: 44.58,
            lon_deg: 33.46,
        }
    }
}

/// Section 4: "the MMT-300 moves to a predetermined point", starting at rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionConfig {
    /// Start position, NED m (the vehicle starts at rest, level).
    #[serde(default)]
    pub start: [f64; 3],
    /// Initial heading ψ0, rad.
    #[serde(default)]
    pub heading: f64,
    /// Target point, north and east, m.
    pub target: [f64; 2],
    /// Target depth, m (positive down).
    pub depth: f64,
    /// Waypoints [north, east, depth] (m) flown through in order before the target (a survey);
    /// empty: straight to the target (the paper's mission).
    #[serde(default)]
    pub waypoints: Vec<[f64; 3]>,
}

/// Currents: the surface current drives the buoys (section 4); the vehicle feels
/// `at_vehicle` (none in the paper). Both vary slowly about their means, by `variation`:
///
/// - `"sinusoid"` (the default, the paper-reproduction scenarios'): both are scaled by the
///   deterministic f(t) = 1 + A·sin(2πt/T) (`variation_amplitude` A, `variation_period` T);
/// - `"gauss-markov"`: each current is c(t) = c̄ + δ(t), c̄ the configured value and δ a
///   random first-order Gauss–Markov process per horizontal axis (north, east; the down
///   component stays c̄'s), stationary σ_δ = `variation_sigma`·|c̄| (|c̄| the current's
///   horizontal speed: still water stays still) and correlation time `variation_tau`, each
///   current and axis independent (`sim::current_variation` has the exact discrete model).
///
/// A sinusoid of known phase is a schedule an estimator could be told; the Gauss–Markov
/// variation is a random process no estimator knows in advance (the survey's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentConfig {
    /// Surface current, NED m/s.
    pub surface: [f64; 3],
    /// Current at the vehicle's depth, NED m/s (absent: still water, as in the paper).
    #[serde(default)]
    pub at_vehicle: Option<[f64; 3]>,
    /// The kind of slow variation (default `"sinusoid"`).
    #[serde(default)]
    pub variation: CurrentVariation,
    /// Relative amplitude A of the sinusoidal variation, in [0, 1] (`"sinusoid"` only).
    #[serde(default)]
    pub variation_amplitude: f64,
    /// Period T of the sinusoidal variation, s (ignored by `"gauss-markov"`).
    #[serde(default = "default_period")]
    pub variation_period: f64,
    /// Stationary σ of the Gauss–Markov variation per horizontal axis, as a **fraction of
    /// the current's horizontal speed** |c̄| (so σ_δ = `variation_sigma`·|c̄| m/s), in [0, 1]
    /// (`"gauss-markov"` only; 0: no variation).
    #[serde(default)]
    pub variation_sigma: f64,
    /// Correlation time τ of the Gauss–Markov variation, s (> 0 when `variation_sigma` > 0;
    /// `"gauss-markov"` only).
    #[serde(default)]
    pub variation_tau: f64,
}

/// The kind of the currents' slow variation (`[current] variation`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurrentVariation {
    /// Deterministic: both currents scaled by 1 + A·sin(2πt/T).
    #[default]
    Sinusoid,
    /// Random: c̄ + δ(t), δ Gauss–Markov per horizontal axis.
    GaussMarkov,
}

fn default_period() -> f64 {
    600.0
}

impl CurrentConfig {
    /// The sinusoidal variation's factor 1 + A·sin(2πt/T) at time `t` (1 for a Gauss–Markov
    /// variation, whose A is 0).
    pub fn factor(&self, t: f64) -> f64 {
        if self.variation_amplitude == 0.0 {
            1.0
        } else {
            1.0 + self.variation_amplitude
                * (2.0 * std::f64::consts::PI * t / self.variation_period).sin()
        }
    }

    /// The current at the vehicle, NED m/s, before the variation.
    pub fn at_vehicle(&self) -> Vector3<f64> {
        self.at_vehicle.map_or_else(Vector3::zeros, Vector3::from)
    }

    /// True when the currents carry a Gauss–Markov variation of non-zero σ.
    pub fn gauss_markov(&self) -> bool {
        self.variation == CurrentVariation::GaussMarkov && self.variation_sigma > 0.0
    }

    /// Stationary σ_δ (m/s, per horizontal axis) of the Gauss–Markov variation of the
    /// current `c` (NED m/s): `variation_sigma`·|c̄| (0 without a Gauss–Markov variation).
    pub fn gauss_markov_sigma(&self, c: &Vector3<f64>) -> f64 {
        if self.gauss_markov() {
            self.variation_sigma * c.x.hypot(c.y)
        } else {
            0.0
        }
    }

    /// Checks the `[current]` section, naming the key (`current.variation_sigma`).
    fn validate(&self) -> Result<(), ConfigError> {
        for (k, v) in self.surface.iter().enumerate() {
            validate::finite(&format!("current.surface[{k}]"), *v)?;
        }
        if let Some(c) = self.at_vehicle {
            for (k, v) in c.iter().enumerate() {
                validate::finite(&format!("current.at_vehicle[{k}]"), *v)?;
            }
        }
        validate::within(
            "current.variation_amplitude",
            self.variation_amplitude,
            0.0,
            1.0,
        )?;
        validate::positive("current.variation_period", self.variation_period)?;
        validate::within("current.variation_sigma", self.variation_sigma, 0.0, 1.0)?;
        validate::tau(
            "current.variation_tau",
            self.variation_tau,
            self.variation_sigma,
        )?;
        let only = |key: &str, v: f64, kind: &str| {
            if v == 0.0 {
                Ok(())
            } else {
                Err(ConfigError::new(
                    format!("current.{key}"),
                    v,
                    format!("applies to variation = \"{kind}\" only"),
                ))
            }
        };
        match self.variation {
            CurrentVariation::Sinusoid => {
                only("variation_sigma", self.variation_sigma, "gauss-markov")?;
                only("variation_tau", self.variation_tau, "gauss-markov")
            }
            CurrentVariation::GaussMarkov => {
                only("variation_amplitude", self.variation_amplitude, "sinusoid")
            }
        }
    }
}

/// Why a scenario was rejected; always names the key.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// TOML syntax, unknown or missing key, or a value of the wrong type.
    #[error("scenario: {}", parse_message(.key, .line, .message))]
    Parse {
        /// Key path where the parser points (`sensors.dvl.rate`, `buoys[0].outages[0]`),
        /// when it points at a key or a value.
        key: Option<String>,
        /// 1-based line, when the parser gives a position.
        line: Option<usize>,
        /// The parser's message.
        message: String,
    },
    /// A value outside its allowed range; its key is the dotted path from the top of the
    /// file, e.g. `sensors.dvl.rate` or `filter.gate_sigma`.
    #[error("scenario: {0}")]
    Invalid(#[from] ConfigError),
    /// The file could not be read.
    #[error("scenario file {path}: {source}")]
    Io {
        /// Path tried.
        path: String,
        /// Underlying error.
        source: std::io::Error,
    },
}

impl Scenario {
    /// Parses and validates a scenario.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        let s: Scenario = toml::from_str(text).map_err(|e| parse_error(text, &e))?;
        s.validate()?;
        Ok(s)
    }

    /// Reads, parses and validates a scenario file.
    pub fn load(path: &std::path::Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml_str(&text)
    }

    /// The paper scenario (section 4).
    pub fn paper() -> Self {
        Self::from_toml_str(PAPER_TOML).expect("shipped paper.toml is valid")
    }

    /// The field scenario (realistic acoustics).
    pub fn field() -> Self {
        Self::from_toml_str(FIELD_TOML).expect("shipped field.toml is valid")
    }

    /// The field scenario flown by a fleet (`field-fleet.toml`): each seed's truth its own
    /// vehicle, drawn from the filter's prior ([`Self::truth_mismatch`]).
    pub fn field_fleet() -> Self {
        Self::from_toml_str(FIELD_FLEET_TOML).expect("shipped field-fleet.toml is valid")
    }

    /// The paper mission with a disturbed truth (`paper-disturbed.toml`).
    pub fn paper_disturbed() -> Self {
        Self::from_toml_str(PAPER_DISTURBED_TOML).expect("shipped paper-disturbed.toml is valid")
    }

    /// The survey scenario (`survey.toml`).
    pub fn survey() -> Self {
        Self::from_toml_str(SURVEY_TOML).expect("shipped survey.toml is valid")
    }

    /// The initial state x0: at rest and level at the start point, heading ψ0.
    pub fn initial_state(&self) -> State12 {
        let mut x = State12::zeros();
        x[0] = self.mission.start[0];
        x[1] = self.mission.start[1];
        x[2] = self.mission.start[2];
        x[5] = self.mission.heading;
        x
    }

    /// Seed `seed`'s truth mismatch factors: `[disturbance.mismatch]` as listed with `draw =
    /// "fixed"` (the default), each seed's own draw k_i = 1 + |1 − k_i|·w_i with `draw =
    /// "per-seed"` (w_i standard normals on [`crate::disturbance::MISMATCH_STREAM`], in the order
    /// thrust, damping, added mass, mass; `ParameterMismatch::drawn`). The simulator builds the
    /// truth's vehicle from these and the truth's PCRLB evaluates its Jacobians at them; the
    /// filter's tuning reads the listed factors (their |1 − k| is its prior σ) and never these.
    pub fn truth_mismatch(&self, seed: u64) -> crate::disturbance::ParameterMismatch {
        let m = &self.disturbance.mismatch;
        let mut rng = crate::sensors::rng(seed, crate::disturbance::MISMATCH_STREAM);
        let w: [f64; 4] = std::array::from_fn(|_| crate::normal::standard_normal(&mut rng));
        m.drawn(w)
    }

    /// The mission's target point, NED m.
    pub fn target(&self) -> Vector3<f64> {
        Vector3::new(
            self.mission.target[0],
            self.mission.target[1],
            self.mission.depth,
        )
    }

    /// Checks every value; the first offending one is reported with its dotted key.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        validate::positive("duration", self.duration)?;
        // [vehicle], [controller], [filter] and [disturbance] validate themselves and name the key.
        self.vehicle.validate()?;
        self.controller.validate()?;
        self.filter.validate().map_err(|e| e.in_section("filter"))?;
        self.disturbance.validate()?;
        validate::within("step", self.step, 1e-6, 1.0)?;
        if self.duration / self.step > 1e10 {
            return Err(ConfigError::new(
                "duration",
                self.duration,
                format!("more than 1e10 steps of {} s", self.step),
            )
            .into());
        }
        validate::positive("control_rate", self.control_rate)?;
        validate::within("origin.lat_deg", self.origin.lat_deg, -90.0, 90.0)?;
        validate::within("origin.lon_deg", self.origin.lon_deg, -180.0, 180.0)?;
        for (k, v) in self.mission.start.iter().enumerate() {
            validate::finite(&format!("mission.start[{k}]"), *v)?;
        }
        validate::finite("mission.heading", self.mission.heading)?;
        for (k, v) in self.mission.target.iter().enumerate() {
            validate::finite(&format!("mission.target[{k}]"), *v)?;
        }
        validate::non_negative("mission.depth", self.mission.depth)?;
        for (i, w) in self.mission.waypoints.iter().enumerate() {
            for (k, v) in w.iter().enumerate() {
                validate::finite(&format!("mission.waypoints[{i}][{k}]"), *v)?;
            }
            validate::non_negative(&format!("mission.waypoints[{i}][2]"), w[2])?;
        }
        self.current.validate()?;
        if self.buoys.len() < 2 {
            return Err(ConfigError {
                key: "buoys".into(),
                value: format!("{} buoy(s)", self.buoys.len()),
                reason: "the two-range fix needs at least two buoys".into(),
            }
            .into());
        }
        for (i, b) in self.buoys.iter().enumerate() {
            b.validate(i)?;
        }
        self.sensors.validate()?;
        let s = &self.sensors;
        let max_rate = 1.0 / self.step * (1.0 + 1e-9);
        for (key, rate) in [
            ("sensors.imu_velocity.rate", s.imu_velocity.rate),
            ("sensors.attitude.rate", s.attitude.rate),
            ("sensors.angular_rate.rate", s.angular_rate.rate),
            ("sensors.dvl.rate", s.dvl.rate),
            ("sensors.depth.rate", s.depth.rate),
            ("sensors.range.rate", s.range.rate),
            ("sensors.buoy_fix.rate", s.buoy_fix.rate),
            ("sensors.thruster_codes.rate", s.thruster_codes.rate),
            ("control_rate", self.control_rate),
        ] {
            if rate > max_rate {
                return Err(ConfigError::new(
                    key,
                    rate,
                    format!("above the internal rate 1/step = {} Hz", 1.0 / self.step),
                )
                .into());
            }
        }
        Ok(())
    }
}

/// A parse error that names the key path where toml points: an unknown field inside
/// `[sensors.dvl]` becomes `sensors.dvl.foo`, a wrong type in the second element of
/// `mission.start` becomes `mission.start[1]`, one in the first `outages` window of the first
/// `[[buoys]]` becomes `buoys[0].outages[0]`.
fn parse_error(text: &str, e: &toml::de::Error) -> ScenarioError {
    let message = e.message().trim().to_string();
    let Some(span) = e.span() else {
        return ScenarioError::Parse {
            key: None,
            line: None,
            message,
        };
    };
    let start = span.start.min(text.len());
    let line = text[..start].matches('\n').count() + 1;
    // A type error or an unknown key comes from a document that parsed: walk its spans.
    let key = toml::de::DeTable::parse(text)
        .ok()
        .and_then(|doc| table_path(doc.get_ref(), &span))
        .filter(|k| !k.is_empty());
    ScenarioError::Parse {
        key,
        line: Some(line),
        message,
    }
}

fn contains(outer: &std::ops::Range<usize>, inner: &std::ops::Range<usize>) -> bool {
    outer.start <= inner.start && inner.end <= outer.end && outer.start < outer.end
}

/// The key path, within `table`, of the deepest key or value whose span holds `span`.
fn table_path(table: &toml::de::DeTable<'_>, span: &std::ops::Range<usize>) -> Option<String> {
    for (key, value) in table.iter() {
        let name = key.get_ref();
        if contains(&key.span(), span) {
            return Some(name.to_string());
        }
        if let Some(inner) = value_path(value.get_ref(), span) {
            let sep = if inner.starts_with('[') || inner.is_empty() {
                ""
            } else {
                "."
            };
            return Some(format!("{name}{sep}{inner}"));
        }
        if contains(&value.span(), span) {
            return Some(name.to_string());
        }
    }
    None
}

/// As [`table_path`], below a value: `.key` for a table, `[i]` for an array element.
fn value_path(value: &toml::de::DeValue<'_>, span: &std::ops::Range<usize>) -> Option<String> {
    match value {
        toml::de::DeValue::Table(t) => table_path(t, span),
        toml::de::DeValue::Array(items) => {
            items
                .iter()
                .enumerate()
                .find_map(|(i, item)| match value_path(item.get_ref(), span) {
                    Some(inner) if inner.starts_with('[') => Some(format!("[{i}]{inner}")),
                    Some(inner) => Some(format!("[{i}].{inner}")),
                    None if contains(&item.span(), span) => Some(format!("[{i}]")),
                    None => None,
                })
        }
        _ => None,
    }
}

/// The one-line form of a parse error: "`key` (line N): message".
fn parse_message(key: &Option<String>, line: &Option<usize>, message: &str) -> String {
    match (key, line) {
        (Some(k), Some(l)) => format!("`{k}` (line {l}): {message}"),
        (None, Some(l)) => format!("line {l}: {message}"),
        (Some(k), None) => format!("`{k}`: {message}"),
        (None, None) => message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn invalid_key(text: &str) -> (String, String) {
        match Scenario::from_toml_str(text) {
            Err(ScenarioError::Invalid(ConfigError { key, value, .. })) => (key, value),
            other => panic!("expected Invalid, got {other:?}"),
        }
    }

    /// `[disturbance.mismatch] draw`: "fixed" gives every seed the listed factors, "per-seed"
    /// each seed its own draw from N(1, (1 − listed)²) — reproducible per seed, with the
    /// prior's mean and σ over many seeds — and the filter's tuning is the same either way.
    #[test]
    fn the_truths_mismatch_is_listed_or_drawn_per_seed() {
        use crate::disturbance::MismatchDraw;
        let mut fixed = Scenario::field();
        fixed.disturbance.mismatch.draw = MismatchDraw::Fixed;
        let listed = fixed.disturbance.mismatch.clone();
        for seed in [1, 2, 1000] {
            assert_eq!(fixed.truth_mismatch(seed), listed);
        }
        let mut drawn = fixed.clone();
        drawn.disturbance.mismatch.draw = MismatchDraw::PerSeed;
        assert_eq!(drawn.truth_mismatch(7), drawn.truth_mismatch(7));
        assert_ne!(drawn.truth_mismatch(7), drawn.truth_mismatch(8));
        let sigma = listed.deviations().map(f64::abs);
        let n = 4000;
        let (mut m1, mut m2) = ([0.0; 4], [0.0; 4]);
        for seed in 1..=n {
            let d = drawn.truth_mismatch(seed).deviations();
            for i in 0..4 {
                m1[i] += d[i] / n as f64;
                m2[i] += d[i] * d[i] / n as f64;
            }
        }
        for i in 0..4 {
            // 4 standard errors of the mean and of the mean square
            let se = sigma[i] / (n as f64).sqrt();
            assert!(m1[i].abs() < 4.0 * se, "factor {i}: mean {}", m1[i]);
            let v = sigma[i] * sigma[i];
            assert!(
                (m2[i] - v).abs() < 4.0 * v * (2.0 / n as f64).sqrt(),
                "factor {i}: mean square {} against {v}",
                m2[i]
            );
        }
        assert_eq!(NavConfig::tuned_for(&drawn), NavConfig::tuned_for(&fixed));
    }

    /// field-fleet.toml is field.toml line for line but its header, its name and `draw =
    /// "per-seed"`, so the two scenarios differ only in which vehicle each seed flies.
    #[test]
    fn field_fleet_is_field_with_the_truth_drawn_per_seed() {
        use crate::disturbance::MismatchDraw;
        let (field, fleet) = (Scenario::field(), Scenario::field_fleet());
        assert_eq!(fleet.name, "field-fleet");
        assert_eq!(field.disturbance.mismatch.draw, MismatchDraw::Fixed);
        assert_eq!(fleet.disturbance.mismatch.draw, MismatchDraw::PerSeed);
        let mut same = fleet.clone();
        same.name = field.name.clone();
        same.disturbance.mismatch.draw = MismatchDraw::Fixed;
        assert_eq!(same, field);
        let keep = |t: &'static str| -> Vec<&'static str> {
            t.lines()
                .filter(|l| !l.starts_with("name = ") && !l.starts_with("draw = "))
                .collect()
        };
        let lines = keep(FIELD_FLEET_TOML);
        let start = lines
            .iter()
            .position(|l| l.starts_with("# The paper mission"))
            .expect("field.toml's header");
        assert_eq!(lines[start..], keep(FIELD_TOML)[..]);
        assert_ne!(fleet.truth_mismatch(1), field.truth_mismatch(1));
        assert_eq!(NavConfig::tuned_for(&fleet), NavConfig::tuned_for(&field));
    }

    fn parse_msg(text: &str) -> String {
        match Scenario::from_toml_str(text) {
            Err(e @ ScenarioError::Parse { .. }) => e.to_string(),
            other => panic!("expected Parse, got {other:?}"),
        }
    }

    #[test]
    fn shipped_scenarios_parse_and_validate() {
        for s in [Scenario::paper(), Scenario::field()] {
            s.validate().unwrap();
            assert!(s.duration >= 300.0);
            assert!(s.buoys.len() >= 2);
            // section 4: target ~100 m away, depth 10–20 m
            let d = s.target().norm();
            assert!((80.0..=120.0).contains(&d), "target distance {d}");
            assert!((10.0..=20.0).contains(&s.mission.depth));
            let b = Vector3::from(s.buoys[0].position) - Vector3::from(s.buoys[1].position);
            assert!((80.0..=120.0).contains(&b.norm()), "baseline {}", b.norm());
            let c = Vector3::from(s.current.surface).norm();
            assert!((0.1..=0.3).contains(&c), "current {c}");
            assert_eq!(s.initial_state(), State12::zeros());
        }
        let p = Scenario::paper();
        assert_eq!(p.sensors.range.sigma, 0.01); // Table 2
        assert!(p.buoys.iter().all(|b| b.fix_sigma <= 0.05)); // RTK-grade
        assert_eq!(p.sensors.imu_velocity.rate, 50.0); // Table 6
        assert_eq!(p.sensors.dvl.rate, 25.0);
        assert_eq!(p.sensors.depth.rate, 50.0);
        assert_eq!(p.sensors.range.rate, 1.0);
        let f = Scenario::field();
        assert_eq!(f.sensors.range.sigma, 0.1);
        assert_eq!(f.sensors.range.sound_speed_sigma, 0.001);
        assert_eq!(f.sensors.range.outlier_probability, 0.02);
        assert!(f.buoys.iter().all(|b| b.fix_sigma == 1.5));
        let outage: f64 = f
            .buoys
            .iter()
            .flat_map(|b| b.outages.iter().map(|w| w[1] - w[0]))
            .sum();
        assert_eq!(outage, 60.0);
    }

    /// A scenario written back to TOML (e.g. the effective scenario of a run) reads back equal.
    #[test]
    fn toml_round_trip() {
        for s in [
            Scenario::paper(),
            Scenario::field(),
            Scenario::paper_disturbed(),
        ] {
            let text = toml::to_string(&s).unwrap();
            assert_eq!(Scenario::from_toml_str(&text).unwrap(), s);
        }
    }

    #[test]
    fn defaults_fill_optional_sections() {
        let s = Scenario::from_toml_str(MINIMAL).unwrap();
        assert_eq!(s.step, 0.02);
        assert_eq!(s.origin, Origin::default());
        assert_eq!(s.origin.lat_deg, 44.58);
        assert_eq!(s.sensors, SensorsConfig::default());
        assert_eq!(s.current.at_vehicle(), Vector3::zeros());
    }

    /// A valid scenario with only the required keys, for the rejection tests to perturb.
    pub(crate) const MINIMAL: &str = r#"
name = "minimal"
duration = 10.0
[mission]
target = [50.0, 0.0]
depth = 10.0
[current]
surface = [0.1, 0.0, 0.0]
[[buoys]]
position = [0.0, 30.0, 0.0]
walk_sigma = 0.0
fix_sigma = 0.02
[[buoys]]
position = [60.0, 30.0, 0.0]
walk_sigma = 0.0
fix_sigma = 0.02
"#;

    const DVL: &str = "\n[sensors.dvl]\nrate = RATE\nsigma = 0.02\nheave = true\n";

    #[test]
    fn negative_or_zero_rate_names_the_key() {
        for rate in ["-25.0", "0.0"] {
            let text = format!("{MINIMAL}{}", DVL.replace("RATE", rate));
            let (key, value) = invalid_key(&text);
            assert_eq!(key, "sensors.dvl.rate");
            assert_eq!(value, rate);
        }
        // above the internal rate
        let (key, _) = invalid_key(&format!("{MINIMAL}{}", DVL.replace("RATE", "1000.0")));
        assert_eq!(key, "sensors.dvl.rate");
    }

    #[test]
    fn nan_and_inf_name_the_key() {
        let (key, value) = invalid_key(&format!("{MINIMAL}{}", DVL.replace("RATE", "nan")));
        assert_eq!(key, "sensors.dvl.rate");
        assert_eq!(value, "NaN");
        let (key, _) = invalid_key(&MINIMAL.replace("duration = 10.0", "duration = inf"));
        assert_eq!(key, "duration");
        let (key, _) = invalid_key(
            &MINIMAL.replace("fix_sigma = 0.02\n[[buoys]]", "fix_sigma = nan\n[[buoys]]"),
        );
        assert_eq!(key, "buoys[0].fix_sigma");
        let (key, _) = invalid_key(&MINIMAL.replace("[0.1, 0.0, 0.0]", "[0.1, -nan, 0.0]"));
        assert_eq!(key, "current.surface[1]");
    }

    #[test]
    fn negative_sigma_and_bad_probability_name_the_key() {
        let text = format!("{MINIMAL}\n[sensors.depth]\nrate = 50.0\nsigma = -0.1\n");
        assert_eq!(invalid_key(&text).0, "sensors.depth.sigma");
        let range = "\n[sensors.range]\nrate = 1.0\nsigma = 0.1\nbias_sigma = 0.05\nbias_tau = 60.0\nsound_speed_sigma = 0.001\nsound_speed_tau = 600.0\noutlier_probability = 1.5\noutlier_magnitude = 5.0\ndropout_probability = 0.0\n";
        assert_eq!(
            invalid_key(&format!("{MINIMAL}{range}")).0,
            "sensors.range.outlier_probability"
        );
        let zero_tau = range
            .replace("outlier_probability = 1.5", "outlier_probability = 0.0")
            .replace("bias_tau = 60.0", "bias_tau = 0.0");
        assert_eq!(
            invalid_key(&format!("{MINIMAL}{zero_tau}")).0,
            "sensors.range.bias_tau"
        );
        let text = MINIMAL.replace(
            "walk_sigma = 0.0\nfix_sigma = 0.02\n[[buoys]]",
            "walk_sigma = -1.0\nfix_sigma = 0.02\n[[buoys]]",
        );
        assert_eq!(invalid_key(&text).0, "buoys[0].walk_sigma");
    }

    #[test]
    fn bad_filter_tuning_is_rejected_with_its_key() {
        let text = format!("{MINIMAL}\n[filter]\ngate_sigma = -5.0\n");
        let (key, value) = invalid_key(&text);
        assert_eq!(key, "filter.gate_sigma");
        assert_eq!(value, "-5.0");
    }

    #[test]
    fn fewer_than_two_buoys_is_rejected() {
        let one = &MINIMAL[..MINIMAL.rfind("[[buoys]]").unwrap()];
        let (key, value) = invalid_key(one);
        assert_eq!(key, "buoys");
        assert!(value.starts_with('1'), "{value}");
        let err = Scenario::from_toml_str(one).unwrap_err().to_string();
        assert!(err.contains("`buoys`"), "{err}");
    }

    #[test]
    fn unknown_keys_are_named() {
        let msg = parse_msg(&format!(
            "{MINIMAL}{}",
            DVL.replace("RATE", "25.0")
                .replace("heave", "rate_hz = 3\nheave")
        ));
        assert!(msg.contains("`sensors.dvl.rate_hz`"), "{msg}");
        let msg =
            parse_msg(&MINIMAL.replace("duration = 10.0", "duration = 10.0\ndurration = 5.0"));
        assert!(msg.contains("durration"), "{msg}");
        let msg = parse_msg(&MINIMAL.replace("depth = 10.0", "depth = 10.0\nspeed = 1.0"));
        assert!(msg.contains("`mission.speed`"), "{msg}");
        let msg = parse_msg(&format!("{MINIMAL}\n[sensor.dvl]\nrate = 1.0\n"));
        assert!(msg.contains("sensor"), "{msg}");
        // a missing required key is named too
        let msg = parse_msg(&MINIMAL.replace("depth = 10.0\n", ""));
        assert!(msg.contains("depth"), "{msg}");
    }

    fn parse_key(text: &str) -> Option<String> {
        match Scenario::from_toml_str(text) {
            Err(ScenarioError::Parse { key, .. }) => key,
            other => panic!("expected Parse, got {other:?}"),
        }
    }

    /// A value of the wrong type is reported at its real key path: in a nested table, an
    /// array element, an array of tables and an array inside one.
    #[test]
    fn type_errors_name_the_key_path() {
        let at = MINIMAL.replace(
            "surface = [0.1, 0.0, 0.0]",
            "surface = [0.1, 0.0, 0.0]\nat_vehicle = 0.3",
        );
        assert_eq!(parse_key(&at).as_deref(), Some("current.at_vehicle"));
        let flat = MINIMAL.replace(
            "fix_sigma = 0.02\n[[buoys]]",
            "fix_sigma = 0.02\noutages = [120.0, 180.0]\n[[buoys]]",
        );
        assert_eq!(parse_key(&flat).as_deref(), Some("buoys[0].outages[0]"));
        let second = format!("{MINIMAL}outages = [[10.0, 20.0], [30.0, \"late\"]]\n");
        assert_eq!(
            parse_key(&second).as_deref(),
            Some("buoys[1].outages[1][1]")
        );
        let buoy = MINIMAL.replacen("walk_sigma = 0.0", "walk_sigma = \"slow\"", 2);
        let buoy = buoy.replacen("walk_sigma = \"slow\"", "walk_sigma = 0.0", 1);
        assert_eq!(parse_key(&buoy).as_deref(), Some("buoys[1].walk_sigma"));
        let dvl = format!("{MINIMAL}{}", DVL.replace("RATE", "\"fast\""));
        assert_eq!(parse_key(&dvl).as_deref(), Some("sensors.dvl.rate"));
        let start = MINIMAL.replace("[mission]\n", "[mission]\nstart = [0.0, \"x\", 0.0]\n");
        assert_eq!(parse_key(&start).as_deref(), Some("mission.start[1]"));
        let inline = MINIMAL.replace(
            "[mission]\ntarget = [50.0, 0.0]\ndepth = 10.0\n",
            "mission = { target = [50.0, 0.0], depth = true }\n",
        );
        assert_eq!(parse_key(&inline).as_deref(), Some("mission.depth"));
        let msg = Scenario::from_toml_str(&flat).unwrap_err().to_string();
        assert!(
            msg.starts_with("scenario: `buoys[0].outages[0]` (line "),
            "{msg}"
        );
    }

    #[test]
    fn vehicle_and_controller_sections_are_validated() {
        let text = format!("{MINIMAL}\n[vehicle]\nmass = -150.0\n");
        let (key, value) = invalid_key(&text);
        assert_eq!(key, "vehicle.mass");
        assert_eq!(value, "-150.0");
        let text = format!("{MINIMAL}\n[vehicle]\nmass = nan\n");
        assert_eq!(invalid_key(&text).0, "vehicle.mass");
        let text = format!("{MINIMAL}\n[controller]\nheading_kp = -1.0\n");
        assert_eq!(invalid_key(&text).0, "controller.heading_kp");
        let msg = parse_msg(&format!("{MINIMAL}\n[vehicle]\nmas = 1.0\n"));
        assert!(msg.contains("`vehicle.mas`"), "{msg}");
    }

    #[test]
    fn disturbance_section_is_optional_and_validated() {
        let s = Scenario::from_toml_str(MINIMAL).unwrap();
        assert!(s.disturbance.is_none());
        assert!(Scenario::paper().disturbance.is_none());
        let text = format!(
            "{MINIMAL}\n[disturbance.gust]\nsigma_horizontal = 0.05\ntau_horizontal = -1.0\n"
        );
        let (key, value) = invalid_key(&text);
        assert_eq!(key, "disturbance.gust.tau_horizontal");
        assert_eq!(value, "-1.0");
        let text = format!("{MINIMAL}\n[disturbance.mismatch]\nmass = 9.0\n");
        assert_eq!(invalid_key(&text).0, "disturbance.mismatch.mass");
        let msg = parse_msg(&format!("{MINIMAL}\n[disturbance.thrust]\nsigma = 0.1\n"));
        assert!(msg.contains("`disturbance.thrust.sigma`"), "{msg}");
    }

    /// `[current] variation`: the survey's Gauss–Markov keys parse, round-trip and are
    /// validated; a key of the other kind is rejected by name.
    #[test]
    fn current_variation_keys_are_validated() {
        let s = Scenario::survey();
        assert_eq!(s.current.variation, CurrentVariation::GaussMarkov);
        assert!(s.current.gauss_markov());
        assert_eq!(s.current.variation_amplitude, 0.0);
        let sigma = s
            .current
            .gauss_markov_sigma(&Vector3::from(s.current.surface));
        assert!((sigma - 0.2 * 0.02f64.hypot(0.03)).abs() < 1e-15, "{sigma}");
        assert_eq!(
            Scenario::paper().current.variation,
            CurrentVariation::Sinusoid
        );
        assert!(!Scenario::paper().current.gauss_markov());
        let text = toml::to_string(&s).unwrap();
        assert_eq!(Scenario::from_toml_str(&text).unwrap(), s);
        let gm = |extra: &str| {
            MINIMAL.replace(
                "surface = [0.1, 0.0, 0.0]",
                &format!("surface = [0.1, 0.0, 0.0]\nvariation = \"gauss-markov\"\n{extra}"),
            )
        };
        let ok = Scenario::from_toml_str(&gm("variation_sigma = 0.1\nvariation_tau = 300.0"));
        assert!(ok.unwrap().current.gauss_markov());
        for (extra, key) in [
            (
                "variation_sigma = 0.1\nvariation_tau = 0.0",
                "current.variation_tau",
            ),
            (
                "variation_sigma = -0.1\nvariation_tau = 9.0",
                "current.variation_sigma",
            ),
            (
                "variation_sigma = 1.5\nvariation_tau = 9.0",
                "current.variation_sigma",
            ),
            (
                "variation_sigma = 0.1\nvariation_tau = nan",
                "current.variation_tau",
            ),
            ("variation_amplitude = 0.2", "current.variation_amplitude"),
        ] {
            assert_eq!(invalid_key(&gm(extra)).0, key, "{extra}");
        }
        let sine = MINIMAL.replace(
            "surface = [0.1, 0.0, 0.0]",
            "surface = [0.1, 0.0, 0.0]\nvariation_sigma = 0.1\nvariation_tau = 300.0",
        );
        let err = Scenario::from_toml_str(&sine).unwrap_err().to_string();
        assert!(
            err.contains("`current.variation_sigma`") && err.contains("gauss-markov"),
            "{err}"
        );
        let msg = parse_msg(&MINIMAL.replace(
            "surface = [0.1, 0.0, 0.0]",
            "surface = [0.1, 0.0, 0.0]\nvariation = \"random\"",
        ));
        assert!(msg.contains("`current.variation`"), "{msg}");
    }

    #[test]
    fn outage_window_must_be_ordered() {
        let text = MINIMAL.replace(
            "fix_sigma = 0.02\n[[buoys]]",
            "fix_sigma = 0.02\noutages = [[50.0, 40.0]]\n[[buoys]]",
        );
        assert_eq!(invalid_key(&text).0, "buoys[0].outages[0]");
    }
}
