//! One open-loop driver for every plant implementation (the thrust recorded from the closed loop
//! applied step by step), the tight reference that their accuracy is measured against, and the
//! statistics the tables use.

use crate::ffi::{CPlant, FmuInstance};
use fmu_plant::model::{MoverDynamics, Plant, PlantParams};
use fmu_plant::variables::PlantVar;
use nalgebra::SVector;
use std::time::{Duration, Instant};

/// A plant behind a doStep-like call: set u, step [t, t + h], read x and v.
pub trait PlantStepper {
    fn step(&mut self, t: f64, h: f64, u: f64) -> Result<[f64; 2], String>;
}

/// The packaged LuGreMover FMU through its C ABI: fmi2SetReal(u), fmi2DoStep,
/// fmi2GetReal(x, v): what a master does at every communication point.
pub struct FmuPlant<'a> {
    pub inst: FmuInstance<'a>,
}

const U_VR: [u32; 1] = [PlantVar::U.vr()];
const XV_VR: [u32; 2] = [PlantVar::X.vr(), PlantVar::Vel.vr()];

impl PlantStepper for FmuPlant<'_> {
    #[inline]
    fn step(&mut self, t: f64, h: f64, u: f64) -> Result<[f64; 2], String> {
        let ok = fmi_sys::fmi2::fmi2Status_fmi2OK;
        let mut xv = [0.0; 2];
        if self.inst.raw_set_real(&U_VR, &[u]) != ok
            || self.inst.raw_do_step(t, h) != ok
            || self.inst.raw_get_real(&XV_VR, &mut xv) != ok
        {
            return Err(format!("LuGreMover FMU failed at t = {t}"));
        }
        Ok(xv)
    }
}

/// The same plant in plain Rust (no FMI layer): `fmu_plant::model::Plant::step`.
pub struct RustPlant(pub Plant);

impl PlantStepper for RustPlant {
    #[inline]
    fn step(&mut self, t: f64, h: f64, u: f64) -> Result<[f64; 2], String> {
        self.0.step(t, h, u, 0.0).map_err(|e| e.to_string())?;
        let y = self.0.state();
        Ok([y[0], y[1]])
    }
}

/// The hand-written C RODAS4 of perf/c/lugre_plant.c.
pub struct CRodas4<'a>(pub CPlant<'a>);

impl PlantStepper for CRodas4<'_> {
    #[inline]
    fn step(&mut self, t: f64, h: f64, u: f64) -> Result<[f64; 2], String> {
        self.0
            .step_rodas4(t, h, u)
            .map_err(|rc| format!("C RODAS4 failed at t = {t} (code {rc})"))?;
        let y = self.0.state();
        Ok([y[0], y[1]])
    }
}

/// The C first-order scheme with `n` equal substeps per step: the bristle state by its exact
/// exponential update for frozen v, then a semi-implicit update of v (viscous term implicit)
/// and x (with the new v).
pub struct CFirstOrder<'a> {
    pub plant: CPlant<'a>,
    pub n: u32,
}

impl PlantStepper for CFirstOrder<'_> {
    #[inline]
    fn step(&mut self, t: f64, h: f64, u: f64) -> Result<[f64; 2], String> {
        self.plant
            .step_first_order(t, h, u, self.n)
            .map_err(|rc| format!("C first-order scheme failed at t = {t} (code {rc})"))?;
        let y = self.plant.state();
        Ok([y[0], y[1]])
    }
}

/// Steps `plant` from t = 0 with `us[k]` held over [k h, (k + 1) h], writing x(t_{k+1}) into
/// `xs[k]`; returns the wall time of the loop. No allocation inside.
pub fn drive<S: PlantStepper>(
    plant: &mut S,
    h: f64,
    us: &[f64],
    xs: &mut [f64],
) -> Result<Duration, String> {
    drive_from(plant, 0, h, us, xs)
}

/// [`drive`] from step `k0` (t = k0 h) on: `us[k]` held over [(k0 + k) h, (k0 + k + 1) h],
/// x(t_{k0+k+1}) into `xs[k]`, so that a run can be timed in pieces and the times add up to
/// those of one loop. Never inlined, so that a profiler can collect this function alone
/// (callgrind's --toggle-collect).
#[inline(never)]
pub fn drive_from<S: PlantStepper>(
    plant: &mut S,
    k0: usize,
    h: f64,
    us: &[f64],
    xs: &mut [f64],
) -> Result<Duration, String> {
    let start = Instant::now();
    for (k, (&u, x)) in (k0..).zip(us.iter().zip(xs.iter_mut())) {
        let t = k as f64 * h;
        let dt = (k + 1) as f64 * h - t;
        *x = plant.step(t, dt, u)?[0];
    }
    Ok(start.elapsed())
}

