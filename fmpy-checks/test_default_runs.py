"""The controller's default runs in fmpy (README, "The default runs"): AdaptiveController.fmu
alone, both standards, every case, with the FMU's default experiment (0-30 s) and only `case`
set: model exchange with CVode (fmpy's defaults), model exchange with Euler at the
DefaultExperiment's step (1 ms), and co-simulation (fmpy's defaults). Each must end at 30 s
with no warning or error logged (every call fmi2OK / fmi3OK), finite outputs, |u| within the
thrust limit and every estimate within its declared min/max (default_runs.check)."""

import pytest
from fmpy import read_model_description, simulate_fmu

from default_runs import ESTIMATES, check

VERSIONS = ["2.0", "3.0"]
CASES = [1, 2, 3, 4, 5, 6]
# (fmpy interface, solver, step size): fmpy's own defaults but for Euler's step. fmpy's Euler
# steps from output point to output point, so its output interval is the step too (left to
# itself it would take 30/1000 rounded to 32 ms, above the 6.3 ms stability limit of the u_f
# filter, which the FMU then warns about).
RUNS = {
    "me-cvode": ("ModelExchange", "CVode", None),
    "me-euler": ("ModelExchange", "Euler", 1e-3),
    "cs": ("CoSimulation", None, None),
}


def archive(fmu_dir, version):
    return fmu_dir / ("3.0" if version == "3.0" else "") / "AdaptiveController.fmu"


@pytest.mark.parametrize("run", list(RUNS))
@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("version", VERSIONS)
def test_default_run(fmu_dir, version, case, run):
    path = archive(fmu_dir, version)
    fmi_type, solver, step = RUNS[run]
    assert float(read_model_description(path).defaultExperiment.stepSize) == 1e-3
    logged = []

    def logger(*args):
        # FMI 2.0: (environment, instance, status, category, message); FMI 3.0: (environment,
        # status, category, message). Anything above OK is a failure of the default run.
        status = args[2] if version == "2.0" else args[1]
        if status != 0:
            logged.append(args[-1])

    kwargs = {"solver": solver} if solver else {}
    if step:
        kwargs.update(step_size=step, output_interval=step)
    res = simulate_fmu(path, fmi_type=fmi_type, start_values={"case": case},
                       output=["u", *ESTIMATES], logger=logger, **kwargs)
    name = f"fmpy {version} case {case} {run}"
    assert not logged, f"{name}: {logged[:3]}"
    assert check(name, {n: res[n] for n in res.dtype.names}, path)
