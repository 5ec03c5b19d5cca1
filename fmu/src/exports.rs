//! The 34 exported FMI 2.0 functions (25 common + 9 Co-Simulation). Each body runs inside
//! `catch_unwind`: a panic becomes fmi2Error (instance in phase Error), never an abort of the
//! importer. Instances are told apart by the GUID given to fmi2Instantiate, so one shared
//! library serves both models.

#![allow(non_snake_case)]

use std::ffi::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::ffi::*;
use crate::filter::Filter;
use crate::instance::{c_str, mask, Instance, Model};
use crate::mission::Mission;

/// An instance of either model.
pub enum AnyInstance {
    /// AuvNavMission.
    Mission(Box<Instance<Mission>>),
    /// AuvNavFilter.
    Filter(Box<Instance<Filter>>),
}

macro_rules! with {
    ($a:expr, $i:ident => $body:expr) => {
        match $a {
            AnyInstance::Mission($i) => $body,
            AnyInstance::Filter($i) => $body,
        }
    };
}

/// What fmi2Component points to.
pub struct Handle {
    inst: AnyInstance,
}

/// The live handles: the addresses fmi2Instantiate returned and fmi2FreeInstance has not
/// freed. A component is looked up here before it is dereferenced, so a null, freed or foreign
/// pointer is refused without ever being read.
static LIVE: std::sync::Mutex<std::collections::BTreeSet<usize>> =
    std::sync::Mutex::new(std::collections::BTreeSet::new());

fn live() -> std::sync::MutexGuard<'static, std::collections::BTreeSet<usize>> {
    // A panic while the lock was held cannot leave the set half-updated (insert and remove
    // are single calls), so a poisoned lock is still a valid set.
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Registers a new handle and returns it as the fmi2Component.
fn register(h: Box<Handle>) -> Fmi2Component {
    let p = Box::into_raw(h);
    live().insert(p as usize);
    p as Fmi2Component
}

/// The component the latest registry lookup found live, or 0. An importer calls one
/// instance's functions in turn (fmi2SetReal, fmi2DoStep, fmi2GetReal every step), and a call
/// on the component of the call before it is answered from here without taking the registry's
/// lock. It is only ever set to a component found in the registry, under the registry's lock,
/// and [`unregister`] clears it under that lock before the box is freed: a component equal to
/// it is in the registry (a freed one never matches, nor a new instance at a freed one's
/// address until it has been looked up in the registry itself).
static LAST: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// The handle behind `c`, if `c` is a live handle. Inlined into every exported function: the
/// common case is one load and compare of `LAST` (out of line with the registry's lookup,
/// ≈ 14 instructions a call); the lookup stays out of line in [`registered`].
#[inline(always)]
fn handle<'a>(c: Fmi2Component) -> Option<&'a mut Handle> {
    use std::sync::atomic::Ordering;
    let addr = c as usize;
    if (addr == 0 || LAST.load(Ordering::Acquire) != addr) && !registered(addr) {
        return None;
    }
    // SAFETY: `c` is in the registry (looked up just above, or equal to `LAST`, which holds
    // only registered components), so it is a pointer made by Box::into_raw in `register`
    // and not yet freed by `unregister`; the FMI standard forbids calling one instance's
    // functions concurrently, so no other reference to it is live.
    Some(unsafe { &mut *(c as *mut Handle) })
}

/// True when `addr` is a live handle, which then becomes `LAST` ([`handle`]'s lookup when
/// the component is not the last one looked up).
#[cold]
#[inline(never)]
fn registered(addr: usize) -> bool {
    let set = live();
    if !set.contains(&addr) {
        return false;
    }
    LAST.store(addr, std::sync::atomic::Ordering::Release);
    true
}

/// Takes a live handle out of the registry, giving back its box; None for anything else.
fn unregister(c: Fmi2Component) -> Option<Box<Handle>> {
    {
        let mut set = live();
        if !set.remove(&(c as usize)) {
            return None;
        }
        // no lookup may answer from `LAST` for a component being freed
        LAST.store(0, std::sync::atomic::Ordering::Release);
    }
    // SAFETY: it was in the registry (made by Box::into_raw, not freed) and is now out of it,
    // so this is the one and only Box::from_raw of that pointer.
    Some(unsafe { Box::from_raw(c as *mut Handle) })
}

