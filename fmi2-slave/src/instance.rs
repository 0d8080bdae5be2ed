//! One FMU instance and the safe-Rust body of every FMI call: call order, value-reference,
//! type, causality and value guards, then the model.

use crate::core::Core;
use crate::logger::Category;
use crate::{Call, Log, Model, SlaveState, Status};
use model_description::{Causality, Kind, ModelDescription, Variable};
use std::ffi::CStr;

/// The base type a get/set call works on (which fmi2Get/SetXxx it is).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }

    fn matches(self, kind: Kind) -> bool {
        kind.base_type() == self.name()
    }
}

/// A communication point matches the instance's time if it is equal up to rounding of a sum of
/// steps: masters compute t_k by repeated addition or by multiplication, which differ by ulps.
fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

pub struct Instance<M: Model> {
    pub(crate) log: Log,
    pub(crate) core: Core<M>,
}

impl<M: Model> Instance<M> {
    pub fn new(log: Log) -> Self {
        Instance {
            log,
            core: Core::new(),
        }
    }

    pub fn state(&self) -> SlaveState {
        self.core.state
    }

    pub fn time(&self) -> f64 {
        self.core.time
    }

    pub fn model(&self) -> &M {
        &self.core.model
    }

    pub fn log_mut(&mut self) -> &mut Log {
        &mut self.log
    }

    /// Refuses `call` (fmi2Error, with the reason in the log) unless the state allows it.
    fn guard(&mut self, call: Call, name: &str) -> Result<(), Status> {
        if call.allowed_in(self.core.state) {
            Ok(())
        } else {
            self.log.error(format_args!(
                "{name} is not allowed in state {}",
                self.core.state.name()
            ));
            Err(Status::Error)
        }
    }

    fn fail(&mut self, args: std::fmt::Arguments<'_>) -> Status {
        self.log.error(args);
        Status::Error
    }

    /// The status of a call that succeeded: fmi2Warning if the model warned during it.
    fn finish(&mut self) -> Status {
        self.log.take_worst().min(Status::Warning)
    }

