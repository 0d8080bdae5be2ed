//! `Plant::step` and `Plant::outputs` run in the FMU's doStep / getReal, possibly on a
//! real-time thread: they must not touch the heap. A counting global allocator (in its own
//! test binary) checks that, over steps that cross both load steps, slide, reverse and stick.

use fmu_plant::model::{Plant, PlantParams};
use test_support::alloc::allocations;

#[global_allocator]
static ALLOC: test_support::alloc::Counting = test_support::alloc::Counting;

#[test]
fn step_and_outputs_do_not_allocate() {
    let mut plant = Plant::new(PlantParams::default(), 0.0, 0.0).expect("valid defaults");
    let mut tight = Plant::new(
        PlantParams {
            max_substeps: 2,
            ..PlantParams::default()
        },
        0.0,
        0.0,
    )
    .expect("valid");
    let h = 1e-2;
    let before = allocations();
    let mut substeps = 0u64;
    let mut sum = 0.0;
    for k in 0..2500 {
        let t = k as f64 * h;
        let u = 5.0 * (0.5 * std::f64::consts::PI * t).sin();
        let report = plant.step(t, h, u, 0.0).expect("steps");
        substeps += u64::from(report.substeps());
        let o = plant.outputs(t + h, u, 0.0);
        sum += o.x + o.a + o.friction + o.theta;
    }
    // The error paths too (the error values are plain data).
    let e1 = tight.step(0.0, 5.0, 4.0, 0.0).is_err();
    let e2 = plant.step(25.0, 1e-2, f64::NAN, 0.0).is_err();
    let e3 = plant.step(25.0, 1e-2, 1.0, -10.0).is_err();
    let after = allocations();
    assert!(e1 && e2 && e3);
    assert!(sum.is_finite() && substeps > 2500);
    assert_eq!(after - before, 0, "allocated {} times", after - before);
    // The counter itself works.
    let v = std::hint::black_box(vec![0u8; 8]);
    assert!(allocations() > after && v.len() == 8);
}
