//! `Controller::outputs` and `Controller::step` must not touch the heap (they run inside doStep).
//! A counting global allocator (test-support's, installed in this test binary only) counts the
//! allocations this thread makes inside the calls under test.

mod common;

use fmu_controller::controller::{Controller, ControllerInputs};
use fmu_controller::params::{
    ControlCase, ControllerParams, MassRegressor, MeasurementHold, Projection,
};
use test_support::alloc::counted;

#[global_allocator]
static ALLOC: test_support::alloc::Counting = test_support::alloc::Counting;

/// Counts allocations inside `f` only, so the test's own plant and bookkeeping are not counted.
fn count(total: &mut u64, f: impl FnOnce()) {
    *total += counted(f).1;
}

#[test]
fn outputs_and_step_do_not_allocate() {
    let projection = Projection {
        enabled: true,
        min: 0.2,
        max: 5.0,
    };
    let mut configs = Vec::new();
    for case in ControlCase::ALL {
        configs.push(ControllerParams {
            case,
            ..ControllerParams::default()
        });
        configs.push(ControllerParams {
            case,
            mass_regressor: MassRegressor::ControlInput,
            measurement_hold: MeasurementHold::Held,
            z_m_includes_sigma2: true,
            theta1_projection: projection,
            theta2_projection: projection,
            ..ControllerParams::default()
        });
        configs.push(ControllerParams {
            case,
            stepping: ode::Stepping::Fixed { substeps: 2 },
            ..ControllerParams::default()
        });
    }
    for params in configs {
        let label = format!("{:?}", params.case);
        let mut c = Controller::new(params).unwrap();
        let mut plant = common::Plant::new();
        let mut n = 0;
        let h = 1e-3;
        for k in 0..300 {
            let t = k as f64 * h;
            let mut inputs = ControllerInputs {
                x: plant.y[0],
                v: plant.y[1],
                ..Default::default()
            };
            let mut u = 0.0;
            count(&mut n, || u = c.outputs(t, &inputs).u);
            inputs.a = plant.accel(1.0, u);
            let mut ok = false;
            count(&mut n, || ok = c.step(t, h, &inputs, u).is_ok());
            assert!(ok, "{label} at t = {t}");
            plant.step(t, h, 1.0, u);
        }
        // The error paths must not allocate either: a refused step and a failed integration.
        let bad = ControllerInputs {
            x: f64::NAN,
            ..Default::default()
        };
        let mut errors = 0;
        count(&mut n, || {
            errors += c.step(0.3, h, &bad, 0.0).is_err() as u32;
            errors += c
                .step(0.3, -1.0, &ControllerInputs::default(), 0.0)
                .is_err() as u32;
        });
        assert_eq!(errors, 2);
        assert_eq!(n, 0, "{label}: {n} allocations in outputs/step");
    }
    let mut c = Controller::new(ControllerParams {
        max_substeps: 2,
        ..ControllerParams::default()
    })
    .unwrap();
    let inputs = ControllerInputs {
        v: 0.3,
        ..Default::default()
    };
    let mut failed = false;
    let (_, n) = counted(|| failed = c.step(0.0, 10.0, &inputs, 1.0).is_err());
    assert!(failed);
    assert_eq!(n, 0, "{n} allocations on the TooManySteps path");
    // The counter works: a Vec allocates.
    assert!(counted(|| drop(std::hint::black_box(vec![1u8; 16]))).1 >= 1);
}
