//! Controller parameters: the paper's Table 1 values as defaults, and their validation.
//!
//! Every ambiguity listed in README, "Readings of the paper" is a field here with the default reading.

mod case_vi;
mod protection;
mod spr_check;

pub use case_vi::ViParams;
pub use protection::Protection;
pub use spr_check::{SPR_CHECK_ITEMS, SprCheck};
use std::fmt;

/// The five controllers compared in the paper's sec. 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControlCase {
    /// I: PID-type, `u = -M0 H(s) e + M0 xd''`.
    Pid,
    /// II: I plus the fixed LuGre observer of eq 8 (`theta1_hat` not adapted).
    FixedCompensator,
    /// III: II with the normal-force adaptive observer of eq 16-19.
    AdaptiveCompensator,
    /// IV: III with H(s) scaled by `M_hat = M0 / theta1_hat`.
    AdaptiveScaledGain,
    /// V: adaptive controller with the mass estimator of eq 23-28, `M_hat = 1 / theta2_hat`.
    MassEstimator,
    /// VI (beyond the paper): V's control law with a mass and friction-level estimator on the
    /// sliding-friction regression ([`crate::case_vi`]).
    MassFrictionEstimator,
}

impl ControlCase {
    /// All cases in the paper's order.
    pub const ALL: [ControlCase; 6] = [
        ControlCase::Pid,
        ControlCase::FixedCompensator,
        ControlCase::AdaptiveCompensator,
        ControlCase::AdaptiveScaledGain,
        ControlCase::MassEstimator,
        ControlCase::MassFrictionEstimator,
    ];

    /// The five cases of the paper's sec. 4 (I to V), without VI.
    pub const PAPER: [ControlCase; 5] = [
        ControlCase::Pid,
        ControlCase::FixedCompensator,
        ControlCase::AdaptiveCompensator,
        ControlCase::AdaptiveScaledGain,
        ControlCase::MassEstimator,
    ];

    /// The case numbered as in the paper, 1 (I) to 5 (V), and 6 (VI).
    pub fn from_index(index: i64) -> Result<Self, String> {
        match index {
            1..=6 => Ok(Self::ALL[(index - 1) as usize]),
            _ => Err(format!("case = {index}: expected 1 (I) to 6 (VI)")),
        }
    }

    /// The paper's number of this case, 1 to 5 (6 for VI).
    pub const fn index(self) -> i64 {
        match self {
            ControlCase::Pid => 1,
            ControlCase::FixedCompensator => 2,
            ControlCase::AdaptiveCompensator => 3,
            ControlCase::AdaptiveScaledGain => 4,
            ControlCase::MassEstimator => 5,
            ControlCase::MassFrictionEstimator => 6,
        }
    }

    /// Whether the friction observer runs and `F_hat` enters `u` (cases II-V). Case I runs no
    /// observer: its `k e` correction assumes a compensated loop, and without compensation the
    /// large PID error would only drive z_hat off.
    pub fn compensates_friction(self) -> bool {
        self != ControlCase::Pid
    }

    /// Whether `theta1_hat` follows eq 17 (cases III-V); otherwise it stays at its initial value.
    pub fn adapts_theta1(self) -> bool {
        matches!(
            self,
            ControlCase::AdaptiveCompensator
                | ControlCase::AdaptiveScaledGain
                | ControlCase::MassEstimator
        )
    }

    /// Whether `theta2_hat` follows eq 28 (case V only, the case that uses it; elsewhere it stays
    /// at its initial value).
    pub fn runs_mass_estimator(self) -> bool {
        self == ControlCase::MassEstimator
    }
}

