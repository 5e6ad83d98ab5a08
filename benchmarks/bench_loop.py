"""Real-time factor of whole course runs, and of the same world stepped by pymunk alone.

    .venv/bin/python benchmarks/bench_loop.py [--policy timeline|scripted] [--repeat 3]

For each shipped course: the full loop (policy, closed loop, world) with observers off, run to its
end condition (or ``--max-seconds`` of simulated time), and the floor — the same World stepped
alone for the same number of steps with the device moving along the route. Medians of --repeat,
after one untimed warm-up run.
Run it with ``PURE_COURSES_PURE_PYTHON=1`` to measure the Python sources instead of the compiled
hot path (the first line says which ran).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _util import hot_path

from pure_courses.body import nominal_profile
from pure_courses.course import list_courses, load_course
from pure_courses.loop.sim import Simulation
from pure_courses.policies.timeline import TimelinePolicy
from pure_courses.world import World


def _policy(kind: str):
    if kind == "scripted":
        from pure_courses.policies import make_policy  # arrives with the riders

        return make_policy("scripted")
    lean = math.radians(8.0)
    return TimelinePolicy([(0.0, 0.0, 0.0, 0.0), (0.6, 0.0, 0.0, 0.0), (1.2, lean, 0.0, 0.0)])


def bench(course, kind: str, max_seconds: float | None):
    sim = Simulation(course, nominal_profile(), _policy(kind), "hacs3")
    t0 = time.perf_counter()
    result = sim.run(max_time=max_seconds)
    wall = time.perf_counter() - t0
    # The floor: the same world alone, same number of steps, device moving along the route.
    world = World(course, 0.23, sim.loop.model.wall_effective_mass(), sim.config.dt)
    (x0, y0), (x1, y1) = course.route[0], course.route[1]
    d = math.hypot(x1 - x0, y1 - y0)
    vx, vy = 0.8 * (x1 - x0) / d, 0.8 * (y1 - y0) / d
    t1 = time.perf_counter()
    for _ in range(result.steps):
        world.step(vx, vy)
        world.update_indicators(0.8)
    floor = time.perf_counter() - t1
    return result, result.t / wall, result.t / floor


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--policy", default="timeline", choices=("timeline", "scripted"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--max-seconds", type=float, default=None)
    args = ap.parse_args()
    print(hot_path())
    print(
        f"{'course':18s} {'end':8s} {'sim s':>6s} {'loop RTF':>9s} {'pymunk RTF':>11s} {'ratio':>6s}"
    )
    loops, floors = [], []
    for i, path in enumerate(list_courses()):
        course = load_course(path)
        if i == 0:  # warm up (first-use costs of the process) before the first timed run
            bench(course, args.policy, 2.0)
        runs = [bench(course, args.policy, args.max_seconds) for _ in range(args.repeat)]
        result = runs[0][0]
        rtf = statistics.median(r[1] for r in runs)
        floor = statistics.median(r[2] for r in runs)
        loops.append(rtf)
        floors.append(floor)
        print(
            f"{course.name:18s} {result.reason:8s} {result.t:6.1f} {rtf:8.0f}x {floor:10.0f}x"
            f" {floor / rtf:6.1f}"
        )
    print(
        f"{'median':18s} {'':8s} {'':6s} {statistics.median(loops):8.0f}x"
        f" {statistics.median(floors):10.0f}x {statistics.median(floors) / statistics.median(loops):6.1f}"
    )


if __name__ == "__main__":
    main()
