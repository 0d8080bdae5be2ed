"""Model exchange through fmpy's low-level API, for the checks of the packaged FMUs: an instance
of either standard (fmpy.fmi2.FMU2Model or fmpy.fmi3.FMU3Model) behind the same few calls, and
the closed loop of the plant and the controller as one ODE, integrated by scipy from time event
to time event, with the event iteration of both FMUs at each.

The loop is evaluated as the Rust master of tests/controller_me.rs does: both FMUs at (t, y),
the plant's x and v into the controller, its u into the plant, the plant's a back into the
controller (u feeds through from x and v, the plant's a from u: that order resolves both), then
both FMUs' derivatives.
"""

import shutil
from ctypes import POINTER, c_double

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model
from scipy.integrate import solve_ivp


class MeInstance:
    """One model-exchange instance, instantiated and initialized at t = 0 with the Float64/Real
    parameters `reals` and the Enumeration/Integer ones `ints` set: in event mode, as
    fmi2ExitInitializationMode and fmi3ExitInitializationMode leave it."""

    def __init__(self, path, name, reals=None, ints=None):
        md = read_model_description(str(path))
        self.fmi3 = md.fmiVersion == "3.0"
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.nx = len(md.derivatives)
        self.unzipdir = extract(str(path))
        make = FMU3Model if self.fmi3 else FMU2Model
        self.fmu = fmu = make(guid=md.guid, unzipDirectory=self.unzipdir,
                              modelIdentifier=md.modelExchange.modelIdentifier,
                              instanceName=name)
        fmu.instantiate()
        if self.fmi3:
            self._get, self._set, self._set_int = fmu.getFloat64, fmu.setFloat64, fmu.setInt64
            self._dx, self._update = fmu.getContinuousStateDerivatives, fmu.updateDiscreteStates
            fmu.enterInitializationMode(startTime=0.0)
        else:
            self._get, self._set, self._set_int = fmu.getReal, fmu.setReal, fmu.setInteger
            self._dx, self._update = fmu.getDerivatives, fmu.newDiscreteStates
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
        for n, x in (reals or {}).items():
            self._set([self.vr[n]], [x])
        for n, i in (ints or {}).items():
            self._set_int([self.vr[n]], [i])
        fmu.exitInitializationMode()
        self.x = np.zeros(self.nx)
        self.dx = np.zeros(self.nx)
        # fmi2Real and fmi3Float64 are both C doubles.
        self._px = self.x.ctypes.data_as(POINTER(c_double))
        self._pdx = self.dx.ctypes.data_as(POINTER(c_double))

    def get(self, names):
        return self._get([self.vr[n] for n in names])

    def set(self, names, values):
        self._set([self.vr[n] for n in names], list(values))

    def set_time(self, t):
        self.fmu.setTime(t)

    def set_states(self, x):
        self.x[:] = x
        self.fmu.setContinuousStates(self._px, self.nx)

    def states(self):
        self.fmu.getContinuousStates(self._px, self.nx)
        return self.x.copy()

    def nominals(self):
        self.fmu.getNominalsOfContinuousStates(self._px, self.nx)
        return self.x.copy()

    def derivatives(self):
        self._dx(self._pdx, self.nx)
        return self.dx.copy()

    def enter_event_mode(self):
        self.fmu.enterEventMode()

    def event_iteration(self):
        """fmi2NewDiscreteStates / fmi3UpdateDiscreteStates until no further one is needed,
        then continuous-time mode; the next time event (None if none)."""
        while True:
            needed, terminate, _, _, defined, next_time = self._update()
            assert not terminate, "the FMU asked to terminate"
            if not needed:
                break
        self.fmu.enterContinuousTimeMode()
        return next_time if defined else None

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


class ClosedLoop:
    """The plant and the controller in model exchange as one system y = [plant states,
    controller states]."""

    def __init__(self, plant, ctrl):
        self.plant, self.ctrl = plant, ctrl
        self.n_rhs = 0

    def exchange(self):
        self.ctrl.set(["x", "v"], self.plant.get(["x", "v"]))
        self.plant.set(["u"], self.ctrl.get(["u"]))
        self.ctrl.set(["a"], self.plant.get(["a"]))

    def at(self, t, y):
        np_ = self.plant.nx
        for fmu, part in ((self.plant, y[:np_]), (self.ctrl, y[np_:])):
            fmu.set_time(t)
            fmu.set_states(part)
        self.exchange()

    def rhs(self, t, y):
        self.n_rhs += 1
        self.at(t, y)
        return np.concatenate([self.plant.derivatives(), self.ctrl.derivatives()])

    def states(self):
        return np.concatenate([self.plant.states(), self.ctrl.states()])

    def start(self):
        """The event iteration at t = 0 that ends initialization; the next time event."""
        self.exchange()
        nexts = [fmu.event_iteration() for fmu in (self.plant, self.ctrl)]
        nexts = [e for e in nexts if e is not None]
        return min(nexts) if nexts else None

    def event(self, t):
        """The event iteration of both FMUs at t (after the continuous state of t is set); the
        next time event of either."""
        for fmu in (self.plant, self.ctrl):
            fmu.enter_event_mode()
            fmu.set_time(t)
        self.exchange()
        nexts = [fmu.event_iteration() for fmu in (self.plant, self.ctrl)]
        nexts = [e for e in nexts if e is not None]
        return min(nexts) if nexts else None


def integrate_loop(loop, h, t_end, method, rtol, atol):
    """Integrates the loop from its initialization (in event mode) to t_end with scipy's
    `method`, restarted at every time event the FMUs announce, after the event iteration there.
    Returns the times t_k = k h, the states at each (at an event time, those before the event)
    and the events handled, (time, largest change of a state in the event iteration)."""
    next_event = loop.start()
    times = np.arange(round(t_end / h) + 1) * h
    rows = [loop.states()]
    events = []
    t, y = 0.0, rows[0]
    while t < t_end:
        stop = t_end if next_event is None or next_event > t_end else next_event
        inside = times[(times > t + 1e-12) & (times < stop - 1e-12)]
        sol = solve_ivp(loop.rhs, (t, stop), y, method=method, rtol=rtol, atol=atol,
                        t_eval=np.r_[inside, stop])
        assert sol.success, f"{method} at t = {t}: {sol.message}"
        t, y = stop, sol.y[:, -1]
        # stop is a sample too when it is on the grid (the end, or an event at some t_k).
        on_grid = np.any(np.abs(times - stop) <= 1e-12)
        rows.extend(sol.y.T if on_grid else sol.y.T[:-1])
        if next_event is not None and stop == next_event:
            loop.at(t, y)
            next_event = loop.event(t)
            after = loop.states()
            events.append((t, float(np.max(np.abs(after - y)))))
            y = after
    return times, np.array(rows), events
