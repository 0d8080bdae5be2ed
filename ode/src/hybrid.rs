//! A model written once as a continuous-time system with time events, whatever interface
//! serves it: the co-simulation front end integrates it here (RODAS4, stopping at each event),
//! the model-exchange front end hands its derivatives, Jacobian and next event time to the
//! importer's solver.

use crate::fixed::{self, Grid};
use crate::{Limits, OdeError, OdeSystem, Rosenbrock, Stats, Stepping, Tolerance};
use nalgebra::SVector;

/// A continuous-time system whose right-hand side changes only at time events (a load step, a
/// switch of a schedule): between two events it is the smooth [`OdeSystem`] of a stretch.
pub trait TimeEventSystem<const N: usize> {
    /// The ODE of one stretch between events.
    type Stretch: OdeSystem<N>;
    /// Why no stretch can be built at some time (a mass that is not positive, say).
    type Error;

    /// The ODE in force on the stretch that begins at `t`: time events are right-continuous,
    /// so at an event time it is the ODE after the event.
    fn stretch(&self, t: f64) -> Result<Self::Stretch, Self::Error>;

    /// The earliest time event after `t` (not yet reached at `t`) where an integration up to
    /// `t_end` must stop: strictly before `t_end`, an event at `t_end` (to the model's time
    /// tolerance) happening at its end. `t_end = inf` gives the next event time.
    fn next_time_event(&self, t: f64, t_end: f64) -> Option<f64>;

    /// The discrete part of a time event: what entering the stretch that begins at `t` does to
    /// the state (a state set to a known value, say). Default: nothing.
    fn on_entry(&self, _t: f64, _y: &mut SVector<f64, N>) {}
}

/// What [`integrate_across_events`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventStats {
    /// Stretches integrated (1 + events strictly inside the interval).
    pub segments: u32,
    /// Integrator work summed over the stretches.
    pub stats: Stats,
}

/// Why [`integrate_across_events`] stopped; `y` and the solver are as they were on entry.
#[derive(Clone, Debug, PartialEq)]
pub enum EventError<E> {
    /// The system refused the stretch that begins at `t`.
    Model { t: f64, error: E },
    /// The integrator failed on the stretch [t_start, t_end].
    Solver {
        t_start: f64,
        t_end: f64,
        error: OdeError,
    },
}

