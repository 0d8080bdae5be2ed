//! `lugre-perf`: the performance tools of the LuGre servo FMUs (`--help` lists the commands and
//! their options). Kept out of the product CLI because they compile C and run Python.

use clap::{Parser, Subcommand};
use fmu_controller::params::ControlCase;
use lugre_perf::{compare, hil};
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
    /// Time the plant's doStep (FMU, plain Rust, hand-written C RODAS4, C first-order scheme,
    /// PythonFMU + fmpy) and the paper's scenario (FMUs vs scipy on the continuous loop); print
    /// the tables and write target/bench/compare.md.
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
        } => hil::run(hil::Options {
            period,
            seconds,
            case,
            spin: Duration::from_secs_f64(spin_us * 1e-6),
        }),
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
