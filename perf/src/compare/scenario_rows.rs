//! The scenario table: the paper's closed loop co-simulated from the .fmu archives, loading
//! included, by the raw C ABI master and by the `fmi` importer master, then scipy's solve_ivp on
//! the continuous loop over a ladder of methods and tolerances; accuracy of each against the
//! project's continuous reference.

use super::harness::Harness;
use super::python;
use super::rows::ScenarioRow;
use crate::driver::{max_abs_diff, median};
use crate::scenario::{self, TimedTraces};
use fmu_controller::params::{ControlCase, ControllerParams};
use lugre_servo::continuous;
use std::time::Instant;

/// x(t_k) of the continuous loop of each case (DOPRI5, rtol 1e-10).
fn continuous_reference(harness: &Harness, cases: &[ControlCase]) -> Result<Vec<Vec<f64>>, String> {
    eprintln!(
        "bench-compare: continuous reference, {} case(s) x {} s",
        cases.len(),
        harness.t_end
    );
    cases
        .iter()
        .map(|&case| {
            let controller = ControllerParams {
                case,
                ..Default::default()
            };
            let ys = continuous::integrate(
                &harness.plant_params,
                &controller,
                harness.h,
                harness.t_end,
                1e-10,
            )?;
            Ok(ys.iter().map(|y| y[0]).collect())
        })
        .collect()
}

/// A co-simulation to time, and the continuous reference its x traces are compared with.
type Timed<'a> = (
    &'a [Vec<f64>],
    Box<dyn FnMut() -> Result<TimedTraces, String> + 'a>,
);

/// Runs each co-simulation `repeats` times, interleaved (one of each per round, so that a
/// machine whose speed drifts over the minutes of the run weighs on all of them alike); per
/// co-simulation the median wall time of the whole call and of its stepping alone, and the
/// largest deviation of its first run's x traces from its reference.
fn time_cosimulations(repeats: usize, runs: &mut [Timed<'_>]) -> Result<Vec<Timing>, String> {
    let mut secs = vec![Vec::with_capacity(repeats); runs.len()];
    let mut stepping = vec![Vec::with_capacity(repeats); runs.len()];
    let mut max_dx = vec![0.0f64; runs.len()];
    for r in 0..repeats {
        for (k, (x_cont, cosimulate)) in runs.iter_mut().enumerate() {
            let start = Instant::now();
            let run = cosimulate()?;
            secs[k].push(start.elapsed().as_secs_f64());
            stepping[k].push(run.stepping.as_secs_f64());
            if r == 0 {
                for (x, xc) in run.xs.iter().zip(x_cont.iter()) {
                    max_dx[k] = max_dx[k].max(max_abs_diff(x, xc));
                }
            }
        }
    }
    Ok((0..runs.len())
        .map(|k| Timing {
            seconds: median(&mut secs[k]),
            stepping: median(&mut stepping[k]),
            max_dx: max_dx[k],
        })
        .collect())
}

/// Medians of [`time_cosimulations`].
struct Timing {
    seconds: f64,
    stepping: f64,
    max_dx: f64,
}

/// scipy's methods and relative tolerances, coarse to fine.
fn scipy_ladder(short: bool) -> &'static [(&'static str, &'static str)] {
    if short {
        &[("LSODA", "1e-4"), ("LSODA", "1e-6")]
    } else {
        &[
            ("LSODA", "1e-3"),
            ("LSODA", "1e-4"),
            ("LSODA", "1e-5"),
            ("LSODA", "1e-6"),
            ("LSODA", "1e-8"),
            ("BDF", "1e-4"),
            ("BDF", "1e-6"),
            ("Radau", "1e-4"),
            ("Radau", "1e-6"),
        ]
    }
}

/// The first row: the raw C ABI master's loops alone (archives loaded, instances made and
/// initialized beforehand), what the closed-loop target weighs.
pub const STEPPING_RAW: &str = "(a) project FMUs, raw C ABI master (dlopen), stepping only (loading and initialization excluded)";
/// The same loops with the plain-Rust models: the target's denominator.
pub const STEPPING_PLAIN: &str =
    "(a') the same plant and controller in plain Rust, same master (no FMI layer), stepping only";

/// The rows, the raw C ABI master's first (the table's ratios are to it); a scipy run that
/// could not run becomes a note.
pub fn measure(harness: &Harness, notes: &mut Vec<String>) -> Result<Vec<ScenarioRow>, String> {
    let (h, t_end, fmu_dir) = (harness.h, harness.t_end, &harness.fmu_dir);
    let cases = harness.cases();
    let x_cont = continuous_reference(harness, &cases)?;
    eprintln!("bench-compare: co-simulating the scenario from the .fmu archives");
    let repeats = if harness.opts.short { 3 } else { 5 };
    let with_vi = harness.cases_with_vi();
    let x_cont_vi = continuous_reference(harness, &with_vi)?;
    let timings = time_cosimulations(
        repeats,
        &mut [
            (
                &x_cont,
                Box::new(|| {
                    let start = Instant::now();
                    let traces = scenario::fmi_importer(fmu_dir, &cases, h, t_end)?;
                    Ok(TimedTraces {
                        xs: traces.iter().map(|t| t.column("x").collect()).collect(),
                        // Not separated from loading in the `paper` command's path; the row
                        // shows the whole.
                        stepping: start.elapsed(),
                    })
                }),
            ),
            (
                &x_cont,
                Box::new(|| scenario::raw_c_abi(fmu_dir, &cases, h, t_end)),
            ),
            (
                &x_cont,
                Box::new(|| crate::plain_loop::plain_scenario(&cases, h, t_end)),
            ),
            (
                &x_cont_vi,
                Box::new(|| scenario::raw_c_abi(fmu_dir, &with_vi, h, t_end)),
            ),
        ],
    )?;
    let [importer, raw, plain, vi] = <[Timing; 4]>::try_from(timings)
        .map_err(|_| "four co-simulations were timed".to_string())?;
    let row = |name: &str, cases: usize, seconds: f64, max_dx: f64| ScenarioRow {
        name: name.into(),
        cases,
        seconds,
        max_dx,
    };
    let n = cases.len();
    let mut rows = vec![
        row(STEPPING_RAW, n, raw.stepping, raw.max_dx),
        row(STEPPING_PLAIN, n, plain.stepping, plain.max_dx),
        row(
            "(a) project FMUs, raw C ABI master (dlopen), loading included",
            n,
            raw.seconds,
            raw.max_dx,
        ),
        row(
            "(a) project FMUs, `fmi` importer master (paper command), loading included",
            n,
            importer.seconds,
            importer.max_dx,
        ),
        row(
            "(a') the same plant and controller in plain Rust, construction included",
            n,
            plain.seconds,
            plain.max_dx,
        ),
        row(
            "(a) project FMUs, raw C ABI master, with case VI, loading included",
            with_vi.len(),
            vi.seconds,
            vi.max_dx,
        ),
    ];
    let case_list = cases
        .iter()
        .map(|c| c.index().to_string())
        .collect::<Vec<_>>()
        .join(",");
    for &(method, rtol) in scipy_ladder(harness.opts.short) {
        eprintln!("bench-compare: scipy {method} rtol {rtol}");
        match python::scipy_row(harness, &case_list, method, rtol, &x_cont) {
            Ok(row) => rows.push(row),
            Err(e) => notes.push(format!("(d) scipy {method} rtol {rtol}: not run: {e}")),
        }
    }
    Ok(rows)
}
