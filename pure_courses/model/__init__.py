"""Physics core of the rider–ballbot (SPEC.md §3): pure, fast, no I/O beyond its parameter file.

Imports nothing of pygame, rerun or pymunk.
"""

from pure_courses.model.motors import OmniwheelMap
from pure_courses.model.params import (
    BallbotParams,
    Drivetrain,
    PlanarParams,
    RiderBody,
    YawParams,
    load_drivetrain,
    nominal_params,
    params_for_rider,
)
from pure_courses.model.phri import PlaneWrench, Wrench, combine_wrench, plane_wrench
from pure_courses.model.planar import INTEGRATORS, PlanarModel
from pure_courses.model.yaw import YawModel, body_to_world

__all__ = [
    "INTEGRATORS",
    "BallbotParams",
    "Drivetrain",
    "OmniwheelMap",
    "PlanarModel",
    "PlanarParams",
    "PlaneWrench",
    "RiderBody",
    "Wrench",
    "YawModel",
    "YawParams",
    "body_to_world",
    "combine_wrench",
    "load_drivetrain",
    "nominal_params",
    "params_for_rider",
    "plane_wrench",
]
