//! Hostile input for the FMI 3.0 layer, as properties: random sequences of FMI 3.0 calls with
//! random arguments on both FMUs in co-simulation and on the plant in model exchange (the
//! model-exchange calls too: time, states of any length and value, derivatives, the event
//! iteration, directional derivatives of any value references and seeds), in-process through
//! the functions their FMI 3.0 cdylibs export (`fmi3_slave::abi`). After every call:
//! - the status is OK, Warning, Discard or Error (fmi3Fatal would be a caught panic: a bug);
//! - every Error came with a new message through the master's fmi3LogMessageCallback;
//! - a call the FMI 3.0 table forbids in the current state, or with an argument it must refuse
//!   (unknown value reference, `time` or an output set, a non-finite value, a step from the wrong
//!   time or of a size that is not positive and finite, a state that is not the instance's, a
//!   corrupted serialized state, a function not offered) is never answered OK;
//! - an OK fmi3GetFloat64, fmi3GetContinuousStateDerivatives or fmi3GetDirectionalDerivative
//!   hands out finite values;
//! - once the instance is freed, the heap is back where it was (FMU states the master did not
//!   free go with their instance).
//!
//! Cases per FMU: `PROPTEST_CASES`, or 64.

use fmi2_slave::{Interface, Model, SlaveState};
use fmi3_slave::sys::*;
use fmi3_slave::{Call, Type, abi};
use fmu_controller::AdaptiveController;
use fmu_plant::LuGreMover;
use proptest::prelude::*;
use std::cell::Cell;
use std::ffi::CString;
use std::ptr::null_mut;

#[global_allocator]
static ALLOC: test_support::alloc::Counting = test_support::alloc::Counting;

thread_local! {
    // Messages logged on this thread; counting them allocates nothing.
    static LOGGED: Cell<u64> = const { Cell::new(0) };
}

unsafe extern "C" fn count_message(
    _env: fmi3InstanceEnvironment,
    _status: fmi3Status,
    _category: fmi3String,
    _message: fmi3String,
) {
    LOGGED.with(|n| n.set(n.get() + 1));
}

/// One call of a sequence, with its arguments drawn at random.
#[derive(Clone, Debug)]
enum Op {
    Set(u32, f64),
    Get(u32),
    /// fmi3DoStep from the instance's time (or a wrong one) with this step size.
    Step(f64, bool),
    EnterInit(f64),
    ExitInit,
    Terminate,
    Reset,
    Logging(bool),
    GetState,
    SetState(usize),
    FreeState(usize),
    /// Serialize state k, flip byte `corrupt` if any, deserialize.
    RoundTrip(usize, Option<usize>),
    NotOffered(usize),
    /// Model exchange: fmi3SetTime.
    SetTime(f64),
    /// fmi3SetContinuousStates with this many states, each this value.
    SetStates(usize, f64),
    /// fmi3GetContinuousStateDerivatives into this many.
    GetDerivatives(usize),
    EnterEventMode,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    /// fmi3GetDirectionalDerivative of one unknown with respect to one known, with this seed.
    Directional(u32, u32, f64),
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        -5.0..5.0f64,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(-1e308),
        Just(0.0),
        Just(3.0),
    ]
}

fn op(n_vars: u32) -> impl Strategy<Value = Op> {
    let vr = 0..n_vars + 3;
    let h = prop_oneof![
        Just(1e-3),
        Just(1e-2),
        Just(0.0),
        Just(-1e-3),
        Just(f64::NAN),
        Just(f64::INFINITY),
        1e-5..0.05f64,
    ];
    prop_oneof![
        (vr.clone(), value()).prop_map(|(v, x)| Op::Set(v, x)),
        vr.prop_map(Op::Get),
        (h, prop::bool::weighted(0.1)).prop_map(|(h, wrong)| Op::Step(h, wrong)),
        prop_oneof![Just(0.0), Just(f64::NAN), Just(2.5)].prop_map(Op::EnterInit),
        Just(Op::ExitInit),
        Just(Op::Terminate),
        Just(Op::Reset),
        any::<bool>().prop_map(Op::Logging),
        Just(Op::GetState),
        (0..4usize).prop_map(Op::SetState),
        (0..4usize).prop_map(Op::FreeState),
        (0..4usize, prop::option::weighted(0.3, 0..200usize))
            .prop_map(|(k, c)| Op::RoundTrip(k, c)),
        (0..8usize).prop_map(Op::NotOffered),
    ]
}

