//! Statistical tests of the sensor channels against a frozen world (independent of the vehicle
//! model). Fixed seeds; every bound is 4 standard errors of the estimator, so each test can fail.

use nalgebra::Vector3;

use super::config::*;
use super::*;
use crate::buoy::BuoyConfig;
use crate::measurement::MeasurementKind as K;

fn buoys(fix_sigma: f64, outage: Option<[f64; 2]>) -> Vec<BuoyConfig> {
    vec![
        BuoyConfig {
            position: [-10.0, 40.0, 0.0],
            walk_sigma: 0.0,
            fix_sigma,
            outages: vec![],
        },
        BuoyConfig {
            position: [90.0, 40.0, 0.0],
            walk_sigma: 0.0,
            fix_sigma,
            outages: outage.into_iter().collect(),
        },
    ]
}

fn truth_state() -> State12 {
    State12::from_column_slice(&[
        30.0, -5.0, 12.0, 0.05, -0.1, 2.5, 1.2, 0.1, -0.05, 0.01, -0.02, 0.03,
    ])
}

/// Runs the suite over (0, t_end] against a frozen world.
fn run(config: &SensorsConfig, buoys: &[BuoyConfig], seed: u64, t_end: f64) -> Vec<Measurement> {
    let pos: Vec<Vector3<f64>> = buoys.iter().map(|b| Vector3::from(b.position)).collect();
    let mut s = SensorSuite::new(config, buoys, &pos, seed);
    let x = truth_state();
    let codes = [10.0, -20.0, 30.0, 0.0, 5.0, -5.0];
    let world = World {
        x: &x,
        codes: &codes,
        buoys,
        buoy_positions: &pos,
    };
    let mut out = Vec::new();
    loop {
        let (c, t) = s.next();
        if t > t_end + 1e-9 {
            break;
        }
        s.emit(c, &world, &mut out);
    }
    out
}

fn white_only(rate: f64) -> SensorsConfig {
    let mut c = SensorsConfig::default();
    for ch in [&mut c.imu_velocity, &mut c.attitude, &mut c.angular_rate] {
        ch.bias_sigma = 0.0;
        ch.rate = rate;
    }
    c.dvl.rate = rate;
    c.dvl.heave = true;
    c.depth.rate = rate;
    c.range.rate = rate;
    c.range.sigma = 0.1;
    c.buoy_fix.rate = rate;
    c
}

/// Asserts a sample has mean `mu` and σ `sigma` within 4 standard errors.
fn assert_stats(name: &str, xs: &[f64], mu: f64, sigma: f64) {
    let n = xs.len() as f64;
    assert!(n > 1000.0, "{name}: only {n} samples");
    let mean = xs.iter().sum::<f64>() / n;
    let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!(
        (mean - mu).abs() < 4.0 * sigma / n.sqrt(),
        "{name}: mean {mean} vs {mu}"
    );
    assert!(
        (sd - sigma).abs() < 4.0 * sigma / (2.0 * n).sqrt(),
        "{name}: σ {sd} vs {sigma}"
    );
}

#[test]
fn white_noise_has_configured_mean_and_sigma() {
    let cfg = white_only(50.0);
    let b = buoys(1.5, None);
    let out = run(&cfg, &b, 11, 400.0);
    let x = truth_state();
    let mut e: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    let mut push = |k: String, v: f64| e.entry(k).or_default().push(v);
    for m in &out {
        match m.kind {
            K::ImuVelocity(v) => (0..3).for_each(|i| push(format!("imu{i}"), v[i] - x[6 + i])),
            K::Attitude(v) => (0..3).for_each(|i| push(format!("att{i}"), v[i] - x[3 + i])),
            K::AngularRate(v) => (0..3).for_each(|i| push(format!("rate{i}"), v[i] - x[9 + i])),
            K::Dvl { u, v, w } => {
                push("dvl_u".into(), u - x[6]);
                push("dvl_v".into(), v - x[7]);
                push("dvl_w".into(), w.unwrap() - x[8]);
            }
            K::Depth(z) => push("depth".into(), z - x[2]),
            K::SlantRange { buoy, range, .. } => {
                let p = Vector3::new(x[0], x[1], x[2]);
                push(
                    format!("range{buoy}"),
                    range - (p - Vector3::from(b[buoy].position)).norm(),
                );
            }
            K::BuoyFix { buoy, position } => {
                push(format!("fix{buoy}x"), position.x - b[buoy].position[0]);
                push(format!("fix{buoy}y"), position.y - b[buoy].position[1]);
                assert_eq!(position.z, b[buoy].position[2]);
            }
            K::ThrusterCodes(c) => assert_eq!(c, [10.0, -20.0, 30.0, 0.0, 5.0, -5.0]),
        }
    }
    let expect = [
        ("imu", cfg.imu_velocity.sigma, 3),
        ("att", cfg.attitude.sigma, 3),
        ("rate", cfg.angular_rate.sigma, 3),
    ];
    for (name, sigma, n) in expect {
        for i in 0..n {
            assert_stats(&format!("{name}{i}"), &e[&format!("{name}{i}")], 0.0, sigma);
        }
    }
    for k in ["dvl_u", "dvl_v", "dvl_w"] {
        assert_stats(k, &e[k], 0.0, cfg.dvl.sigma);
    }
    assert_stats("depth", &e["depth"], 0.0, cfg.depth.sigma);
    assert_stats("range0", &e["range0"], 0.0, 0.1);
    assert_stats("range1", &e["range1"], 0.0, 0.1);
    for k in ["fix0x", "fix0y", "fix1x", "fix1y"] {
        assert_stats(k, &e[k], 0.0, 1.5);
    }
}

