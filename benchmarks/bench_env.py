"""Gymnasium environment steps per second on one core, next to the raw loop's decisions per second.

    .venv/bin/python benchmarks/bench_env.py [--steps 4000] [--repeat 5] [--courses A B ...]

For each course, in one process (one core), render off:

- **raw loop**: the project's Simulation with no observers, stepped one rider decision
  (control_hz / rider_hz = 2 periods) at a time with the env's decisions (the same random actions
  scaled to the rider's range): the floor the environment stands on;
- **+ keeper**: the same with the score keeper observing (frames are built, as the env needs);
- **env**: ``CourseEnv.step`` with uniform random actions drawn beforehand (observation, reward,
  end conditions and the running score card in ``info`` included), ``reset`` when an episode ends
  (included in the time);
- the parts of an env step measured alone: the observation and the running card.

Medians of --repeat batches of --steps each, after an untimed warm-up, timed by this process's CPU
time (steps per second of one core, whatever else the machine runs; ``--wall`` for wall-clock
time). The first line says whether the compiled hot path ran.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _util import hot_path

from pure_courses.api import ScoreCard, load_course, load_profile
from pure_courses.env import CourseEnv, _AgentRider
from pure_courses.loop.sim import Simulation
from pure_courses.scoring import ScoreKeeper


def _clock() -> float:
    return time.process_time() if CPU_TIME else time.perf_counter()


CPU_TIME = True  # per core: this process's CPU time (--wall: wall-clock time)
COURSES = ("hallway-forward", "slalom", "projected-sweep", "braking", "indoor")


def _raw(course, targets: list, keeper: bool) -> float:
    """Decisions per second of the loop alone, riding the same decisions as the env (a fall or
    the goal restarts it)."""
    rider = _AgentRider()
    sim = Simulation(course, load_profile("nominal"), rider, "hacs3")
    if keeper:
        sim.add_observer(ScoreKeeper.for_simulation(sim))
    every = sim.config.rider_every
    t0 = _clock()
    for target in targets:
        rider.target = target
        for _ in range(every):
            sim.step()
            if sim.result is not None:
                break
        if sim.result is not None:
            sim.reset()
    return len(targets) / (_clock() - t0)


def _env(env: CourseEnv, actions: np.ndarray) -> tuple[float, int]:
    """Env steps per second and the number of episodes ended."""
    env.reset(seed=0)
    ends = 0
    t0 = _clock()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            ends += 1
            env.reset()
    return len(actions) / (_clock() - t0), ends


def _parts(env: CourseEnv, n: int = 2000) -> tuple[float, float]:
    """Mean cost [µs] of one observation and one running card, at a mid-run state."""
    env.reset(seed=0)
    for _ in range(50):
        env.step(np.array([0.3, 0.0, 0.0], np.float32))
    t0 = _clock()
    for _ in range(n):
        env._observation()
    obs = (_clock() - t0) / n
    t0 = _clock()
    for _ in range(n):
        ScoreCard.of(env.keeper.finish("request", False))
    card = (_clock() - t0) / n
    return obs * 1e6, card * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--steps", type=int, default=4000, help="steps per timed batch")
    ap.add_argument("--repeat", type=int, default=5, help="batches per measurement (median)")
    ap.add_argument("--courses", nargs="+", default=list(COURSES))
    ap.add_argument(
        "--wall", action="store_true", help="time by the wall clock instead of CPU time"
    )
    args = ap.parse_args()
    global CPU_TIME
    CPU_TIME = not args.wall
    print(hot_path())
    clock = "CPU time of this process" if CPU_TIME else "wall-clock time"
    print(f"{args.steps} steps x {args.repeat} batches per cell; medians; one process; {clock}")
    head = (
        f"{'course':16s} {'raw loop/s':>10s} {'+keeper/s':>10s} {'env/s':>8s} "
        f"{'env/raw':>7s} {'obs µs':>7s} {'card µs':>8s} {'episodes':>8s}"
    )
    print(head)
    rng = np.random.default_rng(0)
    envs = []
    for name in args.courses:
        course = load_course(name)
        env = CourseEnv(course)
        actions = rng.uniform(-1.0, 1.0, (args.steps, 3)).astype(np.float32)
        targets = [env._target(a) for a in actions]
        _env(env, actions[:500])  # warm-up: first-use costs of the process
        _raw(course, targets[:500], False)
        raw = statistics.median(_raw(course, targets, False) for _ in range(args.repeat))
        kept = statistics.median(_raw(course, targets, True) for _ in range(args.repeat))
        runs = [_env(env, actions) for _ in range(args.repeat)]
        rate = statistics.median(r[0] for r in runs)
        obs_us, card_us = _parts(env)
        envs.append(rate)
        print(
            f"{name:16s} {raw:10.0f} {kept:10.0f} {rate:8.0f} {rate / raw:7.2f} "
            f"{obs_us:7.1f} {card_us:8.1f} {runs[0][1]:8d}"
        )
    print(f"median env steps/s per core: {statistics.median(envs):.0f} (target >= 5000)")


if __name__ == "__main__":
    main()
