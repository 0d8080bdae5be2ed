"""Case VI under fmpy's SSP master, a Jacobi loop (issue 18): cosim.jacobi_like_fmpy_ssp, the
loop of simulate_ssp (test_ssp.py checks the replica against it to 1e-9), with the packaged FMUs
and case 6, on the paper's scenario at h = 1 ms. Every connection is a step old there (the
controller's u is read before the new x, v, a are set), which once put the mass estimate 12 %
high (3.369 kg for 3 kg); the controller's outputs after a step are now those of its end."""

import numpy as np

from cosim import jacobi_like_fmpy_ssp, started

H, T_END = 1e-3, 30.0


def test_case_vi_meets_its_targets_under_the_jacobi_loop(fmu_dir):
    with started(fmu_dir / "LuGreMover.fmu", "plant") as plant, \
            started(fmu_dir / "AdaptiveController.fmu", "controller", {"case": 6}) as ctrl:
        run = jacobi_like_fmpy_ssp(plant, ctrl, H, T_END)
    # Each row holds the values after the step from `time`: both FMUs at time + h.
    t = run["time"] + H
    mass, m_hat = run["plant.M"], run["controller.M_hat"]
    e = run["plant.x"] - run["controller.xd"]
    irms30 = float(np.sqrt(np.sum(0.5 * (e[1:] ** 2 + e[:-1] ** 2) * np.diff(t)) / (t[-1] - t[0])))
    rel = np.abs(m_hat - mass) / mass
    settle = []
    for t_step, t_next in [(10.0, 20.0), (20.0, T_END + 1.0)]:
        stretch = (t >= t_step - 1e-9) & (t < t_next - 1e-9)
        out = t[stretch & (rel > 0.05)]
        settle.append(float(out[-1] + H - t_step) if out.size else 0.0)
    print(f"\nJacobi (fmpy SSP loop), case VI: M_hat(30) {m_hat[-1]:.6f} kg, IRMS30 "
          f"{irms30:.4e} m, within 5 % {settle} s after the load steps")
    # Measured: M_hat(30) 3.00007 kg, IRMS30 9.3e-4 m, within 5 % 0.5 s and 0.38 s after them.
    assert abs(m_hat[-1] - 3.0) <= 0.01 * 3.0
    assert all(s <= 1.0 for s in settle), settle
    assert irms30 <= 1.5e-3
