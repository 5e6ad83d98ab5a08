"""The ``run`` and ``batch`` subcommands (argument parsing and printing only)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from pure_courses.errors import PureCoursesError
from pure_courses.telemetry.cli import add_rerun_argument  # declares options; no rerun import
from pure_courses.view.options import add_video_options  # declares options; no pygame import

__all__ = ["add_parser"]

RUN_EPILOG = """\
examples:
  pure-courses run braking                              the braking test, nominal rider, HACS3
  pure-courses run turn-left-0.6 --rider mwcu-novice    a shipped course by name, another rider
  pure-courses run my.yaml --scheme hics1 --nu 0.4 --json out.json
  pure-courses run braking --rerun out.rrd              save the run for the Rerun viewer
  pure-courses run braking --record run.json            save the rider's inputs for `replay`
  pure-courses run slalom --show --speed 2              watch it in a window, twice real time
  pure-courses run slalom --video slalom.mp4            a video (or .gif), headless
  pure-courses run slalom --snapshot t=end:slalom.png   the whole path, the card beside it
  pure-courses run braking --json - | jq .score         the card as JSON on standard output

Defaults: the scripted rider, the nominal profile, HACS3 with the profile's sensitivities.
Sensitivities are in [0, 1] (nu_i in 1/s); the ones a scheme does not use are ignored.
"""

BATCH_EPILOG = """\
examples:
  pure-courses batch                                   every shipped course, default rider/scheme
  pure-courses batch spec.yaml --jobs 2 --out results/sweep1
  pure-courses batch --courses braking slalom --schemes hacs1,hics1 --sweep nu_p=0:1:0.25 \\
                     --sweep nu=0.2,0.5,0.8 --seeds 3
  pure-courses batch spec.yaml --out results/sweep1 --resume     continue an interrupted batch
  pure-courses batch spec.yaml --executor ray [--address HOST:PORT]

