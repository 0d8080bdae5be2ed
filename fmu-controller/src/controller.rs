//! The controller of sec. 3 for all five cases: outputs at a communication point and the
//! integration of its states over a communication step.
//!
//! # Sampled-data semantics
//! At a communication point t_k the master sets x, v, a (and, with an external reference,
//! x_ref, v_ref, a_ref) and reads `u(t_k)`, computed from the states at t_k and the inputs at t_k
//! (direct feedthrough from x and v). The plant then receives u(t_k) held over [t_k, t_k + h]
//! (zero-order hold). Over that step [`Controller::step`] integrates the controller states with
//! the held u_k driving the u_f filter and the mass estimator's regressor (u_k is what the plant
//! actually receives), the reference xd(t) evaluated continuously, a held, and x, v extended by
//! their measured derivatives, x(t) = x_k + v_k dt + a_k dt^2/2, v(t) = v_k + a_k dt
//! ([`crate::params::MeasurementHold::Extrapolated`], default) or held
//! ([`crate::params::MeasurementHold::Held`]).
//! As h -> 0 both are the continuous closed loop of the paper. In case VI the outputs after a
//! step, until new inputs are set, are those of the step's end
//! ([`Controller::outputs_after_step`]), so that a master that reads u before it sets the new
//! measurements (Jacobi) gives the plant the u of the present.
//!
//! Why extrapolate: the observer's output F_hat = ... + sigma1 dz_hat/dt contains sigma1 k e
//! (316 N/m with Table 1). The stiff z_hat settles inside each step to the e the states were
//! given; if that is x_k - xd(t), the e measured at t_{k+1} differs from it by v h, and u jumps by
//! sigma1 k v h (~0.1 N at 0.3 m/s, h = 1 ms, against a friction of ~1 N). Measured on the
//! paper's 30 s scenario with a LuGre test plant (tests/common), RMS tracking error against the
//! h = 10 us loop: with x, v held, h = 1 ms is 25% (III), 12% (IV), 24% (V) low; extrapolated,
//! h = 1 ms is within 0.5% and h = 5 ms within 3.5% in every case.

use crate::case_vi::CaseVi;
use crate::dynamics::{self, ControllerOde, Held, N, Q, THETA1_HAT, THETA2_HAT, U_F, W, Z_HAT};
use crate::filters;
use crate::hold::Measured;
pub use crate::interface::{ControllerError, ControllerInputs, ControllerOutputs, StepReport};
use crate::law;
use crate::observer::NominalFriction;
use crate::params::{ControlCase, ControllerParams, MeasurementHold};
use crate::projection;
use crate::protection;
use crate::reference::{RefSample, Reference};
use nalgebra::SVector;
use ode::{Limits, Rosenbrock, Tolerance};

mod continuous;
pub use continuous::{NX, STATE_NAMES, initial_continuous_states};

/// The adaptive position controller. `Clone` is a complete snapshot (FMU state).
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    params: ControllerParams,
    friction: NominalFriction,
    y: SVector<f64, N>,
    solver: Rosenbrock<N>,
    tol: Tolerance<N>,
    limits: Limits,
    /// Case VI's own states and integrator (`None` in I-V, whose states are `y`).
    vi: Option<CaseVi>,
}

impl Controller {
    pub fn new(params: ControllerParams) -> Result<Self, String> {
        params.validate()?;
        let tol = dynamics::tolerance(&params);
        let limits = Limits {
            max_steps: params.max_substeps,
            h_min: 0.0,
        };
        let vi = (params.case == ControlCase::MassFrictionEstimator).then(|| CaseVi::new(&params));
        Ok(Controller {
            vi,
            friction: NominalFriction::from_params(&params),
            y: initial_state(&params),
            solver: Rosenbrock::with_stepping(params.stepping),
            tol,
            limits,
            params,
        })
    }

    /// Back to the initial state (as after `new`).
    pub fn reset(&mut self) {
        self.y = initial_state(&self.params);
        self.solver.reset();
        if let Some(vi) = &mut self.vi {
            vi.reset(&self.params);
        }
    }

