"""Shared fixtures: the packaged FMUs and the Rust-side results they are compared with."""

import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"


def cargo_run(*args):
    """Runs the project's CLI (release build) and returns its standard output."""
    out = subprocess.run(
        ["cargo", "run", "--release", "--quiet", "--", *args],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    )
    return out.stdout


@pytest.fixture(scope="session")
def fmu_dir():
    cargo_run("package", "--out", str(FMU_DIR))
    return FMU_DIR


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir):
    return fmu_dir / "LuGreMover.fmu"


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True)


@pytest.fixture(scope="session")
def rust_paper(tmp_path_factory):
    """The Rust master's paper scenario (30 s, h = 1e-3) for all five cases, {case: columns};
    the paper command packages the FMUs into target/fmu first."""
    out = tmp_path_factory.mktemp("paper")
    cargo_run("paper", "--out", str(out), "--cases", "1,2,3,4,5")
    return {case: read_csv(out / f"case{case}.csv") for case in range(1, 6)}
