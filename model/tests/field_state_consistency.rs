//! A diagnostic harness (ignored): the default mode's error over its σ per navigation state
//! after convergence, pooled over seeded runs — which states make the 12-D NEES leave its
//! bounds. `SCENARIO=field|paper-disturbed|survey RUNS=8 cargo test --release -p auvnav-model
//! --test field_state_consistency -- --ignored --nocapture`.

mod support;

use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;

fn env_f64(key: &str) -> Option<f64> {
    std::env::var(key).ok().and_then(|v| v.parse().ok())
}

fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Prints RMS error ÷ RMS σ of each of the 12 states of eq. (6) after convergence, split
/// into the transit (t < 80 s) and the rest, and the mean 12-D NEES. Experiment knobs (none
/// set: the scenario as tuned): `TRUTH=no-mismatch|no-gust|no-thrust|thrust-only|none`
/// removes disturbances from the truth, `TUNE=truth` tunes the filter for that truth instead
/// of the scenario's; `LAG=s` scales the lag term's PSD on every axis, `LOWER=q` replaces the
/// estimated current's lower bound on u, v, w, `CUR_SIGMA`, `CUR_TAU`, `SURF_SIGMA` the
/// current's and the surface current's Gauss–Markov σ, τ.
#[test]
#[ignore = "diagnostic: prints per-state consistency"]
fn per_state_error_over_sigma() {
    let runs: u64 = env_or("RUNS", 8);
    let s = match env_or("SCENARIO", String::from("field")).as_str() {
        "paper-disturbed" => Scenario::paper_disturbed(),
        "survey" => Scenario::survey(),
        _ => Scenario::field(),
    };
    // TRUTH=… removes a disturbance from the truth (as `roll_budget`); TUNE=truth tunes the
    // filter for that truth instead of the scenario's
    let mut s = s;
    let tuned_for_scenario = NavConfig::both_modes(&s)[0].clone();
    match env_or("TRUTH", String::new()).as_str() {
        "no-mismatch" => s.disturbance.mismatch = Default::default(),
        "no-gust" => s.disturbance.gust = Default::default(),
        "no-thrust" => s.disturbance.thrust = Default::default(),
        "thrust-only" => {
            s.disturbance.mismatch = Default::default();
            s.disturbance.gust = Default::default();
        }
        "none" => s.disturbance = Default::default(),
        _ => {}
    }
    let mut cfg = if env_or("TUNE", String::new()) == "truth" {
        NavConfig::both_modes(&s)[0].clone()
    } else {
        tuned_for_scenario
    };
    // experiment knobs (diagnostic): LAG scales the lag term's PSD on every axis, LOWER
    // replaces the lower bound on u, v, w
    let lag: f64 = env_or("LAG", 1.0);
    for c in &mut cfg.command_noise.lag_measurement_cbrt {
        *c *= lag;
    }
    if let Some(l) = env_f64("LOWER") {
        for v in &mut cfg.command_noise.lower[..3] {
            *v = l;
        }
    }
    if let Some(v) = env_f64("CUR_SIGMA") {
        cfg.current_sigma = v;
    }
    if let Some(v) = env_f64("CUR_TAU") {
        cfg.current_tau = v;
    }
    if let Some(v) = env_f64("RESIDUAL") {
        if let Some(r) = &mut cfg.command_noise.mismatch_residual {
            for x in r.iter_mut() {
                *x *= v;
            }
        }
    }
    if let Some(v) = env_f64("SURF_SIGMA") {
        cfg.surface_current_sigma = v;
    }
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

/// Prints, per window after convergence, roll's budget: RMS error ÷ RMS σ of φ, the AHRS
/// roll bias b_φ, their sum φ + b_φ (what the AHRS reads), p, the gyro's p bias b_p and
/// p + b_p (what the gyro reads), and the correlation of the φ and b_φ errors against the
/// filter's own, and the RMS of the truth's φ and p and of the estimate's p. `TRUTH=` runs
/// the truth without a disturbance (`no-mismatch`, `no-damping`, `no-mass`, `no-gust`,
/// `no-thrust`, `thrust-only`) under the scenario's tuning. `SCENARIO=… RUNS=20 cargo test
/// --release -p auvnav-model --test field_state_consistency -- --ignored --nocapture
/// roll_budget`.
#[test]
#[ignore = "diagnostic: prints roll's error budget"]
fn roll_budget() {
    use auvnav_model::nav::tight::{ATT_BIAS, GYRO_BIAS};
    let runs: u64 = env_or("RUNS", 8);
    let s = match env_or("SCENARIO", String::from("field")).as_str() {
        "paper-disturbed" => Scenario::paper_disturbed(),
        "survey" => Scenario::survey(),
        _ => Scenario::field(),
    };
    let cfg = NavConfig::both_modes(&s)[0].clone();
    // TRUTH=… runs the truth with one disturbance removed (the filter keeps the tuning)
    let mut s = s;
    match env_or("TRUTH", String::new()).as_str() {
        "no-mismatch" => s.disturbance.mismatch = Default::default(),
        "no-gust" => s.disturbance.gust = Default::default(),
        "no-thrust" => s.disturbance.thrust = Default::default(),
        "no-damping" => s.disturbance.mismatch.damping = 1.0,
        "thrust-only" => {
            s.disturbance.mismatch = Default::default();
            s.disturbance.gust = Default::default();
        }
        "no-mass" => {
            s.disturbance.mismatch.mass = 1.0;
            s.disturbance.mismatch.added_mass = 1.0;
        }
        _ => {}
    }
    let edges = [20.0, 80.0, 150.0, 1e9];
    let w = edges.len() - 1;
    // per window: [e², σ²] of φ, b_φ, φ+b_φ, p, b_p, p+b_p; and Σ e_φ e_b, Σ P_φb
    let mut acc = vec![[[0.0f64; 2]; 6]; w];
    let mut cross = vec![[0.0f64; 2]; w];
    let mut cnt = vec![0usize; w];
    // Σ of the truth's φ², p² and the estimate's p̂²
    let mut truth2 = vec![[0.0f64; 3]; w];
    for seed in 1..=runs {
        support::for_each_converged_mission_step(&s, seed, &cfg, |t, m| {
            let Some(f) = m.navigator().augmented() else {
                return;
            };
            let (x, p) = (f.x, f.covariance());
            let truth = m.truth().vehicle;
            let [_, att, gyro] = m.simulation_mut().sensors().inertial_biases();
            let part = (0..w).find(|&j| t < edges[j + 1]).unwrap_or(w - 1);
            let e_phi = auvnav_model::angle::wrap_pi(x[3] - truth[3]);
            let e_b = x[ATT_BIAS] - att[0];
            let e_p = x[9] - truth[9];
            let e_g = x[GYRO_BIAS] - gyro[0];
            let (a, b, c, d) = (3, ATT_BIAS, 9, GYRO_BIAS);
            let rows = [
                (e_phi, p[(a, a)]),
                (e_b, p[(b, b)]),
                (e_phi + e_b, p[(a, a)] + p[(b, b)] + 2.0 * p[(a, b)]),
                (e_p, p[(c, c)]),
                (e_g, p[(d, d)]),
                (e_p + e_g, p[(c, c)] + p[(d, d)] + 2.0 * p[(c, d)]),
            ];
            for (slot, (e, v)) in acc[part].iter_mut().zip(rows) {
                slot[0] += e * e;
                slot[1] += v;
            }
            truth2[part][0] += truth[3] * truth[3];
            truth2[part][1] += truth[9] * truth[9];
            truth2[part][2] += x[9] * x[9];
            cross[part][0] += e_phi * e_b;
            cross[part][1] += p[(a, b)];
            cnt[part] += 1;
        });
    }
    let names = ["phi", "b_phi", "phi+b", "p", "b_p", "p+b_p"];
    for part in 0..w {
        let r: Vec<String> = (0..6)
            .map(|i| {
                let [e2, v] = acc[part][i];
                let n = cnt[part].max(1) as f64;
                format!(
                    "{} {:.2} (σ {:.2e})",
                    names[i],
                    (e2 / v).sqrt(),
                    (v / n).sqrt()
                )
            })
            .collect();
        let [e2p, vp] = acc[part][0];
        let [e2b, vb] = acc[part][1];
        let corr_e = cross[part][0] / (e2p * e2b).sqrt();
        let corr_p = cross[part][1] / (vp * vb).sqrt();
        let n = cnt[part].max(1) as f64;
        println!(
            "{:>4}-{:<4} s: {}; corr(e_phi, e_b) {:.2} vs filter's {:.2}; RMS truth φ {:.2e} p {:.2e}, estimate p {:.2e}",
            edges[part],
            edges[part + 1].min(9999.0),
            r.join(" "),
            corr_e,
            corr_p,
            (truth2[part][0] / n).sqrt(),
            (truth2[part][1] / n).sqrt(),
            (truth2[part][2] / n).sqrt(),
        );
    }
}

/// Prints the process noise the filter puts on each axis of ν against the truth's
/// own disturbance of that rate, along field.toml's mission: the filter's one-step Heun
/// prediction from the true state (the truth's current at the vehicle, the codes the truth
/// holds) against the truth's RK4, the residual's white-equivalent PSD (variance of its sum
/// over blocks of n steps, per second), raw and after the mismatch factors' first-order
/// model at the truth's values (what the factor states leave to white noise); beside it the
/// filter's PSD (`ProcessNoise::body_psd`) split into its floor, thrust noise and lag term
/// (the lag column is the rest: lag term and lower bound). On every axis of ν (u, v, w, p,
/// q, r); the factors' model also to all orders (M/M_t × J δk, `MismatchColumns::all_orders`
/// at the truth's factors). Per disturbance alone (`thrust`, `gust`, `mismatch`) and all
/// together; `FROM`, `TO` (s) select a window. The filter's thrust noise here is at the
/// commanded force (no factor estimate given).
/// `cargo test --release -p auvnav-model --test field_state_consistency -- --ignored
/// --nocapture rate_noise_budget`.
#[test]
#[ignore = "diagnostic: prints the rates' process noise against the truth's"]
fn rate_noise_budget() {
    use auvnav_model::nav::process::Process;
    use auvnav_model::nav::ProcessKind;
    let base = Scenario::field();
    let t_from: f64 = env_or("FROM", 20.0);
    let t_to: f64 = env_or("TO", 1e9);
    for variant in ["all", "thrust", "gust", "mismatch"] {
        let mut s = base.clone();
        if variant != "all" {
            if variant != "thrust" {
                s.disturbance.thrust = Default::default();
            }
            if variant != "gust" {
                s.disturbance.gust = Default::default();
            }
            if variant != "mismatch" {
                s.disturbance.mismatch = Default::default();
            }
        }
        // the filter's tuning is field.toml's in every variant: its Q against each part
        let cfg = NavConfig::both_modes(&base)[0].clone();
        let cn = &cfg.command_noise;
        let mut process = Process::new(
            auvnav_model::vehicle::Vehicle::new(s.vehicle.clone()),
            ProcessKind::Vehicle,
            0.1,
        )
        .with_command_noise(cn);
        let dk = nalgebra::Vector4::from(s.disturbance.mismatch.deviations());
        // the factors' term to all orders for a diagonal M: M/M_t × J δk per axis
        let m_model = auvnav_model::vehicle::Vehicle::new(s.vehicle.clone()).mass_matrix;
        let m_truth = auvnav_model::vehicle::Vehicle::new(auvnav_model::sim::truth_params(
            &s.vehicle,
            &s.disturbance.mismatch,
        ))
        .mass_matrix;
        let ratio: [f64; 6] = std::array::from_fn(|i| m_model[(i, i)] / m_truth[(i, i)]);
        let mut exact = Vec::new();
        // the filter's Heun step with the truth's own parameters: what is left is the
        // integrator and the inputs, not the factors
        let mut with_truth_params = Process::new(
            auvnav_model::vehicle::Vehicle::new(auvnav_model::sim::truth_params(
                &s.vehicle,
                &s.disturbance.mismatch,
            )),
            ProcessKind::Vehicle,
            0.1,
        );
        let mut own = Vec::new();
        let mut sim = auvnav_model::sim::Simulation::new(&s, 1);
        let h = 0.02;
        let (mut buf, mut k) = (Vec::new(), 0u64);
        let (mut raw, mut left) = (Vec::new(), Vec::new());
        let mut q_sum = [[0.0f64; 3]; 6]; // per axis of ν: [total, thrust, lag]
        while !sim.finished() {
            let (x, codes, c) = {
                let t = sim.truth();
                (t.vehicle, t.codes, t.current_at_vehicle)
            };
            k += 1;
            buf.clear();
            sim.advance(k as f64 * h, &mut buf);
            let t = k as f64 * h;
            let tau = process.command(&codes);
            let f = process.jacobian(&x, &tau, &c, h, true);
            let next = process.propagate(&x, &tau, &c, h);
            let q = process.body_noise(&cfg, &f, &x, &next, &c, h);
            let j = process.mismatch_columns(&f, &x, &next, &tau, &c, h);
            let corr = j * dk * h;
            let tau_t = with_truth_params.command(&codes);
            let next_t = with_truth_params.propagate(&x, &tau_t, &c, h);
            if t < t_from || t >= t_to {
                continue;
            }
            let truth = sim.truth().vehicle;
            let thrust = process.noise().thrust_psd();
            let r: [f64; 6] = std::array::from_fn(|i| truth[6 + i] - next[6 + i]);
            raw.push(r);
            own.push(std::array::from_fn::<f64, 6, _>(|i| {
                truth[6 + i] - next_t[6 + i]
            }));
            left.push(std::array::from_fn::<f64, 6, _>(|i| r[i] - corr[i]));
            // the factors' term to all orders with its carry through the Heun step
            // (`nav::mismatch::heun_increment`)
            let rate = nalgebra::Vector6::from_fn(|i, _| ratio[i] * corr[i] / h);
            let inc = auvnav_model::nav::mismatch::heun_increment(&f, &rate, h);
            exact.push(std::array::from_fn::<f64, 6, _>(|i| r[i] - inc[6 + i]));
            for i in 0..6 {
                q_sum[i][0] += q[i];
                q_sum[i][1] += thrust[i];
                q_sum[i][2] += q[i] - thrust[i] - cn.base[i];
            }
        }
        let n = raw.len() as f64;
        let psd = |v: &[[f64; 6]], block: usize, i: usize| {
            let sums: Vec<f64> = v
                .chunks_exact(block)
                .map(|c| c.iter().map(|r| r[i]).sum::<f64>())
                .collect();
            let mean = sums.iter().sum::<f64>() / sums.len() as f64;
            let var = sums.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / sums.len() as f64;
            (var / (block as f64 * h), mean / (block as f64 * h))
        };
        for (i, name) in ["u", "v", "w", "p", "q", "r"].iter().enumerate() {
            let blocks = [1usize, 5, 25, 100, 500];
            let fmt = |v: &[[f64; 6]]| {
                blocks
                    .iter()
                    .map(|&b| {
                        let (p, mean) = psd(v, b, i);
                        format!("{p:.1e}/{mean:+.0e}")
                    })
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            println!(
                "{variant:>8} {name}: filter PSD {:.2e} (thrust {:.2e}, lag {:.2e}, floor {:.0e}); \
                 truth PSD/mean drift by block {blocks:?}: raw {}; after the factors {}; \
                 after the factors to all orders with the Heun carry {}; the model with the truth's parameters {}",
                q_sum[i][0] / n,
                q_sum[i][1] / n,
                q_sum[i][2] / n,
                cn.base[i],
                fmt(&raw),
                fmt(&left),
                fmt(&exact),
                fmt(&own)
            );
        }
    }
}

/// Prints, per window after convergence, the RMS error ÷ RMS σ of the default mode's
/// augmented states the 12-D NEES does not see but that feed it: the current at the vehicle
/// (north, east), the vertical current, the four mismatch factors (thrust, damping, added
/// mass, mass; the truth's are the scenario's), the gyro, AHRS and IMU-velocity biases (per
/// axis pooled). Knobs as `per_state_error_over_sigma`'s `CUR_SIGMA`, `CUR_TAU`.
/// `RUNS=60 cargo test --release -p auvnav-model --test field_state_consistency -- --ignored
/// --nocapture augmented_error_over_sigma`.
#[test]
#[ignore = "diagnostic: prints the augmented states' consistency"]
fn augmented_error_over_sigma() {
    use auvnav_model::nav::tight::{
        ATT_BIAS, CURRENT, GYRO_BIAS, IMU_BIAS, MISMATCH, VERTICAL_CURRENT,
    };
    let runs: u64 = env_or("RUNS", 8);
    let s = match env_or("SCENARIO", String::from("field")).as_str() {
        "paper-disturbed" => Scenario::paper_disturbed(),
        "survey" => Scenario::survey(),
        _ => Scenario::field(),
    };
    let mut cfg = NavConfig::both_modes(&s)[0].clone();
    if let Some(v) = env_f64("CUR_SIGMA") {
        cfg.current_sigma = v;
    }
    if let Some(v) = env_f64("CUR_TAU") {
        cfg.current_tau = v;
    }
    let dk = s.disturbance.mismatch.deviations();
    let edges = [20.0, 40.0, 60.0, 80.0, 150.0, 1e9];
    let w = edges.len() - 1;
    let names = [
        "cN", "cE", "cD", "kT", "kD", "kA", "km", "bg", "batt", "bimu",
    ];
    // per window, per row: [Σ e², Σ σ², Σ e, n]
    let mut acc = vec![[[0.0f64; 4]; 10]; w];
    for seed in 1..=runs {
        support::for_each_converged_mission_step(&s, seed, &cfg, |t, m| {
            let Some(f) = m.navigator().augmented() else {
                return;
            };
            let (x, p) = (f.x, f.covariance());
            let c = m.truth().current_at_vehicle;
            let [imu, att, gyro] = m.simulation_mut().sensors().inertial_biases();
            let part = (0..w).find(|&j| t < edges[j + 1]).unwrap_or(w - 1);
            let mut add = |row: usize, e: f64, v: f64| {
                acc[part][row][0] += e * e;
                acc[part][row][1] += v;
                acc[part][row][2] += e;
                acc[part][row][3] += 1.0;
            };
            add(0, x[CURRENT] - c.x, p[(CURRENT, CURRENT)]);
            add(1, x[CURRENT + 1] - c.y, p[(CURRENT + 1, CURRENT + 1)]);
            add(
                2,
                x[VERTICAL_CURRENT] - c.z,
                p[(VERTICAL_CURRENT, VERTICAL_CURRENT)],
            );
            for (j, d) in dk.iter().enumerate() {
                let i = MISMATCH + j;
                add(3 + j, x[i] - d, p[(i, i)]);
            }
            for a in 0..3 {
                add(
                    7,
                    x[GYRO_BIAS + a] - gyro[a],
                    p[(GYRO_BIAS + a, GYRO_BIAS + a)],
                );
                add(8, x[ATT_BIAS + a] - att[a], p[(ATT_BIAS + a, ATT_BIAS + a)]);
                add(9, x[IMU_BIAS + a] - imu[a], p[(IMU_BIAS + a, IMU_BIAS + a)]);
            }
        });
    }
    for part in 0..w {
        let r: Vec<String> = (0..10)
            .map(|i| {
                let [e2, v, e, n] = acc[part][i];
                // the mean error as a fraction of the RMS error
                format!(
                    "{} {:.2} ({:+.2})",
                    names[i],
                    (e2 / v).sqrt(),
                    (e / n) / (e2 / n).sqrt()
                )
            })
            .collect();
        println!(
            "{:>4}-{:<4} s: {}",
            edges[part],
            edges[part + 1].min(9999.0),
            r.join(" ")
        );
    }
}
