//! The paper's closed loop with the project's plant and controller in plain Rust (no FMI layer),
//! stepped by the one Gauss-Seidel master (`lugre_servo::master::run`) through two small
//! [`Slave`] adapters that map the wiring's value references onto the models, and record the
//! substeps and wall time of each step: the thrust the plant sees and the work per step.

use fmu_controller::controller::{Controller, ControllerInputs};
use fmu_controller::params::{ControlCase, ControllerParams};
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::model::{Plant, PlantParams};
use fmu_plant::variables::PlantVar as P;
use lugre_servo::master::{self, Exchanged, Slave};
use std::time::{Duration, Instant};

/// What the plain-Rust closed loop saw at one communication step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoopStep {
    /// Controller inputs at t_k (x, v, a measured from the plant).
    pub inputs: ControllerInputs,
    /// u(t_k), held over the step.
    pub u: f64,
    /// v at the end of the step.
    pub v_end: f64,
    pub plant_substeps: u32,
    pub controller_substeps: u32,
    /// Wall time of the two steps [ns].
    pub step_ns: u32,
}

const PLANT_X: u32 = P::X.vr();
const PLANT_V: u32 = P::Vel.vr();
const PLANT_U: u32 = P::U.vr();
const PLANT_A: u32 = P::A.vr();
const CONTROLLER_X: u32 = C::X.vr();
const CONTROLLER_V: u32 = C::Vel.vr();
const CONTROLLER_A: u32 = C::A.vr();
const CONTROLLER_U: u32 = C::U.vr();

fn unknown(who: &str, vr: u32) -> String {
    format!("the plain-Rust {who} has no value reference {vr} in the loop's wiring")
}

/// [`Plant`] as a slave: x, v, a out, u in, no external load; the time of the next output is
/// the end of the last step (t_k + (t_{k+1} - t_k) is t_{k+1} exactly in floating point).
pub struct PlainPlant {
    pub plant: Plant,
    t: f64,
    u: f64,
    /// Integrator substeps and wall time of the last `do_step`.
    pub last_substeps: u32,
    pub last_step: Duration,
    /// Whether `do_step` reads the clock (not when the loop's own time is the figure).
    pub timed: bool,
}

impl PlainPlant {
    pub fn new(plant: Plant) -> PlainPlant {
        PlainPlant {
            plant,
            t: 0.0,
            u: 0.0,
            last_substeps: 0,
            last_step: Duration::ZERO,
            timed: true,
        }
    }
}

impl Slave for PlainPlant {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        let y = self.plant.state();
        for (&vr, value) in vrs.iter().zip(out) {
            *value = match vr {
                PLANT_X => y[0],
                PLANT_V => y[1],
                PLANT_A => self.plant.outputs(self.t, self.u, 0.0).a,
                _ => return Err(unknown("plant", vr)),
            };
        }
        Ok(())
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        for (&vr, &value) in vrs.iter().zip(values) {
            match vr {
                PLANT_U => self.u = value,
                _ => return Err(unknown("plant", vr)),
            }
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let start = self.timed.then(Instant::now);
        let report = self
            .plant
            .step(t, h, self.u, 0.0)
            .map_err(|e| e.to_string())?;
        self.last_step = start.map_or(Duration::ZERO, |s| s.elapsed());
        self.last_substeps = report.substeps();
        self.t = t + h;
        Ok(())
    }
}

/// [`Controller`] as a slave: x, v, a in, u out; u is computed when read and held over the step.
pub struct PlainController {
    pub controller: Controller,
    t: f64,
    inputs: ControllerInputs,
    u: f64,
    /// Integrator substeps and wall time of the last `do_step`.
    pub last_substeps: u32,
    pub last_step: Duration,
    /// Whether `do_step` reads the clock.
    pub timed: bool,
}

impl PlainController {
    pub fn new(controller: Controller) -> PlainController {
        PlainController {
            controller,
            t: 0.0,
            inputs: ControllerInputs::default(),
            u: 0.0,
            last_substeps: 0,
            last_step: Duration::ZERO,
            timed: true,
        }
    }
}

