"""The paper's continuous closed loop (plant eq 1-6 and the controller of cases I-V, no
sampling) integrated by scipy's solve_ivp, for the comparison harness: the same equations as
the project's continuous reference (src/continuous.rs of the lugre-servo crate), written again
in Python.

Usage: scipy_loop.py CASES T_END H METHOD RTOL X_OUT
CASES is a comma list of 1-5. The loop is integrated in pieces between the load steps (10 s and
20 s; the mass is constant on each) with dense output off and t_eval at t_k = k h; X_OUT gets one
line per case with x(t_k) for k = 0..n, comma separated. Prints one JSON line with the wall time
of the integration per case (the sampling at t_eval included, file writing excluded).
"""

import json
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

SIGMA0, SIGMA1, SIGMA2 = 1e5, math.sqrt(1e5), 0.4
FC, FS, VS, M0 = 1.0, 1.5, 0.001, 1.0
LOADS = ((10.0, 1.0), (20.0, 1.0))
KP, KD, KI, TAU, E_GAIN, K_OBS = 3.0, 6.0, 4.0, 0.1, 1.0, 1.0
GAMMA1, GAMMA2 = 5e5, 1.038
OMEGA, PHASE = 0.1 * math.pi, 1.5 * math.pi


def make_rhs(case, mass):
    theta = M0 / mass
    compensates, adapts1, estimates_mass = case != 1, case >= 3, case == 5
    exp, sin, cos = math.exp, math.sin, math.cos

    def f(t, y):
        x, v, z, w, z_hat, th1, u_f, q, th2 = y
        s, c = sin(OMEGA * t + PHASE), cos(OMEGA * t + PHASE)
        xd, xd_dot, xd_ddot = 1.0 + s, OMEGA * c, -OMEGA * OMEGA * s
        e, e_dot = x - xd, v - xd_dot
        rv = v / VS
        g = FC + (FS - FC) * exp(-(rv * rv))
        r = SIGMA0 * abs(v) / g
        z_hat_dot = v - th1 * r * z_hat - K_OBS * e
        f_hat = SIGMA0 * z_hat + SIGMA1 * z_hat_dot + SIGMA2 * v
        if case == 4:
            m_gain, m_ff, m_filter = M0 / th1, M0, M0
        elif case == 5:
            m_gain = m_ff = m_filter = 1.0 / th2
        else:
            m_gain = m_ff = m_filter = M0
        h_e = E_GAIN * (KP * e + KD * e_dot + KI * w)
        u = -m_gain * h_e + m_ff * xd_ddot + (f_hat if compensates else 0.0)
        # Plant.
        z_dot = v - theta * r * z
        friction = SIGMA0 * z + SIGMA1 * z_dot + SIGMA2 * v
        a = (u - friction) / mass
        # Controller.
        z_m = u_f - m_filter * (v - q) / SIGMA1
        phi = u - f_hat
        return [
            v, a, z_dot,
            (e - w) / TAU,
            z_hat_dot if compensates else 0.0,
            -GAMMA1 * r * z_hat * (z_m - z_hat) if adapts1 else 0.0,
            (u - SIGMA0 * u_f) / SIGMA1,
            SIGMA0 * (v - q) / SIGMA1,
            GAMMA2 * (a - th2 * phi) * phi if estimates_mass else 0.0,
        ]

    return f


def mass_at(t):
    return M0 + sum(m for (ti, m) in LOADS if m != 0.0 and t >= ti)


def run_case(case, t_end, h, method, rtol):
    n = int(round(t_end / h))
    times = np.arange(n + 1) * h
    y = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0 / M0])
    # Absolute tolerances as src/continuous.rs: rtol times each state's scale.
    z_scale = FS / SIGMA0
    atol = np.full(9, rtol * 1e-2)
    atol[2] = atol[4] = atol[6] = rtol * z_scale
    bounds = [0.0] + [ti for (ti, m) in sorted(LOADS) if m != 0.0 and 0.0 < ti < t_end] + [t_end]
    xs = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        mass = mass_at(a)
        # The samples in [a, b), then b itself: the state there starts the next piece.
        t_eval = np.append(times[(times >= a - 1e-12) & (times < b - 1e-12)], b)
        sol = solve_ivp(make_rhs(case, mass), (a, b), y, method=method, rtol=rtol, atol=atol,
                        t_eval=t_eval)
        if not sol.success:
            raise RuntimeError(f"case {case}: {sol.message}")
        xs.extend(sol.y[0][:-1])
        y = sol.y[:, -1]
    xs.append(y[0])
    return xs


def main():
    cases = [int(c) for c in sys.argv[1].split(",")]
    t_end, h, method, rtol, x_out = float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], \
        float(sys.argv[5]), sys.argv[6]
    seconds, rows = [], []
    for case in cases:
        start = time.perf_counter()
        xs = run_case(case, t_end, h, method, rtol)
        seconds.append(time.perf_counter() - start)
        rows.append(",".join(repr(float(x)) for x in xs))
    with open(x_out, "w") as f:
        f.write("\n".join(rows) + "\n")
    print(json.dumps({"seconds": seconds}))


if __name__ == "__main__":
    main()
