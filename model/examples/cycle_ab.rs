//! A/B tools for the filter's performance work (not part of the library). Build one copy per
//! commit (`cargo build --release -p auvnav-model --example cycle_ab`, copy the binary) and
//! run the copies alternately: at this machine's load that resolves a few per cent where
//! criterion does not.
//!
//! - `cycle_ab cycle tight|paper|field CHUNKS`: the bench's 50 Hz cycle (as `benches/filter.rs`),
//!   the navigator warmed 500 cycles, then CHUNKS chunks of 100 consecutive cycles from a
//!   clone of it; thread CPU time per chunk; prints the p25 per cycle in ns (`field`: the
//!   default mode configured as for the field scenario, command noise and c_D on). Each cycle's
//!   measurements are pushed as one batch (`Navigator::push_all`); `cycle1`: one `push` each.
//! - `cycle_ab fuse CHUNKS [g]`: the measurement side alone: the cycle's measurements fused
//!   into a copy of the warmed default-mode filter (no prediction), 100 rounds per chunk;
//!   p25 per fuse in ns (`g`: every gate at 0, so each update stops after its gate).
//! - `cycle_ab pfuse CHUNKS`: paper mode's measurement side alone: the cycle's attitude,
//!   rate, depth and (combined) velocity fused into a copy of the warmed paper-mode filter's
//!   state and covariance (no prediction), 100 rounds per chunk; p25 per fusion in ns.
//! - `cycle_ab dump paper|field tight|paper SEED FILE`: a 300 s mission, every 0.02 s the
//!   12-state estimate, its covariance and (default mode) the augmented state and P, as f64.
//! - `cycle_ab mission paper|field tight|paper SEED REPS`: REPS 300 s missions (as `dump`,
//!   without the dump), thread CPU time of each; prints the p25 in ms.
//! - `cycle_ab compare FILE_A FILE_B`: max |Δ| of the position estimate and of everything.
//! - `cycle_ab truth paper|field tight|paper SEED FILE`: the mission of `dump`, every 0.02 s
//!   the truth's vehicle state [η; ν] and its six thruster codes, as f64 (18 a record).
//! - `cycle_ab compare-truth FILE_A FILE_B`: max |Δ| of the true position, of the whole true
//!   state and of the codes between two `truth` files.
//! - `cycle_ab sim paper|field SEED REPS`: REPS 300 s simulations alone (truth, controller and
//!   sensors, `Simulation::advance` in 1 s chunks as `benches/simulator.rs`), thread CPU time of
//!   each; prints the p25 in ms.

use auvnav_model::measurement::{Measurement, MeasurementKind};
use auvnav_model::mission::{Mission, MissionOptions};
use auvnav_model::nav::{FilterMode, NavConfig, ProcessKind};
use auvnav_model::scenario::Scenario;
use std::hint::black_box;
use std::io::Write;

#[path = "../benches/support/thread_cpu.rs"]
mod thread_cpu;
use thread_cpu::thread_cpu;
#[path = "../benches/support/cycle.rs"]
mod workload;
use workload::{cycle, field_config, warmed, warmed_with};

/// The scenario (`field`, else paper) of a[2] and the filter tuned for it in the mode of a[3].
fn scenario_and_config(a: &[String]) -> (Scenario, NavConfig) {
    let scenario = match a[2].as_str() {
        "field" => Scenario::field(),
        _ => Scenario::paper(),
    };
    let cfg = NavConfig {
        mode: mode_of(&a[3]),
        ..NavConfig::tuned_for(&scenario)
    };
    (scenario, cfg)
}

/// The mission and output file of `dump` and `truth`: `SCENARIO MODE SEED FILE` from a[2..6].
fn dump_mission(a: &[String]) -> (Mission, std::io::BufWriter<std::fs::File>) {
    let (scenario, cfg) = scenario_and_config(a);
    let seed: u64 = a[4].parse().unwrap();
    let m = Mission::new(&scenario, seed, &cfg, MissionOptions::estimates_only());
    let out = std::io::BufWriter::new(std::fs::File::create(&a[5]).unwrap());
    (m, out)
}

fn mode_of(s: &str) -> FilterMode {
    match s {
        "paper" => FilterMode::Paper,
        _ => FilterMode::Tight,
    }
}

