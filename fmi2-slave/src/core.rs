//! What an instance is apart from its logger: the call-order state, the experiment's times and
//! the model. An FMU state saves and restores exactly this, so both the instance and the FMU
//! states (`snapshot.rs`) build on it, and neither on the other.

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
        }
    }
}
