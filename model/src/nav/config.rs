//! The `[filter]` section of a scenario: mode, sensor noise models the filter assumes, process
//! noise, gating and re-initialisation. Defaults describe the paper scenario's sensors; use
//! [`NavConfig::tuned_for`] to copy them from a scenario's sensor models.
//!
//! Plain data: this module imports only the crate's leaf modules, so the scenario (which holds a
//! `NavConfig` as its `[filter]`) sits above it while the filter itself does not know scenarios.
//! What reads a whole scenario (`tuned_for`, `both_modes`) lives in the scenario layer.

use serde::{Deserialize, Serialize};

use crate::validate::ConfigError;

/// Largest number of buoys the navigator tracks (fixed-size health arrays, no allocation).
pub const MAX_BUOYS: usize = 8;

/// Which filter design runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FilterMode {
    /// The article's loosely coupled design: two-circle fix + MRC velocity → 12-D measurement,
    /// C = I, P0 = I, Q = 0, R of eq. (37).
    Paper,
    /// Tightly coupled: each slant range fused as a gated scalar update, Q > 0, bias states.
    #[default]
    Tight,
}

/// Which process model predicts the state between measurements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ProcessKind {
    /// The vehicle model of eq. (6) driven by the known thruster codes (`ThrusterCodes`).
    #[default]
    Vehicle,
    /// η̇ = J(η)ν, ν̇ = 0: for sources without thruster codes (and for tests that must not
    /// depend on the vehicle model).
    ConstantVelocity,
}

