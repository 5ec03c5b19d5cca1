//! Decode + fuse throughput: MAVLink bytes of a realistic sensor mix → frames → measurements →
//! the navigator, on one core. Target ≥ 100 000 input messages per second.
//!
//! `cargo bench -p auvnav-mavlink-bridge --bench throughput -- --warm-up-time 1 --measurement-time 3`

#![allow(clippy::field_reassign_with_default)]

use std::hint::black_box;
use std::time::Instant;

use auvnav_bridge::bridge::{Core, Estimator, LogLevel};
use auvnav_bridge::config::{ClockMode, Config};
use auvnav_bridge::framing::{encode_v2, FrameParser, MAX_FRAME};
use auvnav_bridge::simulate::Emulator;
use auvnav_model::nav::Navigator;
use auvnav_model::{Measurement, MeasurementKind, State12};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::Vector3;

/// A 60 s circle at 1 m/s, 5 m deep, with the paper's sensor mix: attitude, gyro and IMU
/// velocity at 50 Hz, DVL 5 Hz, depth 10 Hz, two buoys' ranges at 1 Hz each.
fn stream() -> (Vec<Vec<u8>>, usize) {
    let mut emu = Emulator::new(Config::default());
    let mut out = Vec::new();
    let mut frame = [0u8; MAX_FRAME];
    let mut seq = 0u8;
    let buoys = [
        Vector3::new(-100.0, -50.0, 0.0),
        Vector3::new(-100.0, 50.0, 0.0),
    ];
    let mut ms = Vec::new();
    for k in 0..3000 {
        let t = k as f64 * 0.02;
        let psi = t / 20.0;
        let p = Vector3::new(20.0 * psi.sin(), 20.0 * (1.0 - psi.cos()), 5.0);
        ms.push(Measurement {
            t,
            kind: MeasurementKind::Attitude(Vector3::new(0.0, 0.0, psi)),
        });
        ms.push(Measurement {
            t,
            kind: MeasurementKind::AngularRate(Vector3::new(0.0, 0.0, 0.05)),
        });
        ms.push(Measurement {
            t,
            kind: MeasurementKind::ImuVelocity(Vector3::new(1.0, 0.0, 0.0)),
        });
        if k % 10 == 0 {
            ms.push(Measurement {
                t,
                kind: MeasurementKind::Dvl {
                    u: 1.0,
                    v: 0.0,
                    w: Some(0.0),
                },
            });
        }
        if k % 5 == 0 {
            ms.push(Measurement {
                t,
                kind: MeasurementKind::Depth(5.0),
            });
        }
        if k % 50 == 0 {
            let b = (k / 50) % 2;
            ms.push(Measurement {
                t,
                kind: MeasurementKind::SlantRange {
                    buoy: b,
                    range: (p - buoys[b]).norm(),
                    buoy_position: buoys[b],
                    emitted: None,
                },
            });
        }
    }
    for m in &ms {
        if let Some((mut h, msg)) = emu.message(m) {
            h.sequence = seq;
            seq = seq.wrapping_add(1);
            let n = encode_v2(h, &msg, None, &mut frame);
            out.push(frame[..n].to_vec());
        }
    }
    let n = out.len();
    (out, n)
}

fn config() -> Config {
    let mut c = Config::default();
    c.timing.clock = ClockMode::Source;
    c.initial_state = Some(vec![
        0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ]);
    c.buoys = vec![
        auvnav_bridge::config::BuoyConfig {
            beacon_id: 1,
            sysid: 101,
            compid: None,
        },
        auvnav_bridge::config::BuoyConfig {
            beacon_id: 2,
            sysid: 102,
            compid: None,
        },
    ];
    c
}

/// Parser + decoder + clock + a no-op estimator: the bridge's own cost.
struct Null(auvnav_model::nav::Estimate);
impl Estimator for Null {
    fn push(
        &mut self,
        m: &Measurement,
    ) -> Result<Option<auvnav_bridge::bridge::Innovation>, auvnav_bridge::bridge::PushError> {
        self.0.t = m.t;
        Ok(None)
    }
    fn estimate(&self) -> &auvnav_model::nav::Estimate {
        &self.0
    }
}

fn run_core<E: Estimator>(core: &mut Core<E>, frames: &[Vec<u8>]) -> u64 {
    let mut parser = FrameParser::new();
    let mut out = Vec::with_capacity(8);
    let now = Instant::now();
    for f in frames {
        parser.push_datagram(f, None, &mut |fr| {
            core.on_frame(true, &fr.header, &fr.msg, now, &mut out)
        });
        out.clear();
    }
    core.counters.fused
}

fn bench(c: &mut Criterion) {
    let (frames, n) = stream();
    let mut g = c.benchmark_group("bridge");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("decode", |b| {
        b.iter(|| {
            let mut core = Core::new(
                config(),
                Box::new(|t0| {
                    Null(auvnav_model::nav::Estimate {
                        t: t0,
                        state: State12::zeros(),
                        covariance: auvnav_model::Cov12::identity().into(),
                        health: Default::default(),
                        biases: Default::default(),
                    })
                }),
                Instant::now(),
                LogLevel::Error,
                None,
            );
            black_box(run_core(&mut core, &frames))
        })
    });
    let cfg = config();
    let x0 = auvnav_bridge::bridge::initial_state(&cfg);
    let nav_cfg = cfg.nav_config();
    g.bench_function("decode_fuse", |b| {
        b.iter(|| {
            let nc = nav_cfg.clone();
            let mut core = Core::new(
                config(),
                Box::new(move |t0| Navigator::new(&nc, &x0, t0)),
                Instant::now(),
                LogLevel::Error,
                None,
            );
            black_box(run_core(&mut core, &frames))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
