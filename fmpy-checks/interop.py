"""Inputs for and comparison of scripts/interop.sh's fmusim runs (see there).

interop.py inputs CASE_CSV OUT_DIR   -> OUT_DIR/plant_inputs.csv, OUT_DIR/controller_inputs.csv
interop.py compare CASE_CSV OUT_DIR  -> exit status 1 if a replay differs from the recording
interop.py same FMI2_CSV FMI3_CSV    -> exit status 1 unless the two fmusim runs agree to 1e-12
interop.py me-inputs OPEN_LOOP_CSV OUT_CSV     -> the open loop's u(t_k), held, as fmusim input
interop.py me-compare OPEN_LOOP_CSV FMUSIM_CSV -> exit status 1 if the model-exchange run
                                                  differs from the co-simulation
interop.py me-controller-inputs CASE_CSV OUT_CSV -> x, v, a of a recorded case every 10 ms, held
interop.py me-controller-compare FMUSIM_CSV INPUTS_CSV [NAME VALUE]... -> exit status 1 unless
    fmusim's model exchange of the controller (start values NAME VALUE) equals fmpy's
"""

import sys
from pathlib import Path

import numpy as np

TOL = 1e-6
# run: (FMU, inputs, states compared with the recording row by row, outputs that feed through
# from the inputs). fmusim records row k after the step to t_k, before it sets the inputs of t_k:
# a feedthrough output there combines the states of t_k with the inputs of t_{k-1}, a value the
# closed loop never had. It is compared with the same FMU replayed through fmpy in that order
# (inputs of t_{k-1}, doStep, read), whose states are in turn the recording's.
RUNS = {
    "plant_case5": ("LuGreMover", ["u"], ["x", "v", "z", "F", "M", "theta"], ["a"]),
    "controller_case5": ("AdaptiveController", ["x", "v", "a"],
                         ["z_hat", "theta1_hat", "theta2_hat", "M_hat", "xd"],
                         ["u", "e", "F_hat", "z_m"]),
}