/// The lower quartile of `runs` timed calls of `body`, each on a fresh `setup()` made outside
/// the timing, in thread-CPU nanoseconds divided by `per` (the operations one call performs).
/// The quartile rather than the median: on a shared machine the noise only ever adds time.
fn p25<S>(
    runs: usize,
    per: f64,
    mut setup: impl FnMut() -> S,
    mut body: impl FnMut(&mut S),
) -> f64 {
    let mut t = Vec::with_capacity(runs);
    for _ in 0..runs {
        let mut state = setup();
        let start = thread_cpu().unwrap();
        body(&mut state);
        t.push((thread_cpu().unwrap() - start).as_nanos() as f64 / per);
    }
    t.sort_by(f64::total_cmp);
    t[t.len() / 4]
}

/// [`p25`] of 100 rounds of `round` per run, each run on a copy of `filter`, per operation
/// (`ops_per_round` fusions a round).
fn p25_of_rounds<F: Clone>(
    runs: usize,
    ops_per_round: usize,
    filter: &F,
    mut round: impl FnMut(&mut F),
) -> f64 {
    let per = 100.0 * ops_per_round as f64;
    p25(
        runs,
        per,
        || filter.clone(),
        |f| {
            for _ in 0..100 {
                round(f)
            }
        },
    )
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    match a.get(1).map(String::as_str) {
        Some(c @ ("cycle" | "cycle1")) => {
            let one_at_a_time = c == "cycle1";
            let chunks: usize = a[3].parse().unwrap();
            let warm = match a[2].as_str() {
                // the default mode as the field scenario configures it
                "field" => warmed_with(&field_config()),
                m => warmed(mode_of(m), ProcessKind::Vehicle),
            };
            let cycles: Vec<Vec<Measurement>> = (500..600).map(cycle).collect();
            let ns = p25(
                chunks,
                100.0,
                || warm.clone(),
                |nav| {
                    for c in &cycles {
                        if one_at_a_time {
                            for m in c {
                                let _ = black_box(nav.push(m));
                            }
                        } else {
                            nav.push_all(c, |_, r| {
                                black_box(r);
                            });
                        }
                    }
                },
            );
            println!("{ns:.1}");
        }
        Some("fuse") => {
            // the measurement side alone: the cycle's measurements fused into a copy of the
            // warmed default-mode filter (no prediction), 100 rounds per chunk
            let chunks: usize = a[2].parse().unwrap();
            let nav = warmed(FilterMode::Tight, ProcessKind::Vehicle);
            let f0 = nav.augmented().unwrap().clone();
            let cfg = nav.config().clone();
            let g = if a.len() > 3 { 0.0 } else { f64::INFINITY };
            let gates = [g; 4];
            let ctx = auvnav_model::nav::tight::Context::default();
            let kinds: Vec<MeasurementKind> =
                cycle(550).into_iter().skip(1).map(|m| m.kind).collect();
            let ns = p25_of_rounds(chunks, kinds.len(), &f0, |f| {
                for k in &kinds {
                    let _ = black_box(f.fuse(k, &cfg, &gates, &ctx));
                }
            });
            println!("{ns:.1}");
        }
        Some("pfuse") => {
            let chunks: usize = a[2].parse().unwrap();
            let nav = warmed(FilterMode::Paper, ProcessKind::Vehicle);
            let cfg = nav.config().clone();
            // the filter's x̂, P and held velocity, copied per chunk
            let e = nav.estimate();
            let f0 = (
                e.state,
                e.covariance,
                auvnav_model::nav::paper::PaperFilter::default(),
            );
            let kinds: Vec<MeasurementKind> = cycle(550)
                .into_iter()
                .filter(|m| {
                    matches!(
                        m.kind,
                        MeasurementKind::Attitude(_)
                            | MeasurementKind::AngularRate(_)
                            | MeasurementKind::Depth(_)
                    )
                })
                .map(|m| m.kind)
                .collect();
            let vel = [Some(1.0), Some(0.001), Some(0.0)];
            let ns = p25_of_rounds(chunks, kinds.len() + 1, &f0, |(x, p, f)| {
                let mut f = f.view(x, p);
                for k in &kinds {
                    let _ = black_box(f.fuse_direct(k, &cfg));
                }
                let _ = black_box(f.fuse_rows(auvnav_model::state::U, &vel, &cfg));
            });
            println!("{ns:.1}");
        }
        Some("mission") => {
            let (scenario, cfg) = scenario_and_config(&a);
            let seed: u64 = a[4].parse().unwrap();
            let reps: usize = a[5].parse().unwrap();
            let opts = MissionOptions::estimates_only();
            let ms = p25(
                reps,
                1e6,
                || (),
                |_| {
                    let mut m = Mission::new(&scenario, seed, &cfg, opts);
                    m.run_to_end();
                    black_box(m.summary());
                },
            );
            println!("{ms:.2}");
        }
        Some("dump") => {
            let (mut m, mut out) = dump_mission(&a);
            let mut k = 0u64;
            let put = |v: &[f64], out: &mut std::io::BufWriter<std::fs::File>| {
                for x in v {
                    out.write_all(&x.to_le_bytes()).unwrap();
                }
            };
            while !m.finished() {
                k += 1;
                m.step_to(k as f64 * 0.02);
                let e = m.estimate();
                put(e.state.as_slice(), &mut out);
                put(e.covariance.as_slice(), &mut out);
                if let Some(f) = m.navigator().augmented() {
                    put(f.x.as_slice(), &mut out);
                    put(f.covariance().as_slice(), &mut out);
                }
            }
        }
        Some("compare") => {
            let ra = std::fs::read(&a[2]).unwrap();
            let rb = std::fs::read(&a[3]).unwrap();
            assert_eq!(ra.len(), rb.len(), "lengths differ");
            let f = |r: &[u8]| -> Vec<f64> {
                r.chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                    .collect()
            };
            let (va, vb) = (f(&ra), f(&rb));
            // a default-mode record carries the augmented state and its covariance too
            const NA: usize = auvnav_model::nav::tight::N;
            let rec = if va.len() % (12 + 144 + NA + NA * NA) == 0 {
                12 + 144 + NA + NA * NA
            } else {
                12 + 144
            };
            let (mut dpos, mut dall, mut rel) = (0.0f64, 0.0f64, 0.0f64);
            let mut same = 0usize;
            for (i, (x, y)) in va.iter().zip(&vb).enumerate() {
                let d = (x - y).abs();
                same += usize::from(x.to_bits() == y.to_bits());
                if i % rec < 3 {
                    dpos = dpos.max(d);
                }
                dall = dall.max(d);
                rel = rel.max(d / x.abs().max(1e-300));
            }
            println!(
                "records {} max|dpos| {:.3e} max|d| {:.3e} max rel {:.3e} identical {}/{}",
                va.len() / rec,
                dpos,
                dall,
                rel,
                same,
                va.len()
            );
        }
        Some("truth") => {
            let (mut m, mut out) = dump_mission(&a);
            let mut k = 0u64;
            while !m.finished() {
                k += 1;
                m.step_to(k as f64 * 0.02);
                let t = m.truth();
                for x in t.vehicle.iter().chain(t.codes.iter()) {
                    out.write_all(&x.to_le_bytes()).unwrap();
                }
            }
        }
        Some("compare-truth") => {
            let f = |path: &str| -> Vec<f64> {
                std::fs::read(path)
                    .unwrap()
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                    .collect()
            };
            let (va, vb) = (f(&a[2]), f(&a[3]));
            assert_eq!(va.len(), vb.len(), "lengths differ");
            let (mut dpos, mut dstate, mut dcode) = (0.0f64, 0.0f64, 0.0f64);
            let mut same = 0usize;
            for (i, (x, y)) in va.iter().zip(&vb).enumerate() {
                let d = (x - y).abs();
                same += usize::from(x.to_bits() == y.to_bits());
                match i % 18 {
                    0..=2 => dpos = dpos.max(d),
                    3..=11 => {}
                    _ => dcode = dcode.max(d),
                }
                if i % 18 < 12 {
                    dstate = dstate.max(d);
                }
            }
            println!(
                "records {} max|dpos| {:.3e} max|dstate| {:.3e} max|dcode| {:.3e} identical {}/{}",
                va.len() / 18,
                dpos,
                dstate,
                dcode,
                same,
                va.len()
            );
        }
        Some("sim") => {
            let scenario = match a[2].as_str() {
                "field" => Scenario::field(),
                _ => Scenario::paper(),
            };
            let seed: u64 = a[3].parse().unwrap();
            let reps: usize = a[4].parse().unwrap();
            let mut out = Vec::with_capacity(1024);
            let ms = p25(
                reps,
                1e6,
                || (),
                |_| {
                    let mut sim = auvnav_model::sim::Simulation::new(&scenario, seed);
                    for k in 1..=(scenario.duration as u64) {
                        out.clear();
                        sim.advance(k as f64, &mut out);
                    }
                    black_box(sim.truth().vehicle);
                },
            );
            println!("{ms:.3}");
        }
        _ => eprintln!(
            "usage: cycle_ab cycle|fuse|pfuse|mission|dump|compare|truth|compare-truth|sim ..."
        ),
    }
}
