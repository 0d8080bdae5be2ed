//! Hostile input as properties: random sequences of FMI calls with random arguments, run
//! in-process against both FMUs through the very functions their cdylibs export
//! (`fmi2_slave::abi`), each call checked against a small reference model of the standard.
//!
//! After every call:
//! - the status is OK, Warning, Discard or Error (fmi2Fatal would be a caught panic: a bug);
//! - every Error, and every Discard while `logStatusDiscard` is on, came with a new log line for
//!   that instance (NULL and foreign components, which have no logger, must get fmi2Error);
//! - a call the standard forbids in the reference state, or with arguments it must refuse
//!   (unknown value reference, wrong base type, setting an output or a fixed parameter after
//!   initialization, a non-finite or out-of-bounds value, NULL or misaligned arrays with
//!   nvr > 0, a wrong communication point, h <= 0 or not finite, a step beyond stopTime, an FMU
//!   state that is not this instance's, a corrupted or truncated serialized state) is never
//!   answered OK or Warning;
//! - a call the standard allows, with good arguments, is never refused with fmi2Error;
//! - after an OK get of Reals every value is finite; settable variables read back what was set;
//! - no call takes longer than [`CALL_BUDGET`], and a watchdog aborts the process if one has not
//!   returned after [`HANG_LIMIT`];
//! - once every instance is freed, the heap is back where it was before the case (FMU states the
//!   master did not free go with their instance).
//!
//! Cases per FMU: `PROPTEST_CASES`, or [`DEFAULT_CASES`] (what CI runs). Longer:
//! `PROPTEST_CASES=100000 cargo test --release --test fuzz_abi -- --nocapture`. A failing case
//! is shrunk to a minimal call sequence, printed, and saved in
//! `tests/fuzz_abi.proptest-regressions`, whose cases every later run replays first.
//!
//! What the fuzzer found is pinned down as plain tests at the end of this file.

// fmi-sys keeps the C names of the standard's enum constants.
#![allow(non_upper_case_globals)]

use fmi2_slave::sys::*;
use fmi2_slave::{Call, Model};
use fmu_controller::AdaptiveController;
use fmu_plant::LuGreMover;
use model_description::{Causality, Kind, Variable};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, TestCaseError, TestRunner};
use std::cell::RefCell;
use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};
use test_support::alloc::net_bytes;

/// The longest one FMI call may take (a doStep of up to 1e300 s is bounded by max_substeps):
/// 10 s, or `FUZZ_CALL_BUDGET` seconds (scripts/valgrind.sh gives more under valgrind).
fn call_budget() -> Duration {
    static BUDGET: OnceLock<Duration> = OnceLock::new();
    *BUDGET.get_or_init(|| {
        let s = std::env::var("FUZZ_CALL_BUDGET").ok();
        Duration::from_secs_f64(s.and_then(|s| s.parse().ok()).unwrap_or(10.0))
    })
}

/// A call still running after this long is a hang: the watchdog aborts the test process.
fn hang_limit() -> Duration {
    (call_budget() * 4).max(Duration::from_secs(120))
}

/// Cases per FMU when PROPTEST_CASES is not set (about 15 s per FMU in a debug build).
const DEFAULT_CASES: u32 = 1000;

// ---------------------------------------------------------------------------------------------
// Heap accounting: net bytes allocated by this thread, for the leak check of each case.

#[global_allocator]
static ALLOC: test_support::alloc::Counting = test_support::alloc::Counting;

// ---------------------------------------------------------------------------------------------
// Log capture: fmi-sys's C logger formats the message and hands it to the `log` crate on the
// calling thread, so each test thread collects exactly the lines of its own calls.

struct ThreadCapture;

thread_local! {
    static LINES: RefCell<Vec<(String, String)>> = const { RefCell::new(Vec::new()) };
}

impl log::Log for ThreadCapture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        // fmi-sys's logger bridge puts the instance name in the target.
        if record.module_path() == Some("logger") {
            let line = (record.target().to_owned(), record.args().to_string());
            LINES.with(|l| l.borrow_mut().push(line));
        }
    }
    fn flush(&self) {}
}

/// The lines logged on this thread since the last call (the buffer is handed over, not kept).
fn take_lines() -> Vec<(String, String)> {
    LINES.with(|l| std::mem::take(&mut *l.borrow_mut()))
}

fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

// ---------------------------------------------------------------------------------------------
// Watchdog: each fuzzing thread stamps the start of every call; a stamp older than HANG_LIMIT
// means a call that never returned.

struct Heartbeat {
    label: &'static str,
    /// Milliseconds since `EPOCH` at which the running call began, 0 between calls.
    since: AtomicU64,
    calls: AtomicU64,
    /// The running case's operations (Debug), and the index of the one running: what the
    /// watchdog prints, since an abort leaves proptest no chance to report the case.
    case: std::sync::Mutex<String>,
    op: AtomicU64,
}

fn epoch() -> Instant {
    static EPOCH: OnceLock<Instant> = OnceLock::new();
    *EPOCH.get_or_init(Instant::now)
}

fn heartbeat(label: &'static str) -> Arc<Heartbeat> {
    static ALL: std::sync::Mutex<Vec<Arc<Heartbeat>>> = std::sync::Mutex::new(Vec::new());
    static WATCHDOG: OnceLock<()> = OnceLock::new();
    epoch();
    WATCHDOG.get_or_init(|| {
        std::thread::spawn(|| {
            loop {
                std::thread::sleep(Duration::from_millis(500));
                let now = epoch().elapsed().as_millis() as u64;
                for hb in ALL.lock().unwrap().iter() {
                    let since = hb.since.load(Relaxed);
                    if since != 0 && now.saturating_sub(since) > hang_limit().as_millis() as u64 {
                        eprintln!(
                            "fuzz_abi: {}: call #{} has not returned after {} s: hang in \
                             operation {} of the case {}",
                            hb.label,
                            hb.calls.load(Relaxed),
                            hang_limit().as_secs(),
                            hb.op.load(Relaxed),
                            hb.case.lock().map(|c| c.clone()).unwrap_or_default()
                        );
                        std::process::abort();
                    }
                }
            }
        });
    });
    let hb = Arc::new(Heartbeat {
        label,
        since: AtomicU64::new(0),
        calls: AtomicU64::new(0),
        case: std::sync::Mutex::new(String::new()),
        op: AtomicU64::new(0),
    });
    ALL.lock().unwrap().push(hb.clone());
    hb
}

// ---------------------------------------------------------------------------------------------
// The operations a case is made of.

/// How an array argument is passed.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Arr {
    Good,
    Null,
    /// A pointer one byte into a valid buffer: readable, but not aligned for its type.
    Misaligned,
}

/// The component a call goes to.
#[derive(Clone, Copy, Debug)]
enum Target {
    /// A live instance of the FMU under test (index modulo how many are live).
    Live(usize),
    Null,
    /// A live instance of the other FMU.
    Foreign,
    /// A pointer to ordinary memory holding random bytes.
    Junk,
}

#[derive(Clone, Copy, Debug)]
enum NameArg {
    Good,
    Null,
    Empty,
}

#[derive(Clone, Copy, Debug)]
enum GuidArg {
    Good,
    Wrong,
    Null,
}

#[derive(Clone, Copy, Debug)]
enum CatArg {
    Known(usize),
    Unknown,
    Null,
}

/// A Real value for a variable: its start value, the start scaled, or anything.
#[derive(Clone, Copy, Debug)]
enum RealArg {
    Start,
    Scaled(f64),
    Raw(f64),
}

#[derive(Clone, Copy, Debug)]
enum IntArg {
    Start,
    Raw(i32),
}

/// The currentCommunicationPoint of a doStep.
#[derive(Clone, Copy, Debug)]
enum TimeArg {
    /// The instance's time.
    Current,
    /// Off by a few ulps, as a master's sum of steps may be.
    Rounded(i8),
    /// Off by `offset` (never within the standard's rounding).
    Wrong(f64),
    Raw(f64),
}

/// An fmi2FMUstate argument.
#[derive(Clone, Copy, Debug)]
enum StateRef {
    Null,
    /// One of the states this instance made.
    Own(usize),
    /// One of the states another live instance of the same FMU made.
    OtherInstance(usize),
    /// A state freed before (a dangling pointer: compared, never to be dereferenced).
    Freed(usize),
    /// A state of the other FMU.
    ForeignModel,
    Junk,
}

#[derive(Clone, Copy, Debug)]
enum SizeArg {
    Exact,
    Short(usize),
    Long(usize),
    NullBuffer,
}

#[derive(Clone, Debug)]
enum BytesArg {
    /// Bytes serialized earlier in the case, unchanged.
    Blob(usize),
    /// One byte changed (xor with a non-zero mask).
    Corrupt(usize, usize, u8),
    /// Cut short by 1 + n % len bytes.
    Truncated(usize, usize),
    /// One byte appended.
    Extended(usize, u8),
    Junk(Vec<u8>),
    /// NULL with size 0.
    Empty,
}

#[derive(Clone, Copy, Debug)]
enum StatusFn {
    Status,
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Clone, Debug)]
enum Op {
    Instantiate {
        name: NameArg,
        guid: GuidArg,
        co_simulation: bool,
        null_callbacks: bool,
        logging_on: bool,
    },
    Free(Target),
    DebugLogging {
        target: Target,
        on: bool,
        cats: Vec<CatArg>,
        arr: Arr,
    },
    Setup {
        target: Target,
        start: f64,
        stop: Option<f64>,
    },
    Enter(Target),
    Exit(Target),
    /// Enter and exit initialization mode, each call checked.
    Start(Target),
    Terminate(Target),
    Reset(Target),
    GetReal {
        target: Target,
        vrs: Vec<u32>,
        arr_vr: Arr,
        arr_out: Arr,
    },
    GetInteger {
        target: Target,
        vrs: Vec<u32>,
        arr_out: Arr,
    },
    GetBoolean {
        target: Target,
        vrs: Vec<u32>,
        arr_out: Arr,
    },
    GetString {
        target: Target,
        vrs: Vec<u32>,
    },
    SetReal {
        target: Target,
        values: Vec<(u32, RealArg)>,
        arr_vr: Arr,
        arr_val: Arr,
    },
    SetInteger {
        target: Target,
        values: Vec<(u32, IntArg)>,
        arr_val: Arr,
    },
    SetBoolean {
        target: Target,
        values: Vec<(u32, i32)>,
    },
    SetString {
        target: Target,
        vrs: Vec<u32>,
    },
    DoStep {
        target: Target,
        t: TimeArg,
        h: f64,
        no_set_prior: bool,
    },
    /// Several steps of h from the instance's time.
    Run {
        target: Target,
        h: f64,
        n: u8,
    },
    GetStatus {
        target: Target,
        which: StatusFn,
        kind: u32,
        null_out: bool,
    },
    Unsupported {
        target: Target,
        which: u8,
    },
    GetState {
        target: Target,
        into: StateRef,
        null_out: bool,
    },
    SetState {
        target: Target,
        state: StateRef,
    },
    FreeState {
        target: Target,
        state: StateRef,
        null_out: bool,
    },
    Serialize {
        target: Target,
        state: StateRef,
        size: SizeArg,
    },
    Deserialize {
        target: Target,
        bytes: BytesArg,
        into: StateRef,
        null_out: bool,
    },
    /// Get a new state, serialize it, deserialize the bytes into a new state and set that one,
    /// each call checked.
    RoundTrip(Target),
}