/// Each case's Roman numeral and what it is, in the paper's order: written once, for the FMU's
/// enumeration (`CASE_TYPE`), the CLI, the tables and the figures.
pub const CASE_ITEMS: [(&str, &str); 6] = [
    ("I", "PID-type: u = -M0 H(s) e + M0 xd''"),
    ("II", "I + fixed LuGre friction observer (eq 8, 10)"),
    (
        "III",
        "II with the normal-force adaptive observer (eq 16-19)",
    ),
    ("IV", "III with H(s) scaled by M_hat = M0/theta1_hat"),
    (
        "V",
        "Adaptive controller with mass estimator (eq 23-28), M_hat = 1/theta2_hat",
    ),
    (
        "VI",
        "V's law with a mass estimator on the sliding-friction regression and a calibrated friction level (beyond the paper)",
    ),
];

impl ControlCase {
    /// The paper's Roman numeral, "I" to "V".
    pub const fn roman(self) -> &'static str {
        CASE_ITEMS[self as usize].0
    }

    /// What the case is, as the FMU's enumeration documents it.
    pub const fn description(self) -> &'static str {
        CASE_ITEMS[self as usize].1
    }

    /// A few words for legends and tables (sec. 4's list).
    pub const fn short_name(self) -> &'static str {
        match self {
            ControlCase::Pid => "PID",
            ControlCase::FixedCompensator => "fixed compensator",
            ControlCase::AdaptiveCompensator => "adaptive compensator",
            ControlCase::AdaptiveScaledGain => "III + scaled H(s)",
            ControlCase::MassEstimator => "mass estimator",
            ControlCase::MassFrictionEstimator => "friction-regression mass estimator",
        }
    }
}

/// "IV: III + scaled H(s)".
impl fmt::Display for ControlCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.roman(), self.short_name())
    }
}

/// A case by its number (1-5) or its Roman numeral (any letter case).
impl std::str::FromStr for ControlCase {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let s = s.trim();
        if let Ok(n) = s.parse::<i64>() {
            return ControlCase::from_index(n);
        }
        ControlCase::ALL
            .into_iter()
            .find(|c| c.roman().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("'{s}' is not a case: expected 1-6 or I-VI"))
    }
}

/// The regressor `phi` of the mass estimator, `dtheta2_hat/dt = gamma2 (a - theta2_hat phi) phi`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MassRegressor {
    /// `phi = u - F_hat`: the net force, matching eq 24's ideal-compensator assumption
    /// `M a = u - F` (README, "Readings of the paper"). Default.
    NetForce,
    /// `phi = u`, as eq 28 is printed.
    ControlInput,
}

impl MassRegressor {
    /// Its item in the FMU's enumeration `MassRegressor`, numbered from 1 in declaration order.
    pub const fn item(self) -> i32 {
        self as i32 + 1
    }
}

/// How the controller sees the measured x, v inside a communication step [t_k, t_k + h].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeasurementHold {
    /// Extended by the measured derivatives: x(t) = x_k + v_k dt + a_k dt^2/2, v(t) = v_k + a_k dt
    /// (dt = t - t_k), so that the states see an e(t) consistent with the e measured at t_{k+1}.
    /// Default: on the paper's scenario the RMS error at h = 1 ms is within 0.5% of the continuous
    /// loop's (3.5% at 5 ms).
    Extrapolated,
    /// x, v held at their sampled values (plain zero-order hold of the inputs). The observer's
    /// sigma1 k e path then turns the O(v h) jump of e at each sample into an O(sigma1 k v h)
    /// jump of F_hat; the adaptive cases are 12-25% off the continuous loop at h = 1 ms.
    Held,
}

impl MeasurementHold {
    /// Its item in the FMU's enumeration `MeasurementHold`, numbered from 1 in declaration order.
    pub const fn item(self) -> i32 {
        self as i32 + 1
    }
}

/// Optional projection of an adaptive estimate onto `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    pub enabled: bool,
    pub min: f64,
    pub max: f64,
}

impl Projection {
    const fn enabled(min: f64, max: f64) -> Self {
        Projection {
            enabled: true,
            min,
            max,
        }
    }
}

/// Most steps per doStep that fixed-cost stepping accepts: a bound on the work of one call
/// that a master cannot lift by a parameter (1000 RODAS4 steps take about 1 ms).
pub const MAX_FIXED_SUBSTEPS: u32 = 1000;

