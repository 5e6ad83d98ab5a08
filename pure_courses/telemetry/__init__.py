"""Telemetry: runs to Rerun (SPEC.md §11) — a sink on the loop's frames, a blueprint, properties.

* :func:`attach_rerun` / :class:`RerunSink` (:mod:`~pure_courses.telemetry.rerun`): record a
  :class:`~pure_courses.loop.sim.Simulation` to ``PATH.rrd``, a spawned viewer (``spawn``, bound to
  127.0.0.1) or a running one (``connect[=ADDR]``).
* :mod:`~pure_courses.telemetry.entities`: entity paths and the ``sim_time`` timeline.
* :mod:`~pure_courses.telemetry.blueprint`: the default layout (map fitted to the course, score
  card beside it, plots by plane, logs).
* :mod:`~pure_courses.telemetry.properties`: what makes a file explain itself.
* :mod:`~pure_courses.telemetry.cli`: ``pure-courses replay`` and the ``--rerun`` arguments.

A recording uses the documented API of rerun-sdk only (``rr.RecordingStream``,
``rr.send_columns``, ``rerun.blueprint``; the supported versions are in ``pyproject.toml`` and
``docs/rerun.md``). Nothing here imports ``rerun`` until a sink is made; the physics and control
core imports none of it.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from pure_courses.telemetry.viewer import RerunTarget, parse_target

if TYPE_CHECKING:
    from pure_courses.telemetry.blueprint import make_blueprint
    from pure_courses.telemetry.properties import read_properties, recording_properties
    from pure_courses.telemetry.rerun import RerunSink, attach_rerun

__all__ = [
    "RerunSink",
    "RerunTarget",
    "attach_rerun",
    "make_blueprint",
    "parse_target",
    "read_properties",
    "recording_properties",
]

_LAZY = {
    "RerunSink": "pure_courses.telemetry.rerun",
    "attach_rerun": "pure_courses.telemetry.rerun",
    "make_blueprint": "pure_courses.telemetry.blueprint",
    "read_properties": "pure_courses.telemetry.properties",
    "recording_properties": "pure_courses.telemetry.properties",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(module), name)
