//! The **posterior Cramér–Rao bound (PCRLB) of the truth** (Tichavský, Muravchik & Nehorai,
//! *Posterior Cramér–Rao bounds for discrete-time nonlinear filtering*, IEEE Trans. Signal
//! Process. 46(5), 1998; "TMN" below): a lower bound on the mean-square error of *any*
//! estimator of the truth's state from the measurement stream the filter receives, computed
//! from the scenario's own noise along the true trajectory and independent of the filter's
//! tuning. It is what accuracy is judged against; the recursion run with the filter's own
//! tuned model is [`super::filter_model_bound`], a self-consistency figure only.
//!
//! # The recursion
//!
//! TMN's information recursion J_{k+1} = D²²_k − D²¹_k (J_k + D¹¹_k)⁻¹ D¹²_k becomes, for
//! additive Gaussian process noise of covariance Q_k and measurement noise R_k,
//!
//! ```text
//! J_{k+1} = (Q_k + F_k J_k⁻¹ F_kᵀ)⁻¹ + H_{k+1}ᵀ R_{k+1}⁻¹ H_{k+1}           (TMN, additive Gaussian case)
//! ```
//!
//! with F_k = ∂f/∂x and H = ∂h/∂x evaluated at the **true** state (TMN's expectations over the
//! truth's distribution are taken by averaging the bound over the Monte Carlo runs, one true
//! trajectory each). This form needs neither Q nor J invertible along the way, only R. It is
//! run in covariance form B = J⁻¹, which is the same recursion:
//!
//! ```text
//! prediction   B⁻ = F B Fᵀ + Q                        (= (Q + F J⁻¹ Fᵀ), the inverse of the first term)
//! measurement  B⁺ = (B⁻⁻¹ + hᵀ r⁻¹ h)⁻¹ = B⁻ − B⁻h (hᵀB⁻h + r)⁻¹ hᵀB⁻   (matrix inversion lemma, one scalar at a time)
//! ```
//!
//! so states known exactly (a bias of σ = 0, B = 0) and singular Q (the noiseless vehicle) are
//! handled without regularisation. [`InformationRecursion`] is this recursion on its own;
//! [`Pcrlb`] applies it to the truth.
//!
//! # The truth's state, and why
//!
//! The bound's state is every random quantity of the truth that a measurement depends on —
//! the smallest state for which the truth is Markov with white, additive noise:
//!
//! | indices | state | truth model | why it is a state |
//! |---|---|---|---|
//! | 0..12 | η, ν | eq. (6), the truth's own vehicle and current, RK4 | every sensor sees it |
//! | 12..15 | IMU velocity bias | Gauss–Markov, the channel's σ, τ (eq. 24) | correlated in time |
//! | 15..18 | attitude bias | Gauss–Markov (eq. 25) | correlated in time |
//! | 18..21 | angular-rate bias | Gauss–Markov | correlated in time |
//! | 21 | sound-speed fraction s | Gauss–Markov, shared by all buoys | correlated, common to all ranges |
//! | 22..22+n | range bias b_i per buoy | Gauss–Markov (eq. 28) | correlated in time |
//! | then 2n | buoy i's north, east | drift with the surface current + random walk σ_w | ranges and fixes see it |
//! | then 3 | gust g (north, east, down) | `[disturbance.gust]`: Gauss–Markov σ_h, τ_h / σ_v, τ_v, added to the current at the vehicle | correlated, drives ν̇ through the relative velocity |
//! | then 2 | current at the vehicle c (north, east) | `[current] at_vehicle`·f(t): a random constant c times the scenario's known variation f(t) = 1 + A sin(2πt/T) (f = 1 with a Gauss–Markov variation) | unknown to any estimator told what the filter is told; drives ν̇ through the relative velocity |
//! | then 2, with `variation = "gauss-markov"` | its variation δ_c (north, east) | Gauss–Markov σ_δ = `variation_sigma`·\|c\|, τ = `variation_tau` (`sim::current_variation`), added to c | correlated, drives ν̇ as c does |
//! | then 2 | surface current s (north, east) | `[current] surface`·f(t), likewise | unknown likewise; drives the buoys' drift |
//! | last 2, with `variation = "gauss-markov"` | its variation δ_s (north, east) | Gauss–Markov, likewise | correlated, drives the buoys' drift |
//!
//! **Process noise on the vehicle** (`[disturbance.thrust]`): each thruster's force error
//! e_i (σ_i² = σ_f²F_i² + σ_N², F_i the commanded force) held over a control period 1/f_c gives
//! ν̇ the noise M⁻¹Te (T the unit-force allocation of eq. 8, M⁻¹ the truth's, by exact
//! differences of eq. 6 in τ), treated as white with PSD M⁻¹TΣTᵀM⁻ᵀ/f_c: over a step h,
//! Q_ν = M⁻¹TΣTᵀM⁻ᵀ·h/f_c (exact for h = 1/f_c). The gust enters through
//! Φ's coupling block (I + F h/2)·G·h, G = ∂ẋ/∂current (forward differences of eq. 6). The
//! truth's vehicle carries `[disturbance.mismatch]` (`sim::truth_noise::truth_params`): the
//! bound uses the truth's own parameters, this seed's factors (`Scenario::truth_mismatch`).
//! With `draw = "fixed"` they are deterministic, known to the bound (not noise; they only
//! handicap a filter built on the unscaled model); with `draw = "per-seed"` they are random
//! states (below).
//!
//! **The mismatch factors** (`draw = "per-seed"`, [`Layout::factors`]): k = [k_T, k_D,
//! k_added, k_m], each seed's truth drawing k_i ~ N(1, σ_i²), σ_i = |1 − listed k_i|
//! (`disturbance` module docs), are four random constants of the bound (decay 1, no driving
//! noise), prior N(1, σ_i²) — the distribution they are drawn from, which is also the
//! filter's prior (`scenario::tuning::mismatch_sigma`). They enter like the gust, through the
//! coupling block (I + F h/2)·G_k·h, G_k = ∂ẋ/∂k at the truth's state and this seed's
//! factors, by forward differences of eq. (6) ([`FACTOR_STEP`]) with each factor moved in
//! `truth_params` and the force of the held codes recomputed through the moved vehicle (the
//! thrust factor acts through the force, the others through M, D and the restoring terms).
//! TMN's expectation over the factors is the Monte Carlo's average over seeds, each with
//! its own draw, as for every other random quantity of the truth. A bound that knew the
//! factors is also a lower bound (an estimator can ignore what it is told), of an easier
//! problem than the filter's: test `random_mismatch_factors_are_states_and_loosen_the_bound`.
//!
//! **The currents** are random states, not known inputs (a Bayesian CRLB over them: the
//! filter is not told either current, it estimates both, so a bound that knew them would be
//! of an easier problem than the filter's). Each is the truth's own model: with
//! `variation = "sinusoid"` a random constant times the scenario's variation f(t)
//! (deterministic and of known shape, as the scenario states it; an estimator told the shape
//! could use it, so the bound does); with `variation = "gauss-markov"` a random constant plus
//! the variation δ, a Gauss–Markov state pair per current (decay e^{−h/τ}, Q = σ_δ²(1 −
//! e^{−2h/τ}); its prior the stationary σ_δ², as the truth starts it), which no estimator knows
//! in advance. The current at the vehicle enters like the gust, through the coupling block
//! (I + F h/2)·G_{n,e}·∫f (∫f over the sub-step), its δ through (I + F h/2)·G_{n,e}·h; the
//! surface current drives buoy i's north and east by ∫f·s, a shear B ← (I + E) B (I + E)ᵀ
//! applied after the structured prediction ([`InformationRecursion::shear`]; exact because s
//! is a constant without noise, so (I + E)Φ₁ = Φ₁ + E and (I + E)Q(I + E)ᵀ = Q), and by h·δ_s,
//! the same shear on δ_s: the model is then x' = (I + E)(Φ₁x + w), the buoy drifting with
//! δ_s at the sub-step's end where the truth holds it over each 0.01 s half step (a shift of
//! ≤ one 0.02 s sub-step in a process of τ = 286.5 s on the survey: O(h/τ) = 7·10⁻⁵
//! relative, test `a_gauss_markov_current_alone_matches_its_closed_form`). The vertical current at the vehicle is not a
//! state: the filter does not estimate it either (it assumes it is the scenario's, zero in
//! every shipped scenario). In still water — no `[current] at_vehicle` and no horizontal gust
//! — the current at the vehicle is known to be zero (the scenario says so, and the filter pins
//! it there, `scenario::tuning::current_estimated`): its states then have zero rows.
//!
//! Measurement noise that is white in the truth (the channels' σ, the buoy GPS σ, the range
//! σ) is R. The buoy position a ping carries is the buoy's latest GPS fix, which the filter
//! also receives as a `BuoyFix`: its information is counted once, by the fix (H = I on the
//! buoy's state), and the range depends on the true buoy position. Deterministic inputs are
//! known, not states: the thruster codes (the filter's known input; that the controller
//! computed them from the true state is information the bound does not use), the shape of
//! a sinusoidal variation of the currents, the buoys' depths, outage windows. A lost ping or gated outlier is simply a
//! measurement that is absent or present: the bound uses exactly the measurements that arrived.
//! Multipath outliers (U(0, M) added with probability p_o) make the range noise non-Gaussian;
//! the bound counts every range at the Gaussian information 1/σ², which is at least the
//! information of the contaminated density (Fisher information is convex in the density and
//! a convolution never adds information), so it stays a lower bound — looser there.
//!
//! # Prior
//!
//! η, ν: N(x̂0, `prior_variance`·I), the distribution the filter's x̂0 is drawn from (eq. 37,
//! 0.05 read as a variance). Biases: their stationary N(0, σ²) (the truth starts them there).
//! Buoys: σ = [`BUOY_PRIOR_SIGMA`] per axis (uninformative: the filter is not told where the
//! buoys start, only their fixes). Currents (north and east of each, when
//! random): N(the scenario's, [`CURRENT_PRIOR_SIGMA`]²) per axis — the prior of an estimator
//! that is told only that it is in water a vehicle of this class can work in. The prior's
//! width is the one choice of this bound that the scenario does not dictate, and it hardly
//! matters: the currents are learned from the measurements (survey.toml, seed 1: at the end
//! of the hour the bound on the mean c̄ is 4.5 mm/s for the current at the vehicle and 2.7
//! mm/s for the surface current — only c̄ + δ is seen, and the mean of a Gauss–Markov
//! process over T is not known better than σ_δ√(2τ/T): 2.4 and 2.9 mm/s), and the survey's position bound after 20 s is 0.1053 / 0.1724 / 0.0041 m
//! with σ = 1 m/s, the same to 5·10⁻⁷ relative with σ = 0.3 or 3 m/s, against 0.1053 /
//! 0.1711 / 0.0041 m with both means known (σ = 0); measured with `SCN=survey cargo test
//! --release -p auvnav-model --lib current_prior_sensitivity -- --ignored --nocapture` (with
//! the sinusoidal variation survey.toml had before, 0.1010 / 0.1559 / 0.0041 m and 0.1005 /
//! 0.1449 / 0.0041 m known).
//!
//! # A noiseless vehicle
//!
//! When the truth's vehicle has no process noise (paper.toml: the paper lets the
//! current act on the buoys only; no `[disturbance]` gust or thrust noise), Q on η, ν is zero and the recursion accumulates information
//! about the initial state without limit: the bound on the vehicle states falls like 1/√t and
//! rewards an estimator that trusts the exact vehicle model (which the default filter, by its
//! Q, does not). That bound is still correct — an estimator knowing the exact model and the
//! codes could approach it — and it is computed without regularisation. [`Pcrlb::noiseless_vehicle`]
//! says when this is the case, and the reports name it ("noiseless vehicle: the bound is the
//! exact-model limit").
//!
//! # Discretisation
//!
//! Between two measurement times the bound predicts with F the Jacobian of eq. (6) at the
//! truth at the start of the interval (analytic kinematic rows, forward-difference
//! hydrodynamic rows: [`Process::jacobian`]), Φ = I + F·Δt + (F·Δt)²/2, sub-steps ≤
//! [`MAX_STEP`]. Gauss–Markov states use their exact discretisation e^{−Δt/τ},
//! σ²(1 − e^{−2Δt/τ}) (the truth's own, `sensors::gauss_markov`), the buoys' walk σ_w²Δt (the
//! truth draws it every 0.1 s; a Brownian increment is exact over any interval). Measurement
//! Jacobians use the truth at the end of the evaluation step in which the sample falls (every
//! channel of the shipped scenarios is sampled on that grid).
//!
//! # Where the default filter is above this bound
//!
//! The bound is of the truth's own model; the default filter's model is narrower, and the
//! ratio RMSE ÷ bound says by how much. Measured with the harness
//! `above_the_bound_by_truth_part` (`SCN=NAME cargo test --release -p auvnav-model --lib
//! above_the_bound_by_truth_part -- --ignored --nocapture`: 20 seeds, after 20 s, one part of
//! the truth switched off at a time with the filter re-tuned for it, and "exact": the filter
//! and the controller given the truth's parameters; main at 02459b3), paper-disturbed z: as shipped 1.44×,
//! the exact model 1.48×, the exact model with only the vertical gust 1.53× (and x 14×,
//! 0.0376 m against 0.0026 m), with only the horizontal gust 2.22×, without disturbances
//! 1.03×. So z is not the mismatch: it is the water's vertical velocity, which this bound
//! carries as a state (the gust's down component) and the filter does not (it puts the
//! gust's driving noise 2σ_v²/τ_v on w, `scenario::tuning::body_process_noise`). Its effect
//! on ν̇ goes through the relative velocity and so grows with speed: in the dive it moves w,
//! u and the pitch, at hold hardly anything, which no constant white noise on w matches.
//! On the survey the y excess was the currents' variation while it was a sinusoid: the bound
//! knew its shape (a random constant times the scenario's f(t)) and the filter modelled it
//! as a Gauss–Markov process; without the variation (`SCN=survey RUNS=5
//! ONLY=shipped,variation`, main at 02459b3) the filter's y fell from 1.42× to 1.19× and the
//! bound stayed where it was (0.1549 → 0.1551 m). A deterministic sinusoid of known phase
//! is the simulator's schedule, which a real filter is not told, so the fix was not to tell
//! the filter: survey.toml's variation is now a random process (`variation =
//! "gauss-markov"`, σ_δ 20 % of each current's speed, τ 286.5 s), in the truth, this bound
//! (the δ states) and the filter (the surface current a random walk of PSD 2σ_δ²/τ,
//! `scenario::tuning`) alike. Survey, 20 runs, after 20 s (`SCENARIO=survey RUNS=20 cargo
//! test --release -p auvnav-model --test field_divergence -- --ignored --nocapture
//! field_monte_carlo`): RMSE ÷ PCRLB 1.27 / 1.42 / 1.33 with the sinusoid (main at e73be2d),
//! 1.12 / 1.21 / 1.33 with the random variation (the bound 0.1009 / 0.1543 → 0.1049 / 0.1716
//! m on x / y: a random variation is harder to follow than a known one; the RMSE 0.1283 /
//! 0.2188 → 0.1172 / 0.2079 m). The filter's surface current as a Gauss–Markov state of
//! σ 0.3 m/s and τ = τ_δ instead (the mapping the sinusoid had) gave 1.22 / 1.28 / 1.40
//! (before the vertical-current state): the random walk of δ's PSD is the better model.
//! The survey's z (1.33× at 55c0b66) was the parameter mismatch's share of the filter's
//! tuning, not a truth part the filter fails to model: `SCN=survey RUNS=3 ONLY='as
//! shipped,mismatch off,exact model'` gave z 1.33× as shipped, 1.05× with the mismatch off
//! and the filter re-tuned, 1.05× with the filter given the truth's parameters; with an exact
//! truth but the filter tuned for the mismatch (a diagnostic outside this harness) z stayed
//! 1.33× (w RMSE 3.9 mm/s against 2.3 re-tuned): the wider process noise the tuning derived
//! for the mismatch set z, uniformly over the hour and the phases (dive 1.23×, turns 1.28×,
//! straight at depth 1.35×). With the process noise from the commanded thrust (5b05a28) the
//! same command gives 1.18× / 1.05× / 1.05×.
//! The survey's y (1.24× at 20 runs on 5b05a28, the one survey axis above 1.2×) is the
//! mismatch too, half its process noise and half its error. `SCN=survey RUNS=3` on bec7ea0,
//! x / y / z: as shipped 1.14 / 1.28 / 1.18, mismatch off 1.15 / 1.13 / 1.05, exact model
//! 1.13 / 1.14 / 1.05, currents' variation off 1.18 / 1.22 / 1.18 (the bound's y 0.170 →
//! 0.154 m), horizontal gust off 1.16 / 1.26 / 1.18; and the two split variants (`ONLY=tuned`):
//! the exact truth with the filter tuned for the mismatch 1.16 / 1.21 / 1.17 (y RMSE 0.2068
//! m, its σ 0.2046), the shipped truth with the filter tuned as if there were none diverges
//! (y 2.92 m). So of y's excess over the exact model (1.14 → 1.28) the widening the tuning
//! derives for the mismatch takes 1.14 → 1.21 and the mismatch's own error, slowly varying,
//! which the white Q covers but does not follow, 1.21 → 1.28. The currents' variation costs
//! less (off: 1.28 → 1.22, the bound falling with it); its exact model (c̄ + δ, δ
//! Gauss–Markov) would need a state more per axis than the filter's random walk.

