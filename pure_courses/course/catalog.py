"""Finding course files on disk (``pure-courses validate`` checks them: :mod:`pure_courses.config.check`)."""

from __future__ import annotations

from pathlib import Path

from pure_courses.errors import ConfigError

__all__ = ["COURSE_SUFFIXES", "list_courses"]

COURSE_SUFFIXES = (".yaml", ".yml")
"""File suffixes taken as course files when a directory is given."""


def list_courses(directory: str | Path | None = None) -> list[Path]:
    """Course files (``*.yaml``, ``*.yml``) directly in ``directory``, sorted by name.

    Parameters
    ----------
    directory : str or Path, optional
        Defaults to the shipped courses (:func:`pure_courses.paths.courses_dir`).

    Raises
    ------
    ConfigError
        If ``directory`` is not a directory.
    """
    if directory is None:
        from pure_courses.paths import courses_dir

        directory = courses_dir()
    directory = Path(directory)
    if not directory.is_dir():
        raise ConfigError(str(directory), "", "no such directory")
    return sorted(p for p in directory.iterdir() if p.suffix in COURSE_SUFFIXES and p.is_file())