Results: DIR/results.csv (one row per run, appended as each finishes), DIR/results.parquet,
DIR/summary.txt, DIR/summary.md and DIR/scores.png. The spec format is in README.md ("Batch scoring").
"""


def _sensitivity(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1], got {value:g}")
    return value


def add_rider_options(p: argparse.ArgumentParser) -> None:
    """Options shared by ``run`` and ``practice``: rider, scheme, sensitivities, seed."""
    p.add_argument(
        "--rider",
        default="nominal",
        metavar="PROFILE",
        help="rider profile name or file (default: nominal)",
    )
    p.add_argument(
        "--scheme",
        default="hacs3",
        help="baseline, hics1, hics2, hacs1, hacs2 or hacs3 (default: hacs3)",
    )
    p.add_argument("--nu", type=_sensitivity, help="HICS sensitivity nu in [0, 1]")
    p.add_argument(
        "--nu-p", dest="nu_p", type=_sensitivity, help="HACS proportional sensitivity in [0, 1]"
    )
    p.add_argument(
        "--nu-i", dest="nu_i", type=_sensitivity, help="HACS integral sensitivity in [0, 1] (1/s)"
    )
    p.add_argument("--nu-z", dest="nu_z", type=_sensitivity, help="spin sensitivity in [0, 1]")
    p.add_argument(
        "--seed", type=int, default=0, help="seed of sensor and rider noise (default: 0)"
    )


def sensitivities_from(args: argparse.Namespace) -> dict[str, float]:
    """The sensitivities given on the command line (the rest come from the profile)."""
    from pure_courses.control.schemes import SchemeError, run_sensitivities

    try:
        takes = run_sensitivities(args.scheme)
    except SchemeError as err:
        raise PureCoursesError(f"--scheme: {err}") from None
    return {k: getattr(args, k) for k in takes if getattr(args, k) is not None}


def add_output_options(p: argparse.ArgumentParser) -> None:
    """Options shared by ``run`` and ``practice``: --json, --record, --rerun, --snapshot."""
    p.add_argument(
        "--json", metavar="OUT", help="write the score card as JSON at the end (- : stdout)"
    )
    p.add_argument(
        "--record", metavar="OUT", help="record the rider's inputs and the run setup for `replay`"
    )
    add_rerun_argument(p)
    p.add_argument(
        "--snapshot",
        action="append",
        default=[],
        metavar="t=SECONDS:PATH",
        help="save a PNG of the view at a simulated time, or t=end (repeatable)",
    )


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run",
        help="ride one course and print its score card",
        description="Ride one course with a rider policy and print the score card.",
        epilog=RUN_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("course", metavar="COURSE", help="course file, or the name of a shipped course")
    add_rider_options(p)
    p.add_argument(
        "--policy",
        default="scripted",
        help="rider policy: scripted (default), keyboard (needs --key-script), replay",
    )
    p.add_argument("--key-script", metavar="FILE", help="key script for --policy keyboard")
    add_output_options(p)
    add_video_options(p, show=True)
    p.add_argument("--quiet", action="store_true", help="no score card on the terminal")
    p.set_defaults(func=_run)

    b = sub.add_parser(
        "batch",
        help="score many runs in parallel (courses x riders x schemes x sensitivities x seeds)",
        description="Score many runs in parallel worker processes (or on Ray). With no arguments:\n"
        "every shipped course with the nominal rider and HACS3, and the summary table.",
        epilog=BATCH_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    b.add_argument(
        "spec", nargs="?", metavar="SPEC.yaml", help="batch spec file (else the options below)"
    )
    b.add_argument(
        "--courses",
        nargs="+",
        metavar="COURSE",
        help="course files, globs or shipped names (default: all shipped)",
    )
    b.add_argument(
        "--riders", nargs="+", metavar="PROFILE", help="rider profiles (default: nominal)"
    )
    b.add_argument("--schemes", metavar="A,B", help="comma-separated schemes (default: hacs3)")
    b.add_argument(
        "--sweep",
        action="append",
        metavar="NAME=start:stop:step",
        help="sensitivity grid, e.g. nu_p=0:1:0.1 or nu=0.2,0.5 (repeatable)",
    )
    b.add_argument("--seeds", type=int, default=1, help="seeds per configuration (default: 1)")
    b.add_argument("--policy", default="scripted", help="rider policy (default: scripted)")
    b.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    b.add_argument(
        "--out", metavar="DIR", help="results directory (default: results/batch-YYYYmmdd-HHMMSS)"
    )
    b.add_argument(
        "--resume", action="store_true", help="continue the batch in --out, skipping finished runs"
    )
    b.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="local processes (default) or a Ray cluster",
    )
    b.add_argument(
        "--address", help="Ray cluster address to join (default: start a local one on 127.0.0.1)"
    )
    add_rerun_argument(b, directory=True)
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    b.set_defaults(func=_batch)


def _run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pure_courses.report import print_card
    from pure_courses.rider import load_profile
    from pure_courses.runner import build_simulation, load_policy_spec, resolve_course
    from pure_courses.scoring import ScoreKeeper

    course = resolve_course(args.course)
    profile = load_profile(args.rider)
    sens = sensitivities_from(args)
    policy, options = load_policy_spec(args.policy)
    if policy == "keyboard":
        if not args.key_script:
            raise PureCoursesError("--policy keyboard needs --key-script FILE when run headless")
        options["key_script"] = args.key_script
    sim = build_simulation(course, profile, args.scheme, sens, args.seed, policy, options)
    keeper = ScoreKeeper.for_simulation(sim, {"policy": policy})
    sim.add_observer(keeper)
    sink = None
    if args.record:
        from pure_courses.rider.record import Recorder

        sim.add_observer(Recorder(args.record))
    if args.rerun:
        from pure_courses.telemetry import attach_rerun

        sink = attach_rerun(sim, args.rerun, name=f"{course.name} · {profile.name} · {args.scheme}")
    if args.snapshot:
        from pure_courses.view.render import snapshot_observer

        sim.add_observer(snapshot_observer(sim, args.snapshot))
    if sink is not None and hasattr(sink, "set_score_source"):
        sink.set_score_source(lambda: keeper.card.to_dict() if keeper.card else None)
    from pure_courses.view.options import attach_watchers

    attach_watchers(sim, args, card=lambda: keeper.card)
    sim.run()
    card = keeper.card
    if args.json == "-":  # the card as JSON on stdout; the readable one goes to stderr
        sys.stdout.write(json.dumps(card.to_dict(), indent=2) + "\n")
    elif args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(card.to_dict(), indent=2) + "\n")
    if not args.quiet:
        print_card(card, Console(stderr=args.json == "-"))
    return 0


_NETNS_FLAG = "PURE_COURSES_PRIVATE_NETNS"


def _private_netns_prefix() -> list[str] | None:
    """A command prefix that runs in a new network namespace with only loopback up, if this
    machine lets us make one (root, util-linux ``unshare`` and iproute2 ``ip``)."""
    import shutil
    import subprocess

    if not (shutil.which("unshare") and shutil.which("ip")):
        return None
    probe = subprocess.run(["unshare", "--net", "true"], capture_output=True)
    if probe.returncode != 0:
        return None
    return ["unshare", "--net", "sh", "-c", 'ip link set lo up && exec "$@"', "--"]


def _batch_in_private_netns(args: argparse.Namespace) -> int | None:
    """Ray's own servers (gcs_server, raylet) bind every interface even with the node address set
    to 127.0.0.1, so a local Ray instance runs the whole batch in a private network namespace,
    where loopback is the only interface. Returns the exit code, or None to run here."""
    import subprocess

    if args.executor != "ray" or args.address or os.environ.get(_NETNS_FLAG) == "1":
        return None
    prefix = _private_netns_prefix()
    if prefix is None:
        print(
            "warning: cannot make a private network namespace here (needs root and unshare); "
            "Ray's servers will listen on all interfaces",
            file=sys.stderr,
        )
        return None
    print(
        "ray: local instance in a private network namespace (listens on loopback only)",
        file=sys.stderr,
    )
    env = dict(os.environ, **{_NETNS_FLAG: "1"})
    proc = subprocess.Popen(
        [*prefix, sys.executable, "-m", "pure_courses.cli", *args.argv], env=env
    )
    try:
        return proc.wait()
    except KeyboardInterrupt:  # the child got the same Ctrl-C and saves what finished
        return proc.wait()


def _batch(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from pure_courses.batch import expand, load_batch_spec, run_batch, spec_from_options
    from pure_courses.report import write_summary

    if args.jobs is not None and args.jobs < 1:
        raise PureCoursesError(f"--jobs: expected a whole number >= 1, got {args.jobs}")
    code = _batch_in_private_netns(args)
    if code is not None:
        return code
    if args.spec:
        if args.courses or args.riders or args.schemes or args.sweep:
            raise PureCoursesError(
                "give either SPEC.yaml or --courses/--riders/--schemes/--sweep, not both"
            )
        spec = load_batch_spec(args.spec)
    else:
        schemes = [s.strip() for s in args.schemes.split(",")] if args.schemes else None
        spec = spec_from_options(
            args.courses, args.riders, schemes, args.sweep, args.seeds, args.policy
        )
    if args.resume and not args.out:
        raise PureCoursesError("--resume needs --out DIR (the batch to continue)")
    out = Path(args.out or f"results/batch-{time.strftime('%Y%m%d-%H%M%S')}")
    console = Console(stderr=True)
    total = len(expand(spec))
    jobs = args.jobs or os.cpu_count() or 1
    console.print(f"batch: {total} runs, {jobs} {args.executor} worker(s) -> {out}")
    progress = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("failures {task.fields[failed]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=console,
        disable=args.no_progress or not console.is_terminal,
    )
    state = {"failed": 0}
    with progress:
        task = progress.add_task("runs", total=None, failed=0)

        def on_row(row, done, todo):
            state["failed"] += row.get("status") == "error"
            progress.update(task, total=todo, completed=done, failed=state["failed"])
            if not progress.live.is_started and (done % max(1, todo // 10) == 0 or done == todo):
                console.print(f"  {done}/{todo} runs, {state['failed']} failed")

        outcome = run_batch(
            spec,
            out,
            jobs=jobs,
            resume=args.resume,
            executor=args.executor,
            address=args.address,
            rerun_dir=None if args.rerun_dir is None else str(args.rerun_dir),
            on_row=on_row,
        )
    stdout = Console(file=sys.stdout, width=160)
    png = write_summary(outcome.rows, out, f"batch summary ({out})", stdout)["png"]
    rate = 60.0 * outcome.ran / outcome.wall_s if outcome.wall_s > 0 else 0.0
    console.print(
        f"{outcome.ran} run(s) in {outcome.wall_s:.1f} s ({rate:.0f}/min), {outcome.skipped} already done,"
        f" {outcome.failed} failed; results: {out / 'results.csv'}, {out / 'results.parquet'}, {png}"
    )
    if outcome.interrupted:
        console.print(f"interrupted: finished runs are saved; continue with --out {out} --resume")
        return 130
    return 1 if outcome.failed else 0
