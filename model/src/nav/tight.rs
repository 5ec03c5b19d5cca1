//! Default mode, tightly coupled: the 12 states of eq. (6) plus Gauss–Markov bias states, the
//! buoys' horizontal positions and a range bias per buoy; each sensor fused as its own gated
//! update, each slant range a scalar ‖p − b_i‖(1 + s) + β_i − r_i with its own Jacobian (as
//! ArduPilot EKF3 and PX4 EKF2 fuse range beacons), each buoy fix a 2-D update of that buoy's
//! position states.
//!
//! State layout ([`N`] = 37):
//!
//! | index | state | unit |
//! |---|---|---|
//! | `0..12` | [η; ν] (eq. 6) | m, rad, m/s, rad/s |
//! | `12..15` | IMU velocity bias (eq. 24) | m/s |
//! | `15..18` | attitude (AHRS) bias (eq. 25) | rad |
//! | `18` | relative range scale error s (sound speed) | 1 |
//! | `19..21` | water current at the vehicle, north and east ([`CURRENT`]) | m/s |
//! | `21..23` | surface current that drives the buoys, north and east ([`SURFACE`]) | m/s |
//! | `23..29` | per buoy with states (the first [`BUOY_STATES`]): north, east position, range bias β_i (eq. 28) | m |
//! | `29..32` | gyro (angular-rate) bias b_g on p, q, r ([`GYRO_BIAS`]) | rad/s |
//! | `32` | vertical (down) water velocity at the vehicle c_D ([`VERTICAL_CURRENT`]) | m/s |
//! | `33..37` | model-mismatch factors k − 1: thrust, damping, added mass, mass ([`MISMATCH`]) | 1 |
//!
//! The water current (north, east, down) enters eq. (3) through the relative velocity
//! ν_r = ν − [Rᵀc; 0]; the paper's filter does not model it.
//!
//! The vertical water velocity c_D is a 1st-order Gauss–Markov state with σ, τ
//! (`vertical_current_sigma`, `vertical_current_tau`; `tuned_for` takes the scenario's
//! vertical gust, off without one; off by default: σ = 0 leaves it at zero, uncoupled, and
//! the filter's numbers are those without it). A departure from the paper, named here and in
//! the model README. Why a state and not white noise on w: through the relative velocity a
//! vertical water velocity moves w, and in a pitched vehicle u, and through the drag and
//! Coriolis terms the pitch rate, in proportion to the speed (the third column of
//! [`Vehicle::dynamics_jacobian`](crate::vehicle::Vehicle::dynamics_jacobian)'s current
//! block), and it is correlated over τ: no white q on w fitted both the dive and the hold.
//! Measured (20 runs, after 20 s, `SCENARIO=… RUNS=20 cargo test --release -p auvnav-model
//! --test field_divergence -- --ignored --nocapture field_monte_carlo`, before = the filter
//! without the state and with the gust as white noise on w): paper-disturbed.toml RMSE ÷
//! PCRLB x/y/z 1.11/1.09/1.44 → 1.10/1.09/1.37, θ RMSE 5.8 → 2.8 mrad, w 11.5 → 6.8 mm/s,
//! position NEES inside on 95 → 96 % of the steps, every NIS as before; field.toml
//! 0.88/0.97/1.18 → 0.85/0.97/1.18 (position NEES 93 → 91 %); survey.toml (5 runs, its
//! currents' sinusoidal variation of before 7fa2a15) 1.21/1.42/1.40 → 1.20/1.42/1.33; paper.toml (no vertical gust: off) the same figures. On
//! a vehicle whose only disturbance is the vertical gust (test `vertical_current`) the depth
//! RMSE falls 0.0090 → 0.0051 m and the position NEES is inside on 96 % of the steps against
//! 7 %. The rest of the z gap on paper-disturbed was the model mismatch's white lag term on w,
//! which the process noise from the commanded thrust ([`super::process_noise`], 5b05a28)
//! shrinks to the command's: with both, paper-disturbed 1.10/1.06/1.12 (`cargo xtask demo
//! --all-scenarios --runs 20 --no-fmu`). The coupling is Φ[ν, c_D] = g_D·dt, applied as the sparse congruence
//! [`apply_vertical_current`] before the structured prediction; the state follows the gyro
//! bias so that no other index moves. With it the gust's 2σ²/τ and the "heave ≥ surge" rule
//! leave the white q on w (`scenario::tuning::body_process_noise`). N = 33 pads the updates'
//! gathered columns to 36 rows (`WPAD` in `update.rs`; 40 with the mismatch factors' N = 37):
//! with c_D and the factors off (or the factors alone), the updates and the covariance
//! prediction loop over the [`live`] states only (32 or 33, padded to 32 or 36),
//! bit-identically.
//!
//! The model-mismatch factors (`[disturbance.mismatch]`'s thrust k_T, damping k_D, added
//! mass k_A and mass k_m, stored as k − 1) are random constants with prior mean 1 and prior
//! σ `mismatch_sigma` (`tuned_for`: |1 − factor| of the scenario, the magnitude of the
//! model's uncertainty, not the truth's value; off by default: σ = 0 leaves them at 1,
//! uncoupled, and the filter's numbers are those without them). A departure from the paper,
//! whose model is exact, named here and in the model README. Their columns of Φ are
//! J·dt, J = ∂ν̇/∂k in closed form ([`super::mismatch`]), applied as the sparse 6 × 4
//! congruence [`apply_mismatch`] before the structured prediction (as the c_D column is), and
//! the mean is ν + J·(k̂ − 1)·dt, taken to all orders in the factors for the diagonal M
//! (M/M_t(k̂) per axis, [`super::mismatch::MismatchColumns::all_orders`], with the columns
//! its Jacobian at k̂) and carried through the Heun step ([`super::mismatch::heun_increment`]),
//! and the commanded-thrust noise is the truth's at k̂ (the delivered
//! force k_T·F through the truth's masses, `ProcessNoise::set_factors`). Why states: the mismatch's
//! acceleration error is the signed sum of a few constant factors times quantities the
//! filter knows at every step (τ, D(ν_r)ν_r, the masses' terms), a correlated error that the
//! white lag term of its bound ([`super::process_noise`]) covered conservatively; with the
//! states that term kept only what their first-order model leaves, M⁻¹ΔM of the mismatch
//! (`CommandNoise::mismatch_residual`), and with the mean to all orders and carried, none.
//! Measured (`RUNS=200 cargo test --release -p
//! auvnav-model --test field_divergence -- --ignored --nocapture field_monte_carlo`, field.toml,
//! after 20 s; before: the lag term of the whole bound): 12-D NEES inside its per-step bounds
//! on 1 → 10 % of the steps (mean 9.74 → 12.57 of 12: from below to slightly above, 34 %
//! below and 56 % above), position NEES 99 → 100 %, every NIS 93–95 % inside as before, RMSE ÷
//! PCRLB x/y/z 1.01/1.03/1.09 → 1.02/1.03/1.04, 0 divergent; the 20-run figures of
//! field.toml and paper-disturbed.toml are in `scenario::tuning::mismatch_sigma`.
//!
//! The covariance's transition is the Heun step's to second order, Φ = I + F·dt + F²·dt²/2
//! on the navigation states and G·dt + F·G·dt²/2 for the horizontal current
//! ([`heun_linearisation`](super::process::heun_linearisation), the same F and G; paper mode keeps the first-order I + F·dt).
//! The paper states the filter in continuous time (the Riccati equation of eq. 33), so the
//! discretisation is the project's; it is named here and in the model README. Why: the mean
//! is integrated by Heun (second order), and a first-order Φ misstates a stiff mode's decay.
//! Roll is one: ∂ṗ/∂φ = −63 s⁻² and ∂ṗ/∂p = −3.1 s⁻¹ on the MMT-300, ω·dt = 0.16 at 50 Hz,
//! so det(I + F·dt) of its block was 0.963 where the mode decays by e^{−d·dt} = 0.940: P's
//! roll damping 1.9 s⁻¹ instead of 3.1 s⁻¹, its stationary P_p (∝ q/d) 1.65× the process's.
//! That, not the process noise, made φ and p conservative: with a truth whose only
//! disturbance is the thrust noise, whose PSD on p the filter's Q matches to 7 %, φ and p
//! were at 0.77 of their σ. Measured on field.toml (20 runs, after 20 s; `RUNS=20 cargo test
//! --release -p auvnav-model --test field_state_consistency -- --ignored --nocapture`):
//! φ error ÷ σ 0.70–0.74 → 0.89–0.95 per window, p 0.68–0.73 → 0.86–0.87, the other states
//! within 0.03 (θ in the hold 1.16–1.20 → 1.17); what is left on p is its process noise's
//! margin over the truth's (`rate_noise_budget` in that file: the filter's PSD on p
//! 1.32·10⁻⁷ rad²/s³ in the hold, the truth's 0.93–1.0·10⁻⁷ once the factors are known: the
//! thrust noise at the commanded force, the truth's being at k_T = 0.95 of it, and the lag
//! term's bound). The mismatch factors' and the vertical current's columns keep their
//! congruence before the structured prediction (Φ = Φ_pc·A), as before: their carry into
//! the next step is (I + F′·dt)·J·dt, whose second-order part F·J·dt² is twice the Heun
//! step's F·g_D·dt²/2 for c_D (the factors' mean carries F·J·δk·dt²/2, the Heun step's,
//! [`super::mismatch::heun_increment`]).
//! Kept, measured: the Heun-consistent carry F·J·dt²/2 lies between that and none, and none
//! (the two congruences applied after the structured prediction, Φ = A·Φ_pc, whose columns
//! are J·dt and g_D·dt exactly) moved the field's 12-D NEES mean by at most 0.04 per window
//! and the states' error ÷ σ by at most 0.05 (q 0.97–0.98 → 0.92–0.94 in the transit, θ
//! 0.93 → 0.96; field.toml, 60 runs, `RUNS=60 cargo test --release -p auvnav-model --test
//! field_state_consistency -- --ignored --nocapture per_state_error_over_sigma`, on 0a7b064),
//! so the half-way term would move them by less: not worth a 12-row congruence.
//!
//! The gyro bias is a 1st-order Gauss–Markov process with the gyro's σ and τ
//! (`[sensors.angular_rate]`), as the IMU-velocity and attitude biases of eqs. (24)–(25): the
//! rate measurement is ω + b_g + noise, its row has two non-zeros (ω_i and b_g,i). The paper
//! gives the gyro no bias model (eq. 6's ν is measured directly); this is a departure, named
//! here and in the model README. The bias is separable from the rate through the attitude:
//! η̇₂ = T(η₂)ν₂ (eq. 2) integrates the rate, and the AHRS reads η₂, so a gyro offset that the
//! attitude does not follow is the bias. Before it was a state its variance was added to the
//! rate R as white noise, which it is not (τ = 500 s): the rate estimate carried the bias,
//! the attitude integrated it, and the rate NIS was inside its bounds on 8 % of the steps
//! (field, 200 runs). The states are appended after the buoys' so that every other index
//! (and every consumer of them: smoother, bounds, navigator, bridge) stays where it was.
//!
//! The buoys follow the scenario's buoy model: ḃ_i = v_s + w_i (surface drift plus a random
//! walk of intensity `buoy_walk_sigma`), v_s a Gauss–Markov process. The drift couples the
//! buoy positions to the surface current, which [`predict_covariance_upper`](super::process::predict_covariance_upper) (whose coupling is for
//! the navigation rows only) does not know: [`apply_buoy_drift`] applies that part of Φ as a
//! congruence first. The paper's filter knows the buoy positions exactly from the pings; here
//! the broadcast GPS positions are measurements of the buoy states, so a noisy buoy fix
//! (σ ≈ 1.5 m) and its correlation from ping to ping are carried in P instead of entering R as
//! white noise.
//!
//! Buoys beyond the first [`BUOY_STATES`] keep the white-noise model: the broadcast position
//! is used as given and its variance (and the range-bias variance) added to the range R.

use nalgebra::{SMatrix, SVector, Vector2, Vector3, Vector6};

use super::config::NavConfig;
use super::mismatch::FACTORS;
use super::process::{predict_covariance_heun_upper_live, Process};
use super::update::{update_upper_live, update_upper_select, Batch, Row, UpdateResult, NONE};
use crate::angle::wrap_pi;
use crate::measurement::MeasurementKind;
use crate::state::{self, State12};

/// Buoys whose position and range bias are filter states: the first two. The paper's system
/// and every shipped scenario have two buoys, and the cost of an update grows as N²: with
/// four buoys N would be 33, (33/21)² ≈ 2.5× the 21-state update, beyond the cycle budget.
/// A third and later buoy keeps the white-noise model (see the module docs).
pub const BUOY_STATES: usize = 2;
/// Index of the first buoy-related state (the surface current, north then east).
pub const SURFACE: usize = 21;
/// Index of buoy 0's north position; buoy i's states are `BUOY + 3i + {0: north, 1: east,
/// 2: range bias}`.
pub const BUOY: usize = 23;
/// First gyro (angular-rate) bias index (p, q, r): after the buoys' states, so that no other
/// index moves (module docs).
pub const GYRO_BIAS: usize = BUOY + 3 * BUOY_STATES;
/// The vertical (down) water velocity at the vehicle, m/s: after the gyro bias, so that no
/// other index moves (module docs).
pub const VERTICAL_CURRENT: usize = GYRO_BIAS + 3;
/// The first of the model-mismatch factors' states (thrust, damping, added mass, mass: the
/// deviation k − 1 of each, [`super::mismatch`]): after the vertical current, so that no
/// other index moves (module docs).
pub const MISMATCH: usize = VERTICAL_CURRENT + 1;
/// State dimension of the default mode.
pub const N: usize = MISMATCH + FACTORS;
/// Columns of the recorded coupling G = ∂ẋ/∂(c_N, c_E, c_D, k_T, k_D, k_A, k_m): the
/// current's three and the mismatch factors' four (what the smoother's transition reads).
pub const COUPLED: usize = 3 + FACTORS;
/// The coupling G of one prediction step (rows 6..12 non-zero).
pub type Coupling = SMatrix<f64, 12, COUPLED>;
/// First IMU velocity bias index.
pub const IMU_BIAS: usize = 12;
/// First attitude bias index.
pub const ATT_BIAS: usize = 15;
/// Range scale error index.
pub const RANGE_SCALE: usize = 18;
/// First water-current index (north, then east).
pub const CURRENT: usize = 19;

/// The augmented state.
pub type StateN = SVector<f64, N>;
/// Its covariance.
pub type CovN = SMatrix<f64, N, N>;

/// Index of buoy `i`'s north position state, if it has states.
pub fn buoy_index(i: usize) -> Option<usize> {
    (i < BUOY_STATES).then_some(BUOY + 3 * i)
}

/// Variance of a buoy position state before the buoy's first fix (100 m σ: uninformative,
/// and not used by any range before the first fix initialises it).
pub const UNKNOWN_BUOY_VARIANCE: f64 = 1e4;

/// Horizontal variance of a broadcast buoy position (the GPS fix), floored so that R stays
/// positive for an exact (σ = 0) buoy.
pub fn fix_variance(cfg: &NavConfig) -> f64 {
    cfg.sigma_buoy_position.powi(2).max(1e-12)
}

/// Initial covariance: `init_variance` on the navigation states, the stationary bias
/// variances on the bias states, [`UNKNOWN_BUOY_VARIANCE`] on the buoy positions.
pub fn initial_covariance(cfg: &NavConfig) -> CovN {
    let mut p = CovN::zeros();
    for i in 0..12 {
        p[(i, i)] = cfg.init_variance;
    }
    for i in 0..3 {
        p[(IMU_BIAS + i, IMU_BIAS + i)] = cfg.imu_bias_sigma.powi(2).max(1e-12);
        p[(ATT_BIAS + i, ATT_BIAS + i)] = cfg.attitude_bias_sigma.powi(2).max(1e-12);
        p[(GYRO_BIAS + i, GYRO_BIAS + i)] = cfg.rate_bias_sigma.powi(2).max(1e-12);
    }
    p[(RANGE_SCALE, RANGE_SCALE)] = cfg.range_scale_sigma.powi(2).max(1e-14);
    p[(VERTICAL_CURRENT, VERTICAL_CURRENT)] = cfg.vertical_current_sigma.powi(2).max(1e-14);
    for (k, s) in cfg.mismatch_sigma.iter().enumerate() {
        p[(MISMATCH + k, MISMATCH + k)] = s.powi(2).max(1e-14);
    }
    for i in 0..2 {
        p[(CURRENT + i, CURRENT + i)] = cfg.current_sigma.powi(2).max(1e-14);
        p[(SURFACE + i, SURFACE + i)] = cfg.surface_current_sigma.powi(2).max(1e-14);
    }
    for i in 0..BUOY_STATES {
        let b = BUOY + 3 * i;
        p[(b, b)] = UNKNOWN_BUOY_VARIANCE;
        p[(b + 1, b + 1)] = UNKNOWN_BUOY_VARIANCE;
        p[(b + 2, b + 2)] = cfg.range_bias_sigma.powi(2).max(1e-14);
    }
    p
}

