"""Headless batch scoring (SPEC.md §12): courses × riders × schemes × sensitivities × seeds.

A batch spec (YAML, or built from CLI options) expands to :class:`~pure_courses.runner.RunSpec`
runs. Each run is seeded from its own parameters (:func:`derive_seed`), so results do not depend
on the number of workers or their order. Runs execute in worker processes (local) or on a Ray
cluster; every finished run is appended at once to ``DIR/results.csv`` (the source of truth,
flushed per row) and ``DIR/results.parquet`` is rewritten from it (at most once a second while
running, and at the end or on interrupt), so an interrupted batch loses at most the runs in
flight and ``--resume`` skips the runs already in the CSV. A run that raises becomes a row with
``status = error`` and its message; the batch goes on.

Spec format::

    courses: [courses/*.yaml]            # paths, globs or shipped names
    riders: [nominal, mwcu-novice]       # profile names or paths
    schemes:
      hacs3: {nu_p: [0.2, 0.4, 0.6], nu_i: [0.0, 0.1]}
      hics1: {nu: [0.2, 0.5, 0.8]}
      baseline: {}
    seeds: 3
    policy: scripted
"""

from __future__ import annotations

import glob
import hashlib
import itertools
import math
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pure_courses.control.schemes import SchemeError, run_sensitivities
from pure_courses.errors import ConfigError, PureCoursesError
from pure_courses.outputs import printable
from pure_courses.paths import courses_dir
from pure_courses.runner import SENSITIVITY_KEYS, RunSpec, course_path, run_once
from pure_courses.scoring import METRIC_UNITS, PENALISED

__all__ = [
    "COLUMNS",
    "BatchSpec",
    "ResultsStore",
    "batch_size",
    "check_size",
    "derive_seed",
    "execute",
    "expand",
    "load_batch_spec",
    "parse_sweep",
    "preflight",
    "run_batch",
]

INFRACTION_COLUMNS = (*PENALISED, "fall", "timeout")
COLUMNS = (
    "key",
    "course",
    "rider",
    "scheme",
    "nu",
    "nu_p",
    "nu_i",
    "nu_z",
    "seed",
    "status",
    "error",
    "completed",
    "run_status",  # completed | fall | timeout | stopped | quit (status: the row's ok | error)
    "reason",
    "time_s",
    "score",
    "infractions",
    *INFRACTION_COLUMNS,
    *(m for m in METRIC_UNITS if m != "time_s"),
    "group",  # the rider's group and experience (a cohort's individuals: batch --cohort)
    "experience",
)


@dataclass(frozen=True)
class BatchSpec:
    """What to run. ``schemes`` maps a scheme name to a grid: sensitivity -> values."""

    courses: tuple[str, ...]
    riders: tuple[str, ...] = ("nominal",)
    schemes: dict[str, dict[str, tuple[float, ...]]] = field(default_factory=lambda: {"hacs3": {}})
    seeds: int = 1
    policy: str = "scripted"
    policy_options: tuple[tuple[str, Any], ...] = ()


def derive_seed(base_key: str, index: int) -> int:
    """A seed from a run's parameters: the same run gets the same seed in any batch."""
    # surrogateescape: a file name's undecodable bytes are part of its key (the same bytes for
    # every UTF-8 key, so seeds stay as they were)
    digest = hashlib.sha256(f"{base_key}#{index}".encode("utf-8", "surrogateescape")).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


MAX_RUNS = 10_000
"""Runs a batch may have unless ``--max-runs`` (``max_runs=``) raises the cap."""
MAX_RUNS_LIMIT = 1_000_000
"""The highest ``--max-runs``: the run list is held in memory (about 1 KB a run)."""
MAX_JOBS = 1024
"""The most worker processes ``--jobs`` asks for."""


