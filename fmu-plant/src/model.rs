//! The mover (paper eq 1-6) as plain Rust: parameters, the ODE, and the communication step.
//!
//! ```text
//! M(t) dv/dt = u - F,   dx/dt = v,   state y = [x, v, z]
//! F = sigma0 z + sigma1 dz/dt + sigma2 v,   dz/dt = v - theta sigma0 |v| / g(v) z
//! theta = M0 / M(t)
//! ```
//!
//! A step integrates over [t, t + h] with u and m_ext held, with the stiff integrator RODAS4
//! (the bristle rate theta sigma0 |v|/g(v) reaches 1e5 1/s at 1 m/s), stopping exactly at each
//! load-step time inside the interval, where M jumps while x, v and z stay continuous.

use crate::load::LoadSchedule;
use crate::lugre::LugreParams;
use nalgebra::{Matrix3, SVector, Vector3};
use ode::{
    EventError, OdeError, OdeSystem, Rosenbrock, Stats, Stepping, TimeEventSystem, Tolerance,
    integrate_across_events,
};
use std::fmt;

/// Default relative tolerance of the integrator (see [`PlantParams::tolerance`]).
///
/// Tuned on open-loop profiles (sticking, presliding across the load steps, break-away,
/// reversals, push-and-brake; 30 s each, communication steps 1e-4, 1e-3 and 1e-2 s) against
/// DOPRI5 at rtol 1e-12: the worst deviation was 5e-8 m in x and 2e-8 m/s in v, 20 times inside
/// the 1e-6 requirement, at about 1.02 integrator steps per 1 ms step and 4 per 10 ms step.
/// rtol = 1e-6 took about 30% fewer steps at 10 ms but came within 2% of the 1e-6 m bound at
/// break-away (an instability: the Stribeck curve's falling branch amplifies any error made
/// there); 1 ms steps cost one integrator step either way.
pub const DEFAULT_RTOL: f64 = 1e-7;

/// Absolute-tolerance scales: atol = rtol * scale for x [m] and v [m/s].
///
/// x is integrated as the displacement within the step (see [`Plant::step`]), so its scale
/// hardly matters; v's must be small enough that near rest (sticking, break-away) the error test
/// still asks for ~1e-9 m/s.
pub const X_SCALE: f64 = 1e-2;
/// See [`X_SCALE`].
pub const V_SCALE: f64 = 1e-2;
/// z's scale in units of the largest steady bristle deflection Fs / sigma0 (15 um with Table 1),
/// so the tolerance follows the parameters: atol_z = rtol * Z_SCALE_FACTOR * Fs / sigma0.
/// Tighter (1) cost 10% more steps at 10 ms for no gain in x or v.
pub const Z_SCALE_FACTOR: f64 = 10.0;

/// Most steps per doStep that fixed-cost stepping accepts: a bound on the work of one call
/// that a master cannot lift by a parameter (1000 RODAS4 steps of the plant take about 0.4 ms).
pub const MAX_FIXED_SUBSTEPS: u32 = 1000;

/// Plant parameters; `Default` is the paper's Table 1 and sec. 4 scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams {
    pub lugre: LugreParams,
    /// Initial mass M(0) [kg], also the normalisation of theta = M0 / M(t).
    pub m0: f64,
    pub load: LoadSchedule,
    /// Initial position [m].
    pub x0: f64,
    /// Initial velocity [m/s].
    pub v0: f64,
    /// Initial bristle deflection [m].
    pub z0: f64,
    /// Relative tolerance of the integrator; absolute tolerances follow from it.
    pub rtol: f64,
    /// Most integrator steps (accepted + rejected) in one communication step (error-controlled
    /// stepping only).
    pub max_substeps: u32,
    /// Error-controlled (default) or fixed-cost stepping inside a communication step.
    pub stepping: Stepping,
}

impl Default for PlantParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl PlantParams {
    /// The paper's Table 1 and sec. 4 scenario, at rest at the origin: the one source of the
    /// plant's defaults, both of `Default` and of the FMU's start values.
    pub const DEFAULT: PlantParams = PlantParams {
        lugre: LugreParams::TABLE1,
        m0: 1.0,
        load: LoadSchedule::PAPER,
        x0: 0.0,
        v0: 0.0,
        z0: 0.0,
        rtol: DEFAULT_RTOL,
        max_substeps: 100_000,
        stepping: Stepping::Adaptive,
    };

