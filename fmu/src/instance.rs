//! The generic FMI 2.0 Co-Simulation instance: the state machine of the standard's
//! section 4.2.4 (as the Reference FMUs' `fmi2Functions.c` enforces it), value access with
//! causality checks, logging, the communication clock and the FMU state (in memory and
//! serialized). A [`Model`] only says how to initialise and how to step.

use std::any::Any;
use std::ffi::{c_char, CStr, CString};
use std::path::PathBuf;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::StateError;
use crate::ffi::*;
use crate::table::{Access, Role, Table, Ty, Values};

/// A model behind the wrapper.
pub trait Model: Clone + Serialize + DeserializeOwned + 'static {
    /// Why initialisation or a step failed (logged, and answered with fmi2Error).
    type Error: std::error::Error;
    /// `modelIdentifier` and `modelName`.
    const NAME: &'static str;
    /// The GUID of its modelDescription.
    const GUID: &'static str;
    /// One-line description for the XML.
    const DESCRIPTION: &'static str;
    /// (startTime, stopTime, stepSize) of `<DefaultExperiment>`.
    const DEFAULT_EXPERIMENT: (f64, f64, f64);

    /// The variable table (single source of value references and XML).
    fn table() -> Table;

    /// Builds the model at fmi2ExitInitializationMode from the parameters and inputs in
    /// `values` and writes the initial outputs into it.
    fn initialize(values: &mut Values, t0: f64, ctx: &InitContext) -> Result<Self, Self::Error>;

    /// Advances the model to `elapsed` seconds after the start time (the `t0` of
    /// [`Model::initialize`]), reading inputs and tunable parameters from `values`, writing
    /// the outputs back. `elapsed` is the wrapper's own grid (see [`Core`]), never a
    /// difference of large communication points. An `Err` is a model failure (fmi2Error).
    fn step(&mut self, values: &mut Values, elapsed: f64) -> Result<(), Self::Error>;
}

/// What initialisation may need from the importer.
#[derive(Debug, Clone, Default)]
pub struct InitContext {
    /// The FMU's `resources/` directory, from fmuResourceLocation.
    pub resources: Option<PathBuf>,
}

/// Lifecycle phase of the standard's CS state machine (serialised with the FMU state, so a
/// restored instance resumes in the right phase even when initialisation was skipped).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// After fmi2Instantiate / fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// After fmi2Terminate.
    Terminated,
    /// After a failed call: only get, reset, set-state and free remain.
    Error,
}

impl std::fmt::Display for Phase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "InitializationMode",
            Phase::StepComplete => "StepComplete",
            Phase::Terminated => "Terminated",
            Phase::Error => "Error",
        })
    }
}

impl Phase {
    fn bit(self) -> u8 {
        match self {
            Phase::Instantiated => 1,
            Phase::InitializationMode => 2,
            Phase::StepComplete => 4,
            Phase::Terminated => 8,
            Phase::Error => 16,
        }
    }
}

/// Allowed-phase masks (FMI 2.0 Table of section 4.2.4).
pub mod mask {
    /// Instantiated.
    pub const INST: u8 = 1;
    /// Initialization mode.
    pub const INIT: u8 = 2;
    /// Step complete.
    pub const STEP: u8 = 4;
    /// Terminated.
    pub const TERM: u8 = 8;
    /// Error.
    pub const ERR: u8 = 16;
    /// Every phase of a live instance.
    pub const ANY: u8 = INST | INIT | STEP | TERM | ERR;
}

/// Everything that is the simulation state (and so goes into an FMU state), nothing that
/// belongs to the importer's session (logger, name, categories).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Core<M> {
    /// Lifecycle phase.
    pub phase: Phase,
    /// Variable values.
    pub values: Values,
    /// The model, once initialised.
    pub model: Option<M>,
    /// startTime of fmi2SetupExperiment.
    pub start_time: f64,
    /// stopTime, when defined.
    pub stop_time: Option<f64>,
    /// Current communication point, s: start_time + elapsed.
    pub time: f64,
    /// Time since start_time, s: anchor + n · anchor_h.
    pub elapsed: f64,
    /// Elapsed time at the start of the current run of equal steps.
    pub anchor: f64,
    /// Step size of the current run.
    pub anchor_h: f64,
    /// Steps taken since the anchor.
    pub n: u64,
}

impl<M> Core<M> {
    fn fresh(table: &Table) -> Self {
        Core {
            phase: Phase::Instantiated,
            values: table.start_values(),
            model: None,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            elapsed: 0.0,
            anchor: 0.0,
            anchor_h: 0.0,
            n: 0,
        }
    }
}

