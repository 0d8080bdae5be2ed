//! Tests of the controller against analytic results: the control laws at a given state, the
//! filters' step and ramp responses, observer convergence, the mass estimator's rate, projection,
//! error handling and determinism.

use super::*;
use crate::params::{MassRegressor, MeasurementHold, Projection};
use ode::OdeError;

/// Inputs with the external reference pinned at x, at rest: with the measurements held, e = 0
/// over the step.
fn pinned(x: f64, v: f64, a: f64) -> ControllerInputs {
    ControllerInputs {
        x,
        v,
        a,
        x_ref: x,
        v_ref: 0.0,
        a_ref: 0.0,
    }
}

/// A controller for synthetic constant inputs: external reference, measurements held.
fn external(params: ControllerParams) -> Controller {
    Controller::new(ControllerParams {
        external_reference: true,
        measurement_hold: MeasurementHold::Held,
        ..params
    })
    .unwrap()
}

fn run(c: &mut Controller, t0: f64, h: f64, n: usize, inputs: &ControllerInputs, u: f64) -> f64 {
    let mut t = t0;
    for _ in 0..n {
        c.step(t, h, inputs, u).unwrap();
        t += h;
    }
    t
}

#[test]
fn outputs_follow_each_case_formula() {
    let t = 3.7;
    let inputs = ControllerInputs {
        x: 0.42,
        v: 0.05,
        a: 0.1,
        ..Default::default()
    };
    let y = [2e-3, 1.2e-5, 0.6, 1.1e-5, 0.04, 0.8];
    // Independent evaluation of the paper's formulas.
    let (s0, s1, s2) = (1e5, 1e5_f64.sqrt(), 0.4);
    let w0 = 0.1 * std::f64::consts::PI;
    let ph = w0 * t + 1.5 * std::f64::consts::PI;
    let (xd, xd1, xd2) = (1.0 + ph.sin(), w0 * ph.cos(), -w0 * w0 * ph.sin());
    let (e, ed) = (inputs.x - xd, inputs.v - xd1);
    let h_e = 3.0 * e + 6.0 * ed + 4.0 * y[0];
    let g = 1.0 + 0.5 * (-(0.05_f64 / 1e-3).powi(2)).exp();
    let zd = 0.05 - y[2] * s0 * 0.05 / g * y[1] - 1.0 * e;
    let f_hat = s0 * y[1] + s1 * zd + s2 * 0.05;
    let expected = [
        (ControlCase::Pid, -h_e + xd2, 1.0),
        (ControlCase::FixedCompensator, -h_e + xd2 + f_hat, 1.0),
        (ControlCase::AdaptiveCompensator, -h_e + xd2 + f_hat, 1.0),
        (
            ControlCase::AdaptiveScaledGain,
            -h_e / 0.6 + xd2 + f_hat,
            1.0 / 0.6,
        ),
        (
            ControlCase::MassEstimator,
            (-h_e + xd2) / 0.8 + f_hat,
            1.0 / 0.8,
        ),
    ];
    for (case, u, m_hat) in expected {
        let mut c = Controller::new(ControllerParams {
            case,
            ..ControllerParams::default()
        })
        .unwrap();
        c.y = SVector::from(y);
        let out = c.outputs(t, &inputs);
        assert!(
            (out.u - u).abs() < 1e-12 * (1.0 + u.abs()),
            "{case:?}: {} vs {u}",
            out.u
        );
        assert!((out.e - e).abs() < 1e-15 && (out.x_ref - xd).abs() < 1e-15);
        let f_expected = if case == ControlCase::Pid { 0.0 } else { f_hat };
        assert!((out.F_hat - f_expected).abs() < 1e-12 * f_hat.abs());
        assert!((out.M_hat - m_hat).abs() < 1e-15);
        let m_filter = if case == ControlCase::MassEstimator {
            1.0 / 0.8
        } else {
            1.0
        };
        let z_m = y[3] - m_filter * (0.05 - y[4]) / s1;
        assert!((out.z_m - z_m).abs() < 1e-18, "{case:?}");
        assert_eq!(
            (out.z_hat, out.theta1_hat, out.theta2_hat),
            (y[1], y[2], y[5])
        );
    }
}

