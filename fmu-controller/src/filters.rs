//! State-space realisations of the filtered model of z (eq 18-19), z_m = u_f - a_f.
//!
//! u_f = u_in / (sigma1 s + sigma0), with u_in = u (as printed) or u - sigma2 v (option):
//!     sigma1 u_f' = -sigma0 u_f + u_in,                 (A = -sigma0/sigma1, B = 1/sigma1, C = 1)
//! a_f = m s / (sigma1 s + sigma0) v is a filtered derivative, proper (relative degree 0).
//! Writing it as (m/sigma1) (1 - alpha/(s + alpha)) v with alpha = sigma0/sigma1 gives
//!     sigma1 q' = sigma0 (v - q),   a_f = (m/sigma1) (v - q)    (= m q' / sigma0)
//! i.e. A = -alpha, B = alpha, C = -m/sigma1, D = m/sigma1, and D + C B/(s - A) = m s/(sigma1 s + sigma0).
//! q is a low-passed copy of v, so a_f needs no differentiation of the measured v; when v jumps
//! at a communication point a_f jumps by (m/sigma1) dv, the exact response of the filter.
//! With a time-varying m (case V: m = 1/theta2_hat) m multiplies the filtered derivative.

use crate::observer::NominalFriction;

/// du_f/dt for the filter input `u_in`.
pub fn u_f_dot(f: &NominalFriction, u_f: f64, u_in: f64) -> f64 {
    (u_in - f.sigma0 * u_f) / f.sigma1
}

/// dq/dt of the a_f filter state.
pub fn q_dot(f: &NominalFriction, q: f64, v: f64) -> f64 {
    f.sigma0 * (v - q) / f.sigma1
}

/// a_f = (m / sigma1) (v - q).
pub fn a_f(f: &NominalFriction, m: f64, v: f64, q: f64) -> f64 {
    m * (v - q) / f.sigma1
}

/// The input of the u_f filter: u, or u - sigma2 v when the viscous term is included.
pub fn u_f_input(f: &NominalFriction, u: f64, v: f64, include_sigma2: bool) -> f64 {
    if include_sigma2 { u - f.sigma2 * v } else { u }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ControllerParams;
    use nalgebra::Complex;

    fn table1() -> NominalFriction {
        NominalFriction::from_params(&ControllerParams::default())
    }

    #[test]
    fn realisations_equal_the_transfer_functions() {
        let f = table1();
        let m = 1.7;
        let alpha = f.sigma0 / f.sigma1;
        for &(re, im) in &[(0.0, 0.3), (0.0, 316.0), (-5.0, 1e4), (2.0, -40.0)] {
            let s = Complex::new(re, im);
            // u_f: C (sI - A)^-1 B with A = -alpha, B = 1/sigma1.
            let uf_ss = (1.0 / f.sigma1) / (s + alpha);
            let uf_tf = 1.0 / (s * f.sigma1 + f.sigma0);
            assert!((uf_ss - uf_tf).norm() <= 1e-12 * uf_tf.norm());
            // a_f: D + C (sI - A)^-1 B with A = -alpha, B = alpha, C = -m/sigma1, D = m/sigma1.
            let af_ss = m / f.sigma1 - (m / f.sigma1) * alpha / (s + alpha);
            let af_tf = s * m / (s * f.sigma1 + f.sigma0);
            assert!((af_ss - af_tf).norm() <= 1e-12 * af_tf.norm());
        }
    }

    #[test]
    fn rates_are_the_realisations() {
        let f = table1();
        assert_eq!(u_f_dot(&f, 1e-5, 2.0), (2.0 - 1e5 * 1e-5) / f.sigma1);
        assert_eq!(q_dot(&f, 0.1, 0.3), 1e5 * 0.2 / f.sigma1);
        // a_f = m q' / sigma0.
        let (m, v, q) = (2.0, 0.3, 0.1);
        assert!((a_f(&f, m, v, q) - m * q_dot(&f, q, v) / f.sigma0).abs() < 1e-15);
        assert_eq!(u_f_input(&f, 2.0, 0.5, true), 2.0 - 0.4 * 0.5);
        assert_eq!(u_f_input(&f, 2.0, 0.5, false), 2.0);
    }
}