/// Filter tuning (`[filter]` of the scenario TOML). Every σ is a standard deviation in SI
/// units; τ are Gauss–Markov time constants in s; `q_*` are white-noise spectral densities.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NavConfig {
    /// Filter design.
    pub mode: FilterMode,
    /// Process model.
    pub process: ProcessKind,
    /// Number of buoys (ranges to an index ≥ this are rejected as unknown), ≤ [`MAX_BUOYS`].
    pub buoys: usize,

    /// IMU velocity channel white noise, m/s (eq. 24).
    pub sigma_imu_velocity: f64,
    /// IMU velocity Gauss–Markov bias σ, m/s.
    pub imu_bias_sigma: f64,
    /// IMU velocity bias time constant, s.
    pub imu_bias_tau: f64,
    /// DVL white noise per axis, m/s (eq. 27).
    pub sigma_dvl: f64,
    /// Pressure-depth white noise, m (eq. 26).
    pub sigma_depth: f64,
    /// Attitude channel white noise, rad (eq. 25).
    pub sigma_attitude: f64,
    /// Attitude Gauss–Markov bias σ, rad.
    pub attitude_bias_sigma: f64,
    /// Attitude bias time constant, s.
    pub attitude_bias_tau: f64,
    /// Angular-rate channel white noise, rad/s.
    pub sigma_rate: f64,
    /// Angular-rate (gyro) Gauss–Markov bias σ, rad/s: three default-mode states (p, q, r),
    /// a departure from the paper, whose gyro has no bias model (`tight` module docs).
    pub rate_bias_sigma: f64,
    /// Angular-rate bias time constant, s.
    pub rate_bias_tau: f64,
    /// Slant-range white noise, m.
    pub sigma_range: f64,
    /// Relative range (sound-speed) Gauss–Markov bias σ, dimensionless (0.001 = 0.1 %).
    pub range_scale_sigma: f64,
    /// Range scale bias time constant, s.
    pub range_scale_tau: f64,
    /// Additive slant-range Gauss–Markov bias σ, m (eq. 28), modelled as a state per buoy.
    pub range_bias_sigma: f64,
    /// Additive range bias time constant, s.
    pub range_bias_tau: f64,
    /// Water current at the vehicle (north, east states): stationary σ per axis, m/s; 0
    /// keeps the current at zero as the paper does.
    pub current_sigma: f64,
    /// Current time constant, s.
    pub current_tau: f64,
    /// Vertical (down) water velocity at the vehicle, a default-mode Gauss–Markov state
    /// (`tight::VERTICAL_CURRENT`, a departure from the paper, whose current is horizontal
    /// and not estimated): stationary σ, m/s. 0 (the default) switches the state off: it
    /// stays at zero and the filter is the one without it. A vertical water velocity that no
    /// state carries is white process noise on w; the default `q_velocity` (10⁻³ m²/s³)
    /// covers a σ 0.01 m/s, τ 10 s one (driving noise 2σ²/τ = 2·10⁻⁵) fifty times over, so a
    /// configuration without a vertical-current model needs none. `tuned_for` takes it from
    /// the scenario's vertical gust.
    pub vertical_current_sigma: f64,
    /// Vertical water velocity time constant, s.
    pub vertical_current_tau: f64,
    /// Correlation time of the stabilizers' linearisation remainder, s (the default mode's
    /// process noise from the fin term's |u_r|, `tight::filter_fin_remainder`, a departure from the
    /// paper): the remainder follows the relative surge speed u_r, which in a station hold is
    /// the horizontal gust, so `tuned_for` takes the gust's time constant. 0 (the default)
    /// switches the remainder off.
    pub fin_remainder_tau: f64,
    /// The model-mismatch factors [thrust, damping, added mass, mass] as default-mode
    /// random-constant states (`tight::MISMATCH`, [`nav::mismatch`](super::mismatch); a
    /// departure from the paper, whose model is exact): their prior σ about 1 (fractions).
    /// 0 (the default) switches a factor off: it stays at 1, uncoupled, and the filter is the
    /// one without it. `tuned_for` takes |1 − factor| of the scenario's
    /// `[disturbance.mismatch]` — the magnitude of the model's uncertainty, not the truth's
    /// signed value, which the filter is not told.
    pub mismatch_sigma: [f64; 4],
    /// Noise of the broadcast buoy positions (GPS fixes and the positions in the pings), m
    /// per horizontal axis.
    pub sigma_buoy_position: f64,
    /// Random walk of the buoys on top of their drift, m/√s per horizontal axis (default
    /// mode: the process noise of the buoy position states).
    pub buoy_walk_sigma: f64,
    /// Surface current that drives the buoys (default-mode states): stationary σ per axis,
    /// m/s.
    pub surface_current_sigma: f64,
    /// Surface current time constant, s.
    pub surface_current_tau: f64,
    /// Oldest reception time of a slant range the navigator still fuses, s before the filter
    /// time (a range that arrives late is fused with the vehicle's position at reception from
    /// a short history of the filter's own dead reckoning); older ranges are out of order.
    pub range_delay_horizon: f64,
    /// Window of the divergence monitor's mean NIS, s.
    pub health_window: f64,
    /// The divergence monitor flags the solution when the mean NIS per degree of freedom
    /// over `health_window` exceeds this (1 for a consistent filter).
    pub divergence_nis: f64,

    /// Process noise on position, m²/s (unmodelled drift).
    pub q_position: f64,
    /// Process noise on the Euler angles, rad²/s (`tuned_for` gives the measured model floor:
    /// the kinematics of eq. 2 are exact, and the gyro's bias is a state).
    pub q_attitude: f64,
    /// Process noise on the body linear velocity, m²/s³ (unmodelled forces, current).
    pub q_velocity: f64,
    /// Process noise on the body angular rates, rad²/s³.
    pub q_rate: f64,
    /// Relative process noise per body axis u, v, w: axis i gets `q_velocity · q_velocity_axes[i]`
    /// (surge, sway and heave differ: their added masses and disturbances differ). [1, 1, 1]
    /// is one `q_velocity` on every axis.
    pub q_velocity_axes: [f64; 3],
    /// Relative process noise per body rate p, q, r: axis i gets `q_rate · q_rate_axes[i]`.
    pub q_rate_axes: [f64; 3],
    /// Initial variance of every navigation state in the default mode (the x̂0 noise of
    /// eq. 37 read as a variance: N(0, 0.05) means σ = √0.05 ≈ 0.224).
    pub init_variance: f64,

    /// χ² innovation gate, in standard deviations of a scalar (5: ArduPilot/PX4 default).
    pub gate_sigma: f64,
    /// Consecutive rejected ranges that trigger a position re-initialisation from a fix.
    pub reinit_after: u32,
    /// Longest gap between the two ranges of one two-circle fix, s.
    pub pair_window: f64,
    /// A buoy unheard for longer than this marks the solution degraded, s.
    pub stale_range: f64,
    /// Thruster codes older than this are no longer the known input, s. The prediction keeps
    /// the last codes' τ (a zero-order hold) as its mean, but its process noise on ν becomes
    /// that of an unknown command (`nav::process_noise::ProcessNoise::expire`): the vehicle
    /// may have been sent anything since. Without it a sensor blackout (codes lost with
    /// everything else) was predicted as if the vehicle still followed its last codes, and
    /// the estimate stayed 3 m off after it (`tests/python/test_bridge_e2e.py`, the silent
    /// sensor source; `model/tests/sensor_blackout.rs`). Every shipped scenario samples the
    /// codes with the IMU at 50 Hz: 0.5 s is 25 missed samples, which jitter never reaches.
    pub input_timeout: f64,
    /// Longest single prediction step, s (longer gaps are sub-stepped).
    pub max_step: f64,
    /// Period at which the hydrodynamic block of the process Jacobian is refreshed, s.
    pub jacobian_period: f64,

    /// Paper mode: P0 diagonal (eq. 37: 1).
    pub paper_p0: f64,
    /// Paper mode: R of eq. (37) for [x y z φ θ ψ u v w p q r].
    pub paper_r: [f64; 12],

    /// Default mode: the process noise on ν from the commanded thrust
    /// ([`nav::process_noise`](super::process_noise)), per prediction step; off by default, and
    /// then (or while no thruster codes have arrived) `q_velocity`/`q_rate` apply as given.
    /// [`NavConfig::tuned_for`](crate::scenario) fills it from the scenario's `[disturbance]`.
    pub command_noise: CommandNoise,
}

