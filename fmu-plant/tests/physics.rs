//! The plant against the paper's physics: steady-state friction (eq 7), break-away near Fs with
//! presliding before it, sticking, the normal-force scale theta = M0/M, the load-step split,
//! direct feedthrough of u into a, and the error paths.

use fmu_plant::load::{LoadSchedule, LoadStep};
use fmu_plant::lugre::LugreParams;
use fmu_plant::model::{Plant, PlantError, PlantParams};
use ode::OdeError;

fn no_load() -> PlantParams {
    PlantParams {
        load: LoadSchedule::NONE,
        ..PlantParams::default()
    }
}

#[test]
fn steady_sliding_matches_eq_7() {
    let lugre = LugreParams::default();
    for &(v_star, m_ext) in &[
        (0.5, 0.0),
        (-0.2, 0.0),
        (1e-3, 0.0),
        (-3e-3, 0.0),
        (0.05, 1.0), // M = 2, theta = 1/2: the steady state of eq 5 scales g by 1/theta
    ] {
        let theta = 1.0 / (1.0 + m_ext);
        let params = PlantParams {
            v0: v_star,
            z0: lugre.steady_state_z(theta, v_star),
            ..no_load()
        };
        let f_ss = if m_ext == 0.0 {
            lugre.steady_state_friction(v_star) // eq 7 as printed
        } else {
            lugre.steady_state_friction_scaled(theta, v_star)
        };
        let mut plant = Plant::new(params, 0.0, m_ext).unwrap();
        let h = 1e-3;
        for k in 0..2000 {
            let t = k as f64 * h;
            plant.step(t, h, f_ss, m_ext).unwrap();
            let o = plant.outputs(t + h, f_ss, m_ext);
            assert!(
                (o.v - v_star).abs() <= 1e-9 * v_star.abs().max(1e-3),
                "v* = {v_star}: v = {} at t = {}",
                o.v,
                t + h
            );
            assert!(
                (o.friction - f_ss).abs() < 1e-7,
                "F = {} vs Fss = {f_ss}",
                o.friction
            );
            assert!(o.a.abs() < 1e-7);
        }
        let x = plant.state()[0];
        assert!(
            (x - 2.0 * v_star).abs() < 1e-8 * v_star.abs().max(1e-3),
            "x = {x}"
        );
    }
}

/// Ramp u = 0.1 t from rest; returns (peak friction before sliding, presliding samples (u, x)).
fn ramp_breakaway(m_ext: f64) -> (f64, Vec<(f64, f64)>, f64) {
    let mut plant = Plant::new(no_load(), 0.0, m_ext).unwrap();
    let h = 1e-3;
    let (mut peak, mut samples, mut t_slide) = (0.0f64, Vec::new(), f64::NAN);
    for k in 0..40_000 {
        let t = k as f64 * h;
        let u = 0.1 * t;
        plant.step(t, h, u, m_ext).unwrap();
        let o = plant.outputs(t + h, u, m_ext);
        peak = peak.max(o.friction);
        if k % 1000 == 999 {
            samples.push((u, o.x));
        }
        if o.v > 0.01 {
            t_slide = t + h;
            break;
        }
    }
    (peak, samples, t_slide)
}

#[test]
fn breakaway_near_fs_after_presliding() {
    let lugre = LugreParams::default();
    let (peak, samples, t_slide) = ramp_breakaway(0.0);
    assert!(t_slide.is_finite(), "no break-away");
    assert!(
        (peak - lugre.fs).abs() < 0.03 * lugre.fs,
        "break-away force {peak} vs Fs = {}",
        lugre.fs
    );
    // Before it: presliding, x on the scale u / sigma0 (a stiff spring, micrometres).
    for &(u, x) in samples.iter().filter(|(u, _)| *u <= 1.25) {
        let ratio = x * lugre.sigma0 / u;
        assert!(
            (1.0..3.0).contains(&ratio),
            "u = {u}: x = {x:e}, x sigma0 / u = {ratio}"
        );
    }
}

