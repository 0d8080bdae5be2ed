//! The reference trajectory xd(t) and its first two derivatives.

use ode::math;

/// xd, xd' and xd'' at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefSample {
    pub xd: f64,
    pub xd_dot: f64,
    pub xd_ddot: f64,
}

/// Where the reference comes from over one communication step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reference {
    /// xd(t) = offset + amplitude sin(omega t + phase) (sec. 4 (ii)), with analytic derivatives.
    Sinusoid {
        offset: f64,
        amplitude: f64,
        omega: f64,
        phase: f64,
    },
    /// An external reference sampled at `t_k`: inside the step it is extended by its own
    /// derivatives, xd(t) = x_ref + v_ref (t - t_k) + a_ref (t - t_k)^2 / 2, so that xd, xd' and
    /// xd'' stay consistent and a sampled sinusoid reproduces the internal one to O(h^3).
    External {
        t_k: f64,
        x_ref: f64,
        v_ref: f64,
        a_ref: f64,
    },
}

impl Reference {
    pub fn at(&self, t: f64) -> RefSample {
        match *self {
            Reference::Sinusoid {
                offset,
                amplitude,
                omega,
                phase,
            } => {
                let (s, c) = math::sin_cos(omega * t + phase);
                RefSample {
                    xd: offset + amplitude * s,
                    xd_dot: amplitude * omega * c,
                    xd_ddot: -amplitude * omega * omega * s,
                }
            }
            Reference::External {
                t_k,
                x_ref,
                v_ref,
                a_ref,
            } => {
                let dt = t - t_k;
                RefSample {
                    xd: x_ref + dt * (v_ref + 0.5 * a_ref * dt),
                    xd_dot: v_ref + a_ref * dt,
                    xd_ddot: a_ref,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const PAPER: Reference = Reference::Sinusoid {
        offset: 1.0,
        amplitude: 1.0,
        omega: 0.1 * PI,
        phase: 1.5 * PI,
    };

    #[test]
    fn paper_reference_starts_at_rest_at_zero() {
        let r = PAPER.at(0.0);
        assert!(r.xd.abs() < 1e-15 && r.xd_dot.abs() < 1e-15);
        assert!((r.xd_ddot - (0.1 * PI).powi(2)).abs() < 1e-15);
        // Half a period later (10 s) it is at the top, 2 m.
        assert!((PAPER.at(10.0).xd - 2.0).abs() < 1e-12);
    }

    #[test]
    fn derivatives_match_central_differences() {
        let dt = 1e-4;
        for &t in &[0.3, 4.0, 17.5] {
            let (m, c, p) = (PAPER.at(t - dt), PAPER.at(t), PAPER.at(t + dt));
            assert!(((p.xd - m.xd) / (2.0 * dt) - c.xd_dot).abs() < 1e-8);
            assert!(((p.xd_dot - m.xd_dot) / (2.0 * dt) - c.xd_ddot).abs() < 1e-8);
        }
    }

    #[test]
    fn external_reference_is_a_consistent_taylor_extension() {
        let s = PAPER.at(3.0);
        let ext = Reference::External {
            t_k: 3.0,
            x_ref: s.xd,
            v_ref: s.xd_dot,
            a_ref: s.xd_ddot,
        };
        assert_eq!(ext.at(3.0), s);
        let h: f64 = 1e-3;
        // Error of a second-order Taylor extension: |xd'''| h^3 / 6 = omega^3 h^3 / 6.
        let bound = (0.1 * PI).powi(3) * h.powi(3) / 6.0 * 1.01;
        assert!((ext.at(3.0 + h).xd - PAPER.at(3.0 + h).xd).abs() <= bound);
    }
}
