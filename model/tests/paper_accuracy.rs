//! The accuracy target on the noiseless paper scenario: the default mode within 2 × the
//! truth's posterior Cramér–Rao bound on every axis after convergence, with its position NEES
//! inside its per-step bounds (the verdict, ≥ 90 % of the steps). `cargo xtask demo` reports
//! the 20-run figures; five seeds keep this quick.

use auvnav_model::mission::{monte_carlo_with, MonteCarloOptions};
use auvnav_model::nav::{FilterMode, NavConfig};
use auvnav_model::scenario::Scenario;

/// Measured on seeds 1–5 (after 20 s): RMSE x/y/z 0.0019/0.0033/0.0006 m against a PCRLB of
/// 0.0023/0.0038/0.0008 m (0.82/0.86/0.76 ×: below the bound within the scatter of five runs,
/// whose errors are dominated by a few slowly varying components; 20 runs give
/// 0.87/0.91/1.02 ×), position NEES inside on 93 % of the steps. With the hand floors the Q
/// had before they were measured (10⁻⁵ on ν, 10⁻⁶ on the position) the 20-run ratio was
/// 3.93/2.48/6.92 ×.
#[test]
fn paper_default_mode_is_within_twice_the_truths_bound() {
    let s = Scenario::paper();
    let tight = NavConfig::both_modes(&s)[0].clone();
    assert_eq!(tight.mode, FilterMode::Tight);
    let options = MonteCarloOptions::default();
    assert!(options.pcrlb);
    let report = monte_carlo_with(&s, &[tight], 5, 1, &options, |_, _| {});
    let m = &report.modes[0];
    let bound = m.pcrlb_position_converged.expect("the PCRLB is computed");
    let rmse = m.rmse_position_converged;
    println!("RMSE {rmse:?} PCRLB {bound:?} NEES3 {:?}", m.nees_position);
    for k in 0..3 {
        assert!(
            rmse[k].is_finite() && rmse[k] <= 2.0 * bound[k],
            "axis {k}: RMSE {} > 2 x PCRLB {}",
            rmse[k],
            bound[k]
        );
    }
    assert!(
        m.nees_position.fraction_inside >= 0.9,
        "{:?}",
        m.nees_position
    );
    assert_eq!(m.divergent_runs, 0);
}

/// A noiseless vehicle in a current at the vehicle (paper.toml with (0.1, 0.05, 0) m/s there):
/// the current states are estimated and the EKF's linearisation of the drag about the
/// uncertain relative velocity is a model error the measured floors do not cover. Measured
/// (20 runs, seeds 1–20, after 20 s): position NEES inside on 28 % of the steps (72 % above)
/// with u, v, w at the floor 10⁻¹³ and the drag linearised at its estimate, 95 % with the
/// estimated current's measured lower bound 10⁻⁶ (RMSE x/y/z 0.0088/0.0091/0.0044 m), and
/// 92.9 % (0.4 % below, 6.7 % above; RMSE 0.0080/0.0083/0.0011 m) with the drag's x|x|
/// statistically linearised and its remainder derived (`nav::process_noise::
/// drag_remainder_psd`, which replaced the bound; this test at 20 runs instead of 5).
#[test]
fn a_noiseless_vehicle_in_a_current_stays_consistent() {
    let mut s = Scenario::paper();
    s.current.at_vehicle = Some([0.1, 0.05, 0.0]);
    let tight = NavConfig::both_modes(&s)[0].clone();
    assert!(tight.current_sigma > 0.0);
    let options = MonteCarloOptions {
        pcrlb: false,
        ..MonteCarloOptions::default()
    };
    let report = monte_carlo_with(&s, &[tight], 5, 1, &options, |_, _| {});
    let m = &report.modes[0];
    println!(
        "RMSE {:?} NEES3 {:?}",
        m.rmse_position_converged, m.nees_position
    );
    assert!(m
        .rmse_position_converged
        .iter()
        .all(|r| r.is_finite() && *r < 0.02));
    assert!(
        m.nees_position.fraction_inside >= 0.8,
        "{:?}",
        m.nees_position
    );
}
