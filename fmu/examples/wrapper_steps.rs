//! The FMU wrapper's instruction counts (not part of the library): STEPS steps of 0.02 s
//! through the exported functions, as `benches/dostep.rs` makes them, inside one function
//! named for callgrind's `--toggle-collect`, so the count is the steps' alone:
//!
//! ```text
//! cargo build --release -p auvnav-fmu --example wrapper_steps
//! valgrind --tool=callgrind --toggle-collect='wrapper_steps::filter_steps' \
//!     target/release/examples/wrapper_steps filter 3000
//! valgrind --tool=callgrind --toggle-collect='wrapper_steps::mission_steps' \
//!     target/release/examples/wrapper_steps mission 3000
//! ```
//!
//! `filter`: the filter FMU fed the mission FMU's channel outputs of a paper mission (recorded
//! first, outside the counted function), each step fmi2SetReal of its 45 Real inputs,
//! fmi2DoStep and fmi2GetReal of its 31 `est.*` outputs. `mission`: the mission FMU, each step
//! fmi2DoStep and fmi2GetReal of its `est.*` outputs. The wrapper's share is the count minus
//! `Navigator::push` (filter) or minus `Stepper::step_to` (mission), read with
//! `callgrind_annotate --inclusive=yes`.
//!
//! A third argument `outputs` prints instead, after every step, the bits of every Real
//! output of the FMU stepped (not only `est.*`; the filter's tape from the mission FMU as
//! above), one line a step, for comparing two builds byte for byte:
//!
//! ```text
//! target/release/examples/wrapper_steps filter 15000 outputs > filter.txt
//! ```

use std::ffi::c_void;

use auvnav_fmu::exports::*;
use auvnav_fmu::instance::Model;
use auvnav_xml::{Causality, ModelDescription};

#[path = "../benches/support/fmi.rs"]
mod fmi;
use fmi::{instance, reals};

const H: f64 = 0.02;

/// Mission-FMU step `k` (from t = k·H), then the read of `outs` into `vals`.
#[inline(always)]
fn mission_step(m: *mut c_void, k: usize, outs: &[u32], vals: &mut [f64]) {
    // SAFETY: an initialised instance; `outs` and `vals` are live buffers of that length.
    let (s, g) = unsafe {
        (
            fmi2DoStep(m, k as f64 * H, H, 1),
            fmi2GetReal(m, outs.as_ptr(), outs.len(), vals.as_mut_ptr()),
        )
    };
    assert_eq!((s as i32, g as i32), (0, 0));
}

/// `steps` mission-FMU steps, reading `outs` after each; returns a sum of the reads.
#[inline(never)]
fn mission_steps(m: *mut c_void, steps: usize, outs: &[u32], vals: &mut [f64]) -> f64 {
    let mut sum = 0.0;
    for k in 0..steps {
        mission_step(m, k, outs, vals);
        sum += vals[0];
    }
    sum
}

/// Filter-FMU step `k` fed `row` (values of `ins`), then the read of `outs` into `vals`.
#[inline(always)]
fn filter_step(f: *mut c_void, k: usize, row: &[f64], ins: &[u32], outs: &[u32], vals: &mut [f64]) {
    // SAFETY: an initialised instance; the buffers are live and of the lengths passed.
    let (i, s, g) = unsafe {
        (
            fmi2SetReal(f, ins.as_ptr(), ins.len(), row.as_ptr()),
            fmi2DoStep(f, k as f64 * H, H, 1),
            fmi2GetReal(f, outs.as_ptr(), outs.len(), vals.as_mut_ptr()),
        )
    };
    assert_eq!((i as i32, s as i32, g as i32), (0, 0, 0));
}

/// `steps` filter-FMU steps fed row k of `tape` (values of `ins`) at step k, reading `outs`.
#[inline(never)]
fn filter_steps(f: *mut c_void, tape: &[f64], ins: &[u32], outs: &[u32], vals: &mut [f64]) -> f64 {
    let mut sum = 0.0;
    for (k, row) in tape.chunks(ins.len()).enumerate() {
        filter_step(f, k, row, ins, outs, vals);
        sum += vals[0];
    }
    sum
}

/// Prints the bits of `vals` as one line of hex words.
fn print_bits(vals: &[f64]) {
    let words: Vec<String> = vals
        .iter()
        .map(|v| format!("{:016x}", v.to_bits()))
        .collect();
    println!("{}", words.join(" "));
}

fn main() {
    let mut args = std::env::args().skip(1);
    let which = args.next().unwrap_or_else(|| "filter".into());
    let steps: usize = args.next().map_or(3000, |s| s.parse().expect("STEPS"));
    let dump = args.next().is_some_and(|a| a == "outputs");
    let fmd = auvnav_fmu::model_description::<auvnav_fmu::filter::Filter>();
    let mmd = auvnav_fmu::model_description::<auvnav_fmu::mission::Mission>();
    let est = |n: &str| n.starts_with("est.");
    let mission = instance(auvnav_fmu::mission::Mission::GUID);
    let sum = if which == "mission" {
        let outs = reals(&mmd, Causality::Output, |n| dump || est(n));
        let mut vals = vec![0.0; outs.len()];
        if dump {
            for k in 0..steps {
                mission_step(mission, k, &outs, &mut vals);
                print_bits(&vals);
            }
            0.0
        } else {
            mission_steps(mission, steps, &outs, &mut vals)
        }
    } else {
        // each filter input by name from the mission's outputs
        let ins = reals(&fmd, Causality::Input, |_| true);
        let vars = |md: &ModelDescription| md.model_variables.variables.clone();
        let (fvars, mvars) = (vars(&fmd), vars(&mmd));
        let from: Vec<u32> = ins
            .iter()
            .map(|vr| {
                let v = fvars.iter().find(|v| v.value_reference == *vr);
                let name = &v.expect("an input of the table").name;
                let w = mvars.iter().find(|w| &w.name == name);
                w.expect("every filter input is a mission output")
                    .value_reference
            })
            .collect();
        let mut tape = vec![0.0; from.len() * steps];
        for (k, row) in tape.chunks_mut(from.len()).enumerate() {
            // SAFETY: an initialised instance; `from` and `row` are live, of the length passed.
            unsafe {
                assert_eq!(fmi2DoStep(mission, k as f64 * H, H, 1) as i32, 0);
                let g = fmi2GetReal(mission, from.as_ptr(), from.len(), row.as_mut_ptr());
                assert_eq!(g as i32, 0);
            }
        }
        let outs = reals(&fmd, Causality::Output, |n| dump || est(n));
        let mut vals = vec![0.0; outs.len()];
        let filter = instance(auvnav_fmu::filter::Filter::GUID);
        let sum = if dump {
            for (k, row) in tape.chunks(ins.len()).enumerate() {
                filter_step(filter, k, row, &ins, &outs, &mut vals);
                print_bits(&vals);
            }
            0.0
        } else {
            filter_steps(filter, &tape, &ins, &outs, &mut vals)
        };
        // SAFETY: the instance is not used after this.
        unsafe { fmi2FreeInstance(filter) };
        sum
    };
    // SAFETY: the instance is not used after this.
    unsafe { fmi2FreeInstance(mission) };
    if !dump {
        println!("{which}: {steps} steps, sum of the first estimate read {sum}");
    }
}
