//! report.md for the paper command: the scenario, the figures of merit of every case, a check of
//! the paper's claim about case V, the co-simulation against the continuous loop, links to the
//! figures, and the default readings the results rest on. Every number is computed from the
//! results (or the parameter defaults they were run with), never typed in.
//!
//! One module per part: [`scenario`] (parameters, load, reference, run), [`tables`] (figures of
//! merit, co-simulation against the continuous loop, figure links), [`claim`] (the ranking's
//! verdict on case V), [`notes`] (the readings and what the numbers show); [`format`] writes the
//! numbers.

mod case_vi;
mod claim;
mod format;
mod notes;
mod scenario;
mod tables;

use crate::paper::results::CaseResult;
use std::path::{Path, PathBuf};

pub use claim::{Claim, Lead, claim_at_final, lead};
pub use format::num;

/// Writes `out`/report.md for `results` co-simulated at communication step `h`.
pub fn write_report(out: &Path, results: &[CaseResult], h: f64) -> Result<PathBuf, String> {
    if results.is_empty() {
        return Err("no results to report".into());
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join("report.md");
    std::fs::write(&path, render(results, h))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

/// The text of report.md.
pub fn render(results: &[CaseResult], h: f64) -> String {
    let mut s =
        String::from("# The paper's simulation (sec. 4), co-simulated from the two FMUs\n\n");
    s.push_str(
        "Written by `lugre-servo paper`: the plant FMU (LuGreMover) and the controller FMU \
         (AdaptiveController) stepped together by a Gauss-Seidel master. The CSV files beside \
         this report hold every signal at every communication point.\n\n",
    );
    scenario::section(&mut s, results, h);
    tables::summary_table(&mut s, results);
    claim::section(&mut s, results);
    case_vi::section(&mut s, results);
    tables::deviation_table(&mut s, results);
    tables::figures_section(&mut s);
    notes::section(&mut s, results);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::plots::FIGURES;
    use crate::paper::testdata;

    #[test]
    fn the_report_holds_the_tables_the_verdict_and_the_links() {
        let results: Vec<CaseResult> = [(1, 0.3), (2, 0.1), (4, 0.01), (5, 0.02)]
            .iter()
            .map(|&(c, s)| testdata::result(c, s, 0.01, 30.0))
            .collect();
        let text = render(&results, 0.01);
        for r in &results {
            let m = &r.summary;
            let row = format!(
                "| {} | {} | {} | {} | {} |",
                r.case.roman(),
                num(m.irms10),
                num(m.irms20),
                num(m.irms30),
                num(m.max_abs_e)
            );
            assert!(text.contains(&row), "no summary row {row}");
            let dev = format!(
                "| {} | {} | {} |",
                r.case.roman(),
                num(m.irms30),
                num(r.deviation.irms30_continuous)
            );
            assert!(text.contains(&dev), "no deviation row {dev}");
        }
        assert!(text.contains("**Does not agree**"));
        assert!(text.contains("case IV has the smallest IRMS"));
        assert!(text.contains("1. case IV: "));
        for (file, _) in FIGURES {
            assert!(text.contains(&format!("]({file})")), "no link to {file}");
        }
        assert!(text.contains("k = 1 is assumed"));
        assert!(text.contains("communication step h = 0.01 s"));
    }

    #[test]
    fn the_report_agrees_when_case_v_is_smallest() {
        let results: Vec<CaseResult> = [(3, 0.02), (5, 0.01)]
            .iter()
            .map(|&(c, s)| testdata::result(c, s, 0.01, 30.0))
            .collect();
        let text = render(&results, 0.01);
        assert!(text.contains("**Agrees**"));
        assert!(text.contains("stays the smallest from t = 0.01 s to the end"));
    }
}
