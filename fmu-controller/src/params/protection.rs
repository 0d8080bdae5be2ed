//! The parameters of protected adaptation (what they do: `crate::protection`).

/// The protection parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Protection {
    /// Project z_hat onto [-z_hat_max, z_hat_max].
    pub z_hat_projection: bool,
    /// phi_n of eq 17's regressor r(v) z_hat (m/s).
    pub theta1_regressor_scale: f64,
    /// eps_n of eq 17's error z_m - z_hat (m).
    pub theta1_error_scale: f64,
    /// phi_n of eq 28's regressor (N).
    pub theta2_regressor_scale: f64,
    /// eps_n of eq 28's measured acceleration (m/s^2): a enters the error a - theta2_hat phi.
    pub theta2_acceleration_scale: f64,
    /// Validity range of the measurements and of the external reference.
    pub x_max: f64,
    pub v_max: f64,
    pub a_max: f64,
    /// Thrust limit (N).
    pub u_max: f64,
}

impl Protection {
    /// On, with scales 10x and limits > 100x the paper's scenario (|phi1| <= 1 m/s,
    /// |z_m - z_hat| <= 2e-5 m, |u - F_hat| <= 0.6 N, |a| <= 2.5 m/s^2, |u| <= 4.4 N, x in
    /// [0, 2] m, |v| <= 0.35 m/s).
    pub const DEFAULT: Protection = Protection {
        z_hat_projection: true,
        theta1_regressor_scale: 10.0,
        theta1_error_scale: 1e-3,
        theta2_regressor_scale: 100.0,
        theta2_acceleration_scale: 100.0,
        x_max: 1e3,
        v_max: 1e2,
        a_max: 1e4,
        u_max: 1e4,
    };

    /// Rejects scales and limits that are not finite and positive, naming the parameter.
    pub fn validate(&self) -> Result<(), String> {
        let named = [
            ("theta1_regressor_scale", self.theta1_regressor_scale),
            ("theta1_error_scale", self.theta1_error_scale),
            ("theta2_regressor_scale", self.theta2_regressor_scale),
            ("theta2_acceleration_scale", self.theta2_acceleration_scale),
            ("x_max", self.x_max),
            ("v_max", self.v_max),
            ("a_max", self.a_max),
            ("u_max", self.u_max),
        ];
        for (name, value) in named {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!("{name} = {value}: expected a finite number > 0"));
            }
        }
        Ok(())
    }
}
