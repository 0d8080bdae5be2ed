//! `lugre-servo`: package the FMUs and run them (`--help` lists the commands and their options).

use clap::{Parser, Subcommand};
use fmu_controller::params::ControlCase;
use lugre_servo::master::{fmu_log, open_loop, profiles::Profile};
use lugre_servo::{continuous, package, paper, soak, study};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "lugre-servo",
    version,
    about = "LuGre servo plant and adaptive controller as FMI 2.0 and 3.0 FMUs: package them, \
             co-simulate the paper's scenario, sweep its readings, run the samples of a study, \
             soak them for memory checks",
    after_help = "Outputs go to target/... of the current directory unless --out says otherwise \
                  (each command's --help names its folder). The commands that build the FMUs \
                  (package, paper, sweep, cross-masters) build them from the lugre-servo \
                  checkout the current directory is in, or the one --workspace names."
)]
struct Cli {
    /// The lugre-servo checkout to build the FMUs from [default: the one the current directory
    /// is in].
    #[arg(long, global = true, value_name = "DIR")]
    workspace: Option<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build both FMU cdylibs and write <out>/<modelIdentifier>.fmu and the SSP of the loop.
    Package {
        /// Output folder [default: target/fmu in the current directory].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Step the packaged plant FMU alone under a force profile and write every output as CSV.
    OpenLoop {
        #[arg(long, value_enum, default_value = "sine")]
        profile: Profile,
        /// Communication step [s].
        #[arg(long, default_value_t = 1e-3)]
        h: f64,
        /// End time [s].
        #[arg(long, default_value_t = 6.0)]
        t_end: f64,
        /// The plant FMU [default: target/fmu/LuGreMover.fmu in the current directory].
        #[arg(long)]
        fmu: Option<PathBuf>,
        /// CSV file [default: standard output].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Package both FMUs, co-simulate the paper's scenario (30 s), integrate the continuous loop
    /// for comparison; write CSV tables, Figs 5-12 (PNG) and report.md.
    Paper {
        /// Output folder [default: target/paper in the current directory; the FMUs are packaged
        /// into target/fmu there].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Communication step [s].
        #[arg(long, default_value_t = 1e-3)]
        h: f64,
        /// Cases to run, by number or Roman numeral (e.g. 1,2,5 or IV,V) [default: all].
        #[arg(long, value_delimiter = ',', value_parser = parse_case)]
        cases: Vec<ControlCase>,
    },
    /// Integrate the closed loop as one continuous system (the plant's and the controller's
    /// equations, no FMU: what the model-exchange checks compare with) and write t, x, v, z and
    /// the controller's states by name as CSV.
    Continuous {
        /// The case, by number or Roman numeral.
        #[arg(long, default_value = "5", value_parser = parse_case)]
        case: ControlCase,
        /// Sampling interval [s].
        #[arg(long, default_value_t = 1e-2)]
        h: f64,
        /// End time [s].
        #[arg(long, default_value_t = 3.0)]
        t_end: f64,
        /// Time of the first load step [s] [default: the plant's].
        #[arg(long)]
        load1_time: Option<f64>,
        /// Time of the second load step [s] [default: the plant's].
        #[arg(long)]
        load2_time: Option<f64>,
        /// End of case VI's calibration window [s] [default: the controller's].
        #[arg(long)]
        cal_t: Option<f64>,
        /// Relative tolerance of the DOPRI5 integration.
        #[arg(long, default_value = "1e-10")]
        rtol: f64,
        /// CSV file [default: standard output].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Co-simulate every case for variations of the paper's ambiguous choices (observer gain k,
    /// initial estimates, regressor, z_m, measurement hold, step h).
    Sweep {
        /// Output folder [default: target/sweep in the current directory; the FMUs are packaged
        /// into target/fmu there].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads.
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u16).range(1..))]
        threads: u16,
    },
    /// Run the samples of a study (JSON lines, one sample a line: see docs/studies.md) from the
    /// packaged FMUs and write one row of figures per sample as JSON lines, as each finishes. The
    /// study driver (`scripts/study.sh`) calls it; it does not package the FMUs.
    StudyRun {
        /// Samples file [default: standard input].
        #[arg(long)]
        input: Option<PathBuf>,
        /// Folder of the packaged FMUs [default: target/fmu in the current directory].
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
        /// Worker threads [default: every core].
        #[arg(long)]
        threads: Option<std::num::NonZeroUsize>,
        /// Only set every sample up in both FMUs (no step): one line per refused sample.
        #[arg(long)]
        check: bool,
    },
    /// Cross-build the platform master (platform-master/) for every cross platform whose
    /// toolchain is here, as the FMU binaries are built, and copy each to
    /// <out>/<platform>/platform-master[.exe] (scripts/platforms.sh runs them).
    CrossMasters {
        /// Output folder [default: target/platforms/bin in the current directory].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Memory soak of the packaged FMUs (scripts/valgrind.sh runs it under valgrind): the case V
    /// co-simulation, then instance cycles of each FMU with the binary kept loaded and with it
    /// loaded and unloaded each cycle; fails if the resident set grows.
    Soak {
        /// Folder of the packaged FMUs [default: target/fmu in the current directory].
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
        /// Length of the co-simulation [s].
        #[arg(long, default_value_t = 30.0)]
        t_end: f64,
        /// Instance cycles per FMU with the binary kept loaded.
        #[arg(long, default_value_t = 10_000)]
        cycles: usize,
        /// Instance cycles per FMU that load and unload the binary.
        #[arg(long, default_value_t = 1_000)]
        load_cycles: usize,
        /// Allowed RSS growth [KiB]; 0 reports without judging.
        #[arg(long, default_value_t = 1024)]
        rss_limit_kib: u64,
    },
}

fn parse_case(s: &str) -> Result<ControlCase, String> {
    s.trim().parse()
}

fn write_or_print(out: Option<PathBuf>, text: &str) -> Result<(), String> {
    match out {
        Some(path) => {
            std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
        }
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

fn package_into_default() -> Result<PathBuf, String> {
    let fmu_dir = package::default_fmu_dir();
    eprintln!("packaging the FMUs into {}", fmu_dir.display());
    package::package_all(&fmu_dir)?;
    Ok(fmu_dir)
}

fn run(command: Command) -> Result<(), String> {
    match command {
        Command::Package { out } => {
            let dir = out.unwrap_or_else(package::default_fmu_dir);
            for path in package::package_all(&dir)? {
                println!("wrote {}", path.display());
            }
        }
        Command::OpenLoop {
            profile,
            h,
            t_end,
            fmu,
            out,
        } => {
            let fmu = fmu.unwrap_or_else(|| package::default_fmu_path(&package::PLANT));
            write_or_print(out, &open_loop::run(&fmu, profile, h, t_end)?)?;
        }
        Command::Paper { out, h, cases } => {
            let dir = out.unwrap_or_else(|| PathBuf::from("target/paper"));
            let cases = if cases.is_empty() {
                ControlCase::ALL.to_vec()
            } else {
                cases
            };
            let fmu_dir = package_into_default()?;
            eprintln!("co-simulating {} case(s), 30 s at h = {h} s", cases.len());
            let results = paper::run(&fmu_dir, &cases, h)?;
            for f in paper::write_all(&dir, &results, h)? {
                println!("wrote {}", f.display());
            }
        }
        Command::Continuous {
            case,
            h,
            t_end,
            load1_time,
            load2_time,
            cal_t,
            rtol,
            out,
        } => {
            let scenario = continuous::table::Scenario {
                case,
                h,
                t_end,
                load_times: [load1_time, load2_time],
                cal_t,
                rtol,
            };
            write_or_print(out, &continuous::table::csv(&scenario)?)?;
        }
        Command::Sweep { out, threads } => {
            let dir = out.unwrap_or_else(|| PathBuf::from("target/sweep"));
            let fmu_dir = package_into_default()?;
            for f in paper::sweep::run_and_write(&fmu_dir, &dir, usize::from(threads))? {
                println!("wrote {}", f.display());
            }
        }
        Command::StudyRun {
            input,
            fmu_dir,
            threads,
            check,
        } => {
            let fmu_dir = fmu_dir.unwrap_or_else(package::default_fmu_dir);
            let threads = threads
                .or_else(|| std::thread::available_parallelism().ok())
                .map_or(1, usize::from);
            let input: Box<dyn std::io::BufRead> = match input {
                Some(path) => Box::new(std::io::BufReader::new(
                    std::fs::File::open(&path).map_err(|e| format!("{}: {e}", path.display()))?,
                )),
                None => Box::new(std::io::stdin().lock()),
            };
            let stdout = std::io::stdout();
            if check {
                study::check_stream(input, stdout, &fmu_dir, threads)?;
            } else {
                study::run_stream(input, stdout, &fmu_dir, threads)?;
            }
        }
        Command::CrossMasters { out } => {
            let out = out.unwrap_or_else(|| PathBuf::from("target/platforms/bin"));
            let (platforms, left_out) = package::cross_platforms()?;
            for (p, why) in left_out {
                eprintln!("cross-masters: left out {}: {why}", p.name());
            }
            for p in platforms {
                println!("wrote {}", package::cross::build_master(p, &out)?.display());
            }
        }
        Command::Soak {
            fmu_dir,
            t_end,
            cycles,
            load_cycles,
            rss_limit_kib,
        } => {
            let options = soak::Options {
                fmu_dir: fmu_dir.unwrap_or_else(package::default_fmu_dir),
                t_end,
                cycles,
                load_cycles,
                rss_limit_kib,
            };
            if !soak::run(&options)? {
                return Err("soak: the resident set grew beyond the limit".into());
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    fmu_log::init();
    let chosen = cli
        .workspace
        .as_deref()
        .map_or(Ok(()), package::choose_workspace);
    match chosen.and_then(|()| run(cli.command)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
