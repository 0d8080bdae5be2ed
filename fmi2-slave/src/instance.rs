//! One FMU instance and the safe-Rust body of its calls: call order, argument and value guards,
//! then the model. What the standards share is written once here, generic over the
//! [`Standard`] whose call table and names it uses (FMI 2.0's [`Fmi2`] or fmi3-slave's FMI 3.0
//! one); what only FMI 2.0 has follows, in `impl Instance<M>`.

use crate::core::Core;
use crate::logger::Category;
use crate::standard::Standard;
use crate::{Call, Fmi2, Interface, Log, Model, SlaveState, Status};
use std::ffi::CStr;
use std::marker::PhantomData;

// A communication point matches the instance's time, and a step reaches stopTime, by the one
// rule for times of every FMU of the project (model_description::time): masters compute t_k by
// repeated addition or by multiplication, which differ by ulps.
use model_description::{same_time, time_reached};

pub struct Instance<M: Model, S: Standard = Fmi2> {
    pub(crate) log: Log,
    pub(crate) core: Core<M>,
    standard: PhantomData<S>,
}

impl<M: Model, S: Standard> Instance<M, S> {
    pub fn new(log: Log, interface: Interface) -> Self {
        Instance {
            log,
            core: Core::new(interface),
            standard: PhantomData,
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

    /// The core (call-order state, times, model), for a front end's own calls.
    #[doc(hidden)]
    pub fn core_mut(&mut self) -> &mut Core<M> {
        &mut self.core
    }

    /// Refuses `call` (fmiXError, with the reason in the log) unless the state allows it.
    #[inline]
    pub fn guard(&mut self, call: S::Call) -> Result<(), Status> {
        let (interface, state) = (self.core.interface, self.core.state);
        if S::allowed(call, interface, state) {
            return Ok(());
        }
        S::refuse(call, interface, state, &mut self.log);
        Err(Status::Error)
    }

    pub fn fail(&mut self, args: std::fmt::Arguments<'_>) -> Status {
        self.log.error(args);
        Status::Error
    }

    /// The status of a call that succeeded: fmiXWarning if the model warned during it.
    pub fn finish(&mut self) -> Status {
        self.log.take_worst().min(Status::Warning)
    }

    /// The instance after a panic inside the FMU: only fmi2FreeInstance is left.
    pub fn set_fatal(&mut self) {
        self.core.state = SlaveState::Fatal;
    }

    /// Logs an error of `call` and answers fmiXError.
    pub fn refuse(&mut self, call: S::Call, why: &str) -> Status {
        self.fail(format_args!("{}: {why}", S::c_name(call)))
    }

    /// fmiXSetDebugLogging: the categories checked first and applied after, so an unknown name
    /// changes nothing; none named means all of them.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&CStr]) -> Status {
        let call = S::CALLS.set_debug_logging;
        if let Err(s) = self.guard(call) {
            return s;
        }
        if let Some(name) = categories.iter().find(|n| Category::from_name(n).is_none()) {
            return self.fail(format_args!(
                "{}: unknown log category {name:?}",
                S::c_name(call)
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

    /// The experiment's times (fmi2SetupExperiment, fmi3EnterInitializationMode), after the
    /// call-order check: a finite start, a stop not before it.
    pub fn set_experiment(
        &mut self,
        call: S::Call,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), Status> {
        self.guard(call)?;
        let name = S::c_name(call);
        if !start_time.is_finite() {
            return Err(self.fail(format_args!(
                "{name}: startTime = {start_time} is not finite"
            )));
        }
        if let Some(stop) = stop_time
            && (stop.is_nan() || stop < start_time)
        {
            return Err(self.fail(format_args!(
                "{name}: stopTime = {stop} is before startTime = {start_time}"
            )));
        }
        let core = &mut self.core;
        (core.start_time, core.time, core.last_successful_time) =
            (start_time, start_time, start_time);
        core.stop_time = stop_time;
        core.needs_configure = true;
        Ok(())
    }

    /// Validates and builds the model from its parameters if they changed.
    pub fn configure(&mut self, call: S::Call) -> Result<(), Status> {
        if !self.core.needs_configure {
            return Ok(());
        }
        let start = self.core.start_time;
        if let Err(msg) = self.core.model.configure(start, &mut self.log) {
            return Err(self.fail(format_args!("{}: {msg}", S::c_name(call))));
        }
        self.core.needs_configure = false;
        self.core.outputs_stale = true;
        Ok(())
    }

    /// fmiXExitInitializationMode: the parameters validated again (the model may warn here),
    /// no output left non-finite by them, then Step Mode (co-simulation) or Event Mode (model
    /// exchange, FMI 2.0 section 3.2.3, FMI 3.0 section 3.2.1).
    pub fn exit_initialization_mode(&mut self) -> Status {
        let call = S::CALLS.exit_initialization_mode;
        if let Err(s) = self.guard(call) {
            return s;
        }
        self.core.needs_configure = true;
        if let Err(s) = self.configure(call) {
            return s;
        }
        self.core.refresh(&[]);
        // Parameters that pass every check but leave an output infinite or NaN at the start
        // (an initial velocity of 1e308 m/s, say) are refused here, naming it, rather than at
        // the first get; the instance stays in initialization mode.
        let variables = &M::info().description.variables;
        let values = self.core.model.values();
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            let (name, x) = (variables[k].name, values[k]);
            return self.fail(format_args!(
                "{}: '{name}' evaluates to {x} with these parameters and start inputs",
                S::c_name(call)
            ));
        }
        self.core.state = match self.core.interface {
            Interface::CoSimulation => SlaveState::StepComplete,
            Interface::ModelExchange => SlaveState::EventMode,
        };
        self.finish()
    }

    /// fmiXExitInitializationMode of an FMU with model exchange: as for co-simulation, then in
    /// a model-exchange instance the first stretch of the continuous-time system begins at the
    /// start time.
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
        if let Err(s) = self.guard(S::CALLS.terminate) {
            return s;
        }
        self.core.state = SlaveState::Terminated;
        Status::Ok
    }

    /// fmiXReset: back to Instantiated with every variable at its start value; the logger and
    /// its categories stay.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.guard(S::CALLS.reset) {
            return s;
        }
        self.core = Core::new(self.core.interface);
        Status::Ok
    }

    /// fmiXDoStep from `t` by `h`, and where the step ended (its end, or `t` when the model
    /// could not complete it and the state stays at `t`; the instance's time when the call is
    /// refused).
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> (Status, f64) {
        let call = S::CALLS.do_step;
        if let Err(s) = self.guard(call).and_then(|()| self.check_step(t, h)) {
            return (s, self.core.time);
        }
        match self.core.model.do_step(t, h, &mut self.log) {
            Ok(()) => {
                self.core.time = t + h;
                self.core.last_successful_time = self.core.time;
                self.core.outputs_stale = true;
                (self.finish(), self.core.time)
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
                    format_args!(
                        "{} from t = {t:?} with h = {h:?} {what}: {msg}",
                        S::c_name(call)
                    ),
                );
                self.log.take_worst();
                self.core.state = SlaveState::StepFailed;
                (status, t)
            }
        }
    }

