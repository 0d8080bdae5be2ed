//! Tolerance tuning harness (ignored): runs every profile at h = 1e-4, 1e-3, 1e-2 for a list of
//! tolerance settings and prints the worst x / v deviation from the reference and the work.
//!
//! ```text
//! CONFIGS="1e-7:1e-2:1e-2:1.5e-4;1e-6:1e-2:1e-2:1.5e-5" \
//!   cargo test --release -p fmu-plant --test tuning -- --ignored --nocapture
//! ```
//! Each config is rtol:x_scale:v_scale:z_scale, atol_i = rtol * scale_i.

mod common;

use common::*;
use fmu_plant::model::{Plant, PlantParams};
use ode::{Stats, Tolerance};
use std::time::Instant;

fn run_with(p: &Profile, h: f64, tol: Tolerance<3>) -> (Vec<[f64; 3]>, Stats) {
    let params = PlantParams {
        load: p.load,
        ..PlantParams::default()
    };
    let plant = Plant::new(params, 0.0, 0.0).unwrap().with_tolerance(tol);
    let (out, stats, _) = step_through(plant, p, h);
    (out, stats)
}

#[test]
#[ignore = "tuning harness, see the module doc"]
fn tolerance_grid() {
    let configs: Vec<[f64; 4]> = std::env::var("CONFIGS")
        .unwrap_or_else(|_| "1e-7:1e-2:1e-2:1.5e-4".into())
        .split(';')
        .map(|c| {
            let v: Vec<f64> = c.split(':').map(|s| s.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    let hs = [1e-4, 1e-3, 1e-2];
    let profiles = full_profiles();
    let refs: Vec<Vec<_>> = profiles
        .iter()
        .map(|p| {
            hs.iter()
                .map(|&h| run_reference(PlantParams::default(), p, h))
                .collect()
        })
        .collect();
    for c in configs {
        let tol = Tolerance {
            rtol: c[0],
            atol: [c[0] * c[1], c[0] * c[2], c[0] * c[3]],
        };
        println!(
            "rtol = {:e}, scales x {:e}, v {:e}, z {:e}",
            c[0], c[1], c[2], c[3]
        );
        for (hi, &h) in hs.iter().enumerate() {
            let (mut ex, mut ev, mut steps, mut secs) = (0.0f64, 0.0f64, 0.0, 0.0);
            for (pi, p) in profiles.iter().enumerate() {
                let n = (p.t_end / h).round();
                let start = Instant::now();
                let (a, st) = run_with(p, h, tol);
                secs += start.elapsed().as_secs_f64() / n / profiles.len() as f64;
                let (x, v) = max_errors(&a, &refs[pi][hi]);
                ex = ex.max(x);
                ev = ev.max(v);
                steps += st.steps() as f64 / n / profiles.len() as f64;
            }
            println!(
                "  h = {h:e}: worst x err {ex:.2e}, v err {ev:.2e}; mean steps per comm. step \
                 {steps:.3}, {:.2} us",
                secs * 1e6
            );
        }
    }
}
