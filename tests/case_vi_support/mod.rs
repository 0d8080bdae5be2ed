//! What the case VI tests share: a co-simulation of the packaged FMUs with parameters by name,
//! and the targets of case VI checked on a trace.
#![allow(dead_code)]

use crate::common;
use fmu_controller::params::ControlCase;
use lugre_servo::master::closed_loop::{self, Setup, Summary, Trace, case_value};
use lugre_servo::master::importer::{Fmu, Value};
use lugre_servo::paper::settling::{Settling, settling};

pub const VI: ControlCase = ControlCase::MassFrictionEstimator;

pub fn fmus() -> (Fmu, Fmu) {
    let plant = Fmu::load(&common::fmu_path("LuGreMover")).expect("plant FMU");
    let controller = Fmu::load(&common::fmu_path("AdaptiveController")).expect("controller FMU");
    (plant, controller)
}

/// The paper's scenario for `case` at step `h`, with plant parameters changed by name.
pub fn cosimulate(case: ControlCase, h: f64, plant: &[(&str, f64)]) -> Trace {
    let (p, c) = fmus();
    let mut setup = Setup::paper(case, h);
    setup.plant = plant
        .iter()
        .map(|&(n, x)| (n.to_owned(), Value::Real(x)))
        .collect();
    setup.controller = vec![("case".into(), case_value(case))];
    closed_loop::cosimulate(&p, &c, &setup, &mut |_| {}).expect("co-simulation")
}

/// The mass targets: within 5 % of the true mass within `settle` s after each change, and within
/// `last` (relative) at the end of every stretch.
pub fn assert_mass_follows(label: &str, trace: &Trace, settle: f64, last: f64) -> Vec<Settling> {
    let s = settling(trace, 0.05);
    assert!(!s.is_empty(), "{label}: no load step");
    for step in &s {
        let within = step.within.unwrap_or(f64::INFINITY);
        assert!(within <= settle, "{label}: {step:?}");
        assert!(step.final_rel_error <= last, "{label}: {step:?}");
    }
    s
}

pub fn summary(trace: &Trace) -> Summary {
    Summary::of(trace)
}
