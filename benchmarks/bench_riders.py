"""The scripted rider on every shipped course: completion time, infractions, real-time factor.

    .venv/bin/python benchmarks/bench_riders.py [--profile nominal] [--scheme hacs3] [--repeat 3]

For each shipped course the scripted rider rides once (HACS3, the profile's sensitivities, seed 0)
to its end condition; the table gives how it ended, the simulated completion time, the
infractions (tape crossings, wall contacts, projected-obstacle hits, missed gates), the closest
the footprint came to a wall or tape, and the real-time factor (simulated / wall-clock time) of
the whole loop with the rider in it and no observers — the median of ``--repeat`` runs. A last
column gives the mean cost of one scripted decision (a separate, instrumented run). On the braking
course the braking distance and time (red light to below 0.05 m/s) are printed below the table.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from pure_courses.body import load_profile
from pure_courses.course import list_courses, load_course
from pure_courses.loop.sim import Simulation
from pure_courses.policies import make_policy

INFRACTIONS = ("tape_enter", "wall_contact", "projected_hit")


class _Watch:
    """Observer for the instrumented run: clearance and the braking test's numbers."""

    def __init__(self, stop_mps: float):
        self.stop_mps = stop_mps
        self.min_clearance = math.inf
        self.red = None  # (t, x, y) when the light turned red
        self.stopped = None
        self.peak = 0.0

    def on_frame(self, f) -> None:
        self.min_clearance = min(self.min_clearance, f.clearance)
        self.peak = max(self.peak, f.speed)
        if self.red is None and any(f.indicator_red):
            self.red = (f.t, f.x, f.y, f.speed)
        elif self.red is not None and self.stopped is None and f.speed < self.stop_mps:
            self.stopped = (f.t, f.x, f.y)


class _Timed:
    """Wraps a policy to time its decisions."""

    def __init__(self, policy):
        self.policy = policy
        self.name = policy.name
        self.seconds = 0.0
        self.calls = 0

    def reset(self, perception, profile, rng) -> None:
        self.policy.reset(perception, profile, rng)

    def decide(self, p):
        t0 = time.perf_counter()
        out = self.policy.decide(p)
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        return out


def bench(course, profile, scheme: str, repeat: int):
    rtfs = []
    for _ in range(repeat):
        sim = Simulation(course, profile, make_policy("scripted"), scheme)
        t0 = time.perf_counter()
        result = sim.run()
        rtfs.append(result.t / (time.perf_counter() - t0))
    timed = _Timed(make_policy("scripted"))
    sim = Simulation(course, profile, timed, scheme)
    watch = _Watch(course.scoring.stop_speed_mps)
    sim.add_observer(watch)
    result = sim.run()
    kinds = [e.kind for e in result.events]
    infractions = {k: kinds.count(k) for k in INFRACTIONS if k in kinds}
    missed = len(course.checkpoints) - len(result.gates_passed)
    if missed:
        infractions["missed_gates"] = missed
    if result.reason in ("fall", "timeout"):
        infractions[result.reason] = 1
    decide_us = 1e6 * timed.seconds / max(1, timed.calls)
    return result, infractions, watch, statistics.median(rtfs), decide_us


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--profile", default="nominal")
    ap.add_argument("--scheme", default="hacs3")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    profile = load_profile(args.profile)
    print(f"scripted rider, profile {profile.name}, scheme {args.scheme}, seed 0")
    print(
        f"| {'course':16s} | {'end':7s} | {'time s':>6s} | {'limit s':>7s} | infractions"
        f" | {'min clear m':>11s} | {'RTF':>5s} | {'decide µs':>9s} |"
    )
    print(f"|{'-' * 18}|{'-' * 9}|{'-' * 8}|{'-' * 9}|{'-' * 13}|{'-' * 13}|{'-' * 7}|{'-' * 11}|")
    rtfs, braking = [], None
    for path in list_courses():
        course = load_course(path)
        result, infractions, watch, rtf, decide_us = bench(
            course, profile, args.scheme, args.repeat
        )
        rtfs.append(rtf)
        text = ", ".join(f"{k} {v}" for k, v in infractions.items()) or "none"
        print(
            f"| {course.name:16s} | {result.reason:7s} | {result.t:6.2f} | {course.time_limit_s:7.0f}"
            f" | {text:11s} | {watch.min_clearance:11.3f} | {rtf:4.0f}x | {decide_us:9.1f} |"
        )
        if watch.red is not None:
            braking = (course.name, watch)
    print(f"median real-time factor: {statistics.median(rtfs):.0f}x")
    if braking is not None:
        name, w = braking
        t_red, x_red, y_red, v_red = w.red
        if w.stopped is None:
            print(f"{name}: red at {t_red:.2f} s ({v_red:.2f} m/s) but never stopped")
        else:
            t1, x1, y1 = w.stopped
            print(
                f"{name}: red at {t_red:.2f} s at {v_red:.2f} m/s (peak {w.peak:.2f} m/s); "
                f"braking distance {math.hypot(x1 - x_red, y1 - y_red):.2f} m, "
                f"braking time {t1 - t_red:.2f} s"
            )


if __name__ == "__main__":
    main()
