//! Model exchange: a clear word for an importer whose own integration is unstable.
//!
//! The importer's solver integrates the controller's states. An explicit step above the
//! stability limit of one of its linear filters (explicit Euler: h > 2/pole; the u_f filter of
//! eq 18 has the pole sigma0/sigma1 = 316 1/s, so 6.3 ms) makes that filter's deviation from its
//! equilibrium flip sign and grow by |1 - h pole| at every step, until its rate overflows. That
//! is what the watch looks for, in the derivatives the importer asks for at successive times:
//! the filter's rate changes sign and grows by more than [`GROWTH`] over [`HITS`] steps in a row,
//! each longer than the filter's limit. A solver that resolves the filter never does that (its
//! rates follow the input smoothly), so the word is not said to a stable importer.

use crate::controller::{NX, STATE_NAMES};
use crate::params::ControllerParams;
use std::fmt;

/// Growth of a filter's rate per step, with a sign change, that counts as unstable.
pub const GROWTH: f64 = 1.5;
/// Steps in a row that must show it.
pub const HITS: u8 = 3;

/// A linear filter of the controller's state equations: x' = pole (equilibrium - x).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    /// Its slot in the model-exchange state vector.
    pub slot: usize,
    /// Its pole (1/s).
    pub pole: f64,
    pub what: &'static str,
    /// The explicit-Euler step limit 2/pole in the parameters' names.
    pub limit: &'static str,
}

impl Filter {
    /// The largest step an explicit Euler step of this filter is stable at (s).
    pub fn step_limit(&self) -> f64 {
        2.0 / self.pole
    }
}

/// The linear filters of a case (the first `n` of the array).
pub fn filters(p: &ControllerParams) -> ([Filter; 4], usize) {
    let lag = Filter {
        slot: 0,
        pole: 1.0 / p.tau,
        what: "the lag Ki/(tau s + 1) of H(s)",
        limit: "2 tau",
    };
    if p.case == crate::params::ControlCase::MassFrictionEstimator {
        let vi = |slot, what| Filter {
            slot,
            pole: 1.0 / p.vi.Tf,
            what,
            limit: "2 vi_Tf",
        };
        return (
            [
                vi(6, "case VI's filter 1/(vi_Tf s + 1) of u - sigma2 v"),
                vi(7, "case VI's filter 1/(vi_Tf s + 1) of a"),
                vi(
                    8,
                    "case VI's filter 1/(vi_Tf s + 1) of the sliding-friction shape",
                ),
                lag,
            ],
            4,
        );
    }
    let alpha = p.sigma0 / p.sigma1;
    (
        [
            Filter {
                slot: 3,
                pole: alpha,
                what: "the filter u/(sigma1 s + sigma0) of eq 18",
                limit: "2 sigma1/sigma0",
            },
            Filter {
                slot: 4,
                pole: alpha,
                what: "the filtered derivative m s/(sigma1 s + sigma0) v of eq 19",
                limit: "2 sigma1/sigma0",
            },
            lag,
            lag,
        ],
        3,
    )
}

/// What the watch found: the filter, the importer's step and the growth per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finding {
    pub filter: Filter,
    pub h: f64,
    pub factor: f64,
    pub t: f64,
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let fl = &self.filter;
        write!(
            f,
            "the importer's integration is unstable: by t = {t}, der(states.{name}) ({what}, pole \
             -{pole:.4} 1/s) changed sign and grew by a factor of {factor:.3} at each of the last \
             {HITS} steps of h = {h:.4e} s (the times of successive SetTime calls), as an explicit \
             step above the stability limit {limit} = {lim:.4e} s makes it grow (explicit Euler: \
             |1 - h pole| = {euler:.3}); take a step below the limit (the DefaultExperiment's \
             1e-3 s) or an implicit or error-controlled solver (CVode)",
            t = self.t,
            name = STATE_NAMES[fl.slot],
            what = fl.what,
            pole = fl.pole,
            factor = self.factor,
            h = self.h,
            limit = fl.limit,
            lim = fl.step_limit(),
            euler = (1.0 - self.h * fl.pole).abs(),
        )
    }
}

/// The watch's memory: the last time and rates it saw, and the steps in a row each filter grew.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepWatch {
    t_prev: f64,
    rates: [f64; NX],
    hits: [u8; NX],
    finding: Option<Finding>,
}

impl Default for StepWatch {
    fn default() -> Self {
        StepWatch {
            t_prev: f64::NAN,
            rates: [0.0; NX],
            hits: [0; NX],
            finding: None,
        }
    }
}

