//! fmi3Get/Set of every FMI 3.0 type on an instance: value-reference, type, causality and value
//! guards, then the model's value table; and the independent variable `time`.

use crate::instance::Instance;
use crate::{Call, state_name};
use fmi2_slave::{Model, SlaveState, Status};

/// fmi3Get/Set on an FMI 3.0 instance.
pub trait Values {
    /// fmi3GetXxx of a numeric or Boolean type: `emit(i, value)` receives each value.
    fn get(&mut self, ty: Type, vrs: &[u32], emit: impl FnMut(usize, f64)) -> Status;

    /// fmi3SetXxx of a numeric or Boolean type. All-or-nothing: every value is checked before
    /// any is written, so a refused call leaves the instance as it was.
    fn set(&mut self, ty: Type, vrs: &[u32], value: impl Fn(usize) -> f64) -> Status;

    /// fmi3Get/SetString and Binary: the project's FMUs declare no variable of these types, so
    /// any value reference is refused, naming what it is.
    fn no_values_of(&mut self, call: Call, ty: Type, vrs: &[u32]) -> Status;
}
use model_description::fmi3::{time_value_reference, type_name};
use model_description::{Causality, Kind, Variable};

/// The FMI 3.0 variable types, which name their get and set functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
}

impl Type {
    /// The FMI 3.0 type a declared variable is got and set as: an Enumeration as Int64.
    pub fn of(kind: Kind) -> Type {
        match kind {
            Kind::Real { .. } => Type::Float64,
            Kind::Integer => Type::Int32,
            Kind::Boolean => Type::Boolean,
            Kind::Enumeration { .. } => Type::Int64,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Type::Float32 => "Float32",
            Type::Float64 => "Float64",
            Type::Int8 => "Int8",
            Type::UInt8 => "UInt8",
            Type::Int16 => "Int16",
            Type::UInt16 => "UInt16",
            Type::Int32 => "Int32",
            Type::UInt32 => "UInt32",
            Type::Int64 => "Int64",
            Type::UInt64 => "UInt64",
            Type::Boolean => "Boolean",
            Type::String => "String",
            Type::Binary => "Binary",
        }
    }

    /// (fmi3GetXxx, fmi3SetXxx) of this type.
    pub(crate) const fn calls(self) -> (Call, Call) {
        match self {
            Type::Float32 => (Call::GetFloat32, Call::SetFloat32),
            Type::Float64 => (Call::GetFloat64, Call::SetFloat64),
            Type::Int8 => (Call::GetInt8, Call::SetInt8),
            Type::UInt8 => (Call::GetUInt8, Call::SetUInt8),
            Type::Int16 => (Call::GetInt16, Call::SetInt16),
            Type::UInt16 => (Call::GetUInt16, Call::SetUInt16),
            Type::Int32 => (Call::GetInt32, Call::SetInt32),
            Type::UInt32 => (Call::GetUInt32, Call::SetUInt32),
            Type::Int64 => (Call::GetInt64, Call::SetInt64),
            Type::UInt64 => (Call::GetUInt64, Call::SetUInt64),
            Type::Boolean => (Call::GetBoolean, Call::SetBoolean),
            Type::String => (Call::GetString, Call::SetString),
            Type::Binary => (Call::GetBinary, Call::SetBinary),
        }
    }
}

/// What a value reference names: a declared variable, or the independent variable `time`.
#[derive(Clone, Copy)]
enum Target {
    Declared(&'static Variable),
    Time,
}

/// Checks one value reference of a get/set call: known, of the call's type.
fn lookup<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    ty: Type,
    vr: u32,
) -> Result<Target, Status> {
    let md = &M::info().description;
    let (target, name, declared) = match md.variable(vr) {
        Some(var) => (Target::Declared(var), var.name, Type::of(var.kind)),
        None if vr == time_value_reference(md) => (Target::Time, "time", Type::Float64),
        None => {
            return Err(inst.fail(format_args!(
                "{}: unknown value reference {vr}",
                call.c_name()
            )));
        }
    };
    if declared != ty {
        let shown = match target {
            Target::Declared(var) => type_name(var.kind),
            Target::Time => "Float64",
        };
        return Err(inst.fail(format_args!(
            "{}: value reference {vr} ('{name}') is of type {shown}, not {}",
            call.c_name(),
            ty.name()
        )));
    }
    Ok(target)
}

