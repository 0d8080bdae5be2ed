//! Protected adaptation (README, "Protected adaptation"): what keeps the controller's states and
//! outputs bounded for any finite input, chosen so that none of it acts on the paper's scenario.
//!
//! - **Measurement validity range.** x, v, a (and the external reference) beyond `x_max`, `v_max`,
//!   `a_max` are clamped to them: a reading of 1e300 m is a broken sensor, not a position.
//! - **Thrust limit.** u is saturated at `u_max`; the estimators see the u the plant receives.
//! - **Projection** of theta1_hat and theta2_hat onto their bounds ([`crate::projection`]), and
//!   of z_hat onto |z_hat| <= z_hat_max = Fs / (sigma0 theta1_min): the largest bristle
//!   deflection LuGre allows, g(v) <= Fs, at the smallest normal-force scale the theta1 bound
//!   admits. The true z lies in that set, so projecting onto it never moves z_hat away from z.
//! - **Normalisation** of both gradient laws (Ioannou & Sun, sec. 4.3 and 8.5): the rate
//!   gamma eps phi is divided by m^2 = max(1, (phi/phi_n)^2 + (eps/eps_n)^2), so that it is
//!   bounded by gamma phi_n eps_n / 2 whatever the signals. The `max(1, ...)` form leaves the law
//!   exactly as printed while phi and eps stay inside their scales, which the scales are chosen
//!   to cover (10x the scenario's largest values).

use crate::interface::ControllerInputs;
pub use crate::interface::{CLAMPED_NAMES, Clamped};
use crate::params::{ControllerParams, Protection};

/// The normaliser m^2 = max(1, (phi/phi_n)^2 + (eps/eps_n)^2); exactly 1 inside the scales.
pub fn normaliser(phi: f64, phi_n: f64, eps: f64, eps_n: f64) -> f64 {
    let (p, e) = (phi / phi_n, eps / eps_n);
    (p * p + e * e).max(1.0)
}

/// gamma phi eps / m^2 for factors whose product overflows a double, computed from the scaled
/// factors a = phi/phi_n, b = eps/eps_n as gamma phi_n eps_n ab/(a^2 + b^2) (m^2 = a^2 + b^2
/// there); 0 in the limit of a factor that is itself infinite. Bounded by gamma phi_n eps_n/2.
pub fn normalised_rate_of_large(
    gamma: f64,
    (phi, phi_n): (f64, f64),
    (eps, eps_n): (f64, f64),
) -> f64 {
    let (a, b) = (phi / phi_n, eps / eps_n);
    let c = a.abs().max(b.abs());
    if !c.is_finite() || c == 0.0 {
        return 0.0;
    }
    let (a, b) = (a / c, b / c);
    gamma * phi_n * eps_n * (a * b / (a * a + b * b))
}

/// The normalisers of eq 17 (regressor r z_hat, error z_m - z_hat) and eq 28 (regressor phi,
/// measured a).
pub fn normalisers(p: &ControllerParams, phi1: f64, eps1: f64, phi2: f64, a: f64) -> (f64, f64) {
    let pr = &p.protection;
    (
        normaliser(phi1, pr.theta1_regressor_scale, eps1, pr.theta1_error_scale),
        normaliser(
            phi2,
            pr.theta2_regressor_scale,
            a,
            pr.theta2_acceleration_scale,
        ),
    )
}

/// z_hat_max = Fs / (sigma0 theta1_min): |z| <= g(v) / (theta sigma0) <= Fs / (sigma0 theta_min).
#[allow(non_snake_case)]
pub fn z_hat_max(Fs: f64, sigma0: f64, theta1_min: f64) -> f64 {
    Fs / (sigma0 * theta1_min)
}

/// The projected z_hat rate, and whether the projection acted (`z_max` infinite: off).
pub fn project_z_hat(z_max: f64, z_hat: f64, rate: f64) -> (f64, bool) {
    if (z_hat >= z_max && rate > 0.0) || (z_hat <= -z_max && rate < 0.0) {
        (0.0, true)
    } else {
        (rate, false)
    }
}

