//! The attitude's consistency on the field scenario: the gyro's Gauss–Markov bias is not a
//! filter state, so the rate estimate carries it and the attitude integrates it; the derived
//! `q_attitude` (`scenario::tuning::attitude_process_noise`) covers that. With the earlier
//! hand value 10⁻⁶ the heading error was twice its σ (200 runs).

use auvnav_model::metrics::table::error;
use auvnav_model::mission::{Mission, MissionOptions, CONVERGED_AFTER};
use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;

/// RMS error over RMS σ of θ and ψ after convergence, pooled over `runs` seeds from 1.
fn attitude_error_over_sigma(s: &Scenario, cfg: &NavConfig, runs: u64) -> [f64; 2] {
    let (mut e2, mut p) = ([0.0f64; 2], [0.0f64; 2]);
    for seed in 1..=runs {
        let opt = MissionOptions {
            filter_model_bound: false,
            ..MissionOptions::default()
        };
        let mut m = Mission::new(s, seed, cfg, opt);
        let step = opt.step;
        let mut k = (m.time() / step).round() as u64;
        while !m.finished() {
            k += 1;
            m.step_to(k as f64 * step);
            if m.time() < CONVERGED_AFTER {
                continue;
            }
            let est = m.estimate();
            let e = error(&m.truth().vehicle, &est.state);
            for (j, i) in [4, 5].into_iter().enumerate() {
                e2[j] += e[i] * e[i];
                p[j] += est.covariance[(i, i)];
            }
        }
    }
    [(e2[0] / p[0]).sqrt(), (e2[1] / p[1]).sqrt()]
}

#[test]
fn the_derived_attitude_noise_keeps_pitch_and_heading_within_their_sigma() {
    let s = Scenario::field();
    let cfg = NavConfig::both_modes(&s)[0].clone();
    let derived = attitude_error_over_sigma(&s, &cfg, 8);
    let hand = NavConfig {
        q_attitude: 1e-6,
        ..cfg
    };
    let before = attitude_error_over_sigma(&s, &hand, 8);
    println!("θ, ψ error / σ: derived {derived:?}, q_attitude 1e-6 {before:?}");
    // measured on these 8 seeds: derived 0.92 / 1.04, hand value 1.26 / 1.61 (200 runs:
    // 0.81 / 0.91 against 1.61 / 2.04)
    assert!(derived.iter().all(|r| *r < 1.2), "{derived:?}");
    assert!(
        before[1] > 1.4 && before[1] > 1.3 * derived[1],
        "{before:?}"
    );
}
