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
use crate::dynamics::{self, ControllerOde, N};
use crate::interface::{ControllerError, ControllerInputs};
use crate::params::{ControlCase, ControllerParams};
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
        let held = self.instant(t, &inputs, self.outputs(t, raw).u);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::MeasurementHold;

    fn inputs() -> ControllerInputs {
        ControllerInputs {
            x: 0.42,
            v: 0.05,
            a: 0.3,
            ..Default::default()
        }
    }

    fn controller(case: ControlCase) -> Controller {
        Controller::new(ControllerParams {
            case,
            measurement_hold: MeasurementHold::Held,
            ..Default::default()
        })
        .unwrap()
    }

    /// A state off the initial one, so that no rate hides behind a zero.
    fn moved(c: &mut Controller) {
        let mut x = initial_continuous_states(c.params());
        let off = [
            2e-3, 1.2e-5, 0.9, 1.1e-5, 0.04, 0.8, 1.3, 0.2, 0.9, 1.2, 1.1,
        ];
        for (slot, o) in x.iter_mut().zip(off) {
            *slot = o;
        }
        c.read_continuous_states(&x).unwrap();
    }

    /// With the measurements held, a co-simulation step of length h from t with u = u(t) has
    /// (y(t + h) - y(t))/h -> the model-exchange rates at t as h -> 0: the two front ends
    /// serve one system. For case VI on both sides of the end of calibration (t = 5 s).
    #[test]
    fn rates_are_the_limit_of_a_co_simulation_step() {
        for case in ControlCase::ALL {
            for t in [2.3, 6.1] {
                let mut c = controller(case);
                moved(&mut c);
                // What model exchange does at the event that begins the stretch, and a step
                // on entry (case VI while calibrating: M_hat = M0).
                c.enter_stretch(t);
                let mut rates = [0.0; NX];
                c.continuous_rates(t, &inputs(), t, &mut rates).unwrap();
                let mut before = [0.0; NX];
                c.write_continuous_states(&mut before);
                let u = c.outputs(t, &inputs()).u;
                let quotient = |h: f64| {
                    let mut stepped = c.clone();
                    stepped.step(t, h, &inputs(), u).unwrap();
                    let mut after = before;
                    stepped.write_continuous_states(&mut after);
                    std::array::from_fn::<f64, NX, _>(|k| (after[k] - before[k]) / h)
                };
                // Richardson: the O(h) term of the quotient (the stiff observer makes it
                // |J| h ~ 1e-4 at h = 1e-9) cancels.
                let (q1, q2) = (quotient(2e-8), quotient(1e-8));
                for k in 0..NX {
                    let fd = 2.0 * q2[k] - q1[k];
                    let scale = rates[k].abs().max(1e-3);
                    assert!(
                        (fd - rates[k]).abs() <= 1e-4 * scale,
                        "{case:?} t = {t} {}: step {fd:e}, rate {:e}",
                        STATE_NAMES[k],
                        rates[k]
                    );
                }
            }
        }
    }

    #[test]
    fn the_other_cases_states_keep_their_values_and_have_no_rate() {
        for case in ControlCase::ALL {
            let mut c = controller(case);
            let mut x = [0.5; NX];
            x[9] = 1.2; // M_hat inside [M_min, M_max]
            c.read_continuous_states(&x).unwrap();
            let mut written = [7.0; NX];
            c.write_continuous_states(&mut written);
            let mut rates = [0.0; NX];
            c.continuous_rates(1.0, &inputs(), 1.0, &mut rates).unwrap();
            let own = c.slots();
            for k in 0..NX {
                if own.contains(&k) {
                    assert_eq!(written[k], x[k], "{case:?} {}", STATE_NAMES[k]);
                } else {
                    assert_eq!(
                        written[k], 7.0,
                        "{case:?}: {} is not its own",
                        STATE_NAMES[k]
                    );
                    assert_eq!(rates[k], 0.0, "{case:?} {}", STATE_NAMES[k]);
                }
            }
        }
    }

    #[test]
    fn refusals_name_their_cause() {
        let mut c = controller(ControlCase::AdaptiveScaledGain);
        let mut x = initial_continuous_states(c.params());
        x[2] = -0.1;
        c.read_continuous_states(&x).unwrap();
        let mut rates = [0.0; NX];
        let err = c.continuous_rates(1.0, &inputs(), 1.0, &mut rates);
        assert!(matches!(
            err,
            Err(ControllerError::NonPositiveEstimate {
                name: "theta1_hat",
                ..
            })
        ));
        x[4] = f64::NAN;
        let msg = c.read_continuous_states(&x).unwrap_err();
        assert!(msg.contains("states.q"), "{msg}");
        let bad = ControllerInputs {
            a: f64::INFINITY,
            ..inputs()
        };
        let err =
            controller(ControlCase::MassEstimator).continuous_rates(1.0, &bad, 1.0, &mut rates);
        assert!(matches!(
            err,
            Err(ControllerError::NonFiniteInput { name: "a", .. })
        ));
    }

    /// Case VI: the end of calibration is the one time event (none once passed, none while the
    /// mass is known); entering a calibrating stretch sets M_hat = M0; the estimator's mode is
    /// the stretch's, whatever time the rates are asked at.
    #[test]
    fn case_vi_calibration_is_a_time_event() {
        let mut c = controller(ControlCase::MassFrictionEstimator);
        let cal_t = c.params().vi.cal_T;
        assert_eq!(c.next_time_event(0.0), Some(cal_t));
        assert_eq!(c.next_time_event(cal_t), None);
        assert_eq!(
            controller(ControlCase::MassEstimator).next_time_event(0.0),
            None
        );
        moved(&mut c);
        assert!(c.enter_stretch(0.0), "M_hat = 1.2 set to M0");
        let mut x = [0.0; NX];
        c.write_continuous_states(&mut x);
        assert_eq!(x[9], c.params().M0);
        assert!(!c.enter_stretch(1.0), "already M0");
        moved(&mut c);
        let mut calibrating = [0.0; NX];
        c.continuous_rates(cal_t + 0.5, &inputs(), 0.0, &mut calibrating)
            .unwrap();
        let mut estimating = [0.0; NX];
        c.continuous_rates(cal_t + 0.5, &inputs(), cal_t, &mut estimating)
            .unwrap();
        assert!(
            calibrating[10] != 0.0 && calibrating[9] == 0.0,
            "{calibrating:?}"
        );
        assert!(
            estimating[9] != 0.0 && estimating[10] == 0.0,
            "{estimating:?}"
        );
        c.case_vi_mut().unwrap().set_mass_known(true);
        assert_eq!(c.next_time_event(0.0), None);
        assert!(c.calibrates_from(cal_t + 1.0, true));
        assert!(!c.calibrates_from(cal_t + 1.0, false));
        assert!(!controller(ControlCase::Pid).calibrates_from(0.0, true));
    }
}
