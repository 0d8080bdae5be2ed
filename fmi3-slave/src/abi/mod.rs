//! The thin C-ABI layer of FMI 3.0: the instance slot and its tag, the instance's panic
//! boundary, and one function per exported C function ([`crate::export_fmi3!`] calls each inside
//! the shared [`panic_boundary`]). Here and in the logger bridge is this crate's `unsafe` code.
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

use crate::logger::Bridge;
use crate::sys::*;
use crate::{Call, Instance, to_fmi3};
use fmi2_slave::abi::States;
use fmi2_slave::{FmuInfo, Model, Status};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What an fmi3Instance points to: a tag that says which model and interface the instance is
/// of (so an instance of another FMU, an FMI 2.0 component or a freed one is refused rather than
/// misread), the logger bridge, the instance and the FMU states it made. `repr(C)` puts the tag
/// first for every `M`.
#[repr(C)]
pub(crate) struct Slot<M: Model> {
    tag: u64,
    /// Where the instance's logger finds the master's callback; boxed, so it does not move.
    _bridge: Box<Bridge>,
    pub(crate) instance: Instance<M>,
    pub(crate) states: States<M>,
}

/// Marks the tags of this layer: the FMI 2.0 layer's tags are hashes of the model identifier,
/// these the address of the model's description (unique per model and loaded binary, and
/// computed for free) with this odd pattern folded in, so a tag is never the freed mark 0.
const FMI3_MARK: u64 = 0x3f3f_f3f3_3f3f_f3f3;
const FREED: u64 = 0;

fn tag_of<M: Model>() -> u64 {
    (M::info() as *const FmuInfo as u64) ^ FMI3_MARK
}

/// A new instance of `M` for `interface` behind a raw pointer, its logger reaching `bridge`.
fn new_slot<M: Model>(
    bridge: Box<Bridge>,
    log: fmi2_slave::Log,
    interface: fmi2_slave::Interface,
) -> fmi3Instance {
    let slot = Box::new(Slot {
        tag: tag_of::<M>(),
        _bridge: bridge,
        instance: Instance::<M>::new(log, interface),
        states: States { live: Vec::new() },
    });
    Box::into_raw(slot).cast()
}

/// The slot behind `c`, or `None` for NULL or a pointer that is not a live instance of `M`.
///
/// # Safety
/// `c` as the [module](self) says of an instance.
unsafe fn slot<'a, M: Model>(c: fmi3Instance) -> Option<&'a mut Slot<M>> {
    if c.is_null() || !c.cast::<u64>().is_aligned() {
        return None;
    }
    // SAFETY: by the caller's contract `c` has 8 readable bytes; every slot of ours (FMI 2.0 or
    // 3.0) starts with its tag (repr(C)). No reference to a Slot<M> is made of anything else.
    let tag = unsafe { c.cast::<u64>().read() };
    // SAFETY: the tag says this is a live Box<Slot<M>> from one of our fmi3Instantiate calls;
    // the master calls an instance from one thread at a time.
    (tag == tag_of::<M>()).then(|| unsafe { &mut *c.cast::<Slot<M>>() })
}

/// Runs `body` on the slot inside the instance's panic boundary: NULL or foreign instances get
/// fmi3Error, a panic gets fmi3Fatal with a log line and leaves the instance in state Fatal.
///
/// # Safety
/// `c` as the [module](self) says of an instance.
pub(crate) unsafe fn with_slot<M: Model>(
    c: fmi3Instance,
    body: impl FnOnce(&mut Slot<M>) -> Status,
) -> fmi3Status {
    // SAFETY: the caller's contract for `c`.
    let Some(slot) = (unsafe { slot::<M>(c) }) else {
        return fmi3Status_fmi3Error;
    };
    // A call's status reflects the warnings of this call only.
    slot.instance.log_mut().take_worst();
    match catch_unwind(AssertUnwindSafe(|| body(&mut *slot))) {
        Ok(status) => to_fmi3(status),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "panic".into());
            slot.instance.set_fatal();
            let log = slot.instance.log_mut();
            log.status(Status::Fatal, format_args!("internal error: {what}"));
            fmi3Status_fmi3Fatal
        }
    }
}

/// [`with_slot`] for the calls that need the instance only.
///
/// # Safety
/// `c` as the [module](self) says of an instance.
pub(crate) unsafe fn with<M: Model>(
    c: fmi3Instance,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi3Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M>(c, |slot| body(&mut slot.instance)) }
}

/// fmi3Error for a NULL or misaligned array with a nonzero count, logged.
pub(crate) fn null_array(inst: &mut Instance<impl Model>, call: Call) -> Status {
    inst.refuse(
        call,
        "an array argument is NULL or misaligned with a nonzero count",
    )
}

/// A function this FMU does not offer: fmi3Error, with the reason in the log.
///
/// # Safety
/// `c` as the [module](self) says of an instance.
pub unsafe fn unsupported<M: Model>(c: fmi3Instance, call: Call) -> fmi3Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, |inst| inst.unsupported(call)) }
}