use nalgebra::{DMatrix, DVector, Vector3, Vector6};

use crate::disturbance::MismatchDraw;
use crate::measurement::MeasurementKind;
use crate::nav::process::Process;
use crate::nav::ProcessKind;
use crate::scenario::Scenario;
use crate::sim::truth_noise::truth_params;
use crate::sim::{Simulation, Truth};
use crate::state::{self, State12};
use crate::vehicle::Vehicle;

/// Prior σ of each buoy's north and east position, m: far beyond any fix error, so the
/// bound learns the buoys from their fixes and ranges only.
pub const BUOY_PRIOR_SIGMA: f64 = 100.0;

/// Prior σ of each random current (north and east of the current at the vehicle and of the
/// surface current), m/s: two-thirds of the vehicle's 1.5 m/s cruise speed, beyond the
/// currents a small AUV is flown in, so the bound learns the currents from the measurements
/// (module docs, "Prior").
pub const CURRENT_PRIOR_SIGMA: f64 = 1.0;

/// Longest prediction sub-step of the bound, s.
pub const MAX_STEP: f64 = 0.02;

/// Step of the forward differences in a mismatch factor (dimensionless; the factors are ≈ 1).
pub const FACTOR_STEP: f64 = 1e-6;

/// The covariance-form information recursion B = J⁻¹ (module docs): prediction
/// B ← Φ B Φᵀ + Q and rank-one measurement updates B ← B − B h (hᵀ B h + r)⁻¹ hᵀ B.
#[derive(Debug, Clone, PartialEq)]
pub struct InformationRecursion {
    b: DMatrix<f64>,
    bh: DVector<f64>,
}

impl InformationRecursion {
    /// Starts from the prior covariance J₀⁻¹ = `b0` (symmetric, positive semi-definite).
    pub fn new(b0: DMatrix<f64>) -> Self {
        let n = b0.nrows();
        Self {
            b: b0,
            bh: DVector::zeros(n),
        }
    }

    /// The bound J⁻¹ now.
    pub fn bound(&self) -> &DMatrix<f64> {
        &self.b
    }

    /// State dimension.
    pub fn dim(&self) -> usize {
        self.b.nrows()
    }

    /// J ← (Q + Φ J⁻¹ Φᵀ)⁻¹, i.e. B ← Φ B Φᵀ + Q, for dense Φ and Q.
    pub fn predict(&mut self, phi: &DMatrix<f64>, q: &DMatrix<f64>) {
        let b = phi * &self.b * phi.transpose() + q;
        self.b = b;
        self.symmetrise();
    }

    /// The same prediction for Φ = [[A, C at columns c0..c0+m, 0], [0, diag(decay)]]: the
    /// first k = A's size rows are a dense block A (k × k) plus an optional coupling C (k × m)
    /// to states c0.. ≥ k; every other state is independent with its decay factor; Q is
    /// diagonal `q` plus an optional dense block `q_top` (k × k) on the first k states.
    /// Costs O(k²n) instead of O(n³).
    pub fn predict_structured(
        &mut self,
        a: &DMatrix<f64>,
        coupling: Option<(&DMatrix<f64>, usize)>,
        decay: &DVector<f64>,
        q: &DVector<f64>,
        q_top: Option<&DMatrix<f64>>,
    ) {
        let n = self.dim();
        let k = a.nrows();
        // T = Φ_top B (k × n)
        let mut t = a * self.b.rows(0, k);
        if let Some((c, c0)) = coupling {
            t += c * self.b.rows(c0, c.ncols());
        }
        // bias block: d_i d_j B_ij; navigation × bias: T[:, j] d_j
        for j in k..n {
            for i in k..n {
                self.b[(i, j)] *= decay[i] * decay[j];
            }
            for i in 0..k {
                let v = t[(i, j)] * decay[j];
                self.b[(i, j)] = v;
                self.b[(j, i)] = v;
            }
        }
        // navigation block: T[:, 0..k] Aᵀ + T[:, c] Cᵀ
        let mut nav = t.columns(0, k) * a.transpose();
        if let Some((c, c0)) = coupling {
            nav += t.columns(c0, c.ncols()) * c.transpose();
        }
        if let Some(qt) = q_top {
            nav += qt;
        }
        self.b.view_mut((0, 0), (k, k)).copy_from(&nav);
        for i in 0..n {
            self.b[(i, i)] += q[i];
        }
        self.symmetrise();
    }

