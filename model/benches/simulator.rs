//! Simulator throughput: the 300 s paper scenario (truth + sensors at the Table 6 rates).
//! Criterion's throughput is set to the simulated duration, so its `elem/s` figure reads
//! directly as simulated seconds per wall-clock second (target ≥ 20 000).
//!
//! `cargo bench -p auvnav-model --bench simulator -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use auvnav_model::scenario::Scenario;
use auvnav_model::sim::Simulation;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn paper(c: &mut Criterion) {
    let scenario = Scenario::paper();
    let mut group = c.benchmark_group("simulator");
    group.throughput(Throughput::Elements(scenario.duration as u64));
    group.sample_size(20);
    // The demo's pattern: 1 s advances, the output Vec cleared and reused.
    group.bench_function("paper_300s_1s_chunks", |b| {
        let mut out = Vec::with_capacity(1024);
        b.iter(|| {
            let mut sim = Simulation::new(&scenario, 1);
            let mut n = 0usize;
            for k in 1..=(scenario.duration as u64) {
                out.clear();
                sim.advance(k as f64, &mut out);
                n += out.len();
            }
            black_box((n, sim.truth().vehicle))
        })
    });
    // An FMU's pattern: 0.01 s communication steps.
    group.bench_function("paper_300s_fmu_0.01s_steps", |b| {
        let mut out = Vec::with_capacity(64);
        b.iter(|| {
            let mut sim = Simulation::new(&scenario, 1);
            let mut n = 0usize;
            for k in 1..=(scenario.duration as u64 * 100) {
                out.clear();
                sim.advance(k as f64 * 0.01, &mut out);
                n += out.len();
            }
            black_box((n, sim.truth().vehicle))
        })
    });
    group.finish();
}

criterion_group!(benches, paper);
criterion_main!(benches);
