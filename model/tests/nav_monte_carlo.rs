//! Seeded Monte Carlo accuracy and consistency of the navigator on the shipped scenarios
//! (few runs, to stay quick; `cargo xtask demo` reports the 20-run figures).

use auvnav_model::mission::monte_carlo;
use auvnav_model::nav::{FilterMode, NavConfig};
use auvnav_model::scenario::Scenario;

const RUNS: usize = 5;

#[test]
fn paper_scenario_default_mode_meets_the_targets_and_paper_mode_runs() {
    let s = Scenario::paper();
    let report = monte_carlo(&s, &NavConfig::both_modes(&s), RUNS, 100, false, |_, _| {});
    println!("{report}");
    let tight = report.mode(FilterMode::Tight).unwrap();
    assert_eq!(tight.finite_runs, RUNS);
    for k in 0..3 {
        // at most the paper's published RMSE on every axis
        assert!(
            tight.table.rmse_eta[k] <= report.paper_rmse_position[k],
            "axis {k}: {} > paper {}",
            tight.table.rmse_eta[k],
            report.paper_rmse_position[k]
        );
    }
    for k in 0..2 {
        // at most 1.5× the filter-model bound per horizontal axis
        assert!(
            tight.table.rmse_eta[k] <= 1.5 * tight.filter_model_bound_position[k],
            "axis {k}: RMSE {} vs filter-model bound {}",
            tight.table.rmse_eta[k],
            tight.filter_model_bound_position[k]
        );
        // and never below it by more than Monte Carlo scatter could explain
        assert!(tight.table.rmse_eta[k] >= 0.5 * tight.filter_model_bound_position[k]);
    }
    // consistent: the run-averaged position NEES inside its two-sided 95 % bounds
    let c = &tight.nees_position;
    assert!(
        c.inside,
        "NEES {} outside [{}, {}]",
        c.mean, c.bounds[0], c.bounds[1]
    );
    assert_eq!(tight.rejections.refused, 0);
    // every channel's NIS inside its per-step bounds after convergence (measured 93–95 % of
    // the steps on these seeds; the angular rates 95 %: with the hand-set q_rate = 1e-3, 76 %,
    // 24 % below: the predicted part of S was as large as R)
    for c in &tight.nis {
        assert!(
            c.converged.fraction_inside >= 0.9,
            "{:?}: {:?}",
            c.channel,
            c.converged
        );
    }

    let paper = report.mode(FilterMode::Paper).unwrap();
    assert_eq!(paper.finite_runs, RUNS);
    // Q = 0: the covariance of the stable attitude/rate dynamics collapses (P ← ΦPΦᵀ with
    // |Φ| < 1 and nothing added), so the 12-D NEES is far above its upper bound ...
    assert!(
        paper.nees_full.mean > 100.0 * paper.nees_full.bounds[1],
        "{:?}",
        paper.nees_full
    );
    // ... while R of eq. (37) (0.8 m² on a centimetre-accurate fix) makes the position NEES
    // fall below its lower bound: the paper's tuning is inconsistent in both directions
    assert!(
        paper.nees_position.mean < paper.nees_position.bounds[0],
        "{:?}",
        paper.nees_position
    );
}

#[test]
fn field_scenario_survives_buoy_loss_outliers_and_bias() {
    let s = Scenario::field();
    let cfgs = NavConfig::both_modes(&s);
    let report = monte_carlo(&s, &cfgs[..1], 3, 200, false, |_, _| {});
    println!("{report}");
    let tight = report.mode(FilterMode::Tight).unwrap();
    assert_eq!(tight.finite_runs, 3, "NaN or infinity in a field run");
    // no divergence: the horizontal error stays within a few metres everywhere
    assert!(
        tight.max_horizontal_error < 5.0,
        "{}",
        tight.max_horizontal_error
    );
    let h = (tight.table.rmse_eta[0].powi(2) + tight.table.rmse_eta[1].powi(2)).sqrt();
    println!("field: horizontal RMSE {h:.3} m");
    assert!(h < 2.0, "horizontal RMSE {h}");
    // outliers were gated, never fused silently
    assert!(tight.rejections.gated > 0);
}
