//! Rendering the same [`ModelDescription`] as an FMI 3.0 `modelDescription.xml`: co-simulation,
//! and model exchange in the same file where the description declares it.
//!
//! What differs from FMI 2.0 is the form, not the content: typed variable elements (`Float64`,
//! `Int32`, `Boolean`, `Enumeration`), `EnumerationType`, `<ModelStructure>` by value reference
//! (`<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>`), `derivative=` by value
//! reference, an `instantiationToken` instead of a GUID, the FMI 3 capability flags, and the
//! independent variable `time`, which FMI 3.0 requires and the FMI 2.0 description leaves out.
//! It gets the value reference after the last declared variable ([`time_value_reference`]).

use crate::xml::{causality, dependency_kind, flag, initial, real, variability, write_units};
use crate::{DependencyKind, DescriptionError, Kind, ModelDescription, Variable};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};
use std::io;

/// The value reference of the independent variable `time` in the FMI 3.0 description: the one
/// after the declared variables, so every declared value reference stays what it is in FMI 2.0.
pub fn time_value_reference(md: &ModelDescription) -> u32 {
    md.variables.len() as u32
}

/// The FMI 3.0 type element of a variable of this kind (an Enumeration is got and set with
/// fmi3GetInt64 / fmi3SetInt64).
pub fn type_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Real { .. } => "Float64",
        Kind::Integer => "Int32",
        Kind::Boolean => "Boolean",
        Kind::Enumeration { .. } => "Enumeration",
    }
}

impl ModelDescription {
    /// The FMI 3.0 instantiation token: the content hash of the FMI 3.0 description rendered
    /// without it, so that any change to what the FMI 3.0 archive declares changes it.
    pub fn instantiation_token(&self) -> Result<String, DescriptionError> {
        Ok(crate::content_guid(render(self, None)?.as_bytes()))
    }

    /// The complete FMI 3.0 `modelDescription.xml`, instantiation token included.
    pub fn to_fmi3_xml(&self) -> Result<String, DescriptionError> {
        let token = self.instantiation_token()?;
        render(self, Some(&token))
    }
}

fn render(md: &ModelDescription, token: Option<&str>) -> Result<String, DescriptionError> {
    md.check()?;
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_all(md, token, &mut w).map_err(|e| DescriptionError(format!("XML writer: {e}")))?;
    let mut xml = String::from_utf8(w.into_inner()).map_err(|e| DescriptionError(e.to_string()))?;
    xml.push('\n');
    Ok(xml)
}

fn write_all(
    md: &ModelDescription,
    token: Option<&str>,
    w: &mut Writer<Vec<u8>>,
) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    w.create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", "3.0"))
        .with_attribute(("modelName", md.model_name))
        .with_attribute(("instantiationToken", token.unwrap_or("")))
        .with_attribute(("description", md.description))
        .with_attribute(("author", md.author))
        .with_attribute(("version", md.version))
        .with_attribute(("generationTool", md.generation_tool))
        .with_attribute(("variableNamingConvention", "flat"))
        .write_inner_content(|w| {
            write_model_exchange(md, w)?;
            write_co_simulation(md, w)?;
            write_units(md, w)?;
            write_types(md, w)?;
            write_header_tail(md, w)?;
            write_variables(md, w)?;
            write_structure(md, w)
        })?;
    Ok(())
}

