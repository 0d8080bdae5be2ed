//! Allocation-free integrators for small stiff ODE systems, used inside the FMUs' doStep.
//!
//! API contract (shared by fmu-plant and fmu-controller; keep these signatures).
//!
//! - [`Rosenbrock`]: RODAS4 (Hairer & Wanner), a 6-stage, order 4(3), L-stable and stiffly
//!   accurate Rosenbrock method with error control, or ([`Stepping::Fixed`]) without it: a fixed
//!   number of equal steps, so a cost per call that does not depend on the solution. Linear
//!   algebra on nalgebra static matrices, so `integrate` never touches the heap.
//! - [`dopri5::dopri5`]: an explicit Dormand-Prince 5(4) integrator for tests: a different
//!   method family, so agreement between the two is evidence, not a tautology.

use nalgebra::{SMatrix, SVector};
use std::fmt;

pub mod dopri5;
mod fixed;
mod hybrid;
mod linalg;
pub mod math;
mod rodas4;
mod rosenbrock;
#[cfg(test)]
mod test_systems;

pub use hybrid::{EventError, EventStats, TimeEventSystem, integrate_across_events};

/// A system dy/dt = f(t, y) of fixed dimension N with an analytic Jacobian.
pub trait OdeSystem<const N: usize> {
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;
    fn jacobian(&self, t: f64, y: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// df/dt at (t, y), needed by Rosenbrock methods for non-autonomous systems.
    ///
    /// The default is a forward difference (one extra rhs evaluation per step). Override it with
    /// the analytic value, or with zeros when f does not depend on t (inputs held over a step),
    /// which saves that evaluation and its rounding.
    fn time_derivative(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        let dt = f64::EPSILON.sqrt() * t.abs().max(1.0);
        (self.rhs(t + dt, y) - self.rhs(t, y)) / dt
    }
}

/// Mixed error test: |err_i| <= atol_i + rtol * |y_i|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance<const N: usize> {
    pub rtol: f64,
    pub atol: [f64; N],
}

impl<const N: usize> Tolerance<N> {
    /// The same absolute tolerance for every component.
    pub fn uniform(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol: [atol; N],
        }
    }
}

/// Bounds on the work of one `integrate` call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Accepted + rejected steps allowed in one call.
    pub max_steps: u32,
    /// Smallest step size allowed.
    pub h_min: f64,
}

impl Default for Limits {
    /// 100 000 steps; `h_min = 0` leaves only the rounding guard (a step that does not move t).
    fn default() -> Self {
        Self {
            max_steps: 100_000,
            h_min: 0.0,
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    pub accepted: u32,
    pub rejected: u32,
    pub rhs_evals: u32,
    pub jac_evals: u32,
}

impl Stats {
    /// Accepted + rejected steps.
    pub fn steps(&self) -> u32 {
        self.accepted.saturating_add(self.rejected)
    }

    /// Adds the counts of another call (saturating, counters never wrap).
    pub fn accumulate(&mut self, other: &Stats) {
        self.accepted = self.accepted.saturating_add(other.accepted);
        self.rejected = self.rejected.saturating_add(other.rejected);
        self.rhs_evals = self.rhs_evals.saturating_add(other.rhs_evals);
        self.jac_evals = self.jac_evals.saturating_add(other.jac_evals);
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum OdeError {
    TooManySteps { t_reached: f64, steps: u32 },
    StepTooSmall { t: f64, h: f64 },
    NonFinite { t: f64 },
    Singular { t: f64 },
}

impl fmt::Display for OdeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OdeError::TooManySteps { t_reached, steps } => {
                write!(f, "step limit of {steps} steps reached at t = {t_reached}")
            }
            OdeError::StepTooSmall { t, h } => {
                write!(f, "step size {h:e} below the minimum at t = {t}")
            }
            OdeError::NonFinite { t } => write!(f, "non-finite value (NaN or inf) at t = {t}"),
            OdeError::Singular { t } => write!(f, "singular iteration matrix at t = {t}"),
        }
    }
}

impl std::error::Error for OdeError {}

/// How [`Rosenbrock::integrate`] (and [`integrate_across_events`]) advances.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Stepping {
    /// Error control: steps sized to the tolerance, rejected and retried when too large, the
    /// step size carried from one call to the next. The cost follows the solution.
    #[default]
    Adaptive,
    /// `substeps` equal RODAS4 steps per call (at least 1), no error estimate, no rejection, no
    /// retry: the same work whatever the state, for real-time targets budgeted by their worst
    /// case. RODAS4 stays L-stable without its error control, so the stiff modes are damped at
    /// any step size. A time event inside the call splits the one grid cell it falls in (one
    /// extra step per event). The tolerance and the step limit are not used.
    Fixed { substeps: u32 },
}

impl Stepping {
    /// The modes as an FMU's `solver` enumeration offers them, (name, description), item value
    /// = position + 1: declared here once so that every FMU names and decodes them alike.
    pub const ITEMS: [(&'static str, &'static str); 2] = [
        (
            "adaptive",
            "RODAS4 with error control at rtol: the cost follows the trajectory (default)",
        ),
        (
            "fixed",
            "fixed_substeps equal RODAS4 steps, no error control, no rejected step: a fixed cost per doStep",
        ),
    ];

    /// The stepping of enumeration item `item` of [`Stepping::ITEMS`] (1 adaptive, 2 fixed)
    /// with `fixed_substeps` steps when fixed; the caller has checked both against its
    /// declaration.
    pub fn from_item(item: i64, fixed_substeps: u32) -> Stepping {
        if item == 2 {
            Stepping::Fixed {
                substeps: fixed_substeps,
            }
        } else {
            Stepping::Adaptive
        }
    }
}

/// Error-controlled, L-stable Rosenbrock integrator. Holds the step-size suggestion carried
/// from one call to the next (part of the FMU state: Clone it for rollback) and the
/// [`Stepping`] it was made with.
#[derive(Clone, Debug, PartialEq)]
pub struct Rosenbrock<const N: usize> {
    h_next: Option<f64>,
    stepping: Stepping,
}
