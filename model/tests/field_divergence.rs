//! Divergent field runs: the seeds that diverged in a 1 000-run Monte Carlo, run alone.
//!
//! In each of the four (350, 442, 829, 884) a buoy's first range was a multipath outlier
//! (+4.2 to +4.8 m) fused inside the gate while the buoy's state was no better than its GPS
//! fix; the buoy state went metres off, the correct ranges after it were gated, the surface
//! current followed the buoy with a collapsing variance and both buoy states walked away
//! (40–75 m by t = 75 s), carrying the vehicle out of its bound at 21–81 s.
//! `the_field_seeds_that_diverged_stay_within_the_bound` runs them to the end and checks that
//! none is divergent by the Monte Carlo's rule and that each recovered by one early buoy-state
//! re-initialisation, with no divergence verdict. The ignored tests are the diagnosis tools:
//! the trace, the health events over many seeds, and the default mode's Monte Carlo.
//!
//! `trace_field_seed` (ignored; `SEED=829 cargo test --release -p auvnav-model --test
//! field_divergence -- --ignored --nocapture`) prints what a diagnosis needs: the horizontal
//! error against the truth's bound and the filter's σ, the health verdict, every range with its
//! truth (outlier or not), the filter's predicted range and what the filter did with it.

use auvnav_model::measurement::MeasurementKind;
use auvnav_model::metrics::pcrlb;
use auvnav_model::mission::{
    initial_guess, monte_carlo_with, DivergenceRule, Mission, MissionOptions, MonteCarloOptions,
    EVAL_STEP,
};
use auvnav_model::nav::{tight, Action, NavConfig, Rejection};
use auvnav_model::scenario::Scenario;
use auvnav_model::stepper::Stepper;
use auvnav_model::Channel;
use support::env_or;

mod support;

/// The seeds that diverged at 1 000 runs on main at 13b5632.
const SEEDS: [u64; 4] = [350, 442, 829, 884];

#[test]
fn the_field_seeds_that_diverged_stay_within_the_bound() {
    let s = Scenario::field();
    let cfg = NavConfig::tuned_for(&s);
    let rule = DivergenceRule::default();
    let opts = MissionOptions::estimates_only();
    for seed in SEEDS {
        let bound = pcrlb::along_truth(&s, seed, cfg.init_variance, EVAL_STEP);
        let mut m = Mission::new(&s, seed, &cfg, opts);
        let mut first_reset = None;
        let mut k: u64 = 0;
        while !m.finished() {
            k += 1;
            m.step_to(k as f64 * EVAL_STEP);
            let h = &m.estimate().health;
            if first_reset.is_none() && h.reinitialisations > 0 {
                first_reset = Some(m.time());
            }
            // the divergence verdict never fires: the buoy reset caught the fault first
            assert!(
                !h.diverging,
                "seed {seed} t {}: {:?}",
                m.time(),
                h.divergence
            );
        }
        let summary = m.summary();
        assert!(summary.finite, "seed {seed}: not finite");
        let violation = rule.first_violation(
            m.times(),
            m.horizontal_errors(),
            Some(&bound),
            opts.converged_after,
        );
        assert!(violation.is_none(), "seed {seed} divergent: {violation:?}");
        // one re-initialisation, of the buoy state, within the first 5 s (the outlier is the
        // buoy's first range, at ≈ 1 s; the reset follows its second gated range)
        let h = &m.estimate().health;
        assert_eq!(h.buoy_resets, 1, "seed {seed}");
        assert_eq!(h.divergence_resets, 0, "seed {seed}");
        assert_eq!(summary.reinitialisations, 1, "seed {seed}");
        let t = first_reset.unwrap();
        assert!(t <= 5.0, "seed {seed}: first reset at {t} s");
        println!(
            "seed {seed}: reset at {t:.2} s, max horizontal error after 20 s {:.3} m",
            summary.max_horizontal_error_converged
        );
    }
}

