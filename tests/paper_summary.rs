//! The paper's scenario with the protected adaptation on (issue 9): none of it binds, so the
//! summary of every case is today's within 1e-9 relative (target/paper/summary.csv before the
//! protection); and the printed regressor phi = u, which failed at t = 29.8 s without the
//! projection, now runs to 30 s.

mod common;

use common::fmu_path;
use fmu_controller::params::ControlCase;
use lugre_servo::master::closed_loop::{Setup, Summary, cosimulate};
use lugre_servo::master::importer::{Fmu, Value};

/// summary.csv of `cargo run --release -- paper` before the protection, cases I-V, in the order
/// of [`Summary::COLUMNS`].
const BEFORE: [[f64; 8]; 5] = [
    [
        0.14260166425896795,
        0.20864016868191393,
        0.27340950596590957,
        0.5010886768557329,
        1.0,
        1.0,
        1.0,
        2.000926654832486,
    ],
    [
        3.576391895255041e-6,
        0.05656441815232854,
        0.10151439931686969,
        0.2004667258118834,
        1.0,
        1.0,
        1.0,
        0.717446277709792,
    ],
    [
        0.011096306758524787,
        0.014414682235533634,
        0.014076699589773345,
        0.03772924917134146,
        1.0,
        0.31713989290276684,
        1.0,
        0.19328044259590219,
    ],
    [
        0.009681370147255038,
        0.010881073439724156,
        0.009399961069688687,
        0.03327194300108505,
        2.9842671508782117,
        0.3350906435121666,
        1.0,
        0.150594168258225,
    ],
    [
        0.010806630025533054,
        0.012358295981146215,
        0.011220969370927404,
        0.03280812015548973,
        1.7747078731007584,
        0.3152374571346462,
        0.5634730172537108,
        0.14984670461268146,
    ],
];

fn fmus() -> (Fmu, Fmu) {
    (
        Fmu::load(&fmu_path("LuGreMover")).unwrap(),
        Fmu::load(&fmu_path("AdaptiveController")).unwrap(),
    )
}

#[test]
fn the_protection_does_not_bind_on_the_paper_scenario() {
    let (plant, controller) = fmus();
    for (i, case) in ControlCase::PAPER.into_iter().enumerate() {
        let trace =
            cosimulate(&plant, &controller, &Setup::paper(case, 1e-3), &mut |_| {}).unwrap();
        let now = Summary::of(&trace).values();
        for (k, (a, b)) in now.iter().zip(BEFORE[i]).enumerate() {
            let rel = (a - b).abs() / b.abs();
            assert!(
                rel <= 1e-9,
                "case {} {}: {a} against {b} ({rel:.1e} relative)",
                case.roman(),
                Summary::COLUMNS[k]
            );
        }
    }
}

#[test]
fn the_printed_regressor_runs_to_30_s_with_projection() {
    let (plant, controller) = fmus();
    let mut setup = Setup::paper(ControlCase::MassEstimator, 1e-3);
    // phi = u, as eq 28 is printed (item 2 of MassRegressor).
    setup
        .controller
        .push(("mass_regressor".into(), Value::Integer(2)));
    let trace = cosimulate(&plant, &controller, &setup, &mut |_| {}).unwrap();
    let s = Summary::of(&trace);
    let theta2: Vec<f64> = trace.column("theta2_hat").collect();
    let at_bound = theta2.iter().filter(|&&t| t <= 0.1 || t >= 10.0).count();
    println!(
        "phi = u, case V, 30 s: IRMS 10/20/30 s = {:.5} / {:.5} / {:.5} m, max |e| = {:.5} m, \
         M_hat = {:.4} kg, theta1_hat = {:.4}, theta2_hat = {:.4} (min {:.4}, max {:.4}; {} of \
         {} points on a bound), RMS(F - F_hat) = {:.4} N",
        s.irms10,
        s.irms20,
        s.irms30,
        s.max_abs_e,
        s.m_hat_final,
        s.theta1_hat_final,
        s.theta2_hat_final,
        theta2.iter().cloned().fold(f64::INFINITY, f64::min),
        theta2.iter().cloned().fold(0.0, f64::max),
        at_bound,
        theta2.len(),
        s.friction_err_rms
    );
    assert_eq!(trace.rows.len(), 30_001);
    assert!(s.irms30.is_finite() && s.irms30 < 0.05, "{s:?}");
    assert!((0.1..=10.0).contains(&s.m_hat_final), "{s:?}");
}
