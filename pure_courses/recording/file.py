"""The recording file (``--record``, JSON, gzip when the name ends in ``.gz``): :class:`Recording`,
:func:`save_recording` and :func:`load_recording` (one-line errors for bad files).

Floats are written with Python's shortest round-trip repr, so the targets come back bit for bit.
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

import gzip
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pure_courses.body.load import parse_profile, profile_from_text
from pure_courses.body.profile import RiderProfile
from pure_courses.config.reader import Document, parse_yaml
from pure_courses.course import Course
from pure_courses.errors import ConfigError

if TYPE_CHECKING:
    from pure_courses.loop.sim import SimConfig

__all__ = [
    "MAX_RECORDING_BYTES",
    "RECORDING_FORMAT",
    "RECORDING_FORMAT_VERSION",
    "Recording",
    "load_recording",
    "save_recording",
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
        :class:`~pure_courses.loop.sim.SimConfig` as a mapping (:class:`~pure_courses.config.record.SimConfigFile`).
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
        """The recorded :class:`~pure_courses.loop.sim.SimConfig`."""
        from pure_courses.config.base import validate
        from pure_courses.config.record import SimConfigFile

        doc = Document(self.source_path, self.sim_config, {})
        return validate(SimConfigFile, doc, prefix="sim_config").build()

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


def save_recording(recording: Recording, path: str | Path) -> None:
    """Write ``recording`` as JSON to ``path`` (gzip when it ends in ``.gz``)."""
    path = Path(path)
    text = json.dumps(recording.to_dict(), separators=(",", ":"))
    if path.suffix == ".gz":
        with gzip.open(path, "wt", encoding="utf-8") as fh:
            fh.write(text)
    else:
        path.write_text(text, encoding="utf-8")


def read_recording_document(path: str | Path) -> Document:
    """The parsed JSON of a recording file (gzip data decompressed), or one ConfigError line."""
    from pure_courses.config.kinds import read_text
    from pure_courses.config.reader import parse_json

    text = read_text(path, "a recording", MAX_RECORDING_BYTES, gzipped=True)
    try:
        return parse_json(text, str(path), max_chars=MAX_RECORDING_BYTES)
    except ConfigError as err:
        if err.key:
            raise
        raise ConfigError(str(path), "", f"not a pure-courses recording: {err.message}") from None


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
    rec = validate(RecordingFile, read_recording_document(path))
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