    /// B ← (I + E) B (I + E)ᵀ for E = Σ v·e_i e_jᵀ over the (i, j, v) of `shear` (state i
    /// gains v times state j; no j may be an i). Applied after a prediction with Φ₁, Q it is
    /// the prediction of x' = (I + E)(Φ₁x + w): Φ = (I + E)Φ₁ (what the smoothing bound's
    /// backward pass uses), Q' = (I + E)Q(I + E)ᵀ. For a j without noise whose row of Φ₁ is
    /// the identity's (a random constant) that is Φ = Φ₁ + E with the same Q, exactly; for a
    /// j with dynamics (a Gauss–Markov current variation) state i takes j's value at the
    /// step's end.
    pub fn shear(&mut self, shear: &[(usize, usize, f64)]) {
        let n = self.dim();
        for &(i, j, v) in shear {
            if i >= n || j >= n || i == j || v == 0.0 {
                continue;
            }
            for c in 0..n {
                let x = self.b[(j, c)];
                self.b[(i, c)] += v * x;
            }
            for r in 0..n {
                let x = self.b[(r, j)];
                self.b[(r, i)] += v * x;
            }
        }
        if !shear.is_empty() {
            self.symmetrise();
        }
    }

    /// J ← J + hᵀ h / r for one scalar measurement with sparse row `h` ((index, value)
    /// pairs) and noise variance `r` > 0; B ← B − (Bh)(Bh)ᵀ / (hᵀBh + r), exactly symmetric.
    /// A non-positive or non-finite `r`, or a non-finite row, is ignored.
    pub fn measure(&mut self, h: &[(usize, f64)], r: f64) {
        self.measure_with(h, r, |_| {});
    }

    /// [`Self::measure`], handing the update to `visit` (as [`Event::Update`], with B h and
    /// hᵀBh + r of the B it applies to) when it is applied.
    pub fn measure_with(&mut self, h: &[(usize, f64)], r: f64, mut visit: impl FnMut(Event)) {
        if !(r > 0.0 && r.is_finite()) || h.iter().any(|(_, v)| !v.is_finite()) {
            return;
        }
        let n = self.dim();
        self.bh.fill(0.0);
        for &(j, v) in h {
            if v != 0.0 {
                self.bh.axpy(v, &self.b.column(j), 1.0);
            }
        }
        let s = h.iter().map(|&(j, v)| v * self.bh[j]).sum::<f64>() + r;
        if !(s > 0.0) {
            return;
        }
        visit(Event::Update { h, bh: &self.bh, s });
        for j in 0..n {
            let gj = self.bh[j] / s;
            if gj == 0.0 {
                continue;
            }
            for i in 0..n {
                self.b[(i, j)] -= self.bh[i] * gj;
            }
        }
        self.symmetrise();
    }

    fn symmetrise(&mut self) {
        let n = self.dim();
        for j in 0..n {
            for i in (j + 1)..n {
                let m = 0.5 * (self.b[(i, j)] + self.b[(j, i)]);
                self.b[(i, j)] = m;
                self.b[(j, i)] = m;
            }
        }
    }
}

/// One step of the recursion, as [`Pcrlb::predict_with`] and [`Pcrlb::measure_with`] hand
/// it to their visitor (the smoothing bound, [`super::smoothing_bound`], records them).
#[derive(Debug, Clone, Copy)]
pub enum Event<'a> {
    /// A prediction sub-step, before it is applied.
    Predict(&'a Transition<'a>),
    /// A scalar measurement update B ← B − (Bh)(Bh)ᵀ/s, before it is applied.
    Update {
        /// The sparse row h: (index, value) pairs.
        h: &'a [(usize, f64)],
        /// B h.
        bh: &'a DVector<f64>,
        /// s = hᵀBh + r.
        s: f64,
    },
}

/// One prediction sub-step of the bound, B ← Φ B Φᵀ + Q, in the structured form of
/// [`InformationRecursion::predict_structured`] (same arguments), with the B it starts from.
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// B before the step.
    pub before: &'a DMatrix<f64>,
    /// The dense top block of Φ.
    pub a: &'a DMatrix<f64>,
    /// The coupling block of Φ and its first column.
    pub coupling: Option<(&'a DMatrix<f64>, usize)>,
    /// Φ's diagonal beyond the top block.
    pub decay: &'a DVector<f64>,
    /// Q's diagonal.
    pub q: &'a DVector<f64>,
    /// Q's dense top block.
    pub q_top: Option<&'a DMatrix<f64>>,
    /// The shear applied after the structured step ([`InformationRecursion::shear`]).
    pub shear: &'a [(usize, usize, f64)],
}

/// Where each truth state sits in the bound's state vector (module docs, table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Number of buoys.
    pub buoys: usize,
    /// Whether the currents carry a Gauss–Markov variation (`[current] variation =
    /// "gauss-markov"`): its δ states, north and east of each current, are then present.
    pub variation: bool,
    /// Whether the truth's model-mismatch factors are random (`[disturbance.mismatch] draw =
    /// "per-seed"`): the four factor states (thrust, damping, added mass, mass) are then
    /// present, after the current's variation, in the coupling block.
    pub factors: bool,
}

impl Layout {
    /// First IMU velocity bias.
    pub const IMU_BIAS: usize = 12;
    /// First attitude bias.
    pub const ATT_BIAS: usize = 15;
    /// First angular-rate bias.
    pub const RATE_BIAS: usize = 18;
    /// The shared sound-speed fraction.
    pub const SOUND_SPEED: usize = 21;
    /// Range bias of buoy `i`.
    pub fn range_bias(&self, i: usize) -> usize {
        22 + i
    }
    /// North position of buoy `i` (east is the next index).
    pub fn buoy(&self, i: usize) -> usize {
        22 + self.buoys + 2 * i
    }
    /// First gust state (north, east, down follow).
    pub fn gust(&self) -> usize {
        22 + 3 * self.buoys
    }
    /// North current at the vehicle (east is the next index), before the variation.
    pub fn current(&self) -> usize {
        self.gust() + 3
    }
    /// North Gauss–Markov variation δ of the current at the vehicle (east is the next
    /// index), when [`Self::variation`]; it directly follows [`Self::current`].
    pub fn current_variation(&self) -> Option<usize> {
        self.variation.then(|| self.gust() + 5)
    }
    /// The first of the four model-mismatch factor states (thrust k_T, damping k_D, added
    /// mass, mass: the order of `ParameterMismatch::deviations`), when [`Self::factors`]; they
    /// follow the current at the vehicle and its variation.
    pub fn factor(&self) -> Option<usize> {
        self.factors.then(|| self.gust() + 5 + self.extra())
    }
    /// North surface current (east is the next index), before the variation.
    pub fn surface_current(&self) -> usize {
        self.gust() + 5 + self.extra() + self.factor_states()
    }
    /// North Gauss–Markov variation δ of the surface current (east is the next index), when
    /// [`Self::variation`].
    pub fn surface_variation(&self) -> Option<usize> {
        self.variation.then(|| self.surface_current() + 2)
    }
    /// The coupling of Φ's top block: (columns, first column) — the gust, the current at
    /// the vehicle and its variation, and the mismatch factors when random.
    pub fn coupling(&self) -> (usize, usize) {
        (5 + self.extra() + self.factor_states(), self.gust())
    }
    /// State dimension.
    pub fn dim(&self) -> usize {
        22 + 3 * self.buoys + 7 + 2 * self.extra() + self.factor_states()
    }
    /// 4 with the random mismatch factors, else 0.
    fn factor_states(&self) -> usize {
        if self.factors {
            4
        } else {
            0
        }
    }
    /// 2 with the variation states (one pair per current), else 0.
    fn extra(&self) -> usize {
        if self.variation {
            2
        } else {
            0
        }
    }
}

/// A Gauss–Markov process: stationary σ and τ (s).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Gm {
    sigma: f64,
    tau: f64,
}

impl Gm {
    /// e^{−Δt/τ} (1 when the process is off).
    fn decay(&self, dt: f64) -> f64 {
        if self.sigma > 0.0 && self.tau > 0.0 {
            (-dt / self.tau).exp()
        } else {
            1.0
        }
    }
    /// σ²(1 − e^{−2Δt/τ}), the exact discrete variance that keeps σ² stationary.
    fn q(&self, dt: f64) -> f64 {
        let d = self.decay(dt);
        self.sigma * self.sigma * (1.0 - d * d).max(0.0)
    }
}

/// The truth's noise, copied from the scenario.
#[derive(Debug, Clone, PartialEq)]
struct TruthNoise {
    gust: [Gm; 3],
    thrust_fraction: f64,
    thrust_newton: f64,
    control_rate: f64,
    imu: (f64, Gm),
    attitude: (f64, Gm),
    rate: (f64, Gm),
    dvl: f64,
    depth: f64,
    range: f64,
    range_bias: Gm,
    sound_speed: Gm,
    buoy_walk: Vec<f64>,
    buoy_fix: Vec<f64>,
    /// The currents' Gauss–Markov variation δ per horizontal axis: (at the vehicle, surface);
    /// σ = 0 without one.
    variation: (Gm, Gm),
}

impl TruthNoise {
    fn of(s: &Scenario) -> Self {
        let v3 = |c: &crate::sensors::config::Vec3ChannelConfig| {
            (
                c.sigma,
                Gm {
                    sigma: c.bias_sigma,
                    tau: c.bias_tau,
                },
            )
        };
        let r = &s.sensors.range;
        let g = &s.disturbance.gust;
        let gh = Gm {
            sigma: g.sigma_horizontal,
            tau: g.tau_horizontal,
        };
        Self {
            gust: [
                gh,
                gh,
                Gm {
                    sigma: g.sigma_vertical,
                    tau: g.tau_vertical,
                },
            ],
            thrust_fraction: s.disturbance.thrust.sigma_fraction,
            thrust_newton: s.disturbance.thrust.sigma_newton,
            control_rate: s.control_rate,
            imu: v3(&s.sensors.imu_velocity),
            attitude: v3(&s.sensors.attitude),
            rate: v3(&s.sensors.angular_rate),
            dvl: s.sensors.dvl.sigma,
            depth: s.sensors.depth.sigma,
            range: r.sigma,
            range_bias: Gm {
                sigma: r.bias_sigma,
                tau: r.bias_tau,
            },
            sound_speed: Gm {
                sigma: r.sound_speed_sigma,
                tau: r.sound_speed_tau,
            },
            buoy_walk: s.buoys.iter().map(|b| b.walk_sigma).collect(),
            buoy_fix: s.buoys.iter().map(|b| b.fix_sigma).collect(),
            variation: {
                let c = &s.current;
                let gm = |v: &Vector3<f64>| Gm {
                    sigma: c.gauss_markov_sigma(v),
                    tau: c.variation_tau,
                };
                (gm(&c.at_vehicle()), gm(&Vector3::from(c.surface)))
            },
        }
    }
}

/// The truth at one instant, as far as the bound's Jacobians need it.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthPoint {
    /// Vehicle state [η; ν].
    pub x: State12,
    /// Water current at the vehicle, NED m/s.
    pub current: Vector3<f64>,
    /// True buoy positions, NED m.
    pub buoys: Vec<Vector3<f64>>,
    /// True sound-speed fraction s.
    pub sound_speed: f64,
}

