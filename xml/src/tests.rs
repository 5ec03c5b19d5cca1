//! Round-trip and rule tests of the typed modelDescription.

use super::*;

fn sample() -> ModelDescription {
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: "M".into(),
        guid: "{g}".into(),
        description: Some("d".into()),
        author: None,
        version: None,
        copyright: None,
        license: None,
        generation_tool: Some("auvnav".into()),
        generation_date_and_time: Some("2026-12-15T05:00:00Z".into()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(0),
        co_simulation: Some(CoSimulation {
            model_identifier: "M".into(),
            can_handle_variable_communication_step_size: Some(true),
            ..Default::default()
        }),
        unit_definitions: Some(UnitDefinitions {
            units: vec![Unit {
                name: "rad".into(),
                base_unit: Some(BaseUnit {
                    rad: Some(1),
                    ..Default::default()
                }),
                display_units: vec![DisplayUnit {
                    name: "deg".into(),
                    factor: Some(F64(180.0 / std::f64::consts::PI)),
                    offset: None,
                }],
            }],
        }),
        log_categories: Some(LogCategories { categories: vec![] }),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(F64(0.0)),
            stop_time: Some(F64(300.0)),
            tolerance: None,
            step_size: Some(F64(0.02)),
        }),
        model_variables: ModelVariables {
            variables: vec![
                ScalarVariable {
                    name: "a".into(),
                    value_reference: 0,
                    description: None,
                    causality: Some(Causality::Parameter),
                    variability: Some(Variability::Tunable),
                    initial: None,
                    kind: VariableKind::Real(RealAttrs {
                        unit: Some("rad".into()),
                        display_unit: Some("deg".into()),
                        max: Some(F64(f64::INFINITY)),
                        min: Some(F64(f64::NEG_INFINITY)),
                        start: Some(F64(0.1)),
                        ..Default::default()
                    }),
                },
                ScalarVariable {
                    name: "b".into(),
                    value_reference: 1,
                    description: Some("x < y & \"z\"".into()),
                    causality: Some(Causality::Output),
                    variability: Some(Variability::Discrete),
                    initial: None,
                    kind: VariableKind::Integer(IntegerAttrs::default()),
                },
                ScalarVariable {
                    name: "c".into(),
                    value_reference: 2,
                    description: None,
                    causality: Some(Causality::Parameter),
                    variability: Some(Variability::Fixed),
                    initial: None,
                    kind: VariableKind::String(StringAttrs {
                        start: Some("paper".into()),
                    }),
                },
                ScalarVariable {
                    name: "d".into(),
                    value_reference: 3,
                    description: None,
                    causality: Some(Causality::Input),
                    variability: Some(Variability::Discrete),
                    initial: None,
                    kind: VariableKind::Boolean(BooleanAttrs { start: Some(false) }),
                },
            ],
        },
        model_structure: ModelStructure {
            outputs: Some(Unknowns {
                unknowns: vec![Unknown {
                    index: 2,
                    dependencies: Some(Dependencies(vec![4])),
                }],
            }),
            initial_unknowns: Some(Unknowns { unknowns: vec![] }),
        },
    }
}

#[test]
fn round_trip_is_identity_after_normalising() {
    let md = sample();
    let xml = md.to_xml().unwrap();
    let back = ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(back, md.normalised());
    assert!(xml.contains("max=\"INF\""), "{xml}");
    assert!(xml.contains("min=\"-INF\""), "{xml}");
    assert!(
        !xml.contains("<LogCategories"),
        "empty container written: {xml}"
    );
    assert!(
        !xml.contains("<InitialUnknowns"),
        "empty container written: {xml}"
    );
    md.check().unwrap();
}

#[test]
fn schema_order_of_children() {
    let xml = sample().to_xml().unwrap();
    let pos = |s: &str| {
        xml.find(s)
            .unwrap_or_else(|| panic!("{s} missing in {xml}"))
    };
    assert!(pos("<CoSimulation") < pos("<UnitDefinitions"));
    assert!(pos("<UnitDefinitions") < pos("<DefaultExperiment"));
    assert!(pos("<DefaultExperiment") < pos("<ModelVariables"));
    assert!(pos("<ModelVariables") < pos("<ModelStructure"));
    assert!(pos("<BaseUnit") < pos("<DisplayUnit"));
}

