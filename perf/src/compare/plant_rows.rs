//! The plant table's Rust-driven rows: (a) the FMU through its C ABI, (a') the plain-Rust plant,
//! (b) the C RODAS4 at -O2 and (b, -O3) at -O3, and (b') the C first-order scheme, driven by
//! the same loop under the recorded thrust. The four RODAS4 steppers take turns chunk by chunk
//! within each round, so that the shared machine's slow phases, which last milliseconds, weigh
//! on all of them alike.

use super::c_plant::first_order_substeps;
use super::harness::{ACCURACY_TARGET, Harness, Thrust};
use super::rows::PlantRow;
use crate::driver::{self, CFirstOrder, CRodas4, FmuPlant, PlantStepper, RustPlant, max_abs_diff};
use crate::ffi::{CPlantLibrary, FmuLibrary};
use fmu_plant::model::Plant;
use lugre_servo::package;
use std::time::Duration;

/// The rows, and the substeps the first-order scheme needed.
pub struct PlantRows {
    pub rows: Vec<PlantRow>,
    pub first_order_substeps: u32,
}

/// The first-order row is timed over the first 3 s and 3 rounds only (its cost per step does
/// not vary, and n ~ 1e4 substeps make a round slow); its error is that of the search's full run.
const FIRST_ORDER_STEPS: usize = 3000;
const FIRST_ORDER_ROUNDS: usize = 3;

/// Steps each RODAS4 stepper takes before the next one's turn: about 0.5 ms of work. The
/// machine's stalls (another guest's time slice) last milliseconds and moved the medians of
/// whole 15 ms runs by up to a fifth, each stepper's on its own; in turns this short they fall
/// on all four. The clock is read twice a chunk, a few ns per 1000 steps.
const CHUNK: usize = 1000;

/// The RODAS4 steppers that take turns.
const RODAS4_STEPPERS: usize = 4;

/// The four RODAS4 steppers of one round, fresh (a new FMU instance, plant and C plants).
struct Steppers<'a> {
    fmu: FmuPlant<'a>,
    rust: RustPlant,
    c: CRodas4<'a>,
    c_o3: CRodas4<'a>,
}

impl<'a> Steppers<'a> {
    /// `cp`: the plant's parameters as the C plant takes them.
    fn new(harness: &'a Harness, fmu_lib: &'a FmuLibrary, cp: &[f64]) -> Result<Self, String> {
        let inst = fmu_lib.instantiate("plant")?;
        inst.initialize(&[], &[])?;
        Ok(Steppers {
            fmu: FmuPlant { inst },
            rust: RustPlant(Plant::new(harness.plant_params, 0.0, 0.0)?),
            c: CRodas4(harness.c_lib.plant(cp)?),
            c_o3: CRodas4(harness.c_lib_o3.plant(cp)?),
        })
    }

    /// Stepper `which` (0 FMU, 1 plain Rust, 2 C at -O2, 3 at -O3) over steps `k0..k0 + us.len()`.
    fn drive(
        &mut self,
        which: usize,
        k0: usize,
        h: f64,
        us: &[f64],
        xs: &mut [f64],
    ) -> Result<Duration, String> {
        match which {
            0 => driver::drive_from(&mut self.fmu, k0, h, us, xs),
            1 => driver::drive_from(&mut self.rust, k0, h, us, xs),
            2 => driver::drive_from(&mut self.c, k0, h, us, xs),
            _ => driver::drive_from(&mut self.c_o3, k0, h, us, xs),
        }
    }
}

