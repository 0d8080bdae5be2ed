//! The plant's FMI 3.0 model exchange through the functions its cdylib exports
//! (`fmi3_slave::abi`, each exported symbol one call into it), in-process so that the counting
//! allocator sees the FMU's allocations: a Rust model-exchange master (RODAS4, its Jacobian
//! from fmi3GetDirectionalDerivative, the load steps from nextEventTime) run on the FMI 3.0
//! and the FMI 2.0 model exchange of the same model gives the same trace bit for bit, and
//! matches the co-simulation; call-order errors, wrong sizes and non-finite values refused
//! with their cause logged; the directional derivative against FMI 2.0's; FMU state
//! round trips in model exchange; no allocation on the integrator's path. The controller's
//! FMI 3.0 model exchange against its FMI 2.0 one, bit for bit, without allocating.

mod common;

use common::raw::{PLANT_ME_KNOWNS, PLANT_ME_UNKNOWNS, Raw};
use common::unique_name;
use fmi2_slave::{Model, ModelExchange};
use fmi3_slave::sys::*;
use fmi3_slave::{Call, Type, abi};
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;
use lugre_servo::master::profiles::Profile;
use nalgebra::{Matrix3, SVector, Vector3};
use ode::{Limits, OdeSystem, Rosenbrock, Tolerance};
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::null_mut;
use std::sync::Mutex;
use test_support::alloc::counted;

#[global_allocator]
static ALLOC: test_support::alloc::Counting = test_support::alloc::Counting;

const OK: fmi3Status = fmi3Status_fmi3OK;
const ERROR: fmi3Status = fmi3Status_fmi3Error;
const DERIVATIVES: [u32; 3] = [P::DerX.vr(), P::DerV.vr(), P::DerZ.vr()];
const STATES: [u32; 3] = [P::X.vr(), P::Vel.vr(), P::Z.vr()];

/// Every message of every instance: (environment, message).
static MESSAGES: Mutex<Vec<(usize, String)>> = Mutex::new(Vec::new());

/// The master's fmi3LogMessageCallback.
unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    _status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the FMU passes a NUL-terminated string valid for the call.
    let text = unsafe { CStr::from_ptr(message as *const c_char) };
    let entry = (env as usize, text.to_string_lossy().into_owned());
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
        .map(|m| m.1.clone())
        .collect()
}

fn token() -> CString {
    token_of::<LuGreMover>()
}

fn token_of<M: Model>() -> CString {
    CString::new(M::info().description.instantiation_token().unwrap()).unwrap()
}

/// The calls of a model-exchange master, on either standard's layer.
trait MeCalls {
    fn set_time(&self, t: f64) -> bool;
    fn set_states(&self, x: &[f64]) -> bool;
    fn derivatives(&self, dx: &mut [f64]) -> bool;
    fn jacobian_column(&self, state: u32, col: &mut [f64]) -> bool;
    fn set_u(&self, u: f64) -> bool;
    fn x_v(&self) -> [f64; 2];
    fn completed_integrator_step(&self) -> bool;
    /// fmi*EnterEventMode, the event iteration, Continuous-Time Mode; the next time event.
    fn event(&self, enter: bool) -> Option<f64>;
}

/// An FMI 3.0 model-exchange instance, freed on drop.
struct Me3Of<M: ModelExchange> {
    c: fmi3Instance,
    env: usize,
    _m: std::marker::PhantomData<M>,
}

/// The plant's.
type Me3 = Me3Of<LuGreMover>;

impl<M: ModelExchange> Me3Of<M> {
    fn instantiate(name: &str, token: &CStr, env: usize) -> fmi3Instance {
        let name = CString::new(name).unwrap();
        // SAFETY: NUL-terminated strings that live across the call; the callback is ours.
        unsafe {
            abi::instantiate_model_exchange::<M>(
                name.as_ptr(),
                token.as_ptr(),
                false,
                env as *mut c_void,
                Some(log_message),
            )
        }
    }

    fn new() -> Self {
        let env = environment();
        let c = Self::instantiate("fmi3-me", &token_of::<M>(), env);
        assert!(!c.is_null(), "{:?}", messages_of(env));
        Me3Of {
            c,
            env,
            _m: std::marker::PhantomData,
        }
    }

