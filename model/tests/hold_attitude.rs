//! A diagnostic harness (ignored): which part of the truth makes the default mode's pitch
//! and heading overconfident in the station hold. One part of the truth switched off at a
//! time (the filter re-tuned for the edited scenario, as `metrics::pcrlb`'s
//! `above_the_bound_by_truth_part` does), per window (the transit 20–80 s, the hold from
//! 80 s) the RMS error ÷ RMS σ of θ, ψ, q, of the states they lean on in the hold (the AHRS
//! bias on θ and ψ, the gyro bias on q) and of the current at the vehicle (north, east,
//! down), and the mean 12-D NEES. `SCENARIO=field RUNS=100 ONLY='as shipped,exact' cargo test
//! --release -p auvnav-model --test hold_attitude -- --ignored --nocapture` (`FROM=k` starts
//! at seed k; `TRACE=1` prints seed, t, the north current's error and σ and θ's every 5 s).
//!
//! # What it found (field.toml, main at e9868f2, 100 runs; hold = t ≥ 80 s)
//!
//! | truth | θ | ψ | q | north current | 12-D NEES | RMS θ |
//! |---|---|---|---|---|---|---|
//! | as shipped | 1.23 | 1.06 | 1.03 | 2.30 | 13.2 | 0.88 mrad |
//! | vertical gust off | 1.10 | 1.08 | 0.84 | 2.21 (50 runs) | 10.9 | 0.50 |
//! | horizontal gust off (current states pinned at 0) | 0.81 | 0.94 | 0.73 | – | 11.6 | 0.22 |
//! | thrust noise off | 1.21 | 1.08 | 1.03 | – | 13.4 | 0.86 |
//! | mismatch off | 1.14 | 1.10 | 1.06 | – | 13.4 | 0.76 |
//! | exact model (filter given the truth's parameters) | 1.14 | 1.13 | 1.05 | 2.54 | 13.7 | 0.81 |
//! | exact model, stabiliser lift off (truth and model) | 0.97 | 1.01 | 0.98 | 1.15 | 12.0 | 0.84 |
//! | AHRS bias off / gyro bias off | 1.14 / 1.22 | 1.06 / 1.03 | | | 12.8 / 13.1 | |
//!
//! So the hold's θ (and most of ψ's excess) is the horizontal gust through the stabiliser
//! lift, with the mismatch adding 1.14 → 1.23; the thrust noise and the sensor biases are
//! not it. The stabilisers' force k_f|u_r|·(w_r − q·x_f) (`vehicle::damping`, a project
//! addition) has a kink at u_r = 0, and in the hold u_r is the gust, a few cm/s either
//! side: the filter linearises at its û_r, so its pitch-moment uncertainty from the water
//! (∝ |û_r|·σ of the cross-flow) vanishes whenever û_r crosses zero, while the truth's |u_r|
//! stays the gust's; σ_θ swings 0.2–1.1 mrad within seconds (`TRACE=1`). The slope sign(û_r)
//! also feeds the north (surge-axis) current wrong-signed information: with the exact model
//! its error is 11 mm/s (0.82 σ) in the transit and 53 mm/s (2.5 σ, σ 21 mm/s) in the hold,
//! above the 30 mm/s of the gust itself, which no information at all would leave.
//!
//! Tried in the filter and not kept (50 runs, as shipped, hold θ / ψ / north current / NEES
//! against 1.24 / 1.04 / 2.28 / 12.8): |u| smoothed to √(u² + ε²) in the filter's model,
//! ε = 0.01 m/s 1.14 / 1.03 / 1.75 / 11.7, ε = 0.03 1.27 / 3.11 / 1.29 / 29.4 (heading
//! off); only on the vertical plane's fin force, ε = 0.01–0.03, 1.18–1.24 / 1.01–1.03 /
//! 2.08–2.25 / 11.5–12.0; the slope sign(û) replaced by erf(û/(σ√2)) (the slope of E|u|),
//! σ = 0.01 / 0.03 / 0.1: 1.22 / 1.20 / 1.28, ψ 0.99 / 1.02 / 2.13; a white pitch-rate noise of
//! the fin moment's second-order remainder (σ of |u_r| 0.03 m/s, τ 10 s): θ 0.84 but its RMS
//! 0.88 → 1.27 mrad and q 0.68 (the gyro sees q: white noise there lets θ wander). A fix
//! needs the water's uncertainty in the fin term's coefficient (E|u_r| under the filter's P,
//! not |û_r|) without the spurious heading information a wrong north current then gives
//! through the lateral fin force; not done.
//!
//! The statistical linearisation itself (Gelb 1974 §6.2), measured and not kept (branch
//! `fin-proto`; main 58b9fd6, 100 runs, `RUNS=100 ONLY='as shipped'`): the filter's |u_r|
//! replaced by E|u_r| = σ√(2/π)·exp(−μ²/2σ²) + μ·erf(μ/(σ√2)) and its slope sign(û_r) by
//! erf(μ/(σ√2)), σ the filter's own σ of u_r from P (u and the north/east current through
//! R, per step), the truth unchanged. Hold θ / ψ / north current / 12-D NEES / RMS θ / RMS
//! ψ, against 1.24 / 1.06 / 2.27 / 13.95 / 0.88 / 3.77 mrad as shipped: both planes 1.07 /
//! 1.65 / 1.33 / 16.2 / 0.85 / 5.83 mrad (θ and the current fixed, heading broken: the AHRS
//! ψ bias 1.05 → 1.59); the vertical plane only (the lateral keeps |û_r|) 1.16 / 1.09 /
//! 2.20 / 12.4 / 0.87 / 3.88 mrad (little, ψ a little worse). So an E|u_r| coefficient on
//! the lateral fin force feeds heading information the gust does not give (not diagnosed
//! further; the residual Var|u_r| − erf²·σ² as process noise on the fin terms was not
//! tried).
//!
//! # Kept: E|u_r| and its remainder as process noise (main 9f1c48e + this change)
//!
//! The statistical linearisation above on both planes, plus the remainder e of |u_r|
//! (Var e = Var|u_r| − erf²·σ², `vehicle::damping::abs_residual_variances`) as a force
//! k_f·e·ĉ the linearised model does not have, white noise on ν through M⁻¹, rank 1
//! (heave–pitch and sway–yaw correlated), per step from the filter's x̂ and P
//! (`nav::tight::filter_fin_remainder`), correlated over the horizontal gust's τ
//! (`NavConfig::fin_remainder_tau`, `tuned_for`: 30 s on field.toml). Field, 100 runs, hold,
//! `RUNS=100 ONLY='as shipped'` (one session, the same binary with the parts switched by a
//! prototype environment switch, since removed): θ / ψ / q / AHRS ψ bias / north current /
//! 12-D NEES / RMS θ / RMS ψ
//!
//! | filter | θ | ψ | q | bψ | cN | NEES | RMS θ | RMS ψ |
//! |---|---|---|---|---|---|---|---|---|
//! | as on main (exact \|û_r\|) | 1.24 | 1.06 | 1.03 | 1.05 | 2.27 | 14.15 | 0.88 | 3.77 mrad |
//! | E\|u_r\| alone | 1.07 | 1.65 | 0.98 | 1.59 | 1.33 | 16.38 | 0.85 | 5.83 |
//! | + Var e·ĉĉᵀ white per step (κ = dt) | 1.06 | 1.56 | 0.98 | 1.51 | 1.31 | 15.48 | 0.85 | 5.54 |
//! | + Var e·ĉĉᵀ, κ = τ on every row | 0.87 | 0.97 | 0.73 | 0.97 | 0.73 | 9.49 | 0.83 | 3.50 |
//! | **+ Var e·ĉĉᵀ, κ per row (kept)** | **1.00** | **0.97** | **0.88** | **0.97** | **0.76** | **10.13** | **0.86** | **3.52** |
//! | kept + Var\|u_r\|·Σ_c (the product's second remainder) | 0.94 | 0.97 | 0.69 | 0.97 | 0.70 | 9.51 | 0.92 | 3.54 |
//! | kept, heave–pitch / sway–yaw correlation dropped (diagonal) | 0.93 | 0.97 | 0.79 | 0.97 | 0.71 | 9.39 | 0.88 | 3.52 |
//!
//! κ is the remainder's white-equivalent time: κ = τ on the rows without restoring (sway,
//! heave, yaw: e decorrelates at τ/2, its low-frequency PSD 2·(τ/2)·Var e), and the
//! quasi-static 2c/K (≈ 1.9 s) combined with it on pitch, whose restoring answers a slow
//! force as a static offset (`filter_fin_remainder`'s docs). With κ = τ on the pitch row too, θ
//! and q go conservative (the fourth row); with κ = τ everywhere and the product's second
//! remainder RMS θ rises to 1.22 mrad (that remainder alone: 1.16). Sensitivity, not a fit (κ = τ on every
//! row, τ = 1 / 3 / 10 / 30 / 60 s): θ 1.00 / 0.95 / 0.89 / 0.87 / 0.88, north current 1.02
//! / 0.90 / 0.75 / 0.73 / 0.73; τ is the gust's, not chosen from these. The transit (20–80 s)
//! moves little: NEES 9.94 → 9.80, θ 0.91 → 0.88, north current 1.80 → 1.08. The hold is
//! now on the conservative side in q and the current (0.88, 0.76) and its 12-D NEES 10.1 is
//! below 12.
//!
//! # Kept: the drag's x|x| statistically linearised, its remainder derived (main 73564ae + it)
//!
//! The hold was covered twice: by the remainder above and by the estimated current's measured
//! lower bound 10⁻⁶ on u, v, w (`Q_ESTIMATED_CURRENT_FLOOR`), which stood for the drag's
//! linearisation about an uncertain ν_r. The drag k·x|x| (eq. 20) now takes E[x|x|] and
//! E[2|x|] under the filter's σ of u_r, v_r, w_r (`vehicle::damping::expected_signed_square`,
//! `nav::tight::relative_velocity_sigma`), its remainder enters as process noise of its
//! variance and colour (`nav::process_noise::drag_remainder_psd`: the Hermite terms n ≥ 2,
//! correlated over the filter's own decay time of ν_r's error, ≈ 4 s on v in the hold), and the
//! bound is gone. `RUNS=100 ONLY='as shipped'`, hold (t ≥ 80 s), main 73564ae → this:
//!
//! | filter | θ | ψ | q | bθ | bψ | cN | cE | NEES | RMS θ | RMS ψ | cN RMS (σ) |
//! |---|---|---|---|---|---|---|---|---|---|---|---|
//! | main (the bound) | 1.01 | 0.97 | 0.90 | 1.01 | 0.98 | 0.77 | 0.79 | 10.25 | 0.86 | 3.48 mrad | 30.6 (40.0) mm/s |
//! | **drag statistically linearised (kept)** | **1.06** | **1.00** | **0.91** | **1.05** | **1.01** | **0.75** | **0.80** | **11.87** | **0.79** | **3.48** | **22.6 (30.1)** |
//!
//! The transit (20–80 s): NEES 10.26 → 10.41, θ, ψ, q unchanged to 0.01. The north current
//! remains conservative (0.75); the yaw rate r too (0.73 in `field_state_consistency`'s
//! `per_state_error_over_sigma`, before and after).
//!
//! With the transit's changes landed before it (88d7aac..a40c602: the factors' Heun carry,
//! the current state's τ matched to the gust's PSD), on main 61809b1, the same command: hold
//! NEES 12.95, θ 1.13, ψ 1.01, q 1.01, bθ 1.07, cN 0.90, RMS θ 0.78 mrad, ψ 3.50 mrad, cN
//! 22.5 mm/s (σ 25.1); transit 11.81. The hold's θ is now the overconfident state (the 12-D
//! mean 13.56 over 80–150 s in `per_state_error_over_sigma`, 12.04 after).
//!
//! # The hold's yaw rate r at 0.73–0.77 of its σ: the yaw row's white equivalent
//!
//! Not the lower bound on v through the sway–yaw coupling: with the bound gone r is
//! unchanged (0.75 / 0.73 over 80–150 s / after, 60 runs). It is the stabilizers' remainder
//! on the yaw row (`nav::tight::filter_fin_remainder`, κ = τ = 30 s there, no restoring): printed
//! along seed 1's hold its PSD on r is 10⁻⁶–6·10⁻⁵ rad²/s³ against 6·10⁻⁹ of everything else
//! on r, and P_rr rises 2·10⁻⁷ → 5·10⁻⁶ rad²/s² with it. κ = τ is the white equivalent at
//! low frequency, right for what integrates r (ψ), but r itself is damped (λ_r ≈ 0.40 s⁻¹ in
//! the hold, F's diagonal) and answers a force correlated over τ ≫ 1/λ_r quasi-statically,
//! Var r = v/λ², where the white equivalent gives τ·v/(2λ): τλ/2 ≈ 6 times more. One white
//! noise cannot give both r and ψ their variance: `FIN_TAU` (a local harness knob, not kept)
//! 12 s gives r 0.80 / 0.76, ψ 0.93 / 0.95; the remainder off r 1.17 / 1.21 but ψ 1.16 /
//! 2.12 (main 61809b1, 60 runs). The model that fits is the remainder as a coloured state (a
//! Gauss–Markov shaping state driving ν through g): prototyped in the fourteenth session and
//! not kept (below, "Measured, not kept: the shaping state on today's filter").
//!
//! # The hold's θ and u above their σ after the drag change: what the one-step residual shows
//!
//! On main 7afdb1c (the drag statistically linearised, the current state's τ matched to the
//! gust) the hold is the overconfident part of the 12-D NEES: `RUNS=60 cargo test --release
//! -p auvnav-model --test field_state_consistency -- --ignored --nocapture
//! per_state_error_over_sigma`, 80–150 s / after: NEES 13.56 / 12.04, θ 1.13 / 1.09, u 1.07
//! / 0.96, q 1.02 / 1.00, r 0.77 / 0.74 (the transit 11.57–11.94). Here, 60 runs from 80 s:
//! θ 1.11 as shipped, 1.14 with the vertical gust off, 1.01 with the horizontal gust off,
//! 1.17 with the stabiliser lift off (truth and model) and 1.02 with that and the exact model:
//! θ's excess needs the horizontal gust, and is there without the stabilisers.
//!
//! `hold_model_residual` (below) measures what the filter's one-step prediction leaves to
//! its Q along its own estimate (`RUNS=20 … hold_model_residual`, 80–150 s):
//!
//! - **the body-x current is overconfident**: the error² of u_r = u − (Rᵀc)_x is 6.97·10⁻⁴
//!   against the filter's σ² 3.93·10⁻⁴ (its water part 7.58·10⁻⁴ against 4.14·10⁻⁴, u's
//!   3.3·10⁻⁶ against 1.7·10⁻⁶; the filter's σ² grows 2.0 → 5.6·10⁻⁴ over the window), and
//!   u_r's error is correlated over ≈ 13 s (autocorrelation 0.67 at 5 s, 0.46 at 10 s) where
//!   `drag_remainder_psd`'s decay time reads 4.5 s (v_r: 1.6 s measured, 1.4 s; w_r: 2.6 s, 1.7
//!   s). The scalar rate β = q/σ² − ρ is right at the actual error variance (q/σ² at 6.97·10⁻⁴
//!   gives 11.6 s), not at the filter's.
//! - **u's residual is coloured**: its white-equivalent PSD by block of 1 … 500 steps (0.02–10
//!   s) rises 3.3·10⁻⁸ → 3.0·10⁻⁷ m²/s³ (the axial drag's linearisation remainder 7.6·10⁻¹⁰ →
//!   2.8·10⁻⁷), against the filter's 4.4·10⁻⁸ (of it the drag remainder 1.1·10⁻⁸); along the
//!   truth with the truth's model the residual is white, 3.2·10⁻⁸.
//! - **the stabilisers' |u_r| remainder is 5× its modelled variance on pitch**: mean (e·ĉ_z)²
//!   7.7·10⁻⁸ against the filter's Var e·ĉ_z² 1.5·10⁻⁸ (e² 2.3·10⁻⁴ against Var e 7.6·10⁻⁵:
//!   Var e falls steeply with |û_r|/σ, 3.5 on average, and σ is too small). θ driven open-loop
//!   by the q residual through the pitch oscillator (c 0.42 s⁻¹, K 0.36 s⁻²) is 1.37 mrad
//!   against 0.51 mrad from the filter's white PSD on q (S/2cK); by part: e·ĉ 1.19, the
//!   product's second remainder (|u_r| − E|u_r|)·δc 0.46, the rest of eq. (6) (the Munk
//!   moment's bilinear u_r·w_r remainder, restoring, ν̇_c) 0.41 mrad.
//! - θ's error (RMS 0.95 mrad, σ 0.85) correlates with the north current's at −0.11, where the
//!   filter's P has +0.23: it ties θ to u_r more than the truth does.
//!
//! So u and the current along the body x are overconfident through information on u_r the
//! filter over-extracts from the surge drag and the stabilisers' moment, and a small σ of u_r
//! shrinks the remainders that should limit it (a loop). Tried with prototype environment
//! switches (branch `bound-knobs`, 8e72443; not kept), per_state 60 runs, NEES 80–150 / after
//! (θ; u; q), against 13.56 / 12.04 (1.13 / 1.09; 1.07 / 0.96; 1.02 / 1.00):
//!
//! | switch | NEES | θ | u | q | other |
//! |---|---|---|---|---|---|
//! | u's drag remainder correlated over 30 s (100 s, 1000 s: capped by the lag bound, the same 13.27 / 11.87) | 13.30 / 11.91 | 1.13 / 1.09 | 1.03 / 0.92 | 1.02 / 1.00 | |
//! | white 3·10⁻⁷ added on u (the residual's 10 s level) | 12.74 / 11.64 | 1.12 / 1.10 | 0.87 / 0.81 | 1.01 / 0.99 | |
//! | + Var\|u_r\|·σ_c² (the product's remainder) in `filter_fin_remainder`'s g | 12.82 / 11.50 | 1.16 / 1.09 | 0.93 / 0.93 | 1.00 / 0.93 | ψ 0.90, r 0.72; transit 11.41–11.64 |
//! | Var e at 1.33σ / 1.6σ of u_r | 12.44 / 11.71, 12.31 / 11.67 | 1.11, 1.10 | 0.91, 0.90 | 0.96, 0.93 | |
//! | the Munk moment's remainder σ_a²σ_b² (coloured as the drag's, quasi-static on pitch) | 12.49 / 10.81 | 1.11 / 1.04 | 1.04 / 0.93 | 0.98 / 0.89 | transit −0.02 … −0.07 |
//! | Var e at 1.6σ and white 3·10⁻⁷ on u | 12.24 / 11.42 | 1.10 / 1.11 | 0.80 / 0.82 | 0.92 / 0.92 | |
//! | white 3·10⁻⁷ added on q | 11.05 / 9.71 | 0.94 / 0.83 | 1.03 / 0.91 | 0.73 / 0.64 | |
//!
//! The pair "Var e at 1.6σ and white on u" makes u_r consistent in the residual harness (20
//! runs: error² 4.2·10⁻⁴ against σ² 5.0·10⁻⁴, e² 1.16·10⁻⁴ against Var e 1.05·10⁻⁴, and
//! smaller errors: u_r's error² 7.0 → 4.2·10⁻⁴), so the loop is real; but θ stays at 1.10 at
//! 60 runs, and only white noise on q moves it (taking q to 0.73). None is a derived fix: θ's
//! excess is not located. The current state as the gust's own Gauss–Markov process
//! (`CUR_SIGMA=0.03 CUR_TAU=30`, a knob of both harnesses) makes the hold worse: 80–150 /
//! after 17.15 / 12.98 (u 1.51, θ 1.23; hold_attitude 100 runs from 80 s 12.95 → 14.22),
//! body-x water part 6.4·10⁻⁴ against 3.1·10⁻⁴, with the u remainder coloured and the Munk
//! remainder still 15.14 / 11.46 (u 1.39, θ 1.21).
//!
//! # Where in the hold: the arrival, 100–130 s (ninth session, main 7d78651)
//!
//! `RUNS=60 … hold_nees_blocks` (below; seeds 1–60) splits the 80–150 s window: the 12-D
//! NEES is inside its bounds through the deceleration (80–100 s: 11.61 / 11.31 / 12.27 in 80–90
//! / 90–95 / 95–100 s) and leaves them when the vehicle comes to rest: 12.64 (100–105 s),
//! 15.83, 17.73, 15.26 (105–120 s), 14.63 (120–130 s), 13.06 / 13.08 (130–150 s), then 12.44
//! (150–180 s), 12.30 (180–240 s), 11.58 (after 240 s). The block that carries it is the
//! linear velocity's (3-D marginal NEES 3.56 / 4.56 / 4.28 in 105–120 s) with u at 1.33 /
//! 1.87 / 1.47 of its σ; θ is at 1.12–1.25 from 95 s to 150 s (the attitude block 3.3–3.5),
//! position and rates are not it (2.8–3.1, 2.5–3.0). `hold_arrival_trace` (below) shows the
//! cause is u_r's crossing of the kink: the mean u falls 0.27 m/s (80 s) → 0.01 (100 s) → 0
//! (107 s) under a braking thrust (τ_x −3.7 N → −0.2 N), the ratio |û_r|/σ falls 19 → 1.7 →
//! 1.4, and u_r's error over its σ, 0.86–1.07 until 100 s, rises to 1.27 / 1.44 / 1.59 / 1.49
//! at 102.5 / 105 / 107.5 / 110 s, u's with it to 1.51 / 1.95 at 107.5 / 110 s, back to
//! 1.0–1.2 by 120–125 s. `FROM=100 TO=120 hold_model_residual` (20 runs): u_r's error² 1.38·10⁻³
//! against σ² 3.77·10⁻⁴ (water part 1.53·10⁻³ against 3.93·10⁻⁴), its autocorrelation 0.77 at
//! 5 s and 0.59 at 10 s where `drag_remainder_psd`'s 1/β is 4.4 s; u's residual by 10 s block
//! 9.3·10⁻⁷ m²/s³, all of it the axial drag's linearisation remainder, against the filter's
//! 3.6·10⁻⁸ (its drag remainder 8.4·10⁻⁹); the filter's σ² of u_r grows 2.4 → 9.3·10⁻⁴ over
//! the 20 s, where the current's driving noise alone (6·10⁻⁵ m²/s³) would give 2.4 → 14·10⁻⁴.
//!
//! Note on `drag_remainder_psd`'s decay rate: β = q/σ² − ρ is the closed-loop rate of a
//! scalar filter *in steady state*; the Riccati equation Ṗ = q − 2ρP − P²/r gives
//! β = ρ + P/r = q/P − ρ − Ṗ/P in general, which is ρ (no correction) while P grows at its
//! open-loop rate. In 100–120 s P grows at ≈ 3.5·10⁻⁵ of q ≈ 6·10⁻⁵ m²/s³: β ≈ 0.05 s⁻¹ (20 s,
//! the error's measured correlation time) against the steady-state 0.16 s⁻¹. Not yet tried
//! in the filter.
//!
//! Tried and not kept: the stabilisers' remainder as a Gauss–Markov shaping state (N 38: ε of
//! |u_r| = E|u_r| + s·δu_r + ε, variance Var e per step, time τ/2 = 15 s, coupled into ν
//! by ∂ν̇/∂ε in place of the white g·gᵀ; prototype on 7d78651, `RUNS=60 hold_nees_blocks`): r
//! becomes consistent (0.72–0.76 → 0.98–1.12 of its σ) but u and θ worse (u 1.44 / 1.66 / 1.74
//! in 100–120 / 120–150 / 150–180 s, θ 1.18 / 1.30 / 1.34): the 12-D NEES 15.61 / 17.98 /
//! 18.11 / 15.78 / 13.54 in 100–120 / 120–150 / 150–180 / 180–240 / 240– s against 15.37 /
//! 13.59 / 12.44 / 12.30 / 11.58; the transit unchanged (11.61 / 11.81 / 12.18).
//!
//! # Measured, not kept: the drag remainder's decay rate from the Riccati balance (tenth session)
//!
//! β = (q − Ṗ)/P − ρ (at least ρ) instead of the steady state's q/P − ρ, Ṗ the filter's σ² of
//! [u_r, v_r, w_r] differenced between predictions and averaged over 1 s (new filter fields,
//! a state-layout change; on 71c3d5c). `FROM=100 TO=120 RUNS=20 … hold_model_residual`: the
//! drag remainder's PSD on u 8.43·10⁻⁹ → 1.38·10⁻⁸ m²/s³, against the residual's 9.3·10⁻⁷ at
//! 10 s; u_r's error² 1.384 → 1.386·10⁻³. `RUNS=60 … hold_nees_blocks`: 100–120 / 120–150 s
//! 15.37 / 13.59 → 15.38 / 13.59, every window within 0.04. Field 200 runs (`RUNS=200 cargo
//! test --release -p auvnav-model --test field_divergence -- --ignored --nocapture
//! field_monte_carlo`): 12-D NEES 51 % inside (mean 12.804) → 51 % (12.791). The remainder's
//! variance at the filter's too-small σ, not its colour, is what is short.
//!
//! # Kept: the stabilisers' Var e over its correlation time (tenth session, on 71c3d5c)
//!
//! `nav::tight::fin_remainder_spread`: Var e at σ_e² = σ_u² + q_ur·τ/2 (q_ur the current's
//! driving PSD along the body x, 6·10⁻⁵ m²/s³ on field; τ/2 = 15 s the time over which e
//! decorrelates), since at the kink nothing holds u_r's error at σ_u over those 15 s. The
//! mean and slope (E|u_r|, erf) stay at σ_u. Not a fit: τ/2 is the remainder's own time, and
//! a prototype knob (not kept) gave the same arrival for 5 / 15 / 30 s (100–120 s NEES 12.07 /
//! 12.02 / 12.03). The same spread on the drag's remainder (15 s) takes every window below
//! (10.5–9.1 after 80 s, inside 0–33 %): not kept. `FROM=100 TO=120 RUNS=20 …
//! hold_model_residual`, before → after: u_r's error² 1.384·10⁻³ → 4.14·10⁻⁴ against the
//! filter's σ² 3.77 → 4.60·10⁻⁴ (the actual error fell, the loop of a small σ shrinking the
//! remainders is broken); u's residual PSD at 10 s 9.3·10⁻⁷ → 5.1·10⁻⁸ against the filter's
//! 3.6 → 4.2·10⁻⁸; q's 4.1·10⁻⁶ → 2.5·10⁻⁷ against 4.4·10⁻⁸ → 3.0·10⁻⁷; θ driven open-loop by
//! the q residual 1.31 → 0.70 mrad against the filter's 0.36 → 0.68; RMS θ 1.04 → 0.90 mrad (σ
//! 0.79 → 0.87); the pitch row's (e·ĉ_z)² 1.8·10⁻⁷ → 1.7·10⁻⁸ against the filter's 1.0·10⁻⁸
//! → 7.1·10⁻⁸ (now conservative there). `RUNS=60 … hold_nees_blocks`, per window 20–40 … 240–
//! s (NEES; % inside at 60 runs' bounds):
//!
//! | filter | 20–80 | 80–100 | 100–120 | 120–150 | 150–180 | 180–240 | 240– |
//! |---|---|---|---|---|---|---|---|
//! | before | 11.57–11.94 | 11.70 (97 %) | 15.37 (22 %) | 13.59 (47 %) | 12.44 (93 %) | 12.30 (90 %) | 11.58 (74 %) |
//! | after | 11.57–11.93 | 11.51 (83 %) | 12.02 (100 %) | 13.04 (65 %) | 12.15 (100 %) | 11.89 (92 %) | 11.15 (58 %) |
//!
//! u at 1.43 → 0.86 of its σ in 100–120 s, q 1.02 → 0.88, r 0.76 → 0.73, θ 1.19 → 1.12.
//! `RUNS=60 FROM=95 TO=135 … hold_arrival_trace`: u_r's error over σ 1.27–1.59 at 102.5–110 s
//! → 0.84–0.98, the NEES per 2.5 s 13.1–17.8 over 102.5–117.5 s → 11.5–12.5; left: 125–128 s
//! at 13.5–13.9 (before 15.1–15.2), and after 240 s the filter is on the conservative side
//! (q 0.88). Field 200 runs (`field_monte_carlo`, above): 12-D NEES 51 → 71 % inside (mean
//! 12.804 → 12.333; 49 → 26 % above, 1 → 3 % below), position NEES 99 % (3.073 → 3.070), NIS
//! per channel 92–95 % (the rates 95 → 94 %, mean 2.983 → 2.965), RMSE/PCRLB x, y, z 1.011 /
//! 1.027 / 1.019 → 1.012 / 1.027 / 1.020, 0 divergent. With the truth's vehicle drawn per
//! seed (`MISMATCH=per-seed`; before, 43b232e's figures: 13 %, mean 13.67): 45 % (12.82),
//! position NEES 98 %, NIS 93–95 %, RMSE/PCRLB 1.012 / 1.028 / 1.018, 0 divergent.
//!
//! What is left (on 7ea83ec, `EDGES=20,80,100,120,125,130,140,150,180,240,300 RUNS=60 …
//! hold_nees_blocks`): 125–130 s 13.72 (19 % inside) and 140–150 s 13.52 (43 %), both the
//! attitude block (3.33, 3.51) with θ at 1.10 / 1.30 of its σ (1.26 in 150–180 s, where the
//! 12-D NEES is inside at 12.15); u 0.86–0.98 and q 0.84–0.98 after 80 s; r 0.71–0.74 as
//! before (the yaw row's white equivalent, above); after 240 s 11.15 (41 % below: u, q at
//! 0.88, the velocity block 2.61). So the hold's θ, not the arrival's u, is now the excess.
//!
//! # Kept: a share of the low-frequency rest on the pitch row (eleventh session, on 342604d)
//!
//! At 200 runs the hold is above its bounds throughout, not only at 125–150 s: `RUNS=200
//! EDGES=20,40,60,80,100,120,125,130,140,150,165,180,210,240,270,300 … hold_nees_blocks`, NEES
//! 12.28–13.35 over 100–300 s (above on 11–100 % of each window's steps; 80–100 s 11.72, 33 %
//! below), the attitude block 3.13–3.51 with θ at 1.08–1.23 of its σ, q 0.87–0.99, r 0.72; after
//! 240 s 12.32 / 12.19 (27 / 16 % above), so the 60-run deficit there (11.15, above) is that
//! sample's. The pitch row's κ takes the quasi-static 1/(1/τ + K/(2c)) plus a share of the rest
//! up to τ (`nav::tight::RESTORED_LOW_FREQUENCY_SHARE`, 0.1: a calibration, its docs say why
//! white noise there cannot be right on both θ's variance and θ's low-frequency PSD). `RUNS=200
//! EDGES=20,80,300 … hold_nees_blocks` (80–300 s, % inside / mean): share 0 65 % / 12.40, 0.1
//! 86 % / 11.94, 0.15 85 % / 11.81; at 0.3 (`EDGES=20,80,100,120,150,180,240,300`) 180–240 s
//! 81 % and 240–300 s 55 % inside (19 / 45 % below), q 0.75–0.81. At 0.1 per window 80–100 /
//! 100–120 / 120–150 / 150–180 / 180–240 / 240– s: 11.56 / 11.80 / 12.36 / 12.11 / 11.98 / 11.77
//! (60 / 92 / 83 / 98 / 92 / 82 % inside), θ 1.03–1.11, q 0.81–0.88. Field 200 runs
//! (`field_monte_carlo`, above): 12-D NEES 71 → 88 % inside (mean 12.333 → 11.968; 3 → 8 %
//! below, 26 → 4 % above), position NEES 99 % (3.070), NIS per channel 92–95 % (the rates 94 %,
//! 2.964), RMSE/PCRLB 1.012 / 1.027 / 1.020, 0 divergent, largest horizontal error 0.935 m;
//! `MISMATCH=per-seed` 45 → 65 % (12.82 → 12.44), position NEES 98 %, NIS 93–95 %, RMSE/PCRLB
//! 1.012 / 1.028 / 1.017, 0 divergent.
//!
//! What is left at 0.1 (`RUNS=200` and the 16 edges above): 80–100 s 11.56 (40 % below; q 0.82,
//! r 0.79), 140–150 s 12.59 (33 % above; θ 1.18), 240–300 s 11.84 / 11.69 (16 % below); every
//! other window 84–100 % inside; r at 0.72–0.73 through the hold as before (the yaw row's white
//! equivalent, above), q 0.77–0.91.
//!
//! Measured, not kept (`RUNS=60 EDGES=20,80,100,120,125,130,140,150,180,240,300 …
//! hold_nees_blocks`, 125–130 / 140–150 / 240– s NEES and % inside, against 13.72 (19 %) /
//! 13.52 (43 %) / 11.15 (58 %)): the spread ×2/3 (the gust's own Gauss–Markov bound on the
//! water's change over the window, weighted by e's e^{−2|Δt|/τ}, in place of the random walk's
//! q·τ/2) 13.85 (13 %) / 13.49 (43 %) / 11.17 (59 %); the spread of an informed error,
//! (2/3)·max(0, q·τ/2 − σ_u²), decaying as σ_u reaches the gust's σ, 14.17 (2 %) / 13.19 (60 %)
//! / 11.25 (62 %), without the 2/3 14.09 (6 %) / 13.23 (55 %) / 11.23 (61 %); the spread ×1.5
//! 13.58 (28 %) / 13.50 (43 %) / 11.13 (59 %): the spread's size is not what is left. E|u_r|
//! and its slope at σ_e (the spread in the mean and slope too): 80–100 / 100–120 s 11.51 /
//! 12.02 → 14.08 / 14.44, θ 1.29 / 1.39.
//!
//! # Kept: F and G at the damping factor's estimate, the pitch row's share re-chosen (twelfth session, on 9bf9476)
//!
//! The covariance prediction's F and G now carry the Jacobian of the mean's damping-factor
//! term −δk̂_D·M⁻¹·D(ν_r)ν_r (`nav::tight::damping_factor_jacobian`, on the ν, attitude and
//! current columns), and the stabilisers' remainder reads that F and is (1 + δk̂_D) times the
//! model's (the third row of the model README's table under "One vehicle or a fleet", then a
//! patch behind an environment switch). At the previous share 0.1 it took field 88 → 83 %
//! inside: the hold's θ rose above (120–180 s 65 / 77 % inside, 35 / 23 % above, θ 1.10–1.12).
//! The share re-chosen with it, `RUNS=200 EDGES=20,80,100,120,150,180,240,300 …
//! hold_nees_blocks` (the 12-D NEES's % of the steps inside / mean over 20–300 s, the figure
//! `field_monte_carlo` prints; `MISMATCH=per-seed` the fleet; `FROM=201` seeds 201–400; the
//! shares through a prototype environment switch, since removed):
//!
//! | filter | seeds 1–200 | 201–400 | fleet 1–200 |
//! |---|---|---|---|
//! | F at the model's damping, share 0.1 (main) | 87.9 % / 11.97 | 81.4 % / 11.91 | 65.1 % / 12.44 |
//! | F at k̂_D, share 0.1 | 82.7 % / 12.11 | | |
//! | F at k̂_D, 0.15 | 87.0 % / 12.00 | 84.0 % / 11.96 | |
//! | **F at k̂_D, 0.2 (kept)** | **88.7 % / 11.93** | **83.5 % / 11.88** | **81.6 % / 12.05** |
//! | F at k̂_D, 0.25 | 88.5 % / 11.87 | 83.0 % / 11.82 | |
//! | F at k̂_D, 0.3 | 87.0 % / 11.82 | | |
//!
//! Per window at 0.2 (seeds 1–200; 20–80 / 80–100 / 100–120 / 120–150 / 150–180 / 180–240 /
//! 240–300 s): 12.02 / 11.35 / 11.71 / 12.18 / 12.10 / 12.03 / 11.78 (96 / 43 / 83 / 94 / 98 / 92
//! / 88 % inside), against main's 12.08 / 11.56 / 11.80 / 12.36 / 12.11 / 11.98 / 11.77 (95 / 60
//! / 92 / 83 / 98 / 92 / 82 %); θ 1.01–1.09 after 100 s (main 1.05–1.11), p 0.95–0.97 (0.90–0.93),
//! φ 0.97–1.00 (0.94–0.95) outside 150–180 s. Not ≥ 90 %: what is left is the deceleration,
//! 80–100 s at 57 % of its steps below (q 0.78, r 0.78 of their σ; main 40 % below, q 0.82,
//! r 0.79), which the share cannot reach (it falls with every share tried: 50 / 55 / 57 % below
//! at 0.1 / 0.15 / 0.2), and r at 0.73 through the hold (the yaw row's white equivalent, above);
//! the end of the hold 240–300 s 10 % below at 0.2 (q 0.82).
//!
//! # Located: why q and r sit below their σ in the deceleration and r in the hold (thirteenth session, on 5a89908)
//!
//! `hold_rate_budget` (below; `RUNS=60 EDGES=20,80,90,100,120,150,240,300`, seeds 1–60) splits
//! the process noise on v, w, q, r by part. After 80 s it is the stabilisers' remainder
//! (`nav::tight::filter_fin_remainder`) and nothing else: on q and r 6·10⁻⁷ / 6·10⁻⁷ rad²/s³
//! (80–90 s), 8.1·10⁻⁶ / 1.4·10⁻⁵ (90–100 s), 1.8·10⁻⁶ / 3.0·10⁻⁵ (100–120 s), 3.5·10⁻⁷ /
//! 2.0·10⁻⁵ (240–300 s), against the thrust noise's 4–17·10⁻⁹ and 7–9·10⁻⁹ and a few 10⁻⁹ of
//! everything else; q, r error ÷ σ 0.86 / 0.87, 0.75 / 0.76, 0.76 / 0.74, 0.76 / 0.72. So the
//! three hypotheses of the brief:
//!
//! - **the thrust noise at the commanded force**: not it. The filter's is the truth's formula
//!   (`sim::truth_noise::TruthNoise::draw_thrust`: σ_f·|F_i| + σ_N per thruster, F_i =
//!   `Thrusters::forces` of the codes, which clamps to ±128 in the truth and the filter alike;
//!   the filter's `ProcessNoise::command` takes the same `Thrusters::force` of the same codes,
//!   times k̂_T² through the estimated masses), and in the deceleration it is 10⁻³–3·10⁻² of
//!   the rates' PSD.
//! - **the gust twice or through the wrong lever arm**: not it. With the current states on,
//!   `CommandNoise::water_sigma` is zero (`scenario::tuning::command_noise`), so the gust
//!   reaches ν only through the current states' columns of G and the remainder's spread; the
//!   rest of the rates' PSD is a few 10⁻⁹.
//! - **the yaw row's white equivalent**: the cause, and the pitch row's too. The gyro holds
//!   the rate's error at a closed-loop rate β = q/P − λ of 0.95–6.9 s⁻¹ (against the open-loop
//!   λ 0.41–0.72), so a force correlated over τ/2 = 15 s reaches the rate's error only as white
//!   noise of κ = 1/(1/τ + β/2) = 0.3–2.0 s (the exact white equivalent for a first-order loop
//!   of rate β driven by a Gauss–Markov force), where the filter takes κ = τ = 30 s on yaw and
//!   κ_qs + 0.2·(τ − κ_qs) ≈ 7.7 s on pitch (c 0.41 s⁻¹, K 0.36 s⁻²): what is left of P is the gyro's half, an error at
//!   √½ of σ where the remainder dominates P (test
//!   `a_gyro_held_rate_is_conservative_under_the_white_equivalent_at_tau`, the two-state
//!   model of it: r 0.71 at κ = τ, 0.91 at the closed-loop κ, ψ 0.99 → 1.08). `FROM=80 TO=100 RUNS=60 …
//!   hold_model_residual` (the deceleration): the filter's PSD on r 5.6·10⁻⁶ against the
//!   one-step residual's white equivalent over 10 s blocks 1.5·10⁻⁷, on q 3.3·10⁻⁶ against
//!   4.6·10⁻⁷; |u_r|'s remainder e² 1.9·10⁻⁵ against the filter's Var e 9.1·10⁻⁵ (at σ_e, the
//!   spread: u_r itself is consistent there, error² 2.2·10⁻⁴ against σ² 2.3·10⁻⁴).
//!
//! Why it is not fixed by a white noise: with the closed-loop κ the rates are right but the
//! filter draws information on u_r from the yaw and pitch moments k_f·|u_r|·ĉ·x_f that the
//! remainder's low-frequency level had bounded. `RUNS=60 EDGES=20,80,100,120,150,180,240,300 …
//! hold_nees_blocks` (seeds 1–60, a prototype switch per row of g, since removed), 12-D NEES
//! (% inside at 60 runs' bounds) per window 80–100 / 100–120 / 120–150 / 150–180 / 180–240 /
//! 240–300 s:
//!
//! | κ on the row | 80–100 | 100–120 | 120–150 | 150–180 | 180–240 | 240–300 | r | u after 120 s |
//! |---|---|---|---|---|---|---|---|---|
//! | as shipped (τ on v, w, r; pitch κ_qs + 0.2 of the rest) | 11.03 (63) | 11.30 (87) | 12.01 (98) | 11.68 (93) | 11.56 (90) | 10.95 (53) | 0.72–0.79 | 0.85–0.92 |
//! | r: 1/(1/τ + λ/2) (open loop, as pitch's κ_qs) | 11.34 (84) | 11.30 (80) | 12.85 (68) | 13.37 (47) | 14.19 (44) | 13.28 (58) | 0.76–0.87 | 1.25–1.38 |
//! | r: 1/(1/τ + β/2), β = λ + P/R (closed loop) | 11.40 (87) | 11.85 (84) | 20.31 (28) | 23.56 (0) | 19.77 (0) | 17.48 (0) | 0.86–0.93 | 1.78–2.31 |
//! | q and r closed loop | 11.57 (94) | 11.81 (82) | 21.54 (12) | 23.75 (0) | 19.46 (0) | 17.39 (2) | 0.85–0.92 | 1.77–2.25 |
//! | v, w and r closed loop | 11.41 (87) | 12.08 (83) | 18.50 (45) | 18.70 (0) | 15.37 (30) | 14.11 (63) | 0.83–0.90 | 1.41–1.89 |
//! | r closed loop, the rest (τ − κ)·Var e·a²/λ² white on ψ | 11.31 (80) | 11.77 (90) | 19.64 (21) | 17.90 (9) | 14.61 (26) | 14.48 (61) | 0.90–1.04 | 1.39–1.87 |
//! | r closed loop, the rest ÷ β² on ψ | 11.34 (82) | 11.82 (90) | 20.18 (21) | 19.77 (0) | 15.42 (21) | 14.95 (50) | 0.88–0.99 | 1.46–1.99 |
//!
//! The deceleration is fixed by the closed-loop κ (63 → 87–94 % inside); from 120 s, at the
//! kink, u runs to 1.8–2.3 of its σ, ψ to 1.5 and φ to 1.5, and the rest as white noise on
//! ψ's row brings ψ back (0.83–1.02) but not u. `FROM=120 TO=180 RUNS=20 … hold_model_residual`, as shipped →
//! r closed loop: u_r's error² 5.7·10⁻⁴ → 1.41·10⁻³ while the filter's σ² falls 6.6 → 4.3·10⁻⁴
//! (RMS 24.0 → 37.5 mm/s: the estimate is worse, not only its σ), the water part 6.1·10⁻⁴ →
//! 1.60·10⁻³ against 7.0 → 4.5·10⁻⁴, θ's error correlated with u at +0.42 where P has +0.05;
//! the filter's PSD on r 1.75·10⁻⁵ → 5.4·10⁻⁷ against the residual's 10 s white equivalent
//! 1.26·10⁻⁶ → 4.4·10⁻⁶. So the yaw (and pitch) row needs the remainder's variance for the
//! rate and its low-frequency level for what the rate's persistence tells about u_r, and a
//! white noise has one PSD: the remainder as a coloured state (a shaping state, N 38) is what
//! gives both. The ninth session's prototype of that state (above) had r at 0.98–1.12 and u,
//! θ worse, on a filter without the spread and F at k̂_D; re-tried in the fourteenth session
//! on today's filter (below, "Measured, not kept: the shaping state on today's filter").
//!
//! Also measured and not kept: the spread (`nav::tight::fin_remainder_spread`) weighted by
//! 1 − s², s = erf(û_r/(σ_u√2)) (the spread is the open-loop growth of u_r's error where the
//! slopes' information vanishes; away from the kink it held u_r at σ_u, above). `RUNS=200 …
//! hold_nees_blocks`, seeds 1–200, 20–300 s: 88 % inside (mean 12.04; 4 % below, 7 % above)
//! against 89 % (11.93), the deceleration 43 → 71 % but 120–240 s 94 / 98 / 92 → 79 / 89 / 86 %
//! (θ 1.08–1.10); with the pitch row's share re-chosen 0.25 / 0.3, 90 % (11.97) / 91 % (11.92);
//! on seeds 201–400 (`FROM=201`, not used to choose) 74 / 75 / 76 % (12.28 / 12.21 / 12.15;
//! 18–22 % above) at 0.2 / 0.25 / 0.3 against 83 % (11.88) as shipped: it does not hold out.
//!
//! # Measured, not kept: the closed-loop κ blended by the slope (fourteenth session, on 2adae62)
//!
//! The closed-loop κ on the rate rows only where the remainder is not at the kink: per row
//! κ = w·κ_cl + (1 − w)·κ_now, κ_now the shipped one (τ on r, κ_qs + 0.2·(τ − κ_qs) on q),
//! κ_cl = 1/(1/τ + β/2), β = λ + P_ii/R_i (the scalar Kalman–Bucy loop's rate under the gyro:
//! λ = −F_ii at the step's F, P_ii the filter's P_k|k, R_i the gyro's white-noise PSD σ²/rate,
//! `scenario::tuning::velocity_measurement_psd`, 5·10⁻⁷ rad²/s on field; the test
//! `a_gyro_held_rate_is_conservative_under_the_white_equivalent_at_tau` uses the same β),
//! applied to g's row as √(κ/κ_now) after `filter_fin_remainder`, so the covariance
//! prediction, the smoother and `hold_rate_budget` see it; s = erf(û_r/(σ√2)) at σ_u (the
//! filter's σ of u_r) or σ_e (with the spread, the σ Var e is taken at). A prototype behind
//! environment switches (branch `fin-kappa-proto`, e49af14; not on main). `RUNS=200
//! EDGES=20,80,100,120,150,180,240,300 … hold_nees_blocks`, the 12-D NEES's % of the steps
//! inside over 20–300 s / mean (the step-weighted sum of the windows, which reproduces the
//! shipped 88.7 % / 11.93), seeds 1–200 and 201–400, and per window 80–100 / 100–120 / 120–150
//! / 150–180 / 180–240 / 240–300 s (seeds 1–200: NEES, % inside):
//!
//! | weight w of κ_cl (rows) | 1–200 | 201–400 | 80–100 | 100–120 | 120–150 | 150–180 | 180–240 | 240–300 | q, r after 80 s |
//! |---|---|---|---|---|---|---|---|---|---|
//! | 0, as shipped | 88.7 % / 11.93 | 83.5 % / 11.88 | 11.35 (43) | 11.71 (83) | 12.18 (94) | 12.10 (98) | 12.03 (92) | 11.78 (88) | 0.77–0.83, 0.73–0.78 |
//! | s² at σ_u (r) | 89.4 % / 11.92 | 83.4 % / 12.00 | 11.38 (48) | 11.63 (80) | 12.16 (95) | 12.07 (98) | 12.06 (92) | 11.75 (91) | 0.75–0.81, 0.73–0.83 |
//! | s² at σ_e (r) | 89.4 % / 11.91 | 85.6 % / 11.88 | 11.40 (50) | 11.65 (81) | 12.15 (94) | 12.07 (99) | 12.03 (92) | 11.75 (90) | 0.76–0.82, 0.73–0.80 |
//! | \|s\| at σ_e (r) | 89.9 % / 11.89 | 85.4 % / 11.88 | 11.41 (51) | 11.67 (84) | 12.06 (96) | 12.03 (99) | 12.00 (93) | 11.70 (89) | 0.75–0.81, 0.73–0.81 |
//! | 1 − Var e(û_r, σ_e)/Var e(0, σ_e) (r) | 89.2 % / 11.93 | 85.0 % / 11.89 | 11.39 (47) | 11.65 (81) | 12.18 (93) | 12.10 (98) | 12.04 (92) | 11.78 (90) | 0.76–0.82, 0.73–0.80 |
//! | 1 − s² at σ_u (r: closed at the kink) | 88.8 % / 11.93 | 78.1 % / 11.73 | 11.34 (42) | 11.46 (67) | 11.99 (91) | 12.11 (91) | 11.97 (96) | 12.01 (95) | 0.73–0.79, 0.73–0.80 |
//! | 1 − s² at σ_e (r) | 88.5 % / 12.02 | | 11.41 (49) | 11.60 (86) | 12.18 (88) | 12.28 (90) | 12.30 (88) | 11.86 (95) | 0.72–0.78, 0.74–0.82 |
//! | s² at σ_u (q and r) | 77.9 % / 12.20 | | 11.47 (53) | 12.18 (84) | 12.68 (44) | 12.28 (88) | 12.19 (88) | 12.31 (69) | 0.78–0.84, 0.73–0.82 |
//! | s² at σ_e (q and r) | 88.2 % / 11.96 | | 11.42 (46) | 11.65 (82) | 12.24 (90) | 12.16 (94) | 12.08 (91) | 11.80 (91) | 0.77–0.83, 0.73–0.80 |
//! | s² at σ_e (q) | 87.3 % / 11.97 | | 11.34 (43) | 11.69 (84) | 12.25 (90) | 12.18 (92) | 12.09 (90) | 11.83 (89) | 0.77–0.84, 0.73–0.78 |
//! | 1 (r: always closed) | 27.4 % / 17.88 | | 11.63 (68) | 12.92 (58) | 18.78 (0) | 24.53 (0) | 20.51 (0) | 20.96 (0) | 0.71–0.76, 0.88–0.92 |
//! | 1 (q and r) | 25.4 % / 19.82 | | 11.89 (86) | 13.10 (38) | 21.50 (0) | 27.14 (0) | 24.19 (0) | 23.37 (0) | 0.80–0.87, 0.86–0.91 |
//!
//! (Also: w = s at σ_u 88.5 % / 11.89, √s 77.7 %; at σ_e w = √s 88.2 %; with the pitch row's
//! share re-chosen under w = s² or |s| at σ_e, 0.15 / 0.25 / 0.3: 88.2 / 88.8 / 87.0 % and
//! 89.9 / 87.8 / 85.2 %; under 1 − s² at σ_u, 0.1 / 0.15 / 0.25: 87.5 / 88.9 / 88.7 %.) None
//! reaches 90 % on seeds 1–200; the best on both sets (s² or |s| at σ_e on r: 89.4 / 85.6 %,
//! 89.9 / 85.4 %) moves the deceleration 43 → 50–51 % and r there 0.78 → 0.80–0.81, and leaves r at
//! 0.73 through the hold. Why a blend cannot do it: the rates' remainder is large where Var e
//! is, at the kink, and a weight that keeps κ near τ there (to bound the information on u_r,
//! the thirteenth session's finding, reproduced at 200 runs by the "always closed" rows: u at
//! 1.9–2.8 of its σ after 120 s) keeps it near τ exactly where it sets P_rr; away from the
//! kink κ_cl acts on a remainder too small to move r. The weight the other way (closed at the
//! kink) takes u and θ to 1.0 (0.87–1.02, 0.97–1.03) but 100–120 s to 67 % and seeds 201–400 to
//! 78 %. The pitch row likewise: q at 0.72–0.84 under every blend, and the blend on q costs
//! the hold (120–150 s 90 % at σ_e, 44 % at σ_u, θ to 1.10).
//!
//! # Measured, not kept: the shaping state on today's filter (fourteenth session, on 273fb17)
//!
//! The stabilisers' remainder as a Gauss–Markov state ε (N 38, ε at index 37): the remainder
//! of |u_r| = E|u_r| + s·δu_r + ε, stationary variance Var e of the step (at σ_e, with the
//! spread), time τ/2 = 15 s (low-frequency PSD 2·Var e·τ/2 = τ·Var e, the white κ = τ's),
//! entering ν̇ through ∂ν̇/∂ε = a·(1 + δk̂_D) (a = M⁻¹·k_f·(0, c_y, c_z, 0, −x_f c_z, x_f c_y)
//! at x̂, F at k̂_D) in the mean and in Φ (the 6 × 1 congruence of the vertical current's,
//! before the covariance prediction), in place of the white g·gᵀ on every row (the pitch
//! row's κ_qs + 0.2·(τ − κ_qs) included: the restoring is in F). A prototype (branch
//! `fin-shaping-proto`, 54554c1, knobs 6310e6c / 1365809, the pair diagnostic ac83757; not
//! on main; no serialization, FMU or smoother). `RUNS=200 EDGES=20,80,100,120,150,180,240,300
//! nice -n 10 cargo test --release -p auvnav-model --test hold_attitude -- --ignored
//! --nocapture hold_nees_blocks` (and `FROM=201`), the 12-D NEES's % of the steps inside over
//! 20–300 s / mean (the step-weighted sum of the windows), per window 20–80 / 80–100 /
//! 100–120 / 120–150 / 150–180 / 180–240 / 240–300 s (NEES, % inside), and the ratios after
//! 80 s:
//!
//! | | 1–200 | 201–400 | 20–80 | 80–100 | 100–120 | 120–150 | 150–180 | 180–240 | 240–300 | u, θ, q, r after 80 s |
//! |---|---|---|---|---|---|---|---|---|---|---|
//! | as shipped (the prototype with ε uncoupled, `SROWS=63`: the same figures) | 88.7 % / 11.93 | 83.5 % / 11.88 | 12.02 (96) | 11.35 (43) | 11.71 (83) | 12.18 (94) | 12.10 (98) | 12.03 (92) | 11.78 (88) | 0.87–0.98, 0.98–1.09, 0.77–0.83, 0.73–0.78 |
//! | ε on every row | 37.7 % / 13.03 | 49.2 % / 12.71 | 12.28 (79) | 11.96 (94) | 12.35 (77) | 13.19 (22) | 13.74 (0) | 13.97 (5) | 12.97 (24) | 0.91–1.10, 1.01–1.13, 0.92–1.07, 0.93–0.99 |
//! | ε, the pitch row's white kept (`SROWS=16`) | 57.2 % / 11.86 | 56.2 % / 11.64 | 12.05 (93) | 11.31 (39) | 11.22 (39) | 11.87 (35) | 12.22 (77) | 12.39 (54) | 11.33 (38) | 0.93–1.12, 0.91–1.01, 0.67–0.74, 0.92–0.97 |
//! | ε on r only (`SROWS=31`) | 67.1 % / 12.04 | | 12.13 (86) | 11.48 (47) | 11.02 (14) | 12.34 (50) | 12.43 (70) | 12.45 (67) | 11.73 (80) | 0.88–1.07, 0.92–1.16, 0.69–0.74, 0.92–0.97 |
//! | ε's time τ/4 (`STIME=0.25`) | 55.9 % / 12.62 | | 12.26 (79) | 11.93 (94) | 12.08 (90) | 12.83 (39) | 13.01 (26) | 13.19 (19) | 12.50 (69) | 0.87–0.99, 1.00–1.09, 0.91–1.03, 0.92–0.95 |
//! | ε's time τ (`STIME=1`) | 28.6 % / 13.39 | | 12.26 (79) | 12.00 (93) | 12.61 (48) | 13.60 (7) | 14.32 (0) | 14.51 (1) | 13.57 (3) | 0.94–1.19, 1.02–1.15, 0.93–1.10, 0.93–1.02 |
//! | ε's estimate not in the mean (`SMEAN=0`) | 28.2 % / 13.86 | | 12.17 (78) | 11.93 (95) | 12.69 (45) | 14.08 (12) | 16.26 (0) | 15.28 (0) | 13.84 (1) | 0.98–1.63, 0.99–1.12, 0.92–1.03, 0.92–1.02 |
//! | ε's Var e at σ_u, no spread (`SSPREAD=0`) | 22.5 % / 16.69 | | 12.28 (79) | 12.26 (78) | 16.11 (0) | 17.11 (0) | 19.71 (0) | 19.55 (0) | 18.20 (0) | 0.99–1.95, 1.08–1.17, 0.96–1.10, 0.94–1.07 |
//!
//! Not kept: far below 90 % on both sets. What it shows: with the spread, ε makes every
//! state's ratio 0.91–1.13 (q and r from 0.73–0.83 to 0.92–1.07, u and θ no longer run away
//! as in the ninth session's, which the `SSPREAD=0` row reproduces: u to 1.95) and fixes the
//! deceleration (80–100 s 43 → 94 %), yet the 12-D NEES goes above its bounds through the
//! hold. The excess is not new: the 6-D NEES of each pair of blocks minus its two 3-D NEES
//! (ac83757) puts the attitude–velocity cross term at +0.28 / +0.34 / +0.47 / +0.60 / +0.50 in
//! 100–120 … 240–300 s with ε against +0.35 / +0.35 / +0.46 / +0.46 / +0.53 as shipped (every
//! other pair within ±0.25 in both); what changed is the velocity and rate blocks' 3-D NEES,
//! 2.61 / 2.36 → 3.12 / 3.04 at 150–180 s (the attitude block 3.19 → 3.30). As shipped the
//! under-confident q and r (and v, w) offset the overconfident attitude–velocity
//! correlation (θ's error correlated with u, above); with the rates made consistent nothing
//! offsets it (the pairs' figures suggest; the 12-D NEES is not exactly the blocks' and pairs'
//! sum). The shaping state fits the rates; on its own it is worse than shipped.
//! So the 90 % would need the attitude–velocity term fixed with it (guessed here θ against
//! u_r; located below: θ–w). The transit (20–80 s, 96 → 79 %) moves too, where Var e is
//! small: not looked into (a guess, not measured: ε carries what it took up at the start's
//! kink crossing past 20 s).
//!
//! # Located: the attitude–velocity excess is θ–w, from the remainder's rank-one Q (fourteenth session, on bf8d8c6)
//!
//! Per pair of single states i < j, over the steps of a window: the 2-D NEES of (e_i, e_j)
//! under P's 2 × 2 block minus the two 1-D NEES (0 for a consistent P), the mean of
//! e_i·e_j/√(P_ii·P_jj) ("z", the errors' correlation at P's σ) and of P_ij/√(P_ii·P_jj) ("P").
//! A prototype (branch `fin-pairs-proto`, 345b228 on ac83757, with switches in
//! `TightFilter::predict`; not on main). `RUNS=200 EDGES=20,80,100,120,150,180,240,300 nice -n
//! 19 cargo test --release -p auvnav-model --test hold_attitude -- --ignored --nocapture
//! hold_nees_blocks` (and `FROM=201`). As shipped, after 100 s one pair carries the excess:
//! θ–w, per window 100–120 / 120–150 / 150–180 / 180–240 / 240–300 s +0.26 / +0.24 / +0.39 /
//! +0.40 / +0.45 (z +0.44 / +0.54 / +0.55 / +0.59 / +0.56 against P +0.55 / +0.59 / +0.70 /
//! +0.72 / +0.72) on seeds 1–200, +0.27 / +0.29 / +0.32 / +0.50 / +0.51 (z 0.44–0.57, P
//! 0.54–0.72) on seeds 201–400: P ties w to θ more than the errors are tied. θ–u, φ–v, ψ–v
//! and every other attitude–velocity pair within ±0.05 after 80 s (θ–u +0.08 at 120–150 s on
//! 201–400 only); z–θ +0.05, w–q +0.06 / +0.07 in 100–150 s (z 0.17–0.19, P 0.32–0.34). (Also
//! q–r +0.14…+0.25 with z and P both ≈ 0: a per-step correlation whose sign varies, not
//! looked into.) Where P's θ–w correlation comes from, one switch at a time (seeds 1–200;
//! 12-D NEES % inside over 20–300 s / mean, θ–w at 150–180 and 240–300 s, w after 100 s):
//!
//! | switch | 1–200 | θ–w 150–180 (z, P) | θ–w 240–300 (z, P) | w after 100 s |
//! |---|---|---|---|---|
//! | as shipped | 88.7 % / 11.93 | +0.39 (+0.55, +0.70) | +0.45 (+0.56, +0.72) | 0.93–0.97 |
//! | F's ∂ẇ/∂θ zero (the current's rotation, the restoring heave; `PFTW=0`) | 88.6 % / 11.93 | +0.39 (+0.55, +0.70) | +0.45 (+0.56, +0.72) | 0.93–0.97 |
//! | F's ∂ẇ/∂q and ∂q̇/∂w zero (`PFWQ=0`) | 32.1 % / 22.52 | +0.89 (+0.54, +0.77) | +1.00 (+0.55, +0.79) | 0.97–1.01 |
//! | the remainder's w row zero (`PFINW=0`) | 82.1 % / 11.72 | +0.25 (+0.53, +0.64) | +0.34 (+0.55, +0.67) | 0.97–1.01 |
//! | the remainder's rows decorrelated (g_i² on the diagonal only; `PFINDIAG=1`) | 23.3 % / 10.37 | within ±0.05 | within ±0.05 | 0.79–0.88 |
//! | the remainder's w row's cross terms × c, its variance kept: c = 0 (`PFINDIAG=2 PFINC=0`) | 25.0 % / 11.02 | within ±0.05 | within ±0.05 | 0.79–0.89 |
//! | c = 0.6 | 29.7 % / 11.15 | +0.07 (+0.48, +0.58) | +0.10 (+0.50, +0.62) | 0.81–0.90 |
//! | c = 0.8 | 44.2 % / 11.33 | +0.14 (+0.50, +0.62) | +0.18 (+0.53, +0.66) | 0.85–0.93 |
//!
//! So the tie is the stabilisers' remainder's Q = g·gᵀ (`nav::tight::filter_fin_remainder`):
//! one scalar e drives the heave force and the pitch moment (a ∝ (0, c_y, c_z, 0, −x_f c_z,
//! x_f c_y)), so Q's w and q rows are fully correlated, and with the gyro holding q (and θ
//! through the restoring) the filter infers w from them more than the truth allows. Not F:
//! ∂ẇ/∂θ changes nothing, and without the w–q terms of F it is worse. The DVL's lever and
//! the AHRS bias were not switched: the w row's cross terms alone account for the excess.
//! Why the truth's w–q tie is weaker is a guess, not measured (its fin force is at the true
//! cross-flow c_z = w_r − x_f q and k_D, the filter's a at the estimate; and one white
//! equivalent with κ = τ on w and ≈ 7.7 s on q misstates the cross term of two different
//! responses to one coloured force). The shaping state (above) keeps the attitude–velocity
//! excess (+0.28…+0.60): ε is one scalar on every row too. Taking the cross terms down removes the excess but
//! nothing then offsets the under-confident q, r (0.73–0.83) and w falls to 0.79–0.93: the
//! 12-D NEES goes below its bounds (25–44 % inside). What the next fix should be: the two
//! together, the rates made consistent (the shaping state, or the closed-loop κ) and the w
//! row's remainder partly independent of the q, v, r rows (a correlation c of 0.6–0.8 on its
//! cross terms here; ε on v, q, r with w's own share white, or a second scalar for w),
//! measured on seeds 1–200 and 201–400.
//!
//! # Measured, not kept: the rates made consistent together with the w row partly independent (fifteenth session, on aa54170)
//!
//! The fix the section above named, built from its parts on one prototype (branch
//! `fin-combo-proto`, c6509f1: the pair diagnostic and switches of 345b228, the closed-loop κ of
//! e49af14 and the shaping state of 54554c1 / 6310e6c / 1365809 cherry-picked onto aa54170, plus
//! three switches: `SWC=c`, the w row's share of ε times c and the rest, 1 − c², white at κ = τ, so
//! w's low-frequency PSD is kept and only its cross terms with v, q, r go down; `KW=1`, the heave
//! row's white κ variance-matched as the pitch row's is, κ_w = 1/(1/τ + c_w/2), c_w = −F's heave
//! diagonal at the step (a damped DOF driven by a Gauss–Markov force of time T = τ/2: Var w =
//! a_w²·Var e·T/(c_w(1 + c_w T)), white of PSD κ·Var e·a_w² gives κ·Var e·a_w²/(2c_w)), κ = τ
//! being what w's integral, depth, would need, and depth is held by the pressure sensor, eq.
//! (26); `VLAG`, the white g at Var e lagged over τ/2 (ε's P with ε uncoupled, the variance a
//! Gauss–Markov e would have reached), on every row or on q and r). Not on main.
//! `RUNS=200 EDGES=20,80,100,120,150,180,240,300 nice -n 10 cargo test --release -p auvnav-model
//! --test hold_attitude -- --ignored --nocapture hold_nees_blocks` (and `FROM=201`), the 12-D
//! NEES's % of the steps inside over 20–300 s / mean (the step-weighted sum of the windows), per
//! window (NEES, % inside), the ratios per window after 100 s (w, q, r), seeds 1–200 unless said:
//!
//! | | 1–200 | 201–400 | 20–80 | 80–100 | 100–120 | 120–150 | 150–180 | 180–240 | 240–300 | w, q, r after 100 s |
//! |---|---|---|---|---|---|---|---|---|---|---|
//! | as shipped (the prototype with ε uncoupled and every switch off) | 88.7 % / 11.93 | 83.5 % / 11.88 | 12.02 (96) | 11.35 (43) | 11.71 (83) | 12.18 (94) | 12.10 (98) | 12.03 (92) | 11.78 (88) | 0.93–0.97, 0.77–0.83, 0.73 |
//! | closed-loop κ \|s\| at σ_e on r + the w row's cross terms × 0.8 (`KMODE=2 KPOW=1 KROWS=2 PFINDIAG=2 PFINC=0.8`) | 43.1 % / 11.33 |  | 12.02 (96) | 11.24 (38) | 10.85 (10) | 11.10 (27) | 11.32 (49) | 11.27 (42) | 11.00 (9) | 0.85–0.93, 0.75–0.81, 0.73–0.74 |
//! | the same, × 0.9 | 61.6 % / 11.50 |  | 12.03 (96) | 11.28 (38) | 11.08 (21) | 11.37 (57) | 11.54 (79) | 11.51 (69) | 11.23 (35) | 0.88–0.95, 0.75–0.81, 0.73–0.74 |
//! | the w row's remainder × 0.5 (cross terms and its variance; `PFINW=0.5`) | 86.3 % / 11.80 |  | 12.02 (96) | 11.34 (41) | 11.57 (77) | 11.97 (96) | 11.90 (97) | 11.88 (93) | 11.61 (78) | 0.96–1.00, 0.76–0.82, 0.73 |
//! | the w row's remainder zero + closed-loop κ \|s\| at σ_e on r (`PFINW=0 KMODE=2 KPOW=1 KROWS=2`) | 77.8 % / 11.67 |  | 12.02 (95) | 11.37 (44) | 11.45 (55) | 11.79 (87) | 11.68 (91) | 11.73 (89) | 11.38 (57) | 0.97–1.01, 0.75–0.81, 0.73–0.74 |
//! | the w row's variance-matched κ_w = 1/(1/τ + c_w/2) (`KW=1`) | 87.8 % / 11.84 | 82.0 % / 11.79 | 12.02 (96) | 11.34 (41) | 11.62 (80) | 12.01 (97) | 11.97 (98) | 11.93 (93) | 11.66 (83) | 0.95–1.00, 0.76–0.82, 0.73 |
//! | κ_w + closed-loop κ \|s\| at σ_e on r | 86.4 % / 11.80 |  | 12.03 (95) | 11.37 (44) | 11.56 (74) | 11.90 (93) | 11.89 (99) | 11.90 (93) | 11.58 (80) | 0.95–0.99, 0.75–0.81, 0.73–0.74 |
//! | κ_w + the pitch share 0.15 (`KW=1 KSHARE=0.15`) | 88.7 % / 11.91 | 83.4 % / 11.86 | 12.02 (96) | 11.35 (42) | 11.67 (82) | 12.12 (96) | 12.07 (99) | 12.01 (92) | 11.76 (87) | 0.95–0.99, 0.77–0.84, 0.73 |
//! | κ_w + the pitch share 0.1 | 87.3 % / 12.00 |  | 12.03 (95) | 11.36 (44) | 11.72 (85) | 12.27 (88) | 12.22 (91) | 12.11 (90) | 11.90 (90) | 0.95–0.99, 0.79–0.86, 0.73 |
//! | the white g at Var e lagged over τ/2, every row (`VLAG=1`) | 86.8 % / 11.89 |  | 11.89 (87) | 11.41 (45) | 11.65 (82) | 12.18 (94) | 12.09 (97) | 12.02 (92) | 11.77 (88) | 0.94–0.97, 0.77–0.82, 0.72–0.73 |
//! | the same, q and r rows only (`VLAG=2`) | 81.9 % / 11.86 |  | 11.66 (64) | 11.40 (44) | 11.78 (84) | 12.20 (93) | 12.09 (98) | 12.03 (92) | 11.77 (88) | 0.93–0.97, 0.77–0.82, 0.72–0.73 |
//! | ε on every row (`SROWS=0`, the fourteenth session's) | 37.7 % / 13.03 |  | 12.28 (79) | 11.96 (94) | 12.35 (77) | 13.19 (22) | 13.74 (0) | 13.97 (5) | 12.97 (24) | 0.96–1.00, 0.97–1.07, 0.95–0.99 |
//! | ε on v, q, r; w's remainder white at κ = τ (`SROWS=4`, ≡ `SWC=0`) | 68.8 % / 12.15 | 79.2 % / 11.94 | 12.35 (79) | 11.68 (60) | 11.33 (50) | 11.86 (77) | 12.70 (50) | 12.61 (57) | 11.80 (85) | 0.80–0.89, 0.95–1.06, 0.95–0.99 |
//! | ε on v, q, r and 0.6 of w's, w's rest white (`SWC=0.6`) | 67.1 % / 12.26 |  | 12.31 (79) | 11.73 (65) | 11.42 (64) | 11.97 (76) | 12.87 (34) | 12.79 (46) | 11.98 (90) | 0.83–0.91, 0.96–1.07, 0.95–0.99 |
//! | the same, 0.8 (`SWC=0.8`) | 62.2 % / 12.43 |  | 12.30 (79) | 11.78 (74) | 11.59 (81) | 12.20 (74) | 12.97 (19) | 13.08 (27) | 12.23 (86) | 0.87–0.94, 0.96–1.07, 0.95–0.99 |
//! | ε on q, r; v, w white (`SROWS=6`) | 77.6 % / 12.08 | 78.2 % / 11.84 | 12.34 (80) | 11.69 (64) | 11.37 (57) | 12.02 (81) | 12.34 (87) | 12.42 (72) | 11.75 (86) | 0.83–0.91, 0.95–1.07, 0.93–0.97 |
//! | ε on q only (`SROWS=38`) | 52.9 % / 11.46 |  | 12.23 (94) | 11.26 (39) | 11.05 (18) | 11.17 (34) | 11.49 (72) | 11.40 (58) | 11.10 (23) | 0.90–0.95, 0.92–0.97, 0.73 |
//! | ε on r only, v, w, q white (`SROWS=22`; the fourteenth session's `SROWS=31` row, the same NEES figures) | 67.1 % / 12.04 |  | 12.13 (86) | 11.48 (47) | 11.02 (14) | 12.34 (50) | 12.43 (70) | 12.45 (67) | 11.73 (80) | 0.90–0.95, 0.69–0.74, 0.93–0.97 |
//! | ε on q, r; v white, w white × 0.7 (`SROWS=6 PFINW=0.7`) | 72.1 % / 12.26 |  | 12.33 (80) | 11.71 (67) | 11.55 (79) | 12.26 (79) | 12.55 (61) | 12.72 (49) | 12.00 (89) | 0.88–0.95, 0.96–1.07, 0.93–0.97 |
//! | the same, × 0.5 | 67.2 % / 12.37 |  | 12.34 (79) | 11.72 (68) | 11.66 (83) | 12.38 (75) | 12.66 (48) | 12.90 (35) | 12.16 (88) | 0.91–0.97, 0.96–1.07, 0.93–0.96 |
//! | ε on q, r; v white, w white at κ_w (`SROWS=6 KW=1`) | 71.9 % / 12.27 |  | 12.34 (80) | 11.72 (68) | 11.58 (81) | 12.28 (79) | 12.55 (61) | 12.73 (47) | 12.01 (89) | 0.90–0.95, 0.96–1.07, 0.93–0.96 |
//! | ε on v, q, r; w white at κ_w (`SROWS=4 KW=1`) | 64.6 % / 12.36 |  | 12.35 (79) | 11.82 (83) | 11.60 (79) | 12.16 (76) | 12.97 (21) | 12.91 (33) | 12.06 (87) | 0.87–0.93, 0.96–1.07, 0.95–0.99 |
//! | ε on v, q, r and 0.6 of w's, w's rest white at κ_w (`SWC=0.6 KW=1`) | 62.0 % / 12.48 |  | 12.31 (79) | 11.86 (88) | 11.70 (86) | 12.31 (75) | 13.15 (12) | 13.10 (25) | 12.25 (84) | 0.90–0.95, 0.96–1.07, 0.95–0.99 |
//!
//! Not kept: none reaches 90 % on seeds 1–200, and the two that tie or come near the shipped figure
//! do not hold out (κ_w: 87.8 / 82.0 %; κ_w with the pitch share 0.15: 88.7 / 83.4 %, against 88.7
//! / 83.5 %). What they show:
//! - With white noise alone the rates do not become consistent: the closed-loop κ on r moves r from
//!   0.73 to 0.73–0.74 in the hold, so the w row's cross terms taken down (× 0.8 / × 0.9) take the
//!   12-D NEES below its bounds as they did without it (43.1 / 61.6 % inside).
//! - The w row's remainder is larger than w needs: halved (`PFINW=0.5`), or at the variance-matched
//!   κ_w, w is at 0.95–1.00 of its σ after 100 s (0.93–0.97 as shipped), and θ–w falls a little
//!   (240–300 s +0.42 with κ_w against +0.45), but with q and r still at 0.73–0.84 the NEES moves
//!   down with it (86.3 / 87.8 %). κ_w is the derivable part of this record (the depth sensor, eq.
//!   (26), not w's integral, holds z); it does not reach the target on its own, and the pitch share
//!   re-chosen under it (0.15) only returns the shipped figure.
//! - The remainder's variance lagged over τ/2 (`VLAG`) does not touch the deceleration (45 % of
//!   the 80–100 s steps inside against 43 %, q and r 0.82 / 0.81 against 0.78) and costs the transit (87 / 64 %): what
//!   holds q and r above their errors there is not the white noise's response to a step in Var e.
//! - With the shaping state and w's remainder white, the θ–w excess is gone in the hold (+0.06 at
//!   most after 100 s with `SROWS=4`, against +0.45), and q, r are at 0.95–1.06, 0.95–0.99: the
//!   pair the section above located was the cause it named. But three things remain: the lateral
//!   counterpart, v–r (the remainder's a ∝ (c_y, x_f c_y) on v and r), +0.08…+0.15 (z −0.29…−0.31,
//!   P −0.34…−0.37) with ε on v, with u at 1.08–1.13 at 150–240 s (vel–rate pair +0.23…+0.25); w
//!   falls to 0.80–0.89, the 100–120 s window below on 50 % of its steps and 150–240 s above on
//!   43–50 %; and the transit, 20–80 s, is at 79–80 % (20–21 % of its steps above; 96 % as shipped)
//!   in every shaping variant (76–79 % on seeds 201–400), with θ–w there +0.26…+0.30 (+0.17 as
//!   shipped) even with w's remainder white, so not from ε on w (from ε on q through F's w–q terms:
//!   a guess, not measured). Where in the transit (`EDGES=20,30,40,50,60,80,100`, `SROWS=6`
//!   against as shipped): 20–30 / 30–40 / 40–50 / 50–60 / 60–80 s 12.21 / 12.06 / 12.13 / 12.24 /
//!   12.69 (55 % above) against 11.94 / 11.80 / 11.82 / 12.02 / 12.28 (10 % above), θ–w +0.25…+0.32
//!   against +0.08…+0.25: higher by 0.2–0.4 throughout, most at 60–80 s, so not what ε took up at
//!   the launch; ε on q alone keeps the transit at 94 % and ε on r alone takes it to 86 %. The
//!   transit alone costs ≈ 4 points of the 20–300 s figure, so no shaping variant can reach 90 %
//!   until it is fixed. ε on q and r only, v and w white
//!   (`SROWS=6`), is the best of them (77.6 / 78.2 %); taking w's white down under it (× 0.7, ×
//!   0.5, κ_w) moves 100–120 s up and the hold further above (72.1 / 67.2 / 71.9 %).
//!
//! Where this leaves the 12-D NEES: the white remainder cannot make q and r consistent (every
//! blend, lag and share leaves them at 0.72–0.86), and the shaping state that does brings the
//! transit's excess with it. A next attempt, not measured: ε on q and r with w and v white
//! (`SROWS=6`) and the transit's excess located first (with ε on r alone as well). What is known
//! of it: ε has nothing to carry there. `FROM=20 TO=60` and `FROM=60 TO=80 RUNS=20 SROWS=63 …
//! hold_model_residual` on the prototype: the filter's Var e 5.4·10⁻¹⁷ / 4.5·10⁻¹⁷ (|û_r|/σ_u 61
//! / 53, û_r 1.45 / 0.94 m/s), so ε's driving noise and its coupling a·ε are nil through 20–80
//! s; and the transit does not follow ε's time or mean (the fourteenth session's `STIME=0.25` /
//! `1` and `SMEAN=0` rows: 79 / 79 / 78 %). So the 0.2–0.4 it adds from 20 s on comes from
//! before 20 s, the launch's kink crossing under ε (measured next; through which states it
//! persists, the biases or the current, not measured).
//!
//! The launch, measured: `SGATE=t0` (prototype af53474 on `fin-combo-proto`) keeps ε uncoupled,
//! every row's white g on, for the first t0 s of a run. At t0 = 20 s the transit is back (95–96 %
//! inside, θ–w +0.14…+0.16 against +0.26…+0.30), so the transit's excess is what ε takes up at the
//! launch's kink crossing. The deceleration's recovery goes with it (80–100 s 64 → 43 % with ε on
//! q, r), though q and r stay at 0.90–0.92 there: the 12-D NEES's lift in the deceleration under ε
//! was the launch's too. Same command, seeds 1–200 (201–400 where given):
//!
//! | | 1–200 | 201–400 | 20–80 | 80–100 | 100–120 | 120–150 | 150–180 | 180–240 | 240–300 | w, q, r after 100 s |
//! |---|---|---|---|---|---|---|---|---|---|---|
//! | ε on q, r; v, w white, ε coupled only after 20 s (`SROWS=6 SGATE=20`) | 78.4 % / 11.96 |  | 11.97 (95) | 11.36 (43) | 11.27 (41) | 11.96 (81) | 12.32 (89) | 12.42 (72) | 11.75 (86) | 0.83–0.91, 0.95–1.08, 0.93–0.97 |
//! | ε on every row, after 20 s (`SROWS=0 SGATE=20`) | 40.7 % / 12.91 |  | 12.00 (95) | 11.56 (75) | 12.21 (81) | 13.11 (28) | 13.71 (0) | 13.95 (5) | 12.97 (24) | 0.96–1.00, 0.97–1.07, 0.95–0.99 |
//! | ε on v, q, r; w white, after 20 s (`SROWS=4 SGATE=20`) | 70.0 % / 12.03 |  | 11.97 (95) | 11.31 (40) | 11.23 (38) | 11.80 (73) | 12.69 (52) | 12.61 (57) | 11.80 (86) | 0.80–0.89, 0.95–1.07, 0.95–0.99 |
//! | ε on q, r; v white, w white at κ_w, after 20 s (`SROWS=6 KW=1 SGATE=20`) | 73.1 % / 12.15 |  | 11.96 (95) | 11.37 (43) | 11.44 (66) | 12.22 (80) | 12.53 (66) | 12.73 (48) | 12.01 (89) | 0.89–0.95, 0.95–1.07, 0.93–0.96 |
//! | ε on q, r; v, w white, after 20 s, ε's time τ/4 (`SROWS=6 SGATE=20 STIME=0.25`) | 78.9 % / 11.77 |  | 12.02 (96) | 11.34 (42) | 11.15 (24) | 11.78 (78) | 11.96 (100) | 12.04 (88) | 11.50 (73) | 0.83–0.91, 0.92–1.04, 0.90–0.94 |
//! | ε on v, q, r; w white, after 20 s, τ/4 (`SROWS=4 SGATE=20 STIME=0.25`) | 75.6 % / 11.71 |  | 12.02 (96) | 11.30 (40) | 11.10 (22) | 11.51 (68) | 11.92 (98) | 11.97 (87) | 11.46 (66) | 0.79–0.89, 0.92–1.02, 0.92–0.94 |
//! | ε on q, r; v white, w white at κ_w, after 20 s, τ/4 (`SROWS=6 KW=1 SGATE=20 STIME=0.25`) | 82.1 % / 11.95 | 82.6 % / 11.78 | 12.01 (96) | 11.35 (42) | 11.32 (52) | 12.05 (84) | 12.16 (98) | 12.33 (79) | 11.75 (86) | 0.89–0.95, 0.92–1.04, 0.90–0.94 |
//! | ε on q, r; v white, w's remainder zero, after 20 s, τ/4 (`SROWS=6 PFINW=0 SGATE=20 STIME=0.25`) | 80.9 % / 11.96 |  | 12.01 (96) | 11.32 (42) | 11.22 (42) | 11.87 (79) | 12.19 (98) | 12.42 (75) | 11.85 (90) | 0.96–1.00, 0.92–1.03, 0.90–0.94 |
//! | ε on q, r; v, w white at κ_v, κ_w, after 20 s, τ/4 (`SROWS=6 KW=1 KV=1 SGATE=20 STIME=0.25`; 64c35a2) | 83.1 % / 11.96 | 84.1 % / 11.79 | 12.01 (96) | 11.43 (47) | 11.38 (60) | 12.03 (82) | 12.21 (94) | 12.32 (82) | 11.75 (86) | 0.88–0.94, 0.92–1.03, 0.91–0.94 |
//! | the same at ε's time τ/2 (`SROWS=6 KW=1 KV=1 SGATE=20`) | 73.0 % / 12.17 |  | 11.97 (95) | 11.45 (50) | 11.51 (72) | 12.21 (81) | 12.60 (61) | 12.78 (44) | 12.00 (90) | 0.88–0.94, 0.96–1.07, 0.93–0.97 |
//!
//! The best of these, 83.1 / 84.1 % (v's and w's white at their variance-matched κ), is far below
//! 90 % on seeds 1–200 and 5.6 points below the shipped figure there, though 0.6 point above it on
//! 201–400: not kept. With the launch taken out, the rest is the balance the sections above
//! describe: ε with its time τ/4 and v, w white brings the hold inside (150–180 s 94–100 %, 180–240
//! s 75–88 %), and the deceleration and the arrival stay below (80–120 s 22–60 %), where the 12-D
//! NEES is 11.1–11.4 with q and r at 0.90–0.92 and v at 0.84–0.90 (the v row's white at κ = τ, now
//! independent of r's ε; 0.94–0.96 as shipped; 0.93 at κ_v = 1/(1/τ + c_v/2), c_v = −F's sway
//! diagonal, with the position block's NEES unchanged, 2.90–3.17). A gate by time is not a filter
//! design (it stands for what ε should not take up at the launch); it located the transit's excess,
//! nothing more.
//!
//! # Measured, landed and reverted: the spread only once the kink is reached, the pitch share 0.25 (fifteenth session, on 65199c9)
//!
//! What the deceleration (80–100 s) is below its bounds with: Var e at σ_u² + the full spread
//! q_ur·τ/2 (`nav::tight::fin_remainder_spread`), 5 times the remainder's measured e² there
//! (the thirteenth session's `FROM=80 TO=100` residual: 9.1·10⁻⁵ against 1.9·10⁻⁵, u_r itself
//! consistent), so q and r at 0.78 of their σ. The spread is u_r's error's open-loop growth
//! where the slopes' information vanishes, at the kink; arriving from a cruise nothing has
//! spread yet. `nav::tight::SpreadMemory` weights the spread by the largest 1 − s² of the
//! last τ/2 s, each step's discounted by e^{−Δt/(τ/2)} (s = erf(û_r/(σ_u√2))), in the filter
//! and the filter-model bound alike (a `SpreadMemory` type, not on main); `RESTORED_LOW_FREQUENCY_SHARE` re-chosen with it.
//! Prototype first (branch `fin-decel-proto`, 719806b on `fin-combo-proto`, `SLAG=1|2|3`,
//! every other switch off and ε uncoupled, `SROWS=63`), then the change itself (the same
//! figures to the digit for 1 with the share 0.25). `RUNS=200
//! EDGES=20,80,100,120,150,180,240,300 nice -n 10 cargo test --release -p auvnav-model --test
//! hold_attitude -- --ignored --nocapture hold_nees_blocks` (and `FROM=201`), the 12-D NEES's %
//! of the steps inside over 20–300 s / mean (the step-weighted sum of the windows) and per
//! window (NEES, % inside):
//!
//! | | 1–200 | 201–400 | 20–80 | 80–100 | 100–120 | 120–150 | 150–180 | 180–240 | 240–300 |
//! |---|---|---|---|---|---|---|---|---|---|
//! | before (share 0.2, the full spread) | 88.7 % / 11.93 | 83.5 % / 11.88 | 12.02 (96) | 11.35 (43) | 11.71 (83) | 12.18 (94) | 12.10 (98) | 12.03 (92) | 11.78 (88) |
//! | memory: decaying maximum (`SLAG=1`), share 0.2 | 89.6 % / 11.99 | 84.4 % / 12.03 | 12.02 (96) | 11.54 (70) | 11.66 (84) | 12.28 (86) | 12.18 (92) | 12.12 (90) | 11.83 (92) |
//! | first-order lag of 1 − s² over τ/2 (`SLAG=2`), 0.2 | 85.2 % / 12.11 | | 12.02 (96) | 11.55 (73) | 12.76 (38) | 12.43 (73) | 12.23 (90) | 12.19 (89) | 11.87 (94) |
//! | instantaneous 1 − s² (`SLAG=3`), 0.2 | 88.4 % / 12.04 | | 12.03 (96) | 11.55 (71) | 11.74 (86) | 12.37 (79) | 12.24 (89) | 12.20 (86) | 11.89 (94) |
//! | decaying maximum over τ (`SLAG=1 SLAGT=1`), 0.2 | 89.8 % / 11.97 | | 12.02 (96) | 11.53 (69) | 11.64 (83) | 12.24 (89) | 12.15 (94) | 12.09 (91) | 11.81 (90) |
//! | decaying maximum + closed-loop κ \|s\| at σ_e on r (`KMODE=2 KPOW=1 KROWS=2`), 0.2 | 90.9 % / 11.96 | 76.1 % / 12.25 | 12.04 (95) | 11.55 (71) | 11.64 (82) | 12.17 (93) | 12.13 (95) | 12.12 (91) | 11.79 (93) |
//! | **decaying maximum, share 0.25 (landed as 45a08a6, reverted)** | **90.5 % / 11.92** | **85.5 % / 11.91** | 12.02 (96) | 11.53 (68) | 11.58 (80) | 12.15 (94) | 12.08 (98) | 12.04 (92) | 11.74 (89) |
//! | decaying maximum, share 0.3 | 89.8 % / 11.87 | 84.9 % / 11.83 | 12.02 (96) | 11.52 (67) | 11.53 (75) | 12.05 (96) | 12.00 (99) | 11.98 (93) | 11.67 (85) |
//!
//! Seeds 201–400 per window, share 0.25 with the memory: 12.15 (97) / 11.50 (72) / 11.82 (69) / 12.12 (90) / 11.69
//! (86) / 11.99 (84) / 11.74 (83), against 12.15 (97) / 11.32 (44) / 11.87 (74) / 12.00 (88) /
//! 11.69 (85) / 11.96 (83) / 11.76 (84). The closed-loop κ on top reaches 90.9 % on seeds
//! 1–200 but not on 201–400 (76.1 %: 120–150 s 11 % inside): not kept. What is left: the
//! deceleration at 68 % (q, r 0.84 / 0.83 of their σ at 0.2 with the memory, against 0.78 /
//! 0.78), the arrival 100–120 s at 69–80 % (below), r at 0.73 through the hold.
//!
//! Field (`RUNS=200 … field_divergence -- --ignored --nocapture field_monte_carlo`) with it:
//! 12-D NEES 91 % (11.919), position NEES 99 % (3.067), NIS 92–95 %, RMSE/PCRLB 1.011 / 1.027
//! / 1.020, 0 divergent; paper-disturbed (`cargo run --release -p xtask -- demo --scenario
//! paper-disturbed --runs 20 --no-fmu`) 1.03 / 1.00 / 1.02 × PCRLB, NEES 95 / 86 %, NIS 95 %,
//! 0 / 20. Reverted because survey (`--scenario survey --runs 20 --no-fmu`) lost its 12-D NEES:
//! 91 → 86 % of the steps inside (mean 12.534, 9 % above), the rest of the row as before (0.99
//! / 1.01 / 1.01 × PCRLB, position NEES 96 %, NIS 94–95 %, 0 / 20). On the survey's long legs
//! û_r stays far from the kink, so the memory takes the spread away almost everywhere; which
//! of the two (the memory or the share) costs it: the memory (next section). Code: branch `fin` at
//! 45a08a6 (reverted by 188f6fe), prototype `fin-decel-proto` 719806b.
//!
//! # Kept: the spread's memory only on an approach from a cruise (sixteenth session, on 80ced54)
//!
//! Which half of the reverted change cost the survey (`nice -n 10 cargo run --release -p xtask
//! -- demo --scenario survey --runs 20 --no-fmu`, the default mode's 12-D NEES after 20 s, %
//! of the steps inside / mean; prototype branch `fin-decel2-proto` c97ba15, switches `SMEM`,
//! `PSHARE`): the memory at the share 0.2 (`SMEM=1 PSHARE=0.2`) 85 % / 12.555 (9 % above); the
//! share 0.25 without the memory (`SMEM=0 PSHARE=0.25`) 92 % / 11.623; as shipped 91 % (the
//! README's row). So the memory, not the share. Where: `hold_arrival_trace` (now on
//! `SCENARIO`) over the survey, `RUNS=4 FROM=0 TO=3600 BIN=100`, prints the same figures to the
//! digit with and without the memory until 3 000 s (on the legs |û_r|/σ_u is 64–172, the
//! remainder nil at any spread), and differs only in the final hold (3 000–3 600 s), where
//! |û_r|/σ_u is 0.8–2.0 and the mean u_r −0.013…−0.047 m/s, one side of the kink (the current):
//! the memory decays there, the spread goes, and the hold goes overconfident.
//!
//! So the spread is weighted by the memory only on an approach: û_r heading for the kink, its
//! rate low-passed over 2 s, the crossing expected within τ/2 at that rate, begun farther than
//! 5σ_u away (a cruise, where the slopes hold u_r's error at σ_u), latched until the memory
//! reaches 1/2 (the kink reached) or û_r turns away; then the weight grows as the time since
//! over τ/2 to 1 (a random walk's spread), the memory where larger; everywhere else 1
//! (`nav::tight::SpreadMemory`). `RUNS=200 EDGES=20,80,100,120,150,180,240,300 nice -n 10 cargo
//! test --release -p auvnav-model --test hold_attitude -- --ignored --nocapture
//! hold_nees_blocks` (and `FROM=201`): the windows' % are rounded, so their step-weighted sum
//! can be off by a few tenths; the test now prints the exact count over all windows too (the
//! figure in brackets, where measured; the earlier sections' 20–300 s figures are the rounded
//! sums). Per window (NEES, % inside), seeds 1–200:
//!
//! | | 1–200 | 201–400 | 20–80 | 80–100 | 100–120 | 120–150 | 150–180 | 180–240 | 240–300 |
//! |---|---|---|---|---|---|---|---|---|---|
//! | as shipped (`SMEM=0 PSHARE=0.2`) | 88.7 % / 11.93 | 83.5 % / 11.88 | 12.02 (96) | 11.35 (43) | 11.71 (83) | 12.18 (94) | 12.10 (98) | 12.03 (92) | 11.78 (88) |
//! | memory on any approach, no distance, no latch (`SMEM=2`), share 0.25 | 88.7 % / 11.86 | | 12.02 (96) | 11.50 (62) | 11.49 (68) | 12.04 (96) | 12.00 (99) | 11.97 (92) | 11.69 (85) |
//! | latched approach from beyond 5σ_u (`SMEM=4`), share 0.25 | 89.3 % / 11.87 | | 12.02 (96) | 11.52 (66) | 11.49 (68) | 12.05 (97) | 12.01 (99) | 11.96 (93) | 11.69 (85) |
//! | the same, share 0.2 (weight back to 1 at the approach's end) | 90.1 % (89.86) / 11.93 | 84.8 % (85.04) / 11.89 | 12.02 (96) | 11.53 (68) | 11.56 (74) | 12.16 (94) | 12.10 (98) | 12.03 (92) | 11.78 (89) |
//! | the same from beyond 3σ_u / 8σ_u (`SFAR`) | 90.1 % / 89.9 % | | | | | | | | |
//! | the same, latch to 0.9 (`SLATCH=0.9`) | 90.1 % | | | | | | | | |
//! | the same, horizon τ/4 / τ (`SAPP=0.5` / `2`) | 89.9 % / 89.9 % | | | | | | | | |
//! | the same, rate low-passed over 1 s / 4 s (`SRATET`) | 89.6 % / 90.3 % (90.16) | — / (85.29) | | 11.50 (62) / 11.54 (70) | 11.56 (73) / 11.58 (78) | | | | |
//! | **+ the weight regrown over τ/2 from the approach's end, max with the memory (kept, 2 s)** | **90.3 % (90.20) / 11.93** | **85.2 % (85.29) / 11.89** | 12.02 (96) | 11.54 (70) | 11.58 (78) | 12.16 (94) | 12.10 (98) | 12.03 (92) | 11.78 (88) |
//! | regrown from the memory, w + (1 − w)·t/(τ/2) | (90.14) | | 12.02 (96) | 11.54 (69) | 11.57 (78) | 12.16 (94) | 12.10 (98) | 12.03 (92) | 11.78 (88) |
//! | regrown, max, rate over 4 s | (90.34) | | 12.02 (96) | 11.54 (70) | 11.61 (81) | 12.15 (93) | 12.10 (98) | 12.03 (92) | 11.78 (88) |
//!
//! The 60-run screen (`RUNS=60`, seeds 1–60; rounded sums): as shipped 82.2 % / 11.47, the
//! memory everywhere at 0.25 83.4 % / 11.48, `SMEM=2` / `3` (latched, no distance) / `4` at 0.25
//! 82.3 / 82.3 / 82.6 %; the deceleration 63 → 81–82 % in each. The regrowth and its max with
//! the memory were a temporary switch on the change itself (`SRAMP=1`, `SRAMPM=1`; not kept on
//! a branch), the kept code its arithmetic to the step count (12 628 of 14 000 steps). The rate's
//! time, 2 s, was set before measuring and kept, though 4 s measured higher on seeds 1–200.
//! The kept change, other rows: survey (command above) 91 % / 11.638 (6 % below, 2 % above),
//! position NEES 96 %, 0.99 / 1.01 / 1.01 × PCRLB, NIS 94–95 %, 0 / 20 — as shipped;
//! paper-disturbed (`--scenario paper-disturbed`) 1.03 / 1.00 / 1.02 × PCRLB, NEES 95 / 85 %,
//! NIS 95 %, 0 / 20; `RUNS=200 … field_divergence -- --ignored --nocapture field_monte_carlo`:
//! 12-D NEES 90 % (11.928, 7 % below, 3 % above; verdict consistent), position NEES 99 %
//! (3.066), NIS 92–95 %, RMSE/PCRLB 1.011 / 1.027 / 1.020, 0 divergent, largest horizontal
//! error 0.934 m; on the variant without the regrowth the same but 11.927 and the verdict "not
//! consistent" (89.86 %).
//! What is left: the deceleration at 70 % (80–100 s), the arrival 100–120 s at 78 % (below),
//! r at 0.73 through the hold, and seeds 201–400 at 85 %.
//!
//! # Kept: E|u_r| and its slope at the window's mean spread (seventeenth session, on c598e0e)
//!
//! Why seeds 201–400 sat 5 points below 1–200: `PERRUN=8 DROP=5` on `hold_nees_blocks` (the
//! runs whose window mean of the 12-D NEES is largest and smallest, and the % inside without
//! the 5 runs of the largest 20–300 s mean), then `hold_run_trace` (`SEED=k`, one run's
//! z-scores over time) on the outliers. The windows 201–400 lose against 1–200 (as shipped, %
//! inside / % above / % below): 100–120 s 68 / 19 / 13 against 78 / 0 / 22, 120–150 s 89 / 8 / 3
//! against 94 / 6 / 0, 150–180 s 86 / 0 / 14 against 98 / 2 / 0, 180–240 s 83 / 7 / 10 against
//! 92 / 6 / 2, 240–300 s 83 / 1 / 16 against 88 / 1 / 10. Both at once: the bulk is below (the
//! per-run median of a window's mean NEES 10.95–11.32 on 201–400, 11.04–11.64 on 1–200, the
//! means 11.5–12.2; q and r at 0.75–0.85 and 0.73 of their σ) and a few runs carry the windows
//! above: seed 286 (100–120 s mean 54.3, 120–150 s 45.3: alone +0.27 and +0.23 on the 200-run
//! mean), 342 (180–240 s 42.2), on 1–200 seed 128 (240–300 s 38.5); the top 8 runs of a window
//! carry 0.73–1.00 of its mean. Without the 5 runs of the largest mean the % inside *falls*
//! (1–200 90.20 → 85.79 %, 201–400 85.29 → 82.54 %, both to more steps below): the 90 % rests
//! on the tail offsetting the bulk's under-confidence. What the tail runs do (the attitude
//! block 17–20 of its 3): the gust takes the true u_r across the kink (to −0.03…−0.07 m/s)
//! while the filter's û_r stays on the other side (+0.1…+1.5 σ_u), the north current 2–4 σ off,
//! θ 6–10 of its σ (0.45–0.55 mrad) and the AHRS θ bias ±5 σ for 10–30 s (seed 286 at 113–135 s,
//! 342 at 198–220 s, 128 at 256–276 s). At σ_u the fin forces' slope erf(û_r/(σ_u√2)) is
//! ±0.7–0.9 there, so they tell the filter a *sign* of u_r that the truth's |u_r| does not
//! carry, and a larger true |u_r| reads as a larger û_r on the wrong side. The other outliers
//! (seeds 92, 339, 387, 63: the position block 7–12 of its 3 through the whole run, ψ and the
//! AHRS ψ bias at ±2 σ) are not the kink; not diagnosed.
//!
//! The change: E|u_r| and its slope taken under √(σ_u² + ½·w·q_ur·τ/2), w the spread's weight
//! (`nav::tight::fin_linearisation_sigma`, `FIN_LINEARISATION_SPREAD_SHARE` = ½), in the filter
//! and the filter-model bound: the remainder is already taken at σ_u² + the spread reached at
//! the window's end, and the linear part acts over the same window, over which u_r's error
//! spreads linearly from σ_u², mean σ_u² + ½ of the spread. Prototype branch `fin-sign-proto`
//! f9a664f (`FINSIG=k`, the share, with the previous step's weight; 0 is as shipped bit for
//! bit), then the change itself (the same figures to the step count at ½). `RUNS=200
//! EDGES=20,80,100,120,150,180,240,300 nice -n 10 cargo test --release -p auvnav-model --test
//! hold_attitude -- --ignored --nocapture hold_nees_blocks` (`FROM=201`, `FROM=401`): steps
//! inside of 14 000 (%), per window % inside:
//!
//! | share | 1–200 | 201–400 | pooled 1–400 | 401–600 | 80–100 | 100–120 | 120–150 | 150–180 | 180–240 | 240–300 (1–200) |
//! |---|---|---|---|---|---|---|---|---|---|---|
//! | 0 (as shipped) | 12 628 (90.20) | 11 940 (85.29) | 87.74 | 12 087 (86.34) | 70 | 78 | 94 | 98 | 92 | 88 |
//! | 0.25 | 12 674 (90.53) | 11 906 (85.04) | 87.79 | | 75 | 84 | 96 | 99 | 94 | 82 |
//! | **0.5 (kept)** | **12 732 (90.94)** | **12 049 (86.06)** | **88.50** | **12 534 (89.53)** | 78 | 90 | 96 | 99 | 96 | 80 |
//! | 0.75 | 12 720 (90.86) | 12 125 (86.61) | 88.73 | | 79 | 90 | 91 | 98 | 96 | 82 |
//! | 1 | 12 528 (89.49) | 12 119 (86.56) | 88.03 | | 80 | 79 | 79 | 96 | 96 | 86 |
//!
//! ½ is the derived value; 0.75 measured 0.23 points higher pooled (64 steps of 28 000), not
//! chosen for it. Seeds 201–400 at ½ per window: 87 / 79 / 83 / 87 / 87 / 77 % (80–100 …
//! 240–300 s), 100–150 s still 16–18 % above (seed 286 43.1 / 33.2 at share 1, the largest);
//! seeds 401–600 as shipped → ½: 20–80 s 91 → 91, 80–100 s 100 → 98, 100–120 s 87 → 86,
//! 120–150 s 54 → 57 (46 → 43 % above), 150–180 s 99 → 100, 180–240 s 92 → 95, 240–300 s 80 →
//! 91 %. So it takes part of the tail (the hold's windows above on 401–600, 100–120 s on 1–200)
//! and lifts the deceleration a little; the bulk's under-confidence (q, r 0.73–0.85, the
//! end of the hold below: 240–300 s 88 → 80 % on 1–200) stays. `RUNS=200 … field_divergence --
//! --ignored --nocapture field_monte_carlo`: 12-D NEES 91 % (11.890, 7 % below, 2 % above;
//! consistent), position NEES 99 % (3.068), NIS 92–95 %, RMSE/PCRLB 1.011 / 1.027 / 1.021, 0
//! divergent, largest horizontal error 0.934 m. Survey (`nice -n 10 cargo run --release -p xtask
//! -- demo --scenario survey --runs 20 --no-fmu`): 12-D NEES 91 → 92 % (11.638 → 11.600; 6 %
//! below, 2 % above), position NEES 96 %, 0.99 / 1.01 / 1.01 × PCRLB, NIS 94–95 %, 0 / 20;
//! paper-disturbed (`--scenario paper-disturbed`): 1.04 / 1.00 / 1.02 × PCRLB (x 1.03 before),
//! NEES 95 / 86 % (85 before), NIS 95 %, 0 / 20.
//! The tail after the change (seeds 201–400, `PERRUN=3 DROP=5`): seed 286's 100–120 / 120–150 s
//! means 54.3 / 45.3 → 47.4 / 39.6, seed 342's 180–240 s 42.2 → 30.7; without the 5 runs of the
//! largest mean 82.54 → 81.59 % (more of the bulk below still).
//! What is left: the bulk's under-confidence (q, r at 0.73–0.85 of their σ, the end of the
//! hold below its bounds), the runs across the kink it only shortens (201–400's 100–150 s), the
//! position/heading outlier runs, and seeds 201–400 at 86 %.
//!
//! # Located: the position/heading outlier runs are χ²'s tail; what holds 1 000 runs at 82 % (seventeenth session, on 8e58649)
//!
//! The second kind of outlier of the section above (seeds 92, 339, 387, 63: the position block
//! at 7–12 of its 3 for 100–200 s, ψ and the AHRS ψ bias at ±2 σ). `hold_position_trace`
//! (`SEED=k BIN=20`: the position error and ÷ σ, each buoy's position error, the range biases,
//! the range scale s, the surface current, ψ and b_ψ ÷ σ, the error relative to the buoys'
//! mean error, the truth's b_ψ, β_i, s) on each. The geometry is the same in every run: the
//! hold at (100, 0) m, the buoys 40 m east of the track with a 100 m north–south baseline,
//! drifting at the surface current (0.15, 0.05) m/s, so the two lines of sight cross at 56° at
//! 80 s and 83° at 300 s; buoy 1 silent 120–180 s. What differs is the draws:
//!
//! - seed 92: north error +0.27…+0.43 m from 80 to 200 s (z +2.5…+3.5, σ_N 0.10–0.13 m), of
//!   it +0.13…+0.40 m relative to the buoys' mean error; ψ +0.9…+2.6 σ, b̂_ψ −0.6…−2.7 σ (truth
//!   b_ψ +2.0…+7.1 mrad); truth s +640…+1 720 ppm (0.6–1.7 σ) with ŝ 0.8–1.7 σ below it;
//!   β_1 +3.7 σ at 20 s;
//! - seed 339: north −0.27…−0.34 m from 40 s (z −1.8…−3.3), −0.19…−0.56 m relative to the
//!   buoys; truth b_ψ −10.9…−13.0 mrad (−2.2…−2.6 σ), ψ −1.2…−3.0 σ; truth s −840…−1 530 ppm
//!   with ŝ 0.6–1.7 σ above it; the surface current north +2.1…+3.1 σ after 140 s;
//! - seed 387: north and east −0.21…−0.35 / −0.21…−0.52 m (z to −2.6 / −2.8); truth b_ψ
//!   −2.6…−6.5 mrad, ψ −0.3…−1.3 σ; s −760…+250 ppm;
//! - seed 63: east +0.29…+0.40 m from 100 s (z +1.7…+3.1); ψ +0.8…+2.3 σ; s +590…+930 ppm
//!   with ŝ up to 1.1 σ below it.
//!
//! So a 0.2–0.5 m error of the vehicle against the buoys (the buoys' own mean error stays
//! ≤ 0.25 m), held for 100–200 s, of ψ's sign, with a sound-speed draw of 0.6–1.7 σ that ŝ
//! follows only partly in three of the four. Whether the filter misses it is a population
//! question, and `RUNS=1000 EDGES=20,80,100,120,150,180,240,300 nice -n 10 cargo test
//! --release -p auvnav-model --test hold_attitude -- --ignored --nocapture hold_nees_blocks`
//! (seeds 1–1 000, 4 min at `nice -n 10`; the new lines: 9-D and position % inside, the
//! single runs' tails, the errors' correlations against P's, the spread, the cross terms,
//! `DROPSEEDS`, `PSCALE`) says it does not:
//!
//! - position alone (3-D NEES against its own 1 000-run bounds): 96.19 % of the steps inside
//!   (3.8 % above, none below), block mean 2.99–3.09, x, y at 0.99–1.03 of their σ; the single
//!   runs' position NEES beyond χ²_3's 2.5 % / 97.5 % quantiles on 1.6–2.0 % / 2.2–2.9 % of the
//!   run-steps (2.5 each expected), the runs' variance of it 0.94–1.04 × χ²'s; the runs'
//!   whole-span mean position NEES above χ²_3's 97.5 % in 0.2 % of the runs (387 9.7, 817 9.8;
//!   a constant error would put 2.5 % there): the error is slow, so its χ² tail comes as a few
//!   runs high for 100–200 s, which is what the four are;
//! - the errors' correlations against P's (E[z_i z_j] / ρ_P, per window): x–ψ +0.09…+0.20 /
//!   +0.08…+0.22, y–ψ +0.16…+0.72 / +0.15…+0.70, x–s −0.22…+0.06 / −0.14…+0.06, y–s
//!   +0.20…+0.39 / +0.20…+0.36, ψ–b_ψ −0.88…−0.97 / −0.93…−0.97; s and b_ψ at 1.00–1.03 and
//!   0.97–1.01 of their σ. The ψ–position link of the four is P's own (the transit's y–ψ 0.70);
//!   x–s is 0.03–0.08 stronger in the errors than in P after 100 s, the only gap, and small;
//! - the figure without them: 82.33 → 80.09 % (`DROPSEEDS=92,339,387,63`; 2 112 steps below,
//!   675 above), without the 10 runs of the largest mean 75.36 % (`DROP=10`: 339, 416, 92,
//!   817, 172, 22, 898, 476, 765, 353); on seeds 1–200 without 92 and 63 90.94 → 89.30 %. They
//!   hold the figure up, as the kink runs did (above), against the bulk below.
//!
//! What holds the 12-D figure at 82.33 % on 1 000 runs (11 526 of 14 000 steps; the bounds
//! ±0.30 about 12): per window % inside / below / above 20–80 s 97 / 0 / 3, 80–100 s 65 / 35 /
//! 0, 100–120 s 80 / 18 / 2, 120–150 s 59 / 0 / 41, 150–180 s 92 / 4 / 4, 180–240 s 91 / 8 / 1,
//! 240–300 s 73 / 26 / 1 (means 12.02, 11.79, 11.86, 12.23, 11.99, 11.90, 11.85), so about
//! 1 600 steps below (the deceleration, the arrival, the end of the hold) and 850 above (120–150 s,
//! the second buoy's outage and the kink runs). Two things, both in the 9 states without
//! position (9-D NEES 42.99 % inside, 56.9 % below; position 96.19 %):
//!
//! - **the bias**: q, r at 0.76–0.84 / 0.73–0.84 of their σ, u 0.89–0.91 (rate block 2.24–2.68,
//!   velocity 2.62–2.93), offset in the 12-D by cross terms the errors do not have: the block
//!   pairs' (the NEES of two blocks together minus each alone, 0 in expectation) attitude–
//!   velocity +0.43…+0.61 and velocity–rate +0.12…+0.19 after 100 s (position's ≤ 0.07); by
//!   state pair from 100 s θ–w +0.477, q–r +0.119, z–θ +0.064, w–q +0.062, v–r +0.046. After
//!   100 s the 12-D mean of 11.85–12.23 is the blocks' sum 10.78–11.14 plus these;
//! - **the spread**: from 100 s the runs' variance of a step's 12-D NEES is 1.62–1.87 × χ²'s 24
//!   (1.00–1.03 before; 9-D 1.53–1.87, position 0.94–0.99), the single runs' 12-D tails 3.6–4.9
//!   % above and 3.3–3.9 % below (2.5 expected). A mean of exactly 12 with that variance would
//!   be inside on only 85–88 % of the steps at 1 000 runs; χ²'s variance with the measured mean
//!   gives 59–82 % (60 % in the deceleration). The excess is in the 9-D block, not
//!   position's (the kink crossings of the section above are its known source; not separated
//!   here).
//!
//! The bulk's under-confidence in q and r, measured: `PSCALE=10:0.62,11:0.55` (from 80 s P's
//! q and r variances × 0.79², × 0.74², the hold's ratios, with their correlations kept) takes
//! q, r to 0.96–1.07 / 0.99–1.14 and the rate block to 3.16–3.93, and the 12-D mean to
//! 12.82–13.27 in every window from 80 s: 0 % inside there, 20.74 % overall (9-D 20.58 %, 76.7
//! % above). The cross terms stay (attitude–velocity +0.43…+0.61, θ–w +0.477), velocity–rate
//! grows to +0.14…+0.23 (q–r +0.200, w–q +0.074). With P's θ–w covariance also × 0.8 from 80 s
//! (`PCORR=4:8:0.8`, a probe of the fourteenth session's errors' +0.44…+0.59 against P's
//! +0.55…+0.72, not a measured match) θ–w's cross term is +0.025 and the figure 73.66 %
//! (10 313 steps; 9-D 73.64 %): 80–100 s 0 % (q, r 1.07 / 1.14 there, the hold's factors
//! too large for the deceleration), 100–120 s 38 %, 120–150 s 20 % (12.43, 12.58, above),
//! 150–180 s 88 %, 180–240 s 94 %, 240–300 s 87 % (11.96–12.17), q–r +0.200 the largest
//! cross term left. The same from 100 s only (`PSCALE_FROM=100`; 80–100 s as shipped, 65 %):
//! 78.29 % (10 961 steps; 9-D 76.26 %, 10.4 % below, 13.3 % above), below the 82.33 % as
//! shipped, because 100–150 s go above (12.43, 12.58): even with q, r and θ–w matched the
//! arrival and the second buoy's outage would sit above, so a fix of the rates must come with
//! one of what lifts 100–150 s (the kink runs, the spread).
//! Hypothesis: the same cause makes both, the stabilisers' remainder's rank-one Q on v, w, q, r
//! at the white equivalent κ = τ (the thirteenth and fourteenth sessions' findings above): too
//! much variance on the rates (the gyro holds their error, the closed-loop κ is 0.3–2 s) and,
//! through the one shared direction, P's θ–w (and q–r, w–q) correlation larger than the
//! errors'. A white κ on the rates alone cannot fix the 12-D: it lifts every hold window above
//! its bounds unless the w row's share of the remainder is made partly independent at the same
//! time (the fifteenth session's combination, measured on an older filter at 88.7 / 83.4 %
//! best, not re-measured here), and the spread's excess (the kink runs) stays either way.
//! No second FILTER-CHANGE: the four runs need none, and no physically derived fix of the bias
//! was ready to measure by 13:15.
//!
//! # Measured, landed and reverted: the yaw row's remainder towards the gyro's closed loop by the slope's square (eighteenth session, on 7991b72)
//!
//! The hypothesis above tested on today's filter: the fifteenth session's switches (the
//! closed-loop κ blended on the rate rows, `KMODE`/`KROWS`/`KPOW`; the heave row's κ_w, `KW`;
//! the w row's cross terms × c, `PFINC`) re-written on 7991b72 (prototype branch
//! `fin-combo2-proto`, e303a27; `PGEPS` 0bf8ae5), no shaping state. `RUNS=200
//! EDGES=20,80,100,120,150,180,240,300 nice -n 10 cargo test --release -p auvnav-model --test
//! hold_attitude -- --ignored --nocapture hold_nees_blocks` (`FROM=201`; `FROM=401 RUNS=600`;
//! `RUNS=1000`), 12-D NEES steps inside of 14 000 (%):
//!
//! | | 1–200 | 201–400 | pooled 1–400 | 401–1 000 | 1 000 runs |
//! |---|---|---|---|---|---|
//! | as shipped | 12 732 (90.94) | 12 049 (86.06) | 88.50 | 12 650 (90.36) | 11 526 (82.33) |
//! | as shipped, g × (1 ± 10⁻¹²), × (1 + 10⁻⁶), × (1 + 10⁻⁴) (`PGEPS`) | 12 732 (90.94) | 12 049 (86.06) | | | |
//! | r: κ_cl by \|s\| at σ_e (`KMODE=2 KPOW=1 KROWS=2`) | 12 584 (89.89) | 12 555 (89.68) | 89.79 | 9 488 (67.77) | |
//! | **r: κ_cl by s² at σ_e (`KMODE=2 KPOW=2 KROWS=2`; landed, reverted)** | **12 706 (90.76)** | **12 430 (88.79)** | **89.77** | **12 777 (91.26)** | **11 650 (83.21)** |
//! | r: κ_cl by s² at σ_u (`KMODE=1 KPOW=2 KROWS=2`) | 12 738 (90.99) | 12 336 (88.11) | 89.55 | 8 575 (61.25) | |
//! | q and r: κ_cl by \|s\| at σ_e (`KROWS=3`) | 12 823 (91.59) | 11 377 (81.26) | 86.43 | | |
//! | r by \|s\| at σ_e + the w row's cross terms × 0.8 (`PFINC=0.8`) | 4 680 (33.43) | | | | |
//! | the heave row's κ_w = 1/(1/τ + c_w/2) (`KW=1`) | 12 158 (86.84) | | | | |
//! | s² at σ_e on r only where F gives yaw no stiffness (`fin-yawloop-proto` 2bf0413) | 12 753 (91.09) | 12 154 (86.81) | 88.95 | 12 469 (89.06) | 11 532 (82.37) |
//!
//! κ_cl = 1/(1/τ + β/2), β = λ + P_rr/R_r (the gyro's scalar Kalman–Bucy loop, as in the
//! fourteenth session's section), blended as κ = w·κ_cl + (1 − w)·κ_row, κ_row the row's
//! κ as shipped (τ on yaw, or the restored value where F gives yaw a stiffness −∂ṙ/∂ψ > 0, the
//! current's weathervaning: the last row leaves those steps out and loses 2–3 points on
//! seeds 201–1 000, so they matter). Per window, 12-D NEES (% inside), 20–80 / 80–100 / 100–120
//! / 120–150 / 150–180 / 180–240 / 240–300 s:
//! - seeds 1–200 as shipped 12.02 (96) / 11.64 (78) / 11.81 (90) / 12.18 (96) / 12.02 (99) /
//!   11.92 (96) / 11.63 (80); s² at σ_e 12.03 (95) / 11.62 (78) / 11.77 (87) / 12.13 (96) /
//!   11.99 (99) / 11.92 (95) / 11.62 (80);
//! - seeds 201–400 as shipped 12.15 (97) / 11.60 (87) / 11.93 (79) / 12.15 (83) / 11.70 (87) /
//!   11.76 (87) / 11.62 (77); s² at σ_e 12.17 (97) / 11.63 (91) / 11.87 (93) / 12.07 (94) /
//!   11.69 (87) / 11.76 (88) / 11.62 (78);
//! - seeds 401–1 000 as shipped 11.98 (99) / 11.90 (93) / 11.86 (93) / 12.28 (67) / 12.07 (93) /
//!   11.93 (94) / 12.00 (87); s² at σ_e 11.98 (99) / 11.89 (92) / 11.84 (91) / 12.22 (79) /
//!   12.06 (94) / 11.96 (94) / 12.00 (86);
//! - 1 000 runs as shipped (section above) 97 / 65 / 80 / 59 / 92 / 91 / 73 %; s² at σ_e 96 /
//!   60 / 78 / 71 / 93 / 92 / 72 % (12.03, 11.78, 11.83, 12.17, 11.97, 11.91, 11.85).
//!
//! What it answers:
//! - **The hypothesis is not confirmed in this form.** The rates' bias does not move: q, r at
//!   0.74–0.85 / 0.73–0.86 of their σ after 80 s with the blend (four seed sets), 0.76–0.85 /
//!   0.73–0.85 as shipped (1–200, 401–1 000); θ–w +0.460 at 1 000 runs (+0.477 as shipped), +0.464 on 201–400 (+0.484).
//!   The blend acts where the slope holds u_r's sign, where Var e is small, so it cannot
//!   change r where the remainder sets P_rr (the kink). With the w row's cross terms × 0.8 the
//!   θ–w tie goes (+0.138) and the 12-D NEES goes below everywhere (33 %): the two do not go
//!   together under a white remainder.
//! - What the blend does change is the tail above: the arrival and the second buoy's outage,
//!   100–150 s (seeds 201–400 79 / 83 → 93 / 94 %; 401–1 000 120–150 s 67 → 79 %, 33 → 21 %
//!   above; 1 000 runs 59 → 71 %), at a cost in the deceleration (1 000 runs 80–100 s 65 → 60 %).
//! - The weight is a choice, not a derivation: s² (the share of u_r's variance |u_r| passes
//!   linearly) at σ_e (the σ Var e is taken at) against \|s\| or σ_u, chosen on 1–400 pooled
//!   (\|s\| 89.79 %, s² 89.77 %, but \|s\| fails seeds 1–200's 90 %). The held-out check
//!   is the warning: \|s\| at σ_e and s² at σ_u, larger weights, let three runs of 401–1 000
//!   run away in the hold (seeds 957, 662, 635: 180–240 s 12-D NEES 633 / 146 / 107, u at
//!   14.3 / 8.7 / 6.1 of its σ, the velocity block 222 / 84 / 52; as shipped 16.8 / 24.5 /
//!   19.0), the thirteenth session's mechanism (the rate's κ at the closed loop lets the yaw
//!   moment inform u_r). At s² at σ_e the same seeds give 17.4 / 23.5 / 23.2: inside, but the
//!   margin to that failure is one step of the weight. Not derived either: what the blend's
//!   weight should be at all (the closed loop κ_cl itself is).
//! - The figures are deterministic, not a reshuffled sample: g × (1 ± 10⁻¹²) up to × (1 + 10⁻⁴)
//!   gives the shipped step counts exactly, so a difference between rows is the rule's.
//!
//! Landed (main 45980b7..1cc7b7f: `nav::tight::filter_fin_remainder`'s yaw row, in the filter
//! and the filter-model bound, `yaw_rate_gain`; no new state or serialized field): it met the
//! decision rule (seeds 1–200 ≥ 90 %, 201–400 above 86.06 %, 401–1 000 not below as shipped,
//! 1 000 runs above 82.33 %; the other rows below), by margins of 0.2–2.7 points on the NEES.
//! **Reverted** the same hour on a fresh set, seeds 1 001–2 000 (`FROM=1001 RUNS=1000`, chosen
//! on nothing): as shipped 11 060 of 14 000 (79.00 %), the change 10 626 (75.90 %). Per window
//! as shipped → the change: 20–80 s 84 → 83 %, 80–100 s 84 → 81 %, 100–120 s 90 → 99 %,
//! 120–150 s 70 → 27 % (30 → 73 % above; the runs' variance of the 12-D NEES 2.48 → 5.66 ×
//! χ²'s, a tail of a few runs), 150–180 s 85 → 85 %, 180–240 s 66 → 69 %, 240–300 s 83 → 86 %;
//! 9-D 49.45 → 50.51 %; θ–w +0.472 → +0.457. So the margin to the surge runaway that the
//! larger weights showed on 401–1 000 is not there on every seed set. Which runs (`PERRUN=3`
//! on that set, then `FROM=k RUNS=1`): seed 1111, 100–120 / 120–150 / 150–180 s 12-D NEES 16.2 /
//! 8.8 / 20.5 as shipped → 78.3 / 257.7 / 46.3 with the change, u at 1.58 / 1.22 → 5.11 / 7.57
//! of its σ (the velocity block 75.5 at 120–150 s): alone +0.25 on the 1 000-run mean of
//! 120–150 s; the next, seed 1318 (120–150 s 89.6 → 74.0), is worse as shipped. The other rows,
//! on the change:
//! `RUNS=200 … field_divergence -- --ignored --nocapture field_monte_carlo` 12-D NEES 91 %
//! (11.877, 8 % below, 1 % above; consistent), position NEES 98 % after 20 s (3.069; 99 % whole
//! run), NIS 92–95 %, RMSE/PCRLB 1.012 / 1.027 / 1.021, 0 divergent, largest horizontal error
//! 0.934 m; survey (`nice -n 10 cargo run --release -p xtask -- demo --scenario survey --runs
//! 20 --no-fmu`) 0.99 / 1.01 / 1.01 × PCRLB, NEES 96 / 92 % (11.609; 11.600 before), NIS 94 %,
//! 0 / 20; paper-disturbed (`--scenario paper-disturbed`) 1.03 / 1.00 / 1.02 × PCRLB (x 1.04
//! before), NEES 95 / 86 %, NIS 95 %, 0 / 20. Cost (callgrind, 620e3da's build against the
//! change's, one run each): `cycle_ab cycle field 20` 90.799 → 91.010 M instructions (+0.23 %),
//! `cycle tight 20` 50.801 → 50.906 M (+0.21 %): the yaw row's erf and divisions a prediction.
//!
//! Two derivations for the next attempt, worked out and not measured:
//! - **two responses of different time to one coloured force.** Two first-order errors x_i of
//!   decay β_i driven by one Gauss–Markov force a_i·e (variance V, time T = τ/2, λ = 1/T) have
//!   the stationary covariance a_i a_j V·(1/(β_i + λ) + 1/(β_j + λ))/(β_i + β_j); a white Q
//!   gives Q_ij/(β_i + β_j), so the white noise that matches it is Q_ij = a_i a_j V·(κ_i +
//!   κ_j)/2, κ_i = 1/(1/τ + β_i/2) (the diagonal is this file's κ): the *arithmetic* mean of
//!   the rows' κ, where the rank-one g·gᵀ at per-row κ takes the geometric mean √(κ_i κ_j),
//!   which is smaller. So in this picture the coloured force ties two rows' errors more than
//!   the filter's rank-one Q does, not less (the errors' correlation is the white one's times
//!   (A + B)/(2√(AB)) ≥ 1, A = β_i + λ, B = β_j + λ), and the matched Q is not positive
//!   semi-definite when κ_i ≠ κ_j (no white noise can give it): it gives no support to the w
//!   row's cross terms taken down (`PFINC`), and the θ–w excess must come from elsewhere than
//!   the rank-one Q's direction (the measurements' shaping of the errors, not in the picture).
//! - **the remainder's colour away from the kink.** |u_r| at u_r = μ + σξ has the Hermite
//!   coefficients c_n = E[|u_r| He_n(ξ)]/n! = 2σφ(m)He_{n−2}(−m)/n!, m = μ/σ (Gaussian
//!   integration by parts: the n-th derivative of |μ + σξ| is 2σ·δ^{(n−2)}(ξ + m)), so the n-th
//!   term of e has variance Var_n = 4σ²φ(m)²He_{n−2}(m)²/n! (at m = 0, n = 2: σ²/π, 88 % of Var
//!   e = σ²(1 − 2/π), the figure the remainder's docs give) and, u_r's error decorrelating over
//!   τ, correlation time τ/n: white equivalent Σ_n Var_n·2τ/n, so κ/τ = Σ_n (2/n)·Var_n / Var
//!   e, 0.93 at the kink, 0.86 at m = 1, 0.67 at m = 2 (numerically, n ≤ 39: Σ Var_n is Var e
//!   to 0.2–0.5 %; the higher terms take over away from the kink). The filter takes τ (the
//!   n = 2 term's) at every m; the correction is mild and acts on every row.

