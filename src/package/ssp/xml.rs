//! SystemStructure.ssd written with quick-xml: the binding, the components with their
//! connectors, the connections, the units and the default experiment.

use super::parameters::ParamValue;
use super::system::{CONNECTIONS, Component, ConnectorType, connectors, external_inputs};
use model_description::{UnitElements, write_unit_definitions};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};
use std::io;

pub(super) const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub(super) const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// OMSimulator's namespace for its vendor annotations, as its own exports declare it.
pub(super) const NS_OMS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// The SSD's `<ssd:Units><ssc:Unit><ssc:BaseUnit/>`.
const SSP_UNITS: UnitElements = UnitElements {
    list: "ssd:Units",
    unit: "ssc:Unit",
    base_unit: "ssc:BaseUnit",
};

/// Shortest text that reads back as the same f64.
fn real(x: f64) -> String {
    format!("{x:?}")
}

/// The whole SSD of `comps` with the binding `params`.
pub(super) fn write_ssd(
    comps: &[Component],
    params: &[(String, ParamValue)],
    step_size: f64,
    w: &mut Writer<Vec<u8>>,
) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let tool = concat!("lugre-servo ", env!("CARGO_PKG_VERSION"));
    w.create_element("ssd:SystemStructureDescription")
        .with_attribute(("xmlns:ssd", NS_SSD))
        .with_attribute(("xmlns:ssc", NS_SSC))
        .with_attribute(("xmlns:ssv", NS_SSV))
        .with_attribute(("xmlns:oms", NS_OMS))
        .with_attribute(("version", "1.0"))
        .with_attribute(("name", "LuGreServo"))
        .with_attribute((
            "description",
            "LuGre mover under the adaptive controller: the paper's closed loop (sec. 4), case V",
        ))
        .with_attribute(("generationTool", tool))
        .write_inner_content(|w| {
            w.create_element("ssd:System")
                .with_attribute(("name", "LuGreServo"))
                .with_attribute((
                    "description",
                    "plant.x, plant.v, plant.a -> controller; controller.u -> plant (u has \
                     direct feedthrough from x and v, a from u)",
                ))
                .write_inner_content(|w| {
                    write_system_connectors(comps, w)?;
                    write_bindings(params, w)?;
                    write_elements(comps, w)?;
                    write_connections(comps, w)?;
                    write_oms_annotation(step_size, w)
                })?;
            write_units(comps, w)?;
            w.create_element("ssd:DefaultExperiment")
                .with_attribute(("startTime", "0.0"))
                .with_attribute(("stopTime", "30.0"))
                .write_empty()?;
            Ok(())
        })?;
    Ok(())
}

fn write_bindings(params: &[(String, ParamValue)], w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let parameter = |w: &mut Writer<Vec<u8>>, name: &str, value: &ParamValue| {
        let (tag, text) = match value {
            ParamValue::Real(x) => ("ssv:Real", real(*x)),
            ParamValue::Integer(i) => ("ssv:Integer", i.to_string()),
        };
        w.create_element("ssv:Parameter")
            .with_attribute(("name", name))
            .write_inner_content(|w| {
                w.create_element(tag)
                    .with_attribute(("value", text.as_str()))
                    .write_empty()
                    .map(drop)
            })
            .map(drop)
    };
    let set = |w: &mut Writer<Vec<u8>>| {
        w.create_element("ssv:ParameterSet")
            .with_attribute(("version", "1.0"))
            .with_attribute(("name", "paper-case-V"))
            .write_inner_content(|w| {
                w.create_element("ssv:Parameters")
                    .write_inner_content(|w| {
                        params
                            .iter()
                            .try_for_each(|(name, value)| parameter(w, name, value))
                    })
                    .map(drop)
            })
            .map(drop)
    };
    w.create_element("ssd:ParameterBindings")
        .write_inner_content(|w| {
            w.create_element("ssd:ParameterBinding")
                .with_attribute(("type", "application/x-ssp-parameter-set"))
                .write_inner_content(|w| {
                    w.create_element("ssd:ParameterValues")
                        .write_inner_content(set)
                        .map(drop)
                })
                .map(drop)
        })
        .map(drop)
}

