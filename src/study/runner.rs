//! `lugre-servo study-run`: samples as JSON lines in, one line per sample out, in the order they
//! finish, on a number of threads that each load both FMUs once.

use super::merit::Row;
use super::sample::Sample;
use crate::master::importer::Fmu;
use crate::master::{closed_loop, fmu_log};
use std::io::{BufRead, Write};
use std::path::Path;
use std::sync::Mutex;

/// Reads every sample from `input` (one JSON object a line; blank lines skipped), runs them on
/// `threads` threads from the FMUs in `fmu_dir`, and writes each row to `out` as soon as it is
/// done, flushed, so that a driver can keep what is finished if the run is cut short. A sample
/// that fails gives a row that says so; only unreadable input or FMUs that do not load are
/// errors of the whole run, and they are found before any sample runs. Returns the count.
pub fn run_stream(
    input: impl BufRead,
    out: impl Write + Send,
    fmu_dir: &Path,
    threads: usize,
) -> Result<usize, String> {
    let samples = read_samples(input)?;
    for_each_sample(
        &samples,
        fmu_dir,
        threads,
        out,
        |plant, controller, sample| {
            Some(
                serde_json::to_value(run_sample(plant, controller, sample)).expect("a row is JSON"),
            )
        },
    )?;
    Ok(samples.len())
}

/// Sets every sample of `input` up in both FMUs, to the end of their initialization, without
/// stepping: what `lugre-servo study-run --check` does before a study runs, so that a parameter
/// value the FMU itself refuses stops the study before any sample runs. Writes one JSON line
/// `{"index": i, "error": "..."}` for each sample that is refused; returns how many were.
pub fn check_stream(
    input: impl BufRead,
    out: impl Write + Send,
    fmu_dir: &Path,
    threads: usize,
) -> Result<usize, String> {
    let samples = read_samples(input)?;
    let refused = std::sync::atomic::AtomicUsize::new(0);
    for_each_sample(
        &samples,
        fmu_dir,
        threads,
        out,
        |plant, controller, sample| {
            fmu_log::take_last_cause();
            let started = sample.setup(plant, controller).and_then(|setup| {
                plant.start("plant", &setup.plant)?;
                controller.start("controller", &setup.controller).map(drop)
            });
            let error = started.map_err(with_cause).err()?;
            refused.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            Some(serde_json::json!({"index": sample.index, "error": error}))
        },
    )?;
    Ok(refused.into_inner())
}

/// `f` of every sample on `threads` threads, each with both FMUs loaded once; each line `f`
/// returns is written to `out` at once, flushed. The FMUs are loaded first on this thread, so
/// that a missing one is reported before any sample is touched.
fn for_each_sample<W: Write + Send>(
    samples: &[Sample],
    fmu_dir: &Path,
    threads: usize,
    out: W,
    f: impl Fn(&Fmu, &Fmu, &Sample) -> Option<serde_json::Value> + Sync,
) -> Result<(), String> {
    // The FMUs' words on a refused sample reach its row through this logger (if the process has
    // installed another one, rows carry the master's error alone).
    fmu_log::init();
    let plant_path = fmu_dir.join(crate::package::PLANT.archive_name());
    let controller_path = fmu_dir.join(crate::package::CONTROLLER.archive_name());
    Fmu::load(&plant_path)?;
    Fmu::load(&controller_path)?;
    let next = Mutex::new(0usize);
    let out = Mutex::new(out);
    let worker = || -> Result<(), String> {
        let plant = Fmu::load(&plant_path)?;
        let controller = Fmu::load(&controller_path)?;
        loop {
            let k = {
                let mut n = next.lock().expect("no panic holds it");
                *n += 1;
                *n - 1
            };
            let Some(sample) = samples.get(k) else {
                return Ok(());
            };
            if let Some(line) = f(&plant, &controller, sample) {
                let mut out = out.lock().expect("no panic holds it");
                writeln!(out, "{line}")
                    .and_then(|()| out.flush())
                    .map_err(|e| format!("writing: {e}"))?;
            }
        }
    };
    std::thread::scope(|s| -> Result<(), String> {
        let workers: Vec<_> = (0..threads.clamp(1, samples.len().max(1)))
            .map(|_| s.spawn(worker))
            .collect();
        for w in workers {
            w.join()
                .map_err(|_| "a study worker panicked".to_owned())??;
        }
        Ok(())
    })
}

/// Every sample of `input`, or the first line that is not one (by its line number).
fn read_samples(input: impl BufRead) -> Result<Vec<Sample>, String> {
    let mut samples = Vec::new();
    for (k, line) in input.lines().enumerate() {
        let line = line.map_err(|e| format!("reading samples: {e}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let sample: Sample =
            serde_json::from_str(&line).map_err(|e| format!("sample line {}: {e}", k + 1))?;
        sample.control_case()?;
        samples.push(sample);
    }
    Ok(samples)
}

/// One sample, co-simulated from the FMUs.
pub fn run_sample(plant: &Fmu, controller: &Fmu, sample: &Sample) -> Row {
    fmu_log::take_last_cause();
    let result = sample
        .setup(plant, controller)
        .and_then(|setup| closed_loop::cosimulate(plant, controller, &setup, &mut |_| {}));
    match result {
        Ok(trace) => Row::of(sample, &trace),
        Err(e) => {
            // Told apart by the master's own error, before the FMU's words are added to it.
            let mut row = Row::failed(sample, e);
            row.message = with_cause(row.message);
            row
        }
    }
}

/// The master's error with what the FMU logged as its cause, if it logged one.
fn with_cause(error: String) -> String {
    match fmu_log::take_last_cause() {
        Some(cause) => format!("{error} ({cause})"),
        None => error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_lines_are_refused_by_number() {
        let input =
            "\n{\"index\": 0, \"case\": \"V\", \"h\": 0.001, \"t_end\": 1}\n{\"index\": 1}\n";
        let e = read_samples(input.as_bytes()).unwrap_err();
        assert!(e.starts_with("sample line 3:"), "{e}");
        let e = read_samples("{\"index\": 4, \"case\": \"X\", \"h\": 1, \"t_end\": 1}".as_bytes())
            .unwrap_err();
        assert!(e.starts_with("sample 4: case:"), "{e}");
    }
}
