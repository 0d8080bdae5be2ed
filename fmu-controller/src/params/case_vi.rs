//! Case VI's parameters: the regression filters, the adaptation gains and normalisations, the
//! presliding gate, the bounds of both estimates and the calibration window.

/// The parameters of case VI's mass and friction-level estimator.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViParams {
    /// End of the calibration window (s from the start): while t < cal_T the mass is taken as
    /// known (M_hat = M0) and the friction level kF_hat adapts. The input `mass_known` also
    /// opens the window: calibration runs when either says so.
    pub cal_T: f64,
    /// Time constant of the low-pass filter 1/(Tf s + 1) on every regression signal (s).
    pub Tf: f64,
    /// Gain of the mass law (s3/m2 with the regressor in m/s2 and the error in N).
    pub gamma: f64,
    /// Gain of the friction-level law (1/(N2 s)).
    pub gammaF: f64,
    /// Normalisation of the mass law, m2 = 1 + nu phi^2 (s4/m2).
    pub nu: f64,
    /// Normalisation of the friction-level law, 1 + nuF psi^2 (1/N2).
    pub nuF: f64,
    /// Neither estimate adapts while |v| <= v_dz: presliding, where the friction is the
    /// bristles' spring and not the sliding level the regression assumes (m/s).
    pub v_dz: f64,
    /// Width of the smooth sign tanh(v/v_eps) in the friction regressor (m/s).
    pub v_eps: f64,
    /// Initial mass estimate (kg).
    pub M_hat0: f64,
    /// Initial friction level (ratio of true to nominal friction, 1 when Table 1 is right).
    pub kF_hat0: f64,
    /// Projection bounds of M_hat (kg).
    pub M_min: f64,
    pub M_max: f64,
    /// Projection bounds of kF_hat.
    pub kF_min: f64,
    pub kF_max: f64,
}

impl ViParams {
    pub const DEFAULT: ViParams = ViParams {
        cal_T: 5.0,
        Tf: 0.02,
        gamma: 20.0,
        gammaF: 20.0,
        nu: 1.0,
        nuF: 1.0,
        v_dz: 5e-3,
        v_eps: 1e-4,
        M_hat0: 1.0,
        kF_hat0: 1.0,
        M_min: 0.5,
        M_max: 10.0,
        kF_min: 0.2,
        kF_max: 5.0,
    };

    /// Rejects values the estimator cannot run with; the message names the parameter and value.
    pub fn validate(&self) -> Result<(), String> {
        let checks = [
            ("cal_T", self.cal_T, self.cal_T >= 0.0, ">= 0"),
            ("vi_Tf", self.Tf, self.Tf > 0.0, "> 0"),
            ("vi_gamma", self.gamma, self.gamma >= 0.0, ">= 0"),
            ("vi_gammaF", self.gammaF, self.gammaF >= 0.0, ">= 0"),
            ("vi_nu", self.nu, self.nu >= 0.0, ">= 0"),
            ("vi_nuF", self.nuF, self.nuF >= 0.0, ">= 0"),
            ("vi_v_dz", self.v_dz, self.v_dz >= 0.0, ">= 0"),
            ("vi_v_eps", self.v_eps, self.v_eps > 0.0, "> 0"),
            ("M_min", self.M_min, self.M_min > 0.0, "> 0"),
            ("M_max", self.M_max, self.M_max >= self.M_min, ">= M_min"),
            ("kF_min", self.kF_min, self.kF_min > 0.0, "> 0"),
            (
                "kF_max",
                self.kF_max,
                self.kF_max >= self.kF_min,
                ">= kF_min",
            ),
            (
                "M_hat0",
                self.M_hat0,
                (self.M_min..=self.M_max).contains(&self.M_hat0),
                "in [M_min, M_max]",
            ),
            (
                "kF_hat0",
                self.kF_hat0,
                (self.kF_min..=self.kF_max).contains(&self.kF_hat0),
                "in [kF_min, kF_max]",
            ),
        ];
        for (name, value, ok, expected) in checks {
            if !(value.is_finite() && ok) {
                return Err(format!("{name} = {value}: expected {expected}"));
            }
        }
        Ok(())
    }
}

impl Default for ViParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        ViParams::DEFAULT.validate().unwrap();
        let bad = ViParams {
            Tf: 0.0,
            ..ViParams::DEFAULT
        };
        assert_eq!(bad.validate().unwrap_err(), "vi_Tf = 0: expected > 0");
        let outside = ViParams {
            M_hat0: 20.0,
            ..ViParams::DEFAULT
        };
        assert!(outside.validate().unwrap_err().starts_with("M_hat0 = 20"));
        let nan = ViParams {
            cal_T: f64::NAN,
            ..ViParams::DEFAULT
        };
        assert!(nan.validate().is_err());
    }
}
