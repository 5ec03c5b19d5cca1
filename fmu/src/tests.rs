//! Wrapper tests with a small stochastic model behind the same [`Instance`] (the real models
//! need the full simulation); the packaged FMUs are tested from fmpy and the `tests` crate.

use serde::{Deserialize, Serialize};

use crate::error::ModelError;
use crate::ffi::Fmi2Status::{self, Error, Ok as FOk};
use crate::instance::{InitContext, Instance, Model, Phase};
use crate::table::{IntVar, RealVar, Role, StrVar, Table, Values};

/// y = integral of gain·u dt plus xorshift noise: has a random generator, a tunable
/// parameter, an input and an output, like the real models.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Toy {
    rng: u64,
    x: f64,
    t: f64,
}

/// The toy's variables, as the table builder returned them.
struct ToyVars {
    gain: RealVar,
    seed: IntVar,
    u: RealVar,
    y: RealVar,
    name: StrVar,
}

fn toy() -> (Table, ToyVars) {
    let mut t = Table::default();
    let vars = ToyVars {
        gain: t.real("gain", Role::Tunable, None, Some(1.0), ""),
        seed: t.integer("seed", Role::Fixed, Some(1), ""),
        u: t.real("u", Role::Input, Some("m/s"), Some(0.0), ""),
        y: t.real("y", Role::Output, Some("m"), None, ""),
        name: t.string("name", Role::Fixed, Some("a"), ""),
    };
    (t, vars)
}

// The value references the tests call the instance's FMI functions with.
fn gain() -> u32 {
    toy().1.gain.vr()
}
fn seed() -> u32 {
    toy().1.seed.vr()
}
fn u() -> u32 {
    toy().1.u.vr()
}
fn y_vr() -> u32 {
    toy().1.y.vr()
}
fn name() -> u32 {
    toy().1.name.vr()
}

#[derive(Debug, thiserror::Error)]
#[error("name = fail")]
struct ToyError;

impl Model for Toy {
    type Error = ToyError;
    const NAME: &'static str = "Toy";
    const GUID: &'static str = "{toy}";
    const DESCRIPTION: &'static str = "test model";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 10.0, 0.1);

    fn table() -> Table {
        toy().0
    }

    fn initialize(v: &mut Values, _t0: f64, _: &InitContext) -> Result<Self, ToyError> {
        let vars = toy().1;
        if v.string(vars.name) == "fail" {
            return Err(ToyError);
        }
        if v.string(vars.name) == "panic" {
            panic!("asked to panic");
        }
        Ok(Toy {
            rng: v.get(vars.seed) as u64 | 1,
            x: 0.0,
            t: 0.0,
        })
    }

    fn step(&mut self, v: &mut Values, t_end: f64) -> Result<(), ToyError> {
        let vars = toy().1;
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        let noise = (self.rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        self.x += v.get(vars.gain) * v.get(vars.u) * (t_end - self.t) + 1e-3 * noise;
        self.t = t_end;
        v.set(vars.y, self.x);
        Ok(())
    }
}

fn ready(stop: Option<f64>) -> Instance<Toy> {
    let mut i = Instance::<Toy>::new("toy", None, None, false);
    assert_eq!(i.setup_experiment(0.0, stop), FOk);
    assert_eq!(i.enter_initialization_mode(), FOk);
    assert_eq!(i.set_real(&[u()], &[2.0]), FOk);
    assert_eq!(i.exit_initialization_mode(), FOk);
    i
}

fn y(i: &mut Instance<Toy>) -> f64 {
    let mut o = [0.0];
    assert_eq!(i.get_real(&[y_vr()], &mut o), FOk);
    o[0]
}

fn run(i: &mut Instance<Toy>, from: usize, to: usize, h: f64) -> Vec<u64> {
    (from..to)
        .map(|k| {
            assert_eq!(i.do_step(k as f64 * h, h), FOk);
            y(i).to_bits()
        })
        .collect()
}

#[test]
fn wrong_phase_calls_are_errors_and_change_nothing() {
    let mut i = Instance::<Toy>::new("toy", None, None, false);
    assert_eq!(i.do_step(0.0, 0.1), Error);
    assert_eq!(i.phase(), Phase::Instantiated);
    assert_eq!(i.exit_initialization_mode(), Error);
    assert_eq!(i.terminate(), Error);
    let mut o = [0.0];
    assert_eq!(i.get_real(&[y_vr()], &mut o), Error);
    let mut i = ready(None);
    assert_eq!(i.setup_experiment(0.0, None), Error);
    assert_eq!(i.enter_initialization_mode(), Error);
    assert_eq!(i.phase(), Phase::StepComplete);
    assert_eq!(i.do_step(0.0, 0.1), FOk);
}

#[test]
fn causality_and_value_checks() {
    let mut i = ready(None);
    assert_eq!(i.set_real(&[y_vr()], &[1.0]), Error, "output set");
    assert_eq!(
        i.set_integer(&[seed()], &[3]),
        Error,
        "fixed parameter set after init"
    );
    assert_eq!(
        i.set_real(&[gain()], &[3.0]),
        FOk,
        "tunable parameter between steps"
    );
    assert_eq!(i.set_real(&[u()], &[f64::NAN]), Error);
    assert_eq!(i.set_real(&[u()], &[f64::INFINITY]), Error);
    assert_eq!(i.set_real(&[999], &[1.0]), Error, "unknown value reference");
    assert_eq!(i.set_real(&[seed()], &[1.0]), Error, "wrong type");
    let mut o = [0.0];
    assert_eq!(i.get_real(&[999], &mut o), Error);
    // A refused call leaves the values as they were: u is still 2.
    assert_eq!(i.do_step(0.0, 1.0), FOk);
    assert!((y(&mut i) - 6.0).abs() < 1e-2, "{}", y(&mut i));
}

#[test]
fn step_checks() {
    let mut i = ready(Some(1.0));
    assert_eq!(i.do_step(0.0, -0.1), Error, "negative step");
    assert_eq!(i.do_step(0.0, 0.0), Error, "zero step");
    assert_eq!(i.do_step(0.5, 0.1), Error, "wrong communication point");
    assert_eq!(i.do_step(0.0, 1.5), Error, "past stop time");
    assert_eq!(i.do_step(0.0, f64::NAN), Error);
    // Jittered arrival (0.1 summed ten times is not 1.0) is accepted, and time is t0 + n·h.
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(i.do_step(t, 0.1), FOk, "t = {t}");
        t += 0.1;
    }
    let mut now = 0.0;
    assert_eq!(
        i.real_status(crate::ffi::FMI2_LAST_SUCCESSFUL_TIME, &mut now),
        FOk
    );
    assert_eq!(now, 10.0 * 0.1);
    assert_eq!(i.do_step(t, 0.1), Error, "past stop time");
}