fn guard(
    c: Fmi2Component,
    f: &str,
    body: impl FnOnce(&mut AnyInstance) -> Fmi2Status,
) -> Fmi2Status {
    let Some(h) = handle(c) else {
        return Fmi2Status::Error;
    };
    match catch_unwind(AssertUnwindSafe(|| body(&mut h.inst))) {
        Ok(s) => s,
        Err(_) => catch_unwind(AssertUnwindSafe(|| with!(&mut h.inst, i => i.poisoned(f))))
            .unwrap_or(Fmi2Status::Fatal),
    }
}

/// Slice from an importer's (pointer, length), None if null with a non-zero length.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer's arrays of n elements (FMI contract).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as above.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: usize,
    cats: *const Fmi2String,
) -> Fmi2Status {
    guard(c, "fmi2SetDebugLogging", |a| {
        with!(a, i => {
            // SAFETY: n category strings (FMI contract).
            let Some(ptrs) = (unsafe { slice(cats, n) }) else {
                return i.error("fmi2SetDebugLogging: categories is null");
            };
            let name = |p: &Fmi2String| {
                // SAFETY: each category is null or a NUL-terminated string (FMI contract).
                unsafe { c_str(*p) }.unwrap_or_default()
            };
            let names: Vec<String> = ptrs.iter().map(name).collect();
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            i.set_debug_logging(on != FMI2_FALSE, &refs)
        })
    })
}

fn log_without_instance(functions: *const Fmi2CallbackFunctions, name: Fmi2String, msg: &str) {
    if functions.is_null() {
        return;
    }
    // SAFETY: the importer's callback struct.
    let f = unsafe { &*functions };
    if let Some(logger) = f.logger {
        let text = crate::instance::log_text(msg);
        let name = if name.is_null() { c"".as_ptr() } else { name };
        // SAFETY: the importer's logger, called with finished text ('%' escaped) and no
        // arguments.
        unsafe {
            logger(
                f.component_environment,
                name,
                Fmi2Status::Error,
                c"logStatusError".as_ptr(),
                text.as_ptr(),
            )
        }
    }
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    name: Fmi2String,
    ty: c_int,
    guid: Fmi2String,
    resources: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: C strings from the importer (or null).
        let (n, g, res) = unsafe { (c_str(name), c_str(guid), c_str(resources)) };
        let Some(n) = n.filter(|n| !n.is_empty()) else {
            log_without_instance(
                functions,
                name,
                "fmi2Instantiate: instanceName is null or empty",
            );
            return std::ptr::null_mut();
        };
        if ty != Fmi2Type::CoSimulation as c_int {
            log_without_instance(
                functions,
                name,
                "fmi2Instantiate: only fmi2CoSimulation is supported",
            );
            return std::ptr::null_mut();
        }
        let fns = if functions.is_null() {
            None
        } else {
            // SAFETY: not null, and the importer keeps its callback functions alive for the
            // life of the instance (FMI contract).
            Some(unsafe { &*functions })
        };
        let on = logging_on != FMI2_FALSE;
        let inst = match g.as_deref() {
            Some(Mission::GUID) => {
                AnyInstance::Mission(Box::new(Instance::new(&n, res.as_deref(), fns, on)))
            }
            Some(Filter::GUID) => {
                AnyInstance::Filter(Box::new(Instance::new(&n, res.as_deref(), fns, on)))
            }
            other => {
                log_without_instance(
                    functions,
                    name,
                    &format!(
                        "fmi2Instantiate: GUID `{}` is neither {} ({}) nor {} ({})",
                        other.unwrap_or("(none)"),
                        Mission::GUID,
                        Mission::NAME,
                        Filter::GUID,
                        Filter::NAME
                    ),
                );
                return std::ptr::null_mut();
            }
        };
        register(Box::new(Handle { inst }))
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(h) = unregister(c) {
            with!(&h.inst, i => i.call("fmi2FreeInstance"));
            drop(h);
        }
    }));
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tol_defined: Fmi2Boolean,
    _tol: f64,
    start: f64,
    stop_defined: Fmi2Boolean,
    stop: f64,
) -> Fmi2Status {
    guard(
        c,
        "fmi2SetupExperiment",
        |a| with!(a, i => i.setup_experiment(start, (stop_defined != FMI2_FALSE).then_some(stop))),
    )
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    guard(
        c,
        "fmi2EnterInitializationMode",
        |a| with!(a, i => i.enter_initialization_mode()),
    )
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    guard(
        c,
        "fmi2ExitInitializationMode",
        |a| with!(a, i => i.exit_initialization_mode()),
    )
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    guard(c, "fmi2Terminate", |a| with!(a, i => i.terminate()))
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    guard(c, "fmi2Reset", |a| with!(a, i => i.reset()))
}

