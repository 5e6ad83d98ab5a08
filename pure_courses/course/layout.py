"""The course generator's building blocks: its constants, parameters (:class:`Param`), a layout
in the local frame (:class:`_Layout`) and the geometry helpers the families share."""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pure_courses.errors import PureCoursesError

FOOTPRINT_M = 0.23  # [m] the course format's default footprint radius
ARENA_MARGIN_M = 0.8  # [m] from the outermost feature to the arena's outer wall
GOAL_RADIUS_M = 0.35  # [m]
START_BACK_M = 0.6  # [m] hallway behind the start
END_PAST_M = 0.6  # [m] hallway past the goal
CROSSING_MIN_DEG = 15.0  # [deg] below this a track runs beside the route, not across it
GAP_MARGIN_M = 0.25  # [m] beyond footprint + obstacle: what a crossing stretch is made of
SLOW_RIDER_MPS = 0.6  # [m/s] pace assumed when sizing a crossing's free time
SLOW_ACCEL_MPS2 = 0.4  # [m/s^2] acceleration from rest assumed likewise
DEAD_TIME_S = 1.0  # [s] before a rider at rest gets going
WINDOW_MARGIN_S = 2.0  # [s] extra free time at a crossing
ROUND = 3  # decimals kept in the YAML (1 mm)


class GenerateError(PureCoursesError):
    """A bad family name or parameter: one line naming it and what would be valid."""


@dataclass(frozen=True)
class Param:
    """A family parameter: a number in ``[lo, hi]`` (``integer`` for counts) or one of
    ``choices``; ``None`` draws it with the seed's generator."""

    doc: str
    lo: float = 0.0
    hi: float = 0.0
    integer: bool = False
    choices: tuple[str, ...] = ()
    unit: str = ""

    def describe(self) -> str:
        if self.choices:
            return "|".join(self.choices)
        lo, hi = (int(self.lo), int(self.hi)) if self.integer else (self.lo, self.hi)
        return f"{lo:g}-{hi:g}{(' ' + self.unit) if self.unit else ''}"

    def draw(self, rng: random.Random) -> Any:
        if self.choices:
            return rng.choice(self.choices)
        if self.integer:
            return rng.randint(int(self.lo), int(self.hi))
        return rng.uniform(self.lo, self.hi)

    def check(self, name: str, value: Any) -> Any:
        """``value`` if valid (typed), else a :class:`GenerateError` ``name: what is valid``."""
        where = name
        if self.choices:
            if value not in self.choices:
                raise GenerateError(f"{where}: {value!r} is not one of {', '.join(self.choices)}")
            return value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise GenerateError(f"{where}: expected a number in {self.describe()}, got {value!r}")
        if self.integer and float(value) != int(value):
            raise GenerateError(f"{where}: expected a whole number in {self.describe()}")
        if not (self.lo <= value <= self.hi):
            raise GenerateError(f"{where}: {value:g} is outside its range {self.describe()}")
        return int(value) if self.integer else float(value)


_ROTATION = Param("heading of the whole layout", 0.0, 360.0, unit="deg")
_EDGES = Param("hallway edges", choices=("wall", "tape"))


@dataclass(frozen=True)
class _Family:
    description: str
    params: dict[str, Param]
    build: Callable[[random.Random, dict[str, Any]], _Layout]


# --- a layout in the local frame ----------------------------------------------------------------


