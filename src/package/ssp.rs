//! The paper's closed loop as an SSP 1.0 package (`LuGreServo.ssp`).
//!
//! The archive holds `SystemStructure.ssd` and the two FMUs under `resources/`. The SSD declares
//! one system with the components `plant` (LuGreMover.fmu) and `controller`
//! (AdaptiveController.fmu), the four connections of README, "Using the controller FMU" (plant.x, plant.v,
//! plant.a -> controller; controller.u -> plant), and one system-level parameter binding with
//! the paper's scenario: case V and the values of Table 1 (sec. 4), named hierarchically
//! (`plant.sigma0`, `controller.case`, ...) as SSP 1.0 specifies for a system's bindings.
//!
//! What fmpy 0.3.32 (`fmpy/ssp/ssd.py`, `fmpy/ssp/simulation.py`) does with this file, read in
//! its source:
//! - `read_ssd` validates the SSD against the SSP 1.0 schema and parses the binding's inline
//!   `ssv:ParameterSet`, but `simulate_ssp` never applies a binding found in the SSD: it applies
//!   only a `ParameterSet` passed as its `parameter_set` argument (to every component whose
//!   name prefixes the parameter name). The check in `fmpy-checks/test_ssp.py` passes the
//!   parsed binding back in. Without it the FMUs' start values apply, which are the same
//!   values (the controller's `case` starts at 5 = V), so the result does not change.
//! - It sets an Enumeration variable with `setInteger(int(value))`, so `controller.case` is
//!   bound as `ssv:Integer value="5"`: an `ssv:Enumeration value="V"` would fail in `int()`.
//!   Booleans it converts as `value != 0.0`, which is true for any string: none are bound.
//! - It ignores `DefaultExperiment` (stop time 1 s unless `stop_time` is given; SSP 1.0 has no
//!   step size, fmpy's default is stop_time / 100), connector types and units, unit
//!   conversions, `ParameterMapping`, the `prefix` of a binding, and component `implementation`.
//! - Every input connector of a component must be connected: fmpy pairs an unconnected input
//!   with whatever source it found last (or fails). So only the connected inputs are declared
//!   (not plant.m_load, not controller.x_ref/v_ref/a_ref, which keep their start values), and
//!   every output of both FMUs is declared, so that fmpy records it.
//!
//! Entries are written in a fixed order with a fixed timestamp and permissions, so the same
//! FMUs always give a byte-identical archive.

use fmi2_slave::FmuInfo;
use model_description::{Causality, Kind, ModelDescription, unit_definition};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};
use std::io;
use std::path::Path;

/// File name of the package that `package_all` writes next to the FMUs.
pub const SSP_FILE: &str = "LuGreServo.ssp";

/// Name of the SSD inside the package.
pub const SSD_ENTRY: &str = "SystemStructure.ssd";

const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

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

/// A bound parameter value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamValue {
    Real(f64),
    Integer(i32),
}

/// The paper's scenario, case V (sec. 4, Table 1), as (hierarchical name, value). sigma1 is
/// sqrt(1e5), the reading of README, "Readings of the paper" item 1; the controller's nominal friction
/// parameters and M0 are the plant's.
pub fn paper_parameters() -> Vec<(String, ParamValue)> {
    use ParamValue::{Integer, Real};
    let friction = [
        ("sigma0", 1e5),
        ("sigma1", 1e5f64.sqrt()),
        ("sigma2", 0.4),
        ("Fc", 1.0),
        ("Fs", 1.5),
        ("vs", 1e-3),
        ("M0", 1.0),
    ];
    let mut p: Vec<(String, ParamValue)> = Vec::new();
    for (n, x) in friction {
        p.push((format!("plant.{n}"), Real(x)));
    }
    for (n, x) in [
        ("load1_time", 10.0),
        ("load1_mass", 1.0),
        ("load2_time", 20.0),
        ("load2_mass", 1.0),
    ] {
        p.push((format!("plant.{n}"), Real(x)));
    }
    p.push(("controller.case".into(), Integer(5)));
    for (n, x) in friction {
        p.push((format!("controller.{n}"), Real(x)));
    }
    let pi = std::f64::consts::PI;
    for (n, x) in [
        ("gamma1", 5e5),
        ("gamma2", 1.038),
        ("Kp", 3.0),
        ("Kd", 6.0),
        ("Ki", 4.0),
        ("tau", 0.1),
        // xd(t) = 1 + sin(0.1 pi t + 1.5 pi)
        ("ref_offset", 1.0),
        ("ref_amplitude", 1.0),
        ("ref_omega", 0.1 * pi),
        ("ref_phase", 1.5 * pi),
    ] {
        p.push((format!("controller.{n}"), Real(x)));
    }
    p
}

