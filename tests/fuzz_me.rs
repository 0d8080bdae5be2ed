//! Both FMUs' model-exchange interfaces under random call sequences, against a reference model
//! written here from the standard (FMI 2.0 section 3.2.3) and the FMUs' own models: every
//! call's status, the mode it leaves, the states it keeps, the derivatives and the directional
//! derivative it answers, the next event time, FMU states restored. Calls go through the
//! functions the cdylibs export (`fmi2_slave::abi`), bad arguments included (NaN, wrong
//! lengths, NULL arrays, co-simulation calls).
//!
//! The mode bookkeeping ([`Reference`], [`check`]) is one for both FMUs; what differs, the
//! states, inputs, derivatives and time events, is each FMU's [`Spec`]: the plant's against
//! test-support's independent LuGre model ([`PlantSpec`]), the controller's against the
//! plain-Rust `Controller` it wraps ([`ControllerSpec`], every case). The controller's states are
//! drawn around their nominals, past their projection bounds and as large as +-1e300, its inputs
//! up to +-1e300: with finite values its derivatives and outputs must be finite and every call
//! that the standard allows fmi2OK (a state outside its bounds acts as the bound).

mod common;

use common::raw::*;
use common::unique_name;
use fmi2_slave::abi;
use fmi2_slave::sys::*;
use fmi2_slave::{Model, ModelExchange};
use fmu_controller::AdaptiveController;
use fmu_controller::controller::{
    Controller, ControllerInputs, NX, STATE_NAMES, initial_continuous_states,
};
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_controller::step_watch::{self, StepWatch};
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;
use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::strategy::Union;
use std::fmt::Debug;
use std::ptr::{null, null_mut};
use std::sync::OnceLock;
use test_support::lugre::{Mover, paper_mass};

/// The modes of a model-exchange instance (section 3.2.3).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Mode {
    Instantiated,
    Init,
    Event,
    Continuous,
    Terminated,
}

/// What one FMU's model says, apart from the modes: its states and inputs, what an event
/// iteration does, the derivatives, the time events. Everything else of the reference is
/// [`Reference`]'s, the same for every FMU.
trait Spec: Clone + Debug + Sized {
    type Fmu: ModelExchange;
    /// Calls of this FMU only (its own inputs and outputs).
    type Extra: Clone + Debug + 'static;
    const NX: usize;
    /// The status of a successful fmi2GetDerivatives at `t` that answered `dx`: fmi2OK unless
    /// the model's watch of the importer's integration warns.
    fn derivatives_status(&mut self, _t: f64, _dx: &[f64]) -> fmi2Status {
        OK
    }
    /// Relative tolerance of the FMU's derivatives against the reference's, and the magnitude
    /// below which it is absolute.
    const RTOL: f64;
    const FLOOR: f64;
    /// The times fmi2SetTime is called with (besides NaN and infinity).
    const TIMES: &'static [f64];

    /// The model after fmi2Reset: the FMU's start values.
    fn after_reset(&self) -> Self;
    /// fmi2SetupExperiment succeeded in Instantiated: set the test case's parameters.
    fn setup(&mut self, inst: &Raw<Self::Fmu>) -> Result<(), TestCaseError>;
    /// Initialization mode: the states are the initial ones of the parameters in force.
    fn enter_init(&mut self);
    /// The discrete part of an event iteration at `t` (fmi2ExitInitializationMode,
    /// fmi2NewDiscreteStates).
    fn event_iteration(&mut self, t: f64);
    /// The next time event after the event iteration at `t`.
    fn next_event(&self, t: f64) -> Option<f64>;
    fn states(&self) -> &[f64];
    fn set_states(&mut self, x: &[f64]);
    /// The derivatives at `t` in the stretch that began at `stretch` (None: not begun, in
    /// initialization mode); None if the FMU must refuse them.
    fn derivatives(&self, t: f64, stretch: Option<f64>) -> Option<Vec<f64>>;
    /// Column `state` of the Jacobian of the derivatives; None if the FMU does not offer a
    /// directional derivative (then it answers fmi2Error in every mode).
    fn jacobian_column(&self, t: f64, stretch: Option<f64>, state: usize) -> Option<Vec<f64>>;
    fn nominals() -> Vec<f64>;
    /// Value references of the states and of their derivatives, in state-vector order.
    fn state_vrs() -> Vec<u32>;
    fn derivative_vrs() -> Vec<u32>;
    /// Value references of the Real inputs the fuzz sets.
    fn inputs() -> Vec<u32>;
    fn set_input(&mut self, k: usize, x: f64);
    /// A state vector the FMU accepts in continuous-time mode.
    fn good_states() -> BoxedStrategy<Vec<f64>>;
    /// (input index, value), non-finite values included.
    fn input_values() -> BoxedStrategy<(usize, f64)>;
    /// The FMU's own calls, with their weights.
    fn extra_ops() -> Vec<(u32, BoxedStrategy<Self::Extra>)>;
    /// One of the FMU's own calls against the reference: (answered, expected).
    fn extra(
        inst: &Raw<Self::Fmu>,
        r: &mut Reference<Self>,
        op: &Self::Extra,
    ) -> Result<(fmi2Status, fmi2Status), TestCaseError>;
}

