//! `lugre-servo bench-compare [--short]`: the comparison harness. On this machine, in one run:
//!
//! 1. the plant's doStep at h = 1 ms under the thrust the paper's case V loop applies, for
//!    (a) the packaged LuGreMover FMU through its C ABI, (a') the same plant in plain Rust (the
//!    FMI layer's share), (b) the hand-written C RODAS4 of `bench/c/` (the project's own scheme),
//!    (b') the first-order scheme of DESIGN.md sec. 3 in C with as many substeps as it needs to
//!    reach 1e-6 m, all stepped by the same Rust driver loop, and (c) the plant exported with
//!    PythonFMU (`bench/pythonfmu/`), stepped by fmpy; accuracy against a tight DOPRI5
//!    integration of the same open-loop problem;
//! 2. the paper's scenario (5 cases, 30 s, h = 1 ms) co-simulated from both .fmu archives,
//!    loading included, against (d) scipy's solve_ivp on the continuous closed loop
//!    (`bench/python/scipy_loop.py`); accuracy of both against the project's continuous
//!    reference (src/continuous.rs, rtol 1e-10).
//!
//! `--short` (CI) runs 3 s instead of 30 s, case V only for the scenario, fewer repeats.

use super::driver::{
    self, CFirstOrder, CRodas4, FmuPlant, PlantStepper, RustPlant, max_abs_diff, median,
};
use super::ffi::{CPlantLibrary, FmuLibrary};
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_plant::model::{Plant, PlantParams};
use lugre_servo::continuous;
use lugre_servo::master::closed_loop::{self, Setup};
use lugre_servo::master::importer::Fmu;
use lugre_servo::package;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Accuracy that target 2 compares costs at [m].
pub const ACCURACY_TARGET: f64 = 1e-6;

#[derive(Clone, Copy, Debug)]
pub struct Options {
    pub short: bool,
}

/// One row of the plant table.
struct PlantRow {
    name: String,
    ns_per_step: f64,
    /// The fastest round: the least disturbed by other load on the machine.
    ns_min: f64,
    max_err: f64,
    substeps: Option<f64>,
}

/// One row of the scenario table.
struct ScenarioRow {
    name: String,
    seconds: f64,
    max_dx: f64,
}

fn venv_python() -> PathBuf {
    package::workspace_root().join("fmpy-checks/.venv/bin/python")
}

/// Compiles bench/c/lugre_plant.c with the system C compiler into `out_dir`.
pub fn build_c_library(out_dir: &Path) -> Result<PathBuf, String> {
    let src = package::workspace_root().join("bench/c/lugre_plant.c");
    std::fs::create_dir_all(out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let out = out_dir.join(format!("liblugre_plant_c-{}.so", std::process::id()));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args(["-O2", "-ffp-contract=off", "-fPIC", "-shared", "-o"])
        .arg(&out)
        .arg(&src)
        .arg("-lm")
        .status()
        .map_err(|e| format!("cannot run {cc}: {e}"))?;
    if !status.success() {
        return Err(format!("{cc} failed on {} ({status})", src.display()));
    }
    Ok(out)
}

/// Runs `python` with `args`; its standard output.
fn python(args: &[&str]) -> Result<String, String> {
    let out = Command::new(venv_python())
        .args(args)
        .current_dir(package::workspace_root())
        .output()
        .map_err(|e| format!("cannot run {}: {e}", venv_python().display()))?;
    if !out.status.success() {
        return Err(format!(
            "python {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The numbers of `"key": value` or `"key": [v, ...]` in a JSON line.
fn json_numbers(line: &str, key: &str) -> Result<Vec<f64>, String> {
    let k = format!("\"{key}\":");
    let start = line.find(&k).ok_or_else(|| format!("no {key} in {line}"))? + k.len();
    let rest = line[start..].trim_start();
    let body = if let Some(list) = rest.strip_prefix('[') {
        &list[..list.find(']').ok_or("unclosed list")?]
    } else {
        &rest[..rest.find([',', '}']).unwrap_or(rest.len())]
    };
    body.split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|e| format!("{key}: {s}: {e}"))
        })
        .collect()
}

fn read_numbers(path: &Path) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|s| s.trim().parse::<f64>().map_err(|e| format!("{s}: {e}")))
                .collect()
        })
        .collect()
}

