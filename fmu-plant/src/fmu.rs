//! The plant as an FMI 2.0 model: maps the value table onto the plain-Rust [`Plant`].

use crate::load::{LoadSchedule, LoadStep};
use crate::lugre::LugreParams;
use crate::model::{Plant, PlantParams};
use crate::partials::{Known, Unknown};
use crate::variables::PlantVar as P;
use fmi2_slave::{FmuInfo, Log, Model, ModelExchange};
use ode::{OdeSystem, TimeEventSystem};

fmi2_slave::fmu_description! {
    model_identifier: "LuGreMover",
    description: "Linear-servo mover with LuGre dynamic friction and a load-dependent mass \
                  (Table 1 and eq. 1-6 of 'A Design of Adaptive Controller for Transportation \
                  System with Dynamic Friction')",
    enumerations: [crate::variables::SOLVER_TYPE],
    experiment: (0.0, 30.0, 1e-3),
    variables: P::table(),
    model_exchange: fmi2_slave::__model_description::ModelExchangeCapabilities {
        provides_directional_derivative: true,
        completed_integrator_step_not_needed: true,
    },
}

/// The FMU's values and, once configured, its plant. `Clone` is an FMU state.
#[derive(Clone)]
pub struct LuGreMover {
    values: [f64; P::COUNT],
    plant: Option<Plant>,
    /// Model exchange: where the stretch in force began (the last event iteration), whose
    /// mass holds until the next one. `None` in co-simulation, where each output is that of
    /// its own time.
    stretch_time: Option<f64>,
    /// Model exchange: u and m_load when that stretch began, to tell the importer's solver
    /// when an event changed them.
    stretch_inputs: [f64; 2],
}

impl LuGreMover {
    fn get(&self, v: P) -> f64 {
        self.values[v.index()]
    }

    /// The plant parameters from the value table.
    pub fn params(&self) -> PlantParams {
        PlantParams {
            lugre: LugreParams {
                sigma0: self.get(P::Sigma0),
                sigma1: self.get(P::Sigma1),
                sigma2: self.get(P::Sigma2),
                fc: self.get(P::Fc),
                fs: self.get(P::Fs),
                vs: self.get(P::Vs),
            },
            m0: self.get(P::M0),
            load: LoadSchedule {
                steps: [
                    LoadStep {
                        time: self.get(P::Load1Time),
                        mass: self.get(P::Load1Mass),
                    },
                    LoadStep {
                        time: self.get(P::Load2Time),
                        mass: self.get(P::Load2Mass),
                    },
                ],
            },
            x0: self.get(P::X0),
            v0: self.get(P::V0),
            z0: self.get(P::Z0),
            rtol: self.get(P::Rtol),
            max_substeps: self.get(P::MaxSubsteps) as u32,
            stepping: crate::variables::stepping(self.get(P::Solver), self.get(P::FixedSubsteps)),
        }
    }
}

