"""Shared fixtures of the braking-study tests: the studies are solved once per session."""

from __future__ import annotations

import pytest

pytest.importorskip("casadi")

from pure_courses.body import load_profile
from pure_courses.study.braking_data import StudyConfig
from pure_courses.study.sweep import run_study


@pytest.fixture(scope="session")
def nominal():
    return load_profile("nominal")


@pytest.fixture(scope="session")
def full_study(nominal):
    """The published study: 3 schemes x 11 sensitivities, default formulation (2 workers)."""
    return run_study(profile=nominal, jobs=2)


@pytest.fixture(scope="session")
def coarse_study(nominal):
    """A coarse grid: 4 nodes per second, sensitivities 0, 0.5, 1."""
    return run_study(
        grid=(0.0, 0.5, 1.0), profile=nominal, config=StudyConfig(nodes_per_second=4), jobs=1
    )
