//! Physical disturbances of the truth: the scenario's `[disturbance]` section.
//!
//! Plain data (a leaf: serde only), read by the simulator (which injects the disturbances into
//! the truth), by the filter's tuning (process noise from the disturbance model) and by the
//! truth's posterior Cramér–Rao bound. The default is *no disturbance*: a scenario without a
//! `[disturbance]` section (the paper's) runs exactly as before.
//!
//! ```toml
//! [disturbance.gust]          # turbulent current at the vehicle (NED), Gauss–Markov
//! sigma_horizontal = 0.03     # stationary σ of the north and east gust, m/s
//! tau_horizontal = 20.0       # its correlation time, s
//! sigma_vertical = 0.01       # stationary σ of the down gust, m/s
//! tau_vertical = 5.0          # its correlation time, s
//!
//! [disturbance.thrust]        # thrust noise, each of the six thrusters on its own draw
//! sigma_fraction = 0.03       # σ as a fraction of the thruster's commanded force
//! sigma_newton = 0.2          # σ in newtons, added to the fraction's noise
//!
//! [disturbance.mismatch]      # the truth's vehicle vs the model (filter, controller): factors
//! mass = 1.05                 # on the truth's mass m (rigid-body inertia and X_u̇ = −0.1·m)
//! added_mass = 1.1            # on the truth's ρ-derived added masses Y_v̇, Z_ẇ, M_q̇, N_ṙ
//! damping = 1.15              # on every damping term (C_D, C_L, rotational, stabilisers)
//! thrust = 0.95               # on every thruster's force
//! draw = "fixed"              # "fixed" (default): every seed's truth carries these factors;
//!                             # "per-seed": each seed's truth draws its own (below)
//! ```
//!
//! # The discrete-time noise model (exact; the truth is integrated on the grid t_n = n·h)
//!
//! **Gusts.** Each NED axis j carries a first-order Gauss–Markov velocity g_j (independent
//! axes; north and east share σ_h, τ_h, down has σ_v, τ_v), discretised exactly on the half
//! step h/2 of the truth's step h (the times s_k = k·h/2):
//!
//! ```text
//! g_j[k+1] = a_j·g_j[k] + σ_j·√(1 − a_j²)·w_j[k],   a_j = exp(−h/(2τ_j)),   w_j[k] ~ N(0, 1) iid
//! g_j[0] ~ N(0, σ_j²)                                (started stationary)
//! ```
//!
//! so Var g_j = σ_j² and E[g_j(k)·g_j(k+m)] = σ_j²·a_j^m = σ_j²·exp(−m·h/(2τ_j)). Over the RK4
//! step from t_n to t_{n+1} the current acting on the hull is held at v_c(t_n) + g(2n) over
//! its first half and at v_c(t_n + h/2) + g(2n + 1) over its second (v_c the scenario's
//! `[current] at_vehicle` with its slow variation; RK4's stages 1–2 take the first, 3–4 the
//! second, see `Vehicle::rk4_step_halves`), i.e. the gust is a zero-order hold on the
//! half-step grid. With the default h = 0.02 s that grid is 0.01 s, the truth step of earlier
//! versions: the same draws, so every seed keeps its gust realisation (the truth moved by at
//! most 7.4·10⁻⁶ m against the 0.01 s RK4, over survey's hour). Its continuous-time limit is
//! ġ = −g/τ + √(2σ²/τ)·ξ (power spectral density 2σ²/τ).
//!
//! **Thrust noise.** At each controller update k (t_k = k/f_c, f_c = `control_rate`) every
//! thruster i draws e_i(k) = σ_f·F_i·w_{i,1}(k) + σ_N·w_{i,2}(k) (F_i its commanded force,
//! w iid N(0, 1)); the force F_i + e_i(k) is held until the next update (the codes are held
//! too). The body-frame noise τ_e = T·e (T the unit-force allocation of eq. 8) is therefore
//! white from control period to control period, piecewise constant within one, with
//! covariance T·diag(σ_f²F_i² + σ_N²)·Tᵀ. As a continuous-time white force its PSD is that
//! covariance times 1/f_c. With `thruster_codes` overridden (an FMU input), the noise is drawn
//! at the same instants around the overriding codes.
//!
//! **Parameter mismatch.** The truth's vehicle is built from the scenario's `[vehicle]`
//! parameters with the factors applied; the filter and the controller keep the unscaled
//! parameters. A factor of exactly 1 changes nothing (bit for bit). The filter is told only
//! each factor's uncertainty, σ_i = |1 − k_i| of the listed k_i, as the prior N(1, σ_i²) of its
//! factor states (`scenario::tuning::mismatch_sigma`). With `draw`:
//!
//! - `"fixed"` (the default): every seed's truth carries the listed factors — a deterministic
//!   error, the same +1σ deviation in every run of a Monte Carlo, so the ensemble NEES is not
//!   an ensemble over the factors;
//! - `"per-seed"`: seed s's truth draws its factors from the prior the filter is told,
//!
//!   ```text
//!   k_i(s) = 1 + σ_i·w_i(s),   σ_i = |1 − listed k_i|,   w_i(s) ~ N(0, 1) iid
//!   ```
//!
//!   on an RNG stream of its own ([`MISMATCH_STREAM`]; the order thrust, damping, added mass,
//!   mass of [`ParameterMismatch::deviations`]), clamped to [`MISMATCH_RANGE`] (unreachable
//!   for σ_i < 0.15: 5σ). A factor listed as 1 stays 1. The truth's PCRLB then carries the
//!   four factors as random constants with that prior (`metrics::pcrlb`), as the filter does;
//!   with `"fixed"` it knows them (a deterministic input). `Scenario::truth_mismatch(seed)`
//!   returns a seed's factors (the simulator and the bound read them there).

