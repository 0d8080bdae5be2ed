//! RODAS4: its tableau and one step of it, shared by the error-controlled integrator and the
//! fixed-cost one. The tableau: Hairer & Wanner, "Solving Ordinary Differential Equations II"
//! (2nd ed., sec. VI.4, Table 4.2 and their code RODAS, METH = 1). Six stages, order 4 with an embedded
//! order-3 solution, L-stable and stiffly accurate, gamma = 1/4.
//!
//! The coefficients are in the transformed form u_i = sum_j gamma_ij k_j (their eq. IV.7.4'):
//!
//! ```text
//! (I/(h gamma) - J) u_i = f(t + c_i h, y0 + sum_{j<i} a_ij u_j) + sum_{j<i} (c_ij / h) u_j
//!                         + d_i h df/dt
//! y1 = y0 + sum_i m_i u_i
//! ```
//!
//! which needs no product with J. Stiff accuracy shows as m = (a_6j, 1): y1 is the stage-6
//! argument plus u_6, the embedded solution is the stage-6 argument, so the error estimate is u_6.

use crate::linalg::Lu;
use crate::{OdeSystem, Stats};
use nalgebra::{SMatrix, SVector};

/// Number of stages.
pub(crate) const STAGES: usize = 6;

/// Diagonal gamma_ii of the method.
pub(crate) const GAMMA: f64 = 0.25;

/// Stage times c_i = alpha_i = sum_j alpha_ij.
pub(crate) const C: [f64; STAGES] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];

/// d_i = gamma_i = sum_j gamma_ij: weight of h df/dt in stage i.
pub(crate) const D: [f64; STAGES] = [0.25, -0.1043, 0.1035, -0.362_000_000_000_002_3e-1, 0.0, 0.0];

const A51: f64 = 0.122_122_450_922_664_1e1;
const A52: f64 = 0.601_913_448_128_862_9e1;
const A53: f64 = 0.125_370_833_293_208_7e2;
const A54: f64 = -0.687_886_036_105_895;

/// a_ij (transformed), row i = stage i, only j < i used.
pub(crate) const A: [[f64; STAGES - 1]; STAGES] = [
    [0.0; 5],
    [0.1544e1, 0.0, 0.0, 0.0, 0.0],
    [
        0.946_678_528_081_582_6,
        0.255_701_169_898_328_4,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.331_482_518_706_852_1e1,
        0.289_612_401_597_220_1e1,
        0.998_641_913_997_781_7,
        0.0,
        0.0,
    ],
    [A51, A52, A53, A54, 0.0],
    [A51, A52, A53, A54, 1.0],
];

/// c_ij (transformed), row i = stage i, only j < i used.
pub(crate) const CC: [[f64; STAGES - 1]; STAGES] = [
    [0.0; 5],
    [-0.56688e1, 0.0, 0.0, 0.0, 0.0],
    [
        -0.243_009_335_683_387_5e1,
        -0.206_359_915_709_191_5,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.107_352_905_815_137_5,
        -0.959_456_225_102_335_5e1,
        -0.204_702_861_480_961_6e2,
        0.0,
        0.0,
    ],
    [
        0.749_644_331_396_764_7e1,
        -0.102_468_043_146_435_2e2,
        -0.339_999_035_281_990_5e2,
        0.117_089_089_320_616e2,
        0.0,
    ],
    [
        0.808_324_679_592_152_2e1,
        -0.798_113_298_806_489_3e1,
        -0.315_215_943_287_437_1e2,
        0.163_193_054_312_313_6e2,
        -0.605_881_823_883_405_4e1,
    ],
];

/// Weights of the order-4 solution (stiffly accurate: row 6 of A, then 1).
#[cfg(test)]
pub(crate) const M: [f64; STAGES] = [A51, A52, A53, A54, 1.0, 1.0];

/// Weights of the embedded order-3 solution (the stage-6 argument).
#[cfg(test)]
pub(crate) const M_HAT: [f64; STAGES] = [A51, A52, A53, A54, 1.0, 0.0];

