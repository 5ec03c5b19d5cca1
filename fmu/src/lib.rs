#![doc = include_str!("../README.md")]
//!
//! Crate layout: one shared library exports the 34 FMI 2.0 functions ([`exports`]);
//! fmi2Instantiate picks the model by GUID. Each model has one variable [`table`], the single
//! source of its value references and of its `modelDescription.xml` ([`model_description`]).
#![warn(missing_docs)]
// Unsafe code is confined to the C boundary: the exported FMI functions ([`exports`]) and the
// instances and FMU states they hand across it as raw pointers ([`instance`]). Every other
// module is compiled with unsafe code denied, so a new one starts safe.
#![deny(unsafe_code)]

// Every exported function catches panics so none unwinds into the importer; a build that
// aborts on panic would turn each of them into a crash of the importing process.
#[cfg(panic = "abort")]
compile_error!("auvnav-fmu must be built with panic = \"unwind\": the FMI functions catch panics");

pub mod channels;
pub mod common;
pub mod error;
#[allow(unsafe_code)] // the exported `extern "C"` functions (`#[no_mangle]`) and their pointers
pub mod exports;
pub mod ffi;
pub mod filter;
#[allow(unsafe_code)] // FMU state boxes and C strings behind the importer's raw pointers
pub mod instance;
pub mod mission;
pub mod table;

use auvnav_xml as x;
use instance::{Model, CATEGORIES};

/// The modelDescription of model `M`, built from its table.
pub fn model_description<M: Model>() -> x::ModelDescription {
    let table = M::table();
    let (model_variables, model_structure) = table.xml_variables();
    let (start, stop, step) = M::DEFAULT_EXPERIMENT;
    x::ModelDescription {
        fmi_version: "2.0".into(),
        model_name: M::NAME.into(),
        guid: M::GUID.into(),
        description: Some(M::DESCRIPTION.into()),
        author: Some("auvnav".into()),
        version: Some(env!("CARGO_PKG_VERSION").into()),
        copyright: None,
        license: Some(env!("CARGO_PKG_LICENSE").into()),
        generation_tool: Some(format!("auvnav-fmu {}", env!("CARGO_PKG_VERSION"))),
        generation_date_and_time: Some(generation_date_and_time()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(0),
        co_simulation: Some(x::CoSimulation {
            model_identifier: M::NAME.into(),
            needs_execution_tool: Some(false),
            can_handle_variable_communication_step_size: Some(true),
            can_interpolate_inputs: Some(false),
            max_output_derivative_order: Some(0),
            can_run_asynchronuously: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivative: Some(false),
        }),
        unit_definitions: Some(table.xml_units()),
        log_categories: Some(x::LogCategories {
            categories: CATEGORIES
                .iter()
                .map(|(n, d)| x::Category {
                    name: n.to_string(),
                    description: Some(d.to_string()),
                })
                .collect(),
        }),
        default_experiment: Some(x::DefaultExperiment {
            start_time: Some(x::F64(start)),
            stop_time: Some(x::F64(stop)),
            tolerance: None,
            step_size: Some(x::F64(step)),
        }),
        model_variables,
        model_structure,
    }
}

/// `generationDateAndTime`: `SOURCE_DATE_EPOCH` (seconds since 1970, for reproducible
/// packages) when set, else now; UTC, xs:dateTime.
pub fn generation_date_and_time() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs() as i64)
        });
    xs_date_time(secs)
}

/// Seconds since 1970-01-01T00:00:00Z as xs:dateTime (proleptic Gregorian, UTC).
pub fn xs_date_time(secs: i64) -> String {
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since the epoch (H. Hinnant's days_from_civil, inverted).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// Both FMUs: (modelIdentifier, modelDescription).
pub fn all_model_descriptions() -> Vec<(&'static str, x::ModelDescription)> {
    vec![
        (
            mission::Mission::NAME,
            model_description::<mission::Mission>(),
        ),
        (filter::Filter::NAME, model_description::<filter::Filter>()),
    ]
}

/// `documentation/index.html`: the variables with their units and the model's choices.
pub fn documentation_html(md: &x::ModelDescription, notes: &str) -> String {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let mut rows = String::new();
    for v in &md.model_variables.variables {
        let (ty, unit, start) = match &v.kind {
            x::VariableKind::Real(r) => (
                "Real",
                r.unit.clone().unwrap_or_default(),
                r.start.map(|s| x::format_double(s.0)).unwrap_or_default(),
            ),
            x::VariableKind::Integer(i) => (
                "Integer",
                String::new(),
                i.start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            x::VariableKind::Boolean(b) => (
                "Boolean",
                String::new(),
                b.start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            x::VariableKind::String(s) => {
                ("String", String::new(), s.start.clone().unwrap_or_default())
            }
        };
        rows.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{ty}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&v.name),
            v.value_reference,
            v.causality.unwrap_or(x::Causality::Local),
            v.variability.unwrap_or(x::Variability::Continuous),
            esc(&unit),
            esc(&start),
            esc(v.description.as_deref().unwrap_or("")),
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title></head><body>\n\
         <h1>{name}</h1>\n<p>{desc}</p>\n{notes}\n<h2>Variables</h2>\n\
         <table border=\"1\"><tr><th>name</th><th>vr</th><th>type</th><th>causality</th>\
         <th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n{rows}</table>\n</body></html>\n",
        name = esc(&md.model_name),
        desc = esc(md.description.as_deref().unwrap_or("")),
    )
}

#[cfg(test)]
#[allow(unsafe_code)] // calls the exported functions as an importer would
mod tests;
