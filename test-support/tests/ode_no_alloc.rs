//! ode's `Rosenbrock::integrate` must not touch the heap: it runs inside an FMU's doStep, possibly on
//! a real-time thread. A counting global allocator (in its own test binary, so it affects no
//! other test) checks that.

use nalgebra::{Matrix2, Vector2};
use ode::{Limits, OdeSystem, Rosenbrock, Tolerance};
use test_support::alloc::allocations;

#[global_allocator]
static ALLOC: test_support::alloc::Counting = test_support::alloc::Counting;

struct VanDerPol;

impl OdeSystem<2> for VanDerPol {
    fn rhs(&self, _t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], ((1.0 - y[0] * y[0]) * y[1] - y[0]) / 1e-3)
    }
    fn jacobian(&self, _t: f64, y: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::new(
            0.0,
            1.0,
            (-2.0 * y[0] * y[1] - 1.0) / 1e-3,
            (1.0 - y[0] * y[0]) / 1e-3,
        )
    }
    // time_derivative: the default (finite difference) on purpose, it must not allocate either.
}

#[test]
fn integrate_does_not_allocate() {
    let mut solver = Rosenbrock::<2>::new();
    let tol = Tolerance::uniform(1e-6, 1e-8);
    let limits = Limits::default();
    let mut y = Vector2::new(2.0, -2.0 / 3.0);
    let tight = Limits {
        max_steps: 3,
        h_min: 0.0,
    };
    let before = allocations();
    let mut t = 0.0;
    let mut total_steps = 0;
    for _ in 0..200 {
        let stats = solver
            .integrate(&VanDerPol, t, t + 0.01, &mut y, &tol, &limits)
            .expect("integrates");
        total_steps += stats.steps();
        t += 0.01;
    }
    // The error paths too.
    let failed = solver.integrate(&VanDerPol, t, t + 100.0, &mut y, &tol, &tight);
    let after = allocations();
    assert!(failed.is_err());
    assert!(total_steps > 200, "the test must exercise many steps");
    assert_eq!(
        after - before,
        0,
        "integrate allocated {} times",
        after - before
    );
    // The counter itself works.
    let v = std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > after && v.len() == 16);
}