use serde::{Deserialize, Serialize};

use crate::validate::{self, ConfigError};

/// The `[disturbance]` section: every disturbance of the truth (default: none).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DisturbanceConfig {
    /// Turbulent current at the vehicle (`[disturbance.gust]`).
    pub gust: GustConfig,
    /// Thrust noise per thruster (`[disturbance.thrust]`).
    pub thrust: ThrustNoiseConfig,
    /// Truth-only scale factors on the vehicle parameters (`[disturbance.mismatch]`).
    pub mismatch: ParameterMismatch,
}

/// Gauss–Markov gust added to the current at the vehicle, per NED axis (see the module docs
/// for the exact discrete-time model). σ = 0 switches an axis off.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GustConfig {
    /// Stationary σ of the north and of the east gust component (each), m/s.
    pub sigma_horizontal: f64,
    /// Correlation time of the horizontal components, s (> 0 when σ > 0).
    pub tau_horizontal: f64,
    /// Stationary σ of the down component, m/s.
    pub sigma_vertical: f64,
    /// Correlation time of the down component, s (> 0 when σ > 0).
    pub tau_vertical: f64,
}

/// Thrust noise, drawn independently for each thruster at every controller update and held
/// over the control period: e = σ_f·F·w₁ + σ_N·w₂ (F the commanded force).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThrustNoiseConfig {
    /// σ as a fraction of the commanded force (0.03 = 3 %).
    pub sigma_fraction: f64,
    /// σ in newtons, independent of the command.
    pub sigma_newton: f64,
}

/// How the truth's mismatch factors are chosen per seed (`[disturbance.mismatch] draw`; the
/// module docs give the distribution).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MismatchDraw {
    /// Every seed's truth carries the listed factors.
    #[default]
    Fixed,
    /// Each seed's truth draws k_i = 1 + |1 − listed k_i|·w_i, w_i ~ N(0, 1): the prior the
    /// filter is told.
    PerSeed,
}

/// RNG stream of the per-seed mismatch draw (the sensors use 1–6 and 1000–3999, the truth's
/// gust, thrust noise and current variation 4000–4002).
pub const MISMATCH_STREAM: u64 = 4003;

/// Scale factors applied to the truth's vehicle only (1 = the model is exact).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParameterMismatch {
    /// Factor on the mass m: rigid-body inertia (eqs. 12–13) and X_u̇ = −0.1·m (eq. 15).
    /// Buoyancy given as "mg" (the default) follows the mass, so the vehicle stays neutral.
    pub mass: f64,
    /// Factor on the ρ-derived added masses Y_v̇ = Z_ẇ, M_q̇ = N_ṙ (eq. 15).
    pub added_mass: f64,
    /// Factor on every damping term: axial and cross-flow drag (eq. 20), rotational damping,
    /// stabiliser lift.
    pub damping: f64,
    /// Factor on every thruster's force (eq. 11's scale).
    pub thrust: f64,
    /// The listed factors for every seed (`fixed`, the default) or each seed's own draw
    /// with σ_i = |1 − factor| (`per-seed`; module docs).
    pub draw: MismatchDraw,
}

