//! The harness's report as markdown: the plant table, the scenario table, and the three targets
//! judged on them.

use super::harness::ACCURACY_TARGET;
use super::rows::{PlantRow, ScenarioRow};
use super::scenario_rows::STEPPING_PLAIN;
use std::fmt::Write as _;

/// Everything the report shows. `plant[0]` is the FMU and `scenario[0]` the raw C ABI master:
/// the ratios are to them.
pub struct Report<'a> {
    pub plant: &'a [PlantRow],
    pub scenario: &'a [ScenarioRow],
    pub notes: &'a [String],
    pub t_end: f64,
    pub n_cases: usize,
    /// Substeps of the first-order scheme.
    pub n_first: u32,
    /// Communication steps per case.
    pub n_steps: usize,
}

pub fn render(r: &Report<'_>) -> String {
    let mut s = String::new();
    plant_table(&mut s, r);
    scenario_table(&mut s, r);
    targets(&mut s, r);
    for n in r.notes {
        let _ = writeln!(s, "- note: {n}");
    }
    s
}

fn plant_table(w: &mut String, r: &Report<'_>) {
    let (t_end, n_steps) = (r.t_end, r.n_steps);
    let fmu = &r.plant[0];
    let _ = writeln!(
        w,
        "## Plant doStep, h = 1 ms, thrust of the paper's case V loop ({t_end} s, {n_steps} steps)\n"
    );
    let _ = writeln!(
        w,
        "| implementation | ns per doStep (median) | ratio to (a) | fastest round [ns] | ratio to (a) | max abs(x - x_ref) [m] | substeps per doStep |"
    );
    let _ = writeln!(w, "|---|---:|---:|---:|---:|---:|---:|");
    for row in r.plant {
        let sub = row.substeps.map_or("-".into(), |x| format!("{x:.3}"));
        let _ = writeln!(
            w,
            "| {} | {:.0} | {:.2} | {:.0} | {:.2} | {:.2e} | {sub} |",
            row.name,
            row.ns_per_step,
            row.ns_per_step / fmu.ns_per_step,
            row.ns_min,
            row.ns_min / fmu.ns_min,
            row.max_err
        );
    }
    let _ = writeln!(
        w,
        "\nx_ref: the same open-loop problem (u held over each step) by DOPRI5 at rtol 1e-12.\n"
    );
}

fn scenario_table(w: &mut String, r: &Report<'_>) {
    let (t_end, n_cases) = (r.t_end, r.n_cases);
    // Per 1 ms step of one case, so that rows over different numbers of cases compare.
    let ns_per_step = |row: &ScenarioRow| row.seconds * 1e9 / (r.n_steps * row.cases) as f64;
    let project = ns_per_step(&r.scenario[0]);
    let _ = writeln!(
        w,
        "## Closed loop, paper scenario ({n_cases} of the paper's case(s) x {t_end} s, h = 1 ms)\n"
    );
    let _ = writeln!(
        w,
        "| implementation | cases | wall time [s] (median) | ns per 1 ms step | ratio to project | max abs(x - x_cont) [m] |"
    );
    let _ = writeln!(w, "|---|---:|---:|---:|---:|---:|");
    for row in r.scenario {
        let _ = writeln!(
            w,
            "| {} | {} | {:.4} | {:.0} | {:.3} | {:.2e} |",
            row.name,
            row.cases,
            row.seconds,
            ns_per_step(row),
            ns_per_step(row) / project,
            row.max_dx
        );
    }
    let _ = writeln!(
        w,
        "\nx_cont: the project's continuous reference (lugre_servo::continuous, DOPRI5 rtol 1e-10).\n"
    );
}

