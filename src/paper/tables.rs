//! The paper command's CSV tables: case<N>.csv, summary.csv, cosim_vs_continuous.csv.

use super::results::CaseResult;
use crate::master::closed_loop::{Summary, csv_number};
use std::path::{Path, PathBuf};

/// CSV text of `header` and `rows`.
fn csv_text<R: IntoIterator<Item = String>>(
    header: impl IntoIterator<Item = &'static str>,
    rows: impl IntoIterator<Item = R>,
) -> Result<String, String> {
    let mut csv = csv::Writer::from_writer(Vec::new());
    csv.write_record(header).map_err(|e| e.to_string())?;
    for row in rows {
        csv.write_record(row).map_err(|e| e.to_string())?;
    }
    let bytes = csv.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// summary.csv: one row of [`Summary::COLUMNS`] per case.
pub fn summary_csv(results: &[CaseResult]) -> Result<String, String> {
    let rows = results.iter().map(|r| {
        std::iter::once(r.case.roman().to_owned())
            .chain(r.summary.values().map(csv_number))
            .collect::<Vec<_>>()
    });
    csv_text(std::iter::once("case").chain(Summary::COLUMNS), rows)
}

/// cosim_vs_continuous.csv: each case's IRMS against the continuous loop's, and the largest
/// differences in x and e.
pub fn deviation_csv(results: &[CaseResult]) -> Result<String, String> {
    let header = [
        "case",
        "irms30_cosim",
        "irms30_continuous",
        "irms30_rel_diff",
        "max_abs_dx",
        "max_abs_de",
    ];
    let rows = results.iter().map(|r| {
        let d = &r.deviation;
        let values = [
            r.summary.irms30,
            d.irms30_continuous,
            d.irms30_rel,
            d.max_abs_dx,
            d.max_abs_de,
        ];
        std::iter::once(r.case.roman().to_owned())
            .chain(values.map(csv_number))
            .collect::<Vec<_>>()
    });
    csv_text(header, rows)
}

/// Writes case<N>.csv, summary.csv, cosim_vs_continuous.csv into `out`; returns the files.
pub fn write_tables(out: &Path, results: &[CaseResult]) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let write = |name: &str, text: String| -> Result<PathBuf, String> {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(path)
    };
    let mut files = Vec::new();
    for r in results {
        files.push(write(
            &format!("case{}.csv", r.case.index()),
            r.trace.to_csv(),
        )?);
    }
    files.push(write("summary.csv", summary_csv(results)?)?);
    files.push(write("cosim_vs_continuous.csv", deviation_csv(results)?)?);
    Ok(files)
}
