//! A second, independent Rust importer of both packaged FMUs: the `fmi` crate (rust-fmi:
//! its own archive extraction, `modelDescription.xml` parser, bindgen bindings of the FMI 2.0
//! headers and calling sequence; nothing shared with the FMU crate or with the libloading
//! importer in `fmu_importer.rs`).
//!
//! - the mission FMU's figures equal the same mission run in process
//!   (`model::mission::Mission`, seed 1, the scenario's filter, 0.02 s steps) to the bit — the
//!   run `fmu_importer.rs` compares the libloading importer with, so the two importers see the
//!   same numbers;
//! - the filter FMU, fed step by step with the mission FMU's measurement outputs, gives the
//!   mission's estimates (and so the in-process navigator's) to the bit;
//! - a state serialized through the crate's `serialize_fmu_state` restores into a fresh
//!   instance that continues bit-identically.
//!
//! The FMUs come from `cargo xtask fmu` ($AUVNAV_FMU_DIR, default <repo>/target/fmu); a
//! missing FMU fails the tests with the command that packages it.

use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, Instance};
use fmi::fmi2::schema::{Causality, ScalarVariableElement};
use fmi::traits::{FmiImport, FmiStatus};
use fmi::CS;

use auvnav_model::mission::Mission;
use auvnav_model::state::NAMES;

const H: f64 = 0.02;

fn fmu(name: &str) -> PathBuf {
    let dir = std::env::var_os("AUVNAV_FMU_DIR").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"),
        PathBuf::from,
    );
    let path = dir.join(name);
    assert!(
        path.is_file(),
        "{} is missing: package the FMUs first with `cargo xtask fmu` (`cargo xtask test` does)",
        path.display()
    );
    path
}

