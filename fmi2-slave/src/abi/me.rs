//! The model-exchange functions: event and continuous-time mode, time, the continuous states
//! and their derivatives, and the directional derivative of a model-exchange instance.

use super::guard::{null_array, slice, slice_mut, with};
use crate::sys::*;
use crate::{Call, Instance, Interface, ModelExchange, Status};

/// fmi2ExitInitializationMode of an FMU with model exchange.
///
/// # Safety
/// `c` as the [module](super) says of a component.
pub unsafe fn exit_initialization_mode_me<M: ModelExchange>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, |inst| inst.exit_initialization_mode_me()) }
}

/// # Safety
/// `c` as the [module](super) says of a component.
pub unsafe fn enter_event_mode<M: ModelExchange>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, |inst| inst.enter_event_mode()) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `info` an output of one `fmi2EventInfo`.
pub unsafe fn new_discrete_states<M: ModelExchange>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for `info`.
        let Some(out) = (unsafe { slice_mut(info, 1) }) else {
            return null_array(inst, Call::NewDiscreteStates);
        };
        match inst.new_discrete_states() {
            Ok(e) => {
                out[0] = fmi2EventInfo {
                    newDiscreteStatesNeeded: e.new_discrete_states_needed as fmi2Boolean,
                    terminateSimulation: e.terminate_simulation as fmi2Boolean,
                    nominalsOfContinuousStatesChanged: e.nominals_changed as fmi2Boolean,
                    valuesOfContinuousStatesChanged: e.values_changed as fmi2Boolean,
                    nextEventTimeDefined: e.next_event_time.is_some() as fmi2Boolean,
                    nextEventTime: e.next_event_time.unwrap_or(0.0),
                };
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component.
pub unsafe fn enter_continuous_time_mode<M: ModelExchange>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, |inst| inst.enter_continuous_time_mode()) }
}

/// # Safety
/// `c` as the [module](super) says of a component; the two flags outputs of one fmi2Boolean.
pub unsafe fn completed_integrator_step<M: ModelExchange>(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for both flags.
        let flags = unsafe { (slice_mut(enter_event_mode, 1), slice_mut(terminate, 1)) };
        let (Some(enter), Some(term)) = flags else {
            return null_array(inst, Call::CompletedIntegratorStep);
        };
        match inst.completed_integrator_step() {
            Ok((e, t)) => {
                enter[0] = e as fmi2Boolean;
                term[0] = t as fmi2Boolean;
                Status::Ok
            }
            Err(s) => s,
        }
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component.
pub unsafe fn set_time<M: ModelExchange>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, |inst| inst.set_time(t)) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `x` an array of `nx` elements.
pub unsafe fn set_continuous_states<M: ModelExchange>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for `x`.
        let Some(x) = (unsafe { slice(x, nx) }) else {
            return null_array(inst, Call::SetContinuousStates);
        };
        inst.set_continuous_states(x)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// The three calls that fill an array of nx (or ni) reals.
///
/// # Safety
/// `c` as the [module](super) says of a component; `out` an output array of `n` elements.
unsafe fn fill<M: ModelExchange>(
    c: fmi2Component,
    call: Call,
    (out, n): (*mut fmi2Real, usize),
    op: impl FnOnce(&mut Instance<M>, &mut [f64]) -> Status,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the caller's contract for `out`.
        let Some(out) = (unsafe { slice_mut(out, n) }) else {
            return null_array(inst, call);
        };
        op(inst, out)
    };
    // SAFETY: the caller's contract for `c`.
    unsafe { with::<M>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `dx` an output array of `nx` elements.
pub unsafe fn get_derivatives<M: ModelExchange>(
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    let op = |inst: &mut Instance<M>, dx: &mut [f64]| inst.get_derivatives(dx);
    // SAFETY: the caller's contract.
    unsafe { fill(c, Call::GetDerivatives, (dx, nx), op) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `x` an output array of `nx` elements.
pub unsafe fn get_continuous_states<M: ModelExchange>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    let op = |inst: &mut Instance<M>, x: &mut [f64]| inst.get_continuous_states(x);
    // SAFETY: the caller's contract.
    unsafe { fill(c, Call::GetContinuousStates, (x, nx), op) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `x` an output array of `nx` elements.
pub unsafe fn get_nominals_of_continuous_states<M: ModelExchange>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    let op = |inst: &mut Instance<M>, x: &mut [f64]| inst.get_nominals(x);
    // SAFETY: the caller's contract.
    unsafe { fill(c, Call::GetNominalsOfContinuousStates, (x, nx), op) }
}

/// # Safety
/// `c` as the [module](super) says of a component; `z` an output array of `ni` elements.
pub unsafe fn get_event_indicators<M: ModelExchange>(
    c: fmi2Component,
    z: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    let op = |inst: &mut Instance<M>, z: &mut [f64]| inst.get_event_indicators(z.len());
    // SAFETY: the caller's contract.
    unsafe { fill(c, Call::GetEventIndicators, (z, ni), op) }
}

/// fmi2GetDirectionalDerivative: the model's partial derivatives in a model-exchange instance;
/// in a co-simulation instance not offered (`providesDirectionalDerivative` is false in
/// `<CoSimulation>`).
///
/// # Safety
/// `c` as the [module](super) says of a component; `unknowns` and `dz` arrays of `nz`
/// elements (`dz` an output), `knowns` and `dv` arrays of `nv` elements.
pub unsafe fn get_directional_derivative<M: ModelExchange>(
    c: fmi2Component,
    (unknowns, nz): (*const fmi2ValueReference, usize),
    (knowns, nv): (*const fmi2ValueReference, usize),
    dv: *const fmi2Real,
    dz: *mut fmi2Real,
) -> fmi2Status {
    const CALL: Call = Call::GetDirectionalDerivative;
    let body = |inst: &mut Instance<M>| {
        if inst.interface() == Interface::CoSimulation {
            return inst.unsupported(CALL, "providesDirectionalDerivative of <CoSimulation>");
        }
        // SAFETY: the caller's contract for the four arrays.
        let arrays = unsafe {
            (
                slice(unknowns, nz),
                slice(knowns, nv),
                slice(dv, nv),
                slice_mut(dz, nz),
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
