//! The controller as an FMI 2.0 model: maps the value table onto the plain-Rust [`Controller`].

use crate::controller::{Controller, ControllerInputs, NX, initial_continuous_states};
use crate::notices::Notices;
use crate::params::Protection;
use crate::params::{
    ControlCase, ControllerParams, MassRegressor, MeasurementHold, Projection, ViParams,
};
use crate::protection;
use crate::spr_verdict::{SprCheck, SprVerdict};
use crate::step_watch::StepWatch;
use crate::variables::{
    CASE_TYPE, ControllerVar as C, HOLD_TYPE, REGRESSOR_TYPE, SOLVER_TYPE, SPR_CHECK_TYPE,
};
use fmi2_slave::{FmuInfo, Log, Model, ModelExchange};
use std::borrow::Cow;

fmi2_slave::fmu_description! {
    model_identifier: "AdaptiveController",
    description: "Adaptive position controller with LuGre friction observer, normal-force \
                  adaptation and mass estimator: cases I-V of 'A Design of Adaptive Controller \
                  for Transportation System with Dynamic Friction', and case VI, a mass \
                  estimator on the sliding-friction regression that converges",
    enumerations: [CASE_TYPE, REGRESSOR_TYPE, HOLD_TYPE, SPR_CHECK_TYPE, SOLVER_TYPE],
    experiment: (0.0, 30.0, 1e-3),
    variables: C::table(),
    // No directional derivative: in model exchange u(t) feeds back into the filter and the
    // regressor, so the co-simulation step's Jacobian (u held, normalisers' derivatives left
    // out) is not the exact one an importer would be promised.
    model_exchange: fmi2_slave::__model_description::ModelExchangeCapabilities {
        provides_directional_derivative: false,
        completed_integrator_step_not_needed: true,
    },
}

/// The continuous-time states' variables in the order of the state vector, and their
/// derivatives'.
const STATE_VARS: [C; NX] = [
    C::SW,
    C::SZHat,
    C::STheta1Hat,
    C::SUF,
    C::SQ,
    C::STheta2Hat,
    C::SYf,
    C::SAf,
    C::SFf,
    C::SMHat,
    C::SKFHat,
];
const DERIVATIVE_VARS: [C; NX] = [
    C::DerW,
    C::DerZHat,
    C::DerTheta1Hat,
    C::DerUF,
    C::DerQ,
    C::DerTheta2Hat,
    C::DerYf,
    C::DerAf,
    C::DerFf,
    C::DerMHat,
    C::DerKFHat,
];

/// The FMU's values and, once configured, its controller. `Clone` is an FMU state.
#[derive(Clone)]
pub struct AdaptiveController {
    values: [f64; C::COUNT],
    controller: Option<Controller>,
    notices: Notices,
    /// The state vector of model exchange: the case in force writes its own states, the other
    /// slots keep what the importer set.
    states: [f64; NX],
    /// Model exchange: where the stretch in force began (the last event iteration); `None` in
    /// co-simulation.
    stretch_time: Option<f64>,
    /// Model exchange: the inputs when that stretch began (x, v, a, x_ref, v_ref, a_ref,
    /// mass_known), to tell the importer's solver when an event changed them.
    stretch_inputs: [f64; 7],
    /// Model exchange: how the importer's integration goes (a diagnosis, not saved in a
    /// serialized FMU state).
    watch: StepWatch,
    /// Case VI in co-simulation: the start and the inputs of the last doStep. Until other
    /// inputs are set, the outputs are those of the end of that step
    /// ([`Controller::outputs_after_step`]): what a read answers depends on the inputs and the
    /// steps, never on earlier reads.
    stepped: Option<(f64, ControllerInputs)>,
    /// The u the last output refresh computed, and from what: a master reads u before every
    /// doStep, and the step holds that same u, so it takes it from here rather than evaluating
    /// the control law again. Cleared whenever the controller's state changes.
    computed_u: Option<ComputedU>,
}

/// Whether two sets of inputs give the same u: all but the acceleration equal. u does not depend
/// on a (its declared dependencies are x, v and the reference inputs, which
/// `tests/model_structure.rs` checks), and a master along the dependencies sets a after it has
/// read u.
fn same_but_a(p: &ControllerInputs, q: &ControllerInputs) -> bool {
    ControllerInputs { a: q.a, ..*p } == *q
}

/// A u of [`Model::update_outputs`] with the time and inputs it is the u of.
#[derive(Clone, Copy)]
struct ComputedU {
    t: f64,
    inputs: ControllerInputs,
    u: f64,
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
            stepping: crate::variables::stepping(self.get(C::Solver), self.get(C::FixedSubsteps)),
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

