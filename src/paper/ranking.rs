//! The one ranking of cases by a figure of merit, used by the report and the sweep.

use fmu_controller::params::ControlCase;

/// Cases by value, smallest first; cases without a finite value (a failed run, a run too short
/// for the figure) come last, in input order.
pub fn ranking(values: &[(ControlCase, f64)]) -> Vec<(ControlCase, f64)> {
    let mut ranked = values.to_vec();
    ranked.sort_by(|a, b| match (a.1.is_finite(), b.1.is_finite()) {
        (true, true) => a.1.total_cmp(&b.1),
        (x, y) => y.cmp(&x),
    });
    ranked
}

#[cfg(test)]
mod tests {
    use super::*;
    use ControlCase::*;

    #[test]
    fn smallest_first_and_non_finite_last_in_input_order() {
        let r = ranking(&[
            (Pid, f64::NAN),
            (FixedCompensator, 0.3),
            (AdaptiveCompensator, f64::INFINITY),
            (AdaptiveScaledGain, 0.1),
            (MassEstimator, 0.2),
        ]);
        let order: Vec<ControlCase> = r.iter().map(|x| x.0).collect();
        assert_eq!(
            order,
            [
                AdaptiveScaledGain,
                MassEstimator,
                FixedCompensator,
                Pid,
                AdaptiveCompensator
            ]
        );
    }
}
