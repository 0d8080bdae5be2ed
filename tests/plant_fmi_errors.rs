//! Bad input through the `fmi` importer: every refusal is a proper status with a log line
//! that says why, and the instance stays as it was.

mod common;

use common::*;
use fmi::fmi2::Fmi2Error;
use fmi::fmi2::instance::{CoSimulation, Common};

fn is_error<T: std::fmt::Debug>(r: Result<T, Fmi2Error>) -> bool {
    matches!(r, Err(Fmi2Error::Error))
}

#[test]
fn nan_and_infinite_inputs_are_refused_and_change_nothing() {
    let import = import("LuGreMover");
    let name = unique_name("nan");
    let mut inst = start(&import, &name, &[]);
    let (u, a) = (vr(&import, "u"), vr(&import, "a"));
    inst.set_real(&[u], &[1.25]).unwrap();
    let a_before = get(&mut inst, a);
    assert!(
        (a_before - 1.25).abs() < 1e-12,
        "a = u/M at rest with z = 0"
    );
    assert!(is_error(inst.set_real(&[u], &[f64::NAN])));
    assert_logged(&name, "refused 'u' = NaN: not a finite number");
    assert!(is_error(inst.set_real(&[u, u], &[2.0, f64::INFINITY])));
    assert_logged(&name, "refused 'u' = inf");
    // All-or-nothing: the finite first value of the refused call was not written either.
    assert_eq!(get(&mut inst, a), a_before);
    step(&inst, 0.0, 1e-3);
}

#[test]
fn outputs_unknown_references_and_wrong_types_are_refused() {
    let import = import("LuGreMover");
    let name = unique_name("vr");
    let mut inst = start(&import, &name, &[]);
    assert!(is_error(inst.set_real(&[vr(&import, "x")], &[1.0])));
    assert_logged(&name, "cannot set 'x' (vr 2): it is an output");
    assert!(is_error(inst.set_real(&[9999], &[1.0])));
    assert_logged(&name, "fmi2SetReal: unknown value reference 9999");
    let mut out = [0.0];
    assert!(is_error(inst.get_real(&[4242], &mut out)));
    assert_logged(&name, "fmi2GetReal: unknown value reference 4242");
    let mut int = [0];
    assert!(is_error(inst.get_integer(&[vr(&import, "x")], &mut int)));
    assert_logged(&name, "is of type Real, not Integer");
    // Empty calls are fine.
    inst.set_real(&[], &[]).unwrap();
    inst.get_real(&[], &mut []).unwrap();
}

#[test]
fn fixed_parameters_cannot_change_after_initialization() {
    let import = import("LuGreMover");
    let name = unique_name("fixed");
    let mut inst = start(&import, &name, &[]);
    assert!(is_error(inst.set_real(&[vr(&import, "sigma0")], &[2e5])));
    assert_logged(
        &name,
        "a fixed parameter cannot change after initialization",
    );
    // The input may.
    inst.set_real(&[vr(&import, "m_load")], &[0.5]).unwrap();
    assert!((get(&mut inst, vr(&import, "M")) - 1.5).abs() < 1e-15);
    assert!((get(&mut inst, vr(&import, "theta")) - 1.0 / 1.5).abs() < 1e-15);
}

