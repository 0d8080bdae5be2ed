//! The packaged LuGreMover.fmu through the `fmi` importer: archive layout, accuracy against an
//! independent reference (test-support's eq. 1-6, written again from the paper), and the FMI
//! behaviour on bad input.

mod common;

use common::*;
use fmi::fmi2::instance::Common;
use nalgebra::SVector;
use std::io::Read;
use test_support::lugre;

/// The paper's load schedule (1 kg, 2 kg from 10 s, 3 kg from 20 s), or none.
#[derive(Clone, Copy)]
enum Load {
    Paper,
    None,
}

impl Load {
    fn mass_at(self, t: f64) -> f64 {
        match self {
            Load::Paper => lugre::paper_mass(t),
            Load::None => lugre::M0,
        }
    }

    fn fmu_params(self) -> &'static [(&'static str, f64)] {
        match self {
            Load::Paper => &[],
            Load::None => &[("load1_mass", 0.0), ("load2_mass", 0.0)],
        }
    }
}

/// Runs the FMU and the reference side by side with u = force(t_k) held over each step;
/// returns (max |x error|, max |v error|, final x).
fn compare(force: impl Fn(f64) -> f64, load: Load, t_end: f64, h: f64) -> (f64, f64, f64) {
    let import = import("LuGreMover");
    let mut inst = start(&import, &unique_name("cmp"), load.fmu_params());
    let (vu, vx, vv) = (vr(&import, "u"), vr(&import, "x"), vr(&import, "v"));
    let mut y = SVector::<f64, 3>::zeros();
    let n = (t_end / h).round() as usize;
    let (mut ex, mut ev) = (0.0f64, 0.0f64);
    for k in 0..n {
        let t = k as f64 * h;
        let u = force(t);
        inst.set_real(&[vu], &[u]).unwrap();
        step(&inst, t, h);
        lugre::reference_step(&mut y, t, h, u, &|t| load.mass_at(t));
        ex = ex.max((get(&mut inst, vx) - y[0]).abs());
        ev = ev.max((get(&mut inst, vv) - y[1]).abs());
    }
    (ex, ev, y[0])
}

fn check_accuracy(label: &str, force: impl Fn(f64) -> f64 + Copy, load: Load, t_end: f64) {
    for h in [1e-4, 1e-3, 1e-2] {
        let (ex, ev, x_end) = compare(force, load, t_end, h);
        println!(
            "{label}: h = {h:e}: max |x err| = {ex:.3e} m, max |v err| = {ev:.3e} m/s (x_end = {x_end:.6})"
        );
        assert!(
            ex < 1e-6 && ev < 1e-6,
            "{label} at h = {h}: x err {ex:e}, v err {ev:e}"
        );
    }
}

#[test]
fn slow_ramp_presliding_then_breakaway_near_fs() {
    // Constant mass: presliding (x of order u/sigma0) until the force nears Fs = 1.5 N at
    // about 15 s, then break-away and sliding.
    check_accuracy("ramp", |t| 0.1 * t, Load::None, 17.0);
}

#[test]
fn slow_ramp_stays_stuck_across_the_load_steps() {
    // With the paper's load the break-away force grows to Fs M/M0 (3 N from 10 s), so the
    // same ramp stays in presliding through both load steps.
    check_accuracy("ramp+load", |t| 0.1 * t, Load::Paper, 22.0);
}

#[test]
fn reversals_and_sticking_under_a_sine_force() {
    // 2 N amplitude: sliding both ways, sticking near each reversal.
    check_accuracy(
        "sine",
        |t| 2.0 * (2.0 * std::f64::consts::PI * 0.25 * t).sin(),
        Load::None,
        6.0,
    );
}

#[test]
fn sliding_through_both_load_steps() {
    // A 4 N sine from 8 s: sliding and reversing across the 10 s and 20 s load steps.
    let force = |t: f64| {
        if t < 8.0 {
            0.0
        } else {
            4.0 * (1.5 * (t - 8.0)).sin()
        }
    };
    check_accuracy("load steps", force, Load::Paper, 22.0);
}

#[test]
fn archive_has_the_standard_layout_and_the_binary_guid() {
    let path = fmu_path("LuGreMover");
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
    let names: Vec<String> = (0..zip.len())
        .map(|i| zip.by_index(i).unwrap().name().unwrap().into_owned())
        .collect();
    // The binaries of every platform built here (all of them under CI, see portable_binaries).
    let (cross, _) = lugre_servo::package::cross_platforms().expect("cross toolchains");
    let binaries = std::iter::once(lugre_servo::package::Platform::Linux64)
        .chain(cross)
        .filter_map(|p| p.binary_entry(lugre_servo::package::Standard::Fmi2, "LuGreMover"));
    let expected: Vec<String> = std::iter::once("modelDescription.xml".to_owned())
        .chain(binaries)
        .chain(["documentation/index.html".to_owned()])
        .collect();
    assert_eq!(names, expected);
    assert!(names.contains(&"binaries/linux64/LuGreMover.so".to_owned()));
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    let info = fmu_plant::fmu_info();
    assert_eq!(xml, info.xml);
    assert!(xml.contains(&format!("guid=\"{}\"", info.guid)));
    let mut doc = String::new();
    zip.by_name("documentation/index.html")
        .unwrap()
        .read_to_string(&mut doc)
        .unwrap();
    for name in [
        "sigma0",
        "sigma1",
        "Fs",
        "vs",
        "M0",
        "load1_time",
        "m_load",
        "theta",
    ] {
        assert!(
            doc.contains(&format!("<code>{name}</code>")),
            "documentation lists {name}"
        );
    }
}

#[test]
fn packaging_is_reproducible() {
    let dir = fmu_dir();
    let again = lugre_servo::package::target_dir()
        .expect("the workspace")
        .join("fmu-test-again");
    lugre_servo::package::package_all(&again).unwrap();
    let fmi3 = lugre_servo::package::fmi3_dir;
    for (first, second) in [(dir.clone(), again.clone()), (fmi3(&dir), fmi3(&again))] {
        for spec in lugre_servo::package::FMUS {
            let name = spec.archive_name();
            let a = std::fs::read(first.join(&name)).unwrap();
            let b = std::fs::read(second.join(&name)).unwrap();
            assert!(
                a == b,
                "{} differs between two packaging runs",
                first.join(&name).display()
            );
        }
    }
}
