//! The Python side of the harness, run in fmpy-checks/.venv: (c) the plant exported with
//! PythonFMU and stepped by fmpy (perf/python/step_fmpy.py), and (d) scipy's solve_ivp on the
//! continuous loop (perf/python/scipy_loop.py). Each script prints one JSON line of timings and
//! writes its x samples as CSV (no header); the thrust goes to Python the same way.

use super::harness::{Harness, Thrust};
use super::rows::{PlantRow, ScenarioRow};
use crate::driver::{max_abs_diff, median};
use lugre_servo::package;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What perf/python/step_fmpy.py prints.
#[derive(Deserialize)]
struct FmpyTiming {
    ns_per_step: f64,
    steps: usize,
}

/// What perf/python/scipy_loop.py prints: the wall time of each case's integration [s].
#[derive(Deserialize)]
struct ScipyTiming {
    seconds: Vec<f64>,
}

fn venv_python() -> Result<PathBuf, String> {
    Ok(package::workspace_root()?.join("fmpy-checks/.venv/bin/python"))
}

fn require_venv() -> Result<(), String> {
    if venv_python()?.exists() {
        Ok(())
    } else {
        Err("fmpy-checks/.venv is missing (run scripts/setup.sh)".into())
    }
}

/// Runs the venv's python with `args` in the workspace root; its standard output.
fn python(args: &[&str]) -> Result<String, String> {
    let python = venv_python()?;
    let out = Command::new(&python)
        .args(args)
        .current_dir(package::workspace_root()?)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !out.status.success() {
        return Err(format!(
            "python {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The script's JSON line: the last non-empty line of its output.
fn parse_json_line<T: for<'de> Deserialize<'de>>(stdout: &str) -> Result<T, String> {
    let line = stdout
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .ok_or("the script printed nothing")?;
    serde_json::from_str(line).map_err(|e| format!("{line}: {e}"))
}

/// Writes one number per line (a one-column CSV), each so that it reads back exactly.
fn write_column(path: &Path, values: &[f64]) -> Result<(), String> {
    let err = |e: csv::Error| format!("cannot write {}: {e}", path.display());
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    for v in values {
        w.write_record([format!("{v:?}")]).map_err(err)?;
    }
    w.flush()
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The rows of a headerless CSV of numbers (rows may differ in length).
fn read_rows(path: &Path) -> Result<Vec<Vec<f64>>, String> {
    let err = |e: csv::Error| format!("cannot read {}: {e}", path.display());
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(err)?;
    r.records()
        .map(|record| {
            record
                .map_err(err)?
                .iter()
                .map(|s| {
                    s.parse::<f64>()
                        .map_err(|e| format!("{}: {s}: {e}", path.display()))
                })
                .collect()
        })
        .collect()
}

/// Installs perf/requirements.txt into the venv unless PythonFMU imports already.
fn ensure_pythonfmu() -> Result<(), String> {
    if python(&["-c", "import pythonfmu"]).is_ok() {
        return Ok(());
    }
    eprintln!("bench-compare: installing perf/requirements.txt into fmpy-checks/.venv");
    python(&[
        "-m",
        "pip",
        "install",
        "-q",
        "--disable-pip-version-check",
        "-r",
        "perf/requirements.txt",
    ])
    .map(|_| ())
}

/// (c): builds perf/pythonfmu/LuGreMoverPy.py into an FMU and steps it with fmpy under the
/// recorded thrust (1 run with `--short`, else 3).
pub fn pythonfmu_row(harness: &Harness, thrust: &Thrust) -> Result<PlantRow, String> {
    require_venv()?;
    ensure_pythonfmu()?;
    let bench_dir = &harness.bench_dir;
    let u_file = bench_dir.join("u_case5.txt");
    write_column(&u_file, &thrust.us)?;
    eprintln!("bench-compare: pythonfmu build of perf/pythonfmu/LuGreMoverPy.py");
    let dest = bench_dir.to_string_lossy().into_owned();
    python(&[
        "-m",
        "pythonfmu",
        "build",
        "-f",
        "perf/pythonfmu/LuGreMoverPy.py",
        "-d",
        &dest,
    ])?;
    let fmu = bench_dir.join("LuGreMoverPy.fmu");
    let x_out = bench_dir.join("x_pythonfmu.txt");
    let mut ns = Vec::new();
    for _ in 0..if harness.opts.short { 1 } else { 3 } {
        eprintln!("bench-compare: stepping LuGreMoverPy.fmu with fmpy");
        let timing: FmpyTiming = parse_json_line(&python(&[
            "perf/python/step_fmpy.py",
            &fmu.to_string_lossy(),
            &u_file.to_string_lossy(),
            &format!("{:?}", harness.h),
            &x_out.to_string_lossy(),
        ])?)?;
        if timing.steps != thrust.us.len() {
            return Err(format!(
                "fmpy took {} steps of {}",
                timing.steps,
                thrust.us.len()
            ));
        }
        ns.push(timing.ns_per_step);
    }
    let xs: Vec<f64> = read_rows(&x_out)?.into_iter().flatten().collect();
    if xs.len() != thrust.x_ref.len() {
        return Err(format!(
            "{} x values for {} steps",
            xs.len(),
            thrust.x_ref.len()
        ));
    }
    Ok(PlantRow {
        name: "(c) PythonFMU (same RODAS4 in Python), fmpy".into(),
        ns_per_step: median(&mut ns),
        ns_min: ns[0],
        chunks: Vec::new(),
        max_err: max_abs_diff(&xs, &thrust.x_ref),
        substeps: None,
    })
}

/// (d): scipy's `method` at `rtol` on the continuous loop of `cases` (numbers, comma
/// separated); its wall time summed over the cases, median of 1 run with `--short`, else 3.
pub fn scipy_row(
    harness: &Harness,
    cases: &str,
    method: &str,
    rtol: &str,
    x_cont: &[Vec<f64>],
) -> Result<ScenarioRow, String> {
    require_venv()?;
    let x_out = harness
        .bench_dir
        .join(format!("x_scipy_{method}_{rtol}.txt"));
    let mut totals = Vec::new();
    for _ in 0..if harness.opts.short { 1 } else { 3 } {
        let timing: ScipyTiming = parse_json_line(&python(&[
            "perf/python/scipy_loop.py",
            cases,
            &format!("{:?}", harness.t_end),
            &format!("{:?}", harness.h),
            method,
            rtol,
            &x_out.to_string_lossy(),
        ])?)?;
        totals.push(timing.seconds.iter().sum::<f64>());
    }
    let mut max_dx = 0.0f64;
    for (x, xc) in read_rows(&x_out)?.iter().zip(x_cont) {
        if x.len() != xc.len() {
            return Err(format!("{} samples for {}", x.len(), xc.len()));
        }
        max_dx = max_dx.max(max_abs_diff(x, xc));
    }
    Ok(ScenarioRow {
        name: format!("(d) scipy solve_ivp {method}, rtol {rtol}, continuous loop"),
        cases: x_cont.len(),
        seconds: median(&mut totals),
        max_dx,
    })
}