    /// Checks every parameter; the message names the parameter and its value.
    pub fn validate(&self) -> Result<(), String> {
        self.lugre.validate()?;
        self.load.validate(self.m0, 0.0)?;
        for (name, value) in [("x0", self.x0), ("v0", self.v0), ("z0", self.z0)] {
            if !value.is_finite() {
                return Err(format!("{name} = {value}: must be finite"));
            }
        }
        if !(self.rtol.is_finite() && self.rtol >= 1e-14 && self.rtol <= 1e-2) {
            return Err(format!("rtol = {}: must be in [1e-14, 1e-2]", self.rtol));
        }
        if self.max_substeps == 0 {
            return Err("max_substeps = 0: must be >= 1".into());
        }
        if let Stepping::Fixed { substeps } = self.stepping
            && !(1..=MAX_FIXED_SUBSTEPS).contains(&substeps)
        {
            return Err(format!(
                "fixed_substeps = {substeps}: must be in [1, {MAX_FIXED_SUBSTEPS}]"
            ));
        }
        Ok(())
    }

    /// Integrator tolerance: rtol, and atol = rtol * [X_SCALE, V_SCALE, Z_SCALE_FACTOR Fs/sigma0].
    pub fn tolerance(&self) -> Tolerance<3> {
        let z_scale = Z_SCALE_FACTOR * self.lugre.fs / self.lugre.sigma0;
        Tolerance {
            rtol: self.rtol,
            atol: [
                self.rtol * X_SCALE,
                self.rtol * V_SCALE,
                self.rtol * z_scale,
            ],
        }
    }
}

/// The mover's ODE for one stretch with constant inputs and mass: y = [x, v, z].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoverDynamics {
    pub lugre: LugreParams,
    /// M [kg] over the stretch.
    pub mass: f64,
    /// theta = M0 / M.
    pub theta: f64,
    /// Thrust u [N].
    pub u: f64,
}

impl OdeSystem<3> for MoverDynamics {
    fn rhs(&self, _t: f64, y: &SVector<f64, 3>) -> SVector<f64, 3> {
        let (v, z) = (y[1], y[2]);
        let z_dot = self.lugre.z_dot(self.theta, v, z);
        let p = &self.lugre;
        let friction = p.sigma0 * z + p.sigma1 * z_dot + p.sigma2 * v;
        // A product by 1/mass, which does not depend on the state: a division here would sit on
        // the chain from one RODAS4 stage to the next.
        Vector3::new(v, (self.u - friction) * (1.0 / self.mass), z_dot)
    }

    fn jacobian(&self, _t: f64, y: &SVector<f64, 3>) -> Matrix3<f64> {
        let (v, z) = (y[1], y[2]);
        let (dzd_dv, dzd_dz) = self.lugre.z_dot_partials(self.theta, v, z);
        // friction_partials from these (it would evaluate z_dot_partials, and its exp,
        // again): the same numbers.
        let p = &self.lugre;
        let (df_dv, df_dz) = (p.sigma1 * dzd_dv + p.sigma2, p.sigma0 + p.sigma1 * dzd_dz);
        let m = self.mass;
        #[rustfmt::skip]
        let j = Matrix3::new(
            0.0, 1.0,          0.0,
            0.0, -df_dv / m,   -df_dz / m,
            0.0, dzd_dv,       dzd_dz,
        );
        j
    }

    /// Inputs are held over a stretch: f does not depend on t.
    fn time_derivative(&self, _t: f64, _y: &SVector<f64, 3>) -> SVector<f64, 3> {
        Vector3::zeros()
    }
}

/// The plant with its inputs held, as a continuous-time system with time events (the load
/// steps): the one model the co-simulation step integrates and model exchange exposes.
#[derive(Clone, Copy, Debug)]
pub struct HeldPlant<'a> {
    pub params: &'a PlantParams,
    /// Thrust u [N].
    pub u: f64,
    /// Load input m_load [kg].
    pub m_ext: f64,
}