impl TruthPoint {
    /// The point of a simulation's truth (`sound_speed` from its sensors).
    pub fn of(truth: &Truth, sound_speed: f64) -> Self {
        Self {
            x: truth.vehicle,
            current: truth.current_at_vehicle,
            buoys: truth.buoys.clone(),
            sound_speed,
        }
    }

    fn set(&mut self, truth: &Truth, sound_speed: f64) {
        self.x = truth.vehicle;
        self.current = truth.current_at_vehicle;
        self.buoys.clone_from(&truth.buoys);
        self.sound_speed = sound_speed;
    }
}

/// The PCRLB of the truth of one scenario along one true trajectory (module docs).
#[derive(Debug, Clone)]
pub struct Pcrlb {
    core: InformationRecursion,
    layout: Layout,
    noise: TruthNoise,
    process: Process,
    tau: Vector6<f64>,
    t: f64,
    decay: DVector<f64>,
    q: DVector<f64>,
    row: Vec<(usize, f64)>,
    /// Whether Q on η, ν is non-zero (thrust noise or gusts).
    vehicle_noise: bool,
    /// The truth's vehicle (with its parameter mismatch).
    vehicle: Vehicle,
    /// With random mismatch factors ([`Layout::factors`]): the truth's vehicle with factor i
    /// moved by the step d_i, and d_i (forward differences of eq. 6 in the factor).
    factor_vehicles: Vec<(Vehicle, f64)>,
    /// ∂ν̇/∂τ = M⁻¹ of the truth (6 × 6).
    minv: nalgebra::Matrix6<f64>,
    codes: [f64; 6],
    /// The currents' variation f(t) = 1 + A sin(2πt/T): (A, T).
    variation: (f64, f64),
    /// Whether the current at the vehicle is random (module docs, "The currents").
    current_unknown: bool,
    shear: Vec<(usize, usize, f64)>,
}

impl Pcrlb {
    /// The bound of `scenario`'s truth under seed `seed` at `t0`, η and ν known to
    /// N(·, `prior_variance`·I). The seed matters only with `[disturbance.mismatch] draw =
    /// "per-seed"`: the Jacobians are then at that seed's factors
    /// (`Scenario::truth_mismatch`), which the bound carries as random constants with the
    /// prior they are drawn from (module docs, "The mismatch factors").
    pub fn new(scenario: &Scenario, seed: u64, prior_variance: f64, t0: f64) -> Self {
        let listed = &scenario.disturbance.mismatch;
        let layout = Layout {
            buoys: scenario.buoys.len(),
            variation: scenario.current.gauss_markov(),
            factors: listed.draw == MismatchDraw::PerSeed && !listed.is_identity(),
        };
        let noise = TruthNoise::of(scenario);
        let n = layout.dim();
        let mut b0 = DMatrix::zeros(n, n);
        for i in 0..12 {
            b0[(i, i)] = prior_variance.max(0.0);
        }
        for i in 0..3 {
            b0[(Layout::IMU_BIAS + i, Layout::IMU_BIAS + i)] = noise.imu.1.sigma.powi(2);
            b0[(Layout::ATT_BIAS + i, Layout::ATT_BIAS + i)] = noise.attitude.1.sigma.powi(2);
            b0[(Layout::RATE_BIAS + i, Layout::RATE_BIAS + i)] = noise.rate.1.sigma.powi(2);
        }
        b0[(Layout::SOUND_SPEED, Layout::SOUND_SPEED)] = noise.sound_speed.sigma.powi(2);
        for i in 0..layout.buoys {
            let rb = layout.range_bias(i);
            b0[(rb, rb)] = noise.range_bias.sigma.powi(2);
            for k in 0..2 {
                let j = layout.buoy(i) + k;
                b0[(j, j)] = BUOY_PRIOR_SIGMA * BUOY_PRIOR_SIGMA;
            }
        }
        for (k, g) in noise.gust.iter().enumerate() {
            let j = layout.gust() + k;
            b0[(j, j)] = g.sigma.powi(2);
        }
        let gust = &scenario.disturbance.gust;
        let current_unknown = scenario.current.at_vehicle.is_some()
            || (gust.sigma_horizontal > 0.0 && gust.tau_horizontal > 0.0);
        let c2 = CURRENT_PRIOR_SIGMA * CURRENT_PRIOR_SIGMA;
        for k in 0..2 {
            if current_unknown {
                b0[(layout.current() + k, layout.current() + k)] = c2;
            }
            b0[(layout.surface_current() + k, layout.surface_current() + k)] = c2;
        }
        // the variation δ starts stationary (the truth's, `sim::current_variation`)
        for (first, gm) in [
            (layout.current_variation(), noise.variation.0),
            (layout.surface_variation(), noise.variation.1),
        ] {
            if let Some(j) = first {
                for k in 0..2 {
                    b0[(j + k, j + k)] = gm.sigma.powi(2);
                }
            }
        }
        // the mismatch factors, when random: N(1, (1 − listed factor)²), the distribution the
        // truth draws them from and the filter's prior
        let truth_mismatch = scenario.truth_mismatch(seed);
        let mut factor_vehicles = Vec::new();
        if let Some(f0) = layout.factor() {
            let sigma = listed.deviations().map(f64::abs);
            let k = truth_mismatch.deviations().map(|d| 1.0 + d);
            for i in 0..4 {
                b0[(f0 + i, f0 + i)] = sigma[i] * sigma[i];
                let d = FACTOR_STEP;
                let mut moved = k;
                moved[i] += d;
                let p = truth_params(&scenario.vehicle, &truth_mismatch.with_factors(moved));
                factor_vehicles.push((Vehicle::new(p), d));
            }
        }
        // the truth's own vehicle (this seed's mismatch applied); its hydrodynamic Jacobian
        // refreshed at every step
        let vehicle = Vehicle::new(truth_params(&scenario.vehicle, &truth_mismatch));
        let x0 = scenario.initial_state();
        let base = vehicle.derivative(&x0, &Vector6::zeros(), &Vector3::zeros());
        let mut minv = nalgebra::Matrix6::zeros();
        for j in 0..6 {
            let mut tau = Vector6::zeros();
            tau[j] = 1.0;
            let d = vehicle.derivative(&x0, &tau, &Vector3::zeros()) - base;
            for i in 0..6 {
                minv[(i, j)] = d[6 + i];
            }
        }
        let vehicle_noise = noise.thrust_fraction > 0.0
            || noise.thrust_newton > 0.0
            || noise.gust.iter().any(|g| g.sigma > 0.0);
        Self {
            core: InformationRecursion::new(b0),
            layout,
            noise,
            process: Process::new(vehicle.clone(), ProcessKind::Vehicle, 0.0),
            vehicle,
            factor_vehicles,
            minv,
            codes: [0.0; 6],
            tau: Vector6::zeros(),
            t: t0,
            decay: DVector::from_element(n, 1.0),
            q: DVector::zeros(n),
            row: Vec::with_capacity(8),
            vehicle_noise,
            variation: (
                scenario.current.variation_amplitude,
                scenario.current.variation_period,
            ),
            current_unknown,
            shear: Vec::with_capacity(4 * layout.buoys),
        }
    }

    /// [`Self::new`] with the currents' prior σ `sigma` (m/s, per axis) instead of
    /// [`CURRENT_PRIOR_SIGMA`]: the prior's sensitivity (tests).
    pub fn with_current_prior(
        scenario: &Scenario,
        seed: u64,
        prior_variance: f64,
        t0: f64,
        sigma: f64,
    ) -> Self {
        let mut b = Self::new(scenario, seed, prior_variance, t0);
        let l = b.layout;
        let mut b0 = b.core.bound().clone();
        for k in 0..2 {
            if b.current_unknown {
                b0[(l.current() + k, l.current() + k)] = sigma * sigma;
            }
            b0[(l.surface_current() + k, l.surface_current() + k)] = sigma * sigma;
        }
        b.core = InformationRecursion::new(b0);
        b
    }

    /// ∫f over [t0, t0 + h], f(t) = 1 + A sin(2πt/T) the currents' variation: the factor by
    /// which a current's constant moves the state over a sub-step (the truth holds f(t_n)
    /// over each RK step; the difference is O(A·h_rk/T) relative, below 10⁻⁴).
    fn variation_integral(&self, t0: f64, h: f64) -> f64 {
        let (a, period) = self.variation;
        if a == 0.0 || !(period > 0.0) {
            return h;
        }
        // h + (A/ω)(cos ωt0 − cos ω(t0 + h)), written without the cancellation
        let w = std::f64::consts::TAU / period;
        h + 2.0 * a / w * (w * (t0 + 0.5 * h)).sin() * (0.5 * w * h).sin()
    }

    /// The bound's time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The state layout.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The whole bound J⁻¹ (state order: [`Layout`]).
    pub fn bound(&self) -> &DMatrix<f64> {
        self.core.bound()
    }

    /// True when the truth's vehicle has no process noise (module docs, "A noiseless
    /// vehicle"): the bound on η, ν is then the exact-model limit.
    pub fn noiseless_vehicle(&self) -> bool {
        !self.vehicle_noise
    }

    /// Lower bound on the variance of x, y, z now, m².
    pub fn position_variance(&self) -> [f64; 3] {
        let b = self.core.bound();
        [b[(0, 0)], b[(1, 1)], b[(2, 2)]]
    }

    /// J ← (Q + F J⁻¹ Fᵀ)⁻¹ from the bound's time to `t`, F at the true point `at`.
    pub fn predict(&mut self, at: &TruthPoint, t: f64) {
        self.predict_with(at, t, |_| {});
    }

    /// [`Self::predict`], handing each prediction sub-step to `visit` before it is applied
    /// (the smoothing bound, [`super::smoothing_bound`], records them).
    pub fn predict_with(&mut self, at: &TruthPoint, t: f64, mut visit: impl FnMut(Event)) {
        let mut remaining = t - self.t;
        if !(remaining > 1e-12) {
            return;
        }
        let steps = (remaining / MAX_STEP).ceil().max(1.0) as u64;
        let dt = remaining / steps as f64;
        let mut t0 = self.t;
        for k in 0..steps {
            let h = if k + 1 == steps { remaining } else { dt };
            self.predict_step(at, t0, h, &mut visit);
            remaining -= h;
            t0 += h;
        }
        self.t = t;
    }

