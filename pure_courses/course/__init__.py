"""Courses: the YAML course format (SPEC §7) as frozen dataclasses, its validation and geometry.

>>> from pure_courses.course import load_course
>>> from pure_courses.paths import courses_dir
>>> course = load_course(courses_dir() / "turn-left-0.9.yaml")
>>> course.hallways[0].width
0.9
"""

from __future__ import annotations

from pure_courses.course.catalog import ValidationResult, list_courses, validate_paths
from pure_courses.course.json_schema import course_json_schema
from pure_courses.course.schema import (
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
    load_course,
    parse_course,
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
    "ValidationResult",
    "course_json_schema",
    "list_courses",
    "load_course",
    "parse_course",
    "validate_paths",
]