#[test]
fn breakaway_scales_with_normal_force() {
    // M = 2 M0: theta = 1/2, the break-away force doubles (the paper's normal-force effect).
    let lugre = LugreParams::default();
    let (peak, _, t_slide) = ramp_breakaway(1.0);
    assert!(t_slide.is_finite(), "no break-away");
    assert!(
        (peak - 2.0 * lugre.fs).abs() < 0.03 * 2.0 * lugre.fs,
        "break-away force {peak} vs 2 Fs"
    );
}

#[test]
fn sticks_below_coulomb_level() {
    let lugre = LugreParams::default();
    let mut plant = Plant::new(no_load(), 0.0, 0.0).unwrap();
    let (h, u) = (1e-3, 0.9 * lugre.fc);
    for k in 0..5000 {
        plant.step(k as f64 * h, h, u, 0.0).unwrap();
    }
    let o = plant.outputs(5.0, u, 0.0);
    // LuGre creeps under a constant force below Fs (its known drift: the bristle relaxes at a
    // rate proportional to |v|, so v decays slowly rather than vanishing): x stays on the
    // presliding scale of a few Fs / sigma0, micrometres, instead of sliding away.
    assert!(
        o.x > 0.0 && o.x < 10.0 * lugre.fs / lugre.sigma0,
        "x = {:e}",
        o.x
    );
    assert!(o.v.abs() < 1e-5, "v = {:e}", o.v);
    assert!(
        (o.friction - u).abs() < 1e-3,
        "F = {} balances u = {u}",
        o.friction
    );
}

/// xorshift64*: a deterministic generator for the property tests (no dependency needed).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

#[test]
fn theta_is_m0_over_m_property() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut checked = 0;
    while checked < 2000 {
        let m0 = rng.range(0.1, 10.0);
        let load = LoadSchedule {
            steps: [
                LoadStep {
                    time: rng.range(-5.0, 40.0),
                    mass: rng.range(-2.0, 5.0),
                },
                LoadStep {
                    time: rng.range(-5.0, 40.0),
                    mass: if rng.next() < 0.2 {
                        0.0
                    } else {
                        rng.range(-2.0, 5.0)
                    },
                },
            ],
        };
        let m_ext = rng.range(-1.0, 3.0);
        let params = PlantParams {
            m0,
            load,
            ..PlantParams::default()
        };
        let Ok(plant) = Plant::new(params, 0.0, m_ext) else {
            continue; // a draw with a non-positive mass stage: rejected, as it must be
        };
        for _ in 0..5 {
            let t = rng.range(-10.0, 50.0);
            let expected_mass = m0
                + load
                    .steps
                    .iter()
                    .filter(|s| s.mass != 0.0 && t >= s.time)
                    .map(|s| s.mass)
                    .sum::<f64>()
                + m_ext;
            let o = plant.outputs(t, 0.3, m_ext);
            assert!(expected_mass > 0.0);
            assert_eq!(o.mass, expected_mass);
            assert_eq!(o.theta, m0 / expected_mass);
            let d = plant.dynamics(t, 0.3, m_ext);
            assert_eq!((d.mass, d.theta), (o.mass, o.theta));
        }
        checked += 1;
    }
}

#[test]
fn invalid_mass_stages_are_rejected() {
    let params = PlantParams {
        load: LoadSchedule {
            steps: [
                LoadStep {
                    time: 1.0,
                    mass: -0.5,
                },
                LoadStep {
                    time: 2.0,
                    mass: -0.6,
                },
            ],
        },
        ..PlantParams::default()
    };
    let msg = Plant::new(params, 0.0, 0.0).unwrap_err();
    assert!(msg.contains("must stay > 0"), "{msg}");
    // m_ext that makes the mass negative during a step.
    let mut plant = Plant::new(PlantParams::default(), 0.0, 0.0).unwrap();
    let before = plant.clone();
    let r = plant.step(0.0, 1e-3, 0.0, -1.5);
    assert!(
        matches!(r, Err(PlantError::NonPositiveMass { .. })),
        "{r:?}"
    );
    assert_eq!(plant, before);
}

