//! report.md for the paper command: the scenario, the figures of merit of every case, a check of
//! the paper's claim about case V, the co-simulation against the continuous loop, links to the
//! figures, and the default readings the results rest on. Every number is computed from the
//! results (or the parameter defaults they were run with), never typed in.

use super::plots::FIGURES;
use super::ranking::ranking;
use crate::master::closed_loop::{Trace, col};
use crate::paper::CaseResult;
use fmu_controller::params::{ControlCase, ControllerParams, MassRegressor, MeasurementHold};
use fmu_controller::spr;
use fmu_plant::model::PlantParams;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The case the paper proposes (V, adaptive controller with mass estimator).
const PROPOSED: ControlCase = ControlCase::MassEstimator;

/// Writes `out`/report.md for `results` co-simulated at communication step `h`.
pub fn write_report(out: &Path, results: &[CaseResult], h: f64) -> Result<PathBuf, String> {
    if results.is_empty() {
        return Err("no results to report".into());
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join("report.md");
    std::fs::write(&path, render(results, h))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

/// The text of report.md.
pub fn render(results: &[CaseResult], h: f64) -> String {
    let mut s =
        String::from("# The paper's simulation (sec. 4), co-simulated from the two FMUs\n\n");
    s.push_str(
        "Written by `lugre-servo paper`: the plant FMU (LuGreMover) and the controller FMU \
         (AdaptiveController) stepped together by a Gauss-Seidel master. The CSV files beside \
         this report hold every signal at every communication point.\n\n",
    );
    scenario(&mut s, results, h);
    summary_table(&mut s, results);
    claim_section(&mut s, results);
    deviation_table(&mut s, results);
    figures_section(&mut s);
    notes_section(&mut s, results);
    s
}

/// `x` to 4 significant digits without trailing zeros, in plain notation where that stays short.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "n/a".into()
        } else {
            x.to_string()
        };
    }
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor();
    if (-3.0..5.0).contains(&magnitude) {
        let decimals = (3.0 - magnitude).max(0.0) as usize;
        trim_zeros(&format!("{x:.decimals$}")).to_owned()
    } else {
        let s = format!("{x:.3e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{exponent}", trim_zeros(mantissa))
    }
}

/// "1.500" -> "1.5", "2.000" -> "2"; integers unchanged.
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

fn end_time(results: &[CaseResult]) -> f64 {
    results
        .iter()
        .filter_map(|r| r.trace.rows.last().map(|row| row[col("t")]))
        .fold(0.0, f64::max)
}

fn scenario(s: &mut String, results: &[CaseResult], h: f64) {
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

fn summary_table(s: &mut String, results: &[CaseResult]) {
    s.push_str("## Figures of merit\n\n");
    s.push_str(
        "IRMS T = sqrt((1/T) ∫₀ᵀ e² dt) (trapezoid rule on the communication points); estimates \
         at the last point; RMS of the friction estimate error F - F_hat over the whole run.\n\n",
    );
    s.push_str(
        "| case | IRMS 10 s [m] | IRMS 20 s [m] | IRMS 30 s [m] | max abs(e) [m] | M_hat end [kg] \
         | θ1_hat end | θ2_hat end [1/kg] | RMS(F - F_hat) [N] |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let m = &r.summary;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.case.roman(),
            num(m.irms10),
            num(m.irms20),
            num(m.irms30),
            num(m.max_abs_e),
            num(m.m_hat_final),
            num(m.theta1_hat_final),
            num(m.theta2_hat_final),
            num(m.friction_err_rms)
        );
    }
    if let Some(last) = results[0].trace.rows.last() {
        let _ = writeln!(
            s,
            "\nTrue values at the end: M = {} kg, θ = M(0)/M = {}, 1/M = {} 1/kg.\n",
            num(last[col("M")]),
            num(last[col("theta")]),
            num(1.0 / last[col("M")])
        );
    }
}

/// Whether the paper's claim (case V has the smallest integrated RMS error at the final time)
/// holds for a ranking.
#[derive(Clone, Debug, PartialEq)]
pub enum Claim {
    Agrees,
    /// Another case is smaller: `best`, and V's IRMS over the best one's.
    Disagrees {
        best: ControlCase,
        ratio: f64,
    },
    Undecidable(String),
}

/// Checks the claim on a [`ranking`]: V must be strictly smaller than every other case.
pub fn claim_at_final(ranked: &[(ControlCase, f64)]) -> Claim {
    let Some(&(_, v)) = ranked.iter().find(|r| r.0 == PROPOSED) else {
        return Claim::Undecidable("case V was not run".into());
    };
    if !v.is_finite() {
        return Claim::Undecidable("case V has no IRMS at that time".into());
    }
    // The ranking is sorted, so the first finite other case is the best of the others.
    let Some(&(best, other)) = ranked.iter().find(|r| r.0 != PROPOSED && r.1.is_finite()) else {
        return Claim::Undecidable("no other case to compare with".into());
    };
    if v < other {
        Claim::Agrees
    } else {
        Claim::Disagrees {
            best,
            ratio: v / other,
        }
    }
}

