//! How fast a mass estimate settles after each change of the true mass: measured on a trace, for
//! the report and the tests of case VI.

use crate::master::closed_loop::{Trace, col};

/// One change of the true mass and how the estimate followed it.
#[derive(Clone, Debug, PartialEq)]
pub struct Settling {
    /// When the true mass changed (s) and its new value (kg).
    pub t_step: f64,
    pub mass: f64,
    /// Time after `t_step` from which M_hat stays within the tolerance of the true mass until
    /// the next change (None: not within it at the end of the stretch).
    pub within: Option<f64>,
    /// The relative error of M_hat at the end of the stretch.
    pub final_rel_error: f64,
}

/// The settling of M_hat after every change of the true mass M in `trace`, to `tol` (relative).
pub fn settling(trace: &Trace, tol: f64) -> Vec<Settling> {
    let (it, im, imh) = (col("t"), col("M"), col("M_hat"));
    let rows = &trace.rows;
    let starts: Vec<usize> = (1..rows.len())
        .filter(|&k| rows[k][im] != rows[k - 1][im])
        .collect();
    let ends = starts.iter().skip(1).copied().chain([rows.len()]);
    starts
        .iter()
        .zip(ends)
        .map(|(&a, b)| {
            let rel = |k: usize| (rows[k][imh] - rows[k][im]).abs() / rows[k][im];
            let last_out = (a..b).rev().find(|&k| rel(k) > tol);
            let within = match last_out {
                None => Some(0.0),
                Some(k) if k + 1 < b => Some(rows[k + 1][it] - rows[a][it]),
                Some(_) => None,
            };
            Settling {
                t_step: rows[a][it],
                mass: rows[a][im],
                within,
                final_rel_error: rel(b - 1),
            }
        })
        .collect()
}