#[test]
fn u_f_and_a_f_step_responses_are_first_order() {
    // u held at U, v stepped to V from rest: u_f = U/sigma0 (1 - e^{-alpha t}),
    // a_f = (m V / sigma1) e^{-alpha t} (the step response of m s/(sigma1 s + sigma0)).
    let p = ControllerParams {
        case: ControlCase::FixedCompensator,
        ..ControllerParams::default()
    };
    let (s0, s1) = (p.sigma0, p.sigma1);
    let alpha = s0 / s1;
    let (u, v) = (2.5, 0.02);
    let mut c = external(p);
    let inputs = pinned(0.3, v, 0.0);
    let h = 2e-4;
    let mut t = 0.0;
    for _ in 0..50 {
        t = run(&mut c, t, h, 1, &inputs, u);
        let uf = c.states()[U_F];
        let uf_exact = u / s0 * (1.0 - (-alpha * t).exp());
        assert!(
            (uf - uf_exact).abs() <= 1e-5 * u / s0,
            "t = {t}: {uf} vs {uf_exact}"
        );
        let a_f = uf - c.outputs(t, &inputs).z_m;
        let a_f_exact = v / s1 * (-alpha * t).exp();
        assert!(
            (a_f - a_f_exact).abs() <= 1e-5 * v / s1,
            "t = {t}: {a_f} vs {a_f_exact}"
        );
    }
}

#[test]
fn a_f_of_a_sampled_ramp_reaches_the_filtered_acceleration() {
    // v_k = A t_k held over each step: d_k = v_k - q_k obeys d_{k+1} = A h + d_k E, E = e^{-alpha h},
    // so a_f -> (m/sigma1) A h / (1 - E), which tends to m A / sigma0 (the continuous ramp response)
    // as h -> 0.
    let p = ControllerParams {
        case: ControlCase::Pid,
        M0: 1.5,
        theta2_hat0: 1.0 / 1.5,
        ..ControllerParams::default()
    };
    let (s0, s1, m) = (p.sigma0, p.sigma1, p.M0);
    let alpha = s0 / s1;
    let (ramp, h) = (0.4, 5e-4);
    let mut c = external(p);
    let mut t = 0.0;
    for _ in 0..200 {
        c.step(t, h, &pinned(0.0, ramp * t, 0.0), 0.0).unwrap();
        t += h;
    }
    let a_f = -c.outputs(t, &pinned(0.0, ramp * t, 0.0)).z_m; // u_f = 0 with u = 0
    let e = (-alpha * h).exp();
    let sampled = m / s1 * ramp * h / (1.0 - e);
    assert!(
        (a_f - sampled).abs() <= 1e-6 * sampled,
        "{a_f} vs {sampled}"
    );
    let continuous = m * ramp / s0;
    assert!((sampled - continuous).abs() < 0.1 * continuous);
}

#[test]
fn observer_reaches_the_steady_state_friction_of_eq_7() {
    let p = ControllerParams {
        case: ControlCase::FixedCompensator,
        ..ControllerParams::default()
    };
    let f = NominalFriction::from_params(&p);
    for v in [0.01, -0.003, 0.2] {
        let mut c = external(p.clone());
        let inputs = pinned(0.5, v, 0.0);
        // Relaxation rate r = sigma0 |v| / g(v) >= 1e3 1/s here: 50 ms is > 50 time constants.
        let t = run(&mut c, 0.0, 1e-3, 50, &inputs, 0.0);
        let out = c.outputs(t, &inputs);
        let z_ss = f.g(v) * v.signum() / p.sigma0;
        assert!((out.z_hat - z_ss).abs() < 1e-6 * z_ss.abs(), "v = {v}");
        let f_ss = f.g(v) * v.signum() + p.sigma2 * v;
        assert!(
            (out.F_hat - f_ss).abs() < 1e-5 * f_ss.abs(),
            "v = {v}: {} vs {f_ss}",
            out.F_hat
        );
    }
}

