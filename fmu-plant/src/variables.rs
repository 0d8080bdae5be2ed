//! The plant FMU's variables, declared once: the runtime's value table and the
//! modelDescription.xml both come from here.

use crate::model::{MAX_FIXED_SUBSTEPS, PlantParams};
use model_description::{DependencyKind::Constant, EnumerationType, Variable as V, variables};
use ode::Stepping;

/// What the friction force (and with it a) is computed from at the start: the LuGre parameters,
/// the initial v and z, and theta = M0/M(t0).
const FRICTION_INITIAL: &[&str] = &[
    "sigma0",
    "sigma1",
    "sigma2",
    "Fc",
    "Fs",
    "vs",
    "M0",
    "load1_time",
    "load1_mass",
    "load2_time",
    "load2_mass",
    "v0",
    "z0",
];
/// What dz/dt is computed from at the start: the bristle rate's parameters, theta = M0/M(t0),
/// and the initial v and z.
const Z_DOT_INITIAL: &[&str] = &[
    "sigma0",
    "Fc",
    "Fs",
    "vs",
    "M0",
    "load1_time",
    "load1_mass",
    "load2_time",
    "load2_mass",
    "v0",
    "z0",
];
/// What M(t0) = M0 + the load steps reached at t0 + m_load is computed from (and theta = M0/M).
const MASS_INITIAL: &[&str] = &["M0", "load1_time", "load1_mass", "load2_time", "load2_mass"];

/// The parameters' start values: the plant's defaults, so that an FMU left at its start values
/// simulates `PlantParams::default()`.
const D: PlantParams = PlantParams::DEFAULT;

/// `solver`: how doStep integrates (README, "Fixed-cost stepping").
pub const SOLVER_TYPE: EnumerationType = EnumerationType {
    name: "Solver",
    description: "How doStep integrates over a communication step",
    items: &ode::Stepping::ITEMS,
};

/// The enumeration item of `solver` (1 adaptive, 2 fixed) and `fixed_substeps` as the
/// integrator's stepping; the layer has checked both against their declarations.
pub fn stepping(solver: f64, fixed_substeps: f64) -> Stepping {
    Stepping::from_item(solver as i64, fixed_substeps as u32)
}

/// Start value of `fixed_substeps`: what the README's accuracy table recommends.
const FIXED_SUBSTEPS_START: i32 = 2;

