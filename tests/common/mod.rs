//! Shared by the integration tests: the packaged FMUs (built once per test binary), a log
//! capture for the messages the FMUs send through the `fmi` importer's logger, and a small
//! master on the `fmi` crate.
#![allow(dead_code)]

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

/// The folder with freshly packaged .fmu archives (packaging builds the cdylibs first, since
/// `cargo test` does not build sibling cdylibs by itself).
pub fn fmu_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = lugre_servo::package::target_dir()
            .expect("the workspace")
            .join("fmu-test");
        lugre_servo::package::package_all(&dir).expect("packaging the FMUs");
        dir
    })
    .clone()
}

pub fn fmu_path(model_identifier: &str) -> PathBuf {
    fmu_dir().join(format!("{model_identifier}.fmu"))
}

pub fn import(model_identifier: &str) -> Fmi2Import {
    init_log_capture();
    fmi::import::from_path::<Fmi2Import>(fmu_path(model_identifier)).expect("importing the FMU")
}

struct Capture;

static LINES: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        // fmi-sys's logger bridge puts the instance name in the target.
        if record.module_path() == Some("logger") {
            LINES
                .lock()
                .unwrap()
                .push((record.target().to_owned(), record.args().to_string()));
        }
    }
    fn flush(&self) {}
}

pub fn init_log_capture() {
    static INIT: OnceLock<()> = OnceLock::new();
    INIT.get_or_init(|| {
        log::set_boxed_logger(Box::new(Capture)).expect("one logger");
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// Every message logged so far by the instance named `instance`.
pub fn log_lines(instance: &str) -> Vec<String> {
    LINES
        .lock()
        .unwrap()
        .iter()
        .filter(|(i, _)| i == instance)
        .map(|(_, m)| m.clone())
        .collect()
}

/// Every message logged so far by `instance`, removed from the capture (so that a test with
/// many instances does not scan an ever longer list).
pub fn take_log_lines(instance: &str) -> Vec<String> {
    let mut lines = LINES.lock().unwrap();
    let (mine, rest) = std::mem::take(&mut *lines)
        .into_iter()
        .partition::<Vec<_>, _>(|(i, _)| i == instance);
    *lines = rest;
    mine.into_iter().map(|(_, m)| m).collect()
}

/// Asserts that `instance` logged a line containing `needle`.
pub fn assert_logged(instance: &str, needle: &str) {
    let lines = log_lines(instance);
    assert!(
        lines.iter().any(|l| l.contains(needle)),
        "instance {instance} logged no line with {needle:?}; it logged {lines:#?}"
    );
}

/// A unique instance name per call, so parallel tests read only their own log lines.
pub fn unique_name(prefix: &str) -> String {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    format!("{prefix}-{}", N.fetch_add(1, Ordering::Relaxed))
}

/// Value reference of the variable `name` in the imported description.
pub fn vr(import: &Fmi2Import, name: &str) -> u32 {
    use fmi::traits::FmiImport;
    import
        .model_description()
        .model_variables
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// Instantiates, sets `params` (name, value), and initializes at t = 0.
pub fn start(import: &Fmi2Import, name: &str, params: &[(&str, f64)]) -> InstanceCS {
    let mut inst = import
        .instantiate_cs(name, false, true)
        .expect("instantiate");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    for &(n, x) in params {
        inst.set_real(&[vr(import, n)], &[x])
            .expect("set parameter");
    }
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    inst
}

pub fn get(inst: &mut InstanceCS, vr: u32) -> f64 {
    let mut x = [0.0];
    inst.get_real(&[vr], &mut x).expect("get_real");
    x[0]
}

pub fn step(inst: &InstanceCS, t: f64, h: f64) {
    inst.do_step(t, h, true).expect("do_step");
}

pub mod me;
pub mod raw;
