"""Frames to Arrow columns for ``send_columns``: the numbers of a chunk, the plotted series.

Each frame gives a tuple of numbers (:func:`row`: keeping these rather than the frames spares the
garbage collector); a chunk of them becomes one ``(rows, len(FIELDS))`` float array, and every
plotted entity of :data:`SERIES` is a slice of it, scaled to display units. The SDK's archetype helpers
(``rr.Scalars.columns`` ...) convert through Python objects, one row or strip at a time; here the
Arrow arrays are built from numpy in one go, with the SDK's own component descriptors and types,
so a chunk costs about one ``send_columns`` call per entity and nothing per row.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr

from pure_courses.telemetry import entities as E
from pure_courses.telemetry.entities import BLUE, CYAN, GREEN, GREY, ORANGE, PURPLE, RED, RGB

__all__ = [
    "ARROW_ORIGINS",
    "ARROW_VECTORS",
    "BOX_CENTERS",
    "CLEARANCE",
    "COLUMN",
    "DEG",
    "ELLIPSOID_CENTERS",
    "FIELDS",
    "SCALARS",
    "SERIES",
    "STRIPS",
    "Series",
    "ns",
    "row",
    "scalar_column",
    "strip_column",
    "times",
    "vec3_column",
    "xyz",
]

DEG = 180.0 / math.pi  # [deg/rad]

FIELDS = (
    *("step", "t", "x", "y", "psi", "speed", "speed_cmd", "psi_dot", "twist", "clearance"),
    *("theta_f", "zeta_f", "theta_l", "zeta_l"),
    *("lean_target_f", "lean_target_l", "twist_target", "tau_R_f", "tau_R_l", "tau_p_f", "tau_p_l"),
    *("tau_f", "tau_l", "tau_z", "m1", "m2", "m3", "f_wall_f", "f_wall_l"),
)
"""What a frame contributes to a chunk (SI units, as in :class:`~pure_courses.sim.Frame`)."""

COLUMN = {name: i for i, name in enumerate(FIELDS)}
"""Column of each field in a chunk's array."""


def row(f: Any) -> tuple[float, ...]:
    """One frame as the numbers of :data:`FIELDS` (same order)."""
    pf, pl = f.plane_f, f.plane_l  # [phi, theta, zeta, phi_dot, theta_dot, zeta_dot]
    # fmt: off
    return (
        f.step, f.t, f.x, f.y, f.psi, f.speed, f.speed_cmd, f.psi_dot, f.twist, f.clearance,
        pf[1], pf[2], pl[1], pl[2],
        *f.target,
        *f.tau_R,
        *f.tau_p,
        *f.tau,
        *f.motors,
        *f.f_wall,
    )
    # fmt: on


@dataclass(frozen=True)
class Series:
    """A plotted entity: fields of :data:`FIELDS`, one scalar instance each, times ``scale``."""

    path: str
    fields: tuple[str, ...]
    names: tuple[str, ...]
    colors: tuple[RGB, ...]
    scale: float = 1.0

    @property
    def index(self) -> list[int]:
        """Columns of the fields in a chunk's array."""
        return [COLUMN[f] for f in self.fields]


def _plane_series(plane: str, s: str) -> list[Series]:
    return [
        Series(
            f"plots/{plane}/angles_deg",
            (f"theta_{s}", f"zeta_{s}", f"lean_target_{s}"),
            ("tilt θ", "lean ζ", "lean target"),
            (BLUE, ORANGE, GREY),
            DEG,
        ),
        Series(
            f"plots/{plane}/moments_nm",
            (f"tau_p_{s}", f"tau_R_{s}", f"tau_{s}"),
            ("interaction τ_p", "hip τ_R", "drivetrain τ"),
            (PURPLE, ORANGE, BLUE),
        ),
    ]


SERIES: tuple[Series, ...] = (
    Series(E.SPEED, ("speed", "speed_cmd"), ("speed", "command speed"), (BLUE, ORANGE)),
    *_plane_series("sagittal", "f"),
    *_plane_series("frontal", "l"),
    Series(
        "plots/yaw/twist_deg",
        ("twist", "twist_target"),
        ("twist δ", "twist target"),
        (ORANGE, GREY),
        DEG,
    ),
    Series("plots/yaw/heading_deg", ("psi",), ("heading ψ",), (BLUE,), DEG),
    Series("plots/yaw/rate_deg_s", ("psi_dot",), ("yaw rate",), (BLUE,), DEG),
    Series("plots/yaw/torque_nm", ("tau_z",), ("spin torque τ_z",), (PURPLE,)),
    Series(
        "plots/drivetrain/motors_nm",
        ("m1", "m2", "m3"),
        ("motor 1", "motor 2", "motor 3"),
        (BLUE, ORANGE, GREEN),
    ),
    Series(
        "plots/contact/wall_force_n", ("f_wall_f", "f_wall_l"), ("forward", "left"), (RED, PURPLE)
    ),
)
"""Every time series logged each step (200 Hz): one entity each, one named instance per field."""