/// The constant parts of the process noise from the commanded thrust (`[filter.command_noise]`;
/// the derivation is in [`nav::process_noise`](super::process_noise) and
/// `scenario::tuning::command_noise`). Per axis arrays are [u, v, w, p, q, r].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct CommandNoise {
    /// Whether the per-step model replaces the constant `q_velocity`/`q_rate` (which stay
    /// the bound for a filter without thruster codes).
    pub enabled: bool,
    /// Thrust noise per thruster as a fraction of its commanded force, σ_f.
    pub thrust_sigma_fraction: f64,
    /// Thrust noise per thruster in newtons, σ_N.
    pub thrust_sigma_newton: f64,
    /// Rate at which the thrust noise is drawn and held (the control rate f_c), Hz.
    pub control_rate: f64,
    /// |1 − thrust factor| of the model mismatch: the relative error of every thrust.
    pub thrust_error: f64,
    /// |1 − damping factor|: the relative error of every damping term D(ν)ν.
    pub damping_error: f64,
    /// Bound on |M_truth − M_model| per diagonal entry (kg, kg·m²).
    pub mass_error: [f64; 6],
    /// Bound on the error of the Coriolis coefficients of eq. (16) for a diagonal M, the
    /// differences [m₃ − m₂, m₁ − m₃, m₂ − m₁, m₆ − m₅, m₄ − m₆, m₅ − m₄].
    pub coriolis_error: [f64; 6],
    /// Bound on the error of eq. (17)'s constant factors [w − b, x, y, z moment coefficient].
    pub restoring_error: [f64; 4],
    /// Cube root of the white-noise PSD of the measurements of each axis' velocity (the lag
    /// term, `scenario::tuning::lag_covering_psd`); 0: no mismatch lag term on that axis.
    pub lag_measurement_cbrt: [f64; 6],
    /// The input-independent part per axis (the floors and the gust), m²/s³ and rad²/s³.
    pub base: [f64; 6],
    /// A lower bound per axis, applied last (zero as tuned: the estimated current's floor
    /// on u, v, w it held is now the drag's derived remainder, `nav::process_noise`).
    pub lower: [f64; 6],
    /// Heave gets at least the surge's value (a DVL without w; `scenario::tuning`).
    pub heave_at_least_surge: bool,
    /// Stationary σ of the water velocity at the vehicle that no state carries, per body
    /// axis [u, v, w] (m/s; the vertical gust, and the horizontal one when the current is
    /// not estimated): it acts on ν̇ through the model's ∂ν̇/∂ν₁ (a water velocity δ changes
    /// ν_r by −δ), a slowly varying acceleration error |∂ν̇_i/∂ν_j|·σ_j on axis i.
    pub water_sigma: [f64; 3],
    /// The fraction per axis of the model mismatch's terms that the white lag term still
    /// covers when the mismatch factors are filter states (`mismatch_sigma`,
    /// [`nav::mismatch`](super::mismatch)): their first-order model would leave M⁻¹ΔM times
    /// the mismatch's acceleration, |ΔM_ii|/M_ii on axis i of a diagonal M; their mean to all
    /// orders, carried through the Heun step, leaves a tenth of that at most, so
    /// `scenario::tuning::command_noise` gives zero. `None` (the default): all of it, the
    /// factors not being states.
    pub mismatch_residual: Option<[f64; 6]>,
}

