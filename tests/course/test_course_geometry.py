"""Hallway expansion keeps the free width equal to the declared width, corners included."""

from __future__ import annotations

import math

import pytest

from pure_courses.course import list_courses, load_course
from pure_courses.course.geometry import (
    GeometryError,
    Point,
    Polyline,
    box_outline,
    circle_outline,
    distance,
    hallway_edges,
    point_along,
    point_in_polygon,
    point_polyline_distance,
    point_segment_distance,
    polygon_area,
    polyline_length,
    segments_intersect,
    turn_angles,
)

TOL_M = 1e-3  # ±1 mm
STEP_M = 0.005


def _samples(line: Polyline, step: float = STEP_M) -> list[Point]:
    length = polyline_length(line)
    n = max(2, math.ceil(length / step))
    return [point_along(line, length * i / n) for i in range(n + 1)]


def _line_distance(p: Point, a: Point, b: Point) -> float:
    """Distance from p to the infinite line through a and b."""
    (ax, ay), (bx, by) = a, b
    return abs((bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax)) / distance(a, b)


def free_width_faults(
    centerline: Polyline, left: Polyline, right: Polyline, width: float
) -> list[str]:
    """Everything wrong with ``left``/``right`` as edges of a hallway of free ``width``.

    1. From every point sampled along one edge, the other edge polyline is at least
       ``width`` away (no pinch anywhere), and the smallest such distance is ``width``.
    2. At every corner the inner edge vertex is exactly ``width`` from the outer edge
       polyline (the pinch point of a corner), and the outer vertex is exactly ``width``
       from the lines of both adjacent inner edge segments (offset lines intersected).
    3. Square ends: the two end points are ``width`` apart.
    """
    faults = []
    for name, a, b in (("left", left, right), ("right", right, left)):
        d = [point_polyline_distance(p, b) for p in _samples(a)]
        if min(d) < width - TOL_M:
            faults.append(f"{name} edge pinches to {min(d):.4f} m")
        if abs(min(d) - width) > TOL_M:
            faults.append(f"{name} edge: narrowest {min(d):.4f} m != {width}")
    turns = turn_angles(centerline)
    for k in range(1, len(centerline) - 1):
        if abs(turns[k]) < 1e-9:
            continue
        inner, outer = (left, right) if turns[k] > 0 else (right, left)
        d_inner = point_polyline_distance(inner[k], outer)
        if abs(d_inner - width) > TOL_M:
            faults.append(f"corner {k}: inner vertex {d_inner:.4f} m from the outer edge")
        for a, b in ((inner[k - 1], inner[k]), (inner[k], inner[k + 1])):
            d_outer = _line_distance(outer[k], a, b)
            if abs(d_outer - width) > TOL_M:
                faults.append(f"corner {k}: outer vertex {d_outer:.4f} m from an inner line")
    for end in (0, -1):
        if abs(distance(left[end], right[end]) - width) > TOL_M:
            faults.append("ends are not square")
    return faults


def naive_edges(centerline: Polyline, width: float) -> tuple[Polyline, Polyline]:
    """Offset each vertex by width/2 along the unit bisector normal: NOT mitred."""
    out = []
    for sign in (1.0, -1.0):
        pts = []
        for k, p in enumerate(centerline):
            normals = []
            for i in (k - 1, k):
                if 0 <= i < len(centerline) - 1:
                    (ax, ay), (bx, by) = centerline[i], centerline[i + 1]
                    length = math.hypot(bx - ax, by - ay)
                    normals.append((-(by - ay) / length, (bx - ax) / length))
            nx, ny = sum(n[0] for n in normals), sum(n[1] for n in normals)
            norm = math.hypot(nx, ny)
            pts.append((p[0] + sign * width / 2 * nx / norm, p[1] + sign * width / 2 * ny / norm))
        out.append(tuple(pts))
    return out[0], out[1]


SYNTHETIC = {
    "left 90": (((0.0, 0.0), (0.0, 3.0), (-3.0, 3.0)), 0.6),
    "right 90": (((0.0, 0.0), (0.0, 3.0), (3.0, 3.0)), 0.9),
    "45": (((0.0, 0.0), (0.0, 3.0), (2.0, 5.0)), 1.2),
    "135": (((0.0, 0.0), (0.0, 4.0), (3.0, 1.0)), 1.2),
    "zigzag": (((0.0, 0.0), (0.0, 3.0), (2.0, 5.0), (2.0, 8.0), (5.0, 8.0)), 0.9),
    "s-bend": (((0.0, 0.0), (0.0, 3.0), (1.5, 3.0), (1.5, 6.0)), 1.2),
    "u-turn": (((0.0, 0.0), (0.0, 3.0), (1.6, 3.0), (1.6, 0.0)), 0.8),
    "straight with a collinear vertex": (((0.0, 0.0), (0.0, 2.0), (0.0, 5.0)), 0.6),
}