/// The bias of a three-axis channel: stationary σ_b, AR(1) coefficient e^{−Δt/τ} and
/// autocorrelation e^{−1} at lag τ; with white noise added the total variance is σ_w² + σ_b².
#[test]
fn gauss_markov_bias_has_configured_time_constant() {
    let (rate, tau, sb) = (50.0, 2.0, 0.1);
    let cfg = Vec3ChannelConfig {
        rate,
        sigma: 0.0,
        bias_sigma: sb,
        bias_tau: tau,
    };
    let mut ch = inertial::Vec3Channel::new(&cfg, rng(5, 1));
    let n = 300_000;
    let truth = Vector3::new(1.0, 2.0, 3.0);
    let xs: Vec<f64> = (0..n).map(|_| ch.sample(&truth)[1] - 2.0).collect();
    let a = (-1.0 / (rate * tau)).exp();
    let num: f64 = xs.windows(2).map(|w| w[0] * w[1]).sum();
    let den: f64 = xs[..n - 1].iter().map(|x| x * x).sum();
    let a_hat = num / den;
    let se_a = ((1.0 - a * a) / n as f64).sqrt();
    assert!((a_hat - a).abs() < 4.0 * se_a, "AR(1) {a_hat} vs {a}");
    let tau_hat = -1.0 / (rate * a_hat.ln());
    assert!((tau_hat - tau).abs() < 0.1 * tau, "τ {tau_hat}");
    let lag = (tau * rate) as usize;
    let var = xs.iter().map(|x| x * x).sum::<f64>() / n as f64;
    let rho = xs.windows(lag + 1).map(|w| w[0] * w[lag]).sum::<f64>() / (n - lag) as f64 / var;
    let n_eff = n as f64 * (1.0 - a) / (1.0 + a);
    assert!(
        (rho - (-1.0f64).exp()).abs() < 4.0 * 2.0 / n_eff.sqrt(),
        "ρ(τ) {rho}"
    );
    assert!(
        (var.sqrt() - sb).abs() < 4.0 * sb / (2.0 * n_eff).sqrt(),
        "σ_b {}",
        var.sqrt()
    );

    // white + bias: total variance adds
    let cfg = Vec3ChannelConfig { sigma: 0.2, ..cfg };
    let mut ch = inertial::Vec3Channel::new(&cfg, rng(6, 1));
    let xs: Vec<f64> = (0..n).map(|_| ch.sample(&truth)[0] - 1.0).collect();
    let var = xs.iter().map(|x| x * x).sum::<f64>() / n as f64;
    let total = 0.2f64 * 0.2 + sb * sb;
    // the bias part dominates the estimator's spread
    assert!(
        (var - total).abs()
            < 4.0 * (sb * sb * (2.0 / n_eff).sqrt() + 0.04 * (2.0 / n as f64).sqrt()),
        "{var} vs {total}"
    );
}

/// Paper-scenario time constants give the exact AR coefficient e^{−Δt/τ}.
#[test]
fn paper_time_constants_discretise_exactly() {
    let c = SensorsConfig::default();
    let ar = gauss_markov::Ar1::new(
        c.imu_velocity.bias_sigma,
        c.imu_velocity.bias_tau,
        1.0 / 50.0,
    );
    assert_eq!(ar.a, (-0.02f64 / 1000.0).exp());
    assert!((ar.stationary_sigma() - c.imu_velocity.bias_sigma).abs() < 1e-12);
}