    fn info_cell() -> Option<&'static fmi2_slave::InfoCell> {
        Some(&INFO)
    }

    fn new() -> Self {
        AdaptiveController {
            values: C::start_values(),
            controller: None,
            notices: Notices::default(),
            states: [0.0; NX],
            stretch_time: None,
            stretch_inputs: [f64::NAN; 7],
            watch: StepWatch::default(),
            stepped: None,
            computed_u: None,
        }
    }

    fn values(&self) -> &[f64] {
        &self.values
    }

    fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    fn configure(&mut self, start_time: f64, log: &mut Log) -> Result<(), String> {
        self.computed_u = None;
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
        if matches!(p.stepping, ode::Stepping::Fixed { .. }) {
            // Real-time use: the first doStep should cost what the others do.
            controller.warm_up(start_time, &self.inputs());
        }
        self.states = initial_continuous_states(&p);
        self.stretch_time = None;
        self.stretch_inputs = [f64::NAN; 7];
        self.stepped = None;
        self.controller = Some(controller);
        Ok(())
    }

    fn update_outputs(&mut self, t: f64) {
        let Some(controller) = &self.controller else {
            return;
        };
        // In model exchange an estimate may lie outside its bounds: it acts as the bound.
        let controller = controller.projected();
        let inputs = self.inputs();
        let out = outputs_now(&controller, t, &inputs, self.stepped);
        // A projected controller is not the one a step integrates: only the u of the controller
        // as it is may be held.
        self.computed_u = matches!(controller, Cow::Borrowed(_)).then_some(ComputedU {
            t,
            inputs,
            u: out.u,
        });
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

    /// The states and their derivatives as variables: an ODE evaluation that a co-simulation
    /// step (which reads only u) does not pay for.
    fn update_locals(&mut self, t: f64) {
        let Some(controller) = &self.controller else {
            return;
        };
        let mut states = self.states;
        controller.write_continuous_states(&mut states);
        let mut rates = [0.0; NX];
        let start = self.stretch_time.unwrap_or(t);
        if controller
            .continuous_rates(t, &self.inputs(), start, &mut rates)
            .is_err()
        {
            // A derivative read by fmi2GetReal is then refused with the cause fmi2GetDerivatives
            // logs.
            rates = [f64::NAN; NX];
        }
        for k in 0..NX {
            self.values[STATE_VARS[k].index()] = states[k];
            self.values[DERIVATIVE_VARS[k].index()] = rates[k];
        }
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut Log) -> Result<(), String> {
        let inputs = self.inputs();
        let mass_known = self.flag(C::MassKnown);
        let computed = self.computed_u.take();
        let Some(controller) = &mut self.controller else {
            return Err("the controller is not initialized".into());
        };
        let mut same_mode = true;
        if let Some(vi) = controller.case_vi_mut() {
            same_mode = vi.mass_known() == mass_known;
            vi.set_mass_known(mass_known);
        }
        // The u the master reads at t_k, held by the plant over the step: the one computed for
        // the master's read if nothing it depends on changed since (bit for bit the same).
        let u_held = match computed {
            Some(c) if same_mode && c.t == t && same_but_a(&c.inputs, &inputs) => c.u,
            _ => outputs_now(controller, t, &inputs, self.stepped).u,
        };
        let report = controller
            .step(t, h, &inputs, u_held)
            .map_err(|e| e.to_string())?;
        if controller.case_vi().is_some() {
            self.stepped = Some((t, inputs));
        }
        self.notices.clamped(report.clamped, t, log);
        Ok(())
    }

    /// Fixed-cost stepping never discards: its step fails only when a RODAS4 step overflows
    /// f64 or meets a singular matrix, or an estimate leaves its range with the projection off,
    /// which the same step would meet again (fmi2Error, the state left at the step's start).
    fn step_failure(&self) -> fmi2_slave::Status {
        match self.controller.as_ref().map(|c| c.params().stepping) {
            Some(ode::Stepping::Fixed { .. }) => fmi2_slave::Status::Error,
            _ => fmi2_slave::Status::Discard,
        }
    }

    fn save_internal(&self, out: &mut Vec<f64>) {
        if let Some(m) = &self.controller {
            out.extend_from_slice(&m.dynamic_state());
            if let Some(vi) = m.case_vi() {
                out.extend_from_slice(&vi.dynamic_state());
                out.extend_from_slice(&stepped_values(self.stepped));
            }
            out.extend_from_slice(&self.states);
            out.push(self.stretch_time.unwrap_or(f64::NAN));
            out.extend_from_slice(&self.stretch_inputs);
        }
    }

    fn restore_internal(&mut self, data: &[f64]) -> Result<(), String> {
        self.computed_u = None;
        let Some(m) = &mut self.controller else {
            return Err("no controller to restore into".into());
        };
        // The states of I-V, then case VI's and its last step (only in case VI), then model
        // exchange's state vector, stretch start and inputs; all-or-nothing.
        let vi = m
            .case_vi()
            .map_or(0, |_| crate::case_vi::NV + 1 + STEPPED_LEN);
        let n = crate::dynamics::N + 1;
        let me = NX + 1 + 7;
        let state = <[f64; crate::dynamics::N + 1]>::try_from(&data[..n.min(data.len())])
            .ok()
            .filter(|_| data.len() == n + vi + me)
            .ok_or_else(|| {
                format!(
                    "{} internal values, the controller has {}",
                    data.len(),
                    n + vi + me
                )
            })?;
        let (vi_data, me_data) = data[n..].split_at(vi);
        let (states, rest) = me_data.split_at(NX);
        let (stretch, stretch_inputs) = (rest[0], &rest[1..]);
        if let Some(x) = states
            .iter()
            .chain(stretch_inputs)
            .find(|x| x.is_infinite())
        {
            return Err(format!("model-exchange value {x} is infinite"));
        }
        if stretch.is_infinite() {
            return Err(format!("stretch start time {stretch} is infinite"));
        }
        let mut restored = m.clone();
        restored.restore_dynamic_state(state)?;
        let mut stepped = None;
        if let Some(vi) = restored.case_vi_mut() {
            let (vi_states, last_step) = vi_data.split_at(crate::case_vi::NV + 1);
            vi.restore_dynamic_state(vi_states)?;
            stepped = stepped_from(last_step)?;
        }
        *m = restored;
        self.stepped = stepped;
        self.states.copy_from_slice(states);
        self.stretch_time = (!stretch.is_nan()).then_some(stretch);
        self.stretch_inputs.copy_from_slice(stretch_inputs);
        Ok(())
    }
}

