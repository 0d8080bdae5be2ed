//! One run of the paper's scenario per case: the co-simulated trace, its figures of merit, and
//! how far it lies from the continuous loop.

use crate::continuous;
use crate::master::closed_loop::{self, Setup, Summary, Trace};
use crate::master::importer::Fmu;
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_controller::reference::Reference;
use fmu_plant::model::PlantParams;
use std::path::Path;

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
pub(crate) fn end_time(results: &[CaseResult]) -> f64 {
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
