//! Fixed-cost stepping of the controller: exactly N RODAS4 steps per communication step in every
//! case (one more when case VI's calibration ends inside a step), none rejected; close to the
//! error-controlled loop.

mod common;

use fmu_controller::controller::{Controller, ControllerInputs};
use fmu_controller::params::{ControlCase, ControllerParams};
use ode::Stepping;

fn params(case: ControlCase, stepping: Stepping) -> ControllerParams {
    ControllerParams {
        case,
        stepping,
        ..ControllerParams::default()
    }
}

/// Runs the loop with the test plant for `t_end` at step `h` (communication points offset by
/// `offset`); returns the substeps of every step and the final u.
fn run(p: ControllerParams, h: f64, t_end: f64, offset: f64) -> (Vec<u32>, f64) {
    let fixed = p.stepping != Stepping::Adaptive;
    let mut c = Controller::new(p).unwrap();
    let mut plant = common::Plant::new();
    let mut substeps = Vec::new();
    let mut u = 0.0;
    for k in 0..(t_end / h).round() as usize {
        let t = offset + k as f64 * h;
        let mut inputs = ControllerInputs {
            x: plant.y[0],
            v: plant.y[1],
            ..Default::default()
        };
        u = c.outputs(t, &inputs).u;
        inputs.a = plant.accel(1.0, u);
        let r = c.step(t, h, &inputs, u).unwrap();
        assert!(!fixed || r.stats.rejected == 0, "rejected a fixed step");
        substeps.push(r.stats.steps());
        plant.step(t, h, 1.0, u);
    }
    (substeps, u)
}

#[test]
fn every_step_costs_n_steps_in_every_case() {
    for case in ControlCase::ALL {
        for n in [1, 2, 4] {
            // Off the grid, so that case VI's calibration end (5 s) falls inside one step.
            let (steps, _) = run(
                params(case, Stepping::Fixed { substeps: n }),
                1e-3,
                6.0,
                0.4e-3,
            );
            let extra = usize::from(case == ControlCase::MassFrictionEstimator);
            let more = steps.iter().filter(|&&s| s == n + 1).count();
            assert_eq!(more, extra, "case {case}, N = {n}");
            assert!(steps.iter().all(|&s| s == n || s == n + 1), "case {case}");
        }
    }
}

#[test]
fn close_to_the_error_controlled_loop() {
    for case in ControlCase::ALL {
        let (_, ua) = run(params(case, Stepping::Adaptive), 1e-3, 3.0, 0.0);
        let (_, uf) = run(
            params(case, Stepping::Fixed { substeps: 2 }),
            1e-3,
            3.0,
            0.0,
        );
        assert!(
            (ua - uf).abs() < 1e-3 * ua.abs().max(0.1),
            "case {case}: {ua} vs {uf}"
        );
    }
}
