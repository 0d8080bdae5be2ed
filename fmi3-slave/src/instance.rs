//! One FMI 3.0 instance (co-simulation or model exchange): fmi2-slave's instance, written once
//! for both standards, under the FMI 3.0 call table and names ([`Fmi3`]). The calls that only
//! FMI 3.0 has are [`Fmi3Calls`] here and in `values.rs`; the model-exchange mode machine and
//! the lifecycle are the shared instance's.

use crate::{Call, Fmi3};
use fmi2_slave::{Model, ModelExchange, SlaveState, Status};

/// An FMI 3.0 instance.
pub type Instance<M> = fmi2_slave::Instance<M, Fmi3>;

/// The calls of an FMI 3.0 instance that the FMI 2.0 one does not have.
pub trait Fmi3Calls {
    /// A function this FMU does not offer (its row in the call table says why).
    fn unsupported(&mut self, call: Call) -> Status;

    /// fmi3EnterInitializationMode: the experiment's times (FMI 3.0 has no setupExperiment),
    /// then Initialization Mode.
    fn enter_initialization_mode(&mut self, start_time: f64, stop_time: Option<f64>) -> Status;
}

impl<M: Model> Fmi3Calls for Instance<M> {
    fn unsupported(&mut self, call: Call) -> Status {
        match self.guard(call) {
            Err(s) => s,
            Ok(()) => self.refuse(call, "not supported"),
        }
    }

    fn enter_initialization_mode(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        let call = Call::EnterInitializationMode;
        if let Err(s) = self.set_experiment(call, start_time, stop_time) {
            return s;
        }
        self.core_mut().state = SlaveState::InitializationMode;
        Status::Ok
    }
}

/// The counts of model exchange that an FMI 3.0 importer asks for.
pub trait Counts {
    /// fmi3GetNumberOfContinuousStates.
    fn number_of_continuous_states(&mut self) -> Result<usize, Status>;

    /// fmi3GetNumberOfEventIndicators: every event of the model is a time event.
    fn number_of_event_indicators(&mut self) -> Result<usize, Status>;
}

impl<M: ModelExchange> Counts for Instance<M> {
    fn number_of_continuous_states(&mut self) -> Result<usize, Status> {
        self.guard(Call::GetNumberOfContinuousStates)?;
        Ok(M::info().layout.states.len())
    }

    fn number_of_event_indicators(&mut self) -> Result<usize, Status> {
        self.guard(Call::GetNumberOfEventIndicators)?;
        Ok(0)
    }
}
