//! Closed-loop smoke tests with a tiny LuGre plant of the tests' own (tests/common), on the
//! paper's scenario: Table 1, xd = 1 + sin(0.1 pi t + 1.5 pi), load 1 -> 2 -> 3 kg at 10 s, 20 s.

mod common;

use common::{Run, closed_loop};
use fmu_controller::params::{ControlCase, ControllerParams, MeasurementHold};

fn run(case: ControlCase, hold: MeasurementHold, h: f64, t_end: f64) -> Run {
    let params = ControllerParams {
        case,
        measurement_hold: hold,
        ..ControllerParams::default()
    };
    closed_loop(params, h, t_end)
}

#[test]
fn all_cases_track_the_paper_scenario_and_adaptation_finds_the_normal_force() {
    // The paper's five cases (VI has its own test, tests/case_vi.rs).
    let paper = &ControlCase::ALL[..5];
    let runs: Vec<Run> = paper
        .iter()
        .map(|&case| run(case, MeasurementHold::Extrapolated, 1e-3, 30.0))
        .collect();
    for (case, r) in paper.iter().zip(&runs) {
        eprintln!("{case}: {r:?}");
        assert!(r.rms_e.is_finite() && r.max_abs_u < 10.0, "{case}: {r:?}");
    }
    let rms: Vec<f64> = runs.iter().map(|r| r.rms_e).collect();
    // Compensation helps, adaptation helps more, scaling H(s) by an estimated mass helps again.
    // (Measured: I 0.273, II 0.102, III 0.0141, IV 0.0094, V 0.0112 m.)
    assert!(rms[0] > 2.0 * rms[1], "{rms:?}");
    assert!(rms[1] > 5.0 * rms[2], "{rms:?}");
    assert!(rms[2] > rms[3].max(rms[4]), "{rms:?}");
    // After the last load step theta = M(0)/M = 1/3; eq 17 finds it within 10% in III-V.
    for r in &runs[2..] {
        assert!((r.theta1_hat - 1.0 / 3.0).abs() < 0.1 / 3.0, "{r:?}");
    }
    // Case V's mass estimate moves toward 1/M = 1/3 but is slow (gamma2 phi^2 << 1 1/s).
    assert!(
        runs[4].theta2_hat < 0.75 && runs[4].theta2_hat > 1.0 / 3.0,
        "{:?}",
        runs[4]
    );
}

#[test]
fn sampled_loop_approaches_the_continuous_one() {
    // Over 12 s (one load change), the RMS error at h = 1 ms against h = 0.5 ms (which is itself
    // within 0.1% of h = 10 us).
    for case in [ControlCase::AdaptiveCompensator, ControlCase::MassEstimator] {
        let fine = run(case, MeasurementHold::Extrapolated, 5e-4, 12.0).rms_e;
        let coarse = run(case, MeasurementHold::Extrapolated, 1e-3, 12.0).rms_e;
        let held = run(case, MeasurementHold::Held, 1e-3, 12.0).rms_e;
        eprintln!("{case}: fine {fine}, 1 ms {coarse}, 1 ms held {held}");
        // Measured: within 0.2% when x, v are extrapolated; 14-19% low when they are held.
        assert!(
            (coarse / fine - 1.0).abs() < 0.01,
            "{case}: {coarse} vs {fine}"
        );
        assert!((held / fine - 1.0).abs() > 0.05, "{case}: {held} vs {fine}");
    }
}
