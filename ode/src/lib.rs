//! Allocation-free integrators for small stiff ODE systems, used inside the FMUs' doStep.
//!
//! API contract (shared by fmu-plant and fmu-controller; keep these signatures).

use nalgebra::{SMatrix, SVector};

/// A system dy/dt = f(t, y) of fixed dimension N with an analytic Jacobian.
pub trait OdeSystem<const N: usize> {
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;
    fn jacobian(&self, t: f64, y: &SVector<f64, N>) -> SMatrix<f64, N, N>;
}

/// Mixed error test: |err_i| <= atol_i + rtol * |y_i|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance<const N: usize> {
    pub rtol: f64,
    pub atol: [f64; N],
}

/// Bounds on the work of one `integrate` call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Accepted + rejected steps allowed in one call.
    pub max_steps: u32,
    /// Smallest step size allowed.
    pub h_min: f64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    pub accepted: u32,
    pub rejected: u32,
    pub rhs_evals: u32,
    pub jac_evals: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub enum OdeError {
    TooManySteps { t_reached: f64, steps: u32 },
    StepTooSmall { t: f64, h: f64 },
    NonFinite { t: f64 },
    Singular { t: f64 },
}

/// Error-controlled, L-stable Rosenbrock integrator. Holds the step-size suggestion carried
/// from one call to the next (part of the FMU state: Clone it for rollback).
#[derive(Clone, Debug, PartialEq)]
pub struct Rosenbrock<const N: usize> {
    h_next: Option<f64>,
}
