//! The report's tables: the figures of merit of every case, the co-simulation against the
//! continuous loop, and the links to the figures.

use super::format::num;
use crate::master::closed_loop::col;
use crate::paper::plots::FIGURES;
use crate::paper::results::CaseResult;
use std::fmt::Write as _;

/// IRMS, largest error and final estimates of every case.
pub(super) fn summary_table(s: &mut String, results: &[CaseResult]) {
    s.push_str("## Figures of merit\n\n");
    s.push_str(
        "IRMS T = sqrt((1/T) ∫₀ᵀ e² dt) (trapezoid rule on the communication points); estimates \
         at the last point; RMS of the friction estimate error F - F_hat over the whole run.\n\n",
    );
    s.push_str(
        "| case | IRMS 10 s [m] | IRMS 20 s [m] | IRMS 30 s [m] | max abs(e) [m] | M_hat end [kg] \
         | θ1_hat end | θ2_hat end [1/kg] | RMS(F - F_hat) [N] |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let m = &r.summary;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.case.roman(),
            num(m.irms10),
            num(m.irms20),
            num(m.irms30),
            num(m.max_abs_e),
            num(m.m_hat_final),
            num(m.theta1_hat_final),
            num(m.theta2_hat_final),
            num(m.friction_err_rms)
        );
    }
    if let Some(last) = results[0].trace.rows.last() {
        let _ = writeln!(
            s,
            "\nTrue values at the end: M = {} kg, θ = M(0)/M = {}, 1/M = {} 1/kg.\n",
            num(last[col("M")]),
            num(last[col("theta")]),
            num(1.0 / last[col("M")])
        );
    }
}

/// How far each co-simulation lies from the continuous loop.
pub(super) fn deviation_table(s: &mut String, results: &[CaseResult]) {
    s.push_str("## Co-simulation against the continuous loop\n\n");
    s.push_str(
        "The same closed loop integrated as one continuous system (tight tolerance) and sampled \
         at the same points: how far the sampled co-simulation lies from it.\n\n",
    );
    s.push_str(
        "| case | IRMS 30 s co-sim [m] | IRMS 30 s continuous [m] | relative difference \
         | max abs(dx) [m] | max abs(de) [m] |\n|---|---|---|---|---|---|\n",
    );
    for r in results {
        let d = &r.deviation;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:+.3}% | {} | {} |",
            r.case.roman(),
            num(r.summary.irms30),
            num(d.irms30_continuous),
            100.0 * d.irms30_rel,
            num(d.max_abs_dx),
            num(d.max_abs_de)
        );
    }
    let worst = results.iter().max_by(|a, b| {
        a.deviation
            .irms30_rel
            .abs()
            .total_cmp(&b.deviation.irms30_rel.abs())
    });
    if let Some(w) = worst {
        let _ = writeln!(
            s,
            "\nLargest relative IRMS difference: case {}, {:.3}%.\n",
            w.case.roman(),
            100.0 * w.deviation.irms30_rel.abs()
        );
    }
}

/// A link to every figure, with its caption.
pub(super) fn figures_section(s: &mut String) {
    s.push_str("## Figures\n\n");
    for (file, caption) in FIGURES {
        let _ = writeln!(s, "- [{caption}]({file})");
    }
    s.push('\n');
}
