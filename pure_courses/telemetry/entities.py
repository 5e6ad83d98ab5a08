"""Entity paths, timeline and colours of a run's recording (the layout the blueprint arranges).

The map is 3-D with z up (the world frame of SPEC.md §2: x east, y north): Rerun's 2-D views draw
y downwards and would mirror every course, so the floor is the plane z = 0 of a 3-D view seen
from above. Positions are world metres ``[x, y, z]`` with small heights to layer the drawing.

Every entity costs the SDK a chunk per send and a row id and a time per row (in its threads and
in the file's footer), hardly anything per value: what is drawn or plotted together is one entity
with several instances or archetypes.

Static, logged once:
    ``map/course``
        every line of the course in one ``LineStrips3D`` (arena, walls, tape, hallways, static
        obstacles, checkpoints, route, goal, projected obstacles' paths: a strip each, labelled
        ``walls[0]``, ``gate 0``, ``route``...) and the start arrow (``Arrows3D``);
    the shapes of ``map/indicators/{i}`` and ``map/projected/{i}``.

Over simulated time (timeline ``sim_time``, a duration in seconds):
    ``map/device``
        footprint disc (``Ellipsoids3D``) and heading arrow (``Arrows3D``), every 4th step and
        the last (50 Hz);
    ``map/device/trail``
        the path travelled, in segments: a row every 0.1 s holds the strip (points at 20 Hz)
        from the previous row's end to the device; the blueprint shows every row up to the
        time cursor;
    ``map/projected/{i}``, ``map/indicators/{i}``
        projected obstacle positions (50 Hz); indicator colour (green, red once tripped);
    ``map/events``
        a marker for every event so far (infractions red);
    ``plots/speed_mps``
        [speed, command speed] [m/s];
    ``plots/{plane}/angles_deg``, ``plots/{plane}/moments_nm``
        [tilt θ, lean ζ, lean target] [deg]; [interaction τ_p, hip τ_R, drivetrain τ] [N m];
    ``plots/yaw/angles_deg``, ``plots/yaw/rate_deg_s``, ``plots/yaw/torque_nm``
        [twist δ, twist target, heading ψ] [deg]; [yaw rate] [deg/s]; [spin torque τ_z] [N m];
    ``plots/drivetrain``
        [motor 1, 2, 3, +limit, −limit] [N m];
    ``plots/contact/clearance_m``, ``plots/contact/wall_force_n``
        clearance to walls and tape [m] (50 Hz, the rate the loop measures it at);
        [forward, left] wall force [N];
    ``plots/sensitivities``
        the scheme's sensitivities (ν, ν_P, ν_I, ν_z present), sorted by name;
    ``log/infractions``, ``log/events``
        text logs: time, kind, place (infractions WARN, a fall ERROR).

At the end, static: ``run/score_card`` (markdown). ``{plane}`` is ``sagittal`` (forward, f) or
``frontal`` (left, l). A bracketed list is one entity with one scalar instance per member, named
by its ``SeriesLines``; the other plots have a row per step (200 Hz).
"""

from __future__ import annotations

__all__ = [
    "APP_ID",
    "CLEARANCE",
    "COURSE",
    "DEVICE",
    "DRIVETRAIN",
    "EVENT_MARKS",
    "INFRACTION_KINDS",
    "LOG_EVENTS",
    "LOG_INFRACTIONS",
    "MAP",
    "PLANES",
    "PLOTS",
    "SCORE_CARD",
    "SENSITIVITIES",
    "SPEED",
    "TIMELINE",
    "TRAIL",
    "WALL_FORCE",
    "YAW",
    "indicator_entity",
    "projected_entity",
]

APP_ID = "pure-courses"
TIMELINE = "sim_time"  # duration timeline [s of simulated time]

MAP = "map"
COURSE = "map/course"  # every line of the course (one strip each) and the start arrow
DEVICE = "map/device"  # footprint disc and heading arrow: one entity, two archetypes
TRAIL = "map/device/trail"  # segments, shown from the start up to the time cursor
EVENT_MARKS = "map/events"

PLOTS = "plots"
PLANES = ("sagittal", "frontal")
SPEED = "plots/speed_mps"  # instances: speed, command speed
SENSITIVITIES = "plots/sensitivities"

LOG_INFRACTIONS = "log/infractions"
LOG_EVENTS = "log/events"
SCORE_CARD = "run/score_card"

YAW = "plots/yaw"  # angles_deg, rate_deg_s, torque_nm below it (one unit per plot)
DRIVETRAIN = "plots/drivetrain"  # instances: motor 1, 2, 3, +limit, -limit
CLEARANCE = "plots/contact/clearance_m"
WALL_FORCE = "plots/contact/wall_force_n"

# Events that are infractions (SPEC.md §10); a missed checkpoint comes from the score card.
INFRACTION_KINDS = frozenset({"tape_enter", "wall_contact", "projected_hit", "fall", "timeout"})


# Colours (RGB, or RGBA with alpha for what is drawn translucent).
RGB = tuple[int, ...]
GREEN, RED, BLUE, ORANGE, PURPLE = (
    (40, 170, 60),
    (220, 40, 40),
    (40, 110, 220),
    (240, 140, 20),
    (140, 60, 200),
)
GREY, DARK, TAPE_YELLOW, CYAN = (150, 150, 150), (70, 70, 70), (235, 200, 30), (30, 180, 200)
LILAC, LILAC_LIGHT, DEVICE_FILL = (200, 120, 200), (200, 120, 200, 140), (40, 110, 220, 110)
TRAIL_COLOR = BLUE

HEADING_ARROW_M = 0.45  # [m] length of the heading arrow
TRAIL_RADIUS_M = 0.012  # [m] half width of the trail line
MARK_RADIUS_M = 0.06  # [m] event markers

# Heights [m] of the layers on the floor (z up), so nothing z-fights.
Z_DISC, Z_PROJECTED, Z_LINES, Z_TRAIL, Z_DEVICE, Z_MARKS = 0.0, 0.002, 0.005, 0.01, 0.02, 0.04


def indicator_entity(i: int) -> str:
    """Indicator disc ``i``."""
    return f"map/indicators/{i}"


def projected_entity(i: int) -> str:
    """Projected obstacle ``i``."""
    return f"map/projected/{i}"