/// Why one step attempt produced no usable result.
pub(crate) enum AttemptFailure {
    NonFinite,
    Singular,
}

/// The six RODAS4 stages of one step of signed size `h` from (t, y), with f, J and df/dt at
/// (t, y): the new y and the local error estimate u_6 (what error control, when used, weighs).
pub(crate) fn rodas4_step<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &SVector<f64, N>,
    (f0, jac, f_t): (&SVector<f64, N>, &SMatrix<f64, N, N>, &SVector<f64, N>),
    h: f64,
    stats: &mut Stats,
) -> Result<(SVector<f64, N>, SVector<f64, N>), AttemptFailure> {
    let w = SMatrix::<f64, N, N>::identity() * (1.0 / (h * GAMMA)) - jac;
    // Autonomous systems (held inputs) have df/dt = 0: skip its terms rather than add zeros.
    let non_autonomous = f_t.iter().any(|&x| x != 0.0);
    let lu = Lu::factor(w).ok_or(AttemptFailure::Singular)?;
    let mut u = [SVector::<f64, N>::zeros(); STAGES];
    let mut arg = *y;
    for i in 0..STAGES {
        let mut rhs = if i == 0 {
            *f0
        } else {
            arg = *y;
            for (j, uj) in u.iter().enumerate().take(i) {
                arg += uj * A[i][j];
            }
            bump(&mut stats.rhs_evals);
            sys.rhs(t + C[i] * h, &arg)
        };
        for (j, uj) in u.iter().enumerate().take(i) {
            rhs += uj * (CC[i][j] / h);
        }
        if non_autonomous && D[i] != 0.0 {
            rhs += f_t * (D[i] * h);
        }
        u[i] = lu.solve(&rhs);
        if !all_finite(&u[i]) {
            return Err(AttemptFailure::NonFinite);
        }
    }
    // Stiffly accurate: y1 = stage-6 argument + u6, the embedded solution is that argument.
    let err_vec = u[STAGES - 1];
    let y_new = arg + err_vec;
    if !all_finite(&y_new) {
        return Err(AttemptFailure::NonFinite);
    }
    Ok((y_new, err_vec))
}

pub(crate) fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Counters saturate rather than wrap or panic on overflow.
pub(crate) fn bump(counter: &mut u32) {
    *counter = counter.saturating_add(1);
}

#[cfg(test)]
mod tests {
    //! The order conditions are checked on the untransformed coefficients (alpha_ij, gamma_ij,
    //! b_i) recovered from the transformed ones, with beta = alpha + Gamma (diagonal included):
    //! in that form they read like Runge-Kutta conditions, with beta on edges to a node with one
    //! child (the Jacobian term is linear) and alpha elsewhere (HW Table IV.7.1).
    use super::*;
    use nalgebra::{Complex, DMatrix, DVector};

    struct Untransformed {
        alpha: DMatrix<f64>,
        beta: DMatrix<f64>,
        gamma: DMatrix<f64>,
        b: DVector<f64>,
        b_hat: DVector<f64>,
    }

    fn untransform() -> Untransformed {
        let s = STAGES;
        // Gamma^-1 = diag(1/gamma) - C, A_t = alpha Gamma^-1, m^T = b^T Gamma^-1.
        let mut gamma_inv = DMatrix::<f64>::identity(s, s) / GAMMA;
        let mut a_t = DMatrix::<f64>::zeros(s, s);
        for i in 0..s {
            for j in 0..i {
                gamma_inv[(i, j)] = -CC[i][j];
                a_t[(i, j)] = A[i][j];
            }
        }
        let gamma = gamma_inv.clone().try_inverse().unwrap();
        let alpha = &a_t * &gamma;
        let b = (DVector::from_row_slice(&M).transpose() * &gamma).transpose();
        let b_hat = (DVector::from_row_slice(&M_HAT).transpose() * &gamma).transpose();
        let beta = &alpha + &gamma;
        Untransformed {
            alpha,
            beta,
            gamma,
            b,
            b_hat,
        }
    }

