"""The Python API: score a run, a batch, load courses and riders, without the command line.

Everything here is what ``pure-courses run`` and ``pure-courses batch`` do, with the same keyword
names as their options (``--nu-p`` is ``nu_p=``, ``--key-script`` is ``key_script=``). Bad
arguments raise :class:`ArgumentError` (a :class:`~pure_courses.errors.PureCoursesError` and a
:class:`ValueError`) whose message starts with the argument's name.

Examples
--------
>>> import pure_courses
>>> card = pure_courses.run("braking", nu_p=0.6)
>>> card.completed, card.reason, card.course, card.sensitivities["nu_p"]
(True, 'stopped', 'braking', 0.6)
>>> card.to_dict()["rider"]
'nominal'
>>> pure_courses.load_course("turn-left-0.9").hallways[0].width
0.9
>>> pure_courses.load_profile("mwcu-novice").mass_kg
63.0
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import importlib.util
import json as _json
import os
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from pure_courses import scoring
from pure_courses.body.profile import RiderProfile
from pure_courses.course import Course, parse_course
from pure_courses.errors import ConfigError, PureCoursesError

__all__ = [
    "ArgumentError",
    "ScoreCard",
    "batch",
    "generate",
    "load_course",
    "load_profile",
    "run",
]

SENSITIVITY_KEYS = ("nu", "nu_p", "nu_i", "nu_z")


class ArgumentError(PureCoursesError, ValueError):
    """A bad argument of the Python API or the Gymnasium environment: ``NAME: message``."""

    def __init__(self, name: str, message: str):
        self.name = name
        super().__init__(f"{name}: {' '.join(str(message).split())}")


class ScoreCard(scoring.ScoreCard):
    """The score keeper's card with the run's identity as attributes too.

    Every key of ``to_dict()`` (the ``run --json`` file) is an attribute: ``completed``,
    ``reason``, ``time_s``, ``score``, ``terms``, ``infractions``, ``metrics`` and the run's
    ``course``, ``rider``, ``scheme``, ``sensitivities``, ``seed`` and ``policy``.
    """

    def __getattr__(self, name: str) -> Any:  # only for names the card itself does not have
        run = self._run_info() if name != "run" and not name.startswith("__") else {}
        if name in run:
            return run[name]
        raise AttributeError(f"{type(self).__name__!r} has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        return sorted({*super().__dir__(), *self._run_info()})

    def _run_info(self) -> dict[str, Any]:
        try:
            run = object.__getattribute__(self, "run")  # unset while unpickling
        except AttributeError:
            return {}
        return run if isinstance(run, dict) else {}

    @classmethod
    def of(cls, card: scoring.ScoreCard) -> ScoreCard:
        """The same card as this class (fields copied, whatever fields the card has)."""
        if isinstance(card, cls):
            return card
        init, other = _field_names(type(card))
        out = cls(**{name: getattr(card, name) for name in init})
        for name in other:
            setattr(out, name, getattr(card, name))
        return out


@functools.cache
def _field_names(kind: type) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """A dataclass's field names: those ``__init__`` takes, and the others."""
    fields = dataclasses.fields(kind)
    return tuple(f.name for f in fields if f.init), tuple(f.name for f in fields if not f.init)


# ---------------------------------------------------------------------- loading
def load_course(course: str | os.PathLike | Course | Mapping[str, Any]) -> Course:
    """A :class:`~pure_courses.course.Course` from a shipped name (``"slalom"``), a YAML path,
    a course mapping (as a course file or a generator gives it) or a ``Course`` (returned as is).

    >>> load_course("slalom").name
    'slalom'
    >>> load_course("no-such-course")
    Traceback (most recent call last):
    ...
    pure_courses.api.ArgumentError: course: no-such-course: no such course file or shipped course; shipped: braking, ...
    """
    from pure_courses.runner import resolve_course

    if isinstance(course, Course):
        return course
    if isinstance(course, Mapping):
        return parse_course(dict(course), "<course mapping>")
    if not isinstance(course, str | os.PathLike):
        raise ArgumentError(
            "course", f"expected a name, a path, a mapping or a Course, got {type(course).__name__}"
        )
    try:
        return resolve_course(course)
    except PureCoursesError as err:
        raise ArgumentError("course", str(err)) from None