/// Variance caps of the bias states: ten times their stationary variance (the diagonal of
/// [`initial_covariance`], computed directly: this runs after every predict and update);
/// the buoy positions share the navigation position's cap.
pub fn bias_caps(cfg: &NavConfig) -> StateN {
    let mut c = StateN::from_element(10.0 * cfg.init_variance);
    let imu = 10.0 * cfg.imu_bias_sigma.powi(2).max(1e-12);
    let att = 10.0 * cfg.attitude_bias_sigma.powi(2).max(1e-12);
    let gyro = 10.0 * cfg.rate_bias_sigma.powi(2).max(1e-12);
    for i in 0..3 {
        c[IMU_BIAS + i] = imu;
        c[ATT_BIAS + i] = att;
        c[GYRO_BIAS + i] = gyro;
    }
    c[RANGE_SCALE] = 10.0 * cfg.range_scale_sigma.powi(2).max(1e-14);
    c[VERTICAL_CURRENT] = 10.0 * cfg.vertical_current_sigma.powi(2).max(1e-14);
    for (k, s) in cfg.mismatch_sigma.iter().enumerate() {
        c[MISMATCH + k] = 10.0 * s.powi(2).max(1e-14);
    }
    let cur = 10.0 * cfg.current_sigma.powi(2).max(1e-14);
    let sur = 10.0 * cfg.surface_current_sigma.powi(2).max(1e-14);
    for i in 0..2 {
        c[CURRENT + i] = cur;
        c[SURFACE + i] = sur;
    }
    let bias = 10.0 * cfg.range_bias_sigma.powi(2).max(1e-14);
    for i in 0..BUOY_STATES {
        let b = BUOY + 3 * i;
        c[b] = super::process::MAX_VARIANCE[0];
        c[b + 1] = super::process::MAX_VARIANCE[1];
        c[b + 2] = bias;
    }
    c
}

/// Gauss–Markov decay factors e^{−dt/τ} (1 on the navigation states and the buoy positions,
/// which are driven, not decaying).
pub fn decay(cfg: &NavConfig, dt: f64) -> StateN {
    DecayInputs::of(cfg, dt).factors()
}

/// Everything [`decay`] reads: the step and the time constants (the vertical current's
/// only while that state is on). The factors are computed from this alone
/// ([`DecayInputs::factors`]), so [`DecayMemo`]'s key, its bits, cannot miss an input.
#[derive(Clone, Copy)]
struct DecayInputs {
    dt: f64,
    imu_bias_tau: f64,
    attitude_bias_tau: f64,
    rate_bias_tau: f64,
    range_scale_tau: f64,
    /// `None` while the vertical-current state is off.
    vertical_current_tau: Option<f64>,
    current_tau: f64,
    surface_current_tau: f64,
    range_bias_tau: f64,
}

impl DecayInputs {
    #[inline(always)]
    fn of(cfg: &NavConfig, dt: f64) -> Self {
        Self {
            dt,
            imu_bias_tau: cfg.imu_bias_tau,
            attitude_bias_tau: cfg.attitude_bias_tau,
            rate_bias_tau: cfg.rate_bias_tau,
            range_scale_tau: cfg.range_scale_tau,
            vertical_current_tau: vertical_current_on(cfg).then_some(cfg.vertical_current_tau),
            current_tau: cfg.current_tau,
            surface_current_tau: cfg.surface_current_tau,
            range_bias_tau: cfg.range_bias_tau,
        }
    }

    /// The inputs' bits (equal bits, equal factors: `==` on f64 would take −0 for +0 and
    /// never match a NaN). Destructured whole, so a new input is a compile error here.
    #[inline(always)]
    fn bits(&self) -> [u64; 10] {
        let Self {
            dt,
            imu_bias_tau,
            attitude_bias_tau,
            rate_bias_tau,
            range_scale_tau,
            vertical_current_tau,
            current_tau,
            surface_current_tau,
            range_bias_tau,
        } = *self;
        [
            dt.to_bits(),
            imu_bias_tau.to_bits(),
            attitude_bias_tau.to_bits(),
            rate_bias_tau.to_bits(),
            range_scale_tau.to_bits(),
            u64::from(vertical_current_tau.is_some()),
            vertical_current_tau.map_or(0, f64::to_bits),
            current_tau.to_bits(),
            surface_current_tau.to_bits(),
            range_bias_tau.to_bits(),
        ]
    }

    /// [`decay`]'s factors.
    fn factors(&self) -> StateN {
        let dt = self.dt;
        let mut d = StateN::from_element(1.0);
        let a = (-dt / self.imu_bias_tau).exp();
        let b = (-dt / self.attitude_bias_tau).exp();
        let g = (-dt / self.rate_bias_tau).exp();
        for i in 0..3 {
            d[IMU_BIAS + i] = a;
            d[ATT_BIAS + i] = b;
            d[GYRO_BIAS + i] = g;
        }
        d[RANGE_SCALE] = (-dt / self.range_scale_tau).exp();
        // off (σ = 0): a constant zero, not decaying (its 10⁻¹⁴ variance floor would
        // otherwise decay into subnormals over an hour)
        d[VERTICAL_CURRENT] = self
            .vertical_current_tau
            .map_or(1.0, |tau| (-dt / tau).exp());
        let c = (-dt / self.current_tau).exp();
        let sc = (-dt / self.surface_current_tau).exp();
        for i in 0..2 {
            d[CURRENT + i] = c;
            d[SURFACE + i] = sc;
        }
        let rb = (-dt / self.range_bias_tau).exp();
        for i in 0..BUOY_STATES {
            d[BUOY + 3 * i + 2] = rb;
        }
        d
    }
}

/// [`decay`] of the last configuration and step it was asked for, kept: its seven
/// exponentials were ≈ 400 instructions of every default-mode prediction (≈ 1.5 % of the
/// cycle, callgrind), for factors that change only with `dt` (constant at a steady rate)
/// and the time constants. Keyed by the bits of `DecayInputs`, every input of [`decay`],
/// so a step with another `dt` or configuration computes them again: the same bits as
/// [`decay`] whatever the caller passes. Not part of the filter's state (serde-skipped,
/// equal to every other memo).
#[derive(Clone, Copy)]
pub struct DecayMemo {
    key: Option<[u64; 10]>,
    d: StateN,
}

impl Default for DecayMemo {
    fn default() -> Self {
        Self {
            key: None,
            d: StateN::from_element(1.0),
        }
    }
}

impl DecayMemo {
    /// [`decay`]`(cfg, dt)`.
    #[inline]
    pub fn get(&mut self, cfg: &NavConfig, dt: f64) -> &StateN {
        let inputs = DecayInputs::of(cfg, dt);
        let key = inputs.bits();
        if self.key != Some(key) {
            self.d = inputs.factors();
            self.key = Some(key);
        }
        &self.d
    }
}

impl PartialEq for DecayMemo {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for DecayMemo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("DecayMemo")
    }
}

/// Diagonal discrete process noise over `dt`: q·dt on the navigation states, σ²(1 − e^{−2dt/τ})
/// on the Gauss–Markov states (keeps their stationary variance σ²), the random walk σ_w²·dt on
/// the buoy positions.
pub fn process_noise(cfg: &NavConfig, dt: f64) -> StateN {
    process_noise_with(cfg, dt, &decay(cfg, dt))
}

/// [`process_noise`] from the decay factors of the same `dt` (e^{−2dt/τ} = d², which saves
/// the exponentials in the prediction).
pub fn process_noise_with(cfg: &NavConfig, dt: f64, d: &StateN) -> StateN {
    process_noise_for(cfg, dt, d, &cfg.body_process_noise_nu())
}

/// [`process_noise_with`] with the white PSD on [u v w p q r] given (`q_nu`: the step's own,
/// from the commanded thrust, [`Process::body_noise`]).
pub fn process_noise_for(cfg: &NavConfig, dt: f64, d: &StateN, q_nu: &[f64; 6]) -> StateN {
    let mut q = StateN::zeros();
    for i in 0..3 {
        q[state::X + i] = cfg.q_position * dt;
        q[state::PHI + i] = cfg.q_attitude * dt;
        q[state::U + i] = q_nu[i] * dt;
        q[state::P + i] = q_nu[3 + i] * dt;
        let a = d[IMU_BIAS + i];
        q[IMU_BIAS + i] = cfg.imu_bias_sigma.powi(2) * (1.0 - a * a);
        let b = d[ATT_BIAS + i];
        q[ATT_BIAS + i] = cfg.attitude_bias_sigma.powi(2) * (1.0 - b * b);
        let g = d[GYRO_BIAS + i];
        q[GYRO_BIAS + i] = cfg.rate_bias_sigma.powi(2) * (1.0 - g * g);
    }
    let s = d[RANGE_SCALE];
    q[RANGE_SCALE] = cfg.range_scale_sigma.powi(2) * (1.0 - s * s);
    let v = d[VERTICAL_CURRENT];
    q[VERTICAL_CURRENT] = cfg.vertical_current_sigma.powi(2) * (1.0 - v * v);
    let c = d[CURRENT];
    let qc = cfg.current_sigma.powi(2) * (1.0 - c * c);
    let sc = d[SURFACE];
    let qs = cfg.surface_current_sigma.powi(2) * (1.0 - sc * sc);
    for i in 0..2 {
        q[CURRENT + i] = qc;
        q[SURFACE + i] = qs;
    }
    let walk = cfg.buoy_walk_sigma.powi(2) * dt;
    for i in 0..BUOY_STATES {
        let b = BUOY + 3 * i;
        q[b] = walk;
        q[b + 1] = walk;
        let r = d[b + 2];
        q[b + 2] = cfg.range_bias_sigma.powi(2) * (1.0 - r * r);
    }
    q
}

/// The buoy part of Φ over `dt`: b_i ← b_i + v_s·dt (the surface drift, ḃ = v_s), applied to
/// the mean and as the congruence P ← A P Aᵀ with A = I + dt·E, E[b_i, v_s] = 1. Applied
/// *before* [`predict_covariance_upper`](super::process::predict_covariance_upper), this gives Φ = Φ_pc·A, which is the full transition (the
/// rows of Φ_pc for the buoy positions are the identity, and no navigation row reads a buoy
/// column). Reads and writes only the upper triangle of P (the buoy states are outside the
/// navigation block), as [`predict_covariance_upper`](super::process::predict_covariance_upper) after it does: the lower triangle of
/// the buoy rows stays stale.
///
/// Element by element (B the buoy-position indices, v(b) the surface-current index of b's
/// axis, P the matrix before): (b, c) for c ∉ B is P_bc + dt·P_v(b)c; (b, b) is
/// (P_bb + dt·P_v(b)b) + dt·(P_bv(b) + dt·P_v(b)v(b)); (b, b′) the mean of that expression
/// in both orders — the row pass, the column pass and the symmetrisation of the buoy block
/// of the straightforward form (rows b += dt·row v(b), then columns b += dt·column v(b)),
/// with the same roundings (a test checks it against that form bit for bit).
pub fn apply_buoy_drift(x: &mut StateN, p: &mut CovN, dt: f64) {
    /// [`apply_buoy_drift_body`] as a kernel compiled twice (portable and AVX2, no FMA:
    /// the same roundings).
    struct Body<'a>(&'a mut StateN, &'a mut CovN, f64);
    impl super::update::Kernel for Body<'_> {
        type Out = ();
        #[inline(always)]
        fn run(self) {
            apply_buoy_drift_body(self.0, self.1, self.2)
        }
    }
    super::update::with_avx2(Body(x, p, dt));
}

/// Buoy-position state k of 2·[`BUOY_STATES`] in increasing index order: (its index, its
/// axis, north 0 or east 1).
#[inline(always)]
const fn buoy_position(k: usize) -> (usize, usize) {
    (BUOY + 3 * (k / 2) + k % 2, k % 2)
}

/// Whether state i is a buoy-position state (north or east of a buoy, not its range bias).
#[inline(always)]
const fn is_buoy_position(i: usize) -> bool {
    i >= BUOY && i < BUOY + 3 * BUOY_STATES && (i - BUOY) % 3 < 2
}

/// [`apply_buoy_drift`]'s arithmetic (the same operations per element as first written,
/// [`apply_buoy_drift`] says which). The rows of P above the first buoy state hold no buoy
/// position, so each buoy column's part above them is one contiguous run of the same
/// multiply and add per element (vectorised); the surface current's rows are read from
/// its columns above their diagonal (contiguous) and from the columns beyond it (one
/// element each) instead of through `update::upper`'s test per element; the buoy states
/// are computed from their position in the loops (a constant table the compiler kept in
/// memory and read back, with a bounds check per use). Portable and through AVX2 without
/// FMA, the same bits (baseline x86-64 kept the 74 gathered values and the column runs in
/// 16-byte halves: ≈ 900 instructions a step, callgrind).
#[inline(always)]
fn apply_buoy_drift_body(x: &mut StateN, p: &mut CovN, dt: f64) {
    const { assert!(SURFACE + 2 <= BUOY && BUOY + 3 * BUOY_STATES <= N) };
    for i in 0..BUOY_STATES {
        let b = BUOY + 3 * i;
        x[b] += x[SURFACE] * dt;
        x[b + 1] += x[SURFACE + 1] * dt;
    }
    // rows v of P before (the surface current's rows; the loops below change their buoy
    // columns): left of the diagonal column v's elements, from it on row v of the columns
    let mut vr = [[0.0f64; N]; 2];
    {
        let ps = p.as_slice();
        for (a, row) in vr.iter_mut().enumerate() {
            let v = SURFACE + a;
            let (left, right) = row.split_at_mut(v);
            left.copy_from_slice(&ps[v * N..v * N + v]);
            for (e, col) in right.iter_mut().zip(ps[v * N..].chunks_exact(N)) {
                *e = col[v];
            }
        }
    }
    // the buoy block from P before
    let mut block = [[0.0f64; 2 * BUOY_STATES]; 2 * BUOY_STATES];
    for k in 0..2 * BUOY_STATES {
        let (i, ai) = buoy_position(k);
        for l in k..2 * BUOY_STATES {
            let (j, aj) = buoy_position(l);
            let (vi, vj) = (SURFACE + ai, SURFACE + aj);
            let pij = p[(i, j)];
            let cij = (pij + dt * vr[ai][j]) + dt * (vr[aj][i] + dt * vr[ai][vj]);
            block[k][l] = if k == l {
                cij
            } else {
                let cji = (pij + dt * vr[aj][i]) + dt * (vr[ai][j] + dt * vr[aj][vi]);
                0.5 * (cij + cji)
            };
        }
    }
    // rows and columns b outside the buoy block, upper triangle (one call per buoy state
    // with its index a constant: the loop over them was not unrolled)
    const { assert!(BUOY_STATES == 2) };
    let ps = p.as_mut_slice();
    drift_outside_block::<0>(ps, &vr, dt);
    drift_outside_block::<1>(ps, &vr, dt);
    drift_outside_block::<2>(ps, &vr, dt);
    drift_outside_block::<3>(ps, &vr, dt);
    for k in 0..2 * BUOY_STATES {
        let (i, _) = buoy_position(k);
        for l in k..2 * BUOY_STATES {
            let (j, _) = buoy_position(l);
            ps[j * N + i] = block[k][l];
        }
    }
}

/// Buoy-position state `K`'s row and column outside the buoy block, upper triangle
/// ([`apply_buoy_drift_body`]; `vr` the surface current's rows of P before): column b above
/// the diagonal — rows 0..BUOY, which hold no buoy state, in whole blocks of four (the
/// same multiply and add per element, one vector each), then the range biases between the
/// buoy states — and row b right of the diagonal, one element per column.
#[inline(always)]
fn drift_outside_block<const K: usize>(ps: &mut [f64], vr: &[[f64; N]; 2], dt: f64) {
    let (b, a) = buoy_position(K);
    let va = &vr[a];
    let col = &mut ps[b * N..b * N + b];
    let (c4, c_rest) = col[..BUOY].as_chunks_mut::<4>();
    let (v4, v_rest) = va[..BUOY].as_chunks::<4>();
    for (c, v) in c4.iter_mut().zip(v4) {
        for l in 0..4 {
            c[l] += dt * v[l];
        }
    }
    for (c, v) in c_rest.iter_mut().zip(v_rest) {
        *c += dt * v;
    }
    for r in BUOY..b {
        if !is_buoy_position(r) {
            col[r] += dt * va[r];
        }
    }
    for c in (b + 1)..N {
        if !is_buoy_position(c) {
            ps[c * N + b] += dt * va[c];
        }
    }
}

