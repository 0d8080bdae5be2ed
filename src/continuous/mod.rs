//! The paper's closed loop as one continuous system (plant and controller states together, u
//! and a evaluated continuously, no sampling), integrated at tight tolerance: the loop
//! that every co-simulation result is reported against.
//!
//! It reuses the plant's and the controller's plain-Rust equations (not their integrators):
//! what it checks is the sampled-data co-simulation, not the physics.

use fmu_controller::controller::{Controller, ControllerInputs};
use fmu_controller::dynamics::{self, ControllerOde};
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_plant::model::{MoverDynamics, Plant, PlantParams};
use nalgebra::{SMatrix, SVector};
use ode::OdeSystem;

/// Plant states x, v, z then the controller's six (cases I-V).
pub const N: usize = 3 + dynamics::N;

/// The closed loop between two load events (mass constant).
struct Loop<'a> {
    plant: &'a Plant,
    controller: &'a Controller,
    m_ext: f64,
    /// A time strictly inside the current stretch, for the mass and theta.
    t_mass: f64,
}

/// What the loop computes at one (t, y): the plant's dynamics and the controller's inputs.
struct Signals {
    plant: MoverDynamics,
    inputs: ControllerInputs,
    u: f64,
    controller: Controller,
}

impl Loop<'_> {
    fn signals(&self, t: f64, y: &SVector<f64, N>) -> Signals {
        let (x, v) = (y[0], y[1]);
        let controller = self
            .controller
            .with_states(std::array::from_fn(|i| y[3 + i]));
        let mut inputs = ControllerInputs {
            x,
            v,
            ..Default::default()
        };
        let u = controller.outputs(t, &inputs).u;
        let plant = self.plant.dynamics(self.t_mass, u, self.m_ext);
        let dp = plant.rhs(t, &SVector::from([y[0], y[1], y[2]]));
        inputs.a = dp[1];
        Signals {
            plant,
            inputs,
            u,
            controller,
        }
    }
}

impl OdeSystem<N> for Loop<'_> {
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        let s = self.signals(t, y);
        let dp = s.plant.rhs(t, &SVector::from([y[0], y[1], y[2]]));
        let p: &ControllerParams = s.controller.params();
        let held = s.controller.instant(t, &s.inputs, s.u);
        let yc = SVector::<f64, { dynamics::N }>::from(std::array::from_fn(|i| y[3 + i]));
        let dc = ControllerOde::new(p, held).rhs(t, &yc);
        SVector::from(std::array::from_fn(
            |i| if i < 3 { dp[i] } else { dc[i - 3] },
        ))
    }

    fn jacobian(&self, _t: f64, _y: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        unreachable!("integrated with the explicit Dormand-Prince method")
    }
}

/// Integrates the continuous loop with the plant and controller parameters given, sampling
/// every state at t_k = k h; returns for each t_k (x, v, z, controller states: I-V's six, or
/// case VI's seven).
pub fn integrate(
    plant_params: &PlantParams,
    controller_params: &ControllerParams,
    h: f64,
    t_end: f64,
    rtol: f64,
) -> Result<Vec<Vec<f64>>, String> {
    if controller_params.external_reference {
        return Err("the continuous loop uses the internal reference trajectory".into());
    }
    if controller_params.case == ControlCase::MassFrictionEstimator {
        let rows = case_vi::integrate(plant_params, controller_params, h, t_end, rtol)?;
        return Ok(rows.into_iter().map(Vec::from).collect());
    }
    let plant = Plant::new(*plant_params, 0.0, 0.0)?;
    let controller = Controller::new(controller_params.clone())?;
    let mut y = SVector::<f64, N>::zeros();
    let ps = plant.state();
    let cs = controller.states();
    for i in 0..3 {
        y[i] = ps[i];
    }
    for i in 0..dynamics::N {
        y[3 + i] = cs[i];
    }
    // Absolute tolerances at rtol times each state's scale (x, v ~ 1; z, z_hat ~ Fs/sigma0).
    let z_scale = plant_params.lugre.fs / plant_params.lugre.sigma0;
    let mut atol = [rtol * 1e-2; N];
    atol[2] = rtol * z_scale;
    atol[3 + dynamics::Z_HAT] = rtol * z_scale;
    atol[3 + dynamics::U_F] = rtol * z_scale;
    let n = (t_end / h).round() as usize;
    let mut out: Vec<[f64; N]> = Vec::with_capacity(n + 1);
    out.push(y.into());
    for k in 0..n {
        let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
        let mut a = t0;
        // Split at load events so the mass is constant on each piece.
        while a < t1 {
            let b = plant.params().load.next_event(a, t1).unwrap_or(t1);
            let sys = Loop {
                plant: &plant,
                controller: &controller,
                m_ext: 0.0,
                t_mass: 0.5 * (a + b),
            };
            ode::dopri5::dopri5(&sys, a, b, &mut y, rtol, &atol, 10_000_000)
                .map_err(|e| format!("continuous loop at t = {a}: {e}"))?;
            a = b;
        }
        out.push(y.into());
    }
    Ok(out.into_iter().map(Vec::from).collect())
}

mod case_vi;
pub mod table;

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_controller::params::ControlCase;

    #[test]
    fn the_continuous_loop_is_converged_at_its_tolerance() {
        // Tightening the tolerance 100x moves the trajectory by far less than the co-simulation
        // deviations it is used to measure (1e-5 m and up).
        let cp = ControllerParams {
            case: ControlCase::MassEstimator,
            ..Default::default()
        };
        let pp = PlantParams::default();
        let a = integrate(&pp, &cp, 1e-2, 2.0, 1e-10).unwrap();
        let b = integrate(&pp, &cp, 1e-2, 2.0, 1e-12).unwrap();
        let worst = a
            .iter()
            .zip(&b)
            .map(|(p, q)| (p[0] - q[0]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "x moved by {worst:e} m");
        // It does move: the loop is being tracked, not stuck at rest.
        assert!(a.last().unwrap()[0] > 1e-3);
    }
}
