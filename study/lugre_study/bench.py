"""`python -m lugre_study bench`: samples per second of the engines, measured side by side in one
run on one study (case V, friction drawn +-20 %): the local engine on 1 and 2 threads, local Dask
clusters of 1 and 2 workers; Dask's overhead per sample; and what a study of 1e6 samples costs at
the measured rates. It reports figures and judges nothing: the machine is shared and noisy."""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from . import engines, fmus, spec


def add_arguments(b) -> None:
    b.add_argument("--samples", type=int, default=48, help="samples per timed run [48]")
    b.add_argument("--t-end", type=float, default=30.0, help="simulated seconds per sample [30]")
    b.add_argument("--repeats", type=int, default=3, help="timed runs per engine; the median is reported [3]")
    b.add_argument("--chunk", type=int, default=8, help="samples per Dask task [8]")
    b.add_argument("--out", help="markdown report [target/study-bench.md]")
    b.add_argument("--fmu-dir")
    b.add_argument("--runner")


def _samples(fmu_dir: Path, n: int, t_end: float) -> list[dict]:
    data = {
        "study": {"name": "bench", "seed": 1, "samples": n, "cases": ["V"]},
        "scenario": {"t_end": t_end, "h": 1e-3},
        "plant": {k: {"uniform": [0.8, 1.2], "relative": True} for k in ("sigma0", "Fc", "Fs")},
    }
    return [s for s, _ in spec.parse(data, fmus.load_pair(fmu_dir)).samples()]


def _timed(repeats: int, run_once) -> float:
    times = []
    for _ in range(repeats):
        rows = []
        start = time.perf_counter()
        run_once(rows.append)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def run(args, root: Path) -> int:
    from distributed import Client

    runner = Path(args.runner or root / "target/release/lugre-servo")
    fmu_dir = Path(args.fmu_dir or root / "target/fmu")
    samples = _samples(fmu_dir, args.samples, args.t_end)
    n = len(samples)
    results = []  # (engine, median seconds)
    for threads in (1, 2):
        t = _timed(args.repeats, lambda on_row, th=threads: engines.run_local(samples, runner, fmu_dir, th, on_row))
        results.append((f"local, {threads} thread{'s' * (threads > 1)}", t, threads))
    assets = engines.shipped_assets(runner, fmu_dir, list(fmus.ARCHIVES.values()), root / "target/study-assets")
    startup = {}
    for workers in (1, 2):
        started = time.perf_counter()
        cluster = engines.local_cluster(workers)
        with Client(cluster) as client:
            startup[workers] = time.perf_counter() - started
            shared = engines.ship(client, assets)
            # A first chunk writes the assets to the workers' disks: not part of the rate.
            engines.run_dask(client, samples[: args.chunk], shared, args.chunk, lambda _: None)
            t = _timed(args.repeats, lambda on_row, c=client: engines.run_dask(c, samples, shared, args.chunk, on_row))
        cluster.close()
        results.append((f"Dask local cluster, {workers} worker{'s' * (workers > 1)}", t, workers))
    per_core = n / results[0][1]
    overhead = (results[2][1] - results[0][1]) / n
    lines = [
        f"# Study engines: {n} samples of {args.t_end:g} s (case V, h = 1 ms), median of {args.repeats} runs",
        "",
        "| engine | cores | seconds | samples/s | samples/s per core |",
        "|---|---|---|---|---|",
    ]
    for name, t, cores in results:
        lines.append(f"| {name} | {cores} | {t:.3f} | {n / t:.1f} | {n / t / cores:.1f} |")
    lines += [
        "",
        f"- Dask's overhead per sample (1 worker against 1 local thread, chunks of {args.chunk}): {overhead * 1e3:.2f} ms",
        f"  ({100 * overhead * per_core:.1f} % of a sample); cluster start-up: {startup[1]:.2f} s (1 worker), {startup[2]:.2f} s (2 workers).",
        f"- A study of 1e6 samples at the measured rate: {1e6 / per_core / 3600:.1f} core-hours;",
    ]
    dask_per_core = n / results[3][1] / 2
    for cores in (64, 512):
        lines.append(f"  on {cores} Dask worker cores at the 2-worker rate per core ({dask_per_core:.1f}/s): {1e6 / (dask_per_core * cores) / 60:.1f} min.")
    text = "\n".join(lines) + "\n"
    out = Path(args.out or root / "target/study-bench.md")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(text)
    return 0
