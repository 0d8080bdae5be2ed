//! Check of the paper's SPR assumption on the error transfer function (eq 11-15).
//!
//! With u = -M_g H(s) e + M xd'' + F_hat and M x'' = u - F, the error obeys
//! (M s^2 + M_g H(s)) e = -F_tilde = -(sigma1 s + sigma0) z_tilde, so
//!     G(s) = (sigma1 s + sigma0) / (M s^2 + M_g H(s)),      eq 11 with M_g = M.
//! Eq 12 prints the denominator as M s^2 + H(s), dropping the M on H; eq 11 and the control law
//! (eq 10) agree on M H(s), which is what is checked here (the two coincide for M = 1).
//! Multiplying through by (tau s + 1), with H(s) = E (Kp + Kd s + Ki/(tau s + 1)):
//!     num(s) = (sigma1 s + sigma0)(tau s + 1)
//!     den(s) = M s^2 (tau s + 1) + M_g E ((Kp + Kd s)(tau s + 1) + Ki)
//! The Lyapunov argument of eq 14-15 needs G to be SPR (Kalman-Yakubovich). For a scalar proper
//! rational G this holds iff (Khalil, Lemma 6.1): den is Hurwitz, Re G(jw) > 0 for every real w,
//! and G(inf) > 0 or, when G(inf) = 0 (relative degree 1), lim_{w->inf} w^2 Re G(jw) > 0.
//! For this G the high-frequency condition reduces to E Kd M_g / M > sigma0 / sigma1 (derived in
//! [`high_frequency_limit`]); Table 1 (Kd = 6, sigma0/sigma1 = 316) is far from it.

use crate::params::ControllerParams;
use nalgebra::{Complex, DMatrix};
use ode::math;
use std::fmt;

/// A real polynomial, coefficients in ascending powers, no zero leading coefficient.
#[derive(Clone, Debug, PartialEq)]
pub struct Poly {
    coeffs: Vec<f64>,
}

impl Poly {
    /// From ascending coefficients c0 + c1 s + ...; exact zero leading coefficients are dropped.
    pub fn new(ascending: &[f64]) -> Self {
        let mut coeffs = ascending.to_vec();
        while coeffs.last() == Some(&0.0) {
            coeffs.pop();
        }
        Poly { coeffs }
    }

    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// Degree; `None` for the zero polynomial.
    pub fn degree(&self) -> Option<usize> {
        self.coeffs.len().checked_sub(1)
    }

    pub fn mul(&self, other: &Poly) -> Poly {
        if self.coeffs.is_empty() || other.coeffs.is_empty() {
            return Poly { coeffs: Vec::new() };
        }
        let mut c = vec![0.0; self.coeffs.len() + other.coeffs.len() - 1];
        for (i, a) in self.coeffs.iter().enumerate() {
            for (j, b) in other.coeffs.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(&c)
    }

    pub fn add(&self, other: &Poly) -> Poly {
        let n = self.coeffs.len().max(other.coeffs.len());
        let at = |p: &Poly, i: usize| p.coeffs.get(i).copied().unwrap_or(0.0);
        Poly::new(
            &(0..n)
                .map(|i| at(self, i) + at(other, i))
                .collect::<Vec<_>>(),
        )
    }

    pub fn scale(&self, k: f64) -> Poly {
        Poly::new(&self.coeffs.iter().map(|c| c * k).collect::<Vec<_>>())
    }

    /// Horner evaluation at a complex point.
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        self.coeffs
            .iter()
            .rev()
            .fold(Complex::new(0.0, 0.0), |acc, &c| acc * s + c)
    }

    /// Routh-Hurwitz test: every root has a negative real part. A zero in the first column
    /// (a root on the imaginary axis or a symmetric pair) counts as not Hurwitz.
    pub fn is_hurwitz(&self) -> bool {
        let Some(n) = self.degree() else {
            return false;
        };
        let sign = self.coeffs[n].signum();
        // Rows of the Routh array from the highest power down.
        let desc: Vec<f64> = self.coeffs.iter().rev().map(|c| c * sign).collect();
        let mut prev: Vec<f64> = desc.iter().step_by(2).copied().collect();
        let mut cur: Vec<f64> = desc.iter().skip(1).step_by(2).copied().collect();
        if prev[0] <= 0.0 {
            return false;
        }
        for _ in 0..n {
            let head = cur.first().copied().unwrap_or(0.0);
            if head <= 0.0 {
                return false;
            }
            let at = |row: &[f64], j: usize| row.get(j).copied().unwrap_or(0.0);
            let len = prev
                .len()
                .saturating_sub(1)
                .max(cur.len().saturating_sub(1));
            let next: Vec<f64> = (0..len)
                .map(|j| (head * at(&prev, j + 1) - prev[0] * at(&cur, j + 1)) / head)
                .collect();
            prev = cur;
            cur = next;
        }
        true
    }

