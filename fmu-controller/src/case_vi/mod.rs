//! Case VI: a mass estimator that converges, beyond the paper's five schemes.
//!
//! The control law is case V's, u = -M_hat H(s) e + M_hat xd'' + F_hat, with the observer of
//! eq 16 run at the normal-force scale the estimates imply, theta1_hat = M0 / (kF_hat M_hat),
//! instead of eq 17's adaptation. The estimates come from the sliding-friction regression of
//! [`law`]: a friction level kF_hat calibrated while the mass is known (M_hat = M0: t < cal_T or
//! the input `mass_known`), then the mass M_hat by a normalised, projected gradient law, gated
//! off in presliding. [`dynamics`] holds the state equations; [`CaseVi`] integrates them.

pub mod dynamics;
pub mod law;

use crate::dynamics::Held;
use crate::interface::{ControllerError, ControllerOutputs, StepReport};
use crate::law as control;
use crate::observer::NominalFriction;
use crate::params::ControllerParams;
pub use crate::params::ViParams;
use crate::reference::RefSample;
pub use dynamics::{AF, FF, KF_HAT, M_HAT, NV, ViOde, W, YF, Z_HAT};
use nalgebra::SVector;
use ode::{EventError, Limits, Rosenbrock, TimeEventSystem, Tolerance, integrate_across_events};

/// Case VI's states, their integrator and the calibration input. `Clone` is a snapshot.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseVi {
    y: SVector<f64, NV>,
    solver: Rosenbrock<NV>,
    tol: Tolerance<NV>,
    /// The input `mass_known`: the bench says the mover carries no load (M = M0).
    mass_known: bool,
}

impl CaseVi {
    pub fn new(p: &ControllerParams) -> Self {
        CaseVi {
            y: initial_state(&p.vi),
            solver: Rosenbrock::with_stepping(p.stepping),
            tol: dynamics::tolerance(p),
            mass_known: false,
        }
    }

    pub fn reset(&mut self, p: &ControllerParams) {
        self.y = initial_state(&p.vi);
        self.solver.reset();
    }

    /// The states in the order of [`dynamics`]: w, z_hat, yf, af, ff, M_hat, kF_hat.
    pub fn states(&self) -> [f64; NV] {
        self.y.into()
    }

    /// A copy with the states replaced, for the continuous loop.
    pub fn with_states(&self, y: [f64; NV]) -> CaseVi {
        CaseVi {
            y: SVector::from(y),
            ..self.clone()
        }
    }

    pub fn set_mass_known(&mut self, known: bool) {
        self.mass_known = known;
    }

    pub fn mass_known(&self) -> bool {
        self.mass_known
    }

    /// Whether the estimator calibrates (M_hat held at M0, kF_hat adapting) at time `t`.
    pub fn calibrating(&self, vi: &ViParams, t: f64) -> bool {
        self.mass_known || t < vi.cal_T
    }

    /// The friction-level estimate kF_hat.
    pub fn kf_hat(&self) -> f64 {
        self.y[KF_HAT]
    }

    /// The states and the step-size memory (NaN when it has none), for an FMU state.
    pub fn dynamic_state(&self) -> [f64; NV + 1] {
        let mut s = [0.0; NV + 1];
        s[..NV].copy_from_slice(self.y.as_slice());
        s[NV] = self.solver.h_next().unwrap_or(f64::NAN);
        s
    }

    pub fn restore_dynamic_state(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != NV + 1 || !s[..NV].iter().all(|x| x.is_finite()) {
            return Err(format!(
                "case VI state {s:?}: expected {} finite values",
                NV + 1
            ));
        }
        self.y = SVector::from_column_slice(&s[..NV]);
        self.solver
            .set_h_next((s[NV].is_finite() && s[NV] > 0.0).then_some(s[NV]));
        Ok(())
    }

    /// The outputs at `t` for the measured x, v and the reference sample there.
    pub fn outputs(
        &self,
        p: &ControllerParams,
        x: f64,
        v: f64,
        rs: &RefSample,
    ) -> ControllerOutputs {
        let (f, y) = (NominalFriction::from_params(p), &self.y);
        let e = x - rs.xd;
        let theta1 = dynamics::theta1_hat(p.M0, y);
        let free = f.z_hat_dot(v, f.rate(v), theta1, y[Z_HAT], p.k, e);
        let z_max = crate::protection::z_hat_bound(p);
        let z_hat_dot = crate::protection::project_z_hat(z_max, y[Z_HAT], free).0;
        let f_hat = f.f_hat(y[Z_HAT], z_hat_dot, v);
        let m_hat = y[M_HAT];
        let h_e = control::h_of_e(p, e, v - rs.xd_dot, y[W]);
        ControllerOutputs {
            u: -m_hat * h_e + m_hat * rs.xd_ddot + f_hat,
            e,
            x_ref: rs.xd,
            F_hat: f_hat,
            z_hat: y[Z_HAT],
            theta1_hat: theta1,
            theta2_hat: 1.0 / m_hat,
            M_hat: m_hat,
            z_m: 0.0,
        }
    }