mod support;

use auvnav_model::metrics::table::error;
use auvnav_model::mission::{Mission, MissionOptions, CONVERGED_AFTER};
use auvnav_model::nav::tight::{ATT_BIAS, CURRENT, GYRO_BIAS, VERTICAL_CURRENT};
use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;
use auvnav_model::sim::truth_params;
use support::env_or;

type Edit = fn(&mut Scenario);

/// The truth's parts, one off at a time (the filter tuned for the edited scenario).
fn variants() -> Vec<(&'static str, Vec<Edit>)> {
    let exact: Edit = |s| {
        s.vehicle = truth_params(&s.vehicle, &s.disturbance.mismatch);
        s.disturbance.mismatch = Default::default();
    };
    let no_vertical: Edit = |s| s.disturbance.gust.sigma_vertical = 0.0;
    let no_horizontal: Edit = |s| s.disturbance.gust.sigma_horizontal = 0.0;
    let no_thrust: Edit = |s| s.disturbance.thrust = Default::default();
    let no_thrust_floor: Edit = |s| s.disturbance.thrust.sigma_newton = 0.0;
    let no_mismatch: Edit = |s| s.disturbance.mismatch = Default::default();
    let no_att_bias: Edit = |s| s.sensors.attitude.bias_sigma = 0.0;
    let no_gyro_bias: Edit = |s| s.sensors.angular_rate.bias_sigma = 0.0;
    let no_fins: Edit = |s| s.vehicle.fin_lift_coefficient = 0.0;
    vec![
        ("as shipped", vec![]),
        ("vertical gust off", vec![no_vertical]),
        ("horizontal gust off", vec![no_horizontal]),
        ("thrust noise off", vec![no_thrust]),
        ("thrust noise's newton part off", vec![no_thrust_floor]),
        ("mismatch off", vec![no_mismatch]),
        ("exact model", vec![exact]),
        (
            "no disturbance",
            vec![no_vertical, no_horizontal, no_thrust, no_mismatch],
        ),
        ("AHRS bias off", vec![no_att_bias]),
        ("gyro bias off", vec![no_gyro_bias]),
        ("stabiliser lift off (truth and model)", vec![no_fins]),
        ("exact model, stabiliser lift off", vec![exact, no_fins]),
    ]
}

