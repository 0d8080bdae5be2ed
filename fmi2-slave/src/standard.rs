//! What a standard's front end gives the layer written once for both: its call table (the
//! Reference FMUs' ASSERT_STATE, one mask of allowed states and one interface per function), the
//! words of its messages, and how its C instances are tagged. The FMI 2.0 front end ([`Fmi2`],
//! `state.rs`) and fmi3-slave's FMI 3.0 one each implement [`Standard`]; the instance
//! (`instance.rs`), the model-exchange mode machine (`me.rs`) and the C-ABI bodies (`abi/`) are
//! generic over it.

use crate::{Interface, Log, Model, SlaveState};

/// Which interfaces a call belongs to.
#[doc(hidden)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Of {
    Both,
    Cs,
    Me,
}

impl Of {
    /// Whether a call of these interfaces is a function of `interface`.
    #[inline]
    pub const fn has(self, interface: Interface) -> bool {
        matches!(
            (self, interface),
            (Of::Both, _) | (Of::Cs, Interface::CoSimulation) | (Of::Me, Interface::ModelExchange)
        )
    }
}

/// The bit of a state in a call's mask.
pub const fn bit(s: SlaveState) -> u8 {
    1 << s as u8
}

/// The masks both tables are written with.
#[doc(hidden)]
pub mod masks {
    use super::bit;
    use crate::SlaveState;

    pub const INST: u8 = bit(SlaveState::Instantiated);
    pub const INIT: u8 = bit(SlaveState::InitializationMode);
    pub const STEP: u8 = bit(SlaveState::StepComplete);
    pub const FAIL: u8 = bit(SlaveState::StepFailed);
    pub const TERM: u8 = bit(SlaveState::Terminated);
    pub const EVENT: u8 = bit(SlaveState::EventMode);
    pub const CONT: u8 = bit(SlaveState::ContinuousTimeMode);
    pub const LIVE: u8 = INST | INIT | STEP | FAIL | TERM | EVENT | CONT;
    pub const GET: u8 = INIT | STEP | FAIL | TERM | EVENT | CONT;
    pub const SET: u8 = INST | INIT | STEP | EVENT | CONT;
    /// A function of an interface or capability the FMU does not have: refused in every state.
    pub const NEVER: u8 = 0;
}

/// Writes a standard's `Call` from one table: each row is the exported C function's name
/// without its prefix, the states in which the standard allows it, the interfaces it belongs to,
/// the shared body it serves (`as role`, a field of [`Calls`]) and, for a function not offered,
/// why; calls of one mask and interface without a role may share a row (`[A, B] => MASK, Of;`). So the name in the log, the variant and the mask are
/// written once, like the Reference FMUs' `ASSERT_STATE(GetReal)`.
#[doc(hidden)]
#[macro_export]
macro_rules! __call_table {
    // Rows of several calls with one mask (`[A, B] => MASK, Of;`) become a row each, then the
    // table is written from the single rows.
    (@rows $prefix:literal [$($done:tt)*]) => {
        $crate::__call_table! { @table $prefix; $($done)* }
    };
    (@rows $prefix:literal [$($done:tt)*] [$($name:ident),+] => $mask:expr, $of:ident; $($rest:tt)*) => {
        $crate::__call_table! { @rows $prefix [$($done)* $($name => $mask, $of;)+] $($rest)* }
    };
    (@rows $prefix:literal [$($done:tt)*] $name:ident => $mask:expr, $of:ident $(as $role:ident)? $(, $why:literal)?; $($rest:tt)*) => {
        $crate::__call_table! { @rows $prefix [$($done)* $name => $mask, $of $(as $role)? $(, $why)?;] $($rest)* }
    };
    ($prefix:literal; $($rows:tt)*) => {
        $crate::__call_table! { @rows $prefix [] $($rows)* }
    };
    (@table $prefix:literal; $($name:ident => $mask:expr, $of:ident $(as $role:ident)? $(, $why:literal)?;)*) => {
        /// Every exported function that takes an instance, but FreeInstance (allowed in every
        /// state, so it has no row).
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
            const fn of(self) -> $crate::standard::Of {
                match self {
                    $(Call::$name => $crate::standard::Of::$of,)*
                }
            }

            /// The exported C function's name, as the log says it.
            pub const fn c_name(self) -> &'static str {
                match self {
                    $(Call::$name => concat!($prefix, stringify!($name)),)*
                }
            }

            /// Why the function is not offered: in any state (a row of mask 0), or in an
            /// instance of the other interface (what the description declares instead there).
            pub const fn not_offered(self) -> Option<&'static str> {
                match self {
                    $(Call::$name => $crate::__call_table!(@why $($why)?),)*
                }
            }

            /// Whether the call is allowed in `state`.
            #[inline]
            pub const fn allowed_in(self, state: $crate::SlaveState) -> bool {
                self.mask() & $crate::standard::bit(state) != 0
            }

            /// Whether the call is refused in every state (a function or capability the FMU
            /// does not have at all).
            pub const fn never_offered(self) -> bool {
                self.mask() == $crate::standard::masks::NEVER
            }

            /// Whether the call is a function of `interface`.
            #[inline]
            pub const fn belongs_to(self, interface: $crate::Interface) -> bool {
                self.of().has(interface)
            }
        }

        impl $crate::standard::CallTable for Call {
            const SHARED: $crate::Calls<Call> = $crate::Calls {
                $($($role: Call::$name,)?)*
            };

            fn c_name(self) -> &'static str {
                Call::c_name(self)
            }

            #[inline]
            fn allowed(self, interface: $crate::Interface, state: $crate::SlaveState) -> bool {
                self.belongs_to(interface) && self.allowed_in(state)
            }
        }
    };
    (@why) => { None };
    (@why $why:literal) => { Some($why) };
}

