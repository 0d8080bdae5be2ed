//! fmi2DoStep of both packaged FMUs through their C ABI (the .so extracted from the .fmu archive
//! and dlopen'ed), at h = 1e-4, 1e-3 and 1e-2 s, in the stick, slip and reversal phases of the
//! paper's loop (perf/src/phases.rs): both FMUs on case I, the controller on case V too; in the
//! default error-controlled mode and in fixed-cost mode (`solver` = fixed, `fixed_substeps` = 2),
//! whose cost must not depend on the phase.
//!
//! Each sample restores an FMU state saved just before a step of that phase on the real
//! trajectory (fmi2SetFMUstate, not timed), then times that one fmi2DoStep. The states are up to
//! 64 steps spread over the phase's occurrences, taken in turn, so the figure is the mean cost
//! of a doStep in that phase with the integrator's carried step size as the run had it. The cost
//! of reading the clock around each call is measured at start-up and subtracted.

use criterion::{Criterion, criterion_group, criterion_main};
use fmu_controller::params::ControlCase;
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::variables::PlantVar as P;
use lugre_perf::accuracy::Mode;
use lugre_perf::ffi::{FmuInstance, FmuState};
use lugre_perf::phases::{self, Phase};
use lugre_perf::plain_loop::LoopStep;
use lugre_perf::scenario;
use lugre_servo::package;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Snapshots per phase.
const PER_PHASE: usize = 64;

/// The cost of one `Instant::now()` pair, the least of a few estimates.
fn timer_overhead() -> Duration {
    (0..5)
        .map(|_| {
            let n = 100_000u32;
            let start = Instant::now();
            let mut acc = Duration::ZERO;
            for _ in 0..n {
                let t0 = Instant::now();
                acc += black_box(t0).elapsed();
            }
            black_box(acc);
            start.elapsed() / n
        })
        .min()
        .unwrap_or_default()
}

/// One saved step: its FMU state, the time and the inputs to set.
struct Saved {
    state: FmuState,
    t: f64,
    dt: f64,
    inputs: [f64; 3],
}

/// Steps `inst` through the trajectory (setting `vrs` from `input(k)` before each step) and
/// saves the state before the picked steps of each phase.
fn snapshots(
    inst: &FmuInstance<'_>,
    vrs: &[u32],
    traj: &[(LoopStep, Phase)],
    h: f64,
    input: impl Fn(usize) -> [f64; 3],
) -> [Vec<Saved>; 3] {
    let picks: Vec<Vec<usize>> = Phase::ALL
        .iter()
        .map(|&p| phases::pick(traj, p, PER_PHASE))
        .collect();
    let last = picks.iter().flatten().copied().max().unwrap_or(0);
    let mut saved: [Vec<Saved>; 3] = Default::default();
    let ok = fmi_sys::fmi2::fmi2Status_fmi2OK;
    for k in 0..=last {
        let t = k as f64 * h;
        let dt = (k + 1) as f64 * h - t;
        let inputs = input(k);
        assert_eq!(
            inst.raw_set_real(vrs, &inputs[..vrs.len()]),
            ok,
            "set inputs"
        );
        for (i, p) in picks.iter().enumerate() {
            if p.binary_search(&k).is_ok() {
                let state = inst.get_state().expect("fmi2GetFMUstate");
                saved[i].push(Saved {
                    state,
                    t,
                    dt,
                    inputs,
                });
            }
        }
        assert_eq!(inst.raw_do_step(t, dt), ok, "doStep at t = {t}");
    }
    saved
}

fn bench_fmu(
    c: &mut Criterion,
    group: &str,
    inst: &FmuInstance<'_>,
    vrs: &[u32],
    saved: &[Vec<Saved>; 3],
    overhead: Duration,
) {
    let mut g = c.benchmark_group(group);
    g.sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_millis(1500));
    for (phase, states) in Phase::ALL.iter().zip(saved) {
        if states.is_empty() {
            eprintln!("{group}: no {} step on this trajectory", phase.name());
            continue;
        }
        g.bench_function(phase.name(), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for i in 0..iters as usize {
                    let s = &states[i % states.len()];
                    inst.set_state(&s.state);
                    inst.raw_set_real(vrs, &s.inputs[..vrs.len()]);
                    let t0 = Instant::now();
                    black_box(inst.raw_do_step(s.t, s.dt));
                    total += t0.elapsed();
                }
                total.saturating_sub(overhead * iters as u32)
            })
        });
    }
    g.finish();
}

fn do_step(c: &mut Criterion) {
    let dir = package::target_dir()
        .expect("the workspace")
        .join("fmu-bench");
    package::package_all(&dir).expect("packaging the FMUs");
    let (plant_lib, ctrl_lib) = scenario::load_raw(&dir).expect("loading the FMUs");
    let overhead = timer_overhead();
    eprintln!(
        "clock read around each doStep: {} ns, subtracted",
        overhead.as_nanos()
    );
    // Case I (PID, no friction compensation) sticks at every reversal of the reference, so its
    // loop has all three phases; case V, the adaptive controller, never sticks for a whole step,
    // and its controller is the costliest: both FMUs on case I, the controller on case V too.
    for mode in [Mode::Adaptive, Mode::Fixed(2)] {
        let (plant_mode, ctrl_mode) = mode.integers();
        let tag = match mode {
            Mode::Adaptive => String::new(),
            Mode::Fixed(n) => format!("/fixed_N={n}"),
        };
        for h in [1e-4, 1e-3, 1e-2] {
            for (case, with_plant) in [
                (ControlCase::Pid, true),
                (ControlCase::MassEstimator, false),
            ] {
                // The phases of the default loop: the same trajectory in both modes.
                let traj = phases::trajectory(case, h, 30.0).expect("plain-Rust loop");
                let count = |p| traj.iter().filter(|(_, q)| *q == p).count();
                let name = case.roman();
                eprintln!(
                    "case {name}, h = {h:e}: {} steps, stick {}, slip {}, reversal {}",
                    traj.len(),
                    count(Phase::Stick),
                    count(Phase::Slip),
                    count(Phase::Reversal)
                );
                if with_plant {
                    let plant = plant_lib.instantiate("plant").expect("instantiate");
                    plant.initialize(&[], &plant_mode).expect("initialize");
                    let pv = [P::U.vr()];
                    let saved = snapshots(&plant, &pv, &traj, h, |k| [traj[k].0.u, 0.0, 0.0]);
                    let group = format!("plant_doStep{tag}/case_{name}/h={h:e}");
                    bench_fmu(c, &group, &plant, &pv, &saved, overhead);
                    for s in saved {
                        plant.free_states(s.into_iter().map(|x| x.state).collect());
                    }
                }
                let ctrl = ctrl_lib.instantiate("controller").expect("instantiate");
                let mut integers = ctrl_mode.clone();
                integers.extend(scenario::controller_integers(case));
                ctrl.initialize(&[], &integers).expect("initialize");
                let cv = [C::X.vr(), C::Vel.vr(), C::A.vr()];
                let saved = snapshots(&ctrl, &cv, &traj, h, |k| {
                    let i = traj[k].0.inputs;
                    [i.x, i.v, i.a]
                });
                let group = format!("controller_doStep{tag}/case_{name}/h={h:e}");
                bench_fmu(c, &group, &ctrl, &cv, &saved, overhead);
                for s in saved {
                    ctrl.free_states(s.into_iter().map(|x| x.state).collect());
                }
            }
        }
    }
}

criterion_group!(benches, do_step);
criterion_main!(benches);
