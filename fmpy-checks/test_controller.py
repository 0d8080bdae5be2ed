"""AdaptiveController.fmu seen from fmpy: a clean validation, and the closed loop with the plant
run by a Python master on fmpy.fmi2.FMU2Slave giving the Rust master's numbers."""

import time

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cosim import COLUMNS, gauss_seidel, started

H, T_END = 1e-3, 30.0


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir):
    return fmu_dir / "AdaptiveController.fmu"


def test_validate_reports_no_problem(controller_fmu):
    assert validate_fmu(str(controller_fmu)) == []


def test_case_is_an_enumeration_that_starts_at_v(controller_fmu):
    md = read_model_description(str(controller_fmu))
    case = next(v for v in md.modelVariables if v.name == "case")
    assert (case.type, case.causality, case.start) == ("Enumeration", "parameter", "5")
    assert [(i.name, i.value) for i in case.declaredType.items] == [
        ("I", "1"), ("II", "2"), ("III", "3"), ("IV", "4"), ("V", "5"), ("VI", "6")]


@pytest.mark.parametrize("case", [1, 2, 3, 4, 5])
def test_python_master_matches_the_rust_master(fmu_dir, rust_paper, case):
    """Every case of the paper's scenario for the full 30 s at h = 1e-3 (30001 communication
    points; under 1 s of Python per case on the 2-core machine, so no case is shortened), in
    the Rust master's Gauss-Seidel order (see cosim.py), with `case` set by its value reference
    through fmi2SetInteger. All 19 columns of the Rust CSV are compared: 16 read from the FMUs,
    F_err = F - F_hat and irms recomputed as src/master/closed_loop.rs does."""
    rust = rust_paper[case]
    t0 = time.perf_counter()
    with started(fmu_dir / "LuGreMover.fmu", "plant") as plant, \
            started(fmu_dir / "AdaptiveController.fmu", "controller", {"case": case}) as ctrl:
        py = gauss_seidel(plant, ctrl, H, T_END)
    elapsed = time.perf_counter() - t0
    assert len(py["t"]) == len(rust) == 30001
    worst = {name: float(np.max(np.abs(py[name] - rust[name]))) for name in COLUMNS}
    print(f"\ncase {case}: Python master {elapsed:.2f} s; max |python - rust| = "
          f"{max(worst.values()):.3e} (worst column {max(worst, key=worst.get)})")
    for name in COLUMNS:
        assert worst[name] <= 1e-9, (name, worst[name])
