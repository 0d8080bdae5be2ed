//! The transcendental functions of every FMU step, from one portable implementation.
//!
//! `f64::exp`, `tanh`, `sin_cos` and `powf` call the platform's C libm: glibc on Linux, mingw-w64's
//! on Windows. Those round some results differently in the last bit, and the FMUs' error-controlled
//! integrators turn one bit into a different step sequence, so the same archive gave results on
//! Windows that differ from Linux (6.6e-7 of a signal's largest value in case V). The `libm` crate
//! is pure Rust (a port of musl's, itself from FreeBSD's msun): the same IEEE operations on every
//! target, so the same bits. Everything the models and the integrators evaluate on a step path
//! comes through here; `sqrt` is not here because IEEE 754 rounds it correctly everywhere.

/// e^x.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// e^-a. Beyond a = 746 that is 0; returning it directly skips the underflow path, which is
/// costly when the mover slides (|v| / vs = 300 puts a at 9e4).
#[inline]
pub fn exp_neg(a: f64) -> f64 {
    if a > 746.0 { 0.0 } else { libm::exp(-a) }
}

/// tanh x.
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// x^y.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// log10 x.
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Against the platform's C libm (glibc's where the tests run) over the ranges the models use:
    /// at most 1 unit in the last place apart for exp, sin, cos and pow, 2 for log10 and 3 for tanh
    /// (musl's tanh goes through expm1); they differ in about one value in ten, which is why the
    /// paper's figures moved in their last digits when the models came here.
    #[test]
    fn within_a_few_ulps_of_the_c_libm() {
        let mut worst = [0; 6];
        for k in 0..200_000 {
            let x = -40.0 + 80.0 * k as f64 / 200_000.0;
            let (s, c) = sin_cos(x);
            let p = 1e-6 + k as f64 / 10_000.0;
            let d = [
                ulps(exp(x), x.exp()),
                ulps(tanh(x / 8.0), (x / 8.0).tanh()),
                ulps(s, x.sin()),
                ulps(c, x.cos()),
                ulps(powf(p, -0.25), p.powf(-0.25)),
                ulps(log10(p), p.log10()),
            ];
            for (w, d) in worst.iter_mut().zip(d) {
                *w = (*w).max(d);
            }
        }
        let bound = [1, 3, 1, 1, 1, 2];
        assert!(
            worst.iter().zip(bound).all(|(w, b)| *w <= b),
            "ulps (exp, tanh, sin, cos, pow, log10): {worst:?} > {bound:?}"
        );
    }

    #[test]
    fn exp_neg_is_exp_of_minus_a_and_zero_past_underflow() {
        let around_underflow = [745.0, 745.13, 745.2, 746.0, 746.5, 9e4, f64::INFINITY];
        for a in [0.0, 1e-3, 0.5, 1.0, 30.0, 700.0]
            .into_iter()
            .chain(around_underflow)
        {
            assert_eq!(exp_neg(a).to_bits(), exp(-a).to_bits(), "a = {a}");
        }
        assert_eq!(exp_neg(9e4), 0.0);
        assert!(exp_neg(f64::NAN).is_nan());
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(powf(10.0, 2.0), 100.0);
        assert_eq!(log10(1000.0), 3.0);
    }
}
