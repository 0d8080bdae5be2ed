//! What every function of the C-ABI layer shares: the component slot and its tag, the FMU states
//! an instance owns, the pointer and array guards, and the panic boundary. The layer's
//! [safety contract](super) applies to every `unsafe fn` here.

// fmi-sys keeps the C names of the standard's enum constants.
#![allow(non_upper_case_globals)]

use crate::core::Core;
use crate::snapshot::Snapshot;
use crate::standard::Standard;
use crate::sys::*;
use crate::{Fmi2, Instance, Model, Status};
use std::ffi::CStr;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What an fmi2Component or fmi3Instance points to: a tag that says which model and standard
/// the instance is of (so a component of another FMU or standard, or a freed one, is refused
/// rather than misread), what the standard keeps beside the instance, the instance and the FMU
/// states it made. `repr(C)` puts the tag first for every `M` and `S`, so it can be read from
/// any component before the rest is trusted.
#[doc(hidden)]
#[repr(C)]
pub struct Slot<M: Model, S: Standard = Fmi2> {
    tag: u64,
    /// Kept for the instance's life; FMI 3.0: where its logger reaches the master.
    _extra: S::Extra,
    pub instance: Instance<M, S>,
    pub states: States<M>,
}

impl<M: Model, S: Standard> Slot<M, S> {
    /// A new instance behind a raw pointer, which [`free_instance`] frees.
    pub fn into_raw(extra: S::Extra, instance: Instance<M, S>) -> *mut std::ffi::c_void {
        let slot = Box::new(Slot {
            tag: S::tag::<M>(),
            _extra: extra,
            instance,
            states: States { live: Vec::new() },
        });
        Box::into_raw(slot).cast()
    }
}

/// The live FMU states made by one instance (fmi2GetFMUstate, fmi2DeSerializeFMUstate), each a
/// `Box<Snapshot<M>>` turned into a raw pointer. A state pointer from the master is used only if
/// it is one of these, so a freed, foreign or made-up pointer is refused without being read;
/// dropping the list (fmi2FreeInstance) frees those the master did not.
pub struct States<M: Model> {
    pub live: Vec<*mut Snapshot<M>>,
}

impl<M: Model> States<M> {
    /// `s` as one of these states, if it is one.
    pub fn find(&self, s: fmi2FMUstate) -> Option<*mut Snapshot<M>> {
        let p = s.cast::<Snapshot<M>>();
        (!s.is_null() && self.live.contains(&p)).then_some(p)
    }

    pub fn get(&self, s: fmi2FMUstate) -> Option<&Snapshot<M>> {
        // SAFETY: a listed pointer is a live boxed snapshot, only ever accessed through its
        // instance, which the master calls from one thread at a time.
        self.find(s).map(|p| unsafe { &*p })
    }

    pub fn get_mut(&mut self, s: fmi2FMUstate) -> Option<&mut Snapshot<M>> {
        // SAFETY: as in `get`; `&mut self` makes the reference unique.
        self.find(s).map(|p| unsafe { &mut *p })
    }

    /// A new state owned by this instance.
    pub fn insert(&mut self, core: Core<M>) -> fmi2FMUstate {
        let p = Box::into_raw(Box::new(Snapshot { core }));
        self.live.push(p);
        p.cast()
    }

    /// Frees one of these states; false if `s` is not one.
    pub fn free(&mut self, s: fmi2FMUstate) -> bool {
        let Some(k) = self.live.iter().position(|&q| q == s.cast()) else {
            return false;
        };
        let p = self.live.swap_remove(k);
        // SAFETY: `p` came from Box::into_raw in `insert` and was still listed, so it is live;
        // it is no longer listed, so it is freed once.
        drop(unsafe { Box::from_raw(p) });
        true
    }
}

impl<M: Model> Drop for States<M> {
    fn drop(&mut self) {
        for p in self.live.drain(..) {
            // SAFETY: every listed pointer is a live Box<Snapshot<M>> of this instance.
            drop(unsafe { Box::from_raw(p) });
        }
    }
}

/// The slot behind `c`, or `None` for NULL or a pointer that is not a live instance of `M` and
/// `S`.
///
/// # Safety
/// `c` as the [module](self) says of a component.
unsafe fn instance<'a, M: Model, S: Standard>(c: fmi2Component) -> Option<&'a mut Slot<M, S>> {
    if c.is_null() || !c.cast::<u64>().is_aligned() {
        return None;
    }
    // SAFETY: by the caller's contract `c` has 8 readable bytes: of this FMU a Box<Slot<M, S>>,
    // of another of ours a Box<Slot<_, _>>, all with the tag as their first 8 bytes (repr(C)).
    // No reference to a Slot<M, S> is made of a component that is not one.
    let tag = unsafe { c.cast::<u64>().read() };
    if tag != S::tag::<M>() {
        return None;
    }
    // SAFETY: the tag says this is a live Box<Slot<M, S>> from one of our instantiation calls;
    // the master calls an instance from one thread at a time.
    Some(unsafe { &mut *c.cast::<Slot<M, S>>() })
}

