//! The simulator's parts timed one by one (not part of the library): where a 0.02 s step of
//! the 300 s paper simulation goes, in thread-CPU nanoseconds, as a budget beside callgrind's
//! instruction counts (which do not show what a part costs in time: its chains of dependent
//! operations, its divisions and calls).
//!
//! ```text
//! cargo run --release -p auvnav-model --example sim_parts [REPS]
//! cargo run --release -p auvnav-model --example sim_parts hash
//! ```
//!
//! `hash`: the bit-identity check of a simulator change: an FNV-1a hash of every
//! measurement (postcard bytes) and of the true vehicle, buoys, codes and currents at every
//! 0.1 s of the 300 s paper, paper-disturbed, field and survey scenarios (seeds 1–3 each),
//! one line per run, to diff against the same command on the commit before.
//!
//! A 300 s paper simulation (seed 1) is recorded first: the truth and its codes at each of the
//! 15 000 steps. Each part then runs over the recorded inputs, one call per step as the
//! simulator makes it; each figure is the lower quartile of REPS (default 20) passes, per
//! call. The calls of a pass are independent of each other (recorded inputs), so a figure is
//! the part's cost with the next call's work free to overlap it, as in the simulator, where
//! the other parts' work sits between.
//!
//! - `step`: the whole simulation (`Simulation::advance` in 1 s chunks), per step.
//! - `controller`: `WaypointController::codes` at the recorded state (its three `sin_cos`
//!   included, which the simulator shares with the RK4 step).
//! - `inversion`: `Thrusters::codes_for_forces` of the six forces the recorded codes give.
//! - `thrust`: τ = T·F(codes) (`Vehicle::thrust`), once per step when the codes change.
//! - `rk4`: one RK4 step (`Vehicle::rk4_step_with`, the trig given).
//! - `eq6`: one evaluation of eq. (6) (`Vehicle::derivative_with`, the trig given).
//! - `stepped`: the stages' sines and cosines by angle addition (`EulerTrig::stepped`).
//! - `sin_cos`: the three `sin_cos` of a state (`EulerTrig::new`).

use auvnav_model::controller::WaypointController;
use auvnav_model::scenario::Scenario;
use auvnav_model::sim::Simulation;
use auvnav_model::vehicle::kinematics::EulerTrig;
use auvnav_model::vehicle::Vehicle;
use std::hint::black_box;

#[path = "../benches/support/thread_cpu.rs"]
mod thread_cpu;
use thread_cpu::thread_cpu;

/// The lower quartile of `reps` timed passes of `pass`, in thread-CPU ns per call (`calls`
/// calls a pass).
fn p25(reps: usize, calls: usize, mut pass: impl FnMut() -> f64) -> f64 {
    let mut t = Vec::with_capacity(reps);
    for _ in 0..reps {
        let start = thread_cpu().expect("thread CPU time");
        black_box(pass());
        t.push((thread_cpu().expect("thread CPU time") - start).as_nanos() as f64 / calls as f64);
    }
    t.sort_by(f64::total_cmp);
    t[t.len() / 4]
}

/// FNV-1a over bytes.
fn fnv(h: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *h ^= *b as u64;
        *h = h.wrapping_mul(0x100_0000_01b3);
    }
}

/// The `hash` mode (see the module doc).
fn hashes() {
    for (name, sc) in [
        ("paper", Scenario::paper()),
        ("paper-disturbed", Scenario::paper_disturbed()),
        ("field", Scenario::field()),
        ("survey", Scenario::survey()),
    ] {
        for seed in 1..=3 {
            let mut sim = Simulation::new(&sc, seed);
            let mut h = 0xcbf2_9ce4_8422_2325u64;
            let mut out = Vec::new();
            let mut count = 0usize;
            for k in 1..=3000u64 {
                out.clear();
                sim.advance(k as f64 * 0.1, &mut out);
                count += out.len();
                fnv(&mut h, &postcard::to_allocvec(&out).expect("postcard"));
                let tr = sim.truth();
                let values = tr
                    .vehicle
                    .iter()
                    .chain(tr.buoys.iter().flat_map(|b| b.iter()))
                    .chain(tr.codes.iter())
                    .chain(tr.current.iter())
                    .chain(tr.current_at_vehicle.iter());
                for v in values {
                    fnv(&mut h, &v.to_bits().to_le_bytes());
                }
            }
            println!("{name} seed {seed}: {count} measurements, hash {h:#018x}");
        }
    }
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some("hash") {
        return hashes();
    }
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let sc = Scenario::paper();
    let h = sc.step;
    let steps = (sc.duration / h).round() as usize;
    let mut sim = Simulation::new(&sc, 1);
    let mut out = Vec::new();
    let (mut xs, mut codes) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    for k in 1..=steps {
        sim.advance(k as f64 * h, &mut out);
        out.clear();
        xs.push(sim.truth().vehicle);
        codes.push(sim.truth().codes);
    }
    let v = Vehicle::new(sc.vehicle.clone());
    let target = sc.target();
    let current = sc.current.at_vehicle();
    let trigs: Vec<EulerTrig> = xs
        .iter()
        .map(|x| EulerTrig::new(x[3], x[4], x[5]))
        .collect();
    let taus: Vec<_> = codes.iter().map(|c| v.thrust(c)).collect();
    let forces: Vec<[f64; 6]> = codes.iter().map(|c| v.thrusters.forces(c)).collect();
    let n = xs.len();

    let step = p25(reps.min(10), n, || {
        let mut sim = Simulation::new(&sc, 1);
        let mut out = Vec::with_capacity(1024);
        for k in 1..=(sc.duration as u64) {
            out.clear();
            sim.advance(k as f64, &mut out);
        }
        sim.truth().vehicle[0]
    });
    let controller = p25(reps, n, || {
        let mut c = WaypointController::for_vehicle(sc.controller.clone(), &sc.vehicle);
        xs.iter()
            .map(|x| c.codes(black_box(x), &target, h)[0])
            .sum()
    });
    let inversion = p25(reps, n, || {
        forces
            .iter()
            .map(|f| v.thrusters.codes_for_forces(black_box(f))[0])
            .sum()
    });
    let thrust = p25(reps, n, || {
        codes.iter().map(|c| v.thrust(black_box(c))[0]).sum()
    });
    let rk4 = p25(reps, n, || {
        (0..n)
            .map(|i| v.rk4_step_with(black_box(&xs[i]), &trigs[i], &taus[i], &current, h)[0])
            .sum()
    });
    let eq6 = p25(reps, n, || {
        (0..n)
            .map(|i| v.derivative_with(black_box(&xs[i]), &trigs[i], &taus[i], &current)[0])
            .sum()
    });
    let stepped = p25(reps, n, || {
        (0..n)
            .map(|i| {
                let x = black_box(&xs[i]);
                let to = [x[3] + 1e-3, x[4] - 1e-3, x[5] + 2e-3];
                let t = trigs[i].stepped([x[3], x[4], x[5]], to);
                t.phi.0 + t.theta.1 + t.psi.0
            })
            .sum()
    });
    let sin_cos = p25(reps, n, || {
        xs.iter()
            .map(|x| {
                let t = EulerTrig::new(black_box(x[3]), x[4], x[5]);
                t.phi.0 + t.theta.1 + t.psi.0
            })
            .sum()
    });
    println!(
        "ns per call (p25 of {reps}): step {step:.1}, controller {controller:.1}, inversion \
         {inversion:.1}, thrust {thrust:.1}, rk4 {rk4:.1}, eq6 {eq6:.1}, stepped {stepped:.1}, \
         sin_cos {sin_cos:.1}"
    );
}