/// (1) the FMU against the C RODAS4 at -O2 and at -O3 and (1') the FMI layer's share, (2)
/// against the C first-order scheme at the accuracy target, (4) the closed loop through the C ABI against the
/// same models in plain Rust; then scipy as a comparison (a retired target: it set a 1 ms
/// co-simulation against a loose adaptive solve of a different problem).
fn targets(w: &mut String, r: &Report<'_>) {
    let fmu = &r.plant[0];
    let _ = writeln!(w, "## Targets\n");
    if let Some(c) = r.plant.iter().find(|row| row.name.starts_with("(b)")) {
        let ratio = fmu.ns_per_step / c.ns_per_step;
        let fastest = fmu.ns_min / c.ns_min;
        let by_chunk = ratio_by_chunk(fmu, c);
        let _ = writeln!(
            w,
            "- (1) FMU doStep / C RODAS4 (cc -O2) = {ratio:.3} on the medians, {fastest:.3} on the fastest rounds{by_chunk} (target <= 1.0): {}",
            verdict(ratio <= 1.0)
        );
    }
    // The same target against the C built as a C project's release build commonly is: the
    // harness's reference was -O2 from its first run, and -O3 is not slower.
    if let Some(c3) = r.plant.iter().find(|row| row.name.starts_with("(b, -O3)")) {
        let ratio = fmu.ns_per_step / c3.ns_per_step;
        let by_chunk = ratio_by_chunk(fmu, c3);
        let _ = writeln!(
            w,
            "- (1) against the same C at cc -O3 = {ratio:.3} on the medians{by_chunk} (target <= 1.0): {}",
            verdict(ratio <= 1.0)
        );
    }
    if let Some(p) = r.plant.iter().find(|row| row.name.starts_with("(a')")) {
        let share = (fmu.ns_per_step - p.ns_per_step) / p.ns_per_step;
        let fastest = (fmu.ns_min - p.ns_min) / p.ns_min;
        let by_chunk = paired(fmu, p, |a, b| 100.0 * (a - b) / b).map_or(String::new(), |q| {
            format!(
                "; chunk by chunk {:.1} % (quartiles {:.1}-{:.1} %)",
                q[1], q[0], q[2]
            )
        });
        let _ = writeln!(
            w,
            "- (1') FMI layer (C ABI - plain Rust) / plain Rust = {:.1} % on the medians ({:.0} ns), {:.1} % on the fastest rounds{by_chunk} (target <= 10 %): {}",
            100.0 * share,
            fmu.ns_per_step - p.ns_per_step,
            100.0 * fastest,
            verdict(share <= 0.10)
        );
    }
    if let Some(f) = r.plant.iter().find(|row| row.name.starts_with("(b')")) {
        let ratio = fmu.ns_per_step / f.ns_per_step;
        let ok = ratio <= 0.5 && fmu.max_err <= ACCURACY_TARGET;
        let _ = writeln!(
            w,
            "- (2) at {ACCURACY_TARGET:e} m: FMU ({:.1e} m) / C first-order with {} substeps ({:.1e} m) = {ratio:.3} (target <= 0.5): {}",
            fmu.max_err,
            r.n_first,
            f.max_err,
            verdict(ok)
        );
    }
    let project = &r.scenario[0];
    if let Some(plain) = r.scenario.iter().find(|row| row.name == STEPPING_PLAIN) {
        let ratio = project.seconds / plain.seconds;
        let _ = writeln!(
            w,
            "- (4) closed loop through the raw C ABI / the same models in plain Rust, the master's loops alone = {ratio:.3} (target <= 1.2): {}",
            verdict(ratio <= 1.2)
        );
    }
    let comparable = r
        .scenario
        .iter()
        .filter(|row| row.name.starts_with("(d)") && row.max_dx <= project.max_dx)
        .min_by(|a, b| a.seconds.total_cmp(&b.seconds));
    let _ = match comparable {
        Some(row) => writeln!(
            w,
            "- comparison, not a target: the fastest scipy run at least as accurate as the co-simulation ({:.1e} m <= {:.1e} m), {}, takes {:.3}x the raw C-ABI co-simulation's time (it solves the continuous loop adaptively, the co-simulation is bound to 1 ms communication points)",
            row.max_dx,
            project.max_dx,
            row.name,
            row.seconds / project.seconds,
        ),
        None => writeln!(
            w,
            "- comparison: no scipy run reached the co-simulation's accuracy ({:.1e} m)",
            project.max_dx
        ),
    };
}

/// Target (1)'s ratio `a / b` taken chunk by chunk, as the report's clause (empty if the rows
/// share no chunk).
fn ratio_by_chunk(a: &PlantRow, b: &PlantRow) -> String {
    paired(a, b, |x, y| x / y).map_or(String::new(), |q| {
        format!(
            "; chunk by chunk {:.3} (quartiles {:.3}-{:.3})",
            q[1], q[0], q[2]
        )
    })
}

