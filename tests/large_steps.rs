//! Large communication steps, through the functions the cdylibs export: 10 s doSteps of the
//! plant under a sine force and of the closed loop, and steps of up to 1e6 s, are either accurate
//! or answered fmi2Discard (state left at the start of the step), always within bounded time.
//!
//! A 10 s step holds the input for 10 s, so the plant under a sine force is compared with an
//! independent reference that holds it too: DOPRI5 (rtol 1e-12) on the paper's eq. 1-6, written
//! again in test-support, split at the load steps. In the closed loop at 10 s the mover reaches
//! km/s, where the explicit reference would need ~1e9 steps (the bristle rate grows with |v|), so
//! there each FMU is compared with a twin instance at a far tighter tolerance (plant rtol 1e-12,
//! controller 1e-9) fed the same inputs: convergence, not independence.

mod common;

use common::raw::*;
use common::{assert_logged, unique_name};
use fmi2_slave::abi;
use fmi2_slave::sys::fmi2StatusKind_fmi2LastSuccessfulTime;
use fmu_controller::AdaptiveController;
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;
use nalgebra::SVector;
use std::time::{Duration, Instant};
use test_support::lugre::{paper_mass, reference_step};

/// The longest one doStep may take, however long the step (debug build, loaded machine).
const STEP_BUDGET: Duration = Duration::from_secs(20);

/// A doStep, timed against the budget.
fn timed_step<M: fmi2_slave::Model>(
    r: &Raw<M>,
    t: f64,
    h: f64,
) -> (fmi2_slave::sys::fmi2Status, Duration) {
    let t0 = Instant::now();
    let s = r.step(t, h);
    let took = t0.elapsed();
    assert!(took < STEP_BUDGET, "doStep({t}, {h}) took {took:?}");
    (s, took)
}

fn last_successful_time<M: fmi2_slave::Model>(r: &Raw<M>) -> f64 {
    let mut t = f64::NAN;
    assert_eq!(
        // SAFETY: a live instance and a writable f64.
        unsafe { abi::get_real_status::<M>(r.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) },
        OK
    );
    t
}

fn get1<M: fmi2_slave::Model>(r: &Raw<M>, vr: u32) -> f64 {
    let mut x = [f64::NAN];
    assert_eq!(r.get(&[vr], &mut x), OK);
    x[0]
}

/// Relative error with a floor of 1 in the unit of the value.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

/// What happened to one plant step: the errors against the reference, or a discard.
enum PlantStep {
    Accurate { ex: f64, ev: f64 },
    Discarded,
}

/// One plant doStep from t over h with u held, checked against the reference `y`.
fn plant_step(
    plant: &Raw<LuGreMover>,
    y: &mut SVector<f64, 3>,
    t: f64,
    h: f64,
    u: f64,
) -> PlantStep {
    let before = (get1(plant, P::X.vr()), get1(plant, P::Vel.vr()));
    assert_eq!(plant.set(&[P::U.vr()], &[u]), OK);
    let (s, took) = timed_step(plant, t, h);
    match s {
        OK => {
            reference_step(y, t, h, u, &paper_mass);
            let (x, v) = (get1(plant, P::X.vr()), get1(plant, P::Vel.vr()));
            let (ex, ev) = (rel(x, y[0]), rel(v, y[1]));
            println!(
                "plant: [{t}, {}] u = {u:+.4} N: x = {x:.9} m (ref {:.9}), v = {v:.9} m/s (ref {:.9}), \
                 rel. err {ex:.1e} / {ev:.1e}, {took:?}",
                t + h,
                y[0],
                y[1]
            );
            PlantStep::Accurate { ex, ev }
        }
        DISCARD => {
            assert_logged(&plant.name, "fmi2DoStep from t =");
            assert_eq!(last_successful_time(plant), t);
            assert_eq!(
                (get1(plant, P::X.vr()), get1(plant, P::Vel.vr())),
                before,
                "a discarded step leaves the state at t"
            );
            println!("plant: [{t}, {}] discarded in {took:?}", t + h);
            PlantStep::Discarded
        }
        other => panic!("plant doStep({t}, {h}) answered {other}"),
    }
}

