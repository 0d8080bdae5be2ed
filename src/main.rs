//! `lugre-servo`: package the FMUs and run them.

use lugre_servo::{open_loop, package, profiles::Profile};
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage: lugre-servo <command> [options]

commands:
  package      build both FMU cdylibs and write <out>/<modelIdentifier>.fmu
               options: --out DIR (default target/fmu)
  open-loop    step the packaged plant FMU alone under a force profile, write CSV
               options: --profile ramp|sine|loaded (default sine), --h SECONDS (default 1e-3),
                        --t-end SECONDS (default 6), --fmu PATH (default target/fmu/LuGreMover.fmu),
                        --out FILE (default: standard output)
  paper        package both FMUs, co-simulate the paper's scenario (all five cases, 30 s),
               integrate the continuous loop for comparison, write CSV tables, Figs 5-12 (PNG)
               and report.md
               options: --out DIR (default target/paper), --h SECONDS (default 1e-3),
                        --cases LIST (default 1,2,3,4,5)
  sweep        co-simulate all five cases for variations of the paper's ambiguous choices
               (observer gain k, initial estimates, regressor, z_m, measurement hold, step h)
               options: --out DIR (default target/sweep), --threads N (default 2)
  bench-compare
               time the plant's doStep (FMU, plain Rust, hand-written C RODAS4, C first-order
               scheme, PythonFMU + fmpy) and the paper's scenario (FMUs vs scipy on the
               continuous loop); print the tables, write target/bench/compare.md
               options: --short (3 s, case V only, fewer repeats: for CI)
  hil          step the closed loop against the wall clock at a fixed period; doStep latency
               distribution, deadline misses, worst substeps over the paper's scenario
               options: --period SECONDS (default 1e-3), --seconds S (default 60),
                        --case N (default 5), --spin-us US (default 200)
  soak         memory soak of the packaged FMUs (scripts/valgrind.sh runs it under valgrind):
               the case V co-simulation, then instance cycles of each FMU with the binary kept
               loaded and with it loaded and unloaded each cycle; fails if the RSS grows
               options: --fmu-dir DIR (default target/fmu), --t-end S (default 30),
                        --cycles N (default 10000), --load-cycles N (default 1000),
                        --rss-limit-kib K (default 1024; 0: report only)";

/// `--name value` pairs after the command.
fn parse(args: &[String]) -> Result<(String, HashMap<String, String>), String> {
    let mut it = args.iter();
    let command = it.next().ok_or_else(|| USAGE.to_owned())?.clone();
    if command == "-h" || command == "--help" {
        return Ok(("help".into(), HashMap::new()));
    }
    let mut options = HashMap::new();
    while let Some(flag) = it.next() {
        let Some(name) = flag.strip_prefix("--") else {
            return Err(format!("unexpected argument '{flag}'\n{USAGE}"));
        };
        // The one option without a value.
        if name == "short" {
            options.insert(name.to_owned(), "true".to_owned());
            continue;
        }
        let value = it
            .next()
            .ok_or_else(|| format!("--{name} needs a value\n{USAGE}"))?;
        options.insert(name.to_owned(), value.clone());
    }
    Ok((command, options))
}

fn number(options: &HashMap<String, String>, name: &str, default: f64) -> Result<f64, String> {
    match options.get(name) {
        None => Ok(default),
        Some(s) => s
            .parse()
            .map_err(|_| format!("--{name}: '{s}' is not a number")),
    }
}