    /// Initialized at t = 0 with `reals` set: in Event Mode.
    fn initialized(reals: &[(u32, f64)]) -> Self {
        let me = Self::new();
        for &(vr, x) in reals {
            assert_eq!(me.set(&[vr], &[x]), OK);
        }
        // SAFETY: a live instance (here and in every method below).
        let s = unsafe { abi::enter_initialization_mode::<M>(me.c, 0.0, false, 0.0) };
        assert_eq!(s, OK);
        assert_eq!(unsafe { abi::exit_initialization_mode_me::<M>(me.c) }, OK);
        me
    }

    fn last_message(&self) -> String {
        messages_of(self.env).pop().unwrap_or_default()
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

    fn time(&self, t: f64) -> fmi3Status {
        unsafe { abi::set_time::<M>(self.c, t) }
    }

    fn put_states(&self, x: &[f64]) -> fmi3Status {
        // SAFETY: `x` has x.len() elements.
        unsafe { abi::set_continuous_states::<M>(self.c, x.as_ptr(), x.len()) }
    }

    fn fill(&self, call: Call, out: &mut [f64]) -> fmi3Status {
        // SAFETY: `out` has out.len() writable elements.
        unsafe { abi::fill::<M>(self.c, call, (out.as_mut_ptr(), out.len())) }
    }

    fn directional(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> fmi3Status {
        // SAFETY: the arrays have the lengths passed with them.
        unsafe {
            abi::get_directional_derivative::<M>(
                self.c,
                (unknowns.as_ptr(), unknowns.len()),
                (knowns.as_ptr(), knowns.len()),
                (seed.as_ptr(), seed.len()),
                (out.as_mut_ptr(), out.len()),
            )
        }
    }

    /// fmi3UpdateDiscreteStates: (status, [needUpdate, terminate, nominals, values,
    /// nextEventTimeDefined], nextEventTime).
    fn update(&self) -> (fmi3Status, [bool; 5], f64) {
        let mut flags = [true, true, true, true, false];
        let mut next = -1.0;
        let [a, b, c, d, e] = &mut flags;
        let ptrs = [a as *mut bool, b, c, d, e];
        // SAFETY: five live flags and one live float.
        let s = unsafe { abi::update_discrete_states::<M>(self.c, ptrs, &mut next) };
        (s, flags, next)
    }

    fn enter_continuous_time_mode(&self) -> fmi3Status {
        unsafe { abi::enter_continuous_time_mode::<M>(self.c) }
    }

    fn enter_event_mode(&self) -> fmi3Status {
        unsafe { abi::enter_event_mode::<M>(self.c) }
    }

    fn completed(&self) -> fmi3Status {
        let (mut enter, mut terminate) = (true, true);
        // SAFETY: two live flags.
        let s = unsafe { abi::completed_integrator_step::<M>(self.c, &mut enter, &mut terminate) };
        if s == OK {
            assert!(!enter && !terminate, "no event asked for");
        }
        s
    }

    /// fmi3EnterEventMode (if `enter`), the event iteration, Continuous-Time Mode; the next
    /// time event.
    fn event_iteration(&self, enter: bool) -> Option<f64> {
        if enter {
            assert_eq!(self.enter_event_mode(), OK);
        }
        let (s, flags, next) = self.update();
        assert_eq!(s, OK, "{}", self.last_message());
        assert!(!flags[0] && !flags[1] && !flags[2]);
        assert_eq!(self.enter_continuous_time_mode(), OK);
        flags[4].then_some(next)
    }

    fn get_state(&self) -> fmi3FMUState {
        let mut s: fmi3FMUState = null_mut();
        assert_eq!(unsafe { abi::get_fmu_state::<M>(self.c, &mut s) }, OK);
        s
    }
}

impl<M: ModelExchange> Drop for Me3Of<M> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { abi::free_instance::<M>(self.c) }
    }
}

impl MeCalls for Me3 {
    fn set_time(&self, t: f64) -> bool {
        self.time(t) == OK
    }
    fn set_states(&self, x: &[f64]) -> bool {
        self.put_states(x) == OK
    }
    fn derivatives(&self, dx: &mut [f64]) -> bool {
        self.fill(Call::GetContinuousStateDerivatives, dx) == OK
    }
    fn jacobian_column(&self, state: u32, col: &mut [f64]) -> bool {
        self.directional(&DERIVATIVES, &[state], &[1.0], col) == OK
    }
    fn set_u(&self, u: f64) -> bool {
        self.set(&[P::U.vr()], &[u]) == OK
    }
    fn x_v(&self) -> [f64; 2] {
        let mut y = [0.0; 2];
        assert_eq!(self.get(&[P::X.vr(), P::Vel.vr()], &mut y), OK);
        y
    }
    fn completed_integrator_step(&self) -> bool {
        self.completed() == OK
    }
    fn event(&self, enter: bool) -> Option<f64> {
        self.event_iteration(enter)
    }
}

