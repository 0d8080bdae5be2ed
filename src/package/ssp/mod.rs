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
//!   values (the binding is read from them; the controller's `case` starts at 5 = V), so the
//!   result does not change.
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
//!
//! [`system`] holds the components and connections, [`parameters`] the bound values, and
//! [`xml`] writes the SSD from both.

mod parameters;
mod system;
mod xml;

use quick_xml::Writer;
use std::path::Path;

pub use parameters::{ParamValue, paper_parameters};
pub use system::{CONNECTIONS, Component, components};

/// File name of the package that `package_all` writes next to the FMUs.
pub const SSP_FILE: &str = "LuGreServo.ssp";

/// Name of the SSD inside the package.
pub const SSD_ENTRY: &str = "SystemStructure.ssd";

/// Renders SystemStructure.ssd.
pub fn render_ssd() -> Result<String, String> {
    let comps = components();
    let params = paper_parameters()?;
    system::check_connections(&comps)?;
    parameters::check_bindings(&comps, &params)?;
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    // The master's step: the FMUs' default experiment (the paper's h = 1 ms), one for both.
    let step = comps[0].info.description.default_experiment.step_size;
    if comps
        .iter()
        .any(|c| c.info.description.default_experiment.step_size != step)
    {
        return Err("the components' default step sizes differ".into());
    }
    xml::write_ssd(&comps, &params, step, &mut w).map_err(|e| format!("SSD writer: {e}"))?;
    let mut xml = String::from_utf8(w.into_inner()).map_err(|e| e.to_string())?;
    xml.push('\n');
    Ok(xml)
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
    use quick_xml::events::{BytesStart, Event};
    use quick_xml::name::{Namespace, ResolveResult};
    use std::io::Read;
    use std::path::PathBuf;
    use xml::{NS_SSD, NS_SSV};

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

    /// The elements of `els` named `local` in the SSD namespace.
    fn in_ssd<'a>(
        els: &'a [(String, String, BytesStart<'static>)],
        local: &'a str,
    ) -> impl Iterator<Item = &'a BytesStart<'static>> {
        els.iter()
            .filter(move |(ns, l, _)| ns == NS_SSD && l == local)
            .map(|(_, _, e)| e)
    }

    #[test]
    fn ssd_parses_and_has_the_four_connections() {
        let xml = render_ssd().unwrap();
        let els = elements(&xml);
        let ssd = |local| in_ssd(&els, local);
        let root = ssd("SystemStructureDescription").next().expect("root");
        assert_eq!(attr(root, "version"), "1.0");
        let mut connections: Vec<String> = ssd("Connection")
            .filter(|e| e.try_get_attribute("startElement").unwrap().is_some())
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
    }

    #[test]
    fn every_input_is_connected_and_the_paper_is_bound() {
        let xml = render_ssd().unwrap();
        let els = elements(&xml);
        let ssd = |local| in_ssd(&els, local);
        // Every input is declared and connected (fmpy would pair an unconnected input connector
        // with a wrong source): the four of the loop, and m_load, x_ref, v_ref, a_ref, mass_known
        // from the system's connectors of the same names (declared once on the system, once on
        // the component).
        let inputs = ssd("Connector")
            .filter(|e| attr(e, "kind") == "input")
            .count();
        assert_eq!(inputs, 4 + 2 * 5);
        let external: Vec<String> = ssd("Connection")
            .filter(|e| e.try_get_attribute("startElement").unwrap().is_none())
            .map(|e| {
                format!(
                    "{}->{}.{}",
                    attr(e, "startConnector"),
                    attr(e, "endElement"),
                    attr(e, "endConnector")
                )
            })
            .collect();
        assert_eq!(
            external,
            [
                "m_load->plant.m_load",
                "x_ref->controller.x_ref",
                "v_ref->controller.v_ref",
                "a_ref->controller.a_ref",
                "mass_known->controller.mass_known"
            ]
        );
        // The binding: case V as an Integer, and sigma1 written round-trip exact.
        let params: Vec<&BytesStart> = els
            .iter()
            .filter(|(ns, l, _)| ns == NS_SSV && l == "Parameter")
            .map(|(_, _, e)| e)
            .collect();
        assert_eq!(params.len(), paper_parameters().unwrap().len());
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
        // mass_known's connectors are Booleans.
        let boolean = xml
            .find(r#"<ssd:Connector name="mass_known" kind="input">"#)
            .unwrap();
        assert!(
            xml[boolean..].trim_start_matches(|c: char| c != '>')[1..]
                .trim_start()
                .starts_with("<ssc:Boolean/>")
        );
    }

    #[test]
    fn the_root_system_carries_omsimulators_fixed_step_annotation() {
        let xml = render_ssd().unwrap();
        let els = elements(&xml);
        // OMSimulator's annotation: a fixed-step master at the FMUs' 1 ms, the last child of the
        // root system.
        let fixed: Vec<&BytesStart> = els
            .iter()
            .filter(|(ns, l, _)| ns == xml::NS_OMS && l == "FixedStepMaster")
            .map(|(_, _, e)| e)
            .collect();
        assert_eq!(fixed.len(), 1);
        assert_eq!(attr(fixed[0], "description"), "oms-ma");
        assert_eq!(attr(fixed[0], "stepSize").parse::<f64>().unwrap(), 1e-3);
        let system_end = xml.find("</ssd:System>").unwrap();
        let annotations = xml.find("<ssd:Annotations>").unwrap();
        assert!(xml.find("</ssd:Connections>").unwrap() < annotations && annotations < system_end);
    }
}
