//! The plant's model-exchange interface under random call sequences, against a reference model
//! written here from the standard (FMI 2.0 section 3.2.3) and test-support's independent LuGre
//! model: every call's status, the mode it leaves, the states it keeps, the derivatives and the
//! directional derivative it answers, the next event time, FMU states restored. Calls go through
//! the functions the cdylib exports (`fmi2_slave::abi`), bad arguments included (NaN, wrong
//! lengths, NULL arrays, co-simulation calls).

mod common;

use common::raw::*;
use common::unique_name;
use fmi2_slave::abi;
use fmi2_slave::sys::*;
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;
use nalgebra::Vector3;
use proptest::prelude::*;
use std::ptr::{null, null_mut};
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

/// What the standard and the model say the instance holds.
#[derive(Clone, Debug, PartialEq)]
struct Reference {
    mode: Mode,
    time: f64,
    x: [f64; 3],
    u: f64,
    /// Where the stretch in force began: the time of the last event iteration.
    stretch: Option<f64>,
}

impl Reference {
    fn new() -> Self {
        Reference {
            mode: Mode::Instantiated,
            time: 0.0,
            x: [0.0; 3],
            u: 0.0,
            stretch: None,
        }
    }

    fn in_any(&self, modes: &[Mode]) -> bool {
        modes.contains(&self.mode)
    }

    /// The derivatives by the independent model, with the mass of the stretch in force.
    fn derivatives(&self) -> [f64; 3] {
        let mover = Mover {
            u: self.u,
            mass: paper_mass(self.stretch.unwrap_or(self.time)),
        };
        use ode::OdeSystem;
        mover.rhs(self.time, &Vector3::from(self.x)).into()
    }

    fn jacobian_column(&self, state: usize) -> [f64; 3] {
        let mover = Mover {
            u: self.u,
            mass: paper_mass(self.stretch.unwrap_or(self.time)),
        };
        use ode::OdeSystem;
        let j = mover.jacobian(self.time, &Vector3::from(self.x));
        [j[(0, state)], j[(1, state)], j[(2, state)]]
    }

    fn next_event(&self) -> Option<f64> {
        [10.0, 20.0].into_iter().find(|&e| e > self.time)
    }
}

#[derive(Clone, Debug)]
enum States {
    Good([f64; 3]),
    NotFinite,
    WrongLength,
    Null,
}

#[derive(Clone, Debug)]
enum Op {
    Setup,
    EnterInit,
    ExitInit,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    SetTime(f64),
    SetStates(States),
    GetStates,
    GetDerivatives { nx: usize },
    CompletedIntegratorStep,
    SetU(f64),
    DirectionalDerivative { state: usize },
    GetNominals,
    DoStep,
    Terminate,
    Reset,
    SaveState,
    RestoreState,
}

fn times() -> impl Strategy<Value = f64> {
    // Before, at and after the load steps, and values that are not times.
    prop_oneof![
        8 => prop::sample::select(vec![0.0, 2.5, 9.5, 10.0, 12.0, 20.0, 26.0]),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    let state = (-1.0..1.0f64, -0.5..0.5f64, -2e-5..2e-5f64).prop_map(|(x, v, z)| [x, v, z]);
    prop_oneof![
        1 => Just(Op::Setup),
        1 => Just(Op::EnterInit),
        3 => Just(Op::ExitInit),
        3 => Just(Op::EnterEventMode),
        3 => Just(Op::NewDiscreteStates),
        3 => Just(Op::EnterContinuousTimeMode),
        4 => times().prop_map(Op::SetTime),
        4 => state.prop_map(|s| Op::SetStates(States::Good(s))),
        1 => Just(Op::SetStates(States::NotFinite)),
        1 => Just(Op::SetStates(States::WrongLength)),
        1 => Just(Op::SetStates(States::Null)),
        2 => Just(Op::GetStates),
        4 => prop::sample::select(vec![3usize, 3, 3, 2, 4]).prop_map(|nx| Op::GetDerivatives { nx }),
        2 => Just(Op::CompletedIntegratorStep),
        2 => prop_oneof![-3.0..3.0f64, Just(f64::NAN)].prop_map(Op::SetU),
        2 => (0usize..3).prop_map(|state| Op::DirectionalDerivative { state }),
        1 => Just(Op::GetNominals),
        1 => Just(Op::DoStep),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        1 => Just(Op::SaveState),
        1 => Just(Op::RestoreState),
    ]
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + b.abs())
}

