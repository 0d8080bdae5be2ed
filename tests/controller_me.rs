//! The controller's FMI 2.0 model-exchange interface, driven through the functions its cdylib
//! exports (`fmi2_slave::abi`): the closed loop of both model-exchange FMUs, integrated by a
//! Rust master, against the continuous loop of `lugre_servo::continuous` (the plant's and the
//! controller's equations as one system, written apart from the FMUs); the exact dependencies
//! of `<Derivatives>` and `<Outputs>`; case VI's time event; FMU state; what is not offered.

mod common;

use common::me::Me;
use common::raw::*;
use common::{assert_logged, unique_name};
use fmu_controller::AdaptiveController;
use fmu_controller::controller::{NX, STATE_NAMES};
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::LuGreMover;
use fmu_plant::model::PlantParams;
use fmu_plant::variables::PlantVar as P;
use nalgebra::{SMatrix, SVector};
use ode::OdeSystem;
use std::ptr::null_mut;

type PlantMe = Me<LuGreMover>;
type CtrlMe = Me<AdaptiveController>;

/// Plant states x, v, z, then the controller's state vector.
const NL: usize = 3 + NX;

/// Where the continuous loop's controller states sit in the FMU's state vector (its rows hold
/// cases I-V's six states, or case VI's seven).
fn slots(case: ControlCase) -> &'static [usize] {
    if case == ControlCase::MassFrictionEstimator {
        &[0, 1, 6, 7, 8, 9, 10]
    } else {
        &[0, 1, 2, 3, 4, 5]
    }
}

/// The loop as a model-exchange master evaluates it: both FMUs at (t, y), the plant's x and v
/// into the controller, its u into the plant, the plant's a back into the controller, then
/// both FMUs' derivatives.
struct Loop<'a> {
    plant: &'a PlantMe,
    ctrl: &'a CtrlMe,
}

impl Loop<'_> {
    /// Sets (t, y) in both FMUs and closes the loop.
    fn at(&self, t: f64, y: &SVector<f64, NL>) {
        let (p, c) = (self.plant, self.ctrl);
        assert_eq!(p.set_time(t), OK);
        assert_eq!(c.set_time(t), OK);
        assert_eq!(p.set_states(&y.as_slice()[..3]), OK);
        assert_eq!(c.set_states(&y.as_slice()[3..]), OK);
        self.exchange();
    }

    /// The plant's x and v into the controller, its u into the plant, the plant's a back.
    fn exchange(&self) {
        let (p, c) = (self.plant, self.ctrl);
        let mut xv = [0.0; 2];
        assert_eq!(p.0.get(&[P::X.vr(), P::Vel.vr()], &mut xv), OK);
        assert_eq!(c.0.set(&[C::X.vr(), C::Vel.vr()], &xv), OK);
        let mut u = [0.0];
        assert_eq!(c.0.get(&[C::U.vr()], &mut u), OK);
        assert_eq!(p.0.set(&[P::U.vr()], &u), OK);
        let mut a = [0.0];
        assert_eq!(p.0.get(&[P::A.vr()], &mut a), OK);
        assert_eq!(c.0.set(&[C::A.vr()], &a), OK);
    }

    fn states(&self) -> SVector<f64, NL> {
        let mut y = SVector::<f64, NL>::zeros();
        assert_eq!(self.plant.states(&mut y.as_mut_slice()[..3]), OK);
        assert_eq!(self.ctrl.states(&mut y.as_mut_slice()[3..]), OK);
        y
    }

    /// An event at `t` in both FMUs; the next time event of either.
    fn event(&self, t: f64) -> Option<f64> {
        assert_eq!(self.plant.enter_event_mode(), OK);
        assert_eq!(self.ctrl.enter_event_mode(), OK);
        assert_eq!(self.plant.set_time(t), OK);
        assert_eq!(self.ctrl.set_time(t), OK);
        self.exchange();
        let next = [self.plant.event_iteration(), self.ctrl.event_iteration()];
        next.into_iter().flatten().reduce(f64::min)
    }
}

impl OdeSystem<NL> for Loop<'_> {
    fn rhs(&self, t: f64, y: &SVector<f64, NL>) -> SVector<f64, NL> {
        self.at(t, y);
        let mut dy = SVector::<f64, NL>::zeros();
        assert_eq!(self.plant.derivatives(&mut dy.as_mut_slice()[..3]), OK);
        assert_eq!(self.ctrl.derivatives(&mut dy.as_mut_slice()[3..]), OK);
        dy
    }

    fn jacobian(&self, _t: f64, _y: &SVector<f64, NL>) -> SMatrix<f64, NL, NL> {
        unreachable!("integrated with the explicit Dormand-Prince method")
    }
}

