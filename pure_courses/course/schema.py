"""Course files (SPEC §7) parsed into frozen dataclasses, with validation naming the key path.

YAML uses metres and degrees; the dataclasses hold metres and radians (``heading_rad``). Every
fault a course author can make ends in one :class:`~pure_courses.errors.ConfigError` line,
``FILE: key.path: message (line N)``: YAML syntax, unknown keys (with a "did you mean"),
wrong types, missing keys, zero-length segments, non-positive sizes, unknown enum values, and
impossible geometry (a start inside a wall or outside the arena, a route leaving the arena or
crossing a wall, a hallway corner that folds, ...).

Examples
--------
>>> course = parse_course({
...     "name": "tiny", "arena": {"min": [0, 0], "max": [4, 4]},
...     "start": {"x": 1, "y": 1, "heading_deg": 90},
...     "route": [[1, 1], [1, 3]], "goal": {"center": [1, 3], "radius": 0.3}})
>>> round(course.start.heading_rad, 4), course.route_length_m, course.finish
(1.5708, 2.0, 'goal')
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import yaml

from pure_courses.course import geometry as geo
from pure_courses.course.geometry import Point, Polyline, Segment
from pure_courses.course.spec import (
    COURSE,
    Fault,
    describe_value,
    format_number,
    index_key,
    join_key,
)
from pure_courses.errors import ConfigError, read_text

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
    "load_course",
    "load_yaml",
    "parse_course",
]


def _pt(p: Point) -> list[float]:
    return [p[0], p[1]]


def _pts(points: Polyline) -> list[list[float]]:
    return [_pt(p) for p in points]


def _fmt_pt(p: Point) -> str:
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
    Build one with :func:`load_course` or :func:`parse_course`, which validate; constructing it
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

        ``parse_course(course.to_dict())`` gives back an equal course.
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


# --- building from the checked mapping --------------------------------------------------------


def _static_obstacle(d: dict[str, Any], key: str) -> StaticObstacle:
    if d["shape"] == "polygon":
        points = d["points"]
        if abs(geo.polygon_area(points)) < 1e-9:
            raise Fault(join_key(key, "points"), "the polygon has zero area (collinear points)")
        edges = geo.polyline_segments(geo.closed(points))
        n = len(edges)
        for i in range(n):
            for j in range(i + 2, n):
                if (i, j) != (0, n - 1) and geo.segments_intersect(edges[i], edges[j]):
                    raise Fault(
                        join_key(key, "points"),
                        f"the polygon's edges {i} and {j} cross; list the vertices in order "
                        "around the outline",
                    )
    return StaticObstacle(d["shape"], d["center"], d["size"], d["radius"], d["points"], d["edges"])


def _projected_obstacle(d: dict[str, Any], key: str) -> ProjectedObstacle:
    shape, value = d["shape"]
    path = d["path"]
    if d["motion"] == "loop":
        if len(path) > 2 and geo.distance(path[0], path[-1]) < 1e-6:
            path = path[:-1]  # the loop closes itself; a repeated first point is redundant
        if len(path) < 3:
            raise Fault(
                join_key(key, "path"),
                "a loop needs at least 3 distinct points (it is closed implicitly); "
                "use motion: back_and_forth for a 2-point path",
            )
    return ProjectedObstacle(
        shape=shape,
        radius=value if shape == "circle" else None,
        size=value if shape == "box" else None,
        path=path,
        speed_mps=d["speed_mps"],
        motion=d["motion"],
        phase=d["phase"],
    )


def _build(d: dict[str, Any]) -> Course:
    scoring = d["scoring"]
    return Course(
        name=d["name"],
        description=d["description"],
        arena=Arena(**d["arena"]),
        start=StartPose(d["start"]["x"], d["start"]["y"], math.radians(d["start"]["heading_deg"])),
        time_limit_s=d["time_limit_s"],
        walls=d["walls"],
        tape=d["tape"],
        hallways=tuple(Hallway(**h) for h in d["hallways"]),
        static_obstacles=tuple(
            _static_obstacle(o, index_key("static_obstacles", i))
            for i, o in enumerate(d["static_obstacles"])
        ),
        projected_obstacles=tuple(
            _projected_obstacle(o, index_key("projected_obstacles", i))
            for i, o in enumerate(d["projected_obstacles"])
        ),
        indicators=tuple(Indicator(**i) for i in d["indicators"]),
        checkpoints=tuple((g[0], g[1]) for g in d["checkpoints"]),
        route=d["route"],
        goal=Goal(**d["goal"]),
        finish=d["finish"],
        route_heading=d["route_heading"],
        scoring=ScoringOptions(
            braking_lane_m=scoring["braking_lane_m"],
            stop_speed_mps=scoring["stop_speed_mps"],
            penalties=Penalties(**scoring["penalties"]),
        ),
        footprint_m=d["footprint_m"],
    )


# --- geometry checks that need more than one key -----------------------------------------------


def _check_arena_and_hallways(course: Course) -> None:
    lo, hi = course.arena.min, course.arena.max
    if not (hi[0] > lo[0] and hi[1] > lo[1]):
        raise Fault(
            "arena.max",
            f"must exceed arena.min in both x and y; got min {_fmt_pt(lo)}, max {_fmt_pt(hi)}",
        )
    for i, hallway in enumerate(course.hallways):
        try:
            hallway.edge_lines()
        except geo.GeometryError as err:
            raise Fault(f"hallways[{i}].centerline[{err.index}]", err.message) from None
    if course.finish == "stop_after_indicator" and not course.indicators:
        raise Fault("finish", "'stop_after_indicator' needs at least one entry in indicators")


def _check_start(course: Course, solids: tuple[tuple[str, Segment], ...]) -> None:
    r, p = course.footprint_m, course.start.position
    where = f"the footprint (radius {format_number(r)} m) centred at {_fmt_pt(p)}"
    if not course.arena.contains(p, margin=r):
        raise Fault("start", f"{where} is not inside the arena ({course.arena.describe()})")
    for i, ob in enumerate(course.static_obstacles):
        if ob.edges == "wall" and ob.contains(p):
            raise Fault("start", f"{where} is inside static_obstacles[{i}] ({ob.shape})")
        if ob.edges == "wall" and ob.shape == "circle":
            assert ob.center is not None and ob.radius is not None
            gap = geo.distance(p, ob.center) - ob.radius
            if gap < r:
                raise Fault(
                    "start",
                    f"{where} overlaps static_obstacles[{i}] (circle), {gap:.3g} m from its "
                    f"edge; keep the start at least {format_number(r)} m from solid obstacles",
                )
    for label, seg in solids:
        if label.endswith("(circle)"):
            continue  # checked exactly above
        gap = geo.point_segment_distance(p, seg)
        if gap < r:
            raise Fault(
                "start",
                f"{where} overlaps {label} (segment {_fmt_pt(seg[0])}-{_fmt_pt(seg[1])}, "
                f"{gap:.3g} m away); keep the start at least {format_number(r)} m from walls",
            )


def _check_route_goal_gates(course: Course, solids: tuple[tuple[str, Segment], ...]) -> None:
    arena = course.arena
    for i, p in enumerate(course.route):
        if not arena.contains(p):
            raise Fault(
                f"route[{i}]", f"point {_fmt_pt(p)} is outside the arena ({arena.describe()})"
            )
    for i, seg in enumerate(geo.polyline_segments(course.route)):
        for label, wall in solids:
            if geo.segments_intersect(seg, wall):
                raise Fault(
                    f"route[{i}]",
                    f"the route from {_fmt_pt(seg[0])} to {_fmt_pt(seg[1])} crosses {label}; "
                    "a route must run through free space",
                )
    goal = course.goal
    if not arena.contains(goal.center, margin=goal.radius):
        raise Fault(
            "goal.center",
            f"the goal zone (radius {format_number(goal.radius)} m) centred at "
            f"{_fmt_pt(goal.center)} is not inside the arena ({arena.describe()})",
        )
    for i, ob in enumerate(course.static_obstacles):
        if ob.edges == "wall" and ob.contains(goal.center):
            raise Fault("goal.center", f"{_fmt_pt(goal.center)} is inside static_obstacles[{i}]")
    for i, gate in enumerate(course.checkpoints):
        for j, p in enumerate(gate):
            if not arena.contains(p):
                raise Fault(
                    f"checkpoints[{i}][{j}]",
                    f"point {_fmt_pt(p)} is outside the arena ({arena.describe()})",
                )


def _check_geometry(course: Course) -> None:
    _check_arena_and_hallways(course)
    solids = course.labelled_segments("wall")
    _check_start(course, solids)
    _check_route_goal_gates(course, solids)


# --- YAML, line numbers, entry points ---------------------------------------------------------


class _DuplicateKeyError(yaml.constructor.ConstructorError):
    """A mapping repeats a key."""


class _RefuseDuplicates:
    """Mixin for a safe YAML loader: refuse duplicate keys (PyYAML silently keeps the last)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.setdefault(key, key_node.start_mark.line + 1)
            except TypeError:
                continue  # an unhashable key: the base constructor reports it
            if first != key_node.start_mark.line + 1:
                raise _DuplicateKeyError(
                    None,
                    None,
                    f"duplicate key {key!r} (first at line {first})",
                    key_node.start_mark,
                )
        return super().construct_mapping(node, deep=deep)


