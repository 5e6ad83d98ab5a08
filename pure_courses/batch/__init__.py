"""Headless batch scoring (SPEC.md §12): courses × riders × schemes × sensitivities × seeds.

A batch spec (YAML, or built from CLI options) expands to :class:`~pure_courses.runner.RunSpec`
runs. Each run is seeded from its own parameters (:func:`derive_seed`), so results do not depend
on the number of workers or their order. Runs execute in worker processes (local) or on a Ray
cluster; every finished run is appended at once to ``DIR/results.csv`` (the source of truth,
flushed per row) and ``DIR/results.parquet`` is rewritten from it (at most once a second while
running, and at the end or on interrupt), so an interrupted batch loses at most the runs in
flight and ``--resume`` skips the runs already in the CSV. A run that raises becomes a row with
``status = error`` and its message; the batch goes on.

Spec format::

    courses: [courses/*.yaml]            # paths, globs or shipped names
    riders: [nominal, mwcu-novice]       # profile names or paths
    schemes:
      hacs3: {nu_p: [0.2, 0.4, 0.6], nu_i: [0.0, 0.1]}
      hics1: {nu: [0.2, 0.5, 0.8]}
      baseline: {}
    seeds: 3
    policy: scripted

The package: :mod:`~pure_courses.batch.spec` (specs and their expansion),
:mod:`~pure_courses.batch.executors` (workers, Ray, :func:`run_batch`) and
:mod:`~pure_courses.batch.store` (results.csv and results.parquet).
"""

from __future__ import annotations

import sys
from typing import Any

from pure_courses.batch.executors import (
    BatchOutcome,
    execute,
    run_batch,
)
from pure_courses.batch.spec import (
    MAX_JOBS,
    MAX_RUNS,
    MAX_RUNS_LIMIT,
    BatchSpec,
    batch_size,
    check_size,
    derive_seed,
    expand,
    load_batch_spec,
    parse_sweep,
    preflight,
    spec_from_options,
)
from pure_courses.batch.store import (
    COLUMNS,
    INFRACTION_COLUMNS,
    ResultsStore,
)

__all__ = [
    "COLUMNS",
    "INFRACTION_COLUMNS",
    "MAX_JOBS",
    "MAX_RUNS",
    "MAX_RUNS_LIMIT",
    "BatchOutcome",
    "BatchSpec",
    "ResultsStore",
    "batch_size",
    "check_size",
    "derive_seed",
    "execute",
    "expand",
    "load_batch_spec",
    "parse_sweep",
    "preflight",
    "run_batch",
    "spec_from_options",
]


class _CallableModule(type(sys.modules[__name__])):
    """``pure_courses.batch(...)`` is the API's :func:`pure_courses.api.batch` even once this
    module, which shares its name, has been imported (an import sets the package attribute)."""

    def __call__(self, *args: Any, **kwargs: Any):
        from pure_courses.api import batch

        return batch(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
