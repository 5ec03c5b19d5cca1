//! The attitude's consistency on the field scenario: the gyro's Gauss–Markov bias is a
//! filter state (`nav::tight`, N = 32), so the rate estimate is unbiased and the attitude,
//! whose kinematics (eq. 2) are exact, needs only the floor of process noise. With the bias
//! unmodelled (its states pinned, its variance added to the rate R as white noise, as before
//! the states) the rate estimate carries the bias, the attitude integrates it, and the pitch
//! and heading errors leave their σ.

mod support;

use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;

/// RMS error over RMS σ of θ and ψ after convergence, pooled over `runs` seeds from 1.
fn attitude_error_over_sigma(s: &Scenario, cfg: &NavConfig, runs: u64) -> [f64; 2] {
    let (mut e2, mut p) = ([0.0f64; 2], [0.0f64; 2]);
    for seed in 1..=runs {
        support::for_each_converged_step(s, seed, cfg, |_, e, est| {
            for (j, i) in [4, 5].into_iter().enumerate() {
                e2[j] += e[i] * e[i];
                p[j] += est.covariance[(i, i)];
            }
        });
    }
    [(e2[0] / p[0]).sqrt(), (e2[1] / p[1]).sqrt()]
}

#[test]
fn the_gyro_bias_states_keep_pitch_and_heading_within_their_sigma() {
    let s = Scenario::field();
    let cfg = NavConfig::both_modes(&s)[0].clone();
    assert!(cfg.rate_bias_sigma > 0.0);
    let with = attitude_error_over_sigma(&s, &cfg, 8);
    // the bias unmodelled: states pinned (σ 0), its variance white in R, as before the states
    let pinned = NavConfig {
        rate_bias_sigma: 0.0,
        sigma_rate: cfg.sigma_rate.hypot(cfg.rate_bias_sigma),
        ..cfg
    };
    let without = attitude_error_over_sigma(&s, &pinned, 8);
    println!("θ, ψ error / σ: with the gyro-bias states {with:?}, without {without:?}");
    // measured on these 8 seeds: with 1.11 / 1.11, without 3.69 / 3.36 (200 runs: with
    // 0.96 / 0.98)
    assert!(with.iter().all(|r| *r < 1.2), "{with:?}");
    assert!(
        without[1] > 1.4 && without[1] > 1.3 * with[1],
        "{without:?}"
    );
}
