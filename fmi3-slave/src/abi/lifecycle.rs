//! Creating and freeing instances, and the calls that move an instance through the state
//! machine: debug logging, initialization, steps, termination, reset.

use super::{Slot, null_array, with};
use crate::logger::Bridge;
use crate::sys::*;
use crate::{Call, Fmi3, Fmi3Calls, Instance};
use fmi2_slave::abi::{c_str, shared, slice_mut};
use fmi2_slave::{Interface, Log, Model};
use std::ffi::CStr;

pub fn get_version() -> fmi3String {
    c"3.0".as_ptr()
}

/// A logger for the instantiation call's own messages, and the bridge it logs through.
///
/// # Safety
/// `name` NULL or NUL-terminated.
unsafe fn instantiation_log(
    name: fmi3String,
    environment: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
    logging_on: bool,
) -> (Box<Bridge>, Option<&'static CStr>, Log) {
    // SAFETY: the caller's contract for `name`.
    let name = unsafe { c_str(name) };
    let bridge = Bridge::new(callback, environment);
    let log = bridge.log(name.unwrap_or(c"").into(), logging_on);
    (bridge, name, log)
}

/// The checks both instantiation functions make: NULL, after logging why, for a NULL or empty
/// name or a token that is not this build's; otherwise the new instance's bridge and logger.
///
/// # Safety
/// The strings NULL or NUL-terminated.
pub(super) unsafe fn checked_instantiation<M: Model>(
    call: &str,
    (instance_name, token): (fmi3String, fmi3String),
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
) -> Option<(Box<Bridge>, Log)> {
    // SAFETY: the caller's contract for the strings.
    let (bridge, name, mut log) =
        unsafe { instantiation_log(instance_name, environment, callback, logging_on) };
    // SAFETY: the caller's contract for the strings.
    let token = unsafe { c_str(token) };
    let refusal = match (name, token) {
        (None, _) => Some("instanceName is NULL".to_string()),
        (Some(n), _) if n.is_empty() => Some("instanceName is empty".into()),
        (_, None) => Some("instantiationToken is NULL".into()),
        (_, Some(t)) => token_mismatch::<M>(t),
    };
    match refusal {
        Some(why) => {
            log.error(format_args!("{call}: {why}"));
            None
        }
        None => Some((bridge, log)),
    }
}

/// fmi3InstantiateCoSimulation: NULL, after logging why, for a NULL or empty name, a token that
/// is not this build's, or event mode asked for. Early return may be allowed: it is never used.
///
/// # Safety
/// As the [module](super) says: the strings NULL or NUL-terminated.
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
) -> fmi3Instance {
    const CALL: &str = "fmi3InstantiateCoSimulation";
    // SAFETY: the caller's contract for the strings.
    let checked = unsafe {
        checked_instantiation::<M>(
            CALL,
            (instance_name, token),
            logging_on,
            environment,
            callback,
        )
    };
    let Some((bridge, mut log)) = checked else {
        return std::ptr::null_mut();
    };
    if event_mode_used {
        log.error(format_args!(
            "{CALL}: eventModeUsed is true, but hasEventMode is false: the load steps happen \
             inside fmi3DoStep"
        ));
        return std::ptr::null_mut();
    }
    Slot::<M>::into_raw(bridge, Instance::new(log, Interface::CoSimulation))
}

/// Why `token` is not this binary's instantiation token, if it is not.
fn token_mismatch<M: Model>(token: &CStr) -> Option<String> {
    let ours = match M::info().description.instantiation_token() {
        Ok(t) => t,
        Err(e) => return Some(format!("the model description is inconsistent: {e}")),
    };
    (token.to_bytes() != ours.as_bytes()).then(|| {
        format!(
            "instantiationToken mismatch: this binary is {ours} but the master passed {}",
            token.to_string_lossy()
        )
    })
}

/// fmi3InstantiateScheduledExecution, and fmi3InstantiateModelExchange of a model without
/// model exchange: this archive does not offer the interface; NULL, after logging so.
///
/// # Safety
/// `instance_name` NULL or NUL-terminated.
pub unsafe fn instantiate_other<M: Model>(
    call: &str,
    instance_name: fmi3String,
    environment: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the caller's contract for the name.
    let (_bridge, _, mut log) =
        unsafe { instantiation_log(instance_name, environment, callback, false) };
    let md = &M::info().description;
    let offered = if md.model_exchange.is_some() {
        "co-simulation and model exchange (see <CoSimulation> and <ModelExchange>"
    } else {
        "the co-simulation interface only (see <CoSimulation>"
    };
    log.error(format_args!(
        "{call}: {} offers {offered} in modelDescription.xml)",
        md.model_identifier
    ));
    std::ptr::null_mut()
}

/// # Safety
/// `c` as the [module](super) says of an instance; `categories` an array of `n` strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: the caller's contract.
    unsafe { shared::set_debug_logging::<M, Fmi3>(c, logging_on, n, categories) }
}

/// # Safety
/// `c` as the [module](super) says of an instance.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    let stop = stop_time_defined.then_some(stop_time);
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, |inst| inst.enter_initialization_mode(start_time, stop)) }
}

/// fmi3DoStep; the four outputs are written whatever the status (fmi3Error for a NULL one).
///
/// # Safety
/// `c` as the [module](super) says of an instance; each output an array of 1 element.
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    (event_handling_needed, terminate_simulation, early_return, last_successful_time): (
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for the outputs.
        let outputs = unsafe {
            (
                slice_mut(event_handling_needed, 1),
                slice_mut(terminate_simulation, 1),
                slice_mut(early_return, 1),
                slice_mut(last_successful_time, 1),
            )
        };
        let (Some(event), Some(terminate), Some(early), Some(last)) = outputs else {
            return null_array(inst, Call::DoStep);
        };
        let (status, last_successful_time) = inst.do_step(t, h);
        (event[0], terminate[0], early[0]) = (false, false, false);
        last[0] = last_successful_time;
        status
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}
