"""LuGreServo.ssp (src/ssp.rs) run by fmpy's SSP master, compared with the Rust master's case V.

What fmpy 0.3.32's simulate_ssp does (fmpy/ssp/simulation.py and ssd.py, read in its source):

- read_ssd validates SystemStructure.ssd against the SSP 1.0 schema and parses the system's
  parameter binding, but simulate_ssp applies only a ParameterSet passed as `parameter_set`
  (entries "plant.sigma0", "controller.case", ... go to the component whose name prefixes
  them). The test passes the binding read from the SSD back in; the bound values are the FMUs'
  start values anyway (case V is the controller's start value), so ignoring it would not change
  the result. DefaultExperiment, units and connector types are ignored.
- Each FMU: instantiate, setupExperiment(start_time), set the parameters,
  enter/exitInitializationMode. No values are exchanged at initialization: every connector
  value starts at 0.0, and the outputs at t = 0 are never read.
- While time < stop_time: for each component in SSD order (plant, controller): set its inputs
  from its connector values, doStep(time, step_size), read its outputs. Only after both have
  stepped are the connections applied (Jacobi: each FMU steps with the other's outputs from
  the previous communication point, so controller.u reaches the plant one step later than in
  the Rust master's Gauss-Seidel loop, and in the first step the plant gets u = 0, the
  controller x = v = a = 0). The row is labelled `time` but holds the values after the step,
  i.e. at time + step_size; a, which has direct feedthrough from u, is read before the new u
  is set. time += step_size accumulates (29.999000000013 for the last of 30000 rows).

cosim.jacobi_like_fmpy_ssp is that loop written out: it reproduces simulate_ssp to 1e-9 (in
fact bit for bit), which pins the semantics down. Against the Rust master (row k of the SSP vs
row k + 1 of case5.csv), the extra step of delay in the loop is an O(h) perturbation, so the two
cannot agree to 1e-9. Measured at h = 2e-3 / 1e-3 / 5e-4: max |dx| = 6.6e-3 / 3.2e-3 / 1.6e-3 m,
max |de| = 7.0e-3 / 3.3e-3 / 1.6e-3 m, irms(30 s) relative difference 6.3% / 2.1% / 0.83%:
first order in h. The friction-driven signals (F, u, z, F_hat, z_hat, z_m) switch at stick-slip
transitions that the delay moves by a step or more, so pointwise they differ by O(1) at a few
instants (max |du| = 4.6 N) while their RMS difference is about 11% of their RMS. The bounds
below are about twice what was measured at h = 1e-3.
"""

import time
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import ns, read_ssd, validate_tree
from lxml import etree

from cosim import CTRL_OUT, jacobi_like_fmpy_ssp, started

H, T_END = 1e-3, 30.0
PLANT_OUT = ["x", "v", "a", "F", "z", "M", "theta"]


@pytest.fixture(scope="session")
def ssp_file(fmu_dir):
    return fmu_dir / "LuGreServo.ssp"


@pytest.fixture(scope="session")
def binding(ssp_file):
    ssd = read_ssd(str(ssp_file))
    [b] = ssd.system.parameterBindings
    [parameter_set] = b.parameterValues
    return parameter_set


@pytest.fixture(scope="session")
def ssp_result(ssp_file, binding):
    t0 = time.perf_counter()
    res = simulate_ssp(str(ssp_file), stop_time=T_END, step_size=H, parameter_set=binding)
    print(f"\nsimulate_ssp, 30 s at h = 1e-3: {time.perf_counter() - t0:.2f} s")
    return res


def test_archive_and_ssd_as_fmpy_reads_them(ssp_file, fmu_dir):
    with zipfile.ZipFile(ssp_file) as zf:
        assert zf.namelist() == ["SystemStructure.ssd", "resources/LuGreMover.fmu",
                                 "resources/AdaptiveController.fmu"]
        for name in ["LuGreMover", "AdaptiveController"]:
            assert zf.read(f"resources/{name}.fmu") == (fmu_dir / f"{name}.fmu").read_bytes()
        root = etree.fromstring(zf.read("SystemStructure.ssd"))
    ssd = read_ssd(str(ssp_file))  # validates against the SSP 1.0 schema
    assert [(c.name, c.source) for c in ssd.system.elements] == [
        ("plant", "resources/LuGreMover.fmu"), ("controller", "resources/AdaptiveController.fmu")]
    connections = {(c.startElement, c.startConnector, c.endElement, c.endConnector)
                   for c in ssd.system.connections}
    # The loop, and the inputs no other component drives from the system's connectors.
    assert connections == {("plant", "x", "controller", "x"), ("plant", "v", "controller", "v"),
                           ("plant", "a", "controller", "a"), ("controller", "u", "plant", "u"),
                           (None, "m_load", "plant", "m_load"), (None, "x_ref", "controller", "x_ref"),
                           (None, "v_ref", "controller", "v_ref"), (None, "a_ref", "controller", "a_ref"),
                           (None, "mass_known", "controller", "mass_known")}
    assert [(c.name, c.kind) for c in ssd.system.connectors] == [
        ("m_load", "input"), ("x_ref", "input"), ("v_ref", "input"), ("a_ref", "input"),
        ("mass_known", "input")]
    # Typed as its variable: the Boolean input has a Boolean connector (fmpy keeps no type).
    [boolean] = root.findall("ssd:System/ssd:Connectors/ssd:Connector[@name='mass_known']/ssc:Boolean",
                             namespaces=ns)
    # OMSimulator's annotation on the root system: its fixed-step master at the FMUs' step.
    oms = {"oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"}
    [master] = root.findall("ssd:System/ssd:Annotations/ssc:Annotation[@type='org.openmodelica']/"
                            "oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster",
                            namespaces={**ns, **oms})
    assert master.get("description") == "oms-ma" and float(master.get("stepSize")) == H
    # The SSD schema lets any content into ParameterValues: check the set against its own.
    parameter_set = root.find("ssd:System/ssd:ParameterBindings/ssd:ParameterBinding/"
                              "ssd:ParameterValues/ssv:ParameterSet", namespaces=ns)
    validate_tree(parameter_set, "SystemStructureParameterValues.xsd")


