//! `lugre-perf bench-compare [--short]`: the comparison harness. On this machine, in one run:
//!
//! 1. the plant's doStep at h = 1 ms under the thrust the paper's case V loop applies, for
//!    (a) the packaged LuGreMover FMU through its C ABI, (a') the same plant in plain Rust (the
//!    FMI layer's share), (b) the hand-written C RODAS4 of `perf/c/` (the project's own scheme)
//!    compiled at -O2, (b, -O3) the same C at -O3, (b') a first-order scheme in C (exact
//!    exponential update of the bristle state for frozen v, semi-implicit update of v and x, n
//!    equal substeps) with as many substeps as it needs to reach 1e-6 m, all stepped by the same Rust driver loop, and (c) the plant exported with
//!    PythonFMU (`perf/pythonfmu/`), stepped by fmpy; accuracy against a tight DOPRI5
//!    integration of the same open-loop problem ([`plant_rows`]);
//! 2. the paper's scenario (5 cases, 30 s, h = 1 ms) co-simulated from both .fmu archives,
//!    loading included, against (d) scipy's solve_ivp on the continuous closed loop
//!    (`perf/python/scipy_loop.py`); accuracy of both against the project's continuous
//!    reference (`lugre_servo::continuous`, rtol 1e-10) ([`scenario_rows`]).
//!
//! `--short` (CI) runs 3 s instead of 30 s, case V only for the scenario, fewer repeats.

mod c_plant;
mod harness;
mod plant_rows;
mod python;
mod report;
mod rows;
mod scenario_rows;

pub use c_plant::{COpt, build_c_library};

pub use harness::{ACCURACY_TARGET, Options};
use harness::{Harness, Thrust};

/// Runs the harness; the tables, also written to target/bench/compare.md (compare-short.md with
/// `--short`).
pub fn run(opts: Options) -> Result<String, String> {
    let harness = Harness::prepare(opts)?;
    let thrust = Thrust::record(&harness)?;
    let mut notes = Vec::new();
    let plant = plant_rows::measure(&harness, &thrust)?;
    let mut rows = plant.rows;
    match python::pythonfmu_row(&harness, &thrust) {
        Ok(row) => rows.push(row),
        Err(e) => notes.push(format!("(c) PythonFMU + fmpy: not run: {e}")),
    }
    let scenario = scenario_rows::measure(&harness, &mut notes)?;
    let text = report::render(&report::Report {
        plant: &rows,
        scenario: &scenario,
        notes: &notes,
        t_end: harness.t_end,
        n_cases: harness.cases().len(),
        n_first: plant.first_order_substeps,
        n_steps: harness.steps(),
    });
    let out = harness.bench_dir.join(if opts.short {
        "compare-short.md"
    } else {
        "compare.md"
    });
    std::fs::write(&out, &text).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    eprintln!("bench-compare: wrote {}", out.display());
    Ok(text)
}
