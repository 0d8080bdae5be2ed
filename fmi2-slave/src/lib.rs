//! How an FMI 2.0 FMU behaves at the C ABI, co-simulation and model exchange, written once for
//! every FMU of the project: the exported functions, the call-order state machine, argument guards, logging
//! through the master's callback, and the panic boundary.
//!
//! It knows nothing of any physics: an FMU implements [`Model`] (plain Rust, no `unsafe`) and
//! expands [`export_fmi2!`] once in its cdylib.

#[doc(hidden)]
pub mod abi;
mod access;
mod continuous;
#[doc(hidden)]
pub mod core;
mod export;
mod fnv;
mod info;
mod instance;
mod layout;
mod logger;
mod me;
mod model;
mod modes;
#[doc(hidden)]
pub mod snapshot;
#[doc(hidden)]
pub mod standard;
mod state;
mod values;

#[doc(hidden)]
pub use abi as __abi;
pub use continuous::EventIteration;
pub use fmi_sys::fmi2 as sys;
pub use info::{FmuInfo, InfoCell};
pub use instance::Instance;
pub use layout::StateLayout;
pub use logger::{Category, Log};
pub use me::EventInfo;
pub use model::{Model, ModelExchange, describe};
#[doc(hidden)]
pub use model_description as __model_description;
pub use modes::{Interface, SlaveState};
pub use standard::{CallTable, Calls, DirectionalArgs, Standard, Words};
pub use state::{Call, Fmi2};
pub use values::{check_value, settable};

/// The status a safe-Rust FMI operation ends with; mapped 1:1 onto `fmi2Status`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

impl Status {
    pub fn to_sys(self) -> sys::fmi2Status {
        match self {
            Status::Ok => sys::fmi2Status_fmi2OK,
            Status::Warning => sys::fmi2Status_fmi2Warning,
            Status::Discard => sys::fmi2Status_fmi2Discard,
            Status::Error => sys::fmi2Status_fmi2Error,
            Status::Fatal => sys::fmi2Status_fmi2Fatal,
        }
    }
}
