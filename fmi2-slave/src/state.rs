//! The FMI 2.0 call-order state machine of co-simulation and model exchange: one mask of
//! allowed states and one interface per call, and one check, so every rule lives in a single
//! table, and the [`Standard`] that the layer written once for both standards (`instance.rs`,
//! `me.rs`, `abi/`) serves FMI 2.0 with.

use crate::standard::masks::*;
use crate::standard::{Standard, Words};
use crate::{DirectionalArgs, Interface, Log, Model, SlaveState};

// The FMI 2.0 state tables of co-simulation (section 4.2.4) and model exchange (section
// 3.2.3) in one, with the states this synchronous slave has: it never enters stepInProgress or
// stepCanceled, and its Fatal is the standard's. A model-exchange instance is never in
// StepComplete or StepFailed and a co-simulation one never in EventMode or ContinuousTimeMode,
// so the masks keep each interface's calls apart but in the states both share, where the
// interface column does.
crate::__call_table! { "fmi2";
    SetDebugLogging => LIVE, Both as set_debug_logging;
    SetupExperiment => INST, Both;
    EnterInitializationMode => INST, Both;
    ExitInitializationMode => INIT, Both as exit_initialization_mode;
    Terminate => STEP | FAIL | EVENT | CONT, Both as terminate;
    Reset => LIVE, Both as reset;
    [GetReal, GetInteger, GetBoolean, GetString] => GET, Both;
    [SetReal, SetInteger, SetBoolean, SetString] => SET, Both;
    GetFMUstate => LIVE, Both as get_fmu_state;
    SetFMUstate => LIVE, Both as set_fmu_state;
    [FreeFMUstate, SerializedFMUstateSize, SerializeFMUstate, DeSerializeFMUstate] => LIVE, Both;
    GetDirectionalDerivative => INIT | STEP | FAIL | TERM | EVENT | CONT, Both as get_directional_derivative;
    SetRealInputDerivatives => INST | INIT | STEP, Cs;
    GetRealOutputDerivatives => STEP | FAIL | TERM, Cs;
    DoStep => STEP, Cs as do_step;
    // The standard allows it only in stepInProgress, which a slave whose doStep never returns
    // fmi2Pending never enters; a master that calls it while a step "runs" (StepComplete) is
    // told which capability is missing rather than that the state is wrong.
    CancelStep => STEP, Cs;
    [GetStatus, GetRealStatus, GetIntegerStatus, GetBooleanStatus, GetStringStatus] => STATUS, Cs;
    EnterEventMode => EVENT | CONT, Me as enter_event_mode;
    NewDiscreteStates => EVENT, Me as event_iteration;
    EnterContinuousTimeMode => EVENT, Me as enter_continuous_time_mode;
    CompletedIntegratorStep => CONT, Me as completed_integrator_step;
    SetTime => EVENT | CONT, Me as set_time;
    SetContinuousStates => CONT, Me as set_continuous_states;
    GetEventIndicators => INIT | EVENT | CONT | TERM, Me as get_event_indicators;
    GetContinuousStates => INIT | EVENT | CONT | TERM, Me as get_continuous_states;
    GetDerivatives => INIT | EVENT | CONT | TERM, Me as get_derivatives;
    GetNominalsOfContinuousStates => INST | EVENT | CONT | TERM, Me as get_nominals;
}

const STATUS: u8 = STEP | FAIL | TERM;

/// The FMI 2.0 front end, as the shared layer sees it.
pub struct Fmi2;

impl Standard for Fmi2 {
    type Call = Call;
    type Extra = ();

    const WORDS: Words = Words {
        nx: "nx",
        ni: "ni",
        no_indicators: "numberOfEventIndicators = 0",
        directional: DirectionalArgs::new("vUnknown_ref", "vKnown_ref", "dvKnown"),
        null_array: "NULL array with nvr > 0",
    };

    #[cold]
    #[inline(never)]
    fn refuse(call: Call, interface: Interface, state: SlaveState, log: &mut Log) {
        if !call.belongs_to(interface) {
            log.error(format_args!(
                "{} is not a {} function: this instance was instantiated for {}",
                call.c_name(),
                match interface {
                    Interface::CoSimulation => Interface::ModelExchange.name(),
                    Interface::ModelExchange => Interface::CoSimulation.name(),
                },
                interface.name()
            ));
        } else {
            log.error(format_args!(
                "{} is not allowed in state {}",
                call.c_name(),
                state.name()
            ));
        }
    }

