//! Case VI's targets on the paper's scenario, co-simulated from the packaged FMUs at h = 0.1, 1,
//! 2, 5 and 10 ms, and against the continuous loop of the same scheme.

mod case_vi_support;
mod common;

use case_vi_support::{VI, assert_mass_follows, cosimulate, summary};
use fmu_controller::case_vi::M_HAT;
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_plant::model::PlantParams;
use lugre_servo::paper::deviation;

#[test]
fn case_vi_meets_its_targets_at_every_step_size() {
    let iv = summary(&cosimulate(ControlCase::AdaptiveScaledGain, 1e-3, &[])).irms30;
    for h in [1e-4, 1e-3, 2e-3, 5e-3, 1e-2] {
        let trace = cosimulate(VI, h, &[]);
        let s = summary(&trace);
        eprintln!(
            "h = {h}: IRMS30 {:.4e} m (IV {iv:.4e}), M_hat(30) {}",
            s.irms30, s.m_hat_final
        );
        // Measured: 9.35e-4 m (9.51e-4 at 10 ms), 10 times smaller than IV's 0.0094 m.
        assert!(s.irms30 <= 0.0015 && s.irms30 * 6.0 <= iv, "h = {h}: {s:?}");
        // Measured: within 5 % 0.50 s and 0.38 s after the steps, 3e-5 off at 30 s.
        let settled = assert_mass_follows(&format!("h = {h}"), &trace, 1.0, 0.01);
        assert_eq!(settled.len(), 2);
        assert!((s.m_hat_final - 3.0).abs() <= 0.01 * 3.0, "h = {h}: {s:?}");
    }
}

#[test]
fn the_co_simulation_agrees_with_the_continuous_loop_which_meets_the_targets() {
    let h = 1e-3;
    let trace = cosimulate(VI, h, &[]);
    let d = deviation(&trace, VI, h).expect("continuous loop");
    eprintln!("{d:?}");
    // Measured: -0.03 %, max abs(dx) 2.7e-5 m.
    assert!(d.irms30_rel.abs() <= 0.02, "{d:?}");
    assert!(d.irms30_continuous <= 0.0015, "{d:?}");
    // The continuous loop's own mass estimate, sampled every 1 ms.
    let cp = ControllerParams {
        case: VI,
        ..Default::default()
    };
    let states = lugre_servo::continuous::integrate(&PlantParams::default(), &cp, h, 30.0, 1e-10)
        .expect("continuous loop");
    let m_hat = |t: f64| states[(t / h).round() as usize][3 + M_HAT];
    for (t_step, mass) in [(10.0, 2.0), (20.0, 3.0)] {
        for k in 0..=8 {
            let t = t_step + 1.0 + k as f64;
            let rel = (m_hat(t) - mass).abs() / mass;
            assert!(rel <= 0.05, "continuous: M_hat({t}) = {}", m_hat(t));
        }
    }
    assert!((m_hat(30.0) - 3.0).abs() <= 0.01 * 3.0, "{}", m_hat(30.0));
}