/// Each channel emits exactly one sample at each k/rate: count, spacing, first time, order.
#[test]
fn samples_come_at_each_channels_rate() {
    let mut cfg = SensorsConfig::default();
    cfg.dvl.rate = 25.0;
    cfg.depth.rate = 20.0;
    cfg.range.rate = 0.5;
    cfg.angular_rate.rate = 100.0;
    let b = buoys(0.02, None);
    let t_end = 60.0;
    let out = run(&cfg, &b, 3, t_end);
    assert!(out.windows(2).all(|w| w[0].t <= w[1].t), "time order");
    let rates = [
        ("thruster_codes", cfg.thruster_codes.rate, 1),
        ("imu_velocity", cfg.imu_velocity.rate, 1),
        ("attitude", cfg.attitude.rate, 1),
        ("angular_rate", cfg.angular_rate.rate, 1),
        ("dvl", cfg.dvl.rate, 1),
        ("depth", cfg.depth.rate, 1),
        ("buoy_fix", cfg.buoy_fix.rate, 2),
        ("slant_range", cfg.range.rate, 2),
    ];
    for (name, rate, per_epoch) in rates {
        let ts: Vec<f64> = out
            .iter()
            .filter(|m| m.kind.channel().name() == name)
            .map(|m| m.t)
            .collect();
        let epochs = (t_end * rate).round() as usize;
        assert_eq!(ts.len(), epochs * per_epoch, "{name} count");
        for (j, t) in ts.iter().enumerate() {
            let k = j / per_epoch + 1;
            assert_eq!(*t, k as f64 / rate, "{name} sample {j}");
        }
    }
}

#[test]
fn range_outliers_dropouts_and_outages() {
    let mut cfg = white_only(50.0);
    cfg.range.sigma = 0.01;
    cfg.range.outlier_probability = 0.02;
    cfg.range.outlier_magnitude = 5.0;
    cfg.range.dropout_probability = 0.1;
    let b = buoys(0.02, Some([100.0, 160.0]));
    let t_end = 1000.0;
    let out = run(&cfg, &b, 21, t_end);
    let x = truth_state();
    let p = Vector3::new(x[0], x[1], x[2]);
    let mut latest_fix = [Vector3::zeros(); 2];
    let (mut kept, mut outliers) = (0usize, 0usize);
    for m in &out {
        match m.kind {
            K::BuoyFix { buoy, position } => {
                latest_fix[buoy] = position;
                assert!(
                    !(buoy == 1 && (100.0..=160.0).contains(&m.t)),
                    "fix in outage"
                );
            }
            K::SlantRange {
                buoy,
                range,
                buoy_position,
                ..
            } => {
                assert!(
                    !(buoy == 1 && (100.0..=160.0).contains(&m.t)),
                    "range in outage"
                );
                assert_eq!(
                    buoy_position, latest_fix[buoy],
                    "ping carries the latest fix"
                );
                if buoy == 0 {
                    kept += 1;
                    let err = range - (p - Vector3::from(b[0].position)).norm();
                    assert!(err > -0.1, "outliers only lengthen: {err}");
                    if err > 1.0 {
                        outliers += 1;
                    }
                }
            }
            _ => {}
        }
    }
    let epochs = t_end * 50.0;
    let pd = 0.1;
    let expect_kept = epochs * (1.0 - pd);
    assert!(
        (kept as f64 - expect_kept).abs() < 4.0 * (epochs * pd * (1.0 - pd)).sqrt(),
        "kept {kept} of {epochs}"
    );
    // an outlier exceeds 1 m with probability 0.8 (U(0, 5) > 1)
    let po = 0.02 * 0.8;
    let expect = kept as f64 * po;
    assert!(
        (outliers as f64 - expect).abs() < 4.0 * (kept as f64 * po * (1.0 - po)).sqrt(),
        "outliers {outliers} vs {expect}"
    );
}

