"""Generated courses: families of course layouts drawn from a seed.

Each family builds a course mapping (the YAML form of SPEC §7) in a local frame — the route runs
from the origin along +y — then turns the whole layout by ``rotation_deg`` and shifts it into an
arena with outer walls. Every parameter has a documented range; a parameter left out is drawn
uniformly from its range with the seed's generator, so ``(family, seed, params)`` always gives the
same course. The layouts are passable by construction: clear widths keep the footprint off the
edges, furniture keeps its distance from the route, and a projected obstacle whose track crosses
the route leaves the stretch of route it can sweep free for long enough to cross it from rest.

Families and their parameters (ranges inclusive; lengths m, angles deg, speeds m/s):

============== ==================================================================================
hallway        straight hallway: ``width_m`` 0.6-2.0, ``length_m`` 3-8, ``edges`` wall|tape
s-bend         S-bend hallway: ``width_m`` 0.6-2.0, ``offset_m`` 0.5-2.0, ``bend_deg`` 20-60,
               ``edges`` wall|tape
turn           one left or right turn: ``angle_deg`` 30-120, ``width_m`` 0.6-1.5,
               ``direction`` left|right, ``edges`` wall|tape
doorway        walls with doorways: ``doors`` 1-3, ``door_m`` 0.8-1.0 (clear width),
               ``room_width_m`` 2.5-4.0, ``spacing_m`` 2.0-3.0
room           a walled room with furniture (boxes, round tables, a taped rug):
               ``furniture`` 2-5, ``room_width_m`` 4-7, ``room_length_m`` 5-8
crossing       projected obstacles on straight back-and-forth tracks at ``angle_deg`` 0-90 to
               the route: ``obstacles`` 1-3, ``speed_mps`` 0.3-1.7, ``size_m`` 0.15-0.4
               (circle radius or half a box side), ``shape`` circle|box, ``width_m`` 1.2-2.0
crossing-loop  projected obstacles going round a four-sided loop whose sides cross the route at
               ``angle_deg`` 30-90: ``obstacles`` 1-2, ``speed_mps`` 0.3-1.7, ``size_m``
               0.15-0.4, ``width_m`` 1.2-2.0
braking        the braking test: a taped lane with a speed light: ``lane_width_m`` 1.8-3.0,
               ``lane_length_m`` 4.5-6.0, ``threshold_mps`` 1.0-1.4
composite      a corridor chaining ``pieces`` 3-5 of straight, turn (30-90°), doorway and
               crossing: ``width_m`` 1.0-1.6, ``edges`` wall|tape
============== ==================================================================================

Every family also takes ``rotation_deg`` 0-360 (the heading of the whole layout).

A crossing track meets the route at ``angle_deg``; the route within ``reach`` (footprint +
obstacle + margin) of it is ``2 reach / sin(angle)`` long, so below :data:`CROSSING_MIN_DEG` that
stretch would outgrow the course: such a track runs *beside* the route instead, at that angle, its
nearest point a little more than ``reach`` from it (the rider must not flinch at it). The track
reaches far enough past the route on one side that the obstacle leaves the stretch free for
:func:`_free_window_s` — the time to cross it from rest at a slow rider's pace, with margins.

Examples
--------
>>> sorted(families())[:3]
['braking', 'composite', 'crossing']
>>> course = generated_course("turn", seed=3, angle_deg=90, direction="left")
>>> course.name, len(course.hallways)
('turn-s3', 1)
"""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import yaml

from pure_courses.errors import PureCoursesError

__all__ = [
    "CROSSING_MIN_DEG",
    "GenerateError",
    "Param",
    "course_yaml",
    "families",
    "family_params",
    "generate_course",
    "generated_course",
    "parse_generate_spec",
    "parse_param",
    "write_generated",
]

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


# --- hallways, turns, doors ---------------------------------------------------------------------


def _hallway(rng: random.Random, p: dict[str, Any]) -> _Layout:
    w, length = p["width_m"], p["length_m"]
    lay = _Layout(f"Straight {p['edges']} hallway {w:.2f} m wide, {length:.1f} m long")
    lay.hallway([(0.0, -START_BACK_M), (0.0, length + END_PAST_M)], w, p["edges"])
    lay.route = [(0.0, 0.0), (0.0, length)]
    for f in (1 / 3, 2 / 3):
        lay.gate_across((0.0, f * length), math.pi / 2, w / 2)
    lay.time_limit_s = _time_limit(length, w)
    return lay


