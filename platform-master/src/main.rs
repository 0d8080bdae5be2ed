//! `platform-master`: the paper's closed loop of the two packaged FMUs through the FMI C API of
//! the binaries for the platform it is built for (x86-64 Linux, Windows under wine, aarch64
//! Linux under qemu-user), writing a trace that `compare` checks against the linux64 run;
//! and the FMU-state round trip across platforms (`run --save-state-at`, `resume`); and the
//! same loop of both FMUs in model exchange (`me`, fixed-step RK4 by the master).
//!
//! ```text
//! platform-master run    --fmu-dir D --fmi 2|3 --case N --h H --t-end T --out F [REALS]
//!                        [--save-state-at T --state-dir S]
//! platform-master resume --fmu-dir D --fmi 2|3 --case N --h H --t-end T --out F [REALS]
//!                        --from T --state-dir S
//! platform-master me     --fmu-dir D --fmi 2|3 --case N --h H --t-end T --out F [REALS]
//!                        --substeps K   (K RK4 steps between recorded points h apart)
//! platform-master compare REFERENCE RUN --tolerance R
//! REALS: [--plant-reals name=value,...] [--controller-reals name=value,...] (Real parameters)
//! ```

mod abi2;
mod abi3;
mod archive;
mod closed_loop;
mod me_loop;
mod platform;
mod slave;
mod trace;

use archive::Fmi;
use model_description::{Kind, ModelDescription};
use slave::{Exchange, Interface, Parameter, Slave};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `--key value` options after the command.
fn options(args: &[String]) -> Result<HashMap<String, String>, String> {
    let mut out = HashMap::new();
    let mut it = args.iter();
    while let Some(k) = it.next() {
        let key = k
            .strip_prefix("--")
            .ok_or_else(|| format!("expected an option, got {k}"))?;
        let v = it.next().ok_or_else(|| format!("--{key} needs a value"))?;
        out.insert(key.to_owned(), v.clone());
    }
    Ok(out)
}

fn get<'a>(opts: &'a HashMap<String, String>, key: &str) -> Result<&'a str, String> {
    opts.get(key)
        .map(String::as_str)
        .ok_or_else(|| format!("missing --{key}"))
}

fn number(opts: &HashMap<String, String>, key: &str) -> Result<f64, String> {
    let s = get(opts, key)?;
    s.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite() && *x >= 0.0)
        .ok_or_else(|| format!("--{key} {s}: expected a number >= 0"))
}

/// The step index of time `t` on the grid of `h`.
fn index(t: f64, h: f64) -> usize {
    (t / h).round() as usize
}

/// An instance of either standard's binary.
enum Instance {
    V2(Box<abi2::Instance>),
    V3(Box<abi3::Instance>),
}

impl Instance {
    fn slave(self) -> Box<dyn Slave> {
        match self {
            Instance::V2(i) => i,
            Instance::V3(i) => i,
        }
    }

    fn exchange(self) -> Box<dyn Exchange> {
        match self {
            Instance::V2(i) => i,
            Instance::V3(i) => i,
        }
    }
}

/// The FMU `id`'s archive of standard `fmi` in `fmu_dir`, its binary for this platform loaded
/// and started for `interface` with `params`.
fn start(
    fmu_dir: &Path,
    (fmi, interface): (Fmi, Interface),
    id: &str,
    params: &[Parameter],
    work: &Path,
) -> Result<Instance, String> {
    let archive = match fmi {
        Fmi::V2 => fmu_dir.join(format!("{id}.fmu")),
        Fmi::V3 => fmu_dir.join("3.0").join(format!("{id}.fmu")),
    };
    let unpacked = archive::unpack(&archive, id, fmi, work)?;
    Ok(match fmi {
        Fmi::V2 => Instance::V2(Box::new(abi2::Instance::start(
            &unpacked.library,
            id,
            &unpacked.token,
            params,
            interface,
        )?)),
        Fmi::V3 => Instance::V3(Box::new(abi3::Instance::start(
            &unpacked.library,
            id,
            &unpacked.token,
            params,
            interface,
        )?)),
    })
}

/// The controller's `case` parameter as its description declares it.
fn case_parameter(md: &ModelDescription, case: i64) -> Result<Parameter, String> {
    let (vr, v) = md
        .find("case")
        .ok_or("the controller has no parameter 'case'")?;
    match v.kind {
        Kind::Enumeration { .. } => Ok(Parameter::Enumeration(vr, case)),
        Kind::Integer => Ok(Parameter::Integer(vr, case as i32)),
        k => Err(format!("'case' is a {k:?}")),
    }
}

