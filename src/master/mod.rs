//! The co-simulation master: the Gauss-Seidel exchange of the closed loop written once
//! ([`exchange`], [`step_both`], [`run`]) and the other orders masters use ([`Order`]), generic
//! over how an FMU is reached ([`Slave`]); the `fmi` importer as this crate's way to reach them
//! ([`importer`]); the closed loop and the open-loop runs built on it, and the FMUs' log shown
//! on standard error.

pub mod closed_loop;
pub mod fmu_log;
pub mod importer;
pub mod noise;
pub mod open_loop;
pub mod profiles;

use fmu_controller::variables::ControllerVar as C;
use fmu_plant::variables::PlantVar as P;

/// An FMU instance in step mode, however it is reached (the `fmi` importer, the raw C ABI, the
/// models in plain Rust): what the exchange needs of it.
pub trait Slave {
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String>;
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
}

/// The loop's connections by value reference, from the two FMUs' variable declarations.
pub mod wiring {
    use super::{C, P};
    pub const PLANT_XV: [u32; 2] = [P::X.vr(), P::Vel.vr()];
    pub const PLANT_U: [u32; 1] = [P::U.vr()];
    pub const PLANT_A: [u32; 1] = [P::A.vr()];
    pub const CONTROLLER_XV: [u32; 2] = [C::X.vr(), C::Vel.vr()];
    pub const CONTROLLER_U: [u32; 1] = [C::U.vr()];
    pub const CONTROLLER_A: [u32; 1] = [C::A.vr()];
}

/// What crossed the connections at one communication point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Exchanged {
    pub x: f64,
    pub v: f64,
    /// u(t_k), held by the plant over the step.
    pub u: f64,
    pub a: f64,
}

/// The Gauss-Seidel exchange at t_k: read x, v from the plant (states, no feedthrough), set them
/// into the controller, read u (direct feedthrough from x and v), set it into the plant, read
/// the plant's a (direct feedthrough from u) and set it into the controller.
pub fn exchange<Pl: Slave + ?Sized, Co: Slave + ?Sized>(
    plant: &mut Pl,
    controller: &mut Co,
) -> Result<Exchanged, String> {
    exchange_measured(plant, controller, None)
}

/// [`exchange`] with optional measurement noise on the x, v and a the controller is given
/// (`None`: exactly [`exchange`]); [`Exchanged`] holds what the controller received.
pub fn exchange_measured<Pl: Slave + ?Sized, Co: Slave + ?Sized>(
    plant: &mut Pl,
    controller: &mut Co,
    mut noise: Option<&mut noise::NoiseSource>,
) -> Result<Exchanged, String> {
    let (mut xv, mut u, mut a) = ([0.0; 2], [0.0], [0.0]);
    plant.get_real(&wiring::PLANT_XV, &mut xv)?;
    if let Some(n) = noise.as_deref_mut() {
        n.perturb_xv(&mut xv);
    }
    controller.set_real(&wiring::CONTROLLER_XV, &xv)?;
    controller.get_real(&wiring::CONTROLLER_U, &mut u)?;
    plant.set_real(&wiring::PLANT_U, &u)?;
    plant.get_real(&wiring::PLANT_A, &mut a)?;
    if let Some(n) = noise {
        n.perturb_a(&mut a);
    }
    controller.set_real(&wiring::CONTROLLER_A, &a)?;
    Ok(Exchanged {
        x: xv[0],
        v: xv[1],
        u: u[0],
        a: a[0],
    })
}

/// Communication point k of a run from 0 with step h, computed as fmpy does (k h, not a sum of
/// steps), so every master passes the same currentCommunicationPoint.
pub fn communication_point(k: usize, h: f64) -> f64 {
    k as f64 * h
}

/// The step from t_k to t_{k+1}, so that the steps land exactly on the points.
pub fn step_size(k: usize, h: f64) -> f64 {
    communication_point(k + 1, h) - communication_point(k, h)
}

/// How a master computes its communication points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Clock {
    /// t_k = k h ([`communication_point`]), steps [`step_size`]: this project's masters and fmpy.
    #[default]
    Product,
    /// t_{k+1} = t_k + h with h constant, as OMSimulator, Ecos and the FMU Compliance Checker
    /// do: t drifts from k h by rounding (t_10000 = 9.999999999999897 for h = 1 ms).
    Accumulated,
}