#[test]
fn nonsense_parameters_are_refused_at_initialization() {
    let import = import("LuGreMover");
    let cases: [(&[(&str, f64)], &str); 6] = [
        (&[("M0", 0.0)], "M0"),
        (&[("sigma0", 0.0)], "sigma0"),
        (&[("vs", 0.0)], "vs"),
        (&[("Fs", 0.5)], "Fs"),
        (&[("load1_mass", -2.0)], "mass"),
        (&[("load1_mass", -1.0)], "mass"),
    ];
    for (params, needle) in cases {
        let name = unique_name("param");
        let mut inst = import.instantiate_cs(&name, false, true).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        for &(n, x) in params {
            inst.set_real(&[vr(&import, n)], &[x]).unwrap();
        }
        inst.enter_initialization_mode().unwrap();
        assert!(
            is_error(inst.exit_initialization_mode()),
            "{params:?} accepted"
        );
        assert_logged(&name, "fmi2ExitInitializationMode");
        assert_logged(&name, needle);
        // Still in initialization mode: fixing the value lets initialization finish.
        let fixed = fmu_plant::variables::PlantVar::ALL
            .iter()
            .find(|v| v.spec().name == params[0].0)
            .unwrap()
            .spec()
            .start
            .unwrap();
        inst.set_real(&[vr(&import, params[0].0)], &[fixed])
            .unwrap();
        inst.exit_initialization_mode().unwrap();
    }
    let name = unique_name("negative");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    assert!(is_error(inst.set_real(&[vr(&import, "sigma0")], &[-1.0])));
    assert_logged(&name, "refused 'sigma0' = -1: below min = 0");
    assert!(is_error(inst.set_real(&[vr(&import, "rtol")], &[f64::NAN])));
}

#[test]
fn calls_out_of_order_are_refused_with_the_state_named() {
    let import = import("LuGreMover");
    let name = unique_name("order");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    assert!(is_error(inst.do_step(0.0, 1e-3, true)));
    assert_logged(&name, "fmi2DoStep is not allowed in state Instantiated");
    let mut out = [0.0];
    assert!(is_error(inst.get_real(&[vr(&import, "x")], &mut out)));
    assert_logged(&name, "fmi2GetReal is not allowed in state Instantiated");
    assert!(is_error(inst.exit_initialization_mode()));
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert!(is_error(inst.setup_experiment(None, 0.0, None)));
    assert_logged(
        &name,
        "fmi2SetupExperiment is not allowed in state InitializationMode",
    );
    inst.exit_initialization_mode().unwrap();
    inst.terminate().unwrap();
    assert!(is_error(inst.do_step(0.0, 1e-3, true)));
    assert_logged(&name, "fmi2DoStep is not allowed in state Terminated");
    assert!(is_error(inst.set_real(&[vr(&import, "u")], &[1.0])));
}

#[test]
fn do_step_checks_time_and_step_size() {
    let import = import("LuGreMover");
    let name = unique_name("time");
    let inst = start(&import, &name, &[]);
    assert!(is_error(inst.do_step(0.5, 1e-3, true)));
    assert_logged(
        &name,
        "expected currentCommunicationPoint = 0.0 but was 0.5",
    );
    assert!(is_error(inst.do_step(0.0, 0.0, true)));
    assert_logged(&name, "communicationStepSize = 0.0 must be positive");
    assert!(is_error(inst.do_step(0.0, -1e-3, true)));
    assert!(is_error(inst.do_step(0.0, f64::NAN, true)));
    // Variable steps are fine.
    step(&inst, 0.0, 1e-3);
    step(&inst, 1e-3, 4e-3);
    step(&inst, 5e-3, 1e-4);
    assert!(is_error(inst.do_step(1e-3, 1e-3, true)));
    assert_logged(&name, "expected currentCommunicationPoint = 0.0051");
}

#[test]
fn stop_time_is_enforced() {
    let import = import("LuGreMover");
    let name = unique_name("stop");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, Some(1e-2)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    step(&inst, 0.0, 1e-2);
    assert!(is_error(inst.do_step(1e-2, 1e-3, true)));
    assert_logged(&name, "goes beyond stopTime");
}

#[test]
fn a_step_over_the_work_bound_is_discarded_not_hung() {
    let import = import("LuGreMover");
    let name = unique_name("discard");
    let vmax = vr(&import, "max_substeps");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_integer(&[vmax], &[3]).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.set_real(&[vr(&import, "u")], &[3.0]).unwrap();
    let r = inst.do_step(0.0, 1.0, true);
    assert!(matches!(r, Err(Fmi2Error::Discard)), "{r:?}");
    assert_logged(&name, "fmi2DoStep from t = 0.0 with h = 1.0 discarded");
    assert_eq!(inst.last_successful_time().unwrap(), 0.0);
    // The state is as it was at the start of the refused step.
    assert_eq!(get(&mut inst, vr(&import, "x")), 0.0);
    assert!(is_error(inst.do_step(0.0, 1e-3, true)));
    assert_logged(&name, "not allowed in state StepFailed");
    inst.terminate().unwrap();
}

