//! The controller FMU's variables, declared once: the runtime's value table and the
//! modelDescription.xml both come from here.

use crate::params::ControllerParams;
use model_description::{
    DependencyKind::{Constant, Fixed},
    EnumerationType, Variable as V, variables,
};

/// What the reference xd(t0) is computed from, besides the input x_ref.
const REFERENCE_INITIAL: &[&str] = &[
    "external_reference",
    "ref_offset",
    "ref_amplitude",
    "ref_omega",
    "ref_phase",
];
/// What the friction estimate F_hat(t0) is computed from, besides x, v and x_ref: the scheme
/// (0 in case I), the nominal LuGre parameters, the observer gain (dz_hat/dt carries k e), the
/// reference (e) and the initial estimates.
const FRICTION_INITIAL: &[&str] = &[
    "case",
    "external_reference",
    "ref_offset",
    "ref_amplitude",
    "ref_omega",
    "ref_phase",
    "sigma0",
    "sigma1",
    "sigma2",
    "Fc",
    "Fs",
    "vs",
    "k",
    "z_hat0",
    "theta1_hat0",
];
/// What u(t0) is computed from, besides the inputs: the friction estimate's knowns, the gains of
/// H(s) that act at t0 (the lag term's state starts at 0, so Ki and tau do not), and the mass
/// that scales H(s) (M0, theta1_hat0, theta2_hat0 or, in case VI, M_hat0, by case).
const U_INITIAL: &[&str] = &[
    "case",
    "Kp",
    "Kd",
    "E",
    "external_reference",
    "ref_offset",
    "ref_amplitude",
    "ref_omega",
    "ref_phase",
    "M0",
    "sigma0",
    "sigma1",
    "sigma2",
    "Fc",
    "Fs",
    "vs",
    "k",
    "z_hat0",
    "M_hat0",
    "theta1_hat0",
    "theta2_hat0",
];

/// The states u depends on in some case: H(s)'s lag state, the observer's z_hat and the
/// estimates that scale H(s) (cases I-V: theta1_hat, theta2_hat; VI: M_hat, kF_hat).
const U_STATES: &[&str] = &[
    "states.w",
    "states.z_hat",
    "states.theta1_hat",
    "states.theta2_hat",
    "states.M_hat",
    "states.kF_hat",
];
/// The states F_hat = sigma0 z_hat + sigma1 dz_hat/dt + sigma2 v depends on: z_hat and the
/// normal-force scale in dz_hat/dt (theta1_hat, or M0/(kF_hat M_hat) in case VI).
const F_HAT_STATES: &[&str] = &[
    "states.z_hat",
    "states.theta1_hat",
    "states.M_hat",
    "states.kF_hat",
];
/// The filtered control u_f of cases I-V: u's states in those cases, and its own.
const U_F_RATE_STATES: &[&str] = &[
    "states.w",
    "states.z_hat",
    "states.theta1_hat",
    "states.u_f",
    "states.theta2_hat",
];
/// Case V's mass law: phi = u - F_hat (F_hat cancels) or u (printed), and the estimate.
const THETA2_RATE_STATES: &[&str] = &[
    "states.w",
    "states.z_hat",
    "states.theta1_hat",
    "states.theta2_hat",
];
/// Case VI's filtered u - sigma2 v: u's states in case VI, and its own.
const YF_RATE_STATES: &[&str] = &[
    "states.w",
    "states.z_hat",
    "states.yf",
    "states.M_hat",
    "states.kF_hat",
];
const U_INPUTS: &[&str] = &["x", "v", "x_ref", "v_ref", "a_ref"];
/// The inputs of the rates that carry u and the measured acceleration.
const U_A_INPUTS: &[&str] = &["x", "v", "a", "x_ref", "v_ref", "a_ref"];
/// Case VI's adaptation laws: the regression's filters, both estimates and the presliding gate.
const VI_LAW_STATES: &[&str] = &[
    "states.yf",
    "states.af",
    "states.ff",
    "states.M_hat",
    "states.kF_hat",
];

/// The parameters' start values: the controller's defaults, so that an FMU left at its start
/// values runs `ControllerParams::default()`.
const D: ControllerParams = ControllerParams::DEFAULT;

/// Case VI's defaults.
const VI: crate::params::ViParams = D.vi;

