//! The safe-Rust body of every FMI 2.0 model-exchange call: call order, argument checks, then
//! the model's continuous-time view ([`ModelExchange`]). Nothing here allocates on the
//! integrator's path (fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives,
//! fmi2CompletedIntegratorStep) unless it logs an error.

use crate::logger::Category;
use crate::model::FmuInfo;
use crate::{Call, Instance, ModelExchange, SlaveState, Status};
use model_description::Causality;

/// What fmi2NewDiscreteStates reports (the fields of `fmi2EventInfo`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

/// The state vector as the description declares it: the states and derivatives in
/// `<Derivatives>` order and the states' nominal values, computed once per description.
pub(crate) struct StateLayout {
    pub(crate) states: Vec<u32>,
    pub(crate) derivatives: Vec<u32>,
    pub(crate) nominals: Vec<f64>,
}

impl StateLayout {
    pub(crate) fn new(md: &model_description::ModelDescription) -> Self {
        let mut layout = StateLayout {
            states: Vec::new(),
            derivatives: Vec::new(),
            nominals: Vec::new(),
        };
        for (der, _, state) in md.derivatives() {
            layout.derivatives.push(der);
            layout.states.push(state);
            let nominal = md.variables[state as usize].nominal;
            layout.nominals.push(nominal.unwrap_or(1.0));
        }
        layout
    }
}

impl<M: ModelExchange> Instance<M> {
    fn layout() -> &'static StateLayout {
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
        let t = self.core.time;
        let jumped = self.core.model.enter_stretch(t);
        self.core.outputs_stale = true;
        let next = self.core.model.next_time_event(t);
        if self.log.enabled(Category::Events) {
            self.log.event(format_args!(
                "event iteration at t = {t:?}; next time event: {next:?}"
            ));
        }
        Ok(EventInfo {
            new_discrete_states_needed: false,
            terminate_simulation: false,
            nominals_changed: false,
            values_changed: jumped,
            next_event_time: next,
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
        if let Err(s) = self.guard(Call::SetTime) {
            return s;
        }
        if !t.is_finite() {
            return self.fail(format_args!("fmi2SetTime: time = {t:?} is not finite"));
        }
        self.core.time = t;
        self.core.outputs_stale = true;
        Status::Ok
    }

    /// fmi2SetContinuousStates; all-or-nothing: a non-finite value leaves the states as they
    /// were.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        const CALL: Call = Call::SetContinuousStates;
        if let Err(s) = self.guard(CALL).and_then(|()| self.check_nx(CALL, x.len())) {
            return s;
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            let name = M::info().description.variables[Self::layout().states[k] as usize].name;
            return self.fail(format_args!(
                "{}: x[{k}] ('{name}') = {:?} is not finite",
                CALL.c_name(),
                x[k]
            ));
        }
        if let Err(msg) = self.core.model.set_continuous_states(x) {
            return self.fail(format_args!("{}: {msg}", CALL.c_name()));
        }
        self.core.outputs_stale = true;
        Status::Ok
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
        let t = self.core.time;
        if let Err(msg) = self.core.model.derivatives(t, dx) {
            return self.fail(format_args!("{} at t = {t:?}: {msg}", CALL.c_name()));
        }
        if let Some(k) = dx.iter().position(|v| !v.is_finite()) {
            let vr = Self::layout().derivatives[k];
            let name = M::info().description.variables[vr as usize].name;
            return self.fail(format_args!(
                "{}: '{name}' evaluates to {:?} with the current inputs and states",
                CALL.c_name(),
                dx[k]
            ));
        }
        self.finish()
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
        (unknowns, knowns): (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        const CALL: Call = Call::GetDirectionalDerivative;
        if let Err(s) = self.guard(CALL) {
            return s;
        }
        let info: &FmuInfo = M::info();
        let md = &info.description;
        let layout = Self::layout();
        let name = |vr: u32| md.variable(vr).map(|v| v.name);
        for &vr in unknowns {
            let ok = md
                .variable(vr)
                .is_some_and(|v| v.causality == Causality::Output)
                || layout.derivatives.contains(&vr);
            if !ok {
                return self.fail(format_args!(
                    "{}: vUnknown_ref {vr} ({:?}) is neither an output nor a state derivative",
                    CALL.c_name(),
                    name(vr)
                ));
            }
        }
        for &vr in knowns {
            let ok = md
                .variable(vr)
                .is_some_and(|v| v.causality == Causality::Input)
                || layout.states.contains(&vr);
            if !ok {
                return self.fail(format_args!(
                    "{}: vKnown_ref {vr} ({:?}) is neither an input nor a continuous state",
                    CALL.c_name(),
                    name(vr)
                ));
            }
        }
        if let Some(k) = seed.iter().position(|v| !v.is_finite()) {
            return self.fail(format_args!(
                "{}: dvKnown[{k}] = {:?} is not finite",
                CALL.c_name(),
                seed[k]
            ));
        }
        if self.core.state == SlaveState::InitializationMode
            && let Err(s) = self.configure(CALL.c_name())
        {
            return s;
        }
        let t = self.core.time;
        let result = self
            .core
            .model
            .directional_derivative(t, (unknowns, knowns), seed, out);
        if let Err(msg) = result {
            return self.fail(format_args!("{} at t = {t:?}: {msg}", CALL.c_name()));
        }
        if let Some(k) = out.iter().position(|v| !v.is_finite()) {
            return self.fail(format_args!(
                "{}: the derivative of {:?} evaluates to {:?}",
                CALL.c_name(),
                name(unknowns[k]),
                out[k]
            ));
        }
        self.finish()
    }
}
