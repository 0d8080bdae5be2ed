//! `lugre-perf hil`: the closed loop stepped against the wall clock at a fixed period, as a
//! hardware-in-the-loop rig would run it, with the doStep latency distribution and the deadline
//! misses; then, per stepping mode (adaptive, fixed with N = 1, 2, 4), the distribution of the
//! work per step over the paper's whole scenario through the C ABI, and the substeps per step.
//!
//! Period k is released at start + k T. The loop sleeps until `spin` before the release, then
//! spins to it, does the period's work (the master's Gauss-Seidel exchange, then the plant's and
//! the controller's fmi2DoStep, all through the C ABI), and records five latencies into
//! buffers allocated before the loop. Period k misses its deadline when its work ends after the
//! release of period k + 1; a late period does not shift the schedule (the next one starts at
//! once if its release has passed).

use crate::accuracy::{MODES, Mode};
use crate::ffi::FmuLibrary;
use crate::plain_loop::plain_loop_stepping;
use crate::scenario;
use fmu_controller::params::ControlCase;
use lugre_servo::master::{self, Slave};
use lugre_servo::package;
use std::fmt::Write as _;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Communication step and wall-clock period [s].
    pub period: f64,
    /// Simulated (= wall-clock) time [s].
    pub seconds: f64,
    /// The controller's case.
    pub case: ControlCase,
    /// How long before each release the loop stops sleeping and spins.
    pub spin: Duration,
    /// Stepping of both FMUs in the real-time loop.
    pub mode: Mode,
    /// Runs of the whole scenario per mode for the work distribution.
    pub repeats: usize,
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

/// The latency series, in the report's order; buffers of one sample per period, written in full
/// before the loop so that not even a first-touch page fault happens in it (a zeroed `vec!` may
/// get untouched pages from the allocator).
fn latency_series(n: usize) -> [Series; 5] {
    [
        "plant fmi2DoStep",
        "controller fmi2DoStep",
        "period work (exchange + both doSteps)",
        "response (release to work done)",
        "wake-up lateness (release to start)",
    ]
    .map(|name| Series {
        name,
        ns: vec![u32::MAX; n],
    })
}

/// What the real-time loop measured.
struct RealTimeRun {
    series: [Series; 5],
    /// Periods whose work ended after the next release.
    misses: usize,
    /// Runs of consecutive misses: a stall of the thread makes the periods after it late until
    /// the loop has caught up.
    episodes: usize,
    /// Periods whose own work took longer than the period.
    overruns: usize,
    wall: Duration,
}

/// Sleeps until `spin` before `release`, then spins to it.
fn wait_for(release: Instant, spin: Duration) {
    let now = Instant::now();
    if release > now + spin {
        std::thread::sleep(release - now - spin);
    }
    while Instant::now() < release {
        std::hint::spin_loop();
    }
}

/// One period of the closed loop from `t`: the master's exchange, then the plant's and the
/// controller's doStep over `dt`; the instants at which each of the three ended. Every part runs
/// even when an earlier one failed (the period's work is the same), and the first error is
/// returned.
fn timed_period<Pl: Slave, Co: Slave>(
    plant: &mut Pl,
    controller: &mut Co,
    t: f64,
    dt: f64,
) -> Result<[Instant; 3], String> {
    let exchanged = master::exchange(plant, controller);
    let t1 = Instant::now();
    let plant_step = plant.do_step(t, dt);
    let t2 = Instant::now();
    let controller_step = controller.do_step(t, dt);
    let t3 = Instant::now();
    exchanged.and(plant_step).and(controller_step)?;
    Ok([t1, t2, t3])
}

/// `n` periods of `h` against the wall clock: at each release the master's exchange, then the
/// plant's and the controller's doStep, each timed.
fn real_time_loop<Pl: Slave, Co: Slave>(
    plant: &mut Pl,
    controller: &mut Co,
    h: f64,
    n: usize,
    spin: Duration,
) -> Result<RealTimeRun, String> {
    let mut series = latency_series(n);
    let period = Duration::from_secs_f64(h);
    let (mut misses, mut episodes, mut overruns, mut missed_last) = (0, 0, 0, false);
    let start = Instant::now();
    for k in 0..n {
        let release = start + period * k as u32;
        wait_for(release, spin);
        let t0 = Instant::now();
        let (t, dt) = (master::communication_point(k, h), master::step_size(k, h));
        let [t1, t2, t3] = timed_period(plant, controller, t, dt)
            .map_err(|e| format!("the loop failed at t = {t}: {e}"))?;
        for (sr, d) in
            series
                .iter_mut()
                .zip([t2 - t1, t3 - t2, t3 - t0, t3 - release, t0 - release])
        {
            sr.ns[k] = to_ns(d);
        }
        let missed = t3 > release + period;
        if missed {
            misses += 1;
            episodes += usize::from(!missed_last);
        }
        missed_last = missed;
        overruns += usize::from(t3 - t0 > period);
    }
    Ok(RealTimeRun {
        series,
        misses,
        episodes,
        overruns,
        wall: start.elapsed(),
    })
}

