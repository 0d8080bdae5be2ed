//! The plant's partial derivatives: of its state derivatives and outputs with respect to its
//! states and inputs, what a model-exchange importer's implicit solver needs for the stiff
//! bristle state (fmi2GetDirectionalDerivative). The state part is the Jacobian RODAS4 uses.

use crate::model::Plant;
use nalgebra::Vector3;
use ode::OdeSystem;

/// The knowns a partial derivative is taken with respect to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Known {
    X,
    V,
    Z,
    U,
    MLoad,
}

/// The unknowns: the states themselves (as outputs), their derivatives and the other outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknown {
    X,
    V,
    Z,
    /// dx/dt = v.
    DerX,
    /// dv/dt = a = (u - F)/M.
    DerV,
    /// dz/dt.
    DerZ,
    F,
    M,
    Theta,
}

/// Every partial derivative at one point: `row(unknown)[known]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Partials {
    der_v: [f64; 5],
    der_z: [f64; 5],
    friction: [f64; 5],
    mass: [f64; 5],
    theta: [f64; 5],
}

/// The row of a state or of dx/dt = v: one 1, the rest 0.
fn unit(k: Known) -> [f64; 5] {
    let mut row = [0.0; 5];
    row[k as usize] = 1.0;
    row
}

impl Partials {
    /// d unknown / d known.
    pub fn get(&self, unknown: Unknown, known: Known) -> f64 {
        let row = match unknown {
            Unknown::X => unit(Known::X),
            Unknown::V | Unknown::DerX => unit(Known::V),
            Unknown::Z => unit(Known::Z),
            Unknown::DerV => self.der_v,
            Unknown::DerZ => self.der_z,
            Unknown::F => self.friction,
            Unknown::M => self.mass,
            Unknown::Theta => self.theta,
        };
        row[known as usize]
    }
}

impl Plant {
    /// The partial derivatives at time `t` with the inputs `u`, `m_ext` and the current state.
    /// With m = M0 + load(t) + m_ext: dM/dm = 1, dtheta/dm = -theta/M, and m enters F only
    /// through theta (dz/dt = v - theta r0 z with r0 = sigma0 |v|/g(v)).
    pub fn partials(&self, t: f64, u: f64, m_ext: f64) -> Partials {
        let sys = self.dynamics(t, u, m_ext);
        let [_, v, z] = self.state();
        let jac = sys.jacobian(t, &Vector3::from(self.state()));
        let p = &self.params().lugre;
        let m = sys.mass;
        let friction = p.friction(sys.theta, v, z);
        // dz/dt and F against the states, from the Jacobian's rows (dv/dt = (u - F)/M).
        let (dzd_dv, dzd_dz) = (jac[(2, 1)], jac[(2, 2)]);
        let (df_dv, df_dz) = (-m * jac[(1, 1)], -m * jac[(1, 2)]);
        let dtheta_dm = -sys.theta / m;
        let dzd_dtheta = -p.sigma0 * v.abs() / p.g(v) * z;
        let dzd_dm = dzd_dtheta * dtheta_dm;
        let df_dm = p.sigma1 * dzd_dm;
        let da_dm = -df_dm / m - (u - friction) / (m * m);
        Partials {
            der_v: [0.0, jac[(1, 1)], jac[(1, 2)], 1.0 / m, da_dm],
            der_z: [0.0, dzd_dv, dzd_dz, 0.0, dzd_dm],
            friction: [0.0, df_dv, df_dz, 0.0, df_dm],
            mass: [0.0, 0.0, 0.0, 0.0, 1.0],
            theta: [0.0, 0.0, 0.0, 0.0, dtheta_dm],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::PlantParams;

    /// Every unknown as a function of the knowns, from the plant's outputs alone.
    fn unknowns(params: PlantParams, t: f64, k: [f64; 5]) -> [f64; 9] {
        let mut plant = Plant::new(params, 0.0, k[4]).expect("valid");
        plant.set_state([k[0], k[1], k[2]]).expect("finite");
        let o = plant.outputs(t, k[3], k[4]);
        [
            o.x, o.v, o.z, o.v, o.a, o.z_dot, o.friction, o.mass, o.theta,
        ]
    }

    #[test]
    fn partials_match_central_differences() {
        use Known as K;
        use Unknown as U;
        let knowns = [K::X, K::V, K::Z, K::U, K::MLoad];
        let rows = [
            U::X,
            U::V,
            U::Z,
            U::DerX,
            U::DerV,
            U::DerZ,
            U::F,
            U::M,
            U::Theta,
        ];
        let params = PlantParams::default();
        // Sliding, presliding, and after the first load step with an extra load.
        for (t, k) in [
            (1.0, [0.3, 2e-3, 9e-6, 1.2, 0.0]),
            (4.0, [-0.1, -4e-4, -3e-6, -0.7, 0.5]),
            (12.0, [1.0, 1.5e-3, 1.1e-5, 2.1, 0.25]),
        ] {
            let mut plant = Plant::new(params, 0.0, k[4]).expect("valid");
            plant.set_state([k[0], k[1], k[2]]).expect("finite");
            let d = plant.partials(t, k[3], k[4]);
            // The knowns' own scales (x, u, m in units, v in mm/s, z in um), so no step drowns
            // in rounding at a known that is 0.
            let scale = [1.0, 1e-3, 1e-6, 1.0, 1.0];
            for (j, &known) in knowns.iter().enumerate() {
                let step = 1e-6 * k[j].abs().max(scale[j]);
                let (mut kp, mut km) = (k, k);
                kp[j] += step;
                km[j] -= step;
                let (fp, fm) = (unknowns(params, t, kp), unknowns(params, t, km));
                for (i, &unknown) in rows.iter().enumerate() {
                    let fd = (fp[i] - fm[i]) / (2.0 * step);
                    let exact = d.get(unknown, known);
                    let tol = 1e-6 * (1.0 + fd.abs());
                    assert!(
                        (exact - fd).abs() < tol,
                        "d{unknown:?}/d{known:?} at t = {t}: {exact} vs {fd}"
                    );
                }
            }
        }
    }
}
