"""Running a batch: one run → one result row (:func:`execute`), in local worker processes or on
a Ray cluster, appended to the results store as each finishes (:func:`run_batch`)."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pure_courses.batch.spec import MAX_JOBS, MAX_RUNS, BatchSpec, check_size, expand, preflight
from pure_courses.batch.store import COLUMNS, ResultsStore
from pure_courses.errors import PureCoursesError
from pure_courses.outputs import printable
from pure_courses.runner import SENSITIVITY_KEYS, RunSpec, run_once


def execute(run: RunSpec, rerun_dir: str | None = None) -> dict[str, Any]:
    """Run one spec and return its result row; never raises (errors become rows)."""
    row = _identity_row(run)
    try:
        setup = None
        if rerun_dir:
            from pure_courses.telemetry.cli import batch_rerun_path, rerun_setup

            setup = rerun_setup(str(batch_rerun_path(rerun_dir, run.key)), name=run.key)
        card = run_once(run, setup=setup)
    except Exception as exc:  # a failing run is a row, the batch goes on
        msg = " ".join(str(exc).split()) or type(exc).__name__
        row.update(status="error", error=f"{type(exc).__name__}: {msg}"[:500])
        if not isinstance(exc, PureCoursesError):
            row["error"] += " | " + " ".join(traceback.format_exc().split()[-12:])[:300]
        return row
    sens = card.run.get("sensitivities", {})
    from pure_courses.body import load_profile

    rider = load_profile(run.rider)
    row.update(group=rider.group, experience=rider.experience)
    row.update(
        status="ok",
        completed=card.completed,
        run_status=card.status,
        reason=card.reason,
        time_s=card.time_s,
        score=card.score,
        infractions=len(card.infractions),
        **{k: sens.get(k, "") for k in SENSITIVITY_KEYS},
        **card.counts(),
        **{k: v for k, v in card.metrics.items() if k in COLUMNS and k != "time_s"},
    )
    row.update({k: ("" if v is None else v) for k, v in row.items() if v is None})
    return row


def _worker_init() -> None:
    """A pool worker: Ctrl-C is the parent's to handle, SIGTERM ends it quietly (the parent's
    SIGTERM handler is not inherited), and it ends when the parent dies (no orphans)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent()


def _die_with_parent() -> None:
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # not Linux: the pool's own clean-up still applies
        pass


_TASKS_PER_WORKER = 50  # a fresh process now and then bounds what a long batch can leak


def _worker_main(conn, rerun_dir: str | None) -> None:
    """A worker process: run the specs the parent sends until it sends None or goes away."""
    _worker_init()
    try:
        while (run := conn.recv()) is not None:
            conn.send(execute(run, rerun_dir))
    except (EOFError, OSError):  # the parent is gone: nobody to report to
        pass
    finally:
        os._exit(0)


