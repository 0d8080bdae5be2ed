//! The plant's FMI 2.0 model-exchange interface, driven through the functions its cdylib
//! exports (`fmi2_slave::abi`): a Rust model-exchange master that integrates the derivatives
//! with RODAS4, its Jacobian from fmi2GetDirectionalDerivative, and the load steps from
//! nextEventTime, against the co-simulation of the same open-loop profile; the directional
//! derivative against finite differences of fmi2GetDerivatives and fmi2GetReal; the
//! call-order rules; FMU state in model exchange.

mod common;

use common::raw::*;
use common::{assert_logged, unique_name};
use fmi2_slave::abi;
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;
use lugre_servo::master::profiles::Profile;
use nalgebra::{Matrix3, SVector, Vector3};
use ode::{Limits, OdeSystem, Rosenbrock, Tolerance};
use std::ptr::null_mut;

const DERIVATIVES: [u32; 3] = [P::DerX.vr(), P::DerV.vr(), P::DerZ.vr()];
const STATES: [u32; 3] = [P::X.vr(), P::Vel.vr(), P::Z.vr()];

type Me = common::me::Me<LuGreMover>;

/// The plant's continuous-time system as a model-exchange master sees it: every evaluation is
/// fmi2SetTime, fmi2SetContinuousStates and fmi2GetDerivatives, the Jacobian three calls of
/// fmi2GetDirectionalDerivative.
struct Remote<'a>(&'a Me);

impl Remote<'_> {
    fn at(&self, t: f64, y: &SVector<f64, 3>) {
        assert_eq!(self.0.set_time(t), OK);
        assert_eq!(self.0.set_states(y.as_slice()), OK);
    }
}

impl OdeSystem<3> for Remote<'_> {
    fn rhs(&self, t: f64, y: &SVector<f64, 3>) -> SVector<f64, 3> {
        self.at(t, y);
        let mut dx = [0.0; 3];
        assert_eq!(self.0.derivatives(&mut dx), OK);
        Vector3::from(dx)
    }

    fn jacobian(&self, t: f64, y: &SVector<f64, 3>) -> Matrix3<f64> {
        self.at(t, y);
        let mut j = Matrix3::zeros();
        for (c, &state) in STATES.iter().enumerate() {
            let mut col = [0.0; 3];
            assert_eq!(
                self.0.directional(&DERIVATIVES, &[state], &[1.0], &mut col),
                OK
            );
            j.set_column(c, &Vector3::from(col));
        }
        j
    }

    /// u is held between communication points and the mass between events.
    fn time_derivative(&self, _t: f64, _y: &SVector<f64, 3>) -> SVector<f64, 3> {
        Vector3::zeros()
    }
}

