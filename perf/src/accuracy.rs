//! `lugre-perf fixed-accuracy`: what fixed-cost stepping costs in accuracy. The paper's scenario
//! (six cases, 30 s) co-simulated from the packaged FMUs, both in the same stepping mode, at
//! h = 1 ms and 100 us, against the continuous loop (`lugre_servo::continuous`, DOPRI5 at rtol
//! 1e-10) sampled at the same points: IRMS over 30 s, max |x - x_cont|, M_hat at 30 s.

use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_plant::model::PlantParams;
use lugre_servo::continuous;
use lugre_servo::master::closed_loop::{self, Setup, Summary};
use lugre_servo::master::importer::{Fmu, Value};
use lugre_servo::package;
use std::fmt::Write as _;

/// Integer parameters by value reference, as the raw C-ABI instance takes them.
pub type Integers = Vec<(u32, i32)>;

/// A stepping mode of both FMUs, as their parameters `solver` and `fixed_substeps` set it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Adaptive,
    Fixed(u32),
}

impl Mode {
    pub fn name(self) -> String {
        match self {
            Mode::Adaptive => "adaptive".into(),
            Mode::Fixed(n) => format!("fixed, N = {n}"),
        }
    }

    /// The parameters that select the mode, as the `fmi` importer sets them (`solver` is an
    /// enumeration: 1 adaptive, 2 fixed).
    pub fn parameters(self) -> Vec<(String, Value)> {
        match self {
            Mode::Adaptive => Vec::new(),
            Mode::Fixed(n) => vec![
                ("solver".into(), Value::Integer(2)),
                ("fixed_substeps".into(), Value::Integer(n as i32)),
            ],
        }
    }

    /// The same as integer parameters by value reference of each FMU, for the raw C ABI:
    /// (plant, controller).
    pub fn integers(self) -> (Integers, Integers) {
        use fmu_controller::variables::ControllerVar as C;
        use fmu_plant::variables::PlantVar as P;
        match self {
            Mode::Adaptive => (Vec::new(), Vec::new()),
            Mode::Fixed(n) => (
                vec![(P::Solver.vr(), 2), (P::FixedSubsteps.vr(), n as i32)],
                vec![(C::Solver.vr(), 2), (C::FixedSubsteps.vr(), n as i32)],
            ),
        }
    }
}

/// The modes of the table: the default and N = 1, 2, 4.
pub const MODES: [Mode; 4] = [
    Mode::Adaptive,
    Mode::Fixed(1),
    Mode::Fixed(2),
    Mode::Fixed(4),
];

/// One cell of the table.
struct Row {
    irms30: f64,
    max_dx: f64,
    m_hat30: f64,
}

/// The continuous loop of `case` sampled at k h: x(t_k).
fn continuous_x(case: ControlCase, h: f64) -> Result<Vec<f64>, String> {
    let cp = ControllerParams {
        case,
        ..Default::default()
    };
    let rows = continuous::integrate(&PlantParams::default(), &cp, h, 30.0, 1e-10)?;
    Ok(rows.into_iter().map(|r| r[0]).collect())
}

fn run_mode(
    plant: &Fmu,
    controller: &Fmu,
    case: ControlCase,
    h: f64,
    mode: Mode,
    x_cont: &[f64],
) -> Result<Row, String> {
    let mut setup = Setup::paper(case, h);
    setup.plant.extend(mode.parameters());
    setup.controller.extend(mode.parameters());
    let trace = closed_loop::cosimulate(plant, controller, &setup, &mut |_| {})?;
    let summary = Summary::of(&trace);
    let max_dx = trace
        .column("x")
        .zip(x_cont)
        .map(|(x, xc)| (x - xc).abs())
        .fold(0.0, f64::max);
    let m_hat30 = trace.column("M_hat").last().unwrap_or(f64::NAN);
    Ok(Row {
        irms30: summary.irms30,
        max_dx,
        m_hat30,
    })
}

/// The accuracy table as markdown (also written to target/bench/fixed-accuracy.md).
pub fn run() -> Result<String, String> {
    let fmu_dir = package::default_fmu_dir();
    eprintln!(
        "fixed-accuracy: packaging the FMUs into {}",
        fmu_dir.display()
    );
    package::package_all(&fmu_dir)?;
    let plant = Fmu::load(&fmu_dir.join(package::PLANT.archive_name()))?;
    let controller = Fmu::load(&fmu_dir.join(package::CONTROLLER.archive_name()))?;
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "Both FMUs in the same mode; x_cont: the continuous loop (DOPRI5, rtol 1e-10) at the \
         same points. Each cell: IRMS30 [m] / max |x - x_cont| [m] / M_hat(30 s) [kg].\n"
    );
    for h in [1e-3, 1e-4] {
        let _ = write!(w, "| h = {} us | ", h * 1e6);
        let _ = writeln!(w, "{} |", MODES.map(|m| m.name()).join(" | "));
        let _ = writeln!(w, "|---|{}", "---|".repeat(MODES.len()));
        for case in ControlCase::ALL {
            eprintln!("fixed-accuracy: h = {h}, case {}", case.roman());
            let x_cont = continuous_x(case, h)?;
            let _ = write!(w, "| {} |", case.roman());
            for mode in MODES {
                let r = run_mode(&plant, &controller, case, h, mode, &x_cont)
                    .map_err(|e| format!("case {case}, h = {h}, {}: {e}", mode.name()))?;
                let _ = write!(
                    w,
                    " {:.6} / {:.2e} / {:.4} |",
                    r.irms30, r.max_dx, r.m_hat30
                );
            }
            let _ = writeln!(w);
        }
        let _ = writeln!(w);
    }
    let dir = package::target_dir()?.join("bench");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join("fixed-accuracy.md");
    std::fs::write(&path, &s).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("fixed-accuracy: written to {}", path.display());
    Ok(s)
}