/// What the standard and the model say the instance holds.
#[derive(Clone, Debug)]
struct Reference<S: Spec> {
    mode: Mode,
    time: f64,
    /// Where the stretch in force began: the time of the last event iteration.
    stretch: Option<f64>,
    model: S,
}

impl<S: Spec> Reference<S> {
    fn new(model: S) -> Self {
        Reference {
            mode: Mode::Instantiated,
            time: 0.0,
            stretch: None,
            model,
        }
    }

    fn in_any(&self, modes: &[Mode]) -> bool {
        modes.contains(&self.mode)
    }
}

/// |a - b| <= rtol (floor + max(|a|, |b|)): relative, absolute below `floor`.
fn close(a: f64, b: f64, rtol: f64, floor: f64) -> bool {
    (a - b).abs() <= rtol * (floor + a.abs().max(b.abs()))
}

// ---------------------------------------------------------------------------------------------
// The plant

/// The plant: states x, v, z, input u, load steps (mass changes) at 10 s and 20 s.
#[derive(Clone, Debug, PartialEq)]
struct PlantSpec {
    x: [f64; 3],
    u: f64,
}

impl PlantSpec {
    fn new() -> Self {
        PlantSpec {
            x: [0.0; 3],
            u: 0.0,
        }
    }

    fn mover(&self, t: f64, stretch: Option<f64>) -> Mover {
        Mover {
            u: self.u,
            mass: paper_mass(stretch.unwrap_or(t)),
        }
    }
}

impl Spec for PlantSpec {
    type Fmu = LuGreMover;
    type Extra = std::convert::Infallible;
    const NX: usize = 3;
    const RTOL: f64 = 1e-9;
    const FLOOR: f64 = 1.0;
    // Before, at and after the load steps.
    const TIMES: &'static [f64] = &[0.0, 2.5, 9.5, 10.0, 12.0, 20.0, 26.0];

    fn after_reset(&self) -> Self {
        PlantSpec::new()
    }

    fn setup(&mut self, _: &Raw<LuGreMover>) -> Result<(), TestCaseError> {
        Ok(())
    }

    fn enter_init(&mut self) {
        // x0, v0, z0 at their start values.
        self.x = [0.0; 3];
    }

    fn event_iteration(&mut self, _: f64) {}

    fn next_event(&self, t: f64) -> Option<f64> {
        [10.0, 20.0].into_iter().find(|&e| e > t)
    }

    fn states(&self) -> &[f64] {
        &self.x
    }

    fn set_states(&mut self, x: &[f64]) {
        self.x.copy_from_slice(x);
    }

    /// By the independent model, with the mass of the stretch in force.
    fn derivatives(&self, t: f64, stretch: Option<f64>) -> Option<Vec<f64>> {
        use ode::OdeSystem;
        let dx = self.mover(t, stretch).rhs(t, &Vector3::from(self.x));
        Some(dx.as_slice().to_vec())
    }

    fn jacobian_column(&self, t: f64, stretch: Option<f64>, state: usize) -> Option<Vec<f64>> {
        use ode::OdeSystem;
        let j = self.mover(t, stretch).jacobian(t, &Vector3::from(self.x));
        Some(vec![j[(0, state)], j[(1, state)], j[(2, state)]])
    }

    fn nominals() -> Vec<f64> {
        vec![1.0, 0.3, 1e-5]
    }

    fn state_vrs() -> Vec<u32> {
        vec![P::X.vr(), P::Vel.vr(), P::Z.vr()]
    }

    fn derivative_vrs() -> Vec<u32> {
        vec![P::DerX.vr(), P::DerV.vr(), P::DerZ.vr()]
    }