/// Installs bench/requirements.txt into the venv unless PythonFMU imports already.
fn ensure_pythonfmu() -> Result<(), String> {
    if python(&["-c", "import pythonfmu"]).is_ok() {
        return Ok(());
    }
    eprintln!("bench-compare: installing bench/requirements.txt into fmpy-checks/.venv");
    python(&[
        "-m",
        "pip",
        "install",
        "-q",
        "--disable-pip-version-check",
        "-r",
        "bench/requirements.txt",
    ])
    .map(|_| ())
}

/// The substep count with which the C first-order scheme just reaches `target`: the fewest
/// found to pass within 2% of the most found to fail. The error of a first-order scheme follows
/// a power law in n, so each guess comes from the power law through the last two points (1/n
/// at first), kept inside the bracket; a run at n ~ 1e4 takes seconds, so the search is short.
fn first_order_substeps(
    lib: &CPlantLibrary,
    params: &[f64],
    h: f64,
    us: &[f64],
    x_ref: &[f64],
    target: f64,
) -> Result<(u32, f64), String> {
    let mut xs = vec![0.0; us.len()];
    let mut error_with = |n: u32| -> Result<f64, String> {
        let mut s = CFirstOrder {
            plant: lib.plant(params)?,
            n,
        };
        driver::drive(&mut s, h, us, &mut xs)?;
        Ok(max_abs_diff(&xs, x_ref))
    };
    let mut pass: Option<(u32, f64)> = None;
    let mut fail: Option<(u32, f64)> = None;
    let mut last: Vec<(u32, f64)> = Vec::new();
    let mut n = 256u32;
    for _ in 0..12 {
        let e = error_with(n)?;
        if e.is_finite() && e <= target {
            pass = Some((n, e));
        } else {
            fail = Some((n, e));
        }
        last.push((n, e));
        if let (Some((np, _)), Some((nf, _))) = (pass, fail)
            && np > nf
            && f64::from(np - nf) <= (0.02 * f64::from(np)).max(1.0)
        {
            break;
        }
        // Power law e = c n^-p through the last two finite points (p = 1 with one).
        let finite: Vec<(u32, f64)> = last.iter().copied().filter(|x| x.1.is_finite()).collect();
        let p = match finite.as_slice() {
            [.., (n1, e1), (n2, e2)] if n1 != n2 && *e1 > 0.0 && *e2 > 0.0 => {
                ((e1 / e2).ln() / (f64::from(*n2) / f64::from(*n1)).ln()).clamp(0.5, 4.0)
            }
            _ => 1.0,
        };
        let guess = if e.is_finite() && e > 0.0 {
            f64::from(n) * (e / target).powf(1.0 / p)
        } else {
            f64::from(n) * 4.0
        };
        let (lo, hi) = (
            fail.map_or(1.0, |x| f64::from(x.0)),
            pass.map_or(f64::INFINITY, |x| f64::from(x.0)),
        );
        // Inside the bracket, aiming a little above the prediction so the next try passes.
        let mut next = (guess * 1.01).ceil();
        if !(next > lo && next < hi) {
            next = if hi.is_finite() {
                (lo * hi).sqrt().ceil()
            } else {
                lo * 4.0
            };
        }
        if next >= f64::from(1u32 << 24) {
            return Err(format!(
                "the first-order scheme misses {target:e} m even at n = {n}"
            ));
        }
        n = (next as u32).max(1);
    }
    pass.ok_or_else(|| format!("no substep count reached {target:e} m"))
}

/// Times `make()`'s stepper over the driver loop; ns per doStep of each repeat, and the x trace
/// of the last.
fn time_stepper<S: PlantStepper>(
    mut make: impl FnMut() -> Result<S, String>,
    h: f64,
    us: &[f64],
    xs: &mut [f64],
) -> Result<f64, String> {
    let mut s = make()?;
    let elapsed = driver::drive(&mut s, h, us, xs)?;
    Ok(elapsed.as_nanos() as f64 / us.len() as f64)
}

