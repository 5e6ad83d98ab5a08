"""Robustness study: a rider over generated courses nobody tuned it on.

For each course family (:mod:`pure_courses.course.generate`) the courses of seeds ``S .. S+N-1``
are generated and ridden by each rider profile under each scheme (default: the nominal rider,
HACS3, its own sensitivities). Each run is scored as ``pure-courses run`` scores it; the
per-family statistics are completion, runs without any infraction, runs with a projected-obstacle
hit, the time taken (median and max over completed runs), and the seeds of every failure, so any
can be made again with ``pure-courses generate FAMILY --seed N`` and ridden.

Examples
--------
>>> rows = run_robustness(["hallway"], count=1, seed=0)
>>> rows[0]["family"], rows[0]["completed"], rows[0]["infractions"]
('hallway', True, 0)
"""

from __future__ import annotations

import csv
import statistics
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from pure_courses.scoring import PENALISED

__all__ = ["ROW_KEYS", "family_summary", "ride_generated", "run_robustness", "summary_markdown"]

ROW_KEYS = (
    "family",
    "seed",
    "rider",
    "scheme",
    "status",
    "completed",
    "reason",
    "time_s",
    "score",
    "infractions",
    *PENALISED,
    "error",
)


def ride_generated(task: tuple[str, int, str, str]) -> dict[str, Any]:
    """Generate the course of ``(family, seed)`` and ride it with ``(rider, scheme)``: one row.

    A run that raises is a row with status ``error`` (the study goes on)."""
    from pure_courses.body import load_profile
    from pure_courses.course.generate import generated_course
    from pure_courses.runner import build_simulation
    from pure_courses.scoring import ScoreKeeper

    family, seed, rider, scheme = task
    row: dict[str, Any] = dict.fromkeys(ROW_KEYS, "")
    row.update(family=family, seed=seed, rider=Path(rider).stem, scheme=scheme)
    try:
        course = generated_course(family, seed)
        sim = build_simulation(course, load_profile(rider), scheme, None, seed)
        keeper = ScoreKeeper.for_simulation(sim, {"policy": "scripted"})
        sim.add_observer(keeper)
        sim.run()
        card = keeper.card
    except Exception as exc:  # a failing run is a row
        row.update(status="error", completed=False, error=f"{type(exc).__name__}: {exc}"[:300])
        return row
    counts = card.counts()
    row.update(
        status="ok",
        completed=card.completed,
        reason=card.reason,
        time_s=round(card.time_s, 3),
        score=round(card.score, 2),
        infractions=len(card.infractions),
        **{k: counts.get(k, 0) for k in PENALISED},
    )
    return row


def run_robustness(
    families: Sequence[str],
    count: int,
    seed: int = 0,
    riders: Sequence[str] = ("nominal",),
    schemes: Sequence[str] = ("hacs3",),
    jobs: int = 1,
    progress: Callable[[dict[str, Any], int, int], None] | None = None,
) -> list[dict[str, Any]]:
    """Ride ``count`` generated courses per family (seeds ``seed ..``) with every rider and
    scheme; rows in a stable order (family, seed, rider, scheme).

    ``jobs`` > 1 runs them in that many worker processes; ``progress(row, done, total)`` is
    called as each run finishes.
    """
    tasks = [
        (f, s, r, sc)
        for f in families
        for s in range(seed, seed + count)
        for r in riders
        for sc in schemes
    ]
    rows: list[dict[str, Any]] = []
    if jobs > 1 and len(tasks) > 1:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(jobs) as pool:
            for row in pool.imap_unordered(ride_generated, tasks, chunksize=2):
                rows.append(row)
                if progress:
                    progress(row, len(rows), len(tasks))
    else:
        for task in tasks:
            rows.append(ride_generated(task))
            if progress:
                progress(rows[-1], len(rows), len(tasks))
    order = {t: i for i, t in enumerate(tasks)}
    rows.sort(key=lambda r: order[(r["family"], r["seed"], _rider_key(r, riders), r["scheme"])])
    return rows


