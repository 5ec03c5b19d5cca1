//! The FMI 2.0 calls that `benches/dostep.rs` and `examples/wrapper_steps.rs` both make
//! (included by `#[path]`; not part of the library): an initialised instance through the
//! exported C functions, and the value references of a model's Real variables.

use std::ffi::{c_void, CString};

use auvnav_fmu::exports::*;
use auvnav_fmu::ffi::Fmi2CallbackFunctions;
use auvnav_xml::{Causality, ModelDescription, VariableKind};

/// An instance of the model with `guid` (no callbacks), initialised from t = 0.
pub fn instance(guid: &str) -> *mut c_void {
    let name = CString::new("auvnav-tool").expect("no NUL");
    let guid = CString::new(guid).expect("no NUL");
    let cb = Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    // SAFETY: the FMI 2.0 calling sequence with valid arguments.
    let c =
        unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0) };
    assert!(!c.is_null());
    initialise(c);
    c
}

/// Sets up the experiment at t = 0 and initialises `c`, a new or reset instance.
pub fn initialise(c: *mut c_void) {
    // SAFETY: the FMI 2.0 calling sequence on a live instance.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) as i32, 0);
        assert_eq!(fmi2EnterInitializationMode(c) as i32, 0);
        assert_eq!(fmi2ExitInitializationMode(c) as i32, 0);
    }
}

/// The value references of the Real variables of `md` with `causality` whose name passes `keep`.
pub fn reals(md: &ModelDescription, causality: Causality, keep: impl Fn(&str) -> bool) -> Vec<u32> {
    md.model_variables
        .variables
        .iter()
        .filter(|v| v.causality == Some(causality) && matches!(v.kind, VariableKind::Real(_)))
        .filter(|v| keep(&v.name))
        .map(|v| v.value_reference)
        .collect()
}