#[test]
#[ignore]
fn trace_field_seed() {
    let seed: u64 = env_or("SEED", 829);
    let from: f64 = env_or("FROM", 0.0);
    let s = Scenario::field();
    let cfg = NavConfig::tuned_for(&s);
    let bound = pcrlb::along_truth(&s, seed, cfg.init_variance, EVAL_STEP);
    let guess = initial_guess(&s.initial_state(), cfg.init_variance, seed);
    let mut st = Stepper::new(&s, seed, &cfg, &guess);
    let rule = DivergenceRule::default();
    let mut k: u64 = 0;
    let mut idx = 0usize;
    let mut events: Vec<String> = Vec::new();
    while !st.finished() {
        k += 1;
        let t = k as f64 * EVAL_STEP;
        events.clear();
        let truth_before = st.truth().clone();
        st.step_to(
            t,
            |_| true,
            |m, r| {
                if let MeasurementKind::BuoyFix { buoy, position } = m.kind {
                    let tb = truth_before.buoys[buoy];
                    let what = match r {
                        Ok(f) => format!("{:?} nis {:.2?}", f.action, f.nis),
                        Err(Rejection::Gated { nis, .. }) => format!("GATED nis {nis:.1}"),
                        Err(e) => format!("ERR {e:?}"),
                    };
                    events.push(format!(
                        "  fix b{buoy} t {:.2} err ({:+.2},{:+.2}) {what}",
                        m.t,
                        position.x - tb.x,
                        position.y - tb.y
                    ));
                    return;
                }
                let MeasurementKind::SlantRange {
                    buoy,
                    range,
                    buoy_position,
                    ..
                } = m.kind
                else {
                    return;
                };
                let tp = truth_before.vehicle.fixed_rows::<3>(0).into_owned();
                let tb = truth_before.buoys[buoy];
                let true_range = (tp - tb).norm();
                let what = match r {
                    Ok(f) if f.action == Action::Reinitialised => {
                        let fx = f.fix.unwrap();
                        format!(
                            "REINIT fix ({:.2},{:.2}) branch {:?} hdop {:.2} truth ({:.2},{:.2})",
                            fx.position.x, fx.position.y, fx.branch, fx.hdop, tp.x, tp.y
                        )
                    }
                    Ok(f) => format!("{:?} nis {:.2?}", f.action, f.nis),
                    Err(Rejection::Gated { nis, .. }) => format!("GATED nis {nis:.1}"),
                    Err(e) => format!("ERR {e:?}"),
                };
                events.push(format!(
                    "  range b{buoy} t {:.2} r {range:.2} true {true_range:.2} (err {:+.2}) bcast-buoy err ({:+.2},{:+.2}) {what}",
                    m.t,
                    range - true_range,
                    buoy_position.x - tb.x,
                    buoy_position.y - tb.y,
                ));
            },
        );
        let truth = st.truth().clone();
        let e = st.estimate();
        let ex = e.state[0] - truth.vehicle[0];
        let ey = e.state[1] - truth.vehicle[1];
        let eh = ex.hypot(ey);
        let sb = bound.horizontal_sigma(idx).unwrap_or(f64::NAN);
        let sf = (e.covariance[(0, 0)] + e.covariance[(1, 1)]).sqrt();
        idx += 1;
        let now = st.time();
        if now < from - 1e-9 {
            continue;
        }
        let over = now >= 20.0 && eh > (rule.k_sigma * sb).min(rule.distance);
        if !events.is_empty() || over {
            let b = &e.biases;
            let berr: Vec<String> = b
                .buoys
                .iter()
                .zip(&truth.buoys)
                .map(|(eb, tb)| match eb {
                    Some(p) => format!("({:+.2},{:+.2})", p.x - tb.x, p.y - tb.y),
                    None => "-".into(),
                })
                .collect();
            let aug = st.navigator().augmented().unwrap();
            let pc = aug.covariance();
            let sd = |i: usize| pc[(i, i)].max(0.0).sqrt();
            let (sf0, bi) = (tight::SURFACE, tight::BUOY);
            println!(
                "      surf ({:+.3},{:+.3}) σ ({:.3},{:.3}) true ({:+.3},{:+.3}) buoyσ ({:.2},{:.2}) ({:.2},{:.2}) fixrej {}",
                aug.x[sf0],
                aug.x[sf0 + 1],
                sd(sf0),
                sd(sf0 + 1),
                truth.current.x,
                truth.current.y,
                sd(bi),
                sd(bi + 1),
                sd(bi + 3),
                sd(bi + 4),
                e.health.rejected_by_channel[Channel::BuoyFix],
            );
            println!(
                "t {now:7.2} err ({ex:+.3},{ey:+.3}) |{eh:.3}| pcrlbσ {sb:.3} lim {:.2} filtσ {sf:.3} nis {:.2} rnis {:.2} div {:?} reinits {} buoyerr {} bias [{:+.3},{:+.3}] s {:+.5}{}",
                (rule.k_sigma * sb).min(rule.distance),
                e.health.windowed_nis,
                e.health.windowed_range_nis,
                e.health.divergence,
                e.health.reinitialisations,
                berr.join(" "),
                b.range_bias[0],
                b.range_bias[1],
                b.range_scale,
                if over { " OVER" } else { "" }
            );
            for ev in &events {
                println!("{ev}");
            }
        }
    }
}