    /// The roots, as eigenvalues of the companion matrix.
    pub fn roots(&self) -> Vec<Complex<f64>> {
        let Some(n) = self.degree() else {
            return Vec::new();
        };
        if n == 0 {
            return Vec::new();
        }
        let lead = self.coeffs[n];
        // A leading coefficient tiny against the others puts roots beyond the range of f64
        // (sigma1 = 1e-308, say): they are reported as NaN rather than fed to the eigenvalue
        // iteration, which need not converge on a matrix with infinite entries.
        if self.coeffs[..n].iter().any(|c| !(c / lead).is_finite()) {
            return vec![Complex::new(f64::NAN, f64::NAN); n];
        }
        let companion = DMatrix::from_fn(n, n, |i, j| {
            if i == 0 {
                -self.coeffs[n - 1 - j] / lead
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        companion.complex_eigenvalues().iter().copied().collect()
    }

    /// Largest real part of the roots (-inf for a constant).
    pub fn spectral_abscissa(&self) -> f64 {
        self.roots()
            .iter()
            .map(|r| r.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// G(s) = num(s) / den(s).
#[derive(Clone, Debug, PartialEq)]
pub struct Rational {
    pub num: Poly,
    pub den: Poly,
}

impl Rational {
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        self.num.eval(s) / self.den.eval(s)
    }

    /// deg den - deg num (None when either is the zero polynomial).
    pub fn relative_degree(&self) -> Option<i64> {
        Some(self.den.degree()? as i64 - self.num.degree()? as i64)
    }

    /// Re G(jw).
    pub fn re_at(&self, omega: f64) -> f64 {
        self.eval(Complex::new(0.0, omega)).re
    }
}

/// G(s) of eq 11 for a plant mass `m_plant` and a controller whose H(s) is scaled by `m_gain`.
pub fn error_transfer_function(p: &ControllerParams, m_plant: f64, m_gain: f64) -> Rational {
    let lag = Poly::new(&[1.0, p.tau]); // tau s + 1
    let num = Poly::new(&[p.sigma0, p.sigma1]).mul(&lag);
    let plant = Poly::new(&[0.0, 0.0, m_plant]).mul(&lag); // M s^2 (tau s + 1)
    let pd = Poly::new(&[p.Kp, p.Kd]).mul(&lag).add(&Poly::new(&[p.Ki]));
    let den = plant.add(&pd.scale(m_gain * p.E));
    Rational { num, den }
}

/// lim_{w->inf} w^2 Re G(jw) for relative degree 1, from the two leading coefficients:
/// G = (b_m/a_n) [1/s + (b_{m-1}/b_m - a_{n-1}/a_n)/s^2 + O(s^-3)], and Re 1/(jw)^2 = -1/w^2, so
/// the limit is (b_m a_{n-1} - b_{m-1} a_n) / a_n^2. For eq 11 this is positive iff
/// E Kd M_g / M > sigma0 / sigma1.
pub fn high_frequency_limit(g: &Rational) -> Option<f64> {
    if g.relative_degree()? != 1 {
        return None;
    }
    let (b, a) = (g.num.coeffs(), g.den.coeffs());
    let (m, n) = (b.len() - 1, a.len() - 1);
    let b_lower = if m >= 1 { b[m - 1] } else { 0.0 };
    Some((b[m] * a[n - 1] - b_lower * a[n]) / (a[n] * a[n]))
}

/// Why G is not SPR.
#[derive(Clone, Debug, PartialEq)]
pub enum SprViolation {
    /// A pole in the closed right half-plane (largest real part given).
    DenominatorNotHurwitz { max_real_part: f64 },
    /// A zero in the closed right half-plane: an SPR function is minimum phase.
    NumeratorNotHurwitz { max_real_part: f64 },
    /// SPR needs relative degree 0 or 1.
    RelativeDegree { relative_degree: i64 },
    /// Re G(jw) <= 0 at some frequency (the worst one found).
    NegativeRealPart { omega: f64, re_g: f64 },
    /// Relative degree 1 with lim w^2 Re G(jw) <= 0.
    HighFrequency { limit: f64 },
    /// Relative degree 0 with G(inf) <= 0.
    NonPositiveAtInfinity { value: f64 },
}

impl fmt::Display for SprViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SprViolation::DenominatorNotHurwitz { max_real_part } => write!(
                f,
                "denominator not Hurwitz (largest pole real part {max_real_part:.6e})"
            ),
            SprViolation::NumeratorNotHurwitz { max_real_part } => write!(
                f,
                "numerator not Hurwitz (largest zero real part {max_real_part:.6e})"
            ),
            SprViolation::RelativeDegree { relative_degree } => {
                write!(f, "relative degree {relative_degree} (SPR needs 0 or 1)")
            }
            SprViolation::NegativeRealPart { omega, re_g } => {
                write!(f, "Re G(jw) = {re_g:.6e} <= 0 at w = {omega:.6e} rad/s")
            }
            SprViolation::HighFrequency { limit } => {
                write!(f, "lim w^2 Re G(jw) = {limit:.6e} <= 0 as w -> inf")
            }
            SprViolation::NonPositiveAtInfinity { value } => write!(f, "G(inf) = {value:.6e} <= 0"),
        }
    }
}

/// The outcome of the SPR check.
#[derive(Clone, Debug, PartialEq)]
pub struct SprReport {
    pub is_spr: bool,
    pub violations: Vec<SprViolation>,
    /// Frequency (rad/s) of the smallest Re G(jw) found by the sweep, and that value.
    pub worst_omega: f64,
    pub worst_re: f64,
    /// lim w^2 Re G(jw) (relative degree 1 only).
    pub high_frequency_limit: Option<f64>,
    pub relative_degree: Option<i64>,
    /// Largest real part of the poles of G.
    pub max_pole_real_part: f64,
    /// The rational function checked (ascending coefficients).
    pub g: Rational,
}

impl fmt::Display for SprReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_spr {
            write!(
                f,
                "G(s) is SPR (min Re G(jw) = {:.6e} at w = {:.6e} rad/s)",
                self.worst_re, self.worst_omega
            )
        } else {
            write!(
                f,
                "G(s) of eq 11 is not SPR, so the Lyapunov proof of eq 14-15 does not apply: "
            )?;
            for (i, v) in self.violations.iter().enumerate() {
                if i > 0 {
                    f.write_str("; ")?;
                }
                write!(f, "{v}")?;
            }
            Ok(())
        }
    }
}

