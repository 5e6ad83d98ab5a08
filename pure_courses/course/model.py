"""A validated course (SPEC §7) as frozen dataclasses: metres, radians, seconds.

The file format, its validation and its JSON Schema are the models of
:mod:`pure_courses.config.course`, which build these objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from pure_courses.config.reader import format_number
from pure_courses.course import geometry as geo
from pure_courses.course.geometry import Point, Polyline, Segment

__all__ = [
    "Arena",
    "Course",
    "Goal",
    "Hallway",
    "Indicator",
    "Penalties",
    "ProjectedObstacle",
    "ScoringOptions",
    "StartPose",
    "StaticObstacle",
]


def _pt(p: Point) -> list[float]:
    return [p[0], p[1]]


def _pts(points: Polyline) -> list[list[float]]:
    return [_pt(p) for p in points]


def format_point(p: Point) -> str:
    """``(x, y)`` with short numbers, for messages."""
    return f"({format_number(p[0])}, {format_number(p[1])})"


# --- dataclasses ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Arena:
    """Rectangular arena bounds, m."""

    min: Point
    max: Point

    def contains(self, p: Point, margin: float = 0.0) -> bool:
        """Whether ``p`` lies inside the arena shrunk by ``margin`` (m); the border counts."""
        return (
            self.min[0] + margin <= p[0] <= self.max[0] - margin
            and self.min[1] + margin <= p[1] <= self.max[1] - margin
        )

    def describe(self) -> str:
        """``x 0 to 6 m, y 0 to 6 m``."""
        f = format_number
        return f"x {f(self.min[0])} to {f(self.max[0])} m, y {f(self.min[1])} to {f(self.max[1])} m"

    def to_dict(self) -> dict[str, Any]:
        """YAML form."""
        return {"min": _pt(self.min), "max": _pt(self.max)}


@dataclass(frozen=True)
class StartPose:
    """Start pose of the device centre: position (m) and heading (rad, CCW from +x)."""

    x: float
    y: float
    heading_rad: float

    @property
    def position(self) -> Point:
        """``(x, y)``, m."""
        return (self.x, self.y)

    def to_dict(self) -> dict[str, Any]:
        """YAML form (heading in degrees)."""
        return {"x": self.x, "y": self.y, "heading_deg": math.degrees(self.heading_rad)}


@dataclass(frozen=True)
class Hallway:
    """A hallway: centreline (m), free width (m) and what its edges are (``tape``/``wall``)."""

    centerline: Polyline
    width: float
    edges: str

    def edge_lines(self) -> tuple[Polyline, Polyline]:
        """The ``(left, right)`` edge polylines, mitred; see :func:`geometry.hallway_edges`."""
        return geo.hallway_edges(self.centerline, self.width)

    def to_dict(self) -> dict[str, Any]:
        """YAML form."""
        return {"centerline": _pts(self.centerline), "width": self.width, "edges": self.edges}


@dataclass(frozen=True)
class StaticObstacle:
    """A fixed obstacle.

    ``shape`` is ``box`` (``center``, ``size`` = (w, h) along x, y), ``circle`` (``center``,
    ``radius``) or ``polygon`` (``points``, world coordinates); the keys of other shapes are
    ``None``. ``edges`` is ``wall`` (solid) or ``tape`` (a taped outline). Lengths in m.
    """

    shape: str
    center: Point | None
    size: tuple[float, float] | None
    radius: float | None
    points: Polyline | None
    edges: str

    def outline(self) -> Polyline:
        """Closed outline polyline (a circle as its circumscribed 32-gon), m."""
        if self.shape == "box":
            assert self.center is not None and self.size is not None
            return geo.box_outline(self.center, self.size)
        if self.shape == "circle":
            assert self.center is not None and self.radius is not None
            return geo.circle_outline(self.center, self.radius)
        assert self.points is not None
        return geo.closed(self.points)

    def contains(self, p: Point) -> bool:
        """Whether ``p`` lies strictly inside the obstacle (exact circle)."""
        if self.shape == "circle":
            assert self.center is not None and self.radius is not None
            return geo.distance(p, self.center) < self.radius
        return geo.point_in_polygon(p, self.outline()[:-1])

    def to_dict(self) -> dict[str, Any]:
        """YAML form (only the keys of this shape)."""
        out: dict[str, Any] = {"shape": self.shape}
        if self.center is not None:
            out["center"] = _pt(self.center)
        if self.size is not None:
            out["size"] = list(self.size)
        if self.radius is not None:
            out["radius"] = self.radius
        if self.points is not None:
            out["points"] = _pts(self.points)
        out["edges"] = self.edges
        return out


@dataclass(frozen=True)
class ProjectedObstacle:
    """A shape projected on the floor, moving along ``path`` at ``speed_mps``.

    ``shape`` is ``circle`` (``radius``, m) or ``box`` (``size`` = (w, h), m, axis-aligned).
    ``motion`` is ``back_and_forth`` (end to end and back) or ``loop`` (round the path,
    closed implicitly). ``phase`` shifts the start by that fraction of one period.
    """

    shape: str
    radius: float | None
    size: tuple[float, float] | None
    path: Polyline
    speed_mps: float
    motion: str
    phase: float

    # Derived once per obstacle (position() runs every world step): cached on the instance,
    # outside the dataclass fields, so equality, hashing and to_dict() are unaffected.
    @cached_property
    def track(self) -> Polyline:
        """The polyline actually travelled once: the path, closed for a loop."""
        return geo.closed(self.path) if self.motion == "loop" else self.path

    @cached_property
    def path_length_m(self) -> float:
        """Length of :attr:`track`, m (one way for back_and_forth, the perimeter for a loop)."""
        return geo.polyline_length(self.track)

    @cached_property
    def period_s(self) -> float:
        """Time of one full cycle, s: ``2 L / v`` back and forth, ``L / v`` round a loop."""
        laps = 2.0 if self.motion == "back_and_forth" else 1.0
        return laps * self.path_length_m / self.speed_mps

    def position(self, t: float) -> Point:
        """Centre of the shape at time ``t`` (s), m.

        With period :math:`T` and track length :math:`L` the distance travelled in the current
        cycle is :math:`u = ((t / T + \\text{phase}) \\bmod 1)\\, v T`; back and forth the
        arc length is :math:`u` on the way out and :math:`2L - u` on the way back.

        Examples
        --------
        >>> ob = ProjectedObstacle("circle", 0.3, None, ((0.0, 0.0), (2.0, 0.0)), 1.0,
        ...                        "back_and_forth", 0.0)
        >>> ob.period_s, ob.position(0.5), ob.position(2.0), ob.position(3.5)
        (4.0, (0.5, 0.0), (2.0, 0.0), (0.5, 0.0))
        """
        length, period = self.path_length_m, self.period_s
        u = ((t / period + self.phase) % 1.0) * period * self.speed_mps
        if self.motion == "back_and_forth" and u > length:
            u = 2.0 * length - u
        return geo.point_along(self.track, u)

    def to_dict(self) -> dict[str, Any]:
        """YAML form."""
        shape: dict[str, Any] = (
            {"circle": self.radius} if self.shape == "circle" else {"box": list(self.size or ())}
        )
        return {
            "shape": shape,
            "path": _pts(self.path),
            "speed_mps": self.speed_mps,
            "motion": self.motion,
            "phase": self.phase,
        }


@dataclass(frozen=True)
class Indicator:
    """A projected disc, green until the device speed exceeds ``threshold_mps``, then red."""

    center: Point
    diameter: float
    threshold_mps: float

    @property
    def radius(self) -> float:
        """Disc radius, m."""
        return self.diameter / 2.0

    def to_dict(self) -> dict[str, Any]:
        """YAML form."""
        return {
            "center": _pt(self.center),
            "diameter": self.diameter,
            "threshold_mps": self.threshold_mps,
        }


@dataclass(frozen=True)
class Goal:
    """The goal zone: a disc of ``radius`` (m) around ``center``."""

    center: Point
    radius: float

    def contains(self, p: Point) -> bool:
        """Whether ``p`` lies in the goal disc (border included)."""
        return geo.distance(p, self.center) <= self.radius

    def to_dict(self) -> dict[str, Any]:
        """YAML form."""
        return {"center": _pt(self.center), "radius": self.radius}


@dataclass(frozen=True)
class Penalties:
    """Multiplicative penalty per infraction: each one multiplies the score by ``1 − p``."""

    tape_crossing: float = 0.05
    wall_contact: float = 0.10
    projected_hit: float = 0.20
    missed_checkpoint: float = 0.10
    fall: float = 0.5  # failure penalties: the score of a failed run is multiplied by 1 − p
    timeout: float = 0.3

    def to_dict(self) -> dict[str, Any]:
        """YAML form."""
        return {
            "tape_crossing": self.tape_crossing,
            "wall_contact": self.wall_contact,
            "projected_hit": self.projected_hit,
            "missed_checkpoint": self.missed_checkpoint,
            "fall": self.fall,
            "timeout": self.timeout,
        }


@dataclass(frozen=True)
class ScoringOptions:
    """Scoring options of a course.

    ``braking_lane_m`` is the desired braking distance of the braking-effort weight
    (:math:`\\phi_{max}` = braking_lane_m / r), ``stop_speed_mps`` the speed below which the
    device counts as stopped.
    """

    braking_lane_m: float = 4.8
    stop_speed_mps: float = 0.05
    penalties: Penalties = field(default_factory=Penalties)

    def to_dict(self) -> dict[str, Any]:
        """YAML form."""
        return {
            "braking_lane_m": self.braking_lane_m,
            "stop_speed_mps": self.stop_speed_mps,
            "penalties": self.penalties.to_dict(),
        }


@dataclass(frozen=True)
class Course:
    """A validated course. Lengths in m, angles in rad, times in s, speeds in m/s.

    ``walls`` and ``tape`` are polylines, ``checkpoints`` gate segments in order. ``source_path``
    and ``source_text`` (the raw YAML) are kept to record runs; they take no part in equality.
    Build one with :func:`load_course` or :func:`course_from_mapping`, which validate; constructing it
    directly skips validation.
    """

    name: str
    description: str
    arena: Arena
    start: StartPose
    time_limit_s: float
    walls: tuple[Polyline, ...]
    tape: tuple[Polyline, ...]
    hallways: tuple[Hallway, ...]
    static_obstacles: tuple[StaticObstacle, ...]
    projected_obstacles: tuple[ProjectedObstacle, ...]
    indicators: tuple[Indicator, ...]
    checkpoints: tuple[Segment, ...]
    route: Polyline
    goal: Goal
    finish: str = "goal"
    route_heading: str = "follow"
    scoring: ScoringOptions = field(default_factory=ScoringOptions)
    footprint_m: float = 0.23
    source_path: Path | None = field(default=None, compare=False, repr=False)
    source_text: str = field(default="", compare=False, repr=False)

    @property
    def route_length_m(self) -> float:
        """Length of the route polyline, m."""
        return geo.polyline_length(self.route)

    def labelled_segments(self, edges: str) -> tuple[tuple[str, Segment], ...]:
        """Every ``wall`` or ``tape`` segment with the key path it comes from.

        Walls: ``walls`` polylines, hallway edges with ``edges: wall`` and outlines of
        static obstacles with ``edges: wall``. Tape: ``tape`` polylines, hallway edges with
        ``edges: tape`` and taped obstacle outlines. Labels read like ``walls[0]``,
        ``hallways[1] left edge``, ``static_obstacles[2] (circle)``.
        """
        if edges not in ("wall", "tape"):
            raise ValueError(f"edges must be 'wall' or 'tape', got {edges!r}")
        lines = self.walls if edges == "wall" else self.tape
        key = "walls" if edges == "wall" else "tape"
        out: list[tuple[str, Segment]] = []
        for i, line in enumerate(lines):
            out += [(f"{key}[{i}]", seg) for seg in geo.polyline_segments(line)]
        for i, hallway in enumerate(self.hallways):
            if hallway.edges == edges:
                left, right = hallway.edge_lines()
                out += [(f"hallways[{i}] left edge", s) for s in geo.polyline_segments(left)]
                out += [(f"hallways[{i}] right edge", s) for s in geo.polyline_segments(right)]
        for i, ob in enumerate(self.static_obstacles):
            if ob.edges == edges:
                label = f"static_obstacles[{i}] ({ob.shape})"
                out += [(label, seg) for seg in geo.polyline_segments(ob.outline())]
        return tuple(out)

    def solid_segments(self) -> tuple[Segment, ...]:
        """Every solid wall segment ``((x0, y0), (x1, y1))``, m (see :meth:`labelled_segments`)."""
        return tuple(seg for _, seg in self.labelled_segments("wall"))

    def tape_segments(self) -> tuple[Segment, ...]:
        """Every floor-tape segment ``((x0, y0), (x1, y1))``, m (see :meth:`labelled_segments`)."""
        return tuple(seg for _, seg in self.labelled_segments("tape"))

    def to_dict(self) -> dict[str, Any]:
        """The course in YAML form (metres, degrees), every key explicit.

        ``course_from_mapping(course.to_dict())`` gives back an equal course.
        """
        return {
            "name": self.name,
            "description": self.description,
            "arena": self.arena.to_dict(),
            "start": self.start.to_dict(),
            "time_limit_s": self.time_limit_s,
            "walls": [_pts(w) for w in self.walls],
            "tape": [_pts(t) for t in self.tape],
            "hallways": [h.to_dict() for h in self.hallways],
            "static_obstacles": [o.to_dict() for o in self.static_obstacles],
            "projected_obstacles": [o.to_dict() for o in self.projected_obstacles],
            "indicators": [i.to_dict() for i in self.indicators],
            "checkpoints": [_pts(g) for g in self.checkpoints],
            "route": _pts(self.route),
            "goal": self.goal.to_dict(),
            "finish": self.finish,
            "route_heading": self.route_heading,
            "scoring": self.scoring.to_dict(),
            "footprint_m": self.footprint_m,
        }
