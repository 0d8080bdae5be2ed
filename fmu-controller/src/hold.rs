//! The measured position and velocity as the controller sees them inside a communication step.

use crate::params::MeasurementHold;

/// x and v at one instant of the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredSample {
    pub x: f64,
    pub v: f64,
}

/// The measurements sampled at `t_k` and how they are extended over the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    pub t_k: f64,
    pub x: f64,
    pub v: f64,
    pub a: f64,
    pub mode: MeasurementHold,
}

impl Measured {
    pub fn at(&self, t: f64) -> MeasuredSample {
        match self.mode {
            MeasurementHold::Held => MeasuredSample {
                x: self.x,
                v: self.v,
            },
            MeasurementHold::Extrapolated => {
                let dt = t - self.t_k;
                MeasuredSample {
                    x: self.x + dt * (self.v + 0.5 * self.a * dt),
                    v: self.v + self.a * dt,
                }
            }
        }
    }

    /// dv/dt of the extension (a, or 0 when held); dx/dt is `at(t).v` or 0.
    pub fn v_rate(&self) -> f64 {
        match self.mode {
            MeasurementHold::Held => 0.0,
            MeasurementHold::Extrapolated => self.a,
        }
    }

    pub fn x_rate(&self, t: f64) -> f64 {
        match self.mode {
            MeasurementHold::Held => 0.0,
            MeasurementHold::Extrapolated => self.at(t).v,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extension_is_exact_for_constant_acceleration_and_rates_match() {
        let m = Measured {
            t_k: 2.0,
            x: 0.5,
            v: 0.1,
            a: -0.4,
            mode: MeasurementHold::Extrapolated,
        };
        // x(t) = 0.5 + 0.1 dt - 0.2 dt^2 at dt = 0.01.
        let s = m.at(2.01);
        assert!((s.x - (0.5 + 0.001 - 0.2 * 1e-4)).abs() < 1e-15);
        assert!((s.v - (0.1 - 0.004)).abs() < 1e-15);
        assert_eq!(m.at(2.0), MeasuredSample { x: 0.5, v: 0.1 });
        let d = 1e-6;
        let (p, q) = (m.at(2.01 + d), m.at(2.01 - d));
        assert!(((p.x - q.x) / (2.0 * d) - m.x_rate(2.01)).abs() < 1e-9);
        assert!(((p.v - q.v) / (2.0 * d) - m.v_rate()).abs() < 1e-9);
        let held = Measured {
            mode: MeasurementHold::Held,
            ..m
        };
        assert_eq!(held.at(2.5), MeasuredSample { x: 0.5, v: 0.1 });
        assert_eq!((held.x_rate(2.5), held.v_rate()), (0.0, 0.0));
    }
}
