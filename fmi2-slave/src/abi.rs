//! The thin C-ABI layer: pointer and array guards, the panic boundary, conversions between C
//! and Rust types. Every exported function of [`crate::export_fmi2!`] is one call into here,
//! and here is the only `unsafe` code of the project.

// These functions are called only by the exported C functions of `export_fmi2!`, whose contract
// with the master is the FMI 2.0 API: the pointer checks below are what can be checked of it.
#![allow(clippy::not_unsafe_ptr_arg_deref)]
// fmi-sys keeps the C names of the standard's enum constants.
#![allow(non_upper_case_globals)]

use crate::instance::{BaseType, Core};
use crate::snapshot::Snapshot;
use crate::sys::*;
use crate::{Instance, Log, Model, Status};
use std::ffi::CStr;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What an fmi2Component points to: a tag that says which model the instance is of (so a
/// component of another FMU, or a freed one, is refused rather than misread), then the instance.
struct Slot<M: Model> {
    tag: u64,
    instance: Instance<M>,
}

const FREED: u64 = 0xdead_f2ee_dead_f2ee;

/// The tag of a model: its identifier's bytes folded into 64 bits (never equal to FREED).
fn tag_of<M: Model>() -> u64 {
    let id = M::info().description.model_identifier;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in id.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    if h == FREED { h ^ 1 } else { h }
}

/// The instance behind `c`, or `None` for NULL or a pointer that is not a live instance of `M`.
fn instance<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Slot<M>> {
    if c.is_null() || !c.cast::<u64>().is_aligned() {
        return None;
    }
    // SAFETY: a non-null component was returned by our fmi2Instantiate, a Box<Slot<M>> of
    // which the tag is the first field; the master calls an instance from one thread at a time.
    let slot = unsafe { &mut *c.cast::<Slot<M>>() };
    (slot.tag == tag_of::<M>()).then_some(slot)
}

/// Runs `body` on the instance inside the panic boundary: NULL or foreign components get
/// fmi2Error, a panic gets fmi2Fatal with a log line and leaves the instance in state Fatal.
fn with<M: Model>(c: fmi2Component, body: impl FnOnce(&mut Instance<M>) -> Status) -> fmi2Status {
    let Some(slot) = instance::<M>(c) else {
        return Status::Error.to_sys();
    };
    // A call's status reflects the warnings of this call only.
    slot.instance.log_mut().take_worst();
    let inst: *mut Instance<M> = &mut slot.instance;
    // SAFETY: `inst` is the live instance found above; the closure's borrow ends when
    // catch_unwind returns, before the pointer is used again below.
    match catch_unwind(AssertUnwindSafe(|| body(unsafe { &mut *inst }))) {
        Ok(status) => status.to_sys(),
        Err(panic) => {
            // SAFETY: as above; the borrow inside the closure is over.
            let inst = unsafe { &mut *inst };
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

pub fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if slice_mut(value, 1).is_none() {
            return null_array(inst, "fmi2GetStatus");
        }
        inst.status_unavailable("fmi2GetStatus", status_kind(kind))
    })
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
    with::<M>(c, |inst| {
        if slice_mut(value, 1).is_none() {
            return null_array(inst, "fmi2GetIntegerStatus");
        }
        inst.status_unavailable("fmi2GetIntegerStatus", status_kind(kind))
    })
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
    with::<M>(c, |inst| {
        if slice_mut(value, 1).is_none() {
            return null_array(inst, "fmi2GetStringStatus");
        }
        inst.status_unavailable("fmi2GetStringStatus", status_kind(kind))
    })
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

/// The tag of a model's FMU states: differs from its instances' tag, so neither is taken for
/// the other.
fn state_tag<M: Model>() -> u64 {
    tag_of::<M>() ^ 0x5354_4154_4553_4e41
}

/// The snapshot behind an fmi2FMUstate, or `None` for NULL or a pointer that is not one of `M`.
fn snapshot<'a, M: Model>(s: fmi2FMUstate) -> Option<&'a mut Snapshot<M>> {
    if s.is_null() || !s.cast::<u64>().is_aligned() {
        return None;
    }
    // SAFETY: a non-null FMU state was returned by our fmi2GetFMUstate or DeSerializeFMUstate,
    // a Box<Snapshot<M>> whose first field is the tag.
    let snap = unsafe { &mut *s.cast::<Snapshot<M>>() };
    (snap.tag == state_tag::<M>()).then_some(snap)
}

fn new_state<M: Model>(core: Core<M>) -> fmi2FMUstate {
    Box::into_raw(Box::new(Snapshot {
        tag: state_tag::<M>(),
        core,
    }))
    .cast()
}

pub fn get_fmu_state<M: Model>(c: fmi2Component, out: *mut fmi2FMUstate) -> fmi2Status {
    with::<M>(c, |inst| {
        let Some(slot) = slice_mut(out, 1) else {
            return inst.refuse("fmi2GetFMUstate", "FMUstate is a NULL pointer");
        };
        let core = match inst.save_state() {
            Ok(core) => core,
            Err(s) => return s,
        };
        if slot[0].is_null() {
            slot[0] = new_state(core);
        } else if let Some(existing) = snapshot::<M>(slot[0]) {
            // The standard lets the master pass a state back to be updated in place.
            existing.core = core;
        } else {
            return inst.refuse(
                "fmi2GetFMUstate",
                "*FMUstate is neither NULL nor a state of this model",
            );
        }
        Status::Ok
    })
}

pub fn set_fmu_state<M: Model>(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    with::<M>(c, |inst| match snapshot::<M>(s) {
        Some(snap) => inst.restore_state(&snap.core),
        None => inst.refuse(
            "fmi2SetFMUstate",
            "FMUstate is NULL or not a state of this model",
        ),
    })
}

pub fn free_fmu_state<M: Model>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    with::<M>(c, |inst| {
        let Some(slot) = slice_mut(s, 1) else {
            return inst.refuse("fmi2FreeFMUstate", "FMUstate is a NULL pointer");
        };
        if slot[0].is_null() {
            return Status::Ok;
        }
        if snapshot::<M>(slot[0]).is_none() {
            return inst.refuse("fmi2FreeFMUstate", "*FMUstate is not a state of this model");
        }
        // SAFETY: checked above to be a live Box<Snapshot<M>> of ours; the tag is cleared first
        // so a second free of the same pointer is refused, best effort.
        let mut snap = unsafe { Box::from_raw(slot[0].cast::<Snapshot<M>>()) };
        snap.tag = FREED;
        drop(snap);
        slot[0] = std::ptr::null_mut();
        Status::Ok
    })
}

pub fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const CALL: &str = "fmi2SerializedFMUstateSize";
    with::<M>(c, |inst| {
        let (Some(snap), Some(out)) = (snapshot::<M>(s), slice_mut(size, 1)) else {
            return inst.refuse(
                CALL,
                "FMUstate is not a state of this model, or size is NULL",
            );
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
    with::<M>(c, |inst| {
        let (Some(snap), Some(out)) = (snapshot::<M>(s), slice_mut(bytes, size)) else {
            return inst.refuse(
                CALL,
                "FMUstate is not a state of this model, or the buffer is NULL",
            );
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
    with::<M>(c, |inst| {
        let (Some(data), Some(slot)) = (slice(bytes, size), slice_mut(s, 1)) else {
            return inst.refuse(CALL, "the buffer or FMUstate is a NULL pointer");
        };
        let data: Vec<u8> = data.iter().map(|&b| b as u8).collect();
        let core = match inst.deserialize_state(&data) {
            Ok(core) => core,
            Err(s) => return s,
        };
        if slot[0].is_null() {
            slot[0] = new_state(core);
        } else if let Some(existing) = snapshot::<M>(slot[0]) {
            existing.core = core;
        } else {
            return inst.refuse(CALL, "*FMUstate is neither NULL nor a state of this model");
        }
        Status::Ok
    })
}