/// The closed loop in real time; the report as markdown.
pub fn run(opts: Options) -> Result<String, String> {
    let Options {
        period: h,
        seconds,
        case,
        spin,
        mode,
        repeats,
    } = opts;
    if !(h > 0.0 && h.is_finite() && seconds > 0.0 && seconds.is_finite()) {
        return Err(format!(
            "need --period > 0 and --seconds > 0, got {h} and {seconds}"
        ));
    }
    let fmu_dir = package::default_fmu_dir();
    eprintln!("hil: packaging the FMUs into {}", fmu_dir.display());
    package::package_all(&fmu_dir)?;
    let (plant_lib, ctrl_lib) = scenario::load_raw(&fmu_dir)?;
    let mut plant = plant_lib.instantiate("plant")?;
    let mut ctrl = ctrl_lib.instantiate("controller")?;
    let (plant_mode, mut ctrl_params) = mode.integers();
    ctrl_params.extend(scenario::controller_integers(case));
    plant.initialize(&[], &plant_mode)?;
    ctrl.initialize(&[], &ctrl_params)?;

    let n = (seconds / h).round() as usize;
    let baseline = clock_gaps(Duration::from_secs(2));
    eprintln!(
        "hil: case {case}, period {h} s, {n} periods ({seconds} s of wall-clock time), spin {} us",
        spin.as_micros()
    );
    let load_before = load_average();
    let mut measured = real_time_loop(&mut plant, &mut ctrl, h, n, spin)?;
    let mut s = render(&mut measured, case, mode, h, &load_before, baseline);
    s.push_str(&work_distribution(&plant_lib, &ctrl_lib, h, repeats)?);
    s.push_str(&work_bound(h)?);
    Ok(s)
}