/// The Real parameters `name=value,...` of option `key`, by the FMU's description `md`.
fn reals(
    opts: &HashMap<String, String>,
    key: &str,
    md: &ModelDescription,
) -> Result<Vec<Parameter>, String> {
    let Some(list) = opts.get(key) else {
        return Ok(Vec::new());
    };
    list.split(',')
        .map(|item| {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| format!("--{key} {item}: expected name=value"))?;
            let (vr, v) = md
                .find(name)
                .ok_or_else(|| format!("--{key}: {} has no variable {name}", md.model_name))?;
            if !matches!(v.kind, Kind::Real { .. }) {
                return Err(format!("--{key}: {name} is not a Real"));
            }
            let x: f64 = value.parse().map_err(|e| format!("--{key} {item}: {e}"))?;
            Ok(Parameter::Real(vr, x))
        })
        .collect()
}

/// What `run`, `resume` and `me` share: the archives, the standard, the parameters.
struct Setup {
    fmu_dir: PathBuf,
    fmi: Fmi,
    case: i64,
    h: f64,
    t_end: f64,
    out: PathBuf,
    plant_params: Vec<Parameter>,
    controller_params: Vec<Parameter>,
    work: PathBuf,
}

fn setup(opts: &HashMap<String, String>) -> Result<Setup, String> {
    let fmi = match get(opts, "fmi")? {
        "2" => Fmi::V2,
        "3" => Fmi::V3,
        s => return Err(format!("--fmi {s}: expected 2 or 3")),
    };
    let case: i64 = get(opts, "case")?
        .parse()
        .map_err(|e| format!("--case: {e}"))?;
    let (h, t_end) = (number(opts, "h")?, number(opts, "t-end")?);
    if h <= 0.0 {
        return Err("--h must be > 0".into());
    }
    let plant_md = &fmu_plant::fmu_info().description;
    let controller_md = &fmu_controller::fmu_info().description;
    let mut controller_params = vec![case_parameter(controller_md, case)?];
    controller_params.extend(reals(opts, "controller-reals", controller_md)?);
    Ok(Setup {
        fmu_dir: PathBuf::from(get(opts, "fmu-dir")?),
        fmi,
        case,
        h,
        t_end,
        out: PathBuf::from(get(opts, "out")?),
        plant_params: reals(opts, "plant-reals", plant_md)?,
        controller_params,
        work: std::env::temp_dir().join(format!("lugre-platform-master-{}", std::process::id())),
    })
}

impl Setup {
    /// Both FMUs started for `interface`: (plant, controller).
    fn start(&self, interface: Interface) -> Result<(Instance, Instance), String> {
        let plant_id = fmu_plant::fmu_info().description.model_identifier;
        let controller_id = fmu_controller::fmu_info().description.model_identifier;
        let how = (self.fmi, interface);
        let plant = start(&self.fmu_dir, how, plant_id, &self.plant_params, &self.work)?;
        let controller = start(
            &self.fmu_dir,
            how,
            controller_id,
            &self.controller_params,
            &self.work,
        )?;
        Ok((plant, controller))
    }

    /// Writes the trace `rows`.
    fn write(&self, rows: &[Vec<f64>]) -> Result<(), String> {
        std::fs::write(&self.out, trace::to_csv(&closed_loop::header(), rows))
            .map_err(|e| format!("cannot write {}: {e}", self.out.display()))
    }

    /// Runs `body`, then removes the unpacked binaries (the instances are gone by then, and
    /// their libraries unloaded) and says what was written.
    fn finish(&self, what: &str, body: impl FnOnce() -> Result<(), String>) -> Result<(), String> {
        let result = body();
        let _ = std::fs::remove_dir_all(&self.work);
        result?;
        println!(
            "platform-master ({}): {what} of case {}, FMI {}, written to {}",
            platform::name(),
            self.case,
            if self.fmi == Fmi::V2 { "2.0" } else { "3.0" },
            self.out.display()
        );
        Ok(())
    }
}

/// The loop of both FMUs in model exchange: `--substeps` RK4 steps between points `--h` apart.
fn me(args: &[String]) -> Result<(), String> {
    let opts = options(args)?;
    let s = setup(&opts)?;
    let sub: usize = get(&opts, "substeps")?
        .parse()
        .ok()
        .filter(|k| *k > 0)
        .ok_or("--substeps: expected a whole number > 0")?;
    s.finish("model-exchange run", || {
        let (plant, controller) = s.start(Interface::ModelExchange)?;
        let (mut plant, mut controller) = (plant.exchange(), controller.exchange());
        let mut rows = Vec::new();
        let run = me_loop::Run {
            h_out: s.h,
            n: index(s.t_end, s.h),
            sub,
        };
        me_loop::run(plant.as_mut(), controller.as_mut(), run, |row| {
            rows.push(row);
            Ok(())
        })?;
        s.write(&rows)
    })
}