/// The damping factor's part of the covariance prediction's F and G: the Jacobian in x of
/// the mean's damping-factor term −δk̂_D·M⁻¹·D(ν_r)ν_r ([`super::mismatch`]'s k_D column
/// J_D = −M⁻¹ D(ν_r)ν_r times δk̂_D = k̂_D − 1), which F (eq. 6 at the model's damping,
/// `Vehicle::dynamics_jacobian`) leaves out. The truth's damping is k_D·D (eqs. 20–22 and the
/// stabilizers' lift all scale with it, `sim::truth_params`); the filter's mean carries it as
/// ν̇(k̂) = ν̇ + δk̂_D·J_D + … ([`TightFilter::predict`]), so the Jacobian of that mean in
/// x = [η; ν] and in the current c is F and G plus
///
/// ```text
/// ΔF[ν, ν]  = −δk̂_D M⁻¹ ∂(D(ν_r)ν_r)/∂[ν_r1; ν₂]            (ν_r1 = ν₁ − Rᵀ(η₂)c, eq. 3)
/// ΔF[ν, η₂] = −δk̂_D M⁻¹ ∂(D(ν_r)ν_r)/∂ν_r1 · (−(∂R/∂η₂)ᵀ c)
/// ΔG[ν, c]  = −δk̂_D M⁻¹ ∂(D(ν_r)ν_r)/∂ν_r1 · (−Rᵀ)
/// ```
///
/// (the damping's own Jacobian `DampingCoefficients::damping_jacobian`, at the filter's
/// statistically linearised drag and stabilizer terms: the ones the mean uses). Rows 6..12
/// of F (6 × 12) and the three current columns (north, east, down; 6 × 3). A departure from
/// the paper (which has no factors: [`super::mismatch`]'s module docs), named: the mean's terms
/// of the other factors are left out of F (the added mass's and mass's −M⁻¹(ΔM ν̇ + ΔC + Δg)
/// depend on x too), and so is the truth's mass scale s_i = M_ii/M_t,ii on this term
/// (`MismatchColumns::all_orders`: s_i·δk̂_D·J_D), second order in the factors (δk̂_D·δk̂_A:
/// ≈ 1 % of the term on field). `None` when δk̂_D is zero or not finite, when the factors'
/// damping column `j_damping` is zero (that factor off, or the closed form not applying:
/// a non-diagonal M, whose mean has no such term either), or where a value is not finite.
/// M is diagonal wherever the column is not zero (`MismatchColumns::new`), so M⁻¹ is taken
/// per axis.
pub fn damping_factor_jacobian(
    vehicle: &crate::vehicle::Vehicle,
    x: &State12,
    at: &StepAttitude,
    c: &Vector3<f64>,
    dk_d: f64,
    j_damping: &Vector6<f64>,
) -> Option<(SMatrix<f64, 6, 12>, SMatrix<f64, 6, 3>)> {
    if dk_d == 0.0 || !dk_d.is_finite() || j_damping.iter().all(|v| *v == 0.0) {
        return None;
    }
    let rot = &at.rot;
    let vc = rot.transpose() * c;
    let v1r = Vector3::new(x[state::U] - vc.x, x[state::V] - vc.y, x[state::W] - vc.z);
    let v2 = Vector3::new(x[state::P], x[state::Q], x[state::R]);
    let dj = vehicle.damping.damping_jacobian(&v1r, &v2);
    let mut df = SMatrix::<f64, 6, 12>::zeros();
    // ν columns: −δk̂_D M⁻¹ ∂(Dν_r)/∂[ν_r1; ν₂] (∂ν_r/∂ν = I)
    for i in 0..6 {
        let s = -dk_d * vehicle.mass_inverse[(i, i)];
        for k in 0..6 {
            df[(i, 6 + k)] = s * dj[(i, k)];
        }
    }
    let a1 = df.fixed_view::<6, 3>(0, 6).into_owned();
    // attitude columns: ∂ν_r1/∂η₂,k = −(∂R/∂η₂,k)ᵀc
    let parts = crate::vehicle::kinematics::rotation_partials(&at.trig);
    for (k, pk) in parts.iter().enumerate() {
        let col = a1 * (-(pk.transpose() * c));
        df.fixed_view_mut::<6, 1>(0, 3 + k).copy_from(&col);
    }
    // current columns: ∂ν_r1/∂c_k = −Rᵀe_k (row k of R)
    let mut dg = SMatrix::<f64, 6, 3>::zeros();
    for k in 0..3 {
        let col = a1 * (-rot.row(k).transpose());
        dg.fixed_view_mut::<6, 1>(0, k).copy_from(&col);
    }
    (df.iter().all(|v| v.is_finite()) && dg.iter().all(|v| v.is_finite())).then_some((df, dg))
}

/// The current estimate at the vehicle as a NED vector: north and east from the current
/// states, down from the vertical-current state (zero while that is off).
pub fn current(x: &StateN) -> Vector3<f64> {
    Vector3::new(x[CURRENT], x[CURRENT + 1], x[VERTICAL_CURRENT])
}

/// The filter's standard deviation of the relative surge speed u_r = u − (Rᵀc)_x, m/s:
/// √(aᵀPa) over u and the north and east current states, a = [1, −R₀₀, −R₁₀] (R₀₀ = cψcθ,
/// R₁₀ = sψcθ, the body x axis's north and east components); 0 when that is not a finite
/// positive number. The vertical current's part (−R₂₀ = sθ, small in level flight) and the
/// attitude's (through R, times the small current) are left out. The σ under which the
/// stabilizers' |u_r| is statistically linearised
/// ([`expected_abs`](crate::vehicle::damping::expected_abs)).
pub fn relative_surge_sigma(x: &StateN, p: &CovN) -> f64 {
    relative_surge_sigma_at(p, &StepAttitude::of(x).trig)
}

/// The sines and cosines of x̂'s Euler angles and R(η₂) from them, computed once per
/// prediction step for the step's σ of ν_r ([`relative_surge_sigma`],
/// [`relative_velocity_sigma`]), the stabilizers' remainder ([`filter_fin_remainder`]) and the
/// process model's linearisation and Heun step, each of which computed its own before (four
/// sets of `sin_cos`, ≈ 20 calls a step where six serve; the same bits: `sin_cos` is `sin`
/// and `cos`, and the products are those each formed).
#[derive(Debug, Clone, Copy)]
pub struct StepAttitude {
    /// sin and cos of φ, θ, ψ.
    pub trig: crate::vehicle::kinematics::EulerTrig,
    /// R(η₂) ([`crate::vehicle::kinematics::rotation`]).
    pub rot: nalgebra::Matrix3<f64>,
}

impl StepAttitude {
    /// The attitude of the augmented state `x`.
    #[inline]
    pub fn of(x: &StateN) -> Self {
        let trig = crate::vehicle::kinematics::EulerTrig::new(
            x[state::PHI],
            x[state::THETA],
            x[state::PSI],
        );
        Self {
            trig,
            rot: crate::vehicle::kinematics::rotation(&trig),
        }
    }
}

/// [`relative_surge_sigma`] from the sines and cosines of x̂'s angles.
#[inline]
fn relative_surge_sigma_at(p: &CovN, t: &crate::vehicle::kinematics::EulerTrig) -> f64 {
    let ((sp, cp), ct) = (t.psi, t.theta.1);
    let (a_n, a_e) = (-cp * ct, -sp * ct);
    let (u, n, e) = (state::U, CURRENT, CURRENT + 1);
    // the upper triangle (u < the current's indices; n < e) is current
    let var = p[(u, u)]
        + a_n * a_n * p[(n, n)]
        + a_e * a_e * p[(e, e)]
        + 2.0 * (a_n * p[(u, n)] + a_e * p[(u, e)] + a_n * a_e * p[(n, e)]);
    if var.is_finite() && var > 0.0 {
        var.sqrt()
    } else {
        0.0
    }
}

/// The filter's standard deviations of the relative velocity ν_r = ν₁ − Rᵀc, [u_r, v_r, w_r]
/// (m/s): √(a_iᵀPa_i) over ν₁'s component i and the current states (north, east and the
/// vertical one, zero while that is off), a_i = [1, −R₀ᵢ, −R₁ᵢ, −R₂ᵢ] (column i of R(η₂) is
/// body axis i in NED); 0 for a component that is not a finite positive number. The
/// attitude's part (through R, times the small current) is left out, as in
/// [`relative_surge_sigma`] (which also leaves out the vertical current's −R₂₀ = sθ on u_r:
/// the stabilizers' σ keeps that form, bit for bit). The σ under which eq. (20)'s quadratic
/// drag is statistically linearised
/// ([`expected_signed_square`](crate::vehicle::damping::expected_signed_square)).
pub fn relative_velocity_sigma(x: &StateN, p: &CovN) -> [f64; 3] {
    relative_velocity_sigma_at(p, &StepAttitude::of(x).rot)
}

/// [`relative_velocity_sigma`] from R(η₂) at x̂.
#[inline]
fn relative_velocity_sigma_at(p: &CovN, r: &nalgebra::Matrix3<f64>) -> [f64; 3] {
    let c = [CURRENT, CURRENT + 1, VERTICAL_CURRENT];
    // a loop over the three, not `std::array::from_fn`: its closure stayed out of line
    // (`Wrapped::call_mut`, ≈ 95 instructions a call, three a prediction: callgrind)
    let mut sigma = [0.0f64; 3];
    for (i, s) in sigma.iter_mut().enumerate() {
        let idx = [state::U + i, c[0], c[1], c[2]];
        let a = [1.0, -r[(0, i)], -r[(1, i)], -r[(2, i)]];
        // the upper triangle is current (ν₁ < the current's indices, which are ascending)
        let mut var = 0.0;
        for j in 0..4 {
            var += a[j] * a[j] * p[(idx[j], idx[j])];
            for k in j + 1..4 {
                var += 2.0 * a[j] * a[k] * p[(idx[j], idx[k])];
            }
        }
        *s = if var.is_finite() && var > 0.0 {
            var.sqrt()
        } else {
            0.0
        };
    }
    sigma
}

/// The stabilizers' statistical-linearisation remainder as process noise on ν: the noise
/// vector g (m/s² per √Hz, body ν order) whose white noise the prediction adds as
/// Q = g·gᵀ·dt ([`apply_fin_remainder`]); `None` when there is none (no stabilizers, σ of
/// u_r zero, τ = `cfg.fin_remainder_tau` ≤ 0 or a non-finite value). A departure from the paper in the filter
/// only (the stabilizers themselves are a project addition,
/// [`VehicleParams::fin_lift_coefficient`](crate::vehicle::VehicleParams::fin_lift_coefficient)).
///
/// The fin force is k_f|u_r|·ĉ on the cross-flow at the fins, c = (v_r + r·x_f,
/// w_r − q·x_f). The filter's model keeps the statistically linearised part of |u_r|
/// ([`expected_abs`](crate::vehicle::damping::expected_abs): E|u_r| + s·(u_r − û_r) under
/// u_r ~ N(û_r, σ²), σ² = σ_u² + half the window's spread, [`fin_linearisation_sigma`], σ_u =
/// [`relative_surge_sigma`]); the remainder e of |u_r|,
/// uncorrelated with the linear part, of variance Var e
/// ([`abs_residual_variances`](crate::vehicle::damping::abs_residual_variances), Gelb 1974
/// §6.1), is a force k_f·e·(0, ĉ_y, ĉ_z, 0, −x_f ĉ_z, x_f ĉ_y) the linearised model does
/// not have: through M⁻¹ an acceleration a·e. Without it, E|u_r| > 0 lets the lateral plane
/// claim heading information from the fin force that the truth's force does not give
/// (`model/tests/hold_attitude.rs`: ψ 1.06 → 1.65 of its σ with E|u_r| alone).
///
/// Its colour: e follows u_r's error, correlated over τ (the gust's time constant,
/// `NavConfig::fin_remainder_tau`); e's autocorrelation is a series in the powers ρⁿ, n ≥ 2,
/// of u_r's (ρ = e^{−|Δt|/τ}; Hermite expansion of |u| under a Gaussian, the n = 2 term 88 %
/// of Var e at the kink), so it decorrelates at τ/2 and its white equivalent at low
/// frequency is 2·(τ/2)·Var e = τ·Var e (a Gauss–Markov process of variance v and time T
/// has 2vT). That is what a DOF without restoring (sway, heave, yaw: position and heading
/// integrate them) accumulates. A DOF with a restoring stiffness (pitch; roll gets no fin
/// force) answers a force slower than its own period quasi-statically, Var θ = v/K², where
/// a white PSD S gives S/(2cK) (c the damping, K the stiffness, from F's diagonal
/// −∂ν̇_i/∂ν_i and −∂ν̇_i/∂η_i): its white equivalent is 2c·v/K (≈ 1.9 s on the MMT-300
/// in the hold, against τ = 30 s). Per row, κ_i = 1/(1/τ + K_i/(2c_i)) (the two limits,
/// combined as the exact first-order-lag result 2Tτ′/(T + τ′) combines them: Var θ matched),
/// plus on a restored row [`RESTORED_LOW_FREQUENCY_SHARE`] of the rest up to τ (a
/// calibration, see there), and g_i = √(κ_i·Var e)·a_i. Measured (field, 100 runs, hold): white per step (κ = dt) does
/// nothing (ψ 1.56); κ = τ on every row fixes ψ but takes θ, q and the current to 0.87,
/// 0.73, 0.73 of their σ; per row as here 1.00, 0.88, 0.76, RMS θ and ψ 0.88 → 0.86 and
/// 3.77 → 3.52 mrad (`model/tests/hold_attitude.rs`).
///
/// Left out (named): the attitude's part of u_r and c through Rᵀc (as in
/// [`relative_surge_sigma`]), the cross-covariance of u_r and c, and the product's second
/// remainder Var|u_r|·Σ_c (c's own uncertainty times |u_r|'s: measured and not kept, it
/// raises RMS θ, `hold_attitude.rs`).
///
/// Var e is taken over e's correlation time, at σ_e² = σ_u² + [`fin_remainder_spread`] (a
/// departure, see there; σ_u alone when the spread is zero: no current states or no
/// remainder time). The filter's prediction and the filter-model bound
/// (`metrics::filter_model_bound`) take this one remainder; the prediction with F at the
/// damping factor's estimate ([`damping_factor_jacobian`]) and the remainder times 1 + δk̂_D
/// (the truth's stabilizer force is k_D times the model's).
///
/// `spread_weight` is the share of the spread the window holds ([`SpreadMemory`], 1 for
/// all of it; the prediction and the bound each keep their own memory).
pub fn filter_fin_remainder(
    x: &StateN,
    p: &CovN,
    vehicle: &crate::vehicle::Vehicle,
    f: &SMatrix<f64, 12, 12>,
    cfg: &NavConfig,
    spread_weight: f64,
) -> Option<Vector6<f64>> {
    let at = StepAttitude::of(x);
    fin_remainder_at(
        x,
        vehicle,
        f,
        cfg.fin_remainder_tau,
        relative_surge_sigma_at(p, &at.trig),
        spread_weight * fin_remainder_spread(cfg, &at.rot),
        &at.rot,
    )
}

/// How much of [`fin_remainder_spread`] the remainder's window holds. A departure (the filter
/// only). The spread is u_r's error's open-loop growth over e's correlation time τ/2, which
/// happens only where the slopes of E|u_r| carry no information on u_r, at the kink. A vehicle
/// coming to the kink from a cruise (the deceleration before a station hold, |û_r|/σ_u 19 →
/// 1.7) has had its u_r error held at σ_u by the slopes until then: nothing has spread yet, and
/// the spread at its full q_ur·τ/2 there took Var e to 5 times the remainder's measured e²
/// (9.1·10⁻⁵ against 1.9·10⁻⁵, u_r itself consistent) and q and r under-confident (0.78 of
/// their σ). So on such an approach the spread is weighted by the kink's memory: the largest
/// 1 − s² of the steps of the last τ/2 s, each discounted by e^{−Δt/(τ/2)}, s = erf(û_r/(σ_u√2))
/// the slope at the step (1 − s² the share of the slopes' information the kink takes away; a
/// decaying maximum, since an error spread at the kink is not taken back at once when û_r
/// leaves it). The approach: û_r heading for zero (its rate, low-passed over
/// [`SPREAD_RATE_TIME`], of the other sign) with the crossing expected within τ/2 at that rate,
/// begun farther than [`SPREAD_APPROACH_FROM`]·σ_u from the kink; it ends when the memory
/// reaches 1/2 (the kink reached: 1 − s² = 1/2 at |û_r| ≈ 0.95σ_u) or û_r turns away. From its
/// end the error spreads as a random walk does, the weight growing as the time since over τ/2
/// (the memory where that is larger) to 1 after τ/2. Everywhere else the whole spread (weight
/// 1): at the launch (at rest, at the kink), in a station hold, and on a cruise, where far from
/// the kink the remainder is nil at any spread.
/// Why not the memory everywhere (landed and reverted, fifteenth session): a hold parked a
/// σ_u or two off the kink on one side, as the survey's is in its current (|û_r|/σ_u 0.8–2.0),
/// lets the memory decay there, and the hold goes overconfident (survey's 12-D NEES 91 → 85 %
/// of the steps inside, 20 runs, at the pitch share 0.2). Measured (`tests/hold_attitude.rs`,
/// field, 12-D NEES after 20 s, % of the steps inside / mean, 200 runs): seeds 1–200 88.7 % /
/// 11.93 without it → 90.20 % / 11.93 (the deceleration, 80–100 s, 43 → 70 % of its steps),
/// seeds 201–400 (not used to choose) 83.5 % / 11.88 → 85.29 % / 11.89; the weight back to 1
/// at once when the approach ends 89.86 % / 85.04 %; the memory everywhere 89.6 % on seeds
/// 1–200; the memory on any approach (no distance, no latch) 88.7 % (pitch share 0.25).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpreadMemory {
    /// The kink's decaying memory, the largest discounted 1 − s².
    weight: f64,
    /// û_r at the last step (NaN before the first).
    #[serde(default = "nan")]
    last_mu: f64,
    /// û_r's rate, low-passed over [`SPREAD_RATE_TIME`] (m/s²).
    #[serde(default)]
    rate: f64,
    /// On an approach from a cruise (the memory's weight applies).
    #[serde(default)]
    approach: bool,
    /// The time since the approach reached the kink, over τ/2, capped at 1.
    #[serde(default = "one")]
    ramp: f64,
}

fn one() -> f64 {
    1.0
}

fn nan() -> f64 {
    f64::NAN
}