/// How a standard names the arguments of its directional derivative, for the messages.
pub struct DirectionalArgs {
    pub unknowns: &'static str,
    pub knowns: &'static str,
    pub seed: &'static str,
}

impl DirectionalArgs {
    /// The names of the unknowns', the knowns' and the seed's arrays.
    pub const fn new(unknowns: &'static str, knowns: &'static str, seed: &'static str) -> Self {
        DirectionalArgs {
            unknowns,
            knowns,
            seed,
        }
    }
}

/// The calls the shared bodies make, by what they do, as each standard names them.
pub struct Calls<C> {
    pub set_debug_logging: C,
    pub exit_initialization_mode: C,
    pub terminate: C,
    pub reset: C,
    pub do_step: C,
    pub get_fmu_state: C,
    pub set_fmu_state: C,
    pub enter_event_mode: C,
    /// fmi2NewDiscreteStates, fmi3UpdateDiscreteStates.
    pub event_iteration: C,
    pub enter_continuous_time_mode: C,
    pub completed_integrator_step: C,
    pub set_time: C,
    pub set_continuous_states: C,
    pub get_continuous_states: C,
    /// fmi2GetDerivatives, fmi3GetContinuousStateDerivatives.
    pub get_derivatives: C,
    pub get_event_indicators: C,
    pub get_nominals: C,
    pub get_directional_derivative: C,
}

/// How a standard names the array lengths of model exchange in its messages.
pub struct Words {
    /// The length of a continuous-state array (`nx`, `nContinuousStates`).
    pub nx: &'static str,
    /// The length of the event-indicator array (`ni`, `nEventIndicators`).
    pub ni: &'static str,
    /// Where the description says there are no event indicators.
    pub no_indicators: &'static str,
    pub directional: DirectionalArgs,
    /// Why a NULL or misaligned array with a nonzero count is refused.
    pub null_array: &'static str,
}

/// A standard's call table, as `__call_table!` writes it.
pub trait CallTable: Copy + Eq + std::fmt::Debug + 'static {
    /// The calls of the table that the shared bodies make.
    const SHARED: Calls<Self>;

    /// The exported C function's name, as the log says it.
    fn c_name(self) -> &'static str;

    /// Whether the table allows the call in an instance of `interface` in `state`.
    fn allowed(self, interface: Interface, state: SlaveState) -> bool;
}

/// A standard's front end, as the shared layer sees it.
pub trait Standard: Sized + 'static {
    type Call: CallTable;
    /// What a C instance holds besides the instance and its FMU states (FMI 3.0: the bridge
    /// its logger reaches the master through).
    type Extra;

    const CALLS: Calls<Self::Call> = <Self::Call as CallTable>::SHARED;
    const WORDS: Words;

    /// The exported C function's name, as the log says it.
    #[inline]
    fn c_name(call: Self::Call) -> &'static str {
        call.c_name()
    }

    /// Whether the table allows `call` in an instance of `interface` in `state`.
    #[inline]
    fn allowed(call: Self::Call, interface: Interface, state: SlaveState) -> bool {
        call.allowed(interface, state)
    }

    /// Logs why `call` is refused there (it is not [`Standard::allowed`]).
    fn refuse(call: Self::Call, interface: Interface, state: SlaveState, log: &mut Log);

    /// The state as the standard names it.
    fn state_name(state: SlaveState) -> &'static str;

    /// The tag that marks this standard's instances of `M` at the C ABI (never the freed mark,
    /// `crate::info::FREED`).
    fn tag<M: Model>() -> u64;
}
