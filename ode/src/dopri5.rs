//! Dormand-Prince 5(4), explicit, with error control: the integrator the checks use.
//!
//! Independent of the Rosenbrock code on purpose (explicit Runge-Kutta family, its own error norm
//! and step control, no Jacobian): tests compare the two. It is slow on stiff problems (its
//! step is bounded by stability, about 3.3 / |lambda_max|), but correct, which is its job.

use crate::{OdeError, OdeSystem, Stats};
use nalgebra::SVector;

// Dormand & Prince (1980), "A family of embedded Runge-Kutta formulae", J. Comp. Appl. Math. 6.
/// Nodes of stages 2 to 5 (stages 6 and 7 sit at t + h).
const C: [f64; 4] = [1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0];
/// Stage 2's coefficient, and the rows of stages 3 to 6 (the lower triangle of the tableau).
const A21: f64 = 1.0 / 5.0;
const A: [&[f64]; 4] = [
    &[3.0 / 40.0, 9.0 / 40.0],
    &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
    &[
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
    ],
    &[
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ],
];
/// The 5th-order weights by stage index (b2 = 0; also stage 7's row: first same as last).
const B: [(usize, f64); 5] = [
    (0, 35.0 / 384.0),
    (2, 500.0 / 1113.0),
    (3, 125.0 / 192.0),
    (4, -2187.0 / 6784.0),
    (5, 11.0 / 84.0),
];
/// b - b_hat by stage index (b_hat: the embedded 4th-order weights).
const E: [(usize, f64); 6] = [
    (0, 71.0 / 57600.0),
    (2, -71.0 / 16695.0),
    (3, 71.0 / 1920.0),
    (4, -17253.0 / 339200.0),
    (5, 22.0 / 525.0),
    (6, -1.0 / 40.0),
];

/// sum_j w_j k[j] over the (index, weight) pairs, in their order.
fn combine<const N: usize>(
    k: &[SVector<f64, N>; 7],
    w: impl IntoIterator<Item = (usize, f64)>,
) -> SVector<f64, N> {
    let mut w = w.into_iter();
    let (j0, w0) = w.next().expect("at least one weight");
    w.fold(k[j0] * w0, |acc, (j, wj)| acc + k[j] * wj)
}

/// One Dormand-Prince step of size `hs` from (t, y) with k[0] = f(t, y): fills k[1..7] and
/// returns the 5th-order solution and the error estimate.
fn step<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &SVector<f64, N>,
    hs: f64,
    k: &mut [SVector<f64, N>; 7],
) -> (SVector<f64, N>, SVector<f64, N>) {
    k[1] = sys.rhs(t + C[0] * hs, &(y + k[0] * (hs * A21)));
    for (i, row) in A.iter().enumerate() {
        let node = C.get(i + 1).map_or(t + hs, |c| t + c * hs);
        let y_stage = y + combine(k, row.iter().copied().enumerate()) * hs;
        k[i + 2] = sys.rhs(node, &y_stage);
    }
    let y_new = y + combine(k, B) * hs;
    k[6] = sys.rhs(t + hs, &y_new);
    (y_new, combine(k, E) * hs)
}

