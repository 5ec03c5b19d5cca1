//! A diagnostic harness (ignored): the default mode's error over its σ per navigation state
//! after convergence, pooled over seeded runs — which states make the 12-D NEES leave its
//! bounds. `SCENARIO=field|paper-disturbed|survey RUNS=8 cargo test --release -p auvnav-model
//! --test field_state_consistency -- --ignored --nocapture`.

mod support;

use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;

fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Prints RMS error ÷ RMS σ of each of the 12 states of eq. (6) after convergence, split
/// into the transit (t < 80 s) and the rest, and the mean 12-D NEES.
#[test]
#[ignore = "diagnostic: prints per-state consistency"]
fn per_state_error_over_sigma() {
    let runs: u64 = env_or("RUNS", 8);
    let s = match env_or("SCENARIO", String::from("field")).as_str() {
        "paper-disturbed" => Scenario::paper_disturbed(),
        "survey" => Scenario::survey(),
        _ => Scenario::field(),
    };
    let cfg = NavConfig::both_modes(&s)[0].clone();
    let edges = [20.0, 40.0, 60.0, 80.0, 150.0, 1e9];
    let w = edges.len() - 1;
    let (mut e2, mut p) = (vec![[0.0f64; 12]; w], vec![[0.0f64; 12]; w]);
    let (mut nees, mut n) = (vec![0.0; w], vec![0usize; w]);
    for seed in 1..=runs {
        support::for_each_converged_step(&s, seed, &cfg, |t, e, est| {
            let part = (0..w).find(|&k| t < edges[k + 1]).unwrap_or(w - 1);
            for i in 0..12 {
                e2[part][i] += e[i] * e[i];
                p[part][i] += est.covariance[(i, i)];
            }
            if let Some(inv) = est.covariance.try_inverse() {
                let ev = nalgebra::SVector::<f64, 12>::from_fn(|i, _| e[i]);
                nees[part] += (ev.transpose() * inv * ev)[0];
                n[part] += 1;
            }
        });
    }
    let names = [
        "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
    ];
    for part in 0..w {
        let r: Vec<String> = (0..12)
            .map(|i| format!("{} {:.2}", names[i], (e2[part][i] / p[part][i]).sqrt()))
            .collect();
        println!(
            "{:>4}-{:<4} s: NEES {:5.2}  {}",
            edges[part],
            edges[part + 1].min(9999.0),
            nees[part] / n[part].max(1) as f64,
            r.join(" ")
        );
    }
}