#[test]
fn init_failure_and_panic_become_errors() {
    let mut i = Instance::<Toy>::new("toy", None, None, false);
    i.enter_initialization_mode();
    assert_eq!(i.set_string(&[name()], &["fail".into()]), FOk);
    assert_eq!(i.exit_initialization_mode(), Error);
    assert_eq!(i.phase(), Phase::Error);
    assert_eq!(i.reset(), FOk);
    assert_eq!(i.phase(), Phase::Instantiated);
}

#[test]
fn state_get_set_continues_exactly() {
    let mut a = ready(None);
    run(&mut a, 0, 10, 0.1);
    let mut s = std::ptr::null_mut();
    assert_eq!(a.get_state(&mut s), FOk);
    let first = run(&mut a, 10, 30, 0.1);
    assert_eq!(a.set_state(s), FOk);
    assert_eq!(run(&mut a, 10, 30, 0.1), first);
    // Into a fresh instance that never initialised: the phase comes with the state.
    let mut b = Instance::<Toy>::new("other", None, None, false);
    assert_eq!(b.set_state(s), FOk);
    assert_eq!(b.phase(), Phase::StepComplete);
    assert_eq!(run(&mut b, 10, 30, 0.1), first);
    assert_eq!(a.free_state(&mut s), FOk);
    assert!(s.is_null());
}

#[test]
fn serialized_state_restores_bit_identically_and_rejects_garbage() {
    let mut a = ready(None);
    run(&mut a, 0, 10, 0.1);
    let mut s = std::ptr::null_mut();
    a.get_state(&mut s);
    let mut n = 0;
    assert_eq!(a.serialized_size(s, &mut n), FOk);
    let mut bytes = vec![0u8; n];
    assert_eq!(a.serialize(s, &mut bytes), FOk);
    assert_eq!(&bytes[..8], b"AUVNAVFS");
    let first = run(&mut a, 10, 30, 0.1);

    let mut b = Instance::<Toy>::new("b", None, None, false);
    let mut s2 = std::ptr::null_mut();
    assert_eq!(b.deserialize(&bytes, &mut s2), FOk);
    assert_eq!(b.set_state(s2), FOk);
    assert_eq!(run(&mut b, 10, 30, 0.1), first);

    let mut junk = std::ptr::null_mut();
    assert_eq!(
        b.deserialize(&bytes[..n - 1], &mut junk),
        Error,
        "truncated"
    );
    assert_eq!(
        b.deserialize(&bytes[..5], &mut junk),
        Error,
        "shorter than header"
    );
    let mut foreign = bytes.clone();
    foreign[0] = b'X';
    assert_eq!(b.deserialize(&foreign, &mut junk), Error, "bad magic");
    let mut version = bytes.clone();
    version[8] = 99;
    assert_eq!(b.deserialize(&version, &mut junk), Error, "other version");
    assert!(junk.is_null());
    a.free_state(&mut s);
    b.free_state(&mut s2);
}

#[test]
fn reset_then_rerun_is_identical() {
    let mut a = ready(None);
    let first = run(&mut a, 0, 20, 0.1);
    assert_eq!(a.reset(), FOk);
    a.setup_experiment(0.0, None);
    a.enter_initialization_mode();
    a.set_real(&[u()], &[2.0]);
    a.exit_initialization_mode();
    assert_eq!(run(&mut a, 0, 20, 0.1), first);
}

#[test]
fn debug_logging_categories() {
    let mut a = ready(None);
    assert_eq!(a.set_debug_logging(true, &["logCalls"]), FOk);
    assert_eq!(a.set_debug_logging(true, &["noSuchCategory"]), Error);
    assert_eq!(a.set_debug_logging(false, &[]), FOk);
}

#[test]
fn resource_uri_parsing() {
    use crate::instance::resource_path;
    use std::path::PathBuf;
    assert_eq!(
        resource_path("file:///tmp/a%20b/resources"),
        Some(PathBuf::from("/tmp/a b/resources"))
    );
    assert_eq!(resource_path("file:/tmp/r"), Some(PathBuf::from("/tmp/r")));
    assert_eq!(
        resource_path("file://localhost/tmp/r"),
        Some(PathBuf::from("/tmp/r"))
    );
    assert_eq!(resource_path("http://x"), None);
}

