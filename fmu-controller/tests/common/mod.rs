//! A tiny LuGre mover for closed-loop tests of the controller, independent of the fmu-plant crate
//! (test-support's eq. 1-6 with Table 1: M(t) v' = u - F, F = sigma0 z + sigma1 z' + sigma2 v,
//! z' = v - theta sigma0 |v|/g(v) z, theta = M(0)/M(t)), integrated with u held over each step,
//! and a Gauss-Seidel master: read x, v; get u (direct feedthrough); set u into the plant; read
//! a; step both.

#![allow(dead_code)]

use fmu_controller::controller::{Controller, ControllerInputs};
use fmu_controller::params::ControllerParams;
use nalgebra::SVector;
use ode::{Limits, Rosenbrock, Tolerance};
use test_support::lugre::{Mover, paper_mass};

/// The plant's states [x, v, z], integrated by the stiff solver with u and M held over a step.
pub struct Plant {
    pub y: SVector<f64, 3>,
    solver: Rosenbrock<3>,
}

impl Plant {
    pub fn new() -> Self {
        Plant {
            y: SVector::zeros(),
            solver: Rosenbrock::new(),
        }
    }
    pub fn accel(&self, m: f64, u: f64) -> f64 {
        Mover { u, mass: m }.accel(&self.y)
    }
    /// Friction force at the current state for the applied u.
    pub fn friction(&self, m: f64, u: f64) -> f64 {
        u - m * self.accel(m, u)
    }
    pub fn step(&mut self, t: f64, h: f64, m: f64, u: f64) {
        let tol = Tolerance {
            rtol: 1e-8,
            atol: [1e-12, 1e-12, 1e-15],
        };
        self.solver
            .integrate(
                &Mover { u, mass: m },
                t,
                t + h,
                &mut self.y,
                &tol,
                &Limits::default(),
            )
            .expect("plant integration");
    }
}

/// What a closed-loop run produced.
#[derive(Clone, Debug, Default)]
pub struct Run {
    /// sqrt(mean e^2) over the run.
    pub rms_e: f64,
    pub max_abs_e: f64,
    /// sqrt(mean (F - F_hat)^2) over the run.
    pub rms_friction_error: f64,
    pub theta1_hat: f64,
    pub theta2_hat: f64,
    pub max_abs_u: f64,
}

/// Runs the sampled closed loop to `t_end` with communication step `h`. The load change is
/// applied at the communication point at or after its time (h divides 10 s in the tests).
pub fn closed_loop(params: ControllerParams, h: f64, t_end: f64) -> Run {
    let mut c = Controller::new(params).unwrap();
    let mut plant = Plant::new();
    let n = (t_end / h).round() as usize;
    let (mut se, mut sf) = (0.0, 0.0);
    let mut run = Run::default();
    for k in 0..n {
        let t = k as f64 * h;
        let m = paper_mass(t + 0.5 * h);
        let mut inputs = ControllerInputs {
            x: plant.y[0],
            v: plant.y[1],
            ..Default::default()
        };
        let out = c.outputs(t, &inputs);
        inputs.a = plant.accel(m, out.u);
        se += out.e * out.e;
        sf += (plant.friction(m, out.u) - out.F_hat).powi(2);
        run.max_abs_e = run.max_abs_e.max(out.e.abs());
        run.max_abs_u = run.max_abs_u.max(out.u.abs());
        c.step(t, h, &inputs, out.u).unwrap();
        plant.step(t, h, m, out.u);
    }
    run.rms_e = (se / n as f64).sqrt();
    run.rms_friction_error = (sf / n as f64).sqrt();
    let s = c.states();
    run.theta1_hat = s[2];
    run.theta2_hat = s[5];
    run
}