/// Runs the harness; prints the tables and writes them to target/bench/compare.md.
pub fn run(opts: Options) -> Result<String, String> {
    let h = 1e-3;
    let t_end = if opts.short { 3.0 } else { 30.0 };
    let repeats = if opts.short { 3 } else { 9 };
    let bench_dir = package::target_dir().join("bench");
    let fmu_dir = package::default_fmu_dir();
    eprintln!(
        "bench-compare: packaging the FMUs into {}",
        fmu_dir.display()
    );
    package::package_all(&fmu_dir)?;
    eprintln!("bench-compare: compiling bench/c/lugre_plant.c");
    let c_path = build_c_library(&bench_dir)?;
    let c_lib = CPlantLibrary::load(&c_path)?;
    // The mapping stays valid; one library file per run would pile up.
    let _ = std::fs::remove_file(&c_path);

    // The thrust of the paper's case V loop, recorded once, drives every plant.
    let params = PlantParams::default();
    let recorded = driver::plain_loop(5, h, t_end)?;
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
    let x_ref = driver::tight_plant_reference(&params, h, &us)?;
    let cp = driver::c_params(&params);
    let (n_first, err_first) = first_order_substeps(&c_lib, &cp, h, &us, &x_ref, ACCURACY_TARGET)?;
    eprintln!("bench-compare: the first-order scheme needs {n_first} substeps per 1 ms step");

    let fmu_lib = FmuLibrary::load(
        &fmu_dir.join(lugre_servo::package::PLANT.archive_name()),
        &bench_dir,
    )?;
    let mut xs = vec![0.0; us.len()];
    let names = [
        "(a) LuGreMover.fmu, C ABI (dlopen)".to_owned(),
        "(a') same plant, plain Rust (no FMI layer)".to_owned(),
        "(b) C RODAS4, same scheme (cc -O2)".to_owned(),
        format!("(b') C first-order scheme, {n_first} substeps (timed over 3 s)"),
    ];
    let mut ns: [Vec<f64>; 4] = Default::default();
    // The first-order row is timed over the first 3 s only (its cost per step does not vary)
    // and keeps the error of the search's full run.
    let mut errs = [0.0, 0.0, 0.0, err_first];
    eprintln!("bench-compare: timing the plant steppers ({repeats} rounds)");
    let first_order_steps = us.len().min(3000);
    for round in 0..repeats {
        for (i, samples) in ns.iter_mut().enumerate() {
            if i == 3 && round >= 3 {
                continue;
            }
            let per_step = match i {
                0 => time_stepper(
                    || {
                        let inst = fmu_lib.instantiate("plant")?;
                        inst.initialize(&[], &[])?;
                        Ok(FmuPlant { inst })
                    },
                    h,
                    &us,
                    &mut xs,
                )?,
                1 => time_stepper(
                    || Ok(RustPlant(Plant::new(params, 0.0, 0.0)?)),
                    h,
                    &us,
                    &mut xs,
                )?,
                2 => time_stepper(|| Ok(CRodas4(c_lib.plant(&cp)?)), h, &us, &mut xs)?,
                _ => time_stepper(
                    || {
                        Ok(CFirstOrder {
                            plant: c_lib.plant(&cp)?,
                            n: n_first,
                        })
                    },
                    h,
                    &us[..first_order_steps],
                    &mut xs[..first_order_steps],
                )?,
            };
            samples.push(per_step);
            if round == 0 && i < 3 {
                errs[i] = max_abs_diff(&xs, &x_ref);
            }
        }
    }
    // Substeps of the C RODAS4 (the FMU does not report its own; the plain-Rust run does).
    let c_substeps = {
        let mut p = c_lib.plant(&cp)?;
        let mut total = 0u64;
        for (k, &u) in us.iter().enumerate() {
            let t = k as f64 * h;
            let n = p
                .step_rodas4(t, (k + 1) as f64 * h - t, u)
                .map_err(|rc| format!("C RODAS4: code {rc}"))?;
            total += u64::from(n);
        }
        total as f64 / us.len() as f64
    };
    let mut rows: Vec<PlantRow> = names
        .iter()
        .zip(ns.iter_mut())
        .zip(errs)
        .enumerate()
        .map(|(i, ((name, samples), err))| PlantRow {
            name: name.clone(),
            ns_per_step: median(samples),
            ns_min: samples.first().copied().unwrap_or(f64::NAN),
            max_err: err,
            substeps: match i {
                0 | 1 => Some(rust_substeps),
                2 => Some(c_substeps),
                _ => Some(f64::from(n_first)),
            },
        })
        .collect();

    // (c) PythonFMU, stepped by fmpy.
    let u_file = bench_dir.join("u_case5.txt");
    let mut text = String::new();
    for u in &us {
        writeln!(text, "{u:?}").expect("String");
    }
    std::fs::write(&u_file, text).map_err(|e| format!("cannot write {}: {e}", u_file.display()))?;
    let mut notes = Vec::new();
    match pythonfmu_row(
        &bench_dir,
        &u_file,
        h,
        &x_ref,
        if opts.short { 1 } else { 3 },
    ) {
        Ok(row) => rows.push(row),
        Err(e) => notes.push(format!("(c) PythonFMU + fmpy: not run: {e}")),
    }

    // The scenario: project FMUs against scipy on the continuous loop.
    let cases: Vec<i32> = if opts.short {
        vec![5]
    } else {
        vec![1, 2, 3, 4, 5]
    };
    eprintln!(
        "bench-compare: continuous reference, {} case(s) x {t_end} s",
        cases.len()
    );
    let x_cont: Vec<Vec<f64>> = cases
        .iter()
        .map(|&c| {
            let cpar = ControllerParams {
                case: ControlCase::from_index(i64::from(c))?,
                ..Default::default()
            };
            Ok(continuous::integrate(&params, &cpar, h, t_end, 1e-10)?
                .iter()
                .map(|y| y[0])
                .collect())
        })
        .collect::<Result<_, String>>()?;
    eprintln!("bench-compare: co-simulating the scenario from the .fmu archives");
    let scen_repeats = if opts.short { 3 } else { 5 };
    let mut secs = Vec::new();
    let mut max_dx = 0.0f64;
    for r in 0..scen_repeats {
        let start = Instant::now();
        let traces = scenario(&fmu_dir, &cases, h, t_end)?;
        secs.push(start.elapsed().as_secs_f64());
        if r == 0 {
            for (trace, xc) in traces.iter().zip(&x_cont) {
                let x: Vec<f64> = trace.column("x").collect();
                max_dx = max_dx.max(max_abs_diff(&x, xc));
            }
        }
    }
    let mut raw_secs = Vec::new();
    let mut raw_dx = 0.0f64;
    for r in 0..scen_repeats {
        let start = Instant::now();
        let xs = driver::raw_scenario(&fmu_dir, &bench_dir, &cases, h, t_end)?;
        raw_secs.push(start.elapsed().as_secs_f64());
        if r == 0 {
            for (x, xc) in xs.iter().zip(&x_cont) {
                raw_dx = raw_dx.max(max_abs_diff(x, xc));
            }
        }
    }
    let mut scen_rows = vec![
        ScenarioRow {
            name: "(a) project FMUs, raw C ABI master (dlopen), loading included".into(),
            seconds: median(&mut raw_secs),
            max_dx: raw_dx,
        },
        ScenarioRow {
            name: "(a) project FMUs, `fmi` importer master (paper command), loading included"
                .into(),
            seconds: median(&mut secs),
            max_dx,
        },
    ];
    let ladder: &[(&str, &str)] = if opts.short {
        &[("LSODA", "1e-4"), ("LSODA", "1e-6")]
    } else {
        &[
            ("LSODA", "1e-3"),
            ("LSODA", "1e-4"),
            ("LSODA", "1e-5"),
            ("LSODA", "1e-6"),
            ("LSODA", "1e-8"),
            ("BDF", "1e-4"),
            ("BDF", "1e-6"),
            ("Radau", "1e-4"),
            ("Radau", "1e-6"),
        ]
    };
    let case_list = cases
        .iter()
        .map(|c| c.to_string())
        .collect::<Vec<_>>()
        .join(",");
    for &(method, rtol) in ladder {
        eprintln!("bench-compare: scipy {method} rtol {rtol}");
        match scipy_row(
            &bench_dir, &case_list, t_end, h, method, rtol, &x_cont, opts,
        ) {
            Ok(row) => scen_rows.push(row),
            Err(e) => notes.push(format!("(d) scipy {method} rtol {rtol}: not run: {e}")),
        }
    }

    let report = render(
        &rows,
        &scen_rows,
        &notes,
        t_end,
        cases.len(),
        n_first,
        (t_end / h).round() as usize,
    );
    let out = bench_dir.join(if opts.short {
        "compare-short.md"
    } else {
        "compare.md"
    });
    std::fs::write(&out, &report).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    eprintln!("bench-compare: wrote {}", out.display());
    Ok(report)
}