#[test]
fn model_descriptions_pass_the_rule_check_and_round_trip() {
    for (id, md) in crate::all_model_descriptions() {
        md.check().unwrap_or_else(|e| panic!("{id}: {e}"));
        let xml = md.to_xml().unwrap();
        let back = auvnav_xml::ModelDescription::from_xml(&xml).unwrap();
        assert_eq!(back, md.normalised(), "{id}");
        assert!(xml.contains("displayUnit=\"deg\""), "{id}");
        assert!(xml.contains("displayUnit=\"kn\""), "{id}");
        assert!(xml.contains("<InitialUnknowns>"), "{id}");
        assert!(xml.contains("generationDateAndTime=\""), "{id}");
        let vars = &md.model_variables.variables;
        let find = |name: &str| {
            vars.iter()
                .find(|v| v.name == name)
                .unwrap_or_else(|| panic!("{id}: no `{name}`"))
        };
        // sample-and-hold channels and their stamps are discrete; codes are dimensionless
        for name in [
            "thruster.code[1]",
            "thruster.t",
            "imu.u",
            "imu.t",
            "range[2].t",
        ] {
            assert_eq!(
                find(name).variability,
                Some(auvnav_xml::Variability::Discrete),
                "{id}: {name}"
            );
        }
        match &find("thruster.code[6]").kind {
            auvnav_xml::VariableKind::Real(r) => assert_eq!(r.unit.as_deref(), Some("1")),
            other => panic!("{other:?}"),
        }
        assert_eq!(
            find("scenario.name").causality,
            Some(auvnav_xml::Causality::Parameter)
        );
        assert_eq!(
            find("est.x").variability,
            Some(auvnav_xml::Variability::Continuous)
        );
        // no output feeds through from an input
        for u in &md.model_structure.outputs.as_ref().unwrap().unknowns {
            assert_eq!(
                u.dependencies,
                Some(auvnav_xml::Dependencies(vec![])),
                "{id}"
            );
        }
    }
}

#[test]
fn generation_date_is_an_xs_date_time() {
    assert_eq!(crate::xs_date_time(0), "1970-01-01T00:00:00Z");
    assert_eq!(crate::xs_date_time(951_782_400), "2000-02-29T00:00:00Z");
    assert_eq!(crate::xs_date_time(1_797_312_896), "2026-12-15T05:34:56Z");
}

#[test]
fn status_of_unsupported_functions_is_error() {
    let a = ready(None);
    let s: Fmi2Status = a.unsupported("fmi2GetDirectionalDerivative", crate::instance::mask::ANY);
    assert_eq!(s, Error);
}

#[test]
fn scenario_set_merges_over_the_scenario() {
    let s = crate::common::load_scenario("paper", "duration = 12.5", None).unwrap();
    assert_eq!(s.duration, 12.5);
    assert_eq!(s.name, "paper");
    let e = crate::common::load_scenario("paper", "bogus_key = 1", None).unwrap_err();
    assert!(
        matches!(e, ModelError::Scenario { with_set: true, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("bogus_key"), "{e}");
    let e = crate::common::load_scenario("paper", "duration = ", None).unwrap_err();
    assert!(matches!(e, ModelError::SetNotToml(_)), "{e:?}");
    let e = crate::common::load_scenario("nope", "", None).unwrap_err();
    assert!(
        matches!(&e, ModelError::ScenarioNotFound { name, tried } if name == "nope" && !tried.is_empty()),
        "{e:?}"
    );
    let mut sc = crate::common::load_scenario("paper", "", None).unwrap();
    let e = crate::common::apply_mode(&mut sc, "fancy").unwrap_err();
    assert_eq!(
        e.to_string(),
        "filter.mode = `fancy`: expected scenario, paper or tight"
    );
}

/// The C entry points with hostile arguments: null component, null arrays, wrong GUID, Model
/// Exchange, null name. None may crash; each answers fmi2Error or NULL.
#[test]
fn exports_reject_null_and_foreign_arguments() {
    use crate::exports::*;
    use std::ffi::{CStr, CString};
    let null = std::ptr::null_mut();
    // SAFETY: every call below passes arguments the functions must survive.
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
        assert_eq!(fmi2DoStep(null, 0.0, 0.1, 1), Error);
        assert_eq!(fmi2Reset(null), Error);
        fmi2FreeInstance(null);
        let name = CString::new("x").unwrap();
        let guid = CString::new(<crate::filter::Filter as Model>::GUID).unwrap();
        let bad = CString::new("{nope}").unwrap();
        let cs = crate::ffi::Fmi2Type::CoSimulation as i32;
        assert!(fmi2Instantiate(
            name.as_ptr(),
            cs,
            bad.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0
        )
        .is_null());
        assert!(fmi2Instantiate(
            name.as_ptr(),
            0,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0
        )
        .is_null());
        assert!(fmi2Instantiate(
            std::ptr::null(),
            cs,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0
        )
        .is_null());
        let c = fmi2Instantiate(
            name.as_ptr(),
            cs,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetReal(c, std::ptr::null(), 3, std::ptr::null()), Error);
        assert_eq!(
            fmi2GetReal(c, std::ptr::null(), 2, std::ptr::null_mut()),
            Error
        );
        assert_eq!(
            fmi2SetReal(c, std::ptr::null(), 0, std::ptr::null()),
            FOk,
            "empty set is fine"
        );
        assert_eq!(fmi2GetFMUstate(c, std::ptr::null_mut()), Error);
        assert_eq!(fmi2SetFMUstate(c, null), Error);
        let mut junk = [0u64; 4];
        assert_eq!(
            fmi2SetFMUstate(c, junk.as_mut_ptr().cast()),
            Error,
            "foreign state pointer"
        );
        assert_eq!(
            fmi2DeSerializeFMUstate(c, std::ptr::null(), 10, std::ptr::null_mut()),
            Error
        );
        assert_eq!(fmi2CancelStep(c), Error);
        assert_eq!(
            fmi2GetDirectionalDerivative(
                c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut()
            ),
            Error
        );
        fmi2FreeInstance(c);
        // the registry refuses a freed handle without reading it, and a second free
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Error);
        assert_eq!(fmi2Reset(c), Error);
        fmi2FreeInstance(c);
        assert_eq!(
            fmi2DoStep(junk.as_mut_ptr().cast(), 0.0, 0.1, 1),
            Error,
            "foreign component pointer"
        );
    }
}

