//! Many instances and many threads, through the functions the cdylibs export: the FMUs keep no
//! global mutable state, so 200 live closed loops (400 instances, all instantiated before any is
//! stepped, stepped interleaved) and 8 threads each stepping its own loop give traces
//! bit-identical to the same loop run alone.

mod common;

use common::raw::*;
use common::unique_name;
use fmu_controller::AdaptiveController;
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;

const H: f64 = 1e-3;

/// One closed-loop configuration: the control case and the plant's first load-step time.
#[derive(Clone, Copy, Debug)]
struct Config {
    case: i32,
    load1_time: f64,
}

/// Ten configurations; instance i runs `configs()[i % 10]`.
fn configs() -> Vec<Config> {
    (0..10)
        .map(|j| Config {
            case: 1 + j % 5,
            load1_time: if j < 5 { 0.5 } else { 1.2 },
        })
        .collect()
}

struct Loop {
    plant: Raw<LuGreMover>,
    ctrl: Raw<AdaptiveController>,
}

/// The outputs of both FMUs at one communication point, as bits.
type Row = [u64; 16];

impl Loop {
    fn new(tag: &str, cfg: Config) -> Loop {
        Loop {
            plant: Raw::started(
                &unique_name(&format!("{tag}-plant")),
                &[(P::Load1Time.vr(), cfg.load1_time)],
                &[],
            ),
            ctrl: Raw::started(
                &unique_name(&format!("{tag}-ctrl")),
                &[],
                &[(C::Case.vr(), cfg.case)],
            ),
        }
    }

    /// One Gauss-Seidel step from t_k = k H; the outputs at t_k.
    fn step(&mut self, k: usize) -> Row {
        loop_step(&mut self.plant, &mut self.ctrl, k, H).map(f64::to_bits)
    }
}

/// The trace of `cfg` over `n` steps with no other instance alive.
fn lone_trace(cfg: Config, n: usize) -> Vec<Row> {
    let mut lp = Loop::new("lone", cfg);
    (0..n).map(|k| lp.step(k)).collect()
}

fn lone_traces(n: usize) -> Vec<Vec<Row>> {
    configs().into_iter().map(|c| lone_trace(c, n)).collect()
}

#[test]
fn two_hundred_live_loops_stepped_interleaved_match_a_lone_run_bit_for_bit() {
    // 1.5 s: through the load step at 0.5 s or 1.2 s.
    let n = 1500;
    let lone = lone_traces(n);
    let cfgs = configs();
    // All 400 instances exist before any is stepped.
    let mut loops: Vec<Loop> = (0..200)
        .map(|i| Loop::new("many", cfgs[i % cfgs.len()]))
        .collect();
    let mut compared = 0u64;
    for k in 0..n {
        // Interleaved, and in a different order at every step.
        for j in 0..loops.len() {
            let i = (j * 7 + k) % loops.len();
            let row = loops[i].step(k);
            assert!(
                lone[i % cfgs.len()].get(k) == Some(&row),
                "loop {i} ({:?}) differs from its lone run at step {k}",
                cfgs[i % cfgs.len()]
            );
            compared += 16;
        }
    }
    assert!(
        lone.iter().all(|t| t[n - 1] != t[0]),
        "the loops moved (the comparison is not of constants)"
    );
    println!(
        "200 closed loops (200 plant + 200 controller instances live), {n} steps each: \
         {compared} outputs bit-identical to the lone runs"
    );
}

#[test]
fn eight_threads_each_stepping_its_own_loop_match_a_lone_run_bit_for_bit() {
    let n = 3000;
    let lone = lone_traces(n);
    let cfgs = configs();
    let compared: u64 = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|i| {
                let (cfg, want) = (cfgs[i], &lone[i]);
                s.spawn(move || {
                    let mut lp = Loop::new("thread", cfg);
                    for (k, want_k) in want.iter().enumerate() {
                        assert!(
                            lp.step(k) == *want_k,
                            "thread {i} ({cfg:?}) differs from the lone run at step {k}"
                        );
                    }
                    16 * want.len() as u64
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).sum()
    });
    println!(
        "8 threads, each its own closed loop of {n} steps: {compared} outputs bit-identical to \
         the lone runs"
    );
}
