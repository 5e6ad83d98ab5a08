"""Batch specs: a YAML file or CLI options → :class:`BatchSpec` → runs (:func:`expand`), with
the size limits checked before anything runs."""

from __future__ import annotations

import glob
import hashlib
import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pure_courses.control.schemes import SchemeError, run_sensitivities
from pure_courses.errors import ConfigError, PureCoursesError
from pure_courses.outputs import printable
from pure_courses.paths import courses_dir
from pure_courses.runner import SENSITIVITY_KEYS, RunSpec, course_path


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
    from pure_courses.body import load_profile
    from pure_courses.policies import make_policy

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
    courses: tuple[str, ...] = ()
    for i, pattern in enumerate(spec.courses):
        try:
            courses += _expand_courses([_relative_to(base, pattern)], doc.source, where="")
        except PureCoursesError as err:
            line = doc.line_of(f"courses[{i}]")
            message = str(err).removeprefix(": ") + (f" (line {line})" if line else "")
            raise ConfigError(doc.source, f"courses[{i}]", message) from None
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
