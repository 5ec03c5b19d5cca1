//! Navigator tests on synthetic constant-velocity trajectories (independent of the vehicle
//! model and the simulator): bad input, gating, invariants, accuracy, buoy loss, baseline
//! crossing, re-initialisation, MRC pairing, serialization.

use super::*;
use crate::measurement::{Measurement, MeasurementKind};
use crate::state::State12;
use nalgebra::Vector3;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A straight track at constant body velocity and heading; buoys fixed at the surface.
struct Track {
    p0: Vector3<f64>,
    psi: f64,
    speed: f64,
    buoys: [Vector3<f64>; 2],
}

impl Track {
    fn truth(&self, t: f64) -> State12 {
        let mut x = State12::zeros();
        x[0] = self.p0.x + self.speed * t * self.psi.cos();
        x[1] = self.p0.y + self.speed * t * self.psi.sin();
        x[2] = self.p0.z;
        x[5] = self.psi;
        x[6] = self.speed;
        x
    }

    /// Measurements in (t0, t1] at the paper's rates: 50 Hz IMU/attitude/rates/depth,
    /// 25 Hz DVL, 1 Hz ranges (to buoys not in `lost`).
    fn measurements(
        &self,
        cfg: &NavConfig,
        k0: usize,
        k1: usize,
        rng: &mut ChaCha8Rng,
        lost: impl Fn(f64, usize) -> bool,
    ) -> Vec<Measurement> {
        let mut out = Vec::new();
        let n = |s: f64, rng: &mut ChaCha8Rng| Normal::new(0.0, s).unwrap().sample(rng);
        for k in k0..k1 {
            let t = k as f64 * 0.02;
            let x = self.truth(t);
            let v3 = |a: f64, b: f64, c: f64| Vector3::new(a, b, c);
            // states i..i + 3 of the truth plus noise of σ s, drawn in row order
            let noisy = |i: usize, s: f64, rng: &mut ChaCha8Rng| {
                v3(x[i] + n(s, rng), x[i + 1] + n(s, rng), x[i + 2] + n(s, rng))
            };
            let (si, sa) = (cfg.sigma_imu_velocity, cfg.sigma_attitude);
            for kind in [
                MeasurementKind::ImuVelocity(noisy(6, si, rng)),
                MeasurementKind::Attitude(noisy(3, sa, rng)),
            ] {
                out.push(Measurement { t, kind });
            }
            let sr = cfg.sigma_rate;
            out.push(Measurement {
                t,
                kind: MeasurementKind::AngularRate(v3(n(sr, rng), n(sr, rng), n(sr, rng))),
            });
            out.push(Measurement {
                t,
                kind: MeasurementKind::Depth(x[2] + n(cfg.sigma_depth, rng)),
            });
            if k % 2 == 0 {
                out.push(Measurement {
                    t,
                    kind: MeasurementKind::Dvl {
                        u: x[6] + n(cfg.sigma_dvl, rng),
                        v: x[7] + n(cfg.sigma_dvl, rng),
                        w: Some(x[8] + n(cfg.sigma_dvl, rng)),
                    },
                });
            }
            if k % 50 == 0 {
                for (i, b) in self.buoys.iter().enumerate() {
                    if lost(t, i) {
                        continue;
                    }
                    let p = Vector3::new(x[0], x[1], x[2]);
                    out.push(Measurement {
                        t,
                        kind: MeasurementKind::SlantRange {
                            buoy: i,
                            range: (p - b).norm() + n(cfg.sigma_range, rng),
                            buoy_position: *b,
                            emitted: None,
                        },
                    });
                }
            }
        }
        out
    }
}

fn cv_config(mode: FilterMode) -> NavConfig {
    NavConfig {
        mode,
        process: ProcessKind::ConstantVelocity,
        imu_bias_sigma: 0.0,
        attitude_bias_sigma: 0.0,
        rate_bias_sigma: 0.0,
        range_scale_sigma: 0.0,
        range_bias_sigma: 0.0,
        current_sigma: 0.0,
        sigma_buoy_position: 0.0,
        // the buoys of these tracks do not move
        surface_current_sigma: 0.0,
        buoy_walk_sigma: 0.0,
        ..NavConfig::default()
    }
}

fn track() -> Track {
    Track {
        p0: Vector3::new(0.0, 0.0, 15.0),
        psi: 0.5,
        speed: 1.0,
        buoys: [
            Vector3::new(-20.0, 60.0, 0.0),
            Vector3::new(80.0, 60.0, 0.0),
        ],
    }
}

/// Runs `secs` seconds and returns (horizontal RMS error, max position σ seen, navigator).
fn run(
    cfg: &NavConfig,
    tr: &Track,
    secs: f64,
    seed: u64,
    lost: impl Fn(f64, usize) -> bool + Copy,
) -> (f64, f64, Navigator) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let x0 = tr.truth(0.0);
    let mut nav = Navigator::new(cfg, &x0, 0.0);
    let steps = (secs / 0.02) as usize;
    let ms = tr.measurements(cfg, 0, steps, &mut rng, lost);
    let mut se = 0.0;
    let mut n = 0.0;
    let mut max_sigma: f64 = 0.0;
    for m in &ms {
        let _ = nav.push(m);
        let e = nav.estimate();
        assert!(e.state.iter().all(|v| v.is_finite()));
        let truth = tr.truth(e.t);
        if e.t > 5.0 {
            se += (e.state[0] - truth[0]).powi(2) + (e.state[1] - truth[1]).powi(2);
            n += 1.0;
        }
        max_sigma = max_sigma
            .max(e.covariance[(0, 0)].sqrt())
            .max(e.covariance[(1, 1)].sqrt());
    }
    ((se / n).sqrt(), max_sigma, nav)
}

fn snapshot(nav: &Navigator) -> Vec<u8> {
    postcard::to_allocvec(nav).unwrap()
}

