//! The C-ABI bodies that FMI 2.0 and FMI 3.0 share, generic over the [`Standard`]: the arrays
//! and flags checked and converted, then one call of the instance (`instance.rs`, `me.rs`), all
//! inside the instance's panic boundary ([`with`]). Each front end exports them under its own
//! names: [`crate::__standard_abi!`] writes, in its `abi` module, the functions whose C
//! signature is the same in both standards; the others are written there by hand, a few lines
//! each. The [safety contract](super) is the same for both.

pub use super::guard::{Slot, free_instance, null_array, with, with_slot};
use super::guard::{c_str, slice, slice_mut};
use crate::standard::Standard;
use crate::{Instance, Model, ModelExchange, Status};
use std::ffi::{CStr, c_char, c_uint, c_void};

/// SetDebugLogging: `categories` an array of `n` names.
///
/// # Safety
/// `c` as the [module](super) says of a component; `categories` an array of `n` strings.
pub unsafe fn set_debug_logging<M: Model, S: Standard>(
    c: *mut c_void,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> c_uint {
    let call = S::CALLS.set_debug_logging;
    let body = |inst: &mut Instance<M, S>| {
        // SAFETY: the caller's contract for `categories`.
        let Some(ptrs) = (unsafe { slice(categories, n) }) else {
            return null_array(inst, call);
        };
        let mut names: [&CStr; 24] = [c""; 24];
        if ptrs.len() > names.len() {
            let why = format!(
                "{} categories given, at most {} accepted",
                ptrs.len(),
                names.len()
            );
            return inst.refuse(call, &why);
        }
        for (slot, &p) in names.iter_mut().zip(ptrs) {
            // SAFETY: the caller's contract: each category name NULL or NUL-terminated.
            match unsafe { c_str(p) } {
                Some(s) => *slot = s,
                None => return inst.refuse(call, "a category name is NULL"),
            }
        }
        inst.set_debug_logging(on, &names[..ptrs.len()])
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, S>(c, body) }
}

/// CompletedIntegratorStep: both flags written when it succeeds.
///
/// # Safety
/// `c` as the [module](super) says of a component; the two flags outputs of one element.
pub unsafe fn completed_integrator_step<M: ModelExchange, S: Standard, B: From<bool>>(
    c: *mut c_void,
    enter_event_mode: *mut B,
    terminate: *mut B,
) -> c_uint {
    let body = |inst: &mut Instance<M, S>| {
        // SAFETY: the caller's contract for both flags.
        let flags = unsafe { (slice_mut(enter_event_mode, 1), slice_mut(terminate, 1)) };
        let (Some(enter), Some(term)) = flags else {
            return null_array(inst, S::CALLS.completed_integrator_step);
        };
        match inst.completed_integrator_step() {
            Ok((e, t)) => {
                (enter[0], term[0]) = (e.into(), t.into());
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, S>(c, body) }
}

/// The calls that fill an array of `n` reals (`call` names it if it is NULL).
///
/// # Safety
/// `c` as the [module](super) says of a component; `out` an output array of `n` elements.
pub unsafe fn fill<M: ModelExchange, S: Standard>(
    c: *mut c_void,
    call: S::Call,
    (out, n): (*mut f64, usize),
    op: impl FnOnce(&mut Instance<M, S>, &mut [f64]) -> Status,
) -> c_uint {
    let body = |inst: &mut Instance<M, S>| {
        // SAFETY: the caller's contract for `out`.
        let Some(out) = (unsafe { slice_mut(out, n) }) else {
            return null_array(inst, call);
        };
        op(inst, out)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, S>(c, body) }
}

/// SetContinuousStates.
///
/// # Safety
/// `c` as the [module](super) says of a component; `x` an array of `n` elements.
pub unsafe fn set_continuous_states<M: ModelExchange, S: Standard>(
    c: *mut c_void,
    x: *const f64,
    n: usize,
) -> c_uint {
    let body = |inst: &mut Instance<M, S>| {
        // SAFETY: the caller's contract for `x`.
        let Some(x) = (unsafe { slice(x, n) }) else {
            return null_array(inst, S::CALLS.set_continuous_states);
        };
        inst.set_continuous_states(x)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, S>(c, body) }
}

/// Writes, in a front end's `abi` module, the exported bodies whose C signature is the same
/// in FMI 2.0 and FMI 3.0, each one call of the shared body for the standard `$std`.
#[doc(hidden)]
#[macro_export]
macro_rules! __standard_abi {
    ($std:ty) => {
        $crate::__standard_abi! { $std;
            free_instance: Model => free_instance();
            exit_initialization_mode: Model => with(|i| i.exit_initialization_mode());
            terminate: Model => with(|i| i.terminate());
            reset: Model => with(|i| i.reset());
            exit_initialization_mode_me: ModelExchange => with(|i| i.exit_initialization_mode_me());
            enter_event_mode: ModelExchange => with(|i| i.enter_event_mode());
            enter_continuous_time_mode: ModelExchange => with(|i| i.enter_continuous_time_mode());
            set_time: ModelExchange => with(|i| i.set_time(t)), t: f64;
            set_continuous_states: ModelExchange => set_continuous_states(x, n), x: *const f64, n: usize;
        }
    };
    ($std:ty; $($name:ident: $bound:ident => $shared:ident($($arg:tt)*) $(, $p:ident: $t:ty)*;)*) => {$(
        /// # Safety
        /// `c` as the [module](self) says of an instance, and the arrays valid for their counts.
        pub unsafe fn $name<M: $crate::$bound>(c: *mut ::std::ffi::c_void $(, $p: $t)*)
            -> $crate::__standard_abi!(@ret $shared)
        {
            // SAFETY: the caller's contract.
            unsafe { $crate::abi::shared::$shared::<M, $std>(c, $($arg)*) }
        }
    )*};
    (@ret free_instance) => { () };
    (@ret $other:ident) => { ::std::ffi::c_uint };
}
