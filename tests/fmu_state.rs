//! FMU state of both FMUs, through the functions their cdylibs export: exact rollback, exact
//! restore in a fresh instance from serialized bytes, and refusal of bad buffers.

mod common;

use common::raw::*;
use common::{assert_logged, unique_name};
use fmu_controller::AdaptiveController;
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;
use std::ptr::null_mut;

const H: f64 = 1e-3;

/// The closed loop in-process; each step returns every output of both FMUs.
struct Loop {
    plant: Raw<LuGreMover>,
    ctrl: Raw<AdaptiveController>,
}

impl Loop {
    fn new(tag: &str) -> Loop {
        Loop {
            plant: Raw::started(&unique_name(&format!("{tag}-plant")), &[], &[]),
            ctrl: Raw::started(&unique_name(&format!("{tag}-ctrl")), &[], &[]),
        }
    }

    /// One Gauss-Seidel communication step from t_k = k H; the outputs at t_k.
    fn step(&mut self, k: usize) -> Vec<f64> {
        loop_step(&mut self.plant, &mut self.ctrl, k, H).to_vec()
    }

    fn run(&mut self, from: usize, to: usize) -> Vec<Vec<f64>> {
        (from..to).map(|k| self.step(k)).collect()
    }
}

#[test]
fn rollback_reruns_bit_identically() {
    // Across the 10 s load step, so the plant's mass and the estimators are all in play.
    let (n, m) = (9_500, 10_500);
    let mut lp = Loop::new("rollback");
    lp.run(0, n);
    let (mut sp, mut sc) = (lp.plant.get_state(), lp.ctrl.get_state());
    let first = lp.run(n, m);
    assert_eq!(lp.plant.set_state(sp), OK);
    assert_eq!(lp.ctrl.set_state(sc), OK);
    let second = lp.run(n, m);
    assert!(first == second, "outputs after rollback differ");
    // Rolling back again to the same saved state still works, and freeing clears the pointer.
    assert_eq!(lp.plant.set_state(sp), OK);
    assert_eq!(lp.plant.free_state(&mut sp), OK);
    assert!(sp.is_null());
    assert_eq!(lp.ctrl.free_state(&mut sc), OK);
    println!(
        "rolled back {} steps of both FMUs: {} outputs bit-identical",
        m - n,
        first.len() * first[0].len()
    );
}

#[test]
fn a_serialized_state_restores_into_a_fresh_instance() {
    let (n, m) = (4_000, 5_000);
    let mut lp = Loop::new("ser");
    lp.run(0, n);
    let (sp, sc) = (lp.plant.get_state(), lp.ctrl.get_state());
    let (bp, bc) = (lp.plant.serialize(sp), lp.ctrl.serialize(sc));
    let first = lp.run(n, m);

    // A new pair of instances, never initialized: the state carries everything.
    let mut fresh = Loop {
        plant: Raw::new(&unique_name("fresh-plant")),
        ctrl: Raw::new(&unique_name("fresh-ctrl")),
    };
    let (mut fp, mut fc) = (null_mut(), null_mut());
    assert_eq!(fresh.plant.deserialize(&bp, &mut fp), OK);
    assert_eq!(fresh.ctrl.deserialize(&bc, &mut fc), OK);
    assert_eq!(fresh.plant.set_state(fp), OK);
    assert_eq!(fresh.ctrl.set_state(fc), OK);
    let second = fresh.run(n, m);
    assert!(
        first == second,
        "outputs from the deserialized state differ"
    );
    println!(
        "plant state {} bytes, controller state {} bytes",
        bp.len(),
        bc.len()
    );
}