/// The time over which [`SpreadMemory`] low-passes û_r's rate (s): short against a
/// deceleration's ≈ 20 s, long against the 50 Hz updates' corrections of û_r. Measured on field
/// seeds 1–200 (12-D NEES % inside, the weight back to 1 at once when the approach ends): 1 s
/// 89.6 % (the windows' rounded % summed), **2 s 89.86 %**, 4 s 90.16 %; with the weight's
/// growth from the approach's end, **2 s 90.20 %**, 4 s 90.34 % (not chosen by seeds 1–200's
/// figure; 201–400 85.29 % at 2 s and at 4 s without the growth).
pub const SPREAD_RATE_TIME: f64 = 2.0;

/// How far from the kink, in σ_u, an approach must begin to take the memory (a cruise, where
/// the slopes hold u_r's error at σ_u, against a hold's excursions of a σ_u or two). Measured
/// on field seeds 1–200 (the weight back to 1 at once when the approach ends): 3 σ_u 90.1 %,
/// **5 σ_u 90.1 %**, 8 σ_u 89.9 % (windows' rounded % summed; exact at 5 σ_u: 89.86 %).
pub const SPREAD_APPROACH_FROM: f64 = 5.0;

impl Default for SpreadMemory {
    fn default() -> Self {
        Self {
            weight: 1.0,
            last_mu: f64::NAN,
            rate: 0.0,
            approach: false,
            ramp: 1.0,
        }
    }
}

impl SpreadMemory {
    /// One step at the estimate `x` (R(η₂) = `rot`, σ of u_r `sigma_u`): û_r = u − (Rᵀc)_x
    /// into [`step`](Self::step), and the share of [`fin_remainder_spread`] the window holds.
    /// Returns (the weight, that share): the remainder takes the first, the stabilizers'
    /// linearisation ([`fin_linearisation_sigma`]) the second — one call for the filter's
    /// step and the filter-model bound's.
    pub fn step_at(
        &mut self,
        x: &StateN,
        rot: &nalgebra::Matrix3<f64>,
        sigma_u: f64,
        cfg: &NavConfig,
        dt: f64,
    ) -> (f64, f64) {
        let mu = x[state::U] - (rot.transpose() * current(x)).x;
        let w = self.step(mu, sigma_u, cfg.fin_remainder_tau, dt);
        (w, w * fin_remainder_spread(cfg, rot))
    }

    /// The weight after a step of `dt` s at û_r = `mu`, σ of u_r `sigma_u`, remainder time
    /// `tau` (`NavConfig::fin_remainder_tau`); the state unchanged where any is not finite
    /// and positive (σ_u, τ) or finite (μ, dt).
    pub fn step(&mut self, mu: f64, sigma_u: f64, tau: f64, dt: f64) -> f64 {
        if sigma_u > 0.0 && tau > 0.0 && tau.is_finite() && mu.is_finite() && dt.is_finite() {
            let s = libm::erf(mu / (sigma_u * std::f64::consts::SQRT_2));
            let missing = (1.0 - s * s).clamp(0.0, 1.0);
            let kept = self.weight * (-dt / (0.5 * tau)).exp();
            self.weight = missing.max(kept);
            if self.last_mu.is_finite() && dt > 0.0 {
                let raw = (mu - self.last_mu) / dt;
                self.rate += (raw - self.rate) * (1.0 - (-dt / SPREAD_RATE_TIME).exp());
            }
            self.last_mu = mu;
            // heading for the kink, the crossing expected within τ/2
            let approaching = mu * self.rate < 0.0 && mu.abs() <= self.rate.abs() * 0.5 * tau;
            if approaching && mu.abs() > SPREAD_APPROACH_FROM * sigma_u {
                self.approach = true;
            } else if self.weight >= 0.5 || mu * self.rate > 0.0 {
                if self.approach {
                    // the approach over: from here the error spreads
                    self.ramp = 0.0;
                }
                self.approach = false;
            }
            if !self.approach && self.ramp < 1.0 {
                self.ramp = (self.ramp + dt / (0.5 * tau)).min(1.0);
            }
        }
        self.weight()
    }

    /// The weight now: the memory on an approach from a cruise, else 1.
    pub fn weight(&self) -> f64 {
        if self.approach {
            self.weight
        } else if self.ramp < 1.0 {
            self.weight.max(self.ramp)
        } else {
            1.0
        }
    }
}

/// The σ of u_r under which the filter's model takes the stabilizers' E|u_r| and its slope
/// ([`expected_abs`](crate::vehicle::damping::expected_abs)): √(σ_u² +
/// [`FIN_LINEARISATION_SPREAD_SHARE`]·spread), `spread` the share of
/// [`fin_remainder_spread`] the window holds ([`SpreadMemory`]); σ_u when the spread is zero
/// or not finite. A departure (the filter only; model/README.md's departures list).
///
/// Why: the linearised part and the remainder are one statistical linearisation (Gelb 1974
/// §6.1) and should be taken under one distribution of u_r. The remainder
/// ([`filter_fin_remainder`]) is a force over e's correlation time τ/2, taken at σ_u² plus the
/// open-loop spread q_ur·τ/2 reached at the window's end; the linear part's E|u_r| and slope
/// erf(û_r/(σ√2)) act over the same window, through the rates and velocities the sensors see
/// over it, while u_r's error spreads from σ_u² linearly in time: its mean variance over the
/// window is σ_u² + ½·q_ur·τ/2 (∫₀ᵀ q t dt / T = qT/2). At σ_u alone, in a hold a σ_u or two
/// from the kink, the slope is near ±1 and E|u_r| near |û_r|, so the fin forces tell the filter
/// the *sign* of u_r that |u_r| does not carry: when the truth's u_r sits on the other side
/// (the gust took it across; field seeds 286, 342, 128 of `tests/hold_attitude.rs`'s
/// `hold_run_trace`), the larger true |u_r| reads as a larger û_r on the wrong side, the
/// north current runs 2–4 σ off and θ 6–10 of its σ (0.5 mrad) for 10–30 s, each such run
/// alone lifting the 200-run mean NEES by 0.2–0.3 over a window.
pub fn fin_linearisation_sigma(sigma_u: f64, spread: f64) -> f64 {
    if spread > 0.0 && spread.is_finite() {
        (sigma_u * sigma_u + FIN_LINEARISATION_SPREAD_SHARE * spread).sqrt()
    } else {
        sigma_u
    }
}

/// The share of the window's spread in [`fin_linearisation_sigma`]: ½, the mean of a linear
/// growth over the window (derived, not fitted). Measured (field, 12-D NEES after 20 s, %
/// of the steps inside its per-step bounds, 200 runs each, on the prototype with the previous
/// step's spread weight; `tests/hold_attitude.rs`): share 0 (as before) 90.20 / 85.29 % on
/// seeds 1–200 / 201–400 (87.74 % pooled), 0.25 90.53 / 85.04 % (87.79), **0.5 90.94 / 86.06 %
/// (88.50)**, 0.75 90.86 / 86.61 % (88.73), 1 89.49 / 86.56 % (88.03).
pub const FIN_LINEARISATION_SPREAD_SHARE: f64 = 0.5;

/// How far u_r's error spreads over the stabilizers' remainder's correlation time (m²/s²):
/// q_ur·τ/2, q_ur = Σ_i R_i0²·2σ_i²/τ_i the driving PSD of the water's velocity along the
/// body x, (Rᵀc)_x = Σ_i R_i0·c_i, from the current states' Gauss–Markov models (north and
/// east `current_sigma`/`current_tau`, down `vertical_current_sigma`/`_tau` when that state
/// is on; zero for a state that is off), and τ/2 = `fin_remainder_tau`/2 the time over which
/// e decorrelates ([`filter_fin_remainder`]'s colour). A departure (the filter only): the remainder
/// is taken as a force correlated over τ/2 of variance Var e at σ_u, the filter's σ of u_r
/// *now*; but over those τ/2 s u_r's error is not held at σ_u: what corrects it is the
/// information the stabilizers' and the drag's slopes give, and at the kink (û_r near zero,
/// where Var e is large) the slopes vanish, so the error spreads at its open-loop rate. Var e
/// over the window is taken at σ_u² + q_ur·τ/2 (the open-loop spread; the upper end, since
/// some information arrives). Left out: u's own process noise in q_ur (on field ≈ 4·10⁻⁸
/// against the current's 6·10⁻⁵ m²/s³). Measured (`model/tests/hold_attitude.rs`, the
/// arrival at the station): u_r's remainder e² 5.1·10⁻⁴ against Var e 7.2·10⁻⁵ at σ_u.
/// The filter and the filter-model bound take the share of it that the window holds
/// ([`SpreadMemory`]: on an approach from a cruise, none of it until the kink is reached).
pub fn fin_remainder_spread(cfg: &NavConfig, rot: &nalgebra::Matrix3<f64>) -> f64 {
    let half = 0.5 * cfg.fin_remainder_tau;
    if !(half > 0.0 && half.is_finite()) {
        return 0.0;
    }
    let gm = |sigma: f64, tau: f64| {
        if sigma > 0.0 && tau > 0.0 && tau.is_finite() {
            2.0 * sigma * sigma / tau
        } else {
            0.0
        }
    };
    let h = gm(cfg.current_sigma, cfg.current_tau);
    let v = if vertical_current_on(cfg) {
        gm(cfg.vertical_current_sigma, cfg.vertical_current_tau)
    } else {
        0.0
    };
    let q =
        (rot[(0, 0)] * rot[(0, 0)] + rot[(1, 0)] * rot[(1, 0)]) * h + rot[(2, 0)] * rot[(2, 0)] * v;
    if q.is_finite() {
        q * half
    } else {
        0.0
    }
}

/// [`filter_fin_remainder`] with `tau`, σ_u = [`relative_surge_sigma`], the spread
/// ([`fin_remainder_spread`], zero for none) and R(η₂) at x̂ given (the prediction step has
/// them already).
#[inline]
fn fin_remainder_at(
    x: &StateN,
    vehicle: &crate::vehicle::Vehicle,
    f: &SMatrix<f64, 12, 12>,
    tau: f64,
    sigma_u: f64,
    spread: f64,
    rot: &nalgebra::Matrix3<f64>,
) -> Option<Vector6<f64>> {
    let d = &vehicle.damping;
    if d.fin_lift == 0.0 || !(tau > 0.0) {
        return None;
    }
    if sigma_u <= 0.0 {
        return None;
    }
    let vc = rot.transpose() * current(x);
    let xf = d.fin_x;
    // Var e over e's correlation time (fin_remainder_spread; σ_u alone at a spread of zero)
    let sigma_e = if spread > 0.0 {
        (sigma_u * sigma_u + spread).sqrt()
    } else {
        sigma_u
    };
    let (_, var_e) = crate::vehicle::damping::abs_residual_variances(x[state::U] - vc.x, sigma_e);
    // the cross-flows at the fins at the estimate
    let cy = x[state::V] - vc.y + x[state::R] * xf;
    let cz = x[state::W] - vc.z - x[state::Q] * xf;
    let force = Vector6::new(0.0, cy, cz, 0.0, -xf * cz, xf * cy) * d.fin_lift;
    let a = vehicle.mass_inverse * force;
    let mut g = Vector6::zeros();
    for i in 0..6 {
        let mut kappa = tau;
        if i >= 3 {
            // a restored DOF (φ, θ, ψ rows): damping c and stiffness K per unit inertia
            let c = -f[(6 + i, 6 + i)];
            let stiffness = -f[(6 + i, i)];
            if c > 0.0 && stiffness > 0.0 {
                let quasi_static = 1.0 / (1.0 / tau + stiffness / (2.0 * c));
                // and a share of the low-frequency rest (RESTORED_LOW_FREQUENCY_SHARE: a
                // calibration)
                kappa = quasi_static + RESTORED_LOW_FREQUENCY_SHARE * (tau - quasi_static);
            }
        }
        g[i] = (kappa * var_e).sqrt() * a[i];
    }
    g.iter().all(|v| v.is_finite()).then_some(g)
}

/// The share of the low-frequency white equivalent that [`filter_fin_remainder`] gives a
/// restored row (pitch) beyond its quasi-static κ: κ = κ_qs + share·(τ − κ_qs), κ_qs =
/// 1/(1/τ + K/(2c)). A calibration, not a derivation (a departure, model/README.md's
/// departure 32). White noise on a restored row can match θ's variance (κ_qs, ≈ 1.9 s on
/// field) or θ's low-frequency PSD (τ = 30 s), not both: the truth's θ offset follows the
/// slow force for τ/2 = 15 s, the filter's white-driven one decorrelates within ≈ c/K ≈ 1 s,
/// so at κ_qs the filter takes its model's equilibrium θ as fresh information every second
/// and separates θ from the AHRS bias too well (the hold's θ at 1.08–1.23 of its σ, 12-D NEES
/// above its bounds on 32 % of the hold's steps at 200 runs); at κ = τ it takes θ, q and the
/// current to 0.87, 0.73 and 0.73 of their σ.
///
/// Chosen with the covariance prediction at the damping factor's estimate
/// ([`damping_factor_jacobian`], whose c and K this reads). Field, seeds 1–200, 12-D NEES
/// after 20 s, % of the steps inside its per-step bounds / mean (`RUNS=200
/// EDGES=20,80,100,120,150,180,240,300 cargo test --release -p auvnav-model --test
/// hold_attitude -- --ignored --nocapture hold_nees_blocks`, the figure `field_monte_carlo`
/// prints): share 0.1 82.7 % / 12.11, 0.15 87.0 % / 12.00, **0.2 88.7 % / 11.93**, 0.25
/// 88.5 % / 11.87, 0.3 87.0 % / 11.82 (the F at the model's damping with 0.1, the previous
/// choice: 87.9 % / 11.97); `MISMATCH=per-seed` (the fleet) at 0.2 81.6 % / 12.05 (65.1 % /
/// 12.44 before). Above 0.2 the arrival (100–120 s) and the end of the hold (240–300 s) go
/// below their bounds (19 / 15 % of their steps at 0.25, 23 / 20 % at 0.3); below it the
/// hold's θ (1.10–1.12 of its σ at 0.1) goes above (120–180 s, 35 / 23 % of the steps at 0.1).
/// The deceleration (80–100 s, q and r at 0.78 of their σ) is below at every share (50–59 %
/// of its steps).
/// Not an over-fit to seeds 1–200: on seeds 201–400 (`FROM=201`) 0.15 / 0.2 / 0.25 give 84.0 /
/// 83.5 / 83.0 % (11.96 / 11.88 / 11.82), against 81.4 % (11.91) with the F at the model's
/// damping and 0.1 (`tests/hold_attitude.rs`).
///
/// Kept at 0.2 with the spread's memory on an approach ([`SpreadMemory`]); with the memory
/// everywhere (landed and reverted) it had been re-chosen 0.25 (field seeds 1–200 / 201–400:
/// 0.2 89.6 / 84.4 %, 0.25 90.5 / 85.5 %, 0.3 89.8 / 84.9 %); with the memory on an approach
/// only (its weight back to 1 at once at the approach's end), 0.25 gives 89.3 % against 0.2's
/// 90.1 % (seeds 1–200, the windows' rounded % summed).
/// The colour itself (a shaping state for e) is what this stands for; tried before the
/// spread (`tests/hold_attitude.rs`) it made θ worse; with the spread and this F (a
/// prototype) it made q and r consistent but the hold's 12-D NEES overconfident (37.7 % of
/// the steps inside on seeds 1–200): the θ–w cross term, which this remainder's Q (rank
/// one on the w and q rows) makes overconfident as shipped too, no longer offset by them.
pub const RESTORED_LOW_FREQUENCY_SHARE: f64 = 0.2;

/// Adds the white noise of vector `g` over `dt` to P's ν block: P_νν += g·gᵀ·dt (the
/// navigation block is kept whole, both triangles; [`filter_fin_remainder`]).
pub fn apply_fin_remainder(p: &mut CovN, g: &Vector6<f64>, dt: f64) {
    for i in 0..6 {
        for j in 0..6 {
            p[(state::U + i, state::U + j)] += g[i] * g[j] * dt;
        }
    }
}

/// Whether the vertical-current state is on (`vertical_current_sigma` > 0); off, it stays
/// at zero, uncoupled, and the filter is the one without it (the same numbers).
pub fn vertical_current_on(cfg: &NavConfig) -> bool {
    cfg.vertical_current_sigma > 0.0
}

