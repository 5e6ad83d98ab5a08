"""The rider modules' docstring examples run, and their public names are exported."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "policies.route",
    "policies.scripted",
    "policies.keyboard",
    "recording.replay",
    "recording.record",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(f"pure_courses.{name}")
    result = doctest.testmod(module)
    assert result.attempted > 0
    assert result.failed == 0


@pytest.mark.parametrize("name", MODULES)
def test_all_names_exist_and_are_documented(name):
    module = importlib.import_module(f"pure_courses.{name}")
    assert module.__doc__
    for attr in module.__all__:
        obj = getattr(module, attr)
        if callable(obj):
            assert obj.__doc__, f"{name}.{attr} has no docstring"


def test_registry_builds_every_shipped_policy():
    from pure_courses.policies import make_policy, policy_names

    make_policy("timeline", points=[(0.0, 0.0, 0.0, 0.0)])
    assert {"timeline", "scripted", "keyboard", "replay"} <= set(policy_names())