/// Where one case leads over time: over the communication points with t > 0 (at t = 0 every
/// IRMS is |e(0)|), the share at which its IRMS is strictly the smallest, and the time from which
/// it stays so to the end (None if it is not the smallest at the end).
#[derive(Clone, Debug, PartialEq)]
pub struct Lead {
    pub share: f64,
    pub since: Option<f64>,
}

/// The [`Lead`] of `case`; None unless it and another case were run on the same time grid.
pub fn lead(traces: &[(ControlCase, &Trace)], case: ControlCase) -> Option<Lead> {
    let (_, mine) = traces.iter().find(|(c, _)| *c == case)?;
    let others: Vec<&Trace> = traces
        .iter()
        .filter(|(c, _)| *c != case)
        .map(|(_, t)| *t)
        .collect();
    let n = mine.rows.len();
    if others.is_empty() || n < 2 || others.iter().any(|t| t.rows.len() != n) {
        return None;
    }
    let (it, ii) = (col("t"), col("irms"));
    let leads = |k: usize| {
        let v = mine.rows[k][ii];
        others.iter().all(|o| v < o.rows[k][ii])
    };
    let count = (1..n).filter(|&k| leads(k)).count();
    let first_of_final_run = (1..n).rev().take_while(|&k| leads(k)).last();
    Some(Lead {
        share: count as f64 / (n - 1) as f64,
        since: first_of_final_run.map(|k| mine.rows[k][it]),
    })
}

fn claim_section(s: &mut String, results: &[CaseResult]) {
    s.push_str("## The paper's claim: case V has the smallest integrated RMS error\n\n");
    let t_end = num(end_time(results));
    let irms: Vec<(ControlCase, f64)> =
        results.iter().map(|r| (r.case, r.summary.irms30)).collect();
    let ranked = ranking(&irms);
    let _ = writeln!(
        s,
        "Measured ranking by IRMS at {t_end} s (smallest first):\n"
    );
    for (i, (case, v)) in ranked.iter().enumerate() {
        let _ = writeln!(s, "{}. case {}: {} m", i + 1, case.roman(), num(*v));
    }
    s.push('\n');
    let verdict = match claim_at_final(&ranked) {
        Claim::Agrees => format!(
            "**Agrees** with the paper at the final time: case V has the smallest IRMS at {t_end} s."
        ),
        Claim::Disagrees { best, ratio } => format!(
            "**Does not agree** with the paper at the final time: case {} has the smallest IRMS at \
             {t_end} s; case V's is {} times that.",
            best.roman(),
            num(ratio)
        ),
        Claim::Undecidable(why) => format!("The claim cannot be checked on this run: {why}."),
    };
    s.push_str(&verdict);
    s.push_str("\n\n");
    let traces: Vec<(ControlCase, &Trace)> = results.iter().map(|r| (r.case, &r.trace)).collect();
    if let Some(l) = lead(&traces, PROPOSED) {
        let tail = match l.since {
            Some(t) => format!("and stays the smallest from t = {} s to the end", num(t)),
            None => "and is not the smallest at the end".into(),
        };
        let _ = writeln!(
            s,
            "Over time (Fig. 12, \"until the final time\"): case V's IRMS is the smallest at {}% of \
             the communication points with t > 0, {tail}.\n",
            num(100.0 * l.share)
        );
    }
}

fn deviation_table(s: &mut String, results: &[CaseResult]) {
    s.push_str("## Co-simulation against the continuous loop\n\n");
    s.push_str(
        "The same closed loop integrated as one continuous system (tight tolerance) and sampled \
         at the same points: how far the sampled co-simulation lies from it.\n\n",
    );
    s.push_str(
        "| case | IRMS 30 s co-sim [m] | IRMS 30 s continuous [m] | relative difference \
         | max abs(dx) [m] | max abs(de) [m] |\n|---|---|---|---|---|---|\n",
    );
    for r in results {
        let d = &r.deviation;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:+.3}% | {} | {} |",
            r.case.roman(),
            num(r.summary.irms30),
            num(d.irms30_continuous),
            100.0 * d.irms30_rel,
            num(d.max_abs_dx),
            num(d.max_abs_de)
        );
    }
    let worst = results.iter().max_by(|a, b| {
        a.deviation
            .irms30_rel
            .abs()
            .total_cmp(&b.deviation.irms30_rel.abs())
    });
    if let Some(w) = worst {
        let _ = writeln!(
            s,
            "\nLargest relative IRMS difference: case {}, {:.3}%.\n",
            w.case.roman(),
            100.0 * w.deviation.irms30_rel.abs()
        );
    }
}

fn figures_section(s: &mut String) {
    s.push_str("## Figures\n\n");
    for (file, caption) in FIGURES {
        let _ = writeln!(s, "- [{caption}]({file})");
    }
    s.push('\n');
}

