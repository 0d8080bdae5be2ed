//! Fixed-cost stepping of the plant: exactly N RODAS4 steps per communication step, one more
//! when a load step falls inside it, none rejected, whatever the motion; close to the
//! error-controlled solution; refused parameters named.

use fmu_plant::model::{MAX_FIXED_SUBSTEPS, Plant, PlantParams};
use ode::Stepping;

fn fixed(n: u32) -> PlantParams {
    PlantParams {
        stepping: Stepping::Fixed { substeps: n },
        ..PlantParams::default()
    }
}

/// The thrust of a push-and-reverse profile: break-away, sliding both ways, sticking at the
/// reversals, across both load steps (10 s and 20 s).
fn thrust(t: f64) -> f64 {
    4.0 * (1.5 * t).sin()
}

#[test]
fn every_step_costs_n_steps_and_a_load_step_one_more() {
    for n in [1, 2, 4] {
        let mut plant = Plant::new(fixed(n), 0.0, 0.0).unwrap();
        let h = 1e-3;
        let mut with_event = 0;
        for k in 0..25_000 {
            let t = k as f64 * h;
            // Off the grid of communication points, so that each load step falls inside a step.
            let t = t + 0.3e-3;
            let r = plant.step(t, h, thrust(t), 0.0).unwrap();
            assert_eq!(r.stats.rejected, 0);
            assert_eq!(r.substeps(), n + r.load_events, "t = {t}");
            with_event += r.load_events;
        }
        assert_eq!(with_event, 2, "both load steps inside a step");
    }
}

/// max |x - x_adaptive| and max |v - v_adaptive| over 25 s of the push-and-reverse profile.
fn deviation(n: u32) -> (f64, f64) {
    let h = 1e-3;
    let mut a = Plant::new(PlantParams::default(), 0.0, 0.0).unwrap();
    let mut f = Plant::new(fixed(n), 0.0, 0.0).unwrap();
    let (mut dx, mut dv) = (0.0f64, 0.0f64);
    for k in 0..25_000 {
        let t = k as f64 * h;
        a.step(t, h, thrust(t), 0.0).unwrap();
        f.step(t, h, thrust(t), 0.0).unwrap();
        let (ya, yf) = (a.state(), f.state());
        dx = dx.max((ya[0] - yf[0]).abs());
        dv = dv.max((ya[1] - yf[1]).abs());
    }
    (dx, dv)
}

#[test]
fn converges_to_the_error_controlled_solution() {
    // At h = 1 ms the bristle transients are far below the step; L-stability damps them, and
    // the error left shrinks with N (open loop, where break-away amplifies any error).
    let d: Vec<(f64, f64)> = [1, 2, 4].map(deviation).to_vec();
    eprintln!("N = 1, 2, 4: (max |dx| m, max |dv| m/s) = {d:?}");
    assert!(d[0].0 > d[1].0 && d[1].0 > d[2].0, "{d:?}");
    assert!(d[1].0 < 1e-5 && d[1].1 < 1e-3, "{d:?}");
}

#[test]
fn deterministic_and_independent_of_the_carried_step_size() {
    // Nothing is carried: a restored state steps to the same bits.
    let mut p = Plant::new(fixed(2), 0.0, 0.0).unwrap();
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        p.step(t, 1e-3, thrust(t), 0.0).unwrap();
    }
    let saved = p.dynamic_state();
    assert!(saved[3].is_nan(), "no step-size memory in fixed mode");
    let mut q = Plant::new(fixed(2), 0.0, 0.0).unwrap();
    q.restore_dynamic_state(saved).unwrap();
    p.step(3.0, 1e-3, 1.0, 0.0).unwrap();
    q.step(3.0, 1e-3, 1.0, 0.0).unwrap();
    assert_eq!(p.state(), q.state());
}

#[test]
fn substeps_out_of_range_are_refused_by_name() {
    for n in [0, MAX_FIXED_SUBSTEPS + 1] {
        let e = Plant::new(fixed(n), 0.0, 0.0).unwrap_err();
        assert!(e.contains(&format!("fixed_substeps = {n}")), "{e}");
    }
}