@pytest.mark.parametrize("name", sorted(SYNTHETIC))
def test_mitred_edges_keep_the_free_width(name: str) -> None:
    centerline, width = SYNTHETIC[name]
    left, right = hallway_edges(centerline, width)
    assert free_width_faults(centerline, left, right, width) == []


def test_the_measurement_catches_unmitred_corners() -> None:
    """A bisector offset without the 1/cos(θ/2) stretch narrows every corner."""
    centerline, width = SYNTHETIC["left 90"]
    left, right = naive_edges(centerline, width)
    faults = free_width_faults(centerline, left, right, width)
    assert any("pinches" in f for f in faults)
    assert any("inner vertex" in f for f in faults)


HALLWAYS = [
    (path.stem, i) for path in list_courses() for i, _ in enumerate(load_course(path).hallways)
]


def test_shipped_courses_have_hallways() -> None:
    assert len(HALLWAYS) >= 9


@pytest.mark.parametrize(("stem", "index"), HALLWAYS)
def test_shipped_hallway_free_width_equals_declared(stem: str, index: int) -> None:
    from pure_courses.paths import courses_dir

    hallway = load_course(courses_dir() / f"{stem}.yaml").hallways[index]
    left, right = hallway.edge_lines()
    assert free_width_faults(hallway.centerline, left, right, hallway.width) == []
    # the edges keep half the width from the centreline all along
    for edge in (left, right):
        for i in range(len(edge) - 1):
            a, b = edge[i], edge[i + 1]
            assert _line_distance(a, *hallway.centerline[i : i + 2]) == pytest.approx(
                hallway.width / 2, abs=1e-9
            )
            assert _line_distance(b, *hallway.centerline[i : i + 2]) == pytest.approx(
                hallway.width / 2, abs=1e-9
            )


def test_ninety_degree_corner_vertices() -> None:
    left, right = hallway_edges(((0.0, 0.0), (0.0, 2.0), (-2.0, 2.0)), 1.0)  # a left turn
    assert left[1] == pytest.approx((-0.5, 1.5))  # inner, cut back by w/2 tan 45° = 0.5
    assert right[1] == pytest.approx((0.5, 2.5))  # outer mitre, w/2 √2 from the corner
    assert distance(right[1], (0.0, 2.0)) == pytest.approx(0.5 * math.sqrt(2))


def test_corner_that_would_fold_is_refused() -> None:
    with pytest.raises(GeometryError) as info:
        hallway_edges(((0.0, 0.0), (0.0, 3.0), (0.5, 3.0), (0.5, 0.0)), 0.8)
    assert info.value.index == 2
    hallway_edges(((0.0, 0.0), (0.0, 3.0), (0.8, 3.0), (0.8, 0.0)), 0.8)  # just fits
    with pytest.raises(GeometryError, match="turns back"):
        hallway_edges(((0.0, 0.0), (0.0, 3.0), (0.0, 1.0)), 0.8)


def test_primitives() -> None:
    assert point_segment_distance((0.0, 1.0), ((-1.0, 0.0), (1.0, 0.0))) == 1.0
    assert point_segment_distance((3.0, 4.0), ((0.0, 0.0), (0.0, 0.0))) == 5.0
    assert point_segment_distance((2.0, 1.0), ((-1.0, 0.0), (1.0, 0.0))) == pytest.approx(
        math.sqrt(2)
    )
    assert segments_intersect(((0, 0), (2, 2)), ((0, 2), (2, 0)))
    assert segments_intersect(((0, 0), (2, 0)), ((2, 0), (3, 1)))  # touching counts
    assert not segments_intersect(((0, 0), (1, 0)), ((0, 1), (1, 1)))
    assert not segments_intersect(((0, 0), (1, 0)), ((2, 0), (3, 0)))  # collinear, apart
    square = box_outline((1.0, 1.0), (2.0, 2.0))
    assert polygon_area(square) == pytest.approx(4.0)
    assert point_in_polygon((1.0, 1.0), square) and not point_in_polygon((3.0, 1.0), square)
    circle = circle_outline((0.0, 0.0), 1.0)
    # circumscribed: every side is tangent, so no side comes closer than the radius
    assert point_polyline_distance((0.0, 0.0), circle) == pytest.approx(1.0)
    assert point_along(((0.0, 0.0), (1.0, 0.0), (1.0, 1.0)), 1.5) == (1.0, 0.5)
    assert point_along(((0.0, 0.0), (1.0, 0.0)), 5.0) == (1.0, 0.0)
