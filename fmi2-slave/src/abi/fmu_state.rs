//! FMU states at the C ABI: get, set, free, and the serialized form.

use super::guard::{Slot, slice, slice_mut, with_slot};
use crate::sys::*;
use crate::{Call, Fmi2, Model, Status};

/// Why a state pointer is refused: it is not one of this instance's live states.
const NOT_OURS: &str = "is not a state of this model made by this instance (it is one of \
     another instance or FMU, or one already freed; states move between instances through \
     fmi2SerializeFMUstate)";

/// What fmi2GetFMUstate and fmi2DeSerializeFMUstate share: `*out` must be NULL or one of this
/// instance's states; `make` gives the state, which then updates `*out` in place (the standard
/// lets the master pass a state back for that) or becomes a new state of the instance.
fn store_state<M: Model>(
    slot: &mut Slot<M>,
    call: Call,
    out: &mut fmi2FMUstate,
    make: impl FnOnce(&mut crate::Instance<M>) -> Result<crate::core::Core<M>, Status>,
) -> Status {
    if !out.is_null() && slot.states.get(*out).is_none() {
        return slot.instance.refuse(call, &format!("*FMUstate {NOT_OURS}"));
    }
    let core = match make(&mut slot.instance) {
        Ok(core) => core,
        Err(s) => return s,
    };
    match slot.states.get_mut(*out) {
        Some(existing) => existing.core = core,
        None => *out = slot.states.insert(core),
    }
    Status::Ok
}

/// # Safety
/// `c` as the [module](super) says of a component; `out` an output array of 1 element.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, out: *mut fmi2FMUstate) -> fmi2Status {
    const CALL: Call = Call::GetFMUstate;
    let body = |slot: &mut Slot<M>| {
        // SAFETY: the caller's contract for `out`.
        let Some(out) = (unsafe { slice_mut(out, 1) }) else {
            return slot.instance.refuse(CALL, "FMUstate is a NULL pointer");
        };
        store_state(slot, CALL, &mut out[0], |inst| inst.save_state())
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M, Fmi2>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    const CALL: Call = Call::SetFMUstate;
    let body = |slot: &mut Slot<M>| match slot.states.get(s) {
        Some(snap) => slot.instance.restore_state(&snap.core),
        None if s.is_null() => slot.instance.refuse(CALL, "FMUstate is NULL"),
        None => slot.instance.refuse(CALL, &format!("FMUstate {NOT_OURS}")),
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M, Fmi2>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `s` an output array of 1 element.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    const CALL: Call = Call::FreeFMUstate;
    let body = |slot: &mut Slot<M>| {
        if let Err(status) = slot.instance.guard(CALL) {
            return status;
        }
        // SAFETY: the caller's contract for `s`.
        let Some(out) = (unsafe { slice_mut(s, 1) }) else {
            return slot.instance.refuse(CALL, "FMUstate is a NULL pointer");
        };
        if out[0].is_null() {
            return Status::Ok;
        }
        if !slot.states.free(out[0]) {
            return slot.instance.refuse(CALL, &format!("*FMUstate {NOT_OURS}"));
        }
        out[0] = std::ptr::null_mut();
        Status::Ok
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M, Fmi2>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `size` an output array of 1 element.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const CALL: Call = Call::SerializedFMUstateSize;
    let body = |slot: &mut Slot<M>| {
        let Slot {
            instance, states, ..
        } = slot;
        let Some(snap) = states.get(s) else {
            return instance.refuse(CALL, &format!("FMUstate {NOT_OURS}"));
        };
        // SAFETY: the caller's contract for `size`.
        let Some(out) = (unsafe { slice_mut(size, 1) }) else {
            return instance.refuse(CALL, "size is a NULL pointer");
        };
        match instance.serialize_state(CALL, &snap.core) {
            Ok(bytes) => {
                out[0] = bytes.len();
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M, Fmi2>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `bytes` an output array of `size` elements.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    s: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const CALL: Call = Call::SerializeFMUstate;
    let body = |slot: &mut Slot<M>| {
        let Slot {
            instance, states, ..
        } = slot;
        let Some(snap) = states.get(s) else {
            return instance.refuse(CALL, &format!("FMUstate {NOT_OURS}"));
        };
        // SAFETY: the caller's contract for `bytes`.
        let Some(out) = (unsafe { slice_mut(bytes, size) }) else {
            return instance.refuse(CALL, "the buffer is a NULL pointer");
        };
        match instance.serialize_state(CALL, &snap.core) {
            Ok(data) if data.len() <= out.len() => {
                for (o, b) in out.iter_mut().zip(&data) {
                    *o = *b as fmi2Byte;
                }
                Status::Ok
            }
            Ok(data) => instance.refuse(
                CALL,
                &format!(
                    "the buffer has {size} bytes, the state needs {} (fmi2SerializedFMUstateSize)",
                    data.len()
                ),
            ),
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M, Fmi2>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `bytes` an array of `size` elements, `s` an
/// output array of 1 element.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    const CALL: Call = Call::DeSerializeFMUstate;
    let body = |slot: &mut Slot<M>| {
        // SAFETY: the caller's contract for `bytes` and `s`.
        let (Some(data), Some(out)) = (unsafe { (slice(bytes, size), slice_mut(s, 1)) }) else {
            return slot
                .instance
                .refuse(CALL, "the buffer or FMUstate is a NULL pointer");
        };
        let data: Vec<u8> = data.iter().map(|&b| b as u8).collect();
        store_state(slot, CALL, &mut out[0], |inst| {
            inst.deserialize_state(CALL, &data)
        })
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M, Fmi2>(c, body) }
}
