//! The plant as an FMI 2.0 model: maps the value table onto the plain-Rust [`Plant`].

use crate::load::{LoadSchedule, LoadStep};
use crate::lugre::LugreParams;
use crate::model::{Plant, PlantParams};
use crate::variables::PlantVar as P;
use fmi2_slave::{FmuInfo, Log, Model};

fmi2_slave::fmu_description! {
    model_identifier: "LuGreMover",
    description: "Linear-servo mover with LuGre dynamic friction and a load-dependent mass \
                  (Table 1 and eq. 1-6 of 'A Design of Adaptive Controller for Transportation \
                  System with Dynamic Friction')",
    enumerations: [],
    experiment: (0.0, 30.0, 1e-3),
    variables: P::table(),
}

/// The FMU's values and, once configured, its plant. `Clone` is an FMU state.
#[derive(Clone)]
pub struct LuGreMover {
    values: [f64; P::COUNT],
    plant: Option<Plant>,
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
        }
    }
}

impl Model for LuGreMover {
    #[inline]
    fn info() -> &'static FmuInfo {
        fmu_info()
    }

    unsafe fn release_info() {
        // SAFETY: the caller's guarantee (the FMU binary is being unloaded).
        unsafe { INFO.release() }
    }

    fn new() -> Self {
        LuGreMover {
            values: P::start_values(),
            plant: None,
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
            "LuGreMover configured: M0 = {} kg, load {:+} kg at {} s and {:+} kg at {} s, rtol = {:e}",
            p.m0, s1.mass, s1.time, s2.mass, s2.time, p.rtol
        ));
        self.plant = Some(plant);
        Ok(())
    }

    fn update_outputs(&mut self, t: f64) {
        let Some(plant) = &self.plant else { return };
        let out = plant.outputs(t, self.values[P::U.index()], self.values[P::MLoad.index()]);
        let v = &mut self.values;
        v[P::X.index()] = out.x;
        v[P::Vel.index()] = out.v;
        v[P::A.index()] = out.a;
        v[P::F.index()] = out.friction;
        v[P::Z.index()] = out.z;
        v[P::M.index()] = out.mass;
        v[P::Theta.index()] = out.theta;
    }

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

    fn save_internal(&self, out: &mut Vec<f64>) {
        if let Some(m) = &self.plant {
            out.extend_from_slice(&m.dynamic_state());
        }
    }

    fn restore_internal(&mut self, data: &[f64]) -> Result<(), String> {
        let Some(m) = &mut self.plant else {
            return Err("no plant to restore into".into());
        };
        let state = data
            .try_into()
            .map_err(|_| format!("{} internal values, the plant has {}", data.len(), 4))?;
        m.restore_dynamic_state(state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_values_are_the_default_parameters() {
        assert_eq!(
            <LuGreMover as Model>::new().params(),
            PlantParams::default()
        );
    }
}
