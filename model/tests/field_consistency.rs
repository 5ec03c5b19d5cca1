//! The default mode's gyro channel on the field scenario: with the gyro (angular-rate) bias
//! as three filter states (`nav::tight`, N = 32) the rate NIS is inside its per-step bounds
//! on at least 90 % of the steps after convergence (the verdict of
//! `metrics::consistency`), over a short seeded Monte Carlo. Before the states, the bias's
//! variance was added to the rate R as white noise: the rate estimate carried the bias and the
//! NIS fell below its bounds (see the figures in the test's doc).

use auvnav_model::metrics::ChannelNis;
use auvnav_model::mission::{monte_carlo_with, ModeReport, MonteCarloOptions, MonteCarloReport};
use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;
use auvnav_model::Channel;

/// Runs of the Monte Carlo (seeds 1..=RUNS) and the mission length, s: enough steps after
/// the 20 s convergence time for the verdict, short enough for the test suite.
const RUNS: usize = 20;
const DURATION: f64 = 120.0;

/// The short seeded field Monte Carlo both tests read (seeds 1..=RUNS, DURATION s, default
/// mode as `tuned_for` gives it, no PCRLB).
fn short_field_run() -> MonteCarloReport {
    let mut s = Scenario::field();
    s.duration = DURATION;
    let cfg = NavConfig::tuned_for(&s);
    assert!(
        cfg.command_noise.enabled,
        "field's tuning has thruster codes to use"
    );
    let options = MonteCarloOptions {
        pcrlb: false,
        ..MonteCarloOptions::default()
    };
    monte_carlo_with(&s, &[cfg], RUNS, 1, &options, |_, _| {})
}

/// The angular-rate channel's NIS verdicts of a mode's report.
fn rate_nis(m: &ModeReport) -> &ChannelNis {
    m.nis
        .iter()
        .find(|c| c.channel == Channel::AngularRate)
        .expect("the gyro is fused")
}

/// Measured (seeds 1–20, field.toml cut to 120 s, after 20 s): the rate NIS inside on 92 % of
/// the steps (7 % below), 12-D NEES 12 %, position NEES 93 %; without the states (the rate
/// row without its bias column, the bias variance added to R, q_attitude the lag-covering
/// PSD of the bias it then needed) 84 % (16 % below), 12-D NEES 1.9 %. With the model-mismatch
/// factors as states (`nav::mismatch`, N = 37): rate NIS 95 % inside, 12-D NEES 38 % (mean
/// 9.85 of 12), position NEES 89 %. The 200-run figures are in `scenario::tuning`
/// (`tuned_for`), `nav::tight` and the model README.
#[test]
fn field_rate_nis_is_inside_its_bounds_with_the_gyro_bias_states() {
    let report = short_field_run();
    let m = &report.modes[0];
    let rate = rate_nis(m);
    println!(
        "rate NIS {:?}\nposition NEES {:?}\n12-D NEES {:?}",
        rate.converged, m.nees_position, m.nees_full
    );
    assert_eq!(m.divergent_runs, 0);
    assert!(
        rate.converged.fraction_inside >= 0.9,
        "{:?}",
        rate.converged
    );
}

/// The process noise from the commanded thrust (`nav::process_noise`): on the same short
/// field runs the rate NIS's and the 12-D NEES's means per step move from below their
/// bounds toward them. Measured (seeds 1–20, 120 s, after 20 s, with the vertical-current
/// state): rate NIS mean 2.697 of 3 with the constant full-thrust Q
/// (`command_noise.enabled = false`), 2.929 with the per-step Q; 12-D NEES mean 7.73 and 8.71
/// of 12 (inside on 0 % and 16 % of the steps). The thresholds sit between the two. With the
/// mismatch factors as states (and the lag term of their remainder): rate NIS mean 2.980,
/// 12-D NEES 9.85 (38 % inside).
#[test]
fn the_commanded_process_noise_brings_the_rate_nis_and_the_full_nees_up() {
    let report = short_field_run();
    let m = &report.modes[0];
    let rate = rate_nis(m);
    println!("rate NIS {:?}\n12-D NEES {:?}", rate.converged, m.nees_full);
    assert_eq!(m.divergent_runs, 0);
    assert!(rate.converged.mean > 2.81, "{:?}", rate.converged);
    assert!(m.nees_full.mean > 8.2, "{:?}", m.nees_full);
}