/// All parameters of the controller. `Default` is the paper's scenario (Table 1, sec. 4) with the
/// default readings of README, "Readings of the paper".
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerParams {
    pub case: ControlCase,

    // H(s) = E (Kp + Kd s + Ki / (tau s + 1)), eq 31.
    pub Kp: f64,
    pub Kd: f64,
    pub Ki: f64,
    pub tau: f64,
    /// E(s) is never given in the paper: a constant gain (README, "Readings of the paper").
    pub E: f64,

    // Internal reference xd(t) = offset + amplitude sin(omega t + phase), sec. 4 (ii).
    pub ref_offset: f64,
    pub ref_amplitude: f64,
    pub ref_omega: f64,
    pub ref_phase: f64,
    /// Take xd, xd', xd'' from the inputs `x_ref, v_ref, a_ref` instead of the sinusoid.
    pub external_reference: bool,
    /// How x and v are seen between communication points.
    pub measurement_hold: MeasurementHold,

    /// Nominal (initial) mass M(0) (kg).
    pub M0: f64,

    // Nominal LuGre parameters, Table 1 (README, "Readings of the paper" for sigma1).
    pub sigma0: f64,
    pub sigma1: f64,
    pub sigma2: f64,
    pub Fc: f64,
    pub Fs: f64,
    pub vs: f64,

    /// Observer gain k of eq 8/16, never given in the paper (README, "Readings of the paper").
    pub k: f64,
    /// Adaptation gain of eq 17.
    pub gamma1: f64,
    /// Adaptation gain of eq 28.
    pub gamma2: f64,

    /// Include the viscous term in the filtered model: `z_m = (u - sigma2 v - m s v) / (sigma1 s + sigma0)`
    /// (README, "Readings of the paper"). Default false, as eq 18-19 are printed.
    pub z_m_includes_sigma2: bool,
    pub mass_regressor: MassRegressor,
    pub theta1_projection: Projection,
    pub theta2_projection: Projection,

    // Initial values (README, "Readings of the paper").
    pub z_hat0: f64,
    pub theta1_hat0: f64,
    /// The paper sets theta2_hat(0) = 1/M(0): keep it consistent with `M0` when changing either.
    pub theta2_hat0: f64,

    // Integration of the controller states within a communication step.
    /// Relative tolerance; absolute tolerances are `rtol` times each state's nominal scale.
    pub rtol: f64,
    /// Most Rosenbrock steps (accepted + rejected) in one communication step (error-controlled
    /// stepping only).
    pub max_substeps: u32,
    /// Error-controlled (default) or fixed-cost stepping inside a communication step.
    pub stepping: ode::Stepping,

    /// Case VI's estimator (unused in I-V).
    pub vi: ViParams,
    /// How the SPR verdict of eq 11-15 is reported at initialization.
    pub spr_check: SprCheck,
    /// Protected adaptation beyond the two projections (README, "Protected adaptation").
    pub protection: Protection,
}