/// The latency table, the deadline misses and the machine's baseline as markdown.
fn render(
    m: &mut RealTimeRun,
    case: ControlCase,
    mode: Mode,
    h: f64,
    load_before: &str,
    baseline: (Duration, usize),
) -> String {
    let mut s = String::new();
    let w = &mut s;
    let periods = m.series[0].ns.len();
    let _ = writeln!(
        w,
        "## Real-time stepping: case {}, {}, period {} us, {periods} periods ({:.1} s wall clock)\n",
        case.index(),
        mode.name(),
        h * 1e6,
        m.wall.as_secs_f64()
    );
    let _ = writeln!(w, "| latency [us] | median | p99 | p99.9 | max |");
    let _ = writeln!(w, "|---|---:|---:|---:|---:|");
    for sr in m.series.iter_mut() {
        let [med, p99, p999, max] = quantiles(&mut sr.ns);
        let _ = writeln!(
            w,
            "| {} | {med:.2} | {p99:.2} | {p999:.2} | {max:.2} |",
            sr.name
        );
    }
    let _ = writeln!(
        w,
        "\ndeadline misses (work done after the next release): {} of {periods} ({:.4}%), \
         in {} episode(s) of consecutive misses; periods whose own work took longer \
         than the period: {}. Load average (1 min) before / after: {load_before} / {}.\n",
        m.misses,
        100.0 * m.misses as f64 / periods.max(1) as f64,
        m.episodes,
        m.overruns,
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
    s
}

/// Work per step [ns] of one run of the whole scenario, every case after the other: the plant's
/// and the controller's fmi2DoStep and the period's work (exchange + both doSteps).
fn scenario_work(
    plant_lib: &FmuLibrary,
    ctrl_lib: &FmuLibrary,
    h: f64,
    mode: Mode,
    out: &mut [Vec<u32>; 3],
) -> Result<(), String> {
    let n = (30.0 / h).round() as usize;
    let mut at = 0;
    for case in ControlCase::ALL {
        let mut plant = plant_lib.instantiate("plant")?;
        let mut ctrl = ctrl_lib.instantiate("controller")?;
        let (plant_mode, mut ctrl_params) = mode.integers();
        ctrl_params.extend(scenario::controller_integers(case));
        plant.initialize(&[], &plant_mode)?;
        ctrl.initialize(&[], &ctrl_params)?;
        for k in 0..n {
            let (t, dt) = (master::communication_point(k, h), master::step_size(k, h));
            let t0 = Instant::now();
            let [t1, t2, t3] = timed_period(&mut plant, &mut ctrl, t, dt)
                .map_err(|e| format!("case {case}, {}, t = {t}: {e}", mode.name()))?;
            for (series, d) in out.iter_mut().zip([t2 - t1, t3 - t2, t3 - t0]) {
                series[at] = to_ns(d);
            }
            at += 1;
        }
    }
    Ok(())
}

/// Where the longest step of a scenario's series lands, and the longest step once each case
/// has made its first one. The first doStep after initialization runs with cold caches (code,
/// tables, the instance's memory): a real-time target starts its deadline clock after it, so it
/// is told apart here rather than hidden.
struct Worst {
    /// "case N, t = T s" of the longest step.
    at: String,
    /// The longest step other than each case's first [us].
    warm_max: f64,
    /// Case by case, the largest of (its longest step after its first) / (its median), and the
    /// case: a real-time target runs one configuration, and the cases' models differ in size
    /// (case I has no observer, case VI more states), so the pooled median mixes their costs.
    per_case: (f64, usize),
}

impl Worst {
    /// `ns` holds `per_case` steps of step size `h` per case, in the order of `ControlCase::ALL`.
    fn of(ns: &[u32], per_case: usize, h: f64) -> Self {
        let (i_max, _) = ns
            .iter()
            .enumerate()
            .max_by_key(|&(_, &d)| d)
            .unwrap_or((0, &0));
        let warm_max = ns
            .iter()
            .enumerate()
            .filter(|&(i, _)| i % per_case.max(1) != 0)
            .map(|(_, &d)| d)
            .max()
            .unwrap_or(0);
        let (case, k) = (i_max / per_case.max(1), i_max % per_case.max(1));
        let per_case_worst = ns
            .chunks(per_case.max(1))
            .enumerate()
            .map(|(c, steps)| {
                let mut sorted = steps.to_vec();
                sorted.sort_unstable();
                let median = f64::from(sorted[(sorted.len() - 1) / 2]).max(1.0);
                let warm = steps.iter().skip(1).copied().max().unwrap_or(0);
                (f64::from(warm) / median, c)
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap_or((f64::NAN, 0));
        Worst {
            at: format!(
                "case {}, t = {:.3} s",
                ControlCase::ALL
                    .get(case)
                    .map_or_else(|| "?".to_string(), |c| c.index().to_string()),
                master::communication_point(k, h)
            ),
            warm_max: f64::from(warm_max) * 1e-3,
            per_case: per_case_worst,
        }
    }
}

/// Per stepping mode, the distribution of the work per step over the paper's whole scenario
/// (six cases x 30 s at step `h`) through the C ABI, back to back (not against the clock). The
/// scenario is run `repeats` times; the FMUs are deterministic, so step k does the same work in
/// every run, and the least of its times is its work outside the machine's stalls (a stall
/// lands on one run's step k, hardly on all). The single-run max beside it keeps the stalls.
pub fn work_distribution(
    plant_lib: &FmuLibrary,
    ctrl_lib: &FmuLibrary,
    h: f64,
    repeats: usize,
) -> Result<String, String> {
    let per_case = (30.0 / h).round() as usize;
    let n = per_case * ControlCase::ALL.len();
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "## Work per step over the paper's scenario, per stepping mode (6 cases x 30 s, h = {} us, \
         C ABI, least of {repeats} runs per step)\n",
        h * 1e6
    );
    let _ = writeln!(
        w,
        "| mode | work [us] | median | p99 | p99.9 | max | max / median | where (case, t) | max after each case's first period | its / median | case by case: worst (max after the first) / (the case's median) | max of one run (stalls included) |"
    );
    let _ = writeln!(
        w,
        "|---|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|"
    );
    for mode in MODES {
        eprintln!("hil: work distribution, {}", mode.name());
        let mut least: [Vec<u32>; 3] = std::array::from_fn(|_| vec![u32::MAX; n]);
        let mut run: [Vec<u32>; 3] = std::array::from_fn(|_| vec![u32::MAX; n]);
        let mut single_max = [0u32; 3];
        let baseline = clock_gaps(Duration::from_millis(500));
        for _ in 0..repeats {
            scenario_work(plant_lib, ctrl_lib, h, mode, &mut run)?;
            for ((l, r), m) in least.iter_mut().zip(&run).zip(&mut single_max) {
                for (a, &b) in l.iter_mut().zip(r) {
                    *a = (*a).min(b);
                }
                *m = (*m).max(r.iter().copied().max().unwrap_or(0));
            }
        }
        for ((name, l), m) in ["plant doStep", "controller doStep", "period work"]
            .iter()
            .zip(least.iter_mut())
            .zip(single_max)
        {
            let worst = Worst::of(l, per_case, h);
            let [med, p99, p999, max] = quantiles(l);
            let _ = writeln!(
                w,
                "| {} | {name} | {med:.2} | {p99:.2} | {p999:.2} | {max:.2} | {:.2} | {} | {:.2} | {:.2} | {:.2} (case {}) | {:.1} |",
                mode.name(),
                max / med,
                worst.at,
                worst.warm_max,
                worst.warm_max / med,
                worst.per_case.0,
                ControlCase::ALL
                    .get(worst.per_case.1)
                    .map_or(0, |c| c.index()),
                f64::from(m) * 1e-3
            );
        }
        let _ = writeln!(
            w,
            "| {} | machine baseline: longest clock gap in 0.5 s | | | | {:.1} | | | | | | |",
            mode.name(),
            baseline.0.as_secs_f64() * 1e6
        );
    }
    let _ = writeln!(w);
    Ok(s)
}

/// Worst-case and mean substeps per doStep of the plant and the controller in plain Rust (the
/// FMUs' own code) over the paper's scenario (six cases x 30 s) at step `h`, per stepping mode.
pub fn work_bound(h: f64) -> Result<String, String> {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "## Substeps per doStep over the paper's scenario (6 cases x 30 s, h = {} us, plain Rust)\n",
        h * 1e6
    );
    let _ = writeln!(
        w,
        "| mode | plant substeps max, cases I-VI | plant mean | controller substeps max, cases I-VI | controller mean |"
    );
    let _ = writeln!(w, "|---|---|---:|---|---:|");
    for mode in MODES {
        let stepping = match mode {
            Mode::Adaptive => ode::Stepping::Adaptive,
            Mode::Fixed(substeps) => ode::Stepping::Fixed { substeps },
        };
        let (mut pmax, mut cmax) = (Vec::new(), Vec::new());
        let (mut psum, mut csum, mut count) = (0.0, 0.0, 0usize);
        for case in ControlCase::ALL {
            let steps = plain_loop_stepping(case, h, 30.0, stepping)?;
            pmax.push(steps.iter().map(|x| x.plant_substeps).max().unwrap_or(0));
            cmax.push(
                steps
                    .iter()
                    .map(|x| x.controller_substeps)
                    .max()
                    .unwrap_or(0),
            );
            psum += steps
                .iter()
                .map(|x| f64::from(x.plant_substeps))
                .sum::<f64>();
            csum += steps
                .iter()
                .map(|x| f64::from(x.controller_substeps))
                .sum::<f64>();
            count += steps.len();
        }
        let join = |v: &[u32]| v.iter().map(u32::to_string).collect::<Vec<_>>().join(" / ");
        let n = count.max(1) as f64;
        let _ = writeln!(
            w,
            "| {} | {} | {:.3} | {} | {:.3} |",
            mode.name(),
            join(&pmax),
            psum / n,
            join(&cmax),
            csum / n
        );
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_names_the_case_and_time_and_leaves_out_each_cases_first_step() {
        // Two cases of 4 steps at h = 1 ms: case 1's first step is the longest of all, case 2's
        // third (t = 2 ms) the longest of the rest.
        let ns = [9000, 100, 200, 300, 8000, 400, 700, 500];
        let w = Worst::of(&ns, 4, 1e-3);
        assert_eq!(w.at, "case 1, t = 0.000 s");
        assert!((w.warm_max - 0.7).abs() < 1e-12, "{}", w.warm_max);
        // Case 1: 300 / median(100, 200, 300, 9000) = 300 / 200; case 2: 700 / 500.
        assert!((w.per_case.0 - 1.5).abs() < 1e-12, "{:?}", w.per_case);
        assert_eq!(w.per_case.1, 0);
        let w = Worst::of(&[100, 200, 5000, 300, 1, 2, 3, 4], 4, 1e-3);
        assert_eq!(w.at, "case 1, t = 0.002 s");
        assert!((w.warm_max - 5.0).abs() < 1e-12, "{}", w.warm_max);
    }
}