def load_profile(rider: str | os.PathLike | RiderProfile) -> RiderProfile:
    """A :class:`~pure_courses.body.RiderProfile` from a shipped name (``"mwcu-novice"``), a
    YAML path, or a profile (returned as is).

    >>> load_profile("nominal").name
    'nominal'
    """
    from pure_courses.body import load_profile as _load

    if isinstance(rider, RiderProfile):
        return rider
    if not isinstance(rider, str | os.PathLike):
        raise ArgumentError(
            "rider",
            f"expected a profile name, a path or a RiderProfile, got {type(rider).__name__}",
        )
    try:
        return _load(rider)
    except PureCoursesError as err:
        raise ArgumentError("rider", str(err)) from None


def generate(family: str, seed: int = 0, **params: Any) -> Course:
    """A generated course of ``family`` for ``seed`` (the course generator's families:
    ``pure_courses.course.generate.families()``), as a ``Course``."""
    gen = _generator()
    names = list(gen.families())
    if family not in names:
        raise ArgumentError(
            "family", f"unknown course family {family!r}; valid: {', '.join(names)}"
        )
    return load_course(gen.generate_course(family, int(seed), **params))


def _generator():
    """The course generator module, or a clear error when this install has none."""
    try:
        return importlib.import_module("pure_courses.course.generate")
    except ModuleNotFoundError as err:
        if err.name != "pure_courses.course.generate":
            raise
        raise ArgumentError(
            "family", "this install has no course generator (pure_courses.course.generate)"
        ) from None


def sensitivity_overrides(scheme: str, values: Mapping[str, Any]) -> dict[str, float]:
    """Checked sensitivities (names of the CLI's ``--nu*`` options, values in [0, 1]); the ones
    ``scheme`` does not use are dropped, as the CLI drops them."""
    from pure_courses.control.schemes import SchemeError, run_sensitivities

    for name, value in values.items():
        if name not in SENSITIVITY_KEYS:
            raise ArgumentError(
                name, f"unknown argument; sensitivities are {', '.join(SENSITIVITY_KEYS)}"
            )
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, int | float) or not 0 <= value <= 1:
            raise ArgumentError(name, f"expected a number in [0, 1], got {value!r}")
    try:
        takes = run_sensitivities(scheme)
    except SchemeError as err:
        raise ArgumentError("scheme", str(err)) from None
    return {k: float(v) for k, v in values.items() if k in takes and v is not None}


