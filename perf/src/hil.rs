//! `lugre-servo hil`: the closed loop stepped against the wall clock at a fixed period, as a
//! hardware-in-the-loop rig would run it, with the doStep latency distribution and the deadline
//! misses; and the work bound per step (worst substep count and latency) over the paper's
//! scenario.
//!
//! Period k is released at start + k T. The loop sleeps until `spin` before the release, then
//! spins to it, does the period's work (Gauss-Seidel exchange as src/closed_loop.rs, then the
//! plant's and the controller's fmi2DoStep through the C ABI), and records four latencies into
//! buffers allocated before the loop. Period k misses its deadline when its work ends after the
//! release of period k + 1; a late period does not shift the schedule (the next one starts at
//! once if its release has passed).

use super::driver;
use super::ffi::{FmuInstance, FmuLibrary};
use fmi_sys::fmi2::fmi2Status_fmi2OK as OK;
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::variables::PlantVar as P;
use lugre_servo::package;
use std::fmt::Write as _;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Communication step and wall-clock period [s].
    pub period: f64,
    /// Simulated (= wall-clock) time [s].
    pub seconds: f64,
    /// Control case 1-5.
    pub case: i32,
    /// How long before each release the loop stops sleeping and spins.
    pub spin: Duration,
}

/// The 1-minute load average of the machine, as /proc/loadavg has it ("?" elsewhere).
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_owned))
        .unwrap_or_else(|| "?".into())
}

/// Latency samples [ns] of one kind.
struct Series {
    name: &'static str,
    ns: Vec<u32>,
}

fn to_ns(d: Duration) -> u32 {
    d.as_nanos().min(u128::from(u32::MAX)) as u32
}

/// The longest gap between two consecutive clock reads of a thread that spins for `span`, and
/// the number of gaps over 100 us: how long the machine takes the CPU away from a busy thread.
fn clock_gaps(span: Duration) -> (Duration, usize) {
    let start = Instant::now();
    let mut last = start;
    let (mut worst, mut long) = (Duration::ZERO, 0usize);
    while last - start < span {
        let now = Instant::now();
        let gap = now - last;
        worst = worst.max(gap);
        long += usize::from(gap > Duration::from_micros(100));
        last = now;
    }
    (worst, long)
}

/// (median, p99, p99.9, max) in microseconds, nearest-rank percentiles.
fn quantiles(ns: &mut [u32]) -> [f64; 4] {
    ns.sort_unstable();
    let n = ns.len();
    if n == 0 {
        return [f64::NAN; 4];
    }
    let rank = |q: f64| ns[(((q * n as f64).ceil() as usize).max(1) - 1).min(n - 1)];
    [rank(0.5), rank(0.99), rank(0.999), ns[n - 1]].map(|x| f64::from(x) * 1e-3)
}

struct Instances<'a> {
    plant: FmuInstance<'a>,
    ctrl: FmuInstance<'a>,
}

