"""Planar course geometry: polylines, distances, outlines and the mitred hallway expansion.

Pure functions on plain tuples, in metres, world frame (x east, y north). Nothing here knows
about YAML; :mod:`pure_courses.course.model` calls it to build and check a course.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

__all__ = [
    "CIRCLE_OUTLINE_SIDES",
    "GeometryError",
    "Point",
    "Polyline",
    "Segment",
    "box_outline",
    "circle_outline",
    "closed",
    "distance",
    "hallway_edges",
    "offset_polyline",
    "point_along",
    "point_in_polygon",
    "point_polyline_distance",
    "point_segment_distance",
    "polygon_area",
    "polyline_length",
    "polyline_segments",
    "segments_intersect",
    "turn_angles",
]

Point = tuple[float, float]
"""A point ``(x, y)`` in metres."""
Segment = tuple[Point, Point]
"""A straight segment ``((x0, y0), (x1, y1))`` in metres."""
Polyline = tuple[Point, ...]
"""Consecutive points joined by straight segments, in metres."""

CIRCLE_OUTLINE_SIDES = 32
"""Sides of the regular polygon that stands in for a circle in segment lists."""

_TOL_M = 1e-9  # below a nanometre two coordinates are the same point


class GeometryError(ValueError):
    """Impossible geometry at one vertex of a polyline.

    Parameters
    ----------
    index : int
        Index of the offending vertex in the input polyline.
    message : str
        What is wrong, in words a course author understands.
    """

    def __init__(self, index: int, message: str):
        super().__init__(message)
        self.index = index
        self.message = message


def distance(a: Point, b: Point) -> float:
    """Euclidean distance between two points, m."""
    return math.hypot(b[0] - a[0], b[1] - a[1])


def closed(points: Sequence[Point]) -> Polyline:
    """Return ``points`` with the first point repeated at the end (if it is not already)."""
    pts = tuple(points)
    if pts and distance(pts[0], pts[-1]) > _TOL_M:
        pts = (*pts, pts[0])
    return pts


def polyline_segments(points: Sequence[Point]) -> tuple[Segment, ...]:
    """The segments ``(p[i], p[i+1])`` of a polyline (close it first with :func:`closed`)."""
    return tuple((points[i], points[i + 1]) for i in range(len(points) - 1))


def polyline_length(points: Sequence[Point]) -> float:
    """Total length of a polyline, m."""
    return sum(distance(points[i], points[i + 1]) for i in range(len(points) - 1))


def point_along(points: Sequence[Point], s: float) -> Point:
    """The point at arc length ``s`` (m) along a polyline, clamped to its ends."""
    if s <= 0.0:
        return points[0]
    for i in range(len(points) - 1):  # runs every world step for each projected obstacle
        a, b = points[i], points[i + 1]
        seg = math.hypot(b[0] - a[0], b[1] - a[1])
        if s <= seg:
            f = s / seg
            return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))
        s -= seg
    return points[-1]


def point_segment_distance(p: Point, segment: Segment) -> float:
    """Shortest distance from a point to a segment, m."""
    (ax, ay), (bx, by) = segment
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    if length2 <= _TOL_M * _TOL_M:
        return distance(p, (ax, ay))
    t = max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.hypot(p[0] - (ax + t * dx), p[1] - (ay + t * dy))


def point_polyline_distance(p: Point, points: Sequence[Point]) -> float:
    """Shortest distance from a point to a polyline, m."""
    if len(points) == 1:
        return distance(p, points[0])
    return min(point_segment_distance(p, seg) for seg in polyline_segments(points))


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def segments_intersect(s1: Segment, s2: Segment) -> bool:
    """Whether two closed segments share at least one point (touching counts)."""
    (p, q), (r, s) = s1, s2
    d1, d2 = _cross(r, s, p), _cross(r, s, q)
    d3, d4 = _cross(p, q, r), _cross(p, q, s)
    if ((d1 > _TOL_M and d2 < -_TOL_M) or (d1 < -_TOL_M and d2 > _TOL_M)) and (
        (d3 > _TOL_M and d4 < -_TOL_M) or (d3 < -_TOL_M and d4 > _TOL_M)
    ):
        return True
    # Collinear or touching cases: an endpoint lies on the other segment.
    return (
        point_segment_distance(p, s2) <= _TOL_M
        or point_segment_distance(q, s2) <= _TOL_M
        or point_segment_distance(r, s1) <= _TOL_M
        or point_segment_distance(s, s1) <= _TOL_M
    )


def polygon_area(points: Sequence[Point]) -> float:
    """Signed area of a polygon (shoelace), m²; positive when counter-clockwise.

    The polygon is closed implicitly; a repeated last point is harmless.
    """
    n = len(points)
    twice = sum(
        points[i][0] * points[(i + 1) % n][1] - points[(i + 1) % n][0] * points[i][1]
        for i in range(n)
    )
    return 0.5 * twice


def point_in_polygon(p: Point, points: Sequence[Point]) -> bool:
    """Whether ``p`` lies strictly inside a polygon (even-odd rule; implicit closure)."""
    inside = False
    n = len(points)
    x, y = p
    for i in range(n):
        (x0, y0), (x1, y1) = points[i], points[(i + 1) % n]
        if (y0 > y) != (y1 > y):
            x_cross = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            if x < x_cross:
                inside = not inside
    return inside


def box_outline(center: Point, size: tuple[float, float]) -> Polyline:
    """Closed outline of an axis-aligned box ``size = (w, h)`` centred at ``center``, m."""
    cx, cy = center
    hw, hh = size[0] / 2.0, size[1] / 2.0
    return closed(((cx - hw, cy - hh), (cx + hw, cy - hh), (cx + hw, cy + hh), (cx - hw, cy + hh)))


def circle_outline(center: Point, radius: float, sides: int = CIRCLE_OUTLINE_SIDES) -> Polyline:
    """Closed regular polygon *circumscribing* a circle (it never cuts into the circle).

    The vertices sit at ``radius / cos(pi / sides)`` so every side is tangent to the circle:
    a collision or clearance computed on the outline is conservative by at most
    ``radius (1 / cos(pi / sides) - 1)`` (0.5 % of the radius for 32 sides).
    """
    r_vertex = radius / math.cos(math.pi / sides)
    cx, cy = center
    return closed(
        tuple(
            (
                cx + r_vertex * math.cos(2.0 * math.pi * k / sides),
                cy + r_vertex * math.sin(2.0 * math.pi * k / sides),
            )
            for k in range(sides)
        )
    )


def _unit_directions(points: Sequence[Point]) -> list[Point]:
    dirs = []
    for a, b in polyline_segments(points):
        length = distance(a, b)
        dirs.append(((b[0] - a[0]) / length, (b[1] - a[1]) / length))
    return dirs


def turn_angles(points: Sequence[Point]) -> list[float]:
    """Signed turn at every vertex, rad (counter-clockwise positive; 0 at both ends)."""
    dirs = _unit_directions(points)
    turns = [0.0]
    for d1, d2 in itertools.pairwise(dirs):
        turns.append(math.atan2(d1[0] * d2[1] - d1[1] * d2[0], d1[0] * d2[0] + d1[1] * d2[1]))
    turns.append(0.0)
    return turns


def offset_polyline(points: Sequence[Point], offset: float) -> Polyline:
    """Offset a polyline sideways by ``offset`` (m; positive = left of travel), mitred.

    Every segment is shifted along its left normal :math:`n_i` by ``offset``, and the two
    shifted lines meeting at an interior vertex :math:`p_k` are intersected:

    .. math:: q_k = p_k + d \\, \\frac{n_{k-1} + n_k}{1 + n_{k-1} \\cdot n_k}

    so each edge segment stays at exactly ``|offset|`` from its centreline segment, corners
    included. The two end points are offset along the end segments' normals (square ends).

    Raises
    ------
    GeometryError
        If the polyline turns back on itself at a vertex (a turn of 180°).
    """
    dirs = _unit_directions(points)
    normals = [(-dy, dx) for dx, dy in dirs]
    (x0, y0), (nx0, ny0) = points[0], normals[0]
    out = [(x0 + offset * nx0, y0 + offset * ny0)]
    for k in range(1, len(points) - 1):
        n1, n2 = normals[k - 1], normals[k]
        denom = 1.0 + n1[0] * n2[0] + n1[1] * n2[1]
        if denom < 1e-9:
            raise GeometryError(k, "the line turns back on itself (a 180° turn)")
        scale = offset / denom
        out.append((points[k][0] + scale * (n1[0] + n2[0]), points[k][1] + scale * (n1[1] + n2[1])))
    (xn, yn), (nxn, nyn) = points[-1], normals[-1]
    out.append((xn + offset * nxn, yn + offset * nyn))
    return tuple(out)


def hallway_edges(centerline: Sequence[Point], width: float) -> tuple[Polyline, Polyline]:
    """Expand a hallway centreline into its ``(left, right)`` edge polylines.

    Corners are mitred (:func:`offset_polyline` at ``±width / 2``), so the perpendicular
    distance between the edges — the free width — equals ``width`` everywhere, corners
    included. The ends are square (perpendicular to the end segments) and left open: no cap
    line joins the two edges, so the device can enter and leave.

    Parameters
    ----------
    centerline : sequence of Point
        At least two points, no zero-length segments, m.
    width : float
        Free width between the edges, m (> 0).

    Returns
    -------
    (left, right) : tuple of Polyline
        Left and right edges as seen travelling along the centreline, one point per
        centreline vertex.

    Raises
    ------
    GeometryError
        If a centreline segment is too short for the corners at its ends: on the inside of a
        turn of angle :math:`\\theta` the edge is cut back by :math:`(w/2) \\tan(\\theta/2)`,
        and the cuts from both ends of a segment must fit in it, or the inner edge folds over.

    Examples
    --------
    >>> left, right = hallway_edges([(0.0, 0.0), (0.0, 2.0), (2.0, 2.0)], 1.0)
    >>> left
    ((-0.5, 0.0), (-0.5, 2.5), (2.0, 2.5))
    >>> right
    ((0.5, 0.0), (0.5, 1.5), (2.0, 1.5))
    """
    half = width / 2.0
    turns = turn_angles(centerline)
    cuts = []
    for k, theta in enumerate(turns):
        if abs(theta) > math.pi - 1e-6:
            raise GeometryError(k, "the centreline turns back on itself (a 180° turn)")
        cuts.append(half * math.tan(theta / 2.0))
    for i in range(len(centerline) - 1):
        needed = abs(cuts[i] + cuts[i + 1])
        length = distance(centerline[i], centerline[i + 1])
        if needed > length + 1e-9:
            raise GeometryError(
                i + 1,
                f"the centreline segment from point {i} to point {i + 1} is {length:.3g} m long "
                f"but its corners need {needed:.3g} m at a width of {width:g} m "
                "(the inner edge would fold over); lengthen it, soften the turn or narrow "
                "the hallway",
            )
    return offset_polyline(centerline, half), offset_polyline(centerline, -half)
