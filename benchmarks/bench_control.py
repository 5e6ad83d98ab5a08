"""Cost of one full closed-loop control period: both planes + yaw + torso + sensors + motors.

.venv/bin/python benchmarks/bench_control.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _util import fmt_us, hot_path, median_time

from pure_courses.body import load_profile
from pure_courses.control import SensorConfig, SensorNoise
from pure_courses.loop.closed_loop import ClosedLoop, LoopConfig


def main() -> None:
    prof = load_profile("nominal")
    print(hot_path())
    print("closed-loop control period (5 ms), median of 7 batches of 2000 periods")
    for label, cfg in (
        ("default (midpoint x1)", LoopConfig()),
        (
            "midpoint x1, sensor noise",
            LoopConfig(sensors=SensorConfig(noise=SensorNoise.typical())),
        ),
        ("rk4 x1", LoopConfig(integrator="rk4")),
        ("euler x5", LoopConfig(integrator="euler", substeps=5)),
    ):
        loop = ClosedLoop(prof, "hacs3", config=cfg)
        t = median_time(lambda loop=loop: loop.step(0.12, 0.03, 0.1), number=2000)
        print(f"  {label:28s} {fmt_us(t)}   -> {cfg.dt / t:6.0f}x real time")
    # Where the time goes inside one period.
    loop = ClosedLoop(prof, "hacs3")
    parts = {
        "torso layer": lambda: loop.torso.update(loop.x_f, loop.x_l),
        "sensors": lambda: loop.sensors.read(1.0, loop.x_f, loop.x_l, 0.0, 0.0, 0.0, 1.0, 1.0),
        "balance, one plane": lambda: loop.plane_f.update(0.01, 0.02, 3.0, 0.2),
        "omniwheel saturation": lambda: loop.wheels.saturate(10.0, 5.0, 2.0),
        "dynamics, both planes": lambda: (
            loop.model.step(loop.x_f, 3.0, 1.0, 0.0, 0.005, 1, "midpoint"),
            loop.model.step(loop.x_l, 3.0, 1.0, 0.0, 0.005, 1, "midpoint"),
        ),
        "spin + yaw": lambda: (
            loop.spin.update(0.1, 0.0, 0.0),
            loop.yaw_model.step(0.0, 0.0, 2.0, 0.005),
        ),
    }
    for name, fn in parts.items():
        print(f"    {name:26s} {fmt_us(median_time(fn, number=5000))}")
    t0 = time.perf_counter()
    loop = ClosedLoop(prof, "hacs3")
    for _ in range(2000):
        loop.step(0.12, 0.03, 0.1)
    print(f"  10 s ride end to end: {10.0 / (time.perf_counter() - t0):.0f}x real time")


if __name__ == "__main__":
    main()