def _rider_key(row: dict[str, Any], riders: Sequence[str]) -> str:
    return next(r for r in riders if Path(r).stem == row["rider"])


def _failed(row: dict[str, Any]) -> bool:
    return row["status"] != "ok" or not row["completed"] or row["infractions"] > 0


def family_summary(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per (family, rider, scheme): runs, completed, clean (completed, no infraction), runs with
    a projected hit, median and max time of completed runs, and the failing seeds with why."""
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["family"], row["rider"], row["scheme"]), []).append(row)
    out = []
    for (family, rider, scheme), group in groups.items():
        times = [r["time_s"] for r in group if r["status"] == "ok" and r["completed"]]
        failures = [(r["seed"], _why(r)) for r in group if _failed(r)]
        out.append(
            {
                "family": family,
                "rider": rider,
                "scheme": scheme,
                "runs": len(group),
                "completed": sum(r["status"] == "ok" and bool(r["completed"]) for r in group),
                "clean": sum(not _failed(r) for r in group),
                "projected_hit_runs": sum(
                    r["status"] == "ok" and r["projected_hit"] > 0 for r in group
                ),
                "median_time_s": statistics.median(times) if times else None,
                "max_time_s": max(times) if times else None,
                "failures": failures,
            }
        )
    return out


def _why(row: dict[str, Any]) -> str:
    if row["status"] != "ok":
        return "error"
    parts = [] if row["completed"] else [row["reason"]]
    parts += [f"{row[k]} {k}" for k in PENALISED if row[k]]
    return ", ".join(parts)


def summary_markdown(summary: list[dict[str, Any]], command: str = "") -> str:
    """The summary as a Markdown table, failures listed after it by family and seed."""
    lines = []
    if command:
        lines += [f"`{command}`", ""]
    lines += [
        "| family | rider | scheme | runs | completed | no infraction | projected hit "
        "| median time (s) | max time (s) |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for s in summary:
        med = "-" if s["median_time_s"] is None else f"{s['median_time_s']:.1f}"
        mx = "-" if s["max_time_s"] is None else f"{s['max_time_s']:.1f}"
        lines.append(
            f"| {s['family']} | {s['rider']} | {s['scheme']} | {s['runs']} "
            f"| {100 * s['completed'] / s['runs']:.0f} % | {100 * s['clean'] / s['runs']:.0f} % "
            f"| {s['projected_hit_runs']} | {med} | {mx} |"
        )
    total = sum(s["runs"] for s in summary)
    clean = sum(s["clean"] for s in summary)
    lines += ["", f"All: {clean}/{total} runs completed without infraction."]
    fails = [(s, seed, why) for s in summary for seed, why in s["failures"]]
    if fails:
        lines += [
            "",
            "Failures (`pure-courses generate FAMILY --seed N` writes the course to "
            "generated/FAMILY-sN.yaml; `pure-courses run generated/FAMILY-sN.yaml --seed N "
            "--rider R --scheme S` rides it again):",
            "",
        ]
        for s, seed, why in fails:
            lines.append(f"- {s['family']} seed {seed} ({s['rider']}, {s['scheme']}): {why}")
    return "\n".join(lines) + "\n"


def write_rows(rows: list[dict[str, Any]], path: str | Path) -> Path:
    """One CSV row per run."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=ROW_KEYS)
        writer.writeheader()
        writer.writerows(rows)
    return path


# --- command line -------------------------------------------------------------------------------

_EPILOG = """\
examples:
  pure-courses study robustness --count 50 --seed 0             every family, nominal, HACS3
  pure-courses study robustness --count 10 --families crossing,crossing-loop --jobs 2
  pure-courses study robustness --count 20 --rider mwcu-novice --scheme hics1 --scheme hacs3
  pure-courses study robustness --count 5 --cohort cohorts/novice-abi.yaml

Writes DIR/runs.csv (one row per run) and DIR/summary.md (per family: completion, runs without
infraction, projected hits, times, and every failing seed); remake a failing course with
'pure-courses generate FAMILY --seed N' and ride it again with 'pure-courses run
generated/FAMILY-sN.yaml --seed N' (each run's seed is its course's seed).
"""


def add_parser(sub) -> None:
    """Register ``study robustness`` under the ``study`` subcommands ``sub``."""
    import argparse

    p = sub.add_parser(
        "robustness",
        help="the scripted rider over generated courses: completion per family",
        description="Ride COUNT generated courses of each family (seeds SEED..) with the\n"
        "scripted rider and report completion, infractions and times per family, with\n"
        "the seeds of the failures.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--count", type=int, default=10, help="courses per family (default: 10)")
    p.add_argument("--seed", type=int, default=0, help="first seed (default: 0)")
    p.add_argument("--families", default="", help="comma list (default: every family)")
    p.add_argument(
        "--rider",
        action="append",
        metavar="PROFILE",
        help="rider profile name or YAML (repeatable; default: nominal)",
    )
    p.add_argument(
        "--cohort",
        nargs="+",
        metavar="FILE",
        help="ride every individual of these cohort files too (cohorts/README.md)",
    )
    p.add_argument("--scheme", action="append", help="control scheme (repeatable; default: hacs3)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (default: 1)")
    p.add_argument(
        "--out",
        default="study-robustness",
        metavar="DIR",
        help="output directory (created; default: study-robustness)",
    )
    p.set_defaults(func=_run)


def _run(args) -> int:
    import sys

    from pure_courses.body import load_profile
    from pure_courses.control.schemes import scheme_names
    from pure_courses.course.generate import families
    from pure_courses.errors import PureCoursesError

    if args.count < 1:
        raise PureCoursesError(f"--count: expected a whole number >= 1, got {args.count}")
    if args.seed < 0:
        raise PureCoursesError(f"--seed: expected a whole number >= 0, got {args.seed}")
    if args.jobs < 1:
        raise PureCoursesError(f"--jobs: expected a whole number >= 1, got {args.jobs}")
    known = list(families())
    fams = [f.strip() for f in args.families.split(",") if f.strip()] or known
    for f in fams:
        if f not in known:
            raise PureCoursesError(f"--families: unknown family {f!r}; valid: {', '.join(known)}")
    schemes = [s.lower() for s in (args.scheme or ["hacs3"])]
    for s in schemes:
        if s not in scheme_names():
            raise PureCoursesError(f"--scheme: unknown {s!r}; valid: {', '.join(scheme_names())}")
    riders = list(args.rider or ([] if args.cohort else ["nominal"]))
    for r in riders:
        load_profile(r)  # a bad profile is one line before any run
    if args.cohort:  # each individual's profile, written where the runs (and a rerun) read it
        from pure_courses.cohort import write_profiles

        riders += write_profiles(args.cohort, Path(args.out) / "cohort")
    total = len(fams) * args.count * len(riders) * len(schemes)
    print(f"robustness: {total} runs ({len(fams)} families x {args.count} seeds)", flush=True)
    step = max(1, total // 20)

    def progress(row, done, todo):
        if done % step == 0 or done == todo:
            print(f"  {done}/{todo} runs", flush=True)

    rows = run_robustness(fams, args.count, args.seed, riders, schemes, args.jobs, progress)
    summary = family_summary(rows)
    command = "pure-courses " + " ".join(getattr(args, "argv", []) or ["study", "robustness"])
    text = summary_markdown(summary, command)
    out = Path(args.out)
    write_rows(rows, out / "runs.csv")
    (out / "summary.md").write_text(text)
    sys.stdout.write(text)
    print(f"wrote {out / 'runs.csv'}, {out / 'summary.md'}")
    return 0
