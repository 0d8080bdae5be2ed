//! The gradient mass estimator of eq 28: dtheta2_hat/dt = gamma2 (a - theta2_hat phi) phi,
//! M_hat = 1/theta2_hat.
//!
//! Eq 24 assumes an ideal compensator, M a = u - F; the regressor consistent with it is the net
//! force phi = u - F_hat (default); phi = u is the printed form (README, "Readings of the paper").

use crate::params::MassRegressor;

/// The regressor phi for the held control u and the current friction estimate.
#[allow(non_snake_case)]
pub fn regressor(kind: MassRegressor, u: f64, F_hat: f64) -> f64 {
    match kind {
        MassRegressor::NetForce => u - F_hat,
        MassRegressor::ControlInput => u,
    }
}

/// dtheta2_hat/dt = gamma2 (a - theta2_hat phi) phi.
pub fn theta2_hat_dot(gamma2: f64, a: f64, theta2_hat: f64, phi: f64) -> f64 {
    gamma2 * (a - theta2_hat * phi) * phi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_of_the_squared_prediction_error() {
        // J = (a - theta2_hat phi)^2 / 2, dJ/dtheta2_hat = -(a - theta2_hat phi) phi.
        let (g2, a, th, phi) = (1.038, 0.7, 0.9, 1.3);
        let j = |th: f64| (a - th * phi).powi(2) / 2.0;
        let d = 1e-6;
        let grad = (j(th + d) - j(th - d)) / (2.0 * d);
        assert!((theta2_hat_dot(g2, a, th, phi) + g2 * grad).abs() < 1e-9);
        assert_eq!(regressor(MassRegressor::NetForce, 2.0, 0.5), 1.5);
        assert_eq!(regressor(MassRegressor::ControlInput, 2.0, 0.5), 2.0);
    }
}
