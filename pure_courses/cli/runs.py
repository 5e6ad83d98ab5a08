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
  pure-courses batch spec.yaml --dry-run                          how many runs; check only

Results: DIR/results.csv (one row per run, appended as each finishes; its last column crc32
lets --resume repair a row cut by a crash), DIR/results.parquet, DIR/summary.txt,
DIR/summary.md and DIR/scores.png. The spec format is in README.md ("Batch scoring").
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
        "--seed", type=_seed, default=0, help="seed of sensor and rider noise (default: 0)"
    )


def _seed(text: str) -> int:
    """A seed that fits the simulation's 64-bit integer (larger ones overflowed)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text[:40]!r}") from None
    if not -(2**63) <= value < 2**63:
        raise argparse.ArgumentTypeError(f"must be between {-(2**63)} and {2**63 - 1}")
    return value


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

        sim.add_observer(snapshot_observer(sim, args.snapshot))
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
    if sink is not None:
        sink.close(card)  # the card goes into the recording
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


def _batch_in_own_session(args: argparse.Namespace) -> int | None:
    """A local Ray instance runs the whole batch in a child process of its own session, where a
    terminal's Ctrl-C does not reach Ray's servers; this process forwards SIGINT and SIGTERM to
    it and, once it ends, kills whatever is left in its process group (Ray's agents ignore
    SIGTERM and would outlive it). Ray's servers (gcs_server, raylet) bind every interface even
    with the node address set to 127.0.0.1, so the child also gets a private network namespace,
    where loopback is the only interface, when the machine allows one. Returns the exit code, or
    None to run here."""
    import signal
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
        prefix = []
    else:
        print(
            "ray: local instance in a private network namespace (listens on loopback only)",
            file=sys.stderr,
        )
    env = dict(os.environ, **{_NETNS_FLAG: "1"})
    proc = subprocess.Popen(
        [*prefix, sys.executable, "-m", "pure_courses.cli", *args.argv],
        env=env,
        start_new_session=True,
    )
    signals = {"n": 0}

    def forward(signum, frame):
        signals["n"] += 1
        if signals["n"] >= 3:  # a third Ctrl-C: stop everything now
            _kill_group(proc.pid)
        else:
            proc.send_signal(signal.SIGINT)

    old = {sig: signal.signal(sig, forward) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        code = proc.wait()
    finally:
        _kill_group(proc.pid)
        for sig, handler in old.items():
            signal.signal(sig, handler)
    if code < 0:
        print(f"batch: stopped by signal {-code}", file=sys.stderr)
        return 128 - code
    return code


def _kill_group(pgid: int) -> None:
    import signal

    try:
        os.killpg(pgid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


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

    from pure_courses.batch import (
        MAX_JOBS,
        MAX_RUNS,
        check_size,
        load_batch_spec,
        preflight,
        run_batch,
        spec_from_options,
    )
    from pure_courses.outputs import OutputPath, check_dir, check_outputs, printable

    if args.jobs is not None and not 1 <= args.jobs <= MAX_JOBS:
        raise PureCoursesError(
            f"--jobs: expected a whole number from 1 to {MAX_JOBS}, got {args.jobs}"
        )
    max_runs = MAX_RUNS if args.max_runs is None else args.max_runs
    if args.spec:
        if args.courses or args.riders or args.schemes or args.sweep or args.generate:
            raise PureCoursesError(
                "give either SPEC.yaml or --courses/--generate/--riders/--schemes/--sweep, not both"
            )
        spec = load_batch_spec(args.spec)
    else:
        schemes = None if args.schemes is None else [s.strip() for s in args.schemes.split(",")]
        spec = spec_from_options(
            args.courses,
            args.riders,
            schemes,
            args.sweep,
            args.seeds,
            args.policy,
            generate=args.generate,
            generated_dir=Path(args.out or "results") / "generated",
        )
    if args.resume and args.out is None:
        raise PureCoursesError("--resume needs --out DIR (the batch to continue)")
    if args.out is not None:
        check_dir("--out", args.out)  # an empty --out is refused, not taken as the default
    out = Path(
        args.out if args.out is not None else f"results/batch-{time.strftime('%Y%m%d-%H%M%S')}"
    )
    if args.cohort:
        spec = _cohort_spec(spec, args, out)
    total = check_size(spec, max_runs)
    preflight(spec, args.spec)
    outputs = [OutputPath("--out", out, directory=True)]
    if args.rerun_dir is not None:
        outputs.append(OutputPath("--rerun-dir", args.rerun_dir, directory=True))
    if not args.resume and (out / "results.csv").exists():
        raise PureCoursesError(
            f"{printable(out / 'results.csv')}: results already exist; use --resume to "
            "continue, or a new --out"
        )
    jobs = args.jobs or os.cpu_count() or 1
    if args.dry_run:
        for o in outputs:
            check_dir(o.option, o.path)
        print(
            f"batch: {total} runs, {jobs} {args.executor} worker(s) -> {printable(out)} (dry run)"
        )
        return 0
    check_outputs(outputs)
    if args.resume and (out / "results.csv").exists():  # a file that cannot resume: one line
        from pure_courses.batch.store import COLUMNS, _check_row
        from pure_courses.journal import read_journal

        read_journal(out / "results.csv", COLUMNS, _check_row)
    code = _batch_in_own_session(args)
    if code is not None:
        return code
    console = Console(stderr=True)
    console.print(
        f"batch: {total} runs, {jobs} {args.executor} worker(s) -> {printable(out)}",
        markup=False,
        soft_wrap=True,
    )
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
            max_runs=max_runs,
            warn=lambda line: console.print(f"warning: {line}", markup=False, soft_wrap=True),
        )
    interrupted = _write_summary(outcome, out, console, bool(args.cohort)) or outcome.interrupted
    if interrupted:
        console.print(
            f"interrupted: finished runs are saved; continue with --out {printable(out)} --resume",
            markup=False,
            soft_wrap=True,  # one line a script can read, whatever the width
        )
        return 130
    return 1 if outcome.failed else 0


def _cohort_spec(spec, args: argparse.Namespace, out: Path):
    """The spec with the cohorts' individuals as its riders, each written as a profile under
    ``OUT/cohort/`` (a dry run writes them to a temporary folder)."""
    import tempfile
    from dataclasses import replace

    from pure_courses.cohort import write_profiles
    from pure_courses.outputs import OutputPath, check_outputs

    if args.riders:
        raise PureCoursesError("--cohort: the cohort's individuals are the riders; drop --riders")
    if args.dry_run:
        where = Path(tempfile.mkdtemp(prefix="pure-courses-cohort-"))
    else:
        check_outputs([OutputPath("--out", out, directory=True)])
        where = out / "cohort"
    return replace(spec, riders=write_profiles(args.cohort, where))


def _write_summary(outcome, out: Path, console, cohort: bool = False) -> bool:
    """Print and save the summary table and the score plot, holding Ctrl-C and SIGTERM until
    both are written; returns whether one came meanwhile."""
    from rich.console import Console

    from pure_courses.batch.executors import _signals_deferred
    from pure_courses.outputs import printable
    from pure_courses.report import write_summary

    with _signals_deferred() as late:
        title = f"batch summary ({printable(out)})"
        try:
            png = write_summary(outcome.rows, out, title, Console(file=sys.stdout, width=160))[
                "png"
            ]
            if cohort:
                from pure_courses.cohort import group_table

                groups = group_table(outcome.rows)
                Console(file=sys.stdout, width=160).print(groups)
                with (out / "summary.txt").open("a") as fh:
                    Console(file=fh, width=160).print(groups)
        except OSError as err:
            raise PureCoursesError(
                f"{printable(out)}: cannot write the summary ({err.strerror or err}); the "
                "results (results.csv, results.parquet) are kept"
            ) from None
    rate = 60.0 * outcome.ran / outcome.wall_s if outcome.wall_s > 0 else 0.0
    console.print(
        f"{outcome.ran} run(s) in {outcome.wall_s:.1f} s ({rate:.0f}/min), {outcome.skipped} "
        f"already done, {outcome.failed} failed; results: {printable(out / 'results.csv')}, "
        f"{printable(out / 'results.parquet')}, {printable(png)}",
        markup=False,
        soft_wrap=True,
    )
    return late.hit