impl CommandNoise {
    /// Checks every value: finite and ≥ 0, a positive control rate when enabled.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let scalars = [
            (
                "command_noise.thrust_sigma_fraction",
                self.thrust_sigma_fraction,
            ),
            (
                "command_noise.thrust_sigma_newton",
                self.thrust_sigma_newton,
            ),
            ("command_noise.control_rate", self.control_rate),
            ("command_noise.thrust_error", self.thrust_error),
            ("command_noise.damping_error", self.damping_error),
        ];
        for (key, v) in scalars {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ConfigError::new(key, v, "must be finite and >= 0"));
            }
        }
        if self.enabled && !(self.control_rate > 0.0) {
            return Err(ConfigError::new(
                "command_noise.control_rate",
                self.control_rate,
                "must be > 0 when enabled",
            ));
        }
        let arrays: [(&'static str, &[f64]); 7] = [
            ("command_noise.mass_error", &self.mass_error),
            ("command_noise.coriolis_error", &self.coriolis_error),
            ("command_noise.restoring_error", &self.restoring_error),
            (
                "command_noise.lag_measurement_cbrt",
                &self.lag_measurement_cbrt,
            ),
            ("command_noise.base", &self.base),
            ("command_noise.lower", &self.lower),
            ("command_noise.water_sigma", &self.water_sigma),
        ];
        for (key, a) in arrays {
            if let Some(v) = a.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(ConfigError::new(
                    key,
                    v,
                    "every entry must be finite and >= 0",
                ));
            }
        }
        Ok(())
    }
}

