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
//! (`nav::tight::fin_remainder`), correlated over the horizontal gust's τ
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
//! force as a static offset (`fin_remainder`'s docs). With κ = τ on the pitch row too, θ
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
//! on the yaw row (`nav::tight::fin_remainder`, κ = τ = 30 s there, no restoring): printed
//! along seed 1's hold its PSD on r is 10⁻⁶–6·10⁻⁵ rad²/s³ against 6·10⁻⁹ of everything else
//! on r, and P_rr rises 2·10⁻⁷ → 5·10⁻⁶ rad²/s² with it. κ = τ is the white equivalent at
//! low frequency, right for what integrates r (ψ), but r itself is damped (λ_r ≈ 0.40 s⁻¹ in
//! the hold, F's diagonal) and answers a force correlated over τ ≫ 1/λ_r quasi-statically,
//! Var r = v/λ², where the white equivalent gives τ·v/(2λ): τλ/2 ≈ 6 times more. One white
//! noise cannot give both r and ψ their variance: `FIN_TAU` (a local harness knob, not kept)
//! 12 s gives r 0.80 / 0.76, ψ 0.93 / 0.95; the remainder off r 1.17 / 1.21 but ψ 1.16 /
//! 2.12 (main 61809b1, 60 runs). The model that fits is the remainder as a coloured state (a
//! Gauss–Markov shaping state driving ν through g): not done (a state-layout change).

use auvnav_model::metrics::table::error;
use auvnav_model::mission::{Mission, MissionOptions, CONVERGED_AFTER};
use auvnav_model::nav::tight::{ATT_BIAS, CURRENT, GYRO_BIAS, VERTICAL_CURRENT};
use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;
use auvnav_model::sim::truth_params;

fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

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
        let cfg = NavConfig::both_modes(&s)[0].clone();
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
