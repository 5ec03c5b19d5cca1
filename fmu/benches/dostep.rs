//! Cost of one fmi2DoStep of 0.02 s through the exported C functions, for both models
//! (the estimate outputs `est.*` read with fmi2GetReal as an importer would; filter inputs
//! re-stamped each step so every channel is fused; every call's status is checked, so an
//! error path is never what is timed). Each also as `… cpu_time`: the thread's CPU time instead of wall
//! time (what `cargo xtask bench` reports; other processes on a shared machine inflate the
//! wall time).

use std::ffi::c_void;

use auvnav_fmu::exports::*;
use auvnav_fmu::instance::Model;
use criterion::{criterion_group, criterion_main, Criterion};

#[path = "support/fmi.rs"]
mod fmi;
use fmi::{initialise, instance, reals};
#[path = "../../model/benches/support/thread_cpu.rs"]
mod thread_cpu;
use thread_cpu::thread_cpu;

/// Steps in one 300 s mission; the benchmark restarts the instance after each (fmi2Reset and
/// a new initialisation, amortised over 15 000 steps) so it always measures a mission in flight.
const MISSION_STEPS: u64 = 15_000;

fn reinit(c: *mut c_void) {
    // SAFETY: the FMI 2.0 calling sequence on a live instance.
    unsafe { assert_eq!(fmi2Reset(c) as i32, 0) };
    initialise(c);
}

fn bench(cr: &mut Criterion) {
    let h = 0.02;
    let md = auvnav_fmu::model_description::<auvnav_fmu::filter::Filter>();
    let mmd = auvnav_fmu::model_description::<auvnav_fmu::mission::Mission>();
    let (m_outs, f_outs) = (estimate_outputs(&mmd), estimate_outputs(&md));
    let mut vals = vec![0.0; m_outs.len()];

    let m = instance(auvnav_fmu::mission::Mission::GUID);
    let mut k = 0u64;
    let mut mission_step = || {
        if k == MISSION_STEPS {
            reinit(m);
            k = 0;
        }
        // SAFETY: an initialised instance; the FMI 2.0 calling sequence.
        let s = unsafe { fmi2DoStep(m, k as f64 * h, h, 1) };
        k += 1;
        // SAFETY: `m_outs` and `vals` are live buffers of the length passed.
        let g = unsafe { fmi2GetReal(m, m_outs.as_ptr(), m_outs.len(), vals.as_mut_ptr()) };
        assert_eq!(
            (s as i32, g as i32),
            (0, 0),
            "the step and the read succeed"
        );
    };
    cr.bench_function("AuvNavMission fmi2DoStep 0.02 s", |b| {
        b.iter(&mut mission_step)
    });
    cpu_bench(
        cr,
        "AuvNavMission fmi2DoStep 0.02 s cpu_time",
        &mut mission_step,
    );
    // SAFETY: the instance is not used after this.
    unsafe { fmi2FreeInstance(m) };

    // The filter is fed the mission FMU's channel outputs of a 300 s paper mission, recorded
    // first, so each step fuses what a real mission delivers in it.
    let inputs: Vec<(u32, u32)> = md
        .model_variables
        .variables
        .iter()
        .filter(|v| {
            v.causality == Some(auvnav_xml::Causality::Input)
                && matches!(v.kind, auvnav_xml::VariableKind::Real(_))
        })
        .map(|v| {
            let m = mmd
                .model_variables
                .variables
                .iter()
                .find(|w| w.name == v.name)
                .expect("every filter input is a mission output");
            (m.value_reference, v.value_reference)
        })
        .collect();
    let (m_vrs, f_vrs): (Vec<u32>, Vec<u32>) = inputs.into_iter().unzip();
    let rec = instance(auvnav_fmu::mission::Mission::GUID);
    let mut tape = vec![0.0; m_vrs.len() * MISSION_STEPS as usize];
    for (k, row) in tape.chunks_mut(m_vrs.len()).enumerate() {
        // SAFETY: the FMI 2.0 calling sequence with valid arguments.
        unsafe {
            fmi2DoStep(rec, k as f64 * h, h, 1);
            fmi2GetReal(rec, m_vrs.as_ptr(), m_vrs.len(), row.as_mut_ptr());
        }
    }
    // SAFETY: the instance is not used after this.
    unsafe { fmi2FreeInstance(rec) };
    let f = instance(auvnav_fmu::filter::Filter::GUID);
    let mut k = 0u64;
    let mut filter_step = || {
        if k == MISSION_STEPS {
            reinit(f);
            k = 0;
        }
        let row = &tape[k as usize * f_vrs.len()..(k as usize + 1) * f_vrs.len()];
        // SAFETY: `f_vrs` and `row` are live buffers of the length passed.
        let i = unsafe { fmi2SetReal(f, f_vrs.as_ptr(), f_vrs.len(), row.as_ptr()) };
        // SAFETY: an initialised instance; the FMI 2.0 calling sequence.
        let s = unsafe { fmi2DoStep(f, k as f64 * h, h, 1) };
        k += 1;
        // SAFETY: `f_outs` and `vals` are live buffers of the length passed.
        let g = unsafe { fmi2GetReal(f, f_outs.as_ptr(), f_outs.len(), vals.as_mut_ptr()) };
        assert_eq!(
            (i as i32, s as i32, g as i32),
            (0, 0, 0),
            "the inputs, the step and the read succeed"
        );
    };
    cr.bench_function(
        "AuvNavFilter fmi2DoStep 0.02 s (fed a recorded mission)",
        |b| b.iter(&mut filter_step),
    );
    cpu_bench(
        cr,
        "AuvNavFilter fmi2DoStep 0.02 s cpu_time",
        &mut filter_step,
    );
    // SAFETY: the instance is not used after this.
    unsafe { fmi2FreeInstance(f) };
}

/// The value references of a model's estimate outputs (`est.*`: the 12 states, their σ, the
/// position covariances and, since STATE_VERSION 12, the gyro bias and vertical current: 31
/// values, 4 more than the figures before), what an importer reads after each step.
fn estimate_outputs(md: &auvnav_xml::ModelDescription) -> Vec<u32> {
    reals(md, auvnav_xml::Causality::Output, |n| n.starts_with("est."))
}

/// `step` timed by the thread's CPU time (skipped where the OS does not give it).
fn cpu_bench<R>(cr: &mut Criterion, name: &str, step: &mut impl FnMut() -> R) {
    if thread_cpu().is_none() {
        return;
    }
    cr.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let start = thread_cpu().unwrap_or_default();
            for _ in 0..iters {
                std::hint::black_box(step());
            }
            thread_cpu().unwrap_or_default() - start
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
