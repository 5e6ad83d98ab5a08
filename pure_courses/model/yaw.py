"""Yaw model (SPEC.md §3.3) and the body-to-world map of the ball velocity.

``I_z psi_ddot = tau_z - b_z psi_dot``. The two planar models live in the body frame (``f``
forward, ``l`` left); the ball-centre velocity in the world is ``R(psi) [r phi_dot_f,
r phi_dot_l]``. Treating the ballbot as two decoupled planar models rotated by ``psi`` is the
standard ballbot simplification: the coupling terms between the planes and yaw are neglected.
"""

from __future__ import annotations

import math

from pure_courses.model.params import BallbotParams, YawParams

__all__ = ["YawModel", "body_to_world"]


class YawModel:
    """First-order yaw-rate dynamics, integrated exactly for a held torque."""

    __slots__ = ("_cache", "params")

    def __init__(self, params: YawParams | BallbotParams):
        self.params = params.yaw if isinstance(params, BallbotParams) else params
        self._cache: dict[float, tuple[float, float]] = {}

    def accel(self, psi_dot: float, tau_z: float) -> float:
        """Yaw acceleration [rad/s^2] for rate ``psi_dot`` [rad/s] and torque ``tau_z`` [N m]."""
        return (tau_z - self.params.b_z * psi_dot) / self.params.I_z

    def step(self, psi: float, psi_dot: float, tau_z: float, dt: float) -> tuple[float, float]:
        """Advance ``(psi, psi_dot)`` by ``dt`` [s] with ``tau_z`` held (exact solution)."""
        coeffs = self._cache.get(dt)
        if coeffs is None:
            t_c = self.params.I_z / self.params.b_z  # yaw time constant [s]
            decay = math.exp(-dt / t_c)
            coeffs = (decay, t_c * (1.0 - decay))
            self._cache[dt] = coeffs
        decay, gain = coeffs
        rate_inf = tau_z / self.params.b_z
        new_rate = rate_inf + (psi_dot - rate_inf) * decay
        new_psi = psi + rate_inf * dt + (psi_dot - rate_inf) * gain
        return new_psi, new_rate


def body_to_world(psi: float, v_f: float, v_l: float) -> tuple[float, float]:
    """Rotate a body-frame planar vector ``(v_f, v_l)`` into the world by heading ``psi``."""
    c, s = math.cos(psi), math.sin(psi)
    return c * v_f - s * v_l, s * v_f + c * v_l
