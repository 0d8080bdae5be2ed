//! The paper's closed loop co-simulated from the two packaged FMUs by the master of
//! [`super::run`], the signals recorded at every communication point, and the figures of merit
//! computed from that trace.

use super::importer::{Fmu, Value};
use super::noise::{MeasurementNoise, NoiseSource};
use super::{Clock, Order, RunOptions, Slave};
use fmu_controller::params::ControlCase;

/// The signals recorded at every communication point (one CSV column each).
pub const COLUMNS: [&str; 19] = [
    "t",
    "xd",
    "x",
    "e",
    "v",
    "a",
    "u",
    "F",
    "F_hat",
    "F_err",
    "z",
    "z_hat",
    "z_m",
    "theta",
    "theta1_hat",
    "theta2_hat",
    "M",
    "M_hat",
    "irms",
];

/// Index of a column in [`COLUMNS`].
pub fn col(name: &str) -> usize {
    COLUMNS
        .iter()
        .position(|c| *c == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// One run: step, length and parameters of both FMUs (by variable name).
#[derive(Clone, Debug)]
pub struct Setup {
    pub h: f64,
    pub t_end: f64,
    pub plant: Vec<(String, Value)>,
    pub controller: Vec<(String, Value)>,
    /// Noise on the measurements the controller is given (`None`: the exact loop).
    pub noise: Option<MeasurementNoise>,
}

impl Setup {
    /// The paper's scenario for `case` at step `h`: 30 s, all defaults.
    pub fn paper(case: ControlCase, h: f64) -> Setup {
        Setup {
            h,
            t_end: 30.0,
            plant: Vec::new(),
            controller: vec![("case".into(), case_value(case))],
            noise: None,
        }
    }
}

/// The `case` parameter's value for `case`.
pub fn case_value(case: ControlCase) -> Value {
    Value::Integer(case.index() as i32)
}

/// Rows of [`COLUMNS`], one per communication point from t = 0.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    pub rows: Vec<[f64; COLUMNS.len()]>,
}

impl Trace {
    pub fn column(&self, name: &str) -> impl Iterator<Item = f64> + '_ {
        let i = col(name);
        self.rows.iter().map(move |r| r[i])
    }

    /// sqrt((1/T) integral_0^T y^2 dt) of column `name` by the trapezoid rule on the points up to
    /// `t_end` (NaN if the trace does not reach `t_end`).
    pub fn rms_until(&self, name: &str, t_end: f64) -> f64 {
        let iy = col(name);
        self.rms_of_until(|r| r[iy], t_end)
    }

    /// [`Trace::rms_until`] of the true tracking error x - xd, from the plant's x: the
    /// controller's e is that of the inputs it holds, which a master may not have set yet, or
    /// noisy ones.
    pub fn tracking_rms_until(&self, t_end: f64) -> f64 {
        let (ix, ixd) = (col("x"), col("xd"));
        self.rms_of_until(|r| r[ix] - r[ixd], t_end)
    }

    fn rms_of_until(&self, y: impl Fn(&[f64; COLUMNS.len()]) -> f64, t_end: f64) -> f64 {
        let it = col("t");
        let rows = &self.rows;
        let mut integral = 0.0;
        let mut reached = false;
        for k in 1..rows.len() {
            let (t, t_prev) = (rows[k][it], rows[k - 1][it]);
            if t > t_end * (1.0 + 1e-12) {
                break;
            }
            let (y, y_prev) = (y(&rows[k]), y(&rows[k - 1]));
            integral += 0.5 * (y * y + y_prev * y_prev) * (t - t_prev);
            reached = (t - t_end).abs() <= 1e-9 * t_end.max(1.0);
        }
        if reached {
            (integral / t_end).sqrt()
        } else {
            f64::NAN
        }
    }

    /// CSV text: the header [`COLUMNS`], then one row per point, every number written so that
    /// it reads back exactly.
    pub fn to_csv(&self) -> String {
        let mut csv = csv::Writer::from_writer(Vec::new());
        let rows = self.rows.iter().map(|r| r.map(csv_number));
        std::iter::once(COLUMNS.map(String::from))
            .chain(rows)
            .try_for_each(|r| csv.write_record(r))
            .expect("writing to memory");
        String::from_utf8(csv.into_inner().expect("writing to memory")).expect("ASCII")
    }
}