impl TimeEventSystem<3> for HeldPlant<'_> {
    type Stretch = MoverDynamics;
    type Error = PlantError;

    /// The mover's ODE with the mass of the stretch after `t`; refused where that mass is not
    /// positive.
    fn stretch(&self, t: f64) -> Result<MoverDynamics, PlantError> {
        let mass = self.params.load.mass(self.params.m0, t, self.m_ext);
        if mass <= 0.0 || !mass.is_finite() {
            return Err(PlantError::NonPositiveMass { t, mass });
        }
        Ok(MoverDynamics {
            lugre: self.params.lugre,
            mass,
            theta: self.params.m0 / mass,
            u: self.u,
        })
    }

    /// The next load step after `t`.
    fn next_time_event(&self, t: f64, t_end: f64) -> Option<f64> {
        self.params.load.next_event(t, t_end)
    }
}

/// What one communication step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Stretches integrated (1 + load steps strictly inside the interval).
    pub segments: u32,
    /// Load-step times in (t, t + h]: the mass at t + h differs from the one at t.
    pub load_events: u32,
    /// Integrator work summed over the stretches.
    pub stats: Stats,
}

impl StepReport {
    /// Integrator steps taken, accepted + rejected.
    pub fn substeps(&self) -> u32 {
        self.stats.steps()
    }
}

/// Why a step was refused; the state is unchanged (the FMU returns fmi2Discard or fmi2Error).
#[derive(Clone, Debug, PartialEq)]
pub enum PlantError {
    /// t, h, u or m_ext is not finite, or h < 0.
    InvalidArgument { name: &'static str, value: f64 },
    /// M0 + load + m_ext is not positive at `t`.
    NonPositiveMass { t: f64, mass: f64 },
    /// The integrator failed on the stretch [t_start, t_end].
    Solver {
        t_start: f64,
        t_end: f64,
        error: OdeError,
    },
}

impl fmt::Display for PlantError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlantError::InvalidArgument { name, value } => {
                write!(f, "{name} = {value}: must be finite (and h >= 0)")
            }
            PlantError::NonPositiveMass { t, mass } => {
                write!(
                    f,
                    "mass M = {mass} kg at t = {t}: must be > 0 (check m_load)"
                )
            }
            PlantError::Solver {
                t_start,
                t_end,
                error,
            } => write!(
                f,
                "integration over [{t_start}, {t_end}] failed: {error} (state left at the \
                 start of the step; raise max_substeps or rtol, or shorten the step)"
            ),
        }
    }
}

impl std::error::Error for PlantError {}

/// Outputs at a communication point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantOutputs {
    pub x: f64,
    pub v: f64,
    /// (u - F) / M with the given u: direct feedthrough from u.
    pub a: f64,
    pub friction: f64,
    pub z: f64,
    /// dz/dt (eq. 5): with v and a, the state derivatives.
    pub z_dot: f64,
    pub mass: f64,
    pub theta: f64,
}

/// The mover: state, integrator (with its carried step size) and parameters.
/// `Clone` is a full snapshot (FMU state, rollback).
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    params: PlantParams,
    tol: Tolerance<3>,
    y: Vector3<f64>,
    solver: Rosenbrock<3>,
}

impl Plant {
    /// A plant at its initial state; checks the parameters and that the mass stays positive
    /// with the load input `m_ext` as it is at `t0`.
    pub fn new(params: PlantParams, t0: f64, m_ext: f64) -> Result<Self, String> {
        params.validate()?;
        if !t0.is_finite() {
            return Err(format!("start time = {t0}: must be finite"));
        }
        params.load.validate(params.m0, m_ext)?;
        Ok(Self {
            params,
            tol: params.tolerance(),
            y: Vector3::new(params.x0, params.v0, params.z0),
            solver: Rosenbrock::with_stepping(params.stepping),
        })
    }

    /// Replaces the tolerance derived from `params.rtol` (tuning and tests; the FMU uses the
    /// derived one).
    pub fn with_tolerance(mut self, tol: Tolerance<3>) -> Self {
        self.tol = tol;
        self
    }