/// x and v to 1e-6 relative (floor 1 m, 1 m/s): the plant's 1e-6 accuracy, at the scale of a
/// 10 s slide.
const PLANT_TOL: f64 = 1e-6;

#[test]
fn ten_second_steps_of_the_plant_under_a_sine_force_are_accurate() {
    let plant = Raw::<LuGreMover>::started(&unique_name("big-plant"), &[], &[]);
    let mut y = SVector::<f64, 3>::zeros();
    // 5 s, then 10 s steps: the load steps at 10 s and 20 s fall inside a step.
    let mut t = 0.0f64;
    let (mut worst_x, mut worst_v, mut accurate) = (0.0f64, 0.0f64, 0);
    for h in [5.0, 10.0, 10.0, 10.0, 10.0] {
        let u = 4.0 * (0.7 * t + 1.0).sin();
        match plant_step(&plant, &mut y, t, h, u) {
            PlantStep::Accurate { ex, ev } => {
                worst_x = worst_x.max(ex);
                worst_v = worst_v.max(ev);
                accurate += 1;
                t += h;
            }
            PlantStep::Discarded => break,
        }
    }
    println!(
        "plant, 10 s steps: {accurate} accurate, worst rel. error x {worst_x:.2e}, v {worst_v:.2e}"
    );
    assert!(accurate >= 3, "only {accurate} of 5 large steps were taken");
    assert!(worst_x < PLANT_TOL && worst_v < PLANT_TOL);
}

#[test]
fn a_step_that_needs_too_much_work_is_discarded_quickly() {
    // max_substeps bounds the work: 20 substeps cannot cover a 10 s slide.
    let plant = Raw::<LuGreMover>::started(
        &unique_name("big-plant-capped"),
        &[],
        &[(P::MaxSubsteps.vr(), 20)],
    );
    let mut y = SVector::<f64, 3>::zeros();
    assert!(matches!(
        plant_step(&plant, &mut y, 0.0, 10.0, 3.0),
        PlantStep::Discarded
    ));
    let ctrl = Raw::<AdaptiveController>::started(
        &unique_name("big-ctrl-capped"),
        &[],
        &[(C::MaxSubsteps.vr(), 5)],
    );
    assert_eq!(ctrl.set(&[C::Vel.vr()], &[0.3]), OK);
    let (s, took) = timed_step(&ctrl, 0.0, 10.0);
    assert_eq!(s, DISCARD);
    assert_eq!(last_successful_time(&ctrl), 0.0);
    assert_logged(
        &ctrl.name,
        "fmi2DoStep from t = 0.0 with h = 10.0 discarded",
    );
    println!("controller: capped 10 s step discarded in {took:?}");
}