def replay(fmu_path, rec, inputs, outputs):
    """The FMU under the recorded inputs, outputs read as fmusim records them."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu_path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="replay")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    ins, outs = [vr[n] for n in inputs], [vr[n] for n in outputs]
    fmu.setReal(ins, [float(rec[n][0]) for n in inputs])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    rows = [fmu.getReal(outs)]
    for k in range(len(rec) - 1):
        fmu.setReal(ins, [float(rec[n][k]) for n in inputs])
        fmu.doStep(float(rec["t"][k]), float(rec["t"][k + 1] - rec["t"][k]))
        rows.append(fmu.getReal(outs))
    fmu.terminate()
    fmu.freeInstance()
    return {n: np.array([r[i] for r in rows]) for i, n in enumerate(outputs)}


def read(path):
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="")


def write(path, t, cols):
    names = ["time", *cols]
    data = np.column_stack([t, *cols.values()])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def inputs(case_csv, out):
    rec = read(case_csv)
    write(out / "plant_inputs.csv", rec["t"], {"u": rec["u"]})
    write(out / "controller_inputs.csv", rec["t"], {"x": rec["x"], "v": rec["v"], "a": rec["a"]})


def compare(case_csv, out, fmu_dir=Path("target/fmu")):
    rec = read(case_csv)
    ok = True
    for run, (fmu, inputs, states, feedthrough) in RUNS.items():
        path = out / f"{run}.csv"
        sim = read(path) if path.is_file() and path.stat().st_size else None
        if sim is None or sim.ndim == 0 or len(sim) != len(rec):
            print(f"{run}: fmusim wrote {0 if sim is None or sim.ndim == 0 else len(sim)} of "
                  f"{len(rec)} rows")
            ok = False
            continue
        ok &= bool(np.allclose(sim["time"], rec["t"], rtol=0, atol=1e-9))
        for name in states:
            d = float(np.max(np.abs(sim[name] - rec[name])))
            print(f"{run}: max |{name} - recorded| = {d:.3e}")
            ok &= d <= TOL
        lagged = replay(fmu_dir / f"{fmu}.fmu", rec, inputs, feedthrough)
        for name in feedthrough:
            d = float(np.max(np.abs(sim[name] - lagged[name])))
            print(f"{run}: max |{name} - replay with the inputs one sample late| = {d:.3e}")
            ok &= d <= TOL
    return ok


def same(fmi2_csv, fmi3_csv, tol=1e-12):
    """An FMI 3.0 run against the FMI 2.0 run of the same FMU: the same rows and columns, every
    value within `tol`; prints the largest difference per column."""
    a, b = read(fmi2_csv), read(fmi3_csv)
    if a.shape != b.shape or a.dtype.names != b.dtype.names:
        print(f"{fmi3_csv.name}: {b.shape} rows of {b.dtype.names}, the FMI 2.0 run has "
              f"{a.shape} of {a.dtype.names}")
        return False
    worst = {n: float(np.max(np.abs(a[n] - b[n]))) for n in a.dtype.names}
    print(f"{fmi3_csv.stem}: {len(a)} rows; max |FMI 3.0 - FMI 2.0| = "
          + ", ".join(f"{n} {d:.1e}" for n, d in worst.items()))
    return all(d <= tol for d in worst.values())



def me_inputs(open_loop_csv, out_csv):
    """u(t_k) held over [t_k, t_k+1) as the co-simulation applies it: a row pair with the same
    time at every t_k, which fmusim reads as an input event (it stops its solver there)."""
    rec = read(open_loop_csv)
    t, u = rec["t"], rec["u"]
    write(out_csv, np.repeat(t, 2)[1:], {"u": np.repeat(u, 2)[:-1]})


def me_compare(open_loop_csv, sim_csv):
    """The plant in model exchange (fmusim, CVode) against the project's co-simulation of the
    same profile: x within TOL at every t_k, and the mass switching exactly at the load steps
    (fmusim records the time event's instant before and after the event iteration)."""
    rec, sim = read(open_loop_csv), read(sim_csv)
    last = np.r_[sim["time"][1:] != sim["time"][:-1], True]
    s = sim[last]
    idx = np.searchsorted(s["time"], rec["t"] - 1e-12)
    ok = len(s) >= len(rec) and bool(np.allclose(s["time"][idx], rec["t"], rtol=0, atol=1e-9))
    for name in ["x", "v", "z"]:
        d = float(np.max(np.abs(s[name][idx] - rec[name])))
        print(f"{sim_csv.name}: max |{name}(ME) - {name}(CS)| = {d:.3e}")
        ok &= name != "x" or d <= TOL
    for t_load, before, after in [(10.0, 1.0, 2.0), (20.0, 2.0, 3.0)]:
        if t_load < rec["t"][-1]:
            at = sim["M"][sim["time"] == t_load]
            hit = len(at) == 2 and at[0] == before and at[-1] == after
            print(f"{sim_csv.name}: M at t = {t_load}: {[float(m) for m in at]} "
                  f"({'exact' if hit else 'MISSED'})")
            ok &= hit
    return ok


# The controller's model-exchange runs: the sampling of the input (every 10th sample of the
# recording at 1 ms), the span and CVode's tolerance, in fmusim (scripts/interop.sh passes the
# same numbers) and in fmpy.
CTRL_ME_H, CTRL_ME_T_END, CTRL_ME_RTOL = 1e-2, 10.0, 1e-10
CTRL_ME_OUT = ["u", "e", "xd", "F_hat", "z_hat", "theta1_hat", "theta2_hat", "M_hat", "z_m",
               "kF_hat"]
# Both importers run the same CVode (BDF, rtol, atol = rtol times the nominals, a restart at
# every input event): they agreed to 5e-16 of each column's largest value, rounding.
CTRL_ME_TOL = 1e-9


def me_controller_inputs(case_csv, out_csv):
    """x, v, a of the recording at t_k = k CTRL_ME_H up to CTRL_ME_T_END, each held over
    [t_k, t_k+1): a row pair with the same time at every t_k. Both importers set continuous
    inputs only after a solver step (fmpy 0.3.32's simulateME, fmusim 0.0.39 as its
    --log-fmi-calls shows), at the value interpolated there, and hold it through the next step,
    without restarting CVode (so a linearly interpolated file stops fmusim's CVode at its first
    output point, "the error test failed repeatedly"); at a repeated time stamp both stop, apply
    the value after it in event mode and restart CVode (fmusim only where the FMU reports
    valuesOfContinuousStatesChanged, as the controller does when an input changed). With a
    constant input between the stops, held and interpolated are the same signal."""
    rec = read(case_csv)
    step = round(CTRL_ME_H / float(rec["t"][1] - rec["t"][0]))
    r = rec[::step]
    r = r[r["t"] <= CTRL_ME_T_END + 1e-9]
    t = r["t"]
    write(out_csv, np.repeat(t, 2)[1:], {n: np.repeat(r[n], 2)[:-1] for n in ["x", "v", "a"]})


def me_controller_compare(sim_csv, inputs_csv, start_values,
                          fmu=Path("target/fmu/AdaptiveController.fmu")):
    """fmusim's model exchange of the controller against fmpy's (simulate_fmu, CVode) under the
    same input file and start values: the same rows (both record an event's instant before
    and after it), every output within CTRL_ME_TOL of its column's largest value. In case VI
    the end of calibration (cal_T, off the output grid) is a time event: fmusim records the
    instant twice, M_hat = M0 (1 kg, the default) up to it and moving after it."""
    from fmpy import simulate_fmu
    sim = read(sim_csv)
    signal = read(inputs_csv)
    ref = simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode",
                       relative_tolerance=CTRL_ME_RTOL, stop_time=CTRL_ME_T_END,
                       output_interval=CTRL_ME_H, input=signal, start_values=start_values,
                       output=CTRL_ME_OUT)
    name = sim_csv.name
    if len(sim) != len(ref) or not np.allclose(sim["time"], ref["time"], rtol=0, atol=1e-9):
        print(f"{name}: fmusim recorded {len(sim)} rows, fmpy {len(ref)}, or at other times")
        return False
    ok = bool(abs(sim["time"][-1] - CTRL_ME_T_END) < 1e-9)
    for n in CTRL_ME_OUT:
        d, scale = float(np.max(np.abs(sim[n] - ref[n]))), float(np.max(np.abs(ref[n])))
        print(f"{name}: max |{n}(fmusim) - {n}(fmpy)| = {d:.3e} (largest |{n}| {scale:.3e})")
        ok &= d <= CTRL_ME_TOL * scale
    if int(start_values.get("case", 5)) == 6:
        cal_t = float(start_values["cal_T"])
        t, m_hat = sim["time"], sim["M_hat"]
        rows_at = int(np.sum(t == cal_t))
        after = m_hat[t > cal_t]
        hit = rows_at == 2 and np.all(m_hat[t <= cal_t] == 1.0) and after[0] != 1.0
        print(f"{name}: time event at cal_T = {cal_t}: {rows_at} rows there, M_hat = M0 = 1 up "
              f"to it, {float(after[0]):.9f} at the next sample, in [{after.min():.6f}, "
              f"{after.max():.6f}] after it ({'exact' if hit else 'MISSED'})")
        ok &= bool(hit)
    return ok


if __name__ == "__main__":
    cmd, a, b = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
    if cmd == "same":
        sys.exit(0 if same(a, b) else 1)
    if cmd == "inputs":
        inputs(a, b)
    elif cmd == "me-inputs":
        me_inputs(a, b)
    elif cmd == "me-compare":
        sys.exit(0 if me_compare(a, b) else 1)
    elif cmd == "me-controller-inputs":
        me_controller_inputs(a, b)
    elif cmd == "me-controller-compare":
        pairs = sys.argv[4:]
        sys.exit(0 if me_controller_compare(a, b, dict(zip(pairs[::2], pairs[1::2]))) else 1)
    else:
        sys.exit(0 if compare(a, b) else 1)