# ---------------------------------------------------------------------- one run
def run(
    course: str | os.PathLike | Course | Mapping[str, Any],
    rider: str | os.PathLike | RiderProfile = "nominal",
    scheme: str = "hacs3",
    seed: int = 0,
    policy: str = "scripted",
    *,
    key_script: str | os.PathLike | None = None,
    json: str | os.PathLike | None = None,
    record: str | os.PathLike | None = None,
    rerun: str | None = None,
    snapshot: Iterable[str] = (),
    **sensitivities: float,
) -> ScoreCard:
    """Ride ``course`` to its end and return the score card, as ``pure-courses run`` does.

    Parameters
    ----------
    course : str, path, Course or mapping
        A shipped course name, a course file, a course mapping or a ``Course``.
    rider : str, path or RiderProfile
        Rider profile (default ``nominal``).
    scheme : str
        ``baseline``, ``hics1``, ``hics2``, ``hacs1``, ``hacs2`` or ``hacs3``.
    seed : int
        Seed of sensor and rider noise (runs are deterministic for a seed).
    policy : str
        Rider policy: ``scripted`` (default), ``keyboard`` (with ``key_script``), or a policy
        file (YAML/JSON with its name and options), as ``--policy``.
    key_script, json, record, rerun, snapshot
        As ``--key-script``, ``--json OUT``, ``--record OUT``, ``--rerun TARGET`` and
        ``--snapshot t=SECONDS:PATH`` (a list).
    **sensitivities : float
        ``nu``, ``nu_p``, ``nu_i``, ``nu_z`` in [0, 1], overriding the profile's (those the
        scheme does not use are ignored).

    Returns
    -------
    ScoreCard
        With the ``--json`` fields as attributes and ``to_dict()``.

    Examples
    --------
    >>> card = run("braking", scheme="hacs3", seed=1)
    >>> card.reason, card.infractions
    ('stopped', [])
    >>> run("braking", nu_q=0.5)
    Traceback (most recent call last):
    ...
    pure_courses.api.ArgumentError: nu_q: unknown argument; sensitivities are nu, nu_p, nu_i, nu_z
    """
    from pure_courses.loop.sim import Simulation
    from pure_courses.policies import make_policy
    from pure_courses.runner import load_policy_spec

    sens = sensitivity_overrides(scheme, sensitivities)
    the_course = load_course(course)
    profile = load_profile(rider)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ArgumentError("seed", f"expected a whole number, got {seed!r}")
    try:
        name, options = load_policy_spec(str(policy))
    except ConfigError as err:
        if err.file != "--policy":  # a policy file's fault names the file and key
            raise
        raise ArgumentError("policy", err.message) from None
    if name == "keyboard":
        if key_script is None:
            raise ArgumentError("key_script", "policy 'keyboard' needs a key script file")
        options["key_script"] = str(key_script)
    try:
        rider_policy = make_policy(name, **options)
    except ConfigError:  # a policy or key script file's fault: it names the file and key
        raise
    except PureCoursesError as err:
        raise ArgumentError("policy", str(err)) from None
    except TypeError as err:  # options the policy does not take
        raise ArgumentError("policy", f"{name}: {err}") from None
    sim = Simulation(the_course, profile, rider_policy, scheme, sens, seed=seed)
    keeper = scoring.ScoreKeeper.for_simulation(sim, {"policy": name})
    sim.add_observer(keeper)
    if record is not None:
        from pure_courses.recording.record import Recorder

        sim.add_observer(Recorder(str(record)))
    sink = None
    if rerun is not None:
        from pure_courses.telemetry import attach_rerun

        sink = attach_rerun(sim, str(rerun), name=f"{the_course.name} · {profile.name} · {scheme}")
    snapshots = [snapshot] if isinstance(snapshot, str) else list(snapshot)
    if snapshots:
        from pure_courses.view.snapshot import snapshot_observer

        sim.add_observer(snapshot_observer(sim, snapshots, card=lambda: keeper.card))
    sim.run()
    if sink is not None:
        sink.close(keeper.card)  # the card goes into the recording
    card = ScoreCard.of(keeper.card)
    if json is not None:
        Path(json).parent.mkdir(parents=True, exist_ok=True)
        Path(json).write_text(_json.dumps(card.to_dict(), indent=2) + "\n")
    return card


