//! LuGre friction with the paper's normal-force scale theta (eq 2-7).
//!
//! ```text
//! F     = sigma0 z + sigma1 dz/dt + sigma2 v                  (2)
//! dz/dt = v - theta sigma0 |v| / g(v) z                       (5)
//! g(v)  = Fc + (Fs - Fc) exp(-(v/vs)^2)                       (4)
//! ```

use ode::math::exp_neg;

/// LuGre parameters; `Default` is the paper's Table 1 (sigma1 = sqrt(1e5), see README, "Readings of the paper").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LugreParams {
    /// Bristle stiffness sigma0 [N/m].
    pub sigma0: f64,
    /// Bristle damping sigma1 [N s/m].
    pub sigma1: f64,
    /// Viscous coefficient sigma2 [N s/m].
    pub sigma2: f64,
    /// Coulomb friction level Fc [N].
    pub fc: f64,
    /// Stiction level Fs [N].
    pub fs: f64,
    /// Stribeck velocity vs [m/s].
    pub vs: f64,
}

impl LugreParams {
    /// The paper's Table 1. sigma1 is sqrt(1e5) written out (`f64::sqrt` is not a const fn): Table 1
    /// prints sqrt(1000,000), the source it cites (Canudas de Wit et al. 1995) uses sqrt(1e5).
    pub const TABLE1: LugreParams = LugreParams {
        sigma0: 1e5,
        sigma1: 316.22776601683796,
        sigma2: 0.4,
        fc: 1.0,
        fs: 1.5,
        vs: 0.001,
    };
}

impl Default for LugreParams {
    fn default() -> Self {
        Self::TABLE1
    }
}

