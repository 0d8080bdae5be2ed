//! Case VI stepped as the FMU steps it, with inputs no bench would send.

use crate::controller::Controller;
use crate::interface::ControllerInputs;
use crate::params::{ControlCase, ControllerParams};

fn case_vi() -> Controller {
    Controller::new(ControllerParams {
        case: ControlCase::MassFrictionEstimator,
        ..ControllerParams::default()
    })
    .unwrap()
}

/// Steps `c` from 0 to `t_end` at `h` with the inputs `inputs(k)`; returns the largest number of
/// integrator steps one doStep took and their mean over the doSteps.
fn run(
    c: &mut Controller,
    h: f64,
    t_end: f64,
    inputs: impl Fn(usize) -> ControllerInputs,
) -> (u32, f64) {
    let (mut worst, mut total, n) = (0, 0u64, (t_end / h).round() as usize);
    for k in 0..n {
        let (t, i) = (k as f64 * h, inputs(k));
        let u = c.outputs(t, &i).u;
        let report = c
            .step(t, h, &i, u)
            .unwrap_or_else(|e| panic!("h = {h}: {e}"));
        worst = worst.max(report.stats.steps());
        total += u64::from(report.stats.steps());
    }
    (worst, total as f64 / n as f64)
}

#[test]
fn zero_inputs_never_exhaust_the_integrator() {
    // The mover "stuck" at x = 0 while xd runs: z_hat sits at its bound for the whole run. Before
    // the projected row was zeroed this took 91 integrator steps per 1 ms doStep and hit the
    // limit of 100 000 in one doStep at t = 9.265 s; now one step does (after the first).
    for (h, t_end, mean) in [
        (1e-5, 1.0, 1.01),
        (1e-3, 30.0, 1.01),
        (1e-2, 30.0, 1.2),
        (1.0, 100.0, 30.0),
    ] {
        let mut c = case_vi();
        let (worst, m) = run(&mut c, h, t_end, |_| ControllerInputs::default());
        eprintln!("zero inputs, h = {h}: {m:.3} integrator steps per doStep, at most {worst}");
        assert!(
            m <= mean && worst <= 100,
            "h = {h}: {m} per doStep, {worst} in one"
        );
        let z_max = crate::protection::z_hat_bound(c.params());
        assert_eq!(c.case_vi().unwrap().states()[crate::case_vi::Z_HAT], z_max);
    }
}

/// A reproducible uniform number in [-1, 1) for step `k` (a hash: no state to carry).
fn uniform(k: usize, lane: u64) -> f64 {
    let mut s = (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ lane.wrapping_mul(0xD1B5_4A32_D192_ED03);
    s ^= s >> 31;
    s = s.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    s ^= s >> 29;
    (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[test]
fn noise_and_random_walks_never_exhaust_the_integrator() {
    let noise = |k: usize| ControllerInputs {
        x: uniform(k, 1),
        v: 0.3 * uniform(k, 2),
        a: uniform(k, 3),
        ..Default::default()
    };
    // A random walk of x, v, a: the sum of the increments up to step k.
    let walk = |k: usize| {
        let sum = |lane, scale: f64| (0..=k).map(|j| scale * uniform(j, lane)).sum::<f64>();
        ControllerInputs {
            x: sum(1, 0.01),
            v: sum(2, 0.01),
            a: sum(3, 0.1),
            ..Default::default()
        }
    };
    for (h, t_end) in [(1e-5, 0.2), (1e-2, 10.0), (1.0, 100.0)] {
        let (worst, m) = run(&mut case_vi(), h, t_end, noise);
        eprintln!("noise, h = {h}: {m:.2} integrator steps per doStep, at most {worst}");
        assert!(worst <= 2_000, "h = {h}: {worst}");
    }
    for (h, t_end) in [(1e-5, 0.05), (1e-4, 0.5), (1e-3, 2.0)] {
        let (worst, m) = run(&mut case_vi(), h, t_end, walk);
        eprintln!("random walk, h = {h}: {m:.2} integrator steps per doStep, at most {worst}");
        assert!(worst <= 2_000, "h = {h}: {worst}");
    }
}
