"""The course file (SPEC §7) as pydantic models; they build the :class:`~pure_courses.course.Course`.

YAML uses metres and degrees; the built dataclasses hold metres and radians. Geometry that spans
keys (a start inside a wall or outside the arena, a route leaving the arena or crossing a wall,
a hallway corner that folds, a polygon whose edges cross, ...) is checked by model validators.

Examples
--------
>>> course = course_from_mapping({
...     "name": "tiny", "arena": {"min": [0, 0], "max": [4, 4]},
...     "start": {"x": 1, "y": 1, "heading_deg": 90},
...     "route": [[1, 1], [1, 3]], "goal": {"center": [1, 3], "radius": 0.3}})
>>> round(course.start.heading_rad, 4), course.route_length_m, course.finish
(1.5708, 2.0, 'goal')
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

from pydantic import ConfigDict, PlainValidator, PrivateAttr, WithJsonSchema, model_validator

from pure_courses.config.base import (
    REQUIRED,
    Section,
    describe_value,
    fault,
    field,
    format_number,
    items,
    lower_doc,
    number,
    text,
    validate,
)
from pure_courses.config.kinds import read_document, require_content
from pure_courses.config.reader import Document, index_key, parse_yaml
from pure_courses.course import geometry as geo
from pure_courses.course.model import (
    Arena,
    Course,
    Goal,
    Hallway,
    Indicator,
    Penalties,
    ProjectedObstacle,
    ScoringOptions,
    StartPose,
    StaticObstacle,
    format_point,
)

__all__ = ["CourseFile", "course_from_mapping", "load_course", "parse_course"]

COORD_LIMIT_M = 1000.0  # every coordinate within ±1 km
MAX_POINTS = 1000  # per polyline
MAX_SEGMENTS = 20_000  # solid and tape segments of a course together (collision cost)
MAX_PERIOD_S = 600.0  # a projected obstacle's cycle (the scripted rider samples one period)
_SAME_POINT_M = 1e-6  # consecutive points closer than a micrometre make a zero-length segment


def _coord(value: Any, at: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise fault(f"expected a number (m), got {describe_value(value)}", at)
    x = float(value)
    if not math.isfinite(x):
        raise fault(f"expected a finite number, got {value}", at)
    if abs(x) > COORD_LIMIT_M:
        raise fault(f"must be between -{COORD_LIMIT_M:g} and {COORD_LIMIT_M:g} m, got {x:g}", at)
    return x


def _point(value: Any, at: str = "") -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise fault(f"expected a point [x, y] (m), got {describe_value(value)}", at)
    return (_coord(value[0], f"{at}[0]"), _coord(value[1], f"{at}[1]"))


def _polyline(min_points: int, max_points: int = MAX_POINTS):
    exact = min_points == max_points
    expected = (
        f"exactly {min_points} points [[x0, y0], [x1, y1]] (m)"
        if exact
        else f"a list of at least {min_points} points [[x0, y0], [x1, y1], ...] (m)"
    )

    def check(value: Any) -> tuple[tuple[float, float], ...]:
        if not isinstance(value, list | tuple):
            raise fault(f"expected {expected}, got {describe_value(value)}")
        if len(value) == 2 and all(isinstance(v, int | float) for v in value):
            raise fault(f"expected {expected}, got a single point {list(value)}")
        n = len(value)
        if n < min_points or n > max_points:
            many = f"; at most {max_points}" if n > max_points else ""
            raise fault(f"expected {expected}, got {n} point{'s' if n != 1 else ''}{many}")
        points = tuple(_point(v, f"[{i}]") for i, v in enumerate(value))
        for i in range(1, n):
            (x0, y0), (x1, y1) = points[i - 1], points[i]
            if math.hypot(x1 - x0, y1 - y0) < _SAME_POINT_M:
                raise fault(
                    f"zero-length segment: [{format_number(x1)}, {format_number(y1)}] repeats "
                    "the previous point; remove one of them",
                    f"[{i}]",
                )
        return points

    schema: dict[str, Any] = {
        "type": "array",
        "items": _POINT_SCHEMA,
        "minItems": min_points,
        "maxItems": max_points,
    }
    return PlainValidator(check), WithJsonSchema(schema)


_POINT_SCHEMA = {
    "type": "array",
    "items": {"type": "number", "minimum": -COORD_LIMIT_M, "maximum": COORD_LIMIT_M},
    "minItems": 2,
    "maxItems": 2,
    "description": "A point [x, y] in metres (x east, y north).",
}
Point = Annotated[tuple[float, float], PlainValidator(_point), WithJsonSchema(_POINT_SCHEMA)]
Line = Annotated[tuple[tuple[float, float], ...], *_polyline(2)]
Gate = Annotated[tuple[tuple[float, float], ...], *_polyline(2, 2)]
Outline = Annotated[tuple[tuple[float, float], ...], *_polyline(3)]


def _pair(value: Any) -> tuple[float, float]:
    expected = "[w, h] (m, both > 0)"
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise fault(f"expected {expected}, got {describe_value(value)}")
    out = []
    for i, v in enumerate(value):
        x = _coord(v, f"[{i}]")
        if not x > 0:
            raise fault(f"must be > 0 m, got {format_number(x)}", f"[{i}]")
        out.append(x)
    return (out[0], out[1])


Size = Annotated[
    tuple[float, float],
    PlainValidator(_pair),
    WithJsonSchema(
        {
            "type": "array",
            "items": {"type": "number", "exclusiveMinimum": 0, "maximum": COORD_LIMIT_M},
            "minItems": 2,
            "maxItems": 2,
        }
    ),
]


def _length(doc: str, default: Any = REQUIRED, *, limit: float) -> Any:
    return number("m", doc, default, gt=0.0, le=limit)


_FRACTION = {"ge": 0.0, "le": 1.0}


class ArenaFile(Section):
    WHAT: ClassVar[str] = "a mapping with keys min, max"
    min: Point = field("Lower-left corner [x, y] of the arena, m.")
    max: Point = field("Upper-right corner [x, y] of the arena, m.")


class StartFile(Section):
    """Start pose of the device centre."""

    x: float = number("m", "Start position x (east), m.", ge=-COORD_LIMIT_M, le=COORD_LIMIT_M)
    y: float = number("m", "Start position y (north), m.", ge=-COORD_LIMIT_M, le=COORD_LIMIT_M)
    heading_deg: float = number(
        "deg",
        "Start heading, degrees counter-clockwise from +x (east); 90 faces north.",
        0.0,
        ge=-360.0,
        le=360.0,
    )


class HallwayFile(Section):
    """A centreline plus a width, expanded to two edge lines with mitred corners."""

    centerline: Line = field("Centreline points [[x, y], ...], m.")
    width: float = _length("Free width between the two edges, m (> 0).", limit=100.0)
    edges: Literal["tape", "wall"] = field(
        "What the two edge lines are: floor tape (crossing = infraction) or solid walls.", "tape"
    )


_VARIANTS = {"box": ("center", "size"), "circle": ("center", "radius"), "polygon": ("points",)}


def _variants_schema(schema: dict[str, Any]) -> None:
    """``allOf``: if shape == tag then its keys are required and the other shapes' forbidden."""
    every = sorted({k for keys in _VARIANTS.values() for k in keys})
    clauses = []
    for tag, needs in _VARIANTS.items():
        then: dict[str, Any] = {"required": list(needs)}
        others = [k for k in every if k not in needs]
        if others:
            then["not"] = {"anyOf": [{"required": [k]} for k in others]}
        clauses.append(
            {"if": {"properties": {"shape": {"const": tag}}, "required": ["shape"]}, "then": then}
        )
    schema["allOf"] = clauses


