//! The controller as an FMI 2.0 model: maps the value table onto the plain-Rust [`Controller`].

use crate::controller::{Controller, ControllerInputs};
use crate::notices::Notices;
use crate::params::Protection;
use crate::params::{
    ControlCase, ControllerParams, MassRegressor, MeasurementHold, Projection, ViParams,
};
use crate::protection;
use crate::spr_verdict::{SprCheck, SprVerdict};
use crate::variables::{CASE_TYPE, ControllerVar as C, HOLD_TYPE, REGRESSOR_TYPE, SPR_CHECK_TYPE};
use fmi2_slave::{FmuInfo, Log, Model};

fmi2_slave::fmu_description! {
    model_identifier: "AdaptiveController",
    description: "Adaptive position controller with LuGre friction observer, normal-force \
                  adaptation and mass estimator: cases I-V of 'A Design of Adaptive Controller \
                  for Transportation System with Dynamic Friction', and case VI, a mass \
                  estimator on the sliding-friction regression that converges",
    enumerations: [CASE_TYPE, REGRESSOR_TYPE, HOLD_TYPE, SPR_CHECK_TYPE],
    experiment: (0.0, 30.0, 1e-3),
    variables: C::table(),
}

/// The FMU's values and, once configured, its controller. `Clone` is an FMU state.
#[derive(Clone)]
pub struct AdaptiveController {
    values: [f64; C::COUNT],
    controller: Option<Controller>,
    notices: Notices,
}

impl AdaptiveController {
    fn get(&self, v: C) -> f64 {
        self.values[v.index()]
    }

    /// Case VI's parameters from the value table.
    fn vi_params(&self) -> ViParams {
        let get = |v| self.get(v);
        ViParams {
            cal_T: get(C::CalT),
            Tf: get(C::ViTf),
            gamma: get(C::ViGamma),
            gammaF: get(C::ViGammaF),
            nu: get(C::ViNu),
            nuF: get(C::ViNuF),
            v_dz: get(C::ViVdz),
            v_eps: get(C::ViVeps),
            M_hat0: get(C::MHat0),
            kF_hat0: get(C::KFHat0),
            M_min: get(C::MMin),
            M_max: get(C::MMax),
            kF_min: get(C::KFMin),
            kF_max: get(C::KFMax),
        }
    }

    fn flag(&self, v: C) -> bool {
        self.get(v) != 0.0
    }

    /// The controller parameters from the value table.
    pub fn params(&self) -> Result<ControllerParams, String> {
        let case = ControlCase::from_index(self.get(C::Case) as i64)?;
        let mass_regressor = match self.get(C::MassRegressor) as i64 {
            1 => MassRegressor::NetForce,
            2 => MassRegressor::ControlInput,
            other => return Err(format!("mass_regressor = {other}: expected 1 or 2")),
        };
        let measurement_hold = match self.get(C::MeasurementHold) as i64 {
            1 => MeasurementHold::Extrapolated,
            2 => MeasurementHold::Held,
            other => return Err(format!("measurement_hold = {other}: expected 1 or 2")),
        };
        Ok(ControllerParams {
            case,
            Kp: self.get(C::Kp),
            Kd: self.get(C::Kd),
            Ki: self.get(C::Ki),
            tau: self.get(C::Tau),
            E: self.get(C::EGain),
            ref_offset: self.get(C::RefOffset),
            ref_amplitude: self.get(C::RefAmplitude),
            ref_omega: self.get(C::RefOmega),
            ref_phase: self.get(C::RefPhase),
            external_reference: self.flag(C::ExternalReference),
            measurement_hold,
            M0: self.get(C::M0),
            sigma0: self.get(C::Sigma0),
            sigma1: self.get(C::Sigma1),
            sigma2: self.get(C::Sigma2),
            Fc: self.get(C::Fc),
            Fs: self.get(C::Fs),
            vs: self.get(C::Vs),
            k: self.get(C::K),
            gamma1: self.get(C::Gamma1),
            gamma2: self.get(C::Gamma2),
            z_m_includes_sigma2: self.flag(C::ZmIncludesSigma2),
            mass_regressor,
            theta1_projection: Projection {
                enabled: self.flag(C::Theta1Projection),
                min: self.get(C::Theta1Min),
                max: self.get(C::Theta1Max),
            },
            theta2_projection: Projection {
                enabled: self.flag(C::Theta2Projection),
                min: self.get(C::Theta2Min),
                max: self.get(C::Theta2Max),
            },
            z_hat0: self.get(C::ZHat0),
            theta1_hat0: self.get(C::Theta1Hat0),
            theta2_hat0: self.get(C::Theta2Hat0),
            rtol: self.get(C::Rtol),
            max_substeps: self.get(C::MaxSubsteps) as u32,
            vi: self.vi_params(),
            spr_check: SprCheck::from_item(self.get(C::SprCheck) as i64)?,
            protection: self.protection(),
        })
    }

    fn protection(&self) -> Protection {
        Protection {
            z_hat_projection: self.flag(C::ZHatProjection),
            theta1_regressor_scale: self.get(C::Theta1RegressorScale),
            theta1_error_scale: self.get(C::Theta1ErrorScale),
            theta2_regressor_scale: self.get(C::Theta2RegressorScale),
            theta2_acceleration_scale: self.get(C::Theta2AccelerationScale),
            x_max: self.get(C::XMax),
            v_max: self.get(C::VMax),
            a_max: self.get(C::AMax),
            u_max: self.get(C::UMax),
        }
    }