#[test]
fn load_step_splits_the_interval_exactly() {
    // One step across t = 10 equals stepping to 10 and on: the mass changes at 10 exactly.
    let run = |split: bool| {
        let params = PlantParams::default();
        let mut plant = Plant::new(params, 0.0, 0.0).unwrap();
        let mut t = 0.0;
        let u = |t: f64| 2.0 * (0.5 * std::f64::consts::PI * t).sin() + 1.2;
        while t < 9.995 - 1e-9 {
            plant.step(t, 5e-3, u(t), 0.0).unwrap();
            t += 5e-3;
        }
        let u0 = u(t);
        let report = if split {
            let a = plant.step(t, 10.0 - t, u0, 0.0).unwrap();
            let b = plant.step(10.0, t + 1e-2 - 10.0, u0, 0.0).unwrap();
            assert_eq!((a.load_events, b.load_events), (1, 0));
            b
        } else {
            let r = plant.step(t, 1e-2, u0, 0.0).unwrap();
            assert_eq!(r.segments, 2, "split at the load step inside");
            assert_eq!(r.load_events, 1);
            r
        };
        (plant.state(), report, plant.outputs(t + 1e-2, u0, 0.0))
    };
    let (a, _, out_a) = run(false);
    let (b, _, _) = run(true);
    assert!(
        (a[0] - b[0]).abs() < 1e-10 && (a[1] - b[1]).abs() < 1e-10,
        "{a:?} vs {b:?}"
    );
    assert_eq!(out_a.mass, 2.0);
    assert_eq!(out_a.theta, 0.5);
    // The moving mover was really moving: the test would be empty otherwise.
    assert!(a[1].abs() > 1e-3, "v = {}", a[1]);
}

#[test]
fn mass_at_exactly_the_step_time_is_the_new_one() {
    let plant = Plant::new(PlantParams::default(), 0.0, 0.0).unwrap();
    assert_eq!(plant.mass_at(10.0, 0.0), 2.0);
    // Reached to the tolerance of time comparisons, 1e-9 max(1, |t|): a master that adds up
    // 1 ms steps arrives at 9.999999999999897.
    assert_eq!(plant.mass_at(9.999_999_999_999_897, 0.0), 2.0);
    assert_eq!(plant.mass_at(10.0 - 1e-12, 0.0), 2.0);
    assert_eq!(plant.mass_at(10.0 - 2e-8, 0.0), 1.0);
    assert_eq!(plant.mass_at(20.0, 0.0), 3.0);
    assert_eq!(plant.theta_at(25.0, 0.0), 1.0 / 3.0);
}

#[test]
fn acceleration_has_direct_feedthrough_from_u() {
    let mut plant = Plant::new(PlantParams::default(), 0.0, 0.0).unwrap();
    plant.step(0.0, 0.01, 1.0, 0.0).unwrap();
    let a1 = plant.outputs(0.01, 1.0, 0.0);
    let a2 = plant.outputs(0.01, 3.0, 0.0);
    assert_eq!(
        (a1.x, a1.v, a1.z, a1.friction),
        (a2.x, a2.v, a2.z, a2.friction)
    );
    assert!((a2.a - a1.a - 2.0 / a1.mass).abs() < 1e-12);
    // a = (u - F) / M with the state's friction.
    assert!((a1.a - (1.0 - a1.friction) / a1.mass).abs() < 1e-15);
}

