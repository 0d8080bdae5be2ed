//! `lugre-servo study-run` (the per-sample side of a study): its rows are the master's own
//! figures, bit for bit, whatever the number of threads; a refused sample gives a row that says
//! why; `--check` finds exactly the samples the FMUs refuse, without a step.

mod common;

use common::{fmu_dir, fmu_path};
use fmu_controller::params::ControlCase;
use lugre_servo::master::closed_loop::{Setup, Summary, cosimulate};
use lugre_servo::master::importer::Fmu;
use lugre_servo::study::{check_stream, run_stream};
use serde_json::{Value as Json, json};

/// Rows of `samples` run on `threads` threads, by index.
fn rows(samples: &[Json], threads: usize) -> Vec<Json> {
    let input: String = samples.iter().map(|s| format!("{s}\n")).collect();
    let mut out = Vec::new();
    let n = run_stream(input.as_bytes(), &mut out, &fmu_dir(), threads).unwrap();
    assert_eq!(n, samples.len());
    let mut rows: Vec<Json> = String::from_utf8(out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    rows.sort_by_key(|r| r["index"].as_u64());
    rows
}

#[test]
fn a_sample_of_the_paper_scenario_has_the_masters_figures_bit_for_bit() {
    let sample = json!({"index": 0, "case": "V", "h": 1e-3, "t_end": 30.0,
                        "irms_at": [10.0, 20.0, 30.0]});
    let row = &rows(&[sample], 1)[0];
    assert_eq!(row["outcome"], "ok");
    let plant = Fmu::load(&fmu_path("LuGreMover")).unwrap();
    let controller = Fmu::load(&fmu_path("AdaptiveController")).unwrap();
    let setup = Setup::paper(ControlCase::MassEstimator, 1e-3);
    let summary = Summary::of(&cosimulate(&plant, &controller, &setup, &mut |_| {}).unwrap());
    let f = &row["figures"];
    assert_eq!(f["irms@10"].as_f64().unwrap(), summary.irms10);
    assert_eq!(f["irms@20"].as_f64().unwrap(), summary.irms20);
    assert_eq!(f["irms@30"].as_f64().unwrap(), summary.irms30);
    assert_eq!(f["max_abs_e"].as_f64().unwrap(), summary.max_abs_e);
    assert_eq!(f["M_hat_final"].as_f64().unwrap(), summary.m_hat_final);
    // The paper's scenario for V (summary.csv): 1.08e-2 m at 30 s.
    assert!(
        (summary.irms30 - 0.01122).abs() < 1e-4,
        "{}",
        summary.irms30
    );
}

#[test]
fn rows_do_not_depend_on_the_number_of_threads() {
    let samples: Vec<Json> = (0..6)
        .map(|k| {
            let case = ["IV", "V", "VI"][k % 3];
            json!({"index": k, "case": case, "h": 1e-3, "t_end": 1.5,
                   "plant": {"sigma0": 8e4 + 1e4 * k as f64, "load1_time": 0.5, "load1_mass": 2.0},
                   "controller": {"k": 1.0 + k as f64},
                   "noise": {"seed": 17 + k, "sigma_x": 1e-6, "sigma_v": 1e-3, "sigma_a": 0.05},
                   "irms_at": [1.5], "settle_tol": [0.05]})
        })
        .collect();
    let one = rows(&samples, 1);
    assert_eq!(one, rows(&samples, 3));
    assert!(one.iter().all(|r| r["outcome"] == "ok"), "{one:?}");
    // The load step at 0.5 s is a mass change whose settling is measured (or null if none).
    assert!(one[0]["figures"].get("M_hat_settle@0.05#1").is_some());
    // Different plants give different figures: the parameters reached the FMUs.
    assert_ne!(one[1]["figures"]["irms@1.5"], one[4]["figures"]["irms@1.5"]);
}

#[test]
fn a_refused_sample_gives_a_row_with_the_fmus_cause() {
    let samples = [
        json!({"index": 5, "case": "V", "h": 1e-3, "t_end": 0.1, "plant": {"vs": 0.0}}),
        json!({"index": 6, "case": "V", "h": 1e-3, "t_end": 0.1, "plant": {"x": 1.0}}),
        json!({"index": 7, "case": "V", "h": 1e-3, "t_end": 0.1, "controller": {"case": 2}}),
        json!({"index": 8, "case": "V", "h": 1e-3, "t_end": 0.1, "controller": {"Kp": true}}),
    ];
    let rows = rows(&samples, 2);
    assert!(rows.iter().all(|r| r["outcome"] == "error"), "{rows:?}");
    let message = |k: usize| rows[k]["message"].as_str().unwrap().to_owned();
    assert!(message(0).contains("vs = 0: must be > 0"), "{}", message(0));
    assert!(
        message(2).contains("the case is given by `case`"),
        "{}",
        message(2)
    );
    assert!(message(3).starts_with("controller.Kp:"), "{}", message(3));
    let mut out = Vec::new();
    let input: String = samples.iter().map(|s| format!("{s}\n")).collect();
    let refused = check_stream(input.as_bytes(), &mut out, &fmu_dir(), 2).unwrap();
    assert_eq!(refused, 4);
    let ok = json!({"index": 9, "case": "VI", "h": 1e-3, "t_end": 0.1, "plant": {"vs": 2e-3}});
    let mut out = Vec::new();
    assert_eq!(
        check_stream(format!("{ok}\n").as_bytes(), &mut out, &fmu_dir(), 1).unwrap(),
        0
    );
    assert!(out.is_empty());
}
