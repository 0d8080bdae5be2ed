use crate::dopri5::dopri5;
use crate::test_systems::StiffLinear;
use crate::{Limits, OdeError, OdeSystem, Rosenbrock, Tolerance};
use nalgebra::{Matrix2, SMatrix, SVector, Vector1, Vector2};

/// Prothero-Robinson: y' = lambda (y - cos t) - sin t, exact y = cos t for y(0) = 1.
struct ProtheroRobinson {
    lambda: f64,
    analytic_dfdt: bool,
}

impl OdeSystem<1> for ProtheroRobinson {
    fn rhs(&self, t: f64, y: &Vector1<f64>) -> Vector1<f64> {
        Vector1::new(self.lambda * (y[0] - t.cos()) - t.sin())
    }
    fn jacobian(&self, _t: f64, _y: &Vector1<f64>) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(self.lambda)
    }
    fn time_derivative(&self, t: f64, y: &Vector1<f64>) -> Vector1<f64> {
        if self.analytic_dfdt {
            Vector1::new(self.lambda * t.sin() - t.cos())
        } else {
            let dt = f64::EPSILON.sqrt() * t.abs().max(1.0);
            (self.rhs(t + dt, y) - self.rhs(t, y)) / dt
        }
    }
}

/// Van der Pol in Hairer & Wanner's scaling: y1' = y2, y2' = ((1 - y1^2) y2 - y1) / eps.
/// Period about 1.6 for small eps, with jumps of stiffness about 3 / eps.
struct VanDerPol {
    eps: f64,
}

impl OdeSystem<2> for VanDerPol {
    fn rhs(&self, _t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.eps)
    }
    fn jacobian(&self, _t: f64, y: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::new(
            0.0,
            1.0,
            (-2.0 * y[0] * y[1] - 1.0) / self.eps,
            (1.0 - y[0] * y[0]) / self.eps,
        )
    }
    fn time_derivative(&self, _t: f64, _y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::zeros()
    }
}

/// A right-hand side that turns NaN beyond t = 0.5.
struct NanAfterHalf;

impl OdeSystem<1> for NanAfterHalf {
    fn rhs(&self, t: f64, y: &Vector1<f64>) -> Vector1<f64> {
        Vector1::new(if t > 0.5 { f64::NAN } else { -y[0] })
    }
    fn jacobian(&self, _t: f64, _y: &Vector1<f64>) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(-1.0)
    }
}

/// Jacobian so large that I/(h gamma) - J is singular to working precision for any sane h.
struct HugeRankOneJacobian;

impl OdeSystem<2> for HugeRankOneJacobian {
    fn rhs(&self, _t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        -y
    }
    fn jacobian(&self, _t: f64, _y: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::from_element(1e300)
    }
}

fn limits() -> Limits {
    Limits {
        max_steps: 1_000_000,
        h_min: 0.0,
    }
}

#[test]
fn prothero_robinson_stiff_is_accurate_with_few_steps() {
    for analytic_dfdt in [true, false] {
        let sys = ProtheroRobinson {
            lambda: -1e5,
            analytic_dfdt,
        };
        let mut y = Vector1::new(1.0);
        let mut solver = Rosenbrock::<1>::new();
        let tol = Tolerance::uniform(1e-6, 1e-8);
        let stats = solver
            .integrate(&sys, 0.0, 10.0, &mut y, &tol, &limits())
            .unwrap();
        let err = (y[0] - 10f64.cos()).abs();
        assert!(err < 1e-6, "dfdt analytic {analytic_dfdt}: error {err:e}");
        // An explicit method would need ~3e5 steps for stability alone.
        assert!(stats.accepted < 400, "{stats:?}");
    }
}

#[test]
fn stiff_linear_system_matches_exact_solution() {
    let mut solver = Rosenbrock::<2>::new();
    let tol = Tolerance::uniform(1e-8, 1e-10);
    let mut y = Vector2::new(1.0, 0.0);
    let mut t = 0.0;
    // Also exercises the carried step size across many calls.
    for k in 1..=50 {
        let t1 = 0.1 * k as f64;
        solver
            .integrate(&StiffLinear, t, t1, &mut y, &tol, &limits())
            .unwrap();
        t = t1;
        let exact = StiffLinear::exact(t);
        assert!((y - exact).amax() < 1e-7, "t = {t}: {y:?} vs {exact:?}");
    }
}

#[test]
fn van_der_pol_stiff_matches_dopri5() {
    let sys = VanDerPol { eps: 1e-4 };
    let (t0, t1) = (0.0, 2.0);
    let mut y_ref = Vector2::new(2.0, -2.0 / 3.0);
    dopri5(&sys, t0, t1, &mut y_ref, 1e-12, &[1e-12; 2], 50_000_000).unwrap();
    let mut y = Vector2::new(2.0, -2.0 / 3.0);
    let mut solver = Rosenbrock::<2>::new();
    let stats = solver
        .integrate(
            &sys,
            t0,
            t1,
            &mut y,
            &Tolerance::uniform(1e-9, 1e-9),
            &limits(),
        )
        .unwrap();
    let err = (y - y_ref).amax();
    assert!(err < 1e-8, "error {err:e}, {y:?} vs {y_ref:?}");
    assert!(stats.accepted < 20_000, "{stats:?}");
}