/// The vertical current's part of Φ over `dt`: ν ← ν + dt·g_D c_D (g_D = ∂ν̇/∂c_D, the third
/// current column of [`Vehicle::dynamics_jacobian`](crate::vehicle::Vehicle::dynamics_jacobian)),
/// applied to P as the congruence P ← A P Aᵀ with A = I + dt·E, E[6 + r, c_D] = g_D,r (the
/// mean's effect is in the propagation, which reads c_D through [`current`]). Applied *before*
/// [`predict_covariance_upper`](super::process::predict_covariance_upper) (and with [`apply_buoy_drift`], which it commutes with: the two
/// E's products are zero), it makes Φ = Φ_pc·A, whose c_D column is (I + F·dt)[:, ν]·g_D·dt
/// on the navigation rows: the first-order coupling g_D·dt on ν, like the horizontal current's
/// G·dt, plus its second-order carry into η. A 6-row × 1-column update, not a dense A P Aᵀ:
/// the ν rows gain dt·g_D times row c_D, and the ν block also dt·g_D times column c_D (and
/// dt²·g_D g_Dᵀ P_DD). Reads and writes only the upper triangle and the navigation block
/// (both triangles), as the updates keep them.
pub fn apply_vertical_current(p: &mut CovN, g_d: &Vector6<f64>, dt: f64) {
    const D: usize = VERTICAL_CURRENT;
    let gd: [f64; 6] = std::array::from_fn(|r| g_d[r] * dt);
    // row D of P before (the upper triangle's column D; row D itself is stale below it)
    let rd: [f64; N] = std::array::from_fn(|c| super::update::upper(p, D, c));
    let pdd = rd[D];
    // the ν block first (both triangles: inside the navigation block), from P before
    for i in 0..6 {
        for j in i..6 {
            let (a, b) = (6 + i, 6 + j);
            let v = p[(a, b)] + gd[i] * rd[b] + gd[j] * rd[a] + gd[i] * gd[j] * pdd;
            p[(a, b)] = v;
            p[(b, a)] = v;
        }
    }
    // the ν rows against every other column: P_ac += dt·g_a P_Dc (c outside ν); inside the
    // navigation block both triangles, outside it the upper one (a < c)
    for i in 0..6 {
        let a = 6 + i;
        for c in 0..6 {
            let v = p[(a, c)] + gd[i] * rd[c];
            p[(a, c)] = v;
            p[(c, a)] = v;
        }
        for c in 12..N {
            p[(a, c)] += gd[i] * rd[c];
        }
    }
}

/// The leading states that can be coupled under `cfg`: [`N`] with a mismatch factor on,
/// else [`MISMATCH`] with the vertical current on, else [`VERTICAL_CURRENT`]. The states
/// beyond are off: uncoupled (zero rows and columns of P off the diagonal: their initial
/// covariance is diagonal, no prediction couples them and no measurement reads them) and at
/// their prior mean, so the updates and the covariance prediction leave them as they are and
/// need not loop over them (the same bits, [`update_upper_live`]). The filter keeps this
/// for its lifetime as long as a state that is off stays off;
/// [`Navigator::reconfigure`](super::Navigator::reconfigure) decouples a state it switches
/// off.
pub fn live(cfg: &NavConfig) -> usize {
    if mismatch_on(cfg) {
        N
    } else if vertical_current_on(cfg) {
        MISMATCH
    } else {
        VERTICAL_CURRENT
    }
}

/// Whether any model-mismatch factor is a state (`mismatch_sigma` > 0 for one); off, the
/// factors stay at 1 (deviation 0), uncoupled, and the filter is the one without them.
pub fn mismatch_on(cfg: &NavConfig) -> bool {
    cfg.mismatch_sigma.iter().any(|s| *s > 0.0)
}

/// The mismatch factors' columns J = ∂ν̇/∂k of one prediction step ([`super::mismatch`],
/// `next` the model's propagation of `x` without them), a factor's column zero while it is
/// off; `None` while every factor is off. What [`TightFilter::predict`] couples through
/// [`apply_mismatch`] (and the filter-model bound with it).
#[allow(clippy::too_many_arguments)]
pub fn mismatch_columns(
    process: &Process,
    cfg: &NavConfig,
    f: &SMatrix<f64, 12, 12>,
    x: &State12,
    next: &State12,
    tau: &Vector6<f64>,
    current: &Vector3<f64>,
    dt: f64,
) -> Option<SMatrix<f64, 6, FACTORS>> {
    if !mismatch_on(cfg) {
        return None;
    }
    let mut j = process.mismatch_columns(f, x, next, tau, current, dt);
    for (k, s) in cfg.mismatch_sigma.iter().enumerate() {
        if !(*s > 0.0) {
            j.column_mut(k).fill(0.0);
        }
    }
    Some(j)
}

/// The mismatch factors' part of Φ over `dt`: ν ← ν + dt·J δk (J = ∂ν̇/∂k,
/// [`super::mismatch`]), applied to P as the congruence P ← A P Aᵀ with A = I + dt·E,
/// E[6 + r, MISMATCH + k] = J_rk — [`apply_vertical_current`]'s 6-row × 1-column update with
/// four columns (a 6 × 4 block; the mean's effect is applied by [`TightFilter::predict`]).
/// Applied before [`predict_covariance_upper`](super::process::predict_covariance_upper), with [`apply_vertical_current`] and
/// [`apply_buoy_drift`] (the E's products are zero, so the order does not matter: Φ =
/// Φ_pc·(I + dt·ΣE)). Reads and writes only the upper triangle and the navigation block
/// (both triangles), as the updates keep them.
pub fn apply_mismatch(p: &mut CovN, j: &SMatrix<f64, 6, FACTORS>, dt: f64) {
    /// [`apply_mismatch_body`] as a kernel compiled twice (portable and AVX2).
    struct Body<'a>(&'a mut CovN, &'a SMatrix<f64, 6, FACTORS>, f64);
    impl super::update::Kernel for Body<'_> {
        type Out = ();
        #[inline(always)]
        fn run(self) {
            apply_mismatch_body(self.0, self.1, self.2)
        }
    }
    super::update::with_avx2(Body(p, j, dt));
}

/// [`apply_mismatch`]: the sums of the form as first written (each element's terms in the
/// same order), computed for the six ν rows side by side (vector lanes) — a test checks the
/// bits against that form.
#[inline(always)]
fn apply_mismatch_body(p: &mut CovN, j: &SMatrix<f64, 6, FACTORS>, dt: f64) {
    const K: usize = FACTORS;
    // g[k][i] = dt·J_ik: column k over the six ν rows
    let g: [[f64; 6]; K] = std::array::from_fn(|k| std::array::from_fn(|i| j[(i, k)] * dt));
    // per column c of P before: gr[c][i] = dt·Σ_k J_ik P_kc for the six ν rows i (P_kc from
    // the upper triangle: column k above its diagonal, row k from it), summed over k in
    // order; and the factor block P_kl
    let ps = p.as_slice();
    // r[c][k] = P_kc: for c below the factor block, row c of the factor columns (upper
    // triangle); inside it, from the upper triangle either way
    let mut r = [[0.0f64; K]; N];
    for (c, rc) in r.iter_mut().enumerate().take(MISMATCH) {
        for (k, v) in rc.iter_mut().enumerate() {
            *v = ps[(MISMATCH + k) * N + c];
        }
    }
    for (c, rc) in r.iter_mut().enumerate().skip(MISMATCH) {
        for (k, v) in rc.iter_mut().enumerate() {
            *v = super::update::upper(p, MISMATCH + k, c);
        }
    }
    let rkk: [[f64; K]; K] = std::array::from_fn(|k| std::array::from_fn(|l| r[MISMATCH + l][k]));
    let mut gr = [[0.0f64; 6]; N];
    for (grc, rc) in gr.iter_mut().zip(&r) {
        for (i, a) in grc.iter_mut().enumerate() {
            let mut v = g[0][i] * rc[0];
            for k in 1..K {
                v += g[k][i] * rc[k];
            }
            *a = v;
        }
    }
    // gpg[i][jj] = Σ_k Σ_l (g_ik g_jj,l) P_kl, from +0 over k then l in order
    let mut gpg = [[0.0f64; 6]; 6];
    for (i, gi) in gpg.iter_mut().enumerate() {
        for k in 0..K {
            let a = g[k][i];
            for l in 0..K {
                let rl = rkk[k][l];
                for (v, gl) in gi.iter_mut().zip(&g[l]) {
                    *v += a * gl * rl;
                }
            }
        }
    }
    // the ν block first (both triangles: inside the navigation block), from P before
    for i in 0..6 {
        for jj in i..6 {
            let (a, b) = (6 + i, 6 + jj);
            let v = p[(a, b)] + gr[b][i] + gr[a][jj] + gpg[i][jj];
            p[(a, b)] = v;
            p[(b, a)] = v;
        }
    }
    // the ν rows against every other column: P_ac += dt·Σ_k J_ak P_kc (c outside ν); inside
    // the navigation block both triangles, outside it the upper one (a < c: six contiguous
    // rows of column c)
    for c in 0..6 {
        for i in 0..6 {
            let a = 6 + i;
            let v = p[(a, c)] + gr[c][i];
            p[(a, c)] = v;
            p[(c, a)] = v;
        }
    }
    let ps = p.as_mut_slice();
    for (col, grc) in ps.chunks_exact_mut(N).zip(&gr).skip(12) {
        for (v, d) in col[6..12].iter_mut().zip(grc) {
            *v += d;
        }
    }
}

/// The estimated surface current that drives the buoys (NED, down zero).
pub fn surface_current(x: &StateN) -> Vector3<f64> {
    Vector3::new(x[SURFACE], x[SURFACE + 1], 0.0)
}

/// How a measurement is to be read beyond its own values: what [`batch_with`] needs that the
/// measurement does not carry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Context {
    /// Horizontal variance of a broadcast buoy position, for buoys without states (the GPS
    /// σ², or 0 for exact buoys).
    pub buoy_var: f64,
    /// Time of flight t − t_e of a slant range (reception minus emission, s; 0 for the
    /// instantaneous model), and the age of a buoy fix taken from a ping: the buoy states
    /// are at the filter time, the buoy was at b − v_s·lag when it emitted.
    pub lag: f64,
    /// Vehicle displacement (NED, m) from the reception time of a late range to the filter
    /// time, by the filter's own dead reckoning (zero for a range fused at its reception).
    pub displacement: Vector3<f64>,
    /// Extra range variance, m² (the uncertainty of `displacement` and the buoy's walk over
    /// `lag`).
    pub extra_var: f64,
}

/// Builds the update for one measurement at state `x`: rows, innovations and R. `None` for
/// channels that carry no update (inputs, fixes of buoys without states) or a degenerate
/// range (vehicle at the buoy). `buoy_var` is the horizontal variance of the broadcast buoy
/// position in a range to a buoy without states. The instantaneous model: a slant range is
/// read with both positions at the filter time.
pub fn batch(x: &StateN, kind: &MeasurementKind, cfg: &NavConfig, buoy_var: f64) -> Option<Batch> {
    batch_with(
        x,
        kind,
        cfg,
        &Context {
            buoy_var,
            ..Context::default()
        },
    )
}

/// [`batch`] with the time-of-flight / delay context of the measurement.
pub fn batch_with(
    x: &StateN,
    kind: &MeasurementKind,
    cfg: &NavConfig,
    ctx: &Context,
) -> Option<Batch> {
    let mut b = Batch::default();
    fill_batch(&mut b, x, kind, cfg, ctx).then_some(b)
}

/// [`batch_with`] into an empty batch `b` (the update reads it where it was built, without
/// the copy a returned batch costs); false where [`batch_with`] gives `None`. Inlined into
/// [`TightFilter::fuse_tracked`]: each arm then stores its rows with their indices and
/// component count as constants, where the call wrote them through `push`'s run-time count
/// (callgrind `cycle_ab cycle tight 20`: `fuse_tracked` with this ≈ 217 instructions a call
/// out of line, ≈ 166 inlined). Returned by value instead, the batch was copied (`memcpy`,
/// 320 bytes) into the caller's frame: slower than either.
#[inline(always)]
fn fill_batch(
    b: &mut Batch,
    x: &StateN,
    kind: &MeasurementKind,
    cfg: &NavConfig,
    ctx: &Context,
) -> bool {
    match kind {
        MeasurementKind::ImuVelocity(z) => {
            let r = cfg.sigma_imu_velocity.powi(2);
            for i in 0..3 {
                let row = Row::new(&[(state::U + i, 1.0), (IMU_BIAS + i, 1.0)]);
                b.push(row, z[i] - x[state::U + i] - x[IMU_BIAS + i], r);
            }
        }
        MeasurementKind::Dvl { u, v, w } => {
            let r = cfg.sigma_dvl.powi(2);
            b.push(Row::unit(state::U), u - x[state::U], r);
            b.push(Row::unit(state::V), v - x[state::V], r);
            if let Some(w) = w {
                b.push(Row::unit(state::W), w - x[state::W], r);
            }
        }
        MeasurementKind::Depth(z) => {
            b.push(
                Row::unit(state::Z),
                z - x[state::Z],
                cfg.sigma_depth.powi(2),
            );
        }
        MeasurementKind::Attitude(z) => {
            let r = cfg.sigma_attitude.powi(2);
            for i in 0..3 {
                let row = Row::new(&[(state::PHI + i, 1.0), (ATT_BIAS + i, 1.0)]);
                let y = wrap_pi(z[i] - x[state::PHI + i] - x[ATT_BIAS + i]);
                b.push(row, y, r);
            }
        }
        MeasurementKind::AngularRate(z) => {
            // h = ω + b_g (the gyro bias is a state: module docs)
            let r = cfg.sigma_rate.powi(2);
            for i in 0..3 {
                let row = Row::new(&[(state::P + i, 1.0), (GYRO_BIAS + i, 1.0)]);
                b.push(row, z[i] - x[state::P + i] - x[GYRO_BIAS + i], r);
            }
        }
        MeasurementKind::SlantRange {
            buoy,
            range,
            buoy_position,
            ..
        } => {
            // vehicle at reception: the state minus the displacement since then
            let pv = Vector3::new(
                x[state::X] - ctx.displacement.x,
                x[state::Y] - ctx.displacement.y,
                x[state::Z] - ctx.displacement.z,
            );
            let scale = 1.0 + x[RANGE_SCALE];
            if let Some(bi) = buoy_index(*buoy) {
                // h = (1 + s)·‖p − (b − v_s·lag)‖ + β (eq. 28 with the buoy at emission)
                let pb = Vector3::new(
                    x[bi] - x[SURFACE] * ctx.lag,
                    x[bi + 1] - x[SURFACE + 1] * ctx.lag,
                    buoy_position.z,
                );
                let d = pv - pb;
                let rho = d.norm();
                if !(rho > 1e-3) {
                    return false;
                }
                let (gx, gy, gz) = (scale * d.x / rho, scale * d.y / rho, scale * d.z / rho);
                let entries = [
                    (state::X, gx),
                    (state::Y, gy),
                    (state::Z, gz),
                    (RANGE_SCALE, rho),
                    (bi, -gx),
                    (bi + 1, -gy),
                    (bi + 2, 1.0),
                    (SURFACE, gx * ctx.lag),
                    (SURFACE + 1, gy * ctx.lag),
                ];
                // the surface-current columns only when the buoy is taken at an earlier time
                let row = Row::new(&entries[..if ctx.lag != 0.0 { 9 } else { 7 }]);
                let r = cfg.sigma_range.powi(2) + ctx.extra_var;
                b.push(row, range - scale * rho - x[bi + 2], r);
            } else {
                let d = pv - buoy_position;
                let rho = d.norm();
                if !(rho > 1e-3) {
                    return false;
                }
                let row = Row::new(&[
                    (state::X, scale * d.x / rho),
                    (state::Y, scale * d.y / rho),
                    (state::Z, scale * d.z / rho),
                    (RANGE_SCALE, rho),
                ]);
                let horiz = (d.x * d.x + d.y * d.y) / (rho * rho);
                let r = cfg.sigma_range.powi(2)
                    + cfg.range_bias_sigma.powi(2)
                    + horiz * ctx.buoy_var
                    + ctx.extra_var;
                b.push(row, range - scale * rho, r);
            }
        }
        MeasurementKind::BuoyFix { buoy, position } => {
            // h = b − v_s·lag: the buoy's position states at the fix's time
            let Some(bi) = buoy_index(*buoy) else {
                return false;
            };
            let r = fix_variance(cfg) + cfg.buoy_walk_sigma.powi(2) * ctx.lag;
            for a in 0..2 {
                let row = if ctx.lag != 0.0 {
                    Row::new(&[(bi + a, 1.0), (SURFACE + a, -ctx.lag)])
                } else {
                    Row::unit(bi + a)
                };
                let h = x[bi + a] - x[SURFACE + a] * ctx.lag;
                b.push(row, position[a] - h, r);
            }
        }
        MeasurementKind::ThrusterCodes(_) => return false,
    }
    true
}

/// The update of [`TightFilter::fuse_tracked`] over the `L` live states (`W` their padded
/// length, [`update_upper_live`]): for the measurements that select states, whose rows
/// [`fill_batch`] builds from fixed state indices, the update compiled for those indices
/// ([`update_upper_select`]: the same bits, the pattern checked against the batch), for the
/// rest the one that reads the rows' indices at run time.
#[inline(always)]
fn fuse_live<const L: usize, const W: usize>(
    kind: &MeasurementKind,
    x: &mut StateN,
    p: &mut CovN,
    b: &Batch,
    g: f64,
) -> UpdateResult {
    match kind {
        MeasurementKind::ImuVelocity(_) => {
            update_upper_select::<N, L, W, 3, { state::U }, IMU_BIAS>(x, p, b, g)
        }
        MeasurementKind::Attitude(_) => {
            update_upper_select::<N, L, W, 3, { state::PHI }, ATT_BIAS>(x, p, b, g)
        }
        MeasurementKind::AngularRate(_) => {
            update_upper_select::<N, L, W, 3, { state::P }, GYRO_BIAS>(x, p, b, g)
        }
        MeasurementKind::Dvl { w: Some(_), .. } => {
            update_upper_select::<N, L, W, 3, { state::U }, NONE>(x, p, b, g)
        }
        MeasurementKind::Depth(_) => {
            update_upper_select::<N, L, W, 1, { state::Z }, NONE>(x, p, b, g)
        }
        _ => update_upper_live::<N, L, W>(x, p, b, g),
    }
}