#[test]
fn observer_tracks_the_bristle_state_of_a_simulated_plant() {
    // The true z follows eq 3 with the same (exact) parameters and the same held v; with e = 0
    // the observer error obeys z~' = -r(v) z~ and must vanish. The true z is advanced exactly:
    // for v held, z' = v - r z is linear, z+ = z_ss + (z - z_ss) e^{-r h}.
    let p = ControllerParams {
        case: ControlCase::FixedCompensator,
        ..ControllerParams::default()
    };
    let f = NominalFriction::from_params(&p);
    let mut c = external(p);
    let (h, mut t) = (1e-3, 0.0);
    let mut z = 1.2e-5; // true plant starts deflected, the observer at z_hat = 0
    let mut max_late_error: f64 = 0.0;
    for k in 0..2000 {
        let v = 0.05 + 0.2 * (2.0 * std::f64::consts::PI * t).sin();
        let inputs = pinned(1.0, v, 0.0);
        c.step(t, h, &inputs, 0.0).unwrap();
        let r = f.rate(v);
        z = if r > 0.0 {
            let z_ss = v / r;
            z_ss + (z - z_ss) * (-r * h).exp()
        } else {
            z + v * h
        };
        t += h;
        if k >= 1000 {
            max_late_error = max_late_error.max((c.states()[Z_HAT] - z).abs());
        }
    }
    // Initial error 1.2e-5; after 1 s it is at integration-error level.
    assert!(max_late_error < 1e-9, "{max_late_error}");
}

#[test]
fn mass_estimator_converges_at_the_rate_gamma2_phi_squared() {
    // v = 0, e = 0, z_hat = 0: F_hat = 0, so both regressors are phi = u. With a = theta2 phi
    // exactly, theta2_hat(t) = theta2 + (theta2_hat0 - theta2) exp(-gamma2 phi^2 t).
    for regressor in [MassRegressor::NetForce, MassRegressor::ControlInput] {
        let p = ControllerParams {
            case: ControlCase::MassEstimator,
            mass_regressor: regressor,
            ..ControllerParams::default()
        };
        let (gamma2, th0) = (p.gamma2, p.theta2_hat0);
        let mut c = external(p);
        let (theta2, phi) = (0.5, 1.5);
        let inputs = pinned(0.2, 0.0, theta2 * phi);
        let mut t = 0.0;
        for _ in 0..4 {
            t = run(&mut c, t, 0.01, 50, &inputs, phi);
            let exact = theta2 + (th0 - theta2) * (-gamma2 * phi * phi * t).exp();
            let th = c.states()[THETA2_HAT];
            assert!(
                (th - exact).abs() < 1e-6 * exact,
                "t = {t}: {th} vs {exact}"
            );
        }
        assert!((c.outputs(t, &inputs).M_hat - 1.0 / c.states()[THETA2_HAT]).abs() < 1e-15);
    }
}

#[test]
fn theta1_hat_settles_where_the_observer_agrees_with_the_filtered_model() {
    // v constant, e = 0: z_hat -> g(v)/(sigma0 theta1_hat) and z_m -> u/sigma0 (a_f -> 0).
    // Eq 17 stops when z_hat = z_m, i.e. theta1_hat = g(v)/u: u = g(v)/2 drives it to 2.
    let p = ControllerParams {
        case: ControlCase::AdaptiveCompensator,
        ..ControllerParams::default()
    };
    let g = NominalFriction::from_params(&p).g(0.3);
    let mut c = external(p.clone());
    let inputs = pinned(0.0, 0.3, 0.0);
    // Near the fixed point the rate is gamma1 r z_hat^2 / theta1_hat ~ 0.19 1/s: run 60 s.
    let t = run(&mut c, 0.0, 0.05, 1200, &inputs, g / 2.0);
    let th1 = c.states()[THETA1_HAT];
    assert!((th1 - 2.0).abs() < 1e-4, "{th1}");
    assert!((c.outputs(t, &inputs).z_m - c.states()[Z_HAT]).abs() < 1e-4 * c.states()[Z_HAT]);

    // The same drive with the projection on [0.5, 1.5] stops on the upper bound.
    let mut c = external(ControllerParams {
        theta1_projection: Projection {
            enabled: true,
            min: 0.5,
            max: 1.5,
        },
        ..p
    });
    let mut t = 0.0;
    let mut last = None;
    for _ in 0..1500 {
        last = Some(c.step(t, 0.01, &inputs, g / 2.0).unwrap());
        t += 0.01;
        let th1 = c.states()[THETA1_HAT];
        assert!((0.5..=1.5).contains(&th1), "{th1}");
    }
    assert_eq!(c.states()[THETA1_HAT], 1.5);
    assert!(last.unwrap().theta1_at_bound);
}