    fn inputs() -> Vec<u32> {
        vec![P::U.vr()]
    }

    fn set_input(&mut self, _: usize, u: f64) {
        self.u = u;
    }

    fn good_states() -> BoxedStrategy<Vec<f64>> {
        (-1.0..1.0f64, -0.5..0.5f64, -2e-5..2e-5f64)
            .prop_map(|(x, v, z)| vec![x, v, z])
            .boxed()
    }

    fn input_values() -> BoxedStrategy<(usize, f64)> {
        prop_oneof![-3.0..3.0f64, Just(f64::NAN)]
            .prop_map(|u| (0, u))
            .boxed()
    }

    fn extra_ops() -> Vec<(u32, BoxedStrategy<Self::Extra>)> {
        Vec::new()
    }

    fn extra(
        _: &Raw<LuGreMover>,
        _: &mut Reference<Self>,
        op: &Self::Extra,
    ) -> Result<(fmi2Status, fmi2Status), TestCaseError> {
        match *op {}
    }
}

// ---------------------------------------------------------------------------------------------
// The controller

/// Case VI's end of calibration (cal_T) and the mass it calibrates with (M0), the defaults.
const CAL_T: f64 = 5.0;
const M0: f64 = 1.0;
/// The slot of M_hat in the controller's state vector.
const M_HAT: usize = 9;

/// The controller's state and derivative value references and the states' nominals, found by
/// name in the description (`states.*`, `der(states.*)`).
fn controller_layout() -> &'static ([u32; NX], [u32; NX], [f64; NX]) {
    static LAYOUT: OnceLock<([u32; NX], [u32; NX], [f64; NX])> = OnceLock::new();
    LAYOUT.get_or_init(|| {
        let md = &AdaptiveController::info().description;
        let find = |name: String| md.find(&name).unwrap_or_else(|| panic!("no {name}"));
        let states = STATE_NAMES.map(|n| find(format!("states.{n}")).0);
        let derivatives = STATE_NAMES.map(|n| find(format!("der(states.{n})")).0);
        let nominals = STATE_NAMES.map(|n| find(format!("states.{n}")).1.nominal.unwrap_or(1.0));
        // The state vector is the <Derivatives> order.
        let declared: Vec<(u32, u32)> = md.derivatives().map(|(d, _, s)| (d, s)).collect();
        let named: Vec<(u32, u32)> = derivatives.into_iter().zip(states).collect();
        assert_eq!(declared, named, "<Derivatives> order");
        (states, derivatives, nominals)
    })
}

/// The controller in any case: its 11 states, inputs x, v, a and mass_known.
#[derive(Clone, Debug)]
struct ControllerSpec {
    /// The case this test case sets at every fmi2SetupExperiment in Instantiated.
    wanted: ControlCase,
    /// The case in the FMU's value table (its start value after fmi2Reset).
    case: ControlCase,
    x: [f64; NX],
    inputs: ControllerInputs,
    mass_known: bool,
    /// mass_known as the last event iteration took it: case VI's estimator mode, and whether
    /// the calibration's end is a time event.
    stretch_known: bool,
    /// The FMU's watch of the importer's integration, fed the same derivatives.
    watch: StepWatch,
}

#[derive(Clone, Debug)]
enum ControllerOp {
    SetMassKnown(bool),
    GetU,
}

impl ControllerSpec {
    fn new(wanted: ControlCase) -> Self {
        let case = ControllerParams::default().case;
        let params = ControllerParams {
            case,
            ..ControllerParams::default()
        };
        ControllerSpec {
            wanted,
            case,
            x: initial_continuous_states(&params),
            inputs: ControllerInputs::default(),
            mass_known: false,
            stretch_known: false,
            watch: StepWatch::default(),
        }
    }

    fn params(&self) -> ControllerParams {
        ControllerParams {
            case: self.case,
            ..ControllerParams::default()
        }
    }

    /// The plain-Rust controller with the reference's states and estimator mode.
    fn plain(&self) -> Controller {
        let mut c = Controller::new(self.params()).expect("default parameters");
        c.read_continuous_states(&self.x).expect("finite states");
        if let Some(vi) = c.case_vi_mut() {
            vi.set_mass_known(self.stretch_known);
        }
        c
    }

    fn is_vi(&self) -> bool {
        self.case == ControlCase::MassFrictionEstimator
    }
}