# ---------------------------------------------------------------------- many runs
def batch(
    spec: str | os.PathLike | Mapping[str, Any] | Any = None,
    *,
    courses: Iterable[str] | str | None = None,
    riders: Iterable[str] | str | None = None,
    schemes: Iterable[str] | str | None = None,
    sweep: Iterable[str] | str | Mapping[str, Iterable[float]] | None = None,
    seeds: int = 1,
    policy: str = "scripted",
    jobs: int | None = None,
    out: str | os.PathLike | None = None,
    resume: bool = False,
    executor: str = "local",
    address: str | None = None,
    rerun_dir: str | os.PathLike | None = None,
    output: str = "auto",
):
    """Score many runs, as ``pure-courses batch``, and return the results table.

    Parameters
    ----------
    spec : path, mapping or BatchSpec, optional
        A batch spec file (README "Batch scoring"), the same as a mapping, or a
        :class:`~pure_courses.batch.BatchSpec`; else the keyword options below.
    courses, riders, schemes, sweep, seeds, policy
        As ``--courses``, ``--riders``, ``--schemes`` (a list or ``"a,b"``), ``--sweep``
        (``"nu_p=0:1:0.25"``, a list of them, or ``{"nu_p": [0.2, 0.6]}``), ``--seeds``,
        ``--policy``.
    jobs, out, resume, executor, address, rerun_dir
        As the CLI's (``rerun_dir``: ``--rerun-dir``, one recording per run). Without ``out`` the results go to a temporary directory that is removed
        after reading; with it, ``out/results.csv`` and ``out/results.parquet`` stay.
    output : {"auto", "pandas", "arrow"}
        ``auto``: a pandas DataFrame when pandas is installed, else a pyarrow Table.

    Returns
    -------
    pandas.DataFrame or pyarrow.Table
        One row per run, the columns of ``results.parquet`` (:data:`pure_courses.batch.COLUMNS`).

    Examples
    --------
    >>> table = batch(courses=["braking"], sweep={"nu_p": [0.4, 0.6]}, jobs=1, output="arrow")
    >>> table.num_rows, table.column("nu_p").to_pylist(), table.column("status").to_pylist()
    (2, [0.4, 0.6], ['ok', 'ok'])
    """
    _batch = importlib.import_module("pure_courses.batch")  # the module, not this function

    if output not in ("auto", "pandas", "arrow"):
        raise ArgumentError("output", f"expected 'auto', 'pandas' or 'arrow', got {output!r}")
    if executor not in ("local", "ray"):
        raise ArgumentError("executor", f"expected 'local' or 'ray', got {executor!r}")
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ArgumentError("jobs", f"expected a whole number >= 1, got {jobs!r}")
    the_spec = _batch_spec(spec, courses, riders, schemes, sweep, seeds, policy)
    if resume and out is None:
        raise ArgumentError("resume", "needs out= (the results directory to continue)")
    with tempfile.TemporaryDirectory(prefix="pure-courses-batch-") as tmp:
        target = Path(out) if out is not None else Path(tmp)
        result = _batch.run_batch(
            the_spec,
            target,
            jobs=jobs or os.cpu_count() or 1,
            resume=resume,
            executor=executor,
            address=address,
            rerun_dir=None if rerun_dir is None else str(rerun_dir),
        )
        import pyarrow.parquet as pq

        table = pq.read_table(result.out_dir / "results.parquet")
    if output == "arrow" or (output == "auto" and importlib.util.find_spec("pandas") is None):
        return table
    try:
        return table.to_pandas()
    except ImportError:
        raise ArgumentError("output", "'pandas' needs pandas: pip install pandas") from None


def _listed(value: Iterable[str] | str | None, name: str) -> list[str] | None:
    if value is None:
        return None
    if isinstance(value, str | os.PathLike):
        return [s.strip() for s in str(value).split(",") if s.strip()]
    try:
        return [str(v) for v in value]
    except TypeError:
        raise ArgumentError(name, f"expected a list of names, got {value!r}") from None


def _batch_spec(spec, courses, riders, schemes, sweep, seeds, policy):
    _batch = importlib.import_module("pure_courses.batch")  # the module, not this function

    if spec is not None:
        if any(v is not None for v in (courses, riders, schemes, sweep)):
            raise ArgumentError("spec", "give either a spec or courses/riders/schemes/sweep")
        if isinstance(spec, _batch.BatchSpec):
            return spec
        if isinstance(spec, Mapping):
            import yaml

            with tempfile.TemporaryDirectory() as tmp:  # the file path makes the errors name keys
                path = Path(tmp) / "spec.yaml"
                path.write_text(yaml.safe_dump(dict(spec)))
                return _batch.load_batch_spec(path)
        return _batch.load_batch_spec(spec)
    if isinstance(seeds, bool) or not isinstance(seeds, int):
        raise ArgumentError("seeds", f"expected a whole number >= 1, got {seeds!r}")
    if isinstance(sweep, Mapping):
        sweeps = [f"{k}={','.join(str(float(v)) for v in vals)}" for k, vals in sweep.items()]
    else:
        sweeps = _listed([sweep] if isinstance(sweep, str) else sweep, "sweep")
    try:
        return _batch.spec_from_options(
            _listed(courses, "courses"),
            _listed(riders, "riders"),
            _listed(schemes, "schemes"),
            sweeps,
            seeds,
            policy,
        )
    except PureCoursesError as err:
        text = str(err)
        if text.startswith("--"):
            name, _, rest = text[2:].partition(":")
            raise ArgumentError(name.replace("-", "_"), rest) from None
        raise