impl Slave for PlainController {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        for (&vr, value) in vrs.iter().zip(out) {
            *value = match vr {
                CONTROLLER_U => {
                    self.u = self.controller.outputs(self.t, &self.inputs).u;
                    self.u
                }
                _ => return Err(unknown("controller", vr)),
            };
        }
        Ok(())
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        for (&vr, &value) in vrs.iter().zip(values) {
            match vr {
                CONTROLLER_X => self.inputs.x = value,
                CONTROLLER_V => self.inputs.v = value,
                CONTROLLER_A => self.inputs.a = value,
                _ => return Err(unknown("controller", vr)),
            }
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let start = self.timed.then(Instant::now);
        let report = self
            .controller
            .step(t, h, &self.inputs, self.u)
            .map_err(|e| format!("controller at t = {t}: {e}"))?;
        self.last_step = start.map_or(Duration::ZERO, |s| s.elapsed());
        self.last_substeps = report.stats.steps();
        self.t = t + h;
        Ok(())
    }
}

fn to_ns(d: Duration) -> u32 {
    d.as_nanos().min(u128::from(u32::MAX)) as u32
}

/// The paper's closed loop for `case` over `t_end` at step `h`; one [`LoopStep`] per
/// communication step (the step from t_k is recorded at t_{k+1}, when its end is known).
pub fn plain_loop(case: ControlCase, h: f64, t_end: f64) -> Result<Vec<LoopStep>, String> {
    plain_loop_stepping(case, h, t_end, ode::Stepping::Adaptive)
}

/// [`plain_loop`] with both models integrating by `stepping`.
pub fn plain_loop_stepping(
    case: ControlCase,
    h: f64,
    t_end: f64,
    stepping: ode::Stepping,
) -> Result<Vec<LoopStep>, String> {
    let pp = PlantParams {
        stepping,
        ..Default::default()
    };
    let mut plant = PlainPlant::new(Plant::new(pp, 0.0, 0.0)?);
    let mut controller = PlainController::new(Controller::new(ControllerParams {
        case,
        stepping,
        ..Default::default()
    })?);
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    let mut at_start: Option<Exchanged> = None;
    master::run(
        &mut plant,
        &mut controller,
        h,
        n,
        |_, _, plant, ctrl, now| {
            if let Some(before) = at_start {
                out.push(LoopStep {
                    inputs: ControllerInputs {
                        x: before.x,
                        v: before.v,
                        a: before.a,
                        ..Default::default()
                    },
                    u: before.u,
                    v_end: now.v,
                    plant_substeps: plant.last_substeps,
                    controller_substeps: ctrl.last_substeps,
                    step_ns: to_ns(plant.last_step + ctrl.last_step),
                });
            }
            at_start = Some(*now);
            Ok(())
        },
    )?;
    Ok(out)
}

/// The scenario of [`crate::scenario::raw_c_abi`] with the plain-Rust models behind the same
/// master (no FMI layer, nothing to load, no clock read): x(t_k) for k = 0..=n per case.
pub fn plain_scenario(
    cases: &[ControlCase],
    h: f64,
    t_end: f64,
) -> Result<crate::scenario::TimedTraces, String> {
    let n = master::steps(h, t_end)?;
    let mut stepping = Duration::ZERO;
    let xs = cases
        .iter()
        .map(|&case| {
            let mut plant = PlainPlant::new(Plant::new(PlantParams::default(), 0.0, 0.0)?);
            let mut controller = PlainController::new(Controller::new(ControllerParams {
                case,
                ..Default::default()
            })?);
            plant.timed = false;
            controller.timed = false;
            let (xs, took) = crate::scenario::timed_run(&mut plant, &mut controller, h, n)?;
            stepping += took;
            Ok(xs)
        })
        .collect::<Result<_, String>>()?;
    Ok(crate::scenario::TimedTraces { xs, stepping })
}