impl Default for ParameterMismatch {
    fn default() -> Self {
        Self {
            mass: 1.0,
            added_mass: 1.0,
            damping: 1.0,
            thrust: 1.0,
            draw: MismatchDraw::Fixed,
        }
    }
}

impl ParameterMismatch {
    /// True when every factor is exactly 1 (the truth's vehicle is the model's, whatever
    /// `draw` says: a factor of 1 has σ = 0 and is never drawn away from 1).
    pub fn is_identity(&self) -> bool {
        [self.mass, self.added_mass, self.damping, self.thrust] == [1.0; 4]
    }

    /// The same factors in the order of [`Self::deviations`] (thrust, damping, added mass,
    /// mass), `draw` kept.
    pub fn with_factors(&self, k: [f64; 4]) -> Self {
        Self {
            thrust: k[0],
            damping: k[1],
            added_mass: k[2],
            mass: k[3],
            draw: self.draw,
        }
    }

    /// Seed `seed`'s truth factors from the standard normals `w` (the order of
    /// [`Self::deviations`]): the listed factors with `fixed`, 1 + |1 − k_i|·w_i clamped to
    /// [`MISMATCH_RANGE`] with `per-seed` (module docs). The result's `draw` is `fixed`: it is
    /// one truth's factors. `scenario::Scenario::truth_mismatch` draws `w` on
    /// [`MISMATCH_STREAM`].
    pub fn drawn(&self, w: [f64; 4]) -> Self {
        let fixed = Self {
            draw: MismatchDraw::Fixed,
            ..self.clone()
        };
        match self.draw {
            MismatchDraw::Fixed => fixed,
            MismatchDraw::PerSeed => {
                let (lo, hi) = MISMATCH_RANGE;
                let d = self.deviations();
                fixed.with_factors(std::array::from_fn(|i| {
                    if d[i] == 0.0 {
                        1.0
                    } else {
                        (1.0 + d[i].abs() * w[i]).clamp(lo, hi)
                    }
                }))
            }
        }
    }

    /// k − 1 per factor, in the order of the filter's factor states (thrust, damping, added
    /// mass, mass: `nav::tight`'s indices 33..37): the truth's deviation from the model that
    /// the tuning bounds by magnitude and the diagnostics compare the filter's columns with.
    pub fn deviations(&self) -> [f64; 4] {
        [self.thrust, self.damping, self.added_mass, self.mass].map(|k| k - 1.0)
    }
}

/// Smallest and largest allowed mismatch factor.
pub const MISMATCH_RANGE: (f64, f64) = (0.25, 4.0);

impl DisturbanceConfig {
    /// True when the section disturbs nothing (the default).
    pub fn is_none(&self) -> bool {
        self.gust.sigma_horizontal == 0.0
            && self.gust.sigma_vertical == 0.0
            && self.thrust.sigma_fraction == 0.0
            && self.thrust.sigma_newton == 0.0
            && self.mismatch.is_identity()
    }

