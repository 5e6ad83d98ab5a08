"""Omniwheel map between planar virtual torques and the three motor torques (SPEC.md §3.5).

Wheel ``i`` (zenith ``alpha``, azimuth ``beta_i``) puts the ball torque ``(r / r_W) tau_i`` along
``d_i = -[cos(alpha) cos(beta_i), cos(alpha) sin(beta_i), -sin(alpha)]``. A ball torque ``T``
about the world-aligned body axes rolls the ball forward for ``T_y > 0`` and left for
``T_x < 0``, so the planar torques are ``(tau_f, tau_l, tau_z) = (T_y, -T_x, T_z)``.
"""

from __future__ import annotations

import math

import numpy as np

from pure_courses.model.params import BallbotParams, Drivetrain

__all__ = ["OmniwheelMap"]


class OmniwheelMap:
    """Planar ``(tau_f, tau_l, tau_z)`` [N m on the ball] <-> motor torques [N m at the wheels].

    Examples
    --------
    >>> from pure_courses.model import OmniwheelMap, nominal_params
    >>> w = OmniwheelMap(nominal_params())
    >>> round(w.single_axis_limit_nm, 1)
    38.6
    """

    __slots__ = ("_to_motor", "_to_planar", "limit_nm", "single_axis_limit_nm")

    def __init__(self, drivetrain: Drivetrain | BallbotParams):
        d = drivetrain.drivetrain if isinstance(drivetrain, BallbotParams) else drivetrain
        ratio = d.ball_radius_m / d.wheel_radius_m
        alpha = math.radians(d.wheel_zenith_deg)
        cols = []
        for beta_deg in d.wheel_azimuths_deg:
            beta = math.radians(beta_deg)
            dx = -math.cos(alpha) * math.cos(beta)
            dy = -math.cos(alpha) * math.sin(beta)
            dz = math.sin(alpha)
            cols.append((ratio * dy, -ratio * dx, ratio * dz))
        to_planar = np.array(cols, dtype=float).T  # planar = to_planar @ motors
        to_motor = np.linalg.inv(to_planar)
        self._to_planar = tuple(tuple(float(v) for v in row) for row in to_planar)
        self._to_motor = tuple(tuple(float(v) for v in row) for row in to_motor)
        self.limit_nm = float(d.motor_torque_max_nm)
        # The largest pure sagittal or frontal planar torque the motors can give.
        per_axis = [self.limit_nm / np.abs(to_motor[:, k]).max() for k in (0, 1)]
        self.single_axis_limit_nm = float(min(per_axis))

    def to_motors(self, tau_f: float, tau_l: float, tau_z: float) -> tuple[float, float, float]:
        """Motor torques that produce the planar torques (no saturation)."""
        a: float
        b: float
        c: float
        d: float
        e: float
        f: float
        g: float
        h: float
        i: float
        (a, b, c), (d, e, f), (g, h, i) = self._to_motor  # C doubles where compiled
        return (
            a * tau_f + b * tau_l + c * tau_z,
            d * tau_f + e * tau_l + f * tau_z,
            g * tau_f + h * tau_l + i * tau_z,
        )

    def to_planar(self, t1: float, t2: float, t3: float) -> tuple[float, float, float]:
        """Planar torques produced by the motor torques."""
        (a, b, c), (d, e, f), (g, h, i) = self._to_planar
        return (a * t1 + b * t2 + c * t3, d * t1 + e * t2 + f * t3, g * t1 + h * t2 + i * t3)

    def saturate(
        self, tau_f: float, tau_l: float, tau_z: float
    ) -> tuple[tuple[float, float, float], tuple[float, float, float], float]:
        """Apply the per-motor limit keeping the direction of the planar torque vector.

        Returns ``(applied_planar, motor_torques, scale)``; ``scale`` is 1 below the limit and
        the factor the whole vector was scaled by otherwise.
        """
        m1: float
        m2: float
        m3: float
        m1, m2, m3 = self.to_motors(tau_f, tau_l, tau_z)
        peak: float = max(abs(m1), abs(m2), abs(m3))
        limit: float = self.limit_nm
        if peak <= limit:
            return (tau_f, tau_l, tau_z), (m1, m2, m3), 1.0
        scale: float = limit / peak
        motors = (m1 * scale, m2 * scale, m3 * scale)
        return (tau_f * scale, tau_l * scale, tau_z * scale), motors, scale