def _s_bend(rng: random.Random, p: dict[str, Any]) -> _Layout:
    w, off, bend = p["width_m"], p["offset_m"], math.radians(p["bend_deg"])
    side = rng.choice((-1.0, 1.0))
    a, b = rng.uniform(1.5, 2.5), rng.uniform(1.5, 2.5)
    # The middle leg is long enough for both mitred corners: at least a width plus the offset.
    run = max(off / math.tan(bend), w * math.tan(bend / 2) * 2 + 0.4)
    off = run * math.tan(bend)
    p1, p2 = (0.0, a), (side * off, a + run)
    end = (side * off, a + run + b)
    lay = _Layout(
        f"S-bend {p['edges']} hallway {w:.2f} m wide, {off:.2f} m offset at {p['bend_deg']:.0f}°"
    )
    lay.hallway([(0.0, -START_BACK_M), p1, p2, (end[0], end[1] + END_PAST_M)], w, p["edges"])
    lay.route = [(0.0, 0.0), p1, p2, end]
    lay.gate_across((0.0, a / 2), math.pi / 2, w / 2)
    lay.gate_across((end[0], end[1] - b / 2), math.pi / 2, w / 2)
    lay.time_limit_s = _time_limit(_route_length(lay.route), w) + 10.0
    return lay


def _turn(rng: random.Random, p: dict[str, Any]) -> _Layout:
    w, angle = p["width_m"], math.radians(p["angle_deg"])
    sign = 1.0 if p["direction"] == "left" else -1.0
    a = rng.uniform(2.5, 3.5)
    b = rng.uniform(2.5, 3.5)
    corner = (0.0, a)
    h2 = math.pi / 2 + sign * angle
    end = _ahead(corner, h2, b)
    lay = _Layout(
        f"{p['angle_deg']:.0f}° {p['direction']} turn in a {p['edges']} hallway {w:.2f} m wide"
    )
    lay.hallway([(0.0, -START_BACK_M), corner, _ahead(corner, h2, b + END_PAST_M)], w, p["edges"])
    lay.route = [(0.0, 0.0), corner, end]
    lay.gate_across((0.0, a / 2), math.pi / 2, w / 2)
    lay.gate_across(_ahead(corner, h2, 0.6 * b), h2, w / 2)
    lay.time_limit_s = _time_limit(a + b, w) + 10.0
    return lay


def _doorway(rng: random.Random, p: dict[str, Any]) -> _Layout:
    n, door, room_w, spacing = p["doors"], p["door_m"], p["room_width_m"], p["spacing_m"]
    half = room_w / 2
    lay = _Layout(
        f"{n} doorway(s) {door:.2f} m clear, {spacing:.1f} m apart, room {room_w:.1f} m wide"
    )
    route = [(0.0, 0.0)]
    y = 1.5
    x_prev = 0.0
    for _ in range(n):
        lim = half - door / 2 - 0.3
        x = max(-lim, min(lim, x_prev + rng.uniform(-1.0, 1.0)))
        lay.walls.append([(-half, y), (x - door / 2, y)])
        lay.walls.append([(x + door / 2, y), (half, y)])
        lay.gates.append(((x - door / 2, y), (x + door / 2, y)))
        route += [(x, y - 0.6), (x, y + 0.6)]
        x_prev = x
        y += spacing
    end_y = y - spacing + 1.5
    route.append((x_prev, end_y))
    lay.walls.append([(-half, -0.8), (-half, end_y + 0.8)])
    lay.walls.append([(half, -0.8), (half, end_y + 0.8)])
    lay.route = route
    lay.time_limit_s = _time_limit(_route_length(route), 0.9) + 10.0 * n
    return lay