    /// Case VI's part (`None` in I-V).
    pub fn case_vi(&self) -> Option<&CaseVi> {
        self.vi.as_ref()
    }

    pub fn case_vi_mut(&mut self) -> Option<&mut CaseVi> {
        self.vi.as_mut()
    }

    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// Steps a copy of the controller once from `t` (1 ms, `inputs` held, u of those inputs)
    /// and drops it: the code and data of a step are then in the caches when the first real
    /// step comes. With fixed-cost stepping the first doStep after initialization otherwise
    /// runs cold, at two to three times the cost of the others. The controller itself is
    /// unchanged.
    pub fn warm_up(&self, t: f64, inputs: &ControllerInputs) {
        let mut copy = self.clone();
        let u = copy.outputs(t, inputs).u;
        let _ = std::hint::black_box(copy.step(t, 1e-3, inputs, u));
    }

    /// The states in the order of [`dynamics`]: w, z_hat, theta1_hat, u_f, q, theta2_hat.
    pub fn states(&self) -> [f64; N] {
        self.y.into()
    }

    /// What an FMU state must save beyond the parameters: the six states, then the
    /// integrator's step-size memory (NaN when it has none yet).
    pub fn dynamic_state(&self) -> [f64; N + 1] {
        let mut s = [0.0; N + 1];
        s[..N].copy_from_slice(self.y.as_slice());
        s[N] = self.solver.h_next().unwrap_or(f64::NAN);
        s
    }

    /// Restores [`Controller::dynamic_state`]; refuses non-finite states.
    pub fn restore_dynamic_state(&mut self, s: [f64; N + 1]) -> Result<(), String> {
        if !s[..N].iter().all(|x| x.is_finite()) {
            return Err(format!("controller state {:?} is not finite", &s[..N]));
        }
        if !(s[N].is_nan() || (s[N].is_finite() && s[N] > 0.0)) {
            return Err(format!(
                "step-size memory {} is neither NaN nor positive",
                s[N]
            ));
        }
        self.y = SVector::from_column_slice(&s[..N]);
        self.solver.set_h_next((!s[N].is_nan()).then_some(s[N]));
        Ok(())
    }

    /// A copy with the states replaced (order of [`Controller::states`]), so that the loop can
    /// also be integrated as one continuous system.
    pub fn with_states(&self, y: [f64; N]) -> Controller {
        Controller {
            y: SVector::from(y),
            ..self.clone()
        }
    }

    /// The outputs at time `t` for the inputs at `t` (clamped into their validity ranges).
    pub fn outputs(&self, t: f64, raw: &ControllerInputs) -> ControllerOutputs {
        let (p, f, y) = (&self.params, &self.friction, &self.y);
        let inputs = &protection::condition(&p.protection, raw).0;
        let rs = self.reference_sample(t, inputs);
        let u_max = p.protection.u_max;
        if let Some(vi) = &self.vi {
            return clamp_u(vi.outputs(p, inputs.x, inputs.v, &rs), u_max);
        }
        let e = inputs.x - rs.xd;
        let e_dot = inputs.v - rs.xd_dot;
        let r = f.rate(inputs.v);
        let free = f.z_hat_dot(inputs.v, r, y[THETA1_HAT], y[Z_HAT], p.k, e);
        let z_max = protection::z_hat_bound(p);
        let z_hat_dot = protection::project_z_hat(z_max, y[Z_HAT], free).0;
        let f_hat = if p.case.compensates_friction() {
            f.f_hat(y[Z_HAT], z_hat_dot, inputs.v)
        } else {
            0.0
        };
        let m = law::masses(p.case, p.M0, y[THETA1_HAT], y[THETA2_HAT]);
        let h_e = law::h_of_e(p, e, e_dot, y[W]);
        ControllerOutputs {
            u: law::control(p.case, &m, h_e, rs.xd_ddot, f_hat).clamp(-u_max, u_max),
            e,
            x_ref: rs.xd,
            F_hat: f_hat,
            z_hat: y[Z_HAT],
            theta1_hat: y[THETA1_HAT],
            theta2_hat: y[THETA2_HAT],
            M_hat: m.gain,
            z_m: y[U_F] - filters::a_f(f, m.filter, inputs.v, y[Q]),
        }
    }

