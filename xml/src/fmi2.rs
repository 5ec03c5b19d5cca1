//! Typed FMI 2.0 `modelDescription.xml` (FMI 2.0.x standard, section 2.2, `fmi2ModelDescription.xsd`).
//!
//! The structs mirror the schema: their field order *is* the XSD's element and attribute
//! order, so serde writes a valid document without a post-pass. Optional attributes are
//! `Option`s skipped when `None`, and repeated children are `Vec`s wrapped in `Option` so an
//! empty container (`<Outputs/>`, invalid per the XSD's `minOccurs="1"` on `Unknown`) can never
//! be written: the writer drops empty lists itself ([`ModelDescription::normalised`]).
//!
//! Doubles are written through [`F64`], which writes `INF`/`-INF` (xs:double's spelling; Rust
//! would write `inf`) and the shortest representation that parses back to the same bits.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// An xs:double attribute value that round-trips exactly, `INF`/`-INF` included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F64(pub f64);

impl Serialize for F64 {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format_double(self.0))
    }
}

impl<'de> Deserialize<'de> for F64 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        parse_double(&text)
            .map(F64)
            .ok_or_else(|| serde::de::Error::custom(format!("not an xs:double: {text:?}")))
    }
}

/// Formats a double as xs:double: `INF`, `-INF`, `NaN`, or Rust's shortest round-trip form.
pub fn format_double(v: f64) -> String {
    if v == f64::INFINITY {
        "INF".into()
    } else if v == f64::NEG_INFINITY {
        "-INF".into()
    } else if v.is_nan() {
        "NaN".into()
    } else {
        // `{:?}` is the shortest string that parses back to the same f64 (e.g. "0.1", "1e300").
        format!("{v:?}")
    }
}

/// Parses an xs:double, accepting `INF`, `-INF`, `+INF` and `NaN` as the XSD spells them.
pub fn parse_double(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        t if t.eq_ignore_ascii_case("inf") || t.eq_ignore_ascii_case("nan") => None,
        t => t.parse().ok(),
    }
}

/// The root element `fmiModelDescription`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    /// Always "2.0".
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// Model name.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// The GUID an importer must pass to fmi2Instantiate.
    #[serde(rename = "@guid")]
    pub guid: String,
    /// One-line description.
    #[serde(
        rename = "@description",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub description: Option<String>,
    /// Author.
    #[serde(rename = "@author", skip_serializing_if = "Option::is_none", default)]
    pub author: Option<String>,
    /// Model version.
    #[serde(rename = "@version", skip_serializing_if = "Option::is_none", default)]
    pub version: Option<String>,
    /// Copyright.
    #[serde(
        rename = "@copyright",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub copyright: Option<String>,
    /// License.
    #[serde(rename = "@license", skip_serializing_if = "Option::is_none", default)]
    pub license: Option<String>,
    /// Tool that wrote the FMU.
    #[serde(
        rename = "@generationTool",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub generation_tool: Option<String>,
    /// When the FMU was generated, xs:dateTime (`2026-12-15T05:00:00Z`).
    #[serde(
        rename = "@generationDateAndTime",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub generation_date_and_time: Option<String>,
    /// "flat" or "structured".
    #[serde(
        rename = "@variableNamingConvention",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub variable_naming_convention: Option<String>,
    /// Zero for a Co-Simulation-only FMU.
    #[serde(
        rename = "@numberOfEventIndicators",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub number_of_event_indicators: Option<u32>,
    /// The Co-Simulation capabilities.
    #[serde(
        rename = "CoSimulation",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub co_simulation: Option<CoSimulation>,
    /// Units used by the variables.
    #[serde(
        rename = "UnitDefinitions",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub unit_definitions: Option<UnitDefinitions>,
    /// Logging categories honoured by fmi2SetDebugLogging.
    #[serde(
        rename = "LogCategories",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub log_categories: Option<LogCategories>,
    /// Suggested experiment.
    #[serde(
        rename = "DefaultExperiment",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub default_experiment: Option<DefaultExperiment>,
    /// All variables; their 1-based position is the ModelStructure index.
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    /// Outputs and dependencies.
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