/// FreeInstance; allowed in every state, so it has no call-order check.
///
/// # Safety
/// `c` as the [module](self) says of a component.
pub unsafe fn free_instance<M: Model, S: Standard>(c: fmi2Component) {
    // SAFETY: the caller's contract for `c`.
    if unsafe { instance::<M, S>(c) }.is_none() {
        return;
    }
    // SAFETY: `c` is a live Box<Slot<M, S>> from an instantiation call (checked above); the
    // tag is overwritten first so a second free of the same pointer is refused, best effort.
    // Dropping the slot frees the FMU states the master did not free.
    let mut slot = unsafe { Box::from_raw(c.cast::<Slot<M, S>>()) };
    slot.tag = crate::info::FREED;
    drop(slot);
}

/// Runs `body` on the instance inside the instance's panic boundary: NULL or foreign
/// components get fmi2Error, a panic gets fmi2Fatal with a log line and leaves the instance in
/// state Fatal.
///
/// # Safety
/// `c` as the [module](self) says of a component.
#[inline]
pub unsafe fn with<M: Model, S: Standard>(
    c: fmi2Component,
    body: impl FnOnce(&mut Instance<M, S>) -> Status,
) -> fmi2Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with_slot::<M, S>(c, |slot| body(&mut slot.instance)) }
}

/// [`with`] for the calls that also need the instance's FMU states.
///
/// # Safety
/// `c` as the [module](self) says of a component.
#[inline]
pub unsafe fn with_slot<M: Model, S: Standard>(
    c: fmi2Component,
    body: impl FnOnce(&mut Slot<M, S>) -> Status,
) -> fmi2Status {
    // SAFETY: the caller's contract for `c`.
    let Some(slot) = (unsafe { instance::<M, S>(c) }) else {
        return Status::Error.to_sys();
    };
    // A call's status reflects the warnings of this call only.
    slot.instance.log_mut().take_worst();
    match catch_unwind(AssertUnwindSafe(|| body(&mut *slot))) {
        Ok(status) => status.to_sys(),
        Err(panic) => fatal(&mut slot.instance, &*panic),
    }
}

/// [`with_slot`] after a panic in the body: the instance left in state Fatal, the panic's
/// message logged. Out of line, so the success path of every call carries none of it.
#[cold]
#[inline(never)]
fn fatal<M: Model, S: Standard>(
    inst: &mut Instance<M, S>,
    panic: &(dyn std::any::Any + Send),
) -> fmi2Status {
    let what = panic_message(panic);
    inst.set_fatal();
    inst.log_mut()
        .status(Status::Fatal, format_args!("internal error: {what}"));
    Status::Fatal.to_sys()
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_owned()
    }
}

/// What an exported function returns to the master when its body panicked, so that no unwind
/// crosses the C ABI (which would abort the master's process).
pub trait PanicDefault {
    fn on_panic() -> Self;
}

/// fmi2Status (a C enum, `c_uint` in fmi-sys): fmi2Fatal.
impl PanicDefault for fmi2Status {
    fn on_panic() -> Self {
        Status::Fatal.to_sys()
    }
}

/// fmi2Component: NULL (fmi2Instantiate failed).
impl<T> PanicDefault for *mut T {
    fn on_panic() -> Self {
        std::ptr::null_mut()
    }
}

/// fmi2String: NULL.
impl<T> PanicDefault for *const T {
    fn on_panic() -> Self {
        std::ptr::null()
    }
}

/// fmi2FreeInstance: nothing.
impl PanicDefault for () {
    fn on_panic() -> Self {}
}

/// Runs the body of an exported function; a panic that escapes it (one with no live instance to
/// mark Fatal, as in fmi2Instantiate) ends as the return type's [`PanicDefault`].
#[inline]
pub fn panic_boundary<R: PanicDefault>(body: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|_| R::on_panic())
}

/// `n` elements at `p`; an empty slice for n = 0 whatever `p` is (masters pass NULL then),
/// `None` for NULL or misaligned with n > 0.
///
/// # Safety
/// `p` as the [module](self) says of an array of `n` elements.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: by the caller's contract, `n` readable elements at a non-null aligned `p`.
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

/// [`slice`] of an output array.
///
/// # Safety
/// `p` as the [module](self) says of an output array of `n` elements.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: by the caller's contract, `n` writable elements at a non-null aligned `p`.
    Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// # Safety
/// `p` is NULL or NUL-terminated.
pub unsafe fn c_str<'a>(p: fmi2String) -> Option<&'a CStr> {
    if p.is_null() {
        return None;
    }
    // SAFETY: by the caller's contract, a NUL-terminated string.
    Some(unsafe { CStr::from_ptr(p) })
}

/// fmiXError for a NULL or misaligned array with a nonzero count, logged.
pub fn null_array<M: Model, S: Standard>(inst: &mut Instance<M, S>, call: S::Call) -> Status {
    inst.refuse(call, S::WORDS.null_array)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_at_the_boundary_ends_as_the_return_types_default() {
        let status = panic_boundary(|| -> fmi2Status { panic!("in a status call") });
        assert_eq!(status, fmi2Status_fmi2Fatal);
        let component = panic_boundary(|| -> fmi2Component { panic!("in fmi2Instantiate") });
        assert!(component.is_null());
        let string = panic_boundary(|| -> fmi2String { panic!("in a string call") });
        assert!(string.is_null());
        panic_boundary(|| -> () { panic!("in fmi2FreeInstance") });
        assert_eq!(
            panic_boundary(|| fmi2Status_fmi2Warning),
            fmi2Status_fmi2Warning
        );
    }
}