const PLANT_OUT: [&str; 7] = ["x", "v", "a", "F", "z", "theta", "M"];
const CTRL_OUT: [&str; 9] = [
    "u",
    "e",
    "xd",
    "F_hat",
    "z_hat",
    "z_m",
    "theta1_hat",
    "theta2_hat",
    "M_hat",
];

/// Co-simulates the closed loop; `progress` gets the simulated time now and then.
pub fn cosimulate(
    plant_fmu: &Fmu,
    controller_fmu: &Fmu,
    setup: &Setup,
    progress: &mut dyn FnMut(f64),
) -> Result<Trace, String> {
    cosimulate_clocked(plant_fmu, controller_fmu, setup, Clock::Product, progress)
}

/// [`cosimulate`] with the communication points of `clock`.
pub fn cosimulate_clocked(
    plant_fmu: &Fmu,
    controller_fmu: &Fmu,
    setup: &Setup,
    clock: Clock,
    progress: &mut dyn FnMut(f64),
) -> Result<Trace, String> {
    cosimulate_with(
        plant_fmu,
        controller_fmu,
        setup,
        clock,
        Order::default(),
        progress,
    )
}

/// [`cosimulate`] with the communication points of `clock` and the master's exchanges and
/// steps in `order`.
pub fn cosimulate_with(
    plant_fmu: &Fmu,
    controller_fmu: &Fmu,
    setup: &Setup,
    clock: Clock,
    order: Order,
    progress: &mut dyn FnMut(f64),
) -> Result<Trace, String> {
    let (h, n) = (setup.h, super::steps(setup.h, setup.t_end)?);
    let mut plant = plant_fmu.start("plant", &setup.plant)?;
    let mut ctrl = controller_fmu.start("controller", &setup.controller)?;
    let p_out = plant_fmu.reals(&PLANT_OUT)?;
    let c_out = controller_fmu.reals(&CTRL_OUT)?;
    let mut trace = Trace {
        rows: Vec::with_capacity(n + 1),
    };
    let mut irms = RunningIrms::default();
    let report_every = (n / 20).max(1);
    let mut noise = setup.noise.map(NoiseSource::new);
    let options = RunOptions {
        clock,
        order,
        noise: noise.as_mut(),
    };
    super::run_with(
        &mut plant,
        &mut ctrl,
        h,
        n,
        options,
        |k, t, plant, ctrl, _| {
            let (mut p, mut c) = ([0.0; PLANT_OUT.len()], [0.0; CTRL_OUT.len()]);
            plant.get_real(&p_out, &mut p)?;
            ctrl.get_real(&c_out, &mut c)?;
            trace.rows.push(row(t, &p, &c, irms.add(t, h, c[1])));
            if k % report_every == 0 {
                progress(t);
            }
            Ok(())
        },
    )?;
    Ok(trace)
}

/// sqrt((1/t) integral_0^t e^2) by the trapezoid rule, one point at a time (|e| at t = 0).
#[derive(Default)]
struct RunningIrms {
    e2_integral: f64,
    e_prev: f64,
    started: bool,
}

impl RunningIrms {
    fn add(&mut self, t: f64, h: f64, e: f64) -> f64 {
        let irms = if self.started {
            self.e2_integral += 0.5 * (e * e + self.e_prev * self.e_prev) * h;
            (self.e2_integral / t).sqrt()
        } else {
            e.abs()
        };
        self.started = true;
        self.e_prev = e;
        irms
    }
}

/// One row of [`COLUMNS`] from the plant's and the controller's outputs.
fn row(t: f64, p: &[f64; PLANT_OUT.len()], c: &[f64; CTRL_OUT.len()], irms: f64) -> [f64; 19] {
    let [x, v, a, friction, z, theta, mass] = *p;
    let [u, e, xd, f_hat, z_hat, z_m, theta1_hat, theta2_hat, m_hat] = *c;
    [
        t,
        xd,
        x,
        e,
        v,
        a,
        u,
        friction,
        f_hat,
        friction - f_hat,
        z,
        z_hat,
        z_m,
        theta,
        theta1_hat,
        theta2_hat,
        mass,
        m_hat,
        irms,
    ]
}