/// The model-exchange calls, for a plant instantiated for model exchange.
fn me_op(n_vars: u32) -> impl Strategy<Value = Op> {
    let t = prop_oneof![
        0.0..30.0f64,
        Just(10.0),
        Just(20.0),
        Just(f64::NAN),
        Just(f64::INFINITY)
    ];
    prop_oneof![
        t.prop_map(Op::SetTime),
        (2..5usize, value()).prop_map(|(n, x)| Op::SetStates(n, x)),
        (2..5usize).prop_map(Op::GetDerivatives),
        Just(Op::EnterEventMode),
        Just(Op::UpdateDiscreteStates),
        Just(Op::EnterContinuousTimeMode),
        Just(Op::CompletedIntegratorStep),
        (0..n_vars + 2, 0..n_vars + 2, value()).prop_map(|(u, k, x)| Op::Directional(u, k, x)),
    ]
}

const NOT_OFFERED: [Call; 8] = [
    Call::GetDirectionalDerivative,
    Call::EnterEventMode,
    Call::EnterStepMode,
    Call::UpdateDiscreteStates,
    Call::GetClock,
    Call::GetContinuousStates,
    Call::EnterConfigurationMode,
    Call::GetOutputDerivatives,
];

/// What the sequence knows of the instance: its call-order state and time, and the FMU states
/// it holds with the call-order state and time each was taken at.
struct Master {
    c: fmi3Instance,
    interface: Interface,
    state: SlaveState,
    time: f64,
    states: Vec<(fmi3FMUState, SlaveState, f64)>,
}

const fn ok(s: fmi3Status) -> bool {
    s == fmi3Status_fmi3OK || s == fmi3Status_fmi3Warning
}