/// `<CoSimulation>` capability flags (standard section 4.3.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct CoSimulation {
    /// Name of the binary, `binaries/<platform>/<modelIdentifier>.so`.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// False: the FMU is self-contained.
    #[serde(
        rename = "@needsExecutionTool",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub needs_execution_tool: Option<bool>,
    /// Step size may change between steps.
    #[serde(
        rename = "@canHandleVariableCommunicationStepSize",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub can_handle_variable_communication_step_size: Option<bool>,
    /// Whether input derivatives are used.
    #[serde(
        rename = "@canInterpolateInputs",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub can_interpolate_inputs: Option<bool>,
    /// Highest output derivative order provided.
    #[serde(
        rename = "@maxOutputDerivativeOrder",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub max_output_derivative_order: Option<u32>,
    /// fmi2DoStep may return fmi2Pending (the XSD spells it "Asynchronuously").
    #[serde(
        rename = "@canRunAsynchronuously",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub can_run_asynchronuously: Option<bool>,
    /// Only one instance per process.
    #[serde(
        rename = "@canBeInstantiatedOnlyOncePerProcess",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    /// The importer's allocator is not needed.
    #[serde(
        rename = "@canNotUseMemoryManagementFunctions",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub can_not_use_memory_management_functions: Option<bool>,
    /// fmi2GetFMUstate / fmi2SetFMUstate / fmi2FreeFMUstate work.
    #[serde(
        rename = "@canGetAndSetFMUstate",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub can_get_and_set_fmu_state: Option<bool>,
    /// fmi2SerializeFMUstate and friends work.
    #[serde(
        rename = "@canSerializeFMUstate",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub can_serialize_fmu_state: Option<bool>,
    /// fmi2GetDirectionalDerivative works.
    #[serde(
        rename = "@providesDirectionalDerivative",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub provides_directional_derivative: Option<bool>,
}

/// `<UnitDefinitions>`: at least one `<Unit>` when present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct UnitDefinitions {
    /// The units.
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// `<Unit name>` with its SI base-unit exponents and display units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Unit {
    /// Unit name as used in `unit=` attributes.
    #[serde(rename = "@name")]
    pub name: String,
    /// SI exponents; value_SI = factor * value + offset.
    #[serde(rename = "BaseUnit", skip_serializing_if = "Option::is_none", default)]
    pub base_unit: Option<BaseUnit>,
    /// Alternative units for display.
    #[serde(rename = "DisplayUnit", default, skip_serializing_if = "Vec::is_empty")]
    pub display_units: Vec<DisplayUnit>,
}

/// `<BaseUnit>`: exponents of the SI base units (and rad), factor and offset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct BaseUnit {
    /// kg exponent.
    #[serde(rename = "@kg", skip_serializing_if = "Option::is_none", default)]
    pub kg: Option<i32>,
    /// m exponent.
    #[serde(rename = "@m", skip_serializing_if = "Option::is_none", default)]
    pub m: Option<i32>,
    /// s exponent.
    #[serde(rename = "@s", skip_serializing_if = "Option::is_none", default)]
    pub s: Option<i32>,
    /// A exponent.
    #[serde(rename = "@A", skip_serializing_if = "Option::is_none", default)]
    pub a: Option<i32>,
    /// K exponent.
    #[serde(rename = "@K", skip_serializing_if = "Option::is_none", default)]
    pub k: Option<i32>,
    /// mol exponent.
    #[serde(rename = "@mol", skip_serializing_if = "Option::is_none", default)]
    pub mol: Option<i32>,
    /// cd exponent.
    #[serde(rename = "@cd", skip_serializing_if = "Option::is_none", default)]
    pub cd: Option<i32>,
    /// rad exponent.
    #[serde(rename = "@rad", skip_serializing_if = "Option::is_none", default)]
    pub rad: Option<i32>,
    /// Factor to SI.
    #[serde(rename = "@factor", skip_serializing_if = "Option::is_none", default)]
    pub factor: Option<F64>,
    /// Offset to SI.
    #[serde(rename = "@offset", skip_serializing_if = "Option::is_none", default)]
    pub offset: Option<F64>,
}

/// `<DisplayUnit name factor offset>`: value_display = factor * value_unit + offset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct DisplayUnit {
    /// Display unit name.
    #[serde(rename = "@name")]
    pub name: String,
    /// Factor.
    #[serde(rename = "@factor", skip_serializing_if = "Option::is_none", default)]
    pub factor: Option<F64>,
    /// Offset.
    #[serde(rename = "@offset", skip_serializing_if = "Option::is_none", default)]
    pub offset: Option<F64>,
}

