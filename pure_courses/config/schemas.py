"""JSON Schemas (draft 2020-12) of every file kind, generated from the models.

``pure-courses schema KIND`` prints one; ``schemas/KIND.schema.json`` in the repository holds
each (a test checks they equal these), and the shipped YAML files point at them with a
``# yaml-language-server: $schema=...`` first line, so an editor completes and checks them.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["KINDS", "SCHEMA_DIALECT", "course_json_schema", "json_schema"]

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"

# kind -> (module, model class name, title)
KINDS: dict[str, tuple[str, str, str]] = {
    "course": ("pure_courses.config.course", "CourseFile", "PURE course"),
    "profile": ("pure_courses.config.profile", "ProfileFile", "PURE rider profile"),
    "batch": ("pure_courses.config.batch", "BatchFile", "PURE batch spec"),
    "keys": ("pure_courses.config.keys", "KeyScriptFile", "PURE key script"),
    "policy": ("pure_courses.config.policy", "PolicyFile", "PURE policy file"),
    "record": ("pure_courses.config.record", "RecordingFile", "PURE run recording"),
    "drivetrain": ("pure_courses.config.drivetrain", "DrivetrainFile", "PURE drivetrain"),
    "cohort": ("pure_courses.config.cohort", "CohortFile", "PURE cohort"),
}


def model_of(kind: str) -> Any:
    """The pydantic model of a file kind."""
    module, name, _ = KINDS[kind]
    return getattr(importlib.import_module(module), name)


def _tidy(node: Any) -> Any:
    """Drop pydantic's generated titles and our internal markers; keep the rest."""
    if isinstance(node, dict):
        return {
            k: _tidy(v)
            for k, v in node.items()
            if k not in ("title", "x-items") or not isinstance(v, str)
        }
    if isinstance(node, list):
        return [_tidy(v) for v in node]
    return node


def json_schema(kind: str) -> dict[str, Any]:
    """JSON Schema of a file kind, with descriptions, units (``unit``), ranges and defaults.

    Keys, types, ranges, caps and shape-specific keys are in the schema; checks that span
    several keys (a course's geometry, a profile's lean limits) only the loader makes.
    """
    _, _, title = KINDS[kind]
    body = _tidy(model_of(kind).model_json_schema(mode="validation"))
    defs = body.pop("$defs", {})
    return {
        "$schema": SCHEMA_DIALECT,
        "$id": f"urn:pure-courses:{kind}",
        "title": title,
        **_inline(body, defs),
    }


def _inline(node: Any, defs: dict[str, Any]) -> Any:
    """Replace each ``$ref`` by its definition (the models nest, never recurse): one readable
    tree where every key's description, unit and range sit with the key."""
    if isinstance(node, dict):
        ref = node.get("$ref")
        if isinstance(ref, str) and ref.startswith("#/$defs/"):
            target = _inline(defs[ref.removeprefix("#/$defs/")], defs)
            rest = {k: _inline(v, defs) for k, v in node.items() if k != "$ref"}
            return {**target, **rest}
        return {k: _inline(v, defs) for k, v in node.items()}
    if isinstance(node, list):
        return [_inline(v, defs) for v in node]
    return node


def course_json_schema() -> dict[str, Any]:
    """JSON Schema of a course file (see :func:`json_schema`).

    Examples
    --------
    >>> schema = course_json_schema()
    >>> schema["required"]
    ['name', 'arena', 'start', 'route', 'goal']
    """
    return json_schema("course")


def schema_text(kind: str) -> str:
    """The committed form of a schema: 2-space JSON, UTF-8, one trailing newline."""
    import json

    return json.dumps(json_schema(kind), indent=2, ensure_ascii=False) + "\n"


def write_schemas(directory: str) -> list[str]:
    """Write ``KIND.schema.json`` for every kind into ``directory``; return the paths.

    ``python -m pure_courses.config.schemas schemas/`` regenerates the repository's copies.
    """
    from pathlib import Path

    out = []
    for kind in KINDS:
        path = Path(directory) / f"{kind}.schema.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(schema_text(kind), encoding="utf-8")
        out.append(str(path))
    return out


if __name__ == "__main__":
    import sys

    for written in write_schemas(sys.argv[1] if len(sys.argv) > 1 else "schemas"):
        print(written)