/// Log categories of `<LogCategories>`, in this order.
pub const CATEGORIES: [(&str, &str); 4] = [
    (
        "logStatusError",
        "Errors: illegal call sequence, bad arguments, model failures",
    ),
    ("logStatusWarning", "Warnings"),
    (
        "logEvents",
        "Initialisation, termination, reset, state get/set",
    ),
    ("logCalls", "Every fmi2 call"),
];
const CAT_ERROR: usize = 0;
const CAT_EVENTS: usize = 2;
const CAT_CALLS: usize = 3;

/// Magic of the serialized FMU state format.
pub const STATE_MAGIC: &[u8; 8] = b"AUVNAVFS";
/// Version of the serialized FMU state format; bump on any layout change (13: the default
/// mode's four model-mismatch factor states, N 33 → 37, and their process constants; 14:
/// paper mode's x̂ and P kept in the navigator's estimate only, no longer in its filter; 15:
/// the commanded-thrust noise's force-proportional part and mismatch-factor estimate; 16:
/// the configuration's `fin_remainder_tau`; 17: `input_timeout` and the navigator's time of
/// the last thruster codes; 18: how long the command has been unknown, for the held
/// command's process noise; 19: the scenario's `[disturbance.mismatch] draw`; 20: the
/// default filter's and its bound's memory of the fin remainder's approach to the kink, and
/// the simulator's sample-clock, control and step indices held as f64).
pub const STATE_VERSION: u32 = 20;
/// Header: magic, version (u32 LE), payload length (u64 LE).
const HEADER_LEN: usize = 8 + 4 + 8;

/// An FMU state held in memory: a boxed copy of the [`Core`], tagged with the model name.
pub struct StateBox {
    magic: u64,
    model: &'static str,
    core: Box<dyn Any>,
}
const STATEBOX_MAGIC: u64 = 0x5354_4154_4542_4f58;

/// One instance of model `M`.
pub struct Instance<M: Model> {
    name: CString,
    logger: Fmi2CallbackLogger,
    env: Fmi2ComponentEnvironment,
    categories: [bool; CATEGORIES.len()],
    ctx: InitContext,
    table: Table,
    /// `table.access()`: what the per-value checks of the getters and setters read.
    access: Vec<Access>,
    core: Core<M>,
    strings_out: Vec<CString>,
    /// The last accepted fmi2SetReal batch's value references (see [`BatchCache`]).
    set_cache: BatchCache,
    /// The last accepted fmi2GetReal batch's value references.
    get_cache: BatchCache,
}

/// The value references of the last batch a getter or setter accepted, in the phase it was
/// accepted in, and (setters) each one's bounds in batch order. An importer passes the same
/// references every step: when `vrs` is that batch again in the same phase, the checks that
/// depend only on the references (each names a variable of the right type, settable in this
/// phase) have passed already, and what is left per value is its bounds, read from one
/// contiguous array instead of a table lookup per value. Any other batch takes the full
/// checks (and, accepted, becomes the cached one); the verdicts are the same either way.
///
/// The batch is also kept as its runs of consecutive value references (an importer lists a
/// model's inputs or outputs in their table order: the filter's 45 Real inputs are two runs,
/// broken by the Boolean `dvl.w_valid`), so a cached batch's values are moved run by run as
/// slice copies instead of one indexed load and store per value. The values moved are the
/// same, in the same order (a reference repeated in a batch starts a new run, so the last
/// value given for it is the one kept, as value by value).
#[derive(Debug, Default)]
struct BatchCache {
    /// [`Phase::bit`] of the phase the batch was accepted in; 0 (no phase): none yet.
    phase: u8,
    vrs: Vec<u32>,
    /// `vrs` as (first reference, length) runs of consecutive references, in batch order.
    runs: Vec<(usize, usize)>,
    /// Per reference, its variable's [`Access::min`] (setters only).
    min: Vec<f64>,
    /// Per reference, its variable's [`Access::max`] (setters only).
    max: Vec<f64>,
    /// True when no reference of the batch has bounds of its own (every `min` −`f64::MAX`,
    /// every `max` `f64::MAX`, as for all of the filter's inputs): a value is then admitted
    /// exactly when it is finite, one comparison of |x| with `f64::MAX` (NaN compares false)
    /// instead of two against the bounds read per value.
    unbounded: bool,
}

impl BatchCache {
    /// True when `vrs` is the cached batch, accepted in `phase`.
    #[inline]
    fn hit(&self, phase: u8, vrs: &[u32]) -> bool {
        self.phase == phase && self.vrs == vrs
    }

