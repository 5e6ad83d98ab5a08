"""The JSON Schema is valid draft 2020-12, documents every key and agrees with the parser."""

from __future__ import annotations

from typing import Any

import jsonschema
import pytest
import yaml

from pure_courses.course import course_json_schema, parse_course

from .test_course_schema import MINIMAL, SPEC_EXAMPLE


def _properties(schema: dict[str, Any], path: str = "") -> list[tuple[str, dict[str, Any]]]:
    out = []
    for name, prop in schema.get("properties", {}).items():
        out.append((f"{path}.{name}".lstrip("."), prop))
        out += _properties(prop, f"{path}.{name}")
        if isinstance(prop.get("items"), dict):
            out += _properties(prop["items"], f"{path}.{name}[]")
    return out


def test_is_a_valid_draft_2020_12_schema() -> None:
    schema = course_json_schema()
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(schema)


def test_every_property_has_a_description() -> None:
    props = _properties(course_json_schema())
    assert len(props) > 50
    assert [p for p, prop in props if not prop.get("description")] == []
    # units are spelled out where a key has one
    described = dict(props)
    assert "m" in described["hallways[].width"]["description"]
    assert "m/s" in described["projected_obstacles[].speed_mps"]["description"]
    assert "degrees" in described["start.heading_deg"]["description"]


def test_spec_example_and_minimal_course_validate() -> None:
    validator = jsonschema.Draft202012Validator(course_json_schema())
    validator.validate(yaml.safe_load(SPEC_EXAMPLE))
    validator.validate(MINIMAL)


def test_schema_defaults_are_the_parser_defaults() -> None:
    schema = course_json_schema()
    course = parse_course(MINIMAL)
    props = schema["properties"]
    assert props["time_limit_s"]["default"] == course.time_limit_s
    assert props["footprint_m"]["default"] == course.footprint_m
    assert props["finish"]["default"] == course.finish
    assert props["route_heading"]["default"] == course.route_heading
    penalties = props["scoring"]["properties"]["penalties"]["properties"]
    assert {k: v["default"] for k, v in penalties.items()} == course.scoring.penalties.to_dict()
    scoring = props["scoring"]["properties"]
    assert scoring["braking_lane_m"]["default"] == course.scoring.braking_lane_m
    assert scoring["stop_speed_mps"]["default"] == course.scoring.stop_speed_mps


@pytest.mark.parametrize(
    "obstacle",
    [
        {"shape": "box", "center": [1, 1], "radius": 0.3},
        {"shape": "circle", "center": [1, 1]},
        {"shape": "polygon", "center": [1, 1], "points": [[0, 0], [1, 0], [0, 1]]},
    ],
)
def test_shape_specific_keys(obstacle: dict[str, Any]) -> None:
    validator = jsonschema.Draft202012Validator(course_json_schema())
    assert list(validator.iter_errors({**MINIMAL, "static_obstacles": [obstacle]}))
    with pytest.raises(Exception, match="static_obstacles\\[0\\]"):
        parse_course({**MINIMAL, "static_obstacles": [obstacle]})
