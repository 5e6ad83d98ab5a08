"""JSON Schema (draft 2020-12) of the course format, generated from the parser's key tables."""

from __future__ import annotations

import copy
from typing import Any

from pure_courses.course.spec import COURSE

__all__ = ["SCHEMA_DIALECT", "course_json_schema"]

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
"""The JSON Schema dialect the generated schema declares."""


def course_json_schema() -> dict[str, Any]:
    """JSON Schema of a course file, with descriptions, units and defaults.

    Generated from :data:`pure_courses.course.spec.COURSE`, the same key tables the parser
    checks against, so the two cannot drift apart. The schema covers keys, types, ranges and
    shape-specific keys; geometry that spans several keys (a start inside a wall, a route
    leaving the arena...) is only checked by :func:`pure_courses.course.load_course`.

    Point an editor at it for autocompletion, e.g. with the YAML language server put
    ``# yaml-language-server: $schema=course.schema.json`` at the top of a course file after
    ``pure-courses schema > course.schema.json``.

    Returns
    -------
    dict
        A fresh JSON-serialisable dictionary.

    Examples
    --------
    >>> schema = course_json_schema()
    >>> schema["required"]
    ['name', 'arena', 'start', 'route', 'goal']
    >>> schema["properties"]["hallways"]["items"]["properties"]["width"]["exclusiveMinimum"]
    0.0
    """
    body = copy.deepcopy(COURSE.json_schema())  # defaults are shared objects of the tables
    point = {
        "type": "array",
        "items": {"type": "number"},
        "minItems": 2,
        "maxItems": 2,
        "description": "A point [x, y] in metres (x east, y north).",
    }
    return {
        "$schema": SCHEMA_DIALECT,
        "$id": "urn:pure-courses:course",
        "title": "PURE course",
        **body,
        "$defs": {"point": point},
    }