    /// Residuals of the 8 conditions up to order 4 for weights `b`.
    fn order_residuals(u: &Untransformed, b: &DVector<f64>) -> [f64; 8] {
        let one = DVector::from_element(STAGES, 1.0);
        let c = &u.alpha * &one;
        let c2 = c.component_mul(&c);
        let c3 = c2.component_mul(&c);
        let beta1 = &u.beta * &one;
        let beta2 = &u.beta * &beta1;
        let beta3 = &u.beta * &beta2;
        [
            b.dot(&one) - 1.0,
            b.dot(&beta1) - 1.0 / 2.0,
            b.dot(&c2) - 1.0 / 3.0,
            b.dot(&beta2) - 1.0 / 6.0,
            b.dot(&c3) - 1.0 / 4.0,
            b.dot(&c.component_mul(&(&u.alpha * &beta1))) - 1.0 / 8.0,
            b.dot(&(&u.beta * &c2)) - 1.0 / 12.0,
            b.dot(&beta3) - 1.0 / 24.0,
        ]
    }

    #[test]
    fn order_conditions_hold_to_order_4() {
        let u = untransform();
        for (k, r) in order_residuals(&u, &u.b).iter().enumerate() {
            assert!(r.abs() < 1e-12, "order-4 condition {k}: residual {r:e}");
        }
    }

    #[test]
    fn embedded_solution_has_order_3_not_4() {
        let u = untransform();
        let r = order_residuals(&u, &u.b_hat);
        for (k, r) in r[..4].iter().enumerate() {
            assert!(r.abs() < 1e-12, "order-3 condition {k}: residual {r:e}");
        }
        // The estimate must see the h^4 term, else it would not measure the error.
        assert!(r[4..].iter().any(|r| r.abs() > 1e-3), "{r:?}");
    }

    #[test]
    fn stage_times_and_gamma_sums_are_consistent() {
        let u = untransform();
        for i in 0..STAGES {
            let c: f64 = (0..STAGES).map(|j| u.alpha[(i, j)]).sum();
            let d: f64 = (0..STAGES).map(|j| u.gamma[(i, j)]).sum();
            assert!((c - C[i]).abs() < 1e-12, "c_{i}: {c} vs {}", C[i]);
            assert!((d - D[i]).abs() < 1e-12, "d_{i}: {d} vs {}", D[i]);
        }
    }

    #[test]
    fn stiffly_accurate() {
        // b_i = beta_si and alpha_s = 1: y1 is the last stage, so R(inf) = 0 follows from A-stability.
        let u = untransform();
        for j in 0..STAGES {
            assert!((u.b[j] - u.beta[(STAGES - 1, j)]).abs() < 1e-12);
        }
        assert_eq!(C[STAGES - 1], 1.0);
    }

    /// Stability function R(z) = 1 + z b^T (I - z beta)^-1 1 (beta lower triangular).
    fn stability(u: &Untransformed, z: Complex<f64>) -> Complex<f64> {
        let mut k = [Complex::new(0.0, 0.0); STAGES];
        for i in 0..STAGES {
            let mut acc = Complex::new(1.0, 0.0);
            for (j, kj) in k.iter().enumerate().take(i) {
                acc += z * u.beta[(i, j)] * kj;
            }
            k[i] = acc / (Complex::new(1.0, 0.0) - z * u.beta[(i, i)]);
        }
        let mut r = Complex::new(1.0, 0.0);
        for (i, ki) in k.iter().enumerate() {
            r += z * u.b[i] * ki;
        }
        r
    }

    #[test]
    fn l_stable() {
        let u = untransform();
        // A-stable: poles at 1/gamma > 0, so |R| <= 1 on the imaginary axis suffices.
        for k in 0..4000 {
            let y = 10f64.powf(-3.0 + 9.0 * k as f64 / 4000.0);
            let r = stability(&u, Complex::new(0.0, y)).norm();
            assert!(r <= 1.0 + 1e-12, "|R(i {y})| = {r}");
        }
        for x in [-1e6, -1e9, -1e12] {
            let r = stability(&u, Complex::new(x, 0.0)).norm();
            assert!(r < 1e-5, "|R({x})| = {r}");
        }
    }
}