#[test]
fn doubles_round_trip_bit_exactly() {
    for v in [
        0.1,
        1.0 / 3.0,
        1e300,
        -5e-324,
        180.0 / std::f64::consts::PI,
        0.0,
        -0.0,
    ] {
        let s = format_double(v);
        assert_eq!(parse_double(&s).unwrap().to_bits(), v.to_bits(), "{s}");
    }
    assert_eq!(format_double(f64::INFINITY), "INF");
    assert_eq!(parse_double("-INF"), Some(f64::NEG_INFINITY));
    assert_eq!(parse_double("inf"), None);
}

#[test]
fn check_rejects_rule_breaks() {
    let rule = |md: &ModelDescription| md.check().err().and_then(|e| e.rule());
    let mut md = sample();
    md.model_variables.variables[3].initial = Some(Initial::Exact);
    assert_eq!(rule(&md), Some(Rule::InitialOnInput));

    let mut md = sample();
    md.model_variables.variables[1].kind = VariableKind::Integer(IntegerAttrs {
        start: Some(1),
        ..Default::default()
    });
    assert_eq!(rule(&md), Some(Rule::StartOnCalculatedOutput));

    let mut md = sample();
    md.model_structure.outputs = None;
    assert_eq!(rule(&md), Some(Rule::OutputsList));

    let mut md = sample();
    if let VariableKind::Real(r) = &mut md.model_variables.variables[0].kind {
        r.unit = None;
    }
    assert_eq!(rule(&md), Some(Rule::DisplayUnitWithoutUnit));

    let mut md = sample();
    md.model_variables.variables[2].variability = None;
    assert_eq!(rule(&md), Some(Rule::ImplicitVariability));

    let mut md = sample();
    md.model_structure.outputs.as_mut().unwrap().unknowns[0].dependencies = None;
    assert_eq!(rule(&md), Some(Rule::MissingDependencies));

    let mut md = sample();
    // an output depending on another output (index 2 is `b` itself)
    md.model_structure.outputs.as_mut().unwrap().unknowns[0].dependencies =
        Some(Dependencies(vec![2]));
    assert_eq!(rule(&md), Some(Rule::BadDependency));

    let mut md = sample();
    md.model_structure.outputs.as_mut().unwrap().unknowns[0].dependencies =
        Some(Dependencies(vec![99]));
    assert_eq!(rule(&md), Some(Rule::BadDependency));
}

#[test]
fn dependencies_round_trip_and_empty_is_written() {
    let mut md = sample();
    md.model_structure.outputs.as_mut().unwrap().unknowns[0].dependencies =
        Some(Dependencies(vec![]));
    let xml = md.to_xml().unwrap();
    assert!(xml.contains("dependencies=\"\""), "{xml}");
    let back = ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(back, md.normalised());
    let md = sample();
    let xml = md.to_xml().unwrap();
    assert!(xml.contains("dependencies=\"4\""), "{xml}");
}

#[test]
fn structured_names_may_not_conflict() {
    let named = |names: &[&str]| {
        let mut md = sample();
        md.variable_naming_convention = Some("structured".into());
        for (v, n) in md.model_variables.variables.iter_mut().zip(names) {
            v.name = n.to_string();
        }
        md.check().err().and_then(|e| e.rule())
    };
    assert_eq!(named(&["a.x", "a.y", "s.name", "s.set"]), None);
    assert_eq!(named(&["t.code[1]", "t.t", "b[1].x", "b[2].x"]), None);
    assert_eq!(
        named(&["scenario", "scenario.set", "c", "d"]),
        Some(Rule::StructuredNameConflict),
        "a scalar that is also a parent"
    );
    assert_eq!(
        named(&["scenario.set", "scenario", "c", "d"]),
        Some(Rule::StructuredNameConflict),
        "a parent that is also a scalar, in either order"
    );
    assert_eq!(
        named(&["thruster[1]", "thruster.t", "c", "d"]),
        Some(Rule::StructuredNameConflict),
        "an array that is also a record"
    );
}
