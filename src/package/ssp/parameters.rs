//! The system-level parameter binding of the SSP: the paper's scenario as hierarchical names
//! (`plant.sigma0`, `controller.case`, ...) and values.
//!
//! The values are the FMUs' own start values, which are their crates' defaults (Table 1 and the
//! sec. 4 scenario, case V): written nowhere here, so the binding and an importer that ignores it
//! (fmpy's `simulate_ssp` unless it is passed in) simulate the same scenario.

use super::system::{Component, components, description_of, is_connected_input};
use model_description::{Causality, Kind};

/// A bound parameter value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamValue {
    Real(f64),
    Integer(i32),
}

/// The variables the binding sets, by component, in the order the SSD lists them: what the
/// paper's Table 1 and sec. 4 fix. The controller's nominal friction parameters and M0 are the
/// plant's.
fn bound() -> [(&'static str, Vec<&'static str>); 2] {
    const FRICTION_AND_MASS: &str = "sigma0 sigma1 sigma2 Fc Fs vs M0";
    const LOADS: &str = "load1_time load1_mass load2_time load2_mass";
    const CONTROL: &str = "gamma1 gamma2 Kp Kd Ki tau ref_offset ref_amplitude ref_omega ref_phase";
    let names = |lists: &[&'static str]| lists.iter().flat_map(|l| l.split_whitespace()).collect();
    [
        ("plant", names(&[FRICTION_AND_MASS, LOADS])),
        ("controller", names(&["case", FRICTION_AND_MASS, CONTROL])),
    ]
}

/// The paper's scenario, case V (sec. 4, Table 1), as (hierarchical name, value), read from the
/// start values the FMUs declare.
pub fn paper_parameters() -> Result<Vec<(String, ParamValue)>, String> {
    let comps = components();
    let mut params = Vec::new();
    for (elem, vars) in bound() {
        let description = description_of(&comps, elem)?;
        for var in vars {
            let name = format!("{elem}.{var}");
            let (_, v) = description
                .find(var)
                .ok_or_else(|| format!("parameter '{name}': {elem} has no variable '{var}'"))?;
            let start = v
                .start
                .ok_or_else(|| format!("parameter '{name}' has no start value"))?;
            let value = match v.kind {
                Kind::Real { .. } => ParamValue::Real(start),
                // fmpy sets an Enumeration with setInteger(int(value)): bound as an Integer.
                Kind::Integer | Kind::Enumeration { .. } => ParamValue::Integer(start as i32),
                // fmpy reads a bound Boolean as `value != 0.0`, true for any string.
                Kind::Boolean => return Err(format!("parameter '{name}': Booleans are not bound")),
            };
            params.push((name, value));
        }
    }
    // Inputs that no connection drives (plant.m_load, the controller's external reference):
    // bound explicitly at their start values, so that an importer or a container built from the
    // SSP finds a value for every input.
    for comp in &comps {
        for v in &comp.info.description.variables {
            // A Boolean input (the controller's mass_known) keeps the FMU's own start value:
            // fmpy reads a bound Boolean as true whatever its value.
            let boolean = matches!(v.kind, Kind::Boolean);
            if v.causality == Causality::Input && !boolean && !is_connected_input(comp.name, v.name)
            {
                let start = v.start.ok_or_else(|| {
                    format!("input '{}.{}' has no start value", comp.name, v.name)
                })?;
                params.push((format!("{}.{}", comp.name, v.name), ParamValue::Real(start)));
            }
        }
    }
    Ok(params)
}

/// Checks that every bound parameter is a settable variable of its component, of a fitting type.
pub(super) fn check_bindings(
    comps: &[Component],
    params: &[(String, ParamValue)],
) -> Result<(), String> {
    for (name, value) in params {
        let (elem, var) = name
            .split_once('.')
            .ok_or_else(|| format!("parameter '{name}' names no component"))?;
        let (_, v) = description_of(comps, elem)?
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

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_controller::params::{ControlCase, ControllerParams};
    use fmu_plant::model::PlantParams;

    fn bound(params: &[(String, ParamValue)], name: &str) -> ParamValue {
        params
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{name} is not bound"))
            .1
    }

    #[test]
    fn the_binding_is_the_paper_scenario_of_the_defaults() {
        let params = paper_parameters().unwrap();
        check_bindings(&components(), &params).unwrap();
        let (p, c) = (PlantParams::default(), ControllerParams::default());
        assert_eq!(
            bound(&params, "controller.case"),
            ParamValue::Integer(ControlCase::MassEstimator.index() as i32)
        );
        assert_eq!(
            bound(&params, "plant.sigma1"),
            ParamValue::Real(p.lugre.sigma1)
        );
        assert_eq!(
            bound(&params, "plant.load2_time"),
            ParamValue::Real(p.load.steps[1].time)
        );
        assert_eq!(
            bound(&params, "controller.ref_omega"),
            ParamValue::Real(c.ref_omega)
        );
        // Every unconnected input has its value.
        for name in [
            "plant.m_load",
            "controller.x_ref",
            "controller.v_ref",
            "controller.a_ref",
        ] {
            assert_eq!(bound(&params, name), ParamValue::Real(0.0), "{name}");
        }
        assert!(
            params
                .iter()
                .all(|(n, _)| n != "plant.u" && n != "controller.x")
        );
        // Two crates declare Table 1: the controller's nominal plant must be the plant.
        for var in ["sigma0", "sigma1", "sigma2", "Fc", "Fs", "vs", "M0"] {
            assert_eq!(
                bound(&params, &format!("plant.{var}")),
                bound(&params, &format!("controller.{var}")),
                "{var}"
            );
        }
    }
}
