//! The controller as one continuous-time system, the view model exchange serves: the importer's
//! solver integrates the states with the inputs as they are at each instant. The equations are
//! those a co-simulation step integrates ([`ControllerOde`], case VI's [`ViOde`]); only the
//! inputs differ: no hold, so x, v and a are the plant's at t, and the control u(t) itself
//! (not the u_k held over a step) drives the u_f filter and the mass regressor.
//!
//! One state vector serves every case, so that its length is fixed in the description: the
//! states of cases I-V and case VI's five own states, [`STATE_NAMES`]. In a case, the states of
//! the other cases keep their values (their rates are 0).

use super::{Controller, check_inputs};
use crate::case_vi::{self, NV};
use crate::dynamics::{self, ControllerOde, Held, N};
use crate::hold::Measured;
use crate::interface::{ControllerError, ControllerInputs};
use crate::params::{ControlCase, ControllerParams, MeasurementHold};
use crate::protection;
use nalgebra::SVector;
use ode::OdeSystem;

/// Length of the model-exchange state vector.
pub const NX: usize = 11;

/// The model-exchange states, in the order of the state vector (the names of their FMU
/// variables after `states.`): cases I-V's [`dynamics`] order, then case VI's own.
pub const STATE_NAMES: [&str; NX] = [
    "w",
    "z_hat",
    "theta1_hat",
    "u_f",
    "q",
    "theta2_hat",
    "yf",
    "af",
    "ff",
    "M_hat",
    "kF_hat",
];

/// Where the states of cases I-V ([`dynamics`] order) sit in the state vector.
const SLOTS_I_V: [usize; N] = [0, 1, 2, 3, 4, 5];
/// Where case VI's states ([`case_vi::dynamics`] order) sit: w and z_hat are shared.
const SLOTS_VI: [usize; NV] = [0, 1, 6, 7, 8, 9, 10];

/// Every state's initial value, the other cases' too.
pub fn initial_continuous_states(p: &ControllerParams) -> [f64; NX] {
    let mut x = [0.0; NX];
    let i_v = super::initial_state(p);
    for (k, &slot) in SLOTS_I_V.iter().enumerate() {
        x[slot] = i_v[k];
    }
    let vi = case_vi::CaseVi::new(p).states();
    for (k, &slot) in SLOTS_VI[2..].iter().enumerate() {
        x[slot] = vi[k + 2];
    }
    x
}

impl Controller {
    fn slots(&self) -> &'static [usize] {
        if self.vi.is_some() {
            &SLOTS_VI
        } else {
            &SLOTS_I_V
        }
    }

    /// Writes the states of the case in force into their slots; the other slots are left as
    /// they are.
    pub fn write_continuous_states(&self, x: &mut [f64; NX]) {
        let own: &[f64] = match &self.vi {
            Some(vi) => &vi.states(),
            None => self.y.as_slice(),
        };
        for (&slot, &value) in self.slots().iter().zip(own) {
            x[slot] = value;
        }
    }

    /// Takes the states of the case in force from their slots. The importer's solver owns them:
    /// nothing is clamped, the projections act on the rates.
    pub fn read_continuous_states(&mut self, x: &[f64; NX]) -> Result<(), String> {
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "states.{} = {:?} is not finite",
                STATE_NAMES[k], x[k]
            ));
        }
        match &mut self.vi {
            Some(vi) => *vi = vi.with_states(SLOTS_VI.map(|slot| x[slot])),
            None => self.y = SVector::from(SLOTS_I_V.map(|slot| x[slot])),
        }
        Ok(())
    }

    /// The states' rates at `t` for the inputs at `t` (clamped into their validity ranges, as
    /// in co-simulation), 0 for the other cases' states. `stretch_start` is where the stretch
    /// in force began (the last event iteration): case VI's estimator mode is that of the
    /// stretch, so that the rates stay smooth up to the next time event.
    pub fn continuous_rates(
        &self,
        t: f64,
        raw: &ControllerInputs,
        stretch_start: f64,
        dx: &mut [f64; NX],
    ) -> Result<(), ControllerError> {
        check_inputs(raw, 0.0)?;
        self.check_estimates(t)?;
        let p = &self.params;
        let inputs = protection::condition(&p.protection, raw).0;
        let held = Held {
            measured: Measured {
                t_k: t,
                x: inputs.x,
                v: inputs.v,
                a: inputs.a,
                mode: MeasurementHold::Held,
            },
            u: self.outputs(t, raw).u,
            reference: self.reference(t, &inputs),
        };
        *dx = [0.0; NX];
        let own: SVector<f64, NV>;
        let own_i_v: SVector<f64, N>;
        let rates: &[f64] = match &self.vi {
            Some(vi) => {
                own = vi.rates(p, held, t, stretch_start);
                own.as_slice()
            }
            None => {
                own_i_v = ControllerOde::new(p, held).rhs(t, &self.y);
                own_i_v.as_slice()
            }
        };
        for (&slot, &rate) in self.slots().iter().zip(rates) {
            dx[slot] = rate;
        }
        Ok(())
    }

    /// The estimate that scales H(s) must be positive where the case divides by it (IV, V), as
    /// at the end of a co-simulation step.
    fn check_estimates(&self, t: f64) -> Result<(), ControllerError> {
        let y = &self.y;
        let (name, value) = match self.params.case {
            ControlCase::AdaptiveScaledGain => ("theta1_hat", y[dynamics::THETA1_HAT]),
            ControlCase::MassEstimator => ("theta2_hat", y[dynamics::THETA2_HAT]),
            _ => return Ok(()),
        };
        if value > 0.0 {
            return Ok(());
        }
        Err(ControllerError::NonPositiveEstimate { name, value, t })
    }

    /// The earliest time event after `t`: the end of case VI's calibration window (unless the
    /// mass is known); cases I-V have none.
    pub fn next_time_event(&self, t: f64) -> Option<f64> {
        self.vi
            .as_ref()
            .and_then(|vi| vi.next_time_event(&self.params, t, f64::INFINITY))
    }

    /// Whether case VI's estimator calibrates on the stretch that begins at `t` with the mass
    /// known or not (false in cases I-V).
    pub fn calibrates_from(&self, t: f64, mass_known: bool) -> bool {
        self.vi.is_some() && (mass_known || t < self.params.vi.cal_T)
    }

    /// The discrete part of entering the stretch that begins at `t` (case VI: calibrating
    /// means M_hat = M0); returns whether it changed a state.
    pub fn enter_stretch(&mut self, t: f64) -> bool {
        let p = &self.params;
        self.vi.as_mut().is_some_and(|vi| vi.enter_stretch(p, t))
    }
}