/// Points per decade of the frequency sweep, and its reach beyond the poles' and zeros' moduli.
const PER_DECADE: usize = 200;
const DECADES_BEYOND: f64 = 4.0;
/// Most points of the sweep (the whole range of f64 at 200 per decade), so that its work is
/// bounded whatever the parameters.
const MAX_SAMPLES: usize = 130_000;

/// The smallest Re G(jw) over w = 0 and a log sweep spanning the roots' moduli with margin,
/// refined by golden-section search around the worst sample.
fn worst_real_part(g: &Rational, roots: &[Complex<f64>]) -> (f64, f64) {
    // Roots beyond the range of f64 (NaN, infinite) do not place the sweep.
    let moduli = roots
        .iter()
        .map(|r| r.norm())
        .filter(|&m| m > 0.0 && m.is_finite());
    let lo = moduli.clone().fold(f64::INFINITY, f64::min);
    let hi = moduli.fold(0.0, f64::max);
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (1.0, 1.0) };
    let (l0, l1) = (
        math::log10(lo) - DECADES_BEYOND,
        math::log10(hi) + DECADES_BEYOND,
    );
    let n = (((l1 - l0) * PER_DECADE as f64).ceil() as usize).clamp(1, MAX_SAMPLES);
    let log_w = |i: usize| l0 + (l1 - l0) * i as f64 / n as f64;
    let (mut worst_i, mut worst) = (0, f64::INFINITY);
    for i in 0..=n {
        let re = g.re_at(math::powf(10.0, log_w(i)));
        if re < worst {
            (worst_i, worst) = (i, re);
        }
    }
    // Refine in log w between the neighbours of the worst sample.
    let (mut a, mut b) = (
        log_w(worst_i.saturating_sub(1)),
        log_w((worst_i + 1).min(n)),
    );
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..60 {
        let (c, d) = (b - phi * (b - a), a + phi * (b - a));
        if g.re_at(math::powf(10.0, c)) < g.re_at(math::powf(10.0, d)) {
            b = d;
        } else {
            a = c;
        }
    }
    let omega = math::powf(10.0, 0.5 * (a + b));
    let (omega, worst) = (omega, g.re_at(omega).min(worst));
    let at_zero = g.re_at(0.0);
    if at_zero <= worst {
        (0.0, at_zero)
    } else {
        (omega, worst)
    }
}