/// The `loaded` open-loop profile (sliding and reversing across the 10 s load step, stuck
/// after the 20 s one) at h = 10 ms over 23 s, u(t_k) held: the plant's co-simulation and a
/// model-exchange master that stops at the events the FMU announces agree to 1e-6 m in x.
#[test]
fn model_exchange_integrated_by_rodas4_matches_the_co_simulation() {
    let (h, n) = (1e-2, 2300);
    let cs = Raw::<LuGreMover>::started(&unique_name("me-vs-cs-cs"), &[], &[]);
    let me = Me::initialized(&unique_name("me-vs-cs-me"), &[]);
    let mut next_event = me.event_iteration();
    assert_eq!(next_event, Some(10.0));
    let mut y = Vector3::zeros();
    assert_eq!(me.states(y.as_mut_slice()), OK);
    let mut solver = Rosenbrock::<3>::new();
    let tol = Tolerance {
        rtol: 1e-10,
        atol: [1e-12, 1e-12, 1e-17],
    };
    let (mut worst_x, mut worst_v, mut events) = (0.0f64, 0.0f64, Vec::new());
    let (mut x_cs, mut x_me) = ([0.0; 2], [0.0; 2]);
    for k in 0..n {
        let t = k as f64 * h;
        let t1 = (k + 1) as f64 * h;
        let u = [Profile::Loaded.force(t)];
        assert_eq!(cs.set(&[P::U.vr()], &u), OK);
        assert_eq!(cs.step(t, t1 - t), OK);
        assert_eq!(me.0.set(&[P::U.vr()], &u), OK);
        let mut s = t;
        while s < t1 {
            let e = next_event.filter(|&e| e < t1).unwrap_or(t1);
            solver
                .integrate(&Remote(&me), s, e, &mut y, &tol, &Limits::default())
                .expect("integrates");
            assert_eq!(me.set_time(e), OK);
            assert_eq!(me.set_states(y.as_slice()), OK);
            assert_eq!(me.completed_integrator_step(), OK);
            if Some(e) == next_event {
                assert_eq!(me.enter_event_mode(), OK);
                next_event = me.event_iteration();
                events.push(e);
                solver.reset();
            }
            s = e;
        }
        assert_eq!(cs.get(&[P::X.vr(), P::Vel.vr()], &mut x_cs), OK);
        assert_eq!(me.0.get(&[P::X.vr(), P::Vel.vr()], &mut x_me), OK);
        worst_x = worst_x.max((x_cs[0] - x_me[0]).abs());
        worst_v = worst_v.max((x_cs[1] - x_me[1]).abs());
    }
    println!(
        "loaded, h = 10 ms, 23 s: ME (RODAS4 through the C ABI) vs CS: max |dx| {worst_x:e} m, max |dv| {worst_v:e} m/s; events at {events:?}"
    );
    assert_eq!(events, [10.0, 20.0], "the load steps, exactly");
    assert!(worst_x < 1e-6, "max |dx| = {worst_x:e}");
    let mut m = [0.0];
    assert_eq!(me.0.get(&[P::M.vr()], &mut m), OK);
    assert_eq!(m[0], 3.0, "both load steps applied");
}

/// Every column of fmi2GetDirectionalDerivative (derivatives and outputs with respect to the
/// states and the inputs) against central differences through the same C functions, in
/// sliding, presliding and after a load step with an extra load.
#[test]
fn the_directional_derivative_matches_finite_differences() {
    let (unknowns, knowns) = (PLANT_ME_UNKNOWNS, PLANT_ME_KNOWNS);
    let scale = [1.0, 1e-3, 1e-6, 1.0, 1.0];
    let me = Me::initialized(&unique_name("me-dd"), &[]);
    me.event_iteration();
    let mut worst = 0.0f64;
    let points: [(f64, [f64; 5]); 3] = [
        (1.0, [0.3, 2e-3, 9e-6, 1.2, 0.0]),
        (4.0, [-0.1, -4e-4, -3e-6, -0.7, 0.5]),
        (12.0, [1.0, 0.2, 1.1e-5, 2.1, 0.25]),
    ];
    for (t, k) in points {
        if t > 10.0 {
            assert_eq!(me.set_time(10.0), OK);
            assert_eq!(me.enter_event_mode(), OK);
            me.event_iteration();
        }
        // Every unknown at the knowns `k`, through the C ABI.
        let eval = |k: &[f64; 5]| -> Vec<f64> {
            assert_eq!(me.set_time(t), OK);
            assert_eq!(me.set_states(&k[..3]), OK);
            assert_eq!(me.0.set(&[P::U.vr(), P::MLoad.vr()], &k[3..]), OK);
            let mut out = [0.0; 10];
            let (mut dx, mut y) = ([0.0; 3], [0.0; 7]);
            assert_eq!(me.derivatives(&mut dx), OK);
            assert_eq!(me.0.get(&unknowns[3..], &mut y), OK);
            out[..3].copy_from_slice(&dx);
            out[3..].copy_from_slice(&y);
            out.to_vec()
        };
        for (j, &known) in knowns.iter().enumerate() {
            let d = 1e-6 * k[j].abs().max(scale[j]);
            let (mut kp, mut km) = (k, k);
            kp[j] += d;
            km[j] -= d;
            let (fp, fm) = (eval(&kp), eval(&km));
            eval(&k);
            let mut col = [0.0; 10];
            assert_eq!(me.directional(&unknowns, &[known], &[1.0], &mut col), OK);
            for i in 0..unknowns.len() {
                let fd = (fp[i] - fm[i]) / (2.0 * d);
                let err = (col[i] - fd).abs() / (1.0 + fd.abs());
                worst = worst.max(err);
                assert!(
                    err < 1e-6,
                    "d[{}]/d[{known}] at t = {t}: {} vs {fd}",
                    unknowns[i],
                    col[i]
                );
            }
        }
        // A seed over several knowns is the sum of the columns.
        let seed = [0.5, -2.0, 3e3, 0.25, -0.125];
        let mut sum = [0.0; 10];
        assert_eq!(me.directional(&unknowns, &knowns, &seed, &mut sum), OK);
        let mut expect = [0.0; 10];
        for (j, &known) in knowns.iter().enumerate() {
            let mut col = [0.0; 10];
            assert_eq!(me.directional(&unknowns, &[known], &[1.0], &mut col), OK);
            for i in 0..10 {
                expect[i] += seed[j] * col[i];
            }
        }
        for i in 0..10 {
            assert!((sum[i] - expect[i]).abs() <= 1e-12 * (1.0 + expect[i].abs()));
        }
    }
    println!(
        "directional derivative vs central differences: max |J - FD| / (1 + |FD|) = {worst:e}"
    );
}

