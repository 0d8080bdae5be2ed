//! The plant table's Rust-driven rows: (a) the FMU through its C ABI, (a') the plain-Rust plant,
//! (b) the C RODAS4 and (b') the C first-order scheme, timed in interleaved rounds by the same
//! driver loop under the recorded thrust.

use super::c_plant::first_order_substeps;
use super::harness::{ACCURACY_TARGET, Harness, Thrust};
use super::rows::PlantRow;
use crate::driver::{self, CFirstOrder, CRodas4, FmuPlant, PlantStepper, RustPlant, max_abs_diff};
use crate::ffi::FmuLibrary;
use fmu_plant::model::Plant;
use lugre_servo::package;

/// The rows, and the substeps the first-order scheme needed.
pub struct PlantRows {
    pub rows: Vec<PlantRow>,
    pub first_order_substeps: u32,
}

/// The first-order row is timed over the first 3 s and 3 rounds only (its cost per step does
/// not vary, and n ~ 1e4 substeps make a round slow); its error is that of the search's full run.
const FIRST_ORDER_STEPS: usize = 3000;
const FIRST_ORDER_ROUNDS: usize = 3;

/// The Rust-driven implementations, in the table's order.
#[derive(Clone, Copy)]
enum Stepper {
    Fmu,
    PlainRust,
    CRodas4,
    CFirstOrder(u32),
}

/// Makes a fresh `make()` stepper and drives it over `us`; ns per doStep.
fn time_stepper<S: PlantStepper>(
    make: impl FnOnce() -> Result<S, String>,
    h: f64,
    us: &[f64],
    xs: &mut [f64],
) -> Result<f64, String> {
    let mut s = make()?;
    let elapsed = driver::drive(&mut s, h, us, xs)?;
    Ok(elapsed.as_nanos() as f64 / us.len() as f64)
}

/// One timed run of `stepper` over `us`, x(t_{k+1}) into `xs`; ns per doStep.
fn time_once(
    stepper: Stepper,
    harness: &Harness,
    fmu_lib: &FmuLibrary,
    us: &[f64],
    xs: &mut [f64],
) -> Result<f64, String> {
    let (h, cp) = (harness.h, driver::c_params(&harness.plant_params));
    let c_lib = &harness.c_lib;
    match stepper {
        Stepper::Fmu => time_stepper(
            || {
                let inst = fmu_lib.instantiate("plant")?;
                inst.initialize(&[], &[])?;
                Ok(FmuPlant { inst })
            },
            h,
            us,
            xs,
        ),
        Stepper::PlainRust => time_stepper(
            || Ok(RustPlant(Plant::new(harness.plant_params, 0.0, 0.0)?)),
            h,
            us,
            xs,
        ),
        Stepper::CRodas4 => time_stepper(|| Ok(CRodas4(c_lib.plant(&cp)?)), h, us, xs),
        Stepper::CFirstOrder(n) => time_stepper(
            || {
                Ok(CFirstOrder {
                    plant: c_lib.plant(&cp)?,
                    n,
                })
            },
            h,
            us,
            xs,
        ),
    }
}

/// Mean substeps per step of the C RODAS4 (the FMU does not report its own; the plain-Rust run
/// does).
fn c_rodas4_substeps(harness: &Harness, us: &[f64]) -> Result<f64, String> {
    let h = harness.h;
    let mut p = harness
        .c_lib
        .plant(&driver::c_params(&harness.plant_params))?;
    let mut total = 0u64;
    for (k, &u) in us.iter().enumerate() {
        let t = k as f64 * h;
        let n = p
            .step_rodas4(t, (k + 1) as f64 * h - t, u)
            .map_err(|rc| format!("C RODAS4: code {rc}"))?;
        total += u64::from(n);
    }
    Ok(total as f64 / us.len() as f64)
}

/// Finds the first-order scheme's substeps, then times the four steppers round by round (each
/// round all of them in turn, so that a disturbance of the machine hits them alike).
pub fn measure(harness: &Harness, thrust: &Thrust) -> Result<PlantRows, String> {
    let (h, us, x_ref) = (harness.h, &thrust.us[..], &thrust.x_ref[..]);
    let cp = driver::c_params(&harness.plant_params);
    let (n_first, err_first) =
        first_order_substeps(&harness.c_lib, &cp, h, us, x_ref, ACCURACY_TARGET)?;
    eprintln!("bench-compare: the first-order scheme needs {n_first} substeps per 1 ms step");
    let fmu_lib = FmuLibrary::load(&harness.fmu_dir.join(package::PLANT.archive_name()))?;
    let steppers = [
        Stepper::Fmu,
        Stepper::PlainRust,
        Stepper::CRodas4,
        Stepper::CFirstOrder(n_first),
    ];
    let mut samples: [Vec<f64>; 4] = Default::default();
    let mut errs = [0.0, 0.0, 0.0, err_first];
    let mut xs = vec![0.0; us.len()];
    let first_order_steps = us.len().min(FIRST_ORDER_STEPS);
    eprintln!(
        "bench-compare: timing the plant steppers ({} rounds)",
        harness.repeats
    );
    for round in 0..harness.repeats {
        for (i, &stepper) in steppers.iter().enumerate() {
            let per_step = match stepper {
                Stepper::CFirstOrder(_) if round >= FIRST_ORDER_ROUNDS => continue,
                Stepper::CFirstOrder(_) => {
                    let n = first_order_steps;
                    time_once(stepper, harness, &fmu_lib, &us[..n], &mut xs[..n])?
                }
                _ => {
                    let per_step = time_once(stepper, harness, &fmu_lib, us, &mut xs)?;
                    if round == 0 {
                        errs[i] = max_abs_diff(&xs, x_ref);
                    }
                    per_step
                }
            };
            samples[i].push(per_step);
        }
    }
    let c_substeps = c_rodas4_substeps(harness, us)?;
    let names = [
        "(a) LuGreMover.fmu, C ABI (dlopen)".to_owned(),
        "(a') same plant, plain Rust (no FMI layer)".to_owned(),
        "(b) C RODAS4, same scheme (cc -O2)".to_owned(),
        format!("(b') C first-order scheme, {n_first} substeps (timed over 3 s)"),
    ];
    let substeps = [
        thrust.rust_substeps,
        thrust.rust_substeps,
        c_substeps,
        f64::from(n_first),
    ];
    let rows = names
        .into_iter()
        .zip(samples.iter_mut())
        .zip(errs.into_iter().zip(substeps))
        .map(|((name, samples), (max_err, substeps))| PlantRow {
            name,
            ns_per_step: driver::median(samples),
            ns_min: samples.first().copied().unwrap_or(f64::NAN),
            max_err,
            substeps: Some(substeps),
        })
        .collect();
    Ok(PlantRows {
        rows,
        first_order_substeps: n_first,
    })
}
