//! The paper's scenario co-simulated from the two .fmu archives, loading included, by the one
//! Gauss-Seidel master (`lugre_servo::master::run`) over two ways of reaching the FMUs: their raw
//! C ABI ([`raw_c_abi`]) and the `fmi` importer the `paper` command uses ([`fmi_importer`]).

use crate::ffi::FmuLibrary;
use fmu_controller::params::ControlCase;
use fmu_controller::variables::ControllerVar as C;
use lugre_servo::master::closed_loop::{self, Setup};
use lugre_servo::master::importer::Fmu;
use lugre_servo::master::{self, Slave, steps};
use lugre_servo::package;
use std::path::Path;
use std::time::{Duration, Instant};

/// The controller's Integer parameters for `case`, as the raw instance takes them.
pub fn controller_integers(case: ControlCase) -> [(u32, i32); 1] {
    [(C::Case.vr(), case.index() as i32)]
}

/// Both packaged FMUs imported from `fmu_dir` for the raw C ABI.
pub fn load_raw(fmu_dir: &Path) -> Result<(FmuLibrary, FmuLibrary), String> {
    Ok((
        FmuLibrary::load(&fmu_dir.join(package::PLANT.archive_name()))?,
        FmuLibrary::load(&fmu_dir.join(package::CONTROLLER.archive_name()))?,
    ))
}

/// x(t_k) for k = 0..=n of each case, and the wall time spent in the master's loops alone
/// (what the models' steps and the exchanges cost, without loading, instantiating or
/// initializing).
pub struct TimedTraces {
    pub xs: Vec<Vec<f64>>,
    pub stepping: Duration,
}

/// One case run by the master: x(t_k) for k = 0..=n, and the wall time of the master's loop
/// alone.
pub fn timed_run(
    plant: &mut impl Slave,
    controller: &mut impl Slave,
    h: f64,
    n: usize,
) -> Result<(Vec<f64>, Duration), String> {
    let mut xs = Vec::with_capacity(n + 1);
    let start = Instant::now();
    master::run(plant, controller, h, n, |_, _, _, _, exchanged| {
        xs.push(exchanged.x);
        Ok(())
    })?;
    Ok((xs, start.elapsed()))
}

/// Through the raw C ABI: both archives imported and their libraries loaded, then for each case
/// a fresh instance pair run by the master.
pub fn raw_c_abi(
    fmu_dir: &Path,
    cases: &[ControlCase],
    h: f64,
    t_end: f64,
) -> Result<TimedTraces, String> {
    let (plant_lib, ctrl_lib) = load_raw(fmu_dir)?;
    let n = steps(h, t_end)?;
    let mut stepping = Duration::ZERO;
    let xs = cases
        .iter()
        .map(|&case| {
            let mut plant = plant_lib.instantiate("plant")?;
            let mut ctrl = ctrl_lib.instantiate("controller")?;
            plant.initialize(&[], &[])?;
            ctrl.initialize(&[], &controller_integers(case))?;
            let (xs, took) =
                timed_run(&mut plant, &mut ctrl, h, n).map_err(|e| format!("case {case}: {e}"))?;
            stepping += took;
            Ok(xs)
        })
        .collect::<Result<_, String>>()?;
    Ok(TimedTraces { xs, stepping })
}

/// As the `paper` command runs it, on one thread: both archives imported, then every case
/// co-simulated by `lugre_servo::master::closed_loop`.
pub fn fmi_importer(
    fmu_dir: &Path,
    cases: &[ControlCase],
    h: f64,
    t_end: f64,
) -> Result<Vec<closed_loop::Trace>, String> {
    let plant = Fmu::load(&fmu_dir.join(package::PLANT.archive_name()))?;
    let controller = Fmu::load(&fmu_dir.join(package::CONTROLLER.archive_name()))?;
    cases
        .iter()
        .map(|&case| {
            let setup = Setup {
                t_end,
                ..Setup::paper(case, h)
            };
            closed_loop::cosimulate(&plant, &controller, &setup, &mut |_| {})
        })
        .collect()
}
