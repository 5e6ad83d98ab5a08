# Compiled with Cython (setup.py's COMPILED), typed by balance.pxd beside this file: a class
# declared there has only the attributes listed there, so a new attribute needs its line in
# balance.pxd (with its C type) or the build fails; moving this module moves its .pxd too.
# After an edit this source runs (one warning) until `pip install -e .` rebuilds it.
"""Cascaded LQR-PI balance controller for one plane (SPEC.md §5.1).

Outer law (the LQR, with the scheme's ``k3_hat`` and ``phi_dot_c``)::

    tau_r = k1 (0 - theta) + k2 (0 - theta_dot) + k3_hat (phi_dot_c - phi_dot)

A reference model — the nominal rigid-torso linear model, discretised for the zero-order hold —
driven by ``tau_r`` from the measured state predicts the next ball rate ``phi_dot_ref``. A PI loop
tracks it against drivetrain friction, ``tau_e = K_p e + K_i int(e) dt`` with
``e = phi_dot_ref - phi_dot``, and ``tau = tau_r + tau_e``. Friction enters the plant exactly like
a drivetrain torque, so the PI sees it as a one-period prediction error and cancels it.

PI gains come from named quantities: ``ball_rate_gain`` ``b = d(phi_dot)/d(tau)`` over one period
in the nominal model, the fraction of an error the proportional term removes at once, and the time
constant of the integral: ``K_p = fraction / b``, ``K_i = 1 / (b T_i)``. Anti-windup: the integral
stops when ``tau_e`` is at its limit or the motors saturate, and ``tau_e`` is clamped.
"""

from __future__ import annotations

from dataclasses import dataclass

from pure_courses.control.lqr import BalanceDesign
from pure_courses.control.schemes import Scheme

__all__ = ["BalancePlane", "PIConfig"]


@dataclass(frozen=True)
class PIConfig:
    """The inner ball-rate PI loop. ``enabled=False`` leaves ``tau = tau_r``."""

    enabled: bool = True
    proportional_fraction: float = 0.2  # share of a one-period prediction error removed at once
    integral_time_s: float = 0.1  # time constant of the integral [s]
    limit_nm: float = 12.0  # |tau_e| bound [N m] (friction at 2 m/s is ~10 N m)


class BalancePlane:
    """LQR-PI cascade for one plane. Call :meth:`update` once per control period."""

    __slots__ = (
        "_a_th",
        "_a_thd",
        "_b",
        "_dt",
        "_ki",
        "_kp",
        "_limit",
        "_pi_on",
        "design",
        "e",
        "integral",
        "k3_hat",
        "phi_dot_c",
        "phi_dot_ref",
        "pi",
        "scheme",
        "tau",
        "tau_e",
        "tau_r",
    )

    def __init__(self, design: BalanceDesign, scheme: Scheme, pi: PIConfig = PIConfig()):
        self.design = design
        self.scheme = scheme
        self.pi = pi
        self._dt = design.dt
        ad, bd = design.ad, design.bd
        # phi_dot row of the reduced discrete model [theta, theta_dot, phi_dot] (phi_dot coeff 1).
        self._a_th = float(ad[2, 0])
        self._a_thd = float(ad[2, 1])
        self._b = float(bd[2, 0])
        self._kp = pi.proportional_fraction / self._b
        self._ki = 1.0 / (self._b * pi.integral_time_s)
        self._limit = pi.limit_nm
        self._pi_on = pi.enabled
        self.reset()

    @property
    def kp(self) -> float:
        """Proportional gain of the PI loop [N m s / rad]."""
        return self._kp

    @property
    def ki(self) -> float:
        """Integral gain of the PI loop [N m / rad]."""
        return self._ki

    def reset(self) -> None:
        self.scheme.reset()
        self.integral = 0.0
        self.phi_dot_ref = None
        self.e = self.tau_e = self.tau_r = self.tau = 0.0
        self.k3_hat = self.design.k3
        self.phi_dot_c = 0.0

    def update(
        self,
        theta: float,
        theta_dot: float,
        phi_dot: float,
        tau_tilde: float,
        saturated: bool = False,
    ) -> float:
        """Drivetrain torque command [N m] from the measured state and the normalised
        interaction moment ``tau_tilde``. ``saturated`` tells that the motors clipped the
        previous command (anti-windup)."""
        d = self.design
        dt: float = self._dt
        k3_hat: float
        phi_dot_c: float
        k3_hat, phi_dot_c = self.scheme.law(tau_tilde, phi_dot, d.k3, dt)
        k1: float = d.k1
        k2: float = d.k2
        tau_r: float = -k1 * theta - k2 * theta_dot + k3_hat * (phi_dot_c - phi_dot)
        ref = self.phi_dot_ref
        e: float = 0.0 if ref is None else ref - phi_dot
        tau_e: float = 0.0
        if self._pi_on:
            kp: float = self._kp
            ki: float = self._ki
            limit: float = self._limit
            integral: float = self.integral
            candidate: float = integral + e * dt
            if not saturated and abs(kp * e + ki * candidate) <= limit:
                integral = self.integral = candidate  # conditional integration (anti-windup)
            tau_e = kp * e + ki * integral
            tau_e = limit if tau_e > limit else (-limit if tau_e < -limit else tau_e)
        a_th: float = self._a_th
        a_thd: float = self._a_thd
        b: float = self._b
        self.phi_dot_ref = phi_dot + a_th * theta + a_thd * theta_dot + b * tau_r
        self.e, self.tau_e, self.tau_r = e, tau_e, tau_r
        self.k3_hat, self.phi_dot_c = k3_hat, phi_dot_c
        self.tau = tau_r + tau_e
        return self.tau
