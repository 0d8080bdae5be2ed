//! The rendered XML against what FMI 2.0 requires, read back with quick-xml's reader.

use model_description::*;
use quick_xml::Reader;
use quick_xml::events::Event;

variables! {
    enum DemoVar {
        U => Variable::input_real("u", 0.0, "N", "Thrust force"),
        Mass => Variable::parameter_real("M0", 1.0, "kg", "Initial mass").bounds(Some(0.0), None),
        X => Variable::output_real("x", "m", "Position"),
        A => Variable::output_real("a", "m/s2", "Acceleration").depends(&["u"]),
        Case => Variable::parameter_enumeration("case", "Case", 2, "Control case"),
        Steps => Variable::parameter_integer("steps", 10, "Step bound").bounds(Some(1.0), Some(1e6)),
    }
}

fn demo() -> ModelDescription {
    ModelDescription {
        model_name: "Demo",
        model_identifier: "Demo",
        description: "demo <&> model",
        author: "t",
        version: "1",
        generation_tool: "test",
        capabilities: CoSimulationCapabilities {
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: false,
            can_serialize_fmu_state: false,
        },
        model_exchange: None,
        enumerations: vec![EnumerationType {
            name: "Case",
            description: "cases",
            items: &[("I", "one"), ("II", "two")],
        }],
        log_categories: vec![LogCategory {
            name: "logAll",
            description: "all",
        }],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 30.0,
            tolerance: None,
            step_size: 1e-3,
        },
        variables: DemoVar::table(),
    }
}

/// (element name, attributes) of every start/empty element, in document order.
fn elements(xml: &str) -> Vec<(String, Vec<(String, String)>)> {
    let mut r = Reader::from_str(xml);
    let mut out = Vec::new();
    loop {
        match r.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            a.key.as_ref().to_string(),
                            a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                                .unwrap()
                                .into_owned(),
                        )
                    })
                    .collect();
                out.push((e.name().as_ref().to_string(), attrs));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

fn attr<'a>(el: &'a (String, Vec<(String, String)>), key: &str) -> Option<&'a str> {
    el.1.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

#[test]
fn value_references_follow_declaration_order() {
    assert_eq!(DemoVar::U.vr(), 0);
    assert_eq!(DemoVar::A.vr(), 3);
    assert_eq!(DemoVar::COUNT, 6);
    assert_eq!(DemoVar::start_values(), [0.0, 1.0, 0.0, 0.0, 2.0, 10.0]);
}

#[test]
fn xml_has_the_guid_structure_and_escaped_text() {
    let md = demo();
    let xml = md.to_xml().unwrap();
    let els = elements(&xml);
    let root = &els[0];
    assert_eq!(root.0, "fmiModelDescription");
    assert_eq!(attr(root, "guid"), Some(md.guid().unwrap().as_str()));
    assert_eq!(attr(root, "description"), Some("demo <&> model"));
    let svs: Vec<_> = els.iter().filter(|e| e.0 == "ScalarVariable").collect();
    assert_eq!(svs.len(), 6);
    let int = els.iter().find(|e| e.0 == "Integer").unwrap();
    assert_eq!(
        (attr(int, "min"), attr(int, "max"), attr(int, "start")),
        (Some("1"), Some("1000000"), Some("10"))
    );
    assert_eq!(attr(svs[3], "name"), Some("a"));
    assert_eq!(attr(svs[3], "valueReference"), Some("3"));
    assert_eq!(attr(svs[3], "initial"), Some("calculated"));
    // Outputs x (index 3) with no dependencies, a (index 4) on u (index 1).
    let unknowns: Vec<_> = els.iter().filter(|e| e.0 == "Unknown").collect();
    assert_eq!(attr(unknowns[0], "index"), Some("3"));
    assert_eq!(attr(unknowns[0], "dependencies"), Some(""));
    assert_eq!(attr(unknowns[1], "index"), Some("4"));
    assert_eq!(attr(unknowns[1], "dependencies"), Some("1"));
    // InitialUnknowns list both calculated outputs.
    assert_eq!(unknowns.len(), 4);
    let units: Vec<_> = els
        .iter()
        .filter(|e| e.0 == "Unit")
        .map(|e| attr(e, "name").unwrap())
        .collect();
    assert_eq!(units, ["N", "kg", "m", "m/s2"]);
    let n = els
        .iter()
        .position(|e| e.0 == "Unit" && attr(e, "name") == Some("N"))
        .unwrap();
    assert_eq!(attr(&els[n + 1], "kg"), Some("1"));
    assert_eq!(attr(&els[n + 1], "s"), Some("-2"));
    let item = els
        .iter()
        .find(|e| e.0 == "Item" && attr(e, "name") == Some("II"))
        .unwrap();
    assert_eq!(attr(item, "value"), Some("2"));
}

