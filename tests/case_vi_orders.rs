//! Case VI under the orders masters use (issue 18): the project's order along the dependencies,
//! Jacobi, and Gauss-Seidel with either FMU first, each co-simulated from the packaged FMUs on
//! the paper's scenario at h = 1 ms; and the outputs a master reads never change a result.

mod case_vi_support;
mod common;

use case_vi_support::{VI, fmus};
use fmu_controller::variables::ControllerVar as C;
use lugre_servo::master::Clock;
use lugre_servo::master::closed_loop::{Setup, Summary, case_value, cosimulate_with};
use lugre_servo::master::{self, Order, RunOptions, Slave};
use lugre_servo::paper::settling::settling;

#[test]
fn the_mass_estimate_and_the_tracking_are_the_same_under_every_master_order() {
    let (plant, controller) = fmus();
    let setup = Setup::paper(VI, 1e-3);
    for order in Order::ALL {
        let trace = cosimulate_with(
            &plant,
            &controller,
            &setup,
            Clock::Product,
            order,
            &mut |_| {},
        )
        .unwrap_or_else(|e| panic!("{order:?}: {e}"));
        let (m, irms, steps) = (
            Summary::of(&trace).m_hat_final,
            trace.tracking_rms_until(30.0),
            settling(&trace, 0.05),
        );
        eprintln!(
            "{order:?}: M_hat(30) {m:.6} kg, IRMS30 {irms:.4e} m, within 5 % after {:?} s",
            steps.iter().map(|x| x.within).collect::<Vec<_>>()
        );
        // Measured: M_hat(30) 3.00002 kg (3.00007 Jacobi); within 5 % 0.50 s and 0.38 s after
        // the steps; IRMS30 9.35e-4 m (9.34e-4 Jacobi, 9.36e-4 controller first, 9.71e-4 plant
        // first). Before case VI's outputs after a step were those of its end, the three other
        // orders gave M_hat(30) 3.369 kg and never came within 5 % of 3 kg.
        assert_eq!(steps.len(), 2, "{order:?}");
        for s in &steps {
            assert!(s.within.is_some_and(|w| w <= 1.0), "{order:?}: {s:?}");
            assert!(s.final_rel_error <= 0.01, "{order:?}: {s:?}");
        }
        assert!((m - 3.0).abs() <= 0.01 * 3.0, "{order:?}: M_hat(30) = {m}");
        assert!(irms <= 1.5e-3, "{order:?}: IRMS30 = {irms}");
    }
}

/// A controller behind a master that reads every output after each set, as a logger would.
struct Logged<S> {
    inner: S,
    outputs: Vec<u32>,
}

impl<S: Slave> Slave for Logged<S> {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        self.inner.get_real(vrs, out)
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        self.inner.set_real(vrs, values)?;
        if self.outputs.is_empty() {
            return Ok(());
        }
        let mut read = vec![0.0; self.outputs.len()];
        self.inner.get_real(&self.outputs, &mut read)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.inner.do_step(t, h)
    }
}

#[test]
fn reading_the_outputs_more_often_changes_no_result() {
    let (plant_fmu, controller_fmu) = fmus();
    let params = [("case".to_owned(), case_value(VI))];
    let outputs = controller_fmu
        .reals(&["u", "e", "F_hat", "M_hat", "kF_hat"])
        .unwrap();
    // Past the end of the calibration (5 s) and the first load step (10 s).
    let (h, n) = (1e-3, 12_000);
    for order in Order::ALL {
        let run = |logged: bool| {
            let mut plant = plant_fmu.start("plant", &[]).unwrap();
            let ctrl = controller_fmu.start("controller", &params).unwrap();
            let mut ctrl = Logged {
                inner: ctrl,
                outputs: if logged { outputs.clone() } else { Vec::new() },
            };
            let mut rows = Vec::new();
            let options = RunOptions {
                order,
                ..Default::default()
            };
            master::run_with(&mut plant, &mut ctrl, h, n, options, |_, _, _, _, ex| {
                rows.push([ex.x, ex.v, ex.u, ex.a]);
                Ok(())
            })
            .unwrap();
            let mut last = [0.0; 2];
            ctrl.get_real(&[C::MHat.vr(), C::KFHat.vr()], &mut last)
                .unwrap();
            (rows, last)
        };
        let (plain, logged) = (run(false), run(true));
        assert_eq!(plain.0.len(), n + 1);
        assert!(
            plain == logged,
            "{order:?}: reading the outputs changed the run"
        );
        // The run itself is case VI's: the mass estimate has left M0 after the load step.
        assert!((plain.1[0] - 2.0).abs() < 0.1, "{order:?}: {:?}", plain.1);
    }
}