def _room(rng: random.Random, p: dict[str, Any]) -> _Layout:
    W, L, count = p["room_width_m"], p["room_length_m"], p["furniture"]
    hx = W / 2
    lay = _Layout(f"Room {W:.1f} x {L:.1f} m with {count} pieces of furniture")
    lay.walls.append([(-hx, -0.8), (hx, -0.8), (hx, L - 0.2), (-hx, L - 0.2), (-hx, -0.8)])
    end = (rng.uniform(-hx + 0.9, hx - 0.9), L - 1.2)
    mids = sorted(rng.uniform(1.2, L - 2.4) for _ in range(rng.randint(1, 2)))
    route = [(0.0, 0.0)] + [(rng.uniform(-hx + 0.9, hx - 0.9), y) for y in mids] + [end]
    lay.route = route
    keep = FOOTPRINT_M + 0.35  # [m] from the route to any furniture
    placed: list[tuple[float, float, float]] = []  # centre, bounding radius
    for _ in range(200):
        if len(placed) == count:
            break
        kind = rng.choice(("box", "box", "circle", "rug"))
        cx, cy = rng.uniform(-hx + 0.2, hx - 0.2), rng.uniform(-0.6, L - 0.4)
        if kind == "circle":
            r = rng.uniform(0.25, 0.45)
            bound = r
        else:
            bw, bh = rng.uniform(0.4, 1.4), rng.uniform(0.4, 1.0)
            bound = 0.5 * math.hypot(bw, bh)
        # Inside the room and clear of the route (bounding circle: conservative for boxes).
        if not (-hx + bound < cx < hx - bound and -0.8 + bound < cy < L - 0.2 - bound):
            continue
        if _polyline_distance((cx, cy), route) < keep + bound:
            continue
        if any(math.dist((cx, cy), (qx, qy)) < bound + qb + 0.1 for qx, qy, qb in placed):
            continue
        placed.append((cx, cy, bound))
        if kind == "circle":
            lay.static.append(
                {"shape": "circle", "center": (cx, cy), "radius": round(r, 3), "edges": "wall"}
            )
        else:
            lay.static.append(
                {
                    "shape": "box",
                    "points": _box(cx, cy, bw, bh),
                    "edges": "tape" if kind == "rug" else "wall",
                }
            )
    lay.description = f"Room {W:.1f} x {L:.1f} m with {len(placed)} pieces of furniture"
    for k in range(1, len(route) - 1):
        a, b = route[k - 1], route[k]
        heading = math.atan2(b[1] - a[1], b[0] - a[0])
        lay.gate_across(b, heading, 0.35)
    lay.time_limit_s = _time_limit(_route_length(route), 1.0) + 10.0
    return lay


# --- projected obstacles ------------------------------------------------------------------------


def _obstacle_shape(rng: random.Random, p: dict[str, Any]) -> tuple[dict[str, Any], float]:
    """The shape mapping and the radius of its bounding circle [m]."""
    size = p["size_m"]
    if p.get("shape", "circle") == "box":
        return {
            "box": [round(2 * size, 3), round(2 * size * rng.uniform(0.6, 1.0), 3)]
        }, size * math.sqrt(2)
    return {"circle": round(size, 3)}, size


def _free_window_s(stretch_m: float) -> float:
    """Free time [s] a crossing stretch of route ``stretch_m`` long gets: a slow rider at rest
    (dead time, gentle acceleration to :data:`SLOW_RIDER_MPS`) crosses it and its footprint's
    width, plus :data:`WINDOW_MARGIN_S`."""
    d = stretch_m + 2 * FOOTPRINT_M + 0.4
    d_acc = SLOW_RIDER_MPS**2 / (2 * SLOW_ACCEL_MPS2)
    t = SLOW_RIDER_MPS / SLOW_ACCEL_MPS2 + max(0.0, d - d_acc) / SLOW_RIDER_MPS
    return DEAD_TIME_S + t + WINDOW_MARGIN_S


def _crossing_track(rng, c_y: float, alpha: float, reach: float, speed: float):
    """A straight back-and-forth track through ``(0, c_y)`` at ``alpha`` [rad] to the route (the
    y axis): it reaches past the swept stretch on one side far enough for the free window."""
    u = (math.sin(alpha), math.cos(alpha))
    inside = reach / math.sin(alpha)  # track half-length within reach of the route
    window = _free_window_s(2 * inside)
    long = inside + speed * window / 2.0 + 0.3  # out and back on the far side: free 2 d / v
    short = inside + rng.uniform(0.3, 1.2)
    a, b = (long, short) if rng.random() < 0.5 else (short, long)
    side = rng.choice((-1.0, 1.0))
    u = (side * u[0], u[1])
    return [(-a * u[0], c_y - a * u[1]), (b * u[0], c_y + b * u[1])]


