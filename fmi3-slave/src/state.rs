//! The FMI 3.0 call-order rules of co-simulation and model exchange: one mask of allowed states
//! and one interface per function, and one check, as the FMI 2.0 layer's table
//! (fmi2-slave/src/state.rs) and the Reference FMUs' ASSERT_STATE. The states are the shared
//! core's ([`SlaveState`], named as FMI 3.0 names them by [`crate::state_name`]): without event
//! mode, early return or clocks, a co-simulation instance is Instantiated, in Initialization
//! Mode, in Step Mode (after a discarded step: not steppable again until restored), Terminated,
//! or Fatal after a panic; a model-exchange instance is in Event Mode or Continuous-Time Mode
//! instead of Step Mode.

use fmi2_slave::standard::masks::*;
use fmi2_slave::{DirectionalArgs, FmuInfo, Interface, Log, Model, SlaveState, Standard, Words};

/// The evaluation of the model equations in model exchange (FMI 3.0 section 3.2).
const EVAL: u8 = INIT | EVENT | CONT | TERM;

// FMI 3.0 sections 3.2 (model exchange) and 4.2 (co-simulation), restricted to the states this
// synchronous FMU has. A model-exchange instance is never in Step Mode and a co-simulation one
// never in Event or Continuous-Time Mode, so the masks keep each interface's functions apart
// but in the states both share, where the interface column does.
fmi2_slave::__call_table! { "fmi3";
    SetDebugLogging => LIVE, Both as set_debug_logging;
    EnterInitializationMode => INST, Both;
    ExitInitializationMode => INIT, Both as exit_initialization_mode;
    Terminate => STEP | FAIL | EVENT | CONT, Both as terminate;
    Reset => LIVE, Both as reset;
    [GetFloat32, GetFloat64, GetInt8, GetUInt8, GetInt16, GetUInt16, GetInt32, GetUInt32, GetInt64, GetUInt64, GetBoolean, GetString, GetBinary] => GET, Both;
    [SetFloat32, SetFloat64, SetInt8, SetUInt8, SetInt16, SetUInt16, SetInt32, SetUInt32, SetInt64, SetUInt64, SetBoolean, SetString, SetBinary] => SET, Both;
    GetFMUState => LIVE, Both as get_fmu_state;
    SetFMUState => LIVE, Both as set_fmu_state;
    [FreeFMUState, SerializedFMUStateSize, SerializeFMUState, DeserializeFMUState] => LIVE, Both;
    DoStep => STEP, Cs as do_step, "the importer's solver integrates a model-exchange instance";
    GetNumberOfVariableDependencies => NEVER, Both, "providesPerElementDependencies is false: the dependencies are those of <ModelStructure>";
    GetVariableDependencies => NEVER, Both, "providesPerElementDependencies is false: the dependencies are those of <ModelStructure>";
    GetDirectionalDerivative => EVAL, Me as get_directional_derivative, "providesDirectionalDerivatives is false in <CoSimulation>: the co-simulation step has no Jacobian to offer (a model-exchange instance of a model with its Jacobian has it)";
    GetAdjointDerivative => NEVER, Both, "providesAdjointDerivatives is false";
    EnterConfigurationMode => NEVER, Both, "the FMU has no structural parameters";
    ExitConfigurationMode => NEVER, Both, "the FMU has no structural parameters";
    GetClock => NEVER, Both, "the FMU has no clocks";
    SetClock => NEVER, Both, "the FMU has no clocks";
    GetIntervalDecimal => NEVER, Both, "the FMU has no clocks";
    GetIntervalFraction => NEVER, Both, "the FMU has no clocks";
    GetShiftDecimal => NEVER, Both, "the FMU has no clocks";
    GetShiftFraction => NEVER, Both, "the FMU has no clocks";
    SetIntervalDecimal => NEVER, Both, "the FMU has no clocks";
    SetIntervalFraction => NEVER, Both, "the FMU has no clocks";
    SetShiftDecimal => NEVER, Both, "the FMU has no clocks";
    SetShiftFraction => NEVER, Both, "the FMU has no clocks";
    EvaluateDiscreteStates => NEVER, Both, "providesEvaluateDiscreteStates is false (and hasEventMode of <CoSimulation>)";
    UpdateDiscreteStates => EVENT, Me as event_iteration, "hasEventMode is false in <CoSimulation>: the load steps happen inside fmi3DoStep";
    EnterEventMode => CONT, Me as enter_event_mode, "hasEventMode is false in <CoSimulation>: the load steps happen inside fmi3DoStep";
    EnterStepMode => NEVER, Both, "hasEventMode is false: fmi3ExitInitializationMode enters Step Mode";
    GetOutputDerivatives => NEVER, Both, "maxOutputDerivativeOrder is 0";
    ActivateModelPartition => NEVER, Both, "the FMU has no scheduled-execution interface";
    EnterContinuousTimeMode => EVENT, Me as enter_continuous_time_mode;
    CompletedIntegratorStep => CONT, Me as completed_integrator_step;
    SetTime => EVENT | CONT, Me as set_time;
    SetContinuousStates => CONT, Me as set_continuous_states;
    GetContinuousStateDerivatives => EVAL, Me as get_derivatives;
    GetEventIndicators => EVAL, Me as get_event_indicators;
    GetContinuousStates => EVAL, Me as get_continuous_states;
    GetNominalsOfContinuousStates => EVAL, Me as get_nominals;
    GetNumberOfEventIndicators => LIVE, Me;
    GetNumberOfContinuousStates => LIVE, Me;
}

