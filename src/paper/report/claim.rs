//! The paper's claim, checked: case V has the smallest integrated RMS error, at the final time
//! (the ranking's verdict) and over time (where V leads).

use super::format::num;
use crate::master::closed_loop::{Trace, col};
use crate::paper::ranking::ranking;
use crate::paper::results::{CaseResult, end_time};
use fmu_controller::params::ControlCase;
use std::fmt::Write as _;

/// The case the paper proposes (V, adaptive controller with mass estimator).
const PROPOSED: ControlCase = ControlCase::MassEstimator;

/// Whether the paper's claim (case V has the smallest integrated RMS error at the final time)
/// holds for a ranking.
#[derive(Clone, Debug, PartialEq)]
pub enum Claim {
    Agrees,
    /// Another case is smaller: `best`, and V's IRMS over the best one's.
    Disagrees {
        best: ControlCase,
        ratio: f64,
    },
    Undecidable(String),
}

/// Checks the claim on a [`ranking`]: V must be strictly smaller than every other case.
pub fn claim_at_final(ranked: &[(ControlCase, f64)]) -> Claim {
    let Some(&(_, v)) = ranked.iter().find(|r| r.0 == PROPOSED) else {
        return Claim::Undecidable("case V was not run".into());
    };
    if !v.is_finite() {
        return Claim::Undecidable("case V has no IRMS at that time".into());
    }
    // The ranking is sorted, so the first finite other case is the best of the others.
    let Some(&(best, other)) = ranked.iter().find(|r| r.0 != PROPOSED && r.1.is_finite()) else {
        return Claim::Undecidable("no other case to compare with".into());
    };
    if v < other {
        Claim::Agrees
    } else {
        Claim::Disagrees {
            best,
            ratio: v / other,
        }
    }
}

/// Where one case leads over time: over the communication points with t > 0 (at t = 0 every
/// IRMS is |e(0)|), the share at which its IRMS is strictly the smallest, and the time from which
/// it stays so to the end (None if it is not the smallest at the end).
#[derive(Clone, Debug, PartialEq)]
pub struct Lead {
    pub share: f64,
    pub since: Option<f64>,
}

/// The [`Lead`] of `case`; None unless it and another case were run on the same time grid.
pub fn lead(traces: &[(ControlCase, &Trace)], case: ControlCase) -> Option<Lead> {
    let (_, mine) = traces.iter().find(|(c, _)| *c == case)?;
    let others: Vec<&Trace> = traces
        .iter()
        .filter(|(c, _)| *c != case)
        .map(|(_, t)| *t)
        .collect();
    let n = mine.rows.len();
    if others.is_empty() || n < 2 || others.iter().any(|t| t.rows.len() != n) {
        return None;
    }
    let (it, ii) = (col("t"), col("irms"));
    let leads = |k: usize| {
        let v = mine.rows[k][ii];
        others.iter().all(|o| v < o.rows[k][ii])
    };
    let count = (1..n).filter(|&k| leads(k)).count();
    let first_of_final_run = (1..n).rev().take_while(|&k| leads(k)).last();
    Some(Lead {
        share: count as f64 / (n - 1) as f64,
        since: first_of_final_run.map(|k| mine.rows[k][it]),
    })
}

