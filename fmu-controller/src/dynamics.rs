//! The controller's state equations over one communication step, as an [`ode::OdeSystem`].
//!
//! Sampled-data semantics: over [t_k, t_k + h] the applied control u_k is held (it is what the
//! plant receives, a zero-order hold), so the filter u_f and the regressor phi see u_k. The
//! measured a is held; x and v are extended by their measured derivatives (or held, by
//! [`MeasurementHold`]); the reference xd(t) is evaluated continuously. So e(t) = x(t) - xd(t)
//! and r(t) = sigma0 |v(t)| / g(v(t)) vary inside the step.

use crate::filters;
use crate::hold::Measured;
use crate::law::{self, Masses};
use crate::mass_estimator;
use crate::observer::{self, NominalFriction};
use crate::params::{ControlCase, ControllerParams, MassRegressor, MeasurementHold};
use crate::projection;
use crate::protection;
use crate::reference::Reference;
use nalgebra::{SMatrix, SVector};

/// Number of controller states.
pub const N: usize = 6;
/// Lag state of Ki/(tau s + 1).
pub const W: usize = 0;
/// Observed bristle deflection.
pub const Z_HAT: usize = 1;
/// Normal-force scale estimate.
pub const THETA1_HAT: usize = 2;
/// Filtered control u/(sigma1 s + sigma0).
pub const U_F: usize = 3;
/// State of the filtered derivative a_f: sigma1 q' = sigma0 (v - q).
pub const Q: usize = 4;
/// Inverse-mass estimate.
pub const THETA2_HAT: usize = 5;

/// Inputs over one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held {
    /// x, v, a sampled at t_k and their extension over the step.
    pub measured: Measured,
    /// The control u_k applied to the plant over the step.
    pub u: f64,
    pub reference: Reference,
}

/// The controller ODE for one step: parameters, nominal friction and the held inputs.
pub struct ControllerOde<'a> {
    p: &'a ControllerParams,
    f: NominalFriction,
    held: Held,
    /// |z_hat| bound (infinite: no projection).
    z_max: f64,
}

/// The signals every rate is built from, at one (t, y).
struct Signals {
    v: f64,
    /// g(v), and the exponential it shares with g'(v), which only df/dt needs.
    g: f64,
    stribeck_exp: f64,
    /// r(v(t)) = sigma0 |v| / g(v).
    r: f64,
    e: f64,
    /// de/dt of the extension: dx/dt - xd'(t).
    e_rate: f64,
    /// Projected observer rate, and whether the projection acted.
    z_hat_dot: f64,
    z_projected: bool,
    m: Masses,
    z_m: f64,
    phi: f64,
    /// The normalisers m^2 of eq 17 and eq 28 (1 inside their scales).
    norm1: f64,
    norm2: f64,
}

impl<'a> ControllerOde<'a> {
    pub fn new(p: &'a ControllerParams, held: Held) -> Self {
        ControllerOde {
            p,
            f: NominalFriction::from_params(p),
            held,
            z_max: protection::z_hat_bound(p),
        }
    }

    fn signals(&self, t: f64, y: &SVector<f64, N>) -> Signals {
        let (p, f, h) = (self.p, &self.f, &self.held);
        let rs = h.reference.at(t);
        let ms = h.measured.at(t);
        let stribeck_exp = f.stribeck_exp(ms.v);
        let g = f.g_given_exp(stribeck_exp);
        let r = f.rate_given_g(ms.v, g);
        let e = ms.x - rs.xd;
        let free = f.z_hat_dot(ms.v, r, y[THETA1_HAT], y[Z_HAT], p.k, e);
        let (z_hat_dot, z_projected) = protection::project_z_hat(self.z_max, y[Z_HAT], free);
        let f_hat = f.f_hat(y[Z_HAT], z_hat_dot, ms.v);
        let m = law::masses(p.case, p.M0, y[THETA1_HAT], y[THETA2_HAT]);
        let z_m = y[U_F] - filters::a_f(f, m.filter, ms.v, y[Q]);
        let phi = mass_estimator::regressor(p.mass_regressor, h.u, f_hat);
        let (norm1, norm2) =
            protection::normalisers(p, r * y[Z_HAT], z_m - y[Z_HAT], phi, h.measured.a);
        Signals {
            v: ms.v,
            g,
            stribeck_exp,
            r,
            e,
            e_rate: h.measured.x_rate(t) - rs.xd_dot,
            z_hat_dot,
            z_projected,
            m,
            z_m,
            phi,
            norm1,
            norm2,
        }
    }

