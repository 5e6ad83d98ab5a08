"""Frames to Arrow columns: the plotted series and the column builders.

Each frame gives its numbers (:data:`~pure_courses.telemetry.framerows.FIELDS`, kept packed by
:class:`~pure_courses.telemetry.framerows.FrameRows`); a chunk of them becomes one
``(rows, len(FIELDS))`` float array, and every plotted entity of :data:`SERIES` is a slice of it,
scaled to display units. The SDK's archetype helpers (``rr.Scalars.columns`` ...) convert
through Python objects, one row or strip at a time; here the Arrow arrays are built from numpy
buffers in one go, with the SDK's own component descriptors and types, so a chunk costs about one
native chunk per entity and nothing per row in Python. The arrays are nanoarrow's (the SDK reads
any ``__arrow_c_array__`` object; importing nanoarrow takes ~8 ms, ``pyarrow`` ~30 ms), and the
tests check each builder against the SDK's own batches.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import nanoarrow as na
import numpy as np

from pure_courses.telemetry import entities as E
from pure_courses.telemetry.entities import BLUE, CYAN, GREEN, GREY, ORANGE, PURPLE, RED, RGB
from pure_courses.telemetry.framerows import COLUMN, FIELDS
from pure_courses.telemetry.sdk import descriptor

Array = Any  # an Arrow array (here nanoarrow's; the SDK takes anything with __arrow_c_array__)

__all__ = [
    "ARROW_ORIGINS",
    "ARROW_VECTORS",
    "BOX_CENTERS",
    "CLEARANCE",
    "COLUMN",
    "DEG",
    "DOCUMENT_MEDIA_TYPE",
    "DOCUMENT_TEXT",
    "ELLIPSOID_CENTERS",
    "ELLIPSOID_COLORS",
    "FIELDS",
    "LEVEL",
    "MOTORS",
    "POINT_COLORS",
    "POINT_LABELS",
    "POINT_POSITIONS",
    "SCALARS",
    "SERIES",
    "STRIPS",
    "STRIP_COLORS",
    "STRIP_RADII",
    "STRIP_TYPE",
    "TEXT",
    "VEC3_TYPE",
    "Array",
    "Series",
    "as_rows",
    "color_values",
    "colors",
    "floats",
    "ns",
    "partition",
    "rgba",
    "scalars",
    "strings",
    "strips",
    "texts",
    "times",
    "vec3",
    "vec3s",
    "xyz",
]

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
        """Columns of the fields in a chunk's array."""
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
each, one named instance per field. One entity per plot (one unit each), not per signal: the
SDK's cost is per chunk and per row of each entity (a row id and a time each), hardly per
value."""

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


# --- Arrow columns ----------------------------------------------------------------------------
#
# A chunk is sent as ``{descriptor: list array}`` (one list per row, the row's instances), straight
# to the SDK's native ``send_arrow_chunk`` (:class:`~pure_courses.telemetry.rerun.RerunSink`): the
# arrays are built here from numpy with the SDK's own descriptors and Arrow types, and nothing goes
# through the archetype helpers (``rr.Scalars.columns`` ...), which convert row by row in Python.


def xyz(points: Sequence[Sequence[float]] | np.ndarray, z: float) -> np.ndarray:
    """Floor points ``(x, y)`` [m] lifted to ``(x, y, z)``."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.column_stack([p, np.full(len(p), z)])


def ns(t: float) -> int:
    """Seconds to whole nanoseconds (the resolution of the ``sim_time`` timeline)."""
    return round(t * 1e9)


def times(stamps_ns: np.ndarray | Sequence[int]) -> Array:
    """The ``sim_time`` index of rows at ``stamps_ns`` [ns] (a duration array)."""
    stamps = np.ascontiguousarray(stamps_ns, dtype=np.int64)
    return na.c_array_from_buffers(_DURATION, len(stamps), [None, stamps])


# The SDK's descriptors and Arrow types of what is sent (``tests/telemetry/test_prebuilt.py``
# checks each against the archetypes' own): written out, so a recording needs no ``import rerun``.
SCALARS = descriptor("Scalars", "scalars", "Scalar")
ELLIPSOID_CENTERS = descriptor("Ellipsoids3D", "centers", "Translation3D")
ELLIPSOID_COLORS = descriptor("Ellipsoids3D", "colors", "Color")
BOX_CENTERS = descriptor("Boxes3D", "centers", "Translation3D")
ARROW_ORIGINS = descriptor("Arrows3D", "origins", "Position3D")
ARROW_VECTORS = descriptor("Arrows3D", "vectors", "Vector3D")
STRIPS = descriptor("LineStrips3D", "strips", "LineStrip3D")
STRIP_COLORS = descriptor("LineStrips3D", "colors", "Color")
STRIP_RADII = descriptor("LineStrips3D", "radii", "Radius")
POINT_POSITIONS = descriptor("Points3D", "positions", "Position3D")
POINT_COLORS = descriptor("Points3D", "colors", "Color")
POINT_LABELS = descriptor("Points3D", "labels", "Text")
TEXT = descriptor("TextLog", "text", "Text")
LEVEL = descriptor("TextLog", "level", "TextLogLevel")
DOCUMENT_TEXT = descriptor("TextDocument", "text", "Text")
DOCUMENT_MEDIA_TYPE = descriptor("TextDocument", "media_type", "MediaType")
VEC3_TYPE = na.c_schema(na.fixed_size_list(na.float32(nullable=False), 3))
"""A 3-D point or vector (``Translation3D``, ``Position3D``, ``Vector3D``):
``fixed_size_list<item: float not null>[3]``."""
STRIP_TYPE = na.c_schema(na.list_(na.Schema(VEC3_TYPE, nullable=False)))
"""A line strip (``LineStrip3D``): ``list<item: VEC3_TYPE not null>``."""
_DURATION = na.c_schema(na.duration("ns"))
_F32 = na.c_schema(na.float32(nullable=False))
_F64 = na.c_schema(na.float64())
_U32 = na.c_schema(na.uint32())
_STRING = na.c_schema(na.string())