/// The closed loop in real time; the report as markdown.
pub fn run(opts: Options) -> Result<String, String> {
    let Options {
        period: h,
        seconds,
        case,
        spin,
    } = opts;
    if !(h > 0.0 && h.is_finite() && seconds > 0.0 && seconds.is_finite()) {
        return Err(format!(
            "need --period > 0 and --seconds > 0, got {h} and {seconds}"
        ));
    }
    let fmu_dir = package::default_fmu_dir();
    eprintln!("hil: packaging the FMUs into {}", fmu_dir.display());
    package::package_all(&fmu_dir)?;
    let work = package::target_dir().join("bench");
    let plant_lib = FmuLibrary::load(
        &fmu_dir.join(lugre_servo::package::PLANT.archive_name()),
        &work,
    )?;
    let ctrl_lib = FmuLibrary::load(
        &fmu_dir.join(lugre_servo::package::CONTROLLER.archive_name()),
        &work,
    )?;
    let fmus = Instances {
        plant: plant_lib.instantiate("plant")?,
        ctrl: ctrl_lib.instantiate("controller")?,
    };
    fmus.plant.initialize(&[], &[])?;
    fmus.ctrl.initialize(&[], &[(C::Case.vr(), case)])?;

    let n = (seconds / h).round() as usize;
    let baseline = clock_gaps(Duration::from_secs(2));
    // Buffers filled before the loop, so that not even a first-touch page fault happens in it.
    let mut series = [
        Series {
            name: "plant fmi2DoStep",
            ns: vec![0; n],
        },
        Series {
            name: "controller fmi2DoStep",
            ns: vec![0; n],
        },
        Series {
            name: "period work (exchange + both doSteps)",
            ns: vec![0; n],
        },
        Series {
            name: "response (release to work done)",
            ns: vec![0; n],
        },
        Series {
            name: "wake-up lateness (release to start)",
            ns: vec![0; n],
        },
    ];
    let period = Duration::from_secs_f64(h);
    eprintln!(
        "hil: case {case}, period {h} s, {n} periods ({seconds} s of wall-clock time), spin {} us",
        spin.as_micros()
    );
    let (xv_p, xv_c) = ([P::X.vr(), P::Vel.vr()], [C::X.vr(), C::Vel.vr()]);
    let (u_c, u_p, a_p, a_c) = ([C::U.vr()], [P::U.vr()], [P::A.vr()], [C::A.vr()]);
    let mut misses = 0usize;
    // Misses in a row form one episode (a stall of the thread makes the periods after it late
    // until the loop has caught up); overruns are periods whose own work exceeded the period.
    let (mut episodes, mut overruns, mut missed_last) = (0usize, 0usize, false);
    let load_before = load_average();
    let mut failure = None;
    let mut done = 0usize;
    let start = Instant::now();
    for k in 0..n {
        let release = start + period * k as u32;
        let now = Instant::now();
        if release > now + spin {
            std::thread::sleep(release - now - spin);
        }
        while Instant::now() < release {
            std::hint::spin_loop();
        }
        let t0 = Instant::now();
        let t = k as f64 * h;
        let dt = (k + 1) as f64 * h - t;
        let (mut xv, mut u, mut a) = ([0.0; 2], [0.0], [0.0]);
        let (p, c) = (&fmus.plant, &fmus.ctrl);
        let exchange = p.get_real(&xv_p, &mut xv) == OK
            && c.set_real(&xv_c, &xv) == OK
            && c.get_real(&u_c, &mut u) == OK
            && p.set_real(&u_p, &u) == OK
            && p.get_real(&a_p, &mut a) == OK
            && c.set_real(&a_c, &a) == OK;
        let t1 = Instant::now();
        let sp = p.do_step(t, dt);
        let t2 = Instant::now();
        let sc = c.do_step(t, dt);
        let t3 = Instant::now();
        if !exchange || sp != OK || sc != OK {
            failure = Some(format!(
                "the loop failed at t = {t} (exchange ok: {exchange}, plant {sp}, controller {sc})"
            ));
            break;
        }
        series[0].ns[k] = to_ns(t2 - t1);
        series[1].ns[k] = to_ns(t3 - t2);
        series[2].ns[k] = to_ns(t3 - t0);
        series[3].ns[k] = to_ns(t3 - release);
        series[4].ns[k] = to_ns(t0 - release);
        done = k + 1;
        let missed = t3 > release + period;
        if missed {
            misses += 1;
            episodes += usize::from(!missed_last);
        }
        missed_last = missed;
        overruns += usize::from(t3 - t0 > period);
    }
    let wall = start.elapsed();
    if let Some(f) = failure {
        return Err(f);
    }
    for sr in series.iter_mut() {
        sr.ns.truncate(done);
    }

    let mut s = String::new();
    let w = &mut s;
    let periods = series[0].ns.len();
    let _ = writeln!(
        w,
        "## Real-time stepping: case {case}, period {} us, {periods} periods ({:.1} s wall clock)\n",
        h * 1e6,
        wall.as_secs_f64()
    );
    let _ = writeln!(w, "| latency [us] | median | p99 | p99.9 | max |");
    let _ = writeln!(w, "|---|---:|---:|---:|---:|");
    for sr in series.iter_mut() {
        let [m, p99, p999, max] = quantiles(&mut sr.ns);
        let _ = writeln!(
            w,
            "| {} | {m:.2} | {p99:.2} | {p999:.2} | {max:.2} |",
            sr.name
        );
    }
    let _ = writeln!(
        w,
        "\ndeadline misses (work done after the next release): {misses} of {periods} ({:.4}%), \
         in {episodes} episode(s) of consecutive misses; periods whose own work took longer \
         than the period: {overruns}. Load average (1 min) before / after: {load_before} / {}.\n",
        100.0 * misses as f64 / periods.max(1) as f64,
        load_average()
    );
    let _ = writeln!(
        w,
        "Machine baseline (a thread doing nothing but reading the clock for 2 s before the run): \
         longest gap {:.1} us, {} gaps over 100 us. Gaps of that size in the rows above are the \
         machine's, not the FMUs'.\n",
        baseline.0.as_secs_f64() * 1e6,
        baseline.1
    );
    let _ = write!(w, "{}", work_bound(h)?);
    Ok(s)
}

/// Worst-case and mean substeps per doStep, and the worst step latency, of the plant and the
/// controller in plain Rust over the paper's scenario (5 cases x 30 s) at step `h`.
pub fn work_bound(h: f64) -> Result<String, String> {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "## Work per step over the paper's scenario (5 cases x 30 s, h = {} us, plain Rust)\n",
        h * 1e6
    );
    let _ = writeln!(
        w,
        "| case | plant substeps max | plant mean | controller substeps max | controller mean | worst step (both) [us] | p99.9 [us] |"
    );
    let _ = writeln!(w, "|---|---:|---:|---:|---:|---:|---:|");
    for case in 1..=5 {
        let steps = driver::plain_loop(case, h, 30.0)?;
        let n = steps.len().max(1) as f64;
        let pmax = steps.iter().map(|x| x.plant_substeps).max().unwrap_or(0);
        let cmax = steps
            .iter()
            .map(|x| x.controller_substeps)
            .max()
            .unwrap_or(0);
        let pmean = steps
            .iter()
            .map(|x| f64::from(x.plant_substeps))
            .sum::<f64>()
            / n;
        let cmean = steps
            .iter()
            .map(|x| f64::from(x.controller_substeps))
            .sum::<f64>()
            / n;
        let mut ns: Vec<u32> = steps.iter().map(|x| x.step_ns).collect();
        let [_, _, p999, max] = quantiles(&mut ns);
        let _ = writeln!(
            w,
            "| {} | {pmax} | {pmean:.3} | {cmax} | {cmean:.3} | {max:.1} | {p999:.1} |",
            crate::paper::roman(case)
        );
    }
    Ok(s)
}
