//! The default mode's vertical-current state (`nav::tight::VERTICAL_CURRENT`) on a vehicle
//! whose only disturbance is a vertical gust: the paper scenario (exact vehicle model, no
//! thrust noise, still water) plus `[disturbance.gust]` σ_v = 0.01 m/s, τ_v = 10 s. With the
//! state (the tuning `NavConfig::tuned_for` derives: σ, τ of the gust, no white gust term on
//! w) the depth error is smaller than with the filter before it, which covered the gust with
//! white process noise 2σ²/τ on w (heave at least the surge's), and the position NEES stays
//! inside its bounds: a water velocity that moves w, u and q in proportion to the speed is
//! not white noise on w.

use auvnav_model::mission::{monte_carlo_with, MonteCarloOptions};
use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;

/// Runs (seeds 1..=RUNS) and mission length, s: the dive and the start of the hold.
const RUNS: usize = 6;
const DURATION: f64 = 120.0;

fn heave_only() -> Scenario {
    let mut s = Scenario::paper();
    s.duration = DURATION;
    s.disturbance.gust.sigma_vertical = 0.01;
    s.disturbance.gust.tau_vertical = 10.0;
    s
}

/// The tuning before the state: the state off, the gust as white noise 2σ²/τ on w and, with
/// the paper DVL's missing w, heave at least the surge's q (what `body_process_noise` did).
fn without_state(s: &Scenario) -> NavConfig {
    let mut c = NavConfig::tuned_for(s);
    c.vertical_current_sigma = 0.0;
    let g = &s.disturbance.gust;
    let (mut q1, _) = c.body_process_noise();
    q1[2] += 2.0 * g.sigma_vertical.powi(2) / g.tau_vertical;
    if !s.sensors.dvl.heave {
        q1[2] = q1[2].max(q1[0]);
    }
    let top = q1.iter().copied().fold(0.0, f64::max);
    c.q_velocity = top;
    c.q_velocity_axes = q1.map(|q| q / top);
    c
}

#[test]
fn the_vertical_current_state_carries_a_vertical_gust() {
    let s = heave_only();
    let with = NavConfig::tuned_for(&s);
    assert_eq!(
        (with.vertical_current_sigma, with.vertical_current_tau),
        (0.01, 10.0)
    );
    // no white gust term on w: the exact model's floor, as on u
    let q = with.body_process_noise().0;
    assert!(
        q[2] == q[0] && q[2] < 1e-3 * 2.0 * 0.01f64.powi(2) / 10.0,
        "{q:?}"
    );
    let without = without_state(&s);
    let options = MonteCarloOptions {
        pcrlb: false,
        ..MonteCarloOptions::default()
    };
    let run = |c: &NavConfig| {
        let r = monte_carlo_with(&s, std::slice::from_ref(c), RUNS, 1, &options, |_, _| {});
        r.modes[0].clone()
    };
    let (a, b) = (run(&with), run(&without));
    println!(
        "with the state: RMSE {:?} m, position NEES {:?}\nwithout: RMSE {:?} m, position NEES {:?}",
        a.rmse_position_converged, a.nees_position, b.rmse_position_converged, b.nees_position
    );
    assert_eq!((a.divergent_runs, b.divergent_runs), (0, 0));
    let (za, zb) = (a.rmse_position_converged[2], b.rmse_position_converged[2]);
    assert!(za < 0.8 * zb, "z RMSE {za} with the state, {zb} without");
    assert!(
        a.nees_position.fraction_inside >= 0.9,
        "{:?}",
        a.nees_position
    );
}

/// The measurement behind dropping the "heave ≥ surge" rule with the state (ignored; a
/// harness): `SCENARIO=paper-disturbed|field|survey|paper RUNS=20 VARIANT=rule|off cargo test
/// --release -p auvnav-model --test vertical_current -- --ignored --nocapture variants`.
/// `rule`: the state on and heave's q at least the surge's (the rule the state replaced);
/// `off`: the tuning before the state ([`without_state`]); anything else the shipped tuning.
/// Prints the report `field_monte_carlo_default_mode` prints.
#[test]
#[ignore]
fn variants() {
    let env = |k: &str, d: &str| std::env::var(k).unwrap_or_else(|_| d.to_string());
    let runs: usize = env("RUNS", "20").parse().unwrap_or(20);
    let s = match env("SCENARIO", "paper-disturbed").as_str() {
        "paper" => Scenario::paper(),
        "field" => Scenario::field(),
        "survey" => Scenario::survey(),
        _ => Scenario::paper_disturbed(),
    };
    let mut cfg = NavConfig::tuned_for(&s);
    match env("VARIANT", "").as_str() {
        "off" => cfg = without_state(&s),
        "rule" => {
            let (mut q1, _) = cfg.body_process_noise();
            q1[2] = q1[2].max(q1[0]);
            let top = q1.iter().copied().fold(0.0, f64::max);
            cfg.q_velocity = top;
            cfg.q_velocity_axes = q1.map(|q| q / top);
        }
        _ => {}
    }
    println!(
        "vertical current σ {} τ {}, q on u, v, w {:?}",
        cfg.vertical_current_sigma,
        cfg.vertical_current_tau,
        cfg.body_process_noise().0
    );
    let r = monte_carlo_with(
        &s,
        std::slice::from_ref(&cfg),
        runs,
        1,
        &MonteCarloOptions::default(),
        |_, _| {},
    );
    println!("{r}");
    println!(
        "RMSE/PCRLB after 20 s {:?}",
        r.modes[0].pcrlb_ratio_converged()
    );
}
