//! fmi2DoStep, fmi2GetReal and fmi2SetReal of both FMUs, called through the functions their
//! cdylibs export (`fmi2_slave::abi`), must not touch the heap: a master may call them from a
//! real-time thread. A counting global allocator (test-support's, installed in this binary)
//! counts the allocations made by this thread inside each counted call: over thousands of steps
//! of the plant alone, across a load step, and of the closed loop in every control case.
//!
//! Debug logging is off, as a real-time master runs: with logAll or logEvents on, the FMUs
//! format messages (a load step, a parameter report), and formatting allocates; the last test
//! shows that the counter sees exactly that.

mod common;

use common::raw::*;
use common::unique_name;
use fmi2_slave::abi;
use fmu_controller::AdaptiveController;
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;
use std::ptr::null;
use test_support::alloc::counted;

#[global_allocator]
static ALLOC: test_support::alloc::Counting = test_support::alloc::Counting;

/// Calls counted and allocations seen, over a run.
#[derive(Default)]
struct Tally {
    calls: u64,
    allocations: u64,
}

impl Tally {
    fn call(
        &mut self,
        f: impl FnOnce() -> fmi2_slave::sys::fmi2Status,
    ) -> fmi2_slave::sys::fmi2Status {
        let (s, n) = counted(f);
        self.calls += 1;
        self.allocations += n;
        s
    }
}

/// Debug logging off (every category), as a real-time master would run.
fn quiet<M: fmi2_slave::Model>(r: &Raw<M>) {
    // SAFETY: a live instance; no categories, so the NULL array is not read.
    assert_eq!(
        unsafe { abi::set_debug_logging::<M>(r.c, 0, 0, null()) },
        OK
    );
}

#[test]
fn plant_step_get_and_set_do_not_allocate_across_a_load_step() {
    let plant = Raw::<LuGreMover>::started(&unique_name("noalloc-plant"), &[], &[]);
    quiet(&plant);
    let (vu, outs) = ([P::U.vr()], plant_outputs());
    let mut tally = Tally::default();
    let mut y = [0.0; 7];
    let h = 1e-3;
    // 12 s: sliding both ways under a 3 N sine, through the 1 kg load step at 10 s.
    for k in 0..12_000 {
        let t = k as f64 * h;
        let u = [3.0 * (1.3 * t).sin()];
        assert_eq!(tally.call(|| plant.set(&vu, &u)), OK);
        assert_eq!(tally.call(|| plant.get(&outs, &mut y)), OK);
        assert_eq!(tally.call(|| plant.step(t, (k + 1) as f64 * h - t)), OK);
    }
    assert_eq!(plant.get(&outs, &mut y), OK);
    assert_eq!(y[5], 2.0, "the load step happened (M = 2 kg)");
    println!(
        "plant: {} calls (setReal, getReal of 7 outputs, doStep), {} allocations",
        tally.calls, tally.allocations
    );
    assert_eq!(tally.allocations, 0, "allocations in the plant's step path");
}

#[test]
fn the_closed_loop_does_not_allocate_in_any_case() {
    let mut total = Tally::default();
    for case in 1..=5 {
        // The load step at 1 s, so 2 s of loop cross it.
        let plant = Raw::<LuGreMover>::started(
            &unique_name("noalloc-loop-plant"),
            &[(P::Load1Time.vr(), 1.0)],
            &[],
        );
        let ctrl = Raw::<AdaptiveController>::started(
            &unique_name("noalloc-loop-ctrl"),
            &[],
            &[(C::Case.vr(), case)],
        );
        quiet(&plant);
        quiet(&ctrl);
        let mut tally = Tally::default();
        let (p_xv, p_u, p_out) = ([P::X.vr(), P::Vel.vr()], [P::U.vr()], plant_outputs());
        let (c_xv, c_a, c_u, c_out) = (
            [C::X.vr(), C::Vel.vr()],
            [C::A.vr()],
            [C::U.vr()],
            controller_outputs(),
        );
        let (mut xv, mut u, mut p, mut c) = ([0.0; 2], [0.0], [0.0; 7], [0.0; 9]);
        let h = 1e-3;
        for k in 0..2_000 {
            let t = k as f64 * h;
            let dt = (k + 1) as f64 * h - t;
            assert_eq!(tally.call(|| plant.get(&p_xv, &mut xv)), OK);
            assert_eq!(tally.call(|| ctrl.set(&c_xv, &xv)), OK);
            assert_eq!(tally.call(|| ctrl.get(&c_u, &mut u)), OK);
            assert_eq!(tally.call(|| plant.set(&p_u, &u)), OK);
            assert_eq!(tally.call(|| plant.get(&p_out, &mut p)), OK);
            assert_eq!(tally.call(|| ctrl.set(&c_a, &p[2..3])), OK);
            assert_eq!(tally.call(|| ctrl.get(&c_out, &mut c)), OK);
            assert_eq!(tally.call(|| plant.step(t, dt)), OK);
            assert_eq!(tally.call(|| ctrl.step(t, dt)), OK);
        }
        assert_eq!(p[5], 2.0, "case {case}: the load step happened");
        assert!(
            c[1].abs() < 0.5,
            "case {case}: the loop tracks (e = {})",
            c[1]
        );
        println!(
            "closed loop, case {case}: {} calls, {} allocations",
            tally.calls, tally.allocations
        );
        assert_eq!(tally.allocations, 0, "case {case}: allocations in the loop");
        total.calls += tally.calls;
    }
    println!(
        "closed loop, all cases: {} calls, 0 allocations",
        total.calls
    );
}