#[test]
fn steps_of_a_thousand_to_a_million_seconds_end_in_bounded_time() {
    // No load steps: a steady slide at v = (u - Fc)/sigma2 = 2.5 m/s once under way.
    for h in [1e3, 1e6] {
        let plant = Raw::<LuGreMover>::started(
            &unique_name("huge-plant"),
            &[(P::Load1Mass.vr(), 0.0), (P::Load2Mass.vr(), 0.0)],
            &[],
        );
        assert_eq!(plant.set(&[P::U.vr()], &[2.0]), OK);
        let (s, took) = timed_step(&plant, 0.0, h);
        match s {
            OK => {
                let (x, v) = (get1(&plant, P::X.vr()), get1(&plant, P::Vel.vr()));
                println!("plant: h = {h:e}: OK in {took:?}, x = {x:.6e} m, v = {v:.9} m/s");
                // Exponential approach to 2.5 m/s with M/sigma2 = 2.5 s: x = 2.5 (h - 2.5) m
                // after the start-up, to the break-away transient's few millimetres.
                assert!(rel(v, 2.5) < 1e-9, "v = {v}");
                assert!((x - 2.5 * (h - 2.5)).abs() < 0.01, "x = {x}");
            }
            DISCARD => {
                assert_eq!(last_successful_time(&plant), 0.0);
                println!("plant: h = {h:e}: discarded in {took:?}");
            }
            other => panic!("plant doStep(0, {h}) answered {other}"),
        }
        let ctrl = Raw::<AdaptiveController>::started(&unique_name("huge-ctrl"), &[], &[]);
        let (s, took) = timed_step(&ctrl, 0.0, h);
        match s {
            OK => {
                let mut out = [0.0; 9];
                assert_eq!(
                    ctrl.get(&controller_outputs(), &mut out),
                    OK,
                    "outputs after an OK step"
                );
                assert!(out.iter().all(|x| x.is_finite()));
                println!(
                    "controller: h = {h:e}: OK in {took:?}, u = {:.6e} N",
                    out[0]
                );
            }
            DISCARD => {
                assert_eq!(last_successful_time(&ctrl), 0.0);
                println!(
                    "controller: h = {h:e}: discarded in {took:?}: {}",
                    common::log_lines(&ctrl.name).last().unwrap()
                );
            }
            other => panic!("controller doStep(0, {h}) answered {other}"),
        }
    }
}

/// Steps `fmu` and its tight `twin` over [t, t + h]: the worst relative deviation of the
/// outputs `vrs` from the twin's if the step was taken, `None` if it was discarded (then with
/// the state left at t and the reason logged).
fn step_against_twin<M: fmi2_slave::Model>(
    label: &str,
    fmu: &Raw<M>,
    twin: &Raw<M>,
    vrs: &[u32],
    t: f64,
    h: f64,
) -> Option<f64> {
    let (s, took) = timed_step(fmu, t, h);
    match s {
        OK => {
            let (s_twin, took_twin) = timed_step(twin, t, h);
            assert_eq!(s_twin, OK, "{label}: the twin must manage what the FMU did");
            let (mut a, mut b) = (vec![0.0; vrs.len()], vec![0.0; vrs.len()]);
            assert_eq!(
                fmu.get(vrs, &mut a),
                OK,
                "{label}: outputs after an OK step"
            );
            assert_eq!(twin.get(vrs, &mut b), OK);
            let err = a
                .iter()
                .zip(&b)
                .map(|(&p, &q)| rel(p, q))
                .fold(0.0, f64::max);
            println!(
                "{label}: [{t}, {}] OK in {took:?} (twin {took_twin:?}): first output {:.6e}, \
                 worst rel. deviation from the twin {err:.1e}",
                t + h,
                a[0]
            );
            Some(err)
        }
        DISCARD => {
            assert_eq!(last_successful_time(fmu), t);
            assert_logged(&fmu.name, "discarded");
            println!(
                "{label}: [{t}, {}] discarded in {took:?}: {}",
                t + h,
                common::log_lines(&fmu.name).last().unwrap()
            );
            None
        }
        other => panic!("{label}: doStep({t}, {h}) answered {other}"),
    }
}

