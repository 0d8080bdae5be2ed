//! The controller FMU alone under any finite inputs (issue 9): random input sequences (values
//! far outside the declared ranges, steps, sign flips, constant zero, white noise, x, v and a
//! inconsistent with each other) at random communication steps from 1e-5 s to 1 s, cases I-VI,
//! driven in-process through the exported C functions. Every call must return fmi2OK and every
//! output must be finite and inside the bounds the protection guarantees.
//!
//! Cases: `PROPTEST_CASES`, or [`DEFAULT_CASES`] (what CI runs, ~10-20 s in a debug build).
//! Longer: `PROPTEST_CASES=100000 cargo test --release --test controller_inputs -- --nocapture`.

mod common;

use fmu_controller::params::ControllerParams;
use fmu_controller::protection;
use fmu_controller::variables::ControllerVar as C;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use std::cell::Cell;
use std::time::Instant;

const DEFAULT_CASES: u32 = 1000;

/// The C ABI calls of this test, in one place (the exported functions, in-process).
mod ffi {
    use fmi2_slave::sys::*;
    use fmi2_slave::{Model, abi};
    use fmu_controller::AdaptiveController as M;
    use std::ffi::CString;

    pub struct Instance(fmi2Component);

    impl Instance {
        /// Instantiated with debug logging on, experiment set up from t = 0 (no stop time).
        pub fn new(name: &str) -> Instance {
            let cb = super::common::raw::callbacks();
            let n = CString::new(name).unwrap();
            let g = CString::new(M::info().guid.as_str()).unwrap();
            // SAFETY: NUL-terminated strings and a callback struct that outlive the call.
            let c = unsafe {
                abi::instantiate::<M>(n.as_ptr(), fmi2Type_fmi2CoSimulation, g.as_ptr(), &cb, 1)
            };
            assert!(!c.is_null(), "instantiate {name}");
            // SAFETY: `c` is the live instance just made.
            let status = unsafe { abi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0) };
            assert_eq!(status, fmi2Status_fmi2OK);
            Instance(c)
        }

        pub fn set_integer(&self, vr: u32, value: i32) -> fmi2Status {
            // SAFETY: a live instance (freed only on drop); every pointer is to a local of the
            // length passed.
            unsafe { abi::set_integer::<M>(self.0, &vr, 1, &value) }
        }

        pub fn set_boolean(&self, vr: u32, value: bool) -> fmi2Status {
            let b = fmi2Boolean::from(value);
            // SAFETY: a live instance (freed only on drop); every pointer is to a local of the
            // length passed.
            unsafe { abi::set_boolean::<M>(self.0, &vr, 1, &b) }
        }

        pub fn get_boolean(&self, vr: u32) -> (fmi2Status, bool) {
            let mut b: fmi2Boolean = 0;
            // SAFETY: a live instance and one writable Boolean.
            let s = unsafe { abi::get_boolean::<M>(self.0, &vr, 1, &mut b) };
            (s, b != 0)
        }

        pub fn enter_initialization_mode(&self) -> fmi2Status {
            // SAFETY: a live instance (freed only on drop); every pointer is to a local of the
            // length passed.
            unsafe { abi::enter_initialization_mode::<M>(self.0) }
        }

        pub fn exit_initialization_mode(&self) -> fmi2Status {
            // SAFETY: a live instance (freed only on drop); every pointer is to a local of the
            // length passed.
            unsafe { abi::exit_initialization_mode::<M>(self.0) }
        }

        pub fn set(&self, vrs: &[u32], xs: &[f64]) -> fmi2Status {
            // SAFETY: a live instance (freed only on drop); every pointer is to a local of the
            // length passed.
            unsafe { abi::set_real::<M>(self.0, vrs.as_ptr(), vrs.len(), xs.as_ptr()) }
        }