#[test]
fn reset_returns_to_the_start_values() {
    let import = import("LuGreMover");
    let name = unique_name("reset");
    let mut inst = start(&import, &name, &[("M0", 2.0)]);
    inst.set_real(&[vr(&import, "u")], &[3.0]).unwrap();
    step(&inst, 0.0, 0.1);
    assert!(get(&mut inst, vr(&import, "x")) > 0.0);
    inst.reset().unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert_eq!(
        get(&mut inst, vr(&import, "M")),
        1.0,
        "M0 back at its start value"
    );
    assert_eq!(get(&mut inst, vr(&import, "x")), 0.0);
    inst.exit_initialization_mode().unwrap();
}

#[test]
fn debug_logging_categories_are_checked() {
    let import = import("LuGreMover");
    let name = unique_name("caps");
    let mut inst = start(&import, &name, &[]);
    assert!(is_error(inst.set_debug_logging(true, &["logNoSuchThing"])));
    assert_logged(&name, "unknown log category");
    inst.set_debug_logging(true, &["logEvents", "logAll"])
        .unwrap();
}

#[test]
fn instances_are_independent_and_thread_safe() {
    let import = std::sync::Arc::new(import("LuGreMover"));
    let run = |import: &fmi::fmi2::import::Fmi2Import, k: usize| -> Vec<f64> {
        let mut inst = start(import, &unique_name("thread"), &[]);
        let (u, x) = (vr(import, "u"), vr(import, "x"));
        let mut xs = Vec::new();
        for i in 0..200 {
            let t = i as f64 * 1e-2;
            inst.set_real(&[u], &[2.0 * (t + k as f64).sin()]).unwrap();
            step(&inst, t, 1e-2);
            xs.push(get(&mut inst, x));
        }
        xs
    };
    let alone: Vec<Vec<f64>> = (0..4).map(|k| run(&import, k)).collect();
    let threads: Vec<_> = (0..4)
        .map(|k| {
            let import = import.clone();
            std::thread::spawn(move || run(&import, k))
        })
        .collect();
    for (k, t) in threads.into_iter().enumerate() {
        assert_eq!(
            t.join().unwrap(),
            alone[k],
            "thread {k} differs from a lone run"
        );
    }
}

#[test]
fn fixed_cost_stepping_never_discards() {
    let import = import("LuGreMover");
    let name = unique_name("fixed");
    let (solver, n) = (vr(&import, "solver"), vr(&import, "fixed_substeps"));
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_integer(&[solver, n], &[2, 2]).unwrap();
    inst.set_integer(&[vr(&import, "max_substeps")], &[3])
        .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    // The step the adaptive mode discards above (max_substeps 3) costs 2 steps here: done,
    // however coarse (max_substeps is not used).
    inst.set_real(&[vr(&import, "u")], &[3.0]).unwrap();
    inst.do_step(0.0, 1.0, true).unwrap();
    assert_eq!(inst.last_successful_time().unwrap(), 1.0);
    assert!(get(&mut inst, vr(&import, "x")).is_finite());
    // A thrust near f64::MAX overflows the state within a few steps: fmi2Error, not fmi2Discard,
    // the state left at the start of the failed step.
    inst.set_real(&[vr(&import, "u")], &[0.5 * f64::MAX])
        .unwrap();
    let mut t = 1.0;
    let failed = loop {
        assert!(t < 1.1, "no overflow in 100 steps");
        let x = get(&mut inst, vr(&import, "x"));
        match inst.do_step(t, 1e-3, true) {
            Ok(_) => t += 1e-3,
            Err(e) => break (e, x),
        }
    };
    assert!(matches!(failed.0, Fmi2Error::Error), "{:?}", failed.0);
    assert_logged(&name, "failed: integration over");
    assert_eq!(inst.last_successful_time().unwrap(), t);
    assert_eq!(get(&mut inst, vr(&import, "x")), failed.1);
    inst.terminate().unwrap();
}
