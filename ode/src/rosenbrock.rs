//! Error-controlled RODAS4 integration on static nalgebra types (no heap).

use crate::math;
use crate::rodas4::{AttemptFailure, all_finite, bump, rodas4_step};
use crate::{Limits, OdeError, OdeSystem, Rosenbrock, Stats, Stepping, Tolerance};
use nalgebra::{SMatrix, SVector};

/// Step-size controller constants (HW II, sec. IV.8): h_new = h * clamp(SAFETY err^(-1/4)).
const SAFETY: f64 = 0.9;
/// Largest shrink per rejected step.
const FAC_MIN: f64 = 0.2;
/// Largest growth per accepted step.
const FAC_MAX: f64 = 6.0;
// The embedded solution has order 3, so the estimate scales as h^4: the controller takes
// fourth roots of error ratios (`math::quarter_root`).
/// Shrink applied when an attempt produced non-finite values or a singular matrix: a too large
/// step can overflow (exp of a large argument) or hit 1/(h gamma) = an eigenvalue of J.
const FAC_FAILURE: f64 = 0.25;
/// Consecutive failed attempts of that kind before giving up: the fault is then not the step.
const MAX_FAILURES: u32 = 8;

impl<const N: usize> Default for Rosenbrock<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Rosenbrock<N> {
    /// Error-controlled ([`Stepping::Adaptive`]).
    pub fn new() -> Self {
        Self::with_stepping(Stepping::Adaptive)
    }

    pub fn with_stepping(stepping: Stepping) -> Self {
        Self {
            h_next: None,
            stepping,
        }
    }

    pub fn stepping(&self) -> Stepping {
        self.stepping
    }

    /// Forgets the carried step size: the next call starts with an initial-step estimate.
    pub fn reset(&mut self) {
        self.h_next = None;
    }

    /// Sets the step size the next call starts with; `None` (or a value that is not finite and
    /// positive) means "estimate it". For restoring a saved state and for fixed-step tests.
    pub fn set_h_next(&mut self, h: Option<f64>) {
        self.h_next = h.filter(|h| h.is_finite() && *h > 0.0);
    }

    /// The step size the next call will start with, if any.
    pub fn h_next(&self) -> Option<f64> {
        self.h_next
    }

    /// Integrates from t0 to t1 (either direction), landing exactly on t1.
    ///
    /// [`Stepping::Fixed`]: `substeps` equal steps, `tol` and `limits` unused; an attempt that
    /// is not finite or meets a singular matrix is an error at once (no retry). Adaptive: starts with the step size carried from the previous call (or an estimate after `new` /
    /// `reset`) and carries the last one on. Errors: more than `limits.max_steps` attempts
    /// (`TooManySteps`); error control asking for a step below `limits.h_min`, or one that no
    /// longer moves t (`StepTooSmall`; the last step, shortened to land on t1, may be smaller
    /// than h_min); a non-finite y, f, J or result (`NonFinite`); an iteration matrix
    /// I/(h gamma) - J singular to working precision (`Singular`). Non-finite results and
    /// singular matrices are first retried with smaller steps, since a too large step can cause
    /// both. On `Err`, `y` and the carried step size are left as they were on entry.
    pub fn integrate<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        y: &mut SVector<f64, N>,
        tol: &Tolerance<N>,
        limits: &Limits,
    ) -> Result<Stats, OdeError> {
        if let Stepping::Fixed { substeps } = self.stepping {
            let grid = crate::fixed::Grid::new(t0, t1, substeps);
            return crate::fixed::integrate(sys, (t0, t1), grid, y);
        }
        let mut stats = Stats::default();
        if !(t0.is_finite() && t1.is_finite() && all_finite(y)) {
            return Err(OdeError::NonFinite { t: t0 });
        }
        if t1 == t0 {
            return Ok(stats);
        }
        let dir = if t1 > t0 { 1.0 } else { -1.0 };
        let span = (t1 - t0).abs();
        let mut t = t0;
        let mut yc = *y;
        let mut lin = Linearization::new(sys, t, &yc, &mut stats)?;
        let h = match self.h_next {
            Some(h) => h,
            None => initial_step(sys, t, &yc, &lin.f0, dir, span, tol, &mut stats),
        };
        let mut ctl = StepControl::new(h.min(span));
        loop {
            if stats.steps() >= limits.max_steps {
                return Err(OdeError::TooManySteps {
                    t_reached: t,
                    steps: stats.steps(),
                });
            }
            lin.refresh(sys, t, &yc, &mut stats)?;
            let (h_step, last) = clip_step(ctl.h, (t1 - t).abs());
            if t + dir * h_step == t {
                return Err(OdeError::StepTooSmall { t, h: h_step });
            }
            let hs = dir * h_step;
            match attempt(
                sys, t, &yc, &lin.f0, &lin.jac, &lin.f_t, hs, tol, &mut stats,
            ) {
                Ok((y_new, err)) if err <= 1.0 => {
                    bump(&mut stats.accepted);
                    t = if last { t1 } else { t + hs };
                    yc = y_new;
                    let h_old = ctl.h;
                    let h_new = ctl.accept(h_step, err);
                    if last {
                        self.h_next = Some(carried_step(h_step, h_old, h_new));
                        *y = yc;
                        return Ok(stats);
                    }
                    lin.invalidate();
                }
                Ok((_, err)) => {
                    bump(&mut stats.rejected);
                    ctl.reject(h_step, err, limits.h_min, t)?;
                }
                Err(failure) => {
                    bump(&mut stats.rejected);
                    ctl.fail(h_step, failure, limits.h_min, t)?;
                }
            }
        }
    }
}

