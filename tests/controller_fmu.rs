//! The packaged AdaptiveController.fmu through the `fmi` importer, and the closed loop of both
//! packaged FMUs against the continuous loop they approximate.

mod common;

use common::*;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmu_controller::params::ControlCase;
use lugre_servo::master::Slave;
use lugre_servo::master::closed_loop::{Setup, Summary, cosimulate};
use lugre_servo::master::importer::{Fmu, Value};

fn is_error<T: std::fmt::Debug>(r: Result<T, Fmi2Error>) -> bool {
    matches!(r, Err(Fmi2Error::Error))
}

/// Lines of `instance`'s log that contain `needle`.
fn count_logged(instance: &str, needle: &str) -> usize {
    log_lines(instance)
        .iter()
        .filter(|l| l.contains(needle))
        .count()
}

#[test]
fn the_spr_verdict_is_data_reported_once_and_ok_by_default() {
    let import = import("AdaptiveController");
    let name = unique_name("spr");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    // fmi2GetReal in initialization mode configures the controller: fmi2OK, and the verdict
    // is there to read as calculated parameters.
    let (mut margin, mut ok) = ([0.0; 2], [1]);
    let vrs = [vr(&import, "spr_min_re_G"), vr(&import, "spr_worst_omega")];
    assert!(matches!(inst.get_real(&vrs, &mut margin), Ok(Fmi2Res::OK)));
    assert!(matches!(
        inst.get_boolean(&[vr(&import, "spr_satisfied")], &mut ok),
        Ok(Fmi2Res::OK)
    ));
    assert_eq!(ok, [0]);
    assert!((margin[0] + 1607.0).abs() < 1.0 && (margin[1] - 4.57).abs() < 0.01);
    assert!(matches!(inst.get_real(&vrs, &mut margin), Ok(Fmi2Res::OK)));
    assert!(matches!(inst.exit_initialization_mode(), Ok(Fmi2Res::OK)));
    // Logged once (under logEvents), however often the controller was configured.
    let not_met = "stability condition of the paper not met by Kp = 3, Kd = 6";
    assert_eq!(count_logged(&name, not_met), 1);
    assert_logged(&name, "lim w^2 Re G(jw) = -9.81");

    // spr_check = warning: the call that configures says fmi2Warning, once.
    let name = unique_name("spr-warn");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_integer(&[vr(&import, "spr_check")], &[2]).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert!(matches!(
        inst.exit_initialization_mode(),
        Ok(Fmi2Res::Warning)
    ));
    assert_eq!(count_logged(&name, not_met), 1);

    // spr_check = error: initialization is refused with the reason.
    let name = unique_name("spr-err");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_integer(&[vr(&import, "spr_check")], &[3]).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert!(is_error(inst.exit_initialization_mode()));
    assert_logged(&name, "(spr_check = error)");

    // With a derivative gain large enough (E Kd > sigma0/sigma1) the condition holds.
    let name = unique_name("spr-ok");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_real(&[vr(&import, "Kd")], &[400.0]).unwrap();
    inst.set_integer(&[vr(&import, "spr_check")], &[3]).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert!(matches!(inst.exit_initialization_mode(), Ok(Fmi2Res::OK)));
    inst.get_boolean(&[vr(&import, "spr_satisfied")], &mut ok)
        .unwrap();
    assert_eq!(ok, [1]);
    assert_eq!(
        count_logged(&name, "stability condition of the paper (eq 11-15) met"),
        1
    );
}

#[test]
fn set_debug_logging_switches_categories_off_and_on() {
    let import = import("AdaptiveController");
    let name = unique_name("dbg");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    // spr_check = warning makes Table 1's verdict a warning.
    inst.set_integer(&[vr(&import, "spr_check")], &[2]).unwrap();
    inst.set_debug_logging(false, &["logStatusWarning"])
        .unwrap();
    inst.enter_initialization_mode().unwrap();
    // The status still says Warning; only the message is switched off.
    assert!(matches!(
        inst.exit_initialization_mode(),
        Ok(Fmi2Res::Warning)
    ));
    assert!(
        !log_lines(&name)
            .iter()
            .any(|l| l.contains("stability condition"))
    );
    // Errors are always logged, whatever the categories.
    inst.set_debug_logging(false, &[]).unwrap();
    assert!(is_error(inst.set_real(&[vr(&import, "tau")], &[1.0])));
    assert_logged(
        &name,
        "a fixed parameter cannot change after initialization",
    );
    // Events come with debug logging on.
    inst.set_debug_logging(true, &["logEvents"]).unwrap();
    inst.reset().unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    assert_logged(&name, "AdaptiveController configured: case V");
}

