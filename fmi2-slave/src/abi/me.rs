//! The model-exchange functions: event and continuous-time mode, time, the continuous states
//! and their derivatives, and the directional derivative of a model-exchange instance.

use super::guard::{null_array, slice, slice_mut, with};
use super::shared;
use crate::sys::*;
use crate::{Call, Fmi2, Instance, Interface, ModelExchange, Status};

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
        match inst.event_iteration() {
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
    unsafe { with::<M, Fmi2>(c, body) }
}

/// # Safety
/// `c` as the [module](super) says of a component; the two flags outputs of one fmi2Boolean.
pub unsafe fn completed_integrator_step<M: ModelExchange>(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { shared::completed_integrator_step::<M, Fmi2, _>(c, enter_event_mode, terminate) }
}

/// The four calls that fill an array of nx (or ni) reals, each one call of
/// [`shared::fill`] with its body.
macro_rules! fills {
    ($($name:ident($out:ident, $n:ident) => $call:ident, $op:expr;)*) => {$(
        /// # Safety
        /// `c` as the [module](super) says of a component; an output array of `n` elements.
        pub unsafe fn $name<M: ModelExchange>(
            c: fmi2Component,
            $out: *mut fmi2Real,
            $n: usize,
        ) -> fmi2Status {
            // SAFETY: the caller's contract.
            unsafe { shared::fill::<M, Fmi2>(c, Call::$call, ($out, $n), $op) }
        }
    )*};
}

fills! {
    get_derivatives(dx, nx) => GetDerivatives, |inst, dx| inst.get_derivatives(dx);
    get_continuous_states(x, nx) => GetContinuousStates, |inst, x| inst.get_continuous_states(x);
    get_nominals_of_continuous_states(x, nx) => GetNominalsOfContinuousStates, |inst, x| inst.get_nominals(x);
    get_event_indicators(z, ni) => GetEventIndicators, |inst, z| inst.get_event_indicators(z.len());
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
    unsafe { with::<M, Fmi2>(c, body) }
}
