//! The plain-Rust closed loop run by the one master through its `Slave` adapters gives, bit for
//! bit, what the models give when the Gauss-Seidel exchange is written out by hand on them (the
//! loop the harness had before the adapters).

use fmu_controller::controller::{Controller, ControllerInputs};
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_plant::model::{Plant, PlantParams};
use lugre_perf::plain_loop::{LoopStep, plain_loop};

/// The exchange written out on the models: x, v -> controller, u -> plant, a -> controller,
/// then both steps; the step's wall time left at 0.
fn by_hand(case: ControlCase, h: f64, t_end: f64) -> Vec<LoopStep> {
    let mut plant = Plant::new(PlantParams::default(), 0.0, 0.0).unwrap();
    let mut ctrl = Controller::new(ControllerParams {
        case,
        ..Default::default()
    })
    .unwrap();
    let n = (t_end / h).round() as usize;
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            let dt = (k + 1) as f64 * h - t;
            let y = plant.state();
            let mut inputs = ControllerInputs {
                x: y[0],
                v: y[1],
                ..Default::default()
            };
            let u = ctrl.outputs(t, &inputs).u;
            inputs.a = plant.outputs(t, u, 0.0).a;
            let pr = plant.step(t, dt, u, 0.0).unwrap();
            let cr = ctrl.step(t, dt, &inputs, u).unwrap();
            LoopStep {
                inputs,
                u,
                v_end: plant.state()[1],
                plant_substeps: pr.substeps(),
                controller_substeps: cr.stats.steps(),
                step_ns: 0,
            }
        })
        .collect()
}

#[test]
fn the_master_over_the_adapters_is_the_loop_written_by_hand() {
    // Case I sticks and reverses, case V estimates the mass; 12 s cross the first load step.
    for case in [ControlCase::Pid, ControlCase::MassEstimator] {
        let expected = by_hand(case, 1e-3, 12.0);
        let got = plain_loop(case, 1e-3, 12.0).unwrap();
        assert_eq!(got.len(), expected.len(), "case {case}");
        for (k, (g, e)) in got.iter().zip(&expected).enumerate() {
            let g = LoopStep { step_ns: 0, ..*g };
            // Bit for bit (PartialEq on f64 would let -0.0 equal 0.0).
            let bits =
                |s: &LoopStep| [s.inputs.x, s.inputs.v, s.inputs.a, s.u, s.v_end].map(f64::to_bits);
            assert_eq!(bits(&g), bits(e), "case {case}, step {k}");
            assert_eq!(g, *e, "case {case}, step {k}");
        }
    }
}