/// `<ModelExchange>`, if the description declares model exchange: FMU state as in
/// co-simulation (one instance layer serves both), directional derivatives where the model has
/// its Jacobian, time events only (no event indicators), no discrete states to evaluate.
fn write_model_exchange(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let (Some(me), caps) = (&md.model_exchange, &md.capabilities) else {
        return Ok(());
    };
    w.create_element("ModelExchange")
        .with_attribute(("modelIdentifier", md.model_identifier))
        .with_attribute(("needsExecutionTool", "false"))
        .with_attribute(("canBeInstantiatedOnlyOncePerProcess", "false"))
        .with_attribute(("canGetAndSetFMUState", flag(caps.can_get_and_set_fmu_state)))
        .with_attribute(("canSerializeFMUState", flag(caps.can_serialize_fmu_state)))
        .with_attribute((
            "providesDirectionalDerivatives",
            flag(me.provides_directional_derivative),
        ))
        .with_attribute(("providesAdjointDerivatives", "false"))
        .with_attribute(("providesPerElementDependencies", "false"))
        .with_attribute((
            "needsCompletedIntegratorStep",
            flag(!me.completed_integrator_step_not_needed),
        ))
        .with_attribute(("providesEvaluateDiscreteStates", "false"))
        .write_empty()?;
    Ok(())
}

/// `<CoSimulation>`: what the FMI 3 slave layer implements. Synchronous steps of any size, FMU
/// state with its serialization; no event mode, no early return, no intermediate update, no
/// derivatives (the co-simulation `Model` has no Jacobian to offer).
fn write_co_simulation(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let caps = &md.capabilities;
    w.create_element("CoSimulation")
        .with_attribute(("modelIdentifier", md.model_identifier))
        .with_attribute(("needsExecutionTool", "false"))
        .with_attribute(("canBeInstantiatedOnlyOncePerProcess", "false"))
        .with_attribute(("canGetAndSetFMUState", flag(caps.can_get_and_set_fmu_state)))
        .with_attribute(("canSerializeFMUState", flag(caps.can_serialize_fmu_state)))
        .with_attribute(("providesDirectionalDerivatives", "false"))
        .with_attribute(("providesAdjointDerivatives", "false"))
        .with_attribute(("providesPerElementDependencies", "false"))
        .with_attribute((
            "canHandleVariableCommunicationStepSize",
            flag(caps.can_handle_variable_communication_step_size),
        ))
        .with_attribute(("maxOutputDerivativeOrder", "0"))
        .with_attribute(("providesIntermediateUpdate", "false"))
        .with_attribute(("mightReturnEarlyFromDoStep", "false"))
        .with_attribute(("canReturnEarlyAfterIntermediateUpdate", "false"))
        .with_attribute(("hasEventMode", "false"))
        .with_attribute(("providesEvaluateDiscreteStates", "false"))
        .write_empty()?;
    Ok(())
}

fn write_types(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    if md.enumerations.is_empty() {
        return Ok(());
    }
    w.create_element("TypeDefinitions")
        .write_inner_content(|w| {
            for e in &md.enumerations {
                let el = w
                    .create_element("EnumerationType")
                    .with_attribute(("name", e.name))
                    .with_attribute(("description", e.description));
                el.write_inner_content(|w| {
                    for (i, (name, description)) in e.items.iter().enumerate() {
                        let value = (i + 1).to_string();
                        w.create_element("Item")
                            .with_attribute(("name", *name))
                            .with_attribute(("value", value.as_str()))
                            .with_attribute(("description", *description))
                            .write_empty()?;
                    }
                    Ok(())
                })?;
            }
            Ok(())
        })?;
    Ok(())
}

/// `<LogCategories>` and `<DefaultExperiment>`, between the types and the variables.
fn write_header_tail(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    w.create_element("LogCategories").write_inner_content(|w| {
        for c in &md.log_categories {
            let el = w.create_element("Category");
            el.with_attribute(("name", c.name))
                .with_attribute(("description", c.description))
                .write_empty()?;
        }
        Ok(())
    })?;
    let de = &md.default_experiment;
    let (start, stop, step) = (real(de.start_time), real(de.stop_time), real(de.step_size));
    let tolerance = de.tolerance.map(real);
    let mut el = w.create_element("DefaultExperiment");
    el = el.with_attribute(("startTime", start.as_str()));
    el = el.with_attribute(("stopTime", stop.as_str()));
    if let Some(tol) = &tolerance {
        el = el.with_attribute(("tolerance", tol.as_str()));
    }
    el.with_attribute(("stepSize", step.as_str()))
        .write_empty()?;
    Ok(())
}

