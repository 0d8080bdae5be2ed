//! A tiny LuGre mover for closed-loop tests of the controller, independent of the fmu-plant crate:
//! M(t) v' = u - F, F = sigma0 z + sigma1 z' + sigma2 v, z' = v - theta sigma0 |v|/g(v) z,
//! theta = M(0)/M(t) (eq 1-6), integrated with u held over each step, and a Gauss-Seidel master:
//! read x, v; get u (direct feedthrough); set u into the plant; read a; step both.

#![allow(dead_code)]

use fmu_controller::controller::{Controller, ControllerInputs};
use fmu_controller::params::ControllerParams;
use nalgebra::{SMatrix, SVector};
use ode::{Limits, OdeSystem, Rosenbrock, Tolerance};

#[derive(Clone, Copy)]
pub struct Lugre {
    pub sigma0: f64,
    pub sigma1: f64,
    pub sigma2: f64,
    pub fc: f64,
    pub fs: f64,
    pub vs: f64,
}

impl Lugre {
    pub fn table1() -> Self {
        Lugre {
            sigma0: 1e5,
            sigma1: 1e5_f64.sqrt(),
            sigma2: 0.4,
            fc: 1.0,
            fs: 1.5,
            vs: 1e-3,
        }
    }
    fn g(&self, v: f64) -> f64 {
        self.fc + (self.fs - self.fc) * (-(v / self.vs).powi(2)).exp()
    }
    /// |v| / g(v) and its derivative in v.
    fn phi(&self, v: f64) -> (f64, f64) {
        let g = self.g(v);
        let dg =
            (self.fs - self.fc) * (-(v / self.vs).powi(2)).exp() * (-2.0 * v / self.vs.powi(2));
        (v.abs() / g, v.signum() / g - v.abs() * dg / (g * g))
    }
}

/// States x, v, z with u, M and theta held over a step.
struct Mover {
    f: Lugre,
    m: f64,
    theta: f64,
    u: f64,
}

impl Mover {
    fn z_dot(&self, v: f64, z: f64) -> f64 {
        v - self.theta * self.f.sigma0 * self.f.phi(v).0 * z
    }
    fn accel(&self, y: &SVector<f64, 3>) -> f64 {
        let (v, z) = (y[1], y[2]);
        let f = self.f.sigma0 * z + self.f.sigma1 * self.z_dot(v, z) + self.f.sigma2 * v;
        (self.u - f) / self.m
    }
}

impl OdeSystem<3> for Mover {
    fn rhs(&self, _t: f64, y: &SVector<f64, 3>) -> SVector<f64, 3> {
        SVector::<f64, 3>::new(y[1], self.accel(y), self.z_dot(y[1], y[2]))
    }
    fn jacobian(&self, _t: f64, y: &SVector<f64, 3>) -> SMatrix<f64, 3, 3> {
        let (v, z) = (y[1], y[2]);
        let (phi, dphi) = self.f.phi(v);
        let k = self.theta * self.f.sigma0;
        let (zd_v, zd_z) = (1.0 - k * z * dphi, -k * phi);
        let s = &self.f;
        SMatrix::<f64, 3, 3>::new(
            0.0,
            1.0,
            0.0,
            0.0,
            (-s.sigma1 * zd_v - s.sigma2) / self.m,
            (-s.sigma0 - s.sigma1 * zd_z) / self.m,
            0.0,
            zd_v,
            zd_z,
        )
    }
    fn time_derivative(&self, _t: f64, _y: &SVector<f64, 3>) -> SVector<f64, 3> {
        SVector::zeros()
    }
}

pub struct Plant {
    pub f: Lugre,
    pub m0: f64,
    pub y: SVector<f64, 3>,
    solver: Rosenbrock<3>,
}

/// The paper's load schedule: 1 kg, 2 kg from 10 s, 3 kg from 20 s.
pub fn paper_mass(t: f64) -> f64 {
    if t < 10.0 {
        1.0
    } else if t < 20.0 {
        2.0
    } else {
        3.0
    }
}

impl Plant {
    pub fn new() -> Self {
        Plant {
            f: Lugre::table1(),
            m0: 1.0,
            y: SVector::zeros(),
            solver: Rosenbrock::new(),
        }
    }
    fn mover(&self, m: f64, u: f64) -> Mover {
        Mover {
            f: self.f,
            m,
            theta: self.m0 / m,
            u,
        }
    }
    pub fn accel(&self, m: f64, u: f64) -> f64 {
        self.mover(m, u).accel(&self.y)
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
                &self.mover(m, u),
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
