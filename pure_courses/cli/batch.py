"""The ``batch`` subcommand's handler (its options are declared with ``run``'s in
:mod:`pure_courses.cli.runs`): the batch in its own session, progress, the summary."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from pure_courses.errors import PureCoursesError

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
    t0 = time.perf_counter()
    try:
        outcome = _run_with_progress(progress, state, console, spec, out, jobs, args, max_runs)
    except KeyboardInterrupt:  # a Ctrl-C once the runs had ended (the runs catch their own)
        outcome = None
    late = False
    for attempt in range(3):  # a Ctrl-C while the summary is written: write it again
        try:
            if outcome is None:
                outcome = _outcome_on_disk(out, time.perf_counter() - t0)
            late = _write_summary(outcome, out, console, bool(args.cohort)) or late
            break
        except KeyboardInterrupt:
            late = True
            if attempt == 2:
                raise
    if late or outcome.interrupted:
        console.print(
            f"interrupted: finished runs are saved; continue with --out {printable(out)} --resume",
            markup=False,
            soft_wrap=True,  # one line a script can read, whatever the width
        )
        return 130
    return 1 if outcome.failed else 0


def _outcome_on_disk(out: Path, wall_s: float):
    """The batch as its results file holds it, marked interrupted (the runs ended, then a signal
    came before the summary)."""
    from pure_courses.batch.executors import BatchOutcome
    from pure_courses.batch.store import COLUMNS, _check_row
    from pure_courses.journal import read_journal

    path = out / "results.csv"
    rows = list(read_journal(path, COLUMNS, _check_row)[0].values()) if path.exists() else []
    failed = sum(r.get("status") == "error" for r in rows)
    return BatchOutcome(rows, len(rows), 0, failed, True, wall_s, out)


def _run_with_progress(progress, state, console, spec, out, jobs, args, max_runs):
    """``run_batch`` under the progress bar; returns its outcome."""
    from pure_courses.batch import run_batch

    with progress:
        task = progress.add_task("runs", total=None, failed=0)

        def on_row(row, done, todo):
            state["failed"] += row.get("status") == "error"
            progress.update(task, total=todo, completed=done, failed=state["failed"])
            if not progress.live.is_started and (done % max(1, todo // 10) == 0 or done == todo):
                console.print(f"  {done}/{todo} runs, {state['failed']} failed")

        return run_batch(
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
            png = write_summary(outcome.rows, out, title, Console(file=sys.stdout))["png"]
            if cohort:
                from pure_courses.cohort import group_table
                from pure_courses.report import print_wide

                groups = group_table(outcome.rows)
                print_wide(Console(file=sys.stdout), groups)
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
        f"already done, {outcome.failed} failed\nin {printable(out)}: results.csv/.parquet, "
        f"summary.txt/.md (every column), {printable(Path(png).name)}",
        markup=False,
        soft_wrap=True,
    )
    return late.hit