/// The last step as a saved FMU state holds it: its start (NaN: none yet) and the six inputs.
const STEPPED_LEN: usize = 7;

fn stepped_values(stepped: Option<(f64, ControllerInputs)>) -> [f64; STEPPED_LEN] {
    match stepped {
        Some((t, i)) => [t, i.x, i.v, i.a, i.x_ref, i.v_ref, i.a_ref],
        None => [f64::NAN; STEPPED_LEN],
    }
}

fn stepped_from(s: &[f64]) -> Result<Option<(f64, ControllerInputs)>, String> {
    match *s {
        [t, ..] if t.is_nan() => Ok(None),
        [t, x, v, a, x_ref, v_ref, a_ref] if s.iter().all(|x| x.is_finite()) => {
            let inputs = ControllerInputs {
                x,
                v,
                a,
                x_ref,
                v_ref,
                a_ref,
            };
            Ok(Some((t, inputs)))
        }
        _ => Err(format!(
            "last step {s:?}: expected its start and six inputs, all finite"
        )),
    }
}

/// The outputs at `t` for `inputs`: after a step (`stepped`: its start and inputs), each
/// measurement not set anew since is that step's extension of it to `t`
/// ([`Controller::outputs_after_step`]); before any step, those of the inputs at `t`.
fn outputs_now(
    c: &Controller,
    t: f64,
    inputs: &ControllerInputs,
    stepped: Option<(f64, ControllerInputs)>,
) -> crate::controller::ControllerOutputs {
    match stepped {
        Some((t_k, given)) if t_k < t => c.outputs_after_step(t, inputs, t_k, &given),
        _ => c.outputs(t, inputs),
    }
}

impl AdaptiveController {
    fn controller(&self) -> Result<&Controller, String> {
        self.controller
            .as_ref()
            .ok_or_else(|| "the controller is not initialized".into())
    }

    /// The inputs as the stretch compares them: the six Reals and mass_known.
    fn stretch_key(&self) -> [f64; 7] {
        let i = self.inputs();
        [
            i.x,
            i.v,
            i.a,
            i.x_ref,
            i.v_ref,
            i.a_ref,
            self.get(C::MassKnown),
        ]
    }
}

/// Model exchange: the controller's continuous-time view (`Controller::continuous_rates` and
/// its time event), with the inputs as they are set.
impl ModelExchange for AdaptiveController {
    fn continuous_states(&self, x: &mut [f64]) {
        let mut states = self.states;
        if let Some(c) = &self.controller {
            c.write_continuous_states(&mut states);
        }
        x.copy_from_slice(&states);
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.computed_u = None;
        let Some(c) = &mut self.controller else {
            return Err("the controller is not initialized".into());
        };
        let x: &[f64; NX] = x
            .try_into()
            .map_err(|_| format!("{} states, the controller has {NX}", x.len()))?;
        c.read_continuous_states(x)?;
        self.states = *x;
        Ok(())
    }

