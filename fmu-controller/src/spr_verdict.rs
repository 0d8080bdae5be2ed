//! The SPR verdict of eq 11-15 as data: what the FMU shows as calculated parameters and how it
//! tells the master (parameter `spr_check`: inform by default, so that a default run returns
//! fmi2OK from every call).

use crate::params::ControllerParams;
pub use crate::params::{SPR_CHECK_ITEMS, SprCheck};
use crate::spr::{self, SprReport};

/// The verdict for the gains in use, and the message that tells it.
#[derive(Clone, Debug, PartialEq)]
pub struct SprVerdict {
    pub satisfied: bool,
    /// min over w of Re G(jw) (dimensionless; <= 0 where the condition fails).
    pub min_re: f64,
    /// The frequency of that minimum (rad/s).
    pub worst_omega: f64,
    pub message: String,
}

impl SprVerdict {
    pub fn of(p: &ControllerParams) -> SprVerdict {
        let report: SprReport = spr::check_spr(p);
        let message = if report.is_spr {
            format!("stability condition of the paper (eq 11-15) met: {report}")
        } else {
            format!(
                "stability condition of the paper not met by Kp = {}, Kd = {}, Ki = {}, tau = {}, E = {}: {report}",
                p.Kp, p.Kd, p.Ki, p.tau, p.E
            )
        };
        SprVerdict {
            satisfied: report.is_spr,
            min_re: report.worst_re,
            worst_omega: report.worst_omega,
            message,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_1_is_not_spr_and_the_worst_margin_is_reported() {
        let v = SprVerdict::of(&ControllerParams::default());
        assert!(!v.satisfied);
        // README, "Using the controller FMU": worst -1607 at 4.57 rad/s.
        assert!((v.min_re + 1607.0).abs() < 1.0, "{}", v.min_re);
        assert!((v.worst_omega - 4.57).abs() < 0.01, "{}", v.worst_omega);
        assert!(v.message.contains("not met by Kp = 3"), "{}", v.message);
        for item in 1..=3 {
            assert_eq!(SprCheck::from_item(item).unwrap().item() as i64, item);
        }
        assert!(SprCheck::from_item(4).is_err());
    }
}
