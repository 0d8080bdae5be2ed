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
        let mut y = sys.states();
        let mut next_event = {
            sys.exchange();
            let next = [plant.event_iteration(), ctrl.event_iteration()];
            next.into_iter().flatten().reduce(f64::min)
        };
        y = sys.states();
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
