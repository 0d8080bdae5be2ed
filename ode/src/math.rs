//! The transcendental functions of every FMU step, from portable implementations.
//!
//! `f64::exp`, `tanh`, `sin_cos` and `powf` call the platform's C libm: glibc on Linux, mingw-w64's
//! on Windows. Those round some results differently in the last bit, and the FMUs' error-controlled
//! integrators turn one bit into a different step sequence, so the same archive gave results on
//! Windows that differ from Linux (6.6e-7 of a signal's largest value in case V). exp is this
//! crate's own ([`exp`], the one on the models' chains of dependent operations, made fast); the
//! rest come from the `libm` crate, pure Rust (a port of musl's, itself from FreeBSD's msun).
//! Both are the same IEEE operations on every target, so the same bits. Everything the models and
//! the integrators evaluate on a step path comes through here; `sqrt` is not here because IEEE
//! 754 rounds it correctly everywhere.

mod exp;

pub use exp::exp;

/// Beyond this a, [`exp_neg`] is 0: e^-100 < 2^-144, so that added to an O(1) level it is
/// below that level's last bit by a factor 2^90 and more.
pub const EXP_NEG_CUTOFF: f64 = 100.0;

/// e^-a, or 0 beyond a = [`EXP_NEG_CUTOFF`]. The models use it for the Stribeck term
/// Fc + (Fs - Fc) e^-(v/vs)^2 and its derivative, where Fc > 0 absorbs anything smaller than
/// 2^-53 Fc: the results are the same bits as with e^-a itself (for Fs / Fc under 2^90).
/// What the cutoff saves is subnormal arithmetic: between a = 354 and 746, e^-a, its products
/// with the states and the Jacobian's products of two such terms in the LU elimination fall
/// below the smallest normal double, and each operation on one takes a microcode assist on
/// x86 (tens to hundreds of cycles). At every velocity reversal of the mover a fixed-cost plant
/// step cost 2.4 times its median from that alone. Returning early also skips the underflow
/// path while the mover slides (|v| / vs = 300 puts a at 9e4).
#[inline]
pub fn exp_neg(a: f64) -> f64 {
    if a > EXP_NEG_CUTOFF { 0.0 } else { exp(-a) }
}

/// x^(1/4), as two square roots: the step-size controllers raise error ratios to 1/4 on every
/// step, and IEEE 754 rounds sqrt correctly on every target, so this is as portable as `pow` at
/// a tenth of the portable `pow`'s work (within 1 unit in the last place of it; the error ratio
/// needs far less). Infinity for infinity, 0 for 0, NaN below 0.
#[inline]
pub fn quarter_root(x: f64) -> f64 {
    x.sqrt().sqrt()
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

    /// How many representable f64 values lie between a and b (the exp module's tests use it too).
    pub(super) fn ulps(a: f64, b: f64) -> u64 {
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

    /// Within one unit in the last place of pow(x, 1/4) over the error ratios a controller
    /// meets (1e-12 to 1e12), and exact where x is a fourth power of a power of two.
    #[test]
    fn quarter_root_is_pow_one_quarter() {
        let mut worst = 0;
        for k in 0..200_000 {
            let x = powf(10.0, -12.0 + 24.0 * k as f64 / 200_000.0);
            worst = worst.max(ulps(quarter_root(x), powf(x, 0.25)));
        }
        assert!(worst <= 1, "{worst} ulps");
        for (x, r) in [(16.0, 2.0), (0.0625, 0.5), (1.0, 1.0), (0.0, 0.0)] {
            assert_eq!(quarter_root(x), r);
        }
        assert_eq!(quarter_root(f64::INFINITY), f64::INFINITY);
        assert!(quarter_root(-1.0).is_nan());
    }

    #[test]
    fn exp_neg_is_exp_of_minus_a_up_to_the_cutoff_and_zero_beyond() {
        for a in [0.0, 1e-3, 0.5, 1.0, 30.0, 99.9, EXP_NEG_CUTOFF] {
            assert_eq!(exp_neg(a).to_bits(), exp(-a).to_bits(), "a = {a}");
        }
        for a in [
            100.000_000_1,
            354.0,
            708.4,
            745.13,
            746.0,
            9e4,
            f64::INFINITY,
        ] {
            assert_eq!(exp_neg(a), 0.0, "a = {a}");
        }
        // What is left out is absorbed by an O(1) level with 90 bits to spare ...
        assert!(exp(-EXP_NEG_CUTOFF) < 2f64.powi(-144));
        assert_eq!(1.0 + exp(-EXP_NEG_CUTOFF) * 2f64.powi(90), 1.0);
        // ... and the square of what is kept is a normal double, 200 decades above the smallest.
        assert!(exp(-EXP_NEG_CUTOFF).powi(2) > 1e200 * f64::MIN_POSITIVE);
        assert!(exp_neg(f64::NAN).is_nan());
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(powf(10.0, 2.0), 100.0);
        assert_eq!(log10(1000.0), 3.0);
    }
}
