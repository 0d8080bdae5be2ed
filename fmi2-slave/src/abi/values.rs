//! fmi2Get/SetReal, Integer, Boolean and String: the arrays checked and converted between the C
//! types and the model's f64 value table.

use super::guard::{null_array, slice, slice_mut, with};
use crate::sys::*;
use crate::values::BaseType;
use crate::{Fmi2, Model};

/// # Safety
/// `c` as the [module](super) says of a component; `vr` an array and `out` an output array of
/// `nvr` elements.
#[inline]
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
        inst.get(ty, vrs, out, convert)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, Fmi2>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` and `values` arrays of `nvr` elements.
#[inline]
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
        inst.set(ty, vrs, values, convert)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, Fmi2>(c, body) }
}

/// fmi2Get/SetString: the arrays checked, then `op` (this project's FMUs declare no String).
///
/// # Safety
/// `c` as the [module](super) says of a component; `vr` and `value` arrays of `nvr` elements.
unsafe fn string_values<M: Model>(
    c: fmi2Component,
    call: crate::Call,
    (vr, nvr, value): (*const fmi2ValueReference, usize, *const fmi2String),
    op: impl FnOnce(&mut crate::Instance<M>, &[u32]) -> crate::Status,
) -> fmi2Status {
    let body = |inst: &mut crate::Instance<M>| {
        // SAFETY: the caller's contract for `vr` and `value`.
        let (Some(vrs), Some(_)) = (unsafe { (slice(vr, nvr), slice(value, nvr)) }) else {
            return null_array(inst, call);
        };
        op(inst, vrs)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, Fmi2>(c, body) }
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
    let arrays = (vr, nvr, value.cast_const());
    // SAFETY: the caller's contract.
    unsafe { string_values::<M>(c, crate::Call::GetString, arrays, |i, v| i.get_string(v)) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `vr` and `value` arrays of `nvr` elements.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        string_values::<M>(c, crate::Call::SetString, (vr, nvr, value), |i, v| {
            i.set_string(v)
        })
    }
}

/// A Boolean as the model's value table holds it, and back.
fn boolean_to_c(x: f64) -> fmi2Boolean {
    if x != 0.0 {
        fmi2True as fmi2Boolean
    } else {
        fmi2False as fmi2Boolean
    }
}

fn boolean_from_c(b: fmi2Boolean) -> f64 {
    if b != 0 { 1.0 } else { 0.0 }
}

/// The exported get and set functions of the numeric types, each one call into
/// [`get_values`] / [`set_values`] with its base type and conversions.
macro_rules! numeric_calls {
    ($($get:ident, $set:ident: $ty:ident, $c:ty, $to_c:expr, $from_c:expr;)*) => {$(
        /// # Safety
        /// `c` as the [module](super) says of a component; `vr` an array and `value` an output
        /// array of `nvr` elements.
        pub unsafe fn $get<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $c,
        ) -> fmi2Status {
            // SAFETY: the caller's contract.
            unsafe { get_values::<M, _>(c, BaseType::$ty, vr, nvr, value, $to_c) }
        }

        /// # Safety
        /// `c` as the [module](super) says of a component; `vr` and `value` arrays of `nvr`
        /// elements.
        pub unsafe fn $set<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $c,
        ) -> fmi2Status {
            // SAFETY: the caller's contract.
            unsafe { set_values::<M, _>(c, BaseType::$ty, vr, nvr, value, $from_c) }
        }
    )*};
}

numeric_calls! {
    get_real, set_real: Real, fmi2Real, |x| x, |x| x;
    get_integer, set_integer: Integer, fmi2Integer, |x| x as fmi2Integer, f64::from;
    get_boolean, set_boolean: Boolean, fmi2Boolean, boolean_to_c, boolean_from_c;
}
