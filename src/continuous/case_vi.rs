//! Case VI's continuous loop: the plant's x, v, z and case VI's seven states as one system,
//! split at the load steps and at the end of the calibration window (the estimator's mode
//! changes there), as the FMU splits its steps.

use fmu_controller::case_vi::{self, NV, ViOde};
use fmu_controller::controller::{Controller, ControllerInputs};
use fmu_controller::params::ControllerParams;
use fmu_plant::model::{Plant, PlantParams};
use nalgebra::{SMatrix, SVector};
use ode::OdeSystem;

/// Plant states x, v, z then case VI's seven.
pub const N_VI: usize = 3 + NV;

struct ViLoop<'a> {
    plant: &'a Plant,
    controller: &'a Controller,
    t_mass: f64,
    calibrating: bool,
}

impl OdeSystem<N_VI> for ViLoop<'_> {
    fn rhs(&self, t: f64, y: &SVector<f64, N_VI>) -> SVector<f64, N_VI> {
        let p: &ControllerParams = self.controller.params();
        let yc: [f64; NV] = std::array::from_fn(|i| y[3 + i]);
        let vi = self.controller.case_vi().expect("a case VI controller");
        let mut inputs = ControllerInputs {
            x: y[0],
            v: y[1],
            ..Default::default()
        };
        let held0 = self.controller.instant(t, &inputs, 0.0);
        let u = vi
            .with_states(yc)
            .outputs(p, y[0], y[1], &held0.reference.at(t))
            .u;
        let plant = self.plant.dynamics(self.t_mass, u, 0.0);
        let dp = plant.rhs(t, &SVector::from([y[0], y[1], y[2]]));
        inputs.a = dp[1];
        let held = self.controller.instant(t, &inputs, u);
        let dc = ViOde::new(p, &p.vi, held, self.calibrating).rhs(t, &SVector::from(yc));
        SVector::from(std::array::from_fn(
            |i| if i < 3 { dp[i] } else { dc[i - 3] },
        ))
    }

    fn jacobian(&self, _t: f64, _y: &SVector<f64, N_VI>) -> SMatrix<f64, N_VI, N_VI> {
        unreachable!("integrated with the explicit Dormand-Prince method")
    }
}

/// The continuous loop of case VI, sampled at t_k = k h (the mass known only through `cal_T`).
pub(super) fn integrate(
    plant_params: &PlantParams,
    controller_params: &ControllerParams,
    h: f64,
    t_end: f64,
    rtol: f64,
) -> Result<Vec<[f64; N_VI]>, String> {
    let plant = Plant::new(*plant_params, 0.0, 0.0)?;
    let controller = Controller::new(controller_params.clone())?;
    let vi = controller.case_vi().ok_or("not a case VI controller")?;
    let cal_t = controller_params.vi.cal_T;
    let mut y = SVector::<f64, N_VI>::zeros();
    let (ps, cs) = (plant.state(), vi.states());
    for i in 0..3 {
        y[i] = ps[i];
    }
    for i in 0..NV {
        y[3 + i] = cs[i];
    }
    let z_scale = plant_params.lugre.fs / plant_params.lugre.sigma0;
    let mut atol = [rtol * 1e-2; N_VI];
    atol[2] = rtol * z_scale;
    atol[3 + case_vi::Z_HAT] = rtol * z_scale;
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    out.push(y.into());
    for k in 0..n {
        let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
        let mut a = t0;
        while a < t1 {
            let load = plant.params().load.next_event(a, t1).unwrap_or(t1);
            let b = if a < cal_t && cal_t < load {
                cal_t
            } else {
                load
            };
            let calibrating = a < cal_t;
            if calibrating {
                y[3 + case_vi::M_HAT] = controller_params.M0;
            }
            let sys = ViLoop {
                plant: &plant,
                controller: &controller,
                t_mass: 0.5 * (a + b),
                calibrating,
            };
            ode::dopri5::dopri5(&sys, a, b, &mut y, rtol, &atol, 10_000_000)
                .map_err(|e| format!("continuous loop (case VI) at t = {a}: {e}"))?;
            a = b;
        }
        out.push(y.into());
    }
    Ok(out)
}