/// Prints, per variant and window (20–80 s transit, from 80 s the hold), RMS error ÷
/// RMS σ of θ, ψ, q, the AHRS bias on θ and ψ and the gyro bias on q, the RMS θ and ψ error
/// (mrad) and the mean 12-D NEES.
#[test]
#[ignore = "diagnostic: prints the hold's attitude consistency by truth part"]
fn hold_attitude_by_truth_part() {
    let runs: u64 = env_or("RUNS", 20);
    let base = match env_or("SCENARIO", String::from("field")).as_str() {
        "paper-disturbed" => Scenario::paper_disturbed(),
        "survey" => Scenario::survey(),
        _ => Scenario::field(),
    };
    let only = std::env::var("ONLY").unwrap_or_default();
    let edges = [CONVERGED_AFTER, 80.0, 1e9];
    let w = edges.len() - 1;
    // the columns: θ ψ q, AHRS bias θ ψ, gyro bias q (state index; the bias's truth below)
    let cols = [
        4usize,
        5,
        10,
        ATT_BIAS + 1,
        ATT_BIAS + 2,
        GYRO_BIAS + 1,
        CURRENT,
        CURRENT + 1,
        VERTICAL_CURRENT,
    ];
    let names = ["θ", "ψ", "q", "bθ", "bψ", "bq", "cN", "cE", "cD"];
    let nc = cols.len();
    for (label, edits) in variants() {
        if !only.is_empty() && !only.split(',').any(|o| label.contains(o)) {
            continue;
        }
        let mut s = base.clone();
        for e in &edits {
            e(&mut s);
        }
        let mut cfg = NavConfig::both_modes(&s)[0].clone();
        support::current_knobs(&mut cfg);
        let (mut e2, mut p2) = (vec![[0.0f64; 9]; w], vec![[0.0f64; 9]; w]);
        let (mut nees, mut n) = (vec![0.0; w], vec![0usize; w]);
        for seed in env_or("FROM", 1u64)..=runs {
            let opt = MissionOptions::estimates_only();
            let mut m = Mission::new(&s, seed, &cfg, opt);
            let mut k = (m.time() / opt.step).round() as u64;
            while !m.finished() {
                k += 1;
                m.step_to(k as f64 * opt.step);
                let t = m.time();
                if t < CONVERGED_AFTER {
                    continue;
                }
                let part = (0..w).find(|&k| t < edges[k + 1]).unwrap_or(w - 1);
                let est = m.estimate().clone();
                let e = error(&m.truth().vehicle, &est.state);
                let [_, att, gyro] = m.simulation_mut().sensors().inertial_biases();
                let Some(f) = m.navigator().augmented() else {
                    continue;
                };
                let p = f.covariance();
                let errs = [
                    e[4],
                    e[5],
                    e[10],
                    f.x[ATT_BIAS + 1] - att[1],
                    f.x[ATT_BIAS + 2] - att[2],
                    f.x[GYRO_BIAS + 1] - gyro[1],
                    f.x[CURRENT] - m.truth().current_at_vehicle.x,
                    f.x[CURRENT + 1] - m.truth().current_at_vehicle.y,
                    f.x[VERTICAL_CURRENT] - m.truth().current_at_vehicle.z,
                ];
                if std::env::var("TRACE").is_ok() && ((t * 50.0).round() as u64).is_multiple_of(250)
                {
                    println!(
                        "seed {seed} t {t:6.1} u {:.3} cN err {:+.4} σ {:.4} ĉN {:+.4} true {:+.4} | θ err {:+.5} σ {:.5}",
                        m.truth().vehicle[6],
                        errs[6],
                        p[(CURRENT, CURRENT)].sqrt(),
                        f.x[CURRENT],
                        m.truth().current_at_vehicle.x,
                        errs[0],
                        est.covariance[(4, 4)].sqrt()
                    );
                }
                for (c, &i) in cols.iter().enumerate() {
                    e2[part][c] += errs[c] * errs[c];
                    p2[part][c] += if i < 12 {
                        est.covariance[(i, i)]
                    } else {
                        p[(i, i)]
                    };
                }
                if let Some(inv) = est.covariance.try_inverse() {
                    let ev = nalgebra::SVector::<f64, 12>::from_fn(|i, _| e[i]);
                    nees[part] += (ev.transpose() * inv * ev)[0];
                    n[part] += 1;
                }
            }
        }
        for part in 0..w {
            if n[part] == 0 {
                continue;
            }
            let r: Vec<String> = (0..nc)
                .map(|c| {
                    format!(
                        "{} {:.2}",
                        names[c],
                        (e2[part][c] / p2[part][c].max(1e-300)).sqrt()
                    )
                })
                .collect();
            let rms = |c: usize| 1e3 * (e2[part][c] / n[part] as f64).sqrt();
            let sd = |c: usize| 1e3 * (p2[part][c] / n[part] as f64).sqrt();
            println!(
                "{label:32} {:>4}-{:<4} s: NEES {:5.2}  {}  | RMS θ {:.2} ψ {:.2} mrad, cN {:.1} mm/s (σ {:.1})",
                edges[part],
                edges[part + 1].min(9999.0),
                nees[part] / n[part] as f64,
                r.join(" "),
                rms(0),
                rms(1),
                rms(6),
                sd(6),
            );
        }
    }
}