def test_binding_is_case_v_and_the_fmu_start_values(binding, fmu_dir):
    values = {p.name: (p.type, p.value) for p in binding.parameters}
    assert values["controller.case"] == ("Integer", "5")
    assert values["plant.sigma1"] == ("Real", "316.22776601683796")
    starts = {}
    for element, fmu in [("plant", "LuGreMover"), ("controller", "AdaptiveController")]:
        md = read_model_description(str(fmu_dir / f"{fmu}.fmu"))
        starts.update({f"{element}.{v.name}": v.start for v in md.modelVariables})
    for name, (_, value) in values.items():
        assert float(value) == float(starts[name]), name


def test_simulate_ssp_is_the_jacobi_loop_read_in_its_source(ssp_result, fmu_dir):
    with started(fmu_dir / "LuGreMover.fmu", "plant") as plant, \
            started(fmu_dir / "AdaptiveController.fmu", "controller", {"case": 5}) as ctrl:
        replica = jacobi_like_fmpy_ssp(plant, ctrl, H, T_END)
    assert len(ssp_result) == len(replica["time"]) == 30000
    worst = max(float(np.max(np.abs(ssp_result[name] - replica[name]))) for name in replica)
    print(f"\nmax |simulate_ssp - Jacobi replica| = {worst:.3e}")
    assert worst <= 1e-9
    # Inputs are the outputs of the same row (connections applied after both steps).
    for src, dst in [("plant.x", "controller.x"), ("plant.v", "controller.v"),
                     ("plant.a", "controller.a"), ("controller.u", "plant.u")]:
        assert np.array_equal(ssp_result[src], ssp_result[dst])
    # a (direct feedthrough from u) was read with the u held over the step: the previous row's.
    u_held = np.concatenate(([0.0], ssp_result["plant.u"][:-1]))
    a = (u_held - ssp_result["plant.F"]) / ssp_result["plant.M"]
    assert np.max(np.abs(ssp_result["plant.a"] - a)) <= 1e-9


def test_simulate_ssp_agrees_with_the_rust_master_case_v(ssp_result, rust_paper):
    rust = rust_paper[5]
    n = len(ssp_result)
    after = {name: rust[name][1:n + 1] for name in rust.dtype.names}  # rows at time + h
    np.testing.assert_allclose(ssp_result["time"] + H, after["t"], rtol=0, atol=1e-10)

    def col(name):
        element = "plant" if name in PLANT_OUT else "controller"
        return ssp_result[f"{element}.{name}"]

    names = PLANT_OUT + CTRL_OUT
    max_diff = {name: float(np.max(np.abs(col(name) - after[name]))) for name in names}
    rms_ratio = {name: float(np.sqrt(np.mean((col(name) - after[name]) ** 2))
                             / np.sqrt(np.mean(after[name] ** 2))) for name in names}
    e = np.concatenate(([rust["e"][0]], col("e")))
    irms30 = np.sqrt(np.sum(0.5 * (e[1:] ** 2 + e[:-1] ** 2) * H) / T_END)
    irms_rel = float(abs(irms30 - rust["irms"][-1]) / rust["irms"][-1])
    print("\nSSP vs Rust case V: " + ", ".join(
        f"{k}: max {max_diff[k]:.2e} rms/rms {rms_ratio[k]:.2e}" for k in names)
        + f"; irms30 {irms30:.6f} vs {rust['irms'][-1]:.6f} (rel {irms_rel:.2%})")

    # The reference is a function of time only: just the accumulated time differs.
    assert max_diff["xd"] <= 1e-9
    # O(h) from the extra delay of a step in the loop (see the module docstring).
    assert max_diff["x"] <= 6.5e-3
    assert max_diff["e"] <= 6.5e-3
    assert max_diff["v"] <= 5e-2
    assert max_diff["theta1_hat"] <= 0.16
    assert max_diff["theta2_hat"] <= 3e-2
    assert max_diff["M_hat"] <= 5e-2
    assert irms_rel <= 0.04
    for name in ["u", "F", "z", "F_hat", "z_hat", "z_m", "e"]:
        assert rms_ratio[name] <= 0.2, (name, rms_ratio[name])
    # a is read before the new u is set (and u jumps at stick-slip transitions): only its RMS.
    assert rms_ratio["a"] <= 1.0
    # The load steps: the accumulated time puts fmpy's step end just past 10 s, so the switch
    # shows one sample earlier; otherwise M and theta are the same.
    for name in ["M", "theta"]:
        assert np.count_nonzero(col(name) != after[name]) <= 2, name