/// nextEventTime is each load step in turn; the mass and the derivatives switch at the event
/// iteration, not before, however close to the event the solver evaluates.
#[test]
fn load_steps_are_time_events() {
    let me = Me::initialized(&unique_name("me-events"), &[]);
    assert_eq!(me.event_iteration(), Some(10.0));
    let y = [0.0, 0.1, 1e-5];
    let dv_at = |t: f64| {
        assert_eq!(me.set_time(t), OK);
        assert_eq!(me.set_states(&y), OK);
        let mut dx = [0.0; 3];
        assert_eq!(me.derivatives(&mut dx), OK);
        let mut m = [0.0];
        assert_eq!(me.0.get(&[P::M.vr()], &mut m), OK);
        (dx[1], m[0])
    };
    let (dv_before, m_before) = dv_at(10.0 - 1e-12);
    assert_eq!(m_before, 1.0);
    let (dv_at_10, m_at_10) = dv_at(10.0);
    assert_eq!(
        (dv_at_10, m_at_10),
        (dv_before, 1.0),
        "no event iteration yet"
    );
    assert_eq!(me.enter_event_mode(), OK);
    assert_eq!(me.event_iteration(), Some(20.0));
    let (dv_after, m_after) = dv_at(10.0);
    assert_eq!(m_after, 2.0);
    // dv/dt = (u - F)/M with u = 0: halved with the mass doubled and theta halved in F.
    assert!(
        (dv_after - dv_before).abs() > 1e-3,
        "{dv_before} vs {dv_after}"
    );
    assert_eq!(me.set_time(20.0), OK);
    assert_eq!(me.enter_event_mode(), OK);
    assert_eq!(me.event_iteration(), None, "no load step after 20 s");
}

