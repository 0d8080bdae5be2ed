//! The `<ModelStructure>` of both FMUs against their behaviour, by perturbation through the
//! packaged binaries: each known (input, or parameter in initialization mode) is changed alone
//! and exactly the outputs its declaration lists move.
//!
//! - After a step (`<Outputs>`): perturbing input i moves exactly the outputs whose
//!   `dependencies` list i.
//! - In initialization mode (`<InitialUnknowns>`): perturbing an input or a parameter moves
//!   exactly the outputs whose initial dependencies list it.
//!
//! A dependency can vanish at particular values (the external reference is not read when
//! `external_reference = false`), so each FMU is probed in several configurations: each one moves
//! only declared outputs, and together they move every declared one. The configurations start
//! off the default values (states, estimates and inputs non-zero, load steps at t = 0) so that
//! no dependency is hidden by a zero.

mod common;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use model_description::{Causality, Kind, ModelDescription, Variable};
use std::collections::BTreeSet;

/// The start time: not 0, so that what enters only through t (the reference's frequency) shows.
const T0: f64 = 0.5;

type Deps = BTreeSet<(&'static str, &'static str)>;

fn set(inst: &mut InstanceCS, vr: u32, v: &Variable, x: f64) {
    let r = match v.kind {
        Kind::Real { .. } => inst.set_real(&[vr], &[x]),
        Kind::Integer | Kind::Enumeration { .. } => inst.set_integer(&[vr], &[x as i32]),
        Kind::Boolean => inst.set_boolean(&[vr], &[i32::from(x != 0.0)]),
    };
    r.unwrap_or_else(|e| panic!("setting {} = {x}: {e:?}", v.name));
}

/// A value of `v` different from `x` and valid for it.
fn perturbed(v: &Variable, x: f64) -> f64 {
    match v.kind {
        Kind::Real { .. } => {
            let y = x * 1.1 + 0.01;
            v.max.map_or(y, |hi| if y > hi { x * 0.9 } else { y })
        }
        Kind::Integer => x + 1.0,
        Kind::Boolean => 1.0 - x,
        Kind::Enumeration { .. } => {
            if x > 1.0 {
                x - 1.0
            } else {
                x + 1.0
            }
        }
    }
}

fn outputs(md: &ModelDescription) -> Vec<(u32, &'static str)> {
    md.outputs().map(|(vr, v)| (vr, v.name)).collect()
}

fn read(inst: &mut InstanceCS, outs: &[(u32, &str)]) -> Vec<f64> {
    let vrs: Vec<u32> = outs.iter().map(|o| o.0).collect();
    let mut y = vec![0.0; vrs.len()];
    inst.get_real(&vrs, &mut y).expect("get_real");
    y
}

/// Which outputs move when each known of `knowns` is perturbed alone (then set back).
fn probe(
    inst: &mut InstanceCS,
    md: &ModelDescription,
    values: &[f64],
    knowns: &[(u32, Variable)],
) -> Deps {
    let outs = outputs(md);
    let base = read(inst, &outs);
    let mut moved = Deps::new();
    for (vr, v) in knowns {
        let x = values[*vr as usize];
        set(inst, *vr, v, perturbed(v, x));
        let y = read(inst, &outs);
        set(inst, *vr, v, x);
        for ((_, o), (a, b)) in outs.iter().zip(base.iter().zip(&y)) {
            if a != b {
                moved.insert((*o, v.name));
            }
        }
        assert_eq!(read(inst, &outs), base, "set back after {}", v.name);
    }
    moved
}

