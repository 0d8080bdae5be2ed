//! The report's section on case VI (beyond the paper): its IRMS against cases IV and V, and how
//! its mass estimate settles after each load step.

use super::format::num;
use crate::paper::results::CaseResult;
use crate::paper::settling::settling;
use fmu_controller::params::ControlCase;
use std::fmt::Write as _;

/// The report's verdict on case VI: IRMS against IV and V, the mass estimates at the end, and
/// the settling after each load step. Nothing when VI was not run.
pub(super) fn section(s: &mut String, results: &[CaseResult]) {
    let find = |c: ControlCase| results.iter().find(|r| r.case == c);
    let Some(vi) = find(ControlCase::MassFrictionEstimator) else {
        return;
    };
    s.push_str("## Case VI against cases IV and V\n\n");
    s.push_str(
        "Case VI (beyond the paper) keeps case V's control law and replaces its estimators: the \
         mass comes from the sliding-friction regression, the friction level is calibrated while \
         the mass is known.\n\n",
    );
    s.push_str("| case | IRMS 30 s [m] | VI's IRMS over this case's | max abs(e) [m] | M_hat at the end [kg] |\n");
    s.push_str("|---|---|---|---|---|\n");
    for c in [ControlCase::AdaptiveScaledGain, ControlCase::MassEstimator] {
        if let Some(r) = find(c) {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                c.roman(),
                num(r.summary.irms30),
                num(vi.summary.irms30 / r.summary.irms30),
                num(r.summary.max_abs_e),
                num(r.summary.m_hat_final)
            );
        }
    }
    let _ = writeln!(
        s,
        "| VI | {} | 1 | {} | {} |\n",
        num(vi.summary.irms30),
        num(vi.summary.max_abs_e),
        num(vi.summary.m_hat_final)
    );
    s.push_str("Case VI's mass estimate after each change of the true mass:\n\n");
    s.push_str("| load step at [s] | M [kg] | within 5 % after [s] | within 1 % after [s] | error at the end of the stretch |\n");
    s.push_str("|---|---|---|---|---|\n");
    let (five, one) = (settling(&vi.trace, 0.05), settling(&vi.trace, 0.01));
    let after = |w: Option<f64>| w.map_or("never".to_owned(), num);
    for (a, b) in five.iter().zip(&one) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} % |",
            num(a.t_step),
            num(a.mass),
            after(a.within),
            after(b.within),
            num(100.0 * a.final_rel_error)
        );
    }
    s.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::master::closed_loop::col;
    use crate::paper::settling::settling;
    use crate::paper::testdata;

    #[test]
    fn settling_is_measured_from_each_mass_change() {
        // testdata: M steps 1 -> 2 kg at half time; M_hat = 1 throughout in case VI's slot.
        let mut r = testdata::result(6, 0.01, 0.01, 4.0);
        let (im, imh, it) = (col("M"), col("M_hat"), col("t"));
        for row in &mut r.trace.rows {
            // The estimate reaches the new mass 0.5 s after the step.
            row[imh] = if row[it] < 2.5 { 1.0 } else { row[im] };
        }
        let s = settling(&r.trace, 0.05);
        assert_eq!(s.len(), 1);
        assert!((s[0].t_step - 2.0).abs() < 1e-9 && s[0].mass == 2.0);
        assert!((s[0].within.unwrap() - 0.5).abs() < 1e-9, "{s:?}");
        assert_eq!(s[0].final_rel_error, 0.0);
        let mut text = String::new();
        section(&mut text, &[r]);
        assert!(text.contains("| 2 | 2 | 0.5 | 0.5 | 0 % |"), "{text}");
    }
}
