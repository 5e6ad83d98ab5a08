"""The static content of a recording: the course drawn with the SDK's archetypes.

:func:`log_course` logs, once and static, everything a recording of a course begins with (the
course's lines, the start arrow, the indicator and projected-obstacle shapes, the device's and
trail's styles, the series' names and colours).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import rerun as rr

from pure_courses.course import Course
from pure_courses.course.geometry import circle_outline
from pure_courses.telemetry import columns as C
from pure_courses.telemetry import entities as E
from pure_courses.telemetry.entities import (
    BLUE,
    CYAN,
    DARK,
    DEVICE_FILL,
    GREEN,
    GREY,
    LILAC,
    LILAC_LIGHT,
    MARK_RADIUS_M,
    RGB,
    TAPE_YELLOW,
    TRAIL_COLOR,
    TRAIL_RADIUS_M,
    Z_DISC,
    Z_LINES,
)

__all__ = ["course_archetypes", "course_lines", "log_course"]


def course_lines(course: Course) -> list[tuple[str, Any, RGB, float]]:
    """Every line of ``course`` as ``(label, points, colour, radius)``, in drawing order."""

    def edge_color(edges: str) -> RGB:
        return DARK if edges == "wall" else TAPE_YELLOW

    (x0, y0), (x1, y1) = course.arena.min, course.arena.max
    lines: list[tuple[str, Any, RGB, float]] = [
        ("arena", [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)], GREY, 0.005)
    ]
    lines += [(f"walls[{i}]", w, DARK, 0.03) for i, w in enumerate(course.walls)]
    lines += [(f"tape[{i}]", t, TAPE_YELLOW, 0.02) for i, t in enumerate(course.tape)]
    for i, hallway in enumerate(course.hallways):
        for side, line in zip(("left", "right"), hallway.edge_lines(), strict=True):
            label = f"hallways[{i}] {side} edge ({hallway.edges})"
            lines.append((label, line, edge_color(hallway.edges), 0.02))
    for i, o in enumerate(course.static_obstacles):
        label = f"static_obstacles[{i}] {o.shape} ({o.edges})"
        lines.append((label, o.outline(), edge_color(o.edges), 0.025))
    lines += [(f"gate {i}", g, BLUE, 0.012) for i, g in enumerate(course.checkpoints)]
    lines.append(("route", course.route, CYAN, 0.008))
    goal = course.goal
    lines.append(("goal", circle_outline(goal.center, goal.radius, 48), GREEN, 0.015))
    for i, ob in enumerate(course.projected_obstacles):
        lines.append((f"projected_paths[{i}]", ob.track, LILAC, 0.006))
    return lines


def log_course(
    log: rr.RecordingStream,
    course: Course,
    footprint_radius: float,
    sens_keys: tuple[str, ...],
) -> None:
    """Everything static a recording of ``course`` begins with, logged to ``log``. Few
    entities: each is a chunk (the SDK's cost, and the footer's, is per chunk)."""
    for entity, archetypes in course_archetypes(course, footprint_radius, sens_keys):
        log.log(entity, *archetypes, static=True)


@functools.lru_cache(maxsize=32)
def course_archetypes(
    course: Course, footprint_radius: float, sens_keys: tuple[str, ...]
) -> tuple[tuple[str, tuple[Any, ...]], ...]:
    """``(entity, archetypes)`` of :func:`log_course`, built (converted to Arrow) once per course
    in a process: a batch records each course many times."""
    out: list[tuple[str, tuple[Any, ...]]] = [(E.MAP, (rr.ViewCoordinates.RIGHT_HAND_Z_UP,))]
    lines = course_lines(course)
    start = course.start
    heading = [0.4 * math.cos(start.heading_rad), 0.4 * math.sin(start.heading_rad), 0.0]
    strips = rr.LineStrips3D(
        [C.xyz(points, Z_LINES) for _, points, _, _ in lines],
        colors=[color for _, _, color, _ in lines],
        radii=[radius for _, _, _, radius in lines],
        labels=[label for label, _, _, _ in lines],
        show_labels=False,
    )
    arrow = rr.Arrows3D(
        origins=[[start.x, start.y, Z_LINES]], vectors=[heading], colors=[GREY], labels=["start"]
    )
    out.append((E.COURSE, (strips, arrow)))
    for i, ind in enumerate(course.indicators):
        disc = rr.Ellipsoids3D(
            centers=[[*ind.center, Z_DISC]],
            half_sizes=[[ind.radius, ind.radius, 0.002]],
            fill_mode="Solid",
            labels=[f"indicator {i} (red above {ind.threshold_mps:g} m/s)"],
            show_labels=False,
        )
        out.append((E.indicator_entity(i), (disc,)))
    for i, ob in enumerate(course.projected_obstacles):
        if ob.shape == "circle":
            half = [[ob.radius, ob.radius, 0.003]]
            shape = rr.Ellipsoids3D(half_sizes=half, colors=[LILAC_LIGHT], fill_mode="Solid")
        else:
            half = [[ob.size[0] / 2, ob.size[1] / 2, 0.003]]
            shape = rr.Boxes3D(half_sizes=half, colors=[LILAC_LIGHT], fill_mode="Solid")
        out.append((E.projected_entity(i), (shape,)))
    r = footprint_radius
    # Static values shadow temporal ones of the same component: only the styles are static
    # (the device's centres, origins and vectors are temporal).
    device = (
        rr.Ellipsoids3D.from_fields(
            half_sizes=[[r, r, 0.005]], colors=[DEVICE_FILL], fill_mode="Solid"
        ),
        rr.Arrows3D.from_fields(colors=[BLUE], radii=[0.02]),
    )
    out.append((E.DEVICE, device))
    trail = rr.LineStrips3D.from_fields(colors=[TRAIL_COLOR], radii=[TRAIL_RADIUS_M])
    out.append((E.TRAIL, (trail,)))
    out.append((E.EVENT_MARKS, (rr.Points3D.from_fields(radii=[MARK_RADIUS_M]),)))
    for s in (*C.SERIES, C.MOTORS, C.CLEARANCE):
        out.append((s.path, (rr.SeriesLines(names=list(s.names), colors=list(s.colors)),)))
    if sens_keys:
        out.append((E.SENSITIVITIES, (rr.SeriesLines(names=list(sens_keys)),)))
    return tuple(out)
