"""LuGreMover.fmu as a model-exchange FMU in fmpy, both archives (FMI 2.0 and FMI 3.0): the
description of both interfaces, and the plant integrated by fmpy's CVode against the Rust
master's co-simulation of the same open-loop force profiles, with the load steps hit exactly
through the time events; and the FMI 3.0 model exchange against the FMI 2.0 one."""

import zipfile
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from test_plant import rust_run

# CVode's relative tolerance. With a zero-order-hold input every output step restarts CVode,
# and each restart's first steps err by about its absolute tolerance: at 1e-10 the 23 000
# restarts of the loaded profile at 1 ms added up to 1.4e-6 m; at 1e-11, 1.4e-7 m.
CVODE_RTOL = 1e-11


VERSIONS = ["2.0", "3.0"]


@pytest.fixture(scope="session")
def plant_fmus(fmu_dir):
    """The plant's archive of each FMI version."""
    return {"2.0": fmu_dir / "LuGreMover.fmu", "3.0": fmu_dir / "3.0" / "LuGreMover.fmu"}


def interface_flag(path, interface, version):
    """providesDirectionalDerivative(s) of an interface element, read from the XML (fmpy reads
    FMI 3.0's plural spelling into no field)."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    name = {"2.0": "providesDirectionalDerivative", "3.0": "providesDirectionalDerivatives"}
    return root.find(interface).get(name[version]) == "true"


@pytest.mark.parametrize("version", VERSIONS)
def test_one_description_declares_both_interfaces(plant_fmus, version):
    path = plant_fmus[version]
    md = read_model_description(str(path))
    assert md.fmiVersion == version
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "LuGreMover"
    assert interface_flag(path, "ModelExchange", version)
    assert not interface_flag(path, "CoSimulation", version)
    assert md.modelExchange.needsCompletedIntegratorStep is False
    assert md.numberOfEventIndicators == 0
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == ["x", "v", "z"]
    deps = {d.variable.name: [k.name for k in d.dependencies] for d in md.derivatives}
    assert deps == {"der(x)": ["v"], "der(v)": ["u", "m_load", "v", "z"], "der(z)": ["m_load", "v", "z"]}


def zero_order_hold(rust):
    """u(t_k) held over [t_k, t_k+1), as the co-simulation applies it: a step at every t_k
    (fmpy reads a repeated time stamp as a discontinuity and stops CVode there)."""
    t, u = rust["t"], rust["u"]
    tt = np.repeat(t, 2)[1:]
    uu = np.repeat(u, 2)[:-1]
    return np.array(list(zip(tt, uu, np.zeros(len(tt)))),
                    dtype=[("time", np.float64), ("u", np.float64), ("m_load", np.float64)])


def last_sample_at(res, times):
    """The row fmpy recorded last at each of `times` (after an event, where it records twice)."""
    keep = np.r_[res["time"][1:] != res["time"][:-1], True]
    r = res[keep]
    idx = np.searchsorted(r["time"], times - 1e-12)
    np.testing.assert_allclose(r["time"][idx], times, rtol=0, atol=1e-9)
    return r[idx]


def cvode(path, rust, h, t_end):
    """The plant's model exchange integrated by fmpy's CVode under the co-simulation's u(t_k)."""
    return simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode", start_time=0.0,
                        stop_time=t_end, output_interval=h, relative_tolerance=CVODE_RTOL,
                        input=zero_order_hold(rust), output=["x", "v", "z", "M"])


# The 10 ms profiles on both archives; the 1 ms one (23,000 CVode restarts, ~20 s) on FMI 2.0
# only: the FMI 3.0 archive's model exchange is FMI 2.0's bit for bit (the test below), and
# scripts/interop.sh runs that profile on both archives in fmusim.
CVODE_RUNS = [(version, *run) for run in [("sine", 1e-2, 6.0), ("ramp", 1e-2, 16.0),
                                          ("loaded", 1e-2, 30.0)] for version in VERSIONS]
CVODE_RUNS.append(("2.0", "loaded", 1e-3, 23.0))


@pytest.mark.parametrize("version,profile,h,t_end", CVODE_RUNS)
def test_cvode_matches_the_co_simulation(plant_fmus, tmp_path, version, profile, h, t_end):
    rust = rust_run(tmp_path, profile, h, t_end)
    res = cvode(plant_fmus[version], rust, h, t_end)
    me = last_sample_at(res, rust["t"])
    worst = {n: float(np.max(np.abs(me[n] - rust[n]))) for n in ["x", "v", "z"]}
    print(f"FMI {version} ME (fmpy CVode, rtol {CVODE_RTOL}) vs CS, {profile} h={h}: "
          f"max |d| {worst}")
    assert worst["x"] <= 1e-6, worst
    np.testing.assert_array_equal(me["M"], rust["M"])
    # The load steps as time events: fmpy records at 10 s and 20 s before and after the event
    # iteration, and the mass changes exactly there.
    for t_load, before, after in [(10.0, 1.0, 2.0), (20.0, 2.0, 3.0)]:
        if t_load < t_end:
            at = res["M"][res["time"] == t_load]
            assert at[0] == before and at[-1] == after, (t_load, at)
            assert np.all(res["M"][res["time"] < t_load] <= before)


@pytest.mark.parametrize("profile,h,t_end", [("sine", 1e-2, 6.0), ("loaded", 1e-2, 30.0)])
def test_fmi3_model_exchange_is_the_fmi2_one(plant_fmus, tmp_path, profile, h, t_end):
    """The same CVode run on both archives: the same model code behind both layers, so every
    recorded value within 1e-12 (in fact identical), the events at the same times."""
    rust = rust_run(tmp_path, profile, h, t_end)
    fmi2, fmi3 = (cvode(plant_fmus[v], rust, h, t_end) for v in VERSIONS)
    assert len(fmi2) == len(fmi3)
    np.testing.assert_array_equal(fmi2["time"], fmi3["time"])
    worst = {n: float(np.max(np.abs(fmi3[n] - fmi2[n]))) for n in ["x", "v", "z", "M"]}
    print(f"FMI 3.0 ME vs FMI 2.0 ME (fmpy CVode), {profile} h={h}: max |d| {worst}")
    for name, d in worst.items():
        assert d <= 1e-12, (name, d)