/// The sound-speed error scales every range by the same (1 + s): error/range agrees across
/// buoys at each epoch, and its σ over the run is the configured fraction.
#[test]
fn sound_speed_error_is_a_shared_fraction_of_range() {
    let mut cfg = white_only(1.0);
    cfg.range.sigma = 0.0;
    cfg.range.sound_speed_sigma = 0.001;
    cfg.range.sound_speed_tau = 5.0;
    let b = buoys(0.0, None);
    let out = run(&cfg, &b, 8, 20_000.0);
    let x = truth_state();
    let p = Vector3::new(x[0], x[1], x[2]);
    let mut frac = [0.0; 2];
    let mut s = Vec::new();
    for m in &out {
        if let K::SlantRange { buoy, range, .. } = m.kind {
            let r = (p - Vector3::from(b[buoy].position)).norm();
            frac[buoy] = range / r - 1.0;
            if buoy == 1 {
                assert!((frac[0] - frac[1]).abs() < 1e-12);
                s.push(frac[1]);
            }
        }
    }
    let n = s.len() as f64;
    let a = (-1.0f64 / 5.0).exp();
    let n_eff = n * (1.0 - a) / (1.0 + a);
    let sd = (s.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    assert!(
        (sd - 0.001).abs() < 4.0 * 0.001 / (2.0 * n_eff).sqrt(),
        "σ_s {sd}"
    );
}

/// Adding a buoy does not reshuffle the other channels' numbers (one stream per channel).
#[test]
fn streams_are_independent_of_other_channels() {
    let cfg = SensorsConfig::default();
    let two = buoys(0.02, None);
    let mut three = two.clone();
    three.push(BuoyConfig {
        position: [50.0, -60.0, 0.0],
        ..two[0].clone()
    });
    let a = run(&cfg, &two, 4, 5.0);
    let b = run(&cfg, &three, 4, 5.0);
    let imu = |v: &[Measurement]| -> Vec<Measurement> {
        v.iter()
            .filter(|m| m.kind.channel() == Channel::ImuVelocity)
            .copied()
            .collect()
    };
    assert_eq!(imu(&a), imu(&b));
    let r0 = |v: &[Measurement]| -> Vec<Measurement> {
        v.iter()
            .filter(|m| matches!(m.kind, K::SlantRange { buoy: 0, .. }))
            .copied()
            .collect()
    };
    assert_eq!(r0(&a), r0(&b));
    assert_ne!(
        run(&cfg, &two, 5, 5.0),
        a,
        "a different seed gives different numbers"
    );
}

/// Each bias starts from its stationary distribution N(0, σ_b²): across many seeds the
/// initial biases have mean 0 and σ σ_b (4 standard errors).
#[test]
fn biases_start_stationary() {
    let cfg = SensorsConfig::default();
    let b = buoys(0.02, None);
    let pos: Vec<Vector3<f64>> = b.iter().map(|b| Vector3::from(b.position)).collect();
    let mut xs = Vec::new();
    for seed in 0..3000 {
        let s = SensorSuite::new(&cfg, &b, &pos, seed);
        let [imu, _, _] = s.inertial_biases();
        xs.extend(imu.iter().copied());
    }
    assert_stats("initial IMU bias", &xs, 0.0, cfg.imu_velocity.bias_sigma);
}

/// `next_due` groups what `next` gives one by one: emitting each due channel in the order
/// of its bits reproduces the sequence of `next` + `emit` (channels, times and samples) at
/// rates that do and do not share instants (50, 25, 1 Hz; 40, 7, 3 Hz; 100 Hz against 0.3);
/// so does `emit_due` of each instant's whole mask.
#[test]
fn next_due_is_next_taken_by_instant() {
    let buoys = buoys(0.02, None);
    let pos: Vec<Vector3<f64>> = buoys.iter().map(|b| Vector3::from(b.position)).collect();
    let x = truth_state();
    let codes = [10.0, -20.0, 30.0, 0.0, 5.0, -5.0];
    let world = World {
        x: &x,
        codes: &codes,
        buoys: &buoys,
        buoy_positions: &pos,
    };
    let mut odd = SensorsConfig::default();
    (
        odd.imu_velocity.rate,
        odd.dvl.rate,
        odd.depth.rate,
        odd.range.rate,
    ) = (40.0, 7.0, 3.0, 0.3);
    odd.attitude.rate = 100.0;
    for config in [SensorsConfig::default(), odd] {
        let mut a = SensorSuite::new(&config, &buoys, &pos, 5);
        let mut b = a.clone();
        let (mut one, mut grouped) = (Vec::new(), Vec::new());
        let (mut seq_a, mut seq_b) = (Vec::new(), Vec::new());
        loop {
            let (c, t) = a.next();
            if t > 30.0 {
                break;
            }
            seq_a.push((c, t));
            a.emit(c, &world, &mut one);
        }
        loop {
            let (t, mut due) = b.next_due();
            if t > 30.0 {
                break;
            }
            assert_ne!(due, 0);
            while due != 0 {
                let c = EMISSION_ORDER[due.trailing_zeros() as usize];
                due &= due - 1;
                seq_b.push((c, t));
                b.emit(c, &world, &mut grouped);
            }
        }
        // and `emit_due` of the whole mask is those `emit` calls
        let mut d = SensorSuite::new(&config, &buoys, &pos, 5);
        let mut by_mask = Vec::new();
        let mut instants = 0;
        loop {
            let (t, due) = d.next_due();
            if t > 30.0 {
                break;
            }
            assert_eq!(d.emit_due(due, &world, &mut by_mask), 0);
            instants += 1;
        }
        assert!(instants > 100);
        assert_eq!(one, by_mask);
        assert!(seq_a.len() > 1000);
        assert_eq!(seq_a, seq_b);
        assert_eq!(one, grouped);
    }
}

/// The AVX copy of `emit_due` (its channels' samples inlined) is the baseline copy bit for
/// bit: two suites of the field scenario's sensors from one seed, every channel due at
/// each of 3 000 instants (all eight, or a seeded subset), at seeded states (up to ±10³,
/// a NaN or ±∞ component now and then, so that samples are dropped too): the same
/// measurements, the same drop counts and the same suites after (postcard bytes).
#[cfg(target_arch = "x86_64")]
#[test]
fn emit_due_avx_copy_is_the_baseline_bit_for_bit() {
    use crate::simd::Kernel;
    use rand::{Rng, SeedableRng};
    if !crate::simd::available() {
        eprintln!("no AVX on this CPU: the copy is never called");
        return;
    }
    let scenario = crate::scenario::Scenario::field();
    let pos: Vec<Vector3<f64>> = scenario
        .buoys
        .iter()
        .map(|b| Vector3::from(b.position))
        .collect();
    let mut a = SensorSuite::new(&scenario.sensors, &scenario.buoys, &pos, 5);
    let mut b = a.clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(53);
    let odd = [f64::NAN, f64::INFINITY, -f64::INFINITY, 0.0, -0.0];
    let (mut out_a, mut out_b) = (Vec::new(), Vec::new());
    for k in 0..3_000u32 {
        let scale = [1.0, 10.0, 1e3][(k % 3) as usize];
        let mut x = State12::from_fn(|_, _| scale * rng.gen_range(-1.0..1.0));
        if k % 11 == 0 {
            x[rng.gen_range(0..12)] = odd[rng.gen_range(0..odd.len())];
        }
        let codes: [f64; 6] = std::array::from_fn(|_| rng.gen_range(-128.0..128.0));
        let world = World {
            x: &x,
            codes: &codes,
            buoys: &scenario.buoys,
            buoy_positions: &pos,
        };
        let due = if k % 2 == 0 { 0xff } else { rng.gen::<u8>() };
        let da = EmitDue {
            suite: &mut a,
            due,
            world: &world,
            out: &mut out_a,
        }
        .run::<false>();
        let db = crate::simd::avx_copy(EmitDue {
            suite: &mut b,
            due,
            world: &world,
            out: &mut out_b,
        })
        .expect("AVX (checked at the top)");
        assert_eq!(da, db, "instant {k}");
    }
    assert!(out_a.len() > 10_000);
    crate::simd::assert_same_bytes(&out_a, &out_b);
    crate::simd::assert_same_bytes(&a, &b);
}

/// `earliest` (SSE2 on x86-64) is the scan it replaced, value bits and mask: 200 000 seeded
/// sets of eight clock times — k/rate at the shipped and odd rates, repeated times (ties of
/// two to eight), +∞ for disabled clocks, all disabled — give the same minimum and bits.
#[test]
fn earliest_is_the_scan_bit_for_bit() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(61);
    let rates = [50.0, 25.0, 1.0, 40.0, 7.0, 3.0, 0.3, 100.0, 1e-3, 1e9];
    for n in 0..200_000u32 {
        let mut times = [0.0f64; Channel::COUNT];
        for t in times.iter_mut() {
            *t = match rng.gen_range(0..10) {
                0 => f64::INFINITY,
                1..=3 => (rng.gen_range(1..50u32)) as f64 / 50.0,
                _ => {
                    let rate = rates[rng.gen_range(0..rates.len())];
                    rng.gen_range(1..100_000u32) as f64 / rate
                }
            };
        }
        if n % 7 == 0 {
            // ties: copy one time over others
            let v = times[rng.gen_range(0..Channel::COUNT)];
            for t in times.iter_mut() {
                if rng.gen_bool(0.5) {
                    *t = v;
                }
            }
        }
        if n % 1000 == 0 {
            times = [f64::INFINITY; Channel::COUNT];
        }
        let (ta, ma) = earliest(&times);
        let (tb, mb) = earliest_scan(&times);
        assert_eq!((ta.to_bits(), ma), (tb.to_bits(), mb), "{times:?}");
    }
}
