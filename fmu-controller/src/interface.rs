//! What the controller takes and gives at a communication point, and how a step can fail: the
//! types shared by the controller of cases I-V and case VI's estimator.

use ode::{OdeError, Stats};
use std::fmt;

/// Inputs of the controller at a communication point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerInputs {
    /// Measured position (m).
    pub x: f64,
    /// Measured velocity (m/s).
    pub v: f64,
    /// Measured acceleration (m/s^2), used by the mass estimator only.
    pub a: f64,
    /// External reference, used when `external_reference` is set.
    pub x_ref: f64,
    pub v_ref: f64,
    pub a_ref: f64,
}

/// Outputs of the controller at a communication point.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerOutputs {
    /// Control input (thrust) u (N).
    pub u: f64,
    /// Position error e = x - xd (m).
    pub e: f64,
    /// The reference position xd in use (m).
    pub x_ref: f64,
    /// Friction estimate (N); 0 in case I, which runs no observer.
    pub F_hat: f64,
    pub z_hat: f64,
    pub theta1_hat: f64,
    pub theta2_hat: f64,
    /// The mass that scales H(s): M0 (I-III), M0/theta1_hat (IV), 1/theta2_hat (V).
    pub M_hat: f64,
    /// Filtered model of the bristle deflection, z_m = u_f - a_f.
    pub z_m: f64,
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    pub stats: Stats,
    /// theta1_hat ended the step on a projection bound.
    pub theta1_at_bound: bool,
    /// theta2_hat ended the step on a projection bound.
    pub theta2_at_bound: bool,
    /// The inputs clamped into their validity ranges ([`CLAMPED_NAMES`]).
    pub clamped: Clamped,
}

/// Why a step was refused or failed; the controller state is unchanged in every case.
#[derive(Clone, Debug, PartialEq)]
pub enum ControllerError {
    InvalidStep {
        t: f64,
        h: f64,
    },
    NonFiniteInput {
        name: &'static str,
        value: f64,
    },
    Integration {
        t: f64,
        h: f64,
        source: OdeError,
    },
    /// The estimate that scales H(s) left (0, inf): the mass estimate has lost its meaning.
    NonPositiveEstimate {
        name: &'static str,
        value: f64,
        t: f64,
    },
}

impl fmt::Display for ControllerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControllerError::InvalidStep { t, h } => {
                write!(
                    f,
                    "invalid step at t = {t}: h = {h} (expected finite h > 0)"
                )
            }
            ControllerError::NonFiniteInput { name, value } => {
                write!(f, "input {name} = {value} is not finite")
            }
            ControllerError::Integration { t, h, source } => {
                write!(
                    f,
                    "controller integration over [{t}, {t} + {h}] failed: {source}"
                )
            }
            ControllerError::NonPositiveEstimate { name, value, t } => write!(
                f,
                "{name} = {value} at t = {t}: the mass estimate that scales H(s) must stay positive"
            ),
        }
    }
}

impl std::error::Error for ControllerError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ControllerError::Integration { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Which of the clamped signals left its range, one bit each, in the order of [`CLAMPED_NAMES`].
pub type Clamped = u8;

/// The measurement names, by bit of [`Clamped`].
pub const CLAMPED_NAMES: [&str; 6] = ["x", "v", "a", "x_ref", "v_ref", "a_ref"];