#[test]
fn nonsense_parameters_are_refused_with_their_name() {
    let import = import("AdaptiveController");
    let cases: [(&str, f64, &str); 4] = [
        ("tau", 0.0, "tau = 0"),
        ("M0", 0.0, "M0 = 0"),
        ("Fs", 0.5, "Fs"),
        ("theta2_hat0", 0.0, "theta2_hat0"),
    ];
    for (param, value, needle) in cases {
        let name = unique_name("cparam");
        let mut inst = import.instantiate_cs(&name, false, true).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.set_real(&[vr(&import, param)], &[value]).unwrap();
        inst.enter_initialization_mode().unwrap();
        assert!(
            is_error(inst.exit_initialization_mode()),
            "{param} = {value} accepted"
        );
        assert_logged(&name, needle);
    }
    let name = unique_name("cset");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    let case = vr(&import, "case");
    assert!(is_error(inst.set_integer(&[case], &[7])));
    assert_logged(
        &name,
        "refused 'case' = 7: not an item of ControlCase (1 to 6)",
    );
    assert!(is_error(inst.set_real(&[vr(&import, "gamma1")], &[-1.0])));
    assert_logged(&name, "refused 'gamma1' = -1: below min = 0");
    assert!(is_error(inst.set_real(&[vr(&import, "k")], &[f64::NAN])));
    // Projection bounds the wrong way round are caught at initialization.
    inst.set_boolean(&[vr(&import, "theta1_projection")], &[1])
        .unwrap();
    inst.set_real(&[vr(&import, "theta1_min")], &[2.0]).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert!(is_error(inst.exit_initialization_mode()));
    assert_logged(&name, "theta1");
}

#[test]
fn u_has_direct_feedthrough_from_x_and_v() {
    let import = import("AdaptiveController");
    let mut inst = start(&import, &unique_name("feed"), &[]);
    let (x, v, u) = (vr(&import, "x"), vr(&import, "v"), vr(&import, "u"));
    inst.set_real(&[x, v], &[0.0, 0.0]).unwrap();
    let u0 = get(&mut inst, u);
    // Case V at t = 0: xd = 0, xd' = 0, M_hat = 1, w = 0. Raising x by 1 mm changes H(s) e by
    // Kp 1e-3 and F_hat by sigma1 (-k e) = -sigma1 1e-3: u = -Kp e - sigma1 k e.
    inst.set_real(&[x], &[1e-3]).unwrap();
    let du = get(&mut inst, u) - u0;
    let expected = -(3.0 + 316.22776601683796) * 1e-3;
    assert!(
        (du - expected).abs() < 1e-12,
        "du = {du}, expected {expected}"
    );
    // Raising v by 1 mm/s: -Kd dv, plus F_hat's sigma1 dv + sigma2 dv (z_hat = 0, so the
    // bristle term contributes nothing).
    inst.set_real(&[x, v], &[0.0, 1e-3]).unwrap();
    let du = get(&mut inst, u) - u0;
    let expected = (-6.0 + 316.22776601683796 + 0.4) * 1e-3;
    assert!(
        (du - expected).abs() < 1e-12,
        "du = {du}, expected {expected}"
    );
}