const fn lesser(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

const fn greater(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// The estimates' declared ranges (min/max): their projection bounds with the default
/// parameters, so that an importer can check them. An output that means different estimates
/// in different cases declares the range that holds them all. With other bounds, or a
/// projection switched off, the estimates follow those instead (README, "Protected
/// adaptation"); in model exchange a state may pass its bound by the solver's error, as FMI
/// allows a continuous state to, and acts as the bound.
const Z_HAT_MAX: f64 = D.Fs / (D.sigma0 * D.theta1_projection.min);
const THETA1: (f64, f64) = (D.theta1_projection.min, D.theta1_projection.max);
const THETA2: (f64, f64) = (D.theta2_projection.min, D.theta2_projection.max);
/// Case VI's theta1_hat = M0/(kF_hat M_hat).
const THETA1_ANY: (f64, f64) = (
    lesser(THETA1.0, D.M0 / (VI.kF_max * VI.M_max)),
    greater(THETA1.1, D.M0 / (VI.kF_min * VI.M_min)),
);
/// Case VI's theta2_hat = 1/M_hat.
const THETA2_ANY: (f64, f64) = (
    lesser(THETA2.0, 1.0 / VI.M_max),
    greater(THETA2.1, 1.0 / VI.M_min),
);
/// M0 (I-III), M0/theta1_hat (IV), 1/theta2_hat (V), case VI's M_hat.
const M_ANY: (f64, f64) = (
    lesser(
        lesser(D.M0 / THETA1.1, 1.0 / THETA2.1),
        lesser(VI.M_min, D.M0),
    ),
    greater(
        greater(D.M0 / THETA1.0, 1.0 / THETA2.0),
        greater(VI.M_max, D.M0),
    ),
);
/// kF_hat is 1 outside case VI.
const KF_ANY: (f64, f64) = (lesser(VI.kF_min, 1.0), greater(VI.kF_max, 1.0));

/// A Boolean input (discrete, start false).
const fn input_boolean(name: &'static str, description: &'static str) -> V {
    let mut v = V::input_real(name, 0.0, "", description);
    v.kind = model_description::Kind::Boolean;
    v.variability = model_description::Variability::Discrete;
    v
}

/// `case`: the five schemes of the paper's sec. 4 and case VI.
pub const CASE_TYPE: EnumerationType = EnumerationType {
    name: "ControlCase",
    description: "Control scheme, numbered as in the paper's sec. 4",
    items: &crate::params::CASE_ITEMS,
};

/// `mass_regressor`: phi of the mass estimator (eq 28).
pub const REGRESSOR_TYPE: EnumerationType = EnumerationType {
    name: "MassRegressor",
    description: "Regressor phi of dtheta2_hat/dt = gamma2 (a - theta2_hat phi) phi",
    items: &[
        (
            "net_force",
            "phi = u - F_hat: the net force of eq 24's ideal-compensator assumption (default)",
        ),
        ("control_input", "phi = u, as eq 28 is printed"),
    ],
};

/// `measurement_hold`: how x and v are seen inside a communication step.
pub const HOLD_TYPE: EnumerationType = EnumerationType {
    name: "MeasurementHold",
    description: "How the measured x and v are seen between communication points",
    items: &[
        (
            "extrapolated",
            "x_k + v_k dt + a_k dt^2/2 and v_k + a_k dt (default)",
        ),
        (
            "held",
            "x_k and v_k held (plain zero-order hold of the inputs)",
        ),
    ],
};

/// `solver`: how doStep integrates the controller states (README, "Fixed-cost stepping").
pub const SOLVER_TYPE: EnumerationType = EnumerationType {
    name: "Solver",
    description: "How doStep integrates over a communication step",
    items: &ode::Stepping::ITEMS,
};

/// The enumeration item of `solver` (1 adaptive, 2 fixed) and `fixed_substeps` as the
/// integrator's stepping; the layer has checked both against their declarations.
pub fn stepping(solver: f64, fixed_substeps: f64) -> ode::Stepping {
    ode::Stepping::from_item(solver as i64, fixed_substeps as u32)
}

/// Start value of `fixed_substeps`: what the README's accuracy table recommends.
const FIXED_SUBSTEPS_START: i32 = 2;

/// `spr_check`: how a failed SPR condition is reported.
pub const SPR_CHECK_TYPE: EnumerationType = EnumerationType {
    name: "SprCheck",
    description: "How the SPR verdict of eq 11-15 is reported at initialization",
    items: &crate::spr_verdict::SPR_CHECK_ITEMS,
};

variables! {
    /// Value references of the AdaptiveController FMU.
    pub enum ControllerVar {
        // Inputs from the plant
        // Nominal values: the paper's scenario (x in [0, 2] m, |v| <= 0.35 m/s, |a| <= 2.5 m/s2,
        // |u| <= 4.4 N). No min/max on the inputs: any finite value is accepted, and values beyond
        // x_max, v_max, a_max are clamped (README, "Protected adaptation").
        X => V::input_real("x", 0.0, "m", "Measured mover position").nominal(1.0),
        Vel => V::input_real("v", 0.0, "m/s", "Measured mover velocity").nominal(0.3),
        A => V::input_real("a", 0.0, "m/s2", "Measured mover acceleration (mass estimator only)").nominal(1.0),
        // External reference (used when external_reference = true)
        XRef => V::input_real("x_ref", 0.0, "m", "External reference position (external_reference = true)").nominal(1.0),
        VRef => V::input_real("v_ref", 0.0, "m/s", "External reference velocity (external_reference = true)").nominal(0.3),
        ARef => V::input_real("a_ref", 0.0, "m/s2", "External reference acceleration (external_reference = true)").nominal(0.1),
        // Outputs
        U => V::output_real("u", "N", "Control input (thrust) u")
            .depends(&["x", "v", "x_ref", "v_ref", "a_ref"])
            .state_depends(U_STATES)
            .initial_depends(U_INITIAL)
            .nominal(1.0),
        E => V::output_real("e", "m", "Position error e = x - xd")
            .depends(&["x", "x_ref"])
            .kinds(&[Constant, Fixed])
            .initial_depends(REFERENCE_INITIAL)
            .nominal(0.01),
        Xd => V::output_real("xd", "m", "Reference position xd in use (internal sinusoid or x_ref)")
            .depends(&["x_ref"])
            .kinds(&[Fixed])
            .initial_depends(REFERENCE_INITIAL)
            .nominal(1.0),
        FHat => V::output_real("F_hat", "N", "Friction estimate sigma0 z_hat + sigma1 dz_hat/dt + sigma2 v (0 in case I)")
            .depends(&["x", "v", "x_ref"])
            .state_depends(F_HAT_STATES)
            .initial_depends(FRICTION_INITIAL)
            .nominal(1.0),
        ZHat => V::output_real("z_hat", "m", "Observed bristle deflection")
            .state_depends(&["states.z_hat"])
            .initial_depends(&["case", "z_hat0"])
            .nominal(1e-5)
            .bounds(Some(-Z_HAT_MAX), Some(Z_HAT_MAX)),
        Theta1Hat => V::output_real("theta1_hat", "1", "Normal-force scale estimate (eq 17)")
            // In case VI, theta1_hat = M0/(kF_hat M_hat) from its own initial estimates.
            .state_depends(&["states.theta1_hat", "states.M_hat", "states.kF_hat"])
            .initial_depends(&["case", "M0", "M_hat0", "kF_hat0", "theta1_hat0"])
            .nominal(1.0)
            .bounds(Some(THETA1_ANY.0), Some(THETA1_ANY.1)),
        Theta2Hat => V::output_real("theta2_hat", "1/kg", "Inverse-mass estimate (eq 28)")
            .state_depends(&["states.theta2_hat", "states.M_hat"])
            .initial_depends(&["M_hat0", "theta2_hat0"])
            .nominal(1.0)
            .bounds(Some(THETA2_ANY.0), Some(THETA2_ANY.1)),
        MHat => V::output_real("M_hat", "kg", "Mass that scales H(s): M0 (I-III), M0/theta1_hat (IV), 1/theta2_hat (V)")
            .state_depends(&["states.theta1_hat", "states.theta2_hat", "states.M_hat"])
            .initial_depends(&["case", "M0", "M_hat0", "theta1_hat0", "theta2_hat0"])
            .nominal(1.0)
            .bounds(Some(M_ANY.0), Some(M_ANY.1)),
        ZM => V::output_real("z_m", "m", "Filtered bristle model z_m = u_f - a_f (eq 18-19)")
            .depends(&["v"])
            .state_depends(&["states.u_f", "states.q", "states.theta2_hat"])
            .initial_depends(&["case", "M0", "sigma1", "theta2_hat0"])
            .nominal(1e-5),
        // Scheme
        Case => V::parameter_enumeration("case", "ControlCase", D.case.index() as i32, "Control scheme I-VI"),
        // H(s) = E (Kp + Kd s + Ki/(tau s + 1)), eq 31
        Kp => V::parameter_real("Kp", D.Kp, "1/s2", "Proportional gain of H(s) (u = -M_hat H(s) e)"),
        Kd => V::parameter_real("Kd", D.Kd, "1/s", "Derivative gain of H(s)"),
        Ki => V::parameter_real("Ki", D.Ki, "1/s2", "Gain of the lag term Ki/(tau s + 1), as printed (not a pure integrator)"),
        Tau => V::parameter_real("tau", D.tau, "s", "Time constant of the lag term (> 0)"),
        EGain => V::parameter_real("E", D.E, "", "E(s) of eq 31, never given in the paper: a constant gain"),
        // Reference xd(t) = offset + amplitude sin(omega t + phase)
        RefOffset => V::parameter_real("ref_offset", D.ref_offset, "m", "Offset of the internal reference"),
        RefAmplitude => V::parameter_real("ref_amplitude", D.ref_amplitude, "m", "Amplitude of the internal reference"),
        RefOmega => V::parameter_real("ref_omega", D.ref_omega, "1/s", "Angular frequency of the internal reference (0.1 pi)"),
        RefPhase => V::parameter_real("ref_phase", D.ref_phase, "1", "Phase of the internal reference (1.5 pi rad)"),
        ExternalReference => V::parameter_boolean("external_reference", D.external_reference,
            "Take xd, xd', xd'' from the inputs x_ref, v_ref, a_ref instead of the internal sinusoid"),
        MeasurementHold => V::parameter_enumeration("measurement_hold", "MeasurementHold", D.measurement_hold.item(),
            "How x and v are seen inside a communication step"),
        // Nominal plant
        M0 => V::parameter_real("M0", D.M0, "kg", "Nominal (initial) mover mass M(0) (> 0)").bounds(Some(0.0), None),
        Sigma0 => V::parameter_real("sigma0", D.sigma0, "N/m", "Nominal bristle stiffness (> 0)").bounds(Some(0.0), None),
        Sigma1 => V::parameter_real("sigma1", D.sigma1, "N.s/m",
            "Nominal bristle damping; default sqrt(1e5) (Table 1 prints sqrt(1000,000))").bounds(Some(0.0), None),
        Sigma2 => V::parameter_real("sigma2", D.sigma2, "N.s/m", "Nominal viscous coefficient").bounds(Some(0.0), None),
        Fc => V::parameter_real("Fc", D.Fc, "N", "Nominal Coulomb level").bounds(Some(0.0), None),
        Fs => V::parameter_real("Fs", D.Fs, "N", "Nominal stiction level (>= Fc)").bounds(Some(0.0), None),
        Vs => V::parameter_real("vs", D.vs, "m/s", "Nominal Stribeck velocity (> 0)").bounds(Some(0.0), None),
        // Observer and adaptation
        K => V::parameter_real("k", D.k, "1/s", "Observer gain k > 0 of eq 8/16, never given in the paper; results depend strongly on it")
            .bounds(Some(0.0), None),
        Gamma1 => V::parameter_real("gamma1", D.gamma1, "1/m2", "Adaptation gain of eq 17").bounds(Some(0.0), None),
        Gamma2 => V::parameter_real("gamma2", D.gamma2, "", "Adaptation gain of eq 28 (unit s3/(kg2 m2) with the net-force regressor)").bounds(Some(0.0), None),
        ZmIncludesSigma2 => V::parameter_boolean("z_m_includes_sigma2", D.z_m_includes_sigma2,
            "Include the viscous term in the filtered model (eq 18-19 leave it out)"),
        MassRegressor => V::parameter_enumeration("mass_regressor", "MassRegressor", D.mass_regressor.item(), "Regressor phi of the mass estimator"),
        Theta1Projection => V::parameter_boolean("theta1_projection", D.theta1_projection.enabled, "Project theta1_hat onto [theta1_min, theta1_max]"),
        Theta1Min => V::parameter_real("theta1_min", D.theta1_projection.min, "1", "Lower projection bound of theta1_hat"),
        Theta1Max => V::parameter_real("theta1_max", D.theta1_projection.max, "1", "Upper projection bound of theta1_hat"),
        Theta2Projection => V::parameter_boolean("theta2_projection", D.theta2_projection.enabled, "Project theta2_hat onto [theta2_min, theta2_max]"),
        Theta2Min => V::parameter_real("theta2_min", D.theta2_projection.min, "1/kg", "Lower projection bound of theta2_hat"),
        Theta2Max => V::parameter_real("theta2_max", D.theta2_projection.max, "1/kg", "Upper projection bound of theta2_hat"),
        // Initial estimates
        ZHat0 => V::parameter_real("z_hat0", D.z_hat0, "m", "Initial z_hat"),
        Theta1Hat0 => V::parameter_real("theta1_hat0", D.theta1_hat0, "1", "Initial theta1_hat"),
        Theta2Hat0 => V::parameter_real("theta2_hat0", D.theta2_hat0, "1/kg", "Initial theta2_hat; the paper uses 1/M0"),
        // Integrator
        Rtol => V::parameter_real("rtol", D.rtol, "1", "Relative tolerance of the stiff integrator inside doStep")
            .bounds(Some(1.0e-14), Some(1.0e-2)),
        MaxSubsteps => V::parameter_integer("max_substeps", D.max_substeps as i32,
            "Most integrator substeps in one doStep; beyond it doStep returns fmi2Discard")
            .bounds(Some(1.0), Some(1.0e7)),
        // Case VI: mass and friction-level estimator on the sliding-friction regression
        MassKnown => input_boolean("mass_known",
            "Case VI: the mover is known to carry no load (M = M0): calibrate the friction level; calibration runs while mass_known or t < cal_T"),
        KFHat => V::output_real("kF_hat", "1", "Case VI: friction-level estimate, true over nominal friction (1 in I-V)")
            .state_depends(&["states.kF_hat"])
            .initial_depends(&["kF_hat0"])
            .nominal(1.0)
            .bounds(Some(KF_ANY.0), Some(KF_ANY.1)),
        CalT => V::parameter_real("cal_T", VI.cal_T, "s",
            "Case VI: calibration window [0, cal_T) in which M = M0 is assumed and kF_hat adapts (the input mass_known also opens it)")
            .bounds(Some(0.0), None),
        ViTf => V::parameter_real("vi_Tf", VI.Tf, "s", "Case VI: time constant of the regression filters 1/(Tf s + 1) (> 0)")
            .bounds(Some(0.0), None),
        ViGamma => V::parameter_real("vi_gamma", VI.gamma, "", "Case VI: gain of the mass law (unit s3/m2)").bounds(Some(0.0), None),
        ViGammaF => V::parameter_real("vi_gammaF", VI.gammaF, "", "Case VI: gain of the friction-level law (unit 1/(N2 s))")
            .bounds(Some(0.0), None),
        ViNu => V::parameter_real("vi_nu", VI.nu, "", "Case VI: normalisation 1 + nu phi^2 of the mass law (unit s4/m2)")
            .bounds(Some(0.0), None),
        ViNuF => V::parameter_real("vi_nuF", VI.nuF, "", "Case VI: normalisation 1 + nuF psi^2 of the friction-level law (unit 1/N2)")
            .bounds(Some(0.0), None),
        ViVdz => V::parameter_real("vi_v_dz", VI.v_dz, "m/s", "Case VI: no adaptation while |v| <= v_dz (presliding)")
            .bounds(Some(0.0), None),
        ViVeps => V::parameter_real("vi_v_eps", VI.v_eps, "m/s", "Case VI: width of the smooth sign tanh(v/v_eps) (> 0)")
            .bounds(Some(0.0), None),
        MHat0 => V::parameter_real("M_hat0", VI.M_hat0, "kg", "Case VI: initial mass estimate (used when cal_T = 0)")
            .bounds(Some(0.0), None),
        KFHat0 => V::parameter_real("kF_hat0", VI.kF_hat0, "1", "Case VI: initial friction level").bounds(Some(0.0), None),
        MMin => V::parameter_real("M_min", VI.M_min, "kg", "Case VI: lower projection bound of M_hat (> 0)").bounds(Some(0.0), None),
        MMax => V::parameter_real("M_max", VI.M_max, "kg", "Case VI: upper projection bound of M_hat").bounds(Some(0.0), None),
        KFMin => V::parameter_real("kF_min", VI.kF_min, "1", "Case VI: lower projection bound of kF_hat (> 0)").bounds(Some(0.0), None),
        KFMax => V::parameter_real("kF_max", VI.kF_max, "1", "Case VI: upper projection bound of kF_hat").bounds(Some(0.0), None),
        // The SPR verdict of eq 11-15, computed at initialization (README, "Using the controller FMU")
        SprCheck => V::parameter_enumeration("spr_check", "SprCheck", D.spr_check.item(),
            "How a failed SPR condition is reported: inform (logEvents, fmi2OK), warning, error"),
        SprSatisfied => V::calculated_boolean("spr_satisfied",
            "G(s) of eq 11 is strictly positive real with the gains in use (the paper's stability condition)"),
        SprMinReG => V::calculated_real("spr_min_re_G", "1",
            "Worst SPR margin: the smallest Re G(jw) over all w (<= 0: the condition fails)"),
        SprWorstOmega => V::calculated_real("spr_worst_omega", "1/s", "Frequency w (rad/s) of that smallest Re G(jw)"),
        // Protected adaptation (README, "Protected adaptation")
        ZHatProjection => V::parameter_boolean("z_hat_projection", D.protection.z_hat_projection,
            "Project z_hat onto |z_hat| <= z_hat_max, the largest deflection LuGre allows"),
        ZHatMax => V::calculated_real("z_hat_max", "m",
            "Bound of |z_hat|: Fs/(sigma0 theta1_min) (0 when z_hat_projection = false)"),
        Theta1RegressorScale => V::parameter_real("theta1_regressor_scale", D.protection.theta1_regressor_scale, "m/s",
            "Normalisation of eq 17: scale of its regressor r(v) z_hat").bounds(Some(0.0), None),
        Theta1ErrorScale => V::parameter_real("theta1_error_scale", D.protection.theta1_error_scale, "m",
            "Normalisation of eq 17: scale of its error z_m - z_hat").bounds(Some(0.0), None),
        Theta2RegressorScale => V::parameter_real("theta2_regressor_scale", D.protection.theta2_regressor_scale, "N",
            "Normalisation of eq 28: scale of its regressor phi").bounds(Some(0.0), None),
        Theta2AccelerationScale => V::parameter_real("theta2_acceleration_scale", D.protection.theta2_acceleration_scale,
            "m/s2", "Normalisation of eq 28: scale of the measured acceleration").bounds(Some(0.0), None),
        XMax => V::parameter_real("x_max", D.protection.x_max, "m",
            "Validity range of x and x_ref: values beyond +-x_max are clamped").bounds(Some(0.0), None),
        VMax => V::parameter_real("v_max", D.protection.v_max, "m/s",
            "Validity range of v and v_ref: values beyond +-v_max are clamped").bounds(Some(0.0), None),
        AMax => V::parameter_real("a_max", D.protection.a_max, "m/s2",
            "Validity range of a and a_ref: values beyond +-a_max are clamped").bounds(Some(0.0), None),
        UMax => V::parameter_real("u_max", D.protection.u_max, "N", "Thrust limit: u is saturated at +-u_max")
            .bounds(Some(0.0), None),
        // Continuous-time states (model exchange), one vector for every case: cases I-V use the
        // first six, case VI w, z_hat and its own five; the others keep their values. Their
        // initial values come from the parameters (z_hat0, theta1_hat0, ...).
        SW => V::state_real("states.w", "m", "Lag state of Ki/(tau s + 1) acting on e").initial_depends_all().nominal(1e-3),
        SZHat => V::state_real("states.z_hat", "m", "Observed bristle deflection z_hat (eq 16)").initial_depends_all().nominal(1e-5)
            .bounds(Some(-Z_HAT_MAX), Some(Z_HAT_MAX)),
        STheta1Hat => V::state_real("states.theta1_hat", "1", "Cases I-V: normal-force scale estimate (eq 17)").initial_depends_all().nominal(1.0)
            .bounds(Some(THETA1.0), Some(THETA1.1)),
        SUF => V::state_real("states.u_f", "m", "Cases I-V: filtered control u/(sigma1 s + sigma0) (eq 18)").initial_depends_all().nominal(1e-5),
        SQ => V::state_real("states.q", "m/s", "Cases I-V: state of the filtered derivative a_f (eq 19)").initial_depends_all().nominal(0.3),
        STheta2Hat => V::state_real("states.theta2_hat", "1/kg", "Cases I-V: inverse-mass estimate (eq 28)").initial_depends_all().nominal(1.0)
            .bounds(Some(THETA2.0), Some(THETA2.1)),
        SYf => V::state_real("states.yf", "N", "Case VI: filtered u - sigma2 v").initial_depends_all().nominal(1.0),
        SAf => V::state_real("states.af", "m/s2", "Case VI: filtered measured acceleration").initial_depends_all().nominal(1.0),
        SFf => V::state_real("states.ff", "N", "Case VI: filtered sliding-friction shape").initial_depends_all().nominal(1.0),
        SMHat => V::state_real("states.M_hat", "kg", "Case VI: mass estimate").initial_depends_all().nominal(1.0)
            .bounds(Some(VI.M_min), Some(VI.M_max)),
        SKFHat => V::state_real("states.kF_hat", "1", "Case VI: friction-level estimate").initial_depends_all().nominal(1.0)
            .bounds(Some(VI.kF_min), Some(VI.kF_max)),
        // Their derivatives, in the same order: the state vector.
        DerW => V::derivative("der(states.w)", "states.w", "m/s", "(e - w)/tau")
            .depends(&["x", "x_ref"]).state_depends(&["states.w"]).initial_depends_all(),
        DerZHat => V::derivative("der(states.z_hat)", "states.z_hat", "m/s", "v - theta1_hat sigma0 |v|/g(v) z_hat - k e, projected (eq 16)")
            .depends(&["x", "v", "x_ref"]).state_depends(F_HAT_STATES).initial_depends_all(),
        DerTheta1Hat => V::derivative("der(states.theta1_hat)", "states.theta1_hat", "1/s", "Eq 17, normalised and projected (0 in I-III and VI)")
            .depends(&["v"])
            .state_depends(&["states.z_hat", "states.theta1_hat", "states.u_f", "states.q", "states.theta2_hat"])
            .initial_depends_all(),
        DerUF => V::derivative("der(states.u_f)", "states.u_f", "m/s", "(u - sigma0 u_f)/sigma1, u the control of the instant (0 in VI)")
            .depends(U_INPUTS).state_depends(U_F_RATE_STATES).initial_depends_all(),
        DerQ => V::derivative("der(states.q)", "states.q", "m/s2", "sigma0 (v - q)/sigma1 (0 in VI)")
            .depends(&["v"]).state_depends(&["states.q"]).initial_depends_all(),
        DerTheta2Hat => V::derivative("der(states.theta2_hat)", "states.theta2_hat", "1/(kg.s)", "Eq 28, normalised and projected (0 outside V)")
            .depends(U_A_INPUTS).state_depends(THETA2_RATE_STATES).initial_depends_all(),
        DerYf => V::derivative("der(states.yf)", "states.yf", "N/s", "(u - sigma2 v - yf)/vi_Tf (0 in I-V)")
            .depends(U_INPUTS).state_depends(YF_RATE_STATES).initial_depends_all(),
        DerAf => V::derivative("der(states.af)", "states.af", "m/s3", "(a - af)/vi_Tf (0 in I-V)")
            .depends(&["a"]).state_depends(&["states.af"]).initial_depends_all(),
        DerFf => V::derivative("der(states.ff)", "states.ff", "N/s", "(g(v) tanh(v/vi_v_eps) - ff)/vi_Tf (0 in I-V)")
            .depends(&["v"]).state_depends(&["states.ff"]).initial_depends_all(),
        DerMHat => V::derivative("der(states.M_hat)", "states.M_hat", "kg/s", "Case VI's mass law after calibration (0 in I-V and while calibrating)")
            .depends(&["v"]).state_depends(VI_LAW_STATES).initial_depends_all(),
        DerKFHat => V::derivative("der(states.kF_hat)", "states.kF_hat", "1/s", "Case VI's friction-level law while calibrating (0 otherwise)")
            .depends(&["v"]).state_depends(VI_LAW_STATES).initial_depends_all(),
        // Fixed-cost stepping (README, "Fixed-cost stepping"); last, so that every earlier value
        // reference stays as it was.
        Solver => V::parameter_enumeration("solver", "Solver", 1,
            "adaptive: error-controlled RODAS4 at rtol (default); fixed: fixed_substeps RODAS4 steps per doStep, no error control, one more at the end of case VI's calibration inside the step"),
        FixedSubsteps => V::parameter_integer("fixed_substeps", FIXED_SUBSTEPS_START,
            "RODAS4 steps per doStep with solver = fixed (cost independent of the state)")
            .bounds(Some(1.0), Some(crate::params::MAX_FIXED_SUBSTEPS as f64)),
    }
}
