//! `lugre-perf`: the performance tools of the LuGre servo FMUs (`--help` lists the commands and
//! their options). Kept out of the product CLI because they compile C and run Python.

use clap::{Parser, Subcommand};
use fmu_controller::params::ControlCase;
use lugre_perf::accuracy::Mode;
use lugre_perf::driver::Profiled;
use lugre_perf::{accuracy, compare, hil};
use lugre_servo::master::fmu_log;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "lugre-perf",
    version,
    about = "Performance of the LuGre servo FMUs: the comparison harness against C, PythonFMU and \
             scipy, and real-time (HIL) stepping. Figures only: nothing fails for being slow."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Time the plant's doStep (FMU, plain Rust, hand-written C RODAS4 at -O2 and at -O3, C
    /// first-order scheme, PythonFMU + fmpy) and the paper's scenario (FMUs vs scipy on the
    /// continuous loop); print the tables and write target/bench/compare.md.
    BenchCompare {
        /// 3 s instead of 30 s, case V only for the scenario, fewer repeats (for CI); writes
        /// target/bench/compare-short.md.
        #[arg(long)]
        short: bool,
    },
    /// Step the closed loop against the wall clock at a fixed period: doStep latency
    /// distribution, deadline misses, and the worst substeps over the paper's scenario.
    #[command(allow_negative_numbers = true)]
    Hil {
        /// Communication step and wall-clock period [s].
        #[arg(long, default_value_t = 1e-3)]
        period: f64,
        /// Simulated (= wall-clock) time [s].
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
        /// Control case, by number or Roman numeral (1-5 or I-V).
        #[arg(long, default_value = "5", value_parser = parse_case)]
        case: ControlCase,
        /// How long before each release the loop stops sleeping and spins [us].
        #[arg(long, default_value_t = 200.0, value_parser = parse_spin_us)]
        spin_us: f64,
        /// Stepping of both FMUs in the real-time loop: adaptive (default) or fixed.
        #[arg(long, default_value = "adaptive", value_parser = ["adaptive", "fixed"])]
        solver: String,
        /// RODAS4 steps per doStep with --solver fixed.
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=1000))]
        fixed_substeps: u32,
        /// Repeats of the whole scenario per mode for the work distribution (the least time of
        /// each step over the repeats is its work outside the machine's stalls; with 3 a stall
        /// on a shared machine still lands on the same step of every run now and then).
        #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=20))]
        repeats: u32,
    },
    /// The accuracy of fixed-cost stepping: the paper's six cases at h = 1 ms and 100 us, both
    /// FMUs adaptive or fixed with N = 1, 2, 4 steps per doStep, against the continuous loop;
    /// print the table and write target/bench/fixed-accuracy.md.
    FixedAccuracy,
    /// Drive one plant implementation over case V's recorded thrust at h = 1 ms and print the
    /// time per doStep: a workload for profilers (valgrind --tool=callgrind counts instructions,
    /// so the FMI layer's share is the difference of the `fmu` and `rust` runs).
    DrivePlant {
        /// fmu (the packaged FMU through its C ABI), rust (plain Rust, no FMI layer), c (the
        /// hand-written C RODAS4 of perf/c, compiled first at -O2) or c-o3 (the same at -O3).
        #[arg(long, value_parser = ["fmu", "rust", "c", "c-o3"])]
        implementation: String,
        /// Simulated time [s].
        #[arg(long, default_value_t = 3.0)]
        seconds: f64,
    },
}

fn parse_case(s: &str) -> Result<ControlCase, String> {
    s.trim().parse()
}

fn parse_spin_us(s: &str) -> Result<f64, String> {
    let us: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if (0.0..=1e6).contains(&us) {
        Ok(us)
    } else {
        Err(format!("{us}: must be in [0, 1e6]"))
    }
}

fn run(command: Command) -> Result<String, String> {
    match command {
        Command::BenchCompare { short } => compare::run(compare::Options { short }),
        Command::Hil {
            period,
            seconds,
            case,
            spin_us,
            solver,
            fixed_substeps,
            repeats,
        } => hil::run(hil::Options {
            period,
            seconds,
            case,
            spin: Duration::from_secs_f64(spin_us * 1e-6),
            mode: if solver == "fixed" {
                Mode::Fixed(fixed_substeps)
            } else {
                Mode::Adaptive
            },
            repeats: repeats as usize,
        }),
        Command::FixedAccuracy => accuracy::run(),
        Command::DrivePlant {
            implementation,
            seconds,
        } => {
            let profiled = match implementation.as_str() {
                "fmu" => Profiled::Fmu,
                "rust" => Profiled::Rust,
                c => Profiled::C(compare::build_c_library(
                    &lugre_servo::package::target_dir()?.join("bench"),
                    if c == "c-o3" {
                        compare::COpt::O3
                    } else {
                        compare::COpt::O2
                    },
                )?),
            };
            lugre_perf::driver::drive_for_profile(profiled, seconds)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    fmu_log::init();
    match run(cli.command) {
        Ok(report) => {
            print!("{report}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