    /// The instance after a panic inside the FMU: only fmi2FreeInstance is left.
    pub(crate) fn set_fatal(&mut self) {
        self.core.state = SlaveState::Fatal;
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&CStr]) -> Status {
        if let Err(s) = self.guard(Call::SetDebugLogging, "fmi2SetDebugLogging") {
            return s;
        }
        let mut parsed = [Category::All; Category::ALL.len()];
        if categories.len() > parsed.len() * 4 {
            return self.fail(format_args!(
                "fmi2SetDebugLogging: {} categories given, only {} exist",
                categories.len(),
                Category::ALL.len()
            ));
        }
        let mut n = 0;
        for name in categories {
            match Category::from_name(name) {
                Some(c) => {
                    if !parsed[..n].contains(&c) {
                        parsed[n] = c;
                        n += 1;
                    }
                }
                None => {
                    return self.fail(format_args!(
                        "fmi2SetDebugLogging: unknown log category {name:?}"
                    ));
                }
            }
        }
        if categories.is_empty() {
            self.log.set_all(on);
        } else {
            for &c in &parsed[..n] {
                self.log.set(c, on);
            }
        }
        Status::Ok
    }

    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        if let Err(s) = self.guard(Call::SetupExperiment, "fmi2SetupExperiment") {
            return s;
        }
        if !start_time.is_finite() {
            return self.fail(format_args!(
                "fmi2SetupExperiment: startTime = {start_time} is not finite"
            ));
        }
        if let Some(stop) = stop_time
            && (stop.is_nan() || stop < start_time)
        {
            return self.fail(format_args!(
                "fmi2SetupExperiment: stopTime = {stop} is before startTime = {start_time}"
            ));
        }
        self.core.start_time = start_time;
        self.core.time = start_time;
        self.core.last_successful_time = start_time;
        self.core.stop_time = stop_time;
        self.core.needs_configure = true;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.guard(Call::EnterInitializationMode, "fmi2EnterInitializationMode") {
            return s;
        }
        self.core.state = SlaveState::InitializationMode;
        Status::Ok
    }

    /// Validates and builds the model from its parameters if they changed.
    fn configure(&mut self, call: &str) -> Result<(), Status> {
        if self.core.needs_configure {
            if let Err(msg) = self
                .core
                .model
                .configure(self.core.start_time, &mut self.log)
            {
                self.log.error(format_args!("{call}: {msg}"));
                return Err(Status::Error);
            }
            self.core.needs_configure = false;
            self.core.outputs_stale = true;
        }
        Ok(())
    }

    fn refresh_outputs(&mut self) {
        if self.core.outputs_stale {
            self.core.model.update_outputs(self.core.time);
            self.core.outputs_stale = false;
        }
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        const CALL: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.guard(Call::ExitInitializationMode, CALL) {
            return s;
        }
        // Re-validate even if nothing changed since a get: the model may warn here.
        self.core.needs_configure = true;
        if let Err(s) = self.configure(CALL) {
            return s;
        }
        self.refresh_outputs();
        // Parameters that pass every check but leave an output infinite or NaN at the start
        // (an initial velocity of 1e308 m/s, say) are refused here, naming it, rather than at
        // the first fmi2GetReal; the instance stays in initialization mode.
        let info = M::info();
        if let Some((var, x)) = info
            .description
            .variables
            .iter()
            .zip(self.core.model.values())
            .find(|(_, x)| !x.is_finite())
            .map(|(v, &x)| (v, x))
        {
            return self.fail(format_args!(
                "{CALL}: '{}' evaluates to {x} with these parameters and start inputs",
                var.name
            ));
        }
        self.core.state = SlaveState::StepComplete;
        self.finish()
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.guard(Call::Terminate, "fmi2Terminate") {
            return s;
        }
        self.core.state = SlaveState::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.guard(Call::Reset, "fmi2Reset") {
            return s;
        }
        let log = std::mem::replace(&mut self.log, Log::silent());
        *self = Instance::new(log);
        Status::Ok
    }

    /// Checks every value reference of a get/set call: known, of the right base type.
    fn lookup(&mut self, call: &str, ty: BaseType, vr: u32) -> Result<&'static Variable, Status> {
        let info = M::info();
        let Some(var) = info.description.variable(vr) else {
            self.log
                .error(format_args!("{call}: unknown value reference {vr}"));
            return Err(Status::Error);
        };
        if !ty.matches(var.kind) {
            self.log.error(format_args!(
                "{call}: value reference {vr} ('{}') is of type {}, not {}",
                var.name,
                var.kind.base_type(),
                ty.name()
            ));
            return Err(Status::Error);
        }
        Ok(var)
    }

    /// fmi2GetReal/Integer/Boolean: `emit(i, value)` receives each value.
    pub fn get(&mut self, ty: BaseType, vrs: &[u32], mut emit: impl FnMut(usize, f64)) -> Status {
        let call = get_name(ty);
        if let Err(s) = self.guard(Call::Get, call) {
            return s;
        }
        for &vr in vrs {
            if let Err(s) = self.lookup(call, ty, vr) {
                return s;
            }
        }
        if self.core.state == SlaveState::InitializationMode
            && let Err(s) = self.configure(call)
        {
            return s;
        }
        if !vrs.is_empty() {
            self.refresh_outputs();
        }
        let values = self.core.model.values();
        // A non-finite value is never handed out: the inputs or the state are outside what the
        // model can evaluate (a total mass of 0, say), and the master must hear it.
        if let Some(&vr) = vrs.iter().find(|&&vr| !values[vr as usize].is_finite()) {
            let x = values[vr as usize];
            let name = M::info().description.variables[vr as usize].name;
            return self.fail(format_args!(
                "{call}: '{name}' evaluates to {x} with the current inputs and state"
            ));
        }
        for (i, &vr) in vrs.iter().enumerate() {
            emit(i, values[vr as usize]);
        }
        self.finish()
    }

    /// fmi2SetReal/Integer/Boolean. All-or-nothing: every value is checked before any is
    /// written, so a refused call leaves the instance as it was.
    pub fn set(&mut self, ty: BaseType, vrs: &[u32], value: impl Fn(usize) -> f64) -> Status {
        let call = set_name(ty);
        if let Err(s) = self.guard(Call::Set, call) {
            return s;
        }
        let mut parameter_changed = false;
        for (i, &vr) in vrs.iter().enumerate() {
            let var = match self.lookup(call, ty, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(why) = self.settable(var) {
                return self.fail(format_args!(
                    "{call}: cannot set '{}' (vr {vr}): {why}",
                    var.name
                ));
            }
            let x = value(i);
            if let Err(why) = check_value(&M::info().description, var, x) {
                return self.fail(format_args!("{call}: refused '{}' = {x}: {why}", var.name));
            }
            parameter_changed |= var.causality == Causality::Parameter;
        }
        let values = self.core.model.values_mut();
        for (i, &vr) in vrs.iter().enumerate() {
            values[vr as usize] = value(i);
        }
        self.core.needs_configure |= parameter_changed;
        self.core.outputs_stale |= !vrs.is_empty();
        Status::Ok
    }

    fn settable(&self, var: &Variable) -> Result<(), &'static str> {
        if !var.is_settable() {
            return Err(match var.causality {
                Causality::Output => "it is an output",
                Causality::CalculatedParameter => "it is a calculated parameter",
                Causality::Independent => "it is the independent variable",
                _ => "it is not a parameter or an input",
            });
        }
        let after_init = self.core.state == SlaveState::StepComplete;
        if after_init
            && var.causality == Causality::Parameter
            && var.variability != model_description::Variability::Tunable
        {
            return Err("a fixed parameter cannot change after initialization");
        }
        Ok(())
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> Status {
        if let Err(s) = self.guard(Call::Get, "fmi2GetString") {
            return s;
        }
        self.no_strings("fmi2GetString", vrs)
    }

    pub fn set_string(&mut self, vrs: &[u32]) -> Status {
        if let Err(s) = self.guard(Call::Set, "fmi2SetString") {
            return s;
        }
        self.no_strings("fmi2SetString", vrs)
    }

    /// This project's FMUs declare no String variable, so any value reference is a wrong one.
    fn no_strings(&mut self, call: &str, vrs: &[u32]) -> Status {
        match vrs.first() {
            Some(&vr) => self
                .lookup(call, BaseType::String, vr)
                .err()
                .unwrap_or(Status::Error),
            None => Status::Ok,
        }
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const CALL: &str = "fmi2DoStep";
        if let Err(s) = self.guard(Call::DoStep, CALL) {
            return s;
        }
        if !t.is_finite() || !same_time(t, self.core.time) {
            let expected = self.core.time;
            return self.fail(format_args!(
                "{CALL}: expected currentCommunicationPoint = {expected:?} but was {t:?}"
            ));
        }
        if h.is_nan() || h <= 0.0 || h.is_infinite() {
            return self.fail(format_args!(
                "{CALL}: communicationStepSize = {h:?} must be positive and finite"
            ));
        }
        if let Some(stop) = self.core.stop_time
            && t + h > stop
            && !same_time(t + h, stop)
        {
            return self.fail(format_args!(
                "{CALL}: step to {:?} goes beyond stopTime = {stop:?}",
                t + h
            ));
        }
        match self.core.model.do_step(t, h, &mut self.log) {
            Ok(()) => {
                self.core.time = t + h;
                self.core.last_successful_time = self.core.time;
                self.core.outputs_stale = true;
                self.finish()
            }
            Err(msg) => {
                self.log.status(
                    Status::Discard,
                    format_args!("{CALL} from t = {t:?} with h = {h:?} discarded: {msg}"),
                );
                self.log.take_worst();
                self.core.state = SlaveState::StepFailed;
                Status::Discard
            }
        }
    }

    /// fmi2GetRealStatus: only fmi2LastSuccessfulTime has a value in a synchronous slave.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        self.guard(Call::GetStatus, "fmi2GetRealStatus")?;
        Ok(self.core.last_successful_time)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): this slave never asks to end the simulation.
    pub fn terminated_status(&mut self) -> Result<bool, Status> {
        self.guard(Call::GetStatus, "fmi2GetBooleanStatus")?;
        Ok(false)
    }

    /// A status query that has no value here (asynchronous steps are not supported).
    pub fn status_unavailable(&mut self, call: &str, kind: &str) -> Status {
        if let Err(s) = self.guard(Call::GetStatus, call) {
            return s;
        }
        self.log.status(
            Status::Discard,
            format_args!(
                "{call}: status kind {kind} is not provided: doStep never returns fmi2Pending"
            ),
        );
        self.log.take_worst();
        Status::Discard
    }

    /// fmi2GetFMUstate: a snapshot of everything but the logger.
    pub(crate) fn save_state(&mut self) -> Result<Core<M>, Status> {
        self.guard(Call::GetFmuState, "fmi2GetFMUstate")?;
        Ok(self.core.clone())
    }

    /// fmi2SetFMUstate: back to a snapshot, including its call-order state.
    pub(crate) fn restore_state(&mut self, core: &Core<M>) -> Status {
        if let Err(s) = self.guard(Call::SetFmuState, "fmi2SetFMUstate") {
            return s;
        }
        self.core.clone_from(core);
        Status::Ok
    }

    /// The serialized form of a snapshot (fmi2SerializedFMUstateSize / fmi2SerializeFMUstate).
    pub(crate) fn serialize_state(
        &mut self,
        call: &str,
        core: &Core<M>,
    ) -> Result<Vec<u8>, Status> {
        self.guard(Call::SerializeFmuState, call)?;
        Ok(crate::snapshot::serialize(core))
    }

    /// fmi2DeSerializeFMUstate: a snapshot from bytes, refused with the reason if they are not
    /// a state of this model and build.
    pub(crate) fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Core<M>, Status> {
        const CALL: &str = "fmi2DeSerializeFMUstate";
        self.guard(Call::DeSerializeFmuState, CALL)?;
        crate::snapshot::deserialize::<M>(bytes).map_err(|e| {
            self.log.error(format_args!("{CALL}: refused: {e}"));
            Status::Error
        })
    }

    /// Logs an error of `call` and answers fmi2Error.
    pub(crate) fn refuse(&mut self, call: &str, why: &str) -> Status {
        self.fail(format_args!("{call}: {why}"))
    }

    /// A capability this FMU does not declare: refused with a log line.
    pub fn unsupported(&mut self, call: &str, capability: &str) -> Status {
        if self.core.state == SlaveState::Fatal {
            return self.fail(format_args!("{call} is not allowed in state Fatal"));
        }
        self.fail(format_args!(
            "{call}: not supported ({capability} is false in modelDescription.xml)"
        ))
    }
}