/// The FMI 2.0 model exchange of the same binary's model, for comparison.
type Me2 = common::me::Me<LuGreMover>;

impl MeCalls for Me2 {
    fn set_time(&self, t: f64) -> bool {
        Me2::set_time(self, t) == 0
    }
    fn set_states(&self, x: &[f64]) -> bool {
        Me2::set_states(self, x) == 0
    }
    fn derivatives(&self, dx: &mut [f64]) -> bool {
        Me2::derivatives(self, dx) == 0
    }
    fn jacobian_column(&self, state: u32, col: &mut [f64]) -> bool {
        self.directional(&DERIVATIVES, &[state], &[1.0], col) == 0
    }
    fn set_u(&self, u: f64) -> bool {
        self.0.set(&[P::U.vr()], &[u]) == 0
    }
    fn x_v(&self) -> [f64; 2] {
        let mut y = [0.0; 2];
        assert_eq!(self.0.get(&[P::X.vr(), P::Vel.vr()], &mut y), 0);
        y
    }
    fn completed_integrator_step(&self) -> bool {
        Me2::completed_integrator_step(self) == 0
    }
    fn event(&self, enter: bool) -> Option<f64> {
        if enter {
            assert_eq!(self.enter_event_mode(), 0);
        }
        self.event_iteration()
    }
}

/// The continuous-time system as a model-exchange master sees it through `I`.
struct Remote<'a, I: MeCalls>(&'a I);

impl<I: MeCalls> Remote<'_, I> {
    fn at(&self, t: f64, y: &SVector<f64, 3>) {
        assert!(self.0.set_time(t) && self.0.set_states(y.as_slice()));
    }
}

impl<I: MeCalls> OdeSystem<3> for Remote<'_, I> {
    fn rhs(&self, t: f64, y: &SVector<f64, 3>) -> SVector<f64, 3> {
        self.at(t, y);
        let mut dx = [0.0; 3];
        assert!(self.0.derivatives(&mut dx));
        Vector3::from(dx)
    }

    fn jacobian(&self, t: f64, y: &SVector<f64, 3>) -> Matrix3<f64> {
        self.at(t, y);
        let mut j = Matrix3::zeros();
        for (c, &state) in STATES.iter().enumerate() {
            let mut col = [0.0; 3];
            assert!(self.0.jacobian_column(state, &mut col));
            j.set_column(c, &Vector3::from(col));
        }
        j
    }

    /// u is held between communication points and the mass between events.
    fn time_derivative(&self, _t: f64, _y: &SVector<f64, 3>) -> SVector<f64, 3> {
        Vector3::zeros()
    }
}

/// A model-exchange master on RODAS4 over the `loaded` profile at h = 10 ms, u(t_k) held,
/// stopping at the time events the FMU announces: (x, v) at every t_k, and the event times.
fn me_run(me: &impl MeCalls, h: f64, n: usize) -> (Vec<[f64; 2]>, Vec<f64>) {
    let mut next_event = me.event(false);
    let mut y = Vector3::zeros();
    let mut solver = Rosenbrock::<3>::new();
    let tol = Tolerance {
        rtol: 1e-10,
        atol: [1e-12, 1e-12, 1e-17],
    };
    let (mut trace, mut events) = (Vec::new(), Vec::new());
    for k in 0..n {
        let (t, t1) = (k as f64 * h, (k + 1) as f64 * h);
        assert!(me.set_u(Profile::Loaded.force(t)));
        let mut s = t;
        while s < t1 {
            let e = next_event.filter(|&e| e < t1).unwrap_or(t1);
            solver
                .integrate(&Remote(me), s, e, &mut y, &tol, &Limits::default())
                .expect("integrates");
            assert!(me.set_time(e) && me.set_states(y.as_slice()));
            assert!(me.completed_integrator_step());
            if Some(e) == next_event {
                next_event = me.event(true);
                events.push(e);
                solver.reset();
            }
            s = e;
        }
        trace.push(me.x_v());
    }
    (trace, events)
}