/// What one RODAS4 row's rounds measured: ns per doStep of each round, and of each chunk
/// (rounds one after the other, chunks in step order: the same index is the same steps for
/// every row).
#[derive(Default)]
struct Timings {
    rounds: Vec<f64>,
    chunks: Vec<f64>,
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

/// Mean substeps per step of the C RODAS4 (the FMU does not report its own; the plain-Rust run
/// does).
fn c_rodas4_substeps(harness: &Harness, lib: &CPlantLibrary, us: &[f64]) -> Result<f64, String> {
    let h = harness.h;
    let mut p = lib.plant(&driver::c_params(&harness.plant_params))?;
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

/// Finds the first-order scheme's substeps, then times the steppers round by round: in each
/// round the four RODAS4 steppers, fresh, take turns every [`CHUNK`] steps (the order rotating
/// from chunk to chunk, so none always follows the same one), then the first-order scheme runs
/// in the first rounds.
pub fn measure(harness: &Harness, thrust: &Thrust) -> Result<PlantRows, String> {
    let (h, us, x_ref) = (harness.h, &thrust.us[..], &thrust.x_ref[..]);
    let cp = driver::c_params(&harness.plant_params);
    let (n_first, err_first) =
        first_order_substeps(&harness.c_lib, &cp, h, us, x_ref, ACCURACY_TARGET)?;
    eprintln!("bench-compare: the first-order scheme needs {n_first} substeps per 1 ms step");
    let fmu_lib = FmuLibrary::load(&harness.fmu_dir.join(package::PLANT.archive_name()))?;
    let n = us.len();
    let n_chunks = n.div_ceil(CHUNK);
    let mut timings: [Timings; RODAS4_STEPPERS] = Default::default();
    for t in &mut timings {
        t.rounds.reserve(harness.repeats);
        t.chunks.reserve(harness.repeats * n_chunks);
    }
    let mut first_order = Vec::new();
    let mut errs = [0.0, 0.0, 0.0, 0.0, err_first];
    let mut xs: [Vec<f64>; RODAS4_STEPPERS] = std::array::from_fn(|_| vec![0.0; n]);
    let first_order_steps = n.min(FIRST_ORDER_STEPS);
    eprintln!(
        "bench-compare: timing the plant steppers ({} rounds, turns of {CHUNK} steps)",
        harness.repeats
    );
    for round in 0..harness.repeats {
        let mut steppers = Steppers::new(harness, &fmu_lib, &cp)?;
        let mut elapsed = [Duration::ZERO; RODAS4_STEPPERS];
        for (j, k0) in (0..n).step_by(CHUNK).enumerate() {
            let k1 = (k0 + CHUNK).min(n);
            for turn in 0..RODAS4_STEPPERS {
                let which = (turn + j + round) % RODAS4_STEPPERS;
                let d = steppers.drive(which, k0, h, &us[k0..k1], &mut xs[which][k0..k1])?;
                elapsed[which] += d;
                timings[which]
                    .chunks
                    .push(d.as_nanos() as f64 / (k1 - k0) as f64);
            }
        }
        for (t, e) in timings.iter_mut().zip(elapsed) {
            t.rounds.push(e.as_nanos() as f64 / n as f64);
        }
        if round == 0 {
            for (err, x) in errs.iter_mut().zip(&xs) {
                *err = max_abs_diff(x, x_ref);
            }
        }
        if round < FIRST_ORDER_ROUNDS {
            let make = || {
                Ok(CFirstOrder {
                    plant: harness.c_lib.plant(&cp)?,
                    n: n_first,
                })
            };
            let m = first_order_steps;
            first_order.push(time_stepper(make, h, &us[..m], &mut xs[0][..m])?);
        }
    }
    let c_substeps = c_rodas4_substeps(harness, &harness.c_lib, us)?;
    let c_o3_substeps = c_rodas4_substeps(harness, &harness.c_lib_o3, us)?;
    let names = [
        "(a) LuGreMover.fmu, C ABI (dlopen)".to_owned(),
        "(a') same plant, plain Rust (no FMI layer)".to_owned(),
        "(b) C RODAS4, same scheme (cc -O2)".to_owned(),
        "(b, -O3) the same C, cc -O3".to_owned(),
        format!("(b') C first-order scheme, {n_first} substeps (timed over 3 s)"),
    ];
    let substeps = [
        thrust.rust_substeps,
        thrust.rust_substeps,
        c_substeps,
        c_o3_substeps,
        f64::from(n_first),
    ];
    let [fmu, rust, c, c_o3] = timings;
    let samples = [
        (fmu.rounds, fmu.chunks),
        (rust.rounds, rust.chunks),
        (c.rounds, c.chunks),
        (c_o3.rounds, c_o3.chunks),
        (first_order, Vec::new()),
    ];
    let rows = names
        .into_iter()
        .zip(samples)
        .zip(errs.into_iter().zip(substeps))
        .map(
            |((name, (mut rounds, chunks)), (max_err, substeps))| PlantRow {
                name,
                ns_per_step: driver::median(&mut rounds),
                ns_min: rounds.first().copied().unwrap_or(f64::NAN),
                chunks,
                max_err,
                substeps: Some(substeps),
            },
        )
        .collect();
    Ok(PlantRows {
        rows,
        first_order_substeps: n_first,
    })
}
