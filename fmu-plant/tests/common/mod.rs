//! Shared by the plant's integration tests: open-loop force profiles and an independent
//! reference (explicit DOPRI5 at tight tolerance) stepped exactly like the plant.
#![allow(dead_code)]

use fmu_plant::load::LoadSchedule;
use fmu_plant::model::{MoverDynamics, Plant, PlantParams};
use nalgebra::Vector3;
use ode::Stats;

/// An open-loop thrust profile u(t), sampled at communication points and held.
#[derive(Clone, Copy)]
pub struct Profile {
    pub name: &'static str,
    pub u: fn(f64) -> f64,
    pub load: LoadSchedule,
    pub t_end: f64,
}

/// Reference tolerances: z is on the 1e-5 m scale, so its atol is 1e-17 (relative 1e-12).
pub const REF_RTOL: f64 = 1e-12;
pub const REF_ATOL: [f64; 3] = [1e-13, 1e-13, 1e-18];

/// Communication point k of step h (computed, not accumulated, so both runs agree exactly).
pub fn comm_time(k: usize, h: f64) -> f64 {
    k as f64 * h
}

/// States [x, v, z] at every communication point, from the plant.
pub fn run_plant(params: PlantParams, p: &Profile, h: f64) -> (Vec<[f64; 3]>, Stats, u32) {
    let params = PlantParams {
        load: p.load,
        ..params
    };
    let plant = Plant::new(params, 0.0, 0.0).expect("valid parameters");
    step_through(plant, p, h)
}

