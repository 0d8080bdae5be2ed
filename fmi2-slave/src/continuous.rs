//! The interface-neutral part of model exchange, served by this crate's FMI 2.0 front end and by
//! fmi3-slave's FMI 3.0 one: the checked bodies of the calls on a [`ModelExchange`] model. Each returns the message of a refusal
//! without the C function's name, which the front end puts before it and logs. Nothing here
//! allocates unless it refuses.

use crate::core::Core;
use crate::layout::StateLayout;
use crate::model::ModelExchange;
use crate::standard::DirectionalArgs;
use model_description::Causality;

/// What an event iteration found: whether the right-hand side jumped (see
/// [`ModelExchange::enter_stretch`]) and the next time event.
pub struct EventIteration {
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

impl<M: ModelExchange> Core<M> {
    fn layout() -> &'static StateLayout {
        &M::info().layout
    }

    fn name(vr: u32) -> Option<&'static str> {
        M::info().description.variable(vr).map(|v| v.name)
    }

    /// The end of initialization in a model-exchange instance: the first stretch of the
    /// continuous-time system begins at the start time. No solver has run yet, so whether its
    /// right-hand side differs from a previous one does not matter.
    pub fn begin_first_stretch(&mut self) {
        if self.interface == crate::Interface::ModelExchange {
            let t = self.time;
            let _ = self.model.enter_stretch(t);
            self.outputs_stale = true;
        }
    }

    /// The time the importer's solver evaluates at; refused if not finite.
    pub fn set_time(&mut self, t: f64) -> Result<(), String> {
        if !t.is_finite() {
            return Err(format!("time = {t:?} is not finite"));
        }
        self.time = t;
        self.outputs_stale = true;
        Ok(())
    }

    /// All-or-nothing: a non-finite value leaves the states as they were.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            let name = Self::name(Self::layout().states[k]).unwrap_or("?");
            return Err(format!("x[{k}] ('{name}') = {:?} is not finite", x[k]));
        }
        self.model.set_continuous_states(x)?;
        self.outputs_stale = true;
        Ok(())
    }

    /// dx/dt at the current time; a derivative that is not finite is refused by its name.
    pub fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        let t = self.time;
        self.model
            .derivatives(t, dx)
            .map_err(|msg| format!("at t = {t:?}: {msg}"))?;
        if let Some(k) = dx.iter().position(|v| !v.is_finite()) {
            let name = Self::name(Self::layout().derivatives[k]).unwrap_or("?");
            return Err(format!(
                "'{name}' evaluates to {:?} with the current inputs and states",
                dx[k]
            ));
        }
        Ok(())
    }

    /// One event iteration at the current time: the model has no discrete states (its time
    /// events change only which right-hand side is in force), so one iteration ends the event.
    pub fn event_iteration(&mut self) -> EventIteration {
        let t = self.time;
        let values_changed = self.model.enter_stretch(t);
        self.outputs_stale = true;
        EventIteration {
            values_changed,
            next_event_time: self.model.next_time_event(t),
        }
    }

    /// The arguments of a directional derivative of model exchange: unknowns are outputs or
    /// state derivatives, knowns inputs or states, the seed finite.
    pub fn check_directional(
        args: &DirectionalArgs,
        (unknowns, knowns): (&[u32], &[u32]),
        seed: &[f64],
    ) -> Result<(), String> {
        let md = &M::info().description;
        if !md
            .model_exchange
            .is_some_and(|me| me.provides_directional_derivative)
        {
            return Err(
                "not offered: providesDirectionalDerivative is false in <ModelExchange> \
                 (the importer's solver can difference the derivatives instead)"
                    .into(),
            );
        }
        let layout = Self::layout();
        let is = |vr: u32, c| md.variable(vr).is_some_and(|v| v.causality == c);
        if let Some(&vr) = unknowns
            .iter()
            .find(|&&vr| !(is(vr, Causality::Output) || layout.derivatives.contains(&vr)))
        {
            return Err(format!(
                "{}: value reference {vr} ({:?}) is neither an output nor a state derivative",
                args.unknowns,
                Self::name(vr)
            ));
        }
        if let Some(&vr) = knowns
            .iter()
            .find(|&&vr| !(is(vr, Causality::Input) || layout.states.contains(&vr)))
        {
            return Err(format!(
                "{}: value reference {vr} ({:?}) is neither an input nor a continuous state",
                args.knowns,
                Self::name(vr)
            ));
        }
        if let Some(k) = seed.iter().position(|v| !v.is_finite()) {
            return Err(format!("{}[{k}] = {:?} is not finite", args.seed, seed[k]));
        }
        Ok(())
    }

    /// The directional derivative at the current time, once [`Core::check_directional`] passed
    /// and the model is configured; a result that is not finite is refused by its unknown.
    pub fn directional_derivative(
        &mut self,
        refs: (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), String> {
        let t = self.time;
        self.model
            .directional_derivative(t, refs, seed, out)
            .map_err(|msg| format!("at t = {t:?}: {msg}"))?;
        if let Some(k) = out.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "the derivative of {:?} evaluates to {:?}",
                Self::name(refs.0[k]),
                out[k]
            ));
        }
        Ok(())
    }
}