/// `<LogCategories>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct LogCategories {
    /// The categories.
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// `<Category name description>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Category {
    /// Name passed to fmi2SetDebugLogging and the logger.
    #[serde(rename = "@name")]
    pub name: String,
    /// What it logs.
    #[serde(
        rename = "@description",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct DefaultExperiment {
    /// Start time, s.
    #[serde(
        rename = "@startTime",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub start_time: Option<F64>,
    /// Stop time, s.
    #[serde(rename = "@stopTime", skip_serializing_if = "Option::is_none", default)]
    pub stop_time: Option<F64>,
    /// Tolerance.
    #[serde(
        rename = "@tolerance",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub tolerance: Option<F64>,
    /// Communication step, s.
    #[serde(rename = "@stepSize", skip_serializing_if = "Option::is_none", default)]
    pub step_size: Option<F64>,
}

/// `<ModelVariables>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ModelVariables {
    /// Every variable, in index order.
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// `causality` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    /// Set before initialisation (tunable ones between steps too).
    Parameter,
    /// Computed from parameters.
    CalculatedParameter,
    /// Set by the importer.
    Input,
    /// Computed by the FMU.
    Output,
    /// Internal.
    Local,
    /// Time.
    Independent,
}

/// `variability` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialisation.
    Fixed,
    /// Changes only at event instants, e.g. between steps for parameters.
    Tunable,
    /// Changes only at discrete instants.
    Discrete,
    /// May change continuously (Real only).
    Continuous,
}

/// `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    /// Start value is the initial value.
    Exact,
    /// Start value is a guess.
    Approx,
    /// Computed during initialisation.
    Calculated,
}

/// `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScalarVariable {
    /// Unique name (structured convention).
    #[serde(rename = "@name")]
    pub name: String,
    /// Value reference used by fmi2Get*/fmi2Set*.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// Description.
    #[serde(
        rename = "@description",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub description: Option<String>,
    /// Causality (written explicitly).
    #[serde(
        rename = "@causality",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub causality: Option<Causality>,
    /// Variability (written explicitly).
    #[serde(
        rename = "@variability",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub variability: Option<Variability>,
    /// Initial, only where the standard's table allows it.
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none", default)]
    pub initial: Option<Initial>,
    /// The typed element.
    #[serde(rename = "$value")]
    pub kind: VariableKind,
}

/// The one type element of a `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum VariableKind {
    /// `<Real>`.
    Real(RealAttrs),
    /// `<Integer>`.
    Integer(IntegerAttrs),
    /// `<Boolean>`.
    Boolean(BooleanAttrs),
    /// `<String>`.
    String(StringAttrs),
}

/// Attributes of `<Real>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct RealAttrs {
    /// Physical quantity.
    #[serde(rename = "@quantity", skip_serializing_if = "Option::is_none", default)]
    pub quantity: Option<String>,
    /// Unit, defined in UnitDefinitions.
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none", default)]
    pub unit: Option<String>,
    /// Default display unit, one of the unit's display units.
    #[serde(
        rename = "@displayUnit",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub display_unit: Option<String>,
    /// Minimum.
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none", default)]
    pub min: Option<F64>,
    /// Maximum.
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none", default)]
    pub max: Option<F64>,
    /// Nominal magnitude.
    #[serde(rename = "@nominal", skip_serializing_if = "Option::is_none", default)]
    pub nominal: Option<F64>,
    /// Start value.
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none", default)]
    pub start: Option<F64>,
}

/// Attributes of `<Integer>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct IntegerAttrs {
    /// Minimum.
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none", default)]
    pub min: Option<i32>,
    /// Maximum.
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none", default)]
    pub max: Option<i32>,
    /// Start value.
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none", default)]
    pub start: Option<i32>,
}

/// Attributes of `<Boolean>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct BooleanAttrs {
    /// Start value.
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none", default)]
    pub start: Option<bool>,
}

/// Attributes of `<String>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct StringAttrs {
    /// Start value.
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none", default)]
    pub start: Option<String>,
}

/// `<ModelStructure>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ModelStructure {
    /// `<Outputs>`: exactly the outputs, or absent when there are none.
    #[serde(rename = "Outputs", skip_serializing_if = "Option::is_none", default)]
    pub outputs: Option<Unknowns>,
    /// `<InitialUnknowns>`: the calculated outputs (and calculated parameters, states).
    #[serde(
        rename = "InitialUnknowns",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub initial_unknowns: Option<Unknowns>,
}