/// The same master on FMI 3.0 and FMI 2.0 model exchange: bit-identical (the same model code
/// behind both layers, the same calls); and both within 1e-6 m of the co-simulation, the load
/// steps hit exactly.
#[test]
fn fmi3_model_exchange_is_fmi2_model_exchange_bit_for_bit_and_matches_the_co_simulation() {
    let (h, n) = (1e-2, 2300);
    let me3 = Me3::initialized(&[]);
    let me2 = Me2::initialized(&unique_name("fmi2-me"), &[]);
    let (trace3, events3) = me_run(&me3, h, n);
    let (trace2, events2) = me_run(&me2, h, n);
    assert_eq!(events3, [10.0, 20.0], "the load steps, exactly");
    assert_eq!(events2, events3);
    let bits =
        |tr: &[[f64; 2]]| -> Vec<[u64; 2]> { tr.iter().map(|p| p.map(f64::to_bits)).collect() };
    assert_eq!(
        bits(&trace3),
        bits(&trace2),
        "FMI 3.0 ME and FMI 2.0 ME differ"
    );
    let cs = Raw::<LuGreMover>::started(&unique_name("fmi3-me-cs"), &[], &[]);
    let mut worst = 0.0f64;
    for (k, p) in trace3.iter().enumerate() {
        let t = k as f64 * h;
        assert_eq!(cs.set(&[P::U.vr()], &[Profile::Loaded.force(t)]), 0);
        assert_eq!(cs.step(t, h), 0);
        let mut x = [0.0];
        assert_eq!(cs.get(&[P::X.vr()], &mut x), 0);
        worst = worst.max((x[0] - p[0]).abs());
    }
    println!(
        "loaded, h = 10 ms, 23 s: FMI 3.0 ME (RODAS4) vs CS: max |dx| {worst:e} m; FMI 3.0 ME vs FMI 2.0 ME: identical"
    );
    assert!(worst < 1e-6, "max |dx| = {worst:e}");
    let mut m = [0.0];
    assert_eq!(me3.get(&[P::M.vr()], &mut m), OK);
    assert_eq!(m[0], 3.0, "both load steps applied");
}

#[test]
fn calls_out_of_order_and_of_the_other_interface_are_refused_with_their_cause() {
    let me = Me3::new();
    let mut dx = [0.0; 3];
    assert_eq!(me.fill(Call::GetContinuousStateDerivatives, &mut dx), ERROR);
    assert_eq!(
        me.last_message(),
        "fmi3GetContinuousStateDerivatives is not allowed in state Instantiated"
    );
    let mut n = 7usize;
    // SAFETY: a live instance and a live count (here and below).
    let s =
        unsafe { abi::number_of::<LuGreMover>(me.c, Call::GetNumberOfContinuousStates, &mut n) };
    assert_eq!((s, n), (OK, 3), "any time after instantiation");
    let s = unsafe { abi::number_of::<LuGreMover>(me.c, Call::GetNumberOfEventIndicators, &mut n) };
    assert_eq!((s, n), (OK, 0));
    drop(me);
    let me = Me3::initialized(&[]);
    // Event Mode after initialization.
    assert_eq!(me.put_states(&[0.0; 3]), ERROR);
    assert_eq!(
        me.last_message(),
        "fmi3SetContinuousStates is not allowed in state Event Mode"
    );
    assert_eq!(me.completed(), ERROR);
    assert_eq!(me.enter_event_mode(), ERROR, "already in Event Mode");
    let (mut e, mut t, mut early, mut last) = (false, false, false, 0.0);
    let outs = (&raw mut e, &raw mut t, &raw mut early, &raw mut last);
    // SAFETY: four live outputs.
    assert_eq!(
        unsafe { abi::do_step::<LuGreMover>(me.c, 0.0, 1e-3, outs) },
        ERROR
    );
    assert!(
        me.last_message()
            .starts_with("fmi3DoStep is not available in a model exchange instance"),
        "{}",
        me.last_message()
    );
    assert_eq!(me.update().0, OK);
    assert_eq!(me.enter_continuous_time_mode(), OK);
    assert_eq!(
        me.update().0,
        ERROR,
        "no event iteration in Continuous-Time Mode"
    );
    assert_eq!(
        me.last_message(),
        "fmi3UpdateDiscreteStates is not allowed in state Continuous-Time Mode"
    );
    assert_eq!(me.enter_continuous_time_mode(), ERROR);
    assert_eq!(me.put_states(&[0.1, 0.0, 0.0]), OK);
    assert_eq!(me.completed(), OK);
    // SAFETY: a live instance.
    assert_eq!(unsafe { abi::terminate::<LuGreMover>(me.c) }, OK);
    assert_eq!(me.time(1.0), ERROR);
    assert_eq!(
        me.last_message(),
        "fmi3SetTime is not allowed in state Terminated"
    );
    assert_eq!(me.fill(Call::GetContinuousStates, &mut dx), OK);
    assert_eq!(dx, [0.1, 0.0, 0.0], "the states stay readable");
    // A co-simulation instance of the same binary has no model-exchange functions.
    let env = environment();
    let name = CString::new("cs").unwrap();
    // SAFETY: NUL-terminated strings; the callback is ours.
    let cs = unsafe {
        abi::instantiate_co_simulation::<LuGreMover>(
            name.as_ptr(),
            token().as_ptr(),
            false,
            false,
            env as *mut c_void,
            Some(log_message),
        )
    };
    assert!(!cs.is_null());
    // SAFETY: a live instance.
    assert_eq!(unsafe { abi::set_time::<LuGreMover>(cs, 0.0) }, ERROR);
    assert_eq!(
        messages_of(env).pop().unwrap(),
        "fmi3SetTime is not available in a co-simulation instance"
    );
    // SAFETY: a live instance, freed once.
    unsafe { abi::free_instance::<LuGreMover>(cs) };
    // Instantiation refuses what co-simulation refuses.
    let env = environment();
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    assert!(Me3::instantiate("me", &wrong, env).is_null());
    assert!(Me3::instantiate("", &token(), env).is_null());
    let log = messages_of(env);
    assert!(
        log[0].contains("fmi3InstantiateModelExchange: instantiationToken mismatch"),
        "{log:?}"
    );
    assert!(log[1].contains("instanceName is empty"), "{log:?}");
}