#[test]
fn projection_keeps_theta2_hat_in_its_bounds() {
    // a = 0.2 phi would drive theta2_hat to 0.2; the bounds stop it at 0.5.
    let p = ControllerParams {
        case: ControlCase::MassEstimator,
        theta2_projection: Projection {
            enabled: true,
            min: 0.5,
            max: 2.0,
        },
        ..ControllerParams::default()
    };
    let mut c = external(p);
    let inputs = pinned(0.0, 0.0, 0.2 * 2.0);
    let mut t = 0.0;
    for _ in 0..300 {
        let report = c.step(t, 0.01, &inputs, 2.0).unwrap();
        t += 0.01;
        let th2 = c.states()[THETA2_HAT];
        assert!((0.5..=2.0).contains(&th2), "{th2}");
        if th2 == 0.5 {
            assert!(report.theta2_at_bound);
        }
    }
    assert_eq!(c.states()[THETA2_HAT], 0.5);
    assert_eq!(c.outputs(t, &inputs).M_hat, 2.0);
}

#[test]
fn refused_and_failed_steps_leave_the_state_unchanged() {
    let mut c = Controller::new(ControllerParams {
        max_substeps: 2,
        ..ControllerParams::default()
    })
    .unwrap();
    let inputs = ControllerInputs {
        x: 0.1,
        v: 0.3,
        ..Default::default()
    };
    let before = c.clone();
    assert!(matches!(
        c.step(0.0, 0.0, &inputs, 1.0),
        Err(ControllerError::InvalidStep { .. })
    ));
    assert!(matches!(
        c.step(0.0, f64::NAN, &inputs, 1.0),
        Err(ControllerError::InvalidStep { .. })
    ));
    let bad = ControllerInputs {
        v: f64::INFINITY,
        ..inputs
    };
    let err = c.step(0.0, 1e-3, &bad, 1.0).unwrap_err();
    assert_eq!(err.to_string(), "input v = inf is not finite");
    // Two substeps cannot cover 10 s of a stiff observer.
    let err = c.step(0.0, 10.0, &inputs, 1.0).unwrap_err();
    assert!(matches!(
        err,
        ControllerError::Integration {
            source: OdeError::TooManySteps { .. },
            ..
        }
    ));
    assert_eq!(c, before);
}

#[test]
fn case_v_stops_when_the_mass_estimate_loses_its_sign() {
    // a = -phi drives theta2_hat toward -1 through 0 (without its projection, on by default).
    let unprojected = Projection {
        enabled: false,
        ..ControllerParams::DEFAULT.theta2_projection
    };
    let mut c = external(ControllerParams {
        case: ControlCase::MassEstimator,
        mass_regressor: MassRegressor::ControlInput,
        theta2_projection: unprojected,
        ..ControllerParams::default()
    });
    let inputs = pinned(0.0, 0.0, -2.0);
    let mut t = 0.0;
    let err = loop {
        let before = c.clone();
        match c.step(t, 0.05, &inputs, 2.0) {
            Ok(_) => t += 0.05,
            Err(e) => {
                assert_eq!(c, before);
                break e;
            }
        }
        assert!(t < 5.0, "theta2_hat never crossed zero");
    };
    assert!(matches!(
        err,
        ControllerError::NonPositiveEstimate {
            name: "theta2_hat",
            ..
        }
    ));
}

