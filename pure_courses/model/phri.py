"""Physical human–robot interaction wrench at the seat (SPEC.md §3.4).

The hip pin sits at the seat reference point, so Newton–Euler on the upper body gives the wrench
the rider applies to the seat: force ``-m_R (a_R - g_vec)`` (``a_R`` the acceleration of the torso
COM, ``g_vec = (0, -g)``) and moment ``tau_p = -tau_R``. Per plane, with the torso COM at
``x_R = r phi + h sin(theta) + l_R sin(theta + zeta)`` and
``z_R = h cos(theta) + l_R cos(theta + zeta)`` (above the ball centre).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from pure_courses.model.params import BallbotParams, PlanarParams

__all__ = ["PlaneWrench", "Wrench", "combine_wrench", "plane_wrench"]


class PlaneWrench(NamedTuple):
    """The rider's wrench on the seat in one plane."""

    force_h: float  # horizontal force along this plane's axis [N]
    accel_z: float  # vertical acceleration of the torso COM from this plane [m/s^2]
    tau_p: float  # interaction moment, positive toward + motion in the plane [N m]


class Wrench(NamedTuple):
    """Sensed wrench ``u_p = [F_pf, F_pl, F_pz, tau_pf, tau_pl, tau_pz]`` (N, N m)."""

    F_pf: float
    F_pl: float
    F_pz: float
    tau_pf: float
    tau_pl: float
    tau_pz: float


def plane_wrench(
    params: PlanarParams | BallbotParams,
    x: tuple[float, ...],
    ddq: tuple[float, float, float],
    tau_R: float,
) -> PlaneWrench:
    """Wrench from state ``x = [phi, theta, zeta, phi_dot, theta_dot, zeta_dot]``, accelerations
    ``ddq`` and hip torque ``tau_R`` [N m] in one plane."""
    p = params.planar if isinstance(params, BallbotParams) else params
    _, th, ze, _, dth, dze = x
    ddphi, ddth, ddze = ddq
    w = dth + dze
    dw = ddth + ddze
    st, ct = math.sin(th), math.cos(th)
    stz, ctz = math.sin(th + ze), math.cos(th + ze)
    a_x = p.r * ddphi + p.h * (ct * ddth - st * dth * dth) + p.l_R * (ctz * dw - stz * w * w)
    a_z = -p.h * (st * ddth + ct * dth * dth) - p.l_R * (stz * dw + ctz * w * w)
    return PlaneWrench(force_h=-p.m_R * a_x, accel_z=a_z, tau_p=-tau_R)


def combine_wrench(
    params: PlanarParams | BallbotParams,
    sagittal: PlaneWrench,
    frontal: PlaneWrench,
    tau_pz: float = 0.0,
) -> Wrench:
    """Combine both planes into ``u_p``. The vertical force superposes both planes' vertical
    accelerations of the torso COM: ``F_pz = -m_R (g + a_z,f + a_z,l)``."""
    p = params.planar if isinstance(params, BallbotParams) else params
    f_z = -p.m_R * (p.g + sagittal.accel_z + frontal.accel_z)
    return Wrench(sagittal.force_h, frontal.force_h, f_z, sagittal.tau_p, frontal.tau_p, tau_pz)
