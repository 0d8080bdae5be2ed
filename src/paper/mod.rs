//! The paper's sec. 4 end to end: both FMUs co-simulated for the five cases, the same loop
//! integrated as one continuous system, and the results written as CSV, plots and a report.

pub mod plots;
pub mod ranking;
pub mod report;
pub mod sweep;
#[cfg(test)]
mod testdata;

use crate::continuous;
use crate::master::closed_loop::{self, Setup, Summary, Trace};
use crate::master::importer::Fmu;
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_controller::reference::Reference;
use fmu_plant::model::PlantParams;
use std::path::{Path, PathBuf};

/// How far a co-simulation lies from the continuous loop it approximates. The IRMS values are
/// over the whole run: [0, 30 s] in the paper's scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Deviation {
    pub irms30_continuous: f64,
    /// (IRMS co-simulated - continuous) / continuous.
    pub irms30_rel: f64,
    pub max_abs_dx: f64,
    pub max_abs_de: f64,
}

/// One case of the scenario: the co-simulated trace, its summary, and its deviation.
pub struct CaseResult {
    pub case: ControlCase,
    pub trace: Trace,
    pub summary: Summary,
    pub deviation: Deviation,
}

/// The last time any case reached.
fn end_time(results: &[CaseResult]) -> f64 {
    results
        .iter()
        .filter_map(|r| r.trace.rows.last().map(|row| row[closed_loop::col("t")]))
        .fold(0.0, f64::max)
}

/// Compares a co-simulated trace with the continuous loop sampled at the same points.
pub fn deviation(trace: &Trace, case: ControlCase, h: f64) -> Result<Deviation, String> {
    let t_end = trace.rows.last().map_or(0.0, |r| r[closed_loop::col("t")]);
    let cp = ControllerParams {
        case,
        ..Default::default()
    };
    let states = continuous::integrate(&PlantParams::default(), &cp, h, t_end, 1e-10)?;
    let reference = Reference::Sinusoid {
        offset: cp.ref_offset,
        amplitude: cp.ref_amplitude,
        omega: cp.ref_omega,
        phase: cp.ref_phase,
    };
    let (mut dx, mut de) = (0.0f64, 0.0f64);
    // Integrals of e^2 over the run, co-simulated and continuous, by the same trapezoid rule.
    let (mut e2_cosim, mut e2_cont, mut prev) = (0.0, 0.0, (0.0, 0.0));
    let (ix, ie) = (closed_loop::col("x"), closed_loop::col("e"));
    for (k, (row, y)) in trace.rows.iter().zip(&states).enumerate() {
        let t = k as f64 * h;
        let e = y[0] - reference.at(t).xd;
        dx = dx.max((row[ix] - y[0]).abs());
        de = de.max((row[ie] - e).abs());
        let sq = (row[ie] * row[ie], e * e);
        if k > 0 {
            e2_cosim += 0.5 * (sq.0 + prev.0) * h;
            e2_cont += 0.5 * (sq.1 + prev.1) * h;
        }
        prev = sq;
    }
    let irms30_continuous = (e2_cont / t_end).sqrt();
    let irms_cosim = (e2_cosim / t_end).sqrt();
    Ok(Deviation {
        irms30_continuous,
        irms30_rel: (irms_cosim - irms30_continuous) / irms30_continuous,
        max_abs_dx: dx,
        max_abs_de: de,
    })
}

/// Runs the scenario for `cases` at step `h`, two cases at a time.
pub fn run(fmu_dir: &Path, cases: &[ControlCase], h: f64) -> Result<Vec<CaseResult>, String> {
    let plant_path = fmu_dir.join(crate::package::PLANT.archive_name());
    let controller_path = fmu_dir.join(crate::package::CONTROLLER.archive_name());
    let run_case = |case: ControlCase| -> Result<CaseResult, String> {
        let plant = Fmu::load(&plant_path)?;
        let controller = Fmu::load(&controller_path)?;
        let setup = Setup::paper(case, h);
        let name = case.roman();
        let mut last = -1;
        let trace = closed_loop::cosimulate(&plant, &controller, &setup, &mut |t| {
            let pct = (100.0 * t / setup.t_end).round() as i32;
            if pct / 25 != last / 25 {
                eprintln!("  case {name:>3}: co-simulation {pct:>3}% (t = {t:.1} s)");
                last = pct;
            }
        })?;
        eprintln!("  case {name:>3}: continuous loop");
        let deviation = deviation(&trace, case, h)?;
        let summary = Summary::of(&trace);
        eprintln!(
            "  case {name:>3}: done, IRMS(30 s) = {:.6} m",
            summary.irms30
        );
        Ok(CaseResult {
            case,
            trace,
            summary,
            deviation,
        })
    };
    let mut results: Vec<Option<Result<CaseResult, String>>> =
        (0..cases.len()).map(|_| None).collect();
    for (chunk_cases, chunk_out) in cases.chunks(2).zip(results.chunks_mut(2)) {
        std::thread::scope(|s| {
            let handles: Vec<_> = chunk_cases
                .iter()
                .map(|&c| s.spawn(move || run_case(c)))
                .collect();
            for (h, out) in handles.into_iter().zip(chunk_out.iter_mut()) {
                *out = Some(h.join().unwrap_or_else(|_| Err("a case panicked".into())));
            }
        });
    }
    results
        .into_iter()
        .map(|r| r.expect("every case ran"))
        .collect()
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
    let mut summary = format!("case,{}\n", Summary::HEADER);
    let mut dev =
        String::from("case,irms30_cosim,irms30_continuous,irms30_rel_diff,max_abs_dx,max_abs_de\n");
    for r in results {
        summary.push_str(&format!("{},{}\n", r.case.roman(), r.summary.csv_row()));
        let d = &r.deviation;
        dev.push_str(&format!(
            "{},{:?},{:?},{:?},{:?},{:?}\n",
            r.case.roman(),
            r.summary.irms30,
            d.irms30_continuous,
            d.irms30_rel,
            d.max_abs_dx,
            d.max_abs_de
        ));
    }
    files.push(write("summary.csv", summary)?);
    files.push(write("cosim_vs_continuous.csv", dev)?);
    Ok(files)
}

/// Writes everything the paper command produces into `out`: the CSV tables, Figs 5-12 as PNG and
/// report.md (which links to both); returns the files written.
pub fn write_all(out: &Path, results: &[CaseResult], h: f64) -> Result<Vec<PathBuf>, String> {
    let mut files = write_tables(out, results)?;
    files.extend(plots::write_figures(out, results)?);
    files.push(report::write_report(out, results, h)?);
    Ok(files)
}
