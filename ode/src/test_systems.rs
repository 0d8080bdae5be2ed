//! Test problems with known solutions, shared by the integrators' unit tests.

use crate::OdeSystem;
use nalgebra::{Matrix2, Vector2};

/// Linear system with eigenvalues -1 and -1000: from (1, 0) its solution is
/// [`StiffLinear::exact`].
pub(crate) struct StiffLinear;

impl StiffLinear {
    /// u = 2 e^-t - e^-1000t, v = -e^-t + e^-1000t.
    pub(crate) fn exact(t: f64) -> Vector2<f64> {
        let (e1, e1000) = ((-t).exp(), (-1000.0 * t).exp());
        Vector2::new(2.0 * e1 - e1000, -e1 + e1000)
    }
}

impl OdeSystem<2> for StiffLinear {
    fn rhs(&self, _t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        self.jacobian(0.0, y) * y
    }
    fn jacobian(&self, _t: f64, _y: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::new(998.0, 1998.0, -999.0, -1999.0)
    }
    fn time_derivative(&self, _t: f64, _y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::zeros()
    }
}