impl Spec for ControllerSpec {
    type Fmu = AdaptiveController;
    type Extra = ControllerOp;
    const NX: usize = NX;
    // The FMU evaluates the same function on the same numbers.
    const RTOL: f64 = 1e-12;
    const FLOOR: f64 = 0.0;
    // Before, at and after case VI's end of calibration.
    const TIMES: &'static [f64] = &[0.0, 2.5, 4.999, 5.0, 5.001, 7.5, 12.0];

    fn after_reset(&self) -> Self {
        ControllerSpec::new(self.wanted)
    }

    fn setup(&mut self, inst: &Raw<AdaptiveController>) -> Result<(), TestCaseError> {
        let (vr, case) = (C::Case.vr(), self.wanted.index() as i32);
        // SAFETY: a live instance; one value reference and one value.
        let s = unsafe { abi::set_integer::<AdaptiveController>(inst.c, &vr, 1, &case) };
        prop_assert_eq!(s, OK, "set case {}", case);
        self.case = self.wanted;
        Ok(())
    }

    fn enter_init(&mut self) {
        self.x = initial_continuous_states(&self.params());
        self.stretch_known = false;
    }

    /// Case VI: the stretch takes mass_known as it is; while it calibrates, M_hat = M0.
    fn event_iteration(&mut self, t: f64) {
        if self.is_vi() {
            self.stretch_known = self.mass_known;
            if self.mass_known || t < CAL_T {
                self.x[M_HAT] = M0;
            }
        }
    }

    fn next_event(&self, t: f64) -> Option<f64> {
        (self.is_vi() && !self.stretch_known && t < CAL_T).then_some(CAL_T)
    }

    fn states(&self) -> &[f64] {
        &self.x
    }

    fn set_states(&mut self, x: &[f64]) {
        self.x.copy_from_slice(x);
    }

    /// Every finite state and input has finite derivatives (the draws stay where no rate
    /// overflows a double).
    fn derivatives(&self, t: f64, stretch: Option<f64>) -> Option<Vec<f64>> {
        let mut dx = [f64::NAN; NX];
        let answer = self
            .plain()
            .continuous_rates(t, &self.inputs, stretch.unwrap_or(t), &mut dx);
        assert!(
            answer.is_ok() && dx.iter().all(|d| d.is_finite()),
            "{:?} at t = {t}: {answer:?}, {dx:?} for states {:?} and inputs {:?}",
            self.case,
            self.x,
            self.inputs
        );
        Some(dx.to_vec())
    }

    fn derivatives_status(&mut self, t: f64, dx: &[f64]) -> fmi2Status {
        let (filters, n) = step_watch::filters(&self.params());
        let dx: &[f64; NX] = dx.try_into().expect("NX derivatives");
        match self.watch.observe(t, dx, &filters[..n]) {
            Some(_) => WARNING,
            None => OK,
        }
    }

    fn jacobian_column(&self, _: f64, _: Option<f64>, _: usize) -> Option<Vec<f64>> {
        // providesDirectionalDerivative = false.
        None
    }

    fn nominals() -> Vec<f64> {
        controller_layout().2.to_vec()
    }

    fn state_vrs() -> Vec<u32> {
        controller_layout().0.to_vec()
    }

    fn derivative_vrs() -> Vec<u32> {
        controller_layout().1.to_vec()
    }

    fn inputs() -> Vec<u32> {
        vec![C::X.vr(), C::Vel.vr(), C::A.vr()]
    }

    fn set_input(&mut self, k: usize, value: f64) {
        match k {
            0 => self.inputs.x = value,
            1 => self.inputs.v = value,
            _ => self.inputs.a = value,
        }
    }

    /// Around the nominals (M_hat, kF_hat sometimes outside their projection bounds), and
    /// each state at times anywhere: past its bounds or as large as +-1e300.
    fn good_states() -> BoxedStrategy<Vec<f64>> {
        let near = (
            (-1e-2..1e-2f64, -2e-5..2e-5f64, 0.2..2.0f64, -1e-4..1e-4f64),
            (-0.5..0.5f64, -0.2..2.0f64, -2.0..2.0f64, -2.0..2.0f64),
            (-2.0..2.0f64, 0.3..12.0f64, 0.1..6.0f64),
        )
            .prop_map(|((w, z, th1, uf), (q, th2, yf, af), (ff, m, kf))| {
                vec![w, z, th1, uf, q, th2, yf, af, ff, m, kf]
            });
        let anywhere = prop_oneof![
            2 => -20.0..20.0f64,
            1 => (any::<bool>(), -300..=300i32)
                .prop_map(|(neg, k)| if neg { -1.0 } else { 1.0 } * 10f64.powi(k)),
            1 => Just(0.0),
        ];
        (near, prop::collection::vec((any::<u8>(), anywhere), NX))
            .prop_map(|(mut x, wild)| {
                for (slot, (pick, value)) in x.iter_mut().zip(wild) {
                    if pick < 40 {
                        *slot = value;
                    }
                }
                x
            })
            .boxed()
    }