#[test]
fn the_counter_sees_the_allocations_of_logging() {
    // With logEvents on, the plant formats a message at the load step: the counter must see it,
    // or the zeros above would prove nothing.
    let plant = Raw::<LuGreMover>::started(
        &unique_name("noalloc-logging"),
        &[(P::Load1Time.vr(), 0.0105)],
        &[],
    );
    let (s, before) = counted(|| plant.step(0.0, 0.01));
    assert_eq!(s, OK);
    let (s, at_load_step) = counted(|| plant.step(0.01, 0.01));
    assert_eq!(s, OK);
    assert_eq!(before, 0, "no event in the first step, nothing to format");
    assert!(
        at_load_step > 0,
        "the load-step message with logEvents on allocated nothing?"
    );
    let (_, n) = counted(|| drop(std::hint::black_box(vec![1u8; 16])));
    assert!(n >= 1);
}

/// The model-exchange integrator path of the plant (fmi2SetTime, fmi2SetContinuousStates,
/// fmi2GetDerivatives, fmi2CompletedIntegratorStep, fmi2SetReal of u, fmi2GetReal of the
/// outputs) does not allocate, over 12 s of explicit-Euler steps across the 10 s load step
/// (its event iteration included: with logEvents off nothing is formatted).
#[test]
fn plant_model_exchange_path_does_not_allocate() {
    use fmi2_slave::sys::{fmi2EventInfo, fmi2Type_fmi2ModelExchange};
    let plant = Raw::<LuGreMover>::of_type(&unique_name("noalloc-me"), fmi2Type_fmi2ModelExchange);
    quiet(&plant);
    let c = plant.c;
    // SAFETY: `c` is a live instance.
    unsafe {
        assert_eq!(
            abi::setup_experiment::<LuGreMover>(c, 0, 0.0, 0.0, 0, 0.0),
            OK
        );
        assert_eq!(abi::enter_initialization_mode::<LuGreMover>(c), OK);
        assert_eq!(abi::exit_initialization_mode_me::<LuGreMover>(c), OK);
    }
    let mut info = fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    };
    let mut tally = Tally::default();
    // SAFETY: `c` is a live instance and `info` a writable event info.
    let event = |tally: &mut Tally, info: &mut fmi2EventInfo| unsafe {
        assert_eq!(
            tally.call(|| abi::new_discrete_states::<LuGreMover>(c, info)),
            OK
        );
        assert_eq!(
            tally.call(|| abi::enter_continuous_time_mode::<LuGreMover>(c)),
            OK
        );
    };
    event(&mut tally, &mut info);
    let (vu, outs) = ([P::U.vr()], plant_outputs());
    let (mut x, mut dx, mut y) = ([0.0; 3], [0.0; 3], [0.0; 7]);
    let h = 1e-5;
    let (mut enter, mut terminate) = (0, 0);
    for k in 0..1_200_000u32 {
        let t = k as f64 * h;
        if info.nextEventTimeDefined != 0 && t >= info.nextEventTime {
            // SAFETY: a live instance.
            assert_eq!(
                tally.call(|| unsafe { abi::enter_event_mode::<LuGreMover>(c) }),
                OK
            );
            event(&mut tally, &mut info);
        }
        let u = [3.0 * (1.3 * t).sin()];
        assert_eq!(tally.call(|| plant.set(&vu, &u)), OK);
        // SAFETY: a live instance; x and dx have 3 elements, the flags are writable.
        unsafe {
            assert_eq!(tally.call(|| abi::set_time::<LuGreMover>(c, t)), OK);
            assert_eq!(
                tally.call(|| abi::set_continuous_states::<LuGreMover>(c, x.as_ptr(), 3)),
                OK
            );
            assert_eq!(
                tally.call(|| abi::get_derivatives::<LuGreMover>(c, dx.as_mut_ptr(), 3)),
                OK
            );
            assert_eq!(
                tally.call(|| abi::completed_integrator_step::<LuGreMover>(
                    c,
                    1,
                    &mut enter,
                    &mut terminate
                )),
                OK
            );
        }
        if k % 1000 == 0 {
            assert_eq!(tally.call(|| plant.get(&outs, &mut y)), OK);
        }
        // Explicit Euler: at h = 10 us the bristle rate (theta sigma0 |v|/g, below 1e5 1/s at
        // the speeds of this run) keeps h r < 2, inside its stability limit.
        for (xi, di) in x.iter_mut().zip(dx) {
            *xi += h * di;
        }
    }
    assert_eq!(plant.get(&outs, &mut y), OK);
    assert_eq!(y[5], 2.0, "the load step happened (M = 2 kg)");
    println!(
        "plant, model exchange: {} calls, {} allocations",
        tally.calls, tally.allocations
    );
    assert_eq!(
        tally.allocations, 0,
        "allocations in the model-exchange path"
    );
}