    /// The communication point is the instance's time (to the project's one time tolerance),
    /// the step positive and finite and not beyond stopTime.
    fn check_step(&mut self, t: f64, h: f64) -> Result<(), Status> {
        let in_order = t.is_finite() && same_time(t, self.core.time);
        let positive = h.is_finite() && h > 0.0;
        let within = self
            .core
            .stop_time
            .is_none_or(|stop| time_reached(stop, t + h));
        if in_order && positive && within {
            return Ok(());
        }
        Err(self.refuse_step(t, h))
    }

    /// [`Instance::check_step`]'s refusal, naming the first argument that is wrong.
    #[cold]
    #[inline(never)]
    fn refuse_step(&mut self, t: f64, h: f64) -> Status {
        let name = S::c_name(S::CALLS.do_step);
        if !t.is_finite() || !same_time(t, self.core.time) {
            let expected = self.core.time;
            return self.fail(format_args!(
                "{name}: expected currentCommunicationPoint = {expected:?} but was {t:?}"
            ));
        }
        if !(h.is_finite() && h > 0.0) {
            return self.fail(format_args!(
                "{name}: communicationStepSize = {h:?} must be positive and finite"
            ));
        }
        let stop = self.core.stop_time.unwrap_or(f64::INFINITY);
        self.fail(format_args!(
            "{name}: step to {:?} goes beyond stopTime = {stop:?}",
            t + h
        ))
    }

    /// fmiXGetFMUstate: a snapshot of everything but the logger.
    pub fn save_state(&mut self) -> Result<Core<M>, Status> {
        self.guard(S::CALLS.get_fmu_state)?;
        Ok(self.core.clone())
    }

    /// fmiXSetFMUstate: back to a snapshot, including its call-order state.
    pub fn restore_state(&mut self, core: &Core<M>) -> Status {
        let call = S::CALLS.set_fmu_state;
        if let Err(s) = self.guard(call) {
            return s;
        }
        if core.interface != self.core.interface {
            return self.fail(format_args!(
                "{}: refused: the state is of a {} instance, this one is {}",
                S::c_name(call),
                core.interface.name(),
                self.core.interface.name()
            ));
        }
        self.core.clone_from(core);
        Status::Ok
    }

    /// The serialized form of a snapshot (SerializedFMUstateSize / SerializeFMUstate).
    pub fn serialize_state(&mut self, call: S::Call, core: &Core<M>) -> Result<Vec<u8>, Status> {
        self.guard(call)?;
        Ok(crate::snapshot::serialize(core))
    }

    /// DeSerializeFMUstate: a snapshot from bytes, refused with the reason if they are not a
    /// state of this model and build.
    pub fn deserialize_state(&mut self, call: S::Call, bytes: &[u8]) -> Result<Core<M>, Status> {
        self.guard(call)?;
        crate::snapshot::deserialize::<M>(bytes)
            .map_err(|e| self.refuse(call, &format!("refused: {e}")))
    }
}

/// What only FMI 2.0 has.
impl<M: Model> Instance<M> {
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        match self.set_experiment(Call::SetupExperiment, start_time, stop_time) {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.guard(Call::EnterInitializationMode) {
            return s;
        }
        self.core.state = SlaveState::InitializationMode;
        Status::Ok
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
