//! Case VI's estimator, the pieces that do not depend on how the states are integrated.
//!
//! While the mover slides, the bristles sit at their steady state z = g(v) sgn(v) / (theta
//! sigma0) with theta = M0/M (eq 5-6), so the friction is F = (M/M0) kF g(v) sgn(v) + sigma2 v:
//! it grows with the mass. Then u - sigma2 v = M a + F - sigma2 v = M (a + kF g(v) sgn(v) / M0)
//! is a regression for M whose regressor phi = a + kF g(v) sgn(v)/M0 is about +-kF Fc/M0
//! whenever the mover slides: excitation that does not die out, unlike the inertial part M a
//! alone. kF is the ratio of the true to the nominal friction level; it is learnt while the
//! mass is known (M = M0), and the mass is learnt afterwards. All three signals go through the
//! same low-pass filter 1/(Tf s + 1), so the regression holds between filtered signals.

use crate::observer::NominalFriction;
use ode::math;

/// The smooth sliding shape g(v) tanh(v/v_eps), the friction regressor before filtering (N).
pub fn sliding_shape(f: &NominalFriction, v: f64, v_eps: f64) -> f64 {
    sliding_shape_given_g(f.g(v), v, v_eps)
}

/// [`sliding_shape`] from g(v) already evaluated at this v (the same bits).
pub fn sliding_shape_given_g(g: f64, v: f64, v_eps: f64) -> f64 {
    g * math::tanh(v / v_eps)
}

/// d/dv of [`sliding_shape`].
pub fn sliding_shape_slope(f: &NominalFriction, v: f64, v_eps: f64) -> f64 {
    let (g, dg) = f.g_and_slope(v);
    sliding_shape_slope_given(g, dg, v, v_eps)
}

/// [`sliding_shape_slope`] from (g, g') already evaluated at this v (the same bits).
pub fn sliding_shape_slope_given(g: f64, dg: f64, v: f64, v_eps: f64) -> f64 {
    let th = math::tanh(v / v_eps);
    dg * th + g * (1.0 - th * th) / v_eps
}

/// The presliding gate: 1 when |v| > v_dz, else 0 (no adaptation while the bristles stick).
pub fn gate(v: f64, v_dz: f64) -> f64 {
    f64::from(v.abs() > v_dz)
}

/// The normalised gradient step eps reg / (1 + nu reg^2), and its partial derivatives with
/// respect to eps and reg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normalized {
    pub value: f64,
    pub d_eps: f64,
    pub d_reg: f64,
}

pub fn normalized(eps: f64, reg: f64, nu: f64) -> Normalized {
    let m2 = 1.0 + nu * reg * reg;
    let value = eps * reg / m2;
    Normalized {
        // inf/inf for a regressor of 1e200 (a model-exchange state): the same value, eps/(1/reg
        // + nu reg), which does not overflow.
        value: if value.is_finite() {
            value
        } else {
            eps / (1.0 / reg + nu * reg)
        },
        d_eps: reg / m2,
        d_reg: eps * (1.0 - nu * reg * reg) / (m2 * m2),
    }
}

/// Projection onto [min, max]: the rate is zeroed at a bound when it points outward.
pub fn project(value: f64, rate: f64, min: f64, max: f64) -> (f64, bool) {
    if (value >= max && rate > 0.0) || (value <= min && rate < 0.0) {
        (0.0, true)
    } else {
        (rate, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ControllerParams;

    fn table1() -> NominalFriction {
        NominalFriction::from_params(&ControllerParams::default())
    }

    #[test]
    fn shape_is_the_sliding_friction_and_its_slope_matches_differences() {
        let f = table1();
        // Well past v_eps and vs: the Coulomb level with the sign of v.
        assert!((sliding_shape(&f, 0.05, 1e-4) - 1.0).abs() < 1e-12);
        assert!((sliding_shape(&f, -0.05, 1e-4) + 1.0).abs() < 1e-12);
        assert_eq!(sliding_shape(&f, 0.0, 1e-4), 0.0);
        for v in [-2e-3, -1e-4, 3e-5, 8e-4, 0.02] {
            let d = 1e-9;
            let fd = (sliding_shape(&f, v + d, 1e-4) - sliding_shape(&f, v - d, 1e-4)) / (2.0 * d);
            let an = sliding_shape_slope(&f, v, 1e-4);
            assert!(
                (an - fd).abs() <= 1e-5 * (1.0 + fd.abs()),
                "v = {v}: {an} vs {fd}"
            );
        }
    }

    #[test]
    fn normalized_gradient_descends_the_squared_error_and_partials_match() {
        // eps = y - M reg: the step eps reg / m2 has the sign of -dJ/dM for J = eps^2/2.
        let n = normalized(0.3, -1.2, 1.0);
        assert!((n.value - 0.3 * -1.2 / (1.0 + 1.44)).abs() < 1e-15);
        let d = 1e-7;
        let fd_e = (normalized(0.3 + d, -1.2, 1.0).value - normalized(0.3 - d, -1.2, 1.0).value)
            / (2.0 * d);
        let fd_r = (normalized(0.3, -1.2 + d, 1.0).value - normalized(0.3, -1.2 - d, 1.0).value)
            / (2.0 * d);
        assert!((n.d_eps - fd_e).abs() < 1e-8 && (n.d_reg - fd_r).abs() < 1e-8);
        assert_eq!(gate(4e-3, 5e-3), 0.0);
        assert_eq!(gate(-6e-3, 5e-3), 1.0);
        assert_eq!(project(10.0, 1.0, 0.5, 10.0), (0.0, true));
        assert_eq!(project(10.0, -1.0, 0.5, 10.0), (-1.0, false));
        assert_eq!(project(0.5, -1.0, 0.5, 10.0), (0.0, true));
    }
}
