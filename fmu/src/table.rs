//! One variable table per model: the single source of value-reference dispatch (the
//! [`Values`] store indexes by value reference) and of `modelDescription.xml`.
//!
//! Value references are dense: the variable at position `i` of `ModelVariables` has value
//! reference `i`, so its ModelStructure index is `i + 1`. They are assigned by the builder
//! alone: each `Table::real`/`integer`/`boolean`/`string`/`reals` call returns a typed
//! handle ([`RealVar`], [`IntVar`], [`BoolVar`], [`StrVar`], [`RealVec`]) that the model keeps
//! and reads its values through, so a value reference is written down nowhere and a Real
//! cannot be read as a Boolean.

use auvnav_xml as x;
use serde::{Deserialize, Serialize};

use crate::instance::mask;

macro_rules! handle {
    ($(#[$m:meta])* $name:ident) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        pub struct $name(u32);

        impl $name {
            /// Its value reference.
            pub fn vr(self) -> u32 {
                self.0
            }
        }
    };
}

handle!(
    /// A Real variable of a table (made only by [`Table::real`] and [`RealVec::at`]).
    RealVar
);
handle!(
    /// An Integer variable of a table (made only by [`Table::integer`]).
    IntVar
);
handle!(
    /// A Boolean variable of a table (made only by [`Table::boolean`]).
    BoolVar
);
handle!(
    /// A String variable of a table (made only by [`Table::string`]).
    StrVar
);

/// `N` consecutive Real variables, such as a state vector or a position (made only by
/// [`Table::reals`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RealVec<const N: usize>(u32);

impl<const N: usize> RealVec<N> {
    /// Component `i` (< `N`).
    pub fn at(self, i: usize) -> RealVar {
        assert!(i < N, "component {i} of a {N}-vector");
        RealVar(self.0 + i as u32)
    }

    /// Value reference of its first component.
    pub fn vr(self) -> u32 {
        self.0
    }
}

/// A handle to Real or Integer variables, which may carry a min/max.
pub trait Numeric: Copy {
    /// The value references it covers.
    fn vrs(self) -> std::ops::Range<u32>;
}

impl Numeric for RealVar {
    fn vrs(self) -> std::ops::Range<u32> {
        self.0..self.0 + 1
    }
}

impl Numeric for IntVar {
    fn vrs(self) -> std::ops::Range<u32> {
        self.0..self.0 + 1
    }
}

impl<const N: usize> Numeric for RealVec<N> {
    fn vrs(self) -> std::ops::Range<u32> {
        self.0..self.0 + N as u32
    }
}

/// Type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    Str,
}

impl std::fmt::Display for Ty {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Ty::Real => "Real",
            Ty::Integer => "Integer",
            Ty::Boolean => "Boolean",
            Ty::Str => "String",
        })
    }
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Role::Fixed => "fixed parameter",
            Role::Tunable => "tunable parameter",
            Role::Input => "input",
            Role::Output => "output",
        })
    }
}

/// Causality + variability, the pairs our models use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Parameter fixed after initialisation.
    Fixed,
    /// Parameter changeable between steps.
    Tunable,
    /// Input (continuous for Real, discrete otherwise).
    Input,
    /// Output (continuous for Real, discrete otherwise).
    Output,
}

/// A start value.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// Real start.
    Real(f64),
    /// Integer start.
    Integer(i32),
    /// Boolean start.
    Boolean(bool),
    /// String start.
    Str(&'static str),
}

/// What the per-value checks of fmi2Get*/fmi2Set* read about a variable, in 24 bytes instead
/// of its [`Var`] record (name, description, …): an importer's get or set of dozens of values
/// every step then reads a few cache lines, not one per variable. The checks' verdicts are the
/// ones [`Var`] gives (the instance's slow path, which names the offending variable, is taken
/// only when one fails).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Access {
    /// The variable's type.
    pub ty: Ty,
    /// The phases ([`mask`] bits) in which it may be set.
    pub settable: u8,
    /// Its lower bound, at least −`f64::MAX` (−`f64::MAX` when it has none).
    pub min: f64,
    /// Its upper bound, at most `f64::MAX` (`f64::MAX` when it has none).
    pub max: f64,
}

impl Access {
    /// True when a finite `x` is within the bounds (a non-finite one never is). The bounds
    /// are finite, so the two comparisons are the whole check: ±∞ falls outside them and NaN
    /// compares false (no separate finiteness test in the setters' per-value loop).
    #[inline]
    pub fn admits(&self, x: f64) -> bool {
        x >= self.min && x <= self.max
    }
}