/// The default mode's P: [`super::covariance::Covariance`] over the augmented state (its
/// caps' verdict for [`TightFilter::fuse_tracked`]).
pub type Covariance = super::covariance::Covariance<N>;

/// The default-mode filter state.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TightFilter {
    /// Augmented state.
    pub x: StateN,
    /// Its covariance: the upper triangle (P_ij, i ≤ j) and the navigation block (the first
    /// 12 rows and columns) are always current; the rest of the strict lower triangle is
    /// stale (the updates and the prediction write only the elements kept current: see
    /// [`update_upper`](super::update::update_upper) and [`predict_covariance_upper`](super::process::predict_covariance_upper)). Read it through
    /// [`TightFilter::covariance`] or [`update::upper`](super::update::upper). Written only
    /// through [`Covariance`]'s methods, which keep its caps' verdict honest.
    pub p: Covariance,
    /// Which buoys' states have been initialised from a first fix.
    pub buoy_ready: [bool; BUOY_STATES],
    /// The last broadcast position fused per buoy (a held, repeated position is not new
    /// information and is not fused again).
    pub last_fix: [Vector2<f64>; BUOY_STATES],
    /// The prediction's decay factors, kept between steps ([`DecayMemo`]).
    #[serde(skip)]
    decay: DecayMemo,
    /// The stabilisers' remainder's spread memory ([`SpreadMemory`]).
    #[serde(default)]
    spread: SpreadMemory,
}

impl TightFilter {
    /// Starts at x̂0 with [`initial_covariance`], biases zero, buoys unknown.
    pub fn new(x0: &State12, cfg: &NavConfig) -> Self {
        let mut x = StateN::zeros();
        x.fixed_rows_mut::<12>(0).copy_from(x0);
        Self {
            x,
            p: Covariance::new(initial_covariance(cfg)),
            buoy_ready: [false; BUOY_STATES],
            last_fix: [Vector2::new(f64::NAN, f64::NAN); BUOY_STATES],
            decay: DecayMemo::default(),
            spread: SpreadMemory::default(),
        }
    }

    /// One prediction step of `dt` seconds. Returns the F and G it linearised with (what a
    /// smoother's record needs): G = ∂ẋ/∂(c_N, c_E, c_D, k_T, k_D, k_A, k_m), its c_D column
    /// zero while the vertical-current state is off (it is then not coupled) and a factor's
    /// column zero while that factor is off.
    pub fn predict(
        &mut self,
        process: &mut Process,
        tau: &Vector6<f64>,
        dt: f64,
        cfg: &NavConfig,
    ) -> (SMatrix<f64, 12, 12>, Coupling) {
        let (mut f, mut g3) = (SMatrix::<f64, 12, 12>::zeros(), Coupling::zeros());
        let record = Some((&mut f, &mut g3));
        let _ = self.predict_body(process, tau, dt, cfg, &bias_caps(cfg), record);
        // reached against caps built here, not ones the caller keeps
        self.p.forget();
        (f, g3)
    }

    /// [`TightFilter::predict`] without its record (F and G): the same step, without the
    /// copies of F and G (≈ 1.8 KB a step) that only a smoother's recorder reads.
    pub fn predict_step(
        &mut self,
        process: &mut Process,
        tau: &Vector6<f64>,
        dt: f64,
        cfg: &NavConfig,
    ) {
        self.predict_step_capped(process, tau, dt, cfg, &bias_caps(cfg));
        // reached against caps built here, not ones the caller keeps
        self.p.forget();
    }

    /// [`TightFilter::predict_step`] with `caps` = [`bias_caps`]`(cfg)` given: the navigator
    /// keeps them per configuration instead of building them after every step and
    /// measurement (≈ 100 instructions a call, five or six calls a cycle). The same step
    /// when `caps` is that; other caps condition P against them. Returns [`condition`](super::process::condition)'s
    /// verdict: true when the predicted P met `caps` (and so meets them now), which P keeps
    /// ([`Covariance`]) for [`TightFilter::fuse_tracked`] with the same caps.
    pub fn predict_step_capped(
        &mut self,
        process: &mut Process,
        tau: &Vector6<f64>,
        dt: f64,
        cfg: &NavConfig,
        caps: &StateN,
    ) -> bool {
        self.predict_body(process, tau, dt, cfg, caps, None)
    }

    /// The prediction step; F and G written into `record` when given.
    #[inline(always)]
    fn predict_body(
        &mut self,
        process: &mut Process,
        tau: &Vector6<f64>,
        dt: f64,
        cfg: &NavConfig,
        caps: &StateN,
        mut record: Option<(&mut SMatrix<f64, 12, 12>, &mut Coupling)>,
    ) -> bool {
        let nav: State12 = self.x.fixed_rows::<12>(0).into_owned();
        let c = current(&self.x);
        // x̂'s sines, cosines and R, once for the step's σ's, remainder and linearisation
        let at = StepAttitude::of(&self.x);
        // the stabilizers' |u_r| under the filter's own σ of u_r (a departure: vehicle::damping),
        // widened by the mean of the spread over the remainder's window
        // (fin_linearisation_sigma); the spread's share the window holds (SpreadMemory) at
        // x̂_k|k, as the remainder below takes it
        let sigma_u = relative_surge_sigma_at(&self.p, &at.trig);
        let (_, spread) = self.spread.step_at(&self.x, &at.rot, sigma_u, cfg, dt);
        process.set_fin_speed_sigma(fin_linearisation_sigma(sigma_u, spread));
        // and the drag's x|x| under its σ of ν_r (vehicle::damping::expected_signed_square),
        // whose remainder the step's process noise carries (nav::process_noise)
        process.set_drag_sigma(relative_velocity_sigma_at(&self.p, &at.rot));
        let mut next = process
            .linearise_and_propagate_at(&nav, &at.trig, tau, &c, dt)
            .1;
        // F and G at the damping factor's estimate (damping_factor_jacobian: the Jacobian of
        // the mean's −δk̂_D·M⁻¹·D(ν_r)ν_r, which F at the model's damping leaves out), set in
        // the mismatch block; None: F and G are the model's
        let mut at_factor: Option<(SMatrix<f64, 12, 12>, SMatrix<f64, 6, 3>)> = None;
        let mut dk_d = 0.0;
        if let Some(j) = mismatch_columns(
            process,
            cfg,
            process.last_jacobian(),
            &nav,
            &next,
            tau,
            &c,
            dt,
        ) {
            // the mean: ν + dt·s·J·(k̂ − 1), to all orders in the factors for a diagonal M,
            // carried through the Heun step (nav::mismatch::heun_increment), and Φ's columns
            // its Jacobian at k̂ (nav::mismatch::MismatchColumns::all_orders)
            let dk = self.x.fixed_rows::<FACTORS>(MISMATCH).into_owned();
            let (rate, jk) = process.mismatch_all_orders(&j, &dk);
            // the thrust noise at the truth's force and masses (ProcessNoise::set_factors)
            process.set_mismatch_estimate(&dk);
            next += super::mismatch::heun_increment(process.last_jacobian(), &rate, dt);
            if let Some((_, g3)) = record.as_mut() {
                g3.fixed_view_mut::<6, FACTORS>(6, 3).copy_from(&jk);
            }
            apply_mismatch(self.p.write(), &jk, dt);
            let j_damping = j.column(1).into_owned();
            if let Some((df, dg)) =
                damping_factor_jacobian(process.vehicle(), &nav, &at, &c, dk[1], &j_damping)
            {
                let mut f = *process.last_jacobian();
                let mut rows = f.fixed_view_mut::<6, 12>(6, 0);
                rows += df;
                at_factor = Some((f, dg));
                dk_d = dk[1];
            }
        }
        // the step's F: at the damping factor's estimate when it is one, else the model's
        let f_step = at_factor.as_ref().map(|(f, _)| f);
        // the stabilizers' linearisation remainder at x̂_k|k, P_k|k and this step's F
        // (filter_fin_remainder: a departure), added after the covariance prediction; the
        // truth's stabilizer force is k_D times the model's (sim::truth_params), so the
        // remainder of the mean's (1 + δk̂_D)·k_f·E|u_r| is (1 + δk̂_D) times the model's;
        // Var e at σ_u² plus the share of the spread the window holds (SpreadMemory, stepped
        // above)
        let mut fin = fin_remainder_at(
            &self.x,
            process.vehicle(),
            f_step.unwrap_or(process.last_jacobian()),
            cfg.fin_remainder_tau,
            sigma_u,
            spread,
            &at.rot,
        );
        if f_step.is_some() {
            if let Some(g) = &mut fin {
                *g *= 1.0 + dk_d;
            }
        }
        let q_nu = match f_step {
            Some(f) => process.body_noise(cfg, f, &nav, &next, &c, dt),
            None => process.body_noise_last(cfg, &nav, &next, &c, dt),
        };
        if next.iter().all(|v| v.is_finite()) {
            self.x.fixed_rows_mut::<12>(0).copy_from(&next);
        }
        let mut g = process.current_jacobian();
        let mut g_d = process.vertical_current_jacobian();
        if let Some((_, dg)) = &at_factor {
            let mut rows = g.fixed_view_mut::<6, 2>(6, 0);
            rows += dg.fixed_view::<6, 2>(0, 0);
            g_d += dg.column(2);
        }
        if let Some((f3, g3)) = record {
            f3.copy_from(f_step.unwrap_or(process.last_jacobian()));
            g3.fixed_view_mut::<12, 2>(0, 0).copy_from(&g);
            if vertical_current_on(cfg) {
                g3.fixed_view_mut::<6, 1>(6, 2).copy_from(&g_d);
            }
        }
        if vertical_current_on(cfg) {
            apply_vertical_current(self.p.write(), &g_d, dt);
        }
        apply_buoy_drift(&mut self.x, self.p.write(), dt);
        let d = self.decay.get(cfg, dt);
        for i in 12..N {
            self.x[i] *= d[i];
        }
        let qd = process_noise_for(cfg, dt, d, &q_nu);
        // Φ to the Heun step's order (process::heun_linearisation), built inside the
        // prediction from F and G; the states beyond `live` are off: the prediction over the
        // leading ones only, the same bits (`predict_covariance_heun_upper_live`)
        let f = f_step.unwrap_or(process.last_jacobian());
        let (p, coupling) = (self.p.write(), Some((&g, CURRENT)));
        match live(cfg) {
            VERTICAL_CURRENT => predict_covariance_heun_upper_live::<N, VERTICAL_CURRENT>(
                p, f, coupling, dt, d, &qd,
            ),
            MISMATCH => {
                predict_covariance_heun_upper_live::<N, MISMATCH>(p, f, coupling, dt, d, &qd)
            }
            _ => predict_covariance_heun_upper_live::<N, N>(p, f, coupling, dt, d, &qd),
        }
        if let Some(g) = &fin {
            apply_fin_remainder(self.p.write(), g, dt);
        }
        process.set_fin_remainder(fin.unwrap_or_else(Vector6::zeros));
        self.p.condition(&mut self.x, caps)
    }

    /// Fuses one measurement through the shared update step, P checked against
    /// [`bias_caps`]`(cfg)` (and its verdict forgotten: those caps are built here).
    pub fn fuse(
        &mut self,
        kind: &MeasurementKind,
        cfg: &NavConfig,
        gates: &[f64; 4],
        ctx: &Context,
    ) -> Option<UpdateResult> {
        self.p.forget();
        let r = self.fuse_tracked(kind, cfg, &bias_caps(cfg), gates, ctx);
        self.p.forget();
        r
    }

    /// [`TightFilter::fuse`] with `caps` = [`bias_caps`]`(cfg)` given (as
    /// [`TightFilter::predict_step_capped`]), through [`Covariance::tracked`]: P's verdict
    /// (every variance positive and at most its cap, as a [`condition`](super::process::condition) that returned true
    /// found it, with nothing but these updates since) is kept current. While it holds,
    /// the update's P needs no check against them: each new variance is P_ii − Σ_a W_ia²,
    /// subtracted term by term with one rounding each — never above P_ii, since W_ia² ≥ 0
    /// and rounding is monotone — and checked positive (NaN fails) before anything is
    /// written; a gated or refused update leaves P as it was. So only the state is kept in
    /// its chart ([`keep_in_chart`](super::process::keep_in_chart)), and P and x̂ get the bits the checked update gives them
    /// (`condition`'s check was ≈ 160 instructions of each of the four or five updates a
    /// cycle). Without the verdict it always checks, and keeps `condition`'s. `caps` must be
    /// the ones of the prediction or update that reached the verdict (the navigator's are
    /// fixed per configuration).
    pub fn fuse_tracked(
        &mut self,
        kind: &MeasurementKind,
        cfg: &NavConfig,
        caps: &StateN,
        gates: &[f64; 4],
        ctx: &Context,
    ) -> Option<UpdateResult> {
        let mut b = Batch::default();
        if !fill_batch(&mut b, &self.x, kind, cfg, ctx) {
            return None;
        }
        let g = gates[b.m];
        // the states beyond `live` are off: the update over the leading ones only, the
        // same bits (`update_upper_live`)
        let res = self.p.tracked(&mut self.x, caps, |x, p| match live(cfg) {
            VERTICAL_CURRENT => fuse_live::<VERTICAL_CURRENT, 32>(kind, x, p, &b, g),
            MISMATCH => fuse_live::<MISMATCH, 36>(kind, x, p, &b, g),
            _ => fuse_live::<N, 40>(kind, x, p, &b, g),
        });
        Some(res)
    }

    /// The covariance, exactly symmetric (its upper triangle mirrored).
    pub fn covariance(&self) -> CovN {
        let mut p = *self.p;
        super::update::mirror_lower(&mut p);
        p
    }

    /// Initialises buoy `i`'s position states to a first broadcast position `pos` (valid
    /// `lag` seconds ago: moved on by the surface-current estimate) with the fix variance per
    /// axis, uncorrelated with everything else. False for a buoy without states.
    pub fn init_buoy(&mut self, i: usize, pos: &Vector3<f64>, lag: f64, cfg: &NavConfig) -> bool {
        let Some(bi) = buoy_index(i) else {
            return false;
        };
        let var = fix_variance(cfg);
        for a in 0..2 {
            self.x[bi + a] = pos[a] + self.x[SURFACE + a] * lag;
            self.decouple(bi + a, var);
        }
        self.buoy_ready[i] = true;
        self.last_fix[i] = pos.xy();
        true
    }

    /// Decouples the states that `new` switches off and `old` had on (the vertical current,
    /// a mismatch factor: σ > 0 → 0): each goes back to its prior mean (zero) with the floor
    /// variance of [`initial_covariance`] and no correlation, which is what "off" means
    /// ([`vertical_current_on`], [`mismatch_on`]: uncoupled, at zero, the filter the one
    /// without it) and what the updates' and the prediction's loops over the [`live`] states
    /// rely on. A state switched on (σ 0 → > 0) starts at its prior: it was off, so at zero and
    /// uncorrelated; its variance goes from the floor to the new σ² of [`initial_covariance`].
    /// Why: a random constant has no process noise, so from the floor it would never move.
    /// Whatever it switches, the caps' verdict is forgotten: `new` may bring new caps.
    pub fn switch_states(&mut self, old: &NavConfig, new: &NavConfig) {
        self.p.forget();
        let p0 = initial_covariance(new);
        let vertical = std::iter::once((
            VERTICAL_CURRENT,
            old.vertical_current_sigma,
            new.vertical_current_sigma,
        ));
        let factors =
            (0..FACTORS).map(|k| (MISMATCH + k, old.mismatch_sigma[k], new.mismatch_sigma[k]));
        for (i, was, now) in vertical.chain(factors) {
            if was > 0.0 && !(now > 0.0) {
                self.x[i] = 0.0;
                self.decouple(i, p0[(i, i)]);
            } else if !(was > 0.0) && now > 0.0 {
                self.p.write()[(i, i)] = p0[(i, i)];
            }
        }
    }

    /// Controlled re-initialisation of the horizontal position to a two-circle fix with
    /// variance `var` per axis: cross-covariances of x and y are cleared.
    pub fn reset_position(&mut self, xy: &Vector2<f64>, var: f64) {
        self.x[state::X] = xy.x;
        self.x[state::Y] = xy.y;
        for i in [state::X, state::Y] {
            self.decouple(i, var);
        }
    }

