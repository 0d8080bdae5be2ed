//! The controller as one continuous-time system, the view model exchange serves: the importer's
//! solver integrates the states with the inputs as they are at each instant. The equations are
//! those a co-simulation step integrates ([`ControllerOde`], case VI's [`ViOde`]); only the
//! inputs differ: no hold, so x, v and a are the plant's at t, and the control u(t) itself
//! (not the u_k held over a step) drives the u_f filter and the mass regressor.
//!
//! One state vector serves every case, so that its length is fixed in the description: the
//! states of cases I-V and case VI's five own states, [`STATE_NAMES`]. In a case, the states of
//! the other cases keep their values (their rates are 0).
//!
//! The importer's solver owns the states, so a trial or accepted step may put a bounded
//! estimate (z_hat, theta1_hat, theta2_hat; case VI's M_hat, kF_hat) past its projection bound,
//! where co-simulation would clamp it after the step. There the law and the observer use the
//! bound ([`Controller::projected`]), and the estimate's rate is the projected law at the bound
//! (0 while it pushes outward, as at the bound itself) plus, beyond a margin of [`MARGIN`]
//! times the estimate's scale, a restoring rate [`restoring_rate`] times the excursion past the
//! margin, which points back in: every finite state has finite rates and outputs, and no
//! integrator can hold an estimate farther out than the margin for long. Inside the bounds the
//! rates are the adaptation laws as before. The margin keeps the rates continuous where the
//! restoring term begins: restoring right from the bound would meet the outward law just
//! inside it, a switch that an error-controlled solver chases with ever smaller steps (fmpy's
//! CVode failed so with z_hat held at its bound by k e).

use super::{Controller, check_inputs};
use crate::case_vi::{self, NV};
use crate::dynamics::{self, ControllerOde, N};
use crate::interface::{ControllerError, ControllerInputs};
use crate::params::{ControlCase, ControllerParams};
use crate::protection;
use nalgebra::SVector;
use ode::OdeSystem;
use std::borrow::Cow;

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

/// How fast an estimate outside its bounds is brought back (1/s): sigma0/sigma1, the pole of the
/// filters of eq 18-19, so that the restoring term adds no mode faster than one the importer's
/// solver must already resolve (an explicit step stays stable up to the same 2 sigma1/sigma0).
pub fn restoring_rate(p: &ControllerParams) -> f64 {
    p.sigma0 / p.sigma1
}

