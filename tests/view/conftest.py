"""Fixtures of the view tests: simulations with a keyboard rider, headless sessions."""

from __future__ import annotations

import math

import pygame
import pytest

from pure_courses.body import load_profile
from pure_courses.course import load_course
from pure_courses.loop.sim import Simulation
from pure_courses.paths import courses_dir
from pure_courses.policies import make_policy


def keyboard_policy(script=None):
    """The keyboard rider (SPEC.md §6.3), fed by a key script and by pygame key events."""
    return make_policy("keyboard", key_script=script)


@pytest.fixture
def make_sim():
    """``make_sim(course_name, script=None, scheme="hacs3", **sens)`` with the nominal rider."""

    def make(course="hallway-forward", script=None, scheme="hacs3", seed=0, **sens):
        course_obj = load_course(courses_dir() / f"{course}.yaml")
        profile = load_profile("nominal")
        return Simulation(course_obj, profile, keyboard_policy(script), scheme, sens, seed=seed)

    return make


@pytest.fixture
def pygame_display():
    """pygame's display (SDL dummy driver, from tests/conftest.py) for event queues."""
    pygame.display.init()
    pygame.font.init()
    pygame.event.clear()
    yield
    if pygame.display.get_init():
        pygame.event.clear()


def forward_distance(sim, frames) -> float:
    """Distance [m] travelled along the start heading."""
    start = sim.course.start
    last = frames[-1]
    c, s = math.cos(start.heading_rad), math.sin(start.heading_rad)
    return (last.x - start.x) * c + (last.y - start.y) * s


class Frames:
    """Observer that keeps every frame."""

    def __init__(self):
        self.frames = []

    def on_start(self, sim):
        self.frames = []

    def on_frame(self, frame):
        self.frames.append(frame)


@pytest.fixture
def helpers():
    """Helpers the test modules share (importlib import mode: conftest is not importable)."""
    import types

    return types.SimpleNamespace(
        Frames=Frames, forward_distance=forward_distance, keyboard_policy=keyboard_policy
    )
