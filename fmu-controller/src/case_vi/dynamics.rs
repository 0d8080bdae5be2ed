//! Case VI's state equations over one communication step, as an [`ode::OdeSystem`] of its own
//! (its states are not those of cases I-V, whose integration stays untouched).
//!
//! The inputs are seen as in the other cases (see [`crate::dynamics`]): the applied u_k held,
//! a held, x and v extended by the measured hold, the reference continuous. Over a step the
//! estimator is in one mode: calibrating (M_hat held, kF_hat adapts) or estimating (kF_hat held,
//! M_hat adapts); the controller splits a step at the end of the calibration window.

use super::law;
use crate::dynamics::Held;
use crate::law as control;
use crate::observer::NominalFriction;
use crate::params::ViParams;
use crate::params::{ControllerParams, MeasurementHold};
use nalgebra::{SMatrix, SVector};

/// Number of case VI states.
pub const NV: usize = 7;
/// Lag state of Ki/(tau s + 1).
pub const W: usize = 0;
/// Observed bristle deflection.
pub const Z_HAT: usize = 1;
/// Filtered u - sigma2 v (N).
pub const YF: usize = 2;
/// Filtered measured acceleration (m/s2).
pub const AF: usize = 3;
/// Filtered sliding shape g(v) tanh(v/v_eps) (N).
pub const FF: usize = 4;
/// Mass estimate (kg).
pub const M_HAT: usize = 5;
/// Friction-level estimate (ratio of true to nominal friction).
pub const KF_HAT: usize = 6;

/// theta1_hat as case VI uses it: the normal-force scale M0/M the estimates imply, with the
/// friction level folded in, M0 / (kF_hat M_hat).
#[allow(non_snake_case)]
pub fn theta1_hat(M0: f64, y: &SVector<f64, NV>) -> f64 {
    M0 / (y[KF_HAT] * y[M_HAT])
}

/// The case VI ODE for one step.
pub struct ViOde<'a> {
    p: &'a ControllerParams,
    vi: &'a ViParams,
    f: NominalFriction,
    held: Held,
    calibrating: bool,
    /// The bound of |z_hat| (infinite when its projection is off), as in cases II-V.
    z_max: f64,
}

/// The signals every rate is built from, at one (t, y).
struct Signals {
    v: f64,
    /// g(v), and the exponential it shares with g'(v), which only df/dt needs.
    g: f64,
    stribeck_exp: f64,
    r: f64,
    e: f64,
    e_rate: f64,
    theta1: f64,
    /// Projected observer rate, and whether the projection acted.
    z_hat_dot: f64,
    z_projected: bool,
    /// phi = af + kF_hat ff / M0 (m/s2) and the error eps = yf - M_hat phi (N).
    phi: f64,
    eps: f64,
    gate: f64,
}

impl<'a> ViOde<'a> {
    pub fn new(p: &'a ControllerParams, vi: &'a ViParams, held: Held, calibrating: bool) -> Self {
        ViOde {
            p,
            vi,
            f: NominalFriction::from_params(p),
            held,
            calibrating,
            z_max: crate::protection::z_hat_bound(p),
        }
    }

    fn signals(&self, t: f64, y: &SVector<f64, NV>) -> Signals {
        let (p, h) = (self.p, &self.held);
        let rs = h.reference.at(t);
        let ms = h.measured.at(t);
        let stribeck_exp = self.f.stribeck_exp(ms.v);
        let g = self.f.g_given_exp(stribeck_exp);
        let r = self.f.rate_given_g(ms.v, g);
        let e = ms.x - rs.xd;
        let theta1 = theta1_hat(p.M0, y);
        let phi = y[AF] + y[KF_HAT] * y[FF] / p.M0;
        let (z_hat_dot, z_projected) = crate::protection::project_z_hat(
            self.z_max,
            y[Z_HAT],
            self.f.z_hat_dot(ms.v, r, theta1, y[Z_HAT], p.k, e),
        );
        Signals {
            v: ms.v,
            g,
            stribeck_exp,
            r,
            e,
            e_rate: h.measured.x_rate(t) - rs.xd_dot,
            theta1,
            z_hat_dot,
            z_projected,
            phi,
            eps: y[YF] - y[M_HAT] * phi,
            gate: law::gate(ms.v, self.vi.v_dz),
        }
    }

    /// The regressor of the friction-level law, psi = M_hat ff / M0 (N).
    fn psi(&self, y: &SVector<f64, NV>) -> f64 {
        y[M_HAT] * y[FF] / self.p.M0
    }

    /// Projected rate of kF_hat (calibrating) or M_hat (estimating): (which state, rate, whether
    /// the projection acted).
    fn adaptation(&self, y: &SVector<f64, NV>, s: &Signals) -> (usize, f64, bool) {
        let vi = self.vi;
        if self.calibrating {
            let n = law::normalized(s.eps, self.psi(y), vi.nuF);
            let rate = s.gate * vi.gammaF * n.value;
            let (rate, acted) = law::project(y[KF_HAT], rate, vi.kF_min, vi.kF_max);
            (KF_HAT, rate, acted)
        } else {
            let n = law::normalized(s.eps, s.phi, vi.nu);
            let rate = s.gate * vi.gamma * n.value;
            let (rate, acted) = law::project(y[M_HAT], rate, vi.M_min, vi.M_max);
            (M_HAT, rate, acted)
        }
    }

