"""The ``run`` and ``batch`` subcommands (argument parsing and printing only; the batch's handler
is :mod:`pure_courses.cli.batch`)."""

from __future__ import annotations

import argparse
import json
import sys

from pure_courses.cli.batch import BATCH_EPILOG, _batch
from pure_courses.cli.options import add_output_options, add_rider_options, sensitivities_from
from pure_courses.errors import PureCoursesError
from pure_courses.telemetry.cli import add_rerun_argument  # declares options; no rerun import
from pure_courses.view.options import add_video_options  # declares options; no pygame import

__all__ = ["add_parser", "run_interruptibly"]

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
    b.add_argument(
        "--generate",
        action="append",
        metavar="FAMILY:COUNT[:SEED]",
        help="add COUNT generated courses of FAMILY from SEED (default 0), written to "
        "OUT/generated/ (repeatable; see pure-courses generate --list)",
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
    b.add_argument(
        "--cohort",
        nargs="+",
        metavar="FILE",
        help="ride every individual of these cohort files (instead of --riders); the summary "
        "adds completion and infractions per group",
    )
    add_rerun_argument(b, directory=True)
    b.add_argument(
        "--max-runs",
        type=int,
        default=None,
        metavar="N",
        help="allow a batch of up to N runs (default: 10000; at most 1000000)",
    )
    b.add_argument(
        "--dry-run",
        action="store_true",
        help="check the spec, riders, policy and outputs, print the number of runs, run nothing",
    )
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    b.set_defaults(func=_batch)


def _run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pure_courses.body import load_profile
    from pure_courses.outputs import check_outputs, printable, run_outputs, write_text
    from pure_courses.report import print_card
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
    check_outputs(run_outputs(args))
    sim = build_simulation(course, profile, args.scheme, sens, args.seed, policy, options)
    keeper = ScoreKeeper.for_simulation(sim, {"policy": policy})
    sim.add_observer(keeper)
    sink = None
    if args.record:
        from pure_courses.recording.record import Recorder

        sim.add_observer(Recorder(args.record))
    rerun_error = None
    if args.rerun:
        from pure_courses.telemetry import attach_rerun

        try:
            sink = attach_rerun(
                sim, args.rerun, name=f"{course.name} · {profile.name} · {args.scheme}"
            )
        except PureCoursesError as err:  # no viewer: the run goes on, reported after its card
            rerun_error = err
    if args.snapshot:
        from pure_courses.view.snapshot import snapshot_observer

        sim.add_observer(snapshot_observer(sim, args.snapshot, card=lambda: keeper.card))
    from pure_courses.view.options import attach_watchers

    attach_watchers(sim, args, card=lambda: keeper.card)
    try:
        stopped_at = run_interruptibly(sim)
    except KeyboardInterrupt:  # a second Ctrl-C: nothing more is written
        unwritten = [o.option for o in run_outputs(args)]
        print(
            "run: interrupted twice; stopped at once"
            + (f", {', '.join(unwritten)} not written" if unwritten else ""),
            file=sys.stderr,
        )
        return 130
    except OSError as err:  # an output written during the run (a full disk): the card first
        if keeper.card is not None and not args.quiet:
            print_card(keeper.card, Console())
        named = ", ".join(f"{o.option} {o.path}" for o in run_outputs(args))
        what = err.filename or f"an output ({named})"
        raise PureCoursesError(
            f"run: cannot write {printable(what)}: {err.strerror or err}"
        ) from None
    card = keeper.card
    close_error = None
    if sink is not None:
        try:
            sink.close(card)  # the card goes into the recording
        except PureCoursesError as err:  # a viewer gone: the card is still printed and written
            close_error = err
    if not args.quiet:  # beside `--json -` the readable card goes to stderr
        print_card(card, Console(stderr=args.json == "-"))
    if args.json == "-":
        sys.stdout.write(json.dumps(card.to_dict(), indent=2) + "\n")
    elif args.json:
        write_text("--json", args.json, json.dumps(card.to_dict(), indent=2) + "\n")
    if stopped_at is not None:
        written = [o.option for o in run_outputs(args)]
        print(
            f"run: interrupted at t = {stopped_at:.2f} s; the score card covers the run to there"
            + (f" ({', '.join(written)} written)" if written else ""),
            file=sys.stderr,
        )
        return 130
    if rerun_error is not None:
        raise PureCoursesError(f"{rerun_error}; the run was not recorded")
    if close_error is not None:
        raise close_error
    return 0


def run_interruptibly(sim) -> float | None:
    """Run ``sim``; a Ctrl-C (or SIGTERM) ends it after the current step, as a stop on request,
    so its observers (score card, recording) finish. Returns the simulated time of that stop,
    or None when the run ended by itself. A second signal raises KeyboardInterrupt."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        sim.run()
        return None
    came: list[float] = []

    def stop(signum, frame):
        if came:
            raise KeyboardInterrupt
        came.append(sim.t)
        sim.request_stop()

    old = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        sim.run()
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
    return came[0] if came else None
