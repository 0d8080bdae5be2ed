//! The control laws of the five cases (eq 10, 23 and the README's case table) and H(s) applied to e.
//!
//! H(s) e = E (Kp e + Kd e' + Ki w), where e' = v - xd' uses the measured velocity (no numerical
//! differentiation) and w is the lag state of Ki/(tau s + 1), tau w' = -w + e.

use crate::params::{ControlCase, ControllerParams};

/// The masses that scale the parts of a control law.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Masses {
    /// The mass multiplying H(s) e; reported as `M_hat`.
    pub gain: f64,
    /// The mass multiplying the feed-forward xd''.
    pub feedforward: f64,
    /// The `m` of the filtered acceleration a_f (eq 19).
    pub filter: f64,
}

/// The masses each case uses (README, "Readings of the paper"):
/// I-III: M0 everywhere; IV: H(s) scaled by M0/theta1_hat (the mass theta = M0/M implies);
/// V: M_hat = 1/theta2_hat everywhere (eq 23), including the m of a_f.
#[allow(non_snake_case)]
pub fn masses(case: ControlCase, M0: f64, theta1_hat: f64, theta2_hat: f64) -> Masses {
    match case {
        ControlCase::Pid | ControlCase::FixedCompensator | ControlCase::AdaptiveCompensator => {
            Masses {
                gain: M0,
                feedforward: M0,
                filter: M0,
            }
        }
        ControlCase::AdaptiveScaledGain => Masses {
            gain: M0 / theta1_hat,
            feedforward: M0,
            filter: M0,
        },
        // VI integrates its own mass estimate (crate::case_vi); the shape of its law is V's.
        ControlCase::MassEstimator | ControlCase::MassFrictionEstimator => {
            let m_hat = 1.0 / theta2_hat;
            Masses {
                gain: m_hat,
                feedforward: m_hat,
                filter: m_hat,
            }
        }
    }
}

/// H(s) applied to e, realised as E (Kp e + Kd e_dot + Ki w).
pub fn h_of_e(p: &ControllerParams, e: f64, e_dot: f64, w: f64) -> f64 {
    p.E * (p.Kp * e + p.Kd * e_dot + p.Ki * w)
}

/// Rate of the lag state of Ki/(tau s + 1): tau w' = -w + e.
pub fn w_dot(tau: f64, w: f64, e: f64) -> f64 {
    (e - w) / tau
}

/// u = -m_gain H(s) e + m_ff xd'' (+ F_hat in cases II-V).
#[allow(non_snake_case)]
pub fn control(case: ControlCase, m: &Masses, h_e: f64, xd_ddot: f64, F_hat: f64) -> f64 {
    let compensation = if case.compensates_friction() {
        F_hat
    } else {
        0.0
    };
    -m.gain * h_e + m.feedforward * xd_ddot + compensation
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn h_of_e_is_pid_with_lag() {
        let p = ControllerParams {
            E: 2.0,
            ..ControllerParams::default()
        };
        // 2 (3 * 0.1 + 6 * (-0.2) + 4 * 0.05) = 2 (0.3 - 1.2 + 0.2) = -1.4
        assert!((h_of_e(&p, 0.1, -0.2, 0.05) + 1.4).abs() < 1e-15);
        assert_eq!(w_dot(0.1, 0.2, 0.5), (0.5 - 0.2) / 0.1);
    }

    #[test]
    fn each_case_scales_as_the_paper() {
        let (m0, th1, th2) = (2.0, 0.5, 0.25);
        let (h_e, xdd, f_hat) = (0.3, 0.1, 1.2);
        let u = |case| control(case, &masses(case, m0, th1, th2), h_e, xdd, f_hat);
        assert_eq!(u(ControlCase::Pid), -2.0 * 0.3 + 2.0 * 0.1);
        assert_eq!(
            u(ControlCase::FixedCompensator),
            -2.0 * 0.3 + 2.0 * 0.1 + 1.2
        );
        assert_eq!(
            u(ControlCase::AdaptiveCompensator),
            -2.0 * 0.3 + 2.0 * 0.1 + 1.2
        );
        // IV: M_hat = M0 / theta1_hat = 4 on H only.
        assert_eq!(
            u(ControlCase::AdaptiveScaledGain),
            -4.0 * 0.3 + 2.0 * 0.1 + 1.2
        );
        // V: M_hat = 1 / theta2_hat = 4 on H and on xd''.
        assert_eq!(u(ControlCase::MassEstimator), -4.0 * 0.3 + 4.0 * 0.1 + 1.2);
        assert_eq!(masses(ControlCase::MassEstimator, m0, th1, th2).filter, 4.0);
        assert_eq!(
            masses(ControlCase::AdaptiveScaledGain, m0, th1, th2).filter,
            2.0
        );
    }
}