def _beside_track(rng, c_y: float, alpha: float, reach: float, length: float, y_max: float):
    """A shallow track (``alpha`` [rad] below the crossing minimum) beside the route: its nearest
    point a little more than ``reach`` from the route segment ``x = 0, 0 <= y <= y_max``."""
    side = rng.choice((-1.0, 1.0))
    u = (side * math.sin(alpha), math.cos(alpha))
    a = (0.0, c_y - length / 2 * u[1])
    b = (length * u[0], a[1] + length * u[1])
    want = reach + rng.uniform(0.15, 0.4)
    # Shift it outwards until its nearest approach to the route is `want`.
    d = _segment_distance(a, b, (0.0, -1.0), (0.0, y_max + 1.0))
    shift = side * (want - d + 0.001)
    return [(a[0] + shift, a[1]), (b[0] + shift, b[1])]


def _crossing(rng: random.Random, p: dict[str, Any], given: dict[str, Any]) -> _Layout:
    n, w = p["obstacles"], p["width_m"]
    plans = []
    for _ in range(n):
        angle = given.get("angle_deg", rng.uniform(0.0, 90.0))
        speed = given.get("speed_mps", rng.uniform(0.5, 1.7))
        size = given.get("size_m", rng.uniform(0.15, 0.4))
        shape = given.get("shape", rng.choice(("circle", "circle", "box")))
        plans.append((angle, speed, size, shape))
    lay = _Layout(
        f"{n} projected obstacle(s) on straight tracks at "
        + ", ".join(f"{a:.0f}°" + (" (beside)" if a < CROSSING_MIN_DEG else "") for a, *_ in plans)
        + f" to the route, up to {max(s for _, s, *_ in plans):.1f} m/s"
    )
    y = 1.6  # [m] of route before the first crossing stretch (room to stop)
    tracks = []
    for angle, speed, size, shape in plans:
        shape_map, bound = _obstacle_shape(rng, {"size_m": size, "shape": shape})
        reach = FOOTPRINT_M + bound + GAP_MARGIN_M
        alpha = math.radians(angle)
        if angle >= CROSSING_MIN_DEG:
            inside = reach / math.sin(alpha)
            c_y = y + inside
            path = _crossing_track(rng, c_y, alpha, reach, speed)
            y = c_y + inside + rng.uniform(1.8, 2.5)
        else:
            c_y = y + 1.0
            tracks.append((c_y, alpha, reach, shape_map, bound, speed))
            y = c_y + 1.0 + rng.uniform(1.0, 2.0)
            path = None
        if path is not None:
            tracks.append((path, shape_map, bound, speed))
    length = y
    lay.route = [(0.0, 0.0), (0.0, length)]
    for t in tracks:
        if len(t) == 6:  # beside the route: laid out once the route's length is known
            c_y, alpha, reach, shape_map, bound, speed = t
            path = _beside_track(rng, c_y, alpha, reach, rng.uniform(3.0, 5.0), length)
        else:
            path, shape_map, bound, speed = t
        lay.projected.append(
            {
                "shape": shape_map,
                "path": path,
                "speed_mps": round(speed, 3),
                "motion": "back_and_forth",
                "phase": round(rng.random(), 3),
                "_size": bound,
            }
        )
    lay.hallway([(0.0, -START_BACK_M), (0.0, length + END_PAST_M)], w, "tape")
    for f in (0.25, 0.5, 0.75):
        lay.gate_across((0.0, f * length), math.pi / 2, w / 2)
    periods = sum(2 * _route_length(o["path"]) / o["speed_mps"] for o in lay.projected)
    lay.time_limit_s = _time_limit(length, w) + periods + 10.0
    return lay