fn write_elements(comps: &[Component], w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    w.create_element("ssd:Elements").write_inner_content(|w| {
        for comp in comps {
            let source = comp.source();
            w.create_element("ssd:Component")
                .with_attribute(("name", comp.name))
                .with_attribute(("type", "application/x-fmu-sharedlibrary"))
                .with_attribute(("source", source.as_str()))
                .with_attribute(("implementation", "CoSimulation"))
                .write_inner_content(|w| {
                    w.create_element("ssd:Connectors")
                        .write_inner_content(|w| {
                            for (name, kind, ty) in connectors(comp) {
                                w.create_element("ssd:Connector")
                                    .with_attribute(("name", name))
                                    .with_attribute(("kind", kind))
                                    .write_inner_content(|w| write_type(ty, w))?;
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

/// OMSimulator's vendor annotation on the root system: without it OMSimulator cannot tell which
/// kind of system the root is ("[NewSystem] internal error") and aborts. A `FixedStepMaster`
/// makes the root a weakly coupled system of co-simulation FMUs stepped at `step_size` by its
/// master algorithm `oms-ma`, in the form OMSimulator writes it itself: the last child of
/// `ssd:System`, as the SSD schema orders `ssd:Annotations`.
fn write_oms_annotation(step_size: f64, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    w.create_element("ssd:Annotations")
        .write_inner_content(|w| {
            w.create_element("ssc:Annotation")
                .with_attribute(("type", "org.openmodelica"))
                .write_inner_content(|w| {
                    w.create_element("oms:Annotations")
                        .write_inner_content(|w| {
                            w.create_element("oms:SimulationInformation")
                                .write_inner_content(|w| {
                                    w.create_element("oms:FixedStepMaster")
                                        .with_attribute(("description", "oms-ma"))
                                        .with_attribute(("stepSize", real(step_size).as_str()))
                                        .with_attribute(("absoluteTolerance", "0.0001"))
                                        .with_attribute(("relativeTolerance", "0.0001"))
                                        .write_empty()
                                        .map(drop)
                                })
                                .map(drop)
                        })
                        .map(drop)
                })
                .map(drop)
        })
        .map(drop)
}

/// A connector's type element (`ssc:Real` with its unit, `ssc:Boolean`, `ssc:Integer`).
fn write_type(ty: ConnectorType, w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let el = w.create_element(ty.element);
    match ty.unit {
        Some(u) => el.with_attribute(("unit", u)),
        None => el,
    }
    .write_empty()
    .map(drop)
}

/// The system's input connectors: the components' [`external_inputs`].
fn write_system_connectors(comps: &[Component], w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    w.create_element("ssd:Connectors")
        .write_inner_content(|w| {
            for (_, name, ty) in external_inputs(comps) {
                w.create_element("ssd:Connector")
                    .with_attribute(("name", name))
                    .with_attribute(("kind", "input"))
                    .write_inner_content(|w| write_type(ty, w))?;
            }
            Ok(())
        })
        .map(drop)
}

fn write_connections(comps: &[Component], w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    w.create_element("ssd:Connections")
        .write_inner_content(|w| {
            // From the system's connectors (no startElement) to the inputs they drive.
            for (elem, name, _) in external_inputs(comps) {
                w.create_element("ssd:Connection")
                    .with_attribute(("startConnector", name))
                    .with_attribute(("endElement", elem))
                    .with_attribute(("endConnector", name))
                    .write_empty()?;
            }
            for (se, sc, ee, ec) in CONNECTIONS {
                w.create_element("ssd:Connection")
                    .with_attribute(("startElement", se))
                    .with_attribute(("startConnector", sc))
                    .with_attribute(("endElement", ee))
                    .with_attribute(("endConnector", ec))
                    .write_empty()?;
            }
            Ok(())
        })?;
    Ok(())
}

/// The units the connectors use, each defined once.
fn write_units(comps: &[Component], w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let mut units: Vec<&str> = Vec::new();
    for comp in comps {
        for (_, _, ConnectorType { unit, .. }) in connectors(comp) {
            if let Some(u) = unit
                && !units.contains(&u)
            {
                units.push(u);
            }
        }
    }
    write_unit_definitions(w, SSP_UNITS, &units)
}
