//! The FMI 3.0 layer through the functions its cdylibs export (`fmi3_slave::abi`, each exported
//! symbol is one call into it), in-process so that the counting allocator sees the FMU's
//! allocations: instantiation refusals, call-order errors, bad value references and types,
//! non-finite inputs, the FMU state round trip, and no allocation in fmi3DoStep,
//! fmi3SetFloat64 and fmi3GetFloat64. Every refusal must come with its cause through the
//! master's fmi3LogMessageCallback (through the layer's C bridge).

use fmi2_slave::Model;
use fmi3_slave::sys::*;
use fmi3_slave::{Call, Type, abi};
use fmu_controller::AdaptiveController;
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;
use test_support::alloc::counted;

#[global_allocator]
static ALLOC: test_support::alloc::Counting = test_support::alloc::Counting;

const OK: fmi3Status = fmi3Status_fmi3OK;
const ERROR: fmi3Status = fmi3Status_fmi3Error;

/// Every message of every instance: (environment, status, category, message).
static MESSAGES: Mutex<Vec<(usize, fmi3Status, String, String)>> = Mutex::new(Vec::new());

/// The master's fmi3LogMessageCallback.
unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the FMU passes NUL-terminated strings valid for the call.
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    let entry = (env as usize, status, text(category), text(message));
    MESSAGES.lock().unwrap().push(entry);
}

/// A distinct environment per instance, so that each test reads its own messages.
fn environment() -> usize {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(1);
    N.fetch_add(1, Ordering::Relaxed) * 16
}

fn messages_of(env: usize) -> Vec<String> {
    let all = MESSAGES.lock().unwrap();
    all.iter()
        .filter(|m| m.0 == env)
        .map(|m| m.3.clone())
        .collect()
}

fn token<M: Model>() -> CString {
    CString::new(M::info().description.instantiation_token().unwrap()).unwrap()
}

/// fmi3InstantiateCoSimulation of `M` with `token` and eventModeUsed = `event_mode`.
fn instantiate<M: Model>(name: &str, token: &CStr, event_mode: bool, env: usize) -> fmi3Instance {
    let name = CString::new(name).unwrap();
    // SAFETY: NUL-terminated strings that live across the call; the callback is ours.
    unsafe {
        abi::instantiate_co_simulation::<M>(
            name.as_ptr(),
            token.as_ptr(),
            false,
            event_mode,
            env as *mut c_void,
            Some(log_message),
        )
    }
}

/// One live instance of `M`, freed on drop.
struct Fmu<M: Model> {
    c: fmi3Instance,
    env: usize,
    _m: std::marker::PhantomData<M>,
}

impl<M: Model> Fmu<M> {
    fn new() -> Self {
        let env = environment();
        let c = instantiate::<M>("fmi3-test", &token::<M>(), false, env);
        assert!(!c.is_null(), "{:?}", messages_of(env));
        Fmu {
            c,
            env,
            _m: std::marker::PhantomData,
        }
    }

    /// Instantiated, `setup` applied, initialized at t = 0, in Step Mode.
    fn started(setup: impl FnOnce(&Self)) -> Self {
        let f = Self::new();
        setup(&f);
        // SAFETY: a live instance (here and in every method below).
        assert_eq!(
            unsafe { abi::enter_initialization_mode::<M>(f.c, 0.0, false, 0.0) },
            OK
        );
        assert_eq!(unsafe { abi::exit_initialization_mode::<M>(f.c) }, OK);
        f
    }

    fn get(&self, vrs: &[u32], out: &mut [f64]) -> fmi3Status {
        let (refs, values) = ((vrs.as_ptr(), vrs.len()), (out.as_mut_ptr(), out.len()));
        // SAFETY: arrays of their lengths.
        unsafe { abi::get_values::<M, f64>(self.c, Type::Float64, refs, values, |x| x) }
    }

    fn set(&self, vrs: &[u32], values: &[f64]) -> fmi3Status {
        let (refs, values) = ((vrs.as_ptr(), vrs.len()), (values.as_ptr(), values.len()));
        // SAFETY: arrays of their lengths.
        unsafe { abi::set_values::<M, f64>(self.c, Type::Float64, refs, values, |x| x) }
    }

    fn get1(&self, vr: u32) -> f64 {
        let mut y = [f64::NAN];
        assert_eq!(self.get(&[vr], &mut y), OK, "{:?}", self.messages());
        y[0]
    }

