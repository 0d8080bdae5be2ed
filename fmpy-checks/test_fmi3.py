"""The FMI 3.0 archives (target/fmu/3.0/) seen from fmpy: a clean validation against the FMI 3.0
schema, the same variables as the FMI 2.0 archives, and the paper's closed loop of the FMI 3.0
pair, stepped by fmpy.fmi3.FMU3Slave in the Rust master's order, equal to that of the FMI 2.0
pair and giving the paper's summary."""

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cosim import COLUMNS, gauss_seidel, started, summary

H, T_END = 1e-3, 30.0
FMUS = ["LuGreMover", "AdaptiveController"]
FMI3_TYPE = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean",
             "Enumeration": "Enumeration"}


@pytest.fixture(scope="session")
def fmi3_dir(fmu_dir):
    return fmu_dir / "3.0"


@pytest.mark.parametrize("name", FMUS)
def test_fmi3_archive_validates(fmi3_dir, name):
    assert validate_fmu(str(fmi3_dir / f"{name}.fmu")) == []


@pytest.mark.parametrize("name", FMUS)
def test_fmi3_description_declares_the_fmi2_variables(fmu_dir, fmi3_dir, name):
    """Same names, value references, causalities, variabilities, start values, units and model
    structure as the FMI 2.0 archive (one declaration behind both); FMI 3.0 adds `time`."""
    md2 = read_model_description(str(fmu_dir / f"{name}.fmu"))
    md3 = read_model_description(str(fmi3_dir / f"{name}.fmu"))
    assert md3.fmiVersion == "3.0" and md3.coSimulation.modelIdentifier == name
    v3 = {v.name: v for v in md3.modelVariables}
    time = v3.pop("time")
    assert (time.causality, time.type, time.valueReference) == (
        "independent", "Float64", len(md2.modelVariables))
    assert len(v3) == len(md2.modelVariables)
    for v in md2.modelVariables:
        w = v3[v.name]
        assert (w.valueReference, w.causality, w.variability, w.start, w.unit) == (
            v.valueReference, v.causality, v.variability, v.start, v.unit), v.name
        assert w.type == FMI3_TYPE[v.type], v.name
    deps = lambda unknowns: {u.variable.name: sorted(d.name for d in (u.dependencies or []))
                             for u in unknowns}
    assert deps(md3.outputs) == deps(md2.outputs)
    assert deps(md3.initialUnknowns) == deps(md2.initialUnknowns)
    cs = md3.coSimulation
    assert (cs.hasEventMode, cs.canReturnEarlyAfterIntermediateUpdate,
            cs.providesIntermediateUpdate, cs.providesDirectionalDerivative) == (
        False, False, False, False)
    # fmpy keeps its FMI 2.0 attribute names for the FMI 3.0 flags.
    assert (cs.canGetAndSetFMUstate, cs.canSerializeFMUstate) == (True, True)


def closed_loop(folder, case):
    with started(folder / "LuGreMover.fmu", "plant") as plant, \
            started(folder / "AdaptiveController.fmu", "controller", {"case": case}) as ctrl:
        return gauss_seidel(plant, ctrl, H, T_END)


@pytest.mark.parametrize("case", [1, 2, 3, 4, 5])
def test_fmi3_pair_gives_the_fmi2_trace_and_the_paper_summary(fmu_dir, fmi3_dir, rust_summary,
                                                               case):
    """The paper's scenario (30 s, h = 1e-3) through the FMI 3.0 and the FMI 2.0 archives, the
    same Python master: every column within 1e-12 (the same model code behind both); the FMI
    3.0 trace's summary is the Rust master's summary.csv (which the FMI 2.0 pair made) to 1e-9
    relative."""
    fmi3, fmi2 = closed_loop(fmi3_dir, case), closed_loop(fmu_dir, case)
    assert len(fmi3["t"]) == len(fmi2["t"]) == 30001
    worst = {n: float(np.max(np.abs(fmi3[n] - fmi2[n]))) for n in COLUMNS}
    print(f"\ncase {case}: max |FMI 3.0 - FMI 2.0| per column: "
          + ", ".join(f"{n} {d:.1e}" for n, d in worst.items()))
    for name, d in worst.items():
        assert d <= 1e-12, (name, d)
    ours, paper = summary(fmi3), rust_summary[case]
    print(f"case {case}: FMI 3.0 summary {ours}\ncase {case}: summary.csv       {paper}")
    for name, value in paper.items():
        assert ours[name] == pytest.approx(value, rel=1e-9, abs=1e-12), name


def test_the_packaged_binary_logs_through_the_fmi3_callback(fmi3_dir):
    """The archive's binary (linked by zig, with the layer's C logger bridge) reports its
    refusals to the master's fmi3LogMessageCallback: a foreign token at instantiation, then a
    call out of order, each with fmi3Error (3) and category logStatusError."""
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave
    path = fmi3_dir / "LuGreMover.fmu"
    md = read_model_description(str(path))
    unzipdir = extract(str(path))
    seen = []

    def log(env, status, category, message):
        seen.append((status, category.decode(), message.decode()))

    wrong = FMU3Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="wrong")
    with pytest.raises(Exception, match="Failed to instantiate"):
        wrong.instantiate(logMessage=log)
    assert seen[-1][:2] == (3, "logStatusError")
    assert "instantiationToken mismatch" in seen[-1][2], seen
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="early")
    fmu.instantiate(logMessage=log)
    with pytest.raises(Exception):
        fmu.doStep(0.0, 1e-3)
    assert seen[-1] == (3, "logStatusError", "fmi3DoStep is not allowed in state Instantiated")
    fmu.freeInstance()