/// Both probes of one configuration: (initialization mode, after a step).
fn probe_config(
    import: &Fmi2Import,
    md: &ModelDescription,
    config: &[(&str, f64)],
) -> (Deps, Deps) {
    let mut values: Vec<f64> = md
        .variables
        .iter()
        .map(|v| v.start.unwrap_or(0.0))
        .collect();
    for &(name, x) in config {
        values[md.find(name).unwrap_or_else(|| panic!("{name}")).0 as usize] = x;
    }
    let knowns = |c: &[Causality]| -> Vec<(u32, Variable)> {
        md.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| c.contains(&v.causality))
            .map(|(i, v)| (i as u32, *v))
            .collect()
    };
    let name = common::unique_name("structure");
    let mut inst = import
        .instantiate_cs(&name, false, true)
        .expect("instantiate");
    inst.setup_experiment(None, T0, None).expect("setup");
    for (vr, v) in knowns(&[Causality::Parameter, Causality::Input]) {
        set(&mut inst, vr, &v, values[vr as usize]);
    }
    inst.enter_initialization_mode().expect("enter init");
    let all = knowns(&[Causality::Parameter, Causality::Input]);
    let init = probe(&mut inst, md, &values, &all);
    inst.exit_initialization_mode().expect("exit init");
    for k in 0..2 {
        let t = T0 + k as f64 * 1e-3;
        inst.do_step(t, 1e-3, true)
            .unwrap_or_else(|e| panic!("step: {e:?} {:?}", common::log_lines(&name).last()));
    }
    let step = probe(&mut inst, md, &values, &knowns(&[Causality::Input]));
    (init, step)
}

/// The declared (output, known) pairs: `<Outputs>` and `<InitialUnknowns>`.
fn declared(md: &ModelDescription) -> (Deps, Deps) {
    let (mut init, mut step) = (Deps::new(), Deps::new());
    for (_, v) in md.outputs() {
        for d in v.depends_on {
            step.insert((v.name, *d));
            init.insert((v.name, *d));
        }
        for d in v.initial_depends_on {
            init.insert((v.name, *d));
        }
    }
    (init, step)
}

/// The pairs of `deps` as `output: [knowns]` lines, to read or paste.
fn by_output(deps: &Deps) -> String {
    let mut lines = std::collections::BTreeMap::<&str, Vec<&str>>::new();
    for (o, k) in deps {
        lines.entry(o).or_default().push(k);
    }
    lines
        .iter()
        .map(|(o, ks)| format!("\n  {o}: {ks:?}"))
        .collect()
}

fn check(model_identifier: &str, md: &ModelDescription, configs: &[Vec<(&str, f64)>]) {
    let import = common::import(model_identifier);
    let (want_init, want_step) = declared(md);
    let (mut got_init, mut got_step) = (Deps::new(), Deps::new());
    for config in configs {
        let (init, step) = probe_config(&import, md, config);
        got_init.extend(init);
        got_step.extend(step);
    }
    assert!(
        got_init == want_init && got_step == want_step,
        "{model_identifier}: initialization mode moved{}\nafter a step moved{}\n\
         declared initial{}\ndeclared{}",
        by_output(&got_init),
        by_output(&got_step),
        by_output(&want_init),
        by_output(&want_step)
    );
}

#[test]
fn plant_dependencies_are_exact() {
    let md = &fmu_plant::fmu_info().description;
    let base: &[(&str, f64)] = &[
        ("u", 0.7),
        ("m_load", 0.2),
        ("x0", 0.1),
        ("v0", 1.3e-3),
        ("z0", 1.3e-5),
        ("load1_time", T0),
        ("load1_mass", 0.5),
        ("load2_time", T0),
        ("load2_mass", 0.3),
    ];
    check("LuGreMover", md, &[base.to_vec()]);
}

#[test]
fn controller_dependencies_are_exact() {
    let md = &fmu_controller::fmu_info().description;
    let inputs = [
        ("x", 0.01),
        ("v", 0.002),
        ("a", 0.01),
        ("x_ref", 0.02),
        ("v_ref", 0.003),
        ("a_ref", 0.05),
        ("z_hat0", 1e-6),
        ("theta1_hat0", 0.95),
    ];
    let with = |extra: &[(&'static str, f64)]| [&inputs[..], extra].concat();
    let configs = [
        with(&[]),
        with(&[("case", 1.0)]),
        with(&[("case", 2.0)]),
        with(&[("case", 3.0)]),
        with(&[("case", 4.0)]),
        with(&[("external_reference", 1.0)]),
        with(&[("measurement_hold", 2.0)]),
        with(&[("z_m_includes_sigma2", 1.0)]),
        with(&[("case", 6.0)]),
        with(&[("case", 6.0), ("cal_T", 0.0)]),
    ];
    check("AdaptiveController", md, &configs);
}
