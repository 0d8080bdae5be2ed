//! How an FMI 3.0 FMU behaves at the C ABI, co-simulation and model exchange, for the same
//! models as the FMI 2.0 layer: every function of the FMI 3.0 API exported, the FMI 3 call-order
//! rules of both interfaces in one table (`state.rs`), argument guards, logging through the
//! master's fmi3LogMessageCallback, the panic boundary, and get/set/serialize FMU state.
//!
//! A model is an [`fmi2_slave::Model`] (plain Rust, no `unsafe`): the contract of the
//! co-simulation models does not depend on the interface. What is interface-neutral comes from
//! fmi2-slave: the instance (call-order state, times, model, the lifecycle and the
//! model-exchange mode machine, generic over the standard's call table, [`Fmi3`]), its snapshots
//! and their serialized form, the C-ABI bodies both standards share, the value rules ([`fmi2_slave::check_value`]), the logger and its categories,
//! the FMU-state registry, the array guards and the panic boundary. What is FMI 3.0 lives here:
//! the call names and masks, the types (Float64, Int32, Int64 for enumerations, Boolean), the
//! independent variable `time`, the instantiation token, and the functions not offered (event
//! mode in co-simulation, clocks, early return, directional derivatives of co-simulation: the
//! co-simulation `Model` has no Jacobian), each refused with fmi3Error and its reason in the log.
//! Model exchange serves the model's continuous-time view, [`fmi2_slave::ModelExchange`], through
//! the same instance and mode machine as the FMI 2.0 layer: no model logic here.
//!
//! An FMU expands [`export_fmi3!`] once in its FMI 3.0 cdylib (`export_fmi3!(T,
//! model_exchange)` for a model with model exchange).

#[doc(hidden)]
pub mod abi;
mod export;
mod instance;
mod logger;
mod state;
mod values;

#[doc(hidden)]
pub use abi as __abi;
pub use fmi_sys::fmi3 as sys;
#[doc(hidden)]
pub use fmi2_slave as __fmi2_slave;
pub use instance::{Counts, Fmi3Calls, Instance};
pub use state::{Call, Fmi3};
pub use values::{Type, Values};

use fmi2_slave::Status;

/// `fmi3Status` of a status of the shared layer (the same five values as FMI 2.0's).
pub fn to_fmi3(status: Status) -> sys::fmi3Status {
    match status {
        Status::Ok => sys::fmi3Status_fmi3OK,
        Status::Warning => sys::fmi3Status_fmi3Warning,
        Status::Discard => sys::fmi3Status_fmi3Discard,
        Status::Error => sys::fmi3Status_fmi3Error,
        Status::Fatal => sys::fmi3Status_fmi3Fatal,
    }
}

/// The FMI 3.0 state name of a slave state of the shared core (a co-simulation instance without
/// event mode reaches all but the two model-exchange modes; its Step Mode is the core's
/// StepComplete; after a doStep that returned fmi3Discard it stays in Step Mode but may not step
/// again until it is restored; a model-exchange instance is in Event or Continuous-Time Mode
/// instead).
pub fn state_name(state: fmi2_slave::SlaveState) -> &'static str {
    use fmi2_slave::SlaveState as S;
    match state {
        S::Instantiated => "Instantiated",
        S::InitializationMode => "Initialization Mode",
        S::StepComplete => "Step Mode",
        S::StepFailed => "Step Mode after a discarded step",
        S::Terminated => "Terminated",
        S::Fatal => "Fatal",
        S::EventMode => "Event Mode",
        S::ContinuousTimeMode => "Continuous-Time Mode",
    }
}
