//! The FMI 2.0 call-order state machine of co-simulation and model exchange: one mask of
//! allowed states and one interface per call, and one check, so every rule lives in a single
//! table.

/// States of an instance: a co-simulation slave's (FMI 2.0 section 4.2.4) and a model-exchange
/// instance's (section 3.2.3); Instantiated, InitializationMode, Terminated and Fatal are
/// shared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlaveState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    /// After a panic inside the FMU: only fmi2FreeInstance is allowed.
    Fatal,
    /// Model exchange: event iteration (after initialization and fmi2EnterEventMode).
    EventMode,
    /// Model exchange: the importer integrates the continuous states.
    ContinuousTimeMode,
}

/// The interface an instance was instantiated for (fmi2Instantiate's fmuType).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "co-simulation",
            Interface::ModelExchange => "model exchange",
        }
    }
}

/// Which interfaces a call belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Of {
    Both,
    Cs,
    Me,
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
            SlaveState::EventMode => "EventMode",
            SlaveState::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
}

const INST: u8 = SlaveState::Instantiated.bit();
const INIT: u8 = SlaveState::InitializationMode.bit();
const STEP: u8 = SlaveState::StepComplete.bit();
const FAIL: u8 = SlaveState::StepFailed.bit();
const TERM: u8 = SlaveState::Terminated.bit();
const EVENT: u8 = SlaveState::EventMode.bit();
const CONT: u8 = SlaveState::ContinuousTimeMode.bit();
const LIVE: u8 = INST | INIT | STEP | FAIL | TERM | EVENT | CONT;

/// Writes [`Call`] from one table: each row is the exported C function's name without its
/// `fmi2` prefix, the states in which the standard allows it and the interfaces it belongs to,
/// so the name in the log, the variant and the mask are written once, like the Reference FMUs'
/// `ASSERT_STATE(GetReal)`.
macro_rules! calls {
    ($($name:ident => $mask:expr, $of:ident,)*) => {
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

            /// The interfaces this call belongs to.
            const fn of(self) -> Of {
                match self {
                    $(Call::$name => Of::$of,)*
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

// The FMI 2.0 state tables of co-simulation (section 4.2.4) and model exchange (section
// 3.2.3) in one, with the states this synchronous slave has: it never enters stepInProgress or
// stepCanceled, and its Fatal is the standard's. A model-exchange instance is never in
// StepComplete or StepFailed and a co-simulation one never in EventMode or ContinuousTimeMode,
// so the masks keep each interface's calls apart but in the states both share, where the
// interface column does.
calls! {
    SetDebugLogging => LIVE, Both,
    SetupExperiment => INST, Both,
    EnterInitializationMode => INST, Both,
    ExitInitializationMode => INIT, Both,
    Terminate => STEP | FAIL | EVENT | CONT, Both,
    Reset => LIVE, Both,
    GetReal => GET, Both,
    GetInteger => GET, Both,
    GetBoolean => GET, Both,
    GetString => GET, Both,
    SetReal => SET, Both,
    SetInteger => SET, Both,
    SetBoolean => SET, Both,
    SetString => SET, Both,
    GetFMUstate => LIVE, Both,
    SetFMUstate => LIVE, Both,
    FreeFMUstate => LIVE, Both,
    SerializedFMUstateSize => LIVE, Both,
    SerializeFMUstate => LIVE, Both,
    DeSerializeFMUstate => LIVE, Both,
    GetDirectionalDerivative => INIT | STEP | FAIL | TERM | EVENT | CONT, Both,
    SetRealInputDerivatives => INST | INIT | STEP, Cs,
    GetRealOutputDerivatives => STEP | FAIL | TERM, Cs,
    DoStep => STEP, Cs,
    // The standard allows it only in stepInProgress, which a slave whose doStep never returns
    // fmi2Pending never enters; a master that calls it while a step "runs" (StepComplete) is
    // told which capability is missing rather than that the state is wrong.
    CancelStep => STEP, Cs,
    GetStatus => STATUS, Cs,
    GetRealStatus => STATUS, Cs,
    GetIntegerStatus => STATUS, Cs,
    GetBooleanStatus => STATUS, Cs,
    GetStringStatus => STATUS, Cs,
    EnterEventMode => EVENT | CONT, Me,
    NewDiscreteStates => EVENT, Me,
    EnterContinuousTimeMode => EVENT, Me,
    CompletedIntegratorStep => CONT, Me,
    SetTime => EVENT | CONT, Me,
    SetContinuousStates => CONT, Me,
    GetEventIndicators => INIT | EVENT | CONT | TERM, Me,
    GetContinuousStates => INIT | EVENT | CONT | TERM, Me,
    GetDerivatives => INIT | EVENT | CONT | TERM, Me,
    GetNominalsOfContinuousStates => INST | EVENT | CONT | TERM, Me,
}

const GET: u8 = INIT | STEP | FAIL | TERM | EVENT | CONT;
const SET: u8 = INST | INIT | STEP | EVENT | CONT;
const STATUS: u8 = STEP | FAIL | TERM;

impl Call {
    /// Whether the call is allowed in `state`.
    #[inline]
    pub const fn allowed_in(self, state: SlaveState) -> bool {
        self.mask() & state.bit() != 0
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
        assert_eq!(Call::ALL.len(), 40);
        assert_eq!(
            Call::GetNominalsOfContinuousStates.c_name(),
            "fmi2GetNominalsOfContinuousStates"
        );
    }

    #[test]
    fn the_model_exchange_call_sequence_is_allowed() {
        use SlaveState::*;
        assert!(Call::GetNominalsOfContinuousStates.allowed_in(Instantiated));
        assert!(Call::GetContinuousStates.allowed_in(InitializationMode));
        assert!(Call::NewDiscreteStates.allowed_in(EventMode));
        assert!(Call::EnterContinuousTimeMode.allowed_in(EventMode));
        for call in [
            Call::SetTime,
            Call::SetContinuousStates,
            Call::GetDerivatives,
            Call::CompletedIntegratorStep,
            Call::EnterEventMode,
            Call::SetReal,
            Call::GetReal,
            Call::Terminate,
        ] {
            assert!(call.allowed_in(ContinuousTimeMode), "{call:?}");
        }
        assert!(Call::GetDerivatives.allowed_in(Terminated));
    }

    #[test]
    fn model_exchange_calls_out_of_order_are_not() {
        use SlaveState::*;
        assert!(!Call::SetContinuousStates.allowed_in(EventMode));
        assert!(!Call::NewDiscreteStates.allowed_in(ContinuousTimeMode));
        assert!(!Call::CompletedIntegratorStep.allowed_in(EventMode));
        assert!(!Call::SetTime.allowed_in(InitializationMode));
        assert!(!Call::GetDerivatives.allowed_in(Instantiated));
        assert!(!Call::EnterContinuousTimeMode.allowed_in(ContinuousTimeMode));
        // Each interface's stepping calls never run in the other's states.
        assert!(!Call::DoStep.allowed_in(ContinuousTimeMode));
        assert!(!Call::DoStep.allowed_in(EventMode));
        assert!(!Call::SetTime.allowed_in(StepComplete));
        assert!(!Call::GetDerivatives.allowed_in(StepComplete));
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