/// Runs `op`; returns its status and whether the standard requires a refusal, and follows the
/// call-order state and time the standard says the call leads to.
fn call<M: Model>(m: &mut Master, op: &Op) -> (fmi3Status, bool) {
    use SlaveState::*;
    let (c, state) = (m.c, m.state);
    let n = M::info().description.variables.len() as u32;
    let declared = |vr: u32| M::info().description.variable(vr);
    // SAFETY (every call below): a live instance, arrays of the counts given, output cells.
    unsafe {
        match *op {
            Op::Set(vr, x) => {
                let is_f64 = declared(vr).is_some_and(|v| Type::of(v.kind) == Type::Float64);
                let settable = declared(vr).is_some_and(|v| v.is_settable());
                let s = abi::set_values::<M, f64>(c, Type::Float64, (&vr, 1), (&x, 1), |x| x);
                let allowed = matches!(
                    state,
                    Instantiated
                        | InitializationMode
                        | StepComplete
                        | EventMode
                        | ContinuousTimeMode
                );
                (s, !is_f64 || !settable || !x.is_finite() || !allowed)
            }
            Op::Get(vr) => {
                let mut y = f64::NAN;
                let s = abi::get_values::<M, f64>(c, Type::Float64, (&vr, 1), (&mut y, 1), |x| x);
                let is_f64 =
                    vr == n || declared(vr).is_some_and(|v| Type::of(v.kind) == Type::Float64);
                if s == fmi3Status_fmi3OK {
                    assert!(y.is_finite(), "fmi3GetFloat64 handed out {y}");
                }
                (s, !is_f64 || state == Instantiated)
            }
            Op::Step(h, wrong) => {
                let t = if wrong { m.time + 0.5 } else { m.time };
                let (mut e, mut te, mut er, mut last) = (true, true, true, f64::NAN);
                let outs = (&raw mut e, &raw mut te, &raw mut er, &raw mut last);
                let s = abi::do_step::<M>(c, t, h, outs);
                assert!(!e && !te && !er, "no event, termination or early return");
                if ok(s) {
                    m.time = last;
                } else if s == fmi3Status_fmi3Discard {
                    m.state = StepFailed;
                }
                let me = m.interface == Interface::ModelExchange;
                (
                    s,
                    me || wrong || !(h.is_finite() && h > 0.0) || state != StepComplete,
                )
            }
            Op::EnterInit(start) => {
                let s = abi::enter_initialization_mode::<M>(c, start, false, 0.0);
                if ok(s) {
                    (m.state, m.time) = (InitializationMode, start);
                }
                (s, !start.is_finite() || state != Instantiated)
            }
            Op::ExitInit => {
                let s = abi::exit_initialization_mode::<M>(c);
                if ok(s) {
                    m.state = StepComplete;
                }
                (s, state != InitializationMode)
            }
            Op::Terminate => {
                let s = abi::terminate::<M>(c);
                if ok(s) {
                    m.state = Terminated;
                }
                (s, !matches!(state, StepComplete | StepFailed))
            }
            Op::Reset => {
                let s = abi::reset::<M>(c);
                if ok(s) {
                    (m.state, m.time) = (Instantiated, 0.0);
                }
                (s, false)
            }
            Op::Logging(on) => (
                abi::set_debug_logging::<M>(c, on, 0, std::ptr::null()),
                false,
            ),
            Op::GetState => {
                let mut s = null_mut();
                let status = abi::get_fmu_state::<M>(c, &mut s);
                if ok(status) {
                    m.states.push((s, state, m.time));
                }
                (status, false)
            }
            Op::SetState(k) => match m.states.get(k) {
                Some(&(s, saved, time)) => {
                    let status = abi::set_fmu_state::<M>(c, s);
                    if ok(status) {
                        (m.state, m.time) = (saved, time);
                    }
                    (status, false)
                }
                None => (abi::set_fmu_state::<M>(c, 0x1000 as fmi3FMUState), true),
            },
            Op::FreeState(k) if k < m.states.len() => {
                let mut s = m.states.swap_remove(k).0;
                (abi::free_fmu_state::<M>(c, &mut s), false)
            }
            Op::FreeState(_) => {
                let mut foreign = 0x2000 as fmi3FMUState;
                (abi::free_fmu_state::<M>(c, &mut foreign), true)
            }
            Op::RoundTrip(k, corrupt) => {
                let Some(&(s, saved, time)) = m.states.get(k) else {
                    return (fmi3Status_fmi3OK, false);
                };
                let mut size = 0;
                assert_eq!(abi::serialized_fmu_state_size::<M>(c, s, &mut size), 0);
                let mut bytes = vec![0u8; size];
                assert_eq!(
                    abi::serialize_fmu_state::<M>(c, s, bytes.as_mut_ptr(), size),
                    0
                );
                let corrupted = corrupt.map(|i| bytes[i % size] ^= 0x5a).is_some();
                let mut out = null_mut();
                let status = abi::deserialize_fmu_state::<M>(c, bytes.as_ptr(), size, &mut out);
                if ok(status) {
                    m.states.push((out, saved, time));
                }
                (status, corrupted)
            }
            Op::NotOffered(k) => (abi::unsupported::<M>(c, NOT_OFFERED[k]), true),
            _ => unreachable!("{op:?} is a call of model exchange: see call_me"),
        }
    }
}
/// [`call`] for a model-exchange instance: the model-exchange calls, and those whose rules
/// differ from co-simulation's, here; the others through [`call`].
fn call_me<M: fmi2_slave::ModelExchange>(m: &mut Master, op: &Op) -> (fmi3Status, bool) {
    use SlaveState::*;
    let (c, state) = (m.c, m.state);
    let md = &M::info().description;
    let is_state = |vr: u32| md.derivatives().any(|(_, _, s)| s == vr);
    let is_der = |vr: u32| md.derivatives().any(|(d, _, _)| d == vr);
    let causality = |vr: u32| md.variable(vr).map(|v| v.causality);
    let eval = matches!(
        state,
        InitializationMode | EventMode | ContinuousTimeMode | Terminated
    );
    // SAFETY (every call below): a live instance, arrays of the counts given, output cells.
    unsafe {
        match *op {
            Op::ExitInit => {
                let s = abi::exit_initialization_mode_me::<M>(c);
                if ok(s) {
                    m.state = EventMode;
                }
                (s, state != InitializationMode)
            }
            Op::Terminate => {
                let s = abi::terminate::<M>(c);
                if ok(s) {
                    m.state = Terminated;
                }
                (s, !matches!(state, EventMode | ContinuousTimeMode))
            }
            Op::SetTime(t) => (
                abi::set_time::<M>(c, t),
                !t.is_finite() || !matches!(state, EventMode | ContinuousTimeMode),
            ),
            Op::SetStates(n, x) => {
                let xs = [x; 4];
                let s = abi::set_continuous_states::<M>(c, xs.as_ptr(), n);
                (s, n != 3 || !x.is_finite() || state != ContinuousTimeMode)
            }
            Op::GetDerivatives(n) => {
                let mut dx = [f64::NAN; 4];
                let s =
                    abi::fill::<M>(c, Call::GetContinuousStateDerivatives, (dx.as_mut_ptr(), n));
                if s == fmi3Status_fmi3OK {
                    assert!(dx[..n].iter().all(|d| d.is_finite()), "derivatives {dx:?}");
                }
                (s, n != 3 || !eval)
            }
            Op::EnterEventMode => {
                let s = abi::enter_event_mode::<M>(c);
                if ok(s) {
                    m.state = EventMode;
                }
                (s, state != ContinuousTimeMode)
            }
            Op::UpdateDiscreteStates => {
                let mut flags = [true; 5];
                let mut next = f64::NAN;
                let [a, b, d, e, f] = &mut flags;
                let ptrs = [a as *mut bool, b, d, e, f];
                let s = abi::update_discrete_states::<M>(c, ptrs, &mut next);
                if s == fmi3Status_fmi3OK {
                    assert!(!flags[0] && !flags[1], "no discrete states, no termination");
                    assert!(!flags[4] || next.is_finite(), "nextEventTime {next}");
                }
                (s, state != EventMode)
            }
            Op::EnterContinuousTimeMode => {
                let s = abi::enter_continuous_time_mode::<M>(c);
                if ok(s) {
                    m.state = ContinuousTimeMode;
                }
                (s, state != EventMode)
            }
            Op::CompletedIntegratorStep => {
                let (mut enter, mut term) = (true, true);
                let s = abi::completed_integrator_step::<M>(c, &mut enter, &mut term);
                if ok(s) {
                    assert!(!enter && !term, "no event asked for");
                }
                (s, state != ContinuousTimeMode)
            }
            Op::Directional(u, k, seed) => {
                let mut out = f64::NAN;
                let s = abi::get_directional_derivative::<M>(
                    c,
                    (&u, 1),
                    (&k, 1),
                    (&seed, 1),
                    (&mut out, 1),
                );
                if s == fmi3Status_fmi3OK {
                    assert!(out.is_finite(), "directional derivative {out}");
                }
                let unknown =
                    is_der(u) || causality(u) == Some(model_description::Causality::Output);
                let known =
                    is_state(k) || causality(k) == Some(model_description::Causality::Input);
                (s, !unknown || !known || !seed.is_finite() || !eval)
            }
            _ => call::<M>(m, op),
        }
    }
}