/// Calls out of order or of the wrong interface, and bad arguments, answer fmi2Error with the
/// cause in the log and leave the instance as it was.
#[test]
fn model_exchange_call_order_and_argument_errors() {
    let name = unique_name("me-errors");
    let me = Me::initialized(&name, &[]);
    // Event mode after initialization: no continuous states to set, no integrator step.
    assert_eq!(me.set_states(&[0.0; 3]), ERROR);
    assert_logged(
        &name,
        "fmi2SetContinuousStates is not allowed in state EventMode",
    );
    assert_eq!(me.completed_integrator_step_status(), ERROR);
    // A co-simulation call in a model-exchange instance.
    assert_eq!(me.0.step(0.0, 1e-3), ERROR);
    assert_logged(
        &name,
        "fmi2DoStep is not a co-simulation function: this instance was instantiated for model exchange",
    );
    assert_eq!(me.enter_continuous_time_mode(), OK);
    let (s, _) = me.new_discrete_states();
    assert_eq!(s, ERROR);
    assert_logged(
        &name,
        "fmi2NewDiscreteStates is not allowed in state ContinuousTimeMode",
    );
    // Wrong lengths, non-finite values.
    assert_eq!(me.set_states(&[0.0; 2]), ERROR);
    assert_logged(
        &name,
        "fmi2SetContinuousStates: nx = 2, but this FMU has 3 continuous states",
    );
    let mut dx = [0.0; 4];
    assert_eq!(me.derivatives(&mut dx), ERROR);
    assert_eq!(me.set_states(&[0.5, 0.1, 1e-6]), OK);
    assert_eq!(me.set_states(&[1.0, f64::NAN, 0.0]), ERROR);
    assert_logged(&name, "x[1] ('v') = NaN is not finite");
    let mut x = [0.0; 3];
    assert_eq!(me.states(&mut x), OK);
    assert_eq!(x, [0.5, 0.1, 1e-6], "the refused call changed nothing");
    assert_eq!(me.set_time(f64::INFINITY), ERROR);
    // SAFETY: a live instance; ni = 1 with a writable element.
    let mut z = [0.0];
    assert_eq!(
        unsafe { abi::get_event_indicators::<LuGreMover>(me.c(), z.as_mut_ptr(), 1) },
        ERROR
    );
    assert_logged(&name, "no event indicators");
    // SAFETY: a live instance; ni = 0 with NULL is the empty array.
    assert_eq!(
        unsafe { abi::get_event_indicators::<LuGreMover>(me.c(), null_mut(), 0) },
        OK
    );
    // Directional derivatives only of unknowns with respect to knowns.
    let mut out = [0.0];
    assert_eq!(
        me.directional(&[P::DerV.vr()], &[P::Sigma0.vr()], &[1.0], &mut out),
        ERROR
    );
    assert_logged(&name, "is neither an input nor a continuous state");
    assert_eq!(
        me.directional(&[P::U.vr()], &[P::X.vr()], &[1.0], &mut out),
        ERROR
    );
    assert_logged(&name, "is neither an output nor a state derivative");
    assert_eq!(
        me.directional(&[P::DerV.vr()], &[P::Vel.vr()], &[f64::NAN], &mut out),
        ERROR
    );
    // A total mass of 0: no derivatives, with the reason.
    assert_eq!(me.0.set(&[P::MLoad.vr()], &[-1.0]), OK);
    assert_eq!(me.derivatives(&mut [0.0; 3]), ERROR);
    assert_logged(&name, "must be > 0 (check m_load)");
    // A model-exchange function in a co-simulation instance.
    let cs_name = unique_name("me-errors-cs");
    let cs = Raw::<LuGreMover>::started(&cs_name, &[], &[]);
    let mut dx = [0.0; 3];
    // SAFETY: a live instance; dx has 3 writable elements.
    let s = unsafe { abi::get_derivatives::<LuGreMover>(cs.c, dx.as_mut_ptr(), 3) };
    assert_eq!(s, ERROR);
    assert_logged(
        &cs_name,
        "fmi2GetDerivatives is not a model exchange function: this instance was instantiated for co-simulation",
    );
    let mut out = [0.0];
    // SAFETY: a live instance; one-element arrays.
    let s = unsafe {
        abi::get_directional_derivative::<LuGreMover>(
            cs.c,
            (&P::A.vr(), 1),
            (&P::U.vr(), 1),
            &1.0,
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, ERROR);
    assert_logged(&cs_name, "providesDirectionalDerivative of <CoSimulation>");
}

/// FMU state in model exchange: a state saved in continuous-time mode restores the states,
/// the time's stretch and the mode, also serialized into a fresh instance; a co-simulation
/// instance refuses it.
#[test]
fn fmu_state_round_trips_in_model_exchange() {
    let me = Me::initialized(&unique_name("me-state"), &[]);
    me.event_iteration();
    assert_eq!(me.set_time(10.0), OK);
    assert_eq!(me.enter_event_mode(), OK);
    me.event_iteration();
    assert_eq!(me.set_time(10.5), OK);
    assert_eq!(me.set_states(&[0.4, 0.05, 4e-6]), OK);
    assert_eq!(me.0.set(&[P::U.vr()], &[1.7]), OK);
    let mut dx0 = [0.0; 3];
    assert_eq!(me.derivatives(&mut dx0), OK);
    let saved = me.0.get_state();
    assert_eq!(me.set_states(&[9.0, -1.0, 0.0]), OK);
    assert_eq!(me.enter_event_mode(), OK);
    assert_eq!(me.0.set_state(saved), OK);
    // Back in continuous-time mode (fmi2SetContinuousStates is allowed) at the saved point.
    let mut dx = [0.0; 3];
    assert_eq!(me.derivatives(&mut dx), OK);
    assert_eq!(dx, dx0);
    let bytes = me.0.serialize(saved);
    let fresh = Me::initialized(&unique_name("me-state-fresh"), &[]);
    let mut restored = null_mut();
    assert_eq!(fresh.0.deserialize(&bytes, &mut restored), OK);
    assert_eq!(fresh.0.set_state(restored), OK);
    let mut dx = [0.0; 3];
    assert_eq!(fresh.derivatives(&mut dx), OK);
    assert_eq!(dx, dx0, "the stretch after the 10 s load step came along");
    assert_eq!(fresh.set_states(&dx0), OK, "in continuous-time mode");
    let cs_name = unique_name("me-state-cs");
    let cs = Raw::<LuGreMover>::started(&cs_name, &[], &[]);
    let mut foreign = null_mut();
    assert_eq!(cs.deserialize(&bytes, &mut foreign), OK);
    assert_eq!(cs.set_state(foreign), ERROR);
    assert_logged(
        &cs_name,
        "the state is of a model exchange instance, this one is co-simulation",
    );
}

/// `<Derivatives>` and `<Outputs>` list exactly what moves them in model exchange: each state
/// and each input changed alone, in continuous-time mode, at points where no dependency hides
/// behind a zero (sliding, presliding, after a load step with an extra load); exactly the
/// derivatives and outputs whose dependencies name it change.
#[test]
fn derivative_and_output_dependencies_are_exact_in_model_exchange() {
    let md = fmu_plant::description();
    let knowns = [P::X, P::Vel, P::Z, P::U, P::MLoad].map(|v| v.vr());
    let unknowns: Vec<u32> = md
        .outputs()
        .map(|(vr, _)| vr)
        .chain(md.derivatives().map(|(vr, _, _)| vr))
        .collect();
    let me = Me::initialized(&unique_name("me-deps"), &[]);
    me.event_iteration();
    let points: [(f64, [f64; 5]); 3] = [
        (1.0, [0.3, 2e-3, 9e-6, 1.2, 0.0]),
        (4.0, [-0.1, -4e-4, -3e-6, -0.7, 0.5]),
        (12.0, [1.0, 0.2, 1.1e-5, 2.1, 0.25]),
    ];
    let read = |k: &[f64; 5]| -> Vec<f64> {
        assert_eq!(me.set_states(&k[..3]), OK);
        assert_eq!(me.0.set(&[P::U.vr(), P::MLoad.vr()], &k[3..]), OK);
        let mut out = vec![0.0; unknowns.len()];
        assert_eq!(me.0.get(&unknowns, &mut out), OK);
        out
    };
    for (t, k) in points {
        if t > 10.0 {
            assert_eq!(me.set_time(10.0), OK);
            assert_eq!(me.enter_event_mode(), OK);
            me.event_iteration();
        }
        assert_eq!(me.set_time(t), OK);
        let base = read(&k);
        for (j, &known) in knowns.iter().enumerate() {
            let mut moved = k;
            moved[j] += 1e-3 * k[j].abs().max(1e-4);
            let after = read(&moved);
            for (i, &vr) in unknowns.iter().enumerate() {
                let var = &md.variables[vr as usize];
                let declared = md.output_dependencies(var).iter().any(|d| d.0 == known + 1);
                let changed = after[i] != base[i];
                assert_eq!(
                    changed, declared,
                    "{} against {} at t = {t}: changed {changed}, declared {declared}",
                    var.name, md.variables[known as usize].name
                );
            }
        }
    }
}