def parse_sweep(
    text: str, source: str = "--sweep", max_values: int = MAX_RUNS_LIMIT
) -> tuple[str, tuple[float, ...]]:
    """``nu_p=0:1:0.1`` (start:stop:step, inclusive) or ``nu=0.2,0.5,0.8`` -> (name, values).

    The number of values is worked out before any is made: more than ``max_values`` is refused.
    """
    name, sep, rhs = text.partition("=")
    name = name.strip()
    shown = printable(text)
    if not sep or name not in SENSITIVITY_KEYS:
        raise PureCoursesError(
            f"{source}: {shown!r}: expected NAME=start:stop:step or NAME=v1,v2 with NAME one of "
            f"{', '.join(SENSITIVITY_KEYS)}"
        )
    hint = "values must be start:stop:step with step > 0, or a comma list"
    try:
        numbers = [float(v) for v in rhs.split(":" if ":" in rhs else ",")]
    except ValueError:
        raise PureCoursesError(f"{source}: {shown!r}: {hint}") from None
    if not all(math.isfinite(v) for v in numbers):
        raise PureCoursesError(f"{source}: {shown!r}: values must be finite numbers in [0, 1]")
    if ":" in rhs:
        if len(numbers) != 3 or numbers[2] <= 0 or numbers[1] < numbers[0]:
            raise PureCoursesError(f"{source}: {shown!r}: {hint}")
        start, stop, step = numbers
        steps = (stop - start) / step  # inf for a subnormal step
        if not steps < max_values:
            many = f"{math.floor(steps + 1e-9) + 1:,}" if steps < 1e12 else f"about {steps:.0e}"
            many = "too many" if math.isinf(steps) else many
            raise PureCoursesError(
                f"{source}: {shown!r} makes {many} values, more than the {max_values:,} runs a "
                "batch may have; use a larger step"
            )
        n = math.floor(steps + 1e-9) + 1
        values = tuple(round(start + i * step, 10) for i in range(n))
    else:
        values = tuple(numbers)
    bad = [v for v in values if not 0.0 <= v <= 1.0]
    if bad:
        raise PureCoursesError(f"{source}: {name} values must be in [0, 1], got {bad[0]:g}")
    if len(set(values)) != len(values):
        twice = next(v for v in values if values.count(v) > 1)
        raise PureCoursesError(
            f"{source}: {shown!r}: the value {twice!r} comes twice (a step below 1e-10 rounds "
            "values together); each run must differ"
        )
    return name, values


def batch_size(spec: BatchSpec) -> int:
    """The number of runs of ``spec``, counted without making them."""
    per_course = sum(math.prod(len(v) for v in grid.values()) for grid in spec.schemes.values())
    return len(spec.courses) * len(spec.riders) * per_course * spec.seeds


def check_size(spec: BatchSpec, max_runs: int = MAX_RUNS) -> int:
    """The batch's size, or one line when it is over ``max_runs`` (the ``--max-runs`` cap)."""
    if not 1 <= max_runs <= MAX_RUNS_LIMIT:
        raise PureCoursesError(f"--max-runs: expected 1 to {MAX_RUNS_LIMIT:,}, got {max_runs:,}")
    n = batch_size(spec)
    if n > max_runs:
        counts = (
            f"{len(spec.courses)} course(s) x {len(spec.riders)} rider(s) x "
            f"{n // max(1, len(spec.courses) * len(spec.riders) * spec.seeds):,} scheme "
            f"setting(s) x {spec.seeds:,} seed(s)"
        )
        hint = (
            f"give --max-runs {n} to run it anyway"
            if n <= MAX_RUNS_LIMIT
            else f"at most {MAX_RUNS_LIMIT:,} runs fit in one batch; split it"
        )
        raise PureCoursesError(
            f"batch: {n:,} runs ({counts}) is more than the cap of {max_runs:,}; {hint}"
        )
    return n