    /// The SPR verdict as calculated parameters, told once per set of gains as `spr_check` asks.
    fn report_spr(&mut self, p: &ControllerParams, log: &mut Log) -> Result<(), String> {
        let verdict = SprVerdict::of(p);
        let v = &mut self.values;
        v[C::SprSatisfied.index()] = f64::from(verdict.satisfied);
        v[C::SprMinReG.index()] = verdict.min_re;
        v[C::SprWorstOmega.index()] = verdict.worst_omega;
        if verdict.satisfied || p.spr_check == SprCheck::Inform {
            if self.notices.is_new(&verdict.message) {
                log.event(format_args!("{}", verdict.message));
            }
            return Ok(());
        }
        match p.spr_check {
            SprCheck::Error => Err(format!("{} (spr_check = error)", verdict.message)),
            _ => {
                if self.notices.is_new(&verdict.message) {
                    log.warning(format_args!("{}", verdict.message));
                }
                Ok(())
            }
        }
    }

    fn inputs(&self) -> ControllerInputs {
        ControllerInputs {
            x: self.get(C::X),
            v: self.get(C::Vel),
            a: self.get(C::A),
            x_ref: self.get(C::XRef),
            v_ref: self.get(C::VRef),
            a_ref: self.get(C::ARef),
        }
    }
}

impl Model for AdaptiveController {
    #[inline]
    fn info() -> &'static FmuInfo {
        fmu_info()
    }

    unsafe fn release_info() {
        // SAFETY: the caller's guarantee (the FMU binary is being unloaded).
        unsafe { INFO.release() }
    }

    fn new() -> Self {
        AdaptiveController {
            values: C::start_values(),
            controller: None,
            notices: Notices::default(),
        }
    }

    fn values(&self) -> &[f64] {
        &self.values
    }

    fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    fn configure(&mut self, _start_time: f64, log: &mut Log) -> Result<(), String> {
        let params = self.params()?;
        let controller = Controller::new(params)?;
        let p = controller.params().clone();
        self.report_spr(&p, log)?;
        let z_max = protection::z_hat_bound(&p);
        self.values[C::ZHatMax.index()] = if z_max.is_finite() { z_max } else { 0.0 };
        if p.case == ControlCase::MassEstimator && (p.theta2_hat0 * p.M0 - 1.0).abs() > 1e-12 {
            let m = format!(
                "theta2_hat0 = {} differs from 1/M0 = {}: the paper starts the mass estimator at 1/M(0)",
                p.theta2_hat0,
                1.0 / p.M0
            );
            if self.notices.is_new(&m) {
                log.warning(format_args!("{m}"));
            }
        }
        let m = format!("AdaptiveController configured: case {}", p.case);
        if self.notices.is_new(&m) {
            log.event(format_args!("{m}"));
        }
        self.controller = Some(controller);
        Ok(())
    }

    fn update_outputs(&mut self, t: f64) {
        let Some(controller) = &self.controller else {
            return;
        };
        let out = controller.outputs(t, &self.inputs());
        let v = &mut self.values;
        v[C::U.index()] = out.u;
        v[C::E.index()] = out.e;
        v[C::Xd.index()] = out.x_ref;
        v[C::FHat.index()] = out.F_hat;
        v[C::ZHat.index()] = out.z_hat;
        v[C::Theta1Hat.index()] = out.theta1_hat;
        v[C::Theta2Hat.index()] = out.theta2_hat;
        v[C::MHat.index()] = out.M_hat;
        v[C::ZM.index()] = out.z_m;
        v[C::KFHat.index()] = controller.case_vi().map_or(1.0, |vi| vi.kf_hat());
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut Log) -> Result<(), String> {
        let inputs = self.inputs();
        let mass_known = self.flag(C::MassKnown);
        let Some(controller) = &mut self.controller else {
            return Err("the controller is not initialized".into());
        };
        if let Some(vi) = controller.case_vi_mut() {
            vi.set_mass_known(mass_known);
        }
        // The u the master read at t_k, held by the plant over the step.
        let u_held = controller.outputs(t, &inputs).u;
        let report = controller
            .step(t, h, &inputs, u_held)
            .map_err(|e| e.to_string())?;
        self.notices.clamped(report.clamped, t, log);
        Ok(())
    }

    fn save_internal(&self, out: &mut Vec<f64>) {
        if let Some(m) = &self.controller {
            out.extend_from_slice(&m.dynamic_state());
            if let Some(vi) = m.case_vi() {
                out.extend_from_slice(&vi.dynamic_state());
            }
        }
    }

    fn restore_internal(&mut self, data: &[f64]) -> Result<(), String> {
        let Some(m) = &mut self.controller else {
            return Err("no controller to restore into".into());
        };
        // The states of I-V, then case VI's (only in case VI); all-or-nothing.
        let extra = m.case_vi().map_or(0, |_| crate::case_vi::NV + 1);
        let n = crate::dynamics::N + 1;
        let state = <[f64; crate::dynamics::N + 1]>::try_from(&data[..n.min(data.len())])
            .ok()
            .filter(|_| data.len() == n + extra)
            .ok_or_else(|| {
                format!(
                    "{} internal values, the controller has {}",
                    data.len(),
                    n + extra
                )
            })?;
        let mut restored = m.clone();
        restored.restore_dynamic_state(state)?;
        if let Some(vi) = restored.case_vi_mut() {
            vi.restore_dynamic_state(&data[n..])?;
        }
        *m = restored;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_values_are_the_default_parameters() {
        let params = <AdaptiveController as Model>::new().params();
        assert_eq!(params, Ok(ControllerParams::default()));
    }
}