class _Loader(_RefuseDuplicates, yaml.SafeLoader):
    """The pure-Python loader: its error messages are the ones reported."""


# libyaml's parser (in PyYAML's wheels) is ~10x faster; the constructor and resolver are the
# same Python classes, so the data are identical. On any error the pure loader parses again, so
# messages do not depend on which parser is installed.
_FastLoader = type("_FastLoader", (_RefuseDuplicates, getattr(yaml, "CSafeLoader", _Loader)), {})


def _yaml_error(source: str, err: yaml.YAMLError) -> ConfigError:
    mark = getattr(err, "problem_mark", None)
    problem = getattr(err, "problem", None) or str(err)
    if isinstance(err, _DuplicateKeyError):
        message = str(problem)
    else:
        context = getattr(err, "context", None)
        context_mark = getattr(err, "context_mark", None)
        if context and context_mark is not None:
            context = f"{context} started on line {context_mark.line + 1}"
        message = f"YAML syntax error: {problem}" + (f" ({context})" if context else "")
    message = " ".join(message.split())  # one line, whatever PyYAML put in
    where = f"line {mark.line + 1}" if mark is not None else ""
    return ConfigError(source, where, message)


def _key_lines(text: str) -> dict[str, int]:
    """Map every key path of a YAML document to its (1-based) line."""
    lines: dict[str, int] = {}

    def walk(node: yaml.Node, key: str, depth: int) -> None:
        if depth > 64:  # recursive aliases
            return
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                sub = join_key(key, str(k.value) if isinstance(k, yaml.ScalarNode) else "?")
                lines.setdefault(sub, k.start_mark.line + 1)
                walk(v, sub, depth + 1)
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                sub = index_key(key, i)
                lines.setdefault(sub, item.start_mark.line + 1)
                walk(item, sub, depth + 1)

    try:
        root = yaml.compose(text, Loader=_FastLoader)
    except yaml.YAMLError:
        return lines
    if root is not None:
        walk(root, "", 0)
    return lines