def preflight(spec: BatchSpec, spec_file: str | None = None) -> None:
    """Load every rider profile and build the policy once, so a bad rider or policy is one line
    before the batch starts rather than an error row per run."""
    from pure_courses.rider import load_profile, make_policy

    riders, policy = (
        (f"{spec_file}: riders", f"{spec_file}: policy")
        if spec_file
        else (
            "--riders",
            "--policy",
        )
    )
    for rider in spec.riders:
        try:
            load_profile(rider)
        except PureCoursesError as err:
            raise PureCoursesError(f"{riders}: {err}") from None
    try:
        make_policy(spec.policy, **dict(spec.policy_options))
    except PureCoursesError as err:
        raise PureCoursesError(f"{policy}: {err}") from None
    except (TypeError, ValueError) as err:
        raise PureCoursesError(f"{policy}: {spec.policy!r}: {err}") from None


def _expand_courses(
    patterns: Iterable[str], source: str, where: str | None = None
) -> tuple[str, ...]:
    """Paths of the courses; ``source`` is the spec file or the option (``--courses``)."""
    if where is None:
        where = source if source.startswith("--") else f"{source}: courses"
    out: list[str] = []
    for pat in patterns:
        if any(ch in pat for ch in "*?["):
            hits = sorted(glob.glob(pat))
            if not hits:
                raise PureCoursesError(f"{where}: {pat!r} matches no file")
            out.extend(hits)
        else:
            try:
                out.append(str(course_path(pat)))
            except PureCoursesError as err:
                raise PureCoursesError(f"{where}: {err}") from None
    return tuple(out)


def _relative_to(base: Path, pattern: str) -> str:
    """A relative path or glob in a spec file means next to that file when it exists there."""
    if Path(pattern).is_absolute():
        return pattern
    candidate = base / pattern
    if candidate.exists() or glob.glob(str(candidate)):
        return str(candidate)
    return pattern


def load_batch_spec(path: str | Path) -> BatchSpec:
    """Read and validate a batch spec file (:class:`pure_courses.config.batch.BatchFile`).

    Raises
    ------
    ConfigError
        One line ``FILE: key.path: message (line N)``.
    """
    from pure_courses.config.base import validate
    from pure_courses.config.batch import BatchFile
    from pure_courses.config.kinds import read_document, require_content

    doc = read_document(path, "a batch spec")
    require_content(doc, "a batch spec needs at least courses")
    spec = validate(BatchFile, doc)
    base = Path(path).parent
    for i, pattern in enumerate(spec.courses):
        try:
            _expand_courses([_relative_to(base, pattern)], doc.source, where="")
        except PureCoursesError as err:
            line = doc.line_of(f"courses[{i}]")
            message = str(err).removeprefix(": ") + (f" (line {line})" if line else "")
            raise ConfigError(doc.source, f"courses[{i}]", message) from None
    courses = _expand_courses([_relative_to(base, p) for p in spec.courses], doc.source)
    pol = spec.policy
    if isinstance(pol, str) and pol.endswith((".yaml", ".yml", ".json")):
        pol = _relative_to(base, pol)
    policy, options = _policy(pol, doc.source, doc.lines)
    return BatchSpec(
        courses=courses,
        riders=spec.riders,
        schemes={k: dict(v) for k, v in spec.schemes.items()},
        seeds=spec.seeds,
        policy=policy,
        policy_options=options,
    )


def _policy(
    value: Any, source: str, lines: dict[str, int] | None = None
) -> tuple[str, tuple[tuple[str, Any], ...]]:
    """``policy: NAME``, ``policy: FILE.yaml`` or ``policy: {name: NAME, option: value...}``."""
    from pure_courses.config.policy import policy_options
    from pure_courses.runner import frozen, load_policy_spec

    if isinstance(value, str):
        name, options = load_policy_spec(value)
    else:
        name, options = policy_options(value, source, lines, prefix="policy")
    return name, tuple(sorted((k, frozen(v)) for k, v in options.items()))


