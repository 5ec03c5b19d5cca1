//! Filter benchmarks: one 50 Hz cycle of the default (tight) mode — predict + the updates due
//! in that cycle, pushed as one batch (`Navigator::push_all`) — and a 300 s paper-scenario
//! mission with the filter (simulated seconds per wall second = 300 / time per iteration). The `*_cpu_time` variants time the calling
//! thread's CPU time instead of wall time, which other processes on a shared machine inflate.
//!
//! `cargo bench -p auvnav-model --bench filter -- --warm-up-time 1 --measurement-time 3`

use auvnav_model::measurement::Measurement;
use auvnav_model::mission::{Mission, MissionOptions};
use auvnav_model::nav::{FilterMode, NavConfig, ProcessKind};
use auvnav_model::scenario::Scenario;
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::hint::black_box;
use std::time::{Duration, Instant};

#[path = "support/thread_cpu.rs"]
mod thread_cpu;
use thread_cpu::thread_cpu;
#[path = "support/cycle.rs"]
mod workload;
use workload::{cycle, field_config, warmed, warmed_with};

fn filter_cycle(c: &mut Criterion) {
    for (name, process) in [
        ("tight_cycle_50hz_vehicle_model", ProcessKind::Vehicle),
        (
            "tight_cycle_50hz_constant_velocity",
            ProcessKind::ConstantVelocity,
        ),
    ] {
        // a cycle with the DVL (every other one) and one without; ranges add 2 scalars/s
        let with_dvl = cycle(502);
        let without = cycle(503);
        c.bench_function(&format!("{name}_with_dvl"), |b| {
            let nav = warmed(FilterMode::Tight, process);
            b.iter_batched_ref(
                || nav.clone(),
                |n| {
                    n.push_all(&with_dvl, |_, r| {
                        black_box(r);
                    })
                },
                BatchSize::SmallInput,
            )
        });
        c.bench_function(&format!("{name}_without_dvl"), |b| {
            let nav = warmed(FilterMode::Tight, process);
            b.iter_batched_ref(
                || nav.clone(),
                |n| {
                    n.push_all(&without, |_, r| {
                        black_box(r);
                    })
                },
                BatchSize::SmallInput,
            )
        });
    }
}

/// Consecutive cycles (DVL every other one, ranges every 50th) on one navigator, timed by
/// thread CPU time where the OS gives it (wall time otherwise): the load-independent figure.
/// Both modes (`paper_cycle_…`: the article's filter on the same measurements), and the
/// default mode as the field scenario configures it (`field_cycle_…`).
fn filter_cycle_cpu(c: &mut Criterion) {
    if thread_cpu().is_none() {
        return;
    }
    let cycles: Vec<Vec<Measurement>> = (500..600).map(cycle).collect();
    for (name, warm) in [
        (
            "tight_cycle_50hz_vehicle_model_cpu_time",
            warmed(FilterMode::Tight, ProcessKind::Vehicle),
        ),
        (
            "paper_cycle_50hz_vehicle_model_cpu_time",
            warmed(FilterMode::Paper, ProcessKind::Vehicle),
        ),
        // the default mode as the field scenario configures it: the process noise from the
        // commanded thrust and the vertical-current state on (both off in the default config)
        ("field_cycle_50hz_cpu_time", warmed_with(&field_config())),
    ] {
        c.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut spent = Duration::ZERO;
                let mut left = iters as usize;
                while left > 0 {
                    // the measurement times repeat after 100 cycles: restart from a copy of
                    // the warmed state (not timed; one clock reading per 100 cycles)
                    let mut nav = warm.clone();
                    let n = left.min(cycles.len());
                    let start = thread_cpu().unwrap();
                    for cyc in &cycles[..n] {
                        nav.push_all(cyc, |_, r| {
                            black_box(r);
                        });
                    }
                    spent += thread_cpu().unwrap() - start;
                    left -= n;
                }
                spent
            })
        });
    }
}

fn paper_mission(c: &mut Criterion) {
    let scenario = Scenario::paper();
    let mut g = c.benchmark_group("mission");
    g.sample_size(10);
    for mode in [FilterMode::Tight, FilterMode::Paper] {
        let cfg = NavConfig {
            mode,
            ..NavConfig::tuned_for(&scenario)
        };
        g.bench_function(
            format!("paper_300s_{mode:?}_cpu_time").to_lowercase(),
            |b| {
                b.iter_custom(|iters| {
                    let start = thread_cpu().unwrap_or_default();
                    let wall = Instant::now();
                    for _ in 0..iters {
                        let opts = MissionOptions::estimates_only();
                        let mut m = Mission::new(&scenario, 1, &cfg, opts);
                        m.run_to_end();
                        black_box(m.estimate().state);
                    }
                    match thread_cpu() {
                        Some(t) => t - start,
                        None => wall.elapsed(),
                    }
                })
            },
        );
        g.bench_function(format!("paper_300s_{mode:?}").to_lowercase(), |b| {
            b.iter(|| {
                let opts = MissionOptions::estimates_only();
                let mut m = Mission::new(&scenario, 1, &cfg, opts);
                m.run_to_end();
                black_box(m.estimate().state)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, filter_cycle, filter_cycle_cpu, paper_mission);
criterion_main!(benches);