def _crossing_loop(rng: random.Random, p: dict[str, Any], given: dict[str, Any]) -> _Layout:
    n, w = p["obstacles"], p["width_m"]
    lay = _Layout("")
    y = 1.6
    angles = []
    for _ in range(n):
        angle = given.get("angle_deg", rng.uniform(30.0, 90.0))
        speed = given.get("speed_mps", rng.uniform(0.5, 1.7))
        size = given.get("size_m", rng.uniform(0.15, 0.4))
        shape_map, bound = _obstacle_shape(rng, {"size_m": size, "shape": "circle"})
        reach = FOOTPRINT_M + bound + GAP_MARGIN_M
        alpha = math.radians(angle)
        angles.append(angle)
        inside = reach / math.sin(alpha)
        # Two sides cross the route (at c1 and c2); the other two run parallel to it, out of
        # reach; the stretch between the crossings has room to wait in.
        c1 = y + inside
        c2 = c1 + 2 * inside + rng.uniform(1.8, 2.5)
        out = (reach + rng.uniform(0.4, 1.5)) / math.sin(alpha)
        side = rng.choice((-1.0, 1.0))
        u = (side * math.sin(alpha), math.cos(alpha))
        p1 = (-out * u[0], c1 - out * u[1])
        p2 = (out * u[0], c1 + out * u[1])
        p3 = (out * u[0], c2 + out * u[1])
        p4 = (-out * u[0], c2 - out * u[1])
        path = [p1, p2, p3, p4]
        perimeter = _route_length([*path, p1])
        # The obstacle is away from a crossing for the perimeter less the stretch it sweeps.
        need = _free_window_s(2 * inside) * speed + 2 * inside
        if perimeter < need:  # lengthen the parallel sides outward
            extra = (need - perimeter) / 2
            p1 = (p1[0] - extra * u[0], p1[1] - extra * u[1])
            p4 = (p4[0] - extra * u[0], p4[1] - extra * u[1])
            path = [p1, p2, p3, p4]
        lay.projected.append(
            {
                "shape": shape_map,
                "path": path,
                "speed_mps": round(speed, 3),
                "motion": "loop",
                "phase": round(rng.random(), 3),
                "_size": bound,
            }
        )
        y = c2 + inside + rng.uniform(1.8, 2.5)
    length = y
    lay.description = f"{n} projected obstacle(s) looping across the route at " + ", ".join(
        f"{a:.0f}°" for a in angles
    )
    lay.route = [(0.0, 0.0), (0.0, length)]
    lay.hallway([(0.0, -START_BACK_M), (0.0, length + END_PAST_M)], w, "tape")
    for f in (0.25, 0.5, 0.75):
        lay.gate_across((0.0, f * length), math.pi / 2, w / 2)
    periods = sum(_route_length(o["path"] + o["path"][:1]) / o["speed_mps"] for o in lay.projected)
    lay.time_limit_s = _time_limit(length, w) + 2 * periods + 10.0
    return lay


# --- braking ------------------------------------------------------------------------------------


def _braking(rng: random.Random, p: dict[str, Any]) -> _Layout:
    lw, ll, thr = p["lane_width_m"], p["lane_length_m"], p["threshold_mps"]
    lay = _Layout(
        f"Braking test: {lw:.1f} m x {ll:.1f} m taped lane, light turns red above {thr:.2f} m/s"
    )
    back = 0.5  # [m] start inside the near end (room to roll back as the ballbot tips forward)
    lay.tape.append([*_box(0.0, ll / 2 - back, lw, ll), (-lw / 2, -back)])
    lay.indicators.append(
        {"center": (0.0, ll - back + 0.8), "diameter": 1.2, "threshold_mps": round(thr, 3)}
    )
    lay.gates.append(((-lw / 2, 1.0), (lw / 2, 1.0)))
    lay.route = [(0.0, 0.0), (0.0, ll - back - 0.5)]
    lay.goal_center = (0.0, 0.6 * (ll - back))
    lay.goal_radius = 0.9
    lay.finish = "stop_after_indicator"
    lay.scoring = {"braking_lane_m": round(ll, 3), "stop_speed_mps": 0.05}
    lay.time_limit_s = 30.0
    return lay


# --- composite ----------------------------------------------------------------------------------


def _composite(rng: random.Random, p: dict[str, Any]) -> _Layout:
    w, edges, count = p["width_m"], p["edges"], p["pieces"]
    for _ in range(50):  # redraw a layout that folds onto itself
        lay = _composite_try(rng, w, edges, count)
        if lay is not None:
            return lay
    raise GenerateError("composite: no layout found that does not fold onto itself")