class _Worker:
    def __init__(self, ctx, rerun_dir: str | None):
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child, rerun_dir), daemon=True)
        self.proc.start()
        child.close()
        self.run: RunSpec | None = None
        self.tasks = 0

    def stop(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join()
        self.conn.close()


def _identity_row(run: RunSpec) -> dict[str, Any]:
    """A results row with only the run's identity filled in."""
    row: dict[str, Any] = dict.fromkeys(COLUMNS, "")
    row.update(
        key=run.key,
        course=Path(run.course).stem,
        rider=Path(run.rider).stem,
        scheme=run.scheme,
        seed=run.seed,
    )
    return row


def _died_row(run: RunSpec, code: int | None) -> dict[str, Any]:
    row = _identity_row(run)
    row.update(status="error", error=f"WorkerDied: the process running it ended with code {code}")
    return row


def _local(runs: list[RunSpec], jobs: int, rerun_dir: str | None) -> Iterator[dict[str, Any]]:
    """Run specs in ``jobs`` forked processes, each with its own pipe (no lock shared between
    processes, so a worker killed at any moment cannot stall the others or the clean-up)."""
    from collections import deque
    from multiprocessing.connection import wait

    jobs = min(jobs, len(runs))
    if jobs <= 1:
        for run in runs:
            yield execute(run, rerun_dir)
        return
    if rerun_dir:  # import rerun and its first use once here, not in every forked worker
        from pure_courses.telemetry.rerun import warm_up

        warm_up()
    ctx = mp.get_context("fork")
    queue = deque(runs)
    workers: list[_Worker] = []
    try:
        workers = [_Worker(ctx, rerun_dir) for _ in range(jobs)]
        while queue or any(w.run is not None for w in workers):
            for w in workers:
                if w.run is None and queue:
                    w.run = queue.popleft()
                    w.conn.send(w.run)
            busy = [w for w in workers if w.run is not None]
            ready = set(wait([w.conn for w in busy] + [w.proc.sentinel for w in busy]))
            for i, w in enumerate(workers):
                if w.run is None or not ({w.conn, w.proc.sentinel} & ready):
                    continue
                try:
                    row = w.conn.recv()
                except (EOFError, OSError):
                    w.proc.join()
                    code = w.proc.exitcode
                    if code in (-signal.SIGTERM, -signal.SIGINT):  # the batch is being stopped
                        raise KeyboardInterrupt from None
                    row = _died_row(w.run, code)
                    w.tasks = _TASKS_PER_WORKER
                w.run = None
                w.tasks += 1
                if w.tasks >= _TASKS_PER_WORKER:
                    w.stop()
                    workers[i] = _Worker(ctx, rerun_dir)
                yield row
    finally:
        for w in workers:
            w.stop()


def _ray(
    runs: list[RunSpec], jobs: int, rerun_dir: str | None, address: str | None
) -> Iterator[dict[str, Any]]:
    try:
        import ray
    except ImportError:
        raise PureCoursesError(
            "--executor ray needs Ray: pip install 'pure-courses[distributed]' (or use --executor local)"
        ) from None
    started = False
    if not runs:
        return
    if not ray.is_initialized():
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        if address:
            ray.init(address=address, log_to_driver=False)
        else:  # a private local instance (the CLI runs it in a private network namespace)
            ray.init(
                num_cpus=jobs,
                include_dashboard=False,
                log_to_driver=False,
                _node_ip_address="127.0.0.1",
            )
        started = True
        _terminate_as_interrupt()  # ray.init makes SIGTERM a sys.exit of the driver
    try:
        remote = ray.remote(execute)
        pending = [remote.remote(run, rerun_dir) for run in runs]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        if started:
            with _signals_deferred():
                ray.shutdown()


def _raise_interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def _terminate_as_interrupt() -> None:
    """SIGTERM stops a batch the way Ctrl-C does: finished runs saved, workers stopped."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _raise_interrupt)


class _signals_deferred:
    """Hold SIGINT and SIGTERM while saving or shutting down; ``hit`` says if one came."""

    def __enter__(self):
        self.hit = False
        self._old = {}
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._note)
        return self

    def _note(self, signum, frame) -> None:
        self.hit = True

    def __exit__(self, *exc) -> None:
        for sig, handler in self._old.items():
            signal.signal(sig, handler)


@dataclass
class BatchOutcome:
    rows: list[dict[str, str]]
    ran: int
    skipped: int
    failed: int
    interrupted: bool
    wall_s: float
    out_dir: Path


def run_batch(
    spec: BatchSpec,
    out_dir: str | Path,
    jobs: int | None = None,
    resume: bool = False,
    executor: str = "local",
    address: str | None = None,
    rerun_dir: str | None = None,
    on_row: Callable[[dict[str, Any], int, int], None] | None = None,
    max_runs: int = MAX_RUNS,
    warn: Callable[[str], None] | None = None,
) -> BatchOutcome:
    """Run every run of ``spec`` not already done in ``out_dir``; rows are stored as they finish.

    ``on_row(row, done, total)`` is called after each stored row (the CLI's progress bar);
    ``warn(line)`` receives the report of a repaired results file. The size cap, the riders and
    the policy are checked before anything runs. A KeyboardInterrupt (or SIGTERM) stops the
    workers, keeps what finished and returns ``interrupted=True``. A results file that cannot
    be written (a full disk) stops the batch with one line; every row written before is kept.
    """
    jobs = jobs or os.cpu_count() or 1
    if not 1 <= jobs <= MAX_JOBS:
        raise PureCoursesError(f"--jobs: expected 1 to {MAX_JOBS}, got {jobs}")
    if executor not in ("local", "ray"):
        raise PureCoursesError(f"--executor: unknown executor {executor!r}; valid: local, ray")
    check_size(spec, max_runs)
    preflight(spec)
    runs = expand(spec)
    store = ResultsStore(out_dir, resume=resume, warn=warn)
    done = store.done_keys
    todo = [r for r in runs if r.key not in done]
    t0 = time.perf_counter()
    failed = 0
    interrupted = False
    write_error: OSError | None = None
    old_term = signal.getsignal(signal.SIGTERM)
    _terminate_as_interrupt()
    source = (_local if executor == "local" else _ray)(
        todo, jobs, rerun_dir, *((address,) if executor == "ray" else ())
    )
    count = 0
    try:
        try:
            for row in source:
                with _signals_deferred() as late:  # a row is written whole or not at all
                    try:
                        store.append(row)
                    except OSError as err:
                        write_error = err
                        break
                count += 1
                failed += row.get("status") == "error"
                if late.hit:
                    raise KeyboardInterrupt
                if on_row is not None:
                    on_row(row, count, len(todo))
        except KeyboardInterrupt:
            interrupted = True
        with _signals_deferred() as late:
            source.close()
            try:
                store.close()
            except OSError as err:
                write_error = write_error or err
        interrupted = interrupted or late.hit
    finally:
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGTERM, old_term)
    if write_error is not None:
        raise PureCoursesError(
            f"{printable(store.csv_path)}: cannot write ({write_error.strerror or write_error}); "
            f"the batch stopped; the {len(store.done_keys)} finished run(s) written are kept; "
            f"free space and continue with --out {printable(out_dir)} --resume"
        )
    return BatchOutcome(
        rows=store.rows,
        ran=count,
        skipped=len(runs) - len(todo),
        failed=failed,
        interrupted=interrupted,
        wall_s=time.perf_counter() - t0,
        out_dir=Path(out_dir),
    )