impl StepWatch {
    /// Looks at the derivatives `dx` the importer asked for at `t`; returns the finding when it
    /// is first made. A repeated time (a solver's second evaluation at one time) is skipped, a
    /// time that goes back (a rejected step) starts the count again.
    pub fn observe(&mut self, t: f64, dx: &[f64; NX], filters: &[Filter]) -> Option<Finding> {
        if t == self.t_prev {
            return None;
        }
        let forward = t > self.t_prev;
        let h = t - self.t_prev;
        let mut new = None;
        for fl in filters {
            let (r0, r1) = (self.rates[fl.slot], dx[fl.slot]);
            let grows =
                forward && r0 * r1 < 0.0 && r1.abs() > GROWTH * r0.abs() && h > fl.step_limit();
            let hits = &mut self.hits[fl.slot];
            *hits = if grows { hits.saturating_add(1) } else { 0 };
            if *hits >= HITS && self.finding.is_none() {
                self.finding = Some(Finding {
                    filter: *fl,
                    h,
                    factor: r1.abs() / r0.abs(),
                    t,
                });
                new = self.finding;
            }
        }
        self.t_prev = t;
        self.rates = *dx;
        new
    }

    /// What the watch found, if anything, since it was made.
    pub fn finding(&self) -> Option<Finding> {
        self.finding
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Explicit Euler on the u_f filter alone, x' = alpha (u/sigma0 - x), from x = 0 with u
    /// = 1 N: at h = 40 ms the rate flips sign and grows by |1 - h alpha| = 11.65 a step, and the
    /// watch says so at the third step, naming the filter, its limit and the step; at 5 ms
    /// (below 2 sigma1/sigma0 = 6.32 ms) it decays and the watch says nothing.
    fn euler(h: f64, steps: usize) -> (StepWatch, Option<Finding>) {
        let p = ControllerParams::default();
        let (fl, n) = filters(&p);
        let alpha = p.sigma0 / p.sigma1;
        let mut x = [0.0; NX];
        let mut watch = StepWatch::default();
        let mut first = None;
        for k in 0..steps {
            let mut dx = [0.0; NX];
            dx[3] = alpha * (1.0 / p.sigma0 - x[3]);
            if let Some(f) = watch.observe(k as f64 * h, &dx, &fl[..n]) {
                assert!(first.is_none(), "said once");
                first = Some((k, f));
            }
            x[3] += h * dx[3];
        }
        (
            watch,
            first.map(|(k, f)| {
                assert_eq!(k, 3, "the third growing step after the first point");
                f
            }),
        )
    }

    #[test]
    fn an_explicit_step_above_the_limit_is_named() {
        let (watch, found) = euler(0.04, 20);
        let f = found.expect("found");
        assert_eq!(watch.finding(), Some(f));
        assert_eq!(f.filter.slot, 3);
        assert!((f.h - 0.04).abs() < 1e-15);
        let alpha = 1e5 / 1e5_f64.sqrt();
        assert!(
            (f.factor - (0.04 * alpha - 1.0)).abs() < 1e-9,
            "{}",
            f.factor
        );
        let text = f.to_string();
        for part in [
            "der(states.u_f)",
            "eq 18",
            "2 sigma1/sigma0 = 6.3246e-3 s",
            "h = 4.0000e-2 s",
        ] {
            assert!(text.contains(part), "{part}: {text}");
        }
        assert_eq!(euler(0.005, 200).1, None);
        // At 6.5 ms Euler grows by only 1.06 a step: above the limit, but slower than GROWTH;
        // the watch keeps quiet rather than guess.
        assert_eq!(euler(0.0065, 200).1, None);
    }

    #[test]
    fn repeated_and_backward_times_do_not_count() {
        let p = ControllerParams::default();
        let (fl, n) = filters(&p);
        let mut w = StepWatch::default();
        let mut dx = [0.0; NX];
        let mut t = 0.0;
        for k in 0..10 {
            dx[3] = if k % 2 == 0 { 1.0 } else { -1.0 } * 4f64.powi(k);
            // Each time twice, then a step back: never three forward steps in a row.
            assert_eq!(w.observe(t, &dx, &fl[..n]), None);
            assert_eq!(w.observe(t, &dx, &fl[..n]), None);
            t += if k % 3 == 2 { -0.01 } else { 0.04 };
        }
        assert_eq!(w.finding(), None);
    }
}