/// Integrates `sys` from `t` to `t_end` with RODAS4, restarting at every time event inside the
/// interval, with at most `max_steps` integrator steps in all. On `Err`, `y` and the solver's
/// step-size memory are left as they were.
///
/// With [`Stepping::Fixed`] the grid of `substeps` equal cells is laid over the whole interval
/// [t, t_end], not over each stretch: an event splits the cell it falls in, so the call takes
/// `substeps` + (events inside) steps; `tol` and `max_steps` are not used.
pub fn integrate_across_events<S: TimeEventSystem<N>, const N: usize>(
    solver: &mut Rosenbrock<N>,
    sys: &S,
    (t, t_end): (f64, f64),
    y: &mut SVector<f64, N>,
    tol: &Tolerance<N>,
    max_steps: u32,
) -> Result<EventStats, EventError<S::Error>> {
    let (y_saved, solver_saved) = (*y, solver.clone());
    let restore = |y: &mut SVector<f64, N>, solver: &mut Rosenbrock<N>| {
        *y = y_saved;
        *solver = solver_saved.clone();
    };
    let mut report = EventStats::default();
    let mut budget = max_steps;
    let mut s = t;
    loop {
        let e = sys.next_time_event(s, t_end).unwrap_or(t_end);
        sys.on_entry(s, y);
        let stretch = match sys.stretch(s) {
            Ok(stretch) => stretch,
            Err(error) => {
                restore(y, solver);
                return Err(EventError::Model { t: s, error });
            }
        };
        let limits = Limits {
            max_steps: budget,
            h_min: 0.0,
        };
        let done = match solver.stepping() {
            Stepping::Adaptive => solver.integrate(&stretch, s, e, y, tol, &limits),
            Stepping::Fixed { substeps } => {
                fixed::integrate(&stretch, (s, e), Grid::new(t, t_end, substeps), y)
            }
        };
        match done {
            Ok(stats) => {
                budget = budget.saturating_sub(stats.steps());
                report.stats.accumulate(&stats);
                report.segments += 1;
            }
            Err(error) => {
                restore(y, solver);
                return Err(EventError::Solver {
                    t_start: s,
                    t_end: e,
                    error,
                });
            }
        }
        if e == t_end {
            return Ok(report);
        }
        s = e;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, Vector1};

    /// dy/dt = k(t) with k = 1 before t = 1 and 3 from it: y(t) is exact for RODAS4 on each
    /// stretch, so the kink must land exactly on the event.
    struct Ramp;
    struct Slope(f64);

    impl OdeSystem<1> for Slope {
        fn rhs(&self, _t: f64, _y: &SVector<f64, 1>) -> SVector<f64, 1> {
            Vector1::new(self.0)
        }
        fn jacobian(&self, _t: f64, _y: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
            SMatrix::zeros()
        }
        fn time_derivative(&self, _t: f64, _y: &SVector<f64, 1>) -> SVector<f64, 1> {
            Vector1::zeros()
        }
    }

    impl TimeEventSystem<1> for Ramp {
        type Stretch = Slope;
        type Error = &'static str;
        fn stretch(&self, t: f64) -> Result<Slope, &'static str> {
            if t >= 5.0 {
                return Err("no stretch after 5");
            }
            Ok(Slope(if t >= 1.0 { 3.0 } else { 1.0 }))
        }
        fn next_time_event(&self, t: f64, t_end: f64) -> Option<f64> {
            [1.0, 5.0].into_iter().find(|&e| e > t && e < t_end)
        }
    }

    #[test]
    fn a_step_across_an_event_restarts_there() {
        let mut solver = Rosenbrock::new();
        let mut y = Vector1::new(0.0);
        let tol = Tolerance::uniform(1e-8, 1e-10);
        let r = integrate_across_events(&mut solver, &Ramp, (0.5, 2.0), &mut y, &tol, 100)
            .expect("integrates");
        assert_eq!(r.segments, 2);
        // 0.5 at slope 1, then 1.0 at slope 3.
        assert!((y[0] - 3.5).abs() < 1e-12, "{}", y[0]);
    }

    /// Ramp with the state set to 10 when the stretch after t = 1 is entered.
    struct Reset;

    impl TimeEventSystem<1> for Reset {
        type Stretch = Slope;
        type Error = &'static str;
        fn stretch(&self, t: f64) -> Result<Slope, &'static str> {
            Ramp.stretch(t)
        }
        fn next_time_event(&self, t: f64, t_end: f64) -> Option<f64> {
            Ramp.next_time_event(t, t_end)
        }
        fn on_entry(&self, t: f64, y: &mut SVector<f64, 1>) {
            if t >= 1.0 {
                y[0] = 10.0;
            }
        }
    }

    #[test]
    fn entering_a_stretch_applies_its_discrete_part() {
        let mut solver = Rosenbrock::new();
        let mut y = Vector1::new(0.0);
        let tol = Tolerance::uniform(1e-8, 1e-10);
        integrate_across_events(&mut solver, &Reset, (0.5, 2.0), &mut y, &tol, 100)
            .expect("integrates");
        // Set to 10 at t = 1, then 1.0 s at slope 3.
        assert!((y[0] - 13.0).abs() < 1e-12, "{}", y[0]);
    }

    #[test]
    fn a_refused_stretch_leaves_the_state_as_it_was() {
        let mut solver = Rosenbrock::new();
        solver.set_h_next(Some(0.25));
        let mut y = Vector1::new(7.0);
        let tol = Tolerance::uniform(1e-8, 1e-10);
        let r = integrate_across_events(&mut solver, &Ramp, (4.0, 6.0), &mut y, &tol, 100);
        assert_eq!(
            r,
            Err(EventError::Model {
                t: 5.0,
                error: "no stretch after 5"
            })
        );
        assert_eq!(y[0], 7.0);
        assert_eq!(solver.h_next(), Some(0.25));
    }
}