    /// State `i` decoupled from every other (its row and column of P zero) with variance
    /// `var`: a reset of its confidence (the mean stays).
    pub fn decouple(&mut self, i: usize, var: f64) {
        let p = self.p.write();
        for j in 0..N {
            p[(i, j)] = 0.0;
            p[(j, i)] = 0.0;
        }
        p[(i, i)] = var;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kept decay factors are [`decay`]'s bit for bit through a run of steps whose `dt`
    /// and configuration change (a time constant, the vertical current switched on, back to
    /// the first): each asked value recomputed when any input changed, kept otherwise.
    #[test]
    fn the_kept_decay_is_decay_whatever_changes() {
        let a = NavConfig::default();
        let b = NavConfig {
            current_tau: a.current_tau * 0.5,
            ..a.clone()
        };
        let c = NavConfig {
            vertical_current_sigma: 0.01,
            ..a.clone()
        };
        assert!(!vertical_current_on(&a) && vertical_current_on(&c));
        let mut memo = DecayMemo::default();
        let steps = [
            (&a, 0.02),
            (&a, 0.02),
            (&a, 0.01),
            (&b, 0.01),
            (&c, 0.01),
            (&a, 0.02),
        ];
        let mut last: Option<StateN> = None;
        for (k, (cfg, dt)) in steps.into_iter().enumerate() {
            let want = decay(cfg, dt);
            let got = *memo.get(cfg, dt);
            let bits = |v: &StateN| v.iter().map(|e| e.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "step {k}");
            if k > 0 {
                // each change of input changes the factors here: a stale memo would fail
                assert_eq!(last == Some(want), k == 1, "step {k}");
            }
            last = Some(want);
        }
    }

    /// The σ of ν_r is √(aᵀPa) with the dense a over [ν₁, c_N, c_E, c_D] and a symmetric P
    /// (the function reads the upper triangle only: the lower one is poisoned); its u_r is
    /// [`relative_surge_sigma`] when the vertical current has no variance.
    #[test]
    fn relative_velocity_sigma_is_the_quadratic_form() {
        let mut x = StateN::zeros();
        x[state::PHI] = 0.1;
        x[state::THETA] = -0.2;
        x[state::PSI] = 2.0;
        let idx = [
            state::U,
            state::V,
            state::W,
            CURRENT,
            CURRENT + 1,
            VERTICAL_CURRENT,
        ];
        // a positive definite 6 × 6 on those states, the rest of P identity
        let l = SMatrix::<f64, 6, 6>::from_fn(|i, j| {
            if j <= i {
                0.01 * (1.0 + (i * 7 + j * 3) as f64 % 5.0) / (1.0 + (i - j) as f64)
            } else {
                0.0
            }
        });
        let small = l * l.transpose();
        let mut p = CovN::identity();
        for i in 0..6 {
            for j in 0..6 {
                let (a, b) = (idx[i], idx[j]);
                p[(a, b)] = if a <= b { small[(i, j)] } else { f64::NAN };
            }
        }
        let t = crate::vehicle::kinematics::EulerTrig::new(0.1, -0.2, 2.0);
        let r = crate::vehicle::kinematics::rotation(&t);
        let s = relative_velocity_sigma(&x, &p);
        for i in 0..3 {
            let mut a = nalgebra::SVector::<f64, 6>::zeros();
            a[i] = 1.0;
            for k in 0..3 {
                a[3 + k] = -r[(k, i)];
            }
            let want = (a.transpose() * small * a)[0].sqrt();
            assert!((s[i] - want).abs() < 1e-14, "{i}: {} vs {want}", s[i]);
        }
        for j in 0..6 {
            let (a, b) = (idx[j].min(VERTICAL_CURRENT), VERTICAL_CURRENT);
            p[(a, b)] = 0.0;
        }
        let s = relative_velocity_sigma(&x, &p);
        assert!((s[0] - relative_surge_sigma(&x, &p)).abs() < 1e-15);
        p[(state::U, state::U)] = f64::NAN;
        assert_eq!(relative_velocity_sigma(&x, &p)[0], 0.0);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]

        /// The prediction step's shared [`StepAttitude`] gives the bits each of its users
        /// computed for itself: [`relative_surge_sigma`] as first written (ψ's `sin_cos`
        /// and θ's `cos`), [`relative_velocity_sigma`] and [`filter_fin_remainder`] (at a config
        /// whose spread is zero) from their own `EulerTrig` and R, over random angles (beyond ±π too), velocities, currents and
        /// covariances.
        #[test]
        fn the_step_attitude_gives_each_users_own_bits(
            angles in proptest::collection::vec(-7.0f64..7.0, 3),
            nu in proptest::collection::vec(-2.0f64..2.0, 6),
            cur in proptest::collection::vec(-0.5f64..0.5, 3),
            l in proptest::collection::vec(-0.1f64..0.1, 36),
        ) {
            let mut x = StateN::zeros();
            x[state::PHI] = angles[0];
            x[state::THETA] = angles[1];
            x[state::PSI] = angles[2];
            for (i, v) in nu.iter().enumerate() {
                x[state::U + i] = *v;
            }
            x[CURRENT] = cur[0];
            x[CURRENT + 1] = cur[1];
            x[VERTICAL_CURRENT] = cur[2];
            let idx = [state::U, state::V, state::W, CURRENT, CURRENT + 1, VERTICAL_CURRENT];
            let l = SMatrix::<f64, 6, 6>::from_fn(|i, j| if j <= i { l[i * 6 + j] } else { 0.0 });
            let small = l * l.transpose();
            let mut p = CovN::identity();
            for i in 0..6 {
                for j in 0..6 {
                    p[(idx[i], idx[j])] = small[(i, j)];
                }
            }
            // relative_surge_sigma as first written
            let (theta, psi) = (x[state::THETA], x[state::PSI]);
            let ((sp, cp), ct) = (psi.sin_cos(), theta.cos());
            let (a_n, a_e) = (-cp * ct, -sp * ct);
            let (u, n, e) = (state::U, CURRENT, CURRENT + 1);
            let var = p[(u, u)]
                + a_n * a_n * p[(n, n)]
                + a_e * a_e * p[(e, e)]
                + 2.0 * (a_n * p[(u, n)] + a_e * p[(u, e)] + a_n * a_e * p[(n, e)]);
            let want = if var.is_finite() && var > 0.0 { var.sqrt() } else { 0.0 };
            let at = StepAttitude::of(&x);
            let sigma_u = relative_surge_sigma_at(&p, &at.trig);
            proptest::prop_assert_eq!(sigma_u.to_bits(), want.to_bits());
            proptest::prop_assert_eq!(relative_surge_sigma(&x, &p).to_bits(), want.to_bits());
            // relative_velocity_sigma and filter_fin_remainder with their own EulerTrig and R
            let t = crate::vehicle::kinematics::EulerTrig::new(angles[0], angles[1], angles[2]);
            let r = crate::vehicle::kinematics::rotation(&t);
            let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
            proptest::prop_assert_eq!(
                bits(&relative_velocity_sigma_at(&p, &at.rot)),
                bits(&relative_velocity_sigma_at(&p, &r))
            );
            let vehicle = crate::vehicle::Vehicle::new(crate::vehicle::VehicleParams::default());
            let f = SMatrix::<f64, 12, 12>::from_fn(|i, j| -0.1 * (1 + i + 2 * j) as f64);
            let own = fin_remainder_at(&x, &vehicle, &f, 30.0, want, 0.0, &r);
            let shared = fin_remainder_at(&x, &vehicle, &f, 30.0, sigma_u, 0.0, &at.rot);
            proptest::prop_assert_eq!(
                own.map(|g| bits(g.as_slice())),
                shared.map(|g| bits(g.as_slice()))
            );
            // no current states: the spread is zero and the filter's remainder is at σ_u
            let still = NavConfig {
                current_sigma: 0.0,
                vertical_current_sigma: 0.0,
                fin_remainder_tau: 30.0,
                ..NavConfig::default()
            };
            proptest::prop_assert_eq!(fin_remainder_spread(&still, &at.rot), 0.0);
            proptest::prop_assert_eq!(
                filter_fin_remainder(&x, &p, &vehicle, &f, &still, 1.0).map(|g| bits(g.as_slice())),
                shared.map(|g| bits(g.as_slice()))
            );
            // with them, the spread enters as σ_e² = σ_u² + spread
            let moving = NavConfig {
                current_sigma: 0.03,
                current_tau: 30.0,
                ..still.clone()
            };
            let spread = fin_remainder_spread(&moving, &at.rot);
            proptest::prop_assert!(spread > 0.0 || at.rot[(0, 0)].hypot(at.rot[(1, 0)]) == 0.0);
            let wide = (sigma_u * sigma_u + spread).sqrt();
            proptest::prop_assert_eq!(
                filter_fin_remainder(&x, &p, &vehicle, &f, &moving, 1.0).map(|g| bits(g.as_slice())),
                fin_remainder_at(&x, &vehicle, &f, 30.0, wide, 0.0, &at.rot)
                    .map(|g| bits(g.as_slice()))
            );
        }
    }

