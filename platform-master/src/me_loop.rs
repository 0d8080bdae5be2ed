//! The closed loop of the two FMUs in model exchange, integrated by the master with the classical
//! fourth-order Runge-Kutta method at a fixed step: the same calls, in the same order, on every
//! platform, so that the trace compares the binaries' derivatives and event handling. A fixed
//! explicit method needs a step below the loop's stiffest rate (the bristles, about 1e5 |v| 1/s),
//! which is why these runs are short.
//!
//! Evaluated as fmpy-checks/me.py does: both FMUs at (t, y), the plant's x and v into the
//! controller, its u into the plant, the plant's a back into the controller, then both FMUs'
//! derivatives. A time event either FMU announces ends a step early; both then go through their
//! event iteration.

use crate::closed_loop::{exchange, outputs, real_outputs};
use crate::slave::Exchange;

/// A run of `n` recorded points of `h_out` apart, each reached by `sub` RK4 steps.
pub struct Run {
    pub h_out: f64,
    pub n: usize,
    pub sub: usize,
}

/// The loop as one system y = [plant states, controller states].
struct Loop<'a> {
    plant: &'a mut dyn Exchange,
    controller: &'a mut dyn Exchange,
    n_plant: usize,
}

impl Loop<'_> {
    /// Both FMUs at (t, y), the inputs exchanged.
    fn at(&mut self, t: f64, y: &[f64]) -> Result<(), String> {
        let (p, c) = y.split_at(self.n_plant);
        self.plant.set_time(t)?;
        self.plant.set_states(p)?;
        self.controller.set_time(t)?;
        self.controller.set_states(c)?;
        exchange(self.plant, self.controller)
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
        self.at(t, y)?;
        let (p, c) = dy.split_at_mut(self.n_plant);
        self.plant.derivatives(p)?;
        self.controller.derivatives(c)
    }

    fn states(&mut self, y: &mut [f64]) -> Result<(), String> {
        let (p, c) = y.split_at_mut(self.n_plant);
        self.plant.states(p)?;
        self.controller.states(c)
    }

    /// The event at t (after the state of t is set): both FMUs into event mode at t, the inputs
    /// exchanged, their event iterations; the earlier of their next time events.
    fn event(&mut self, t: f64) -> Result<Option<f64>, String> {
        self.plant.enter_event_mode()?;
        self.controller.enter_event_mode()?;
        self.plant.set_time(t)?;
        self.controller.set_time(t)?;
        exchange(self.plant, self.controller)?;
        self.events()
    }

    /// The event iteration of both FMUs; the earlier of their next time events.
    fn events(&mut self) -> Result<Option<f64>, String> {
        let p = self.plant.event_iteration()?;
        let c = self.controller.event_iteration()?;
        Ok(match (p, c) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        })
    }

    /// One RK4 step from (t, y) to `to`; then both FMUs at the new point, their integrator step
    /// completed.
    fn advance(
        &mut self,
        t: f64,
        to: f64,
        y: &mut [f64],
        k: &mut [Vec<f64>; 5],
    ) -> Result<(), String> {
        self.rk4(t, to - t, y, k)?;
        self.at(to, y)?;
        self.plant.completed_integrator_step()?;
        self.controller.completed_integrator_step()
    }

    /// One classical RK4 step of `h` from (t, y).
    fn rk4(&mut self, t: f64, h: f64, y: &mut [f64], k: &mut [Vec<f64>; 5]) -> Result<(), String> {
        let [k1, k2, k3, k4, tmp] = k;
        self.rhs(t, y, k1)?;
        for i in 0..y.len() {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        self.rhs(t + 0.5 * h, tmp, k2)?;
        for i in 0..y.len() {
            tmp[i] = y[i] + 0.5 * h * k2[i];
        }
        self.rhs(t + 0.5 * h, tmp, k3)?;
        for i in 0..y.len() {
            tmp[i] = y[i] + h * k3[i];
        }
        self.rhs(t + h, tmp, k4)?;
        for i in 0..y.len() {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        Ok(())
    }
}

/// Runs the loop from both instances' initialization (event mode) over `run`, every recorded
/// point's row (t, the Real outputs of the plant, the controller's) handed to `record`.
pub fn run(
    plant: &mut dyn Exchange,
    controller: &mut dyn Exchange,
    run: Run,
    mut record: impl FnMut(Vec<f64>) -> Result<(), String>,
) -> Result<(), String> {
    let plant_md = &fmu_plant::fmu_info().description;
    let controller_md = &fmu_controller::fmu_info().description;
    let n_plant = plant_md.derivatives().count();
    let n = n_plant + controller_md.derivatives().count();
    let (plant_out, controller_out) = (real_outputs(plant_md), real_outputs(controller_md));
    let mut lp = Loop {
        plant,
        controller,
        n_plant,
    };
    exchange(lp.plant, lp.controller)?;
    let mut next_event = lp.events()?;
    let mut y = vec![0.0; n];
    lp.states(&mut y)?;
    let mut k: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0; n]);
    let h = run.h_out / run.sub as f64;
    let mut t = 0.0;
    for point in 0..=run.n {
        let t_point = point as f64 * run.h_out;
        if point > 0 {
            for s in 1..=run.sub {
                let t_sub = if s == run.sub {
                    t_point
                } else {
                    (point - 1) as f64 * run.h_out + s as f64 * h
                };
                // A time event inside the step ends it there; after the event iteration the
                // step goes on to t_sub.
                while let Some(te) = next_event.filter(|te| *te <= t_sub) {
                    if te > t {
                        lp.advance(t, te, &mut y, &mut k)?;
                        t = te;
                    }
                    next_event = lp.event(t)?;
                    lp.states(&mut y)?;
                }
                if t_sub > t {
                    lp.advance(t, t_sub, &mut y, &mut k)?;
                    t = t_sub;
                }
            }
        }
        lp.at(t, &y)?;
        let mut row = vec![t_point; 1 + plant_out.len() + controller_out.len()];
        outputs(lp.plant, lp.controller, &mut row[1..])?;
        record(row)?;
    }
    Ok(())
}
