//! The whole paper scenario (5 cases, 30 s, h = 1 ms) co-simulated from the two .fmu archives,
//! loading (unpacking, dlopen, instantiation) included, by the one Gauss-Seidel master: once
//! over the FMUs' raw C ABI, once over the `fmi` importer the `paper` command uses
//! (perf/src/scenario.rs).

use criterion::{Criterion, criterion_group, criterion_main};
use fmu_controller::params::ControlCase;
use lugre_perf::scenario;
use lugre_servo::package;
use std::time::Duration;

fn scenario(c: &mut Criterion) {
    let dir = package::target_dir()
        .expect("the workspace")
        .join("fmu-bench");
    package::package_all(&dir).expect("packaging the FMUs");
    // The paper's cases (ALL has case VI as well); the group's name counts them, so the two
    // cannot drift apart again.
    let cases = ControlCase::PAPER;
    let mut g = c.benchmark_group(format!("paper_scenario_{}_cases_30s_h1ms", cases.len()));
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(10));
    g.bench_function("raw_c_abi", |b| {
        b.iter(|| scenario::raw_c_abi(&dir, &cases, 1e-3, 30.0).expect("scenario"))
    });
    g.bench_function("fmi_importer", |b| {
        b.iter(|| scenario::fmi_importer(&dir, &cases, 1e-3, 30.0).expect("scenario"))
    });
    g.finish();
}

criterion_group!(benches, scenario);
criterion_main!(benches);
