//! One variable table per model: the single source of value-reference dispatch (the
//! [`Values`] store indexes by value reference) and of `modelDescription.xml`.
//!
//! Value references are dense: the variable at position `i` of `ModelVariables` has value
//! reference `i`, so its ModelStructure index is `i + 1`.

use auvnav_xml as x;
use serde::{Deserialize, Serialize};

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
    /// The next value reference to be assigned.
    pub fn next(&self) -> u32 {
        self.vars.len() as u32
    }

    fn push(&mut self, v: Var) -> u32 {
        let vr = self.next();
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
    ) -> u32 {
        self.push(Var {
            name: name.into(),
            ty: Ty::Real,
            role,
            unit,
            start: start.map(Start::Real),
            min: None,
            max: None,
            description: description.into(),
            discrete: false,
        })
    }

    /// Adds an Integer variable.
    pub fn integer(
        &mut self,
        name: impl Into<String>,
        role: Role,
        start: Option<i32>,
        description: impl Into<String>,
    ) -> u32 {
        self.push(Var {
            name: name.into(),
            ty: Ty::Integer,
            role,
            unit: None,
            start: start.map(Start::Integer),
            min: None,
            max: None,
            description: description.into(),
            discrete: false,
        })
    }

    /// Adds a Boolean variable.
    pub fn boolean(
        &mut self,
        name: impl Into<String>,
        role: Role,
        start: Option<bool>,
        description: impl Into<String>,
    ) -> u32 {
        self.push(Var {
            name: name.into(),
            ty: Ty::Boolean,
            role,
            unit: None,
            start: start.map(Start::Boolean),
            min: None,
            max: None,
            description: description.into(),
            discrete: false,
        })
    }

    /// Adds a String variable.
    pub fn string(
        &mut self,
        name: impl Into<String>,
        role: Role,
        start: Option<&'static str>,
        description: impl Into<String>,
    ) -> u32 {
        self.push(Var {
            name: name.into(),
            ty: Ty::Str,
            role,
            unit: None,
            start: start.map(Start::Str),
            min: None,
            max: None,
            description: description.into(),
            discrete: false,
        })
    }

    /// Marks every variable from value reference `from` on as sample-and-hold (discrete).
    pub fn discrete_since(&mut self, from: u32) {
        for v in &mut self.vars[from as usize..] {
            v.discrete = true;
        }
    }

    /// Sets min/max on the last variable added.
    pub fn range(&mut self, min: f64, max: f64) {
        let v = self.vars.last_mut().expect("range() after a variable");
        v.min = Some(min);
        v.max = Some(max);
    }

    /// The variable behind a value reference.
    pub fn get(&self, vr: u32) -> Option<&Var> {
        self.vars.get(vr as usize)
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

impl Values {
    /// Writes a state vector into 12 consecutive Reals starting at `base`.
    pub fn put12(&mut self, base: u32, v: &nalgebra::SVector<f64, 12>) {
        for (i, x) in v.iter().enumerate() {
            self.reals[base as usize + i] = *x;
        }
    }

    /// Writes three consecutive Reals.
    pub fn put3(&mut self, base: u32, v: &nalgebra::Vector3<f64>) {
        for i in 0..3 {
            self.reals[base as usize + i] = v[i];
        }
    }

    /// Reads three consecutive Reals.
    pub fn get3(&self, base: u32) -> nalgebra::Vector3<f64> {
        let b = base as usize;
        nalgebra::Vector3::new(self.reals[b], self.reals[b + 1], self.reals[b + 2])
    }

    /// The Real at `vr`.
    pub fn real(&self, vr: u32) -> f64 {
        self.reals[vr as usize]
    }

    /// The Boolean at `vr`.
    pub fn boolean(&self, vr: u32) -> bool {
        self.bools[vr as usize]
    }

    /// The String at `vr`.
    pub fn string(&self, vr: u32) -> &str {
        &self.strs[vr as usize]
    }
}