#[test]
fn reals_round_trip_exactly() {
    let mut md = demo();
    md.variables[1].start = Some(316.22776601683796);
    let xml = md.to_xml().unwrap();
    let els = elements(&xml);
    let real = els.iter().filter(|e| e.0 == "Real").nth(1).unwrap();
    assert_eq!(
        attr(real, "start").unwrap().parse::<f64>().unwrap(),
        316.22776601683796
    );
}

#[test]
fn any_change_changes_the_guid() {
    let base = demo().guid().unwrap();
    let mut md = demo();
    md.variables[1].start = Some(1.5);
    assert_ne!(md.guid().unwrap(), base);
    let mut md = demo();
    md.variables[3].depends_on = &[];
    assert_ne!(md.guid().unwrap(), base);
    assert_eq!(demo().guid().unwrap(), base, "the GUID is deterministic");
}

#[test]
fn inconsistent_descriptions_are_refused() {
    let mut md = demo();
    md.variables[3].depends_on = &["x"];
    assert!(md.to_xml().unwrap_err().0.contains("not an input"));
    let mut md = demo();
    md.variables[0].kind = Kind::Real {
        unit: Some("furlong"),
    };
    assert!(md.to_xml().unwrap_err().0.contains("furlong"));
    let mut md = demo();
    md.variables[4].start = Some(3.0);
    assert!(md.to_xml().unwrap_err().0.contains("not an item"));
    let mut md = demo();
    md.variables[1].start = Some(-1.0);
    assert!(md.to_xml().unwrap_err().0.contains("outside"));
    let mut md = demo();
    md.variables.push(Variable::output_real("x", "m", "again"));
    assert!(md.to_xml().unwrap_err().0.contains("duplicate"));
}