/// Constant steps: one call per step, a tolerance so loose that each single step is accepted.
fn fixed_step_error(n: usize) -> f64 {
    let sys = VanDerPol { eps: 1.0 };
    let (t0, t1) = (0.0, 1.0);
    let mut y_ref = Vector2::new(2.0, -2.0 / 3.0);
    dopri5(&sys, t0, t1, &mut y_ref, 1e-13, &[1e-13; 2], 10_000_000).unwrap();
    let mut y = Vector2::new(2.0, -2.0 / 3.0);
    let mut solver = Rosenbrock::<2>::new();
    let h = (t1 - t0) / n as f64;
    solver.set_h_next(Some(h));
    for k in 0..n {
        let t = t0 + k as f64 * h;
        let stats = solver
            .integrate(
                &sys,
                t,
                t + h,
                &mut y,
                &Tolerance::uniform(1e6, 1e6),
                &limits(),
            )
            .unwrap();
        assert_eq!(stats.steps(), 1);
    }
    (y - y_ref).amax()
}

#[test]
fn empirical_order_is_four() {
    let errors: Vec<f64> = [10, 20, 40, 80]
        .iter()
        .map(|&n| fixed_step_error(n))
        .collect();
    println!("fixed-step errors at h = 1/10 .. 1/80: {errors:?}");
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        println!("observed order {order:.3}");
        assert!(
            (order - 4.0).abs() < 0.35,
            "observed order {order} from {errors:?}"
        );
    }
}

#[test]
fn empirical_order_is_four_with_time_dependence() {
    // Non-stiff Prothero-Robinson: the d_i h df/dt terms must be right for order 4.
    let sys = ProtheroRobinson {
        lambda: -1.0,
        analytic_dfdt: true,
    };
    let run = |n: usize| {
        let mut y = Vector1::new(1.0);
        let mut solver = Rosenbrock::<1>::new();
        let h = 2.0 / n as f64;
        solver.set_h_next(Some(h));
        for k in 0..n {
            let t = k as f64 * h;
            solver
                .integrate(
                    &sys,
                    t,
                    t + h,
                    &mut y,
                    &Tolerance::uniform(1e6, 1e6),
                    &limits(),
                )
                .unwrap();
        }
        (y[0] - 2f64.cos()).abs()
    };
    let (e1, e2) = (run(10), run(20));
    let order = (e1 / e2).log2();
    assert!(order > 3.6, "observed order {order}: {e1:e} {e2:e}");
}

#[test]
fn lands_exactly_and_carries_step_size() {
    let sys = VanDerPol { eps: 0.2 };
    let tol = Tolerance::uniform(1e-7, 1e-9);
    let mut solver = Rosenbrock::<2>::new();
    assert_eq!(solver.h_next(), None);
    let mut y = Vector2::new(2.0, -2.0 / 3.0);
    let first = solver
        .integrate(&sys, 0.0, 0.3, &mut y, &tol, &limits())
        .unwrap();
    let carried = solver.h_next().expect("a step size is carried");
    assert!(carried > 0.0);
    // A fresh solver from the same point needs the starting-step estimate; the carried one
    // does not (one rhs evaluation fewer at least, usually fewer rejections too).
    let mut y_a = y;
    let mut fresh = Rosenbrock::<2>::new();
    let a = fresh
        .integrate(&sys, 0.3, 0.6, &mut y_a, &tol, &limits())
        .unwrap();
    let mut y_b = y;
    let b = solver
        .integrate(&sys, 0.3, 0.6, &mut y_b, &tol, &limits())
        .unwrap();
    assert!(b.rhs_evals < a.rhs_evals, "{a:?} {b:?} (first {first:?})");
    assert!((y_a - y_b).amax() < 1e-6);
    solver.reset();
    assert_eq!(solver.h_next(), None);
}

#[test]
fn too_many_steps_leaves_state_unchanged() {
    let sys = VanDerPol { eps: 1e-4 };
    let mut solver = Rosenbrock::<2>::new();
    let y0 = Vector2::new(2.0, -2.0 / 3.0);
    let mut y = y0;
    let limits = Limits {
        max_steps: 5,
        h_min: 0.0,
    };
    let r = solver.integrate(
        &sys,
        0.0,
        2.0,
        &mut y,
        &Tolerance::uniform(1e-8, 1e-8),
        &limits,
    );
    match r {
        Err(OdeError::TooManySteps { t_reached, steps }) => {
            assert_eq!(steps, 5);
            assert!(t_reached > 0.0 && t_reached < 2.0);
        }
        other => panic!("expected TooManySteps, got {other:?}"),
    }
    assert_eq!(y, y0);
    assert_eq!(solver.h_next(), None);
}