_LAST_PART = re.compile(r"(\.[^.\[]*|\[\d+\])$")


def _line_of(key: str, text: str) -> int | None:
    """Line of ``key`` in ``text``, or of its nearest existing parent (for missing keys)."""
    lines = _key_lines(text) if text else {}
    while key:
        if key in lines:
            return lines[key]
        shorter = _LAST_PART.sub("", key)
        if shorter == key:
            break
        key = shorter
    return None


def parse_course(data: dict[str, Any], source: str = "<string>", text: str = "") -> Course:
    """Validate a loaded course mapping and build the :class:`Course`.

    Parameters
    ----------
    data : dict
        The YAML document as loaded (metres, degrees).
    source : str
        File name or label used in error messages.
    text : str
        The raw YAML, if known: kept as ``Course.source_text`` and used to add line numbers
        to error messages.

    Returns
    -------
    Course
        With ``source_path`` None; :func:`load_course` sets it.

    Raises
    ------
    ConfigError
        One line ``SOURCE: key.path: message (line N)`` for the first fault found.
    """
    if not isinstance(data, dict):
        raise ConfigError(
            source,
            "",
            "expected a mapping of course keys (name, arena, start, route, goal, ...) at the top "
            f"level, got {describe_value(data)}",
        )
    try:
        course = _build(COURSE.check(data, ""))
        _check_geometry(course)
    except Fault as fault:
        line = _line_of(fault.key, text)
        message = fault.message + (f" (line {line})" if line else "")
        raise ConfigError(source, fault.key, message) from None
    return replace(course, source_text=text)


def load_yaml(text: str, source: str) -> Any:
    """Load YAML text with the duplicate-refusing safe loader; syntax errors → ConfigError."""
    try:
        return yaml.load(text, Loader=_FastLoader)
    except yaml.YAMLError:
        pass
    try:
        return yaml.load(text, Loader=_Loader)  # the same fault, in the pure parser's words
    except yaml.YAMLError as err:
        raise _yaml_error(source, err) from None


def load_course(path: str | Path) -> Course:
    """Read, validate and build the course in a YAML file.

    Raises
    ------
    ConfigError
        One line naming the file, the key path and the fault (missing file, YAML syntax,
        schema or geometry).
    """
    path = Path(path)
    source = str(path)
    text = read_text(path, "a course file")
    data = load_yaml(text, source)
    if data is None:
        raise ConfigError(
            source, "", "the file is empty; a course needs at least name, arena, start, route, goal"
        )
    return replace(parse_course(data, source, text), source_path=path)
