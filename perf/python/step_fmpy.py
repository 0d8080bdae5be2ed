"""Steps a plant FMU with fmpy's FMU2Slave under a recorded thrust sequence, as the Rust driver
of perf/src/driver.rs does: at t_k = k h, setReal(u_k), doStep(t_k, h), getReal(x, v).

Usage: step_fmpy.py FMU U_FILE H X_OUT
U_FILE has one u per line; X_OUT gets x(t_{k+1}) per line. Prints one JSON line with the wall
time of the loop and the nanoseconds per step.
"""

import json
import shutil
import sys
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def main():
    fmu_path, u_file, h, x_out = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
    us = [float(line) for line in open(u_file) if line.strip()]
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(fmu_path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
    try:
        fmu.instantiate(loggingOn=True)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        u_vr, xv_vr = [vr["u"]], [vr["x"], vr["v"]]
        xs = [0.0] * len(us)
        start = time.perf_counter_ns()
        for k, u in enumerate(us):
            t = k * h
            fmu.setReal(u_vr, [u])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=(k + 1) * h - t)
            xs[k] = fmu.getReal(xv_vr)[0]
        elapsed = time.perf_counter_ns() - start
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    with open(x_out, "w") as f:
        f.write("\n".join(repr(x) for x in xs) + "\n")
    print(json.dumps({"seconds": elapsed * 1e-9, "ns_per_step": elapsed / len(us), "steps": len(us)}))


if __name__ == "__main__":
    main()
