//! The FMI 2.0 co-simulation call-order state machine: one mask of allowed states per call and
//! one check, so every rule lives in a single table.

/// States of a co-simulation slave (FMI 2.0 section 4.2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlaveState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    /// After a panic inside the FMU: only fmi2FreeInstance is allowed.
    Fatal,
}

impl SlaveState {
    const fn bit(self) -> u8 {
        1 << self as u8
    }

    pub fn name(self) -> &'static str {
        match self {
            SlaveState::Instantiated => "Instantiated",
            SlaveState::InitializationMode => "InitializationMode",
            SlaveState::StepComplete => "StepComplete",
            SlaveState::StepFailed => "StepFailed",
            SlaveState::Terminated => "Terminated",
            SlaveState::Fatal => "Fatal",
        }
    }
}

const INST: u8 = SlaveState::Instantiated.bit();
const INIT: u8 = SlaveState::InitializationMode.bit();
const STEP: u8 = SlaveState::StepComplete.bit();
const FAIL: u8 = SlaveState::StepFailed.bit();
const TERM: u8 = SlaveState::Terminated.bit();
const LIVE: u8 = INST | INIT | STEP | FAIL | TERM;

/// Writes [`Call`] from one table: each row is the exported C function's name without its
/// `fmi2` prefix and the states in which the standard allows it, so the name in the log, the
/// variant and the mask are written once, like the Reference FMUs' `ASSERT_STATE(GetReal)`.
macro_rules! calls {
    ($($name:ident => $mask:expr,)*) => {
        /// Every exported FMI function that takes an instance, but fmi2FreeInstance (allowed
        /// in every state, so it has no row).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Call {
            $($name,)*
        }

        impl Call {
            /// Every call, in the order of the table.
            pub const ALL: &[Call] = &[$(Call::$name,)*];

            /// States in which the standard allows this call.
            const fn mask(self) -> u8 {
                match self {
                    $(Call::$name => $mask,)*
                }
            }

            /// The exported C function's name, as the log says it.
            pub const fn c_name(self) -> &'static str {
                match self {
                    $(Call::$name => concat!("fmi2", stringify!($name)),)*
                }
            }
        }
    };
}

// The FMI 2.0 co-simulation state table (section 4.2.4), with the states this synchronous
// slave has: it never enters stepInProgress or stepCanceled, and its Fatal is the standard's.
calls! {
    SetDebugLogging => LIVE,
    SetupExperiment => INST,
    EnterInitializationMode => INST,
    ExitInitializationMode => INIT,
    Terminate => STEP | FAIL,
    Reset => LIVE,
    GetReal => GET,
    GetInteger => GET,
    GetBoolean => GET,
    GetString => GET,
    SetReal => SET,
    SetInteger => SET,
    SetBoolean => SET,
    SetString => SET,
    GetFMUstate => LIVE,
    SetFMUstate => LIVE,
    FreeFMUstate => LIVE,
    SerializedFMUstateSize => LIVE,
    SerializeFMUstate => LIVE,
    DeSerializeFMUstate => LIVE,
    GetDirectionalDerivative => INIT | STEP | FAIL | TERM,
    SetRealInputDerivatives => INST | INIT | STEP,
    GetRealOutputDerivatives => STEP | FAIL | TERM,
    DoStep => STEP,
    // The standard allows it only in stepInProgress, which a slave whose doStep never returns
    // fmi2Pending never enters; a master that calls it while a step "runs" (StepComplete) is
    // told which capability is missing rather than that the state is wrong.
    CancelStep => STEP,
    GetStatus => STATUS,
    GetRealStatus => STATUS,
    GetIntegerStatus => STATUS,
    GetBooleanStatus => STATUS,
    GetStringStatus => STATUS,
}

const GET: u8 = INIT | STEP | FAIL | TERM;
const SET: u8 = INST | INIT | STEP;
const STATUS: u8 = STEP | FAIL | TERM;

impl Call {
    /// Whether the call is allowed in `state`.
    pub const fn allowed_in(self, state: SlaveState) -> bool {
        self.mask() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_standard_call_sequence_is_allowed() {
        use SlaveState::*;
        assert!(Call::SetupExperiment.allowed_in(Instantiated));
        assert!(Call::SetReal.allowed_in(Instantiated));
        assert!(Call::EnterInitializationMode.allowed_in(Instantiated));
        assert!(Call::GetReal.allowed_in(InitializationMode));
        assert!(Call::ExitInitializationMode.allowed_in(InitializationMode));
        assert!(Call::DoStep.allowed_in(StepComplete));
        assert!(Call::Terminate.allowed_in(StepComplete));
        assert!(Call::GetReal.allowed_in(Terminated));
        assert!(Call::Reset.allowed_in(Terminated));
    }

    #[test]
    fn out_of_order_calls_are_not() {
        use SlaveState::*;
        assert!(!Call::DoStep.allowed_in(Instantiated));
        assert!(!Call::DoStep.allowed_in(InitializationMode));
        assert!(!Call::DoStep.allowed_in(StepFailed));
        assert!(!Call::DoStep.allowed_in(Terminated));
        assert!(!Call::GetReal.allowed_in(Instantiated));
        assert!(!Call::SetReal.allowed_in(Terminated));
        assert!(!Call::SetupExperiment.allowed_in(StepComplete));
        assert!(!Call::ExitInitializationMode.allowed_in(Instantiated));
        for call in [
            Call::GetReal,
            Call::SetString,
            Call::DoStep,
            Call::Reset,
            Call::Terminate,
        ] {
            assert!(!call.allowed_in(Fatal), "{call:?} after a panic");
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
        assert_eq!(Call::ALL.len(), 30);
    }

    #[test]
    fn nothing_but_fmi2_free_instance_is_allowed_after_a_panic() {
        for &call in Call::ALL {
            assert!(!call.allowed_in(SlaveState::Fatal), "{call:?}");
        }
    }
}