    fn state_name(state: SlaveState) -> &'static str {
        state.name()
    }

    /// The hash of the model identifier, computed once ([`crate::FmuInfo::new`]).
    #[inline]
    fn tag<M: Model>() -> u64 {
        M::info().instance_tag
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use SlaveState::*;

    /// (call, states it is allowed in, states it is refused in): the co-simulation sequence of
    /// FMI 2.0 section 4.2.4 and the calls out of its order; after a panic nothing; the
    /// model-exchange sequence of section 3.2.3 and the calls out of its order, and each
    /// interface's stepping calls never in the other's states.
    #[allow(clippy::type_complexity)]
    const CASES: &[(Call, &[SlaveState], &[SlaveState])] = &[
        (Call::SetupExperiment, &[Instantiated], &[StepComplete]),
        (
            Call::SetReal,
            &[Instantiated, ContinuousTimeMode],
            &[Terminated],
        ),
        (Call::EnterInitializationMode, &[Instantiated], &[]),
        (
            Call::GetReal,
            &[InitializationMode, Terminated, ContinuousTimeMode],
            &[Instantiated, Fatal],
        ),
        (
            Call::ExitInitializationMode,
            &[InitializationMode],
            &[Instantiated],
        ),
        (
            Call::DoStep,
            &[StepComplete],
            &[
                Instantiated,
                InitializationMode,
                StepFailed,
                Terminated,
                Fatal,
                ContinuousTimeMode,
                EventMode,
            ],
        ),
        (
            Call::Terminate,
            &[StepComplete, ContinuousTimeMode],
            &[Fatal],
        ),
        (Call::Reset, &[Terminated], &[Fatal]),
        (Call::SetString, &[], &[Fatal]),
        (Call::GetNominalsOfContinuousStates, &[Instantiated], &[]),
        (Call::GetContinuousStates, &[InitializationMode], &[]),
        (Call::NewDiscreteStates, &[EventMode], &[ContinuousTimeMode]),
        (
            Call::EnterContinuousTimeMode,
            &[EventMode],
            &[ContinuousTimeMode],
        ),
        (
            Call::SetTime,
            &[ContinuousTimeMode],
            &[InitializationMode, StepComplete],
        ),
        (
            Call::SetContinuousStates,
            &[ContinuousTimeMode],
            &[EventMode],
        ),
        (
            Call::GetDerivatives,
            &[ContinuousTimeMode, Terminated],
            &[Instantiated, StepComplete],
        ),
        (
            Call::CompletedIntegratorStep,
            &[ContinuousTimeMode],
            &[EventMode],
        ),
        (Call::EnterEventMode, &[ContinuousTimeMode], &[]),
    ];

    #[test]
    fn the_table_allows_both_call_sequences_and_nothing_out_of_order() {
        for &(call, allowed, refused) in CASES {
            for &state in allowed {
                assert!(call.allowed_in(state), "{call:?} in {state:?}");
            }
            for &state in refused {
                assert!(!call.allowed_in(state), "{call:?} in {state:?}");
            }
        }
    }

    #[test]
    fn each_call_is_named_as_its_c_function() {
        assert_eq!(Call::GetReal.c_name(), "fmi2GetReal");
        assert_eq!(
            Call::DeSerializeFMUstate.c_name(),
            "fmi2DeSerializeFMUstate"
        );
        assert_eq!(Call::GetStringStatus.c_name(), "fmi2GetStringStatus");
        assert_eq!(Call::ALL.len(), 40);
        assert_eq!(
            Call::GetNominalsOfContinuousStates.c_name(),
            "fmi2GetNominalsOfContinuousStates"
        );
    }

    #[test]
    fn each_interface_has_its_own_calls() {
        use Interface::*;
        assert!(Call::DoStep.belongs_to(CoSimulation));
        assert!(!Call::DoStep.belongs_to(ModelExchange));
        assert!(!Call::GetRealStatus.belongs_to(ModelExchange));
        assert!(Call::GetDerivatives.belongs_to(ModelExchange));
        assert!(!Call::GetDerivatives.belongs_to(CoSimulation));
        assert!(Call::GetReal.belongs_to(CoSimulation) && Call::GetReal.belongs_to(ModelExchange));
    }

    #[test]
    fn nothing_but_fmi2_free_instance_is_allowed_after_a_panic() {
        for &call in Call::ALL {
            assert!(!call.allowed_in(SlaveState::Fatal), "{call:?}");
        }
    }
}