class StaticObstacleFile(Section):
    """A fixed obstacle: box (center, size), circle (center, radius) or polygon (points)."""

    model_config = ConfigDict(**Section.model_config, json_schema_extra=_variants_schema)
    shape: Literal["box", "circle", "polygon"] = field("Obstacle shape.")
    center: Point | None = field("Centre [x, y] of a box or circle, m.", None)
    size: Size | None = field("Box size [w, h] along x and y, m (> 0).", None)
    radius: float | None = _length("Circle radius, m (> 0).", None, limit=500.0)
    points: Outline | None = field(
        "Polygon vertices [[x, y], ...] in world coordinates, m (closed implicitly).", None
    )
    edges: Literal["wall", "tape"] = field(
        "Solid outline (wall) or a taped outline on the floor (tape).", "wall"
    )

    @model_validator(mode="after")
    def _variant(self) -> StaticObstacleFile:
        needs = _VARIANTS[self.shape]
        for name in needs:
            if getattr(self, name) is None:
                doc = lower_doc(type(self).model_fields[name].description)
                raise fault(f"missing required key for shape '{self.shape}': {doc}", name)
        others = sorted({k for v in _VARIANTS.values() for k in v} - set(needs))
        for name in others:
            if getattr(self, name) is not None:
                raise fault(
                    f"not used by shape '{self.shape}' (it takes {', '.join(needs)}); remove it",
                    name,
                )
        if self.shape == "polygon":
            assert self.points is not None
            if abs(geo.polygon_area(self.points)) < 1e-9:
                raise fault("the polygon has zero area (collinear points)", "points")
            edges = geo.polyline_segments(geo.closed(self.points))
            n = len(edges)
            for i in range(n):
                for j in range(i + 2, n):
                    if (i, j) != (0, n - 1) and geo.segments_intersect(edges[i], edges[j]):
                        raise fault(
                            f"the polygon's edges {i} and {j} cross; list the vertices in "
                            "order around the outline",
                            "points",
                        )
        return self

    def build(self) -> StaticObstacle:
        return StaticObstacle(
            self.shape, self.center, self.size, self.radius, self.points, self.edges
        )


