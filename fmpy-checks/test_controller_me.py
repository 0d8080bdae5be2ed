"""AdaptiveController.fmu as a model-exchange FMU in fmpy, both archives (FMI 2.0 and FMI 3.0):
the description of both interfaces; the closed loop of both model-exchange FMUs (plant and
controller) driven through fmpy's low-level API and integrated by scipy's Radau against the Rust
continuous loop of the same scenario (`lugre-servo continuous`, the plant's and the
controller's equations as one system, no FMU), with the time events of both FMUs; and the FMI
3.0 model exchange against the FMI 2.0 one, evaluation by evaluation."""

import functools
import io
import time
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from conftest import cargo_run
from me import ClosedLoop, MeInstance, integrate_loop

VERSIONS = ["2.0", "3.0"]
CASES = [1, 2, 3, 4, 5, 6]
STATES = ["w", "z_hat", "theta1_hat", "u_f", "q", "theta2_hat", "yf", "af", "ff", "M_hat",
          "kF_hat"]
OUTPUTS = ["u", "e", "xd", "F_hat", "z_hat", "theta1_hat", "theta2_hat", "M_hat", "z_m",
           "kF_hat"]

# The scenario of tests/controller_me.rs: both load steps and, in case VI, both estimator modes
# within 3 s.
H, T_END = 1e-2, 3.0
PLANT_PARAMS = {"load1_time": 1.5, "load2_time": 2.5}
CTRL_PARAMS = {"cal_T": 1.0}
# Radau at rtol 1e-10 (atol 1e-10 times each state's nominal) is within 6.3e-12 m of the
# continuous loop in x, and within 8e-9 nominals in every controller state (case I's w, the lag
# state, with the largest relative error); LSODA and BDF at the same tolerance err by up to
# 5e-10 m and 1.2e-6 nominals (case I), so Radau is the solver whose error leaves room for a
# bound that catches a wrong derivative.
RTOL = 1e-10
X_TOL = 1e-10
STATE_TOL = 1e-7
# The continuous loop's own tolerance: at its default 1e-10 its case VI moves by 1e-10 m when
# tightened to 1e-12, as much as the error being measured.
REFERENCE_RTOL = "1e-12"


@pytest.fixture(scope="session")
def archives(fmu_dir):
    """{version: (plant archive, controller archive)}."""
    return {"2.0": (fmu_dir / "LuGreMover.fmu", fmu_dir / "AdaptiveController.fmu"),
            "3.0": (fmu_dir / "3.0" / "LuGreMover.fmu", fmu_dir / "3.0" / "AdaptiveController.fmu")}


