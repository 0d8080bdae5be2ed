//! The FMUs reached through the `fmi` importer (which unpacks the archive, reads the model
//! description and binds the library): an imported FMU with its variables by name, and its
//! instances as [`super::Slave`]s.

use fmi::EventFlags;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS, ModelExchange};
use fmi::fmi2::schema::ScalarVariableElement;
use fmi::traits::FmiImport;
use std::collections::HashMap;
use std::path::Path;

/// The FMI base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
}

/// A parameter value to set before initialization.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// An imported FMU (archive unpacked once), from which instances are made.
pub struct Fmu {
    import: Fmi2Import,
    variables: HashMap<String, (u32, BaseType)>,
}

impl Fmu {
    pub fn load(path: &Path) -> Result<Fmu, String> {
        let import = fmi::import::from_path::<Fmi2Import>(path)
            .map_err(|e| format!("cannot import {}: {e}", path.display()))?;
        let variables = import
            .model_description()
            .model_variables
            .variables
            .iter()
            .filter_map(|v| {
                let ty = match v.elem {
                    ScalarVariableElement::Real(_) => BaseType::Real,
                    ScalarVariableElement::Integer(_) | ScalarVariableElement::Enumeration => {
                        BaseType::Integer
                    }
                    ScalarVariableElement::Boolean(_) => BaseType::Boolean,
                    ScalarVariableElement::String => return None,
                };
                Some((v.name.clone(), (v.value_reference, ty)))
            })
            .collect();
        Ok(Fmu { import, variables })
    }

    /// The value reference and type of the variable `name`.
    pub fn variable(&self, name: &str) -> Result<(u32, BaseType), String> {
        self.variables
            .get(name)
            .copied()
            .ok_or_else(|| format!("the FMU has no variable '{name}'"))
    }

    /// The value references of Real variables, in order.
    pub fn reals(&self, names: &[&str]) -> Result<Vec<u32>, String> {
        names
            .iter()
            .map(|n| match self.variable(n)? {
                (vr, BaseType::Real) => Ok(vr),
                _ => Err(format!("'{n}' is not a Real")),
            })
            .collect()
    }

    /// A new instance, initialized at t = 0 with `params` set before initialization.
    pub fn start(&self, name: &str, params: &[(String, Value)]) -> Result<Instance, String> {
        let mut inst = self
            .import
            .instantiate_cs(name, false, false)
            .map_err(|e| format!("{name}: instantiate: {e}"))?;
        inst.setup_experiment(None, 0.0, None)
            .map_err(|e| format!("{name}: setupExperiment: {e}"))?;
        for (pname, value) in params {
            let (vr, ty) = self.variable(pname)?;
            let r = match (value, ty) {
                (Value::Real(x), BaseType::Real) => inst.set_real(&[vr], &[*x]),
                (Value::Integer(i), BaseType::Integer) => inst.set_integer(&[vr], &[*i]),
                (Value::Boolean(b), BaseType::Boolean) => inst.set_boolean(&[vr], &[i32::from(*b)]),
                (v, t) => return Err(format!("{name}: '{pname}' is a {t:?}, not {v:?}")),
            };
            r.map_err(|e| format!("{name}: setting {pname} = {value:?}: {e}"))?;
        }
        inst.enter_initialization_mode()
            .map_err(|e| format!("{name}: enterInitializationMode: {e}"))?;
        inst.exit_initialization_mode()
            .map_err(|e| format!("{name}: exitInitializationMode: {e}"))?;
        Ok(Instance {
            name: name.to_owned(),
            inst,
        })
    }
}

impl Fmu {
    /// Whether the description offers model exchange.
    pub fn has_model_exchange(&self) -> bool {
        self.import.model_description().model_exchange.is_some()
    }

    /// One model-exchange lifetime at the default parameters, as an importer's solver drives
    /// it: instantiated, initialized at t = 0, the event iteration, then `steps` integrator
    /// steps of explicit Euler at `h` (fmi2SetTime, fmi2SetContinuousStates,
    /// fmi2GetDerivatives, fmi2CompletedIntegratorStep), freed on return. Answers the states
    /// at the end.
    pub fn model_exchange_run(&self, name: &str, steps: usize, h: f64) -> Result<Vec<f64>, String> {
        let err = |call: &'static str| failed::<fmi::fmi2::Fmi2Error>(name, call);
        let mut inst = self
            .import
            .instantiate_me(name, false, false)
            .map_err(failed::<fmi::Error>(name, "instantiate (model exchange)"))?;
        inst.setup_experiment(None, 0.0, None)
            .map_err(err("setupExperiment"))?;
        inst.enter_initialization_mode()
            .map_err(err("enterInitializationMode"))?;
        inst.exit_initialization_mode()
            .map_err(err("exitInitializationMode"))?;
        let mut flags = EventFlags::default();
        inst.new_discrete_states(&mut flags)
            .map_err(err("newDiscreteStates"))?;
        inst.enter_continuous_time_mode()
            .map_err(err("enterContinuousTimeMode"))?;
        let nx = self.import.model_description().num_states();
        let (mut x, mut dx) = (vec![0.0; nx], vec![0.0; nx]);
        inst.get_continuous_states(&mut x)
            .map_err(err("getContinuousStates"))?;
        let (mut enter, mut terminate) = (false, false);
        for k in 0..steps {
            inst.get_derivatives(&mut dx)
                .map_err(err("getDerivatives"))?;
            for (xi, di) in x.iter_mut().zip(&dx) {
                *xi += h * di;
            }
            inst.set_time((k + 1) as f64 * h).map_err(err("setTime"))?;
            inst.set_continuous_states(&x)
                .map_err(err("setContinuousStates"))?;
            inst.completed_integrator_step(true, &mut enter, &mut terminate)
                .map_err(err("completedIntegratorStep"))?;
            if enter || terminate {
                return Err(format!(
                    "{name}: an event asked for at t = {}",
                    (k + 1) as f64 * h
                ));
            }
        }
        Ok(x)
    }
}

/// The message of a failed call of instance `name`.
fn failed<'a, E: std::fmt::Display>(
    name: &'a str,
    call: &'static str,
) -> impl Fn(E) -> String + 'a {
    move |e| format!("{name}: {call}: {e}")
}

/// A running instance.
pub struct Instance {
    name: String,
    inst: InstanceCS,
}

impl super::Slave for Instance {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        self.inst
            .get_real(vrs, out)
            .map(|_| ())
            .map_err(|e| format!("{}: getReal: {e}", self.name))
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        self.inst
            .set_real(vrs, values)
            .map(|_| ())
            .map_err(|e| format!("{}: setReal: {e}", self.name))
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.inst
            .do_step(t, h, true)
            .map(|_| ())
            .map_err(|e| format!("{}: doStep at t = {t}: {e}", self.name))
    }
}
