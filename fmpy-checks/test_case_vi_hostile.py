"""Case VI of AdaptiveController.fmu alone under hostile finite inputs, in fmpy's co-simulation,
both standards: what a HIL bench, a smoke test or a broken wiring may send. Zeros, random
walks, noise, steps and a measurement that contradicts itself, at communication steps of
0.1 ms, 1 ms and 10 ms. Each run must reach its stop time with no call answering Discard or
worse, finite outputs, |u| within the thrust limit and every estimate within its declared
min/max. Before the cure of case VI's collapsing steps, 7 of such 27 runs stopped with
"step limit of 100000 steps reached" (zeros at 10 ms, random walks at 0.1 and 1 ms, noise at
10 ms)."""

import numpy as np
import pytest
from fmpy import simulate_fmu

from default_runs import ESTIMATES, declared

VERSIONS = ["2.0", "3.0"]
# (communication step, span): spans that keep the test quick but hold the failures it guards
# against, which came within 0.11 s at 0.1 ms, 0.33 s at 1 ms and 5.5-9.3 s at 10 ms.
STEPS = [(1e-4, 0.5), (1e-3, 4.0), (1e-2, 12.0)]
KINDS = ["zeros", "random_walk", "noise", "steps", "inconsistent"]


def signals(kind, h, span, seed):
    """x, v, a at every communication point of [0, span], as fmpy's input array."""
    t = np.arange(0.0, span + h / 2, h)
    n = t.size
    rng = np.random.default_rng(seed)
    if kind == "zeros":
        x = v = a = np.zeros(n)
    elif kind == "random_walk":
        # Increments scaled so that x wanders about 1 m, v 1 m/s and a 50 m/s2 over the span.
        scale = np.sqrt(h / span)
        x, v, a = (np.cumsum(rng.normal(0.0, s * scale, n)) for s in (1.0, 1.0, 50.0))
    elif kind == "noise":
        x, v, a = (rng.uniform(-s, s, n) for s in (2.0, 1.0, 50.0))
    elif kind == "steps":
        # The measured position jumps between -1, 0 and 1 m each second, v and a stay 0.
        x = np.choose(np.floor(t).astype(int) % 3, [0.0, 1.0, -1.0])
        v = a = np.zeros(n)
    else:
        # Position, velocity and acceleration that belong to three different motions.
        x, v, a = np.sin(2 * t), -3 * np.cos(7 * t), 1e3 * np.sign(np.sin(13 * t))
    arr = np.zeros(n, dtype=[("time", float), ("x", float), ("v", float), ("a", float)])
    arr["time"], arr["x"], arr["v"], arr["a"] = t, x, v, a
    return arr


def archive(fmu_dir, version):
    return fmu_dir / ("3.0" if version == "3.0" else "") / "AdaptiveController.fmu"


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("h,span", STEPS)
@pytest.mark.parametrize("version", VERSIONS)
def test_case_vi_survives(fmu_dir, version, h, span, kind):
    path = archive(fmu_dir, version)
    u_max, ranges, _ = declared(path)
    worst = []

    def logger(*args):
        # FMI 2.0: (environment, instance, status, category, message); FMI 3.0: (environment,
        # status, category, message). Discard (2) or worse would stop the run.
        status = args[2] if version == "2.0" else args[1]
        if status >= 2:
            worst.append(args[-1])

    inputs = signals(kind, h, span, seed=KINDS.index(kind))
    res = simulate_fmu(path, fmi_type="CoSimulation", start_values={"case": 6},
                       stop_time=span, step_size=h, output_interval=h, input=inputs,
                       output=["u", *ESTIMATES], logger=logger)
    name = f"case VI {version} {kind} h = {h} s"
    assert not worst, f"{name}: {worst[:3]}"
    assert res["time"][-1] == pytest.approx(span, abs=h / 2), name
    for col in res.dtype.names:
        assert np.all(np.isfinite(res[col])), f"{name}: {col} not finite"
    assert np.max(np.abs(res["u"])) <= u_max, name
    for e, (lo, hi) in ranges.items():
        assert lo <= res[e].min() and res[e].max() <= hi, f"{name}: {e} outside [{lo}, {hi}]"
