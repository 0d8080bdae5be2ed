//! The model-exchange functions at the C ABI: instantiation, Event and Continuous-Time Mode,
//! time, the continuous states and their derivatives, and the directional derivative.

use super::{Slot, null_array, with};
use crate::sys::*;
use crate::{Call, Counts, Fmi3, Instance};
use fmi2_slave::abi::{shared, slice, slice_mut};
use fmi2_slave::{Interface, ModelExchange, Status};

/// fmi3InstantiateModelExchange: NULL, after logging why, for a NULL or empty name, a token
/// that is not this build's, or a description without `<ModelExchange>`.
///
/// # Safety
/// As the [module](super) says: the strings NULL or NUL-terminated.
pub unsafe fn instantiate_model_exchange<M: ModelExchange>(
    instance_name: fmi3String,
    token: fmi3String,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
) -> fmi3Instance {
    const CALL: &str = "fmi3InstantiateModelExchange";
    // SAFETY: the caller's contract for the strings.
    let checked = unsafe {
        super::lifecycle::checked_instantiation::<M>(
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
    if M::info().description.model_exchange.is_none() {
        log.error(format_args!(
            "{CALL}: the description of {} declares no <ModelExchange>",
            M::info().description.model_identifier
        ));
        return std::ptr::null_mut();
    }
    Slot::<M>::into_raw(bridge, Instance::new(log, Interface::ModelExchange))
}

/// fmi3UpdateDiscreteStates; the six outputs are written when it succeeds.
///
/// # Safety
/// `c` as the [module](super) says of an instance; each output an array of 1 element.
pub unsafe fn update_discrete_states<M: ModelExchange>(
    c: fmi3Instance,
    flags: [*mut fmi3Boolean; 5],
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    const CALL: Call = Call::UpdateDiscreteStates;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for the outputs.
        let outs = unsafe { flags.map(|p| slice_mut(p, 1)) };
        // SAFETY: the caller's contract for the output.
        let next = unsafe { slice_mut(next_event_time, 1) };
        let (Some(next), true) = (next, outs.iter().all(Option::is_some)) else {
            return null_array(inst, CALL);
        };
        match inst.event_iteration() {
            Ok(u) => {
                let values = [
                    u.new_discrete_states_needed,
                    u.terminate_simulation,
                    u.nominals_changed,
                    u.values_changed,
                    u.next_event_time.is_some(),
                ];
                for (out, v) in outs.into_iter().flatten().zip(values) {
                    out[0] = v;
                }
                next[0] = u.next_event_time.unwrap_or(0.0);
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of an instance; the two flags outputs of 1 element.
pub unsafe fn completed_integrator_step<M: ModelExchange>(
    c: fmi3Instance,
    enter_event_mode: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
) -> fmi3Status {
    // SAFETY: the caller's contract.
    unsafe { shared::completed_integrator_step::<M, Fmi3, _>(c, enter_event_mode, terminate) }
}

/// The four calls that fill an array of n Float64.
///
/// # Safety
/// `c` as the [module](super) says of an instance; `out` an output array of `n` elements.
pub unsafe fn fill<M: ModelExchange>(
    c: fmi3Instance,
    call: Call,
    out: (*mut fmi3Float64, usize),
) -> fmi3Status {
    let op = |inst: &mut Instance<M>, out: &mut [f64]| match call {
        Call::GetContinuousStates => inst.get_continuous_states(out),
        Call::GetContinuousStateDerivatives => inst.get_derivatives(out),
        Call::GetNominalsOfContinuousStates => inst.get_nominals(out),
        Call::GetEventIndicators => inst.get_event_indicators(out.len()),
        _ => inst.refuse(call, "not an array of the continuous state"),
    };
    // SAFETY: the caller's contract.
    unsafe { shared::fill::<M, Fmi3>(c, call, out, op) }
}

/// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators.
///
/// # Safety
/// `c` as the [module](super) says of an instance; `n` an output array of 1 element.
pub unsafe fn number_of<M: ModelExchange>(
    c: fmi3Instance,
    call: Call,
    n: *mut usize,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for `n`.
        let Some(out) = (unsafe { slice_mut(n, 1) }) else {
            return null_array(inst, call);
        };
        let count = match call {
            Call::GetNumberOfContinuousStates => inst.number_of_continuous_states(),
            _ => inst.number_of_event_indicators(),
        };
        match count {
            Ok(k) => {
                out[0] = k;
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// fmi3GetDirectionalDerivative: the model's partial derivatives in a model-exchange instance
/// (FMI 3.0's signature: unknowns, knowns, seed with nSeed = nKnowns, sensitivity with
/// nSensitivity = nUnknowns); in a co-simulation instance not offered.
///
/// # Safety
/// `c` as the [module](super) says of an instance; each array of the count given with it
/// (`sensitivity` an output).
pub unsafe fn get_directional_derivative<M: ModelExchange>(
    c: fmi3Instance,
    (unknowns, n_unknowns): (*const fmi3ValueReference, usize),
    (knowns, n_knowns): (*const fmi3ValueReference, usize),
    (seed, n_seed): (*const fmi3Float64, usize),
    (sensitivity, n_sensitivity): (*mut fmi3Float64, usize),
) -> fmi3Status {
    const CALL: Call = Call::GetDirectionalDerivative;
    let body = |inst: &mut Instance<M>| {
        if let Err(s) = inst.guard(CALL) {
            return s;
        }
        if n_seed != n_knowns || n_sensitivity != n_unknowns {
            let why = format!(
                "nSeed = {n_seed} must be nKnowns = {n_knowns} and nSensitivity = \
                 {n_sensitivity} must be nUnknowns = {n_unknowns}"
            );
            return inst.refuse(CALL, &why);
        }
        // SAFETY: the caller's contract for the four arrays.
        let arrays = unsafe {
            (
                slice(unknowns, n_unknowns),
                slice(knowns, n_knowns),
                slice(seed, n_seed),
                slice_mut(sensitivity, n_sensitivity),
            )
        };
        let (Some(unknowns), Some(knowns), Some(seed), Some(out)) = arrays else {
            return null_array(inst, CALL);
        };
        inst.directional_derivative((unknowns, knowns), seed, out)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}