/// A value as FMI 3.0 writes it for this variable's type.
fn value_text(v: &Variable, x: f64) -> String {
    match v.kind {
        Kind::Real { .. } => real(x),
        Kind::Integer | Kind::Enumeration { .. } => format!("{}", x as i64),
        Kind::Boolean => flag(x != 0.0).to_string(),
    }
}

fn write_variables(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    w.create_element("ModelVariables")
        .write_inner_content(|w| {
            let time_vr = time_value_reference(md).to_string();
            w.create_element("Float64")
                .with_attribute(("name", "time"))
                .with_attribute(("valueReference", time_vr.as_str()))
                .with_attribute(("description", "Simulation time"))
                .with_attribute(("causality", "independent"))
                .with_attribute(("variability", "continuous"))
                .with_attribute(("unit", "s"))
                .write_empty()?;
            for (vr, v) in md.variables.iter().enumerate() {
                write_variable(md, w, vr, v)?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_variable(
    md: &ModelDescription,
    w: &mut Writer<Vec<u8>>,
    vr: usize,
    v: &Variable,
) -> io::Result<()> {
    let vr = vr.to_string();
    let mut el = w
        .create_element(type_name(v.kind))
        .with_attribute(("name", v.name))
        .with_attribute(("valueReference", vr.as_str()))
        .with_attribute(("description", v.description))
        .with_attribute(("causality", causality(v.causality)))
        .with_attribute(("variability", variability(v.variability)));
    if let Some(i) = v.initial {
        el = el.with_attribute(("initial", initial(i)));
    }
    match v.kind {
        Kind::Enumeration { type_name } => el = el.with_attribute(("declaredType", type_name)),
        Kind::Real { unit: Some(u) } => el = el.with_attribute(("unit", u)),
        _ => {}
    }
    let text = |x: Option<f64>| x.map(|x| value_text(v, x));
    let (lo, hi, nominal, start) = (text(v.min), text(v.max), v.nominal.map(real), text(v.start));
    // A state derivative names its state by value reference (FMI 3.0; FMI 2.0 by index).
    let state = v
        .derivative_of
        .and_then(|s| md.find(s))
        .map(|(s, _)| s.to_string());
    for (name, value) in [
        ("min", lo),
        ("max", hi),
        ("nominal", nominal),
        ("start", start),
        ("derivative", state),
    ] {
        if let Some(value) = &value {
            el = el.with_attribute((name, value.as_str()));
        }
    }
    el.write_empty()?;
    Ok(())
}

/// One `<Output>` or `<ContinuousStateDerivative>` with its dependencies by value reference (and
/// how, where not `dependent`): the inputs, and with model exchange the states.
fn write_unknown(
    md: &ModelDescription,
    element: &str,
    vr: u32,
    v: &Variable,
    w: &mut Writer<Vec<u8>>,
) -> io::Result<()> {
    let join = |xs: Vec<String>| xs.join(" ");
    // The shared helpers number variables from 1, as FMI 2.0 indices; here they are value
    // references.
    let deps = md.output_dependencies(v);
    let vrs = join(deps.iter().map(|d| (d.0 - 1).to_string()).collect());
    let kinds = join(
        deps.iter()
            .map(|d| dependency_kind(d.1).to_string())
            .collect(),
    );
    let vr = vr.to_string();
    let mut el = w
        .create_element(element)
        .with_attribute(("valueReference", vr.as_str()))
        .with_attribute(("dependencies", vrs.as_str()));
    if deps.iter().any(|d| d.1 != DependencyKind::Dependent) {
        el = el.with_attribute(("dependenciesKind", kinds.as_str()));
    }
    el.write_empty()?;
    Ok(())
}

/// `<ModelStructure>` by value reference, as in the FMI 2.0 description: each output, then with
/// model exchange each state derivative (the order of the state vector), with what it depends
/// on; then the initial unknowns.
fn write_structure(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let join = |xs: Vec<String>| xs.join(" ");
    w.create_element("ModelStructure")
        .write_inner_content(|w| {
            for (vr, v) in md.outputs() {
                write_unknown(md, "Output", vr, v, w)?;
            }
            if md.model_exchange.is_some() {
                for (vr, v, _) in md.derivatives() {
                    write_unknown(md, "ContinuousStateDerivative", vr, v, w)?;
                }
            }
            for (vr, v) in md.variables.iter().enumerate() {
                // Calculated outputs, states and state derivatives: their initial values come
                // from the inputs they feed through from and the parameters their declaration
                // lists (or every known, with no `dependencies`).
                let vr_text = vr.to_string();
                let el = w
                    .create_element("InitialUnknown")
                    .with_attribute(("valueReference", vr_text.as_str()));
                match md.initial_unknown(v) {
                    Some(Some(deps)) => {
                        let vrs = join(deps.iter().map(|i| (i - 1).to_string()).collect());
                        el.with_attribute(("dependencies", vrs.as_str()))
                            .write_empty()?;
                    }
                    // It may depend on any parameter: no `dependencies`, as in FMI 2.0.
                    Some(None) => {
                        el.write_empty()?;
                    }
                    None if v.causality == crate::Causality::CalculatedParameter => {
                        el.write_empty()?;
                    }
                    None => {}
                }
            }
            Ok(())
        })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CoSimulationCapabilities, DefaultExperiment, EnumerationType, LogCategory};

    fn demo() -> ModelDescription {
        ModelDescription {
            model_name: "Demo",
            model_identifier: "Demo",
            description: "demo",
            author: "a",
            version: "1",
            generation_tool: "t",
            capabilities: CoSimulationCapabilities {
                can_handle_variable_communication_step_size: true,
                can_get_and_set_fmu_state: true,
                can_serialize_fmu_state: true,
            },
            model_exchange: None,
            enumerations: vec![EnumerationType {
                name: "Mode",
                description: "mode",
                items: &[("A", "first"), ("B", "second")],
            }],
            log_categories: vec![LogCategory {
                name: "logAll",
                description: "all",
            }],
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 2.0,
                tolerance: None,
                step_size: 1e-3,
            },
            variables: vec![
                Variable::input_real("u", 0.5, "N", "force"),
                Variable::parameter_enumeration("mode", "Mode", 2, "mode"),
                Variable::output_real("x", "m", "position")
                    .depends(&["u"])
                    .initial_depends(&["k"]),
                Variable::parameter_integer("k", 3, "count").bounds(Some(1.0), None),
                Variable::calculated_boolean("ok", "flag"),
            ],
        }
    }

    #[test]
    fn the_fmi3_description_has_typed_variables_and_structure_by_value_reference() {
        let xml = demo().to_fmi3_xml().unwrap();
        let token = demo().instantiation_token().unwrap();
        assert!(
            xml.contains(&format!(
                r#"fmiVersion="3.0" modelName="Demo" instantiationToken="{token}""#
            )),
            "{xml}"
        );
        assert!(xml.contains(r#"<Float64 name="time" valueReference="5" description="Simulation time" causality="independent" variability="continuous" unit="s"/>"#), "{xml}");
        assert!(xml.contains(r#"<Float64 name="u" valueReference="0" description="force" causality="input" variability="continuous" unit="N" start="0.5"/>"#), "{xml}");
        assert!(xml.contains(r#"<Enumeration name="mode" valueReference="1" description="mode" causality="parameter" variability="fixed" initial="exact" declaredType="Mode" start="2"/>"#), "{xml}");
        assert!(xml.contains(r#"<Int32 name="k" valueReference="3" description="count" causality="parameter" variability="fixed" initial="exact" min="1" start="3"/>"#), "{xml}");
        assert!(xml.contains(r#"<Boolean name="ok" valueReference="4" description="flag" causality="calculatedParameter" variability="fixed" initial="calculated"/>"#), "{xml}");
        assert!(
            xml.contains(r#"<EnumerationType name="Mode" description="mode">"#),
            "{xml}"
        );
        assert!(
            xml.contains(r#"<Item name="B" value="2" description="second"/>"#),
            "{xml}"
        );
        assert!(
            xml.contains(r#"<Output valueReference="2" dependencies="0"/>"#),
            "{xml}"
        );
        // x's initial value from u (vr 0) and k (vr 3); the calculated parameter with none.
        assert!(
            xml.contains(r#"<InitialUnknown valueReference="2" dependencies="0 3"/>"#),
            "{xml}"
        );
        assert!(
            xml.contains(r#"<InitialUnknown valueReference="4"/>"#),
            "{xml}"
        );
        assert!(
            xml.contains(r#"hasEventMode="false""#)
                && xml.contains(r#"canReturnEarlyAfterIntermediateUpdate="false""#)
        );
        assert!(!xml.contains("ScalarVariable") && !xml.contains("guid="));
    }

    #[test]
    fn the_token_follows_the_content_and_differs_from_the_fmi2_guid() {
        let md = demo();
        let mut other = demo();
        other.variables[0].start = Some(0.25);
        assert_ne!(md.instantiation_token(), other.instantiation_token());
        assert_ne!(md.instantiation_token().unwrap(), md.guid().unwrap());
        assert_eq!(md.instantiation_token(), demo().instantiation_token());
    }

    /// The demo with one state `s` (output, from `u`'s derivative der_s) and model exchange.
    fn demo_me() -> ModelDescription {
        let mut md = demo();
        md.model_exchange = Some(crate::ModelExchangeCapabilities {
            provides_directional_derivative: true,
            completed_integrator_step_not_needed: true,
        });
        md.variables.push(
            Variable::output_real("s", "m", "state")
                .state_depends(&["s"])
                .initial_depends(&["k"]),
        );
        md.variables.push(
            Variable::derivative("der_s", "s", "m", "its derivative")
                .depends(&["u"])
                .state_depends(&["s"])
                .initial_depends(&["k"]),
        );
        md
    }

    #[test]
    fn model_exchange_adds_its_element_the_derivative_and_its_structure() {
        let xml = demo_me().to_fmi3_xml().unwrap();
        assert!(xml.contains(r#"<ModelExchange modelIdentifier="Demo" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>"#), "{xml}");
        // <ModelExchange> comes before <CoSimulation>, as the schema orders them.
        assert!(xml.find("<ModelExchange").unwrap() < xml.find("<CoSimulation").unwrap());
        // der_s (vr 6) names its state s by value reference 5.
        assert!(xml.contains(r#"<Float64 name="der_s" valueReference="6" description="its derivative" causality="local" variability="continuous" initial="calculated" unit="m" derivative="5"/>"#), "{xml}");
        // The state output depends on the state; the derivative on the input and the state.
        assert!(
            xml.contains(r#"<Output valueReference="5" dependencies="5"/>"#),
            "{xml}"
        );
        assert!(
            xml.contains(r#"<ContinuousStateDerivative valueReference="6" dependencies="0 5"/>"#),
            "{xml}"
        );
        assert!(
            xml.contains(r#"<InitialUnknown valueReference="6" dependencies="0 3"/>"#),
            "{xml}"
        );
        let order = [
            "<Output ",
            "<ContinuousStateDerivative ",
            "<InitialUnknown ",
        ];
        let at: Vec<usize> = order.iter().map(|e| xml.find(e).unwrap()).collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{xml}");
        // Without model exchange: none of it.
        let cs = demo().to_fmi3_xml().unwrap();
        assert!(!cs.contains("<ModelExchange") && !cs.contains("ContinuousStateDerivative"));
        assert!(cs.contains(r#"providesDirectionalDerivatives="false""#));
        assert!(!cs.contains("providesDirectionalDerivative=")); // the FMI 2.0 spelling
    }
}
