"""Recording a run's rider targets, with everything needed to reproduce it (SPEC.md §6.3).

A :class:`Recorder` is a simulation observer. It keeps every policy decision — the desired
``(lean_f, lean_l, twist)`` [rad] with the index of the control step it was taken at — and, from
the simulation, the course file's text, the rider profile's text (or its YAML mapping), the
scheme and its sensitivities, the seed, the loop configuration and the package version. It writes
one JSON file (gzip-compressed when the name ends in ``.gz``); floats are written with Python's
shortest round-trip repr, so the targets come back bit for bit.

:func:`load_recording` reads such a file back (one-line errors for bad files) and
:func:`simulation_from_recording` rebuilds the run with the ``replay`` policy
(:class:`~pure_courses.rider.replay.ReplayPolicy`): the same course, profile, scheme, seed and
version reproduce its frames exactly.

File layout (format version 1)::

    {"format": "pure-courses-recording", "format_version": 1, "package_version": "0.1.0",
     "course": {"source": "courses/slalom.yaml", "text": "name: slalom ..."},
     "profile": {"source": "rider_models/nominal.yaml", "text": "name: nominal ..."},
     "scheme": "hacs3", "sensitivities": {"nu_p": 0.6, "nu_i": 0.1, "nu_z": 0.9},
     "seed": 0, "sim_config": {...}, "policy": "scripted", "rider_every": 2,
     "targets": {"step": [0, 2, ...], "lean_f": [...], "lean_l": [...], "twist": [...]},
     "result": {"reason": "goal", "t": 19.05, "steps": 3810, "x": 2.0, "y": 13.7}}

``course``/``profile`` carry ``"data"`` (the YAML mapping) instead of ``"text"`` when the object
was not read from a file. Live changes of the sensitivities during a run (practice mode's +/-)
are recorded with the step before which they took effect, and replayed at the same step; so are
live switches of the scheme (practice mode's C), ``"scheme_changes": [[step, "hacs2", [I_f,
I_l]], ...]`` with the integral of ``tau_tilde`` [s] each plane's new scheme started from, and the
sensitivities it took at that step in ``sensitivity_changes``: the replay sets that state instead
of deriving it again. A file without ``scheme_changes`` (older recordings) has none.
"""

from __future__ import annotations

import dataclasses
import gzip
import io
import json
import typing
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pure_courses
from pure_courses.config.reader import Document, parse_yaml
from pure_courses.course import Course
from pure_courses.errors import ConfigError
from pure_courses.rider.profile import RiderProfile, parse_profile, profile_from_text

if TYPE_CHECKING:  # the simulation sits above the rider layer: imported lazily at run time
    from pure_courses.sim import Frame, RunResult, SimConfig, Simulation

__all__ = [
    "RECORDING_FORMAT",
    "RECORDING_FORMAT_VERSION",
    "Recorder",
    "Recording",
    "config_from_dict",
    "load_recording",
    "replay_score_keeper",
    "save_recording",
    "simulation_from_recording",
]

RECORDING_FORMAT = "pure-courses-recording"
RECORDING_FORMAT_VERSION = 1
MAX_RECORDING_BYTES = 200_000_000  # a 10-minute run at 1 kHz is ~60 MB of JSON


