//! A diagnostic harness (ignored): the default mode's error over its σ per navigation state
//! after convergence, pooled over seeded runs — which states make the 12-D NEES leave its
//! bounds. `SCENARIO=field|paper-disturbed|survey RUNS=8 cargo test --release -p auvnav-model
//! --test field_state_consistency -- --ignored --nocapture`.

mod support;

use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;
use support::env_or;

fn env_f64(key: &str) -> Option<f64> {
    std::env::var(key).ok().and_then(|v| v.parse().ok())
}

/// `s` with the stabilizers' lift off in the truth and the model when `FIN=off` (a knob of
/// the per-seed harnesses: whether a seed's excess comes through the fins).
fn without_fins_if_asked(mut s: Scenario) -> Scenario {
    if env_or("FIN", String::new()) == "off" {
        s.vehicle.fin_lift_coefficient = 0.0;
    }
    s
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
    let s = support::scenario_from_env();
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
    support::current_knobs(&mut cfg);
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
    let s = support::scenario_from_env();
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
    let mut base = Scenario::field();
    support::mismatch_knob(&mut base);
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
        // seed 1's truth factors (the listed ones unless `draw = "per-seed"`)
        let truth_mismatch = s.truth_mismatch(1);
        let dk = nalgebra::Vector4::from(truth_mismatch.deviations());
        // the factors' term to all orders for a diagonal M: M/M_t × J δk per axis
        let m_model = auvnav_model::vehicle::Vehicle::new(s.vehicle.clone()).mass_matrix;
        let m_truth = auvnav_model::vehicle::Vehicle::new(auvnav_model::sim::truth_params(
            &s.vehicle,
            &truth_mismatch,
        ))
        .mass_matrix;
        let ratio: [f64; 6] = std::array::from_fn(|i| m_model[(i, i)] / m_truth[(i, i)]);
        let mut exact = Vec::new();
        // the filter's Heun step with the truth's own parameters: what is left is the
        // integrator and the inputs, not the factors
        let mut with_truth_params = Process::new(
            auvnav_model::vehicle::Vehicle::new(auvnav_model::sim::truth_params(
                &s.vehicle,
                &truth_mismatch,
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
/// axis pooled); in brackets the mean error as a fraction of the RMS error (a bias). Then
/// the error correlations of the drag's near-degenerate states (north current, k_T, k_D)
/// against the filter's own: a steady speed through the water says only k_T/k_D, and the
/// DVL's speed over ground only that plus the current. Knobs as
/// `per_state_error_over_sigma`'s `CUR_SIGMA`, `CUR_TAU`.
///
/// Found (field.toml, 60 runs, main 7afdb1c): in the transit (20–60 s) the north current's
/// error is 1.14 of its σ with a mean of −0.45 to −0.50 of its RMS, k_D's 1.37–1.41 (−0.74
/// to −0.75) and their errors correlate at +0.85–0.89 against the filter's own +0.66–0.70:
/// the speed the truth loses to k_T = 0.95 and k_D = 1.15 (prior σ 0.05 and 0.15: the
/// truth sits at +1σ of both) is put on a head current, which the current state's prior (σ
/// 0.3 m/s, τ 3 000 s) makes cheaper than the factors, while the truth's current is the
/// gust alone (σ 0.03 m/s, τ 30 s, zero mean). With the state as the gust's Gauss–Markov
/// process (`CUR_SIGMA=0.03 CUR_TAU=30`) the transit's current is at 1.02–1.04 (mean −0.13
/// to −0.16), k_D at 1.08–1.11, k_T 0.69–0.74 → 0.87–0.88; the hold's current then 1.05 →
/// 1.31 (80–150 s) and k_T 1.09 → 1.26 after 150 s: not kept (`per_seed_nees`).
/// `RUNS=60 cargo test --release -p auvnav-model --test field_state_consistency -- --ignored
/// --nocapture augmented_error_over_sigma`.
#[test]
#[ignore = "diagnostic: prints the augmented states' consistency"]
fn augmented_error_over_sigma() {
    use auvnav_model::nav::tight::{
        ATT_BIAS, CURRENT, GYRO_BIAS, IMU_BIAS, MISMATCH, VERTICAL_CURRENT,
    };
    let runs: u64 = env_or("RUNS", 8);
    let s = support::scenario_from_env();
    let mut cfg = NavConfig::both_modes(&s)[0].clone();
    support::current_knobs(&mut cfg);
    let edges = [20.0, 40.0, 60.0, 80.0, 150.0, 1e9];
    let w = edges.len() - 1;
    let names = [
        "cN", "cE", "cD", "kT", "kD", "kA", "km", "bg", "batt", "bimu",
    ];
    // per window, per row: [Σ e², Σ σ², Σ e, n]
    let mut acc = vec![[[0.0f64; 4]; 10]; w];
    // per window, per pair of (cN, kT, kD): [Σ e_a e_b, Σ P_ab]
    let pairs = [(0usize, 3usize), (0, 4), (3, 4)];
    let mut cross = vec![[[0.0f64; 2]; 3]; w];
    for seed in 1..=runs {
        // this seed's truth factors (the listed ones unless `draw = "per-seed"`)
        let dk = s.truth_mismatch(seed).deviations();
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
            // the rows' indices and errors of the drag's three near-degenerate states
            let idx = |row: usize| {
                if row == 0 {
                    CURRENT
                } else {
                    MISMATCH + row - 3
                }
            };
            let err = |row: usize| {
                if row == 0 {
                    x[CURRENT] - c.x
                } else {
                    x[MISMATCH + row - 3] - dk[row - 3]
                }
            };
            for (k, &(a, b)) in pairs.iter().enumerate() {
                cross[part][k][0] += err(a) * err(b);
                cross[part][k][1] += p[(idx(a), idx(b))];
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
        // the error correlation of each pair against the filter's own
        let corr: Vec<String> = pairs
            .iter()
            .enumerate()
            .map(|(k, &(a, b))| {
                let [ee, pp] = cross[part][k];
                let (ea, eb) = (acc[part][a][0], acc[part][b][0]);
                let (pa, pb) = (acc[part][a][1], acc[part][b][1]);
                format!(
                    "corr({},{}) {:+.2} vs filter's {:+.2}",
                    names[a],
                    names[b],
                    ee / (ea * eb).sqrt(),
                    pp / (pa * pb).sqrt()
                )
            })
            .collect();
        println!(
            "{:>4}-{:<4} s: {}; {}",
            edges[part],
            edges[part + 1].min(9999.0),
            r.join(" "),
            corr.join(", ")
        );
    }
}

/// Per seed, the 12-D NEES after convergence: its time mean per window and over the run, its
/// largest step and when, the per-state mean of (error/σ)², and the health events (buoy
/// resets, divergence resets, re-initialisations); then, per group of seeds (`SPLIT`, default
/// 200: seeds up to it against the rest), the mean of the seeds' means, its median, the
/// mean without the heaviest seeds, and the pooled per-state (error/σ)². What makes one
/// group of seeds heavier than the other: a few seeds (their health events) or a broad shift.
/// With the truth's factors (`w`, each deviation over the filter's prior σ: ±1 under the
/// shipped `draw = "fixed"`, N(0, 1) under `MISMATCH=per-seed`) it prints the correlation of
/// a seed's mean with each w_i and w_i² and groups by the damping factor's and thrust's w.
/// Seeds 1–200 (`RUNS=200 MISMATCH=per-seed|fixed …`, 53 s each, bias, on 43b232e): per-seed
/// 13.669 (median 12.48, sd of a seed's mean 6.80; without the top 1 / 5 % 13.258 / 12.907),
/// fixed 12.804 (12.15, 3.07; 12.699 / 12.453). The excess is the vehicles with less damping
/// than the model, the direction the fixed vehicle (k_D 1.15, w_D = +1) never flies: w_D < 0
/// 14.469 over 97 seeds (the hold after 150 s 15.05, ψ's RMS error/σ 1.18), w_D > 0 12.914
/// over 103 (12.83, 1.01); |w_D| > 1 14.637 (ψ 1.24), |w_D| ≤ 1 13.147; the correlation of a
/// seed's mean with w_D −0.20, with w_D² +0.27, the other factors' within ±0.13. Seed 74
/// (w_D −2.41, k_D 0.64) is 95.4 (fixed: 19.3), its hold after 150 s 168.7 with ψ's mean
/// (error/σ)² 33.4; seed 20 (w_M −2.22, w_T −1.18) 45.8 (30.9), the 80–150 s window 116.
/// On main 7e30889 (after 7ea83ec; `RUNS=200 MISMATCH=per-seed`, 38 s): 12.817, w_D < 0
/// 12.978 (97 seeds), w_D > 0 12.665 (103), seed 74 16.1; the correlations with w_D −0.085,
/// with w_D² +0.082; by the added mass (`w_A`) w_A < 0 13.006 (110 seeds), w_A > 0 12.585
/// (90); fixed 12.333. The damping's part is the covariance prediction's F and G at the
/// model's damping, not at k̂ (model README, "One vehicle or a fleet").
/// The mean of the seeds' means is the Monte Carlo's time mean of the per-step average
/// (every seed scores the same steps). `RUNS=1000 cargo test --release -p auvnav-model --test
/// field_state_consistency -- --ignored --nocapture per_seed_nees` (233 s on one core).
/// Knobs: `CUR_SIGMA`, `CUR_TAU` as `per_state_error_over_sigma`'s; `FIN=off` takes the
/// stabilizers' lift out of the truth and the model.
///
/// # What it found (field.toml, main 7afdb1c)
///
/// Why 1 000 runs give a 12-D mean of 13.545 and 200 runs 12.804 (the Monte Carlo's
/// figures, which this reproduces to the digit): a few seeds, not a broad shift. Without
/// the heaviest 2 % of each group seeds 1–200 give 12.49 and 201–1000 12.56 (all: 12.545);
/// the median seed is 12.23 (1–200: 12.15). Seeds 1–200 hold no extreme seed (the heaviest,
/// 142, 33.8: one buoy reset), 201–1000 hold 834, 957, 767 (160, 153, 138: the 150– s
/// window at 247–290, u's mean (error/σ)² 38–58) and 401, 286, 612 (87, 71, 57: the 80–150 s
/// window, u or ψ), none with a health event. The standard deviation of a seed's mean is
/// 3.07 over 1–200 and 10.33 over 201–1000: the 200-run figure is a sample without the
/// tail, not a better filter. `trace_seed_nees` shows the mechanism (seeds 834 and 401): in
/// the hold, when the gust turns the truth's u_r negative (−0.02 to −0.08 m/s), the
/// filter's û_r stays positive and grows (+0.01 → +0.13 m/s over 174–190 s in 834) by the
/// north current's estimate running the wrong way, its error −0.02 → −0.28 m/s while its
/// σ falls 0.030 → 0.014; u's error reaches −0.036 m/s against σ 0.0015 (the DVL fused
/// throughout), the 12-D NEES 1 527. With the stabilizers' lift off in the truth and the
/// model (`FIN=off`) seed 834 stays at 5–19 with the current's error within 0.02 m/s: the
/// information comes through the fins' |u_r| term (as `tests/hold_attitude.rs` found for
/// the hold's mean). The current state as the gust's own Gauss–Markov process
/// (`CUR_SIGMA=0.03 CUR_TAU=30`) does not stop it: 834 at 170, its current error −0.27 m/s,
/// nine of that process's stationary σ; over 1 000 seeds 13.442 (1–200: 13.448, median
/// 12.63 against 12.23: θ 1.12 → 1.18, q 1.03 → 1.10 of their σ).
#[test]
#[ignore = "diagnostic: prints the 12-D NEES per seed"]
fn per_seed_nees() {
    use auvnav_model::metrics::consistency::nees;
    let runs: u64 = env_or("RUNS", 1000);
    let first: u64 = env_or("FROM_SEED", 1);
    let split: u64 = env_or("SPLIT", 200);
    let s = support::scenario_from_env();
    let s = without_fins_if_asked(s);
    let mut cfg = NavConfig::both_modes(&s)[0].clone();
    support::current_knobs(&mut cfg);
    let edges = [20.0, 40.0, 60.0, 80.0, 150.0, 1e9];
    let w = edges.len() - 1;
    let names = [
        "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
    ];
    struct Seed {
        seed: u64,
        mean: f64,
        windows: Vec<f64>,
        states: [f64; 12],
        events: [u64; 3],
        /// The truth's factor deviations over the filter's prior σ (thrust, damping, added
        /// mass, mass): +1 or −1 each with `draw = "fixed"`, N(0, 1) with `"per-seed"`.
        w: [f64; 4],
    }
    let sigma = s.disturbance.mismatch.deviations().map(f64::abs);
    let mut all: Vec<Seed> = Vec::new();
    let started = std::time::Instant::now();
    for seed in first..first + runs {
        let (mut sum, mut n) = (vec![0.0; w], vec![0usize; w]);
        let mut states = [0.0f64; 12];
        let (mut max, mut t_max, mut undefined) = (0.0f64, 0.0, 0usize);
        let mut events = [0u64; 3];
        support::for_each_converged_mission_step(&s, seed, &cfg, |t, m| {
            let est = m.estimate();
            let e = auvnav_model::metrics::table::error(&m.truth().vehicle, &est.state);
            let Some(v) = nees(&e, &est.covariance) else {
                undefined += 1;
                return;
            };
            let part = (0..w).find(|&k| t < edges[k + 1]).unwrap_or(w - 1);
            sum[part] += v;
            n[part] += 1;
            if v > max {
                (max, t_max) = (v, t);
            }
            for (i, s) in states.iter_mut().enumerate() {
                *s += e[i] * e[i] / est.covariance[(i, i)];
            }
            let h = &est.health;
            events = [h.buoy_resets, h.divergence_resets, h.reinitialisations];
        });
        let total: usize = n.iter().sum();
        let mean = sum.iter().sum::<f64>() / total.max(1) as f64;
        let windows: Vec<f64> = (0..w).map(|k| sum[k] / n[k].max(1) as f64).collect();
        let states = states.map(|v| v / total.max(1) as f64);
        let dk = s.truth_mismatch(seed).deviations();
        let w: [f64; 4] = std::array::from_fn(|i| {
            if sigma[i] > 0.0 {
                dk[i] / sigma[i]
            } else {
                0.0
            }
        });
        let worst = (0..12)
            .max_by(|&a, &b| states[a].total_cmp(&states[b]))
            .unwrap();
        println!(
            "seed {seed:4} mean {mean:7.2} windows {} max {max:9.1} at {t_max:6.1} s undefined {undefined} \
             resets buoy/div/reinit {}/{}/{} worst {} {:.2} w T/D/A/M {:+.2} {:+.2} {:+.2} {:+.2}",
            windows
                .iter()
                .map(|v| format!("{v:6.2}"))
                .collect::<Vec<_>>()
                .join(" "),
            events[0],
            events[1],
            events[2],
            names[worst],
            states[worst],
            w[0],
            w[1],
            w[2],
            w[3]
        );
        all.push(Seed {
            seed,
            mean,
            windows,
            states,
            events,
            w,
        });
    }
    // the seed's mean against its factors: the correlation with each w_i and w_i², and the
    // mean NEES by the damping factor's |w| (the factor the drag makes hardest to tell from
    // the current)
    let k = all.len() as f64;
    let corr = |f: &dyn Fn(&Seed) -> f64| {
        let (mx, my) = (
            all.iter().map(f).sum::<f64>() / k,
            all.iter().map(|r| r.mean).sum::<f64>() / k,
        );
        let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for r in &all {
            let (dx, dy) = (f(r) - mx, r.mean - my);
            sxy += dx * dy;
            sxx += dx * dx;
            syy += dy * dy;
        }
        sxy / (sxx * syy).sqrt().max(1e-300)
    };
    let factor = ["thrust", "damping", "added mass", "mass"];
    for (i, name) in factor.iter().enumerate() {
        println!(
            "{name}: correlation of a seed's mean with w {:+.3}, with w² {:+.3}",
            corr(&|r: &Seed| r.w[i]),
            corr(&|r: &Seed| r.w[i] * r.w[i])
        );
    }
    println!(
        "sum of w²: correlation {:+.3}",
        corr(&|r: &Seed| r.w.iter().map(|v| v * v).sum::<f64>())
    );
    type Keep = fn(&Seed, u64) -> bool;
    let groups: [(&str, Keep); 13] = [
        ("all", |_, _| true),
        ("<= SPLIT", |r, split| r.seed <= split),
        ("> SPLIT", |r, split| r.seed > split),
        ("with a reset", |r, _| r.events[2] > 0),
        ("without", |r, _| r.events[2] == 0),
        ("|w_D| <= 1", |r, _| r.w[1].abs() <= 1.0),
        ("|w_D| > 1", |r, _| r.w[1].abs() > 1.0),
        ("w_D > 0", |r, _| r.w[1] > 0.0),
        ("w_D < 0", |r, _| r.w[1] < 0.0),
        ("|w_T| > 1", |r, _| r.w[0].abs() > 1.0),
        ("w_A > 0", |r, _| r.w[2] > 0.0),
        ("w_A < 0", |r, _| r.w[2] < 0.0),
        ("sum w² <= 4", |r, _| {
            r.w.iter().map(|v| v * v).sum::<f64>() <= 4.0
        }),
    ];
    for (label, keep) in &groups {
        let mut g: Vec<&Seed> = all.iter().filter(|r| keep(r, split)).collect();
        if g.is_empty() {
            continue;
        }
        g.sort_by(|a, b| b.mean.total_cmp(&a.mean));
        let k = g.len() as f64;
        let mean = g.iter().map(|r| r.mean).sum::<f64>() / k;
        let trimmed = |drop: usize| {
            let rest = &g[drop.min(g.len())..];
            rest.iter().map(|r| r.mean).sum::<f64>() / rest.len().max(1) as f64
        };
        let sd =
            (g.iter().map(|r| (r.mean - mean).powi(2)).sum::<f64>() / (k - 1.0).max(1.0)).sqrt();
        let windows: Vec<String> = (0..w)
            .map(|j| format!("{:.2}", g.iter().map(|r| r.windows[j]).sum::<f64>() / k))
            .collect();
        let states: Vec<String> = (0..12)
            .map(|i| {
                let v = g.iter().map(|r| r.states[i]).sum::<f64>() / k;
                format!("{} {:.2}", names[i], v.sqrt())
            })
            .collect();
        println!(
            "{label}: {} seeds, mean {mean:.3} (sd of a seed's mean {sd:.2}, standard error {:.3}), \
             median {:.2}, without the top 1/5/10/2 % {:.3}/{:.3}/{:.3}/{:.3}; windows {}; \
             rms error/sigma {}; top seeds {:?}",
            g.len(),
            sd / k.sqrt(),
            g[g.len() / 2].mean,
            trimmed(1),
            trimmed(5),
            trimmed(10),
            trimmed(g.len() / 50),
            windows.join("/"),
            states.join(" "),
            g.iter()
                .take(10)
                .map(|r| (r.seed, (r.mean * 10.0).round() / 10.0))
                .collect::<Vec<_>>()
        );
    }
    println!("{runs} seeds in {:.0} s", started.elapsed().as_secs_f64());
}

/// One seed's 12-D NEES over time with what it is made of: every `EVERY` s from `FROM` to
/// `TO` (and at every step whose NEES exceeds `ABOVE`), the NEES, the three largest
/// (error/σ)² of the 12 states, u's error and σ, the truth's u and surge speed through the
/// water u_r, the north/east current's error and σ, the damping factor's error and σ, and
/// the DVL's accepted/gated counts. `SEED=834 FROM=150 cargo test --release -p auvnav-model
/// --test field_state_consistency -- --ignored --nocapture trace_seed_nees`.
#[test]
#[ignore = "diagnostic: traces one seed's 12-D NEES"]
fn trace_seed_nees() {
    use auvnav_model::metrics::consistency::nees;
    use auvnav_model::nav::tight::{CURRENT, MISMATCH};
    use auvnav_model::Channel;
    let seed: u64 = env_or("SEED", 834);
    let (from, to): (f64, f64) = (env_or("FROM", 20.0), env_or("TO", 1e9));
    let every: f64 = env_or("EVERY", 1.0);
    let above: f64 = env_or("ABOVE", 1e9);
    let mut s = without_fins_if_asked(Scenario::field());
    support::mismatch_knob(&mut s);
    let mut cfg = NavConfig::both_modes(&s)[0].clone();
    support::current_knobs(&mut cfg);
    // this seed's truth factors (the listed ones unless `draw = "per-seed"`)
    let dk = s.truth_mismatch(seed).deviations();
    let names = [
        "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
    ];
    let mut next = from;
    support::for_each_converged_mission_step(&s, seed, &cfg, |t, m| {
        if t < from - 1e-9 || t > to {
            return;
        }
        let est = m.estimate().clone();
        let truth = m.truth().clone();
        let e = auvnav_model::metrics::table::error(&truth.vehicle, &est.state);
        let v = nees(&e, &est.covariance).unwrap_or(f64::NAN);
        let on_grid = t >= next - 1e-9;
        if !(on_grid || v > above) {
            return;
        }
        if on_grid {
            next += every;
        }
        let mut r: Vec<(usize, f64)> = (0..12)
            .map(|i| (i, e[i] * e[i] / est.covariance[(i, i)]))
            .collect();
        r.sort_by(|a, b| b.1.total_cmp(&a.1));
        let top: Vec<String> = r
            .iter()
            .take(3)
            .map(|(i, q)| format!("{} {q:.1}", names[*i]))
            .collect();
        let f = m.navigator().augmented().unwrap();
        let (x, p) = (f.x, f.covariance());
        let sd = |i: usize| p[(i, i)].max(0.0).sqrt();
        let c = truth.current_at_vehicle;
        let psi = truth.vehicle[5];
        let u_r = truth.vehicle[6] - (psi.cos() * c.x + psi.sin() * c.y);
        let psi_hat = x[5];
        let u_r_hat = x[6] - (psi_hat.cos() * x[CURRENT] + psi_hat.sin() * x[CURRENT + 1]);
        let h = &est.health;
        println!(
            "t {t:6.1} nees {v:7.1} [{}] u err {:+.4} σ {:.4} truth u {:+.4} u_r {:+.4} (filter's {:+.4}) \
             θ err {:+.5} q err {:+.5} w err {:+.4} \
             cN err {:+.4} σ {:.4} cE err {:+.4} σ {:.4} kD err {:+.3} σ {:.3} dvl {}/{}",
            top.join(", "),
            e[6],
            est.covariance[(6, 6)].sqrt(),
            truth.vehicle[6],
            u_r,
            u_r_hat,
            e[4],
            e[10],
            e[8],
            x[CURRENT] - c.x,
            sd(CURRENT),
            x[CURRENT + 1] - c.y,
            sd(CURRENT + 1),
            x[MISMATCH + 1] - dk[1],
            sd(MISMATCH + 1),
            h.accepted_by_channel[Channel::Dvl],
            h.rejected_by_channel[Channel::Dvl],
        );
    });
}