#[test]
fn wrong_sizes_and_non_finite_values_are_refused_and_change_nothing() {
    let me = Me3::initialized(&[]);
    me.event(false);
    let x0 = [0.25, 1e-3, 2e-6];
    assert_eq!(me.put_states(&x0), OK);
    for bad in [
        [f64::NAN, 0.0, 0.0],
        [0.0, f64::INFINITY, 0.0],
        [0.0, 0.0, -f64::INFINITY],
    ] {
        assert_eq!(me.put_states(&bad), ERROR);
        assert!(
            me.last_message().contains("is not finite"),
            "{}",
            me.last_message()
        );
    }
    assert_eq!(me.put_states(&x0[..2]), ERROR);
    assert_eq!(
        me.last_message(),
        "fmi3SetContinuousStates: nContinuousStates = 2, but this FMU has 3 continuous states"
    );
    let mut x = [0.0; 3];
    assert_eq!(me.fill(Call::GetContinuousStates, &mut x), OK);
    assert_eq!(x, x0, "all-or-nothing");
    let mut four = [0.0; 4];
    for call in [
        Call::GetContinuousStates,
        Call::GetContinuousStateDerivatives,
        Call::GetNominalsOfContinuousStates,
    ] {
        assert_eq!(me.fill(call, &mut four), ERROR, "{call:?}");
        assert!(me.last_message().contains("nContinuousStates = 4"));
    }
    assert_eq!(me.fill(Call::GetEventIndicators, &mut four[..1]), ERROR);
    assert!(me.last_message().contains("no event indicators"));
    assert_eq!(me.fill(Call::GetEventIndicators, &mut []), OK);
    let mut nominals = [0.0; 3];
    assert_eq!(
        me.fill(Call::GetNominalsOfContinuousStates, &mut nominals),
        OK
    );
    assert!(nominals.iter().all(|&n| n > 0.0 && n.is_finite()));
    assert_eq!(me.time(f64::NAN), ERROR);
    assert!(me.last_message().contains("is not finite"));
    // Directional derivatives: sizes, what is a known or an unknown, finite seeds.
    let mut out = [0.0; 3];
    assert_eq!(
        me.directional(&DERIVATIVES, &[P::X.vr()], &[1.0, 2.0], &mut out),
        ERROR
    );
    assert!(
        me.last_message().contains("nSeed = 2 must be nKnowns = 1"),
        "{}",
        me.last_message()
    );
    assert_eq!(
        me.directional(&DERIVATIVES, &[P::X.vr()], &[1.0], &mut out[..2]),
        ERROR
    );
    assert_eq!(
        me.directional(&DERIVATIVES, &[P::M0.vr()], &[1.0], &mut out),
        ERROR
    );
    assert!(
        me.last_message()
            .contains("neither an input nor a continuous state")
    );
    assert_eq!(
        me.directional(&[P::U.vr()], &[P::X.vr()], &[1.0], &mut out[..1]),
        ERROR
    );
    assert!(
        me.last_message()
            .contains("neither an output nor a state derivative")
    );
    assert_eq!(
        me.directional(&DERIVATIVES, &[P::X.vr()], &[f64::NAN], &mut out),
        ERROR
    );
    assert!(me.last_message().contains("seed[0] = NaN is not finite"));
    // Derivatives that cannot be evaluated: a total mass of 0.
    assert_eq!(me.set(&[P::MLoad.vr()], &[-1.0]), OK);
    assert_eq!(
        me.fill(Call::GetContinuousStateDerivatives, &mut out),
        ERROR
    );
    assert!(
        me.last_message()
            .starts_with("fmi3GetContinuousStateDerivatives: at t = ")
    );
}

