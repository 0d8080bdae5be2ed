//! The report's notes: the readings of the paper the results rest on (the controller's
//! defaults), and what the numbers show beyond the ranking.

use super::format::num;
use crate::master::closed_loop::{Trace, col};
use crate::paper::results::CaseResult;
use fmu_controller::params::{ControlCase, ControllerParams, MassRegressor, MeasurementHold};
use fmu_controller::spr;
use fmu_plant::model::PlantParams;
use std::fmt::Write as _;

/// The default readings, then the observations.
pub(super) fn section(s: &mut String, results: &[CaseResult]) {
    let c = ControllerParams::default();
    let p = PlantParams::default();
    s.push_str("## Notes: readings the results rest on\n\n");
    s.push_str(
        "The paper leaves these open; each is a parameter of the controller FMU, and these \
         results use its default (README, section Readings of the paper).\n\n",
    );
    let notes = [
        format!(
            "σ1 = {} N s/m = sqrt(1e5): Table 1 prints sqrt(1000,000); the source it cites \
             (Canudas de Wit et al. 1995) uses sqrt(1e5).",
            num(p.lugre.sigma1)
        ),
        format!(
            "E(s) of eq 31 is never given: a constant gain E = {}.",
            num(c.E)
        ),
        format!(
            "Ki/(τ s + 1) is taken as printed, a first-order lag on e (τ = {} s), not an \
             integrator: H(s) has no integral action.",
            num(c.tau)
        ),
        format!(
            "The observer gain k of eq 8/16 is never given: k = {} is assumed. The results depend \
             strongly on it (`lugre-servo sweep` varies it).",
            num(c.k)
        ),
        "Case IV scales H(s) by M_hat = M(0)/θ1_hat, the mass the normal-force estimate \
         implies; cases I-III use M(0)."
            .to_owned(),
        regressor_note(c.mass_regressor),
        format!(
            "The filtered model z_m of eq 18-19 {} the σ2 v term of F.",
            if c.z_m_includes_sigma2 {
                "includes"
            } else {
                "leaves out, as printed,"
            }
        ),
        format!(
            "Initial values: z_hat(0) = {}, θ1_hat(0) = {}, θ2_hat(0) = {} (1/M(0)); projection of \
             the estimates: {}.",
            num(c.z_hat0),
            num(c.theta1_hat0),
            num(c.theta2_hat0),
            if c.theta1_projection.enabled || c.theta2_projection.enabled {
                "on"
            } else {
                "off"
            }
        ),
        "Case I runs no friction observer: its F_hat is 0, so its F - F_hat is F.".to_owned(),
        hold_note(c.measurement_hold),
        format!("Stability condition: {}.", spr::check_spr(&c)),
    ];
    for n in notes {
        let _ = writeln!(s, "- {n}");
    }
    s.push('\n');
    observations(s, results);
}

fn regressor_note(r: MassRegressor) -> String {
    let what = match r {
        MassRegressor::NetForce => {
            "φ = u - F_hat, the net force that eq 24's ideal-compensator assumption M a = u - F \
             implies; φ = u as eq 28 is printed is the option `ControlInput`"
        }
        MassRegressor::ControlInput => {
            "φ = u as eq 28 is printed; the net force u - F_hat that eq 24's ideal-compensator \
             assumption implies is the option `NetForce`"
        }
    };
    format!("Case V's mass estimator (eq 28) uses the regressor {what}.")
}

fn hold_note(h: MeasurementHold) -> String {
    let what = match h {
        MeasurementHold::Extrapolated => {
            "extrapolated from the sampled x, v, a (x_k + v_k dt + a_k dt²/2, v_k + a_k dt)"
        }
        MeasurementHold::Held => "held at their sampled values (zero-order hold)",
    };
    format!("Between communication points the controller sees x and v {what}.")
}

/// What the numbers show beyond the ranking, computed from them.
fn observations(s: &mut String, results: &[CaseResult]) {
    s.push_str("## Observations\n\n");
    let first_load = results.iter().find_map(|r| first_change(&r.trace, "M"));
    if let (Some(r), Some(t1)) = (
        results
            .iter()
            .find(|r| r.case == ControlCase::FixedCompensator),
        first_load,
    ) {
        let _ = writeln!(
            s,
            "- Case II: IRMS 10 s = {} m, IRMS 30 s = {} m. Until the first load step (t = {} s) \
             the plant has M = M(0) and θ = 1, exactly the parameters its fixed observer assumes.",
            num(r.summary.irms10),
            num(r.summary.irms30),
            num(t1)
        );
    }
    if let Some(t1) = first_load {
        for r in results
            .iter()
            .filter(|r| first_change(&r.trace, "theta1_hat").is_some())
        {
            let low = column_before(&r.trace, "theta1_hat", t1).fold(f64::INFINITY, f64::min);
            let truth = column_before(&r.trace, "theta", t1).fold(f64::NAN, |_, v| v);
            let _ = writeln!(
                s,
                "- Case {}: θ1_hat falls to {} before the first load step, while θ = {} there.",
                r.case.roman(),
                num(low),
                num(truth)
            );
        }
    }
    for r in results
        .iter()
        .filter(|r| first_change(&r.trace, "M_hat").is_some())
    {
        if let Some(last) = r.trace.rows.last() {
            let (m, m_hat) = (last[col("M")], last[col("M_hat")]);
            let _ = writeln!(
                s,
                "- Case {}: M_hat = {} kg at the end against M = {} kg ({:+.1}%).",
                r.case.roman(),
                num(m_hat),
                num(m),
                100.0 * (m_hat - m) / m
            );
        }
    }
    s.push('\n');
}

/// The first time at which `column` differs from its initial value.
fn first_change(trace: &Trace, column: &str) -> Option<f64> {
    let (ic, it) = (col(column), col("t"));
    let first = trace.rows.first()?[ic];
    trace
        .rows
        .iter()
        .find(|r| (r[ic] - first).abs() > 1e-12 * first.abs().max(1.0))
        .map(|r| r[it])
}

/// `column` over the points with t < `t_end`.
fn column_before<'a>(trace: &'a Trace, column: &str, t_end: f64) -> impl Iterator<Item = f64> + 'a {
    let (ic, it) = (col(column), col("t"));
    trace
        .rows
        .iter()
        .take_while(move |r| r[it] < t_end)
        .map(move |r| r[ic])
}
