//! The FMI 3.0 call-order rules of co-simulation and model exchange: one mask of allowed states
//! and one interface per function, and one check, as the FMI 2.0 layer's table
//! (fmi2-slave/src/state.rs) and the Reference FMUs' ASSERT_STATE. The states are the shared
//! core's ([`SlaveState`], named as FMI 3.0 names them by [`crate::state_name`]): without event
//! mode, early return or clocks, a co-simulation instance is Instantiated, in Initialization
//! Mode, in Step Mode (after a discarded step: not steppable again until restored), Terminated,
//! or Fatal after a panic; a model-exchange instance is in Event Mode or Continuous-Time Mode
//! instead of Step Mode.

use fmi2_slave::{Interface, SlaveState};

const fn bit(s: SlaveState) -> u16 {
    1 << s as u16
}

const INST: u16 = bit(SlaveState::Instantiated);
const INIT: u16 = bit(SlaveState::InitializationMode);
const STEP: u16 = bit(SlaveState::StepComplete);
const DISC: u16 = bit(SlaveState::StepFailed);
const TERM: u16 = bit(SlaveState::Terminated);
const EVENT: u16 = bit(SlaveState::EventMode);
const CONT: u16 = bit(SlaveState::ContinuousTimeMode);
const LIVE: u16 = INST | INIT | STEP | DISC | TERM | EVENT | CONT;
const GET: u16 = INIT | STEP | DISC | TERM | EVENT | CONT;
const SET: u16 = INST | INIT | STEP | EVENT | CONT;
/// The evaluation of the model equations in model exchange (FMI 3.0 section 3.2).
const EVAL: u16 = INIT | EVENT | CONT | TERM;
/// A function of an interface or capability this FMU does not have: refused in every state,
/// with the reason (the row's text) rather than the state in the log.
const NEVER: u16 = 0;

/// Which interfaces a function belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Of {
    Both,
    Cs,
    Me,
}

/// Writes [`Call`] from one table: each row is the exported C function's name without `fmi3`,
/// its mask, the interfaces it belongs to, and why it is refused where it is not offered (in
/// every state, or in an instance of the other interface: what the description declares
/// instead).
macro_rules! calls {
    ($($name:ident => $mask:expr, $of:ident $(, $why:literal)?;)*) => {
        /// Every exported FMI 3.0 function that takes an instance, but fmi3FreeInstance (allowed
        /// in every state, so it has no row).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Call {
            $($name,)*
        }

        impl Call {
            /// Every call, in the order of the table.
            pub const ALL: &[Call] = &[$(Call::$name,)*];

            const fn mask(self) -> u16 {
                match self {
                    $(Call::$name => $mask,)*
                }
            }

            const fn of(self) -> Of {
                match self {
                    $(Call::$name => Of::$of,)*
                }
            }

            /// The exported C function's name, as the log says it.
            pub const fn c_name(self) -> &'static str {
                match self {
                    $(Call::$name => concat!("fmi3", stringify!($name)),)*
                }
            }

            /// Why the function is not offered: in any state (a row of mask 0), or in an
            /// instance of the other interface (what the description declares instead there).
            pub const fn not_offered(self) -> Option<&'static str> {
                match self {
                    $(Call::$name => calls!(@why $($why)?),)*
                }
            }
        }
    };
    (@why) => { None };
    (@why $why:literal) => { Some($why) };
}

