"""Loading rider profiles: a shipped name or a YAML file → :class:`RiderProfile`.

The file's model is :mod:`pure_courses.config.profile` (imported on first load); every fault is
refused with one line ``FILE: key.path: message (line N)``
(:class:`~pure_courses.errors.ConfigError`).
"""

from __future__ import annotations

import difflib
import functools
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pure_courses.body.profile import RiderProfile
from pure_courses.config.kinds import read_document
from pure_courses.config.reader import Document, parse_yaml
from pure_courses.errors import ConfigError

__all__ = [
    "list_profiles",
    "load_profile",
    "nominal_profile",
    "parse_profile",
    "profile_from_text",
    "rider_models_dir",
]


def rider_models_dir() -> Path:
    """Directory of the shipped profiles: ``rider_models/`` next to the ``pure_courses/`` package.

    The package is installed editable, so the directory is found relative to this file.
    """
    return Path(__file__).resolve().parents[2] / "rider_models"


def list_profiles() -> list[str]:
    """Names of the shipped profiles (file stems in :func:`rider_models_dir`), sorted."""
    return sorted(p.stem for p in rider_models_dir().glob("*.yaml"))


def load_profile(path_or_name: str | os.PathLike[str]) -> RiderProfile:
    """Load a rider profile from a YAML file or by name.

    Parameters
    ----------
    path_or_name : str or path-like
        A path to a YAML file, or a bare name such as ``nominal`` or ``mwcu-novice`` (a string
        without a directory part and without a ``.yaml``/``.yml`` suffix), which resolves to
        ``rider_models/<name>.yaml``.

    Returns
    -------
    RiderProfile

    Raises
    ------
    ConfigError
        One line ``FILE: key.path: message`` for a missing file or any fault in it.
    """
    path = _resolve(path_or_name)
    if not path.exists():
        raise ConfigError(str(path), "", _not_found_message(path))
    return _from_document(read_document(path, "a rider profile file"))


@functools.cache
def nominal_profile() -> RiderProfile:
    """The nominal 60 kg, 1.80 m tuning rider (``rider_models/nominal.yaml``)."""
    return load_profile("nominal")


def profile_from_text(text: str, source: str = "<string>") -> RiderProfile:
    """Parse a profile from YAML text (e.g. the ``source_text`` a recording carries).

    Parameters
    ----------
    text : str
        YAML document.
    source : str
        File name or label used in error messages and stored as ``source_path``.
    """
    return _from_document(parse_yaml(text, source))


def _resolve(path_or_name: str | os.PathLike[str]) -> Path:
    if isinstance(path_or_name, str):
        bare = (
            path_or_name
            and os.sep not in path_or_name
            and "/" not in path_or_name
            and not path_or_name.endswith((".yaml", ".yml"))
        )
        if bare:
            return rider_models_dir() / f"{path_or_name}.yaml"
    return Path(path_or_name)


def _not_found_message(path: Path) -> str:
    siblings = sorted(p.name for p in path.parent.glob("*.yaml")) if path.parent.is_dir() else []
    close = difflib.get_close_matches(path.name, siblings, n=1)
    if close:
        return f"file not found; did you mean '{path.parent / close[0]}'?"
    if path.parent.resolve() == rider_models_dir():
        return f"file not found; shipped profiles: {', '.join(list_profiles())}"
    return "file not found"


def _from_document(doc: Document) -> RiderProfile:
    from pure_courses.config.base import validate
    from pure_courses.config.kinds import require_content
    from pure_courses.config.profile import ProfileFile

    require_content(doc, "expected a rider profile mapping (rider_models/README.md)")
    return validate(ProfileFile, doc).build(doc.source, doc.text)


def parse_profile(
    data: Mapping[str, Any], source: str = "<string>", text: str = ""
) -> RiderProfile:
    """Validate a YAML-shaped mapping (degrees) and build a :class:`RiderProfile` (SI).

    Parameters
    ----------
    data : mapping
        As read from a profile file, or as returned by :meth:`RiderProfile.to_dict`.
    source : str
        File name or label for error messages; stored as ``source_path``.
    text : str
        Source text to store as ``source_text``.

    Raises
    ------
    ConfigError
        At the first fault, in the words every file kind uses
        (:mod:`pure_courses.config.base`).
    """
    return _from_document(Document(source, data, {}, text))