    /// Integrates over [t, t + h] with the inputs held (`held`): the continuous-time system
    /// [`ViSystem`] across its time event, the end of the calibration window, when it falls
    /// inside the step. Allocation-free; on `Err` the state is unchanged.
    pub fn step(
        &mut self,
        p: &ControllerParams,
        held: Held,
        t: f64,
        h: f64,
        limits: &Limits,
    ) -> Result<StepReport, ControllerError> {
        let vi = &p.vi;
        let sys = ViSystem {
            p,
            held,
            mass_known: self.mass_known,
        };
        let mut y = self.y;
        let mut solver = self.solver.clone();
        let stats = integrate_across_events(
            &mut solver,
            &sys,
            (t, t + h),
            &mut y,
            &self.tol,
            limits.max_steps,
        )
        .map_err(|e| match e {
            EventError::Solver { error, .. } => ControllerError::Integration {
                t,
                h,
                source: error,
            },
            EventError::Model { error, .. } => match error {},
        })?
        .stats;
        y[M_HAT] = y[M_HAT].clamp(vi.M_min, vi.M_max);
        let z_max = crate::protection::z_hat_bound(p);
        y[Z_HAT] = y[Z_HAT].clamp(-z_max, z_max);
        y[KF_HAT] = y[KF_HAT].clamp(vi.kF_min, vi.kF_max);
        self.y = y;
        self.solver = solver;
        Ok(StepReport {
            stats,
            theta1_at_bound: false,
            theta2_at_bound: y[M_HAT] <= vi.M_min || y[M_HAT] >= vi.M_max,
            // The caller knows which inputs it clamped.
            clamped: Default::default(),
        })
    }
}

impl CaseVi {
    /// Model exchange: the rates at `t` of [`ViSystem`]'s stretch that began at
    /// `stretch_start`, with the inputs of the instant in `held`.
    pub fn rates(
        &self,
        p: &ControllerParams,
        held: Held,
        t: f64,
        stretch_start: f64,
    ) -> SVector<f64, NV> {
        let calibrating = calibrating(&p.vi, self.mass_known, stretch_start);
        ode::OdeSystem::rhs(&ViOde::new(p, &p.vi, held, calibrating), t, &self.y)
    }

    /// The end of the calibration window, if it lies after `t` and before `t_end`.
    pub fn next_time_event(&self, p: &ControllerParams, t: f64, t_end: f64) -> Option<f64> {
        calibration_end(&p.vi, self.mass_known, t, t_end)
    }

    /// Model exchange: entering the stretch that begins at `t` (calibrating means M_hat = M0,
    /// as [`ViSystem::on_entry`]); returns whether the state changed.
    pub fn enter_stretch(&mut self, p: &ControllerParams, t: f64) -> bool {
        let before = self.y[M_HAT];
        if calibrating(&p.vi, self.mass_known, t) {
            self.y[M_HAT] = p.M0;
        }
        self.y[M_HAT] != before
    }
}

/// Case VI as a continuous-time system with one time event, the end of the calibration window
/// (unless `mass_known` holds it open): while calibrating the mass is known, M_hat = M0.
struct ViSystem<'a> {
    p: &'a ControllerParams,
    held: Held,
    mass_known: bool,
}

impl ViSystem<'_> {
    fn calibrating(&self, t: f64) -> bool {
        calibrating(&self.p.vi, self.mass_known, t)
    }
}

/// Whether the stretch that begins at `t` calibrates.
fn calibrating(vi: &ViParams, mass_known: bool, t: f64) -> bool {
    mass_known || t < vi.cal_T
}

/// The end of the calibration window if it lies after `t` and before `t_end`.
fn calibration_end(vi: &ViParams, mass_known: bool, t: f64, t_end: f64) -> Option<f64> {
    (!mass_known && t < vi.cal_T && vi.cal_T < t_end).then_some(vi.cal_T)
}

impl<'a> TimeEventSystem<NV> for ViSystem<'a> {
    type Stretch = ViOde<'a>;
    type Error = std::convert::Infallible;

    fn stretch(&self, t: f64) -> Result<ViOde<'a>, Self::Error> {
        let p = self.p;
        Ok(ViOde::new(p, &p.vi, self.held, self.calibrating(t)))
    }

    fn next_time_event(&self, t: f64, t_end: f64) -> Option<f64> {
        calibration_end(&self.p.vi, self.mass_known, t, t_end)
    }

    /// Calibration means the mass is known to be M0.
    fn on_entry(&self, t: f64, y: &mut SVector<f64, NV>) {
        if self.calibrating(t) {
            y[M_HAT] = self.p.M0;
        }
    }
}

fn initial_state(vi: &ViParams) -> SVector<f64, NV> {
    let mut y = SVector::<f64, NV>::zeros();
    y[M_HAT] = vi.M_hat0;
    y[KF_HAT] = vi.kF_hat0;
    y
}

#[cfg(test)]
#[path = "step_tests.rs"]
mod step_tests;