/// Prints, over a window (`FROM`..`TO` s, default the hold 80–150 s; field.toml, knobs as
/// [`knobs`]), what the default mode's one-step prediction leaves to its process noise
/// along its own estimate, and what that does to the states the remainders read:
///
/// - per axis of ν, the residual: the truth's step minus the filter's Heun step from x̂
///   (its own statistical linearisation, factors and current, as `TightFilter::predict_body`)
///   minus the filter's linear propagation of the true error (Heun's Φ·e on the navigation
///   states, the current, c_D and the factors), i.e. what Q must hold, as a white-equivalent
///   PSD by block of n steps (variance of the block sums per second: flat is white, rising is
///   coloured) with its mean drift, beside the filter's own white PSD on that axis (`q_nu`,
///   which carries the drag's remainder, and the stabilisers' remainder g²); "split" is the
///   residual along the truth with the truth's exact model (the integrator, the thrust noise
///   and the within-step gust: what is not linearisation);
/// - the residual's parts: eq. (6)'s continuous-time linearisation remainder per term
///   (stabilisers, axial and cross-flow drag, the rest), and the stabilisers' split into e·ĉ
///   (what `filter_fin_remainder` models) and (|u_r| − E|u_r|)·δc;
/// - the θ the q residual (and each part) drives open-loop through the pitch oscillator
///   θ̈ + cθ̇ + Kθ = a (c, K from F), against the filter's white PSD on q, S/(2cK);
/// - the relative velocity's error against the filter's σ (u_r split into u and the water
///   part), its autocorrelation and correlation time against `drag_remainder_psd`'s decay
///   time 1/β, and the |u_r| remainder's mean square against its Var e;
/// - θ's error and its correlation with the errors of u, w, q, the current, c_D, the AHRS θ
///   bias and the factors, actual against the filter's P.
///
/// `RUNS=20 cargo test --release -p auvnav-model --test hold_attitude -- --ignored
/// --nocapture hold_model_residual`; its findings are in the module docs.
#[test]
#[ignore = "diagnostic: prints the hold's one-step model residual against Q"]
fn hold_model_residual() {
    use auvnav_model::nav::mismatch::{heun_increment, FACTORS};
    use auvnav_model::nav::process::Process;
    use auvnav_model::nav::tight::{
        current, filter_fin_remainder, fin_remainder_spread, mismatch_columns,
        relative_surge_sigma, relative_velocity_sigma, MISMATCH,
    };
    use auvnav_model::vehicle::Vehicle;
    let runs: u64 = env_or("RUNS", 20);
    let (t_from, t_to): (f64, f64) = (env_or("FROM", 80.0), env_or("TO", 150.0));
    let s = Scenario::field();
    let mut cfg = NavConfig::both_modes(&s)[0].clone();
    support::current_knobs(&mut cfg);
    let truth_vehicle = Vehicle::new(truth_params(&s.vehicle, &s.disturbance.mismatch));
    let dk_true = nalgebra::SVector::<f64, FACTORS>::from(s.disturbance.mismatch.deviations());
    let opt = MissionOptions::estimates_only();
    let h = opt.step;
    // per step: the residual along the estimate, along the truth, and the filter's PSDs
    let (mut along_est, mut along_truth) = (Vec::new(), Vec::new());
    // the residual's parts: eq. (6)'s continuous-time linearisation remainder at the step's
    // start (times h) of the model's stabilisers, axial drag, cross-flow drag and the rest
    // (Coriolis and added mass, restoring, ν̇_c), each with model parameters: what the term
    // at the truth leaves after the filter's (statistically linearised) value at x̂ and its
    // slope times the true error
    let part_names = [
        "fin",
        "axial drag",
        "cross-flow drag",
        "rest",
        "fin e·ĉ",
        "fin (|u|−E|u|)·δc",
    ];
    let mut parts: Vec<Vec<Vec<[f64; 6]>>> = vec![Vec::new(); 6];
    // Σ (e·ĉ)² and Σ Var e·ĉ² on the pitch row (the truth's e against the filter's variance)
    let mut fin_var = [0.0f64; 8];
    let mut ur_stats = [0.0f64; 6];
    // the relative velocity's error per step and the filter's decay rate β of it (as
    // drag_remainder_psd computes it), per axis
    let mut rel_err: Vec<Vec<[f64; 6]>> = Vec::new();
    let mut beta_sum = [0.0f64; 3];
    let mut sig_ends = [[0.0f64; 3]; 2];
    // u_r's error split: ν part e_u and water part e_w = (Rᵀc)_x's error; Σ e_u², Σ e_w²,
    // Σ e_u e_w against the filter's Σ P_uu, Σ a_wᵀP a_w, Σ the cross term
    let mut split = [0.0f64; 6];
    // Σ drag_remainder_psd per axis of u, v, w
    let mut drag_sum = [0.0f64; 3];
    // θ's error against other errors: Σ e_θ e_k, Σ e_k², and the filter's Σ P_θk, Σ P_kk
    // (k: u, w, q, the north and east current, c_D, the AHRS θ bias, the four factors)
    let corr_names = [
        "u", "w", "q", "cN", "cE", "cD", "bθ", "kT", "kD", "kA", "km",
    ];
    let mut corr = [[0.0f64; 4]; 11];
    let mut th = [0.0f64; 3];
    let mut q_sum = [[0.0f64; 2]; 6];
    // Σ θ² driven by the q residual, Σ S/(2cK) (total, q_nu alone), count, Σ c, Σ K
    let mut theta_acc = [0.0f64; 6];
    // the terms of the residual's variance the filter's P carries per step: Φ·e's part
    for seed in 1..=runs {
        let mut m = Mission::new(&s, seed, &cfg, opt);
        let mut process = Process::new(
            Vehicle::new(s.vehicle.clone()),
            cfg.process,
            cfg.jacobian_period,
        )
        .with_command_noise(&cfg.command_noise);
        let mut exact = Process::new(truth_vehicle.clone(), cfg.process, cfg.jacobian_period);
        let mut k = (m.time() / h).round() as u64;
        let mut run_est = Vec::new();
        let mut run_parts: Vec<Vec<[f64; 6]>> = vec![Vec::new(); 6];
        let mut run_rel = Vec::new();
        let mut run_truth = Vec::new();
        let mut theta_res = (0.0f64, 0.0f64);
        while !m.finished() {
            let t0 = m.time();
            let inside = t0 >= t_from && t0 + h <= t_to;
            let prior = if inside {
                let f = m.navigator().augmented().expect("default mode");
                Some((f.x, f.covariance(), m.truth().clone()))
            } else {
                None
            };
            k += 1;
            m.step_to(k as f64 * h);
            let Some((x, p, truth)) = prior else {
                continue;
            };
            let next_truth = m.truth().vehicle;
            let nav: auvnav_model::state::State12 = x.fixed_rows::<12>(0).into_owned();
            let c = current(&x);
            // the filter's step (nav::tight::TightFilter::predict_body's mean)
            process.set_fin_speed_sigma(relative_surge_sigma(&x, &p));
            process.set_drag_sigma(relative_velocity_sigma(&x, &p));
            let tau = process.command(&truth.codes);
            let f = process.jacobian(&nav, &tau, &c, h, true);
            let mut next = process.propagate(&nav, &tau, &c, h);
            let fin = filter_fin_remainder(&x, &p, process.vehicle(), &f, &cfg, 1.0);
            let dk = x.fixed_rows::<FACTORS>(MISMATCH).into_owned();
            let mut jall = nalgebra::SMatrix::<f64, 6, FACTORS>::zeros();
            if let Some(j) = mismatch_columns(&process, &cfg, &f, &nav, &next, &tau, &c, h) {
                let (rate, j) = process.mismatch_all_orders(&j, &dk);
                process.set_mismatch_estimate(&dk);
                next += heun_increment(&f, &rate, h);
                jall = j;
            }
            let q_nu = process.body_noise(&cfg, &f, &nav, &next, &c, h);
            {
                let step = auvnav_model::nav::process_noise::Step {
                    f: &f,
                    x: &nav,
                    next: &next,
                    current: &c,
                    dt: h,
                };
                let d = auvnav_model::nav::process_noise::drag_remainder_psd(
                    process.vehicle(),
                    &step,
                    &cfg,
                    &process.noise().thrust_psd(),
                );
                for j in 0..3 {
                    drag_sum[j] += d[j];
                }
            }
            let g = process.current_jacobian();
            let g_d = process.vertical_current_jacobian();
            // the true error and its linear propagation (Heun's Φ = I + F h + F² h²/2)
            let mut e = truth.vehicle - nav;
            for a in 3..6 {
                e[a] = auvnav_model::angle::wrap_pi(e[a]);
            }
            let ec = truth.current_at_vehicle - c;
            let ek = dk_true - dk;
            {
                use auvnav_model::nav::tight::{ATT_BIAS, CURRENT, VERTICAL_CURRENT};
                let [_, att, _] = m.simulation_mut().sensors().inertial_biases();
                let idx = [
                    6,
                    8,
                    10,
                    CURRENT,
                    CURRENT + 1,
                    VERTICAL_CURRENT,
                    ATT_BIAS + 1,
                    MISMATCH,
                    MISMATCH + 1,
                    MISMATCH + 2,
                    MISMATCH + 3,
                ];
                // errors as truth − estimate
                let ek_all = [
                    e[6],
                    e[8],
                    e[10],
                    ec.x,
                    ec.y,
                    ec.z,
                    att[1] - x[ATT_BIAS + 1],
                    ek[0],
                    ek[1],
                    ek[2],
                    ek[3],
                ];
                for (k, (&i, &ei)) in idx.iter().zip(&ek_all).enumerate() {
                    corr[k][0] += e[4] * ei;
                    corr[k][1] += ei * ei;
                    corr[k][2] += p[(4, i)];
                    corr[k][3] += p[(i, i)];
                }
                th[0] += e[4];
                th[1] += e[4] * e[4];
                th[2] += p[(4, 4)];
            }
            let fe = f * e;
            let phi_e = e + fe * h + f * fe * (0.5 * h * h);
            let gc = g * nalgebra::Vector2::new(ec.x, ec.y);
            let cur_e = gc * h + f * gc * (0.5 * h * h);
            let lin: [f64; 6] = std::array::from_fn(|i| {
                phi_e[6 + i] + cur_e[6 + i] + g_d[i] * ec.z * h + (jall * ek)[i] * h
            });
            run_est.push(std::array::from_fn::<f64, 6, _>(|i| {
                next_truth[6 + i] - (next[6 + i] + lin[i])
            }));
            {
                let model = process.vehicle();
                let remainder = |edit: &dyn Fn(&mut Vehicle)| -> [f64; 6] {
                    let mut vf = model.clone();
                    edit(&mut vf);
                    let mut vt = vf.clone();
                    vt.damping.fin_speed_sigma = 0.0;
                    vt.damping.drag_sigma = [0.0; 3];
                    let at_truth = vt.derivative(&truth.vehicle, &tau, &truth.current_at_vehicle);
                    let at_est = vf.derivative(&nav, &tau, &c);
                    let (jx, jc) = vf.dynamics_jacobian(&nav, &c);
                    let lin = jx * e + jc * ec;
                    std::array::from_fn(|i| (at_truth[6 + i] - at_est[6 + i] - lin[i]) * h)
                };
                let full = remainder(&|_| {});
                let no_fin = remainder(&|v| v.damping.fin_lift = 0.0);
                let no_axial = remainder(&|v| v.damping.k_axial = 0.0);
                let no_lateral = remainder(&|v| v.damping.k_lateral = 0.0);
                let fin_p: [f64; 6] = std::array::from_fn(|i| full[i] - no_fin[i]);
                let ax: [f64; 6] = std::array::from_fn(|i| full[i] - no_axial[i]);
                let lat: [f64; 6] = std::array::from_fn(|i| full[i] - no_lateral[i]);
                let rest: [f64; 6] = std::array::from_fn(|i| full[i] - fin_p[i] - ax[i] - lat[i]);
                // the stabilisers' remainder split: k_f|u_r|·c = k_f(E|u| + s δu + e)(ĉ + δc)
                // leaves e·ĉ (what filter_fin_remainder models) and (|u_r| − E|u_r|)·δc
                let d = &model.damping;
                let rot = |x: &auvnav_model::state::State12, c: &nalgebra::Vector3<f64>| {
                    let t = auvnav_model::vehicle::kinematics::EulerTrig::new(x[3], x[4], x[5]);
                    auvnav_model::vehicle::kinematics::rotation(&t).transpose() * c
                };
                let (vc_t, vc_e) = (
                    rot(&truth.vehicle, &truth.current_at_vehicle),
                    rot(&nav, &c),
                );
                let xv = &truth.vehicle;
                let (u_t, u_e) = (xv[6] - vc_t.x, nav[6] - vc_e.x);
                let cross = |x: &auvnav_model::state::State12, vc: &nalgebra::Vector3<f64>| {
                    (x[7] - vc.y + x[11] * d.fin_x, x[8] - vc.z - x[10] * d.fin_x)
                };
                let (cy_t, cz_t) = cross(xv, &vc_t);
                let (cy_e, cz_e) = cross(&nav, &vc_e);
                let sigma_u = d.fin_speed_sigma;
                let (mean, slope) = auvnav_model::vehicle::damping::expected_abs(u_e, sigma_u);
                let e_abs = u_t.abs() - mean - slope * (u_t - u_e);
                let force = |cy: f64, cz: f64, k: f64| {
                    let f = nalgebra::Vector6::new(0.0, cy, cz, 0.0, -d.fin_x * cz, d.fin_x * cy)
                        * (d.fin_lift * k);
                    let a = model.mass_inverse * f;
                    std::array::from_fn::<f64, 6, _>(|i| -a[i] * h)
                };
                let e_c = force(cy_e, cz_e, e_abs);
                let prod = force(cy_t - cy_e, cz_t - cz_e, u_t.abs() - mean);
                // the filter's Var e: over e's correlation time (fin_remainder_spread)
                let spread = {
                    let t =
                        auvnav_model::vehicle::kinematics::EulerTrig::new(nav[3], nav[4], nav[5]);
                    fin_remainder_spread(&cfg, &auvnav_model::vehicle::kinematics::rotation(&t))
                };
                let (_, var_e) = auvnav_model::vehicle::damping::abs_residual_variances(
                    u_e,
                    (sigma_u * sigma_u + spread).sqrt(),
                );
                fin_var[0] += (e_abs * cz_e).powi(2);
                fin_var[1] += var_e * cz_e * cz_e;
                run_rel.push([
                    u_t - u_e,
                    (xv[7] - vc_t.y) - (nav[7] - vc_e.y),
                    (xv[8] - vc_t.z) - (nav[8] - vc_e.z),
                    0.0,
                    0.0,
                    0.0,
                ]);
                {
                    let sig = relative_velocity_sigma(&x, &p);
                    if run_rel.len() == 1 {
                        for j in 0..3 {
                            sig_ends[0][j] += sig[j] * sig[j];
                        }
                    }
                    if t0 + 2.0 * h > t_to {
                        for j in 0..3 {
                            sig_ends[1][j] += sig[j] * sig[j];
                        }
                    }
                    let gm = |sigma: f64, tau: f64| (2.0 * sigma * sigma / tau, 1.0 / tau);
                    let (q_h, b_h) = gm(cfg.current_sigma, cfg.current_tau);
                    let (q_v, b_v) = gm(cfg.vertical_current_sigma, cfg.vertical_current_tau);
                    for j in 0..3 {
                        let r = |i: usize| f[(i, 6 + j)];
                        let (h2, v2) = (r(0) * r(0) + r(1) * r(1), r(2) * r(2));
                        let lambda = (-f[(6 + j, 6 + j)]).max(0.0);
                        let qq = q_nu[j] + h2 * q_h + v2 * q_v;
                        let open = (q_nu[j] * lambda + h2 * q_h * b_h + v2 * q_v * b_v) / qq;
                        beta_sum[j] += (qq / (sig[j] * sig[j]) - open).max(open);
                    }
                }
                {
                    let (eu, ew) = (xv[6] - nav[6], vc_t.x - vc_e.x);
                    let t =
                        auvnav_model::vehicle::kinematics::EulerTrig::new(nav[3], nav[4], nav[5]);
                    let r = auvnav_model::vehicle::kinematics::rotation(&t);
                    use auvnav_model::nav::tight::{CURRENT, VERTICAL_CURRENT};
                    let idx = [CURRENT, CURRENT + 1, VERTICAL_CURRENT];
                    let a = [r[(0, 0)], r[(1, 0)], r[(2, 0)]];
                    let (mut pww, mut puw) = (0.0, 0.0);
                    for j in 0..3 {
                        puw += a[j] * p[(6, idx[j])];
                        for k in 0..3 {
                            pww += a[j] * a[k] * p[(idx[j], idx[k])];
                        }
                    }
                    split[0] += eu * eu;
                    split[1] += ew * ew;
                    split[2] += eu * ew;
                    split[3] += p[(6, 6)];
                    split[4] += pww;
                    split[5] += puw;
                }
                fin_var[2] += (u_t - u_e).powi(2);
                fin_var[3] += sigma_u * sigma_u;
                fin_var[4] += e_abs * e_abs;
                fin_var[5] += var_e;
                fin_var[6] += e_abs;
                fin_var[7] += u_e.abs() / sigma_u;
                ur_stats[0] += u_e.abs();
                ur_stats[1] += u_t.abs();
                ur_stats[2] += u_e;
                ur_stats[3] += u_t;
                ur_stats[4] += sigma_u;
                ur_stats[5] += xv[6].abs();
                for (run, v) in run_parts.iter_mut().zip([fin_p, ax, lat, rest, e_c, prod]) {
                    run.push(v);
                }
            }
            // along the truth: the exact model with the truth's parameters and current
            let tau_t = exact.command(&truth.codes);
            let next_t = exact.propagate(&truth.vehicle, &tau_t, &truth.current_at_vehicle, h);
            run_truth.push(std::array::from_fn::<f64, 6, _>(|i| {
                next_truth[6 + i] - next_t[6 + i]
            }));
            for i in 0..6 {
                q_sum[i][0] += q_nu[i];
                q_sum[i][1] += fin.map_or(0.0, |g| g[i] * g[i]);
            }
            // pitch as a damped oscillator θ̈ + cθ̇ + Kθ = a (c, K from F's pitch row):
            // the θ the residual on q drives open-loop, against the filter's own S/(2cK)
            let (cq, kq) = (-f[(10, 10)], -f[(10, 4)]);
            let wq = run_est.last().map_or(0.0, |r| r[4]);
            theta_res.1 += (-kq * theta_res.0 - cq * theta_res.1) * h + wq;
            theta_res.0 += theta_res.1 * h;
            if t0 >= t_from + 10.0 {
                theta_acc[0] += theta_res.0 * theta_res.0;
                let s_f = q_nu[4] + fin.map_or(0.0, |g| g[4] * g[4]);
                theta_acc[1] += s_f / (2.0 * cq * kq);
                theta_acc[2] += q_nu[4] / (2.0 * cq * kq);
                theta_acc[3] += 1.0;
                theta_acc[4] += cq;
                theta_acc[5] += kq;
            }
        }
        along_est.push(run_est);
        rel_err.push(run_rel);
        for (all, run) in parts.iter_mut().zip(run_parts) {
            all.push(run);
        }
        along_truth.push(run_truth);
    }
    let n: usize = along_est.iter().map(Vec::len).sum();
    // white-equivalent PSD by block of `block` steps within each run (variance of the
    // block sums per second) and the mean drift (per second)
    let psd = |v: &[Vec<[f64; 6]>], block: usize, i: usize| {
        let sums: Vec<f64> = v
            .iter()
            .flat_map(|run| {
                run.chunks_exact(block)
                    .map(|c| c.iter().map(|r| r[i]).sum::<f64>())
                    .collect::<Vec<_>>()
            })
            .collect();
        let mean = sums.iter().sum::<f64>() / sums.len() as f64;
        let var = sums.iter().map(|s| s * s).sum::<f64>() / sums.len() as f64;
        (var / (block as f64 * h), mean / (block as f64 * h))
    };
    println!("window {t_from}-{t_to} s, {runs} runs, {n} steps");
    let nt = theta_acc[3].max(1.0);
    println!(
        "θ driven open-loop by the q residual (after 10 s of the window): RMS {:.3} mrad; by the filter's white PSD on q, S/(2cK): {:.3} mrad (q_nu alone {:.3}); mean c {:.3} 1/s, K {:.3} 1/s²",
        1e3 * (theta_acc[0] / nt).sqrt(),
        1e3 * (theta_acc[1] / nt).sqrt(),
        1e3 * (theta_acc[2] / nt).sqrt(),
        theta_acc[4] / nt,
        theta_acc[5] / nt
    );
    // the θ each part's q residual drives open-loop (c, K at their window means)
    let (cq, kq) = (theta_acc[4] / nt, theta_acc[5] / nt);
    let theta_of = |v: &[Vec<[f64; 6]>]| {
        let (mut s2, mut n) = (0.0, 0.0);
        for run in v {
            let (mut th, mut om) = (0.0f64, 0.0f64);
            for (k, r) in run.iter().enumerate() {
                om += (-kq * th - cq * om) * h + r[4];
                th += om * h;
                if k as f64 * h >= 10.0 {
                    s2 += th * th;
                    n += 1.0;
                }
            }
        }
        1e3 * (s2 / f64::max(n, 1.0)).sqrt()
    };
    println!(
        "θ (mrad) the q residual drives at the mean c, K: all {:.3}; eq. (6)'s remainder by part: {}",
        theta_of(&along_est),
        part_names
            .iter()
            .zip(&parts)
            .map(|(n, v)| format!("{n} {:.3}", theta_of(v)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "pitch row: mean (e·ĉ_z)² {:.3e} against the filter's Var e·ĉ_z² {:.3e}",
        fin_var[0] / n as f64,
        fin_var[1] / n as f64
    );
    println!(
        "u_r: mean error² {:.3e} against the filter's σ² {:.3e}; |u_r|'s remainder e: mean e² {:.3e}, filter's Var e {:.3e}, mean e {:+.2e}; mean |û_r|/σ {:.2}",
        fin_var[2] / n as f64,
        fin_var[3] / n as f64,
        fin_var[4] / n as f64,
        fin_var[5] / n as f64,
        fin_var[6] / n as f64,
        fin_var[7] / n as f64
    );
    println!(
        "drag_remainder_psd mean on u, v, w: {:.2e} {:.2e} {:.2e}",
        drag_sum[0] / n as f64,
        drag_sum[1] / n as f64,
        drag_sum[2] / n as f64
    );
    println!(
        "θ error: mean {:+.3} mrad, RMS {:.3} mrad, filter σ {:.3} mrad; correlation with (actual / filter's): {}",
        1e3 * th[0] / n as f64,
        1e3 * (th[1] / n as f64).sqrt(),
        1e3 * (th[2] / n as f64).sqrt(),
        corr_names
            .iter()
            .zip(&corr)
            .map(|(nm, c)| format!(
                "{nm} {:+.2}/{:+.2}",
                c[0] / (th[1] * c[1]).sqrt(),
                c[2] / (th[2] * c[3]).sqrt()
            ))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let us = |k: usize| 1e3 * ur_stats[k] / n as f64;
    println!(
        "u_r (mm/s): mean |û_r| {:.1}, |u_r| {:.1}; mean û_r {:+.1}, u_r {:+.1}; mean σ_u {:.1}; mean |u| {:.1}",
        us(0),
        us(1),
        us(2),
        us(3),
        us(4),
        us(5)
    );
    let sn = |k: usize| split[k] / n as f64;
    println!(
        "u_r = u − (Rᵀc)_x: error² of u {:.3e} (filter {:.3e}), of the water part {:.3e} (filter {:.3e}), their product {:+.3e} (filter {:+.3e})",
        sn(0),
        sn(3),
        sn(1),
        sn(4),
        sn(2),
        sn(5)
    );
    // the errors' autocorrelation at lags (s), pooled over runs (not mean-removed), and the
    // filter's σ² growth rate over the window
    let lags = [0.5f64, 1.0, 2.0, 5.0, 10.0, 20.0, 40.0];
    for (j, name) in ["u_r", "v_r", "w_r"].iter().enumerate() {
        let acf: Vec<String> = lags
            .iter()
            .map(|&l| {
                let k = (l / h).round() as usize;
                let (mut c, mut v) = (0.0, 0.0);
                for run in &rel_err {
                    for t in 0..run.len().saturating_sub(k) {
                        c += run[t][j] * run[t + k][j];
                        v += run[t][j] * run[t][j];
                    }
                }
                format!("{:.2}", c / v)
            })
            .collect();
        println!(
            "{name} error autocorrelation at {lags:?} s: {}; filter's σ² at the window's start / end (mean over runs) {:.3e} / {:.3e}",
            acf.join(" "),
            sig_ends[0][j] / runs as f64,
            sig_ends[1][j] / runs as f64
        );
    }
    for (j, name) in ["u_r", "v_r", "w_r"].iter().enumerate() {
        let var = psd(&rel_err, 1, j).0 * h;
        let cols: Vec<String> = [25usize, 100, 250, 500, 1000, 2000]
            .iter()
            .map(|&b| format!("{:.1}", psd(&rel_err, b, j).0 / (2.0 * var)))
            .collect();
        println!(
            "{name} error: RMS {:.4} m/s, correlation time PSD/(2 var) by block [25, 100, 250, 500, 1000, 2000]: {} s; the filter's 1/β {:.1} s",
            var.sqrt(),
            cols.join(" "),
            n as f64 / beta_sum[j]
        );
    }
    for (i, name) in ["u", "v", "w", "p", "q", "r"].iter().enumerate() {
        let blocks = [1usize, 5, 25, 100, 250, 500];
        let fmt_parts = || {
            part_names
                .iter()
                .zip(&parts)
                .map(|(n, v)| {
                    let cols: Vec<String> = blocks
                        .iter()
                        .map(|&b| format!("{:.1e}", psd(v, b, i).0))
                        .collect();
                    format!("{n} {}", cols.join(" "))
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        println!("{name} parts: {}", fmt_parts());
        let fmt = |v: &[Vec<[f64; 6]>]| {
            blocks
                .iter()
                .map(|&b| {
                    let (p, mean) = psd(v, b, i);
                    format!("{p:.2e}/{mean:+.0e}")
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        println!(
            "{name}: filter PSD {:.2e} (q_nu {:.2e}, fin {:.2e}); residual PSD/drift by block {blocks:?} along the estimate {}; split (along the truth, exact model) {}",
            (q_sum[i][0] + q_sum[i][1]) / n as f64,
            q_sum[i][0] / n as f64,
            q_sum[i][1] / n as f64,
            fmt(&along_est),
            fmt(&along_truth),
        );
    }
}

/// Prints, per window (`EDGES`, comma-separated s; default 20, 40, 60, 80, 100, 120, 150,
/// 180, 240, end: the transit, the hold's first 70 s in three parts, the second buoy's outage
/// 120–180 s and the rest), the mean 12-D NEES and the NEES of its four 3-D marginal blocks
/// (position x y z, attitude φ θ ψ, linear velocity u v w, rates p q r: each 3 when
/// consistent), RMS error ÷ RMS σ per state, and the fraction of the window's steps whose
/// mean 12-D NEES over the runs lies inside its per-step two-sided 95 % bounds
/// (`metrics::stats::averaged_chi2_bounds`; with `RUNS` runs, not the verdict's 200: the
/// bounds are wider) with the fractions below and above. `RUNS=60 cargo test --release -p
/// auvnav-model --test hold_attitude -- --ignored --nocapture hold_nees_blocks`
/// (`CUR_SIGMA`/`CUR_TAU` as the other harnesses; `FROM` the first seed; `MISMATCH=per-seed`
/// the fleet's truths, `support::scenario_from_env`).
///
/// Also printed: the same % inside for the 9 states without position and for position alone
/// (each against its own bounds); per window the single runs' tails (the % of run-steps whose
/// 12-D or position NEES lies beyond χ²'s 2.5 % / 97.5 % quantile: 2.5 each when each step's
/// NEES is χ²), the errors' correlation E[z_i z_j] against P's ρ for x–ψ, y–ψ, x–y and, from
/// the augmented state, x–s, y–s (s the range scale) and ψ–b_ψ with the RMS z of s and b_ψ;
/// the runs' variance of each step's NEES ÷ χ²'s 2d with the % inside a mean of exactly d with
/// that variance would give and the % χ²'s variance with the measured mean would give (which
/// of the two puts the steps outside); the block pairs' cross terms (the NEES of two 3-D blocks
/// together minus each alone, 0 in expectation when consistent) and, from 100 s, the 12 state
/// pairs' of the largest magnitude; the runs' whole-span mean position NEES against χ²_3.
/// `DROPSEEDS=a,b,…` the % inside without those runs; `PSCALE=i:f,…` (from `PSCALE_FROM` s,
/// default 80) P's variance of state i scaled by f, its row and column by √f, before every
/// NEES: the figure a filter whose σ there matched the errors, with the same correlations,
/// would have; `PCORR=i:j:f,…` (from the same time) P's (i, j) covariance × f.
#[test]
#[ignore = "diagnostic: prints the 12-D NEES by window and 3-D block"]
fn hold_nees_blocks() {
    use auvnav_model::metrics::stats::averaged_chi2_bounds;
    use auvnav_model::nav::tight::RANGE_SCALE;
    let runs: u64 = env_or("RUNS", 20);
    let from: u64 = env_or("FROM", 1);
    let s = support::scenario_from_env();
    let mut cfg = NavConfig::both_modes(&s)[0].clone();
    support::current_knobs(&mut cfg);
    let edges = edges_from_env(&[
        20.0, 40.0, 60.0, 80.0, 100.0, 120.0, 150.0, 180.0, 240.0, 1e9,
    ]);
    let w = edges.len() - 1;
    let h = MissionOptions::estimates_only().step;
    // per window: Σ NEES12, Σ block NEES ×4, count; Σ e², Σ σ² per state
    let mut sums = vec![[0.0f64; 6]; w];
    let (mut e2, mut p2) = (vec![[0.0f64; 12]; w], vec![[0.0f64; 12]; w]);
    // per step after convergence: Σ NEES12 over the runs and the count
    let mut per_step: Vec<(f64, f64, usize)> = Vec::new();
    // PERRUN=k: per run and window Σ NEES12, Σ blocks ×4, count, Σ gust N E D, Σ gust², Σ u_r;
    // and every step's NEES per run (for DROP=k: the % inside without the k runs of the
    // largest 20–300 s mean)
    let per_run_k: usize = env_or("PERRUN", 0);
    let drop_k: usize = env_or("DROP", 0);
    let mut per_run: Vec<(u64, Vec<[f64; 10]>)> = Vec::new();
    let mut run_steps: Vec<Vec<(usize, f64)>> = Vec::new();
    // DROPSEEDS=a,b,…: the % inside without those runs
    let drop_seeds: Vec<u64> = std::env::var("DROPSEEDS")
        .ok()
        .map(|v| v.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_default();
    let keep_steps = drop_k > 0 || !drop_seeds.is_empty();
    // per step: Σ NEES of the 9 states without position, Σ position NEES (3-D)
    let mut per_step_sub: Vec<(f64, f64)> = Vec::new();
    // per step: Σ NEES12², Σ NEES9², Σ position NEES² (the spread across the runs)
    let mut per_step_sq: Vec<[f64; 3]> = Vec::new();
    // per window: (run, step) samples with the 12-D / position NEES beyond its single-run
    // 2.5 % / 97.5 % quantiles [12 below, 12 above, 3 below, 3 above]; Σ z_i z_j and Σ ρ_P
    // of (x, ψ), (y, ψ), (x, y)
    let mut tails = vec![[0usize; 4]; w];
    // per window: Σ of the 6 block pairs' cross terms (pos-att, pos-vel, pos-rate, att-vel,
    // att-rate, vel-rate); from 100 s: Σ of every state pair's
    let mut pair_terms = vec![[0.0f64; 6]; w];
    let mut state_pairs = vec![0.0f64; 144];
    let mut state_pairs_n = 0.0f64;
    // per window: Σ z_a z_b and Σ ρ_P of (x, s), (y, s), (ψ, b_ψ), Σ z² of x, y, ψ, s, b_ψ, count
    let mut corr_aug = vec![[0.0f64; 12]; w];
    let pscale: Vec<(usize, f64)> = std::env::var("PSCALE")
        .ok()
        .map(|v| {
            v.split(',')
                .filter_map(|x| {
                    let (i, f) = x.split_once(':')?;
                    Some((i.trim().parse().ok()?, f.trim().parse().ok()?))
                })
                .collect()
        })
        .unwrap_or_default();
    let pscale_from: f64 = env_or("PSCALE_FROM", 80.0);
    let pcorr: Vec<(usize, usize, f64)> = std::env::var("PCORR")
        .ok()
        .map(|v| {
            v.split(',')
                .filter_map(|x| {
                    let mut it = x.split(':').map(str::trim);
                    Some((
                        it.next()?.parse().ok()?,
                        it.next()?.parse().ok()?,
                        it.next()?.parse().ok()?,
                    ))
                })
                .collect()
        })
        .unwrap_or_default();
    let mut corr = vec![[0.0f64; 6]; w];
    let [q12lo, q12hi] = averaged_chi2_bounds(12, 1);
    let [q3lo, q3hi] = averaged_chi2_bounds(3, 1);
    let mut run_pos_mean: Vec<f64> = Vec::new();
    for seed in from..from + runs {
        let (mut pos_sum, mut pos_n) = (0.0f64, 0usize);
        let mut pr = vec![[0.0f64; 10]; w];
        let mut steps_of_run: Vec<(usize, f64)> = Vec::new();
        support::for_each_converged_mission_step(&s, seed, &cfg, |t, m| {
            let Some(part) = (0..w).find(|&k| t >= edges[k] && t < edges[k + 1]) else {
                return;
            };
            let (_, ss) = m.simulation_mut().sensors().range_biases();
            let [_, att, _] = m.simulation_mut().sensors().inertial_biases();
            let est = m.estimate();
            let tr = m.truth();
            let e = error(&tr.vehicle, &est.state);
            // PSCALE: P's variances scaled by a factor per state from PSCALE_FROM s on (the
            // NEES a filter whose σ there matched the errors would have), rows and columns by
            // its square root
            let mut pc_scaled: nalgebra::SMatrix<f64, 12, 12> = *est.covariance;
            if t >= pscale_from {
                for &(i, f) in &pscale {
                    let r = f.sqrt();
                    for j in 0..12 {
                        pc_scaled[(i, j)] *= r;
                        pc_scaled[(j, i)] *= r;
                    }
                }
                for &(i, j, f) in &pcorr {
                    pc_scaled[(i, j)] *= f;
                    pc_scaled[(j, i)] *= f;
                }
            }
            let pc = &pc_scaled;
            let ev = nalgebra::SVector::<f64, 12>::from_fn(|i, _| e[i]);
            let Some(inv) = pc.try_inverse() else {
                return;
            };
            let nees = (ev.transpose() * inv * ev)[0];
            if let Some(f) = m.navigator().augmented() {
                // the range scale's and the AHRS ψ bias's error against position and ψ
                let p = f.covariance();
                let ea = [
                    e[0],
                    e[1],
                    f.x[RANGE_SCALE] - ss,
                    e[5],
                    f.x[ATT_BIAS + 2] - att[2],
                ];
                let ia = [0usize, 1, RANGE_SCALE, 5, ATT_BIAS + 2];
                for (k, (a, b)) in [(0usize, 2usize), (1, 2), (3, 4)].into_iter().enumerate() {
                    let (sa, sb) = (p[(ia[a], ia[a])].sqrt(), p[(ia[b], ia[b])].sqrt());
                    corr_aug[part][k] += ea[a] * ea[b] / (sa * sb);
                    corr_aug[part][3 + k] += p[(ia[a], ia[b])] / (sa * sb);
                    corr_aug[part][6 + k] += ea[a] * ea[a] / (sa * sa);
                }
                corr_aug[part][9] += ea[2] * ea[2] / p[(RANGE_SCALE, RANGE_SCALE)];
                corr_aug[part][10] += ea[4] * ea[4] / p[(ATT_BIAS + 2, ATT_BIAS + 2)];
                corr_aug[part][11] += 1.0;
            }
            let sub = |at: usize, d: usize| {
                let pb = pc.view((at, at), (d, d)).into_owned();
                let eb = ev.rows(at, d).into_owned();
                pb.try_inverse()
                    .map_or(f64::NAN, |i| (eb.transpose() * i * eb)[0])
            };
            let (n9, n3) = (sub(3, 9), sub(0, 3));
            // the block pairs' cross terms: NEES of two blocks together minus each alone
            let blk: [f64; 4] = std::array::from_fn(|b| sub(3 * b, 3));
            let mut k = 0;
            for a in 0..4 {
                for b in a + 1..4 {
                    let idx = [3 * a, 3 * a + 1, 3 * a + 2, 3 * b, 3 * b + 1, 3 * b + 2];
                    let pab = nalgebra::SMatrix::<f64, 6, 6>::from_fn(|i, j| pc[(idx[i], idx[j])]);
                    let eab = nalgebra::SVector::<f64, 6>::from_fn(|i, _| e[idx[i]]);
                    if let Some(inv) = pab.try_inverse() {
                        pair_terms[part][k] += (eab.transpose() * inv * eab)[0] - blk[a] - blk[b];
                    }
                    k += 1;
                }
            }
            // the state pairs' cross terms (2-D NEES minus the two 1-D ones), from 100 s
            if t >= 100.0 {
                for i in 0..12 {
                    for j in i + 1..12 {
                        let (a, b, c) = (pc[(i, i)], pc[(j, j)], pc[(i, j)]);
                        let det = a * b - c * c;
                        let n2 = (b * e[i] * e[i] - 2.0 * c * e[i] * e[j] + a * e[j] * e[j]) / det;
                        state_pairs[i * 12 + j] += n2 - e[i] * e[i] / a - e[j] * e[j] / b;
                    }
                }
                state_pairs_n += 1.0;
            }
            pos_sum += n3;
            pos_n += 1;
            tails[part][0] += usize::from(nees < q12lo);
            tails[part][1] += usize::from(nees > q12hi);
            tails[part][2] += usize::from(n3 < q3lo);
            tails[part][3] += usize::from(n3 > q3hi);
            for (k, (i, j)) in [(0usize, 5usize), (1, 5), (0, 1)].into_iter().enumerate() {
                let si = pc[(i, i)].sqrt();
                let sj = pc[(j, j)].sqrt();
                corr[part][k] += e[i] * e[j] / (si * sj);
                corr[part][3 + k] += pc[(i, j)] / (si * sj);
            }
            sums[part][0] += nees;
            pr[part][0] += nees;
            pr[part][5] += 1.0;
            for c in 0..3 {
                pr[part][6 + c] += tr.gust[c];
            }
            pr[part][9] += tr.gust.norm_squared();
            for b in 0..4 {
                let pb = pc.fixed_view::<3, 3>(3 * b, 3 * b).into_owned();
                let eb = ev.fixed_rows::<3>(3 * b).into_owned();
                if let Some(ib) = pb.try_inverse() {
                    let nb = (eb.transpose() * ib * eb)[0];
                    sums[part][1 + b] += nb;
                    pr[part][1 + b] += nb;
                }
            }
            if keep_steps {
                steps_of_run.push((((t - CONVERGED_AFTER) / h).round() as usize, nees));
            }
            sums[part][5] += 1.0;
            for i in 0..12 {
                e2[part][i] += e[i] * e[i];
                p2[part][i] += pc[(i, i)];
            }
            let k = ((t - CONVERGED_AFTER) / h).round() as usize;
            if per_step.len() <= k {
                per_step.resize(k + 1, (0.0, 0.0, 0));
            }
            per_step[k].0 = t;
            per_step[k].1 += nees;
            per_step[k].2 += 1;
            if per_step_sub.len() <= k {
                per_step_sub.resize(k + 1, (0.0, 0.0));
            }
            per_step_sub[k].0 += n9;
            per_step_sub[k].1 += n3;
            if per_step_sq.len() <= k {
                per_step_sq.resize(k + 1, [0.0; 3]);
            }
            per_step_sq[k][0] += nees * nees;
            per_step_sq[k][1] += n9 * n9;
            per_step_sq[k][2] += n3 * n3;
        });
        run_pos_mean.push(pos_sum / pos_n.max(1) as f64);
        per_run.push((seed, pr));
        run_steps.push(steps_of_run);
    }
    let names = ["x", "y", "z", "φ", "θ", "ψ", "u", "v", "w", "p", "q", "r"];
    println!(
        "field ({:?} mismatch), seeds {from}–{}, {runs} runs",
        s.disturbance.mismatch.draw,
        from + runs - 1
    );
    for part in 0..w {
        let n = sums[part][5];
        if n == 0.0 {
            continue;
        }
        // the steps of the window: mean NEES over the runs against its per-step bounds
        let (mut inside, mut below, mut above, mut steps) = (0usize, 0usize, 0usize, 0usize);
        for &(t, sum, count) in &per_step {
            if count == 0 || t < edges[part] || t >= edges[part + 1] {
                continue;
            }
            let [lo, hi] = averaged_chi2_bounds(12, count);
            let mean = sum / count as f64;
            steps += 1;
            if mean < lo {
                below += 1;
            } else if mean > hi {
                above += 1;
            } else {
                inside += 1;
            }
        }
        let pct = |k: usize| 100.0 * k as f64 / steps.max(1) as f64;
        let r: Vec<String> = (0..12)
            .map(|i| format!("{} {:.2}", names[i], (e2[part][i] / p2[part][i]).sqrt()))
            .collect();
        println!(
            "{:>4}-{:<4} s: NEES12 {:5.2} (inside {:3.0} %, below {:3.0} %, above {:3.0} %) | blocks pos {:.2} att {:.2} vel {:.2} rate {:.2} | {}",
            edges[part],
            edges[part + 1].min(9999.0),
            sums[part][0] / n,
            pct(inside),
            pct(below),
            pct(above),
            sums[part][1] / n,
            sums[part][2] / n,
            sums[part][3] / n,
            sums[part][4] / n,
            r.join(" ")
        );
    }
    // every window's steps together (the figure field_monte_carlo's 12-D row rounds)
    let (mut inside, mut steps) = (0usize, 0usize);
    for &(t, sum, count) in &per_step {
        if count == 0 || t < edges[0] || t >= edges[w] {
            continue;
        }
        let [lo, hi] = averaged_chi2_bounds(12, count);
        let mean = sum / count as f64;
        steps += 1;
        inside += usize::from(mean >= lo && mean <= hi);
    }
    println!(
        "all windows: {inside} of {steps} steps inside ({:.2} %)",
        100.0 * inside as f64 / steps.max(1) as f64
    );
    // the same for the 9 states without position and for position alone (their own bounds)
    for (label, d, pick) in [
        ("without position (9-D)", 9usize, 0usize),
        ("position (3-D)", 3, 1),
    ] {
        let (mut inside, mut below, mut above, mut steps) = (0usize, 0usize, 0usize, 0usize);
        for (k, &(t, _, count)) in per_step.iter().enumerate() {
            if count == 0 || t < edges[0] || t >= edges[w] {
                continue;
            }
            let [lo, hi] = averaged_chi2_bounds(d, count);
            let x = per_step_sub[k];
            let mean = if pick == 0 { x.0 } else { x.1 } / count as f64;
            steps += 1;
            if mean < lo {
                below += 1;
            } else if mean > hi {
                above += 1;
            } else {
                inside += 1;
            }
        }
        let pct = |k: usize| 100.0 * k as f64 / steps.max(1) as f64;
        println!(
            "{label}: {inside} of {steps} steps inside ({:.2} %), below {:.1} %, above {:.1} %",
            pct(inside),
            pct(below),
            pct(above)
        );
    }
    // the single runs' tails against χ² (2.5 % each side if each step's NEES is χ²), and the
    // error correlations against P's
    for part in 0..w {
        let n = sums[part][5];
        if n == 0.0 {
            continue;
        }
        let f = |k: usize| 100.0 * tails[part][k] as f64 / n;
        let c = |k: usize| corr[part][k] / n;
        println!(
            "{:>4}-{:<4} s tails (% of run-steps; 2.5 expected): 12-D below {:.1} above {:.1} | position below {:.1} above {:.1} | corr errors / P: x-ψ {:+.3} / {:+.3}, y-ψ {:+.3} / {:+.3}, x-y {:+.3} / {:+.3}",
            edges[part],
            edges[part + 1].min(9999.0),
            f(0),
            f(1),
            f(2),
            f(3),
            c(0),
            c(3),
            c(1),
            c(4),
            c(2),
            c(5)
        );
    }
    // per window: the runs' variance of each step's NEES ÷ χ²'s 2d (the bounds assume 1), its
    // mean over the steps, and the % of steps inside that a mean of exactly d with that variance
    // would give (the dispersion's share of what falls outside) and that χ²'s variance with the
    // measured mean would give (the bias's share)
    for part in 0..w {
        let mut cells: Vec<String> = Vec::new();
        for (label, d, pick) in [("12-D", 12usize, 0usize), ("9-D", 9, 1), ("pos", 3, 2)] {
            let (mut ratio, mut p_disp, mut p_bias, mut steps) = (0.0f64, 0.0f64, 0.0f64, 0usize);
            for (k, &(t, sum12, count)) in per_step.iter().enumerate() {
                if count < 2 || t < edges[part] || t >= edges[part + 1] {
                    continue;
                }
                let nn = count as f64;
                let sum = match pick {
                    0 => sum12,
                    1 => per_step_sub[k].0,
                    _ => per_step_sub[k].1,
                };
                let mean = sum / nn;
                let var = (per_step_sq[k][pick] / nn - mean * mean) * nn / (nn - 1.0);
                let df = d as f64;
                let [lo, hi] = averaged_chi2_bounds(d, count);
                let sd_mean = (var / nn).sqrt();
                let sd_chi = (2.0 * df / nn).sqrt();
                let inside = |mu: f64, sd: f64| {
                    auvnav_model::nav::chi2::normal_cdf((hi - mu) / sd)
                        - auvnav_model::nav::chi2::normal_cdf((lo - mu) / sd)
                };
                ratio += var / (2.0 * df);
                p_disp += inside(df, sd_mean);
                p_bias += inside(mean, sd_chi);
                steps += 1;
            }
            let st = steps.max(1) as f64;
            cells.push(format!(
                "{label} var/2d {:.2}, inside if unbiased {:.0} %, if χ²-spread {:.0} %",
                ratio / st,
                100.0 * p_disp / st,
                100.0 * p_bias / st
            ));
        }
        println!(
            "{:>4}-{:<4} s spread: {}",
            edges[part],
            edges[part + 1].min(9999.0),
            cells.join(" | ")
        );
    }
    for part in 0..w {
        let n = sums[part][5].max(1.0);
        let p = &pair_terms[part];
        println!(
            "{:>4}-{:<4} s block pairs' cross terms (0 if consistent): pos-att {:+.3} pos-vel {:+.3} pos-rate {:+.3} att-vel {:+.3} att-rate {:+.3} vel-rate {:+.3}",
            edges[part],
            edges[part + 1].min(9999.0),
            p[0] / n,
            p[1] / n,
            p[2] / n,
            p[3] / n,
            p[4] / n,
            p[5] / n
        );
    }
    {
        let mut v: Vec<(f64, usize, usize)> = (0..12)
            .flat_map(|i| (i + 1..12).map(move |j| (i, j)))
            .map(|(i, j)| (state_pairs[i * 12 + j] / state_pairs_n.max(1.0), i, j))
            .collect();
        v.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
        let top: Vec<String> = v
            .iter()
            .take(12)
            .map(|(x, i, j)| format!("{}-{} {x:+.3}", names[*i], names[*j]))
            .collect();
        println!(
            "state pairs' cross terms from 100 s, largest: {}",
            top.join(", ")
        );
    }
    for part in 0..w {
        let c = &corr_aug[part];
        let n = c[11].max(1.0);
        println!(
            "{:>4}-{:<4} s range scale s, AHRS b_ψ: corr errors / P x-s {:+.3} / {:+.3}, y-s {:+.3} / {:+.3}, ψ-b_ψ {:+.3} / {:+.3} | RMS z s {:.2} b_ψ {:.2}",
            edges[part],
            edges[part + 1].min(9999.0),
            c[0] / n,
            c[3] / n,
            c[1] / n,
            c[4] / n,
            c[2] / n,
            c[5] / n,
            (c[9] / n).sqrt(),
            (c[10] / n).sqrt()
        );
    }
    {
        // the runs' whole-span mean position NEES: a constant error would make it χ²_3
        let mut v = run_pos_mean.clone();
        v.sort_by(f64::total_cmp);
        let nr = v.len().max(1) as f64;
        let above = v.iter().filter(|&&x| x > q3hi).count();
        let below = v.iter().filter(|&&x| x < q3lo).count();
        let top: Vec<String> = per_run
            .iter()
            .zip(&run_pos_mean)
            .filter(|(_, &m)| m > q3hi)
            .map(|(r, m)| format!("{} ({m:.1})", r.0))
            .collect();
        println!(
            "runs' mean position NEES: median {:.2}, {:.1} % above χ²_3's 97.5 % ({q3hi:.2}), {:.1} % below its 2.5 % ({q3lo:.3}); above: {}",
            v[v.len() / 2],
            100.0 * above as f64 / nr,
            100.0 * below as f64 / nr,
            top.join(", ")
        );
    }
    if !drop_seeds.is_empty() {
        let [inside, below, above, steps] = steps_inside_without(per_step.len(), &run_steps, |i| {
            drop_seeds.contains(&per_run[i].0)
        });
        println!(
            "without seeds {drop_seeds:?}: {inside} of {steps} inside ({:.2} %), below {below}, above {above}",
            100.0 * inside as f64 / steps.max(1) as f64
        );
    }
    if per_run_k > 0 {
        let mean_of = |r: &[f64; 10], i: usize| r[i] / r[5].max(1.0);
        for part in 0..w {
            let mut rows: Vec<&(u64, Vec<[f64; 10]>)> =
                per_run.iter().filter(|r| r.1[part][5] > 0.0).collect();
            if rows.is_empty() {
                continue;
            }
            rows.sort_by(|a, b| mean_of(&b.1[part], 0).total_cmp(&mean_of(&a.1[part], 0)));
            let all: Vec<f64> = rows.iter().map(|r| mean_of(&r.1[part], 0)).collect();
            let n = all.len() as f64;
            let mu = all.iter().sum::<f64>() / n;
            let sd = (all.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / n).sqrt();
            let top: f64 = all.iter().take(per_run_k).sum::<f64>() / n;
            println!(
                "{:>4}-{:<4} s per run: mean {mu:.2} sd {sd:.2} median {:.2}; the top {per_run_k} carry {top:.2} of the mean; without them {:.2}",
                edges[part],
                edges[part + 1].min(9999.0),
                all[all.len() / 2],
                (mu * n - top * n) / (n - per_run_k as f64)
            );
            let show = |r: &(u64, Vec<[f64; 10]>)| {
                let x = &r.1[part];
                let g2 = mean_of(x, 9);
                println!(
                    "    seed {:4}: NEES12 {:6.2} | pos {:5.2} att {:5.2} vel {:5.2} rate {:5.2} | gust mean N {:+.3} E {:+.3} D {:+.3} RMS {:.3}",
                    r.0,
                    mean_of(x, 0),
                    mean_of(x, 1),
                    mean_of(x, 2),
                    mean_of(x, 3),
                    mean_of(x, 4),
                    mean_of(x, 6),
                    mean_of(x, 7),
                    mean_of(x, 8),
                    g2.sqrt()
                );
            };
            for r in rows.iter().take(per_run_k) {
                show(r);
            }
            println!("    …");
            for r in rows.iter().rev().take(per_run_k.min(3)).rev() {
                show(r);
            }
        }
    }
    if drop_k > 0 {
        // the runs of the largest whole-span mean NEES left out, the bounds at the new count
        let mut order: Vec<usize> = (0..per_run.len()).collect();
        let whole = |i: usize| {
            let (a, b) = per_run[i]
                .1
                .iter()
                .fold((0.0, 0.0), |(a, b), x| (a + x[0], b + x[5]));
            a / f64::max(b, 1.0)
        };
        order.sort_by(|&a, &b| whole(b).total_cmp(&whole(a)));
        let dropped: Vec<usize> = order.iter().take(drop_k).copied().collect();
        let [inside, below, above, steps] =
            steps_inside_without(per_step.len(), &run_steps, |i| dropped.contains(&i));
        let seeds: Vec<String> = dropped
            .iter()
            .map(|&i| format!("{} ({:.1})", per_run[i].0, whole(i)))
            .collect();
        println!(
            "without the {drop_k} runs of the largest mean ({}): {inside} of {steps} inside ({:.2} %), below {below}, above {above}",
            seeds.join(", "),
            100.0 * inside as f64 / steps.max(1) as f64
        );
    }
}

/// The 12-D NEES's per-step verdict over the runs `skip` leaves out, the bounds at each step's
/// new run count: [inside, below, above, steps] (`hold_nees_blocks`' `DROP` and `DROPSEEDS`).
fn steps_inside_without(
    n_steps: usize,
    run_steps: &[Vec<(usize, f64)>],
    skip: impl Fn(usize) -> bool,
) -> [usize; 4] {
    let mut ps: Vec<(f64, usize)> = vec![(0.0, 0); n_steps];
    for (i, steps) in run_steps.iter().enumerate() {
        if skip(i) {
            continue;
        }
        for &(k, nees) in steps {
            ps[k].0 += nees;
            ps[k].1 += 1;
        }
    }
    let [mut inside, mut below, mut above, mut steps] = [0usize; 4];
    for &(sum, count) in &ps {
        if count == 0 {
            continue;
        }
        let [lo, hi] = auvnav_model::metrics::stats::averaged_chi2_bounds(12, count);
        let mean = sum / count as f64;
        steps += 1;
        if mean < lo {
            below += 1;
        } else if mean > hi {
            above += 1;
        } else {
            inside += 1;
        }
    }
    [inside, below, above, steps]
}

/// Prints, per bin of `BIN` s (default 2.5) over `FROM`..`TO` s (default 80–160), pooled over
/// `RUNS` seeds: the truth's mean u and u_r and RMS u_r, the RMS error ÷ RMS σ of u and of
/// u_r (u − (Rᵀc)_x, the filter's σ from P: `nav::tight::relative_surge_sigma`), the RMS σ of
/// u_r, the mean |û_r|/σ, the mean commanded surge force τ_x and the mean 12-D NEES — the
/// vehicle's arrival at its station, where u_r crosses the drag's and the stabilisers' kink.
/// `RUNS=60 cargo test --release -p auvnav-model --test hold_attitude -- --ignored
/// --nocapture hold_arrival_trace`.
#[test]
#[ignore = "diagnostic: prints the arrival's surge consistency over time"]
fn hold_arrival_trace() {
    use auvnav_model::nav::tight::relative_surge_sigma;
    let runs: u64 = env_or("RUNS", 20);
    let (t_from, t_to, bin): (f64, f64, f64) = (
        env_or("FROM", 80.0),
        env_or("TO", 160.0),
        env_or("BIN", 2.5),
    );
    let s = Scenario::field();
    let mut cfg = NavConfig::both_modes(&s)[0].clone();
    support::current_knobs(&mut cfg);
    let nb = ((t_to - t_from) / bin).ceil() as usize;
    let vehicle = auvnav_model::vehicle::Vehicle::new(s.vehicle.clone());
    // Σ u, u_r, u_r², e_u², σ_u², e_ur², σ_ur², |û_r|/σ, τ_x, NEES, count
    let mut acc = vec![[0.0f64; 11]; nb];
    for seed in 1..=runs {
        support::for_each_converged_mission_step(&s, seed, &cfg, |t, m| {
            if t < t_from || t >= t_to {
                return;
            }
            let b = ((t - t_from) / bin) as usize;
            let truth = m.truth().clone();
            let est = m.estimate().clone();
            let e = error(&truth.vehicle, &est.state);
            let Some(f) = m.navigator().augmented() else {
                return;
            };
            let p = f.covariance();
            let rot = |x: &[f64]| {
                let t = auvnav_model::vehicle::kinematics::EulerTrig::new(x[3], x[4], x[5]);
                auvnav_model::vehicle::kinematics::rotation(&t)
            };
            let xv = truth.vehicle;
            let ur_t = xv[6] - (rot(xv.as_slice()).transpose() * truth.current_at_vehicle).x;
            let xe: Vec<f64> = f.x.iter().copied().collect();
            let ur_e = xe[6] - (rot(&xe).transpose() * auvnav_model::nav::tight::current(&f.x)).x;
            let s_ur = relative_surge_sigma(&f.x, &p);
            let tau = vehicle.thrusters.unit
                * nalgebra::Vector6::from(vehicle.thrusters.forces(&truth.codes));
            let a = &mut acc[b.min(nb - 1)];
            a[0] += xv[6];
            a[1] += ur_t;
            a[2] += ur_t * ur_t;
            a[3] += e[6] * e[6];
            a[4] += est.covariance[(6, 6)];
            a[5] += (ur_t - ur_e).powi(2);
            a[6] += s_ur * s_ur;
            a[7] += ur_e.abs() / s_ur.max(1e-12);
            a[8] += tau[0];
            if let Some(inv) = est.covariance.try_inverse() {
                let ev = nalgebra::SVector::<f64, 12>::from_fn(|i, _| e[i]);
                a[9] += (ev.transpose() * inv * ev)[0];
            }
            a[10] += 1.0;
        });
    }
    println!("field, {runs} runs: t | mean u, u_r, RMS u_r (m/s) | u err/σ | u_r err/σ, RMS σ_ur | mean |û_r|/σ | mean τ_x (N) | NEES12");
    for (b, a) in acc.iter().enumerate() {
        let n = a[10].max(1.0);
        println!(
            "{:6.1} | {:+.3} {:+.4} {:.4} | {:.2} | {:.2} {:.4} | {:5.2} | {:+8.3} | {:5.2}",
            t_from + b as f64 * bin,
            a[0] / n,
            a[1] / n,
            (a[2] / n).sqrt(),
            (a[3] / a[4]).sqrt(),
            (a[5] / a[6]).sqrt(),
            (a[6] / n).sqrt(),
            a[7] / n,
            a[8] / n,
            a[9] / n
        );
    }
}

/// Prints, per window of `EDGES` (s), pooled over `RUNS` seeds from `FROM`, what the filter's
/// process noise puts on the rates' rows of ν (v, w, q, r) and what its covariance and error
/// are there: the step's whole PSD (`ProcessNoise::last` plus the stabilizers' remainder
/// g_i²), the thrust noise's part (`thrust_psd`, at the commanded force), the remainder's
/// part g_i², the RMS error ÷ RMS σ, the mean σ² and the closed-loop decay rate the scalar
/// steady state gives, β = q/P − λ (λ = −F_ii), beside the open-loop λ. Where β·τ ≫ 1 a
/// force correlated over τ/2 reaches the row's error only through 1/(1 + βτ/2) of the white
/// equivalent τ·Var e: the rate's error is the gyro's, not the process's.
/// `RUNS=20 EDGES=20,80,100,120,150,240,300 cargo test --release -p auvnav-model --test
/// hold_attitude -- --ignored --nocapture hold_rate_budget`.
#[test]
#[ignore = "diagnostic: prints the rates' process noise by part, σ and error by window"]
fn hold_rate_budget() {
    let runs: u64 = env_or("RUNS", 20);
    let from: u64 = env_or("FROM", 1);
    let s = support::scenario_from_env();
    let mut cfg = NavConfig::both_modes(&s)[0].clone();
    support::current_knobs(&mut cfg);
    let edges = edges_from_env(&[20.0, 80.0, 100.0, 120.0, 150.0, 240.0, 300.0]);
    let w = edges.len() - 1;
    let rows = [1usize, 2, 4, 5];
    // per window and row: Σ total PSD, thrust PSD, fin PSD, e², P, β, λ; count
    let mut acc = vec![[[0.0f64; 7]; 4]; w];
    let mut cnt = vec![0.0f64; w];
    for seed in from..from + runs {
        support::for_each_converged_mission_step(&s, seed, &cfg, |t, m| {
            let Some(part) = (0..w).find(|&k| t >= edges[k] && t < edges[k + 1]) else {
                return;
            };
            let e = error(&m.truth().vehicle, &m.estimate().state);
            let pc = &m.estimate().covariance;
            let pr = m.navigator().process();
            let (q, th, g, f) = (
                pr.noise().last(),
                pr.noise().thrust_psd(),
                pr.fin_remainder(),
                pr.last_jacobian(),
            );
            for (k, &i) in rows.iter().enumerate() {
                let fin = g[i] * g[i];
                let total = q[i] + fin;
                let p = pc[(6 + i, 6 + i)];
                let lambda = -f[(6 + i, 6 + i)];
                let a = &mut acc[part][k];
                a[0] += total;
                a[1] += th[i];
                a[2] += fin;
                a[3] += e[6 + i] * e[6 + i];
                a[4] += p;
                a[5] += (total / p - lambda).max(lambda);
                a[6] += lambda;
            }
            cnt[part] += 1.0;
        });
    }
    let names = ["u", "v", "w", "p", "q", "r"];
    println!(
        "{} ({:?} mismatch), seeds {from}–{}: per row total PSD | thrust | remainder g² | err/σ | RMS σ | β = q/P − λ | λ",
        s.name,
        s.disturbance.mismatch.draw,
        from + runs - 1
    );
    for part in 0..w {
        let n = cnt[part].max(1.0);
        let r: Vec<String> = rows
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                let a = acc[part][k];
                format!(
                    "{} {:.2e} | {:.2e} | {:.2e} | {:.2} | {:.2e} | {:.2} | {:.2}",
                    names[i],
                    a[0] / n,
                    a[1] / n,
                    a[2] / n,
                    (a[3] / a[4]).sqrt(),
                    (a[4] / n).sqrt(),
                    a[5] / n,
                    a[6] / n
                )
            })
            .collect();
        println!(
            "{:>4}-{:<4} s: {}",
            edges[part],
            edges[part + 1].min(9999.0),
            r.join(" || ")
        );
    }
}

/// The yaw row's white equivalent, on the smallest model that has it: a damped rate r
/// (ṙ = −λr + e, λ = 0.41 s⁻¹ as field's hold) driven by a Gauss–Markov force e correlated
/// over τ/2 (τ = 30 s, the stabilizers' remainder's colour) whose low-frequency PSD τ·Var e
/// is 2·10⁻⁵ rad²/s³ (the hold's remainder on r, `hold_rate_budget`), the heading ψ̇ = r, a
/// gyro on r and an AHRS on ψ (σ 0.005 rad/s and 0.01 rad at 50 Hz, field.toml's), filtered
/// by a two-state Kalman filter whose process noise on r is white with PSD κ·Var e. With
/// `nav::tight::filter_fin_remainder`'s κ = τ (the low-frequency level) the rate's error is
/// at 0.71 of its σ — the hold's r (0.72–0.74): the gyro holds r's error at a closed-loop
/// rate β = λ + P/R of several s⁻¹, so the slow force reaches it only through 1/(1 + βτ/2)
/// of that PSD, and what is left of P is the gyro's half. κ = 1/(1/τ + β/2) (the exact
/// white equivalent for a first-order loop of rate β driven by a Gauss–Markov force) makes
/// r consistent; ψ then takes less than the force's low-frequency PSD (above 1). In the
/// navigation filter that κ on the yaw row takes r to 0.86–0.93 but u to 1.8–2.3 of its σ
/// (the module docs): the low-frequency level is what bounds the information on u_r the
/// filter draws from the yaw moment, so no white noise on r is right for both.
#[test]
fn a_gyro_held_rate_is_conservative_under_the_white_equivalent_at_tau() {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let (lambda, tau, low_psd, dt) = (0.41f64, 30.0f64, 2e-5f64, 0.02f64);
    let (sg, sa) = (0.005f64, 0.01f64);
    let var_e = low_psd / tau;
    let run = |closed_loop: bool| {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let mut n = || -> f64 { StandardNormal.sample(&mut rng) };
        let t = 0.5 * tau;
        let a = (-dt / t).exp();
        let drive = (var_e * (1.0 - a * a)).sqrt();
        let (mut e, mut r, mut psi) = (var_e.sqrt() * n(), 0.0f64, 0.0f64);
        let (mut x, mut p) = ([0.0f64; 2], [[1e-4f64, 0.0], [0.0, 1e-4]]);
        let (rg, ra) = (sg * sg, sa * sa);
        let f11 = 1.0 - lambda * dt;
        let mut acc = [0.0f64; 4];
        for k in 0..400_000 {
            psi += dt * r;
            r += dt * (-lambda * r + e);
            e = a * e + drive * n();
            x = [x[0] + dt * x[1], f11 * x[1]];
            // the closed-loop rate of r's error under the gyro: λ + P/R (R as a PSD)
            let beta = lambda + p[1][1] / (rg * dt);
            let kappa = if closed_loop {
                1.0 / (1.0 / tau + 0.5 * beta)
            } else {
                tau
            };
            p = [
                [
                    p[0][0] + 2.0 * dt * p[0][1] + dt * dt * p[1][1],
                    f11 * (p[0][1] + dt * p[1][1]),
                ],
                [
                    f11 * (p[0][1] + dt * p[1][1]),
                    f11 * f11 * p[1][1] + kappa * var_e * dt,
                ],
            ];
            for (h, z, rr) in [(1usize, r + sg * n(), rg), (0, psi + sa * n(), ra)] {
                let s = p[h][h] + rr;
                let g = [p[0][h] / s, p[1][h] / s];
                let inn = z - x[h];
                x = [x[0] + g[0] * inn, x[1] + g[1] * inn];
                let ph = [p[h][0], p[h][1]];
                for (i, gi) in g.iter().enumerate() {
                    for (j, phj) in ph.iter().enumerate() {
                        p[i][j] -= gi * phj;
                    }
                }
            }
            if k >= 20_000 {
                acc[0] += (psi - x[0]).powi(2);
                acc[1] += p[0][0];
                acc[2] += (r - x[1]).powi(2);
                acc[3] += p[1][1];
            }
        }
        ((acc[0] / acc[1]).sqrt(), (acc[2] / acc[3]).sqrt())
    };
    let (psi_tau, r_tau) = run(false);
    let (psi_cl, r_cl) = run(true);
    println!("κ = τ: ψ {psi_tau:.3}, r {r_tau:.3}; κ = 1/(1/τ + β/2): ψ {psi_cl:.3}, r {r_cl:.3}");
    assert!(r_tau < 0.8, "r at κ = τ: {r_tau}");
    assert!(
        (0.85..1.1).contains(&r_cl),
        "r at the closed-loop κ: {r_cl}"
    );
    assert!((0.9..1.1).contains(&psi_tau), "ψ at κ = τ: {psi_tau}");
    assert!(psi_cl > psi_tau, "ψ: {psi_cl} vs {psi_tau}");
}

/// The window edges of the windowed harnesses (`hold_nees_blocks`, `hold_rate_budget`): `EDGES`
/// as comma-separated seconds, `default` when it is not set.
fn edges_from_env(default: &[f64]) -> Vec<f64> {
    std::env::var("EDGES")
        .ok()
        .map(|v| v.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| default.to_vec())
}

/// One run's trace of `hold_run_trace` and `hold_position_trace`: `SEED` (default 1), every
/// `BIN` s over `T0`..`T1` s (default 20–300), the scenario of `SCENARIO` and the default
/// mode's filter with the current's knobs.
struct OneRunTrace {
    seed: u64,
    t0: f64,
    t1: f64,
    every: u64,
    scenario: Scenario,
    cfg: NavConfig,
}

impl OneRunTrace {
    fn from_env(bin_default: f64) -> Self {
        let bin: f64 = env_or("BIN", bin_default);
        let scenario = support::scenario_from_env();
        let mut cfg = NavConfig::both_modes(&scenario)[0].clone();
        support::current_knobs(&mut cfg);
        Self {
            seed: env_or("SEED", 1),
            t0: env_or("T0", 20.0),
            t1: env_or("T1", 300.0),
            every: (bin / MissionOptions::estimates_only().step)
                .round()
                .max(1.0) as u64,
            scenario,
            cfg,
        }
    }

    /// Whether the step at `t` is one to print.
    fn due(&self, t: f64) -> bool {
        t >= self.t0 && t < self.t1 && ((t * 50.0).round() as u64).is_multiple_of(self.every)
    }
}

/// Prints one run (`SEED`) every `BIN` s (default 1) over `T0`..`T1` s (default 20–300): the
/// 12-D and the attitude block's NEES, each of φ θ ψ u v w q r's error ÷ σ, the AHRS bias
/// on θ and ψ and the north/east current's error ÷ σ, the true u_r and the filter's û_r ÷ σ
/// — the runs `PERRUN` lists as outliers, step by step. `SEED=286 T0=90 T1=160 cargo test
/// --release -p auvnav-model --test hold_attitude -- --ignored --nocapture hold_run_trace`.
#[test]
#[ignore = "diagnostic: prints one run's consistency over time"]
fn hold_run_trace() {
    use auvnav_model::nav::tight::relative_surge_sigma;
    let trace = OneRunTrace::from_env(1.0);
    let (s, cfg) = (&trace.scenario, &trace.cfg);
    support::for_each_converged_mission_step(s, trace.seed, cfg, |t, m| {
        if !trace.due(t) {
            return;
        }
        let est = m.estimate().clone();
        let tr = m.truth().clone();
        let e = error(&tr.vehicle, &est.state);
        let [_, att, _] = m.simulation_mut().sensors().inertial_biases();
        let Some(f) = m.navigator().augmented() else {
            return;
        };
        let p = f.covariance();
        let pc = &est.covariance;
        let ev = nalgebra::SVector::<f64, 12>::from_fn(|i, _| e[i]);
        let nees = pc
            .try_inverse()
            .map_or(f64::NAN, |inv| (ev.transpose() * inv * ev)[0]);
        let pa = pc.fixed_view::<3, 3>(3, 3).into_owned();
        let ea = ev.fixed_rows::<3>(3).into_owned();
        let na = pa
            .try_inverse()
            .map_or(f64::NAN, |i| (ea.transpose() * i * ea)[0]);
        let z = |i: usize| e[i] / pc[(i, i)].sqrt();
        let zb = |i: usize, truth: f64| (f.x[i] - truth) / p[(i, i)].sqrt();
        let c = tr.current_at_vehicle;
        let (sp, cp) = tr.vehicle[5].sin_cos();
        let ur = tr.vehicle[6] - (cp * c.x + sp * c.y);
        let (shp, chp) = f.x[5].sin_cos();
        let ur_hat = f.x[6] - (chp * f.x[CURRENT] + shp * f.x[CURRENT + 1]);
        println!(
            "t {t:6.1} NEES {nees:6.2} att {na:6.2} | φ {:+5.2} θ {:+5.2} ψ {:+5.2} u {:+5.2} v {:+5.2} w {:+5.2} q {:+5.2} r {:+5.2} | bθ {:+5.2} bψ {:+5.2} cN {:+5.2} cE {:+5.2} | u_r {:+.3} û_r/σ {:+6.2} σθ {:.2} σψ {:.2} mrad",
            z(3), z(4), z(5), z(6), z(7), z(8), z(10), z(11),
            zb(ATT_BIAS + 1, att[1]), zb(ATT_BIAS + 2, att[2]),
            zb(CURRENT, c.x), zb(CURRENT + 1, c.y),
            ur, ur_hat / relative_surge_sigma(&f.x, &p),
            1e3 * pc[(4, 4)].sqrt(), 1e3 * pc[(5, 5)].sqrt(),
        );
    });
}

/// Prints one run (`SEED`) every `BIN` s (default 10) over `T0`..`T1` s (default 20–300): the
/// 12-D and the position block's NEES, the north/east/down position error (m) and ÷ σ, each
/// buoy's north/east position error (m, filter − truth) and range bias ÷ σ, the range scale
/// s and the surface current ÷ σ, ψ and the AHRS ψ bias ÷ σ, and the vehicle's position
/// error relative to the buoys' mean error (m; what the ranges see) — the runs `PERRUN`
/// lists with the position block high. `SEED=92 cargo test --release -p auvnav-model --test
/// hold_attitude -- --ignored --nocapture hold_position_trace`.
#[test]
#[ignore = "diagnostic: prints one run's position and buoy consistency over time"]
fn hold_position_trace() {
    use auvnav_model::nav::tight::{BUOY, RANGE_SCALE, SURFACE};
    let trace = OneRunTrace::from_env(10.0);
    let (s, cfg) = (&trace.scenario, &trace.cfg);
    support::for_each_converged_mission_step(s, trace.seed, cfg, |t, m| {
        if !trace.due(t) {
            return;
        }
        let est = m.estimate().clone();
        let tr = m.truth().clone();
        let e = error(&tr.vehicle, &est.state);
        let [_, att, _] = m.simulation_mut().sensors().inertial_biases();
        let (rb, ss) = m.simulation_mut().sensors().range_biases();
        let Some(f) = m.navigator().augmented() else {
            return;
        };
        let p = f.covariance();
        let pc = &est.covariance;
        let pp = pc.fixed_view::<3, 3>(0, 0).into_owned();
        let ep = nalgebra::Vector3::new(e[0], e[1], e[2]);
        let np = pp
            .try_inverse()
            .map_or(f64::NAN, |i| (ep.transpose() * i * ep)[0]);
        let ev = nalgebra::SVector::<f64, 12>::from_fn(|i, _| e[i]);
        let nees = pc
            .try_inverse()
            .map_or(f64::NAN, |inv| (ev.transpose() * inv * ev)[0]);
        let z = |i: usize| e[i] / pc[(i, i)].sqrt();
        let zb = |i: usize, truth: f64| (f.x[i] - truth) / p[(i, i)].sqrt();
        let mut eb = [[0.0f64; 2]; 2];
        for (b, row) in eb.iter_mut().enumerate() {
            row[0] = f.x[BUOY + 3 * b] - tr.buoys[b].x;
            row[1] = f.x[BUOY + 3 * b + 1] - tr.buoys[b].y;
        }
        let mean_b = [(eb[0][0] + eb[1][0]) / 2.0, (eb[0][1] + eb[1][1]) / 2.0];
        println!(
            "t {t:5.0} NEES {nees:6.2} pos {np:6.2} | eN {:+.3} eE {:+.3} eD {:+.3} m (z {:+5.2} {:+5.2} {:+5.2}, σN {:.3} σE {:.3}) | b0 {:+.3} {:+.3} b1 {:+.3} {:+.3} m (σ {:.3} {:.3} {:.3} {:.3}) β z {:+5.2} {:+5.2} s z {:+5.2} vs z {:+5.2} {:+5.2} | ψ {:+5.2} bψ {:+5.2} | rel N {:+.3} E {:+.3} | truth bψ {:+.1} mrad β {:+.3} {:+.3} m s {:+.0} ppm",
            e[0], e[1], e[2], z(0), z(1), z(2), pc[(0, 0)].sqrt(), pc[(1, 1)].sqrt(),
            eb[0][0], eb[0][1], eb[1][0], eb[1][1],
            p[(BUOY, BUOY)].sqrt(), p[(BUOY + 1, BUOY + 1)].sqrt(),
            p[(BUOY + 3, BUOY + 3)].sqrt(), p[(BUOY + 4, BUOY + 4)].sqrt(),
            zb(BUOY + 2, rb[0]), zb(BUOY + 5, rb[1]), zb(RANGE_SCALE, ss),
            zb(SURFACE, tr.current.x), zb(SURFACE + 1, tr.current.y),
            z(5), zb(ATT_BIAS + 2, att[2]),
            e[0] - mean_b[0], e[1] - mean_b[1],
            1e3 * att[2], rb[0], rb[1], 1e6 * ss,
        );
    });
}
