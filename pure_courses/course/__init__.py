"""Courses: the YAML course format (SPEC §7) as frozen dataclasses, its validation and geometry.

>>> from pure_courses.course import load_course
>>> from pure_courses.paths import courses_dir
>>> course = load_course(courses_dir() / "turn-left-0.9.yaml")
>>> course.hallways[0].width
0.9
"""

from __future__ import annotations

import importlib
from typing import Any

from pure_courses.course.model import (
    Arena,
    Course,
    Goal,
    Hallway,
    Indicator,
    Penalties,
    ProjectedObstacle,
    ScoringOptions,
    StartPose,
    StaticObstacle,
)

__all__ = [
    "Arena",
    "Course",
    "Goal",
    "Hallway",
    "Indicator",
    "Penalties",
    "ProjectedObstacle",
    "ScoringOptions",
    "StartPose",
    "StaticObstacle",
    "course_from_mapping",
    "course_json_schema",
    "list_courses",
    "load_course",
    "parse_course",
]

# The validating functions live with the models (pure_courses.config), which import the
# dataclasses above: loaded on first use, which also keeps the import cycle open.
_LAZY = {
    "load_course": "pure_courses.config.course",
    "course_from_mapping": "pure_courses.config.course",
    "parse_course": "pure_courses.config.course",
    "course_json_schema": "pure_courses.config.schemas",
    "list_courses": "pure_courses.course.catalog",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'pure_courses.course' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
