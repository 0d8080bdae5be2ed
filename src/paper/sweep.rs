//! Variations of the paper's ambiguous choices (README, "Readings of the paper") and of the communication
//! step, each co-simulated for all five cases from the packaged FMUs: how the IRMS ranking
//! depends on them.

use super::ranking::ranking;
use crate::master::closed_loop::{self, Setup, Summary, csv_number};
use crate::master::importer::{Fmu, Value};
use fmu_controller::params::ControlCase;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// One variation: a name, the step size and the controller parameters it changes.
#[derive(Clone, Debug)]
pub struct Variant {
    pub name: &'static str,
    pub h: f64,
    pub controller: Vec<(&'static str, Value)>,
}

fn variant(name: &'static str, h: f64, controller: &[(&'static str, Value)]) -> Variant {
    Variant {
        name,
        h,
        controller: controller.to_vec(),
    }
}

/// The default sweep.
pub fn default_variants() -> Vec<Variant> {
    use Value::*;
    vec![
        variant("default (k = 1, h = 1 ms)", 1e-3, &[]),
        variant("k = 0.1", 1e-3, &[("k", Real(0.1))]),
        variant("k = 10", 1e-3, &[("k", Real(10.0))]),
        variant("k = 100", 1e-3, &[("k", Real(100.0))]),
        variant("theta1_hat0 = 0.5", 1e-3, &[("theta1_hat0", Real(0.5))]),
        variant(
            "theta2_hat0 = 0.5 (M_hat(0) = 2 kg)",
            1e-3,
            &[("theta2_hat0", Real(0.5))],
        ),
        variant(
            "regressor phi = u (as printed)",
            1e-3,
            &[("mass_regressor", Integer(2))],
        ),
        variant(
            "z_m with sigma2 v",
            1e-3,
            &[("z_m_includes_sigma2", Boolean(true))],
        ),
        variant(
            "x, v held inside a step",
            1e-3,
            &[("measurement_hold", Integer(2))],
        ),
        variant("h = 0.1 ms", 1e-4, &[]),
        variant("h = 5 ms", 5e-3, &[]),
        variant("h = 10 ms", 1e-2, &[]),
    ]
}

/// The outcome of one case of one variant.
pub struct Outcome {
    pub variant: usize,
    pub case: ControlCase,
    pub result: Result<Summary, String>,
}

/// Runs every variant for every case, on `threads` worker threads.
pub fn run(fmu_dir: &Path, variants: &[Variant], threads: usize) -> Result<Vec<Outcome>, String> {
    let jobs: Vec<(usize, ControlCase)> = (0..variants.len())
        .flat_map(|v| ControlCase::ALL.map(move |c| (v, c)))
        .collect();
    let next = Mutex::new(0usize);
    let outcomes = Mutex::new(Vec::with_capacity(jobs.len()));
    let worker = || -> Result<(), String> {
        let plant = Fmu::load(&fmu_dir.join(crate::package::PLANT.archive_name()))?;
        let controller = Fmu::load(&fmu_dir.join(crate::package::CONTROLLER.archive_name()))?;
        loop {
            let job = {
                let mut n = next.lock().expect("no panic holds it");
                *n += 1;
                jobs.get(*n - 1).copied()
            };
            let Some((variant, case)) = job else {
                return Ok(());
            };
            let result = run_one(&plant, &controller, &variants[variant], case);
            let outcome = Outcome {
                variant,
                case,
                result,
            };
            outcomes.lock().expect("no panic holds it").push(outcome);
        }
    };
    std::thread::scope(|s| -> Result<(), String> {
        let workers: Vec<_> = (0..threads.max(1)).map(|_| s.spawn(worker)).collect();
        for w in workers {
            w.join()
                .map_err(|_| "a sweep worker panicked".to_owned())??;
        }
        Ok(())
    })?;
    let mut outcomes = outcomes.into_inner().expect("workers are done");
    outcomes.sort_by_key(|o| (o.variant, o.case.index()));
    Ok(outcomes)
}

/// One case of one variant, with a progress line.
fn run_one(
    plant: &Fmu,
    controller: &Fmu,
    var: &Variant,
    case: ControlCase,
) -> Result<Summary, String> {
    let mut setup = Setup::paper(case, var.h);
    for (name, value) in &var.controller {
        setup.controller.push(((*name).to_owned(), *value));
    }
    let result = closed_loop::cosimulate(plant, controller, &setup, &mut |_| {})
        .map(|trace| Summary::of(&trace));
    let what = match &result {
        Ok(s) => format!("IRMS(30 s) = {:.6} m", s.irms30),
        Err(e) => format!("failed: {e}"),
    };
    eprintln!("  {:<40} case {:>3}: {what}", var.name, case.roman());
    result
}

