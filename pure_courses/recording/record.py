"""Recording a run's rider targets, with everything needed to reproduce it (SPEC.md §6.3).

A :class:`Recorder` is a simulation observer. It keeps every policy decision — the desired
``(lean_f, lean_l, twist)`` [rad] with the index of the control step it was taken at — and, from
the simulation, the course file's text, the rider profile's text (or its YAML mapping), the
scheme and its sensitivities, the seed, the loop configuration and the package version. It writes
one JSON file (gzip-compressed when the name ends in ``.gz``); floats are written with Python's
shortest round-trip repr, so the targets come back bit for bit.

:func:`load_recording` (:mod:`pure_courses.recording.file`) reads such a file back and
:func:`simulation_from_recording` rebuilds the run with the ``replay`` policy
(:class:`~pure_courses.recording.replay.ReplayPolicy`): the same course, profile, scheme, seed and
version reproduce its frames exactly.

The file's layout is in :mod:`pure_courses.recording.file`.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pure_courses
from pure_courses.body.profile import RiderProfile
from pure_courses.course import Course
from pure_courses.errors import ConfigError
from pure_courses.recording.file import (
    RECORDING_FORMAT,
    RECORDING_FORMAT_VERSION,
    Recording,
    load_recording,
    save_recording,
)

if TYPE_CHECKING:
    from pure_courses.loop.sim import Frame, RunResult, Simulation

__all__ = [
    "RECORDING_FORMAT",
    "RECORDING_FORMAT_VERSION",
    "Recorder",
    "Recording",
    "load_recording",
    "replay_score_keeper",
    "save_recording",
    "simulation_from_recording",
]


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
    >>> from pure_courses.body import nominal_profile
    >>> from pure_courses.policies import make_policy
    >>> from pure_courses.loop.sim import Simulation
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
    """Rebuild the recorded run as a :class:`~pure_courses.loop.sim.Simulation` riding the ``replay``
    policy: with the same package version its frames are those of the recorded run (a run that
    was stopped on request: ``run(max_time=recording.stop_time_s)``).

    A different package version gives a :class:`UserWarning` (the physics may have changed).
    """
    from pure_courses.loop.sim import Simulation
    from pure_courses.recording.replay import ReplayPolicy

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
