"""The two ways a study's samples are run, both through the project's Rust runner
(`lugre-servo study-run`): `local`, one runner process on every local core; `dask`, chunks of
samples as tasks on a Dask cluster (a scheduler's address, or a local cluster started here).

Each finished row goes to `on_row` as soon as the engine has it, so that the checkpoint keeps it
even if the study is interrupted later."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from . import worker

OnRow = Callable[[str], None]


def jsonl(samples: Sequence[dict]) -> str:
    """Samples as the runner reads them: one JSON object a line."""
    return "".join(json.dumps(s) + "\n" for s in samples)


def run_local(samples: Sequence[dict], runner: Path, fmu_dir: Path, threads: int, on_row: OnRow) -> None:
    with tempfile.NamedTemporaryFile("w", suffix=".jsonl", delete=False) as f:
        f.write(jsonl(samples))
    try:
        cmd = [str(runner), "study-run", "--input", f.name, "--fmu-dir", str(fmu_dir), "--threads", str(threads)]
        with subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True) as proc:
            for line in proc.stdout:
                if line.strip():
                    on_row(line)
        if proc.returncode != 0:
            raise RuntimeError(f"{runner} study-run exited with {proc.returncode} (its error is above)")
    finally:
        os.unlink(f.name)


def shipped_assets(runner: Path, fmu_dir: Path, archives: Sequence[str], cache: Path) -> dict[str, bytes]:
    """The runner (its debug info stripped, when objcopy is there: a tenth of the size) and the
    FMU archives, as the bytes a task carries to a worker."""
    cache.mkdir(parents=True, exist_ok=True)
    shipped = cache / worker.RUNNER
    if not shipped.exists() or shipped.stat().st_mtime < runner.stat().st_mtime:
        objcopy = shutil.which("objcopy")
        tmp = cache / f".{worker.RUNNER}.tmp"
        if objcopy:
            subprocess.run([objcopy, "--strip-debug", str(runner), str(tmp)], check=True)
        else:
            shutil.copy2(runner, tmp)
        tmp.replace(shipped)
    assets = {worker.RUNNER: shipped.read_bytes()}
    for name in archives:
        assets[name] = (fmu_dir / name).read_bytes()
    return assets


def chunks(samples: Sequence[dict], size: int) -> list[list[dict]]:
    return [list(samples[k : k + size]) for k in range(0, len(samples), size)]


def ship(client, assets: dict[str, bytes]):
    """The assets on every worker of `client`'s cluster, as one future for the tasks to use.
    Under a key of its own (hash=False): a second study in the same session must not share, and
    so lose, the first one's copy when that is released."""
    [shared] = client.scatter([assets], broadcast=True, hash=False)
    return shared


def run_dask(client, samples: Sequence[dict], shared, chunk: int, on_row: OnRow) -> None:
    """Every chunk as one task, with the assets `shared` ([`ship`]). A task whose worker dies is
    run again elsewhere by the scheduler; its rows come back once, whole."""
    import cloudpickle
    from distributed import as_completed

    # The workers need not have this package: the task function travels by value.
    cloudpickle.register_pickle_by_value(worker)
    pending = as_completed(
        client.submit(worker.run_chunk, jsonl(part), shared, pure=False, key=f"lugre-study-{part[0]['index']}-{os.urandom(4).hex()}")
        for part in chunks(samples, chunk)
    )
    for future in pending:
        lines = future.result()
        # Released once its rows are kept: a worker lost later must not take a finished chunk
        # with it (the scheduler would run it again for a result nobody needs).
        future.release()
        for line in lines:
            on_row(line)


def local_cluster(workers: int):
    """A Dask cluster on this machine: `workers` processes of one thread each, loopback only."""
    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",  # its HTTP server on a free loopback port
    )