#[test]
fn bad_buffers_are_refused_with_the_reason() {
    let plant = Raw::<LuGreMover>::started(&unique_name("bad-plant"), &[], &[]);
    let ctrl = Raw::<AdaptiveController>::started(&unique_name("bad-ctrl"), &[], &[]);
    let good = plant.serialize(plant.get_state());
    let mut s = null_mut();
    let mut corrupt = good.clone();
    corrupt[good.len() / 2] ^= 0x10;
    assert_eq!(plant.deserialize(&corrupt, &mut s), ERROR);
    assert_logged(&plant.name, "checksum mismatch");
    assert_eq!(plant.deserialize(&good[..good.len() - 9], &mut s), ERROR);
    assert_logged(&plant.name, "fmi2DeSerializeFMUstate: refused");
    assert_eq!(plant.deserialize(&good[..5], &mut s), ERROR);
    assert_logged(&plant.name, "too short");
    assert_eq!(plant.deserialize(&[], &mut s), ERROR);
    let mut wrong_magic = good.clone();
    wrong_magic[0] = b'X';
    assert_eq!(plant.deserialize(&wrong_magic, &mut s), ERROR);
    assert_logged(&plant.name, "wrong magic");
    assert_eq!(ctrl.deserialize(&good, &mut s), ERROR);
    assert_logged(
        &ctrl.name,
        "the state is of model 'LuGreMover', not AdaptiveController",
    );
    assert!(s.is_null(), "no state was made from a refused buffer");
    // A plant state handed to the controller's SetFMUstate is refused too.
    let foreign = plant.get_state();
    assert_eq!(ctrl.set_state(foreign), ERROR);
    assert_logged(&ctrl.name, "not a state of this model");
    assert_eq!(ctrl.set_state(null_mut()), ERROR);
}

#[test]
fn restoring_a_state_from_before_a_discard_lets_the_master_retry() {
    let plant =
        Raw::<LuGreMover>::started(&unique_name("retry"), &[], &[(P::MaxSubsteps.vr(), 20)]);
    assert_eq!(plant.set(&[P::U.vr()], &[3.0]), OK);
    let saved = plant.get_state();
    assert_eq!(plant.step(0.0, 5.0), DISCARD);
    assert_eq!(plant.step(0.0, 1e-3), ERROR, "StepFailed refuses doStep");
    assert_eq!(plant.set_state(saved), OK);
    assert_eq!(
        plant.step(0.0, 1e-3),
        OK,
        "a smaller step after the rollback"
    );
}

#[test]
fn case_vi_outputs_after_a_step_survive_a_serialized_state() {
    use fmu_controller::variables::ControllerVar as C;
    // Jacobi's pattern: inputs set, a step, then the outputs read before new inputs arrive,
    // which case VI answers from the end of the step (its start and inputs are in the state).
    let start = || {
        let name = unique_name("vi-after-step");
        Raw::<AdaptiveController>::started(&name, &[], &[(C::Case.vr(), 6)])
    };
    let xva = [C::X.vr(), C::Vel.vr(), C::A.vr()];
    let outputs = controller_outputs();
    let ctrl = start();
    for k in 0..200 {
        let t = k as f64 * H;
        let x = 0.02 * t.sin();
        assert_eq!(ctrl.set(&xva, &[x, 0.02 * t.cos(), -x]), OK);
        assert_eq!(ctrl.step(t, H), OK);
    }
    let mut before = [0.0; 9];
    let bytes = ctrl.serialize(ctrl.get_state());
    assert_eq!(ctrl.get(&outputs, &mut before), OK);
    let fresh = Raw::<AdaptiveController>::new(&unique_name("vi-after-step-fresh"));
    let mut s = null_mut();
    assert_eq!(fresh.deserialize(&bytes, &mut s), OK);
    assert_eq!(fresh.set_state(s), OK);
    let mut after = [0.0; 9];
    assert_eq!(fresh.get(&outputs, &mut after), OK);
    assert_eq!(before, after);
    // New inputs, the same in both: both answer with them again.
    for c in [&ctrl, &fresh] {
        assert_eq!(c.set(&xva, &[0.01, 0.02, 0.0]), OK);
    }
    assert_eq!(ctrl.get(&outputs, &mut before), OK);
    assert_eq!(fresh.get(&outputs, &mut after), OK);
    assert_eq!(before, after);
}
