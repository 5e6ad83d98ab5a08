"""Where the shipped files live: the repository root, ``courses/`` and ``rider_models/``.

The package is installed editable, so the data directories sit next to the package directory.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["courses_dir", "repo_root", "rider_models_dir"]


def repo_root() -> Path:
    """The directory holding the ``pure_courses`` package, ``courses/`` and ``rider_models/``."""
    return Path(__file__).resolve().parent.parent


def courses_dir() -> Path:
    """The shipped courses directory (``<repo>/courses``)."""
    return repo_root() / "courses"


def rider_models_dir() -> Path:
    """The shipped rider profiles directory (``<repo>/rider_models``)."""
    return repo_root() / "rider_models"