/// sgn with sgn(0) = 0 (`f64::signum` gives 1 for +0, which would put a Coulomb force at rest).
pub fn sgn(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl LugreParams {
    /// Checks the ranges the model needs (g > 0 everywhere, a dissipative bristle).
    pub fn validate(&self) -> Result<(), String> {
        let checks: [(&str, f64, bool, &str); 6] = [
            ("sigma0", self.sigma0, self.sigma0 > 0.0, "> 0"),
            ("sigma1", self.sigma1, self.sigma1 >= 0.0, ">= 0"),
            ("sigma2", self.sigma2, self.sigma2 >= 0.0, ">= 0"),
            ("Fc", self.fc, self.fc > 0.0, "> 0"),
            ("Fs", self.fs, self.fs >= self.fc, ">= Fc"),
            ("vs", self.vs, self.vs > 0.0, "> 0"),
        ];
        for (name, value, ok, rule) in checks {
            if !value.is_finite() {
                return Err(format!("{name} = {value}: must be finite"));
            }
            if !ok {
                return Err(format!("{name} = {value}: must be {rule}"));
            }
        }
        Ok(())
    }

    /// Stribeck curve g(v) (eq 4), between Fc and Fs.
    pub fn g(&self, v: f64) -> f64 {
        self.g_given_exp(self.stribeck_exp(v).1)
    }

    /// (g(v), dg/dv), dg/dv = -2 v / vs^2 (Fs - Fc) exp(-(v/vs)^2), from one exponential; g
    /// is the same bits as [`Self::g`]. Near a velocity reversal, where the exp is evaluated at
    /// all, it is the costliest operation of either.
    pub fn g_and_slope(&self, v: f64) -> (f64, f64) {
        let (r, e) = self.stribeck_exp(v);
        (
            self.g_given_exp(e),
            -2.0 * r / self.vs * (self.fs - self.fc) * e,
        )
    }

    /// (v/vs, exp(-(v/vs)^2)), what g and dg/dv share. v times 1/vs, not v / vs: the
    /// reciprocal does not wait for v, which each RODAS4 stage computes just before, and near a
    /// velocity reversal this is on the chain to the next.
    fn stribeck_exp(&self, v: f64) -> (f64, f64) {
        let r = v * (1.0 / self.vs);
        (r, exp_neg(r * r))
    }

    /// g(v) from [`Self::stribeck_exp`]'s exponential at this v.
    fn g_given_exp(&self, e: f64) -> f64 {
        self.fc + (self.fs - self.fc) * e
    }

    /// Bristle relaxation rate r = theta sigma0 |v| / g(v) [1/s]: dz/dt = v - r z.
    /// This is the stiff eigenvalue of the plant (about 1e5 |v| 1/s with Table 1).
    pub fn bristle_rate(&self, theta: f64, v: f64) -> f64 {
        self.bristle_rate_given_g(theta, v, self.g(v))
    }

    /// [`Self::bristle_rate`] from g(v) already evaluated at this v. Divided before |v| is
    /// multiplied in: away from a reversal g is Fc whatever v is, so the division does not wait
    /// for v, which each RODAS4 stage computes just before.
    fn bristle_rate_given_g(&self, theta: f64, v: f64, g: f64) -> f64 {
        theta * self.sigma0 / g * v.abs()
    }

    /// dr/dv = theta sigma0 (sgn(v) g - |v| g') / g^2 (d|v|/dv = sgn v, 0 at v = 0), from
    /// (g, g') already evaluated at this v.
    fn dbristle_rate_dv_given(&self, theta: f64, v: f64, g: f64, dg: f64) -> f64 {
        theta * self.sigma0 * (sgn(v) * g - v.abs() * dg) / (g * g)
    }

    /// dz/dt (eq 5).
    pub fn z_dot(&self, theta: f64, v: f64, z: f64) -> f64 {
        v - self.bristle_rate(theta, v) * z
    }

    /// (d z_dot / dv, d z_dot / dz), from one exponential (three before, the same bits).
    pub fn z_dot_partials(&self, theta: f64, v: f64, z: f64) -> (f64, f64) {
        let (g, dg) = self.g_and_slope(v);
        (
            1.0 - self.dbristle_rate_dv_given(theta, v, g, dg) * z,
            -self.bristle_rate_given_g(theta, v, g),
        )
    }

    /// Friction force F (eq 2).
    pub fn friction(&self, theta: f64, v: f64, z: f64) -> f64 {
        self.sigma0 * z + self.sigma1 * self.z_dot(theta, v, z) + self.sigma2 * v
    }

    /// (dF/dv, dF/dz).
    pub fn friction_partials(&self, theta: f64, v: f64, z: f64) -> (f64, f64) {
        let (dzd_dv, dzd_dz) = self.z_dot_partials(theta, v, z);
        (
            self.sigma1 * dzd_dv + self.sigma2,
            self.sigma0 + self.sigma1 * dzd_dz,
        )
    }

    /// Bristle deflection at steady sliding (dz/dt = 0): z_ss = sgn(v) g(v) / (theta sigma0).
    pub fn steady_state_z(&self, theta: f64, v: f64) -> f64 {
        sgn(v) * self.g(v) / (theta * self.sigma0)
    }

    /// Steady-state friction as printed, eq 7: Fss(v) = g(v) sgn(v) + sigma2 v (theta = 1).
    pub fn steady_state_friction(&self, v: f64) -> f64 {
        self.steady_state_friction_scaled(1.0, v)
    }

    /// Steady state of eq 5 for any theta: Fss = g(v) sgn(v) / theta + sigma2 v.
    ///
    /// Eq 7 is the theta = 1 case. With theta = M0/M the Coulomb and Stribeck levels scale with
    /// the mass, i.e. with the normal force, which is the paper's point (its Fig. 2).
    pub fn steady_state_friction_scaled(&self, theta: f64, v: f64) -> f64 {
        self.sigma0 * self.steady_state_z(theta, v) + self.sigma2 * v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g_and_slope_are_g_and_its_derivative_from_one_exponential() {
        let p = LugreParams::TABLE1;
        for k in -2400..=2400 {
            // Through the Stribeck range, the cutoff at (v/vs)^2 = 100 and beyond.
            let v = f64::from(k) * 1e-5;
            let (g, dg) = p.g_and_slope(v);
            assert_eq!(g.to_bits(), p.g(v).to_bits(), "v = {v}");
            let d = 1e-9;
            let fd = (p.g(v + d) - p.g(v - d)) / (2.0 * d);
            assert!(
                (dg - fd).abs() <= 1e-5 * (1.0 + fd.abs()),
                "v = {v}: {dg} vs {fd}"
            );
        }
    }

    #[test]
    fn table1_sigma1_is_sqrt_1e5() {
        assert_eq!(LugreParams::TABLE1.sigma1, 1e5f64.sqrt());
    }

    #[test]
    fn defaults_are_table_1() {
        let p = LugreParams::default();
        assert_eq!(p.sigma0, 1e5);
        assert!((p.sigma1 - 316.227_766_016_837_9).abs() < 1e-12);
        assert_eq!((p.sigma2, p.fc, p.fs, p.vs), (0.4, 1.0, 1.5, 0.001));
        assert!(p.validate().is_ok());
    }

    #[test]
    fn validate_names_parameter_and_value() {
        let bad = [
            (
                LugreParams {
                    sigma0: 0.0,
                    ..Default::default()
                },
                "sigma0 = 0",
            ),
            (
                LugreParams {
                    sigma1: -1.0,
                    ..Default::default()
                },
                "sigma1 = -1",
            ),
            (
                LugreParams {
                    sigma2: -0.5,
                    ..Default::default()
                },
                "sigma2 = -0.5",
            ),
            (
                LugreParams {
                    fc: 0.0,
                    ..Default::default()
                },
                "Fc = 0",
            ),
            (
                LugreParams {
                    fs: 0.5,
                    ..Default::default()
                },
                "Fs = 0.5",
            ),
            (
                LugreParams {
                    vs: -1e-3,
                    ..Default::default()
                },
                "vs = -0.001",
            ),
            (
                LugreParams {
                    sigma0: f64::NAN,
                    ..Default::default()
                },
                "sigma0 = NaN",
            ),
            (
                LugreParams {
                    fs: f64::INFINITY,
                    ..Default::default()
                },
                "Fs = inf",
            ),
        ];
        for (p, expected) in bad {
            let msg = p.validate().unwrap_err();
            assert!(
                msg.starts_with(expected),
                "{msg:?} should start with {expected:?}"
            );
        }
    }

    #[test]
    fn stribeck_curve_limits() {
        let p = LugreParams::default();
        assert_eq!(p.g(0.0), p.fs);
        assert!((p.g(0.1) - p.fc).abs() < 1e-12);
        assert_eq!(p.g(-0.002), p.g(0.002));
    }

    #[test]
    fn partial_derivatives_match_finite_differences() {
        let p = LugreParams::default();
        for theta in [1.0, 0.5, 1.0 / 3.0] {
            for v in [-0.3f64, -2e-3, -5e-4, 1e-4, 8e-4, 1.5e-3, 0.05, 1.2] {
                for z in [-1.2e-5, 3e-6, 1.4e-5] {
                    let dv = 1e-7 * v.abs().max(1e-6);
                    let dz = 1e-13;
                    let fd = |f: &dyn Fn(f64, f64) -> f64| {
                        (
                            (f(v + dv, z) - f(v - dv, z)) / (2.0 * dv),
                            (f(v, z + dz) - f(v, z - dz)) / (2.0 * dz),
                        )
                    };
                    let (a_v, a_z) = p.z_dot_partials(theta, v, z);
                    let (n_v, n_z) = fd(&|v, z| p.z_dot(theta, v, z));
                    assert!(
                        (a_v - n_v).abs() <= 1e-5 * (1.0 + n_v.abs()),
                        "{v} {z}: {a_v} {n_v}"
                    );
                    assert!(
                        (a_z - n_z).abs() <= 1e-5 * (1.0 + n_z.abs()),
                        "{v} {z}: {a_z} {n_z}"
                    );
                    let (a_v, a_z) = p.friction_partials(theta, v, z);
                    let (n_v, n_z) = fd(&|v, z| p.friction(theta, v, z));
                    assert!(
                        (a_v - n_v).abs() <= 1e-5 * (1.0 + n_v.abs()),
                        "{v} {z}: {a_v} {n_v}"
                    );
                    assert!(
                        (a_z - n_z).abs() <= 1e-5 * (1.0 + n_z.abs()),
                        "{v} {z}: {a_z} {n_z}"
                    );
                }
            }
        }
    }

    #[test]
    fn steady_state_is_a_fixed_point_of_eq_5() {
        let p = LugreParams::default();
        for theta in [1.0, 0.5] {
            for v in [-0.2, -1e-3, 3e-4, 0.01, 1.0] {
                let z = p.steady_state_z(theta, v);
                assert!(p.z_dot(theta, v, z).abs() < 1e-15, "{theta} {v}");
                let f = p.friction(theta, v, z);
                assert!((f - p.steady_state_friction_scaled(theta, v)).abs() < 1e-12);
            }
        }
        // Eq 7 as printed: at high speed Fc + sigma2 v, at low speed towards Fs.
        assert!((p.steady_state_friction(1.0) - 1.4).abs() < 1e-12);
        assert!((p.steady_state_friction(-1e-6) + 1.5).abs() < 1e-5);
        assert_eq!(p.steady_state_friction(0.0), 0.0);
        assert_eq!(sgn(0.0), 0.0);
        assert_eq!(sgn(-0.0), 0.0);
    }
}