    /// The stabilizers' remainder's spread over its correlation time: q_ur·τ/2 by hand
    /// (level: the horizontal current's 2σ²/τ alone; pitched: cos²θ of it plus sin²θ of the
    /// vertical current's), zero without a remainder time or with the current states off;
    /// and the prediction's remainder is [`fin_remainder_at`] at σ_e = √(σ_u² + spread),
    /// larger than at σ_u at the kink (û_r = 0) and within 10⁻³ of it far from the kink.
    #[test]
    fn the_fin_remainder_spreads_over_its_correlation_time() {
        let mut cfg = NavConfig {
            current_sigma: 0.03,
            current_tau: 30.0,
            vertical_current_sigma: 0.0,
            fin_remainder_tau: 30.0,
            ..NavConfig::default()
        };
        let h = 2.0 * 0.03 * 0.03 / 30.0;
        let level = nalgebra::Matrix3::identity();
        assert!((fin_remainder_spread(&cfg, &level) - h * 15.0).abs() < 1e-18);
        let theta: f64 = 0.3;
        let t = crate::vehicle::kinematics::EulerTrig::new(0.1, theta, 2.0);
        let rot = crate::vehicle::kinematics::rotation(&t);
        let want = theta.cos().powi(2) * h * 15.0;
        assert!((fin_remainder_spread(&cfg, &rot) - want).abs() < 1e-15 * want.max(1.0));
        cfg.vertical_current_sigma = 0.01;
        cfg.vertical_current_tau = 10.0;
        let v = 2.0 * 0.01 * 0.01 / 10.0;
        let want = (theta.cos().powi(2) * h + theta.sin().powi(2) * v) * 15.0;
        assert!((fin_remainder_spread(&cfg, &rot) - want).abs() < 1e-15 * want.max(1.0));
        let mut off = cfg.clone();
        off.fin_remainder_tau = 0.0;
        assert_eq!(fin_remainder_spread(&off, &rot), 0.0);
        off.fin_remainder_tau = f64::NAN;
        assert_eq!(fin_remainder_spread(&off, &rot), 0.0);
        // no current states: no spread (the filter's remainder at σ_u alone, below)
        let mut still = cfg.clone();
        still.current_sigma = 0.0;
        still.vertical_current_sigma = 0.0;
        assert_eq!(fin_remainder_spread(&still, &rot), 0.0);

        let vehicle = crate::vehicle::Vehicle::new(crate::vehicle::VehicleParams::default());
        assert!(vehicle.damping.fin_lift != 0.0);
        let f = SMatrix::<f64, 12, 12>::from_fn(|i, j| -0.1 * (1 + i + 2 * j) as f64);
        let mut p = CovN::identity() * 1e-6;
        p[(state::U, state::U)] = 2e-4;
        let mut x = StateN::zeros();
        x[state::V] = 0.05;
        x[state::W] = -0.04;
        let at = StepAttitude::of(&x);
        let sigma_u = relative_surge_sigma_at(&p, &at.trig);
        let spread = fin_remainder_spread(&cfg, &at.rot);
        assert!(spread > 0.0);
        let bits =
            |g: Option<Vector6<f64>>| g.map(|g| g.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        let wide = (sigma_u * sigma_u + spread).sqrt();
        let mut kink = 0.0;
        for u in [0.0, 0.5] {
            x[state::U] = u;
            let filter = filter_fin_remainder(&x, &p, &vehicle, &f, &cfg, 1.0);
            assert_eq!(
                bits(filter),
                bits(fin_remainder_at(&x, &vehicle, &f, 30.0, wide, 0.0, &at.rot))
            );
            let (with, without) = (
                filter.unwrap(),
                filter_fin_remainder(&x, &p, &vehicle, &f, &still, 1.0).unwrap(),
            );
            if u == 0.0 {
                // at the kink Var e = σ²(1 − 2/π): g larger by σ_e/σ_u on every fin row
                for i in [1, 2, 4, 5] {
                    let ratio = with[i] / without[i];
                    assert!((ratio - wide / sigma_u).abs() < 1e-9, "{i}: {ratio}");
                }
                kink = with.norm();
            } else {
                // far from it (û_r 15 σ_e) both are negligible against the kink's
                assert!(
                    with.norm() < 1e-6 * kink && without.norm() <= with.norm(),
                    "{with} {without}"
                );
            }
        }
    }

    /// States for the damping factor's Jacobian: the transit (u_r 1 m/s), at the
    /// stabilizers' kink under the filter's σ (u_r 0.01 m/s against σ 0.02), and reversing,
    /// each with an attitude, body rates and a current in all three axes.
    fn damping_factor_states() -> [(State12, Vector3<f64>); 3] {
        let c = Vector3::new(0.12, -0.07, 0.015);
        let transit = State12::from_column_slice(&[
            10.0, -4.0, 12.0, 0.03, -0.05, 0.7, 1.1, 0.04, -0.03, 0.01, -0.02, 0.03,
        ]);
        let mut kink = State12::from_column_slice(&[
            0.0, 0.0, 8.0, -0.02, 0.04, -1.2, 0.0, -0.02, 0.01, -0.005, 0.01, -0.02,
        ]);
        let t = crate::vehicle::kinematics::EulerTrig::new(kink[3], kink[4], kink[5]);
        let vc = crate::vehicle::kinematics::rotation(&t).transpose() * c;
        kink[state::U] = vc.x + 0.01;
        let reverse = State12::from_column_slice(&[
            -3.0, 2.0, 5.0, 0.1, 0.2, 2.5, -0.4, 0.1, 0.05, 0.02, 0.03, -0.04,
        ]);
        [(transit, c), (kink, c), (reverse, -c)]
    }

    /// The damping factor's F and G columns ([`damping_factor_jacobian`]) are the Jacobian
    /// of the prediction mean's term δk̂_D·J_D in x and in the current: against central
    /// differences (h = 10⁻⁶) of the factors' rate correction of the mean
    /// (`MismatchColumns::all_orders`, what [`TightFilter::predict`] integrates) in each of
    /// the 12 states and the 3 current components, at δk̂ = (−0.05, 0.15, 0, 0) (the thrust
    /// factor's column does not depend on x; the masses' scale is 1), under the filter's
    /// statistically linearised drag and stabilizer terms, at [`damping_factor_states`].
    /// Agreement to 10⁻⁶ of the largest entry; the columns are not trivially zero (the ν
    /// columns, the attitude's through Rᵀc and the current's); and none without a damping
    /// factor (δk̂_D = 0, or its column zero).
    #[test]
    fn the_damping_factor_jacobian_is_the_means_derivative_in_x_and_c() {
        use crate::nav::config::ProcessKind;
        let vehicle = crate::vehicle::Vehicle::new(crate::vehicle::VehicleParams::default());
        let mut process = Process::new(vehicle, ProcessKind::Vehicle, 0.0);
        process.set_fin_speed_sigma(0.02);
        process.set_drag_sigma([0.02, 0.01, 0.005]);
        let tau = Vector6::new(20.0, 1.0, -3.0, 0.0, 0.5, -0.4);
        let dk = SVector::<f64, FACTORS>::new(-0.05, 0.15, 0.0, 0.0);
        let dt = 0.02;
        let rate_and_column = |process: &mut Process, x: &State12, c: &Vector3<f64>| {
            let (f, next) = process.linearise_and_propagate(x, &tau, c, dt);
            let f = *f;
            let j = process.mismatch_columns(&f, x, &next, &tau, c, dt);
            (
                process.mismatch_all_orders(&j, &dk).0,
                j.column(1).into_owned(),
            )
        };
        let h = 1e-6;
        for (x, c) in damping_factor_states() {
            let (_, j_damping) = rate_and_column(&mut process, &x, &c);
            assert!(j_damping.norm() > 0.0);
            let mut xn = StateN::zeros();
            xn.fixed_rows_mut::<12>(0).copy_from(&x);
            let at = StepAttitude::of(&xn);
            let vehicle = process.vehicle().clone();
            let (df, dg) =
                damping_factor_jacobian(&vehicle, &x, &at, &c, dk[1], &j_damping).unwrap();
            let scale = df.amax().max(dg.amax());
            assert!(scale > 1e-3, "{scale}");
            let tol = 1e-6 * scale;
            for k in 0..15 {
                let (mut xp, mut xm, mut cp, mut cm) = (x, x, c, c);
                if k < 12 {
                    xp[k] += h;
                    xm[k] -= h;
                } else {
                    cp[k - 12] += h;
                    cm[k - 12] -= h;
                }
                let fd = (rate_and_column(&mut process, &xp, &cp).0
                    - rate_and_column(&mut process, &xm, &cm).0)
                    / (2.0 * h);
                let got: Vector6<f64> = if k < 12 {
                    df.column(k).into_owned()
                } else {
                    dg.column(k - 12).into_owned()
                };
                for i in 0..6 {
                    assert!(
                        (got[i] - fd[i]).abs() <= tol,
                        "state {k}, row {i}: {} against {} (x {x:?})",
                        got[i],
                        fd[i]
                    );
                }
            }
            // the ν columns, the attitude's (through Rᵀc) and the current's carry the term
            assert!(df.fixed_view::<6, 6>(0, 6).amax() > 1e-3);
            assert!(df.fixed_view::<6, 3>(0, 3).amax() > 1e-6);
            assert!(dg.amax() > 1e-4);
            assert_eq!(df.fixed_view::<6, 3>(0, 0).amax(), 0.0);
            // no damping factor: no term
            assert!(damping_factor_jacobian(&vehicle, &x, &at, &c, 0.0, &j_damping).is_none());
            let none = Vector6::zeros();
            assert!(damping_factor_jacobian(&vehicle, &x, &at, &c, dk[1], &none).is_none());
        }
    }

    /// [`TightFilter::predict`] linearises at the damping factor's estimate: the F it returns
    /// (and predicts P with) is the model's plus [`damping_factor_jacobian`]'s rows, the
    /// recorded G's current columns the model's plus its columns; at δk̂_D = 0 both are the
    /// model's to the bit; and the stabilizers' remainder it adds (`Process::fin_remainder`)
    /// is [`fin_remainder_at`] with that F (its damping and restoring read there) times
    /// 1 + δk̂_D (the truth's stabilizer force scales with k_D).
    #[test]
    fn predict_takes_f_and_g_at_the_damping_factors_estimate() {
        use crate::nav::config::ProcessKind;
        let cfg = NavConfig {
            mismatch_sigma: [0.05, 0.15, 0.1, 0.02],
            vertical_current_sigma: 0.01,
            vertical_current_tau: 10.0,
            fin_remainder_tau: 30.0,
            ..NavConfig::default()
        };
        let tau = Vector6::new(20.0, 1.0, -3.0, 0.0, 0.5, -0.4);
        let dt = 0.02;
        for (x, c) in damping_factor_states() {
            let run = |dk_d: f64| {
                let vehicle =
                    crate::vehicle::Vehicle::new(crate::vehicle::VehicleParams::default());
                let mut process = Process::new(vehicle, ProcessKind::Vehicle, 0.1);
                let mut filter = TightFilter::new(&x, &cfg);
                filter.x[CURRENT] = c.x;
                filter.x[CURRENT + 1] = c.y;
                filter.x[VERTICAL_CURRENT] = c.z;
                filter.x[MISMATCH + 1] = dk_d;
                let before = (filter.x, filter.covariance());
                let (f, g3) = filter.predict(&mut process, &tau, dt, &cfg);
                (before, f, g3, process)
            };
            let (_, f0, g0, p0) = run(0.0);
            assert_eq!(f0, *p0.last_jacobian());
            let model_g = p0.current_jacobian();
            assert_eq!(
                g0.fixed_view::<12, 2>(0, 0),
                model_g.fixed_view::<12, 2>(0, 0)
            );
            let dk_d = 0.15;
            let ((before, p_before), f1, g1, p1) = run(dk_d);
            let nav: State12 = before.fixed_rows::<12>(0).into_owned();
            let at = StepAttitude::of(&before);
            let j = p1.mismatch_columns(p1.last_jacobian(), &nav, &nav, &tau, &c, dt);
            let (df, dg) = damping_factor_jacobian(
                p1.vehicle(),
                &nav,
                &at,
                &c,
                dk_d,
                &j.column(1).into_owned(),
            )
            .unwrap();
            let mut want = *p1.last_jacobian();
            let mut rows = want.fixed_view_mut::<6, 12>(6, 0);
            rows += df;
            assert_eq!(f1, want);
            assert!(f1 != *p1.last_jacobian());
            let g = p1.current_jacobian();
            for k in 0..2 {
                for i in 0..6 {
                    assert_eq!(g1[(6 + i, k)], g[(6 + i, k)] + dg[(i, k)]);
                }
            }
            for i in 0..6 {
                assert_eq!(
                    g1[(6 + i, 2)],
                    p1.vertical_current_jacobian()[i] + dg[(i, 2)]
                );
            }
            let sigma_u = relative_surge_sigma_at(&p_before, &at.trig);
            // the spread at the share a fresh filter's memory holds after this one step
            let mu = before[state::U] - (at.rot.transpose() * current(&before)).x;
            let w = SpreadMemory::default().step(mu, sigma_u, cfg.fin_remainder_tau, dt);
            let spread = w * fin_remainder_spread(&cfg, &at.rot);
            let tau_e = cfg.fin_remainder_tau;
            let at_f1 =
                fin_remainder_at(&before, p1.vehicle(), &f1, tau_e, sigma_u, spread, &at.rot);
            let want = at_f1.unwrap() * (1.0 + dk_d);
            assert_eq!(p1.fin_remainder(), want);
            assert!(want.norm() > 0.0);
        }
    }

    /// The buoy drift as first written: rows b += dt·row v(b) over all of P, then columns
    /// b += dt·column v(b), then the buoy block averaged with its transpose.
    fn drift_reference(x: &mut StateN, p: &mut CovN, dt: f64) {
        for i in 0..BUOY_STATES {
            let b = BUOY + 3 * i;
            x[b] += x[SURFACE] * dt;
            x[b + 1] += x[SURFACE + 1] * dt;
        }
        for i in 0..BUOY_STATES {
            for a in 0..2 {
                let (b, v) = (BUOY + 3 * i + a, SURFACE + a);
                for c in 0..N {
                    p[(b, c)] += dt * p[(v, c)];
                }
            }
        }
        for i in 0..BUOY_STATES {
            for a in 0..2 {
                let (b, v) = (BUOY + 3 * i + a, SURFACE + a);
                for r in 0..N {
                    p[(r, b)] += dt * p[(r, v)];
                }
            }
        }
        for i in 0..BUOY_STATES {
            for a in 0..2 {
                let r = BUOY + 3 * i + a;
                for j in 0..BUOY_STATES {
                    for bb in 0..2 {
                        let c = BUOY + 3 * j + bb;
                        if c > r {
                            let m = 0.5 * (p[(r, c)] + p[(c, r)]);
                            p[(r, c)] = m;
                            p[(c, r)] = m;
                        }
                    }
                }
            }
        }
    }

    /// [`apply_mismatch`] as first written (each ν row's sum per element, from the factor
    /// rows gathered first): the bits the restructured form must give.
    fn apply_mismatch_reference(p: &mut CovN, j: &SMatrix<f64, 6, FACTORS>, dt: f64) {
        const K: usize = FACTORS;
        let g: [[f64; K]; 6] = std::array::from_fn(|r| std::array::from_fn(|k| j[(r, k)] * dt));
        // rows of the factor states of P before (the upper triangle's columns)
        let rk: [[f64; N]; K] = std::array::from_fn(|k| {
            std::array::from_fn(|c| super::super::update::upper(p, MISMATCH + k, c))
        });
        let gr = |i: usize, c: usize| -> f64 { (0..K).map(|k| g[i][k] * rk[k][c]).sum() };
        // the ν block first (both triangles: inside the navigation block), from P before
        for i in 0..6 {
            for jj in i..6 {
                let (a, b) = (6 + i, 6 + jj);
                let mut gpg = 0.0;
                for k in 0..K {
                    for l in 0..K {
                        gpg += g[i][k] * g[jj][l] * rk[k][MISMATCH + l];
                    }
                }
                let v = p[(a, b)] + gr(i, b) + gr(jj, a) + gpg;
                p[(a, b)] = v;
                p[(b, a)] = v;
            }
        }
        // the ν rows against every other column: P_ac += dt·Σ_k J_ak P_kc (c outside ν); inside
        // the navigation block both triangles, outside it the upper one (a < c)
        for i in 0..6 {
            let a = 6 + i;
            for c in 0..6 {
                let v = p[(a, c)] + gr(i, c);
                p[(a, c)] = v;
                p[(c, a)] = v;
            }
            for c in 12..N {
                p[(a, c)] += gr(i, c);
            }
        }
    }

    /// [`SpreadMemory`] as its docs describe it: the whole spread on a cruise and in a hold
    /// parked off the kink; on an approach from a cruise the kink's memory (≈ 0 far from the
    /// kink) until the memory reaches 1/2; from there the weight regrows to 1 over τ/2; a
    /// non-finite input leaves the memory as it was.
    #[test]
    fn spread_memory_holds_the_spread_back_only_on_an_approach_from_a_cruise() {
        let (sigma_u, tau, dt) = (0.01, 30.0, 0.02);
        let steps = |s: f64| (s / dt).round() as usize;
        // a hold parked 1.5 σ_u off the kink, from the start: the whole spread
        let mut hold = SpreadMemory::default();
        for _ in 0..steps(20.0) {
            assert_eq!(hold.step(1.5 * sigma_u, sigma_u, tau, dt), 1.0);
        }
        // a cruise at 20 σ_u, long enough (80 s) for the fresh memory's 1 to decay: the
        // whole spread
        let mut m = SpreadMemory::default();
        for _ in 0..steps(80.0) {
            assert_eq!(m.step(0.2, sigma_u, tau, dt), 1.0);
        }
        // a deceleration to the kink over 20 s (crossing expected within τ/2 from 15 σ_u on)
        let mut held_back = false;
        let mut end = None;
        for k in 1..=steps(20.0) {
            let mu = 0.2 * (1.0 - k as f64 * dt / 20.0);
            let w = m.step(mu, sigma_u, tau, dt);
            if mu > 0.05 && mu < 0.12 {
                assert!(m.approach && w < 0.01, "mu {mu}: weight {w}");
                held_back = true;
            }
            if end.is_none() && !m.approach && held_back {
                end = Some(k);
                // the approach ends where the kink's memory reaches 1/2 (|û_r| ≈ 0.95 σ_u)
                assert!(
                    w >= 0.5 && mu < 1.2 * sigma_u && mu > 0.5 * sigma_u,
                    "{mu} {w}"
                );
            }
            if end.is_some() {
                break;
            }
        }
        assert!(held_back && end.is_some());
        // parked 1.5 σ_u off the kink after it: the weight regrows to 1 over τ/2
        let mut last = m.weight();
        for k in 1..=steps(0.5 * tau) {
            let w = m.step(1.5 * sigma_u, sigma_u, tau, dt);
            assert!(w >= last - 1e-12 || w >= k as f64 * dt / (0.5 * tau) - 1e-12);
            if k == steps(0.25 * tau) {
                assert!(w > 0.4 && w < 1.0, "{w}");
            }
            last = w;
        }
        assert_eq!(m.step(1.5 * sigma_u, sigma_u, tau, dt), 1.0);
        // a non-finite input: the memory unchanged
        let before = m;
        for (mu, s, t, h) in [
            (f64::NAN, sigma_u, tau, dt),
            (0.1, 0.0, tau, dt),
            (0.1, sigma_u, f64::INFINITY, dt),
            (0.1, sigma_u, tau, f64::NAN),
        ] {
            assert_eq!(m.step(mu, s, t, h), before.weight());
            assert_eq!(m, before);
        }
    }

    /// A positive definite N × N covariance from `seed` (A Aᵀ + 0.1 I, A's entries cycled
    /// from the seed and scaled by row): the congruence proptests' P.
    fn spd_from(seed: &[f64]) -> CovN {
        let a = CovN::from_fn(|i, j| seed[(i * 5 + j * 3) % seed.len()] * (1.0 + (i % 4) as f64));
        a * a.transpose() + CovN::identity() * 0.1
    }

    /// A sparse congruence `apply` against its dense result `want`: within `tol` on every
    /// element kept current (the upper triangle and the navigation block), reading only those
    /// (a NaN in the rest of the lower triangle gives the same bits) and leaving that rest
    /// untouched.
    fn sparse_congruence_matches(
        p0: &CovN,
        want: &CovN,
        tol: &CovN,
        apply: impl Fn(&mut CovN),
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        let kept = |r: usize, c: usize| r < super::super::update::rows_kept::<N>(c);
        let mut stale = *p0;
        for c in 0..N {
            for r in 0..N {
                if !kept(r, c) {
                    stale[(r, c)] = f64::NAN;
                }
            }
        }
        let mut p = *p0;
        apply(&mut p);
        apply(&mut stale);
        for c in 0..N {
            for r in 0..N {
                if kept(r, c) {
                    proptest::prop_assert!(
                        (p[(r, c)] - want[(r, c)]).abs() <= tol[(r, c)],
                        "({}, {}): {} vs {}",
                        r,
                        c,
                        p[(r, c)],
                        want[(r, c)]
                    );
                    proptest::prop_assert_eq!(stale[(r, c)].to_bits(), p[(r, c)].to_bits());
                } else {
                    proptest::prop_assert!(stale[(r, c)].is_nan(), "({}, {})", r, c);
                }
            }
        }
        Ok(())
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// The vertical current's 6-row × 1-column congruence against the dense A P Aᵀ
        /// (A = I + dt·E, E[6 + r, c_D] = g_D,r) on every element kept current (the upper
        /// triangle and the navigation block), within the rounding of the two forms (at most
        /// four non-zero terms per element in each: 16ε of |A||P||A|ᵀ bounds both errors);
        /// reading only those (a NaN in the rest of the lower triangle gives the same bits)
        /// and leaving that rest untouched.
        #[test]
        fn vertical_current_congruence_is_the_dense_one(
            seed in proptest::collection::vec(-1.0f64..1.0, 7..40),
            g in proptest::array::uniform6(-3.0f64..3.0),
            dt in 1e-4f64..0.5,
        ) {
            let p0 = spd_from(&seed);
            let g_d = Vector6::from(g);
            let mut e = CovN::identity();
            for r in 0..6 {
                e[(6 + r, VERTICAL_CURRENT)] = g_d[r] * dt;
            }
            let want = e * p0 * e.transpose();
            let tol = (e.abs() * p0.abs() * e.abs().transpose()) * (16.0 * f64::EPSILON);
            sparse_congruence_matches(&p0, &want, &tol, |p| apply_vertical_current(p, &g_d, dt))?;
        }

        /// The mismatch factors' 6-row × 4-column congruence against the dense A P Aᵀ
        /// (A = I + dt·E, E[6 + r, MISMATCH + k] = J_rk) on every element kept current, within
        /// the rounding of the two forms (at most 25 non-zero terms per element: 64ε of
        /// |A||P||A|ᵀ bounds both errors); reading only those and leaving the rest of the
        /// lower triangle untouched.
        #[test]
        fn mismatch_congruence_is_the_dense_one(
            seed in proptest::collection::vec(-1.0f64..1.0, 7..40),
            js in proptest::collection::vec(-3.0f64..3.0, 24),
            dt in 1e-4f64..0.5,
        ) {
            let p0 = spd_from(&seed);
            let j = SMatrix::<f64, 6, FACTORS>::from_column_slice(&js);
            let mut e = CovN::identity();
            for r in 0..6 {
                for k in 0..FACTORS {
                    e[(6 + r, MISMATCH + k)] = j[(r, k)] * dt;
                }
            }
            let want = e * p0 * e.transpose();
            let tol = (e.abs() * p0.abs() * e.abs().transpose()) * (64.0 * f64::EPSILON);
            sparse_congruence_matches(&p0, &want, &tol, |p| apply_mismatch(p, &j, dt))?;
        }

        /// The per-column form of the mismatch congruence gives the bits of the form as
        /// first written, on every element (the stale lower triangle NaN in both).
        #[test]
        fn mismatch_congruence_is_the_first_form_bit_for_bit(
            seed in proptest::collection::vec(-1.0f64..1.0, 7..40),
            js in proptest::collection::vec(-3.0f64..3.0, 24),
            dt in 1e-4f64..0.5,
        ) {
            let mut p0 = spd_from(&seed);
            for c in 0..N {
                for r in super::super::update::rows_kept::<N>(c)..N {
                    p0[(r, c)] = f64::NAN;
                }
            }
            let j = SMatrix::<f64, 6, FACTORS>::from_column_slice(&js);
            let (mut p1, mut p2) = (p0, p0);
            apply_mismatch_reference(&mut p1, &j, dt);
            apply_mismatch(&mut p2, &j, dt);
            for (u, v) in p1.iter().zip(p2.iter()) {
                proptest::prop_assert!(u.to_bits() == v.to_bits() || (u.is_nan() && v.is_nan()));
            }
        }

        /// The structured drift equals the straightforward one bit for bit on the upper
        /// triangle, reading only that (a NaN lower triangle gives the same result), and its
        /// portable and AVX2 copies give the same bits everywhere.
        #[test]
        fn buoy_drift_matches_the_straightforward_form(
            seed in proptest::collection::vec(-1.0f64..1.0, 7..40),
            xs in proptest::collection::vec(-10.0f64..10.0, N),
            dt in 1e-4f64..0.5,
        ) {
            let p0 = spd_from(&seed);
            let x0 = StateN::from_column_slice(&xs);
            let (mut xr, mut pr) = (x0, p0);
            drift_reference(&mut xr, &mut pr, dt);
            let mut stale = p0;
            for c in 0..N {
                for r in (c + 1)..N {
                    stale[(r, c)] = f64::NAN;
                }
            }
            // the portable copy (the AVX2 one is the dispatched call below) from the same P
            let (mut x1, mut portable) = (x0, stale);
            apply_buoy_drift_body(&mut x1, &mut portable, dt);
            let mut x = x0;
            apply_buoy_drift(&mut x, &mut stale, dt);
            proptest::prop_assert_eq!(x, xr);
            proptest::prop_assert_eq!(x1, xr);
            for (u, v) in portable.iter().zip(stale.iter()) {
                proptest::prop_assert!(u.to_bits() == v.to_bits() || (u.is_nan() && v.is_nan()));
            }
            for c in 0..N {
                for r in 0..=c {
                    proptest::prop_assert_eq!(stale[(r, c)].to_bits(), pr[(r, c)].to_bits(), "({}, {})", r, c);
                }
            }
            // from a whole P, mirrored: the straightforward form's P, exactly symmetric
            let (mut x2, mut p2) = (x0, p0);
            apply_buoy_drift(&mut x2, &mut p2, dt);
            super::super::update::mirror_lower(&mut p2);
            proptest::prop_assert_eq!(p2, pr);
            proptest::prop_assert_eq!(pr, pr.transpose());
        }
    }
}