/// Shortest text that reads back as the same f64.
fn real(x: f64) -> String {
    format!("{x:?}")
}

fn kind_name(c: Causality) -> Option<&'static str> {
    match c {
        Causality::Input => Some("input"),
        Causality::Output => Some("output"),
        _ => None,
    }
}

/// The connectors of `comp`: its connected inputs and all its outputs, in declaration order,
/// as (name, kind, unit).
fn connectors(comp: &Component) -> Vec<(&'static str, &'static str, Option<&'static str>)> {
    comp.info
        .description
        .variables
        .iter()
        .filter(|v| match v.causality {
            Causality::Output => true,
            Causality::Input => CONNECTIONS
                .iter()
                .any(|&(_, _, e, c)| e == comp.name && c == v.name),
            _ => false,
        })
        .filter_map(|v| {
            let unit = match v.kind {
                Kind::Real { unit } => unit,
                _ => None,
            };
            Some((v.name, kind_name(v.causality)?, unit))
        })
        .collect()
}

/// Checks the connections and bindings against the FMUs' descriptions.
fn check(comps: &[Component], params: &[(String, ParamValue)]) -> Result<(), String> {
    let find = |elem: &str| -> Result<&ModelDescription, String> {
        comps
            .iter()
            .find(|c| c.name == elem)
            .map(|c| &c.info.description)
            .ok_or_else(|| format!("no component '{elem}'"))
    };
    for &(se, sc, ee, ec) in &CONNECTIONS {
        let out = find(se)?.find(sc).map(|(_, v)| v.causality);
        let inp = find(ee)?.find(ec).map(|(_, v)| v.causality);
        if out != Some(Causality::Output) || inp != Some(Causality::Input) {
            return Err(format!(
                "connection {se}.{sc} -> {ee}.{ec} does not join an output to an input"
            ));
        }
    }
    for (name, value) in params {
        let (elem, var) = name
            .split_once('.')
            .ok_or_else(|| format!("parameter '{name}' names no component"))?;
        let (_, v) = find(elem)?
            .find(var)
            .ok_or_else(|| format!("parameter '{name}': {elem} has no variable '{var}'"))?;
        let fits = match value {
            ParamValue::Real(_) => matches!(v.kind, Kind::Real { .. }),
            ParamValue::Integer(_) => matches!(v.kind, Kind::Integer | Kind::Enumeration { .. }),
        };
        if !v.is_settable() || !fits {
            return Err(format!("parameter '{name}' = {value:?} does not fit {v:?}"));
        }
    }
    Ok(())
}

/// Renders SystemStructure.ssd.
pub fn render_ssd() -> Result<String, String> {
    let comps = components();
    let params = paper_parameters();
    check(&comps, &params)?;
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_ssd(&comps, &params, &mut w).map_err(|e| format!("SSD writer: {e}"))?;
    let mut xml = String::from_utf8(w.into_inner()).map_err(|e| e.to_string())?;
    xml.push('\n');
    Ok(xml)
}