    /// Case VI: the outputs at `t` after a step from `t_k` < `t` that integrated with the inputs
    /// `stepped`, the inputs now being `raw`. Each measurement the master has not set anew since
    /// (x, v, and an external reference's x_ref, v_ref, a_ref) is the step's extension of it to
    /// `t`; one set anew is taken as set. A master that reads u before it sets the new
    /// measurements (Jacobi; Gauss-Seidel, the controller first) then gives the plant the u of
    /// the measurement at `t` to second order in h, not of the one a step old: through the
    /// observer's sigma1 (v - k e) the old one is short by about sigma1 (a - k v) h, an inertia
    /// and a negative damping the plant does not have. Input by input, so that an output moves
    /// only with the inputs its declared dependencies name (setting `a` changes no output). A
    /// master that has set every input anew gets [`Controller::outputs`] exactly. Cases I-V:
    /// [`Controller::outputs`].
    pub fn outputs_after_step(
        &self,
        t: f64,
        raw: &ControllerInputs,
        t_k: f64,
        stepped: &ControllerInputs,
    ) -> ControllerOutputs {
        let Some(vi) = &self.vi else {
            return self.outputs(t, raw);
        };
        let p = &self.params;
        let pr = &p.protection;
        let now = &protection::condition(pr, raw).0;
        let then = &protection::condition(pr, stepped).0;
        let held = self.held(t_k, then, 0.0, p.measurement_hold);
        // Extended over a long step, x and v (and an external reference) may leave the ranges
        // the inputs are clamped into: clamped again, the outputs keep their declared bounds.
        let ms = held.measured.at(t);
        let pick = |same: bool, extended: f64, set: f64, max: f64| {
            if same { extended.clamp(-max, max) } else { set }
        };
        let x = pick(raw.x == stepped.x, ms.x, now.x, pr.x_max);
        let v = pick(raw.v == stepped.v, ms.v, now.v, pr.v_max);
        let ref_same = [
            raw.x_ref == stepped.x_ref,
            raw.v_ref == stepped.v_ref,
            raw.a_ref == stepped.a_ref,
        ];
        let rs = if p.external_reference && ref_same.contains(&true) {
            let ext = held.reference.at(t);
            RefSample {
                xd: pick(ref_same[0], ext.xd, now.x_ref, pr.x_max),
                xd_dot: pick(ref_same[1], ext.xd_dot, now.v_ref, pr.v_max),
                xd_ddot: if ref_same[2] { ext.xd_ddot } else { now.a_ref },
            }
        } else {
            self.reference_sample(t, now)
        };
        clamp_u(vi.outputs(p, x, v, &rs), pr.u_max)
    }