// ---------------------------------------------------------------------------------------------
// Strategies.

const HOSTILE_REALS: [f64; 19] = [
    -1.0,
    -2.0,
    -3.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN,
    -0.0,
    0.0,
    f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    1e-14,
    1e-2,
    1e7,
    -1e7,
];

const HOSTILE_INTS: [i32; 12] = [
    i32::MIN,
    -1,
    0,
    1,
    2,
    3,
    5,
    6,
    20,
    1000,
    10_000_001,
    i32::MAX,
];

const HOSTILE_STEPS: [f64; 16] = [
    -1.0,
    -1e-3,
    0.0,
    -0.0,
    5e-324,
    1e-12,
    1e-6,
    10.0,
    100.0,
    1e6,
    1e300,
    f64::MAX,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MIN_POSITIVE,
];

fn target() -> impl Strategy<Value = Target> {
    prop_oneof![
        40 => (0usize..3).prop_map(Target::Live),
        1 => Just(Target::Null),
        1 => Just(Target::Foreign),
        1 => Just(Target::Junk),
    ]
}

fn arr() -> impl Strategy<Value = Arr> {
    prop_oneof![30 => Just(Arr::Good), 1 => Just(Arr::Null), 1 => Just(Arr::Misaligned)]
}

/// Value references: any of the model's (`n`), its inputs more often (where hostile values do
/// the most), and some that do not exist.
fn vr(n: u32, inputs: &[u32]) -> impl Strategy<Value = u32> + use<> {
    prop_oneof![
        10 => 0..n,
        5 => prop::sample::select(inputs.to_vec()),
        1 => prop::sample::select(vec![n, n + 1, 1000, u32::MAX]),
    ]
}

fn vrs(n: u32, inputs: &[u32]) -> impl Strategy<Value = Vec<u32>> + use<> {
    prop::collection::vec(vr(n, inputs), 0..6)
}

fn any_real() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        2 => prop::sample::select(HOSTILE_REALS.to_vec()),
        1 => any::<f64>(),
    ]
}

fn real_arg() -> impl Strategy<Value = RealArg> {
    prop_oneof![
        2 => Just(RealArg::Start),
        4 => (-3.0..3.0f64).prop_map(RealArg::Scaled),
        4 => any_real().prop_map(RealArg::Raw),
    ]
}

fn int_arg() -> impl Strategy<Value = IntArg> {
    prop_oneof![
        1 => Just(IntArg::Start),
        3 => prop::sample::select(HOSTILE_INTS.to_vec()).prop_map(IntArg::Raw),
        // Any value, but no valid max_substeps above 1000: a master that allows 1e7 substeps
        // and steps 1e300 s gets the (bounded, documented) work it asked for, which would only
        // slow the search down.
        1 => any::<i32>()
            .prop_map(|i| IntArg::Raw(if (1001..=10_000_000).contains(&i) { i % 1000 } else { i })),
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => prop::sample::select(vec![1e-3, 1e-2, 0.1, 1.0]),
        2 => 1e-4..2.0f64,
        3 => prop::sample::select(HOSTILE_STEPS.to_vec()),
    ]
}

fn time_arg() -> impl Strategy<Value = TimeArg> {
    prop_oneof![
        12 => Just(TimeArg::Current),
        2 => (-4i8..=4).prop_map(TimeArg::Rounded),
        2 => prop::sample::select(vec![1e-3, -1e-3, 1.0, -1.0, 1e6]).prop_map(TimeArg::Wrong),
        1 => prop::sample::select(HOSTILE_REALS.to_vec()).prop_map(TimeArg::Raw),
    ]
}

fn state_ref() -> impl Strategy<Value = StateRef> {
    prop_oneof![
        3 => Just(StateRef::Null),
        8 => (0usize..4).prop_map(StateRef::Own),
        1 => (0usize..4).prop_map(StateRef::OtherInstance),
        1 => (0usize..4).prop_map(StateRef::Freed),
        1 => Just(StateRef::ForeignModel),
        1 => Just(StateRef::Junk),
    ]
}

fn bytes_arg() -> impl Strategy<Value = BytesArg> {
    prop_oneof![
        6 => (0usize..4).prop_map(BytesArg::Blob),
        3 => (0usize..4, any::<usize>(), 1u8..=255).prop_map(|(i, p, x)| BytesArg::Corrupt(i, p, x)),
        2 => (0usize..4, any::<usize>()).prop_map(|(i, n)| BytesArg::Truncated(i, n)),
        1 => (0usize..4, any::<u8>()).prop_map(|(i, b)| BytesArg::Extended(i, b)),
        1 => prop::collection::vec(any::<u8>(), 0..300).prop_map(BytesArg::Junk),
        1 => Just(BytesArg::Empty),
    ]
}

fn cat_arg() -> impl Strategy<Value = CatArg> {
    prop_oneof![
        10 => (0usize..6).prop_map(CatArg::Known),
        1 => Just(CatArg::Unknown),
        1 => Just(CatArg::Null),
    ]
}

fn lifecycle_op() -> impl Strategy<Value = Op> {
    prop_oneof![
        2 => (
            prop_oneof![20 => Just(NameArg::Good), 1 => Just(NameArg::Null), 1 => Just(NameArg::Empty)],
            prop_oneof![20 => Just(GuidArg::Good), 1 => Just(GuidArg::Wrong), 1 => Just(GuidArg::Null)],
            prop::bool::weighted(0.95),
            prop::bool::weighted(0.03),
            any::<bool>(),
        )
            .prop_map(|(name, guid, co_simulation, null_callbacks, logging_on)| Op::Instantiate {
                name,
                guid,
                co_simulation,
                null_callbacks,
                logging_on,
            }),
        1 => target().prop_map(Op::Free),
        2 => (
            target(),
            any::<bool>(),
            prop_oneof![
                10 => prop::collection::vec(cat_arg(), 0..4),
                1 => prop::collection::vec(cat_arg(), 20..32),
            ],
            arr(),
        )
            .prop_map(|(target, on, cats, arr)| Op::DebugLogging { target, on, cats, arr }),
        4 => (
            target(),
            prop_oneof![4 => Just(0.0), 1 => any_real()],
            prop_oneof![3 => Just(None), 1 => any_real().prop_map(Some), 1 => prop::sample::select(vec![1.0, 5.0, 30.0]).prop_map(Some)],
        )
            .prop_map(|(target, start, stop)| Op::Setup { target, start, stop }),
        2 => target().prop_map(Op::Enter),
        2 => target().prop_map(Op::Exit),
        8 => target().prop_map(Op::Start),
        1 => target().prop_map(Op::Terminate),
        1 => target().prop_map(Op::Reset),
    ]
}

fn value_op(n: u32, inputs: &[u32]) -> impl Strategy<Value = Op> + use<> {
    prop_oneof![
        4 => (target(), vrs(n, inputs), arr(), arr())
            .prop_map(|(target, vrs, arr_vr, arr_out)| Op::GetReal { target, vrs, arr_vr, arr_out }),
        1 => (target(), vrs(n, inputs), arr())
            .prop_map(|(target, vrs, arr_out)| Op::GetInteger { target, vrs, arr_out }),
        1 => (target(), vrs(n, inputs), arr())
            .prop_map(|(target, vrs, arr_out)| Op::GetBoolean { target, vrs, arr_out }),
        1 => (target(), vrs(n, inputs)).prop_map(|(target, vrs)| Op::GetString { target, vrs }),
        8 => (target(), prop::collection::vec((vr(n, inputs), real_arg()), 0..4), arr(), arr())
            .prop_map(|(target, values, arr_vr, arr_val)| Op::SetReal { target, values, arr_vr, arr_val }),
        2 => (target(), prop::collection::vec((vr(n, inputs), int_arg()), 0..3), arr())
            .prop_map(|(target, values, arr_val)| Op::SetInteger { target, values, arr_val }),
        1 => (target(), prop::collection::vec((vr(n, inputs), prop::sample::select(vec![0, 1, 2, -1])), 0..3))
            .prop_map(|(target, values)| Op::SetBoolean { target, values }),
        1 => (target(), vrs(n, inputs)).prop_map(|(target, vrs)| Op::SetString { target, vrs }),
    ]
}

fn stepping_op() -> impl Strategy<Value = Op> {
    prop_oneof![
        8 => (target(), time_arg(), step_size(), any::<bool>())
            .prop_map(|(target, t, h, no_set_prior)| Op::DoStep { target, t, h, no_set_prior }),
        3 => (target(), prop::sample::select(vec![1e-3, 1e-2, 0.1]), 1u8..20)
            .prop_map(|(target, h, n)| Op::Run { target, h, n }),
        2 => (
            target(),
            prop::sample::select(vec![StatusFn::Status, StatusFn::Real, StatusFn::Integer, StatusFn::Boolean, StatusFn::String]),
            prop_oneof![5 => 0u32..4, 1 => any::<u32>()],
            prop::bool::weighted(0.1),
        )
            .prop_map(|(target, which, kind, null_out)| Op::GetStatus { target, which, kind, null_out }),
        1 => (target(), 0u8..4).prop_map(|(target, which)| Op::Unsupported { target, which }),
    ]
}

fn state_op() -> impl Strategy<Value = Op> {
    prop_oneof![
        4 => (target(), state_ref(), prop::bool::weighted(0.05))
            .prop_map(|(target, into, null_out)| Op::GetState { target, into, null_out }),
        3 => (target(), state_ref()).prop_map(|(target, state)| Op::SetState { target, state }),
        2 => (target(), state_ref(), prop::bool::weighted(0.05))
            .prop_map(|(target, state, null_out)| Op::FreeState { target, state, null_out }),
        3 => (
            target(),
            state_ref(),
            prop_oneof![
                6 => Just(SizeArg::Exact),
                1 => (1usize..200).prop_map(SizeArg::Short),
                1 => (1usize..200).prop_map(SizeArg::Long),
                1 => Just(SizeArg::NullBuffer),
            ],
        )
            .prop_map(|(target, state, size)| Op::Serialize { target, state, size }),
        3 => (target(), bytes_arg(), state_ref(), prop::bool::weighted(0.05))
            .prop_map(|(target, bytes, into, null_out)| Op::Deserialize { target, bytes, into, null_out }),
        2 => target().prop_map(Op::RoundTrip),
    ]
}

fn op(n: u32, inputs: Vec<u32>) -> impl Strategy<Value = Op> {
    prop_oneof![5 => lifecycle_op(), 5 => value_op(n, &inputs), 5 => stepping_op(), 3 => state_op()]
}

fn case(n: u32, inputs: Vec<u32>) -> impl Strategy<Value = (Vec<Op>, u64)> {
    (prop::collection::vec(op(n, inputs), 1..60), any::<u64>())
}

// ---------------------------------------------------------------------------------------------
// The reference model.

/// The co-simulation states of FMI 2.0 that these FMUs can be in (no asynchronous steps).
#[derive(Clone, Copy, Debug, PartialEq)]
enum St {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    Terminated,
}