    /// Caches `vrs`, accepted in `phase` (with their bounds from `access` when `bounds`).
    fn store(&mut self, phase: u8, vrs: &[u32], access: &[Access], bounds: bool) {
        self.phase = phase;
        self.vrs.clear();
        self.vrs.extend_from_slice(vrs);
        self.runs.clear();
        for &vr in vrs {
            let vr = vr as usize;
            match self.runs.last_mut() {
                Some((first, len)) if *first + *len == vr => *len += 1,
                _ => self.runs.push((vr, 1)),
            }
        }
        self.min.clear();
        self.max.clear();
        if bounds {
            self.min
                .extend(vrs.iter().map(|&vr| access[vr as usize].min));
            self.max
                .extend(vrs.iter().map(|&vr| access[vr as usize].max));
        }
        self.unbounded = bounds
            && self.min.iter().all(|&m| m == -f64::MAX)
            && self.max.iter().all(|&m| m == f64::MAX);
    }
}

/// Parses an fmuResourceLocation URI (`file:///dir`, `file:/dir`, `file://localhost/dir`)
/// into a path, percent-decoding it.
pub fn resource_path(uri: &str) -> Option<PathBuf> {
    let rest = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(PathBuf::from(String::from_utf8(out).ok()?))
}

impl<M: Model> Instance<M> {
    /// A new instance (fmi2Instantiate after the GUID check).
    pub fn new(
        name: &str,
        resources: Option<&str>,
        functions: Option<&Fmi2CallbackFunctions>,
        logging_on: bool,
    ) -> Self {
        let table = M::table();
        let core = Core::fresh(&table);
        let inst = Instance {
            name: CString::new(name.replace('\0', "")).unwrap_or_default(),
            logger: functions.and_then(|f| f.logger),
            env: functions.map_or(std::ptr::null_mut(), |f| f.component_environment),
            categories: [true, true, logging_on, logging_on],
            ctx: InitContext {
                resources: resources.and_then(resource_path),
            },
            access: table.access(),
            table,
            core,
            strings_out: Vec::new(),
            set_cache: BatchCache::default(),
            get_cache: BatchCache::default(),
        };
        inst.event(&format!(
            "instantiated {} (resources {})",
            M::NAME,
            inst.ctx
                .resources
                .as_ref()
                .map_or_else(|| "none".to_string(), |p| p.display().to_string())
        ));
        inst
    }

    /// The lifecycle phase.
    pub fn phase(&self) -> Phase {
        self.core.phase
    }

    /// Logs `msg` in category `cat` when that category is on. Inlined: the check, which
    /// every call makes (each fmi2 function logs its call in `logCalls`, off by default), costs
    /// no call of its own; the formatting and the logger's call stay out of line in
    /// [`Self::log_to_importer`].
    #[inline]
    fn log(&self, status: Fmi2Status, cat: usize, msg: &str) {
        if self.categories[cat] {
            self.log_to_importer(status, cat, msg);
        }
    }

    #[inline(never)]
    #[cold]
    fn log_to_importer(&self, status: Fmi2Status, cat: usize, msg: &str) {
        let Some(logger) = self.logger else { return };
        let text = log_text(msg);
        let category = CString::new(CATEGORIES[cat].0).unwrap_or_default();
        // SAFETY: the importer's logger, called with finished text as the message and no
        // arguments: every '%' is escaped, so a printf-style logger prints the text and a
        // logger that does not format reads it as it is.
        unsafe {
            logger(
                self.env,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                text.as_ptr(),
            )
        }
    }

    /// Logs an error and returns fmi2Error.
    pub fn error(&self, msg: &str) -> Fmi2Status {
        self.log(Fmi2Status::Error, CAT_ERROR, msg);
        Fmi2Status::Error
    }

    fn event(&self, msg: &str) {
        self.log(Fmi2Status::Ok, CAT_EVENTS, msg);
    }

    /// Logs a function call (category logCalls).
    pub fn call(&self, msg: &str) {
        self.log(Fmi2Status::Ok, CAT_CALLS, msg);
    }

    /// Checks that `f` may be called in the current phase. Inlined (every fmi2 call makes
    /// it: ≈ 22 instructions a call out of line, three calls a step); the illegal call's
    /// report stays out of line (`illegal`).
    #[inline]
    pub fn allowed(&self, f: &str, mask: u8) -> Result<(), Fmi2Status> {
        self.call(f);
        if self.core.phase.bit() & mask == 0 {
            Err(self.illegal(f))
        } else {
            Ok(())
        }
    }

    #[cold]
    #[inline(never)]
    fn illegal(&self, f: &str) -> Fmi2Status {
        self.error(&format!(
            "{f}: illegal call sequence: not allowed in phase {}",
            self.core.phase
        ))
    }