/// fmi3GetDirectionalDerivative is fmi2GetDirectionalDerivative (whose columns
/// tests/plant_me.rs checks against central differences), bit for bit: every output and state
/// derivative against every state and input, in sliding, presliding and after a load step
/// with an extra load, and a seed over all knowns at once.
#[test]
fn the_directional_derivative_is_fmi2s() {
    let (unknowns, knowns) = (PLANT_ME_UNKNOWNS, PLANT_ME_KNOWNS);
    let three = Me3::initialized(&[]);
    let two = Me2::initialized(&unique_name("fmi2-jac"), &[]);
    three.event(false);
    MeCalls::event(&two, false);
    let points: [(f64, [f64; 5]); 3] = [
        (1.0, [0.3, 2e-3, 9e-6, 1.2, 0.0]),
        (4.0, [-0.1, -4e-4, -3e-6, -0.7, 0.5]),
        (12.0, [1.0, 0.2, 1.1e-5, 2.1, 0.25]),
    ];
    let mut compared = 0;
    for (t, k) in points {
        if t > 10.0 {
            assert_eq!(three.time(10.0), OK);
            three.event(true);
            assert!(MeCalls::set_time(&two, 10.0));
            MeCalls::event(&two, true);
        }
        assert_eq!(three.time(t), OK);
        assert_eq!(three.put_states(&k[..3]), OK);
        assert_eq!(three.set(&[P::U.vr(), P::MLoad.vr()], &k[3..]), OK);
        assert!(MeCalls::set_time(&two, t) && MeCalls::set_states(&two, &k[..3]));
        assert_eq!(two.0.set(&[P::U.vr(), P::MLoad.vr()], &k[3..]), 0);
        let seeds: Vec<(Vec<u32>, Vec<f64>)> = knowns
            .iter()
            .map(|&known| (vec![known], vec![1.0]))
            .chain([(knowns.to_vec(), vec![0.5, -2.0, 3e3, 0.25, -0.125])])
            .collect();
        for (known, seed) in seeds {
            let (mut col3, mut col2) = ([0.0; 10], [0.0; 10]);
            assert_eq!(three.directional(&unknowns, &known, &seed, &mut col3), OK);
            assert_eq!(two.directional(&unknowns, &known, &seed, &mut col2), 0);
            assert_eq!(col3, col2, "d/d{known:?} at t = {t}");
            assert!(col3.iter().any(|&d| d != 0.0));
            compared += 1;
        }
    }
    assert_eq!(compared, 18);
}

