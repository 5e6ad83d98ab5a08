"""The Rerun blueprint of a run: the map, the plots grouped by plane, the logs and the score card.

Layout (left: where the device is and what happened; right: how it got there)::

    +---------------------------+-----------------------------------------+
    |                           | Speed and command speed [m/s]           |
    |  Map (top-down 3-D view   +-----------------------------------------+
    |  of the floor, z up)      | tabs: Sagittal | Frontal | Yaw |        |
    |                           |       Drivetrain | Contact |            |
    +---------------------------+       Sensitivities | Score card        |
    |  Event log                |                                         |
    +---------------------------+-----------------------------------------+

Each plane tab stacks two plots, one unit each: the tilt θ, lean ζ and lean target [deg] above
the interaction moment τ_p, hip torque τ_R and drivetrain torque τ [N m] (a click on a legend
entry hides a series); *Yaw* the twist, twist target and heading [deg], the yaw rate [deg/s] and
the spin torque [N m]; *Drivetrain* the three motor torques against the motor limit; *Contact*
the wall force and the clearance. Lean otherwise: every view and container is a chunk or two of
every recording (14 views, 7 containers). Entity paths are those of
:mod:`pure_courses.telemetry.entities`.
"""

from __future__ import annotations

import rerun.blueprint as rrb

from pure_courses.course import Course
from pure_courses.telemetry import entities as E

__all__ = ["EYE_HEIGHT_PER_EXTENT", "make_blueprint"]

EYE_HEIGHT_PER_EXTENT = 1.25  # camera height over the arena's larger side (top-down view)


def _plot(origin: str, name: str) -> rrb.TimeSeriesView:
    return rrb.TimeSeriesView(origin=f"/{origin}", name=name)


def _map_view(course: Course) -> rrb.Spatial3DView:
    (x0, y0), (x1, y1) = course.arena.min, course.arena.max
    cx, cy = (x0 + x1) / 2.0, (y0 + y1) / 2.0
    height = EYE_HEIGHT_PER_EXTENT * max(x1 - x0, y1 - y0, 1.0)
    eye = rrb.EyeControls3D(
        kind=rrb.Eye3DKind.Orbital,
        position=[cx, cy, height],
        look_target=[cx, cy, 0.0],
        eye_up=[0.0, 1.0, 0.0],  # north up on the screen
    )
    return rrb.Spatial3DView(
        origin=f"/{E.MAP}",
        name=f"Map — {course.name}",
        eye_controls=eye,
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
        rrb.TextDocumentView(origin=f"/{E.SCORE_CARD}", name="score card"),
    )
    logs = rrb.TextLogView(origin="/log", name="Events (infractions: WARN, falls: ERROR)")
    layout = rrb.Horizontal(
        rrb.Vertical(_map_view(course), logs, row_shares=[3, 1]),
        rrb.Vertical(
            _plot("plots/speed_mps", "speed and command speed [m/s]"), tabs, row_shares=[1, 2]
        ),
        column_shares=[3, 2],
    )
    # No TimePanel: ``sim_time`` is the recording's only timeline, the one the viewer selects.
    return rrb.Blueprint(layout, auto_views=False, collapse_panels=False)