impl<M: Model> Values for Instance<M> {
    /// fmi3GetXxx of a numeric or Boolean type: `emit(i, value)` receives each value.
    fn get(&mut self, ty: Type, vrs: &[u32], mut emit: impl FnMut(usize, f64)) -> Status {
        let call = ty.calls().0;
        if let Err(s) = self.guard(call) {
            return s;
        }
        for &vr in vrs {
            if let Err(s) = lookup(self, call, ty, vr) {
                return s;
            }
        }
        if self.state() == SlaveState::InitializationMode
            && let Err(s) = self.configure(call)
        {
            return s;
        }
        if !vrs.is_empty() {
            self.core_mut().refresh(vrs);
        }
        let (values, time) = (self.model().values(), self.time());
        let value = |vr: u32| values.get(vr as usize).copied().unwrap_or(time);
        // A non-finite value is never handed out: the inputs or the state are outside what the
        // model can evaluate, and the master must hear it.
        if let Some(&vr) = vrs.iter().find(|&&vr| !value(vr).is_finite()) {
            let x = value(vr);
            let name = M::info().description.variables[vr as usize].name;
            return self.fail(format_args!(
                "{}: '{name}' evaluates to {x} with the current inputs and state",
                call.c_name()
            ));
        }
        for (i, &vr) in vrs.iter().enumerate() {
            emit(i, value(vr));
        }
        self.finish()
    }

    /// fmi3SetXxx of a numeric or Boolean type. All-or-nothing: every value is checked before
    /// any is written, so a refused call leaves the instance as it was.
    fn set(&mut self, ty: Type, vrs: &[u32], value: impl Fn(usize) -> f64) -> Status {
        let call = ty.calls().1;
        if let Err(s) = self.guard(call) {
            return s;
        }
        let mut parameter_changed = false;
        for (i, &vr) in vrs.iter().enumerate() {
            let var = match lookup(self, call, ty, vr) {
                Ok(Target::Declared(var)) => var,
                Ok(Target::Time) => {
                    return self.fail(format_args!(
                        "{}: cannot set 'time' (vr {vr}): it is the independent variable",
                        call.c_name()
                    ));
                }
                Err(s) => return s,
            };
            // Parameters and inputs before and during initialization; inputs and tunable
            // parameters after it (Step Mode, Event Mode, Continuous-Time Mode).
            let after_init = matches!(
                self.state(),
                SlaveState::StepComplete | SlaveState::EventMode | SlaveState::ContinuousTimeMode
            );
            if let Err(why) = fmi2_slave::settable(var, after_init) {
                return self.fail(format_args!(
                    "{}: cannot set '{}' (vr {vr}) in {}: {why}",
                    call.c_name(),
                    var.name,
                    state_name(self.state())
                ));
            }
            let x = value(i);
            if let Err(why) = fmi2_slave::check_value(&M::info().description, var, x) {
                return self.fail(format_args!(
                    "{}: refused '{}' = {x}: {why}",
                    call.c_name(),
                    var.name
                ));
            }
            parameter_changed |= var.causality == Causality::Parameter;
        }
        let core = self.core_mut();
        let values = core.model.values_mut();
        for (i, &vr) in vrs.iter().enumerate() {
            values[vr as usize] = value(i);
        }
        core.needs_configure |= parameter_changed;
        core.outputs_stale |= !vrs.is_empty();
        Status::Ok
    }

    /// fmi3Get/SetString and Binary: the project's FMUs declare no variable of these types, so
    /// any value reference is refused, naming what it is.
    fn no_values_of(&mut self, call: Call, ty: Type, vrs: &[u32]) -> Status {
        if let Err(s) = self.guard(call) {
            return s;
        }
        match vrs.first() {
            Some(&vr) => lookup(self, call, ty, vr).err().unwrap_or(Status::Error),
            None => Status::Ok,
        }
    }
}