/// A list of `<Unknown>`s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Unknowns {
    /// The unknowns (at least one).
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

/// `<Unknown index dependencies>`: 1-based position in ModelVariables and what it depends on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unknown {
    /// 1-based index of the variable.
    #[serde(rename = "@index")]
    pub index: u32,
    /// 1-based indices of the variables this one depends on directly; `Some(empty)` (written
    /// `dependencies=""`) says it depends on none, `None` (attribute absent) makes an importer
    /// assume it depends on every input.
    #[serde(
        rename = "@dependencies",
        skip_serializing_if = "Option::is_none",
        default
    )]
    pub dependencies: Option<Dependencies>,
}

/// The `dependencies` attribute: a whitespace-separated list of 1-based indices.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Dependencies(pub Vec<u32>);

impl Serialize for Dependencies {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let text: Vec<String> = self.0.iter().map(u32::to_string).collect();
        s.serialize_str(&text.join(" "))
    }
}

impl<'de> Deserialize<'de> for Dependencies {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.split_whitespace()
            .map(|w| {
                w.parse::<u32>().map_err(|_| {
                    serde::de::Error::custom(format!("dependencies: not an index: {w:?}"))
                })
            })
            .collect::<Result<Vec<u32>, D::Error>>()
            .map(Dependencies)
    }
}

/// A rule of the standard (or of the importers that enforce it) a document breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Two variables share a name.
    DuplicateName,
    /// Two variables of one type share a value reference.
    DuplicateValueReference,
    /// `variability` is not written out.
    ImplicitVariability,
    /// A Real's unit is not in `<UnitDefinitions>`.
    UndefinedUnit,
    /// A displayUnit is not defined for its unit.
    UndefinedDisplayUnit,
    /// `unit=""`.
    EmptyUnit,
    /// A displayUnit on a Real without a unit.
    DisplayUnitWithoutUnit,
    /// A non-Real variable declared continuous.
    ContinuousNonReal,
    /// `initial` on an input.
    InitialOnInput,
    /// An input without a start value.
    InputWithoutStart,
    /// A parameter whose `initial` is not exact.
    ParameterNotExact,
    /// A parameter without a start value.
    ParameterWithoutStart,
    /// A parameter that is neither fixed nor tunable.
    ParameterVariability,
    /// A start value on a calculated output.
    StartOnCalculatedOutput,
    /// `<Outputs>` does not list exactly the outputs, in order.
    OutputsList,
    /// An Output or InitialUnknown without a `dependencies` attribute.
    MissingDependencies,
    /// A dependency index that is not a variable's, or not one it may depend on.
    BadDependency,
    /// Under `structured` naming, one name is used both as a scalar and as the parent of
    /// others (`a` and `a.b`), or both as an array and as a record (`a[1]` and `a.b`).
    StructuredNameConflict,
}

/// Why a modelDescription could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum XmlError {
    /// quick-xml could not serialise.
    #[error("modelDescription write: {0}")]
    Write(String),
    /// quick-xml could not parse.
    #[error("modelDescription read: {0}")]
    Read(String),
    /// The document breaks a rule of the standard.
    #[error("modelDescription invalid: {what} ({rule:?})")]
    Invalid {
        /// The rule broken.
        rule: Rule,
        /// The variable or element concerned, and how.
        what: String,
    },
}

impl XmlError {
    /// The rule broken, for an [`XmlError::Invalid`].
    pub fn rule(&self) -> Option<Rule> {
        match self {
            XmlError::Invalid { rule, .. } => Some(*rule),
            _ => None,
        }
    }
}

fn invalid(rule: Rule, what: impl Into<String>) -> XmlError {
    XmlError::Invalid {
        rule,
        what: what.into(),
    }
}

/// One segment of a structured name: an identifier and whether it is indexed (`a[1]`).
fn segments(name: &str) -> Vec<(&str, bool)> {
    let mut out = Vec::new();
    for part in name.split('.') {
        match part.find('[') {
            Some(i) => out.push((&part[..i], true)),
            None => out.push((part, false)),
        }
    }
    out
}

