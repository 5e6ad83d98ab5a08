"""Whatever a course file holds, loading it gives a Course or one ConfigError line, never a crash."""

from __future__ import annotations

import copy
from typing import Any

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from pure_courses.course import Course, parse_course
from pure_courses.errors import ConfigError

from .test_course_schema import SPEC_EXAMPLE

BASE = yaml.safe_load(SPEC_EXAMPLE)

_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-10, 10),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)
_values = st.recursive(
    _scalars,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=8,
)


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, (*prefix, i))
    return out


PATHS = _paths(BASE)


@settings(max_examples=400, deadline=None)
@given(st.sampled_from(PATHS), _values, st.booleans())
@pytest.mark.slow
def test_any_single_mutation_is_handled(path: tuple, value: Any, delete: bool) -> None:
    data = copy.deepcopy(BASE)
    parent = data
    for step in path[:-1]:
        parent = parent[step]
    if delete:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    try:
        course = parse_course(data, "fuzz.yaml")
    except ConfigError as err:
        message = str(err)
        assert message.startswith("fuzz.yaml: ") and "\n" not in message
    else:
        assert isinstance(course, Course)


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=200))
@pytest.mark.slow
def test_any_text_is_handled(text: str) -> None:
    from pure_courses.config.reader import parse_yaml

    try:
        data = parse_yaml(text, "fuzz.yaml").data
        if isinstance(data, dict):
            parse_course(data, "fuzz.yaml", text)
    except ConfigError as err:
        assert "\n" not in str(err)