    /// Checks every value. Returns the dotted scenario key (e.g. `disturbance.gust.tau_vertical`)
    /// and what is allowed.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let g = &self.gust;
        for (axis, sigma, tau) in [
            ("horizontal", g.sigma_horizontal, g.tau_horizontal),
            ("vertical", g.sigma_vertical, g.tau_vertical),
        ] {
            validate::non_negative(&format!("disturbance.gust.sigma_{axis}"), sigma)?;
            validate::tau(&format!("disturbance.gust.tau_{axis}"), tau, sigma)?;
        }
        for (key, v) in [
            ("thrust.sigma_fraction", self.thrust.sigma_fraction),
            ("thrust.sigma_newton", self.thrust.sigma_newton),
        ] {
            validate::non_negative(&format!("disturbance.{key}"), v)?;
        }
        let m = &self.mismatch;
        let (lo, hi) = MISMATCH_RANGE;
        for (key, v) in [
            ("mismatch.mass", m.mass),
            ("mismatch.added_mass", m.added_mass),
            ("mismatch.damping", m.damping),
            ("mismatch.thrust", m.thrust),
        ] {
            validate::within(&format!("disturbance.{key}"), v, lo, hi)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_no_disturbance_and_valid() {
        let d = DisturbanceConfig::default();
        assert!(d.is_none());
        assert!(d.mismatch.is_identity());
        d.validate().unwrap();
        // an empty section reads as the default
        let e: DisturbanceConfig = toml::from_str("").unwrap();
        assert_eq!(e, d);
    }

    #[test]
    fn documented_example_parses_and_every_bad_value_names_its_key() {
        let text = "[gust]\nsigma_horizontal = 0.03\ntau_horizontal = 20.0\nsigma_vertical = 0.01\ntau_vertical = 5.0\n[thrust]\nsigma_fraction = 0.03\nsigma_newton = 0.2\n[mismatch]\nmass = 1.05\nadded_mass = 1.1\ndamping = 1.15\nthrust = 0.95\n";
        let d: DisturbanceConfig = toml::from_str(text).unwrap();
        d.validate().unwrap();
        assert!(!d.is_none());
        assert_eq!(d.gust.tau_vertical, 5.0);
        assert_eq!(d.mismatch.thrust, 0.95);
        let key = |d: &DisturbanceConfig| d.validate().unwrap_err().key;
        let mut b = d.clone();
        b.gust.tau_horizontal = 0.0;
        assert_eq!(key(&b), "disturbance.gust.tau_horizontal");
        let mut b = d.clone();
        b.gust.sigma_vertical = -0.1;
        assert_eq!(key(&b), "disturbance.gust.sigma_vertical");
        let mut b = d.clone();
        b.gust.tau_vertical = f64::NAN;
        assert_eq!(key(&b), "disturbance.gust.tau_vertical");
        let mut b = d.clone();
        b.thrust.sigma_newton = f64::INFINITY;
        assert_eq!(key(&b), "disturbance.thrust.sigma_newton");
        let mut b = d.clone();
        b.mismatch.damping = 0.0;
        assert_eq!(key(&b), "disturbance.mismatch.damping");
        // a zero σ needs no time constant
        let mut b = DisturbanceConfig::default();
        b.gust.tau_vertical = 0.0;
        b.validate().unwrap();
        assert!(toml::from_str::<DisturbanceConfig>("[gust]\nsigma = 1.0\n").is_err());
        assert!(toml::from_str::<DisturbanceConfig>("[mismatch]\ndraw = \"random\"\n").is_err());
    }

    #[test]
    fn the_draw_keeps_fixed_factors_and_scales_the_deviation_per_seed() {
        let text = "[mismatch]\nmass = 1.02\nadded_mass = 1.0\ndamping = 1.15\nthrust = 0.95\n";
        let d: DisturbanceConfig = toml::from_str(text).unwrap();
        assert_eq!(d.mismatch.draw, MismatchDraw::Fixed);
        let w = [0.5, -2.0, 1.0, 3.0];
        // fixed: the listed factors, whatever w
        assert_eq!(d.mismatch.drawn(w), d.mismatch);
        let p: DisturbanceConfig = toml::from_str(&format!("{text}draw = \"per-seed\"\n")).unwrap();
        assert_eq!(p.mismatch.draw, MismatchDraw::PerSeed);
        assert!(!p.mismatch.is_identity());
        let k = p.mismatch.drawn(w);
        assert_eq!(k.draw, MismatchDraw::Fixed);
        // thrust 1 + 0.05·0.5, damping 1 − 0.15·2, added mass listed as 1 stays 1, mass 1 + 0.02·3
        let want = [1.025, 0.7, 1.0, 1.06];
        for (got, want) in [k.thrust, k.damping, k.added_mass, k.mass].iter().zip(want) {
            assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        }
        // clamped to the allowed range
        let far = p.mismatch.drawn([-100.0, 100.0, 0.0, 0.0]);
        assert_eq!((far.thrust, far.damping), MISMATCH_RANGE);
        // identity factors are the identity under either draw
        let id = ParameterMismatch {
            draw: MismatchDraw::PerSeed,
            ..Default::default()
        };
        assert!(id.is_identity());
        assert!(id.drawn(w).is_identity());
    }
}