@dataclass(frozen=True)
class Recording:
    """A recorded run: its rider targets and what it ran with.

    Attributes
    ----------
    steps : tuple of int
        Control-step index of each policy decision.
    targets : tuple of (float, float, float)
        The decided ``(lean_f, lean_l, twist)`` [rad], one per entry of ``steps``.
    course_source, course_text : str
        Where the course came from and its YAML text (``course_data`` when there is no text).
    profile_source, profile_text : str
        Likewise for the rider profile.
    scheme : str
        Hands-free scheme name.
    sensitivities : dict
        The scheme's sensitivities and ``nu_z`` as they were at the start.
    seed : int
    sim_config : dict
        :class:`~pure_courses.sim.SimConfig` as a mapping (:func:`config_from_dict`).
    rider_every : int
        Control steps per rider decision.
    package_version : str
        ``pure_courses.__version__`` of the recording run.
    policy : str
        Name of the policy that rode (informative).
    result : dict or None
        How the recorded run ended (reason, t, steps, x, y), if it ended.
    sensitivity_changes : tuple of (int, dict)
        Live changes: before control step ``n`` the sensitivities became ``dict``.
    scheme_changes : tuple of (int, str, (float, float))
        Live switches: before control step ``n`` the scheme became ``str``, its integral of
        ``tau_tilde`` [s] in the sagittal and frontal planes as given (applied before the
        sensitivity change of the same step).
    """

    steps: tuple[int, ...]
    targets: tuple[tuple[float, float, float], ...]
    course_source: str
    course_text: str
    profile_source: str
    profile_text: str
    scheme: str
    sensitivities: dict[str, float]
    seed: int
    sim_config: dict[str, Any]
    rider_every: int
    package_version: str
    policy: str = ""
    result: dict[str, Any] | None = None
    course_data: dict[str, Any] | None = None
    profile_data: dict[str, Any] | None = None
    sensitivity_changes: tuple[tuple[int, dict[str, float]], ...] = ()
    scheme_changes: tuple[tuple[int, str, tuple[float, float]], ...] = ()
    source_path: str = field(default="<recording>", compare=False)

    @property
    def stop_time_s(self) -> float | None:
        """``max_time`` [s] to replay a run that was ended on request (None otherwise), so that
        ``simulation_from_recording(rec).run(max_time=rec.stop_time_s)`` ends where it did."""
        if self.result and self.result.get("reason") == "request":
            return float(self.result["t"])
        return None

    def course(self) -> Course:
        """The recorded course, parsed again (its own one-line errors on a bad text)."""
        label = f"{self.source_path} [course {self.course_source}]"
        from pure_courses.config.course import course_from_document, course_from_mapping

        if self.course_text:
            return course_from_document(parse_yaml(self.course_text, label))
        return course_from_mapping(self.course_data or {}, label)

    def profile(self) -> RiderProfile:
        """The recorded rider profile, parsed again."""
        label = f"{self.source_path} [profile {self.profile_source}]"
        if self.profile_text:
            return profile_from_text(self.profile_text, label)
        return parse_profile(self.profile_data or {}, source=label)

    def config(self) -> SimConfig:
        """The recorded :class:`~pure_courses.sim.SimConfig`."""
        from pure_courses.sim import SimConfig

        return config_from_dict(SimConfig, self.sim_config, self.source_path)

    def to_dict(self) -> dict[str, Any]:
        """The JSON document (see the module docstring)."""
        course: dict[str, Any] = {"source": self.course_source}
        if self.course_text:
            course["text"] = self.course_text
        else:
            course["data"] = self.course_data
        profile: dict[str, Any] = {"source": self.profile_source}
        if self.profile_text:
            profile["text"] = self.profile_text
        else:
            profile["data"] = self.profile_data
        return {
            "format": RECORDING_FORMAT,
            "format_version": RECORDING_FORMAT_VERSION,
            "package_version": self.package_version,
            "course": course,
            "profile": profile,
            "scheme": self.scheme,
            "sensitivities": dict(self.sensitivities),
            "seed": self.seed,
            "sim_config": self.sim_config,
            "policy": self.policy,
            "rider_every": self.rider_every,
            "targets": {
                "step": list(self.steps),
                "lean_f": [v[0] for v in self.targets],
                "lean_l": [v[1] for v in self.targets],
                "twist": [v[2] for v in self.targets],
            },
            "result": self.result,
            "sensitivity_changes": [[n, dict(v)] for n, v in self.sensitivity_changes],
            "scheme_changes": [[n, name, list(state)] for n, name, state in self.scheme_changes],
        }


