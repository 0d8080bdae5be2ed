//! The continuous loop of one scenario as a CSV table, for checks outside Rust (the fmpy
//! model-exchange tests compare their own closed loop of both FMUs with it).

use fmu_controller::controller::STATE_NAMES;
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_plant::model::PlantParams;

/// A scenario of the continuous loop: the defaults of both FMUs but for these.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub case: ControlCase,
    /// Sampling interval of the table [s].
    pub h: f64,
    pub t_end: f64,
    /// Times of the two load steps [s] (None: the plant's defaults).
    pub load_times: [Option<f64>; 2],
    /// End of case VI's calibration window [s] (None: the controller's default).
    pub cal_t: Option<f64>,
    pub rtol: f64,
}

/// The names of the controller's states in a row of [`super::integrate`], as the
/// model-exchange FMU names them (`states.<name>`): cases I-V's six in the order of
/// `fmu_controller::dynamics`, or case VI's seven (w, z_hat, then its own five), the order
/// of `STATE_NAMES`.
pub fn state_names(case: ControlCase) -> Vec<&'static str> {
    if case == ControlCase::MassFrictionEstimator {
        [&STATE_NAMES[..2], &STATE_NAMES[6..]].concat()
    } else {
        STATE_NAMES[..6].to_vec()
    }
}

/// The loop of `s` sampled every h: a header `t,x,v,z,<state names>` and one row per sample,
/// each value printed so that it reads back to the same f64.
pub fn csv(s: &Scenario) -> Result<String, String> {
    crate::master::steps(s.h, s.t_end)?;
    if !(s.rtol > 0.0 && s.rtol < 1.0) {
        return Err(format!("need 0 < rtol < 1, got {}", s.rtol));
    }
    let mut pp = PlantParams::default();
    for (step, time) in pp.load.steps.iter_mut().zip(s.load_times) {
        if let Some(time) = time {
            step.time = time;
        }
    }
    let mut cp = ControllerParams {
        case: s.case,
        ..Default::default()
    };
    if let Some(cal_t) = s.cal_t {
        cp.vi.cal_T = cal_t;
    }
    let rows = super::integrate(&pp, &cp, s.h, s.t_end, s.rtol)?;
    let names = state_names(s.case);
    let mut out = String::new();
    out.push_str(
        &["t", "x", "v", "z"]
            .iter()
            .chain(&names)
            .copied()
            .collect::<Vec<_>>()
            .join(","),
    );
    out.push('\n');
    for (k, row) in rows.iter().enumerate() {
        if row.len() != 3 + names.len() {
            return Err(format!(
                "a row of {} values for {} names",
                row.len(),
                3 + names.len()
            ));
        }
        let t = k as f64 * s.h;
        let fields: Vec<String> = std::iter::once(&t)
            .chain(row)
            .map(|x| format!("{x:?}"))
            .collect();
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_controller::case_vi;
    use fmu_controller::dynamics;

    #[test]
    fn the_names_follow_the_rows_of_each_case() {
        let v = state_names(ControlCase::MassEstimator);
        assert_eq!(v.len(), dynamics::N);
        assert_eq!(v[dynamics::Z_HAT], "z_hat");
        assert_eq!(v[dynamics::THETA2_HAT], "theta2_hat");
        let vi = state_names(ControlCase::MassFrictionEstimator);
        assert_eq!(vi.len(), case_vi::NV);
        assert_eq!(vi[case_vi::Z_HAT], "z_hat");
        assert_eq!(vi[case_vi::YF], "yf");
        assert_eq!(vi[case_vi::M_HAT], "M_hat");
        assert_eq!(vi[case_vi::KF_HAT], "kF_hat");
    }
}