    /// Projected eq 17 rate (zero where theta1_hat is not adapted), and whether projection acted.
    fn theta1_rate(&self, y: &SVector<f64, N>, s: &Signals) -> (f64, bool) {
        if !self.p.case.adapts_theta1() {
            return (0.0, false);
        }
        let mut rate = observer::theta1_hat_dot(self.p.gamma1, s.r, y[Z_HAT], s.z_m) / s.norm1;
        if !rate.is_finite() {
            // The product overflowed (inf/inf, a z_m of 1e300 from an importer's state): the
            // same normalised rate from scaled factors.
            let pr = &self.p.protection;
            rate = -protection::normalised_rate_of_large(
                self.p.gamma1,
                (s.r * y[Z_HAT], pr.theta1_regressor_scale),
                (s.z_m - y[Z_HAT], pr.theta1_error_scale),
            );
        }
        projection::project_rate(&self.p.theta1_projection, y[THETA1_HAT], rate)
    }

    /// Projected eq 28 rate (zero outside case V), and whether projection acted.
    fn theta2_rate(&self, y: &SVector<f64, N>, s: &Signals) -> (f64, bool) {
        if !self.p.case.runs_mass_estimator() {
            return (0.0, false);
        }
        let rate = mass_estimator::theta2_hat_dot(
            self.p.gamma2,
            self.held.measured.a,
            y[THETA2_HAT],
            s.phi,
        ) / s.norm2;
        projection::project_rate(&self.p.theta2_projection, y[THETA2_HAT], rate)
    }

    fn u_f_input(&self, v: f64) -> f64 {
        filters::u_f_input(&self.f, self.held.u, v, self.p.z_m_includes_sigma2)
    }
}

impl ode::OdeSystem<N> for ControllerOde<'_> {
    fn rhs(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        let (p, f) = (self.p, &self.f);
        let s = self.signals(t, y);
        let mut dy = SVector::<f64, N>::zeros();
        dy[W] = law::w_dot(p.tau, y[W], s.e);
        if p.case.compensates_friction() {
            dy[Z_HAT] = s.z_hat_dot;
        }
        dy[THETA1_HAT] = self.theta1_rate(y, &s).0;
        dy[U_F] = filters::u_f_dot(f, y[U_F], self.u_f_input(s.v));
        dy[Q] = filters::q_dot(f, y[Q], s.v);
        dy[THETA2_HAT] = self.theta2_rate(y, &s).0;
        dy
    }

    fn jacobian(&self, t: f64, y: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let (p, f) = (self.p, &self.f);
        let s = self.signals(t, y);
        let (r, z_hat) = (s.r, y[Z_HAT]);
        let mut jac = SMatrix::<f64, N, N>::zeros();

        jac[(W, W)] = -1.0 / p.tau;

        // z_hat' = v - theta1_hat r z_hat - k e (0 where projected). The normalisers' own
        // derivatives are left out below: a W-method's error control absorbs them, and they are
        // 1 (and constant) wherever the laws run as printed.
        let free = f64::from(!s.z_projected);
        let zd_z = -y[THETA1_HAT] * r * free;
        let zd_th1 = -r * z_hat * free;
        if p.case.compensates_friction() {
            jac[(Z_HAT, Z_HAT)] = zd_z;
            jac[(Z_HAT, THETA1_HAT)] = zd_th1;
        }

        // theta1_hat' = -gamma1 r z_hat (z_m - z_hat), z_m = u_f - (m/sigma1)(v - q).
        if p.case.adapts_theta1() && !self.theta1_rate(y, &s).1 {
            let c = -p.gamma1 * r / s.norm1;
            jac[(THETA1_HAT, Z_HAT)] = c * (s.z_m - 2.0 * z_hat);
            jac[(THETA1_HAT, U_F)] = c * z_hat;
            jac[(THETA1_HAT, Q)] = c * z_hat * s.m.filter / f.sigma1;
            if p.case == ControlCase::MassEstimator {
                // m = 1/theta2_hat: dz_m/dtheta2_hat = (v - q) / (sigma1 theta2_hat^2).
                let th2 = y[THETA2_HAT];
                jac[(THETA1_HAT, THETA2_HAT)] = c * z_hat * (s.v - y[Q]) / (f.sigma1 * th2 * th2);
            }
        }

        jac[(U_F, U_F)] = -f.sigma0 / f.sigma1;
        jac[(Q, Q)] = -f.sigma0 / f.sigma1;

        // theta2_hat' = gamma2 (a - theta2_hat phi) phi, phi = u - F_hat or u.
        if p.case.runs_mass_estimator() && !self.theta2_rate(y, &s).1 {
            let th2 = y[THETA2_HAT];
            jac[(THETA2_HAT, THETA2_HAT)] = -p.gamma2 * s.phi * s.phi / s.norm2;
            if p.mass_regressor == MassRegressor::NetForce {
                let g_phi = p.gamma2 * (self.held.measured.a - 2.0 * th2 * s.phi) / s.norm2;
                // F_hat = sigma0 z_hat + sigma1 z_hat' + sigma2 v.
                jac[(THETA2_HAT, Z_HAT)] = -g_phi * (f.sigma0 + f.sigma1 * zd_z);
                jac[(THETA2_HAT, THETA1_HAT)] = -g_phi * f.sigma1 * zd_th1;
            }
        }
        jac
    }

    /// df/dt through the reference xd(t) and the extension of x and v: de/dt = dx/dt - xd',
    /// dv/dt = a (0 when held), dr/dt = r'(v) dv/dt.
    fn time_derivative(&self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N> {
        let (p, f) = (self.p, &self.f);
        let s = self.signals(t, y);
        let dv = self.held.measured.v_rate();
        let dg = f.g_slope_given_exp(s.v, s.stribeck_exp);
        let dr = if p.measurement_hold == MeasurementHold::Held {
            0.0
        } else {
            f.rate_slope_given(s.v, s.g, dg) * dv
        };
        let z_hat = y[Z_HAT];
        let mut dt = SVector::<f64, N>::zeros();
        dt[W] = s.e_rate / p.tau;
        // d/dt of z_hat' = v - theta1_hat r z_hat - k e.
        let dzd = (dv - y[THETA1_HAT] * z_hat * dr - p.k * s.e_rate) * f64::from(!s.z_projected);
        if p.case.compensates_friction() {
            dt[Z_HAT] = dzd;
        }
        if p.case.adapts_theta1() && !self.theta1_rate(y, &s).1 {
            let dz_m = -s.m.filter / f.sigma1 * dv;
            dt[THETA1_HAT] = -p.gamma1 * z_hat * (dr * (s.z_m - z_hat) + s.r * dz_m) / s.norm1;
        }
        let du_in = if p.z_m_includes_sigma2 {
            -f.sigma2 * dv
        } else {
            0.0
        };
        dt[U_F] = du_in / f.sigma1;
        dt[Q] = f.sigma0 * dv / f.sigma1;
        if p.case.runs_mass_estimator()
            && p.mass_regressor == MassRegressor::NetForce
            && !self.theta2_rate(y, &s).1
        {
            let dphi = -(f.sigma1 * dzd + f.sigma2 * dv);
            let a = self.held.measured.a;
            dt[THETA2_HAT] = p.gamma2 * (a - 2.0 * y[THETA2_HAT] * s.phi) * dphi / s.norm2;
        }
        dt
    }
}