impl Model for LuGreMover {
    #[inline]
    fn info() -> &'static FmuInfo {
        fmu_info()
    }

    fn info_cell() -> Option<&'static fmi2_slave::InfoCell> {
        Some(&INFO)
    }

    fn new() -> Self {
        LuGreMover {
            values: P::start_values(),
            plant: None,
            stretch_time: None,
            stretch_inputs: [f64::NAN; 2],
        }
    }

    fn values(&self) -> &[f64] {
        &self.values
    }

    fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    fn configure(&mut self, start_time: f64, log: &mut Log) -> Result<(), String> {
        let params = self.params();
        let plant = Plant::new(params, start_time, self.get(P::MLoad))?;
        let p = plant.params();
        let [s1, s2] = p.load.steps;
        log.event(format_args!(
            "LuGreMover configured: M0 = {} kg, load {:+} kg at {} s and {:+} kg at {} s, {}",
            p.m0,
            s1.mass,
            s1.time,
            s2.mass,
            s2.time,
            match p.stepping {
                ode::Stepping::Adaptive => format!("rtol = {:e}", p.rtol),
                ode::Stepping::Fixed { substeps } =>
                    format!("fixed-cost stepping, {substeps} RODAS4 steps per doStep"),
            }
        ));
        if matches!(p.stepping, ode::Stepping::Fixed { .. }) {
            // Real-time use: the first doStep should cost what the others do.
            plant.warm_up(start_time, self.get(P::MLoad));
        }
        self.plant = Some(plant);
        self.stretch_time = None;
        self.stretch_inputs = [f64::NAN; 2];
        Ok(())
    }

    fn update_outputs(&mut self, t: f64) {
        let Some(plant) = &self.plant else { return };
        let t = self.stretch_time.unwrap_or(t);
        let out = plant.outputs(t, self.values[P::U.index()], self.values[P::MLoad.index()]);
        let v = &mut self.values;
        v[P::X.index()] = out.x;
        v[P::Vel.index()] = out.v;
        v[P::A.index()] = out.a;
        v[P::F.index()] = out.friction;
        v[P::Z.index()] = out.z;
        v[P::M.index()] = out.mass;
        v[P::Theta.index()] = out.theta;
        v[P::DerX.index()] = out.v;
        v[P::DerV.index()] = out.a;
        v[P::DerZ.index()] = out.z_dot;
    }

    /// x, v and z are the state itself: a get of only those (the master's read after every
    /// step) copies them and leaves a, F, M, theta and the derivatives to the next get that
    /// asks for one, which saves evaluating the friction law.
    #[inline]
    fn refresh_outputs(&mut self, t: f64, only_states: bool) -> bool {
        if only_states && let Some(plant) = &self.plant {
            let [x, v, z] = plant.state();
            let values = &mut self.values;
            values[P::X.index()] = x;
            values[P::Vel.index()] = v;
            values[P::Z.index()] = z;
            return false;
        }
        self.update_outputs(t);
        true
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64, log: &mut Log) -> Result<(), String> {
        let Some(plant) = &mut self.plant else {
            return Err("the plant is not initialized".into());
        };
        let (u, m_load) = (self.values[P::U.index()], self.values[P::MLoad.index()]);
        let report = plant.step(t, h, u, m_load).map_err(|e| e.to_string())?;
        if report.load_events > 0 && log.enabled(fmi2_slave::Category::Events) {
            log.event(format_args!(
                "load step inside [{t}, {}]: M = {} kg",
                t + h,
                plant.mass_at(t + h, m_load)
            ));
        }
        Ok(())
    }

    /// Fixed-cost stepping never discards: its step fails only when a RODAS4 step overflows
    /// f64 or meets a singular matrix, which the same step would meet again (fmi2Error, the
    /// state left at the step's start).
    fn step_failure(&self) -> fmi2_slave::Status {
        match self.plant.as_ref().map(|p| p.params().stepping) {
            Some(ode::Stepping::Fixed { .. }) => fmi2_slave::Status::Error,
            _ => fmi2_slave::Status::Discard,
        }
    }

    fn save_internal(&self, out: &mut Vec<f64>) {
        if let Some(m) = &self.plant {
            out.extend_from_slice(&m.dynamic_state());
            out.push(self.stretch_time.unwrap_or(f64::NAN));
            out.extend_from_slice(&self.stretch_inputs);
        }
    }

    fn restore_internal(&mut self, data: &[f64]) -> Result<(), String> {
        let Some(m) = &mut self.plant else {
            return Err("no plant to restore into".into());
        };
        let [x, v, z, h_next, stretch, u, m_load] = data
            .try_into()
            .map_err(|_| format!("{} internal values, the plant has {}", data.len(), 7))?;
        if [stretch, u, m_load].iter().any(|x| x.is_infinite()) {
            return Err(format!(
                "stretch start time {stretch} or its inputs [{u}, {m_load}] infinite"
            ));
        }
        self.stretch_inputs = [u, m_load];
        m.restore_dynamic_state([x, v, z, h_next])?;
        self.stretch_time = (!stretch.is_nan()).then_some(stretch);
        Ok(())
    }
}

impl LuGreMover {
    fn plant(&self) -> Result<&Plant, String> {
        self.plant
            .as_ref()
            .ok_or_else(|| "the plant is not initialized".into())
    }

    fn inputs(&self) -> (f64, f64) {
        (self.get(P::U), self.get(P::MLoad))
    }
}

/// A value reference as the known of a partial derivative (the layer has checked it is an
/// input or a state).
fn known(vr: u32) -> Option<Known> {
    Some(match P::ALL.get(vr as usize)? {
        P::X => Known::X,
        P::Vel => Known::V,
        P::Z => Known::Z,
        P::U => Known::U,
        P::MLoad => Known::MLoad,
        _ => return None,
    })
}

