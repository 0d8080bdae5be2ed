//! The closed loop of both packaged FMUs with sensor noise on the measurements the controller is
//! given (issue 9): 1 um on x, 1 mm/s on v, 0.05 m/s^2 (1 % of the range) on a, white, sampled
//! at the 1 ms communication step, seeded. Every case must stay stable: the IRMS of the true
//! error x - xd at 30 s near the noiseless one, and the estimates inside their bounds.

mod common;

use common::fmu_path;
use fmu_controller::params::ControlCase;
use lugre_servo::master::closed_loop::{Setup, Summary, cosimulate};
use lugre_servo::master::importer::Fmu;
use lugre_servo::master::noise::MeasurementNoise;

/// IRMS(30 s) of each case without noise (target/paper/summary.csv).
const NOISELESS_IRMS30: [f64; 5] = [
    0.27340950596590957,
    0.10151439931686969,
    0.014076699589773345,
    0.009399961069688687,
    0.011220969370927404,
];

#[test]
fn every_case_stays_stable_with_sensor_noise() {
    let plant = Fmu::load(&fmu_path("LuGreMover")).unwrap();
    let controller = Fmu::load(&fmu_path("AdaptiveController")).unwrap();
    println!(
        "| case | IRMS 30 s, noise [m] | without noise [m] | theta1_hat | theta2_hat | M_hat [kg] |"
    );
    println!("|---|---|---|---|---|---|");
    for (i, case) in ControlCase::PAPER.into_iter().enumerate() {
        let setup = Setup {
            noise: Some(MeasurementNoise::sensor(9 + i as u64)),
            ..Setup::paper(case, 1e-3)
        };
        let trace = cosimulate(&plant, &controller, &setup, &mut |_| {}).unwrap();
        let irms = trace.tracking_rms_until(30.0);
        let s = Summary::of(&trace);
        println!(
            "| {} | {:.5} | {:.5} | {:.4} | {:.4} | {:.4} |",
            case.roman(),
            irms,
            NOISELESS_IRMS30[i],
            s.theta1_hat_final,
            s.theta2_hat_final,
            s.m_hat_final
        );
        assert_eq!(
            trace.rows.len(),
            30_001,
            "case {}: ran to 30 s",
            case.roman()
        );
        // Stable: the true tracking error stays near the noiseless loop's.
        assert!(
            (irms / NOISELESS_IRMS30[i] - 1.0).abs() < 0.05,
            "case {}: IRMS {irms} against {}",
            case.roman(),
            NOISELESS_IRMS30[i]
        );
        let max_e = trace
            .column("x")
            .zip(trace.column("xd"))
            .fold(0.0f64, |m, (x, xd)| m.max((x - xd).abs()));
        assert!(max_e < 0.6, "case {}: max |x - xd| = {max_e}", case.roman());
        for y in [s.theta1_hat_final, s.theta2_hat_final, s.m_hat_final] {
            assert!((0.1..=10.0).contains(&y), "case {}: {s:?}", case.roman());
        }
    }
}
