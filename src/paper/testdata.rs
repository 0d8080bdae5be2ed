//! Synthetic results for the tests of the figures and of the report.

use crate::master::closed_loop::{COLUMNS, Summary, Trace, col};
use crate::paper::results::{CaseResult, Deviation};
use fmu_controller::params::ControlCase;

/// A made-up run of `case` over [0, t_end] at step h whose error is `scale` sin(t): all
/// columns filled, estimates adapted only in the cases that adapt them.
pub fn result(case: i32, scale: f64, h: f64, t_end: f64) -> CaseResult {
    let n = (t_end / h).round() as usize;
    let mut trace = Trace::default();
    let (mut e2, mut e_prev) = (0.0, 0.0);
    for k in 0..=n {
        let t = k as f64 * h;
        let mut row = [0.0; COLUMNS.len()];
        let e = scale * t.sin();
        if k > 0 {
            e2 += 0.5 * (e * e + e_prev * e_prev) * h;
        }
        e_prev = e;
        let m = if t < 0.5 * t_end { 1.0 } else { 2.0 };
        let friction = (3.0 * t).cos().signum();
        let f_hat = if case > 1 { 0.9 * friction } else { 0.0 };
        let theta1 = if case >= 3 {
            1.0 / (1.0 + 0.1 * t)
        } else {
            1.0
        };
        let theta2 = if case == 5 {
            1.0 / (1.0 + 0.05 * t)
        } else {
            1.0
        };
        let m_hat = match case {
            4 => 1.0 / theta1,
            5 => 1.0 / theta2,
            _ => 1.0,
        };
        for (name, v) in [
            ("t", t),
            ("xd", 1.0 - t.cos()),
            ("x", 1.0 - t.cos() + e),
            ("e", e),
            ("u", friction + e),
            ("F", friction),
            ("F_hat", f_hat),
            ("F_err", friction - f_hat),
            ("theta", 1.0 / m),
            ("theta1_hat", theta1),
            ("theta2_hat", theta2),
            ("M", m),
            ("M_hat", m_hat),
            ("irms", if k > 0 { (e2 / t).sqrt() } else { e.abs() }),
        ] {
            row[col(name)] = v;
        }
        trace.rows.push(row);
    }
    let summary = Summary::of(&trace);
    CaseResult {
        case: ControlCase::from_index(i64::from(case)).expect("a case 1-5"),
        deviation: Deviation {
            irms30_continuous: summary.irms30 * 1.001,
            irms30_rel: -0.001 / 1.001,
            max_abs_dx: 1e-5 * f64::from(case),
            max_abs_de: 1e-5 * f64::from(case),
        },
        trace,
        summary,
    }
}
