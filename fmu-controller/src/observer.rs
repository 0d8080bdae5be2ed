//! The LuGre friction observer (eq 8, 16) and the normal-force adaptation of theta1_hat (eq 17),
//! built on the controller's nominal friction parameters (Table 1).

use crate::params::ControllerParams;
use ode::math::exp_neg;

/// Nominal LuGre parameters the observer assumes.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NominalFriction {
    pub sigma0: f64,
    pub sigma1: f64,
    pub sigma2: f64,
    pub Fc: f64,
    pub Fs: f64,
    pub vs: f64,
}

impl NominalFriction {
    pub fn from_params(p: &ControllerParams) -> Self {
        NominalFriction {
            sigma0: p.sigma0,
            sigma1: p.sigma1,
            sigma2: p.sigma2,
            Fc: p.Fc,
            Fs: p.Fs,
            vs: p.vs,
        }
    }

    /// Stribeck curve g(v) = Fc + (Fs - Fc) exp(-(v/vs)^2), eq 4.
    pub fn g(&self, v: f64) -> f64 {
        self.g_given_exp(self.stribeck_exp(v))
    }

    /// Bristle relaxation rate at theta = 1: r(v) = sigma0 |v| / g(v) (1/s).
    /// This is the observer's stiffness (up to ~3e4 1/s at the paper's peak speed).
    pub fn rate(&self, v: f64) -> f64 {
        self.rate_given_g(v, self.g(v))
    }

    /// (g(v), g'(v)), g'(v) = -2 (Fs - Fc) (v/vs^2) exp(-(v/vs)^2), from one exponential; g is
    /// the same bits as [`Self::g`]. Near a velocity reversal, where the exp is evaluated at
    /// all, it is most of the cost of either.
    pub fn g_and_slope(&self, v: f64) -> (f64, f64) {
        let e = self.stribeck_exp(v);
        (self.g_given_exp(e), self.g_slope_given_exp(v, e))
    }

    /// exp(-(v/vs)^2), the one exponential g(v) and g'(v) share: an evaluation that may need
    /// g' keeps it and derives g' only where it is used.
    pub fn stribeck_exp(&self, v: f64) -> f64 {
        let s = v / self.vs;
        exp_neg(s * s)
    }

    /// g(v) from [`Self::stribeck_exp`] at this v (the same bits as [`Self::g`]).
    pub fn g_given_exp(&self, e: f64) -> f64 {
        self.Fc + (self.Fs - self.Fc) * e
    }

    /// g'(v) from [`Self::stribeck_exp`] at this v (the same bits as [`Self::g_and_slope`]).
    pub fn g_slope_given_exp(&self, v: f64, e: f64) -> f64 {
        -2.0 * (self.Fs - self.Fc) * (v / self.vs) / self.vs * e
    }

    /// r(v) from g(v) already evaluated at this v (the same bits as [`Self::rate`]).
    pub fn rate_given_g(&self, v: f64, g: f64) -> f64 {
        self.sigma0 * v.abs() / g
    }

    /// dr/dv = sigma0 (sgn(v)/g - |v| g'(v)/g^2).
    /// r has a kink at v = 0; there the one-sided slopes are +-sigma0/Fs and 0 is returned.
    pub fn rate_slope(&self, v: f64) -> f64 {
        let (g, dg) = self.g_and_slope(v);
        self.rate_slope_given(v, g, dg)
    }

    /// [`Self::rate_slope`] from (g, g') already evaluated at this v.
    pub fn rate_slope_given(&self, v: f64, g: f64, dg: f64) -> f64 {
        self.sigma0 * (v.signum() / g - v.abs() * dg / (g * g)) * f64::from(v != 0.0)
    }

    /// dz_hat/dt = v - theta1_hat r(v) z_hat - k e (eq 16; eq 8 is theta1_hat = 1).
    pub fn z_hat_dot(&self, v: f64, r: f64, theta1_hat: f64, z_hat: f64, k: f64, e: f64) -> f64 {
        v - theta1_hat * r * z_hat - k * e
    }

    /// F_hat = sigma0 z_hat + sigma1 dz_hat/dt + sigma2 v (eq 8, 16).
    pub fn f_hat(&self, z_hat: f64, z_hat_dot: f64, v: f64) -> f64 {
        self.sigma0 * z_hat + self.sigma1 * z_hat_dot + self.sigma2 * v
    }
}

/// dtheta1_hat/dt = -gamma1 r(v) z_hat (z_m - z_hat), eq 17.
pub fn theta1_hat_dot(gamma1: f64, r: f64, z_hat: f64, z_m: f64) -> f64 {
    -gamma1 * r * z_hat * (z_m - z_hat)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table1() -> NominalFriction {
        NominalFriction::from_params(&ControllerParams::default())
    }

    #[test]
    fn stribeck_curve_limits() {
        let f = table1();
        assert_eq!(f.g(0.0), 1.5);
        assert!((f.g(0.001) - (1.0 + 0.5 * (-1.0_f64).exp())).abs() < 1e-15);
        assert_eq!(f.g(1.0), 1.0);
        assert_eq!(f.g(-1.0), 1.0);
        // At the paper's peak speed amplitude * omega = 0.314 m/s the rate is ~3.1e4 1/s.
        assert!((f.rate(0.1 * std::f64::consts::PI) - 1e5 * 0.314_159_265).abs() < 10.0);
    }

    #[test]
    fn rate_slope_matches_central_differences() {
        let f = table1();
        for v in [-0.3_f64, -1.3e-3, 4e-4, 2e-3, 0.05] {
            let d = 1e-9 * v.abs();
            let fd = (f.rate(v + d) - f.rate(v - d)) / (2.0 * d);
            assert!((f.rate_slope(v) - fd).abs() <= 1e-6 * fd.abs(), "v = {v}");
        }
        assert_eq!(f.rate_slope(0.0), 0.0);
    }

    #[test]
    fn steady_state_friction_is_eq_7() {
        // With e = 0 and theta1_hat = 1 the observer's fixed point is z = v / r = g(v) sgn(v) / sigma0,
        // which gives F_hat = g(v) sgn(v) + sigma2 v (eq 7).
        let f = table1();
        for &v in &[-0.2, -0.0005, 0.002, 0.3] {
            let r = f.rate(v);
            let z_ss = v / r;
            assert!(f.z_hat_dot(v, r, 1.0, z_ss, 1.0, 0.0).abs() < 1e-12);
            let f_ss = f.f_hat(z_ss, 0.0, v);
            assert!((f_ss - (f.g(v) * v.signum() + 0.4 * v)).abs() < 1e-12);
        }
    }

    #[test]
    fn adaptation_pushes_theta1_hat_toward_consistency() {
        // If the filtered model says the bristles are deflected less than z_hat (z_m < z_hat, z_hat > 0),
        // the relaxation must be faster: theta1_hat increases.
        assert!(theta1_hat_dot(5e5, 3e4, 1e-5, 0.8e-5) > 0.0);
        assert_eq!(theta1_hat_dot(5e5, 3e4, 1e-5, 1e-5), 0.0);
        // 5e5 * 3e4 * 1e-5 * 0.2e-5 = 0.3
        assert!((theta1_hat_dot(5e5, 3e4, 1e-5, 0.8e-5) - 0.3).abs() < 1e-14);
    }
}