def _composite_try(rng: random.Random, w: float, edges: str, count: int) -> _Layout | None:
    kinds = [rng.choice(("straight", "turn", "turn", "door", "crossing")) for _ in range(count)]
    heading = math.pi / 2
    pos = (0.0, 0.0)
    centre = [(0.0, -START_BACK_M), pos]
    lay = _Layout("Corridor: " + ", ".join(kinds))
    total_turn = 0.0
    for kind in kinds:
        if kind == "turn":
            run = w + 0.8  # straight into the corner
            pos = _ahead(pos, heading, run)
            centre.append(pos)
            turn = math.radians(rng.uniform(30.0, 90.0)) * rng.choice((-1.0, 1.0))
            if abs(total_turn + turn) > math.radians(150):
                turn = -turn
            total_turn += turn
            heading += turn
            pos = _ahead(pos, heading, w + 0.8)
            centre.append(pos)
        elif kind == "straight":
            pos = _ahead(pos, heading, rng.uniform(1.5, 3.0))
            centre.append(pos)
        elif kind == "door":
            pos = _ahead(pos, heading, 1.5)
            door = 0.8
            nx, ny = -math.sin(heading), math.cos(heading)
            for sgn in (1.0, -1.0):
                inner = (pos[0] + sgn * nx * door / 2, pos[1] + sgn * ny * door / 2)
                outer = (pos[0] + sgn * nx * (w / 2 + 0.1), pos[1] + sgn * ny * (w / 2 + 0.1))
                lay.walls.append([inner, outer])
            lay.gates.append(
                (
                    (pos[0] + nx * door / 2, pos[1] + ny * door / 2),
                    (pos[0] - nx * door / 2, pos[1] - ny * door / 2),
                )
            )
            pos = _ahead(pos, heading, 1.5)
            centre.append(pos)
        else:  # crossing: a projected obstacle across this straight, at 30-90 deg
            speed, radius = rng.uniform(0.5, 1.7), rng.uniform(0.15, 0.35)
            reach = FOOTPRINT_M + radius + GAP_MARGIN_M
            alpha = math.radians(rng.uniform(30.0, 90.0))
            inside = reach / math.sin(alpha)
            before = 1.6 + inside
            track = _crossing_track(rng, before, alpha, reach, speed)
            # The track was laid for a route along +y from the origin: turn it onto this leg.
            rot = heading - math.pi / 2
            c, s = math.cos(rot), math.sin(rot)
            track = [(pos[0] + c * x - s * y, pos[1] + s * x + c * y) for x, y in track]
            lay.projected.append(
                {
                    "shape": {"circle": round(radius, 3)},
                    "path": track,
                    "speed_mps": round(speed, 3),
                    "motion": "back_and_forth",
                    "phase": round(rng.random(), 3),
                    "_size": radius,
                }
            )
            pos = _ahead(pos, heading, before + inside + 1.8)
            centre.append(pos)
    pos = _ahead(pos, heading, 1.2)
    centre.append(pos)
    route = _dedupe(centre[1:])
    # Folding: a leg must stay well clear of every leg but its neighbours.
    segs = list(itertools.pairwise(route))
    for i in range(len(segs)):
        for j in range(i + 2, len(segs)):
            if _segment_distance(*segs[i], *segs[j]) < 2 * w + 0.5:
                return None
    lay.route = route
    lay.hallway([*_dedupe(centre), _ahead(pos, heading, END_PAST_M)], w, edges)
    periods = sum(2 * _route_length(o["path"]) / o["speed_mps"] for o in lay.projected)
    lay.time_limit_s = _time_limit(_route_length(route), w) + periods + 20.0
    # A gate on the middle of each leg keeps the order.
    for a, b in segs[1:-1]:
        mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        lay.gate_across(mid, math.atan2(b[1] - a[1], b[0] - a[0]), w / 2)
    return lay


def _dedupe(points):
    out = [points[0]]
    for q in points[1:]:
        if math.dist(q, out[-1]) > 1e-6:
            # Merge collinear runs (a straight after a straight is one leg).
            if len(out) >= 2:
                a, b = out[-2], out[-1]
                cross = (b[0] - a[0]) * (q[1] - b[1]) - (b[1] - a[1]) * (q[0] - b[0])
                if abs(cross) < 1e-9:
                    out[-1] = q
                    continue
            out.append(q)
    return out


# --- the registry -------------------------------------------------------------------------------

_OBSTACLES = {
    "angle_deg": Param("angle of each track to the route", 0.0, 90.0, unit="deg"),
    "speed_mps": Param("obstacle speed (else drawn per obstacle, 0.5-1.7)", 0.3, 1.7, unit="m/s"),
    "size_m": Param("circle radius or half a box side", 0.15, 0.4, unit="m"),
}