/// One variable.
#[derive(Debug, Clone)]
pub struct Var {
    /// Structured name, e.g. `est.sigma.x`.
    pub name: String,
    /// Type.
    pub ty: Ty,
    /// Causality/variability.
    pub role: Role,
    /// Unit name (one of [`UNITS`]), Reals only.
    pub unit: Option<&'static str>,
    /// Start value: required for parameters and inputs, absent on outputs.
    pub start: Option<Start>,
    /// Minimum (Real/Integer).
    pub min: Option<f64>,
    /// Maximum (Real/Integer).
    pub max: Option<f64>,
    /// Description.
    pub description: String,
    /// Sample-and-hold: an input or output that changes only at communication points
    /// (`variability="discrete"`), such as a sensor channel and its sample time.
    pub discrete: bool,
}

/// A model's variable table.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Variables in value-reference order.
    pub vars: Vec<Var>,
}

impl Table {
    /// The number of variables so far (the next value reference to be assigned).
    pub fn len(&self) -> usize {
        self.vars.len()
    }

    /// Whether the table has no variable yet.
    pub fn is_empty(&self) -> bool {
        self.vars.is_empty()
    }

    fn push(&mut self, v: Var) -> u32 {
        let vr = self.vars.len() as u32;
        self.vars.push(v);
        vr
    }

    /// Adds a Real variable; inputs and parameters take `start`, outputs must pass `None`.
    pub fn real(
        &mut self,
        name: impl Into<String>,
        role: Role,
        unit: Option<&'static str>,
        start: Option<f64>,
        description: impl Into<String>,
    ) -> RealVar {
        RealVar(self.push(Var {
            name: name.into(),
            ty: Ty::Real,
            role,
            unit,
            start: start.map(Start::Real),
            min: None,
            max: None,
            description: description.into(),
            discrete: false,
        }))
    }

    /// Adds an Integer variable.
    pub fn integer(
        &mut self,
        name: impl Into<String>,
        role: Role,
        start: Option<i32>,
        description: impl Into<String>,
    ) -> IntVar {
        IntVar(self.push(Var {
            name: name.into(),
            ty: Ty::Integer,
            role,
            unit: None,
            start: start.map(Start::Integer),
            min: None,
            max: None,
            description: description.into(),
            discrete: false,
        }))
    }

    /// Adds a Boolean variable.
    pub fn boolean(
        &mut self,
        name: impl Into<String>,
        role: Role,
        start: Option<bool>,
        description: impl Into<String>,
    ) -> BoolVar {
        BoolVar(self.push(Var {
            name: name.into(),
            ty: Ty::Boolean,
            role,
            unit: None,
            start: start.map(Start::Boolean),
            min: None,
            max: None,
            description: description.into(),
            discrete: false,
        }))
    }

    /// Adds a String variable.
    pub fn string(
        &mut self,
        name: impl Into<String>,
        role: Role,
        start: Option<&'static str>,
        description: impl Into<String>,
    ) -> StrVar {
        StrVar(self.push(Var {
            name: name.into(),
            ty: Ty::Str,
            role,
            unit: None,
            start: start.map(Start::Str),
            min: None,
            max: None,
            description: description.into(),
            discrete: false,
        }))
    }

