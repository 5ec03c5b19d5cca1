//! Simulator throughput: the 300 s paper scenario (truth + sensors at the Table 6 rates).
//! Criterion's throughput is the simulated duration, so `elem/s` reads directly as simulated
//! seconds per second (target ≥ 20 000). Two clocks: wall time (criterion's default) and this
//! thread's CPU time (CLOCK_THREAD_CPUTIME_ID), which stays meaningful on a shared
//! machine where other processes steal the core.
//!
//! `cargo bench -p auvnav-model --bench simulator -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

#[path = "support/thread_cpu.rs"]
mod thread_cpu;

use auvnav_model::scenario::Scenario;
use auvnav_model::sensors::{SensorSuite, World};
use auvnav_model::sim::Simulation;
use auvnav_model::State12;
use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use nalgebra::Vector3;

/// CPU time of the benchmarking thread, ns.
struct CpuTime;

/// This thread's CPU time, ns (CLOCK_THREAD_CPUTIME_ID: nanosecond resolution, unlike the
/// scheduler-tick granularity of /proc/thread-self/schedstat, which could read zero for a
/// short iteration).
fn thread_cpu_ns() -> u64 {
    thread_cpu::thread_cpu().map_or(0, |d| d.as_nanos() as u64)
}

struct NsFormatter;

impl ValueFormatter for NsFormatter {
    fn scale_values(&self, ns: f64, values: &mut [f64]) -> &'static str {
        let (f, unit) = if ns < 1e3 {
            (1.0, "ns")
        } else if ns < 1e6 {
            (1e-3, "µs")
        } else if ns < 1e9 {
            (1e-6, "ms")
        } else {
            (1e-9, "s")
        };
        values.iter_mut().for_each(|v| *v *= f);
        unit
    }
    fn scale_throughputs(&self, _typical: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match *t {
            Throughput::Elements(n) => n as f64,
            _ => 1.0,
        };
        values.iter_mut().for_each(|v| *v = n * 1e9 / *v);
        "sim-s/cpu-s"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, i: u64) -> u64 {
        thread_cpu_ns().saturating_sub(i)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &NsFormatter
    }
}

fn cases<M: Measurement>(group: &mut BenchmarkGroup<'_, M>, scenario: &Scenario) {
    group.throughput(Throughput::Elements(scenario.duration as u64));
    group.sample_size(20);
    // The demo's pattern: 1 s advances, the output Vec cleared and reused.
    group.bench_function("paper_300s_1s_chunks", |b| {
        let mut out = Vec::with_capacity(1024);
        b.iter(|| {
            let mut sim = Simulation::new(scenario, 1);
            let mut n = 0usize;
            for k in 1..=(scenario.duration as u64) {
                out.clear();
                sim.advance(k as f64, &mut out);
                n += out.len();
            }
            black_box((n, sim.truth().vehicle))
        })
    });
    // The sensor side alone: every channel at its rate against a frozen world.
    group.bench_function("sensors_only_300s", |b| {
        let pos: Vec<Vector3<f64>> = scenario
            .buoys
            .iter()
            .map(|b| Vector3::from(b.position))
            .collect();
        let x = State12::from_element(0.1);
        let codes = [10.0; 6];
        let mut out = Vec::with_capacity(1024);
        b.iter(|| {
            let mut s = SensorSuite::new(&scenario.sensors, &scenario.buoys, &pos, 1);
            let world = World {
                x: &x,
                codes: &codes,
                buoys: &scenario.buoys,
                buoy_positions: &pos,
            };
            let mut n = 0usize;
            loop {
                let (c, t) = s.next();
                if t > scenario.duration {
                    break;
                }
                if out.len() > 512 {
                    n += out.len();
                    out.clear();
                }
                s.emit(c, &world, &mut out);
            }
            black_box(n + out.len())
        })
    });
    // An FMU's pattern: 0.01 s communication steps.
    group.bench_function("paper_300s_fmu_0.01s_steps", |b| {
        let mut out = Vec::with_capacity(64);
        b.iter(|| {
            let mut sim = Simulation::new(scenario, 1);
            let mut n = 0usize;
            for k in 1..=(scenario.duration as u64 * 100) {
                out.clear();
                sim.advance(k as f64 * 0.01, &mut out);
                n += out.len();
            }
            black_box((n, sim.truth().vehicle))
        })
    });
}

fn wall(c: &mut Criterion<WallTime>) {
    let scenario = Scenario::paper();
    let mut group = c.benchmark_group("simulator");
    cases(&mut group, &scenario);
    group.finish();
}

fn cpu(c: &mut Criterion<CpuTime>) {
    let scenario = Scenario::paper();
    let mut group = c.benchmark_group("simulator_cpu");
    cases(&mut group, &scenario);
    group.finish();
}

criterion_group!(wall_benches, wall);
criterion_group! {
    name = cpu_benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = cpu
}
criterion_main!(wall_benches, cpu_benches);