_FAMILIES: dict[str, _Family] = {
    "hallway": _Family(
        "straight hallway, walls or tape, 0.6-2.0 m wide",
        {
            "width_m": Param("hallway width", 0.6, 2.0, unit="m"),
            "length_m": Param("route length", 3.0, 8.0, unit="m"),
            "edges": _EDGES,
        },
        _hallway,
    ),
    "s-bend": _Family(
        "S-bend hallway: two opposite bends, 0.6-2.0 m wide",
        {
            "width_m": Param("hallway width", 0.6, 2.0, unit="m"),
            "offset_m": Param("sideways offset of the exit leg", 0.5, 2.0, unit="m"),
            "bend_deg": Param("angle of the middle leg", 20.0, 60.0, unit="deg"),
            "edges": _EDGES,
        },
        _s_bend,
    ),
    "turn": _Family(
        "one left or right turn of 30-120 deg, 0.6-1.5 m wide",
        {
            "angle_deg": Param("turn angle", 30.0, 120.0, unit="deg"),
            "width_m": Param("hallway width", 0.6, 1.5, unit="m"),
            "direction": Param("turn direction", choices=("left", "right")),
            "edges": _EDGES,
        },
        _turn,
    ),
    "doorway": _Family(
        "one to three walls with 0.8 m doorways, offset",
        {
            "doors": Param("doorways in sequence", 1, 3, integer=True),
            "door_m": Param("clear width of a doorway", 0.8, 1.0, unit="m"),
            "room_width_m": Param("width of the room the walls cross", 2.5, 4.0, unit="m"),
            "spacing_m": Param("distance between doorways", 2.0, 3.0, unit="m"),
        },
        _doorway,
    ),
    "room": _Family(
        "walled room with furniture (boxes, tables, a taped rug)",
        {
            "furniture": Param("pieces of furniture", 2, 5, integer=True),
            "room_width_m": Param("room width", 4.0, 7.0, unit="m"),
            "room_length_m": Param("room length", 5.0, 8.0, unit="m"),
        },
        _room,
    ),
    "crossing": _Family(
        "1-3 projected obstacles on tracks at 0-90 deg to the route",
        {
            "obstacles": Param("projected obstacles", 1, 3, integer=True),
            **_OBSTACLES,
            "shape": Param("obstacle shape", choices=("circle", "box")),
            "width_m": Param("taped hallway width", 1.2, 2.0, unit="m"),
        },
        lambda rng, p: _crossing(rng, p, p["_given"]),
    ),
    "crossing-loop": _Family(
        "1-2 projected obstacles looping across the route at 30-90 deg",
        {
            "obstacles": Param("projected obstacles", 1, 2, integer=True),
            **_OBSTACLES,
            "angle_deg": Param("angle of the crossing sides to the route", 30.0, 90.0, unit="deg"),
            "width_m": Param("taped hallway width", 1.2, 2.0, unit="m"),
        },
        lambda rng, p: _crossing_loop(rng, p, p["_given"]),
    ),
    "braking": _Family(
        "braking test: taped lane with a speed light",
        {
            "lane_width_m": Param("lane width", 1.8, 3.0, unit="m"),
            "lane_length_m": Param("lane length", 4.5, 6.0, unit="m"),
            "threshold_mps": Param("speed at which the light turns red", 1.0, 1.4, unit="m/s"),
        },
        _braking,
    ),
    "composite": _Family(
        "corridor of 3-5 straights, turns, doorways, crossings",
        {
            "pieces": Param("pieces chained", 3, 5, integer=True),
            "width_m": Param("corridor width", 1.0, 1.6, unit="m"),
            "edges": _EDGES,
        },
        _composite,
    ),
}

# Parameters drawn per obstacle: without a value they are left to the family.
_PER_OBSTACLE = ("angle_deg", "speed_mps", "size_m", "shape")


def families() -> dict[str, str]:
    """Family name -> one-line description."""
    return {name: f.description for name, f in _FAMILIES.items()}


def family_params(family: str) -> dict[str, Param]:
    """The parameters of ``family`` (``rotation_deg`` included), with their ranges."""
    return {**_family(family).params, "rotation_deg": _ROTATION}


def _family(name: str) -> _Family:
    if name not in _FAMILIES:
        raise GenerateError(f"unknown course family {name!r}; families: {', '.join(_FAMILIES)}")
    return _FAMILIES[name]


def _name(family: str, seed: int) -> str:
    return f"{family}-s{seed}"