/// The plant parameters as the array lp_new takes (order of lugre_plant.c's enum).
pub fn c_params(p: &PlantParams) -> [f64; 16] {
    let l = &p.lugre;
    let [s1, s2] = p.load.steps;
    [
        l.sigma0,
        l.sigma1,
        l.sigma2,
        l.fc,
        l.fs,
        l.vs,
        p.m0,
        s1.time,
        s1.mass,
        s2.time,
        s2.mass,
        p.x0,
        p.v0,
        p.z0,
        p.rtol,
        f64::from(p.max_substeps),
    ]
}

/// The open-loop plant under `us` (held over each step) integrated tightly by the project's
/// independent explicit reference (DOPRI5, rtol 1e-12), split at load steps, the displacement
/// integrated within each step as the FMU does; x(t_{k+1}) for each k.
pub fn tight_plant_reference(params: &PlantParams, h: f64, us: &[f64]) -> Result<Vec<f64>, String> {
    let plant = Plant::new(*params, 0.0, 0.0)?;
    let rtol = 1e-12;
    let z_scale = params.lugre.fs / params.lugre.sigma0;
    let atol = [rtol * 1e-2, rtol * 1e-2, rtol * z_scale];
    let mut y = SVector::<f64, 3>::from(plant.state());
    let mut xs = Vec::with_capacity(us.len());
    for (k, &u) in us.iter().enumerate() {
        let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
        let x_start = y[0];
        y[0] = 0.0;
        let mut a = t0;
        while a < t1 {
            let b = params.load.next_event(a, t1).unwrap_or(t1);
            let sys: MoverDynamics = plant.dynamics(a, u, 0.0);
            ode::dopri5::dopri5(&sys, a, b, &mut y, rtol, &atol, 10_000_000)
                .map_err(|e| format!("reference at t = {a}: {e}"))?;
            a = b;
        }
        y[0] += x_start;
        xs.push(y[0]);
    }
    Ok(xs)
}

/// max_k |a_k - b_k|.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// The lower quartile, median and upper quartile of `xs` (sorted in place; NaN if empty), the
/// quartiles by linear interpolation between order statistics (the "type 7" rule of R and
/// numpy), the median [`median`] itself: type 7 gives the same value, and one rule for it
/// keeps the two from differing in the last bit.
pub fn quartiles(xs: &mut [f64]) -> [f64; 3] {
    let mid = median(xs);
    if xs.is_empty() {
        return [f64::NAN; 3];
    }
    let q = |p: f64| {
        let r = p * (xs.len() - 1) as f64;
        let (lo, hi) = (r.floor() as usize, r.ceil() as usize);
        xs[lo] + (r - lo as f64) * (xs[hi] - xs[lo])
    };
    [q(0.25), mid, q(0.75)]
}

/// The median of `xs` (sorted in place).
pub fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

/// Which plant `lugre-perf drive-plant` steps.
pub enum Profiled {
    /// The packaged FMU through its C ABI.
    Fmu,
    /// The same plant in plain Rust.
    Rust,
    /// The hand-written C RODAS4, from the library built at this path.
    C(std::path::PathBuf),
}

/// `lugre-perf drive-plant`: one plant implementation stepped over case V's thrust at h = 1 ms
/// for `seconds`; the report says ns per doStep (under a profiler, the instruction counts are
/// the figure).
pub fn drive_for_profile(implementation: Profiled, seconds: f64) -> Result<String, String> {
    let h = 1e-3;
    let us: Vec<f64> = crate::plain_loop::plain_loop(
        fmu_controller::params::ControlCase::MassEstimator,
        h,
        seconds,
    )?
    .iter()
    .map(|s| s.u)
    .collect();
    let mut xs = vec![0.0; us.len()];
    let elapsed = match implementation {
        Profiled::Fmu => {
            let dir = lugre_servo::package::default_fmu_dir();
            lugre_servo::package::package_all(&dir)?;
            let lib = crate::ffi::FmuLibrary::load(
                &dir.join(lugre_servo::package::PLANT.archive_name()),
            )?;
            let inst = lib.instantiate("plant")?;
            inst.initialize(&[], &[])?;
            drive(&mut FmuPlant { inst }, h, &us, &mut xs)?
        }
        Profiled::Rust => {
            let plant = Plant::new(PlantParams::default(), 0.0, 0.0)?;
            drive(&mut RustPlant(plant), h, &us, &mut xs)?
        }
        Profiled::C(path) => {
            let lib = crate::ffi::CPlantLibrary::load(&path)?;
            // The mapping stays valid; one library file per run would pile up.
            let _ = std::fs::remove_file(&path);
            let plant = lib.plant(&c_params(&PlantParams::default()))?;
            drive(&mut CRodas4(plant), h, &us, &mut xs)?
        }
    };
    Ok(format!(
        "{} doSteps, {:.1} ns each, x(end) = {:e}\n",
        us.len(),
        elapsed.as_nanos() as f64 / us.len() as f64,
        xs.last().copied().unwrap_or(f64::NAN)
    ))
}