    /// Measurements in range, far out of it (clamped by the protection) up to +-1e300, and NaN.
    fn input_values() -> BoxedStrategy<(usize, f64)> {
        let value = prop_oneof![
            8 => -1.0..1.0f64,
            2 => -1e3..1e3f64,
            1 => (any::<bool>(), 3..=300i32)
                .prop_map(|(neg, k)| if neg { -1.0 } else { 1.0 } * 10f64.powi(k)),
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
        ];
        (0usize..3, value).boxed()
    }

    fn extra_ops() -> Vec<(u32, BoxedStrategy<ControllerOp>)> {
        vec![
            (
                1,
                any::<bool>().prop_map(ControllerOp::SetMassKnown).boxed(),
            ),
            (2, Just(ControllerOp::GetU).boxed()),
        ]
    }

    fn extra(
        inst: &Raw<AdaptiveController>,
        r: &mut Reference<Self>,
        op: &ControllerOp,
    ) -> Result<(fmi2Status, fmi2Status), TestCaseError> {
        use Mode::*;
        let expect = |ok: bool| if ok { OK } else { ERROR };
        Ok(match *op {
            ControllerOp::SetMassKnown(known) => {
                let ok = r.in_any(&[Instantiated, Init, Event, Continuous]);
                let (vr, b) = (C::MassKnown.vr(), fmi2Boolean::from(known));
                // SAFETY: a live instance; one value reference and one value.
                let s = unsafe { abi::set_boolean::<AdaptiveController>(inst.c, &vr, 1, &b) };
                if ok {
                    r.model.mass_known = known;
                }
                (s, expect(ok))
            }
            ControllerOp::GetU => {
                let in_mode = r.in_any(&[Init, Event, Continuous, Terminated]);
                let want = in_mode.then(|| {
                    let plain = r.model.plain();
                    let u = plain.projected().outputs(r.time, &r.model.inputs).u;
                    assert!(u.is_finite(), "u = {u} for {:?}", r.model);
                    u
                });
                let ok = want.is_some();
                let mut u = [f64::NAN];
                let s = inst.get(&[C::U.vr()], &mut u);
                if let (true, Some(want)) = (ok, want) {
                    prop_assert!(
                        close(u[0], want, Self::RTOL, Self::FLOOR),
                        "u {} vs {}",
                        u[0],
                        want
                    );
                }
                (s, expect(ok))
            }
        })
    }
}

// ---------------------------------------------------------------------------------------------
// The calls, for either FMU

#[derive(Clone, Debug)]
enum States {
    Good(Vec<f64>),
    /// Every state 0 but the one at this index, which is this value.
    NotFinite(usize, f64),
    WrongLength(usize),
    Null,
}

#[derive(Clone, Debug)]
enum Op<E> {
    Setup,
    EnterInit,
    ExitInit,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    SetTime(f64),
    SetStates(States),
    GetStates,
    GetDerivatives {
        nx: usize,
    },
    CompletedIntegratorStep,
    SetInput {
        k: usize,
        value: f64,
    },
    DirectionalDerivative {
        state: usize,
    },
    GetNominals,
    DoStep,
    Terminate,
    Reset,
    SaveState,
    RestoreState,
    /// A call of this FMU only.
    Own(E),
}

fn times<S: Spec>() -> BoxedStrategy<f64> {
    prop_oneof![
        8 => prop::sample::select(S::TIMES),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
    ]
    .boxed()
}