#[test]
fn model_structure_lists_dependencies_in_index_order_with_kinds() {
    let mut md = demo();
    // a = (u - F(M0)) / M0: u with a fixed factor; initially also M0.
    md.variables[3] = md.variables[3]
        .kinds(&[DependencyKind::Fixed])
        .initial_depends(&["M0", "steps"]);
    md.variables[2] = md.variables[2].initial_depends(&["M0"]);
    let xml = md.to_xml().unwrap();
    let structure = &xml[xml.find("<ModelStructure>").unwrap()..];
    assert!(
        structure.contains(r#"<Unknown index="4" dependencies="1" dependenciesKind="fixed"/>"#),
        "{structure}"
    );
    assert!(structure.contains(r#"<Unknown index="3" dependencies=""/>"#));
    // InitialUnknowns: the inputs it feeds through and its parameters, ordered; no kinds.
    let initial = &structure[structure.find("<InitialUnknowns>").unwrap()..];
    assert!(
        initial.contains(r#"<Unknown index="3" dependencies="2"/>"#),
        "{initial}"
    );
    assert!(
        initial.contains(r#"<Unknown index="4" dependencies="1 2 6"/>"#),
        "{initial}"
    );

    let mut bad = demo();
    bad.variables[3] = bad.variables[3].kinds(&[DependencyKind::Constant, DependencyKind::Fixed]);
    assert!(
        bad.to_xml()
            .unwrap_err()
            .0
            .contains("2 dependency kinds for 1")
    );
    let mut bad = demo();
    bad.variables[3] = bad.variables[3].initial_depends(&["u"]);
    assert!(
        bad.to_xml()
            .unwrap_err()
            .0
            .contains("'u' is not a parameter")
    );
}

#[test]
fn calculated_parameters_and_nominals_are_written() {
    let mut md = demo();
    md.variables[0] = md.variables[0].nominal(2.5);
    md.variables
        .push(Variable::calculated_boolean("ok", "A verdict"));
    md.variables
        .push(Variable::calculated_real("margin", "m", "A margin"));
    let xml = md.to_xml().unwrap();
    let els = elements(&xml);
    let svs: Vec<_> = els.iter().filter(|e| e.0 == "ScalarVariable").collect();
    assert_eq!(attr(svs[6], "causality"), Some("calculatedParameter"));
    assert_eq!(attr(svs[6], "variability"), Some("fixed"));
    assert_eq!(attr(svs[6], "initial"), Some("calculated"));
    let boolean = els.iter().find(|e| e.0 == "Boolean").unwrap();
    assert_eq!(attr(boolean, "start"), None);
    let u = els.iter().find(|e| e.0 == "Real").unwrap();
    assert_eq!(attr(u, "nominal"), Some("2.5"));
    // InitialUnknowns: the calculated outputs (indices 3, 4), then the calculated parameters.
    let unknowns: Vec<_> = els.iter().filter(|e| e.0 == "Unknown").collect();
    let initial: Vec<_> = unknowns[2..]
        .iter()
        .map(|e| attr(e, "index").unwrap())
        .collect();
    assert_eq!(initial, ["3", "4", "7", "8"]);
    let mut bad = demo();
    bad.variables[1] = bad.variables[1].nominal(0.0);
    assert!(bad.to_xml().unwrap_err().0.contains("nominal 0"));
    let mut bad = demo();
    bad.variables[4] = bad.variables[4].nominal(1.0);
    assert!(bad.to_xml().unwrap_err().0.contains("only a Real"));
}

variables! {
    enum MeVar {
        U => Variable::input_real("u", 0.0, "N", "Thrust force"),
        X => Variable::output_real("x", "m", "Position").state_depends(&["x"]),
        V => Variable::output_real("v", "m/s", "Velocity").state_depends(&["v"]),
        DerX => Variable::derivative("der(x)", "x", "m/s", "dx/dt").state_depends(&["v"]),
        DerV => Variable::derivative("der(v)", "v", "m/s2", "dv/dt").depends(&["u"]).state_depends(&["v"]),
    }
}

fn me_demo() -> ModelDescription {
    ModelDescription {
        model_exchange: Some(ModelExchangeCapabilities {
            provides_directional_derivative: true,
            completed_integrator_step_not_needed: true,
        }),
        variables: MeVar::table(),
        enumerations: vec![],
        ..demo()
    }
}

#[test]
fn model_exchange_has_its_element_derivatives_and_state_dependencies() {
    let xml = me_demo().to_xml().unwrap();
    let els = elements(&xml);
    let names: Vec<&str> = els.iter().map(|e| e.0.as_str()).collect();
    let me = names.iter().position(|&n| n == "ModelExchange").unwrap();
    let cs = names.iter().position(|&n| n == "CoSimulation").unwrap();
    assert!(me < cs, "ModelExchange comes first in the schema");
    assert_eq!(attr(&els[me], "modelIdentifier"), Some("Demo"));
    assert_eq!(
        attr(&els[me], "providesDirectionalDerivative"),
        Some("true")
    );
    assert_eq!(
        attr(&els[cs], "providesDirectionalDerivative"),
        Some("false")
    );
    // der(x) (index 4) is the derivative of x (index 2), der(v) of v (index 3).
    let reals: Vec<_> = els.iter().filter(|e| e.0 == "Real").collect();
    assert_eq!(attr(reals[3], "derivative"), Some("2"));
    assert_eq!(attr(reals[4], "derivative"), Some("3"));
    assert_eq!(attr(reals[1], "derivative"), None);
    // Outputs x <- x, v <- v; Derivatives der(x) <- v, der(v) <- u, v; both derivatives in the
    // initial unknowns, after the outputs.
    let section = |name: &str| {
        let start = names.iter().position(|&n| n == name).unwrap();
        els[start + 1..]
            .iter()
            .take_while(|e| e.0 == "Unknown")
            .map(|e| {
                (
                    attr(e, "index").unwrap(),
                    attr(e, "dependencies").unwrap_or("-"),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(section("Outputs"), [("2", "2"), ("3", "3")]);
    assert_eq!(section("Derivatives"), [("4", "3"), ("5", "1 3")]);
    assert_eq!(
        section("InitialUnknowns"),
        [("2", ""), ("3", ""), ("4", ""), ("5", "1")]
    );
}

#[test]
fn model_exchange_declarations_are_checked() {
    let mut md = me_demo();
    md.model_exchange = None;
    let e = md.to_xml().unwrap_err().0;
    assert!(e.contains("without model exchange"), "{e}");
    let mut md = me_demo();
    md.variables[1].state_depends_on = &[];
    md.variables[3].derivative_of = Some("nope");
    let e = md.to_xml().unwrap_err().0;
    assert!(e.contains("derivative of 'nope'"), "{e}");
    let mut md = me_demo();
    md.variables[1].state_depends_on = &["u"];
    let e = md.to_xml().unwrap_err().0;
    assert!(
        e.contains("state dependency 'u' is not a continuous-time state"),
        "{e}"
    );
    // Without model exchange the state dependencies are not written (co-simulation's knowns
    // are the inputs).
    let mut md = me_demo();
    md.model_exchange = None;
    md.variables.truncate(3);
    md.variables[1].state_depends_on = &[];
    md.variables[2].state_depends_on = &[];
    let els = elements(&md.to_xml().unwrap());
    assert!(
        els.iter()
            .all(|e| e.0 != "ModelExchange" && e.0 != "Derivatives")
    );
}