#[test]
fn case_v_with_its_default_projection_holds_the_mass_estimate_at_its_bound() {
    // The same drive as above: theta2_hat now stops at theta2_min = 0.1 (M_hat = 10 M0).
    let mut c = external(ControllerParams {
        case: ControlCase::MassEstimator,
        mass_regressor: MassRegressor::ControlInput,
        ..ControllerParams::default()
    });
    let t = run(&mut c, 0.0, 0.05, 100, &pinned(0.0, 0.0, -2.0), 2.0);
    assert!((t - 5.0).abs() < 1e-12);
    assert_eq!(c.states()[THETA2_HAT], 0.1);
    assert_eq!(c.outputs(t, &pinned(0.0, 0.0, -2.0)).M_hat, 10.0);
}

#[test]
fn steps_are_deterministic_and_clones_resume_identically() {
    let drive = |c: &mut Controller, k0: usize, k1: usize| {
        let h = 1e-3;
        for k in k0..k1 {
            let t = k as f64 * h;
            let inputs = ControllerInputs {
                x: 0.01 * t,
                v: 0.01 + 0.1 * (3.0 * t).sin(),
                a: 0.3 * (3.0 * t).cos(),
                ..Default::default()
            };
            let u = c.outputs(t, &inputs).u;
            c.step(t, h, &inputs, u).unwrap();
        }
    };
    let mut a = Controller::new(ControllerParams::default()).unwrap();
    let mut b = Controller::new(ControllerParams::default()).unwrap();
    drive(&mut a, 0, 300);
    let snapshot = a.clone();
    drive(&mut a, 300, 600);
    drive(&mut b, 0, 600);
    assert_eq!(a, b);
    let mut resumed = snapshot;
    drive(&mut resumed, 300, 600);
    assert_eq!(resumed, a);
    a.reset();
    assert_eq!(a, Controller::new(ControllerParams::default()).unwrap());
}

#[test]
fn external_sinusoid_reproduces_the_internal_reference() {
    let internal = ControllerParams::default();
    let mut a = Controller::new(internal.clone()).unwrap();
    let mut b = Controller::new(ControllerParams {
        external_reference: true,
        ..internal.clone()
    })
    .unwrap();
    let h = 1e-3;
    for k in 0..500 {
        let t = k as f64 * h;
        let rs = Reference::Sinusoid {
            offset: internal.ref_offset,
            amplitude: internal.ref_amplitude,
            omega: internal.ref_omega,
            phase: internal.ref_phase,
        }
        .at(t);
        let inputs = ControllerInputs {
            x: 0.9 * rs.xd,
            v: 0.9 * rs.xd_dot,
            a: 0.9 * rs.xd_ddot,
            x_ref: rs.xd,
            v_ref: rs.xd_dot,
            a_ref: rs.xd_ddot,
        };
        let (ua, ub) = (a.outputs(t, &inputs).u, b.outputs(t, &inputs).u);
        assert!((ua - ub).abs() < 1e-9, "t = {t}: {ua} vs {ub}");
        a.step(t, h, &inputs, ua).unwrap();
        b.step(t, h, &inputs, ub).unwrap();
    }
}

#[test]
fn extrapolated_measurements_make_the_step_size_irrelevant_for_quadratic_motion() {
    // x(t) = x0 + v0 t + a t^2/2 measured exactly: the Taylor extension reproduces it inside any
    // step, so one step of 0.2 s equals 200 steps of 1 ms fed with fresh samples (u held fixed).
    // With the measurements held instead, the two differ.
    let (x0, v0, acc, u) = (0.1, 0.02, 0.05, 1.3);
    let sample = |t: f64| ControllerInputs {
        x: x0 + v0 * t + 0.5 * acc * t * t,
        v: v0 + acc * t,
        a: acc,
        ..Default::default()
    };
    let gap = |hold: MeasurementHold| {
        let p = ControllerParams {
            measurement_hold: hold,
            rtol: 1e-9,
            ..ControllerParams::default()
        };
        let mut coarse = Controller::new(p.clone()).unwrap();
        coarse.step(0.0, 0.2, &sample(0.0), u).unwrap();
        let mut fine = Controller::new(p).unwrap();
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            fine.step(t, 1e-3, &sample(t), u).unwrap();
        }
        let (a, b) = (coarse.states(), fine.states());
        let scale = [1e-4, 1e-5, 1.0, 1e-5, 1e-3, 1.0];
        (0..N)
            .map(|i| ((a[i] - b[i]) / scale[i]).abs())
            .fold(0.0, f64::max)
    };
    let extrapolated = gap(MeasurementHold::Extrapolated);
    let held = gap(MeasurementHold::Held);
    assert!(extrapolated < 1e-4, "{extrapolated}");
    assert!(held > 1e3 * extrapolated, "{held} vs {extrapolated}");
}

