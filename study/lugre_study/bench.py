"""`python -m lugre_study bench`: samples per second of the engines, measured side by side in one
run on one study (case V, friction drawn +-20 %): the local engine on 1 and 2 threads, local Dask
clusters of 1 and 2 workers, the runs of each repeat interleaved so that a change of the
machine's load hits every engine alike; Dask's overhead per sample, from samples of a single step
(where the engines differ only by their overheads); and what a study of 1e6 samples costs at the
measured rates. It reports figures and judges nothing: the machine is shared and noisy."""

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


def _samples(pair, n: int, t_end: float) -> list[dict]:
    data = {
        "study": {"name": "bench", "seed": 1, "samples": n, "cases": ["V"]},
        "scenario": {"t_end": t_end, "h": 1e-3},
        "plant": {k: {"uniform": [0.8, 1.2], "relative": True} for k in ("sigma0", "Fc", "Fs")},
    }
    return [s for s, _ in spec.parse(data, pair).samples()]


def _seconds(run_once) -> float:
    start = time.perf_counter()
    run_once(lambda _: None)
    return time.perf_counter() - start


def run(args, root: Path) -> int:
    from distributed import Client

    runner = Path(args.runner or root / "target/release/lugre-servo")
    fmu_dir = Path(args.fmu_dir or root / "target/fmu")
    pair = fmus.load_pair(fmu_dir)
    work, empty = _samples(pair, args.samples, args.t_end), _samples(pair, args.samples, 1e-3)
    n = len(work)
    assets = engines.shipped_assets(runner, fmu_dir, list(fmus.ARCHIVES.values()), root / "target/study-assets")
    startup, clients, clusters = {}, {}, []
    for workers in (1, 2):
        started = time.perf_counter()
        clusters.append(engines.local_cluster(workers))
        clients[workers] = Client(clusters[-1])
        startup[workers] = time.perf_counter() - started
    shared = {w: engines.ship(c, assets) for w, c in clients.items()}
    engine_runs = {
        "local, 1 thread": (1, lambda s: lambda on_row: engines.run_local(s, runner, fmu_dir, 1, on_row)),
        "local, 2 threads": (2, lambda s: lambda on_row: engines.run_local(s, runner, fmu_dir, 2, on_row)),
        "Dask local cluster, 1 worker": (1, lambda s: lambda on_row: engines.run_dask(clients[1], s, shared[1], args.chunk, on_row)),
        "Dask local cluster, 2 workers": (2, lambda s: lambda on_row: engines.run_dask(clients[2], s, shared[2], args.chunk, on_row)),
    }
    try:
        for _, make in engine_runs.values():  # warm-up: the workers write the assets to disk
            _seconds(make(empty[: args.chunk]))
        times = {name: [] for name in engine_runs}
        overhead_times = {name: [] for name in engine_runs}
        for _ in range(args.repeats):
            for name, (_, make) in engine_runs.items():
                times[name].append(_seconds(make(work)))
                overhead_times[name].append(_seconds(make(empty)))
    finally:
        for c in clients.values():
            c.close()
        for c in clusters:
            c.close()
    med = {name: statistics.median(t) for name, t in times.items()}
    fixed = {name: statistics.median(t) / n for name, t in overhead_times.items()}
    per_core = n / med["local, 1 thread"]
    overhead = fixed["Dask local cluster, 1 worker"] - fixed["local, 1 thread"]
    dask_per_core = n / med["Dask local cluster, 2 workers"] / 2
    lines = [
        f"# Study engines: {n} samples of {args.t_end:g} s (case V, h = 1 ms), median of {args.repeats} interleaved runs",
        "",
        "| engine | cores | seconds | samples/s | samples/s per core | seconds per 1-step sample |",
        "|---|---|---|---|---|---|",
    ]
    for name, (cores, _) in engine_runs.items():
        lines.append(f"| {name} | {cores} | {med[name]:.3f} | {n / med[name]:.1f} | {n / med[name] / cores:.1f} | {fixed[name] * 1e3:.2f} ms |")
    lines += [
        "",
        f"- Dask's overhead per sample, from the 1-step samples (1 worker against 1 local thread, chunks of {args.chunk}): "
        f"{overhead * 1e3:.2f} ms, {100 * overhead * per_core:.1f} % of a {args.t_end:g} s sample.",
        f"- Cluster start-up: {startup[1]:.2f} s (1 worker), {startup[2]:.2f} s (2 workers).",
        f"- A study of 1e6 samples at the local 1-thread rate: {1e6 / per_core / 3600:.1f} core-hours;",
    ]
    for cores in (64, 512):
        lines.append(f"  on {cores} Dask worker cores at the 2-worker rate per core ({dask_per_core:.1f}/s): {1e6 / (dask_per_core * cores) / 60:.1f} min.")
    text = "\n".join(lines) + "\n"
    out = Path(args.out or root / "target/study-bench.md")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(text)
    return 0