    /// Called after a panic was caught inside one of this instance's functions.
    pub fn poisoned(&mut self, f: &str) -> Fmi2Status {
        self.core.phase = Phase::Error;
        self.error(&format!(
            "{f}: internal error (panic caught); instance is in phase Error"
        ))
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, cats: &[&str]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2SetDebugLogging", mask::ANY) {
            return s;
        }
        if cats.is_empty() {
            self.categories = [on; CATEGORIES.len()];
            return Fmi2Status::Ok;
        }
        let mut idx = Vec::with_capacity(cats.len());
        for c in cats {
            match CATEGORIES.iter().position(|k| k.0 == *c) {
                Some(i) => idx.push(i),
                None => {
                    return self.error(&format!("fmi2SetDebugLogging: unknown log category `{c}`"))
                }
            }
        }
        for i in idx {
            self.categories[i] = on;
        }
        Fmi2Status::Ok
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2SetupExperiment", mask::INST) {
            return s;
        }
        if !start.is_finite() {
            return self.error(&format!(
                "fmi2SetupExperiment: startTime {start} is not finite"
            ));
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return self.error(&format!(
                    "fmi2SetupExperiment: stopTime {stop} is not finite or before startTime {start}"
                ));
            }
        }
        let c = &mut self.core;
        c.start_time = start;
        c.stop_time = stop;
        c.time = start;
        c.elapsed = 0.0;
        c.anchor = 0.0;
        c.n = 0;
        Fmi2Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2EnterInitializationMode", mask::INST) {
            return s;
        }
        self.core.phase = Phase::InitializationMode;
        Fmi2Status::Ok
    }

    /// fmi2ExitInitializationMode: builds the model from the parameters.
    pub fn exit_initialization_mode(&mut self) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2ExitInitializationMode", mask::INIT) {
            return s;
        }
        match M::initialize(&mut self.core.values, self.core.start_time, &self.ctx) {
            Ok(m) => {
                self.core.model = Some(m);
                self.core.phase = Phase::StepComplete;
                self.event(&format!("initialised at t = {} s", self.core.start_time));
                Fmi2Status::Ok
            }
            Err(e) => {
                self.core.phase = Phase::Error;
                self.error(&format!("fmi2ExitInitializationMode: {e}"))
            }
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2Terminate", mask::STEP | mask::ERR) {
            return s;
        }
        self.core.phase = Phase::Terminated;
        self.event(&format!("terminated at t = {} s", self.core.time));
        Fmi2Status::Ok
    }

    /// fmi2Reset: back to the state right after fmi2Instantiate.
    pub fn reset(&mut self) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2Reset", mask::ANY) {
            return s;
        }
        self.core = Core::fresh(&self.table);
        self.event("reset");
        Fmi2Status::Ok
    }

    fn check_vr(&self, f: &str, vr: u32, ty: Ty) -> Result<&crate::table::Var, Fmi2Status> {
        match self.table.get(vr) {
            Some(v) if v.ty == ty => Ok(v),
            Some(v) => Err(self.error(&format!(
                "{f}: value reference {vr} is `{}` of type {}, not {ty}",
                v.name, v.ty
            ))),
            None => Err(self.error(&format!("{f}: unknown value reference {vr}"))),
        }
    }

    fn check_settable(&self, f: &str, vr: u32, ty: Ty) -> Result<(), Fmi2Status> {
        let v = self.check_vr(f, vr, ty)?;
        let ok = match (v.role, self.core.phase) {
            (Role::Output, _) => false,
            (_, Phase::Instantiated | Phase::InitializationMode) => true,
            (Role::Tunable | Role::Input, Phase::StepComplete) => true,
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            Err(self.error(&format!(
                "{f}: `{}` ({}) cannot be set in phase {}",
                v.name, v.role, self.core.phase
            )))
        }
    }

    /// True when every value reference is a variable of type `ty`: the getters' checks
    /// read from [`Access`] (on a `false` the getter runs [`Self::check_vr`], which names the
    /// first offender).
    fn all_of(&self, vrs: &[u32], ty: Ty) -> bool {
        vrs.iter()
            .all(|&vr| self.access.get(vr as usize).is_some_and(|a| a.ty == ty))
    }

    /// True when every value may be set now: a variable of type `ty` settable in this phase,
    /// the value within its bounds (`x` of each value; finite). The setters' checks read from
    /// [`Access`]; on a `false` the setter runs its own checks, which name the first offender.
    fn all_settable<T: Copy>(&self, vrs: &[u32], vals: &[T], ty: Ty, x: impl Fn(T) -> f64) -> bool {
        let phase = self.core.phase.bit();
        vrs.iter().zip(vals).all(|(&vr, &v)| {
            self.access
                .get(vr as usize)
                .is_some_and(|a| a.ty == ty && a.settable & phase != 0 && a.admits(x(v)))
        })
    }

    const GET_MASK: u8 = mask::INIT | mask::STEP | mask::TERM | mask::ERR;
    const SET_MASK: u8 = mask::INST | mask::INIT | mask::STEP;

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2GetReal", Self::GET_MASK) {
            return s;
        }
        // the pairs (reference, value) there are (the FMI functions pass n of each)
        let n = vrs.len().min(out.len());
        let (vrs, out) = (&vrs[..n], &mut out[..n]);
        // the type check does not depend on the phase: one cached batch for every phase
        if !self.get_cache.hit(1, vrs) {
            if !self.all_of(vrs, Ty::Real) {
                for vr in vrs {
                    if let Err(s) = self.check_vr("fmi2GetReal", *vr, Ty::Real) {
                        return s;
                    }
                }
            }
            self.get_cache.store(1, vrs, &self.access, false);
        }
        // the cached batch is `vrs` now: its runs cover `out` in order
        let reals = &self.core.values.reals[..];
        let mut at = 0;
        for &(vr, len) in &self.get_cache.runs {
            out[at..at + len].copy_from_slice(&reals[vr..vr + len]);
            at += len;
        }
        Fmi2Status::Ok
    }

    /// fmi2GetInteger.
    pub fn get_integer(&self, vrs: &[u32], out: &mut [i32]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2GetInteger", Self::GET_MASK) {
            return s;
        }
        if !self.all_of(vrs, Ty::Integer) {
            for vr in vrs {
                if let Err(s) = self.check_vr("fmi2GetInteger", *vr, Ty::Integer) {
                    return s;
                }
            }
        }
        for (o, vr) in out.iter_mut().zip(vrs) {
            *o = self.core.values.ints[*vr as usize];
        }
        Fmi2Status::Ok
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&self, vrs: &[u32], out: &mut [i32]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2GetBoolean", Self::GET_MASK) {
            return s;
        }
        if !self.all_of(vrs, Ty::Boolean) {
            for vr in vrs {
                if let Err(s) = self.check_vr("fmi2GetBoolean", *vr, Ty::Boolean) {
                    return s;
                }
            }
        }
        for (o, vr) in out.iter_mut().zip(vrs) {
            *o = self.core.values.bools[*vr as usize] as i32;
        }
        Fmi2Status::Ok
    }

    /// fmi2GetString: the pointers stay valid until the next fmi2GetString on this instance.
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const c_char]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2GetString", Self::GET_MASK) {
            return s;
        }
        for vr in vrs {
            if let Err(s) = self.check_vr("fmi2GetString", *vr, Ty::Str) {
                return s;
            }
        }
        self.strings_out.clear();
        for vr in vrs {
            let s = &self.core.values.strs[*vr as usize];
            self.strings_out
                .push(CString::new(s.replace('\0', "")).unwrap_or_default());
        }
        for (o, s) in out.iter_mut().zip(&self.strings_out) {
            *o = s.as_ptr();
        }
        Fmi2Status::Ok
    }

    /// fmi2SetReal: rejects NaN and infinities (the model never sees one).
    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2SetReal", Self::SET_MASK) {
            return s;
        }
        // the pairs (reference, value) there are (the FMI functions pass n of each)
        let n = vrs.len().min(vals.len());
        let (vrs, vals) = (&vrs[..n], &vals[..n]);
        let phase = self.core.phase.bit();
        let accepted = if self.set_cache.hit(phase, vrs) {
            // every value within its bounds (NaN and ±∞ never are), no early exit
            let c = &self.set_cache;
            if c.unbounded {
                vals.iter().fold(true, |ok, x| ok & (x.abs() <= f64::MAX))
            } else {
                vals.iter()
                    .zip(c.min.iter().zip(&c.max))
                    .fold(true, |ok, (x, (lo, hi))| ok & (*x >= *lo) & (*x <= *hi))
            }
        } else if self.all_settable(vrs, vals, Ty::Real, |x| x) {
            self.set_cache.store(phase, vrs, &self.access, true);
            true
        } else {
            false
        };
        if accepted {
            // the cached batch is `vrs` now: its runs cover `vals` in order
            let reals = &mut self.core.values.reals[..];
            let mut at = 0;
            for &(vr, len) in &self.set_cache.runs {
                reals[vr..vr + len].copy_from_slice(&vals[at..at + len]);
                at += len;
            }
            return Fmi2Status::Ok;
        }
        for (vr, x) in vrs.iter().zip(vals) {
            if let Err(s) = self.check_settable("fmi2SetReal", *vr, Ty::Real) {
                return s;
            }
            if !x.is_finite() {
                let name = &self.table.vars[*vr as usize].name;
                return self.error(&format!("fmi2SetReal: `{name}` = {x} is not finite"));
            }
            let v = &self.table.vars[*vr as usize];
            if v.min.is_some_and(|m| *x < m) || v.max.is_some_and(|m| *x > m) {
                return self.error(&format!(
                    "fmi2SetReal: `{}` = {x} outside [{}, {}]",
                    v.name,
                    bound(v.min, "-INF"),
                    bound(v.max, "INF")
                ));
            }
        }
        for (vr, x) in vrs.iter().zip(vals) {
            self.core.values.reals[*vr as usize] = *x;
        }
        Fmi2Status::Ok
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2SetInteger", Self::SET_MASK) {
            return s;
        }
        if self.all_settable(vrs, vals, Ty::Integer, f64::from) {
            for (vr, x) in vrs.iter().zip(vals) {
                self.core.values.ints[*vr as usize] = *x;
            }
            return Fmi2Status::Ok;
        }
        for (vr, x) in vrs.iter().zip(vals) {
            if let Err(s) = self.check_settable("fmi2SetInteger", *vr, Ty::Integer) {
                return s;
            }
            let v = &self.table.vars[*vr as usize];
            let xf = *x as f64;
            if v.min.is_some_and(|m| xf < m) || v.max.is_some_and(|m| xf > m) {
                return self.error(&format!(
                    "fmi2SetInteger: `{}` = {x} outside [{}, {}]",
                    v.name,
                    bound(v.min, "-INF"),
                    bound(v.max, "INF")
                ));
            }
        }
        for (vr, x) in vrs.iter().zip(vals) {
            self.core.values.ints[*vr as usize] = *x;
        }
        Fmi2Status::Ok
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[i32]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2SetBoolean", Self::SET_MASK) {
            return s;
        }
        for vr in vrs {
            if let Err(s) = self.check_settable("fmi2SetBoolean", *vr, Ty::Boolean) {
                return s;
            }
        }
        for (vr, x) in vrs.iter().zip(vals) {
            self.core.values.bools[*vr as usize] = *x != FMI2_FALSE;
        }
        Fmi2Status::Ok
    }

    /// fmi2SetString.
    pub fn set_string(&mut self, vrs: &[u32], vals: &[String]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2SetString", Self::SET_MASK) {
            return s;
        }
        for vr in vrs {
            if let Err(s) = self.check_settable("fmi2SetString", *vr, Ty::Str) {
                return s;
            }
        }
        for (vr, x) in vrs.iter().zip(vals) {
            self.core.values.strs[*vr as usize] = x.clone();
        }
        Fmi2Status::Ok
    }

    /// The importer's time tolerance for a communication point: step arrival jitter
    /// (0.01 arriving as 0.009999999999999998) and summed step sizes stay far below it.
    fn tol(t: f64) -> f64 {
        1e-9 * t.abs().max(1.0)
    }

    /// fmi2DoStep. Internal time is counted from the start time: elapsed = anchor + n·h over
    /// each run of equal step sizes (never a running sum, never a difference of large
    /// communication points); the importer's `t` is only checked against it.
    pub fn do_step(&mut self, t: f64, h: f64) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2DoStep", mask::STEP) {
            return s;
        }
        if !t.is_finite() || !h.is_finite() || h <= 0.0 {
            return self.error(&format!(
                "fmi2DoStep: communication point {t} s / step {h} s: the step must be finite and > 0"
            ));
        }
        let c = &self.core;
        if (t - c.time).abs() > Self::tol(c.time) {
            return self.error(&format!(
                "fmi2DoStep: communication point {t} s differs from the FMU's time {} s",
                c.time
            ));
        }
        let (anchor, n, anchor_h) = if c.n > 0 && (h - c.anchor_h).abs() <= Self::tol(h) * 1e-3 {
            (c.anchor, c.n + 1, c.anchor_h)
        } else {
            (c.elapsed, 1, h)
        };
        let elapsed = anchor + n as f64 * anchor_h;
        let end = c.start_time + elapsed;
        if let Some(stop) = c.stop_time {
            if end > stop + Self::tol(stop) {
                return self.error(&format!(
                    "fmi2DoStep: step to {end} s goes past stopTime {stop} s"
                ));
            }
        }
        let Some(model) = self.core.model.as_mut() else {
            return self.error("fmi2DoStep: no model (internal)");
        };
        match model.step(&mut self.core.values, elapsed) {
            Ok(()) => {
                let c = &mut self.core;
                c.time = end;
                c.elapsed = elapsed;
                c.anchor = anchor;
                c.anchor_h = anchor_h;
                c.n = n;
                Fmi2Status::Ok
            }
            Err(e) => {
                self.core.phase = Phase::Error;
                self.error(&format!("fmi2DoStep at t = {t} s: {e}"))
            }
        }
    }

    /// fmi2GetRealStatus.
    pub fn real_status(&self, kind: Fmi2StatusKind, out: &mut f64) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2GetRealStatus", mask::STEP | mask::TERM | mask::ERR) {
            return s;
        }
        if kind == FMI2_LAST_SUCCESSFUL_TIME {
            *out = self.core.time;
            Fmi2Status::Ok
        } else {
            self.error(&format!(
                "fmi2GetRealStatus: status kind {kind} has no Real value"
            ))
        }
    }

    /// fmi2GetBooleanStatus: fmi2Terminated is always false (the FMU never asks to stop).
    pub fn boolean_status(&self, kind: Fmi2StatusKind, out: &mut i32) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2GetBooleanStatus", mask::STEP | mask::TERM | mask::ERR) {
            return s;
        }
        if kind == FMI2_TERMINATED {
            *out = FMI2_FALSE;
            Fmi2Status::Ok
        } else {
            self.error(&format!(
                "fmi2GetBooleanStatus: status kind {kind} has no Boolean value"
            ))
        }
    }

    /// The functions this FMU does not provide (directional derivatives, input
    /// derivatives, asynchronous steps): a logged fmi2Error.
    pub fn unsupported(&self, f: &str, mask: u8) -> Fmi2Status {
        if let Err(s) = self.allowed(f, mask) {
            return s;
        }
        self.error(&format!(
            "{f}: not supported by this FMU (see its modelDescription)"
        ))
    }

    /// fmi2GetFMUstate: copies the core into `*state` (reusing it if it is ours).
    pub fn get_state(&mut self, state: &mut Fmi2FmuState) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2GetFMUstate", mask::ANY) {
            return s;
        }
        let copy: Box<dyn Any> = Box::new(self.core.clone());
        if !state.is_null() {
            // SAFETY: non-null states were made by us (checked by the magic word).
            let existing = unsafe { &mut *(*state as *mut StateBox) };
            if existing.magic == STATEBOX_MAGIC && existing.model == M::NAME {
                existing.core = copy;
                return Fmi2Status::Ok;
            }
            return self
                .error("fmi2GetFMUstate: *FMUstate is not null and not a state of this model");
        }
        *state = Box::into_raw(Box::new(StateBox {
            magic: STATEBOX_MAGIC,
            model: M::NAME,
            core: copy,
        })) as Fmi2FmuState;
        Fmi2Status::Ok
    }

    fn state_core(&self, f: &str, state: Fmi2FmuState) -> Result<&Core<M>, Fmi2Status> {
        if state.is_null() {
            return Err(self.error(&format!("{f}: FMUstate is null")));
        }
        // SAFETY: the importer hands back a pointer we returned; the magic word guards against
        // foreign pointers as far as a C ABI allows.
        let sb = unsafe { &*(state as *const StateBox) };
        if sb.magic != STATEBOX_MAGIC || sb.model != M::NAME {
            return Err(self.error(&format!("{f}: not an FMU state of {}", M::NAME)));
        }
        sb.core
            .downcast_ref::<Core<M>>()
            .ok_or_else(|| self.error(&format!("{f}: FMU state of another model")))
    }

    /// fmi2SetFMUstate: restores the core, lifecycle phase included.
    pub fn set_state(&mut self, state: Fmi2FmuState) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2SetFMUstate", mask::ANY) {
            return s;
        }
        match self.state_core("fmi2SetFMUstate", state) {
            Ok(c) => {
                self.core = c.clone();
                self.event(&format!("state restored at t = {} s", self.core.time));
                Fmi2Status::Ok
            }
            Err(s) => s,
        }
    }

    /// fmi2FreeFMUstate.
    pub fn free_state(&mut self, state: &mut Fmi2FmuState) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2FreeFMUstate", mask::ANY) {
            return s;
        }
        if state.is_null() {
            return Fmi2Status::Ok;
        }
        if let Err(s) = self.state_core("fmi2FreeFMUstate", *state) {
            return s;
        }
        // SAFETY: checked above to be a StateBox of ours, made by Box::into_raw.
        drop(unsafe { Box::from_raw(*state as *mut StateBox) });
        *state = std::ptr::null_mut();
        Fmi2Status::Ok
    }

    /// Encodes a core: magic, version, payload length, postcard(model name, core).
    fn encode(core: &Core<M>) -> Result<Vec<u8>, StateError> {
        let payload = postcard::to_stdvec(&(M::NAME, core))?;
        let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
        out.extend_from_slice(STATE_MAGIC);
        out.extend_from_slice(&STATE_VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        Ok(out)
    }

    /// Decodes bytes written by `Self::encode`, naming what is wrong.
    pub fn decode(bytes: &[u8]) -> Result<Core<M>, StateError> {
        if bytes.len() < HEADER_LEN {
            return Err(StateError::Short(bytes.len()));
        }
        if &bytes[..8] != STATE_MAGIC {
            return Err(StateError::Magic);
        }
        let mut version = [0; 4];
        version.copy_from_slice(&bytes[8..12]);
        let version = u32::from_le_bytes(version);
        if version != STATE_VERSION {
            return Err(StateError::Version {
                found: version,
                expected: STATE_VERSION,
            });
        }
        let mut len = [0; 8];
        len.copy_from_slice(&bytes[12..20]);
        let len = u64::from_le_bytes(len);
        if len != (bytes.len() - HEADER_LEN) as u64 {
            return Err(StateError::Length {
                found: (bytes.len() - HEADER_LEN) as u64,
                header: len,
            });
        }
        let (name, core): (String, Core<M>) = postcard::from_bytes(&bytes[HEADER_LEN..])?;
        if name != M::NAME {
            return Err(StateError::Model {
                found: name,
                expected: M::NAME,
            });
        }
        Ok(core)
    }

    /// fmi2SerializedFMUstateSize.
    pub fn serialized_size(&mut self, state: Fmi2FmuState, size: &mut usize) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2SerializedFMUstateSize", mask::ANY) {
            return s;
        }
        let bytes = match self.state_core("fmi2SerializedFMUstateSize", state) {
            Ok(c) => Self::encode(c),
            Err(s) => return s,
        };
        match bytes {
            Ok(b) => {
                *size = b.len();

                Fmi2Status::Ok
            }
            Err(e) => self.error(&format!("fmi2SerializedFMUstateSize: {e}")),
        }
    }

    /// fmi2SerializeFMUstate.
    pub fn serialize(&mut self, state: Fmi2FmuState, out: &mut [u8]) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2SerializeFMUstate", mask::ANY) {
            return s;
        }
        let bytes = match self.state_core("fmi2SerializeFMUstate", state) {
            Ok(c) => Self::encode(c),
            Err(s) => return s,
        };
        match bytes {
            Ok(b) if b.len() == out.len() => {
                out.copy_from_slice(&b);
                Fmi2Status::Ok
            }
            Ok(b) => self.error(&format!(
                "fmi2SerializeFMUstate: buffer of {} bytes, state needs {}",
                out.len(),
                b.len()
            )),
            Err(e) => self.error(&format!("fmi2SerializeFMUstate: {e}")),
        }
    }

    /// fmi2DeSerializeFMUstate: a new in-memory state from bytes (validated).
    pub fn deserialize(&mut self, bytes: &[u8], state: &mut Fmi2FmuState) -> Fmi2Status {
        if let Err(s) = self.allowed("fmi2DeSerializeFMUstate", mask::ANY) {
            return s;
        }
        match Self::decode(bytes) {
            Ok(core) => {
                if core.values.reals.len() != self.table.vars.len() {
                    return self.error("fmi2DeSerializeFMUstate: state has another variable table");
                }
                *state = Box::into_raw(Box::new(StateBox {
                    magic: STATEBOX_MAGIC,
                    model: M::NAME,
                    core: Box::new(core),
                })) as Fmi2FmuState;
                Fmi2Status::Ok
            }
            Err(e) => self.error(&format!("fmi2DeSerializeFMUstate: {e}")),
        }
    }
}

/// A log message as the logger receives it: finished text, '%' escaped as "%%" (the message
/// is a printf format to loggers that format) and '#' as "##" (FMI reserves it for
/// value-reference escapes), NULs dropped.
pub fn log_text(msg: &str) -> CString {
    CString::new(msg.replace('\0', "").replace('%', "%%").replace('#', "##")).unwrap_or_default()
}

/// A bound of a variable's range in words (`-INF`/`INF` when absent).
fn bound(b: Option<f64>, absent: &str) -> String {
    b.map_or_else(|| absent.to_string(), |x| x.to_string())
}

/// Copies a C string argument, or None for null / non-UTF-8.
///
/// # Safety
/// `p` must be null or a NUL-terminated string.
pub unsafe fn c_str(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: caller's contract.
        unsafe { CStr::from_ptr(p) }
            .to_str()
            .ok()
            .map(str::to_string)
    }
}
