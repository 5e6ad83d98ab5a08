"""The policy registry: one name → entry-point table, right before any policy is built."""

from __future__ import annotations

import pytest

from pure_courses.errors import PureCoursesError
from pure_courses.loop.perception import Policy
from pure_courses.policies import registry

SHIPPED = ["timeline", "scripted", "keyboard", "replay"]


def test_the_shipped_policies_are_named_before_first_use():
    # The table holds entry-point strings: naming a policy imports nothing.
    assert registry.policy_names()[:4] == SHIPPED
    assert all(isinstance(registry.POLICIES[name], str) for name in SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_every_entry_point_is_a_policy_of_that_name(name):
    cls = registry.policy_factory(name)
    assert issubclass(cls, Policy)
    assert cls.name == name


def test_a_user_policy_registers_in_the_same_table(monkeypatch):
    monkeypatch.setattr(registry, "POLICIES", dict(registry.POLICIES))

    @registry.register_policy("still")
    class Still(Policy):
        def decide(self, p):
            return (0.0, 0.0, 0.0)

    registry.register_policy("still-too", "pure_courses.policies.timeline:TimelinePolicy")
    assert registry.policy_names()[-2:] == ["still", "still-too"]
    assert isinstance(registry.make_policy("still"), Still)
    assert Still.name == "still"
    built = registry.make_policy("still-too", points=[(0.0, 0.1, 0.0, 0.0)])
    assert type(built).__name__ == "TimelinePolicy"
    with pytest.raises(ValueError, match="module:Class"):
        registry.register_policy("bad", "pure_courses.policies.timeline.TimelinePolicy")


def test_an_unknown_name_lists_the_valid_ones():
    with pytest.raises(PureCoursesError, match=r"unknown rider policy 'nope'; valid: timeline, "):
        registry.make_policy("nope")
