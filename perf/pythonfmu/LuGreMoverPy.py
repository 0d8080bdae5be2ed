"""The LuGre mover (paper eq 1-6) as a PythonFMU co-simulation slave, for the comparison harness.

The same plant and the same integrator as the project's LuGreMover FMU (fmu-plant/src/model.rs
and ode/src/rosenbrock.rs): RODAS4 with the same coefficients, error norm, initial step,
Gustafsson step control, landing rule and carried step size, the displacement integrated within
the step, the split at load-step times, rtol 1e-7 with the same absolute tolerances. Plain Python
floats (numpy would be slower for 3x3 systems). Built by `pythonfmu build` in the harness.
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

SIGMA0, SIGMA1, SIGMA2 = 1e5, math.sqrt(1e5), 0.4
FC, FS, VS, M0 = 1.0, 1.5, 0.001, 1.0
LOADS = ((10.0, 1.0), (20.0, 1.0))
RTOL = 1e-7
ATOL = (RTOL * 1e-2, RTOL * 1e-2, RTOL * 10.0 * FS / SIGMA0)
MAX_SUBSTEPS = 100_000

GAMMA = 0.25
A = (
    (),
    (0.1544e1,),
    (0.9466785280815826, 0.2557011698983284),
    (0.3314825187068521e1, 0.2896124015972201e1, 0.9986419139977817),
    (0.1221224509226641e1, 0.6019134481288629e1, 0.1253708332932087e2, -0.687886036105895),
    (0.1221224509226641e1, 0.6019134481288629e1, 0.1253708332932087e2, -0.687886036105895, 1.0),
)
CC = (
    (),
    (-0.56688e1,),
    (-0.2430093356833875e1, -0.2063599157091915),
    (-0.1073529058151375, -0.9594562251023355e1, -0.2047028614809616e2),
    (0.7496443313967647e1, -0.1024680431464352e2, -0.3399990352819905e2, 0.117089089320616e2),
    (0.8083246795921522e1, -0.7981132988064893e1, -0.3152159432874371e2, 0.1631930543123136e2,
     -0.6058818238834054e1),
)
SAFETY, FAC_MIN, FAC_MAX, FAC_FAILURE, MAX_FAILURES = 0.9, 0.2, 6.0, 0.25, 8
# Beyond this (v / vs)^2 the Stribeck term is 0 (e^-100 < 2^-144), as ode::math::exp_neg.
EXP_NEG_CUTOFF = 100.0
TINY = 2.2250738585072014e-308


def root4(x):
    """x^(1/4) as two square roots, as ode::math::quarter_root (inf at inf)."""
    return math.sqrt(math.sqrt(x))


def safety_over_root4(err):
    """SAFETY err^(-1/4) with IEEE semantics (inf at 0, as Rust's SAFETY / quarter_root), which
    Python's division refuses."""
    return math.inf if err == 0.0 else SAFETY / root4(err)


def exp_neg(a):
    return 0.0 if a > EXP_NEG_CUTOFF else math.exp(-a)


def g_of(v):
    r = v * (1.0 / VS)
    return FC + (FS - FC) * exp_neg(r * r)


def rhs(mass, theta, u, y):
    v, z = y[1], y[2]
    z_dot = v - theta * SIGMA0 / g_of(v) * abs(v) * z
    friction = SIGMA0 * z + SIGMA1 * z_dot + SIGMA2 * v
    return [v, (u - friction) * (1.0 / mass), z_dot]


def jacobian(mass, theta, y):
    v, z = y[1], y[2]
    # g and g' from one exponential, as the Rust plant (z_dot_partials).
    r = v * (1.0 / VS)
    e = exp_neg(r * r)
    g = FC + (FS - FC) * e
    dg = -2.0 * r / VS * (FS - FC) * e
    sgn = 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)
    drate = theta * SIGMA0 * (sgn * g - abs(v) * dg) / (g * g)
    dzd_dv = 1.0 - drate * z
    dzd_dz = -(theta * SIGMA0 / g * abs(v))
    df_dv = SIGMA1 * dzd_dv + SIGMA2
    df_dz = SIGMA0 + SIGMA1 * dzd_dz
    return [[0.0, 1.0, 0.0], [0.0, -df_dv / mass, -df_dz / mass], [0.0, dzd_dv, dzd_dz]]


def lu_factor(a):
    """In place; returns (perm, 1 / U_ii) or None when singular."""
    scale = max(abs(x) for row in a for x in row)
    if scale == 0.0 or not math.isfinite(scale):
        return None
    tiny = 3.0 * 2.220446049250313e-16 * scale
    perm = [0, 1, 2]
    for k in range(3):
        p = k
        for i in range(k + 1, 3):
            if abs(a[i][k]) > abs(a[p][k]):
                p = i
        if abs(a[p][k]) <= tiny:
            return None
        if p != k:
            a[p], a[k] = a[k], a[p]
            perm[p], perm[k] = perm[k], perm[p]
        pivot = a[k][k]
        for i in range(k + 1, 3):
            l = a[i][k] / pivot
            a[i][k] = l
            for j in range(k + 1, 3):
                a[i][j] -= l * a[k][j]
    return perm, [1.0 / a[k][k] for k in range(3)]


def lu_solve(a, perm, inv_diag, b):
    x = [0.0, 0.0, 0.0]
    for i in range(3):
        s = b[perm[i]]
        for j in range(i):
            s -= a[i][j] * x[j]
        x[i] = s
    for i in (2, 1, 0):
        s = x[i]
        for j in range(i + 1, 3):
            s -= a[i][j] * x[j]
        x[i] = s * inv_diag[i]
    return x