/// f, its Jacobian and its time derivative at the current point, re-evaluated after each
/// accepted step (a rejected step retries from the same point with the same ones).
struct Linearization<const N: usize> {
    f0: SVector<f64, N>,
    jac: SMatrix<f64, N, N>,
    f_t: SVector<f64, N>,
    need_rhs: bool,
    need_jac: bool,
}

impl<const N: usize> Linearization<N> {
    /// f at the start point; J and f_t follow at the first [`Linearization::refresh`].
    fn new<S: OdeSystem<N>>(
        sys: &S,
        t: f64,
        y: &SVector<f64, N>,
        stats: &mut Stats,
    ) -> Result<Self, OdeError> {
        let f0 = sys.rhs(t, y);
        bump(&mut stats.rhs_evals);
        if !all_finite(&f0) {
            return Err(OdeError::NonFinite { t });
        }
        Ok(Self {
            f0,
            jac: SMatrix::zeros(),
            f_t: SVector::zeros(),
            need_rhs: false,
            need_jac: true,
        })
    }

    fn invalidate(&mut self) {
        self.need_rhs = true;
        self.need_jac = true;
    }

    fn refresh<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &SVector<f64, N>,
        stats: &mut Stats,
    ) -> Result<(), OdeError> {
        if self.need_rhs {
            self.f0 = sys.rhs(t, y);
            bump(&mut stats.rhs_evals);
            if !all_finite(&self.f0) {
                return Err(OdeError::NonFinite { t });
            }
            self.need_rhs = false;
        }
        if self.need_jac {
            self.jac = sys.jacobian(t, y);
            self.f_t = sys.time_derivative(t, y);
            bump(&mut stats.jac_evals);
            if !self.jac.iter().all(|v| v.is_finite()) || !all_finite(&self.f_t) {
                return Err(OdeError::NonFinite { t });
            }
            self.need_jac = false;
        }
        Ok(())
    }
}

/// The step-size controller's memory within one call.
struct StepControl {
    /// |h|: the size error control wants; the step taken is clipped to land on t1.
    h: f64,
    last_rejected: bool,
    failures: u32,
    /// Last accepted full-size (h, err) of this call, for the predictive controller.
    prev_accepted: Option<(f64, f64)>,
}

impl StepControl {
    fn new(h: f64) -> Self {
        Self {
            h,
            last_rejected: false,
            failures: 0,
            prev_accepted: None,
        }
    }

    /// After an accepted step of size `h_step` with error `err`: the next size, also kept.
    fn accept(&mut self, h_step: f64, err: f64) -> f64 {
        self.failures = 0;
        let mut fac = SAFETY / math::quarter_root(err);
        // Only full-size steps feed the predictive rule: the ratio of a step shortened to land
        // on t1 to the previous one says nothing about the solution.
        if h_step == self.h {
            if let Some((h_acc, err_acc)) = self.prev_accepted {
                // Gustafsson's predictive controller (HW II, IV.8, as in RODAS): takes the
                // error trend into account, which avoids most of the rejections of the plain
                // rule on stiff problems.
                let fac_gus = SAFETY * (h_step / h_acc) * math::quarter_root(err_acc / (err * err));
                fac = fac.min(fac_gus);
            }
            self.prev_accepted = Some((h_step, err.max(1e-2)));
        }
        fac = fac.clamp(FAC_MIN, FAC_MAX);
        if self.last_rejected {
            // No growth right after a rejection (HW II, IV.8).
            fac = fac.min(1.0);
        }
        self.last_rejected = false;
        self.h = h_step * fac;
        self.h
    }

    /// After a step whose error estimate `err` exceeded the tolerance.
    fn reject(&mut self, h_step: f64, err: f64, h_min: f64, t: f64) -> Result<(), OdeError> {
        self.failures = 0;
        self.last_rejected = true;
        self.h = h_step * (SAFETY / math::quarter_root(err)).max(FAC_MIN);
        if self.h < h_min {
            return Err(OdeError::StepTooSmall { t, h: self.h });
        }
        Ok(())
    }

