//! The thin C-ABI layer: pointer and array guards, the panic boundary, conversions between C
//! and Rust types. Every exported function of [`crate::export_fmi2!`] is one call into here,
//! and here is the `unsafe` code of the project, but for the master's logger callback
//! (`logger.rs`) and the description's lazy cell freed at unload (`InfoCell`, `model.rs`).

// These functions are called only by the exported C functions of `export_fmi2!`, whose contract
// with the master is the FMI 2.0 API: the pointer checks below are what can be checked of it.
#![allow(clippy::not_unsafe_ptr_arg_deref)]
// fmi-sys keeps the C names of the standard's enum constants.
#![allow(non_upper_case_globals)]

use crate::core::Core;
use crate::instance::BaseType;
use crate::snapshot::Snapshot;
use crate::sys::*;
use crate::{Instance, Log, Model, Status};
use std::ffi::CStr;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What an fmi2Component points to: a tag that says which model the instance is of (so a
/// component of another FMU, or a freed one, is refused rather than misread), then the instance
/// and the FMU states it made. `repr(C)` puts the tag first for every `M`, so it can be read
/// from any component before the rest is trusted.
#[repr(C)]
struct Slot<M: Model> {
    tag: u64,
    instance: Instance<M>,
    /// The live FMU states made by this instance (fmi2GetFMUstate, fmi2DeSerializeFMUstate),
    /// each a `Box<Snapshot<M>>` turned into a raw pointer. A state pointer from the master is
    /// used only if it is one of these, so a freed, foreign or made-up pointer is refused without
    /// being read; fmi2FreeInstance frees those the master did not.
    states: Vec<*mut Snapshot<M>>,
}

impl<M: Model> Slot<M> {
    /// The state behind `s` if this instance made it and it is live.
    fn state(&mut self, s: fmi2FMUstate) -> Option<&mut Snapshot<M>> {
        let p = s.cast::<Snapshot<M>>();
        if s.is_null() || !self.states.contains(&p) {
            return None;
        }
        // SAFETY: `p` is one of this instance's live boxed snapshots (checked above), only ever
        // accessed through this instance, which the master calls from one thread at a time.
        Some(unsafe { &mut *p })
    }

    /// A new state owned by this instance.
    fn new_state(&mut self, core: Core<M>) -> fmi2FMUstate {
        let p = Box::into_raw(Box::new(Snapshot { core }));
        self.states.push(p);
        p.cast()
    }

    /// Frees one of this instance's states; false if `s` is not one.
    fn free_state(&mut self, s: fmi2FMUstate) -> bool {
        let p = s.cast::<Snapshot<M>>();
        let Some(k) = self.states.iter().position(|&q| q == p) else {
            return false;
        };
        self.states.swap_remove(k);
        // SAFETY: `p` came from Box::into_raw in `new_state` and was still listed, so it is
        // live; it is no longer listed, so it is freed once.
        drop(unsafe { Box::from_raw(p) });
        true
    }
}

impl<M: Model> Drop for Slot<M> {
    fn drop(&mut self) {
        for p in self.states.drain(..) {
            // SAFETY: every listed pointer is a live Box<Snapshot<M>> of this instance.
            drop(unsafe { Box::from_raw(p) });
        }
    }
}

const FREED: u64 = 0xdead_f2ee_dead_f2ee;

/// The tag of a model (computed once, in [`crate::FmuInfo::new`]).
fn tag_of<M: Model>() -> u64 {
    M::info().instance_tag
}

/// A model identifier's bytes folded into 64 bits (never equal to FREED).
pub(crate) fn model_tag(id: &str) -> u64 {
    let h = crate::fnv::fnv1a64(id.as_bytes());
    if h == FREED { h ^ 1 } else { h }
}

/// The instance behind `c`, or `None` for NULL or a pointer that is not a live instance of `M`.
fn instance<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Slot<M>> {
    if c.is_null() || !c.cast::<u64>().is_aligned() {
        return None;
    }
    // SAFETY: the master passes a component it got from an fmi2Instantiate (FMI 2.0 API): of
    // this FMU a Box<Slot<M>>, of another of ours a Box<Slot<_>>, both with the tag as their
    // first 8 bytes (repr(C)). Only those 8 bytes are read before the tag says which it is; no
    // reference to a Slot<M> is made of a component that is not one.
    let tag = unsafe { c.cast::<u64>().read() };
    if tag != tag_of::<M>() {
        return None;
    }
    // SAFETY: the tag says this is a live Box<Slot<M>> from our fmi2Instantiate; the master
    // calls an instance from one thread at a time.
    Some(unsafe { &mut *c.cast::<Slot<M>>() })
}

/// Runs `body` on the instance inside the panic boundary: NULL or foreign components get
/// fmi2Error, a panic gets fmi2Fatal with a log line and leaves the instance in state Fatal.
fn with<M: Model>(c: fmi2Component, body: impl FnOnce(&mut Instance<M>) -> Status) -> fmi2Status {
    with_slot::<M>(c, |slot| body(&mut slot.instance))
}

/// [`with`] for the calls that also need the instance's FMU states.
fn with_slot<M: Model>(c: fmi2Component, body: impl FnOnce(&mut Slot<M>) -> Status) -> fmi2Status {
    let Some(slot) = instance::<M>(c) else {
        return Status::Error.to_sys();
    };
    // A call's status reflects the warnings of this call only.
    slot.instance.log_mut().take_worst();
    let slot: *mut Slot<M> = slot;
    // SAFETY: `slot` is the live instance found above; the closure's borrow ends when
    // catch_unwind returns, before the pointer is used again below.
    match catch_unwind(AssertUnwindSafe(|| body(unsafe { &mut *slot }))) {
        Ok(status) => status.to_sys(),
        Err(panic) => {
            // SAFETY: as above; the borrow inside the closure is over.
            let inst = unsafe { &mut (*slot).instance };
            let what = panic_message(&panic);
            inst.set_fatal();
            inst.log_mut()
                .status(Status::Fatal, format_args!("internal error: {what}"));
            Status::Fatal.to_sys()
        }
    }
}

fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_owned()
    }
}