/// The groups of functions of the standard's state table (FMI 2.0, sec. 4.2.4).
#[derive(Clone, Copy, Debug)]
enum Group {
    /// fmi2SetDebugLogging, fmi2Reset, the FMU-state functions: any state but fatal.
    Any,
    /// fmi2SetupExperiment, fmi2EnterInitializationMode.
    Instantiated,
    /// fmi2ExitInitializationMode.
    Init,
    /// fmi2Terminate.
    Terminate,
    /// fmi2GetXXX.
    Get,
    /// fmi2SetXXX.
    Set,
    /// fmi2DoStep.
    DoStep,
    /// fmi2GetXXXStatus.
    Status,
}

fn allowed(group: Group, st: St) -> bool {
    use St::*;
    match group {
        Group::Any => true,
        Group::Instantiated => st == Instantiated,
        Group::Init => st == Init,
        Group::Terminate => matches!(st, StepComplete | StepFailed),
        Group::Get => matches!(st, Init | StepComplete | StepFailed | Terminated),
        Group::Set => matches!(st, Instantiated | Init | StepComplete),
        Group::DoStep => st == StepComplete,
        Group::Status => matches!(st, StepComplete | StepFailed | Terminated),
    }
}

/// What the reference knows of an instance (and what an FMU state saves of it).
#[derive(Clone, Debug)]
struct Snap {
    st: St,
    time: f64,
    stop: Option<f64>,
    last_ok: f64,
    /// Values set since instantiation or reset, by value reference.
    set: HashMap<u32, f64>,
}

impl Snap {
    fn new() -> Snap {
        Snap {
            st: St::Instantiated,
            time: 0.0,
            stop: None,
            last_ok: 0.0,
            set: HashMap::new(),
        }
    }
}

struct Inst {
    c: fmi2Component,
    name: String,
    now: Snap,
    /// Whether Discard messages reach the logger (logStatusDiscard on).
    discards_logged: bool,
    /// The states this instance made, with what they saved.
    states: Vec<(fmi2FMUstate, Snap)>,
}

/// The expectation of one call: must it be refused, must it succeed, or either?
#[derive(Clone, Copy, Debug, PartialEq)]
enum Expect {
    Refused,
    Accepted,
    /// Accepted, unless refused with a log line that contains this text.
    AcceptedUnless(&'static str),
    Either,
}

fn legal(cond: bool) -> Expect {
    if cond {
        Expect::Accepted
    } else {
        Expect::Refused
    }
}

/// Totals over a run, printed at the end.
#[derive(Default, Debug)]
struct Totals {
    cases: u64,
    calls: u64,
    ok: u64,
    warning: u64,
    discard: u64,
    error: u64,
    steps_ok: u64,
    steps_discarded: u64,
    simulated_time: f64,
    states_restored: u64,
    deserialized: u64,
    slowest_call: Duration,
}

thread_local! {
    static TOTALS: RefCell<Totals> = RefCell::new(Totals::default());
}

fn status_name(s: fmi2Status) -> &'static str {
    match s {
        fmi2Status_fmi2OK => "OK",
        fmi2Status_fmi2Warning => "Warning",
        fmi2Status_fmi2Discard => "Discard",
        fmi2Status_fmi2Error => "Error",
        fmi2Status_fmi2Fatal => "Fatal",
        fmi2Status_fmi2Pending => "Pending",
        _ => "(not a status)",
    }
}

fn is_success(s: fmi2Status) -> bool {
    s == fmi2Status_fmi2OK || s == fmi2Status_fmi2Warning
}

/// Whether `a` and `b` are the same communication point beyond doubt, certainly different, or
/// in between (where the reference does not judge).
fn same_point(a: f64, b: f64) -> Option<bool> {
    let scale = a.abs().max(b.abs()).max(1.0);
    let d = (a - b).abs();
    if d <= 1e-12 * scale {
        Some(true)
    } else if d > 1e-6 * scale || d.is_nan() {
        Some(false)
    } else {
        None
    }
}

const CATEGORIES: [&CStr; 6] = [
    c"logEvents",
    c"logStatusWarning",
    c"logStatusDiscard",
    c"logStatusError",
    c"logStatusFatal",
    c"logAll",
];

/// A misaligned pointer of type `T` into `buf` (whose bytes are valid to read).
fn misaligned<T>(buf: &mut [u64]) -> *mut T {
    buf.as_mut_ptr().cast::<u8>().wrapping_add(1).cast()
}

/// The slave's `abi` functions as this file calls them, each a safe wrapper: every pointer the
/// harness passes is one the layer's contract (`fmi2_slave::abi`, "Safety") allows: valid for
/// the count given with it, NULL, misaligned into a live buffer, a live buffer of junk as a
/// component, or an FMU state that is looked up before it is read; and no component is used
/// after it is freed.
mod abi {
    use fmi2_slave::sys::*;
    use fmi2_slave::{Call, Model};

    macro_rules! safe {
        ($(fn $name:ident($($arg:ident: $t:ty),*) -> $ret:ty;)*) => {$(
            pub fn $name<M: Model>($($arg: $t),*) -> $ret {
                // SAFETY: the arguments keep the contract (see the module).
                unsafe { fmi2_slave::abi::$name::<M>($($arg),*) }
            }
        )*};
    }

    pub fn free_instance<M: Model>(c: fmi2Component) {
        // SAFETY: as for the other functions (see the module).
        unsafe { fmi2_slave::abi::free_instance::<M>(c) }
    }

    type Vr = *const fmi2ValueReference;

    safe! {
        fn instantiate(name: fmi2String, ty: fmi2Type, guid: fmi2String,
            cb: *const fmi2CallbackFunctions, logging_on: fmi2Boolean) -> fmi2Component;
        fn set_debug_logging(c: fmi2Component, on: fmi2Boolean, n: usize,
            cats: *const fmi2String) -> fmi2Status;
        fn setup_experiment(c: fmi2Component, tol_defined: fmi2Boolean, tol: fmi2Real,
            start: fmi2Real, stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status;
        fn enter_initialization_mode(c: fmi2Component) -> fmi2Status;
        fn exit_initialization_mode(c: fmi2Component) -> fmi2Status;
        fn terminate(c: fmi2Component) -> fmi2Status;
        fn reset(c: fmi2Component) -> fmi2Status;
        fn get_real(c: fmi2Component, vr: Vr, n: usize, v: *mut fmi2Real) -> fmi2Status;
        fn get_integer(c: fmi2Component, vr: Vr, n: usize, v: *mut fmi2Integer) -> fmi2Status;
        fn get_boolean(c: fmi2Component, vr: Vr, n: usize, v: *mut fmi2Boolean) -> fmi2Status;
        fn get_string(c: fmi2Component, vr: Vr, n: usize, v: *mut fmi2String) -> fmi2Status;
        fn set_real(c: fmi2Component, vr: Vr, n: usize, v: *const fmi2Real) -> fmi2Status;
        fn set_integer(c: fmi2Component, vr: Vr, n: usize, v: *const fmi2Integer) -> fmi2Status;
        fn set_boolean(c: fmi2Component, vr: Vr, n: usize, v: *const fmi2Boolean) -> fmi2Status;
        fn set_string(c: fmi2Component, vr: Vr, n: usize, v: *const fmi2String) -> fmi2Status;
        fn do_step(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean) -> fmi2Status;
        fn unsupported(c: fmi2Component, call: Call, capability: &str) -> fmi2Status;
        fn get_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status;
        fn get_real_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status;
        fn get_integer_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Integer)
            -> fmi2Status;
        fn get_boolean_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean)
            -> fmi2Status;
        fn get_string_status(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2String)
            -> fmi2Status;
        fn get_fmu_state(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status;
        fn set_fmu_state(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status;
        fn free_fmu_state(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status;
        fn serialized_fmu_state_size(c: fmi2Component, s: fmi2FMUstate, n: *mut usize)
            -> fmi2Status;
        fn serialize_fmu_state(c: fmi2Component, s: fmi2FMUstate, b: *mut fmi2Byte, n: usize)
            -> fmi2Status;
        fn deserialize_fmu_state(c: fmi2Component, b: *const fmi2Byte, n: usize,
            s: *mut fmi2FMUstate) -> fmi2Status;
    }
}

/// One case against FMU `M`, with an instance of `F` as the foreign component.
struct Harness<M: Model, F: Model> {
    vars: &'static [Variable],
    live: Vec<Inst>,
    foreign: fmi2Component,
    foreign_state: fmi2FMUstate,
    junk: Vec<u64>,
    freed_states: Vec<fmi2FMUstate>,
    blobs: Vec<(Vec<u8>, Snap)>,
    next_name: usize,
    case_id: u64,
    heartbeat: Arc<Heartbeat>,
    _m: std::marker::PhantomData<(M, F)>,
}

type R = Result<(), TestCaseError>;

impl<M: Model, F: Model> Harness<M, F> {
    fn new(seed: u64, heartbeat: Arc<Heartbeat>) -> Self {
        let cb = callbacks();
        let fname = c"fuzz-foreign";
        let fguid = CString::new(F::info().guid.as_str()).unwrap();
        let foreign = abi::instantiate::<F>(
            fname.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            fguid.as_ptr(),
            &cb,
            0,
        );
        assert!(!foreign.is_null());
        let mut foreign_state = null_mut();
        assert_eq!(
            abi::get_fmu_state::<F>(foreign, &mut foreign_state),
            fmi2Status_fmi2OK
        );
        // Random bytes, with the first word of every 64 a plausible-looking pointer-sized value.
        let mut x = seed | 1;
        let junk = (0..1024)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x
            })
            .collect();
        let case_id = TOTALS.with(|t| t.borrow().cases);
        let mut h = Harness {
            vars: &M::info().description.variables,
            live: Vec::new(),
            foreign,
            foreign_state,
            junk,
            freed_states: Vec::new(),
            blobs: Vec::new(),
            next_name: 0,
            case_id,
            heartbeat,
            _m: std::marker::PhantomData,
        };
        h.instantiate_good();
        h
    }

    fn new_name(&mut self) -> String {
        self.next_name += 1;
        format!(
            "{}-{}-{}",
            M::info().description.model_identifier,
            self.case_id,
            self.next_name
        )
    }

    fn instantiate_good(&mut self) {
        let name = self.new_name();
        let n = CString::new(name.as_str()).unwrap();
        let g = CString::new(M::info().guid.as_str()).unwrap();
        let cb = callbacks();
        let c = abi::instantiate::<M>(n.as_ptr(), fmi2Type_fmi2CoSimulation, g.as_ptr(), &cb, 0);
        assert!(!c.is_null());
        let _ = take_lines();
        self.live.push(Inst {
            c,
            name,
            now: Snap::new(),
            discards_logged: true,
            states: Vec::new(),
        });
    }

    /// Times a call and checks what every call must satisfy; returns the status.
    fn call(
        &mut self,
        f: impl FnOnce() -> fmi2Status,
    ) -> Result<(fmi2Status, Vec<(String, String)>), TestCaseError> {
        let _ = take_lines();
        self.heartbeat.calls.fetch_add(1, Relaxed);
        self.heartbeat
            .since
            .store(epoch().elapsed().as_millis().max(1) as u64, Relaxed);
        let t0 = Instant::now();
        let s = f();
        let took = t0.elapsed();
        self.heartbeat.since.store(0, Relaxed);
        let lines = take_lines();
        TOTALS.with(|t| {
            let mut t = t.borrow_mut();
            t.calls += 1;
            t.slowest_call = t.slowest_call.max(took);
            match s {
                fmi2Status_fmi2OK => t.ok += 1,
                fmi2Status_fmi2Warning => t.warning += 1,
                fmi2Status_fmi2Discard => t.discard += 1,
                fmi2Status_fmi2Error => t.error += 1,
                _ => {}
            }
        });
        prop_assert!(took < call_budget(), "a call took {took:?}");
        prop_assert!(
            matches!(
                s,
                fmi2Status_fmi2OK
                    | fmi2Status_fmi2Warning
                    | fmi2Status_fmi2Discard
                    | fmi2Status_fmi2Error
            ),
            "status {} ({s}); log: {lines:?}",
            status_name(s)
        );
        Ok((s, lines))
    }