// Nominal values of the inputs and outputs: the paper's scenario (|u| <= 4.4 N, loads of 1 kg,
// x in [0, 2] m, |v| <= 0.35 m/s, |a| <= 2.5 m/s2, |F| ~ 1 N, |z| <= 4e-5 m, M 1-3 kg). No
// min/max: none of them has a physical bound that does not depend on the parameters.
variables! {
    /// Value references of the LuGreMover FMU.
    pub enum PlantVar {
        // Inputs
        U => V::input_real("u", 0.0, "N", "Thrust force applied to the mover").nominal(1.0),
        MLoad => V::input_real("m_load", 0.0, "kg",
            "Extra load mass set by the master, added to M0 and the load schedule (may be negative for unloading)").nominal(1.0),
        // Outputs
        X => V::output_real("x", "m", "Mover position")
            .state_depends(&["x"])
            .initial_depends(&["x0"])
            .nominal(1.0),
        Vel => V::output_real("v", "m/s", "Mover velocity")
            .state_depends(&["v"])
            .initial_depends(&["v0"])
            .nominal(0.3),
        A => V::output_real("a", "m/s2", "Mover acceleration (u - F)/M, as an accelerometer measures it")
            .depends(&["u", "m_load"])
            .state_depends(&["v", "z"])
            .initial_depends(FRICTION_INITIAL)
            .nominal(1.0),
        F => V::output_real("F", "N", "LuGre friction force sigma0 z + sigma1 dz/dt + sigma2 v")
            .depends(&["m_load"])
            .state_depends(&["v", "z"])
            .initial_depends(FRICTION_INITIAL)
            .nominal(1.0),
        Z => V::output_real("z", "m", "Average bristle deflection")
            .state_depends(&["z"])
            .initial_depends(&["z0"])
            .nominal(1e-5),
        M => V::output_real("M", "kg", "Current mover mass M(t)")
            .depends(&["m_load"])
            .kinds(&[Constant])
            .initial_depends(MASS_INITIAL)
            .nominal(1.0),
        Theta => V::output_real("theta", "1", "Normal-force scale of the friction, theta = M0/M(t)")
            .depends(&["m_load"])
            .initial_depends(MASS_INITIAL)
            .nominal(1.0),
        // LuGre friction parameters (paper Table 1)
        Sigma0 => V::parameter_real("sigma0", D.lugre.sigma0, "N/m", "Bristle stiffness sigma0 (> 0)")
            .bounds(Some(0.0), None),
        Sigma1 => V::parameter_real("sigma1", D.lugre.sigma1, "N.s/m",
            "Bristle damping sigma1 (>= 0); default sqrt(1e5) as in Canudas de Wit et al. 1995 (Table 1 prints sqrt(1000,000))")
            .bounds(Some(0.0), None),
        Sigma2 => V::parameter_real("sigma2", D.lugre.sigma2, "N.s/m", "Viscous friction coefficient sigma2 (>= 0)")
            .bounds(Some(0.0), None),
        Fc => V::parameter_real("Fc", D.lugre.fc, "N", "Coulomb friction level Fc (> 0)").bounds(Some(0.0), None),
        Fs => V::parameter_real("Fs", D.lugre.fs, "N", "Stiction force level Fs (>= Fc)").bounds(Some(0.0), None),
        Vs => V::parameter_real("vs", D.lugre.vs, "m/s", "Stribeck velocity vs (> 0)").bounds(Some(0.0), None),
        // Mass and load schedule
        M0 => V::parameter_real("M0", D.m0, "kg", "Initial mover mass M(0) (> 0)").bounds(Some(0.0), None),
        Load1Time => V::parameter_real("load1_time", D.load.steps[0].time, "s", "Time of the first load step"),
        Load1Mass => V::parameter_real("load1_mass", D.load.steps[0].mass, "kg", "Mass added at load1_time (0: no step; negative: unloading)"),
        Load2Time => V::parameter_real("load2_time", D.load.steps[1].time, "s", "Time of the second load step"),
        Load2Mass => V::parameter_real("load2_mass", D.load.steps[1].mass, "kg", "Mass added at load2_time (0: no step; negative: unloading)"),
        // Initial state
        X0 => V::parameter_real("x0", D.x0, "m", "Initial position"),
        V0 => V::parameter_real("v0", D.v0, "m/s", "Initial velocity"),
        Z0 => V::parameter_real("z0", D.z0, "m", "Initial bristle deflection"),
        // Integrator
        Rtol => V::parameter_real("rtol", D.rtol, "1",
            "Relative tolerance of the error-controlled stiff integrator inside doStep")
            .bounds(Some(1.0e-14), Some(1.0e-2)),
        MaxSubsteps => V::parameter_integer("max_substeps", D.max_substeps as i32,
            "Most integrator substeps in one doStep; beyond it doStep returns fmi2Discard")
            .bounds(Some(1.0), Some(1.0e7)),
        // State derivatives (model exchange): the state vector is [x, v, z], in this order.
        DerX => V::derivative("der(x)", "x", "m/s", "dx/dt = v")
            .state_depends(&["v"])
            .initial_depends(&["v0"])
            .nominal(0.3),
        DerV => V::derivative("der(v)", "v", "m/s2", "dv/dt = (u - F)/M (equal to a)")
            .depends(&["u", "m_load"])
            .state_depends(&["v", "z"])
            .initial_depends(FRICTION_INITIAL)
            .nominal(1.0),
        DerZ => V::derivative("der(z)", "z", "m/s", "dz/dt = v - theta sigma0 |v|/g(v) z (eq. 5)")
            .depends(&["m_load"])
            .state_depends(&["v", "z"])
            .initial_depends(Z_DOT_INITIAL)
            .nominal(0.3),
        // Fixed-cost stepping (README, "Fixed-cost stepping"); after the derivatives so that
        // every earlier value reference stays as it was.
        Solver => V::parameter_enumeration("solver", "Solver", 1,
            "adaptive: error-controlled RODAS4 at rtol (default); fixed: fixed_substeps RODAS4 steps per doStep, no error control, one more at a load step inside the step"),
        FixedSubsteps => V::parameter_integer("fixed_substeps", FIXED_SUBSTEPS_START,
            "RODAS4 steps per doStep with solver = fixed (cost independent of the state)")
            .bounds(Some(1.0), Some(MAX_FIXED_SUBSTEPS as f64)),
    }
}