/// Steps `plant` through the profile `p` at communication step h: the states [x, v, z] at
/// every communication point, the integrator's work, and the most substeps in one step.
pub fn step_through(mut plant: Plant, p: &Profile, h: f64) -> (Vec<[f64; 3]>, Stats, u32) {
    let n = (p.t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    out.push(plant.state());
    let mut stats = Stats::default();
    let mut max_per_step = 0;
    for k in 0..n {
        let (t0, t1) = (comm_time(k, h), comm_time(k + 1, h));
        let r = plant
            .step(t0, t1 - t0, (p.u)(t0), 0.0)
            .unwrap_or_else(|e| panic!("{} h = {h}: {e}", p.name));
        stats.accumulate(&r.stats);
        max_per_step = max_per_step.max(r.substeps());
        out.push(plant.state());
    }
    (out, stats, max_per_step)
}

/// The same experiment with DOPRI5: split at communication points and load-step times.
pub fn run_reference(params: PlantParams, p: &Profile, h: f64) -> Vec<[f64; 3]> {
    run_reference_with(params, p, h, REF_RTOL, REF_ATOL)
}

/// `run_reference` with other tolerances.
pub fn run_reference_with(
    params: PlantParams,
    p: &Profile,
    h: f64,
    rtol: f64,
    atol: [f64; 3],
) -> Vec<[f64; 3]> {
    let params = PlantParams {
        load: p.load,
        ..params
    };
    let plant = Plant::new(params, 0.0, 0.0).expect("valid parameters");
    let n = (p.t_end / h).round() as usize;
    let mut y = Vector3::new(params.x0, params.v0, params.z0);
    let mut out = Vec::with_capacity(n + 1);
    out.push([y[0], y[1], y[2]]);
    for k in 0..n {
        let (t0, t1) = (comm_time(k, h), comm_time(k + 1, h));
        let u = (p.u)(t0);
        let mut s = t0;
        loop {
            let e = params.load.next_event(s, t1).unwrap_or(t1);
            let sys: MoverDynamics = plant.dynamics(s, u, 0.0);
            ode::dopri5::dopri5(&sys, s, e, &mut y, rtol, &atol, 100_000_000)
                .unwrap_or_else(|err| panic!("reference {} at t = {s}: {err}", p.name));
            if e == t1 {
                break;
            }
            s = e;
        }
        out.push([y[0], y[1], y[2]]);
    }
    out
}

/// Largest |x - x_ref| and |v - v_ref| over all communication points.
pub fn max_errors(a: &[[f64; 3]], b: &[[f64; 3]]) -> (f64, f64) {
    a.iter().zip(b).fold((0.0, 0.0), |(ex, ev), (p, q)| {
        (ex.max((p[0] - q[0]).abs()), ev.max((p[1] - q[1]).abs()))
    })
}

fn stick(t: f64) -> f64 {
    0.9 * (2.0 * std::f64::consts::PI * 0.5 * t).sin()
}
fn ramp(t: f64) -> f64 {
    0.1 * t
}
fn reversal(t: f64) -> f64 {
    2.0 * (2.0 * std::f64::consts::PI * 0.25 * t).sin()
}
fn reversal_strong(t: f64) -> f64 {
    5.0 * (2.0 * std::f64::consts::PI * 0.25 * t).sin()
}
/// Pushes, then brakes hard: the force reverses while the mover still slides.
fn push_brake(t: f64) -> f64 {
    let tc = t % 4.0;
    if tc < 1.0 {
        3.0
    } else if tc < 1.6 {
        -3.0
    } else {
        0.3
    }
}

fn ramp_fast(t: f64) -> f64 {
    0.5 * t
}
fn reversal_short(t: f64) -> f64 {
    3.0 * (2.0 * std::f64::consts::PI * 0.5 * t).sin()
}
fn reversal_strong_short(t: f64) -> f64 {
    5.0 * (2.0 * std::f64::consts::PI * 0.5 * t).sin()
}
fn push_brake_short(t: f64) -> f64 {
    let tc = t % 1.0;
    if tc < 0.3 {
        3.0
    } else if tc < 0.5 {
        -3.0
    } else {
        0.3
    }
}

/// Short versions for debug-mode runs: a few seconds, the load steps at 1 s and 2 s.
pub fn short_profiles() -> Vec<Profile> {
    let load = short_load();
    vec![
        Profile {
            name: "stick 0.9 sin(pi t)",
            u: stick,
            load,
            t_end: 3.0,
        },
        Profile {
            name: "ramp 0.1 t (loaded: presliding)",
            u: ramp,
            load,
            t_end: 3.0,
        },
        Profile {
            name: "ramp 0.5 t (no load: break-away)",
            u: ramp_fast,
            load: LoadSchedule::NONE,
            t_end: 4.0,
        },
        Profile {
            name: "reversal 3 sin(pi t)",
            u: reversal_short,
            load,
            t_end: 3.0,
        },
        Profile {
            name: "reversal 5 sin(pi t)",
            u: reversal_strong_short,
            load,
            t_end: 3.0,
        },
        Profile {
            name: "push-brake 3/-3/0.3 (1 s)",
            u: push_brake_short,
            load,
            t_end: 3.0,
        },
    ]
}

/// The paper's load schedule compressed to a short span (steps at 1 s and 2 s), for debug runs.
pub fn short_load() -> LoadSchedule {
    let mut l = LoadSchedule::default();
    l.steps[0].time = 1.0;
    l.steps[1].time = 2.0;
    l
}

/// The full 30 s scenarios with the paper's load steps at 10 s and 20 s.
pub fn full_profiles() -> Vec<Profile> {
    let load = LoadSchedule::default();
    vec![
        Profile {
            name: "stick 0.9 sin(pi t)",
            u: stick,
            load,
            t_end: 30.0,
        },
        Profile {
            name: "ramp 0.1 t (loaded: presliding)",
            u: ramp,
            load,
            t_end: 30.0,
        },
        Profile {
            name: "ramp 0.1 t (no load: break-away)",
            u: ramp,
            load: LoadSchedule::NONE,
            t_end: 20.0,
        },
        Profile {
            name: "reversal 2 sin(pi t / 2)",
            u: reversal,
            load,
            t_end: 30.0,
        },
        Profile {
            name: "reversal 5 sin(pi t / 2)",
            u: reversal_strong,
            load,
            t_end: 30.0,
        },
        Profile {
            name: "push-brake 3/-3/0.3",
            u: push_brake,
            load,
            t_end: 30.0,
        },
    ]
}
