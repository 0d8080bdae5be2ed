"""The FMUs as an FMI Cross-Check bundle, written to target/cross-check/ and validated.

Layout (the rules of github.com/modelica/fmi-cross-check):
fmus/<2.0|3.0>/<cs|me>/<platform>/lugre-servo/<version>/<model>/ with <model>.fmu, <model>_in.csv
(the inputs), <model>_ref.csv (the outputs the project's own run gave under those inputs),
<model>_ref.opt and ReadMe.txt, for every platform the archive carries.

The reference is the linux64 trace of the paper's case V closed loop by the platform master
(scripts/platforms.sh): the plant's input u and the controller's x, v, a as it received them at
each communication point, and the outputs each FMU gave. An FMU run alone under its _in.csv (input
held over each 1 ms step, as in the loop) gives its _ref.csv again; the first 10 s keep every file
under the rules' 1 MB. The model-exchange folders carry the same files: the co-simulation steps
with CVode at a tight tolerance, so a model-exchange run under the same inputs lies well inside
the rules' band.

fmpy.cross_check.validate_vendor_repo checks the FMI 2.0 folders (its platform list predates
FMI 3.0); validate_test_fmu, which it calls on each, is called here on the FMI 3.0 folders too.
Usage: python cross_check_bundle.py TRACE FMU_DIR OUT_DIR (exit status: the number of problems).
"""

import csv
import os
import shutil
import sys
import zipfile

from fmpy.cross_check import validate_vendor_repo as vvr

TOOL = "lugre-servo"
STOP = 10.0
STEP = 1e-3

# The platform folder names of each standard, as the archives and the cross-check use them.
PLATFORMS = {"2.0": ["linux64", "win64"], "3.0": ["x86_64-linux", "x86_64-windows", "aarch64-linux"]}

MODELS = {
    # model: (inputs [trace column, variable], reference outputs [trace column, variable])
    "LuGreMover": ([("controller.u", "u")], [("plant.x", "x"), ("plant.v", "v")]),
    "AdaptiveController": (
        [("plant.x", "x"), ("plant.v", "v"), ("plant.a", "a")],
        [("controller.u", "u"), ("controller.M_hat", "M_hat")],
    ),
}

README = """{model} of lugre-servo {version}, FMI {fmi} {kind}, {platform}.

The LuGre servo of Canudas de Wit & Lischinsky (1997): the plant (LuGreMover, force u in, position
x and velocity v out) and the adaptive controller (AdaptiveController, x, v and acceleration a in,
force u out), in the paper's case V (mass estimator). {model}_in.csv holds the inputs the FMU
received in the project's closed loop (30 s loop, h = 1 ms, the first {stop:g} s here), each held
over its 1 ms communication step; {model}_ref.csv the outputs the FMU gave, from the linux64 run of
the project's platform master. The same run of the FMU alone under {model}_in.csv gives them again.
The binaries are built from the same sources for every platform (see documentation/index.html).
"""


def read_trace(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], [[float(x) for x in r] for r in rows[1:]]
    keep = [r for r in body if r[0] <= STOP + 1e-9]
    return {name: [r[i] for r in keep] for i, name in enumerate(header)}


def write_csv(path, trace, columns):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["time"] + [v for _, v in columns])
        for k, t in enumerate(trace["t"]):
            w.writerow(["%.12g" % t] + ["%.12g" % trace[c][k] for c, _ in columns])


def carried(fmu, fmi):
    """The platform folders of the archive's binaries."""
    with zipfile.ZipFile(fmu) as z:
        folders = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") == 2}
    return [p for p in PLATFORMS[fmi] if p in folders]


def write_bundle(trace_csv, fmu_dir, out_dir, version):
    trace = read_trace(trace_csv)
    if abs(trace["t"][-1] - STOP) > 1e-9:
        raise SystemExit("%s does not reach t = %g s" % (trace_csv, STOP))
    shutil.rmtree(out_dir, ignore_errors=True)
    model_dirs = []
    for fmi, sub in [("2.0", ""), ("3.0", "3.0")]:
        for model, (inputs, outputs) in MODELS.items():
            fmu = os.path.join(fmu_dir, sub, model + ".fmu")
            for platform in carried(fmu, fmi):
                for kind in ["cs", "me"]:
                    d = os.path.join(out_dir, "fmus", fmi, kind, platform, TOOL, version, model)
                    os.makedirs(d)
                    shutil.copy(fmu, d)
                    write_csv(os.path.join(d, model + "_in.csv"), trace, inputs)
                    write_csv(os.path.join(d, model + "_ref.csv"), trace, outputs)
                    with open(os.path.join(d, model + "_ref.opt"), "w") as f:
                        f.write("StartTime,0\nStopTime,%g\nStepSize,%g\nRelTol,1e-06\n" % (STOP, STEP))
                    with open(os.path.join(d, "ReadMe.txt"), "w") as f:
                        f.write(README.format(model=model, version=version, fmi=fmi, platform=platform, stop=STOP,
                                              kind="co-simulation" if kind == "cs" else "model exchange"))
                    model_dirs.append((fmi, d))
    return model_dirs


def validate(out_dir, model_dirs):
    fmu_count, result_count, problems = vvr.validate_repo(out_dir)
    problems = list(problems)
    for fmi, d in model_dirs:
        if fmi == "3.0":
            problems += vvr.validate_test_fmu(d)
    return fmu_count, problems


def main():
    trace_csv, fmu_dir, out_dir = sys.argv[1:4]
    version = os.environ.get("LUGRE_VERSION", "0.1.0")
    model_dirs = write_bundle(trace_csv, fmu_dir, out_dir, version)
    fmu_count, problems = validate(out_dir, model_dirs)
    for p in problems:
        print("cross-check: " + p)
    if fmu_count != len(model_dirs):
        problems.append("validate_repo saw %d model folders, not %d" % (fmu_count, len(model_dirs)))
    platforms = sorted({d.split(os.sep)[-4] for _, d in model_dirs})
    print("cross-check: %d model folders in %s (%s), %d problems"
          % (len(model_dirs), out_dir, ", ".join(platforms), len(problems)))
    return len(problems)


if __name__ == "__main__":
    sys.exit(main())
