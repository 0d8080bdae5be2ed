//! What an instance is apart from its logger: the call-order state, the experiment's times and
//! the model. An FMU state saves and restores exactly this, so both the instance and the FMU
//! states (`snapshot.rs`) build on it, and neither on the other.

use crate::access::Access;
use crate::{Interface, Model, SlaveState};

#[derive(Clone)]
pub struct Core<M: Model> {
    /// Fixed at fmi2Instantiate; a state of the other interface is refused.
    pub interface: Interface,
    pub state: SlaveState,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    pub model: M,
    /// Parameters changed since the model last validated and built its state.
    pub needs_configure: bool,
    /// Inputs or state changed since the outputs were last computed.
    pub outputs_stale: bool,
    /// The outputs were recomputed since the locals the model fills on demand were
    /// ([`Model::update_locals`]).
    pub locals_stale: bool,
}

impl<M: Model> Core<M> {
    pub fn new(interface: Interface) -> Self {
        Core {
            interface,
            state: SlaveState::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            model: M::new(),
            needs_configure: true,
            outputs_stale: true,
            locals_stale: true,
        }
    }

    /// Brings what a get of `vrs` reads up to date: the outputs when an input or the state
    /// changed since they were computed (only the state, when `vrs` reads only states:
    /// [`Model::refresh_outputs`]), and the model's on-demand locals ([`Model::update_locals`])
    /// when `vrs` asks for a local variable. `vrs` empty brings everything.
    pub fn refresh(&mut self, vrs: &[u32]) {
        let table = &M::info().access;
        // What one of them is (a local) and what all of them are (states), as a get gathers.
        let (one, all) = vrs
            .iter()
            .fold((Access::NONE, Access::ALL), |(one, all), &vr| {
                let access = Access::of_vr(table, vr);
                (one.either(access), all.both(access))
            });
        self.refresh_looked_up(
            !vrs.is_empty() && all.has(Access::STATE),
            one.has(Access::LOCAL),
        );
    }

    /// [`Core::refresh`] for a get whose value references were looked up already, which said
    /// whether they are all states and whether one of them is a local.
    #[inline]
    pub fn refresh_looked_up(&mut self, only_states: bool, wants_local: bool) {
        if self.outputs_stale {
            self.outputs_stale = !self.model.refresh_outputs(self.time, only_states);
            self.locals_stale = true;
        }
        if self.locals_stale && wants_local {
            self.model.update_locals(self.time);
            self.locals_stale = false;
        }
    }
}