    /// fmi3DoStep; returns the status and lastSuccessfulTime.
    fn step(&self, t: f64, h: f64) -> (fmi3Status, f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        let outputs = (
            &raw mut event,
            &raw mut terminate,
            &raw mut early,
            &raw mut last,
        );
        // SAFETY: four live output cells.
        let s = unsafe { abi::do_step::<M>(self.c, t, h, outputs) };
        assert!(
            !event && !terminate && !early,
            "no event, termination or early return"
        );
        (s, last)
    }

    fn messages(&self) -> Vec<String> {
        messages_of(self.env)
    }

    fn last_message(&self) -> String {
        self.messages().pop().unwrap_or_default()
    }
}

impl<M: Model> Drop for Fmu<M> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { abi::free_instance::<M>(self.c) }
    }
}

#[test]
fn instantiation_refuses_a_foreign_token_event_mode_and_the_other_interfaces_with_a_log_line() {
    let env = environment();
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    assert!(instantiate::<LuGreMover>("p", &wrong, false, env).is_null());
    assert!(instantiate::<LuGreMover>("p", &token::<LuGreMover>(), true, env).is_null());
    assert!(instantiate::<LuGreMover>("", &token::<LuGreMover>(), false, env).is_null());
    // The FMI 2.0 GUID is not the FMI 3.0 token.
    let guid = CString::new(LuGreMover::info().guid.as_str()).unwrap();
    assert!(instantiate::<LuGreMover>("p", &guid, false, env).is_null());
    let name = CString::new("me").unwrap();
    // SAFETY: a NUL-terminated name; the callback is ours.
    // Neither FMU offers scheduled execution (model exchange is tests/fmi3_me.rs).
    let me = unsafe {
        abi::instantiate_other::<AdaptiveController>(
            "fmi3InstantiateScheduledExecution",
            name.as_ptr(),
            env as *mut c_void,
            Some(log_message),
        )
    };
    assert!(me.is_null());
    let log = messages_of(env);
    assert_eq!(log.len(), 5, "{log:?}");
    assert!(log[0].contains("instantiationToken mismatch"), "{}", log[0]);
    assert!(
        log[1].contains("eventModeUsed is true, but hasEventMode is false"),
        "{}",
        log[1]
    );
    assert!(log[2].contains("instanceName is empty"), "{}", log[2]);
    assert!(log[3].contains("instantiationToken mismatch"), "{}", log[3]);
    assert!(
        log[4].contains(
            "fmi3InstantiateScheduledExecution: AdaptiveController offers co-simulation and model exchange"
        ),
        "{}",
        log[4]
    );
    let all = MESSAGES.lock().unwrap();
    assert!(
        all.iter()
            .filter(|m| m.0 == env)
            .all(|m| m.1 == ERROR && m.2 == "logStatusError")
    );
}

#[test]
fn calls_out_of_order_are_refused_naming_the_call_and_the_state() {
    let f = Fmu::<LuGreMover>::new();
    assert_eq!(f.step(0.0, 1e-3).0, ERROR);
    assert_eq!(
        f.last_message(),
        "fmi3DoStep is not allowed in state Instantiated"
    );
    let mut y = [0.0];
    assert_eq!(f.get(&[P::X.vr()], &mut y), ERROR);
    assert_eq!(
        f.last_message(),
        "fmi3GetFloat64 is not allowed in state Instantiated"
    );
    // SAFETY: a live instance.
    assert_eq!(
        unsafe { abi::exit_initialization_mode::<LuGreMover>(f.c) },
        ERROR
    );
    let f = Fmu::<LuGreMover>::started(|_| {});
    // SAFETY: a live instance (here and below).
    assert_eq!(
        unsafe { abi::enter_initialization_mode::<LuGreMover>(f.c, 0.0, false, 0.0) },
        ERROR
    );
    assert_eq!(
        f.last_message(),
        "fmi3EnterInitializationMode is not allowed in state Step Mode"
    );
    assert_eq!(f.step(0.0, 1e-3), (OK, 1e-3));
    assert_eq!(
        f.step(0.5, 1e-3).0,
        ERROR,
        "a communication point that is not the time"
    );
    assert!(
        f.last_message()
            .contains("expected currentCommunicationPoint = 0.001")
    );
    assert_eq!(unsafe { abi::terminate::<LuGreMover>(f.c) }, OK);
    assert_eq!(f.step(1e-3, 1e-3).0, ERROR);
    assert_eq!(
        f.last_message(),
        "fmi3DoStep is not allowed in state Terminated"
    );
    assert!(
        f.get1(P::X.vr()).is_finite(),
        "values readable when terminated"
    );
    assert_eq!(unsafe { abi::reset::<LuGreMover>(f.c) }, OK);
    assert_eq!(f.step(0.0, 1e-3).0, ERROR, "back in Instantiated");
}

