//! What every part of one harness run shares: its options and sizes, its folders, the C plant
//! libraries, and the recorded thrust every plant is driven by.

use super::c_plant::{COpt, build_c_library};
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

/// What every part of one harness run shares: its length, folders and the C plant libraries.
pub(super) struct Harness {
    pub(super) opts: Options,
    /// Communication step [s].
    pub(super) h: f64,
    pub(super) t_end: f64,
    /// Timing rounds of the plant steppers: a round of the four RODAS4 steppers is about 65 ms,
    /// so a few of them caught by the shared machine's stalls must not move the median.
    pub(super) repeats: usize,
    /// target/bench: the C library, the Python FMU, the files exchanged with Python, the report.
    pub(super) bench_dir: PathBuf,
    pub(super) fmu_dir: PathBuf,
    /// The C plant at -O2 (the reference of target (1) since the first run).
    pub(super) c_lib: CPlantLibrary,
    /// The same C at -O3.
    pub(super) c_lib_o3: CPlantLibrary,
    pub(super) plant_params: PlantParams,
}

impl Harness {
    /// Packages the FMUs and compiles and loads the C plant.
    pub(super) fn prepare(opts: Options) -> Result<Harness, String> {
        let bench_dir = package::target_dir()?.join("bench");
        let fmu_dir = package::default_fmu_dir();
        eprintln!(
            "bench-compare: packaging the FMUs into {}",
            fmu_dir.display()
        );
        package::package_all(&fmu_dir)?;
        eprintln!("bench-compare: compiling perf/c/lugre_plant.c at -O2 and -O3");
        let load = |opt| {
            let path = build_c_library(&bench_dir, opt)?;
            let lib = CPlantLibrary::load(&path)?;
            // The mapping stays valid; one library file per run would pile up.
            let _ = std::fs::remove_file(&path);
            Ok::<_, String>(lib)
        };
        let (c_lib, c_lib_o3) = (load(COpt::O2)?, load(COpt::O3)?);
        Ok(Harness {
            opts,
            h: 1e-3,
            t_end: if opts.short { 3.0 } else { 30.0 },
            repeats: if opts.short { 3 } else { 31 },
            bench_dir,
            fmu_dir,
            c_lib,
            c_lib_o3,
            plant_params: PlantParams::default(),
        })
    }

    /// Communication steps of one run.
    pub(super) fn steps(&self) -> usize {
        (self.t_end / self.h).round() as usize
    }

    /// The paper's cases of the scenario table (those scipy's loop also has).
    pub(super) fn cases(&self) -> Vec<ControlCase> {
        if self.opts.short {
            vec![ControlCase::MassEstimator]
        } else {
            ControlCase::PAPER.to_vec()
        }
    }

    /// The same with case VI (beyond the paper), which only the FMUs run.
    pub(super) fn cases_with_vi(&self) -> Vec<ControlCase> {
        let mut cases = self.cases();
        cases.push(ControlCase::MassFrictionEstimator);
        cases
    }
}

/// The thrust of the paper's case V loop, recorded once in plain Rust: every plant is driven by
/// it, open loop.
pub(super) struct Thrust {
    pub(super) us: Vec<f64>,
    /// Mean integrator substeps per step of the plain-Rust plant in that loop.
    pub(super) rust_substeps: f64,
    /// x(t_{k+1}) of the open-loop plant under `us`, integrated tightly.
    pub(super) x_ref: Vec<f64>,
}

impl Thrust {
    pub(super) fn record(harness: &Harness) -> Result<Thrust, String> {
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