/// The default sweep run and written as `out`/sweep.csv and `out`/sweep.md.
pub fn run_and_write(fmu_dir: &Path, out: &Path, threads: usize) -> Result<Vec<PathBuf>, String> {
    let variants = default_variants();
    eprintln!(
        "sweeping {} variants x {} cases on {threads} threads",
        variants.len(),
        ControlCase::ALL.len()
    );
    let outcomes = run(fmu_dir, &variants, threads)?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut written = Vec::new();
    for (name, text) in [
        ("sweep.csv", to_csv(&variants, &outcomes)?),
        ("sweep.md", to_markdown(&variants, &outcomes)),
    ] {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// sweep.csv: one row per variant and case; a failed run has empty figures and its reason.
pub fn to_csv(variants: &[Variant], outcomes: &[Outcome]) -> Result<String, String> {
    let mut csv = csv::Writer::from_writer(Vec::new());
    let header = ["variant", "h", "case"]
        .into_iter()
        .chain(Summary::COLUMNS)
        .chain(["status"]);
    csv.write_record(header).map_err(|e| e.to_string())?;
    for o in outcomes {
        let v = &variants[o.variant];
        let mut row = vec![
            v.name.to_owned(),
            format!("{:?}", v.h),
            o.case.roman().to_owned(),
        ];
        match &o.result {
            Ok(sum) => {
                row.extend(sum.values().map(csv_number));
                row.push("ok".into());
            }
            Err(e) => {
                row.extend(Summary::COLUMNS.map(|_| String::new()));
                row.push(format!("failed: {e}"));
            }
        }
        csv.write_record(&row).map_err(|e| e.to_string())?;
    }
    let bytes = csv.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// The cases of one variant ranked by IRMS at 30 s (failed or non-finite runs last).
pub fn ranked_cases(outcomes: &[Outcome], variant: usize) -> Vec<(ControlCase, f64)> {
    let irms: Vec<(ControlCase, f64)> = outcomes
        .iter()
        .filter(|o| o.variant == variant)
        .map(|o| (o.case, o.result.as_ref().map_or(f64::NAN, |s| s.irms30)))
        .collect();
    ranking(&irms)
}

/// sweep.md: IRMS(30 s) per variant and case, and the ranking.
pub fn to_markdown(variants: &[Variant], outcomes: &[Outcome]) -> String {
    let romans: Vec<&str> = ControlCase::ALL.iter().map(|c| c.roman()).collect();
    let mut s = format!(
        "| variant | {} | ranking (best first) |\n|---|{}---|\n",
        romans.join(" | "),
        "---|".repeat(romans.len())
    );
    for (v, var) in variants.iter().enumerate() {
        s.push_str(&format!("| {} |", var.name));
        for case in ControlCase::ALL {
            let cell = outcomes
                .iter()
                .find(|o| o.variant == v && o.case == case)
                .map_or("-".to_owned(), |o| match &o.result {
                    Ok(sum) if sum.irms30.is_finite() => format!("{:.4}", sum.irms30),
                    Ok(_) => "NaN".to_owned(),
                    Err(_) => "failed".to_owned(),
                });
            s.push_str(&format!(" {cell} |"));
        }
        let order: Vec<&str> = ranked_cases(outcomes, v)
            .iter()
            .filter(|(_, x)| x.is_finite())
            .map(|(c, _)| c.roman())
            .collect();
        s.push_str(&format!(" {} |\n", order.join(" < ")));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(irms30: f64) -> Summary {
        Summary {
            irms10: 0.0,
            irms20: 0.0,
            irms30,
            max_abs_e: 0.0,
            m_hat_final: 1.0,
            theta1_hat_final: 1.0,
            theta2_hat_final: 1.0,
            friction_err_rms: 0.0,
        }
    }

    #[test]
    fn ranking_puts_failures_last() {
        let outcomes = vec![
            Outcome {
                variant: 0,
                case: ControlCase::from_index(1).unwrap(),
                result: Ok(summary(0.3)),
            },
            Outcome {
                variant: 0,
                case: ControlCase::from_index(2).unwrap(),
                result: Err("discarded".into()),
            },
            Outcome {
                variant: 0,
                case: ControlCase::from_index(3).unwrap(),
                result: Ok(summary(0.01)),
            },
            Outcome {
                variant: 0,
                case: ControlCase::from_index(4).unwrap(),
                result: Ok(summary(f64::NAN)),
            },
            Outcome {
                variant: 0,
                case: ControlCase::from_index(5).unwrap(),
                result: Ok(summary(0.02)),
            },
        ];
        let r: Vec<i64> = ranked_cases(&outcomes, 0)
            .iter()
            .map(|x| x.0.index())
            .collect();
        assert_eq!(&r[..3], &[3, 5, 1]);
        let md = to_markdown(&[variant("v", 1e-3, &[])], &outcomes);
        assert!(
            md.contains("| v | 0.3000 | failed | 0.0100 | NaN | 0.0200 | - | III < V < I |"),
            "{md}"
        );
        let csv = to_csv(&[variant("v", 1e-3, &[])], &outcomes).unwrap();
        assert!(csv.lines().nth(2).unwrap().ends_with("failed: discarded"));
        assert_eq!(
            csv.lines().nth(2).unwrap().matches(',').count(),
            csv.lines().next().unwrap().matches(',').count()
        );
    }
}