    /// The integrator tolerance in use.
    pub fn tolerance(&self) -> &Tolerance<3> {
        &self.tol
    }

    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// Steps a copy of the plant once from `t` (1 ms, thrust 0, `m_ext`) and drops it: the code
    /// and data of a step are then in the caches when the first real step comes. With
    /// fixed-cost stepping the first doStep after initialization otherwise runs cold, at two to
    /// three times the cost of the others. The plant itself is unchanged.
    pub fn warm_up(&self, t: f64, m_ext: f64) {
        let mut copy = self.clone();
        let _ = std::hint::black_box(copy.step(t, 1e-3, 0.0, m_ext));
    }

    /// State [x, v, z].
    #[inline]
    pub fn state(&self) -> [f64; 3] {
        [self.y[0], self.y[1], self.y[2]]
    }

    /// What an FMU state must save beyond the parameters: [x, v, z, h_next] (h_next NaN when
    /// the integrator has no step-size memory yet).
    pub fn dynamic_state(&self) -> [f64; 4] {
        [
            self.y[0],
            self.y[1],
            self.y[2],
            self.solver.h_next().unwrap_or(f64::NAN),
        ]
    }

    /// Restores [`Plant::dynamic_state`]; refuses non-finite states.
    pub fn restore_dynamic_state(&mut self, s: [f64; 4]) -> Result<(), String> {
        if !s[..3].iter().all(|x| x.is_finite()) {
            return Err(format!("plant state {:?} is not finite", &s[..3]));
        }
        if !(s[3].is_nan() || (s[3].is_finite() && s[3] > 0.0)) {
            return Err(format!(
                "step-size memory {} is neither NaN nor positive",
                s[3]
            ));
        }
        self.y = Vector3::new(s[0], s[1], s[2]);
        self.solver.set_h_next((!s[3].is_nan()).then_some(s[3]));
        Ok(())
    }

    /// Back to the initial state; forgets the integrator's step size.
    pub fn reset(&mut self) {
        self.y = Vector3::new(self.params.x0, self.params.v0, self.params.z0);
        self.solver.reset();
    }

    /// M(t) with the load input `m_ext`.
    pub fn mass_at(&self, t: f64, m_ext: f64) -> f64 {
        self.params.load.mass(self.params.m0, t, m_ext)
    }

    /// theta(t) = M0 / M(t).
    pub fn theta_at(&self, t: f64, m_ext: f64) -> f64 {
        self.params.m0 / self.mass_at(t, m_ext)
    }

    /// The ODE in force just after `t` (mass right-continuous at load steps).
    pub fn dynamics(&self, t: f64, u: f64, m_ext: f64) -> MoverDynamics {
        let mass = self.mass_at(t, m_ext);
        MoverDynamics {
            lugre: self.params.lugre,
            mass,
            theta: self.params.m0 / mass,
            u,
        }
    }

    /// Integrates over [t, t + h] with u and m_ext held. On `Err` the state is unchanged.
    ///
    /// Fixed-cost stepping takes `substeps` equal RODAS4 steps, one more for a load step inside
    /// the interval (it splits the cell it falls in); it fails only when a step overflows f64
    /// or meets a singular iteration matrix, at once and the same way every time.
    pub fn step(&mut self, t: f64, h: f64, u: f64, m_ext: f64) -> Result<StepReport, PlantError> {
        for (name, value) in [("t", t), ("h", h), ("u", u), ("m_load", m_ext)] {
            if !value.is_finite() {
                return Err(PlantError::InvalidArgument { name, value });
            }
        }
        if h < 0.0 {
            return Err(PlantError::InvalidArgument {
                name: "h",
                value: h,
            });
        }
        let mut report = StepReport::default();
        if h == 0.0 {
            return Ok(report);
        }
        let t_end = t + h;
        report.load_events = self.params.load.events_in(t, t_end) as u32;

        // Integrate the displacement over this step, x - x(t), rather than x: the physics is
        // translation invariant, and the error test on x then means the same whether the mover
        // is at 0 or 100 m (the relative tolerance would loosen with |x| otherwise).
        let x_start = self.y[0];
        self.y[0] = 0.0;
        let held = HeldPlant {
            params: &self.params,
            u,
            m_ext,
        };
        let result = integrate_across_events(
            &mut self.solver,
            &held,
            (t, t_end),
            &mut self.y,
            &self.tol,
            self.params.max_substeps,
        );
        self.y[0] += x_start;
        let done = result.map_err(|e| match e {
            EventError::Model { error, .. } => error,
            EventError::Solver {
                t_start,
                t_end,
                error,
            } => PlantError::Solver {
                t_start,
                t_end,
                error,
            },
        })?;
        report.segments = done.segments;
        report.stats = done.stats;
        Ok(report)
    }