/// How a sequence reaches its instance: which interface, how it is instantiated (with the
/// token given), and the call model of it.
struct Kind {
    interface: Interface,
    instantiate: fn(&CString) -> fmi3Instance,
    call: fn(&mut Master, &Op) -> (fmi3Status, bool),
}

fn co_simulation<M: Model>() -> Kind {
    Kind {
        interface: Interface::CoSimulation,
        // SAFETY: NUL-terminated strings; our callback.
        instantiate: |token| unsafe {
            abi::instantiate_co_simulation::<M>(
                c"fuzz".as_ptr(),
                token.as_ptr(),
                false,
                false,
                null_mut(),
                Some(count_message),
            )
        },
        call: call::<M>,
    }
}

fn model_exchange<M: fmi2_slave::ModelExchange>() -> Kind {
    Kind {
        interface: Interface::ModelExchange,
        // SAFETY: NUL-terminated strings; our callback.
        instantiate: |token| unsafe {
            abi::instantiate_model_exchange::<M>(
                c"fuzz-me".as_ptr(),
                token.as_ptr(),
                false,
                null_mut(),
                Some(count_message),
            )
        },
        call: call_me::<M>,
    }
}

fn run_sequence<M: Model>(ops: &[Op], kind: Kind) -> Result<(), TestCaseError> {
    // The description is built at the first use and kept until the binary is unloaded.
    M::info();
    let before = test_support::alloc::net_bytes();
    let token = CString::new(M::info().description.instantiation_token().unwrap()).unwrap();
    {
        let c = (kind.instantiate)(&token);
        prop_assert!(!c.is_null());
        let mut m = Master {
            c,
            interface: kind.interface,
            state: SlaveState::Instantiated,
            time: 0.0,
            states: Vec::new(),
        };
        for op in ops {
            let (logged, state) = (LOGGED.with(Cell::get), m.state);
            let (s, must_refuse) = (kind.call)(&mut m, op);
            prop_assert!(s != fmi3Status_fmi3Fatal, "{op:?}: fmi3Fatal");
            if s == fmi3Status_fmi3Error {
                prop_assert!(
                    LOGGED.with(Cell::get) > logged,
                    "{op:?}: error without a cause"
                );
            }
            if must_refuse {
                prop_assert!(s != fmi3Status_fmi3OK, "{op:?} in {state:?} answered OK");
            }
        }
        // SAFETY: a live instance, freed once; its states go with it.
        unsafe { abi::free_instance::<M>(c) };
        drop(m);
    }
    drop(token);
    prop_assert_eq!(
        test_support::alloc::net_bytes(),
        before,
        "bytes left allocated"
    );
    Ok(())
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn hostile_fmi3_calls_on_the_plant(ops in prop::collection::vec(op(LuGreMover::new().values().len() as u32), 1..40)) {
        run_sequence::<LuGreMover>(&ops, co_simulation::<LuGreMover>())?;
    }

    #[test]
    fn hostile_fmi3_model_exchange_calls_on_the_plant(ops in prop::collection::vec(prop_oneof![op(LuGreMover::new().values().len() as u32), me_op(LuGreMover::new().values().len() as u32)], 1..60)) {
        run_sequence::<LuGreMover>(&ops, model_exchange::<LuGreMover>())?;
    }

    #[test]
    fn hostile_fmi3_calls_on_the_controller(ops in prop::collection::vec(op(AdaptiveController::new().values().len() as u32), 1..40)) {
        run_sequence::<AdaptiveController>(&ops, co_simulation::<AdaptiveController>())?;
    }
}