#[test]
fn bad_input_is_rejected_with_reason_and_state_unchanged() {
    let cfg = cv_config(FilterMode::Tight);
    let mut nav = Navigator::new(&cfg, &track().truth(0.0), 1.0);
    let before = snapshot(&nav);
    let cases = [
        (
            Measurement {
                t: 1.5,
                kind: MeasurementKind::Depth(f64::NAN),
            },
            "non_finite",
        ),
        (
            Measurement {
                t: 1.5,
                kind: MeasurementKind::ImuVelocity(Vector3::new(1.0, f64::INFINITY, 0.0)),
            },
            "non_finite",
        ),
        (
            Measurement {
                t: f64::NAN,
                kind: MeasurementKind::Depth(1.0),
            },
            "non_finite",
        ),
        (
            Measurement {
                t: 0.5,
                kind: MeasurementKind::Depth(15.0),
            },
            "out_of_order",
        ),
        (
            Measurement {
                t: 1.5,
                kind: MeasurementKind::SlantRange {
                    buoy: 7,
                    range: 30.0,
                    buoy_position: Vector3::zeros(),
                    emitted: None,
                },
            },
            "unknown_buoy",
        ),
        (
            Measurement {
                t: 1.5,
                kind: MeasurementKind::SlantRange {
                    buoy: 0,
                    range: -3.0,
                    buoy_position: Vector3::zeros(),
                    emitted: None,
                },
            },
            "negative_range",
        ),
    ];
    for (m, reason) in cases {
        let err = nav.push(&m).unwrap_err();
        let got = match err {
            Rejection::NonFinite { .. } => "non_finite",
            Rejection::OutOfOrder { t, now } => {
                assert_eq!((t, now), (0.5, 1.0));
                "out_of_order"
            }
            Rejection::UnknownBuoy { buoy, buoys } => {
                assert_eq!((buoy, buoys), (7, 2));
                "unknown_buoy"
            }
            Rejection::NegativeRange { range, .. } => {
                assert_eq!(range, -3.0);
                "negative_range"
            }
            other => panic!("unexpected {other}"),
        };
        assert_eq!(got, reason);
        // the filter state is untouched (health counters aside)
        let mut probe: Navigator = postcard::from_bytes(&before).unwrap();
        probe.estimate.health = nav.estimate.health.clone();
        assert_eq!(snapshot(&probe), snapshot(&nav), "{reason}");
    }
    let r = &nav.estimate().health.rejected_by_reason;
    assert_eq!(
        (
            r.non_finite,
            r.out_of_order,
            r.unknown_buoy,
            r.negative_range
        ),
        (3, 1, 1, 1)
    );
    assert_eq!(nav.estimate().health.rejected, 6);
    assert!(nav.predict_to(0.2).is_err());
}

#[test]
fn gated_outlier_does_not_move_the_state() {
    let cfg = cv_config(FilterMode::Tight);
    let tr = track();
    let (_, _, mut nav) = run(&cfg, &tr, 20.0, 3, |_, _| false);
    let t = nav.time() + 0.02;
    let mut predicted = nav.clone();
    predicted.predict_to(t).unwrap();
    let x = tr.truth(t);
    let p = Vector3::new(x[0], x[1], x[2]);
    let outlier = Measurement {
        t,
        kind: MeasurementKind::SlantRange {
            buoy: 0,
            range: (p - tr.buoys[0]).norm() + 5.0,
            buoy_position: tr.buoys[0],
            emitted: None,
        },
    };
    match nav.push(&outlier) {
        Err(Rejection::Gated { nis, threshold, .. }) => assert!(nis > threshold),
        other => panic!("expected a gate rejection, got {other:?}"),
    }
    assert_eq!(nav.estimate().state, predicted.estimate().state);
    assert_eq!(nav.estimate().covariance, predicted.estimate().covariance);
    assert_eq!(nav.estimate().health.rejected_by_reason.gated, 1);
    assert_eq!(nav.estimate().health.consecutive_range_rejections, 1);
}

#[test]
fn tight_mode_tracks_a_synthetic_track_consistently() {
    let cfg = cv_config(FilterMode::Tight);
    let (rms, _, nav) = run(&cfg, &track(), 60.0, 1, |_, _| false);
    // 1 Hz ranges with σ = 1 cm and HDOP ≈ 1.5–3 plus DVL dead reckoning: a few cm
    assert!(rms < 0.05, "horizontal RMS {rms}");
    let h = &nav.estimate().health;
    assert!(h.ok);
    assert_eq!(h.rejected_by_reason.refused, 0);
    // a 5σ gate should almost never fire on clean data
    assert!(h.rejected_by_reason.gated <= 2, "{h:?}");
    // 60 s: 3000 cycles of IMU, attitude, rates, depth; 1500 DVL; 60 pings × 2 buoys
    let slant = Channel::SlantRange;
    assert_eq!(
        h.accepted_by_channel[slant] + h.rejected_by_channel[slant],
        120
    );
    assert_eq!(h.accepted_by_channel[Channel::Dvl], 1500);
    assert_eq!(h.accepted_by_channel[Channel::Depth], 3000);
    assert_eq!(h.accepted, h.accepted_by_channel.values().sum::<u64>());
    assert!(h.since_range[0].unwrap() < 1.0 && h.since_range[2].is_none());
}

#[test]
fn paper_mode_runs_and_reports_fixes() {
    let cfg = cv_config(FilterMode::Paper);
    let tr = track();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut nav = Navigator::new(&cfg, &tr.truth(0.0), 0.0);
    let mut fixes = 0;
    for m in tr.measurements(&cfg, 0, 1000, &mut rng, |_, _| false) {
        if let Ok(f) = nav.push(&m) {
            if let Some(fix) = f.fix {
                fixes += 1;
                assert!(fix.hdop > 1.0 && fix.hdop < 10.0);
            }
        }
        assert!(nav.estimate().state.iter().all(|v| v.is_finite()));
    }
    assert_eq!(fixes, 20);
    // Q = 0: the covariance shrinks monotonically
    let e = nav.estimate();
    assert!(e.covariance[(0, 0)] < 0.1);
    let err =
        ((e.state[0] - tr.truth(e.t)[0]).powi(2) + (e.state[1] - tr.truth(e.t)[1]).powi(2)).sqrt();
    assert!(err < 0.5, "{err}");
}