/// Checks the structured names of `names` for scalar/parent and array/record conflicts.
fn check_structured_names<'a>(names: impl Iterator<Item = &'a str>) -> Result<(), XmlError> {
    use std::collections::HashMap;
    // For every path prefix (as written, indices included): is it a leaf, a parent?
    let mut leaf: HashMap<String, &str> = HashMap::new();
    let mut parent: HashMap<String, &str> = HashMap::new();
    // For every identifier path with indices stripped: used with an index, without one?
    let mut indexed: HashMap<String, (bool, bool, &str)> = HashMap::new();
    for name in names {
        let segs = segments(name);
        let parts: Vec<&str> = name.split('.').collect();
        let mut stripped = String::new();
        for (k, (id, idx)) in segs.iter().enumerate() {
            if k > 0 {
                stripped.push('.');
            }
            stripped.push_str(id);
            let e = indexed
                .entry(stripped.clone())
                .or_insert((false, false, name));
            if *idx {
                e.0 = true;
            } else {
                e.1 = true;
            }
            if e.0 && e.1 {
                return Err(invalid(
                    Rule::StructuredNameConflict,
                    format!("`{stripped}` is an array in `{}` and not in `{name}`", e.2),
                ));
            }
            let prefix = parts[..=k].join(".");
            if k + 1 < parts.len() {
                parent.entry(prefix.clone()).or_insert(name);
            } else {
                leaf.insert(prefix.clone(), name);
            }
            if let (Some(l), Some(p)) = (leaf.get(&prefix), parent.get(&prefix)) {
                return Err(invalid(
                    Rule::StructuredNameConflict,
                    format!("`{l}` is a variable and the parent of `{p}`"),
                ));
            }
        }
    }
    Ok(())
}

impl ModelDescription {
    /// A copy with every empty optional container removed (the XSD forbids empty ones).
    pub fn normalised(&self) -> Self {
        let mut md = self.clone();
        if md
            .unit_definitions
            .as_ref()
            .is_some_and(|u| u.units.is_empty())
        {
            md.unit_definitions = None;
        }
        if md
            .log_categories
            .as_ref()
            .is_some_and(|c| c.categories.is_empty())
        {
            md.log_categories = None;
        }
        if md
            .model_structure
            .outputs
            .as_ref()
            .is_some_and(|o| o.unknowns.is_empty())
        {
            md.model_structure.outputs = None;
        }
        if md
            .model_structure
            .initial_unknowns
            .as_ref()
            .is_some_and(|o| o.unknowns.is_empty())
        {
            md.model_structure.initial_unknowns = None;
        }
        md
    }