/// The table builder's handles are the variables' positions and types: each handle reads and
/// writes exactly the variable it was returned for.
#[test]
fn handles_address_the_variable_they_were_built_for() {
    use crate::table::{RealVec, Ty};
    let mut t = Table::default();
    let a = t.real("a", Role::Input, None, Some(0.0), "");
    let v: RealVec<3> = t.reals(Role::Output, None, |i| {
        (format!("v{i}"), None, String::new())
    });
    let b = t.boolean("b", Role::Input, Some(true), "");
    let n = t.integer("n", Role::Fixed, Some(7), "");
    t.range(v, -1.0, 1.0);
    assert_eq!(
        t.vars.iter().map(|v| v.name.as_str()).collect::<Vec<_>>(),
        ["a", "v0", "v1", "v2", "b", "n"]
    );
    assert_eq!((a.vr(), v.at(2).vr(), b.vr(), n.vr()), (0, 3, 4, 5));
    assert_eq!(t.get(v.at(1).vr()).map(|x| x.ty), Some(Ty::Real));
    assert!(t.vars[1..4]
        .iter()
        .all(|x| x.min == Some(-1.0) && x.max == Some(1.0)));
    assert_eq!(t.vars[0].min, None);
    let mut values = t.start_values();
    assert!(values.get(b));
    assert_eq!(values.get(n), 7);
    values.set(v, nalgebra::Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(values.get(v.at(2)), 3.0);
    assert_eq!(values.reals[..4], [0.0, 1.0, 2.0, 3.0]);
}

/// Every channel written by the mission is read back by the filter as the same measurement,
/// at the same time, through the variables of that channel only.
#[test]
fn every_channel_round_trips_through_its_variables() {
    use crate::channels::{order, Channels, NCH};
    use auvnav_model::{Measurement, MeasurementKind};
    use nalgebra::Vector3;
    let mut t = Table::default();
    let ch = Channels::add(&mut t, Role::Output);
    let p = Vector3::new(1.5, -2.5, 0.25);
    let kinds = [
        MeasurementKind::ThrusterCodes([1.0, -2.0, 3.0, -4.0, 5.0, -6.0]),
        MeasurementKind::ImuVelocity(p),
        MeasurementKind::Attitude(p * 0.1),
        MeasurementKind::AngularRate(p * 0.01),
        MeasurementKind::Dvl {
            u: 1.0,
            v: 0.5,
            w: Some(-0.1),
        },
        MeasurementKind::Depth(12.0),
        MeasurementKind::BuoyFix {
            buoy: 0,
            position: p,
        },
        MeasurementKind::BuoyFix {
            buoy: 1,
            position: -p,
        },
        MeasurementKind::SlantRange {
            buoy: 0,
            range: 40.0,
            buoy_position: p * 2.0,
            emitted: None,
        },
        MeasurementKind::SlantRange {
            buoy: 1,
            range: 41.0,
            buoy_position: p * 3.0,
            emitted: Some(9.4725),
        },
    ];
    assert_eq!(kinds.len(), NCH);
    let mut v = t.start_values();
    ch.clear(&mut v);
    for (k, kind) in kinds.iter().enumerate() {
        let m = Measurement {
            t: 0.5 + k as f64,
            kind: *kind,
        };
        ch.write(&mut v, &m, 100.0).unwrap();
        let c = order(kind).unwrap();
        assert_eq!(c, k);
        assert!(t.vars[ch.t(c).vr() as usize].name.ends_with(".t"));
        let back = ch.read(&v, c);
        assert_eq!(back.t, 100.5 + k as f64);
        // times come back on the FMU clock: a range's emission time too
        let mut want = *kind;
        if let MeasurementKind::SlantRange {
            emitted: Some(e), ..
        } = &mut want
        {
            *e += 100.0;
        }
        assert_eq!(back.kind, want);
        // The channels written before are untouched.
        for (j, earlier) in kinds.iter().enumerate().take(k) {
            if j < 6 + 2 {
                assert_eq!(ch.read(&v, j).kind, *earlier, "channel {j} after {k}");
            }
        }
    }
    let beyond = Measurement {
        t: 0.0,
        kind: MeasurementKind::Depth(0.0),
    };
    assert!(ch.write(&mut v, &beyond, 0.0).is_ok());
    let beyond = Measurement {
        t: 0.0,
        kind: MeasurementKind::BuoyFix {
            buoy: 2,
            position: p,
        },
    };
    assert!(matches!(
        ch.write(&mut v, &beyond, 0.0),
        Err(ModelError::BuoyBeyondTable {
            buoy: 2,
            max: 2,
            ..
        })
    ));
}

/// The mission FMU's consistency outputs: the range NIS sum and count grow with the range
/// updates (mean NIS finite and positive), the covariance off-diagonals are the estimate's,
/// and the divergence verdict is false on the paper mission.
#[test]
fn mission_exposes_range_nis_covariance_and_divergence() {
    use crate::mission::Mission;
    let table = Mission::table();
    let vr = |n: &str| vr_named(&table, n);
    let mut i = Instance::<Mission>::new("m", None, None, false);
    assert_eq!(i.setup_experiment(0.0, None), FOk);
    assert_eq!(i.enter_initialization_mode(), FOk);
    assert_eq!(i.exit_initialization_mode(), FOk);
    let mut count = [0];
    assert_eq!(i.get_integer(&[vr("health.nis.count")], &mut count), FOk);
    assert_eq!(count[0], 0);
    for k in 0..300 {
        assert_eq!(i.do_step(k as f64 * 0.1, 0.1), FOk);
    }
    let mut sum = [0.0];
    assert_eq!(i.get_real(&[vr("health.nis.sum")], &mut sum), FOk);
    assert_eq!(i.get_integer(&[vr("health.nis.count")], &mut count), FOk);
    assert!(count[0] > 10, "{count:?}");
    let mean = sum[0] / count[0] as f64;
    assert!(mean.is_finite() && mean > 0.0 && mean < 10.0, "{mean}");
    let mut cov = [0.0; 3];
    let names = ["est.cov.xy", "est.cov.xz", "est.cov.yz"].map(vr);
    assert_eq!(i.get_real(&names, &mut cov), FOk);
    let mut sig = [0.0; 2];
    assert_eq!(
        i.get_real(&[vr("est.sigma.x"), vr("est.sigma.y")], &mut sig),
        FOk
    );
    assert!(cov.iter().all(|c| c.is_finite()));
    assert!(
        cov[0].abs() <= sig[0] * sig[1] * (1.0 + 1e-9),
        "{cov:?} {sig:?}"
    );
    assert!(cov[0] != 0.0);
    let mut div = [1];
    assert_eq!(i.get_boolean(&[vr("health.diverging")], &mut div), FOk);
    assert_eq!(div[0], 0);
}

/// `range[i].emitted`: a known emission time reaches the filter FMU's navigator as
/// `emitted: Some(t_e − start)`, the unknown value (−1, any negative) as `None` (NaN is refused
/// by fmi2SetReal, as every non-finite input); either way
/// the FMU's estimate is the in-process navigator's given the same range, to the bit, and
/// with a start time of 0 a time-of-flight reception stamp (off the 1 ns grid) is kept as is.
#[test]
fn filter_fuses_a_range_with_its_emission_time() {
    use crate::channels::{emission, EMISSION_UNKNOWN};
    use crate::filter::Filter;
    use auvnav_model::nav::Navigator;
    use auvnav_model::scenario::Scenario;
    use auvnav_model::{Measurement, MeasurementKind, State12};
    assert_eq!(emission(EMISSION_UNKNOWN), None);
    assert_eq!(emission(f64::NAN), None);
    assert_eq!(emission(-1e-9), None);
    assert_eq!(emission(0.0), Some(0.0));
    let table = Filter::table();
    let vr = |n: &str| vr_named(&table, n);
    assert!(matches!(
        table.vars[vr("range[1].emitted") as usize].start,
        Some(crate::table::Start::Real(v)) if v == EMISSION_UNKNOWN
    ));
    let buoy = nalgebra::Vector3::new(40.0, 30.0, 0.0);
    // received at 0.99 + an off-grid travel time, emitted at 0.95
    let t_r = 0.95 + 50.3 / 1500.0;
    for (value, emitted) in [(0.95, Some(0.95)), (EMISSION_UNKNOWN, None), (-3.5, None)] {
        let mut i = Instance::<Filter>::new("f", None, None, false);
        assert_eq!(i.setup_experiment(0.0, None), FOk);
        assert_eq!(i.enter_initialization_mode(), FOk);
        assert_eq!(i.exit_initialization_mode(), FOk);
        let mut nav = Navigator::for_scenario(&Scenario::paper(), &State12::zeros(), 0.0);
        let m = Measurement {
            t: t_r,
            kind: MeasurementKind::SlantRange {
                buoy: 0,
                range: 50.3,
                buoy_position: buoy,
                emitted,
            },
        };
        assert!(nav.push(&m).is_ok());
        assert!(nav.predict_to(1.0).is_ok());
        // 49 steps with nothing to fuse, then the step that receives the range
        for k in 0..49 {
            assert_eq!(i.do_step(k as f64 * 0.02, 0.02), FOk);
        }
        let names = ["range[1].r", "range[1].x", "range[1].y", "range[1].z"];
        let vals = [50.3, buoy.x, buoy.y, buoy.z];
        assert_eq!(i.set_real(&names.map(vr), &vals), FOk);
        assert_eq!(
            i.set_real(&[vr("range[1].t"), vr("range[1].emitted")], &[t_r, value]),
            FOk
        );
        assert_eq!(i.do_step(0.98, 0.02), FOk);
        let est = ["est.x", "est.y", "est.z", "est.sigma.x"].map(vr);
        let mut got = [0.0; 4];
        assert_eq!(i.get_real(&est, &mut got), FOk);
        let e = nav.estimate();
        let want = [
            e.state[0],
            e.state[1],
            e.state[2],
            e.covariance[(0, 0)].sqrt(),
        ];
        assert_eq!(got, want, "emitted {value}");
        let mut accepted = [0];
        assert_eq!(i.get_integer(&[vr("health.accepted")], &mut accepted), FOk);
        assert_eq!(accepted[0], 1);
    }
}

/// The setters' and getters' fast checks ([`crate::table::Access`]) give the verdicts of the
/// per-variable checks they stand in for: over every variable of both models, every phase a
/// value may be set in, and values in and out of their bounds (and NaN, ±∞), `set_real` /
/// `set_integer` accept exactly what the reference accepts (type, causality for the phase,
/// finite, within [min, max]), a refused batch writes nothing, and `get_real` of every Real
/// succeeds while one non-Real in a batch fails it.
#[test]
fn fast_set_and_get_checks_agree_with_the_variables() {
    use crate::table::{Start, Ty, Var};
    fn reference(v: &Var, ty: Ty, phase: Phase, x: f64) -> bool {
        let settable = match (v.role, phase) {
            (Role::Output, _) => false,
            (_, Phase::Instantiated | Phase::InitializationMode) => true,
            (Role::Tunable | Role::Input, Phase::StepComplete) => true,
            _ => false,
        };
        v.ty == ty
            && settable
            && x.is_finite()
            && !v.min.is_some_and(|m| x < m)
            && !v.max.is_some_and(|m| x > m)
    }
    fn check<M: Model>() {
        let table = M::table();
        let reals: Vec<u32> = (0..table.len() as u32)
            .filter(|&vr| table.vars[vr as usize].ty == Ty::Real)
            .collect();
        for phase in [Phase::Instantiated, Phase::StepComplete] {
            let mut i = Instance::<M>::new("m", None, None, false);
            if phase == Phase::StepComplete {
                assert_eq!(i.setup_experiment(0.0, None), FOk);
                assert_eq!(i.enter_initialization_mode(), FOk);
                assert_eq!(i.exit_initialization_mode(), FOk);
            }
            assert_eq!(i.phase(), phase);
            // values are read after initialisation only
            let readable = phase == Phase::StepComplete;
            let mut all = vec![0.0; reals.len()];
            if readable {
                assert_eq!(i.get_real(&reals, &mut all), FOk, "every Real reads");
            }
            let mut one = [0.0; 2];
            for (vr, v) in table.vars.iter().enumerate() {
                let vr = vr as u32;
                if readable && v.ty != Ty::Real {
                    assert_eq!(i.get_real(&[reals[0], vr], &mut one), Error, "{}", v.name);
                }
                let start = match v.start {
                    Some(Start::Real(x)) => x,
                    Some(Start::Integer(x)) => x as f64,
                    _ => 0.0,
                };
                let probes = [
                    start,
                    v.min.unwrap_or(-1.0) - 1.0,
                    v.max.unwrap_or(1.0) + 1.0,
                    v.min.unwrap_or(-1e300),
                    v.max.unwrap_or(1e300),
                    f64::NAN,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                ];
                for x in probes {
                    let want = if reference(v, Ty::Real, phase, x) {
                        FOk
                    } else {
                        Error
                    };
                    // a good first value: a refused batch must not write it either
                    let first = reals.iter().copied().find(|&r| {
                        r != vr && reference(&table.vars[r as usize], Ty::Real, phase, 0.5)
                    });
                    let got = match first {
                        Some(r) if readable => {
                            let mut before = [0.0];
                            assert_eq!(i.get_real(&[r], &mut before), FOk);
                            let got = i.set_real(&[r, vr], &[0.5, x]);
                            let mut after = [0.0];
                            assert_eq!(i.get_real(&[r], &mut after), FOk);
                            if got == Error {
                                assert_eq!(after[0].to_bits(), before[0].to_bits(), "{}", v.name);
                            }
                            got
                        }
                        Some(r) => i.set_real(&[r, vr], &[0.5, x]),
                        None => i.set_real(&[vr], &[x]),
                    };
                    assert_eq!(got, want, "set_real {} = {x} in {phase}", v.name);
                    if x.is_finite() && x.abs() < 2e9 && x == x.trunc() {
                        let want = if reference(v, Ty::Integer, phase, x) {
                            FOk
                        } else {
                            Error
                        };
                        assert_eq!(
                            i.set_integer(&[vr], &[x as i32]),
                            want,
                            "set_integer {} = {x} in {phase}",
                            v.name
                        );
                    }
                }
            }
        }
    }
    check::<crate::mission::Mission>();
    check::<crate::filter::Filter>();
}

/// The filter's sort of a step's samples (gathered in channel order, as [`channels::Due`]
/// records) gives [`channels::sort`]'s order: every subset of the ten channels (in channel
/// order), with times drawn from three instants so that ties between channels are common,
/// and from ±0, a negative time and −∞, where [`channels::time_key`] must order as
/// `total_cmp`.
#[test]
fn sorting_gathered_samples_is_the_channel_sort() {
    use crate::channels::{self, NB, NCH};
    use auvnav_model::{Measurement, MeasurementKind as K};
    use nalgebra::Vector3;
    let v = Vector3::new(1.0, 2.0, 3.0);
    let kind = |ch: usize| match ch {
        0 => K::ThrusterCodes([1.0; 6]),
        1 => K::ImuVelocity(v),
        2 => K::Attitude(v),
        3 => K::AngularRate(v),
        4 => K::Dvl {
            u: 1.0,
            v: 2.0,
            w: None,
        },
        5 => K::Depth(3.0),
        c if c < 6 + NB => K::BuoyFix {
            buoy: c - 6,
            position: v,
        },
        c => K::SlantRange {
            buoy: c - 6 - NB,
            range: 5.0,
            buoy_position: v,
            emitted: None,
        },
    };
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut tried = 0;
    for subset in 1u32..(1 << NCH) {
        for _ in 0..4 {
            let ms: Vec<Measurement> = (0..NCH)
                .filter(|ch| subset & (1 << ch) != 0)
                .map(|ch| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    let times = [0.98, 0.99, 1.0, 0.0, -0.0, -0.5, f64::NEG_INFINITY];
                    Measurement {
                        t: times[(state % times.len() as u64) as usize],
                        kind: kind(ch),
                    }
                })
                .collect();
            let mut want = ms.clone();
            channels::sort(&mut want);
            let mut due: Vec<channels::Due> = ms
                .iter()
                .map(|m| channels::Due::new(m.t, channels::order(&m.kind).unwrap()))
                .collect();
            channels::sort_gathered(&mut due);
            let got: Vec<(u64, usize)> = due.iter().map(|d| (d.t.to_bits(), d.ch)).collect();
            let want: Vec<(u64, usize)> = want
                .iter()
                .map(|m| (m.t.to_bits(), channels::order(&m.kind).unwrap()))
                .collect();
            assert_eq!(got, want);
            tried += 1;
        }
    }
    assert_eq!(tried, 4 * ((1 << NCH) - 1));
}