fn notes_section(s: &mut String, results: &[CaseResult]) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::testdata;
    use ControlCase::*;

    /// Case `n` (1-5).
    fn c(n: i64) -> ControlCase {
        ControlCase::from_index(n).unwrap()
    }

    #[test]
    fn the_claim_needs_case_v_strictly_smallest() {
        let check = |irms: &[(ControlCase, f64)]| claim_at_final(&ranking(irms));
        assert_eq!(
            check(&[(c(1), 0.3), (c(4), 0.02), (c(5), 0.01)]),
            Claim::Agrees
        );
        assert_eq!(
            check(&[(c(1), 0.3), (c(4), 0.01), (c(5), 0.02)]),
            Claim::Disagrees {
                best: AdaptiveScaledGain,
                ratio: 2.0
            }
        );
        // A tie is not "smaller than the others".
        assert!(matches!(
            check(&[(c(3), 0.01), (c(5), 0.01)]),
            Claim::Disagrees {
                best: AdaptiveCompensator,
                ..
            }
        ));
        assert!(matches!(
            check(&[(c(1), 0.3), (c(4), 0.01)]),
            Claim::Undecidable(_)
        ));
        assert!(matches!(
            check(&[(c(1), 0.3), (c(5), f64::NAN)]),
            Claim::Undecidable(_)
        ));
        assert!(matches!(check(&[(c(5), 0.01)]), Claim::Undecidable(_)));
    }

    #[test]
    fn the_lead_over_time_is_found_from_the_irms_traces() {
        // The same error shape, V's twice as large: the other case leads at every t > 0.
        let (v, other) = (
            testdata::result(5, 1.0, 0.01, 4.0),
            testdata::result(4, 0.5, 0.01, 4.0),
        );
        let traces = [
            (MassEstimator, &v.trace),
            (AdaptiveScaledGain, &other.trace),
        ];
        let l = lead(&traces, MassEstimator).expect("comparable");
        assert_eq!(l.since, None);
        assert!(l.share == 0.0, "{}", l.share);
        let l = lead(&traces, AdaptiveScaledGain).expect("comparable");
        assert_eq!(l.since, Some(0.01));
        assert!((l.share - 1.0).abs() < 1e-12);
        assert_eq!(
            lead(&traces[..1], MassEstimator),
            None,
            "nothing to compare with"
        );
        let short = testdata::result(4, 0.5, 0.01, 2.0);
        assert_eq!(
            lead(
                &[
                    (MassEstimator, &v.trace),
                    (AdaptiveScaledGain, &short.trace)
                ],
                MassEstimator
            ),
            None
        );
    }

    #[test]
    fn numbers_are_short_and_exact_enough() {
        assert_eq!(num(1e5), "1e5");
        assert_eq!(num(316.227766), "316.2");
        assert_eq!(num(0.4), "0.4");
        assert_eq!(num(0.009399961), "0.0094");
        assert_eq!(num(3.576391895e-6), "3.576e-6");
        assert_eq!(num(-0.5010886), "-0.5011");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(f64::NAN), "n/a");
    }

    #[test]
    fn the_report_holds_the_tables_the_verdict_and_the_links() {
        let results: Vec<CaseResult> = [(1, 0.3), (2, 0.1), (4, 0.01), (5, 0.02)]
            .iter()
            .map(|&(c, s)| testdata::result(c, s, 0.01, 30.0))
            .collect();
        let text = render(&results, 0.01);
        for r in &results {
            let m = &r.summary;
            let row = format!(
                "| {} | {} | {} | {} | {} |",
                r.case.roman(),
                num(m.irms10),
                num(m.irms20),
                num(m.irms30),
                num(m.max_abs_e)
            );
            assert!(text.contains(&row), "no summary row {row}");
            let dev = format!(
                "| {} | {} | {} |",
                r.case.roman(),
                num(m.irms30),
                num(r.deviation.irms30_continuous)
            );
            assert!(text.contains(&dev), "no deviation row {dev}");
        }
        assert!(text.contains("**Does not agree**"));
        assert!(text.contains("case IV has the smallest IRMS"));
        assert!(text.contains("1. case IV: "));
        for (file, _) in FIGURES {
            assert!(text.contains(&format!("]({file})")), "no link to {file}");
        }
        assert!(text.contains("k = 1 is assumed"));
        assert!(text.contains("communication step h = 0.01 s"));
    }

    #[test]
    fn the_report_agrees_when_case_v_is_smallest() {
        let results: Vec<CaseResult> = [(3, 0.02), (5, 0.01)]
            .iter()
            .map(|&(c, s)| testdata::result(c, s, 0.01, 30.0))
            .collect();
        let text = render(&results, 0.01);
        assert!(text.contains("**Agrees**"));
        assert!(text.contains("stays the smallest from t = 0.01 s to the end"));
    }
}
