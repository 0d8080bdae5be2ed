//! LU factorisation with partial pivoting on static matrices: allocation-free and usable for any
//! const N (nalgebra's own `lu()` needs type-level bounds on N that generic code cannot state
//! without leaking them into every caller's signature).

use nalgebra::{SMatrix, SVector};

/// P A = L U, stored packed: U on and above the diagonal, L (unit diagonal) below.
pub(crate) struct Lu<const N: usize> {
    lu: SMatrix<f64, N, N>,
    perm: [usize; N],
    /// 1 / U_ii: a solve multiplies where it would divide, once per stage and row.
    inv_diag: [f64; N],
}

impl<const N: usize> Lu<N> {
    /// Factors `a`; `None` if it is singular to working precision (a pivot no larger than
    /// N eps |A|_max, i.e. a condition number beyond what f64 can resolve) or not finite.
    pub(crate) fn factor(mut a: SMatrix<f64, N, N>) -> Option<Self> {
        if !a.iter().all(|v| v.is_finite()) {
            return None;
        }
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if scale == 0.0 {
            return None;
        }
        let tiny = N as f64 * f64::EPSILON * scale;
        let mut perm = [0usize; N];
        for (k, p) in perm.iter_mut().enumerate() {
            *p = k;
        }
        for k in 0..N {
            let mut p = k;
            for i in k + 1..N {
                if a[(i, k)].abs() > a[(p, k)].abs() {
                    p = i;
                }
            }
            if a[(p, k)].abs() <= tiny {
                return None;
            }
            if p != k {
                a.swap_rows(p, k);
                perm.swap(p, k);
            }
            let pivot = a[(k, k)];
            for i in k + 1..N {
                let l = a[(i, k)] / pivot;
                a[(i, k)] = l;
                for j in k + 1..N {
                    a[(i, j)] -= l * a[(k, j)];
                }
            }
        }
        let mut inv_diag = [0.0; N];
        for (k, d) in inv_diag.iter_mut().enumerate() {
            *d = 1.0 / a[(k, k)];
        }
        Some(Self {
            lu: a,
            perm,
            inv_diag,
        })
    }

    /// Solves A x = b.
    #[inline(always)]
    pub(crate) fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let mut x = SVector::<f64, N>::zeros();
        for i in 0..N {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                s -= self.lu[(i, j)] * x[j];
            }
            x[i] = s;
        }
        for i in (0..N).rev() {
            let mut s = x[i];
            for j in i + 1..N {
                s -= self.lu[(i, j)] * x[j];
            }
            x[i] = s * self.inv_diag[i];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 4.0);
        let x = Vector3::new(1.0, -2.0, 0.5);
        let lu = Lu::factor(a).unwrap();
        let got = lu.solve(&(a * x));
        assert!((got - x).norm() < 1e-14, "{got:?}");
    }

    #[test]
    fn detects_singular_and_non_finite() {
        let a = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(Lu::factor(a).is_none());
        assert!(Lu::factor(Matrix3::<f64>::zeros()).is_none());
        let mut b = Matrix3::<f64>::identity();
        b[(1, 2)] = f64::NAN;
        assert!(Lu::factor(b).is_none());
    }
}