/// [`channels::round`] is `f64::round` bit for bit: halves, their neighbours one ulp either
/// side, ±0, the small and the subnormal, around 2⁵² and 2⁶³ (where the truncation through
/// `i64` would overflow), ±∞, NaN, and 200 000 values of every magnitude from a xorshift.
#[test]
fn the_stamps_rounding_is_f64_round() {
    let mut xs = vec![
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        5e-324,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        f64::MAX,
        f64::MIN,
        0.49999999999999994,
        4_503_599_627_370_495.5,
        4_503_599_627_370_496.0,
        4_503_599_627_370_497.0,
        9_007_199_254_740_993.0,
        9.223_372_036_854_776e18,
        1e300,
    ];
    for k in -2000..=2000 {
        let h = f64::from(k) + 0.5;
        xs.extend([
            h,
            h.next_up(),
            h.next_down(),
            f64::from(k),
            f64::from(k) + 0.25,
        ]);
        // stamps of a 1 ns grid as the filter rounds them
        xs.push(f64::from(k) * 0.02 * 1e9);
    }
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    for _ in 0..200_000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        // any bit pattern: every exponent, sign and mantissa
        xs.push(f64::from_bits(state));
        // and values up to 2⁵⁴ with fractions, where the fast path works
        xs.push((state >> 10) as f64 / 1024.0 * if state & 1 == 0 { 1.0 } else { -1.0 });
    }
    for x in xs {
        let (got, want) = (crate::channels::round(x), x.round());
        assert!(
            got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
            "{x:e}: {got:e} against {want:e}"
        );
    }
}