fn op<S: Spec>() -> impl Strategy<Value = Op<S::Extra>> {
    let nx = S::NX;
    let not_finite = (
        0..nx,
        prop::sample::select(vec![f64::NAN, f64::NEG_INFINITY]),
    );
    let mut arms: Vec<(u32, BoxedStrategy<Op<S::Extra>>)> = vec![
        (1, Just(Op::Setup).boxed()),
        (1, Just(Op::EnterInit).boxed()),
        (3, Just(Op::ExitInit).boxed()),
        (3, Just(Op::EnterEventMode).boxed()),
        (3, Just(Op::NewDiscreteStates).boxed()),
        (3, Just(Op::EnterContinuousTimeMode).boxed()),
        (4, times::<S>().prop_map(Op::SetTime).boxed()),
        (
            4,
            S::good_states()
                .prop_map(|s| Op::SetStates(States::Good(s)))
                .boxed(),
        ),
        (
            1,
            not_finite
                .prop_map(|(k, v)| Op::SetStates(States::NotFinite(k, v)))
                .boxed(),
        ),
        (
            1,
            prop::sample::select(vec![nx - 1, nx + 1])
                .prop_map(|n| Op::SetStates(States::WrongLength(n)))
                .boxed(),
        ),
        (1, Just(Op::SetStates(States::Null)).boxed()),
        (2, Just(Op::GetStates).boxed()),
        (
            4,
            prop::sample::select(vec![nx, nx, nx, nx - 1, nx + 1])
                .prop_map(|nx| Op::GetDerivatives { nx })
                .boxed(),
        ),
        (2, Just(Op::CompletedIntegratorStep).boxed()),
        (
            2,
            S::input_values()
                .prop_map(|(k, value)| Op::SetInput { k, value })
                .boxed(),
        ),
        (
            2,
            (0..nx)
                .prop_map(|state| Op::DirectionalDerivative { state })
                .boxed(),
        ),
        (1, Just(Op::GetNominals).boxed()),
        (1, Just(Op::DoStep).boxed()),
        (1, Just(Op::Terminate).boxed()),
        (1, Just(Op::Reset).boxed()),
        (1, Just(Op::SaveState).boxed()),
        (1, Just(Op::RestoreState).boxed()),
    ];
    for (w, extra) in S::extra_ops() {
        arms.push((w, extra.prop_map(Op::Own).boxed()));
    }
    Union::new_weighted(arms)
}

/// An FMU state and the reference when it was saved.
type Saved<S> = Option<(fmi2FMUstate, Reference<S>)>;

