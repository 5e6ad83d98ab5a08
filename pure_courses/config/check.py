"""``pure-courses validate``: check a file of any kind, detected from its content or given."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pure_courses.config.kinds import read_document
from pure_courses.config.schemas import KINDS
from pure_courses.errors import ConfigError, PureCoursesError

__all__ = ["Checked", "check_file", "check_paths", "detect_kind"]

SUFFIXES = (".yaml", ".yml", ".json", ".gz")


@dataclass(frozen=True)
class Checked:
    """Outcome for one file: its kind and a name for it, or the error."""

    path: Path
    kind: str | None
    name: str | None
    error: PureCoursesError | None

    @property
    def ok(self) -> bool:
        return self.error is None


def detect_kind(data: Any) -> str | None:
    """The file kind ``data`` looks like, or None when it cannot be told."""
    from pure_courses.config.policy import POLICY_MODELS
    from pure_courses.recording.record import RECORDING_FORMAT

    if isinstance(data, list):
        return "keys"
    if not isinstance(data, dict):
        return None
    keys = set(data)
    if data.get("format") == RECORDING_FORMAT:
        return "record"
    if "courses" in keys:
        return "batch"
    if "individuals" in keys:
        return "cohort"
    if keys & {"arena", "route", "goal", "start", "walls", "hallways"}:
        return "course"
    if keys & {"torso", "mass_kg", "height_m", "group", "experience", "neuromuscular"}:
        return "profile"
    if "ball_radius_m" in keys or "wheel_azimuths_deg" in keys:
        return "drivetrain"
    if isinstance(data.get("name"), str) and data["name"] in POLICY_MODELS:
        return "policy"
    return None


_PLACES = (
    ("course", "course"),
    ("rider", "profile"),
    ("profile", "profile"),
    ("key", "keys"),
    ("batch", "batch"),
    ("spec", "batch"),
    ("polic", "policy"),
    ("record", "record"),
    ("cohort", "cohort"),
)


def _kind_from_path(path: Path) -> str | None:
    """A kind suggested by the file's name or folder (``courses/``, ``rider_models/``...)."""
    for part in reversed(path.resolve().parts[-3:]):
        for word, kind in _PLACES:
            if word in part.lower():
                return kind
    return None


def _check(path: Path, kind: str) -> str:
    """Load the file as ``kind`` with the loader a run uses; return a name for it."""
    if kind == "course":
        from pure_courses.config.course import load_course

        return load_course(path).name
    if kind == "profile":
        from pure_courses.body.load import load_profile

        return load_profile(path).name
    if kind == "keys":
        from pure_courses.policies.keyboard import load_key_script

        return f"{len(load_key_script(path))} key events"
    if kind == "policy":
        from pure_courses.policies import make_policy
        from pure_courses.runner import load_policy_spec

        name, options = load_policy_spec(str(path))
        try:  # the files it names (key script, recording) are read as a run reads them
            make_policy(name, **options)
        except PureCoursesError as err:
            key = next((k for k in ("key_script", "recording") if k in options), "")
            raise ConfigError(str(path), key, str(err)) from None
        return name
    if kind == "cohort":
        from pure_courses.cohort import load_cohort

        cohort = load_cohort(path)
        return f"{cohort.name}, {len(cohort.individuals)} individuals"
    if kind == "drivetrain":
        from pure_courses.model.params import load_drivetrain

        load_drivetrain.__wrapped__(str(path))
        return "drivetrain"
    if kind == "batch":
        from pure_courses.batch import expand, load_batch_spec
        from pure_courses.body.load import load_profile
        from pure_courses.config.course import load_course

        spec = load_batch_spec(path)
        doc = read_document(path, "a batch spec")
        # what each run will read is refused here, naming the spec, not in an error row per run
        for key, load, names in (
            ("courses", load_course, spec.courses),
            ("riders", load_profile, spec.riders),
        ):
            for i, name in enumerate(names):
                try:
                    load(name)
                except PureCoursesError as err:
                    where = f"{key}[{i}]" if key == "riders" else key
                    line = doc.line_of(where)
                    tail = f" (line {line})" if line else ""
                    raise ConfigError(str(path), where, f"{err}{tail}") from None
        return f"{len(expand(spec))} runs"
    from pure_courses.recording.record import load_recording

    rec = load_recording(path)
    rec.course(), rec.profile(), rec.config()
    return f"{len(rec.steps)} decisions"


def check_file(path: str | Path, kind: str | None = None) -> Checked:
    """Check one file as ``kind`` (detected from its content when None)."""
    path = Path(path)
    try:
        if kind is None:
            if str(path).endswith(".gz") or str(path).endswith(".json"):
                from pure_courses.recording.file import read_recording_document

                try:
                    doc = read_recording_document(path)
                except ConfigError:
                    doc = read_document(path, "a file")
            else:
                doc = read_document(path, "a file")
            kind = detect_kind(doc.data)
            if kind in (None, "keys"):  # a bare list or nothing: the place may tell better
                kind = _kind_from_path(path) or kind
            if kind is None:
                raise ConfigError(
                    str(path),
                    "",
                    "cannot tell which kind of file this is; give --kind " + "|".join(KINDS),
                )
        return Checked(path, kind, _check(path, kind), None)
    except PureCoursesError as err:
        return Checked(path, kind, None, err)


def check_paths(paths: Iterable[str | Path], kind: str | None = None) -> list[Checked]:
    """Check files; a directory stands for the YAML/JSON files directly in it."""
    out: list[Checked] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            files = sorted(p for p in path.iterdir() if p.is_file() and p.suffix in SUFFIXES)
            if not files:
                err = ConfigError(str(path), "", "no YAML or JSON files in this directory")
                out.append(Checked(path, None, None, err))
            out += [check_file(f, kind) for f in files]
        elif not path.exists():
            out.append(Checked(path, kind, None, ConfigError(str(path), "", "no such file")))
        else:
            out.append(check_file(path, kind))
    return out