    /// After an attempt that produced non-finite values or met a singular matrix.
    fn fail(
        &mut self,
        h_step: f64,
        failure: AttemptFailure,
        h_min: f64,
        t: f64,
    ) -> Result<(), OdeError> {
        self.failures += 1;
        self.last_rejected = true;
        self.h = h_step * FAC_FAILURE;
        if self.failures >= MAX_FAILURES || self.h < h_min {
            return Err(match failure {
                AttemptFailure::NonFinite => OdeError::NonFinite { t },
                AttemptFailure::Singular => OdeError::Singular { t },
            });
        }
        Ok(())
    }
}

/// The size to carry to the next call after the last step: a step clipped to land on t1 says
/// little about the size the solution allows, so the unclipped size `h` is carried unless the
/// clipped step itself asked to shrink.
fn carried_step(h_step: f64, h: f64, h_new: f64) -> f64 {
    if h_step < h && h_new >= h_step {
        h_new.max(h)
    } else {
        h_new
    }
}

/// The step to take with `remaining` to go and the controller's size `h`: (size, lands on t1).
///
/// Avoids slivers: a leftover under 1% of h is absorbed into this step, and with less than two
/// steps to go the rest is split in two equal halves instead of a full step and a small one.
fn clip_step(h: f64, remaining: f64) -> (f64, bool) {
    if h * 1.01 >= remaining {
        (remaining, true)
    } else if 2.0 * h > remaining {
        (0.5 * remaining, false)
    } else {
        (h, false)
    }
}

/// One RODAS4 step of signed size `h` from (t, y); returns the new y and the scaled error norm.
#[allow(clippy::too_many_arguments)]
fn attempt<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    jac: &SMatrix<f64, N, N>,
    f_t: &SVector<f64, N>,
    h: f64,
    tol: &Tolerance<N>,
    stats: &mut Stats,
) -> Result<(SVector<f64, N>, f64), AttemptFailure> {
    let (y_new, err_vec) = rodas4_step(sys, t, y, (f0, jac, f_t), h, stats)?;
    let err = error_norm(y, &y_new, &err_vec, tol);
    if !err.is_finite() {
        return Err(AttemptFailure::NonFinite);
    }
    Ok((y_new, err))
}

/// Root-mean-square of err_i / (atol_i + rtol max(|y0_i|, |y1_i|)).
pub(crate) fn error_norm<const N: usize>(
    y0: &SVector<f64, N>,
    y1: &SVector<f64, N>,
    err: &SVector<f64, N>,
    tol: &Tolerance<N>,
) -> f64 {
    let mut sum = 0.0;
    for i in 0..N {
        let sc = (tol.atol[i] + tol.rtol * y0[i].abs().max(y1[i].abs())).max(f64::MIN_POSITIVE);
        let q = err[i] / sc;
        sum += q * q;
    }
    (sum / N as f64).sqrt()
}

/// Starting step (HW I, sec. II.4): the size at which an explicit Euler step would make an error
/// of about the tolerance, from |f| and a difference estimate of |f'|. Error control corrects
/// it; for a stiff system it is an underestimate, which costs a few growth steps only.
#[allow(clippy::too_many_arguments)]
fn initial_step<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    dir: f64,
    span: f64,
    tol: &Tolerance<N>,
    stats: &mut Stats,
) -> f64 {
    let zero = SVector::<f64, N>::zeros();
    let d0 = error_norm(&zero, &zero, y, &scale_only(y, tol));
    let d1 = error_norm(&zero, &zero, f0, &scale_only(y, tol));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
    .min(span);
    let y1 = y + f0 * (dir * h0);
    let f1 = sys.rhs(t + dir * h0, &y1);
    bump(&mut stats.rhs_evals);
    let d2 = error_norm(&zero, &zero, &(f1 - f0), &scale_only(y, tol)) / h0;
    if !d2.is_finite() {
        return h0;
    }
    let dmax = d1.max(d2);
    let h1 = if dmax <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        math::quarter_root(0.01 / dmax)
    };
    (100.0 * h0).min(h1).min(span)
}

/// Tolerance whose scale at every point is atol_i + rtol |y_i| (the point's own magnitude).
fn scale_only<const N: usize>(y: &SVector<f64, N>, tol: &Tolerance<N>) -> Tolerance<N> {
    let mut atol = tol.atol;
    for (a, yi) in atol.iter_mut().zip(y.iter()) {
        *a += tol.rtol * yi.abs();
    }
    Tolerance { rtol: 0.0, atol }
}

#[cfg(test)]
mod tests;
