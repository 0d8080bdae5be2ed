//! fmi3Get/Set of every type: the arrays checked and converted between the C types and the
//! model's f64 value table.

use super::{null_array, with};
use crate::sys::*;
use crate::{Call, Instance, Type, Values};
use fmi2_slave::Model;
use fmi2_slave::abi::{slice, slice_mut};

/// The arrays of a get or set call: `vr` of `nvr` value references, `values` of `n_values`
/// (one per scalar variable, so the two counts must agree).
///
/// # Safety
/// `vr` and `values` arrays of their counts, as the [module](super) says.
unsafe fn arrays<'a, M: Model, T>(
    inst: &mut Instance<M>,
    call: Call,
    (vr, nvr): (*const fmi3ValueReference, usize),
    (values, n_values): (*mut T, usize),
) -> Result<(&'a [u32], &'a mut [T]), fmi2_slave::Status> {
    if n_values != nvr {
        let why = format!("nValues = {n_values} but {nvr} scalar variables are named");
        return Err(inst.refuse(call, &why));
    }
    // SAFETY: the caller's contract for both arrays.
    match unsafe { (slice(vr, nvr), slice_mut(values, n_values)) } {
        (Some(vrs), Some(values)) => Ok((vrs, values)),
        _ => Err(null_array(inst, call)),
    }
}

/// # Safety
/// `c` as the [module](super) says of an instance; `vr` an array of `nvr` and `values` an
/// output array of `n_values` elements.
pub unsafe fn get_values<M: Model, T>(
    c: fmi3Instance,
    ty: Type,
    refs: (*const fmi3ValueReference, usize),
    out: (*mut T, usize),
    convert: impl Fn(f64) -> T,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for the arrays.
        match unsafe { arrays(inst, ty.calls().0, refs, out) } {
            Ok((vrs, out)) => inst.get(ty, vrs, |i, x| out[i] = convert(x)),
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of an instance; `vr` an array of `nvr` and `values` an
/// array of `n_values` elements.
pub unsafe fn set_values<M: Model, T: Copy>(
    c: fmi3Instance,
    ty: Type,
    refs: (*const fmi3ValueReference, usize),
    (values, n_values): (*const T, usize),
    convert: impl Fn(T) -> f64,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for the arrays; `values` is only read.
        match unsafe { arrays(inst, ty.calls().1, refs, (values.cast_mut(), n_values)) } {
            Ok((vrs, values)) => inst.set(ty, vrs, |i| convert(values[i])),
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// fmi3Get/SetString and Binary (of which the FMUs have no variable): the value references
/// checked and refused by what they name.
///
/// # Safety
/// `c` as the [module](super) says of an instance; `vr` an array of `nvr` elements.
pub unsafe fn no_values<M: Model>(
    c: fmi3Instance,
    ty: Type,
    get: bool,
    (vr, nvr): (*const fmi3ValueReference, usize),
) -> fmi3Status {
    let call = if get { ty.calls().0 } else { ty.calls().1 };
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for `vr`.
        match unsafe { slice(vr, nvr) } {
            Some(vrs) => inst.no_values_of(call, ty, vrs),
            None => null_array(inst, call),
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}
