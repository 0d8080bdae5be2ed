//! The outputs of both FMUs by name, in a fixed order, for reading and comparing whole traces.
//! Names, not the crates' variable enums: this crate depends on neither FMU.

/// LuGreMover's outputs: position, velocity, acceleration, friction, bristle deflection,
/// mass, normal-force scale.
pub const PLANT: [&str; 7] = ["x", "v", "a", "F", "z", "M", "theta"];

/// AdaptiveController's outputs: thrust, tracking error, reference position, friction and
/// bristle-deflection estimates, normal-force scale and inverse-mass estimates, the mass that
/// scales H(s), and the filtered bristle model z_m.
pub const CONTROLLER: [&str; 9] = [
    "u",
    "e",
    "xd",
    "F_hat",
    "z_hat",
    "theta1_hat",
    "theta2_hat",
    "M_hat",
    "z_m",
];