    fn derivatives(&self, t: f64, dx: &mut [f64]) -> Result<(), String> {
        let c = self.controller()?;
        let dx: &mut [f64; NX] = dx
            .try_into()
            .map_err(|_| format!("the controller has {NX} states"))?;
        let start = self.stretch_time.unwrap_or(t);
        c.continuous_rates(t, &self.inputs(), start, dx)
            .map_err(|e| e.to_string())?;
        if let Some(k) = dx.iter().position(|r| !r.is_finite()) {
            let mut states = self.states;
            c.write_continuous_states(&mut states);
            let name = crate::controller::STATE_NAMES[k];
            let mut msg = format!(
                "der(states.{name}) = {:?}: a rate beyond the range of a double, from states \
                 too large to evaluate (states.{name} = {:e})",
                dx[k], states[k]
            );
            if let Some(found) = self.watch.finding() {
                msg = format!("{msg}; {found}");
            }
            return Err(msg);
        }
        Ok(())
    }

    fn watch_derivatives(&mut self, t: f64, dx: &[f64], log: &mut Log) {
        let (Some(c), Ok(dx)) = (&self.controller, <&[f64; NX]>::try_from(dx)) else {
            return;
        };
        let (filters, n) = crate::step_watch::filters(c.params());
        if let Some(found) = self.watch.observe(t, dx, &filters[..n]) {
            log.warning(format_args!("{found}"));
        }
    }

    fn next_time_event(&self, t: f64) -> Option<f64> {
        self.controller.as_ref()?.next_time_event(t)
    }

    fn enter_stretch(&mut self, t: f64) -> bool {
        self.computed_u = None;
        let key = self.stretch_key();
        let known = key[6] != 0.0;
        let Some(c) = &mut self.controller else {
            return false;
        };
        let mode = |at: Option<f64>, known: bool| at.map(|at| c.calibrates_from(at, known));
        let mode_changed =
            mode(self.stretch_time, self.stretch_inputs[6] != 0.0) != mode(Some(t), known);
        if let Some(vi) = c.case_vi_mut() {
            vi.set_mass_known(known);
        }
        let reset = c.enter_stretch(t);
        let inputs_changed = self.stretch_inputs != key;
        self.stretch_time = Some(t);
        self.stretch_inputs = key;
        mode_changed || reset || inputs_changed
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

    /// A doStep holds the u of the master's read only while nothing that u depends on changed:
    /// stepped with a read of u before every step, and with x and a set anew after some of
    /// the reads, each case lands on the state of the same steps taken without any read, bit
    /// for bit (a stale u would move it at the first set after a read).
    #[test]
    fn a_step_holds_the_u_of_its_own_inputs_whether_or_not_u_was_read() {
        for case in ControlCase::ALL {
            let make = || {
                let mut m = <AdaptiveController as Model>::new();
                m.values_mut()[C::Case.index()] = case.index() as f64;
                m.configure(0.0, &mut Log::silent()).unwrap();
                m
            };
            let (mut read, mut unread) = (make(), make());
            for k in 0..300 {
                let t = k as f64 * 1e-3;
                for m in [&mut read, &mut unread] {
                    m.values_mut()[C::X.index()] = 0.01 * (0.05 * k as f64).sin();
                    m.values_mut()[C::Vel.index()] = 5e-4 * (0.05 * k as f64).cos();
                }
                read.update_outputs(t);
                if k % 3 == 0 {
                    for m in [&mut read, &mut unread] {
                        m.values_mut()[C::X.index()] += 1e-4;
                        m.values_mut()[C::A.index()] = 0.3;
                    }
                }
                read.do_step(t, 1e-3, &mut Log::silent()).unwrap();
                unread.do_step(t, 1e-3, &mut Log::silent()).unwrap();
            }
            let (mut a, mut b) = (Vec::new(), Vec::new());
            read.save_internal(&mut a);
            unread.save_internal(&mut b);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "case {case}");
        }
    }

    #[test]
    fn the_state_vector_is_the_declared_one() {
        let md = description();
        let layout: Vec<(u32, u32)> = md.derivatives().map(|(d, _, s)| (d, s)).collect();
        let declared: Vec<(u32, u32)> = (0..NX)
            .map(|k| (DERIVATIVE_VARS[k].vr(), STATE_VARS[k].vr()))
            .collect();
        assert_eq!(layout, declared);
        for (k, name) in crate::controller::STATE_NAMES.iter().enumerate() {
            assert_eq!(STATE_VARS[k].spec().name, format!("states.{name}"));
        }
    }
}
