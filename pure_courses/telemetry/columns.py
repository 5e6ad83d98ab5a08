"""The numbers a frame contributes to a recording, and the plotted series made of them.

Each frame gives the numbers of :data:`FIELDS` (SI units); the sink keeps them in one flat
``array('d')`` per send, which becomes a ``(rows, len(FIELDS))`` float array, and every plotted
entity of :data:`SERIES` is a slice of it, scaled to display units, sent with
``rr.send_columns`` (:mod:`~pure_courses.telemetry.rerun`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from pure_courses.telemetry import entities as E
from pure_courses.telemetry.entities import BLUE, CYAN, GREEN, GREY, ORANGE, PURPLE, RED, RGB

__all__ = ["CLEARANCE", "COLUMN", "DEG", "FIELDS", "MOTORS", "SERIES", "Series", "ns", "xyz"]

FIELDS = (
    *("step", "t", "x", "y", "psi", "speed", "speed_cmd", "psi_dot", "twist", "clearance"),
    *("theta_f", "zeta_f", "theta_l", "zeta_l"),
    *("lean_target_f", "lean_target_l", "twist_target", "tau_R_f", "tau_R_l", "tau_p_f", "tau_p_l"),
    *("tau_f", "tau_l", "tau_z", "m1", "m2", "m3", "f_wall_f", "f_wall_l"),
)
"""What a frame contributes to a send (SI units, as in :class:`~pure_courses.loop.sim.Frame`)."""

COLUMN = {name: i for i, name in enumerate(FIELDS)}
"""Column of each field in a send's array."""

DEG = 180.0 / math.pi  # [deg/rad]


@dataclass(frozen=True)
class Series:
    """A plotted entity: fields of :data:`FIELDS`, one scalar instance each, times its scale
    (``scales``: one per field, or one for all)."""

    path: str
    fields: tuple[str, ...]
    names: tuple[str, ...]
    colors: tuple[RGB, ...]
    scales: tuple[float, ...] = (1.0,)

    @cached_property
    def index(self) -> list[int]:
        """Columns of the fields in a send's array."""
        return [COLUMN[f] for f in self.fields]

    @cached_property
    def scale(self) -> np.ndarray:
        """The factor of each field (display units)."""
        return np.broadcast_to(np.asarray(self.scales, dtype=np.float64), (len(self.fields),))


def _plane_series(plane: str, s: str) -> tuple[Series, Series]:
    """The plane's angles [deg] and moments [N m]: two entities, so each plot has one unit."""
    return (
        Series(
            f"plots/{plane}/angles_deg",
            (f"theta_{s}", f"zeta_{s}", f"lean_target_{s}"),
            ("tilt θ", "lean ζ", "lean target"),
            (BLUE, ORANGE, GREY),
            (DEG,),
        ),
        Series(
            f"plots/{plane}/moments_nm",
            (f"tau_p_{s}", f"tau_R_{s}", f"tau_{s}"),
            ("interaction τ_p", "hip τ_R", "drivetrain τ"),
            (PURPLE, RED, GREEN),
        ),
    )


SERIES: tuple[Series, ...] = (
    Series(E.SPEED, ("speed", "speed_cmd"), ("speed", "command speed"), (BLUE, ORANGE)),
    *_plane_series("sagittal", "f"),
    *_plane_series("frontal", "l"),
    Series(
        f"{E.YAW}/angles_deg",
        ("twist", "twist_target", "psi"),
        ("twist δ", "twist target", "heading ψ"),
        (ORANGE, GREY, BLUE),
        (DEG,),
    ),
    Series(f"{E.YAW}/rate_deg_s", ("psi_dot",), ("yaw rate",), (CYAN,), (DEG,)),
    Series(f"{E.YAW}/torque_nm", ("tau_z",), ("spin torque τ_z",), (PURPLE,)),
    Series(E.WALL_FORCE, ("f_wall_f", "f_wall_l"), ("forward", "left"), (RED, PURPLE)),
)
"""Every time series logged each step (200 Hz) but the motors (:data:`MOTORS`): one entity
each, one named instance per field. One entity per plot (one unit each)."""

MOTORS = Series(
    E.DRIVETRAIN,
    ("m1", "m2", "m3"),
    ("motor 1", "motor 2", "motor 3", "+limit", "−limit"),
    (BLUE, ORANGE, GREEN, RED, RED),
)
"""The motor torques [N m] (200 Hz) and, in the same rows, the motor limit as two more
instances (+limit, −limit): the names and colours cover all five."""

CLEARANCE = Series(E.CLEARANCE, ("clearance",), ("clearance",), (CYAN,))
"""Logged with the map poses (50 Hz): the loop measures the clearance every 4th step only."""


def xyz(points: Sequence[Sequence[float]] | np.ndarray, z: float) -> np.ndarray:
    """Floor points ``(x, y)`` [m] lifted to ``(x, y, z)``."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.column_stack([p, np.full(len(p), z)])


def ns(t: float) -> int:
    """Seconds to whole nanoseconds (the resolution of the ``sim_time`` timeline)."""
    return round(t * 1e9)
