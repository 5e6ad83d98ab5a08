"""Cost of Rerun recording, as a user meets it: a batch with and without ``--rerun-dir``, and a
course run with and without ``--rerun out.rrd``. Both sides are measured in this one run.

    .venv/bin/python benchmarks/bench_telemetry.py [--repeat 3] [--run-repeat 7] [--seeds 10]
        [--course slalom] [--jobs 2]

Table 1, the batch: ``pure-courses batch --seeds SEEDS --jobs JOBS --out DIR --no-progress``
(every shipped course × SEEDS seeds: 12 × 10 = 120 runs by default) against the same command
with ``--rerun-dir DIR`` (one .rrd per run), each a new process, alternated ``--repeat`` times
after one untimed pair. Target: recording adds at most 40 % to the batch's wall time.

Table 2, one run: ``pure-courses run COURSE`` against ``pure-courses run COURSE --rerun
out.rrd`` (the score card printed, to /dev/null), alternated ``--run-repeat`` times after one
untimed pair. Target: at most 1 s more. For scale, the last row: what importing the SDK costs a
new process (``import rerun``, and the ``import pandas`` that pyarrow makes at its first
conversion of a Python list), against an empty interpreter.

Wall times of the whole command (start-up, imports and exit included): the fastest, the median,
and the median of the back-to-back differences ("paired"; the machine is shared, load from other
processes hits both sides of a pair alike); and CPU time (user + system of the command and its
workers, which load slows less than wall time). The recordings go to a temporary directory.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXE = str(Path(sys.executable).with_name("pure-courses"))
ENV = {**os.environ, "RERUN_ANALYTICS": "0", "SDL_VIDEODRIVER": "dummy"}


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def timed(cmd: list[str]) -> tuple[float, float]:
    """(wall, CPU) [s] of ``cmd``, which must succeed; CPU is user + system of the command and
    every process it waited for (a batch's workers)."""
    c0, t0 = _children_cpu(), time.perf_counter()
    proc = subprocess.run(cmd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
    if proc.returncode:
        sys.exit(f"{' '.join(cmd)}: exit {proc.returncode}\n{proc.stderr.decode()}")
    return wall, cpu


def alternate(plain: list[str], recorded: list[str], repeat: int, fresh) -> tuple[list, list]:
    """``repeat`` alternated pairs (plain first, then recorded) after one untimed pair;
    ``fresh()`` clears the outputs before each command."""
    a, b = [], []
    for i in range(repeat + 1):
        fresh()
        ta = timed(plain)
        fresh()
        tb = timed(recorded)
        if i:
            a.append(ta)
            b.append(tb)
    return a, b


def row(label: str, a: list[tuple[float, float]], b: list[tuple[float, float]]) -> str:
    wa, wb = [x[0] for x in a], [x[0] for x in b]
    ca, cb = [x[1] for x in a], [x[1] for x in b]
    med = statistics.median
    pairs = [y - x for x, y in zip(wa, wb, strict=True)]
    ratios = [y / x - 1 for x, y in zip(wa, wb, strict=True)]
    cpu_pairs = [y - x for x, y in zip(ca, cb, strict=True)]
    return (
        f"| {label} | {min(wa):.2f} → {min(wb):.2f} | {min(wb) / min(wa) - 1:+.0%} "
        f"| {med(wa):.2f} → {med(wb):.2f} | {med(wb) / med(wa) - 1:+.0%} "
        f"| {med(pairs):+.2f} s ({med(ratios):+.0%}) "
        f"| {med(ca):.2f} → {med(cb):.2f} | {med(cpu_pairs):+.2f} s |"
    )


HEADER = (
    "| command | wall, fastest: without → with [s] | more | wall, median [s] | more "
    "| wall, paired median | CPU, median [s] | CPU, paired median |\n"
    "|---|---|---|---|---|---|---|---|"
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="batch pairs (default 3)")
    ap.add_argument("--run-repeat", type=int, default=7, help="run pairs (default 7)")
    ap.add_argument("--seeds", type=int, default=10, help="seeds per course (default 10)")
    ap.add_argument("--jobs", type=int, default=2, help="batch worker processes (default 2)")
    ap.add_argument("--course", default="slalom", help="course of the run (default slalom)")
    args = ap.parse_args()
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="bench-telemetry-") as tmp:
        out, rrd_dir, rrd = Path(tmp, "out"), Path(tmp, "rrd"), Path(tmp, "run.rrd")

        def fresh() -> None:
            for d in (out, rrd_dir):
                shutil.rmtree(d, ignore_errors=True)
            rrd.unlink(missing_ok=True)

        batch = [EXE, "batch", "--seeds", str(args.seeds), "--jobs", str(args.jobs)]
        batch += ["--out", str(out), "--no-progress"]
        print(f"batch ({args.seeds} seeds per course, --jobs {args.jobs}), {args.repeat} pairs…")
        ba, bb = alternate(batch, [*batch, "--rerun-dir", str(rrd_dir)], args.repeat, fresh)
        fresh()
        timed([*batch, "--rerun-dir", str(rrd_dir)])
        files = sorted(rrd_dir.glob("*.rrd"))
        size = sum(f.stat().st_size for f in files) / 1e6
        run = [EXE, "run", args.course]
        print(f"run {args.course}, {args.run_repeat} pairs…")
        ra, rb = alternate(run, [*run, "--rerun", str(rrd)], args.run_repeat, fresh)
        # What any recording process pays once: ``import rerun``, and the ``import pandas``
        # pyarrow makes at its first conversion of a Python list (the first blueprint sent).
        sdk = [sys.executable, "-c", "import rerun, pyarrow as pa; pa.array([1])"]
        bare = [sys.executable, "-c", "pass"]
        sa, sb = alternate(bare, sdk, args.run_repeat, fresh)
    load1 = os.getloadavg()[0]
    n = len(files)
    print(f"\nload average {load0:.2f} → {load1:.2f}, {os.cpu_count()} CPUs\n")
    print(HEADER)
    print(row(f"`batch --seeds {args.seeds} --jobs {args.jobs}` ({n} runs)", ba, bb))
    print(row(f"`run {args.course}`", ra, rb))
    print(row("`python -c pass` → `import rerun` + first pyarrow conversion", sa, sb))
    print(f"\n{n} recordings, {size:.1f} MB in all ({size / max(n, 1):.2f} MB each)")
    extra_b = statistics.median(x[0] for x in bb) / statistics.median(x[0] for x in ba) - 1
    extra_r = statistics.median(x[0] for x in rb) - statistics.median(x[0] for x in ra)
    print(
        f"targets: batch +{extra_b:.0%} (≤ 40 %: {'met' if extra_b <= 0.40 else 'NOT met'}); "
        f"run +{extra_r:.2f} s (≤ 1 s: {'met' if extra_r <= 1.0 else 'NOT met'})"
    )


if __name__ == "__main__":
    main()
