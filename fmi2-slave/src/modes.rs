//! The states an instance moves through and the interfaces it is instantiated for, shared by
//! both standards: each front end's call table (`state.rs`, fmi3-slave's) allows its calls in
//! them, and FMI 3.0 names them its own way (fmi3-slave's `state_name`).

/// States of an instance: a co-simulation slave's (FMI 2.0 section 4.2.4) and a model-exchange
/// instance's (section 3.2.3); Instantiated, InitializationMode, Terminated and Fatal are
/// shared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlaveState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    /// After a panic inside the FMU: only fmi2FreeInstance is allowed.
    Fatal,
    /// Model exchange: event iteration (after initialization and fmi2EnterEventMode).
    EventMode,
    /// Model exchange: the importer integrates the continuous states.
    ContinuousTimeMode,
}

/// The interface an instance was instantiated for (fmi2Instantiate's fmuType).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "co-simulation",
            Interface::ModelExchange => "model exchange",
        }
    }
}

impl SlaveState {
    pub fn name(self) -> &'static str {
        match self {
            SlaveState::Instantiated => "Instantiated",
            SlaveState::InitializationMode => "InitializationMode",
            SlaveState::StepComplete => "StepComplete",
            SlaveState::StepFailed => "StepFailed",
            SlaveState::Terminated => "Terminated",
            SlaveState::Fatal => "Fatal",
            SlaveState::EventMode => "EventMode",
            SlaveState::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
}
