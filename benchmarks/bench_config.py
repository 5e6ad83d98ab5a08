"""Loading a course file (read, parse, validate, build, geometry checks): median per course.

Target (issue #16): under 15 ms. Run: ``python benchmarks/bench_config.py [--repeat N]``.
Also times a rider profile and a key script, the process-wide import of the layer (pydantic and
the models) once, since a command pays it once, and the CPU of each step of that import.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _median_ms(fn, repeat: int) -> float:
    fn()  # warm: the models' validators are built on first use
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1000.0 * statistics.median(times)


BREAKDOWN = (
    "import pydantic",
    "import pydantic's model machinery",
    "build the course models",
    "build the profile models",
    "build the drivetrain model",
)
_STEPS = """\
import time, numpy, scipy.linalg, yaml, pure_courses.model.params, pure_courses.course.model
import pure_courses.body.human, pure_courses.config.reader
c = [time.process_time()]
import pydantic; c.append(time.process_time())
import pydantic.fields, annotated_types; from pydantic import BaseModel, RootModel
c.append(time.process_time())
import pure_courses.config.course; c.append(time.process_time())
import pure_courses.config.profile; c.append(time.process_time())
import pure_courses.config.drivetrain; c.append(time.process_time())
print(" ".join(str(1000 * (b - a)) for a, b in zip(c, c[1:])))
"""


def _breakdown() -> list[float]:
    """CPU of each step of the layer's import in a new process (what the CLI imports first
    already imported, as in a run)."""
    out = subprocess.run([sys.executable, "-c", _STEPS], capture_output=True, text=True)
    return [float(x) for x in out.stdout.split()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=50, help="loads per file (default: 50)")
    parser.add_argument("--processes", type=int, default=5, help="fresh processes (default: 5)")
    args = parser.parse_args(argv)

    start = time.perf_counter()
    from pure_courses.config.course import load_course

    import_ms = 1000.0 * (time.perf_counter() - start)
    from pure_courses.body.load import load_profile
    from pure_courses.policies.keyboard import load_key_script

    rows = []
    for path in sorted((ROOT / "courses").glob("*.yaml")):
        rows.append((f"course {path.stem}", _median_ms(lambda p=path: load_course(p), args.repeat)))
    courses = [ms for _, ms in rows]
    nominal = ROOT / "rider_models" / "nominal.yaml"
    rows.append(("profile nominal", _median_ms(lambda: load_profile(nominal), args.repeat)))
    keys = ROOT / "docs" / "practice-keys.yaml"
    rows.append(
        ("key script practice-keys", _median_ms(lambda: load_key_script(keys), args.repeat))
    )
    labels = [name for name, _ in rows] + ["  CPU: " + name for name in BREAKDOWN]
    width = max(len(name) for name in labels)
    for name, ms in rows:
        print(f"{name:<{width}}  {ms:7.2f} ms")
    print(f"{'course median (of medians)':<{width}}  {statistics.median(courses):7.2f} ms")
    print(f"{'course worst median':<{width}}  {max(courses):7.2f} ms  (target < 15 ms)")
    print(f"{'first import of the layer':<{width}}  {import_ms:7.2f} ms  (once per process)")
    code = "import sys, time; t = time.perf_counter(); from pure_courses.course import load_course"
    code += f"; load_course({str(ROOT / 'courses' / 'slalom.yaml')!r})"
    code += "; print(time.perf_counter() - t)"
    fresh = []
    for _ in range(args.processes):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        fresh.append(1000.0 * float(out.stdout.strip()))
    label = "new process: import + first load"
    print(f"{label:<{width}}  {statistics.median(fresh):7.2f} ms  (median of {args.processes})")
    parts = [_breakdown() for _ in range(args.processes)]
    for i, name in enumerate(BREAKDOWN):
        ms = statistics.median(p[i] for p in parts)
        print(f"{'  CPU: ' + name:<{width}}  {ms:7.2f} ms  (median of {args.processes})")
    return 0 if max(courses) < 15.0 else 1


if __name__ == "__main__":
    sys.exit(main())
