"""Finding and validating course files on disk."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from pure_courses.config.course import load_course
from pure_courses.course.model import Course
from pure_courses.errors import ConfigError, PureCoursesError

__all__ = ["COURSE_SUFFIXES", "ValidationResult", "list_courses", "validate_paths"]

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


@dataclass(frozen=True)
class ValidationResult:
    """Outcome for one path: the course if it is valid, else the error."""

    path: Path
    course: Course | None
    error: PureCoursesError | None

    @property
    def ok(self) -> bool:
        """Whether the file is a valid course."""
        return self.error is None


def _one(path: Path) -> ValidationResult:
    try:
        return ValidationResult(path, load_course(path), None)
    except PureCoursesError as err:
        return ValidationResult(path, None, err)


def validate_paths(paths: Iterable[str | Path]) -> list[ValidationResult]:
    """Validate course files; a directory stands for the course files in it.

    A missing path, or a directory without course files, gives a failed result too, so
    nothing the user asked for is silently skipped.
    """
    results: list[ValidationResult] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            files = list_courses(path)
            if not files:
                err = ConfigError(
                    str(path), "", "no course files (*.yaml, *.yml) in this directory"
                )
                results.append(ValidationResult(path, None, err))
            results += [_one(f) for f in files]
        elif not path.exists():
            results.append(ValidationResult(path, None, ConfigError(str(path), "", "no such file")))
        else:
            results.append(_one(path))
    return results
