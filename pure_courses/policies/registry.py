"""Rider policies by name, so YAML, the CLI and batch specs pick them by string.

One table, :data:`POLICIES`: a name → ``"module:Class"`` entry point (as Gymnasium's registry),
imported only when that policy is built. The shipped policies are in the table from the start,
so :func:`policy_names` is right before any policy was made; :func:`register_policy` adds a
user's policy to the same table (an entry point string, a class or a factory).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from pure_courses.errors import PureCoursesError
from pure_courses.loop.perception import Policy

__all__ = ["POLICIES", "make_policy", "policy_names", "register_policy"]

Factory = Callable[..., Policy]

POLICIES: dict[str, str | Factory] = {
    "timeline": "pure_courses.policies.timeline:TimelinePolicy",
    "scripted": "pure_courses.policies.scripted:ScriptedPolicy",
    "keyboard": "pure_courses.policies.keyboard:KeyboardPolicy",
    "replay": "pure_courses.recording.replay:ReplayPolicy",
}


def register_policy(name: str, entry_point: str | Factory | None = None):
    """Register a policy under ``name``: ``register_policy("mine", "my_pkg.mod:MyPolicy")``,
    ``register_policy("mine", MyPolicy)``, or as a class decorator ``@register_policy("mine")``
    (which also sets the class's ``name``). Returns the entry point (the decorator's class)."""
    if entry_point is None:

        def deco(cls: type[Policy]) -> type[Policy]:
            cls.name = name
            POLICIES[name] = cls
            return cls

        return deco
    if isinstance(entry_point, str) and entry_point.count(":") != 1:
        raise ValueError(f"entry point {entry_point!r} is not 'module:Class'")
    POLICIES[name] = entry_point
    return entry_point


def policy_names() -> list[str]:
    """The registered policy names, shipped ones first."""
    return list(POLICIES)


def policy_factory(name: str) -> Factory:
    """The class (or factory) registered as ``name``, importing its module if needed."""
    entry = POLICIES.get(name)
    if entry is None:
        raise PureCoursesError(f"unknown rider policy {name!r}; valid: {', '.join(POLICIES)}")
    if not isinstance(entry, str):
        return entry
    module, _, attr = entry.partition(":")
    return getattr(importlib.import_module(module), attr)


def make_policy(name: str, **options) -> Policy:
    """Build a registered policy (``scripted``, ``keyboard``, ``replay``, ``timeline``...)."""
    return policy_factory(name)(**options)
