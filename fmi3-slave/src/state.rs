//! The FMI 3.0 co-simulation call-order rules: one mask of allowed states per function and one
//! check, as the FMI 2.0 layer's table (fmi2-slave/src/state.rs) and the Reference FMUs'
//! ASSERT_STATE. The states are the shared core's ([`SlaveState`], named as FMI 3.0 names them
//! by [`crate::state_name`]): without event mode, early return or clocks, a co-simulation
//! instance is Instantiated, in Initialization Mode, in Step Mode (after a discarded step: not
//! steppable again until restored), Terminated, or Fatal after a panic.

use fmi2_slave::SlaveState;

const fn bit(s: SlaveState) -> u8 {
    1 << s as u8
}

const INST: u8 = bit(SlaveState::Instantiated);
const INIT: u8 = bit(SlaveState::InitializationMode);
const STEP: u8 = bit(SlaveState::StepComplete);
const DISC: u8 = bit(SlaveState::StepFailed);
const TERM: u8 = bit(SlaveState::Terminated);
const LIVE: u8 = INST | INIT | STEP | DISC | TERM;
const GET: u8 = INIT | STEP | DISC | TERM;
const SET: u8 = INST | INIT | STEP;
/// A function of an interface or capability this FMU does not have: refused in every state,
/// with the reason (the row's text) rather than the state in the log.
const NEVER: u8 = 0;

/// Writes [`Call`] from one table: each row is the exported C function's name without `fmi3`,
/// its mask, and for a function not offered, why (what the description declares instead).
macro_rules! calls {
    ($($name:ident => $mask:expr $(, $why:literal)?;)*) => {
        /// Every exported FMI 3.0 function that takes an instance, but fmi3FreeInstance (allowed
        /// in every state, so it has no row).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Call {
            $($name,)*
        }

        impl Call {
            /// Every call, in the order of the table.
            pub const ALL: &[Call] = &[$(Call::$name,)*];

            const fn mask(self) -> u8 {
                match self {
                    $(Call::$name => $mask,)*
                }
            }

            /// The exported C function's name, as the log says it.
            pub const fn c_name(self) -> &'static str {
                match self {
                    $(Call::$name => concat!("fmi3", stringify!($name)),)*
                }
            }

            /// Why the function is not offered, `None` if it is.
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

// FMI 3.0 section 4.2 (co-simulation), restricted to the states this synchronous slave has.
calls! {
    SetDebugLogging => LIVE;
    EnterInitializationMode => INST;
    ExitInitializationMode => INIT;
    Terminate => STEP | DISC;
    Reset => LIVE;
    GetFloat32 => GET;
    GetFloat64 => GET;
    GetInt8 => GET;
    GetUInt8 => GET;
    GetInt16 => GET;
    GetUInt16 => GET;
    GetInt32 => GET;
    GetUInt32 => GET;
    GetInt64 => GET;
    GetUInt64 => GET;
    GetBoolean => GET;
    GetString => GET;
    GetBinary => GET;
    SetFloat32 => SET;
    SetFloat64 => SET;
    SetInt8 => SET;
    SetUInt8 => SET;
    SetInt16 => SET;
    SetUInt16 => SET;
    SetInt32 => SET;
    SetUInt32 => SET;
    SetInt64 => SET;
    SetUInt64 => SET;
    SetBoolean => SET;
    SetString => SET;
    SetBinary => SET;
    GetFMUState => LIVE;
    SetFMUState => LIVE;
    FreeFMUState => LIVE;
    SerializedFMUStateSize => LIVE;
    SerializeFMUState => LIVE;
    DeserializeFMUState => LIVE;
    DoStep => STEP;
    GetNumberOfVariableDependencies => NEVER, "providesPerElementDependencies is false: the dependencies are those of <ModelStructure>";
    GetVariableDependencies => NEVER, "providesPerElementDependencies is false: the dependencies are those of <ModelStructure>";
    GetDirectionalDerivative => NEVER, "providesDirectionalDerivative is false: the co-simulation model has no Jacobian to offer";
    GetAdjointDerivative => NEVER, "providesAdjointDerivatives is false";
    EnterConfigurationMode => NEVER, "the FMU has no structural parameters";
    ExitConfigurationMode => NEVER, "the FMU has no structural parameters";
    GetClock => NEVER, "the FMU has no clocks";
    SetClock => NEVER, "the FMU has no clocks";
    GetIntervalDecimal => NEVER, "the FMU has no clocks";
    GetIntervalFraction => NEVER, "the FMU has no clocks";
    GetShiftDecimal => NEVER, "the FMU has no clocks";
    GetShiftFraction => NEVER, "the FMU has no clocks";
    SetIntervalDecimal => NEVER, "the FMU has no clocks";
    SetIntervalFraction => NEVER, "the FMU has no clocks";
    SetShiftDecimal => NEVER, "the FMU has no clocks";
    SetShiftFraction => NEVER, "the FMU has no clocks";
    EvaluateDiscreteStates => NEVER, "hasEventMode is false (and providesEvaluateDiscreteStates)";
    UpdateDiscreteStates => NEVER, "hasEventMode is false: the load steps happen inside fmi3DoStep";
    EnterEventMode => NEVER, "hasEventMode is false: the load steps happen inside fmi3DoStep";
    EnterStepMode => NEVER, "hasEventMode is false: fmi3ExitInitializationMode enters Step Mode";
    GetOutputDerivatives => NEVER, "maxOutputDerivativeOrder is 0";
    ActivateModelPartition => NEVER, "the FMU has no scheduled-execution interface";
    EnterContinuousTimeMode => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
    CompletedIntegratorStep => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
    SetTime => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
    SetContinuousStates => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
    GetContinuousStateDerivatives => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
    GetEventIndicators => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
    GetContinuousStates => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
    GetNominalsOfContinuousStates => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
    GetNumberOfEventIndicators => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
    GetNumberOfContinuousStates => NEVER, "the FMI 3.0 archive has no <ModelExchange> interface";
}

impl Call {
    /// Whether the call is allowed in `state`.
    pub const fn allowed_in(self, state: SlaveState) -> bool {
        self.mask() & bit(state) != 0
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

    #[test]
    fn what_is_not_offered_is_never_allowed_and_says_why() {
        let refused: Vec<_> = Call::ALL
            .iter()
            .filter(|c| c.not_offered().is_some())
            .collect();
        assert_eq!(refused.len(), 32);
        for call in refused {
            for s in [
                Instantiated,
                InitializationMode,
                StepComplete,
                StepFailed,
                Terminated,
            ] {
                assert!(!call.allowed_in(s), "{call:?} in {s:?}");
            }
        }
        assert_eq!(
            Call::GetDirectionalDerivative.c_name(),
            "fmi3GetDirectionalDerivative"
        );
        assert!(Call::DoStep.not_offered().is_none());
        assert_eq!(Call::ALL.len(), 70);
    }
}
