//! One sample of a study, as the study driver sends it: the case, the scenario and every
//! parameter of either FMU that differs from its start value.

use crate::master::closed_loop::{Setup, case_value};
use crate::master::importer::{BaseType, Fmu, Value};
use crate::master::noise::MeasurementNoise;
use fmu_controller::params::ControlCase;
use serde::Deserialize;
use std::collections::BTreeMap;

/// A parameter value as JSON carries it; its FMI type comes from the FMU's description.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Scalar {
    Bool(bool),
    Number(f64),
}

/// Noise on the measurements the controller is given, with this sample's own seed.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    pub seed: u64,
    pub sigma_x: f64,
    pub sigma_v: f64,
    pub sigma_a: f64,
}

/// One run of the closed loop and what to measure on it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sample {
    /// The sample's number in its study; rows carry it back.
    pub index: u64,
    /// By number or Roman numeral, as `ControlCase::from_str` reads it.
    pub case: String,
    pub h: f64,
    pub t_end: f64,
    #[serde(default)]
    pub plant: BTreeMap<String, Scalar>,
    #[serde(default)]
    pub controller: BTreeMap<String, Scalar>,
    #[serde(default)]
    pub noise: Option<Noise>,
    /// Times at which to report the IRMS of e.
    #[serde(default)]
    pub irms_at: Vec<f64>,
    /// Relative tolerances to which the settling of M_hat after each mass change is reported.
    #[serde(default)]
    pub settle_tol: Vec<f64>,
}

impl Sample {
    pub fn control_case(&self) -> Result<ControlCase, String> {
        self.case
            .parse()
            .map_err(|e| format!("sample {}: case: {e}", self.index))
    }

    /// The co-simulation set-up of this sample, each value typed by the FMU's variable.
    pub fn setup(&self, plant: &Fmu, controller: &Fmu) -> Result<Setup, String> {
        let case = self.control_case()?;
        let mut setup = Setup::paper(case, self.h);
        setup.t_end = self.t_end;
        setup.plant = typed(plant, "plant", &self.plant)?;
        if self.controller.contains_key("case") {
            return Err(format!(
                "sample {}: the case is given by `case`, not as a controller parameter",
                self.index
            ));
        }
        setup
            .controller
            .extend(typed(controller, "controller", &self.controller)?);
        setup.controller.push(("case".into(), case_value(case)));
        setup.noise = self.noise.map(|n| MeasurementNoise {
            seed: n.seed,
            sigma_x: n.sigma_x,
            sigma_v: n.sigma_v,
            sigma_a: n.sigma_a,
        });
        Ok(setup)
    }
}

/// `values` as FMI values of the variables of `fmu` with those names.
fn typed(
    fmu: &Fmu,
    which: &str,
    values: &BTreeMap<String, Scalar>,
) -> Result<Vec<(String, Value)>, String> {
    values
        .iter()
        .map(|(name, &v)| {
            let (_, base) = fmu
                .variable(name)
                .map_err(|e| format!("{which}.{name}: {e}"))?;
            let value = to_value(base, v).ok_or_else(|| {
                format!("{which}.{name}: {v:?} is not a value of a {base:?} variable")
            })?;
            Ok((name.clone(), value))
        })
        .collect()
}

fn to_value(base: BaseType, v: Scalar) -> Option<Value> {
    match (base, v) {
        (BaseType::Real, Scalar::Number(x)) => Some(Value::Real(x)),
        (BaseType::Integer, Scalar::Number(x))
            if x.fract() == 0.0 && x.abs() <= i32::MAX as f64 =>
        {
            Some(Value::Integer(x as i32))
        }
        (BaseType::Boolean, Scalar::Bool(b)) => Some(Value::Boolean(b)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_reads_from_json_with_defaults() {
        let s: Sample = serde_json::from_str(
            r#"{"index": 3, "case": "IV", "h": 0.001, "t_end": 2.0,
                "plant": {"sigma0": 91234.5, "load1_mass": 0.5}, "irms_at": [1, 2]}"#,
        )
        .unwrap();
        assert_eq!(s.control_case().unwrap(), ControlCase::AdaptiveScaledGain);
        assert_eq!(s.plant["sigma0"], Scalar::Number(91234.5));
        assert!(s.controller.is_empty() && s.noise.is_none() && s.settle_tol.is_empty());
        assert_eq!(s.irms_at, [1.0, 2.0]);
    }

    #[test]
    fn unknown_fields_and_bad_cases_are_refused() {
        let bad = r#"{"index": 0, "case": "V", "h": 0.001, "t_end": 1, "seed": 4}"#;
        let e = serde_json::from_str::<Sample>(bad).unwrap_err().to_string();
        assert!(e.contains("unknown field `seed`"), "{e}");
        let s: Sample =
            serde_json::from_str(r#"{"index": 0, "case": "VII", "h": 0.001, "t_end": 1}"#).unwrap();
        assert!(s.control_case().unwrap_err().starts_with("sample 0: case:"));
    }

    #[test]
    fn values_take_the_type_of_their_variable() {
        assert_eq!(
            to_value(BaseType::Real, Scalar::Number(2.5)),
            Some(Value::Real(2.5))
        );
        assert_eq!(
            to_value(BaseType::Integer, Scalar::Number(3.0)),
            Some(Value::Integer(3))
        );
        assert_eq!(to_value(BaseType::Integer, Scalar::Number(3.5)), None);
        assert_eq!(to_value(BaseType::Integer, Scalar::Number(1e12)), None);
        assert_eq!(to_value(BaseType::Real, Scalar::Bool(true)), None);
        assert_eq!(
            to_value(BaseType::Boolean, Scalar::Bool(true)),
            Some(Value::Boolean(true))
        );
    }
}