/// `n` elements at `p`; an empty slice for n = 0 whatever `p` is (masters pass NULL then),
/// `None` for NULL with n > 0.
fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: the master guarantees `n` readable elements at a non-null `p` (FMI 2.0 API).
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: the master guarantees `n` writable elements at a non-null `p` (FMI 2.0 API).
    Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

fn c_str<'a>(p: fmi2String) -> Option<&'a CStr> {
    if p.is_null() {
        return None;
    }
    // SAFETY: the master passes NUL-terminated strings (FMI 2.0 API).
    Some(unsafe { CStr::from_ptr(p) })
}

fn null_array(inst: &mut Instance<impl Model>, call: &str) -> Status {
    inst.log_mut()
        .error(format_args!("{call}: NULL array with nvr > 0"));
    Status::Error
}

pub fn get_types_platform() -> fmi2String {
    c"default".as_ptr()
}

pub fn get_version() -> fmi2String {
    c"2.0".as_ptr()
}

/// fmi2Instantiate: NULL, after logging why, for a NULL name, a model-exchange request or a
/// GUID that is not this build's.
pub fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() || !functions.is_aligned() {
        return std::ptr::null_mut();
    }
    // SAFETY: a non-null callback struct from the master; copied, so later changes to it by
    // the master do not matter.
    let callbacks = unsafe { *functions };
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name = c_str(instance_name);
        let mut log = Log::new(
            callbacks.logger,
            callbacks.componentEnvironment,
            name.unwrap_or(c"").into(),
            logging_on != 0,
        );
        let Some(name) = name else {
            log.error(format_args!("fmi2Instantiate: instanceName is NULL"));
            return None;
        };
        if name.is_empty() {
            log.error(format_args!("fmi2Instantiate: instanceName is empty"));
            return None;
        }
        let info = M::info();
        if fmu_type != fmi2Type_fmi2CoSimulation {
            log.error(format_args!(
                "fmi2Instantiate: {} is a co-simulation FMU only; fmuType = {fmu_type} (model exchange) is not supported",
                info.description.model_identifier
            ));
            return None;
        }
        match c_str(guid) {
            Some(g) if g.to_bytes() == info.guid.as_bytes() => {}
            Some(g) => {
                log.error(format_args!(
                    "fmi2Instantiate: GUID mismatch: this binary is {} but the master passed {}",
                    info.guid,
                    g.to_string_lossy()
                ));
                return None;
            }
            None => {
                log.error(format_args!("fmi2Instantiate: fmuGUID is NULL"));
                return None;
            }
        }
        let slot = Box::new(Slot {
            tag: tag_of::<M>(),
            instance: Instance::<M>::new(log),
            states: Vec::new(),
        });
        Some(Box::into_raw(slot).cast::<std::ffi::c_void>())
    }));
    match result {
        Ok(Some(c)) => c,
        _ => std::ptr::null_mut(),
    }
}