def _list_of(item: Any) -> Any:
    """The type ``list<item: ...>`` of rows of ``item`` values (nullable, as pyarrow makes it)."""
    return na.c_schema(na.list_(na.Schema(item, nullable=True)))


_ROWS_OF: dict[tuple, Any] = {}  # list type per primitive item type, built once


def as_rows(values: Array, offsets: np.ndarray) -> Array:
    """``values`` as consecutive rows: row ``i`` holds ``values[offsets[i]:offsets[i + 1]]``."""
    item = values.schema
    if item.n_children:  # nested items (vectors, strips, structs): their own type, field names
        rows = _list_of(item)
    else:
        key = (item.format, item.flags, tuple(dict(item.metadata or {}).items()))
        rows = _ROWS_OF.get(key)
        if rows is None:
            rows = _ROWS_OF[key] = _list_of(item)
    return na.c_array_from_buffers(rows, len(offsets) - 1, [None, offsets], children=[values])


def partition(values: Array, lengths: Sequence[int] | np.ndarray) -> Array:
    """``values`` split into consecutive rows of ``lengths`` instances each."""
    offsets = np.zeros(len(lengths) + 1, dtype=np.int32)
    np.cumsum(lengths, out=offsets[1:])
    return as_rows(values, offsets)


def _rows(values: Array, per_row: int = 1) -> Array:
    """``values`` as rows of ``per_row`` instances each."""
    return as_rows(values, np.arange(0, values.length + 1, per_row, dtype=np.int32))


def floats(values: Sequence[float] | np.ndarray) -> Array:
    """float32 values, not yet split into rows (radii)."""
    flat = np.ascontiguousarray(values, dtype=np.float32).reshape(-1)
    return na.c_array_from_buffers(_F32, len(flat), [None, flat])


def vec3(points: np.ndarray) -> Array:
    """``(n, 3)`` points as n 3-D vectors (float32), not yet split into rows."""
    flat = floats(points)
    return na.c_array_from_buffers(VEC3_TYPE, flat.length // 3, [None], children=[flat])


def scalars(values: np.ndarray) -> Array:
    """``(rows, k)`` values as Scalars rows of ``k`` instances each."""
    k = values.shape[1]
    flat = np.ascontiguousarray(values, dtype=np.float64).reshape(-1)
    return _rows(na.c_array_from_buffers(_F64, len(flat), [None, flat]), k)


def vec3s(points: np.ndarray) -> Array:
    """One 3-D vector per row (centres, origins, vectors)."""
    return _rows(vec3(points))


def rgba(colors: Sequence[RGB]) -> np.ndarray:
    """Colours ``(r, g, b[, a])`` packed as Rerun does: ``0xRRGGBBAA`` (opaque if no alpha)."""
    c = np.array([(*rgb, 255)[:4] for rgb in colors], dtype=np.uint32).reshape(-1, 4)
    return (c[:, 0] << 24) | (c[:, 1] << 16) | (c[:, 2] << 8) | c[:, 3]


def color_values(colors: Sequence[RGB]) -> Array:
    """Colours as Rerun's packed uint32 values, not yet split into rows."""
    packed = np.ascontiguousarray(rgba(colors), dtype=np.uint32)
    return na.c_array_from_buffers(_U32, len(packed), [None, packed])


def colors(rows: Sequence[RGB]) -> Array:
    """One colour per row."""
    return _rows(color_values(rows))


def strings(values: Sequence[str]) -> Array:
    """UTF-8 strings, not yet split into rows."""
    return na.c_array(list(values), _STRING)


def texts(rows: Sequence[str]) -> Array:
    """One string per row."""
    return _rows(strings(rows))


def strips(points: np.ndarray, ranges: Sequence[tuple[int, int]]) -> Array:
    """One line strip per row: ``points[start:end]`` for each ``(start, end)`` of ``ranges``."""
    bounds = np.asarray(ranges, dtype=np.int64).reshape(-1, 2)
    lengths = bounds[:, 1] - bounds[:, 0]
    offsets = np.zeros(len(bounds) + 1, dtype=np.int32)
    np.cumsum(lengths, out=offsets[1:])
    # index of every point of every strip: its strip's start plus its place in the strip
    index = np.repeat(bounds[:, 0] - offsets[:-1], lengths) + np.arange(offsets[-1])
    strip = na.c_array_from_buffers(
        STRIP_TYPE, len(bounds), [None, offsets], children=[vec3(points[index])]
    )
    return _rows(strip)