    /// Checks the rules the schema cannot express and importers enforce: units defined,
    /// displayUnit only with a unit, `initial` never on inputs, start values on inputs and
    /// parameters, none on calculated outputs, Outputs = exactly the outputs, a
    /// `dependencies` attribute on every Output and InitialUnknown (naming only inputs, and
    /// for InitialUnknowns also exact parameters), and, under `structured` naming, no name
    /// that is both a scalar and a parent or both an array and a record.
    pub fn check(&self) -> Result<(), XmlError> {
        let units: Vec<&Unit> = self
            .unit_definitions
            .as_ref()
            .map(|u| u.units.iter().collect())
            .unwrap_or_default();
        let mut names = std::collections::HashSet::new();
        let mut vrs = std::collections::HashSet::new();
        for v in &self.model_variables.variables {
            let bad =
                |rule: Rule, why: &str| invalid(rule, format!("variable `{}`: {why}", v.name));
            if !names.insert(v.name.as_str()) {
                return Err(bad(Rule::DuplicateName, "duplicate name"));
            }
            let type_tag = std::mem::discriminant(&v.kind);
            if !vrs.insert((v.value_reference, format!("{type_tag:?}"))) {
                return Err(bad(
                    Rule::DuplicateValueReference,
                    "duplicate value reference",
                ));
            }
            if v.variability.is_none() {
                return Err(bad(Rule::ImplicitVariability, "variability not explicit"));
            }
            let has_start = match &v.kind {
                VariableKind::Real(r) => {
                    if let Some(u) = &r.unit {
                        if u.is_empty() {
                            return Err(bad(Rule::EmptyUnit, "empty unit"));
                        }
                        let Some(unit) = units.iter().find(|d| &d.name == u) else {
                            return Err(bad(Rule::UndefinedUnit, "unit not in UnitDefinitions"));
                        };
                        if let Some(du) = &r.display_unit {
                            if !unit.display_units.iter().any(|d| &d.name == du) {
                                return Err(bad(
                                    Rule::UndefinedDisplayUnit,
                                    "displayUnit not defined for its unit",
                                ));
                            }
                        }
                    } else if r.display_unit.is_some() {
                        return Err(bad(
                            Rule::DisplayUnitWithoutUnit,
                            "displayUnit without unit",
                        ));
                    }
                    r.start.is_some()
                }
                VariableKind::Integer(i) => i.start.is_some(),
                VariableKind::Boolean(b) => b.start.is_some(),
                VariableKind::String(s) => s.start.is_some(),
            };
            if !matches!(v.kind, VariableKind::Real(_))
                && v.variability == Some(Variability::Continuous)
            {
                return Err(bad(
                    Rule::ContinuousNonReal,
                    "only Real variables may be continuous",
                ));
            }
            match v.causality {
                Some(Causality::Input) => {
                    if v.initial.is_some() {
                        return Err(bad(Rule::InitialOnInput, "initial on an input"));
                    }
                    if !has_start {
                        return Err(bad(Rule::InputWithoutStart, "input without start"));
                    }
                }
                Some(Causality::Parameter) => {
                    if !matches!(v.initial, None | Some(Initial::Exact)) {
                        return Err(bad(
                            Rule::ParameterNotExact,
                            "parameter initial must be exact",
                        ));
                    }
                    if !has_start {
                        return Err(bad(Rule::ParameterWithoutStart, "parameter without start"));
                    }
                    if !matches!(
                        v.variability,
                        Some(Variability::Fixed | Variability::Tunable)
                    ) {
                        return Err(bad(
                            Rule::ParameterVariability,
                            "parameter must be fixed or tunable",
                        ));
                    }
                }
                Some(Causality::Output)
                    if matches!(v.initial, None | Some(Initial::Calculated)) && has_start =>
                {
                    return Err(bad(
                        Rule::StartOnCalculatedOutput,
                        "start on a calculated output",
                    ));
                }
                _ => {}
            }
        }
        let vars = &self.model_variables.variables;
        let outputs: Vec<u32> = vars
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Some(Causality::Output))
            .map(|(i, _)| i as u32 + 1)
            .collect();
        let listed: Vec<u32> = self
            .model_structure
            .outputs
            .as_ref()
            .map(|o| o.unknowns.iter().map(|u| u.index).collect())
            .unwrap_or_default();
        if outputs != listed {
            return Err(invalid(
                Rule::OutputsList,
                "ModelStructure/Outputs must list exactly the outputs' 1-based indices in order",
            ));
        }
        let var = |i: u32| i.checked_sub(1).and_then(|k| vars.get(k as usize));
        let is_input = |i: u32| var(i).is_some_and(|v| v.causality == Some(Causality::Input));
        let is_exact_parameter = |i: u32| {
            var(i).is_some_and(|v| {
                v.causality == Some(Causality::Parameter)
                    && matches!(v.initial, None | Some(Initial::Exact))
            })
        };
        for (list, element, may_depend_on_parameters) in [
            (&self.model_structure.outputs, "Outputs", false),
            (
                &self.model_structure.initial_unknowns,
                "InitialUnknowns",
                true,
            ),
        ] {
            for u in list.iter().flat_map(|l| &l.unknowns) {
                let Some(deps) = &u.dependencies else {
                    return Err(invalid(
                        Rule::MissingDependencies,
                        format!(
                            "{element}: unknown {} has no dependencies attribute",
                            u.index
                        ),
                    ));
                };
                if let Some(d) = deps.0.iter().find(|&&d| {
                    !(is_input(d) || (may_depend_on_parameters && is_exact_parameter(d)))
                }) {
                    return Err(invalid(
                        Rule::BadDependency,
                        format!("{element}: unknown {} depends on index {d}", u.index),
                    ));
                }
            }
        }
        if self.variable_naming_convention.as_deref() == Some("structured") {
            check_structured_names(vars.iter().map(|v| v.name.as_str()))?;
        }
        Ok(())
    }

    /// Writes the document (UTF-8, with an XML declaration), after [`Self::normalised`].
    pub fn to_xml(&self) -> Result<String, XmlError> {
        let md = self.normalised();
        let mut body = String::new();
        let mut ser = quick_xml::se::Serializer::new(&mut body);
        ser.indent(' ', 2);
        md.serialize(ser)
            .map_err(|e| XmlError::Write(e.to_string()))?;
        Ok(format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"
        ))
    }

    /// Reads a document written by any tool.
    pub fn from_xml(text: &str) -> Result<Self, XmlError> {
        quick_xml::de::from_str(text).map_err(|e| XmlError::Read(e.to_string()))
    }
}