/// The paper's scenario as the `paper` command runs it, on one thread: both .fmu archives
/// loaded (unpacked, dlopen'ed), then every case co-simulated by src/closed_loop.rs.
pub fn scenario(
    fmu_dir: &Path,
    cases: &[i32],
    h: f64,
    t_end: f64,
) -> Result<Vec<closed_loop::Trace>, String> {
    let plant = Fmu::load(&fmu_dir.join(lugre_servo::package::PLANT.archive_name()))?;
    let controller = Fmu::load(&fmu_dir.join(lugre_servo::package::CONTROLLER.archive_name()))?;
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

fn pythonfmu_row(
    bench_dir: &Path,
    u_file: &Path,
    h: f64,
    x_ref: &[f64],
    repeats: usize,
) -> Result<PlantRow, String> {
    if !venv_python().exists() {
        return Err("fmpy-checks/.venv is missing (run scripts/setup.sh)".into());
    }
    ensure_pythonfmu()?;
    eprintln!("bench-compare: pythonfmu build of bench/pythonfmu/LuGreMoverPy.py");
    let dest = bench_dir.to_string_lossy().into_owned();
    python(&[
        "-m",
        "pythonfmu",
        "build",
        "-f",
        "bench/pythonfmu/LuGreMoverPy.py",
        "-d",
        &dest,
    ])?;
    let fmu = bench_dir.join("LuGreMoverPy.fmu");
    let x_out = bench_dir.join("x_pythonfmu.txt");
    let mut ns = Vec::new();
    for _ in 0..repeats {
        eprintln!("bench-compare: stepping LuGreMoverPy.fmu with fmpy");
        let line = python(&[
            "bench/python/step_fmpy.py",
            &fmu.to_string_lossy(),
            &u_file.to_string_lossy(),
            &format!("{h:?}"),
            &x_out.to_string_lossy(),
        ])?;
        ns.push(json_numbers(&line, "ns_per_step")?[0]);
    }
    let xs: Vec<f64> = read_numbers(&x_out)?.into_iter().flatten().collect();
    if xs.len() != x_ref.len() {
        return Err(format!("{} x values for {} steps", xs.len(), x_ref.len()));
    }
    let ns_per_step = median(&mut ns);
    Ok(PlantRow {
        name: "(c) PythonFMU (same RODAS4 in Python), fmpy".into(),
        ns_per_step,
        ns_min: ns[0],
        max_err: max_abs_diff(&xs, x_ref),
        substeps: None,
    })
}

#[allow(clippy::too_many_arguments)]
fn scipy_row(
    bench_dir: &Path,
    cases: &str,
    t_end: f64,
    h: f64,
    method: &str,
    rtol: &str,
    x_cont: &[Vec<f64>],
    opts: Options,
) -> Result<ScenarioRow, String> {
    if !venv_python().exists() {
        return Err("fmpy-checks/.venv is missing (run scripts/setup.sh)".into());
    }
    let x_out = bench_dir.join(format!("x_scipy_{method}_{rtol}.txt"));
    let mut totals = Vec::new();
    for _ in 0..if opts.short { 1 } else { 3 } {
        let line = python(&[
            "bench/python/scipy_loop.py",
            cases,
            &format!("{t_end:?}"),
            &format!("{h:?}"),
            method,
            rtol,
            &x_out.to_string_lossy(),
        ])?;
        totals.push(json_numbers(&line, "seconds")?.iter().sum::<f64>());
    }
    let rows = read_numbers(&x_out)?;
    let mut max_dx = 0.0f64;
    for (x, xc) in rows.iter().zip(x_cont) {
        if x.len() != xc.len() {
            return Err(format!("{} samples for {}", x.len(), xc.len()));
        }
        max_dx = max_dx.max(max_abs_diff(x, xc));
    }
    Ok(ScenarioRow {
        name: format!("(d) scipy solve_ivp {method}, rtol {rtol}, continuous loop"),
        seconds: median(&mut totals),
        max_dx,
    })
}

fn render(
    rows: &[PlantRow],
    scen: &[ScenarioRow],
    notes: &[String],
    t_end: f64,
    n_cases: usize,
    n_first: u32,
    n_steps: usize,
) -> String {
    let mut s = String::new();
    let fmu_ns = rows[0].ns_per_step;
    let w = &mut s;
    let _ = writeln!(
        w,
        "## Plant doStep, h = 1 ms, thrust of the paper's case V loop ({t_end} s, {n_steps} steps)\n"
    );
    let _ = writeln!(
        w,
        "| implementation | ns per doStep (median) | ratio to (a) | fastest round [ns] | ratio to (a) | max abs(x - x_ref) [m] | substeps per doStep |"
    );
    let _ = writeln!(w, "|---|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let sub = r.substeps.map_or("-".into(), |x| format!("{x:.3}"));
        let _ = writeln!(
            w,
            "| {} | {:.0} | {:.2} | {:.0} | {:.2} | {:.2e} | {sub} |",
            r.name,
            r.ns_per_step,
            r.ns_per_step / fmu_ns,
            r.ns_min,
            r.ns_min / rows[0].ns_min,
            r.max_err
        );
    }
    let _ = writeln!(
        w,
        "\nx_ref: the same open-loop problem (u held over each step) by DOPRI5 at rtol 1e-12.\n"
    );
    let proj = &scen[0];
    let steps = (n_steps * n_cases) as f64;
    let _ = writeln!(
        w,
        "## Closed loop, paper scenario ({n_cases} case(s) x {t_end} s, h = 1 ms)\n"
    );
    let _ = writeln!(
        w,
        "| implementation | wall time [s] (median) | ns per 1 ms step | ratio to project | max abs(x - x_cont) [m] |"
    );
    let _ = writeln!(w, "|---|---:|---:|---:|---:|");
    for r in scen {
        let _ = writeln!(
            w,
            "| {} | {:.4} | {:.0} | {:.3} | {:.2e} |",
            r.name,
            r.seconds,
            r.seconds * 1e9 / steps,
            r.seconds / proj.seconds,
            r.max_dx
        );
    }
    let _ = writeln!(
        w,
        "\nx_cont: the project's continuous reference (src/continuous.rs, DOPRI5 rtol 1e-10).\n"
    );
    let _ = writeln!(w, "## Targets\n");
    let c = rows.iter().find(|r| r.name.starts_with("(b)"));
    if let Some(c) = c {
        let ratio = fmu_ns / c.ns_per_step;
        let fastest = rows[0].ns_min / c.ns_min;
        let _ = writeln!(
            w,
            "- (1) FMU doStep / C RODAS4 = {ratio:.2} on the medians, {fastest:.2} on the fastest rounds (target <= 1.2): {}",
            verdict(ratio <= 1.2)
        );
    }
    if let Some(f) = rows.iter().find(|r| r.name.starts_with("(b')")) {
        let ratio = fmu_ns / f.ns_per_step;
        let ok = ratio <= 0.5 && rows[0].max_err <= ACCURACY_TARGET;
        let _ = writeln!(
            w,
            "- (2) at {ACCURACY_TARGET:e} m: FMU ({:.1e} m) / C first-order with {n_first} substeps ({:.1e} m) = {ratio:.3} (target <= 0.5): {}",
            rows[0].max_err,
            f.max_err,
            verdict(ok)
        );
    }
    let comparable = scen
        .iter()
        .filter(|r| r.name.starts_with("(d)"))
        .filter(|r| r.max_dx <= proj.max_dx)
        .min_by(|a, b| a.seconds.total_cmp(&b.seconds));
    match comparable {
        Some(r) => {
            let ratio = r.seconds / proj.seconds;
            let _ = writeln!(
                w,
                "- (3) fastest scipy run at least as accurate as the co-simulation ({:.1e} m <= {:.1e} m): {}, {ratio:.3}x the project's time (target >= 300x): {}",
                r.max_dx,
                proj.max_dx,
                r.name,
                verdict(ratio >= 300.0)
            );
        }
        None => {
            let _ = writeln!(
                w,
                "- (3) no scipy run reached the co-simulation's accuracy ({:.1e} m): not decided",
                proj.max_dx
            );
        }
    }
    for n in notes {
        let _ = writeln!(w, "- note: {n}");
    }
    s
}

fn verdict(ok: bool) -> &'static str {
    if ok { "met" } else { "MISSED" }
}