    fn predict_step(&mut self, at: &TruthPoint, t0: f64, h: f64, visit: &mut impl FnMut(Event)) {
        let f = self
            .process
            .jacobian(&at.x, &self.tau, &at.current, h, true);
        // Φ = I + F h + (F h)²/2 on η, ν (noiseless: Q = 0 there)
        let fh = f * h;
        let phi = nalgebra::SMatrix::<f64, 12, 12>::identity() + fh + fh * fh * 0.5;
        let a = DMatrix::from_iterator(12, 12, phi.iter().copied());
        let n = self.layout.dim();
        self.decay.fill(1.0);
        self.q.fill(0.0);
        let noise = &self.noise;
        for i in 0..3 {
            for (first, gm) in [
                (Layout::IMU_BIAS, noise.imu.1),
                (Layout::ATT_BIAS, noise.attitude.1),
                (Layout::RATE_BIAS, noise.rate.1),
            ] {
                self.decay[first + i] = gm.decay(h);
                self.q[first + i] = gm.q(h);
            }
        }
        self.decay[Layout::SOUND_SPEED] = noise.sound_speed.decay(h);
        self.q[Layout::SOUND_SPEED] = noise.sound_speed.q(h);
        for i in 0..self.layout.buoys {
            let rb = self.layout.range_bias(i);
            self.decay[rb] = noise.range_bias.decay(h);
            self.q[rb] = noise.range_bias.q(h);
            let w = noise.buoy_walk[i];
            for k in 0..2 {
                self.q[self.layout.buoy(i) + k] = w * w * h;
            }
        }
        for (k, g) in noise.gust.iter().enumerate() {
            let j = self.layout.gust() + k;
            self.decay[j] = g.decay(h);
            self.q[j] = g.q(h);
        }
        // the currents' Gauss–Markov variation: δ ← e^{−h/τ}δ + w, Var w = σ_δ²(1 − e^{−2h/τ})
        for (first, gm) in [
            (self.layout.current_variation(), noise.variation.0),
            (self.layout.surface_variation(), noise.variation.1),
        ] {
            if let Some(j) = first {
                for k in 0..2 {
                    self.decay[j + k] = gm.decay(h);
                    self.q[j + k] = gm.q(h);
                }
            }
        }
        debug_assert_eq!(self.q.len(), n);
        // gust and current coupling: G = ∂ẋ/∂current (rows ν̇), C = (I + F h/2)·G·h on the
        // gust, (I + F h/2)·G_{n,e}·∫f on the current at the vehicle, (I + F h/2)·G_{n,e}·h on
        // its Gauss–Markov variation; with random mismatch factors (I + F h/2)·G_k·h, G_k =
        // ∂ẋ/∂k at this seed's factors (forward differences, the thrust from the codes
        // through each moved vehicle)
        let gust_on = noise.gust.iter().any(|g| g.sigma > 0.0);
        let fi = self.variation_integral(t0, h);
        let coupling = (gust_on || self.current_unknown || self.layout.factors).then(|| {
            let base = self.vehicle.derivative(&at.x, &self.tau, &at.current);
            let mut g = nalgebra::SMatrix::<f64, 12, 3>::zeros();
            for c in 0..3 {
                let d = 1e-6 * (1.0 + at.current[c].abs());
                let mut cp = at.current;
                cp[c] += d;
                let col = (self.vehicle.derivative(&at.x, &self.tau, &cp) - base) / d;
                for r in 6..12 {
                    g[(r, c)] = col[r];
                }
            }
            let half = nalgebra::SMatrix::<f64, 12, 12>::identity() + fh * 0.5;
            let hg = half * g;
            let mut c = DMatrix::zeros(12, self.layout.coupling().0);
            for r in 0..12 {
                for k in 0..3 {
                    c[(r, k)] = hg[(r, k)] * h;
                }
                for k in 0..2 {
                    c[(r, 3 + k)] = hg[(r, k)] * fi;
                }
                if self.layout.variation {
                    for k in 0..2 {
                        c[(r, 5 + k)] = hg[(r, k)] * h;
                    }
                }
            }
            if let Some(f0) = self.layout.factor() {
                let mut gk = nalgebra::SMatrix::<f64, 12, 4>::zeros();
                for (i, (v, d)) in self.factor_vehicles.iter().enumerate() {
                    let tau = v.thrust(&self.codes);
                    let col = (v.derivative(&at.x, &tau, &at.current) - base) / *d;
                    for r in 6..12 {
                        gk[(r, i)] = col[r];
                    }
                }
                let hgk = half * gk;
                let first = f0 - self.layout.gust();
                for r in 0..12 {
                    for i in 0..4 {
                        c[(r, first + i)] = hgk[(r, i)] * h;
                    }
                }
            }
            c
        });
        // the surface current drives the buoys: buoy i += ∫f·s (north, east), and += h·δ_s
        // with its Gauss–Markov variation (δ_s at the sub-step's end, module docs)
        self.shear.clear();
        for i in 0..self.layout.buoys {
            for k in 0..2 {
                self.shear.push((
                    self.layout.buoy(i) + k,
                    self.layout.surface_current() + k,
                    fi,
                ));
                if let Some(j) = self.layout.surface_variation() {
                    self.shear.push((self.layout.buoy(i) + k, j + k, h));
                }
            }
        }
        // thrust noise: Q_ν = M⁻¹ T Σ Tᵀ M⁻ᵀ · h / f_c
        let q_top = (noise.thrust_fraction > 0.0 || noise.thrust_newton > 0.0).then(|| {
            let th = &self.vehicle.thrusters;
            let sigma2 = Vector6::from_fn(|i, _| {
                (noise.thrust_fraction * th.force(self.codes[i])).powi(2)
                    + noise.thrust_newton.powi(2)
            });
            let mt = self.minv * th.unit;
            let qv = mt * nalgebra::Matrix6::from_diagonal(&sigma2) * mt.transpose() * h
                / noise.control_rate.max(1e-9);
            let mut q = DMatrix::zeros(12, 12);
            q.view_mut((6, 6), (6, 6)).copy_from(&qv);
            q
        });
        let gust_first = self.layout.gust();
        visit(Event::Predict(&Transition {
            before: self.core.bound(),
            a: &a,
            coupling: coupling.as_ref().map(|c| (c, gust_first)),
            decay: &self.decay,
            q: &self.q,
            q_top: q_top.as_ref(),
            shear: &self.shear,
        }));
        self.core.predict_structured(
            &a,
            coupling.as_ref().map(|c| (c, gust_first)),
            &self.decay,
            &self.q,
            q_top.as_ref(),
        );
        self.core.shear(&self.shear);
    }

    /// J ← J + HᵀR⁻¹H for one measurement, H at the true point `at`. Thruster codes set the
    /// known input from now on; channels the truth does not describe are ignored.
    pub fn measure(&mut self, at: &TruthPoint, kind: &MeasurementKind) {
        self.measure_with(at, kind, |_| {});
    }

    /// [`Self::measure`], handing each scalar update to `visit` when it is applied.
    pub fn measure_with(
        &mut self,
        at: &TruthPoint,
        kind: &MeasurementKind,
        mut visit: impl FnMut(Event),
    ) {
        let noise = self.noise.clone();
        let x = &at.x;
        match kind {
            MeasurementKind::ThrusterCodes(c) => {
                let tau = self.process.thrust(c);
                if tau.iter().all(|v| v.is_finite()) {
                    self.tau = tau;
                    self.codes = *c;
                }
            }
            MeasurementKind::ImuVelocity(_) => {
                // eq. (24): ν₁ + b + w
                self.three(state::U, Layout::IMU_BIAS, noise.imu.0, &mut visit);
            }
            MeasurementKind::Attitude(_) => {
                // eq. (25): η₂ + b + w
                self.three(state::PHI, Layout::ATT_BIAS, noise.attitude.0, &mut visit);
            }
            MeasurementKind::AngularRate(_) => {
                self.three(state::P, Layout::RATE_BIAS, noise.rate.0, &mut visit);
            }
            MeasurementKind::Dvl { w, .. } => {
                // eq. (27)
                let r = noise.dvl.powi(2);
                self.core.measure_with(&[(state::U, 1.0)], r, &mut visit);
                self.core.measure_with(&[(state::V, 1.0)], r, &mut visit);
                if w.is_some() {
                    self.core.measure_with(&[(state::W, 1.0)], r, &mut visit);
                }
            }
            MeasurementKind::Depth(_) => {
                // eq. (26)
                self.core
                    .measure_with(&[(state::Z, 1.0)], noise.depth.powi(2), &mut visit);
            }
            MeasurementKind::BuoyFix { buoy, .. } => {
                if *buoy < self.layout.buoys {
                    let r = noise.buoy_fix[*buoy].powi(2);
                    let j = self.layout.buoy(*buoy);
                    self.core.measure_with(&[(j, 1.0)], r, &mut visit);
                    self.core.measure_with(&[(j + 1, 1.0)], r, &mut visit);
                }
            }
            MeasurementKind::SlantRange { buoy, .. } => {
                let i = *buoy;
                if i >= self.layout.buoys || i >= at.buoys.len() {
                    return;
                }
                // r = ‖p − p_b‖(1 + s) + b_i + w (§3.1, eq. 28 on the range)
                let d = Vector3::new(x[0], x[1], x[2]) - at.buoys[i];
                let rho = d.norm();
                if !(rho > 1e-3) {
                    return;
                }
                let g = (1.0 + at.sound_speed) / rho;
                let bj = self.layout.buoy(i);
                self.row.clear();
                self.row.extend_from_slice(&[
                    (state::X, g * d.x),
                    (state::Y, g * d.y),
                    (state::Z, g * d.z),
                    (bj, -g * d.x),
                    (bj + 1, -g * d.y),
                    (Layout::SOUND_SPEED, rho),
                    (self.layout.range_bias(i), 1.0),
                ]);
                let row = std::mem::take(&mut self.row);
                self.core
                    .measure_with(&row, noise.range.powi(2), &mut visit);
                self.row = row;
            }
        }
    }

    /// A three-axis channel: state + bias + white noise of σ `sigma`.
    fn three(&mut self, first: usize, bias: usize, sigma: f64, visit: &mut impl FnMut(Event)) {
        let r = sigma * sigma;
        for i in 0..3 {
            self.core
                .measure_with(&[(first + i, 1.0), (bias + i, 1.0)], r, &mut *visit);
        }
    }
}

/// The bound of one run on the evaluation grid.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PcrlbRun {
    /// Times of the samples, s.
    pub t: Vec<f64>,
    /// Lower bound on the x, y, z variance at each time, m².
    pub position_variance: Vec<[f64; 3]>,
    /// The truth's vehicle had no process noise ([`Pcrlb::noiseless_vehicle`]).
    pub noiseless_vehicle: bool,
}

impl PcrlbRun {
    /// Mean of the x, y, z variance bound over the samples with t ≥ `from` (the pooled form
    /// an RMSE compares with: RMSE² against this), and the sample count.
    pub fn mean_variance(&self, from: f64) -> ([f64; 3], usize) {
        let mut s = [0.0; 3];
        let mut n = 0;
        for (t, v) in self.t.iter().zip(&self.position_variance) {
            if *t >= from - 1e-9 {
                for k in 0..3 {
                    s[k] += v[k];
                }
                n += 1;
            }
        }
        (s, n)
    }

    /// The horizontal bound σ_h = √(B_xx + B_yy) at sample `k`, m.
    pub fn horizontal_sigma(&self, k: usize) -> Option<f64> {
        self.position_variance
            .get(k)
            .map(|v| (v[0] + v[1]).max(0.0).sqrt())
    }
}

/// Runs `scenario`'s truth (seed `seed`, the same stream the filter sees) and the bound along
/// it, sampled every `step` seconds (the mission's evaluation grid) from `step` to the end.
pub fn along_truth(scenario: &Scenario, seed: u64, prior_variance: f64, step: f64) -> PcrlbRun {
    along_truth_with(scenario, seed, step, |t0| {
        Pcrlb::new(scenario, seed, prior_variance, t0)
    })
    .0
}

