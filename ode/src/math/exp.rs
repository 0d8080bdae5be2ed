//! e^x from IEEE additions, multiplications and integer operations alone, so that every target
//! gives the same bits, with half the latency of the `libm` crate's.
//!
//! The `libm` crate's exp (musl's older one, from FreeBSD) has a division on its path and takes
//! about 26 ns from argument to result on the machines measured, this one about 15 ns. The models
//! evaluate exp once per right-hand side near a velocity reversal, on the chain from one RODAS4
//! stage to the next, and those are the longest fixed-cost steps of a real-time loop.
//!
//! x = k ln2 + r with |r| <= ln2/2, so e^x = 2^k e^r, and e^r from its Taylor polynomial to
//! degree 13 (the next term is below 2^-57 of the result), evaluated in Estrin's scheme so that
//! the chain from r to the result is five multiply-add levels deep rather than thirteen. No table:
//! a table-driven exp (the usual way to a shorter polynomial) was tried, and its 2 KiB table,
//! touched only near reversals, came back from memory at each one, so the longest steps got
//! longer while the typical ones got shorter.

/// 1 / ln 2.
const INV_LN2: f64 = std::f64::consts::LOG2_E;
/// ln 2 to 42 significant bits, so that k ln2 is exact for |k| < 2^11 (|x| < 1400) ...
const LN2_HI: f64 = 0.693_147_180_559_890_3;
/// ... and the rest of it.
const LN2_LO: f64 = 5.497_923_018_708_371e-14;
/// 1.5 2^52: adding it rounds a double below 2^51 to the nearest integer, in the low bits.
const ROUND_SHIFT: f64 = 6_755_399_441_055_744.0;
/// Where the fast path ends: e^x and 2^k are normal doubles inside it.
const FAST_LIMIT: f64 = 707.0;
/// Beyond this e^x overflows (ln of the largest double is 709.78...).
const OVERFLOW_AT: f64 = 709.8;
/// Below this e^x rounds to 0 (ln 2^-1075 is -745.13...).
const UNDERFLOW_AT: f64 = -745.2;

/// e^x: infinity beyond 709.78, 0 below -745.13, subnormal between, NaN for NaN.
#[inline]
pub fn exp(x: f64) -> f64 {
    if x.abs() < FAST_LIMIT {
        let (k, r) = reduce(x);
        exp_reduced(r) * pow2(k)
    } else {
        exp_beyond_fast_range(x)
    }
}

/// (k, r) with x = k ln2 + r and |r| <= ln2/2 (up to rounding), for |x| < 1400.
#[inline]
fn reduce(x: f64) -> (i64, f64) {
    let shifted = x * INV_LN2 + ROUND_SHIFT;
    let k = (shifted.to_bits() as i64).wrapping_sub(ROUND_SHIFT.to_bits() as i64);
    let k_f64 = shifted - ROUND_SHIFT;
    (k, (x - k_f64 * LN2_HI) - k_f64 * LN2_LO)
}

/// e^r for |r| <= ln2/2, as 1 + (r + r^2 q(r)) with q the Taylor polynomial of (e^r - 1 - r) / r^2.
#[inline]
fn exp_reduced(r: f64) -> f64 {
    const C: [f64; 12] = [
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5_040.0,
        1.0 / 40_320.0,
        1.0 / 362_880.0,
        1.0 / 3_628_800.0,
        1.0 / 39_916_800.0,
        1.0 / 479_001_600.0,
        1.0 / 6_227_020_800.0,
    ];
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let pairs = [
        C[0] + C[1] * r,
        C[2] + C[3] * r,
        C[4] + C[5] * r,
        C[6] + C[7] * r,
        C[8] + C[9] * r,
        C[10] + C[11] * r,
    ];
    let quads = [
        pairs[0] + pairs[1] * r2,
        pairs[2] + pairs[3] * r2,
        pairs[4] + pairs[5] * r2,
    ];
    let q = (quads[0] + quads[1] * r4) + quads[2] * r8;
    1.0 + (r + r2 * q)
}

/// 2^k for k in [-1022, 1023].
#[inline]
fn pow2(k: i64) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// The edges: NaN, overflow, and results near the top of the range or subnormal, where 2^k
/// itself is not a normal double and is applied in two factors.
#[cold]
#[inline(never)]
fn exp_beyond_fast_range(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x > OVERFLOW_AT {
        return f64::INFINITY;
    }
    if x < UNDERFLOW_AT {
        return 0.0;
    }
    let (k, r) = reduce(x);
    let m = exp_reduced(r);
    if k > 0 {
        // k up to 1024: the last factor 2 overflows to infinity where e^x does.
        m * pow2(k - 1) * 2.0
    } else {
        // k down to -1075: m 2^(k + 1000) is normal and exact, the last factor rounds once.
        m * pow2(k + 1000) * pow2(-1000)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::tests::ulps;

    /// The split of ln 2: the high part has 42 significant bits (so k ln2_hi is exact for the
    /// k the range needs, |k| <= 1075 < 2^11), and the two parts add up to ln 2.
    #[test]
    fn ln2_splits_into_an_exact_high_part_and_the_rest() {
        assert_eq!(LN2_HI.to_bits() & ((1 << 11) - 1), 0);
        assert_eq!(LN2_HI + LN2_LO, std::f64::consts::LN_2);
        assert!(LN2_LO.abs() < 2f64.powi(-42));
    }

    /// Within one unit in the last place of the platform's C libm (glibc's where the tests run,
    /// itself within 0.51 of the exact result) over 4 million arguments across the whole range.
    #[test]
    fn within_one_ulp_of_the_c_libm_over_the_whole_range() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut worst = (0, 0.0);
        for i in 0..4_000_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            let x = match i % 4 {
                0 => -746.0 + 1456.0 * u,
                1 => -100.0 * u,
                2 => (u - 0.5) * 1e-3,
                _ => -745.2 + 40.0 * u,
            };
            let d = ulps(exp(x), x.exp());
            if d > worst.0 {
                worst = (d, x);
            }
        }
        assert!(worst.0 <= 1, "{} ulps at x = {:e}", worst.0, worst.1);
    }

    #[test]
    fn edges_and_exact_values() {
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-0.0), 1.0);
        assert_eq!(exp(1e-300), 1.0);
        assert!(ulps(exp(1.0), std::f64::consts::E) <= 1);
        assert_eq!(exp(std::f64::consts::LN_2), 2.0);
        // The largest argument short of overflow (the next one up gives infinity).
        let top = 709.782_712_893_384;
        assert!(exp(top).is_finite() && ulps(exp(top), top.exp()) <= 1);
        assert_eq!(exp(top.next_up()), f64::INFINITY);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(f64::MAX), f64::INFINITY);
        assert_eq!(exp(-745.133_219_101_941), 5e-324);
        assert_eq!(exp(-745.14), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(-f64::MAX), 0.0);
        assert!(exp(f64::NAN).is_nan());
        // Both sides of the fast path's limit.
        for x in [-FAST_LIMIT, FAST_LIMIT] {
            for y in [x.next_down(), x, x.next_up()] {
                assert!(ulps(exp(y), y.exp()) <= 1, "x = {y}");
            }
        }
    }
}