class ProjectedShapeFile(Section):
    """Shape: {circle: radius_m} or {box: [w, h]}."""

    WHAT: ClassVar[str] = "{circle: radius (m, > 0)} or {box: [w, h] (m, both > 0)}"
    model_config = ConfigDict(
        **Section.model_config, json_schema_extra={"minProperties": 1, "maxProperties": 1}
    )
    circle: float | None = _length("Circle radius, m (> 0).", None, limit=100.0)
    box: Size | None = field("Box size [w, h] along x and y, m (> 0).", None)

    @model_validator(mode="after")
    def _one(self) -> ProjectedShapeFile:
        given = [k for k in ("circle", "box") if getattr(self, k) is not None]
        if len(given) != 1:
            raise fault(f"give exactly one of circle, box, got {len(given)}")
        return self


class ProjectedObstacleFile(Section):
    """A shape projected on the floor moving along a path; no force, overlap is a hit."""

    shape: ProjectedShapeFile = field("Shape: {circle: radius_m} or {box: [w, h]}.")
    path: Line = field("Path of the shape's centre [[x, y], ...], m; a loop is closed implicitly.")
    speed_mps: float = number("m/s", "Speed along the path, m/s (> 0).", ge=0.01, le=10.0)
    motion: Literal["back_and_forth", "loop"] = field(
        "back_and_forth: end to end and back; loop: round the closed path.", "back_and_forth"
    )
    phase: float = number(
        "",
        "Start offset as a fraction of one period, 0 to 1 (0: at the first path point).",
        0.0,
        **_FRACTION,
    )
    _built: ProjectedObstacle | None = PrivateAttr(default=None)

    @model_validator(mode="after")
    def _loop_and_period(self) -> ProjectedObstacleFile:
        path = self.path
        if self.motion == "loop":
            if len(path) > 2 and geo.distance(path[0], path[-1]) < 1e-6:
                path = path[:-1]  # the loop closes itself; a repeated first point is redundant
            if len(path) < 3:
                raise fault(
                    "a loop needs at least 3 distinct points (it is closed implicitly); "
                    "use motion: back_and_forth for a 2-point path",
                    "path",
                )
        circle, box = self.shape.circle, self.shape.box
        built = ProjectedObstacle(
            shape="circle" if circle is not None else "box",
            radius=circle,
            size=box,
            path=path,
            speed_mps=self.speed_mps,
            motion=self.motion,
            phase=self.phase,
        )
        if built.period_s > MAX_PERIOD_S:
            raise fault(
                f"one cycle takes {built.period_s:.4g} s; at most {MAX_PERIOD_S:g} s "
                "(raise speed_mps or shorten the path)",
                "speed_mps",
            )
        self._built = built
        return self