/// Integrates from t0 to t1 (either direction) with DOPRI5; `y` is unchanged on `Err`.
///
/// Error test per step: RMS of err_i / (atol_i + rtol max(|y_i|, |y_new_i|)) <= 1.
pub fn dopri5<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t0: f64,
    t1: f64,
    y: &mut SVector<f64, N>,
    rtol: f64,
    atol: &[f64; N],
    max_steps: u64,
) -> Result<Stats, OdeError> {
    let mut stats = Stats::default();
    if !(t0.is_finite() && t1.is_finite() && finite(y)) {
        return Err(OdeError::NonFinite { t: t0 });
    }
    if t0 == t1 {
        return Ok(stats);
    }
    let dir = (t1 - t0).signum();
    let mut t = t0;
    let mut yc = *y;
    let mut k1 = sys.rhs(t, &yc);
    count(&mut stats.rhs_evals, 1);
    if !finite(&k1) {
        return Err(OdeError::NonFinite { t });
    }
    let mut h = start_step(sys, t, &yc, &k1, dir, rtol, atol, &mut stats).min((t1 - t0).abs());
    let mut steps: u64 = 0;
    let mut ctl = PiControl {
        err_old: 1e-4,
        rejected_last: false,
    };
    let mut k = [SVector::<f64, N>::zeros(); 7];

    loop {
        if steps >= max_steps {
            return Err(OdeError::TooManySteps {
                t_reached: t,
                steps: u32::try_from(steps).unwrap_or(u32::MAX),
            });
        }
        steps += 1;
        let remaining = (t1 - t).abs();
        let last = h >= remaining;
        let hs = dir * if last { remaining } else { h };
        if t + hs == t {
            return Err(OdeError::StepTooSmall { t, h: hs });
        }

        k[0] = k1;
        let (y_new, err_vec) = step(sys, t, &yc, hs, &mut k);
        let k7 = k[6];
        count(&mut stats.rhs_evals, 6);
        let err = error_norm(&err_vec, &yc, &y_new, rtol, atol);
        if !err.is_finite() || !finite(&k7) {
            // Most likely an overflow from a step far beyond stability: retry much smaller.
            count(&mut stats.rejected, 1);
            ctl.rejected_last = true;
            h = hs.abs() * 0.1;
            continue;
        }
        if err > 1.0 {
            count(&mut stats.rejected, 1);
            ctl.rejected_last = true;
            h = hs.abs() * (0.9 * err.powf(-0.2)).max(0.2);
            continue;
        }
        count(&mut stats.accepted, 1);
        let fac = ctl.accept(err);
        t = if last { t1 } else { t + hs };
        yc = y_new;
        k1 = k7;
        if last {
            *y = yc;
            return Ok(stats);
        }
        h = hs.abs() * fac;
    }
}

/// RMS of err_i / (atol_i + rtol max(|y_i|, |y_new_i|)).
fn error_norm<const N: usize>(
    err: &SVector<f64, N>,
    y: &SVector<f64, N>,
    y_new: &SVector<f64, N>,
    rtol: f64,
    atol: &[f64; N],
) -> f64 {
    let mut sum = 0.0;
    for i in 0..N {
        let sc = atol[i] + rtol * y[i].abs().max(y_new[i].abs());
        sum += (err[i] / sc).powi(2);
    }
    (sum / N as f64).sqrt()
}

/// PI step control with Lund's stabilisation (beta = 0.04), as in HW I, sec. IV.2.
struct PiControl {
    err_old: f64,
    rejected_last: bool,
}

impl PiControl {
    /// The growth factor after an accepted step with error `err`.
    fn accept(&mut self, err: f64) -> f64 {
        let mut fac = 0.9 * err.max(1e-10).powf(-0.17) * self.err_old.powf(0.04);
        fac = fac.clamp(0.2, 10.0);
        if self.rejected_last {
            fac = fac.min(1.0);
        }
        self.err_old = err.max(1e-4);
        self.rejected_last = false;
        fac
    }
}

/// Starting step from |y|, |f| and a difference estimate of |f'| (HW I, sec. II.4), order 5.
#[allow(clippy::too_many_arguments)]
fn start_step<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    dir: f64,
    rtol: f64,
    atol: &[f64; N],
    stats: &mut Stats,
) -> f64 {
    let sc = |i: usize| atol[i] + rtol * y[i].abs();
    let rms = |v: &SVector<f64, N>| {
        let s: f64 = (0..N).map(|i| (v[i] / sc(i)).powi(2)).sum();
        (s / N as f64).sqrt()
    };
    let d0 = rms(y);
    let d1 = rms(f0);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let f1 = sys.rhs(t + dir * h0, &(y + f0 * (dir * h0)));
    count(&mut stats.rhs_evals, 1);
    let d2 = rms(&(f1 - f0)) / h0;
    if !d2.is_finite() {
        return h0;
    }
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1)
}

