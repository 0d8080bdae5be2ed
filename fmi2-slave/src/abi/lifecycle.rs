//! Creating and freeing instances, and the calls that move an instance through the state
//! machine: debug logging, experiment set-up, initialization, steps, termination, reset.

use super::guard::{Slot, c_str, with};
use super::shared;
use crate::sys::*;
use crate::{Call, Fmi2, Instance, Interface, Log, Model};
use std::ffi::CStr;

pub fn get_types_platform() -> fmi2String {
    c"default".as_ptr()
}

pub fn get_version() -> fmi2String {
    c"2.0".as_ptr()
}

/// fmi2Instantiate: NULL, after logging why, for a NULL name, an interface the description
/// does not declare or a GUID that is not this build's.
///
/// # Safety
/// As the [module](super) says: the strings NULL or NUL-terminated, `functions` NULL, misaligned
/// or a readable callback struct.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() || !functions.is_aligned() {
        return std::ptr::null_mut();
    }
    // SAFETY: a non-null aligned callback struct from the master (the caller's contract);
    // copied, so later changes to it by the master do not matter.
    let callbacks = unsafe { *functions };
    // SAFETY: the caller's contract for both strings.
    let (name, guid) = unsafe { (c_str(instance_name), c_str(guid)) };
    let mut log = Log::new(
        callbacks.logger,
        callbacks.componentEnvironment,
        name.unwrap_or(c"").into(),
        logging_on != 0,
    );
    let Some(interface) = accepted::<M>(&mut log, name, fmu_type, guid) else {
        return std::ptr::null_mut();
    };
    Slot::<M>::into_raw((), Instance::new(log, interface))
}

/// The interface fmi2Instantiate's arguments ask for, if this binary can make such an
/// instance; if not, the reason is logged.
fn accepted<M: Model>(
    log: &mut Log,
    name: Option<&CStr>,
    fmu_type: fmi2Type,
    guid: Option<&CStr>,
) -> Option<Interface> {
    let Some(name) = name else {
        log.error(format_args!("fmi2Instantiate: instanceName is NULL"));
        return None;
    };
    if name.is_empty() {
        log.error(format_args!("fmi2Instantiate: instanceName is empty"));
        return None;
    }
    let info = M::info();
    let interface = match fmu_type {
        fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
        fmi2Type_fmi2ModelExchange if info.description.model_exchange.is_some() => {
            Interface::ModelExchange
        }
        fmi2Type_fmi2ModelExchange => {
            log.error(format_args!(
                "fmi2Instantiate: {} is a co-simulation FMU only; fmuType = {fmu_type} (model exchange) is not supported",
                info.description.model_identifier
            ));
            return None;
        }
        _ => {
            log.error(format_args!(
                "fmi2Instantiate: fmuType = {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
            ));
            return None;
        }
    };
    match guid {
        Some(g) if g.to_bytes() == info.guid.as_bytes() => Some(interface),
        Some(g) => {
            log.error(format_args!(
                "fmi2Instantiate: GUID mismatch: this binary is {} but the master passed {}",
                info.guid,
                g.to_string_lossy()
            ));
            None
        }
        None => {
            log.error(format_args!("fmi2Instantiate: fmuGUID is NULL"));
            None
        }
    }
}

/// # Safety
/// `c` as the [module](super) says of a component; `categories` an array of `n` strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { shared::set_debug_logging::<M, Fmi2>(c, logging_on != 0, n, categories) }
}

/// # Safety
/// `c` as the [module](super) says of a component.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let stop_time = (stop_time_defined != 0).then_some(stop_time);
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, Fmi2>(c, |inst| inst.setup_experiment(start_time, stop_time)) }
}

/// # Safety
/// `c` as the [module](super) says of a component.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, Fmi2>(c, |inst| inst.enter_initialization_mode()) }
}

/// # Safety
/// `c` as the [module](super) says of a component.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, Fmi2>(c, |inst| inst.do_step(t, h).0) }
}

/// A function of a capability this FMU does not declare.
///
/// # Safety
/// `c` as the [module](super) says of a component.
pub unsafe fn unsupported<M: Model>(c: fmi2Component, call: Call, capability: &str) -> fmi2Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M, Fmi2>(c, |inst| inst.unsupported(call, capability)) }
}