#[test]
fn mrc_pairs_imu_and_dvl_and_never_reuses_a_held_value() {
    let cfg = cv_config(FilterMode::Paper);
    let mut nav = Navigator::new(&cfg, &State12::zeros(), 0.0);
    let imu = Measurement {
        t: 0.02,
        kind: MeasurementKind::ImuVelocity(Vector3::new(1.1, 0.0, 0.0)),
    };
    let dvl = Measurement {
        t: 0.02,
        kind: MeasurementKind::Dvl {
            u: 1.0,
            v: 0.0,
            w: None,
        },
    };
    assert_eq!(nav.push(&imu).unwrap().action, Action::Held);
    let before = nav.clone();
    let fused = nav.push(&dvl).unwrap();
    assert_eq!(fused.action, Action::Fused);
    assert_eq!(fused.dof, 3);
    // the update used the MRC value of eq. (36): with P = I, R_u = 0.25, the u estimate
    // moves by K·(ũ − û), K = p/(p + r)
    let s2i = cfg.sigma_imu_velocity.powi(2);
    let s2d = cfg.sigma_dvl.powi(2);
    let u_mrc = (s2d * 1.1 + s2i * 1.0) / (s2i + s2d);
    let p = before.estimate().covariance[(6, 6)];
    let k = p / (p + cfg.paper_r[6]);
    let want = before.estimate().state[6] + k * (u_mrc - before.estimate().state[6]);
    assert!((nav.estimate().state[6] - want).abs() < 1e-12);
    // time moves on without new velocity samples: nothing is fused again
    let before = nav.clone();
    nav.predict_to(0.04).unwrap();
    let mut pred = before.clone();
    pred.predict_to(0.04).unwrap();
    assert_eq!(nav.estimate().state, pred.estimate().state);
    // a lone IMU sample is fused alone once time moves past it
    nav.push(&Measurement {
        t: 0.06,
        kind: MeasurementKind::ImuVelocity(Vector3::new(1.0, 0.0, 0.0)),
    })
    .unwrap();
    let p_before = nav.estimate().covariance[(6, 6)];
    nav.predict_to(0.08).unwrap();
    assert!(nav.estimate().covariance[(6, 6)] < p_before);
}

#[test]
fn survives_a_buoy_loss_and_recovers() {
    let cfg = cv_config(FilterMode::Tight);
    let tr = track();
    let lost = |t: f64, i: usize| i == 1 && (20.0..80.0).contains(&t);
    let (rms, max_sigma, nav) = run(&cfg, &tr, 120.0, 2, lost);
    assert!(rms < 0.3, "horizontal RMS {rms}");
    assert!(max_sigma < 2.0, "{max_sigma}");
    let e = nav.estimate();
    let truth = tr.truth(e.t);
    assert!((e.state[0] - truth[0]).abs() < 0.1 && (e.state[1] - truth[1]).abs() < 0.1);
    assert!(e.health.ok);
}

#[test]
fn buoy_loss_marks_the_solution_degraded() {
    let cfg = cv_config(FilterMode::Tight);
    let (_, _, nav) = run(&cfg, &track(), 40.0, 2, |t, i| i == 1 && t > 20.0);
    let h = &nav.estimate().health;
    assert!(!h.ok);
    assert!(h.since_range[1].unwrap() > 15.0);
    assert!(h.since_range[0].unwrap() < 1.1);
}

#[test]
fn crossing_the_baseline_keeps_the_track() {
    let cfg = cv_config(FilterMode::Tight);
    // heading north-east straight through the baseline y = 60 between the buoys
    let tr = Track {
        p0: Vector3::new(0.0, 20.0, 15.0),
        psi: std::f64::consts::FRAC_PI_2,
        speed: 1.0,
        buoys: [
            Vector3::new(-20.0, 60.0, 0.0),
            Vector3::new(80.0, 60.0, 0.0),
        ],
    };
    let (rms, _, nav) = run(&cfg, &tr, 80.0, 4, |_, _| false);
    assert!(rms < 0.1, "{rms}");
    assert_eq!(nav.estimate().health.reinitialisations, 0);
}

#[test]
fn reinitialises_after_a_run_of_rejected_ranges() {
    let cfg = NavConfig {
        init_variance: 1e-4,
        ..cv_config(FilterMode::Tight)
    };
    let tr = track();
    let mut x0 = tr.truth(0.0);
    x0[0] += 15.0; // far off, and the filter is (wrongly) sure of it
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut nav = Navigator::new(&cfg, &x0, 0.0);
    let mut reinit = None;
    for m in tr.measurements(&cfg, 0, 1500, &mut rng, |_, _| false) {
        if let Ok(f) = nav.push(&m) {
            if f.action == Action::Reinitialised && reinit.is_none() {
                reinit = Some(m.t);
            }
        }
    }
    let t = reinit.expect("re-initialised");
    assert!((2.0..=6.0).contains(&t), "{t}");
    let e = nav.estimate();
    let truth = tr.truth(e.t);
    assert!(((e.state[0] - truth[0]).powi(2) + (e.state[1] - truth[1]).powi(2)).sqrt() < 0.1);
    assert!(e.health.reinitialisations >= 1);
}

#[test]
fn serialized_navigator_continues_bit_identically() {
    let cfg = cv_config(FilterMode::Tight);
    let tr = track();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let ms = tr.measurements(&cfg, 0, 600, &mut rng, |_, _| false);
    let mut a = Navigator::new(&cfg, &tr.truth(0.0), 0.0);
    for m in &ms[..1000] {
        let _ = a.push(m);
    }
    let mut b: Navigator = postcard::from_bytes(&snapshot(&a)).unwrap();
    for m in &ms[1000..] {
        let ra = a.push(m).map(|f| f.nis);
        let rb = b.push(m).map(|f| f.nis);
        assert_eq!(ra, rb);
    }
    assert_eq!(snapshot(&a), snapshot(&b));
}

