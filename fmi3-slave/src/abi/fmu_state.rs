//! FMU states at the C ABI: get, set, free, and the serialized form. The snapshots (the core:
//! everything but the logger), their registry and their serialized form (versioned,
//! checksummed, naming the model and build) are fmi2-slave's, the same for both interfaces.

use super::{Slot, with_slot};
use crate::sys::*;
use crate::{Call, Instance};
use fmi2_slave::abi::{slice, slice_mut};
use fmi2_slave::core::Core;
use fmi2_slave::{Model, Status};

/// Why a state pointer is refused: it is not one of this instance's live states.
const NOT_OURS: &str = "is not a state of this model made by this instance (one of another \
     instance or FMU, or one already freed; states move between instances through \
     fmi3SerializeFMUState)";

/// fmi3GetFMUState and fmi3DeserializeFMUState: `*out` must be NULL or one of this instance's
/// states; the state `make` gives replaces it in place or becomes a new state of the instance.
fn store<M: Model>(
    slot: &mut Slot<M>,
    call: Call,
    out: &mut fmi3FMUState,
    make: impl FnOnce(&mut Instance<M>) -> Result<Core<M>, Status>,
) -> Status {
    let known = out.is_null() || slot.states.get(*out).is_some();
    if !known {
        return slot.instance.refuse(call, &format!("*FMUState {NOT_OURS}"));
    }
    match make(&mut slot.instance) {
        Ok(core) => {
            match slot.states.get_mut(*out) {
                Some(existing) => existing.core = core,
                None => *out = slot.states.insert(core),
            }
            Status::Ok
        }
        Err(s) => s,
    }
}

/// # Safety
/// `c` as the [module](super) says of an instance; `out` an output array of 1 element.
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, out: *mut fmi3FMUState) -> fmi3Status {
    const CALL: Call = Call::GetFMUState;
    let body = |slot: &mut Slot<M>| {
        // SAFETY: the caller's contract for `out`.
        match unsafe { slice_mut(out, 1) } {
            Some(out) => store(slot, CALL, &mut out[0], |inst| inst.save_state()),
            None => slot.instance.refuse(CALL, "FMUState is a NULL pointer"),
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of an instance.
pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
    const CALL: Call = Call::SetFMUState;
    let body = |slot: &mut Slot<M>| {
        let Slot {
            instance, states, ..
        } = slot;
        let Some(snap) = states.get(s) else {
            return instance.refuse(CALL, &format!("FMUState {NOT_OURS}"));
        };
        // Back to the snapshot, its call-order state included.
        instance.restore_state(&snap.core)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of an instance; `s` an output array of 1 element.
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
    const CALL: Call = Call::FreeFMUState;
    let body = |slot: &mut Slot<M>| {
        if let Err(status) = slot.instance.guard(CALL) {
            return status;
        }
        // SAFETY: the caller's contract for `s`.
        let Some(out) = (unsafe { slice_mut(s, 1) }) else {
            return slot.instance.refuse(CALL, "FMUState is a NULL pointer");
        };
        if !out[0].is_null() && !slot.states.free(out[0]) {
            return slot.instance.refuse(CALL, &format!("*FMUState {NOT_OURS}"));
        }
        out[0] = std::ptr::null_mut();
        Status::Ok
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M>(c, body) }
}

/// The serialized bytes of one of the instance's states, handed to `write`.
fn with_serialized<M: Model>(
    slot: &mut Slot<M>,
    call: Call,
    s: fmi3FMUState,
    write: impl FnOnce(&mut Instance<M>, &[u8]) -> Status,
) -> Status {
    let Slot {
        instance, states, ..
    } = slot;
    let Some(snap) = states.get(s) else {
        return instance.refuse(call, &format!("FMUState {NOT_OURS}"));
    };
    match instance.serialize_state(call, &snap.core) {
        Ok(bytes) => write(instance, &bytes),
        Err(status) => status,
    }
}

/// # Safety
/// `c` as the [module](super) says of an instance; `size` an output array of 1 element.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    s: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    const CALL: Call = Call::SerializedFMUStateSize;
    // SAFETY: the caller's contract for `size`.
    let out = unsafe { slice_mut(size, 1) };
    let body = |slot: &mut Slot<M>| {
        with_serialized(slot, CALL, s, |inst, bytes| match out {
            Some(out) => {
                out[0] = bytes.len();
                Status::Ok
            }
            None => inst.refuse(CALL, "size is a NULL pointer"),
        })
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of an instance; `bytes` an output array of `size` elements.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    s: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const CALL: Call = Call::SerializeFMUState;
    // SAFETY: the caller's contract for `bytes`.
    let out = unsafe { slice_mut(bytes, size) };
    let body = |slot: &mut Slot<M>| {
        with_serialized(slot, CALL, s, |inst, data| match out {
            Some(out) if data.len() <= out.len() => {
                out[..data.len()].copy_from_slice(data);
                Status::Ok
            }
            Some(_) => {
                let why = format!(
                    "the buffer has {size} bytes, the state needs {} (fmi3SerializedFMUStateSize)",
                    data.len()
                );
                inst.refuse(CALL, &why)
            }
            None => inst.refuse(CALL, "the buffer is a NULL pointer"),
        })
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of an instance; `bytes` an array of `size` elements, `s` an
/// output array of 1 element.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    s: *mut fmi3FMUState,
) -> fmi3Status {
    const CALL: Call = Call::DeserializeFMUState;
    let body = |slot: &mut Slot<M>| {
        // SAFETY: the caller's contract for `bytes` and `s`.
        match unsafe { (slice(bytes, size), slice_mut(s, 1)) } {
            (Some(data), Some(out)) => store(slot, CALL, &mut out[0], |inst| {
                inst.deserialize_state(CALL, data)
            }),
            _ => slot
                .instance
                .refuse(CALL, "the buffer or FMUState is a NULL pointer"),
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M>(c, body) }
}
