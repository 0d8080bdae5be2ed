//! The system of the SSP: its two components (the FMUs), the connections between them, and the
//! connectors each component declares.

use fmi2_slave::FmuInfo;
use model_description::{Causality, Kind, ModelDescription};

/// One FMU of the system.
pub struct Component {
    /// Element name in the SSD (and prefix of its parameters' hierarchical names).
    pub name: &'static str,
    pub info: &'static FmuInfo,
}

impl Component {
    pub fn model_identifier(&self) -> &'static str {
        self.info.description.model_identifier
    }

    /// Where the FMU lies inside the package.
    pub fn source(&self) -> String {
        format!("resources/{}.fmu", self.model_identifier())
    }
}

/// The components, in the order the SSD lists them (fmpy steps them in this order).
pub fn components() -> [Component; 2] {
    [
        Component {
            name: "plant",
            info: fmu_plant::fmu_info(),
        },
        Component {
            name: "controller",
            info: fmu_controller::fmu_info(),
        },
    ]
}

/// (start element, start connector, end element, end connector).
pub const CONNECTIONS: [(&str, &str, &str, &str); 4] = [
    ("plant", "x", "controller", "x"),
    ("plant", "v", "controller", "v"),
    ("plant", "a", "controller", "a"),
    ("controller", "u", "plant", "u"),
];

/// A connector's type in the SSD: its `ssc:` element and, for a Real, its unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConnectorType {
    pub element: &'static str,
    pub unit: Option<&'static str>,
}

/// The connector type of a variable of kind `k`.
pub fn connector_type(k: Kind) -> ConnectorType {
    let (element, unit) = match k {
        Kind::Real { unit } => ("ssc:Real", unit),
        Kind::Boolean => ("ssc:Boolean", None),
        Kind::Integer | Kind::Enumeration { .. } => ("ssc:Integer", None),
    };
    ConnectorType { element, unit }
}

fn kind_name(c: Causality) -> Option<&'static str> {
    match c {
        Causality::Input => Some("input"),
        Causality::Output => Some("output"),
        _ => None,
    }
}

/// Whether a connection drives the input `var` of the component `elem`.
pub fn is_connected_input(elem: &str, var: &str) -> bool {
    CONNECTIONS
        .iter()
        .any(|&(_, _, e, c)| e == elem && c == var)
}

/// The inputs no connection between the components drives (plant.m_load, the controller's
/// external reference), as (component, variable, unit): each becomes an input connector of the
/// system of the same name, connected to it, so that every input of every component is driven
/// (a container built from the SSP, fmu-manipulation-toolbox's `fmucontainer`, exposes them as
/// its inputs instead of reporting them unconnected); the parameter binding gives their values.
pub fn external_inputs(comps: &[Component]) -> Vec<(&'static str, &'static str, ConnectorType)> {
    comps
        .iter()
        .flat_map(|comp| {
            comp.info.description.variables.iter().filter_map(move |v| {
                (v.causality == Causality::Input && !is_connected_input(comp.name, v.name))
                    .then_some((comp.name, v.name, connector_type(v.kind)))
            })
        })
        .collect()
}

/// The connectors of `comp`: all its inputs (connected to another component or to the system's
/// [`external_inputs`]) and all its outputs, in declaration order, as (name, kind, type).
pub(super) fn connectors(comp: &Component) -> Vec<(&'static str, &'static str, ConnectorType)> {
    comp.info
        .description
        .variables
        .iter()
        .filter(|v| matches!(v.causality, Causality::Output | Causality::Input))
        .filter_map(|v| Some((v.name, kind_name(v.causality)?, connector_type(v.kind))))
        .collect()
}

/// The description of the component named `elem`.
pub(super) fn description_of<'a>(
    comps: &'a [Component],
    elem: &str,
) -> Result<&'a ModelDescription, String> {
    comps
        .iter()
        .find(|c| c.name == elem)
        .map(|c| &c.info.description)
        .ok_or_else(|| format!("no component '{elem}'"))
}

/// Checks that every connection joins an output to an input of the FMUs' descriptions, and that
/// the system's input connectors have distinct names.
pub(super) fn check_connections(comps: &[Component]) -> Result<(), String> {
    let external = external_inputs(comps);
    for (i, (e, n, _)) in external.iter().enumerate() {
        if external[..i].iter().any(|(_, m, _)| m == n) {
            return Err(format!("two unconnected inputs named '{n}' (one of {e})"));
        }
    }
    for &(se, sc, ee, ec) in &CONNECTIONS {
        let out = description_of(comps, se)?
            .find(sc)
            .map(|(_, v)| v.causality);
        let inp = description_of(comps, ee)?
            .find(ec)
            .map(|(_, v)| v.causality);
        if out != Some(Causality::Output) || inp != Some(Causality::Input) {
            return Err(format!(
                "connection {se}.{sc} -> {ee}.{ec} does not join an output to an input"
            ));
        }
    }
    Ok(())
}
