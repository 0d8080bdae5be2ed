"""LuGreMover.fmu seen from fmpy: a clean validation, the same numbers as the Rust master,
and the same physics as an independent scipy integration."""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from conftest import cargo_run, read_csv

OUTPUTS = ["x", "v", "a", "F", "z", "M", "theta"]


def test_validate_reports_no_problem(plant_fmu):
    assert validate_fmu(str(plant_fmu)) == []


def test_description_as_fmpy_reads_it(plant_fmu):
    md = read_model_description(str(plant_fmu))
    assert md.coSimulation.modelIdentifier == "LuGreMover"
    assert md.defaultExperiment.stopTime == "30.0"
    units = {u.name for u in md.unitDefinitions}
    assert {"m", "m/s", "m/s2", "N", "kg", "N/m", "N.s/m"} <= units
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["sigma1"].start == "316.22776601683796"
    assert by_name["u"].causality == "input"
    outputs = {o.variable.name: o for o in md.outputs}
    # Inputs and (model exchange) the states they are computed from.
    assert [d.name for d in outputs["a"].dependencies] == ["u", "m_load", "v", "z"]
    assert [d.name for d in outputs["x"].dependencies] == ["x"]
    assert [d.name for d in outputs["M"].dependencies] == ["m_load"]
    assert all(v.description for v in md.modelVariables)


def rust_run(tmp_path, profile, h, t_end):
    out = tmp_path / f"rust-{profile}-{h}.csv"
    cargo_run("open-loop", "--profile", profile, "--h", repr(h), "--t-end", repr(t_end), "--out", str(out))
    return read_csv(out)


@pytest.mark.parametrize("profile,h,t_end", [("sine", 1e-3, 6.0), ("sine", 1e-2, 6.0), ("ramp", 1e-2, 16.0), ("loaded", 1e-3, 23.0)])
def test_fmpy_matches_the_rust_master(plant_fmu, tmp_path, profile, h, t_end):
    rust = rust_run(tmp_path, profile, h, t_end)
    signal = np.array(list(zip(rust["t"], rust["u"], np.zeros(len(rust)))),
                      dtype=[("time", np.float64), ("u", np.float64), ("m_load", np.float64)])
    res = simulate_fmu(str(plant_fmu), start_time=0.0, stop_time=t_end, output_interval=h,
                       input=signal, output=OUTPUTS)
    assert len(res) == len(rust)
    np.testing.assert_allclose(res["time"], rust["t"], rtol=0, atol=1e-12)
    # fmpy records the outputs right after each doStep, before it sets the next input; the Rust
    # master sets u(t_k) first. a = (u - F)/M has direct feedthrough from u, so fmpy's a at t_k
    # is the one with the previous input: rebuild that from the Rust columns.
    expected = {name: rust[name] for name in OUTPUTS}
    u_prev = np.concatenate(([rust["u"][0]], rust["u"][:-1]))
    expected["a"] = (u_prev - rust["F"]) / rust["M"]
    worst = {name: float(np.max(np.abs(res[name] - expected[name]))) for name in OUTPUTS}
    print(f"{profile} h={h}: max |fmpy - rust| per output: {worst}")
    for name in OUTPUTS:
        assert worst[name] <= 1e-9, (name, worst[name])


def lugre_rhs(u, mass):
    sigma0, sigma1, sigma2, fc, fs, vs, m0 = 1e5, np.sqrt(1e5), 0.4, 1.0, 1.5, 1e-3, 1.0

    def f(_t, y):
        x, v, z = y
        g = fc + (fs - fc) * np.exp(-((v / vs) ** 2))
        z_dot = v - (m0 / mass) * sigma0 * abs(v) / g * z
        friction = sigma0 * z + sigma1 * z_dot + sigma2 * v
        return [v, (u - friction) / mass, z_dot]

    return f


def test_fmpy_result_matches_scipy_radau(plant_fmu):
    """The paper's equations integrated by scipy (Radau, tight tolerances) with the same
    piecewise-constant force agree with the FMU to 1e-6 in x and v."""
    h, t_end = 1e-2, 6.0
    n = int(round(t_end / h))
    times = np.arange(n + 1) * h
    u = 2.0 * np.sin(2 * np.pi * 0.25 * times)
    signal = np.array(list(zip(times, u, np.zeros(n + 1))),
                      dtype=[("time", np.float64), ("u", np.float64), ("m_load", np.float64)])
    res = simulate_fmu(str(plant_fmu), start_time=0.0, stop_time=t_end, output_interval=h,
                       input=signal, output=["x", "v"])
    y = np.zeros(3)
    xs, vs = [0.0], [0.0]
    for k in range(n):
        sol = solve_ivp(lugre_rhs(u[k], 1.0), (times[k], times[k + 1]), y, method="Radau",
                        rtol=1e-12, atol=[1e-13, 1e-13, 1e-16])
        assert sol.success, sol.message
        y = sol.y[:, -1]
        xs.append(y[0])
        vs.append(y[1])
    ex = float(np.max(np.abs(res["x"] - np.array(xs))))
    ev = float(np.max(np.abs(res["v"] - np.array(vs))))
    print(f"sine h={h}: max |x - scipy| = {ex:.3e} m, max |v - scipy| = {ev:.3e} m/s")
    assert ex < 1e-6 and ev < 1e-6