#[test]
fn bad_inputs_are_errors_and_leave_the_state() {
    let mut plant = Plant::new(PlantParams::default(), 0.0, 0.0).unwrap();
    plant.step(0.0, 1e-3, 2.0, 0.0).unwrap();
    let before = plant.clone();
    for (t, h, u, m) in [
        (1e-3, 1e-3, f64::NAN, 0.0),
        (1e-3, f64::INFINITY, 1.0, 0.0),
        (1e-3, -1e-3, 1.0, 0.0),
        (f64::NAN, 1e-3, 1.0, 0.0),
        (1e-3, 1e-3, 1.0, f64::NAN),
    ] {
        let r = plant.step(t, h, u, m);
        assert!(
            matches!(r, Err(PlantError::InvalidArgument { .. })),
            "{r:?}"
        );
        assert!(!r.unwrap_err().to_string().is_empty());
        assert_eq!(plant, before);
    }
    // h = 0 is a no-op.
    assert_eq!(plant.step(1e-3, 0.0, 1.0, 0.0).unwrap().substeps(), 0);
    assert_eq!(plant, before);
}

#[test]
fn work_is_bounded_by_max_substeps() {
    let params = PlantParams {
        max_substeps: 3,
        ..PlantParams::default()
    };
    let mut plant = Plant::new(params, 0.0, 0.0).unwrap();
    let before = plant.clone();
    // Break-away, reversals and a load step in one long step: far more than 3 substeps.
    let r = plant.step(9.0, 2.0, 4.0, 0.0);
    match &r {
        Err(PlantError::Solver {
            error: OdeError::TooManySteps { .. },
            ..
        }) => {}
        other => panic!("expected TooManySteps, got {other:?}"),
    }
    let msg = r.unwrap_err().to_string();
    assert!(msg.contains("max_substeps"), "{msg}");
    assert_eq!(plant, before, "state and step size rolled back");

    // The budget covers all stretches of a step together, not each one.
    let params = PlantParams {
        max_substeps: 40,
        ..PlantParams::default()
    };
    let mut plant = Plant::new(params, 0.0, 0.0).unwrap();
    match plant.step(0.0, 30.0, 4.0, 0.0) {
        Ok(r) => assert!(r.substeps() <= 40, "{r:?}"),
        Err(PlantError::Solver { .. }) => {}
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn parameters_are_validated_with_names() {
    let cases: [(PlantParams, &str); 6] = [
        (
            PlantParams {
                m0: 0.0,
                ..PlantParams::default()
            },
            "M0 = 0",
        ),
        (
            PlantParams {
                rtol: 0.0,
                ..PlantParams::default()
            },
            "rtol = 0",
        ),
        (
            PlantParams {
                x0: f64::NAN,
                ..PlantParams::default()
            },
            "x0 = NaN",
        ),
        (
            PlantParams {
                max_substeps: 0,
                ..PlantParams::default()
            },
            "max_substeps = 0",
        ),
        (
            PlantParams {
                lugre: LugreParams {
                    fs: 0.5,
                    ..LugreParams::default()
                },
                ..PlantParams::default()
            },
            "Fs = 0.5",
        ),
        (
            PlantParams {
                lugre: LugreParams {
                    vs: 0.0,
                    ..LugreParams::default()
                },
                ..PlantParams::default()
            },
            "vs = 0",
        ),
    ];
    for (p, expected) in cases {
        let msg = p.validate().unwrap_err();
        assert!(
            msg.starts_with(expected),
            "{msg:?} should start with {expected:?}"
        );
        assert_eq!(Plant::new(p, 0.0, 0.0).unwrap_err(), msg);
    }
    assert!(PlantParams::default().validate().is_ok());
}

#[test]
fn reset_and_determinism() {
    let run = |plant: &mut Plant| {
        for k in 0..3000 {
            let t = k as f64 * 1e-2;
            plant
                .step(t, 1e-2, 5.0 * (0.5 * std::f64::consts::PI * t).sin(), 0.0)
                .unwrap();
        }
        plant.state().map(f64::to_bits)
    };
    let mut plant = Plant::new(PlantParams::default(), 0.0, 0.0).unwrap();
    let first = run(&mut plant);
    plant.reset();
    assert_eq!(plant.state(), [0.0; 3]);
    assert_eq!(run(&mut plant), first, "bit-identical after reset");
}