#[test]
fn a_failing_estimator_is_discarded_with_the_reason() {
    let import = import("AdaptiveController");
    let name = unique_name("cdiscard");
    let mut inst = import.instantiate_cs(&name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_real(&[vr(&import, "gamma2")], &[1e9]).unwrap();
    inst.set_boolean(&[vr(&import, "theta2_projection")], &[0])
        .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    // Without its projection (on by default), a huge adaptation gain with an acceleration that
    // contradicts the force drives theta2_hat (1/M_hat) negative within one step: M_hat must
    // stay positive.
    inst.set_real(&[vr(&import, "a"), vr(&import, "x")], &[-50.0, 0.5])
        .unwrap();
    let r = inst.do_step(0.0, 0.1, true);
    assert!(matches!(r, Err(Fmi2Error::Discard)), "{r:?}");
    assert_logged(&name, "discarded");
}

/// Both packaged FMUs in the closed loop for `t_end` seconds of the paper's scenario.
fn paper_run(
    case: ControlCase,
    h: f64,
    t_end: f64,
    extra: &[(&str, Value)],
) -> lugre_servo::master::closed_loop::Trace {
    let plant = Fmu::load(&fmu_path("LuGreMover")).unwrap();
    let controller = Fmu::load(&fmu_path("AdaptiveController")).unwrap();
    let mut setup = Setup::paper(case, h);
    setup.t_end = t_end;
    for (n, v) in extra {
        setup.controller.push(((*n).into(), *v));
    }
    cosimulate(&plant, &controller, &setup, &mut |_| {}).unwrap()
}

#[test]
fn co_simulation_at_1_ms_stays_close_to_the_continuous_loop() {
    for case in ControlCase::ALL {
        let trace = paper_run(case, 1e-3, 12.0, &[]);
        let d = lugre_servo::paper::deviation(&trace, case, 1e-3).unwrap();
        let irms = Summary::of(&trace);
        println!(
            "case {}: irms10 = {:.6}, IRMS(12 s) continuous {:.6} (co-simulation {:+.3} % from it), max |dx| = {:.2e} m",
            case.roman(),
            irms.irms10,
            d.irms30_continuous,
            100.0 * d.irms30_rel,
            d.max_abs_dx
        );
        assert!(d.irms30_rel.abs() < 0.01, "case {}: {d:?}", case.roman());
        assert!(d.max_abs_dx < 1e-3, "case {}: {d:?}", case.roman());
    }
}

#[test]
fn an_external_reference_sampled_from_the_same_sinusoid_gives_the_same_loop() {
    // The controller extends x_ref by v_ref and a_ref inside a step: O(h^3) from the internal one.
    let internal = paper_run(ControlCase::MassEstimator, 1e-3, 3.0, &[]);
    let plant = Fmu::load(&fmu_path("LuGreMover")).unwrap();
    let controller_fmu = Fmu::load(&fmu_path("AdaptiveController")).unwrap();
    let mut p = plant.start("plant", &[]).unwrap();
    let mut c = controller_fmu
        .start(
            "ctrl",
            &[("external_reference".into(), Value::Boolean(true))],
        )
        .unwrap();
    let pv = plant.reals(&["x", "v", "a"]).unwrap();
    let cin = controller_fmu
        .reals(&["x", "v", "a", "x_ref", "v_ref", "a_ref"])
        .unwrap();
    let cu = controller_fmu.reals(&["u"]).unwrap();
    let pu = plant.reals(&["u"]).unwrap();
    let (w, phase) = (0.1 * std::f64::consts::PI, 1.5 * std::f64::consts::PI);
    let mut worst = 0.0f64;
    for k in 0..=3000 {
        let t = k as f64 * 1e-3;
        let mut y = [0.0; 3];
        p.get_real(&pv[..2], &mut y[..2]).unwrap();
        let r = [
            1.0 + (w * t + phase).sin(),
            w * (w * t + phase).cos(),
            -w * w * (w * t + phase).sin(),
        ];
        c.set_real(
            &[cin[0], cin[1], cin[3], cin[4], cin[5]],
            &[y[0], y[1], r[0], r[1], r[2]],
        )
        .unwrap();
        let mut u = [0.0];
        c.get_real(&cu, &mut u).unwrap();
        p.set_real(&pu, &u).unwrap();
        p.get_real(&pv, &mut y).unwrap();
        c.set_real(&cin[2..3], &y[2..3]).unwrap();
        worst =
            worst.max((y[0] - internal.rows[k][lugre_servo::master::closed_loop::col("x")]).abs());
        if k < 3000 {
            p.do_step(t, 1e-3).unwrap();
            c.do_step(t, 1e-3).unwrap();
        }
    }
    println!("external vs internal reference: max |dx| = {worst:.3e} m");
    assert!(worst < 1e-6, "{worst}");
}
