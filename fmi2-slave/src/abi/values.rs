//! fmi2Get/SetReal, Integer, Boolean and String: the arrays checked and converted between the C
//! types and the model's f64 value table.

use super::{null_array, slice, slice_mut, with};
use crate::Model;
use crate::sys::*;
use crate::values::BaseType;

/// # Safety
/// `c` as the [module](super) says of a component; `vr` an array and `out` an output array of
/// `nvr` elements.
unsafe fn get_values<M: Model, T>(
    c: fmi2Component,
    ty: BaseType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    out: *mut T,
    convert: impl Fn(f64) -> T,
) -> fmi2Status {
    let body = |inst: &mut crate::Instance<M>| {
        // SAFETY: the caller's contract for `vr` and `out`.
        let (Some(vrs), Some(out)) = (unsafe { (slice(vr, nvr), slice_mut(out, nvr)) }) else {
            return null_array(inst, ty.get_call());
        };
        inst.get(ty, vrs, |i, x| out[i] = convert(x))
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` and `values` arrays of `nvr` elements.
unsafe fn set_values<M: Model, T: Copy>(
    c: fmi2Component,
    ty: BaseType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    values: *const T,
    convert: impl Fn(T) -> f64,
) -> fmi2Status {
    let body = |inst: &mut crate::Instance<M>| {
        // SAFETY: the caller's contract for `vr` and `values`.
        let (Some(vrs), Some(values)) = (unsafe { (slice(vr, nvr), slice(values, nvr)) }) else {
            return null_array(inst, ty.set_call());
        };
        inst.set(ty, vrs, |i| convert(values[i]))
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` an array and `value` an output array of
/// `nvr` elements.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { get_values::<M, _>(c, BaseType::Real, vr, nvr, value, |x| x) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` an array and `value` an output array of
/// `nvr` elements.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { get_values::<M, _>(c, BaseType::Integer, vr, nvr, value, |x| x as fmi2Integer) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` an array and `value` an output array of
/// `nvr` elements.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let convert = |x: f64| {
        if x != 0.0 {
            fmi2True as fmi2Boolean
        } else {
            fmi2False as fmi2Boolean
        }
    };
    // SAFETY: the caller's contract.
    unsafe { get_values::<M, _>(c, BaseType::Boolean, vr, nvr, value, convert) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` an array and `value` an output array of
/// `nvr` elements.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    let body = |inst: &mut crate::Instance<M>| {
        // SAFETY: the caller's contract for `vr` and `value`.
        let (Some(vrs), Some(_)) = (unsafe { (slice(vr, nvr), slice_mut(value, nvr)) }) else {
            return null_array(inst, crate::Call::GetString);
        };
        inst.get_string(vrs)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` and `value` arrays of `nvr` elements.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { set_values::<M, _>(c, BaseType::Real, vr, nvr, value, |x| x) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` and `value` arrays of `nvr` elements.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { set_values::<M, _>(c, BaseType::Integer, vr, nvr, value, f64::from) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` and `value` arrays of `nvr` elements.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    let convert = |b: fmi2Boolean| if b != 0 { 1.0 } else { 0.0 };
    // SAFETY: the caller's contract.
    unsafe { set_values::<M, _>(c, BaseType::Boolean, vr, nvr, value, convert) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` and `value` arrays of `nvr` elements.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    let body = |inst: &mut crate::Instance<M>| {
        // SAFETY: the caller's contract for `vr` and `value`.
        let (Some(vrs), Some(_)) = (unsafe { (slice(vr, nvr), slice(value, nvr)) }) else {
            return null_array(inst, crate::Call::SetString);
        };
        inst.set_string(vrs)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}
