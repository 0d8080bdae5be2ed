//! The paper's plant written again from the paper, sharing no code with fmu-plant, so that the
//! tests compare the FMU with something it could not have got wrong in the same way: Table 1's
//! constants, eq. 1-6 with u and the mass held over a step, the paper's load schedule, and a
//! tight DOPRI5 step across it.

use nalgebra::{SMatrix, SVector};
use ode::OdeSystem;

/// Table 1 of the paper. sigma1 = sqrt(1e5) N s/m (the table prints sqrt(1000,000); see the
/// README).
pub const SIGMA0: f64 = 1.0e5;
pub const SIGMA1: f64 = 316.22776601683796;
pub const SIGMA2: f64 = 0.4;
pub const FC: f64 = 1.0;
pub const FS: f64 = 1.5;
pub const VS: f64 = 0.001;
/// The mover's mass before any load, M(0) [kg].
pub const M0: f64 = 1.0;

/// The times of the paper's two 1 kg load steps [s].
pub const LOAD_STEP_TIMES: [f64; 2] = [10.0, 20.0];

/// The paper's load schedule: 1 kg, 2 kg from 10 s, 3 kg from 20 s.
pub fn paper_mass(t: f64) -> f64 {
    M0 + if t >= 10.0 { 1.0 } else { 0.0 } + if t >= 20.0 { 1.0 } else { 0.0 }
}

/// Eq. 1-6 with the thrust `u` and the mass held: y = [x, v, z], normal-force scale
/// theta = M0 / mass.
#[derive(Clone, Copy, Debug)]
pub struct Mover {
    pub u: f64,
    pub mass: f64,
}

/// The Stribeck curve g(v).
fn stribeck(v: f64) -> f64 {
    FC + (FS - FC) * (-(v / VS).powi(2)).exp()
}

impl Mover {
    fn theta(&self) -> f64 {
        M0 / self.mass
    }

    /// The bristle rate dz/dt at (v, z).
    pub fn z_dot(&self, v: f64, z: f64) -> f64 {
        v - self.theta() * SIGMA0 * v.abs() / stribeck(v) * z
    }

    /// The friction force F = sigma0 z + sigma1 dz/dt + sigma2 v at y, and dz/dt.
    fn friction_and_z_dot(&self, y: &SVector<f64, 3>) -> (f64, f64) {
        let (v, z) = (y[1], y[2]);
        let z_dot = self.z_dot(v, z);
        (SIGMA0 * z + SIGMA1 * z_dot + SIGMA2 * v, z_dot)
    }

    /// The friction force F = sigma0 z + sigma1 dz/dt + sigma2 v at y.
    pub fn friction(&self, y: &SVector<f64, 3>) -> f64 {
        self.friction_and_z_dot(y).0
    }

    /// The acceleration (u - F) / M at y.
    pub fn accel(&self, y: &SVector<f64, 3>) -> f64 {
        (self.u - self.friction(y)) / self.mass
    }
}

impl OdeSystem<3> for Mover {
    fn rhs(&self, _t: f64, y: &SVector<f64, 3>) -> SVector<f64, 3> {
        let (friction, z_dot) = self.friction_and_z_dot(y);
        SVector::from([y[1], (self.u - friction) / self.mass, z_dot])
    }

    fn jacobian(&self, _t: f64, y: &SVector<f64, 3>) -> SMatrix<f64, 3, 3> {
        let (v, z) = (y[1], y[2]);
        let g = stribeck(v);
        let dg = (FS - FC) * (-(v / VS).powi(2)).exp() * (-2.0 * v / VS.powi(2));
        // phi = |v| / g(v), the factor of z in dz/dt, and its derivative.
        let (phi, dphi) = (v.abs() / g, v.signum() / g - v.abs() * dg / (g * g));
        let k = self.theta() * SIGMA0;
        let (zd_v, zd_z) = (1.0 - k * z * dphi, -k * phi);
        let m = self.mass;
        SMatrix::<f64, 3, 3>::new(
            0.0,
            1.0,
            0.0,
            0.0,
            (-SIGMA1 * zd_v - SIGMA2) / m,
            (-SIGMA0 - SIGMA1 * zd_z) / m,
            0.0,
            zd_v,
            zd_z,
        )
    }