/// One call against the reference; Err names the first disagreement.
fn check(
    inst: &Raw<LuGreMover>,
    r: &mut Reference,
    saved: &mut Option<(fmi2FMUstate, Reference)>,
    op: &Op,
) -> Result<(), TestCaseError> {
    use Mode::*;
    let c = inst.c;
    let expect = |ok: bool| if ok { OK } else { ERROR };
    // SAFETY (every abi call below): `c` is a live instance and every array has the length
    // passed with it, or is NULL where that is what is tested.
    let status = match op {
        Op::Setup => {
            let ok = r.mode == Instantiated;
            let s = unsafe { abi::setup_experiment::<LuGreMover>(c, 0, 0.0, 0.0, 0, 0.0) };
            if ok {
                r.time = 0.0;
            }
            (s, expect(ok))
        }
        Op::EnterInit => {
            let ok = r.mode == Instantiated;
            let s = unsafe { abi::enter_initialization_mode::<LuGreMover>(c) };
            if ok {
                r.mode = Init;
            }
            (s, expect(ok))
        }
        Op::ExitInit => {
            let ok = r.mode == Init;
            let s = unsafe { abi::exit_initialization_mode_me::<LuGreMover>(c) };
            if ok {
                r.mode = Event;
                r.stretch = Some(r.time);
            }
            (s, expect(ok))
        }
        Op::EnterEventMode => {
            let ok = r.in_any(&[Event, Continuous]);
            let s = unsafe { abi::enter_event_mode::<LuGreMover>(c) };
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
            let s = unsafe { abi::new_discrete_states::<LuGreMover>(c, &mut info) };
            if ok {
                r.stretch = Some(r.time);
                let next = (info.nextEventTimeDefined != 0).then_some(info.nextEventTime);
                prop_assert_eq!(next, r.next_event(), "nextEventTime at t = {}", r.time);
                prop_assert_eq!(info.newDiscreteStatesNeeded, 0);
                prop_assert_eq!(info.terminateSimulation, 0);
            }
            (s, expect(ok))
        }
        Op::EnterContinuousTimeMode => {
            let ok = r.mode == Event;
            let s = unsafe { abi::enter_continuous_time_mode::<LuGreMover>(c) };
            if ok {
                r.mode = Continuous;
            }
            (s, expect(ok))
        }
        Op::SetTime(t) => {
            let ok = r.in_any(&[Event, Continuous]) && t.is_finite();
            let s = unsafe { abi::set_time::<LuGreMover>(c, *t) };
            if ok {
                r.time = *t;
            }
            (s, expect(ok))
        }
        Op::SetStates(states) => {
            let in_mode = r.mode == Continuous;
            let s = match states {
                States::Good(x) => unsafe {
                    abi::set_continuous_states::<LuGreMover>(c, x.as_ptr(), 3)
                },
                States::NotFinite => {
                    let x = [0.0, f64::NAN, 0.0];
                    unsafe { abi::set_continuous_states::<LuGreMover>(c, x.as_ptr(), 3) }
                }
                States::WrongLength => {
                    let x = [0.0; 2];
                    unsafe { abi::set_continuous_states::<LuGreMover>(c, x.as_ptr(), 2) }
                }
                States::Null => unsafe { abi::set_continuous_states::<LuGreMover>(c, null(), 3) },
            };
            let ok = in_mode && matches!(states, States::Good(_));
            if let (true, States::Good(x)) = (ok, states) {
                r.x = *x;
            }
            (s, expect(ok))
        }
        Op::GetStates => {
            let ok = r.in_any(&[Init, Event, Continuous, Terminated]);
            let mut x = [f64::NAN; 3];
            let s = unsafe { abi::get_continuous_states::<LuGreMover>(c, x.as_mut_ptr(), 3) };
            if ok {
                prop_assert_eq!(x, r.x);
            }
            (s, expect(ok))
        }
        Op::GetDerivatives { nx } => {
            let ok = r.in_any(&[Init, Event, Continuous, Terminated]) && *nx == 3;
            let mut dx = [f64::NAN; 4];
            let s = unsafe { abi::get_derivatives::<LuGreMover>(c, dx.as_mut_ptr(), *nx) };
            if ok {
                let want = r.derivatives();
                for i in 0..3 {
                    prop_assert!(close(dx[i], want[i]), "der[{}] {} vs {}", i, dx[i], want[i]);
                }
            }
            (s, expect(ok))
        }
        Op::CompletedIntegratorStep => {
            let ok = r.mode == Continuous;
            let (mut enter, mut term) = (7, 7);
            let s = unsafe {
                abi::completed_integrator_step::<LuGreMover>(c, 1, &mut enter, &mut term)
            };
            if ok {
                prop_assert_eq!((enter, term), (0, 0));
            }
            (s, expect(ok))
        }
        Op::SetU(u) => {
            let ok = r.in_any(&[Instantiated, Init, Event, Continuous]) && u.is_finite();
            let s = inst.set(&[P::U.vr()], &[*u]);
            if ok {
                r.u = *u;
            }
            (s, expect(ok))
        }
        Op::DirectionalDerivative { state } => {
            let ok = r.in_any(&[Init, Event, Continuous, Terminated]);
            let unknowns = [P::DerX.vr(), P::DerV.vr(), P::DerZ.vr()];
            let known = [P::X.vr(), P::Vel.vr(), P::Z.vr()][*state];
            let mut out = [f64::NAN; 3];
            let s = unsafe {
                abi::get_directional_derivative::<LuGreMover>(
                    c,
                    (unknowns.as_ptr(), 3),
                    (&known, 1),
                    &1.0,
                    out.as_mut_ptr(),
                )
            };
            if ok {
                let want = r.jacobian_column(*state);
                for i in 0..3 {
                    let tol = 1e-9 * (1.0 + want[i].abs());
                    prop_assert!(
                        (out[i] - want[i]).abs() <= tol,
                        "J[{}][{}] {} vs {}",
                        i,
                        state,
                        out[i],
                        want[i]
                    );
                }
            }
            (s, expect(ok))
        }
        Op::GetNominals => {
            let ok = r.in_any(&[Instantiated, Event, Continuous, Terminated]);
            let mut n = [0.0; 3];
            let s = unsafe {
                abi::get_nominals_of_continuous_states::<LuGreMover>(c, n.as_mut_ptr(), 3)
            };
            if ok {
                prop_assert_eq!(n, [1.0, 0.3, 1e-5]);
            }
            (s, expect(ok))
        }
        Op::DoStep => (inst.step(r.time, 1e-3), ERROR),
        Op::Terminate => {
            let ok = r.in_any(&[Event, Continuous]);
            let s = unsafe { abi::terminate::<LuGreMover>(c) };
            if ok {
                r.mode = Terminated;
            }
            (s, expect(ok))
        }
        Op::Reset => {
            let s = unsafe { abi::reset::<LuGreMover>(c) };
            *r = Reference::new();
            (s, OK)
        }
        Op::SaveState => {
            let mut s: fmi2FMUstate = null_mut();
            let status = unsafe { abi::get_fmu_state::<LuGreMover>(c, &mut s) };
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
    };
    let (got, want) = status;
    prop_assert_eq!(got, want, "{:?} in {:?} at t = {}", op, r.mode, r.time);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(500),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn model_exchange_answers_random_call_sequences_by_the_standard(
        ops in prop::collection::vec(op(), 1..60)
    ) {
        // Most sequences start well, so that the modes past initialization are reached.
        let inst = Raw::<LuGreMover>::of_type(&unique_name("fuzz-me"), fmi2Type_fmi2ModelExchange);
        // SAFETY: a live instance; no categories, so the NULL array is not read.
        prop_assert_eq!(unsafe { abi::set_debug_logging::<LuGreMover>(inst.c, 0, 0, null()) }, OK);
        let mut r = Reference::new();
        let mut saved = None;
        let start = [Op::Setup, Op::EnterInit, Op::ExitInit, Op::NewDiscreteStates, Op::EnterContinuousTimeMode];
        for op in start.iter().chain(&ops) {
            check(&inst, &mut r, &mut saved, op)?;
        }
        if let Some((mut s, _)) = saved {
            prop_assert_eq!(inst.free_state(&mut s), OK);
        }
    }
}