/// Marks the tags of this layer: the FMI 2.0 layer's tags are hashes of the model identifier,
/// these the address of the model's description (unique per model and loaded binary, and
/// computed for free) with this odd pattern folded in, so a tag is odd, never the (even) mark
/// of a freed instance.
const FMI3_MARK: u64 = 0x3f3f_f3f3_3f3f_f3f3;

/// The FMI 3.0 front end, as fmi2-slave's layer for both standards sees it.
pub struct Fmi3;

impl Standard for Fmi3 {
    type Call = Call;
    type Extra = Box<crate::logger::Bridge>;

    const WORDS: Words = Words {
        nx: "nContinuousStates",
        ni: "nEventIndicators",
        no_indicators: "no <EventIndicator> in <ModelStructure>",
        directional: DirectionalArgs::new("unknowns", "knowns", "seed"),
        null_array: "an array argument is NULL or misaligned with a nonzero count",
    };

    /// A function not offered says why (the row's text) rather than that the state is wrong;
    /// one of the other interface says which interface this instance is of.
    #[cold]
    #[inline(never)]
    fn refuse(call: Call, interface: Interface, state: SlaveState, log: &mut Log) {
        let why = call.not_offered().filter(|_| state != SlaveState::Fatal);
        let name = call.c_name();
        match why {
            Some(why) if call.never_offered() => {
                log.error(format_args!("{name}: not supported: {why}"))
            }
            _ if !call.belongs_to(interface) && state != SlaveState::Fatal => {
                let why = why.map(|w| format!(" ({w})")).unwrap_or_default();
                log.error(format_args!(
                    "{name} is not available in a {} instance{why}",
                    interface.name()
                ))
            }
            _ => log.error(format_args!(
                "{name} is not allowed in state {}",
                crate::state_name(state)
            )),
        }
    }

