//! One FMI 3.0 instance (co-simulation or model exchange) and the safe-Rust body of its common
//! and co-simulation calls: the shared core (call-order state, times, model) driven by the FMI
//! 3.0 rules and named by FMI 3.0 names. The model-exchange calls are in `me.rs`.

use crate::{Call, state_name};
use fmi2_slave::core::Core;
use fmi2_slave::{Category, Interface, Log, Model, SlaveState, Status};
use model_description::{same_time, time_reached};
use std::ffi::CStr;

pub struct Instance<M: Model> {
    pub(crate) log: Log,
    pub(crate) core: Core<M>,
}

/// What fmi3DoStep reports besides its status.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutcome {
    /// Where the step ended: its end, or its start after fmi3Discard.
    pub last_successful_time: f64,
}

impl<M: Model> Instance<M> {
    /// A new instance of `interface`, every variable at its start value, logging to `log`.
    pub fn new(log: Log, interface: Interface) -> Self {
        let core = Core::new(interface);
        Instance { log, core }
    }

    /// The call-order state (the shared core's; FMI 3.0 names in [`crate::state_name`]).
    pub fn state(&self) -> SlaveState {
        self.core.state
    }

    /// The interface the instance was instantiated for.
    pub fn interface(&self) -> Interface {
        self.core.interface
    }

    pub(crate) fn log_mut(&mut self) -> &mut Log {
        &mut self.log
    }

    /// Refuses `call` (fmi3Error, with the reason in the log) unless the state allows it.
    pub(crate) fn guard(&mut self, call: Call) -> Result<(), Status> {
        let (interface, state) = (self.core.interface, self.core.state);
        let belongs = call.belongs_to(interface);
        if belongs && call.allowed_in(state) {
            return Ok(());
        }
        let why = call.not_offered().filter(|_| state != SlaveState::Fatal);
        Err(match why {
            Some(why) if call.never_offered() => {
                self.fail(format_args!("{}: not supported: {why}", call.c_name()))
            }
            _ if !belongs && state != SlaveState::Fatal => {
                let why = why.map(|w| format!(" ({w})")).unwrap_or_default();
                self.fail(format_args!(
                    "{} is not available in a {} instance{why}",
                    call.c_name(),
                    interface.name()
                ))
            }
            _ => self.fail(format_args!(
                "{} is not allowed in state {}",
                call.c_name(),
                state_name(state)
            )),
        })
    }

    pub(crate) fn fail(&mut self, args: std::fmt::Arguments<'_>) -> Status {
        self.log.error(args);
        Status::Error
    }

    /// The status of a call that succeeded: fmi3Warning if the model warned during it.
    pub(crate) fn finish(&mut self) -> Status {
        self.log.take_worst().min(Status::Warning)
    }

    pub(crate) fn set_fatal(&mut self) {
        self.core.state = SlaveState::Fatal;
    }

    /// A function this FMU does not offer (its row in the call table says why).
    pub fn unsupported(&mut self, call: Call) -> Status {
        match self.guard(call) {
            Err(s) => s,
            Ok(()) => self.fail(format_args!("{}: not supported", call.c_name())),
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&CStr]) -> Status {
        const CALL: Call = Call::SetDebugLogging;
        if let Err(s) = self.guard(CALL) {
            return s;
        }
        // Checked first, applied after: an unknown name changes nothing.
        if let Some(name) = categories.iter().find(|n| Category::from_name(n).is_none()) {
            return self.fail(format_args!(
                "{}: unknown log category {name:?}",
                CALL.c_name()
            ));
        }
        if categories.is_empty() {
            self.log.set_all(on);
        }
        for c in categories.iter().filter_map(|n| Category::from_name(n)) {
            self.log.set(c, on);
        }
        Status::Ok
    }

    /// fmi3EnterInitializationMode: the experiment's times (FMI 3.0 has no setupExperiment),
    /// then Initialization Mode.
    pub fn enter_initialization_mode(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        const CALL: Call = Call::EnterInitializationMode;
        if let Err(s) = self.guard(CALL) {
            return s;
        }
        if !start_time.is_finite() {
            return self.fail(format_args!(
                "{}: startTime = {start_time} is not finite",
                CALL.c_name()
            ));
        }
        if let Some(stop) = stop_time
            && (stop.is_nan() || stop < start_time)
        {
            return self.fail(format_args!(
                "{}: stopTime = {stop} is before startTime = {start_time}",
                CALL.c_name()
            ));
        }
        let core = &mut self.core;
        (core.start_time, core.time, core.last_successful_time) =
            (start_time, start_time, start_time);
        core.stop_time = stop_time;
        core.needs_configure = true;
        core.state = SlaveState::InitializationMode;
        Status::Ok
    }