#[test]
fn non_finite_rhs_is_an_error_and_leaves_state_unchanged() {
    let mut solver = Rosenbrock::<1>::new();
    let mut y = Vector1::new(1.0);
    let tol = Tolerance::uniform(1e-6, 1e-6);
    solver
        .integrate(&NanAfterHalf, 0.0, 0.4, &mut y, &tol, &limits())
        .unwrap();
    let (y_before, h_before) = (y, solver.h_next());
    let r = solver.integrate(&NanAfterHalf, 0.4, 1.0, &mut y, &tol, &limits());
    assert!(matches!(r, Err(OdeError::NonFinite { .. })), "{r:?}");
    assert_eq!(y, y_before);
    assert_eq!(solver.h_next(), h_before);

    let mut y = Vector1::new(f64::INFINITY);
    let r = solver.integrate(&NanAfterHalf, 0.0, 0.1, &mut y, &tol, &limits());
    assert!(matches!(r, Err(OdeError::NonFinite { .. })), "{r:?}");
}

#[test]
fn singular_matrix_is_detected() {
    let mut solver = Rosenbrock::<2>::new();
    let mut y = Vector2::new(1.0, 1.0);
    let r = solver.integrate(
        &HugeRankOneJacobian,
        0.0,
        1.0,
        &mut y,
        &Tolerance::uniform(1e-6, 1e-6),
        &limits(),
    );
    assert!(matches!(r, Err(OdeError::Singular { .. })), "{r:?}");
    assert_eq!(y, Vector2::new(1.0, 1.0));
}

#[test]
fn step_below_h_min_is_an_error() {
    let sys = ProtheroRobinson {
        lambda: -1e5,
        analytic_dfdt: true,
    };
    let mut solver = Rosenbrock::<1>::new();
    let mut y = Vector1::new(2.0); // far off the slow manifold: a fast transient to resolve
    let r = solver.integrate(
        &sys,
        0.0,
        1.0,
        &mut y,
        &Tolerance::uniform(1e-10, 1e-12),
        &Limits {
            max_steps: 1000,
            h_min: 1e-3,
        },
    );
    assert!(matches!(r, Err(OdeError::StepTooSmall { .. })), "{r:?}");
    assert_eq!(y, Vector1::new(2.0));
}

#[test]
fn deterministic_bit_for_bit() {
    let run = || {
        let mut solver = Rosenbrock::<2>::new();
        let mut y = Vector2::new(2.0, -2.0 / 3.0);
        let tol = Tolerance::uniform(1e-6, 1e-6);
        let mut t = 0.0;
        for _ in 0..100 {
            solver
                .integrate(
                    &VanDerPol { eps: 0.02 },
                    t,
                    t + 0.7,
                    &mut y,
                    &tol,
                    &limits(),
                )
                .unwrap();
            t += 0.7;
        }
        (
            y[0].to_bits(),
            y[1].to_bits(),
            solver.h_next().map(f64::to_bits),
        )
    };
    assert_eq!(run(), run());
}

#[test]
fn empty_interval_and_backward_integration() {
    let mut solver = Rosenbrock::<2>::new();
    let mut y = Vector2::new(1.0, 0.0);
    let stats = solver
        .integrate(
            &StiffLinear,
            1.0,
            1.0,
            &mut y,
            &Tolerance::uniform(1e-8, 1e-10),
            &limits(),
        )
        .unwrap();
    assert_eq!(stats.steps(), 0);
    assert_eq!(y, Vector2::new(1.0, 0.0));

    // Backward along the slow mode only (the fast one grows backwards in time).
    let sys = VanDerPol { eps: 1.0 };
    let tol = Tolerance::uniform(1e-10, 1e-12);
    let mut y = Vector2::new(2.0, -2.0 / 3.0);
    solver
        .integrate(&sys, 0.0, 2.0, &mut y, &tol, &limits())
        .unwrap();
    solver.reset();
    solver
        .integrate(&sys, 2.0, 0.0, &mut y, &tol, &limits())
        .unwrap();
    assert!((y - Vector2::new(2.0, -2.0 / 3.0)).amax() < 1e-7, "{y:?}");
}

#[test]
fn dimension_three_generic() {
    // The plant's dimension: a stiff chain with exact solution e^{-t}, e^{-10t}, e^{-1e4 t}.
    struct Diag;
    impl OdeSystem<3> for Diag {
        fn rhs(&self, _t: f64, y: &SVector<f64, 3>) -> SVector<f64, 3> {
            SVector::<f64, 3>::new(-y[0], -10.0 * y[1], -1e4 * y[2])
        }
        fn jacobian(&self, _t: f64, _y: &SVector<f64, 3>) -> SMatrix<f64, 3, 3> {
            SMatrix::<f64, 3, 3>::from_diagonal(&SVector::<f64, 3>::new(-1.0, -10.0, -1e4))
        }
    }
    let mut solver = Rosenbrock::<3>::new();
    let mut y = SVector::<f64, 3>::new(1.0, 1.0, 1.0);
    solver
        .integrate(
            &Diag,
            0.0,
            1.0,
            &mut y,
            &Tolerance::uniform(1e-9, 1e-12),
            &limits(),
        )
        .unwrap();
    assert!((y[0] - (-1f64).exp()).abs() < 1e-8);
    assert!((y[1] - (-10f64).exp()).abs() < 1e-8);
    assert!(y[2].abs() < 1e-10);
}
