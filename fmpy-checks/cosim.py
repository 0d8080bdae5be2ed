"""Two closed-loop masters written on fmpy's FMU2Slave, for the checks of the packaged FMUs; the
first also steps the FMI 3.0 archives (fmpy.fmi3.FMU3Slave, behind the same five calls).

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
from fmpy.fmi3 import FMU3Slave

# The Rust master's CSV columns (closed_loop::COLUMNS) and the outputs it reads, in its order.
COLUMNS = ["t", "xd", "x", "e", "v", "a", "u", "F", "F_hat", "F_err", "z", "z_hat", "z_m",
           "theta", "theta1_hat", "theta2_hat", "M", "M_hat", "irms"]
PLANT_OUT = ["x", "v", "a", "F", "z", "theta", "M"]
CTRL_OUT = ["u", "e", "xd", "F_hat", "z_hat", "z_m", "theta1_hat", "theta2_hat", "M_hat"]


class Fmi3Calls:
    """An FMU3Slave behind the FMI 2.0 names the masters call (getReal, setReal, doStep): the
    Float64 functions, and fmi3DoStep with its lastSuccessfulTime checked."""

    def __init__(self, fmu):
        self.fmu = fmu

    def getReal(self, vr):
        return self.fmu.getFloat64(vr)

    def setReal(self, vr, values):
        self.fmu.setFloat64(vr, values)

    def doStep(self, t, h):
        event, terminate, early, last = self.fmu.doStep(t, h)
        assert (event, terminate, early, last) == (False, False, False, t + h), (t, h)


class Slave:
    """One initialized FMU2Slave or FMU3Slave with its value references by name."""

    def __init__(self, fmu, unzipdir, vrs):
        self.fmu, self.unzipdir, self.vrs = fmu, unzipdir, vrs

    def vr(self, *names):
        return [self.vrs[n] for n in names]


@contextmanager
def started(path, instance_name, integers=None):
    """Extracts and instantiates `path` (FMI 2.0 or 3.0, as its description says), sets
    `integers` {name: value} by value reference (fmi2SetInteger after setupExperiment(t0 = 0), as
    the Rust master does; fmi3SetInt64, the enumerations' function, before
    fmi3EnterInitializationMode(t0 = 0)), and initializes."""
    md = read_model_description(str(path))
    unzipdir = extract(str(path))
    fmi3 = md.fmiVersion.startswith("3.")
    make = FMU3Slave if fmi3 else FMU2Slave
    fmu = make(guid=md.guid, unzipDirectory=unzipdir,
               modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    try:
        fmu.instantiate()
        try:
            if fmi3:
                for name, value in (integers or {}).items():
                    fmu.setInt64([vrs[name]], [int(value)])
                fmu.enterInitializationMode(startTime=0.0)
            else:
                fmu.setupExperiment(startTime=0.0)
                for name, value in (integers or {}).items():
                    fmu.setInteger([vrs[name]], [int(value)])
                fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            yield Slave(Fmi3Calls(fmu) if fmi3 else fmu, unzipdir, vrs)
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


def summary(trace):
    """The paper's summary of a trace, as src/master/closed_loop.rs's Summary::of computes it
    (trapezoid rule): {column of summary.csv: value}."""
    t = trace["t"]

    def rms_until(name, t_end):
        y, integral, reached = trace[name], 0.0, False
        for k in range(1, len(t)):
            if t[k] > t_end * (1.0 + 1e-12):
                break
            integral += 0.5 * (y[k] * y[k] + y[k - 1] * y[k - 1]) * (t[k] - t[k - 1])
            reached = abs(t[k] - t_end) <= 1e-9 * max(t_end, 1.0)
        return float(np.sqrt(integral / t_end)) if reached else float("nan")

    return {
        "irms10": rms_until("e", 10.0),
        "irms20": rms_until("e", 20.0),
        "irms30": rms_until("e", 30.0),
        "max_abs_e": float(np.max(np.abs(trace["e"]))),
        "M_hat_final": float(trace["M_hat"][-1]),
        "theta1_hat_final": float(trace["theta1_hat"][-1]),
        "theta2_hat_final": float(trace["theta2_hat"][-1]),
        "friction_err_rms": rms_until("F_err", float(t[-1])),
    }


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
