//! Variations of the paper's ambiguous choices (README, "Readings of the paper") and of the communication
//! step, each co-simulated for all five cases from the packaged FMUs: how the IRMS ranking
//! depends on them.

use crate::closed_loop::{self, Setup, Summary};
use crate::paper::roman;
use crate::slave::{Fmu, Value};
use std::path::Path;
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
    pub case: i32,
    pub result: Result<Summary, String>,
}

/// Runs every variant for every case, on `threads` worker threads.
pub fn run(fmu_dir: &Path, variants: &[Variant], threads: usize) -> Result<Vec<Outcome>, String> {
    let jobs: Vec<(usize, i32)> = (0..variants.len())
        .flat_map(|v| (1..=5).map(move |c| (v, c)))
        .collect();
    let next = Mutex::new(0usize);
    let outcomes = Mutex::new(Vec::with_capacity(jobs.len()));
    let plant_path = fmu_dir.join("LuGreMover.fmu");
    let controller_path = fmu_dir.join("AdaptiveController.fmu");
    std::thread::scope(|s| -> Result<(), String> {
        let workers: Vec<_> = (0..threads.max(1))
            .map(|_| {
                s.spawn(|| -> Result<(), String> {
                    let plant = Fmu::load(&plant_path)?;
                    let controller = Fmu::load(&controller_path)?;
                    loop {
                        let job = {
                            let mut n = next.lock().expect("no panic holds it");
                            let j = jobs.get(*n).copied();
                            *n += 1;
                            j
                        };
                        let Some((v, case)) = job else { return Ok(()) };
                        let var = &variants[v];
                        let mut setup = Setup::paper(case, var.h);
                        for (name, value) in &var.controller {
                            setup.controller.push(((*name).to_owned(), *value));
                        }
                        let result =
                            closed_loop::cosimulate(&plant, &controller, &setup, &mut |_| {})
                                .map(|trace| Summary::of(&trace));
                        eprintln!(
                            "  {:<40} case {:>3}: {}",
                            var.name,
                            roman(case),
                            match &result {
                                Ok(s) => format!("IRMS(30 s) = {:.6} m", s.irms30),
                                Err(e) => format!("failed: {e}"),
                            }
                        );
                        outcomes.lock().expect("no panic holds it").push(Outcome {
                            variant: v,
                            case,
                            result,
                        });
                    }
                })
            })
            .collect();
        for w in workers {
            w.join()
                .map_err(|_| "a sweep worker panicked".to_owned())??;
        }
        Ok(())
    })?;
    let mut outcomes = outcomes.into_inner().expect("workers are done");
    outcomes.sort_by_key(|o| (o.variant, o.case));
    Ok(outcomes)
}

/// sweep.csv: one row per variant and case.
pub fn to_csv(variants: &[Variant], outcomes: &[Outcome]) -> String {
    let mut s = format!("variant,h,case,{},status\n", Summary::HEADER);
    for o in outcomes {
        let v = &variants[o.variant];
        match &o.result {
            Ok(sum) => s.push_str(&format!(
                "\"{}\",{:?},{},{},ok\n",
                v.name,
                v.h,
                roman(o.case),
                sum.csv_row()
            )),
            Err(e) => s.push_str(&format!(
                "\"{}\",{:?},{},{}\"failed: {}\"\n",
                v.name,
                v.h,
                roman(o.case),
                ",".repeat(8),
                e.replace('"', "'")
            )),
        }
    }
    s
}

/// The cases of one variant ranked by IRMS at 30 s (failed or non-finite runs last).
pub fn ranking(outcomes: &[Outcome], variant: usize) -> Vec<(i32, f64)> {
    let mut r: Vec<(i32, f64)> = outcomes
        .iter()
        .filter(|o| o.variant == variant)
        .map(|o| {
            (
                o.case,
                o.result.as_ref().map_or(f64::INFINITY, |s| s.irms30),
            )
        })
        .map(|(c, x)| (c, if x.is_finite() { x } else { f64::INFINITY }))
        .collect();
    r.sort_by(|a, b| a.1.total_cmp(&b.1));
    r
}

/// sweep.md: IRMS(30 s) per variant and case, and the ranking.
pub fn to_markdown(variants: &[Variant], outcomes: &[Outcome]) -> String {
    let mut s = String::from(
        "| variant | I | II | III | IV | V | ranking (best first) |\n|---|---|---|---|---|---|---|\n",
    );
    for (v, var) in variants.iter().enumerate() {
        s.push_str(&format!("| {} |", var.name));
        for case in 1..=5 {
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
        let order: Vec<&str> = ranking(outcomes, v)
            .iter()
            .map(|(c, x)| if x.is_finite() { roman(*c) } else { "-" })
            .filter(|r| *r != "-")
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
                case: 1,
                result: Ok(summary(0.3)),
            },
            Outcome {
                variant: 0,
                case: 2,
                result: Err("discarded".into()),
            },
            Outcome {
                variant: 0,
                case: 3,
                result: Ok(summary(0.01)),
            },
            Outcome {
                variant: 0,
                case: 4,
                result: Ok(summary(f64::NAN)),
            },
            Outcome {
                variant: 0,
                case: 5,
                result: Ok(summary(0.02)),
            },
        ];
        let r: Vec<i32> = ranking(&outcomes, 0).iter().map(|x| x.0).collect();
        assert_eq!(&r[..3], &[3, 5, 1]);
        let md = to_markdown(&[variant("v", 1e-3, &[])], &outcomes);
        assert!(
            md.contains("| v | 0.3000 | failed | 0.0100 | NaN | 0.0200 | III < V < I |"),
            "{md}"
        );
        let csv = to_csv(&[variant("v", 1e-3, &[])], &outcomes);
        assert!(
            csv.lines()
                .nth(2)
                .unwrap()
                .ends_with("\"failed: discarded\"")
        );
        assert_eq!(
            csv.lines().nth(2).unwrap().matches(',').count(),
            csv.lines().next().unwrap().matches(',').count()
        );
    }
}