fn is_spd(p: &crate::state::Cov12) -> bool {
    (p - p.transpose()).abs().max() == 0.0 && p.cholesky().is_some()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(20231847), ..ProptestConfig::default() })]
    #[test]
    fn covariance_stays_symmetric_pd_for_plausible_input(
        seed in 0u64..1000,
        paper in proptest::bool::ANY,
        ops in proptest::collection::vec((0usize..7, -3f64..3.0, 0.0f64..0.5), 1..80),
    ) {
        let mode = if paper { FilterMode::Paper } else { FilterMode::Tight };
        let cfg = cv_config(mode);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // a plausible start: |angles| ≤ 0.3 rad, |rates| ≤ 0.1 rad/s (pitch rates of 1 rad/s
        // reach the Euler singularity within the run, where no Euler-angle EKF is defined)
        let mut nav = Navigator::new(&cfg, &State12::from_fn(|i, _| {
            let s = if (3..6).contains(&i) { 0.3 } else if i >= 9 { 0.1 } else { 2.0 };
            rng.gen_range(-s..s)
        }), 0.0);
        let mut t = 0.0;
        for (kind, v, dt) in ops {
            t += dt;
            let b = Vector3::new(v, -v * 0.5, 0.0);
            let vv = Vector3::new(v, v * 0.1, -v * 0.01);
            let kind = match kind {
                0 => MeasurementKind::ImuVelocity(vv),
                1 => MeasurementKind::Attitude(vv * 0.01),
                2 => MeasurementKind::AngularRate(vv * 0.001),
                3 => MeasurementKind::Dvl { u: v, v: -v, w: None },
                4 => MeasurementKind::Depth(v),
                5 => MeasurementKind::SlantRange { buoy: (seed % 2) as usize, range: 10.0 * v.abs(), buoy_position: b * 20.0, emitted: None },
                _ => {
                    nav.predict_to(t).unwrap();
                    continue;
                }
            };
            let _ = nav.push(&Measurement { t, kind });
            let e = nav.estimate();
            prop_assert!(e.state.iter().all(|x| x.is_finite()));
            prop_assert!(e.covariance.iter().all(|x| x.is_finite()));
            prop_assert!(is_spd(&e.covariance), "{}", *e.covariance);
            if let Some(f) = nav.augmented() {
                prop_assert!(f.covariance().cholesky().is_some());
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(20231847), ..ProptestConfig::default() })]
    #[test]
    fn never_nan_for_any_finite_input(
        seed in 0u64..1000,
        paper in proptest::bool::ANY,
        ops in proptest::collection::vec((0usize..7, -1e6f64..1e6, 0.0f64..5.0), 1..80),
    ) {
        let mode = if paper { FilterMode::Paper } else { FilterMode::Tight };
        let cfg = cv_config(mode);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut nav = Navigator::new(&cfg, &State12::from_fn(|_, _| rng.gen_range(-1.0..1.0)), 0.0);
        let mut t = 0.0;
        for (kind, v, dt) in ops {
            t += dt;
            let b = Vector3::new(v, -v * 0.5, 0.0);
            let vv = Vector3::new(v, v * 0.1, -v * 0.01);
            let kind = match kind {
                0 => MeasurementKind::ImuVelocity(vv),
                1 => MeasurementKind::Attitude(vv * 0.01),
                2 => MeasurementKind::AngularRate(vv * 0.001),
                3 => MeasurementKind::Dvl { u: v, v: -v, w: None },
                4 => MeasurementKind::Depth(v),
                5 => MeasurementKind::SlantRange { buoy: (seed % 2) as usize, range: v.abs(), buoy_position: b, emitted: None },
                _ => {
                    nav.predict_to(t).unwrap();
                    continue;
                }
            };
            let _ = nav.push(&Measurement { t, kind });
            let e = nav.estimate();
            prop_assert!(e.state.iter().all(|x| x.is_finite()));
            prop_assert!(e.covariance.iter().all(|x| x.is_finite()));
            prop_assert!((*e.covariance - e.covariance.transpose()).abs().max() == 0.0);
            prop_assert!((0..12).all(|i| e.covariance[(i, i)] > 0.0));
        }
    }
}

/// Truth from the vehicle model itself (RK4 at 0.01 s, constant codes, no current), sensors
/// white at the paper's rates: the default mode with the vehicle process model.
#[test]
fn tight_mode_with_the_vehicle_process_model() {
    let cfg = NavConfig {
        process: ProcessKind::Vehicle,
        ..cv_config(FilterMode::Tight)
    };
    let (rms, nees, _) = vehicle_track(&cfg, Vector3::zeros());
    assert!(rms < 0.05, "horizontal RMS {rms}");
    // a single run's time-averaged 2-D NEES (correlated samples): a loose but failing bound
    assert!(nees > 0.5 && nees < 5.0, "NEES {nees}");
}

/// With a water current the vehicle model mispredicts ν̇ unless the current is estimated;
/// the current states make the default mode consistent again and find the current.
#[test]
fn current_states_estimate_the_water_current() {
    let current = Vector3::new(0.2, -0.1, 0.0);
    let base = NavConfig {
        process: ProcessKind::Vehicle,
        ..cv_config(FilterMode::Tight)
    };
    let with = NavConfig {
        current_sigma: 0.3,
        ..base.clone()
    };
    let (rms_with, nees_with, nav) = vehicle_track(&with, current);
    let (rms_without, nees_without, _) = vehicle_track(&base, current);
    eprintln!("current: with states RMS {rms_with:.4} NEES {nees_with:.2}; without RMS {rms_without:.4} NEES {nees_without:.2}");
    let c = nav.estimate().biases.current;
    assert!((c - current).norm() < 0.03, "estimated current {c}");
    assert!(nees_with < 5.0, "{nees_with}");
    assert!(rms_with <= rms_without, "{rms_with} vs {rms_without}");
}

/// Runs the default mode along a vehicle-model truth with `current`; returns (horizontal
/// RMS, mean 2-D NEES, navigator).
fn vehicle_track(cfg: &NavConfig, current: Vector3<f64>) -> (f64, f64, Navigator) {
    vehicle_track_biased(cfg, current, false, Vector3::zeros()).0
}