#[test]
fn case_vi_outputs_after_a_step_are_those_of_its_end() {
    let inputs = ControllerInputs {
        x: 0.42,
        v: 0.05,
        a: 0.3,
        ..Default::default()
    };
    let (t_k, h) = (5.3, 1e-3);
    let mut vi = Controller::new(ControllerParams {
        case: ControlCase::MassFrictionEstimator,
        ..Default::default()
    })
    .unwrap();
    let u = vi.outputs(t_k, &inputs).u;
    vi.step(t_k, h, &inputs, u).unwrap();
    // x and v extended over the step as it integrated them: x + v h + a h^2/2, v + a h.
    let end = ControllerInputs {
        x: 0.42 + 0.05 * h + 0.15 * h * h,
        v: 0.05 + 0.3 * h,
        ..inputs
    };
    let after = vi.outputs_after_step(t_k + h, &inputs, t_k, &inputs);
    let direct = vi.outputs(t_k + h, &end);
    assert!((after.u - direct.u).abs() <= 1e-12 * direct.u.abs().max(1.0));
    assert!((after.e - direct.e).abs() <= 1e-15);
    // The measurement a step old is short by v h in x: through sigma1 k e and the PD terms its
    // u differs from the end's by about (sigma1 k + M_hat Kp) v h + (sigma1 + M_hat Kd) a h.
    let stale = vi.outputs(t_k + h, &inputs).u;
    assert!(
        (stale - after.u).abs() > 0.05 * h * 300.0,
        "{stale} vs {}",
        after.u
    );
    // Cases I-V keep the outputs of the inputs as set.
    let mut v = Controller::new(ControllerParams::default()).unwrap();
    let u = v.outputs(t_k, &inputs).u;
    v.step(t_k, h, &inputs, u).unwrap();
    assert_eq!(
        v.outputs_after_step(t_k + h, &inputs, t_k, &inputs),
        v.outputs(t_k + h, &inputs)
    );
}

/// After a step, each input is extended or taken as set on its own: a set `a` (which no output
/// depends on) moves nothing, a set x moves e to the new x, and a master that sets every input
/// anew gets exactly the outputs of those inputs.
#[test]
fn case_vi_outputs_after_a_step_extend_each_input_not_set_anew() {
    for external_reference in [false, true] {
        let stepped = ControllerInputs {
            x: 0.42,
            v: 0.05,
            a: 0.3,
            x_ref: 0.4,
            v_ref: 0.06,
            a_ref: -0.2,
        };
        let (t_k, h) = (5.3, 1e-3);
        let mut vi = Controller::new(ControllerParams {
            case: ControlCase::MassFrictionEstimator,
            external_reference,
            ..Default::default()
        })
        .unwrap();
        let u = vi.outputs(t_k, &stepped).u;
        vi.step(t_k, h, &stepped, u).unwrap();
        let t = t_k + h;
        let after = |now: &ControllerInputs| vi.outputs_after_step(t, now, t_k, &stepped);
        let none_set = after(&stepped);
        let a_set = after(&ControllerInputs { a: 7.0, ..stepped });
        assert_eq!(a_set, none_set, "external_reference = {external_reference}");
        let x_set = after(&ControllerInputs { x: 0.5, ..stepped });
        assert_eq!(x_set.e, 0.5 - none_set.x_ref);
        assert_ne!(x_set.u, none_set.u);
        let fresh = ControllerInputs {
            x: 0.43,
            v: 0.051,
            a: 0.2,
            x_ref: 0.41,
            v_ref: 0.061,
            a_ref: -0.21,
        };
        assert_eq!(after(&fresh), vi.outputs(t, &fresh));
    }
}
