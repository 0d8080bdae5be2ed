//! Rendering a [`ModelDescription`] as FMI 2.0 XML with quick-xml.

use crate::{
    Causality, DependencyKind, DescriptionError, Initial, Kind, ModelDescription, UnitElements,
    Variability, content_guid, write_unit_definitions,
};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};
use std::io;

impl ModelDescription {
    /// The GUID: a hash of the rendered description without its GUID, so that any change to the
    /// variables, units, structure or capabilities changes it.
    pub fn guid(&self) -> Result<String, DescriptionError> {
        let body = render(self, None)?;
        Ok(content_guid(body.as_bytes()))
    }

    /// The complete `modelDescription.xml`, GUID included.
    pub fn to_xml(&self) -> Result<String, DescriptionError> {
        let guid = self.guid()?;
        render(self, Some(&guid))
    }
}

/// Shortest text that reads back as the same f64 (Rust's `{:?}` is round-trip exact).
pub(crate) fn real(x: f64) -> String {
    format!("{x:?}")
}

pub(crate) fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

pub(crate) fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

pub(crate) fn initial(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

pub(crate) fn flag(b: bool) -> &'static str {
    if b { "true" } else { "false" }
}

/// Renders the description; `guid = None` renders the body the GUID is hashed from.
pub(crate) fn render(
    md: &ModelDescription,
    guid: Option<&str>,
) -> Result<String, DescriptionError> {
    md.check()?;
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_all(md, guid, &mut w).map_err(|e| DescriptionError(format!("XML writer: {e}")))?;
    let mut xml = String::from_utf8(w.into_inner()).map_err(|e| DescriptionError(e.to_string()))?;
    xml.push('\n');
    Ok(xml)
}

fn write_all(md: &ModelDescription, guid: Option<&str>, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    w.create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", "2.0"))
        .with_attribute(("modelName", md.model_name))
        .with_attribute(("guid", guid.unwrap_or("")))
        .with_attribute(("description", md.description))
        .with_attribute(("author", md.author))
        .with_attribute(("version", md.version))
        .with_attribute(("generationTool", md.generation_tool))
        .with_attribute(("variableNamingConvention", "flat"))
        .with_attribute(("numberOfEventIndicators", "0"))
        .write_inner_content(|w| {
            let caps = &md.capabilities;
            if let Some(me) = &md.model_exchange {
                w.create_element("ModelExchange")
                    .with_attribute(("modelIdentifier", md.model_identifier))
                    .with_attribute(("needsExecutionTool", "false"))
                    .with_attribute((
                        "completedIntegratorStepNotNeeded",
                        flag(me.completed_integrator_step_not_needed),
                    ))
                    .with_attribute(("canBeInstantiatedOnlyOncePerProcess", "false"))
                    .with_attribute(("canNotUseMemoryManagementFunctions", "true"))
                    .with_attribute(("canGetAndSetFMUstate", flag(caps.can_get_and_set_fmu_state)))
                    .with_attribute(("canSerializeFMUstate", flag(caps.can_serialize_fmu_state)))
                    .with_attribute((
                        "providesDirectionalDerivative",
                        flag(me.provides_directional_derivative),
                    ))
                    .write_empty()?;
            }
            w.create_element("CoSimulation")
                .with_attribute(("modelIdentifier", md.model_identifier))
                .with_attribute(("needsExecutionTool", "false"))
                .with_attribute((
                    "canHandleVariableCommunicationStepSize",
                    flag(caps.can_handle_variable_communication_step_size),
                ))
                .with_attribute(("canInterpolateInputs", "false"))
                .with_attribute(("maxOutputDerivativeOrder", "0"))
                .with_attribute(("canRunAsynchronuously", "false"))
                .with_attribute(("canBeInstantiatedOnlyOncePerProcess", "false"))
                .with_attribute(("canNotUseMemoryManagementFunctions", "true"))
                .with_attribute(("canGetAndSetFMUstate", flag(caps.can_get_and_set_fmu_state)))
                .with_attribute(("canSerializeFMUstate", flag(caps.can_serialize_fmu_state)))
                .with_attribute(("providesDirectionalDerivative", "false"))
                .write_empty()?;
            write_units(md, w)?;
            write_types(md, w)?;
            w.create_element("LogCategories").write_inner_content(|w| {
                for c in &md.log_categories {
                    w.create_element("Category")
                        .with_attribute(("name", c.name))
                        .with_attribute(("description", c.description))
                        .write_empty()?;
                }
                Ok(())
            })?;
            let de = &md.default_experiment;
            let mut el = w
                .create_element("DefaultExperiment")
                .with_attribute(("startTime", real(de.start_time).as_str()))
                .with_attribute(("stopTime", real(de.stop_time).as_str()));
            if let Some(tol) = de.tolerance {
                el = el.with_attribute(("tolerance", real(tol).as_str()));
            }
            el.with_attribute(("stepSize", real(de.step_size).as_str()))
                .write_empty()?;
            write_variables(md, w)?;
            write_structure(md, w)
        })?;
    Ok(())
}