fn import(name: &str) -> Fmi2Import {
    fmi::import::from_path(fmu(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Value references of `names`, from the crate's parse of the model description.
fn refs(import: &Fmi2Import, names: &[String]) -> Vec<u32> {
    let md = import.model_description();
    names
        .iter()
        .map(|n| {
            md.model_variable_by_name(n)
                .unwrap_or_else(|e| panic!("{n}: {e}"))
                .value_reference
        })
        .collect()
}

/// An instance set up for a run from t = 0 with the FMU's defaults, initialised.
fn started(
    import: &Fmi2Import,
    name: &str,
    before_init: impl FnOnce(&mut Instance<CS>),
) -> Instance<CS> {
    let mut inst = import
        .instantiate_cs(name, false, false)
        .unwrap_or_else(|e| panic!("instantiate {name}: {e}"));
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    before_init(&mut inst);
    inst.exit_initialization_mode().expect("exit init");
    inst
}

fn get(inst: &mut Instance<CS>, vrs: &[u32]) -> Vec<f64> {
    let mut v = vec![0.0; vrs.len()];
    inst.get_real(vrs, &mut v).expect("getReal");
    v
}

/// "truth.x" … "est.r": every state of the truth and of the estimate.
fn state_names() -> Vec<String> {
    ["truth", "est"]
        .iter()
        .flat_map(|p| NAMES.iter().map(move |n| format!("{p}.{n}")))
        .collect()
}

/// The mission the FMU runs by default, in process.
fn in_process() -> Mission {
    Mission::paper_default(H)
}

fn in_process_row(m: &Mission) -> Vec<f64> {
    m.truth()
        .vehicle
        .iter()
        .chain(m.estimate().state.iter())
        .copied()
        .collect()
}

fn assert_bits(what: &str, t: f64, names: &[String], got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len());
    for ((n, a), b) in names.iter().zip(got).zip(want) {
        assert_eq!(
            a.to_bits(),
            b.to_bits(),
            "{n} at t = {t}: {what} {a}, expected {b}"
        );
    }
}

#[test]
fn fmi_crate_runs_the_mission_fmu_as_the_in_process_mission() {
    let imp = import("AuvNavMission.fmu");
    assert_eq!(imp.model_description().fmi_version, "2.0");
    let names = state_names();
    let vrs = refs(&imp, &names);
    let mut inst = started(&imp, "fmi-crate-mission", |_| {});
    let mut mission = in_process();
    assert_bits(
        "FMU",
        0.0,
        &names,
        &get(&mut inst, &vrs),
        &in_process_row(&mission),
    );
    for k in 0..1000 {
        let t_end = (k + 1) as f64 * H;
        inst.do_step(k as f64 * H, H, true).expect("doStep");
        mission.step_to(t_end);
        assert_bits(
            "FMU",
            t_end,
            &names,
            &get(&mut inst, &vrs),
            &in_process_row(&mission),
        );
    }
    // Something happened: the vehicle moved and the filter followed.
    let last = in_process_row(&mission);
    assert!(last[0].abs() + last[1].abs() > 1.0, "{last:?}");
    inst.terminate().expect("terminate");
}

#[test]
fn fmi_crate_feeds_the_filter_fmu_from_the_mission_fmu_and_gets_its_estimates() {
    let mission_fmu = import("AuvNavMission.fmu");
    let filter_fmu = import("AuvNavFilter.fmu");
    // Every filter input is a mission output of the same name.
    let inputs = |want_bool: bool| -> Vec<String> {
        filter_fmu
            .model_description()
            .get_model_variables()
            .filter(|v| v.causality == Causality::Input)
            .filter(|v| match v.elem {
                ScalarVariableElement::Real(_) => !want_bool,
                ScalarVariableElement::Boolean(_) => want_bool,
                _ => false,
            })
            .map(|v| v.name.clone())
            .collect()
    };
    let (reals, bools) = (inputs(false), inputs(true));
    assert!(reals.len() > 20, "{reals:?}");
    let (m_reals, f_reals) = (refs(&mission_fmu, &reals), refs(&filter_fmu, &reals));
    let (m_bools, f_bools) = (refs(&mission_fmu, &bools), refs(&filter_fmu, &bools));
    let est: Vec<String> = NAMES
        .iter()
        .map(|n| format!("est.{n}"))
        .chain(NAMES.iter().map(|n| format!("est.sigma.{n}")))
        .collect();
    let (m_est, f_est) = (refs(&mission_fmu, &est), refs(&filter_fmu, &est));

    let mut m = started(&mission_fmu, "fmi-crate-mission", |_| {});
    let x0 = get(&mut m, &m_est[..NAMES.len()]);
    let x0_names: Vec<String> = NAMES.iter().map(|n| format!("x0.{n}")).collect();
    let x0_refs = refs(&filter_fmu, &x0_names);
    let mut f = started(&filter_fmu, "fmi-crate-filter", |f| {
        f.set_real(&x0_refs, &x0).expect("x0");
    });
    let mut mission = in_process();
    let mut b = vec![0; bools.len()];
    for k in 0..1500 {
        let t = k as f64 * H;
        m.do_step(t, H, true).expect("mission doStep");
        f.set_real(&f_reals, &get(&mut m, &m_reals))
            .expect("setReal");
        m.get_boolean(&m_bools, &mut b).expect("getBoolean");
        f.set_boolean(&f_bools, &b).expect("setBoolean");
        f.do_step(t, H, true).expect("filter doStep");
        let (a, c) = (get(&mut m, &m_est), get(&mut f, &f_est));
        assert_bits("filter FMU", t + H, &est, &c, &a);
        mission.step_to(t + H);
        assert_bits(
            "filter FMU",
            t + H,
            &est[..NAMES.len()],
            &c[..NAMES.len()],
            mission.estimate().state.as_slice(),
        );
    }
}

#[test]
fn fmi_crate_restores_a_serialized_state_that_continues_bit_identically() {
    let imp = import("AuvNavMission.fmu");
    let names = state_names();
    let vrs = refs(&imp, &names);
    let mut a = started(&imp, "fmi-crate-saved", |_| {});
    for k in 0..250 {
        a.do_step(k as f64 * H, H, true).expect("doStep");
    }
    let saved = a.get_fmu_state().expect("getFMUstate");
    let blob = a.serialize_fmu_state(&saved).expect("serialize");
    assert!(!blob.is_empty());
    let mut rows = Vec::new();
    for k in 250..500 {
        a.do_step(k as f64 * H, H, true).expect("doStep");
        rows.push(get(&mut a, &vrs));
    }
    let mut b = started(&imp, "fmi-crate-restored", |_| {});
    let restored = b.deserialize_fmu_state(&blob).expect("deserialize");
    b.set_fmu_state(&restored).ok().expect("setFMUstate");
    for (k, want) in (250..500).zip(&rows) {
        b.do_step(k as f64 * H, H, true).expect("doStep");
        assert_bits(
            "restored",
            (k + 1) as f64 * H,
            &names,
            &get(&mut b, &vrs),
            want,
        );
    }
}