/// The inputs clamped into their validity ranges, and which were clamped.
pub fn condition(p: &Protection, i: &ControllerInputs) -> (ControllerInputs, Clamped) {
    let values = [i.x, i.v, i.a, i.x_ref, i.v_ref, i.a_ref];
    let limits = [p.x_max, p.v_max, p.a_max, p.x_max, p.v_max, p.a_max];
    let mut clamped = 0;
    let mut out = values;
    for (k, (x, lim)) in values.iter().zip(limits).enumerate() {
        out[k] = x.clamp(-lim, lim);
        if out[k] != *x {
            clamped |= 1 << k;
        }
    }
    let [x, v, a, x_ref, v_ref, a_ref] = out;
    let inputs = ControllerInputs {
        x,
        v,
        a,
        x_ref,
        v_ref,
        a_ref,
    };
    (inputs, clamped)
}

/// The bound of |z_hat| in use: [`z_hat_max`] with theta1's lower bound, infinite when the
/// projection of z_hat is off.
pub fn z_hat_bound(p: &ControllerParams) -> f64 {
    if p.protection.z_hat_projection {
        z_hat_max(p.Fs, p.sigma0, p.theta1_projection.min)
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_normaliser_is_one_inside_its_scales_and_bounds_the_rate_outside() {
        assert_eq!(normaliser(0.9, 10.0, 2e-5, 1e-3), 1.0);
        assert_eq!(normaliser(-30.0, 10.0, 0.0, 1e-3), 9.0);
        // |phi eps| / m^2 <= phi_n eps_n / 2 for any phi, eps.
        for (phi, eps) in [(1e6, 1e-9), (3.0, 7.0), (1e-3, 1e9), (40.0, 4e-3)] {
            let rate = (phi * eps / normaliser(phi, 10.0, eps, 1e-3)).abs();
            assert!(
                rate <= 10.0 * 1e-3 / 2.0 * (1.0 + 1e-12),
                "{phi} {eps}: {rate}"
            );
        }
    }

    #[test]
    fn the_rate_of_large_factors_is_the_normalised_rate() {
        // Where the product does not overflow both forms agree.
        let (phi, eps) = ((3e4, 10.0), (7e2, 1e-3));
        let direct = 5e5 * phi.0 * eps.0 / normaliser(phi.0, phi.1, eps.0, eps.1);
        let scaled = normalised_rate_of_large(5e5, phi, eps);
        assert!(
            (direct - scaled).abs() <= 1e-12 * direct.abs(),
            "{direct} {scaled}"
        );
        // Where it does (a z_m of 1e300): finite, within the bound, and 0 for an infinite factor.
        let big = normalised_rate_of_large(5e5, (1.5, 10.0), (-1e300, 1e-3));
        assert!(big.is_finite() && big.abs() <= 5e5 * 10.0 * 1e-3 / 2.0);
        assert_eq!(
            normalised_rate_of_large(5e5, (1.5, 10.0), (f64::INFINITY, 1e-3)),
            0.0
        );
    }

    #[test]
    fn z_hat_is_held_inside_what_lugre_allows() {
        let z_max = z_hat_max(1.5, 1e5, 0.1);
        assert!((z_max - 1.5e-4).abs() < 1e-18);
        assert_eq!(project_z_hat(z_max, z_max, 1.0), (0.0, true));
        assert_eq!(project_z_hat(z_max, z_max, -1.0), (-1.0, false));
        assert_eq!(project_z_hat(z_max, -z_max, -1.0), (0.0, true));
        assert_eq!(project_z_hat(f64::INFINITY, 1.0, 1.0), (1.0, false));
    }

    #[test]
    fn measurements_are_clamped_to_their_validity_range() {
        let p = Protection::DEFAULT;
        let raw = ControllerInputs {
            x: 1e300,
            v: -0.3,
            a: 2.0,
            x_ref: -5e3,
            v_ref: 0.0,
            a_ref: -1e5,
        };
        let (out, bits) = condition(&p, &raw);
        let expected = ControllerInputs {
            x: 1e3,
            x_ref: -1e3,
            a_ref: -1e4,
            ..raw
        };
        assert_eq!(out, expected);
        assert_eq!(bits, 0b101001);
        assert!(p.validate().is_ok());
        let bad = Protection { u_max: 0.0, ..p };
        assert!(bad.validate().unwrap_err().contains("u_max = 0"));
    }
}