pub fn free_instance<M: Model>(c: fmi2Component) {
    if instance::<M>(c).is_none() {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: `c` is a live Box<Slot<M>> from fmi2Instantiate (checked above); the tag is
        // overwritten first so a second free of the same pointer is refused, best effort.
        // Dropping the slot frees the FMU states the master did not free.
        let mut slot = unsafe { Box::from_raw(c.cast::<Slot<M>>()) };
        slot.tag = FREED;
        drop(slot);
    });
}

pub fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with::<M>(c, |inst| {
        let Some(ptrs) = slice(categories, n) else {
            return null_array(inst, "fmi2SetDebugLogging");
        };
        let mut names: [&CStr; 24] = [c""; 24];
        if ptrs.len() > names.len() {
            inst.log_mut().error(format_args!(
                "fmi2SetDebugLogging: {} categories given, at most {} accepted",
                ptrs.len(),
                names.len()
            ));
            return Status::Error;
        }
        for (slot, &p) in names.iter_mut().zip(ptrs) {
            match c_str(p) {
                Some(s) => *slot = s,
                None => {
                    inst.log_mut()
                        .error(format_args!("fmi2SetDebugLogging: a category name is NULL"));
                    return Status::Error;
                }
            }
        }
        inst.set_debug_logging(logging_on != 0, &names[..ptrs.len()])
    })
}

pub fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    with::<M>(c, |inst| {
        inst.setup_experiment(start_time, (stop_time_defined != 0).then_some(stop_time))
    })
}

pub fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.enter_initialization_mode())
}

pub fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.exit_initialization_mode())
}

pub fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.terminate())
}

pub fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.reset())
}

fn get_values<M: Model, T>(
    c: fmi2Component,
    ty: BaseType,
    call: &str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    out: *mut T,
    convert: impl Fn(f64) -> T,
) -> fmi2Status {
    with::<M>(c, |inst| {
        let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(out, nvr)) else {
            return null_array(inst, call);
        };
        inst.get(ty, vrs, |i, x| out[i] = convert(x))
    })
}

fn set_values<M: Model, T: Copy>(
    c: fmi2Component,
    ty: BaseType,
    call: &str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    values: *const T,
    convert: impl Fn(T) -> f64,
) -> fmi2Status {
    with::<M>(c, |inst| {
        let (Some(vrs), Some(values)) = (slice(vr, nvr), slice(values, nvr)) else {
            return null_array(inst, call);
        };
        inst.set(ty, vrs, |i| convert(values[i]))
    })
}

pub fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    get_values::<M, _>(c, BaseType::Real, "fmi2GetReal", vr, nvr, value, |x| x)
}

pub fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_values::<M, _>(
        c,
        BaseType::Integer,
        "fmi2GetInteger",
        vr,
        nvr,
        value,
        |x| x as fmi2Integer,
    )
}

pub fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    get_values::<M, _>(
        c,
        BaseType::Boolean,
        "fmi2GetBoolean",
        vr,
        nvr,
        value,
        |x| {
            if x != 0.0 {
                fmi2True as fmi2Boolean
            } else {
                fmi2False as fmi2Boolean
            }
        },
    )
}