/// The figures of merit of one run (the columns of summary.csv).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub irms10: f64,
    pub irms20: f64,
    pub irms30: f64,
    pub max_abs_e: f64,
    pub m_hat_final: f64,
    pub theta1_hat_final: f64,
    pub theta2_hat_final: f64,
    pub friction_err_rms: f64,
}

impl Summary {
    /// The column names of [`Summary::values`].
    pub const COLUMNS: [&str; 8] = [
        "irms10",
        "irms20",
        "irms30",
        "max_abs_e",
        "M_hat_final",
        "theta1_hat_final",
        "theta2_hat_final",
        "friction_err_rms",
    ];

    /// irmsT = sqrt((1/T) integral_0^T e^2 dt) by the trapezoid rule on the trace (NaN if the
    /// run is shorter than T); friction_err_rms the same over the whole run for F - F_hat.
    pub fn of(trace: &Trace) -> Summary {
        let rms_until = |name: &str, t_end: f64| trace.rms_until(name, t_end);
        let last = trace
            .rows
            .last()
            .copied()
            .unwrap_or([f64::NAN; COLUMNS.len()]);
        let t_final = trace.column("t").last().unwrap_or(0.0);
        Summary {
            irms10: rms_until("e", 10.0),
            irms20: rms_until("e", 20.0),
            irms30: rms_until("e", 30.0),
            max_abs_e: trace.column("e").fold(0.0, |m, e| m.max(e.abs())),
            m_hat_final: last[col("M_hat")],
            theta1_hat_final: last[col("theta1_hat")],
            theta2_hat_final: last[col("theta2_hat")],
            friction_err_rms: rms_until("F_err", t_final),
        }
    }

    /// The figures in the order of [`Summary::COLUMNS`].
    pub fn values(&self) -> [f64; 8] {
        [
            self.irms10,
            self.irms20,
            self.irms30,
            self.max_abs_e,
            self.m_hat_final,
            self.theta1_hat_final,
            self.theta2_hat_final,
            self.friction_err_rms,
        ]
    }
}

/// A number as CSV writes it: the shortest text that reads back to the same f64.
pub fn csv_number(x: f64) -> String {
    format!("{x:?}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace_of(e: impl Fn(f64) -> f64, h: f64, t_end: f64) -> Trace {
        let n = (t_end / h).round() as usize;
        let mut trace = Trace::default();
        for k in 0..=n {
            let t = k as f64 * h;
            let mut row = [0.0; COLUMNS.len()];
            row[col("t")] = t;
            row[col("e")] = e(t);
            row[col("F_err")] = 2.0;
            trace.rows.push(row);
        }
        trace
    }

    #[test]
    fn irms_of_a_sine_is_its_amplitude_over_sqrt2() {
        // Over whole periods, sqrt(mean(sin^2)) = 1/sqrt(2).
        let s = Summary::of(&trace_of(
            |t| 0.3 * (std::f64::consts::PI * t).sin(),
            1e-3,
            30.0,
        ));
        for irms in [s.irms10, s.irms20, s.irms30] {
            assert!((irms - 0.3 / 2f64.sqrt()).abs() < 1e-6, "{irms}");
        }
        assert!((s.max_abs_e - 0.3).abs() < 1e-6);
        assert!((s.friction_err_rms - 2.0).abs() < 1e-12);
    }

    #[test]
    fn irms_of_a_ramp_is_analytic() {
        // e = t: sqrt((1/T) T^3/3) = T/sqrt(3); trapezoid error O(h^2).
        let s = Summary::of(&trace_of(|t| t, 1e-3, 30.0));
        assert!((s.irms10 - 10.0 / 3f64.sqrt()).abs() < 1e-5);
        assert!((s.irms30 - 30.0 / 3f64.sqrt()).abs() < 1e-5);
    }

    #[test]
    fn a_short_run_has_no_late_irms() {
        let s = Summary::of(&trace_of(|t| t, 1e-2, 12.0));
        assert!(s.irms10.is_finite());
        assert!(s.irms20.is_nan() && s.irms30.is_nan());
    }
}
