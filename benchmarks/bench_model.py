"""Cost of the physics core: one accel evaluation, one 5 ms control period (both planes).

    .venv/bin/python benchmarks/bench_model.py

Also prints the accuracy of each integrator setting against solve_ivp on the closed-loop ride of
tests/model/test_integrator.py, so speed and accuracy are chosen together.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "model"))

from _util import fmt_us, hot_path, median_time

from pure_courses.model import PlanarModel, nominal_params

DT = 0.005


def main() -> None:
    model = PlanarModel(nominal_params())
    x = (0.1, 0.02, 0.1, 5.0, 0.1, -0.2)
    q, dq, u = np.array(x[:3]), np.array(x[3:]), np.array([3.0, -2.0])
    print(hot_path())
    print("physics core, median of 7 batches")
    t_f = median_time(
        lambda: model.accel_f(0.02, 0.1, 5.0, 0.1, -0.2, 3.0, -2.0, 0.0), number=20000
    )
    print(f"  accel_f (floats)                   {fmt_us(t_f)}")
    t_a = median_time(lambda: model.accel(q, dq, u), number=5000)
    print(f"  accel (numpy arrays in/out)        {fmt_us(t_a)}")
    t_np = median_time(
        lambda: np.linalg.solve(model.mass_matrix(q), np.ones(3) - model.bias(q, dq)), number=5000
    )
    print(f"  numpy M + bias + np.linalg.solve   {fmt_us(t_np)}   (the path not taken)")
    import test_integrator as ti  # the closed-loop ride used by the accuracy tests

    ref = ti._run_reference()
    for method, sub in (("euler", 5), ("euler", 2), ("midpoint", 1), ("midpoint", 2), ("rk4", 1)):
        t = median_time(
            lambda method=method, sub=sub: (
                model.step(x, 3.0, -2.0, 0.0, DT, sub, method),
                model.step(x, 3.0, -2.0, 0.0, DT, sub, method),
            ),
            number=5000,
        )
        traj = ti._run_fixed(sub, method)
        travel, tilt = ti._errors(traj, ref)
        print(
            f"  5 ms period, both planes, {method:5s} x{sub}  {fmt_us(t)}"
            f"   error vs solve_ivp over 3 s: {travel * 1e3:.4f} mm, {tilt:.5f} deg"
        )


if __name__ == "__main__":
    main()