    /// Adds `N` consecutive Reals of one role and start value; component `i` gets the name,
    /// unit and description `each(i)` gives.
    pub fn reals<const N: usize>(
        &mut self,
        role: Role,
        start: Option<f64>,
        mut each: impl FnMut(usize) -> (String, Option<&'static str>, String),
    ) -> RealVec<N> {
        let first = self.vars.len() as u32;
        for i in 0..N {
            let (name, unit, description) = each(i);
            self.real(name, role, unit, start, description);
        }
        RealVec(first)
    }

    /// Marks every variable added from now on, while `add` runs, as sample-and-hold
    /// (discrete), and returns what `add` returns.
    pub fn discrete<T>(&mut self, add: impl FnOnce(&mut Self) -> T) -> T {
        let from = self.vars.len();
        let r = add(self);
        for v in &mut self.vars[from..] {
            v.discrete = true;
        }
        r
    }

    /// Sets min/max on a numeric variable (every component of a [`RealVec`]).
    pub fn range(&mut self, h: impl Numeric, min: f64, max: f64) {
        for vr in h.vrs() {
            let v = &mut self.vars[vr as usize];
            v.min = Some(min);
            v.max = Some(max);
        }
    }

    /// The variable behind a value reference.
    pub fn get(&self, vr: u32) -> Option<&Var> {
        self.vars.get(vr as usize)
    }

    /// Each variable's [`Access`], indexed by value reference.
    pub fn access(&self) -> Vec<Access> {
        self.vars
            .iter()
            .map(|v| Access {
                ty: v.ty,
                // every variable but an output before the steps; tunable parameters and
                // inputs between them too
                settable: match v.role {
                    Role::Output => 0,
                    Role::Fixed => mask::INST | mask::INIT,
                    Role::Tunable | Role::Input => mask::INST | mask::INIT | mask::STEP,
                },
                min: v.min.unwrap_or(f64::NEG_INFINITY).max(-f64::MAX),
                max: v.max.unwrap_or(f64::INFINITY).min(f64::MAX),
            })
            .collect()
    }

    /// A value store holding every start value.
    pub fn start_values(&self) -> Values {
        let n = self.vars.len();
        let mut v = Values {
            reals: vec![0.0; n],
            ints: vec![0; n],
            bools: vec![false; n],
            strs: vec![String::new(); n],
        };
        for (i, var) in self.vars.iter().enumerate() {
            match &var.start {
                Some(Start::Real(x)) => v.reals[i] = *x,
                Some(Start::Integer(x)) => v.ints[i] = *x,
                Some(Start::Boolean(x)) => v.bools[i] = *x,
                Some(Start::Str(x)) => v.strs[i] = (*x).to_string(),
                None => {}
            }
        }
        v
    }

    /// The `<ModelVariables>` and `<ModelStructure>` of this table.
    pub fn xml_variables(&self) -> (x::ModelVariables, x::ModelStructure) {
        let mut vars = Vec::with_capacity(self.vars.len());
        let mut outputs = Vec::new();
        // Outputs are computed at the end of a step from the model's state: none depends
        // directly on an input (no feed-through, so no algebraic loop when the FMUs are wired
        // in a loop). Their initial values depend on the fixed parameters only.
        let fixed: Vec<u32> = (1..)
            .zip(&self.vars)
            .filter(|(_, v)| v.role == Role::Fixed)
            .map(|(i, _)| i)
            .collect();
        for (i, v) in self.vars.iter().enumerate() {
            let continuous = v.ty == Ty::Real && !v.discrete;
            let (causality, variability) = match v.role {
                Role::Fixed => (x::Causality::Parameter, x::Variability::Fixed),
                Role::Tunable => (x::Causality::Parameter, x::Variability::Tunable),
                Role::Input if continuous => (x::Causality::Input, x::Variability::Continuous),
                Role::Input => (x::Causality::Input, x::Variability::Discrete),
                Role::Output if continuous => (x::Causality::Output, x::Variability::Continuous),
                Role::Output => (x::Causality::Output, x::Variability::Discrete),
            };
            if v.role == Role::Output {
                outputs.push(i as u32 + 1);
            }
            let kind = match v.ty {
                Ty::Real => x::VariableKind::Real(x::RealAttrs {
                    unit: v.unit.map(str::to_string),
                    display_unit: v.unit.and_then(display_unit).map(str::to_string),
                    min: v.min.map(x::F64),
                    max: v.max.map(x::F64),
                    start: match v.start {
                        Some(Start::Real(s)) => Some(x::F64(s)),
                        _ => None,
                    },
                    ..Default::default()
                }),
                Ty::Integer => x::VariableKind::Integer(x::IntegerAttrs {
                    min: v.min.map(|m| m as i32),
                    max: v.max.map(|m| m as i32),
                    start: match v.start {
                        Some(Start::Integer(s)) => Some(s),
                        _ => None,
                    },
                }),
                Ty::Boolean => x::VariableKind::Boolean(x::BooleanAttrs {
                    start: match v.start {
                        Some(Start::Boolean(s)) => Some(s),
                        _ => None,
                    },
                }),
                Ty::Str => x::VariableKind::String(x::StringAttrs {
                    start: match v.start {
                        Some(Start::Str(s)) => Some(s.to_string()),
                        _ => None,
                    },
                }),
            };
            vars.push(x::ScalarVariable {
                name: v.name.clone(),
                value_reference: i as u32,
                description: (!v.description.is_empty()).then(|| v.description.clone()),
                causality: Some(causality),
                variability: Some(variability),
                initial: None,
                kind,
            });
        }
        (
            x::ModelVariables { variables: vars },
            x::ModelStructure {
                // Every output is initial="calculated", so the standard's InitialUnknowns
                // set is exactly the outputs (fmpy checks it).
                initial_unknowns: (!outputs.is_empty()).then(|| x::Unknowns {
                    unknowns: outputs
                        .iter()
                        .map(|&index| x::Unknown {
                            index,
                            dependencies: Some(x::Dependencies(fixed.clone())),
                        })
                        .collect(),
                }),
                outputs: (!outputs.is_empty()).then(|| x::Unknowns {
                    unknowns: outputs
                        .iter()
                        .map(|&index| x::Unknown {
                            index,
                            dependencies: Some(x::Dependencies(Vec::new())),
                        })
                        .collect(),
                }),
            },
        )
    }

    /// The units the table uses, as `<UnitDefinitions>`.
    pub fn xml_units(&self) -> x::UnitDefinitions {
        let used: Vec<&str> = UNITS
            .iter()
            .map(|u| u.0)
            .filter(|u| self.vars.iter().any(|v| v.unit == Some(*u)))
            .collect();
        x::UnitDefinitions {
            units: UNITS
                .iter()
                .filter(|u| used.contains(&u.0))
                .map(|(name, base, disp)| x::Unit {
                    name: name.to_string(),
                    base_unit: Some(base()),
                    display_units: disp
                        .iter()
                        .map(|(n, f)| x::DisplayUnit {
                            name: n.to_string(),
                            factor: Some(x::F64(*f)),
                            offset: None,
                        })
                        .collect(),
                })
                .collect(),
        }
    }
}

type UnitRow = (
    &'static str,
    fn() -> x::BaseUnit,
    &'static [(&'static str, f64)],
);