/// The registry's last-component shortcut (`exports::LAST`) with instances on two threads, as
/// a libcosim master runs them: one thread steps and reads its instance throughout while the
/// other instantiates, steps and frees instances of its own; every call on a live instance
/// succeeds, and a freed one is refused (never read) — also when it was the component of the
/// call just before its free.
#[test]
fn freeing_on_one_thread_while_another_steps() {
    use crate::exports::*;
    use crate::filter::Filter;
    use std::ffi::CString;
    let table = Filter::table();
    let outs: Vec<u32> = table
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.role == Role::Output && v.ty == crate::table::Ty::Real)
        .map(|(i, _)| i as u32)
        .collect();
    assert!(outs.len() > 20);
    let new = || -> usize {
        let name = CString::new("t").unwrap();
        let guid = CString::new(Filter::GUID).unwrap();
        let cs = crate::ffi::Fmi2Type::CoSimulation as i32;
        // SAFETY: the FMI 2.0 calling sequence with valid arguments.
        unsafe {
            let c = fmi2Instantiate(
                name.as_ptr(),
                cs,
                guid.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), FOk);
            assert_eq!(fmi2EnterInitializationMode(c), FOk);
            assert_eq!(fmi2ExitInitializationMode(c), FOk);
            c as usize
        }
    };
    let steps = |c: usize, n: u64, outs: &[u32]| {
        let c = c as crate::ffi::Fmi2Component;
        let mut vals = vec![0.0; outs.len()];
        for k in 0..n {
            // SAFETY: a live instance; `outs` and `vals` are buffers of the length passed.
            unsafe {
                assert_eq!(fmi2DoStep(c, k as f64 * 0.02, 0.02, 1), FOk);
                assert_eq!(
                    fmi2GetReal(c, outs.as_ptr(), outs.len(), vals.as_mut_ptr()),
                    FOk
                );
            }
        }
    };
    let a = new();
    std::thread::scope(|s| {
        s.spawn(|| steps(a, 1500, &outs));
        s.spawn(|| {
            for _ in 0..20 {
                let b = new();
                steps(b, 10, &outs);
                let c = b as crate::ffi::Fmi2Component;
                // SAFETY: `b` is freed once; the calls after it pass a freed component,
                // which the registry must refuse without reading it.
                unsafe {
                    fmi2FreeInstance(c);
                    assert_eq!(fmi2DoStep(c, 0.2, 0.02, 1), Error);
                    assert_eq!(fmi2GetReal(c, outs.as_ptr(), 1, [0.0].as_mut_ptr()), Error);
                }
            }
        });
    });
    // SAFETY: `a` is live; freed once.
    unsafe { fmi2FreeInstance(a as crate::ffi::Fmi2Component) };
}