// FMI 3.0 sections 3.2 (model exchange) and 4.2 (co-simulation), restricted to the states this
// synchronous FMU has. A model-exchange instance is never in Step Mode and a co-simulation one
// never in Event or Continuous-Time Mode, so the masks keep each interface's functions apart
// but in the states both share, where the interface column does.
calls! {
    SetDebugLogging => LIVE, Both;
    EnterInitializationMode => INST, Both;
    ExitInitializationMode => INIT, Both;
    Terminate => STEP | DISC | EVENT | CONT, Both;
    Reset => LIVE, Both;
    GetFloat32 => GET, Both;
    GetFloat64 => GET, Both;
    GetInt8 => GET, Both;
    GetUInt8 => GET, Both;
    GetInt16 => GET, Both;
    GetUInt16 => GET, Both;
    GetInt32 => GET, Both;
    GetUInt32 => GET, Both;
    GetInt64 => GET, Both;
    GetUInt64 => GET, Both;
    GetBoolean => GET, Both;
    GetString => GET, Both;
    GetBinary => GET, Both;
    SetFloat32 => SET, Both;
    SetFloat64 => SET, Both;
    SetInt8 => SET, Both;
    SetUInt8 => SET, Both;
    SetInt16 => SET, Both;
    SetUInt16 => SET, Both;
    SetInt32 => SET, Both;
    SetUInt32 => SET, Both;
    SetInt64 => SET, Both;
    SetUInt64 => SET, Both;
    SetBoolean => SET, Both;
    SetString => SET, Both;
    SetBinary => SET, Both;
    GetFMUState => LIVE, Both;
    SetFMUState => LIVE, Both;
    FreeFMUState => LIVE, Both;
    SerializedFMUStateSize => LIVE, Both;
    SerializeFMUState => LIVE, Both;
    DeserializeFMUState => LIVE, Both;
    DoStep => STEP, Cs, "the importer's solver integrates a model-exchange instance";
    GetNumberOfVariableDependencies => NEVER, Both, "providesPerElementDependencies is false: the dependencies are those of <ModelStructure>";
    GetVariableDependencies => NEVER, Both, "providesPerElementDependencies is false: the dependencies are those of <ModelStructure>";
    GetDirectionalDerivative => EVAL, Me, "providesDirectionalDerivatives is false in <CoSimulation>: the co-simulation step has no Jacobian to offer (a model-exchange instance of a model with its Jacobian has it)";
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
    UpdateDiscreteStates => EVENT, Me, "hasEventMode is false in <CoSimulation>: the load steps happen inside fmi3DoStep";
    EnterEventMode => CONT, Me, "hasEventMode is false in <CoSimulation>: the load steps happen inside fmi3DoStep";
    EnterStepMode => NEVER, Both, "hasEventMode is false: fmi3ExitInitializationMode enters Step Mode";
    GetOutputDerivatives => NEVER, Both, "maxOutputDerivativeOrder is 0";
    ActivateModelPartition => NEVER, Both, "the FMU has no scheduled-execution interface";
    EnterContinuousTimeMode => EVENT, Me;
    CompletedIntegratorStep => CONT, Me;
    SetTime => EVENT | CONT, Me;
    SetContinuousStates => CONT, Me;
    GetContinuousStateDerivatives => EVAL, Me;
    GetEventIndicators => EVAL, Me;
    GetContinuousStates => EVAL, Me;
    GetNominalsOfContinuousStates => EVAL, Me;
    GetNumberOfEventIndicators => LIVE, Me;
    GetNumberOfContinuousStates => LIVE, Me;
}

impl Call {
    /// Whether the call is allowed in `state`.
    #[inline]
    pub const fn allowed_in(self, state: SlaveState) -> bool {
        self.mask() & bit(state) != 0
    }

    /// Whether the call is refused in every state (a function or capability the FMU does not
    /// have at all).
    pub const fn never_offered(self) -> bool {
        self.mask() == NEVER
    }

    /// Whether the call is a function of `interface`.
    #[inline]
    pub const fn belongs_to(self, interface: Interface) -> bool {
        matches!(
            (self.of(), interface),
            (Of::Both, _) | (Of::Cs, Interface::CoSimulation) | (Of::Me, Interface::ModelExchange)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use SlaveState::*;

    /// (call, state, allowed): the co-simulation sequence of FMI 3.0 section 4.2, and the calls
    /// it rules out.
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
    ];

    #[test]
    fn the_table_allows_the_co_simulation_sequence_and_nothing_after_a_panic() {
        for &(call, state, allowed) in CASES {
            assert_eq!(call.allowed_in(state), allowed, "{call:?} in {state:?}");
        }
        assert!(Call::ALL.iter().all(|c| !c.allowed_in(Fatal)));
    }

    /// The model-exchange sequence of FMI 3.0 section 3.2: initialization ends in Event Mode,
    /// the event iteration, Continuous-Time Mode and back.
    const ME_CASES: &[(Call, SlaveState, bool)] = &[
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
    fn the_table_allows_the_model_exchange_sequence() {
        for &(call, state, allowed) in ME_CASES {
            assert_eq!(call.allowed_in(state), allowed, "{call:?} in {state:?}");
        }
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