/// Absolute tolerances: `rtol` times each state's nominal scale, so that the error test means the
/// same relative accuracy for states of very different size (z_hat ~ 1e-5 m, theta ~ 1).
pub fn tolerance(p: &ControllerParams) -> ode::Tolerance<N> {
    let mut scale = [0.0; N];
    scale[W] = 1e-4; // tracking errors of the paper's scenario are ~1e-4..1e-2 m
    scale[Z_HAT] = p.Fc / p.sigma0; // sliding bristle deflection
    scale[THETA1_HAT] = 1.0;
    scale[U_F] = p.Fc / p.sigma0; // u/sigma0 for u ~ Fc
    scale[Q] = p.vs; // the velocity scale at which friction changes
    scale[THETA2_HAT] = p.theta2_hat0;
    ode::Tolerance {
        rtol: p.rtol,
        atol: scale.map(|s| p.rtol * s),
    }
}

/// Held inputs for the state equations' tests: a sample at (t_k, x, v) with a = 0.4 m/s2, the
/// applied u, and the paper's reference trajectory.
#[cfg(test)]
pub(crate) fn test_held(mode: MeasurementHold, (t_k, x, v): (f64, f64, f64), u: f64) -> Held {
    Held {
        measured: Measured {
            t_k,
            x,
            v,
            a: 0.4,
            mode,
        },
        u,
        reference: Reference::Sinusoid {
            offset: 1.0,
            amplitude: 1.0,
            omega: 0.1 * std::f64::consts::PI,
            phase: 1.5 * std::f64::consts::PI,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Projection;
    use ode::OdeSystem;

    fn held(mode: MeasurementHold) -> Held {
        test_held(mode, (2.25, 0.31, 0.0012), 1.7)
    }

    fn state() -> SVector<f64, N> {
        SVector::<f64, N>::from([2e-3, 1.1e-5, 0.8, 1.3e-5, 0.9e-3, 0.7])
    }

    fn scales() -> [f64; N] {
        [1e-3, 1e-5, 1.0, 1e-5, 1e-3, 1.0]
    }

    /// Central differences with steps scaled to each state's size.
    fn fd_jacobian(sys: &ControllerOde, t: f64, y: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let mut jac = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            let d = 1e-6 * scales()[j];
            let (mut yp, mut ym) = (*y, *y);
            yp[j] += d;
            ym[j] -= d;
            jac.set_column(j, &((sys.rhs(t, &yp) - sys.rhs(t, &ym)) / (2.0 * d)));
        }
        jac
    }

    fn assert_derivatives_match(p: &ControllerParams, y: &SVector<f64, N>) {
        let sys = ControllerOde::new(p, held(p.measurement_hold));
        let t = 2.253;
        let analytic = sys.jacobian(t, y);
        let numeric = fd_jacobian(&sys, t, y);
        for i in 0..N {
            for j in 0..N {
                // Compare in scaled units: d(y_i/s_i)/d(y_j/s_j).
                let k = scales()[j] / scales()[i];
                let (a, n) = (analytic[(i, j)] * k, numeric[(i, j)] * k);
                assert!(
                    (a - n).abs() <= 1e-6 * (1.0 + n.abs()),
                    "{:?} J[{i}][{j}]: analytic {a} vs numeric {n}",
                    p.case
                );
            }
        }
        let dt = 1e-7;
        let numeric_t = (sys.rhs(t + dt, y) - sys.rhs(t - dt, y)) / (2.0 * dt);
        let analytic_t = sys.time_derivative(t, y);
        for i in 0..N {
            let (a, n) = (analytic_t[i] / scales()[i], numeric_t[i] / scales()[i]);
            assert!(
                (a - n).abs() <= 1e-5 * (1.0 + n.abs()),
                "{:?} {:?} df/dt[{i}]: {a} vs {n}",
                p.case,
                p.measurement_hold
            );
        }
    }

    #[test]
    fn analytic_derivatives_match_finite_differences_in_every_configuration() {
        for case in ControlCase::ALL {
            for regressor in [MassRegressor::NetForce, MassRegressor::ControlInput] {
                for with_sigma2 in [false, true] {
                    for hold in [MeasurementHold::Extrapolated, MeasurementHold::Held] {
                        let p = ControllerParams {
                            case,
                            mass_regressor: regressor,
                            z_m_includes_sigma2: with_sigma2,
                            measurement_hold: hold,
                            ..ControllerParams::default()
                        };
                        assert_derivatives_match(&p, &state());
                    }
                }
            }
        }
    }

    #[test]
    fn jacobian_rows_vanish_where_projection_holds_the_estimate() {
        let bound = Projection {
            enabled: true,
            min: 0.8,
            max: 2.0,
        };
        let p = ControllerParams {
            theta1_projection: bound,
            theta2_projection: Projection { min: 0.7, ..bound },
            ..ControllerParams::default()
        };
        let sys = ControllerOde::new(&p, held(MeasurementHold::Held));
        let y = state();
        let dy = sys.rhs(2.3, &y);
        // At the lower bounds the laws push down here, so both rates and rows are zero.
        assert_eq!(dy[THETA1_HAT], 0.0);
        assert_eq!(dy[THETA2_HAT], 0.0);
        let jac = sys.jacobian(2.3, &y);
        assert!(jac.row(THETA1_HAT).iter().all(|&x| x == 0.0));
        assert!(jac.row(THETA2_HAT).iter().all(|&x| x == 0.0));
        let dt = sys.time_derivative(2.3, &y);
        assert_eq!((dt[THETA1_HAT], dt[THETA2_HAT]), (0.0, 0.0));
        // Unprojected, the same state has both rates negative (the premise of the test).
        let free = ControllerParams::default();
        let dy_free = ControllerOde::new(&free, held(MeasurementHold::Held)).rhs(2.3, &y);
        assert!(dy_free[THETA1_HAT] < 0.0 && dy_free[THETA2_HAT] < 0.0);
    }

    #[test]
    fn tolerances_scale_with_the_states() {
        let tol = tolerance(&ControllerParams::default());
        assert_eq!(tol.rtol, 1e-6);
        assert!((tol.atol[Z_HAT] - 1e-11).abs() < 1e-24);
        assert!((tol.atol[THETA2_HAT] - 1e-6).abs() < 1e-20);
    }
}