def generate_course(family: str, seed: int, **params: Any) -> dict[str, Any]:
    """The course of ``family`` for ``seed`` as the YAML mapping (SPEC §7).

    Parameters
    ----------
    family : str
        One of :func:`families`.
    seed : int
        Seeds the generator: the same family, seed and parameters give the same course.
    **params
        Fixed values for the family's parameters (:func:`family_params`); the others are drawn.

    Raises
    ------
    GenerateError
        An unknown family or parameter, or a value outside its range (one line).
    """
    fam = _family(family)
    specs = family_params(family)
    for key in params:
        if key not in specs:
            raise GenerateError(
                f"{family}: unknown parameter {key!r}; {family} takes {', '.join(specs)}"
            )
    try:
        given = {k: specs[k].check(k, v) for k, v in params.items()}
    except GenerateError as err:
        raise GenerateError(f"{family}: {err}") from None
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise GenerateError(f"--seed: expected a whole number >= 0, got {seed!r}")
    rng = random.Random(f"{family}#{seed}")
    values: dict[str, Any] = {}
    for key, spec in specs.items():  # drawn in a fixed order, whether or not given
        drawn = spec.draw(rng)
        values[key] = given.get(key, drawn)
    values["_given"] = {k: v for k, v in given.items() if k in _PER_OBSTACLE}
    layout = fam.build(rng, values)
    return layout.mapping(_name(family, seed), values["rotation_deg"])


def course_yaml(mapping: dict[str, Any], command: str = "") -> str:
    """The YAML text of a generated course, with a header saying how to make it again."""
    head = "# Generated by pure-courses (issue #18)"
    if command:
        head += f": {command}"
    body = yaml.safe_dump(
        mapping, sort_keys=False, default_flow_style=None, width=100, allow_unicode=True
    )
    return f"{head}\n{body}"


def generated_course(family: str, seed: int, **params: Any):
    """The generated course, validated and built by the course loader (:func:`parse_course`)."""
    from pure_courses.course import parse_course  # the loader's public entry point

    mapping = generate_course(family, seed, **params)
    text = course_yaml(mapping, _command(family, seed, params))
    return parse_course(mapping, f"<generated {mapping['name']}>", text)


def _command(family: str, seed: int, params: dict[str, Any]) -> str:
    extra = "".join(f" --param {k}={v}" for k, v in params.items())
    return f"pure-courses generate {family} --seed {seed}{extra}"


def parse_param(text: str, family: str) -> tuple[str, Any]:
    """``key=value`` from ``--param`` -> (key, value), typed and checked against ``family``'s
    parameter; a :class:`GenerateError` ``--param ...`` line otherwise."""
    key, sep, value = text.partition("=")
    key, value = key.strip(), value.strip()
    if not sep or not key:
        raise GenerateError(f"--param: expected key=value, got {text!r}")
    specs = family_params(family)
    if key not in specs:
        raise GenerateError(
            f"--param: {family} has no parameter {key!r}; it takes {', '.join(specs)}"
        )
    spec = specs[key]
    typed: Any = value
    if not spec.choices:
        try:
            typed = float(value)
        except ValueError:
            raise GenerateError(
                f"--param {key}: expected a number in {spec.describe()}, got {value!r}"
            ) from None
    try:
        return key, spec.check(key, typed)
    except GenerateError as err:
        raise GenerateError(f"--param {err}") from None


def parse_generate_spec(text: str, option: str = "--generate") -> tuple[str, int, int]:
    """``FAMILY:COUNT[:SEED]`` -> (family, count, first seed; default 0), checked."""
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise GenerateError(f"{option}: expected FAMILY:COUNT[:SEED], got {text!r}")
    family = parts[0]
    try:
        _family(family)
    except GenerateError as err:
        raise GenerateError(f"{option}: {err}") from None
    try:
        count = int(parts[1])
        seed = int(parts[2]) if len(parts) == 3 else 0
    except ValueError:
        raise GenerateError(
            f"{option}: COUNT and SEED are whole numbers in FAMILY:COUNT[:SEED], got {text!r}"
        ) from None
    if count < 1:
        raise GenerateError(f"{option}: COUNT must be a whole number >= 1, got {count}")
    if seed < 0:
        raise GenerateError(f"{option}: SEED must be a whole number >= 0, got {seed}")
    return family, count, seed


def write_generated(family: str, count: int, seed: int, directory) -> list:
    """Write ``count`` courses of ``family`` from ``seed`` on into ``directory`` (created);
    returns their paths."""
    from pathlib import Path

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for s in range(seed, seed + count):
        mapping = generate_course(family, s)
        path = out / f"{mapping['name']}.yaml"
        path.write_text(course_yaml(mapping, _command(family, s, {})), encoding="utf-8")
        paths.append(path)
    return paths