/// The lower quartile, median and upper quartile of `f(a_k, b_k)` over the chunks both rows
/// took turns in (`None` if they share none): the same steps, timed within a millisecond of
/// each other. Their spread is what the machine does to a ratio at that distance; the verdict
/// stays on the medians of whole rounds.
fn paired(a: &PlantRow, b: &PlantRow, f: impl Fn(f64, f64) -> f64) -> Option<[f64; 3]> {
    let mut v: Vec<f64> = a
        .chunks
        .iter()
        .zip(&b.chunks)
        .map(|(&x, &y)| f(x, y))
        .collect();
    (!v.is_empty()).then(|| crate::driver::quartiles(&mut v))
}

fn verdict(ok: bool) -> &'static str {
    if ok { "met" } else { "MISSED" }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(chunks: &[f64]) -> PlantRow {
        PlantRow {
            name: String::new(),
            ns_per_step: f64::NAN,
            ns_min: f64::NAN,
            chunks: chunks.to_vec(),
            max_err: 0.0,
            substeps: None,
        }
    }

    fn named(name: &str, ns: f64) -> PlantRow {
        PlantRow {
            name: name.into(),
            ns_per_step: ns,
            ns_min: ns,
            chunks: vec![ns; 3],
            max_err: 1e-9,
            substeps: Some(1.0),
        }
    }

    #[test]
    fn target_one_is_judged_against_each_c_build_and_two_against_the_first_order_row() {
        let plant = [
            named("(a) fmu", 420.0),
            named("(a') rust", 390.0),
            named("(b) C RODAS4, same scheme (cc -O2)", 400.0),
            named("(b, -O3) the same C, cc -O3", 350.0),
            named("(b') C first-order scheme", 4200.0),
        ];
        let scenario = [ScenarioRow {
            name: "(a) raw".into(),
            cases: 1,
            seconds: 1.0,
            max_dx: 1e-4,
        }];
        let text = render(&Report {
            plant: &plant,
            scenario: &scenario,
            notes: &[],
            t_end: 1.0,
            n_cases: 1,
            n_first: 7,
            n_steps: 1000,
        });
        let line = |start: &str| {
            text.lines()
                .find(|l| l.starts_with(start))
                .unwrap_or_else(|| panic!("no line {start:?} in\n{text}"))
                .to_owned()
        };
        let o2 = line("- (1) FMU doStep / C RODAS4 (cc -O2) = 1.050 ");
        assert!(o2.ends_with("MISSED"), "{o2}");
        let o3 = line("- (1) against the same C at cc -O3 = 1.200 ");
        assert!(o3.ends_with("MISSED"), "{o3}");
        // The -O3 row is not taken for the first-order one, whose prefix it shares a letter with.
        let first_order = line("- (2) at 1e-6 m:");
        assert!(first_order.contains("= 0.100 "), "{first_order}");
        assert!(line("- (1') FMI layer").contains("7.7 %"));
    }

    #[test]
    fn paired_quartiles_follow_the_chunks_not_the_medians() {
        // The machine slows down over the run and both rows alike: the medians of each row
        // differ by the drift's spread, the per-chunk ratio is exactly 1.1 in every chunk.
        let c: Vec<f64> = (0..9).map(|k| 400.0 + 20.0 * f64::from(k)).collect();
        let fmu: Vec<f64> = c.iter().map(|x| 1.1 * x).collect();
        let q = paired(&row(&fmu), &row(&c), |a, b| a / b).expect("nine chunks");
        assert!(q.iter().all(|r| (r - 1.1).abs() < 1e-12), "{q:?}");
        // Quartiles by linear interpolation: of 1..=5, 2, 3 and 4; of 1..=4, 1.75, 2.5, 3.25.
        let ones = row(&[1.0; 5]);
        let q = paired(&row(&[5.0, 1.0, 4.0, 2.0, 3.0]), &ones, |a, b| a / b).unwrap();
        assert_eq!(q, [2.0, 3.0, 4.0]);
        let q = paired(&row(&[4.0, 1.0, 3.0, 2.0]), &ones, |a, b| a / b).unwrap();
        assert_eq!(q, [1.75, 2.5, 3.25]);
        // Only the chunks both were timed in count; none, none.
        let q = paired(&row(&[2.0, 4.0, 100.0]), &row(&[1.0, 1.0]), |a, b| a / b).unwrap();
        assert_eq!(q, [2.5, 3.0, 3.5]);
        assert!(paired(&row(&[1.0]), &row(&[]), |a, b| a / b).is_none());
    }
}
