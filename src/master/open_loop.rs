//! Steps the packaged plant FMU alone under an open-loop force, through the `fmi` importer, and
//! writes every output at every communication point. The fmpy checks run the same input
//! through fmpy and compare with this.

use super::importer::Fmu;
use super::profiles::Profile;
use super::{Slave, communication_point, step_size, steps};
use std::path::Path;

/// Output columns, in the order written (after `t`).
pub const COLUMNS: [&str; 8] = ["u", "x", "v", "a", "F", "z", "M", "theta"];

/// Runs the plant FMU at `fmu` from 0 to `t_end` with step `h` under `profile`; returns CSV
/// text with a header `t,u,x,...` and one row per communication point (t = 0 included).
pub fn run(fmu: &Path, profile: Profile, h: f64, t_end: f64) -> Result<String, String> {
    let n = steps(h, t_end)?;
    let plant = Fmu::load(fmu)?;
    let vrs = plant.reals(&COLUMNS)?;
    let mut inst = plant.start("open-loop", &[])?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    let header = std::iter::once("t").chain(COLUMNS);
    csv.write_record(header).map_err(|e| e.to_string())?;
    let mut row = [0.0; COLUMNS.len()];
    for k in 0..=n {
        let t = communication_point(k, h);
        inst.set_real(&vrs[..1], &[profile.force(t)])?;
        inst.get_real(&vrs, &mut row)?;
        let fields = std::iter::once(t).chain(row).map(|x| format!("{x:?}"));
        csv.write_record(fields).map_err(|e| e.to_string())?;
        if k < n {
            inst.do_step(t, step_size(k, h))?;
        }
    }
    let bytes = csv.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}
