# Compiled with Cython (setup.py's COMPILED), typed by torso.pxd beside this file: a class
# declared there has only the attributes listed there, so a new attribute needs its line in
# torso.pxd (with its C type) or the build fails; moving this module moves its .pxd too.
# After an edit this source runs (one warning) until `pip install -e .` rebuilds it.
"""The rider's torso actuation, shared by every rider policy (SPEC.md §6.2).

A policy decides only a desired lean (sagittal, frontal) and a desired twist. This layer turns
them into the hip torques and the twist, as a body would:

1. the targets reach the muscles after the reaction delay;
2. the lean target is limited to the range of motion (ROM) and moves at most at the maximum
   lean rate;
3. hip torque ``tau_R = sat(kp (zeta_ref - zeta) - kd zeta_dot + tau_g)`` with gravity
   compensation ``tau_g = -m_R g l_R sin(theta + zeta)`` (the torque that holds the torso
   still at its pose), saturated at the maximum torso torque;
4. beyond the ROM a stiff passive soft limit (tissue, not muscle) pushes back, with damping;
5. the twist follows its target, limited to its range, with a first-order time constant and a
   rate limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pure_courses.body.profile import RiderProfile
from pure_courses.model.params import BallbotParams

__all__ = ["TorsoLayer", "TorsoParams"]

SOFT_LIMIT_DAMPING_RATIO = 0.5  # of the critical damping of the soft limit on the torso inertia


@dataclass(frozen=True)
class TorsoParams:
    """Torso capability in SI units (radians, N m, seconds)."""

    kp: float  # [N m / rad]
    kd: float  # [N m s / rad]
    tau_max: float  # [N m], active hip torque limit
    sagittal_range: tuple[float, float]  # (min, max) lean [rad]
    frontal_range: tuple[float, float]
    lean_rate_max: float  # [rad/s]
    delay_s: float
    twist_max: float  # [rad]
    twist_rate_max: float  # [rad/s]
    twist_time_constant_s: float
    soft_stiffness: float  # [N m / rad]
    soft_damping: float  # [N m s / rad]
    m_g_l: float  # m_R g l_R [N m], for gravity compensation

    @classmethod
    def from_profile(cls, profile: RiderProfile, params: BallbotParams) -> TorsoParams:
        t = profile.torso
        p = params.planar
        inertia = p.I_R + p.m_R * p.l_R**2
        return cls(
            kp=profile.neuromuscular.kp_nm_per_rad,
            kd=profile.neuromuscular.kd_nm_s_per_rad,
            tau_max=t.max_torque_nm,
            sagittal_range=profile.sagittal_range_rad,
            frontal_range=profile.frontal_range_rad,
            lean_rate_max=t.max_lean_rate_rad_s,
            delay_s=profile.reaction_delay_s,
            twist_max=t.twist_rad,
            twist_rate_max=t.twist_rate_rad_s,
            twist_time_constant_s=t.twist_time_constant_s,
            soft_stiffness=t.soft_limit_stiffness_nm_per_rad,
            soft_damping=2.0
            * SOFT_LIMIT_DAMPING_RATIO
            * math.sqrt(t.soft_limit_stiffness_nm_per_rad * inertia),
            m_g_l=p.m_R * p.g * p.l_R,
        )


class TorsoLayer:
    """Desired lean/twist in, hip torques and twist out; call :meth:`update` every period."""

    __slots__ = (
        "_buf",
        "_dt",
        "_head",
        "delta",
        "delta_dot",
        "desired",
        "params",
        "ref_f",
        "ref_l",
        "tau_R_active_f",
        "tau_R_active_l",
        "tau_R_f",
        "tau_R_l",
    )

    def __init__(self, params: TorsoParams, dt: float):
        self.params = params
        self._dt = dt
        self.reset()

    def reset(self) -> None:
        n = max(0, round(self.params.delay_s / self._dt))
        # Ring buffer of the last n + 1 targets: the oldest is what the muscles act on now.
        self._buf: list[tuple[float, float, float]] = [(0.0, 0.0, 0.0)] * (n + 1)
        self._head = 0
        self.desired = (0.0, 0.0, 0.0)
        self.ref_f = self.ref_l = 0.0
        self.delta = self.delta_dot = 0.0
        self.tau_R_f = self.tau_R_l = 0.0
        self.tau_R_active_f = self.tau_R_active_l = 0.0

    def set_targets(self, lean_f: float, lean_l: float, twist: float) -> None:
        """Desired sagittal lean, frontal lean and twist [rad] (the policy's decision)."""
        self.desired = (lean_f, lean_l, twist)

    def _hip(
        self, ref: float, theta: float, zeta: float, zeta_dot: float, lo: float, hi: float
    ) -> tuple[float, float]:
        p = self.params
        kp: float = p.kp
        kd: float = p.kd
        mgl: float = p.m_g_l
        tau_max: float = p.tau_max
        s: float = math.sin(theta + zeta)
        active: float = kp * (ref - zeta) - kd * zeta_dot - mgl * s
        if active > tau_max:
            active = tau_max
        elif active < -tau_max:
            active = -tau_max
        passive: float = 0.0
        if zeta > hi:
            passive = -p.soft_stiffness * (zeta - hi) - p.soft_damping * zeta_dot
        elif zeta < lo:
            passive = -p.soft_stiffness * (zeta - lo) - p.soft_damping * zeta_dot
        return active, active + passive

    def update(
        self,
        x_f: tuple[float, ...],
        x_l: tuple[float, ...],
    ) -> tuple[float, float]:
        """Advance one period: return the hip torques ``(tau_R_f, tau_R_l)`` [N m] for the plane
        states ``x = [phi, theta, zeta, phi_dot, theta_dot, zeta_dot]``; updates the twist."""
        p = self.params
        buf = self._buf
        head = self._head
        buf[head] = self.desired
        head = self._head = (head + 1) % len(buf)
        # Typed: C doubles where the module is compiled (torso.pxd types the attributes).
        lean_f: float
        lean_l: float
        twist: float
        lean_f, lean_l, twist = buf[head]  # the targets as they were one reaction delay ago
        dt: float = self._dt
        step: float = p.lean_rate_max * dt
        lo_f: float
        hi_f: float
        lo_l: float
        hi_l: float
        lo_f, hi_f = p.sagittal_range
        lo_l, hi_l = p.frontal_range
        # Lean references: the delayed targets within the ROM, moving at most at the lean rate.
        target: float = hi_f if lean_f > hi_f else (lo_f if lean_f < lo_f else lean_f)
        d: float = target - self.ref_f
        self.ref_f += step if d > step else (-step if d < -step else d)
        target = hi_l if lean_l > hi_l else (lo_l if lean_l < lo_l else lean_l)
        d = target - self.ref_l
        self.ref_l += step if d > step else (-step if d < -step else d)
        self.tau_R_active_f, self.tau_R_f = self._hip(
            self.ref_f, x_f[1], x_f[2], x_f[5], lo_f, hi_f
        )
        self.tau_R_active_l, self.tau_R_l = self._hip(
            self.ref_l, x_l[1], x_l[2], x_l[5], lo_l, hi_l
        )
        # Twist: first-order toward the (range-limited) target, rate limited.
        tmax: float = p.twist_max
        target = tmax if twist > tmax else (-tmax if twist < -tmax else twist)
        rate: float = (target - self.delta) / p.twist_time_constant_s
        rmax: float = p.twist_rate_max
        rate = rmax if rate > rmax else (-rmax if rate < -rmax else rate)
        self.delta += rate * dt
        self.delta_dot = rate
        return self.tau_R_f, self.tau_R_l
