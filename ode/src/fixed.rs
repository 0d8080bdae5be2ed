//! RODAS4 without error control ([`crate::Stepping::Fixed`]): equal steps on a grid laid over
//! the whole call, so that the work of a call is known before it starts.

use crate::rodas4::{AttemptFailure, all_finite, bump, rodas4_step};
use crate::{OdeError, OdeSystem, Stats};
use nalgebra::SVector;

/// The grid of one call over [t0, t1]: t0 + k (t1 - t0) / n, k = 0..n. A stretch between two
/// time events steps from grid point to grid point; an event splits the cell it falls in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Grid {
    t0: f64,
    t1: f64,
    n: u32,
}

/// Grid points closer than this fraction of a cell to a stretch's end are left out: the stretch
/// ends there anyway, and a sliver step would only add work (an event that falls on a grid
/// point costs no extra step).
const SLIVER: f64 = 1e-6;

impl Grid {
    /// `n` cells over [t0, t1]; n = 0 is taken as 1.
    pub(crate) fn new(t0: f64, t1: f64, n: u32) -> Self {
        Grid {
            t0,
            t1,
            n: n.max(1),
        }
    }

    /// Grid point k (the last one is t1 itself, not t0 + n dt rounded).
    fn point(&self, k: u32) -> f64 {
        if k >= self.n {
            self.t1
        } else {
            self.t0 + (self.t1 - self.t0) * (f64::from(k) / f64::from(self.n))
        }
    }
}

/// Integrates `sys` from `s` to `e` (a stretch inside the grid's interval, same direction)
/// through the grid points strictly between them: one RODAS4 step per cell, the cells at the
/// stretch's ends cut by it. On `Err` (a non-finite value, a singular iteration matrix: no
/// retry, the cost stays fixed) `y` is unchanged.
pub(crate) fn integrate<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    (s, e): (f64, f64),
    grid: Grid,
    y: &mut SVector<f64, N>,
) -> Result<Stats, OdeError> {
    let mut stats = Stats::default();
    if !(s.is_finite() && e.is_finite() && all_finite(y)) {
        return Err(OdeError::NonFinite { t: s });
    }
    if e == s {
        return Ok(stats);
    }
    let dir = if e > s { 1.0 } else { -1.0 };
    let guard = SLIVER * (grid.t1 - grid.t0).abs() / f64::from(grid.n);
    let mut t = s;
    let mut yc = *y;
    for k in 1..=grid.n {
        let p = grid.point(k);
        // Ahead of t by more than a sliver, and before e by more than one; else e itself.
        let target = if dir * (p - t) <= guard {
            continue;
        } else if dir * (e - p) <= guard {
            e
        } else {
            p
        };
        yc = step(sys, t, &yc, target - t, &mut stats)?;
        t = target;
        if t == e {
            break;
        }
    }
    if t != e {
        // The stretch ends past the grid's last point (not reached from the callers here).
        yc = step(sys, t, &yc, e - t, &mut stats)?;
    }
    *y = yc;
    Ok(stats)
}

/// One RODAS4 step of signed size `h` from (t, y), its linearization evaluated there.
fn step<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &SVector<f64, N>,
    h: f64,
    stats: &mut Stats,
) -> Result<SVector<f64, N>, OdeError> {
    let f0 = sys.rhs(t, y);
    let jac = sys.jacobian(t, y);
    let f_t = sys.time_derivative(t, y);
    bump(&mut stats.rhs_evals);
    bump(&mut stats.jac_evals);
    if !(all_finite(&f0) && jac.iter().all(|v| v.is_finite()) && all_finite(&f_t)) {
        return Err(OdeError::NonFinite { t });
    }
    match rodas4_step(sys, t, y, (&f0, &jac, &f_t), h, stats) {
        Ok((y_new, _)) => {
            bump(&mut stats.accepted);
            Ok(y_new)
        }
        Err(AttemptFailure::NonFinite) => Err(OdeError::NonFinite { t }),
        Err(AttemptFailure::Singular) => Err(OdeError::Singular { t }),
    }
}

#[cfg(test)]
mod tests {
    use crate::test_systems::StiffLinear;
    use crate::{
        OdeError, OdeSystem, Rosenbrock, Stepping, TimeEventSystem, Tolerance,
        integrate_across_events,
    };
    use nalgebra::{SMatrix, SVector, Vector1, Vector2};

    /// The enumeration an FMU declares and the decoding of its items agree: item 1 is the
    /// first name, item 2 the second.
    #[test]
    fn the_declared_items_decode_to_their_modes() {
        assert_eq!(Stepping::ITEMS.map(|(name, _)| name), ["adaptive", "fixed"]);
        assert_eq!(Stepping::from_item(1, 3), Stepping::Adaptive);
        assert_eq!(Stepping::from_item(2, 3), Stepping::Fixed { substeps: 3 });
    }

    fn fixed(n: u32) -> Rosenbrock<2> {
        Rosenbrock::with_stepping(Stepping::Fixed { substeps: n })
    }

    /// The tolerance is not used in fixed mode: a nonsense one shows it.
    fn unused_tol<const N: usize>() -> Tolerance<N> {
        Tolerance::uniform(1.0, 1.0)
    }

    #[test]
    fn takes_exactly_n_steps_whatever_the_state() {
        for y0 in [Vector2::new(1.0, 0.0), Vector2::new(-3e5, 7.0)] {
            for n in [1, 2, 7] {
                let mut y = y0;
                let stats = fixed(n)
                    .integrate(
                        &StiffLinear,
                        0.0,
                        0.5,
                        &mut y,
                        &unused_tol(),
                        &Default::default(),
                    )
                    .unwrap();
                assert_eq!((stats.accepted, stats.rejected), (n, 0));
                assert_eq!(stats.jac_evals, n);
                assert_eq!(stats.rhs_evals, 6 * n);
            }
        }
    }