class _Layout:
    """Features in a local frame (the route starts at the origin heading +y), turned and shifted
    into the arena by :meth:`mapping`."""

    def __init__(self, description: str):
        self.description = description
        self.walls: list[list[tuple[float, float]]] = []
        self.tape: list[list[tuple[float, float]]] = []
        self.hallways: list[dict[str, Any]] = []
        self.static: list[dict[str, Any]] = []
        self.projected: list[dict[str, Any]] = []
        self.indicators: list[dict[str, Any]] = []
        self.gates: list[tuple[tuple[float, float], tuple[float, float]]] = []
        self.route: list[tuple[float, float]] = [(0.0, 0.0)]
        self.goal_radius = GOAL_RADIUS_M
        self.goal_center: tuple[float, float] | None = None
        self.finish = "goal"
        self.scoring: dict[str, Any] | None = None
        self.time_limit_s = 60.0
        self.extent: list[tuple[float, float]] = []  # extra points the arena must hold

    def hallway(self, centerline, width: float, edges: str) -> None:
        self.hallways.append({"centerline": list(centerline), "width": width, "edges": edges})
        for p in centerline:  # the edges stay within width of the centreline's points
            self.extent += [
                (p[0] + dx, p[1] + dy) for dx in (-width, width) for dy in (-width, width)
            ]

    def gate_across(self, p, heading: float, half_width: float) -> None:
        nx, ny = -math.sin(heading), math.cos(heading)
        self.gates.append(
            (
                (p[0] + nx * half_width, p[1] + ny * half_width),
                (p[0] - nx * half_width, p[1] - ny * half_width),
            )
        )

    def mapping(self, name: str, rotation_deg: float) -> dict[str, Any]:
        rot = math.radians(rotation_deg)
        c, s = math.cos(rot), math.sin(rot)

        def tf(p):
            return (c * p[0] - s * p[1], s * p[0] + c * p[1])

        pts = [tf(p) for p in self._all_points()]
        x0 = min(p[0] for p in pts) - ARENA_MARGIN_M
        y0 = min(p[1] for p in pts) - ARENA_MARGIN_M
        x1 = max(p[0] for p in pts) + ARENA_MARGIN_M
        y1 = max(p[1] for p in pts) + ARENA_MARGIN_M

        def w(p):  # local -> arena, rounded
            q = tf(p)
            return [round(q[0] - x0, ROUND), round(q[1] - y0, ROUND)]

        def line(points):
            return [w(p) for p in points]

        wx, wy = round(x1 - x0, ROUND), round(y1 - y0, ROUND)
        route = line(self.route)
        goal = w(self.goal_center or self.route[-1])
        heading = math.degrees(
            math.atan2(self.route[1][1] - self.route[0][1], self.route[1][0] - self.route[0][0])
            + rot
        )
        static = []
        for ob in self.static:
            if ob["shape"] == "circle":
                static.append({**ob, "center": w(ob["center"])})
            else:  # boxes become polygons once turned
                static.append(
                    {"shape": "polygon", "points": line(ob["points"]), "edges": ob["edges"]}
                )
        out: dict[str, Any] = {
            "name": name,
            "description": self.description,
            "arena": {"min": [0.0, 0.0], "max": [wx, wy]},
            "start": {"x": route[0][0], "y": route[0][1], "heading_deg": round(heading % 360.0, 3)},
            "time_limit_s": round(self.time_limit_s, 1),
            "walls": [[[0.0, 0.0], [wx, 0.0], [wx, wy], [0.0, wy], [0.0, 0.0]]]
            + [line(p) for p in self.walls],
            "tape": [line(p) for p in self.tape],
            "hallways": [
                {**h, "centerline": line(h["centerline"]), "width": round(h["width"], 3)}
                for h in self.hallways
            ],
            "static_obstacles": static,
            "projected_obstacles": [
                {**{k: v for k, v in ob.items() if not k.startswith("_")}, "path": line(ob["path"])}
                for ob in self.projected
            ],
            "indicators": [{**i, "center": w(i["center"])} for i in self.indicators],
            "checkpoints": [line(g) for g in self.gates],
            "route": route,
            "goal": {"center": goal, "radius": self.goal_radius},
            "finish": self.finish,
        }
        if self.scoring:
            out["scoring"] = self.scoring
        return out

    def _all_points(self):
        yield from self.route
        yield from self.extent
        for p in self.walls + self.tape:
            yield from p
        for ob in self.static:
            if ob["shape"] == "circle":
                (cx, cy), r = ob["center"], ob["radius"]
                yield from ((cx - r, cy - r), (cx + r, cy + r))
            else:
                yield from ob["points"]
        for ob in self.projected:
            r = ob["_size"]
            for p in ob["path"]:
                yield from ((p[0] - r, p[1] - r), (p[0] + r, p[1] + r))
        for i in self.indicators:
            r = i["diameter"] / 2
            yield from (
                (i["center"][0] - r, i["center"][1] - r),
                (i["center"][0] + r, i["center"][1] + r),
            )


def _box(cx: float, cy: float, w: float, h: float) -> list[tuple[float, float]]:
    return [
        (cx - w / 2, cy - h / 2),
        (cx + w / 2, cy - h / 2),
        (cx + w / 2, cy + h / 2),
        (cx - w / 2, cy + h / 2),
    ]


def _ahead(p, heading: float, d: float) -> tuple[float, float]:
    return (p[0] + d * math.cos(heading), p[1] + d * math.sin(heading))


def _point_segment(p, a, b) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L2))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def _polyline_distance(p, line) -> float:
    return min(_point_segment(p, a, b) for a, b in itertools.pairwise(line))


def _segment_distance(a, b, c, d) -> float:
    """Distance between segments ab and cd (sampled ends plus a crossing test)."""

    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    if orient(a, b, c) * orient(a, b, d) < 0 and orient(c, d, a) * orient(c, d, b) < 0:
        return 0.0
    return min(
        _point_segment(a, c, d),
        _point_segment(b, c, d),
        _point_segment(c, a, b),
        _point_segment(d, a, b),
    )


def _time_limit(route_length_m: float, width_m: float = 1.2) -> float:
    """Generous: narrow ways are ridden slowly (about 0.3 m/s at 0.6 m, 0.8 m/s at 1.2 m)."""
    pace = max(0.25, min(0.8, 0.8 * (width_m - 0.3) / 0.9))
    return 20.0 + route_length_m / pace


def _route_length(route) -> float:
    return sum(math.dist(a, b) for a, b in itertools.pairwise(route))