def config_from_dict(cls: type, data: Any, source: str = "<recording>", key: str = "sim_config"):
    """Rebuild a (nested, frozen) configuration dataclass from :func:`dataclasses.asdict` output.

    Raises
    ------
    ConfigError
        On unknown keys or a value that is not a mapping where a dataclass is expected.
    """
    if key == "sim_config" and getattr(cls, "__name__", "") == "SimConfig":
        from pure_courses.config.base import validate
        from pure_courses.config.record import SimConfigFile

        validate(SimConfigFile, Document(source, data, {}), prefix=key)
    if not isinstance(data, dict):
        raise ConfigError(source, key, f"expected a mapping for {cls.__name__}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    values: dict[str, Any] = {}
    for name, value in data.items():
        if name not in names:
            raise ConfigError(
                source, f"{key}.{name}", f"unknown key; valid: {', '.join(sorted(names))}"
            )
        kind = hints.get(name)
        if dataclasses.is_dataclass(kind):
            value = config_from_dict(kind, value, source, f"{key}.{name}")
        values[name] = value
    return cls(**values)


class Recorder:
    """Observer that records the rider's targets and the run's setup; writes one file.

    Parameters
    ----------
    path : str or Path, optional
        Where :meth:`on_end` writes the recording (``.gz`` compresses). Without a path nothing
        is written; use :attr:`recording` or :meth:`save`.

    Notes
    -----
    Register it with ``sim.add_observer(recorder)`` before ``sim.run()``; a front end that calls
    ``sim.step()`` itself calls :meth:`attach` instead. A restart (``sim.reset()``) starts a new
    timeline: the first frame of a run has ``step == 1``.

    Examples
    --------
    >>> from pure_courses.course import load_course
    >>> from pure_courses.paths import courses_dir
    >>> from pure_courses.rider import make_policy, nominal_profile
    >>> from pure_courses.sim import Simulation
    >>> sim = Simulation(load_course(courses_dir() / "sideways.yaml"), nominal_profile(),
    ...                  make_policy("scripted"))
    >>> rec = Recorder()
    >>> sim.add_observer(rec)
    >>> result = sim.run(max_time=1.0)
    >>> len(rec.recording.steps), rec.recording.steps[:3]
    (100, (0, 2, 4))
    """

    def __init__(self, path: str | Path | None = None):
        self.path = Path(path) if path is not None else None
        self._sim = None
        self._meta: dict[str, Any] = {}
        self._rider_every = 2
        self.steps: list[int] = []
        self.targets: list[tuple[float, float, float]] = []
        self.result: dict[str, Any] | None = None
        self.sensitivity_changes: list[tuple[int, dict[str, float]]] = []
        self.scheme_changes: list[tuple[int, str, tuple[float, float]]] = []
        self._last_sens: dict[str, float] = {}
        self._last_scheme: Any = None  # the scheme object: a switch makes new ones
        self.end_reason: str | None = None  # a front end's name for a requested end (max-time)

    def attach(self, sim: Simulation) -> None:
        """Observe ``sim`` and take its setup now (for front ends that step it themselves)."""
        sim.add_observer(self)
        self.on_start(sim)

    # ------------------------------------------------------------------ observer
    def on_start(self, sim: Simulation) -> None:
        """Take the run's setup; a run starting from step 0 starts a new timeline."""
        course: Course = sim.course
        profile: RiderProfile = sim.profile
        self._sim = sim
        self._rider_every = sim.config.rider_every
        self._meta = {
            "course_source": str(course.source_path or "<string>"),
            "course_text": course.source_text,
            "course_data": None if course.source_text else course.to_dict(),
            "profile_source": str(profile.source_path),
            "profile_text": profile.source_text,
            "profile_data": None if profile.source_text else profile.to_dict(),
            "scheme": sim.loop.scheme_name,
            "sensitivities": dict(sim.loop.sensitivities()),
            "seed": int(sim.seed),
            "sim_config": dataclasses.asdict(sim.config),
            "rider_every": self._rider_every,
            "package_version": pure_courses.__version__,
            "policy": getattr(sim.policy, "name", "") or type(sim.policy).__name__,
        }
        self._last_sens = dict(sim.loop.sensitivities())
        self._last_scheme = sim.loop.plane_f.scheme
        if sim.step_index == 0:
            self.steps.clear()
            self.targets.clear()
            self.sensitivity_changes.clear()
            self.scheme_changes.clear()
            self.result = None

    def before_step(self, sim: Simulation) -> None:
        """Note a live change of the scheme or the sensitivities, with the step it takes effect
        before; a scheme switch always notes the sensitivities the new scheme took."""
        if sim.step_index == 0 and (self.sensitivity_changes or self.scheme_changes):  # restarted
            self.sensitivity_changes.clear()
            self.scheme_changes.clear()
        sens = sim.loop.sensitivities()
        loop = sim.loop
        switched = loop.plane_f.scheme is not self._last_scheme
        if switched:
            state = (float(loop.plane_f.scheme.integral), float(loop.plane_l.scheme.integral))
            self.scheme_changes.append((sim.step_index, loop.scheme_name, state))
            self._last_scheme = loop.plane_f.scheme
        if switched or sens != self._last_sens:
            self.sensitivity_changes.append((sim.step_index, dict(sens)))
            self._last_sens = dict(sens)

    def on_frame(self, frame: Frame) -> None:
        """Keep the decision of a rider tick (frames come after the step they describe)."""
        if frame.step == 1 and self.steps:  # the simulation restarted
            self.steps.clear()
            self.targets.clear()
            self.result = None
            self._meta["sensitivities"] = dict(self._sim.loop.sensitivities())
        decided_at = frame.step - 1  # the frame comes after the step the decision started
        if decided_at % self._rider_every == 0:
            lean_f, lean_l, twist = frame.target
            self.steps.append(decided_at)
            self.targets.append((float(lean_f), float(lean_l), float(twist)))

    def on_end(self, sim: Simulation, result: RunResult) -> None:
        """Keep how the run ended and write the file (when the recorder has a path)."""
        if result is None:  # a front end ended without a result
            self.result = None
            if self.path is not None:
                self.save(self.path)
            return
        self.result = {
            "reason": result.reason,
            "t": result.t,
            "steps": result.steps,
            "x": result.x,
            "y": result.y,
        }
        if self.end_reason is not None and result.reason == "request":
            self.result["end_reason"] = self.end_reason  # scored the same way on replay
        self.end_reason = None
        if self.path is not None:
            self.save(self.path)

    # ------------------------------------------------------------------ output
    @property
    def recording(self) -> Recording:
        """What has been recorded so far."""
        if not self._meta:
            raise RuntimeError("the recorder has not seen a run start (add it before sim.run())")
        return Recording(
            steps=tuple(self.steps),
            targets=tuple(self.targets),
            result=self.result,
            sensitivity_changes=tuple(self.sensitivity_changes),
            scheme_changes=tuple(self.scheme_changes),
            source_path=str(self.path or "<recording>"),
            **self._meta,
        )

    def save(self, path: str | Path | None = None) -> Path:
        """Write the recording to ``path`` (default: the recorder's path); returns the path."""
        target = Path(path) if path is not None else self.path
        if target is None:
            raise ValueError("no path to save the recording to")
        save_recording(self.recording, target)
        return target


def save_recording(recording: Recording, path: str | Path) -> None:
    """Write ``recording`` as JSON to ``path`` (gzip when it ends in ``.gz``)."""
    path = Path(path)
    text = json.dumps(recording.to_dict(), separators=(",", ":"))
    if path.suffix == ".gz":
        with gzip.open(path, "wt", encoding="utf-8") as fh:
            fh.write(text)
    else:
        path.write_text(text, encoding="utf-8")


def _read_document(path: Path) -> Document:
    from pure_courses.config.reader import parse_json

    source = str(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_RECORDING_BYTES + 1)
    except FileNotFoundError:
        raise ConfigError(source, "", "no such file") from None
    except IsADirectoryError:
        raise ConfigError(source, "", "is a directory, not a recording") from None
    except OSError as err:
        raise ConfigError(source, "", f"cannot read: {err.strerror or err}") from None
    if raw[:2] == b"\x1f\x8b":
        try:
            with gzip.GzipFile(fileobj=io.BytesIO(raw)) as fh:
                raw = fh.read(MAX_RECORDING_BYTES + 1)  # a gzip bomb stops here
        except (OSError, EOFError) as err:
            raise ConfigError(source, "", f"broken gzip data: {err}") from None
    if len(raw) > MAX_RECORDING_BYTES:
        raise ConfigError(source, "", f"is larger than {MAX_RECORDING_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(source, "", "not a pure-courses recording (not UTF-8 JSON)") from None
    try:
        return parse_json(text, source, max_chars=MAX_RECORDING_BYTES)
    except ConfigError as err:
        if err.key:
            raise
        raise ConfigError(source, "", f"not a pure-courses recording: {err.message}") from None


def load_recording(path: str | Path) -> Recording:
    """Read a recording written by :class:`Recorder`.

    Raises
    ------
    ConfigError
        One line naming the file, the key and the fault: missing file, not JSON, another
        format, missing keys, columns of different lengths, non-numeric or non-finite targets,
        simulation rates out of range (:mod:`pure_courses.config.record`).
    """
    from pure_courses.config.base import validate
    from pure_courses.config.record import RecordingFile

    path = Path(path)
    doc = _read_document(path)
    if not isinstance(doc.data, dict):
        raise ConfigError(str(path), "", "not a pure-courses recording (expected an object)")
    if doc.data.get("format") != RECORDING_FORMAT:
        raise ConfigError(
            str(path),
            "format",
            f"not a pure-courses recording (expected format {RECORDING_FORMAT!r})",
        )
    rec = validate(RecordingFile, doc)
    t = rec.targets
    return Recording(
        steps=t.step,
        targets=tuple(zip(t.lean_f, t.lean_l, t.twist, strict=True)),
        course_source=rec.course.source,
        course_text=rec.course.text,
        course_data=rec.course.data,
        profile_source=rec.profile.source,
        profile_text=rec.profile.text,
        profile_data=rec.profile.data,
        scheme=rec.scheme,
        sensitivities=dict(rec.sensitivities),
        seed=rec.seed,
        sim_config=rec.sim_config.model_dump(),  # nulls as their defaults, as validated
        rider_every=rec.rider_every,
        package_version=rec.package_version,
        policy=rec.policy,
        result=rec.result,
        sensitivity_changes=tuple((n, dict(m)) for n, m in rec.sensitivity_changes),
        scheme_changes=tuple(
            (n, name.lower(), (float(i_f), float(i_l)))
            for n, name, (i_f, i_l) in rec.scheme_changes
        ),
        source_path=str(path),
    )


class _SensitivityScript:
    """Observer that applies recorded live scheme switches, then sensitivity changes, before
    their steps."""

    def __init__(
        self,
        changes: tuple[tuple[int, dict[str, float]], ...],
        schemes: tuple[tuple[int, str, tuple[float, float]], ...] = (),
    ):
        self.changes, self.schemes = changes, schemes
        self._next = self._next_scheme = 0

    def on_start(self, sim: Simulation) -> None:
        self._next = self._next_scheme = 0

    def before_step(self, sim: Simulation) -> None:
        from pure_courses.control.switch import switch_scheme

        if sim.step_index == 0:
            self._next = self._next_scheme = 0
        schemes = self.schemes
        while self._next_scheme < len(schemes) and schemes[self._next_scheme][0] <= sim.step_index:
            _, name, (i_f, i_l) = schemes[self._next_scheme]
            switch_scheme(sim.loop, name)
            sim.loop.plane_f.scheme.integral = i_f  # as recorded, not derived again
            sim.loop.plane_l.scheme.integral = i_l
            self._next_scheme += 1
        while self._next < len(self.changes) and self.changes[self._next][0] <= sim.step_index:
            sim.loop.set_sensitivities(**self.changes[self._next][1])
            self._next += 1


class _FinalSensitivities:
    """Names the scheme and sensitivities a replayed run ended with (and the live changes) on
    its card."""

    def __init__(
        self,
        keeper: Any,
        changes: tuple[tuple[int, dict[str, float]], ...],
        schemes: tuple[tuple[int, str, tuple[float, float]], ...] = (),
        scheme: str = "",
    ):
        self.keeper, self.changes, self.schemes = keeper, changes, schemes
        self.scheme = scheme  # the scheme the run started with

    def on_end(self, sim: Simulation, result: RunResult) -> None:
        self.keeper.run_info["sensitivities"] = dict(sim.loop.sensitivities())
        if self.schemes:
            dt = sim.config.dt
            self.keeper.run_info["scheme"] = sim.loop.scheme_name
            before = [self.scheme, *(name for _, name, _ in self.schemes)]
            self.keeper.run_info["scheme_changes"] = [
                {"t": n * dt, "from": was, "scheme": name}
                for (n, name, _), was in zip(self.schemes, before, strict=False)
            ]
        if self.changes:
            self.keeper.run_info["sensitivity_changes"] = [
                {"step": n, **values} for n, values in self.changes
            ]


def replay_score_keeper(sim: Simulation, recording: Recording, source: str = "") -> Any:
    """A :class:`~pure_courses.scoring.ScoreKeeper` on the replayed ``sim`` that scores it as
    the recorded run was scored: the same end reason (``max-time`` stays a timeout) and the
    sensitivities it ended with. Attach it before ``sim.run(max_time=recording.stop_time_s)``."""
    from pure_courses.scoring import ScoreKeeper

    keeper = ScoreKeeper.for_simulation(sim, {"replay_of": source or recording.source_path})
    keeper.end_reason = (recording.result or {}).get("end_reason")
    sim.add_observer(
        _FinalSensitivities(
            keeper, recording.sensitivity_changes, recording.scheme_changes, recording.scheme
        )
    )
    sim.add_observer(keeper)
    return keeper


def simulation_from_recording(recording: Recording | str | Path) -> Simulation:
    """Rebuild the recorded run as a :class:`~pure_courses.sim.Simulation` riding the ``replay``
    policy: with the same package version its frames are those of the recorded run (a run that
    was stopped on request: ``run(max_time=recording.stop_time_s)``).

    A different package version gives a :class:`UserWarning` (the physics may have changed).
    """
    from pure_courses.rider.replay import ReplayPolicy
    from pure_courses.sim import Simulation

    rec = recording if isinstance(recording, Recording) else load_recording(recording)
    if rec.package_version != pure_courses.__version__:
        warnings.warn(
            f"{rec.source_path}: recorded with pure-courses {rec.package_version}, replayed with "
            f"{pure_courses.__version__}; the run may not reproduce exactly",
            stacklevel=2,
        )
    config = rec.config()
    if config.rider_every != rec.rider_every:
        raise ConfigError(rec.source_path, "rider_every", "does not match sim_config's rates")
    sim = Simulation(
        rec.course(),
        rec.profile(),
        ReplayPolicy(rec),
        rec.scheme,
        sensitivities=dict(rec.sensitivities),
        seed=rec.seed,
        config=config,
    )
    if rec.sensitivity_changes or rec.scheme_changes:
        sim.add_observer(_SensitivityScript(rec.sensitivity_changes, rec.scheme_changes))
    return sim