impl Default for NavConfig {
    fn default() -> Self {
        Self {
            mode: FilterMode::Tight,
            process: ProcessKind::Vehicle,
            buoys: 2,
            sigma_imu_velocity: 0.05,
            imu_bias_sigma: 0.02,
            imu_bias_tau: 1000.0,
            sigma_dvl: 0.01,
            sigma_depth: 0.05,
            sigma_attitude: 0.01,
            attitude_bias_sigma: 0.005,
            attitude_bias_tau: 500.0,
            sigma_rate: 0.005,
            rate_bias_sigma: 0.001,
            rate_bias_tau: 500.0,
            sigma_range: 0.01,
            range_scale_sigma: 1e-4,
            range_scale_tau: 600.0,
            range_bias_sigma: 0.01,
            range_bias_tau: 300.0,
            current_sigma: 0.3,
            current_tau: 1800.0,
            vertical_current_sigma: 0.0,
            vertical_current_tau: 10.0,
            fin_remainder_tau: 0.0,
            mismatch_sigma: [0.0; 4],
            sigma_buoy_position: 0.02,
            buoy_walk_sigma: 0.01,
            surface_current_sigma: 0.3,
            surface_current_tau: 3600.0,
            range_delay_horizon: 1.0,
            health_window: 10.0,
            divergence_nis: 4.0,
            q_position: 1e-6,
            q_attitude: 1e-6,
            q_velocity: 1e-3,
            q_rate: 1e-3,
            q_velocity_axes: [1.0; 3],
            q_rate_axes: [1.0; 3],
            init_variance: 0.05,
            gate_sigma: 5.0,
            reinit_after: 5,
            pair_window: 0.5,
            stale_range: 5.0,
            input_timeout: 0.5,
            max_step: 0.05,
            jacobian_period: 0.1,
            paper_p0: 1.0,
            paper_r: [
                0.8, 0.8, 0.102, 0.15, 0.15, 0.15, 0.25, 0.25, 0.35, 0.14, 0.14, 0.14,
            ],
            command_noise: CommandNoise::default(),
        }
    }
}

impl NavConfig {
    /// White-noise spectral density on u, v, w (m²/s³) and on p, q, r (rad²/s³): the scalar
    /// `q_velocity`, `q_rate` times their per-axis factors.
    pub fn body_process_noise(&self) -> ([f64; 3], [f64; 3]) {
        (
            self.q_velocity_axes.map(|a| a * self.q_velocity),
            self.q_rate_axes.map(|a| a * self.q_rate),
        )
    }

    /// [`NavConfig::body_process_noise`] as one PSD on ν = [u v w p q r], the order of the
    /// per-step process noise (`nav::process_noise`) that falls back to it.
    pub fn body_process_noise_nu(&self) -> [f64; 6] {
        let (a, b) = self.body_process_noise();
        [a[0], a[1], a[2], b[0], b[1], b[2]]
    }