fn run(args: &[String]) -> Result<(), String> {
    let (command, options) = parse(args)?;
    let known: &[&str] = match command.as_str() {
        "help" => {
            println!("{USAGE}");
            return Ok(());
        }
        "package" => &["out"],
        "open-loop" => &["profile", "h", "t-end", "fmu", "out"],
        "paper" => &["out", "h", "cases"],
        "sweep" => &["out", "threads"],
        "bench-compare" => &["short"],
        "hil" => &["period", "seconds", "case", "spin-us"],
        "soak" => &["fmu-dir", "t-end", "cycles", "load-cycles", "rss-limit-kib"],
        other => return Err(format!("unknown command '{other}'\n{USAGE}")),
    };
    if let Some(bad) = options.keys().find(|k| !known.contains(&k.as_str())) {
        return Err(format!("{command} has no option --{bad}\n{USAGE}"));
    }
    let out = options.get("out").map(PathBuf::from);
    match command.as_str() {
        "package" => {
            let dir = out.unwrap_or_else(package::default_fmu_dir);
            for path in package::package_all(&dir)? {
                println!("wrote {}", path.display());
            }
        }
        "open-loop" => {
            let name = options.get("profile").map_or("sine", String::as_str);
            let profile =
                Profile::from_name(name).ok_or_else(|| format!("unknown profile '{name}'"))?;
            let fmu = options
                .get("fmu")
                .map(PathBuf::from)
                .unwrap_or_else(|| package::default_fmu_dir().join("LuGreMover.fmu"));
            let csv = open_loop::run(
                &fmu,
                profile,
                number(&options, "h", 1e-3)?,
                number(&options, "t-end", 6.0)?,
            )?;
            match out {
                Some(path) => std::fs::write(&path, csv)
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?,
                None => print!("{csv}"),
            }
        }
        "paper" => {
            let dir = out.unwrap_or_else(|| package::target_dir().join("paper"));
            let h = number(&options, "h", 1e-3)?;
            let cases = match options.get("cases") {
                None => vec![1, 2, 3, 4, 5],
                Some(list) => list
                    .split(',')
                    .map(|c| match c.trim().parse::<i32>() {
                        Ok(n @ 1..=5) => Ok(n),
                        _ => Err(format!("--cases: '{c}' is not a case 1-5")),
                    })
                    .collect::<Result<_, _>>()?,
            };
            let fmu_dir = package::default_fmu_dir();
            eprintln!("packaging the FMUs into {}", fmu_dir.display());
            package::package_all(&fmu_dir)?;
            eprintln!("co-simulating {} case(s), 30 s at h = {h} s", cases.len());
            let results = lugre_servo::paper::run(&fmu_dir, &cases, h)?;
            for f in lugre_servo::paper::write_all(&dir, &results, h)? {
                println!("wrote {}", f.display());
            }
        }
        "sweep" => {
            let dir = out.unwrap_or_else(|| package::target_dir().join("sweep"));
            let threads = number(&options, "threads", 2.0)? as usize;
            let fmu_dir = package::default_fmu_dir();
            eprintln!("packaging the FMUs into {}", fmu_dir.display());
            package::package_all(&fmu_dir)?;
            let variants = lugre_servo::sweep::default_variants();
            eprintln!(
                "sweeping {} variants x 5 cases on {threads} threads",
                variants.len()
            );
            let outcomes = lugre_servo::sweep::run(&fmu_dir, &variants, threads)?;
            std::fs::create_dir_all(&dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
            for (name, text) in [
                (
                    "sweep.csv",
                    lugre_servo::sweep::to_csv(&variants, &outcomes),
                ),
                (
                    "sweep.md",
                    lugre_servo::sweep::to_markdown(&variants, &outcomes),
                ),
            ] {
                let path = dir.join(name);
                std::fs::write(&path, text)
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                println!("wrote {}", path.display());
            }
        }
        "bench-compare" => {
            let short = options.contains_key("short");
            let report =
                lugre_servo::perf::compare::run(lugre_servo::perf::compare::Options { short })?;
            print!("{report}");
        }
        "hil" => {
            let spin_us = number(&options, "spin-us", 200.0)?;
            if !(0.0..=1e6).contains(&spin_us) {
                return Err(format!("--spin-us {spin_us}: must be in [0, 1e6]"));
            }
            let report = lugre_servo::perf::hil::run(lugre_servo::perf::hil::Options {
                period: number(&options, "period", 1e-3)?,
                seconds: number(&options, "seconds", 60.0)?,
                case: number(&options, "case", 5.0)? as i32,
                spin: std::time::Duration::from_secs_f64(spin_us * 1e-6),
            })?;
            print!("{report}");
        }
        "soak" => {
            let d = lugre_servo::soak::Options::default();
            let o = lugre_servo::soak::Options {
                fmu_dir: options.get("fmu-dir").map_or(d.fmu_dir, PathBuf::from),
                t_end: number(&options, "t-end", d.t_end)?,
                cycles: number(&options, "cycles", d.cycles as f64)? as usize,
                load_cycles: number(&options, "load-cycles", d.load_cycles as f64)? as usize,
                rss_limit_kib: number(&options, "rss-limit-kib", d.rss_limit_kib as f64)? as u64,
            };
            if !lugre_servo::soak::run(&o)? {
                return Err("soak: the resident set grew beyond the limit".into());
            }
        }
        _ => unreachable!("checked above"),
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    lugre_servo::fmu_log::init();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
