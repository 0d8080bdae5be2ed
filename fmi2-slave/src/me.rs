//! The safe-Rust body of every model-exchange call, written once for both standards: call
//! order, argument checks, then the model's continuous-time view ([`ModelExchange`]). The
//! standard gives the call names and the words of the messages ([`Standard`]). Nothing here
//! allocates on the integrator's path (SetTime, SetContinuousStates, GetDerivatives,
//! CompletedIntegratorStep) unless it logs an error.

use crate::core::Core;
use crate::logger::Category;
use crate::standard::Standard;
use crate::{Instance, ModelExchange, SlaveState, StateLayout, Status};

/// What an event iteration reports (fmi2NewDiscreteStates' `fmi2EventInfo`, the outputs of
/// fmi3UpdateDiscreteStates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

impl<M: ModelExchange, S: Standard> Instance<M, S> {
    fn layout() -> &'static StateLayout {
        &M::info().layout
    }

    /// Refuses an array whose length is not the number of states.
    fn check_nx(&mut self, call: S::Call, n: usize) -> Result<(), Status> {
        let nx = Self::layout().states.len();
        if n == nx {
            return Ok(());
        }
        Err(self.fail(format_args!(
            "{}: {} = {n}, but this FMU has {nx} continuous states",
            S::c_name(call),
            S::WORDS.nx
        )))
    }

    /// The checks every call that reads the continuous state shares: call order, length, and
    /// the model built from its parameters in initialization mode.
    fn ready(&mut self, call: S::Call, n: usize) -> Result<(), Status> {
        self.guard(call)?;
        self.check_nx(call, n)?;
        if self.core.state == SlaveState::InitializationMode {
            self.configure(call)?;
        }
        Ok(())
    }

    /// Moves to `state` if the call order allows `call`.
    fn enter(&mut self, call: S::Call, state: SlaveState) -> Status {
        if let Err(s) = self.guard(call) {
            return s;
        }
        self.core.state = state;
        Status::Ok
    }

    pub fn enter_event_mode(&mut self) -> Status {
        self.enter(S::CALLS.enter_event_mode, SlaveState::EventMode)
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        self.enter(
            S::CALLS.enter_continuous_time_mode,
            SlaveState::ContinuousTimeMode,
        )
    }

    /// fmi2NewDiscreteStates, fmi3UpdateDiscreteStates: the model has no discrete states (its
    /// time events change only which right-hand side is in force), so one iteration ends the
    /// event; it reports the next time event, and whether the right-hand side jumped (see
    /// [`ModelExchange::enter_stretch`]).
    pub fn event_iteration(&mut self) -> Result<EventInfo, Status> {
        self.guard(S::CALLS.event_iteration)?;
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

    /// CompletedIntegratorStep: (enterEventMode, terminateSimulation), both false: no step or
    /// state event ever asks for event mode.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        self.guard(S::CALLS.completed_integrator_step)?;
        self.core.last_successful_time = self.core.time;
        Ok((false, false))
    }

    /// `result` of `call`: fmiXOK, or fmiXError with the message after the call's name.
    fn answer(&mut self, call: S::Call, result: Result<(), String>) -> Status {
        match result {
            Ok(()) => Status::Ok,
            Err(msg) => self.refuse(call, &msg),
        }
    }

    pub fn set_time(&mut self, t: f64) -> Status {
        let call = S::CALLS.set_time;
        match self.guard(call) {
            Ok(()) => {
                let result = self.core.set_time(t);
                self.answer(call, result)
            }
            Err(s) => s,
        }
    }

    /// SetContinuousStates; all-or-nothing: a non-finite value leaves the states as they were.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        let call = S::CALLS.set_continuous_states;
        if let Err(s) = self.guard(call).and_then(|()| self.check_nx(call, x.len())) {
            return s;
        }
        let result = self.core.set_continuous_states(x);
        self.answer(call, result)
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        if let Err(s) = self.ready(S::CALLS.get_continuous_states, x.len()) {
            return s;
        }
        self.core.model.continuous_states(x);
        Status::Ok
    }

    /// GetDerivatives; a derivative that is not finite is an error naming it.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        let call = S::CALLS.get_derivatives;
        if let Err(s) = self.ready(call, dx.len()) {
            return s;
        }
        match self.core.derivatives(dx) {
            Ok(()) => {
                let t = self.core.time;
                self.core.model.watch_derivatives(t, dx, &mut self.log);
                self.finish()
            }
            Err(msg) => self.refuse(call, &msg),
        }
    }

    /// GetEventIndicators: this FMU declares none, so only a length of 0 is accepted.
    pub fn get_event_indicators(&mut self, n: usize) -> Status {
        let call = S::CALLS.get_event_indicators;
        if let Err(s) = self.guard(call) {
            return s;
        }
        if n != 0 {
            return self.fail(format_args!(
                "{}: {} = {n}, but this FMU has no event indicators ({})",
                S::c_name(call),
                S::WORDS.ni,
                S::WORDS.no_indicators
            ));
        }
        Status::Ok
    }

    /// GetNominalsOfContinuousStates: the states' `nominal` attributes.
    pub fn get_nominals(&mut self, out: &mut [f64]) -> Status {
        if let Err(s) = self.ready(S::CALLS.get_nominals, out.len()) {
            return s;
        }
        out.copy_from_slice(&Self::layout().nominals);
        Status::Ok
    }

    /// GetDirectionalDerivative of a model-exchange instance: unknowns are outputs or state
    /// derivatives, knowns inputs or states (FMI 2.0 section 3.2.2, FMI 3.0 section 3.2.4), the
    /// seed finite.
    pub fn directional_derivative(
        &mut self,
        refs: (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let call = S::CALLS.get_directional_derivative;
        if let Err(s) = self.guard(call) {
            return s;
        }
        if let Err(msg) = Core::<M>::check_directional(&S::WORDS.directional, refs, seed) {
            return self.refuse(call, &msg);
        }
        if self.core.state == SlaveState::InitializationMode
            && let Err(s) = self.configure(call)
        {
            return s;
        }
        match self.core.directional_derivative(refs, seed, out) {
            Ok(()) => self.finish(),
            Err(msg) => self.refuse(call, &msg),
        }
    }
}
