//! The whole paper scenario (5 cases, 30 s, h = 1 ms) co-simulated from the two .fmu archives,
//! loading (unpacking, dlopen, instantiation) included: once through the raw C ABI master of
//! src/perf/driver.rs, once through the `fmi` importer master the `paper` command uses.

use criterion::{Criterion, criterion_group, criterion_main};
use lugre_perf::{compare, driver};
use lugre_servo::package;
use std::time::Duration;

fn scenario(c: &mut Criterion) {
    let dir = package::target_dir().join("fmu-bench");
    package::package_all(&dir).expect("packaging the FMUs");
    let work = package::target_dir().join("bench");
    let cases = [1, 2, 3, 4, 5];
    let mut g = c.benchmark_group("paper_scenario_5_cases_30s_h1ms");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(10));
    g.bench_function("raw_c_abi", |b| {
        b.iter(|| driver::raw_scenario(&dir, &work, &cases, 1e-3, 30.0).expect("scenario"))
    });
    g.bench_function("fmi_importer", |b| {
        b.iter(|| compare::scenario(&dir, &cases, 1e-3, 30.0).expect("scenario"))
    });
    g.finish();
}

criterion_group!(benches, scenario);
criterion_main!(benches);