/// One call against the reference; Err names the first disagreement.
fn check<S: Spec>(
    inst: &Raw<S::Fmu>,
    r: &mut Reference<S>,
    saved: &mut Saved<S>,
    op: &Op<S::Extra>,
) -> Result<(), TestCaseError> {
    use Mode::*;
    let c = inst.c;
    let nx = S::NX;
    let expect = |ok: bool| if ok { OK } else { ERROR };
    // SAFETY (every abi call below): `c` is a live instance and every array has the length
    // passed with it, or is NULL where that is what is tested.
    let status = match op {
        Op::Setup => {
            let ok = r.mode == Instantiated;
            let s = unsafe { abi::setup_experiment::<S::Fmu>(c, 0, 0.0, 0.0, 0, 0.0) };
            if ok {
                r.time = 0.0;
                r.model.setup(inst)?;
            }
            (s, expect(ok))
        }
        Op::EnterInit => {
            let ok = r.mode == Instantiated;
            let s = unsafe { abi::enter_initialization_mode::<S::Fmu>(c) };
            if ok {
                r.mode = Init;
                r.model.enter_init();
            }
            (s, expect(ok))
        }
        Op::ExitInit => {
            let ok = r.mode == Init;
            let s = unsafe { abi::exit_initialization_mode_me::<S::Fmu>(c) };
            if ok {
                r.mode = Event;
                // Initialization ends with the model built anew from its parameters.
                r.model.enter_init();
                r.model.event_iteration(r.time);
                r.stretch = Some(r.time);
            }
            (s, expect(ok))
        }
        Op::EnterEventMode => {
            let ok = r.in_any(&[Event, Continuous]);
            let s = unsafe { abi::enter_event_mode::<S::Fmu>(c) };
            if ok {
                r.mode = Event;
            }
            (s, expect(ok))
        }
        Op::NewDiscreteStates => {
            let ok = r.mode == Event;
            let mut info = fmi2EventInfo {
                newDiscreteStatesNeeded: 7,
                terminateSimulation: 7,
                nominalsOfContinuousStatesChanged: 7,
                valuesOfContinuousStatesChanged: 7,
                nextEventTimeDefined: 7,
                nextEventTime: -1.0,
            };
            let s = unsafe { abi::new_discrete_states::<S::Fmu>(c, &mut info) };
            if ok {
                r.stretch = Some(r.time);
                r.model.event_iteration(r.time);
                let next = (info.nextEventTimeDefined != 0).then_some(info.nextEventTime);
                prop_assert_eq!(
                    next,
                    r.model.next_event(r.time),
                    "nextEventTime at t = {}",
                    r.time
                );
                prop_assert_eq!(info.newDiscreteStatesNeeded, 0);
                prop_assert_eq!(info.terminateSimulation, 0);
            }
            (s, expect(ok))
        }
        Op::EnterContinuousTimeMode => {
            let ok = r.mode == Event;
            let s = unsafe { abi::enter_continuous_time_mode::<S::Fmu>(c) };
            if ok {
                r.mode = Continuous;
            }
            (s, expect(ok))
        }
        Op::SetTime(t) => {
            let ok = r.in_any(&[Event, Continuous]) && t.is_finite();
            let s = unsafe { abi::set_time::<S::Fmu>(c, *t) };
            if ok {
                r.time = *t;
            }
            (s, expect(ok))
        }
        Op::SetStates(states) => {
            let in_mode = r.mode == Continuous;
            let s = match states {
                States::Good(x) => unsafe {
                    abi::set_continuous_states::<S::Fmu>(c, x.as_ptr(), x.len())
                },
                States::NotFinite(k, v) => {
                    let mut x = vec![0.0; nx];
                    x[*k] = *v;
                    unsafe { abi::set_continuous_states::<S::Fmu>(c, x.as_ptr(), nx) }
                }
                States::WrongLength(n) => {
                    let x = vec![0.0; *n];
                    unsafe { abi::set_continuous_states::<S::Fmu>(c, x.as_ptr(), *n) }
                }
                States::Null => unsafe { abi::set_continuous_states::<S::Fmu>(c, null(), nx) },
            };
            let ok = in_mode && matches!(states, States::Good(_));
            if let (true, States::Good(x)) = (ok, states) {
                r.model.set_states(x);
            }
            (s, expect(ok))
        }
        Op::GetStates => {
            let ok = r.in_any(&[Init, Event, Continuous, Terminated]);
            let mut x = vec![f64::NAN; nx];
            let s = unsafe { abi::get_continuous_states::<S::Fmu>(c, x.as_mut_ptr(), nx) };
            if ok {
                prop_assert_eq!(&x[..], r.model.states());
            }
            (s, expect(ok))
        }
        Op::GetDerivatives { nx: n } => {
            let in_mode = r.in_any(&[Init, Event, Continuous, Terminated]) && *n == nx;
            let want = if in_mode {
                r.model.derivatives(r.time, r.stretch)
            } else {
                None
            };
            let mut dx = vec![f64::NAN; nx + 1];
            let s = unsafe { abi::get_derivatives::<S::Fmu>(c, dx.as_mut_ptr(), *n) };
            if let Some(want) = &want {
                for i in 0..nx {
                    prop_assert!(
                        close(dx[i], want[i], S::RTOL, S::FLOOR),
                        "der[{}] {} vs {} at t = {} (stretch {:?})",
                        i,
                        dx[i],
                        want[i],
                        r.time,
                        r.stretch
                    );
                }
            }
            let expected = match &want {
                Some(dx) => r.model.derivatives_status(r.time, dx),
                None => ERROR,
            };
            (s, expected)
        }
        Op::CompletedIntegratorStep => {
            let ok = r.mode == Continuous;
            let (mut enter, mut term) = (7, 7);
            let s =
                unsafe { abi::completed_integrator_step::<S::Fmu>(c, 1, &mut enter, &mut term) };
            if ok {
                prop_assert_eq!((enter, term), (0, 0));
            }
            (s, expect(ok))
        }
        Op::SetInput { k, value } => {
            let ok = r.in_any(&[Instantiated, Init, Event, Continuous]) && value.is_finite();
            let s = inst.set(&[S::inputs()[*k]], &[*value]);
            if ok {
                r.model.set_input(*k, *value);
            }
            (s, expect(ok))
        }
        Op::DirectionalDerivative { state } => {
            let in_mode = r.in_any(&[Init, Event, Continuous, Terminated]);
            let want = r.model.jacobian_column(r.time, r.stretch, *state);
            let unknowns = S::derivative_vrs();
            let known = S::state_vrs()[*state];
            let mut out = vec![f64::NAN; nx];
            let s = unsafe {
                abi::get_directional_derivative::<S::Fmu>(
                    c,
                    (unknowns.as_ptr(), nx),
                    (&known, 1),
                    &1.0,
                    out.as_mut_ptr(),
                )
            };
            if let (true, Some(want)) = (in_mode, &want) {
                for i in 0..nx {
                    prop_assert!(
                        close(out[i], want[i], S::RTOL, S::FLOOR),
                        "J[{}][{}] {} vs {}",
                        i,
                        state,
                        out[i],
                        want[i]
                    );
                }
            }
            (s, expect(in_mode && want.is_some()))
        }
        Op::GetNominals => {
            let ok = r.in_any(&[Instantiated, Event, Continuous, Terminated]);
            let mut n = vec![0.0; nx];
            let s =
                unsafe { abi::get_nominals_of_continuous_states::<S::Fmu>(c, n.as_mut_ptr(), nx) };
            if ok {
                prop_assert_eq!(n, S::nominals());
            }
            (s, expect(ok))
        }
        Op::DoStep => (inst.step(r.time, 1e-3), ERROR),
        Op::Terminate => {
            let ok = r.in_any(&[Event, Continuous]);
            let s = unsafe { abi::terminate::<S::Fmu>(c) };
            if ok {
                r.mode = Terminated;
            }
            (s, expect(ok))
        }
        Op::Reset => {
            let s = unsafe { abi::reset::<S::Fmu>(c) };
            *r = Reference::new(r.model.after_reset());
            (s, OK)
        }
        Op::SaveState => {
            let mut s: fmi2FMUstate = null_mut();
            let status = unsafe { abi::get_fmu_state::<S::Fmu>(c, &mut s) };
            if let Some((mut old, _)) = saved.take() {
                prop_assert_eq!(inst.free_state(&mut old), OK);
            }
            *saved = Some((s, r.clone()));
            (status, OK)
        }
        Op::RestoreState => match saved {
            Some((s, then)) => {
                let status = inst.set_state(*s);
                *r = then.clone();
                (status, OK)
            }
            None => return Ok(()),
        },
        Op::Own(extra) => S::extra(inst, r, extra)?,
    };
    let (got, want) = status;
    prop_assert_eq!(got, want, "{:?} in {:?} at t = {}", op, r.mode, r.time);
    Ok(())
}

