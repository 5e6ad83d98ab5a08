"""The pygame-ce view (SPEC.md §13): a renderer of frames and the interactive practice mode.

The renderer (:mod:`pure_courses.view.render`) is an adapter on the loop's frames, as pymunk's
``pygame_util`` is on its space: the simulation never imports it. :mod:`pure_courses.view.practice`
runs the real-time loop with the keyboard rider; :mod:`pure_courses.cli.practice` declares the
``practice`` command. Nothing here imports pygame at import time, so ``pure-courses --help`` stays
fast; the names below are loaded on first use.
"""

from __future__ import annotations

import importlib
import os
from typing import Any

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # no banner on the terminal

__all__ = [
    "Camera",
    "HudState",
    "PracticeSession",
    "Renderer",
    "SnapshotObserver",
    "SnapshotRequest",
    "parse_snapshot_spec",
]

_WHERE = {
    "Camera": "pure_courses.view.camera",
    "HudState": "pure_courses.view.render",
    "Renderer": "pure_courses.view.render",
    "SnapshotObserver": "pure_courses.view.snapshot",
    "SnapshotRequest": "pure_courses.view.snapshot",
    "parse_snapshot_spec": "pure_courses.view.snapshot",
    "PracticeSession": "pure_courses.view.practice",
}


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'pure_courses.view' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
