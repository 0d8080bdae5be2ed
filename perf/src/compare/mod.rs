//! `lugre-perf bench-compare [--short]`: the comparison harness. On this machine, in one run:
//!
//! 1. the plant's doStep at h = 1 ms under the thrust the paper's case V loop applies, for
//!    (a) the packaged LuGreMover FMU through its C ABI, (a') the same plant in plain Rust (the
//!    FMI layer's share), (b) the hand-written C RODAS4 of `perf/c/` (the project's own scheme),
//!    (b') a first-order scheme in C (exact exponential update of the bristle state for frozen
//!    v, semi-implicit update of v and x, n equal substeps) with as many substeps as it needs
//!    to reach 1e-6 m, all stepped by the same Rust driver loop, and (c) the plant exported with
//!    PythonFMU (`perf/pythonfmu/`), stepped by fmpy; accuracy against a tight DOPRI5
//!    integration of the same open-loop problem ([`plant_rows`]);
//! 2. the paper's scenario (5 cases, 30 s, h = 1 ms) co-simulated from both .fmu archives,
//!    loading included, against (d) scipy's solve_ivp on the continuous closed loop
//!    (`perf/python/scipy_loop.py`); accuracy of both against the project's continuous
//!    reference (`lugre_servo::continuous`, rtol 1e-10) ([`scenario_rows`]).
//!
//! `--short` (CI) runs 3 s instead of 30 s, case V only for the scenario, fewer repeats.

mod c_plant;
mod plant_rows;
mod python;
mod report;
mod scenario_rows;

pub use c_plant::build_c_library;

use crate::ffi::CPlantLibrary;
use crate::plain_loop;
use fmu_controller::params::ControlCase;
use fmu_plant::model::PlantParams;
use lugre_servo::package;
use std::path::PathBuf;

/// Accuracy that target 2 compares costs at [m].
pub const ACCURACY_TARGET: f64 = 1e-6;

#[derive(Clone, Copy, Debug)]
pub struct Options {
    pub short: bool,
}

/// What every part of one harness run shares: its length, folders and the C plant library.
struct Harness {
    opts: Options,
    /// Communication step [s].
    h: f64,
    t_end: f64,
    /// Timing rounds of the plant steppers.
    repeats: usize,
    /// target/bench: the C library, the Python FMU, the files exchanged with Python, the report.
    bench_dir: PathBuf,
    fmu_dir: PathBuf,
    c_lib: CPlantLibrary,
    plant_params: PlantParams,
}

impl Harness {
    /// Packages the FMUs and compiles and loads the C plant.
    fn prepare(opts: Options) -> Result<Harness, String> {
        let bench_dir = package::target_dir().join("bench");
        let fmu_dir = package::default_fmu_dir();
        eprintln!(
            "bench-compare: packaging the FMUs into {}",
            fmu_dir.display()
        );
        package::package_all(&fmu_dir)?;
        eprintln!("bench-compare: compiling perf/c/lugre_plant.c");
        let c_path = build_c_library(&bench_dir)?;
        let c_lib = CPlantLibrary::load(&c_path)?;
        // The mapping stays valid; one library file per run would pile up.
        let _ = std::fs::remove_file(&c_path);
        Ok(Harness {
            opts,
            h: 1e-3,
            t_end: if opts.short { 3.0 } else { 30.0 },
            repeats: if opts.short { 3 } else { 9 },
            bench_dir,
            fmu_dir,
            c_lib,
            plant_params: PlantParams::default(),
        })
    }

    /// Communication steps of one run.
    fn steps(&self) -> usize {
        (self.t_end / self.h).round() as usize
    }

    /// The cases of the scenario table.
    fn cases(&self) -> Vec<ControlCase> {
        if self.opts.short {
            vec![ControlCase::MassEstimator]
        } else {
            ControlCase::ALL.to_vec()
        }
    }
}

/// The thrust of the paper's case V loop, recorded once in plain Rust: every plant is driven by
/// it, open loop.
struct Thrust {
    us: Vec<f64>,
    /// Mean integrator substeps per step of the plain-Rust plant in that loop.
    rust_substeps: f64,
    /// x(t_{k+1}) of the open-loop plant under `us`, integrated tightly.
    x_ref: Vec<f64>,
}

impl Thrust {
    fn record(harness: &Harness) -> Result<Thrust, String> {
        let recorded =
            plain_loop::plain_loop(ControlCase::MassEstimator, harness.h, harness.t_end)?;
        let us: Vec<f64> = recorded.iter().map(|s| s.u).collect();
        let rust_substeps = recorded
            .iter()
            .map(|s| f64::from(s.plant_substeps))
            .sum::<f64>()
            / us.len() as f64;
        eprintln!(
            "bench-compare: tight reference of the open-loop plant ({} steps)",
            us.len()
        );
        let x_ref = crate::driver::tight_plant_reference(&harness.plant_params, harness.h, &us)?;
        Ok(Thrust {
            us,
            rust_substeps,
            x_ref,
        })
    }
}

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