/// An FMU state taken in Continuous-Time Mode restores the mode, the states, the time and the
/// stretch in force: rerunning from it is bit-identical, also in a fresh instance through the
/// serialized form; a co-simulation instance refuses it.
#[test]
fn fmu_state_round_trips_in_model_exchange() {
    let me = Me3::initialized(&[]);
    me.event(false);
    let run = |me: &Me3, from: f64| -> Vec<u64> {
        let mut y = [0.2, 0.01, 1e-6];
        let mut bits = Vec::new();
        for k in 0..50 {
            let t = from + k as f64 * 1e-2;
            assert_eq!(me.time(t), OK);
            assert_eq!(me.set(&[P::U.vr()], &[2.0 * (t * 1.3).sin()]), OK);
            assert_eq!(me.put_states(&y), OK);
            let mut dx = [0.0; 3];
            assert_eq!(me.fill(Call::GetContinuousStateDerivatives, &mut dx), OK);
            for (yi, di) in y.iter_mut().zip(dx) {
                *yi += 1e-6 * di;
            }
            assert_eq!(me.completed(), OK);
            bits.extend(dx.map(f64::to_bits));
        }
        bits
    };
    // Past the first load step, so that the saved stretch is the second one.
    assert_eq!(me.time(10.0), OK);
    me.event(true);
    let mut state = me.get_state();
    let first = run(&me, 10.0);
    // SAFETY: a live instance and one of its states.
    assert_eq!(unsafe { abi::set_fmu_state::<LuGreMover>(me.c, state) }, OK);
    assert_eq!(run(&me, 10.0), first, "rollback is exact");
    let mut size = 0usize;
    // SAFETY: as above; `bytes` has `size` writable bytes.
    assert_eq!(
        unsafe { abi::serialized_fmu_state_size::<LuGreMover>(me.c, state, &mut size) },
        OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { abi::serialize_fmu_state::<LuGreMover>(me.c, state, bytes.as_mut_ptr(), size) },
        OK
    );
    let fresh = Me3::new();
    let mut restored: fmi3FMUState = null_mut();
    // SAFETY: a live instance; the bytes of a serialized state.
    unsafe {
        assert_eq!(
            abi::deserialize_fmu_state::<LuGreMover>(fresh.c, bytes.as_ptr(), size, &mut restored),
            OK
        );
        assert_eq!(abi::set_fmu_state::<LuGreMover>(fresh.c, restored), OK);
    }
    assert_eq!(
        run(&fresh, 10.0),
        first,
        "in another instance, from the serialized form"
    );
    let mut m = [0.0];
    assert_eq!(fresh.get(&[P::M.vr()], &mut m), OK);
    assert_eq!(m[0], 2.0, "the stretch after the first load step");
    // A co-simulation instance takes the bytes as a state but refuses to become it.
    let env = environment();
    let name = CString::new("cs").unwrap();
    // SAFETY: NUL-terminated strings; the callback is ours; a live instance below.
    unsafe {
        let cs = abi::instantiate_co_simulation::<LuGreMover>(
            name.as_ptr(),
            token().as_ptr(),
            false,
            false,
            env as *mut c_void,
            Some(log_message),
        );
        let mut s: fmi3FMUState = null_mut();
        assert_eq!(
            abi::deserialize_fmu_state::<LuGreMover>(cs, bytes.as_ptr(), size, &mut s),
            OK
        );
        assert_eq!(abi::set_fmu_state::<LuGreMover>(cs, s), ERROR);
        abi::free_instance::<LuGreMover>(cs);
    }
    assert_eq!(
        messages_of(env).pop().unwrap(),
        "fmi3SetFMUState: refused: the state is of a model exchange instance, this one is co-simulation"
    );
    // SAFETY: a live instance and its state, freed once.
    assert_eq!(
        unsafe { abi::free_fmu_state::<LuGreMover>(me.c, &mut state) },
        OK
    );
}

/// fmi3SetTime, fmi3SetContinuousStates, fmi3GetContinuousStateDerivatives,
/// fmi3CompletedIntegratorStep, fmi3SetFloat64, fmi3GetFloat64, fmi3GetDirectionalDerivative
/// and the event iteration at a load step: no allocation.
#[test]
fn the_integrators_path_does_not_allocate() {
    let me = Me3::initialized(&[]);
    me.event(false);
    let (mut dx, mut y, mut col) = ([0.0; 3], [0.0; 2], [0.0; 3]);
    let ((), n) = counted(|| {
        for k in 0..200_000 {
            let t = k as f64 * 1e-4;
            assert_eq!(me.time(t), OK);
            assert_eq!(me.set(&[P::U.vr()], &[(t * 3.0).sin()]), OK);
            assert_eq!(me.put_states(&[1e-3 * t, 1e-3, 1e-7]), OK);
            assert_eq!(me.fill(Call::GetContinuousStateDerivatives, &mut dx), OK);
            assert_eq!(me.completed(), OK);
            if k % 100 == 0 {
                assert_eq!(me.get(&[P::X.vr(), P::A.vr()], &mut y), OK);
                assert_eq!(
                    me.directional(&DERIVATIVES, &[P::Vel.vr()], &[1.0], &mut col),
                    OK
                );
            }
            if k == 100_000 {
                // t = 10 s: the first load step.
                assert_eq!(me.event(true), Some(20.0));
            }
        }
    });
    assert_eq!(n, 0, "allocations on the model-exchange path");
    assert!(dx.iter().all(|d| d.is_finite()));
}

