use super::*;
use crate::params::ControlCase;
use ode::OdeSystem;

fn held(mode: MeasurementHold, v: f64) -> Held {
    crate::dynamics::test_held(mode, (12.25, 1.31, v), 2.7)
}

fn state() -> SVector<f64, NV> {
    SVector::<f64, NV>::from([2e-3, 1.1e-5, 2.3, 0.35, 0.93, 1.7, 1.15])
}

fn scales() -> [f64; NV] {
    [1e-3, 1e-5, 1.0, 0.1, 1.0, 1.0, 1.0]
}

fn params() -> ControllerParams {
    ControllerParams {
        case: ControlCase::MassFrictionEstimator,
        ..ControllerParams::default()
    }
}

fn assert_derivatives_match(sys: &ViOde, label: &str) {
    let (t, y) = (12.253, state());
    let analytic = sys.jacobian(t, &y);
    for j in 0..NV {
        let d = 1e-6 * scales()[j];
        let (mut yp, mut ym) = (y, y);
        yp[j] += d;
        ym[j] -= d;
        let col = (sys.rhs(t, &yp) - sys.rhs(t, &ym)) / (2.0 * d);
        for i in 0..NV {
            let k = scales()[j] / scales()[i];
            let (a, n) = (analytic[(i, j)] * k, col[i] * k);
            assert!(
                (a - n).abs() <= 1e-6 * (1.0 + n.abs()),
                "{label} J[{i}][{j}]: {a} vs {n}"
            );
        }
    }
    let dt = 1e-7;
    let numeric = (sys.rhs(t + dt, &y) - sys.rhs(t - dt, &y)) / (2.0 * dt);
    let analytic = sys.time_derivative(t, &y);
    for i in 0..NV {
        let (a, n) = (analytic[i] / scales()[i], numeric[i] / scales()[i]);
        assert!(
            (a - n).abs() <= 1e-5 * (1.0 + n.abs()),
            "{label} df/dt[{i}]: {a} vs {n}"
        );
    }
}

#[test]
fn analytic_derivatives_match_finite_differences_in_both_modes() {
    let p = params();
    for calibrating in [false, true] {
        for hold in [MeasurementHold::Extrapolated, MeasurementHold::Held] {
            // Sliding (the laws adapt) and presliding (gated off).
            for v in [0.12, -0.03, 2e-3] {
                let sys = ViOde::new(&p, &p.vi, held(hold, v), calibrating);
                assert_derivatives_match(&sys, &format!("cal {calibrating} {hold:?} v {v}"));
            }
        }
    }
}

#[test]
fn only_the_active_estimate_moves_and_the_gate_stops_both() {
    let p = params();
    let y = state();
    let est = ViOde::new(&p, &p.vi, held(MeasurementHold::Held, 0.12), false).rhs(12.3, &y);
    assert!(est[M_HAT] != 0.0 && est[KF_HAT] == 0.0);
    let cal = ViOde::new(&p, &p.vi, held(MeasurementHold::Held, 0.12), true).rhs(12.3, &y);
    assert!(cal[KF_HAT] != 0.0 && cal[M_HAT] == 0.0);
    let stuck = ViOde::new(&p, &p.vi, held(MeasurementHold::Held, 1e-3), false).rhs(12.3, &y);
    assert_eq!((stuck[M_HAT], stuck[KF_HAT]), (0.0, 0.0));
}

#[test]
fn the_mass_law_has_the_true_mass_as_its_fixed_point() {
    // Filtered signals of a sliding mover of mass 3 kg with kF = 1.2: yf = M (af + kF ff / M0).
    let p = params();
    let (m, kf, af, ff) = (3.0, 1.2, 0.2, 1.0);
    let mut y = SVector::<f64, NV>::from([0.0, 1e-5, m * (af + kf * ff / p.M0), af, ff, m, kf]);
    let sys = ViOde::new(&p, &p.vi, held(MeasurementHold::Held, 0.1), false);
    assert!(sys.rhs(1.0, &y)[M_HAT].abs() < 1e-12);
    // Below the true mass the law raises the estimate, above it lowers it.
    y[M_HAT] = 2.0;
    assert!(sys.rhs(1.0, &y)[M_HAT] > 0.0);
    y[M_HAT] = 4.0;
    assert!(sys.rhs(1.0, &y)[M_HAT] < 0.0);
}

#[test]
fn at_the_z_hat_bound_the_rate_its_row_and_its_time_derivative_are_zero_together() {
    // The mover stuck (v = 0) far from xd: z_hat' = -k e pushes z_hat out through its bound.
    let p = params();
    let z_max = crate::protection::z_hat_bound(&p);
    let sys = ViOde::new(&p, &p.vi, held(MeasurementHold::Extrapolated, 0.0), false);
    let mut y = state();
    y[Z_HAT] = z_max;
    let t = 12.3;
    let e = 1.31 - (1.0 - (0.1 * std::f64::consts::PI * t).cos());
    assert!(
        -p.k * e > 0.1,
        "the free rate points out and is large: {}",
        -p.k * e
    );
    let f = sys.rhs(t, &y);
    assert_eq!(f[Z_HAT], 0.0);
    let jac = sys.jacobian(t, &y);
    assert!((0..NV).all(|j| jac[(Z_HAT, j)] == 0.0), "{jac}");
    assert_eq!(sys.time_derivative(t, &y)[Z_HAT], 0.0);
    // Just inside the bound the free law holds again, with its row.
    y[Z_HAT] = z_max * (1.0 - 1e-9);
    assert!(sys.rhs(t, &y)[Z_HAT] != 0.0);
}