        pub fn get(&self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
            // SAFETY: a live instance (freed only on drop); every pointer is to a local of the
            // length passed.
            unsafe { abi::get_real::<M>(self.0, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        }

        pub fn step(&self, t: f64, h: f64) -> fmi2Status {
            // SAFETY: a live instance (freed only on drop); every pointer is to a local of the
            // length passed.
            unsafe { abi::do_step::<M>(self.0, t, h, 1) }
        }
    }

    impl Drop for Instance {
        fn drop(&mut self) {
            // SAFETY: a live instance (freed only on drop); every pointer is to a local of the
            // length passed.
            unsafe { abi::free_instance::<M>(self.0) };
        }
    }
}

const OK: fmi2_slave::sys::fmi2Status = fmi2_slave::sys::fmi2Status_fmi2OK;

/// One input value: how it is made from the previous one and a random number.
#[derive(Clone, Copy, Debug)]
enum Draw {
    /// Inside the scenario's range times `scale` (white noise when repeated).
    Noise(f64),
    /// Far out: +-10^k, k in [3, 300].
    Far(i32, bool),
    Zero,
    /// The previous value with its sign flipped.
    Flip,
    /// The previous value again.
    Hold,
}

fn draw() -> impl Strategy<Value = Draw> {
    prop_oneof![
        4 => (-1.0f64..1.0).prop_map(Draw::Noise),
        2 => (-20.0f64..20.0).prop_map(Draw::Noise),
        1 => (3i32..=300, any::<bool>()).prop_map(|(k, s)| Draw::Far(k, s)),
        1 => Just(Draw::Zero),
        1 => Just(Draw::Flip),
        2 => Just(Draw::Hold),
    ]
}

fn apply(d: Draw, previous: f64, nominal: f64) -> f64 {
    match d {
        Draw::Noise(s) => s * nominal,
        Draw::Far(k, s) => (if s { 1.0 } else { -1.0 }) * 10f64.powi(k),
        Draw::Zero => 0.0,
        Draw::Flip => -previous,
        Draw::Hold => previous,
    }
}

/// One case: the controller's configuration and its input sequence.
#[derive(Clone, Debug)]
struct Case {
    case: i32,
    regressor: i32,
    hold: i32,
    external_reference: bool,
    /// (log10 h, draws for x, v, a, x_ref, v_ref, a_ref) per step.
    steps: Vec<(f64, [Draw; 6])>,
}

fn case() -> impl Strategy<Value = Case> {
    let step = (-5.0f64..=0.0, proptest::array::uniform6(draw()));
    (
        1i32..=6,
        1i32..=2,
        1i32..=2,
        any::<bool>(),
        proptest::collection::vec(step, 1..25),
    )
        .prop_map(|(case, regressor, hold, external_reference, steps)| Case {
            case,
            regressor,
            hold,
            external_reference,
            steps,
        })
}

/// What the runs saw, over all cases.
#[derive(Default)]
struct Totals {
    cases: Cell<u64>,
    /// Of them case VI's, and their doSteps.
    vi_cases: Cell<u64>,
    vi_steps: Cell<u64>,
    calls: Cell<u64>,
    steps: Cell<u64>,
    max_abs_u: Cell<f64>,
    simulated: Cell<f64>,
}

const OUTPUTS: [C; 9] = [
    C::U,
    C::E,
    C::Xd,
    C::FHat,
    C::ZHat,
    C::Theta1Hat,
    C::Theta2Hat,
    C::MHat,
    C::ZM,
];

/// The bounds every output of `case` keeps with the default protection, derived from its
/// parameters.
fn bounds(case: i32) -> [(f64, f64); 9] {
    let p = ControllerParams::default();
    if case == 6 {
        return case_vi_bounds(&p);
    }
    let pr = p.protection;
    let z_max = protection::z_hat_bound(&p);
    let (t1, t2) = (p.theta1_projection, p.theta2_projection);
    // |xd| <= x_max (external) or 2 m (internal); |e| <= |x| + |xd|.
    let e_max = 2.0 * pr.x_max;
    // Inside a step v may reach v_max + a_max h (h <= 1 s): r <= sigma0 v / Fc.
    let v_in = pr.v_max + pr.a_max;
    let r_max = p.sigma0 * v_in / p.Fc;
    let zd_max = v_in + t1.max * r_max * z_max + p.k * e_max;
    let f_hat = p.sigma0 * z_max + p.sigma1 * zd_max + p.sigma2 * pr.v_max;
    // z_m = u_f - a_f, |u_f| <= u_max / sigma0, |a_f| <= M_hat_max 2 v_in / sigma1.
    let m_max = 1.0 / t2.min.min(t1.min);
    let z_m = pr.u_max / p.sigma0 + m_max * 2.0 * v_in / p.sigma1;
    [
        (-pr.u_max, pr.u_max),
        (-e_max, e_max),
        (-pr.x_max, pr.x_max),
        (-f_hat, f_hat),
        (-z_max, z_max),
        (t1.min, t1.max),
        (t2.min, t2.max),
        (p.M0 * t1.min.min(t2.min), m_max * p.M0),
        (-z_m, z_m),
    ]
}

/// Case VI: theta1_hat = M0 / (kF_hat M_hat) and theta2_hat = 1 / M_hat from the projected
/// estimates, z_m = 0; the observer's rate bound as in the other cases with that theta1_hat.
fn case_vi_bounds(p: &ControllerParams) -> [(f64, f64); 9] {
    let (pr, vi) = (p.protection, p.vi);
    let z_max = protection::z_hat_bound(p);
    let e_max = 2.0 * pr.x_max;
    let v_in = pr.v_max + pr.a_max;
    let r_max = p.sigma0 * v_in / p.Fc;
    let t1 = (p.M0 / (vi.kF_max * vi.M_max), p.M0 / (vi.kF_min * vi.M_min));
    let zd_max = v_in + t1.1 * r_max * z_max + p.k * e_max;
    let f_hat = p.sigma0 * z_max + p.sigma1 * zd_max + p.sigma2 * pr.v_max;
    [
        (-pr.u_max, pr.u_max),
        (-e_max, e_max),
        (-pr.x_max, pr.x_max),
        (-f_hat, f_hat),
        (-z_max, z_max),
        t1,
        (1.0 / vi.M_max, 1.0 / vi.M_min),
        (vi.M_min, vi.M_max),
        (0.0, 0.0),
    ]
}

fn run_case(c: &Case, totals: &Totals) -> Result<(), TestCaseError> {
    let name = common::unique_name("ctrl");
    let fmu = ffi::Instance::new(&name);
    let calls = Cell::new(0u64);
    let check = |what: &str, s: fmi2_slave::sys::fmi2Status| -> Result<(), TestCaseError> {
        calls.set(calls.get() + 1);
        prop_assert_eq!(s, OK, "{} returned {}", what, s);
        Ok(())
    };
    check("set case", fmu.set_integer(C::Case.vr(), c.case))?;
    check(
        "set mass_regressor",
        fmu.set_integer(C::MassRegressor.vr(), c.regressor),
    )?;
    check(
        "set measurement_hold",
        fmu.set_integer(C::MeasurementHold.vr(), c.hold),
    )?;
    check(
        "set external_reference",
        fmu.set_boolean(C::ExternalReference.vr(), c.external_reference),
    )?;
    check("enter init", fmu.enter_initialization_mode())?;
    check("exit init", fmu.exit_initialization_mode())?;
    let nominal = [1.0, 0.3, 1.0, 1.0, 0.3, 0.1];
    let inputs = [C::X, C::Vel, C::A, C::XRef, C::VRef, C::ARef].map(C::vr);
    let out_vrs = OUTPUTS.map(C::vr);
    let bounds = bounds(c.case);
    let (mut values, mut t) = ([0.0; 6], 0.0);
    for (log_h, draws) in &c.steps {
        for i in 0..6 {
            values[i] = apply(draws[i], values[i], nominal[i]);
        }
        // The master's order: x, v and the reference, then u, then a.
        check(
            "set x, v, ref",
            fmu.set(&[inputs[0], inputs[1]], &values[..2]),
        )?;
        check("set ref", fmu.set(&inputs[3..], &values[3..]))?;
        let mut u = [0.0];
        check("get u", fmu.get(&[C::U.vr()], &mut u))?;
        check("set a", fmu.set(&[inputs[2]], &values[2..3]))?;
        let h = 10f64.powf(*log_h);
        check(
            &format!("doStep t = {t}, h = {h}, inputs {values:?}"),
            fmu.step(t, h),
        )?;
        t += h;
        let mut out = [0.0; 9];
        check("get outputs", fmu.get(&out_vrs, &mut out))?;
        for (k, (&y, &(lo, hi))) in out.iter().zip(&bounds).enumerate() {
            prop_assert!(
                y.is_finite() && y >= lo && y <= hi,
                "{:?} = {} outside [{}, {}] at t = {}",
                OUTPUTS[k],
                y,
                lo,
                hi,
                t
            );
        }
        totals
            .max_abs_u
            .set(totals.max_abs_u.get().max(out[0].abs()));
        totals.steps.set(totals.steps.get() + 1);
    }
    totals.cases.set(totals.cases.get() + 1);
    if c.case == 6 {
        totals.vi_cases.set(totals.vi_cases.get() + 1);
        totals
            .vi_steps
            .set(totals.vi_steps.get() + c.steps.len() as u64);
    }
    totals.calls.set(totals.calls.get() + calls.get());
    totals.simulated.set(totals.simulated.get() + t);
    // Each cause is logged once: no line twice.
    let lines = common::take_log_lines(&name);
    for (i, l) in lines.iter().enumerate() {
        prop_assert!(!lines[..i].contains(l), "logged twice: {}", l);
    }
    Ok(())
}

#[test]
fn any_finite_inputs_give_ok_and_bounded_outputs() {
    let cases = match std::env::var("PROPTEST_CASES") {
        Ok(n) => n.parse().expect("PROPTEST_CASES is a number"),
        Err(_) => DEFAULT_CASES,
    };
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let totals = Totals::default();
    let t0 = Instant::now();
    let result = runner.run(&case(), |c| run_case(&c, &totals));
    println!(
        "controller_inputs: {} cases ({} of case VI, {} doSteps), {} FMI calls, {} doSteps over \
         {:.3e} s simulated in {:.1} s; every call fmi2OK; largest |u| = {:.6e} N",
        totals.cases.get(),
        totals.vi_cases.get(),
        totals.vi_steps.get(),
        totals.calls.get(),
        totals.steps.get(),
        totals.simulated.get(),
        t0.elapsed().as_secs_f64(),
        totals.max_abs_u.get()
    );
    result.unwrap();
}

/// A default configuration, alone, with its default inputs (x = v = a = 0): the run of issue 9
/// that reached u = 1.8e63 by t = 1.28 s and failed. Now every call is fmi2OK for 30 s, the SPR
/// verdict is data, and u settles where the PID pulls a mover stuck at x = 0 toward xd.
#[test]
fn a_default_run_alone_is_ok_from_every_call() {
    let fmu = ffi::Instance::new(&common::unique_name("alone"));
    assert_eq!(fmu.enter_initialization_mode(), OK);
    let mut spr = [0.0; 3];
    let spr_vrs = [C::SprMinReG.vr(), C::SprWorstOmega.vr(), C::ZHatMax.vr()];
    assert_eq!(fmu.get(&spr_vrs, &mut spr), OK);
    assert_eq!(fmu.get_boolean(C::SprSatisfied.vr()), (OK, false));
    assert!(
        (spr[0] + 1607.0).abs() < 1.0 && (spr[1] - 4.57).abs() < 0.01,
        "{spr:?}"
    );
    assert!((spr[2] - 1.5e-4).abs() < 1e-12, "{spr:?}");
    assert_eq!(fmu.exit_initialization_mode(), OK);
    let (h, mut max_u) = (1e-3, 0.0f64);
    let mut out = [0.0; 9];
    for k in 0..30_000 {
        assert_eq!(fmu.step(k as f64 * h, h), OK, "step {k}");
        assert_eq!(fmu.get(&OUTPUTS.map(C::vr), &mut out), OK);
        max_u = max_u.max(out[0].abs());
    }
    println!("alone, 30 s: max |u| = {max_u}, outputs at 30 s {out:?}");
    assert!(out.iter().all(|y| y.is_finite()));
    assert!(max_u <= ControllerParams::default().protection.u_max);
}