/// The scenario of the comparison: load steps at 1.5 s and 2.5 s, case VI's calibration over
/// the first second, 3 s in all (the events and both estimator modes inside a short run).
fn scenario(case: ControlCase) -> (PlantParams, ControllerParams) {
    let mut pp = PlantParams::default();
    pp.load.steps[0].time = 1.5;
    pp.load.steps[1].time = 2.5;
    let mut cp = ControllerParams {
        case,
        ..Default::default()
    };
    cp.vi.cal_T = 1.0;
    (pp, cp)
}

/// Both FMUs in model exchange, integrated as one system by DOPRI5 from event to event (the
/// load steps the plant announces, the end of case VI's calibration the controller announces),
/// sampled every 10 ms: every case's x and controller states match the continuous loop.
#[test]
fn the_closed_loop_of_both_model_exchange_fmus_is_the_continuous_loop() {
    let (h, t_end, rtol) = (1e-2, 3.0, 1e-10);
    for case in ControlCase::ALL {
        let (pp, cp) = scenario(case);
        let reference = lugre_servo::continuous::integrate(&pp, &cp, h, t_end, rtol).unwrap();
        let plant = PlantMe::initialized(
            &unique_name("loop-me-plant"),
            &[(P::Load1Time.vr(), 1.5), (P::Load2Time.vr(), 2.5)],
        );
        let ctrl = CtrlMe::initialized_with(
            &unique_name("loop-me-ctrl"),
            &[(C::CalT.vr(), 1.0)],
            &[(C::Case.vr(), case.index() as i32)],
        );
        let sys = Loop {
            plant: &plant,
            ctrl: &ctrl,
        };
        let mut next_event = {
            sys.exchange();
            let next = [plant.event_iteration(), ctrl.event_iteration()];
            next.into_iter().flatten().reduce(f64::min)
        };
        let mut y = sys.states();
        let z_scale = pp.lugre.fs / pp.lugre.sigma0;
        let mut atol = [rtol * 1e-2; NL];
        atol[2] = rtol * z_scale;
        atol[3 + 1] = rtol * z_scale;
        atol[3 + 3] = rtol * z_scale;
        let (mut worst_x, mut worst_state, mut events) = (0.0f64, 0.0f64, Vec::new());
        let n = (t_end / h).round() as usize;
        for k in 0..n {
            let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
            let mut s = t0;
            while s < t1 {
                let e = next_event.filter(|&e| e < t1).unwrap_or(t1);
                ode::dopri5::dopri5(&sys, s, e, &mut y, rtol, &atol, 10_000_000)
                    .unwrap_or_else(|err| panic!("{case:?} at t = {s}: {err}"));
                if Some(e) == next_event {
                    sys.at(e, &y);
                    next_event = sys.event(e);
                    y = sys.states();
                    events.push(e);
                }
                s = e;
            }
            let row = &reference[k + 1];
            worst_x = worst_x.max((y[0] - row[0]).abs());
            for (i, &slot) in slots(case).iter().enumerate() {
                let (me, r) = (y[3 + slot], row[3 + i]);
                let scale = if matches!(slot, 1 | 3) { z_scale } else { 1.0 };
                worst_state = worst_state.max((me - r).abs() / scale);
            }
        }
        println!(
            "{case:?}: ME loop vs continuous loop over {t_end} s: max |dx| {worst_x:e} m, \
             max state difference {worst_state:e} (scaled); events {events:?}"
        );
        let expected: &[f64] = if case == ControlCase::MassFrictionEstimator {
            &[1.0, 1.5, 2.5]
        } else {
            &[1.5, 2.5]
        };
        assert_eq!(events, expected, "{case:?}");
        assert!(worst_x < 1e-8, "{case:?}: max |dx| = {worst_x:e}");
        assert!(worst_state < 1e-6, "{case:?}: states {worst_state:e}");
    }
}

/// The knowns of model exchange: the six Real inputs, then the states.
fn knowns() -> Vec<u32> {
    let md = fmu_controller::description();
    let inputs = [C::X, C::Vel, C::A, C::XRef, C::VRef, C::ARef].map(|v| v.vr());
    let states = md.derivatives().map(|(_, _, s)| s);
    inputs.into_iter().chain(states).collect()
}

