//! Hostile input for the FMI 3.0 layer, as properties: random sequences of FMI 3.0 calls with
//! random arguments on both FMUs, in-process through the functions their FMI 3.0 cdylibs export
//! (`fmi3_slave::abi`). After every call:
//! - the status is OK, Warning, Discard or Error (fmi3Fatal would be a caught panic: a bug);
//! - every Error came with a new message through the master's fmi3LogMessageCallback;
//! - a call the FMI 3.0 table forbids in the current state, or with an argument it must refuse
//!   (unknown value reference, `time` or an output set, a non-finite value, a step from the wrong
//!   time or of a size that is not positive and finite, a state that is not the instance's, a
//!   corrupted serialized state, a function not offered) is never answered OK;
//! - an OK fmi3GetFloat64 hands out a finite value;
//! - once the instance is freed, the heap is back where it was (FMU states the master did not
//!   free go with their instance).
//!
//! Cases per FMU: `PROPTEST_CASES`, or 64.

use fmi2_slave::{Model, SlaveState};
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
                let allowed = matches!(state, Instantiated | InitializationMode | StepComplete);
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
                (
                    s,
                    wrong || !(h.is_finite() && h > 0.0) || state != StepComplete,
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
        }
    }
}

fn run_sequence<M: Model>(ops: &[Op]) -> Result<(), TestCaseError> {
    // The description is built at the first use and kept until the binary is unloaded.
    M::info();
    let before = test_support::alloc::net_bytes();
    let token = CString::new(M::info().description.instantiation_token().unwrap()).unwrap();
    {
        // SAFETY: NUL-terminated strings; our callback.
        let c = unsafe {
            abi::instantiate_co_simulation::<M>(
                c"fuzz".as_ptr(),
                token.as_ptr(),
                false,
                false,
                null_mut(),
                Some(count_message),
            )
        };
        prop_assert!(!c.is_null());
        let mut m = Master {
            c,
            state: SlaveState::Instantiated,
            time: 0.0,
            states: Vec::new(),
        };
        for op in ops {
            let (logged, state) = (LOGGED.with(Cell::get), m.state);
            let (s, must_refuse) = call::<M>(&mut m, op);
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
        run_sequence::<LuGreMover>(&ops)?;
    }

    #[test]
    fn hostile_fmi3_calls_on_the_controller(ops in prop::collection::vec(op(AdaptiveController::new().values().len() as u32), 1..40)) {
        run_sequence::<AdaptiveController>(&ops)?;
    }
}
