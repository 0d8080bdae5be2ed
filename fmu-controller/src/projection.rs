//! Projection of an adaptive law onto [min, max]: the rate is zeroed when the estimate is at (or
//! past) a bound and the law pushes it further out; after each step the estimate is clamped, since
//! an integrator step may overshoot the bound by its local error.

use crate::params::Projection;

/// The projected rate, and whether the projection acted.
pub fn project_rate(p: &Projection, value: f64, rate: f64) -> (f64, bool) {
    if p.enabled && ((value >= p.max && rate > 0.0) || (value <= p.min && rate < 0.0)) {
        (0.0, true)
    } else {
        (rate, false)
    }
}

/// The estimate clamped into the bounds (unchanged when the projection is off).
pub fn clamp(p: &Projection, value: f64) -> f64 {
    if p.enabled {
        value.clamp(p.min, p.max)
    } else {
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zeroes_only_outward_rates_at_the_bounds() {
        let p = Projection {
            enabled: true,
            min: 0.5,
            max: 2.0,
        };
        assert_eq!(project_rate(&p, 2.0, 1.0), (0.0, true));
        assert_eq!(project_rate(&p, 2.0, -1.0), (-1.0, false));
        assert_eq!(project_rate(&p, 0.5, -1.0), (0.0, true));
        assert_eq!(project_rate(&p, 0.5, 1.0), (1.0, false));
        assert_eq!(project_rate(&p, 1.0, 5.0), (5.0, false));
        assert_eq!(clamp(&p, 2.1), 2.0);
        assert_eq!(clamp(&p, 0.1), 0.5);
        let off = Projection {
            enabled: false,
            ..p
        };
        assert_eq!(project_rate(&off, 3.0, 1.0), (1.0, false));
        assert_eq!(clamp(&off, 3.0), 3.0);
    }
}