/// One random call sequence on a fresh model-exchange instance; most start well, so that the
/// modes past initialization are reached.
fn run<S: Spec>(model: S, prefix: &str, ops: &[Op<S::Extra>]) -> Result<(), TestCaseError> {
    let inst = Raw::<S::Fmu>::of_type(&unique_name(prefix), fmi2Type_fmi2ModelExchange);
    // SAFETY: a live instance; no categories, so the NULL array is not read.
    prop_assert_eq!(
        unsafe { abi::set_debug_logging::<S::Fmu>(inst.c, 0, 0, null()) },
        OK
    );
    let mut r = Reference::new(model);
    let mut saved = None;
    let start = [
        Op::Setup,
        Op::EnterInit,
        Op::ExitInit,
        Op::NewDiscreteStates,
        Op::EnterContinuousTimeMode,
    ];
    for op in start.iter().chain(ops) {
        check(&inst, &mut r, &mut saved, op)?;
    }
    if let Some((mut s, _)) = saved {
        prop_assert_eq!(inst.free_state(&mut s), OK);
    }
    Ok(())
}

/// PROPTEST_CASES if set, else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(500),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn model_exchange_answers_random_call_sequences_by_the_standard(
        ops in prop::collection::vec(op::<PlantSpec>(), 1..60)
    ) {
        run(PlantSpec::new(), "fuzz-me", &ops)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(600),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// The controller in every case: the time event at cal_T, M_hat = M0 on entering a
    /// calibrating stretch, the derivatives of the plain-Rust controller (finite, fmi2OK, for
    /// every finite state and input), no directional derivative.
    #[test]
    fn controller_model_exchange_answers_random_call_sequences_by_the_standard(
        case in prop::sample::select(ControlCase::ALL.to_vec()),
        ops in prop::collection::vec(op::<ControllerSpec>(), 1..60)
    ) {
        prop_assert_eq!(ControllerParams::default().vi.cal_T, CAL_T);
        prop_assert_eq!(ControllerParams::default().M0, M0);
        prop_assert_eq!(STATE_NAMES[M_HAT], "M_hat");
        run(ControllerSpec::new(case), "fuzz-me-controller", &ops)?;
    }
}
