"""What a Dask worker runs: a chunk of samples through `lugre-servo study-run`, from a runner and
FMUs that the driver shipped with the task (cached by content in the worker's temp folder), so a
worker needs no checkout of the project, only Python and the `distributed` package.

The driver pickles this module by value, so the workers need not have it installed either."""

from __future__ import annotations

import hashlib
import os
import subprocess
import tempfile
from pathlib import Path

RUNNER = "lugre-servo"


def materialize(assets: dict[str, bytes]) -> Path:
    """The assets as files in a folder named by their content; written once per machine."""
    digest = hashlib.sha256()
    for name in sorted(assets):
        digest.update(name.encode() + b"\0" + hashlib.sha256(assets[name]).digest())
    folder = Path(tempfile.gettempdir()) / f"lugre-study-{digest.hexdigest()[:16]}"
    if not (folder / ".complete").exists():
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in assets.items():
            tmp = folder / f".{name}.{os.getpid()}"
            tmp.write_bytes(data)
            tmp.chmod(0o755)
            tmp.replace(folder / name)  # atomic: a racing worker sees a whole file or none
        (folder / ".complete").touch()
    return folder


def run_chunk(samples: str, assets: dict[str, bytes]) -> list[str]:
    """The rows (JSON lines) of `samples` (JSON lines), in the order they finished."""
    folder = materialize(assets)
    done = subprocess.run(
        [str(folder / RUNNER), "study-run", "--fmu-dir", str(folder), "--threads", "1"],
        input=samples,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise RuntimeError(f"study-run failed ({done.returncode}): {done.stderr.strip()}")
    return [line for line in done.stdout.splitlines() if line.strip()]