    /// The plant as a continuous-time system with its inputs held: what every interface
    /// integrates or exposes.
    pub fn held(&self, u: f64, m_ext: f64) -> HeldPlant<'_> {
        HeldPlant {
            params: &self.params,
            u,
            m_ext,
        }
    }

    /// Replaces the state [x, v, z] (model exchange: the importer's solver owns it); refuses a
    /// non-finite one. The integrator's step-size memory is kept: it is the co-simulation's.
    pub fn set_state(&mut self, y: [f64; 3]) -> Result<(), String> {
        if !y.iter().all(|x| x.is_finite()) {
            return Err(format!("plant state [x, v, z] = {y:?} is not finite"));
        }
        self.y = Vector3::from(y);
        Ok(())
    }

    /// Outputs at t for the input u (a = (u - F)/M depends on it directly).
    pub fn outputs(&self, t: f64, u: f64, m_ext: f64) -> PlantOutputs {
        let sys = self.dynamics(t, u, m_ext);
        let (x, v, z) = (self.y[0], self.y[1], self.y[2]);
        let p = &self.params.lugre;
        // LugreParams::friction, written out to keep dz/dt: the same operations, so the same
        // bits.
        let z_dot = p.z_dot(sys.theta, v, z);
        let friction = p.sigma0 * z + p.sigma1 * z_dot + p.sigma2 * v;
        PlantOutputs {
            x,
            v,
            a: (u - friction) / sys.mass,
            friction,
            z,
            z_dot,
            mass: sys.mass,
            theta: sys.theta,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences() {
        for (theta, mass) in [(1.0, 1.0), (0.5, 2.0)] {
            let sys = MoverDynamics {
                lugre: LugreParams::default(),
                mass,
                theta,
                u: 1.3,
            };
            for y in [
                Vector3::new(0.2, 0.3, 1.2e-5),
                Vector3::new(-1.0, -4e-4, -3e-6),
                Vector3::new(0.0, 1.2e-3, 8e-6),
            ] {
                let j = sys.jacobian(0.0, &y);
                for c in 0..3 {
                    let d = 1e-7 * y[c].abs().max(1e-9);
                    let mut yp = y;
                    let mut ym = y;
                    yp[c] += d;
                    ym[c] -= d;
                    let fd = (sys.rhs(0.0, &yp) - sys.rhs(0.0, &ym)) / (2.0 * d);
                    for r in 0..3 {
                        let tol = 1e-5 * (1.0 + fd[r].abs());
                        assert!(
                            (j[(r, c)] - fd[r]).abs() < tol,
                            "J[{r},{c}] {} vs {}",
                            j[(r, c)],
                            fd[r]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn rhs_is_eq_1_to_6() {
        let lugre = LugreParams::default();
        let sys = MoverDynamics {
            lugre,
            mass: 2.0,
            theta: 0.5,
            u: 2.5,
        };
        let (v, z) = (0.01, 7e-6);
        let f = sys.rhs(3.0, &Vector3::new(5.0, v, z));
        let z_dot = v - 0.5 * lugre.sigma0 * v.abs() / lugre.g(v) * z;
        let friction = lugre.sigma0 * z + lugre.sigma1 * z_dot + lugre.sigma2 * v;
        assert_eq!(f[0], v);
        assert!((f[1] - (2.5 - friction) / 2.0).abs() < 1e-12);
        assert!((f[2] - z_dot).abs() < 1e-18);
    }

    #[test]
    fn tolerance_follows_rtol_and_bristle_scale() {
        let p = PlantParams::default();
        let tol = p.tolerance();
        assert_eq!(tol.rtol, DEFAULT_RTOL);
        assert_eq!(tol.atol[0], DEFAULT_RTOL * X_SCALE);
        assert_eq!(tol.atol[1], DEFAULT_RTOL * V_SCALE);
        assert!((tol.atol[2] - DEFAULT_RTOL * Z_SCALE_FACTOR * 1.5e-5).abs() < 1e-25);
    }
}
