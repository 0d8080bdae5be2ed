//! One FMU instance and the safe-Rust body of every FMI call: call order, value-reference,
//! type, causality and value guards, then the model.

use crate::core::Core;
use crate::logger::Category;
use crate::{Call, Interface, Log, Model, SlaveState, Status};
use std::ffi::CStr;

// A communication point matches the instance's time, and a step reaches stopTime, by the one
// rule for times of every FMU of the project (model_description::time): masters compute t_k by
// repeated addition or by multiplication, which differ by ulps.
use model_description::{same_time, time_reached};

pub struct Instance<M: Model> {
    pub(crate) log: Log,
    pub(crate) core: Core<M>,
}

impl<M: Model> Instance<M> {
    pub fn new(log: Log, interface: Interface) -> Self {
        Instance {
            log,
            core: Core::new(interface),
        }
    }

    pub fn interface(&self) -> Interface {
        self.core.interface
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
    #[inline]
    pub(crate) fn guard(&mut self, call: Call) -> Result<(), Status> {
        if call.belongs_to(self.core.interface) && call.allowed_in(self.core.state) {
            return Ok(());
        }
        self.refuse_out_of_order(call)
    }

    /// [`Instance::guard`]'s refusal, with its reason in the log (kept out of the checks that
    /// every call makes).
    #[cold]
    #[inline(never)]
    fn refuse_out_of_order(&mut self, call: Call) -> Result<(), Status> {
        let interface = self.core.interface;
        if !call.belongs_to(interface) {
            self.log.error(format_args!(
                "{} is not a {} function: this instance was instantiated for {}",
                call.c_name(),
                match interface {
                    Interface::CoSimulation => Interface::ModelExchange.name(),
                    Interface::ModelExchange => Interface::CoSimulation.name(),
                },
                interface.name()
            ));
            return Err(Status::Error);
        }
        if call.allowed_in(self.core.state) {
            Ok(())
        } else {
            self.log.error(format_args!(
                "{} is not allowed in state {}",
                call.c_name(),
                self.core.state.name()
            ));
            Err(Status::Error)
        }
    }

    pub(crate) fn fail(&mut self, args: std::fmt::Arguments<'_>) -> Status {
        self.log.error(args);
        Status::Error
    }

    /// The status of a call that succeeded: fmi2Warning if the model warned during it.
    pub(crate) fn finish(&mut self) -> Status {
        self.log.take_worst().min(Status::Warning)
    }

    /// The instance after a panic inside the FMU: only fmi2FreeInstance is left.
    pub(crate) fn set_fatal(&mut self) {
        self.core.state = SlaveState::Fatal;
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&CStr]) -> Status {
        if let Err(s) = self.guard(Call::SetDebugLogging) {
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
        if let Err(s) = self.guard(Call::SetupExperiment) {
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
        if let Err(s) = self.guard(Call::EnterInitializationMode) {
            return s;
        }
        self.core.state = SlaveState::InitializationMode;
        Status::Ok
    }

    /// Validates and builds the model from its parameters if they changed.
    pub(crate) fn configure(&mut self, call: &str) -> Result<(), Status> {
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

    pub(crate) fn refresh_outputs(&mut self) {
        self.core.refresh(&[]);
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        const CALL: &str = Call::ExitInitializationMode.c_name();
        if let Err(s) = self.guard(Call::ExitInitializationMode) {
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
        self.core.state = match self.core.interface {
            Interface::CoSimulation => SlaveState::StepComplete,
            // Model exchange leaves initialization into event mode (FMI 2.0 section 3.2.3).
            Interface::ModelExchange => SlaveState::EventMode,
        };
        self.finish()
    }

    /// fmi2ExitInitializationMode of a model-exchange instance: as for co-simulation, then the
    /// first stretch of the continuous-time system begins at the start time.
    pub fn exit_initialization_mode_me(&mut self) -> Status
    where
        M: crate::ModelExchange,
    {
        let status = self.exit_initialization_mode();
        if status <= Status::Warning {
            self.core.begin_first_stretch();
        }
        status
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.guard(Call::Terminate) {
            return s;
        }
        self.core.state = SlaveState::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.guard(Call::Reset) {
            return s;
        }
        let log = std::mem::replace(&mut self.log, Log::silent());
        *self = Instance::new(log, self.core.interface);
        Status::Ok
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const CALL: &str = Call::DoStep.c_name();
        if let Err(s) = self.guard(Call::DoStep) {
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
            && !time_reached(stop, t + h)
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
                let status = self.core.model.step_failure();
                let what = if status == Status::Discard {
                    "discarded"
                } else {
                    "failed"
                };
                self.log.status(
                    status,
                    format_args!("{CALL} from t = {t:?} with h = {h:?} {what}: {msg}"),
                );
                self.log.take_worst();
                self.core.state = SlaveState::StepFailed;
                status
            }
        }
    }

    /// fmi2GetRealStatus: only fmi2LastSuccessfulTime has a value in a synchronous slave.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        self.guard(Call::GetRealStatus)?;
        Ok(self.core.last_successful_time)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): this slave never asks to end the simulation.
    pub fn terminated_status(&mut self) -> Result<bool, Status> {
        self.guard(Call::GetBooleanStatus)?;
        Ok(false)
    }

    /// A status query that has no value here (asynchronous steps are not supported).
    pub fn status_unavailable(&mut self, call: Call, kind: &str) -> Status {
        if let Err(s) = self.guard(call) {
            return s;
        }
        self.log.status(
            Status::Discard,
            format_args!(
                "{}: status kind {kind} is not provided: doStep never returns fmi2Pending",
                call.c_name()
            ),
        );
        self.log.take_worst();
        Status::Discard
    }

    /// fmi2GetFMUstate: a snapshot of everything but the logger.
    pub(crate) fn save_state(&mut self) -> Result<Core<M>, Status> {
        self.guard(Call::GetFMUstate)?;
        Ok(self.core.clone())
    }

    /// fmi2SetFMUstate: back to a snapshot, including its call-order state.
    pub(crate) fn restore_state(&mut self, core: &Core<M>) -> Status {
        if let Err(s) = self.guard(Call::SetFMUstate) {
            return s;
        }
        if core.interface != self.core.interface {
            return self.fail(format_args!(
                "{}: refused: the state is of a {} instance, this one is {}",
                Call::SetFMUstate.c_name(),
                core.interface.name(),
                self.core.interface.name()
            ));
        }
        self.core.clone_from(core);
        Status::Ok
    }

    /// The serialized form of a snapshot (fmi2SerializedFMUstateSize / fmi2SerializeFMUstate).
    pub(crate) fn serialize_state(
        &mut self,
        call: Call,
        core: &Core<M>,
    ) -> Result<Vec<u8>, Status> {
        self.guard(call)?;
        Ok(crate::snapshot::serialize(core))
    }

    /// fmi2DeSerializeFMUstate: a snapshot from bytes, refused with the reason if they are not
    /// a state of this model and build.
    pub(crate) fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Core<M>, Status> {
        const CALL: Call = Call::DeSerializeFMUstate;
        self.guard(CALL)?;
        crate::snapshot::deserialize::<M>(bytes).map_err(|e| {
            self.log
                .error(format_args!("{}: refused: {e}", CALL.c_name()));
            Status::Error
        })
    }

    /// Logs an error of `call` and answers fmi2Error.
    pub(crate) fn refuse(&mut self, call: Call, why: &str) -> Status {
        self.fail(format_args!("{}: {why}", call.c_name()))
    }

    /// A capability this FMU does not declare: refused with a log line (saying that the state
    /// is wrong, if it is, as for every call).
    pub fn unsupported(&mut self, call: Call, capability: &str) -> Status {
        if let Err(s) = self.guard(call) {
            return s;
        }
        self.fail(format_args!(
            "{}: not supported ({capability} is false in modelDescription.xml)",
            call.c_name()
        ))
    }
}
