//! Motion phases of the paper's closed loop, for benchmarks that time doStep where the friction
//! is in one regime: sticking (at rest, presliding only), gross sliding, and the velocity
//! reversals and break-aways between them (the Stribeck regime, where the bristle state is
//! stiffest relative to the motion).

use crate::plain_loop::{LoopStep, plain_loop};
use fmu_controller::params::ControlCase;

/// The regime of one communication step, from the velocity at both ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// |v| below [`STICK_V`] at both ends.
    Stick,
    /// |v| above [`SLIP_V`] at both ends, same sign.
    Slip,
    /// Everything else: v changes sign, or passes through the Stribeck range.
    Reversal,
}

/// Velocity below which the mover counts as stuck [m/s] (a hundredth of the Stribeck velocity).
pub const STICK_V: f64 = 1e-5;
/// Velocity above which the mover counts as sliding [m/s] (ten Stribeck velocities: friction
/// within 1e-40 of Coulomb's).
pub const SLIP_V: f64 = 1e-2;

impl Phase {
    pub const ALL: [Phase; 3] = [Phase::Stick, Phase::Slip, Phase::Reversal];

    pub fn name(self) -> &'static str {
        match self {
            Phase::Stick => "stick",
            Phase::Slip => "slip",
            Phase::Reversal => "reversal",
        }
    }

    pub fn of(v0: f64, v1: f64) -> Phase {
        if v0.abs() < STICK_V && v1.abs() < STICK_V {
            Phase::Stick
        } else if v0.abs() > SLIP_V && v1.abs() > SLIP_V && v0.signum() == v1.signum() {
            Phase::Slip
        } else {
            Phase::Reversal
        }
    }
}

/// The plain-Rust closed loop of `case` at step `h` over `t_end`, with the phase of each step.
pub fn trajectory(case: ControlCase, h: f64, t_end: f64) -> Result<Vec<(LoopStep, Phase)>, String> {
    Ok(plain_loop(case, h, t_end)?
        .into_iter()
        .map(|s| {
            let p = Phase::of(s.inputs.v, s.v_end);
            (s, p)
        })
        .collect())
}

/// Up to `count` step indices of phase `phase`, evenly spread over its occurrences.
pub fn pick(steps: &[(LoopStep, Phase)], phase: Phase, count: usize) -> Vec<usize> {
    let all: Vec<usize> = steps
        .iter()
        .enumerate()
        .filter(|(_, (_, p))| *p == phase)
        .map(|(k, _)| k)
        .collect();
    if all.len() <= count {
        return all;
    }
    (0..count).map(|i| all[i * all.len() / count]).collect()
}
