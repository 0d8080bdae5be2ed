//! Steps the packaged plant FMU alone under an open-loop force, through the `fmi` importer, and
//! writes every output at every communication point. The fmpy checks run the same input
//! through fmpy and compare with this.

use crate::profiles::Profile;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use std::fmt::Write as _;
use std::path::Path;

/// Output columns, in the order written.
pub const COLUMNS: [&str; 8] = ["u", "x", "v", "a", "F", "z", "M", "theta"];

/// Communication point k of a run from 0 with step h, computed as fmpy does (start + k h), so
/// both masters pass the same currentCommunicationPoint.
pub fn communication_point(k: usize, h: f64) -> f64 {
    k as f64 * h
}

/// Runs the plant FMU at `fmu` from 0 to `t_end` with step `h` under `profile`; returns CSV
/// text with a header `t,u,x,...` and one row per communication point (t = 0 included).
pub fn run(fmu: &Path, profile: Profile, h: f64, t_end: f64) -> Result<String, String> {
    if !(h > 0.0 && t_end > 0.0 && h.is_finite() && t_end.is_finite()) {
        return Err(format!(
            "need h > 0 and t_end > 0, got h = {h}, t_end = {t_end}"
        ));
    }
    let import = fmi::import::from_path::<Fmi2Import>(fmu)
        .map_err(|e| format!("cannot import {}: {e}", fmu.display()))?;
    let vrs: Vec<u32> = COLUMNS
        .iter()
        .map(|name| {
            import
                .model_description()
                .model_variables
                .variables
                .iter()
                .find(|v| v.name == *name)
                .map(|v| v.value_reference)
                .ok_or_else(|| format!("{} has no variable {name}", fmu.display()))
        })
        .collect::<Result<_, _>>()?;
    let mut inst = import
        .instantiate_cs("open-loop", false, false)
        .map_err(|e| format!("instantiate: {e}"))?;
    inst.setup_experiment(None, 0.0, None)
        .map_err(|e| format!("setup: {e}"))?;
    inst.enter_initialization_mode()
        .map_err(|e| format!("init: {e}"))?;
    inst.exit_initialization_mode()
        .map_err(|e| format!("init: {e}"))?;
    let n = (t_end / h).round() as usize;
    let mut csv = String::from("t");
    for c in COLUMNS {
        csv.push(',');
        csv.push_str(c);
    }
    csv.push('\n');
    let mut row = vec![0.0; COLUMNS.len()];
    for k in 0..=n {
        let t = communication_point(k, h);
        inst.set_real(&vrs[..1], &[profile.force(t)])
            .map_err(|e| format!("set u: {e}"))?;
        inst.get_real(&vrs, &mut row)
            .map_err(|e| format!("get: {e}"))?;
        write!(csv, "{t:?}").expect("String");
        for x in &row {
            write!(csv, ",{x:?}").expect("String");
        }
        csv.push('\n');
        if k < n {
            let next = communication_point(k + 1, h);
            inst.do_step(t, next - t, true)
                .map_err(|e| format!("doStep at t = {t}: {e}"))?;
        }
    }
    Ok(csv)
}