/// One exported getter or setter: `$ptr` is `*mut T` for a getter, `*const T` for a setter,
/// and `$slice` turns it into the matching slice (`slice_mut` or `slice`).
macro_rules! accessor {
    ($fname:ident, $lit:literal, $ptr:ty, $slice:ident, $m:ident) => {
        /// Exported FMI 2.0 getter/setter (standard section 2.1.7).
        ///
        /// # Safety
        /// `vr` and `value` point to `n` elements (FMI 2.0).
        #[no_mangle]
        pub unsafe extern "C" fn $fname(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            n: usize,
            value: $ptr,
        ) -> Fmi2Status {
            guard(c, $lit, |a| {
                with!(a, i => {
                    // SAFETY: n value references and n values (FMI contract).
                    let (vr, value) = unsafe { (slice(vr, n), $slice(value, n)) };
                    let (Some(vr), Some(value)) = (vr, value) else {
                        return i.error(concat!($lit, ": null array argument"));
                    };
                    i.$m(vr, value)
                })
            })
        }
    };
}
accessor!(fmi2GetReal, "fmi2GetReal", *mut f64, slice_mut, get_real);
accessor!(
    fmi2GetInteger,
    "fmi2GetInteger",
    *mut c_int,
    slice_mut,
    get_integer
);
accessor!(
    fmi2GetBoolean,
    "fmi2GetBoolean",
    *mut c_int,
    slice_mut,
    get_boolean
);
accessor!(
    fmi2GetString,
    "fmi2GetString",
    *mut Fmi2String,
    slice_mut,
    get_string
);
accessor!(fmi2SetReal, "fmi2SetReal", *const f64, slice, set_real);
accessor!(
    fmi2SetInteger,
    "fmi2SetInteger",
    *const c_int,
    slice,
    set_integer
);
accessor!(
    fmi2SetBoolean,
    "fmi2SetBoolean",
    *const c_int,
    slice,
    set_boolean
);

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2String,
) -> Fmi2Status {
    guard(c, "fmi2SetString", |a| {
        with!(a, i => {
            // SAFETY: n value references and n strings (FMI contract).
            let (vr, value) = unsafe { (slice(vr, n), slice(value, n)) };
            let (Some(vr), Some(value)) = (vr, value) else {
                return i.error("fmi2SetString: null array argument");
            };
            let mut strs = Vec::with_capacity(n);
            for p in value {
                // SAFETY: NUL-terminated strings from the importer.
                match unsafe { c_str(*p) } {
                    Some(s) => strs.push(s),
                    None => return i.error("fmi2SetString: null or non-UTF-8 string"),
                }
            }
            i.set_string(vr, &strs)
        })
    })
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    guard(c, "fmi2GetFMUstate", |a| {
        with!(a, i => {
            if state.is_null() {
                return i.error("fmi2GetFMUstate: FMUstate is null");
            }
            // SAFETY: checked non-null; the importer's slot.
            i.get_state(unsafe { &mut *state })
        })
    })
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    guard(c, "fmi2SetFMUstate", |a| with!(a, i => i.set_state(state)))
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    guard(c, "fmi2FreeFMUstate", |a| {
        with!(a, i => {
            if state.is_null() {
                return i.error("fmi2FreeFMUstate: FMUstate is null");
            }
            // SAFETY: checked non-null.
            i.free_state(unsafe { &mut *state })
        })
    })
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    guard(c, "fmi2SerializedFMUstateSize", |a| {
        with!(a, i => {
            if size.is_null() {
                return i.error("fmi2SerializedFMUstateSize: size is null");
            }
            // SAFETY: checked non-null.
            i.serialized_size(state, unsafe { &mut *size })
        })
    })
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    guard(c, "fmi2SerializeFMUstate", |a| {
        with!(a, i => {
            // SAFETY: a buffer of `size` bytes.
            let Some(out) = (unsafe { slice_mut(bytes as *mut u8, size) }) else {
                return i.error("fmi2SerializeFMUstate: buffer is null");
            };
            i.serialize(state, out)
        })
    })
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    guard(c, "fmi2DeSerializeFMUstate", |a| {
        with!(a, i => {
            // SAFETY: `size` bytes from the importer.
            let Some(input) = (unsafe { slice(bytes as *const u8, size) }) else {
                return i.error("fmi2DeSerializeFMUstate: buffer is null");
            };
            if state.is_null() {
                return i.error("fmi2DeSerializeFMUstate: FMUstate is null");
            }
            // SAFETY: checked non-null.
            i.deserialize(input, unsafe { &mut *state })
        })
    })
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _vu: *const Fmi2ValueReference,
    _nu: usize,
    _vk: *const Fmi2ValueReference,
    _nk: usize,
    _dvk: *const f64,
    _dvu: *mut f64,
) -> Fmi2Status {
    guard(
        c,
        "fmi2GetDirectionalDerivative",
        |a| with!(a, i => i.unsupported("fmi2GetDirectionalDerivative", mask::INIT | mask::STEP | mask::TERM | mask::ERR)),
    )
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Fmi2Status {
    guard(
        c,
        "fmi2SetRealInputDerivatives",
        |a| with!(a, i => i.unsupported("fmi2SetRealInputDerivatives", mask::INST | mask::INIT | mask::STEP)),
    )
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Fmi2Status {
    guard(
        c,
        "fmi2GetRealOutputDerivatives",
        |a| with!(a, i => i.unsupported("fmi2GetRealOutputDerivatives", mask::STEP | mask::TERM | mask::ERR)),
    )
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    t: f64,
    h: f64,
    _no_set_prior: Fmi2Boolean,
) -> Fmi2Status {
    guard(c, "fmi2DoStep", |a| with!(a, i => i.do_step(t, h)))
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    // No step is ever pending (canRunAsynchronuously = false): always an illegal call.
    guard(
        c,
        "fmi2CancelStep",
        |a| with!(a, i => i.unsupported("fmi2CancelStep", 0)),
    )
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    _kind: Fmi2StatusKind,
    _value: *mut Fmi2Status,
) -> Fmi2Status {
    guard(
        c,
        "fmi2GetStatus",
        |a| with!(a, i => i.unsupported("fmi2GetStatus (no asynchronous step)", mask::STEP | mask::TERM | mask::ERR)),
    )
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut f64,
) -> Fmi2Status {
    guard(c, "fmi2GetRealStatus", |a| {
        with!(a, i => {
            if value.is_null() {
                return i.error("fmi2GetRealStatus: value is null");
            }
            // SAFETY: checked non-null.
            i.real_status(kind, unsafe { &mut *value })
        })
    })
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    _kind: Fmi2StatusKind,
    _value: *mut c_int,
) -> Fmi2Status {
    guard(
        c,
        "fmi2GetIntegerStatus",
        |a| with!(a, i => i.unsupported("fmi2GetIntegerStatus (no Integer status kind)", mask::STEP | mask::TERM | mask::ERR)),
    )
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    guard(c, "fmi2GetBooleanStatus", |a| {
        with!(a, i => {
            if value.is_null() {
                return i.error("fmi2GetBooleanStatus: value is null");
            }
            // SAFETY: checked non-null.
            i.boolean_status(kind, unsafe { &mut *value })
        })
    })
}

/// Exported FMI 2.0 function (standard sections 2.1 and 4.2); see the module doc.
///
/// # Safety
/// Pointer arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    _kind: Fmi2StatusKind,
    _value: *mut Fmi2String,
) -> Fmi2Status {
    guard(
        c,
        "fmi2GetStringStatus",
        |a| with!(a, i => i.unsupported("fmi2GetStringStatus (no String status kind)", mask::STEP | mask::TERM | mask::ERR)),
    )
}