impl ControllerParams {
    /// The paper's scenario (Table 1, sec. 4) with the default readings of README, "Readings of
    /// the paper": the one source of the controller's defaults, both of `Default` and of the FMU's
    /// start values. sigma1 is sqrt(1e5) written out (`f64::sqrt` is not a const fn).
    pub const DEFAULT: ControllerParams = ControllerParams {
        case: ControlCase::MassEstimator,
        Kp: 3.0,
        Kd: 6.0,
        Ki: 4.0,
        tau: 0.1,
        E: 1.0,
        ref_offset: 1.0,
        ref_amplitude: 1.0,
        ref_omega: 0.1 * std::f64::consts::PI,
        ref_phase: 1.5 * std::f64::consts::PI,
        external_reference: false,
        measurement_hold: MeasurementHold::Extrapolated,
        M0: 1.0,
        sigma0: 1e5,
        sigma1: 316.22776601683796,
        sigma2: 0.4,
        Fc: 1.0,
        Fs: 1.5,
        vs: 0.001,
        k: 1.0,
        gamma1: 5e5,
        gamma2: 1.038,
        z_m_includes_sigma2: false,
        mass_regressor: MassRegressor::NetForce,
        // theta1 = M0/M and theta2 = 1/M for M from 0.1 M0 to 10 M0 (M0 = 1 kg).
        theta1_projection: Projection::enabled(0.1, 10.0),
        theta2_projection: Projection::enabled(0.1, 10.0),
        z_hat0: 0.0,
        theta1_hat0: 1.0,
        theta2_hat0: 1.0,
        rtol: 1e-6,
        max_substeps: 100_000,
        stepping: ode::Stepping::Adaptive,
        vi: ViParams::DEFAULT,
        spr_check: SprCheck::Inform,
        protection: Protection::DEFAULT,
    };
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Checks `value` with `ok`, naming the parameter and its value on failure.
fn require(name: &str, value: f64, ok: bool, expected: &str) -> Result<(), String> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(format!("{name} = {value}: expected {expected}"))
    }
}

fn check_projection(name: &str, p: &Projection, initial: f64) -> Result<(), String> {
    require(&format!("{name}_min"), p.min, true, "a finite number")?;
    require(&format!("{name}_max"), p.max, true, "a finite number")?;
    if p.enabled {
        if p.min > p.max {
            return Err(format!(
                "{name}_min = {} > {name}_max = {}: expected min <= max",
                p.min, p.max
            ));
        }
        if !(p.min..=p.max).contains(&initial) {
            return Err(format!(
                "{name}_hat0 = {initial}: outside the projection bounds [{}, {}]",
                p.min, p.max
            ));
        }
    }
    Ok(())
}