    fn state_name(state: SlaveState) -> &'static str {
        crate::state_name(state)
    }

    #[inline]
    fn tag<M: Model>() -> u64 {
        (M::info() as *const FmuInfo as u64) ^ FMI3_MARK
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use SlaveState::*;

    /// (call, state, allowed): the co-simulation sequence of FMI 3.0 section 4.2 and the calls
    /// it rules out, then the model-exchange sequence.
    const CASES: &[(Call, SlaveState, bool)] = &[
        (Call::SetFloat64, Instantiated, true),
        (Call::EnterInitializationMode, Instantiated, true),
        (Call::GetFloat64, InitializationMode, true),
        (Call::ExitInitializationMode, InitializationMode, true),
        (Call::DoStep, StepComplete, true),
        (Call::SetInt64, StepComplete, true),
        (Call::Terminate, StepComplete, true),
        (Call::GetFloat64, Terminated, true),
        (Call::Reset, Terminated, true),
        (Call::SetFMUState, StepFailed, true),
        (Call::DoStep, Instantiated, false),
        (Call::DoStep, InitializationMode, false),
        (Call::DoStep, StepFailed, false),
        (Call::GetFloat64, Instantiated, false),
        (Call::SetFloat64, Terminated, false),
        (Call::EnterInitializationMode, StepComplete, false),
        (Call::ExitInitializationMode, StepComplete, false),
        // The model-exchange sequence of FMI 3.0 section 3.2: initialization ends in Event
        // Mode, the event iteration, Continuous-Time Mode and back.
        (Call::UpdateDiscreteStates, EventMode, true),
        (Call::SetTime, EventMode, true),
        (Call::SetFloat64, EventMode, true),
        (Call::EnterContinuousTimeMode, EventMode, true),
        (Call::SetTime, ContinuousTimeMode, true),
        (Call::SetContinuousStates, ContinuousTimeMode, true),
        (
            Call::GetContinuousStateDerivatives,
            ContinuousTimeMode,
            true,
        ),
        (Call::GetDirectionalDerivative, ContinuousTimeMode, true),
        (Call::CompletedIntegratorStep, ContinuousTimeMode, true),
        (Call::EnterEventMode, ContinuousTimeMode, true),
        (Call::GetContinuousStates, InitializationMode, true),
        (Call::GetNumberOfContinuousStates, Instantiated, true),
        (Call::Terminate, EventMode, true),
        (Call::GetContinuousStateDerivatives, Terminated, true),
        (Call::SetContinuousStates, EventMode, false),
        (Call::CompletedIntegratorStep, EventMode, false),
        (Call::UpdateDiscreteStates, ContinuousTimeMode, false),
        (Call::EnterContinuousTimeMode, ContinuousTimeMode, false),
        (Call::EnterEventMode, EventMode, false),
        (Call::SetTime, InitializationMode, false),
        (Call::GetContinuousStateDerivatives, Instantiated, false),
        (Call::DoStep, EventMode, false),
        (Call::DoStep, ContinuousTimeMode, false),
    ];

    #[test]
    fn the_table_allows_both_sequences_and_nothing_after_a_panic() {
        for &(call, state, allowed) in CASES {
            assert_eq!(call.allowed_in(state), allowed, "{call:?} in {state:?}");
        }
        assert!(Call::ALL.iter().all(|c| !c.allowed_in(Fatal)));
    }

    #[test]
    fn each_interface_has_its_functions_and_the_others_say_why_not() {
        use Interface::*;
        assert!(Call::DoStep.belongs_to(CoSimulation) && !Call::DoStep.belongs_to(ModelExchange));
        for call in [
            Call::SetTime,
            Call::UpdateDiscreteStates,
            Call::GetDirectionalDerivative,
            Call::GetNumberOfContinuousStates,
        ] {
            assert!(call.belongs_to(ModelExchange) && !call.belongs_to(CoSimulation));
        }
        assert!(
            Call::GetFloat64.belongs_to(CoSimulation) && Call::GetFloat64.belongs_to(ModelExchange)
        );
        // What a co-simulation instance refuses of its capabilities, it says why.
        for call in [
            Call::UpdateDiscreteStates,
            Call::EnterEventMode,
            Call::GetDirectionalDerivative,
        ] {
            assert!(call.not_offered().is_some(), "{call:?}");
        }
    }

    #[test]
    fn what_is_not_offered_is_never_allowed_and_says_why() {
        let never: Vec<_> = Call::ALL.iter().filter(|c| c.mask() == NEVER).collect();
        assert_eq!(never.len(), 19);
        for call in never {
            assert!(call.not_offered().is_some(), "{call:?}");
        }
        assert_eq!(
            Call::GetDirectionalDerivative.c_name(),
            "fmi3GetDirectionalDerivative"
        );
        assert!(Call::GetFloat64.not_offered().is_none());
        assert_eq!(Call::ALL.len(), 70);
    }
}