class IndicatorFile(Section):
    """A projected speed indicator disc (the braking test's light)."""

    center: Point = field("Centre [x, y] of the projected disc, m.")
    diameter: float = _length("Disc diameter, m (> 0).", limit=100.0)
    threshold_mps: float = number(
        "m/s",
        "The disc turns from green to red when the device speed exceeds this, m/s (> 0).",
        gt=0.0,
        le=10.0,
    )


class GoalFile(Section):
    """The goal zone (a disc)."""

    center: Point = field("Centre [x, y] of the goal zone, m.")
    radius: float = _length("Radius of the goal zone, m (> 0).", limit=100.0)


class PenaltiesFile(Section):
    """Multiplicative infraction penalties: score = completion × Π (1 − p_k)^n_k, × (1 − p_fall)
    or (1 − p_timeout) when the run ends in a fall or at the time limit."""

    tape_crossing: float = number("", "Penalty per tape crossing (fraction).", 0.05, **_FRACTION)
    wall_contact: float = number("", "Penalty per wall contact (fraction).", 0.10, **_FRACTION)
    projected_hit: float = number(
        "", "Penalty per projected-obstacle hit (fraction).", 0.20, **_FRACTION
    )
    missed_checkpoint: float = number(
        "", "Penalty per missed checkpoint (fraction).", 0.10, **_FRACTION
    )
    fall: float = number(
        "", "Failure penalty of a run ending in a fall (fraction).", 0.5, **_FRACTION
    )
    timeout: float = number(
        "", "Failure penalty of a run ending at the time limit (fraction).", 0.3, **_FRACTION
    )


class ScoringFile(Section):
    """Scoring options of this course."""

    braking_lane_m: float = number(
        "m",
        "Desired braking distance for the braking-effort weight φ_max = braking_lane_m / r, m.",
        4.8,
        ge=0.1,
        le=100.0,
    )
    stop_speed_mps: float = number(
        "m/s", "Speed below which the device counts as stopped, m/s.", 0.05, gt=0.0, le=1.0
    )
    penalties: PenaltiesFile = field("Multiplicative infraction penalties.", PenaltiesFile())