def me_flag(path, version):
    """providesDirectionalDerivative(s) of <ModelExchange>, as written in the XML (fmpy reads
    FMI 3.0's plural spelling into no field); None if absent."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    name = {"2.0": "providesDirectionalDerivative", "3.0": "providesDirectionalDerivatives"}
    return root.find("ModelExchange").get(name[version])


@pytest.mark.parametrize("version", VERSIONS)
def test_validate_reports_no_problem(archives, version):
    assert validate_fmu(str(archives[version][1])) == []


@pytest.mark.parametrize("version", VERSIONS)
def test_one_description_declares_both_interfaces(archives, version):
    path = archives[version][1]
    md = read_model_description(str(path))
    assert md.fmiVersion == version
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier \
        == "AdaptiveController"
    assert me_flag(path, version) == "false"
    assert md.numberOfEventIndicators == 0
    assert [d.variable.derivative.name for d in md.derivatives] == [f"states.{n}" for n in STATES]
    assert [d.variable.name for d in md.derivatives] == [f"der(states.{n})" for n in STATES]
    # u feeds through from the measured x and v, not from a, which only the mass estimators'
    # state equations read.
    deps = {o.variable.name: {k.name for k in o.dependencies} for o in md.outputs}
    assert {"x", "v"} <= deps["u"] and "a" not in deps["u"], deps["u"]
    with_a = [d.variable.name for d in md.derivatives if "a" in {k.name for k in d.dependencies}]
    assert with_a, "no derivative depends on a"


@functools.lru_cache(maxsize=None)
def reference(case):
    """The Rust continuous loop of the scenario, sampled every H."""
    text = cargo_run("continuous", "--case", str(case), "--h", str(H), "--t-end", str(T_END),
                     "--load1-time", str(PLANT_PARAMS["load1_time"]),
                     "--load2-time", str(PLANT_PARAMS["load2_time"]),
                     "--cal-t", str(CTRL_PARAMS["cal_T"]), "--rtol", REFERENCE_RTOL)
    return np.genfromtxt(io.StringIO(text), delimiter=",", names=True)


def instances(archives, version, case):
    plant_path, ctrl_path = archives[version]
    plant = MeInstance(plant_path, f"plant-{version}-{case}", PLANT_PARAMS)
    ctrl = MeInstance(ctrl_path, f"ctrl-{version}-{case}", CTRL_PARAMS, {"case": case})
    return plant, ctrl


_loops = {}


def closed_loop(archives, version, case):
    """The closed loop of both model-exchange FMUs, integrated once per (version, case):
    (times, states, events, nominals, seconds, right-hand-side evaluations)."""
    key = (version, case)
    if key not in _loops:
        plant, ctrl = instances(archives, version, case)
        try:
            loop = ClosedLoop(plant, ctrl)
            nominals = np.r_[plant.nominals(), ctrl.nominals()]
            t0 = time.perf_counter()
            times, rows, events = integrate_loop(loop, H, T_END, "Radau", RTOL, RTOL * nominals)
            elapsed = time.perf_counter() - t0
        finally:
            plant.free()
            ctrl.free()
        _loops[key] = (times, rows, events, nominals, elapsed, loop.n_rhs)
    return _loops[key]


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("version", VERSIONS)
def test_closed_loop_of_both_me_fmus_is_the_continuous_loop(archives, version, case):
    times, rows, events, nominals, elapsed, n_rhs = closed_loop(archives, version, case)
    ref = reference(case)
    np.testing.assert_allclose(ref["t"], times, rtol=0, atol=1e-12)
    # The time events: the load steps the plant announces, and case VI's end of calibration;
    # no state jumps at any of them (the continuous loop's states are continuous there too).
    assert [e for e, _ in events] == ([1.0, 1.5, 2.5] if case == 6 else [1.5, 2.5])
    assert all(jump == 0.0 for _, jump in events), events
    dx = float(np.max(np.abs(rows[:, 0] - ref["x"])))
    # Each controller state the continuous loop has for this case, in units of its nominal.
    scaled = {n: float(np.max(np.abs(rows[:, 3 + i] - ref[n]))) / nominals[3 + i]
              for i, n in enumerate(STATES) if n in ref.dtype.names}
    worst = max(scaled, key=scaled.get)
    print(f"\nFMI {version} case {case}: ME loop (Radau rtol {RTOL}, {n_rhs} evaluations, "
          f"{elapsed:.2f} s) vs continuous loop: max |dx| {dx:.2e} m, worst state {worst} "
          f"{scaled[worst]:.2e} nominals; events at {[e for e, _ in events]}")
    assert len(scaled) == (7 if case == 6 else 6)
    assert dx <= X_TOL
    for name, d in scaled.items():
        assert d <= STATE_TOL, (name, d)
    # The loop moves: the comparison is of a tracking run, not of a loop at rest.
    assert np.max(np.abs(ref["x"])) > 0.05


@pytest.mark.parametrize("case", CASES)
def test_fmi3_derivatives_are_the_fmi2_ones(archives, case):
    """Both archives' controllers at the same points (time, states, inputs), the time events
    handled in both as they come: derivatives and outputs identical, bit for bit (the same
    model code behind both standards); and so are the two closed loops. The points are the
    continuous loop's samples, with a from its v by differences (any value would do; these are
    plausible)."""
    ref = reference(case)
    a = np.gradient(ref["v"], ref["t"])
    ctrls = [MeInstance(archives[v][1], f"ctrl-{v}-{case}-points", CTRL_PARAMS, {"case": case})
             for v in VERSIONS]
    try:
        nexts = []
        for c in ctrls:
            c.set(["x", "v", "a"], [0.0, 0.0, 0.0])
            nexts.append(c.event_iteration())
        assert nexts[0] == nexts[1]
        next_event = nexts[0]
        x = ctrls[0].states()
        cols = [n for n in STATES if n in ref.dtype.names]
        slots = [STATES.index(n) for n in cols]
        n_events, moving = 0, np.zeros(len(STATES), dtype=bool)
        for k in range(len(ref)):
            t = float(ref["t"][k])
            if next_event is not None and t >= next_event:
                found = []
                for c in ctrls:
                    c.enter_event_mode()
                    c.set_time(next_event)
                    found.append(c.event_iteration())
                assert found[0] == found[1]
                next_event, n_events = found[0], n_events + 1
            x[slots] = [ref[n][k] for n in cols]
            seen = []
            for c in ctrls:
                c.set_time(t)
                c.set_states(x)
                c.set(["x", "v", "a"], [ref["x"][k], ref["v"][k], a[k]])
                seen.append(np.r_[c.derivatives(), c.get(OUTPUTS)])
            np.testing.assert_array_equal(seen[1], seen[0], err_msg=f"t = {t}")
            moving |= seen[0][:len(STATES)] != 0
        assert n_events == (1 if case == 6 else 0)
        # Equal, and not for want of anything to compare: most of the case's states move.
        assert moving[slots].sum() >= 3, [n for n, m in zip(STATES, moving) if m]
        assert not moving[[i for i in range(len(STATES)) if i not in slots]].any()
    finally:
        for c in ctrls:
            c.free()
    loops = [closed_loop(archives, v, case) for v in VERSIONS]
    np.testing.assert_array_equal(loops[1][1], loops[0][1])
    print(f"\ncase {case}: FMI 3.0 = FMI 2.0 at {len(ref)} points ({len(STATES)} derivatives, "
          f"{len(OUTPUTS)} outputs), and the two ME loops identical")


@pytest.mark.parametrize("case", [5, 6])
def test_locals_are_those_of_the_instant_also_outside_the_bounds(archives, case):
    """der(states.*) read by fmi2GetReal equals fmi2GetDerivatives in initialization, event and
    continuous-time mode, also with estimates set past their bounds (theta2_hat = -3, M_hat =
    20 kg, z_hat = 1 m), where the outputs are those of the bounds and the states stay as set."""
    from ctypes import c_double
    from fmpy import extract
    from fmpy.fmi2 import FMU2Model
    path = archives["2.0"][1]
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ders = [vr[f"der(states.{s})"] for s in STATES]
    n = len(STATES)
    m = FMU2Model(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.modelExchange.modelIdentifier, instanceName="locals")

    def derivatives():
        dx = (c_double * n)()
        m.getDerivatives(dx, n)
        return list(dx)

    m.instantiate()
    m.setupExperiment(startTime=0.0)
    m.setInteger([vr["case"]], [case])
    m.enterInitializationMode()
    assert m.getReal(ders) == derivatives()
    m.exitInitializationMode()
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    x = (c_double * n)()
    m.getContinuousStates(x, n)
    x[STATES.index("theta2_hat")], x[STATES.index("M_hat")], x[STATES.index("z_hat")] = -3.0, 20.0, 1.0
    m.setTime(0.7)
    m.setContinuousStates(x, n)
    dx = derivatives()
    assert all(np.isfinite(dx)) and m.getReal(ders) == dx
    outs = m.getReal([vr["theta2_hat"], vr["M_hat"], vr["z_hat"], vr["states.theta2_hat"]])
    assert outs == [0.1, 10.0, 1.5e-4, -3.0], outs
    m.enterEventMode()
    assert m.getReal(ders) == derivatives()
    m.terminate()
    m.freeInstance()