    /// The component of `target`, and the index of the live instance if it is one.
    fn component(&mut self, target: Target) -> (fmi2Component, Option<usize>) {
        match target {
            Target::Live(i) if !self.live.is_empty() => {
                let i = i % self.live.len();
                (self.live[i].c, Some(i))
            }
            Target::Live(_) | Target::Null => (null_mut(), None),
            Target::Foreign => (self.foreign, None),
            Target::Junk => (self.junk.as_mut_ptr().cast(), None),
        }
    }

    /// Runs a call on `target` and checks it against `expect` and the logging rule.
    fn check(
        &mut self,
        target: Target,
        what: &str,
        expect: impl FnOnce(&Inst) -> Expect,
        f: impl FnOnce(fmi2Component) -> fmi2Status,
    ) -> Result<(fmi2Status, Option<usize>), TestCaseError> {
        let (c, i) = self.component(target);
        let (s, lines) = self.call(|| f(c))?;
        let Some(i) = i else {
            prop_assert_eq!(
                s,
                fmi2Status_fmi2Error,
                "{} on a {:?} component must be refused",
                what,
                target
            );
            return Ok((s, None));
        };
        let inst = &self.live[i];
        let e = expect(inst);
        match e {
            Expect::Refused => prop_assert!(
                !is_success(s),
                "{what} in state {:?} must be refused, got {}",
                inst.now.st,
                status_name(s)
            ),
            Expect::Accepted => prop_assert!(
                s != fmi2Status_fmi2Error,
                "{what} in state {:?} is legal, got fmi2Error: {lines:?}",
                inst.now.st
            ),
            Expect::AcceptedUnless(why) => prop_assert!(
                s != fmi2Status_fmi2Error || lines.iter().any(|(_, l)| l.contains(why)),
                "{what} in state {:?} is legal, got fmi2Error: {lines:?}",
                inst.now.st
            ),
            Expect::Either => {}
        }
        let must_log =
            s == fmi2Status_fmi2Error || (s == fmi2Status_fmi2Discard && inst.discards_logged);
        if must_log {
            prop_assert!(
                lines.iter().any(|(n, _)| *n == inst.name),
                "{what} answered {} with no log line for {}; lines: {lines:?}",
                status_name(s),
                inst.name
            );
        }
        Ok((s, Some(i)))
    }

