//! The figures of merit of one sample, as one flat row (column name -> number) that the study
//! driver turns into a table.

use super::sample::Sample;
use crate::master::closed_loop::{Summary, Trace};
use crate::paper::settling::settling;
use serde::Serialize;
use std::collections::BTreeMap;

/// How a sample ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    Ok,
    /// An FMU answered fmi2Discard: the run stopped there and has no figures.
    Discard,
    /// Anything else that stopped the run (a refused parameter, an fmi2Error).
    Error,
}

/// One row of a study's table. `NaN` figures (an IRMS time the run did not reach, a mass
/// estimate that did not settle) are written as JSON `null`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub index: u64,
    pub case: String,
    pub outcome: Outcome,
    /// Why it did not end Ok (empty if it did).
    pub message: String,
    pub figures: BTreeMap<String, f64>,
}

impl Row {
    /// The row of a run that stopped with `error` (from the master: it names the FMU, the call
    /// and the status, "...: Discard" for a discarded step).
    pub fn failed(sample: &Sample, error: String) -> Row {
        let outcome = if error.ends_with(": Discard") {
            Outcome::Discard
        } else {
            Outcome::Error
        };
        Row {
            index: sample.index,
            case: sample.case.clone(),
            outcome,
            message: error,
            figures: BTreeMap::new(),
        }
    }

    /// The figures of `trace`, the run of `sample`.
    pub fn of(sample: &Sample, trace: &Trace) -> Row {
        let summary = Summary::of(trace);
        let mut figures = BTreeMap::new();
        for &t in &sample.irms_at {
            figures.insert(format!("irms@{t}"), trace.rms_until("e", t));
        }
        figures.insert("max_abs_e".into(), summary.max_abs_e);
        figures.insert("M_hat_final".into(), summary.m_hat_final);
        figures.insert("theta1_hat_final".into(), summary.theta1_hat_final);
        figures.insert("theta2_hat_final".into(), summary.theta2_hat_final);
        figures.insert("friction_err_rms".into(), summary.friction_err_rms);
        let mass_final = trace.column("M").last().unwrap_or(f64::NAN);
        figures.insert(
            "M_hat_rel_error_final".into(),
            (summary.m_hat_final - mass_final).abs() / mass_final,
        );
        for &tol in &sample.settle_tol {
            for (k, s) in settling(trace, tol).iter().enumerate() {
                let settle = s.within.unwrap_or(f64::NAN);
                figures.insert(format!("M_hat_settle@{tol}#{}", k + 1), settle);
            }
        }
        Row {
            index: sample.index,
            case: sample.case.clone(),
            outcome: Outcome::Ok,
            message: String::new(),
            figures,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::master::closed_loop::{COLUMNS, col};

    fn sample(irms_at: &[f64], settle_tol: &[f64]) -> Sample {
        serde_json::from_value(serde_json::json!({
            "index": 7, "case": "V", "h": 0.5, "t_end": 4.0,
            "irms_at": irms_at, "settle_tol": settle_tol,
        }))
        .unwrap()
    }

    /// e = 1 throughout; the true mass steps 1 -> 2 kg at t = 1 s, and M_hat reaches it at 2.5 s.
    fn trace() -> Trace {
        let rows = (0..=8)
            .map(|k| {
                let t = 0.5 * k as f64;
                let mut r = [0.0; COLUMNS.len()];
                r[col("t")] = t;
                r[col("e")] = 1.0;
                r[col("M")] = if t >= 1.0 { 2.0 } else { 1.0 };
                r[col("M_hat")] = if t >= 2.5 { 2.0 } else { 1.0 };
                r
            })
            .collect();
        Trace { rows }
    }

    #[test]
    fn figures_are_measured_on_the_trace() {
        let row = Row::of(&sample(&[2.0, 10.0], &[0.05]), &trace());
        assert_eq!(row.outcome, Outcome::Ok);
        assert_eq!(row.figures["irms@2"], 1.0);
        assert!(row.figures["irms@10"].is_nan(), "the run ends at 4 s");
        assert_eq!(row.figures["max_abs_e"], 1.0);
        assert_eq!(row.figures["M_hat_settle@0.05#1"], 1.5);
        assert_eq!(row.figures["M_hat_rel_error_final"], 0.0);
    }

    #[test]
    fn a_discard_is_told_from_an_error() {
        let s = sample(&[], &[]);
        let discard = Row::failed(&s, "controller: doStep at t = 3: Discard".into());
        assert_eq!(discard.outcome, Outcome::Discard);
        let error = Row::failed(&s, "plant: setReal: Error".into());
        assert_eq!(error.outcome, Outcome::Error);
        let json = serde_json::to_string(&error).unwrap();
        assert!(json.contains(r#""outcome":"error""#), "{json}");
    }
}
