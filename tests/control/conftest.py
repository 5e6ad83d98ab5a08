"""Helpers to ride the closed loop with simple rider inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pure_courses.body import load_profile
from pure_courses.loop.closed_loop import ClosedLoop, LoopConfig

DT = 0.005


def ride(loop: ClosedLoop, seconds: float, lean_f=0.0, lean_l=0.0, twist=0.0, f_ext=(0.0, 0.0)):
    """Step ``loop`` for ``seconds``; each input is a constant [rad] or a function of the loop.

    Returns a dict of arrays sampled every step: t, v_f, v_l, theta_f, zeta_f, tau_p_f, psi,
    psi_dot, x, y, motors_peak, tau_R_f, tau_R_active_f, zeta_l.
    """

    def val(u):
        return u(loop) if callable(u) else u

    rows = []
    for _ in range(round(seconds / loop.config.dt)):
        loop.step(val(lean_f), val(lean_l), val(twist), *f_ext)
        rows.append(
            (
                loop.t,
                loop.r * loop.x_f[3],
                loop.r * loop.x_l[3],
                loop.x_f[1],
                loop.x_f[2],
                loop.sensors.tau_p_f,
                loop.psi,
                loop.psi_dot,
                loop.pos_x,
                loop.pos_y,
                max(abs(m) for m in loop.motors),
                loop.torso.tau_R_f,
                loop.torso.tau_R_active_f,
                loop.x_l[2],
                loop.plane_f.e,
            )
        )
    names = (
        "t v_f v_l theta_f zeta_f tau_p_f psi psi_dot x y motors_peak tau_R_f tau_R_active_f"
        " zeta_l e_f"
    ).split()
    arr = np.array(rows)
    return {n: arr[:, i] for i, n in enumerate(names)}


@pytest.fixture(scope="session")
def nominal():
    return load_profile("nominal")


@pytest.fixture
def make_loop(nominal):
    def make(scheme="baseline", profile=None, config=None, **sens):
        return ClosedLoop(
            profile or nominal, scheme, sensitivities=sens, config=config or LoopConfig()
        )

    return make


def deg(x):
    return math.radians(x)


def speed_controller(target_mps, gain_rad_per_mps=0.5, lo=-0.2, hi=0.35):
    """A simple rider: lean proportional to the speed error (for reaching a cruise)."""

    def lean(loop):
        return min(hi, max(lo, deg(4.0) + gain_rad_per_mps * (target_mps - loop.r * loop.x_f[3])))

    return lean