/// A point where no dependency hides behind a zero: sliding (|v| above case VI's presliding
/// gate), every state off its start value and inside its bounds.
const POINT: [f64; 6 + NX] = [
    0.42, 0.05, 0.3, 0.4, 0.03, 0.01, // x, v, a, x_ref, v_ref, a_ref
    2e-3, 5e-6, 0.9, 1.1e-5, 0.04, 0.8, 1.3, 0.2, 0.9, 1.2, 1.1, // states
];

/// POINT with v just inside case VI's presliding gate (v_dz = 5 mm/s), so that moving v opens
/// it: the estimator's laws depend on v through the gate alone.
const EDGE: [f64; 6 + NX] = {
    let mut k = POINT;
    k[1] = 4.9975e-3;
    k
};

/// One configuration of the probe: Real parameters, Integer/Enumeration/Boolean ones (a
/// Boolean as `!vr`), and the points to probe at.
type Config = (Vec<(u32, f64)>, Vec<(u32, i32)>, Vec<[f64; 6 + NX]>);

/// Every case with the internal and the external reference; case V with the regressor as
/// printed (phi = u); case III with theta1_hat's projection bounds around POINT's value, so
/// that moving theta1_hat switches the projection (its own rate depends on it only there).
fn configs() -> Vec<Config> {
    let mut all = Vec::new();
    for case in ControlCase::ALL {
        for external in [0, 1] {
            let ints = vec![
                (C::Case.vr(), case.index() as i32),
                (!C::ExternalReference.vr(), external),
            ];
            all.push((vec![], ints, vec![POINT, EDGE]));
        }
    }
    let case = |c: ControlCase| (C::Case.vr(), c.index() as i32);
    all.push((
        vec![],
        vec![case(ControlCase::MassEstimator), (C::MassRegressor.vr(), 2)],
        vec![POINT],
    ));
    all.push((
        vec![
            (C::Theta1Min.vr(), 0.9),
            (C::Theta1Max.vr(), 0.9005),
            (C::Theta1Hat0.vr(), 0.9),
        ],
        vec![
            case(ControlCase::AdaptiveCompensator),
            (!C::Theta1Projection.vr(), 1),
        ],
        vec![POINT],
    ));
    all
}

/// `<Derivatives>` and `<Outputs>` list exactly what moves them: each input and each state
/// changed alone in continuous-time mode, in the configurations of [`configs`], and in case VI
/// before and after the end of calibration (t = 1 s, 6 s). Each configuration moves only
/// declared dependencies; together they move every declared one.
#[test]
fn derivative_and_output_dependencies_are_exact_in_model_exchange() {
    let md = fmu_controller::description();
    let knowns = knowns();
    let unknowns: Vec<u32> = md
        .outputs()
        .map(|(vr, _)| vr)
        .chain(md.derivatives().map(|(vr, _, _)| vr))
        .collect();
    let inputs = &knowns[..6];
    let mut moved_somewhere = std::collections::BTreeSet::new();
    for (reals, ints, points) in configs() {
        for t in [1.0, 6.0] {
            let ctrl = CtrlMe::initialized_with(&unique_name("me-deps"), &reals, &ints);
            ctrl.event_iteration();
            if t > 5.0 {
                assert_eq!(ctrl.set_time(5.0), OK);
                assert_eq!(ctrl.enter_event_mode(), OK);
                ctrl.event_iteration();
            }
            assert_eq!(ctrl.set_time(t), OK);
            let read = |k: &[f64; 6 + NX]| -> Vec<f64> {
                assert_eq!(ctrl.0.set(inputs, &k[..6]), OK);
                assert_eq!(ctrl.set_states(&k[6..]), OK);
                let mut out = vec![0.0; unknowns.len()];
                assert_eq!(ctrl.0.get(&unknowns, &mut out), OK);
                out
            };
            for point in &points {
                let base = read(point);
                for (j, &known) in knowns.iter().enumerate() {
                    let mut moved = *point;
                    moved[j] += 1e-3 * point[j].abs();
                    let after = read(&moved);
                    for (i, &vr) in unknowns.iter().enumerate() {
                        let var = &md.variables[vr as usize];
                        let declared = md.output_dependencies(var).iter().any(|d| d.0 == known + 1);
                        if after[i] != base[i] {
                            assert!(
                                declared,
                                "{ints:?} {reals:?}, t = {t}: {} moves with {}, undeclared",
                                var.name, md.variables[known as usize].name
                            );
                            moved_somewhere.insert((vr, known));
                        }
                    }
                }
            }
        }
    }
    let mut never = Vec::new();
    for &vr in &unknowns {
        let var = &md.variables[vr as usize];
        for d in md.output_dependencies(var) {
            if !moved_somewhere.contains(&(vr, d.0 - 1)) {
                never.push(format!(
                    "{} on {}",
                    var.name,
                    md.variables[(d.0 - 1) as usize].name
                ));
            }
        }
    }
    assert!(
        never.is_empty(),
        "declared, but moved in no configuration: {never:?}"
    );
}

