"""Rider policies registered by name, so YAML, the CLI and batch specs pick them by string."""

from __future__ import annotations

from collections.abc import Callable

from pure_courses.errors import PureCoursesError
from pure_courses.rider.perception import Policy

__all__ = ["POLICIES", "make_policy", "policy_names", "register_policy"]

POLICIES: dict[str, Callable[..., Policy]] = {}


def register_policy(name: str) -> Callable[[type[Policy]], type[Policy]]:
    """Class decorator: register a :class:`Policy` subclass under ``name``."""

    def deco(cls: type[Policy]) -> type[Policy]:
        cls.name = name
        POLICIES[name] = cls
        return cls

    return deco


def policy_names() -> list[str]:
    return list(POLICIES)


def make_policy(name: str, **options) -> Policy:
    """Build a registered policy (``scripted``, ``keyboard``, ``replay``, ``timeline``...)."""
    _load_builtin()
    factory = POLICIES.get(name)
    if factory is None:
        raise PureCoursesError(f"unknown rider policy {name!r}; valid: {', '.join(POLICIES)}")
    return factory(**options)


def _load_builtin() -> None:
    """Import the modules that register the shipped policies (lazily, avoiding import cycles)."""
    import importlib

    for module in ("timeline", "scripted", "keyboard", "replay"):
        try:
            importlib.import_module(f"pure_courses.rider.{module}")
        except ModuleNotFoundError as err:
            if err.name != f"pure_courses.rider.{module}":
                raise
