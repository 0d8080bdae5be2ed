//! The safe-Rust body of every FMI 2.0 model-exchange call: call order, argument checks, then
//! the model's continuous-time view ([`ModelExchange`]). Nothing here allocates on the
//! integrator's path (fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives,
//! fmi2CompletedIntegratorStep) unless it logs an error.

use crate::continuous::DirectionalArgs;
use crate::core::Core;
use crate::logger::Category;
use crate::{Call, Instance, ModelExchange, SlaveState, Status};

/// What fmi2NewDiscreteStates reports (the fields of `fmi2EventInfo`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

impl<M: ModelExchange> Instance<M> {
    fn layout() -> &'static crate::StateLayout {
        &M::info().layout
    }

    /// Refuses an array whose length is not the number of states.
    fn check_nx(&mut self, call: Call, n: usize) -> Result<(), Status> {
        let nx = Self::layout().states.len();
        if n == nx {
            return Ok(());
        }
        self.log.error(format_args!(
            "{}: nx = {n}, but this FMU has {nx} continuous states",
            call.c_name()
        ));
        Err(Status::Error)
    }

    /// The checks every call that reads the continuous state shares: call order, length, and
    /// the model built from its parameters in initialization mode.
    fn ready(&mut self, call: Call, n: usize) -> Result<(), Status> {
        self.guard(call)?;
        self.check_nx(call, n)?;
        if self.core.state == SlaveState::InitializationMode {
            self.configure(call.c_name())?;
        }
        Ok(())
    }

    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.guard(Call::EnterEventMode) {
            return s;
        }
        self.core.state = SlaveState::EventMode;
        Status::Ok
    }

    /// fmi2NewDiscreteStates: the model has no discrete states (its time events change only
    /// which right-hand side is in force), so one iteration ends the event; it reports the next
    /// time event, and whether the right-hand side jumped (see [`ModelExchange::enter_stretch`]).
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Status> {
        self.guard(Call::NewDiscreteStates)?;
        let event = self.core.event_iteration();
        if self.log.enabled(Category::Events) {
            self.log.event(format_args!(
                "event iteration at t = {:?}; next time event: {:?}",
                self.core.time, event.next_event_time
            ));
        }
        Ok(EventInfo {
            new_discrete_states_needed: false,
            terminate_simulation: false,
            nominals_changed: false,
            values_changed: event.values_changed,
            next_event_time: event.next_event_time,
        })
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        if let Err(s) = self.guard(Call::EnterContinuousTimeMode) {
            return s;
        }
        self.core.state = SlaveState::ContinuousTimeMode;
        Status::Ok
    }

    /// fmi2CompletedIntegratorStep: (enterEventMode, terminateSimulation), both false: no
    /// step or state event ever asks for event mode.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        self.guard(Call::CompletedIntegratorStep)?;
        self.core.last_successful_time = self.core.time;
        Ok((false, false))
    }

    pub fn set_time(&mut self, t: f64) -> Status {
        const CALL: Call = Call::SetTime;
        if let Err(s) = self.guard(CALL) {
            return s;
        }
        match self.core.set_time(t) {
            Ok(()) => Status::Ok,
            Err(msg) => self.fail(format_args!("{}: {msg}", CALL.c_name())),
        }
    }

    /// fmi2SetContinuousStates; all-or-nothing: a non-finite value leaves the states as they
    /// were.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        const CALL: Call = Call::SetContinuousStates;
        if let Err(s) = self.guard(CALL).and_then(|()| self.check_nx(CALL, x.len())) {
            return s;
        }
        match self.core.set_continuous_states(x) {
            Ok(()) => Status::Ok,
            Err(msg) => self.fail(format_args!("{}: {msg}", CALL.c_name())),
        }
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        if let Err(s) = self.ready(Call::GetContinuousStates, x.len()) {
            return s;
        }
        self.core.model.continuous_states(x);
        Status::Ok
    }

    /// fmi2GetDerivatives; a derivative that is not finite is an error naming it.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        const CALL: Call = Call::GetDerivatives;
        if let Err(s) = self.ready(CALL, dx.len()) {
            return s;
        }
        match self.core.derivatives(dx) {
            Ok(()) => {
                let t = self.core.time;
                self.core.model.watch_derivatives(t, dx, &mut self.log);
                self.finish()
            }
            Err(msg) => self.fail(format_args!("{}: {msg}", CALL.c_name())),
        }
    }

    /// fmi2GetEventIndicators: this FMU declares none, so only ni = 0 is accepted.
    pub fn get_event_indicators(&mut self, n: usize) -> Status {
        const CALL: Call = Call::GetEventIndicators;
        if let Err(s) = self.guard(CALL) {
            return s;
        }
        if n != 0 {
            return self.fail(format_args!(
                "{}: ni = {n}, but this FMU has no event indicators (numberOfEventIndicators = 0)",
                CALL.c_name()
            ));
        }
        Status::Ok
    }

    /// fmi2GetNominalsOfContinuousStates: the states' `nominal` attributes.
    pub fn get_nominals(&mut self, out: &mut [f64]) -> Status {
        const CALL: Call = Call::GetNominalsOfContinuousStates;
        if let Err(s) = self
            .guard(CALL)
            .and_then(|()| self.check_nx(CALL, out.len()))
        {
            return s;
        }
        out.copy_from_slice(&Self::layout().nominals);
        Status::Ok
    }

    /// fmi2GetDirectionalDerivative of a model-exchange instance: unknowns are outputs or state
    /// derivatives, knowns inputs or states (FMI 2.0 section 3.2.2), the seed finite.
    pub fn directional_derivative(
        &mut self,
        refs: (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        const CALL: Call = Call::GetDirectionalDerivative;
        const ARGS: DirectionalArgs = DirectionalArgs {
            unknowns: "vUnknown_ref",
            knowns: "vKnown_ref",
            seed: "dvKnown",
        };
        if let Err(s) = self.guard(CALL) {
            return s;
        }
        if let Err(msg) = Core::<M>::check_directional(&ARGS, refs, seed) {
            return self.fail(format_args!("{}: {msg}", CALL.c_name()));
        }
        if self.core.state == SlaveState::InitializationMode
            && let Err(s) = self.configure(CALL.c_name())
        {
            return s;
        }
        match self.core.directional_derivative(refs, seed, out) {
            Ok(()) => self.finish(),
            Err(msg) => self.fail(format_args!("{}: {msg}", CALL.c_name())),
        }
    }
}