/// [`along_truth`] from the bound `make(t0)` (of `scenario`, at the simulation's start time
/// t0), which is returned at the end of the run.
pub fn along_truth_with(
    scenario: &Scenario,
    seed: u64,
    step: f64,
    make: impl FnOnce(f64) -> Pcrlb,
) -> (PcrlbRun, Pcrlb) {
    let mut sim = Simulation::new(scenario, seed);
    let mut bound = make(sim.time());
    let sound = |sim: &Simulation| sim.sensors().range_biases().1;
    let mut start = TruthPoint::of(sim.truth(), sound(&sim));
    let mut end = start.clone();
    let mut buf = Vec::with_capacity(64);
    let mut run = PcrlbRun::default();
    let mut k: u64 = 0;
    while !sim.finished() {
        k += 1;
        let t = k as f64 * step;
        buf.clear();
        sim.advance(t, &mut buf);
        end.set(sim.truth(), sound(&sim));
        for m in &buf {
            bound.predict(&start, m.t);
            bound.measure(&end, &m.kind);
        }
        bound.predict(&start, t);
        std::mem::swap(&mut start, &mut end);
        run.t.push(t);
        run.position_variance.push(bound.position_variance());
    }
    run.noiseless_vehicle = bound.noiseless_vehicle();
    (run, bound)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    /// The vehicle at rest at the origin in still water, the scenario's buoys where it puts
    /// them, no sound-speed error.
    fn at_rest(s: &Scenario) -> TruthPoint {
        TruthPoint {
            x: State12::zeros(),
            current: Vector3::zeros(),
            buoys: s.buoys.iter().map(|b| Vector3::from(b.position)).collect(),
            sound_speed: 0.0,
        }
    }

    /// `n` one-second predictions of `b`, each followed by a fix of buoy 0 at the scenario's
    /// position, the vehicle at rest.
    fn fix_buoy_0_each_second(b: &mut Pcrlb, s: &Scenario, n: usize) {
        let at = at_rest(s);
        for k in 1..=n {
            b.predict(&at, k as f64);
            b.measure(
                &at,
                &MeasurementKind::BuoyFix {
                    buoy: 0,
                    position: at.buoys[0],
                },
            );
        }
    }

    /// Scalar random walk x_{k+1} = x_k + w (var q) measured directly (var r): the bound
    /// converges to the steady state of the Riccati equation, P⁻ = (q + √(q² + 4qr))/2 before
    /// the update and P = P⁻r/(P⁻ + r) after it.
    #[test]
    fn random_walk_bound_reaches_the_steady_state_riccati_solution() {
        let (q, r) = (0.3, 2.0);
        let mut j = InformationRecursion::new(DMatrix::from_element(1, 1, 50.0));
        let phi = DMatrix::from_element(1, 1, 1.0);
        let qm = DMatrix::from_element(1, 1, q);
        for _ in 0..200 {
            j.predict(&phi, &qm);
            j.measure(&[(0, 1.0)], r);
        }
        let pm = 0.5 * (q + (q * q + 4.0 * q * r).sqrt());
        let want = pm * r / (pm + r);
        let got = j.bound()[(0, 0)];
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }

    /// 2-D random walk with both axes measured through a rotated, correlated H: the
    /// information adds up exactly as J ← J + HᵀR⁻¹H (no process noise: closed form).
    #[test]
    fn static_information_adds_up_exactly() {
        let mut j = InformationRecursion::new(DMatrix::identity(2, 2) * 4.0);
        let rows = [[1.0, 0.5], [-0.3, 2.0], [0.7, 0.7]];
        let r = [0.5, 1.5, 0.25];
        let mut info = DMatrix::identity(2, 2) * 0.25;
        for _ in 0..3 {
            for (h, r) in rows.iter().zip(r) {
                j.measure(&[(0, h[0]), (1, h[1])], r);
                let hv = nalgebra::DVector::from_column_slice(h);
                info += &hv * hv.transpose() / r;
            }
        }
        let want = info.try_inverse().unwrap();
        assert!(
            (j.bound() - &want).abs().max() < 1e-13,
            "{} vs {want}",
            j.bound()
        );
    }

    /// The structured prediction equals the dense Φ B Φᵀ + Q on a random case.
    #[test]
    fn structured_prediction_equals_dense() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut z = || -> f64 { StandardNormal.sample(&mut rng) };
        let n = 17;
        let l = DMatrix::from_fn(n, n, |_, _| z());
        let b0 = &l * l.transpose();
        let a = DMatrix::from_fn(12, 12, |i, j| f64::from(u8::from(i == j)) + 0.1 * z());
        let c = DMatrix::from_fn(12, 2, |_, _| 0.2 * z());
        let decay = DVector::from_fn(n, |i, _| if i < 12 { 1.0 } else { 0.9 + 0.01 * i as f64 });
        let q = DVector::from_fn(n, |i, _| 0.01 * i as f64);
        let mut phi = DMatrix::zeros(n, n);
        phi.view_mut((0, 0), (12, 12)).copy_from(&a);
        phi.view_mut((0, 14), (12, 2)).copy_from(&c);
        for i in 12..n {
            phi[(i, i)] = decay[i];
        }
        let mut dense = InformationRecursion::new(b0.clone());
        dense.predict(&phi, &DMatrix::from_diagonal(&q));
        let mut fast = InformationRecursion::new(b0);
        fast.predict_structured(&a, Some((&c, 14)), &decay, &q, None);
        let err = (dense.bound() - fast.bound()).abs().max();
        assert!(err < 1e-12 * dense.bound().abs().max(), "{err}");
    }

    /// A Monte Carlo of the optimal (Kalman) filter on a linear-Gaussian model: a 2-D
    /// constant-velocity target (state x, y, vx, vy, white acceleration), positions measured
    /// with correlated noise. For a linear-Gaussian model the PCRLB is attained by the
    /// Kalman filter, so the filter's empirical MSE over M runs must equal the bound within
    /// the Monte Carlo error (relative standard error √(2/M) of a mean of squares).
    #[test]
    fn kalman_filter_monte_carlo_attains_the_bound() {
        let (dt, qa): (f64, f64) = (0.5, 0.2);
        let n = 4;
        let mut phi = DMatrix::identity(n, n);
        phi[(0, 2)] = dt;
        phi[(1, 3)] = dt;
        // white-acceleration Q per axis: qa·[[dt³/3, dt²/2], [dt²/2, dt]]
        let mut q = DMatrix::zeros(n, n);
        for a in 0..2 {
            q[(a, a)] = qa * dt.powi(3) / 3.0;
            q[(a, a + 2)] = qa * dt * dt / 2.0;
            q[(a + 2, a)] = qa * dt * dt / 2.0;
            q[(a + 2, a + 2)] = qa * dt;
        }
        let r = [0.4, 0.9];
        let b0 = DMatrix::from_diagonal(&DVector::from_column_slice(&[4.0, 4.0, 1.0, 1.0]));
        let steps = 40;
        // the bound
        let mut bound = InformationRecursion::new(b0.clone());
        let mut bounds = Vec::new();
        for _ in 0..steps {
            bound.predict(&phi, &q);
            bound.measure(&[(0, 1.0), (1, 0.3)], r[0]);
            bound.measure(&[(1, 1.0)], r[1]);
            bounds.push(bound.bound().clone());
        }
        // Monte Carlo of the Kalman filter (its own code path: dense textbook equations)
        let runs = 4000;
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let mut z = move || -> f64 { StandardNormal.sample(&mut rng) };
        let lq = q.clone().cholesky().unwrap().l();
        let l0 = b0.clone().cholesky().unwrap().l();
        let h = DMatrix::from_row_slice(2, 4, &[1.0, 0.3, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let rm = DMatrix::from_diagonal(&DVector::from_column_slice(&r));
        let mut sq = vec![[0.0f64; 2]; steps];
        for _ in 0..runs {
            let mut x = &l0 * DVector::from_fn(n, |_, _| z());
            let mut xh = DVector::zeros(n);
            let mut p = b0.clone();
            for s in sq.iter_mut() {
                x = &phi * x + &lq * DVector::from_fn(n, |_, _| z());
                let y = &h * &x + DVector::from_fn(2, |i, _| r[i].sqrt() * z());
                xh = &phi * xh;
                p = &phi * p * phi.transpose() + &q;
                let sm = &h * &p * h.transpose() + &rm;
                let k = &p * h.transpose() * sm.try_inverse().unwrap();
                xh = &xh + &k * (y - &h * &xh);
                p = (DMatrix::identity(n, n) - &k * &h) * p;
                for a in 0..2 {
                    s[a] += (xh[a] - x[a]).powi(2);
                }
            }
        }
        let tol = 4.0 * (2.0 / runs as f64).sqrt();
        for k in [0, 1, 5, steps - 1] {
            for a in 0..2 {
                let mse = sq[k][a] / runs as f64;
                let b = bounds[k][(a, a)];
                assert!(
                    (mse / b - 1.0).abs() < tol,
                    "step {k} axis {a}: MSE {mse} vs bound {b}"
                );
            }
        }
        // and a filter that ignores the second sensor does worse than the bound
        assert!(
            bounds[steps - 1][(1, 1)]
                < 0.9 * {
                    let mut one = InformationRecursion::new(b0);
                    for _ in 0..steps {
                        one.predict(&phi, &q);
                        one.measure(&[(0, 1.0), (1, 0.3)], r[0]);
                    }
                    one.bound()[(1, 1)]
                }
        );
    }

    /// Thrust noise alone on a vehicle at rest, no measurements: over one control period the
    /// velocity bound grows by exactly M⁻¹TΣTᵀM⁻ᵀ/f_c² (σ_i = σ_N at zero command), and a gust
    /// state with nothing measuring it keeps its stationary variance σ².
    #[test]
    fn disturbance_terms_enter_as_documented() {
        let mut s = Scenario::paper();
        s.disturbance.thrust.sigma_newton = 0.5;
        s.disturbance.gust.sigma_horizontal = 0.03;
        s.disturbance.gust.tau_horizontal = 30.0;
        let mut b = Pcrlb::new(&s, 0, 0.05, 0.0);
        assert!(!b.noiseless_vehicle());
        let at = at_rest(&s);
        // collapse the vehicle's prior so only the new noise shows
        for i in 0..12 {
            b.core.measure(&[(i, 1.0)], 1e-30);
        }
        let before = b.bound().clone();
        let h = 1.0 / s.control_rate;
        b.predict(&at, h);
        let mt = b.minv * b.vehicle.thrusters.unit;
        let want = mt * mt.transpose() * (0.25 * h * h);
        for i in 0..6 {
            let got = b.bound()[(6 + i, 6 + i)] - before[(6 + i, 6 + i)];
            // plus the gust's effect through the coupling (second order in h): < 1 %
            assert!(
                (got - want[(i, i)]).abs() <= 0.01 * want[(i, i)] + 1e-18,
                "ν{i}: {got} vs {}",
                want[(i, i)]
            );
        }
        let g = b.layout().gust();
        for _ in 0..100 {
            let t = b.time() + 1.0;
            b.predict(&at, t);
        }
        assert!((b.bound()[(g, g)] - 0.03f64.powi(2)).abs() < 1e-12);
        assert_eq!(b.bound()[(g + 2, g + 2)], 0.0);
        // with nothing measuring it the velocity bound keeps growing under the thrust noise
        // (5 000 control periods; a vehicle at rest has no linear damping to hold it)
        assert!(b.bound()[(6, 6)] - before[(6, 6)] > 1000.0 * want[(0, 0)]);
    }

    /// On the truth model: a buoy's position bound under its random walk and GPS fixes alone
    /// (no ranges), the surface current known (prior σ 0; random, it is the regression of the
    /// next test), is the scalar steady-state Riccati solution with q = σ_w²Δt, r = σ_fix².
    #[test]
    fn buoy_position_bound_is_the_walk_and_fix_riccati_solution() {
        let mut s = Scenario::paper();
        s.buoys[0].walk_sigma = 0.05;
        s.buoys[0].fix_sigma = 0.3;
        let mut b = Pcrlb::with_current_prior(&s, 0, 0.05, 0.0, 0.0);
        fix_buoy_0_each_second(&mut b, &s, 400);
        let (q, r) = (0.05f64.powi(2) * 1.0, 0.3f64.powi(2));
        let pm = 0.5 * (q + (q * q + 4.0 * q * r).sqrt());
        let want = pm * r / (pm + r);
        let j = b.layout().buoy(0);
        for k in 0..2 {
            let got = b.bound()[(j + k, j + k)];
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        // the other buoy had no fix: still its prior plus the walk
        let j1 = b.layout().buoy(1);
        assert!(b.bound()[(j1, j1)] > BUOY_PRIOR_SIGMA.powi(2));
    }

    /// On the truth model: a static vehicle ranged from two fixed, perfectly known buoys at
    /// right angles (no biases, no fixes needed): the horizontal information is J₀ + n/σ² per
    /// axis, as in closed form; depth is not observed by these horizontal lines of sight.
    #[test]
    fn static_ranges_at_right_angles_match_closed_form() {
        let mut s = Scenario::paper();
        s.buoys[0].position = [-50.0, 0.0, 0.0];
        s.buoys[1].position = [0.0, -50.0, 0.0];
        let mut b = Pcrlb::new(&s, 0, 0.05, 0.0);
        // buoys known exactly: collapse their prior (a fix of tiny σ)
        let at = at_rest(&s);
        let l = b.layout();
        for i in 0..2 {
            for k in 0..2 {
                b.core.measure(&[(l.buoy(i) + k, 1.0)], 1e-30);
            }
        }
        let n = 10;
        for _ in 0..n {
            for i in 0..2 {
                b.measure(
                    &at,
                    &MeasurementKind::SlantRange {
                        buoy: i,
                        range: 50.0,
                        buoy_position: at.buoys[i],
                        emitted: None,
                    },
                );
            }
        }
        let sr = s.sensors.range.sigma;
        let want = 1.0 / (1.0 / 0.05 + n as f64 / (sr * sr));
        let v = b.position_variance();
        assert!((v[0] - want).abs() / want < 1e-9, "{} vs {want}", v[0]);
        assert!((v[1] - want).abs() / want < 1e-9);
        assert!((v[2] - 0.05).abs() < 1e-12);
    }

    /// Along the paper scenario's truth the bound is finite, positive, hardly above the prior
    /// (the first prediction adds the velocity prior's drift), shrinks by two orders of
    /// magnitude horizontally within 30 s, and on z combines the information of more than
    /// a hundred depth samples.
    #[test]
    fn paper_truth_bound_is_finite_and_shrinks() {
        let mut s = Scenario::paper();
        s.duration = 30.0;
        let run = along_truth(&s, 1, 0.05, 0.02);
        assert_eq!(run.t.len(), 1500);
        for v in &run.position_variance {
            for k in 0..3 {
                assert!(v[k].is_finite() && v[k] > 0.0 && v[k] <= 0.0501, "{v:?}");
            }
        }
        let last = run.position_variance.last().unwrap();
        let first = run.position_variance[0];
        assert!(last[0] < 0.01 * first[0], "{last:?} vs {first:?}");
        assert!(last[2] < 0.05f64.powi(2) / 100.0, "{last:?}");
    }

    /// The surface current is a random state learned from the buoys' drift: one buoy without
    /// a random walk fixed every second (σ_fix = 0.3 m) for 200 s, the other never. Per axis
    /// the fixed buoy's position is b₀ + s·t, so the bound is the closed-form linear
    /// regression J = diag(1/σ_b², 1/σ_c²) + Σ_k [1, t_k]ᵀ[1, t_k]/r: on s its J⁻¹[1, 1], on the
    /// fixed buoy at T its [1, T] J⁻¹ [1, T]ᵀ, and the unfixed buoy, independent at the start,
    /// drifts with the same s: σ_b² + T²·J⁻¹[1, 1].
    #[test]
    fn the_surface_current_is_learned_from_the_buoy_drift_as_a_linear_regression() {
        let mut s = Scenario::paper();
        for b in &mut s.buoys {
            b.walk_sigma = 0.0;
            b.fix_sigma = 0.3;
        }
        s.current.variation_amplitude = 0.0;
        let mut b = Pcrlb::new(&s, 0, 0.05, 0.0);
        let n = 200;
        fix_buoy_0_each_second(&mut b, &s, n);
        let r = 0.3f64.powi(2);
        let mut j = nalgebra::Matrix2::new(
            1.0 / BUOY_PRIOR_SIGMA.powi(2),
            0.0,
            0.0,
            1.0 / CURRENT_PRIOR_SIGMA.powi(2),
        );
        for k in 1..=n {
            let h = nalgebra::Vector2::new(1.0, k as f64);
            j += h * h.transpose() / r;
        }
        let jinv = j.try_inverse().unwrap();
        let t = n as f64;
        let ht = nalgebra::Vector2::new(1.0, t);
        let want_buoy = (ht.transpose() * jinv * ht)[(0, 0)];
        let want_current = jinv[(1, 1)];
        let want_other = BUOY_PRIOR_SIGMA.powi(2) + t * t * want_current;
        let l = b.layout();
        for k in 0..2 {
            let got = b.bound()[(l.surface_current() + k, l.surface_current() + k)];
            assert!(
                (got / want_current - 1.0).abs() < 1e-9,
                "{got} vs {want_current}"
            );
            let got = b.bound()[(l.buoy(0) + k, l.buoy(0) + k)];
            assert!((got / want_buoy - 1.0).abs() < 1e-9, "{got} vs {want_buoy}");
            let got = b.bound()[(l.buoy(1) + k, l.buoy(1) + k)];
            assert!(
                (got / want_other - 1.0).abs() < 1e-9,
                "{got} vs {want_other}"
            );
        }
        // still water at the vehicle (paper.toml): its current is known, zero rows
        assert_eq!(b.bound()[(l.current(), l.current())], 0.0);
    }

    /// A Gauss–Markov surface current alone: the surface current's mean known (prior σ 0), no
    /// fix, so a buoy without a random walk moves only by the integrated variation. The
    /// bound on δ stays at its stationary σ_δ² (the steady state of an unobserved GM), and the
    /// buoy's variance grows from its prior by the closed-form variance of h·Σ_{k=1}^{N} δ_k
    /// (the recursion's model: δ at each sub-step's end), σ_δ²h²[N(1 + d)/(1 − d) −
    /// 2d(1 − d^N)/(1 − d)²], d = e^{−h/τ}, which is the continuous integral's
    /// 2σ_δ²τ²(t/τ − 1 + e^{−t/τ}) to O(h/τ); their covariance is
    /// σ_δ²h(1 − d^N)/(1 − d) (→ σ_δ²τ(1 − e^{−t/τ})).
    #[test]
    fn a_gauss_markov_current_alone_matches_its_closed_form() {
        let mut s = Scenario::paper();
        for b in &mut s.buoys {
            b.walk_sigma = 0.0;
        }
        s.current.surface = [0.6, 0.8, 0.0];
        s.current.variation = crate::scenario::CurrentVariation::GaussMarkov;
        s.current.variation_sigma = 0.5;
        s.current.variation_tau = 20.0;
        s.validate().unwrap();
        let mut b = Pcrlb::with_current_prior(&s, 0, 0.05, 0.0, 0.0);
        let l = b.layout();
        assert_eq!(l.dim(), 22 + 3 * 2 + 11);
        let (sv, j) = (l.surface_variation().unwrap(), l.buoy(0));
        let sigma2 = 0.25; // (0.5 · |(0.6, 0.8)|)²
        assert_eq!(b.bound()[(sv, sv)], sigma2);
        let at = at_rest(&s);
        let t = 100.0;
        for k in 1..=100 {
            b.predict(&at, k as f64 * t / 100.0);
        }
        let (h, tau) = (MAX_STEP, 20.0);
        let n = (t / h).round();
        let d = (-h / tau).exp();
        let discrete = sigma2
            * h
            * h
            * (n * (1.0 + d) / (1.0 - d) - 2.0 * d * (1.0 - d.powf(n)) / (1.0 - d).powi(2));
        let continuous = 2.0 * sigma2 * tau * tau * (t / tau - 1.0 + (-t / tau).exp());
        let cross = sigma2 * h * (1.0 - d.powf(n)) / (1.0 - d);
        for k in 0..2 {
            let got = b.bound()[(sv + k, sv + k)];
            assert!((got / sigma2 - 1.0).abs() < 1e-12, "δ {got}");
            let grown = b.bound()[(j + k, j + k)] - BUOY_PRIOR_SIGMA.powi(2);
            assert!(
                (grown / discrete - 1.0).abs() < 1e-9,
                "{grown} vs {discrete}"
            );
            assert!(
                (grown / continuous - 1.0).abs() < 2.0 * h / tau,
                "{grown} vs {continuous}"
            );
            let c = b.bound()[(j + k, sv + k)];
            assert!((c / cross - 1.0).abs() < 1e-9, "{c} vs {cross}");
        }
        // north and east are independent, and the current at the vehicle (still water) has
        // no variation
        assert_eq!(b.bound()[(sv, sv + 1)], 0.0);
        let cv = l.current_variation().unwrap();
        assert_eq!(b.bound()[(cv, cv)], 0.0);
    }

    /// The current at the vehicle is a random state where the scenario has one: along 60 s of
    /// the paper truth in a 0.2 m/s current with thrust noise, the bound on it falls well
    /// below its prior (learned through the drag, from the DVL and the known thrust), and the
    /// position bound with it random is at least the one with it known (prior σ → 0: the
    /// Bayesian bound grows with the prior) at every sample, and strictly above it on average.
    #[test]
    fn an_unknown_current_at_the_vehicle_is_learned_and_loosens_the_bound() {
        let mut s = Scenario::paper();
        s.duration = 60.0;
        s.current.at_vehicle = Some([0.2, 0.1, 0.0]);
        s.disturbance.thrust.sigma_newton = 0.5;
        let random = along_truth_with(&s, 1, 0.02, |t0| Pcrlb::new(&s, 1, 0.05, t0));
        let known = along_truth_with(&s, 1, 0.02, |t0| {
            Pcrlb::with_current_prior(&s, 1, 0.05, t0, 0.0)
        });
        let (mut sr, mut sk) = (0.0, 0.0);
        for (r, k) in random
            .0
            .position_variance
            .iter()
            .zip(&known.0.position_variance)
        {
            for a in 0..3 {
                assert!(r[a] >= k[a] * (1.0 - 1e-9), "{r:?} vs {k:?}");
                sr += r[a];
                sk += k[a];
            }
        }
        assert!(sr > 1.01 * sk, "{sr} vs {sk}");
        let l = random.1.layout();
        for k in 0..2 {
            let c = random.1.bound()[(l.current() + k, l.current() + k)];
            assert!(c < 0.01 * CURRENT_PRIOR_SIGMA.powi(2), "{c}");
            assert_eq!(known.1.bound()[(l.current() + k, l.current() + k)], 0.0);
        }
    }

    /// Random mismatch factors (`draw = "per-seed"`): four states of the bound whose prior is
    /// the draw's N(1, σ²), learned along the run (their bound ends below the prior on the
    /// thrust and damping factors, which the transit's drag and thrust show), and the position
    /// bound with them random is at least the bound of the same truth with the same seed's
    /// factors known (`draw = "fixed"` at the drawn values: the same truth, bit for bit) at
    /// every sample; a fixed draw has no factor states.
    #[test]
    fn random_mismatch_factors_are_states_and_loosen_the_bound() {
        let mut s = Scenario::field();
        s.duration = 60.0;
        s.disturbance.mismatch.draw = MismatchDraw::PerSeed;
        let seed = 3;
        let mut known = s.clone();
        known.disturbance.mismatch = s.truth_mismatch(seed);
        assert_eq!(known.disturbance.mismatch.draw, MismatchDraw::Fixed);
        assert_ne!(
            known.disturbance.mismatch.deviations(),
            Scenario::field().disturbance.mismatch.deviations()
        );
        let random = along_truth_with(&s, seed, 0.02, |t0| Pcrlb::new(&s, seed, 0.05, t0));
        let fixed = along_truth_with(&known, seed, 0.02, |t0| Pcrlb::new(&known, seed, 0.05, t0));
        let (lr, lf) = (random.1.layout(), fixed.1.layout());
        assert!(lr.factors && !lf.factors);
        assert_eq!(lr.dim(), lf.dim() + 4);
        assert_eq!(lr.coupling().0, lf.coupling().0 + 4);
        let (mut sr, mut sk) = (0.0, 0.0);
        for (r, k) in random
            .0
            .position_variance
            .iter()
            .zip(&fixed.0.position_variance)
        {
            for a in 0..3 {
                assert!(r[a] >= k[a] * (1.0 - 1e-9), "{r:?} vs {k:?}");
                sr += r[a];
                sk += k[a];
            }
        }
        let f0 = lr.factor().unwrap();
        let sigma = s.disturbance.mismatch.deviations().map(f64::abs);
        let end: Vec<f64> = (0..4)
            .map(|i| random.1.bound()[(f0 + i, f0 + i)].sqrt())
            .collect();
        eprintln!(
            "factors' bound at 60 s {end:?} of prior {sigma:?}; position bound sum random/known {:.4}",
            sr / sk
        );
        for i in 0..4 {
            assert!(end[i] <= sigma[i] * (1.0 + 1e-9), "factor {i}: {end:?}");
        }
        assert!(
            end[0] < 0.5 * sigma[0] && end[1] < 0.5 * sigma[1],
            "{end:?}"
        );
        assert!(sr > sk, "{sr} vs {sk}");
    }

    /// Harness (module docs, "Prior"): the bound along seed 1 of scenario `SCN` (default
    /// survey) with the currents' prior σ 0 (known), 0.3, 1 and 3 m/s — the position bound
    /// after 20 s and the currents' bound at the end.
    #[test]
    #[ignore]
    fn current_prior_sensitivity() {
        let name = std::env::var("SCN").unwrap_or_else(|_| "survey".into());
        let s = Scenario::load(std::path::Path::new(&format!(
            "{}/scenarios/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        )))
        .unwrap();
        for sigma in [0.0, 0.3, 1.0, 3.0] {
            let (run, b) = along_truth_with(&s, 1, 0.02, |t0| {
                Pcrlb::with_current_prior(&s, 1, 0.05, t0, sigma)
            });
            let (v, n) = run.mean_variance(20.0);
            let l = b.layout();
            eprintln!(
                "{name} σ_c {sigma}: PCRLB after 20 s {:?}; current bound at end {:?}",
                v.map(|x| (x / n as f64).sqrt()),
                [
                    l.current(),
                    l.current() + 1,
                    l.surface_current(),
                    l.surface_current() + 1
                ]
                .map(|j| b.bound()[(j, j)].sqrt())
            );
        }
    }

    /// Harness (where the default mode is above the bound, and why): scenario `SCN`
    /// (default paper-disturbed), seeds 1..=`RUNS` (default 20), after 20 s — the default
    /// mode's RMSE, the PCRLB, their ratio and the filter's own σ on x, y, z, with the
    /// truth's parts switched off one at a time (the filter re-tuned, `NavConfig::tuned_for`,
    /// for the switched scenario) and with the filter and the controller given the truth's
    /// own parameters ("exact": `[disturbance.mismatch]` folded into `[vehicle]`, so the
    /// filter's model is the truth's), and two that split the mismatch into the error it
    /// makes and the process noise the tuning derives for it: the exact truth with the filter
    /// tuned for the shipped mismatch, and the shipped truth with the filter tuned as if there
    /// were none. The bound of each variant is of that variant's truth.
    /// `cargo test --release -p auvnav-model --lib above_the_bound_by_truth_part -- --ignored
    /// --nocapture` (≈ 10 s a variant for the 300 s scenarios; `ONLY=shipped,variation`
    /// runs only the variants whose label contains one of the words; RUNS=5 for the survey).
    #[test]
    #[ignore]
    fn above_the_bound_by_truth_part() {
        use crate::mission::{Mission, MissionOptions};
        use crate::nav::config::NavConfig;
        let name = std::env::var("SCN").unwrap_or_else(|_| "paper-disturbed".into());
        let runs: u64 = std::env::var("RUNS").map_or(20, |v| v.parse().unwrap());
        let base = Scenario::load(std::path::Path::new(&format!(
            "{}/scenarios/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        )))
        .unwrap();
        type Edit = fn(&mut Scenario);
        let exact: Edit = |s| {
            s.vehicle = truth_params(&s.vehicle, &s.disturbance.mismatch);
            s.disturbance.mismatch = Default::default();
        };
        let no_vertical: Edit = |s| s.disturbance.gust.sigma_vertical = 0.0;
        let no_horizontal: Edit = |s| s.disturbance.gust.sigma_horizontal = 0.0;
        let no_thrust: Edit = |s| s.disturbance.thrust = Default::default();
        let no_mismatch: Edit = |s| s.disturbance.mismatch = Default::default();
        let no_variation: Edit = |s| {
            s.current.variation_amplitude = 0.0;
            s.current.variation_sigma = 0.0;
            s.current.variation_tau = 0.0;
        };
        // (label, the truth's edits): the filter tuned for the edited scenario
        let variants: [(&str, Vec<Edit>); 10] = [
            ("as shipped", vec![]),
            ("vertical gust off", vec![no_vertical]),
            ("horizontal gust off", vec![no_horizontal]),
            ("thrust noise off", vec![no_thrust]),
            ("mismatch off", vec![no_mismatch]),
            ("currents' variation off", vec![no_variation]),
            ("exact model", vec![exact]),
            (
                "exact, vertical gust only",
                vec![exact, no_horizontal, no_thrust],
            ),
            (
                "exact, horizontal gust only",
                vec![exact, no_vertical, no_thrust],
            ),
            (
                "exact, no disturbance",
                vec![exact, no_vertical, no_horizontal, no_thrust],
            ),
        ];
        // (label, the truth's edits, the edits of the scenario the filter is tuned for): the
        // tuning's share of a part apart from the part itself (the filter's vehicle model is
        // the truth scenario's `[vehicle]` either way)
        let split: [(&str, Vec<Edit>, Vec<Edit>); 2] = [
            ("exact truth, tuned for the mismatch", vec![exact], vec![]),
            ("mismatch truth, tuned without", vec![], vec![no_mismatch]),
        ];
        let variants = variants
            .into_iter()
            .map(|(l, e)| (l, e.clone(), e))
            .chain(split);
        // ONLY=a,b: just the variants whose label contains a or b
        let only = std::env::var("ONLY").unwrap_or_default();
        for (label, edits, tune_edits) in variants {
            if !only.is_empty() && !only.split(',').any(|o| label.contains(o)) {
                continue;
            }
            let mut s = base.clone();
            for e in &edits {
                e(&mut s);
            }
            let mut tuned = base.clone();
            for e in &tune_edits {
                e(&mut tuned);
            }
            let cfg = NavConfig::tuned_for(&tuned);
            let (mut e2, mut b2, mut p2, mut n) = ([0.0; 3], [0.0; 3], [0.0; 3], 0usize);
            for seed in 1..=runs {
                let bound = along_truth(&s, seed, cfg.init_variance, 0.02);
                let options = MissionOptions {
                    step: 0.02,
                    converged_after: 20.0,
                    ..MissionOptions::estimates_only()
                };
                let mut m = Mission::new(&s, seed, &cfg, options);
                let mut k: u64 = (m.time() / 0.02).round() as u64;
                let mut j = 0;
                while !m.finished() {
                    k += 1;
                    m.step_to(k as f64 * 0.02);
                    let t = m.time();
                    while j < bound.t.len() && bound.t[j] < t - 1e-9 {
                        j += 1;
                    }
                    if t < 20.0 - 1e-9 || j >= bound.t.len() {
                        continue;
                    }
                    let (x, est) = (m.truth().vehicle, m.estimate());
                    for i in 0..3 {
                        e2[i] += (est.state[i] - x[i]).powi(2);
                        b2[i] += bound.position_variance[j][i];
                        p2[i] += est.covariance[(i, i)];
                    }
                    n += 1;
                }
            }
            let f = |v: [f64; 3]| v.map(|x| (x / n.max(1) as f64).sqrt());
            let (e, b, p) = (f(e2), f(b2), f(p2));
            println!(
                "{name:16} {label:28} RMSE {:.4} {:.4} {:.5} | PCRLB {:.4} {:.4} {:.5} | ratio {:.2} {:.2} {:.2} | filter σ {:.4} {:.4} {:.5}",
                e[0], e[1], e[2], b[0], b[1], b[2], e[0] / b[0], e[1] / b[1], e[2] / b[2], p[0], p[1], p[2]
            );
            assert!(e.iter().chain(&b).all(|v| v.is_finite()));
        }
    }
}
