"""`python -m lugre_study` (scripts/study.sh): run, check or benchmark a study."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from . import engines, fmus, report, spec, store

ROOT = Path(__file__).resolve().parents[2]


def _paths(args) -> tuple[Path, Path]:
    runner = Path(args.runner or ROOT / "target/release/lugre-servo")
    fmu_dir = Path(args.fmu_dir or ROOT / "target/fmu")
    if not runner.is_file():
        raise FileNotFoundError(f"{runner}: no runner (build it: cargo build --release)")
    return runner, fmu_dir


def prepare(args) -> tuple[spec.Study, list, dict, Path, Path]:
    """The study read and checked, first against the FMUs' descriptions, then by the FMUs
    themselves (every sample set up without a step): nothing runs if any sample is refused."""
    runner, fmu_dir = _paths(args)
    pair = fmus.load_pair(fmu_dir)
    study = spec.load(Path(args.spec), pair)
    samples = study.samples()
    refused = check_samples(runner, fmu_dir, [s for s, _ in samples])
    if refused:
        first = refused[0]
        raise spec.SpecError(
            f"sample {first['index']}",
            f"refused by the FMU: {first['error']} ({len(refused)} of {len(samples)} samples refused)",
        )
    return study, samples, pair, runner, fmu_dir


def check_samples(runner: Path, fmu_dir: Path, samples: list[dict]) -> list[dict]:
    done = subprocess.run(
        [str(runner), "study-run", "--check", "--fmu-dir", str(fmu_dir)],
        input=engines.jsonl(samples), capture_output=True, text=True, check=False,
    )
    if done.returncode != 0:
        raise RuntimeError(f"study-run --check failed: {done.stderr.strip()}")
    return [json.loads(line) for line in done.stdout.splitlines() if line.strip()]


def run(args) -> int:
    study, samples, pair, runner, fmu_dir = prepare(args)
    out = Path(args.out or ROOT / "target/study" / study.name)
    key = store.study_key([s for s, _ in samples], [f.sha256 for f in pair.values()])
    checkpoint = store.Checkpoint(out / "rows.jsonl", key, len(samples), args.fresh)
    todo = [s for s, _ in samples if s["index"] not in checkpoint.rows]
    if checkpoint.rows:
        print(f"resuming: {len(checkpoint.rows)} of {len(samples)} samples are done, {len(todo)} to run", file=sys.stderr)
    started = time.perf_counter()
    computed = 0
    if todo:
        from tqdm import tqdm

        with tqdm(total=len(samples), initial=len(checkpoint.rows), unit="sample", file=sys.stderr, mininterval=1.0) as bar:

            def on_row(line: str) -> None:
                nonlocal computed
                checkpoint.add(line)
                computed += 1
                bar.update(1)

            _run_engine(args, todo, runner, fmu_dir, on_row)
    checkpoint.close()
    elapsed = time.perf_counter() - started
    missing = [s["index"] for s, _ in samples if s["index"] not in checkpoint.rows]
    if missing:
        raise RuntimeError(f"{len(missing)} samples have no row (first: {missing[0]})")
    written = write_results(out, study, samples, checkpoint.rows)
    (out / "run.json").write_text(json.dumps({"samples": len(samples), "computed": computed, "seconds": elapsed, "engine": _engine_name(args)}, indent=1) + "\n")
    print(f"{study.name}: {len(samples)} samples ({computed} run now, in {elapsed:.1f} s, engine {_engine_name(args)})", file=sys.stderr)
    for p in written:
        print(f"wrote {p}")
    return 0


def _engine_name(args) -> str:
    if args.scheduler:
        return f"dask {args.scheduler}"
    if args.dask_local:
        return f"dask local, {args.dask_local} workers"
    return f"local, {args.threads or os.cpu_count()} threads"


def _run_engine(args, todo, runner, fmu_dir, on_row) -> None:
    if not (args.scheduler or args.dask_local):
        engines.run_local(todo, runner, fmu_dir, args.threads or os.cpu_count() or 1, on_row)
        return
    from distributed import Client

    assets = engines.shipped_assets(runner, fmu_dir, list(fmus.ARCHIVES.values()), ROOT / "target/study-assets")
    cluster = engines.local_cluster(args.dask_local) if args.dask_local else None
    try:
        with Client(cluster or args.scheduler) as client:
            engines.run_dask(client, todo, engines.ship(client, assets), args.chunk, on_row)
    finally:
        if cluster is not None:
            cluster.close()


def write_results(out: Path, study, samples, rows) -> list[Path]:
    columns, table = report.table(study, samples, rows)
    report.write_csv(out / "samples.csv", columns, table)
    report.write_parquet(out / "samples.parquet", columns, table)
    entries = report.summary(columns, table, study.cases)
    report.write_summary(out / "summary.csv", entries)
    headline = f"irms@{study.irms_at[-1]:g}"
    (out / "summary.md").write_text(report.markdown(study, entries, headline))
    figures = report.plots(out, study, columns, table, headline)
    return [out / n for n in ("samples.csv", "samples.parquet", "summary.csv", "summary.md")] + figures


def check(args) -> int:
    study, samples, *_ = prepare(args)
    print(f"{args.spec}: {len(samples)} samples ({study.draws} draws x {len(study.grid_points)} grid points x {len(study.cases)} cases), all accepted by the FMUs")
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="lugre_study", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    for name, helptext in (("run", "run a study and write its tables and figures"), ("check", "check a spec and its samples, run nothing")):
        s = sub.add_parser(name, help=helptext)
        s.add_argument("spec", help="the study spec (TOML)")
        s.add_argument("--fmu-dir", help="the packaged FMUs [target/fmu]")
        s.add_argument("--runner", help="the lugre-servo binary [target/release/lugre-servo]")
        if name == "run":
            s.add_argument("--out", help="output folder [target/study/<name>]")
            s.add_argument("--threads", type=int, help="local engine: runner threads [every core]")
            engine = s.add_mutually_exclusive_group()
            engine.add_argument("--scheduler", help="run on the Dask cluster of this scheduler (tcp://host:8786)")
            engine.add_argument("--dask-local", type=int, metavar="N", help="run on a local Dask cluster of N workers")
            s.add_argument("--chunk", type=int, default=8, help="Dask engine: samples per task [8]")
            s.add_argument("--fresh", action="store_true", help="discard the rows of an earlier run in --out")
    b = sub.add_parser("bench", help="samples per second: local engine and local Dask clusters")
    from . import bench

    bench.add_arguments(b)
    args = p.parse_args(argv)
    try:
        if args.command == "bench":
            return bench.run(args, ROOT)
        return run(args) if args.command == "run" else check(args)
    except (spec.SpecError, FileNotFoundError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: the finished samples are kept; the same command resumes the study", file=sys.stderr)
        return 130