fn get_name(ty: BaseType) -> &'static str {
    match ty {
        BaseType::Real => "fmi2GetReal",
        BaseType::Integer => "fmi2GetInteger",
        BaseType::Boolean => "fmi2GetBoolean",
        BaseType::String => "fmi2GetString",
    }
}

fn set_name(ty: BaseType) -> &'static str {
    match ty {
        BaseType::Real => "fmi2SetReal",
        BaseType::Integer => "fmi2SetInteger",
        BaseType::Boolean => "fmi2SetBoolean",
        BaseType::String => "fmi2SetString",
    }
}

/// The value rules of a variable: finite, within declared bounds, an enumeration item.
fn check_value(md: &ModelDescription, var: &Variable, x: f64) -> Result<(), String> {
    if !x.is_finite() {
        return Err("not a finite number".into());
    }
    if let Some(lo) = var.min
        && x < lo
    {
        return Err(format!("below min = {lo}"));
    }
    if let Some(hi) = var.max
        && x > hi
    {
        return Err(format!("above max = {hi}"));
    }
    if let Kind::Enumeration { type_name } = var.kind {
        let items = md
            .enumerations
            .iter()
            .find(|e| e.name == type_name)
            .map_or(0, |e| e.items.len());
        if x < 1.0 || x > items as f64 {
            return Err(format!("not an item of {type_name} (1 to {items})"));
        }
    }
    Ok(())
}
