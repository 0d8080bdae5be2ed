//! The controller's inputs as the continuous loop hands them to the controller's state
//! equations: sampled at t itself.

use fmu_controller::controller::ControllerInputs;
use fmu_controller::dynamics::Held;
use fmu_controller::hold::Measured;
use fmu_controller::params::{ControllerParams, MeasurementHold};
use fmu_controller::reference::Reference;

/// The inputs as a controller step sees them, sampled at t itself, so the extension is exact:
/// x(t), v(t) as they are.
pub(super) fn held_at(t: f64, inputs: &ControllerInputs, u: f64, p: &ControllerParams) -> Held {
    Held {
        measured: Measured {
            t_k: t,
            x: inputs.x,
            v: inputs.v,
            a: inputs.a,
            mode: MeasurementHold::Held,
        },
        u,
        reference: Reference::Sinusoid {
            offset: p.ref_offset,
            amplitude: p.ref_amplitude,
            omega: p.ref_omega,
            phase: p.ref_phase,
        },
    }
}