class CourseFile(Section):
    """A PURE course: arena, start, route, goal, walls, tape, hallways and obstacles."""

    WHAT: ClassVar[str] = (
        "a mapping of course keys (name, arena, start, route, goal, ...) at the top level"
    )
    name: str = text("Course name (by convention the file stem).", nonempty=True, max_length=200)
    description: str = text("One-line description of the course.", "")
    arena: ArenaFile = field("Rectangular arena bounds.")
    start: StartFile = field("Start pose of the device centre.")
    time_limit_s: float = number("s", "Time limit of a run, s (> 0).", 120.0, gt=0.0, le=600.0)
    walls: tuple[Line, ...] = items(
        "Solid wall polylines [[[x, y], ...], ...], m; contact is a collision.",
        "wall polylines",
        max_items=1000,
    )
    tape: tuple[Line, ...] = items(
        "Floor-tape polylines [[[x, y], ...], ...], m; crossing is an infraction.",
        "tape polylines",
        max_items=1000,
    )
    hallways: tuple[HallwayFile, ...] = items(
        "Hallways (centreline + width).", "hallways", max_items=200
    )
    static_obstacles: tuple[StaticObstacleFile, ...] = items(
        "Fixed obstacles: boxes, circles and polygons, solid or taped.",
        "static obstacles",
        max_items=500,
    )
    projected_obstacles: tuple[ProjectedObstacleFile, ...] = items(
        "Shapes projected on the floor moving along paths.", "projected obstacles", max_items=50
    )
    indicators: tuple[IndicatorFile, ...] = items(
        "Projected speed-indicator discs.", "indicators", max_items=20
    )
    checkpoints: tuple[Gate, ...] = items(
        "Gates to pass in order, each a segment [[x0, y0], [x1, y1]], m.", "gates", max_items=200
    )
    route: Line = field("Guidance polyline [[x, y], ...] from the start to the goal, m.")
    goal: GoalFile = field("Goal zone.")
    finish: Literal["goal", "stop_after_indicator"] = field(
        "How a run is completed: reaching the goal zone, or coming to rest after an indicator "
        "turned red (the braking test).",
        "goal",
    )
    route_heading: Literal["follow", "hold"] = field(
        "follow: the rider turns to face along the route; hold: the rider keeps the start heading "
        "and translates (sideways) along the route.",
        "follow",
    )
    scoring: ScoringFile = field("Scoring options.", ScoringFile())
    footprint_m: float = number(
        "m",
        "Radius of the device footprint circle, m (used to check the start pose).",
        0.23,
        gt=0.0,
        le=2.0,
    )
    _course: Course | None = PrivateAttr(default=None)

    @model_validator(mode="after")
    def _geometry(self) -> CourseFile:
        course = self._build()
        _check_arena_and_hallways(course)
        solids = course.labelled_segments("wall")
        n = len(solids) + len(course.labelled_segments("tape"))
        if n > MAX_SEGMENTS:
            raise fault(f"the course has {n} wall and tape segments; at most {MAX_SEGMENTS}")
        _check_start(course, solids)
        _check_route_goal_gates(course, solids)
        self._course = course
        return self

    def _build(self) -> Course:
        s = self.scoring
        return Course(
            name=self.name,
            description=self.description,
            arena=Arena(self.arena.min, self.arena.max),
            start=StartPose(self.start.x, self.start.y, math.radians(self.start.heading_deg)),
            time_limit_s=self.time_limit_s,
            walls=self.walls,
            tape=self.tape,
            hallways=tuple(Hallway(h.centerline, h.width, h.edges) for h in self.hallways),
            static_obstacles=tuple(o.build() for o in self.static_obstacles),
            projected_obstacles=tuple(o._built for o in self.projected_obstacles),
            indicators=tuple(
                Indicator(i.center, i.diameter, i.threshold_mps) for i in self.indicators
            ),
            checkpoints=tuple((g[0], g[1]) for g in self.checkpoints),
            route=self.route,
            goal=Goal(self.goal.center, self.goal.radius),
            finish=self.finish,
            route_heading=self.route_heading,
            scoring=ScoringOptions(
                s.braking_lane_m, s.stop_speed_mps, Penalties(**s.penalties.model_dump())
            ),
            footprint_m=self.footprint_m,
        )

    @property
    def course(self) -> Course:
        """The validated :class:`Course`."""
        assert self._course is not None
        return self._course


# --- geometry checks that need more than one key ---------------------------------------------


def _check_arena_and_hallways(course: Course) -> None:
    lo, hi = course.arena.min, course.arena.max
    if not (hi[0] > lo[0] and hi[1] > lo[1]):
        raise fault(
            f"must exceed arena.min in both x and y; got min {format_point(lo)}, max {format_point(hi)}",
            "arena.max",
        )
    for i, hallway in enumerate(course.hallways):
        try:
            hallway.edge_lines()
        except geo.GeometryError as err:
            raise fault(err.message, f"hallways[{i}].centerline[{err.index}]") from None
    if course.finish == "stop_after_indicator" and not course.indicators:
        raise fault("'stop_after_indicator' needs at least one entry in indicators", "finish")