CLEARANCE = Series(E.CLEARANCE, ("clearance",), ("clearance",), (CYAN,))
"""Logged with the map poses (50 Hz): the loop measures the clearance every 4th step only."""


# --- Arrow columns ----------------------------------------------------------------------------


def xyz(points: Sequence[Sequence[float]] | np.ndarray, z: float) -> np.ndarray:
    """Floor points ``(x, y)`` [m] lifted to ``(x, y, z)``."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.column_stack([p, np.full(len(p), z)])


def ns(t: float) -> int:
    """Seconds to whole nanoseconds (the resolution of the ``sim_time`` timeline)."""
    return round(t * 1e9)


def times(stamps_ns: np.ndarray | Sequence[int]) -> rr.TimeColumn:
    """The ``sim_time`` column of rows at ``stamps_ns`` [ns]."""
    stamps = np.asarray(stamps_ns, dtype=np.int64).astype("timedelta64[ns]")
    return rr.TimeColumn(E.TIMELINE, duration=stamps)


class _Arrow:
    """A ready Arrow array as a component batch (``ComponentBatchLike``)."""

    __slots__ = ("array",)

    def __init__(self, array: pa.Array):
        self.array = array

    def as_arrow_array(self) -> pa.Array:
        return self.array


def _descriptor(columns: Any, component: str | None = None) -> rr.ComponentDescriptor:
    for column in columns:
        descriptor = column.component_descriptor()
        if component is None or descriptor.component == component:
            return descriptor
    raise LookupError(component)


_ORIGIN = [[0.0, 0.0, 0.0]]
_ARROWS = rr.Arrows3D.columns(origins=_ORIGIN, vectors=[[1.0, 0.0, 0.0]])
SCALARS = _descriptor(rr.Scalars.columns(scalars=[0.0]))
ELLIPSOID_CENTERS = _descriptor(rr.Ellipsoids3D.columns(centers=_ORIGIN))
BOX_CENTERS = _descriptor(rr.Boxes3D.columns(centers=_ORIGIN))
ARROW_ORIGINS = _descriptor(_ARROWS, "Arrows3D:origins")
ARROW_VECTORS = _descriptor(_ARROWS, "Arrows3D:vectors")
STRIPS = _descriptor(rr.LineStrips3D.columns(strips=[_ORIGIN]))
_VEC3 = rr.components.Translation3DBatch(_ORIGIN).as_arrow_array().type
_STRIP = rr.components.LineStrip3DBatch([_ORIGIN]).as_arrow_array().type


def _vec3(points: np.ndarray) -> pa.Array:
    flat = pa.array(np.ascontiguousarray(points, dtype=np.float32).reshape(-1))
    return pa.FixedSizeListArray.from_arrays(flat, type=_VEC3)


def _offsets(n: int, per_row: int = 1) -> np.ndarray:
    return np.arange(0, n * per_row + 1, per_row, dtype=np.int32)


def scalar_column(values: np.ndarray) -> rr.ComponentColumn:
    """``(rows, k)`` values as a Scalars column of ``k`` instances per row."""
    n, k = values.shape
    batch = _Arrow(pa.array(np.ascontiguousarray(values, dtype=np.float64).reshape(-1)))
    return rr.ComponentColumn(SCALARS, batch, offsets=_offsets(n, k))


def vec3_column(descriptor: rr.ComponentDescriptor, points: np.ndarray) -> rr.ComponentColumn:
    """One 3-D vector per row (centres, origins, vectors: ``descriptor`` says which)."""
    return rr.ComponentColumn(descriptor, _Arrow(_vec3(points)), offsets=_offsets(len(points)))


def strip_column(points: np.ndarray, ranges: Sequence[tuple[int, int]]) -> rr.ComponentColumn:
    """One line strip per row: ``points[start:end]`` for each ``(start, end)`` of ``ranges``."""
    index = np.concatenate([np.arange(a, b) for a, b in ranges])
    lengths = np.array([b - a for a, b in ranges], dtype=np.int32)
    offsets = pa.array(np.concatenate(([0], np.cumsum(lengths))).astype(np.int32))
    strips = pa.ListArray.from_arrays(offsets, _vec3(points[index]), type=_STRIP)
    return rr.ComponentColumn(STRIPS, _Arrow(strips), offsets=_offsets(len(ranges)))