/// FMU state in model exchange: a state saved after case VI's calibration restores the state
/// vector (the other cases' slots too), the stretch and the derivatives, also serialized into a
/// fresh instance; the directional derivative is not offered, with the reason logged.
#[test]
fn fmu_state_round_trips_and_what_is_not_offered_is_refused() {
    let name = unique_name("me-ctrl-state");
    let vi = ControlCase::MassFrictionEstimator.index() as i32;
    let ctrl = CtrlMe::initialized_with(&name, &[], &[(C::Case.vr(), vi)]);
    assert_eq!(ctrl.event_iteration(), Some(5.0));
    assert_eq!(ctrl.set_time(5.0), OK);
    assert_eq!(ctrl.enter_event_mode(), OK);
    assert_eq!(
        ctrl.event_iteration(),
        None,
        "calibration over: no more time events"
    );
    assert_eq!(ctrl.set_time(6.0), OK);
    assert_eq!(ctrl.0.set(&knowns()[..6], &POINT[..6]), OK);
    assert_eq!(ctrl.set_states(&POINT[6..]), OK);
    let mut dx0 = [0.0; NX];
    assert_eq!(ctrl.derivatives(&mut dx0), OK);
    assert!(dx0[9] != 0.0 && dx0[10] == 0.0, "M_hat adapts: {dx0:?}");
    let saved = ctrl.0.get_state();
    assert_eq!(ctrl.set_states(&[0.1; NX]), OK);
    assert_eq!(ctrl.0.set_state(saved), OK);
    let (mut x, mut dx) = ([0.0; NX], [0.0; NX]);
    assert_eq!(ctrl.states(&mut x), OK);
    assert_eq!(x, POINT[6..], "every slot");
    assert_eq!(ctrl.derivatives(&mut dx), OK);
    assert_eq!(dx, dx0);
    let bytes = ctrl.0.serialize(saved);
    let fresh = CtrlMe::initialized_with(&unique_name("me-ctrl-fresh"), &[], &[(C::Case.vr(), vi)]);
    let mut restored = null_mut();
    assert_eq!(fresh.0.deserialize(&bytes, &mut restored), OK);
    assert_eq!(fresh.0.set_state(restored), OK);
    let mut dx = [0.0; NX];
    assert_eq!(fresh.derivatives(&mut dx), OK);
    assert_eq!(dx, dx0, "the estimating stretch came along");
    let mut out = [0.0];
    let s = ctrl.directional(&[C::DerW.vr()], &[C::X.vr()], &[1.0], &mut out);
    assert_eq!(s, ERROR);
    assert_logged(
        &name,
        "providesDirectionalDerivative is false in <ModelExchange>",
    );
    // A state that is not finite is refused by its name, and the states stay.
    let mut bad = [0.5; NX];
    bad[7] = f64::NAN;
    assert_eq!(ctrl.set_states(&bad), ERROR);
    assert_logged(&name, "('states.af') = NaN is not finite");
    assert_eq!(ctrl.states(&mut x), OK);
    assert_eq!(x, POINT[6..]);
    // Case IV's estimate driven to zero and below by the importer: it acts as its lower bound
    // (u as with theta1_hat = theta1_min) and its rate points back in.
    let iv = ControlCase::AdaptiveScaledGain.index() as i32;
    let ctrl = CtrlMe::initialized_with(&unique_name("me-ctrl-iv"), &[], &[(C::Case.vr(), iv)]);
    ctrl.event_iteration();
    let theta1_min = ControllerParams::default().theta1_projection.min;
    let mut u_at = [0.0; 2];
    let mut x = POINT[6..].to_vec();
    for (k, theta1) in [theta1_min, 0.0, -3.0].into_iter().enumerate() {
        x[2] = theta1;
        assert_eq!(ctrl.set_states(&x), OK);
        assert_eq!(ctrl.derivatives(&mut dx), OK, "theta1_hat = {theta1}");
        let mut u = [0.0; 2];
        assert_eq!(ctrl.0.get(&[C::U.vr(), C::Theta1Hat.vr()], &mut u), OK);
        if k == 0 {
            u_at = u;
        } else {
            assert_eq!(u, u_at, "theta1_hat = {theta1} acts as {theta1_min}");
            assert!(dx[2] > 0.0, "theta1_hat = {theta1}: rate {}", dx[2]);
        }
    }
    assert_eq!(u_at[1], theta1_min);
    assert_eq!(STATE_NAMES[2], "theta1_hat");
}