/// The ranking at the final time, the verdict on the claim, and V's lead over time.
pub(super) fn section(s: &mut String, results: &[CaseResult]) {
    s.push_str("## The paper's claim: case V has the smallest integrated RMS error\n\n");
    // The claim is about the paper's own schemes: case VI is judged in a section of its own.
    let paper: Vec<&CaseResult> = results
        .iter()
        .filter(|r| r.case != ControlCase::MassFrictionEstimator)
        .collect();
    let t_end = num(end_time(results));
    let irms: Vec<(ControlCase, f64)> = paper.iter().map(|r| (r.case, r.summary.irms30)).collect();
    let ranked = ranking(&irms);
    let _ = writeln!(
        s,
        "Measured ranking of the paper's cases by IRMS at {t_end} s (smallest first):\n"
    );
    for (i, (case, v)) in ranked.iter().enumerate() {
        let _ = writeln!(s, "{}. case {}: {} m", i + 1, case.roman(), num(*v));
    }
    s.push('\n');
    let verdict = match claim_at_final(&ranked) {
        Claim::Agrees => format!(
            "**Agrees** with the paper at the final time: case V has the smallest IRMS at {t_end} s."
        ),
        Claim::Disagrees { best, ratio } => format!(
            "**Does not agree** with the paper at the final time: case {} has the smallest IRMS at \
             {t_end} s; case V's is {} times that.",
            best.roman(),
            num(ratio)
        ),
        Claim::Undecidable(why) => format!("The claim cannot be checked on this run: {why}."),
    };
    s.push_str(&verdict);
    s.push_str("\n\n");
    let traces: Vec<(ControlCase, &Trace)> = paper.iter().map(|r| (r.case, &r.trace)).collect();
    if let Some(l) = lead(&traces, PROPOSED) {
        let tail = match l.since {
            Some(t) => format!("and stays the smallest from t = {} s to the end", num(t)),
            None => "and is not the smallest at the end".into(),
        };
        let _ = writeln!(
            s,
            "Over time (Fig. 12, \"until the final time\"): case V's IRMS is the smallest at {}% of \
             the communication points with t > 0, {tail}.\n",
            num(100.0 * l.share)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::testdata;
    use ControlCase::*;

    /// Case `n` (1-5).
    fn c(n: i64) -> ControlCase {
        ControlCase::from_index(n).unwrap()
    }

    #[test]
    fn the_claim_needs_case_v_strictly_smallest() {
        let check = |irms: &[(ControlCase, f64)]| claim_at_final(&ranking(irms));
        assert_eq!(
            check(&[(c(1), 0.3), (c(4), 0.02), (c(5), 0.01)]),
            Claim::Agrees
        );
        assert_eq!(
            check(&[(c(1), 0.3), (c(4), 0.01), (c(5), 0.02)]),
            Claim::Disagrees {
                best: AdaptiveScaledGain,
                ratio: 2.0
            }
        );
        // A tie is not "smaller than the others".
        assert!(matches!(
            check(&[(c(3), 0.01), (c(5), 0.01)]),
            Claim::Disagrees {
                best: AdaptiveCompensator,
                ..
            }
        ));
        assert!(matches!(
            check(&[(c(1), 0.3), (c(4), 0.01)]),
            Claim::Undecidable(_)
        ));
        assert!(matches!(
            check(&[(c(1), 0.3), (c(5), f64::NAN)]),
            Claim::Undecidable(_)
        ));
        assert!(matches!(check(&[(c(5), 0.01)]), Claim::Undecidable(_)));
    }

    #[test]
    fn the_lead_over_time_is_found_from_the_irms_traces() {
        // The same error shape, V's twice as large: the other case leads at every t > 0.
        let (v, other) = (
            testdata::result(5, 1.0, 0.01, 4.0),
            testdata::result(4, 0.5, 0.01, 4.0),
        );
        let traces = [
            (MassEstimator, &v.trace),
            (AdaptiveScaledGain, &other.trace),
        ];
        let l = lead(&traces, MassEstimator).expect("comparable");
        assert_eq!(l.since, None);
        assert!(l.share == 0.0, "{}", l.share);
        let l = lead(&traces, AdaptiveScaledGain).expect("comparable");
        assert_eq!(l.since, Some(0.01));
        assert!((l.share - 1.0).abs() < 1e-12);
        assert_eq!(
            lead(&traces[..1], MassEstimator),
            None,
            "nothing to compare with"
        );
        let short = testdata::result(4, 0.5, 0.01, 2.0);
        assert_eq!(
            lead(
                &[
                    (MassEstimator, &v.trace),
                    (AdaptiveScaledGain, &short.trace)
                ],
                MassEstimator
            ),
            None
        );
    }
}