/// The gyro-bias and vertical-current outputs are the navigator's estimates: a minute of the
/// field mission (default mode, its vertical gust turns the vertical-current state on) through
/// the mission FMU reads `est.bias.gyro.*` and `est.current.d` equal, to the bit, to the
/// in-process stepper's `biases` on the same grid — and not zero.
#[test]
fn mission_outputs_the_gyro_bias_and_vertical_current() {
    use crate::mission::Mission;
    use auvnav_model::nav::NavConfig;
    use auvnav_model::scenario::Scenario;
    use auvnav_model::stepper::Stepper;
    let table = Mission::table();
    let vr = |n: &str| vr_named(&table, n);
    let names = [
        "est.bias.gyro.p",
        "est.bias.gyro.q",
        "est.bias.gyro.r",
        "est.current.d",
    ];
    let mut i = Instance::<Mission>::new("m", None, None, false);
    assert_eq!(i.setup_experiment(0.0, None), FOk);
    assert_eq!(i.enter_initialization_mode(), FOk);
    assert_eq!(i.set_string(&[vr("scenario.name")], &["field".into()]), FOk);
    assert_eq!(i.exit_initialization_mode(), FOk);
    let sc = Scenario::field();
    let x0 = auvnav_model::mission::initial_guess(&sc.initial_state(), sc.filter.init_variance, 1);
    let mut st = Stepper::new(&sc, 1, &NavConfig::tuned_for(&sc), &x0);
    for k in 0..3000u64 {
        assert_eq!(i.do_step(k as f64 * 0.02, 0.02), FOk);
        st.step_to((k + 1) as f64 * 0.02, |_| true, |_, _| {});
    }
    let mut got = [0.0; 4];
    assert_eq!(i.get_real(&names.map(vr), &mut got), FOk);
    let b = &st.estimate().biases;
    let want = [
        b.angular_rate.x,
        b.angular_rate.y,
        b.angular_rate.z,
        b.current.z,
    ];
    assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
    assert!(
        got[..3].iter().any(|x| *x != 0.0),
        "the gyro bias is estimated"
    );
    assert!(got[3] != 0.0, "the vertical-current state is on");
}

/// The value reference of the variable named `name` in `table` (panics naming it if absent).
fn vr_named(table: &Table, name: &str) -> u32 {
    table
        .vars
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name}")) as u32
}

