"""`pure-courses study human-braking` on the two novice cohorts with --jobs 2: wall time.

    .venv/bin/python benchmarks/bench_human_braking.py [--repeat 3] [--tune]

Each repeat is a new process (the command as a user runs it) into a fresh temporary directory;
the table gives the median and the range of the wall-clock times (target: under 2 minutes).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--tune", action="store_true", help="tune each individual first")
    args = ap.parse_args()
    exe = Path(sys.executable).with_name("pure-courses")
    cohorts = [str(ROOT / "cohorts" / f) for f in ("novice-abi.yaml", "novice-mwcu.yaml")]
    times = []
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [str(exe), "study", "human-braking", "--cohort", *cohorts, "--jobs", "2"]
            cmd += ["--out", tmp] + (["--tune"] if args.tune else [])
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            times.append(time.perf_counter() - t0)
    label = "study human-braking, 2 novice cohorts, --jobs 2" + (" --tune" if args.tune else "")
    print("| command | repeats | median s | min s | max s |\n|---|---|---|---|---|")
    print(
        f"| {label} | {len(times)} | {statistics.median(times):.1f} | {min(times):.1f} | {max(times):.1f} |"
    )


if __name__ == "__main__":
    main()