def error_norm(y0, y1, err):
    s = 0.0
    for i in range(3):
        sc = max(ATOL[i] + RTOL * max(abs(y0[i]), abs(y1[i])), TINY)
        q = err[i] / sc
        s += q * q
    return math.sqrt(s / 3.0)


def rms_scaled(vec, y):
    s = 0.0
    for i in range(3):
        sc = max(ATOL[i] + RTOL * abs(y[i]), TINY)
        q = vec[i] / sc
        s += q * q
    return math.sqrt(s / 3.0)


def attempt(mass, theta, u, y, f0, jac, h):
    c = 1.0 / (h * GAMMA)
    w = [[(c if i == j else 0.0) - jac[i][j] for j in range(3)] for i in range(3)]
    lu = lu_factor(w)
    if lu is None:
        return None
    perm, inv_diag = lu
    stages = []
    arg = y
    for i in range(6):
        if i == 0:
            r = list(f0)
        else:
            arg = list(y)
            for j in range(i):
                a, uj = A[i][j], stages[j]
                arg = [arg[k] + uj[k] * a for k in range(3)]
            r = rhs(mass, theta, u, arg)
        for j in range(i):
            cj, uj = CC[i][j] / h, stages[j]
            r = [r[k] + uj[k] * cj for k in range(3)]
        stages.append(lu_solve(w, perm, inv_diag, r))
    err_vec = stages[5]
    y_new = [arg[k] + err_vec[k] for k in range(3)]
    err = error_norm(y, y_new, err_vec)
    if not math.isfinite(err):
        return None
    return y_new, err


def initial_step(mass, theta, u, y, f0, span):
    d0, d1 = rms_scaled(y, y), rms_scaled(f0, y)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, span)
    y1 = [y[k] + f0[k] * h0 for k in range(3)]
    f1 = rhs(mass, theta, u, y1)
    d2 = rms_scaled([f1[k] - f0[k] for k in range(3)], y) / h0
    if not math.isfinite(d2):
        return h0
    dmax = max(d1, d2)
    h1 = max(h0 * 1e-3, 1e-6) if dmax <= 1e-15 else root4(0.01 / dmax)
    return min(100.0 * h0, h1, span)


class Solver:
    def __init__(self):
        self.h_next = None

    def integrate(self, mass, theta, u, t0, t1, y, budget):
        """Returns (y at t1, steps); raises RuntimeError on failure (state untouched)."""
        span = t1 - t0
        t = t0
        yc = list(y)
        f0 = rhs(mass, theta, u, yc)
        h = self.h_next if self.h_next is not None else initial_step(mass, theta, u, yc, f0, span)
        h = min(h, span)
        jac = None
        need_jac, need_rhs, last_rejected = True, False, False
        failures, steps = 0, 0
        prev = None
        while True:
            if steps >= budget:
                raise RuntimeError("too many substeps")
            if need_rhs:
                f0 = rhs(mass, theta, u, yc)
                need_rhs = False
            if need_jac:
                jac = jacobian(mass, theta, yc)
                need_jac = False
            remaining = t1 - t
            if h * 1.01 >= remaining:
                h_step, last = remaining, True
            elif 2.0 * h > remaining:
                h_step, last = 0.5 * remaining, False
            else:
                h_step, last = h, False
            if t + h_step == t:
                raise RuntimeError("step size too small")
            res = attempt(mass, theta, u, yc, f0, jac, h_step)
            steps += 1
            if res is not None:
                y_new, err = res
                failures = 0
                if err <= 1.0:
                    t = t1 if last else t + h_step
                    yc = y_new
                    fac = safety_over_root4(err)
                    if h_step == h:
                        if prev is not None:
                            fac_gus = SAFETY * (h_step / prev[0]) * root4(prev[1] / (err * err) if err != 0.0 else math.inf)
                            fac = min(fac, fac_gus)
                        prev = (h_step, max(err, 1e-2))
                    fac = min(max(fac, FAC_MIN), FAC_MAX)
                    if last_rejected:
                        fac = min(fac, 1.0)
                    h_new = h_step * fac
                    last_rejected = False
                    if last:
                        self.h_next = max(h_new, h) if (h_step < h and h_new >= h_step) else h_new
                        return yc, steps
                    h = h_new
                    need_rhs = need_jac = True
                else:
                    last_rejected = True
                    h = h_step * max(safety_over_root4(err), FAC_MIN)
            else:
                failures += 1
                last_rejected = True
                h = h_step * FAC_FAILURE
                if failures >= MAX_FAILURES:
                    raise RuntimeError("non-finite values or singular matrix")


def mass_at(t):
    return M0 + sum(m for (ti, m) in LOADS if m != 0.0 and t >= ti)


def next_event(t, t_end):
    inside = [ti for (ti, m) in LOADS if m != 0.0 and t < ti < t_end]
    return min(inside) if inside else t_end


class LuGreMoverPy(Fmi2Slave):
    author = "lugre-servo project (benchmark)"
    description = "LuGre mover, RODAS4 in plain Python (comparison harness only)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.x = 0.0
        self.v = 0.0
        self.z = 0.0
        self.solver = Solver()
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        for name in ("x", "v", "z"):
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.continuous))

    def do_step(self, current_time, step_size):
        t, t_end = current_time, current_time + step_size
        y = [0.0, self.v, self.z]
        saved = self.solver.h_next
        budget = MAX_SUBSTEPS
        try:
            s = t
            while True:
                e = next_event(s, t_end)
                mass = mass_at(s)
                y, steps = self.solver.integrate(mass, M0 / mass, self.u, s, e, y, budget)
                budget -= steps
                if e == t_end:
                    break
                s = e
        except RuntimeError as err:
            self.solver.h_next = saved
            self.log(f"doStep from {t}: {err}")
            return False
        self.x += y[0]
        self.v, self.z = y[1], y[2]
        return True
