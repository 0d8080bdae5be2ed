//! Case VI's robustness, co-simulated from the packaged FMUs at h = 1 ms: the plant's friction
//! off the controller's nominal values, noise on the measured acceleration, a load step down,
//! and a load step inside the calibration window.

mod case_vi_support;
mod common;

use case_vi_support::{VI, assert_mass_follows, cosimulate, fmus, summary};
use lugre_servo::master::importer::Value;
use lugre_servo::master::{Slave, run, steps, wiring};
use lugre_servo::paper::settling::settling;

#[test]
fn plant_friction_off_by_20_percent() {
    for (name, nominal) in [("sigma0", 1e5), ("Fc", 1.0), ("Fs", 1.5)] {
        for factor in [0.8, 1.2] {
            let label = format!("{name} x {factor}");
            let trace = cosimulate(VI, 1e-3, &[(name, nominal * factor)]);
            let s = summary(&trace);
            let steps = assert_mass_follows(&label, &trace, 1.0, 0.05);
            eprintln!(
                "{label}: IRMS30 {:.4e} m, M_hat(30) {:.6}, settling {:?}",
                s.irms30,
                s.m_hat_final,
                steps.iter().map(|x| x.within).collect::<Vec<_>>()
            );
            assert!(s.irms30 <= 0.002, "{label}: {s:?}");
            assert!((s.m_hat_final - 3.0).abs() <= 0.05 * 3.0, "{label}: {s:?}");
        }
    }
}

/// The controller with seeded white noise of standard deviation `sigma` added to the measured
/// a on its way in (a xorshift generator and the Box-Muller transform: reproducible everywhere).
struct NoisyA<S> {
    inner: S,
    sigma: f64,
    state: u64,
}

impl<S> NoisyA<S> {
    fn uniform(&mut self) -> f64 {
        self.state ^= self.state << 13;
        self.state ^= self.state >> 7;
        self.state ^= self.state << 17;
        ((self.state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn gaussian(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

impl<S: Slave> Slave for NoisyA<S> {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        self.inner.get_real(vrs, out)
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        if vrs == wiring::CONTROLLER_A {
            let noisy = [values[0] + self.sigma * self.gaussian()];
            return self.inner.set_real(vrs, &noisy);
        }
        self.inner.set_real(vrs, values)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.inner.do_step(t, h)
    }
}

/// (range of the noiseless a, M_hat at 30 s with noise of `share` of that range).
fn run_with_noise(share: f64, range: f64) -> f64 {
    let (p, c) = fmus();
    let case = vec![("case".to_owned(), Value::Integer(6))];
    let mut plant = p.start("plant", &[]).unwrap();
    let mut ctrl = NoisyA {
        inner: c.start("controller", &case).unwrap(),
        sigma: share * range,
        state: 0x9E37_79B9_7F4A_7C15,
    };
    let m_hat = c.reals(&["M_hat"]).unwrap();
    let mut last = [0.0];
    let h = 1e-3;
    run(
        &mut plant,
        &mut ctrl,
        h,
        steps(h, 30.0).unwrap(),
        |_, _, _, ctrl, _| ctrl.get_real(&m_hat, &mut last),
    )
    .unwrap();
    last[0]
}

#[test]
fn noise_on_the_measured_acceleration() {
    let clean = cosimulate(VI, 1e-3, &[]);
    let a: Vec<f64> = clean.column("a").collect();
    let range =
        a.iter().copied().fold(f64::MIN, f64::max) - a.iter().copied().fold(f64::MAX, f64::min);
    for share in [0.01, 0.05] {
        let m = run_with_noise(share, range);
        eprintln!("noise {share} x range {range:.4} m/s2: M_hat(30) = {m:.6}");
        assert!((m - 3.0).abs() <= 0.02 * 3.0, "noise {share}: M_hat = {m}");
    }
}

#[test]
fn a_load_step_down() {
    // 1 -> 3 kg at 10 s, 3 -> 1 kg at 20 s.
    let trace = cosimulate(VI, 1e-3, &[("load1_mass", 2.0), ("load2_mass", -2.0)]);
    let s = summary(&trace);
    let steps = assert_mass_follows("3 -> 1 kg", &trace, 1.0, 0.01);
    eprintln!(
        "step down: IRMS30 {:.4e} m, M_hat(30) {:.6}, {steps:?}",
        s.irms30, s.m_hat_final
    );
    assert_eq!(steps.len(), 2);
    // Measured: 1.85e-3 m (a 2 kg step each way), within 5 % 0.64 s and 0.41 s after them.
    assert!(s.irms30 <= 0.002, "{s:?}");
    assert!((s.m_hat_final - 1.0).abs() <= 0.01, "{s:?}");
}

#[test]
fn a_load_step_inside_the_calibration_window() {
    // +1 kg at 3 s, before cal_T = 5 s: the calibration takes the mass for M0 and learns the
    // doubled friction as a friction level kF_hat = 2; afterwards the mass estimate reads the
    // mass relative to that level.
    let trace = cosimulate(VI, 1e-3, &[("load1_time", 3.0)]);
    let s = summary(&trace);
    let m_hat: Vec<f64> = trace.column("M_hat").collect();
    let (at_9, at_19) = (m_hat[9000], m_hat[19000]);
    eprintln!(
        "step at 3 s: IRMS30 {:.4e} m, M_hat(9) {at_9:.4}, M_hat(19) {at_19:.4}, M_hat(30) {:.4}, {:?}",
        s.irms30,
        s.m_hat_final,
        settling(&trace, 0.05)
    );
    // Measured: M_hat 0.946 kg at 9-19 s (true 2 kg), 1.414 kg at 30 s (true 3 kg), IRMS30
    // 1.64e-3 m: the estimate is about half the mass, consistently, and the loop stays stable.
    for (m, truth) in [(at_9, 2.0), (at_19, 2.0), (s.m_hat_final, 3.0)] {
        assert!(
            (0.4..0.6).contains(&(m / truth)),
            "M_hat {m} against {truth}"
        );
    }
    assert!(s.irms30 <= 0.002, "{s:?}");
}