#[test]
fn what_is_not_offered_answers_error_with_its_reason() {
    let f = Fmu::<LuGreMover>::started(|_| {});
    // Not at all: "not supported" and why.
    for (call, why) in [
        (Call::GetClock, "no clocks"),
        (Call::EnterConfigurationMode, "no structural parameters"),
        (
            Call::GetAdjointDerivative,
            "providesAdjointDerivatives is false",
        ),
    ] {
        // SAFETY: a live instance.
        assert_eq!(unsafe { abi::unsupported::<LuGreMover>(f.c, call) }, ERROR);
        let m = f.last_message();
        assert!(
            m.starts_with(&format!("{}: not supported: ", call.c_name())),
            "{m}"
        );
        assert!(m.contains(why), "{m}");
    }
    // Not in co-simulation (the plant's model-exchange instances have them): which interface,
    // and what <CoSimulation> declares instead.
    for (call, why) in [
        (
            Call::GetDirectionalDerivative,
            "providesDirectionalDerivatives is false in <CoSimulation>",
        ),
        (Call::EnterEventMode, "hasEventMode is false"),
        (Call::UpdateDiscreteStates, "hasEventMode is false"),
        (Call::GetContinuousStates, ""),
    ] {
        // SAFETY: a live instance.
        assert_eq!(unsafe { abi::unsupported::<LuGreMover>(f.c, call) }, ERROR);
        let m = f.last_message();
        assert!(
            m.starts_with(&format!(
                "{} is not available in a co-simulation instance",
                call.c_name()
            )),
            "{m}"
        );
        assert!(m.contains(why), "{m}");
    }
    assert_eq!(f.step(0.0, 1e-3).0, OK, "the instance is unharmed");
}

#[test]
fn bad_value_references_and_types_are_refused_and_change_nothing() {
    let f = Fmu::<LuGreMover>::started(|_| {});
    let time_vr = P::COUNT as u32;
    let mut y = [0.0; 2];
    assert_eq!(f.get(&[9999], &mut y[..1]), ERROR);
    assert_eq!(
        f.last_message(),
        "fmi3GetFloat64: unknown value reference 9999"
    );
    assert_eq!(f.get(&[P::X.vr()], &mut y), ERROR, "nValues must equal nvr");
    assert!(
        f.last_message()
            .contains("nValues = 2 but 1 scalar variables")
    );
    let (mut n, vr) = ([0i32], [P::MaxSubsteps.vr()]);
    // SAFETY: arrays of their lengths (here and below).
    let s = unsafe {
        abi::get_values::<LuGreMover, i32>(
            f.c,
            Type::Int32,
            (vr.as_ptr(), 1),
            (n.as_mut_ptr(), 1),
            |x| x as i32,
        )
    };
    assert_eq!(s, OK);
    assert_eq!(
        n[0] as f64,
        LuGreMover::new().values()[P::MaxSubsteps.index()]
    );
    let x = [P::X.vr()];
    let s = unsafe {
        abi::get_values::<LuGreMover, i32>(
            f.c,
            Type::Int32,
            (x.as_ptr(), 1),
            (n.as_mut_ptr(), 1),
            |x| x as i32,
        )
    };
    assert_eq!(s, ERROR);
    assert_eq!(
        f.last_message(),
        format!(
            "fmi3GetInt32: value reference {} ('x') is of type Float64, not Int32",
            P::X.vr()
        )
    );
    let mut f32s = [0f32];
    let s = unsafe {
        abi::get_values::<LuGreMover, f32>(
            f.c,
            Type::Float32,
            (x.as_ptr(), 1),
            (f32s.as_mut_ptr(), 1),
            |x| x as f32,
        )
    };
    assert_eq!(s, ERROR, "the FMU has no Float32 variable");
    let s = unsafe { abi::no_values::<LuGreMover>(f.c, Type::String, true, (x.as_ptr(), 1)) };
    assert_eq!(s, ERROR);
    assert!(f.last_message().contains("is of type Float64, not String"));
    let none = unsafe { abi::no_values::<LuGreMover>(f.c, Type::Binary, false, (null(), 0)) };
    assert_eq!(none, OK, "nvr = 0 with NULL arrays is accepted");
    assert_eq!(f.get(&[], &mut []), OK);
    // Outputs, the independent variable and fixed parameters after initialization: not
    // settable; a refused call writes nothing, also where its first value was fine.
    let u0 = f.get1(P::U.vr());
    assert_eq!(f.set(&[P::U.vr(), P::X.vr()], &[1.5, 2.0]), ERROR);
    assert!(f.last_message().contains(&format!(
        "cannot set 'x' (vr {}) in Step Mode: it is an output",
        P::X.vr()
    )));
    assert_eq!(f.get1(P::U.vr()), u0);
    assert_eq!(f.set(&[time_vr], &[1.0]), ERROR);
    assert!(f.last_message().contains("it is the independent variable"));
    assert_eq!(f.set(&[P::Sigma0.vr()], &[2e5]), ERROR);
    assert!(
        f.last_message()
            .contains("a fixed parameter cannot change after initialization")
    );
    // `time` reads the instance's time.
    assert_eq!(f.step(0.0, 0.25).0, OK);
    assert_eq!(f.get1(time_vr), 0.25);
}