    fn var(&self, vr: u32) -> Option<&'static Variable> {
        self.vars.get(vr as usize)
    }

    fn enum_items(kind: Kind) -> Option<usize> {
        match kind {
            Kind::Enumeration { type_name } => M::info()
                .description
                .enumerations
                .iter()
                .find(|e| e.name == type_name)
                .map(|e| e.items.len()),
            _ => None,
        }
    }

    /// Whether setting `vr` of base type `ty` to `x` in state `st` is legal; `None` when the
    /// reference does not judge.
    fn settable(&self, st: St, vr: u32, ty: &str, x: f64) -> bool {
        let Some(v) = self.var(vr) else { return false };
        if v.kind.base_type() != ty || !v.is_settable() || !x.is_finite() {
            return false;
        }
        if st == St::StepComplete
            && v.causality == Causality::Parameter
            && v.variability != model_description::Variability::Tunable
        {
            return false;
        }
        if v.min.is_some_and(|lo| x < lo) || v.max.is_some_and(|hi| x > hi) {
            return false;
        }
        if let Some(n) = Self::enum_items(v.kind)
            && !(1.0..=n as f64).contains(&x)
        {
            return false;
        }
        true
    }

    /// What a get of `vr` must return after success, if the reference knows.
    fn known_value(inst: &Inst, v: &Variable, vr: u32) -> Option<f64> {
        if !v.is_settable() {
            return None;
        }
        inst.now.set.get(&vr).copied().or(v.start)
    }

    fn gettable(&self, vrs: &[u32], ty: &str) -> bool {
        vrs.iter()
            .all(|&vr| self.var(vr).is_some_and(|v| v.kind.base_type() == ty))
    }

    fn run(&mut self, ops: &[Op]) -> R {
        for (i, op) in ops.iter().enumerate() {
            self.heartbeat.op.store(i as u64, Relaxed);
            self.op(op)?;
        }
        // The foreign instance survived every call made on it through the wrong FMU.
        let vr = 0u32;
        let mut x = 0.0;
        prop_assert_eq!(
            abi::enter_initialization_mode::<F>(self.foreign),
            fmi2Status_fmi2OK
        );
        let s = abi::get_real::<F>(self.foreign, &vr, 1, &mut x);
        prop_assert!(
            is_success(s),
            "the foreign instance answers {}",
            status_name(s)
        );
        Ok(())
    }

    /// Runs one operation of a case: one FMI call (or a short sequence), checked.
    fn op(&mut self, op: &Op) -> R {
        match op {
            Op::Instantiate { .. } => self.op_instantiate(op),
            Op::Free(_) => self.op_free(op),
            Op::DebugLogging { .. } => self.op_debug_logging(op),
            Op::Setup { .. } => self.op_setup(op),
            Op::Enter(target) => self.enter(*target),
            Op::Exit(target) => self.exit(*target),
            Op::Start(target) => {
                self.enter(*target)?;
                self.exit(*target)
            }
            Op::Terminate(_) => self.op_terminate(op),
            Op::Reset(_) => self.op_reset(op),
            Op::GetReal { .. } => self.op_get_real(op),
            Op::GetInteger { .. } => self.op_get_integer(op),
            Op::GetBoolean { .. } => self.op_get_boolean(op),
            Op::GetString { .. } => self.op_get_string(op),
            Op::SetReal { .. } => self.op_set_real(op),
            Op::SetInteger { .. } => self.op_set_integer(op),
            Op::SetBoolean { .. } => self.op_set_boolean(op),
            Op::SetString { .. } => self.op_set_string(op),
            Op::DoStep { .. } => self.op_do_step(op),
            Op::Run { .. } => self.op_run(op),
            Op::GetStatus {
                target,
                which,
                kind,
                null_out,
            } => self.status(*target, *which, *kind, *null_out),
            Op::Unsupported { .. } => self.op_unsupported(op),
            Op::GetState {
                target,
                into,
                null_out,
            } => self.get_state(*target, *into, *null_out),
            Op::SetState { .. } => self.op_set_state(op),
            Op::FreeState { .. } => self.op_free_state(op),
            Op::Serialize {
                target,
                state,
                size,
            } => self.serialize(*target, *state, *size),
            Op::Deserialize {
                target,
                bytes,
                into,
                null_out,
            } => self.deserialize(*target, bytes, *into, *null_out),
            Op::RoundTrip(_) => self.op_round_trip(op),
        }
    }

    fn op_instantiate(&mut self, op: &Op) -> R {
        let Op::Instantiate {
            name,
            guid,
            co_simulation,
            null_callbacks,
            logging_on,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        if self.live.len() >= 3 {
            return Ok(());
        }
        let fresh = self.new_name();
        let n = CString::new(fresh.as_str()).unwrap();
        let name_ptr = match name {
            NameArg::Good => n.as_ptr(),
            NameArg::Null => null(),
            NameArg::Empty => c"".as_ptr(),
        };
        let good_guid = CString::new(M::info().guid.as_str()).unwrap();
        let guid_ptr = match guid {
            GuidArg::Good => good_guid.as_ptr(),
            GuidArg::Wrong => c"{00000000-0000-0000-0000-000000000000}".as_ptr(),
            GuidArg::Null => null(),
        };
        let cb = callbacks();
        let cb_ptr: *const fmi2CallbackFunctions = if *null_callbacks { null() } else { &cb };
        let ty = if *co_simulation {
            fmi2Type_fmi2CoSimulation
        } else {
            fmi2Type_fmi2ModelExchange
        };
        let _ = take_lines();
        let c = abi::instantiate::<M>(name_ptr, ty, guid_ptr, cb_ptr, *logging_on as i32);
        let lines = take_lines();
        TOTALS.with(|t| t.borrow_mut().calls += 1);
        let good_but_type =
            matches!(name, NameArg::Good) && matches!(guid, GuidArg::Good) && !null_callbacks;
        let good = good_but_type && *co_simulation;
        let model_exchange = M::info().description.model_exchange.is_some();
        if good_but_type && !*co_simulation && model_exchange {
            // A model-exchange instance of an FMU that has the interface (the plant): made,
            // and freed at once, since this reference models the co-simulation state machine
            // only (tests/plant_me.rs covers model exchange).
            prop_assert!(
                !c.is_null(),
                "a good model-exchange fmi2Instantiate failed: {lines:?}"
            );
            abi::free_instance::<M>(c);
        } else if good {
            prop_assert!(!c.is_null(), "a good fmi2Instantiate failed: {lines:?}");
            self.live.push(Inst {
                c,
                name: fresh,
                now: Snap::new(),
                discards_logged: true,
                states: Vec::new(),
            });
        } else {
            prop_assert!(
                c.is_null(),
                "a bad fmi2Instantiate ({op:?}) gave an instance"
            );
            if !null_callbacks {
                let logged_as = if matches!(name, NameArg::Good) {
                    fresh.as_str()
                } else {
                    ""
                };
                prop_assert!(
                    lines.iter().any(|(n, _)| n == logged_as),
                    "fmi2Instantiate refused without a log line: {lines:?}"
                );
            }
        }
        Ok(())
    }

    fn op_free(&mut self, op: &Op) -> R {
        let Op::Free(target) = op else {
            unreachable!("dispatched by `op`");
        };
        let (c, i) = self.component(*target);
        self.call(|| {
            abi::free_instance::<M>(c);
            fmi2Status_fmi2OK
        })?;
        if let Some(i) = i {
            let inst = self.live.remove(i);
            // Its states went with it.
            self.freed_states
                .extend(inst.states.iter().map(|(p, _)| *p));
        }
        Ok(())
    }

    fn op_debug_logging(&mut self, op: &Op) -> R {
        let Op::DebugLogging {
            target,
            on,
            cats,
            arr,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        let mut ptrs: Vec<fmi2String> = cats
            .iter()
            .map(|c| match c {
                CatArg::Known(k) => CATEGORIES[*k].as_ptr(),
                CatArg::Unknown => c"logNothing".as_ptr(),
                CatArg::Null => null(),
            })
            .collect();
        let mut buf = vec![0u64; ptrs.len() + 1];
        let p: *const fmi2String = match arr {
            Arr::Good => ptrs.as_mut_ptr(),
            Arr::Null => null(),
            Arr::Misaligned => misaligned(&mut buf),
        };
        let arr_ok = *arr == Arr::Good || cats.is_empty();
        let names_ok = cats.len() <= 24 && cats.iter().all(|c| matches!(c, CatArg::Known(_)));
        let (s, i) = self.check(
            *target,
            "fmi2SetDebugLogging",
            |inst| legal(allowed(Group::Any, inst.now.st) && arr_ok && names_ok),
            |c| abi::set_debug_logging::<M>(c, *on as i32, cats.len(), p),
        )?;
        if let Some(i) = i
            && is_success(s)
        {
            let discard = cats.iter().any(|c| matches!(c, CatArg::Known(2)));
            if cats.is_empty() || discard {
                self.live[i].discards_logged = *on;
            }
        }
        Ok(())
    }

    fn op_setup(&mut self, op: &Op) -> R {
        let Op::Setup {
            target,
            start,
            stop,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        let good_times = start.is_finite() && stop.is_none_or(|s| s >= *start);
        let (s, i) = self.check(
            *target,
            "fmi2SetupExperiment",
            |inst| legal(allowed(Group::Instantiated, inst.now.st) && good_times),
            |c| {
                abi::setup_experiment::<M>(
                    c,
                    0,
                    0.0,
                    *start,
                    stop.is_some() as i32,
                    stop.unwrap_or(f64::NAN),
                )
            },
        )?;
        if let Some(i) = i
            && is_success(s)
        {
            let now = &mut self.live[i].now;
            now.time = *start;
            now.last_ok = *start;
            now.stop = *stop;
        }
        Ok(())
    }

    fn op_terminate(&mut self, op: &Op) -> R {
        let Op::Terminate(target) = op else {
            unreachable!("dispatched by `op`");
        };
        let (s, i) = self.check(
            *target,
            "fmi2Terminate",
            |inst| legal(allowed(Group::Terminate, inst.now.st)),
            |c| abi::terminate::<M>(c),
        )?;
        if let Some(i) = i
            && is_success(s)
        {
            self.live[i].now.st = St::Terminated;
        }
        Ok(())
    }

    fn op_reset(&mut self, op: &Op) -> R {
        let Op::Reset(target) = op else {
            unreachable!("dispatched by `op`");
        };
        let (s, i) = self.check(
            *target,
            "fmi2Reset",
            |inst| legal(allowed(Group::Any, inst.now.st)),
            |c| abi::reset::<M>(c),
        )?;
        if let Some(i) = i
            && is_success(s)
        {
            self.live[i].now = Snap::new();
        }
        Ok(())
    }

    fn op_get_real(&mut self, op: &Op) -> R {
        let Op::GetReal {
            target,
            vrs,
            arr_vr,
            arr_out,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        let mut out = vec![f64::from_bits(0x7ff8_dead_beef_0001); vrs.len()];
        let mut buf_vr = vec![0u64; vrs.len() + 1];
        let mut buf_out = vec![0u64; vrs.len() + 1];
        let vr_ptr: *const u32 = match arr_vr {
            Arr::Good => vrs.as_ptr(),
            Arr::Null => null(),
            Arr::Misaligned => misaligned(&mut buf_vr),
        };
        let out_ptr: *mut f64 = match arr_out {
            Arr::Good => out.as_mut_ptr(),
            Arr::Null => null_mut(),
            Arr::Misaligned => misaligned(&mut buf_out),
        };
        let good = vrs.is_empty() || (*arr_vr == Arr::Good && *arr_out == Arr::Good);
        let known = self.gettable(vrs, "Real");
        let (s, i) = self.check(
            *target,
            "fmi2GetReal",
            |inst| get_expect(inst.now.st, good && known),
            |c| abi::get_real::<M>(c, vr_ptr, vrs.len(), out_ptr),
        )?;
        if let Some(i) = i
            && is_success(s)
            && *arr_out == Arr::Good
        {
            for (&vr, &x) in vrs.iter().zip(&out) {
                prop_assert!(
                    x.is_finite(),
                    "fmi2GetReal said {} but '{}' = {x}",
                    status_name(s),
                    self.vars[vr as usize].name
                );
                let v = &self.vars[vr as usize];
                if let Some(want) = Self::known_value(&self.live[i], v, vr) {
                    prop_assert_eq!(x.to_bits(), want.to_bits(), "'{}' reads back", v.name);
                }
            }
        }
        Ok(())
    }

    fn op_get_integer(&mut self, op: &Op) -> R {
        let Op::GetInteger {
            target,
            vrs,
            arr_out,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        let mut out = vec![i32::MIN + 7; vrs.len()];
        let mut buf = vec![0u64; vrs.len() + 1];
        let out_ptr: *mut i32 = match arr_out {
            Arr::Good => out.as_mut_ptr(),
            Arr::Null => null_mut(),
            Arr::Misaligned => misaligned(&mut buf),
        };
        let good = vrs.is_empty() || *arr_out == Arr::Good;
        let known = self.gettable(vrs, "Integer");
        let (s, i) = self.check(
            *target,
            "fmi2GetInteger",
            |inst| get_expect(inst.now.st, good && known),
            |c| abi::get_integer::<M>(c, vrs.as_ptr(), vrs.len(), out_ptr),
        )?;
        if let Some(i) = i
            && is_success(s)
            && *arr_out == Arr::Good
        {
            for (&vr, &x) in vrs.iter().zip(&out) {
                let v = &self.vars[vr as usize];
                if let Some(want) = Self::known_value(&self.live[i], v, vr) {
                    prop_assert_eq!(f64::from(x), want, "'{}' reads back", v.name);
                }
            }
        }
        Ok(())
    }

    fn op_get_boolean(&mut self, op: &Op) -> R {
        let Op::GetBoolean {
            target,
            vrs,
            arr_out,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        let mut out = vec![77; vrs.len()];
        let mut buf = vec![0u64; vrs.len() + 1];
        let out_ptr: *mut i32 = match arr_out {
            Arr::Good => out.as_mut_ptr(),
            Arr::Null => null_mut(),
            Arr::Misaligned => misaligned(&mut buf),
        };
        let good = vrs.is_empty() || *arr_out == Arr::Good;
        let known = self.gettable(vrs, "Boolean");
        let (s, i) = self.check(
            *target,
            "fmi2GetBoolean",
            |inst| get_expect(inst.now.st, good && known),
            |c| abi::get_boolean::<M>(c, vrs.as_ptr(), vrs.len(), out_ptr),
        )?;
        if let Some(i) = i
            && is_success(s)
            && *arr_out == Arr::Good
        {
            for (&vr, &x) in vrs.iter().zip(&out) {
                prop_assert!(x == 0 || x == 1, "fmi2GetBoolean gave {x}");
                let v = &self.vars[vr as usize];
                if let Some(want) = Self::known_value(&self.live[i], v, vr) {
                    prop_assert_eq!(x != 0, want != 0.0, "'{}' reads back", v.name);
                }
            }
        }
        Ok(())
    }

    fn op_get_string(&mut self, op: &Op) -> R {
        let Op::GetString { target, vrs } = op else {
            unreachable!("dispatched by `op`");
        };
        let mut out = vec![null::<std::ffi::c_char>(); vrs.len()];
        // These FMUs have no String variable: only nvr = 0 is a good call.
        self.check(
            *target,
            "fmi2GetString",
            |inst| get_expect(inst.now.st, vrs.is_empty()),
            |c| abi::get_string::<M>(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
        )?;
        Ok(())
    }

    fn op_set_real(&mut self, op: &Op) -> R {
        let Op::SetReal {
            target,
            values,
            arr_vr,
            arr_val,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        let vrs: Vec<u32> = values.iter().map(|(vr, _)| *vr).collect();
        let xs: Vec<f64> = values
            .iter()
            .map(|&(vr, a)| {
                let start = self.var(vr).and_then(|v| v.start).unwrap_or(0.0);
                match a {
                    RealArg::Start => start,
                    RealArg::Scaled(k) => start * k + 0.1 * k,
                    RealArg::Raw(x) => x,
                }
            })
            .collect();
        let mut buf_vr = vec![0u64; vrs.len() + 1];
        let mut buf_val = vec![0u64; vrs.len() + 1];
        let vr_ptr: *const u32 = match arr_vr {
            Arr::Good => vrs.as_ptr(),
            Arr::Null => null(),
            Arr::Misaligned => misaligned(&mut buf_vr),
        };
        let val_ptr: *const f64 = match arr_val {
            Arr::Good => xs.as_ptr(),
            Arr::Null => null(),
            Arr::Misaligned => misaligned(&mut buf_val),
        };
        let good = vrs.is_empty() || (*arr_vr == Arr::Good && *arr_val == Arr::Good);
        self.set_op(*target, "fmi2SetReal", "Real", &vrs, &xs, good, |c| {
            abi::set_real::<M>(c, vr_ptr, vrs.len(), val_ptr)
        })?;
        Ok(())
    }

    fn op_set_integer(&mut self, op: &Op) -> R {
        let Op::SetInteger {
            target,
            values,
            arr_val,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        let vrs: Vec<u32> = values.iter().map(|(vr, _)| *vr).collect();
        let xs: Vec<i32> = values
            .iter()
            .map(|&(vr, a)| match a {
                IntArg::Start => self.var(vr).and_then(|v| v.start).unwrap_or(0.0) as i32,
                IntArg::Raw(i) => i,
            })
            .collect();
        let mut buf = vec![0u64; vrs.len() + 1];
        let val_ptr: *const i32 = match arr_val {
            Arr::Good => xs.as_ptr(),
            Arr::Null => null(),
            Arr::Misaligned => misaligned(&mut buf),
        };
        let fx: Vec<f64> = xs.iter().map(|&i| f64::from(i)).collect();
        let good = vrs.is_empty() || *arr_val == Arr::Good;
        self.set_op(*target, "fmi2SetInteger", "Integer", &vrs, &fx, good, |c| {
            abi::set_integer::<M>(c, vrs.as_ptr(), vrs.len(), val_ptr)
        })?;
        Ok(())
    }

    fn op_set_boolean(&mut self, op: &Op) -> R {
        let Op::SetBoolean { target, values } = op else {
            unreachable!("dispatched by `op`");
        };
        let vrs: Vec<u32> = values.iter().map(|(vr, _)| *vr).collect();
        let xs: Vec<i32> = values.iter().map(|(_, b)| *b).collect();
        let fx: Vec<f64> = xs.iter().map(|&b| if b != 0 { 1.0 } else { 0.0 }).collect();
        self.set_op(*target, "fmi2SetBoolean", "Boolean", &vrs, &fx, true, |c| {
            abi::set_boolean::<M>(c, vrs.as_ptr(), vrs.len(), xs.as_ptr())
        })?;
        Ok(())
    }

    fn op_set_string(&mut self, op: &Op) -> R {
        let Op::SetString { target, vrs } = op else {
            unreachable!("dispatched by `op`");
        };
        let vals = vec![c"text".as_ptr(); vrs.len()];
        self.check(
            *target,
            "fmi2SetString",
            |inst| legal(allowed(Group::Set, inst.now.st) && vrs.is_empty()),
            |c| abi::set_string::<M>(c, vrs.as_ptr(), vrs.len(), vals.as_ptr()),
        )?;
        Ok(())
    }

    fn op_do_step(&mut self, op: &Op) -> R {
        let Op::DoStep {
            target,
            t,
            h,
            no_set_prior,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        let now = self
            .component(*target)
            .1
            .map_or(0.0, |i| self.live[i].now.time);
        let t = match *t {
            TimeArg::Current => now,
            TimeArg::Rounded(k) => {
                let mut x = now;
                for _ in 0..k.unsigned_abs() {
                    x = if k > 0 { x.next_up() } else { x.next_down() };
                }
                x
            }
            TimeArg::Wrong(d) => now + d,
            TimeArg::Raw(x) => x,
        };
        self.do_step(*target, t, *h, *no_set_prior)?;
        Ok(())
    }

    fn op_run(&mut self, op: &Op) -> R {
        let Op::Run { target, h, n } = op else {
            unreachable!("dispatched by `op`");
        };
        for _ in 0..*n {
            let Some(i) = self.component(*target).1 else {
                break;
            };
            if self.live[i].now.st != St::StepComplete {
                break;
            }
            let t = self.live[i].now.time;
            if !is_success(self.do_step(*target, t, *h, true)?) {
                break;
            }
        }
        Ok(())
    }

    fn op_unsupported(&mut self, op: &Op) -> R {
        let Op::Unsupported { target, which } = op else {
            unreachable!("dispatched by `op`");
        };
        let (call, capability) = [
            (
                Call::GetDirectionalDerivative,
                "providesDirectionalDerivative",
            ),
            (Call::SetRealInputDerivatives, "canInterpolateInputs"),
            (
                Call::GetRealOutputDerivatives,
                "maxOutputDerivativeOrder > 0",
            ),
            (Call::CancelStep, "canRunAsynchronuously"),
        ][*which as usize % 4];
        self.check(
            *target,
            call.c_name(),
            |_| Expect::Refused,
            |c| abi::unsupported::<M>(c, call, capability),
        )?;
        Ok(())
    }

    fn op_set_state(&mut self, op: &Op) -> R {
        let Op::SetState { target, state } = op else {
            unreachable!("dispatched by `op`");
        };
        let (p, owned) = self.state_ptr(*target, *state);
        let (s, i) = self.check(
            *target,
            "fmi2SetFMUstate",
            |_| legal(owned.is_some()),
            |c| abi::set_fmu_state::<M>(c, p),
        )?;
        if let (Some(i), Some(k)) = (i, owned)
            && is_success(s)
        {
            self.live[i].now = self.live[i].states[k].1.clone();
            TOTALS.with(|t| t.borrow_mut().states_restored += 1);
        }
        Ok(())
    }

    fn op_free_state(&mut self, op: &Op) -> R {
        let Op::FreeState {
            target,
            state,
            null_out,
        } = op
        else {
            unreachable!("dispatched by `op`");
        };
        let (mut p, owned) = self.state_ptr(*target, *state);
        let before = p;
        let out: *mut fmi2FMUstate = if *null_out { null_mut() } else { &mut p };
        let expect = legal(!null_out && (before.is_null() || owned.is_some()));
        let (s, i) = self.check(
            *target,
            "fmi2FreeFMUstate",
            |_| expect,
            |c| abi::free_fmu_state::<M>(c, out),
        )?;
        if let (Some(i), Some(k)) = (i, owned)
            && is_success(s)
        {
            prop_assert!(p.is_null(), "fmi2FreeFMUstate leaves *FMUstate NULL");
            self.live[i].states.remove(k);
            self.freed_states.push(before);
        }
        Ok(())
    }

    fn op_round_trip(&mut self, op: &Op) -> R {
        let Op::RoundTrip(target) = op else {
            unreachable!("dispatched by `op`");
        };
        let Some(i) = self.component(*target).1 else {
            return self.get_state(*target, StateRef::Null, false);
        };
        let n = self.live[i].states.len();
        self.get_state(*target, StateRef::Null, false)?;
        if self.live[i].states.len() == n + 1 {
            self.serialize(*target, StateRef::Own(n), SizeArg::Exact)?;
            let blob = self.blobs.len().wrapping_sub(1);
            self.deserialize(*target, &BytesArg::Blob(blob), StateRef::Null, false)?;
            let last = self.live[i].states.len() - 1;
            self.op(&Op::SetState {
                target: *target,
                state: StateRef::Own(last),
            })?;
        }
        Ok(())
    }

    fn enter(&mut self, target: Target) -> R {
        let (s, i) = self.check(
            target,
            "fmi2EnterInitializationMode",
            |inst| legal(allowed(Group::Instantiated, inst.now.st)),
            |c| abi::enter_initialization_mode::<M>(c),
        )?;
        if let Some(i) = i
            && is_success(s)
        {
            self.live[i].now.st = St::Init;
        }
        Ok(())
    }

    fn exit(&mut self, target: Target) -> R {
        // Legal in initialization mode, but the parameters may be refused (fmi2Error, staying in
        // initialization mode).
        let (s, i) = self.check(
            target,
            "fmi2ExitInitializationMode",
            |inst| {
                if allowed(Group::Init, inst.now.st) {
                    Expect::Either
                } else {
                    Expect::Refused
                }
            },
            |c| abi::exit_initialization_mode::<M>(c),
        )?;
        if let Some(i) = i
            && is_success(s)
        {
            self.live[i].now.st = St::StepComplete;
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn set_op(
        &mut self,
        target: Target,
        what: &str,
        ty: &str,
        vrs: &[u32],
        xs: &[f64],
        arrays_ok: bool,
        f: impl FnOnce(fmi2Component) -> fmi2Status,
    ) -> R {
        let (_, i) = self.component(target);
        let st = i.map_or(St::Instantiated, |i| self.live[i].now.st);
        let values_ok = vrs
            .iter()
            .zip(xs)
            .all(|(&vr, &x)| self.settable(st, vr, ty, x));
        let ok = allowed(Group::Set, st) && arrays_ok && values_ok;
        let (s, i) = self.check(target, what, |_| legal(ok), f)?;
        if let Some(i) = i
            && is_success(s)
        {
            for (&vr, &x) in vrs.iter().zip(xs) {
                self.live[i].now.set.insert(vr, x);
            }
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        target: Target,
        t: f64,
        h: f64,
        no_set_prior: bool,
    ) -> Result<fmi2Status, TestCaseError> {
        let (_, i) = self.component(target);
        let expect = i.map_or(Expect::Refused, |i| {
            let now = &self.live[i].now;
            if !allowed(Group::DoStep, now.st)
                || !t.is_finite()
                || h.is_nan()
                || h <= 0.0
                || !h.is_finite()
            {
                return Expect::Refused;
            }
            let at = match same_point(t, now.time) {
                Some(true) => true,
                Some(false) => return Expect::Refused,
                None => return Expect::Either,
            };
            let within_stop = match now.stop {
                None => Some(true),
                Some(stop) if t + h <= stop => Some(true),
                // Beyond stopTime by more than rounding: refused; by rounding: not judged.
                Some(stop) => match same_point(t + h, stop) {
                    Some(false) => Some(false),
                    _ => None,
                },
            };
            match (at, within_stop) {
                (true, Some(true)) => Expect::Accepted,
                (true, Some(false)) => Expect::Refused,
                _ => Expect::Either,
            }
        });
        let (s, i) = self.check(
            target,
            "fmi2DoStep",
            |_| expect,
            |c| abi::do_step::<M>(c, t, h, no_set_prior as i32),
        )?;
        if let Some(i) = i {
            let now = &mut self.live[i].now;
            if is_success(s) {
                now.time = t + h;
                now.last_ok = t + h;
                TOTALS.with(|x| {
                    let mut x = x.borrow_mut();
                    x.steps_ok += 1;
                    x.simulated_time += h;
                });
            } else if s == fmi2Status_fmi2Discard {
                prop_assert!(
                    expect != Expect::Refused,
                    "an illegal doStep answered fmi2Discard"
                );
                now.st = St::StepFailed;
                TOTALS.with(|x| x.borrow_mut().steps_discarded += 1);
            }
        }
        Ok(s)
    }

    fn status(&mut self, target: Target, which: StatusFn, kind: u32, null_out: bool) -> R {
        let mut real = f64::NAN;
        let mut int = -77;
        let mut boolean = 77;
        let mut status = 77;
        let mut string: fmi2String = null();
        let kind_ok = match which {
            StatusFn::Real => kind == fmi2StatusKind_fmi2LastSuccessfulTime,
            StatusFn::Boolean => kind == fmi2StatusKind_fmi2Terminated,
            // Nothing is pending in a synchronous slave: never a value to give.
            _ => false,
        };
        let (s, i) = self.check(
            target,
            "fmi2GetXxxStatus",
            |inst| {
                if !allowed(Group::Status, inst.now.st) || null_out || !kind_ok {
                    Expect::Refused
                } else {
                    Expect::Accepted
                }
            },
            |c| match which {
                StatusFn::Status => {
                    abi::get_status::<M>(c, kind, if null_out { null_mut() } else { &mut status })
                }
                StatusFn::Real => abi::get_real_status::<M>(
                    c,
                    kind,
                    if null_out { null_mut() } else { &mut real },
                ),
                StatusFn::Integer => abi::get_integer_status::<M>(
                    c,
                    kind,
                    if null_out { null_mut() } else { &mut int },
                ),
                StatusFn::Boolean => abi::get_boolean_status::<M>(
                    c,
                    kind,
                    if null_out { null_mut() } else { &mut boolean },
                ),
                StatusFn::String => abi::get_string_status::<M>(
                    c,
                    kind,
                    if null_out { null_mut() } else { &mut string },
                ),
            },
        )?;
        if let Some(i) = i
            && is_success(s)
        {
            match which {
                StatusFn::Real => prop_assert_eq!(
                    real.to_bits(),
                    self.live[i].now.last_ok.to_bits(),
                    "fmi2LastSuccessfulTime"
                ),
                StatusFn::Boolean => prop_assert_eq!(boolean, 0, "fmi2Terminated"),
                _ => {}
            }
        }
        Ok(())
    }

    /// The fmi2FMUstate for `r` as seen from `target`, and its index among the target's own
    /// states if it is one of them.
    fn state_ptr(&mut self, target: Target, r: StateRef) -> (fmi2FMUstate, Option<usize>) {
        let (_, i) = self.component(target);
        let p = match r {
            StateRef::Null => null_mut(),
            StateRef::Own(k) => match i.map(|i| &self.live[i].states) {
                Some(states) if !states.is_empty() => states[k % states.len()].0,
                _ => null_mut(),
            },
            StateRef::OtherInstance(k) => {
                let others: Vec<fmi2FMUstate> = self
                    .live
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| Some(*j) != i)
                    .flat_map(|(_, inst)| inst.states.iter().map(|(p, _)| *p))
                    .collect();
                if others.is_empty() {
                    null_mut()
                } else {
                    others[k % others.len()]
                }
            }
            StateRef::Freed(k) => {
                if self.freed_states.is_empty() {
                    null_mut()
                } else {
                    self.freed_states[k % self.freed_states.len()]
                }
            }
            StateRef::ForeignModel => self.foreign_state,
            StateRef::Junk => self.junk[64..].as_mut_ptr().cast(),
        };
        // A freed address may have been handed out again for a state of this very instance.
        let owned = i.and_then(|i| {
            self.live[i]
                .states
                .iter()
                .position(|(q, _)| !p.is_null() && *q == p)
        });
        (p, owned)
    }

    fn get_state(&mut self, target: Target, into: StateRef, null_out: bool) -> R {
        let (mut p, owned) = self.state_ptr(target, into);
        let before = p;
        let out: *mut fmi2FMUstate = if null_out { null_mut() } else { &mut p };
        let expect = legal(!null_out && (before.is_null() || owned.is_some()));
        let (s, i) = self.check(
            target,
            "fmi2GetFMUstate",
            |_| expect,
            |c| abi::get_fmu_state::<M>(c, out),
        )?;
        if let Some(i) = i {
            if is_success(s) {
                let snap = self.live[i].now.clone();
                match owned {
                    Some(k) => {
                        prop_assert_eq!(
                            p,
                            before,
                            "an FMU state updated in place keeps its pointer"
                        );
                        self.live[i].states[k].1 = snap;
                    }
                    None => {
                        prop_assert!(!p.is_null());
                        self.freed_states.retain(|q| *q != p);
                        self.live[i].states.push((p, snap));
                    }
                }
            } else {
                prop_assert_eq!(
                    p,
                    before,
                    "a refused fmi2GetFMUstate leaves *FMUstate alone"
                );
            }
        }
        Ok(())
    }

    fn serialize(&mut self, target: Target, state: StateRef, size: SizeArg) -> R {
        let (p, owned) = self.state_ptr(target, state);
        let mut n = usize::MAX;
        let (s, i) = self.check(
            target,
            "fmi2SerializedFMUstateSize",
            |_| legal(owned.is_some()),
            |c| abi::serialized_fmu_state_size::<M>(c, p, &mut n),
        )?;
        let full = if is_success(s) { n } else { 64 };
        let len = match size {
            SizeArg::Exact | SizeArg::NullBuffer => full,
            SizeArg::Short(k) => full.saturating_sub(k),
            SizeArg::Long(k) => full + k,
        };
        let mut buf = vec![0x55 as fmi2Byte; len];
        let ptr = if matches!(size, SizeArg::NullBuffer) {
            null_mut()
        } else {
            buf.as_mut_ptr()
        };
        let good = owned.is_some() && !ptr.is_null() && len >= full;
        let (s2, _) = self.check(
            target,
            "fmi2SerializeFMUstate",
            |_| legal(good),
            |c| abi::serialize_fmu_state::<M>(c, p, ptr, len),
        )?;
        if let (Some(i), Some(k)) = (i, owned)
            && is_success(s2)
        {
            let bytes: Vec<u8> = buf[..full].iter().map(|&b| b as u8).collect();
            prop_assert!(
                buf[full..].iter().all(|&b| b == 0x55),
                "fmi2SerializeFMUstate wrote past the state's size"
            );
            self.blobs.push((bytes, self.live[i].states[k].1.clone()));
        }
        Ok(())
    }

    fn deserialize(&mut self, target: Target, arg: &BytesArg, into: StateRef, null_out: bool) -> R {
        let blob = |k: usize| -> Option<&(Vec<u8>, Snap)> {
            (!self.blobs.is_empty()).then(|| &self.blobs[k % self.blobs.len()])
        };
        let (bytes, snap): (Vec<u8>, Option<Snap>) = match arg {
            BytesArg::Blob(k) => match blob(*k) {
                Some((b, s)) => (b.clone(), Some(s.clone())),
                None => (vec![1, 2, 3], None),
            },
            BytesArg::Corrupt(k, at, x) => match blob(*k) {
                Some((b, _)) => {
                    let mut b = b.clone();
                    let at = at % b.len();
                    b[at] ^= x;
                    (b, None)
                }
                None => (vec![*x], None),
            },
            BytesArg::Truncated(k, m) => match blob(*k) {
                Some((b, _)) => {
                    let cut = 1 + m % b.len();
                    (b[..b.len() - cut].to_vec(), None)
                }
                None => (Vec::new(), None),
            },
            BytesArg::Extended(k, x) => match blob(*k) {
                Some((b, _)) => {
                    let mut b = b.clone();
                    b.push(*x);
                    (b, None)
                }
                None => (vec![*x; 2], None),
            },
            BytesArg::Junk(b) => (b.clone(), None),
            BytesArg::Empty => (Vec::new(), None),
        };
        let data: Vec<fmi2Byte> = bytes.iter().map(|&b| b as fmi2Byte).collect();
        let ptr = if data.is_empty() {
            null()
        } else {
            data.as_ptr()
        };
        let (mut p, owned) = self.state_ptr(target, into);
        let before = p;
        let out: *mut fmi2FMUstate = if null_out { null_mut() } else { &mut p };
        let expect = legal(snap.is_some() && !null_out && (before.is_null() || owned.is_some()));
        let (s, i) = self.check(
            target,
            "fmi2DeSerializeFMUstate",
            |_| expect,
            |c| abi::deserialize_fmu_state::<M>(c, ptr, data.len(), out),
        )?;
        if let Some(i) = i
            && is_success(s)
        {
            let snap = snap.expect("only good bytes are accepted (checked above)");
            TOTALS.with(|t| t.borrow_mut().deserialized += 1);
            match owned {
                Some(k) => {
                    prop_assert_eq!(p, before);
                    self.live[i].states[k].1 = snap;
                }
                None => {
                    prop_assert!(!p.is_null());
                    self.freed_states.retain(|q| *q != p);
                    self.live[i].states.push((p, snap));
                }
            }
        }
        Ok(())
    }
}

/// Gets in an allowed state with good arguments succeed, except in initialization mode, where
/// the model validates its parameters first and may refuse them, and when a value cannot be
/// evaluated (inputs or parameters that make it infinite or NaN), which is refused, never
/// handed out.
fn get_expect(st: St, args_ok: bool) -> Expect {
    if !allowed(Group::Get, st) || !args_ok {
        Expect::Refused
    } else if st == St::Init {
        Expect::Either
    } else {
        Expect::AcceptedUnless("evaluates to")
    }
}

impl<M: Model, F: Model> Drop for Harness<M, F> {
    fn drop(&mut self) {
        // FMU states the case did not free are left to fmi2FreeInstance, as a master may.
        for inst in self.live.drain(..) {
            abi::free_instance::<M>(inst.c);
        }
        let mut s = self.foreign_state;
        abi::free_fmu_state::<F>(self.foreign, &mut s);
        abi::free_instance::<F>(self.foreign);
        let _ = take_lines();
    }
}

fn run_case<M: Model, F: Model>(ops: &[Op], seed: u64, hb: &Arc<Heartbeat>) -> R {
    // Outside the heap accounting below: what the watchdog prints on a hang.
    *hb.case.lock().unwrap() = format!("{:?}", (ops, seed));
    let _ = take_lines();
    let before = net_bytes();
    {
        let mut h = Harness::<M, F>::new(seed, hb.clone());
        h.run(ops)?;
    }
    TOTALS.with(|t| t.borrow_mut().cases += 1);
    let _ = take_lines();
    let leaked = net_bytes() - before;
    prop_assert_eq!(
        leaked,
        0,
        "{} bytes still allocated after every instance was freed",
        leaked
    );
    Ok(())
}

fn fuzz<M: Model, F: Model>(label: &'static str) {
    install_logger();
    // The descriptions are built once per process: not part of any case's heap.
    let _ = (M::info(), F::info());
    let hb = heartbeat(label);
    let config = Config {
        cases: if std::env::var_os("PROPTEST_CASES").is_some() {
            Config::default().cases
        } else {
            DEFAULT_CASES
        },
        source_file: Some(file!()),
        // A failing case is saved as tests/fuzz_abi.proptest-regressions and replayed first.
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..Config::default()
    };
    let cases = config.cases;
    let mut runner = TestRunner::new(config);
    let vars = &M::info().description.variables;
    let n = vars.len() as u32;
    let inputs = (0..n)
        .filter(|&vr| vars[vr as usize].causality == Causality::Input)
        .collect();
    let t0 = Instant::now();
    let result = runner.run(&case(n, inputs), |(ops, seed)| {
        run_case::<M, F>(&ops, seed, &hb)
    });
    let elapsed = t0.elapsed();
    TOTALS.with(|t| {
        let t = t.borrow();
        println!(
            "fuzz {label}: {cases} cases asked, {} run, {} calls in {:.1} s: {} OK, {} Warning, \
             {} Discard, {} Error; {} doSteps OK over {:.3e} s simulated, {} discarded; {} states \
             restored, {} deserialized; slowest call {:?}",
            t.cases,
            t.calls,
            elapsed.as_secs_f64(),
            t.ok,
            t.warning,
            t.discard,
            t.error,
            t.steps_ok,
            t.simulated_time,
            t.steps_discarded,
            t.states_restored,
            t.deserialized,
            t.slowest_call
        );
    });
    if let Err(e) = result {
        panic!("{label}: {e}");
    }
}

#[test]
fn plant_answers_hostile_call_sequences_by_the_standard() {
    fuzz::<LuGreMover, AdaptiveController>("LuGreMover");
}

#[test]
fn controller_answers_hostile_call_sequences_by_the_standard() {
    fuzz::<AdaptiveController, LuGreMover>("AdaptiveController");
}

#[test]
fn the_reference_model_refuses_what_the_standard_forbids() {
    // The oracle itself: a few rows of the standard's table, so a wrong table cannot pass.
    assert!(!allowed(Group::DoStep, St::Instantiated));
    assert!(!allowed(Group::DoStep, St::StepFailed));
    assert!(!allowed(Group::Get, St::Instantiated));
    assert!(!allowed(Group::Set, St::Terminated));
    assert!(!allowed(Group::Set, St::StepFailed));
    assert!(allowed(Group::Get, St::StepFailed));
    assert!(allowed(Group::Terminate, St::StepFailed));
    assert_eq!(same_point(1.0, 1.0 + 1e-3), Some(false));
    assert_eq!(same_point(1.0, 1.0f64.next_up()), Some(true));
    assert_eq!(same_point(f64::NAN, 0.0), Some(false));
}

// ---------------------------------------------------------------------------------------------
// What the fuzzer found, as plain tests (each failed before its fix).

/// A started instance of `M` (debug logging off) and its name.
fn started<M: Model>(tag: &str, reals: &[(u32, f64)]) -> (fmi2Component, String) {
    static N: AtomicU64 = AtomicU64::new(0);
    let name = format!("{tag}-{}", N.fetch_add(1, Relaxed));
    let n = CString::new(name.as_str()).unwrap();
    let g = CString::new(M::info().guid.as_str()).unwrap();
    let cb = callbacks();
    let c = abi::instantiate::<M>(n.as_ptr(), fmi2Type_fmi2CoSimulation, g.as_ptr(), &cb, 0);
    assert!(!c.is_null());
    assert_eq!(
        abi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0),
        fmi2Status_fmi2OK
    );
    for &(vr, x) in reals {
        assert_eq!(abi::set_real::<M>(c, &vr, 1, &x), fmi2Status_fmi2OK);
    }
    assert_eq!(abi::enter_initialization_mode::<M>(c), fmi2Status_fmi2OK);
    assert!(is_success(abi::exit_initialization_mode::<M>(c)));
    (c, name)
}

fn logged(lines: &[(String, String)], name: &str, needle: &str) -> bool {
    lines.iter().any(|(n, l)| n == name && l.contains(needle))
}

fn install_logger() {
    static LOGGER: OnceLock<()> = OnceLock::new();
    LOGGER.get_or_init(|| {
        log::set_boxed_logger(Box::new(ThreadCapture)).expect("one logger");
        log::set_max_level(log::LevelFilter::Trace);
    });
}

#[test]
fn fmu_states_the_master_did_not_free_go_with_the_instance() {
    // Was: every FMU state not freed by fmi2FreeFMUstate leaked at fmi2FreeInstance, although
    // FMI 2.0 says fmi2FreeInstance frees all the memory the FMU's functions allocated.
    install_logger();
    let _ = LuGreMover::info();
    let _ = take_lines();
    let before = net_bytes();
    let (c, _) = started::<LuGreMover>("states-leak", &[]);
    for _ in 0..3 {
        let mut s = null_mut();
        assert_eq!(
            abi::get_fmu_state::<LuGreMover>(c, &mut s),
            fmi2Status_fmi2OK
        );
    }
    abi::free_instance::<LuGreMover>(c);
    let _ = take_lines();
    assert_eq!(net_bytes() - before, 0, "bytes left allocated");
}

#[test]
fn state_pointers_not_made_by_the_instance_are_refused_without_being_read() {
    // Was: any pointer with the right tag was taken for a state, so a state of another instance
    // was accepted, and a freed one (a second fmi2FreeFMUstate) was read after being freed.
    install_logger();
    let (a, name_a) = started::<LuGreMover>("owner", &[]);
    let (b, name_b) = started::<LuGreMover>("other", &[]);
    let mut s = null_mut();
    assert_eq!(
        abi::get_fmu_state::<LuGreMover>(a, &mut s),
        fmi2Status_fmi2OK
    );
    let _ = take_lines();
    assert_eq!(abi::set_fmu_state::<LuGreMover>(b, s), fmi2Status_fmi2Error);
    assert!(logged(
        &take_lines(),
        &name_b,
        "not a state of this model made by this instance"
    ));
    let stale = s;
    assert_eq!(
        abi::free_fmu_state::<LuGreMover>(a, &mut s),
        fmi2Status_fmi2OK
    );
    assert!(s.is_null());
    let mut again = stale;
    assert_eq!(
        abi::free_fmu_state::<LuGreMover>(a, &mut again),
        fmi2Status_fmi2Error
    );
    assert_eq!(
        abi::set_fmu_state::<LuGreMover>(a, stale),
        fmi2Status_fmi2Error
    );
    assert!(logged(&take_lines(), &name_a, "one already freed"));
    // States still move between instances as bytes.
    let mut s = null_mut();
    assert_eq!(
        abi::get_fmu_state::<LuGreMover>(a, &mut s),
        fmi2Status_fmi2OK
    );
    let mut n = 0;
    assert_eq!(
        abi::serialized_fmu_state_size::<LuGreMover>(a, s, &mut n),
        fmi2Status_fmi2OK
    );
    let mut buf = vec![0 as fmi2Byte; n];
    assert_eq!(
        abi::serialize_fmu_state::<LuGreMover>(a, s, buf.as_mut_ptr(), n),
        fmi2Status_fmi2OK
    );
    let mut t = null_mut();
    assert_eq!(
        abi::deserialize_fmu_state::<LuGreMover>(b, buf.as_ptr(), n, &mut t),
        fmi2Status_fmi2OK
    );
    assert_eq!(abi::set_fmu_state::<LuGreMover>(b, t), fmi2Status_fmi2OK);
    abi::free_instance::<LuGreMover>(a);
    abi::free_instance::<LuGreMover>(b);
}

/// Gets a state of `c`, serializes it and deserializes the bytes into a fresh instance.
fn round_trip<M: Model>(c: fmi2Component) -> (fmi2Status, Vec<(String, String)>) {
    let mut s = null_mut();
    assert_eq!(abi::get_fmu_state::<M>(c, &mut s), fmi2Status_fmi2OK);
    let mut n = 0;
    assert_eq!(
        abi::serialized_fmu_state_size::<M>(c, s, &mut n),
        fmi2Status_fmi2OK
    );
    let mut buf = vec![0 as fmi2Byte; n];
    assert_eq!(
        abi::serialize_fmu_state::<M>(c, s, buf.as_mut_ptr(), n),
        fmi2Status_fmi2OK
    );
    let (fresh, _) = started::<M>("fresh", &[]);
    let mut t = null_mut();
    let _ = take_lines();
    let status = abi::deserialize_fmu_state::<M>(fresh, buf.as_ptr(), n, &mut t);
    let lines = take_lines();
    abi::free_instance::<M>(fresh);
    (status, lines)
}

#[test]
fn a_state_saved_after_an_input_changed_restores_from_its_bytes() {
    // Was: deserializing re-validated the model with the saved inputs, so a state saved after
    // m_load was set to -1.96 kg (total mass < 0: legal to set, refused by the next doStep) could
    // be saved but never restored ("the saved parameters are refused").
    install_logger();
    let (c, _) = started::<LuGreMover>("mload", &[]);
    let m_load = fmu_plant::variables::PlantVar::MLoad.vr();
    assert_eq!(
        abi::set_real::<LuGreMover>(c, &m_load, 1, &-1.96),
        fmi2Status_fmi2OK
    );
    let (status, lines) = round_trip::<LuGreMover>(c);
    assert_eq!(status, fmi2Status_fmi2OK, "{lines:?}");
    abi::free_instance::<LuGreMover>(c);
}

#[test]
fn a_state_with_stop_time_infinity_restores_from_its_bytes() {
    // Was: fmi2SetupExperiment took stopTime = +inf, but its states were refused as "a time in
    // the state is not finite".
    install_logger();
    let cb = callbacks();
    let g = CString::new(AdaptiveController::info().guid.as_str()).unwrap();
    let c = abi::instantiate::<AdaptiveController>(
        c"stop-inf".as_ptr(),
        fmi2Type_fmi2CoSimulation,
        g.as_ptr(),
        &cb,
        0,
    );
    assert_eq!(
        abi::setup_experiment::<AdaptiveController>(c, 0, 0.0, 0.0, 1, f64::INFINITY),
        fmi2Status_fmi2OK
    );
    let (status, lines) = round_trip::<AdaptiveController>(c);
    assert_eq!(status, fmi2Status_fmi2OK, "{lines:?}");
    abi::free_instance::<AdaptiveController>(c);
}

// Was: fmi2GetReal answered fmi2OK with u = -inf for an input x = 1.8e308 (the controller),
// a = NaN for an initial velocity v0 = 1.8e308, and a = NaN for m_load = -M0 (the plant's total
// mass 0). The next three tests pin each down.

#[test]
fn an_input_that_would_make_u_infinite_is_clamped() {
    // Since the controller clamps x into x_max and saturates u at u_max, its u stays finite
    // (tests/controller_inputs.rs); the plant's cases below remain refusals.
    install_logger();
    use fmu_controller::variables::ControllerVar as Cv;
    let (c, _) = started::<AdaptiveController>("inf-u", &[]);
    assert_eq!(
        abi::set_real::<AdaptiveController>(c, &Cv::X.vr(), 1, &f64::MAX),
        fmi2Status_fmi2OK
    );
    let mut u = 0.0;
    assert_eq!(
        abi::get_real::<AdaptiveController>(c, &Cv::U.vr(), 1, &mut u),
        fmi2Status_fmi2OK
    );
    assert_eq!(u, -1e4, "x clamped to x_max, u saturated at -u_max");
    abi::free_instance::<AdaptiveController>(c);
}

#[test]
fn a_total_mass_of_zero_refuses_a_and_discards_the_step() {
    install_logger();
    use fmu_plant::variables::PlantVar as Pv;
    let (p, name) = started::<LuGreMover>("zero-mass", &[]);
    assert_eq!(
        abi::set_real::<LuGreMover>(p, &Pv::MLoad.vr(), 1, &-1.0),
        fmi2Status_fmi2OK
    );
    let mut a = 0.0;
    let _ = take_lines();
    assert_eq!(
        abi::get_real::<LuGreMover>(p, &Pv::A.vr(), 1, &mut a),
        fmi2Status_fmi2Error
    );
    assert!(logged(&take_lines(), &name, "'a' evaluates to"));
    // In an array the values before the non-finite one are written, it and those after are
    // not; a refused value reference writes nothing.
    let sentinel = 12345.0;
    let vrs = [Pv::X.vr(), Pv::A.vr(), Pv::Vel.vr()];
    let mut out = [sentinel; 3];
    assert_eq!(
        abi::get_real::<LuGreMover>(p, vrs.as_ptr(), 3, out.as_mut_ptr()),
        fmi2Status_fmi2Error
    );
    assert_eq!(out, [0.0, sentinel, sentinel]);
    let vrs = [Pv::X.vr(), 9999];
    let mut out = [sentinel; 2];
    assert_eq!(
        abi::get_real::<LuGreMover>(p, vrs.as_ptr(), 2, out.as_mut_ptr()),
        fmi2Status_fmi2Error
    );
    assert_eq!(out, [sentinel; 2]);
    let _ = take_lines();
    // x and v do not depend on the mass: still readable. The step itself is discarded.
    let mut x = f64::NAN;
    assert_eq!(
        abi::get_real::<LuGreMover>(p, &Pv::X.vr(), 1, &mut x),
        fmi2Status_fmi2OK
    );
    assert_eq!(x, 0.0);
    assert_eq!(
        abi::do_step::<LuGreMover>(p, 0.0, 1e-3, 1),
        fmi2Status_fmi2Discard
    );
    abi::free_instance::<LuGreMover>(p);
}

#[test]
fn parameters_that_make_an_output_non_finite_are_refused_at_initialization() {
    install_logger();
    use fmu_plant::variables::PlantVar as Pv;
    let cb = callbacks();
    let g = CString::new(LuGreMover::info().guid.as_str()).unwrap();
    let p = abi::instantiate::<LuGreMover>(
        c"huge-v0".as_ptr(),
        fmi2Type_fmi2CoSimulation,
        g.as_ptr(),
        &cb,
        0,
    );
    assert_eq!(
        abi::set_real::<LuGreMover>(p, &Pv::V0.vr(), 1, &f64::MAX),
        fmi2Status_fmi2OK
    );
    assert_eq!(
        abi::enter_initialization_mode::<LuGreMover>(p),
        fmi2Status_fmi2OK
    );
    let _ = take_lines();
    assert_eq!(
        abi::exit_initialization_mode::<LuGreMover>(p),
        fmi2Status_fmi2Error
    );
    assert!(logged(&take_lines(), "huge-v0", "evaluates to"));
    // Still in initialization mode: a sane v0 lets it through.
    assert_eq!(
        abi::set_real::<LuGreMover>(p, &Pv::V0.vr(), 1, &0.5),
        fmi2Status_fmi2OK
    );
    assert_eq!(
        abi::exit_initialization_mode::<LuGreMover>(p),
        fmi2Status_fmi2OK
    );
    abi::free_instance::<LuGreMover>(p);
}

#[test]
fn initialization_with_gains_at_the_ends_of_the_f64_range_returns() {
    // Was: sigma1 = 2.2e-308 (or E as small) hung fmi2ExitInitializationMode of the controller
    // in its SPR check (a frequency sweep usize::MAX points long); see fmu-controller's spr.rs.
    install_logger();
    use fmu_controller::variables::ControllerVar as Cv;
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for (vr, x) in [
            (Cv::Sigma1.vr(), f64::MIN_POSITIVE),
            (Cv::EGain.vr(), 5e-324),
        ] {
            let (c, _) = started::<AdaptiveController>("tiny-gain", &[(vr, x)]);
            abi::free_instance::<AdaptiveController>(c);
        }
        tx.send(()).unwrap();
    });
    rx.recv_timeout(Duration::from_secs(60))
        .expect("fmi2ExitInitializationMode did not return within 60 s");
}
