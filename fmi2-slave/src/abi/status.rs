//! fmi2GetXxxStatus: what a synchronous slave can say about its last step.

use super::guard::{null_array, slice_mut, with};
use crate::sys::*;
use crate::{Call, Fmi2, Instance, Model, Status};

/// A status query that has no value in a synchronous slave: fmi2Discard with the reason (or
/// fmi2Error for a NULL output pointer).
///
/// # Safety
/// `c` as the [module](super) says of a component; `value` an output array of 1 element.
unsafe fn status_without_value<M: Model, T>(
    c: fmi2Component,
    call: Call,
    kind: fmi2StatusKind,
    value: *mut T,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for `value`.
        if unsafe { slice_mut(value, 1) }.is_none() {
            return null_array(inst, call);
        }
        inst.status_unavailable(call, status_kind(kind))
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, Fmi2>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `value` an output array of 1 element.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { status_without_value::<M, _>(c, Call::GetStatus, kind, value) }
}

/// A status query that a synchronous slave answers for one kind only (`answered`): the value
/// `read` gives, fmi2Discard with the reason for the other kinds, fmi2Error for a NULL output.
///
/// # Safety
/// `c` as the [module](super) says of a component; `value` an output array of 1 element.
unsafe fn status_with_value<M: Model, T>(
    c: fmi2Component,
    call: Call,
    (kind, answered): (fmi2StatusKind, fmi2StatusKind),
    value: *mut T,
    read: impl FnOnce(&mut Instance<M>) -> Result<T, Status>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for `value`.
        let Some(out) = (unsafe { slice_mut(value, 1) }) else {
            return null_array(inst, call);
        };
        if kind != answered {
            return inst.status_unavailable(call, status_kind(kind));
        }
        match read(inst) {
            Ok(v) => {
                out[0] = v;
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, Fmi2>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `value` an output array of 1 element.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    let answered = fmi2StatusKind_fmi2LastSuccessfulTime;
    let read = |inst: &mut Instance<M>| inst.last_successful_time();
    // SAFETY: the caller's contract.
    unsafe { status_with_value(c, Call::GetRealStatus, (kind, answered), value, read) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `value` an output array of 1 element.
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { status_without_value::<M, _>(c, Call::GetIntegerStatus, kind, value) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `value` an output array of 1 element.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let answered = fmi2StatusKind_fmi2Terminated;
    let read = |inst: &mut Instance<M>| inst.terminated_status().map(|b| b as fmi2Boolean);
    // SAFETY: the caller's contract.
    unsafe { status_with_value(c, Call::GetBooleanStatus, (kind, answered), value, read) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `value` an output array of 1 element.
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { status_without_value::<M, _>(c, Call::GetStringStatus, kind, value) }
}

fn status_kind(kind: fmi2StatusKind) -> &'static str {
    match kind {
        fmi2StatusKind_fmi2DoStepStatus => "fmi2DoStepStatus",
        fmi2StatusKind_fmi2PendingStatus => "fmi2PendingStatus",
        fmi2StatusKind_fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime",
        fmi2StatusKind_fmi2Terminated => "fmi2Terminated",
        _ => "(unknown)",
    }
}