#[test]
fn non_finite_and_out_of_range_inputs_are_refused_with_the_value_named() {
    let f = Fmu::<LuGreMover>::started(|_| {});
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(f.set(&[P::U.vr()], &[bad]), ERROR);
        let m = f.last_message();
        assert!(m.starts_with("fmi3SetFloat64: refused 'u' = "), "{m}");
        assert!(m.ends_with("not a finite number"), "{m}");
    }
    assert_eq!(f.get1(P::U.vr()), 0.0);
    // The controller's case is an enumeration, set with fmi3SetInt64: only its items.
    let ctrl = Fmu::<AdaptiveController>::new();
    let case = [C::Case.vr()];
    for (value, status) in [(7i64, ERROR), (0, ERROR), (2, OK)] {
        let v = [value];
        // SAFETY: arrays of one element.
        let s = unsafe {
            abi::set_values::<AdaptiveController, i64>(
                ctrl.c,
                Type::Int64,
                (case.as_ptr(), 1),
                (v.as_ptr(), 1),
                |x| x as f64,
            )
        };
        assert_eq!(s, status, "case = {value}");
    }
    assert!(ctrl.messages()[0].contains("not an item of ControlCase (1 to 6)"));
    let mut back = [0i64];
    // SAFETY: a live instance and arrays of one element.
    unsafe {
        assert_eq!(
            abi::enter_initialization_mode::<AdaptiveController>(ctrl.c, 0.0, false, 0.0),
            OK
        );
        let s = abi::get_values::<AdaptiveController, i64>(
            ctrl.c,
            Type::Int64,
            (case.as_ptr(), 1),
            (back.as_mut_ptr(), 1),
            |x| x as i64,
        );
        assert_eq!(s, OK);
    }
    assert_eq!(back[0], 2);
}

/// x over `n` steps of 1 ms from `t0` under u = 2 sin(t).
fn run(f: &Fmu<LuGreMover>, t0: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let t = t0 + k as f64 * 1e-3;
            assert_eq!(f.set(&[P::U.vr()], &[2.0 * t.sin()]), OK);
            assert_eq!(f.step(t, 1e-3).0, OK);
            f.get1(P::X.vr())
        })
        .collect()
}