    /// The Jacobian row of the active adaptation law.
    fn adaptation_row(&self, y: &SVector<f64, NV>, s: &Signals, jac: &mut SMatrix<f64, NV, NV>) {
        let (p, vi) = (self.p, self.vi);
        let (m, k, ff) = (y[M_HAT], y[KF_HAT], y[FF]);
        // eps = yf - m (af + k ff / M0).
        let d_eps = [
            (YF, 1.0),
            (AF, -m),
            (FF, -m * k / p.M0),
            (KF_HAT, -m * ff / p.M0),
            (M_HAT, -s.phi),
        ];
        let (row, c, n, d_reg): (usize, f64, law::Normalized, [(usize, f64); 2]) =
            if self.calibrating {
                let psi = self.psi(y);
                let n = law::normalized(s.eps, psi, vi.nuF);
                (
                    KF_HAT,
                    s.gate * vi.gammaF,
                    n,
                    [(FF, m / p.M0), (M_HAT, ff / p.M0)],
                )
            } else {
                let n = law::normalized(s.eps, s.phi, vi.nu);
                (
                    M_HAT,
                    s.gate * vi.gamma,
                    n,
                    [(FF, k / p.M0), (KF_HAT, ff / p.M0)],
                )
            };
        for (j, d) in d_eps {
            jac[(row, j)] += c * n.d_eps * d;
        }
        for (j, d) in d_reg {
            jac[(row, j)] += c * n.d_reg * d;
        }
        if !self.calibrating {
            // phi also depends on af directly.
            jac[(row, AF)] += c * n.d_reg;
        }
    }
}

impl ode::OdeSystem<NV> for ViOde<'_> {
    fn rhs(&self, t: f64, y: &SVector<f64, NV>) -> SVector<f64, NV> {
        let (p, vi, f) = (self.p, self.vi, &self.f);
        let s = self.signals(t, y);
        let mut dy = SVector::<f64, NV>::zeros();
        dy[W] = control::w_dot(p.tau, y[W], s.e);
        dy[Z_HAT] = s.z_hat_dot;
        dy[YF] = (self.held.u - f.sigma2 * s.v - y[YF]) / vi.Tf;
        dy[AF] = (self.held.measured.a - y[AF]) / vi.Tf;
        dy[FF] = (law::sliding_shape_given_g(s.g, s.v, vi.v_eps) - y[FF]) / vi.Tf;
        let (i, rate, _) = self.adaptation(y, &s);
        dy[i] = rate;
        dy
    }

    fn jacobian(&self, t: f64, y: &SVector<f64, NV>) -> SMatrix<f64, NV, NV> {
        let s = self.signals(t, y);
        let mut jac = SMatrix::<f64, NV, NV>::zeros();
        jac[(W, W)] = -1.0 / self.p.tau;
        // z_hat' = v - theta1 r z_hat - k e, theta1 = M0 / (kF_hat M_hat); 0 where projected.
        // The row must be zero there as the rate is: a row of the free law lets the stages of a
        // step leave the bound, where the free rate (k e) is large, and the error estimate of
        // the step is then that rate (the steps collapsed to 1e-10 s under zero inputs).
        if !s.z_projected {
            let c = s.theta1 * s.r * y[Z_HAT];
            jac[(Z_HAT, Z_HAT)] = -s.theta1 * s.r;
            jac[(Z_HAT, M_HAT)] = c / y[M_HAT];
            jac[(Z_HAT, KF_HAT)] = c / y[KF_HAT];
        }
        for i in [YF, AF, FF] {
            jac[(i, i)] = -1.0 / self.vi.Tf;
        }
        if !self.adaptation(y, &s).2 {
            self.adaptation_row(y, &s, &mut jac);
        }
        jac
    }

    /// df/dt through the reference and the extension of x and v; the adaptation laws depend on
    /// t only through the gate, which is piecewise constant.
    fn time_derivative(&self, t: f64, y: &SVector<f64, NV>) -> SVector<f64, NV> {
        let (p, vi, f) = (self.p, self.vi, &self.f);
        let s = self.signals(t, y);
        let dv = self.held.measured.v_rate();
        let dg = f.g_slope_given_exp(s.v, s.stribeck_exp);
        let dr = if p.measurement_hold == MeasurementHold::Held {
            0.0
        } else {
            f.rate_slope_given(s.v, s.g, dg) * dv
        };
        let mut dt = SVector::<f64, NV>::zeros();
        dt[W] = s.e_rate / p.tau;
        // d/dt of z_hat' = v - theta1 r z_hat - k e, and 0 where projected (see `jacobian`).
        dt[Z_HAT] = (dv - s.theta1 * y[Z_HAT] * dr - p.k * s.e_rate) * f64::from(!s.z_projected);
        dt[YF] = -f.sigma2 * dv / vi.Tf;
        dt[FF] = law::sliding_shape_slope_given(s.g, dg, s.v, vi.v_eps) * dv / vi.Tf;
        dt
    }
}

/// Absolute tolerances: `rtol` times each state's nominal scale.
pub fn tolerance(p: &ControllerParams) -> ode::Tolerance<NV> {
    let mut scale = [0.0; NV];
    scale[W] = 1e-4;
    scale[Z_HAT] = p.Fc / p.sigma0;
    scale[YF] = p.Fc;
    scale[AF] = p.Fc / p.M0;
    scale[FF] = p.Fc;
    scale[M_HAT] = p.M0;
    scale[KF_HAT] = 1.0;
    ode::Tolerance {
        rtol: p.rtol,
        atol: scale.map(|s| p.rtol * s),
    }
}

#[cfg(test)]
#[path = "dynamics_tests.rs"]
mod tests;