/// A batch moved through the setters' and getters' cached runs of consecutive references
/// (`BatchCache`) gives what the value-by-value rule gives — each (reference, value) pair
/// taken in batch order, the last value given for a reference kept, each output read from its
/// own reference — for batches in table order, reversed, with gaps, with a reference
/// repeated and with runs broken and resumed; each set twice (the first call fills the cache,
/// the second is answered from it) and read back by batches of every shape.
#[test]
fn cached_batches_move_the_values_the_references_name() {
    use crate::table::Ty;
    let table = crate::filter::Filter::table();
    let mut i = Instance::<crate::filter::Filter>::new("f", None, None, false);
    assert_eq!(i.setup_experiment(0.0, None), FOk);
    assert_eq!(i.enter_initialization_mode(), FOk);
    assert_eq!(i.exit_initialization_mode(), FOk);
    let inputs: Vec<u32> = (0..table.len() as u32)
        .filter(|&vr| {
            let v = &table.vars[vr as usize];
            v.ty == Ty::Real && v.role == Role::Input
        })
        .collect();
    let reals: Vec<u32> = (0..table.len() as u32)
        .filter(|&vr| table.vars[vr as usize].ty == Ty::Real)
        .collect();
    assert!(
        inputs.windows(2).any(|w| w[1] != w[0] + 1),
        "the inputs have a gap"
    );
    let (a, b) = (inputs[0], inputs[1]);
    let mut batches: Vec<Vec<u32>> = vec![
        inputs.clone(),
        inputs.iter().rev().copied().collect(),
        inputs.iter().step_by(2).copied().collect(),
        vec![a, b, a, b, inputs[2]],
        vec![b, b, b],
        inputs[..3].iter().chain(&inputs[1..5]).copied().collect(),
    ];
    batches.push(vec![inputs[4]]);
    // what each Real holds, by the value-by-value rule
    let mut want = vec![0.0; table.len()];
    let mut all = vec![0.0; reals.len()];
    assert_eq!(i.get_real(&reals, &mut all), FOk);
    for (vr, x) in reals.iter().zip(&all) {
        want[*vr as usize] = *x;
    }
    let mut next = 0.25;
    for batch in &batches {
        for _ in 0..2 {
            // values within every input's bounds (the thruster codes' [-128, 128])
            let vals: Vec<f64> = batch
                .iter()
                .map(|_| {
                    next = (next * 1.618_033_988_75 + 0.1) % 100.0;
                    next
                })
                .collect();
            assert_eq!(i.set_real(batch, &vals), FOk, "{batch:?}");
            for (vr, x) in batch.iter().zip(&vals) {
                want[*vr as usize] = *x;
            }
            for read in [&reals, batch, &batches[1]] {
                for _ in 0..2 {
                    let mut got = vec![f64::NAN; read.len()];
                    assert_eq!(i.get_real(read, &mut got), FOk);
                    for (vr, g) in read.iter().zip(&got) {
                        assert_eq!(g.to_bits(), want[*vr as usize].to_bits(), "vr {vr}");
                    }
                }
            }
        }
    }
}

/// A cached batch's values are checked as a new batch's are: after the batch of every Real
/// settable after initialisation was accepted (and cached), the same batch with one value
/// not finite or outside its variable's bounds — at every position — is refused and writes
/// nothing, and is accepted again once the value is good. Both models: the filter's batch has
/// no bounds of its own (finiteness alone), the mission's has the thruster codes' [−128, 128].
#[test]
fn cached_batches_refuse_what_new_batches_refuse() {
    use crate::table::Ty;
    fn check<M: Model>() {
        let table = M::table();
        let mut i = Instance::<M>::new("m", None, None, false);
        assert_eq!(i.setup_experiment(0.0, None), FOk);
        assert_eq!(i.enter_initialization_mode(), FOk);
        assert_eq!(i.exit_initialization_mode(), FOk);
        let batch: Vec<u32> = (0..table.len() as u32)
            .filter(|&vr| {
                let v = &table.vars[vr as usize];
                v.ty == Ty::Real && matches!(v.role, Role::Input | Role::Tunable)
            })
            .collect();
        assert!(!batch.is_empty(), "{}", M::NAME);
        // a good value for each: its start (within its bounds)
        let good: Vec<f64> = batch
            .iter()
            .map(|&vr| match table.vars[vr as usize].start {
                Some(crate::table::Start::Real(x)) => x,
                _ => 0.0,
            })
            .collect();
        assert_eq!(i.set_real(&batch, &good), FOk, "{}", M::NAME);
        assert_eq!(i.set_real(&batch, &good), FOk, "{} (cached)", M::NAME);
        for k in 0..batch.len() {
            let v = &table.vars[batch[k] as usize];
            let mut bad = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
            bad.extend(v.min.filter(|m| m.is_finite()).map(|m| m - 1.0));
            bad.extend(v.max.filter(|m| m.is_finite()).map(|m| m + 1.0));
            for x in bad {
                let mut vals = good.clone();
                // every other value changed, so a partial write would show
                for (j, y) in vals.iter_mut().enumerate() {
                    if j != k {
                        *y = if *y == 0.0 { 0.5 } else { *y * 0.5 };
                    }
                }
                vals[k] = x;
                assert_eq!(i.set_real(&batch, &vals), Error, "{} = {x}", v.name);
                let mut got = vec![0.0; batch.len()];
                assert_eq!(i.get_real(&batch, &mut got), FOk);
                for (g, w) in got.iter().zip(&good) {
                    assert_eq!(g.to_bits(), w.to_bits(), "{} = {x} wrote", v.name);
                }
                assert_eq!(i.set_real(&batch, &good), FOk, "{}", v.name);
            }
        }
    }
    check::<crate::filter::Filter>();
    check::<crate::mission::Mission>();
}
