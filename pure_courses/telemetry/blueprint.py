"""The Rerun blueprint of a run: the map, the plots grouped by plane, the logs and the score card.

Layout (left: where the device is and what happened; right: how it got there)::

    +---------------------------+-----------------------------------------+
    |                           | Speed and command speed [m/s]           |
    |  Map (top-down 3-D view   +-----------------------------------------+
    |  of the floor, z up)      | tabs: Sagittal | Frontal | Yaw |        |
    |                           |       Drivetrain | Sensitivities |      |
    +---------------------------+       Score card                        |
    |  Event log                |                                         |
    +---------------------------+-----------------------------------------+

Each plane tab holds the tilt θ, lean ζ and lean target [deg] over the interaction moment τ_p,
hip torque τ_R and drivetrain torque τ [N m]; *Drivetrain* the three motor torques against the
motor limit, the wall force and the clearance. Entity paths are those of
:mod:`pure_courses.telemetry.entities`.
"""

from __future__ import annotations

import rerun.blueprint as rrb

from pure_courses.course import Course
from pure_courses.telemetry import entities as E

__all__ = ["EYE_HEIGHT_PER_EXTENT", "make_blueprint"]

EYE_HEIGHT_PER_EXTENT = 1.25  # camera height over the arena's larger side (top-down view)
GRID_SPACING_M = 1.0  # [m] floor grid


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
        line_grid=rrb.LineGrid3D(visible=True, spacing=GRID_SPACING_M),
    )


def _plane_tab(plane: str) -> rrb.Vertical:
    return rrb.Vertical(
        _plot(f"plots/{plane}/angles_deg", f"{plane}: tilt θ, lean ζ, lean target [deg]"),
        _plot(
            f"plots/{plane}/moments_nm", f"{plane}: interaction τ_p, hip τ_R, drivetrain τ [N m]"
        ),
        name=plane.capitalize(),
    )


def make_blueprint(course: Course) -> rrb.Blueprint:
    """The default blueprint for a run on ``course`` (the map framed on its arena)."""
    tabs = rrb.Tabs(
        _plane_tab("sagittal"),
        _plane_tab("frontal"),
        rrb.Vertical(
            _plot("plots/yaw/twist_deg", "twist and twist target [deg]"),
            _plot("plots/yaw/heading_deg", "heading ψ [deg]"),
            _plot("plots/yaw/rate_deg_s", "yaw rate [deg/s]"),
            _plot("plots/yaw/torque_nm", "spin torque τ_z [N m]"),
            name="Yaw",
        ),
        rrb.Vertical(
            _plot("plots/drivetrain", "motor torques and limit [N m]"),
            _plot("plots/contact/wall_force_n", "wall force (body frame) [N]"),
            _plot("plots/contact/clearance_m", "clearance to walls and tape [m]"),
            name="Drivetrain",
        ),
        _plot(E.SENSITIVITIES, "Sensitivities"),
        rrb.TextDocumentView(origin=f"/{E.SCORE_CARD}", name="Score card"),
    )
    logs = rrb.TextLogView(origin="/log", name="Events (infractions: WARN, falls: ERROR)")
    layout = rrb.Horizontal(
        rrb.Vertical(_map_view(course), logs, row_shares=[3, 1]),
        rrb.Vertical(
            _plot("plots/speed_mps", "speed and command speed [m/s]"), tabs, row_shares=[1, 2]
        ),
        column_shares=[3, 2],
    )
    return rrb.Blueprint(
        layout,
        rrb.TimePanel(timeline=E.TIMELINE),
        auto_views=False,
        collapse_panels=False,
    )
