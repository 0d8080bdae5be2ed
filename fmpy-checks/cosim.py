"""Two closed-loop masters written on fmpy.fmi2.FMU2Slave, for the checks of the packaged FMUs.

- `gauss_seidel` is the Rust master of src/master/ (the exchange of mod.rs, the recording of
  closed_loop.rs), call for call: at t_k = k h, get x, v from the plant, set them into the
  controller, get u, set u into the plant, get a, set a into the controller, then get all plant
  and all controller outputs, record, then doStep the plant and then the controller from t_k with
  step (k+1) h - k h.
- `jacobi_like_fmpy_ssp` is the loop of fmpy 0.3.32's `fmpy.ssp.simulation.simulate_ssp`, as
  read in its source (see test_ssp.py), so that the SSP result can be explained exactly.
"""

import shutil
from contextlib import contextmanager

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

# The Rust master's CSV columns (closed_loop::COLUMNS) and the outputs it reads, in its order.
COLUMNS = ["t", "xd", "x", "e", "v", "a", "u", "F", "F_hat", "F_err", "z", "z_hat", "z_m",
           "theta", "theta1_hat", "theta2_hat", "M", "M_hat", "irms"]
PLANT_OUT = ["x", "v", "a", "F", "z", "theta", "M"]
CTRL_OUT = ["u", "e", "xd", "F_hat", "z_hat", "z_m", "theta1_hat", "theta2_hat", "M_hat"]


class Slave:
    """One initialized FMU2Slave with its value references by name."""

    def __init__(self, fmu, unzipdir, vrs):
        self.fmu, self.unzipdir, self.vrs = fmu, unzipdir, vrs

    def vr(self, *names):
        return [self.vrs[n] for n in names]


@contextmanager
def started(path, instance_name, integers=None):
    """Extracts and instantiates `path`, sets `integers` {name: value} by value reference with
    fmi2SetInteger after setupExperiment(t0 = 0), as the Rust master does, and initializes."""
    md = read_model_description(str(path))
    unzipdir = extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    try:
        fmu.instantiate()
        try:
            fmu.setupExperiment(startTime=0.0)
            for name, value in (integers or {}).items():
                fmu.setInteger([vrs[name]], [int(value)])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            yield Slave(fmu, unzipdir, vrs)
            fmu.terminate()
        finally:
            fmu.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)


def gauss_seidel(plant, ctrl, h, t_end):
    """The Rust master's loop; returns {column: array} for every column of COLUMNS."""
    p, c = plant.fmu, ctrl.fmu
    p_out, c_out = plant.vr(*PLANT_OUT), ctrl.vr(*CTRL_OUT)
    p_xv, p_u, p_a = p_out[:2], plant.vr("u"), plant.vr("a")
    c_xv, c_a, c_u = ctrl.vr("x", "v"), ctrl.vr("a"), c_out[:1]
    n = int(round(t_end / h))
    rows = np.empty((n + 1, len(COLUMNS)))
    e2_integral, e_prev = 0.0, 0.0
    for k in range(n + 1):
        t = k * h
        c.setReal(c_xv, p.getReal(p_xv))
        p.setReal(p_u, c.getReal(c_u))
        c.setReal(c_a, p.getReal(p_a))
        x, v, a, friction, z, theta, mass = p.getReal(p_out)
        u, e, xd, f_hat, z_hat, z_m, theta1_hat, theta2_hat, m_hat = c.getReal(c_out)
        # irms as src/master/closed_loop.rs computes it, operation for operation.
        if k > 0:
            e2_integral += 0.5 * (e * e + e_prev * e_prev) * h
        e_prev = e
        irms = np.sqrt(e2_integral / t) if k > 0 else abs(e)
        rows[k] = (t, xd, x, e, v, a, u, friction, f_hat, friction - f_hat, z, z_hat, z_m,
                   theta, theta1_hat, theta2_hat, mass, m_hat, irms)
        if k < n:
            dt = (k + 1) * h - t
            p.doStep(t, dt)
            c.doStep(t, dt)
    return {name: rows[:, i] for i, name in enumerate(COLUMNS)}


def jacobi_like_fmpy_ssp(plant, ctrl, h, t_end):
    """simulate_ssp's loop for this system: every connector starts at 0.0; while time < t_end,
    each component (plant, then controller) gets its inputs from the connector values, steps
    from `time` by h and has its outputs read; only then are the connections applied; the row
    is labelled `time` but holds the values after the step; time += h accumulates. Returns
    {"time": ..., "plant.x": ..., "controller.u": ...} for the outputs of both FMUs."""
    p, c = plant.fmu, ctrl.fmu
    p_names = ["x", "v", "a", "F", "z", "M", "theta"]
    p_out, c_out = plant.vr(*p_names), ctrl.vr(*CTRL_OUT)
    p_u, c_xva = plant.vr("u"), ctrl.vr("x", "v", "a")
    u, xva = [0.0], [0.0, 0.0, 0.0]
    rows, time = [], 0.0
    while time < t_end:
        p.setReal(p_u, u)
        p.doStep(time, h)
        po = p.getReal(p_out)
        c.setReal(c_xva, xva)
        c.doStep(time, h)
        co = c.getReal(c_out)
        u, xva = co[:1], po[:3]
        rows.append([time, *po, *co])
        time += h
    rows = np.array(rows)
    names = ["time"] + [f"plant.{n}" for n in p_names] + [f"controller.{n}" for n in CTRL_OUT]
    return {name: rows[:, i] for i, name in enumerate(names)}
