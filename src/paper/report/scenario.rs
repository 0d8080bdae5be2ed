//! The report's scenario section: Table 1 as the FMUs' defaults, the load schedule, the
//! reference and the run.

use super::format::num;
use crate::paper::results::{CaseResult, end_time};
use fmu_controller::params::ControllerParams;
use fmu_plant::model::PlantParams;
use std::fmt::Write as _;

/// Parameters, load, reference and run of `results` at step `h`.
pub(super) fn section(s: &mut String, results: &[CaseResult], h: f64) {
    let p = PlantParams::default();
    let c = ControllerParams::default();
    let l = &p.lugre;
    let pi = std::f64::consts::PI;
    s.push_str("## Scenario\n\n");
    s.push_str("Parameters (the paper's Table 1; the defaults of both FMUs):\n\n");
    s.push_str("| parameter | value | parameter | value |\n|---|---|---|---|\n");
    let rows = [
        ("σ0", format!("{} N/m", num(l.sigma0)), "γ1", num(c.gamma1)),
        (
            "σ1",
            format!("{} N s/m", num(l.sigma1)),
            "γ2",
            num(c.gamma2),
        ),
        ("σ2", format!("{} N s/m", num(l.sigma2)), "Kp", num(c.Kp)),
        ("Fc", format!("{} N", num(l.fc)), "Kd", num(c.Kd)),
        ("Fs", format!("{} N", num(l.fs)), "Ki", num(c.Ki)),
        (
            "vs",
            format!("{} m/s", num(l.vs)),
            "τ",
            format!("{} s", num(c.tau)),
        ),
        ("M(0)", format!("{} kg", num(p.m0)), "E", num(c.E)),
    ];
    for (a, va, b, vb) in rows {
        let _ = writeln!(s, "| {a} | {va} | {b} | {vb} |");
    }
    s.push_str("\nLoad (scenario (i)): ");
    s.push_str(&mass_schedule(&p, end_time(results)));
    let _ = writeln!(
        s,
        "\n\nReference (scenario (ii)): xd(t) = {} + {} sin({} π t + {} π) m.\n",
        num(c.ref_offset),
        num(c.ref_amplitude),
        num(c.ref_omega / pi),
        num(c.ref_phase / pi)
    );
    let cases: Vec<&str> = results.iter().map(|r| r.case.roman()).collect();
    let _ = writeln!(
        s,
        "Run: cases {}, t from 0 to {} s, communication step h = {} s ({} points per case).\n",
        cases.join(", "),
        num(end_time(results)),
        num(h),
        results[0].trace.rows.len()
    );
}

/// "M = 1 kg for 0 <= t < 10 s, 2 kg for ..." from the plant's load schedule.
fn mass_schedule(p: &PlantParams, t_end: f64) -> String {
    let mut times: Vec<f64> = p
        .load
        .steps
        .iter()
        .filter(|s| s.mass != 0.0 && s.time > 0.0 && s.time < t_end)
        .map(|s| s.time)
        .collect();
    times.sort_by(f64::total_cmp);
    let mut bounds = vec![0.0];
    bounds.extend(times);
    bounds.push(t_end);
    let pieces: Vec<String> = bounds
        .windows(2)
        .map(|w| {
            let m = p.load.mass(p.m0, w[0], 0.0);
            format!("{} kg for {} ≤ t < {} s", num(m), num(w[0]), num(w[1]))
        })
        .collect();
    format!("M(t) = {}.", pieces.join(", "))
}