def _check_start(course: Course, solids: tuple[tuple[str, geo.Segment], ...]) -> None:
    r, p = course.footprint_m, course.start.position
    where = f"the footprint (radius {format_number(r)} m) centred at {format_point(p)}"
    if not course.arena.contains(p, margin=r):
        raise fault(f"{where} is not inside the arena ({course.arena.describe()})", "start")
    for i, ob in enumerate(course.static_obstacles):
        if ob.edges == "wall" and ob.contains(p):
            raise fault(f"{where} is inside static_obstacles[{i}] ({ob.shape})", "start")
        if ob.edges == "wall" and ob.shape == "circle":
            assert ob.center is not None and ob.radius is not None
            gap = geo.distance(p, ob.center) - ob.radius
            if gap < r:
                raise fault(
                    f"{where} overlaps static_obstacles[{i}] (circle), {gap:.3g} m from its "
                    f"edge; keep the start at least {format_number(r)} m from solid obstacles",
                    "start",
                )
    for label, seg in solids:
        if label.endswith("(circle)"):
            continue  # checked exactly above
        gap = geo.point_segment_distance(p, seg)
        if gap < r:
            raise fault(
                f"{where} overlaps {label} (segment {format_point(seg[0])}-{format_point(seg[1])}, "
                f"{gap:.3g} m away); keep the start at least {format_number(r)} m from walls",
                "start",
            )


def _check_route_goal_gates(course: Course, solids: tuple[tuple[str, geo.Segment], ...]) -> None:
    arena = course.arena
    for i, p in enumerate(course.route):
        if not arena.contains(p):
            raise fault(
                f"point {format_point(p)} is outside the arena ({arena.describe()})", f"route[{i}]"
            )
    for i, seg in enumerate(geo.polyline_segments(course.route)):
        for label, wall in solids:
            if geo.segments_intersect(seg, wall):
                raise fault(
                    f"the route from {format_point(seg[0])} to {format_point(seg[1])} crosses {label}; "
                    "a route must run through free space",
                    f"route[{i}]",
                )
    goal = course.goal
    if not arena.contains(goal.center, margin=goal.radius):
        raise fault(
            f"the goal zone (radius {format_number(goal.radius)} m) centred at "
            f"{format_point(goal.center)} is not inside the arena ({arena.describe()})",
            "goal.center",
        )
    for i, ob in enumerate(course.static_obstacles):
        if ob.edges == "wall" and ob.contains(goal.center):
            raise fault(
                f"{format_point(goal.center)} is inside static_obstacles[{i}]", "goal.center"
            )
    for i, gate in enumerate(course.checkpoints):
        for j, p in enumerate(gate):
            if not arena.contains(p):
                raise fault(
                    f"point {format_point(p)} is outside the arena ({arena.describe()})",
                    index_key(f"checkpoints[{i}]", j),
                )


# --- entry points ----------------------------------------------------------------------------


def course_from_document(doc: Document) -> Course:
    """Validate a parsed course :class:`Document` into a :class:`Course`."""
    require_content(doc, "a course needs at least name, arena, start, route, goal")
    return replace(validate(CourseFile, doc).course, source_text=doc.text)


def course_from_mapping(data: Any, source: str = "<generated>", text: str = "") -> Course:
    """Validate a course given as a mapping (e.g. a generated course) into a :class:`Course`.

    Raises
    ------
    ConfigError
        One line ``SOURCE: key.path: message`` (with ``(line N)`` when ``text`` is the YAML).
    """
    lines: dict[str, int] = {}
    if text:
        try:
            lines = parse_yaml(text, source).lines
        except Exception:
            lines = {}
    return course_from_document(Document(source, data, lines, text))


parse_course = course_from_mapping
"""The former name of :func:`course_from_mapping` (``parse_course(data, source, text)``)."""


def load_course(path: str | Path) -> Course:
    """Read, validate and build the course in a YAML file.

    Raises
    ------
    ConfigError
        One line naming the file, the key path and the fault (missing file, YAML syntax,
        schema or geometry), with the key's line.
    """
    path = Path(path)
    return replace(course_from_document(read_document(path, "a course file")), source_path=path)