/// The margin past a bound, relative to the estimate's scale, within which an estimate is only
/// held (its rate the projected law at the bound) and beyond which it is brought back: 100x the
/// relative error an importer's solver commits at its default tolerance (1e-5).
pub const MARGIN: f64 = 1e-3;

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
    /// nothing is clamped (an estimate outside its bounds acts as the bound, see
    /// [`Controller::projected`]); only a value that is not finite is refused.
    pub fn read_continuous_states(&mut self, x: &[f64; NX]) -> Result<(), String> {
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "states.{} = {:?} is not finite",
                STATE_NAMES[k], x[k]
            ));
        }
        self.take_own_states(x);
        Ok(())
    }

    fn take_own_states(&mut self, x: &[f64; NX]) {
        match &mut self.vi {
            Some(vi) => *vi = vi.with_states(SLOTS_VI.map(|slot| x[slot])),
            None => self.y = SVector::from(SLOTS_I_V.map(|slot| x[slot])),
        }
    }

    /// The bounded estimates of the case in force: each one's slot, its projection bounds
    /// (infinite where that projection is switched off) and its scale (that of the
    /// integrators' tolerances).
    fn bounded_slots(&self) -> [(usize, f64, f64, f64); 3] {
        let p = &self.params;
        let z_max = protection::z_hat_bound(p);
        let z = (1, -z_max, z_max, p.Fc / p.sigma0);
        if self.vi.is_some() {
            let vi = &p.vi;
            return [
                z,
                (9, vi.M_min, vi.M_max, p.M0),
                (10, vi.kF_min, vi.kF_max, 1.0),
            ];
        }
        let range = |pr: &crate::params::Projection| {
            if pr.enabled {
                (pr.min, pr.max)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            }
        };
        let (t1, t2) = (range(&p.theta1_projection), range(&p.theta2_projection));
        [z, (2, t1.0, t1.1, 1.0), (5, t2.0, t2.1, p.theta2_hat0)]
    }

    /// The controller as its law and observer see it: every bounded estimate through its
    /// projection, so that one outside its bounds acts as the bound. The controller itself
    /// whenever the estimates are inside, as they always are in co-simulation (clamped after
    /// each step), so co-simulation's numbers do not depend on it.
    pub fn projected(&self) -> Cow<'_, Controller> {
        let mut x = [0.0; NX];
        self.write_continuous_states(&mut x);
        let mut inside = x;
        for (slot, lo, hi, _) in self.bounded_slots() {
            inside[slot] = x[slot].clamp(lo, hi);
        }
        if inside == x {
            return Cow::Borrowed(self);
        }
        let mut c = self.clone();
        c.take_own_states(&inside);
        Cow::Owned(c)
    }

    /// The states' rates at `t` for the inputs at `t` (clamped into their validity ranges, as
    /// in co-simulation), 0 for the other cases' states. `stretch_start` is where the stretch
    /// in force began (the last event iteration): case VI's estimator mode is that of the
    /// stretch, so that the rates stay smooth up to the next time event. An estimate outside
    /// its bounds acts as the bound, and beyond the margin its rate gains [`restoring_rate`]
    /// times the way back to the margin.
    pub fn continuous_rates(
        &self,
        t: f64,
        raw: &ControllerInputs,
        stretch_start: f64,
        dx: &mut [f64; NX],
    ) -> Result<(), ControllerError> {
        let view = self.projected();
        view.rates_inside(t, raw, stretch_start, dx)?;
        if let Cow::Owned(inside) = &view {
            let (mut x, mut bound) = ([0.0; NX], [0.0; NX]);
            self.write_continuous_states(&mut x);
            inside.write_continuous_states(&mut bound);
            let lambda = restoring_rate(&self.params);
            for (slot, lo, hi, scale) in self.bounded_slots() {
                let margin = MARGIN * scale;
                let beyond = x[slot].clamp(lo - margin, hi + margin);
                if beyond != x[slot] {
                    dx[slot] += lambda * (beyond - x[slot]);
                }
            }
        }
        Ok(())
    }

    /// [`Controller::continuous_rates`] for states inside their bounds.
    fn rates_inside(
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
    /// at the end of a co-simulation step: with the projections on (default) it is, and only a
    /// user who switched the projection off (or set a bound <= 0) meets this refusal.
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
        // Only with its projection off can the estimate that scales H(s) be non-positive.
        let mut c = Controller::new(ControllerParams {
            case: ControlCase::AdaptiveScaledGain,
            theta1_projection: crate::params::Projection {
                enabled: false,
                ..ControllerParams::DEFAULT.theta1_projection
            },
            ..Default::default()
        })
        .unwrap();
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

    /// Each bounded estimate of each case moved past either bound (within the margin, just
    /// beyond it and by 1e12): the outputs and every other rate are those with the estimate at
    /// the bound, and its own rate is the projected law at the bound (never outward) plus,
    /// beyond the margin, sigma0/sigma1 times the way back to it, which points inward. With the
    /// estimates inside, nothing changes.
    #[test]
    fn an_estimate_outside_its_bounds_acts_as_the_bound() {
        let t = 2.3;
        for case in ControlCase::ALL {
            for stretch in [0.0, 6.0] {
                let mut c = controller(case);
                moved(&mut c);
                assert!(
                    matches!(c.projected(), Cow::Borrowed(_)),
                    "{case:?}: inside"
                );
                let lambda = restoring_rate(c.params());
                for (slot, lo, hi, scale) in c.bounded_slots() {
                    let margin = MARGIN * scale;
                    let pasts = [0.5, 2.0, 1e12].map(|k| k * margin);
                    let cases = pasts
                        .map(|d| (lo, -d))
                        .into_iter()
                        .chain(pasts.map(|d| (hi, d)));
                    for (bound, past) in cases {
                        let mut x = [0.0; NX];
                        c.write_continuous_states(&mut x);
                        x[slot] = bound;
                        let mut at = c.clone();
                        at.read_continuous_states(&x).unwrap();
                        x[slot] = bound + past;
                        let mut out = c.clone();
                        out.read_continuous_states(&x).unwrap();
                        assert_eq!(
                            out.projected().outputs(t, &inputs()),
                            at.outputs(t, &inputs()),
                            "{case:?} {}",
                            STATE_NAMES[slot]
                        );
                        let (mut r_at, mut r_out) = ([0.0; NX], [0.0; NX]);
                        at.continuous_rates(t, &inputs(), stretch, &mut r_at)
                            .unwrap();
                        out.continuous_rates(t, &inputs(), stretch, &mut r_out)
                            .unwrap();
                        for k in 0..NX {
                            let edge = bound + past.signum() * margin;
                            let expected = if k == slot && past.abs() > margin {
                                r_at[k] + lambda * (edge - x[slot])
                            } else {
                                r_at[k]
                            };
                            assert_eq!(r_out[k], expected, "{case:?} {} -> {k}", STATE_NAMES[slot]);
                        }
                        let back = r_out[slot] * past;
                        assert!(
                            back <= 0.0 && (past.abs() <= margin || back < 0.0),
                            "{case:?} {} {past:e}: {} points back in",
                            STATE_NAMES[slot],
                            r_out[slot]
                        );
                    }
                }
            }
        }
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