pub fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    with::<M>(c, |inst| {
        let (Some(vrs), Some(_)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
            return null_array(inst, "fmi2GetString");
        };
        inst.get_string(vrs)
    })
}

pub fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    set_values::<M, _>(c, BaseType::Real, "fmi2SetReal", vr, nvr, value, |x| x)
}

pub fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    set_values::<M, _>(
        c,
        BaseType::Integer,
        "fmi2SetInteger",
        vr,
        nvr,
        value,
        f64::from,
    )
}

pub fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    set_values::<M, _>(
        c,
        BaseType::Boolean,
        "fmi2SetBoolean",
        vr,
        nvr,
        value,
        |b| {
            if b != 0 { 1.0 } else { 0.0 }
        },
    )
}

pub fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    with::<M>(c, |inst| {
        let (Some(vrs), Some(_)) = (slice(vr, nvr), slice(value, nvr)) else {
            return null_array(inst, "fmi2SetString");
        };
        inst.set_string(vrs)
    })
}

pub fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    with::<M>(c, |inst| inst.do_step(t, h))
}

/// A function of a capability this FMU does not declare.
pub fn unsupported<M: Model>(c: fmi2Component, call: &str, capability: &str) -> fmi2Status {
    with::<M>(c, |inst| inst.unsupported(call, capability))
}

/// A status query that has no value in a synchronous slave: fmi2Discard with the reason (or
/// fmi2Error for a NULL output pointer).
fn status_without_value<M: Model, T>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut T,
    call: &str,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if slice_mut(value, 1).is_none() {
            return null_array(inst, call);
        }
        inst.status_unavailable(call, status_kind(kind))
    })
}

pub fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    status_without_value::<M, _>(c, kind, value, "fmi2GetStatus")
}

