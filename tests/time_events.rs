//! Load steps on communication points are robust to how a master computes its time: the closed
//! loop of the paper's case V (load steps at 10 s and 20 s, both on communication points of
//! h = 1 ms) co-simulated from the packaged FMUs by a master that computes t_k = k h and by one
//! that accumulates t += h (which arrives at 9.999999999999897 at step 10000) gives the same trace.
//!
//! Before the tolerance of `model_description::time_reached`, the accumulating master saw the
//! first load step one step late: x differed by 1.3e-5 m and u by 0.059 N.
//!
//! What remains is not the events: the two masters' steps differ in length by ulps
//! ((k+1) h - k h is not h), and at the default rtol = 1e-7 the integrators' error control turns
//! that into differences at its own tolerance (u to 2e-6 N after the first load step); with
//! rtol = 1e-10 those vanish, and what is left is the accumulated clock's drift from k h (up to
//! 1.4e-12 s at 30 s) times the rates of the signals: 1e-11 m in x, v, and below 1e-8 N in the
//! stiff friction force (1e5 N/m times the bristles' rate).

mod common;

use fmu_controller::params::ControlCase;
use lugre_servo::master::Clock;
use lugre_servo::master::closed_loop::{COLUMNS, Setup, Trace, col, cosimulate_clocked};
use lugre_servo::master::importer::{Fmu, Value};

fn trace(clock: Clock, rtol: Option<f64>) -> Trace {
    let plant = Fmu::load(&common::fmu_path("LuGreMover")).expect("plant");
    let ctrl = Fmu::load(&common::fmu_path("AdaptiveController")).expect("controller");
    let mut setup = Setup::paper(ControlCase::MassEstimator, 1e-3);
    if let Some(r) = rtol {
        setup.plant.push(("rtol".into(), Value::Real(r)));
        setup.controller.push(("rtol".into(), Value::Real(r)));
    }
    let trace = cosimulate_clocked(&plant, &ctrl, &setup, clock, &mut |_| {}).expect("co-sim");
    assert_eq!(trace.rows.len(), 30_001);
    trace
}

/// max |a - b| of column `name` over the rows `rows`.
fn max_diff(a: &Trace, b: &Trace, name: &str, rows: std::ops::Range<usize>) -> f64 {
    let c = col(name);
    rows.map(|k| (a.rows[k][c] - b.rows[k][c]).abs())
        .fold(0.0, f64::max)
}

fn both(rtol: Option<f64>) -> (Trace, Trace) {
    let (product, summed) = (trace(Clock::Product, rtol), trace(Clock::Accumulated, rtol));
    // The accumulating master really is off k h where the load steps sit.
    let t_10 = summed.rows[10_000][0];
    assert!(t_10 < 10.0 && 10.0 - t_10 < 1e-12, "t_10000 = {t_10:?}");
    // The mass steps at the same point for both, at every point.
    let m = col("M");
    for (k, (p, s)) in product.rows.iter().zip(&summed.rows).enumerate() {
        assert_eq!(p[m], s[m], "M at step {k}");
    }
    assert_eq!(
        (product.rows[9_999][m], product.rows[10_000][m]),
        (1.0, 2.0)
    );
    assert_eq!(
        (product.rows[19_999][m], product.rows[20_000][m]),
        (2.0, 3.0)
    );
    for name in ["x", "v", "u", "F"] {
        eprintln!(
            "rtol {rtol:?}: max |{name}(k h) - {name}(t += h)| = {:e}",
            max_diff(&product, &summed, name, 0..30_001)
        );
    }
    (product, summed)
}

#[test]
fn summed_and_multiplied_points_agree_at_the_default_tolerance() {
    let (product, summed) = both(None);
    // Through the first load step and 100 steps beyond, every signal to 1e-9.
    for name in &COLUMNS[1..] {
        let d = max_diff(&product, &summed, name, 0..10_100);
        assert!(d <= 1e-9, "{name} differs by {d:e} up to step 10100");
    }
    // The position over the whole run.
    let d = max_diff(&product, &summed, "x", 0..30_001);
    assert!(d <= 1e-9, "x differs by {d:e}");
}

#[test]
fn summed_and_multiplied_points_agree_with_tight_integrators() {
    let (product, summed) = both(Some(1e-10));
    let forces = ["u", "F", "F_hat", "F_err", "a"];
    for name in &COLUMNS[1..] {
        let d = max_diff(&product, &summed, name, 0..30_001);
        let bound = if forces.contains(name) { 1e-8 } else { 1e-9 };
        assert!(d <= bound, "{name} differs by {d:e} (bound {bound:e})");
    }
}