impl Clock {
    /// The point after `t_k` (= point `k`) and the step to it.
    pub fn next(self, k: usize, t_k: f64, h: f64) -> (f64, f64) {
        match self {
            Clock::Product => (communication_point(k + 1, h), step_size(k, h)),
            Clock::Accumulated => (t_k + h, h),
        }
    }
}

/// Both FMUs over [t_k, t_{k+1}], plant first.
pub fn step_both<Pl: Slave + ?Sized, Co: Slave + ?Sized>(
    plant: &mut Pl,
    controller: &mut Co,
    k: usize,
    h: f64,
) -> Result<(), String> {
    step_both_from(
        plant,
        controller,
        communication_point(k, h),
        step_size(k, h),
    )
}

/// Both FMUs over [t, t + dt], plant first.
fn step_both_from<Pl: Slave + ?Sized, Co: Slave + ?Sized>(
    plant: &mut Pl,
    controller: &mut Co,
    t: f64,
    dt: f64,
) -> Result<(), String> {
    plant.do_step(t, dt)?;
    controller.do_step(t, dt)
}

/// The closed loop from t = 0 over `n` steps of `h`: at every point t_0 ... t_n the exchange,
/// then `record(k, t_k, plant, controller, exchanged)`, then (but after t_n) both steps.
pub fn run<Pl: Slave, Co: Slave>(
    plant: &mut Pl,
    controller: &mut Co,
    h: f64,
    n: usize,
    record: impl FnMut(usize, f64, &mut Pl, &mut Co, &Exchanged) -> Result<(), String>,
) -> Result<(), String> {
    run_with(plant, controller, h, n, RunOptions::default(), record)
}

/// The order in which a master exchanges the values and steps the two FMUs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Order {
    /// Along the dependencies, x, v -> u -> a, then both steps ([`exchange`]): this project's.
    #[default]
    Dependencies,
    /// Every output read, then every input set, then both steps: the parallel scheme of SSP
    /// tools and co-simulation platforms. The controller's u and the plant's a are a step old.
    Jacobi,
    /// Gauss-Seidel, the controller first: it steps on the plant's outputs, then the plant steps
    /// on the u the controller reports at the end of its step.
    ControllerFirst,
    /// Gauss-Seidel, the plant first: it steps on the u it holds, then the controller steps on
    /// the plant's outputs at the end of the plant's step.
    PlantFirst,
}

impl Order {
    pub const ALL: [Order; 4] = [
        Order::Dependencies,
        Order::Jacobi,
        Order::ControllerFirst,
        Order::PlantFirst,
    ];
}

/// Every output read: the first half of the exchange of [`Order::Jacobi`].
fn read_all<Pl: Slave + ?Sized, Co: Slave + ?Sized>(
    plant: &mut Pl,
    controller: &mut Co,
) -> Result<Exchanged, String> {
    let (mut xv, mut u, mut a) = ([0.0; 2], [0.0], [0.0]);
    plant.get_real(&wiring::PLANT_XV, &mut xv)?;
    plant.get_real(&wiring::PLANT_A, &mut a)?;
    controller.get_real(&wiring::CONTROLLER_U, &mut u)?;
    Ok(Exchanged {
        x: xv[0],
        v: xv[1],
        u: u[0],
        a: a[0],
    })
}

/// Every input set from what [`read_all`] read: the second half.
fn set_all<Pl: Slave + ?Sized, Co: Slave + ?Sized>(
    plant: &mut Pl,
    controller: &mut Co,
    ex: &Exchanged,
) -> Result<(), String> {
    controller.set_real(&wiring::CONTROLLER_XV, &[ex.x, ex.v])?;
    controller.set_real(&wiring::CONTROLLER_A, &[ex.a])?;
    plant.set_real(&wiring::PLANT_U, &[ex.u])
}

/// The plant's x, v and a into the controller.
fn pass_measurements<Pl: Slave + ?Sized, Co: Slave + ?Sized>(
    plant: &mut Pl,
    controller: &mut Co,
    ex: &mut Exchanged,
) -> Result<(), String> {
    let (mut xv, mut a) = ([0.0; 2], [0.0]);
    plant.get_real(&wiring::PLANT_XV, &mut xv)?;
    plant.get_real(&wiring::PLANT_A, &mut a)?;
    controller.set_real(&wiring::CONTROLLER_XV, &xv)?;
    controller.set_real(&wiring::CONTROLLER_A, &a)?;
    (ex.x, ex.v, ex.a) = (xv[0], xv[1], a[0]);
    Ok(())
}