/// Units: name, SI base-unit exponents, display units (name, factor: display = factor · value).
pub const UNITS: &[UnitRow] = &[
    // Dimensionless (thruster codes).
    ("1", x::BaseUnit::default, &[]),
    (
        "m",
        || x::BaseUnit {
            m: Some(1),
            ..Default::default()
        },
        &[],
    ),
    (
        "m2",
        || x::BaseUnit {
            m: Some(2),
            ..Default::default()
        },
        &[],
    ),
    (
        "s",
        || x::BaseUnit {
            s: Some(1),
            ..Default::default()
        },
        &[],
    ),
    (
        "rad",
        || x::BaseUnit {
            rad: Some(1),
            ..Default::default()
        },
        &[("deg", 57.295_779_513_082_32)],
    ),
    (
        "m/s",
        || x::BaseUnit {
            m: Some(1),
            s: Some(-1),
            ..Default::default()
        },
        // 1 kn = 1852 m / 3600 s.
        &[("kn", 3600.0 / 1852.0)],
    ),
    (
        "rad/s",
        || x::BaseUnit {
            rad: Some(1),
            s: Some(-1),
            ..Default::default()
        },
        &[("deg/s", 57.295_779_513_082_32)],
    ),
];

fn display_unit(unit: &str) -> Option<&'static str> {
    UNITS
        .iter()
        .find(|u| u.0 == unit)
        .and_then(|u| u.2.first())
        .map(|d| d.0)
}

/// Current values of every variable, indexed by value reference (each type its own vector).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Values {
    /// Reals.
    pub reals: Vec<f64>,
    /// Integers.
    pub ints: Vec<i32>,
    /// Booleans.
    pub bools: Vec<bool>,
    /// Strings.
    pub strs: Vec<String>,
}

/// A typed handle's access to the [`Values`] store.
pub trait Handle: Copy {
    /// What it reads and writes.
    type Value;
    /// Reads it.
    fn get(self, v: &Values) -> Self::Value;
    /// Writes it.
    fn set(self, v: &mut Values, x: Self::Value);
}

impl Handle for RealVar {
    type Value = f64;
    fn get(self, v: &Values) -> f64 {
        v.reals[self.0 as usize]
    }
    fn set(self, v: &mut Values, x: f64) {
        v.reals[self.0 as usize] = x;
    }
}

impl Handle for IntVar {
    type Value = i32;
    fn get(self, v: &Values) -> i32 {
        v.ints[self.0 as usize]
    }
    fn set(self, v: &mut Values, x: i32) {
        v.ints[self.0 as usize] = x;
    }
}

impl Handle for BoolVar {
    type Value = bool;
    fn get(self, v: &Values) -> bool {
        v.bools[self.0 as usize]
    }
    fn set(self, v: &mut Values, x: bool) {
        v.bools[self.0 as usize] = x;
    }
}

impl<const N: usize> Handle for RealVec<N> {
    type Value = nalgebra::SVector<f64, N>;
    fn get(self, v: &Values) -> Self::Value {
        let b = self.0 as usize;
        Self::Value::from_column_slice(&v.reals[b..b + N])
    }
    fn set(self, v: &mut Values, x: Self::Value) {
        let b = self.0 as usize;
        v.reals[b..b + N].copy_from_slice(x.as_slice());
    }
}

impl Values {
    /// The value behind a handle.
    pub fn get<H: Handle>(&self, h: H) -> H::Value {
        h.get(self)
    }

    /// Sets the value behind a handle.
    pub fn set<H: Handle>(&mut self, h: H, x: H::Value) {
        h.set(self, x);
    }

    /// The String behind a handle.
    pub fn string(&self, h: StrVar) -> &str {
        &self.strs[h.0 as usize]
    }
}
