"""What each compiled module is worth on whole runs: CPU time with it running from its source.

    .venv/bin/python benchmarks/bench_compiled.py [--rounds 8] [--passes 6] [--together A,B ...]
                                                  [--batch] [--no-singles] [--raw FILE]

A whole run is what ``pure_courses.run(course)`` does (load the course, ride it with the scripted
nominal rider and HACS3, keep the score card); one pass rides the 12 shipped courses in one
process. Configurations: every module compiled, every module from its source, each compiled
module alone from its source (``PURE_COURSES_PURE_PYTHON=<module>``; a module whose ``.pxd``
cimports it runs from source too, and the table names them), and ``--together`` a set of modules
from source at once. Each configuration runs in its own process (the choice is made at import),
configurations alternate within every round, and each process times ``--passes`` passes after an
untimed one, in CPU time (``time.process_time``), keeping its fastest. A configuration's slowdown:
"fastest", its fastest pass of all rounds over the all-compiled one's (the figure least disturbed
by others' load on a shared machine), and "paired", the median over rounds of its time over the
all-compiled time of the same round.
``--batch`` also times ``pure-courses batch --jobs 1`` (the same 12 runs in a worker process, the
summary and plot) for all compiled, all from source and ``--together``, as user+sys CPU of the
command and its children.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ENV = "PURE_COURSES_PURE_PYTHON"


def child(passes: int) -> None:
    """One configuration: the shipped courses' whole runs, timed in CPU seconds."""
    import pure_courses
    from pure_courses import _speedups
    from pure_courses.course import list_courses

    names = [p.stem for p in list_courses()]
    cards = [pure_courses.run(name) for name in names]  # untimed: first-use costs
    times = []
    for _ in range(passes):
        t0 = time.process_time()
        for name in names:
            pure_courses.run(name)
        times.append(time.process_time() - t0)
    out = {
        "cpu": min(times),
        "compiled": _speedups.compiled_modules(),
        "courses": len(names),
        "completed": sum(c.completed for c in cards),
    }
    print(json.dumps(out))


def _env(source: str | None) -> dict[str, str]:
    env = dict(os.environ)
    env.pop(ENV, None)
    env.pop("PURE_COURSES_NO_COMPILE", None)
    if source:
        env[ENV] = source
    return env


def run_config(source: str | None, passes: int) -> dict:
    out = subprocess.run(
        [sys.executable, __file__, "--child", "--passes", str(passes)],
        env=_env(source),
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def run_batch(source: str | None) -> float:
    """user+sys CPU seconds of ``pure-courses batch --jobs 1`` and its worker."""
    exe = Path(sys.executable).with_name("pure-courses")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(
            [str(exe), "batch", "--jobs", "1", "--no-progress", "--out", f"{tmp}/b"],
            env=_env(source),
            capture_output=True,
            check=True,
        )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def lines(module: str) -> int:
    path = ROOT.joinpath(*module.split(".")).with_suffix(".py")
    return len(path.read_text().splitlines())


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--passes", type=int, default=6)
    ap.add_argument(
        "--together",
        action="append",
        default=[],
        metavar="A,B",
        help="comma-separated modules from source at once, one more configuration (repeatable)",
    )
    ap.add_argument("--batch", action="store_true", help="also time the batch command")
    ap.add_argument("--no-singles", action="store_true", help="skip the one-module configurations")
    ap.add_argument("--raw", help="write every timing to this JSON file")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.passes)
        return

    from pure_courses import _speedups

    status = _speedups.status(force_source=False)
    modules = [m for m, how in status.items() if how == "compiled"]
    if not modules:
        sys.exit("no compiled module in this install: nothing to compare (pip install -e .)")
    configs: dict[str, str | None] = {"all compiled": None, "all from source": "1"}
    if not args.no_singles:
        configs.update({m: m for m in modules})
    for group in args.together:
        names = _speedups.forced_source(group)
        unknown = sorted(names - set(modules)) if isinstance(names, frozenset) else [group]
        if unknown or not names:
            compiled = ", ".join(m.removeprefix("pure_courses.") for m in modules)
            sys.stderr.write(f"--together: not compiled here: {', '.join(unknown)} ({compiled})\n")
            sys.exit(2)
    for i, group in enumerate(args.together, 1):
        configs[f"together {i}"] = group
    # What each configuration really runs from source (a .pxd cimport drags its users along).
    sources = {
        label: sorted(
            m
            for m, how in _speedups.status(force_source=_speedups.forced_source(v or "0")).items()
            if how != "compiled"
        )
        for label, v in configs.items()
    }

    labels = list(configs)
    cpu: dict[str, list[float]] = {label: [] for label in labels}
    batch: dict[str, list[float]] = {}
    batch_labels = ["all compiled", "all from source", *(c for c in configs if "together" in c)]
    t_start = time.time()
    for r in range(args.rounds):
        order = labels[r % len(labels) :] + labels[: r % len(labels)]  # rotate the order
        for label in order:
            got = run_config(configs[label], args.passes)
            assert got["completed"] == got["courses"], (label, got)
            assert sorted(set(modules) - set(got["compiled"])) == sources[label], (label, got)
            cpu[label].append(got["cpu"])
            if args.batch and label in batch_labels:
                batch.setdefault(label, []).append(run_batch(configs[label]))
        print(f"round {r + 1}/{args.rounds} done ({time.time() - t_start:.0f} s)", file=sys.stderr)

    base = cpu["all compiled"]
    print(
        f"{len(modules)} compiled modules; {args.rounds} rounds x {args.passes} passes per"
        f" configuration; load average {os.getloadavg()[0]:.1f}"
    )
    print(
        f"all compiled: one pass (12 whole runs) {min(base):.3f} s CPU fastest,"
        f" {statistics.median(base):.3f} s median of the rounds' fastest"
    )
    print(
        "slowdown over all compiled: fastest = fastest pass / fastest pass;"
        " paired = median over rounds"
    )
    for label in (label for label in configs if label.startswith("together")):
        print(f"{label}:", ", ".join(m.removeprefix("pure_courses.") for m in sources[label]))
    print()
    print(f"{'from source':20s} {'fastest':>8s} {'paired':>7s} {'lines':>6s}  also from source")
    for label in labels[1:]:
        fastest = min(cpu[label]) / min(base) - 1
        paired = statistics.median(c / b - 1 for c, b in zip(cpu[label], base, strict=True))
        extra = [m for m in sources[label] if m != label] if label in modules else []
        n = lines(label) if label in modules else ""
        name = label.removeprefix("pure_courses.")
        also = ", ".join(m.removeprefix("pure_courses.") for m in extra)
        print(f"{name:20s} {fastest:+8.1%} {paired:+7.1%} {n!s:>6s}  {also}")
    if args.raw:
        Path(args.raw).write_text(json.dumps({"cpu": cpu, "batch": batch, "sources": sources}))
    if batch:
        print()
        b0 = batch["all compiled"]
        print(f"batch command, all compiled: {statistics.median(b0):.2f} s CPU")
        for label, values in batch.items():
            if label != "all compiled":
                ratios = [v / b - 1 for v, b in zip(values, b0, strict=True)]
                fastest = min(values) / min(b0) - 1
                print(f"  {label}: {fastest:+.1%} fastest, {statistics.median(ratios):+.1%} paired")


if __name__ == "__main__":
    main()
