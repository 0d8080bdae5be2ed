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
def rust_paper_dir(tmp_path_factory):
    """Where the Rust master's paper scenario (30 s, h = 1e-3, all five cases) is written; the
    paper command packages the FMUs into target/fmu first."""
    out = tmp_path_factory.mktemp("paper")
    cargo_run("paper", "--out", str(out), "--cases", "1,2,3,4,5")
    return out


@pytest.fixture(scope="session")
def rust_paper(rust_paper_dir):
    """The Rust master's paper scenario, {case: columns}."""
    return {case: read_csv(rust_paper_dir / f"case{case}.csv") for case in range(1, 6)}


@pytest.fixture(scope="session")
def rust_summary(rust_paper_dir):
    """The Rust master's summary.csv, {case number: {column: value}}."""
    rows = np.genfromtxt(rust_paper_dir / "summary.csv", delimiter=",", names=True, dtype=None,
                         encoding="utf-8")
    numerals = ["I", "II", "III", "IV", "V", "VI"]
    return {numerals.index(r["case"]) + 1: {n: float(r[n]) for n in rows.dtype.names[1:]}
            for r in rows}