    #[test]
    fn l_stable_a_step_far_beyond_the_stiff_time_constant_damps_it() {
        // h = 0.05 s is 50 times 1/1000: the fast mode must vanish, not blow up.
        let mut y = Vector2::new(1.0, 0.0);
        let mut solver = fixed(1);
        for k in 0..20 {
            let t = 0.05 * f64::from(k);
            solver
                .integrate(
                    &StiffLinear,
                    t,
                    t + 0.05,
                    &mut y,
                    &unused_tol(),
                    &Default::default(),
                )
                .unwrap();
        }
        let err = (y - StiffLinear::exact(1.0)).amax();
        assert!(err < 1e-6, "{err:e}");
    }

    #[test]
    fn order_four_on_the_smooth_part() {
        // From t = 0.1 the fast mode has died out; halving h divides the error by about 16.
        let y0 = StiffLinear::exact(0.1);
        let err = |n: u32| {
            let mut y = y0;
            fixed(n)
                .integrate(
                    &StiffLinear,
                    0.1,
                    2.1,
                    &mut y,
                    &unused_tol(),
                    &Default::default(),
                )
                .unwrap();
            (y - StiffLinear::exact(2.1)).amax()
        };
        let (e1, e2) = (err(10), err(20));
        let order = (e1 / e2).log2();
        assert!((3.6..4.6).contains(&order), "order {order}: {e1:e} {e2:e}");
    }

    /// dy/dt = k on each stretch, k = 1 before t = 0.37 and 3 from it: exact for RODAS4.
    struct Ramp(f64);
    struct Slope(f64);

    impl OdeSystem<1> for Slope {
        fn rhs(&self, _t: f64, _y: &Vector1<f64>) -> Vector1<f64> {
            Vector1::new(self.0)
        }
        fn jacobian(&self, _t: f64, _y: &Vector1<f64>) -> SMatrix<f64, 1, 1> {
            SMatrix::zeros()
        }
        fn time_derivative(&self, _t: f64, _y: &Vector1<f64>) -> Vector1<f64> {
            Vector1::zeros()
        }
    }

    impl TimeEventSystem<1> for Ramp {
        type Stretch = Slope;
        type Error = std::convert::Infallible;
        fn stretch(&self, t: f64) -> Result<Slope, Self::Error> {
            Ok(Slope(if t >= self.0 { 3.0 } else { 1.0 }))
        }
        fn next_time_event(&self, t: f64, t_end: f64) -> Option<f64> {
            (self.0 > t && self.0 < t_end).then_some(self.0)
        }
    }

    #[test]
    fn an_event_inside_a_cell_costs_one_extra_step_one_on_a_grid_point_none() {
        for (event, steps) in [(0.37, 5), (0.4, 4), (2.0, 4)] {
            let mut y = Vector1::new(0.0);
            let mut solver = Rosenbrock::with_stepping(Stepping::Fixed { substeps: 4 });
            let r = integrate_across_events(
                &mut solver,
                &Ramp(event),
                (0.0, 0.8),
                &mut y,
                &unused_tol(),
                1,
            )
            .unwrap();
            assert_eq!(r.stats.steps(), steps, "event at {event}");
            let want = if event < 0.8 {
                event + 3.0 * (0.8 - event)
            } else {
                0.8
            };
            assert!((y[0] - want).abs() < 1e-14, "{} vs {want}", y[0]);
        }
    }

    #[test]
    fn without_events_the_same_bits_as_integrate() {
        struct NoEvents;
        impl TimeEventSystem<2> for NoEvents {
            type Stretch = StiffLinear;
            type Error = std::convert::Infallible;
            fn stretch(&self, _t: f64) -> Result<StiffLinear, Self::Error> {
                Ok(StiffLinear)
            }
            fn next_time_event(&self, _t: f64, _t_end: f64) -> Option<f64> {
                None
            }
        }
        let (mut a, mut b) = (Vector2::new(1.0, 0.0), Vector2::new(1.0, 0.0));
        fixed(3)
            .integrate(
                &StiffLinear,
                0.2,
                0.3,
                &mut a,
                &unused_tol(),
                &Default::default(),
            )
            .unwrap();
        integrate_across_events(
            &mut fixed(3),
            &NoEvents,
            (0.2, 0.3),
            &mut b,
            &unused_tol(),
            1,
        )
        .unwrap();
        assert_eq!(a, b);
    }

    struct Overflow;

    impl OdeSystem<1> for Overflow {
        fn rhs(&self, _t: f64, y: &Vector1<f64>) -> Vector1<f64> {
            Vector1::new(y[0] * 1e300)
        }
        fn jacobian(&self, _t: f64, _y: &Vector1<f64>) -> SMatrix<f64, 1, 1> {
            SMatrix::<f64, 1, 1>::new(-1e300)
        }
        fn time_derivative(&self, _t: f64, _y: &SVector<f64, 1>) -> SVector<f64, 1> {
            Vector1::zeros()
        }
    }

    #[test]
    fn a_non_finite_step_is_an_error_at_once_and_leaves_the_state() {
        let mut y = Vector1::new(1e300);
        let mut solver = Rosenbrock::<1>::with_stepping(Stepping::Fixed { substeps: 3 });
        let r = solver.integrate(
            &Overflow,
            0.0,
            1.0,
            &mut y,
            &unused_tol(),
            &Default::default(),
        );
        assert!(
            matches!(r, Err(OdeError::NonFinite { t }) if t == 0.0),
            "{r:?}"
        );
        assert_eq!(y[0], 1e300);
    }
}