#[test]
fn an_fmu_state_restores_exactly_also_serialized_into_a_fresh_instance() {
    let f = Fmu::<LuGreMover>::started(|_| {});
    run(&f, 0.0, 9900);
    let mut state: fmi3FMUState = null_mut();
    // SAFETY: a live instance and output cells (here and below).
    assert_eq!(
        unsafe { abi::get_fmu_state::<LuGreMover>(f.c, &mut state) },
        OK
    );
    // Across the load step at 10 s.
    let first = run(&f, 9.9, 200);
    assert_eq!(unsafe { abi::set_fmu_state::<LuGreMover>(f.c, state) }, OK);
    assert_eq!(
        run(&f, 9.9, 200),
        first,
        "rerun from a restored state is bit-identical"
    );
    let mut size = 0usize;
    assert_eq!(
        unsafe { abi::serialized_fmu_state_size::<LuGreMover>(f.c, state, &mut size) },
        OK
    );
    let mut bytes = vec![0u8; size];
    let s = unsafe { abi::serialize_fmu_state::<LuGreMover>(f.c, state, bytes.as_mut_ptr(), size) };
    assert_eq!(s, OK);
    let short =
        unsafe { abi::serialize_fmu_state::<LuGreMover>(f.c, state, bytes.as_mut_ptr(), size - 1) };
    assert_eq!(short, ERROR);
    let fresh = Fmu::<LuGreMover>::new();
    let mut restored: fmi3FMUState = null_mut();
    let s = unsafe {
        abi::deserialize_fmu_state::<LuGreMover>(fresh.c, bytes.as_ptr(), size, &mut restored)
    };
    assert_eq!(s, OK, "{:?}", fresh.messages());
    assert_eq!(
        unsafe { abi::set_fmu_state::<LuGreMover>(fresh.c, restored) },
        OK
    );
    assert_eq!(run(&fresh, 9.9, 200), first, "and in another instance");
    // A corrupted buffer, and a state of another instance, are refused with the reason.
    bytes[size / 2] ^= 1;
    let mut other: fmi3FMUState = null_mut();
    let s = unsafe {
        abi::deserialize_fmu_state::<LuGreMover>(fresh.c, bytes.as_ptr(), size, &mut other)
    };
    assert_eq!(s, ERROR);
    assert!(
        fresh.last_message().contains("checksum mismatch"),
        "{}",
        fresh.last_message()
    );
    assert_eq!(
        unsafe { abi::set_fmu_state::<LuGreMover>(fresh.c, state) },
        ERROR
    );
    assert!(
        fresh
            .last_message()
            .contains("is not a state of this model made by this instance")
    );
    assert_eq!(
        unsafe { abi::free_fmu_state::<LuGreMover>(f.c, &mut state) },
        OK
    );
    assert!(state.is_null());
    assert_eq!(
        unsafe { abi::free_fmu_state::<LuGreMover>(fresh.c, &mut restored) },
        OK
    );
}

#[test]
fn step_get_and_set_do_not_allocate_across_a_load_step() {
    let (_, n) = counted(|| vec![1u8; 8]);
    assert_eq!(n, 1, "the counting allocator is installed");
    let f = Fmu::<LuGreMover>::started(|_| {});
    let outputs = [P::X.vr(), P::Vel.vr(), P::A.vr()];
    let (mut y, mut allocations) = ([0.0; 3], 0);
    // 0 to 12 s: the load step at 10 s happens inside a step.
    for k in 0..12_000 {
        let t = k as f64 * 1e-3;
        let u = [3.0 * (2.0 * t).sin()];
        let (s, a) = counted(|| f.set(&[P::U.vr()], &u));
        assert_eq!(s, OK);
        let ((s, _), b) = counted(|| f.step(t, 1e-3));
        assert_eq!(s, OK);
        let (s, c) = counted(|| f.get(&outputs, &mut y));
        assert_eq!(s, OK);
        allocations += a + b + c;
    }
    assert_eq!(allocations, 0);
    assert!(y.iter().all(|v| v.is_finite()) && y[0] != 0.0, "{y:?}");
}

#[test]
fn instances_and_the_states_they_keep_are_freed() {
    // The description is built at the first use and kept until the binary is unloaded.
    drop(Fmu::<LuGreMover>::started(|_| {}));
    let before = test_support::alloc::net_bytes();
    for _ in 0..50 {
        let f = Fmu::<LuGreMover>::started(|_| {});
        run(&f, 0.0, 10);
        let (mut a, mut b, mut size): (fmi3FMUState, fmi3FMUState, usize) =
            (null_mut(), null_mut(), 0);
        // SAFETY: a live instance and output cells; the buffer has `size` bytes.
        unsafe {
            assert_eq!(abi::get_fmu_state::<LuGreMover>(f.c, &mut a), OK);
            assert_eq!(
                abi::serialized_fmu_state_size::<LuGreMover>(f.c, a, &mut size),
                OK
            );
            let mut bytes = vec![0u8; size];
            assert_eq!(
                abi::serialize_fmu_state::<LuGreMover>(f.c, a, bytes.as_mut_ptr(), size),
                OK
            );
            assert_eq!(
                abi::deserialize_fmu_state::<LuGreMover>(f.c, bytes.as_ptr(), size, &mut b),
                OK
            );
        }
        // Neither state is freed by the master: fmi3FreeInstance frees them.
        drop(f);
    }
    assert_eq!(
        test_support::alloc::net_bytes(),
        before,
        "bytes left allocated"
    );
}