pub(crate) fn write_units(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let mut used: Vec<&str> = Vec::new();
    for v in &md.variables {
        if let Kind::Real { unit: Some(u) } = v.kind
            && !used.contains(&u)
        {
            used.push(u);
        }
    }
    if used.is_empty() {
        return Ok(());
    }
    write_unit_definitions(w, UnitElements::FMI2, &used)
}

fn write_types(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    if md.enumerations.is_empty() {
        return Ok(());
    }
    w.create_element("TypeDefinitions")
        .write_inner_content(|w| {
            for e in &md.enumerations {
                w.create_element("SimpleType")
                    .with_attribute(("name", e.name))
                    .with_attribute(("description", e.description))
                    .write_inner_content(|w| {
                        w.create_element("Enumeration").write_inner_content(|w| {
                            for (i, (name, description)) in e.items.iter().enumerate() {
                                w.create_element("Item")
                                    .with_attribute(("name", *name))
                                    .with_attribute(("value", (i + 1).to_string().as_str()))
                                    .with_attribute(("description", *description))
                                    .write_empty()?;
                            }
                            Ok(())
                        })?;
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_variables(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    w.create_element("ModelVariables")
        .write_inner_content(|w| {
            for (vr, v) in md.variables.iter().enumerate() {
                // One-based index of the variable in this list, as ModelStructure refers to it.
                w.write_event(Event::Comment(quick_xml::events::BytesText::new(&format!(
                    " index {} ",
                    vr + 1
                ))))?;
                let mut el = w
                    .create_element("ScalarVariable")
                    .with_attribute(("name", v.name))
                    .with_attribute(("valueReference", vr.to_string().as_str()))
                    .with_attribute(("description", v.description))
                    .with_attribute(("causality", causality(v.causality)))
                    .with_attribute(("variability", variability(v.variability)));
                if let Some(i) = v.initial {
                    el = el.with_attribute(("initial", initial(i)));
                }
                el.write_inner_content(|w| {
                    // Integers and enumerations are stored as f64 but written as xs:int.
                    let value = |s: f64| match v.kind {
                        Kind::Real { .. } => real(s),
                        Kind::Integer | Kind::Enumeration { .. } => format!("{}", s as i64),
                        Kind::Boolean => flag(s != 0.0).to_string(),
                    };
                    let start = v.start.map(value);
                    let tag = match v.kind {
                        Kind::Real { .. } => "Real",
                        Kind::Integer => "Integer",
                        Kind::Boolean => "Boolean",
                        Kind::Enumeration { .. } => "Enumeration",
                    };
                    let mut el = w.create_element(tag);
                    if let Kind::Enumeration { type_name } = v.kind {
                        el = el.with_attribute(("declaredType", type_name));
                    }
                    if let Kind::Real { unit: Some(u) } = v.kind {
                        el = el.with_attribute(("unit", u));
                    }
                    let (lo, hi) = (v.min.map(value), v.max.map(value));
                    if let Some(lo) = &lo {
                        el = el.with_attribute(("min", lo.as_str()));
                    }
                    if let Some(hi) = &hi {
                        el = el.with_attribute(("max", hi.as_str()));
                    }
                    let nominal = v.nominal.map(real);
                    if let Some(n) = &nominal {
                        el = el.with_attribute(("nominal", n.as_str()));
                    }
                    if let Some(s) = &start {
                        el = el.with_attribute(("start", s.as_str()));
                    }
                    let state = v.derivative_of.and_then(|s| md.find(s));
                    let state_index = state.map(|(vr, _)| (vr + 1).to_string());
                    if let Some(i) = &state_index {
                        el = el.with_attribute(("derivative", i.as_str()));
                    }
                    el.write_empty()?;
                    Ok(())
                })?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_structure(md: &ModelDescription, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let list = |xs: &mut dyn Iterator<Item = String>| xs.collect::<Vec<_>>().join(" ");
    w.create_element("ModelStructure")
        .write_inner_content(|w| {
            w.create_element("Outputs").write_inner_content(|w| {
                for (vr, v) in md.outputs() {
                    write_unknown(md, vr, v, w)?;
                }
                Ok(())
            })?;
            // The state derivatives, in value-reference order: the order of the state vector.
            if md.model_exchange.is_some() {
                w.create_element("Derivatives").write_inner_content(|w| {
                    for (vr, v, _) in md.derivatives() {
                        write_unknown(md, vr, v, w)?;
                    }
                    Ok(())
                })?;
            }
            // Initial values of calculated outputs and of calculated parameters, in value-reference
            // order as FMI 2.0 lists them. An output's come from the inputs it feeds through and
            // the parameters its declaration lists (the knowns of initialization mode); a
            // calculated parameter declares none, so its `dependencies` is left out: it may depend
            // on any parameter, which is what it is computed from.
            w.create_element("InitialUnknowns")
                .write_inner_content(|w| {
                    for (vr, v) in md.variables.iter().enumerate() {
                        let index = (vr + 1).to_string();
                        let el = w
                            .create_element("Unknown")
                            .with_attribute(("index", index.as_str()));
                        match md.initial_unknown(v) {
                            Some(Some(deps)) => {
                                let deps = list(&mut deps.iter().map(u32::to_string));
                                el.with_attribute(("dependencies", deps.as_str()))
                                    .write_empty()?;
                            }
                            Some(None) => {
                                el.write_empty()?;
                            }
                            None if v.causality == Causality::CalculatedParameter => {
                                el.write_empty()?;
                            }
                            None => {}
                        }
                    }
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(())
}

/// One `<Unknown>` of `<Outputs>` or `<Derivatives>` with its dependencies.
fn write_unknown(
    md: &ModelDescription,
    vr: u32,
    v: &crate::Variable,
    w: &mut Writer<Vec<u8>>,
) -> io::Result<()> {
    let list = |xs: &mut dyn Iterator<Item = String>| xs.collect::<Vec<_>>().join(" ");
    let deps = md.output_dependencies(v);
    let mut el = w
        .create_element("Unknown")
        .with_attribute(("index", (vr + 1).to_string().as_str()))
        .with_attribute((
            "dependencies",
            list(&mut deps.iter().map(|d| d.0.to_string())).as_str(),
        ));
    // Written only where some known enters other than `dependent`.
    let kinds = list(&mut deps.iter().map(|d| dependency_kind(d.1).to_string()));
    if deps.iter().any(|d| d.1 != DependencyKind::Dependent) {
        el = el.with_attribute(("dependenciesKind", kinds.as_str()));
    }
    el.write_empty()?;
    Ok(())
}

pub(crate) fn dependency_kind(k: DependencyKind) -> &'static str {
    match k {
        DependencyKind::Dependent => "dependent",
        DependencyKind::Constant => "constant",
        DependencyKind::Fixed => "fixed",
    }
}