    fn time_derivative(&self, _t: f64, _y: &SVector<f64, 3>) -> SVector<f64, 3> {
        // Autonomous while u and the mass are held.
        SVector::zeros()
    }
}

/// DOPRI5's tolerances for the reference: far below the 1e-6 the FMU is held to; z lives on
/// the 1e-5 m scale, hence its atol.
pub const REFERENCE_RTOL: f64 = 1e-12;
pub const REFERENCE_ATOL: [f64; 3] = [1e-13, 1e-13, 1e-16];

/// A bound on DOPRI5's steps, only there so that a broken reference fails instead of hanging:
/// a 10 s slide at rtol 1e-12 takes a few million.
const REFERENCE_MAX_STEPS: u64 = 500_000_000;

/// The reference over [t, t + h] with `u` held, `y` = [x, v, z] advanced in place: DOPRI5 at
/// [`REFERENCE_RTOL`], split at the paper's load-step times, with the mass `mass_at` gives at
/// the start of each piece. (Not generic, so it is compiled here, optimised, not in each test.)
pub fn reference_step(
    y: &mut SVector<f64, 3>,
    t: f64,
    h: f64,
    u: f64,
    mass_at: &dyn Fn(f64) -> f64,
) {
    let mut a = t;
    for b in [LOAD_STEP_TIMES[0], LOAD_STEP_TIMES[1], t + h] {
        if b <= a || b > t + h {
            continue;
        }
        let mover = Mover {
            u,
            mass: mass_at(a),
        };
        ode::dopri5::dopri5(
            &mover,
            a,
            b,
            y,
            REFERENCE_RTOL,
            &REFERENCE_ATOL,
            REFERENCE_MAX_STEPS,
        )
        .expect("reference integration");
        a = b;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_central_differences() {
        // Sticking, sliding near vs, sliding fast; the second load step's mass.
        for (v, z) in [(1e-5, 1e-5), (-8e-4, -1.2e-5), (0.3, 1.0e-5)] {
            let mover = Mover { u: 2.0, mass: 3.0 };
            let y = SVector::from([0.1, v, z]);
            let jac = mover.jacobian(0.0, &y);
            for j in 0..3 {
                let d = 1e-6 * y[j].abs().max(1e-9);
                let (mut hi, mut lo) = (y, y);
                hi[j] += d;
                lo[j] -= d;
                let fd = (mover.rhs(0.0, &hi) - mover.rhs(0.0, &lo)) / (2.0 * d);
                for i in 0..3 {
                    let scale = jac[(i, j)].abs().max(1.0);
                    assert!(
                        (fd[i] - jac[(i, j)]).abs() < 1e-5 * scale,
                        "d f{i} / d y{j} at v = {v}: {} analytic, {} numeric",
                        jac[(i, j)],
                        fd[i]
                    );
                }
            }
        }
    }

    #[test]
    fn sliding_friction_is_coulomb_plus_viscous() {
        // Steady sliding, dz/dt = 0: z = g(v) / (theta sigma0), so F = g(v) / theta + sigma2 v,
        // with g(v) = Fc far above vs: a 2 kg mover (theta = 1/2) slides against 2 Fc.
        let mover = Mover { u: 0.0, mass: 2.0 };
        let v = 0.5;
        let z = FC / (M0 / 2.0 * SIGMA0);
        let y = SVector::from([0.0, v, z]);
        assert!(mover.z_dot(v, z).abs() < 1e-12);
        assert!((mover.friction(&y) - (2.0 * FC + SIGMA2 * v)).abs() < 1e-9);
    }
}