/// The controller alone (x = v = a = 0) under explicit Euler, as an importer's fixed-step
/// solver integrates it: at the DefaultExperiment's 1 ms every call is fmi2OK for 30 s; at
/// 40 ms (above 2 sigma1/sigma0 = 6.3 ms) the u_f filter grows by |1 - h sigma0/sigma1| = 11.6
/// a step, and within a few steps fmi2GetDerivatives returns fmi2Warning with a warning that
/// names the filter, its limit and the step; when the rate finally overflows, the error names
/// the same cause.
#[test]
fn an_unstable_importer_step_is_named() {
    fn euler(h: f64, t_end: f64) -> (String, Vec<(f64, fmi2_slave::sys::fmi2Status)>) {
        let name = unique_name(&format!("me-ctrl-euler-{h}"));
        let ctrl = CtrlMe::initialized(&name, &[]);
        assert_eq!(ctrl.event_iteration(), None);
        let (mut x, mut dx) = ([0.0; NX], [0.0; NX]);
        assert_eq!(ctrl.states(&mut x), OK);
        let mut not_ok = Vec::new();
        let steps = (t_end / h).round() as usize;
        for k in 0..=steps {
            let t = k as f64 * h;
            assert_eq!(ctrl.set_time(t), OK);
            assert_eq!(ctrl.set_states(&x), OK);
            let s = ctrl.derivatives(&mut dx);
            if s != OK {
                not_ok.push((t, s));
                if s == ERROR {
                    break;
                }
            }
            assert_eq!(ctrl.completed_integrator_step(), OK);
            for i in 0..NX {
                x[i] += h * dx[i];
            }
        }
        (name, not_ok)
    }
    let (_, quiet) = euler(1e-3, 30.0);
    assert_eq!(quiet, [], "1 ms: every call fmi2OK");
    let (name, statuses) = euler(0.04, 60.0);
    assert_eq!(statuses.first().map(|s| s.1), Some(WARNING), "{statuses:?}");
    assert!(statuses[0].0 <= 0.2, "warned within 5 steps: {statuses:?}");
    for part in [
        "the importer's integration is unstable",
        "der(states.u_f) (the filter u/(sigma1 s + sigma0) of eq 18",
        "stability limit 2 sigma1/sigma0 = 6.3246e-3 s",
        "steps of h = 4.0000e-2 s",
    ] {
        assert_logged(&name, part);
    }
    let last = statuses.last().expect("the run ended");
    assert_eq!(last.1, ERROR, "overflow: {statuses:?}");
    assert_eq!(
        statuses.len(),
        2,
        "one warning, then the error: {statuses:?}"
    );
    assert_logged(&name, "a rate beyond the range of a double");
    let lines = common::log_lines(&name);
    let error = lines
        .iter()
        .find(|l| l.contains("beyond the range"))
        .expect("logged");
    assert!(
        error.contains("2 sigma1/sigma0") && error.contains("h = 4.0000e-2 s"),
        "{error}"
    );
}

/// In co-simulation too the states and their derivatives read as variables are those of the
/// instant (computed only when a get asks for them): after every step and after an input
/// changes, der(states.w) = (e - states.w)/tau with the outputs e and tau's default.
#[test]
fn co_simulation_reads_the_states_and_their_derivatives_of_the_instant() {
    let cs = Raw::<AdaptiveController>::started(&unique_name("cs-locals"), &[], &[]);
    let tau = ControllerParams::default().tau;
    let vrs = [
        C::E.vr(),
        C::SW.vr(),
        C::DerW.vr(),
        C::ZHat.vr(),
        C::SZHat.vr(),
    ];
    let mut checked = 0;
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        for x in [0.01 * t, 0.02 + 0.01 * t] {
            assert_eq!(cs.set(&[C::X.vr(), C::Vel.vr()], &[x, 0.01]), OK);
            let mut y = [0.0; 5];
            assert_eq!(cs.get(&vrs, &mut y), OK);
            let [e, w, dw, z_hat, z_state] = y;
            assert_eq!(dw, (e - w) / tau, "t = {t}, x = {x}");
            assert_eq!(z_hat, z_state);
            checked += 1;
        }
        assert_eq!(cs.step(t, 1e-3), OK);
    }
    let mut w = [0.0];
    assert_eq!(cs.get(&[C::SW.vr()], &mut w), OK);
    assert!(w[0] != 0.0, "the lag state moved");
    assert_eq!(checked, 400);
}