/// The controller's u into the plant.
fn pass_u<Pl: Slave + ?Sized, Co: Slave + ?Sized>(
    plant: &mut Pl,
    controller: &mut Co,
    ex: &mut Exchanged,
) -> Result<(), String> {
    let mut u = [0.0];
    controller.get_real(&wiring::CONTROLLER_U, &mut u)?;
    plant.set_real(&wiring::PLANT_U, &u)?;
    ex.u = u[0];
    Ok(())
}

/// The loop of [`run_with`] in an order other than [`Order::Dependencies`]: from the exchange of
/// [`Order::Jacobi`] at t_0, each step in `order`; `record` sees both FMUs at each t_k, when
/// the controller's outputs are those the master read (before it sets new inputs).
fn run_reordered<Pl: Slave, Co: Slave>(
    plant: &mut Pl,
    controller: &mut Co,
    h: f64,
    n: usize,
    order: Order,
    clock: Clock,
    record: &mut impl FnMut(usize, f64, &mut Pl, &mut Co, &Exchanged) -> Result<(), String>,
) -> Result<(), String> {
    let mut ex = read_all(plant, controller)?;
    record(0, 0.0, plant, controller, &ex)?;
    set_all(plant, controller, &ex)?;
    let mut t = 0.0;
    for k in 0..n {
        let (t_next, dt) = clock.next(k, t, h);
        match order {
            // run_with runs Dependencies itself; Jacobi stands for it here.
            Order::Dependencies | Order::Jacobi => {
                step_both_from(plant, controller, t, dt)?;
                ex = read_all(plant, controller)?;
                // Recorded as read: a get after the sets would refresh the controller's
                // outputs with inputs the plant's u was not computed from.
                record(k + 1, t_next, plant, controller, &ex)?;
                set_all(plant, controller, &ex)?;
            }
            Order::ControllerFirst => {
                controller.do_step(t, dt)?;
                pass_u(plant, controller, &mut ex)?;
                plant.do_step(t, dt)?;
                // Both at t_next, the controller's outputs as read (no input set since).
                record(k + 1, t_next, plant, controller, &ex)?;
                pass_measurements(plant, controller, &mut ex)?;
            }
            Order::PlantFirst => {
                plant.do_step(t, dt)?;
                pass_measurements(plant, controller, &mut ex)?;
                controller.do_step(t, dt)?;
                pass_u(plant, controller, &mut ex)?;
                record(k + 1, t_next, plant, controller, &ex)?;
            }
        }
        t = t_next;
    }
    Ok(())
}

/// How a run differs from the plain loop of [`run`].
#[derive(Default)]
pub struct RunOptions<'a> {
    /// How the communication points are computed.
    pub clock: Clock,
    /// The order of the exchanges and steps (noise is added in [`Order::Dependencies`] only).
    pub order: Order,
    /// Noise added to the measurements the controller is given ([`exchange_measured`]).
    pub noise: Option<&'a mut noise::NoiseSource>,
}

/// [`run`] with the communication points of `options.clock` and its measurement noise.
pub fn run_with<Pl: Slave, Co: Slave>(
    plant: &mut Pl,
    controller: &mut Co,
    h: f64,
    n: usize,
    mut options: RunOptions<'_>,
    mut record: impl FnMut(usize, f64, &mut Pl, &mut Co, &Exchanged) -> Result<(), String>,
) -> Result<(), String> {
    if options.order != Order::Dependencies {
        if options.noise.is_some() {
            return Err(format!(
                "measurement noise needs the order of dependencies, not {:?}",
                options.order
            ));
        }
        return run_reordered(
            plant,
            controller,
            h,
            n,
            options.order,
            options.clock,
            &mut record,
        );
    }
    let mut t = 0.0;
    for k in 0..=n {
        let exchanged = exchange_measured(plant, controller, options.noise.as_deref_mut())?;
        record(k, t, plant, controller, &exchanged)?;
        if k < n {
            let (t_next, dt) = options.clock.next(k, t, h);
            step_both_from(plant, controller, t, dt)?;
            t = t_next;
        }
    }
    Ok(())
}

/// The number of steps of `h` in [0, t_end], after checking both.
pub fn steps(h: f64, t_end: f64) -> Result<usize, String> {
    if !(h > 0.0 && t_end > 0.0 && h.is_finite() && t_end.is_finite()) {
        return Err(format!(
            "need h > 0 and t_end > 0, got h = {h}, t_end = {t_end}"
        ));
    }
    Ok((t_end / h).round() as usize)
}