pub fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with::<M>(c, |inst| {
        let Some(out) = slice_mut(value, 1) else {
            return null_array(inst, "fmi2GetRealStatus");
        };
        if kind != fmi2StatusKind_fmi2LastSuccessfulTime {
            return inst.status_unavailable("fmi2GetRealStatus", status_kind(kind));
        }
        match inst.last_successful_time() {
            Ok(t) => {
                out[0] = t;
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

pub fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    status_without_value::<M, _>(c, kind, value, "fmi2GetIntegerStatus")
}

pub fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with::<M>(c, |inst| {
        let Some(out) = slice_mut(value, 1) else {
            return null_array(inst, "fmi2GetBooleanStatus");
        };
        if kind != fmi2StatusKind_fmi2Terminated {
            return inst.status_unavailable("fmi2GetBooleanStatus", status_kind(kind));
        }
        match inst.terminated_status() {
            Ok(b) => {
                out[0] = b as fmi2Boolean;
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

pub fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    status_without_value::<M, _>(c, kind, value, "fmi2GetStringStatus")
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

/// Why a state pointer is refused: it is not one of this instance's live states.
const NOT_OURS: &str = "is not a state of this model made by this instance (it is one of \
     another instance or FMU, or one already freed; states move between instances through \
     fmi2SerializeFMUstate)";

pub fn get_fmu_state<M: Model>(c: fmi2Component, out: *mut fmi2FMUstate) -> fmi2Status {
    const CALL: &str = "fmi2GetFMUstate";
    with_slot::<M>(c, |slot| {
        let Some(out) = slice_mut(out, 1) else {
            return slot.instance.refuse(CALL, "FMUstate is a NULL pointer");
        };
        if !out[0].is_null() && slot.state(out[0]).is_none() {
            return slot.instance.refuse(CALL, &format!("*FMUstate {NOT_OURS}"));
        }
        let core = match slot.instance.save_state() {
            Ok(core) => core,
            Err(s) => return s,
        };
        match slot.state(out[0]) {
            // The standard lets the master pass a state back to be updated in place.
            Some(existing) => existing.core = core,
            None => out[0] = slot.new_state(core),
        }
        Status::Ok
    })
}

pub fn set_fmu_state<M: Model>(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    with_slot::<M>(c, |slot| {
        let Slot {
            instance, states, ..
        } = slot;
        match slot_state(states, s) {
            Some(snap) => instance.restore_state(&snap.core),
            None if s.is_null() => instance.refuse("fmi2SetFMUstate", "FMUstate is NULL"),
            None => instance.refuse("fmi2SetFMUstate", &format!("FMUstate {NOT_OURS}")),
        }
    })
}

/// [`Slot::state`] on the states alone, so the instance can be borrowed beside it.
fn slot_state<M: Model>(states: &[*mut Snapshot<M>], s: fmi2FMUstate) -> Option<&Snapshot<M>> {
    let p = s.cast::<Snapshot<M>>();
    if s.is_null() || !states.contains(&p) {
        return None;
    }
    // SAFETY: one of the instance's live boxed snapshots, as in `Slot::state`.
    Some(unsafe { &*p })
}

pub fn free_fmu_state<M: Model>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    const CALL: &str = "fmi2FreeFMUstate";
    with_slot::<M>(c, |slot| {
        let Some(out) = slice_mut(s, 1) else {
            return slot.instance.refuse(CALL, "FMUstate is a NULL pointer");
        };
        if out[0].is_null() {
            return Status::Ok;
        }
        if !slot.free_state(out[0]) {
            return slot.instance.refuse(CALL, &format!("*FMUstate {NOT_OURS}"));
        }
        out[0] = std::ptr::null_mut();
        Status::Ok
    })
}

pub fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const CALL: &str = "fmi2SerializedFMUstateSize";
    with_slot::<M>(c, |slot| {
        let Slot {
            instance: inst,
            states,
            ..
        } = slot;
        let Some(snap) = slot_state(states, s) else {
            return inst.refuse(CALL, &format!("FMUstate {NOT_OURS}"));
        };
        let Some(out) = slice_mut(size, 1) else {
            return inst.refuse(CALL, "size is a NULL pointer");
        };
        match inst.serialize_state(CALL, &snap.core) {
            Ok(bytes) => {
                out[0] = bytes.len();
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

pub fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    s: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const CALL: &str = "fmi2SerializeFMUstate";
    with_slot::<M>(c, |slot| {
        let Slot {
            instance: inst,
            states,
            ..
        } = slot;
        let Some(snap) = slot_state(states, s) else {
            return inst.refuse(CALL, &format!("FMUstate {NOT_OURS}"));
        };
        let Some(out) = slice_mut(bytes, size) else {
            return inst.refuse(CALL, "the buffer is a NULL pointer");
        };
        match inst.serialize_state(CALL, &snap.core) {
            Ok(data) if data.len() <= out.len() => {
                for (o, b) in out.iter_mut().zip(&data) {
                    *o = *b as fmi2Byte;
                }
                Status::Ok
            }
            Ok(data) => inst.refuse(
                CALL,
                &format!(
                    "the buffer has {size} bytes, the state needs {} (fmi2SerializedFMUstateSize)",
                    data.len()
                ),
            ),
            Err(s) => s,
        }
    })
}

pub fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    const CALL: &str = "fmi2DeSerializeFMUstate";
    with_slot::<M>(c, |slot| {
        let (Some(data), Some(out)) = (slice(bytes, size), slice_mut(s, 1)) else {
            return slot
                .instance
                .refuse(CALL, "the buffer or FMUstate is a NULL pointer");
        };
        if !out[0].is_null() && slot.state(out[0]).is_none() {
            return slot.instance.refuse(CALL, &format!("*FMUstate {NOT_OURS}"));
        }
        let data: Vec<u8> = data.iter().map(|&b| b as u8).collect();
        let core = match slot.instance.deserialize_state(&data) {
            Ok(core) => core,
            Err(s) => return s,
        };
        match slot.state(out[0]) {
            Some(existing) => existing.core = core,
            None => out[0] = slot.new_state(core),
        }
        Status::Ok
    })
}