    /// Checks every value; on failure names the offending key as written in `[filter]`
    /// (`gate_sigma`, not `filter.gate_sigma`), the value and what is allowed.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.buoys < 1 || self.buoys > MAX_BUOYS {
            return Err(ConfigError::new(
                "buoys",
                self.buoys,
                format!("must be in 1..={MAX_BUOYS}"),
            ));
        }
        let positive: [(&'static str, f64); 20] = [
            ("current_tau", self.current_tau),
            ("vertical_current_tau", self.vertical_current_tau),
            ("surface_current_tau", self.surface_current_tau),
            ("health_window", self.health_window),
            ("divergence_nis", self.divergence_nis),
            ("sigma_imu_velocity", self.sigma_imu_velocity),
            ("imu_bias_tau", self.imu_bias_tau),
            ("sigma_dvl", self.sigma_dvl),
            ("sigma_depth", self.sigma_depth),
            ("sigma_attitude", self.sigma_attitude),
            ("attitude_bias_tau", self.attitude_bias_tau),
            ("sigma_rate", self.sigma_rate),
            ("rate_bias_tau", self.rate_bias_tau),
            ("sigma_range", self.sigma_range),
            ("range_scale_tau", self.range_scale_tau),
            ("range_bias_tau", self.range_bias_tau),
            ("init_variance", self.init_variance),
            ("gate_sigma", self.gate_sigma),
            ("max_step", self.max_step),
            ("paper_p0", self.paper_p0),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(key, v, "must be finite and > 0"));
            }
        }
        let non_negative: [(&'static str, f64); 19] = [
            ("buoy_walk_sigma", self.buoy_walk_sigma),
            ("surface_current_sigma", self.surface_current_sigma),
            ("range_delay_horizon", self.range_delay_horizon),
            ("current_sigma", self.current_sigma),
            ("vertical_current_sigma", self.vertical_current_sigma),
            ("fin_remainder_tau", self.fin_remainder_tau),
            ("imu_bias_sigma", self.imu_bias_sigma),
            ("attitude_bias_sigma", self.attitude_bias_sigma),
            ("rate_bias_sigma", self.rate_bias_sigma),
            ("range_scale_sigma", self.range_scale_sigma),
            ("range_bias_sigma", self.range_bias_sigma),
            ("sigma_buoy_position", self.sigma_buoy_position),
            ("q_position", self.q_position),
            ("q_attitude", self.q_attitude),
            ("q_velocity", self.q_velocity),
            ("q_rate", self.q_rate),
            ("pair_window", self.pair_window),
            ("stale_range", self.stale_range),
            ("jacobian_period", self.jacobian_period),
        ];
        for (key, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ConfigError::new(key, v, "must be finite and >= 0"));
            }
        }
        if !(self.input_timeout.is_finite() && self.input_timeout > 0.0) {
            return Err(ConfigError::new(
                "input_timeout",
                self.input_timeout,
                "must be finite and > 0",
            ));
        }
        if self.reinit_after == 0 {
            return Err(ConfigError::new("reinit_after", 0, "must be >= 1"));
        }
        for (key, axes) in [
            ("q_velocity_axes", self.q_velocity_axes),
            ("q_rate_axes", self.q_rate_axes),
        ] {
            if let Some(v) = axes.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(ConfigError::new(
                    key,
                    v,
                    "every entry must be finite and >= 0",
                ));
            }
        }
        if let Some(v) = self
            .mismatch_sigma
            .iter()
            .find(|v| !(v.is_finite() && **v >= 0.0))
        {
            return Err(ConfigError::new(
                "mismatch_sigma",
                v,
                "every entry must be finite and >= 0",
            ));
        }
        if let Some(v) = self.paper_r.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(ConfigError::new(
                "paper_r",
                v,
                "every entry must be finite and > 0",
            ));
        }
        self.command_noise.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_name_their_key() {
        assert!(NavConfig::default().validate().is_ok());
        let c = NavConfig {
            sigma_dvl: -1.0,
            ..NavConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "sigma_dvl");
        let c = NavConfig {
            buoys: 0,
            ..NavConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "buoys");
        let c = NavConfig {
            q_velocity: f64::NAN,
            ..NavConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "q_velocity");
    }

    #[test]
    fn per_axis_process_noise_scales_each_axis_and_validates() {
        let c = NavConfig {
            q_velocity: 2e-3,
            q_velocity_axes: [1.0, 0.5, 0.0],
            q_rate: 1e-4,
            q_rate_axes: [0.1, 1.0, 2.0],
            ..NavConfig::default()
        };
        assert!(c.validate().is_ok());
        let (v, w) = c.body_process_noise();
        assert_eq!(v, [2e-3, 1e-3, 0.0]);
        assert_eq!(w, [1e-5, 1e-4, 2e-4]);
        // the default is one q on every axis
        let d = NavConfig::default();
        assert_eq!(d.body_process_noise().0, [d.q_velocity; 3]);
        let bad = NavConfig {
            q_rate_axes: [1.0, -1.0, 1.0],
            ..NavConfig::default()
        };
        assert_eq!(bad.validate().unwrap_err().key, "q_rate_axes");
        let c: NavConfig = toml::from_str("q_velocity_axes = [1.0, 0.1, 0.2]").unwrap();
        assert_eq!(c.q_velocity_axes, [1.0, 0.1, 0.2]);
    }

    #[test]
    fn toml_section_rejects_unknown_keys() {
        let c: NavConfig = toml::from_str("mode = \"paper\"\nsigma_range = 0.1").unwrap();
        assert_eq!(c.mode, FilterMode::Paper);
        assert_eq!(c.sigma_range, 0.1);
        assert!(toml::from_str::<NavConfig>("sigma_rnage = 0.1").is_err());
    }
}