def spec_from_options(
    courses: list[str] | None,
    riders: list[str] | None,
    schemes: list[str] | None,
    sweeps: list[str] | None,
    seeds: int,
    policy: str = "scripted",
    generate: list[str] | None = None,
    generated_dir: str | Path = "results/generated",
) -> BatchSpec:
    """A spec from CLI options; ``--sweep`` applies to every listed scheme that uses it.

    ``generate`` lists ``FAMILY:COUNT[:SEED]`` sets of generated courses (written into
    ``generated_dir``, so each run names a file that can be ridden again); with them and no
    ``courses``, only the generated ones run.
    """
    policy_name, policy_options = _policy(policy, "--policy")
    grids: dict[str, tuple[float, ...]] = {}
    for text in sweeps or []:
        name, values = parse_sweep(text)
        if name in grids:
            raise PureCoursesError(f"--sweep: {name} is swept twice; give one --sweep {name}=...")
        grids[name] = values
    names = schemes or ["hacs3"]
    out = {}
    takes = {}
    for name in names:
        try:
            takes[name] = run_sensitivities(name)
        except SchemeError as err:
            raise PureCoursesError(f"--schemes: {err}") from None
        out[name] = {k: v for k, v in grids.items() if k in takes[name]}
    unused = [k for k in grids if not any(k in t for t in takes.values())]
    if unused:
        raise PureCoursesError(f"--sweep: no listed scheme uses {unused[0]!r}")
    if seeds < 1:
        raise PureCoursesError(f"--seeds: expected a whole number >= 1, got {seeds}")
    generated: list[str] = []
    if generate:
        from pure_courses.course.generate import parse_generate_spec, write_generated

        for text in generate:
            family, count, first = parse_generate_spec(text)
            generated += [str(p) for p in write_generated(family, count, first, generated_dir)]
    pats = courses or ([] if generated else [str(p) for p in sorted(courses_dir().glob("*.yaml"))])
    return BatchSpec(
        courses=(_expand_courses(pats, "--courses") if pats else ()) + tuple(generated),
        riders=tuple(riders or ["nominal"]),
        schemes=out,
        seeds=seeds,
        policy=policy_name,
        policy_options=policy_options,
    )


def expand(spec: BatchSpec) -> list[RunSpec]:
    """Every run of the spec, in a stable order, each with its derived seed; two runs with one
    key (two course files of one name, a value listed twice) are refused."""
    runs = []
    for course in spec.courses:
        for rider in spec.riders:
            for scheme, grid in spec.schemes.items():
                names = sorted(grid)
                for values in itertools.product(*(grid[n] for n in names)):
                    sens = tuple(zip(names, values, strict=True))
                    base = RunSpec(course, rider, scheme, sens, 0, spec.policy).key
                    for i in range(spec.seeds):
                        seed = derive_seed(base, i)
                        runs.append(
                            RunSpec(
                                course, rider, scheme, sens, seed, spec.policy, spec.policy_options
                            )
                        )
    seen: dict[str, RunSpec] = {}
    for run in runs:
        other = seen.setdefault(run.key, run)
        if other is not run:
            what = (
                f"the courses {printable(other.course)} and {printable(run.course)} share a name"
                if other.course != run.course
                else f"the riders {printable(other.rider)} and {printable(run.rider)} share a name"
                if other.rider != run.rider
                else "a value is listed twice"
            )
            raise PureCoursesError(
                f"batch: two runs have the key {printable(run.key)!r} ({what}); each run needs "
                "its own key"
            )
    return runs


def execute(run: RunSpec, rerun_dir: str | None = None) -> dict[str, Any]:
    """Run one spec and return its result row; never raises (errors become rows)."""
    row: dict[str, Any] = dict.fromkeys(COLUMNS, "")
    row.update(
        key=run.key,
        course=Path(run.course).stem,
        rider=Path(run.rider).stem,
        scheme=run.scheme,
        seed=run.seed,
    )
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
    from pure_courses.rider import load_profile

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