/// Health events over field seeds `FROM_SEED..FROM_SEED+RUNS` (default 1..=200): how often each
/// rule fires on runs that are not divergent (false alarms re-initialise a good filter).
/// `RUNS=200 cargo test --release -p auvnav-model --test field_divergence -- --ignored
/// --nocapture health_events`.
#[test]
#[ignore]
fn health_events_over_field_seeds() {
    let (runs, first): (u64, u64) = (env_or("RUNS", 200), env_or("FROM_SEED", 1));
    let s = Scenario::field();
    let cfg = NavConfig::tuned_for(&s);
    let opts = MissionOptions::estimates_only();
    let (mut buoy, mut flagged, mut resets, mut reinit) = (0u64, 0u64, 0u64, 0u64);
    let mut kinds = std::collections::BTreeMap::<String, u64>::new();
    let started = std::time::Instant::now();
    for seed in first..first + runs {
        let mut m = Mission::new(&s, seed, &cfg, opts);
        let mut was = false;
        let (mut nb, mut nd) = (0u64, 0u64);
        let mut k: u64 = 0;
        while !m.finished() {
            k += 1;
            m.step_to(k as f64 * EVAL_STEP);
            let h = &m.estimate().health;
            if h.buoy_resets > nb || h.divergence_resets > nd {
                println!(
                    "seed {seed} t {:.2}: buoy resets {}, divergence resets {}",
                    m.time(),
                    h.buoy_resets,
                    h.divergence_resets
                );
                (nb, nd) = (h.buoy_resets, h.divergence_resets);
            }
            if h.diverging && !was {
                let kind = format!("{:?}", h.divergence.unwrap())
                    .split([' ', '{'])
                    .next()
                    .unwrap()
                    .to_string();
                *kinds.entry(kind.clone()).or_default() += 1;
                println!("seed {seed}: {kind} at {:.2} s", m.time());
            }
            was = h.diverging;
        }
        let h = &m.estimate().health;
        if h.buoy_resets > 0 {
            println!("seed {seed}: {} buoy resets", h.buoy_resets);
        }
        buoy += h.buoy_resets;
        resets += h.divergence_resets;
        reinit += h.reinitialisations;
        flagged += u64::from(h.divergence_resets > 0);
    }
    println!(
        "{runs} runs from seed {first} in {:.0} s: buoy resets {buoy}, divergence resets {resets} \
         in {flagged} runs, verdicts {kinds:?}, re-initialisations {reinit} (two-circle {})",
        started.elapsed().as_secs_f64(),
        reinit - buoy - resets
    );
}

/// The demo's Monte Carlo of the field scenario in the default mode alone (seeds
/// 1..=RUNS, default 1 000; paper mode left out, which halves the cost):
/// `RUNS=1000 cargo test --release -p auvnav-model --test field_divergence -- --ignored
/// --nocapture field_monte_carlo`. Prints the report `cargo xtask demo` prints for the mode.
/// `SCENARIO=paper|paper-disturbed|survey|field-fleet` runs that shipped scenario instead, and
/// `MISMATCH=fixed|per-seed` sets its `[disturbance.mismatch] draw` (unset: as shipped; the
/// truth's factors the listed ones in every seed, or each seed's own draw from the filter's
/// prior).
#[test]
#[ignore]
fn field_monte_carlo_default_mode() {
    let runs: usize = env_or("RUNS", 1000);
    let s = support::scenario_from_env();
    let cfg = NavConfig::tuned_for(&s);
    let started = std::time::Instant::now();
    let report = monte_carlo_with(
        &s,
        std::slice::from_ref(&cfg),
        runs,
        1,
        &MonteCarloOptions::default(),
        |done, total| {
            if done % 100 == 0 {
                eprintln!(
                    "{done}/{total} runs, {:.0} s",
                    started.elapsed().as_secs_f64()
                );
            }
        },
    );
    println!("{report}");
    let m = report.mode(cfg.mode).unwrap();
    println!(
        "{runs} runs ({:?} mismatch) in {:.0} s wall: divergent {} {:?}; RMSE/PCRLB after 20 s {:?}",
        s.disturbance.mismatch.draw,
        started.elapsed().as_secs_f64(),
        m.divergent_runs,
        m.divergences,
        m.pcrlb_ratio_converged()
    );
}
