"""Course families of hallways, turns, doorways, rooms, the braking lane and composites
(:mod:`pure_courses.course.generate`)."""

from __future__ import annotations

import itertools
import math
import random
from typing import Any

from pure_courses.course.crossings import _crossing_track
from pure_courses.course.layout import (
    END_PAST_M,
    FOOTPRINT_M,
    GAP_MARGIN_M,
    START_BACK_M,
    GenerateError,
    _ahead,
    _box,
    _Layout,
    _polyline_distance,
    _route_length,
    _segment_distance,
    _time_limit,
)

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