class ResultsStore:
    """``DIR/results.csv`` (a :class:`~pure_courses.journal.Journal`: appended per row, fsynced,
    one row per run key) and ``DIR/results.parquet`` (rewritten from the same rows)."""

    def __init__(
        self, out_dir: str | Path, resume: bool = False, warn: Callable[[str], None] | None = None
    ):
        from pure_courses.journal import Journal

        self.dir = Path(out_dir)
        self.csv_path = self.dir / "results.csv"
        self.parquet_path = self.dir / "results.parquet"
        self.dir.mkdir(parents=True, exist_ok=True)
        if self.csv_path.exists() and not resume:
            raise PureCoursesError(
                f"{printable(self.csv_path)}: results already exist; use --resume to continue, "
                "or a new --out"
            )
        self.journal = Journal(self.csv_path, COLUMNS, check=_check_row, warn=warn)
        self._last_parquet = 0.0

    @property
    def rows(self) -> list[dict[str, str]]:
        """One row per run key, the latest attempt of each."""
        return list(self.journal.rows.values())

    @property
    def done_keys(self) -> set[str]:
        return {k for k, r in self.journal.rows.items() if r.get("status") == "ok"}

    def append(self, row: dict[str, Any]) -> None:
        self.journal.append(row)
        if time.monotonic() - self._last_parquet > 1.0:
            self.write_parquet()

    def write_parquet(self) -> None:
        """Rewrite the Parquet file from the rows (typed columns), atomically."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        rows = self.rows
        table = pa.table({c: _column(c, [r.get(c, "") for r in rows]) for c in COLUMNS})
        tmp = self.parquet_path.with_suffix(".parquet.tmp")
        try:
            pq.write_table(table, tmp)
            tmp.replace(self.parquet_path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        self._last_parquet = time.monotonic()

    def close(self) -> None:
        try:
            self.journal.close()
        finally:
            self.write_parquet()


_TEXT_COLUMNS = (
    "key",
    "course",
    "rider",
    "scheme",
    "status",
    "error",
    "reason",
    "run_status",
    "group",
    "experience",
)
_INT_COLUMNS = ("seed", "infractions", *INFRACTION_COLUMNS)


def _check_row(row: dict[str, str]) -> str | None:
    """Why a row read back from results.csv is not one this module wrote (None: it is)."""
    if row["status"] not in ("ok", "error"):
        return f"status {printable(row['status'])!r} is not ok or error"
    if row["completed"] not in ("", "True", "False"):
        return f"completed {printable(row['completed'])!r} is not True or False"
    for name in COLUMNS:
        value = row[name]
        if name in _TEXT_COLUMNS or name == "completed" or value == "":
            continue
        try:
            int(value) if name in _INT_COLUMNS else float(value)
        except ValueError:
            kind = "a whole number" if name in _INT_COLUMNS else "a number"
            return f"cell {name} {printable(value)!r} is not {kind}"
    key = row["key"]
    head = f"{row['course']}|{row['rider']}|{row['scheme']}|"
    if not (key.startswith(head) and key.endswith(f"|seed={row['seed']}")):
        return "its key disagrees with its course, rider, scheme or seed cells"
    return None


def _utf8(value: object) -> str:
    return str(value).encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


def _column(name: str, values: list[str]):
    import pyarrow as pa

    if name in _TEXT_COLUMNS:  # Arrow strings are UTF-8: a file name's stray byte shown as \xNN
        return pa.array([_utf8(v) for v in values], pa.string())
    if name == "completed":
        return pa.array([None if v in ("", None) else str(v) == "True" for v in values], pa.bool_())
    if name in _INT_COLUMNS:
        return pa.array([None if v in ("", None) else int(v) for v in values], pa.int64())
    return pa.array([None if v in ("", None) else float(v) for v in values], pa.float64())


# ---------------------------------------------------------------------- executors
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


def _died_row(run: RunSpec, code: int | None) -> dict[str, Any]:
    row = dict.fromkeys(COLUMNS, "")
    row.update(
        key=run.key,
        course=Path(run.course).stem,
        rider=Path(run.rider).stem,
        scheme=run.scheme,
        seed=run.seed,
        status="error",
        error=f"WorkerDied: the process running it ended with code {code}",
    )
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


class _CallableModule(type(sys.modules[__name__])):
    """``pure_courses.batch(...)`` is the API's :func:`pure_courses.api.batch` even once this
    module, which shares its name, has been imported (an import sets the package attribute)."""

    def __call__(self, *args: Any, **kwargs: Any):
        from pure_courses.api import batch

        return batch(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