/// Checks a scalar rational function for strict positive realness.
pub fn check_spr_rational(g: &Rational) -> SprReport {
    let mut violations = Vec::new();
    let poles = g.den.roots();
    let max_pole_real_part = poles.iter().map(|r| r.re).fold(f64::NEG_INFINITY, f64::max);
    if !g.den.is_hurwitz() {
        violations.push(SprViolation::DenominatorNotHurwitz {
            max_real_part: max_pole_real_part,
        });
    }
    if !g.num.is_hurwitz() {
        violations.push(SprViolation::NumeratorNotHurwitz {
            max_real_part: g.num.spectral_abscissa(),
        });
    }
    let relative_degree = g.relative_degree();
    let mut hf = None;
    match relative_degree {
        Some(0) => {
            let value = g.num.coeffs().last().unwrap() / g.den.coeffs().last().unwrap();
            if value <= 0.0 {
                violations.push(SprViolation::NonPositiveAtInfinity { value });
            }
        }
        Some(1) => {
            let limit = high_frequency_limit(g).unwrap_or(f64::NAN);
            hf = Some(limit);
            if limit.is_nan() || limit <= 0.0 {
                violations.push(SprViolation::HighFrequency { limit });
            }
        }
        Some(r) => violations.push(SprViolation::RelativeDegree { relative_degree: r }),
        None => violations.push(SprViolation::RelativeDegree {
            relative_degree: i64::MIN,
        }),
    }
    let mut roots = poles;
    roots.extend(g.num.roots());
    let (worst_omega, worst_re) = worst_real_part(g, &roots);
    if worst_re.is_nan() || worst_re <= 0.0 {
        violations.push(SprViolation::NegativeRealPart {
            omega: worst_omega,
            re_g: worst_re,
        });
    }
    SprReport {
        is_spr: violations.is_empty(),
        violations,
        worst_omega,
        worst_re,
        high_frequency_limit: hf,
        relative_degree,
        max_pole_real_part,
        g: g.clone(),
    }
}