/// The closed loop at H = 10 s in `case`, each FMU against a twin at a far tighter tolerance
/// fed the same inputs: the 10 s steps taken by the plant and the controller, and the worst
/// relative deviations of their outputs from the twins'.
fn closed_loop_at_ten_seconds(case: i32) -> (usize, usize, f64, f64) {
    let plant = Raw::<LuGreMover>::started(&unique_name("big-loop-plant"), &[], &[]);
    let plant_twin = Raw::<LuGreMover>::started(
        &unique_name("big-loop-plant-twin"),
        &[(P::Rtol.vr(), 1e-12)],
        &[(P::MaxSubsteps.vr(), 1_000_000)],
    );
    let ctrl = Raw::<AdaptiveController>::started(
        &unique_name("big-loop-ctrl"),
        &[],
        &[(C::Case.vr(), case)],
    );
    let ctrl_twin = Raw::<AdaptiveController>::started(
        &unique_name("big-loop-ctrl-twin"),
        &[(C::Rtol.vr(), 1e-9)],
        &[(C::Case.vr(), case), (C::MaxSubsteps.vr(), 1_000_000)],
    );
    let (p_out, c_out) = (plant_outputs(), controller_outputs());
    let h = 10.0;
    let (mut plant_ok, mut ctrl_ok, mut worst_p, mut worst_c) = (0, 0, 0.0f64, 0.0f64);
    for k in 0..3 {
        let t = k as f64 * h;
        let mut xva = [0.0; 3];
        assert_eq!(plant.get(&[P::X.vr(), P::Vel.vr()], &mut xva[..2]), OK);
        for c in [&ctrl, &ctrl_twin] {
            assert_eq!(c.set(&[C::X.vr(), C::Vel.vr()], &xva[..2]), OK);
        }
        let mut u = [0.0];
        assert_eq!(ctrl.get(&[C::U.vr()], &mut u), OK);
        for p in [&plant, &plant_twin] {
            assert_eq!(p.set(&[P::U.vr()], &u), OK);
        }
        assert_eq!(plant.get(&[P::A.vr()], &mut xva[2..]), OK);
        for c in [&ctrl, &ctrl_twin] {
            assert_eq!(c.set(&[C::A.vr()], &xva[2..]), OK);
        }
        let plant_err = step_against_twin(
            &format!("case {case}: plant"),
            &plant,
            &plant_twin,
            &p_out,
            t,
            h,
        );
        let ctrl_err = step_against_twin(
            &format!("case {case}: controller"),
            &ctrl,
            &ctrl_twin,
            &c_out,
            t,
            h,
        );
        if let Some(e) = plant_err {
            worst_p = worst_p.max(e);
            plant_ok += 1;
        }
        if let Some(e) = ctrl_err {
            worst_c = worst_c.max(e);
            ctrl_ok += 1;
        }
        if plant_err.is_none() || ctrl_err.is_none() {
            break;
        }
    }
    (plant_ok, ctrl_ok, worst_p, worst_c)
}

#[test]
fn the_closed_loop_at_ten_second_steps_is_accurate_or_discarded() {
    // H = 10 s is far beyond anything that controls the mover (u reaches hundreds of N, the
    // mover km/s): the test is about the FMUs' numerics, not the control. With the protected
    // adaptation every case gets through (a discard would still be an acceptable answer for
    // II-V); case I has no estimator and must.
    let (mut worst_p, mut worst_c) = (0.0f64, 0.0f64);
    for case in 1..=5 {
        let (plant_ok, ctrl_ok, wp, wc) = closed_loop_at_ten_seconds(case);
        println!(
            "closed loop, case {case}, H = 10 s: {plant_ok} plant and {ctrl_ok} controller steps \
             OK; worst rel. deviation from the twins: plant {wp:.1e}, controller {wc:.1e}"
        );
        assert!(plant_ok >= 1, "case {case}: not one plant step");
        if case == 1 {
            assert_eq!(
                (plant_ok, ctrl_ok),
                (3, 3),
                "case I must take all three 10 s steps"
            );
        }
        worst_p = worst_p.max(wp);
        worst_c = worst_c.max(wc);
    }
    assert!(
        worst_p < PLANT_TOL,
        "the plant deviates from its tight twin by {worst_p:e}"
    );
    // The protected laws switch inside a step (the projection of a rate at its bound, the
    // max(1, .) of the normalisation, the thrust limit), which the default rtol 1e-6 crosses less
    // exactly in a 10 s step than the twin's 1e-9: case V's estimates then differ by up to about
    // 1e-4 relative.
    assert!(
        worst_c < 1e-3,
        "a controller deviates from its tight twin by {worst_c:e}"
    );
}
