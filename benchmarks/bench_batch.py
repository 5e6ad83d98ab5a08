"""Batch throughput: runs per minute of the default batch with --jobs 1 and --jobs 2, and the
per-run overhead of the batch machinery against a bare loop run.

    .venv/bin/python benchmarks/bench_batch.py [--repeat 2]

The default batch is every shipped course with the scripted nominal rider on HACS3 (what
`pure-courses batch` runs). Scaling efficiency = (runs/min with 2 jobs) / (runs/min with 1 job).
Overhead = (wall time of `execute()` for a run, incl. loading files, scoring, building the row)
minus (wall time of the same run's bare `Simulation.run()` with no observer).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

from pure_courses.batch import execute, expand, run_batch, spec_from_options
from pure_courses.body import load_profile
from pure_courses.course import load_course
from pure_courses.loop.sim import Simulation
from pure_courses.policies import make_policy


def batch_rate(jobs: int) -> tuple[float, int, float]:
    spec = spec_from_options(None, None, None, None, 1)
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        outcome = run_batch(spec, out, jobs=jobs)
        wall = time.perf_counter() - t0
    sim_s = sum(float(r["time_s"] or 0) for r in outcome.rows)
    return 60.0 * outcome.ran / wall, outcome.ran, sim_s / wall


def overhead(repeat: int) -> tuple[float, float]:
    runs = expand(spec_from_options(None, None, None, None, 1))
    extra = []
    for run in runs:
        for _ in range(repeat):
            t0 = time.perf_counter()
            execute(run)
            t_exec = time.perf_counter() - t0
            t1 = time.perf_counter()
            course = load_course(run.course)
            sim = Simulation(
                course, load_profile(run.rider), make_policy(run.policy), run.scheme, seed=run.seed
            )
            t2 = time.perf_counter()
            sim.run()
            t3 = time.perf_counter()
            bare, setup = t3 - t2, t2 - t1
            extra.append((t_exec - bare, t_exec, setup, t_exec - bare - setup))
    print(
        f"  of which loading files + building the sim and policy: median "
        f"{statistics.median(e[2] for e in extra) * 1e3:.0f} ms; scoring + row: "
        f"{statistics.median(e[3] for e in extra) * 1e3:.0f} ms"
    )
    return statistics.median(e[0] for e in extra), statistics.median(e[0] / e[1] for e in extra)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    rates = {1: [], 2: []}
    for _ in range(args.repeat):
        for jobs in (1, 2):
            rates[jobs].append(batch_rate(jobs))
    for jobs in (1, 2):
        rpm = statistics.median(r[0] for r in rates[jobs])
        rtf = statistics.median(r[2] for r in rates[jobs])
        print(
            f"--jobs {jobs}: {rpm:6.1f} runs/min ({rates[jobs][0][1]} runs; {rtf:.0f}x real time in total)"
        )
    r1 = statistics.median(r[0] for r in rates[1])
    r2 = statistics.median(r[0] for r in rates[2])
    print(f"scaling 2 jobs / 1 job: {r2 / r1:.2f}x")
    ov, frac = overhead(1)
    print(
        f"batch machinery per run (execute - bare run): median {ov * 1e3:.0f} ms ({100 * frac:.0f} % of a run)"
    )


if __name__ == "__main__":
    main()
