//! Measurement noise between the plant and the controller: seeded white Gaussian noise added
//! to the x, v and a the controller is given, one sample per communication point (so its
//! sampling period is the communication step). The plant's own outputs, and so the trace's x,
//! v and a, stay the true values.

/// Standard deviations of the noise on each measured signal, and the seed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasurementNoise {
    pub seed: u64,
    /// On x (m).
    pub sigma_x: f64,
    /// On v (m/s).
    pub sigma_v: f64,
    /// On a (m/s^2).
    pub sigma_a: f64,
}

impl MeasurementNoise {
    /// What a sensor of the paper's servo would give: 1 um on x, 1 mm/s on v, and 1 % of the
    /// range of a (about +-2.5 m/s^2 in the scenario, so 0.05 m/s^2).
    pub const fn sensor(seed: u64) -> Self {
        MeasurementNoise {
            seed,
            sigma_x: 1e-6,
            sigma_v: 1e-3,
            sigma_a: 0.05,
        }
    }
}

/// The noise of one run: a splitmix64 stream turned Gaussian by Box-Muller.
#[derive(Clone, Debug)]
pub struct NoiseSource {
    spec: MeasurementNoise,
    state: u64,
    spare: Option<f64>,
}

impl NoiseSource {
    pub fn new(spec: MeasurementNoise) -> Self {
        NoiseSource {
            spec,
            state: spec.seed,
            spare: None,
        }
    }

    /// Uniform in (0, 1].
    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A standard normal sample.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let phi = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * phi.sin());
        r * phi.cos()
    }

    /// Adds the noise to the measured x and v.
    pub fn perturb_xv(&mut self, xv: &mut [f64; 2]) {
        xv[0] += self.spec.sigma_x * self.gaussian();
        xv[1] += self.spec.sigma_v * self.gaussian();
    }

    /// Adds the noise to the measured a.
    pub fn perturb_a(&mut self, a: &mut [f64; 1]) {
        a[0] += self.spec.sigma_a * self.gaussian();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_is_seeded_white_and_of_the_asked_size() {
        let spec = MeasurementNoise::sensor(7);
        let (mut a, mut b) = (NoiseSource::new(spec), NoiseSource::new(spec));
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| a.gaussian()).collect();
        assert!(
            xs.iter()
                .zip((0..n).map(|_| b.gaussian()))
                .all(|(x, y)| *x == y)
        );
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let lag1 = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.01 && lag1.abs() < 0.01);
        let mut xv = [1.0, 0.0];
        NoiseSource::new(spec).perturb_xv(&mut xv);
        assert!((xv[0] - 1.0).abs() < 1e-5 && xv[1].abs() < 1e-2 && xv[1] != 0.0);
    }
}