fn write_ssd(
    comps: &[Component],
    params: &[(String, ParamValue)],
    w: &mut Writer<Vec<u8>>,
) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let tool = concat!("lugre-servo ", env!("CARGO_PKG_VERSION"));
    w.create_element("ssd:SystemStructureDescription")
        .with_attribute(("xmlns:ssd", NS_SSD))
        .with_attribute(("xmlns:ssc", NS_SSC))
        .with_attribute(("xmlns:ssv", NS_SSV))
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
                    write_bindings(params, w)?;
                    write_elements(comps, w)?;
                    write_connections(w)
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
                            for (name, kind, unit) in connectors(comp) {
                                w.create_element("ssd:Connector")
                                    .with_attribute(("name", name))
                                    .with_attribute(("kind", kind))
                                    .write_inner_content(|w| {
                                        let el = w.create_element("ssc:Real");
                                        match unit {
                                            Some(u) => el.with_attribute(("unit", u)),
                                            None => el,
                                        }
                                        .write_empty()?;
                                        Ok(())
                                    })?;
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

fn write_connections(w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    w.create_element("ssd:Connections")
        .write_inner_content(|w| {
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
        for (_, _, unit) in connectors(comp) {
            if let Some(u) = unit
                && !units.contains(&u)
            {
                units.push(u);
            }
        }
    }
    w.create_element("ssd:Units").write_inner_content(|w| {
        for u in units {
            let base = unit_definition(u).ok_or_else(|| {
                io::Error::new(io::ErrorKind::InvalidData, format!("unknown unit '{u}'"))
            })?;
            w.create_element("ssc:Unit")
                .with_attribute(("name", u))
                .write_inner_content(|w| {
                    let mut el = w.create_element("ssc:BaseUnit");
                    for (name, exp) in [("kg", base.kg), ("m", base.m), ("s", base.s)] {
                        if exp != 0 {
                            el = el.with_attribute((name, exp.to_string().as_str()));
                        }
                    }
                    el.write_empty()?;
                    Ok(())
                })?;
        }
        Ok(())
    })?;
    Ok(())
}

/// Writes the SSP archive `out` from `<fmu_dir>/<modelIdentifier>.fmu` of both components.
pub fn write_ssp(fmu_dir: &Path, out: &Path) -> Result<(), String> {
    let ssd = render_ssd()?;
    let mut fmus = Vec::new();
    for comp in components() {
        let path = fmu_dir.join(format!("{}.fmu", comp.model_identifier()));
        let bytes =
            std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        fmus.push((comp.source(), bytes));
    }
    let mut entries = vec![super::archive::Entry {
        name: SSD_ENTRY.into(),
        bytes: ssd.as_bytes(),
        mode: 0o644,
        compress: true,
    }];
    // An .fmu is already compressed: stored as it is.
    entries.extend(fmus.iter().map(|(name, bytes)| super::archive::Entry {
        name: name.clone(),
        bytes,
        mode: 0o644,
        compress: false,
    }));
    super::archive::write(out, &entries)
}

#[cfg(test)]
mod tests {
    use super::*;
    use quick_xml::NsReader;
    use quick_xml::events::BytesStart;
    use quick_xml::name::{Namespace, ResolveResult};
    use std::io::Read;
    use std::path::PathBuf;

    /// A fresh folder with stand-in .fmu files (write_ssp only copies their bytes).
    fn fmu_dir(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lugre-ssp-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for c in components() {
            let id = c.model_identifier();
            std::fs::write(dir.join(format!("{id}.fmu")), format!("stand-in for {id}")).unwrap();
        }
        dir
    }

    fn attr(e: &BytesStart, name: &str) -> String {
        e.try_get_attribute(name)
            .unwrap()
            .unwrap_or_else(|| panic!("no attribute {name}"))
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .unwrap()
            .into_owned()
    }

    /// (namespace URI, local name, element) of every start or empty element.
    fn elements(xml: &str) -> Vec<(String, String, BytesStart<'static>)> {
        let mut reader = NsReader::from_str(xml);
        let mut out = Vec::new();
        loop {
            let (ns, event) = reader.read_resolved_event().expect("well-formed SSD");
            let ns = match ns {
                ResolveResult::Bound(Namespace(uri)) => uri.to_owned(),
                other => format!("{other:?}"),
            };
            match event {
                Event::Start(e) | Event::Empty(e) => {
                    let local = e.local_name().as_ref().to_owned();
                    out.push((ns, local, e.into_owned()));
                }
                Event::Eof => return out,
                _ => {}
            }
        }
    }

    #[test]
    fn archive_has_the_ssd_and_both_fmus() {
        let dir = fmu_dir("entries");
        let out = dir.join(SSP_FILE);
        write_ssp(&dir, &out).unwrap();
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
        let names: Vec<String> = (0..zip.len())
            .map(|i| zip.by_index(i).unwrap().name().unwrap().into_owned())
            .collect();
        assert_eq!(
            names,
            [
                "SystemStructure.ssd",
                "resources/LuGreMover.fmu",
                "resources/AdaptiveController.fmu"
            ]
        );
        for c in components() {
            let mut bytes = String::new();
            zip.by_name(&c.source())
                .unwrap()
                .read_to_string(&mut bytes)
                .unwrap();
            assert_eq!(bytes, format!("stand-in for {}", c.model_identifier()));
        }
        let mut ssd = String::new();
        zip.by_name(SSD_ENTRY)
            .unwrap()
            .read_to_string(&mut ssd)
            .unwrap();
        assert_eq!(ssd, render_ssd().unwrap());

        // Reproducible: the same inputs give the same bytes.
        let again = dir.join("again.ssp");
        write_ssp(&dir, &again).unwrap();
        assert!(std::fs::read(&out).unwrap() == std::fs::read(&again).unwrap());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn ssd_parses_and_has_the_four_connections() {
        let xml = render_ssd().unwrap();
        let els = elements(&xml);
        let ssd = |local: &'static str| {
            els.iter()
                .filter(move |(ns, l, _)| ns == NS_SSD && l == local)
                .map(|(_, _, e)| e)
        };
        let root = ssd("SystemStructureDescription").next().expect("root");
        assert_eq!(attr(root, "version"), "1.0");
        let mut connections: Vec<String> = ssd("Connection")
            .map(|e| {
                format!(
                    "{}.{}->{}.{}",
                    attr(e, "startElement"),
                    attr(e, "startConnector"),
                    attr(e, "endElement"),
                    attr(e, "endConnector")
                )
            })
            .collect();
        connections.sort();
        assert_eq!(
            connections,
            [
                "controller.u->plant.u",
                "plant.a->controller.a",
                "plant.v->controller.v",
                "plant.x->controller.x"
            ]
        );
        let sources: Vec<String> = ssd("Component").map(|e| attr(e, "source")).collect();
        assert_eq!(
            sources,
            [
                "resources/LuGreMover.fmu",
                "resources/AdaptiveController.fmu"
            ]
        );
        // Every connected input is declared, and no input is declared that is not connected
        // (fmpy would pair it with a wrong source).
        let inputs = ssd("Connector")
            .filter(|e| attr(e, "kind") == "input")
            .count();
        assert_eq!(inputs, 4);
        // The binding: case V as an Integer, and sigma1 written round-trip exact.
        let params: Vec<&BytesStart> = els
            .iter()
            .filter(|(ns, l, _)| ns == NS_SSV && l == "Parameter")
            .map(|(_, _, e)| e)
            .collect();
        assert_eq!(params.len(), paper_parameters().len());
        let case = els
            .iter()
            .position(|(_, _, e)| {
                e.local_name().as_ref() == "Parameter" && attr(e, "name") == "controller.case"
            })
            .expect("controller.case is bound");
        let (ns, local, value) = &els[case + 1];
        assert_eq!((ns.as_str(), local.as_str()), (NS_SSV, "Integer"));
        assert_eq!(attr(value, "value"), "5");
        assert!(xml.contains(r#"<ssv:Real value="316.22776601683796"/>"#));
    }

    #[test]
    fn bound_values_are_the_fmus_start_values() {
        // So an importer that ignores the binding (fmpy's simulate_ssp unless it is passed in)
        // simulates the same scenario.
        let comps = components();
        for (name, value) in paper_parameters() {
            let (elem, var) = name.split_once('.').unwrap();
            let comp = comps.iter().find(|c| c.name == elem).unwrap();
            let (_, v) = comp.info.description.find(var).unwrap();
            let bound = match value {
                ParamValue::Real(x) => x,
                ParamValue::Integer(i) => f64::from(i),
            };
            assert_eq!(v.start, Some(bound), "{name}");
        }
    }
}
