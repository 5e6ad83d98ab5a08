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

import csv
import glob
import hashlib
import itertools
import math
import multiprocessing as mp
import os
import signal
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pure_courses.control.schemes import SchemeError, run_sensitivities
from pure_courses.errors import ConfigError, PureCoursesError, read_text
from pure_courses.paths import courses_dir
from pure_courses.runner import SENSITIVITY_KEYS, RunSpec, course_path, run_once
from pure_courses.scoring import METRIC_UNITS, PENALISED

__all__ = [
    "COLUMNS",
    "BatchSpec",
    "ResultsStore",
    "derive_seed",
    "execute",
    "expand",
    "load_batch_spec",
    "parse_sweep",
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
)
_SPEC_KEYS = ("courses", "riders", "schemes", "seeds", "policy")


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
    digest = hashlib.sha256(f"{base_key}#{index}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


def parse_sweep(text: str, source: str = "--sweep") -> tuple[str, tuple[float, ...]]:
    """``nu_p=0:1:0.1`` (start:stop:step, inclusive) or ``nu=0.2,0.5,0.8`` -> (name, values)."""
    name, sep, rhs = text.partition("=")
    name = name.strip()
    if not sep or name not in SENSITIVITY_KEYS:
        raise PureCoursesError(
            f"{source}: {text!r}: expected NAME=start:stop:step or NAME=v1,v2 with NAME one of "
            f"{', '.join(SENSITIVITY_KEYS)}"
        )
    try:
        if ":" in rhs:
            start, stop, step = (float(v) for v in rhs.split(":"))
            if step <= 0 or stop < start:
                raise ValueError
            n = math.floor((stop - start) / step + 1e-9) + 1
            values = tuple(round(start + i * step, 10) for i in range(n))
        else:
            values = tuple(float(v) for v in rhs.split(","))
    except ValueError:
        raise PureCoursesError(
            f"{source}: {text!r}: values must be start:stop:step with step > 0, or a comma list"
        ) from None
    bad = [v for v in values if not 0.0 <= v <= 1.0]
    if bad:
        raise PureCoursesError(f"{source}: {name} values must be in [0, 1], got {bad[0]:g}")
    return name, values


def _expand_courses(patterns: Iterable[str], source: str) -> tuple[str, ...]:
    """Paths of the courses; ``source`` is the spec file or the option (``--courses``)."""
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


def _check_grid(scheme: str, grid: dict, source: str, key: str) -> dict[str, tuple[float, ...]]:
    try:
        takes = run_sensitivities(scheme)
    except SchemeError as err:
        raise ConfigError(source, key, str(err)) from None
    out = {}
    for name, values in (grid or {}).items():
        if name not in takes:
            valid = ", ".join(takes)
            raise ConfigError(
                source, f"{key}.{name}", f"{scheme} has no sensitivity {name!r} (it uses: {valid})"
            )
        vals = values if isinstance(values, list | tuple) else [values]
        for v in vals:
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 <= v <= 1.0:
                raise ConfigError(
                    source, f"{key}.{name}", f"values must be numbers in [0, 1], got {v!r}"
                )
        out[name] = tuple(float(v) for v in vals)
    return out


def _relative_to(base: Path, pattern: str) -> str:
    """A relative path or glob in a spec file means next to that file when it exists there."""
    if Path(pattern).is_absolute():
        return pattern
    candidate = base / pattern
    if candidate.exists() or glob.glob(str(candidate)):
        return str(candidate)
    return pattern


def load_batch_spec(path: str | Path) -> BatchSpec:
    """Read and validate a batch spec file (one-line errors naming the key)."""
    source = str(path)
    try:
        data = yaml.safe_load(read_text(path, "a batch spec"))
    except yaml.YAMLError as exc:
        raise ConfigError(source, "", f"invalid YAML: {' '.join(str(exc).split())}") from None
    if not isinstance(data, dict):
        raise ConfigError(source, "", "expected a mapping with courses, riders, schemes, seeds")
    import difflib

    for key in data:
        if key not in _SPEC_KEYS:
            near = difflib.get_close_matches(str(key), _SPEC_KEYS, n=1)
            hint = (
                f"; did you mean {near[0]!r}?" if near else f"; valid keys: {', '.join(_SPEC_KEYS)}"
            )
            raise ConfigError(source, str(key), f"unknown key{hint}")
    if "courses" not in data:
        raise ConfigError(
            source, "courses", "missing required key (a list of course files or globs)"
        )
    courses = data["courses"]
    if isinstance(courses, str):
        courses = [courses]
    base = Path(path).parent
    pats = [_relative_to(base, str(p)) for p in courses]
    riders = data.get("riders", ["nominal"])
    if isinstance(riders, str):
        riders = [riders]
    schemes_raw = data.get("schemes", {"hacs3": {}})
    if isinstance(schemes_raw, list):
        schemes_raw = {key_0: {} for key_0 in schemes_raw}
    if not isinstance(schemes_raw, dict):
        raise ConfigError(source, "schemes", "expected a mapping scheme -> {sensitivity: [values]}")
    schemes = {
        name: _check_grid(name, grid, source, f"schemes.{name}")
        for name, grid in schemes_raw.items()
    }
    seeds = data.get("seeds", 1)
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ConfigError(source, "seeds", f"expected a whole number >= 1, got {seeds!r}")
    pol = data.get("policy", "scripted")
    if isinstance(pol, str) and pol.endswith((".yaml", ".yml", ".json")):
        pol = _relative_to(base, pol)
    policy, options = _policy(pol, source)
    return BatchSpec(
        courses=_expand_courses(pats, source),
        riders=tuple(str(r) for r in riders),
        schemes=schemes,
        seeds=seeds,
        policy=policy,
        policy_options=options,
    )


def _policy(value: Any, source: str) -> tuple[str, tuple[tuple[str, Any], ...]]:
    """``policy: NAME``, ``policy: FILE.yaml`` or ``policy: {name: NAME, option: value...}``."""
    from pure_courses.runner import frozen, load_policy_spec

    if isinstance(value, str):
        name, options = load_policy_spec(value)
        return name, tuple(sorted(options.items()))
    if isinstance(value, dict) and isinstance(value.get("name"), str):
        return value["name"], tuple(sorted((k, frozen(v)) for k, v in value.items() if k != "name"))
    raise ConfigError(source, "policy", "expected a policy name or {name: NAME, options...}")


def spec_from_options(
    courses: list[str] | None,
    riders: list[str] | None,
    schemes: list[str] | None,
    sweeps: list[str] | None,
    seeds: int,
    policy: str = "scripted",
) -> BatchSpec:
    """A spec from CLI options; ``--sweep`` applies to every listed scheme that uses it."""
    policy_name, policy_options = _policy(policy, "--policy")
    grids = dict(parse_sweep(s) for s in (sweeps or []))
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
    pats = courses or [str(p) for p in sorted(courses_dir().glob("*.yaml"))]
    return BatchSpec(
        courses=_expand_courses(pats, "--courses"),
        riders=tuple(riders or ["nominal"]),
        schemes=out,
        seeds=seeds,
        policy=policy_name,
        policy_options=policy_options,
    )


def expand(spec: BatchSpec) -> list[RunSpec]:
    """Every run of the spec, in a stable order, each with its derived seed."""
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
    """``DIR/results.csv`` (appended per row, flushed) and ``DIR/results.parquet`` (rewritten)."""

    def __init__(self, out_dir: str | Path, resume: bool = False):
        self.dir = Path(out_dir)
        self.csv_path = self.dir / "results.csv"
        self.parquet_path = self.dir / "results.parquet"
        self.dir.mkdir(parents=True, exist_ok=True)
        if self.csv_path.exists() and not resume:
            raise PureCoursesError(
                f"{self.csv_path}: results already exist; use --resume to continue, or a new --out"
            )
        self.rows: list[dict[str, str]] = []
        if self.csv_path.exists():
            with self.csv_path.open(newline="") as fh:
                self.rows = [r for r in csv.DictReader(fh) if r.get("key")]
        new = not self.csv_path.exists()
        self._fh = self.csv_path.open("a", newline="")
        self._writer = csv.DictWriter(self._fh, fieldnames=COLUMNS, extrasaction="ignore")
        if new:
            self._writer.writeheader()
            self._fh.flush()
        self._last_parquet = 0.0

    @property
    def done_keys(self) -> set[str]:
        return {r["key"] for r in self.rows if r.get("status") == "ok"}

    def append(self, row: dict[str, Any]) -> None:
        self._writer.writerow(row)
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.rows.append({k: str(row.get(k, "")) for k in COLUMNS})
        if time.monotonic() - self._last_parquet > 1.0:
            self.write_parquet()

    def write_parquet(self) -> None:
        """Rewrite the Parquet file from the rows (typed columns), atomically."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table({c: _column(c, [r.get(c, "") for r in self.rows]) for c in COLUMNS})
        tmp = self.parquet_path.with_suffix(".parquet.tmp")
        pq.write_table(table, tmp)
        tmp.replace(self.parquet_path)
        self._last_parquet = time.monotonic()

    def close(self) -> None:
        self.write_parquet()
        self._fh.close()


def _column(name: str, values: list[str]):
    import pyarrow as pa

    if name in ("key", "course", "rider", "scheme", "status", "error", "reason", "run_status"):
        return pa.array([str(v) for v in values], pa.string())
    if name == "completed":
        return pa.array([None if v in ("", None) else str(v) == "True" for v in values], pa.bool_())
    if name in ("seed", "infractions", *INFRACTION_COLUMNS):
        return pa.array([None if v in ("", None) else int(v) for v in values], pa.int64())
    return pa.array([None if v in ("", None) else float(v) for v in values], pa.float64())


# ---------------------------------------------------------------------- executors
def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _execute_packed(args: tuple[RunSpec, str | None]) -> dict[str, Any]:
    return execute(*args)


def _local(runs: list[RunSpec], jobs: int, rerun_dir: str | None) -> Iterator[dict[str, Any]]:
    if jobs <= 1:
        for run in runs:
            yield execute(run, rerun_dir)
        return
    ctx = mp.get_context("fork")
    pool = ctx.Pool(jobs, initializer=_ignore_sigint, maxtasksperchild=50)
    try:
        yield from pool.imap_unordered(_execute_packed, [(r, rerun_dir) for r in runs], chunksize=1)
        pool.close()
    finally:
        pool.terminate()
        pool.join()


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
    try:
        remote = ray.remote(execute)
        pending = [remote.remote(run, rerun_dir) for run in runs]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        if started:
            ray.shutdown()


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
) -> BatchOutcome:
    """Run every run of ``spec`` not already done in ``out_dir``; rows are stored as they finish.

    ``on_row(row, done, total)`` is called after each stored row (the CLI's progress bar).
    A KeyboardInterrupt stops the workers, keeps what finished and returns ``interrupted=True``.
    """
    jobs = jobs or os.cpu_count() or 1
    store = ResultsStore(out_dir, resume=resume)
    runs = expand(spec)
    done = store.done_keys
    # Errors are retried on resume; drop their old rows so each key has one row.
    store.rows = [r for r in store.rows if r.get("status") == "ok"]
    todo = [r for r in runs if r.key not in done]
    if rerun_dir:
        Path(rerun_dir).mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    failed = 0
    interrupted = False
    if executor == "local":
        source = _local(todo, jobs, rerun_dir)
    elif executor == "ray":
        source = _ray(todo, jobs, rerun_dir, address)
    else:
        raise PureCoursesError(f"--executor: unknown executor {executor!r}; valid: local, ray")
    count = 0
    try:
        for row in source:
            store.append(row)
            count += 1
            failed += row.get("status") == "error"
            if on_row is not None:
                on_row(row, count, len(todo))
    except KeyboardInterrupt:
        interrupted = True
        if hasattr(source, "close"):
            source.close()
    finally:
        store.close()
    return BatchOutcome(
        rows=store.rows,
        ran=count,
        skipped=len(runs) - len(todo),
        failed=failed,
        interrupted=interrupted,
        wall_s=time.perf_counter() - t0,
        out_dir=Path(out_dir),
    )
