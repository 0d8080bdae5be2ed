//! The comparison harness's implementations agree before they are timed: the hand-written C
//! RODAS4 of perf/c/ takes the same substeps and lands on the same states as the project's
//! plant, through its FMU's C ABI and in plain Rust; the C first-order scheme converges to the
//! tight reference; and the two masters of the scenario (raw C ABI, `fmi` importer) agree.

use fmu_controller::params::ControlCase;
use fmu_plant::model::{Plant, PlantParams};
use lugre_perf::compare::COpt;
use lugre_perf::driver::{
    self, CFirstOrder, CRodas4, FmuPlant, RustPlant, c_params, drive, max_abs_diff,
};
use lugre_perf::ffi::{CPlantLibrary, FmuLibrary};
use lugre_perf::plain_loop::plain_loop;
use lugre_perf::scenario;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The folder with freshly packaged .fmu archives, packaged once per test binary (packaging
/// builds the cdylibs first: `cargo test` does not build sibling cdylibs by itself).
fn fmu_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = lugre_servo::package::target_dir()
            .expect("the workspace")
            .join("perf-test-c");
        lugre_servo::package::package_all(&dir).expect("packaging the FMUs");
        dir
    })
    .clone()
}

#[test]
fn c_rodas4_fmu_and_plain_rust_take_the_same_steps_and_the_first_order_scheme_converges() {
    let h = 1e-3;
    let loop_steps = plain_loop(ControlCase::MassEstimator, h, 2.0).unwrap();
    let us: Vec<f64> = loop_steps.iter().map(|s| s.u).collect();
    let params = PlantParams::default();
    let dir = lugre_servo::package::target_dir()
        .expect("the workspace")
        .join("perf-test-c");
    let load = |opt| {
        let path = lugre_perf::compare::build_c_library(&dir, opt).unwrap();
        let lib = CPlantLibrary::load(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        lib
    };
    let c_lib = load(COpt::O2);
    let c_lib_o3 = load(COpt::O3);
    let cp = c_params(&params);

    let mut x_rust = vec![0.0; us.len()];
    drive(
        &mut RustPlant(Plant::new(params, 0.0, 0.0).unwrap()),
        h,
        &us,
        &mut x_rust,
    )
    .unwrap();

    let mut x_c = vec![0.0; us.len()];
    drive(&mut CRodas4(c_lib.plant(&cp).unwrap()), h, &us, &mut x_c).unwrap();
    let mut c = c_lib.plant(&cp).unwrap();
    for (k, (&u, s)) in us.iter().zip(&loop_steps).enumerate() {
        let t = k as f64 * h;
        let n = c.step_rodas4(t, (k + 1) as f64 * h - t, u).unwrap();
        assert_eq!(n, s.plant_substeps, "substeps of step {k}");
    }
    let fmu =
        FmuLibrary::load(&fmu_dir().join(lugre_servo::package::PLANT.archive_name())).unwrap();
    let inst = fmu.instantiate("perf").unwrap();
    inst.initialize(&[], &[]).unwrap();
    let mut x_fmu = vec![0.0; us.len()];
    drive(&mut FmuPlant { inst }, h, &us, &mut x_fmu).unwrap();
    assert_eq!(x_fmu, x_rust, "the FMU is the plain-Rust plant");
    let d = max_abs_diff(&x_c, &x_rust);
    assert!(d <= 1e-12, "C and Rust RODAS4 differ by {d:e} m");
    // -O3 may reorder and vectorise, but without -ffast-math or contraction it may not change
    // a rounding: the harness's -O3 row is the same arithmetic, bit for bit.
    let mut x_c3 = vec![0.0; us.len()];
    drive(
        &mut CRodas4(c_lib_o3.plant(&cp).unwrap()),
        h,
        &us,
        &mut x_c3,
    )
    .unwrap();
    assert_eq!(x_c3, x_c, "the C plant at -O3 and at -O2");
    assert!(x_rust.last().unwrap().abs() > 1e-3, "the mover moved");

    let x_ref = driver::tight_plant_reference(&params, h, &us).unwrap();
    let e_rodas = max_abs_diff(&x_rust, &x_ref);
    assert!(
        e_rodas < 1e-8,
        "RODAS4 against the reference: {e_rodas:e} m"
    );
    let mut errs = Vec::new();
    for n in [4, 16, 64] {
        let mut xs = vec![0.0; us.len()];
        let mut s = CFirstOrder {
            plant: c_lib.plant(&cp).unwrap(),
            n,
        };
        drive(&mut s, h, &us, &mut xs).unwrap();
        errs.push(max_abs_diff(&xs, &x_ref));
    }
    // First order: 4x the substeps, about a quarter of the error.
    assert!(
        errs[0] > 2.5 * errs[1] && errs[1] > 2.5 * errs[2],
        "{errs:?}"
    );
}

#[test]
fn the_raw_c_abi_master_and_the_fmi_importer_master_give_the_same_trajectories() {
    let cases = [ControlCase::Pid, ControlCase::MassEstimator];
    let raw = scenario::raw_c_abi(&fmu_dir(), &cases, 1e-3, 1.0)
        .unwrap()
        .xs;
    let traces = scenario::fmi_importer(&fmu_dir(), &cases, 1e-3, 1.0).unwrap();
    assert_eq!(raw.len(), 2);
    for (x_raw, trace) in raw.iter().zip(&traces) {
        let x: Vec<f64> = trace.column("x").collect();
        assert_eq!(x_raw.len(), 1001);
        assert_eq!(*x_raw, x, "same FMUs, same master, same numbers");
    }
}