/// The SPR check of eq 11 for the nominal loop: plant mass and gain mass both M0.
pub fn check_spr(p: &ControllerParams) -> SprReport {
    check_spr_rational(&error_transfer_function(p, p.M0, p.M0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rat(num: &[f64], den: &[f64]) -> Rational {
        Rational {
            num: Poly::new(num),
            den: Poly::new(den),
        }
    }

    #[test]
    fn routh_agrees_with_roots() {
        let polys: [&[f64]; 8] = [
            &[1.0, 2.0, 1.0],      // (s+1)^2
            &[1.0, -1.0, 1.0],     // roots 0.5 +- j0.87
            &[7.0, 6.3, 1.6, 0.1], // Table 1 denominator
            &[0.0, 1.0],           // s: root at 0
            &[1.0, 0.0, 1.0],      // +-j
            &[6.0, 11.0, 6.0, 1.0],
            &[-6.0, -11.0, -6.0, -1.0], // same roots, negative leading coefficient
            &[1.0, 1.0, 1.0, 1.0, 10.0],
        ];
        for c in polys {
            let p = Poly::new(c);
            let by_roots = p.spectral_abscissa() < -1e-9;
            assert_eq!(
                p.is_hurwitz(),
                by_roots,
                "{c:?}: abscissa {}",
                p.spectral_abscissa()
            );
        }
        assert!(Poly::new(&[3.0]).is_hurwitz());
    }

    #[test]
    fn first_order_lag_is_spr() {
        // (s+1)/(s^2+2s+1) = 1/(s+1): Re G(jw) = 1/(1+w^2) > 0, w^2 Re G -> 1.
        let r = check_spr_rational(&rat(&[1.0, 1.0], &[1.0, 2.0, 1.0]));
        assert!(r.is_spr, "{r}");
        assert!((r.high_frequency_limit.unwrap() - 1.0).abs() < 1e-12);
        // The infimum is approached at the top of the sweep: 1/(1 + w^2) there.
        assert!(
            r.worst_re > 0.0 && (r.worst_re - 1.0 / (1.0 + r.worst_omega.powi(2))).abs() < 1e-15
        );
    }

    #[test]
    fn biproper_lead_is_spr() {
        // (s+2)/(s+1): Re G(jw) = (2 + w^2)/(1 + w^2), minimum 1 at w -> inf, G(inf) = 1.
        let r = check_spr_rational(&rat(&[2.0, 1.0], &[1.0, 1.0]));
        assert!(r.is_spr, "{r}");
        assert_eq!(r.relative_degree, Some(0));
        assert!(r.worst_re > 1.0 - 1e-6);
    }

    #[test]
    fn known_non_spr_function_reports_the_analytic_worst_frequency() {
        // (s+2)/(s^2+s+1): Re G(jw) = (2 - w^2)/((1-w^2)^2 + w^2). With x = w^2 the minimum is at
        // x^2 - 4x + 1 = 0, x = 2 + sqrt(3), value 1 - 2/sqrt(3); w^2 Re G -> 1*1 - 2*1 = -1.
        let r = check_spr_rational(&rat(&[2.0, 1.0], &[1.0, 1.0, 1.0]));
        assert!(!r.is_spr);
        let w_star = (2.0 + 3f64.sqrt()).sqrt();
        assert!((r.worst_omega - w_star).abs() < 1e-6, "{}", r.worst_omega);
        assert!((r.worst_re - (1.0 - 2.0 / 3f64.sqrt())).abs() < 1e-12);
        assert_eq!(r.high_frequency_limit, Some(-1.0));
        assert!(
            r.violations
                .contains(&SprViolation::HighFrequency { limit: -1.0 })
        );
        assert!(
            r.violations
                .iter()
                .any(|v| matches!(v, SprViolation::NegativeRealPart { .. }))
        );
    }

    #[test]
    fn structural_failures_are_named() {
        let r = check_spr_rational(&rat(&[1.0], &[1.0, 1.0, 1.0]));
        assert!(
            r.violations
                .contains(&SprViolation::RelativeDegree { relative_degree: 2 })
        );
        let r = check_spr_rational(&rat(&[1.0, 1.0], &[1.0, -1.0, 1.0]));
        assert!(matches!(
            r.violations[0],
            SprViolation::DenominatorNotHurwitz { max_real_part } if (max_real_part - 0.5).abs() < 1e-12
        ));
        let r = check_spr_rational(&rat(&[-1.0, 1.0], &[2.0, 3.0, 1.0]));
        assert!(matches!(
            r.violations[0],
            SprViolation::NumeratorNotHurwitz { max_real_part } if (max_real_part - 1.0).abs() < 1e-12
        ));
        // 1/s is positive real but not strictly: its pole is on the axis.
        let r = check_spr_rational(&rat(&[1.0], &[0.0, 1.0]));
        assert!(!r.is_spr);
    }

    #[test]
    fn table_1_gains_do_not_make_g_spr() {
        let p = ControllerParams::default();
        let g = error_transfer_function(&p, 1.0, 1.0);
        let s1 = 1e5_f64.sqrt();
        // num = 0.1 sigma1 s^2 + (sigma1 + 1e4) s + 1e5, den = 0.1 s^3 + 1.6 s^2 + 6.3 s + 7.
        let expect_num = [1e5, s1 + 1e4, 0.1 * s1];
        let expect_den = [7.0, 6.3, 1.6, 0.1];
        for (a, b) in g.num.coeffs().iter().zip(expect_num) {
            assert!((a - b).abs() <= 1e-12 * b.abs());
        }
        for (a, b) in g.den.coeffs().iter().zip(expect_den) {
            assert!((a - b).abs() <= 1e-12 * b.abs());
        }
        let r = check_spr(&p);
        assert!(!r.is_spr);
        // The closed loop itself is stable: den is Hurwitz.
        assert!(g.den.is_hurwitz() && r.max_pole_real_part < 0.0);
        // w^2 Re G -> (b2 a2 - b1 a3) / a3^2 = (0.1 s1 * 1.6 - (s1 + 1e4) 0.1) / 0.01.
        let hf = (0.1 * s1 * 1.6 - (s1 + 1e4) * 0.1) / 0.01;
        assert!((r.high_frequency_limit.unwrap() - hf).abs() < 1e-9 * hf.abs());
        assert!((hf + 98_102.7).abs() < 1.0, "{hf}");
        // Re(N D*) = b0 a0 + c2 w^2 + c4 w^4 changes sign where c4 x^2 + c2 x + b0 a0 = 0, x = w^2.
        let (b0, b1, b2) = (expect_num[0], expect_num[1], expect_num[2]);
        let (a0, a1, a2, a3) = (7.0, 6.3, 1.6, 0.1);
        let c2 = -b0 * a2 - b2 * a0 + b1 * a1;
        let c4 = b2 * a2 - b1 * a3;
        let x0 = (-c2 - (c2 * c2 - 4.0 * c4 * b0 * a0).sqrt()) / (2.0 * c4);
        let w_cross = x0.sqrt();
        assert!((w_cross - 2.62).abs() < 0.01, "{w_cross}");
        assert!(g.re_at(w_cross * 0.99) > 0.0 && g.re_at(w_cross * 1.01) < 0.0);
        // The worst frequency is where d/dx [(b0 a0 + c2 x + c4 x^2) / |D|^2] = 0; check that the
        // reported point is a local minimum of Re G and lies above the crossing.
        assert!(r.worst_omega > w_cross && r.worst_re < 0.0);
        let (w, re) = (r.worst_omega, r.worst_re);
        assert!(g.re_at(w * 1.001) >= re && g.re_at(w * 0.999) >= re);
        assert!((g.re_at(w) - re).abs() < 1e-15);
    }

    #[test]
    fn derivative_gain_above_sigma0_over_sigma1_meets_the_high_frequency_condition() {
        let base = ControllerParams::default();
        let threshold = base.sigma0 / base.sigma1; // 316.2
        let lim = |kd: f64| {
            let p = ControllerParams {
                Kd: kd,
                ..base.clone()
            };
            high_frequency_limit(&error_transfer_function(&p, 1.0, 1.0)).unwrap()
        };
        assert!(lim(threshold * 0.99) < 0.0 && lim(threshold * 1.01) > 0.0);
        // With Kd = 400 every condition holds (checked by hand: all coefficients of Re(N D*) > 0).
        let p = ControllerParams { Kd: 400.0, ..base };
        assert!(check_spr(&p).is_spr, "{}", check_spr(&p));
    }

    #[test]
    fn gains_at_the_ends_of_the_f64_range_are_judged_in_bounded_time() {
        // Found by tests/fuzz_abi.rs: sigma1 = 2.2e-308 made the s^2 coefficient of G's
        // numerator subnormal, its roots infinite, and the frequency sweep usize::MAX points long
        // (fmi2ExitInitializationMode never returned).
        let base = ControllerParams::default();
        for (e, sigma1, kp) in [
            (1.0, f64::MIN_POSITIVE, 3.0),
            (f64::MIN_POSITIVE, f64::MIN_POSITIVE, 3.0),
            (1.0, 5e-324, 3.0),
            (1.0, base.sigma1, 1e308),
            (1e-300, 1e-300, 1e300),
        ] {
            let p = ControllerParams {
                E: e,
                sigma1,
                Kp: kp,
                ..base.clone()
            };
            let t0 = std::time::Instant::now();
            let r = check_spr(&p);
            assert!(!r.is_spr);
            assert!(
                t0.elapsed() < std::time::Duration::from_secs(2),
                "E = {e}, sigma1 = {sigma1}, Kp = {kp}: {:?}",
                t0.elapsed()
            );
        }
    }
}