    /// Validates and builds the model from its parameters if they changed.
    pub(crate) fn configure(&mut self, call: Call) -> Result<(), Status> {
        if !self.core.needs_configure {
            return Ok(());
        }
        let start = self.core.start_time;
        if let Err(msg) = self.core.model.configure(start, &mut self.log) {
            return Err(self.fail(format_args!("{}: {msg}", call.c_name())));
        }
        self.core.needs_configure = false;
        self.core.outputs_stale = true;
        Ok(())
    }

    pub(crate) fn refresh_outputs(&mut self) {
        self.core.refresh(&[]);
    }

    /// fmi3ExitInitializationMode: the parameters validated again (the model may warn here),
    /// no output left non-finite by them, then Step Mode (co-simulation: there is no event
    /// mode) or Event Mode (model exchange, FMI 3.0 section 3.2.1).
    pub fn exit_initialization_mode(&mut self) -> Status {
        const CALL: Call = Call::ExitInitializationMode;
        if let Err(s) = self.guard(CALL) {
            return s;
        }
        self.core.needs_configure = true;
        if let Err(s) = self.configure(CALL) {
            return s;
        }
        self.refresh_outputs();
        let variables = &M::info().description.variables;
        let values = self.core.model.values();
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            let (name, x) = (variables[k].name, values[k]);
            return self.fail(format_args!(
                "{}: '{name}' evaluates to {x} with these parameters and start inputs",
                CALL.c_name()
            ));
        }
        self.core.state = match self.core.interface {
            Interface::CoSimulation => SlaveState::StepComplete,
            Interface::ModelExchange => SlaveState::EventMode,
        };
        self.finish()
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.guard(Call::Terminate) {
            return s;
        }
        self.core.state = SlaveState::Terminated;
        Status::Ok
    }

    /// fmi3Reset: back to Instantiated with every variable at its start value; the logger and
    /// its categories stay.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.guard(Call::Reset) {
            return s;
        }
        self.core = Core::new(self.core.interface);
        Status::Ok
    }

    /// fmi3DoStep from `t` by `h`; never returns early and never asks for event handling or
    /// termination. A step the model cannot complete returns fmi3Discard with the state left at
    /// `t`.
    pub fn do_step(&mut self, t: f64, h: f64) -> (Status, StepOutcome) {
        const CALL: Call = Call::DoStep;
        let at = |time: f64| StepOutcome {
            last_successful_time: time,
        };
        if let Err(s) = self.guard(CALL) {
            return (s, at(self.core.time));
        }
        if let Err(s) = self.check_step(t, h) {
            return (s, at(self.core.time));
        }
        match self.core.model.do_step(t, h, &mut self.log) {
            Ok(()) => {
                self.core.time = t + h;
                self.core.last_successful_time = self.core.time;
                self.core.outputs_stale = true;
                (self.finish(), at(self.core.time))
            }
            Err(msg) => {
                let status = self.core.model.step_failure();
                let what = if status == Status::Discard {
                    "discarded"
                } else {
                    "failed"
                };
                let text = format_args!(
                    "{} from t = {t:?} with h = {h:?} {what}: {msg}",
                    CALL.c_name()
                );
                self.log.status(status, text);
                self.log.take_worst();
                self.core.state = SlaveState::StepFailed;
                (status, at(t))
            }
        }
    }

    /// The communication point is the instance's time (to the project's one time tolerance),
    /// the step positive and finite and not beyond stopTime.
    fn check_step(&mut self, t: f64, h: f64) -> Result<(), Status> {
        let name = Call::DoStep.c_name();
        if !t.is_finite() || !same_time(t, self.core.time) {
            let expected = self.core.time;
            return Err(self.fail(format_args!(
                "{name}: expected currentCommunicationPoint = {expected:?} but was {t:?}"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(self.fail(format_args!(
                "{name}: communicationStepSize = {h:?} must be positive and finite"
            )));
        }
        match self.core.stop_time {
            Some(stop) if !time_reached(stop, t + h) => Err(self.fail(format_args!(
                "{name}: step to {:?} goes beyond stopTime = {stop:?}",
                t + h
            ))),
            _ => Ok(()),
        }
    }

    pub(crate) fn refuse(&mut self, call: Call, why: &str) -> Status {
        self.fail(format_args!("{}: {why}", call.c_name()))
    }
}
