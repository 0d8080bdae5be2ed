//! The plant must be right at any communication step: stepping it with h = 1e-4, 1e-3 and
//! 1e-2 s (u held over each step) must reproduce an independent tight-tolerance reference
//! (explicit DOPRI5 at rtol 1e-12, same held u, split at the same points and load-step times)
//! to 1e-6 m in x and 1e-6 m/s in v, at every communication point.
//!
//! The default test runs short profiles (load steps at 1 s and 2 s) so that it stays quick in
//! debug builds; the paper's 30 s scenarios are `#[ignore]`d, run them with
//! `cargo test --release -p fmu-plant --test accuracy -- --ignored --nocapture`.

mod common;

use common::*;
use fmu_plant::model::PlantParams;

const BOUND: f64 = 1e-6;
const STEPS: [f64; 3] = [1e-4, 1e-3, 1e-2];

fn check(profiles: &[Profile]) {
    let mut failures = Vec::new();
    for p in profiles {
        for h in STEPS {
            let params = PlantParams::default();
            let reference = run_reference(params, p, h);
            let (plant, stats, max_sub) = run_plant(params, p, h);
            let (ex, ev) = max_errors(&plant, &reference);
            let n = (p.t_end / h).round();
            println!(
                "{:36} h = {h:e}: max |x err| = {ex:.2e} m, max |v err| = {ev:.2e} m/s, \
                 steps per comm. step {:.3} (accepted {:.3}), max {max_sub}",
                p.name,
                stats.steps() as f64 / n,
                stats.accepted as f64 / n
            );
            if !(ex < BOUND && ev < BOUND) {
                failures.push(format!("{} h = {h}: x err {ex:e}, v err {ev:e}", p.name));
            }
        }
    }
    assert!(failures.is_empty(), "outside the 1e-6 bound: {failures:#?}");
}

#[test]
fn short_profiles_match_reference_at_any_step() {
    check(&short_profiles());
}

#[test]
#[ignore = "30 s scenarios: slow in debug, run with --release -- --ignored"]
fn paper_profiles_match_reference_at_any_step() {
    check(&full_profiles());
}

#[test]
fn reference_is_converged() {
    // The reference must be far more accurate than the bound it checks: DOPRI5 at 1e-12
    // against DOPRI5 at 1e-10 differ by much less than 1e-6 (so 1e-12 is better still).
    let p = &short_profiles()[4];
    let a = run_reference(PlantParams::default(), p, 1e-2);
    let b = run_reference_with(
        PlantParams::default(),
        p,
        1e-2,
        1e-10,
        [1e-11, 1e-11, 1e-16],
    );
    let (ex, ev) = max_errors(&a, &b);
    assert!(
        ex < 1e-8 && ev < 1e-8,
        "reference not converged: {ex:e} {ev:e}"
    );
}
