//! The thin C-ABI layer of FMI 3.0: one function per exported C function ([`crate::export_fmi3!`]
//! calls each inside the shared [`panic_boundary`]), over fmi2-slave's C-ABI bodies for both
//! standards (the slot, its tag and the instance's panic boundary among them). Here and in the
//! logger bridge is this crate's `unsafe` code.
//!
//! # Safety
//!
//! Each function's contract is the FMI 3.0 API's for its C function, as far as it is needed to
//! read and write memory; what the functions check (NULL, alignment, which instance made a
//! state) need not be guaranteed:
//! - an instance is NULL or points to at least 8 readable bytes, and if it is an instance of this
//!   layer, it is not freed and no other thread calls with it at the same time;
//! - an array is NULL, misaligned, or valid for reads (for writes, if it is an output) of the
//!   count given with it;
//! - a string is NULL or NUL-terminated;
//! - an FMU state pointer may be anything: it is read only if the instance made it.

// fmi-sys keeps the C names of the standard's enum constants.
#![allow(non_upper_case_globals)]

mod fmu_state;
mod lifecycle;
mod me;
mod values;

pub use fmi2_slave::abi::{PanicDefault, panic_boundary};
pub use fmu_state::*;
pub use lifecycle::*;
pub use me::*;
pub use values::*;

use crate::sys::*;
use crate::{Call, Fmi3, Fmi3Calls, Instance};
use fmi2_slave::Model;

/// What an fmi3Instance points to: the shared layer's slot with the FMI 3.0 tag, the logger
/// bridge beside the instance.
pub(crate) type Slot<M> = fmi2_slave::abi::shared::Slot<M, Fmi3>;

/// The instance behind `c`, inside its panic boundary (fmi2-slave's, for FMI 3.0).
///
/// # Safety
/// `c` as the [module](self) says of an instance.
pub(crate) unsafe fn with<M: Model>(
    c: fmi3Instance,
    body: impl FnOnce(&mut Instance<M>) -> fmi2_slave::Status,
) -> fmi3Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { fmi2_slave::abi::shared::with::<M, Fmi3>(c, body) }
}

/// [`with`] for the calls that also need the instance's FMU states.
///
/// # Safety
/// `c` as the [module](self) says of an instance.
pub(crate) unsafe fn with_slot<M: Model>(
    c: fmi3Instance,
    body: impl FnOnce(&mut Slot<M>) -> fmi2_slave::Status,
) -> fmi3Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { fmi2_slave::abi::shared::with_slot::<M, Fmi3>(c, body) }
}

/// fmi3Error for a NULL or misaligned array with a nonzero count, logged.
pub(crate) fn null_array<M: Model>(inst: &mut Instance<M>, call: Call) -> fmi2_slave::Status {
    fmi2_slave::abi::shared::null_array(inst, call)
}

/// A function this FMU does not offer: fmi3Error, with the reason in the log.
///
/// # Safety
/// `c` as the [module](self) says of an instance.
pub unsafe fn unsupported<M: Model>(c: fmi3Instance, call: Call) -> fmi3Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, |inst| inst.unsupported(call)) }
}

fmi2_slave::__standard_abi!(crate::Fmi3);
