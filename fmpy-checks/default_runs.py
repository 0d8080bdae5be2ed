"""The controller's default runs: the FMU alone with its default experiment (0-30 s) and only the
case set, as a new user runs it in fmpy or fmusim. A run passes when it reaches the stop time
and every recorded output is finite, |u| is within the thrust limit and every estimate within
the min/max its modelDescription declares (the projection bounds).

Used by test_default_runs.py (fmpy) and by scripts/interop.sh (fmusim's CSV files):
    python default_runs.py check FMU CSV [NAME]
"""

import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np

# The estimates whose declared range a run must respect.
ESTIMATES = ["z_hat", "theta1_hat", "theta2_hat", "M_hat", "kF_hat"]
STOP_TIME = 30.0


def declared(fmu_path):
    """(u_max, {estimate: (min, max)}, default experiment stop time) from the archive's
    modelDescription.xml (FMI 2.0 or 3.0)."""
    with zipfile.ZipFile(fmu_path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    ranges, u_max = {}, None
    for v in root.iter():
        name = v.get("name")
        if name is None:
            continue
        # FMI 2.0 puts the attributes on <Real>, FMI 3.0 on <Float64> itself.
        real = v.find("Real")
        attrs = real if real is not None else v
        if name == "u_max":
            u_max = float(attrs.get("start"))
        if name in ESTIMATES and attrs.get("min") is not None:
            ranges[name] = (float(attrs.get("min")), float(attrs.get("max")))
    experiment = root.find("DefaultExperiment")
    return u_max, ranges, float(experiment.get("stopTime"))


def check(name, columns, fmu_path):
    """Whether a run's columns ({name: array}, "time" among them) pass; prints one line."""
    u_max, ranges, stop = declared(fmu_path)
    problems = []
    missing = [e for e in ESTIMATES if e not in ranges]
    if missing:
        problems.append(f"no declared min/max for {missing}")
    t = np.asarray(columns["time"], dtype=float)
    if t.size == 0 or not np.isclose(t[-1], stop, rtol=0, atol=1e-9):
        problems.append(f"ends at t = {t[-1] if t.size else None}, not {stop}")
    for col, values in columns.items():
        values = np.asarray(values, dtype=float)
        if not np.all(np.isfinite(values)):
            problems.append(f"{col} not finite at t = {t[~np.isfinite(values)][0]}")
    u = np.asarray(columns["u"], dtype=float)
    if np.max(np.abs(u)) > u_max:
        problems.append(f"max |u| = {np.max(np.abs(u))} > u_max = {u_max}")
    spans = []
    for e, (lo, hi) in ranges.items():
        if e not in columns:
            problems.append(f"{e} not recorded")
            continue
        x = np.asarray(columns[e], dtype=float)
        spans.append(f"{e} [{x.min():.4g}, {x.max():.4g}]")
        if x.min() < lo or x.max() > hi:
            problems.append(f"{e} in [{x.min()}, {x.max()}], outside its declared [{lo}, {hi}]")
    verdict = "ok" if not problems else "FAILED: " + "; ".join(problems)
    print(f"{name}: {t.size} rows to t = {t[-1] if t.size else None}, max |u| = "
          f"{np.max(np.abs(u)):.4g} N, {', '.join(spans)}: {verdict}")
    return not problems


if __name__ == "__main__":
    if len(sys.argv) < 4 or sys.argv[1] != "check":
        sys.exit(__doc__)
    fmu, csv = Path(sys.argv[2]), Path(sys.argv[3])
    data = np.genfromtxt(csv, delimiter=",", names=True, deletechars="")
    cols = {n: data[n] for n in data.dtype.names}
    sys.exit(0 if check(sys.argv[4] if len(sys.argv) > 4 else csv.stem, cols, fmu) else 1)