fn run(resume: bool, args: &[String]) -> Result<(), String> {
    let opts = options(args)?;
    let s = setup(&opts)?;
    let h = s.h;
    let state_dir = opts.get("state-dir").map(PathBuf::from);
    let first = if resume {
        index(number(&opts, "from")?, h)
    } else {
        0
    };
    let save_at = match opts.get("save-state-at") {
        Some(_) => Some(index(number(&opts, "save-state-at")?, h)),
        None => None,
    };
    let what = if resume { "resumed run" } else { "run" };
    s.finish(what, || {
        let (plant, controller) = s.start(Interface::CoSimulation)?;
        let (mut plant, mut controller) = (plant.slave(), controller.slave());
        let state_file = |who: &str| -> Result<PathBuf, String> {
            Ok(state_dir
                .as_ref()
                .ok_or("--state-dir is needed with --save-state-at and resume")?
                .join(format!("{who}.fmustate")))
        };
        if resume {
            let read = |p: PathBuf| {
                std::fs::read(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))
            };
            plant.restore_state(&read(state_file("plant")?)?)?;
            controller.restore_state(&read(state_file("controller")?)?)?;
        }
        let (plant_file, controller_file) = match save_at {
            Some(_) => (state_file("plant")?, state_file("controller")?),
            None => (PathBuf::new(), PathBuf::new()),
        };
        let mut save = |p: Vec<u8>, c: Vec<u8>| -> Result<(), String> {
            if let Some(dir) = plant_file.parent() {
                std::fs::create_dir_all(dir)
                    .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
            }
            for (file, bytes) in [(&plant_file, p), (&controller_file, c)] {
                std::fs::write(file, bytes)
                    .map_err(|e| format!("cannot write {}: {e}", file.display()))?;
            }
            Ok(())
        };
        let mut rows = Vec::new();
        closed_loop::run(
            plant.as_mut(),
            controller.as_mut(),
            closed_loop::Run {
                h,
                n: index(s.t_end, h),
                first,
                save_at: save_at.map(|k| (k, &mut save as _)),
            },
            |row| {
                rows.push(row);
                Ok(())
            },
        )?;
        s.write(&rows)
    })
}

/// Compares RUN with REFERENCE; fails if a column differs by more than `--tolerance` of the
/// reference's largest magnitude.
fn compare(args: &[String]) -> Result<(), String> {
    let [reference, run, rest @ ..] = args else {
        return Err("compare REFERENCE RUN --tolerance R".into());
    };
    let opts = options(rest)?;
    let tolerance = number(&opts, "tolerance")?;
    let read = |p: &str| {
        std::fs::read_to_string(p)
            .map_err(|e| format!("cannot read {p}: {e}"))
            .and_then(|t| trace::from_csv(&t).map_err(|e| format!("{p}: {e}")))
    };
    let diffs = trace::compare(&read(reference)?, &read(run)?)?;
    let worst = diffs
        .iter()
        .max_by(|a, b| a.relative.total_cmp(&b.relative))
        .expect("a trace has columns");
    for d in diffs.iter().filter(|d| d.differing > 0) {
        println!(
            "  {}: {} points differ, max |diff| {:e}, {:e} of its largest value",
            d.name, d.differing, d.max_abs, d.relative
        );
    }
    let points = diffs.iter().map(|d| d.differing).sum::<usize>();
    if points == 0 {
        println!("compare {run} with {reference}: bit-identical");
    } else {
        println!(
            "compare {run} with {reference}: largest difference {:e} of the largest value ({}), \
             tolerance {tolerance:e}",
            worst.relative, worst.name
        );
    }
    if worst.relative > tolerance {
        return Err(format!(
            "{run}: {} differs from {reference} by {:e} of its largest value (> {tolerance:e})",
            worst.name, worst.relative
        ));
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("run") => run(false, &args[1..]),
        Some("resume") => run(true, &args[1..]),
        Some("me") => me(&args[1..]),
        Some("compare") => compare(&args[1..]),
        _ => {
            Err("usage: platform-master run|resume|me|compare ... (see the source's header)".into())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("platform-master: {e}");
            ExitCode::FAILURE
        }
    }
}
