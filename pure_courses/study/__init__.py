"""Braking study (SPEC §14): the rider's optimal torso torque to stop from a cruise, by direct
collocation (CasADi + IPOPT), per hands-free scheme and sensitivity.

Modules: :mod:`~pure_courses.study.symbolic` (the closed loop in CasADi symbols),
:mod:`~pure_courses.study.braking_data` (settings, bounds, results),
:mod:`~pure_courses.study.braking` (the optimal control problem), :mod:`~pure_courses.study.sweep`
(continuation chains in worker processes), :mod:`~pure_courses.study.crosscheck` (the cross-check
through the time-stepping simulator), :mod:`~pure_courses.study.report` (CSV, table, plot),
:mod:`~pure_courses.study.options` (argument parsing) and :mod:`~pure_courses.study.cli`.

CasADi is an optional dependency (``pip install 'pure-courses[study]'``): the names that need it
are imported on first use, so ``pure_courses.study.cli`` and ``options`` load without it.
"""

from __future__ import annotations

import importlib
from typing import Any

from pure_courses.study.options import (
    DEFAULT_GRID,
    STUDY_SCHEMES,
    StudyError,
    parse_grid,
    parse_schemes,
)

__all__ = [
    "DEFAULT_GRID",
    "PUBLISHED",
    "STUDY_SCHEMES",
    "BrakingProblem",
    "ConditionResult",
    "Cruise",
    "ReplayResult",
    "RiderBounds",
    "StudyConfig",
    "StudyError",
    "StudyResult",
    "Trajectory",
    "Trends",
    "parse_grid",
    "parse_schemes",
    "replay",
    "run_study",
    "solve_chain",
    "table_markdown",
    "trends",
    "write_outputs",
]

_LAZY = {
    "BrakingProblem": "braking",
    "ConditionResult": "braking",
    "Cruise": "braking",
    "ReplayResult": "crosscheck",
    "RiderBounds": "braking",
    "StudyConfig": "braking",
    "StudyResult": "sweep",
    "Trajectory": "braking",
    "replay": "crosscheck",
    "run_study": "sweep",
    "solve_chain": "sweep",
    "PUBLISHED": "report",
    "Trends": "report",
    "table_markdown": "report",
    "trends": "report",
    "write_outputs": "report",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'pure_courses.study' has no attribute {name!r}")
    return getattr(importlib.import_module(f"pure_courses.study.{module}"), name)
