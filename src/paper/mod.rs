//! The paper's sec. 4 end to end: both FMUs co-simulated for the five cases, the same loop
//! integrated as one continuous system ([`results`]), and the results written as CSV
//! ([`tables`]), figures ([`plots`]) and a report ([`report`]); the sweep of the paper's
//! ambiguous readings ([`sweep`]). Data flows results -> tables, plots, report.

pub mod plots;
pub mod ranking;
pub mod report;
pub mod results;
pub mod settling;
pub mod sweep;
pub mod tables;
#[cfg(test)]
mod testdata;

pub use results::{CaseResult, Deviation, deviation, run};
pub use tables::write_tables;

use std::path::{Path, PathBuf};

/// Writes everything the paper command produces into `out`: the CSV tables, Figs 5-12 as PNG and
/// report.md (which links to both); returns the files written.
pub fn write_all(out: &Path, results: &[CaseResult], h: f64) -> Result<Vec<PathBuf>, String> {
    let mut files = write_tables(out, results)?;
    files.extend(plots::write_figures(out, results)?);
    files.push(report::write_report(out, results, h)?);
    Ok(files)
}