fn count(counter: &mut u32, n: u32) {
    *counter = counter.saturating_add(n);
}

fn finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, Vector2};

    /// y' = lambda y + t-dependent forcing, exact y = cos t (lambda = -2).
    struct Forced;
    impl OdeSystem<1> for Forced {
        fn rhs(&self, t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
            SVector::<f64, 1>::new(-2.0 * (y[0] - t.cos()) - t.sin())
        }
        fn jacobian(&self, _t: f64, _y: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
            SMatrix::<f64, 1, 1>::new(-2.0)
        }
    }

    /// Harmonic oscillator y'' = -y, exact (cos t, -sin t).
    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn rhs(&self, _t: f64, y: &Vector2<f64>) -> Vector2<f64> {
            Vector2::new(y[1], -y[0])
        }
        fn jacobian(&self, _t: f64, _y: &Vector2<f64>) -> SMatrix<f64, 2, 2> {
            SMatrix::<f64, 2, 2>::new(0.0, 1.0, -1.0, 0.0)
        }
    }

    #[test]
    fn tight_tolerance_matches_exact_solutions() {
        let mut y = SVector::<f64, 1>::new(1.0);
        dopri5(&Forced, 0.0, 10.0, &mut y, 1e-12, &[1e-14], 1_000_000).unwrap();
        assert!((y[0] - 10f64.cos()).abs() < 1e-10, "{}", y[0]);

        let mut y = Vector2::new(1.0, 0.0);
        dopri5(
            &Oscillator,
            0.0,
            20.0,
            &mut y,
            1e-12,
            &[1e-14; 2],
            1_000_000,
        )
        .unwrap();
        assert!((y[0] - 20f64.cos()).abs() < 1e-9, "{}", y[0]);
        assert!((y[1] + 20f64.sin()).abs() < 1e-9, "{}", y[1]);
    }

    #[test]
    fn backward_integration_returns_to_start() {
        let mut y = Vector2::new(1.0, 0.0);
        dopri5(&Oscillator, 0.0, 3.0, &mut y, 1e-12, &[1e-14; 2], 1_000_000).unwrap();
        dopri5(&Oscillator, 3.0, 0.0, &mut y, 1e-12, &[1e-14; 2], 1_000_000).unwrap();
        assert!((y[0] - 1.0).abs() < 1e-10 && y[1].abs() < 1e-10, "{y:?}");
    }

    /// Empirical order with constant steps: one call per step, with a tolerance so loose that
    /// the single (clipped) step of each call is accepted.
    #[test]
    fn fifth_order_with_fixed_steps() {
        let run = |n: usize| {
            let mut y = Vector2::new(1.0, 0.0);
            let h = 2.0 / n as f64;
            for k in 0..n {
                let t = k as f64 * h;
                dopri5(&Oscillator, t, t + h, &mut y, 1e3, &[1e3; 2], 10).unwrap();
            }
            ((y[0] - 2f64.cos()).powi(2) + (y[1] + 2f64.sin()).powi(2)).sqrt()
        };
        let (e1, e2) = (run(20), run(40));
        let order = (e1 / e2).log2();
        assert!((order - 5.0).abs() < 0.3, "observed order {order}");
    }

    #[test]
    fn too_many_steps_leaves_y_unchanged() {
        let mut y = Vector2::new(1.0, 0.0);
        let r = dopri5(&Oscillator, 0.0, 100.0, &mut y, 1e-12, &[1e-14; 2], 5);
        assert!(matches!(r, Err(OdeError::TooManySteps { .. })), "{r:?}");
        assert_eq!(y, Vector2::new(1.0, 0.0));
    }
}