/// As [`vehicle_track`], optionally with Gauss–Markov biases on the IMU velocity and attitude
/// channels drawn from the configuration's bias models, and the constant `gyro_bias` (rad/s)
/// on every angular-rate sample; also returns the mean 12-D NEES and the mean NEES of the
/// rates (p, q, r, 3 degrees of freedom), both after 5 s.
fn vehicle_track_biased(
    cfg: &NavConfig,
    current: Vector3<f64>,
    biased: bool,
    gyro_bias: Vector3<f64>,
) -> ((f64, f64, Navigator), f64, f64) {
    use crate::vehicle::Vehicle;
    let vehicle = Vehicle::mmt300();
    let codes = [90.0, 95.0, 90.0, 85.0, 0.0, 0.0];
    let tau = vehicle.thrust(&codes);
    let buoys = [
        Vector3::new(-20.0, 60.0, 0.0),
        Vector3::new(80.0, 60.0, 0.0),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let n = |s: f64, rng: &mut ChaCha8Rng| Normal::new(0.0, s).unwrap().sample(rng);
    let mut x = State12::zeros();
    x[2] = 12.0;
    let mut nav = Navigator::new(cfg, &x, 0.0);
    nav.push(&Measurement {
        t: 0.0,
        kind: MeasurementKind::ThrusterCodes(codes),
    })
    .unwrap();
    let (mut se, mut cnt, mut nees_sum, mut nees12, mut nees_rate) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let gm = |s: f64, tau: f64, b: f64, rng: &mut ChaCha8Rng| {
        let a = (-0.02 / tau).exp();
        a * b + n(s * (1.0 - a * a).sqrt(), rng)
    };
    let scale = if biased { 1.0 } else { 0.0 };
    let mut bi = Vector3::from_fn(|_, _| scale * n(cfg.imu_bias_sigma.max(1e-300), &mut rng));
    let mut ba = Vector3::from_fn(|_, _| scale * n(cfg.attitude_bias_sigma.max(1e-300), &mut rng));
    for k in 1..=6000u64 {
        x = vehicle.rk4_step(&x, &tau, &current, 0.01);
        if k % 2 != 0 {
            continue;
        }
        let t = k as f64 * 0.01;
        let c = k / 2;
        for i in 0..3 {
            bi[i] = scale * gm(cfg.imu_bias_sigma, cfg.imu_bias_tau, bi[i], &mut rng);
            ba[i] = scale
                * gm(
                    cfg.attitude_bias_sigma,
                    cfg.attitude_bias_tau,
                    ba[i],
                    &mut rng,
                );
        }
        let v3 = |a: f64, b: f64, d: f64| Vector3::new(a, b, d);
        let mut ms = vec![
            MeasurementKind::ImuVelocity(v3(
                x[6] + bi.x + n(cfg.sigma_imu_velocity, &mut rng),
                x[7] + bi.y + n(cfg.sigma_imu_velocity, &mut rng),
                x[8] + bi.z + n(cfg.sigma_imu_velocity, &mut rng),
            )),
            MeasurementKind::Attitude(v3(
                x[3] + ba.x + n(cfg.sigma_attitude, &mut rng),
                x[4] + ba.y + n(cfg.sigma_attitude, &mut rng),
                x[5] + ba.z + n(cfg.sigma_attitude, &mut rng),
            )),
            MeasurementKind::AngularRate(v3(
                x[9] + gyro_bias.x + n(cfg.sigma_rate, &mut rng),
                x[10] + gyro_bias.y + n(cfg.sigma_rate, &mut rng),
                x[11] + gyro_bias.z + n(cfg.sigma_rate, &mut rng),
            )),
            MeasurementKind::Depth(x[2] + n(cfg.sigma_depth, &mut rng)),
        ];
        if c % 2 == 0 {
            ms.push(MeasurementKind::Dvl {
                u: x[6] + n(cfg.sigma_dvl, &mut rng),
                v: x[7] + n(cfg.sigma_dvl, &mut rng),
                w: None,
            });
        }
        if c % 50 == 0 {
            for (i, b) in buoys.iter().enumerate() {
                let p = Vector3::new(x[0], x[1], x[2]);
                ms.push(MeasurementKind::SlantRange {
                    buoy: i,
                    range: (p - b).norm() + n(cfg.sigma_range, &mut rng),
                    buoy_position: *b,
                    emitted: None,
                });
            }
        }
        for kind in ms {
            let _ = nav.push(&Measurement { t, kind });
        }
        let e = nav.estimate();
        if t > 5.0 {
            let ex = e.state[0] - x[0];
            let ey = e.state[1] - x[1];
            se += ex * ex + ey * ey;
            cnt += 1.0;
            let p2 = e.covariance.fixed_view::<2, 2>(0, 0).into_owned();
            let ev = nalgebra::Vector2::new(ex, ey);
            nees_sum += ev.dot(&(p2.try_inverse().unwrap() * ev));
            let mut e12 = crate::metrics::table::error(&x, &e.state);
            e12[5] = crate::angle::wrap_pi(e12[5]);
            nees12 += crate::metrics::consistency::nees(&e12, &e.covariance).unwrap_or(f64::NAN);
            let er = e12.fixed_rows::<3>(9).into_owned();
            let pr = e.covariance.fixed_view::<3, 3>(9, 9).into_owned();
            nees_rate += er.dot(&(pr.try_inverse().unwrap() * er));
        }
    }
    // the vehicle moved: at 60 s it is tens of metres from the start
    assert!(x[0].hypot(x[1]) > 30.0, "{x}");
    let rms = (se / cnt).sqrt();
    let nees = nees_sum / cnt;
    eprintln!("vehicle-model track: horizontal RMS {rms:.4} m, mean 2-D NEES {nees:.3}");
    assert_eq!(nav.estimate().health.rejected_by_reason.refused, 0);
    ((rms, nees, nav), nees12 / cnt, nees_rate / cnt)
}

/// The vehicle-model configuration for `vehicle_track_biased`, whose truth has no range bias
/// or buoy-position noise and whose buoys do not move.
fn vehicle_track_config() -> NavConfig {
    NavConfig {
        process: ProcessKind::Vehicle,
        range_bias_sigma: 0.0,
        range_scale_sigma: 0.0,
        sigma_buoy_position: 0.0,
        surface_current_sigma: 0.0,
        buoy_walk_sigma: 0.0,
        ..NavConfig::default()
    }
}

/// Biased IMU and attitude channels (the eq. 24–25 Gauss–Markov models): the default
/// configuration, whose bias states model them, stays accurate and consistent in all 12
/// navigation states.
#[test]
fn bias_states_keep_the_default_mode_consistent() {
    let cfg = vehicle_track_config();
    let current = Vector3::new(0.15, 0.05, 0.0);
    let ((rms, nees2, nav), nees12, _) =
        vehicle_track_biased(&cfg, current, true, Vector3::zeros());
    eprintln!(
        "biased sensors: RMS {rms:.4} m, 2-D NEES {nees2:.2}, 12-D NEES {nees12:.2}, biases {:?}",
        nav.estimate().biases
    );
    assert!(rms < 0.05, "{rms}");
    assert!(nees2 > 0.5 && nees2 < 5.0, "{nees2}");
    assert!(nees12 > 4.0 && nees12 < 24.0, "{nees12}");
}

/// A gyro bias (the angular-rate channel's Gauss–Markov bias, three states since N = 32) is
/// recovered, and the navigation states stay consistent. A constant offset of 2–3 σ_g on each
/// gyro axis (the truth's rates are otherwise exact) along the vehicle-model track: the
/// attitude separates it from the rate (eq. 2 integrates the rate, the AHRS reads the
/// attitude), so after 60 s each bias estimate is within 3σ of its own variance and within
/// 25 % of the offset, and the 12-D NEES mean is at most 12 (not overconfident). Measured:
/// with the states the estimate is within 0.23 mrad/s (σ 0.28 mrad/s) on every axis, 12-D
/// NEES 6.55, rate NEES 2.10, RMS 0.0075 m; without them (the rate row without its bias
/// column, the bias variance added to R as before) 12-D NEES 17.78, rate NEES 3.10, RMS
/// 0.0127 m.
#[test]
fn a_gyro_bias_is_recovered_and_the_rates_stay_consistent() {
    let cfg = NavConfig {
        rate_bias_sigma: 1e-3,
        rate_bias_tau: 500.0,
        ..vehicle_track_config()
    };
    let bias = Vector3::new(2e-3, -2.5e-3, 3e-3);
    let ((rms, _, nav), nees12, nees_rate) =
        vehicle_track_biased(&cfg, Vector3::new(0.15, 0.05, 0.0), false, bias);
    let f = nav.augmented().expect("default mode");
    let p = f.covariance();
    let est = f.x.fixed_rows::<3>(tight::GYRO_BIAS).into_owned();
    eprintln!(
        "gyro bias {bias:?}: estimated {est:?}, σ {:?}; rate NEES {nees_rate:.2}, 12-D NEES \
         {nees12:.2}, RMS {rms:.4} m",
        (0..3)
            .map(|i| p[(tight::GYRO_BIAS + i, tight::GYRO_BIAS + i)].sqrt())
            .collect::<Vec<_>>()
    );
    for i in 0..3 {
        let sigma = p[(tight::GYRO_BIAS + i, tight::GYRO_BIAS + i)].sqrt();
        let err = (est[i] - bias[i]).abs();
        assert!(
            err <= 3.0 * sigma,
            "axis {i}: {} vs {} (σ {sigma})",
            est[i],
            bias[i]
        );
        assert!(
            err <= 0.25 * bias[i].abs(),
            "axis {i}: {} vs {}",
            est[i],
            bias[i]
        );
    }
    assert!(nees12 <= 12.0, "12-D NEES {nees12}");
    assert!(nees_rate > 1.0 && nees_rate < 6.0, "rate NEES {nees_rate}");
    assert!(rms < 0.05, "{rms}");
}

/// A default-mode state away from every singularity (no angle near ±π, vehicle off the
/// buoys), with non-zero biases, range scale, currents and buoy states so that every term of
/// every row is exercised.
fn fd_state() -> tight::StateN {
    let mut x = tight::StateN::zeros();
    let nav = [
        12.0, -7.0, 14.0, 0.05, -0.08, 0.6, 1.3, 0.1, -0.04, 0.01, -0.02, 0.03,
    ];
    for (i, v) in nav.iter().enumerate() {
        x[i] = *v;
    }
    for i in 0..3 {
        x[tight::IMU_BIAS + i] = 0.01 * (i as f64 + 1.0);
        x[tight::ATT_BIAS + i] = -0.002 * (i as f64 + 1.0);
        x[tight::GYRO_BIAS + i] = 4e-4 * (i as f64 - 1.0);
    }
    x[tight::RANGE_SCALE] = 8e-4;
    x[tight::CURRENT] = 0.12;
    x[tight::CURRENT + 1] = -0.05;
    x[tight::SURFACE] = 0.15;
    x[tight::SURFACE + 1] = 0.05;
    for (i, b) in [(-20.0, 60.0, 0.04), (80.0, 60.0, -0.03)]
        .iter()
        .enumerate()
    {
        let bi = tight::buoy_index(i).unwrap();
        x[bi] = b.0;
        x[bi + 1] = b.1;
        x[bi + 2] = b.2;
    }
    x
}

/// Every measurement the default mode fuses, with values near but not equal to h(x).
fn fd_measurements() -> Vec<MeasurementKind> {
    let v = |a: f64, b: f64, c: f64| Vector3::new(a, b, c);
    let mut out = vec![
        MeasurementKind::ImuVelocity(v(1.2, 0.2, 0.0)),
        MeasurementKind::Attitude(v(0.04, -0.1, 0.65)),
        MeasurementKind::AngularRate(v(0.0, -0.01, 0.02)),
        MeasurementKind::Dvl {
            u: 1.25,
            v: 0.05,
            w: None,
        },
        MeasurementKind::Dvl {
            u: 1.25,
            v: 0.05,
            w: Some(-0.03),
        },
        MeasurementKind::Depth(14.2),
        MeasurementKind::BuoyFix {
            buoy: 0,
            position: v(-19.0, 61.0, 0.0),
        },
        MeasurementKind::BuoyFix {
            buoy: 1,
            position: v(81.0, 58.5, 0.0),
        },
    ];
    // ranges to the buoys with states, and to buoys without (their position from the ping:
    // above, beside and below the vehicle's depth)
    for (buoy, b) in [
        (0, v(-20.0, 60.0, 0.0)),
        (1, v(80.0, 60.0, 0.5)),
        (2, v(12.5, -7.2, 30.0)),
        (3, v(-40.0, -90.0, 2.0)),
    ] {
        let x = fd_state();
        let range = (v(x[0], x[1], x[2]) - b).norm() + 0.3;
        out.push(MeasurementKind::SlantRange {
            buoy,
            range,
            buoy_position: b,
            emitted: None,
        });
    }
    out
}

/// Every Jacobian row of `tight::batch` against central differences of h(x) = z − y (the
/// innovation at a fixed z), column by column over the whole augmented state: the row's
/// non-zeros and its zeros both. Each measurement is checked in the instantaneous reading
/// and by time of flight with a late arrival (buoy at emission 0.07 s before reception,
/// vehicle displaced since reception), where the buoy rows also depend on the surface
/// current.
#[test]
fn tight_measurement_rows_match_finite_differences() {
    let cfg = NavConfig::default();
    let x = fd_state();
    let contexts = [
        tight::Context {
            buoy_var: 0.3,
            ..tight::Context::default()
        },
        tight::Context {
            buoy_var: 0.3,
            lag: 0.07 + 0.2,
            displacement: Vector3::new(0.26, 0.03, -0.01),
            extra_var: 1e-4,
        },
    ];
    let mut checked = 0;
    for ctx in &contexts {
        for kind in fd_measurements() {
            let b = tight::batch_with(&x, &kind, &cfg, ctx).expect("every kind here has rows");
            assert!(b.m >= 1);
            for j in 0..tight::N {
                let h = 1e-6 * (1.0 + x[j].abs());
                let (mut xp, mut xm) = (x, x);
                xp[j] += h;
                xm[j] -= h;
                let bp = tight::batch_with(&xp, &kind, &cfg, ctx).unwrap();
                let bm = tight::batch_with(&xm, &kind, &cfg, ctx).unwrap();
                let mut e = tight::StateN::zeros();
                e[j] = 1.0;
                for a in 0..b.m {
                    // y = z − h(x), so ∂h/∂x_j = −∂y/∂x_j
                    let fd = -(bp.y[a] - bm.y[a]) / (2.0 * h);
                    let analytic = b.rows[a].dot(&e);
                    assert!(
                        (analytic - fd).abs() <= 1e-6 * (1.0 + analytic.abs()),
                        "{kind:?} {ctx:?} component {a}, state {j}: row {analytic} vs finite \
                         difference {fd}"
                    );
                    checked += 1;
                }
            }
        }
    }
    // 3 + 3 + 3 + 2 + 3 + 1 + 2 + 2 + 4 components, in both readings, over every state
    assert_eq!(checked, 2 * 23 * tight::N);
    // the instantaneous wrapper is the zero-lag reading
    let kind = fd_measurements()[8];
    assert_eq!(
        tight::batch(&x, &kind, &cfg, 0.3),
        tight::batch_with(&x, &kind, &cfg, &contexts[0])
    );
    // channels without an update carry no row: the codes, and fixes of buoys without states
    for kind in [
        MeasurementKind::ThrusterCodes([0.0; 6]),
        MeasurementKind::BuoyFix {
            buoy: tight::BUOY_STATES,
            position: Vector3::zeros(),
        },
    ] {
        assert!(tight::batch(&x, &kind, &cfg, 0.3).is_none());
    }
}

/// Runs `scenario` (seed `seed`) for `secs` seconds through the navigator the scenario
/// describes; calls `each` after every push with the truth and the navigator.
fn run_scenario(
    scenario: &crate::scenario::Scenario,
    seed: u64,
    secs: f64,
    mut setup: impl FnMut(&mut Navigator),
    mut each: impl FnMut(&crate::sim::Truth, &Navigator),
) -> Navigator {
    let mut sim = crate::sim::Simulation::new(scenario, seed);
    let cfg = NavConfig::tuned_for(scenario);
    let guess = crate::mission::initial_guess(&scenario.initial_state(), cfg.init_variance, seed);
    let mut nav = crate::stepper::navigator(scenario, &cfg, &guess, 0.0);
    setup(&mut nav);
    let mut out = Vec::with_capacity(64);
    let steps = (secs / 0.02).round() as u64;
    for k in 1..=steps {
        out.clear();
        sim.advance(k as f64 * 0.02, &mut out);
        for m in &out {
            let _ = nav.push(m);
        }
        each(sim.truth(), &nav);
    }
    nav
}

/// A current above the vehicle's top speed (3 m/s against its 2 m/s): the vehicle model
/// cannot explain what the sensors see, and the divergence verdict must come within 30 s —
/// never a silently wrong solution. The same mission in still water is never flagged.
#[test]
fn a_current_above_top_speed_is_flagged_within_30_s() {
    use crate::scenario::Scenario;
    // no false alarm on the shipped scenarios (the field one with its outliers, lost pings
    // and a buoy silent for 60 s; the disturbed one with gusts, thrust noise and mismatch)
    for s in [
        Scenario::paper(),
        Scenario::field(),
        Scenario::paper_disturbed(),
    ] {
        let mut first_still: Option<(f64, Divergence)> = None;
        run_scenario(
            &s,
            7,
            s.duration,
            |_| {},
            |_, nav| {
                let e = nav.estimate();
                if let (true, None) = (e.health.diverging, first_still) {
                    first_still = e.health.divergence.map(|d| (e.t, d));
                }
            },
        );
        assert_eq!(first_still, None, "false alarm in `{}`", s.name);
    }
    let mut s = Scenario::paper();
    s.current.at_vehicle = Some([3.0, 0.0, 0.0]);
    let mut first: Option<(f64, Divergence)> = None;
    let mut max_nis: f64 = 0.0;
    let (mut flagged, mut after, mut max_err) = (0u64, 0u64, 0.0f64);
    let mut resets_at_flag = 0;
    let nav = run_scenario(
        &s,
        7,
        300.0,
        |_| {},
        |tr, nav| {
            let e = nav.estimate();
            if first.is_some() {
                flagged += u64::from(e.health.diverging);
                after += 1;
            }
            max_err = max_err.max((e.state[0] - tr.vehicle[0]).hypot(e.state[1] - tr.vehicle[1]));
            max_nis = max_nis.max(e.health.windowed_nis);
            if let (true, None, Some(why)) = (e.health.diverging, first, e.health.divergence) {
                first = Some((e.t, why));
                resets_at_flag = e.health.divergence_resets;
            }
        },
    );
    let (t, why) = first.unwrap_or_else(|| panic!("never flagged; windowed NIS ≤ {max_nis}"));
    eprintln!(
        "3 m/s current flagged at t = {t:.2} s: {why}; flagged {flagged} of {after} samples \
         after that; largest horizontal error {max_err:.3} m, windowed NIS ≤ {max_nis:.2}"
    );
    assert!(t <= 30.0, "flagged only at {t} s ({why})");
    assert!(matches!(why, Divergence::CurrentAboveTopSpeed { .. }));
    // never silently off: the verdict holds for the rest of the run
    assert_eq!(flagged, after);
    let e = nav.estimate();
    assert!(e.health.diverging && !e.health.ok);
    // a world the vehicle cannot fly is not cured by re-initialising the filter, which (with
    // its current states) still tracks the vehicle carried away: no reset once flagged (the
    // onset itself, a 3 m/s current the filter's Q does not expect, may trip the NIS verdict
    // and its reset before the current states have taken it up)
    assert_eq!(e.health.divergence_resets, resets_at_flag);
    assert!(e.state.iter().all(|v| v.is_finite()));
    assert!(max_err < 1.0, "{max_err}");
}

/// `track()`'s measurements (seed 11, 2 500 steps) from a faulty DVL: a 0.3 m/s surge offset
/// from t = 20 s on, 30σ of its noise, which the IMU velocity contradicts.
fn faulty_dvl_measurements(cfg: &NavConfig) -> Vec<Measurement> {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut ms = track().measurements(cfg, 0, 2500, &mut rng, |_, _| false);
    for m in &mut ms {
        if let MeasurementKind::Dvl { u, .. } = &mut m.kind {
            if m.t >= 20.0 {
                *u += 0.3;
            }
        }
    }
    ms
}

/// A faulty DVL (a 0.3 m/s surge offset from t = 20 s on, 30σ of its noise, which the IMU
/// velocity contradicts): the windowed NIS trips the verdict within one window, the recovery
/// re-initialises the covariance, and before the fault the verdict never comes.
#[test]
fn a_faulty_sensor_trips_the_nis_verdict_and_the_recovery() {
    let cfg = cv_config(FilterMode::Tight);
    let mut nav = Navigator::new(&cfg, &track().truth(0.0), 0.0);
    let ms = faulty_dvl_measurements(&cfg);
    let mut first = None;
    for m in &ms {
        let _ = nav.push(m);
        let h = &nav.estimate().health;
        if h.diverging && first.is_none() {
            first = Some((m.t, h.divergence.unwrap()));
        }
    }
    let (t, why) = first.expect("the fault was never flagged");
    eprintln!("DVL fault at 20 s flagged at {t:.2} s: {why}");
    // within one window of the onset
    assert!(
        (20.0..20.0 + cfg.health_window).contains(&t),
        "flagged at {t}"
    );
    assert!(matches!(why, Divergence::Nis { .. }), "{why}");
    let h = &nav.estimate().health;
    assert!(h.divergence_resets >= 1);
    assert!(h.reinitialisations >= h.divergence_resets);
    assert!(nav.estimate().state.iter().all(|v| v.is_finite()));
}

/// The recovery from a divergence verdict resets the gyro-bias covariance with the
/// navigation states': at the verdict (the faulty DVL of
/// `a_faulty_sensor_trips_the_nis_verdict_and_the_recovery`, with the gyro-bias states on)
/// their variances are the initial ones and their rows are decoupled from every other state,
/// after they had learnt (a variance below 0.9 of its prior before the verdict). Before, the
/// gyro bias kept the confidence it had learnt from a diverged rate estimate. The estimate
/// reports the bias (`Biases::angular_rate`).
#[test]
fn the_recovery_resets_the_gyro_bias_states() {
    let mut cfg = cv_config(FilterMode::Tight);
    cfg.rate_bias_sigma = 1e-3;
    let mut nav = Navigator::new(&cfg, &track().truth(0.0), 0.0);
    let ms = faulty_dvl_measurements(&cfg);
    let p0 = tight::initial_covariance(&cfg);
    let reset = tight::GYRO_BIAS..tight::GYRO_BIAS + 3;
    let mut learnt = false;
    for m in &ms {
        let _ = nav.push(m);
        let f = nav.augmented().unwrap();
        let g = f.x.fixed_rows::<3>(tight::GYRO_BIAS).into_owned();
        assert_eq!(nav.estimate().biases.angular_rate, g);
        let p = f.covariance();
        if !nav.estimate().health.diverging {
            learnt |= reset.clone().any(|i| p[(i, i)] < 0.9 * p0[(i, i)]);
            continue;
        }
        assert!(learnt, "nothing to reset");
        for i in reset {
            assert_eq!(p[(i, i)], p0[(i, i)], "state {i}");
            for j in (0..tight::N).filter(|&j| j != i) {
                assert_eq!(p[(i, j)], 0.0, "({i}, {j})");
            }
        }
        return;
    }
    panic!("the fault was never flagged");
}

/// Ranges by time of flight on a 1.5 m/s track: each buoy pings on the 1 Hz grid (t_e), the
/// vehicle hears it at t_r = t_e + r/c with r = ‖p(t_r) − b(t_e)‖ (c = 1500 m/s, ≈ 0.05 s at
/// these distances). Fused as they are (`t` = reception, `emitted` = t_e) the error is that of
/// instantaneous ranges; read with the instantaneous model at the emission time (the ping's
/// schedule, as a source that ignores the travel time stamps it) the vehicle's motion during
/// the flight, u·r/c ≈ 7 cm, enters every range. Ranges delivered 0.3 s after their
/// reception are fused through the dead-reckoning history.
#[test]
fn ranges_by_time_of_flight_beat_ignoring_the_travel_time() {
    let cfg = NavConfig {
        sigma_range: 0.01,
        ..cv_config(FilterMode::Tight)
    };
    let tr = Track {
        speed: 1.5,
        ..track()
    };
    let c = 1500.0;
    let run = |mode: u8| -> f64 {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        // (arrival time, measurement): the inertial samples arrive when taken
        let mut ms: Vec<(f64, Measurement)> = tr
            .measurements(&cfg, 0, 3000, &mut rng, |_, _| true)
            .into_iter()
            .map(|m| (m.t, m))
            .collect();
        let noise = Normal::new(0.0, cfg.sigma_range).unwrap();
        for k in 1..60 {
            let te = k as f64;
            for (i, b) in tr.buoys.iter().enumerate() {
                // r = ‖p(t_e + r/c) − b‖ by fixed-point iteration (converges in a few steps)
                let mut tr_ = te;
                for _ in 0..10 {
                    let x = tr.truth(tr_);
                    tr_ = te + (Vector3::new(x[0], x[1], x[2]) - b).norm() / c;
                }
                let range = (tr_ - te) * c + noise.sample(&mut rng);
                // 0: on time; 1: delivered 0.3 s after reception (a modem's decoding
                // latency), fused through the dead-reckoning history; 2: travel time ignored
                let (arrival, t, emitted) = match mode {
                    0 => (tr_, tr_, Some(te)),
                    1 => (tr_ + 0.3, tr_, Some(te)),
                    _ => (te, te, None),
                };
                let kind = MeasurementKind::SlantRange {
                    buoy: i,
                    range,
                    buoy_position: *b,
                    emitted,
                };
                ms.push((arrival, Measurement { t, kind }));
            }
        }
        ms.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut nav = Navigator::new(&cfg, &tr.truth(0.0), 0.0);
        let (mut se, mut n) = (0.0, 0.0);
        for (_, m) in &ms {
            nav.push(m).ok();
            let e = nav.estimate();
            if e.t > 10.0 {
                let x = tr.truth(e.t);
                se += (e.state[0] - x[0]).powi(2) + (e.state[1] - x[1]).powi(2);
                n += 1.0;
            }
        }
        assert_eq!(nav.estimate().health.rejected_by_reason.out_of_order, 0);
        (se / n).sqrt()
    };
    let modelled = run(0);
    let late = run(1);
    let ignored = run(2);
    eprintln!(
        "1.5 m/s track, c = 1500 m/s: horizontal RMSE by time of flight {modelled:.4} m, \
         delivered 0.3 s late {late:.4} m, travel time ignored {ignored:.4} m"
    );
    assert!(modelled < 0.5 * ignored, "{modelled} vs {ignored}");
    assert!(modelled < 0.02, "{modelled}");
    // a late range through the history costs little against one on time
    assert!(late < 1.5 * modelled, "{late} vs {modelled}");
}