impl ControllerParams {
    /// Rejects values the control law cannot run with; the message names the parameter and value.
    pub fn validate(&self) -> Result<(), String> {
        let any = |name: &str, v: f64| require(name, v, true, "a finite number");
        any("Kp", self.Kp)?;
        any("Kd", self.Kd)?;
        any("Ki", self.Ki)?;
        any("E", self.E)?;
        require("tau", self.tau, self.tau > 0.0, "> 0")?;
        any("ref_offset", self.ref_offset)?;
        any("ref_amplitude", self.ref_amplitude)?;
        any("ref_omega", self.ref_omega)?;
        any("ref_phase", self.ref_phase)?;
        require("M0", self.M0, self.M0 > 0.0, "> 0")?;
        require("sigma0", self.sigma0, self.sigma0 > 0.0, "> 0")?;
        // sigma1 > 0: the filters 1/(sigma1 s + sigma0) are realised with sigma1 as time scale.
        require("sigma1", self.sigma1, self.sigma1 > 0.0, "> 0")?;
        require("sigma2", self.sigma2, self.sigma2 >= 0.0, ">= 0")?;
        // Fc > 0 keeps g(v) >= Fc > 0 for every v.
        require("Fc", self.Fc, self.Fc > 0.0, "> 0")?;
        require(
            "Fs",
            self.Fs,
            self.Fs >= self.Fc,
            &format!(">= Fc = {}", self.Fc),
        )?;
        require("vs", self.vs, self.vs > 0.0, "> 0")?;
        require("k", self.k, self.k >= 0.0, ">= 0")?;
        require("gamma1", self.gamma1, self.gamma1 >= 0.0, ">= 0")?;
        require("gamma2", self.gamma2, self.gamma2 >= 0.0, ">= 0")?;
        any("z_hat0", self.z_hat0)?;
        // theta1_hat > 0 keeps the observer's dissipation positive and M0/theta1_hat finite.
        require(
            "theta1_hat0",
            self.theta1_hat0,
            self.theta1_hat0 > 0.0,
            "> 0",
        )?;
        require(
            "theta2_hat0",
            self.theta2_hat0,
            self.theta2_hat0 > 0.0,
            "> 0",
        )?;
        check_projection("theta1", &self.theta1_projection, self.theta1_hat0)?;
        check_projection("theta2", &self.theta2_projection, self.theta2_hat0)?;
        require(
            "rtol",
            self.rtol,
            self.rtol > 0.0 && self.rtol < 1.0,
            "in (0, 1)",
        )?;
        if self.max_substeps == 0 {
            return Err("max_substeps = 0: expected >= 1".to_string());
        }
        if let ode::Stepping::Fixed { substeps } = self.stepping
            && !(1..=MAX_FIXED_SUBSTEPS).contains(&substeps)
        {
            return Err(format!(
                "fixed_substeps = {substeps}: expected 1 to {MAX_FIXED_SUBSTEPS}"
            ));
        }
        self.vi.validate()?;
        self.protection.validate()?;
        let t1 = &self.theta1_projection;
        if self.protection.z_hat_projection && t1.min <= 0.0 {
            return Err(format!(
                "theta1_min = {}: expected > 0, z_hat's bound Fs/(sigma0 theta1_min) needs it",
                t1.min
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_sigma1_is_sqrt_1e5() {
        assert_eq!(ControllerParams::DEFAULT.sigma1, 1e5f64.sqrt());
    }

    #[test]
    fn defaults_are_table_1_and_valid() {
        let p = ControllerParams::default();
        p.validate().unwrap();
        assert_eq!(
            (p.sigma0, p.sigma2, p.Fc, p.Fs, p.vs),
            (1e5, 0.4, 1.0, 1.5, 1e-3)
        );
        assert!((p.sigma1 - 316.227_766_016_838).abs() < 1e-9);
        assert_eq!((p.Kp, p.Kd, p.Ki, p.tau), (3.0, 6.0, 4.0, 0.1));
        assert_eq!((p.gamma1, p.gamma2, p.k, p.E), (5e5, 1.038, 1.0, 1.0));
        assert_eq!(p.theta2_hat0, 1.0 / p.M0);
    }

    #[test]
    fn case_indices_round_trip() {
        for i in 1..=6 {
            assert_eq!(ControlCase::from_index(i).unwrap().index(), i);
        }
        assert!(ControlCase::from_index(0).unwrap_err().contains("case = 0"));
        assert!(ControlCase::from_index(7).is_err());
    }

    type Mutation = fn(&mut ControllerParams);

    #[test]
    fn validate_names_parameter_and_value() {
        let cases: [(Mutation, &str); 12] = [
            (|p| p.tau = 0.0, "tau = 0"),
            (|p| p.M0 = -1.0, "M0 = -1"),
            (|p| p.gamma1 = -2.0, "gamma1 = -2"),
            (|p| p.gamma2 = f64::NAN, "gamma2 = NaN"),
            (|p| p.k = -1.0, "k = -1"),
            (|p| p.sigma0 = 0.0, "sigma0 = 0"),
            (|p| p.Fs = 0.5, "Fs = 0.5"),
            (|p| p.vs = 0.0, "vs = 0"),
            (|p| p.theta2_hat0 = 0.0, "theta2_hat0 = 0"),
            (|p| p.Kp = f64::INFINITY, "Kp = inf"),
            (
                |p| {
                    p.theta1_projection = Projection {
                        enabled: true,
                        min: 2.0,
                        max: 1.0,
                    }
                },
                "theta1_min = 2 > theta1_max = 1",
            ),
            (
                |p| {
                    p.theta2_projection = Projection {
                        enabled: true,
                        min: 2.0,
                        max: 3.0,
                    }
                },
                "theta2_hat0 = 1",
            ),
        ];
        for (mutate, expected) in cases {
            let mut p = ControllerParams::default();
            mutate(&mut p);
            let msg = p.validate().unwrap_err();
            assert!(
                msg.contains(expected),
                "{msg:?} should contain {expected:?}"
            );
        }
    }
}
