//! The system-level parameter binding of the SSP: the paper's scenario as hierarchical names
//! (`plant.sigma0`, `controller.case`, ...) and values.

use super::system::{Component, description_of};
use model_description::Kind;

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
    use crate::package::ssp::system::components;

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