    /// Integrates the states over [t, t + h] with the inputs (clamped into their validity
    /// ranges) and the applied control `u_held` held (see the module docs). Normally
    /// `u_held = self.outputs(t, inputs).u`. Allocation-free; on `Err` the state is unchanged.
    pub fn step(
        &mut self,
        t: f64,
        h: f64,
        raw: &ControllerInputs,
        u_held: f64,
    ) -> Result<StepReport, ControllerError> {
        if !(t.is_finite() && h.is_finite() && h > 0.0) {
            return Err(ControllerError::InvalidStep { t, h });
        }
        check_inputs(raw, u_held)?;
        let (inputs, clamped) = protection::condition(&self.params.protection, raw);
        let u_held = u_held.clamp(-self.params.protection.u_max, self.params.protection.u_max);
        let held = self.held(t, &inputs, u_held, self.params.measurement_hold);
        let p = &self.params;
        if let Some(vi) = &mut self.vi {
            let report = vi.step(p, held, t, h, &self.limits)?;
            return Ok(StepReport { clamped, ..report });
        }
        let sys = ControllerOde::new(p, held);
        let mut y = self.y;
        let mut solver = self.solver.clone();
        let stats = solver
            .integrate(&sys, t, t + h, &mut y, &self.tol, &self.limits)
            .map_err(|source| ControllerError::Integration { t, h, source })?;
        y[THETA1_HAT] = projection::clamp(&p.theta1_projection, y[THETA1_HAT]);
        y[THETA2_HAT] = projection::clamp(&p.theta2_projection, y[THETA2_HAT]);
        let z_max = protection::z_hat_bound(p);
        y[Z_HAT] = y[Z_HAT].clamp(-z_max, z_max);
        let t1 = t + h;
        match p.case {
            ControlCase::AdaptiveScaledGain if y[THETA1_HAT] <= 0.0 => {
                return Err(ControllerError::NonPositiveEstimate {
                    name: "theta1_hat",
                    value: y[THETA1_HAT],
                    t: t1,
                });
            }
            ControlCase::MassEstimator if y[THETA2_HAT] <= 0.0 => {
                return Err(ControllerError::NonPositiveEstimate {
                    name: "theta2_hat",
                    value: y[THETA2_HAT],
                    t: t1,
                });
            }
            _ => {}
        }
        let at_bound =
            |pr: &crate::params::Projection, v: f64| pr.enabled && (v <= pr.min || v >= pr.max);
        let report = StepReport {
            stats,
            theta1_at_bound: at_bound(&p.theta1_projection, y[THETA1_HAT]),
            theta2_at_bound: at_bound(&p.theta2_projection, y[THETA2_HAT]),
            clamped,
        };
        self.y = y;
        self.solver = solver;
        Ok(report)
    }

    /// The inputs of a step from `t` as the state equations take them: the (conditioned)
    /// measurements extended by `mode`, the applied control `u`, the reference.
    fn held(&self, t: f64, inputs: &ControllerInputs, u: f64, mode: MeasurementHold) -> Held {
        Held {
            measured: Measured {
                t_k: t,
                x: inputs.x,
                v: inputs.v,
                a: inputs.a,
                mode,
            },
            u,
            reference: self.reference(t, inputs),
        }
    }

    /// The inputs of the instant `t` as the state equations take them, with nothing held: the
    /// measurements as they are and the control `u` (for a loop integrated as one continuous
    /// system).
    pub fn instant(&self, t: f64, inputs: &ControllerInputs, u: f64) -> Held {
        self.held(t, inputs, u, MeasurementHold::Held)
    }

    /// The reference over a step starting at `t_k`.
    fn reference(&self, t_k: f64, inputs: &ControllerInputs) -> Reference {
        let p = &self.params;
        if p.external_reference {
            Reference::External {
                t_k,
                x_ref: inputs.x_ref,
                v_ref: inputs.v_ref,
                a_ref: inputs.a_ref,
            }
        } else {
            Reference::Sinusoid {
                offset: p.ref_offset,
                amplitude: p.ref_amplitude,
                omega: p.ref_omega,
                phase: p.ref_phase,
            }
        }
    }

    fn reference_sample(&self, t: f64, inputs: &ControllerInputs) -> RefSample {
        self.reference(t, inputs).at(t)
    }
}

fn clamp_u(out: ControllerOutputs, u_max: f64) -> ControllerOutputs {
    ControllerOutputs {
        u: out.u.clamp(-u_max, u_max),
        ..out
    }
}

fn initial_state(p: &ControllerParams) -> SVector<f64, N> {
    let mut y = SVector::<f64, N>::zeros();
    y[Z_HAT] = p.z_hat0;
    y[THETA1_HAT] = p.theta1_hat0;
    y[THETA2_HAT] = p.theta2_hat0;
    // w, u_f and q start at rest, matching a plant at rest with u = 0.
    y
}

fn check_inputs(i: &ControllerInputs, u_held: f64) -> Result<(), ControllerError> {
    let named = [
        ("x", i.x),
        ("v", i.v),
        ("a", i.a),
        ("x_ref", i.x_ref),
        ("v_ref", i.v_ref),
        ("a_ref", i.a_ref),
        ("u_held", u_held),
    ];
    for (name, value) in named {
        if !value.is_finite() {
            return Err(ControllerError::NonFiniteInput { name, value });
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "controller_tests.rs"]
mod tests;