/// The controller's FMI 3.0 model exchange is its FMI 2.0 one: case VI driven through the end
/// of its calibration (the time event both announce) with the same inputs and states, the
/// derivatives and u bit for bit the same; and neither standard's integrator path allocates.
#[test]
fn the_controllers_fmi3_model_exchange_is_its_fmi2_one_without_allocating() {
    use fmu_controller::AdaptiveController;
    use fmu_controller::controller::NX;
    use fmu_controller::params::ControlCase;
    use fmu_controller::variables::ControllerVar as C;
    let case = ControlCase::MassFrictionEstimator.index() as i32;
    let two = common::me::Me::<AdaptiveController>::initialized_with(
        &unique_name("ctrl-me2"),
        &[],
        &[(C::Case.vr(), case)],
    );
    let three = Me3Of::<AdaptiveController>::new();
    let case = [i64::from(case)];
    // Bound to a name: a temporary array's pointer would dangle by the call.
    let case_vr = [C::Case.vr()];
    let refs = (case_vr.as_ptr(), 1);
    // SAFETY: one value reference and one value that live across the call; a live instance.
    let s = unsafe {
        abi::set_values::<AdaptiveController, i64>(
            three.c,
            Type::Int64,
            refs,
            (case.as_ptr(), 1),
            |x| x as f64,
        )
    };
    assert_eq!(s, OK, "{}", three.last_message());
    // SAFETY: a live instance.
    let s =
        unsafe { abi::enter_initialization_mode::<AdaptiveController>(three.c, 0.0, false, 0.0) };
    assert_eq!(s, OK);
    // SAFETY: a live instance.
    let s = unsafe { abi::exit_initialization_mode_me::<AdaptiveController>(three.c) };
    assert_eq!(s, OK, "{}", three.last_message());
    assert_eq!(two.event_iteration(), Some(5.0));
    assert_eq!(three.event_iteration(false), Some(5.0));
    let inputs = [C::X, C::Vel, C::A, C::XRef, C::VRef, C::ARef].map(|v| v.vr());
    let (mut d2, mut d3, mut u2, mut u3) = ([0.0; NX], [0.0; NX], [0.0], [0.0]);
    let (mut worst, mut checked) = (0.0f64, 0);
    let mut run = |ks: std::ops::Range<usize>| {
        for k in ks {
            let t = k as f64 * 2.5e-3;
            let x = [
                0.4 + 0.1 * t.sin(),
                0.1 * t.cos(),
                -0.1 * t.sin(),
                0.0,
                0.0,
                0.0,
            ];
            let mut y = [0.0; NX];
            for (i, yi) in y.iter_mut().enumerate() {
                *yi = 1e-5 * (1.0 + i as f64) * (t + i as f64).cos();
            }
            y[2] = 1.0;
            y[5] = 1.0;
            y[9] = 1.0 + 0.1 * t.sin();
            y[10] = 1.0;
            assert_eq!(two.set_time(t), OK);
            assert_eq!(three.time(t), OK);
            assert_eq!(two.0.set(&inputs, &x), OK);
            assert_eq!(three.set(&inputs, &x), OK);
            assert_eq!(two.set_states(&y), OK);
            assert_eq!(three.put_states(&y), OK);
            assert_eq!(two.derivatives(&mut d2), OK);
            assert_eq!(three.fill(Call::GetContinuousStateDerivatives, &mut d3), OK);
            assert_eq!(two.0.get(&[C::U.vr()], &mut u2), OK);
            assert_eq!(three.get(&[C::U.vr()], &mut u3), OK);
            worst = d2
                .iter()
                .zip(&d3)
                .chain(u2.iter().zip(&u3))
                .map(|(a, b)| (a - b).abs())
                .fold(worst, f64::max);
            checked += 1;
        }
    };
    // Before and after t = 5 s, the end of calibration: an event in both (its log lines, with
    // logging on, are the only allocations, so it stays outside the count).
    let ((), before) = counted(|| run(0..2000));
    assert_eq!(two.set_time(5.0), OK);
    assert_eq!(three.time(5.0), OK);
    assert_eq!(two.enter_event_mode(), OK);
    assert_eq!(two.event_iteration(), None);
    assert_eq!(three.event_iteration(true), None);
    let ((), after) = counted(|| run(2000..4000));
    let n = before + after;
    assert_eq!(n, 0, "allocations on the model-exchange path");
    assert_eq!(worst, 0.0, "FMI 3.0 against FMI 2.0 over {checked} points");
    assert!(d2[9] != 0.0, "M_hat adapts after calibration");
}
