"""Course families with projected obstacles crossing the route (:mod:`pure_courses.course.generate`):
tracks sized so a rider at a slow pace finds a free window at every crossing."""

from __future__ import annotations

import math
import random
from typing import Any

from pure_courses.course.layout import (
    CROSSING_MIN_DEG,
    DEAD_TIME_S,
    END_PAST_M,
    FOOTPRINT_M,
    GAP_MARGIN_M,
    SLOW_ACCEL_MPS2,
    SLOW_RIDER_MPS,
    START_BACK_M,
    WINDOW_MARGIN_S,
    _Layout,
    _route_length,
    _segment_distance,
    _time_limit,
)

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
