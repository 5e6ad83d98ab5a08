"""The Rerun blueprint of a run: the map, the plots grouped by plane, the logs and the score card.

Layout (left: where the device is, how the run scored and what happened; right: how it got
there)::

    +--------------------+--------+-----------------------------------------+
    |                    |        | Speed and command speed [m/s]           |
    |  Map (top-down 3-D | Score  +-----------------------------------------+
    |  view of the floor,| card   | tabs: Sagittal | Frontal | Yaw |        |
    |  z up, fitted to   |        |       Drivetrain | Contact |            |
    |  the course)       |        |       Sensitivities                     |
    +--------------------+--------+                                         |
    |  Event log                  |                                         |
    +-----------------------------+-----------------------------------------+

The map is framed on the course: the camera looks straight down on the centre of the course's
extent (arena, walls, route, goal) from the height at which that extent, plus a margin, fills the
map view at the layout's proportions (:func:`map_eye`).
The trail's rows are segments of the path: the map shows every one from the start of the run up
to the time cursor (a visible time range on that entity alone).

Each plane tab stacks two plots, one unit each: the tilt θ, lean ζ and lean target [deg] above
the interaction moment τ_p, hip torque τ_R and drivetrain torque τ [N m] (a click on a legend
entry hides a series); *Yaw* the twist, twist target and heading [deg], the yaw rate [deg/s] and
the spin torque [N m]; *Drivetrain* the three motor torques against the motor limit; *Contact*
the wall force and the clearance. Lean otherwise: every view and container is a chunk or two of
every recording (14 views, 8 containers). Entity paths are those of
:mod:`pure_courses.telemetry.entities`.
"""

from __future__ import annotations

import math

import numpy as np
import rerun.blueprint as rrb

from pure_courses.course import Course
from pure_courses.telemetry import entities as E

__all__ = [
    "MAP_ASPECT",
    "MAP_MARGIN",
    "VIEWER_FOV_Y_DEG",
    "course_extent",
    "make_blueprint",
    "map_eye",
]

VIEWER_FOV_Y_DEG = 55.0  # the Rerun viewer's vertical field of view of a 3-D view
MAP_ASPECT = 1.1  # width / height of the map view in this layout (a 16:9 window)
MAP_MARGIN = 1.08  # the extent plus 8 % fills the view


def _plot(origin: str, name: str) -> rrb.TimeSeriesView:
    return rrb.TimeSeriesView(origin=f"/{origin}", name=name)


def course_extent(course: Course) -> tuple[float, float, float, float]:
    """``(x0, y0, x1, y1)`` [m]: the box around the arena and every line drawn of the course."""
    from pure_courses.telemetry.course_static import course_lines

    pts = np.concatenate(
        [
            np.asarray(points, dtype=np.float64).reshape(-1, 2)
            for _, points, _, _ in course_lines(course)
        ]
    )
    (x0, y0), (x1, y1) = pts.min(axis=0), pts.max(axis=0)
    return float(x0), float(y0), float(x1), float(y1)


def map_eye(course: Course) -> tuple[list[float], list[float]]:
    """``(eye position, look target)`` [m] of the top-down map: above the centre of
    :func:`course_extent`, at the height at which the extent times :data:`MAP_MARGIN` fits a
    view of :data:`MAP_ASPECT` seen with :data:`VIEWER_FOV_Y_DEG`."""
    x0, y0, x1, y1 = course_extent(course)
    cx, cy = (x0 + x1) / 2.0, (y0 + y1) / 2.0
    half_h = MAP_MARGIN * max((y1 - y0) / 2.0, (x1 - x0) / 2.0 / MAP_ASPECT, 0.5)
    height = half_h / math.tan(math.radians(VIEWER_FOV_Y_DEG) / 2.0)
    return [cx, cy, height], [cx, cy, 0.0]


def _map_view(course: Course) -> rrb.Spatial3DView:
    position, target = map_eye(course)
    eye = rrb.EyeControls3D(
        kind=rrb.Eye3DKind.Orbital,
        position=position,
        look_target=target,
        eye_up=[0.0, 1.0, 0.0],  # north up on the screen
    )
    # The trail's segments: every row from the start up to the time cursor (not only the last).
    trail = rrb.VisibleTimeRanges(
        timeline=E.TIMELINE,
        start=rrb.TimeRangeBoundary.infinite(),
        end=rrb.TimeRangeBoundary.cursor_relative(),
    )
    return rrb.Spatial3DView(
        origin=f"/{E.MAP}",
        name=f"Map — {course.name}",
        eye_controls=eye,
        overrides={f"/{E.TRAIL}": trail},
    )


def make_blueprint(course: Course) -> rrb.Blueprint:
    """The default blueprint for a run on ``course`` (the map framed on its arena)."""
    planes = (
        rrb.Vertical(
            _plot(f"{E.PLOTS}/{p}/angles_deg", f"{p}: tilt, lean, lean target [deg]"),
            _plot(f"{E.PLOTS}/{p}/moments_nm", f"{p}: moments τ_p, τ_R, τ [N m]"),
            name=p,
        )
        for p in E.PLANES
    )
    yaw = rrb.Vertical(
        _plot(f"{E.YAW}/angles_deg", "twist, twist target, heading [deg]"),
        _plot(f"{E.YAW}/rate_deg_s", "yaw rate [deg/s]"),
        _plot(f"{E.YAW}/torque_nm", "spin torque [N m]"),
        name="yaw",
    )
    tabs = rrb.Tabs(
        *planes,
        yaw,
        _plot(E.DRIVETRAIN, "motor torques and limit [N m]"),
        _plot("plots/contact", "wall force (body frame) [N], clearance [m]"),
        _plot(E.SENSITIVITIES, "sensitivities"),
    )
    logs = rrb.TextLogView(origin="/log", name="Events (infractions: WARN, falls: ERROR)")
    card = rrb.TextDocumentView(origin=f"/{E.SCORE_CARD}", name="Score card")
    layout = rrb.Horizontal(
        rrb.Vertical(
            rrb.Horizontal(_map_view(course), card, column_shares=[2, 1]), logs, row_shares=[3, 1]
        ),
        rrb.Vertical(
            _plot("plots/speed_mps", "speed and command speed [m/s]"), tabs, row_shares=[1, 2]
        ),
        column_shares=[3, 2],
    )
    # The side panels start collapsed (room for the views); the time panel shows its controls.
    return rrb.Blueprint(
        layout,
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(state="collapsed", timeline=E.TIMELINE),
        auto_views=False,
    )