/// A value reference as the unknown of a partial derivative (an output or a state derivative).
fn unknown(vr: u32) -> Option<Unknown> {
    Some(match P::ALL.get(vr as usize)? {
        P::X => Unknown::X,
        P::Vel => Unknown::V,
        P::Z => Unknown::Z,
        P::DerX => Unknown::DerX,
        P::A | P::DerV => Unknown::DerV,
        P::DerZ => Unknown::DerZ,
        P::F => Unknown::F,
        P::M => Unknown::M,
        P::Theta => Unknown::Theta,
        _ => return None,
    })
}

/// Model exchange: the plant's state [x, v, z] and its continuous-time system with the inputs
/// as they are set; the model logic is the plant's (`HeldPlant`, `Plant::partials`).
impl ModelExchange for LuGreMover {
    fn continuous_states(&self, x: &mut [f64]) {
        if let Some(plant) = &self.plant {
            x.copy_from_slice(&plant.state());
        }
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        let Some(plant) = &mut self.plant else {
            return Err("the plant is not initialized".into());
        };
        let y: [f64; 3] = x
            .try_into()
            .map_err(|_| format!("{} states, the plant has 3", x.len()))?;
        plant.set_state(y)
    }

    fn derivatives(&self, t: f64, dx: &mut [f64]) -> Result<(), String> {
        let plant = self.plant()?;
        let (u, m_load) = self.inputs();
        let stretch = plant
            .held(u, m_load)
            .stretch(self.stretch_time.unwrap_or(t))
            .map_err(|e| e.to_string())?;
        let f = stretch.rhs(t, &nalgebra::Vector3::from(plant.state()));
        dx.copy_from_slice(f.as_slice());
        Ok(())
    }

    fn next_time_event(&self, t: f64) -> Option<f64> {
        let (u, m_load) = self.inputs();
        let plant = self.plant.as_ref()?;
        plant.held(u, m_load).next_time_event(t, f64::INFINITY)
    }

    fn enter_stretch(&mut self, t: f64) -> bool {
        let (u, m_load) = self.inputs();
        let mass = |at: Option<f64>| {
            let plant = self.plant.as_ref()?;
            at.map(|at| plant.mass_at(at, m_load))
        };
        let mass_jumped = mass(self.stretch_time) != mass(Some(t));
        let held = [u, m_load];
        let inputs_changed = self.stretch_inputs != held;
        self.stretch_time = Some(t);
        self.stretch_inputs = held;
        mass_jumped || inputs_changed
    }

    fn directional_derivative(
        &self,
        t: f64,
        (unknowns, knowns): (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), String> {
        let plant = self.plant()?;
        let (u, m_load) = self.inputs();
        let t = self.stretch_time.unwrap_or(t);
        let mass = plant.mass_at(t, m_load);
        if mass <= 0.0 || !mass.is_finite() {
            return Err(format!(
                "mass M = {mass} kg at t = {t}: must be > 0 (check m_load)"
            ));
        }
        let d = plant.partials(t, u, m_load);
        for (o, &row) in out.iter_mut().zip(unknowns) {
            let row = unknown(row).ok_or_else(|| format!("vr {row} is not an unknown"))?;
            let mut sum = 0.0;
            for (&col, &s) in knowns.iter().zip(seed) {
                let col = known(col).ok_or_else(|| format!("vr {col} is not a known"))?;
                sum += d.get(row, col) * s;
            }
            *o = sum;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_state_vector_is_x_v_z_and_every_known_and_unknown_maps() {
        let md = description();
        let states: Vec<u32> = md.derivatives().map(|(_, _, s)| s).collect();
        assert_eq!(states, [P::X.vr(), P::Vel.vr(), P::Z.vr()]);
        for (vr, v) in md.variables.iter().enumerate() {
            let vr = vr as u32;
            let is_known =
                v.causality == model_description::Causality::Input || states.contains(&vr);
            let is_unknown =
                v.causality == model_description::Causality::Output || v.derivative_of.is_some();
            assert_eq!(known(vr).is_some(), is_known, "{}", v.name);
            assert_eq!(unknown(vr).is_some(), is_unknown, "{}", v.name);
        }
    }

    #[test]
    fn start_values_are_the_default_parameters() {
        assert_eq!(
            <LuGreMover as Model>::new().params(),
            PlantParams::default()
        );
    }
}
