"""``pure_courses/Course-v0`` in gymnasium's registry, without importing gymnasium for it.

``import pure_courses`` must stay light (the CLI imports it), and gymnasium has no plugin entry
points since 1.0: so the environment is registered at once when gymnasium is already imported,
else by a one-shot import hook right after gymnasium's own import finishes.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import sys
import warnings

__all__ = ["ENV_ID", "install", "register"]

ENV_ID = "pure_courses/Course-v0"
ENTRY_POINT = "pure_courses.env:CourseEnv"


def register() -> None:
    """Register :data:`ENV_ID` (idempotent)."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT)


def install() -> None:
    """Register now if gymnasium is loaded, else when it is."""
    if "gymnasium" in sys.modules:
        _safe_register()
    elif not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())


def _safe_register() -> None:
    try:
        register()
    except Exception as err:  # a broken gymnasium must not break importing it or this package
        warnings.warn(f"pure_courses: could not register {ENV_ID}: {err}", stacklevel=2)


class _Loader(importlib.abc.Loader):
    """gymnasium's own loader, then the registration."""

    def __init__(self, loader):
        self._loader = loader

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module) -> None:
        self._loader.exec_module(module)
        _safe_register()

    def __getattr__(self, name):  # resource readers and the like
        return getattr(self._loader, name)


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        if fullname != "gymnasium":
            return None
        sys.meta_path[:] = [f for f in sys.meta_path if f is not self]  # one shot
        spec = importlib.util.find_spec(fullname)
        if spec is not None and spec.loader is not None:
            spec.loader = _Loader(spec.loader)
        return spec
