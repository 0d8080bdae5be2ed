//! `lugre-servo soak`: a soak run for memory checking (scripts/valgrind.sh runs it natively and
//! under valgrind memcheck). It loads the packaged .fmu files through the `fmi` importer, as any
//! master would, and
//!
//! 1. co-simulates the closed loop of case V for `t_end` seconds at h = 1 ms;
//! 2. makes `cycles` instantiate / setupExperiment / enter+exit initialization / doStep /
//!    freeInstance cycles of each FMU while another instance keeps the binary loaded (as during
//!    a simulation), printing the resident set size after 1,000 cycles and at the end;
//! 3. makes `load_cycles` such cycles with nothing else alive, so that every one loads and
//!    unloads the FMU binary (the `fmi` importer opens the library for each instance), printing
//!    RSS after a tenth of them and at the end;
//! 4. makes `cycles` model-exchange lifetimes of each FMU (instantiate for model exchange,
//!    initialize, event iteration, ten integrator steps' calls, free) while another instance
//!    keeps the binary loaded, printing RSS as in (2).
//!
//! [`run`] answers `false` if the RSS grew by more than `rss_limit_kib` between the two readings
//! of (2), (3) or (4). Under valgrind the RSS is valgrind's own (shadow memory, the freed-block
//! quarantine), so the valgrind run passes `--rss-limit-kib 0`: reported, not judged.

use crate::master::Slave;
use crate::master::closed_loop::{Setup, Summary, cosimulate};
use crate::master::importer::Fmu;
use crate::package::{CONTROLLER, PLANT};
use fmu_controller::params::ControlCase;
use std::path::PathBuf;
use std::time::Instant;

/// Resident set size of this process in KiB (VmRSS of /proc/self/status).
fn rss_kib() -> Result<u64, String> {
    let status = std::fs::read_to_string("/proc/self/status")
        .map_err(|e| format!("cannot read /proc/self/status: {e}"))?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .ok_or_else(|| "no VmRSS in /proc/self/status".to_owned())
}

/// What a soak run does; [`Options::default`] is the full run.
pub struct Options {
    pub fmu_dir: PathBuf,
    pub t_end: f64,
    pub cycles: usize,
    pub load_cycles: usize,
    /// 0: report the RSS without judging it.
    pub rss_limit_kib: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            fmu_dir: crate::package::default_fmu_dir(),
            t_end: 30.0,
            cycles: 10_000,
            load_cycles: 1_000,
            rss_limit_kib: 1024,
        }
    }
}

/// The instance lifetimes a soak makes.
#[derive(Clone, Copy)]
enum Lifetime {
    /// instantiate / setup / init / doStep / free
    CoSimulation,
    /// instantiate / setup / init / event iteration / ten integrator steps / free
    ModelExchange,
}

/// `n` full instance lifetimes of `fmu`; RSS after `first` of them and after all.
fn cycles(
    fmu: &Fmu,
    label: &str,
    (n, first): (usize, usize),
    lifetime: Lifetime,
) -> Result<(u64, u64), String> {
    let mut after_first = 0;
    let t0 = Instant::now();
    for i in 0..n {
        match lifetime {
            Lifetime::CoSimulation => {
                let mut slave = fmu.start(label, &[])?;
                slave.do_step(0.0, 1e-3)?;
            }
            Lifetime::ModelExchange => {
                let x = fmu.model_exchange_run(label, 10, 1e-6)?;
                if !x.iter().all(|v| v.is_finite()) {
                    return Err(format!("{label}: model exchange ended at states {x:?}"));
                }
            }
        }
        if i + 1 == first {
            after_first = rss_kib()?;
        }
    }
    let end = rss_kib()?;
    let what = match lifetime {
        Lifetime::CoSimulation => "instantiate/setup/init/doStep/free",
        Lifetime::ModelExchange => "model-exchange instantiate/init/event/10 steps/free",
    };
    println!(
        "{label}: {n} {what} cycles in {:.1} s; RSS {after_first} KiB after {first}, {end} KiB \
         after {n} ({:+} KiB)",
        t0.elapsed().as_secs_f64(),
        end as i64 - after_first as i64
    );
    Ok((after_first, end))
}

/// The soak run; `Ok(false)` if the resident set grew beyond the limit.
pub fn run(o: &Options) -> Result<bool, String> {
    if o.cycles < 1000 || o.load_cycles < 10 {
        return Err("soak: --cycles must be at least 1000 and --load-cycles at least 10".into());
    }
    let plant = Fmu::load(&o.fmu_dir.join(PLANT.archive_name()))?;
    let ctrl = Fmu::load(&o.fmu_dir.join(CONTROLLER.archive_name()))?;

    let t0 = Instant::now();
    let setup = Setup {
        t_end: o.t_end,
        ..Setup::paper(ControlCase::MassEstimator, 1e-3)
    };
    let trace = cosimulate(&plant, &ctrl, &setup, &mut |_| {})?;
    let s = Summary::of(&trace);
    println!(
        "co-simulation, case V, {} s at h = 1 ms: {} points in {:.1} s, max |e| = {:.6e} m, \
         M_hat(end) = {:.6} kg",
        o.t_end,
        trace.rows.len(),
        t0.elapsed().as_secs_f64(),
        s.max_abs_e,
        s.m_hat_final
    );
    if !(s.max_abs_e.is_finite() && s.m_hat_final.is_finite()) {
        return Err("the co-simulation produced non-finite figures".into());
    }

    let mut ok = true;
    let mut judge = |label: &str, what: &str, (a, b): (u64, u64)| {
        if o.rss_limit_kib > 0 && b > a + o.rss_limit_kib {
            eprintln!(
                "soak: {label}: RSS grew by {} KiB over the {what} (limit {} KiB)",
                b - a,
                o.rss_limit_kib
            );
            ok = false;
        }
    };
    for (fmu, label) in [
        (&plant, PLANT.model_identifier()),
        (&ctrl, CONTROLLER.model_identifier()),
    ] {
        let anchor = fmu.start(&format!("{label}-anchor"), &[])?;
        let r = cycles(fmu, label, (o.cycles, 1000), Lifetime::CoSimulation)?;
        judge(label, "instance cycles", r);
        if !fmu.has_model_exchange() {
            return Err(format!("{label} declares no model exchange"));
        }
        let me_label = format!("{label} (model exchange)");
        let r = cycles(fmu, &me_label, (o.cycles, 1000), Lifetime::ModelExchange)?;
        judge(&me_label, "model-exchange cycles", r);
        drop(anchor);
    }
    for (fmu, label) in [
        (&plant, PLANT.model_identifier()),
        (&ctrl, CONTROLLER.model_identifier()),
    ] {
        let label = format!("{label} (binary loaded and unloaded each cycle)");
        let r = cycles(
            fmu,
            &label,
            (o.load_cycles, o.load_cycles / 10),
            Lifetime::CoSimulation,
        )?;
        judge(&label, "load/unload cycles", r);
    }
    Ok(ok)
}
