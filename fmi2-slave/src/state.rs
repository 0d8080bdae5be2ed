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

/// Every FMI function that takes an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

impl Call {
    /// States in which the standard allows this call.
    const fn mask(self) -> u8 {
        match self {
            Call::SetDebugLogging | Call::Reset => LIVE,
            Call::SetupExperiment | Call::EnterInitializationMode => INST,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => STEP | FAIL,
            Call::Get => INIT | STEP | FAIL | TERM,
            Call::Set => INST | INIT | STEP,
            Call::GetFmuState | Call::SetFmuState | Call::FreeFmuState => LIVE,
            Call::SerializedFmuStateSize | Call::SerializeFmuState | Call::DeSerializeFmuState => {
                LIVE
            }
            Call::GetDirectionalDerivative => INIT | STEP | FAIL | TERM,
            Call::SetRealInputDerivatives => INST | INIT | STEP,
            Call::GetRealOutputDerivatives => STEP | FAIL | TERM,
            Call::DoStep => STEP,
            Call::CancelStep => STEP,
            Call::GetStatus => STEP | FAIL | TERM,
        }
    }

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
        assert!(Call::Set.allowed_in(Instantiated));
        assert!(Call::EnterInitializationMode.allowed_in(Instantiated));
        assert!(Call::Get.allowed_in(InitializationMode));
        assert!(Call::ExitInitializationMode.allowed_in(InitializationMode));
        assert!(Call::DoStep.allowed_in(StepComplete));
        assert!(Call::Terminate.allowed_in(StepComplete));
        assert!(Call::Get.allowed_in(Terminated));
        assert!(Call::Reset.allowed_in(Terminated));
    }

    #[test]
    fn out_of_order_calls_are_not() {
        use SlaveState::*;
        assert!(!Call::DoStep.allowed_in(Instantiated));
        assert!(!Call::DoStep.allowed_in(InitializationMode));
        assert!(!Call::DoStep.allowed_in(StepFailed));
        assert!(!Call::DoStep.allowed_in(Terminated));
        assert!(!Call::Get.allowed_in(Instantiated));
        assert!(!Call::Set.allowed_in(Terminated));
        assert!(!Call::SetupExperiment.allowed_in(StepComplete));
        assert!(!Call::ExitInitializationMode.allowed_in(Instantiated));
        for call in [
            Call::Get,
            Call::Set,
            Call::DoStep,
            Call::Reset,
            Call::Terminate,
        ] {
            assert!(!call.allowed_in(Fatal), "{call:?} after a panic");
        }
    }
}
